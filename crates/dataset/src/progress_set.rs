//! The System 2 progress set: clips of step executions with their instruction, labelled
//! `complete` or `incomplete` (RoboCerebra §3.2 trains the planner's progress monitor on them).
//!
//! From every finished attempt of a demonstration set, [`build`] writes one JSON line per clip
//! (`progress.jsonl`):
//! - every completed step's whole range, label `complete`, kind `success`;
//! - the same step cut at half its length, label `incomplete`, kind `truncated` (the step was
//!   under way but not done);
//! - the step System 1 failed (the last step of a failed attempt), label `incomplete`, kind
//!   `failed`, with System 1's reason.
//!
//! A clip is a frame range `[start, end)` of its attempt's trajectory; when the attempt has been
//! rendered ([`crate::render`]) the line names the video files the range refers to.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::DatasetError;
use crate::collect::finished;

/// One clip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clip {
    /// The variant.
    pub variant: String,
    /// The attempt.
    pub attempt: usize,
    /// 0-based step.
    pub step: usize,
    /// The step instruction.
    pub instruction: String,
    /// Its action type.
    pub action: String,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// `complete` or `incomplete`.
    pub label: String,
    /// `success`, `truncated` or `failed`.
    pub kind: String,
    /// System 1's reason for a failed step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Rendered videos of the attempt (relative to the demonstration set), when present.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub videos: Vec<String>,
}

/// Counts of a progress set.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ProgressSummary {
    /// Clips labelled complete.
    pub complete: usize,
    /// Truncated clips.
    pub truncated: usize,
    /// Failed clips.
    pub failed: usize,
    /// Clips with rendered videos.
    pub with_video: usize,
}

/// Builds the clips of the demonstration set `demos`.
///
/// # Errors
/// [`DatasetError`] naming a record that cannot be read.
pub fn build(demos: &Path) -> Result<Vec<Clip>, DatasetError> {
    let mut out = Vec::new();
    for (json, t) in finished(demos)? {
        let videos: Vec<String> = crate::render::CAMERAS
            .iter()
            .map(|(key, _)| crate::render::video_path(&json, key))
            .filter(|p| p.is_file())
            .map(|p| crate::suite::rel_id(demos, &p))
            .collect();
        for s in &t.steps {
            let clip = |start, end, label: &str, kind: &str, reason: Option<String>| Clip {
                variant: t.variant.clone(),
                attempt: t.attempt,
                step: s.index,
                instruction: s.instruction.clone(),
                action: s.action.clone(),
                start,
                end,
                label: label.into(),
                kind: kind.into(),
                reason,
                videos: videos.clone(),
            };
            if s.ok {
                out.push(clip(s.start, s.end, "complete", "success", None));
                let half = s.start + (s.end - s.start) / 2;
                if half > s.start {
                    out.push(clip(s.start, half, "incomplete", "truncated", None));
                }
            } else if s.end > s.start {
                out.push(clip(
                    s.start,
                    s.end,
                    "incomplete",
                    "failed",
                    s.reason.clone(),
                ));
            }
        }
    }
    Ok(out)
}

/// Writes `clips` as JSON lines to `path` (atomically); returns the counts.
///
/// # Errors
/// [`DatasetError`] naming the file.
pub fn write(path: &Path, clips: &[Clip]) -> Result<ProgressSummary, DatasetError> {
    let mut text = String::new();
    let mut sum = ProgressSummary::default();
    for c in clips {
        match c.kind.as_str() {
            "success" => sum.complete += 1,
            "truncated" => sum.truncated += 1,
            _ => sum.failed += 1,
        }
        if !c.videos.is_empty() {
            sum.with_video += 1;
        }
        text.push_str(
            &serde_json::to_string(c).map_err(|e| DatasetError::new(path, e.to_string()))?,
        );
        text.push('\n');
    }
    crate::write_atomic(path, text.as_bytes())?;
    Ok(sum)
}
