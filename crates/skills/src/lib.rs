//! Scripted System 1: skills that act on a LIBERO scene only through the 7-D OSC_POSE action
//! (translation and axis-angle deltas in [−1, 1], gripper ±1), reading targets from the
//! simulator: body and site poses, geom bounds, joint axes and values, contacts.
//!
//! No skill writes the state: every motion is closed-loop waypoint following through the same
//! interface a learned policy uses, so the scripted controller is a fair yardstick.
//!
//! # Modules
//!
//! - [`SkillRunner`] runs one skill: asked for one [`Command`] per control step, it ends with
//!   success or a named [`Failure`]; [`Settings`] are its step budget and speeds. Its parts
//!   live under the private `runner` module:
//!   - `runner/mod.rs`: the runner's state, the stages of a skill, and the dispatch from a
//!     skill's action type to its state machine (`SkillRunner::decide`);
//!   - `motion.rs`: the queue of motion operations and their interpreter;
//!   - `pose.rs` ([`down`]), `hand.rs`, `grasp.rs`, `target.rs`, `enclosure.rs`: hand
//!     orientations, the box model of the hand, grasp synthesis, place targets and regions
//!     under a roof;
//!   - one file per skill state machine: `pick.rs`, `place.rs`, `drawer.rs`, `door.rs`,
//!     `knob.rs`, `slide.rs`, `pour.rs`.
//! - [`geometry`]: what the skills read from the simulator (bounds, surfaces, the gripper,
//!   joints, regions).
//! - [`servo`]: the OSC_POSE action towards a target pose.
//! - [`math`]: the workspace's rotation and vector helpers.
//!
//! # Adding a skill
//!
//! A new skill is one file under `src/runner/` with an `impl SkillRunner` block holding its
//! state machine, `fn name(&mut self, task, sim, stage) -> Result<Option<Command>, Failure>`:
//! at each stage it reads the scene and queues motion operations ending in the next decision
//! point (`self.mv(..)`, `self.hold(..)`, `self.then(Stage::..)`), returns
//! `Ok(Some(Command::Done))` or an error to end. Add the file's `mod` line in
//! `runner/mod.rs` and one arm for its action type in `SkillRunner::decide`.
//!
//! # Debug output
//!
//! Through [`tracing`], with no subscriber installed here: `debug` events for the decisions
//! (grasp candidates, place and insert targets, drawer handles, pour verdicts) and `trace`
//! events for per-step output (each finished move, each enclosure pose tried, scene geoms),
//! inside a `skill` span and a `decide` span carrying the stage.

pub mod geometry;
pub mod math;
mod runner;
pub mod servo;

pub use runner::{Command, Failure, Settings, SkillRunner, down};
