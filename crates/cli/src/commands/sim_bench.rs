//! `cerebra bench sim`: the physical backend's speed, side by side with LIBERO's.

use std::path::PathBuf;

use anyhow::Context;
use cerebra_assets::Install;
use cerebra_scene::AssetPaths;

use crate::output::{OutputFormat, Status, print_json, print_stdout};

/// Arguments of `cerebra bench sim`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// BDDL task (default: libero_spatial's first task, LIBERO's measured scene).
    #[arg(long)]
    bddl: Option<PathBuf>,
    /// Init-state file (default: the task's `.pruned_init`; row 0 is used).
    #[arg(long)]
    init: Option<PathBuf>,
    /// Control steps per measurement without rendering.
    #[arg(long, default_value_t = 400)]
    steps: usize,
    /// Only the raw physics and control-loop figures (no cameras, no resets): seconds, not
    /// minutes, for repeated scaling checks.
    #[arg(long)]
    control_only: bool,
    /// JSON from `tools/reference/bench.py` (LIBERO's figures) to print ratios against.
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    output_format: OutputFormat,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let install = Install::discover()?;
    let task = "pick_up_the_black_bowl_between_the_plate_and_the_ramekin_and_place_it_on_the_plate";
    let bddl = args.bddl.unwrap_or_else(|| {
        install
            .bddl_dir()
            .join("libero_spatial")
            .join(format!("{task}.bddl"))
    });
    let init = args.init.unwrap_or_else(|| {
        let suite = bddl
            .parent()
            .and_then(|p| p.file_name())
            .map(PathBuf::from)
            .unwrap_or_default();
        let stem = bddl.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        install
            .init_dir()
            .join(suite)
            .join(format!("{stem}.pruned_init"))
    });
    let load_before = loadavg();
    let report = cerebra_env::bench::run(
        &bddl,
        &init,
        &AssetPaths::of(&install),
        args.steps.max(10),
        args.control_only,
    )
    .with_context(|| format!("benchmark of {} failed", bddl.display()))?;
    let reference: Option<serde_json::Value> = match &args.reference {
        Some(p) => Some(serde_json::from_str(
            &std::fs::read_to_string(p)
                .with_context(|| format!("could not read {}", p.display()))?,
        )?),
        None => None,
    };
    let lookup = |name: &str| -> Option<f64> {
        reference.as_ref()?["figures"]
            .as_array()?
            .iter()
            .find(|f| f["name"] == name)?["value"]
            .as_f64()
    };
    let raw = report
        .figures
        .iter()
        .find(|f| f.name == "raw mj_step (physics limit)")
        .map(|f| f.value);
    let mut rows = Vec::new();
    for f in &report.figures {
        let libero = lookup(&f.name).or_else(|| {
            if f.name == "set_state(row) + mj_forward" {
                lookup("set_init_state(row)")
            } else {
                None
            }
        });
        let ratio = libero.map(|l| {
            if f.unit == "ms" {
                l / f.value
            } else {
                f.value / l
            }
        });
        let of_limit = if f.unit == "control steps/s" {
            raw.map(|r| f.value / r)
        } else {
            None
        };
        rows.push(serde_json::json!({
            "name": f.name, "value": f.value, "unit": f.unit,
            "libero": libero, "speedup_vs_libero": ratio, "fraction_of_physics_limit": of_limit,
        }));
    }
    let value = serde_json::json!({
        "schema": "cerebra.bench/1", "backend": "physical", "task": report.task, "nq": report.nq,
        "mujoco": cerebra_sim::mujoco_version(), "figures": rows,
        "machine": machine(), "commit": commit(),
        "load_average_before": load_before, "load_average_after": loadavg(),
    });
    match args.output_format {
        OutputFormat::Json => print_json(&value)?,
        OutputFormat::Text => {
            let mut t = format!(
                "physical backend, {} (nq {}), MuJoCo {}\n{:<52} {:>12} {:<16} {:>10} {:>9} {:>8}\n",
                report.task,
                report.nq,
                cerebra_sim::mujoco_version(),
                "measurement",
                "value",
                "unit",
                "LIBERO",
                "speedup",
                "of limit"
            );
            for r in &rows {
                let f = |v: &serde_json::Value, p: usize| {
                    v.as_f64()
                        .map(|x| format!("{x:.p$}"))
                        .unwrap_or_else(|| "-".into())
                };
                t += &format!(
                    "{:<52} {:>12} {:<16} {:>10} {:>9} {:>8}\n",
                    r["name"].as_str().unwrap_or(""),
                    f(&r["value"], 2),
                    r["unit"].as_str().unwrap_or(""),
                    f(&r["libero"], 2),
                    f(&r["speedup_vs_libero"], 1),
                    f(&r["fraction_of_physics_limit"], 2)
                );
            }
            t += &format!(
                "machine: {}; commit {}; load average {} before, {} after\n",
                value["machine"].as_str().unwrap_or(""),
                value["commit"].as_str().unwrap_or("unknown"),
                value["load_average_before"],
                value["load_average_after"]
            );
            print_stdout(&t)?;
        }
    }
    Ok(Status::Success)
}

/// The 1-minute load average (other work on the machine bounds the 2-thread figure).
pub(crate) fn loadavg() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Host name, CPU model and logical CPU count.
pub(crate) fn machine() -> String {
    let host = std::fs::read_to_string("/etc/hostname").unwrap_or_default();
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_default();
    let n = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{}, {cpu}, {n} CPUs", host.trim())
}

/// The checked-out commit, when run inside the repository.
pub(crate) fn commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}
