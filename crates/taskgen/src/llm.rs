//! The cascaded generation through an OpenAI-compatible chat-completions server (RoboCerebra
//! §3.2): objects sampled from the scene with their structured representation go through five
//! prompt stages, each checked before the next is asked:
//!
//! | # | stage | the answer | rejected when |
//! |---|---|---|---|
//! | 1 | task and steps generation | `{"task", "steps"}` | not JSON, no task, fewer than 2 steps |
//! | 2 | task and steps verification | `{"valid", "reason", "steps"?}` | the model finds the plan invalid |
//! | 3 | primitive actions | `{"actions"}`, one call per step | a count mismatch, a call that does not parse or names something the scene lacks |
//! | 4 | affordances | `{"affordances": {instance: [..]}}` | a claimed affordance the class table denies, or an action whose object lacks the affordance it needs |
//! | 5 | format verification | `{"instruction", "goal", "hidden"}` | a goal atom that does not parse or names something unknown; a memory task without a hidden object in a closed container |
//!
//! The prompt templates are versioned files (`prompts/v1/*.txt`, [`crate::PROMPT_VERSION`]); the
//! version goes into every task written. The result is compiled by the same rules as the embedded
//! generator's drafts and verified by the same loops.

use cerebra_assets::{Affordance, ClassInfo};
use cerebra_bench::starter::{Draft, bddl, memory, paper_rd};
use cerebra_planners::llm::{ChatClient, LlmConfig, Secret, check_skill, extract_json};
use cerebra_world::{ActionType, Mismatch, Predicate, SceneInfo, Skill, TaskType};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde_json::{Value, json};

use crate::embedded::{Candidate, prefix, scenes_for};
use crate::objects::{ObjectRep, sample};
use crate::pipeline::Source;
use crate::scenes::GenScene;
use crate::verify::{Rejection, Stage};

/// The five templates of [`crate::PROMPT_VERSION`].
pub const PROMPTS: [(&str, &str); 5] = [
    ("task_steps", include_str!("../prompts/v1/1_task_steps.txt")),
    (
        "steps_verification",
        include_str!("../prompts/v1/2_steps_verification.txt"),
    ),
    (
        "primitive_actions",
        include_str!("../prompts/v1/3_primitive_actions.txt"),
    ),
    (
        "affordances",
        include_str!("../prompts/v1/4_affordances.txt"),
    ),
    (
        "format_verification",
        include_str!("../prompts/v1/5_format_verification.txt"),
    ),
];

/// Fills `{{key}}` placeholders.
pub fn fill(template: &str, vars: &[(&str, String)]) -> String {
    let mut s = template.to_string();
    for (k, v) in vars {
        s = s.replace(&format!("{{{{{k}}}}}"), v);
    }
    s
}

/// Settings of the cascade.
#[derive(Debug, Clone)]
pub struct CascadeConfig {
    /// Base URL of the server (`http://127.0.0.1:8000/v1`).
    pub base_url: String,
    /// Model name.
    pub model: String,
    /// API key; never logged or stored.
    pub api_key: Option<String>,
    /// Per-request timeout in milliseconds.
    pub timeout_ms: u64,
    /// The run seed (object sampling, scene choice, target length).
    pub seed: u64,
    /// Only this scene.
    pub scene: Option<&'static GenScene>,
}

/// The cascade as a candidate [`Source`].
#[derive(Debug)]
pub struct Cascade {
    cfg: CascadeConfig,
    llm: LlmConfig,
}

impl Cascade {
    /// A cascade talking to `cfg.base_url`.
    ///
    /// # Errors
    /// A message when the base URL is unusable.
    pub fn new(cfg: CascadeConfig) -> Result<Cascade, String> {
        let llm = LlmConfig {
            base_url: cfg.base_url.clone(),
            model: cfg.model.clone(),
            api_key: Secret(cfg.api_key.clone()),
            vision: false,
            timeout_ms: cfg.timeout_ms,
            max_tokens: 1024,
            ..LlmConfig::default()
        };
        ChatClient::new(llm.clone()).map_err(|e| e.to_string())?;
        Ok(Cascade { cfg, llm })
    }
}

fn type_note(t: TaskType) -> &'static str {
    match t {
        TaskType::Ideal => "everything is as annotated",
        TaskType::MemoryExploration => {
            "one object starts hidden in a closed drawer; the plan opens it to look for it, then uses it"
        }
        TaskType::MemoryExecution => {
            "the robot opens a drawer for another reason, sees an object inside, closes it, does something else, and later comes back for that object"
        }
        TaskType::Mix => "an ordinary task plus an object hidden in a closed drawer to find",
        TaskType::ObservationMismatching => "an ordinary task whose first step is already done",
        TaskType::RandomDisturbance => "an ordinary task during which objects get displaced",
    }
}

/// What `skill` needs of its object and target, by the class table.
fn needs(skill: &Skill) -> Vec<(usize, Affordance)> {
    use ActionType::*;
    match skill.action {
        Pick | Lift | Push | Pull => vec![(0, Affordance::Graspable)],
        PlaceOn | Stack => vec![(0, Affordance::Graspable)],
        PlaceIn => vec![(0, Affordance::Graspable), (1, Affordance::Container)],
        // Any object in the hand pours, as RoboCerebra's monitor credits it (`catalog::can_pour`).
        Pour => vec![(0, Affordance::Graspable)],
        Open | Close => vec![(0, Affordance::Openable)],
        TurnOn | TurnOff => vec![(0, Affordance::Switchable)],
    }
}

fn affordance(name: &str) -> Option<Affordance> {
    [
        Affordance::Graspable,
        Affordance::Container,
        Affordance::Openable,
        Affordance::Switchable,
        Affordance::Pourable,
        Affordance::Surface,
    ]
    .into_iter()
    .find(|a| a.as_str() == name.trim().to_lowercase())
}

/// The instance an argument belongs to (a part or region → its owner).
fn owner(info: &SceneInfo, arg: &str) -> String {
    if let Some(o) = info.parts.get(arg) {
        return o.clone();
    }
    if let Some(r) = info.regions.get(arg) {
        return r.target.clone();
    }
    arg.to_string()
}

fn strings(v: &Value, key: &str) -> Option<Vec<String>> {
    v[key].as_array().map(|a| {
        a.iter()
            .filter_map(|x| x.as_str().map(|s| s.trim().to_string()))
            .filter(|s| !s.is_empty())
            .collect()
    })
}

impl Cascade {
    /// The candidate's stream, scene and id.
    fn draw(&self, t: TaskType, index: u64) -> (ChaCha8Rng, &'static GenScene, String) {
        let mut rng = ChaCha8Rng::seed_from_u64(
            self.cfg.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15)
                ^ ((TaskType::ALL.iter().position(|x| *x == t).unwrap_or(0) as u64) << 32)
                ^ index,
        );
        let pool = scenes_for(t);
        let s: &'static GenScene = match self.cfg.scene {
            Some(s) => s,
            None => crate::embedded::draw_scene(&pool, rng.next_u64()),
        };
        let id = format!("{}_{}_llm_s{}_{index:04}", prefix(t), s.key, self.cfg.seed);
        (rng, s, id)
    }

    fn ask(&self, stage: Stage, prompt: String) -> Result<Value, Rejection> {
        let mut client =
            ChatClient::new(self.llm.clone()).map_err(|e| Rejection::new(stage, e.to_string()))?;
        let messages = [json!({"role": "user", "content": prompt})];
        let a = client
            .complete(&messages)
            .map_err(|e| Rejection::new(stage, e.to_string()))?;
        extract_json(&a.content).map_err(|e| Rejection::new(stage, e))
    }
}

impl Source for Cascade {
    fn generator(&self) -> String {
        format!("cerebra-taskgen llm/1 (model {})", self.cfg.model)
    }

    fn prompt_version(&self) -> String {
        crate::PROMPT_VERSION.into()
    }

    fn label(&self, t: TaskType, index: u64) -> (String, &'static str) {
        let (_, s, id) = self.draw(t, index);
        (id, s.key)
    }

    fn propose(&self, t: TaskType, index: u64) -> Result<Candidate, Rejection> {
        let (mut rng, s, id) = self.draw(t, index);
        let objects: Vec<ObjectRep> = sample(s, 4, |n| (rng.next_u64() % n.max(1) as u64) as usize);
        let objects_json = serde_json::to_string_pretty(&objects).unwrap_or_default();
        let length = 4 + (rng.next_u64() % 9) as usize;
        // The scene's names, from its BDDL with a placeholder goal.
        let probe = bddl(s.def, "probe", &[], &[], &["(Open probe)"]);
        let scene = cerebra_world::Scene::parse(&probe)
            .map_err(|e| Rejection::new(Stage::Compile, format!("scene {}: {e}", s.key)))?;
        let info = SceneInfo::new(&scene);
        let cand = format!(
            "{id} (seed {}, type {t}, index {index}, scene {})",
            self.cfg.seed, s.key
        );

        // 1. Task and steps.
        let p = fill(
            PROMPTS[0].1,
            &[
                ("scene", s.key.into()),
                ("problem", s.def.problem.into()),
                ("task_type", t.dir_name().into()),
                ("type_note", type_note(t).into()),
                ("candidate", cand.clone()),
                ("objects", objects_json.clone()),
                ("length", length.to_string()),
            ],
        );
        let v = self.ask(Stage::TaskSteps, p)?;
        let task = v["task"].as_str().unwrap_or("").trim().to_string();
        let mut steps = strings(&v, "steps").unwrap_or_default();
        if task.is_empty() {
            return Err(Rejection::new(
                Stage::TaskSteps,
                "no \"task\" in the answer",
            ));
        }
        if steps.len() < 2 {
            return Err(Rejection::new(
                Stage::TaskSteps,
                format!("{} step(s); a task has at least 2", steps.len()),
            ));
        }

        // 2. Verification of the task and steps.
        let numbered = |v: &[String]| {
            v.iter()
                .enumerate()
                .map(|(i, s)| format!("{}. {s}", i + 1))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let p = fill(
            PROMPTS[1].1,
            &[
                ("candidate", cand.clone()),
                ("task", task.clone()),
                ("steps", numbered(&steps)),
                ("objects", objects_json.clone()),
            ],
        );
        let v = self.ask(Stage::StepsVerification, p)?;
        match v["valid"].as_bool() {
            Some(true) => {}
            Some(false) => {
                return Err(Rejection::new(
                    Stage::StepsVerification,
                    format!(
                        "the model finds the plan invalid: {}",
                        v["reason"].as_str().unwrap_or("no reason given")
                    ),
                ));
            }
            None => {
                return Err(Rejection::new(
                    Stage::StepsVerification,
                    "no boolean \"valid\" in the answer",
                ));
            }
        }
        if let Some(fixed) = strings(&v, "steps").filter(|f| f.len() >= 2) {
            steps = fixed;
        }

        // 3. Primitive actions.
        let mut names: Vec<String> = info.objects.clone();
        names.extend(info.parts.keys().cloned());
        names.extend(info.switches.iter().cloned());
        names.extend(info.regions.keys().cloned());
        names.sort();
        names.dedup();
        let p = fill(
            PROMPTS[2].1,
            &[
                ("candidate", cand.clone()),
                ("names", names.join(", ")),
                ("steps", numbered(&steps)),
            ],
        );
        let v = self.ask(Stage::PrimitiveActions, p)?;
        let calls = strings(&v, "actions").unwrap_or_default();
        if calls.len() != steps.len() {
            return Err(Rejection::new(
                Stage::PrimitiveActions,
                format!("{} action(s) for {} step(s)", calls.len(), steps.len()),
            ));
        }
        let mut skills = Vec::new();
        for (i, c) in calls.iter().enumerate() {
            let k = check_skill(c, &info).map_err(|e| {
                Rejection::new(Stage::PrimitiveActions, format!("step {}: {e}", i + 1))
            })?;
            skills.push(k);
        }

        // 4. Affordances, checked against the class table.
        let p = fill(
            PROMPTS[3].1,
            &[
                ("candidate", cand.clone()),
                (
                    "actions",
                    skills
                        .iter()
                        .map(|k| k.to_string())
                        .collect::<Vec<_>>()
                        .join("\n"),
                ),
                ("objects", objects_json.clone()),
            ],
        );
        let v = self.ask(Stage::Affordances, p)?;
        let Some(claimed) = v["affordances"].as_object() else {
            return Err(Rejection::new(
                Stage::Affordances,
                "no \"affordances\" object in the answer",
            ));
        };
        for (inst, list) in claimed {
            let Some(cat) = info.categories.get(inst) else {
                return Err(Rejection::new(
                    Stage::Affordances,
                    format!("'{inst}' is not in the scene"),
                ));
            };
            for a in list
                .as_array()
                .into_iter()
                .flatten()
                .filter_map(Value::as_str)
            {
                let ok =
                    affordance(a).is_some_and(|a| ClassInfo::of(cat).is_some_and(|c| c.affords(a)));
                if !ok {
                    return Err(Rejection::new(
                        Stage::Affordances,
                        format!("'{inst}' ({cat}) is not {a} by the class table"),
                    ));
                }
            }
        }
        for k in &skills {
            for (i, need) in needs(k) {
                let Some(arg) = k.args.get(i) else { continue };
                // Regions that are parts or sites of containers count as containers.
                if need == Affordance::Container && info.regions.contains_key(arg) {
                    continue;
                }
                let inst = owner(&info, arg);
                let cat = info.categories.get(&inst).cloned().unwrap_or_default();
                if !ClassInfo::of(&cat).is_some_and(|c| c.affords(need)) {
                    return Err(Rejection::new(
                        Stage::Affordances,
                        format!("{k}: '{inst}' ({cat}) is not {}", need.as_str()),
                    ));
                }
            }
        }

        // 5. Format verification: the final record.
        let plan = steps
            .iter()
            .zip(&skills)
            .enumerate()
            .map(|(i, (s, k))| format!("{}. {s} -> {k}", i + 1))
            .collect::<Vec<_>>()
            .join("\n");
        let p = fill(
            PROMPTS[4].1,
            &[
                ("candidate", cand),
                ("task_type", t.dir_name().into()),
                ("task", task.clone()),
                ("plan", plan),
            ],
        );
        let v = self.ask(Stage::FormatVerification, p)?;
        let bad = |m: String| Rejection::new(Stage::FormatVerification, m);
        let instruction = v["instruction"]
            .as_str()
            .unwrap_or(&task)
            .trim()
            .to_string();
        let goal =
            strings(&v, "goal").ok_or_else(|| bad("no \"goal\" list in the answer".into()))?;
        if goal.is_empty() {
            return Err(bad("an empty goal".into()));
        }
        for g in &goal {
            let inner = g.trim().strip_prefix('(').and_then(|x| x.strip_suffix(')'));
            let words: Vec<&str> = inner
                .map(|x| x.split_whitespace().collect())
                .unwrap_or_default();
            let p = Predicate::from_words(&words).map_err(|e| bad(format!("goal '{g}': {e}")))?;
            if let Some(a) = p.args().iter().find(|a| !info.knows(a)) {
                return Err(bad(format!(
                    "goal '{g}' names '{a}', which the scene lacks"
                )));
            }
        }
        let mut place = Vec::new();
        let mut hidden = Vec::new();
        for h in v["hidden"].as_array().into_iter().flatten() {
            let (Some(o), Some(c)) = (h["object"].as_str(), h["container"].as_str()) else {
                return Err(bad(format!(
                    "hidden entry {h} lacks \"object\" or \"container\""
                )));
            };
            if !info.is_object(o) {
                return Err(bad(format!(
                    "hidden object '{o}' is not a movable object of the scene"
                )));
            }
            if info.regions.get(c).is_none_or(|r| r.enclosed_by.is_none()) {
                return Err(bad(format!("'{c}' is not a region a closed part encloses")));
            }
            place.push((o.to_string(), c.to_string()));
            hidden.push(o.to_string());
        }
        if needs_hidden(t) && hidden.is_empty() {
            return Err(bad(format!("a {t} task needs a hidden object")));
        }
        // The first opening of the hidden object's container is a search for memory exploration
        // and Mix.
        let mut explored = false;
        let draft_steps: Vec<(String, String, bool)> = steps
            .iter()
            .zip(&skills)
            .map(|(s, k)| {
                let explore = matches!(t, TaskType::MemoryExploration | TaskType::Mix)
                    && !explored
                    && k.action == ActionType::Open
                    && place.iter().any(|(_, c)| {
                        info.regions.get(c).and_then(|r| r.enclosed_by.as_deref())
                            == Some(k.args[0].as_str())
                    });
                explored |= explore;
                (s.clone(), k.to_string(), explore)
            })
            .collect();
        let hidden_refs: Vec<&str> = hidden.iter().map(String::as_str).collect();
        let mem = if needs_hidden(t) {
            let targets: Vec<&str> = s.drawers.iter().map(|(p, _)| *p).collect();
            memory(
                &hidden_refs,
                if t == TaskType::MemoryExecution {
                    &[]
                } else {
                    &targets
                },
                &[],
            )
        } else {
            cerebra_world::MemoryNotes::default()
        };
        let draft = Draft {
            id: id.clone(),
            task_type: t,
            scene: s.def,
            instruction,
            place,
            extra: vec![],
            goal,
            steps: draft_steps,
            disturbances: match t {
                TaskType::RandomDisturbance => paper_rd(1),
                TaskType::Mix => paper_rd(2),
                _ => vec![],
            },
            memory: mem,
            mismatch: t.is_mismatch().then_some(Mismatch::StepsDone { count: 1 }),
        };
        Ok(Candidate {
            id,
            seed: self.cfg.seed,
            index,
            scene: s.key,
            activities: vec!["llm"],
            draft,
        })
    }
}

fn needs_hidden(t: TaskType) -> bool {
    t.is_memory() || t == TaskType::Mix
}
