//! The motion-operation queue of a [`SkillRunner`] and its interpreter: servo moves with stall
//! detection, holds, squeezes that close until the fingers stop, waits for an object to come
//! to rest, and decision points; the helpers that queue them.

use cerebra_env::CompiledTask;
use cerebra_sim::Sim;

use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{Aabb, obstacle_geoms, world_bounds};
use crate::math::{Mat3, add, column, norm, scale, sub};
use crate::servo::{self, Target};

/// One queued motion operation. Each but [`Op::Decide`] acts for one or more control steps;
/// the interpreter is [`SkillRunner::tick`].
#[derive(Debug, Clone)]
pub(super) enum Op {
    /// Servo to `target` until within `tol` (and 0.06 rad), out of `budget` steps, or stalled.
    Move {
        target: Target,
        tol: f64,
        speed: f64,
        budget: usize,
        /// Best position error so far and the step it was reached (stall detection).
        best: (f64, usize),
        /// Steps without progress (once the rotation is done) that count as blocked.
        patience: usize,
    },
    /// Hold the pose the hand has when it starts (`at`) for `steps` steps, the gripper at `grip`.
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
    /// A decision point: the skill's state machine reads the scene and queues what follows.
    Decide(Stage),
}

/// The gripper action that opens the hand.
pub(super) const OPEN: f64 = -1.0;
/// The gripper action that closes the hand.
pub(super) const CLOSE: f64 = 1.0;
/// Highest grip-site z the arm is sent to.
pub(super) const CEILING: f64 = 1.45;

/// What the operation at the front of the queue did in one [`SkillRunner::tick`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Tick {
    /// It sends this action (one control step).
    Act([f64; 7]),
    /// It finished without acting; the next one runs in the same control step.
    Finished,
    /// A decision point was reached (and taken off the queue).
    Decide(Stage),
}

impl SkillRunner {
    /// Runs the operation at the front of the queue: the action it takes this control step,
    /// or that it finished or reached a decision point; `None` when the queue is empty.
    pub(super) fn tick(&mut self, sim: &Sim) -> Option<Tick> {
        let op = self.ops.front_mut()?;
        let (pos, rot) = self.gripper.pose(sim);
        match op {
            Op::Move {
                target,
                tol,
                speed,
                budget,
                best,
                patience,
            } => {
                let (ep, er) = servo::error(pos, &rot, target);
                if ep < best.0 - 0.001 {
                    *best = (ep, self.op_steps);
                }
                // Blocked: no progress for `patience` steps once the rotation is done.
                let stalled = self.op_steps > best.1 + *patience && er < 0.1;
                if (ep < *tol && er < 0.06) || self.op_steps >= *budget || stalled {
                    tracing::trace!(
                        to = ?target.pos.map(|x| (x * 1000.0).round() / 1000.0),
                        steps = self.op_steps,
                        error_m = ep,
                        error_rad = er,
                        stalled,
                        "move done"
                    );
                    self.ops.pop_front();
                    self.op_steps = 0;
                    return Some(Tick::Finished);
                }
                let gain = if ep < 0.03 { 2.0 } else { 1.0 };
                let a = servo::action(pos, &rot, target, *speed, gain);
                self.op_steps += 1;
                self.steps += 1;
                Some(Tick::Act(a))
            }
            Op::Hold { grip, steps, at } => {
                if self.op_steps >= *steps {
                    self.ops.pop_front();
                    self.op_steps = 0;
                    return Some(Tick::Finished);
                }
                let t = *at.get_or_insert(Target {
                    pos,
                    rot,
                    grip: *grip,
                });
                let a = servo::action(pos, &rot, &t, self.settings.contact_speed, 2.0);
                self.op_steps += 1;
                self.steps += 1;
                Some(Tick::Act(a))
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
                    return Some(Tick::Finished);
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
                Some(Tick::Act(a))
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
                    return Some(Tick::Finished);
                }
                let t = *at.get_or_insert(Target {
                    pos,
                    rot,
                    grip: OPEN,
                });
                let a = servo::action(pos, &rot, &t, self.settings.contact_speed, 2.0);
                self.op_steps += 1;
                self.steps += 1;
                Some(Tick::Act(a))
            }
            Op::Decide(stage) => {
                let stage = *stage;
                self.ops.pop_front();
                self.op_steps = 0;
                Some(Tick::Decide(stage))
            }
        }
    }

    /// Queues a move to `(pos, rot)` with the gripper at `grip`, within `tol` (m), at up to
    /// `speed`, giving up after 150 control steps; `pos` is capped at [`CEILING`].
    pub(super) fn mv(&mut self, pos: [f64; 3], rot: Mat3, grip: f64, tol: f64, speed: f64) {
        self.mv_within(pos, rot, grip, tol, speed, 150);
    }

    /// Like [`SkillRunner::mv`], giving up after `budget` control steps.
    pub(super) fn mv_within(
        &mut self,
        pos: [f64; 3],
        rot: Mat3,
        grip: f64,
        tol: f64,
        speed: f64,
        budget: usize,
    ) {
        self.push_move(pos, rot, grip, tol, speed, budget, 15);
    }

    /// Like [`SkillRunner::mv`] for a move that may end against something (a handle between the
    /// fingers, a grasp descending onto a drawer's floor): blocked after 5 steps without
    /// progress rather than 15.
    pub(super) fn mv_to_contact(
        &mut self,
        pos: [f64; 3],
        rot: Mat3,
        grip: f64,
        tol: f64,
        speed: f64,
    ) {
        self.push_move(pos, rot, grip, tol, speed, 150, 5);
    }

    #[allow(clippy::too_many_arguments)]
    fn push_move(
        &mut self,
        pos: [f64; 3],
        rot: Mat3,
        grip: f64,
        tol: f64,
        speed: f64,
        budget: usize,
        patience: usize,
    ) {
        let pos = [pos[0], pos[1], pos[2].min(CEILING)];
        self.ops.push_back(Op::Move {
            target: Target { pos, rot, grip },
            tol,
            speed,
            budget,
            best: (f64::INFINITY, 0),
            patience,
        });
    }

    /// Queues holding the pose for `steps` control steps with the gripper at `grip`.
    pub(super) fn hold(&mut self, grip: f64, steps: usize) {
        self.ops.push_back(Op::Hold {
            grip,
            steps,
            at: None,
        });
    }

    /// Queues closing the hand until the fingers stop (6 to 30 control steps).
    pub(super) fn squeeze(&mut self) {
        self.ops.push_back(Op::Squeeze {
            min: 6,
            max: 30,
            at: None,
            last: f64::INFINITY,
            still: 0,
        });
    }

    /// Starts the skill over while fewer than `tries` attempts were made; then it is blocked.
    pub(super) fn retry(&mut self, tries: usize) -> Result<Option<Command>, Failure> {
        self.attempt += 1;
        if self.attempt < tries {
            self.then(Stage::Start);
            Ok(None)
        } else {
            Err(Failure::Blocked)
        }
    }

    /// Opens the hand, rises by `rise` and checks the result.
    pub(super) fn let_go(&mut self, sim: &Sim, rise: f64) {
        let (p, rot) = self.gripper.pose(sim);
        self.hold(OPEN, 6);
        self.mv(add(p, [0.0, 0.0, rise]), rot, OPEN, 0.02, 0.6);
        self.then(Stage::Verify);
    }

    /// Objects dropped at reset may still be falling or rocking: the first call waits for `body`
    /// to come to rest and starts the skill again (true), later calls do nothing (false).
    pub(super) fn await_rest(&mut self, body: usize) -> bool {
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

    /// Queues the decision point `stage`.
    pub(super) fn then(&mut self, stage: Stage) {
        self.ops.push_back(Op::Decide(stage));
    }

    /// Moves at a safe height to above `to` (grip-site xy), rotating to `rot` on the way.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn travel(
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
