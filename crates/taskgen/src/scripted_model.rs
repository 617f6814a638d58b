//! A scripted stand-in for a generation model, for tests and for running `cerebra gen --llm-url`
//! end to end without one: it answers the five cascade stages statelessly from what each prompt
//! says (its `STAGE:` and `Candidate:` lines), with the embedded generator's plan for that
//! candidate as the content, and with deliberately flawed answers for some candidates so that
//! every stage has something to reject (by the candidate index modulo 8):
//!
//! | index % 8 | flaw | rejected at |
//! |---|---|---|
//! | 1 | stage 1 answers prose without JSON | `task_steps` |
//! | 2 | stage 2 finds the plan invalid | `steps_verification` |
//! | 3 | stage 3 names an object the scene lacks | `primitive_actions` |
//! | 4 | stage 4 claims the plate is switchable | `affordances` |
//! | 5 | stage 5 writes a goal with an unknown predicate | `format_verification` |
//! | 6 | stage 3 swaps a pick and the place after it | `symbolic` (the plan fails) |
//! | other | none | — |
//!
//! It is served over real HTTP chat completions by
//! [`cerebra_planners::mock_server::MockServer`] (`examples/gen_model.rs`).

use cerebra_world::TaskType;
use serde_json::{Value, json};

use crate::embedded::candidate;
use crate::scenes::scene;

/// The flaw scripted for candidate `index`, by name (`None` for a correct answer).
pub fn flaw(index: u64) -> Option<&'static str> {
    match index % 8 {
        1 => Some("task_steps"),
        2 => Some("steps_verification"),
        3 => Some("primitive_actions"),
        4 => Some("affordances"),
        5 => Some("format_verification"),
        6 => Some("symbolic"),
        _ => None,
    }
}

/// The text of the first user message of a chat-completions request body.
pub fn prompt_of(body: &Value) -> String {
    let c = &body["messages"][0]["content"];
    match c {
        Value::String(s) => s.clone(),
        Value::Array(parts) => parts
            .iter()
            .filter_map(|p| p["text"].as_str())
            .collect::<Vec<_>>()
            .join("\n"),
        _ => String::new(),
    }
}

/// Parses `Candidate: <id> (seed S, type T, index I, scene K)`.
fn candidate_line(prompt: &str) -> Option<(u64, TaskType, u64, String)> {
    let l = prompt.lines().find(|l| l.starts_with("Candidate: "))?;
    let inner = l.split_once('(')?.1.trim_end_matches(')');
    let mut seed = None;
    let mut ty = None;
    let mut index = None;
    let mut sc = None;
    for part in inner.split(',') {
        let (k, v) = part.trim().split_once(' ')?;
        match k {
            "seed" => seed = v.parse().ok(),
            "type" => ty = TaskType::parse(v),
            "index" => index = v.parse().ok(),
            "scene" => sc = Some(v.to_string()),
            _ => {}
        }
    }
    Some((seed?, ty?, index?, sc?))
}

/// The answer to one cascade prompt.
pub fn answer(prompt: &str) -> String {
    let stage = prompt
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("STAGE: "))
        .and_then(|s| s.split_whitespace().next())
        .unwrap_or("");
    let Some((seed, t, index, key)) = candidate_line(prompt) else {
        return json!({"error": "no Candidate line"}).to_string();
    };
    let Some(sc) = scene(&key) else {
        return json!({"error": format!("unknown scene {key}")}).to_string();
    };
    let c = candidate(seed, t, Some(sc), index, &[], crate::embedded::LEN_MEAN);
    let d = &c.draft;
    let flaw = flaw(index);
    let v = match stage {
        "1" if flaw == Some("task_steps") => {
            return "Sure! First the robot should tidy the table, then it can rest.".into();
        }
        "1" => json!({
            "task": d.instruction,
            "steps": d.steps.iter().map(|s| s.0.clone()).collect::<Vec<_>>(),
        }),
        "2" if flaw == Some("steps_verification") => json!({
            "valid": false,
            "reason": "step 2 places an object the gripper does not hold",
        }),
        "2" => json!({"valid": true, "reason": "every step is feasible in order"}),
        "3" => {
            let mut calls: Vec<String> = d.steps.iter().map(|s| s.1.clone()).collect();
            if flaw == Some("primitive_actions") {
                calls[0] = "pick(silver_spoon_1)".into();
            }
            if flaw == Some("symbolic")
                && let Some(i) = calls.iter().position(|c| c.starts_with("pick("))
                && i + 1 < calls.len()
            {
                calls.swap(i, i + 1);
            }
            json!({"actions": calls})
        }
        "4" => {
            let mut m = serde_json::Map::new();
            for s in &d.steps {
                if let Ok(k) = cerebra_world::Skill::parse(&s.1)
                    && k.action == cerebra_world::ActionType::Pick
                {
                    m.insert(k.args[0].clone(), json!(["graspable"]));
                }
            }
            if flaw == Some("affordances") {
                m.insert("plate_1".into(), json!(["surface", "switchable"]));
            }
            json!({"affordances": m})
        }
        "5" => {
            let mut goal = d.goal.clone();
            if flaw == Some("format_verification") {
                goal.push("(Levitate plate_1)".into());
            }
            let hidden: Vec<Value> = d
                .place
                .iter()
                .map(|(o, r)| json!({"object": o, "container": r}))
                .collect();
            json!({"instruction": d.instruction, "goal": goal, "hidden": hidden})
        }
        _ => json!({"error": format!("unknown stage '{stage}'")}),
    };
    v.to_string()
}
