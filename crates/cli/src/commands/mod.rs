//! One module per command group.

pub mod assets;
pub mod bddl;
pub mod doctor;
