//! The episode engine: protocols, anchor or free-running switching, credit, task types, scene
//! events and disturbances, over any [`Backend`].

use std::collections::{BTreeMap, BTreeSet};

use cerebra_planners::{Brief, Decision, Feedback, Mode, Observation, Planner};
use cerebra_world::{
    Facts, Monitor, Predicate, SceneEvent, Skill, StepMode, Task, Trigger, Who, WorldState,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::record::{Culprit, EpisodeKey, EpisodeRecord};
use super::videoqa::{PredicateLog, ask};
use super::{EpisodeConfig, Protocol, Switching};
use crate::backend::{Backend, FailureKind, Flow, SceneChange, Subgoal, SymbolicBackend, World};

/// The engine's bookkeeping for one episode (everything but the world, which the backend owns).
struct Run<'a> {
    task: &'a Task,
    cfg: &'a EpisodeConfig,
    rng: ChaCha8Rng,
    monitor: Monitor,
    credited: usize,
    forced: usize,
    tick: usize,
    emitted: Vec<String>,
    seg_first: BTreeMap<usize, String>,
    explore_actions: usize,
    decisions: (usize, usize),
    seen: BTreeSet<String>,
    found: BTreeSet<String>,
    log: PredicateLog,
    fault: Option<(Culprit, String)>,
    last: Option<Feedback>,
    fired: BTreeSet<(usize, usize)>,
    toggle: usize,
    errors: usize,
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

impl Run<'_> {
    fn table(&self) -> Option<&str> {
        self.task.info.table_region.as_deref()
    }

    fn obs(&self, w: &mut dyn World, segment: Option<usize>) -> Observation {
        Observation {
            tick: self.tick,
            segment,
            step_instruction: segment
                .and_then(|s| self.task.spec.steps.get(s))
                .map(|s| s.instruction.clone()),
            view: w.view(),
            last: self.last.clone(),
            image: w.image(),
        }
    }

    fn planner_error(&mut self, e: String) -> bool {
        self.note_fault(
            Culprit::Planner,
            format!("tick {}: planner error: {e}", self.tick),
        );
        self.errors += 1;
        self.errors >= self.cfg.max_planner_errors
    }

    fn note_fault(&mut self, who: Culprit, why: String) {
        if self.fault.is_none() {
            self.fault = Some((who, why));
        }
    }

    /// Records the log and what has been seen after any state change.
    fn log(&mut self, w: &mut dyn World) {
        for o in &self.task.info.objects {
            if w.visible(o) {
                self.seen.insert(o.clone());
            }
        }
        self.log.record(self.tick, w);
    }

    /// The oracle explore/execute decision: explore iff a hidden object that the current step (the
    /// first with an incomplete transition) involves has not been seen yet in this episode.
    fn expected_mode(&self) -> Mode {
        let hidden = &self.task.spec.memory.hidden_objects;
        let Some(s) = self
            .monitor
            .current_step()
            .and_then(|c| self.task.spec.steps.get(c))
        else {
            return Mode::Execute;
        };
        let needed = hidden.iter().any(|h| {
            !self.seen.contains(h)
                && (s.skill.args.contains(h)
                    || s.related_objects.contains(h)
                    || s.goals.iter().any(|g| g.pred.args().contains(&h.as_str())))
        });
        if needed { Mode::Explore } else { Mode::Execute }
    }

    /// Runs the monitor to a fixed point; credits what it completes when `credit`.
    fn settle(&mut self, w: &mut dyn Facts, credit: bool) -> usize {
        let table = self.task.info.table_region.clone();
        let n = self.monitor.settle_facts(table.as_deref(), w).len();
        if credit {
            self.credited += n;
        }
        n
    }

    /// One monitor check (a physical tick); credits what it completes when `credit`.
    fn check_once(&mut self, w: &mut dyn Facts, credit: bool) -> usize {
        let table = self.table().map(str::to_string);
        let n = self.monitor.check_facts(table.as_deref(), w).len();
        if credit {
            self.credited += n;
        }
        n
    }

    /// Executes one subgoal through the backend.
    fn execute<B: Backend>(&mut self, b: &mut B, d: &Decision, segment: Option<usize>) {
        let Some(skill) = d.subgoal.clone() else {
            return;
        };
        self.emitted.push(skill.to_string());
        if let Some(s) = segment {
            self.seg_first.entry(s).or_insert_with(|| skill.to_string());
        }
        if d.mode == Mode::Explore {
            self.explore_actions += 1;
        }
        if self.task.spec.task_type.is_memory() {
            self.decisions.1 += 1;
            if d.mode == self.expected_mode() {
                self.decisions.0 += 1;
            }
        }
        let sub = Subgoal {
            instruction: skill.phrase(),
            skill: Some(skill.clone()),
        };
        let outcome = b.execute(&sub, 1, &mut |w, t| {
            self.tick += 1;
            if t.settle {
                self.settle(w, true);
            } else {
                self.check_once(w, true);
            }
            self.log(w);
            Flow::Continue
        });
        let (ok, error) = match outcome.failure {
            Some(f) => {
                let (who, why) = match f.kind {
                    FailureKind::Refused => (
                        Culprit::Planner,
                        format!("tick {}: {skill} refused: {}", self.tick, f.reason),
                    ),
                    FailureKind::System1 | FailureKind::Disturbed => (
                        Culprit::Executor,
                        format!("tick {}: System 1 failed {skill}", self.tick),
                    ),
                };
                self.note_fault(who, why);
                (false, Some(f.reason))
            }
            None => {
                for h in &self.task.spec.memory.hidden_objects {
                    if b.visible(h) {
                        self.found.insert(h.clone());
                    }
                }
                (true, None)
            }
        };
        self.last = Some(Feedback { skill, ok, error });
    }

    /// Deterministic events after completed steps (and, free-running, the disturbances they
    /// trigger). Returns whether anything fired.
    fn fire_step_events<B: Backend>(&mut self, b: &mut B) -> bool {
        let before = self.fired.len();
        for s in 0..self.task.spec.steps.len() {
            if self.monitor.step_done(s) && self.fired.insert((0, s)) {
                self.apply_step_events(b, s);
                if self.cfg.switching == Switching::Free {
                    for d in &self.task.spec.disturbances {
                        if let Trigger::EverySegment { from } = d.when
                            && s + 1 >= from
                            && s + 1 < self.task.spec.steps.len()
                        {
                            self.displace(b, &d.event.clone(), s);
                        }
                    }
                }
                self.log(b);
            }
        }
        self.fired.len() != before
    }

    /// The scheduled events after `step` (cue removals, scripted moves).
    fn apply_step_events<B: Backend>(&mut self, b: &mut B, step: usize) {
        for d in &self.task.spec.disturbances {
            if d.when == (Trigger::AfterStep { step })
                && let Err(e) = b.change(&SceneChange::Event(d.event.clone()))
            {
                self.note_fault(Culprit::Input, format!("step {} event: {e}", step + 1));
            }
        }
    }

    /// A seeded displacement (RC `handle_dynamic_movement`): the step's related object with
    /// probability `p`, else an unrelated one, moved by the backend.
    fn displace(&mut self, w: &mut dyn World, event: &SceneEvent, step: usize) {
        let info = self.task.info.clone();
        let movable = |w: &mut dyn World, o: &str| {
            info.is_object(o)
                && !w.holds(&Predicate::Pick(o.to_string()))
                && w.visible(o)
                && !info.regions.values().any(|r| r.target == o)
        };
        let who: Option<String> = match event {
            SceneEvent::Displace {
                who: Who::Object { name },
            } => Some(name.clone()),
            SceneEvent::Displace {
                who: Who::Either { p_related },
            } => {
                let related = self
                    .task
                    .related_object(step)
                    .filter(|o| movable(w, o))
                    .map(str::to_string);
                let pool: Vec<String> = self
                    .task
                    .unrelated_objects()
                    .into_iter()
                    .filter(|o| movable(w, o))
                    .collect();
                let u = unit(&mut self.rng);
                match related {
                    Some(r) if u < *p_related || pool.is_empty() => Some(r),
                    _ if !pool.is_empty() => {
                        Some(pool[(self.rng.next_u64() % pool.len() as u64) as usize].clone())
                    }
                    _ => None,
                }
            }
            other => {
                if let Err(e) = w.change(&SceneChange::Event(other.clone())) {
                    self.note_fault(Culprit::Input, format!("disturbance: {e}"));
                }
                None
            }
        };
        let Some(obj) = who.filter(|o| movable(w, o)) else {
            return;
        };
        let direction = if self.toggle.is_multiple_of(2) { -1 } else { 1 };
        let draw = self.rng.next_u64();
        match w.change(&SceneChange::Move {
            object: obj,
            direction,
            draw,
        }) {
            Ok(true) => {
                self.toggle += 1;
                self.log(w);
            }
            Ok(false) => {}
            Err(e) => self.note_fault(Culprit::Input, format!("disturbance: {e}")),
        }
    }
}

/// Runs one episode on the symbolic backend. `anchors` are the task's symbolic anchor states
/// ([`Task::anchors`]).
pub fn run_episode(
    task: &Task,
    anchors: &[WorldState],
    planner: &mut dyn Planner,
    cfg: &EpisodeConfig,
    key: EpisodeKey,
) -> EpisodeRecord {
    let mut backend = SymbolicBackend::new(task, anchors, cfg.executor_failure);
    run_episode_on(&mut backend, task, planner, cfg, key)
}

/// Runs one episode of `task` on any backend.
pub fn run_episode_on<B: Backend>(
    b: &mut B,
    task: &Task,
    planner: &mut dyn Planner,
    cfg: &EpisodeConfig,
    key: EpisodeKey,
) -> EpisodeRecord {
    let k = task.spec.steps.len();
    let skip = task.steps_done_at_start().min(k.saturating_sub(1));
    if let Err(e) = b.start(key.seed) {
        return EpisodeRecord::input_error(key, Some(task), e.to_string());
    }
    if skip > 0 {
        match b.anchor(skip) {
            Ok(a) => {
                if let Err(e) = b.restore(&a) {
                    return EpisodeRecord::input_error(key, Some(task), e.to_string());
                }
            }
            Err(e) => return EpisodeRecord::input_error(key, Some(task), e.to_string()),
        }
    }
    let mut run = Run {
        task,
        cfg,
        rng: ChaCha8Rng::seed_from_u64(key.seed),
        monitor: Monitor::new(task.goal_entries()),
        credited: 0,
        forced: 0,
        tick: 0,
        emitted: Vec::new(),
        seg_first: BTreeMap::new(),
        explore_actions: 0,
        decisions: (0, 0),
        seen: BTreeSet::new(),
        found: BTreeSet::new(),
        log: PredicateLog::new(task),
        fault: None,
        last: None,
        fired: BTreeSet::new(),
        toggle: 0,
        errors: 0,
    };
    let excluded = if skip > 0 {
        run.monitor.force_before(skip)
    } else {
        0
    };
    for s in 0..skip {
        run.fired.insert((0, s));
    }
    run.settle(b, false);
    run.log(b);
    run.log.mark_start(b);
    let brief = Brief {
        task_id: task.spec.id.clone(),
        instruction: task.spec.instruction.clone(),
        goal: task.final_goal(),
        scene: task.info.clone(),
        cues: task.spec.memory.cues.clone(),
        anchored: cfg.switching == Switching::Anchor,
    };
    let canonical: Vec<String> = task
        .spec
        .steps
        .iter()
        .map(|s| s.skill.to_string())
        .collect();
    if let Err(e) = planner.begin(&brief) {
        run.note_fault(Culprit::Planner, format!("planner could not start: {e}"));
    } else {
        let gt: Vec<Decision> = task
            .spec
            .steps
            .iter()
            .map(|s| {
                Decision::act(
                    s.skill.clone(),
                    if s.mode == StepMode::Explore {
                        Mode::Explore
                    } else {
                        Mode::Execute
                    },
                )
            })
            .collect();
        let plan: Option<Vec<Decision>> = match cfg.protocol {
            Protocol::GtPlan => Some(gt),
            Protocol::Planner => {
                let o = run.obs(b, None);
                match planner.plan(&o) {
                    Ok(p) => Some(p),
                    Err(e) => {
                        run.planner_error(e.to_string());
                        Some(Vec::new())
                    }
                }
            }
            Protocol::Hpe => None,
        };
        match cfg.switching {
            Switching::Anchor => anchored(&mut run, b, planner, plan.as_deref(), skip),
            Switching::Free => free(&mut run, b, planner, plan.as_deref()),
        }
    }
    run.settle(b, true);
    // Plan accuracy: segment-aligned under anchors, position-aligned when free-running.
    let plan_out: Vec<String> = match cfg.switching {
        Switching::Anchor => (skip..k)
            .map(|s| run.seg_first.get(&s).cloned().unwrap_or_default())
            .collect(),
        Switching::Free => run.emitted.clone(),
    };
    let plan_matches = canonical[skip..]
        .iter()
        .enumerate()
        .filter(|(i, c)| plan_out.get(*i).is_some_and(|p| norm(p) == norm(c)))
        .count();
    let qa = ask(&run.log, task, cfg.qa_questions, &mut run.rng, planner, b);
    for e in qa.errors {
        run.note_fault(Culprit::Planner, e);
    }
    let total = run.monitor.total();
    let lasting_ok = task
        .final_goal()
        .iter()
        .filter(|p| p.is_lasting())
        .all(|p| b.holds(p));
    let success = run.credited + excluded >= total && lasting_ok;
    let found_hidden = task
        .spec
        .memory
        .hidden_objects
        .iter()
        .all(|h| run.found.contains(h));
    let culprit = if success {
        None
    } else {
        Some(run.fault.as_ref().map(|f| f.0).unwrap_or(Culprit::Planner))
    };
    let reason = if success {
        None
    } else {
        Some(run.fault.as_ref().map(|f| f.1.clone()).unwrap_or_else(|| {
            if lasting_ok {
                "ran out of subgoals or time before every transition".into()
            } else {
                "a final condition does not hold at the end".into()
            }
        }))
    };
    EpisodeRecord {
        key,
        credited: run.credited,
        total,
        excluded,
        forced: run.forced,
        success,
        plan: plan_out,
        canonical,
        plan_matches,
        plan_steps: k - skip,
        len: run.emitted.len(),
        qa_correct: qa.correct,
        qa_total: qa.total,
        explore_actions: run.explore_actions,
        found_hidden,
        decisions_correct: run.decisions.0,
        decisions_total: run.decisions.1,
        ticks: run.tick,
        usage: planner.usage(),
        culprit,
        reason,
    }
}

/// Paper mode: one segment per step, each (after the first) from the step's anchor state.
fn anchored<B: Backend>(
    run: &mut Run,
    b: &mut B,
    planner: &mut dyn Planner,
    plan: Option<&[Decision]>,
    skip: usize,
) {
    let task = run.task;
    let cfg = run.cfg;
    let k = task.spec.steps.len();
    for s in 0..k {
        let teleport = s > 0 && !(skip > 0 && s == skip) && s >= skip;
        if s < skip {
            // Observation Mismatching: the lagging instruction of segment s runs on the
            // already-advanced scene.
        } else if teleport {
            let restored = b.anchor(s).and_then(|a| b.restore(&a));
            if let Err(e) = restored {
                run.note_fault(Culprit::Input, format!("segment {}: {e}", s + 1));
                break;
            }
            run.forced += run.monitor.force_before(s);
            for p in 0..s {
                run.fired.insert((0, p));
            }
            run.settle(b, false);
            run.log(b);
        } else if s > 0 {
            for p in 0..s {
                if run.fired.insert((0, p)) {
                    run.apply_step_events(b, p);
                }
            }
            run.settle(b, false);
            run.log(b);
        }
        let disturb: Vec<SceneEvent> = task
            .spec
            .disturbances
            .iter()
            .filter(|d| matches!(d.when, Trigger::EverySegment { from } if teleport && s >= from))
            .map(|d| d.event.clone())
            .collect();
        let o = run.obs(b, Some(s));
        planner.observe(&o);
        let mut used = 0;
        while used < cfg.segment_ticks {
            // The segment's step is complete: the rest of the segment is idle.
            if plan.is_none() && run.monitor.step_done(s) {
                break;
            }
            let d = match plan {
                Some(p) => {
                    if used > 0 {
                        break;
                    }
                    match p.get(s) {
                        Some(d) => d.clone(),
                        None => break,
                    }
                }
                None => {
                    let o = run.obs(b, Some(s));
                    match planner.next(&o) {
                        Ok(d) => {
                            run.errors = 0;
                            d
                        }
                        Err(e) => {
                            used += 1;
                            run.tick += 1;
                            if run.planner_error(e.to_string()) {
                                break;
                            }
                            continue;
                        }
                    }
                }
            };
            if d.subgoal.is_none() {
                break;
            }
            run.execute(b, &d, Some(s));
            used += 1;
            let o = run.obs(b, Some(s));
            planner.observe(&o);
            let mut changed = run.fire_step_events(b);
            if used == 1 {
                for ev in &disturb {
                    run.displace(b, ev, s);
                    changed = true;
                }
            }
            if changed {
                let o = run.obs(b, Some(s));
                planner.observe(&o);
            }
        }
        if run.errors >= cfg.max_planner_errors {
            break;
        }
    }
}

/// Closed-loop mode: no teleports; the planner (or the plan) runs until it is done or time is up.
fn free<B: Backend>(
    run: &mut Run,
    b: &mut B,
    planner: &mut dyn Planner,
    plan: Option<&[Decision]>,
) {
    let budget = run.task.spec.steps.len() * run.cfg.segment_ticks;
    let mut idx = 0;
    while run.tick < budget {
        let d = match plan {
            Some(p) => match p.get(idx) {
                Some(d) => d.clone(),
                None => break,
            },
            None => {
                let o = run.obs(b, None);
                match planner.next(&o) {
                    Ok(d) => {
                        run.errors = 0;
                        d
                    }
                    Err(e) => {
                        run.tick += 1;
                        if run.planner_error(e.to_string()) {
                            break;
                        }
                        continue;
                    }
                }
            }
        };
        idx += 1;
        if d.subgoal.is_none() {
            break;
        }
        run.execute(b, &d, None);
        let o = run.obs(b, None);
        planner.observe(&o);
        if run.fire_step_events(b) {
            let o = run.obs(b, None);
            planner.observe(&o);
        }
    }
}

fn norm(s: &str) -> String {
    s.chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_lowercase()
}

/// Helper for tests and tools: the GT plan as `(skill, explore?)` pairs.
pub fn gt_steps(task: &Task) -> Vec<(Skill, bool)> {
    task.spec
        .steps
        .iter()
        .map(|s| (s.skill.clone(), s.mode == StepMode::Explore))
        .collect()
}
