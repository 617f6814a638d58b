//! RoboCerebraBench case folders: import and export (docs/protocol.md §1).
//!
//! A case folder holds:
//! - `*.bddl` — the scene (the first match in name order is read, as RC's glob does);
//! - `goal.json` — `{ "<object id>": [item, ...] }` in either format: new items
//!   `{"state_pair": [verb, subj(, target)], "task_step": n}` or old items `[verb, subj(, target)]`
//!   (then `task_step` is the item's index in its list). Verbs are lower-cased. Key order and list order
//!   are kept; within an object the list order is the required completion order;
//! - `task_description.txt` — `Task: <instruction>`, then per step `Step: <text>` followed by the
//!   next non-blank line `[start, end]` (the anchor frames) and optionally `Related Objects: a, b`;
//! - `task_description.json` — `[{"step": "Step: <text>", "object": "<name>", ...}]`;
//! - `demo.hdf5` — the demonstration (`data/demo_1/states`, `data/demo_1/actions`, see
//!   [`crate::demo`]). When present it is read, and `states[start]` of every step is that step's
//!   anchor state ([`Task::anchor_states`]); when absent the anchors come from replaying the
//!   canonical plan symbolically. [`Task::anchor_source`] says which. A corrupt or truncated file,
//!   or one too short for the start frames, fails the import with an error naming the file and
//!   dataset.
//!
//! Export writes the same files plus `cerebra_task.json`, a sidecar with what the released layout has
//! no place for (task type, canonical skills, step modes, disturbances, memory notes, mismatch,
//! VideoQA). Import reads the standard files as the truth and fills the rest from the sidecar when it
//! exists, so a Cerebra task survives export → import unchanged.

use std::path::{Path, PathBuf};

use serde::de::{MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::Value;

use crate::demo::DEMO_FILE;
use crate::error::TaskError;
use crate::predicate::Predicate;
use crate::scene::Scene;
use crate::skill::{ActionType, Skill};
use crate::spec::{Anchor, Step, StepGoal, StepMode, TASK_SCHEMA, Task, TaskSpec, TaskType};

/// The sidecar file name.
pub const SIDECAR: &str = "cerebra_task.json";

/// One goal.json item, resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GoalJsonItem {
    /// The goal key.
    pub object: String,
    /// The predicate.
    pub pred: Predicate,
    /// The 0-based step.
    pub task_step: usize,
}

/// A parsed `task_description.txt`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Description {
    /// The first `Task:` line.
    pub task: Option<String>,
    /// Steps: text, anchor (if its bracket line was present), related objects.
    pub steps: Vec<(String, Option<Anchor>, Vec<String>)>,
    /// Steps without a bracket line (1-based line numbers of their `Step` lines).
    pub missing_brackets: Vec<u32>,
}

/// What [`import`] returns: the task and the non-fatal problems met.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The task.
    pub task: Task,
    /// Problems that RC would pass over silently (dropped goal items, missing brackets, ...).
    pub warnings: Vec<TaskError>,
    /// goal.json is in the old list format, whose steps are item indices (RC's attribution), so
    /// the steps' goals need not follow the canonical plan.
    pub index_steps: bool,
}

struct Ordered(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Ordered {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object keyed by object id")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Ordered, A::Error> {
                let mut v = Vec::new();
                while let Some((k, val)) = m.next_entry::<String, Value>()? {
                    v.push((k, val));
                }
                Ok(Ordered(v))
            }
        }
        d.deserialize_map(V)
    }
}

fn line_of(text: &str, needle: &str) -> Option<u32> {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i as u32 + 1)
}

/// Parses `goal.json` text (either format).
///
/// # Errors
/// [`TaskError`] with the line for JSON syntax errors and a wrong top-level shape. Items with the
/// wrong number of words, or unknown verbs, come back in the warnings (RC drops them).
pub fn parse_goal_json(
    path: &Path,
    text: &str,
) -> Result<(Vec<GoalJsonItem>, Vec<TaskError>), TaskError> {
    parse_goal_items(path, text).map(|(items, warnings, _)| (items, warnings))
}

/// [`parse_goal_json`], and whether any item is in the old list format.
fn parse_goal_items(
    path: &Path,
    text: &str,
) -> Result<(Vec<GoalJsonItem>, Vec<TaskError>, bool), TaskError> {
    let map: Ordered = serde_json::from_str(text)
        .map_err(|e| TaskError::at(path, e.line() as u32, format!("goal.json: {e}")))?;
    let mut items = Vec::new();
    let mut warnings = Vec::new();
    let mut listed = 0;
    for (key, val) in map.0 {
        let line = line_of(text, &format!("\"{key}\""));
        let at = |m: String| TaskError {
            path: path.to_path_buf(),
            line,
            message: m,
        };
        let list = val
            .as_array()
            .ok_or_else(|| at(format!("'{key}' must map to a list of goal items")))?;
        for (i, it) in list.iter().enumerate() {
            let (pair, step) = match it {
                Value::Object(o) => {
                    let pair = o
                        .get("state_pair")
                        .and_then(Value::as_array)
                        .ok_or_else(|| {
                            at(format!("'{key}' item {}: no \"state_pair\" list", i + 1))
                        })?;
                    let step = o.get("task_step").and_then(Value::as_u64).ok_or_else(|| {
                        at(format!(
                            "'{key}' item {}: \"task_step\" must be a non-negative integer",
                            i + 1
                        ))
                    })?;
                    (pair.clone(), step as usize)
                }
                Value::Array(a) => {
                    listed += 1;
                    (a.clone(), i)
                }
                _ => {
                    return Err(at(format!(
                        "'{key}' item {} is neither an object nor a list",
                        i + 1
                    )));
                }
            };
            let words: Option<Vec<String>> = pair
                .iter()
                .map(|w| w.as_str().map(str::to_lowercase))
                .collect();
            let Some(words) = words else {
                warnings.push(at(format!(
                    "'{key}' item {}: state_pair holds a non-string; dropped",
                    i + 1
                )));
                continue;
            };
            if words.len() != 2 && words.len() != 3 {
                warnings.push(at(format!(
                    "'{key}' item {}: {} words (2 or 3 expected); dropped as RC does",
                    i + 1,
                    words.len()
                )));
                continue;
            }
            match Predicate::from_words(&words) {
                Ok(pred) => items.push(GoalJsonItem {
                    object: key.clone(),
                    pred,
                    task_step: step,
                }),
                Err(e) => {
                    warnings.push(at(format!("'{key}' item {}: {}; dropped", i + 1, e.reason)))
                }
            }
        }
    }
    if listed > 0 {
        warnings.push(TaskError::at(
            path,
            1,
            format!(
                "{listed} goal item(s) in the old list format: the released evaluator gives item k \
                 of each object the step k, an attribution the canonical plan cannot be replayed \
                 against symbolically"
            ),
        ));
    }
    Ok((items, warnings, listed > 0))
}

/// Writes `goal.json` in the new format, keys in first-appearance order.
pub fn write_goal_json(task: &Task) -> String {
    let entries = task.goal_entries();
    let mut out = String::from("{\n");
    for (i, e) in entries.iter().enumerate() {
        out.push_str(&format!("  {}: [\n", Value::String(e.object.clone())));
        for (k, it) in e.items.iter().enumerate() {
            let pair = serde_json::to_string(&it.pred.words()).unwrap_or_default();
            out.push_str(&format!(
                "    {{\"state_pair\": {pair}, \"task_step\": {}}}{}\n",
                it.step,
                if k + 1 < e.items.len() { "," } else { "" }
            ));
        }
        out.push_str(&format!(
            "  ]{}\n",
            if i + 1 < entries.len() { "," } else { "" }
        ));
    }
    out.push_str("}\n");
    out
}

/// Parses `task_description.txt` with RC's grammar (`utils.py:parse_task_description`).
pub fn parse_description(text: &str) -> Description {
    let lines: Vec<(u32, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i as u32 + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let mut d = Description::default();
    let mut i = 0;
    while i < lines.len() {
        let (n, l) = lines[i];
        if l.starts_with("Task:") {
            if d.task.is_none() {
                d.task = Some(
                    l.split_once(':')
                        .map(|x| x.1)
                        .unwrap_or("")
                        .trim()
                        .to_string(),
                );
            }
        } else if l.starts_with("Step") {
            let desc = l
                .split_once(':')
                .map(|x| x.1)
                .unwrap_or("")
                .trim()
                .to_string();
            let anchor = lines.get(i + 1).and_then(|(_, nx)| parse_bracket(nx));
            if anchor.is_some() {
                i += 1;
            } else {
                d.missing_brackets.push(n);
            }
            let mut related = Vec::new();
            if let Some((_, nx)) = lines.get(i + 1)
                && let Some(rest) = nx.strip_prefix("Related Objects:")
            {
                related = rest
                    .split(',')
                    .map(|s| s.trim().to_string())
                    .filter(|s| !s.is_empty())
                    .collect();
                i += 1;
            }
            d.steps.push((desc, anchor, related));
        }
        i += 1;
    }
    d
}

fn parse_bracket(l: &str) -> Option<Anchor> {
    let rest = l.strip_prefix('[')?;
    let close = rest.find(']')?;
    let mut it = rest[..close].split(',').map(str::trim);
    let a = it.next()?.parse().ok()?;
    let b = it.next()?.parse().ok()?;
    if it.next().is_some() {
        return None;
    }
    Some(Anchor { start: a, end: b })
}

/// Writes `task_description.txt`. Steps without anchors get `[150·s, 150·(s+1)]`, the released
/// evaluator's segment length, so the file stays loadable by it.
pub fn write_description(task: &Task) -> String {
    let mut out = format!("Task: {}\n", task.spec.instruction);
    for (s, step) in task.spec.steps.iter().enumerate() {
        let a = task.spec.anchors.get(s).copied().unwrap_or(Anchor {
            start: 150 * s as u64,
            end: 150 * (s as u64 + 1),
        });
        out.push_str(&format!(
            "Step: {}\n[{}, {}]\n",
            step.instruction, a.start, a.end
        ));
        if !step.related_objects.is_empty() {
            out.push_str(&format!(
                "Related Objects: {}\n",
                step.related_objects.join(", ")
            ));
        }
    }
    out
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct DescJson {
    step: String,
    #[serde(default)]
    object: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    skill: Option<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    related_objects: Vec<String>,
}

/// The longest instruction part of an exported BDDL file name (prefix and extension add at most 28
/// bytes to it).
const MAX_NAME: usize = 220;

/// The BDDL file-name prefix RoboCerebra uses for a problem class.
pub fn scene_prefix(problem: &str) -> &'static str {
    if problem.contains("coffee") {
        "COFFEE_TABLESCENE_"
    } else if problem.contains("study") {
        "STUDY_TABLESCENE_"
    } else if problem.contains("living") {
        "LIVING_ROOM_TABLESCENE_"
    } else {
        "KITCHEN_TABLESCENE_"
    }
}

/// Writes a task as a RoboCerebraBench case folder (plus the sidecar), with `demo.hdf5` when the
/// task has a demonstration.
///
/// # Errors
/// I/O errors.
pub fn export(task: &Task, dir: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let name: String = task
        .spec
        .instruction
        .to_lowercase()
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect::<String>()
        .split('_')
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("_");
    // File names are limited to 255 bytes: a long instruction is cut at a word boundary.
    let name = if name.len() > MAX_NAME {
        let cut = name[..MAX_NAME].rfind('_').unwrap_or(MAX_NAME);
        name[..cut].to_string()
    } else {
        name
    };
    let bddl = dir.join(format!(
        "{}{}.bddl",
        scene_prefix(&task.scene.problem),
        name
    ));
    std::fs::write(&bddl, &task.bddl)?;
    std::fs::write(dir.join("goal.json"), write_goal_json(task))?;
    std::fs::write(dir.join("task_description.txt"), write_description(task))?;
    let desc: Vec<DescJson> = task
        .spec
        .steps
        .iter()
        .map(|s| DescJson {
            step: format!("Step: {}", s.instruction),
            object: s
                .related_objects
                .first()
                .and_then(|o| task.info.categories.get(o).cloned())
                .unwrap_or_default(),
            skill: Some(s.skill.to_string()),
            related_objects: s.related_objects.clone(),
        })
        .collect();
    let mut j = serde_json::to_string_pretty(&desc).map_err(std::io::Error::other)?;
    j.push('\n');
    std::fs::write(dir.join("task_description.json"), j)?;
    task.write_demo(dir)?;
    let mut side = task.spec.clone();
    side.scene = bddl
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut j = serde_json::to_string_pretty(&side).map_err(std::io::Error::other)?;
    j.push('\n');
    std::fs::write(dir.join(SIDECAR), j)?;
    Ok(bddl)
}

/// Whether `dir` looks like a case folder (a `goal.json` and a `*.bddl`).
pub fn is_case_folder(dir: &Path) -> bool {
    dir.join("goal.json").is_file() && first_bddl(dir).is_some()
}

fn first_bddl(dir: &Path) -> Option<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "bddl"))
        .collect();
    v.sort();
    v.into_iter().next()
}

fn read(path: &Path) -> Result<String, TaskError> {
    std::fs::read_to_string(path).map_err(|e| TaskError::new(path, format!("cannot read: {e}")))
}

/// Reads a case folder. The task type comes from `task_type`, else the folder the case sits in
/// (`Ideal/`, `Memory_Exploration/`, `Memory_Execution/`, `Random_Disturbance/`,
/// `Observation_Mismatching/`, `Mix/`: RC's layout), else the sidecar, else Ideal; the type's
/// released flags are then set ([`apply_released_flags`]), and memory and Mix cases without
/// annotated hidden objects hide what sits inside closed containers at the start.
///
/// # Errors
/// [`TaskError`] naming the file (and line) for missing or broken files and undeclared names.
pub fn import(dir: &Path, task_type: Option<TaskType>) -> Result<Imported, TaskError> {
    let bddl_path =
        first_bddl(dir).ok_or_else(|| TaskError::new(dir, "no *.bddl file in the case folder"))?;
    let bddl = read(&bddl_path)?;
    let scene = Scene::parse(&bddl).map_err(|e| TaskError::new(&bddl_path, e.to_string()))?;
    let goal_path = dir.join("goal.json");
    let goal_text = read(&goal_path)?;
    let (items, mut warnings, index_steps) = parse_goal_items(&goal_path, &goal_text)?;
    let desc_path = dir.join("task_description.txt");
    let desc = parse_description(&read(&desc_path)?);
    for l in &desc.missing_brackets {
        warnings.push(TaskError::at(
            &desc_path,
            *l,
            "step has no [start, end] line; it gets no anchor",
        ));
    }
    let side_path = dir.join(SIDECAR);
    let side: Option<TaskSpec> = if side_path.is_file() {
        let t = read(&side_path)?;
        Some(
            serde_json::from_str(&t)
                .map_err(|e| TaskError::at(&side_path, e.line() as u32, e.to_string()))?,
        )
    } else {
        None
    };
    let json_path = dir.join("task_description.json");
    let desc_json: Vec<DescJson> = if json_path.is_file() {
        let t = read(&json_path)?;
        serde_json::from_str(&t)
            .map_err(|e| TaskError::at(&json_path, e.line() as u32, e.to_string()))?
    } else {
        Vec::new()
    };
    let info = crate::state::SceneInfo::new(&scene);
    let mut implied: Vec<String> = Vec::new();
    for it in &items {
        for a in it.pred.args() {
            if !info.knows(a)
                && let Some(owner) = info.site_owner(a)
            {
                // RC's evaluator looks the site up in the simulator, so a site of a scene object
                // counts although the BDDL never declares it (`flat_stove_1_cook_region`).
                if !implied.iter().any(|r| r == a) {
                    warnings.push(TaskError {
                        path: goal_path.clone(),
                        line: line_of(&goal_text, &format!("\"{a}\"")),
                        message: format!(
                            "goal for '{}' names '{a}', which {} does not declare; it is \
                             evaluated against the site of '{owner}' of that name, as the released \
                             evaluator does",
                            it.object,
                            bddl_path.file_name().unwrap_or_default().to_string_lossy()
                        ),
                    });
                    implied.push(a.to_string());
                }
                continue;
            }
            if !info.knows(a) {
                return Err(TaskError {
                    path: goal_path.clone(),
                    line: line_of(&goal_text, &format!("\"{a}\"")),
                    message: format!(
                        "goal for '{}' names '{a}', which {} does not declare",
                        it.object,
                        bddl_path.file_name().unwrap_or_default().to_string_lossy()
                    ),
                });
            }
        }
        if it.task_step >= desc.steps.len() {
            return Err(TaskError {
                path: goal_path.clone(),
                line: line_of(&goal_text, &format!("\"{}\"", it.object)),
                message: format!(
                    "goal {} of '{}' has task_step {}, but task_description.txt has {} steps",
                    it.pred,
                    it.object,
                    it.task_step,
                    desc.steps.len()
                ),
            });
        }
    }
    let resolve = |name: &str| -> String {
        let n = name.trim().to_lowercase().replace(' ', "_");
        if info.knows(&n) {
            return n;
        }
        // A step's related object may be a fixture ("Turn on the flat stove").
        info.objects
            .iter()
            .chain(&info.fixtures)
            .find(|o| info.categories.get(*o).is_some_and(|c| *c == n))
            .cloned()
            .unwrap_or(n)
    };
    let mut steps = Vec::new();
    for (s, (text, _, related)) in desc.steps.iter().enumerate() {
        let goals: Vec<StepGoal> = items
            .iter()
            .filter(|i| i.task_step == s)
            .map(|i| StepGoal {
                object: i.object.clone(),
                pred: i.pred.clone(),
            })
            .collect();
        let side_step = side.as_ref().and_then(|sp| sp.steps.get(s));
        let skill = side_step
            .map(|st| st.skill.clone())
            .or_else(|| {
                desc_json
                    .iter()
                    .find(|d| d.step == format!("Step: {text}"))
                    .and_then(|d| d.skill.as_deref())
                    .and_then(|k| Skill::parse(k).ok())
            })
            .or_else(|| {
                let skill = infer_skill(&goals, &info)?;
                Some(leave_after_pour(skill, text, (&goals[0].object, s), &items, &info))
            })
            .map(Ok)
            // No goal.json entry and no recorded skill: ground the step's own text.
            .unwrap_or_else(|| crate::ground(text, &info))
            .map_err(|e| {
                TaskError::new(
                    &desc_path,
                    format!(
                        "step {} ('{text}'): no goal or recorded skill, and the text does not ground: {}",
                        s + 1,
                        e.reason
                    ),
                )
            })?;
        let mut related: Vec<String> = related.iter().map(|r| resolve(r)).collect();
        if related.is_empty()
            && let Some(d) = desc_json.iter().find(|d| d.step == format!("Step: {text}"))
        {
            related = if d.related_objects.is_empty() {
                if d.object.is_empty() {
                    vec![]
                } else {
                    vec![resolve(&d.object)]
                }
            } else {
                d.related_objects.clone()
            };
        }
        steps.push(Step {
            instruction: text.clone(),
            skill,
            goals,
            related_objects: related,
            mode: side_step.map(|st| st.mode).unwrap_or(StepMode::Execute),
        });
    }
    // The released evaluator knows a case's type only from the folder it sits in.
    let folder_type = dir.parent().and_then(|p| p.file_name()).and_then(|n| {
        let n = n.to_string_lossy();
        TaskType::ALL.into_iter().find(|t| t.dir_name() == n)
    });
    let anchors: Vec<Anchor> = desc.steps.iter().filter_map(|s| s.1).collect();
    let spec = TaskSpec {
        schema: TASK_SCHEMA.into(),
        // RC names a case by its folder (`Ideal/case1`); the sidecar's id is a fallback only.
        id: dir
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .filter(|n| !n.is_empty())
            .or_else(|| side.as_ref().map(|s| s.id.clone()))
            .unwrap_or_default(),
        task_type: task_type
            .or(folder_type)
            .or(side.as_ref().map(|s| s.task_type))
            .unwrap_or(TaskType::Ideal),
        instruction: desc.task.clone().unwrap_or_else(|| scene.language.clone()),
        scene: bddl_path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        steps,
        disturbances: side
            .as_ref()
            .map(|s| s.disturbances.clone())
            .unwrap_or_default(),
        memory: side.as_ref().map(|s| s.memory.clone()).unwrap_or_default(),
        mismatch: side.as_ref().and_then(|s| s.mismatch.clone()),
        videoqa: side.as_ref().map(|s| s.videoqa.clone()).unwrap_or_default(),
        anchors: if anchors.len() == desc.steps.len() {
            anchors
        } else {
            Vec::new()
        },
    };
    let mut spec = spec;
    apply_released_flags(&mut spec);
    let mut task = Task::from_parts(spec, bddl, dir)?;
    if task.spec.memory.hidden_objects.is_empty()
        && (task.spec.task_type.is_memory() || task.spec.task_type == TaskType::Mix)
    {
        task.spec.memory.hidden_objects = task.hidden_at_start();
    }
    task.attach_demo(dir)?;
    if task.demo.is_some() && task.spec.anchors.is_empty() {
        warnings.push(TaskError::new(
            dir.join(DEMO_FILE),
            "the steps have no [start, end] frames, so its states are not used as anchors",
        ));
    }
    Ok(Imported {
        task,
        warnings,
        index_steps,
    })
}

/// Sets what the released evaluator switches on per task type (`eval_robocerebra`'s hard-coded
/// flags, docs/protocol.md §2.1): Random Disturbance moves from segment 1 (`dynamic`),
/// Observation Mismatching's one-step lag (`dynamic_shift_description`), both for Mix (whose first
/// move falls in segment 2, the first teleported one). Every other type gets neither. Scripted
/// events tied to steps (a cue hidden after a step) are Cerebra's own and are kept.
pub fn apply_released_flags(spec: &mut TaskSpec) {
    use crate::spec::{Disturbance, Mismatch, SceneEvent, Trigger, Who};
    let ty = spec.task_type;
    spec.disturbances
        .retain(|d| !matches!(d.when, Trigger::EverySegment { .. }));
    let from = match ty {
        TaskType::RandomDisturbance => Some(1),
        TaskType::Mix => Some(2),
        _ => None,
    };
    if let Some(from) = from {
        spec.disturbances.push(Disturbance {
            when: Trigger::EverySegment { from },
            event: SceneEvent::Displace {
                who: Who::Either { p_related: 0.5 },
            },
        });
    }
    spec.mismatch = ty.is_mismatch().then_some(Mismatch::StepsDone { count: 1 });
}

/// A pour that ends its object's goal chain, on a step that says to put the object there ("Place
/// cream cheese into white bowl" over `pour cream_cheese_1 white_bowl_1`, with the next step picking
/// something else), leaves the object in the target: its skill is the step's own place. A pour
/// followed by more goals of the object (the put-back of `pick → pour → in table`) keeps it in hand.
fn leave_after_pour(
    skill: Skill,
    text: &str,
    (key, step): (&str, usize),
    items: &[GoalJsonItem],
    info: &crate::state::SceneInfo,
) -> Skill {
    if skill.action != ActionType::Pour
        || items.iter().any(|i| i.object == key && i.task_step > step)
    {
        return skill;
    }
    let (obj, target) = (skill.object(), skill.target().unwrap_or_default());
    match crate::ground(text, info) {
        Ok(placed)
            if matches!(
                placed.action,
                ActionType::PlaceIn | ActionType::PlaceOn | ActionType::Stack
            ) && placed.object() == obj
                && (placed.target() == Some(target)
                    || info
                        .regions
                        .get(placed.target().unwrap_or_default())
                        .is_some_and(|r| r.target == target)) =>
        {
            // Set into a bowl is set on it: an object has no region to be in.
            if info.is_object(placed.target().unwrap_or_default()) {
                Skill::new(ActionType::Stack, &[obj, target]).unwrap_or(placed)
            } else {
                placed
            }
        }
        _ => skill,
    }
}

/// The canonical skill that makes a step's first goal true.
pub fn infer_skill(goals: &[StepGoal], info: &crate::state::SceneInfo) -> Option<Skill> {
    let g = goals.first()?;
    let mk = |a: ActionType, args: &[&str]| Skill::new(a, args).ok();
    match &g.pred {
        Predicate::Pick(a) => mk(ActionType::Pick, &[a]),
        Predicate::In(a, b) => mk(ActionType::PlaceIn, &[a, b]),
        Predicate::On(a, b) if info.is_object(b) => mk(ActionType::Stack, &[a, b]),
        Predicate::On(a, b) => mk(ActionType::PlaceOn, &[a, b]),
        Predicate::Open(x) => mk(ActionType::Open, &[x]),
        Predicate::Close(x) => mk(ActionType::Close, &[x]),
        Predicate::TurnOn(x) => mk(ActionType::TurnOn, &[x]),
        Predicate::TurnOff(x) => mk(ActionType::TurnOff, &[x]),
        Predicate::Pour(a, b) => mk(ActionType::Pour, &[a, b]),
        Predicate::Up(a) => mk(ActionType::Lift, &[a]),
        Predicate::True | Predicate::False => None,
    }
}
