//! Scripted System 1: skills that act on a LIBERO scene only through the 7-D OSC_POSE action
//! (translation and axis-angle deltas in [−1, 1], gripper ±1), reading targets from the
//! simulator: body and site poses, geom bounds, joint axes and values, contacts.
//!
//! No skill writes the state: every motion is closed-loop waypoint following through the same
//! interface a learned policy uses, so the scripted controller is a fair yardstick.

pub mod geometry;
pub mod math;
mod runner;
pub mod servo;

pub use runner::{Command, Failure, Settings, SkillRunner, down};
