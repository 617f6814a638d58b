//! The benchmark harness: episodes on the symbolic and the physical backends, the six task types, protocols and
//! switching modes, metrics, the resumable journal, shards, merging and reports.
//!
//! # Overview
//! - [`backend`]: the [`backend::Backend`] trait that owns every world operation of an episode,
//!   [`backend::SymbolicBackend`], its symbolic implementation, and [`backend::PhysicalBackend`]
//!   (MuJoCo with LIBERO's scenes, a System 1 policy, facts read from the simulator).
//! - [`rollout`]: per-step JSONL records of physical episodes and captioned mp4s.
//! - [`episode`]: one episode ([`episode::run_episode`]): GT-plan, Planner and HPE protocols under
//!   anchor (paper) or free-running switching, task-type semantics, disturbances, VideoQA.
//! - [`metrics`]: SR (Eq. 1), pooled SR, success, Acc_P, Len, η, Acc_C, the memory metrics, Wilson
//!   intervals, failure attribution.
//! - [`run`]: job lists, seeds, shards, parallel execution and merging; [`journal`]: the
//!   append-only episode journal that makes runs resumable.
//! - [`report`]: the `cerebra.results/1` object and markdown/LaTeX/CSV tables.
//! - [`starter`]: the built-in starter suite; [`speed`]: throughput benchmarks.
//!
//! # Example
//! The GT plan on the starter suite's Ideal tasks, on the symbolic backend: every transition is
//! credited.
//! ```
//! use std::collections::BTreeMap;
//!
//! use cerebra_bench::episode::EpisodeConfig;
//! use cerebra_bench::run::{ExecOptions, PlannerChoice, RunConfig, Silent, TaskRef, execute};
//! use cerebra_world::TaskType;
//!
//! let tasks: Vec<_> = cerebra_bench::starter::starter_tasks()
//!     .unwrap()
//!     .into_iter()
//!     .filter(|t| t.spec.task_type == TaskType::Ideal)
//!     .collect();
//! let cfg = RunConfig {
//!     backend: "symbolic".into(),
//!     planner: PlannerChoice::Gt,
//!     episode: EpisodeConfig::default(),
//!     trials: 2,
//!     seed: 7,
//!     tasks: tasks.iter().map(TaskRef::of).collect(),
//!     version: "doc".into(),
//!     policy: None,
//!     policy_config: None,
//! };
//! let opts = ExecOptions::default();
//! let records = execute(&tasks, &cfg, &cfg.jobs(), &BTreeMap::new(), None, &Silent, &opts).unwrap();
//! assert_eq!(records.len(), 2 * tasks.len());
//! assert!(records.iter().all(|r| r.credited + r.excluded == r.total && r.success));
//! ```

pub mod backend;
pub mod episode;
pub mod journal;
pub mod metrics;
pub mod physical_speed;
pub mod progress;
pub mod report;
pub mod rollout;
pub mod run;
pub mod skills_bench;
pub mod speed;
pub mod starter;
pub mod video;
