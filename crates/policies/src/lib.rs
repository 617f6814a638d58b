//! System 1 as a policy.
//!
//! A [`Policy`] receives, every control step, the observation and the step being executed
//! ([`StepCommand`]: its instruction text and, where known, its grounded skill) and returns one
//! or a chunk of 7-D OSC_POSE actions, with a status: still acting, done, or failed with a
//! reason. [`Policy::reset`] is called at every subgoal switch. The episode engine never knows
//! which policy runs: the scripted controller ([`ScriptedPolicy`]) is the first
//! implementation; a learned policy served over the network ([`LearnedPolicy`]) is the other,
//! through openpi's websocket protocol ([`OpenpiClient`]) or OpenVLA's REST deploy
//! ([`RestClient`]), with the observation mapping of [`ObsMapping`] and the chunk handling of
//! [`ChunkConfig`].
//!
//! # Modules
//! - [`wire`]: numpy arrays in msgpack (openpi) and in JSON (json-numpy), byte-compatible with
//!   the Python modules.
//! - [`mapping`]: LIBERO observation → the request a trained policy expects.
//! - [`learned`]: chunks, settle steps, latency, retries, the episode fault.
//!
//! # Example
//!
//! ```
//! use cerebra_policies::wire::{Field, NdArray, Request, json_numpy, msgpack_numpy};
//!
//! // A chunk of two actions, encoded as an openpi server replies, reads back unchanged.
//! let chunk = [[0.1, 0.0, -0.2, 0.0, 0.0, 0.05, -1.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]];
//! let reply = Request {
//!     fields: vec![("actions".into(), Field::Array(NdArray::f64_rows(&chunk)))],
//! };
//! let bytes = msgpack_numpy::pack(&reply);
//! assert_eq!(msgpack_numpy::reply_actions(&msgpack_numpy::unpack(&bytes)?)?, chunk);
//!
//! // In json_numpy, an array is the base64 of its little-endian bytes (1.0: `00 … f0 3f`).
//! let one = Request {
//!     fields: vec![("x".into(), Field::Array(NdArray::f64(&[1.0])))],
//! };
//! assert_eq!(
//!     json_numpy::pack(&one),
//!     br#"{"x": {"__numpy__": "AAAAAAAA8D8=", "dtype": "<f8", "shape": [1]}}"#
//! );
//! # Ok::<(), cerebra_policies::wire::WireError>(())
//! ```

use std::sync::Arc;

use cerebra_env::{CompiledTask, GymObservation};
use cerebra_sim::Sim;
use cerebra_skills::{Command, Failure, Settings, SkillRunner};
use cerebra_world::{SceneInfo, Skill};
use serde::{Deserialize, Serialize};

pub mod learned;
pub mod mapping;
mod openpi;
mod openvla;
pub mod replay;
pub mod transport;
pub mod wire;

pub use learned::{
    ChunkConfig, Connection, GripperMode, LatencySummary, LearnedConfig, LearnedPolicy,
};
pub use mapping::ObsMapping;
pub use openpi::OpenpiClient;
pub use openvla::RestClient;
pub use transport::{Transport, TransportError};

/// The step System 1 is asked to execute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepCommand {
    /// The instruction text a language-conditioned policy reads (the step, or the whole task
    /// for the VLA-only baseline).
    pub instruction: String,
    /// The grounded skill, when the caller has one.
    pub skill: Option<Skill>,
}

impl StepCommand {
    /// A command from a skill, with its canonical phrasing as the instruction.
    pub fn from_skill(skill: &Skill) -> StepCommand {
        StepCommand {
            instruction: skill.phrase(),
            skill: Some(skill.clone()),
        }
    }
}

/// What a policy sees each control step.
#[derive(Debug, Clone, Copy)]
pub struct PolicyInput<'a> {
    /// The observation with LIBERO's keys.
    pub obs: &'a GymObservation,
    /// The task (scene facts).
    pub task: &'a CompiledTask,
    /// The simulation, for privileged policies (the scripted controller); learned policies use
    /// only `obs`.
    pub sim: &'a Sim,
}

/// Where the policy stands after this call.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", content = "reason", rename_all = "snake_case")]
pub enum PolicyStatus {
    /// Still working on the step.
    Acting,
    /// It considers the step done.
    Done,
    /// It gave up, with a reason.
    Failed(String),
}

/// The actions to run (in order, open loop) and the status.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyOutput {
    /// 7-D actions in [−1, 1] (may be empty when the status is final).
    pub actions: Vec<[f64; 7]>,
    /// Status.
    pub status: PolicyStatus,
}

/// Errors a policy cannot recover from within the episode.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// The policy was asked to act before `reset`.
    #[error("the policy was asked to act before a step was given")]
    NoStep,
    /// The policy's backend (a server, a model) failed.
    #[error("policy backend failed: {0}")]
    Backend(String),
}

/// System 1.
pub trait Policy {
    /// A short name for results (`scripted`, `openpi`).
    fn name(&self) -> String;
    /// Starts a new step (a subgoal switch); forgets the previous one.
    fn reset(&mut self, step: &StepCommand) -> Result<(), PolicyError>;
    /// One query: the next action or chunk.
    fn act(&mut self, input: &PolicyInput<'_>) -> Result<PolicyOutput, PolicyError>;

    /// A new episode begins (before its first step): forget the previous one (queued actions,
    /// settle steps, a fault, latencies). Default: nothing to forget.
    fn begin_episode(&mut self) {}

    /// A failure outside the benchmark that spoiled this episode (the policy server could not be
    /// reached or went away): the run records the episode as interrupted, with this reason, and a
    /// rerun runs it again. Default: none.
    fn fault(&self) -> Option<String> {
        None
    }

    /// Milliseconds of every server query of this episode, from the observation to the decoded
    /// chunk. Default: none (a local policy).
    fn latencies_ms(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The cameras the policy reads (LIBERO camera names) and their rendered side. Default: none.
    fn cameras(&self) -> (Vec<String>, usize) {
        (Vec::new(), 0)
    }

    /// Whether the policy may read the camera images of the observation after the next control
    /// step (a chunked policy reads them only before a query, so the other steps need not
    /// render). Default: true.
    fn wants_images(&self) -> bool {
        true
    }
}

/// The scripted controller as a policy: the step's skill (or its text, grounded against the
/// scene) runs as a [`SkillRunner`], one action per call.
#[derive(Debug, Clone)]
pub struct ScriptedPolicy {
    settings: Settings,
    info: Option<Arc<SceneInfo>>,
    step: Option<StepCommand>,
    runner: Option<SkillRunner>,
    /// A failure found at reset (cannot ground), reported at the first `act`.
    pending: Option<String>,
}

impl ScriptedPolicy {
    /// A scripted policy; `info` lets it ground steps that carry only text.
    pub fn new(settings: Settings, info: Option<Arc<SceneInfo>>) -> ScriptedPolicy {
        ScriptedPolicy {
            settings,
            info,
            step: None,
            runner: None,
            pending: None,
        }
    }

    /// The skill being executed, once grounded.
    pub fn skill(&self) -> Option<&Skill> {
        self.runner.as_ref().map(SkillRunner::skill)
    }

    /// Control steps the current skill has taken.
    pub fn steps(&self) -> usize {
        self.runner.as_ref().map_or(0, SkillRunner::steps)
    }
}

impl Policy for ScriptedPolicy {
    fn name(&self) -> String {
        "scripted".into()
    }

    fn reset(&mut self, step: &StepCommand) -> Result<(), PolicyError> {
        self.step = Some(step.clone());
        self.runner = None;
        self.pending = None;
        Ok(())
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<PolicyOutput, PolicyError> {
        let failed = |reason: String| PolicyOutput {
            actions: Vec::new(),
            status: PolicyStatus::Failed(reason),
        };
        if let Some(reason) = &self.pending {
            return Ok(failed(reason.clone()));
        }
        if self.runner.is_none() {
            let step = self.step.as_ref().ok_or(PolicyError::NoStep)?;
            let skill = match (&step.skill, &self.info) {
                (Some(s), _) => s.clone(),
                (None, Some(info)) => match cerebra_world::ground(&step.instruction, info) {
                    Ok(s) => s,
                    Err(e) => {
                        self.pending = Some(format!("cannot_ground: {e}"));
                        return Ok(failed(format!("cannot_ground: {e}")));
                    }
                },
                (None, None) => {
                    let why = format!(
                        "cannot_ground: '{}' (no scene to ground against)",
                        step.instruction
                    );
                    self.pending = Some(why.clone());
                    return Ok(failed(why));
                }
            };
            match SkillRunner::new(input.task, input.sim, &skill, self.settings.clone()) {
                Ok(r) => self.runner = Some(r),
                Err(f) => {
                    let why = reason(&f);
                    self.pending = Some(why.clone());
                    return Ok(failed(why));
                }
            }
        }
        let Some(runner) = self.runner.as_mut() else {
            return Err(PolicyError::NoStep);
        };
        Ok(match runner.next(input.task, input.sim) {
            Command::Act(a) => PolicyOutput {
                actions: vec![a],
                status: PolicyStatus::Acting,
            },
            Command::Done => PolicyOutput {
                actions: Vec::new(),
                status: PolicyStatus::Done,
            },
            Command::Failed(f) => {
                let why = reason(&f);
                self.pending = Some(why.clone());
                failed(why)
            }
        })
    }
}

/// `label: detail` for a skill failure.
fn reason(f: &Failure) -> String {
    f.to_string()
}
