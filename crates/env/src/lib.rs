//! A LIBERO-compatible environment on MuJoCo: compose and compile a BDDL task, reset it as
//! LIBERO does (seeded fixture placement, init rows), evaluate LIBERO's goal predicates.

mod env;
pub mod predicates;
pub use env::*;
