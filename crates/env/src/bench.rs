//! `cerebra bench sim`: control steps per second of the physical backend, next to the raw
//! `mj_step` rate of the same model and, when given, the same workload measured on LIBERO.

use std::path::Path;
use std::time::Instant;

use cerebra_scene::AssetPaths;
use cerebra_sim::{ObjKind, RenderSettings, Renderer};
use serde::Serialize;

use crate::{CompiledTask, EnvError, SUBSTEPS, init_row};

/// One measured figure.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// What was measured.
    pub name: String,
    /// Control steps per second (or, for resets, milliseconds per reset).
    pub value: f64,
    /// Unit of `value`.
    pub unit: &'static str,
}

/// The whole report.
#[derive(Debug, Clone, Serialize)]
pub struct SimBench {
    /// The task measured.
    pub task: String,
    /// nq of its model.
    pub nq: usize,
    /// Figures.
    pub figures: Vec<Figure>,
}

fn fixed_actions() -> Vec<[f64; 7]> {
    // A mix of translation, rotation and gripper commands, repeated.
    let mut v = Vec::new();
    for k in 0..20 {
        let a = match k / 5 {
            0 => [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            1 => [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0],
            2 => [0.0, 0.3, -0.5, 0.0, 0.0, 0.3, -1.0],
            _ => [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        };
        v.push(a);
    }
    v
}

/// The raw physics limit of `task` in control steps per second: the controls the control loop
/// produces for a fixed action pattern (arm moves, gripper opens and closes) from the state (`seed`'s reset, then `state` if given) are
/// recorded, then replayed substep by substep with plain `mj_step` (the same trajectory and
/// contacts, without the controller). Best of three replays.
///
/// # Errors
/// [`EnvError`] when the reset fails.
pub fn raw_control_rate(
    task: &CompiledTask,
    seed: u32,
    state: Option<&[f64]>,
    steps: usize,
) -> Result<f64, EnvError> {
    let actions = fixed_actions();
    let (mut sim, mut ctl) = task.reset_with_controller(seed, state)?;
    let mut recorded: Vec<Vec<f64>> = Vec::with_capacity(steps * SUBSTEPS);
    for k in 0..steps {
        ctl.step_observed(&mut sim, &actions[k % actions.len()], &mut |c| {
            recorded.push(c.to_vec())
        });
    }
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let (mut sim, _) = task.reset_with_controller(seed, state)?;
        let t = Instant::now();
        for c in &recorded {
            sim.ctrl_mut().copy_from_slice(c);
            sim.step();
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok(steps as f64 / best.max(1e-12))
}

/// One stretch of a recorded run: the reset seed, the flat state it starts from and the 7-D
/// actions applied from there.
pub type Segment = (u32, Vec<f64>, Vec<[f64; 7]>);

/// CPU seconds the calling thread has run (Linux `/proc/thread-self/schedstat`; 0 if unavailable).
/// Unlike wall time, it does not grow while other work holds the cores.
pub fn thread_cpu_s() -> f64 {
    thread_sched_ns().0 as f64 * 1e-9
}

/// Wall and thread-CPU seconds plain `mj_step` needs for the physics of `segments`: each segment's actions are turned
/// into controls by the controller from its start state (untimed), then the controls are replayed
/// substep by substep from the same state with plain `mj_step` (timed): the same trajectory and
/// contacts as the recorded run, without the controller or anything around it. Best of two (by
/// CPU time).
///
/// # Errors
/// [`EnvError`] when a reset fails.
pub fn raw_replay_seconds(
    task: &CompiledTask,
    segments: &[Segment],
) -> Result<(f64, f64), EnvError> {
    let mut controls = Vec::with_capacity(segments.len());
    for (seed, flat, actions) in segments {
        let (mut sim, mut ctl) = task.reset_with_controller(*seed, Some(flat))?;
        let mut recorded: Vec<Vec<f64>> = Vec::with_capacity(actions.len() * SUBSTEPS);
        for a in actions {
            ctl.step_observed(&mut sim, a, &mut |c| recorded.push(c.to_vec()));
        }
        controls.push(recorded);
    }
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..2 {
        let (mut wall, mut cpu) = (0.0, 0.0);
        for ((seed, flat, _), recorded) in segments.iter().zip(&controls) {
            let (mut sim, _) = task.reset_with_controller(*seed, Some(flat))?;
            let (t, c) = (Instant::now(), thread_cpu_s());
            for c in recorded {
                sim.ctrl_mut().copy_from_slice(c);
                sim.step();
            }
            cpu += thread_cpu_s() - c;
            wall += t.elapsed().as_secs_f64();
        }
        if cpu < best.1 {
            best = (wall, cpu);
        }
    }
    Ok(best)
}

/// Runs the benchmark on `bddl` with its `.pruned_init` row 0, `steps` control steps each.
/// With `control_only`, only the raw physics and control-loop figures (no cameras, no resets).
pub fn run(
    bddl: &Path,
    init: &Path,
    assets: &AssetPaths,
    steps: usize,
    control_only: bool,
) -> Result<SimBench, EnvError> {
    let task = CompiledTask::load(bddl, assets)?;
    let row = init_row(init, 0)?;
    let actions = fixed_actions();
    let mut figures = Vec::new();
    let mut push = |name: &str, value: f64, unit: &'static str| {
        figures.push(Figure {
            name: name.to_string(),
            value,
            unit,
        });
    };

    // Raw physics, expressed per control step (25 substeps).
    {
        let s = steps as f64 / raw_control_rate(&task, 0, Some(&row), steps)?;
        push(
            "raw mj_step (physics limit)",
            steps as f64 / s,
            "control steps/s",
        );
        push("raw mj_step", (steps * SUBSTEPS) as f64 / s, "mj_step/s");
    }
    // Control loop, no rendering. Resets stay outside every timed window: a fresh reset
    // (fixture placement, model copy, new data) costs about half as much as 400 control steps.
    // Returns (wall steps/s, steps per CPU-second of this thread).
    let control = |steps: usize| -> Result<(f64, f64), EnvError> {
        let (mut sim, mut ctl) = task.reset_with_controller(0, Some(&row))?;
        let run = timed_steps(&mut sim, &mut ctl, &actions, steps);
        Ok((steps as f64 / run.wall(), run.per_cpu_second(steps)))
    };
    // Best of three on this shared machine (as for the raw rate).
    let (mut one, mut one_cpu) = (0.0f64, 0.0f64);
    for _ in 0..3 {
        let (w, c) = control(steps)?;
        one = one.max(w);
        one_cpu = one_cpu.max(c);
    }
    push("control, no rendering, 1 thread", one, "control steps/s");
    push(
        "control, no rendering, 1 thread, per CPU-second",
        one_cpu,
        "steps/cpu-s",
    );
    {
        // Two workers, each with its own data (and its own model copy, from the fixture
        // placement). Each resets first; a barrier starts both timed loops together, and the
        // wall clock runs from the earlier start to the later end. Best of three.
        let (mut agg, mut sum) = (0.0f64, 0.0f64);
        // Where the off-CPU time of the best run went: waiting for a core (other load on the
        // machine) or blocked (locks, I/O, page faults).
        let (mut waiting, mut blocked) = (0.0f64, 0.0f64);
        for _ in 0..3 {
            let barrier = std::sync::Barrier::new(2);
            let runs: Vec<Result<Run, EnvError>> = std::thread::scope(|s| {
                let hs: Vec<_> = (0..2)
                    .map(|_| {
                        s.spawn(|| {
                            let ready = task.reset_with_controller(0, Some(&row));
                            // Wait even on error, or the other worker would wait forever.
                            barrier.wait();
                            let (mut sim, mut ctl) = ready?;
                            Ok(timed_steps(&mut sim, &mut ctl, &actions, steps))
                        })
                    })
                    .collect();
                hs.into_iter()
                    .map(|h| h.join().unwrap_or(Err(EnvError::Worker)))
                    .collect()
            });
            let runs = runs.into_iter().collect::<Result<Vec<Run>, EnvError>>()?;
            let (Some(t0), Some(t1)) = (
                runs.iter().map(|r| r.start).min(),
                runs.iter().map(|r| r.end).max(),
            ) else {
                continue;
            };
            let wall = (t1 - t0).as_secs_f64();
            let rate = 2.0 * steps as f64 / wall;
            if rate > agg {
                agg = rate;
                let cpu: f64 = runs.iter().map(|r| r.cpu).sum();
                let wait: f64 = runs.iter().map(|r| r.wait).sum();
                waiting = wait / (2.0 * wall);
                blocked = (1.0 - (cpu + wait) / (2.0 * wall)).max(0.0);
            }
            sum = sum.max(runs.iter().map(|r| r.per_cpu_second(steps)).sum());
        }
        push(
            "control, no rendering, 2 threads (aggregate)",
            agg,
            "control steps/s",
        );
        if one > 0.0 {
            push("2-thread scaling (wall clock)", agg / one, "x");
        }
        push(
            "2 threads, share of wall time waiting for a core",
            100.0 * waiting,
            "%",
        );
        push(
            "2 threads, share of wall time blocked (locks, I/O)",
            100.0 * blocked,
            "%",
        );
        // Scaling the machine would give with two free cores: the sum of per-CPU-second rates.
        push(
            "control, 2 threads, sum of per-CPU-second rates",
            sum,
            "steps/cpu-s",
        );
        if one_cpu > 0.0 {
            push(
                "2-thread scaling on free cores (per-CPU-second)",
                sum / one_cpu,
                "x",
            );
        }
    }
    if control_only {
        return Ok(SimBench {
            task: task_name(bddl),
            nq: task.model.nq(),
            figures,
        });
    }
    // With cameras.
    for (label, settings) in [
        ("fast", RenderSettings::fast()),
        ("LIBERO settings", RenderSettings::libero()),
    ] {
        for size in [128usize, 256] {
            for ncam in [1usize, 2] {
                let (mut sim, mut ctl) = task.reset_with_controller(0, Some(&row))?;
                let cams = [
                    task.model.require(ObjKind::Camera, "agentview")?,
                    task.model.require(ObjKind::Camera, "robot0_eye_in_hand")?,
                ];
                let mut renderers = Vec::new();
                for _ in 0..ncam {
                    renderers.push(Renderer::new(sim.model(), size, size, settings, false)?);
                }
                let n = if label == "fast" {
                    (steps / 4).max(10)
                } else {
                    (steps / 20).max(5)
                };
                let t = Instant::now();
                for k in 0..n {
                    ctl.step(&mut sim, &actions[k % actions.len()]);
                    for (r, &c) in renderers.iter_mut().zip(cams.iter()) {
                        r.render(&mut sim, c)?;
                    }
                }
                push(
                    &format!("control + {ncam} camera(s) {size}x{size}, {label}"),
                    n as f64 / t.elapsed().as_secs_f64(),
                    "control steps/s",
                );
            }
        }
    }
    // Reset from a state: fixture placement (NumPy stream), controller, init row.
    {
        let n = 10;
        let t = Instant::now();
        for _ in 0..n {
            let _ = task.reset_with_controller(0, Some(&row))?;
        }
        push(
            "reset from an init state, fresh (new data, fixture placement)",
            t.elapsed().as_secs_f64() * 1e3 / n as f64,
            "ms",
        );
        let mut env = crate::Env::new(
            task.clone(),
            crate::EnvConfig {
                cameras: Vec::new(),
                ..Default::default()
            },
        );
        env.reset(0, Some(&row))?;
        let n = 200;
        let t = Instant::now();
        for _ in 0..n {
            env.reset(0, Some(&row))?;
        }
        push(
            "reset from an init state",
            t.elapsed().as_secs_f64() * 1e3 / n as f64,
            "ms",
        );
        let (mut sim, _) = task.reset_with_controller(0, Some(&row))?;
        let t = Instant::now();
        for _ in 0..1000 {
            sim.set_flat_state(&row)?;
        }
        push(
            "set_state(row) + mj_forward",
            t.elapsed().as_secs_f64() * 1e3 / 1000.0,
            "ms",
        );
    }
    Ok(SimBench {
        task: task_name(bddl),
        nq: task.model.nq(),
        figures,
    })
}

fn task_name(bddl: &Path) -> String {
    bddl.file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("")
        .to_string()
}

/// One timed run of the control loop.
struct Run {
    start: Instant,
    end: Instant,
    /// CPU seconds of the running thread.
    cpu: f64,
    /// Seconds it was runnable but waited for a core.
    wait: f64,
}

impl Run {
    fn wall(&self) -> f64 {
        (self.end - self.start).as_secs_f64()
    }

    fn per_cpu_second(&self, steps: usize) -> f64 {
        if self.cpu > 0.0 {
            steps as f64 / self.cpu
        } else {
            0.0
        }
    }
}

/// `steps` control steps of the fixed action cycle, timed (wall and thread CPU).
fn timed_steps(
    sim: &mut cerebra_sim::Sim,
    ctl: &mut crate::Controller,
    actions: &[[f64; 7]],
    steps: usize,
) -> Run {
    let start = Instant::now();
    let (c0, w0) = thread_sched_ns();
    for k in 0..steps {
        ctl.step(sim, &actions[k % actions.len()]);
    }
    let (c1, w1) = thread_sched_ns();
    Run {
        start,
        end: Instant::now(),
        cpu: c1.saturating_sub(c0) as f64 * 1e-9,
        wait: w1.saturating_sub(w0) as f64 * 1e-9,
    }
}

/// CPU time and run-queue wait (runnable, but another task held the core) of the calling
/// thread in nanoseconds (Linux `/proc/thread-self/schedstat`), zeros if unavailable.
fn thread_sched_ns() -> (u64, u64) {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let mut it = text.split_whitespace().map(|t| t.parse().unwrap_or(0));
    (it.next().unwrap_or(0), it.next().unwrap_or(0))
}
