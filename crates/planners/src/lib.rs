//! System 2 planners behind one trait: observations in, subgoals out.
//!
//! # Overview
//! - [`Planner`]: the trait. A planner is told the task once ([`Brief`]), then either produces a whole
//!   plan ([`Planner::plan`], the *Planner* protocol) or is asked for one [`Decision`] at a time
//!   ([`Planner::next`], the closed-loop *HPE* protocol). After an episode it answers binary VideoQA
//!   questions ([`Planner::answer`]).
//! - [`GtPlanner`]: returns the task's canonical steps (GT-plan); [`TruncatedPlanner`] and
//!   [`RandomPlanner`] are deliberately poor baselines.
//! - [`SymbolicPlanner`]: the built-in planner. It plans towards the task's final conditions from what
//!   it has *observed* only, keeps a memory bank of where it last saw things, and explores closed
//!   containers when a needed object has not been seen.
//! - [`llm::LlmPlanner`]: an LLM/VLM planner over OpenAI-compatible chat completions, with the
//!   paper's three prompt roles, a memory bank, validated JSON answers, retries, timeouts, a response
//!   cache and token accounting. [`mock_server`] is a local OpenAI-compatible server for tests.
//!
//! A planner never knows which backend runs the episode.
//!
//! # Example
//!
//! ```
//! use std::sync::Arc;
//!
//! use cerebra_planners::Mode::{Execute, Explore};
//! use cerebra_planners::{Brief, Observation, Planner, SymbolicPlanner};
//! use cerebra_world::{Predicate, Scene, SceneInfo, View, WorldState};
//!
//! let scene = Scene::parse("(define (problem p)
//!   (:regions (a_region (:target kitchen_table)) (top_region (:target wooden_cabinet_1)))
//!   (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet)
//!   (:objects ketchup_1 - ketchup plate_1 - plate)
//!   (:init (On plate_1 kitchen_table_a_region) (In ketchup_1 wooden_cabinet_1_top_region)))")?;
//! let info = Arc::new(SceneInfo::new(&scene));
//! let goal = Predicate::On("ketchup_1".into(), "plate_1".into());
//! let mut planner = SymbolicPlanner::new(true);
//! planner.begin(&Brief {
//!     task_id: "doc".into(),
//!     instruction: "put the ketchup on the plate".into(),
//!     goal: vec![goal.clone()],
//!     scene: info.clone(),
//!     cues: Vec::new(),
//!     anchored: false,
//! })?;
//! // The ketchup starts out of sight in the top drawer: the planner, seeing only the view,
//! // opens the drawers in turn (bottom, middle, top) until it sees it, then picks and places.
//! let mut state = WorldState::from_scene(&scene, &info)?;
//! let mut modes = Vec::new();
//! for _ in 0..10 {
//!     let view = View::of(&info, &state);
//!     let d = planner.next(&Observation { view, ..Observation::default() })?;
//!     let Some(skill) = d.subgoal else { break };
//!     modes.push(d.mode);
//!     state.apply(&info, &skill)?;
//! }
//! assert_eq!(modes, [Explore, Explore, Explore, Execute, Execute]);
//! assert!(state.eval(&info, &goal));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Features
//! - `https` (off here, on in the `cerebra` binary): TLS for `https://` model servers through rustls
//!   with the ring provider and Mozilla's roots (webpki-roots); `SSL_CERT_FILE` adds PEM roots.
//!   About 45 s more on a cold release build. Without it, an `https://` base URL is refused with an
//!   error naming the feature ([`llm::http`]).

use std::sync::Arc;

use cerebra_world::{Predicate, QaQuery, SceneInfo, Skill, View};
use serde::{Deserialize, Serialize};

pub mod llm;
mod memory;
pub mod mock_server;
mod poor;
mod symbolic;

pub use memory::MemoryBank;
pub use poor::{RandomPlanner, TruncatedPlanner};
pub use symbolic::{SymbolicPlanner, full_plan, next_action};

/// What a planner is told when an episode starts.
#[derive(Debug, Clone)]
pub struct Brief {
    /// Task id (for logs and caches).
    pub task_id: String,
    /// The high-level instruction.
    pub instruction: String,
    /// The task's final conditions (the BDDL `:goal`), the structured form of the instruction.
    pub goal: Vec<Predicate>,
    /// The scene's names: objects, fixtures, regions, parts and switches (never their state).
    pub scene: Arc<SceneInfo>,
    /// Free-text cues the task shows the planner.
    pub cues: Vec<String>,
    /// Step instructions are given per segment (anchor switching); in free-running mode, `None`.
    pub anchored: bool,
}

/// How the last subgoal went.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Feedback {
    /// The subgoal that was executed.
    pub skill: Skill,
    /// Whether System 1 carried it out.
    pub ok: bool,
    /// Why not, when it failed.
    pub error: Option<String>,
}

/// What the planner observes: a labelled choice recorded with every result.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationMode {
    /// Camera images and the instruction (the paper's setting; needs a rendering backend).
    Images,
    /// Camera images plus the symbolic scene view.
    ImagesSymbolic,
    /// The symbolic scene view (object locations, open/closed, held): privileged information the
    /// paper's planners never had, and the only view the symbolic backend can give. The default on
    /// the symbolic backend.
    #[default]
    Symbolic,
    /// Neither: the instruction and the feedback on earlier subgoals only (the blind ablation).
    Blind,
}

impl ObservationMode {
    /// Whether camera images are shown.
    pub fn images(self) -> bool {
        matches!(
            self,
            ObservationMode::Images | ObservationMode::ImagesSymbolic
        )
    }

    /// Whether the symbolic view is shown.
    pub fn symbolic(self) -> bool {
        matches!(
            self,
            ObservationMode::Symbolic | ObservationMode::ImagesSymbolic
        )
    }

    /// The label used in results (`images+symbolic`).
    pub fn label(self) -> &'static str {
        match self {
            ObservationMode::Images => "images",
            ObservationMode::ImagesSymbolic => "images+symbolic",
            ObservationMode::Symbolic => "symbolic",
            ObservationMode::Blind => "blind",
        }
    }
}

/// One observation.
#[derive(Debug, Clone, Default)]
pub struct Observation {
    /// Executor ticks so far.
    pub tick: usize,
    /// Anchor switching: the current segment (= step index).
    pub segment: Option<usize>,
    /// Anchor switching: the current step's instruction.
    pub step_instruction: Option<String>,
    /// What the observation shows ([`Observation::view`] is empty unless it includes the symbolic
    /// view, [`Observation::image`] is `None` unless it includes images).
    pub mode: ObservationMode,
    /// What can be seen (empty when `mode` excludes the symbolic view).
    pub view: View,
    /// How the previous subgoal went.
    pub last: Option<Feedback>,
    /// A camera frame (PNG bytes) where the backend renders one; the symbolic backend does not.
    pub image: Option<Vec<u8>>,
}

/// Explore (search for something unseen) or execute (act on known facts).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Act on known facts.
    #[default]
    Execute,
    /// Search.
    Explore,
}

/// A planner's answer in the closed loop.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Decision {
    /// The subgoal for System 1; `None` with `done` when the planner considers the task (or, under
    /// anchor switching, the current step) complete.
    pub subgoal: Option<Skill>,
    /// Explore or execute.
    pub mode: Mode,
    /// The planner considers the task (or the current step) complete.
    pub done: bool,
    /// A short natural-language note (the step instruction the planner would give).
    pub note: String,
}

impl Decision {
    /// A subgoal in the given mode.
    pub fn act(skill: Skill, mode: Mode) -> Decision {
        Decision {
            note: skill.phrase(),
            subgoal: Some(skill),
            mode,
            done: false,
        }
    }

    /// "Finished".
    pub fn finished() -> Decision {
        Decision {
            done: true,
            ..Decision::default()
        }
    }
}

/// Requests, tokens and time a planner used.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Usage {
    /// Model requests sent (cache hits excluded).
    pub requests: u64,
    /// Answers served from the cache.
    pub cache_hits: u64,
    /// Retries after transport errors, timeouts, 429 or 5xx.
    pub retries: u64,
    /// Answers that failed validation (before repair).
    pub invalid_answers: u64,
    /// Answers rejected after repair.
    pub rejected_answers: u64,
    /// Prompt tokens reported by the server.
    pub prompt_tokens: u64,
    /// Completion tokens reported by the server.
    pub completion_tokens: u64,
    /// Wall-clock time spent waiting for answers, in milliseconds.
    pub latency_ms: u64,
}

impl Usage {
    /// Adds `o` into `self`.
    pub fn add(&mut self, o: &Usage) {
        self.requests += o.requests;
        self.cache_hits += o.cache_hits;
        self.retries += o.retries;
        self.invalid_answers += o.invalid_answers;
        self.rejected_answers += o.rejected_answers;
        self.prompt_tokens += o.prompt_tokens;
        self.completion_tokens += o.completion_tokens;
        self.latency_ms += o.latency_ms;
    }
}

/// Why a planner could not answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// The model server could not be reached or dropped the connection (after retries).
    #[error("model server: {0}")]
    Transport(String),
    /// No answer within the timeout (after retries).
    #[error("model server: no answer within {0} ms")]
    Timeout(u64),
    /// The server answered with an error status (after retries).
    #[error("model server: HTTP {status}: {body}")]
    Status {
        /// HTTP status.
        status: u16,
        /// The start of the body.
        body: String,
    },
    /// The answer was not valid after one repair request.
    #[error("invalid answer ({reason}): {raw}")]
    BadAnswer {
        /// What is wrong.
        reason: String,
        /// The start of the raw answer.
        raw: String,
    },
    /// The planner is misconfigured.
    #[error("planner configuration: {0}")]
    Config(String),
}

/// A System 2 planner.
pub trait Planner: Send {
    /// A short name for reports (`gt`, `symbolic`, `llm:gpt-4o`).
    fn name(&self) -> String;

    /// Starts an episode.
    ///
    /// # Errors
    /// [`PlannerError`] when the planner cannot start (for example, a bad configuration).
    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError>;

    /// The Planner protocol: the whole plan from the first observation.
    ///
    /// # Errors
    /// [`PlannerError`] when no plan can be produced.
    fn plan(&mut self, obs: &Observation) -> Result<Vec<Decision>, PlannerError>;

    /// The closed loop: the next decision given the latest observation.
    ///
    /// # Errors
    /// [`PlannerError`] when no decision can be produced.
    fn next(&mut self, obs: &Observation) -> Result<Decision, PlannerError>;

    /// Records an observation without deciding (the bench calls it after every executed subgoal,
    /// so memory and VideoQA answers can use everything seen).
    fn observe(&mut self, obs: &Observation) {
        let _ = obs;
    }

    /// Answers a binary VideoQA question about the episode just run.
    ///
    /// # Errors
    /// [`PlannerError`] when no answer can be produced.
    fn answer(&mut self, question: &str, query: &QaQuery) -> Result<bool, PlannerError>;

    /// What the planner has used so far in this episode.
    fn usage(&self) -> Usage {
        Usage::default()
    }
}

/// Answers a VideoQA query from a history of observed views.
pub fn answer_from_history(info: &SceneInfo, history: &[View], query: &QaQuery) -> bool {
    let first = |p: &Predicate| history.iter().position(|v| v.to_state().eval(info, p));
    match query {
        QaQuery::Happened { pred } => first(pred).is_some(),
        QaQuery::Before {
            first: a,
            second: b,
        } => match (first(a), first(b)) {
            (Some(x), Some(y)) => x < y,
            _ => false,
        },
        QaQuery::AtEnd { pred } => history
            .last()
            .is_some_and(|v| v.to_state().eval(info, pred)),
    }
}

/// The GT-plan planner: the task's canonical steps, in order, with their annotated modes.
#[derive(Debug, Clone)]
pub struct GtPlanner {
    steps: Vec<(Skill, Mode)>,
    next: usize,
    segment_issued: Option<usize>,
    history: Vec<View>,
    info: Option<Arc<SceneInfo>>,
}

impl GtPlanner {
    /// A GT planner over `(skill, explore?)` steps.
    pub fn new(steps: Vec<(Skill, bool)>) -> GtPlanner {
        GtPlanner {
            steps: steps
                .into_iter()
                .map(|(s, e)| (s, if e { Mode::Explore } else { Mode::Execute }))
                .collect(),
            next: 0,
            segment_issued: None,
            history: Vec::new(),
            info: None,
        }
    }
}

impl Planner for GtPlanner {
    fn name(&self) -> String {
        "gt".into()
    }

    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError> {
        self.next = 0;
        self.segment_issued = None;
        self.history.clear();
        self.info = Some(brief.scene.clone());
        Ok(())
    }

    fn plan(&mut self, obs: &Observation) -> Result<Vec<Decision>, PlannerError> {
        self.observe(obs);
        Ok(self
            .steps
            .iter()
            .map(|(s, m)| Decision::act(s.clone(), *m))
            .collect())
    }

    fn next(&mut self, obs: &Observation) -> Result<Decision, PlannerError> {
        self.observe(obs);
        if let Some(seg) = obs.segment {
            if self.segment_issued == Some(seg) {
                return Ok(Decision::finished());
            }
            self.segment_issued = Some(seg);
            return Ok(match self.steps.get(seg) {
                Some((s, m)) => Decision::act(s.clone(), *m),
                None => Decision::finished(),
            });
        }
        let d = match self.steps.get(self.next) {
            Some((s, m)) => Decision::act(s.clone(), *m),
            None => Decision::finished(),
        };
        self.next += 1;
        Ok(d)
    }

    fn observe(&mut self, obs: &Observation) {
        if self.history.last() != Some(&obs.view) {
            self.history.push(obs.view.clone());
        }
    }

    fn answer(&mut self, _question: &str, query: &QaQuery) -> Result<bool, PlannerError> {
        let info = self
            .info
            .as_ref()
            .ok_or(PlannerError::Config("answer before begin".into()))?;
        Ok(answer_from_history(info, &self.history, query))
    }
}
