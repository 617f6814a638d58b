//! A learned System 1 over the wire, in MuJoCo: a scripted-controller demonstration recorded on
//! several starter tasks is served by the openpi and the REST replay servers (real
//! `openpi-client` / `json-numpy` in their own venvs) and replayed through each client; the
//! episode ends in the same state with the same predicates. And the observation the server
//! receives matches what openpi's LIBERO example sends for the same scene.
//!
//! Skipped, with the reason printed, where the replay servers' venvs cannot be built.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Duration;

use cerebra_bench::backend::{
    Backend, Flow, PhysicalAnchors, PhysicalBackend, PhysicalOptions, Subgoal, World, compose,
};
use cerebra_policies::replay::{ReplayServer, ServerKind};
use cerebra_policies::{
    ChunkConfig, Connection, LearnedConfig, LearnedPolicy, OpenpiClient, Policy, PolicyError,
    PolicyInput, PolicyOutput, RestClient, StepCommand, Transport,
};
use cerebra_world::{Predicate, Task};

use cerebra_testkit::Scratch;

fn home() -> PathBuf {
    cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf()
}

fn task(rel: &str) -> Task {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../suite/starter")
        .join(rel);
    cerebra_world::load_any(&dir).expect("starter task")
}

fn no_anchors() -> Arc<PhysicalAnchors> {
    Arc::new(PhysicalAnchors {
        seed: 0,
        states: Vec::new(),
        source: "none".into(),
        stopped: None,
        stopped_by_system1: false,
    })
}

/// A demonstration: `(instruction, actions)` per step.
type Demo = Vec<(String, Vec<[f64; 7]>)>;

/// Passes everything to the scripted controller and records the actions of every step.
struct Recorder {
    inner: Box<dyn Policy>,
    steps: Rc<RefCell<Demo>>,
}

impl Policy for Recorder {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn reset(&mut self, step: &StepCommand) -> Result<(), PolicyError> {
        self.steps
            .borrow_mut()
            .push((step.instruction.clone(), Vec::new()));
        self.inner.reset(step)
    }
    fn act(&mut self, input: &PolicyInput<'_>) -> Result<PolicyOutput, PolicyError> {
        let out = self.inner.act(input)?;
        if let Some(last) = self.steps.borrow_mut().last_mut() {
            last.1.extend(out.actions.iter().copied());
        }
        Ok(out)
    }
}

/// Every predicate of the task's steps and final goal, read without touching the monitors.
fn predicates(task: &Task, w: &mut dyn World) -> Vec<(String, bool)> {
    let mut ps: Vec<Predicate> = task
        .spec
        .steps
        .iter()
        .flat_map(|s| s.goals.iter().map(|g| g.pred.clone()))
        .collect();
    ps.extend(task.final_goal());
    ps.into_iter()
        .filter(|p| !matches!(p, Predicate::Pick(_) | Predicate::Pour(..)))
        .map(|p| {
            let v = w.peek(&p);
            (p.to_string(), v)
        })
        .collect()
}

struct Run {
    predicates: Vec<(String, bool)>,
    flat: Vec<f64>,
    ticks: usize,
}

const SEED: u64 = 3;
/// Control steps of a recorded demonstration at most (the test's cost on two shared cores).
const DEMO_STEPS: usize = 300;

/// The scripted GT run from the seeded reset: the demonstration (one entry per step) and where
/// it ended.
fn scripted(task: &Task) -> (Demo, Run) {
    let home = home();
    let steps = Rc::new(RefCell::new(Vec::new()));
    let policy = Box::new(Recorder {
        inner: PhysicalBackend::scripted(task),
        steps: steps.clone(),
    });
    let scene = compose(task, &home).expect("scene");
    let mut b = PhysicalBackend::new(
        task,
        scene,
        no_anchors(),
        policy,
        PhysicalOptions::default(),
    );
    b.start(SEED).expect("start");
    let mut ticks = 0;
    for step in &task.spec.steps {
        if ticks >= DEMO_STEPS {
            break;
        }
        let sub = Subgoal {
            skill: Some(step.skill.clone()),
            instruction: step.instruction.clone(),
        };
        // A step the controller fails is part of the demonstration too: its actions are replayed
        // all the same.
        let o = b.execute(&sub, DEMO_STEPS - ticks, &mut |_, _| Flow::Continue);
        if let Some(f) = &o.failure {
            eprintln!(
                "{}: the scripted run failed {}: {}",
                task.spec.id, step.skill, f.reason
            );
        }
        ticks += steps.borrow().last().map_or(0, |s| s.1.len());
    }
    let run = Run {
        predicates: predicates(task, &mut b),
        flat: b.snapshot().expect("state").flat,
        ticks,
    };
    let demo = steps.borrow().clone();
    (demo, run)
}

fn write_demo(demo: &[(String, Vec<[f64; 7]>)], path: &Path) {
    let steps: Vec<serde_json::Value> = demo
        .iter()
        .map(|(i, a)| serde_json::json!({"instruction": i, "actions": a}))
        .collect();
    std::fs::write(path, serde_json::json!({ "steps": steps }).to_string()).expect("demo file");
}

fn client(kind: ServerKind, url: &str) -> Box<dyn Transport> {
    let t = Duration::from_secs(30);
    match kind {
        ServerKind::Openpi => Box::new(OpenpiClient::new(url, t, None).expect("url")),
        ServerKind::Rest => Box::new(RestClient::new(url, t).expect("url")),
    }
}

fn learned(kind: ServerKind, camera_size: usize) -> LearnedConfig {
    let mut c = match kind {
        ServerKind::Openpi => LearnedConfig::openpi(),
        ServerKind::Rest => LearnedConfig::openvla(),
    };
    // The demonstration starts right after the reset's settle steps; its gripper values are the
    // env's own.
    c.chunk = ChunkConfig {
        settle_steps: 0,
        ..ChunkConfig::default()
    };
    c.gripper = cerebra_policies::GripperMode::Raw;
    c.camera_size = camera_size;
    c
}

/// Replays the demonstration through a client: the same steps, each for as many control steps
/// as the scripted run took.
fn replay(task: &Task, demo: &[(String, Vec<[f64; 7]>)], kind: ServerKind, url: &str) -> Run {
    let home = home();
    let policy = Box::new(LearnedPolicy::new(
        client(kind, url),
        learned(kind, 64),
        Connection::default(),
    ));
    let scene = compose(task, &home).expect("scene");
    let mut b = PhysicalBackend::new(
        task,
        scene,
        no_anchors(),
        policy,
        PhysicalOptions::default(),
    );
    b.start(SEED).expect("start");
    let mut ticks = 0;
    for (instruction, actions) in demo {
        if actions.is_empty() {
            continue;
        }
        let sub = Subgoal {
            skill: None,
            instruction: instruction.clone(),
        };
        let o = b.execute(&sub, actions.len(), &mut |_, _| Flow::Continue);
        assert_eq!(o.ticks, actions.len(), "{:?}", o.failure);
        let f = o.failure.expect("a learned policy never says done");
        assert!(f.reason.starts_with("not finished within"), "{}", f.reason);
        ticks += o.ticks;
    }
    assert!(b.policy().fault().is_none(), "{:?}", b.policy().fault());
    let queries = b.policy().latencies_ms().len();
    assert!(queries > 0);
    Run {
        predicates: predicates(task, &mut b),
        flat: b.snapshot().expect("state").flat,
        ticks,
    }
}

#[test]
fn scripted_demonstrations_replayed_over_both_protocols_end_in_the_same_predicates() {
    let tasks = [
        "Ideal/ideal_kitchen_bowl_microwave",
        "Ideal/ideal_living_pack_basket",
        "Memory_Exploration/exp_find_cream_cheese",
    ];
    let dir = Scratch::new(&format!("cerebra-wire-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut completed = 0;
    for rel in tasks {
        let t = task(rel);
        let t0 = std::time::Instant::now();
        let (demo, original) = scripted(&t);
        eprintln!(
            "{rel}: scripted run of {} control steps in {:.1} s",
            original.ticks,
            t0.elapsed().as_secs_f64()
        );
        completed += original.predicates.iter().filter(|(_, v)| *v).count();
        let path = dir.join(format!("{}.json", t.spec.id));
        write_demo(&demo, &path);
        for (kind, args) in [
            (
                ServerKind::Openpi,
                &["--horizon", "10", "--replan-steps", "5"][..],
            ),
            (
                ServerKind::Rest,
                &["--horizon", "1", "--replan-steps", "1"][..],
            ),
        ] {
            let server = match ReplayServer::start(kind, &path, args) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("skipping: {e}");
                    return;
                }
            };
            let t0 = std::time::Instant::now();
            let r = replay(&t, &demo, kind, &server.url());
            let secs = t0.elapsed().as_secs_f64();
            assert_eq!(r.ticks, original.ticks, "{rel} {kind:?}");
            assert_eq!(r.predicates, original.predicates, "{rel} {kind:?}");
            assert_eq!(
                r.flat, original.flat,
                "{rel} {kind:?}: the state, bit for bit"
            );
            eprintln!(
                "{rel} over {kind:?}: {} control steps in {secs:.1} s, {} of {} predicates true, \
                 same final state",
                r.ticks,
                r.predicates.iter().filter(|(_, v)| *v).count(),
                r.predicates.len()
            );
        }
    }
    assert!(completed > 0, "the demonstrations complete something");
}

/// Passes everything to the learned policy and keeps the observation of its first query.
struct Capture {
    inner: LearnedPolicy,
    queried: Rc<RefCell<Option<(cerebra_env::GymObservation, String)>>>,
    prompt: String,
}

impl Policy for Capture {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn begin_episode(&mut self) {
        self.inner.begin_episode();
    }
    fn reset(&mut self, step: &StepCommand) -> Result<(), PolicyError> {
        self.prompt = step.instruction.clone();
        self.inner.reset(step)
    }
    fn act(&mut self, input: &PolicyInput<'_>) -> Result<PolicyOutput, PolicyError> {
        let before = self.inner.latencies_ms().len();
        let out = self.inner.act(input)?;
        if before == 0 && self.inner.latencies_ms().len() == 1 {
            *self.queried.borrow_mut() = Some((input.obs.clone(), self.prompt.clone()));
        }
        Ok(out)
    }
    fn fault(&self) -> Option<String> {
        self.inner.fault()
    }
    fn latencies_ms(&self) -> Vec<f64> {
        self.inner.latencies_ms()
    }
    fn cameras(&self) -> (Vec<String>, usize) {
        self.inner.cameras()
    }
}

/// A `.npy` file (format 1.0) of a uint8 `h × w × 3` image.
fn write_npy(path: &Path, h: usize, w: usize, rgb: &[u8]) {
    let mut header =
        format!("{{'descr': '|u1', 'fortran_order': False, 'shape': ({h}, {w}, 3), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(rgb);
    std::fs::write(path, out).expect("npy");
}

#[test]
fn the_server_receives_what_openpis_libero_example_sends() {
    let t = task("Ideal/ideal_kitchen_bowl_microwave");
    let dir = Scratch::new(&format!("cerebra-wire-obs-{}", std::process::id()));
    let (raw, dump) = (dir.join("raw"), dir.join("dump"));
    std::fs::create_dir_all(&raw).expect("dir");
    let demo = dir.join("demo.json");
    write_demo(
        &[(String::new(), vec![[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]])],
        &demo,
    );
    let dump_arg = dump.display().to_string();
    let server = match ReplayServer::start(ServerKind::Openpi, &demo, &["--dump", &dump_arg]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("skipping: {e}");
            return;
        }
    };
    let queried = Rc::new(RefCell::new(None));
    // The defaults: openpi's LIBERO mapping and timing, frames rendered at 256 as LIBERO does.
    let policy = Box::new(Capture {
        inner: LearnedPolicy::new(
            client(ServerKind::Openpi, &server.url()),
            LearnedConfig::openpi(),
            Connection::default(),
        ),
        queried: queried.clone(),
        prompt: String::new(),
    });
    let scene = compose(&t, &home()).expect("scene");
    let mut b = PhysicalBackend::new(&t, scene, no_anchors(), policy, PhysicalOptions::default());
    b.start(SEED).expect("start");
    let sub = Subgoal {
        skill: None,
        instruction: t.spec.steps[0].instruction.clone(),
    };
    // Ten settle steps (no-ops), then the first query.
    let o = b.execute(&sub, 11, &mut |_, _| Flow::Continue);
    assert_eq!(o.ticks, 11);
    assert_eq!(
        b.policy().latencies_ms().len(),
        1,
        "one query after ten settle steps"
    );
    let (obs, prompt) = queried.borrow().clone().expect("the queried observation");
    for cam in ["agentview_image", "robot0_eye_in_hand_image"] {
        let img = &obs.images[cam];
        assert_eq!((img.width, img.height), (256, 256));
        write_npy(
            &raw.join(format!("{cam}.npy")),
            img.height,
            img.width,
            &img.rgb,
        );
    }
    let v = &obs.vectors;
    let vectors = serde_json::json!({
        "robot0_eef_pos": v["robot0_eef_pos"],
        "robot0_eef_quat": v["robot0_eef_quat"],
        "robot0_gripper_qpos": v["robot0_gripper_qpos"],
        "prompt": prompt,
    });
    std::fs::write(raw.join("vectors.json"), vectors.to_string()).expect("vectors");
    let py = cerebra_policies::replay::venv_python(ServerKind::Openpi).expect("venv");
    let out = std::process::Command::new(py)
        .arg(cerebra_policies::replay::tools_dir().join("check_obs.py"))
        .arg(&raw)
        .arg(&dump)
        .output()
        .expect("check_obs.py");
    let report = String::from_utf8_lossy(&out.stdout);
    eprintln!("{report}");
    assert!(
        out.status.success(),
        "{report}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_str(&report).expect("json report");
    assert_eq!(
        r["received"]["observation/image"]["shape"],
        serde_json::json!([224, 224, 3])
    );
    assert_eq!(r["received"]["observation/image"]["dtype"], "|u1");
    assert_eq!(
        r["received"]["observation/state"]["shape"],
        serde_json::json!([8])
    );
    assert_eq!(r["received"]["observation/state"]["dtype"], "<f8");
    drop(server);
}

/// A run of `trials` GT-plan episodes (closed loop, short segments) of one task with the openpi
/// client against `url`, journalled in `journal`; returns the records and how many the journal
/// already held.
fn journalled_run(
    task: &Task,
    url: &str,
    journal: &Path,
    trials: u32,
) -> (Vec<cerebra_bench::episode::EpisodeRecord>, usize) {
    use cerebra_bench::episode::{EpisodeConfig, ObservationMode, Protocol, Switching};
    use cerebra_bench::run::{ExecOptions, PhysicalRun, PlannerChoice, RunConfig, Silent, TaskRef};
    let mut learned = LearnedConfig::openpi();
    learned.camera_size = 64;
    let cfg = RunConfig {
        backend: "physical".into(),
        planner: PlannerChoice::Gt,
        episode: EpisodeConfig {
            protocol: Protocol::GtPlan,
            switching: Switching::Free,
            segment_ticks: 15,
            observation: ObservationMode::Symbolic,
            ..EpisodeConfig::default()
        },
        trials,
        seed: 7,
        tasks: vec![TaskRef::of(task)],
        version: "test".into(),
        policy: Some("openpi".into()),
        policy_config: Some(learned),
    };
    let (j, done) =
        cerebra_bench::journal::Journal::open(journal, &cfg.hash(), &cfg.to_json(), None)
            .expect("journal");
    let mut anchors = std::collections::BTreeMap::new();
    anchors.insert(task.spec.key(), no_anchors());
    let opts = ExecOptions {
        threads: 1,
        physical: Some(PhysicalRun {
            home: home(),
            anchors,
            servers: vec![url.to_string()],
            connection: Connection {
                timeout: Duration::from_secs(10),
                retries: 2,
                backoff_ms: 20,
                per_episode: true,
            },
            ..PhysicalRun::default()
        }),
        ..ExecOptions::default()
    };
    let tasks = std::slice::from_ref(task);
    let recs =
        cerebra_bench::run::execute(tasks, &cfg, &cfg.jobs(), &done, Some(&j), &Silent, &opts)
            .expect("run");
    (recs, done.len())
}

#[test]
fn a_server_dying_mid_run_interrupts_episodes_and_a_rerun_completes_them() {
    use cerebra_bench::episode::Culprit;
    let t = task("Ideal/ideal_living_pack_basket");
    let dir = Scratch::new(&format!("cerebra-wire-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let demo = dir.join("demo.json");
    write_demo(
        &[(
            String::new(),
            vec![[0.0, 0.0, 0.1, 0.0, 0.0, 0.0, -1.0]; 400],
        )],
        &demo,
    );
    let journal = dir.join("journal.jsonl");
    // Each episode: 10 settle steps, then 6 steps × 15 control steps in 5-action chunks = 18
    // queries. The server dies on its 25th query, in the middle of the second episode.
    let py = match cerebra_policies::replay::venv_python(ServerKind::Openpi) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("skipping: {e}");
            return;
        }
    };
    let port = cerebra_policies::replay::free_port().expect("port");
    let args = ["--ignore-prompt", "--exit-after", "25"];
    let mut server =
        ReplayServer::start_on(ServerKind::Openpi, &py, &demo, port, &args).expect("server");
    let url = server.url();
    let (first, before) = journalled_run(&t, &url, &journal, 3);
    assert_eq!(before, 0);
    assert_eq!(first.len(), 3, "the run finishes");
    assert_eq!(server.exited(), Some(Some(9)), "the server died");
    assert_ne!(
        first[0].culprit,
        Some(Culprit::Infrastructure),
        "{:?}",
        first[0].reason
    );
    assert!(!first[0].policy_latency_ms.is_empty());
    for r in &first[1..] {
        assert_eq!(r.culprit, Some(Culprit::Infrastructure), "{r:?}");
        let why = r.reason.as_deref().unwrap_or("");
        assert!(
            why.starts_with("interrupted: policy server ws://127.0.0.1:"),
            "{why}"
        );
    }
    eprintln!("interrupted: {}", first[1].reason.as_deref().unwrap_or(""));
    eprintln!("interrupted: {}", first[2].reason.as_deref().unwrap_or(""));
    let results = cerebra_bench::report::Results::new(serde_json::Value::Null, &first, 0);
    assert_eq!(
        (
            results.interrupted,
            results.missing,
            results.overall.episodes
        ),
        (2, 2, 1)
    );
    assert!(results.policy_latency.is_some_and(|l| l.queries >= 18));

    // The server comes back; the rerun keeps the finished episode and runs the other two.
    let _server =
        ReplayServer::start_on(ServerKind::Openpi, &py, &demo, port, &["--ignore-prompt"])
            .expect("server again");
    let (second, kept) = journalled_run(&t, &url, &journal, 3);
    assert_eq!(kept, 1, "only the finished episode counts as done");
    assert_eq!(
        second[0], first[0],
        "the journalled episode is kept as it was"
    );
    for r in &second {
        assert_ne!(r.culprit, Some(Culprit::Infrastructure), "{:?}", r.reason);
    }
    // Same seed and same served actions: the rerun episodes equal the first (uninterrupted) one
    // in everything but their key.
    assert_eq!(second[1].credited, second[0].credited);
    let all = cerebra_bench::journal::read(&journal)
        .expect("read")
        .episodes;
    assert_eq!(all.len(), 3);
    assert!(
        all.values()
            .all(|r| r.culprit != Some(Culprit::Infrastructure))
    );
}
