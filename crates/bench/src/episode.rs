//! One episode on the symbolic backend: the protocols, anchor or free-running switching, task-type
//! semantics, disturbances, VideoQA and the per-episode record.
//!
//! # Time
//! A symbolic tick is one executed subgoal. A segment (one step's share of time under anchor
//! switching) lasts [`EpisodeConfig::segment_ticks`] ticks; free-running episodes get
//! `steps × segment_ticks` ticks in all, the counterpart of RC's `150 · K` env steps.
//!
//! # Protocols
//! - **GT-plan**: the task's canonical skills go straight to System 1 (the released evaluator).
//! - **Planner**: the planner plans once from the first observation; the plan is then executed.
//!   Under anchor switching segment `s` executes plan entry `s`.
//! - **HPE**: closed loop. Before every subgoal the planner gets the latest observation (with the
//!   previous subgoal's outcome), updates its memory and decides the next subgoal or that it is done.
//!
//! # Switching
//! - **Anchor** (paper mode, RC `eval_openvla.py`): segment `s` starts from the anchor state of
//!   step `s` (symbolic anchors: the canonical plan replayed, [`Task::anchors`]), transitions of
//!   earlier steps are force-completed without credit, and `EverySegment` disturbances fire after the
//!   first subgoal of every teleported segment. Observation Mismatching starts at the anchor of step
//!   `count` with the skipped steps' transitions excluded from the denominator, and does not teleport
//!   at segment `count` (RC §2.8).
//! - **Free** (closed-loop mode): no teleports; errors compound; `EverySegment{from}` disturbances
//!   fire once as soon as every step before `s ≥ from` is complete (a task event).
//!
//! Credit follows RC: any newly completed transition counts for the agent, except those forced by a
//! teleport or already true when a segment starts.

use std::collections::{BTreeMap, BTreeSet};

use cerebra_planners::{Brief, Decision, Feedback, Mode, Observation, Planner, Usage};
use cerebra_world::{
    Loc, Monitor, Predicate, QaQuery, SceneEvent, Skill, StepMode, Task, TaskType, Trigger, View,
    Who, WorldState, apply_fixed_event,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Which protocol drives System 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// Canonical skills, no planner (the released evaluator).
    GtPlan,
    /// Plan once, then execute.
    Planner,
    /// Closed loop: monitor, update memory, replan.
    Hpe,
}

/// How steps switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Switching {
    /// Paper mode: fixed-length segments from anchor states.
    Anchor,
    /// Closed-loop mode: no resets; the planner decides when steps are done.
    Free,
}

/// Settings of one episode (all reproducible; stored with results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeConfig {
    /// The protocol. Default: HPE.
    pub protocol: Protocol,
    /// The switching mode. Default: anchor (paper mode).
    pub switching: Switching,
    /// Ticks per segment. Default 6: room for a step plus a search of up to five containers.
    pub segment_ticks: usize,
    /// Probability that System 1 fails a subgoal whose preconditions hold (seeded). Default 0: the
    /// symbolic executor is perfect, so every failure is the planner's.
    pub executor_failure: f64,
    /// Planner errors in a row after which the episode is abandoned. Default 3.
    pub max_planner_errors: usize,
    /// Generated VideoQA questions per episode (plus the task's authored ones). Default 6.
    pub qa_questions: usize,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            protocol: Protocol::Hpe,
            switching: Switching::Anchor,
            segment_ticks: 6,
            executor_failure: 0.0,
            max_planner_errors: 3,
            qa_questions: 6,
        }
    }
}

/// Who an episode's failure is attributed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Culprit {
    /// Wrong, missing or invalid subgoals, or a planner error.
    Planner,
    /// System 1 failed a valid subgoal.
    Executor,
    /// Broken task input (the episode could not run).
    Input,
}

/// The identity of an episode: the journal key.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct EpisodeKey {
    /// Task id.
    pub task: String,
    /// Task type.
    pub task_type: TaskType,
    /// Trial index.
    pub trial: u32,
    /// Episode seed.
    pub seed: u64,
}

/// Everything measured in one episode (one journal line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The key.
    #[serde(flatten)]
    pub key: EpisodeKey,
    /// Transitions credited to the agent.
    pub credited: usize,
    /// All transitions of the goal.
    pub total: usize,
    /// Transitions excluded from the denominator (Observation Mismatching's skipped steps).
    pub excluded: usize,
    /// Transitions force-completed by anchor teleports (not credited, still in the denominator).
    pub forced: usize,
    /// Whole-task success: every counted transition credited and every lasting final condition true
    /// at the end.
    pub success: bool,
    /// Subgoals the planner emitted, in order (anchor switching: the first one of each segment from
    /// the first step not skipped, `""` where a segment got none).
    pub plan: Vec<String>,
    /// The canonical steps.
    pub canonical: Vec<String>,
    /// Positions where `plan` equals `canonical` (Observation Mismatching's skipped steps excluded).
    pub plan_matches: usize,
    /// Canonical steps compared for plan accuracy (steps minus skipped ones).
    pub plan_steps: usize,
    /// All subgoals emitted (Len).
    pub len: usize,
    /// VideoQA questions answered correctly.
    pub qa_correct: usize,
    /// VideoQA questions asked.
    pub qa_total: usize,
    /// Subgoals the planner marked as exploration.
    pub explore_actions: usize,
    /// Every hidden object of the task became visible through the planner's own subgoals (not
    /// through an anchor teleport).
    pub found_hidden: bool,
    /// Explore/execute decisions judged correct (memory types).
    pub decisions_correct: usize,
    /// Explore/execute decisions judged (memory types).
    pub decisions_total: usize,
    /// Ticks used.
    pub ticks: usize,
    /// Planner usage.
    pub usage: Usage,
    /// Failure attribution, for episodes that are not a whole-task success.
    pub culprit: Option<Culprit>,
    /// The first fault met (why the episode failed), if any.
    pub reason: Option<String>,
}

impl EpisodeRecord {
    /// This episode's SR (Eq. 1): credited transitions over counted transitions, in [0, 1].
    pub fn sr(&self) -> f64 {
        let d = self.total.saturating_sub(self.excluded);
        if d == 0 {
            0.0
        } else {
            self.credited as f64 / d as f64
        }
    }

    /// A failed record for an episode that could not run.
    pub fn input_error(key: EpisodeKey, task: Option<&Task>, reason: String) -> EpisodeRecord {
        EpisodeRecord {
            key,
            credited: 0,
            total: task.map_or(0, |t| t.goal_entries().iter().map(|e| e.items.len()).sum()),
            excluded: 0,
            forced: 0,
            success: false,
            plan: vec![],
            canonical: task.map_or_else(Vec::new, |t| {
                t.spec.steps.iter().map(|s| s.skill.to_string()).collect()
            }),
            plan_matches: 0,
            plan_steps: task.map_or(0, |t| t.spec.steps.len()),
            len: 0,
            qa_correct: 0,
            qa_total: 0,
            explore_actions: 0,
            found_hidden: false,
            decisions_correct: 0,
            decisions_total: 0,
            ticks: 0,
            usage: Usage::default(),
            culprit: Some(Culprit::Input),
            reason: Some(reason),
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

struct Run<'a> {
    task: &'a Task,
    cfg: &'a EpisodeConfig,
    rng: ChaCha8Rng,
    state: WorldState,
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
    log_atoms: Vec<Predicate>,
    first_true: Vec<Option<usize>>,
    true_at_start: Vec<bool>,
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
    fn view(&self) -> View {
        View::of(&self.task.info, &self.state)
    }

    fn obs(&self, segment: Option<usize>) -> Observation {
        Observation {
            tick: self.tick,
            segment,
            step_instruction: segment
                .and_then(|s| self.task.spec.steps.get(s))
                .map(|s| s.instruction.clone()),
            view: self.view(),
            last: self.last.clone(),
            image: None,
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
    fn log(&mut self) {
        let info = &self.task.info;
        for o in &info.objects {
            if self.state.visible(info, o) {
                self.seen.insert(o.clone());
            }
        }
        for (i, a) in self.log_atoms.iter().enumerate() {
            if self.first_true[i].is_none() && self.state.eval(info, a) {
                self.first_true[i] = Some(self.tick);
            }
        }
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

    fn settle(&mut self, credit: bool) -> usize {
        let n = self.monitor.settle(&self.task.info, &self.state).len();
        if credit {
            self.credited += n;
        }
        n
    }

    /// Executes one subgoal: one tick.
    fn execute(&mut self, d: &Decision, segment: Option<usize>) {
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
        self.tick += 1;
        let noise =
            self.cfg.executor_failure > 0.0 && unit(&mut self.rng) < self.cfg.executor_failure;
        let mut probe = self.state.clone();
        let result = probe.apply(&self.task.info, &skill);
        let (ok, error) = match (result, noise) {
            (Err(e), _) => {
                self.note_fault(
                    Culprit::Planner,
                    format!("tick {}: {skill} refused: {e}", self.tick),
                );
                (false, Some(e.to_string()))
            }
            (Ok(()), true) => {
                self.note_fault(
                    Culprit::Executor,
                    format!("tick {}: System 1 failed {skill}", self.tick),
                );
                (false, Some("System 1 did not complete the subgoal".into()))
            }
            (Ok(()), false) => {
                self.state = probe;
                for h in &self.task.spec.memory.hidden_objects {
                    if self.state.visible(&self.task.info, h) {
                        self.found.insert(h.clone());
                    }
                }
                (true, None)
            }
        };
        self.last = Some(Feedback { skill, ok, error });
        self.settle(true);
        self.log();
    }

    /// Free-running and anchor mode alike: deterministic events after completed steps. Returns
    /// whether anything fired.
    fn fire_step_events(&mut self) -> bool {
        let before = self.fired.len();
        for s in 0..self.task.spec.steps.len() {
            if self.monitor.step_done(s) && self.fired.insert((0, s)) {
                self.task.apply_step_events(&mut self.state, s);
                if self.cfg.switching == Switching::Free {
                    for d in &self.task.spec.disturbances {
                        if let Trigger::EverySegment { from } = d.when
                            && s + 1 >= from
                            && s + 1 < self.task.spec.steps.len()
                        {
                            self.displace(&d.event.clone(), s);
                        }
                    }
                }
                self.log();
            }
        }
        self.fired.len() != before
    }

    /// A seeded displacement (RC `handle_dynamic_movement`): the step's related object with
    /// probability `p`, else an unrelated one, moved to another workspace region.
    fn displace(&mut self, event: &SceneEvent, step: usize) {
        let info = self.task.info.clone();
        let movable = |s: &WorldState, o: &str| {
            info.is_object(o)
                && s.held.as_deref() != Some(o)
                && s.visible(&info, o)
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
                    .filter(|o| movable(&self.state, o))
                    .map(str::to_string);
                let pool: Vec<String> = self
                    .task
                    .unrelated_objects()
                    .into_iter()
                    .filter(|o| movable(&self.state, o))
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
                apply_fixed_event(&mut self.state, other);
                None
            }
        };
        let Some(obj) = who.filter(|o| movable(&self.state, o)) else {
            return;
        };
        let here = self.state.objects.get(&obj).cloned();
        let choices: Vec<&str> = info
            .workspace_regions()
            .into_iter()
            .filter(|r| here.as_ref() != Some(&Loc::Region(r.to_string())))
            .collect();
        if choices.is_empty() {
            return;
        }
        let pick = if self.toggle.is_multiple_of(2) {
            0
        } else {
            choices.len() - 1
        };
        let offset = (self.rng.next_u64() % choices.len() as u64) as usize;
        let to = choices[(pick + offset) % choices.len()];
        self.toggle += 1;
        self.state.displace(&obj, Loc::Region(to.to_string()));
        self.log();
    }
}

/// Runs one episode. `anchors` are the task's symbolic anchor states ([`Task::anchors`]).
pub fn run_episode(
    task: &Task,
    anchors: &[WorldState],
    planner: &mut dyn Planner,
    cfg: &EpisodeConfig,
    key: EpisodeKey,
) -> EpisodeRecord {
    let k = task.spec.steps.len();
    let skip = task.steps_done_at_start().min(k.saturating_sub(1));
    let log_atoms = tracked_atoms(task);
    let n_atoms = log_atoms.len();
    let mut run = Run {
        task,
        cfg,
        rng: ChaCha8Rng::seed_from_u64(key.seed),
        state: if skip > 0 {
            anchors[skip].clone()
        } else {
            task.start_state()
        },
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
        log_atoms,
        first_true: vec![None; n_atoms],
        true_at_start: vec![false; n_atoms],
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
    run.settle(false);
    run.log();
    for (i, a) in run.log_atoms.iter().enumerate() {
        run.true_at_start[i] = run.state.eval(&task.info, a);
    }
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
        let mut plan: Option<Vec<Decision>> = match cfg.protocol {
            Protocol::GtPlan => Some(gt),
            Protocol::Planner => {
                let o = run.obs(None);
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
            Switching::Anchor => {
                #[allow(clippy::needless_range_loop)]
                for s in 0..k {
                    let teleport = s > 0 && !(skip > 0 && s == skip) && s >= skip;
                    if s < skip {
                        // Observation Mismatching: the lagging instruction of segment s runs on the
                        // already-advanced scene.
                    } else if teleport {
                        run.state = anchors[s].clone();
                        run.forced += run.monitor.force_before(s);
                        for p in 0..s {
                            run.fired.insert((0, p));
                        }
                        run.settle(false);
                        run.log();
                    } else if s > 0 {
                        for p in 0..s {
                            if run.fired.insert((0, p)) {
                                task.apply_step_events(&mut run.state, p);
                            }
                        }
                        run.settle(false);
                        run.log();
                    }
                    let disturb: Vec<SceneEvent> = task
                        .spec
                        .disturbances
                        .iter()
                        .filter(|d| matches!(d.when, Trigger::EverySegment { from } if teleport && s >= from))
                        .map(|d| d.event.clone())
                        .collect();
                    planner.observe(&run.obs(Some(s)));
                    let mut used = 0;
                    while used < cfg.segment_ticks {
                        // The segment's step is complete: the rest of the segment is idle.
                        if plan.is_none() && run.monitor.step_done(s) {
                            break;
                        }
                        let d = match (&plan, cfg.protocol) {
                            (Some(p), _) => {
                                if used > 0 {
                                    break;
                                }
                                match p.get(s) {
                                    Some(d) => d.clone(),
                                    None => break,
                                }
                            }
                            (None, _) => match planner.next(&run.obs(Some(s))) {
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
                            },
                        };
                        if d.subgoal.is_none() {
                            break;
                        }
                        run.execute(&d, Some(s));
                        used += 1;
                        planner.observe(&run.obs(Some(s)));
                        let mut changed = run.fire_step_events();
                        if used == 1 {
                            for ev in &disturb {
                                run.displace(ev, s);
                                changed = true;
                            }
                        }
                        if changed {
                            planner.observe(&run.obs(Some(s)));
                        }
                    }
                    if run.errors >= cfg.max_planner_errors {
                        break;
                    }
                }
            }
            Switching::Free => {
                let budget = k * cfg.segment_ticks;
                let mut idx = 0;
                while run.tick < budget {
                    let d = match plan.as_mut() {
                        Some(p) => match p.get(idx) {
                            Some(d) => d.clone(),
                            None => break,
                        },
                        None => match planner.next(&run.obs(None)) {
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
                        },
                    };
                    idx += 1;
                    if d.subgoal.is_none() {
                        break;
                    }
                    run.execute(&d, None);
                    planner.observe(&run.obs(None));
                    if run.fire_step_events() {
                        planner.observe(&run.obs(None));
                    }
                }
            }
        }
    }
    run.settle(true);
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
    // VideoQA from the predicate log.
    let (qa_correct, qa_total) = videoqa(&mut run, planner);
    let total = run.monitor.total();
    let lasting_ok = task
        .final_goal()
        .iter()
        .filter(|p| p.is_lasting())
        .all(|p| run.state.eval(&task.info, p));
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
        qa_correct,
        qa_total,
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

fn norm(s: &str) -> String {
    s.chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_lowercase()
}

/// Generates binary questions from the predicate log (atoms that became true during the episode are
/// "yes", atoms that never held are "no", one ordering question when two atoms happened), adds the
/// task's authored items, and scores the planner's answers.
fn videoqa(run: &mut Run, planner: &mut dyn Planner) -> (usize, usize) {
    let mut yes: Vec<usize> = Vec::new();
    let mut no: Vec<usize> = Vec::new();
    for i in 0..run.log_atoms.len() {
        match run.first_true[i] {
            Some(_) if !run.true_at_start[i] => yes.push(i),
            None => no.push(i),
            _ => {}
        }
    }
    let half = run.cfg.qa_questions / 2;
    let pick = |v: &mut Vec<usize>, n: usize, rng: &mut ChaCha8Rng| -> Vec<usize> {
        let mut out = Vec::new();
        while out.len() < n && !v.is_empty() {
            let j = (rng.next_u64() % v.len() as u64) as usize;
            out.push(v.swap_remove(j));
        }
        out
    };
    let ys = pick(&mut yes, half, &mut run.rng);
    let ns = pick(&mut no, run.cfg.qa_questions - half, &mut run.rng);
    let mut items: Vec<(String, QaQuery, bool)> = Vec::new();
    for &i in ys.iter().chain(&ns) {
        let p = run.log_atoms[i].clone();
        items.push((
            format!(
                "During the episode, was it ever the case that {}?",
                p.phrase()
            ),
            QaQuery::Happened { pred: p },
            run.first_true[i].is_some(),
        ));
    }
    if ys.len() >= 2 {
        let (a, b) = (ys[0], ys[1]);
        items.push((
            format!(
                "Did it happen that {} before {}?",
                run.log_atoms[a].phrase(),
                run.log_atoms[b].phrase()
            ),
            QaQuery::Before {
                first: run.log_atoms[a].clone(),
                second: run.log_atoms[b].clone(),
            },
            run.first_true[a] < run.first_true[b],
        ));
    }
    for q in &run.task.spec.videoqa {
        let truth = match &q.query {
            QaQuery::Happened { pred } => run.log_atoms.iter().position(|a| a == pred).map_or_else(
                || run.state.eval(&run.task.info, pred),
                |i| run.first_true[i].is_some(),
            ),
            QaQuery::Before { first, second } => {
                let f = |p: &Predicate| {
                    run.log_atoms
                        .iter()
                        .position(|a| a == p)
                        .and_then(|i| run.first_true[i])
                };
                matches!((f(first), f(second)), (Some(x), Some(y)) if x < y)
            }
            QaQuery::AtEnd { pred } => run.state.eval(&run.task.info, pred),
        };
        items.push((q.question.clone(), q.query.clone(), truth));
    }
    let mut correct = 0;
    for (q, query, truth) in &items {
        match planner.answer(q, query) {
            Ok(a) if a == *truth => correct += 1,
            Ok(_) => {}
            Err(e) => run.note_fault(Culprit::Planner, format!("videoqa: {e}")),
        }
    }
    (correct, items.len())
}

/// Helper for tests and tools: the GT plan as `(skill, explore?)` pairs.
pub fn gt_steps(task: &Task) -> Vec<(Skill, bool)> {
    task.spec
        .steps
        .iter()
        .map(|s| (s.skill.clone(), s.mode == StepMode::Explore))
        .collect()
}
