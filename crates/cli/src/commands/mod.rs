//! One module per command group.

pub mod assets;
pub mod bddl;
pub mod bench;
pub mod dataset;
pub mod doctor;
pub mod eval;
pub mod r#gen;
pub mod merge;
pub mod physical_bench;
pub mod render_bench;
pub mod scene;
pub mod sim_bench;
pub mod skills_bench;
pub mod task;
