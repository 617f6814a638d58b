//! The episode engine: protocols, anchor or free-running switching, credit, task types, scene
//! events and disturbances, over any [`Backend`].

use std::collections::{BTreeMap, BTreeSet};

use cerebra_planners::{Brief, Decision, Feedback, Mode, Observation, Planner};
use cerebra_world::{
    Facts, Monitor, Predicate, SceneEvent, Skill, StepMode, Task, Trigger, View, Who, WorldState,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::record::{Culprit, EpisodeKey, EpisodeRecord};
use super::videoqa::{PredicateLog, ask};
use super::{EpisodeConfig, Protocol, Switching};
use crate::backend::{
    Backend, FailureKind, Flow, Outcome, SceneChange, Subgoal, SymbolicBackend, World,
};

/// The Random Disturbance state of the current segment.
#[derive(Debug, Default)]
struct SegmentDisturbance {
    /// The step (segment) index.
    step: usize,
    /// The events scheduled for this segment (empty: none).
    events: Vec<SceneEvent>,
    /// Backend ticks since the segment's resume.
    since: usize,
    /// Whether the segment's disturbance has fired.
    fired: bool,
    /// The related object it moved, if it moved the step's related object.
    moved_related: Option<String>,
    /// A fault was noted during the segment (it, not the disturbance, then names the failure).
    faulted: bool,
}

/// The engine's bookkeeping for one episode (everything but the world, which the backend owns).
struct Run<'a> {
    task: &'a Task,
    cfg: &'a EpisodeConfig,
    rng: ChaCha8Rng,
    monitor: Monitor,
    table: Option<String>,
    delay: usize,
    candidates: Option<(Vec<Option<String>>, Vec<String>)>,
    search_targets: BTreeSet<String>,
    credited: usize,
    forced: usize,
    tick: usize,
    emitted: Vec<String>,
    seg_first: BTreeMap<usize, String>,
    explore_actions: usize,
    decisions: (usize, usize, usize),
    seen: BTreeSet<String>,
    found: BTreeSet<String>,
    log: PredicateLog,
    fault: Option<(Culprit, String)>,
    /// The first unrecovered disturbance: a definite cost, so it names the failure ahead of
    /// earlier faults that may have cost nothing.
    disturbance_fault: Option<(Culprit, String)>,
    last: Option<Feedback>,
    fired: BTreeSet<(usize, usize)>,
    toggle: usize,
    errors: usize,
    seg: SegmentDisturbance,
    disturbances: usize,
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

impl Run<'_> {
    fn obs(&self, w: &mut dyn World, segment: Option<usize>) -> Observation {
        let mode = self.cfg.observation;
        Observation {
            tick: self.tick,
            segment,
            step_instruction: segment
                .and_then(|s| self.task.spec.steps.get(s))
                .map(|s| s.instruction.clone()),
            mode,
            view: if mode.symbolic() {
                w.view()
            } else {
                View::default()
            },
            last: self.last.clone(),
            image: if mode.images() { w.image() } else { None },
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

    /// Notes the first fault. Under GT-plan nothing is the planner's: a refused canonical subgoal
    /// is the disturbance's doing when one has moved something, else the task's (its canonical plan
    /// does not fit its scene). A plan-once plan refused after a disturbance is the disturbance's
    /// too (the protocol gives no chance to replan).
    fn note_fault(&mut self, who: Culprit, why: String) {
        let who = match (self.cfg.protocol, who) {
            (Protocol::GtPlan | Protocol::VlaOnly | Protocol::Planner, Culprit::Planner)
                if self.disturbances > 0 =>
            {
                Culprit::Disturbance
            }
            (Protocol::GtPlan | Protocol::VlaOnly, Culprit::Planner) => Culprit::Input,
            (_, w) => w,
        };
        self.seg.faulted = true;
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

    /// Judges a memory-task decision: `(mode right, mode and target right)`. The target of an
    /// explore decision is a place worth searching (the task's exploration targets and the parts
    /// that enclose its hidden objects); that of an execute decision is an object, part or place of
    /// a step still incomplete or of a final condition that does not hold now (acting on something
    /// the rest of the task does not involve is a wrong identification; any order of the remaining
    /// work is accepted).
    fn judge(&self, w: &mut dyn World, d: &Decision, skill: &Skill) -> (bool, bool) {
        let expected = self.expected_mode();
        let mode_ok = d.mode == expected;
        let target_ok = match expected {
            Mode::Explore => skill.args.iter().any(|a| {
                self.search_targets.contains(a)
                    || self
                        .task
                        .info
                        .parts_of(a)
                        .iter()
                        .any(|p| self.search_targets.contains(*p))
            }),
            Mode::Execute => {
                let mut open: BTreeSet<String> = self
                    .task
                    .spec
                    .steps
                    .iter()
                    .enumerate()
                    .filter(|(s, _)| !self.monitor.step_done(*s))
                    .flat_map(|(_, st)| {
                        st.skill
                            .args
                            .iter()
                            .chain(&st.related_objects)
                            .cloned()
                            .chain(
                                st.goals
                                    .iter()
                                    .flat_map(|g| g.pred.args())
                                    .map(str::to_string),
                            )
                    })
                    .collect();
                for g in self.task.final_goal() {
                    if !w.peek(&g) {
                        open.extend(g.args().into_iter().map(str::to_string));
                    }
                }
                let info = &self.task.info;
                // A part is a right target when it is one itself, belongs to one, or encloses a
                // region where a target object is now (opening a door to reach it).
                let encloses_target = |w: &mut dyn World, part: &str| {
                    info.regions
                        .iter()
                        .filter(|(_, r)| r.enclosed_by.as_deref() == Some(part))
                        .any(|(k, _)| {
                            open.iter().any(|o| {
                                info.is_object(o) && w.peek(&Predicate::In(o.clone(), k.clone()))
                            })
                        })
                };
                open.is_empty()
                    || skill.args.iter().any(|a| {
                        open.contains(a)
                            || info.parts.get(a).is_some_and(|f| open.contains(f))
                            || encloses_target(w, a)
                    })
            }
        };
        (mode_ok, mode_ok && target_ok)
    }

    /// Runs the monitor to a fixed point; credits what it completes when `credit`.
    fn settle(&mut self, w: &mut dyn Facts, credit: bool) -> usize {
        let n = self.monitor.settle_facts(self.table.as_deref(), w).len();
        if credit {
            self.credited += n;
        }
        n
    }

    /// One monitor check (a physical tick); credits what it completes.
    fn check_once(&mut self, w: &mut dyn Facts) -> usize {
        let n = self.monitor.check_facts(self.table.as_deref(), w).len();
        self.credited += n;
        n
    }

    /// What the engine does on every backend tick: the segment's disturbance when it is due (before
    /// the monitor looks, so a move during the step can cost the transition), then the monitor and
    /// the log.
    fn on_tick(&mut self, w: &mut dyn World, settle: bool) -> Flow {
        self.tick += 1;
        if !self.seg.events.is_empty() && !self.seg.fired && self.seg.since == self.delay {
            self.seg.fired = true;
            let step = self.seg.step;
            for ev in self.seg.events.clone() {
                if let Some((obj, related)) = self.displace(w, &ev, step)
                    && related
                {
                    self.seg.moved_related = Some(obj);
                }
            }
        }
        self.seg.since += 1;
        if settle {
            self.settle(w, true);
        } else {
            self.check_once(w);
        }
        self.log(w);
        Flow::Continue
    }

    /// Runs one subgoal through the backend with the engine's per-tick callback.
    fn run_subgoal<B: Backend>(&mut self, b: &mut B, sub: &Subgoal, budget: usize) -> Outcome {
        b.execute(sub, budget, &mut |w, t| self.on_tick(w, t.settle))
    }

    /// Executes one planner subgoal through the backend.
    fn execute<B: Backend>(
        &mut self,
        b: &mut B,
        d: &Decision,
        segment: Option<usize>,
        budget: usize,
    ) -> usize {
        let Some(skill) = d.subgoal.clone() else {
            return 0;
        };
        self.emitted.push(skill.to_string());
        if let Some(s) = segment {
            self.seg_first.entry(s).or_insert_with(|| skill.to_string());
        }
        if d.mode == Mode::Explore {
            self.explore_actions += 1;
        }
        if self.task.spec.task_type.is_memory() {
            let (mode_ok, ok) = self.judge(b, d, &skill);
            self.decisions.2 += 1;
            self.decisions.1 += usize::from(mode_ok);
            self.decisions.0 += usize::from(ok);
        }
        let sub = Subgoal {
            instruction: segment
                .and_then(|s| self.task.spec.steps.get(s))
                .filter(|st| st.skill == skill)
                .map_or_else(|| skill.phrase(), |st| st.instruction.clone()),
            skill: Some(skill.clone()),
        };
        let outcome = self.run_subgoal(b, &sub, budget);
        let (ok, error) = match outcome.failure {
            Some(f) => {
                let (who, why) = match f.kind {
                    FailureKind::Refused => (
                        Culprit::Planner,
                        format!("tick {}: {skill} refused: {}", self.tick, f.reason),
                    ),
                    FailureKind::System1 => (
                        Culprit::Executor,
                        format!("tick {}: System 1 failed {skill}: {}", self.tick, f.reason),
                    ),
                    FailureKind::Disturbed => (
                        Culprit::Disturbance,
                        format!("tick {}: {skill} disturbed: {}", self.tick, f.reason),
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
        outcome.ticks
    }

    /// Deterministic events after completed steps (and, free-running, the disturbances they
    /// trigger). Returns whether anything fired.
    fn fire_step_events<B: Backend>(&mut self, b: &mut B) -> bool {
        let before = self.fired.len();
        for s in 0..self.task.spec.steps.len() {
            if self.monitor.step_done(s) && self.fired.insert((0, s)) {
                self.apply_step_events(b, s);
                if self.cfg.switching == Switching::Free {
                    // The next step begins: its disturbance is armed and fires during it, in the
                    // tick callback, as under anchor switching.
                    let events: Vec<SceneEvent> = self
                        .task
                        .spec
                        .disturbances
                        .iter()
                        .filter(|d| {
                            matches!(d.when, Trigger::EverySegment { from }
                                if s + 1 >= from && s + 1 < self.task.spec.steps.len())
                        })
                        .map(|d| d.event.clone())
                        .collect();
                    if !events.is_empty() {
                        self.seg = SegmentDisturbance {
                            step: s + 1,
                            events,
                            ..SegmentDisturbance::default()
                        };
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

    /// A Random Disturbance (RC `handle_dynamic_movement`): with the released choice, the step's
    /// related object with probability `p_related` when it is on RoboCerebra's movable list, else a
    /// listed object no step mentions; moved by the backend in the alternating direction (−1
    /// first). Returns the object moved and whether it was the step's related object.
    fn displace(
        &mut self,
        w: &mut dyn World,
        event: &SceneEvent,
        step: usize,
    ) -> Option<(String, bool)> {
        let (obj, related) = match event {
            SceneEvent::Displace {
                who: Who::Object { name },
            } => (
                name.clone(),
                self.task.related_object(step) == Some(name.as_str()),
            ),
            SceneEvent::Displace {
                who: Who::Either { p_related },
            } => {
                let (rel, pool) = self.candidates.as_ref()?;
                let rel = rel.get(step).cloned().flatten();
                let u = unit(&mut self.rng);
                match rel {
                    Some(r) if u < *p_related => (r, true),
                    _ => (
                        pool[(self.rng.next_u64() % pool.len() as u64) as usize].clone(),
                        false,
                    ),
                }
            }
            other => {
                if let Err(e) = w.change(&SceneChange::Event(other.clone())) {
                    self.note_fault(Culprit::Input, format!("disturbance: {e}"));
                }
                return None;
            }
        };
        let direction = if self.toggle.is_multiple_of(2) { -1 } else { 1 };
        let draw = self.rng.next_u64();
        match w.change(&SceneChange::Move {
            object: obj.clone(),
            direction,
            draw,
        }) {
            Ok(true) => {
                self.toggle += 1;
                self.disturbances += 1;
                self.log(w);
                Some((obj, related))
            }
            Ok(false) => None,
            Err(e) => {
                self.note_fault(Culprit::Input, format!("disturbance: {e}"));
                None
            }
        }
    }

    /// Ends a segment: a disturbance that moved the step's related object and left the step
    /// incomplete is an unrecovered disturbance, the planner's under HPE (it could replan) and its
    /// own culprit otherwise.
    fn end_segment(&mut self) {
        let seg = std::mem::take(&mut self.seg);
        if let Some(obj) = seg.moved_related
            && !seg.faulted
            && !self.monitor.step_done(seg.step)
        {
            let (who, why) = match self.cfg.protocol {
                Protocol::Hpe => (
                    Culprit::Planner,
                    format!(
                        "segment {}: did not recover after the disturbance moved {obj}",
                        seg.step + 1
                    ),
                ),
                _ => (
                    Culprit::Disturbance,
                    format!(
                        "segment {}: the disturbance moved {obj} during the step; not recovered",
                        seg.step + 1
                    ),
                ),
            };
            if self.disturbance_fault.is_none() {
                self.disturbance_fault = Some((who, why));
            }
        }
    }

    /// Force-completes the transitions of steps before `step`, as RC's resume does: only when
    /// `step` owns at least one goal.json entry (`step_to_prior_subtasks` has no other keys).
    fn force_before(&mut self, step: usize) -> usize {
        let owns = self
            .task
            .spec
            .steps
            .get(step)
            .is_some_and(|s| !s.goals.is_empty());
        if owns {
            self.monitor.force_before(step)
        } else {
            0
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
        let restored = b.anchor(skip).and_then(|a| b.restore(&a));
        if let Err(e) = restored {
            let mut r = EpisodeRecord::input_error(key, Some(task), e.to_string());
            if e.system1 {
                r.culprit = Some(Culprit::Executor);
            }
            return r;
        }
    }
    let table = cfg.table_rule.region(task);
    let mut search_targets: BTreeSet<String> = task
        .spec
        .memory
        .exploration_targets
        .iter()
        .cloned()
        .collect();
    for h in &task.spec.memory.hidden_objects {
        if let Some(p) = task
            .init
            .region_of(h)
            .and_then(|r| task.info.regions.get(r))
            .and_then(|r| r.enclosed_by.clone())
        {
            search_targets.insert(p);
        }
    }
    let mut run = Run {
        task,
        cfg,
        rng: ChaCha8Rng::seed_from_u64(key.seed),
        monitor: Monitor::new(task.goal_entries()),
        table,
        delay: b.disturbance_delay(),
        candidates: task.rc_disturbance_candidates(),
        search_targets,
        credited: 0,
        forced: 0,
        tick: 0,
        emitted: Vec::new(),
        seg_first: BTreeMap::new(),
        explore_actions: 0,
        decisions: (0, 0, 0),
        seen: BTreeSet::new(),
        found: BTreeSet::new(),
        log: PredicateLog::new(task),
        fault: None,
        disturbance_fault: None,
        last: None,
        fired: BTreeSet::new(),
        toggle: 0,
        errors: 0,
        seg: SegmentDisturbance::default(),
        disturbances: 0,
    };
    let excluded = if skip > 0 { run.force_before(skip) } else { 0 };
    for s in 0..skip {
        run.fired.insert((0, s));
    }
    run.settle(b, false);
    run.log(b);
    run.log.mark_start(b);
    let canonical: Vec<String> = task
        .spec
        .steps
        .iter()
        .map(|s| s.skill.to_string())
        .collect();
    if cfg.protocol == Protocol::VlaOnly {
        vla_only(&mut run, b);
    } else {
        let brief = Brief {
            task_id: task.spec.key(),
            instruction: task.spec.instruction.clone(),
            goal: task.final_goal(),
            scene: task.info.clone(),
            cues: task.spec.memory.cues.clone(),
            anchored: cfg.switching == Switching::Anchor,
        };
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
                Protocol::Hpe | Protocol::VlaOnly => None,
            };
            match cfg.switching {
                Switching::Anchor => anchored(&mut run, b, planner, plan.as_deref(), skip),
                Switching::Free => free(&mut run, b, planner, plan.as_deref()),
            }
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
    let compared = &canonical[skip..];
    let plan_matches = compared
        .iter()
        .enumerate()
        .filter(|(i, c)| plan_out.get(*i).is_some_and(|p| norm(p) == norm(c)))
        .count();
    let plan_exact = plan_out.len() == compared.len() && plan_matches == compared.len();
    let emitted: BTreeSet<String> = run.emitted.iter().map(|e| norm(e)).collect();
    let plan_covered = canonical
        .iter()
        .filter(|c| emitted.contains(&norm(c)))
        .count();
    let qa = if cfg.protocol == Protocol::VlaOnly {
        None
    } else {
        Some(ask(
            &run.log,
            task,
            cfg.qa_questions,
            &mut run.rng,
            planner,
            b,
        ))
    };
    let (qa_correct, qa_total) = match qa {
        Some(qa) => {
            for e in qa.errors {
                run.note_fault(Culprit::Planner, e);
            }
            (qa.correct, qa.total)
        }
        None => (0, 0),
    };
    let total = run.monitor.total();
    let success = run.monitor.all_done();
    let bddl_goal: Vec<Predicate> = task
        .scene
        .goal
        .iter()
        .filter_map(|a| Predicate::from_words(&a.words).ok())
        .collect();
    let bddl_goal_success = (!bddl_goal.is_empty()).then(|| bddl_goal.iter().all(|p| b.peek(p)));
    let found_hidden = task
        .spec
        .memory
        .hidden_objects
        .iter()
        .all(|h| run.found.contains(h));
    let fallback = match cfg.protocol {
        Protocol::GtPlan | Protocol::VlaOnly => Culprit::Executor,
        Protocol::Planner | Protocol::Hpe => Culprit::Planner,
    };
    let fault = run.disturbance_fault.as_ref().or(run.fault.as_ref());
    let culprit = if success {
        None
    } else {
        Some(fault.map(|f| f.0).unwrap_or(fallback))
    };
    let reason = if success {
        None
    } else {
        Some(
            fault
                .map(|f| f.1.clone())
                .unwrap_or_else(|| "ran out of subgoals or time before every transition".into()),
        )
    };
    EpisodeRecord {
        key,
        credited: run.credited,
        total,
        excluded,
        forced: run.forced,
        success,
        bddl_goal_success,
        plan: plan_out,
        canonical,
        plan_matches,
        plan_steps: k - skip,
        plan_exact,
        plan_covered,
        len: run.emitted.len(),
        qa_correct,
        qa_total,
        explore_actions: run.explore_actions,
        found_hidden,
        decisions_correct: run.decisions.0,
        decisions_mode_correct: run.decisions.1,
        decisions_total: run.decisions.2,
        disturbances: run.disturbances,
        ticks: run.tick,
        usage: planner.usage(),
        culprit,
        reason,
        policy_latency_ms: Vec::new(),
    }
}

/// Starts segment `s` under anchor switching: teleports (or, for Observation Mismatching's lagging
/// segments, applies the events of the steps the scene is past) and arms the segment's
/// disturbance. Returns whether the segment could start.
fn start_segment<B: Backend>(run: &mut Run, b: &mut B, s: usize, skip: usize) -> bool {
    let teleport = s > 0 && !(skip > 0 && s == skip) && s >= skip;
    if s < skip {
        // Observation Mismatching: the lagging instruction of segment s runs on the
        // already-advanced scene.
    } else if teleport {
        let restored = b.anchor(s).and_then(|a| b.restore(&a));
        if let Err(e) = restored {
            let who = if e.system1 {
                Culprit::Executor
            } else {
                Culprit::Input
            };
            run.note_fault(who, format!("segment {}: {e}", s + 1));
            return false;
        }
        run.forced += run.force_before(s);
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
    // RC: one move per resumed segment, `disturbance_delay` ticks after the resume.
    run.seg = SegmentDisturbance {
        step: s,
        events: run
            .task
            .spec
            .disturbances
            .iter()
            .filter(|d| matches!(d.when, Trigger::EverySegment { from } if teleport && s >= from))
            .map(|d| d.event.clone())
            .collect(),
        ..SegmentDisturbance::default()
    };
    true
}

/// Paper mode: one segment per step, each (after the first) from the step's anchor state. A
/// segment keeps its full length: the planner is asked again until it is done or time is up,
/// whatever the step's progress, and transitions of later steps completed in it are credited.
fn anchored<B: Backend>(
    run: &mut Run,
    b: &mut B,
    planner: &mut dyn Planner,
    plan: Option<&[Decision]>,
    skip: usize,
) {
    let cfg = run.cfg;
    let k = run.task.spec.steps.len();
    for s in 0..k {
        if !start_segment(run, b, s, skip) {
            break;
        }
        let o = run.obs(b, Some(s));
        planner.observe(&o);
        let mut used = 0;
        let mut issued = false;
        while used < cfg.segment_ticks {
            let d = match plan {
                Some(p) => {
                    if issued {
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
                            run.seg.since += 1;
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
            issued = true;
            used += run.execute(b, &d, Some(s), cfg.segment_ticks - used).max(1);
            let o = run.obs(b, Some(s));
            planner.observe(&o);
            if run.fire_step_events(b) {
                let o = run.obs(b, Some(s));
                planner.observe(&o);
            }
        }
        run.end_segment();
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
        let left = budget - run.tick;
        run.execute(b, &d, None, left);
        let o = run.obs(b, None);
        planner.observe(&o);
        if run.fire_step_events(b) {
            let o = run.obs(b, None);
            planner.observe(&o);
        }
    }
    if run.disturbances > 0 && !run.monitor.all_done() {
        let who = match run.cfg.protocol {
            Protocol::Hpe => Culprit::Planner,
            _ => Culprit::Disturbance,
        };
        run.disturbance_fault = Some((
            who,
            "transitions left incomplete after a disturbance".into(),
        ));
    }
}

/// The VLA-only baseline: no planner; System 1 gets the whole task instruction for every segment
/// (anchor switching) or for the whole episode (free-running).
fn vla_only<B: Backend>(run: &mut Run, b: &mut B) {
    let sub = Subgoal {
        skill: None,
        instruction: run.task.spec.instruction.clone(),
    };
    let k = run.task.spec.steps.len();
    let segments: Vec<(usize, usize)> = match run.cfg.switching {
        Switching::Anchor => (0..k).map(|s| (s, run.cfg.segment_ticks)).collect(),
        Switching::Free => vec![(0, k * run.cfg.segment_ticks)],
    };
    let skip = run.task.steps_done_at_start().min(k.saturating_sub(1));
    for (s, budget) in segments {
        if run.cfg.switching == Switching::Anchor && !start_segment(run, b, s, skip) {
            break;
        }
        let out = run.run_subgoal(b, &sub, budget);
        if let Some(f) = out.failure {
            let why = format!(
                "tick {}: System 1 on the task instruction: {}",
                run.tick, f.reason
            );
            run.note_fault(Culprit::Executor, why);
        }
        run.end_segment();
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
