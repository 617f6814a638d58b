//! `cerebra eval` killed midway and rerun gives the same results as an uninterrupted run; `--shard`
//! plus `cerebra merge` gives them too.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use cerebra_testkit::Scratch;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cerebra"));
    c.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    c.env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX");
    c
}

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn episodes(journal: &Path) -> usize {
    std::fs::read_to_string(journal)
        .unwrap_or_default()
        .lines()
        .filter(|l| l.contains("\"type\":\"episode\""))
        .count()
}

/// Runs `cmd`, which must succeed (its stderr is shown otherwise), and returns its stdout.
fn succeed(cmd: &mut Command) -> Vec<u8> {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// `cerebra eval` on the quick starter suite unless `args` name tasks.
fn eval(args: &[&str]) -> Value {
    let mut c = bin();
    c.args(["eval", "--no-progress", "--output-format", "json"])
        .args(args);
    if !args.contains(&"--tasks") {
        c.args(["--tasks", "suite/starter"]);
    }
    let out = succeed(&mut c);
    serde_json::from_slice(&out).unwrap()
}

/// The starter suite's Ideal tasks exported as case folders into a fresh scratch folder.
fn export_ideal(name: &str) -> Scratch {
    let dir = scratch(name);
    succeed(
        bin()
            .args(["task", "export", "suite/starter/Ideal", "--out"])
            .arg(&dir),
    );
    dir
}

fn metrics(v: &Value) -> (Value, Value, Value) {
    (
        v["by_type"].clone(),
        v["overall"].clone(),
        v["memory"].clone(),
    )
}

#[test]
fn killed_and_rerun_equals_uninterrupted() {
    let dir = scratch("kill");
    let j = dir.join("run.jsonl");
    let common = [
        "--planner",
        "symbolic",
        "--trials",
        "150",
        "--seed",
        "3",
        "--threads",
        "2",
        "--tasks",
        "suite/starter",
    ];
    let mut child = bin()
        .args([
            "eval",
            "--no-progress",
            "--output-format",
            "json",
            "--journal",
        ])
        .arg(&j)
        .args(common)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while episodes(&j) < 200 && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    let _ = child.wait();
    let at_kill = episodes(&j);
    let total = 18 * 150;
    assert!(at_kill > 0, "the run wrote nothing before it was killed");
    assert!(
        at_kill < total,
        "the run finished before it could be killed"
    );
    let resumed = eval(&[&["--journal", j.to_str().unwrap()][..], &common[..]].concat());
    assert_eq!(
        episodes(&j),
        total,
        "no episode lost or redone (killed at {at_kill})"
    );
    let whole = eval(&[&["--no-journal"][..], &common[..]].concat());
    assert_eq!(metrics(&resumed), metrics(&whole));
    assert_eq!(resumed["schema"], "cerebra.results/1");
    assert_eq!(resumed["missing"], 0);
    for ty in [
        "Ideal",
        "Memory_Execution",
        "Memory_Exploration",
        "Mix",
        "Observation_Mismatching",
        "Random_Disturbance",
    ] {
        let r = &resumed["by_type"][ty];
        for k in [
            "episodes", "SR", "SR_ci95", "success", "Acc_P", "Len", "eta", "Acc_C",
        ] {
            assert!(!r[k].is_null(), "{ty}.{k}");
        }
    }
    for k in ["SR_Exp", "SR_Exp_only", "eta_Exp", "SR_Exe", "Acc_Dec"] {
        assert!(resumed["memory"][k].is_number(), "memory.{k}");
    }
}

#[test]
fn shards_and_merge_equal_one_run() {
    let dir = scratch("shard");
    let common = ["--planner", "random", "--trials", "4"];
    let mut paths = Vec::new();
    for i in 0..3 {
        let p = dir.join(format!("s{i}.jsonl"));
        let v = eval(
            &[
                &[
                    "--journal",
                    p.to_str().unwrap(),
                    "--shard",
                    &format!("{i}/3"),
                ][..],
                &common[..],
            ]
            .concat(),
        );
        assert!(
            v["missing"].as_u64().unwrap() > 0,
            "a shard alone is incomplete"
        );
        paths.push(p);
    }
    let out = succeed(
        bin()
            .args(["merge", "--output-format", "json"])
            .args(&paths),
    );
    let merged: Value = serde_json::from_slice(&out).unwrap();
    let whole = eval(&[&["--no-journal"][..], &common[..]].concat());
    assert_eq!(metrics(&merged), metrics(&whole));
    let out = bin()
        .args(["merge", "--output-format", "json"])
        .args(&paths[..2])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "missing shards are a negative outcome"
    );
}

#[test]
fn task_check_reports_broken_folders() {
    let dir = export_ideal("check");
    let case = dir.join("Ideal/ideal_kitchen_drawer_stove");
    let g = std::fs::read_to_string(case.join("goal.json")).unwrap();
    std::fs::write(
        case.join("goal.json"),
        g.replacen("butter_1\"]", "buttr_1\"]", 1),
    )
    .unwrap();
    let out = bin().args(["task", "check"]).arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("goal.json:") && text.contains("buttr_1"),
        "{text}"
    );
    assert!(text.contains("3 task(s), 1 with problems"), "{text}");
}

#[test]
fn eval_with_an_llm_planner_against_a_local_server() {
    use cerebra_planners::mock_server::{MockServer, Reply};
    let server = MockServer::start(|r| {
        if r.index % 4 == 1 {
            return Reply::Drop;
        }
        let sys = r.json()["messages"][0]["content"]
            .as_str()
            .unwrap_or("")
            .to_string();
        if sys.contains("ROLE: qa") {
            Reply::chat("{\"answer\": false}", 10, 2)
        } else {
            Reply::chat(
                "{\"mode\": \"execute\", \"skill\": null, \"done\": true}",
                10,
                2,
            )
        }
    })
    .unwrap();
    let v = eval(&[
        "--no-journal",
        "--planner",
        "llm",
        "--llm-base-url",
        &server.url(),
        "--llm-model",
        "mock",
        "--llm-backoff-ms",
        "1",
        "--llm-timeout-ms",
        "2000",
        "--type",
        "Ideal",
        "--trials",
        "1",
        "--blind",
    ]);
    assert_eq!(v["overall"]["episodes"], 3);
    assert_eq!(
        v["overall"]["SR"], 0.0,
        "a planner that says done at once completes nothing"
    );
    assert!(v["usage"]["requests"].as_u64().unwrap() > 3);
    assert!(v["usage"]["retries"].as_u64().unwrap() > 0);
    assert_eq!(v["config"]["planner"]["model"], "mock");
    assert_eq!(v["config"]["planner"]["vision"], false);
    assert!(v["config"]["planner"].get("api_key").is_none());
}

#[test]
fn a_corrupt_demo_fails_its_episodes_with_the_reason() {
    let dir = export_ideal("demo");
    let case = dir.join("Ideal/ideal_kitchen_drawer_stove");
    std::fs::write(case.join("demo.hdf5"), b"\x89HDF\r\n\x1a\n cut short").unwrap();
    let out = bin().args(["task", "check"]).arg(&dir).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("demo.hdf5"), "{text}");
    assert!(
        text.contains("anchors: symbolic replay"),
        "the other cases say where their anchors come from: {text}"
    );
    let v = eval(&[
        "--no-journal",
        "--trials",
        "1",
        "--tasks",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["overall"]["episodes"], 3);
    let reasons = v["failure_reasons"].to_string();
    assert!(
        reasons.contains("demo.hdf5") && reasons.contains("HDF5"),
        "{reasons}"
    );
}

/// The starter suite as a RoboCerebraBench folder: `<Type>/case1…caseN` in every type, so the case
/// names repeat across types as the benchmark's do, with only the released files.
fn benchmark_layout(name: &str) -> Scratch {
    let dir = scratch(name);
    succeed(
        bin()
            .args(["task", "export", "suite/starter", "--out"])
            .arg(&dir),
    );
    for ty in std::fs::read_dir(&dir).unwrap() {
        let ty = ty.unwrap().path();
        let mut cases: Vec<PathBuf> = std::fs::read_dir(&ty)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        cases.sort();
        for (i, c) in cases.iter().enumerate() {
            // Only the released files: no sidecar naming the task.
            std::fs::remove_file(c.join("cerebra_task.json")).unwrap();
            std::fs::rename(c, ty.join(format!("case{}", i + 1))).unwrap();
        }
    }
    dir
}

#[test]
fn a_whole_benchmark_folder_scores_each_type_as_its_own_run() {
    let root = benchmark_layout("layout");
    let common = ["--no-journal", "--planner", "random", "--trials", "3"];
    let whole = eval(&[&["--tasks", root.to_str().unwrap()][..], &common[..]].concat());
    assert_eq!(whole["overall"]["episodes"], 18 * 3, "{}", whole["overall"]);
    let types = whole["by_type"].as_object().unwrap();
    assert_eq!(types.len(), 6);
    let mut keys: Vec<String> = whole["config"]["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["id"].as_str().unwrap().to_string())
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), 18, "every task has its own key: {keys:?}");
    assert!(keys.contains(&"Mix/case1".to_string()) && keys.contains(&"Ideal/case1".to_string()));
    for (ty, row) in types {
        let alone = eval(
            &[
                &["--tasks", root.join(ty).to_str().unwrap()][..],
                &common[..],
            ]
            .concat(),
        );
        assert_eq!(alone["by_type"][ty], *row, "{ty}");
    }
}

#[test]
fn outside_the_checkout_the_default_suite_is_found_from_the_installation() {
    let away = scratch("away");
    let out = Command::new(env!("CARGO_BIN_EXE_cerebra"))
        .current_dir(&away)
        .args([
            "eval",
            "--no-progress",
            "--no-journal",
            "--output-format",
            "json",
        ])
        .args(["--planner", "gt", "--type", "Ideal", "--trials", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tasks: the default suite") && err.contains("suite/robocerebra/test"),
        "{err}"
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["overall"]["episodes"], 10, "the suite's ten Ideal tasks");
}
