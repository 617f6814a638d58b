//! One episode over a [`Backend`](crate::backend::Backend): the protocols, anchor or
//! free-running switching, task-type semantics, disturbances, VideoQA and the per-episode record.
//!
//! # Time
//! Time is counted in the backend's ticks (symbolic: one tick per subgoal; physical: one 20 Hz
//! control step). A segment (one step's share of time under anchor switching) lasts
//! [`EpisodeConfig::segment_ticks`] ticks; free-running episodes get `steps × segment_ticks` ticks
//! in all, the counterpart of RC's `150 · K` env steps. A planner error costs one tick.
//!
//! # Protocols (the paper's baselines, [`Protocol::baseline`])
//! - **GT-plan**: the task's canonical skills go straight to System 1 (the released evaluator).
//!   Nothing is ever attributed to the planner.
//! - **Planner**: the planner plans once from the first observation; the plan is then executed.
//!   Under anchor switching segment `s` executes plan entry `s`.
//! - **HPE**: closed loop. Before every subgoal the planner gets the latest observation (with the
//!   previous subgoal's outcome), updates its memory and decides the next subgoal or that it is done.
//! - **VLA-only**: no planner; System 1 is given the whole task instruction (RC's
//!   `complete_description`).
//!
//! What the planner observes is [`EpisodeConfig::observation`] (images, images + symbolic view,
//! symbolic view, blind), recorded with every result.
//!
//! # Switching
//! - **Anchor** (paper mode, RC `eval_openvla.py`): segment `s` starts from the anchor state of
//!   step `s` ([`Backend::anchor`](crate::backend::Backend::anchor)); transitions of earlier steps
//!   are force-completed without credit, but only when step `s` owns at least one goal entry (RC's
//!   `step_to_prior_subtasks`). A segment keeps its full length whatever the step's progress: the
//!   planner is asked again until it is done or the time is up, and transitions of later steps
//!   completed in it are credited. `EverySegment` disturbances fire *during* the step, in the
//!   backend's tick callback [`Backend::disturbance_delay`](crate::backend::Backend::disturbance_delay)
//!   ticks after the resume of every teleported segment (RC: ten env steps; symbolic: the first
//!   tick, after System 1 acted and before the monitor looks), with RC's object choice (the step's
//!   related object with probability ½ when it is on the movable list, else an unrelated listed
//!   one) and alternating direction. Observation Mismatching starts at the anchor of step `count`
//!   with the skipped steps' transitions excluded from the denominator, and does not teleport at
//!   segment `count` (docs/protocol.md §2.3).
//! - **Free** (closed-loop mode): no teleports; errors compound; an `EverySegment{from}`
//!   disturbance is armed for step `s ≥ from` once the steps before it are complete (a task event)
//!   and fires during the next subgoal, in the tick callback, as under anchor switching.
//!
//! Credit follows RC: any newly completed transition counts for the agent, except those forced by a
//! teleport or already true when a segment starts. The goal monitor's leave-the-table-then-return
//! rule applies as released, on the coffee table only ([`TableRule`]). Episode success is the
//! monitor's `all_done` at the end; BDDL `:goal` success is recorded beside it.
//!
//! # Attribution
//! A failed episode names its first fault: the planner's (refused or wrong subgoals, planner
//! errors, not recovering from a disturbance under HPE), the executor's (System 1 failed a doable
//! subgoal), a disturbance's (not recovered where the protocol cannot replan), or the input's. A
//! segment whose step was left incomplete after a disturbance moved its related object names the
//! disturbance ahead of earlier faults that cost nothing.
//!
//! # Modules
//! - `protocol`: the engine ([`run_episode_on`], and [`run_episode`] on the symbolic backend).
//! - `record`: what one episode measured ([`EpisodeRecord`]), its key and failure attribution.
//! - `videoqa`: the questions generated from the predicate log, and their scoring.

mod protocol;
mod record;
mod videoqa;

pub use protocol::{gt_steps, run_episode, run_episode_on};
pub use record::{Culprit, EpisodeKey, EpisodeRecord};

pub use cerebra_planners::ObservationMode;
use serde::{Deserialize, Serialize};

/// Which protocol drives System 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// Canonical skills, no planner (the released evaluator).
    GtPlan,
    /// Plan once, then execute.
    Planner,
    /// Closed loop: monitor, update memory, replan.
    Hpe,
    /// The paper's VLA-only baseline: no planner; System 1 is given the whole task instruction
    /// (the released `complete_description` mode). Meaningful with a learned System 1; the
    /// symbolic System 1 executes skills only, so there it completes nothing.
    VlaOnly,
}

impl Protocol {
    /// The baseline's name as the paper's tables name it.
    pub fn baseline(self) -> &'static str {
        match self {
            Protocol::GtPlan => "GT-plan",
            Protocol::Planner => "Planner (plan once)",
            Protocol::Hpe => "HPE (closed loop)",
            Protocol::VlaOnly => "VLA-only",
        }
    }
}

/// Where RoboCerebra's leave-the-table-then-return rule applies to whole-table goals.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TableRule {
    /// As released: only on the coffee table (the kitchen and study classes compare against the
    /// hard-coded coffee-table name, so their table goals pass on the first check).
    #[default]
    Released,
    /// On every workspace's table region (what the rule intends; not comparable with the paper).
    Everywhere,
}

impl TableRule {
    /// The whole-table region the monitor applies the rule to in `task` (`None`: nowhere).
    pub fn region(self, task: &cerebra_world::Task) -> Option<String> {
        let t = task.info.table_region.clone();
        match self {
            TableRule::Everywhere => t,
            TableRule::Released => t.filter(|t| t == "coffee_table_table_region"),
        }
    }
}

/// How steps switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Switching {
    /// Paper mode: fixed-length segments from anchor states.
    Anchor,
    /// Closed-loop mode: no resets; the planner decides when steps are done.
    Free,
}

/// Settings of one episode (all reproducible; stored with results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeConfig {
    /// The protocol. Default: HPE.
    pub protocol: Protocol,
    /// The switching mode. Default: anchor (paper mode).
    pub switching: Switching,
    /// Ticks per segment. Default 6: room for a step plus a search of up to five containers.
    pub segment_ticks: usize,
    /// Probability that System 1 fails a subgoal whose preconditions hold (seeded). Default 0: the
    /// symbolic executor is perfect, so every failure is the planner's.
    pub executor_failure: f64,
    /// Planner errors in a row after which the episode is abandoned. Default 3.
    pub max_planner_errors: usize,
    /// Generated VideoQA questions per episode (plus the task's authored ones). Default 6.
    pub qa_questions: usize,
    /// What the planner observes. Default: the symbolic view (the symbolic backend renders no
    /// images).
    #[serde(default)]
    pub observation: ObservationMode,
    /// Where the leave-the-table rule applies. Default: as released (coffee table only).
    #[serde(default)]
    pub table_rule: TableRule,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            protocol: Protocol::Hpe,
            switching: Switching::Anchor,
            segment_ticks: 6,
            executor_failure: 0.0,
            max_planner_errors: 3,
            qa_questions: 6,
            observation: ObservationMode::default(),
            table_rule: TableRule::default(),
        }
    }
}
