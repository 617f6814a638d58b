//! `cerebra eval --policy openpi|openvla-rest --policy-url …`: a learned System 1 over the wire
//! under each protocol of the paper's rows, against the replay servers of
//! `tools/policy-servers/` (skipped, with the reason printed, where their venvs cannot be built),
//! and an unreachable server, which stops the run at its start-up probe.

use std::path::Path;
use std::process::{Command, Output};

use cerebra_policies::replay::{ReplayServer, ServerKind};
use serde_json::Value;

use cerebra_testkit::Scratch;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cerebra"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    c.env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
    c
}

const TASK: &str = "suite/starter/Ideal/ideal_living_pack_basket";

fn eval(policy: &str, url: &str, extra: &[&str]) -> Output {
    bin()
        .args([
            "eval",
            "--no-progress",
            "--output-format",
            "json",
            "--no-journal",
        ])
        .args(["--backend", "physical", "--tasks", TASK, "--trials", "1"])
        .args([
            "--policy",
            policy,
            "--policy-url",
            url,
            "--segment-ticks",
            "10",
        ])
        .args(["--policy-retries", "1", "--policy-backoff-ms", "10"])
        .args(extra)
        .output()
        .expect("cerebra")
}

fn json(o: &Output) -> Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("results json")
}

/// A demonstration file of its own for each test (they run in parallel).
fn demo(test: &str) -> Scratch {
    let p = Scratch::new(&format!(
        "cerebra-cli-policy-demo-{test}-{}.json",
        std::process::id()
    ));
    let a = vec![[0.0, 0.0, 0.05, 0.0, 0.0, 0.0, -1.0]; 200];
    std::fs::write(
        &p,
        serde_json::json!({"steps": [{"instruction": "", "actions": a}]}).to_string(),
    )
    .expect("demo");
    p
}

#[test]
fn a_learned_policy_needs_physics_and_a_url() {
    let o = bin()
        .args([
            "eval",
            "--policy",
            "openpi",
            "--policy-url",
            "ws://127.0.0.1:1",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--backend physical"));
    let o = bin()
        .args(["eval", "--backend", "physical", "--policy", "openvla-rest"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--policy-url"));
}

#[test]
fn the_papers_rows_run_with_a_learned_system1_over_both_protocols() {
    let demo = demo("rows");
    let servers: Vec<(ServerKind, &str, Vec<&str>)> = vec![
        (ServerKind::Openpi, "openpi", vec!["--ignore-prompt"]),
        (ServerKind::Rest, "openvla-rest", vec!["--ignore-prompt"]),
    ];
    for (kind, policy, args) in servers {
        let server = match ReplayServer::start(kind, &demo, &args) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("skipping: {e}");
                return;
            }
        };
        let url = server.url();
        let first = eval(policy, &url, &["--protocol", "gt-plan", "--planner", "gt"]);
        let err = String::from_utf8_lossy(&first.stderr);
        assert!(
            err.contains(&format!("policy server {url}: reachable")),
            "{err}"
        );
        let rows: [&[&str]; 4] = [
            // GT-plan in paper mode: anchored segments, the step instruction as the prompt.
            &["--protocol", "gt-plan", "--planner", "gt"],
            // VLA-only: the whole task as the prompt.
            &["--protocol", "vla-only", "--planner", "gt"],
            // Planner and HPE, closed loop: the policy hands back after 10 actions.
            &[
                "--protocol",
                "planner",
                "--planner",
                "symbolic",
                "--switching",
                "free",
                "--subgoal-steps",
                "10",
            ],
            &[
                "--protocol",
                "hpe",
                "--planner",
                "symbolic",
                "--switching",
                "free",
                "--subgoal-steps",
                "10",
            ],
        ];
        for row in rows {
            let r = json(&eval(policy, &url, row));
            assert_eq!(r["config"]["policy"], policy, "{row:?}");
            assert_eq!(r["interrupted"], 0, "{row:?}: {}", r["failure_reasons"]);
            assert_eq!(r["overall"]["episodes"], 1, "{row:?}");
            let l = &r["policy_latency"];
            assert!(l["queries"].as_u64().unwrap_or(0) > 0, "{row:?}: {r}");
            assert!(l["p95_ms"].as_f64().unwrap_or(-1.0) >= l["p50_ms"].as_f64().unwrap_or(0.0));
            eprintln!(
                "{policy} {}: {} queries, p50 {:.2} ms, p95 {:.2} ms",
                row[1], l["queries"], l["p50_ms"], l["p95_ms"]
            );
        }
    }
}

#[test]
fn an_unreachable_server_stops_the_run_before_it_starts() {
    let port = cerebra_policies::replay::free_port().unwrap();
    let url = format!("ws://127.0.0.1:{port}");
    let o = eval(
        "openpi",
        &url,
        &["--protocol", "gt-plan", "--planner", "gt"],
    );
    assert_eq!(o.status.code(), Some(2), "nothing could be evaluated");
    assert!(o.stdout.is_empty(), "no results for a run that did not run");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&url) && err.contains("nothing was evaluated"),
        "{err}"
    );
    let o = eval(
        "openvla-rest",
        &format!("http://127.0.0.1:{port}"),
        &["--protocol", "gt-plan", "--planner", "gt"],
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn an_unreachable_model_server_stops_the_run_before_it_starts() {
    let port = cerebra_policies::replay::free_port().unwrap();
    let o = bin()
        .args(["eval", "--no-progress", "--no-journal", "--tasks", TASK])
        .args(["--planner", "llm", "--llm-base-url"])
        .arg(format!("http://127.0.0.1:{port}/v1"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("127.0.0.1:{port}")) && err.contains("nothing was evaluated"),
        "{err}"
    );
}

#[test]
fn repeated_policy_urls_serve_parallel_workers() {
    let demo = demo("workers");
    let base = Scratch::new(&format!("cerebra-cli-policy-dumps-{}", std::process::id()));
    let dumps = [base.join("a"), base.join("b")];
    let mut servers = Vec::new();
    for d in &dumps {
        let arg = d.display().to_string();
        match ReplayServer::start(
            ServerKind::Rest,
            &demo,
            &["--ignore-prompt", "--dump", &arg],
        ) {
            Ok(s) => servers.push(s),
            Err(e) => {
                eprintln!("skipping: {e}");
                return;
            }
        }
    }
    let o = bin()
        .args([
            "eval",
            "--no-progress",
            "--output-format",
            "json",
            "--no-journal",
        ])
        .args(["--backend", "physical", "--tasks", TASK, "--trials", "2"])
        .args([
            "--protocol",
            "vla-only",
            "--planner",
            "gt",
            "--segment-ticks",
            "5",
        ])
        .args([
            "--policy",
            "openvla-rest",
            "--policy-url",
            &servers[0].url(),
        ])
        .args(["--policy-url", &servers[1].url()])
        .output()
        .expect("cerebra");
    let r = json(&o);
    assert_eq!(r["overall"]["episodes"], 2);
    assert!(String::from_utf8_lossy(&o.stderr).contains("on 2 worker(s)"));
    // Each server was queried (by its own worker), with OpenVLA's request keys.
    for d in &dumps {
        let text = std::fs::read_to_string(d.join("obs-0.json")).expect("the server was queried");
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["image"]["shape"], serde_json::json!([224, 224, 3]), "{v}");
        assert_eq!(v["image"]["dtype"], "|u1");
        assert_eq!(v["instruction"]["type"], "str");
    }
}

#[test]
fn policy_settings_come_from_a_config_file_and_flags_and_are_recorded() {
    let dir = Scratch::new(&format!("cerebra-cli-policy-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"chunk": {"replan_step": 8}}"#).unwrap();
    let demo = demo("config");
    let server = match ReplayServer::start(ServerKind::Openpi, &demo, &["--ignore-prompt"]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("skipping: {e}");
            return;
        }
    };
    let url = server.url();
    let o = eval("openpi", &url, &["--policy-config", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("replan_step"),
        "unknown keys are refused"
    );
    let good = dir.join("good.json");
    std::fs::write(
        &good,
        r#"{"chunk": {"replan_steps": 8}, "mapping": {"prompt_lowercase": true, "image_size": 256}}"#,
    )
    .unwrap();
    let o = eval(
        "openpi",
        &url,
        &[
            "--policy-config",
            good.to_str().unwrap(),
            "--settle-steps",
            "15",
            "--clear-queue-on-switch",
            "--protocol",
            "gt-plan",
            "--planner",
            "gt",
        ],
    );
    let r = json(&o);
    let c = &r["config"]["policy_config"];
    assert_eq!(c["chunk"]["replan_steps"], 8);
    assert_eq!(c["chunk"]["settle_steps"], 15);
    assert_eq!(c["chunk"]["clear_queue_on_switch"], true);
    assert_eq!(c["mapping"]["prompt_lowercase"], true);
    assert_eq!(c["mapping"]["image_size"], 256);
    // Untouched settings keep the preset's values.
    assert_eq!(c["mapping"]["state_key"], "observation/state");
    assert_eq!(c["gripper"], "raw");
}
