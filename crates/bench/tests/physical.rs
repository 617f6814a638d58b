//! The physical backend end to end: a starter task in MuJoCo under the GT plan in paper mode
//! (anchor switching, 150-step segments), with its rollout record checked line by line, and the
//! same seed giving the same episode.

use std::path::PathBuf;
use std::sync::Arc;

use cerebra_bench::backend::{PhysicalBackend, PhysicalOptions, anchors_for, compose};
use cerebra_bench::episode::{
    Culprit, EpisodeConfig, EpisodeKey, EpisodeRecord, ObservationMode, Protocol, Switching,
    run_episode_on,
};
use cerebra_bench::rollout::Rollout;
use cerebra_planners::GtPlanner;
use cerebra_world::Task;
use serde_json::Value;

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

fn episode(task: &Task, rollout: Option<Rollout>) -> EpisodeRecord {
    let home = home();
    let anchors = Arc::new(anchors_for(task, &home).expect("anchors"));
    assert!(!anchors.states.is_empty(), "{:?}", anchors.stopped);
    let scene = compose(task, &home).expect("scene");
    let mut b = PhysicalBackend::new(
        task,
        scene,
        anchors,
        PhysicalBackend::scripted(task),
        PhysicalOptions {
            start_at_anchor: true,
            ..PhysicalOptions::default()
        },
    );
    b.set_rollout(rollout);
    let cfg = EpisodeConfig {
        protocol: Protocol::GtPlan,
        switching: Switching::Anchor,
        segment_ticks: 150,
        observation: ObservationMode::Symbolic,
        ..EpisodeConfig::default()
    };
    let key = EpisodeKey {
        task: task.spec.id.clone(),
        task_type: task.spec.task_type,
        trial: 0,
        seed: 7,
    };
    let mut planner = GtPlanner::new(cerebra_bench::episode::gt_steps(task));
    let r = run_episode_on(&mut b, task, &mut planner, &cfg, key);
    b.finish_rollout().expect("rollout written");
    r
}

#[test]
fn gt_plan_in_paper_mode_runs_in_physics_and_writes_its_rollout() {
    let t = task("Ideal/ideal_kitchen_bowl_microwave");
    let dir = Scratch::new(&format!("cerebra-physical-it-{}", std::process::id()));
    let rollout = Rollout::create(&dir, "trial0", &t, 0, 7, false).expect("rollout");
    let r = episode(&t, Some(rollout));

    // Physics ran, the monitor read the simulator, and the record is consistent.
    assert!(r.ticks > 10, "{r:?}");
    assert_eq!(r.total, 6, "{r:?}");
    assert!(r.credited + r.forced <= r.total, "{r:?}");
    assert!(r.credited >= 1, "the first pick should be credited: {r:?}");
    match r.culprit {
        None => assert!(r.success),
        // GT-plan has no planner to blame: a failure is System 1's, or the task's when an anchor
        // is missing because the scripted GT run did not reach the step.
        Some(c) => assert!(
            matches!(c, Culprit::Executor | Culprit::Input),
            "{c:?}: {:?}",
            r.reason
        ),
    }

    // The rollout record: a header, one line per control step with the fields asked for, and the
    // predicates that changed.
    let text = std::fs::read_to_string(dir.join("trial0.jsonl")).expect("jsonl");
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("json line"))
        .collect();
    assert_eq!(lines[0]["type"], "header");
    assert_eq!(lines[0]["schema"], "cerebra.rollout/1");
    let steps: Vec<&Value> = lines.iter().filter(|l| l["type"] == "step").collect();
    assert_eq!(steps.len(), r.ticks, "one line per control step");
    for s in &steps {
        assert_eq!(s["action"].as_array().map(Vec::len), Some(7));
        assert_eq!(s["eef_pos"].as_array().map(Vec::len), Some(3));
        assert_eq!(s["eef_quat_xyzw"].as_array().map(Vec::len), Some(4));
        assert_eq!(s["gripper_qpos"].as_array().map(Vec::len), Some(2));
        assert!(s["subgoal"].as_str().is_some_and(|g| !g.is_empty()));
    }
    assert!(
        steps
            .iter()
            .any(|s| s["changed"].get("(pick white_bowl_1)") == Some(&Value::Bool(true))),
        "the pick shows up among the changed predicates"
    );
    assert!(
        lines
            .iter()
            .any(|l| l["type"] == "event" && l["event"] == "restore"),
        "segment 2 starts from its anchor"
    );
    drop(dir);

    // Same seed, same episode.
    let again = episode(&t, None);
    assert_eq!(again, r);
}

/// Runs one closed-loop HPE episode of `task` with the LLM planner against a local server that
/// answers `pick(white_bowl_1)` first and "done" afterwards; returns every request body.
fn llm_requests(task: &Task, observation: ObservationMode) -> Vec<Value> {
    llm_requests_with_qa(task, observation, 0)
}

/// Like [`llm_requests`], asking `qa` VideoQA questions at the end.
fn llm_requests_with_qa(task: &Task, observation: ObservationMode, qa: usize) -> Vec<Value> {
    use cerebra_planners::llm::{LlmConfig, LlmPlanner};
    use cerebra_planners::mock_server::{MockServer, Reply};
    let server = MockServer::start(|r| {
        let answer = if r.index == 0 {
            r#"{"mode": "execute", "skill": "pick(white_bowl_1)", "done": false}"#
        } else {
            r#"{"mode": "execute", "skill": null, "done": true, "answer": false, "memory": [], "plan": []}"#
        };
        Reply::chat(answer, 10, 10)
    })
    .expect("server");
    let home = home();
    let anchors = Arc::new(anchors_for(task, &home).expect("anchors"));
    let scene = compose(task, &home).expect("scene");
    let mut b = PhysicalBackend::new(
        task,
        scene,
        anchors,
        PhysicalBackend::scripted(task),
        PhysicalOptions::default(),
    );
    let mut planner = LlmPlanner::new(LlmConfig {
        base_url: server.url(),
        model: "test".into(),
        vision: observation.images(),
        ..LlmConfig::default()
    })
    .expect("planner");
    let cfg = EpisodeConfig {
        protocol: Protocol::Hpe,
        switching: Switching::Free,
        segment_ticks: 150,
        observation,
        qa_questions: qa,
        ..EpisodeConfig::default()
    };
    let key = EpisodeKey {
        task: task.spec.id.clone(),
        task_type: task.spec.task_type,
        trial: 0,
        seed: 3,
    };
    let r = run_episode_on(&mut b, task, &mut planner, &cfg, key);
    assert!(r.ticks >= 1, "{r:?}");
    server.log().iter().map(|q| q.json()).collect()
}

fn has_image(v: &Value) -> bool {
    v.to_string().contains("data:image/png;base64,")
}

#[test]
fn the_llm_planner_sees_rendered_frames_and_blind_withholds_them() {
    let t = task("Ideal/ideal_kitchen_bowl_microwave");
    let seen = llm_requests(&t, ObservationMode::Images);
    assert!(!seen.is_empty());
    assert!(seen.iter().any(has_image), "frames reach the planner");
    let blind = llm_requests(&t, ObservationMode::Blind);
    assert!(!blind.is_empty());
    assert!(!blind.iter().any(has_image), "--blind withholds them");
}

#[test]
fn videoqa_questions_are_asked_over_the_frames_the_planner_saw() {
    let t = task("Ideal/ideal_kitchen_bowl_microwave");
    let is_qa = |v: &Value| v.to_string().contains("Question:");
    let images = llm_requests_with_qa(&t, ObservationMode::Images, 2);
    let qa: Vec<&Value> = images.iter().filter(|v| is_qa(v)).collect();
    assert!(!qa.is_empty(), "the questions reach the planner");
    for q in &qa {
        let n = q.to_string().matches("data:image/png;base64,").count();
        assert!((1..=8).contains(&n), "{n} frames attached");
        assert!(
            q.to_string()
                .contains("attached camera frames show the episode")
        );
    }
    let blind = llm_requests_with_qa(&t, ObservationMode::Blind, 2);
    let qa: Vec<&Value> = blind.iter().filter(|v| is_qa(v)).collect();
    assert!(!qa.is_empty());
    assert!(
        !qa.iter().any(|v| has_image(v)),
        "blind questions carry no frames"
    );
}
