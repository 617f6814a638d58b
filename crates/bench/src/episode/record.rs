//! The per-episode record: its key, what it measured, and failure attribution.

use cerebra_planners::Usage;
use cerebra_world::{Task, TaskType};
use serde::{Deserialize, Serialize};

/// Who an episode's failure is attributed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Culprit {
    /// Wrong, missing or invalid subgoals, or a planner error.
    Planner,
    /// System 1 failed a valid subgoal.
    Executor,
    /// Broken task input (the episode could not run, or its canonical plan does not fit its scene).
    Input,
    /// A Random Disturbance that was not recovered from, where the protocol gives nobody the chance
    /// to replan (GT-plan, plan-once).
    Disturbance,
    /// The episode was interrupted by something outside the benchmark (a policy server that
    /// could not be reached or went away): it measured nothing, results leave it out, and a
    /// rerun of the same journal runs it again.
    Infrastructure,
}

/// The identity of an episode: the journal key.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct EpisodeKey {
    /// Task id.
    pub task: String,
    /// Task type.
    pub task_type: TaskType,
    /// Trial index.
    pub trial: u32,
    /// Episode seed.
    pub seed: u64,
}

/// Everything measured in one episode (one journal line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The key.
    #[serde(flatten)]
    pub key: EpisodeKey,
    /// Transitions credited to the agent.
    pub credited: usize,
    /// All transitions of the goal.
    pub total: usize,
    /// Transitions excluded from the denominator (Observation Mismatching's skipped steps).
    pub excluded: usize,
    /// Transitions force-completed by anchor teleports (not credited, still in the denominator).
    pub forced: usize,
    /// Whole-task success as released: the goal.json monitor's `all_done` at the end (every
    /// transition complete, forced and excluded ones included; under anchor switching this is
    /// about the last segment).
    pub success: bool,
    /// Whether every BDDL `:goal` condition holds at the end (`None` when the BDDL has none).
    #[serde(default)]
    pub bddl_goal_success: Option<bool>,
    /// Subgoals the planner emitted, in order (anchor switching: the first one of each segment from
    /// the first step not skipped, `""` where a segment got none).
    pub plan: Vec<String>,
    /// The canonical steps.
    pub canonical: Vec<String>,
    /// Positions where `plan` equals `canonical` (Observation Mismatching's skipped steps excluded).
    pub plan_matches: usize,
    /// Canonical steps compared for plan accuracy (steps minus skipped ones).
    pub plan_steps: usize,
    /// Eq. 2: the plan equals the canonical steps as a sequence (same length, every position equal).
    #[serde(default)]
    pub plan_exact: bool,
    /// Canonical steps that occur anywhere in the emitted subgoals (`|π_G ∩ π_GT|`, for Comp_Exp).
    #[serde(default)]
    pub plan_covered: usize,
    /// All subgoals emitted (Len).
    pub len: usize,
    /// VideoQA questions answered correctly.
    pub qa_correct: usize,
    /// VideoQA questions asked.
    pub qa_total: usize,
    /// Subgoals the planner marked as exploration.
    pub explore_actions: usize,
    /// Every hidden object of the task became visible through the planner's own subgoals (not
    /// through an anchor teleport).
    pub found_hidden: bool,
    /// Decisions judged correct (memory types): the explore/execute mode matched the oracle *and*
    /// the subgoal addressed the right target (Appendix A.4's target identification).
    pub decisions_correct: usize,
    /// Decisions whose explore/execute mode alone matched the oracle.
    #[serde(default)]
    pub decisions_mode_correct: usize,
    /// Explore/execute decisions judged (memory types).
    pub decisions_total: usize,
    /// Random Disturbance moves applied.
    #[serde(default)]
    pub disturbances: usize,
    /// Ticks used.
    pub ticks: usize,
    /// Planner usage.
    pub usage: Usage,
    /// Failure attribution, for episodes that are not a whole-task success.
    pub culprit: Option<Culprit>,
    /// The first fault met (why the episode failed), if any.
    pub reason: Option<String>,
    /// Milliseconds of every query a learned System 1 made to its server (empty otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub policy_latency_ms: Vec<f32>,
}

impl EpisodeRecord {
    /// This episode's SR (Eq. 1): credited transitions over counted transitions, in [0, 1].
    pub fn sr(&self) -> f64 {
        let d = self.total.saturating_sub(self.excluded);
        if d == 0 {
            0.0
        } else {
            self.credited as f64 / d as f64
        }
    }

    /// A failed record for an episode that could not run.
    pub fn input_error(key: EpisodeKey, task: Option<&Task>, reason: String) -> EpisodeRecord {
        EpisodeRecord {
            key,
            credited: 0,
            total: task.map_or(0, |t| t.goal_entries().iter().map(|e| e.items.len()).sum()),
            excluded: 0,
            forced: 0,
            success: false,
            bddl_goal_success: None,
            plan: vec![],
            canonical: task.map_or_else(Vec::new, |t| {
                t.spec.steps.iter().map(|s| s.skill.to_string()).collect()
            }),
            plan_matches: 0,
            plan_steps: task.map_or(0, |t| t.spec.steps.len()),
            plan_exact: false,
            plan_covered: 0,
            len: 0,
            qa_correct: 0,
            qa_total: 0,
            explore_actions: 0,
            found_hidden: false,
            decisions_correct: 0,
            decisions_mode_correct: 0,
            decisions_total: 0,
            disturbances: 0,
            ticks: 0,
            usage: Usage::default(),
            culprit: Some(Culprit::Input),
            reason: Some(reason),
            policy_latency_ms: Vec::new(),
        }
    }
}
