//! `cerebra bench render`: what each [`MeshDetail`] costs and how far its images stray from the
//! full-detail render, on one task's scene.
//!
//! For each level the task's cameras are rendered from the same states (the init state, and the
//! state after a fixed arm motion, so the arm's links are seen in two poses), and each frame is
//! compared with the full-detail frame of the same camera and state: the mean absolute difference
//! over every pixel and channel, in 0–255 units. Render time is the mean over repeated renders of
//! those frames, on one thread.

use std::time::Instant;

use cerebra_sim::{MeshDetail, ObjKind, RenderSettings, Renderer};
use serde::Serialize;

use crate::{CompiledTask, EnvError};

/// One level's figures on one scene.
#[derive(Debug, Clone, Serialize)]
pub struct DetailFigures {
    /// The level.
    pub detail: String,
    /// Triangles drawn (visual meshes).
    pub triangles: usize,
    /// Mean render time of one frame, milliseconds.
    pub ms_per_frame: f64,
    /// Mean absolute difference from the full-detail frames, 0–255, over every frame.
    pub mad: f64,
    /// The largest mean absolute difference of one frame.
    pub mad_max: f64,
}

/// What one scene measured.
#[derive(Debug, Clone, Serialize)]
pub struct SceneFigures {
    /// The task's name.
    pub task: String,
    /// Image side in pixels.
    pub size: usize,
    /// Cameras rendered.
    pub cameras: Vec<String>,
    /// One entry per level, full detail first.
    pub levels: Vec<DetailFigures>,
}

/// The cameras compared: LIBERO's two observation cameras where the scene has them.
const CAMERAS: [&str; 2] = ["agentview", "robot0_eye_in_hand"];

/// Measures `levels` on the task called `name` (full detail is
/// always measured first, as the reference) from
/// its reset with `row`, at `size`² with [`RenderSettings::fast`]'s other settings; each frame
/// is rendered `repeats` times for its time.
///
/// # Errors
/// [`EnvError`] when the reset or a render fails.
pub fn measure(
    name: &str,
    task: &CompiledTask,
    row: &[f64],
    size: usize,
    levels: &[MeshDetail],
    repeats: usize,
) -> Result<SceneFigures, EnvError> {
    let cameras: Vec<(String, usize)> = CAMERAS
        .iter()
        .filter_map(|c| {
            task.model
                .require(ObjKind::Camera, c)
                .ok()
                .map(|id| (c.to_string(), id))
        })
        .collect();
    let states = states(task, row)?;
    let mut order = vec![MeshDetail::Full];
    order.extend(levels.iter().copied().filter(|d| *d != MeshDetail::Full));
    let mut reference: Vec<Vec<u8>> = Vec::new();
    let mut out = Vec::new();
    for detail in order {
        let settings = RenderSettings::fast().with_detail(detail);
        let mut sim = task.reset(0, Some(row))?;
        let mut renderer = Renderer::new(sim.model(), size, size, settings, false)?;
        let (mut frames, mut seconds, mut renders) = (Vec::new(), 0.0, 0usize);
        for state in &states {
            sim.set_flat_state(state)?;
            for &(_, cam) in &cameras {
                renderer.render(&mut sim, cam)?;
                frames.push(renderer.rgb().to_vec());
                let t = Instant::now();
                for _ in 0..repeats {
                    renderer.render(&mut sim, cam)?;
                }
                seconds += t.elapsed().as_secs_f64();
                renders += repeats;
            }
        }
        if detail == MeshDetail::Full {
            reference = frames.clone();
        }
        let mads: Vec<f64> = frames
            .iter()
            .zip(&reference)
            .map(|(a, b)| mean_abs_diff(a, b))
            .collect();
        out.push(DetailFigures {
            detail: detail.name().to_string(),
            triangles: renderer.mesh_counts().drawn,
            ms_per_frame: 1e3 * seconds / renders.max(1) as f64,
            mad: mads.iter().sum::<f64>() / mads.len().max(1) as f64,
            mad_max: mads.iter().copied().fold(0.0, f64::max),
        });
    }
    Ok(SceneFigures {
        task: name.to_string(),
        size,
        cameras: cameras.into_iter().map(|(c, _)| c).collect(),
        levels: out,
    })
}

/// The init state, and the state after 40 control steps of a fixed arm motion from it.
fn states(task: &CompiledTask, row: &[f64]) -> Result<Vec<Vec<f64>>, EnvError> {
    let (mut sim, mut ctl) = task.reset_with_controller(0, Some(row))?;
    let first = sim.flat_state();
    for k in 0..40 {
        let a = if k < 20 {
            [0.6, 0.3, -0.4, 0.0, 0.0, 0.3, -1.0]
        } else {
            [-0.3, 0.5, 0.0, 0.2, 0.0, 0.0, 1.0]
        };
        ctl.step(&mut sim, &a);
    }
    Ok(vec![first, sim.flat_state()])
}

/// Mean absolute difference of two images, 0–255 (1.0 is one unit per channel on average).
pub fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return f64::NAN;
    }
    let sum: u64 = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| u64::from(x.abs_diff(y)))
        .sum();
    sum as f64 / a.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_abs_diff_counts_every_channel() {
        assert_eq!(mean_abs_diff(&[0, 0, 0, 0], &[4, 0, 0, 0]), 1.0);
        assert_eq!(mean_abs_diff(&[10, 20], &[10, 20]), 0.0);
        assert!(mean_abs_diff(&[1], &[1, 2]).is_nan());
    }
}
