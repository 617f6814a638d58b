//! A local OpenAI-compatible model server that plays an oracle planner, for running
//! `cerebra eval --planner llm` end to end (images, VideoQA, token accounting) without a model.
//!
//! It speaks real HTTP/1.1 chat completions ([`cerebra_planners::mock_server`]) and answers from
//! the suite's canonical steps, statelessly, from what each request says:
//! - `ROLE: planning`: the canonical plan of the task named on the `Task:` line;
//! - `ROLE: update`: the `Current plan:` without its head when the `Last subgoal:` was that head
//!   and is `done` (else unchanged);
//! - `ROLE: goal`: the head of the `Current plan:` (or `done` when it is empty);
//! - with a `Current step:` line (paper mode asks for one step at a time), that step's call, then
//!   `done` once the `Last subgoal:` says it is done;
//! - `ROLE: qa`: `true`.
//!
//! Each request is logged to stderr with its role and how many images it carried.
//!
//! ```text
//! cargo run --release -p cerebra-bench --example oracle_model -- suite/starter &
//! # prints: http://127.0.0.1:PORT/v1
//! cerebra eval --backend physical --planner llm --llm-base-url http://127.0.0.1:PORT/v1 --llm-model oracle
//! ```

use std::collections::BTreeMap;
use std::path::PathBuf;

use cerebra_planners::mock_server::{MockServer, Reply};
use cerebra_world::StepMode;
use serde_json::{Value, json};

fn text_of(content: &Value) -> (String, usize) {
    match content {
        Value::String(s) => (s.clone(), 0),
        Value::Array(parts) => {
            let text = parts
                .iter()
                .filter_map(|p| p["text"].as_str())
                .collect::<Vec<_>>()
                .join("\n");
            let images = parts.iter().filter(|p| p["type"] == "image_url").count();
            (text, images)
        }
        _ => (String::new(), 0),
    }
}

fn line<'a>(text: &'a str, prefix: &str) -> Option<&'a str> {
    text.lines()
        .find_map(|l| l.strip_prefix(prefix))
        .map(str::trim)
}

fn main() {
    let root = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "suite/starter".into()),
    );
    // instruction -> [(step text, call, mode)]
    let mut plans: BTreeMap<String, Vec<(String, String, &'static str)>> = BTreeMap::new();
    for dir in cerebra_world::discover(&root) {
        match cerebra_world::load_any(&dir) {
            Ok(t) => {
                let steps = t
                    .spec
                    .steps
                    .iter()
                    .map(|s| {
                        let mode = if s.mode == StepMode::Explore {
                            "explore"
                        } else {
                            "execute"
                        };
                        (s.instruction.clone(), s.skill.to_string(), mode)
                    })
                    .collect();
                plans.insert(t.spec.instruction.clone(), steps);
            }
            Err(e) => eprintln!("skipped {}: {e}", dir.display()),
        }
    }
    if plans.is_empty() {
        eprintln!("no tasks under {}", root.display());
        std::process::exit(2);
    }
    let server = MockServer::start(move |r| {
        let body = r.json();
        let msgs = body["messages"].as_array().cloned().unwrap_or_default();
        let system = msgs
            .first()
            .and_then(|m| m["content"].as_str())
            .unwrap_or("");
        let role = line(system, "ROLE:").unwrap_or("?").to_string();
        let (user, images) = msgs
            .get(1)
            .map_or((String::new(), 0), |m| text_of(&m["content"]));
        eprintln!("request {}: role {role}, {images} image(s)", r.index);
        let task = line(&user, "Task:").and_then(|t| plans.get(t));
        let current: Vec<String> = line(&user, "Current plan:")
            .map(|p| p.split("; ").map(str::to_string).collect())
            .unwrap_or_default();
        let last = line(&user, "Last subgoal:").unwrap_or("");
        // Paper mode asks for one step at a time and names it.
        let step = line(&user, "Current step:").and_then(|c| {
            task.and_then(|steps| steps.iter().find(|(text, _, _)| text == c))
                .map(|(_, skill, _)| skill.clone())
        });
        let answer = match role.as_str() {
            "planning" => {
                let plan = task.cloned().unwrap_or_default();
                json!({"plan": plan.iter().map(|(step, skill, mode)| json!({"step": step, "skill": skill, "mode": mode})).collect::<Vec<_>>()})
            }
            "update" => {
                let mut plan = current.clone();
                if let Some((skill, outcome)) = last.split_once(" -> ")
                    && outcome == "done"
                    && plan.first().is_some_and(|h| h == skill)
                {
                    plan.remove(0);
                }
                json!({"memory": [], "plan": plan})
            }
            "goal" => match step.as_ref().or(current.first()) {
                Some(h) if step.is_some() && last == format!("{h} -> done") => {
                    json!({"mode": "execute", "skill": null, "done": true, "step": ""})
                }
                Some(h) => json!({"mode": "execute", "skill": h, "done": false, "step": h}),
                None => json!({"mode": "execute", "skill": null, "done": true, "step": ""}),
            },
            _ => json!({"answer": true}),
        };
        let prompt = (system.len() + user.len()) as u64 / 4 + 85 * images as u64;
        Reply::chat(&answer.to_string(), prompt, 20)
    });
    let server = match server {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cannot start the server: {e}");
            std::process::exit(1);
        }
    };
    println!("{}", server.url());
    loop {
        std::thread::park();
    }
}
