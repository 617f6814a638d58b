//! mp4 output through the `ffmpeg` program (Debian's `ffmpeg` package), fed raw RGB frames.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Writes `frames` (`(width, height, rgb top row first)`, all the same size) as an H.264 mp4 at
/// `fps`.
///
/// # Errors
/// A message when there are no frames, `ffmpeg` is missing, or it fails.
pub fn write_mp4(path: &Path, frames: &[(usize, usize, Vec<u8>)], fps: u32) -> Result<(), String> {
    let Some((w, h, _)) = frames.first() else {
        return Err("no frames to write".into());
    };
    let mut child = Command::new("ffmpeg")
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
    {
        let stdin = child.stdin.as_mut().ok_or("ffmpeg has no stdin")?;
        for (fw, fh, rgb) in frames {
            if (fw, fh) != (w, h) {
                return Err("frames differ in size".into());
            }
            stdin
                .write_all(rgb)
                .map_err(|e| format!("writing to ffmpeg: {e}"))?;
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("ffmpeg exited with {status}"))
    }
}
