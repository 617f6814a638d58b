//! `cerebra bench physical`: the whole physical loop beside raw `mj_step`, render cost per planner
//! query, and the wall time of a suite in paper and closed-loop mode.
//!
//! - **Whole loop vs raw physics** (one thread): every task's scene is composed once (timed apart
//!   as setup), then episodes run through the shared engine with the scripted System 1 and the
//!   symbolic planner in paper mode, without video: planner queries, goal-monitor checks, anchor
//!   restores, the skills and the controller all count. The raw limit replays the very physics
//!   of those episodes (every state loaded, the controls the controller made from there) with
//!   plain `mj_step` on the same compiled model ([`cerebra_env::bench::raw_replay_seconds`]). The
//!   fraction is the raw time over the time the loop took.
//! - **Render cost per planner query**: one agentview frame rendered and PNG-encoded, as the
//!   backend does for a planner that sees images.
//! - **Wall time**: the suite through the runner on `threads` workers in both modes (anchors are
//!   prepared first and timed apart; they are cached on disk after the first run).
//!
//! Benchmarks measure; tests never assert on the numbers.

use std::path::Path;
use std::time::Instant;

use cerebra_planners::ObservationMode;
use cerebra_world::Task;
use serde::{Deserialize, Serialize};

use crate::backend::{Backend, PhysicalBackend, PhysicalOptions, World, compose};
use crate::episode::{EpisodeConfig, EpisodeKey, Switching, run_episode_on};
use crate::report::Results;
use crate::run::{
    ExecOptions, PhysicalRun, PlannerChoice, Progress, RunConfig, TaskRef, episode_seed, execute,
    prepare_anchors,
};

/// Settings of the benchmark.
#[derive(Debug, Clone)]
pub struct PhysicalSpeedConfig {
    /// Episodes per task in the one-thread loop measurement.
    pub loop_trials: u32,
    /// Trials per task in the wall-time runs.
    pub trials: u32,
    /// Workers of the wall-time runs.
    pub threads: usize,
    /// Frames rendered per task for the render cost.
    pub renders: usize,
    /// Run seed.
    pub seed: u64,
}

impl Default for PhysicalSpeedConfig {
    fn default() -> Self {
        PhysicalSpeedConfig {
            loop_trials: 2,
            trials: 5,
            threads: 2,
            renders: 3,
            seed: 7,
        }
    }
}

/// One task in the loop measurement.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TaskLoop {
    /// Task id.
    pub task: String,
    /// Episodes run.
    pub episodes: u32,
    /// Control steps the episodes ran.
    pub control_steps: usize,
    /// Seconds in the episodes.
    pub loop_s: f64,
    /// Thread CPU seconds in the episodes.
    pub loop_cpu_s: f64,
    /// Thread CPU seconds plain `mj_step` needs for the same physics.
    pub raw_cpu_s: f64,
    /// Seconds composing and compiling the scene.
    pub setup_s: f64,
    /// Plain `mj_step` replaying the same physics, in control steps per second.
    pub raw_steps_per_s: f64,
    /// Mean milliseconds to render and PNG-encode one agentview frame.
    pub render_ms: f64,
}

/// One wall-time run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModeWall {
    /// `paper` (anchor switching) or `closed-loop` (free running).
    pub mode: String,
    /// Episodes run.
    pub episodes: usize,
    /// Control steps over all episodes.
    pub control_steps: usize,
    /// Wall seconds.
    pub wall_s: f64,
    /// Workers.
    pub threads: usize,
    /// Overall SR of the run (percent).
    pub sr: f64,
    /// Whole-task success (percent).
    pub success: f64,
}

/// Benchmark results.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PhysicalSpeed {
    /// Seconds to prepare the anchors (recording them where the cache has none).
    pub anchors_s: f64,
    /// Per task, one thread.
    pub tasks: Vec<TaskLoop>,
    /// Whole loop, control steps per second on one thread (setup excluded).
    pub loop_steps_per_s: f64,
    /// Raw `mj_step` CPU time for the same physics over the loop's CPU time (one thread; CPU
    /// time does not grow while other work holds the cores).
    pub fraction_of_raw: f64,
    /// The same in wall time.
    pub fraction_of_raw_wall: f64,
    /// The CPU fraction with scene setup counted in the loop's time.
    pub fraction_of_raw_with_setup: f64,
    /// Mean render + PNG cost of one planner query's frame, milliseconds.
    pub render_ms_per_query: f64,
    /// Wall-time runs.
    pub walls: Vec<ModeWall>,
}

fn episode_config(switching: Switching) -> EpisodeConfig {
    EpisodeConfig {
        switching,
        observation: ObservationMode::Symbolic,
        segment_ticks: 150,
        ..EpisodeConfig::default()
    }
}

/// Runs the benchmark on `tasks`; `progress` sees the wall-time runs' episodes.
pub fn bench_physical(
    tasks: &[Task],
    home: &Path,
    cfg: &PhysicalSpeedConfig,
    progress: &dyn Progress,
) -> PhysicalSpeed {
    let t0 = Instant::now();
    let anchors = prepare_anchors(tasks, home, cfg.threads);
    let anchors_s = t0.elapsed().as_secs_f64();
    let paper = episode_config(Switching::Anchor);
    let mut out = Vec::new();
    for task in tasks {
        let Some(a) = anchors.get(&task.spec.key()).cloned() else {
            continue;
        };
        if a.states.is_empty() {
            continue;
        }
        let t = Instant::now();
        let Ok(scene) = compose(task, home) else {
            continue;
        };
        let model = scene.clone();
        let mut b = PhysicalBackend::new(
            task,
            scene,
            a,
            PhysicalBackend::scripted(task),
            PhysicalOptions {
                start_at_anchor: true,
                ..PhysicalOptions::default()
            },
        );
        // The backend's first start builds the simulator (data, reset draws, fixture poses): setup,
        // once per task and worker, like composing the scene.
        if b.start(cfg.seed).is_err() {
            continue;
        }
        let setup_s = t.elapsed().as_secs_f64();
        b.set_trace(true);
        let (mut loop_s, mut loop_cpu_s) = (0.0, 0.0);
        for trial in 0..cfg.loop_trials {
            let seed = episode_seed(cfg.seed, &task.spec.id, trial);
            let Ok(mut planner) = PlannerChoice::Symbolic { memory: true }.make(task, seed) else {
                continue;
            };
            let key = EpisodeKey {
                task: task.spec.key(),
                task_type: task.spec.task_type,
                trial,
                seed,
            };
            let (t, c) = (Instant::now(), cerebra_env::bench::thread_cpu_s());
            let _ = run_episode_on(&mut b, task, planner.as_mut(), &paper, key);
            loop_cpu_s += cerebra_env::bench::thread_cpu_s() - c;
            loop_s += t.elapsed().as_secs_f64();
        }
        let trace = b.take_trace();
        b.set_trace(false);
        let (raw_s, raw_cpu_s) =
            cerebra_env::bench::raw_replay_seconds(&model, &trace).unwrap_or((f64::NAN, f64::NAN));
        let traced: usize = trace.iter().map(|(_, _, a)| a.len()).sum();
        // The first frame creates the renderer (GL context, model upload): not a query's cost.
        let warm = cfg.renders > 0 && b.image().is_some();
        let t = Instant::now();
        let rendered = (0..cfg.renders)
            .filter(|_| warm && b.image().is_some())
            .count();
        let render_ms = if rendered > 0 {
            t.elapsed().as_secs_f64() * 1e3 / rendered as f64
        } else {
            f64::NAN
        };
        out.push(TaskLoop {
            task: task.spec.key(),
            episodes: cfg.loop_trials,
            control_steps: traced,
            loop_s,
            loop_cpu_s,
            raw_cpu_s,
            setup_s,
            raw_steps_per_s: traced as f64 / raw_s,
            render_ms,
        });
    }
    let steps: usize = out.iter().map(|t| t.control_steps).sum();
    let loop_s: f64 = out.iter().map(|t| t.loop_s).sum();
    let setup_s: f64 = out.iter().map(|t| t.setup_s).sum();
    let raw_s: f64 = out
        .iter()
        .map(|t| t.control_steps as f64 / t.raw_steps_per_s)
        .filter(|s| s.is_finite())
        .sum();
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let raw_cpu: f64 = out.iter().map(|t| finite(t.raw_cpu_s)).sum();
    let loop_cpu: f64 = out.iter().map(|t| t.loop_cpu_s).sum();
    let renders: Vec<f64> = out
        .iter()
        .map(|t| t.render_ms)
        .filter(|r| r.is_finite())
        .collect();
    let mut walls = Vec::new();
    for (mode, switching) in [
        ("paper", Switching::Anchor),
        ("closed-loop", Switching::Free),
    ] {
        walls.push(wall_run(
            tasks,
            home,
            cfg,
            mode,
            episode_config(switching),
            &anchors,
            progress,
        ));
    }
    PhysicalSpeed {
        anchors_s,
        tasks: out,
        loop_steps_per_s: steps as f64 / loop_s.max(1e-9),
        fraction_of_raw: raw_cpu / loop_cpu.max(1e-9),
        fraction_of_raw_wall: raw_s / loop_s.max(1e-9),
        fraction_of_raw_with_setup: raw_cpu / (loop_cpu + setup_s).max(1e-9),
        render_ms_per_query: renders.iter().sum::<f64>() / renders.len().max(1) as f64,
        walls,
    }
}

fn wall_run(
    tasks: &[Task],
    home: &Path,
    cfg: &PhysicalSpeedConfig,
    mode: &str,
    episode: EpisodeConfig,
    anchors: &std::collections::BTreeMap<String, std::sync::Arc<crate::backend::PhysicalAnchors>>,
    progress: &dyn Progress,
) -> ModeWall {
    let rc = RunConfig {
        backend: "physical".into(),
        policy: Some("scripted".into()),
        planner: PlannerChoice::Symbolic { memory: true },
        episode,
        trials: cfg.trials,
        seed: cfg.seed,
        tasks: tasks.iter().map(TaskRef::of).collect(),
        version: env!("CARGO_PKG_VERSION").into(),
        policy_config: None,
    };
    let jobs = rc.jobs();
    let opts = ExecOptions {
        threads: cfg.threads,
        physical: Some(PhysicalRun {
            home: home.to_path_buf(),
            anchors: anchors.clone(),
            rollouts: None,
            video: false,
            ..PhysicalRun::default()
        }),
        ..ExecOptions::default()
    };
    let t = Instant::now();
    let records = execute(
        tasks,
        &rc,
        &jobs,
        &Default::default(),
        None,
        progress,
        &opts,
    )
    .unwrap_or_default();
    let wall_s = t.elapsed().as_secs_f64();
    let results = Results::new(rc.to_json(), &records, jobs.len() - records.len());
    ModeWall {
        mode: mode.into(),
        episodes: records.len(),
        control_steps: records.iter().map(|r| r.ticks).sum(),
        wall_s,
        threads: cfg.threads,
        sr: results.overall.SR,
        success: results.overall.success,
    }
}

impl PhysicalSpeed {
    /// The results as a markdown report.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| task | episodes | control steps | loop s | loop CPU s | raw mj_step CPU s | setup s | loop steps/s | raw mj_step steps/s | fraction (CPU) | render ms |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for t in &self.tasks {
            let rate = t.control_steps as f64 / t.loop_s.max(1e-9);
            s.push_str(&format!(
                "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.0} | {:.0} | {:.2} | {:.0} |\n",
                t.task,
                t.episodes,
                t.control_steps,
                t.loop_s,
                t.loop_cpu_s,
                t.raw_cpu_s,
                t.setup_s,
                rate,
                t.raw_steps_per_s,
                t.raw_cpu_s / t.loop_cpu_s.max(1e-9),
                t.render_ms
            ));
        }
        s.push_str(&format!(
            "\nWhole loop on one thread: {:.0} control steps/s; raw mj_step replaying the same physics takes {:.2} of the loop's CPU time ({:.2} of its wall time; {:.2} of its CPU time with scene setup counted). Render + PNG per planner query: {:.0} ms. Anchors prepared in {:.1} s.\n\n",
            self.loop_steps_per_s,
            self.fraction_of_raw,
            self.fraction_of_raw_wall,
            self.fraction_of_raw_with_setup,
            self.render_ms_per_query,
            self.anchors_s
        ));
        s.push_str("| mode | episodes | control steps | wall s | workers | SR | success |\n|---|---:|---:|---:|---:|---:|---:|\n");
        for w in &self.walls {
            s.push_str(&format!(
                "| {} | {} | {} | {:.1} | {} | {:.2} | {:.2} |\n",
                w.mode, w.episodes, w.control_steps, w.wall_s, w.threads, w.sr, w.success
            ));
        }
        s
    }
}
