//! Evaluation runs: the job list, seeds, shards, parallel execution with the journal, and merging.
//!
//! Jobs are the sorted product of tasks × trials. The episode seed comes from the run seed, the task
//! id and the trial (never from shard or thread order), so an episode reproduces on any machine, in
//! any shard, serially or in parallel.

use std::collections::{BTreeMap, HashMap};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use cerebra_planners::llm::{LlmConfig, LlmPlanner, Secret, fnv128_hex};
use cerebra_planners::{
    GtPlanner, Planner, PlannerError, RandomPlanner, SymbolicPlanner, TruncatedPlanner,
};
use cerebra_policies::{
    Connection, LearnedConfig, LearnedPolicy, OpenpiClient, Policy, RestClient,
};
use cerebra_world::{Task, TaskType, WorldState};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::backend::{PhysicalAnchors, PhysicalBackend, PhysicalOptions, anchors_for};
use crate::episode::{
    EpisodeConfig, EpisodeKey, EpisodeRecord, Switching, gt_steps, run_episode, run_episode_on,
};
use crate::journal::{self, Journal, JournalError};
use crate::rollout::Rollout;

/// Which planner to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlannerChoice {
    /// The canonical steps.
    Gt,
    /// The built-in symbolic planner (`memory: false` is the memory-less ablation).
    Symbolic {
        /// Keep out-of-sight facts.
        memory: bool,
    },
    /// The GT plan cut in half.
    Truncated,
    /// Random subgoals.
    Random,
    /// An OpenAI-compatible model.
    Llm(LlmConfig),
}

impl PlannerChoice {
    /// Builds a planner for one episode.
    ///
    /// # Errors
    /// [`PlannerError::Config`].
    pub fn make(&self, task: &Task, seed: u64) -> Result<Box<dyn Planner>, PlannerError> {
        Ok(match self {
            PlannerChoice::Gt => Box::new(GtPlanner::new(gt_steps(task))),
            PlannerChoice::Symbolic { memory } => Box::new(SymbolicPlanner::new(*memory)),
            PlannerChoice::Truncated => Box::new(TruncatedPlanner::new(gt_steps(task))),
            PlannerChoice::Random => Box::new(RandomPlanner::new(
                seed ^ 0x9e37_79b9_7f4a_7c15,
                task.spec.steps.len(),
            )),
            PlannerChoice::Llm(cfg) => Box::new(LlmPlanner::new(cfg.clone())?),
        })
    }

    /// A short label.
    pub fn label(&self) -> String {
        match self {
            PlannerChoice::Gt => "gt".into(),
            PlannerChoice::Symbolic { memory: true } => "symbolic".into(),
            PlannerChoice::Symbolic { memory: false } => "symbolic-nomem".into(),
            PlannerChoice::Truncated => "truncated".into(),
            PlannerChoice::Random => "random".into(),
            PlannerChoice::Llm(c) => format!("llm:{}", c.model),
        }
    }
}

/// A task as the run configuration records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TaskRef {
    /// The task's key, `<type folder>/<id>` ([`cerebra_world::TaskSpec::key`]).
    pub id: String,
    /// Task type.
    pub task_type: TaskType,
    /// Digest of `task.json` and the BDDL text.
    pub digest: String,
}

impl TaskRef {
    /// The reference of a loaded task.
    pub fn of(t: &Task) -> TaskRef {
        let spec = serde_json::to_string(&t.spec).unwrap_or_default();
        TaskRef {
            id: t.spec.key(),
            task_type: t.spec.task_type,
            digest: fnv128_hex(format!("{spec}\n{}", t.bddl).as_bytes()),
        }
    }
}

/// The resolved configuration of a run: everything that determines its results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// `symbolic` or `physical`.
    pub backend: String,
    /// The planner.
    pub planner: PlannerChoice,
    /// Episode settings.
    pub episode: EpisodeConfig,
    /// Trials per task.
    pub trials: u32,
    /// The run seed.
    pub seed: u64,
    /// The tasks, in order.
    pub tasks: Vec<TaskRef>,
    /// The harness version.
    pub version: String,
    /// System 1 on the physical backend (`scripted`, `openpi`, `openvla-rest`); absent on the
    /// symbolic backend, whose executor is the skill operator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy: Option<String>,
    /// A learned System 1's observation mapping, chunk handling and gripper convention (the
    /// server URLs are not part of the configuration: a rerun may use other servers).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy_config: Option<LearnedConfig>,
}

impl RunConfig {
    /// The canonical JSON.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }

    /// The config hash guarding journals and merges.
    pub fn hash(&self) -> String {
        fnv128_hex(self.to_json().to_string().as_bytes())
    }

    /// The job list: tasks × trials, in task order.
    pub fn jobs(&self) -> Vec<EpisodeKey> {
        let mut out = Vec::new();
        for t in &self.tasks {
            for trial in 0..self.trials {
                out.push(EpisodeKey {
                    task: t.id.clone(),
                    task_type: t.task_type,
                    trial,
                    // Seeded by the id, not the key: a task keeps its episodes whichever
                    // folder (its type's or the whole benchmark's) it was loaded from.
                    seed: episode_seed(self.seed, cerebra_world::key_id(&t.id), trial),
                });
            }
        }
        out
    }
}

/// The seed of one episode.
pub fn episode_seed(run_seed: u64, task: &str, trial: u32) -> u64 {
    let h = fnv128_hex(format!("{run_seed}/{task}/{trial}").as_bytes());
    u64::from_str_radix(&h[..16], 16).unwrap_or(run_seed)
}

/// One shard of a job list: job `j` belongs to shard `j mod count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `i/n`.
    ///
    /// # Errors
    /// A message when it is not `i/n` with `i < n`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or(format!("'{s}': expected i/n, e.g. 0/4"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("'{s}': bad shard index"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("'{s}': bad shard count"))?;
        if count == 0 || index >= count {
            return Err(format!("'{s}': need 0 <= i < n"));
        }
        Ok(Shard { index, count })
    }

    /// The shard from a Slurm array (`SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`) or a Kubernetes
    /// indexed job (`JOB_COMPLETION_INDEX` with `CEREBRA_SHARD_COUNT`), when set.
    pub fn from_env() -> Option<Shard> {
        let get = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<usize>().ok());
        let (i, n) = match (get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT")) {
            (Some(i), Some(n)) => (i, n),
            _ => (get("JOB_COMPLETION_INDEX")?, get("CEREBRA_SHARD_COUNT")?),
        };
        (i < n).then_some(Shard { index: i, count: n })
    }

    /// The jobs of this shard.
    pub fn select(&self, jobs: Vec<EpisodeKey>) -> Vec<EpisodeKey> {
        jobs.into_iter()
            .enumerate()
            .filter(|(j, _)| j % self.count == self.index)
            .map(|(_, k)| k)
            .collect()
    }
}

/// Receives progress.
pub trait Progress: Sync {
    /// The run starts: `total` jobs, `done` of them already in the journal.
    fn start(&self, total: usize, done: usize) {
        let _ = (total, done);
    }
    /// One episode finished.
    fn episode(&self, r: &EpisodeRecord) {
        let _ = r;
    }
    /// The run ended.
    fn finish(&self) {}
}

/// No progress reporting.
#[derive(Debug, Default)]
pub struct Silent;
impl Progress for Silent {}

/// Options of [`execute`].
#[derive(Debug, Default)]
pub struct ExecOptions<'a> {
    /// Worker threads (0 = the machine's cores).
    pub threads: usize,
    /// Stop after this many new episodes (for tests that simulate an interruption).
    pub stop_after: Option<usize>,
    /// Set to stop early (a signal handler, say).
    pub stop: Option<&'a AtomicBool>,
    /// Tasks that could not be loaded, by id, with the error: their episodes are recorded as failed
    /// with that reason.
    pub load_errors: BTreeMap<String, String>,
    /// Settings of the physical backend (required when the configuration's backend is
    /// `physical`).
    pub physical: Option<PhysicalRun>,
}

/// Settings of a run on the physical backend.
#[derive(Debug, Clone, Default)]
pub struct PhysicalRun {
    /// The cache root (assets; recorded anchors under `anchors/physical/`).
    pub home: PathBuf,
    /// Each task's anchor states ([`prepare_anchors`]), by task id.
    pub anchors: BTreeMap<String, Arc<PhysicalAnchors>>,
    /// Write each episode's rollout record under `<dir>/<task>/trial<k>-seed<s>.jsonl`.
    pub rollouts: Option<PathBuf>,
    /// Also write an mp4 per episode beside its JSONL (needs `rollouts`).
    pub video: bool,
    /// Servers of a learned System 1: worker `w` queries `servers[w % len]` (one openpi server
    /// answers one query at a time, so parallel workers want one server each).
    pub servers: Vec<String>,
    /// Timeouts, retries and backoff of the policy clients.
    pub connection: Connection,
    /// The policy server's API key (openpi's `Authorization: Api-Key`), never printed.
    pub api_key: Secret,
}

/// The System 1 of a physical episode on worker `worker`: the scripted controller, or a client of
/// the worker's policy server.
///
/// # Errors
/// A message for an unknown policy, a missing or malformed server URL.
pub fn make_policy(
    task: &Task,
    cfg: &RunConfig,
    run: &PhysicalRun,
    worker: usize,
) -> Result<Box<dyn Policy>, String> {
    let kind = cfg.policy.as_deref().unwrap_or("scripted");
    if kind == "scripted" {
        return Ok(PhysicalBackend::scripted(task));
    }
    let url = run
        .servers
        .get(worker % run.servers.len().max(1))
        .ok_or_else(|| format!("policy '{kind}' needs a server URL (--policy-url)"))?;
    let t = run.connection.timeout;
    let (transport, preset): (Box<dyn cerebra_policies::Transport>, LearnedConfig) = match kind {
        "openpi" => (
            Box::new(OpenpiClient::new(url, t, run.api_key.0.clone()).map_err(|e| e.to_string())?),
            LearnedConfig::openpi(),
        ),
        "openvla-rest" => (
            Box::new(RestClient::new(url, t).map_err(|e| e.to_string())?),
            LearnedConfig::openvla(),
        ),
        other => {
            return Err(format!(
                "unknown policy '{other}' (scripted, openpi, openvla-rest)"
            ));
        }
    };
    let learned = cfg.policy_config.clone().unwrap_or(preset);
    Ok(Box::new(LearnedPolicy::new(
        transport,
        learned,
        run.connection.clone(),
    )))
}

/// The anchor states of every task for the physical backend ([`anchors_for`]: demonstration
/// states, or the cached scripted GT run, recorded where missing), computed on `threads` workers.
/// A task whose scene cannot be composed gets an empty set naming the error.
pub fn prepare_anchors(
    tasks: &[Task],
    home: &Path,
    threads: usize,
) -> BTreeMap<String, Arc<PhysicalAnchors>> {
    let next = AtomicUsize::new(0);
    let out: Mutex<BTreeMap<String, Arc<PhysicalAnchors>>> = Mutex::new(BTreeMap::new());
    let threads = threads.max(1).min(tasks.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(t) = tasks.get(i) else { break };
                    let a = std::panic::catch_unwind(AssertUnwindSafe(|| anchors_for(t, home)))
                        .unwrap_or_else(|_| {
                            Err(crate::backend::BackendError {
                                backend: "physical",
                                message: "internal error: recording anchors panicked".into(),
                                system1: false,
                            })
                        })
                        .unwrap_or_else(|e| PhysicalAnchors {
                            seed: crate::backend::ANCHOR_SEED,
                            states: Vec::new(),
                            source: "nothing".into(),
                            stopped: Some(e.to_string()),
                            stopped_by_system1: false,
                        });
                    if let Ok(mut m) = out.lock() {
                        m.insert(t.spec.key(), Arc::new(a));
                    }
                }
            });
        }
    });
    out.into_inner().unwrap_or_default()
}

/// Runs the jobs not yet in `done`, in parallel, appending each finished episode to the journal.
/// Returns the records of every job in `jobs` that has one, in job order.
///
/// # Errors
/// [`JournalError`] when the journal cannot be written (finished episodes are kept).
pub fn execute(
    tasks: &[Task],
    cfg: &RunConfig,
    jobs: &[EpisodeKey],
    done: &BTreeMap<EpisodeKey, EpisodeRecord>,
    journal: Option<&Journal>,
    progress: &dyn Progress,
    opts: &ExecOptions,
) -> Result<Vec<EpisodeRecord>, JournalError> {
    let keys: Vec<String> = tasks.iter().map(|t| t.spec.key()).collect();
    let by_id: HashMap<&str, &Task> = keys.iter().map(String::as_str).zip(tasks).collect();
    let anchors: HashMap<&str, (Vec<WorldState>, Option<String>)> = keys
        .iter()
        .zip(tasks)
        .map(|(k, t)| (k.as_str(), t.replay_anchors()))
        .collect();
    let pending: Vec<&EpisodeKey> = jobs.iter().filter(|k| !done.contains_key(*k)).collect();
    progress.start(jobs.len(), jobs.len() - pending.len());
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        opts.threads
    }
    .min(pending.len().max(1));
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let results: Mutex<BTreeMap<EpisodeKey, EpisodeRecord>> = Mutex::new(BTreeMap::new());
    let failure: Mutex<Option<JournalError>> = Mutex::new(None);
    std::thread::scope(|s| {
        for worker in 0..threads {
            let (results, failure, next, finished) = (&results, &failure, &next, &finished);
            let (pending, by_id, anchors) = (&pending, &by_id, &anchors);
            s.spawn(move || {
                // The physical backend of the last task this worker ran (scenes are composed
                // once per task and worker; renderers live on their thread).
                let mut cache: Option<PhysicalBackend> = None;
                loop {
                    if opts.stop.is_some_and(|f| f.load(Ordering::SeqCst)) {
                        break;
                    }
                    if failure.lock().map(|f| f.is_some()).unwrap_or(true) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if opts.stop_after.is_some_and(|n| i >= n) {
                        break;
                    }
                    let Some(key) = pending.get(i) else { break };
                    let r = match opts.load_errors.get(&key.task) {
                        Some(e) => EpisodeRecord::input_error((*key).clone(), None, e.clone()),
                        None if cfg.backend == "physical" => run_one_physical(
                            by_id,
                            cfg,
                            (*key).clone(),
                            &mut cache,
                            opts.physical.as_ref(),
                            worker,
                        ),
                        None => run_one(by_id, anchors, cfg, (*key).clone()),
                    };
                    if let Some(j) = journal
                        && let Err(e) = j.append(&r)
                    {
                        if let Ok(mut f) = failure.lock() {
                            f.get_or_insert(e);
                        }
                        break;
                    }
                    progress.episode(&r);
                    finished.fetch_add(1, Ordering::SeqCst);
                    if let Ok(mut m) = results.lock() {
                        m.insert(r.key.clone(), r);
                    }
                }
            });
        }
    });
    progress.finish();
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    let new = results.into_inner().unwrap_or_default();
    Ok(jobs
        .iter()
        .filter_map(|k| new.get(k).or_else(|| done.get(k)).cloned())
        .collect())
}

fn run_one(
    by_id: &HashMap<&str, &Task>,
    anchors: &HashMap<&str, (Vec<WorldState>, Option<String>)>,
    cfg: &RunConfig,
    key: EpisodeKey,
) -> EpisodeRecord {
    let Some(task) = by_id.get(key.task.as_str()) else {
        let why = format!("task '{}' is not loaded", key.task);
        return EpisodeRecord::input_error(key, None, why);
    };
    // Anchor switching needs the anchor of every step; free-running needs only the start (the
    // anchor after Observation Mismatching's skipped steps).
    let Some((anchors, why)) = anchors.get(key.task.as_str()) else {
        return EpisodeRecord::input_error(key, Some(task), "no anchors".into());
    };
    let need = match cfg.episode.switching {
        crate::episode::Switching::Anchor => task.spec.steps.len(),
        crate::episode::Switching::Free => task.steps_done_at_start() + 1,
    };
    if anchors.len() < need {
        let why = why.clone().unwrap_or_default();
        return EpisodeRecord::input_error(
            key,
            Some(task),
            format!(
                "{}: no anchor states, the canonical plan fails: {why}",
                task.dir.display()
            ),
        );
    }
    let mut planner = match cfg.planner.make(task, key.seed) {
        Ok(p) => p,
        Err(e) => return EpisodeRecord::input_error(key, Some(task), format!("planner: {e}")),
    };
    let k2 = key.clone();
    std::panic::catch_unwind(AssertUnwindSafe(|| {
        run_episode(task, anchors, planner.as_mut(), &cfg.episode, k2)
    }))
    .unwrap_or_else(|_| {
        EpisodeRecord::input_error(
            key,
            Some(task),
            "internal error: the episode panicked".into(),
        )
    })
}

fn run_one_physical<'t>(
    by_id: &HashMap<&str, &'t Task>,
    cfg: &RunConfig,
    key: EpisodeKey,
    cache: &mut Option<PhysicalBackend<'t>>,
    run: Option<&PhysicalRun>,
    worker: usize,
) -> EpisodeRecord {
    let Some(task) = by_id.get(key.task.as_str()).copied() else {
        let why = format!("task '{}' is not loaded", key.task);
        return EpisodeRecord::input_error(key, None, why);
    };
    let Some(run) = run else {
        return EpisodeRecord::input_error(
            key,
            Some(task),
            "the physical backend was not configured".into(),
        );
    };
    let Some(anchors) = run.anchors.get(&key.task).cloned() else {
        let why = format!("task '{}': no anchor states were prepared", key.task);
        return EpisodeRecord::input_error(key, Some(task), why);
    };
    if cache.as_ref().is_none_or(|b| !b.is_for(task)) {
        *cache = None;
        let scene = match crate::backend::compose(task, &run.home) {
            Ok(s) => s,
            Err(e) => return EpisodeRecord::input_error(key, Some(task), e.to_string()),
        };
        let policy = match make_policy(task, cfg, run, worker) {
            Ok(p) => p,
            Err(e) => return EpisodeRecord::input_error(key, Some(task), format!("System 1: {e}")),
        };
        *cache = Some(PhysicalBackend::new(
            task,
            scene,
            anchors,
            policy,
            PhysicalOptions {
                start_at_anchor: cfg.episode.switching == Switching::Anchor,
                ..PhysicalOptions::default()
            },
        ));
    }
    let Some(backend) = cache.as_mut() else {
        return EpisodeRecord::input_error(key, Some(task), "no backend".into());
    };
    let mut planner = match cfg.planner.make(task, key.seed) {
        Ok(p) => p,
        Err(e) => return EpisodeRecord::input_error(key, Some(task), format!("planner: {e}")),
    };
    if let Some(dir) = &run.rollouts {
        let stem = format!("trial{}-seed{}", key.trial, key.seed);
        match Rollout::create(
            &dir.join(&key.task),
            &stem,
            task,
            key.trial,
            key.seed,
            run.video,
        ) {
            Ok(r) => backend.set_rollout(Some(r)),
            Err(e) => eprintln!("warning: rollout record: {e}"),
        }
    }
    let k2 = key.clone();
    let rec = std::panic::catch_unwind(AssertUnwindSafe(|| {
        run_episode_on(backend, task, planner.as_mut(), &cfg.episode, k2)
    }));
    match rec {
        Ok(mut r) => {
            if let Err(e) = backend.finish_rollout() {
                eprintln!("warning: rollout record: {e}");
            }
            let policy = backend.policy();
            r.policy_latency_ms = policy.latencies_ms().iter().map(|&x| x as f32).collect();
            if let Some(why) = policy.fault() {
                // The server, not the benchmark, ended this episode: it is journalled as
                // interrupted, left out of the rates, and run again by a rerun.
                r.success = false;
                r.culprit = Some(crate::episode::Culprit::Infrastructure);
                r.reason = Some(format!("interrupted: {why}"));
            }
            r
        }
        Err(_) => {
            *cache = None;
            EpisodeRecord::input_error(
                key,
                Some(task),
                "internal error: the episode panicked".into(),
            )
        }
    }
}

/// Merged shards.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The common configuration.
    pub config: RunConfig,
    /// Records of every job found, in job order.
    pub records: Vec<EpisodeRecord>,
    /// Jobs with no record.
    pub missing: Vec<EpisodeKey>,
    /// Records that belong to no job of the configuration.
    pub extra: usize,
}

/// A merge problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MergeError {
    /// A journal could not be read.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// Two journals come from different configurations.
    #[error(
        "{path}: configuration {found} differs from {expected} (of {first}); shards of different runs cannot be merged"
    )]
    Mixed {
        /// The offending journal.
        path: String,
        /// Its hash.
        found: String,
        /// The first journal's hash.
        expected: String,
        /// The first journal.
        first: String,
    },
    /// The header's configuration is not readable.
    #[error("{0}: the journal header holds no readable run configuration")]
    Header(String),
    /// Nothing to merge.
    #[error("no journals given")]
    Empty,
}

/// Merges shard journals of one run: same configuration required, duplicates collapse by key.
///
/// # Errors
/// [`MergeError`].
pub fn merge(paths: &[&Path]) -> Result<Merged, MergeError> {
    let first = paths.first().ok_or(MergeError::Empty)?;
    let mut all: BTreeMap<EpisodeKey, EpisodeRecord> = BTreeMap::new();
    let mut hash = String::new();
    let mut config: Option<RunConfig> = None;
    for p in paths {
        let c = journal::read(p)?;
        if config.is_none() {
            hash = c.config_hash.clone();
            config = Some(
                serde_json::from_value(c.config.clone())
                    .map_err(|_| MergeError::Header(p.display().to_string()))?,
            );
        } else if c.config_hash != hash {
            return Err(MergeError::Mixed {
                path: p.display().to_string(),
                found: c.config_hash,
                expected: hash,
                first: first.display().to_string(),
            });
        }
        all.extend(c.episodes);
    }
    let config = config.ok_or(MergeError::Empty)?;
    let jobs = config.jobs();
    let mut records = Vec::new();
    let mut missing = Vec::new();
    for k in &jobs {
        match all.remove(k) {
            Some(r) => records.push(r),
            None => missing.push(k.clone()),
        }
    }
    Ok(Merged {
        config,
        records,
        missing,
        extra: all.len(),
    })
}
