//! Demonstration collection: the GT plan of every training variant executed by the scripted
//! System 1 in the physical backend, recording states and actions only (no rendering).
//!
//! # Attempts and seeds
//! A variant is one task folder of the suite. Attempt `k` of a variant starts from the placement
//! of reset seed `seed + k`: the flat state of that reset (object poses, articulation joints) is
//! loaded over the [`ANCHOR_SEED`] reset, as RoboCerebra's evaluator loads a demonstration's first
//! state into an env seeded 0, so that every recorded state replays in the env the evaluator
//! builds. Seed 0 is the plain seed-0 reset (the state the anchors of `cerebra eval` come from).
//! Then ten no-op settle steps (gripper open) run, and the plan's skills one after another, each
//! with at most `budget` control steps. Collection stops at the first step System 1 does not
//! complete (its verdict failed, or a goal other than `pick`/`pour` does not hold after it): the
//! attempt is kept, marked failed, with the failed step's frames (the incomplete clips of the
//! progress set come from there). Attempts go on until a variant has `per_variant` successes or
//! `max_attempts` attempts.
//!
//! # Files (atomic, resumable)
//! `<out>/trajectories/<variant>/attempt-<k>.hdf5` — `data/demo_1/states` (T, 1+nq+nv) and
//! `data/demo_1/actions` (T, 7), float64: `states[t]` is the state before `actions[t]`, the settle
//! steps included; and `attempt-<k>.json` ([`Trajectory`], schema `cerebra.trajectory/1`): the
//! steps' `[start, end)` frame ranges, verdicts and the final predicate values. Both are written
//! to a temporary name and renamed; the JSON is written last, so a rerun skips every attempt whose
//! JSON exists and redoes any other.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use cerebra_bench::backend::{
    ANCHOR_SEED, PhysicalAnchors, PhysicalBackend, PhysicalOptions, RECORD_BUDGET, SETTLE_STEPS,
    StepJudge, compose, hidden_seats, seat_hidden,
};
use cerebra_world::demo::{Demo, Table};
use cerebra_world::{Predicate, Task};
use serde::{Deserialize, Serialize};

use crate::suite::Variant;
use crate::{DatasetError, write_atomic};

/// The schema tag of a trajectory record.
pub const TRAJECTORY_SCHEMA: &str = "cerebra.trajectory/1";

/// Settings of a collection run.
#[derive(Debug, Clone)]
pub struct CollectConfig {
    /// The cache root (scenes, assets).
    pub home: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// Successful demonstrations wanted per variant. Default 10 (the paper's training set).
    pub per_variant: usize,
    /// Attempts allowed per variant. Default `3 × per_variant`.
    pub max_attempts: usize,
    /// Base placement seed (attempt `k` uses `seed + k`). Default 0.
    pub seed: u32,
    /// Control steps System 1 may spend on one step. Default [`RECORD_BUDGET`] (600).
    pub budget: usize,
    /// Worker threads. Default 1.
    pub workers: usize,
    /// Hide the progress bar.
    pub quiet: bool,
}

impl CollectConfig {
    /// The defaults for a home and an output folder.
    pub fn new(home: PathBuf, out: PathBuf) -> CollectConfig {
        CollectConfig {
            home,
            out,
            per_variant: 10,
            max_attempts: 30,
            seed: 0,
            budget: RECORD_BUDGET,
            workers: 1,
            quiet: false,
        }
    }
}

/// One step of a trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// 0-based step index.
    pub index: usize,
    /// The step instruction.
    pub instruction: String,
    /// The grounded skill call.
    pub skill: String,
    /// Its action type (`pick`, `place_in`, …).
    pub action: String,
    /// First frame of the step.
    pub start: usize,
    /// One past its last frame.
    pub end: usize,
    /// Whether System 1 completed it.
    pub ok: bool,
    /// Why not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// One goal predicate and whether it held at the end.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PredicateValue {
    /// The predicate (`in butter_1 basket_1_contain_region`).
    pub predicate: String,
    /// Whether it held.
    pub holds: bool,
}

/// The record of one attempt (`attempt-<k>.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// [`TRAJECTORY_SCHEMA`].
    pub schema: String,
    /// The variant (its folder relative to the suite).
    pub variant: String,
    /// The task id.
    pub task: String,
    /// The task type's folder name.
    pub task_type: String,
    /// Attempt number within the variant.
    pub attempt: usize,
    /// The reset seed whose placement the attempt started from.
    pub placement_seed: u32,
    /// Every step completed.
    pub success: bool,
    /// Frames (rows of states and actions).
    pub frames: usize,
    /// Values per state (`1 + nq + nv`).
    pub state_width: usize,
    /// The steps run (up to and including the first failed one).
    pub steps: Vec<StepRecord>,
    /// The task's static goal predicates at the last frame's successor state.
    pub final_predicates: Vec<PredicateValue>,
    /// Seconds the attempt took (physics and control, no rendering).
    pub wall_s: f64,
    /// A scene or simulator error that stopped the attempt before System 1 ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Trajectory {
    /// The attempt's file stem (`attempt-003`).
    pub fn stem(attempt: usize) -> String {
        format!("attempt-{attempt:03}")
    }

    /// Reads a record.
    ///
    /// # Errors
    /// [`DatasetError`] naming the file.
    pub fn read(path: &Path) -> Result<Trajectory, DatasetError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| DatasetError::new(path, format!("cannot read: {e}")))?;
        let t: Trajectory = serde_json::from_str(&text)
            .map_err(|e| DatasetError::new(path, format!("line {}: {e}", e.line())))?;
        if t.schema != TRAJECTORY_SCHEMA {
            return Err(DatasetError::new(
                path,
                format!("schema '{}' is not '{TRAJECTORY_SCHEMA}'", t.schema),
            ));
        }
        Ok(t)
    }
}

/// The predicates whose final values a trajectory records: every step goal and the final goal
/// except the stateful `pick`/`pour` monitors, deduplicated, in step order.
pub fn static_goals(task: &Task) -> Vec<Predicate> {
    let mut out: Vec<Predicate> = Vec::new();
    let all = task
        .spec
        .steps
        .iter()
        .flat_map(|s| s.goals.iter().map(|g| g.pred.clone()))
        .chain(task.final_goal());
    for p in all {
        if !matches!(p, Predicate::Pick(_) | Predicate::Pour(..)) && !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// Reads the static goals from a backend.
pub fn read_predicates(b: &PhysicalBackend<'_>, goals: &[Predicate]) -> Vec<PredicateValue> {
    goals
        .iter()
        .map(|p| PredicateValue {
            predicate: p.to_string(),
            holds: b.peek_predicate(p),
        })
        .collect()
}

fn empty_anchors() -> Arc<PhysicalAnchors> {
    Arc::new(PhysicalAnchors {
        seed: ANCHOR_SEED,
        states: Vec::new(),
        source: "none (demonstration collection)".into(),
        stopped: None,
        stopped_by_system1: false,
    })
}

/// A backend for `task` over a compiled scene, with the scripted System 1 (default settings).
pub fn backend<'a>(task: &'a Task, scene: cerebra_env::CompiledTask) -> PhysicalBackend<'a> {
    PhysicalBackend::new(
        task,
        scene,
        empty_anchors(),
        PhysicalBackend::scripted(task),
        PhysicalOptions::default(),
    )
}

/// Runs one attempt; returns the record and its demonstration.
///
/// # Errors
/// [`DatasetError`] only for a scene that cannot be composed; a failed attempt is a record.
pub fn run_attempt(
    variant: &Variant,
    home: &Path,
    attempt: usize,
    seed: u32,
    budget: usize,
) -> Result<(Trajectory, Demo), DatasetError> {
    let t0 = Instant::now();
    let task = &variant.task;
    let scene = compose(task, home)
        .map_err(|e| DatasetError::new(&variant.dir, format!("composing the scene: {e}")))?;
    let placement_seed = seed.wrapping_add(attempt as u32);
    let mut rec = Trajectory {
        schema: TRAJECTORY_SCHEMA.into(),
        variant: variant.id.clone(),
        task: task.spec.id.clone(),
        task_type: task.spec.task_type.dir_name().into(),
        attempt,
        placement_seed,
        success: false,
        frames: 0,
        state_width: 0,
        steps: Vec::new(),
        final_predicates: Vec::new(),
        wall_s: 0.0,
        error: None,
    };
    let row = if placement_seed == ANCHOR_SEED {
        None
    } else {
        let seats = hidden_seats(task, &scene);
        match scene.reset(placement_seed, None).map(|mut s| {
            seat_hidden(&mut s, &seats);
            s.flat_state()
        }) {
            Ok(r) => Some(r),
            Err(e) => {
                rec.error = Some(format!("reset with seed {placement_seed}: {e}"));
                return Ok((rec, Demo::default()));
            }
        }
    };
    let mut b = backend(task, scene);
    b.set_frames(true);
    if let Err(e) = b.start_at_row(row.as_deref()) {
        rec.error = Some(e.message);
        return Ok((rec, Demo::default()));
    }
    let mut broken = None;
    for _ in 0..SETTLE_STEPS {
        if let Err(e) = b.step_action([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]) {
            broken = Some(e);
            break;
        }
    }
    let mut success = broken.is_none();
    if let Some(e) = broken {
        rec.error = Some(format!("settling: {e}"));
    }
    let mut judge = StepJudge::reached(task);
    for (s, step) in task.spec.steps.iter().enumerate() {
        if !success {
            break;
        }
        // The settle steps belong to the first step, which starts at frame 0.
        let start = if s == 0 { 0 } else { b.frames().len() };
        let (_, reason) = b.run_gt_step(s, budget, &mut judge);
        success = reason.is_none();
        rec.steps.push(StepRecord {
            index: s,
            instruction: step.instruction.clone(),
            skill: step.skill.to_string(),
            action: step.skill.action.name().into(),
            start,
            end: b.frames().len(),
            ok: success,
            reason,
        });
    }
    rec.final_predicates = read_predicates(&b, &static_goals(task));
    rec.success = success && rec.steps.len() == task.spec.steps.len();
    let frames = b.take_frames();
    rec.frames = frames.len();
    rec.state_width = frames.first().map_or(0, |f| f.0.len());
    let mut states = Vec::with_capacity(frames.len() * rec.state_width);
    let mut actions = Vec::with_capacity(frames.len() * 7);
    for (s, a) in &frames {
        states.extend_from_slice(s);
        actions.extend_from_slice(a);
    }
    rec.wall_s = t0.elapsed().as_secs_f64();
    Ok((
        rec,
        Demo {
            states: Table::new(rec_width(&frames), states),
            actions: Table::new(7, actions),
        },
    ))
}

fn rec_width(frames: &[(Vec<f64>, [f64; 7])]) -> usize {
    frames.first().map_or(0, |f| f.0.len())
}

/// The folder of a variant's attempts.
pub fn variant_dir(out: &Path, variant: &str) -> PathBuf {
    out.join("trajectories").join(variant)
}

/// Every finished attempt under `out`, sorted by variant and attempt.
///
/// # Errors
/// [`DatasetError`] naming a record that cannot be read.
pub fn finished(out: &Path) -> Result<Vec<(PathBuf, Trajectory)>, DatasetError> {
    let mut out_list = Vec::new();
    let root = out.join("trajectories");
    if !root.is_dir() {
        return Ok(out_list);
    }
    let mut stack = vec![root];
    while let Some(d) = stack.pop() {
        let rd = std::fs::read_dir(&d)
            .map_err(|e| DatasetError::new(&d, format!("cannot list: {e}")))?;
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("attempt-"))
            {
                let t = Trajectory::read(&p)?;
                out_list.push((p, t));
            }
        }
    }
    out_list.sort_by(|a, b| (&a.1.variant, a.1.attempt).cmp(&(&b.1.variant, b.1.attempt)));
    Ok(out_list)
}

/// What a collection run did.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CollectSummary {
    /// Variants.
    pub variants: usize,
    /// Attempts found finished before the run (skipped).
    pub resumed: usize,
    /// Variants whose task changed only in wording since their attempts were recorded: the kept
    /// task and the attempts' step instructions were rewritten.
    #[serde(default)]
    pub refreshed: Vec<String>,
    /// Attempts run now.
    pub attempts_run: usize,
    /// Successful attempts run now.
    pub successes_run: usize,
    /// Control steps of the attempts run now.
    pub control_steps_run: usize,
    /// Wall seconds of the run.
    pub wall_s: f64,
    /// Workers.
    pub workers: usize,
    /// Per variant: (attempts, successes) over all finished attempts.
    pub per_variant: Vec<VariantCount>,
    /// Attempts that could not be written, with the reason.
    pub errors: Vec<String>,
}

/// Attempts and successes of one variant.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct VariantCount {
    /// Variant id.
    pub variant: String,
    /// Finished attempts.
    pub attempts: usize,
    /// Successful ones.
    pub successes: usize,
}

impl CollectSummary {
    /// Trajectories per hour of the attempts run now (wall time, all workers).
    pub fn trajectories_per_hour(&self) -> f64 {
        self.attempts_run as f64 / self.wall_s.max(1e-9) * 3600.0
    }

    /// Control steps per second of the attempts run now (wall time, all workers).
    pub fn control_steps_per_s(&self) -> f64 {
        self.control_steps_run as f64 / self.wall_s.max(1e-9)
    }
}

/// Collects demonstrations of `variants` into `cfg.out` (parallel, resumable).
///
/// # Errors
/// [`DatasetError`] when the output folder cannot be read or created.
pub fn collect(variants: &[Variant], cfg: &CollectConfig) -> Result<CollectSummary, DatasetError> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&cfg.out)
        .map_err(|e| DatasetError::new(&cfg.out, format!("cannot create: {e}")))?;
    let mut done = finished(&cfg.out)?;
    let mut refreshed = Vec::new();
    for v in variants {
        let d = crate::cases::task_dir(&cfg.out, &v.id);
        if d.join("task.json").is_file() {
            let kept = crate::cases::load_task(&cfg.out, &v.id)?;
            if kept.spec == v.task.spec && kept.bddl == v.task.bddl {
                continue;
            }
            if !same_plan(&kept, &v.task) {
                return Err(DatasetError::new(
                    &d,
                    format!(
                        "the demonstrations of {} were recorded for another version of the task \
                         (its steps, scene or variants differ): collect into a new folder",
                        v.id
                    ),
                ));
            }
            // Only the wording changed: the recorded states and actions stand.
            refresh_wording(&mut done, &v.id, &v.task)?;
            refreshed.push(v.id.clone());
        }
        v.task
            .save(&d)
            .map_err(|e| DatasetError::new(&d, format!("cannot write the task: {e}")))?;
    }
    // Per variant: finished attempt numbers and successes (shared by the workers).
    let state: Vec<Mutex<(Vec<usize>, usize)>> = variants
        .iter()
        .map(|v| {
            let mine: Vec<&Trajectory> = done
                .iter()
                .map(|(_, t)| t)
                .filter(|t| t.variant == v.id)
                .collect();
            Mutex::new((
                mine.iter().map(|t| t.attempt).collect(),
                mine.iter().filter(|t| t.success).count(),
            ))
        })
        .collect();
    // Jobs round-robin over variants, attempt-major, so every variant advances together.
    let jobs: Vec<(usize, usize)> = (0..cfg.max_attempts)
        .flat_map(|k| (0..variants.len()).map(move |v| (v, k)))
        .collect();
    let needed = |v: usize| -> bool {
        state[v]
            .lock()
            .map(|s| s.1 < cfg.per_variant)
            .unwrap_or(false)
    };
    let total_wanted = variants.len() * cfg.per_variant;
    let have: usize = state
        .iter()
        .map(|s| s.lock().map(|s| s.1.min(cfg.per_variant)).unwrap_or(0))
        .sum();
    let bar = cerebra_bench::progress::counter(total_wanted as u64, "demos", cfg.quiet);
    bar.set_position(have as u64);
    let next = AtomicUsize::new(0);
    let summary = Mutex::new(CollectSummary {
        variants: variants.len(),
        resumed: done.len(),
        refreshed,
        workers: cfg.workers.max(1),
        ..CollectSummary::default()
    });
    std::thread::scope(|scope| {
        for _ in 0..cfg.workers.max(1) {
            scope.spawn(|| {
                loop {
                    let j = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&(v, k)) = jobs.get(j) else { break };
                    if !needed(v) {
                        continue;
                    }
                    if state[v].lock().map(|s| s.0.contains(&k)).unwrap_or(true) {
                        continue;
                    }
                    let variant = &variants[v];
                    let res = run_attempt(variant, &cfg.home, k, cfg.seed, cfg.budget)
                        .and_then(|(t, d)| save_attempt(&cfg.out, &t, &d).map(|()| t));
                    let mut sum = summary.lock().unwrap_or_else(|e| e.into_inner());
                    match res {
                        Ok(t) => {
                            sum.attempts_run += 1;
                            sum.control_steps_run += t.frames;
                            if let Ok(mut s) = state[v].lock() {
                                s.0.push(k);
                                if t.success {
                                    sum.successes_run += 1;
                                    if s.1 < cfg.per_variant {
                                        bar.inc(1);
                                    }
                                    s.1 += 1;
                                }
                            }
                            bar.set_message(format!(
                                "{} attempts, {} ok",
                                sum.attempts_run, sum.successes_run
                            ));
                        }
                        Err(e) => sum.errors.push(e.to_string()),
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut sum = summary.into_inner().unwrap_or_else(|e| e.into_inner());
    sum.wall_s = t0.elapsed().as_secs_f64();
    for (v, s) in variants.iter().zip(&state) {
        let s = s.lock().unwrap_or_else(|e| e.into_inner());
        sum.per_variant.push(VariantCount {
            variant: v.id.clone(),
            attempts: s.0.len(),
            successes: s.1,
        });
    }
    Ok(sum)
}

/// Writes an attempt's HDF5 then its JSON record, each atomically.
///
/// # Errors
/// [`DatasetError`] naming the file.
pub fn save_attempt(out: &Path, t: &Trajectory, demo: &Demo) -> Result<(), DatasetError> {
    let dir = variant_dir(out, &t.variant);
    std::fs::create_dir_all(&dir)
        .map_err(|e| DatasetError::new(&dir, format!("cannot create: {e}")))?;
    let stem = Trajectory::stem(t.attempt);
    let h5 = dir.join(format!("{stem}.hdf5"));
    if demo.states.rows() > 0 {
        let tmp = dir.join(format!(".{stem}.hdf5.tmp"));
        demo.write(&tmp)
            .map_err(|e| DatasetError::new(&h5, e.to_string()))?;
        std::fs::rename(&tmp, &h5)
            .map_err(|e| DatasetError::new(&h5, format!("cannot rename: {e}")))?;
    }
    let mut json =
        serde_json::to_string_pretty(t).map_err(|e| DatasetError::new(&h5, e.to_string()))?;
    json.push('\n');
    write_atomic(&dir.join(format!("{stem}.json")), json.as_bytes())
}

/// Whether two versions of a task differ in wording only (the instructions, the BDDL's
/// `:language`): same type, steps, goals, scene and variants, so that demonstrations of one are
/// demonstrations of the other.
fn same_plan(a: &Task, b: &Task) -> bool {
    let plan = |t: &Task| {
        let mut spec = t.spec.clone();
        spec.instruction.clear();
        for s in &mut spec.steps {
            s.instruction.clear();
        }
        (spec, t.bddl_without_language())
    };
    plan(a) == plan(b)
}

/// Rewrites the step instructions of `variant`'s finished attempts from `task`.
fn refresh_wording(
    done: &mut [(PathBuf, Trajectory)],
    variant: &str,
    task: &Task,
) -> Result<(), DatasetError> {
    for (path, t) in done.iter_mut().filter(|(_, t)| t.variant == variant) {
        for s in &mut t.steps {
            if let Some(step) = task.spec.steps.get(s.index) {
                s.instruction.clone_from(&step.instruction);
            }
        }
        let mut json =
            serde_json::to_string_pretty(t).map_err(|e| DatasetError::new(path, e.to_string()))?;
        json.push('\n');
        write_atomic(path, json.as_bytes())?;
    }
    Ok(())
}

/// The demonstration file of a record found at `json`.
pub fn demo_path(json: &Path) -> PathBuf {
    json.with_extension("hdf5")
}
