//! Rollout records of physical episodes: a per-step JSON Lines file and, optionally, an mp4 of the
//! agentview camera with the active subgoal written on the frame.
//!
//! # The JSONL format (`cerebra.rollout/1`)
//! One object per line, with a `type`:
//! - `header`: `schema`, `task`, `trial`, `seed`, `tracked` (the predicates watched: every goal
//!   item, the BDDL goal, every part's `open` and every switch's `turnon`).
//! - `step`: `t` (control steps since the episode start), `subgoal` (the active one), `action`
//!   (7-D OSC_POSE in [−1, 1]), `eef_pos` (m, world), `eef_quat_xyzw`, `gripper_qpos` (finger
//!   joints, m), `changed` (tracked predicates whose value changed with this step, by name, with
//!   the new value; on the first step, every tracked predicate that holds).
//! - `event`: `t`, `event` (`start`, `restore` (an anchor teleport), `move` (a Random
//!   Disturbance), `broken` (a simulator error)), `detail`.
//!
//! Predicates are read statelessly ([`crate::backend::World::peek`]): recording never changes
//! what the goal monitor sees.
//!
//! # Video
//! In paper mode the episode's video is also cut at every anchor teleport into one
//! `<stem>.segNN.mp4` per segment. One frame every [`FRAME_EVERY`] control steps (2 Hz of simulated time), written at
//! [`VIDEO_FPS`] frames/s (5× real time), the frame size the backend renders
//! ([`crate::backend::PhysicalOptions::image_size`], 256² by default): rendering stays a small
//! share of the episode's time. The subgoal and the step count are drawn on a band at the top in
//! a built-in 5×7 bitmap font.

use std::collections::BTreeSet;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use cerebra_world::{Predicate, Task};
use serde_json::{Value, json};

/// Control steps between video frames.
pub const FRAME_EVERY: usize = 10;
/// Frames per second of the written video.
pub const VIDEO_FPS: u32 = 10;

/// Video frames: `(width, height, RGB top row first)`.
type Frames = Vec<(usize, usize, Vec<u8>)>;

/// The rollout record of one episode being written.
#[derive(Debug)]
pub struct Rollout {
    jsonl: PathBuf,
    out: BufWriter<std::fs::File>,
    tracked: Vec<Predicate>,
    names: Vec<String>,
    last: Option<Vec<bool>>,
    video: Option<(PathBuf, Frames)>,
    error: Option<String>,
    t: usize,
    /// Frame indices where an anchor teleport began a new segment (paper mode).
    segments: Vec<usize>,
}

/// The predicates a rollout record watches.
pub fn tracked(task: &Task) -> Vec<Predicate> {
    let mut set: BTreeSet<Predicate> = BTreeSet::new();
    for e in task.goal_entries() {
        for it in e.items {
            set.insert(it.pred);
        }
    }
    set.extend(task.final_goal());
    for p in task.info.parts.keys() {
        set.insert(Predicate::Open(p.clone()));
    }
    for s in &task.info.switches {
        set.insert(Predicate::TurnOn(s.clone()));
    }
    set.into_iter().collect()
}

impl Rollout {
    /// Starts the record `dir/<stem>.jsonl` (and `dir/<stem>.mp4` when `video`).
    ///
    /// # Errors
    /// A message naming the file that cannot be created.
    pub fn create(
        dir: &Path,
        stem: &str,
        task: &Task,
        trial: u32,
        seed: u64,
        video: bool,
    ) -> Result<Rollout, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let jsonl = dir.join(format!("{stem}.jsonl"));
        let file =
            std::fs::File::create(&jsonl).map_err(|e| format!("{}: {e}", jsonl.display()))?;
        let tracked = tracked(task);
        let names: Vec<String> = tracked.iter().map(ToString::to_string).collect();
        let mut r = Rollout {
            jsonl,
            out: BufWriter::new(file),
            tracked,
            names,
            last: None,
            video: video.then(|| (dir.join(format!("{stem}.mp4")), Vec::new())),
            error: None,
            t: 0,
            segments: Vec::new(),
        };
        let header = json!({
            "type": "header",
            "schema": "cerebra.rollout/1",
            "task": task.spec.key(),
            "trial": trial,
            "seed": seed,
            "tracked": r.names,
        });
        r.line(&header);
        Ok(r)
    }

    fn line(&mut self, v: &Value) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = writeln!(self.out, "{v}") {
            self.error = Some(format!("{}: {e}", self.jsonl.display()));
        }
    }

    /// The watched predicates, in the order [`Rollout::step`] takes their values.
    pub fn tracked(&self) -> &[Predicate] {
        &self.tracked
    }

    /// Records one control step.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        t: usize,
        subgoal: &str,
        action: &[f64; 7],
        eef_pos: &[f64],
        eef_quat_xyzw: &[f64],
        gripper_qpos: &[f64],
        values: &[bool],
    ) {
        let mut changed = serde_json::Map::new();
        for (i, v) in values.iter().enumerate() {
            let was = self.last.as_ref().and_then(|l| l.get(i).copied());
            if was != Some(*v) && (was.is_some() || *v) {
                changed.insert(self.names[i].clone(), Value::Bool(*v));
            }
        }
        self.last = Some(values.to_vec());
        self.t = t;
        let round = |x: &[f64]| -> Vec<f64> { x.iter().map(|v| (v * 1e5).round() / 1e5).collect() };
        let line = json!({
            "type": "step",
            "t": t,
            "subgoal": subgoal,
            "action": round(action),
            "eef_pos": round(eef_pos),
            "eef_quat_xyzw": round(eef_quat_xyzw),
            "gripper_qpos": round(gripper_qpos),
            "changed": changed,
        });
        self.line(&line);
    }

    /// Records an event (a teleport, a disturbance, a simulator error).
    pub fn event(&mut self, t: usize, event: &str, detail: &str) {
        if event == "restore"
            && let Some((_, frames)) = &self.video
        {
            self.segments.push(frames.len());
        }
        let line = json!({"type": "event", "t": t, "event": event, "detail": detail});
        self.line(&line);
    }

    /// Whether the video wants a frame at step `t`.
    pub fn wants_frame(&self, t: usize) -> bool {
        self.video.is_some() && t.is_multiple_of(FRAME_EVERY)
    }

    /// Adds a frame (top row first RGB) with the subgoal and step count drawn on it.
    pub fn frame(&mut self, (w, h, mut rgb): (usize, usize, Vec<u8>), subgoal: &str) {
        let t = self.t;
        if let Some((_, frames)) = self.video.as_mut() {
            caption(&mut rgb, w, h, &format!("t={t} {subgoal}"));
            frames.push((w, h, rgb));
        }
    }

    /// Flushes the JSONL and writes the video (and, when anchor teleports split the episode into
    /// segments, one `<stem>.segNN.mp4` per segment beside it); returns the files written.
    ///
    /// # Errors
    /// A message naming the file that could not be written.
    pub fn finish(mut self) -> Result<Vec<PathBuf>, String> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out
            .flush()
            .map_err(|e| format!("{}: {e}", self.jsonl.display()))?;
        let mut files = vec![self.jsonl.clone()];
        if let Some((path, frames)) = self.video.take()
            && !frames.is_empty()
        {
            crate::video::write_mp4(&path, &frames, VIDEO_FPS)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            files.push(path.clone());
            let mut cuts: Vec<usize> = self.segments.clone();
            cuts.retain(|&c| c > 0 && c < frames.len());
            if !cuts.is_empty() {
                cuts.insert(0, 0);
                cuts.push(frames.len());
                cuts.dedup();
                for (k, w) in cuts.windows(2).enumerate() {
                    let seg = path.with_extension(format!("seg{:02}.mp4", k + 1));
                    crate::video::write_mp4(&seg, &frames[w[0]..w[1]], VIDEO_FPS)
                        .map_err(|e| format!("{}: {e}", seg.display()))?;
                    files.push(seg);
                }
            }
        }
        Ok(files)
    }
}

/// Encodes top-row-first RGB as a PNG.
///
/// # Errors
/// The encoder's message.
pub fn png(w: usize, h: usize, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(::png::ColorType::Rgb);
        enc.set_depth(::png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A 5×7 glyph, one byte per row, bit 4 the leftmost column.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1E],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        ',' => [0, 0, 0, 0, 0x0C, 0x04, 0x08],
        '.' => [0, 0, 0, 0, 0, 0x0C, 0x0C],
        '_' => [0, 0, 0, 0, 0, 0, 0x1F],
        ':' => [0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0],
        '-' => [0, 0, 0, 0x1F, 0, 0, 0],
        '=' => [0, 0, 0x1F, 0, 0x1F, 0, 0],
        '/' => [0, 0x01, 0x02, 0x04, 0x08, 0x10, 0],
        '\'' => [0x0C, 0x04, 0x08, 0, 0, 0, 0],
        _ => [0; 7],
    }
}

/// Draws `text` in white on a dark band across the top of a `w × h` RGB frame, wrapped to the
/// frame's width (at most three lines).
pub fn caption(rgb: &mut [u8], w: usize, h: usize, text: &str) {
    let per_line = (w.saturating_sub(4) / 6).max(1);
    let chars: Vec<char> = text.chars().collect();
    let lines: Vec<&[char]> = chars.chunks(per_line).take(3).collect();
    let band = (lines.len() * 9 + 3).min(h);
    for y in 0..band {
        for x in 0..w {
            let i = (y * w + x) * 3;
            if let Some(px) = rgb.get_mut(i..i + 3) {
                for c in px {
                    *c /= 4;
                }
            }
        }
    }
    for (li, line) in lines.iter().enumerate() {
        for (ci, ch) in line.iter().enumerate() {
            let g = glyph(*ch);
            for (ry, row) in g.iter().enumerate() {
                for rx in 0..5 {
                    if row & (0x10 >> rx) == 0 {
                        continue;
                    }
                    let (x, y) = (2 + ci * 6 + rx, 2 + li * 9 + ry);
                    if x < w && y < h {
                        let i = (y * w + x) * 3;
                        if let Some(px) = rgb.get_mut(i..i + 3) {
                            px.copy_from_slice(&[255, 255, 255]);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_mode_videos_are_cut_into_segments_at_each_teleport() {
        let task = crate::starter::starter_tasks().expect("starter")[0].clone();
        let dir =
            cerebra_testkit::Scratch::new(&format!("cerebra-rollout-seg-{}", std::process::id()));
        let mut r = Rollout::create(&dir, "trial0", &task, 0, 1, true).expect("create");
        let frame = || (16, 16, vec![90u8; 16 * 16 * 3]);
        r.event(0, "start", "");
        for _ in 0..3 {
            r.frame(frame(), "pick(a)");
        }
        r.event(30, "restore", "");
        for _ in 0..2 {
            r.frame(frame(), "place(a)");
        }
        // Setup installs ffmpeg, so every machine the tests run on writes the videos.
        let files = r
            .finish()
            .expect("videos (setup installs ffmpeg into the cache)");
        let names: Vec<String> = files
            .iter()
            .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        assert_eq!(
            names,
            [
                "trial0.jsonl",
                "trial0.mp4",
                "trial0.seg01.mp4",
                "trial0.seg02.mp4"
            ]
        );
        let seg = files
            .iter()
            .find(|f| f.ends_with("trial0.seg01.mp4"))
            .unwrap();
        assert_eq!(crate::video::video_size(seg), Some((16, 16)));
    }

    #[test]
    fn captions_draw_inside_the_frame() {
        let (w, h) = (64, 32);
        let mut rgb = vec![200u8; w * h * 3];
        caption(
            &mut rgb,
            w,
            h,
            "pick(akita_black_bowl_1) and a long tail of text",
        );
        assert!(rgb.contains(&255));
        // Below the band the frame is untouched.
        assert!(rgb[(31 * w) * 3..].iter().all(|&c| c == 200));
        let png = png(w, h, &rgb).expect("png");
        assert_eq!(&png[1..4], b"PNG");
    }
}
