//! The OpenAI-compatible client and planner against the local test server: real HTTP/1.1 and
//! chat-completions JSON, with malformed answers, error statuses, slow answers and dropped
//! connections.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use cerebra_planners::llm::{ChatClient, LlmConfig, LlmPlanner, Secret};
use cerebra_planners::mock_server::{MockServer, Reply, chat_body};
use cerebra_planners::{Brief, Mode, Observation, Planner, PlannerError};
use cerebra_world::{Predicate, Scene, SceneInfo, View, WorldState};
use serde_json::json;

use cerebra_testkit::Scratch;

fn cfg(url: &str) -> LlmConfig {
    LlmConfig {
        base_url: url.to_string(),
        model: "test-model".into(),
        timeout_ms: 2_000,
        retries: 2,
        backoff_ms: 5,
        ..LlmConfig::default()
    }
}

fn msgs() -> Vec<serde_json::Value> {
    vec![json!({"role": "user", "content": "hi"})]
}

/// A server that answers request `i` with `script(i)`.
fn scripted(script: impl Fn(usize) -> Reply + Send + Sync + 'static) -> MockServer {
    MockServer::start(move |r| script(r.index)).unwrap()
}

#[test]
fn answers_and_counts_tokens() {
    let s = scripted(|_| Reply::chat("{\"answer\": true}", 11, 3));
    let mut c = ChatClient::new(cfg(&s.url())).unwrap();
    let a = c.complete(&msgs()).unwrap();
    assert_eq!(a.content, "{\"answer\": true}");
    assert_eq!(
        (
            c.usage.requests,
            c.usage.prompt_tokens,
            c.usage.completion_tokens
        ),
        (1, 11, 3)
    );
    let req = &s.log()[0];
    assert_eq!(req.method, "POST");
    assert_eq!(req.path, "/v1/chat/completions");
    let body = req.json();
    assert_eq!(body["model"], "test-model");
    assert_eq!(body["temperature"], 0.0);
    assert_eq!(body["response_format"]["type"], "json_object");
    assert_eq!(body["messages"][0]["content"], "hi");
}

#[test]
fn retries_500_429_drops_and_truncation() {
    let s = scripted(|i| match i {
        0 => Reply::status(500),
        1 => Reply::status(429),
        2 => Reply::Drop,
        3 => Reply::Truncated {
            body: chat_body("x", 1, 1),
        },
        _ => Reply::chat("ok", 1, 1),
    });
    let mut c = ChatClient::new(LlmConfig {
        retries: 5,
        ..cfg(&s.url())
    })
    .unwrap();
    assert_eq!(c.complete(&msgs()).unwrap().content, "ok");
    assert_eq!(c.usage.retries, 4);
    assert_eq!(s.requests(), 5);
}

#[test]
fn gives_up_after_the_retries_with_the_last_error() {
    let s = scripted(|_| Reply::status(503));
    let mut c = ChatClient::new(cfg(&s.url())).unwrap();
    let e = c.complete(&msgs()).unwrap_err();
    assert!(matches!(e, PlannerError::Status { status: 503, .. }), "{e}");
    assert_eq!(s.requests(), 3, "one try and two retries");
    let s = scripted(|_| Reply::status(400));
    let mut c = ChatClient::new(cfg(&s.url())).unwrap();
    assert!(matches!(
        c.complete(&msgs()),
        Err(PlannerError::Status { status: 400, .. })
    ));
    assert_eq!(s.requests(), 1, "client errors are not retried");
}

#[test]
fn slow_answers_time_out() {
    let s = scripted(|i| {
        if i == 0 {
            Reply::chat("late", 1, 1).delayed(800)
        } else {
            Reply::chat("fast", 1, 1)
        }
    });
    let mut c = ChatClient::new(LlmConfig {
        timeout_ms: 200,
        ..cfg(&s.url())
    })
    .unwrap();
    assert_eq!(c.complete(&msgs()).unwrap().content, "fast");
    assert_eq!(c.usage.retries, 1);
    let s = scripted(|_| Reply::chat("late", 1, 1).delayed(600));
    let mut c = ChatClient::new(LlmConfig {
        timeout_ms: 150,
        retries: 1,
        ..cfg(&s.url())
    })
    .unwrap();
    assert_eq!(c.complete(&msgs()).unwrap_err(), PlannerError::Timeout(150));
}

#[test]
fn chunked_bodies_and_unreachable_servers() {
    let s = MockServer::start(|_| Reply::Chunked {
        body: chat_body("chunky", 2, 2),
        chunk: 7,
    })
    .unwrap();
    let mut c = ChatClient::new(cfg(&s.url())).unwrap();
    assert_eq!(c.complete(&msgs()).unwrap().content, "chunky");
    let url = s.url();
    drop(s);
    let mut c = ChatClient::new(LlmConfig {
        retries: 1,
        ..cfg(&url)
    })
    .unwrap();
    assert!(matches!(
        c.complete(&msgs()),
        Err(PlannerError::Transport(_)) | Err(PlannerError::Timeout(_))
    ));
    let https = ChatClient::new(cfg("https://api.example/v1"));
    if cerebra_planners::llm::http::HTTPS_SUPPORTED {
        assert!(https.is_ok(), "{:?}", https.err());
    } else {
        assert!(
            matches!(&https, Err(PlannerError::Config(m)) if m.contains("https") && m.contains("`https` feature")),
            "{:?}",
            https.err()
        );
    }
}

#[test]
fn cache_replays_without_the_server_and_never_stores_the_key() {
    let dir = Scratch::new(&format!("cerebra-llm-cache-{}", std::process::id()));
    let s = scripted(|_| Reply::chat("{\"answer\": false}", 5, 1));
    let conf = LlmConfig {
        cache_dir: Some(dir.to_path_buf()),
        api_key: Secret(Some("sk-very-secret".into())),
        ..cfg(&s.url())
    };
    let mut c = ChatClient::new(conf.clone()).unwrap();
    c.complete(&msgs()).unwrap();
    assert_eq!(
        s.log()[0].header("authorization"),
        Some("Bearer sk-very-secret")
    );
    let url = s.url();
    drop(s);
    let mut c2 = ChatClient::new(LlmConfig {
        base_url: url,
        ..conf.clone()
    })
    .unwrap();
    assert_eq!(c2.complete(&msgs()).unwrap().content, "{\"answer\": false}");
    assert_eq!((c2.usage.requests, c2.usage.cache_hits), (0, 1));
    for f in std::fs::read_dir(&dir).unwrap() {
        let text = std::fs::read_to_string(f.unwrap().path()).unwrap();
        assert!(!text.contains("sk-very-secret"));
    }
    assert!(!format!("{conf:?}").contains("sk-very-secret"));
    assert!(
        !serde_json::to_string(&conf)
            .unwrap()
            .contains("sk-very-secret")
    );
}

const SCENE: &str = "(define (problem LIBERO_Kitchen_Tabletop_Manipulation)
  (:regions (a_region (:target kitchen_table)) (top_region (:target wooden_cabinet_1)))
  (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet)
  (:objects ketchup_1 - ketchup plate_1 - plate)
  (:init (On plate_1 kitchen_table_a_region) (In ketchup_1 wooden_cabinet_1_top_region)))";

fn brief() -> (Brief, Observation) {
    let scene = Scene::parse(SCENE).unwrap();
    let info = Arc::new(SceneInfo::new(&scene));
    let state = WorldState::from_scene(&scene, &info).unwrap();
    let view = View::of(&info, &state);
    (
        Brief {
            task_id: "t".into(),
            instruction: "put the ketchup on the plate".into(),
            goal: vec![Predicate::On("ketchup_1".into(), "plate_1".into())],
            scene: info,
            cues: vec![],
            anchored: false,
        },
        Observation {
            view,
            ..Observation::default()
        },
    )
}

#[test]
fn malformed_answers_are_repaired_or_rejected_with_a_reason() {
    let n = Arc::new(AtomicUsize::new(0));
    let n2 = n.clone();
    let s = MockServer::start(move |r| {
        n2.fetch_add(1, Ordering::SeqCst);
        let body = r.json();
        let last = body["messages"].as_array().unwrap().last().unwrap()["content"].as_str().unwrap_or("").to_string();
        if last.contains("rejected") {
            Reply::chat("```json\n{\"mode\": \"explore\", \"skill\": \"open(wooden_cabinet_1_top_region)\", \"done\": false}\n```", 9, 9)
        } else {
            Reply::chat("Sure! I would open the drawer.", 9, 9)
        }
    })
    .unwrap();
    let (b, o) = brief();
    let mut p = LlmPlanner::new(cfg(&s.url())).unwrap();
    p.begin(&b).unwrap();
    let d = p.next(&o).unwrap();
    assert_eq!(
        d.subgoal.unwrap().to_string(),
        "open(wooden_cabinet_1_top_region)"
    );
    assert_eq!(d.mode, Mode::Explore);
    let u = p.usage();
    assert_eq!(
        (u.requests, u.invalid_answers, u.rejected_answers),
        (2, 1, 0)
    );
    let sys = s.log()[0].json()["messages"][0]["content"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        sys.contains("ROLE: goal") && sys.contains("place_in(object, target)"),
        "{sys}"
    );

    // An answer naming something not in the scene is rejected after one repair.
    let s = scripted(|_| {
        Reply::chat(
            "{\"mode\": \"execute\", \"skill\": \"pick(mustard_1)\", \"done\": false}",
            1,
            1,
        )
    });
    let mut p = LlmPlanner::new(cfg(&s.url())).unwrap();
    p.begin(&b).unwrap();
    match p.next(&o) {
        Err(PlannerError::BadAnswer { reason, .. }) => {
            assert!(reason.contains("mustard_1"), "{reason}")
        }
        other => panic!("expected a rejection, got {other:?}"),
    }
    assert_eq!(p.usage().rejected_answers, 1);
}

#[test]
fn three_roles_and_videoqa_speak_json() {
    let s = MockServer::start(|r| {
        let sys = r.json()["messages"][0]["content"].as_str().unwrap_or("").to_string();
        let content = if sys.contains("ROLE: planning") {
            r#"{"plan": [{"step": "open the drawer", "skill": "open(wooden_cabinet_1_top_region)", "mode": "explore"},
                         {"step": "pick", "skill": "pick(ketchup_1)"}, {"skill": "stack(ketchup_1, plate_1)"}]}"#
        } else if sys.contains("ROLE: update") {
            r#"{"memory": ["ketchup_1 is in the top drawer"], "plan": ["pick(ketchup_1)", "stack(ketchup_1, plate_1)"]}"#
        } else if sys.contains("ROLE: qa") {
            r#"{"answer": "yes"}"#
        } else {
            r#"{"mode": "execute", "skill": null, "done": true}"#
        };
        Reply::chat(content, 3, 2)
    })
    .unwrap();
    let (b, mut o) = brief();
    let mut p = LlmPlanner::new(cfg(&s.url())).unwrap();
    p.begin(&b).unwrap();
    let plan = p.plan(&o).unwrap();
    assert_eq!(plan.len(), 3);
    assert_eq!(plan[0].mode, Mode::Explore);
    o.last = Some(cerebra_planners::Feedback {
        skill: plan[0].subgoal.clone().unwrap(),
        ok: true,
        error: None,
    });
    let d = p.next(&o).unwrap();
    assert!(d.done && d.subgoal.is_none());
    let q = cerebra_world::QaQuery::Happened {
        pred: Predicate::Pick("ketchup_1".into()),
    };
    assert!(p.answer("Was the ketchup picked up?", &q).unwrap());
    let u = p.usage();
    assert_eq!(u.requests, 4);
    assert_eq!((u.prompt_tokens, u.completion_tokens), (12, 8));
    let update = s
        .log()
        .into_iter()
        .find(|r| r.body.contains("ROLE: update"))
        .unwrap();
    let user = update.json()["messages"][1]["content"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        user.contains("Last subgoal: open(wooden_cabinet_1_top_region) -> done"),
        "{user}"
    );
    assert!(user.contains("Observation (JSON): {"), "{user}");
}

#[test]
fn images_go_out_only_with_vision_on() {
    let s = scripted(|_| {
        Reply::chat(
            "{\"mode\": \"execute\", \"skill\": null, \"done\": true}",
            1,
            1,
        )
    });
    let (b, mut o) = brief();
    o.image = Some(vec![0x89, b'P', b'N', b'G']);
    for (vision, want) in [(true, true), (false, false)] {
        let mut p = LlmPlanner::new(LlmConfig {
            vision,
            ..cfg(&s.url())
        })
        .unwrap();
        p.begin(&b).unwrap();
        p.next(&o).unwrap();
        let last = s.log().pop().unwrap().json();
        let content = &last["messages"][1]["content"];
        assert_eq!(content.is_array(), want, "vision={vision}: {content}");
        if want {
            let url = content[1]["image_url"]["url"].as_str().unwrap();
            assert!(url.starts_with("data:image/png;base64,iVBO"), "{url}");
        }
    }
}

#[test]
fn the_symbolic_view_goes_out_only_when_the_observation_mode_includes_it() {
    let s = scripted(|_| {
        Reply::chat(
            "{\"mode\": \"execute\", \"skill\": null, \"done\": true}",
            1,
            1,
        )
    });
    let (b, mut o) = brief();
    for (mode, json, blind) in [
        (cerebra_planners::ObservationMode::Symbolic, true, false),
        (
            cerebra_planners::ObservationMode::ImagesSymbolic,
            true,
            false,
        ),
        (cerebra_planners::ObservationMode::Images, false, false),
        (cerebra_planners::ObservationMode::Blind, false, true),
    ] {
        o.mode = mode;
        let mut p = LlmPlanner::new(cfg(&s.url())).unwrap();
        p.begin(&b).unwrap();
        p.next(&o).unwrap();
        let last = s.log().pop().unwrap().json();
        let user = last["messages"][1]["content"]
            .as_str()
            .unwrap_or("")
            .to_string();
        assert_eq!(
            user.contains("Observation (JSON)"),
            json,
            "{mode:?}: {user}"
        );
        // Where the plate stands is a symbolic fact: neither the view nor the memory bank may
        // carry it without the symbolic view.
        assert_eq!(
            user.contains("kitchen_table_a_region"),
            json,
            "{mode:?}: no object facts leak: {user}"
        );
        assert_eq!(user.contains("blind"), blind, "{mode:?}: {user}");
    }
}
