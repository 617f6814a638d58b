//! Hinged doors (a microwave's): opened by following the arc with the handle in the hand,
//! closed by pushing the door along it.

use cerebra_env::CompiledTask;
use cerebra_sim::Sim;

use super::drawer::{direction, joint_tests};
use super::motion::{CLOSE, OPEN};
use super::pose::down;
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{joint_q, world_bounds};
use crate::math::{add, mat_mul, norm, rot_z, scale, sub, unit, yaw_of};

impl SkillRunner {
    /// Hinged doors (the microwave): open by grasping the handle top-down and following the arc
    /// about the hinge, turning the wrist with the door; close by pushing the handle side of the
    /// door along the arc with the closed hand.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn door(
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
            open_at + open_sign * 0.18 - q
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
                    // Where the handle's arc stays well inside the arm's reach the fingers
                    // close along the radius, across the vertical handle bar, one on each
                    // side of it, below the bar that joins its top to the door: a firm grasp
                    // that turns the door with the hand. Near the edge of the reach (LIBERO's
                    // microwave hinged at the table's front edge) the arm cannot follow the
                    // door that far: the fingers close along the door's normal over the
                    // handle's top, a looser hold that lets the door run on.
                    let end = about(h, dq);
                    let far = super::horizontal_reach(sim, end) >= super::pose::FAR_REACH;
                    let (yaw, below) = if far {
                        (yaw_of(crate::math::cross(axis, r)), 0.025)
                    } else {
                        (yaw_of(r), 0.04)
                    };
                    let turn = dq * axis[2].signum();
                    let rot = down(self.yaw_for_turn(sim, yaw, turn));
                    self.work_rot = Some(rot);
                    let grab = [h[0], h[1], handle.max[2] - below];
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
                    if far {
                        self.mv([grab[0], grab[1], grab[2] + 0.05], rot, OPEN, 0.004, 0.6);
                        self.mv(grab, rot, OPEN, 0.004, self.settings.contact_speed);
                    } else {
                        // The fingers end against the joining bar.
                        self.mv_to_contact(grab, rot, OPEN, 0.004, 1.0);
                    }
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
                    self.mv(start, rot, CLOSE, 0.012, 0.6);
                    let n = (dq.abs() / 0.15).ceil().max(1.0) as usize;
                    let base = add([h[0], h[1], z], scale(t, -0.01));
                    // Each push ends as soon as the hand stops: the door, pushed ahead of the
                    // arc, may reach its stop before the last of them.
                    for k in 1..=n {
                        let w = about(base, dq * k as f64 / n as f64);
                        self.mv_to_contact(w, rot, CLOSE, 0.01, 0.5);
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
                let n = (dq.abs() / 0.2).ceil().max(1.0) as usize;
                // The hand passes through the arc's waypoints (within 2.5 cm, or after 12
                // steps: the wrist lags the door it holds) and stops only at its end.
                for k in 1..=n {
                    let a = dq * k as f64 / n as f64;
                    let (tol, budget) = if k == n { (0.01, 40) } else { (0.025, 12) };
                    self.mv_within(
                        about(p, a),
                        mat_mul(&rot_z(a * axis[2].signum()), &rot),
                        CLOSE,
                        tol,
                        0.5,
                        budget,
                    );
                }
                self.then(Stage::Pulled);
            }
            Stage::Pulled => self.let_go(sim, 0.05),
            _ => {
                if done(q) {
                    return Ok(Some(Command::Done));
                }
                return self.retry(2);
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cerebra_assets::{Cmp, JointTest};

    #[test]
    fn direction_is_the_sign_of_the_move_a_test_asks_for() {
        let t = |cmp, value| JointTest { cmp, value };
        assert_eq!(direction(&t(Cmp::Gt, 0.1)), 1.0);
        assert_eq!(direction(&t(Cmp::Ge, -2.0)), 1.0);
        assert_eq!(direction(&t(Cmp::Lt, 0.1)), -1.0);
        assert_eq!(direction(&t(Cmp::Le, 2.0)), -1.0);
    }

    #[test]
    fn the_microwave_door_opens_towards_negative_angles() {
        let (open, close) = joint_tests("microwave").unwrap();
        assert_eq!(direction(&open), -1.0);
        assert_eq!(direction(&close), 1.0);
        assert!(open.value < close.value);
    }
}
