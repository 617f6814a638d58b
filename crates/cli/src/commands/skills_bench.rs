//! `cerebra bench skills`: GT plans of the LIBERO suites under the scripted System 1.

use std::path::PathBuf;

use anyhow::Context;
use cerebra_bench::skills_bench::{self, Config, SUITES};

use crate::output::{OutputFormat, Status, print_json, print_stdout};

/// Arguments of `cerebra bench skills`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A LIBERO suite (repeatable; default: all five).
    #[arg(long = "suite", value_parser = clap::builder::PossibleValuesParser::new(SUITES))]
    suites: Vec<String>,
    /// The first N init rows of each task (default: every row).
    #[arg(long)]
    rows: Option<usize>,
    /// Worker threads (default: the number of CPUs).
    #[arg(long)]
    workers: Option<usize>,
    /// Record an mp4 of up to N failed episodes per suite (needs ffmpeg).
    #[arg(long, default_value_t = 0)]
    videos: usize,
    /// Where videos go.
    #[arg(long, default_value = "runs/skills-videos")]
    video_dir: PathBuf,
    /// Also write the whole report (every episode) as JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    output_format: OutputFormat,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let home = cerebra_assets::Install::discover()?.root().to_path_buf();
    let suites = if args.suites.is_empty() {
        SUITES.iter().map(|s| s.to_string()).collect()
    } else {
        args.suites
    };
    let workers = args.workers.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let cfg = Config {
        home,
        suites,
        rows: args.rows,
        workers,
        videos: args.videos,
        video_dir: (args.videos > 0).then_some(args.video_dir),
        settings: Default::default(),
        quiet: args.quiet,
    };
    let report = skills_bench::run(&cfg).map_err(anyhow::Error::msg)?;
    if let Some(p) = &args.out {
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d)?;
        }
        std::fs::write(p, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("could not write {}", p.display()))?;
    }
    match args.output_format {
        OutputFormat::Json => print_json(&serde_json::json!({
            "schema": report.schema,
            "suites": report.suites,
            "control_steps_per_s": report.control_steps_per_s,
            "wall_s": report.wall_s,
            "workers": workers,
            "videos": report.videos,
        }))?,
        OutputFormat::Text => print_stdout(&format!(
            "{}\n{} control steps/s over {workers} workers, {:.0} s wall\n{}",
            skills_bench::markdown(&report),
            report.control_steps_per_s.round(),
            report.wall_s,
            report
                .videos
                .iter()
                .map(|p| format!("video: {}\n", p.display()))
                .collect::<String>()
        ))?,
    }
    Ok(Status::Success)
}
