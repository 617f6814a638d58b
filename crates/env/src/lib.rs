//! A LIBERO-compatible environment on MuJoCo: compose and compile a BDDL task, reset it as
//! LIBERO does (seeded fixture placement, init rows), evaluate LIBERO's goal predicates.

mod control_loop;
mod env;
mod gym;
pub use control_loop::{Controller, RobotIds, SUBSTEPS};
pub use gym::{Env, EnvConfig, GymObservation, Image, ObsTiming, StepResult};
pub mod bench;
pub mod monitors;
pub mod predicates;
pub use env::*;
