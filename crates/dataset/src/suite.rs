//! The variants of a suite: its task folders (`task.json` + BDDL, or case folders), found
//! recursively, named by their path relative to the suite root.

use std::path::{Path, PathBuf};

use cerebra_world::Task;

use crate::DatasetError;

/// One task folder of a suite.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Its folder relative to the suite root, `/`-separated (`train/Ideal/kitchen_3`).
    pub id: String,
    /// The folder.
    pub dir: PathBuf,
    /// The loaded task.
    pub task: Task,
}

/// Loads every task folder under `suite`, sorted by id.
///
/// # Errors
/// [`DatasetError`] when the folder holds no task, or a task fails to load (naming its file).
pub fn load(suite: &Path) -> Result<Vec<Variant>, DatasetError> {
    if !suite.is_dir() {
        return Err(DatasetError::new(suite, "no such suite folder"));
    }
    let mut out = Vec::new();
    for dir in cerebra_world::discover(suite) {
        let task =
            cerebra_world::load_any(&dir).map_err(|e| DatasetError::new(&dir, e.to_string()))?;
        out.push(Variant {
            id: rel_id(suite, &dir),
            dir,
            task,
        });
    }
    if out.is_empty() {
        return Err(DatasetError::new(
            suite,
            "no task folders (task.json) or case folders (goal.json + *.bddl) found",
        ));
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(out)
}

/// `dir` relative to `root`, `/`-separated (the folder name when `dir` is the root itself).
pub fn rel_id(root: &Path, dir: &Path) -> String {
    let rel = dir.strip_prefix(root).unwrap_or(dir);
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.is_empty() {
        dir.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    } else {
        parts.join("/")
    }
}
