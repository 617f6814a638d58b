//! Integration tests of the harness on the starter suite: planner scores, determinism, resume after
//! an interruption, shards and merge, broken input, and the LLM planner end to end against the local
//! OpenAI-compatible test server.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use cerebra_bench::episode::{Culprit, EpisodeConfig, EpisodeRecord, Protocol, Switching};
use cerebra_bench::journal::{Journal, JournalError};
use cerebra_bench::metrics::{by_type, memory_rates};
use cerebra_bench::report::Results;
use cerebra_bench::run::{
    ExecOptions, PlannerChoice, RunConfig, Shard, Silent, TaskRef, execute, merge,
};
use cerebra_bench::starter::{starter_tasks, write_starter};
use cerebra_planners::llm::LlmConfig;
use cerebra_planners::mock_server::{MockServer, Reply};
use cerebra_planners::{Brief, Feedback, Observation, Planner, SymbolicPlanner};
use cerebra_world::{Loc, Skill, Task, TaskType, View};
use serde_json::{Value, json};

use cerebra_testkit::Scratch;

fn config(
    tasks: &[Task],
    planner: PlannerChoice,
    episode: EpisodeConfig,
    trials: u32,
) -> RunConfig {
    RunConfig {
        backend: "symbolic".into(),
        planner,
        episode,
        trials,
        seed: 7,
        tasks: tasks.iter().map(TaskRef::of).collect(),
        version: "test".into(),
        policy: None,
        policy_config: None,
    }
}

fn run(tasks: &[Task], cfg: &RunConfig, threads: usize) -> Vec<EpisodeRecord> {
    let opts = ExecOptions {
        threads,
        ..ExecOptions::default()
    };
    execute(
        tasks,
        cfg,
        &cfg.jobs(),
        &BTreeMap::new(),
        None,
        &Silent,
        &opts,
    )
    .unwrap()
}

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-bench-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The default episode configuration with `protocol` and `switching`.
fn mode(protocol: Protocol, switching: Switching) -> EpisodeConfig {
    EpisodeConfig {
        protocol,
        switching,
        ..EpisodeConfig::default()
    }
}

/// The default (HPE) episode configuration with `switching`.
fn switched(switching: Switching) -> EpisodeConfig {
    mode(Protocol::Hpe, switching)
}

fn all_modes() -> Vec<EpisodeConfig> {
    let mut v = Vec::new();
    for protocol in [Protocol::GtPlan, Protocol::Planner, Protocol::Hpe] {
        for switching in [Switching::Anchor, Switching::Free] {
            v.push(mode(protocol, switching));
        }
    }
    v
}

/// The starter tasks of the given types.
fn starter_of(types: &[TaskType]) -> Vec<Task> {
    starter_tasks()
        .unwrap()
        .into_iter()
        .filter(|t| types.contains(&t.spec.task_type))
        .collect()
}

#[test]
fn the_committed_starter_suite_matches_its_generator() {
    let tmp = scratch("starter");
    assert_eq!(write_starter(&tmp).unwrap(), 18);
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suite/starter");
    let dirs = cerebra_world::discover(&tmp);
    assert_eq!(dirs.len(), 18);
    for d in dirs {
        let rel = d.strip_prefix(&tmp).unwrap();
        for f in ["task.json", "scene.bddl"] {
            assert_eq!(
                std::fs::read_to_string(d.join(f)).unwrap(),
                std::fs::read_to_string(committed.join(rel).join(f)).unwrap_or_default(),
                "{} differs: run `cerebra task starter --out suite/starter`",
                rel.join(f).display()
            );
        }
    }
    let types: Vec<TaskType> = starter_tasks()
        .unwrap()
        .iter()
        .map(|t| t.spec.task_type)
        .collect();
    for t in TaskType::ALL {
        assert_eq!(types.iter().filter(|x| **x == t).count(), 3, "{t}");
    }
}

#[test]
fn gt_scores_100_on_every_undisturbed_starter_task_in_every_mode() {
    let tasks = starter_tasks().unwrap();
    for ep in all_modes() {
        let cfg = config(&tasks, PlannerChoice::Gt, ep.clone(), 2);
        for r in run(&tasks, &cfg, 0) {
            if r.key.task_type.is_disturbed() {
                continue;
            }
            assert_eq!(
                r.credited + r.excluded,
                r.total,
                "{:?} {:?}: {:?}",
                ep.protocol,
                ep.switching,
                r
            );
        }
    }
}

#[test]
fn gt_plan_failures_are_never_the_planners() {
    let tasks = starter_tasks().unwrap();
    for switching in [Switching::Anchor, Switching::Free] {
        let cfg = config(
            &tasks,
            PlannerChoice::Gt,
            mode(Protocol::GtPlan, switching),
            4,
        );
        let recs = run(&tasks, &cfg, 0);
        let failed: Vec<&EpisodeRecord> = recs.iter().filter(|r| !r.success).collect();
        assert!(
            !failed.is_empty(),
            "{switching:?}: disturbances cost something"
        );
        for r in failed {
            assert!(r.key.task_type.is_disturbed(), "{r:?}");
            assert_eq!(r.culprit, Some(Culprit::Disturbance), "{r:?}");
        }
    }
}

#[test]
fn symbolic_planner_is_perfect_on_ideal_and_explores_in_memory_tasks() {
    let tasks = starter_tasks().unwrap();
    for switching in [Switching::Anchor, Switching::Free] {
        let ep = switched(switching);
        let cfg = config(&tasks, PlannerChoice::Symbolic { memory: true }, ep, 2);
        let recs = run(&tasks, &cfg, 0);
        let t = by_type(&recs);
        assert_eq!(t["Ideal"].SR, 100.0, "{switching:?}");
        assert_eq!(t["Ideal"].success, 100.0);
        for r in recs
            .iter()
            .filter(|r| r.key.task_type == TaskType::MemoryExploration)
        {
            assert!(r.explore_actions >= 2, "{r:?}");
            assert!(r.found_hidden);
        }
        let all: Vec<&EpisodeRecord> = recs.iter().collect();
        let m = memory_rates(&all);
        let gt_len = 4.0_f64.min(6.0);
        assert!(
            m.eta_Exp.unwrap() > 0.0 && m.eta_Exp.unwrap() < 100.0 / gt_len,
            "{m:?}"
        );
        assert_eq!(m.SR_Exp_only, Some(100.0));
        assert_eq!(m.Acc_Dec_mode, Some(100.0));
        // Under anchors a teleport can leave it acting on a step the monitor already counts.
        assert!(m.Acc_Dec.unwrap() >= 95.0, "{m:?}");
        if switching == Switching::Free {
            assert_eq!(m.Acc_Dec, Some(100.0));
        }
    }
}

#[test]
fn memory_matters_for_memory_execution() {
    let tasks = starter_of(&[TaskType::MemoryExecution]);
    let ep = switched(Switching::Free);
    let with = run(
        &tasks,
        &config(
            &tasks,
            PlannerChoice::Symbolic { memory: true },
            ep.clone(),
            1,
        ),
        1,
    );
    let without = run(
        &tasks,
        &config(&tasks, PlannerChoice::Symbolic { memory: false }, ep, 1),
        1,
    );
    let len = |v: &[EpisodeRecord]| v.iter().map(|r| r.len).sum::<usize>();
    let dec = |v: &[EpisodeRecord]| {
        v.iter().map(|r| r.decisions_correct).sum::<usize>() as f64
            / v.iter().map(|r| r.decisions_total).sum::<usize>() as f64
    };
    assert!(
        len(&without) > len(&with),
        "the memory-less planner has to search again"
    );
    assert!(dec(&without) < dec(&with));
    assert_eq!(dec(&with), 1.0);
}

#[test]
fn poor_planners_score_lower_on_every_type() {
    let tasks = starter_tasks().unwrap();
    for switching in [Switching::Anchor, Switching::Free] {
        let ep = switched(switching);
        let gt = by_type(&run(
            &tasks,
            &config(&tasks, PlannerChoice::Gt, ep.clone(), 3),
            0,
        ));
        for poor in [PlannerChoice::Truncated, PlannerChoice::Random] {
            let p = by_type(&run(
                &tasks,
                &config(&tasks, poor.clone(), ep.clone(), 3),
                0,
            ));
            for (ty, r) in &p {
                assert!(
                    r.SR + 20.0 < gt[ty].SR,
                    "{poor:?} {switching:?} {ty}: {} vs {}",
                    r.SR,
                    gt[ty].SR
                );
                // Free-running success needs every transition; under anchors it is the released
                // `all_done`, decided by the last segment, which a poor planner can hit by chance.
                let cap = match switching {
                    Switching::Free => 1.0,
                    Switching::Anchor => gt[ty].success - 20.0,
                };
                assert!(
                    r.success < cap,
                    "{poor:?} {switching:?} {ty}: success {}",
                    r.success
                );
            }
        }
    }
}

#[test]
fn disturbances_separate_closed_loop_from_plan_once() {
    let tasks = starter_of(&[TaskType::RandomDisturbance]);
    let free = |protocol| mode(protocol, Switching::Free);
    let hpe = run(
        &tasks,
        &config(
            &tasks,
            PlannerChoice::Symbolic { memory: true },
            free(Protocol::Hpe),
            4,
        ),
        0,
    );
    let once = run(
        &tasks,
        &config(
            &tasks,
            PlannerChoice::Symbolic { memory: true },
            free(Protocol::Planner),
            4,
        ),
        0,
    );
    let succ = |v: &[EpisodeRecord]| v.iter().filter(|r| r.success).count();
    assert_eq!(succ(&hpe), hpe.len(), "HPE repairs displaced objects");
    assert!(succ(&once) < once.len(), "a fixed plan does not");
    for r in once.iter().filter(|r| !r.success) {
        assert_eq!(r.culprit, Some(Culprit::Disturbance), "{r:?}");
    }
}

#[test]
fn same_seed_same_results_serial_and_parallel() {
    let tasks = starter_tasks().unwrap();
    for (planner, switching) in [
        (PlannerChoice::Symbolic { memory: true }, Switching::Free),
        (PlannerChoice::Random, Switching::Free),
        (PlannerChoice::Symbolic { memory: true }, Switching::Anchor),
    ] {
        let ep = EpisodeConfig {
            executor_failure: 0.2,
            switching,
            ..EpisodeConfig::default()
        };
        let cfg = config(&tasks, planner, ep, 3);
        let a = run(&tasks, &cfg, 1);
        let b = run(&tasks, &cfg, 4);
        assert_eq!(a, b);
        let c = run(
            &tasks,
            &config(&tasks, cfg.planner.clone(), cfg.episode.clone(), 3),
            2,
        );
        assert_eq!(a, c);
    }
    // System 1's failures are the executor's: GT-plan cannot retry, so they cost the episode.
    let ep = EpisodeConfig {
        executor_failure: 0.2,
        ..mode(Protocol::GtPlan, Switching::Free)
    };
    let a = run(&tasks, &config(&tasks, PlannerChoice::Gt, ep, 3), 2);
    assert!(
        a.iter().any(|r| r.culprit == Some(Culprit::Executor)),
        "executor noise is attributed"
    );
    {}
}

fn journal_lines(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .filter(|l| serde_json::from_str::<Value>(l).is_ok_and(|v| v["type"] == "episode"))
        .count()
}

#[test]
fn an_interrupted_run_resumes_to_the_same_results() {
    let tasks = starter_tasks().unwrap();
    let cfg = config(
        &tasks,
        PlannerChoice::Symbolic { memory: true },
        EpisodeConfig::default(),
        4,
    );
    let jobs = cfg.jobs();
    let whole = run(&tasks, &cfg, 3);
    let dir = scratch("resume");
    let path = dir.join("j.jsonl");
    // First attempt: stops after 25 episodes, then dies in the middle of writing a line.
    let (j, done) = Journal::open(&path, &cfg.hash(), &cfg.to_json(), None).unwrap();
    assert!(done.is_empty());
    let opts = ExecOptions {
        threads: 3,
        stop_after: Some(25),
        ..ExecOptions::default()
    };
    let partial = execute(&tasks, &cfg, &jobs, &done, Some(&j), &Silent, &opts).unwrap();
    assert_eq!(partial.len(), 25);
    drop(j);
    {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"type\":\"episode\",\"task\":\"ideal_kit")
            .unwrap();
    }
    assert_eq!(journal_lines(&path), 25);
    // Second attempt: resumes.
    let (j, done) = Journal::open(&path, &cfg.hash(), &cfg.to_json(), None).unwrap();
    assert_eq!(done.len(), 25);
    let rest = execute(
        &tasks,
        &cfg,
        &jobs,
        &done,
        Some(&j),
        &Silent,
        &ExecOptions {
            threads: 2,
            ..ExecOptions::default()
        },
    )
    .unwrap();
    assert_eq!(rest, whole);
    assert_eq!(
        journal_lines(&path),
        jobs.len(),
        "nothing lost, nothing redone"
    );
    // A third run has nothing left to do.
    let (_, done) = Journal::open(&path, &cfg.hash(), &cfg.to_json(), None).unwrap();
    assert_eq!(done.len(), jobs.len());
    let r1 = Results::new(cfg.to_json(), &whole, 0);
    let r2 = Results::new(cfg.to_json(), &rest, 0);
    assert_eq!(
        serde_json::to_string(&r1).unwrap(),
        serde_json::to_string(&r2).unwrap()
    );
    // Another configuration is refused.
    let other = config(&tasks, PlannerChoice::Gt, EpisodeConfig::default(), 4);
    assert!(matches!(
        Journal::open(&path, &other.hash(), &other.to_json(), None),
        Err(JournalError::ConfigMismatch { .. })
    ));
}

#[test]
fn shards_merge_to_the_whole_run() {
    let tasks = starter_tasks().unwrap();
    let cfg = config(&tasks, PlannerChoice::Random, EpisodeConfig::default(), 3);
    let whole = run(&tasks, &cfg, 2);
    let dir = scratch("shards");
    let mut paths = Vec::new();
    for i in 0..3 {
        let shard = Shard { index: i, count: 3 };
        let p = dir.join(format!("s{i}.jsonl"));
        let (j, done) =
            Journal::open(&p, &cfg.hash(), &cfg.to_json(), Some(format!("{i}/3"))).unwrap();
        execute(
            &tasks,
            &cfg,
            &shard.select(cfg.jobs()),
            &done,
            Some(&j),
            &Silent,
            &ExecOptions::default(),
        )
        .unwrap();
        paths.push(p);
    }
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let m = merge(&refs).unwrap();
    assert!(m.missing.is_empty());
    assert_eq!(m.records, whole);
    // Two shards only: the rest is reported missing.
    let m = merge(&refs[..2]).unwrap();
    assert_eq!(m.missing.len(), whole.len() / 3);
    // A journal of another run cannot be mixed in.
    let other = config(&tasks, PlannerChoice::Gt, EpisodeConfig::default(), 3);
    let po = dir.join("other.jsonl");
    let _ = Journal::open(&po, &other.hash(), &other.to_json(), None).unwrap();
    assert!(merge(&[refs[0], po.as_path()]).is_err());
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    assert!(Shard::parse("3/3").is_err());
}

#[test]
fn broken_input_fails_its_episodes_and_the_run_goes_on() {
    let tasks = starter_tasks().unwrap();
    let mut cfg = config(&tasks, PlannerChoice::Gt, EpisodeConfig::default(), 2);
    cfg.tasks.push(TaskRef {
        id: "case9".into(),
        task_type: TaskType::Ideal,
        digest: "unloadable".into(),
    });
    let mut opts = ExecOptions::default();
    opts.load_errors.insert(
        "case9".into(),
        "Ideal/case9/goal.json:4: goal for 'x_1' names 'y_1', which the scene does not declare"
            .into(),
    );
    let recs = execute(
        &tasks,
        &cfg,
        &cfg.jobs(),
        &BTreeMap::new(),
        None,
        &Silent,
        &opts,
    )
    .unwrap();
    assert_eq!(recs.len(), 38);
    let bad: Vec<&EpisodeRecord> = recs.iter().filter(|r| r.key.task == "case9").collect();
    assert_eq!(bad.len(), 2);
    assert!(bad.iter().all(
        |r| r.culprit == Some(cerebra_bench::episode::Culprit::Input)
            && r.reason.as_deref().unwrap().contains("goal.json:4")
    ));
    let t = by_type(&recs);
    assert_eq!(t["Ideal"].failures.input, 2);
    assert_eq!(t["Memory_Exploration"].SR, 100.0);
}

// ---- The LLM planner end to end ----------------------------------------------------------------

/// An OpenAI-compatible server whose "model" is the symbolic planner reading the prompts: it parses
/// the `Task:` and `Observation (JSON):` lines, keeps one planner per instruction, and answers in the
/// requested JSON. Scripted faults are injected by request index.
fn oracle(tasks: Vec<Task>, faults: bool) -> MockServer {
    let by_instr: HashMap<String, Task> = tasks
        .into_iter()
        .map(|t| (t.spec.instruction.clone(), t))
        .collect();
    let state: Mutex<HashMap<String, SymbolicPlanner>> = Mutex::new(HashMap::new());
    MockServer::start(move |r| {
        if faults {
            match r.index % 29 {
                3 => return Reply::status(500),
                7 => return Reply::Drop,
                11 => return Reply::chat("I think you should open the drawer.", 5, 5),
                13 => return Reply::status(429),
                17 => return Reply::chat("{\"late\": true}", 1, 1).delayed(400),
                _ => {}
            }
        }
        let body = r.json();
        let msgs = body["messages"].as_array().cloned().unwrap_or_default();
        let sys = msgs.first().and_then(|m| m["content"].as_str()).unwrap_or("").to_string();
        let user = match &msgs.get(1).map(|m| m["content"].clone()).unwrap_or(Value::Null) {
            Value::String(s) => s.clone(),
            Value::Array(parts) => parts.iter().filter_map(|p| p["text"].as_str()).collect::<Vec<_>>().join("\n"),
            _ => String::new(),
        };
        let line = |prefix: &str| user.lines().find_map(|l| l.strip_prefix(prefix)).map(str::to_string);
        let reply = |v: Value| Reply::chat(&v.to_string(), (user.len() / 4) as u64, 20);
        if sys.contains("ROLE: qa") {
            return reply(json!({"answer": user.contains(" done")}));
        }
        if sys.contains("ROLE: update") {
            return reply(json!({"memory": ["noted"], "plan": []}));
        }
        let Some(task) = line("Task: ").and_then(|i| by_instr.get(&i).cloned()) else {
            return reply(json!({"error": "unknown task"}));
        };
        let obs_json: Value = line("Observation (JSON): ").and_then(|s| serde_json::from_str(&s).ok()).unwrap_or(Value::Null);
        let view = View {
            objects: serde_json::from_value::<BTreeMap<String, Loc>>(obs_json["objects"].clone()).unwrap_or_default(),
            open: serde_json::from_value(obs_json["open"].clone()).unwrap_or_default(),
            switches: serde_json::from_value(obs_json["switches"].clone()).unwrap_or_default(),
            held: obs_json["held"].as_str().map(str::to_string),
            poured: Default::default(),
        };
        let tick = obs_json["tick"].as_u64().unwrap_or(0) as usize;
        let last = line("Last subgoal: ");
        let obs = Observation {
            tick,
            view,
            last: last.as_ref().and_then(|l| {
                let (s, rest) = l.split_once(" -> ")?;
                Some(Feedback { skill: Skill::parse(s).ok()?, ok: rest.starts_with("done"), error: None })
            }),
            ..Observation::default()
        };
        let mut st = state.lock().unwrap();
        let key = task.spec.instruction.clone();
        let fresh = tick == 0 && obs.last.is_none();
        if fresh || !st.contains_key(&key) {
            let mut p = SymbolicPlanner::new(true);
            let _ = p.begin(&Brief {
                task_id: task.spec.id.clone(),
                instruction: key.clone(),
                goal: task.final_goal(),
                scene: task.info.clone(),
                cues: vec![],
                anchored: false,
            });
            st.insert(key.clone(), p);
        }
        let p = st.get_mut(&key).unwrap();
        if sys.contains("ROLE: planning") {
            let plan = p.plan(&obs).unwrap_or_default();
            return reply(json!({"plan": plan.iter().map(|d| json!({
                "step": d.note, "skill": d.subgoal.as_ref().map(ToString::to_string), "mode": d.mode})).collect::<Vec<_>>()}));
        }
        let d = p.next(&obs).unwrap_or_default();
        reply(json!({"mode": d.mode, "skill": d.subgoal.as_ref().map(ToString::to_string), "done": d.done, "step": d.note}))
    })
    .unwrap()
}

fn llm(url: &str) -> PlannerChoice {
    PlannerChoice::Llm(LlmConfig {
        base_url: url.into(),
        model: "oracle".into(),
        timeout_ms: 150,
        retries: 3,
        backoff_ms: 1,
        ..LlmConfig::default()
    })
}

#[test]
fn llm_planner_runs_end_to_end_with_faults() {
    let tasks = starter_of(&[TaskType::Ideal, TaskType::MemoryExploration]);
    let server = oracle(tasks.clone(), true);
    for protocol in [Protocol::Hpe, Protocol::Planner] {
        let ep = mode(protocol, Switching::Free);
        let cfg = config(&tasks, llm(&server.url()), ep, 1);
        let recs = run(&tasks, &cfg, 1);
        assert_eq!(recs.len(), tasks.len());
        let usage = recs
            .iter()
            .fold(cerebra_planners::Usage::default(), |mut u, r| {
                u.add(&r.usage);
                u
            });
        assert!(
            usage.retries > 0 && usage.requests > usage.retries,
            "{usage:?}"
        );
        assert!(usage.prompt_tokens > 0 && usage.completion_tokens > 0);
        assert!(usage.latency_ms > 0);
        let t = by_type(&recs);
        eprintln!(
            "llm {protocol:?}: SR Ideal {} MemExp {}, {} requests, {} retries, {} invalid, {} rejected, {}+{} tokens, {} ms",
            t["Ideal"].SR,
            t["Memory_Exploration"].SR,
            usage.requests,
            usage.retries,
            usage.invalid_answers,
            usage.rejected_answers,
            usage.prompt_tokens,
            usage.completion_tokens,
            usage.latency_ms
        );
        assert!(t["Ideal"].SR >= 60.0, "{protocol:?}: {:?}", t["Ideal"]);
        assert!(
            recs.iter()
                .all(|r| r.culprit != Some(cerebra_bench::episode::Culprit::Input)),
            "{recs:?}"
        );
        if protocol == Protocol::Hpe {
            assert!(
                usage.invalid_answers > 0,
                "malformed answers were met and repaired: {usage:?}"
            );
            assert!(
                recs.iter()
                    .filter(|r| r.key.task_type == TaskType::MemoryExploration)
                    .all(|r| r.explore_actions > 0)
            );
        }
    }
}

#[test]
fn llm_answers_that_never_validate_fail_the_episode_with_a_reason() {
    let tasks: Vec<Task> = starter_tasks().unwrap().into_iter().take(2).collect();
    let server = MockServer::start(|_| Reply::chat("no idea", 1, 1)).unwrap();
    let ep = switched(Switching::Free);
    let cfg = config(&tasks, llm(&server.url()), ep, 1);
    let recs = run(&tasks, &cfg, 1);
    for r in &recs {
        assert_eq!(r.credited, 0);
        assert_eq!(r.culprit, Some(cerebra_bench::episode::Culprit::Planner));
        assert!(
            r.reason.as_deref().unwrap().contains("invalid answer"),
            "{:?}",
            r.reason
        );
        assert_eq!(r.usage.rejected_answers as usize, 3 + r.qa_total);
    }
}

// ---- Task-type semantics beyond the starter suite ----------------------------------------------

fn drawer_task() -> Task {
    starter_tasks()
        .unwrap()
        .into_iter()
        .find(|t| t.spec.id == "ideal_kitchen_drawer_stove")
        .unwrap()
}

/// The symbolic planner (with memory), free-running, on one task.
fn symbolic_free(task: &Task) -> EpisodeRecord {
    one(
        task,
        PlannerChoice::Symbolic { memory: true },
        Switching::Free,
    )
}

fn one(task: &Task, planner: PlannerChoice, switching: Switching) -> EpisodeRecord {
    let tasks = vec![task.clone()];
    let ep = switched(switching);
    run(&tasks, &config(&tasks, planner, ep, 1), 1).remove(0)
}

#[test]
fn observation_mismatch_object_elsewhere() {
    // The instruction says the moka pot is on the table; the scene has it in the closed bottom drawer.
    let mut t = drawer_task();
    t.spec.task_type = TaskType::ObservationMismatching;
    t.spec.mismatch = Some(cerebra_world::Mismatch::ObjectElsewhere {
        object: "moka_pot_1".into(),
        region: "wooden_cabinet_1_bottom_region".into(),
    });
    let gt = one(&t, PlannerChoice::Gt, Switching::Free);
    assert!(
        gt.credited < gt.total,
        "the annotated plan cannot pick what it cannot see"
    );
    assert!(
        gt.reason.as_deref().unwrap().contains("moka_pot_1")
            && gt.reason.as_deref().unwrap().contains("not visible"),
        "{:?}",
        gt.reason
    );
    let sym = symbolic_free(&t);
    assert_eq!(sym.credited, sym.total, "{sym:?}");
    assert!(
        sym.explore_actions > 0,
        "the observing planner searched for it"
    );
}

#[test]
fn a_cue_removed_by_the_scene_needs_a_reopen() {
    // After step 1 (open the drawer) the scene closes it again: an AfterStep SetPart event.
    let mut t = drawer_task();
    t.spec.disturbances = vec![cerebra_world::Disturbance {
        when: cerebra_world::Trigger::AfterStep { step: 0 },
        event: cerebra_world::SceneEvent::SetPart {
            part: "wooden_cabinet_1_top_region".into(),
            open: false,
        },
    }];
    assert!(
        t.check()
            .iter()
            .any(|e| e.message.contains("canonical plan fails")),
        "the annotation no longer fits"
    );
    let gt = one(&t, PlannerChoice::Gt, Switching::Free);
    assert!(!gt.success);
    assert!(
        gt.reason
            .as_deref()
            .unwrap()
            .contains("inside a closed container"),
        "{:?}",
        gt.reason
    );
    let sym = symbolic_free(&t);
    assert!(sym.success, "{sym:?}");
}
