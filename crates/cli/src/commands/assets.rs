//! `cerebra assets list|show`.

use crate::output::{Global, OutputFormat, Status};

/// Asset catalog subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// List every category in the catalog.
    List {
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
    /// Show one category in detail.
    Show {
        /// Category name, e.g. `wooden_cabinet`.
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
}

/// Runs an assets subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    let _ = cmd;
    anyhow::bail!("assets commands are not built yet")
}
