//! Metrics over episode records, per task type and overall, as the paper defines them.
//!
//! Rates are percentages, as the paper prints them. `docs/metrics.md` sets each one beside the
//! paper's formula and lists the deviations. Definitions (one episode = one trial of a task):
//!
//! - **SR** (Eq. 1): per episode, `credited / (total − excluded)`, the fraction of the task's key
//!   transitions (goal predicates) the agent completed; averaged over the trials of a task, then
//!   over tasks, so every task weighs the same. `excluded` are Observation Mismatching's skipped steps.
//! - **SR_pooled**: `Σ credited / Σ (total − excluded)` over episodes, the ratio RoboCerebra's
//!   released evaluator prints (`subtask_rate`); labelled separately.
//! - **SR_ci95**: Wilson 95 % interval around SR, taking the group's counted transitions as the
//!   number of trials.
//! - **success**: the share of episodes whose goal.json monitor ends `all_done` (the released
//!   evaluator's episode success; under anchor switching it is about the last segment), with its
//!   Wilson interval. **bddl_goal_success**: the share whose BDDL `:goal` holds at the end (over
//!   episodes of tasks that have one).
//! - **Acc_P** (Eq. 2): the mean over episodes of 1 when the plan equals the canonical steps as a
//!   sequence (same length, each entry equal after normalising case and spaces), else 0. Under
//!   anchor switching the plan is the first subgoal issued in each segment. **Acc_P_partial**: the
//!   positional partial credit `matches / K` (not a paper metric; labelled separately). Steps an
//!   Observation Mismatching scene has already done are left out of both sequences.
//! - **Len**: the mean number of subgoals emitted per episode; **η** = SR / Len (percent per subgoal).
//! - **Acc_C**: VideoQA action-completion accuracy, `Σ correct / Σ asked` over the binary questions
//!   generated from each episode's predicate log (plus authored ones), answered by the planner. On
//!   the symbolic backend this is a proxy (no frames; the planner answers from its own history).
//! - **SR_Exp**: SR over Memory Exploration episodes; **SR_Exp_only**: the share of those episodes in
//!   which every hidden object was found (seen); **η_Exp** (Appendix A.4): the mean over tasks of
//!   `Comp_Exp / |π_G|`, with `Comp_Exp = |π_G ∩ π_GT| / |π_GT|`, `π_G` the subgoals the planner
//!   emitted and `π_GT` the canonical (exploration) plan.
//! - **SR_Exe**: SR over Memory Execution episodes.
//! - **Acc_Dec**: over both memory types, the share of decisions that chose the oracle's mode
//!   (explore exactly when the current step involves a hidden object not yet seen) *and* addressed
//!   the right target (a search of a place worth searching; an action on the step's object).
//!   **Acc_Dec_mode**: the mode alone.
//! - **failures**: episodes that are not a whole-task success, attributed to the planner (wrong,
//!   missing or refused subgoals, planner errors, not recovering from a disturbance under HPE), the
//!   executor (System 1 failed a valid subgoal), a disturbance (not recovered where the protocol
//!   cannot replan: GT-plan, plan-once) or the input (the task could not run), by the first fault.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::episode::{Culprit, EpisodeRecord};
use cerebra_world::TaskType;

/// Wilson score interval at 95 % for `k` successes in `n` trials, in percent. `[0, 0]` when `n = 0`.
pub fn wilson95(k: f64, n: f64) -> [f64; 2] {
    if n <= 0.0 {
        return [0.0, 0.0];
    }
    let z = 1.959_963_984_540_054_f64;
    let p = k / n;
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * ((p * (1.0 - p) / n) + z * z / (4.0 * n * n)).sqrt() / d;
    [
        round2(100.0 * (c - h).max(0.0)),
        round2(100.0 * (c + h).min(1.0)),
    ]
}

fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// Failure counts by culprit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Failures {
    /// Attributed to the planner.
    pub planner: usize,
    /// Attributed to System 1.
    pub executor: usize,
    /// Broken input.
    pub input: usize,
    /// Disturbances not recovered where the protocol cannot replan.
    #[serde(default)]
    pub disturbance: usize,
    /// Interrupted by a policy server outside the benchmark (left out of every rate).
    #[serde(default)]
    pub infrastructure: usize,
}

/// The metrics of a group of episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct Rates {
    /// Episodes in the group.
    pub episodes: usize,
    /// Tasks in the group.
    pub tasks: usize,
    /// SR (Eq. 1), percent.
    pub SR: f64,
    /// Wilson 95 % interval around SR (counted transitions as trials), percent.
    pub SR_ci95: [f64; 2],
    /// The released evaluator's pooled ratio, percent.
    pub SR_pooled: f64,
    /// Whole-task success, percent.
    pub success: f64,
    /// Wilson 95 % interval of success, percent.
    pub success_ci95: [f64; 2],
    /// BDDL `:goal` success, percent (`null` when no task of the group has a `:goal`).
    pub bddl_goal_success: Option<f64>,
    /// Plan match accuracy (Eq. 2, exact sequence), percent.
    pub Acc_P: f64,
    /// Positional partial plan credit, percent (not a paper metric).
    pub Acc_P_partial: f64,
    /// Mean subgoals per episode.
    pub Len: f64,
    /// SR / Len.
    pub eta: f64,
    /// VideoQA accuracy, percent (`null` without questions).
    pub Acc_C: Option<f64>,
    /// Failure attribution.
    pub failures: Failures,
}

/// The memory metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct MemoryRates {
    /// SR over Memory Exploration.
    pub SR_Exp: Option<f64>,
    /// Share of Memory Exploration episodes that found every hidden object.
    pub SR_Exp_only: Option<f64>,
    /// Mean over Memory Exploration tasks of Comp_Exp / |π_G|, percent.
    pub eta_Exp: Option<f64>,
    /// SR over Memory Execution.
    pub SR_Exe: Option<f64>,
    /// Decision accuracy over the memory types (mode and target), percent.
    pub Acc_Dec: Option<f64>,
    /// Explore/execute mode accuracy alone, percent.
    pub Acc_Dec_mode: Option<f64>,
    /// Mean exploration subgoals per Memory Exploration episode.
    pub explore_actions: Option<f64>,
}

/// Computes the metrics of a group of records.
pub fn rates(records: &[&EpisodeRecord]) -> Rates {
    let n = records.len();
    let mut by_task: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for r in records {
        by_task.entry(&r.key.task).or_default().push(r.sr());
    }
    let sr = if by_task.is_empty() {
        0.0
    } else {
        by_task
            .values()
            .map(|v| v.iter().sum::<f64>() / v.len() as f64)
            .sum::<f64>()
            / by_task.len() as f64
    };
    let credited: f64 = records.iter().map(|r| r.credited as f64).sum();
    let counted: f64 = records
        .iter()
        .map(|r| r.total.saturating_sub(r.excluded) as f64)
        .sum();
    let succ = records.iter().filter(|r| r.success).count() as f64;
    let mean = |f: &dyn Fn(&EpisodeRecord) -> f64| {
        if n == 0 {
            0.0
        } else {
            records.iter().map(|r| f(r)).sum::<f64>() / n as f64
        }
    };
    let acc_p = mean(&|r| if r.plan_exact { 1.0 } else { 0.0 });
    let acc_p_partial = mean(&|r| {
        if r.plan_steps == 0 {
            0.0
        } else {
            r.plan_matches as f64 / r.plan_steps as f64
        }
    });
    let goal: Vec<bool> = records.iter().filter_map(|r| r.bddl_goal_success).collect();
    let len = mean(&|r| r.len as f64);
    let qa_c: usize = records.iter().map(|r| r.qa_correct).sum();
    let qa_t: usize = records.iter().map(|r| r.qa_total).sum();
    let mut failures = Failures::default();
    for r in records {
        match r.culprit {
            Some(Culprit::Planner) => failures.planner += 1,
            Some(Culprit::Executor) => failures.executor += 1,
            Some(Culprit::Input) => failures.input += 1,
            Some(Culprit::Disturbance) => failures.disturbance += 1,
            Some(Culprit::Infrastructure) => failures.infrastructure += 1,
            None => {}
        }
    }
    let sr100 = 100.0 * sr;
    Rates {
        episodes: n,
        tasks: by_task.len(),
        SR: round2(sr100),
        SR_ci95: wilson95(sr * counted, counted),
        SR_pooled: round2(if counted > 0.0 {
            100.0 * credited / counted
        } else {
            0.0
        }),
        success: round2(if n > 0 { 100.0 * succ / n as f64 } else { 0.0 }),
        success_ci95: wilson95(succ, n as f64),
        bddl_goal_success: (!goal.is_empty()).then(|| {
            round2(100.0 * goal.iter().filter(|g| **g).count() as f64 / goal.len() as f64)
        }),
        Acc_P: round2(100.0 * acc_p),
        Acc_P_partial: round2(100.0 * acc_p_partial),
        Len: round2(len),
        eta: round2(if len > 0.0 { sr100 / len } else { 0.0 }),
        Acc_C: (qa_t > 0).then(|| round2(100.0 * qa_c as f64 / qa_t as f64)),
        failures,
    }
}

/// Computes the memory metrics.
pub fn memory_rates(records: &[&EpisodeRecord]) -> MemoryRates {
    let exp: Vec<&EpisodeRecord> = records
        .iter()
        .copied()
        .filter(|r| r.key.task_type == TaskType::MemoryExploration)
        .collect();
    let exe: Vec<&EpisodeRecord> = records
        .iter()
        .copied()
        .filter(|r| r.key.task_type == TaskType::MemoryExecution)
        .collect();
    let mem: Vec<&EpisodeRecord> = records
        .iter()
        .copied()
        .filter(|r| r.key.task_type.is_memory())
        .collect();
    let re = (!exp.is_empty()).then(|| rates(&exp));
    let mut per_task: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for r in &exp {
        let comp = if r.canonical.is_empty() {
            0.0
        } else {
            r.plan_covered as f64 / r.canonical.len() as f64
        };
        let v = if r.len == 0 { 0.0 } else { comp / r.len as f64 };
        per_task.entry(&r.key.task).or_default().push(v);
    }
    let eta_exp = (!per_task.is_empty()).then(|| {
        round2(
            100.0
                * per_task
                    .values()
                    .map(|v| v.iter().sum::<f64>() / v.len() as f64)
                    .sum::<f64>()
                / per_task.len() as f64,
        )
    });
    let dm: usize = mem.iter().map(|r| r.decisions_mode_correct).sum();
    let dc: usize = mem.iter().map(|r| r.decisions_correct).sum();
    let dt: usize = mem.iter().map(|r| r.decisions_total).sum();
    MemoryRates {
        SR_Exp: re.as_ref().map(|r| r.SR),
        SR_Exp_only: (!exp.is_empty()).then(|| {
            round2(100.0 * exp.iter().filter(|r| r.found_hidden).count() as f64 / exp.len() as f64)
        }),
        eta_Exp: eta_exp,
        SR_Exe: (!exe.is_empty()).then(|| rates(&exe).SR),
        Acc_Dec: (dt > 0).then(|| round2(100.0 * dc as f64 / dt as f64)),
        Acc_Dec_mode: (dt > 0).then(|| round2(100.0 * dm as f64 / dt as f64)),
        explore_actions: (!exp.is_empty()).then(|| {
            round2(exp.iter().map(|r| r.explore_actions as f64).sum::<f64>() / exp.len() as f64)
        }),
    }
}

/// Metrics per task type (keys are the type directory names, in RoboCerebra's order).
pub fn by_type(records: &[EpisodeRecord]) -> BTreeMap<String, Rates> {
    let mut out = BTreeMap::new();
    for t in TaskType::ALL {
        let g: Vec<&EpisodeRecord> = records.iter().filter(|r| r.key.task_type == t).collect();
        if !g.is_empty() {
            out.insert(t.dir_name().to_string(), rates(&g));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // 8 of 10: the Wilson interval is about [49.0, 94.3].
        let [lo, hi] = wilson95(8.0, 10.0);
        assert!(
            (lo - 49.02).abs() < 0.05 && (hi - 94.33).abs() < 0.05,
            "{lo} {hi}"
        );
        assert_eq!(wilson95(0.0, 0.0), [0.0, 0.0]);
        let [lo, hi] = wilson95(10.0, 10.0);
        assert!(hi == 100.0 && lo > 69.0 && lo < 73.0, "{lo}");
    }
}

#[cfg(test)]
mod formula_tests {
    use super::*;
    use crate::episode::EpisodeKey;

    fn rec(task: &str, ty: TaskType, trial: u32) -> EpisodeRecord {
        let key = EpisodeKey {
            task: task.into(),
            task_type: ty,
            trial,
            seed: 0,
        };
        let mut r = EpisodeRecord::input_error(key, None, String::new());
        r.culprit = None;
        r.reason = None;
        r
    }

    fn planned(plan: &[&str], canonical: &[&str]) -> EpisodeRecord {
        let mut r = rec("t", TaskType::Ideal, 0);
        r.canonical = canonical.iter().map(|s| s.to_string()).collect();
        r.plan = plan.iter().map(|s| s.to_string()).collect();
        r.plan_steps = canonical.len();
        r.plan_matches = plan.iter().zip(canonical).filter(|(a, b)| a == b).count();
        r.plan_exact = plan == canonical;
        r
    }

    #[test]
    fn acc_p_is_the_exact_sequence_match_of_eq_2() {
        // Three episodes: an exact plan, the first half of it, and one with a single wrong step.
        let c = ["pick(a)", "place_in(a, r)", "pick(b)", "place_in(b, r)"];
        let exact = planned(&c, &c);
        let half = planned(&c[..2], &c);
        let one_off = planned(
            &["pick(a)", "place_in(a, r)", "pick(b)", "place_in(b, s)"],
            &c,
        );
        let r = rates(&[&exact, &half, &one_off]);
        // Eq. 2: 1 + 0 + 0 over 3 episodes.
        assert_eq!(r.Acc_P, 33.33);
        // Partial credit: (4/4 + 2/4 + 3/4) / 3 = 0.75.
        assert_eq!(r.Acc_P_partial, 75.0);
        // A truncated plan alone scores 0 under Eq. 2.
        assert_eq!(rates(&[&half]).Acc_P, 0.0);
    }

    #[test]
    fn eta_exp_is_comp_exp_over_plan_length_averaged_over_tasks() {
        // Task A, two trials: π_GT has 4 steps.
        //   trial 0 emits 5 subgoals covering all 4: Comp_Exp = 1, / |π_G| 5 = 0.2
        //   trial 1 emits 8 covering 2: Comp_Exp = 0.5, / 8 = 0.0625  -> task mean 0.13125
        // Task B, one trial: π_GT 2 steps, emits 2 covering 2: 1 / 2 = 0.5.
        // η_Exp = (0.13125 + 0.5) / 2 = 0.315625 -> 31.56 %.
        let mk = |task: &str, trial, canon: usize, len, covered| {
            let mut r = rec(task, TaskType::MemoryExploration, trial);
            r.canonical = (0..canon).map(|i| format!("s{i}")).collect();
            r.len = len;
            r.plan_covered = covered;
            r
        };
        let a0 = mk("A", 0, 4, 5, 4);
        let a1 = mk("A", 1, 4, 8, 2);
        let b0 = mk("B", 0, 2, 2, 2);
        let m = memory_rates(&[&a0, &a1, &b0]);
        assert_eq!(m.eta_Exp, Some(31.56));
        // Not SR_Exp / Len: these records credit nothing, so SR_Exp is 0 while η_Exp is not.
        assert_eq!(m.SR_Exp, Some(0.0));
    }

    #[test]
    fn acc_dec_needs_the_target_as_well_as_the_mode() {
        // 10 decisions: 9 with the right mode, 6 of them with the right target as well.
        let mut r = rec("A", TaskType::MemoryExecution, 0);
        r.decisions_total = 10;
        r.decisions_mode_correct = 9;
        r.decisions_correct = 6;
        let mut s = rec("B", TaskType::MemoryExploration, 0);
        s.decisions_total = 2;
        s.decisions_mode_correct = 2;
        s.decisions_correct = 2;
        let m = memory_rates(&[&r, &s]);
        assert_eq!(m.Acc_Dec, Some(round2(100.0 * 8.0 / 12.0)));
        assert_eq!(m.Acc_Dec_mode, Some(round2(100.0 * 11.0 / 12.0)));
        // Other types do not enter.
        let mut i = rec("C", TaskType::Ideal, 0);
        i.decisions_total = 5;
        assert_eq!(memory_rates(&[&i]).Acc_Dec, None);
    }

    #[test]
    fn success_and_bddl_goal_success_are_separate() {
        let mut a = rec("A", TaskType::Ideal, 0);
        a.success = true;
        a.bddl_goal_success = Some(false);
        let mut b = rec("A", TaskType::Ideal, 1);
        b.bddl_goal_success = Some(true);
        let c = rec("A", TaskType::Ideal, 2);
        let r = rates(&[&a, &b, &c]);
        assert_eq!(r.success, 33.33);
        // Over the episodes whose task has a :goal (c has none).
        assert_eq!(r.bddl_goal_success, Some(50.0));
    }
}
