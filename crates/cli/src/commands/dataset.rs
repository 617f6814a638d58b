//! `cerebra collect`, `cerebra render`, `cerebra dataset …` and `cerebra stats`: demonstrations,
//! their camera observations, case folders, the progress set and suite statistics.

use std::path::{Path, PathBuf};

use anyhow::Context;
use cerebra_bench::run::Shard;
use cerebra_dataset::{cases, collect, plot, progress_set, render, stats, suite};

use crate::output::{Global, Status, print_json, print_stdout};

fn home() -> anyhow::Result<PathBuf> {
    Ok(cerebra_assets::Install::discover()?.root().to_path_buf())
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)? + "\n";
    cerebra_dataset::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// Arguments of `cerebra collect`.
#[derive(Debug, clap::Args)]
pub struct CollectArgs {
    /// The suite whose task folders are the variants (e.g. suite/robocerebra/train).
    #[arg(long)]
    suite: PathBuf,
    /// Successful demonstrations wanted per variant.
    #[arg(long, default_value_t = 10)]
    per_variant: usize,
    /// Attempts allowed per variant (default: 3 × --per-variant).
    #[arg(long)]
    max_attempts: Option<usize>,
    /// Output folder (trajectories/, collect.json).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    workers: usize,
    /// Base placement seed: attempt k starts from the placement of reset seed (seed + k).
    #[arg(long, default_value_t = 0)]
    seed: u32,
    /// Control steps System 1 may spend on one step.
    #[arg(long, default_value_t = cerebra_bench::backend::RECORD_BUDGET)]
    budget: usize,
    /// Only variants whose id contains this text (repeatable).
    #[arg(long = "only")]
    only: Vec<String>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `cerebra collect`.
pub fn collect(global: &Global, a: CollectArgs) -> anyhow::Result<Status> {
    let mut variants = suite::load(&a.suite)?;
    if !a.only.is_empty() {
        variants.retain(|v| a.only.iter().any(|o| v.id.contains(o.as_str())));
        anyhow::ensure!(
            !variants.is_empty(),
            "{}: no variant matches --only {:?}",
            a.suite.display(),
            a.only
        );
    }
    let mut cfg = collect::CollectConfig::new(home()?, a.out.clone());
    cfg.per_variant = a.per_variant;
    cfg.max_attempts = a.max_attempts.unwrap_or(3 * a.per_variant);
    cfg.seed = a.seed;
    cfg.budget = a.budget;
    cfg.workers = a.workers.max(1);
    cfg.quiet = global.no_progress || a.json;
    let sum = collect::collect(&variants, &cfg)?;
    let report = serde_json::json!({
        "schema": "cerebra.collect/1",
        "suite": a.suite.display().to_string(),
        "per_variant": cfg.per_variant,
        "max_attempts": cfg.max_attempts,
        "seed": cfg.seed,
        "budget": cfg.budget,
        "summary": sum,
        "trajectories_per_hour": sum.trajectories_per_hour(),
        "control_steps_per_s": sum.control_steps_per_s(),
    });
    write_json(&a.out.join("collect.json"), &report)?;
    for e in &sum.errors {
        eprintln!("warning: {e}");
    }
    if a.json {
        print_json(&report)?;
    } else {
        let mut text = format!(
            "{} variants: {} attempts run now ({} successful, {} resumed), {:.1} trajectories/h, {:.0} control steps/s on {} worker(s), {:.0} s\n\n| variant | attempts | successes |\n|---|---:|---:|\n",
            sum.variants,
            sum.attempts_run,
            sum.successes_run,
            sum.resumed,
            sum.trajectories_per_hour(),
            sum.control_steps_per_s(),
            sum.workers,
            sum.wall_s
        );
        if !sum.refreshed.is_empty() {
            text.insert_str(
                0,
                &format!(
                    "{} variant(s) reworded since their recording: the kept tasks and the step instructions of their attempts were rewritten ({})\n",
                    sum.refreshed.len(),
                    sum.refreshed.join(", ")
                ),
            );
        }
        for v in &sum.per_variant {
            text.push_str(&format!(
                "| {} | {} | {} |\n",
                v.variant, v.attempts, v.successes
            ));
        }
        print_stdout(&text)?;
    }
    let short = sum
        .per_variant
        .iter()
        .any(|v| v.successes < cfg.per_variant);
    Ok(if sum.errors.is_empty() && !short {
        Status::Success
    } else {
        Status::Failure
    })
}

/// Arguments of `cerebra render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The demonstration set (the --out of `cerebra collect`).
    #[arg(long)]
    demos: PathBuf,
    /// This worker's shard `i/n` (default: from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT or
    /// JOB_COMPLETION_INDEX/CEREBRA_SHARD_COUNT, else 0/1).
    #[arg(long)]
    shard: Option<String>,
    /// Image side in pixels.
    #[arg(long, default_value_t = 256)]
    size: usize,
    /// Render failed attempts too.
    #[arg(long)]
    failed: bool,
    /// Render at most N attempts of the shard.
    #[arg(long)]
    limit: Option<usize>,
    #[command(flatten)]
    look: super::scene::LookArgs,
    /// Threads rendering at once (default: every core).
    #[arg(long)]
    workers: Option<usize>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `cerebra render`.
pub fn render(global: &Global, a: RenderArgs) -> anyhow::Result<Status> {
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(anyhow::Error::msg)?,
        None => Shard::from_env().unwrap_or(Shard { index: 0, count: 1 }),
    };
    let cfg = render::RenderConfig {
        home: home()?,
        demos: a.demos.clone(),
        shard,
        size: a.size,
        failed: a.failed,
        limit: a.limit,
        settings: a.look.settings(),
        workers: a
            .workers
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        quiet: global.no_progress || a.json,
    };
    let sum = render::render(&cfg)?;
    let report = serde_json::json!({
        "schema": "cerebra.render/1",
        "shard": format!("{}/{}", shard.index, shard.count),
        "summary": sum,
        "frames_per_s": sum.frames_per_s(),
        "images_per_s_rendering": sum.images_per_s(),
    });
    write_json(
        &a.demos
            .join(format!("render-{}-of-{}.json", shard.index, shard.count)),
        &report,
    )?;
    for e in &sum.errors {
        eprintln!("warning: {e}");
    }
    if a.json {
        print_json(&report)?;
    } else {
        print_stdout(&format!(
            "shard {}/{}: {} attempts, {} skipped, {} rendered: {} frames × {} cameras at {}², mesh detail {}, {} workers: {:.2} frames/s wall ({:.2} camera images/s per worker rendering, {:.0} s encoding)\n",
            shard.index,
            shard.count,
            sum.shard_attempts,
            sum.skipped,
            sum.rendered,
            sum.frames,
            render::CAMERAS.len(),
            sum.size,
            sum.mesh_detail,
            sum.workers,
            sum.frames_per_s(),
            sum.images_per_s(),
            sum.encode_s
        ))?;
    }
    Ok(if sum.errors.is_empty() {
        Status::Success
    } else {
        Status::Failure
    })
}

/// `cerebra dataset …`.
#[derive(Debug, clap::Subcommand)]
pub enum DatasetCmd {
    /// Write the successful demonstrations as RoboCerebraBench case folders (one per trajectory).
    Cases {
        /// The demonstration set.
        #[arg(long)]
        demos: PathBuf,
        /// Output root (`<TaskType>/<task>_demoNN/`).
        #[arg(long)]
        out: PathBuf,
        /// Demonstrations per variant.
        #[arg(long, default_value_t = 10)]
        per_variant: usize,
    },
    /// Reload case folders and replay them in physics: same final predicates (exit 1 if not).
    Verify {
        /// Root of the case folders.
        #[arg(long)]
        cases: PathBuf,
        /// Also write the report here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Write the successful demonstrations as a LeRobot v3.0 dataset (parquet + mp4 + meta).
    #[cfg(feature = "lerobot")]
    Lerobot {
        /// The demonstration set.
        #[arg(long)]
        demos: PathBuf,
        /// Output root of the dataset (replaced).
        #[arg(long)]
        out: PathBuf,
        /// Demonstrations per variant.
        #[arg(long, default_value_t = 10)]
        per_variant: usize,
        /// Only the variants of this problem class (its BDDL problem name, e.g.
        /// LIBERO_Kitchen_Tabletop_Manipulation; any case): one dataset holds one scene, because
        /// `observation.sim_state` has one width per data file.
        #[arg(long)]
        problem: Option<String>,
    },
    /// Reload a LeRobot dataset and replay it in physics: same final predicates (exit 1 if not).
    #[cfg(feature = "lerobot")]
    VerifyLerobot {
        /// The LeRobot dataset.
        #[arg(long)]
        root: PathBuf,
        /// The demonstration set it was written from (for the tasks' scenes).
        #[arg(long)]
        demos: PathBuf,
        /// Also write the report here.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Write the System 2 progress set (progress.jsonl: step clips, complete or incomplete).
    Progress {
        /// The demonstration set.
        #[arg(long)]
        demos: PathBuf,
        /// Output file (default: `<demos>/progress.jsonl`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Runs `cerebra dataset …`.
pub fn dataset(_global: &Global, cmd: DatasetCmd) -> anyhow::Result<Status> {
    match cmd {
        DatasetCmd::Cases {
            demos,
            out,
            per_variant,
        } => {
            let written = cases::export_cases(&demos, &out, per_variant)?;
            let mut text = format!("{} case folders under {}\n", written.len(), out.display());
            for w in &written {
                text.push_str(&format!(
                    "  {} ({} attempt {}, {} frames)\n",
                    w.dir.display(),
                    w.variant,
                    w.attempt,
                    w.frames
                ));
            }
            print_stdout(&text)?;
            Ok(Status::Success)
        }
        #[cfg(feature = "lerobot")]
        DatasetCmd::Lerobot {
            demos,
            out,
            per_variant,
            problem,
        } => {
            let sum = cerebra_dataset::lerobot::write(
                &demos,
                &out,
                &home()?,
                per_variant,
                problem.as_deref(),
            )?;
            print_stdout(&format!(
                "{}: LeRobot {} with {} episodes, {} frames, {} tasks, {} subtasks; videos: {}\n",
                out.display(),
                cerebra_dataset::lerobot::CODEBASE_VERSION,
                sum.episodes,
                sum.frames,
                sum.tasks,
                sum.subtasks,
                if sum.videos.is_empty() {
                    format!("none ({})", sum.videos_missing.clone().unwrap_or_default())
                } else {
                    sum.videos.join(", ")
                }
            ))?;
            Ok(Status::Success)
        }
        #[cfg(feature = "lerobot")]
        DatasetCmd::VerifyLerobot {
            root,
            demos,
            report,
        } => {
            let results = cerebra_dataset::lerobot::verify(&root, &demos, &home()?)?;
            if let Some(p) = report {
                write_json(&p, &results)?;
            }
            print_stdout(&round_trip_table(&results))?;
            Ok(if results.iter().all(cases::RoundTrip::ok) {
                Status::Success
            } else {
                Status::Failure
            })
        }
        DatasetCmd::Verify {
            cases: root,
            report,
        } => {
            let dirs = cases::case_dirs(&root);
            anyhow::ensure!(
                !dirs.is_empty(),
                "{}: no case folders with {} found",
                root.display(),
                cases::CASE_DEMO
            );
            let home = home()?;
            let mut results = Vec::new();
            for d in &dirs {
                let mut r = cases::verify_case(d, &home)
                    .with_context(|| format!("round trip of {}", d.display()))?;
                r.source = suite::rel_id(&root, d);
                results.push(r);
            }
            let all_ok = results.iter().all(cases::RoundTrip::ok);
            let text = round_trip_table(&results);
            if let Some(p) = report {
                write_json(&p, &results)?;
            }
            print_stdout(&text)?;
            Ok(if all_ok {
                Status::Success
            } else {
                Status::Failure
            })
        }
        DatasetCmd::Progress { demos, out } => {
            let clips = progress_set::build(&demos)?;
            let path = out.unwrap_or_else(|| demos.join("progress.jsonl"));
            let sum = progress_set::write(&path, &clips)?;
            print_stdout(&format!(
                "{}: {} clips ({} complete, {} truncated, {} failed; {} with video)\n",
                path.display(),
                clips.len(),
                sum.complete,
                sum.truncated,
                sum.failed,
                sum.with_video
            ))?;
            Ok(Status::Success)
        }
    }
}

fn round_trip_table(results: &[cases::RoundTrip]) -> String {
    let mut text = String::from(
        "| source | frames | ranges | max state diff | replayed = recorded | loaded state = recorded | verdict |\n|---|---:|---|---:|---|---|---|\n",
    );
    for r in results {
        text.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {}{} | {} | {} |\n",
            r.source,
            r.frames,
            if r.ranges_match { "match" } else { "DIFFER" },
            r.max_state_diff,
            r.replayed == r.recorded,
            if r.actions_exact {
                ""
            } else {
                " (float32 actions)"
            },
            r.from_state.as_ref().is_none_or(|s| *s == r.recorded),
            if r.ok() { "ok" } else { "FAILED" }
        ));
    }
    let ok = results.iter().filter(|r| r.ok()).count();
    text.push_str(&format!(
        "\n{ok} of {} round trips reach the recorded final predicates\n",
        results.len()
    ));
    text
}

/// How `cerebra stats` prints.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum StatsFormat {
    /// Markdown tables.
    #[default]
    Md,
    /// JSON.
    Json,
    /// CSV.
    Csv,
    /// LaTeX tabulars.
    Latex,
}

/// Arguments of `cerebra stats`.
#[derive(Debug, clap::Args)]
pub struct StatsArgs {
    /// The suite (default: suite/robocerebra).
    #[arg(long)]
    suite: Option<PathBuf>,
    /// A demonstration set, for the trajectory-length distribution.
    #[arg(long)]
    demos: Option<PathBuf>,
    /// Output folder: stats.{md,json,csv,tex} and the plots (SVG and PNG).
    #[arg(long)]
    out: PathBuf,
    /// What goes to stdout.
    #[arg(long, value_enum, default_value_t)]
    output_format: StatsFormat,
}

/// Runs `cerebra stats`.
pub fn stats_cmd(_global: &Global, a: StatsArgs) -> anyhow::Result<Status> {
    let suite_dir = match a.suite {
        Some(s) => s,
        None => {
            let d = super::eval::installed("suite/robocerebra").ok_or_else(|| {
                anyhow::anyhow!(
                    "the default suite suite/robocerebra is not beside this installation (it is \
                     generated by the task generator); pass --suite DIR, e.g. --suite suite/starter"
                )
            })?;
            eprintln!("suite: {}", d.display());
            d
        }
    };
    let variants = suite::load(&suite_dir)?;
    let mut s = stats::suite_stats(&suite_dir, &variants);
    if let Some(d) = &a.demos {
        s.trajectories = Some(stats::trajectory_stats(d)?);
    }
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("could not create {}", a.out.display()))?;
    let md = stats::markdown(&s);
    let csv = stats::csv(&s);
    let tex = stats::latex(&s);
    for (name, text) in [("stats.md", &md), ("stats.csv", &csv), ("stats.tex", &tex)] {
        cerebra_dataset::write_atomic(&a.out.join(name), text.as_bytes())?;
    }
    write_json(&a.out.join("stats.json"), &s)?;
    let home = home()?;
    match plot::plot_all(&s, &home, &a.out) {
        Ok(files) => eprintln!("{} plots written to {}", files.len(), a.out.display()),
        Err(e) => eprintln!("warning: no plots: {e}"),
    }
    match a.output_format {
        StatsFormat::Md => print_stdout(&md)?,
        StatsFormat::Json => print_json(&s)?,
        StatsFormat::Csv => print_stdout(&csv)?,
        StatsFormat::Latex => print_stdout(&tex)?,
    }
    Ok(Status::Success)
}
