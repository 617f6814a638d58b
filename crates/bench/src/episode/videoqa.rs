//! VideoQA on the predicate log: which tracked atoms became true during an episode, and when; the
//! binary questions generated from it (plus a task's authored ones); and their scoring.

use std::collections::BTreeSet;

use cerebra_planners::Planner;
use cerebra_world::{Predicate, QaQuery, Task};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::Rng;

use crate::backend::World;

/// The predicate log of one episode.
#[derive(Debug, Clone)]
pub(crate) struct PredicateLog {
    atoms: Vec<Predicate>,
    first_true: Vec<Option<usize>>,
    true_at_start: Vec<bool>,
}

impl PredicateLog {
    /// An empty log over the task's tracked atoms.
    pub(crate) fn new(task: &Task) -> PredicateLog {
        let atoms = tracked_atoms(task);
        let n = atoms.len();
        PredicateLog {
            atoms,
            first_true: vec![None; n],
            true_at_start: vec![false; n],
        }
    }

    /// Notes, at `tick`, the atoms that hold for the first time.
    pub(crate) fn record(&mut self, tick: usize, facts: &mut dyn World) {
        for (i, a) in self.atoms.iter().enumerate() {
            if self.first_true[i].is_none() && facts.peek(a) {
                self.first_true[i] = Some(tick);
            }
        }
    }

    /// Marks the atoms that hold at the start (they are not "happened" questions).
    pub(crate) fn mark_start(&mut self, facts: &mut dyn World) {
        for (i, a) in self.atoms.iter().enumerate() {
            self.true_at_start[i] = facts.peek(a);
        }
    }
}

/// The atoms tracked in the predicate log for VideoQA.
fn tracked_atoms(task: &Task) -> Vec<Predicate> {
    let mut set: BTreeSet<Predicate> = BTreeSet::new();
    for e in task.goal_entries() {
        for it in e.items {
            set.insert(it.pred);
        }
    }
    for p in task.info.parts.keys() {
        set.insert(Predicate::Open(p.clone()));
    }
    for s in &task.info.switches {
        set.insert(Predicate::TurnOn(s.clone()));
    }
    let targets: BTreeSet<String> = set
        .iter()
        .filter_map(|p| match p {
            Predicate::In(_, b) | Predicate::On(_, b) if !task.info.is_object(b) => Some(b.clone()),
            _ => None,
        })
        .collect();
    for o in &task.info.objects {
        set.insert(Predicate::Pick(o.clone()));
        for t in &targets {
            set.insert(Predicate::In(o.clone(), t.clone()));
        }
    }
    set.into_iter().collect()
}

/// What [`ask`] returns.
pub(crate) struct QaScore {
    /// Answers that matched the log.
    pub correct: usize,
    /// Questions asked.
    pub total: usize,
    /// Planner errors met while answering.
    pub errors: Vec<String>,
}

/// Generates binary questions from the predicate log (atoms that became true during the episode are
/// "yes", atoms that never held are "no", one ordering question when two atoms happened), adds the
/// task's authored items, and scores the planner's answers. `facts` is the world at the end.
pub(crate) fn ask(
    log: &PredicateLog,
    task: &Task,
    questions: usize,
    rng: &mut ChaCha8Rng,
    planner: &mut dyn Planner,
    facts: &mut dyn World,
) -> QaScore {
    let mut yes: Vec<usize> = Vec::new();
    let mut no: Vec<usize> = Vec::new();
    for i in 0..log.atoms.len() {
        match log.first_true[i] {
            Some(_) if !log.true_at_start[i] => yes.push(i),
            None => no.push(i),
            _ => {}
        }
    }
    let half = questions / 2;
    let pick = |v: &mut Vec<usize>, n: usize, rng: &mut ChaCha8Rng| -> Vec<usize> {
        let mut out = Vec::new();
        while out.len() < n && !v.is_empty() {
            let j = (rng.next_u64() % v.len() as u64) as usize;
            out.push(v.swap_remove(j));
        }
        out
    };
    let ys = pick(&mut yes, half, rng);
    let ns = pick(&mut no, questions - half, rng);
    let mut items: Vec<(String, QaQuery, bool)> = Vec::new();
    for &i in ys.iter().chain(&ns) {
        let p = log.atoms[i].clone();
        items.push((
            format!(
                "During the episode, was it ever the case that {}?",
                p.phrase()
            ),
            QaQuery::Happened { pred: p },
            log.first_true[i].is_some(),
        ));
    }
    if ys.len() >= 2 {
        let (a, b) = (ys[0], ys[1]);
        items.push((
            format!(
                "Did it happen that {} before {}?",
                log.atoms[a].phrase(),
                log.atoms[b].phrase()
            ),
            QaQuery::Before {
                first: log.atoms[a].clone(),
                second: log.atoms[b].clone(),
            },
            log.first_true[a] < log.first_true[b],
        ));
    }
    for q in &task.spec.videoqa {
        let truth = match &q.query {
            QaQuery::Happened { pred } => log
                .atoms
                .iter()
                .position(|a| a == pred)
                .map_or_else(|| facts.peek(pred), |i| log.first_true[i].is_some()),
            QaQuery::Before { first, second } => {
                let f = |p: &Predicate| {
                    log.atoms
                        .iter()
                        .position(|a| a == p)
                        .and_then(|i| log.first_true[i])
                };
                matches!((f(first), f(second)), (Some(x), Some(y)) if x < y)
            }
            QaQuery::AtEnd { pred } => facts.peek(pred),
        };
        items.push((q.question.clone(), q.query.clone(), truth));
    }
    let mut correct = 0;
    let mut errors = Vec::new();
    for (q, query, truth) in &items {
        match planner.answer(q, query) {
            Ok(a) if a == *truth => correct += 1,
            Ok(_) => {}
            Err(e) => errors.push(format!("videoqa: {e}")),
        }
    }
    QaScore {
        correct,
        total: items.len(),
        errors,
    }
}
