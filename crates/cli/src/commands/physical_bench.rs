//! `cerebra bench physical`: the whole physical loop beside raw `mj_step`, render cost per planner
//! query, and the suite's wall time in paper and closed-loop mode.

use std::path::PathBuf;

use cerebra_assets::Install;
use cerebra_bench::physical_speed::{PhysicalSpeedConfig, bench_physical};
use cerebra_bench::progress::Bar;
use serde_json::json;

use super::eval::load_tasks;
use super::sim_bench::{commit, loadavg, machine};
use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Arguments of `cerebra bench physical`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Task folders (default: the starter suite).
    #[arg(long, num_args = 1..)]
    tasks: Vec<PathBuf>,
    /// Trials per task in the wall-time runs (both modes).
    #[arg(long, default_value_t = 5)]
    trials: u32,
    /// Episodes per task in the one-thread loop measurement.
    #[arg(long, default_value_t = 2)]
    loop_trials: u32,
    /// Workers of the wall-time runs.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Frames rendered per task for the render cost.
    #[arg(long, default_value_t = 3)]
    renders: usize,
    /// Also write `physical.json` and `physical.md` into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    output_format: OutputFormat,
}

/// Runs the benchmark.
pub fn run(global: &Global, args: Args) -> anyhow::Result<Status> {
    let home = Install::discover()?.root().to_path_buf();
    let (tasks, _) = load_tasks(&args.tasks, &[])?;
    let cfg = PhysicalSpeedConfig {
        loop_trials: args.loop_trials.max(1),
        trials: args.trials.max(1),
        threads: args.threads.max(1),
        renders: args.renders,
        ..PhysicalSpeedConfig::default()
    };
    let bar = Bar::new(global.no_progress || args.output_format == OutputFormat::Json);
    // Read before the run, which takes minutes: the checkout may move meanwhile.
    let (load_before, commit, machine) = (loadavg(), commit(), machine());
    let r = bench_physical(&tasks, &home, &cfg, &bar);
    let value = json!({
        "schema": "cerebra.bench-physical/1",
        "machine": machine,
        "commit": commit,
        "load_before": load_before,
        "load_after": loadavg(),
        "version": env!("CARGO_PKG_VERSION"),
        "result": r,
    });
    let header = format!(
        "physical backend, {} tasks, scripted System 1, symbolic planner, no video; {}, commit {}, load {:.2} → {:.2}\n\n",
        tasks.len(),
        machine,
        commit.clone().unwrap_or_else(|| "?".into()),
        load_before.unwrap_or(f64::NAN),
        loadavg().unwrap_or(f64::NAN)
    );
    let md = header + &r.markdown();
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(
            dir.join("physical.json"),
            serde_json::to_string_pretty(&value)? + "\n",
        )?;
        std::fs::write(dir.join("physical.md"), &md)?;
    }
    match args.output_format {
        OutputFormat::Json => print_json(&value)?,
        OutputFormat::Text => print_stdout(&md)?,
    }
    Ok(Status::Success)
}
