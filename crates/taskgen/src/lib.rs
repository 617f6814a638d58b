//! Task generation: RoboCerebra's pipeline from sampled objects to verified long-horizon tasks.
//!
//! # Overview
//! - [`objects`]: objects sampled from a scene with their structured representation (category,
//!   affordances from the asset class table, spatial context).
//! - [`embedded`]: the generator that needs no model: seeded procedural composition of household
//!   activities over a scene's roles ([`scenes`]), with the variants of every task type.
//! - [`llm`]: the cascaded generation through an OpenAI-compatible chat-completions server, five
//!   versioned prompt stages (task and steps, their verification, primitive actions, affordances,
//!   format verification) whose answer is compiled by the same rules.
//! - [`verify`]: rule-based compilation into BDDL, steps and goals, the symbolic verification loop
//!   and verification by execution (the GT plan under the scripted System 1 in physics).
//! - [`pipeline`]: a generation run: task folders, the rejection log, resumable verdicts.
//! - [`stats`]: suite statistics (steps per task, action types, categories per task).
//!
//! Same seed, same tasks: every candidate is drawn from its own seeded stream, and a run keeps the
//! first accepted candidates of each type in index order whatever the number of workers.
//!
//! ```
//! use cerebra_taskgen::embedded::{LEN_MEAN, candidate};
//! use cerebra_taskgen::verify;
//! use cerebra_world::TaskType;
//!
//! // The first Ideal candidate of seed 1, compiled by rule and replayed on the symbolic world.
//! let c = candidate(1, TaskType::Ideal, None, 0, &[], LEN_MEAN);
//! let task = verify::compile_checked(&c.draft, None).expect("the generator's drafts compile");
//! assert!(task.spec.steps.len() >= 2);
//! assert_eq!(c.id, candidate(1, TaskType::Ideal, None, 0, &[], LEN_MEAN).id);
//! verify::verify_symbolic(&task).expect("its GT plan replays");
//! ```

pub mod embedded;
pub mod llm;
pub mod objects;
pub mod pipeline;
pub mod scenes;
pub mod scripted_model;
pub mod stats;
pub mod verify;

/// The version of the prompt templates under `prompts/`.
pub const PROMPT_VERSION: &str = "v1";
