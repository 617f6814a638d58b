//! `cerebra bench skills`: GT plans of LIBERO tasks under a System 1 policy in physics.
//!
//! A LIBERO task has no step list; its GT plan is what the symbolic planner derives from the
//! BDDL goal under full observability ([`cerebra_planners::full_plan`]). Each episode resets
//! the task as LIBERO's evaluators do (`seed(0)`, the init row, ten no-op steps with the
//! gripper open), then runs the plan's skills one after another through the policy. The
//! episode succeeds when the BDDL goal holds at some step (LIBERO's `done`); each skill is
//! scored by the policy's own verdict, which for the scripted controller is its effect
//! predicate evaluated in the simulator.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use cerebra_env::{CompiledTask, Env, EnvConfig};
use cerebra_policies::{Policy, PolicyInput, PolicyStatus, ScriptedPolicy, StepCommand};
use cerebra_skills::Settings;
use cerebra_world::Skill;
use serde::{Deserialize, Serialize};

/// The LIBERO suites, in the order results are printed.
pub const SUITES: [&str; 5] = [
    "libero_spatial",
    "libero_object",
    "libero_goal",
    "libero_10",
    "libero_90",
];

/// LIBERO's evaluation horizon per suite (its `max_steps`), reported beside the untimed rate.
pub fn libero_horizon(suite: &str) -> usize {
    match suite {
        "libero_spatial" => 220,
        "libero_object" => 280,
        "libero_goal" => 300,
        "libero_10" => 520,
        _ => 400,
    }
}

/// Settings of a skills benchmark.
#[derive(Debug, Clone)]
pub struct Config {
    /// The cache root (`cerebra_assets::Install::root`).
    pub home: PathBuf,
    /// Suites to run.
    pub suites: Vec<String>,
    /// The first N init rows of each task (all when `None`).
    pub rows: Option<usize>,
    /// Worker threads.
    pub workers: usize,
    /// Write an mp4 of up to this many failed episodes per suite into `video_dir`.
    pub videos: usize,
    /// Where videos go.
    pub video_dir: Option<PathBuf>,
    /// Controller settings.
    pub settings: Settings,
    /// Hide the progress bar.
    pub quiet: bool,
}

/// One skill of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkillRecord {
    /// The skill call.
    pub skill: String,
    /// Its action type (`pick`, `place_in`, …).
    pub action: String,
    /// Whether the policy reported success.
    pub ok: bool,
    /// The failure reason, if any.
    pub reason: Option<String>,
    /// Control steps it took.
    pub steps: usize,
}

/// One episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Suite.
    pub suite: String,
    /// Task (BDDL file stem).
    pub task: String,
    /// Init row.
    pub row: usize,
    /// The BDDL goal held at some step.
    pub success: bool,
    /// The first step at which it held (counting the ten settle steps), if any.
    pub success_step: Option<usize>,
    /// Control steps in all.
    pub steps: usize,
    /// The skills run, in order (the plan stops at the first failure).
    pub skills: Vec<SkillRecord>,
    /// Why the episode could not run (plan, load or simulator error).
    pub error: Option<String>,
}

/// Per-suite figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuiteSummary {
    /// Episodes run.
    pub episodes: usize,
    /// Episodes whose goal held, in percent.
    pub success_rate: f64,
    /// Episodes whose goal held within LIBERO's horizon for the suite, in percent.
    pub success_rate_within_libero_horizon: f64,
    /// Mean control steps of successful episodes.
    pub mean_steps_success: f64,
    /// Per action type: attempts and success rate in percent.
    pub by_skill: BTreeMap<String, SkillSummary>,
    /// Failure counts by `action: reason` (episode errors under `episode: …`).
    pub failures: BTreeMap<String, usize>,
}

/// Per-skill figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkillSummary {
    /// Times the skill was run.
    pub attempts: usize,
    /// Of those, successes in percent.
    pub success_rate: f64,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// `cerebra.bench.skills/1`.
    pub schema: String,
    /// Per suite.
    pub suites: BTreeMap<String, SuiteSummary>,
    /// Every episode.
    pub episodes: Vec<EpisodeRecord>,
    /// Control steps per second of the whole run (all workers), wall clock.
    pub control_steps_per_s: f64,
    /// Wall time in seconds.
    pub wall_s: f64,
    /// Videos written.
    pub videos: Vec<PathBuf>,
}

/// One (task, row) job.
#[derive(Debug, Clone)]
struct Job {
    suite: String,
    bddl: PathBuf,
    init: PathBuf,
    row: usize,
}

fn jobs(cfg: &Config) -> Result<Vec<Job>, String> {
    let mut out = Vec::new();
    for suite in &cfg.suites {
        let dir = cfg.home.join("libero/bddl_files").join(suite);
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| format!("{}: {e} (run setup first)", dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "bddl"))
            .collect();
        files.sort();
        for bddl in files {
            let stem = bddl.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            let init = cfg
                .home
                .join("libero/init_files")
                .join(suite)
                .join(format!("{stem}.pruned_init"));
            let rows = cerebra_scene::init_file::InitStates::read(&init)
                .map_err(|e| format!("{}: {e}", init.display()))?
                .len();
            let n = cfg.rows.map_or(rows, |r| r.min(rows));
            for row in 0..n {
                out.push(Job {
                    suite: suite.clone(),
                    bddl: bddl.clone(),
                    init: init.clone(),
                    row,
                });
            }
        }
    }
    Ok(out)
}

/// Frames of an episode, when recording.
type Frames = Vec<(usize, usize, Vec<u8>)>;

/// Runs one episode on `task`; `frames` collects agentview frames when given (the env must then
/// render one camera).
fn episode(
    job: &Job,
    task: &CompiledTask,
    env: &mut Env,
    settings: &Settings,
    mut frames: Option<&mut Frames>,
) -> EpisodeRecord {
    let stem = job
        .bddl
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("")
        .to_string();
    let mut rec = EpisodeRecord {
        suite: job.suite.clone(),
        task: stem,
        row: job.row,
        success: false,
        success_step: None,
        steps: 0,
        skills: Vec::new(),
        error: None,
    };
    let plan = match plan_of(&job.bddl) {
        Ok(p) => p,
        Err(e) => {
            rec.error = Some(format!("plan: {e}"));
            return rec;
        }
    };
    let state = match cerebra_env::init_row(&job.init, job.row) {
        Ok(s) => s,
        Err(e) => {
            rec.error = Some(format!("init: {e}"));
            return rec;
        }
    };
    let mut obs = match env.reset(0, Some(&state)) {
        Ok(o) => o,
        Err(e) => {
            rec.error = Some(format!("reset: {e}"));
            return rec;
        }
    };
    let record = |obs: &cerebra_env::GymObservation, frames: &mut Option<&mut Frames>| {
        if let (Some(f), Some(img)) = (frames.as_deref_mut(), obs.images.values().next()) {
            f.push((img.width, img.height, img.rgb.clone()));
        }
    };
    let step = |env: &mut Env, a: [f64; 7], rec: &mut EpisodeRecord| {
        let r = env.step(a).map_err(|e| e.to_string())?;
        rec.steps += 1;
        if r.terminated && rec.success_step.is_none() {
            rec.success = true;
            rec.success_step = Some(rec.steps);
        }
        if env.sim().is_some_and(cerebra_sim::Sim::unstable) {
            return Err("the simulation became unstable".to_string());
        }
        Ok(r.obs)
    };
    for _ in 0..10 {
        match step(env, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0], &mut rec) {
            Ok(o) => obs = o,
            Err(e) => {
                rec.error = Some(format!("simulator: {e}"));
                return rec;
            }
        }
        record(&obs, &mut frames);
    }
    let mut policy = ScriptedPolicy::new(settings.clone(), None);
    for skill in &plan {
        let _ = policy.reset(&StepCommand::from_skill(skill));
        let start = rec.steps;
        let verdict = loop {
            let (Some(sim), task) = (env.sim(), task) else {
                break Err("no simulation".to_string());
            };
            let out = match policy.act(&PolicyInput {
                obs: &obs,
                task,
                sim,
            }) {
                Ok(o) => o,
                Err(e) => break Err(e.to_string()),
            };
            for a in &out.actions {
                match step(env, *a, &mut rec) {
                    Ok(o) => obs = o,
                    Err(e) => {
                        rec.error = Some(format!("simulator: {e}"));
                        return rec;
                    }
                }
                record(&obs, &mut frames);
            }
            match out.status {
                PolicyStatus::Acting => {}
                PolicyStatus::Done => break Ok(()),
                PolicyStatus::Failed(r) => break Err(r),
            }
        };
        let ok = verdict.is_ok();
        rec.skills.push(SkillRecord {
            skill: skill.to_string(),
            action: skill.action.name().to_string(),
            ok,
            reason: verdict.err(),
            steps: rec.steps - start,
        });
        if !ok {
            break;
        }
    }
    rec
}

/// Runs one episode of `suite/task` (a BDDL file stem) at init row `row`.
pub fn run_one(
    home: &Path,
    suite: &str,
    task: &str,
    row: usize,
    settings: &Settings,
) -> Result<EpisodeRecord, String> {
    let job = Job {
        suite: suite.to_string(),
        bddl: home
            .join("libero/bddl_files")
            .join(suite)
            .join(format!("{task}.bddl")),
        init: home
            .join("libero/init_files")
            .join(suite)
            .join(format!("{task}.pruned_init")),
        row,
    };
    let t = CompiledTask::load(&job.bddl, &cerebra_scene::AssetPaths::under(home))
        .map_err(|e| format!("{}: {e}", job.bddl.display()))?;
    let mut env = Env::new(t.clone(), env_config(false));
    Ok(episode(&job, &t, &mut env, settings, None))
}

fn plan_of(bddl: &Path) -> Result<Vec<Skill>, String> {
    let text = std::fs::read_to_string(bddl).map_err(|e| format!("{}: {e}", bddl.display()))?;
    let scene =
        cerebra_world::Scene::parse(&text).map_err(|e| format!("{}: {e}", bddl.display()))?;
    cerebra_planners::full_plan(&scene)
}

fn env_config(camera: bool) -> EnvConfig {
    EnvConfig {
        cameras: if camera {
            vec!["agentview".into()]
        } else {
            Vec::new()
        },
        image_size: 256,
        opengl_rows: false,
        horizon: usize::MAX,
        ..EnvConfig::default()
    }
}

/// Runs the benchmark.
pub fn run(cfg: &Config) -> Result<Report, String> {
    let jobs = jobs(cfg)?;
    let bar = crate::progress::counter(jobs.len() as u64, "episodes", cfg.quiet);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, EpisodeRecord)>> = Mutex::new(Vec::new());
    let ok = Mutex::new((0usize, 0usize));
    let t0 = std::time::Instant::now();
    let assets = cerebra_scene::AssetPaths::under(&cfg.home);
    std::thread::scope(|s| {
        for _ in 0..cfg.workers.max(1) {
            s.spawn(|| {
                let mut cached: Option<(PathBuf, CompiledTask, Env)> = None;
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    if cached.as_ref().is_none_or(|(p, _, _)| p != &job.bddl) {
                        cached = match CompiledTask::load(&job.bddl, &assets) {
                            Ok(t) => {
                                Some((job.bddl.clone(), t.clone(), Env::new(t, env_config(false))))
                            }
                            Err(e) => {
                                let rec = EpisodeRecord {
                                    suite: job.suite.clone(),
                                    task: job.bddl.display().to_string(),
                                    row: job.row,
                                    success: false,
                                    success_step: None,
                                    steps: 0,
                                    skills: Vec::new(),
                                    error: Some(format!("load: {e}")),
                                };
                                if let Ok(mut r) = results.lock() {
                                    r.push((i, rec));
                                }
                                bar.inc(1);
                                continue;
                            }
                        };
                    }
                    let Some((_, task, env)) = cached.as_mut() else {
                        continue;
                    };
                    let rec = episode(job, task, env, &cfg.settings, None);
                    if let Ok(mut o) = ok.lock() {
                        o.0 += usize::from(rec.success);
                        o.1 += 1;
                        bar.set_message(format!("success {:.1}%", 100.0 * o.0 as f64 / o.1 as f64));
                    }
                    bar.inc(1);
                    if let Ok(mut r) = results.lock() {
                        r.push((i, rec));
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    let mut episodes: Vec<(usize, EpisodeRecord)> = results.into_inner().unwrap_or_default();
    episodes.sort_by_key(|(i, _)| *i);
    let episodes: Vec<EpisodeRecord> = episodes.into_iter().map(|(_, r)| r).collect();
    let steps: usize = episodes.iter().map(|e| e.steps).sum();
    let videos = match &cfg.video_dir {
        Some(dir) if cfg.videos > 0 => record_failures(cfg, &jobs, &episodes, dir)?,
        _ => Vec::new(),
    };
    Ok(Report {
        schema: "cerebra.bench.skills/1".into(),
        suites: summarise(&episodes),
        control_steps_per_s: steps as f64 / wall_s.max(1e-9),
        wall_s,
        episodes,
        videos,
    })
}

/// Per-suite figures of `episodes`.
pub fn summarise(episodes: &[EpisodeRecord]) -> BTreeMap<String, SuiteSummary> {
    let mut out = BTreeMap::new();
    let pct = |a: usize, b: usize| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    let mut suites: Vec<&str> = episodes.iter().map(|e| e.suite.as_str()).collect();
    suites.dedup();
    suites.sort();
    suites.dedup();
    for suite in suites {
        let eps: Vec<&EpisodeRecord> = episodes.iter().filter(|e| e.suite == suite).collect();
        let horizon = libero_horizon(suite) + 10;
        let won: Vec<&&EpisodeRecord> = eps.iter().filter(|e| e.success).collect();
        let mut by: BTreeMap<String, (usize, usize)> = BTreeMap::new();
        let mut failures = BTreeMap::new();
        for e in &eps {
            for s in &e.skills {
                let c = by.entry(s.action.clone()).or_default();
                c.0 += 1;
                c.1 += usize::from(s.ok);
                if let Some(r) = &s.reason {
                    let label = r.split(':').next().unwrap_or(r).to_string();
                    *failures
                        .entry(format!("{}: {label}", s.action))
                        .or_default() += 1;
                }
            }
            if let Some(err) = &e.error {
                let label = err.split(':').next().unwrap_or(err).to_string();
                *failures.entry(format!("episode: {label}")).or_default() += 1;
            }
            if e.error.is_none() && !e.success && e.skills.iter().all(|s| s.ok) {
                *failures
                    .entry("plan done, goal false".to_string())
                    .or_default() += 1;
            }
        }
        out.insert(
            suite.to_string(),
            SuiteSummary {
                episodes: eps.len(),
                success_rate: pct(won.len(), eps.len()),
                success_rate_within_libero_horizon: pct(
                    eps.iter()
                        .filter(|e| e.success_step.is_some_and(|s| s <= horizon))
                        .count(),
                    eps.len(),
                ),
                mean_steps_success: if won.is_empty() {
                    0.0
                } else {
                    won.iter()
                        .map(|e| e.success_step.unwrap_or(0) as f64)
                        .sum::<f64>()
                        / won.len() as f64
                },
                by_skill: by
                    .into_iter()
                    .map(|(k, (n, ok))| {
                        (
                            k,
                            SkillSummary {
                                attempts: n,
                                success_rate: pct(ok, n),
                            },
                        )
                    })
                    .collect(),
                failures,
            },
        );
    }
    out
}

/// Reruns up to `cfg.videos` failed episodes per suite with the agentview camera (the same
/// seed and row give the same episode) and writes each as an mp4.
fn record_failures(
    cfg: &Config,
    jobs: &[Job],
    episodes: &[EpisodeRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let assets = cerebra_scene::AssetPaths::under(&cfg.home);
    let mut out = Vec::new();
    let mut per_suite: BTreeMap<&str, usize> = BTreeMap::new();
    for (job, rec) in jobs.iter().zip(episodes) {
        if rec.success || rec.error.as_deref().is_some_and(|e| e.starts_with("load")) {
            continue;
        }
        let n = per_suite.entry(job.suite.as_str()).or_default();
        if *n >= cfg.videos {
            continue;
        }
        *n += 1;
        let task = CompiledTask::load(&job.bddl, &assets).map_err(|e| e.to_string())?;
        let mut env = Env::new(task.clone(), env_config(true));
        let mut frames = Frames::new();
        episode(job, &task, &mut env, &cfg.settings, Some(&mut frames));
        let path = dir.join(format!("{}--{}--row{}.mp4", job.suite, rec.task, job.row));
        crate::video::write_mp4(&path, &frames, 20)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        out.push(path);
    }
    Ok(out)
}

/// A markdown table of the per-suite figures.
pub fn markdown(report: &Report) -> String {
    let mut s = String::from(
        "| suite | episodes | success % | within LIBERO horizon % | mean steps | failures |\n|---|---:|---:|---:|---:|---|\n",
    );
    for (name, x) in &report.suites {
        let f: Vec<String> = x
            .failures
            .iter()
            .map(|(k, v)| format!("{k} ×{v}"))
            .collect();
        s.push_str(&format!(
            "| {name} | {} | {:.1} | {:.1} | {:.0} | {} |\n",
            x.episodes,
            x.success_rate,
            x.success_rate_within_libero_horizon,
            x.mean_steps_success,
            f.join(", ")
        ));
    }
    s.push_str("\n| suite | skill | attempts | success % |\n|---|---|---:|---:|\n");
    for (name, x) in &report.suites {
        for (k, v) in &x.by_skill {
            s.push_str(&format!(
                "| {name} | {k} | {} | {:.1} |\n",
                v.attempts, v.success_rate
            ));
        }
    }
    s
}
