//! Pour: tilt the held object over its target and check RoboCerebra's pour predicate over the
//! logged steps of the tilt.

use cerebra_env::CompiledTask;
use cerebra_sim::{ObjKind, Sim};

use super::motion::CLOSE;
use super::{Command, Failure, SkillRunner, Stage, robot_base};
use crate::geometry::{collision_geoms, world_bounds};
use crate::math::{add, mat_mul, scale, unit};

/// One pour-monitor entry: the poured object's body position and quaternion, the target's
/// position.
pub(super) type PourEntry = ([f64; 3], [f64; 4], [f64; 3]);

/// The pour turn the scripted pour must exceed: the strictest of the fork's thresholds (the
/// coffee-table class's 0.2; kitchen and study use 0.1).
const POUR_TURN: f64 = cerebra_env::monitors::POUR_QUAT_THRESHOLD_COFFEE;

impl SkillRunner {
    /// The poured object's body position and quaternion and the target's position now.
    pub(super) fn pour_entry(
        &self,
        task: &CompiledTask,
        sim: &Sim,
    ) -> Option<([f64; 3], [f64; 4], [f64; 3])> {
        let a = cerebra_env::body_of(sim, self.skill.object())?;
        let t = self.skill.target()?;
        let pb = match task.scene.object(t) {
            Some(_) => sim.xpos(cerebra_env::body_of(sim, t)?)?,
            None => sim.site_xpos(sim.model().id(ObjKind::Site, t)?)?,
        };
        Some((sim.xpos(a)?, sim.xquat(a)?, pb))
    }

    /// Pour: with the object in the hand, bring its body origin 12 cm above the target's top
    /// (in the xy of the target's origin, 4 cm short of it towards the robot), then tilt it
    /// about the horizontal axis across the robot's reach by 1.4 rad within 20 control steps
    /// (after 12 still ones), hold the tilt 12 steps (the monitor's 40-step window then spans the still steps and the tilt) and turn back. Succeeds when RoboCerebra's pour predicate holds over the steps of the tilt:
    /// within one 40-step log the object's body quaternion changed by more than 0.2 (raw
    /// 2-norm; the coffee-table class's threshold, the kitchen and study classes use 0.1) and
    /// the bodies came within 0.3 m.
    pub(super) fn pour(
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
                tracing::debug!(?at, ?xy, top, "pour over");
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
                // Tilt so that the object's top (the opening, held in the hand) leans away from
                // the robot, over the target, and its bottom swings back: the wrist bends back
                // towards the robot, which it can do at the far end of the reach (bending it the
                // other way there leaves the arm at its joint limits, unable to turn back).
                let base = robot_base(sim);
                let away = unit([p[0] - base[0], p[1] - base[1], 0.0]);
                let axis = unit(crate::math::cross(away, [0.0, 0.0, 1.0]));
                let total = 1.4;
                // The monitor's window is 40 steps: still before, tilted after.
                self.pour_log = Some(Vec::new());
                self.hold(CLOSE, 12);
                for k in 1..=5 {
                    let r = mat_mul(&crate::math::rot_axis(axis, total * k as f64 / 5.0), &rot);
                    self.mv_within(p, r, CLOSE, 0.02, 0.5, 4);
                }
                self.hold(CLOSE, 12);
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
                tracing::debug!(
                    object = name,
                    target,
                    logged = log.len(),
                    poured,
                    "pour checked"
                );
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
