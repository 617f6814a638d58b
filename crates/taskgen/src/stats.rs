//! Suite statistics as RoboCerebra reports them: task count, steps per task, action-type counts and
//! distinct action categories per task.

use std::collections::BTreeMap;

use cerebra_world::{ActionType, Task};
use serde::{Deserialize, Serialize};

/// Statistics of a set of tasks.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SuiteStats {
    /// Tasks.
    pub count: usize,
    /// Tasks per type.
    pub per_type: BTreeMap<String, usize>,
    /// Mean steps per task.
    pub mean_steps: f64,
    /// Fewest steps.
    pub min_steps: usize,
    /// Most steps.
    pub max_steps: usize,
    /// Tasks per step count.
    pub steps_histogram: BTreeMap<usize, usize>,
    /// Steps per action type (all 12 listed).
    pub action_counts: BTreeMap<String, usize>,
    /// Mean distinct action types per task.
    pub mean_categories_per_task: f64,
    /// Tasks per scene problem class.
    pub per_problem: BTreeMap<String, usize>,
}

impl SuiteStats {
    /// The statistics of `tasks`.
    pub fn of(tasks: &[Task]) -> SuiteStats {
        let mut s = SuiteStats {
            count: tasks.len(),
            ..SuiteStats::default()
        };
        for a in ActionType::ALL {
            s.action_counts.insert(a.name().to_string(), 0);
        }
        if tasks.is_empty() {
            return s;
        }
        let mut steps = 0usize;
        let mut cats = 0usize;
        s.min_steps = usize::MAX;
        for t in tasks {
            let n = t.spec.steps.len();
            steps += n;
            s.min_steps = s.min_steps.min(n);
            s.max_steps = s.max_steps.max(n);
            *s.steps_histogram.entry(n).or_insert(0) += 1;
            *s.per_type
                .entry(t.spec.task_type.dir_name().to_string())
                .or_insert(0) += 1;
            *s.per_problem.entry(t.scene.problem.clone()).or_insert(0) += 1;
            for st in &t.spec.steps {
                *s.action_counts
                    .entry(st.skill.action.name().to_string())
                    .or_insert(0) += 1;
            }
            cats += t.action_categories().len();
        }
        s.mean_steps = steps as f64 / tasks.len() as f64;
        s.mean_categories_per_task = cats as f64 / tasks.len() as f64;
        s
    }

    /// A markdown summary.
    pub fn markdown(&self) -> String {
        let mut out = format!(
            "| tasks | mean steps | min | max | categories per task |\n|---:|---:|---:|---:|---:|\n| {} | {:.2} | {} | {} | {:.2} |\n\n",
            self.count,
            self.mean_steps,
            self.min_steps,
            self.max_steps,
            self.mean_categories_per_task
        );
        out.push_str("| action | steps |\n|---|---:|\n");
        for (a, n) in &self.action_counts {
            out.push_str(&format!("| {a} | {n} |\n"));
        }
        out.push_str("\n| type | tasks |\n|---|---:|\n");
        for (t, n) in &self.per_type {
            out.push_str(&format!("| {t} | {n} |\n"));
        }
        out.push_str("\n| problem class | tasks |\n|---|---:|\n");
        for (t, n) in &self.per_problem {
            out.push_str(&format!("| {t} | {n} |\n"));
        }
        out
    }
}
