//! mp4 output through the `ffmpeg` program (Debian's `ffmpeg` package), fed raw RGB frames.

use std::io::Write;
use std::path::Path;
use std::process::{Child, Command, Stdio};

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
        let child = Command::new("ffmpeg")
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
                format!("could not start ffmpeg ({e}); install the 'ffmpeg' package for videos")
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
