//! `cerebra merge`: combine shard journals of one run into one result.

use std::path::PathBuf;

use cerebra_bench::report::Results;
use cerebra_bench::run::merge;

use super::eval::ResultsArgs;
use crate::output::{Global, Status};

/// Arguments of `cerebra merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Journals written by `cerebra eval --shard i/n` (any order; duplicates are harmless).
    #[arg(required = true)]
    pub journals: Vec<PathBuf>,
    /// How results are printed and saved.
    #[command(flatten)]
    pub results: ResultsArgs,
}

/// Runs `cerebra merge` (exit 1 when jobs are missing).
pub fn run(_global: &Global, a: Args) -> anyhow::Result<Status> {
    let paths: Vec<&std::path::Path> = a.journals.iter().map(PathBuf::as_path).collect();
    let m = merge(&paths)?;
    if !m.missing.is_empty() {
        eprintln!(
            "warning: {} of {} episodes are missing (first: {} trial {})",
            m.missing.len(),
            m.config.jobs().len(),
            m.missing[0].task,
            m.missing[0].trial
        );
    }
    if m.extra > 0 {
        eprintln!(
            "warning: {} records belong to no job of this configuration and were ignored",
            m.extra
        );
    }
    let r = Results::new(m.config.to_json(), &m.records, m.missing.len());
    a.results.emit(&r, &m.config.planner.label())?;
    Ok(if m.missing.is_empty() {
        Status::Success
    } else {
        Status::Failure
    })
}
