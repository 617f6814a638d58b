//! One skill as a resumable state machine over closed-loop waypoint following.
//!
//! A [`SkillRunner`] is asked for one action per 20 Hz control step. It keeps a queue of
//! motion operations (move to a pose, hold the pose while the gripper acts) and, between them,
//! decision points that read the simulator (is the object in the hand, did the drawer move,
//! does the goal predicate hold) and queue the next operations, retry another grasp, or end
//! with success or a named [`Failure`].

use std::collections::VecDeque;

use cerebra_assets::{Articulation, ClassInfo, Cmp, JointTest};
use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};
use cerebra_world::{ActionType, Skill};
use serde::{Deserialize, Serialize};

use crate::geometry::{
    Aabb, Gripper, SiteBox, collision_geoms, joint, joint_q, obstacle_geoms, planar_shape,
    surface_at, world_bounds,
};
use crate::math::{Mat3, add, column, mat_mul, norm, rot_z, scale, sub, unit, wrap, yaw_of};
use crate::servo::{self, Target};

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

#[derive(Debug, Clone)]
enum Op {
    Move {
        target: Target,
        tol: f64,
        speed: f64,
        budget: usize,
        /// Best position error so far and the step it was reached (stall detection).
        best: (f64, usize),
    },
    Hold {
        grip: f64,
        steps: usize,
        at: Option<Target>,
    },
    /// Close until the fingers stop moving (at least `min`, at most `max` steps).
    Squeeze {
        min: usize,
        max: usize,
        at: Option<Target>,
        last: f64,
        /// Consecutive steps the fingers have not moved.
        still: usize,
    },
    /// Hold the hand still until `body` comes to rest (its pose changes by under 0.5 mm or
    /// 0.005 rad a step for 3 steps running), at most `max` steps.
    Settle {
        body: usize,
        max: usize,
        last: Option<([f64; 3], Mat3)>,
        still: usize,
        at: Option<Target>,
    },
    Decide(Stage),
}

const OPEN: f64 = -1.0;
const CLOSE: f64 = 1.0;
/// Highest grip-site z the arm is sent to.
const CEILING: f64 = 1.45;
/// Highest grip-site z a lift goes to, unless that is less than 5 cm up.
const LIFT_TOP: f64 = 1.30;

/// The grip-site height a lift by `lift` from `z` goes to. From a high surface (a cabinet's
/// top) the full lift would take the arm to the top of its reach, a posture it comes out of
/// with the hand twisted; LIBERO's `up` (1 m) is met well below.
fn lift_height(z: f64, lift: f64) -> f64 {
    (z + lift).min(LIFT_TOP.max(z + 0.05))
}

/// A grasp: grip-site point and hand yaw.
#[derive(Debug, Clone, Copy)]
struct Grasp {
    point: [f64; 3],
    yaw: f64,
    /// Lean the approach away from the robot (a fallback near the edge of the reach).
    tilt: bool,
    /// Roll of the hand about its closing axis (rad): a lean that keeps the wrist clear of
    /// something overhead (an open drawer) while the fingers still straddle the same point.
    lean: f64,
    /// Tilt of the closing axis out of the horizontal (rad, about the site's y axis): one end
    /// of the hand rises over something beside the object.
    pitch: f64,
}

/// Runs one skill.
#[derive(Debug, Clone)]
pub struct SkillRunner {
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

/// One pour-monitor entry: the poured object's body position and quaternion, the target's
/// position.
type PourEntry = ([f64; 3], [f64; 4], [f64; 3]);

/// A region under a fixed roof (a microwave's cavity, a shelf's compartment): entered sideways.
#[derive(Debug, Clone)]
struct Enclosure {
    centre: [f64; 3],
    /// Half extents along the world axes.
    ext: [f64; 3],
    floor: f64,
    ceiling: f64,
    /// The roof's and walls' geoms (the region's body's, less those under the floor).
    roof: Vec<usize>,
    /// Outward horizontal normal of the open side.
    out: [f64; 3],
}

/// LIBERO's `(open, close)` or `(on, off)` joint tests of a category, from the assets class table.
fn joint_tests(category: &str) -> Option<(JointTest, JointTest)> {
    match ClassInfo::of(category)?.articulation()? {
        Articulation::OpenClose { open, close, .. } => Some((open, close)),
        Articulation::OnOff { on, off, .. } => Some((on, off)),
        _ => None,
    }
}

/// The direction a test asks the joint to move in: +1 for `q > v`, −1 for `q < v`.
fn direction(t: &JointTest) -> f64 {
    match t.cmp {
        Cmp::Gt | Cmp::Ge => 1.0,
        Cmp::Lt | Cmp::Le => -1.0,
    }
}

/// Horizontal distance from the robot base beyond which grasps lean outwards by [`FAR_LEAN`].
const FAR_REACH: f64 = 0.76;
/// The outward lean (rad) of grasps beyond [`FAR_REACH`].
const FAR_LEAN: f64 = 0.15;

/// Downward pitch of the approach to a drawer handle.
const DRAWER_PITCH: f64 = 0.45;

/// The grip-site rotation that approaches a handle against `pull` (horizontal), pitched down
/// by `pitch`, with the fingers closing in the vertical plane.
pub fn front_grasp(pull: [f64; 3], pitch: f64) -> Mat3 {
    let back = unit([-pull[0], -pull[1], 0.0]);
    let (s, c) = pitch.sin_cos();
    let z = [back[0] * c, back[1] * c, -s];
    // Closing axis: in the vertical plane of the approach, perpendicular to it, pointing down.
    let x = [back[0] * s, back[1] * s, c];
    let x = scale(x, -1.0);
    let y = crate::math::cross(z, x);
    crate::math::from_columns(x, y, z)
}

/// The top-down grip-site rotation with the fingers closing along the world direction `yaw`
/// (the site's x axis; its z axis points down).
pub fn down(yaw: f64) -> Mat3 {
    mat_mul(
        &rot_z(yaw),
        &[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0],
    )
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

    /// The poured object's body position and quaternion and the target's position now.
    fn pour_entry(&self, task: &CompiledTask, sim: &Sim) -> Option<([f64; 3], [f64; 4], [f64; 3])> {
        let a = cerebra_env::body_of(sim, self.skill.object())?;
        let t = self.skill.target()?;
        let pb = match task.scene.object(t) {
            Some(_) => sim.xpos(cerebra_env::body_of(sim, t)?)?,
            None => sim.site_xpos(sim.model().id(ObjKind::Site, t)?)?,
        };
        Some((sim.xpos(a)?, sim.xquat(a)?, pb))
    }

    fn next_command(&mut self, task: &CompiledTask, sim: &Sim) -> Command {
        loop {
            if self.steps >= self.settings.max_steps {
                return Command::Failed(Failure::TimedOut);
            }
            let Some(op) = self.ops.front_mut() else {
                return Command::Done;
            };
            let (pos, rot) = self.gripper.pose(sim);
            match op {
                Op::Move {
                    target,
                    tol,
                    speed,
                    budget,
                    best,
                } => {
                    let (ep, er) = servo::error(pos, &rot, target);
                    if ep < best.0 - 0.001 {
                        *best = (ep, self.op_steps);
                    }
                    // Blocked: no progress for 15 steps once the rotation is done.
                    let stalled = self.op_steps > best.1 + 15 && er < 0.1;
                    if (ep < *tol && er < 0.06) || self.op_steps >= *budget || stalled {
                        if std::env::var_os("CEREBRA_SKILL_TRACE").is_some() {
                            eprintln!(
                                "  move to {:?}: {} steps, error {ep:.3} m {er:.3} rad{}",
                                target.pos.map(|x| (x * 1000.0).round() / 1000.0),
                                self.op_steps,
                                if stalled { ", stalled" } else { "" }
                            );
                        }
                        self.ops.pop_front();
                        self.op_steps = 0;
                        continue;
                    }
                    let gain = if ep < 0.03 { 2.0 } else { 1.0 };
                    let a = servo::action(pos, &rot, target, *speed, gain);
                    self.op_steps += 1;
                    self.steps += 1;
                    return Command::Act(a);
                }
                Op::Hold { grip, steps, at } => {
                    if self.op_steps >= *steps {
                        self.ops.pop_front();
                        self.op_steps = 0;
                        continue;
                    }
                    let t = *at.get_or_insert(Target {
                        pos,
                        rot,
                        grip: *grip,
                    });
                    let a = servo::action(pos, &rot, &t, self.settings.contact_speed, 2.0);
                    self.op_steps += 1;
                    self.steps += 1;
                    return Command::Act(a);
                }
                Op::Squeeze {
                    min,
                    max,
                    at,
                    last,
                    still,
                } => {
                    let opening = self.gripper.opening(sim);
                    if (*last - opening).abs() < 0.0005 {
                        *still += 1;
                    } else {
                        *still = 0;
                    }
                    *last = opening;
                    // Done once the fingers have stopped for 3 steps running: a pause while
                    // the first finger pushes the object is not the end of the closing.
                    if self.op_steps >= *max || (self.op_steps >= *min && *still >= 3) {
                        self.ops.pop_front();
                        self.op_steps = 0;
                        continue;
                    }
                    let t = *at.get_or_insert(Target {
                        pos,
                        rot,
                        grip: CLOSE,
                    });
                    let mut a = servo::action(pos, &rot, &t, self.settings.contact_speed, 2.0);
                    // Compliant across the fingers: the first finger to touch pushes the hand
                    // until the other one closes too.
                    let c = column(&rot, 0);
                    let along = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
                    for i in 0..3 {
                        a[i] -= along * c[i];
                    }
                    if let Some(Op::Squeeze { at: Some(t), .. }) = self.ops.front_mut() {
                        let d = crate::math::dot(sub(pos, t.pos), c);
                        t.pos = add(t.pos, scale(c, d));
                    }
                    self.op_steps += 1;
                    self.steps += 1;
                    return Command::Act(a);
                }
                Op::Settle {
                    body,
                    max,
                    last,
                    still,
                    at,
                } => {
                    let now = (
                        sim.xpos(*body).unwrap_or_default(),
                        sim.xmat(*body).unwrap_or(crate::math::IDENTITY),
                    );
                    if let Some((p0, r0)) = last {
                        let dp = norm(sub(now.0, *p0));
                        let dr = (0..9).map(|i| (now.1[i] - r0[i]).abs()).fold(0.0, f64::max);
                        if dp < 0.0005 && dr < 0.005 {
                            *still += 1;
                        } else {
                            *still = 0;
                        }
                    }
                    *last = Some(now);
                    if *still >= 3 || self.op_steps >= *max {
                        self.ops.pop_front();
                        self.op_steps = 0;
                        continue;
                    }
                    let t = *at.get_or_insert(Target {
                        pos,
                        rot,
                        grip: OPEN,
                    });
                    let a = servo::action(pos, &rot, &t, self.settings.contact_speed, 2.0);
                    self.op_steps += 1;
                    self.steps += 1;
                    return Command::Act(a);
                }
                Op::Decide(stage) => {
                    let stage = *stage;
                    self.ops.pop_front();
                    self.op_steps = 0;
                    if let Some(end) = self.decide(task, sim, stage) {
                        return end;
                    }
                }
            }
        }
    }

    fn object<'a>(&self, task: &'a CompiledTask, name: &str) -> Result<&'a ObjectInfo, Failure> {
        task.scene
            .object(name)
            .ok_or_else(|| Failure::Unsupported(format!("'{name}' is not an object")))
    }

    fn mv(&mut self, pos: [f64; 3], rot: Mat3, grip: f64, tol: f64, speed: f64) {
        self.mv_within(pos, rot, grip, tol, speed, 150);
    }

    /// Like [`SkillRunner::mv`], giving up after `budget` control steps.
    fn mv_within(
        &mut self,
        pos: [f64; 3],
        rot: Mat3,
        grip: f64,
        tol: f64,
        speed: f64,
        budget: usize,
    ) {
        let pos = [pos[0], pos[1], pos[2].min(CEILING)];
        self.ops.push_back(Op::Move {
            target: Target { pos, rot, grip },
            tol,
            speed,
            budget,
            best: (f64::INFINITY, 0),
        });
    }

    fn hold(&mut self, grip: f64, steps: usize) {
        self.ops.push_back(Op::Hold {
            grip,
            steps,
            at: None,
        });
    }

    fn squeeze(&mut self) {
        self.ops.push_back(Op::Squeeze {
            min: 6,
            max: 30,
            at: None,
            last: f64::INFINITY,
            still: 0,
        });
    }

    /// Starts the skill over while fewer than `tries` attempts were made; then it is blocked.
    fn retry(&mut self, tries: usize) -> Result<Option<Command>, Failure> {
        self.attempt += 1;
        if self.attempt < tries {
            self.then(Stage::Start);
            Ok(None)
        } else {
            Err(Failure::Blocked)
        }
    }

    /// Opens the hand, rises by `rise` and checks the result.
    fn let_go(&mut self, sim: &Sim, rise: f64) {
        let (p, rot) = self.gripper.pose(sim);
        self.hold(OPEN, 6);
        self.mv(add(p, [0.0, 0.0, rise]), rot, OPEN, 0.02, 0.6);
        self.then(Stage::Verify);
    }

    /// Objects dropped at reset may still be falling or rocking: the first call waits for `body`
    /// to come to rest and starts the skill again (true), later calls do nothing (false).
    fn await_rest(&mut self, body: usize) -> bool {
        if self.settled {
            return false;
        }
        self.settled = true;
        self.ops.push_back(Op::Settle {
            body,
            max: 40,
            last: None,
            still: 0,
            at: None,
        });
        self.then(Stage::Start);
        true
    }

    fn then(&mut self, stage: Stage) {
        self.ops.push_back(Op::Decide(stage));
    }

    /// Moves at a safe height to above `to` (grip-site xy), rotating to `rot` on the way.
    #[allow(clippy::too_many_arguments)]
    fn travel(
        &mut self,
        sim: &Sim,
        task: &CompiledTask,
        to: [f64; 3],
        rot: Mat3,
        grip: f64,
        carry: f64,
        skip: &[&str],
    ) {
        let (pos, _) = self.gripper.pose(sim);
        let obstacles = obstacle_geoms(task, sim, skip);
        let top = corridor_top(sim, &obstacles, pos, to, 0.07);
        let z = (top + 0.06 + carry)
            .max(to[2])
            .max(pos[2].min(to[2] + 0.15));
        let speed = self.settings.travel_speed;
        if pos[2] < z - 0.02 {
            self.mv([pos[0], pos[1], z], rot, grip, 0.02, speed);
        }
        self.mv([to[0], to[1], z], rot, grip, 0.015, speed);
    }

    /// Of `yaw + kπ` (the gripper is symmetric), the one that keeps the wrist joint inside its
    /// limits while turning least.
    fn yaw_near_current(&self, sim: &Sim, yaw: f64) -> f64 {
        self.yaw_for_turn(sim, yaw, 0.0)
    }

    /// The hand rotation for a grasp: top-down, leaning away from the robot for points near
    /// the edge of its reach (0.15 rad, up to 0.5 rad as a fallback), which buys reach without
    /// changing the grasp.
    fn grasp_rot(&self, sim: &Sim, g: &Grasp) -> Mat3 {
        let r = down(self.yaw_near_current(sim, g.yaw));
        let r = if g.lean != 0.0 {
            mat_mul(&crate::math::rot_axis(column(&r, 0), g.lean), &r)
        } else {
            r
        };
        let r = if g.pitch != 0.0 {
            mat_mul(&crate::math::rot_axis(column(&r, 1), g.pitch), &r)
        } else {
            r
        };
        let base = robot_base(sim);
        let radial = [g.point[0] - base[0], g.point[1] - base[1], 0.0];
        let reach = norm(radial);
        let drop = (base[2] + 0.35 - g.point[2]).max(0.0);
        let tilt = if g.tilt {
            ((reach + 0.5 * drop - 0.70) * 2.0).clamp(0.25, 0.5)
        } else if reach >= FAR_REACH {
            // Near the edge of the reach an upright hand straightens the elbow against its
            // limit, where the arm can no longer pull back: lean a little.
            FAR_LEAN
        } else {
            return r;
        };
        // Lean about the horizontal axis across the radial direction: the approach then points
        // down and outwards.
        let axis = unit(crate::math::cross([0.0, 0.0, 1.0], unit(radial)));
        mat_mul(&crate::math::rot_axis(axis, -tilt), &r)
    }

    /// [`front_grasp`] for `pull`, rolled by π about the approach when that turns the wrist
    /// less from where the hand is now.
    fn front_grasp_near(&self, sim: &Sim, pull: [f64; 3]) -> Mat3 {
        let r = front_grasp(pull, DRAWER_PITCH);
        let (_, cur) = self.gripper.pose(sim);
        let x = column(&r, 0);
        if crate::math::dot(x, column(&cur, 0)) >= 0.0 {
            r
        } else {
            let (y, z) = (column(&r, 1), column(&r, 2));
            crate::math::from_columns(scale(x, -1.0), scale(y, -1.0), z)
        }
    }

    /// Like [`SkillRunner::yaw_near_current`], leaving room in the wrist for a later turn of
    /// `turn` radians about world z.
    fn yaw_for_turn(&self, sim: &Sim, yaw: f64, turn: f64) -> f64 {
        let (_, rot) = self.gripper.pose(sim);
        let cur = yaw_of(column(&rot, 0));
        // The hand's yaw turns against the wrist joint: q7 ≈ const − yaw.
        let q7 = sim.qpos()[6];
        let pi = std::f64::consts::PI;
        let base = cur + wrap(yaw - cur);
        [base - pi, base, base + pi]
            .into_iter()
            .filter(|y| {
                let at = q7 - (y - cur);
                at.abs() < 2.6 && (at - turn).abs() < 2.7
            })
            .min_by(|a, b| (a - cur).abs().total_cmp(&(b - cur).abs()))
            .unwrap_or(base)
    }

    fn decide(&mut self, task: &CompiledTask, sim: &Sim, stage: Stage) -> Option<Command> {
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

    fn holding(&self, task: &CompiledTask, sim: &Sim, name: &str) -> bool {
        let Some(o) = task.scene.object(name) else {
            return false;
        };
        let g = collision_geoms(sim, o);
        self.gripper.opening(sim) > 0.003 && self.gripper.touches(sim, &g)
    }

    fn grasp_candidates(
        &self,
        task: &CompiledTask,
        sim: &Sim,
        name: &str,
    ) -> Result<Vec<Grasp>, Failure> {
        let o = self.object(task, name)?;
        let (dir, half_long, half_short, centre) = planar_shape(sim, o)
            .ok_or_else(|| Failure::Unsupported(format!("'{name}' has no geometry")))?;
        let b = world_bounds(sim, &collision_geoms(sim, o));
        let height = b.max[2] - b.min[2];
        let mut out = Vec::new();
        if 2.0 * half_short < 0.075 {
            let z = (b.max[2] - 0.035)
                .max(b.min[2] + 0.5 * height.min(0.04))
                .max(b.min[2] + 0.012);
            let p = [centre[0], centre[1], z];
            // The fingers close along the grip site's x axis: across the short side.
            let across = yaw_of(dir) + std::f64::consts::FRAC_PI_2;
            out.push(Grasp {
                point: p,
                yaw: across,
                tilt: false,
                lean: 0.0,
                pitch: 0.0,
            });
            if 2.0 * half_long < 0.075 {
                out.push(Grasp {
                    point: p,
                    yaw: yaw_of(dir),
                    tilt: false,
                    lean: 0.0,
                    pitch: 0.0,
                });
            }
            out.push(Grasp {
                point: [p[0], p[1], (z - 0.015).max(b.min[2] + 0.01)],
                yaw: across,
                tilt: false,
                lean: 0.0,
                pitch: 0.0,
            });
        } else {
            // Too wide to span. An elongated object (a pan, a moka pot) is taken by its
            // narrow end (the handle) first; round ones by the rim.
            if half_long > 1.5 * half_short {
                out.extend(handle_grasps(sim, o));
            }
            out.extend(rim_grasps(sim, o, 0.0));
        }
        // Dry run: candidates whose hand would hit another object go last; among the clear
        // ones the original order (preference) holds. At most three are tried.
        let obstacles = obstacle_geoms(task, sim, &[name]);
        let mut scored: Vec<(usize, f64, Grasp)> = out
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let rot = self.grasp_rot(sim, g);
                (i, hand_overlap(sim, &obstacles, g.point, &rot), *g)
            })
            .collect();
        // Every hand would hit something (an open drawer overhead): try each grasp again
        // lower on the object (the hand then passes under), then with the hand rolled about its
        // closing axis, the wrist leaning aside.
        if scored.iter().all(|s| s.1 > 1e-4) {
            // Round the rim, the points between the first eight.
            if 2.0 * half_short >= 0.075 && half_long <= 1.5 * half_short {
                let n = out.len();
                for (i, g) in rim_grasps(sim, o, std::f64::consts::FRAC_PI_8)
                    .into_iter()
                    .enumerate()
                {
                    let rot = self.grasp_rot(sim, &g);
                    scored.push((n + i, hand_overlap(sim, &obstacles, g.point, &rot), g));
                    out.push(g);
                }
            }
            let n = out.len();
            let floor = b.min[2] + 0.02;
            let variants = [
                (0.008, 0.0),
                (0.016, 0.0),
                (0.0, 0.35),
                (0.0, -0.35),
                (0.016, 0.35),
                (0.016, -0.35),
            ];
            let variants = variants
                .into_iter()
                .map(|(d, l)| (d, l, 0.0))
                .chain([0.3, -0.3, 0.5, -0.5].map(|p| (0.0, 0.0, p)));
            for (k, (deeper, lean, pitch)) in variants.enumerate() {
                for (i, g) in out.iter().enumerate() {
                    if deeper > 0.0 && g.point[2] - deeper < floor {
                        continue;
                    }
                    // A tilted closing axis lowers one finger: raise the grasp to keep it
                    // off the surface below.
                    let rise = 0.04 * f64::sin(pitch).abs();
                    // Not so high that the upper finger would pass over a thin object.
                    if g.point[2] + rise > b.max[2] + 0.008 {
                        continue;
                    }
                    let g = Grasp {
                        lean,
                        pitch,
                        point: [g.point[0], g.point[1], g.point[2] - deeper + rise],
                        ..*g
                    };
                    let rot = self.grasp_rot(sim, &g);
                    scored.push((
                        n * (k + 1) + i,
                        hand_overlap(sim, &obstacles, g.point, &rot),
                        g,
                    ));
                }
            }
        }
        scored.sort_by(|a, b| {
            (a.1 > 1e-4)
                .cmp(&(b.1 > 1e-4))
                .then(a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .then(a.0.cmp(&b.0))
        });
        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
            for (i, o, g) in &scored {
                eprintln!(
                    "candidate {i}: overlap {o:.4} point {:?} yaw {:.2}",
                    g.point, g.yaw
                );
                let rot = self.grasp_rot(sim, g);
                for &ob in &obstacles {
                    let d = hand_overlap(sim, &[ob], g.point, &rot);
                    if d > 1e-4 {
                        let b = world_bounds(sim, &[ob]);
                        eprintln!(
                            "    hits {:?} by {d:.4}: {:?}..{:?}",
                            sim.model().name(ObjKind::Geom, ob),
                            b.min,
                            b.max
                        );
                    }
                }
            }
        }
        let mut out: Vec<Grasp> = scored.into_iter().map(|(_, _, g)| g).collect();
        out.truncate(3);
        // Far from the robot, the best grasp again, leaning outwards, as a last try.
        let base = robot_base(sim);
        if let Some(first) = out.first().copied()
            && norm([first.point[0] - base[0], first.point[1] - base[1], 0.0]) > 0.6
        {
            out.push(Grasp {
                tilt: true,
                ..first
            });
        }
        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
            eprintln!(
                "{name}: bounds {:?} centre {:?} half {half_long:.3}/{half_short:.3} grasps {:?}",
                b, centre, out
            );
        }
        Ok(out)
    }

    fn pick(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
        lift: f64,
    ) -> Result<Option<Command>, Failure> {
        let name = self.skill.object().to_string();
        let o = self.object(task, &name)?;
        let body = cerebra_env::body_of(sim, &name)
            .ok_or(Failure::Unsupported(format!("'{name}' has no body")))?;
        let z_now = sim.xpos(body).unwrap_or_default()[2];
        match stage {
            Stage::Start => {
                if self.holding(task, sim, &name) {
                    let (p, rot) = self.gripper.pose(sim);
                    let z = lift_height(p[2], lift);
                    self.rise = z - p[2];
                    self.mv(
                        [p[0], p[1], z],
                        rot,
                        CLOSE,
                        0.02,
                        self.settings.travel_speed,
                    );
                    self.start_z = z_now;
                    self.then(Stage::Lifted);
                    return Ok(None);
                }
                // Plan the grasps on the pose the object comes to rest in.
                if self.await_rest(body) {
                    return Ok(None);
                }
                if self.attempt == 0 {
                    self.grasps = self.grasp_candidates(task, sim, &name)?;
                    if let Some(e) = &self.regrasp {
                        // Grasping again to go into an enclosure: the grasps it fits with
                        // first, from the object's box as each would hold it.
                        let og = collision_geoms(sim, o);
                        let origin = sim.xpos(body).unwrap_or_default();
                        let others = self.other_boxes(task, sim, &name);
                        let fits = |g: &Grasp| {
                            let r = self.grasp_rot(sim, g);
                            let local = crate::geometry::frame_bounds(sim, &og, g.point, &r);
                            let o = crate::math::mat_t_vec(&r, sub(origin, g.point));
                            insert_pose(sim, e, &local, o, &r, &others).is_some()
                        };
                        let mut ranked: Vec<(bool, Grasp)> =
                            self.grasps.iter().map(|g| (!fits(g), *g)).collect();
                        ranked.sort_by_key(|(k, _)| *k);
                        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                            eprintln!(
                                "regrasp {name}: {} of {} grasps fit",
                                ranked.iter().filter(|(k, _)| !k).count(),
                                ranked.len()
                            );
                        }
                        self.grasps = ranked.into_iter().map(|(_, g)| g).collect();
                    }
                }
                if self.attempt >= (self.settings.grasp_attempts + 1).min(self.grasps.len().max(1))
                {
                    return Err(Failure::NoReachableGrasp);
                }
                let g = self.grasps[self.attempt % self.grasps.len()];
                self.attempt += 1;
                self.start_z = z_now;
                let rot = self.grasp_rot(sim, &g);
                let above = sub(g.point, scale(column(&rot, 2), 0.10));
                let (p, prot) = self.gripper.pose(sim);
                if self.gripper.opening(sim) < 0.07 {
                    self.mv(
                        [p[0], p[1], p[2] + 0.04],
                        prot,
                        OPEN,
                        0.01,
                        self.settings.contact_speed,
                    );
                    self.hold(OPEN, 6);
                }
                self.travel(sim, task, above, rot, OPEN, 0.0, &[o.name.as_str()]);
                self.mv(above, rot, OPEN, 0.008, self.settings.travel_speed);
                self.mv(g.point, rot, OPEN, 0.006, self.settings.contact_speed);
                self.hold(OPEN, 2);
                self.squeeze();
                self.then(Stage::Closed);
            }
            Stage::Closed => {
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    let m = sim.model();
                    for c in sim.contacts() {
                        if self.gripper.geoms.contains(&c.geom1)
                            || self.gripper.geoms.contains(&c.geom2)
                        {
                            eprintln!(
                                "contact {:?} {:?} {:.4} at {:?}",
                                m.name(ObjKind::Geom, c.geom1),
                                m.name(ObjKind::Geom, c.geom2),
                                c.dist,
                                self.gripper.pose(sim).0
                            );
                        }
                    }
                }
                if self.gripper.opening(sim) < 0.003 {
                    self.ops.clear();
                    return self.pick(task, sim, Stage::Start, lift);
                }
                let (p, rot) = self.gripper.pose(sim);
                // Part of the object under something (an open drawer): slide it out from
                // under first, then lift.
                let others = obstacle_geoms(task, sim, &[name.as_str()]);
                let ob = world_bounds(sim, &collision_geoms(sim, o));
                let mut at = p;
                if let Some(shift) = overhead_escape(sim, &others, &ob) {
                    if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                        eprintln!("{name}: under something, sliding out by {shift:?}");
                    }
                    let up = [p[0], p[1], p[2] + 0.008];
                    self.mv(up, rot, CLOSE, 0.004, self.settings.contact_speed);
                    at = add(up, shift);
                    self.mv(at, rot, CLOSE, 0.006, self.settings.contact_speed);
                }
                let z = lift_height(p[2], lift);
                self.rise = z - p[2];
                self.mv([at[0], at[1], z], rot, CLOSE, 0.02, 0.6);
                self.then(Stage::Lifted);
            }
            Stage::Lifted => {
                if self.holding(task, sim, &name) && z_now > self.start_z + 0.5 * self.rise {
                    return Ok(Some(Command::Done));
                }
                if self.attempt < self.grasps.len().min(self.settings.grasp_attempts + 1) {
                    let (p, rot) = self.gripper.pose(sim);
                    self.hold(OPEN, 6);
                    self.mv([p[0], p[1], p[2] + 0.05], rot, OPEN, 0.02, 0.6);
                    self.then(Stage::Start);
                    return Ok(None);
                }
                return Err(if self.gripper.opening(sim) < 0.003 {
                    Failure::NoReachableGrasp
                } else {
                    Failure::Slipped
                });
            }
            _ => return Ok(Some(Command::Done)),
        }
        Ok(None)
    }

    /// The yaw turn that lines the held object's long horizontal side up with an elongated
    /// region's (0 for other targets), chosen mod π to suit the wrist.
    fn align_turn(&self, sim: &Sim, o: &ObjectInfo, target: &str) -> f64 {
        let Some(site) = sim.model().id(ObjKind::Site, target) else {
            return 0.0;
        };
        let (Some(h), Some(r)) = (sim.model().site_size(site), sim.site_xmat(site)) else {
            return 0.0;
        };
        let mut axes: Vec<(usize, f64)> = (0..3).map(|i| (i, column(&r, i)[2].abs())).collect();
        axes.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (a, b) = (axes[0].0, axes[1].0);
        let (long, short) = if h[a] >= h[b] { (a, b) } else { (b, a) };
        let Some((dir, hl, hs, _)) = planar_shape(sim, o) else {
            return 0.0;
        };
        // Round things need no turn, nor does a region the object fits either way (a table).
        if hl < 1.2 * hs || hl < 0.5 * h[short] {
            return 0.0;
        }
        let want = yaw_of(column(&r, long));
        let mut base = wrap(want - yaw_of(dir));
        if h[long] < 1.3 * h[short] {
            // A square region: line up with whichever of its sides is nearer.
            let q = std::f64::consts::FRAC_PI_2;
            base = wrap(base - q * (base / q).round());
        }
        let q7 = sim.qpos()[6];
        let pi = std::f64::consts::PI;
        [base, base - pi, base + pi]
            .into_iter()
            .filter(|t| (q7 - t).abs() < 2.6)
            .min_by(|x, y| x.abs().total_cmp(&y.abs()))
            .unwrap_or(0.0)
    }

    /// Where a held object goes: `(origin xy target, surface z)`.
    fn place_target(
        &self,
        task: &CompiledTask,
        sim: &Sim,
        target: &str,
    ) -> Result<([f64; 2], f64), Failure> {
        if let Some(t) = task.scene.object(target) {
            let b = cerebra_env::body_of(sim, target)
                .ok_or(Failure::Unsupported(format!("'{target}' has no body")))?;
            let p = sim.xpos(b).unwrap_or_default();
            let geoms = collision_geoms(sim, t);
            let top = surface_at(sim, &geoms, p[0], p[1], 0.0)
                .unwrap_or_else(|| world_bounds(sim, &geoms).max[2]);
            return Ok(([p[0], p[1]], top));
        }
        let site = sim
            .model()
            .id(ObjKind::Site, target)
            .ok_or(Failure::Unsupported(format!("'{target}' is not a region")))?;
        let p = self.free_spot(task, sim, site);
        let owner = task
            .scene
            .objects
            .iter()
            .find(|o| o.sites.iter().any(|s| s.name == target));
        let surface = match owner {
            Some(o) => {
                let geoms = collision_geoms(sim, o);
                surface_at(sim, &geoms, p[0], p[1], 0.0).unwrap_or(p[2])
            }
            None => p[2],
        };
        // A region box: never aim below its floor.
        let zext = SiteBox::of(sim, site).map_or(0.0, |b| b.extent(2));
        let floor = if owner.is_some() { p[2] - zext } else { p[2] };
        Ok(([p[0], p[1]], surface.min(p[2] + zext).max(floor)))
    }

    /// The point of a region to aim at: its centre, or, when another object already stands
    /// there, the spot inside the region furthest from every other movable object.
    fn free_spot(&self, task: &CompiledTask, sim: &Sim, site: usize) -> [f64; 3] {
        let bx = SiteBox::of(sim, site).unwrap_or(SiteBox {
            pos: [0.0; 3],
            xmat: crate::math::IDENTITY,
            half: [0.0; 3],
        });
        let (c, h, r) = (bx.pos, bx.half, bx.xmat);
        // Only objects already standing inside the region compete for it: in its footprint, and
        // not below its floor (the pudding in the drawer under the cabinet's top does not).
        let floor = c[2] - bx.extent(2);
        let inside = |q: [f64; 3]| {
            let d = bx.local(q);
            d[0].abs() < h[0] && d[1].abs() < h[1] && q[2] > floor - 0.02
        };
        let others: Vec<[f64; 3]> = task
            .scene
            .movables()
            .filter(|o| o.name != self.skill.object())
            // The region's own object (a basket) does not compete for it.
            .filter(|o| {
                !o.sites
                    .iter()
                    .any(|x| sim.model().id(ObjKind::Site, &x.name) == Some(site))
            })
            .filter_map(|o| cerebra_env::body_of(sim, &o.name).and_then(|b| sim.xpos(b)))
            .filter(|q| inside(*q))
            .collect();
        let clearance = |p: [f64; 3]| {
            others
                .iter()
                .map(|q| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min)
        };
        if clearance(c) > 0.08 {
            return c;
        }
        let mut best = (clearance(c), c);
        for (i, j) in [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1.0, -1.0),
            (-1.0, 1.0),
        ] {
            // Containers (`place_in`) keep clear of their walls; surfaces can use their edges.
            let f = if self.skill.action == ActionType::PlaceIn {
                0.5
            } else {
                0.85
            };
            let local = [f * h[0] * i, f * h[1] * j, 0.0];
            let p = add(c, crate::math::mat_vec(&r, local));
            let d = clearance(p);
            if d > best.0 + 0.005 {
                best = (d, p);
            }
        }
        best.1
    }

    fn place(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
    ) -> Result<Option<Command>, Failure> {
        let name = self.skill.object().to_string();
        let target = self.skill.target().unwrap_or_default().to_string();
        if let Some(e) = self.regrasp.clone() {
            // Grasping it again (a pick's stages), then in it goes.
            return match self.pick(task, sim, stage, 0.15)? {
                Some(Command::Done) => {
                    self.regrasp = None;
                    if self.insert(task, sim, &name, &e)? {
                        Ok(None)
                    } else {
                        Err(Failure::Missed)
                    }
                }
                other => Ok(other),
            };
        }
        match stage {
            Stage::Start => {
                if !self.holding(task, sim, &name) {
                    return Err(Failure::NotHolding);
                }
                if self.skill.action == ActionType::PlaceIn
                    && let Some(e) = enclosure(task, sim, &target)
                {
                    if self.insert(task, sim, &name, &e)? {
                        return Ok(None);
                    }
                    if !self.regrasped {
                        self.regrasped = true;
                        self.set_down(task, sim, &name, e);
                        return Ok(None);
                    }
                }
                let o = self.object(task, &name)?;
                let ob = world_bounds(sim, &collision_geoms(sim, o));
                let body = cerebra_env::body_of(sim, &name).ok_or(Failure::NotHolding)?;
                let origin = sim.xpos(body).unwrap_or_default();
                let (p, rot0) = self.gripper.pose(sim);
                let (xy, surface) = self.place_target(task, sim, &target)?;
                // Into an elongated region (a compartment, a drawer), turn the object so that
                // its long side runs along the region's.
                let turn = self.align_turn(sim, o, &target);
                let rot = mat_mul(&rot_z(turn), &rot0);
                // A flat object (a plate) held tilted falls flat when let go, pivoting on its
                // lowest point: aim with the origin where it will come to rest.
                let mut rest = flat_rest(sim, o).unwrap_or(origin);
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() && rest != origin {
                    eprintln!(
                        "place {name}: held tilted, origin {origin:?} comes to rest at {rest:?}"
                    );
                }
                // Into a container region (a compartment, a drawer): centre the object's
                // footprint rather than its origin, which may sit off it, as long as the
                // origin still lands well inside the region.
                if rest == origin
                    && self.skill.action == ActionType::PlaceIn
                    && let Some(bx) = SiteBox::named(sim, &target)
                {
                    let c = ob.center();
                    let d = [c[0] - origin[0], c[1] - origin[1]];
                    // Where the origin would land, from the region's centre.
                    let t = crate::math::mat_vec(&rot_z(turn), [d[0], d[1], 0.0]);
                    let land = [xy[0] - t[0] - bx.pos[0], xy[1] - t[1] - bx.pos[1]];
                    if land[0].abs() < 0.7 * bx.extent(0) && land[1].abs() < 0.7 * bx.extent(1) {
                        rest = [c[0], c[1], origin[2]];
                    }
                }
                let off = crate::math::mat_vec(&rot_z(turn), sub(rest, p));
                let hang = p[2] - ob.min[2];
                let mut release = [xy[0] - off[0], xy[1] - off[1], surface + 0.02 + hang];
                // Keep the hand itself above whatever stands under it (walls of a caddy, a
                // basket's rim): the object may drop a little further instead.
                let others = obstacle_geoms(task, sim, &[name.as_str()]);
                let floor = hand_floor(sim, &others, release, &rot);
                release[2] = release[2].max(floor);
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    eprintln!(
                        "place {name} -> {target}: xy {xy:?} surface {surface:.3} hang {hang:.3} turn {turn:.2} release {release:?} floor {floor:.3} object {ob:?}"
                    );
                    if let Some(site) = sim.model().id(ObjKind::Site, &target) {
                        eprintln!(
                            "  region at {:?} half {:?} xmat {:?}",
                            sim.site_xpos(site),
                            sim.model().site_size(site),
                            sim.site_xmat(site)
                        );
                    }
                    for &g in &others {
                        let b = world_bounds(sim, &[g]);
                        if b.covers_xy(release[0], release[1], 0.12) && b.max[2] > surface + 0.005 {
                            eprintln!(
                                "  near {:?} {:?}..{:?}",
                                sim.model().name(ObjKind::Geom, g),
                                b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                b.max.map(|x| (x * 1000.0).round() / 1000.0)
                            );
                        }
                    }
                }
                let skip = [name.as_str()];
                // Above the release, the object's bottom clears whatever stands under its
                // footprint there (a caddy's walls), so that it goes in slowly, from above.
                let half = ob.half();
                let r = half[0].max(half[1]) + 0.01;
                let at = [
                    ob.center()[0] + release[0] - p[0],
                    ob.center()[1] + release[1] - p[1],
                ];
                let walls = others
                    .iter()
                    .map(|&g| world_bounds(sim, &[g]))
                    .filter(|b| {
                        !b.is_empty()
                            && b.max[2] > surface + 0.005
                            && b.min[0] < at[0] + r
                            && b.max[0] > at[0] - r
                            && b.min[1] < at[1] + r
                            && b.max[1] > at[1] - r
                    })
                    .map(|b| b.max[2])
                    .fold(f64::NEG_INFINITY, f64::max);
                let above_z = (release[2] + 0.06).max(walls + hang + 0.02);
                let above = [release[0], release[1], above_z.min(CEILING)];
                self.travel(sim, task, above, rot, CLOSE, hang, &skip);
                self.mv(above, rot, CLOSE, 0.01, self.settings.travel_speed);
                if above_z > release[2] + 0.065 {
                    // Let a tall object held at its top stop swinging before it goes in.
                    self.mv(above, rot, CLOSE, 0.004, self.settings.contact_speed);
                    self.hold(CLOSE, 6);
                }
                self.mv(release, rot, CLOSE, 0.008, self.settings.contact_speed);
                self.hold(CLOSE, 3);
                self.hold(OPEN, 8);
                self.then(Stage::Released);
            }
            Stage::Released => {
                let (p, rot) = self.gripper.pose(sim);
                if let Some(w) = self.withdraw.take() {
                    self.mv(w, rot, OPEN, 0.01, self.settings.contact_speed);
                    self.mv(add(w, [0.0, 0.0, 0.08]), rot, OPEN, 0.02, 0.6);
                    self.then(Stage::Verify);
                    return Ok(None);
                }
                self.mv([p[0], p[1], p[2] + 0.10], rot, OPEN, 0.02, 0.6);
                self.hold(OPEN, 4);
                self.then(Stage::Verify);
            }
            _ => return self.verify(task, sim),
        }
        Ok(None)
    }

    /// Places the held object into an enclosed region sideways: in front of its open side,
    /// at the height that sets the object just above the floor, the hand as held when it fits
    /// under the roof (or stays outside), otherwise turned to point horizontally into the
    /// opening (the object then lies on its side); in along the opening's normal, let go,
    /// and out the same way.
    fn insert(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        name: &str,
        e: &Enclosure,
    ) -> Result<bool, Failure> {
        let o = self.object(task, name)?;
        let og = collision_geoms(sim, o);
        let (p, r0) = self.gripper.pose(sim);
        let body = cerebra_env::body_of(sim, name).ok_or(Failure::NotHolding)?;
        let origin = crate::math::mat_t_vec(&r0, sub(sim.xpos(body).unwrap_or_default(), p));
        let local = crate::geometry::frame_bounds(sim, &og, p, &r0);
        let others = self.other_boxes(task, sim, name);
        let Some((rot, at, deep)) = insert_pose(sim, e, &local, origin, &r0, &others) else {
            if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                eprintln!("insert {name}: no pose fits {e:?}, object in the hand {local:?}");
            }
            return Ok(false);
        };
        let n = scale(e.out, -1.0);
        // Back out along the normal until the object's deepest point clears the opening.
        let front = crate::math::dot(e.centre, n)
            - (0..3).map(|i| (e.out[i] * e.ext[i]).abs()).sum::<f64>();
        let shift = (crate::math::dot(at, n) + deep - front + 0.04).max(0.04);
        let stage = add(at, scale(e.out, shift));
        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
            eprintln!(
                "insert {name}: {e:?} at {at:?} stage {stage:?} turned {} local {local:?}",
                rot != r0
            );
        }
        let skip = [name];
        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
            for other in task.scene.movables().filter(|m| m.name != name) {
                eprintln!(
                    "  other {}: {:?}",
                    other.name,
                    world_bounds(sim, &collision_geoms(sim, other))
                );
            }
        }
        let hang = p[2] - world_bounds(sim, &og).min[2];
        self.travel(sim, task, stage, r0, CLOSE, hang, &skip);
        let high = [stage[0], stage[1], stage[2].max(e.ceiling + 0.05)];
        // Turn in steps of at most 0.3 rad so that the arm follows.
        let w = crate::math::axis_angle(&mat_mul(&rot, &crate::math::transpose(&r0)));
        let k = (norm(w) / 0.3).ceil().max(1.0) as usize;
        for i in 1..=k {
            let r = mat_mul(
                &crate::math::axis_angle_to_mat(scale(w, i as f64 / k as f64)),
                &r0,
            );
            self.mv_within(high, r, CLOSE, 0.01, 0.6, 40);
        }
        self.mv(high, rot, CLOSE, 0.01, 0.6);
        self.mv(stage, rot, CLOSE, 0.006, self.settings.contact_speed);
        self.mv_within(at, rot, CLOSE, 0.006, self.settings.contact_speed, 150);
        self.hold(CLOSE, 3);
        self.hold(OPEN, 8);
        self.withdraw = Some(add(at, scale(e.out, shift + 0.02)));
        self.then(Stage::Released);
        Ok(true)
    }

    /// Bounding boxes of the movable objects other than `name`.
    fn other_boxes(&self, task: &CompiledTask, sim: &Sim, name: &str) -> Vec<Aabb> {
        task.scene
            .movables()
            .filter(|m| m.name != name)
            .map(|m| world_bounds(sim, &collision_geoms(sim, m)))
            .filter(|b| !b.is_empty())
            .collect()
    }

    /// Sets the held object down upright where it is (on whatever is under it) and lets go,
    /// to grasp it again in a way that fits `e`.
    fn set_down(&mut self, task: &CompiledTask, sim: &Sim, name: &str, e: Enclosure) {
        let (p, rot) = self.gripper.pose(sim);
        let Some(o) = task.scene.object(name) else {
            return;
        };
        let ob = world_bounds(sim, &collision_geoms(sim, o));
        let others = obstacle_geoms(task, sim, &[name]);
        let c = ob.center();
        let surface = surface_at(sim, &others, c[0], c[1], 0.0).unwrap_or(ob.min[2] - 0.15);
        let down = [p[0], p[1], p[2] - (ob.min[2] - surface) + 0.008];
        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
            eprintln!("insert {name}: setting it down at {down:?} to grasp it again");
        }
        self.mv(down, rot, CLOSE, 0.006, self.settings.contact_speed);
        self.hold(CLOSE, 3);
        self.hold(OPEN, 8);
        self.mv(add(down, [0.0, 0.0, 0.08]), rot, OPEN, 0.02, 0.6);
        self.regrasp = Some(e);
        self.attempt = 0;
        self.settled = false;
        self.grasps.clear();
        self.then(Stage::Start);
    }

    fn verify(&self, task: &CompiledTask, sim: &Sim) -> Result<Option<Command>, Failure> {
        if let Some(b) = cerebra_env::body_of(sim, self.skill.object())
            && std::env::var_os("CEREBRA_SKILL_DEBUG").is_some()
        {
            eprintln!("verify {}: object at {:?}", self.skill, sim.xpos(b));
        }
        let atom = self.skill.effect().words();
        match cerebra_env::predicates::eval_atom(&task.scene, sim, &atom) {
            Ok(true) => Ok(Some(Command::Done)),
            Ok(false) => Err(Failure::Missed),
            Err(e) => Err(Failure::Unsupported(e.to_string())),
        }
    }

    /// The joint that moves a part (the region's joint, or the object's first).
    fn part_joint(
        &self,
        task: &CompiledTask,
        sim: &Sim,
        part: &str,
    ) -> Result<(usize, String), Failure> {
        for o in &task.scene.objects {
            if let Some(j) = o
                .sites
                .iter()
                .find(|s| s.name == part)
                .and_then(|s| s.joints.first())
                .and_then(|j| joint(sim, j))
            {
                return Ok((j, o.category.clone()));
            }
        }
        if let Some((j, o)) = task
            .scene
            .object(part)
            .and_then(|o| Some((joint(sim, o.joints.first()?)?, o)))
        {
            return Ok((j, o.category.clone()));
        }
        Err(Failure::Unsupported(format!(
            "'{part}' has no joint to move"
        )))
    }

    fn articulate(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
    ) -> Result<Option<Command>, Failure> {
        let part = self.skill.object().to_string();
        let (j, category) = self.part_joint(task, sim, &part)?;
        let opening = self.skill.action == ActionType::Open;
        let m = sim.model();
        if m.jnt_type(j) != Some(2) {
            return self.door(task, sim, stage, j, &category, opening);
        }
        // Drawers: LIBERO's open is q < −0.14 (pulled towards −axis), closed q > 0.
        let axis = unit(sim.joint_axis(j).unwrap_or_default());
        let pull = scale(axis, -1.0);
        match stage {
            Stage::Start => {
                let body = m.jnt_body(j).unwrap_or(0);
                let geoms = crate::geometry::geoms_below(sim, body);
                // The handle: the geom furthest along the pull direction.
                let handle = geoms
                    .iter()
                    .map(|&g| world_bounds(sim, &[g]))
                    .max_by(|a, b| {
                        crate::math::dot(a.center(), pull)
                            .total_cmp(&crate::math::dot(b.center(), pull))
                    })
                    .ok_or(Failure::Unsupported(format!(
                        "'{part}' has no handle geometry"
                    )))?;
                let h = handle.center();
                self.handle = Some(handle);
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    eprintln!(
                        "{part}: handle {handle:?} pull {pull:?} q {:?}",
                        joint_q(sim, j)
                    );
                    if std::env::var_os("CEREBRA_SKILL_DEBUG_GEOMS").is_some() {
                        for &g in &crate::geometry::geoms_below(sim, root_body(sim, body)) {
                            let b = world_bounds(sim, &[g]);
                            eprintln!(
                                "  geom {:?} {:?}..{:?}",
                                m.name(ObjKind::Geom, g),
                                b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                b.max.map(|x| (x * 1000.0).round() / 1000.0)
                            );
                        }
                    }
                }
                if opening {
                    // From the front, pitched down by DRAWER_PITCH, fingers closing vertically
                    // round the bar, opened just enough for it.
                    let rot = self.front_grasp_near(sim, pull);
                    self.work_rot = Some(rot);
                    let a = column(&rot, 2);
                    let stage = add(h, scale(a, -0.14));
                    self.approach_front(sim, task, h, pull, stage);
                    self.hold(CLOSE, 6);
                    self.hold(OPEN, 3);
                    self.mv(stage, rot, 0.0, 0.01, 0.8);
                    self.mv(stage, rot, 0.0, 0.003, 0.3);
                    self.mv(add(h, scale(a, -0.05)), rot, 0.0, 0.003, 0.4);
                    self.mv(
                        add(h, scale(a, 0.004)),
                        rot,
                        0.0,
                        0.003,
                        self.settings.contact_speed,
                    );
                    self.squeeze();
                    self.then(Stage::Grabbed);
                } else {
                    // Push the front in with the closed fingertips, from the front and pitched
                    // down like the opening grasp, so the hand stays clear of the fronts above.
                    let mut rot = self.front_grasp_near(sim, pull);
                    let a = column(&rot, 2);
                    let front = add(h, scale(a, -0.035));
                    // A drawer low on its cabinet: the hand, fingers closing vertically, would
                    // reach below the cabinet's foot (into the table); turn it a quarter about
                    // the approach so that its long side lies along the drawer front.
                    let foot = world_bounds(
                        sim,
                        &crate::geometry::geoms_below(sim, root_body(sim, body)),
                    )
                    .min[2];
                    if hand_lowest(front, &rot) < foot + 0.01 {
                        let (x, y) = (column(&rot, 0), column(&rot, 1));
                        rot = crate::math::from_columns(y, scale(x, -1.0), a);
                        if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                            eprintln!("{part}: low front, pushing with the hand turned");
                        }
                    }
                    self.work_rot = Some(rot);
                    let stage = add(h, scale(a, -0.14));
                    self.approach_front(sim, task, h, pull, stage);
                    self.mv(stage, rot, CLOSE, 0.01, 0.8);
                    self.mv(front, rot, CLOSE, 0.005, 0.5);
                    let q = joint_q(sim, j).unwrap_or(0.0);
                    let push = add(front, scale(pull, q - 0.09));
                    self.mv_within(push, rot, CLOSE, 0.005, 0.5, 120);
                    self.then(Stage::Pulled);
                }
            }
            Stage::Grabbed => {
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    let m = sim.model();
                    eprintln!(
                        "grabbed: opening {:.4} at {:?}",
                        self.gripper.opening(sim),
                        self.gripper.pose(sim).0
                    );
                    for c in sim.contacts() {
                        if self.gripper.geoms.contains(&c.geom1)
                            || self.gripper.geoms.contains(&c.geom2)
                        {
                            eprintln!(
                                "  contact {:?} {:?}",
                                m.name(ObjKind::Geom, c.geom1),
                                m.name(ObjKind::Geom, c.geom2)
                            );
                        }
                    }
                }
                if self.gripper.opening(sim) < 0.004 {
                    // Closed on nothing: the fingers never got round the handle.
                    self.attempt += 1;
                    if self.attempt >= 3 {
                        return Err(Failure::Blocked);
                    }
                    let (p, rot) = self.gripper.pose(sim);
                    self.mv(add(p, [0.0, 0.0, 0.06]), rot, CLOSE, 0.02, 0.6);
                    self.then(Stage::Start);
                    return Ok(None);
                }
                let rot = self.work_rot.unwrap_or_else(|| self.gripper.pose(sim).1);
                let (p, _) = self.gripper.pose(sim);
                let q = joint_q(sim, j).unwrap_or(0.0);
                let to = add(p, scale(pull, (0.16 + q).max(0.02) + 0.01));
                self.mv_within(to, rot, CLOSE, 0.005, 0.4, 120);
                self.then(Stage::Pulled);
            }
            Stage::Pulled => {
                let (p, rot) = self.gripper.pose(sim);
                self.hold(OPEN, 6);
                let back = if opening {
                    add(p, [0.0, 0.0, 0.10])
                } else {
                    add(p, scale(pull, 0.05))
                };
                self.mv(back, rot, OPEN, 0.02, 0.6);
                self.mv(add(back, [0.0, 0.0, 0.06]), rot, OPEN, 0.02, 0.8);
                self.then(Stage::Verify);
            }
            _ => {
                let q = joint_q(sim, j).unwrap_or(0.0);
                let ok = joint_tests(&category).is_some_and(|(open, close)| {
                    if opening {
                        open.holds(q)
                    } else {
                        close.holds(q)
                    }
                });
                if let Ok(Some(c)) = self.verify(task, sim) {
                    return Ok(Some(c));
                }
                if ok {
                    return Ok(Some(Command::Done));
                }
                return self.retry(2);
            }
        }
        Ok(None)
    }

    /// Brings the hand up to the height of `stage`, the point in front of a drawer's handle `h`
    /// from which the drawer is worked. A hand behind the front (over the cabinet, after a place
    /// on its top) first rises over everything and comes round from above: the straight way runs
    /// into the open drawer.
    fn approach_front(
        &mut self,
        sim: &Sim,
        task: &CompiledTask,
        h: [f64; 3],
        pull: [f64; 3],
        stage: [f64; 3],
    ) {
        let (p, rot) = self.gripper.pose(sim);
        if crate::math::dot(sub(p, h), pull) < 0.0 {
            self.travel(sim, task, stage, rot, CLOSE, 0.0, &[]);
        } else {
            self.mv([p[0], p[1], p[2].max(stage[2])], rot, CLOSE, 0.02, 1.0);
        }
    }

    /// Hinged doors (the microwave): open by grasping the handle top-down and following the arc
    /// about the hinge, turning the wrist with the door; close by pushing the handle side of the
    /// door along the arc with the closed hand.
    #[allow(clippy::too_many_arguments)]
    fn door(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
        j: usize,
        category: &str,
        opening: bool,
    ) -> Result<Option<Command>, Failure> {
        let part = self.skill.object().to_string();
        let q = joint_q(sim, j).unwrap_or(0.0);
        // LIBERO's thresholds: which way opens, and how far.
        // LIBERO's thresholds (which way opens, and how far) from the class table.
        let (open_t, close_t) = joint_tests(category)
            .ok_or_else(|| Failure::Unsupported(format!("no door thresholds for '{category}'")))?;
        let (open_sign, open_at, closed_at) = (direction(&open_t), open_t.value, close_t.value);
        let done = |q: f64| {
            if opening {
                open_t.holds(q)
            } else {
                close_t.holds(q)
            }
        };
        let axis = unit(sim.joint_axis(j).unwrap_or([0.0, 0.0, 1.0]));
        let anchor = sim.joint_anchor(j).unwrap_or_default();
        let body = sim.model().jnt_body(j).unwrap_or(0);
        let geoms = crate::geometry::geoms_below(sim, body);
        // The handle: the geom furthest from the hinge line.
        let radial = |p: [f64; 3]| {
            let d = sub(p, anchor);
            let along = crate::math::dot(d, axis);
            sub(d, scale(axis, along))
        };
        let handle = geoms
            .iter()
            .map(|&g| world_bounds(sim, &[g]))
            .max_by(|a, b| norm(radial(a.center())).total_cmp(&norm(radial(b.center()))))
            .ok_or(Failure::Unsupported(format!(
                "'{part}' has no door geometry"
            )))?;
        let h = handle.center();
        // Rotating a point about the hinge by `dq` (positive about `axis`).
        let about = |p: [f64; 3], dq: f64| {
            let d = sub(p, anchor);
            let along = crate::math::dot(d, axis);
            let r = sub(d, scale(axis, along));
            let t = crate::math::cross(axis, r);
            let (s, c) = dq.sin_cos();
            add(
                add(anchor, scale(axis, along)),
                add(scale(r, c), scale(t, s)),
            )
        };
        // Remaining turn, past the threshold by a margin.
        let dq = if opening {
            open_at + open_sign * 0.25 - q
        } else {
            closed_at - open_sign * 0.15 - q
        };
        match stage {
            Stage::Start => {
                if done(q) {
                    return Ok(Some(Command::Done));
                }
                let r = unit(radial(h));
                let (p, prot) = self.gripper.pose(sim);
                if opening {
                    // Fingers close along the door face (perpendicular to the radius and the
                    // axis), straddling the vertical handle bar.
                    let across = crate::math::cross(axis, r);
                    let turn = dq * axis[2].signum();
                    let rot = down(self.yaw_for_turn(sim, yaw_of(across), turn));
                    self.work_rot = Some(rot);
                    let grab = [h[0], h[1], handle.max[2] - 0.025];
                    if self.gripper.opening(sim) < 0.07 {
                        self.mv([p[0], p[1], p[2] + 0.03], prot, OPEN, 0.01, 0.6);
                        self.hold(OPEN, 6);
                    }
                    self.travel(
                        sim,
                        task,
                        [grab[0], grab[1], grab[2] + 0.10],
                        rot,
                        OPEN,
                        0.0,
                        &[],
                    );
                    self.mv([grab[0], grab[1], grab[2] + 0.05], rot, OPEN, 0.004, 0.6);
                    self.mv(grab, rot, OPEN, 0.004, self.settings.contact_speed);
                    self.squeeze();
                    self.then(Stage::Grabbed);
                } else {
                    // Closed hand on the outside of the door next to the handle, pushing along
                    // the closing arc.
                    let t = unit(scale(crate::math::cross(axis, r), -open_sign));
                    let rot = down(self.yaw_near_current(sim, yaw_of(r)));
                    self.work_rot = Some(rot);
                    let z = handle.center()[2];
                    let start = add([h[0], h[1], z], scale(t, -0.05));
                    self.travel(
                        sim,
                        task,
                        [start[0], start[1], z + 0.12],
                        rot,
                        CLOSE,
                        0.0,
                        &[],
                    );
                    self.mv(start, rot, CLOSE, 0.006, 0.6);
                    let n = (dq.abs() / 0.15).ceil().max(1.0) as usize;
                    let base = add([h[0], h[1], z], scale(t, -0.01));
                    for k in 1..=n {
                        let w = about(base, dq * k as f64 / n as f64);
                        self.mv_within(w, rot, CLOSE, 0.01, 0.5, 40);
                    }
                    self.then(Stage::Pulled);
                }
            }
            Stage::Grabbed => {
                if self.gripper.opening(sim) < 0.004 {
                    self.attempt += 1;
                    if self.attempt >= 3 {
                        return Err(Failure::Blocked);
                    }
                    let (p, rot) = self.gripper.pose(sim);
                    self.mv(add(p, [0.0, 0.0, 0.08]), rot, OPEN, 0.02, 0.6);
                    self.then(Stage::Start);
                    return Ok(None);
                }
                let (p, rot) = self.gripper.pose(sim);
                let n = (dq.abs() / 0.12).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let a = dq * k as f64 / n as f64;
                    self.mv_within(
                        about(p, a),
                        mat_mul(&rot_z(a * axis[2].signum()), &rot),
                        CLOSE,
                        0.01,
                        0.4,
                        40,
                    );
                }
                self.then(Stage::Pulled);
            }
            Stage::Pulled => self.let_go(sim, 0.10),
            _ => {
                if done(q) {
                    return Ok(Some(Command::Done));
                }
                return self.retry(2);
            }
        }
        Ok(None)
    }

    fn knob(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
    ) -> Result<Option<Command>, Failure> {
        let part = self.skill.object().to_string();
        let (j, category) = self.part_joint(task, sim, &part)?;
        let on = self.skill.action == ActionType::TurnOn;
        let q = joint_q(sim, j).unwrap_or(0.0);
        // LIBERO's on and off thresholds (class table); turn past them by a margin.
        let (on_t, off_t) = joint_tests(&category)
            .ok_or_else(|| Failure::Unsupported(format!("'{part}' has no switch thresholds")))?;
        let turn = if on {
            on_t.value + 0.4 - q.min(on_t.value - 0.1)
        } else {
            off_t.value - 0.25 - q
        };
        let axis = unit(sim.joint_axis(j).unwrap_or([0.0, 0.0, 1.0]));
        let turn_z = turn * axis[2].signum();
        match stage {
            Stage::Start => {
                if (on && on_t.holds(q)) || (!on && off_t.holds(q)) {
                    return Ok(Some(Command::Done));
                }
                let body = sim.model().jnt_body(j).unwrap_or(0);
                let geoms = crate::geometry::geoms_below(sim, body);
                let all = world_bounds(sim, &geoms);
                if all.is_empty() {
                    return Err(Failure::Unsupported(format!(
                        "'{part}' has no knob geometry"
                    )));
                }
                // The fin: the knob's geoms reaching within 12 mm of its top.
                let fin: Vec<usize> = geoms
                    .iter()
                    .copied()
                    .filter(|&g| world_bounds(sim, &[g]).max[2] > all.max[2] - 0.012)
                    .collect();
                let origin = sim.xpos(body).unwrap_or_default();
                let brot = sim.xmat(body).unwrap_or(crate::math::IDENTITY);
                let local = crate::geometry::frame_bounds(sim, &fin, origin, &brot);
                let h = local.half();
                let long = if h[0] >= h[1] {
                    column(&brot, 0)
                } else {
                    column(&brot, 1)
                };
                let anchor = sim.joint_anchor(j).unwrap_or(origin);
                let z = all.max[2] - 0.012;
                let point = [anchor[0], anchor[1], z];
                // Fingers across the fin, with room left in the wrist for the turn.
                let rot = down(self.yaw_for_turn(
                    sim,
                    yaw_of(long) + std::f64::consts::FRAC_PI_2,
                    turn_z,
                ));
                self.work_rot = Some(rot);
                let (p, prot) = self.gripper.pose(sim);
                if self.gripper.opening(sim) < 0.07 {
                    self.mv([p[0], p[1], p[2] + 0.03], prot, OPEN, 0.01, 0.6);
                    self.hold(OPEN, 6);
                }
                self.travel(
                    sim,
                    task,
                    [point[0], point[1], z + 0.10],
                    rot,
                    OPEN,
                    0.0,
                    &[],
                );
                self.mv([point[0], point[1], z + 0.06], rot, OPEN, 0.004, 0.6);
                self.mv(point, rot, OPEN, 0.004, self.settings.contact_speed);
                self.squeeze();
                self.then(Stage::Grabbed);
            }
            Stage::Grabbed => {
                let (p, rot) = self.gripper.pose(sim);
                let target = mat_mul(&rot_z(turn_z), &rot);
                // Turn in steps of about 0.3 rad so the wrist follows.
                let n = (turn_z.abs() / 0.3).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let r = mat_mul(&rot_z(turn_z * k as f64 / n as f64), &rot);
                    self.mv_within(p, r, CLOSE, 0.01, 0.3, 40);
                }
                let _ = target;
                self.then(Stage::Pulled);
            }
            Stage::Pulled => self.let_go(sim, 0.08),
            _ => {
                if let Ok(Some(c)) = self.verify(task, sim) {
                    return Ok(Some(c));
                }
                return self.retry(3);
            }
        }
        Ok(None)
    }

    /// Push and pull: slide the object over the table into the target region without
    /// grasping it. The closed hand, fingers across the direction of travel, comes down behind
    /// the object (on the side away from the region's centre) at a third of its height and
    /// moves towards the centre in 3 cm waypoints until the object's origin would be at the
    /// region's centre; then it backs off and rises. Where the hand cannot go down behind the
    /// object (something stands there) and the object is flat (a plate), the fingertips press
    /// down on it inside its trailing edge and drag it by friction. Where the object stops short
    /// of the centre, the hand goes on by the shortfall, twice at most. Up to three tries. Done when `On(object,
    /// region)` holds (the skill's symbolic effect). Pull is the same slide (the hand is then
    /// on the far side of the object and moves towards the robot).
    fn slide(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
    ) -> Result<Option<Command>, Failure> {
        let name = self.skill.object().to_string();
        let target = self.skill.target().unwrap_or_default().to_string();
        let o = self.object(task, &name)?;
        let body = cerebra_env::body_of(sim, &name)
            .ok_or(Failure::Unsupported(format!("'{name}' has no body")))?;
        let site = sim
            .model()
            .id(ObjKind::Site, &target)
            .ok_or(Failure::Unsupported(format!("'{target}' is not a region")))?;
        let c = sim.site_xpos(site).unwrap_or_default();
        let origin = sim.xpos(body).unwrap_or_default();
        match stage {
            Stage::Start => {
                if let Ok(Some(done)) = self.verify(task, sim) {
                    return Ok(Some(done));
                }
                if self.await_rest(body) {
                    return Ok(None);
                }
                let ob = world_bounds(sim, &collision_geoms(sim, o));
                let dir = unit([c[0] - origin[0], c[1] - origin[1], 0.0]);
                // How far the object's footprint reaches along the travel, behind its origin.
                let half = ob.half();
                let behind = (dir[0] * half[0]).abs() + (dir[1] * half[1]).abs();
                let back = crate::math::dot(sub(origin, ob.center()), dir);
                let z = ob.min[2] + (ob.max[2] - ob.min[2]) / 3.0 + 0.0125;
                let z = z.max(ob.min[2] + 0.02);
                // Fingers closed across the travel; the fingertips lead.
                let rot =
                    down(self.yaw_near_current(sim, yaw_of(dir) + std::f64::consts::FRAC_PI_2));
                let contact = add(
                    [origin[0], origin[1], z],
                    scale(dir, -(behind + back.max(0.0) + 0.015)),
                );
                let mut start = add(contact, scale(dir, -0.05));
                let mut pressing = false;
                // Something stands behind the object (a cabinet behind a plate): a flat object
                // is dragged instead, the closed fingertips pressing down on it from 2.5 cm in
                // from its trailing edge (further in where the hand still hits something).
                let others = obstacle_geoms(task, sim, &[name.as_str()]);
                let floor = hand_floor(sim, &others, start, &rot);
                let flat = ob.max[2] - ob.min[2] < 0.05;
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    eprintln!(
                        "{}: behind the object the hand can go down to {floor:.3} (wants {z:.3}); flat {flat}",
                        self.skill
                    );
                    for &g in &others {
                        let b = world_bounds(sim, &[g]);
                        if b.covers_xy(start[0], start[1], 0.11) && b.max[2] > z {
                            eprintln!(
                                "  behind: {:?} {:?}..{:?}",
                                sim.model().name(ObjKind::Geom, g),
                                b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                b.max.map(|x| (x * 1000.0).round() / 1000.0)
                            );
                        }
                    }
                    eprintln!("  object {ob:?} dir {dir:?}");
                }
                if floor > z + 0.005 && flat {
                    // The first point, 2.5 to 8 cm in, where the hand clears what is behind;
                    // aimed 4 mm under the object's bottom, so that the hand presses on it.
                    let zi = ob.min[2] + 0.0125 - 0.004;
                    let inner = (0..=11)
                        .map(|k| {
                            add(
                                [origin[0], origin[1], zi],
                                scale(dir, -(behind + back.max(0.0) - 0.025 - 0.005 * k as f64)),
                            )
                        })
                        .find(|q| hand_floor(sim, &others, *q, &rot) < zi + 0.03)
                        .unwrap_or_else(|| {
                            add([origin[0], origin[1], zi], scale(dir, -(behind - 0.08)))
                        });
                    start = inner;
                    pressing = true;
                }
                self.work_rot = Some(rot);
                let (p, prot) = self.gripper.pose(sim);
                self.mv([p[0], p[1], p[2] + 0.04], prot, CLOSE, 0.01, 0.6);
                self.hold(CLOSE, 6);
                self.travel(
                    sim,
                    task,
                    [start[0], start[1], z + 0.12],
                    rot,
                    CLOSE,
                    0.0,
                    &[],
                );
                self.mv(start, rot, CLOSE, 0.005, self.settings.contact_speed);
                let dist = norm(sub([c[0], c[1], 0.0], [origin[0], origin[1], 0.0]));
                // Aim the origin at the region's centre (the footprint may be small: LIBERO's
                // are 8 cm squares); from behind, the hand first closes the 5 cm gap.
                let travel = dist + if pressing { 0.0 } else { 0.05 };
                let n = (travel / 0.03).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let w = add(start, scale(dir, travel * k as f64 / n as f64));
                    self.mv_within(w, rot, CLOSE, 0.006, self.settings.contact_speed, 30);
                }
                self.nudges = 0;
                self.then(Stage::Pulled);
            }
            Stage::Pulled => {
                let (p, rot) = self.gripper.pose(sim);
                let dir = unit([c[0] - origin[0], c[1] - origin[1], 0.0]);
                // Friction and the rim's slope leave an object short of the centre: the hand,
                // still in contact, goes on by the shortfall (twice at most).
                let short = norm(sub([c[0], c[1], 0.0], [origin[0], origin[1], 0.0]));
                if short > 0.008 && self.nudges < 2 {
                    if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                        eprintln!(
                            "{}: {short:.3} short at {origin:?}, hand {p:?}; on",
                            self.skill
                        );
                    }
                    self.nudges += 1;
                    let travel = short + 0.005;
                    let n = (travel / 0.03).ceil().max(1.0) as usize;
                    for k in 1..=n {
                        let w = add(p, scale(dir, travel * k as f64 / n as f64));
                        self.mv_within(w, rot, CLOSE, 0.006, self.settings.contact_speed, 30);
                    }
                    self.then(Stage::Pulled);
                    return Ok(None);
                }
                // Back off away from the object (the direction to the centre is noise once the
                // object is there).
                let away = unit([p[0] - origin[0], p[1] - origin[1], 0.0]);
                let back = add(p, scale(away, 0.04));
                self.mv(back, rot, CLOSE, 0.01, self.settings.contact_speed);
                self.mv(add(back, [0.0, 0.0, 0.10]), rot, CLOSE, 0.02, 0.6);
                self.then(Stage::Verify);
            }
            _ => {
                if let Ok(Some(done)) = self.verify(task, sim) {
                    return Ok(Some(done));
                }
                return self.retry(3);
            }
        }
        Ok(None)
    }

    /// Pour: with the object in the hand, bring its body origin 12 cm above the target's top
    /// (in the xy of the target's origin, 4 cm short of it towards the robot), then tilt it
    /// about the horizontal axis across the robot's reach by 1.4 rad within 20 control steps
    /// (after 12 still ones), hold the tilt 24 steps and turn back. Succeeds when RoboCerebra's pour predicate holds over the steps of the tilt:
    /// within one 40-step log the object's body quaternion changed by more than 0.2 (raw
    /// 2-norm; the coffee-table class's threshold, the kitchen and study classes use 0.1) and
    /// the bodies came within 0.3 m.
    fn pour(
        &mut self,
        task: &CompiledTask,
        sim: &Sim,
        stage: Stage,
    ) -> Result<Option<Command>, Failure> {
        let name = self.skill.object().to_string();
        let target = self.skill.target().unwrap_or_default().to_string();
        match stage {
            Stage::Start => {
                if !self.holding(task, sim, &name) {
                    return Err(Failure::NotHolding);
                }
                let (xy, top) = if task.scene.object(&target).is_some() {
                    self.place_target(task, sim, &target)?
                } else {
                    let site = sim
                        .model()
                        .id(ObjKind::Site, &target)
                        .ok_or(Failure::Unsupported(format!("'{target}' is not a region")))?;
                    let c = sim.site_xpos(site).unwrap_or_default();
                    ([c[0], c[1]], c[2])
                };
                let o = self.object(task, &name)?;
                let og = collision_geoms(sim, o);
                let body = cerebra_env::body_of(sim, &name).ok_or(Failure::NotHolding)?;
                let origin = sim.xpos(body).unwrap_or_default();
                let (p, rot) = self.gripper.pose(sim);
                let base = robot_base(sim);
                let towards = unit([base[0] - xy[0], base[1] - xy[1], 0.0]);
                let aim = add([xy[0], xy[1], 0.0], scale(towards, 0.04));
                let ob = world_bounds(sim, &og);
                // Origin 12 cm above the top, and the object's bottom at least 6 cm above it.
                let lift = (top + 0.12 - origin[2]).max(top + 0.06 - ob.min[2]);
                let at = [
                    aim[0] + p[0] - origin[0],
                    aim[1] + p[1] - origin[1],
                    p[2] + lift,
                ];
                self.travel(
                    sim,
                    task,
                    at,
                    rot,
                    CLOSE,
                    p[2] - ob.min[2],
                    &[name.as_str()],
                );
                self.mv(at, rot, CLOSE, 0.008, self.settings.contact_speed);
                self.hold(CLOSE, 4);
                self.then(Stage::Grabbed);
            }
            Stage::Grabbed => {
                let (p, rot) = self.gripper.pose(sim);
                // Tilt so that the object's bottom swings away from the robot and its top (the
                // opening, held in the hand) leans over the target.
                let base = robot_base(sim);
                let away = unit([p[0] - base[0], p[1] - base[1], 0.0]);
                let axis = unit(crate::math::cross([0.0, 0.0, 1.0], away));
                let total = 1.4;
                // The monitor's window is 40 steps: still before, tilted after.
                self.pour_log = Some(Vec::new());
                self.hold(CLOSE, 12);
                for k in 1..=5 {
                    let r = mat_mul(&crate::math::rot_axis(axis, total * k as f64 / 5.0), &rot);
                    self.mv_within(p, r, CLOSE, 0.02, 0.5, 4);
                }
                self.hold(CLOSE, 24);
                self.then(Stage::Pulled);
                self.mv_within(p, rot, CLOSE, 0.02, 0.5, 30);
                self.then(Stage::Verify);
            }
            Stage::Pulled => {
                let log = self.pour_log.take().unwrap_or_default();
                let mut m = cerebra_env::monitors::Monitors::default();
                let poured = log
                    .iter()
                    .any(|(pa, qa, pb)| m.pour(&name, &target, *pa, *qa, *pb, POUR_TURN));
                // Keep the verdict for the check after the object is upright again.
                self.pour_log = poured.then(Vec::new);
                if std::env::var_os("CEREBRA_SKILL_DEBUG").is_some() {
                    eprintln!(
                        "pour {name} -> {target}: {} steps logged, poured {poured}",
                        log.len()
                    );
                }
            }
            _ => {
                let poured = self.pour_log.take().is_some();
                if !self.holding(task, sim, &name) {
                    return Err(Failure::Slipped);
                }
                return if poured {
                    Ok(Some(Command::Done))
                } else {
                    Err(Failure::Missed)
                };
            }
        }
        Ok(None)
    }
}

/// The pour turn the scripted pour must exceed: the strictest of the fork's thresholds (the
/// coffee-table class's 0.2; kitchen and study use 0.1).
const POUR_TURN: f64 = cerebra_env::monitors::POUR_QUAT_THRESHOLD_COFFEE;

/// Grasps straddling the rim of a round, wide object (a bowl, a mug): eight points round the
/// rim at its top, the one facing the robot first, fingers closing radially across the wall.
/// The rim is found in the object's own frame, so a bowl resting tilted (on a ramekin) gets
/// each point at its own height.
fn rim_grasps(sim: &Sim, o: &ObjectInfo, offset: f64) -> Vec<Grasp> {
    let Some((_, half_long, half_short, _)) = planar_shape(sim, o) else {
        return Vec::new();
    };
    let Some(body) = cerebra_env::body_of(sim, &o.name) else {
        return Vec::new();
    };
    let (Some(origin), Some(rot)) = (sim.xpos(body), sim.xmat(body)) else {
        return Vec::new();
    };
    let local = crate::geometry::frame_bounds(sim, &collision_geoms(sim, o), origin, &rot);
    if local.is_empty() {
        return Vec::new();
    }
    // The body axis closest to vertical, pointing up, and the local top along it.
    let up = (0..3)
        .max_by(|&a, &b| {
            column(&rot, a)[2]
                .abs()
                .total_cmp(&column(&rot, b)[2].abs())
        })
        .unwrap_or(2);
    let sign = column(&rot, up)[2].signum();
    let n = scale(column(&rot, up), sign);
    let mut top_local = local.center();
    top_local[up] = if sign > 0.0 {
        local.max[up]
    } else {
        local.min[up]
    };
    let top = add(origin, crate::math::mat_vec(&rot, top_local));
    let base = robot_base(sim);
    let toward = unit([base[0] - top[0], base[1] - top[1], 0.0]);
    let rim = half_short.min(half_long) - 0.005;
    let height = local.max[up] - local.min[up];
    // Shallow dishes by the lip; tall walls (a pan's flares outwards, and fingers squeezing
    // near its top slide up and off) lower down.
    let depth = if height < 0.035 {
        0.006
    } else if height < 0.055 {
        0.012
    } else {
        0.028
    };
    (0..8)
        .map(|k| {
            let r = crate::math::mat_vec(
                &rot_z(offset + k as f64 * std::f64::consts::FRAC_PI_4),
                toward,
            );
            // The radial direction in the rim's plane.
            let r_in = unit(sub(r, scale(n, crate::math::dot(r, n))));
            let point = add(add(top, scale(r_in, rim)), scale(n, -depth));
            Grasp {
                point,
                yaw: yaw_of(r),
                tilt: false,
                lean: 0.0,
                pitch: 0.0,
            }
        })
        .collect()
}

/// Grasps on the narrow ends of an elongated object: slices across its long axis, from each
/// end inwards, whose geometry is narrow enough to span.
fn handle_grasps(sim: &Sim, o: &ObjectInfo) -> Vec<Grasp> {
    let Some(body) = cerebra_env::body_of(sim, &o.name) else {
        return Vec::new();
    };
    let (Some(origin), Some(rot)) = (sim.xpos(body), sim.xmat(body)) else {
        return Vec::new();
    };
    let geoms = collision_geoms(sim, o);
    let boxes: Vec<Aabb> = geoms
        .iter()
        .map(|&g| crate::geometry::frame_bounds(sim, &[g], origin, &rot))
        .filter(|b| !b.is_empty())
        .collect();
    let all = crate::geometry::frame_bounds(sim, &geoms, origin, &rot);
    if all.is_empty() {
        return Vec::new();
    }
    // Long axis in the body frame: the larger of the two most horizontal axes.
    let mut axes: Vec<(usize, f64)> = (0..3).map(|i| (i, column(&rot, i)[2].abs())).collect();
    axes.sort_by(|a, b| a.1.total_cmp(&b.1));
    let h = all.half();
    let (long, short) = if h[axes[0].0] >= h[axes[1].0] {
        (axes[0].0, axes[1].0)
    } else {
        (axes[1].0, axes[0].0)
    };
    let up = axes[2].0;
    let mut out = Vec::new();
    for end in [1.0, -1.0] {
        let mut t = if end > 0.0 {
            all.max[long] - 0.02
        } else {
            all.min[long] + 0.02
        };
        // The first narrow slice from the end, then points 3 and 6 cm further in while the
        // slice stays narrow (the hand may clear a neighbour there).
        let mut found = 0;
        let mut first = t;
        for _ in 0..16 {
            let slice: Vec<&Aabb> = boxes
                .iter()
                .filter(|b| b.min[long] <= t + 0.01 && b.max[long] >= t - 0.01)
                .collect();
            if !slice.is_empty() {
                let lo = slice
                    .iter()
                    .map(|b| b.min[short])
                    .fold(f64::INFINITY, f64::min);
                let hi = slice
                    .iter()
                    .map(|b| b.max[short])
                    .fold(f64::NEG_INFINITY, f64::max);
                let zlo = slice
                    .iter()
                    .map(|b| b.min[up])
                    .fold(f64::INFINITY, f64::min);
                let zhi = slice
                    .iter()
                    .map(|b| b.max[up])
                    .fold(f64::NEG_INFINITY, f64::max);
                let narrow = hi - lo < 0.06;
                if !narrow && found > 0 {
                    break;
                }
                if found == 0 {
                    first = t;
                }
                if narrow && (first - t).abs() >= 0.03 * found as f64 - 1e-9 {
                    let mut local = [0.0; 3];
                    local[long] = t;
                    local[short] = 0.5 * (lo + hi);
                    local[up] = (0.5 * (zlo + zhi)).max(zhi - 0.02);
                    let w = add(origin, crate::math::mat_vec(&rot, local));
                    let across = column(&rot, short);
                    out.push(Grasp {
                        point: w,
                        yaw: yaw_of(across),
                        tilt: false,
                        lean: 0.0,
                        pitch: 0.0,
                    });
                    found += 1;
                    if found == 3 {
                        break;
                    }
                }
            }
            t -= end * 0.015;
        }
    }
    out
}

/// The horizontal move that takes an object with bounds `ob` out from under every obstacle
/// overhanging it (bottom above the object's top, footprint overlapping), with 2 cm to spare:
/// the shortest of the moves along ±x and ±y that clears them all. `None` when nothing
/// overhangs it, or no such move under 15 cm exists.
fn overhead_escape(sim: &Sim, obstacles: &[usize], ob: &Aabb) -> Option<[f64; 3]> {
    let over: Vec<Aabb> = obstacles
        .iter()
        .map(|&g| world_bounds(sim, &[g]))
        .filter(|b| {
            !b.is_empty()
                && b.min[2] > ob.max[2] - 0.005
                && b.min[2] < ob.max[2] + 0.20
                && b.min[0] < ob.max[0]
                && b.max[0] > ob.min[0]
                && b.min[1] < ob.max[1]
                && b.max[1] > ob.min[1]
        })
        .collect();
    if over.is_empty() {
        return None;
    }
    let margin = 0.02;
    let mut best: Option<(f64, [f64; 3])> = None;
    for axis in 0..2 {
        for sign in [1.0, -1.0] {
            // The shortest move along this direction that clears every overhanging box.
            let d = over
                .iter()
                .map(|b| {
                    if sign > 0.0 {
                        b.max[axis] - ob.min[axis] + margin
                    } else {
                        ob.max[axis] - b.min[axis] + margin
                    }
                })
                .fold(0.0, f64::max);
            if d < 0.15 && best.is_none_or(|(bd, _)| d < bd) {
                let mut v = [0.0; 3];
                v[axis] = sign * d;
                best = Some((d, v));
            }
        }
    }
    best.map(|(_, v)| v)
}

/// Where the origin of a flat object (much wider than it is tall in its own frame: a plate, a
/// tray) held tilted by more than 15° would come to rest if it fell flat, pivoting on its lowest
/// point. `None` for other objects or small tilts.
fn flat_rest(sim: &Sim, o: &ObjectInfo) -> Option<[f64; 3]> {
    let body = cerebra_env::body_of(sim, &o.name)?;
    let (origin, rot) = (sim.xpos(body)?, sim.xmat(body)?);
    let geoms = collision_geoms(sim, o);
    let local = crate::geometry::frame_bounds(sim, &geoms, origin, &rot);
    if local.is_empty() {
        return None;
    }
    let h = local.half();
    if h[2] > 0.4 * h[0].min(h[1]) {
        return None;
    }
    let z = column(&rot, 2);
    let up = if z[2] >= 0.0 { z } else { scale(z, -1.0) };
    let tilt = up[2].clamp(-1.0, 1.0).acos();
    if tilt < 0.26 {
        return None;
    }
    let low = crate::geometry::lowest_point(sim, &geoms)?;
    let axis = unit(crate::math::cross(up, [0.0, 0.0, 1.0]));
    let fix = crate::math::rot_axis(axis, tilt);
    Some(add(low, crate::math::mat_vec(&fix, sub(origin, low))))
}

/// The lowest point of the hand box at grip-site pose `(pos, rot)`.
fn hand_lowest(pos: [f64; 3], rot: &Mat3) -> f64 {
    let (lo, hi) = HAND_BOX;
    let mut z = f64::INFINITY;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            for sz in [lo[2], hi[2]] {
                z = z.min(add(pos, crate::math::mat_vec(rot, [sx, sy, sz]))[2]);
            }
        }
    }
    z
}

/// The topmost body below the world that holds `body` (a cabinet for its drawer).
fn root_body(sim: &Sim, mut body: usize) -> usize {
    while let Some(p) = sim.model().body_parent(body) {
        if p == 0 || p == body {
            break;
        }
        body = p;
    }
    body
}

/// The hand's collision box in the grip-site frame (fingers open): `(min, max)`.
const HAND_BOX: ([f64; 3], [f64; 3]) = ([-0.106, -0.032, -0.125], [0.106, 0.032, -0.026]);

/// The lowest grip-site height at `(pos xy, rot)` that keeps the hand box 1 cm above every
/// obstacle under its footprint.
fn hand_floor(sim: &Sim, obstacles: &[usize], pos: [f64; 3], rot: &Mat3) -> f64 {
    let (lo, hi) = HAND_BOX;
    let mut foot = Aabb::EMPTY;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            foot.grow(add(pos, crate::math::mat_vec(rot, [sx, sy, hi[2]])));
        }
    }
    // The hand's lowest point sits -hi[2] above the grip site when pointing down.
    obstacles
        .iter()
        .map(|&g| world_bounds(sim, &[g]))
        .filter(|b| {
            !b.is_empty()
                && b.min[0] < foot.max[0]
                && b.max[0] > foot.min[0]
                && b.min[1] < foot.max[1]
                && b.max[1] > foot.min[1]
        })
        .map(|b| b.max[2] + hi[2] + 0.01)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The open fingers' box in the grip-site frame.
const FINGER_BOX: ([f64; 3], [f64; 3]) = ([-0.07, -0.011, -0.05], [0.07, 0.011, 0.0125]);

/// How deep the hand and fingers, descending the last 10 cm to `(pos, rot)`, would overlap
/// the obstacles' bounding boxes (sum of overlap depths; 0 when clear).
fn hand_overlap(sim: &Sim, obstacles: &[usize], pos: [f64; 3], rot: &Mat3) -> f64 {
    let boxes = obstacles
        .iter()
        .map(|&g| world_bounds(sim, &[g]))
        .collect::<Vec<_>>();
    let mut total = 0.0;
    // Back along the approach (the grip site's z axis points into the grasp).
    let back = scale(column(rot, 2), -1.0);
    for lift in [0.0, 0.05, 0.10] {
        let p = add(pos, scale(back, lift));
        for part in [HAND_BOX, FINGER_BOX] {
            total += box_overlap(&boxes, p, rot, part);
        }
    }
    total
}

fn box_overlap(boxes: &[Aabb], pos: [f64; 3], rot: &Mat3, part: ([f64; 3], [f64; 3])) -> f64 {
    let mut hb = Aabb::EMPTY;
    let (lo, hi) = part;
    for sx in [lo[0], hi[0]] {
        for sy in [lo[1], hi[1]] {
            for sz in [lo[2], hi[2]] {
                hb.grow(add(pos, crate::math::mat_vec(rot, [sx, sy, sz])));
            }
        }
    }
    boxes
        .iter()
        .map(|b| {
            let d: Vec<f64> = (0..3)
                .map(|i| (hb.max[i].min(b.max[i]) - hb.min[i].max(b.min[i])).max(0.0))
                .collect();
            d.iter().copied().fold(f64::INFINITY, f64::min)
        })
        .sum()
}

/// Where the hand goes to set an object (its box `local` and origin `origin` in the hand
/// frame, the hand now at `r0`) into enclosure `e`: `(rotation, grip point, deepest reach of
/// the object along the inward normal from the grip)`. Tried in order: the hand as it is, then
/// turned about world z so that its fingers close across the normal and tilted about that
/// closing axis towards the opening by up to 90° (the object tilting with it); each set with
/// the object's centre at, in front of or behind the region's centre. It fits when the object
/// clears the roof, the hand and fingers keep out of the roof's box and the object's origin
/// lands inside the region.
fn insert_pose(
    sim: &Sim,
    e: &Enclosure,
    local: &Aabb,
    origin: [f64; 3],
    r0: &Mat3,
    others: &[Aabb],
) -> Option<(Mat3, [f64; 3], f64)> {
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let pick = |bit: usize, k: usize| {
                if i & bit == 0 {
                    local.min[k]
                } else {
                    local.max[k]
                }
            };
            [pick(1, 0), pick(2, 1), pick(4, 2)]
        })
        .collect();
    let n = scale(e.out, -1.0);
    let roof: Vec<Aabb> = e.roof.iter().map(|&g| world_bounds(sim, &[g])).collect();
    let inside = |q: [f64; 3]| (0..2).all(|i| (q[i] - e.centre[i]).abs() < e.ext[i] - 0.01);
    let side = unit(crate::math::cross([0.0, 0.0, 1.0], e.out));
    // The forearm trails the hand out of the opening: nothing may stand in that corridor
    // (35 cm long, 10 cm wide) at the hand's height.
    let corridor_clear = |at: [f64; 3]| {
        others.iter().all(|b| {
            if b.max[2] < at[2] - 0.06 || b.min[2] > at[2] + 0.06 {
                return true;
            }
            (0..=14).all(|k| {
                let q = add(at, scale(e.out, 0.05 + 0.3 * k as f64 / 14.0));
                !b.covers_xy(q[0], q[1], 0.05)
            })
        })
    };
    let pose_for = |r: &Mat3, depth: f64, lateral: f64| {
        let world: Vec<[f64; 3]> = corners
            .iter()
            .map(|c| crate::math::mat_vec(r, *c))
            .collect();
        let lo = world.iter().map(|w| w[2]).fold(f64::INFINITY, f64::min);
        let hi = world.iter().map(|w| w[2]).fold(f64::NEG_INFINITY, f64::max);
        let mid = crate::math::mat_vec(r, local.center());
        let deep = world
            .iter()
            .map(|w| crate::math::dot(*w, n))
            .fold(f64::NEG_INFINITY, f64::max);
        let c = add(add(e.centre, scale(n, depth)), scale(side, lateral));
        let at = [c[0] - mid[0], c[1] - mid[1], e.floor + 0.012 - lo];
        let f1 = at[2] + hi < e.ceiling - 0.004;
        let ov = box_overlap(&roof, at, r, HAND_BOX) + box_overlap(&roof, at, r, FINGER_BOX);
        let f3 = inside(add(at, crate::math::mat_vec(r, origin)));
        if std::env::var_os("CEREBRA_SKILL_TRACE").is_some() {
            eprintln!(
                "  pose z {:.3} depth {depth:.3}: height {:.3} of {:.3}, overlap {ov:.4}, origin inside {f3}",
                column(r, 2)[2],
                hi - lo,
                e.ceiling - e.floor
            );
        }
        let fits = f1 && ov == 0.0 && f3 && corridor_clear(at);
        (at, deep, fits, e.ceiling - e.floor - (hi - lo))
    };
    // The closing axis nearer the hand's now first: the smaller turn.
    let mut x1 = unit(crate::math::cross([0.0, 0.0, 1.0], n));
    if crate::math::dot(x1, column(r0, 0)) < 0.0 {
        x1 = scale(x1, -1.0);
    }
    let mut cands: Vec<Mat3> = vec![*r0];
    for sign in [1.0, -1.0] {
        let x = scale(x1, sign);
        let down_rot =
            crate::math::from_columns(x, crate::math::cross([0.0, 0.0, -1.0], x), [0.0, 0.0, -1.0]);
        for k in 0..=6 {
            let a = k as f64 * std::f64::consts::FRAC_PI_2 / 6.0;
            for s in [1.0, -1.0] {
                let r = mat_mul(&crate::math::rot_axis(x, s * a), &down_rot);
                if crate::math::dot(column(&r, 2), n) >= -1e-9 {
                    cands.push(r);
                }
            }
        }
    }
    let reach = (0..3).map(|i| (e.out[i] * e.ext[i]).abs()).sum::<f64>();
    // The first that leaves 2 cm under the roof, else the one that leaves most.
    let mut best: Option<(Mat3, [f64; 3], f64, f64)> = None;
    let width = (0..3).map(|i| (side[i] * e.ext[i]).abs()).sum::<f64>();
    let laterals = [0.0, 0.3, -0.3, 0.6, -0.6].map(|f| f * width);
    for (r, depth, lateral) in laterals.iter().flat_map(|&l| {
        cands
            .iter()
            .flat_map(move |r| [-0.3, 0.0, -0.6, 0.3, -0.8, -1.0].map(|d| (*r, d, l)))
    }) {
        {
            let (at, deep, fits, room) = pose_for(&r, depth * reach, lateral);
            if !fits {
                continue;
            }
            if room >= 0.02 {
                return Some((r, at, deep));
            }
            if best.is_none_or(|b| room > b.3) {
                best = Some((r, at, deep, room));
            }
        }
    }
    best.map(|(r, at, deep, _)| (r, at, deep))
}

/// The enclosure of region `target` when a fixed roof of its own body covers it: the floor
/// and roof over its centre, and the open side facing the robot most.
fn enclosure(task: &CompiledTask, sim: &Sim, target: &str) -> Option<Enclosure> {
    let m = sim.model();
    let site = m.id(ObjKind::Site, target)?;
    let body = m.site_body(site)?;
    let owner = task
        .scene
        .objects
        .iter()
        .find(|o| o.sites.iter().any(|s| s.name == target))?;
    let geoms: Vec<usize> = collision_geoms(sim, owner)
        .into_iter()
        .filter(|&g| m.geom_body(g) == Some(body))
        .collect();
    let c = sim.site_xpos(site)?;
    let h = m.site_size(site)?;
    let r = sim.site_xmat(site)?;
    let ext: [f64; 3] =
        std::array::from_fn(|row| (0..3).map(|i| (r[3 * row + i] * h[i]).abs()).sum::<f64>());
    let mut floor = f64::NEG_INFINITY;
    let mut ceiling = f64::INFINITY;
    let mut roof = Vec::new();
    for &g in &geoms {
        let b = world_bounds(sim, &[g]);
        if b.is_empty() || !b.covers_xy(c[0], c[1], 0.0) {
            continue;
        }
        if b.max[2] <= c[2] + 0.02 {
            floor = floor.max(b.max[2]);
        } else if b.min[2] >= c[2] - 0.02 {
            // A roof spans the region's footprint (a basket's handle arching over does not).
            let spans = (0..2)
                .all(|i| b.max[i].min(c[i] + ext[i]) - b.min[i].max(c[i] - ext[i]) > 1.2 * ext[i]);
            if spans {
                ceiling = ceiling.min(b.min[2]);
                roof.push(g);
            }
        }
    }
    if !ceiling.is_finite() || ceiling - c[2] > 0.35 {
        return None;
    }
    if !floor.is_finite() {
        floor = c[2] - ext[2];
    }
    // The hand keeps out of the walls round the opening too.
    for &g in &geoms {
        let b = world_bounds(sim, &[g]);
        if std::env::var_os("CEREBRA_SKILL_DEBUG_GEOMS").is_some() {
            eprintln!(
                "  enclosure geom {:?} {:?}..{:?}",
                m.name(ObjKind::Geom, g),
                b.min.map(|x| (x * 1000.0).round() / 1000.0),
                b.max.map(|x| (x * 1000.0).round() / 1000.0)
            );
        }
        if !b.is_empty() && b.max[2] > floor + 0.002 && !roof.contains(&g) {
            roof.push(g);
        }
    }
    let mid = 0.5 * (floor + ceiling);
    let base = robot_base(sim);
    let to_robot = unit([base[0] - c[0], base[1] - c[1], 0.0]);
    let boxes: Vec<Aabb> = geoms.iter().map(|&g| world_bounds(sim, &[g])).collect();
    let blocked = |u: [f64; 3]| {
        let reach = (0..3).map(|i| (u[i] * ext[i]).abs()).sum::<f64>();
        (0..=8).any(|k| {
            let t = 0.5 * reach + (0.5 * reach + 0.06) * k as f64 / 8.0;
            let q = [c[0] + u[0] * t, c[1] + u[1] * t, mid];
            boxes
                .iter()
                .any(|b| (0..3).all(|i| q[i] > b.min[i] && q[i] < b.max[i]))
        })
    };
    let out = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
    ]
    .into_iter()
    .filter(|u| !blocked(*u))
    .max_by(|a, b| crate::math::dot(*a, to_robot).total_cmp(&crate::math::dot(*b, to_robot)))?;
    Some(Enclosure {
        centre: c,
        ext,
        floor,
        ceiling,
        roof,
        out,
    })
}

/// The robot base position (`robot0_base`).
fn robot_base(sim: &Sim) -> [f64; 3] {
    sim.model()
        .id(ObjKind::Body, "robot0_base")
        .and_then(|b| sim.xpos(b))
        .unwrap_or([-0.66, 0.0, 0.9])
}

/// The highest top among `geoms` whose footprint comes within `width` of the segment `a → b`
/// (xy only).
fn corridor_top(sim: &Sim, geoms: &[usize], a: [f64; 3], b: [f64; 3], width: f64) -> f64 {
    let mut top = f64::NEG_INFINITY;
    for &g in geoms {
        let bb: Aabb = world_bounds(sim, &[g]);
        if bb.is_empty() {
            continue;
        }
        // Sample the segment.
        let d = norm(sub(b, a));
        let n = ((d / 0.02).ceil() as usize).max(1);
        let hit = (0..=n).any(|i| {
            let t = i as f64 / n as f64;
            let p = add(a, scale(sub(b, a), t));
            bb.covers_xy(p[0], p[1], width)
        });
        if hit {
            top = top.max(bb.max[2]);
        }
    }
    top
}
