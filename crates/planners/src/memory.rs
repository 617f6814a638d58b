//! The memory bank: what a planner remembers between decisions.

use std::collections::{BTreeMap, BTreeSet};

use cerebra_world::{Loc, SceneInfo, View, WorldState};
use serde::{Deserialize, Serialize};

/// Where things were last seen, which containers have been looked into, the plan and notes.
///
/// A bank with `remember = false` forgets everything that is out of sight at each update: the
/// memory-less ablation.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MemoryBank {
    /// Keep out-of-sight facts.
    pub remember: bool,
    /// Last known location of each object, with the tick it was seen.
    pub seen: BTreeMap<String, (Loc, usize)>,
    /// Parts seen open at least once (their contents are known); without `remember`, only the parts
    /// open now.
    pub explored: BTreeSet<String>,
    /// The current plan (subgoal texts), as the planner last wrote it.
    pub plan: Vec<String>,
    /// Free-text notes (an LLM's memory entries).
    pub notes: Vec<String>,
    /// Subgoals issued so far.
    pub issued: Vec<String>,
}

impl MemoryBank {
    /// An empty bank.
    pub fn new(remember: bool) -> MemoryBank {
        MemoryBank {
            remember,
            ..MemoryBank::default()
        }
    }

    /// Folds an observation in: visible objects are updated; an object remembered in a place that is
    /// now in view but no longer shows it is forgotten (it moved); out-of-sight objects are kept only
    /// when `remember` is set.
    pub fn update(&mut self, info: &SceneInfo, view: &View, tick: usize) {
        if !self.remember {
            self.explored.clear();
        }
        for (p, open) in &view.open {
            if *open {
                self.explored.insert(p.clone());
            }
        }
        let visible_state = view.to_state();
        let mut keep = BTreeMap::new();
        for (o, (loc, t)) in std::mem::take(&mut self.seen) {
            if view.objects.contains_key(&o) || !self.remember {
                continue;
            }
            let place_visible = match &loc {
                Loc::Region(r) => !visible_state.region_hidden(info, r),
                Loc::On(x) => view.objects.contains_key(x),
                Loc::Held => true,
            };
            if !place_visible {
                keep.insert(o, (loc, t));
            }
        }
        for (o, l) in &view.objects {
            keep.insert(o.clone(), (l.clone(), tick));
        }
        self.seen = keep;
    }

    /// The believed state: the view plus remembered out-of-sight objects.
    pub fn belief(&self, view: &View) -> WorldState {
        let mut s = view.to_state();
        for (o, (l, _)) in &self.seen {
            s.objects.entry(o.clone()).or_insert_with(|| l.clone());
        }
        s
    }

    /// A text rendering for prompts.
    pub fn describe(&self) -> String {
        let mut out = String::new();
        for (o, (l, t)) in &self.seen {
            let at = match l {
                Loc::Region(r) => r.clone(),
                Loc::On(x) => format!("on {x}"),
                Loc::Held => "gripper".into(),
            };
            out.push_str(&format!("- {o} last seen at {at} (tick {t})\n"));
        }
        if !self.explored.is_empty() {
            out.push_str(&format!(
                "- looked inside: {}\n",
                self.explored.iter().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
        for n in &self.notes {
            out.push_str(&format!("- note: {n}\n"));
        }
        if !self.issued.is_empty() {
            out.push_str(&format!("- subgoals so far: {}\n", self.issued.join("; ")));
        }
        out
    }
}
