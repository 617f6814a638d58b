//! `cerebra bench sim`: control steps per second of the physical backend, next to the raw
//! `mj_step` rate of the same model and, when given, the same workload measured on LIBERO.

use std::path::Path;
use std::time::Instant;

use cerebra_scene::AssetPaths;
use cerebra_sim::{ObjKind, RenderSettings, Renderer};
use serde::Serialize;

use crate::{EnvError, SUBSTEPS, Task, init_row};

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

/// Runs the benchmark on `bddl` with its `.pruned_init` row 0, `steps` control steps each.
pub fn run(
    bddl: &Path,
    init: &Path,
    assets: &AssetPaths,
    steps: usize,
) -> Result<SimBench, EnvError> {
    let task = Task::load(bddl, assets)?;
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

    // Raw physics: replay the controls the control loop produced, substep by substep, with
    // plain mj_step: the same trajectory and contacts, without the controller. Expressed per
    // control step (25 substeps).
    {
        let (mut sim, mut ctl) = task.reset_with_controller(0, Some(&row))?;
        let mut recorded: Vec<Vec<f64>> = Vec::with_capacity(steps * SUBSTEPS);
        for k in 0..steps {
            ctl.step_observed(&mut sim, &actions[k % actions.len()], &mut |c| {
                recorded.push(c.to_vec())
            });
        }
        let n = steps * SUBSTEPS;
        let mut s = f64::INFINITY;
        for _ in 0..3 {
            let (mut sim, _) = task.reset_with_controller(0, Some(&row))?;
            let t = Instant::now();
            for c in &recorded {
                sim.ctrl_mut().copy_from_slice(c);
                sim.step();
            }
            s = s.min(t.elapsed().as_secs_f64());
        }
        push(
            "raw mj_step (physics limit)",
            steps as f64 / s,
            "control steps/s",
        );
        push("raw mj_step", n as f64 / s, "mj_step/s");
    }
    // Control loop, no rendering.
    // Returns (wall steps/s, steps per CPU-second of this thread).
    let control = |steps: usize| -> Result<(f64, f64), EnvError> {
        let (mut sim, mut ctl) = task.reset_with_controller(0, Some(&row))?;
        let t = Instant::now();
        let c0 = thread_cpu_ns();
        for k in 0..steps {
            ctl.step(&mut sim, &actions[k % actions.len()]);
        }
        let cpu = (thread_cpu_ns().saturating_sub(c0)) as f64 * 1e-9;
        Ok((
            steps as f64 / t.elapsed().as_secs_f64(),
            if cpu > 0.0 { steps as f64 / cpu } else { 0.0 },
        ))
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
        let t = Instant::now();
        let results: Vec<Result<(f64, f64), EnvError>> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..2).map(|_| s.spawn(|| control(steps))).collect();
            hs.into_iter()
                .map(|h| h.join().unwrap_or(Ok((0.0, 0.0))))
                .collect()
        });
        let mut cpu_rates = Vec::new();
        for r in results {
            cpu_rates.push(r?.1);
        }
        push(
            "control, no rendering, 2 threads (aggregate)",
            2.0 * steps as f64 / t.elapsed().as_secs_f64(),
            "control steps/s",
        );
        // Scaling the machine would give with two free cores: the sum of per-CPU-second rates.
        let sum: f64 = cpu_rates.iter().sum();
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
        task: bddl
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("")
            .to_string(),
        nq: task.model.nq(),
        figures,
    })
}

/// CPU time of the calling thread in nanoseconds (Linux `/proc/thread-self/schedstat`), 0 if
/// unavailable.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse().ok()))
        .unwrap_or(0)
}
