//! Camera observations from recorded states (robomimic's states-to-observations step): every
//! frame's flat state is loaded into the scene (fixtures from the [`ANCHOR_SEED`] reset, as at
//! collection) and the agentview and wrist cameras are rendered, then written as mp4 through the
//! `ffmpeg` program, beside the attempt: `attempt-<k>.image.mp4` (agentview) and
//! `attempt-<k>.wrist_image.mp4` (`robot0_eye_in_hand`), upright (top row first), at the control
//! rate (20 fps).
//!
//! Rendering is the expensive part of a dataset (software GL here costs about 75–150 ms a frame),
//! so it is sharded: attempt `j` of the sorted list belongs to shard `j mod n`. A video is written
//! to a temporary name and renamed, and an attempt whose videos exist is skipped, so shards can be
//! rerun and retried anywhere.

use std::path::{Path, PathBuf};
use std::time::Instant;

use cerebra_bench::backend::{ANCHOR_SEED, compose};
use cerebra_bench::run::Shard;
use cerebra_bench::video::Mp4Writer;
use cerebra_sim::{ObjKind, RenderSettings, Renderer};
use cerebra_world::demo::Demo;
use serde::{Deserialize, Serialize};

use crate::DatasetError;
use crate::collect::{Trajectory, demo_path, finished};

/// The rendered cameras: (LeRobot feature key suffix, MuJoCo camera).
pub const CAMERAS: [(&str, &str); 2] = [
    ("image", "agentview"),
    ("wrist_image", "robot0_eye_in_hand"),
];

/// The control rate, frames per second.
pub const FPS: u32 = 20;

/// Settings of a render run.
#[derive(Debug, Clone)]
pub struct RenderConfig {
    /// The cache root.
    pub home: PathBuf,
    /// The demonstration set.
    pub demos: PathBuf,
    /// This worker's shard. Default `0/1`.
    pub shard: Shard,
    /// Image side in pixels. Default 256 (LIBERO's).
    pub size: usize,
    /// Render failed attempts too (for the progress set's incomplete clips). Default off.
    pub failed: bool,
    /// Render at most this many attempts of the shard (after skipping finished ones).
    pub limit: Option<usize>,
    /// How images are rendered (default: the fast settings at their mesh detail).
    pub settings: RenderSettings,
    /// Threads rendering at once, each its own attempts. Default: every core.
    pub workers: usize,
    /// Hide the progress bar.
    pub quiet: bool,
}

/// What a render run did.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RenderSummary {
    /// Attempts of this shard.
    pub shard_attempts: usize,
    /// Skipped because their videos exist.
    pub skipped: usize,
    /// Rendered now.
    pub rendered: usize,
    /// Frames rendered now, per camera.
    pub frames: usize,
    /// Camera images rendered now (frames × cameras).
    pub images: usize,
    /// Seconds spent rendering (state loads and GL), excluding video encoding, summed over the
    /// workers.
    pub render_s: f64,
    /// Seconds spent encoding videos, summed over the workers.
    pub encode_s: f64,
    /// Threads that rendered.
    #[serde(default)]
    pub workers: usize,
    /// Wall seconds of the run.
    pub wall_s: f64,
    /// Image side.
    pub size: usize,
    /// The mesh detail level the images were rendered at (`full` is the assets' own meshes).
    #[serde(default)]
    pub mesh_detail: String,
    /// Whether MuJoCo's shadows and multisampling were on (LIBERO's look).
    #[serde(default)]
    pub libero_look: bool,
    /// Errors, naming the attempt.
    pub errors: Vec<String>,
}

impl RenderSummary {
    /// Camera images per second of one worker's rendering time.
    pub fn images_per_s(&self) -> f64 {
        self.images as f64 / self.render_s.max(1e-9)
    }

    /// Frames (all cameras of one time step) per second of wall time.
    pub fn frames_per_s(&self) -> f64 {
        self.frames as f64 / self.wall_s.max(1e-9)
    }
}

/// The mesh detail level the videos of `demos` were rendered at, from the `render-*.json`
/// reports `cerebra render` leaves there: the level's name, `mixed` when runs differ, `None`
/// when no report names one.
pub fn rendered_detail(demos: &Path) -> Option<String> {
    let mut levels = std::collections::BTreeSet::new();
    for e in std::fs::read_dir(demos).ok()?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !(name.starts_with("render-") && name.ends_with(".json")) {
            continue;
        }
        let v: serde_json::Value = std::fs::read_to_string(e.path())
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())?;
        if let Some(d) = v["summary"]["mesh_detail"]
            .as_str()
            .filter(|d| !d.is_empty())
        {
            levels.insert(d.to_string());
        }
    }
    match levels.len() {
        0 => None,
        1 => levels.pop_first(),
        _ => Some("mixed".into()),
    }
}

/// The video of camera `key` of the attempt whose record is `json`.
pub fn video_path(json: &Path, key: &str) -> PathBuf {
    let stem = json
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    json.with_file_name(format!("{stem}.{key}.mp4"))
}

/// Renders the attempts of the configured shard.
///
/// # Errors
/// [`DatasetError`] when the demonstration set cannot be read; a failing attempt is recorded
/// in [`RenderSummary::errors`] and the run goes on.
pub fn render(cfg: &RenderConfig) -> Result<RenderSummary, DatasetError> {
    let t0 = Instant::now();
    let all: Vec<(PathBuf, Trajectory)> = finished(&cfg.demos)?
        .into_iter()
        .filter(|(_, t)| t.frames > 0 && (t.success || cfg.failed))
        .enumerate()
        .filter(|(j, _)| j % cfg.shard.count == cfg.shard.index)
        .map(|(_, x)| x)
        .collect();
    let mut sum = RenderSummary {
        shard_attempts: all.len(),
        size: cfg.size,
        mesh_detail: cfg.settings.detail.name().to_string(),
        libero_look: cfg.settings.has_libero_effects(),
        ..RenderSummary::default()
    };
    let todo: Vec<&(PathBuf, Trajectory)> = all
        .iter()
        .filter(|(json, _)| !CAMERAS.iter().all(|(k, _)| video_path(json, k).is_file()))
        .collect();
    sum.skipped = all.len() - todo.len();
    let todo: Vec<_> = todo
        .into_iter()
        .take(cfg.limit.unwrap_or(usize::MAX))
        .collect();
    let frames_total: usize = todo.iter().map(|(_, t)| t.frames).sum();
    let bar = cerebra_bench::progress::counter(frames_total as u64, "frames", cfg.quiet);
    // Each worker renders every `workers`-th attempt with renderers of its own (GL contexts
    // belong to the thread that made them).
    let workers = cfg.workers.clamp(1, todo.len().max(1));
    let parts: Vec<RenderSummary> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let (todo, bar) = (&todo, &bar);
                scope.spawn(move || {
                    let mut part = RenderSummary::default();
                    for (json, t) in todo.iter().skip(w).step_by(workers) {
                        match render_one(cfg, json, t, bar, &mut part) {
                            Ok(()) => part.rendered += 1,
                            Err(e) => part.errors.push(e.to_string()),
                        }
                    }
                    part
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| RenderSummary {
                    errors: vec!["a render worker stopped on a panic".into()],
                    ..RenderSummary::default()
                })
            })
            .collect()
    });
    for p in parts {
        sum.rendered += p.rendered;
        sum.frames += p.frames;
        sum.images += p.images;
        sum.render_s += p.render_s;
        sum.encode_s += p.encode_s;
        sum.errors.extend(p.errors);
    }
    sum.workers = workers;
    bar.finish_and_clear();
    sum.wall_s = t0.elapsed().as_secs_f64();
    Ok(sum)
}

fn render_one(
    cfg: &RenderConfig,
    json: &Path,
    t: &Trajectory,
    bar: &indicatif::ProgressBar,
    sum: &mut RenderSummary,
) -> Result<(), DatasetError> {
    let task = crate::cases::load_task(&cfg.demos, &t.variant)?;
    let h5 = demo_path(json);
    let demo = Demo::read(&h5).map_err(|e| DatasetError::new(&h5, e.to_string()))?;
    let scene = compose(&task, &cfg.home).map_err(|e| DatasetError::new(json, e.to_string()))?;
    let first = demo
        .states
        .row(0)
        .ok_or_else(|| DatasetError::new(&h5, "no frames"))?;
    let mut sim = scene
        .reset(ANCHOR_SEED, Some(first))
        .map_err(|e| DatasetError::new(json, format!("reset: {e}")))?;
    let settings = cfg.settings;
    let mut cams = Vec::new();
    for (key, name) in CAMERAS {
        let id = scene
            .model
            .id(ObjKind::Camera, name)
            .ok_or_else(|| DatasetError::new(json, format!("the scene has no camera '{name}'")))?;
        let r = Renderer::new(&scene.model, cfg.size, cfg.size, settings, false)
            .map_err(|e| DatasetError::new(json, format!("renderer: {e}")))?;
        let path = video_path(json, key);
        let tmp = path.with_extension("part.mp4");
        let enc = Mp4Writer::start(&tmp, cfg.size, cfg.size, FPS)
            .map_err(|e| DatasetError::new(&path, e))?;
        cams.push((id, r, enc, tmp, path));
    }
    let t_render = Instant::now();
    let mut enc_s = 0.0;
    for i in 0..demo.states.rows() {
        let row = demo.states.row(i).unwrap_or_default();
        sim.set_flat_state(row)
            .map_err(|e| DatasetError::new(&h5, format!("frame {i}: {e}")))?;
        for (id, r, enc, _, path) in cams.iter_mut() {
            r.render(&mut sim, *id)
                .map_err(|e| DatasetError::new(json, format!("frame {i}: render: {e}")))?;
            let t = Instant::now();
            enc.frame(r.rgb()).map_err(|e| DatasetError::new(path, e))?;
            enc_s += t.elapsed().as_secs_f64();
        }
        bar.inc(1);
    }
    sum.render_s += t_render.elapsed().as_secs_f64() - enc_s;
    sum.frames += demo.states.rows();
    sum.images += demo.states.rows() * cams.len();
    let t_enc = Instant::now();
    for (_, _, enc, tmp, path) in cams {
        enc.finish().map_err(|e| DatasetError::new(&path, e))?;
        std::fs::rename(&tmp, &path)
            .map_err(|e| DatasetError::new(&path, format!("cannot rename: {e}")))?;
    }
    sum.encode_s += enc_s + t_enc.elapsed().as_secs_f64();
    Ok(())
}
