//! `cerebra stats`: the suite statistics of the paper's Fig. 3 — the distribution of minimum
//! steps per task, the action-category frequencies, the number of action categories per task —
//! and, from a demonstration set, the distribution of trajectory lengths.
//!
//! A task's minimum steps are the steps of its ground-truth plan (`task.json`'s `steps`, the
//! shortest plan that reaches its key transitions); a step's action category is the
//! [`ActionType`] of its grounded skill. A suite laid out as `test/<TaskType>/<id>/` and
//! `train/<TaskType>/<id>/` is counted per split; tasks under any other first folder count as
//! unsplit.

use std::collections::BTreeMap;
use std::path::Path;

use cerebra_world::ActionType;
use serde::{Deserialize, Serialize};

use crate::DatasetError;
use crate::suite::Variant;

/// The schema tag of [`Stats`].
pub const STATS_SCHEMA: &str = "cerebra.stats/1";

/// One task's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskStat {
    /// The task folder relative to the suite.
    pub id: String,
    /// `test`, `train`, or `None`.
    pub split: Option<String>,
    /// The task type's folder name.
    pub task_type: String,
    /// GT plan steps.
    pub steps: usize,
    /// Distinct action categories among them.
    pub categories: usize,
}

/// Trajectory lengths of a demonstration set.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryStats {
    /// Finished attempts.
    pub attempts: usize,
    /// Successful ones (the lengths below are theirs).
    pub successful: usize,
    /// Mean frames of a successful trajectory.
    pub mean_frames: f64,
    /// Shortest.
    pub min_frames: usize,
    /// Longest.
    pub max_frames: usize,
    /// Every successful trajectory's frames, sorted.
    pub frames: Vec<usize>,
    /// Mean frames of a completed step, per action category.
    pub mean_step_frames: BTreeMap<String, f64>,
}

/// Suite statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// [`STATS_SCHEMA`].
    pub schema: String,
    /// The suite folder as given.
    pub suite: String,
    /// All tasks.
    pub tasks: usize,
    /// Tasks under `test/`.
    pub test_tasks: usize,
    /// Tasks under `train/`.
    pub train_tasks: usize,
    /// Tasks under neither.
    pub unsplit_tasks: usize,
    /// Mean GT plan steps per task.
    pub mean_steps: f64,
    /// Fewest.
    pub min_steps: usize,
    /// Most.
    pub max_steps: usize,
    /// Steps → tasks with that many.
    pub steps_histogram: BTreeMap<usize, usize>,
    /// Action category → steps of that category (all 12, zeros included).
    pub action_types: BTreeMap<String, usize>,
    /// Action categories per task → tasks.
    pub categories_histogram: BTreeMap<usize, usize>,
    /// Mean action categories per task.
    pub mean_categories: f64,
    /// Per task type: tasks and mean steps.
    pub per_type: BTreeMap<String, TypeStat>,
    /// Per task.
    pub per_task: Vec<TaskStat>,
    /// goal.json items by verb (`pick`, `in`, `pour`, ...), over every step's goals.
    #[serde(default)]
    pub goal_items: BTreeMap<String, usize>,
    /// Tasks per scene class (`coffee table`, `kitchen`, `study`, `living room`).
    #[serde(default)]
    pub scenes: BTreeMap<String, usize>,
    /// From a demonstration set, when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectories: Option<TrajectoryStats>,
}

/// Per task type.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TypeStat {
    /// Tasks.
    pub tasks: usize,
    /// Mean GT plan steps.
    pub mean_steps: f64,
}

/// Computes the statistics of `variants` (loaded from `suite`).
pub fn suite_stats(suite: &Path, variants: &[Variant]) -> Stats {
    let mut per_task = Vec::new();
    let mut goal_items: BTreeMap<String, usize> = BTreeMap::new();
    let mut scenes: BTreeMap<String, usize> = BTreeMap::new();
    let mut action_types: BTreeMap<String, usize> = ActionType::ALL
        .iter()
        .map(|a| (a.name().to_string(), 0))
        .collect();
    for v in variants {
        let split =
            v.id.split('/')
                .next()
                .filter(|s| *s == "test" || *s == "train")
                .map(str::to_string);
        for s in &v.task.spec.steps {
            *action_types
                .entry(s.skill.action.name().into())
                .or_default() += 1;
            for g in &s.goals {
                *goal_items.entry(g.pred.words()[0].clone()).or_default() += 1;
            }
        }
        *scenes
            .entry(scene_class(&v.task.scene.problem).into())
            .or_default() += 1;
        per_task.push(TaskStat {
            id: v.id.clone(),
            split,
            task_type: v.task.spec.task_type.dir_name().into(),
            steps: v.task.spec.steps.len(),
            categories: v.task.action_categories().len(),
        });
    }
    let n = per_task.len();
    let mean = |f: &dyn Fn(&TaskStat) -> usize| {
        per_task.iter().map(|t| f(t) as f64).sum::<f64>() / n.max(1) as f64
    };
    let mut steps_histogram = BTreeMap::new();
    let mut categories_histogram = BTreeMap::new();
    let mut per_type: BTreeMap<String, TypeStat> = BTreeMap::new();
    for t in &per_task {
        *steps_histogram.entry(t.steps).or_default() += 1;
        *categories_histogram.entry(t.categories).or_default() += 1;
        let e = per_type.entry(t.task_type.clone()).or_default();
        e.tasks += 1;
        e.mean_steps += t.steps as f64;
    }
    for e in per_type.values_mut() {
        e.mean_steps /= e.tasks.max(1) as f64;
    }
    let count = |s: &str| {
        per_task
            .iter()
            .filter(|t| t.split.as_deref() == Some(s))
            .count()
    };
    Stats {
        schema: STATS_SCHEMA.into(),
        suite: suite.display().to_string(),
        tasks: n,
        test_tasks: count("test"),
        train_tasks: count("train"),
        unsplit_tasks: per_task.iter().filter(|t| t.split.is_none()).count(),
        mean_steps: mean(&|t| t.steps),
        min_steps: per_task.iter().map(|t| t.steps).min().unwrap_or(0),
        max_steps: per_task.iter().map(|t| t.steps).max().unwrap_or(0),
        steps_histogram,
        action_types,
        categories_histogram,
        mean_categories: mean(&|t| t.categories),
        per_type,
        per_task,
        goal_items,
        scenes,
        trajectories: None,
    }
}

/// The scene class of a BDDL problem name.
fn scene_class(problem: &str) -> &str {
    let p = problem.to_lowercase();
    [
        ("coffee", "coffee table"),
        ("kitchen", "kitchen"),
        ("study", "study"),
        ("living", "living room"),
    ]
    .into_iter()
    .find(|(k, _)| p.contains(k))
    .map_or(problem, |(_, c)| c)
}

/// Published figures a suite is held against.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    /// Column name.
    pub name: &'static str,
    /// Tasks.
    pub tasks: Option<usize>,
    /// Mean steps per task.
    pub mean_steps: f64,
    /// Fewest and most steps (`None`: not given).
    pub steps: (usize, Option<usize>),
    /// Mean action categories per task.
    pub mean_categories: Option<f64>,
    /// goal.json items by verb.
    pub goal_items: &'static [(&'static str, usize)],
    /// Tasks per scene class.
    pub scenes: &'static [(&'static str, usize)],
}

/// The paper (Fig. 3): tasks of 2 to over 20 steps, mean 9.1, 3.5 action categories per task;
/// place, pick and pour the three most frequent primitives.
pub const PAPER: Reference = Reference {
    name: "paper",
    tasks: None,
    mean_steps: 9.1,
    steps: (2, None),
    mean_categories: Some(3.5),
    goal_items: &[],
    scenes: &[],
};

/// RoboCerebraBench as released (60 case folders; docs/protocol.md, Appendix C): 557
/// goal.json items, substeps 4 to 15 (mean 9.4), 55 coffee-table and 5 kitchen cases. Its action
/// categories per task are counted as this crate counts a suite's: the distinct skills of each
/// case's steps once `task import` has read them (case folders written from the public case
/// catalog's step texts give 4.05; the paper's 3.5 counts its own way).
pub const RELEASED: Reference = Reference {
    name: "RoboCerebraBench",
    tasks: Some(60),
    mean_steps: 9.4,
    steps: (4, Some(15)),
    mean_categories: Some(4.05),
    goal_items: &[
        ("pick", 199),
        ("in", 163),
        ("pour", 97),
        ("open", 61),
        ("close", 15),
        ("on", 15),
        ("turnon", 7),
    ],
    scenes: &[("coffee table", 55), ("kitchen", 5), ("study", 0)],
};

/// The comparison table: the suite beside [`PAPER`] and [`RELEASED`].
fn comparison(s: &Stats) -> Table {
    let refs = [PAPER, RELEASED];
    let dash = || "–".to_string();
    let total_items: usize = s.goal_items.values().sum();
    let share = |n: usize, of: usize| format!("{:.1}", 100.0 * n as f64 / of.max(1) as f64);
    let row = |name: &str, ours: String, theirs: &dyn Fn(&Reference) -> String| {
        let mut r = vec![name.to_string(), ours];
        r.extend(refs.iter().map(theirs));
        r
    };
    let mut out = vec![
        row("tasks", s.tasks.to_string(), &|r| {
            r.tasks.map_or_else(dash, |n| n.to_string())
        }),
        row("mean steps", format!("{:.2}", s.mean_steps), &|r| {
            format!("{:.1}", r.mean_steps)
        }),
        row(
            "fewest / most steps",
            format!("{} / {}", s.min_steps, s.max_steps),
            &|r| match r.steps.1 {
                Some(m) => format!("{} / {m}", r.steps.0),
                None => format!("{} / over 20", r.steps.0),
            },
        ),
        row(
            "mean action categories per task",
            format!("{:.2}", s.mean_categories),
            &|r| r.mean_categories.map_or_else(dash, |c| format!("{c:.2}")),
        ),
    ];
    for scene in ["coffee table", "kitchen", "study", "living room"] {
        out.push(row(
            &format!("tasks: {scene}"),
            s.scenes.get(scene).copied().unwrap_or(0).to_string(),
            &|r| {
                r.scenes
                    .iter()
                    .find(|(k, _)| *k == scene)
                    .map_or_else(dash, |(_, n)| n.to_string())
            },
        ));
    }
    out.push(row("goal items", total_items.to_string(), &|r| {
        let n: usize = r.goal_items.iter().map(|(_, n)| n).sum();
        if n == 0 { dash() } else { n.to_string() }
    }));
    for verb in ["pick", "in", "pour", "open", "close", "on", "turnon"] {
        out.push(row(
            &format!("{verb} items, % of goal items"),
            share(s.goal_items.get(verb).copied().unwrap_or(0), total_items),
            &|r| {
                let n: usize = r.goal_items.iter().map(|(_, n)| n).sum();
                r.goal_items
                    .iter()
                    .find(|(k, _)| *k == verb)
                    .map_or_else(dash, |(_, c)| share(*c, n))
            },
        ));
    }
    Table {
        title: "Beside the paper and RoboCerebraBench as released".into(),
        header: std::iter::once("figure".to_string())
            .chain(std::iter::once("this suite".to_string()))
            .chain(refs.iter().map(|r| r.name.to_string()))
            .collect(),
        rows: out,
    }
}

/// The trajectory statistics of a demonstration set.
///
/// # Errors
/// [`DatasetError`] naming a record that cannot be read.
pub fn trajectory_stats(demos: &Path) -> Result<TrajectoryStats, DatasetError> {
    let all = crate::collect::finished(demos)?;
    let mut frames: Vec<usize> = all
        .iter()
        .filter(|(_, t)| t.success)
        .map(|(_, t)| t.frames)
        .collect();
    frames.sort_unstable();
    let mut per: BTreeMap<String, (f64, usize)> = BTreeMap::new();
    for (_, t) in &all {
        for s in t.steps.iter().filter(|s| s.ok) {
            let e = per.entry(s.action.clone()).or_default();
            e.0 += (s.end - s.start) as f64;
            e.1 += 1;
        }
    }
    Ok(TrajectoryStats {
        attempts: all.len(),
        successful: frames.len(),
        mean_frames: frames.iter().sum::<usize>() as f64 / frames.len().max(1) as f64,
        min_frames: frames.first().copied().unwrap_or(0),
        max_frames: frames.last().copied().unwrap_or(0),
        frames,
        mean_step_frames: per
            .into_iter()
            .map(|(k, (s, n))| (k, s / n.max(1) as f64))
            .collect(),
    })
}

/// A table: a title, a header and rows of cells.
#[derive(Debug, Clone)]
pub struct Table {
    /// Title.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

/// The tables of a [`Stats`] (summary, steps, action categories, categories per task, per type,
/// and trajectory lengths when present).
pub fn tables(s: &Stats) -> Vec<Table> {
    let t = |title: &str, header: &[&str], rows: Vec<Vec<String>>| Table {
        title: title.into(),
        header: header.iter().map(|h| h.to_string()).collect(),
        rows,
    };
    let mut out = vec![
        t(
            "Summary",
            &["figure", "value"],
            vec![
                vec!["tasks".into(), s.tasks.to_string()],
                vec!["test tasks".into(), s.test_tasks.to_string()],
                vec!["train tasks".into(), s.train_tasks.to_string()],
                vec!["unsplit tasks".into(), s.unsplit_tasks.to_string()],
                vec!["mean steps".into(), format!("{:.2}", s.mean_steps)],
                vec![
                    "min / max steps".into(),
                    format!("{} / {}", s.min_steps, s.max_steps),
                ],
                vec![
                    "mean action categories per task".into(),
                    format!("{:.2}", s.mean_categories),
                ],
            ],
        ),
        t(
            "Minimum steps per task",
            &["steps", "tasks"],
            s.steps_histogram
                .iter()
                .map(|(k, v)| vec![k.to_string(), v.to_string()])
                .collect(),
        ),
        t(
            "Action-category frequencies",
            &["action", "steps", "share %"],
            {
                let total: usize = s.action_types.values().sum();
                ActionType::ALL
                    .iter()
                    .map(|a| {
                        let c = s.action_types.get(a.name()).copied().unwrap_or(0);
                        vec![
                            a.name().to_string(),
                            c.to_string(),
                            format!("{:.1}", 100.0 * c as f64 / total.max(1) as f64),
                        ]
                    })
                    .collect()
            },
        ),
        t(
            "Action categories per task",
            &["categories", "tasks"],
            s.categories_histogram
                .iter()
                .map(|(k, v)| vec![k.to_string(), v.to_string()])
                .collect(),
        ),
        t(
            "Per task type",
            &["task type", "tasks", "mean steps"],
            s.per_type
                .iter()
                .map(|(k, v)| {
                    vec![
                        k.clone(),
                        v.tasks.to_string(),
                        format!("{:.2}", v.mean_steps),
                    ]
                })
                .collect(),
        ),
    ];
    out.insert(1, comparison(s));
    if let Some(tr) = &s.trajectories {
        out.push(t(
            "Trajectory lengths (successful demonstrations, control steps at 20 Hz)",
            &["figure", "value"],
            vec![
                vec!["attempts".into(), tr.attempts.to_string()],
                vec!["successful".into(), tr.successful.to_string()],
                vec!["mean frames".into(), format!("{:.1}", tr.mean_frames)],
                vec![
                    "min / max frames".into(),
                    format!("{} / {}", tr.min_frames, tr.max_frames),
                ],
            ],
        ));
        out.push(t(
            "Mean frames of a completed step",
            &["action", "frames"],
            tr.mean_step_frames
                .iter()
                .map(|(k, v)| vec![k.clone(), format!("{v:.1}")])
                .collect(),
        ));
    }
    out
}

/// Markdown.
pub fn markdown(s: &Stats) -> String {
    let mut out = format!("# Suite statistics: `{}`\n", s.suite);
    for t in tables(s) {
        out.push_str(&format!(
            "\n## {}\n\n| {} |\n|",
            t.title,
            t.header.join(" | ")
        ));
        for (i, _) in t.header.iter().enumerate() {
            out.push_str(if i == 0 { "---|" } else { "---:|" });
        }
        out.push('\n');
        for r in &t.rows {
            out.push_str(&format!("| {} |\n", r.join(" | ")));
        }
    }
    out
}

/// CSV: one block per table, `table,<column>…` header, blank line between tables.
pub fn csv(s: &Stats) -> String {
    let q = |c: &str| {
        if c.contains([',', '"', '\n']) {
            format!("\"{}\"", c.replace('"', "\"\""))
        } else {
            c.to_string()
        }
    };
    let mut out = String::new();
    for t in tables(s) {
        if !out.is_empty() {
            out.push('\n');
        }
        out.push_str(&format!(
            "table,{}\n",
            t.header.iter().map(|h| q(h)).collect::<Vec<_>>().join(",")
        ));
        for r in &t.rows {
            out.push_str(&format!(
                "{},{}\n",
                q(&t.title),
                r.iter().map(|c| q(c)).collect::<Vec<_>>().join(",")
            ));
        }
    }
    out
}

/// LaTeX: one `tabular` (booktabs) per table.
pub fn latex(s: &Stats) -> String {
    let esc = |c: &str| {
        c.replace('\\', "\\textbackslash{}")
            .replace('_', "\\_")
            .replace('%', "\\%")
            .replace('&', "\\&")
            .replace('#', "\\#")
    };
    let mut out = String::new();
    for t in tables(s) {
        let cols = format!("l{}", "r".repeat(t.header.len().saturating_sub(1)));
        out.push_str(&format!(
            "% {}\n\\begin{{tabular}}{{{cols}}}\n\\toprule\n{} \\\\\n\\midrule\n",
            esc(&t.title),
            t.header
                .iter()
                .map(|h| esc(h))
                .collect::<Vec<_>>()
                .join(" & ")
        ));
        for r in &t.rows {
            out.push_str(&format!(
                "{} \\\\\n",
                r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" & ")
            ));
        }
        out.push_str("\\bottomrule\n\\end{tabular}\n\n");
    }
    out
}
