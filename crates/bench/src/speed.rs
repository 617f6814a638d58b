//! `cerebra bench symbolic`: throughput of the symbolic backend.
//!
//! - **skill steps/s**: canonical skills applied (preconditions, effects, goal-monitor check) by
//!   replaying every task's plan from its start state, over and over;
//! - **episodes/s**: complete episodes with the symbolic planner (HPE, anchor switching), VideoQA
//!   included, on one thread and on all cores.
//!
//! Benchmarks measure; tests never assert on the numbers.

use std::time::Instant;

use cerebra_planners::SymbolicPlanner;
use cerebra_world::{Monitor, Task};
use serde::{Deserialize, Serialize};

use crate::episode::{EpisodeConfig, EpisodeKey, run_episode};
use crate::run::{ExecOptions, PlannerChoice, RunConfig, Silent, TaskRef, execute};

/// Benchmark results.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpeedReport {
    /// Skill applications measured.
    pub skill_steps: u64,
    /// Skill steps per second.
    pub skill_steps_per_s: f64,
    /// Episodes measured on one thread.
    pub episodes: u64,
    /// Episodes per second on one thread.
    pub episodes_per_s: f64,
    /// Episodes per second on all cores (through the runner).
    pub episodes_per_s_parallel: f64,
    /// Threads used for the parallel figure.
    pub threads: usize,
}

/// Runs the benchmark for about `seconds` per figure.
pub fn bench_symbolic(tasks: &[Task], seconds: f64) -> SpeedReport {
    let plans: Vec<_> = tasks
        .iter()
        .map(|t| (t, t.start_state(), t.goal_entries()))
        .collect();
    let start = Instant::now();
    let mut steps = 0u64;
    let mut sink = 0usize;
    while start.elapsed().as_secs_f64() < seconds {
        for (t, s0, goal) in &plans {
            let mut s = s0.clone();
            let mut m = Monitor::new(goal.clone());
            for step in &t.spec.steps {
                let _ = s.apply(&t.info, &step.skill);
                sink += m.check(&t.info, &s).len();
                steps += 1;
            }
        }
    }
    let skill_steps_per_s = steps as f64 / start.elapsed().as_secs_f64();
    let anchors: Vec<_> = tasks
        .iter()
        .map(|t| t.anchors().unwrap_or_default())
        .collect();
    let cfg = EpisodeConfig::default();
    let start = Instant::now();
    let mut episodes = 0u64;
    while start.elapsed().as_secs_f64() < seconds {
        for (t, a) in tasks.iter().zip(&anchors) {
            if a.is_empty() {
                continue;
            }
            let mut p = SymbolicPlanner::new(true);
            let key = EpisodeKey {
                task: t.spec.key(),
                task_type: t.spec.task_type,
                trial: episodes as u32,
                seed: episodes,
            };
            sink += run_episode(t, a, &mut p, &cfg, key).credited;
            episodes += 1;
        }
    }
    let episodes_per_s = episodes as f64 / start.elapsed().as_secs_f64();
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let trials = ((episodes_per_s * seconds * threads as f64) / tasks.len().max(1) as f64)
        .ceil()
        .max(1.0) as u32;
    let rc = RunConfig {
        backend: "symbolic".into(),
        planner: PlannerChoice::Symbolic { memory: true },
        episode: cfg,
        trials,
        seed: 0,
        tasks: tasks.iter().map(TaskRef::of).collect(),
        version: env!("CARGO_PKG_VERSION").into(),
        policy: None,
        policy_config: None,
    };
    let jobs = rc.jobs();
    let start = Instant::now();
    let done = execute(
        tasks,
        &rc,
        &jobs,
        &Default::default(),
        None,
        &Silent,
        &ExecOptions::default(),
    )
    .map(|r| r.len())
    .unwrap_or(0);
    let episodes_per_s_parallel = done as f64 / start.elapsed().as_secs_f64();
    std::hint::black_box(sink);
    SpeedReport {
        skill_steps: steps,
        skill_steps_per_s,
        episodes,
        episodes_per_s,
        episodes_per_s_parallel,
        threads,
    }
}
