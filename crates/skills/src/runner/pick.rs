//! Pick and lift: grasp an object and raise it, trying the planned grasps in turn.

use cerebra_env::CompiledTask;
use cerebra_sim::{ObjKind, Sim};

use super::enclosure::insert_pose;
use super::grasp::Grasp;
use super::motion::{CLOSE, OPEN};
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{Aabb, collision_geoms, obstacle_geoms, world_bounds};
use crate::math::{add, column, scale, sub};

/// Highest grip-site z a lift goes to, unless that is less than 5 cm up.
const LIFT_TOP: f64 = 1.30;

/// The grip-site height a lift by `lift` from `z` goes to. From a high surface (a cabinet's
/// top) the full lift would take the arm to the top of its reach, a posture it comes out of
/// with the hand twisted; LIBERO's `up` (1 m) is met well below.
fn lift_height(z: f64, lift: f64) -> f64 {
    (z + lift).min(LIFT_TOP.max(z + 0.05))
}

impl SkillRunner {
    /// Pick (`lift` 15 cm) and lift (30 cm): wait for the object to rest, plan the grasps
    /// ([`SkillRunner::grasp_candidates`]), and try them in turn: above, down, squeeze
    /// ([`Stage::Start`]); slide out from under anything overhead and lift
    /// ([`Stage::Closed`]); done when the object rose with the hand ([`Stage::Lifted`]).
    /// Already holding it, the hand just lifts.
    pub(super) fn pick(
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
                        tracing::debug!(
                            object = name,
                            fit = ranked.iter().filter(|(k, _)| !k).count(),
                            of = ranked.len(),
                            "grasping again: the grasps that fit the enclosure first"
                        );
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
                self.mv_to_contact(g.point, rot, OPEN, 0.006, self.settings.contact_speed);
                self.hold(OPEN, 2);
                self.squeeze();
                self.then(Stage::Closed);
            }
            Stage::Closed => {
                if tracing::enabled!(tracing::Level::DEBUG) {
                    let m = sim.model();
                    for c in sim.contacts() {
                        if self.gripper.geoms.contains(&c.geom1)
                            || self.gripper.geoms.contains(&c.geom2)
                        {
                            tracing::debug!(
                                geom1 = ?m.name(ObjKind::Geom, c.geom1),
                                geom2 = ?m.name(ObjKind::Geom, c.geom2),
                                dist = c.dist,
                                hand = ?self.gripper.pose(sim).0,
                                "closed: gripper contact"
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
                    tracing::debug!(object = name, ?shift, "under something, sliding it out");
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
}

/// The horizontal move that takes an object with bounds `ob` out from under every obstacle
/// overhanging it (bottom above the object's top, footprint overlapping), with 2 cm to spare:
/// the shortest of the moves along ±x and ±y that clears them all. `None` when nothing
/// overhangs it, or no such move under 15 cm exists.
fn overhead_escape(sim: &Sim, obstacles: &[usize], ob: &Aabb) -> Option<[f64; 3]> {
    escape_from(obstacles.iter().map(|&g| world_bounds(sim, &[g])), ob)
}

/// [`overhead_escape`] from the obstacles' boxes.
fn escape_from(boxes: impl Iterator<Item = Aabb>, ob: &Aabb) -> Option<[f64; 3]> {
    let over: Vec<Aabb> = boxes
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lift_rises_by_its_height_below_the_top() {
        assert!((lift_height(0.9, 0.15) - 1.05).abs() < 1e-12);
        assert!((lift_height(0.9, 0.30) - 1.20).abs() < 1e-12);
        // Capped at LIFT_TOP...
        assert_eq!(lift_height(1.2, 0.15), LIFT_TOP);
        // ...but always 5 cm up, from a surface near or above it.
        assert!((lift_height(1.28, 0.15) - 1.33).abs() < 1e-12);
        assert!((lift_height(1.5, 0.30) - 1.55).abs() < 1e-12);
        // A lift of under 5 cm is kept.
        assert!((lift_height(1.4, 0.02) - 1.42).abs() < 1e-12);
    }

    fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb { min, max }
    }

    #[test]
    fn an_object_under_a_shelf_slides_out_the_shortest_way() {
        let bowl = aabb([0.0, 0.0, 0.9], [0.1, 0.1, 0.95]);
        // Nothing above it, or something high above or beside it: no move.
        assert_eq!(escape_from(std::iter::empty(), &bowl), None);
        let high = aabb([-1.0, -1.0, 1.2], [1.0, 1.0, 1.21]);
        let beside = aabb([0.2, 0.0, 0.96], [0.3, 0.1, 1.0]);
        assert_eq!(
            escape_from([high, beside, Aabb::EMPTY].into_iter(), &bowl),
            None
        );
        // A drawer bottom over the object's far 3 cm in +x: out by 3 + 2 cm along −x.
        let drawer = aabb([0.07, -0.5, 0.96], [0.6, 0.5, 0.98]);
        let v = escape_from([drawer].into_iter(), &bowl).unwrap();
        assert!(
            (v[0] + 0.05).abs() < 1e-12 && v[1] == 0.0 && v[2] == 0.0,
            "{v:?}"
        );
        // Covered over 16 cm or more in every direction: no move under 15 cm clears it.
        let lid = aabb([-0.2, -0.2, 0.96], [0.3, 0.3, 0.98]);
        assert_eq!(escape_from([lid].into_iter(), &bowl), None);
    }
}
