//! An LLM/VLM planner over OpenAI-compatible chat completions.
//!
//! # Prompt roles (the paper's appendix, in structure)
//! 1. **planning** — from the instruction and the first observation, the whole plan:
//!    `{"plan": [{"step": "<instruction>", "skill": "<call>", "mode": "execute|explore"}]}`.
//! 2. **memory-related goal generation** — from the instruction, the memory bank, the current plan
//!    and the latest observation, the next subgoal:
//!    `{"mode": "explore|execute", "skill": "<call>" | null, "done": bool, "step": "<instruction>"}`.
//! 3. **plan and memory update** — after a subgoal ran, what to remember and the revised plan:
//!    `{"memory": ["<fact>", ...], "plan": ["<call>", ...]}`.
//!
//! VideoQA questions are a fourth, small role: `{"answer": true|false}`.
//!
//! Every system prompt names its role on a line `ROLE: <planning|goal|update|qa>` and every user
//! prompt carries `Task: <instruction>` and `Observation (JSON): {...}` lines, so logs and test
//! servers can tell requests apart. Answers are parsed leniently (code fences and prose around the
//! object are stripped), validated strictly (known skill names, known scene names, required fields),
//! repaired once by telling the model what was wrong, and otherwise rejected with the reason.

mod cache;
mod client;
pub mod http;

use std::sync::Arc;

use cerebra_world::{ActionType, QaQuery, SceneInfo, Skill, View};
use serde_json::{Value, json};

pub use cache::{Cache, CachedReply, fnv128_hex};
pub use client::{Answer, ChatClient, LlmConfig, Secret};

use crate::memory::MemoryBank;
use crate::{Brief, Decision, Mode, Observation, Planner, PlannerError, Usage};

/// The planner.
#[derive(Debug)]
pub struct LlmPlanner {
    client: ChatClient,
    memory: MemoryBank,
    brief: Option<Brief>,
    events: Vec<String>,
    /// The camera frames seen this episode (PNG), thinned to at most [`QA_FRAMES`] spread over
    /// it: what VideoQA questions are asked over.
    frames: Vec<Vec<u8>>,
    episode_start: Usage,
}

/// Frames kept for VideoQA answers.
pub const QA_FRAMES: usize = 8;

fn b64(data: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                out.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Extracts the JSON object from a model answer (code fences and surrounding prose are ignored).
///
/// # Errors
/// A message saying why no object could be read.
pub fn extract_json(content: &str) -> Result<Value, String> {
    let start = content
        .find('{')
        .ok_or("the answer contains no JSON object")?;
    let end = content.rfind('}').ok_or("the JSON object is not closed")?;
    if end < start {
        return Err("the JSON object is not closed".into());
    }
    let v: Value =
        serde_json::from_str(&content[start..=end]).map_err(|e| format!("invalid JSON: {e}"))?;
    if !v.is_object() {
        return Err("the answer is not a JSON object".into());
    }
    Ok(v)
}

/// Parses and checks a skill call against the scene's names.
///
/// # Errors
/// A message naming the problem.
pub fn check_skill(text: &str, info: &SceneInfo) -> Result<Skill, String> {
    let s = Skill::parse(text).map_err(|e| e.to_string())?;
    if let Some(a) = s.args.iter().find(|a| !info.knows(a)) {
        return Err(format!("'{a}' in '{text}' is not a name in this scene"));
    }
    Ok(s)
}

fn mode_of(v: &Value) -> Result<Mode, String> {
    match v.as_str().map(str::to_lowercase).as_deref() {
        Some("explore") => Ok(Mode::Explore),
        Some("execute") | None => Ok(Mode::Execute),
        Some(o) => Err(format!("mode '{o}' is neither 'explore' nor 'execute'")),
    }
}

/// Validates a planning answer.
///
/// # Errors
/// The reason it is invalid.
pub fn parse_plan(v: &Value, info: &SceneInfo) -> Result<Vec<Decision>, String> {
    let list = v["plan"].as_array().ok_or("missing \"plan\" list")?;
    if list.is_empty() {
        return Err("the plan is empty".into());
    }
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            let text = s["skill"]
                .as_str()
                .or(s.as_str())
                .ok_or(format!("plan item {} has no \"skill\"", i + 1))?;
            let skill = check_skill(text, info).map_err(|e| format!("plan item {}: {e}", i + 1))?;
            let mut d = Decision::act(skill, mode_of(&s["mode"])?);
            if let Some(n) = s["step"].as_str() {
                d.note = n.to_string();
            }
            Ok(d)
        })
        .collect()
}

/// Validates a goal-generation answer.
///
/// # Errors
/// The reason it is invalid.
pub fn parse_decision(v: &Value, info: &SceneInfo) -> Result<Decision, String> {
    let done = match &v["done"] {
        Value::Bool(b) => *b,
        Value::Null => false,
        _ => return Err("\"done\" must be true or false".into()),
    };
    let mode = mode_of(&v["mode"])?;
    match &v["skill"] {
        Value::String(s) if !s.trim().is_empty() && !s.eq_ignore_ascii_case("null") => {
            let mut d = Decision::act(check_skill(s, info)?, mode);
            if let Some(n) = v["step"].as_str() {
                d.note = n.to_string();
            }
            Ok(d)
        }
        Value::Null | Value::String(_) if done => Ok(Decision::finished()),
        Value::Null | Value::String(_) => Err("no \"skill\" although \"done\" is false".into()),
        _ => Err("\"skill\" must be a string or null".into()),
    }
}

/// Validates a plan-and-memory update.
///
/// # Errors
/// The reason it is invalid.
pub fn parse_update(v: &Value) -> Result<(Vec<String>, Vec<String>), String> {
    let strings = |k: &str| -> Result<Option<Vec<String>>, String> {
        match &v[k] {
            Value::Null => Ok(None),
            Value::Array(a) => a
                .iter()
                .map(|x| {
                    x.as_str()
                        .map(str::to_string)
                        .or_else(|| x["skill"].as_str().map(str::to_string))
                        .ok_or(format!("\"{k}\" must hold strings"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            _ => Err(format!("\"{k}\" must be a list")),
        }
    };
    let m = strings("memory")?;
    let p = strings("plan")?;
    if m.is_none() && p.is_none() {
        return Err("neither \"memory\" nor \"plan\" given".into());
    }
    Ok((m.unwrap_or_default(), p.unwrap_or_default()))
}

/// Validates a VideoQA answer.
///
/// # Errors
/// The reason it is invalid.
pub fn parse_answer(v: &Value) -> Result<bool, String> {
    match &v["answer"] {
        Value::Bool(b) => Ok(*b),
        Value::String(s) if s.eq_ignore_ascii_case("yes") || s.eq_ignore_ascii_case("true") => {
            Ok(true)
        }
        Value::String(s) if s.eq_ignore_ascii_case("no") || s.eq_ignore_ascii_case("false") => {
            Ok(false)
        }
        _ => Err("\"answer\" must be true or false".into()),
    }
}

impl LlmPlanner {
    /// A planner for `cfg`.
    ///
    /// # Errors
    /// [`PlannerError::Config`] for an unusable configuration.
    pub fn new(cfg: LlmConfig) -> Result<LlmPlanner, PlannerError> {
        let remember = cfg.memory;
        Ok(LlmPlanner {
            client: ChatClient::new(cfg)?,
            memory: MemoryBank::new(remember),
            brief: None,
            events: Vec::new(),
            frames: Vec::new(),
            episode_start: Usage::default(),
        })
    }

    fn brief(&self) -> Result<&Brief, PlannerError> {
        self.brief
            .as_ref()
            .ok_or(PlannerError::Config("used before begin".into()))
    }

    fn system(&self, role: &str, info: &SceneInfo) -> String {
        let mut s = format!(
            "You are the System 2 planner of a robot arm in a tabletop scene. You decompose the task into subgoals that a \
             low-level controller executes one at a time.\nROLE: {role}\n\nSubgoals are skill calls, exactly one of:\n"
        );
        for a in ActionType::ALL {
            let args = if a.arity() == 1 {
                "object"
            } else {
                "object, target"
            };
            s.push_str(&format!("- {}({args})\n", a.name()));
        }
        s.push_str(
            "Use only these names. Objects inside closed drawers or doors cannot be seen or reached: open them first. \
             The gripper holds one object at a time; open, close and turn_on/turn_off need an empty gripper.\n",
        );
        s.push_str(&format!("Objects: {}\n", info.objects.join(", ")));
        s.push_str(&format!(
            "Regions: {}\n",
            info.regions.keys().cloned().collect::<Vec<_>>().join(", ")
        ));
        s.push_str(&format!(
            "Openable parts: {}\n",
            info.parts.keys().cloned().collect::<Vec<_>>().join(", ")
        ));
        s.push_str(&format!(
            "Switches: {}\n",
            info.switches.iter().cloned().collect::<Vec<_>>().join(", ")
        ));
        s.push_str("Answer with one JSON object and nothing else.");
        s
    }

    fn user(&self, body: String, frames: &[Vec<u8>]) -> Value {
        if frames.is_empty() || !self.client.config().vision {
            return Value::String(body);
        }
        let mut parts = vec![json!({"type": "text", "text": body})];
        parts.extend(frames.iter().map(|png| {
            json!({"type": "image_url", "image_url": {"url": format!("data:image/png;base64,{}", b64(png)), "detail": "low"}})
        }));
        Value::Array(parts)
    }

    fn context(&self, obs: &Observation) -> Result<String, PlannerError> {
        let b = self.brief()?;
        let mut s = format!("Task: {}\n", b.instruction);
        if let Some(step) = &obs.step_instruction {
            s.push_str(&format!("Current step: {step}\n"));
        }
        for c in &b.cues {
            s.push_str(&format!("Cue: {c}\n"));
        }
        // The symbolic view is privileged information: it is sent only when the observation mode
        // includes it (never in the images or blind modes).
        if obs.mode.symbolic() {
            let view = serde_json::to_string(&view_json(&obs.view, obs.tick)).unwrap_or_default();
            s.push_str(&format!("Observation (JSON): {view}\n"));
        } else if obs.mode.images() {
            s.push_str("Observation: the attached camera image.\n");
        } else {
            s.push_str("Observation: none (blind); rely on the task and the feedback below.\n");
        }
        if let Some(f) = &obs.last {
            s.push_str(&format!(
                "Last subgoal: {} -> {}\n",
                f.skill,
                if f.ok {
                    "done".to_string()
                } else {
                    format!("failed: {}", f.error.clone().unwrap_or_default())
                }
            ));
        }
        let mem = self.memory.describe();
        if !mem.is_empty() {
            s.push_str(&format!("Memory bank:\n{mem}"));
        }
        if !self.memory.plan.is_empty() {
            s.push_str(&format!("Current plan: {}\n", self.memory.plan.join("; ")));
        }
        Ok(s)
    }

    /// Sends a role prompt and validates the answer with `check`, repairing once.
    fn ask<T>(
        &mut self,
        role: &str,
        body: String,
        obs: Option<&Observation>,
        check: impl Fn(&Value, &SceneInfo) -> Result<T, String>,
    ) -> Result<T, PlannerError> {
        let image: Vec<Vec<u8>> = obs.and_then(|o| o.image.clone()).into_iter().collect();
        self.ask_with_frames(role, body, &image, check)
    }

    fn ask_with_frames<T>(
        &mut self,
        role: &str,
        body: String,
        frames: &[Vec<u8>],
        check: impl Fn(&Value, &SceneInfo) -> Result<T, String>,
    ) -> Result<T, PlannerError> {
        let info = self.brief()?.scene.clone();
        let mut messages = vec![
            json!({"role": "system", "content": self.system(role, &info)}),
            json!({"role": "user", "content": self.user(body, frames)}),
        ];
        let first = self.client.complete(&messages)?;
        match extract_json(&first.content).and_then(|v| check(&v, &info)) {
            Ok(t) => Ok(t),
            Err(reason) => {
                self.client.usage.invalid_answers += 1;
                messages.push(json!({"role": "assistant", "content": first.content}));
                messages.push(json!({"role": "user", "content": format!(
                    "Your answer was rejected: {reason}. Reply again with only the JSON object described above.")}));
                let second = self.client.complete(&messages)?;
                extract_json(&second.content)
                    .and_then(|v| check(&v, &info))
                    .map_err(|reason| {
                        self.client.usage.rejected_answers += 1;
                        PlannerError::BadAnswer {
                            reason,
                            raw: second.content.chars().take(200).collect(),
                        }
                    })
            }
        }
    }
}

fn view_json(v: &View, tick: usize) -> Value {
    json!({
        "tick": tick,
        "objects": v.objects,
        "open": v.open,
        "switches": v.switches,
        "held": v.held,
    })
}

impl Planner for LlmPlanner {
    fn name(&self) -> String {
        format!("llm:{}", self.client.config().model)
    }

    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError> {
        self.memory = MemoryBank::new(self.client.config().memory);
        self.brief = Some(brief.clone());
        self.events.clear();
        self.frames.clear();
        self.episode_start = self.client.usage;
        Ok(())
    }

    fn plan(&mut self, obs: &Observation) -> Result<Vec<Decision>, PlannerError> {
        self.observe(obs);
        let body = format!(
            "{}Write the whole plan. Reply as {{\"plan\": [{{\"step\": \"<instruction>\", \"skill\": \"<call>\", \"mode\": \"execute|explore\"}}]}}.",
            self.context(obs)?
        );
        let plan = self.ask("planning", body, Some(obs), parse_plan)?;
        self.memory.plan = plan
            .iter()
            .filter_map(|d| d.subgoal.as_ref().map(ToString::to_string))
            .collect();
        Ok(plan)
    }

    fn next(&mut self, obs: &Observation) -> Result<Decision, PlannerError> {
        self.observe(obs);
        if obs.last.is_some() {
            let body = format!(
                "{}Update your memory and the remaining plan. Reply as {{\"memory\": [\"<fact>\", ...], \"plan\": [\"<call>\", ...]}}.",
                self.context(obs)?
            );
            let (notes, plan) = self.ask("update", body, Some(obs), |v, _| parse_update(v))?;
            if !notes.is_empty() {
                self.memory.notes = notes;
            }
            if !plan.is_empty() {
                self.memory.plan = plan;
            }
        }
        let body = format!(
            "{}Decide the next subgoal. Explore when something you need has not been seen; otherwise execute. Reply as \
             {{\"mode\": \"explore|execute\", \"skill\": \"<call>\" or null, \"done\": true|false, \"step\": \"<instruction>\"}}.",
            self.context(obs)?
        );
        let d = self.ask("goal", body, Some(obs), parse_decision)?;
        if let Some(s) = &d.subgoal {
            self.memory.issued.push(s.to_string());
            self.events.push(format!("t={} {}", obs.tick, s));
        }
        Ok(d)
    }

    fn observe(&mut self, obs: &Observation) {
        if let Some(png) = obs.image.as_ref().filter(|_| obs.mode.images()) {
            if self.frames.len() >= QA_FRAMES {
                // Keep every other frame: the kept ones stay spread over the whole episode.
                let mut i = 0;
                self.frames.retain(|_| {
                    i += 1;
                    i % 2 == 0
                });
            }
            self.frames.push(png.clone());
        }
        if let Some(b) = &self.brief
            && obs.mode.symbolic()
        {
            let info: Arc<SceneInfo> = b.scene.clone();
            self.memory.update(&info, &obs.view, obs.tick);
        }
        if let Some(f) = &obs.last {
            let e = format!(
                "t={} {} {}",
                obs.tick,
                f.skill,
                if f.ok { "done" } else { "failed" }
            );
            if self.events.last() != Some(&e) {
                self.events.push(e);
            }
        }
    }

    fn answer(&mut self, question: &str, _query: &QaQuery) -> Result<bool, PlannerError> {
        let b = self.brief()?;
        let frames = if self.client.config().vision {
            self.frames.clone()
        } else {
            Vec::new()
        };
        let seen = if frames.is_empty() {
            String::new()
        } else {
            format!(
                "The {} attached camera frames show the episode, in order.\n",
                frames.len()
            )
        };
        let body = format!(
            "Task: {}\n{seen}What happened, in order:\n{}\nMemory bank:\n{}Question: {question}\nReply as {{\"answer\": true|false}}.",
            b.instruction,
            self.events.join("\n"),
            self.memory.describe()
        );
        self.ask_with_frames("qa", body, &frames, |v, _| parse_answer(v))
    }

    fn usage(&self) -> Usage {
        let mut u = self.client.usage;
        let s = self.episode_start;
        u.requests -= s.requests;
        u.cache_hits -= s.cache_hits;
        u.retries -= s.retries;
        u.invalid_answers -= s.invalid_answers;
        u.rejected_answers -= s.rejected_answers;
        u.prompt_tokens -= s.prompt_tokens;
        u.completion_tokens -= s.completion_tokens;
        u.latency_ms -= s.latency_ms;
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64() {
        assert_eq!(b64(b"Man"), "TWFu");
        assert_eq!(b64(b"Ma"), "TWE=");
        assert_eq!(b64(b"M"), "TQ==");
    }

    #[test]
    fn json_is_extracted_from_prose() {
        let v = extract_json("Sure!\n```json\n{\"answer\": true}\n```").unwrap();
        assert_eq!(parse_answer(&v), Ok(true));
        assert!(extract_json("no json here").is_err());
        assert!(
            extract_json("{\"a\": }")
                .unwrap_err()
                .contains("invalid JSON")
        );
    }
}
