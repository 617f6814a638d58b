//! Knobs (a stove's): turned on or off by grasping the fin and turning the wrist.

use cerebra_env::CompiledTask;
use cerebra_sim::Sim;
use cerebra_world::ActionType;

use super::drawer::joint_tests;
use super::motion::{CLOSE, OPEN};
use super::pose::down;
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{joint_q, world_bounds};
use crate::math::{column, mat_mul, rot_z, unit, yaw_of};

impl SkillRunner {
    /// Turn on and turn off: grasp the knob's fin from above, fingers across it with room in
    /// the wrist for the turn ([`Stage::Start`]); turn it past LIBERO's threshold in steps of
    /// about 0.3 rad ([`Stage::Grabbed`]); let go ([`Stage::Pulled`]); check, with two more tries.
    pub(super) fn knob(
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
}
