//! `cerebra bench render`: frame time and image distance of each mesh detail level, over LIBERO's
//! scenes and RoboCerebra's three.

use std::path::PathBuf;

use anyhow::Context;
use cerebra_assets::Install;
use cerebra_env::CompiledTask;
use cerebra_env::render_bench::{SceneFigures, measure};
use cerebra_scene::AssetPaths;
use cerebra_sim::MeshDetail;

use super::eval::installed;
use super::sim_bench::{commit, loadavg, machine};
use crate::output::{OutputFormat, Status, print_json, print_stdout};

/// Arguments of `cerebra bench render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// BDDL tasks (default: the first task of libero_spatial, libero_object, libero_goal and
    /// libero_10, one task of each of libero_90's 20 scenes, and RoboCerebra's coffee table,
    /// kitchen and study from `tools/reference/rc_bddl`). Init row 0 of the task's
    /// `.pruned_init` is used where it has one, else the task's own reset.
    #[arg(long, num_args = 1..)]
    bddl: Vec<PathBuf>,
    /// Image side in pixels.
    #[arg(long, default_value_t = 224)]
    size: usize,
    /// Renders of each frame for its time.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Also write the JSON result to this file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    output_format: OutputFormat,
}

/// The BDDL files of `dir`, sorted.
fn bddl_files(dir: &std::path::Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("could not read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "bddl"))
        .collect();
    v.sort();
    Ok(v)
}

/// The default scenes: every LIBERO scene once, and RoboCerebra's three.
fn default_tasks(install: &Install) -> anyhow::Result<Vec<PathBuf>> {
    let dir = install.bddl_dir();
    let mut tasks = Vec::new();
    for suite in [
        "libero_spatial",
        "libero_object",
        "libero_goal",
        "libero_10",
    ] {
        tasks.extend(bddl_files(&dir.join(suite))?.into_iter().take(1));
    }
    // libero_90's files are named <SCENE>_<task>; one per scene.
    let mut seen = std::collections::BTreeSet::new();
    for p in bddl_files(&dir.join("libero_90"))? {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let scene = stem
            .split('_')
            .take_while(|w| {
                w.chars()
                    .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit())
            })
            .collect::<Vec<_>>()
            .join("_");
        if seen.insert(scene) {
            tasks.push(p);
        }
    }
    if let Some(rc) = installed("tools/reference/rc_bddl") {
        tasks.extend(bddl_files(&rc)?);
    }
    Ok(tasks)
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let install = Install::discover()?;
    let assets = AssetPaths::of(&install);
    let tasks = if args.bddl.is_empty() {
        default_tasks(&install)?
    } else {
        args.bddl.clone()
    };
    let load_before = loadavg();
    let mut scenes: Vec<SceneFigures> = Vec::new();
    let bar = cerebra_bench::progress::counter(tasks.len() as u64, "scenes", false);
    for bddl in &tasks {
        let name = bddl
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("task")
            .to_string();
        bar.set_message(name.clone());
        let result = (|| -> anyhow::Result<SceneFigures> {
            let task = CompiledTask::load(bddl, &assets)?;
            let init = init_file(&install, bddl);
            let row = match init.as_deref().map(|p| cerebra_env::init_row(p, 0)) {
                Some(Ok(row)) => row,
                _ => task.reset(0, None)?.flat_state(),
            };
            Ok(measure(
                &name,
                &task,
                &row,
                args.size.clamp(16, 1024),
                &MeshDetail::ALL,
                args.repeats.max(1),
            )?)
        })();
        match result {
            Ok(s) => scenes.push(s),
            Err(e) => bar.println(format!("{}: {e:#}", bddl.display())),
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let summary = summarise(&scenes);
    let value = serde_json::json!({
        "schema": "cerebra.bench/1", "bench": "render", "size": args.size,
        "mujoco": cerebra_sim::mujoco_version(), "gl": cerebra_sim::render_check(8, 8).ok().and_then(|r| r.gl_renderer),
        "summary": summary, "scenes": scenes,
        "machine": machine(), "commit": commit(),
        "load_average_before": load_before, "load_average_after": loadavg(),
    });
    if let Some(out) = &args.out {
        std::fs::write(out, serde_json::to_string_pretty(&value)? + "\n")
            .with_context(|| format!("could not write {}", out.display()))?;
    }
    match args.output_format {
        OutputFormat::Json => print_json(&value)?,
        OutputFormat::Text => print_stdout(&table(&scenes, &summary, &value))?,
    }
    Ok(if scenes.len() == tasks.len() {
        Status::Success
    } else {
        Status::Failure
    })
}

/// The init file of a task in the installation (`<init_dir>/<suite>/<stem>.pruned_init`).
fn init_file(install: &Install, bddl: &std::path::Path) -> Option<PathBuf> {
    let suite = bddl.parent()?.file_name()?;
    let stem = bddl.file_stem()?.to_str()?;
    let p = install
        .init_dir()
        .join(suite)
        .join(format!("{stem}.pruned_init"));
    p.is_file().then_some(p)
}

/// Per level over every scene: mean frame time, speed-up over full detail, mean and worst image
/// distance, triangles.
fn summarise(scenes: &[SceneFigures]) -> Vec<serde_json::Value> {
    MeshDetail::ALL
        .iter()
        .map(|d| {
            let rows: Vec<_> = scenes
                .iter()
                .filter_map(|s| {
                    let full = s.levels.first()?;
                    let l = s.levels.iter().find(|l| l.detail == d.name())?;
                    Some((full, l))
                })
                .collect();
            let n = rows.len().max(1) as f64;
            let ms = rows.iter().map(|(_, l)| l.ms_per_frame).sum::<f64>() / n;
            let full_ms = rows.iter().map(|(f, _)| f.ms_per_frame).sum::<f64>() / n;
            let tris = rows.iter().map(|(_, l)| l.triangles).sum::<usize>() as f64 / n;
            let full_tris = rows.iter().map(|(f, _)| f.triangles).sum::<usize>() as f64 / n;
            serde_json::json!({
                "detail": d.name(),
                "ms_per_frame": ms,
                "speedup": if ms > 0.0 { full_ms / ms } else { 0.0 },
                "triangles": tris,
                "triangle_share": if full_tris > 0.0 { tris / full_tris } else { 0.0 },
                "mad_mean": rows.iter().map(|(_, l)| l.mad).sum::<f64>() / n,
                "mad_worst_scene": rows.iter().map(|(_, l)| l.mad).fold(0.0, f64::max),
                "mad_worst_frame": rows.iter().map(|(_, l)| l.mad_max).fold(0.0, f64::max),
                "scenes": rows.len(),
            })
        })
        .collect()
}

fn table(scenes: &[SceneFigures], summary: &[serde_json::Value], v: &serde_json::Value) -> String {
    let size = scenes.first().map_or(0, |s| s.size);
    let mut t = format!(
        "render cost per mesh detail level, {size}x{size}, {} scenes, MuJoCo {}, {}\n\n",
        scenes.len(),
        cerebra_sim::mujoco_version(),
        v["gl"].as_str().unwrap_or("GL unknown"),
    );
    t += "| level | ms/frame | speed-up | triangles | share | MAD mean | MAD worst scene | MAD worst frame |\n";
    t += "|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for s in summary {
        let f = |k: &str| s[k].as_f64().unwrap_or(0.0);
        t += &format!(
            "| {} | {:.1} | {:.2} | {:.0} | {:.1} % | {:.2} | {:.2} | {:.2} |\n",
            s["detail"].as_str().unwrap_or(""),
            f("ms_per_frame"),
            f("speedup"),
            f("triangles"),
            100.0 * f("triangle_share"),
            f("mad_mean"),
            f("mad_worst_scene"),
            f("mad_worst_frame"),
        );
    }
    t += "\nper scene (ms/frame, MAD):\n\n| scene |";
    for d in MeshDetail::ALL {
        t += &format!(" {} |", d.name());
    }
    t += "\n|---|";
    t += &"---:|".repeat(MeshDetail::ALL.len());
    t += "\n";
    for s in scenes {
        t += &format!("| {} |", s.task);
        for l in &s.levels {
            t += &format!(" {:.1} ms, {:.2} |", l.ms_per_frame, l.mad);
        }
        t += "\n";
    }
    t += &format!(
        "\nMAD: mean absolute difference from the full-detail frame, 0-255 per channel; machine: {}; commit {}; load average {} before, {} after\n",
        v["machine"].as_str().unwrap_or(""),
        v["commit"].as_str().unwrap_or("unknown"),
        v["load_average_before"],
        v["load_average_after"]
    );
    t
}
