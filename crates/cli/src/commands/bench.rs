//! `cerebra bench symbolic`: throughput of the symbolic backend.
//! `cerebra bench sim`: control steps/s of the physical backend (see `sim_bench.rs`).
//! `cerebra bench skills`: GT plans of LIBERO under the scripted System 1 (`skills_bench.rs`).
//! `cerebra bench physical`: the whole physical loop and suite wall times (`physical_bench.rs`).
//! `cerebra bench render`: frame time and image distance per mesh detail level (`render_bench.rs`).

use std::path::PathBuf;

use serde_json::json;

use super::eval::load_tasks;
use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// Symbolic skill steps per second and episodes per second with the symbolic planner.
    Symbolic {
        /// Task folders (default: the starter suite).
        #[arg(long, num_args = 1..)]
        tasks: Vec<PathBuf>,
        /// Seconds per measurement.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Also write the result to `<dir>/<date>-<host>/symbolic.json`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
    /// Physical backend: control steps/s with and without cameras, raw mj_step, resets.
    Sim(super::sim_bench::Args),
    /// GT plans of the LIBERO suites under the scripted System 1: success per suite and per
    /// skill, failure reasons, videos of failures.
    Skills(super::skills_bench::Args),
    /// The whole physical loop beside raw mj_step, render cost per planner query, and the
    /// suite's wall time in paper and closed-loop mode.
    Physical(super::physical_bench::Args),
    /// Frame time and image distance from the full-detail render of each mesh detail level,
    /// over LIBERO's scenes and RoboCerebra's three.
    Render(super::render_bench::Args),
}

/// Runs a benchmark.
pub fn run(global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    let (tasks, seconds, out, output_format) = match cmd {
        Cmd::Sim(args) => return super::sim_bench::run(args),
        Cmd::Skills(args) => return super::skills_bench::run(args),
        Cmd::Physical(args) => return super::physical_bench::run(global, args),
        Cmd::Render(args) => return super::render_bench::run(args),
        Cmd::Symbolic {
            tasks,
            seconds,
            out,
            output_format,
        } => (tasks, seconds, out, output_format),
    };
    let (tasks, _) = load_tasks(&tasks, &[])?;
    let r = cerebra_bench::speed::bench_symbolic(&tasks, seconds.max(0.1));
    let host = std::fs::read_to_string("/etc/hostname")
        .unwrap_or_else(|_| "host".into())
        .trim()
        .to_string();
    let value = json!({
        "schema": "cerebra.bench/1",
        "backend": "symbolic",
        "tasks": tasks.len(),
        "threads": r.threads,
        "skill_steps_per_s": r.skill_steps_per_s.round(),
        "episodes_per_s": r.episodes_per_s.round(),
        "episodes_per_s_parallel": r.episodes_per_s_parallel.round(),
        "skill_steps": r.skill_steps,
        "episodes": r.episodes,
        "host": host,
        "version": env!("CARGO_PKG_VERSION"),
    });
    if let Some(dir) = out {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs())
            .unwrap_or(0);
        let d = dir.join(format!("{}-{host}", civil_date(secs)));
        std::fs::create_dir_all(&d)?;
        std::fs::write(
            d.join("symbolic.json"),
            serde_json::to_string_pretty(&value)? + "\n",
        )?;
    }
    match output_format {
        OutputFormat::Json => print_json(&value)?,
        OutputFormat::Text => print_stdout(&format!(
            "symbolic backend, {} tasks\n  skill steps/s:        {:>12.0}\n  episodes/s (1 thread): {:>11.0}\n  episodes/s ({} threads): {:>9.0}\n",
            tasks.len(),
            r.skill_steps_per_s,
            r.episodes_per_s,
            r.threads,
            r.episodes_per_s_parallel
        ))?,
    }
    Ok(Status::Success)
}

/// `YYYY-MM-DD` of a Unix time (UTC).
fn civil_date(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    format!("{:04}-{m:02}-{d:02}", if m <= 2 { y + 1 } else { y })
}
