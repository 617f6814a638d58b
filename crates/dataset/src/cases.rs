//! Successful trajectories as RoboCerebraBench case folders, and their round trip.
//!
//! # Layout
//! The released evaluator reads only `data/demo_1` of a case's `demo.hdf5` and takes every step's
//! anchor state as `states[start]` of that demo, so the ten demonstrations of a variant cannot
//! share one case folder. Each successful trajectory becomes a case folder of its own:
//!
//! ```text
//! <cases>/<TaskType>/<task id>_demo<NN>/      NN = 01, 02, … in attempt order
//!   <SCENE>_TABLESCENE_<instruction>.bddl     the variant's scene
//!   goal.json                                 per-step key transitions (new format)
//!   task_description.txt                      Task:, then Step: / [start, end] / Related Objects:
//!   task_description.json
//!   demo.hdf5                                 data/demo_1/{states (T, 1+nq+nv), actions (T, 7)}
//!   cerebra_task.json                         the task spec sidecar (anchors = the frame ranges)
//!   cerebra_demo.json                         the trajectory record (attempt, seed, verdicts)
//! ```
//!
//! A step's `[start, end]` is the half-open frame range `[start, end)` of the recorded trajectory:
//! `end` is the next step's `start` (the ten settle steps belong to step 1, which starts at 0), so
//! `states[start]` is exactly the state System 1 began the step in.
//!
//! # Round trip
//! [`verify_case`] reloads a case folder through the case-folder importer, checks that its
//! `[start, end]` lines are the recorded ones, replays `actions` from `states[0]` in the physical
//! backend (comparing every replayed state with the stored one), loads the last stored state and
//! steps its action, and compares the static goal predicates of both with the values recorded at
//! collection time.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cerebra_bench::backend::compose;
use cerebra_world::demo::{DEMO_FILE, Demo};
use cerebra_world::{Anchor, Task, case_folder};
use serde::{Deserialize, Serialize};

use crate::DatasetError;
use crate::collect::{
    PredicateValue, Trajectory, backend, demo_path, finished, read_predicates, static_goals,
};

/// The trajectory record's name in a case folder.
pub const CASE_DEMO: &str = "cerebra_demo.json";

/// The folder under a demonstration set where the variant's task is kept (`task.json` + BDDL).
pub fn task_dir(demos: &Path, variant: &str) -> PathBuf {
    crate::collect::variant_dir(demos, variant).join("task")
}

/// Loads the task kept for `variant` in a demonstration set.
///
/// # Errors
/// [`DatasetError`] naming the task file.
pub fn load_task(demos: &Path, variant: &str) -> Result<Task, DatasetError> {
    let d = task_dir(demos, variant);
    Task::load(&d).map_err(|e| DatasetError::new(&d, e.to_string()))
}

/// The task with the trajectory's frame ranges as anchors and its demonstration attached.
pub fn task_with_demo(task: &Task, t: &Trajectory, demo: Demo) -> Task {
    let mut task = task.clone();
    task.spec.anchors = t
        .steps
        .iter()
        .map(|s| Anchor {
            start: s.start as u64,
            end: s.end as u64,
        })
        .collect();
    task.demo = Some(Arc::new(demo));
    task
}

/// One case folder written.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseWritten {
    /// The case folder.
    pub dir: PathBuf,
    /// The variant.
    pub variant: String,
    /// The attempt it holds.
    pub attempt: usize,
    /// Its frames.
    pub frames: usize,
}

/// Writes the first `per_variant` successful trajectories of every variant of the demonstration
/// set `demos` as case folders under `cases` (an existing case folder is rewritten).
///
/// # Errors
/// [`DatasetError`] naming the file that could not be read or written.
pub fn export_cases(
    demos: &Path,
    cases: &Path,
    per_variant: usize,
) -> Result<Vec<CaseWritten>, DatasetError> {
    let mut out = Vec::new();
    let mut count: std::collections::BTreeMap<String, usize> = Default::default();
    for (json, t) in finished(demos)? {
        if !t.success {
            continue;
        }
        let n = count.entry(t.variant.clone()).or_default();
        if *n >= per_variant {
            continue;
        }
        *n += 1;
        let task = load_task(demos, &t.variant)?;
        let h5 = demo_path(&json);
        let demo = Demo::read(&h5).map_err(|e| DatasetError::new(&h5, e.to_string()))?;
        let frames = demo.states.rows();
        let task = task_with_demo(&task, &t, demo);
        let dir = cases
            .join(task.spec.task_type.dir_name())
            .join(format!("{}_demo{:02}", task.spec.id, n));
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .map_err(|e| DatasetError::new(&dir, format!("cannot replace: {e}")))?;
        }
        case_folder::export(&task, &dir)
            .map_err(|e| DatasetError::new(&dir, format!("cannot write: {e}")))?;
        let mut j =
            serde_json::to_string_pretty(&t).map_err(|e| DatasetError::new(&dir, e.to_string()))?;
        j.push('\n');
        crate::write_atomic(&dir.join(CASE_DEMO), j.as_bytes())?;
        out.push(CaseWritten {
            dir,
            variant: t.variant.clone(),
            attempt: t.attempt,
            frames,
        });
    }
    Ok(out)
}

/// The result of one round trip.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoundTrip {
    /// What was checked (a case folder, a LeRobot episode).
    pub source: String,
    /// Frames.
    pub frames: usize,
    /// The step ranges read back equal the recorded ones.
    pub ranges_match: bool,
    /// Largest |replayed − stored| over every state value of every frame.
    pub max_state_diff: f64,
    /// The predicates recorded at collection time.
    pub recorded: Vec<PredicateValue>,
    /// After replaying every action from the first state.
    pub replayed: Vec<PredicateValue>,
    /// After loading the last state and stepping its action (`None` without stored states).
    pub from_state: Option<Vec<PredicateValue>>,
    /// The actions are stored exactly as stepped (float64), so replaying them must reach the
    /// recorded predicates. LeRobot stores actions as float32: replaying the rounded actions is
    /// reported but not required (contacts amplify the rounding), and the loaded states decide.
    pub actions_exact: bool,
}

impl RoundTrip {
    /// The ranges match, the loaded last state reaches the recorded final predicates, and so does
    /// the replay of exactly stored actions.
    pub fn ok(&self) -> bool {
        self.ranges_match
            && (!self.actions_exact || self.replayed == self.recorded)
            && self.from_state.as_ref().is_none_or(|s| *s == self.recorded)
    }
}

/// Replays `actions` from `first` in the physical backend of `task`; returns the final predicate
/// values and the largest difference from `states` (when given, one stored state per action).
///
/// # Errors
/// [`DatasetError`] naming `source` when the scene cannot be built or the replay breaks.
pub fn replay(
    task: &Task,
    home: &Path,
    source: &Path,
    first: &[f64],
    actions: &[[f64; 7]],
    states: Option<&[Vec<f64>]>,
) -> Result<(Vec<PredicateValue>, f64), DatasetError> {
    let scene = compose(task, home).map_err(|e| DatasetError::new(source, e.to_string()))?;
    let mut b = backend(task, scene);
    b.start_at_row(Some(first))
        .map_err(|e| DatasetError::new(source, e.message))?;
    let mut max_diff: f64 = 0.0;
    for (i, a) in actions.iter().enumerate() {
        if let Some(s) = states.and_then(|s| s.get(i)) {
            let now = b
                .flat_state()
                .map_err(|e| DatasetError::new(source, e.message))?;
            for (x, y) in now.iter().zip(s) {
                max_diff = max_diff.max((x - y).abs());
            }
        }
        b.step_action(*a)
            .map_err(|e| DatasetError::new(source, format!("frame {i}: {e}")))?;
    }
    Ok((read_predicates(&b, &static_goals(task)), max_diff))
}

/// The round trip of one case folder (see the module docs).
///
/// # Errors
/// [`DatasetError`] naming the case folder's file at fault.
pub fn verify_case(dir: &Path, home: &Path) -> Result<RoundTrip, DatasetError> {
    let task = cerebra_world::load_any(dir).map_err(|e| DatasetError::new(dir, e.to_string()))?;
    let rec = Trajectory::read(&dir.join(CASE_DEMO))?;
    let h5 = dir.join(DEMO_FILE);
    let demo = Demo::read(&h5).map_err(|e| DatasetError::new(&h5, e.to_string()))?;
    let ranges: Vec<(u64, u64)> = task.spec.anchors.iter().map(|a| (a.start, a.end)).collect();
    let recorded_ranges: Vec<(u64, u64)> = rec
        .steps
        .iter()
        .map(|s| (s.start as u64, s.end as u64))
        .collect();
    let states: Vec<Vec<f64>> = (0..demo.states.rows())
        .filter_map(|i| demo.states.row(i).map(<[f64]>::to_vec))
        .collect();
    let actions: Vec<[f64; 7]> = (0..demo.actions.rows())
        .filter_map(|i| demo.actions.row(i).and_then(|r| r.try_into().ok()))
        .collect();
    let first = states
        .first()
        .ok_or_else(|| DatasetError::new(&h5, "the demonstration has no frames"))?;
    let (replayed, max_state_diff) = replay(&task, home, dir, first, &actions, Some(&states))?;
    let (last_s, last_a) = (&states[states.len() - 1], actions[actions.len() - 1]);
    let (from_state, _) = replay(&task, home, dir, last_s, &[last_a], None)?;
    Ok(RoundTrip {
        source: dir.display().to_string(),
        frames: states.len(),
        ranges_match: ranges == recorded_ranges,
        max_state_diff,
        recorded: rec.final_predicates,
        replayed,
        from_state: Some(from_state),
        actions_exact: true,
    })
}

/// Every case folder under `cases` (sorted).
pub fn case_dirs(cases: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = cerebra_world::discover(cases)
        .into_iter()
        .filter(|d| d.join(CASE_DEMO).is_file())
        .collect();
    v.sort();
    v
}
