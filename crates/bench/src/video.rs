//! mp4 output through the `ffmpeg` program, fed raw RGB frames. Setup installs a static ffmpeg
//! (with libx264) into the cache; [`ffmpeg`] finds it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;

/// Where setup puts ffmpeg, relative to the cache root (`setup/lock.json`).
const CACHED_FFMPEG: &str = "ffmpeg-7.0.2/bin/ffmpeg";

/// The ffmpeg program every video goes through: `$CEREBRA_FFMPEG` if set, else the one setup
/// installed in the cache, else `ffmpeg` on the `PATH`.
pub fn ffmpeg() -> &'static Path {
    static PROGRAM: OnceLock<PathBuf> = OnceLock::new();
    PROGRAM.get_or_init(|| {
        if let Some(p) = std::env::var_os("CEREBRA_FFMPEG").filter(|p| !p.is_empty()) {
            return PathBuf::from(p);
        }
        cerebra_assets::Install::discover()
            .ok()
            .map(|i| i.root().join(CACHED_FFMPEG))
            .filter(|p| p.is_file())
            .unwrap_or_else(|| PathBuf::from("ffmpeg"))
    })
}

/// Width and height of the first video stream of `path`, read from ffmpeg's description of it.
pub fn video_size(path: &Path) -> Option<(usize, usize)> {
    let o = Command::new(ffmpeg())
        .args(["-hide_banner", "-i"])
        .arg(path)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&o.stderr);
    let line = text.lines().find(|l| l.contains("Video:"))?;
    line.split(|c: char| c == ',' || c.is_whitespace())
        .find_map(|w| {
            let (a, b) = w.split_once('x')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
}

/// Writes `frames` (`(width, height, rgb top row first)`, all the same size) as an H.264 mp4 at
/// `fps`.
///
/// # Errors
/// A message when there are no frames, `ffmpeg` is missing, or it fails.
pub fn write_mp4(path: &Path, frames: &[(usize, usize, Vec<u8>)], fps: u32) -> Result<(), String> {
    let Some((w, h, _)) = frames.first() else {
        return Err("no frames to write".into());
    };
    let mut enc = Mp4Writer::start(path, *w, *h, fps)?;
    for (fw, fh, rgb) in frames {
        if (fw, fh) != (w, h) {
            return Err("frames differ in size".into());
        }
        enc.frame(rgb)?;
    }
    enc.finish()
}

/// An mp4 written frame by frame (H.264, yuv420p) by an `ffmpeg` child process, so a long video
/// never sits in memory.
#[derive(Debug)]
pub struct Mp4Writer {
    child: Child,
    frame_len: usize,
}

impl Mp4Writer {
    /// Starts `ffmpeg` writing `path` from `w × h` RGB frames at `fps`.
    ///
    /// # Errors
    /// A message when `ffmpeg` cannot be started.
    pub fn start(path: &Path, w: usize, h: usize, fps: u32) -> Result<Mp4Writer, String> {
        let child = Command::new(ffmpeg())
            .args([
                "-y",
                "-loglevel",
                "error",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
                "-s",
            ])
            .arg(format!("{w}x{h}"))
            .args([
                "-r",
                &fps.to_string(),
                "-i",
                "-",
                "-c:v",
                "libx264",
                "-pix_fmt",
                "yuv420p",
            ])
            .arg(path)
            .stdin(Stdio::piped())
            .spawn()
            .map_err(|e| {
                format!(
                    "could not start {} ({e}); run setup/setup.sh (it installs ffmpeg into the cache), or set CEREBRA_FFMPEG",
                    ffmpeg().display()
                )
            })?;
        Ok(Mp4Writer {
            child,
            frame_len: w * h * 3,
        })
    }

    /// Appends one frame (top row first).
    ///
    /// # Errors
    /// A message when the frame has the wrong size or `ffmpeg` stopped reading.
    pub fn frame(&mut self, rgb: &[u8]) -> Result<(), String> {
        if rgb.len() != self.frame_len {
            return Err("frames differ in size".into());
        }
        let stdin = self.child.stdin.as_mut().ok_or("ffmpeg has no stdin")?;
        stdin
            .write_all(rgb)
            .map_err(|e| format!("writing to ffmpeg: {e}"))
    }

    /// Closes the input and waits for `ffmpeg` to finish the file.
    ///
    /// # Errors
    /// A message when `ffmpeg` fails.
    pub fn finish(mut self) -> Result<(), String> {
        drop(self.child.stdin.take());
        let status = self.child.wait().map_err(|e| e.to_string())?;
        if status.success() {
            Ok(())
        } else {
            Err(format!("ffmpeg exited with {status}"))
        }
    }
}
