//! The symbolic side of Cerebra: task specs, RoboCerebraBench case folders, the discrete world state,
//! predicates and skill operators. Nothing here links a simulator.
//!
//! # Overview
//! - [`TaskSpec`] / [`Task`]: the versioned task format (`task.json` + a BDDL scene), with
//!   [`Task::check`] running the symbolic verification loop.
//! - [`case_folder`]: import and export of RoboCerebraBench case folders; [`demo`]: their
//!   `demo.hdf5` (pure-Rust HDF5, read and write), whose states at the step start frames are the
//!   anchor states ([`Task::anchor_source`] says whether a task has them or replays symbolically).
//! - [`Scene`]: the facts a BDDL file gives the world; [`SceneInfo`]: static knowledge derived from it.
//! - [`WorldState`]: where each object is, what is open, on or held; [`WorldState::apply`] runs a
//!   [`Skill`] (one of 12 [`ActionType`]s), [`WorldState::eval`] a [`Predicate`].
//! - [`ground`]: step text (call syntax, Cerebra's phrasing, RoboCerebraBench's and LIBERO's
//!   step strings) to a [`Skill`] of the scene, or a [`GroundError`].
//! - [`View`]: what a planner can see (objects in closed containers are absent).
//! - [`Monitor`]: RoboCerebra's ordered per-object goal monitor.
//!
//! ```
//! use cerebra_world::{Scene, SceneInfo, Skill, WorldState, Predicate};
//! let scene = Scene::parse("(define (problem p)
//!   (:regions (a_region (:target kitchen_table)) (top_region (:target wooden_cabinet_1)))
//!   (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet)
//!   (:objects ketchup_1 - ketchup)
//!   (:init (In ketchup_1 wooden_cabinet_1_top_region)))")?;
//! let info = SceneInfo::new(&scene);
//! let mut s = WorldState::from_scene(&scene, &info)?;
//! assert!(!s.visible(&info, "ketchup_1"));
//! s.apply(&info, &Skill::parse("open(wooden_cabinet_1_top_region)")?)?;
//! s.apply(&info, &Skill::parse("pick(ketchup_1)")?)?;
//! assert!(s.eval(&info, &Predicate::Pick("ketchup_1".into())));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # What this crate does not do
//! No physics, rendering or MuJoCo. The symbolic backend's anchors are computed by replaying the
//! canonical plan ([`Task::anchors`]); the demonstration's MuJoCo anchor states ([`demo`],
//! [`Task::anchor_states`]) are read and carried for the physical backend, not interpreted here.

pub mod case_folder;
pub mod catalog;
pub mod demo;
mod error;
mod ground;
mod monitor;
mod predicate;
mod scene;
mod skill;
mod spec;
mod state;

pub use error::{
    GroundError, GroundReason, PredicateError, SceneError, SkillError, SkillParseError, TaskError,
};
pub use ground::ground;
pub use monitor::{Facts, GoalEntry, GoalItem, Monitor, StateFacts};
pub use predicate::Predicate;
pub use scene::{Atom, Region, Scene, WORKSPACES};
pub use skill::{ActionType, Skill};
pub use spec::{
    Anchor, AnchorSource, Disturbance, MemoryNotes, Mismatch, QaItem, QaQuery, SceneEvent, Step,
    StepGoal, StepMode, TASK_SCHEMA, Task, TaskSpec, TaskType, Trigger, Who, apply_fixed_event,
    key_id, task_key,
};
pub use state::{Loc, RegionInfo, SceneInfo, View, WorldState};

/// Loads a task from a Cerebra task folder (`task.json`) or a RoboCerebraBench case folder.
///
/// # Errors
/// [`TaskError`] naming the file and line.
pub fn load_any(dir: &std::path::Path) -> Result<Task, TaskError> {
    if dir.join("task.json").is_file() {
        Task::load(dir)
    } else if case_folder::is_case_folder(dir) {
        case_folder::import(dir, None).map(|i| i.task)
    } else {
        Err(TaskError::new(
            dir,
            "neither a task folder (task.json) nor a case folder (goal.json + *.bddl)",
        ))
    }
}

/// Finds task folders under `root` (itself, or any descendant holding `task.json` or a case folder),
/// in sorted path order.
pub fn discover(root: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    fn walk(d: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        if d.join("task.json").is_file() || case_folder::is_case_folder(d) {
            out.push(d.to_path_buf());
            return;
        }
        let Ok(rd) = std::fs::read_dir(d) else { return };
        let mut subs: Vec<_> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        subs.sort();
        for s in subs {
            walk(&s, out);
        }
    }
    walk(root, &mut out);
    out
}
