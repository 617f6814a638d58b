//! One skill as a resumable state machine over closed-loop waypoint following.
//!
//! A [`SkillRunner`] is asked for one action per 20 Hz control step. It keeps a queue of
//! motion operations (move to a pose, hold the pose while the gripper acts) and, between them,
//! decision points that read the simulator (is the object in the hand, did the drawer move,
//! does the goal predicate hold) and queue the next operations, retry another grasp, or end
//! with success or a named [`Failure`].
//!
//! This module holds the runner's state, its public types and the dispatch from a skill's
//! action to its state machine ([`SkillRunner::decide`]). The rest is split by concern:
//!
//! - [`motion`]: the operation queue (move, hold, squeeze, settle, decide) and its
//!   interpreter, with stall detection; the helpers that queue operations.
//! - [`pose`]: hand orientations (top-down, from the front, leaning at the edge of the reach)
//!   and the choice of a yaw the wrist can turn to.
//! - [`hand`]: the box model of the hand and fingers, checked against obstacles' boxes.
//! - [`grasp`]: grasp candidates (across the short side, round a rim, on a handle) ranked
//!   by a dry run of the hand against the scene.
//! - [`target`]: where a held object goes in a region and how it is turned to fit.
//! - [`enclosure`]: regions under a roof (a microwave, a shelf) and the pose that sets an
//!   object into one sideways.
//! - One file per skill state machine: [`pick`], [`place`] (with inserting into an enclosure
//!   and setting down to grasp again), [`drawer`] (open and close; hinged parts go on to
//!   [`door`]), [`knob`], [`slide`] (push and pull) and [`pour`].
//!
//! Debug output goes through `tracing` (target `cerebra_skills::runner::…`): `debug` for
//! decisions (grasp candidates, place and insert targets, drawer handles), `trace` for per-step
//! output (each finished move, each enclosure pose tried, scene geoms), inside a `skill` span.

mod door;
mod drawer;
mod enclosure;
mod grasp;
mod hand;
mod knob;
mod motion;
mod pick;
mod place;
mod pose;
mod pour;
mod slide;
mod target;

use std::collections::VecDeque;

use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};
use cerebra_world::{ActionType, Skill};
use serde::{Deserialize, Serialize};

use crate::geometry::{Aabb, Gripper, collision_geoms};
use crate::math::Mat3;

use enclosure::Enclosure;
use grasp::Grasp;
use motion::{Op, Tick};
use pour::PourEntry;

pub use pose::down;

/// Why a skill failed.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// No grasp candidate closed on the object.
    NoReachableGrasp,
    /// The object was grasped but fell out of the hand.
    Slipped,
    /// The motion could not move the part (drawer, door, knob) far enough.
    Blocked,
    /// The skill ran out of control steps.
    TimedOut,
    /// A place or pour was asked for with the object not in the hand.
    NotHolding,
    /// The motion finished but the skill's predicate does not hold.
    Missed,
    /// The skill names something the scene lacks, or an action the controller cannot do here.
    Unsupported(String),
}

impl Failure {
    /// A short stable label (`no_reachable_grasp`, `unsupported`).
    pub fn label(&self) -> &'static str {
        match self {
            Failure::NoReachableGrasp => "no_reachable_grasp",
            Failure::Slipped => "slipped",
            Failure::Blocked => "blocked",
            Failure::TimedOut => "timed_out",
            Failure::NotHolding => "not_holding",
            Failure::Missed => "missed",
            Failure::Unsupported(_) => "unsupported",
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Unsupported(why) => write!(f, "unsupported: {why}"),
            other => f.write_str(other.label()),
        }
    }
}

/// What the runner wants this control step.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Send this action.
    Act([f64; 7]),
    /// The skill succeeded.
    Done,
    /// The skill failed.
    Failed(Failure),
}

/// Settings of the scripted controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Control steps a skill may take before it times out. Default 600 (30 s).
    pub max_steps: usize,
    /// Grasp attempts before a pick gives up. Default 3.
    pub grasp_attempts: usize,
    /// Translation speed cap for free moves, in action units. Default 1.
    pub travel_speed: f64,
    /// Translation speed cap near contact. Default 0.35.
    pub contact_speed: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_steps: 600,
            grasp_attempts: 3,
            travel_speed: 1.0,
            contact_speed: 0.35,
        }
    }
}

/// Where a skill's state machine resumes: the decision point an [`Op::Decide`] reaches once
/// the operations queued before it are done. Each skill gives the stages its own meaning.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    Start,
    Closed,
    Lifted,
    Released,
    Grabbed,
    Pulled,
    Verify,
}

/// Runs one skill.
#[derive(Debug, Clone)]
pub struct SkillRunner {
    /// The `skill` span the runner's debug output goes in (entered for each step).
    span: tracing::Span,
    skill: Skill,
    settings: Settings,
    gripper: Gripper,
    ops: VecDeque<Op>,
    steps: usize,
    op_steps: usize,
    attempt: usize,
    grasps: Vec<Grasp>,
    start_z: f64,
    /// How far the current lift rises.
    rise: f64,
    /// Hand rotation used for the part being worked (drawers, knobs).
    work_rot: Option<Mat3>,
    /// The handle of the part being worked.
    handle: Option<Aabb>,
    /// The object to pick was seen at rest (or waited for) before the grasps were planned.
    settled: bool,
    /// Where the hand withdraws to, horizontally, after letting go inside an enclosed region.
    withdraw: Option<[f64; 3]>,
    /// Grasping the object again, to fit it into this enclosure.
    regrasp: Option<Enclosure>,
    /// The object was grasped again once already.
    regrasped: bool,
    /// Push and pull: how often this try pushed on after the object stopped short.
    nudges: usize,
    /// Pour: the poured object's body position and quaternion and the target's position at
    /// every control step of the tilt, as the goal monitor logs them.
    pour_log: Option<Vec<PourEntry>>,
}

impl SkillRunner {
    /// A runner for `skill` in `task`'s scene, as `sim` stands now.
    pub fn new(
        task: &CompiledTask,
        sim: &Sim,
        skill: &Skill,
        settings: Settings,
    ) -> Result<Self, Failure> {
        let gripper = Gripper::resolve(sim)
            .ok_or_else(|| Failure::Unsupported("the scene has no Panda gripper".into()))?;
        for a in &skill.args {
            if task.scene.object(a).is_none() && sim.model().id(ObjKind::Site, a).is_none() {
                return Err(Failure::Unsupported(format!(
                    "'{a}' is neither an object nor a region of this scene"
                )));
            }
        }
        Ok(SkillRunner {
            span: tracing::debug_span!("skill", skill = %skill),
            skill: skill.clone(),
            settings,
            gripper,
            ops: VecDeque::from([Op::Decide(Stage::Start)]),
            steps: 0,
            op_steps: 0,
            attempt: 0,
            grasps: Vec::new(),
            start_z: 0.0,
            rise: 0.0,
            work_rot: None,
            handle: None,
            settled: false,
            withdraw: None,
            regrasp: None,
            regrasped: false,
            nudges: 0,
            pour_log: None,
        })
    }

    /// The skill.
    pub fn skill(&self) -> &Skill {
        &self.skill
    }

    /// Control steps taken so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The next command.
    pub fn next(&mut self, task: &CompiledTask, sim: &Sim) -> Command {
        let _skill = self.span.clone().entered();
        let c = self.next_command(task, sim);
        if matches!(c, Command::Act(_))
            && self.pour_log.is_some()
            && let Some(entry) = self.pour_entry(task, sim)
            && let Some(log) = self.pour_log.as_mut()
        {
            log.push(entry);
        }
        c
    }

    fn next_command(&mut self, task: &CompiledTask, sim: &Sim) -> Command {
        loop {
            if self.steps >= self.settings.max_steps {
                return Command::Failed(Failure::TimedOut);
            }
            match self.tick(sim) {
                None => return Command::Done,
                Some(Tick::Act(a)) => return Command::Act(a),
                Some(Tick::Finished) => {}
                Some(Tick::Decide(stage)) => {
                    if let Some(end) = self.decide(task, sim, stage) {
                        return end;
                    }
                }
            }
        }
    }

    /// The scene object `name`.
    fn object<'a>(&self, task: &'a CompiledTask, name: &str) -> Result<&'a ObjectInfo, Failure> {
        task.scene
            .object(name)
            .ok_or_else(|| Failure::Unsupported(format!("'{name}' is not an object")))
    }

    /// Takes the decision point `stage` of the skill's state machine: one arm per action type
    /// (a new skill's machine gets its file and its arm here). `None` while the skill goes on
    /// (it queued more operations), else how it ended.
    fn decide(&mut self, task: &CompiledTask, sim: &Sim, stage: Stage) -> Option<Command> {
        let _stage = tracing::debug_span!("decide", ?stage).entered();
        let r = match self.skill.action {
            ActionType::Pick => self.pick(task, sim, stage, 0.15),
            ActionType::Lift => self.pick(task, sim, stage, 0.30),
            ActionType::PlaceOn | ActionType::PlaceIn | ActionType::Stack => {
                self.place(task, sim, stage)
            }
            ActionType::Open | ActionType::Close => self.articulate(task, sim, stage),
            ActionType::TurnOn | ActionType::TurnOff => self.knob(task, sim, stage),
            ActionType::Push | ActionType::Pull => self.slide(task, sim, stage),
            ActionType::Pour => self.pour(task, sim, stage),
        };
        match r {
            Ok(Some(c)) => Some(c),
            Ok(None) => None,
            Err(f) => Some(Command::Failed(f)),
        }
    }

    /// Whether the hand holds `name`: the fingers are apart and touch it.
    fn holding(&self, task: &CompiledTask, sim: &Sim, name: &str) -> bool {
        let Some(o) = task.scene.object(name) else {
            return false;
        };
        let g = collision_geoms(sim, o);
        self.gripper.opening(sim) > 0.003 && self.gripper.touches(sim, &g)
    }

    /// Done when the skill's symbolic effect holds in the simulator, else missed.
    fn verify(&self, task: &CompiledTask, sim: &Sim) -> Result<Option<Command>, Failure> {
        if tracing::enabled!(tracing::Level::DEBUG)
            && let Some(b) = cerebra_env::body_of(sim, self.skill.object())
        {
            tracing::debug!(object_at = ?sim.xpos(b), "verify");
        }
        let atom = self.skill.effect().words();
        match cerebra_env::predicates::eval_atom(&task.scene, sim, &atom) {
            Ok(true) => Ok(Some(Command::Done)),
            Ok(false) => Err(Failure::Missed),
            Err(e) => Err(Failure::Unsupported(e.to_string())),
        }
    }
}

/// The robot base position (`robot0_base`).
pub(super) fn robot_base(sim: &Sim) -> [f64; 3] {
    sim.model()
        .id(ObjKind::Body, "robot0_base")
        .and_then(|b| sim.xpos(b))
        .unwrap_or([-0.66, 0.0, 0.9])
}

/// The horizontal distance (m) of `p` from the robot base: how far out the arm reaches for it.
pub(super) fn horizontal_reach(sim: &Sim, p: [f64; 3]) -> f64 {
    let base = robot_base(sim);
    crate::math::norm([p[0] - base[0], p[1] - base[1], 0.0])
}
