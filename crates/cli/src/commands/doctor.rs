//! `cerebra doctor`.

use crate::output::{Global, OutputFormat, Status};

/// Doctor options.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub output_format: OutputFormat,
}

/// Runs the doctor.
pub fn run(_global: &Global, args: Args) -> anyhow::Result<Status> {
    let _ = args;
    anyhow::bail!("doctor is not built yet")
}
