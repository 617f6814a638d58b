//! `cerebra merge`: combine shard journals of one run into one result.

use std::path::PathBuf;

use cerebra_bench::report::Results;
use cerebra_bench::run::merge;

use super::eval::{TableArg, print_results};
use crate::output::{Global, OutputFormat, Status};

/// Arguments of `cerebra merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Journals written by `cerebra eval --shard i/n` (any order; duplicates are harmless).
    #[arg(required = true)]
    pub journals: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub output_format: OutputFormat,
    /// Table format for text output.
    #[arg(long, value_enum, default_value_t)]
    pub table: TableArg,
    /// Also write results.json, results.md, results.tex and results.csv into this folder.
    #[arg(long)]
    pub report: Option<PathBuf>,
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
    if let Some(dir) = &a.report {
        r.write_all(dir)?;
        eprintln!("report: {}/results.{{json,md,tex,csv}}", dir.display());
    }
    print_results(&r, a.output_format, a.table, &m.config.planner.label())?;
    Ok(if m.missing.is_empty() {
        Status::Success
    } else {
        Status::Failure
    })
}
