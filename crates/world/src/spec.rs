//! The task spec: Cerebra's versioned on-disk format for one task.
//!
//! # Layout
//! A task is a folder holding `task.json` and the BDDL scene it names (by default `scene.bddl`):
//!
//! ```text
//! <task>/
//!   task.json     # {"schema": "cerebra.task/1", ...}, specified by [`TaskSpec`]
//!   scene.bddl    # the LIBERO BDDL scene: objects, fixtures, regions, :init, and the final :goal
//! ```
//!
//! `task.json` fields (unknown fields are rejected, so typos surface):
//! - `schema`: `"cerebra.task/1"`.
//! - `id`: a unique name; `task_type`: one of the six RoboCerebra types (`Ideal`, `Memory_Execution`,
//!   `Memory_Exploration`, `Mix`, `Observation_Mismatching`, `Random_Disturbance`).
//! - `instruction`: the high-level instruction; `scene`: the BDDL file name.
//! - `steps`: ordered; each has `instruction` (natural language), `skill` (canonical call, see
//!   [`crate::skill`]), `goals` (its key state transitions, each `{"object", "pred"}`, the goal.json
//!   key and predicate words), `related_objects`, and `mode` (`execute` or `explore`).
//! - `disturbances`: scene events with a trigger (see [`Disturbance`]).
//! - `memory`: `hidden_objects`, `exploration_targets` (the parts worth searching), `cues`.
//! - `mismatch`: for Observation Mismatching, what the instruction gets wrong.
//! - `videoqa`: authored binary questions (more are generated from each episode's predicate log).
//! - `anchors`: per-step `[start, end]` frames in a demonstration (from `task_description.txt`).
//!
//! The BDDL `:goal` is the task's final condition: the symbolic planner plans towards it, the GT plan
//! is `steps`, and success is judged on the step goals (the key transitions), as RoboCerebra does.

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::demo::{AnchorStates, DEMO_FILE, Demo, DemoError};
use crate::error::TaskError;
use crate::monitor::{GoalEntry, GoalItem, Monitor};
use crate::predicate::Predicate;
use crate::scene::Scene;
use crate::skill::Skill;
use crate::state::{Loc, SceneInfo, WorldState};

/// The schema tag of `task.json`.
pub const TASK_SCHEMA: &str = "cerebra.task/1";

/// The six RoboCerebra task types, in the released evaluator's default order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum TaskType {
    /// Everything as annotated.
    #[serde(rename = "Ideal")]
    Ideal,
    /// Act on facts observed earlier, after the cue is gone.
    #[serde(rename = "Memory_Execution")]
    MemoryExecution,
    /// The target is hidden in one of several closed containers.
    #[serde(rename = "Memory_Exploration")]
    MemoryExploration,
    /// Observation mismatching plus random disturbance.
    #[serde(rename = "Mix")]
    Mix,
    /// The instruction assumes what the scene contradicts.
    #[serde(rename = "Observation_Mismatching")]
    ObservationMismatching,
    /// Objects are displaced during the episode.
    #[serde(rename = "Random_Disturbance")]
    RandomDisturbance,
}

impl TaskType {
    /// All six, in RoboCerebra's order.
    pub const ALL: [TaskType; 6] = [
        TaskType::Ideal,
        TaskType::MemoryExecution,
        TaskType::MemoryExploration,
        TaskType::Mix,
        TaskType::ObservationMismatching,
        TaskType::RandomDisturbance,
    ];

    /// The directory name (`Memory_Execution`).
    pub fn dir_name(self) -> &'static str {
        match self {
            TaskType::Ideal => "Ideal",
            TaskType::MemoryExecution => "Memory_Execution",
            TaskType::MemoryExploration => "Memory_Exploration",
            TaskType::Mix => "Mix",
            TaskType::ObservationMismatching => "Observation_Mismatching",
            TaskType::RandomDisturbance => "Random_Disturbance",
        }
    }

    /// Parses a directory name or a loose spelling (`memory-exploration`, `rd`, `om`).
    pub fn parse(s: &str) -> Option<TaskType> {
        let n: String = s
            .to_lowercase()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect();
        Some(match n.as_str() {
            "ideal" => TaskType::Ideal,
            "memoryexecution" | "exe" => TaskType::MemoryExecution,
            "memoryexploration" | "exp" => TaskType::MemoryExploration,
            "mix" => TaskType::Mix,
            "observationmismatching" | "om" => TaskType::ObservationMismatching,
            "randomdisturbance" | "rd" => TaskType::RandomDisturbance,
            _ => return None,
        })
    }

    /// Whether the type is one of the two memory types.
    pub fn is_memory(self) -> bool {
        matches!(
            self,
            TaskType::MemoryExecution | TaskType::MemoryExploration
        )
    }

    /// Whether the instruction lags the scene (OM and Mix).
    pub fn is_mismatch(self) -> bool {
        matches!(self, TaskType::ObservationMismatching | TaskType::Mix)
    }

    /// Whether random disturbances apply (RD and Mix).
    pub fn is_disturbed(self) -> bool {
        matches!(self, TaskType::RandomDisturbance | TaskType::Mix)
    }
}

impl fmt::Display for TaskType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.dir_name())
    }
}

/// Whether a step executes known facts or searches for something.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepMode {
    /// Acts on what is known.
    #[default]
    Execute,
    /// Searches (opens a container to look inside).
    Explore,
}

/// One key transition of a step, with its goal.json key.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepGoal {
    /// The goal.json key (an object instance id).
    pub object: String,
    /// The predicate.
    pub pred: Predicate,
}

/// One step of a task.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The natural-language step instruction.
    pub instruction: String,
    /// The canonical skill call that performs it.
    pub skill: Skill,
    /// Its key state transitions.
    #[serde(default)]
    pub goals: Vec<StepGoal>,
    /// Objects the step involves (task_description.json's `object`).
    #[serde(default)]
    pub related_objects: Vec<String>,
    /// Execute or explore.
    #[serde(default)]
    pub mode: StepMode,
}

/// When a disturbance fires.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Trigger {
    /// Anchor switching: at every teleported segment from `from` on, after the segment's first
    /// subgoal (RC: `t == resume_trigger_step + 10`). Free-running switching fires it once the
    /// previous step's transitions are complete.
    EverySegment {
        /// First segment (RC: 1 for Random Disturbance, 2 for Mix).
        from: usize,
    },
    /// Once, as soon as every transition of `step` is complete (a task event).
    AfterStep {
        /// The step index.
        step: usize,
    },
}

/// Which object a displacement moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Who {
    /// RC's choice: the current step's related object with probability `p_related`, else an object no
    /// step mentions (seeded).
    Either {
        /// Probability of choosing the related object (RC: 0.5).
        p_related: f64,
    },
    /// A named object.
    Object {
        /// Instance name.
        name: String,
    },
}

/// What a disturbance does to the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SceneEvent {
    /// Moves an object to another workspace region (seeded choice).
    Displace {
        /// Which object.
        who: Who,
    },
    /// Moves a named object to a named region.
    MoveTo {
        /// Instance name.
        object: String,
        /// Region key.
        region: String,
    },
    /// Opens or closes a part without the robot (a cue disappears behind a closed door).
    SetPart {
        /// Part name.
        part: String,
        /// `true` to open.
        open: bool,
    },
}

/// A scheduled scene event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// When.
    pub when: Trigger,
    /// What.
    pub event: SceneEvent,
}

/// Memory annotations.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemoryNotes {
    /// Objects the planner must find or remember (hidden in containers at some point).
    #[serde(default)]
    pub hidden_objects: Vec<String>,
    /// The parts worth searching.
    #[serde(default)]
    pub exploration_targets: Vec<String>,
    /// Free-text cues shown to the planner (for example, where something was seen).
    #[serde(default)]
    pub cues: Vec<String>,
}

/// What an Observation Mismatching instruction gets wrong.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Mismatch {
    /// The first `count` steps are already done in the scene (RC: 1); their transitions are
    /// force-completed and excluded from the denominator.
    StepsDone {
        /// How many steps.
        count: usize,
    },
    /// An object is elsewhere than the instruction says.
    ObjectElsewhere {
        /// Instance name.
        object: String,
        /// Region key where it actually is.
        region: String,
    },
}

/// What a VideoQA question asks about an episode's predicate log.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum QaQuery {
    /// Did the predicate hold at some point after the start?
    Happened {
        /// The predicate.
        pred: Predicate,
    },
    /// Did `first` become true before `second` did (both must happen)?
    Before {
        /// The earlier one.
        first: Predicate,
        /// The later one.
        second: Predicate,
    },
    /// Does the predicate hold at the end?
    AtEnd {
        /// The predicate.
        pred: Predicate,
    },
}

/// An authored binary VideoQA item.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QaItem {
    /// The question in English.
    pub question: String,
    /// What it asks, machine-checkable.
    pub query: QaQuery,
}

/// A step's frames in a demonstration (`[start, end]` from `task_description.txt`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Anchor {
    /// Start frame (the anchor state index into `demo.hdf5`).
    pub start: u64,
    /// End frame (ignored by the released evaluator).
    pub end: u64,
}

/// The contents of `task.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Always [`TASK_SCHEMA`].
    pub schema: String,
    /// Unique task id.
    pub id: String,
    /// The task type.
    pub task_type: TaskType,
    /// High-level instruction.
    pub instruction: String,
    /// The BDDL file, relative to the task folder.
    #[serde(default = "default_scene")]
    pub scene: String,
    /// The ordered steps.
    pub steps: Vec<Step>,
    /// Scheduled scene events.
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    /// Memory annotations.
    #[serde(default)]
    pub memory: MemoryNotes,
    /// Observation mismatching.
    #[serde(default)]
    pub mismatch: Option<Mismatch>,
    /// Authored VideoQA items.
    #[serde(default)]
    pub videoqa: Vec<QaItem>,
    /// Demonstration anchors, one per step (or none).
    #[serde(default)]
    pub anchors: Vec<Anchor>,
}

fn default_scene() -> String {
    "scene.bddl".into()
}

impl TaskSpec {
    /// The task's identity in a run: `<type folder>/<id>` (`Ideal/case1`). RoboCerebraBench reuses
    /// case names across its type folders (`Ideal/case1`, `Mix/case1`), so the id alone does not
    /// name a task once several types are evaluated together; results, journals, anchors, shards
    /// and rollouts all use this key.
    pub fn key(&self) -> String {
        task_key(self.task_type, &self.id)
    }
}

/// The key of the task `id` of type `ty`: `<type folder>/<id>` ([`TaskSpec::key`]).
pub fn task_key(ty: TaskType, id: &str) -> String {
    format!("{}/{id}", ty.dir_name())
}

/// The id part of a task key (`Mix/case1` → `case1`); a bare id is returned as it is.
pub fn key_id(key: &str) -> &str {
    key.split_once('/').map_or(key, |(_, id)| id)
}

/// A loaded task: spec, scene text and the symbolic world built from it.
#[derive(Debug, Clone)]
pub struct Task {
    /// The spec.
    pub spec: TaskSpec,
    /// The BDDL text.
    pub bddl: String,
    /// The scene facts.
    pub scene: Scene,
    /// Static knowledge, shared between episodes.
    pub info: Arc<SceneInfo>,
    /// The `:init` state.
    pub init: WorldState,
    /// Where it was loaded from.
    pub dir: PathBuf,
    /// The demonstration (`demo.hdf5`) when the folder has one; its states at the steps' start
    /// frames are the anchor states ([`Task::anchor_states`]).
    pub demo: Option<Arc<Demo>>,
}

/// Where a task's anchor states come from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case", tag = "source")]
pub enum AnchorSource {
    /// `demo.hdf5`: `states[start]` for every step's start frame.
    Demo {
        /// Frames in the demonstration.
        frames: usize,
        /// Values per state (`1 + nq + nv`).
        width: usize,
    },
    /// No demonstration (or no start frames): the canonical plan is replayed symbolically
    /// ([`Task::anchors`]).
    SymbolicReplay,
}

impl fmt::Display for AnchorSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnchorSource::Demo { frames, width } => write!(
                f,
                "{DEMO_FILE} states at the step start frames ({frames} frames of {width} values)"
            ),
            AnchorSource::SymbolicReplay => {
                f.write_str("symbolic replay of the canonical plan (no demo.hdf5 states)")
            }
        }
    }
}

impl Task {
    /// Builds a task from a spec and BDDL text (`dir` is used in error messages).
    ///
    /// # Errors
    /// [`TaskError`] naming the BDDL line for scene problems.
    pub fn from_parts(spec: TaskSpec, bddl: String, dir: &Path) -> Result<Task, TaskError> {
        let bddl_path = dir.join(&spec.scene);
        let scene = Scene::parse(&bddl).map_err(|e| scene_err(&bddl_path, &e))?;
        let info = Arc::new(SceneInfo::new(&scene));
        let init = WorldState::from_scene(&scene, &info).map_err(|e| scene_err(&bddl_path, &e))?;
        let mut task = Task {
            spec,
            bddl,
            scene,
            info,
            init,
            dir: dir.to_path_buf(),
            demo: None,
        };
        // Goals may name sites of scene objects that the BDDL does not declare
        // (`flat_stove_1_cook_region`); RC's evaluator finds them in the simulator.
        let undeclared: Vec<(String, String)> = task
            .spec
            .steps
            .iter()
            .flat_map(|s| s.goals.iter().flat_map(|g| g.pred.args()))
            .filter(|a| !task.info.knows(a))
            .filter_map(|a| Some((a.to_string(), task.info.site_owner(a)?)))
            .collect();
        for (region, owner) in undeclared {
            Arc::make_mut(&mut task.info).imply_region(&region, &owner);
        }
        Ok(task)
    }

    /// The regions implied by goals on undeclared sites: `(region, owner)` for each region the scene
    /// knows that its BDDL does not declare (the whole-table region aside).
    pub fn implied_regions(&self) -> Vec<(&str, &str)> {
        self.info
            .regions
            .iter()
            .filter(|(k, _)| {
                !self.scene.regions.contains_key(*k)
                    && self.info.table_region.as_deref() != Some(k.as_str())
            })
            .map(|(k, r)| (k.as_str(), r.target.as_str()))
            .collect()
    }

    /// The BDDL text without its `(:language …)` lines: the scene and the goal, not their wording.
    pub fn bddl_without_language(&self) -> String {
        self.bddl
            .lines()
            .filter(|l| !l.trim_start().starts_with("(:language"))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Reads `dir/demo.hdf5` when it exists and checks that every anchor's start frame lies in it.
    /// Without start frames the demonstration is kept (for export) but anchors stay symbolic.
    ///
    /// # Errors
    /// [`TaskError`] naming `demo.hdf5` and the dataset when the file is unreadable, corrupt or
    /// truncated, or too short for the start frames.
    pub fn attach_demo(&mut self, dir: &Path) -> Result<(), TaskError> {
        let path = dir.join(DEMO_FILE);
        if !path.is_file() {
            return Ok(());
        }
        let demo = Demo::read(&path).map_err(demo_err)?;
        demo.anchor_states(&path, &self.start_frames())
            .map_err(demo_err)?;
        self.demo = Some(Arc::new(demo));
        Ok(())
    }

    /// Where the anchor states come from: the demonstration when there is one and the steps have
    /// start frames, else the symbolic replay.
    pub fn anchor_source(&self) -> AnchorSource {
        match &self.demo {
            Some(d) if !self.spec.anchors.is_empty() => AnchorSource::Demo {
                frames: d.states.rows(),
                width: d.states.width,
            },
            _ => AnchorSource::SymbolicReplay,
        }
    }

    /// The demonstration's anchor states, one flattened MuJoCo state per step (`states[start]`);
    /// `None` when [`Task::anchor_source`] is the symbolic replay.
    pub fn anchor_states(&self) -> Option<AnchorStates> {
        let demo = self
            .demo
            .as_ref()
            .filter(|_| !self.spec.anchors.is_empty())?;
        demo.anchor_states(&self.dir.join(DEMO_FILE), &self.start_frames())
            .ok()
    }

    /// Every step's start frame in the demonstration (empty without anchors).
    fn start_frames(&self) -> Vec<u64> {
        self.spec.anchors.iter().map(|a| a.start).collect()
    }

    /// Loads `dir/task.json` and its scene.
    ///
    /// # Errors
    /// [`TaskError`] naming the file and line.
    pub fn load(dir: &Path) -> Result<Task, TaskError> {
        let path = dir.join("task.json");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| TaskError::new(&path, format!("cannot read: {e}")))?;
        let spec: TaskSpec = serde_json::from_str(&text)
            .map_err(|e| TaskError::at(&path, e.line() as u32, e.to_string()))?;
        if spec.schema != TASK_SCHEMA {
            return Err(TaskError::new(
                &path,
                format!("schema '{}' is not '{TASK_SCHEMA}'", spec.schema),
            ));
        }
        let bddl_path = dir.join(&spec.scene);
        let bddl = std::fs::read_to_string(&bddl_path)
            .map_err(|e| TaskError::new(&bddl_path, format!("cannot read: {e}")))?;
        let mut task = Task::from_parts(spec, bddl, dir)?;
        task.attach_demo(dir)?;
        Ok(task)
    }

    /// Writes `task.json` and the scene into `dir` (created if needed).
    ///
    /// # Errors
    /// I/O errors.
    pub fn save(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let mut json = serde_json::to_string_pretty(&self.spec).map_err(std::io::Error::other)?;
        json.push('\n');
        std::fs::write(dir.join("task.json"), json)?;
        std::fs::write(dir.join(&self.spec.scene), &self.bddl)?;
        self.write_demo(dir)
    }

    /// Writes `dir/demo.hdf5` when the task has a demonstration.
    ///
    /// # Errors
    /// I/O errors, naming the file.
    pub fn write_demo(&self, dir: &Path) -> std::io::Result<()> {
        match &self.demo {
            Some(d) => d.write(&dir.join(DEMO_FILE)).map_err(std::io::Error::other),
            None => Ok(()),
        }
    }

    /// The goal in monitor form: goal keys in first-appearance order, items in step order.
    pub fn goal_entries(&self) -> Vec<GoalEntry> {
        let mut out: Vec<GoalEntry> = Vec::new();
        for (s, step) in self.spec.steps.iter().enumerate() {
            for g in &step.goals {
                let item = GoalItem {
                    pred: g.pred.clone(),
                    step: s,
                };
                match out.iter_mut().find(|e| e.object == g.object) {
                    Some(e) => e.items.push(item),
                    None => out.push(GoalEntry {
                        object: g.object.clone(),
                        items: vec![item],
                    }),
                }
            }
        }
        out
    }

    /// The final conditions (BDDL `:goal`), or the lasting step goals when the BDDL has none.
    pub fn final_goal(&self) -> Vec<Predicate> {
        let from_bddl: Vec<Predicate> = self
            .scene
            .goal
            .iter()
            .filter_map(|a| Predicate::from_words(&a.words).ok())
            .collect();
        if !from_bddl.is_empty() {
            return from_bddl;
        }
        let mut out: Vec<Predicate> = Vec::new();
        for step in &self.spec.steps {
            for g in &step.goals {
                if g.pred.is_lasting() {
                    out.retain(|p| p.subject() != g.pred.subject() || !same_kind(p, &g.pred));
                    out.push(g.pred.clone());
                }
            }
        }
        out
    }

    /// Objects no step mentions (RC's "unrelated" pool for disturbances).
    pub fn unrelated_objects(&self) -> Vec<String> {
        let mentioned: BTreeSet<&str> = self
            .spec
            .steps
            .iter()
            .flat_map(|s| {
                s.related_objects
                    .iter()
                    .map(String::as_str)
                    .chain(s.skill.args.iter().map(String::as_str))
                    .chain(s.goals.iter().flat_map(|g| g.pred.args()))
            })
            .collect();
        self.info
            .objects
            .iter()
            .filter(|o| !mentioned.contains(o.as_str()))
            .cloned()
            .collect()
    }

    /// The related object of a step for disturbances: the first related object that is movable.
    pub fn related_object(&self, step: usize) -> Option<&str> {
        let s = self.spec.steps.get(step)?;
        s.related_objects
            .iter()
            .map(String::as_str)
            .chain(std::iter::once(s.skill.object()))
            .find(|o| self.info.is_object(o))
    }

    /// Random Disturbance candidates as the released evaluator chooses them
    /// (`setup_dynamic_distractor_info`): per step, its related object when that object is instance
    /// `_1` of a category on RoboCerebra's `MOVABLE_OBJECT_LIST`; and the unrelated pool, the
    /// `_1` instances of listed categories that no step mentions. `None` when either side is empty
    /// (the released evaluator then disables disturbances for the task).
    pub fn rc_disturbance_candidates(&self) -> Option<(Vec<Option<String>>, Vec<String>)> {
        let listed = |o: &str| {
            self.info.categories.get(o).is_some_and(|c| {
                cerebra_assets::robocerebra::MOVABLE_OBJECT_LIST.contains(&c.as_str())
                    && o == format!("{c}_1")
            })
        };
        let related: Vec<Option<String>> = (0..self.spec.steps.len())
            .map(|s| {
                self.related_object(s)
                    .filter(|o| listed(o))
                    .map(str::to_string)
            })
            .collect();
        let pool: Vec<String> = self
            .unrelated_objects()
            .into_iter()
            .filter(|o| listed(o))
            .collect();
        (related.iter().any(Option::is_some) && !pool.is_empty()).then_some((related, pool))
    }

    /// The objects inside closed containers at the start (what a memory task hides).
    pub fn hidden_at_start(&self) -> Vec<String> {
        let s = self.start_state();
        self.info
            .objects
            .iter()
            .filter(|o| s.objects.contains_key(*o) && !s.visible(&self.info, o))
            .cloned()
            .collect()
    }

    /// Applies the deterministic scene events triggered after `step` (cue removals, scripted moves).
    pub fn apply_step_events(&self, state: &mut WorldState, step: usize) {
        for d in &self.spec.disturbances {
            if d.when == (Trigger::AfterStep { step }) {
                apply_fixed_event(state, &d.event);
            }
        }
    }

    /// The start state of an episode: `:init` with an Observation Mismatching `ObjectElsewhere` applied.
    pub fn start_state(&self) -> WorldState {
        let mut s = self.init.clone();
        if let Some(Mismatch::ObjectElsewhere { object, region }) = &self.spec.mismatch {
            s.displace(object, Loc::Region(region.clone()));
        }
        s
    }

    /// The distinct action categories of the GT plan's steps, in first-use order (the paper's
    /// "action categories per task").
    pub fn action_categories(&self) -> Vec<crate::ActionType> {
        let mut out = Vec::new();
        for s in &self.spec.steps {
            if !out.contains(&s.skill.action) {
                out.push(s.skill.action);
            }
        }
        out
    }

    /// The number of steps an Observation Mismatching start skips (0 unless `StepsDone`).
    pub fn steps_done_at_start(&self) -> usize {
        match &self.spec.mismatch {
            Some(Mismatch::StepsDone { count }) => *count,
            _ => 0,
        }
    }

    /// Symbolic anchor states: `anchors[s]` is the state reached by executing the canonical skills
    /// of steps `0..s` from the start state, with the scheduled step events applied. This is the
    /// symbolic counterpart of RC's demo anchor states. Fails on the first step whose skill is
    /// refused or whose goals do not come true (the symbolic verification loop).
    ///
    /// # Errors
    /// A message naming the step.
    pub fn anchors(&self) -> Result<Vec<WorldState>, String> {
        match self.anchor_prefix() {
            (a, None) => Ok(a),
            (_, Some(e)) => Err(e),
        }
    }

    /// The anchor states up to the first step the canonical plan cannot do, and why it stopped
    /// (`None` when every step works). Free-running episodes need only the start anchor.
    pub fn anchor_prefix(&self) -> (Vec<WorldState>, Option<String>) {
        let mut state = self.start_state();
        let mut monitor = Monitor::new(self.goal_entries());
        monitor.settle(&self.info, &state);
        let mut out = vec![state.clone()];
        for (s, step) in self.spec.steps.iter().enumerate() {
            if let Err(e) = state.apply(&self.info, &step.skill) {
                return (out, Some(format!("step {} ({}): {e}", s + 1, step.skill)));
            }
            monitor.settle(&self.info, &state);
            if !monitor.step_done(s) {
                let missing: Vec<String> = self.spec.steps[s]
                    .goals
                    .iter()
                    .filter(|g| !state.eval(&self.info, &g.pred))
                    .map(|g| g.pred.to_string())
                    .collect();
                let why = if missing.is_empty() {
                    "out of order".into()
                } else {
                    missing.join(", ")
                };
                return (
                    out,
                    Some(format!(
                        "step {} ({}) does not complete its goals: {why}",
                        s + 1,
                        step.skill
                    )),
                );
            }
            self.apply_step_events(&mut state, s);
            out.push(state.clone());
        }
        (out, None)
    }

    /// The anchor states the symbolic backend teleports to: the canonical skills of steps `0..s`
    /// replayed from the start state, with the scheduled step events, up to the first skill that is
    /// refused (and why it stopped). Unlike [`Task::anchor_prefix`] it does not require each step's
    /// goals to come true: an anchor is where the demonstration was when the step began, whatever
    /// the goal annotation says (an old-format goal.json maps entries to steps by list index, so a
    /// step's entries need not be what its skill achieves).
    pub fn replay_anchors(&self) -> (Vec<WorldState>, Option<String>) {
        let mut state = self.start_state();
        let mut out = vec![state.clone()];
        for (s, step) in self.spec.steps.iter().enumerate() {
            if let Err(e) = state.apply(&self.info, &step.skill) {
                return (out, Some(format!("step {} ({}): {e}", s + 1, step.skill)));
            }
            self.apply_step_events(&mut state, s);
            out.push(state.clone());
        }
        (out, None)
    }

    /// Checks the BDDL scene with `cerebra-bddl`: the strict parser (line and column of the first
    /// syntax error) and, given the asset catalog as vocabulary, LIBERO's validation rules (unknown
    /// categories, undeclared names, regions a category does not provide). Errors only.
    pub fn check_bddl(&self, vocabulary: Option<&dyn cerebra_bddl::Vocabulary>) -> Vec<TaskError> {
        let path = self.dir.join(&self.spec.scene);
        match cerebra_bddl::parse(&self.bddl) {
            Err(e) => vec![TaskError::at(
                &path,
                e.span.line,
                format!("column {}: {}", e.span.col, e.message),
            )],
            Ok(problem) => match vocabulary {
                None => Vec::new(),
                Some(v) => cerebra_bddl::validate(&problem, v)
                    .into_iter()
                    .filter(|d| d.is_error())
                    .map(|d| {
                        let msg = match &d.hint {
                            Some(h) => format!("{} ({}; hint: {h})", d.message, d.code),
                            None => format!("{} ({})", d.message, d.code),
                        };
                        TaskError {
                            path: path.clone(),
                            line: d.span.is_known().then_some(d.span.line),
                            message: msg,
                        }
                    })
                    .collect(),
            },
        }
    }

    /// Checks the task: every name exists, anchors fit, memory and disturbance names exist, and the
    /// canonical plan achieves every step's goals in the symbolic world. Returns all problems found.
    pub fn check(&self) -> Vec<TaskError> {
        let mut out = self.check_names();
        if out.is_empty() {
            out.extend(self.check_plan());
        }
        out
    }

    /// [`Task::check`] without the canonical plan's replay: names, anchors, memory notes and
    /// disturbances.
    pub fn check_names(&self) -> Vec<TaskError> {
        let path = self.spec_path();
        let mut out = Vec::new();
        let known = |n: &str| self.info.knows(n);
        if self.spec.steps.is_empty() {
            out.push(TaskError::new(&path, "the task has no steps"));
        }
        for (i, step) in self.spec.steps.iter().enumerate() {
            let at = format!("step {} ('{}')", i + 1, step.instruction);
            for a in &step.skill.args {
                if !known(a) {
                    out.push(TaskError::new(
                        &path,
                        format!("{at}: skill {} names unknown '{a}'", step.skill),
                    ));
                }
            }
            for g in &step.goals {
                for a in g.pred.args() {
                    if !known(a) {
                        out.push(TaskError::new(
                            &path,
                            format!(
                                "{at}: goal {} names '{a}', which the scene does not declare",
                                g.pred
                            ),
                        ));
                    }
                }
            }
            for o in &step.related_objects {
                if !known(o) {
                    out.push(TaskError::new(
                        &path,
                        format!("{at}: related object '{o}' is not in the scene"),
                    ));
                }
            }
        }
        if !self.spec.anchors.is_empty() && self.spec.anchors.len() != self.spec.steps.len() {
            out.push(TaskError::new(
                &path,
                format!(
                    "{} anchors for {} steps",
                    self.spec.anchors.len(),
                    self.spec.steps.len()
                ),
            ));
        }
        for o in self
            .spec
            .memory
            .hidden_objects
            .iter()
            .chain(&self.spec.memory.exploration_targets)
        {
            if !known(o) {
                out.push(TaskError::new(
                    &path,
                    format!("memory: '{o}' is not in the scene"),
                ));
            }
        }
        for d in &self.spec.disturbances {
            let names: Vec<&str> = match &d.event {
                SceneEvent::Displace {
                    who: Who::Object { name },
                } => vec![name],
                SceneEvent::Displace { .. } => vec![],
                SceneEvent::MoveTo { object, region } => vec![object, region],
                SceneEvent::SetPart { part, .. } => vec![part],
            };
            for n in names {
                if !known(n) {
                    out.push(TaskError::new(
                        &path,
                        format!("disturbance: '{n}' is not in the scene"),
                    ));
                }
            }
            if let Trigger::AfterStep { step } = d.when
                && step >= self.spec.steps.len()
            {
                out.push(TaskError::new(
                    &path,
                    format!("disturbance after step {step}, which does not exist"),
                ));
            }
        }
        out
    }

    /// The file the steps and goals come from: `task.json`, or a case folder's `goal.json`.
    fn spec_path(&self) -> PathBuf {
        [self.dir.join("task.json"), self.dir.join("goal.json")]
            .into_iter()
            .find(|p| p.is_file())
            .unwrap_or_else(|| self.dir.join("task.json"))
    }

    /// Whether the canonical plan, run by the symbolic world, makes every step's goals true in
    /// turn (part of [`Task::check`]).
    pub fn check_plan(&self) -> Option<TaskError> {
        let path = self.spec_path();
        self.anchors()
            .err()
            .map(|e| TaskError::new(&path, format!("the canonical plan fails: {e}")))
    }
}

fn same_kind(a: &Predicate, b: &Predicate) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b)
        || matches!(
            (a, b),
            (
                Predicate::On(..) | Predicate::In(..),
                Predicate::On(..) | Predicate::In(..)
            )
        )
        || matches!(
            (a, b),
            (
                Predicate::Open(_) | Predicate::Close(_),
                Predicate::Open(_) | Predicate::Close(_)
            )
        )
        || matches!(
            (a, b),
            (
                Predicate::TurnOn(_) | Predicate::TurnOff(_),
                Predicate::TurnOn(_) | Predicate::TurnOff(_)
            )
        )
}

/// Applies an event that needs no randomness; `Displace` is left to the caller (it is seeded).
pub fn apply_fixed_event(state: &mut WorldState, event: &SceneEvent) {
    match event {
        SceneEvent::MoveTo { object, region } => {
            state.displace(object, Loc::Region(region.clone()))
        }
        SceneEvent::SetPart { part, open } => {
            state.open.insert(part.clone(), *open);
        }
        SceneEvent::Displace { .. } => {}
    }
}

fn demo_err(e: DemoError) -> TaskError {
    let message = match e.dataset {
        Some(d) => format!("dataset {d}: {}", e.message),
        None => e.message,
    };
    TaskError::new(e.path, message)
}

fn scene_err(path: &Path, e: &crate::error::SceneError) -> TaskError {
    use crate::error::SceneError as S;
    match e {
        S::Syntax {
            line,
            col,
            message,
            hint,
        } => TaskError::at(
            path,
            *line,
            format!(
                "column {col}: {message}{}",
                hint.as_ref()
                    .map(|h| format!(" (hint: {h})"))
                    .unwrap_or_default()
            ),
        ),
        S::Init { line, message } => TaskError::at(path, *line, message.clone()),
        other => TaskError::new(path, other.to_string()),
    }
}
