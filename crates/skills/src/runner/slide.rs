//! Push and pull: slide an object over the table into a region without grasping it.

use cerebra_env::CompiledTask;
use cerebra_sim::{ObjKind, Sim};

use super::hand::hand_floor;
use super::motion::CLOSE;
use super::pose::down;
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{collision_geoms, obstacle_geoms, world_bounds};
use crate::math::{add, norm, scale, sub, unit, yaw_of};

impl SkillRunner {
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
    pub(super) fn slide(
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
                if tracing::enabled!(tracing::Level::DEBUG) {
                    tracing::debug!(
                        floor,
                        wants = z,
                        flat,
                        "behind the object the hand can go down to"
                    );
                    for &g in &others {
                        let b = world_bounds(sim, &[g]);
                        if b.covers_xy(start[0], start[1], 0.11) && b.max[2] > z {
                            tracing::debug!(
                                geom = ?sim.model().name(ObjKind::Geom, g),
                                min = ?b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                max = ?b.max.map(|x| (x * 1000.0).round() / 1000.0),
                                "behind the object"
                            );
                        }
                    }
                    tracing::debug!(bounds = ?ob, ?dir, "slid object");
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
                    tracing::debug!(short, at = ?origin, hand = ?p, "stopped short: on");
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
}
