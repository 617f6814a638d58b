//! Demonstrations and datasets: the scripted System 1's GT-plan demonstrations recorded in
//! physics, RoboCerebraBench case folders with `demo.hdf5`, the System 2 progress set, camera
//! observations rendered from recorded states, and the suite statistics of the paper's Fig. 3.
//!
//! Principal pieces:
//! - [`collect`]: `cerebra collect` — parallel, resumable collection of states and actions
//!   ([`collect::Trajectory`] records beside robomimic-layout HDF5 files);
//! - [`cases`]: successful trajectories as case folders (one case per trajectory, so that the
//!   evaluator's `demo_1` is the trajectory the `[start, end]` ranges describe) and the round
//!   trip that reloads them and replays them in the physical backend;
//! - [`render`]: `cerebra render` — agentview and wrist videos from the recorded states, sharded;
//! - `lerobot` (feature `lerobot`): the LeRobot v3.0 dataset and its round trip, with
//!   `feature_stats` (per-episode and dataset statistics, images included);
//! - [`progress_set`]: the System 2 progress set (step clips labelled complete or incomplete);
//! - [`stats`] and [`plot`]: `cerebra stats` — steps per task, action-category frequencies,
//!   categories per task and trajectory lengths, as tables and SVG/PNG plots.
//!
//! What it does not do: train anything, or write RLDS.
//!
//! ```
//! use std::path::Path;
//!
//! use cerebra_dataset::stats::suite_stats;
//! use cerebra_dataset::suite::Variant;
//!
//! // Fig. 3's figures for the built-in starter suite, its tasks placed under `test/`.
//! let variants: Vec<Variant> = cerebra_bench::starter::starter_tasks()?
//!     .into_iter()
//!     .map(|task| Variant {
//!         id: format!("test/{}", task.dir.display()),
//!         dir: task.dir.clone(),
//!         task,
//!     })
//!     .collect();
//! let s = suite_stats(Path::new("starter"), &variants);
//! assert_eq!((s.tasks, s.test_tasks, s.unsplit_tasks), (variants.len(), variants.len(), 0));
//! // All 12 action categories are listed, and every GT plan step is counted under one of them.
//! assert_eq!(s.action_types.len(), 12);
//! let steps: usize = variants.iter().map(|v| v.task.spec.steps.len()).sum();
//! assert_eq!(s.action_types.values().sum::<usize>(), steps);
//! assert!(s.min_steps as f64 <= s.mean_steps && s.mean_steps <= s.max_steps as f64);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cases;
pub mod collect;
#[cfg(feature = "lerobot")]
pub mod feature_stats;
#[cfg(feature = "lerobot")]
pub mod lerobot;
pub mod plot;
pub mod progress_set;
pub mod render;
pub mod stats;
pub mod suite;

use std::path::{Path, PathBuf};

/// A dataset file or folder could not be read or written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct DatasetError {
    /// The file or folder at fault.
    pub path: PathBuf,
    /// What is wrong.
    pub message: String,
}

impl DatasetError {
    /// An error about `path`.
    pub fn new(path: &Path, message: impl Into<String>) -> DatasetError {
        DatasetError {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
///
/// # Errors
/// [`DatasetError`] naming the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DatasetError> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)
            .map_err(|e| DatasetError::new(d, format!("cannot create: {e}")))?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes)
        .map_err(|e| DatasetError::new(&tmp, format!("cannot write: {e}")))?;
    std::fs::rename(&tmp, path).map_err(|e| DatasetError::new(path, format!("cannot rename: {e}")))
}
