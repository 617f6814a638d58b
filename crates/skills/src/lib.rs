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
//! # Example
//!
//! ```
//! use std::f64::consts::FRAC_PI_2;
//!
//! use cerebra_skills::down;
//! use cerebra_skills::math::column;
//! use cerebra_skills::servo::{self, Target};
//!
//! // The servo's step towards a top-down target 1 cm above the hand and a quarter turn away.
//! let target = Target { pos: [0.0, 0.0, 0.11], rot: down(FRAC_PI_2), grip: 1.0 };
//! assert_eq!(column(&target.rot, 2), [0.0, 0.0, -1.0]); // `down`: the site's z axis points down
//! let (dist, angle) = servo::error([0.0, 0.0, 0.10], &down(0.0), &target);
//! assert!((dist - 0.01).abs() < 1e-12 && (angle - FRAC_PI_2).abs() < 1e-12);
//! // 1 cm is 0.2 of the 5 cm translation unit; the quarter turn about z is capped at 1.
//! let a = servo::action([0.0, 0.0, 0.10], &down(0.0), &target, 1.0, 1.0);
//! let want = [0.0, 0.0, 0.2, 0.0, 0.0, 1.0, 1.0];
//! assert!(a.iter().zip(want).all(|(x, w)| (x - w).abs() < 1e-9), "{a:?}");
//! ```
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
