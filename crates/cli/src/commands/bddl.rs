//! `cerebra bddl check|fmt`.

use std::path::PathBuf;

use crate::output::{Global, Status};

/// BDDL subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// Parse and validate files (exit 0 clean, 1 problems found, 2 could not run).
    Check {
        /// BDDL files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Print a file in canonical layout.
    Fmt {
        /// The BDDL file.
        file: PathBuf,
    },
}

/// Runs a BDDL subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    let _ = cmd;
    anyhow::bail!("bddl commands are not built yet")
}
