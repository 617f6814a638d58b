//! The goal monitor: RoboCerebra's `_check_success(goal)` over the symbolic state.
//!
//! The goal is a list of objects, each with an ordered list of predicates (`goal.json`). A progress
//! pointer per object advances by at most one per [`Monitor::check`] call, and only when the predicate
//! it points at holds, so an object's predicates must come true in their listed order. A predicate
//! whose target is the whole-table region first requires the object to have left the table
//! (RC's leave-then-return rule; RC applies it only under the coffee-table name, Cerebra applies it on
//! every workspace, as the rule intends).

use serde::{Deserialize, Serialize};

use crate::predicate::Predicate;
use crate::state::{SceneInfo, WorldState};

/// Where the monitor reads facts from: a symbolic state, or a simulator evaluating the same
/// predicates. `&mut` because a physical backend's predicates may keep history (RoboCerebra's pick
/// and pour monitors).
pub trait Facts {
    /// Whether `p` holds now.
    fn holds(&mut self, p: &Predicate) -> bool;
}

/// The facts of a symbolic state.
#[derive(Debug, Clone, Copy)]
pub struct StateFacts<'a> {
    /// Static scene knowledge.
    pub info: &'a SceneInfo,
    /// The state.
    pub state: &'a WorldState,
}

impl Facts for StateFacts<'_> {
    fn holds(&mut self, p: &Predicate) -> bool {
        self.state.eval(self.info, p)
    }
}

/// One key state transition: a predicate and the (0-based) step it belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GoalItem {
    /// The predicate that must come true.
    pub pred: Predicate,
    /// The step (index into the task's steps) it belongs to.
    pub step: usize,
}

/// The ordered transitions of one goal object.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GoalEntry {
    /// The goal key (an object instance id).
    pub object: String,
    /// Transitions in required completion order.
    pub items: Vec<GoalItem>,
}

/// Progress through a goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Monitor {
    entries: Vec<GoalEntry>,
    progress: Vec<usize>,
    left_table: Vec<bool>,
}

impl Monitor {
    /// A monitor with every pointer at 0.
    pub fn new(entries: Vec<GoalEntry>) -> Monitor {
        let n = entries.len();
        Monitor {
            entries,
            progress: vec![0; n],
            left_table: vec![false; n],
        }
    }

    /// The goal.
    pub fn entries(&self) -> &[GoalEntry] {
        &self.entries
    }

    /// Total number of transitions.
    pub fn total(&self) -> usize {
        self.entries.iter().map(|e| e.items.len()).sum()
    }

    /// Transitions completed so far (forced ones included).
    pub fn completed(&self) -> usize {
        self.progress.iter().sum()
    }

    /// Whether every transition is complete.
    pub fn all_done(&self) -> bool {
        self.completed() == self.total()
    }

    /// Evaluates each object's current predicate once and advances the pointers whose predicate
    /// holds; returns the newly completed transitions as `(entry, item)` indices.
    pub fn check(&mut self, info: &SceneInfo, state: &WorldState) -> Vec<(usize, usize)> {
        self.check_facts(
            info.table_region.as_deref(),
            &mut StateFacts { info, state },
        )
    }

    /// [`Monitor::check`] over any source of facts; `table` is the whole-table region the
    /// leave-then-return rule applies to (`None`: no such rule).
    pub fn check_facts(
        &mut self,
        table: Option<&str>,
        facts: &mut dyn Facts,
    ) -> Vec<(usize, usize)> {
        let mut done = Vec::new();
        for (i, e) in self.entries.iter().enumerate() {
            let k = self.progress[i];
            let Some(item) = e.items.get(k) else {
                continue;
            };
            let on_table_goal = matches!(&item.pred,
                Predicate::In(_, b) | Predicate::On(_, b) if Some(b.as_str()) == table);
            let ok = if on_table_goal {
                let a = item.pred.subject().unwrap_or_default();
                let on_table = table
                    .is_some_and(|t| facts.holds(&Predicate::In(a.to_string(), t.to_string())));
                if !self.left_table[i] {
                    if !on_table {
                        self.left_table[i] = true;
                    }
                    false
                } else {
                    on_table
                }
            } else {
                facts.holds(&item.pred)
            };
            if ok {
                done.push((i, k));
            }
        }
        for &(i, _) in &done {
            self.progress[i] += 1;
        }
        done
    }

    /// Calls [`Monitor::check`] until nothing advances (the symbolic stand-in for the many physics
    /// steps a skill takes); returns every transition completed.
    pub fn settle(&mut self, info: &SceneInfo, state: &WorldState) -> Vec<(usize, usize)> {
        self.settle_facts(
            info.table_region.as_deref(),
            &mut StateFacts { info, state },
        )
    }

    /// [`Monitor::settle`] over any source of facts.
    pub fn settle_facts(
        &mut self,
        table: Option<&str>,
        facts: &mut dyn Facts,
    ) -> Vec<(usize, usize)> {
        let mut all = Vec::new();
        loop {
            let d = self.check_facts(table, facts);
            if d.is_empty() {
                return all;
            }
            all.extend(d);
        }
    }

    /// Marks every transition of a step before `step` complete (RC's `simulate_resume_completion`);
    /// returns how many were newly forced.
    pub fn force_before(&mut self, step: usize) -> usize {
        let mut n = 0;
        for (i, e) in self.entries.iter().enumerate() {
            for (k, item) in e.items.iter().enumerate() {
                if item.step < step && self.progress[i] <= k {
                    n += k + 1 - self.progress[i];
                    self.progress[i] = k + 1;
                }
            }
        }
        n
    }

    /// Sets every pointer back to 0.
    pub fn reset(&mut self) {
        self.progress.iter_mut().for_each(|p| *p = 0);
        self.left_table.iter_mut().for_each(|p| *p = false);
    }

    /// Whether every transition of `step` is complete.
    pub fn step_done(&self, step: usize) -> bool {
        self.entries.iter().enumerate().all(|(i, e)| {
            e.items
                .iter()
                .enumerate()
                .all(|(k, it)| it.step != step || k < self.progress[i])
        })
    }

    /// The first step with an incomplete transition.
    pub fn current_step(&self) -> Option<usize> {
        self.entries
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.items.get(self.progress[i]).map(|it| it.step))
            .min()
    }

    /// The completed transitions, as the items.
    pub fn completed_items(&self) -> impl Iterator<Item = &GoalItem> {
        self.entries
            .iter()
            .zip(&self.progress)
            .flat_map(|(e, &p)| e.items[..p].iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Facts from a list of predicates that hold.
    struct Holding(Vec<Predicate>);

    impl Facts for Holding {
        fn holds(&mut self, p: &Predicate) -> bool {
            self.0.contains(p)
        }
    }

    fn table_goal() -> Monitor {
        Monitor::new(vec![GoalEntry {
            object: "cookies_1".into(),
            items: vec![GoalItem {
                pred: Predicate::In("cookies_1".into(), "coffee_table_table_region".into()),
                step: 0,
            }],
        }])
    }

    #[test]
    fn the_table_rule_needs_leaving_the_table_where_it_applies() {
        let on = Predicate::In("cookies_1".into(), "coffee_table_table_region".into());
        let mut facts = Holding(vec![on.clone()]);
        // With the rule: on the table from the start does not count, leaving and returning does.
        let mut m = table_goal();
        let t = Some("coffee_table_table_region");
        assert!(m.check_facts(t, &mut facts).is_empty());
        facts.0.clear();
        assert!(m.check_facts(t, &mut facts).is_empty());
        facts.0.push(on.clone());
        assert_eq!(m.check_facts(t, &mut facts), vec![(0, 0)]);
        // Without it (RC's kitchen and study classes): the first check passes.
        let mut m = table_goal();
        assert_eq!(m.check_facts(None, &mut Holding(vec![on])), vec![(0, 0)]);
    }
}
