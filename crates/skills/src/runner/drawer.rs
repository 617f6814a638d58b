//! Drawers: open by pulling the handle, close by pushing the front; the joint that moves a
//! part and LIBERO's thresholds for it, shared with doors and knobs.

use cerebra_assets::{Articulation, ClassInfo, Cmp, JointTest};
use cerebra_env::CompiledTask;
use cerebra_sim::{ObjKind, Sim};
use cerebra_world::ActionType;

use super::hand::hand_lowest;
use super::motion::{CLOSE, OPEN};
use super::pose::{DRAWER_PITCH, front_grasp, turned};
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{Aabb, joint, joint_q, world_bounds};
use crate::math::{add, column, scale, sub, unit};

/// The direction a test asks the joint to move in: +1 for `q > v`, −1 for `q < v`.
pub(super) fn direction(t: &JointTest) -> f64 {
    match t.cmp {
        Cmp::Gt | Cmp::Ge => 1.0,
        Cmp::Lt | Cmp::Le => -1.0,
    }
}

/// LIBERO's `(open, close)` or `(on, off)` joint tests of a category, from the assets class table.
pub(super) fn joint_tests(category: &str) -> Option<(JointTest, JointTest)> {
    match ClassInfo::of(category)?.articulation()? {
        Articulation::OpenClose { open, close, .. } => Some((open, close)),
        Articulation::OnOff { on, off, .. } => Some((on, off)),
        _ => None,
    }
}

impl SkillRunner {
    /// The joint that moves a part (the region's joint, or the object's first).
    pub(super) fn part_joint(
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

    /// Open and close. Hinged parts go on to [`SkillRunner::door`]; drawers (slide joints) are
    /// opened by grasping the handle from the front, fingers closing vertically round it, and
    /// pulling ([`Stage::Start`], [`Stage::Grabbed`]), closed by pushing the front in with the
    /// closed hand; then the hand lets go and backs off ([`Stage::Pulled`]) and the joint is
    /// checked against LIBERO's thresholds, with one more try.
    pub(super) fn articulate(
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
        // Drawers: the open test says which way the joint moves out (the wooden and white
        // cabinets' q < −0.14, towards −axis; the short cabinet's q > 0.1, towards +axis), the
        // joint's range how far it goes.
        let tests = joint_tests(&category);
        let out = tests.as_ref().map_or(-1.0, |(open, _)| direction(open));
        let axis = unit(sim.joint_axis(j).unwrap_or_default());
        let pull = scale(axis, out);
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
                tracing::debug!(
                    part,
                    ?handle,
                    ?pull,
                    q = ?joint_q(sim, j),
                    "drawer handle"
                );
                if tracing::enabled!(tracing::Level::TRACE) {
                    for &g in &crate::geometry::geoms_below(sim, root_body(sim, body)) {
                        let b = world_bounds(sim, &[g]);
                        tracing::trace!(
                            geom = ?m.name(ObjKind::Geom, g),
                            min = ?b.min.map(|x| (x * 1000.0).round() / 1000.0),
                            max = ?b.max.map(|x| (x * 1000.0).round() / 1000.0),
                            "cabinet geom"
                        );
                    }
                }
                let parts = geoms.iter().map(|&g| world_bounds(sim, &[g]));
                let short = short_pull(parts, &handle, pull);
                if opening && let Some(grip) = short {
                    // A short pull (the short cabinet's: 4.7 cm wide, 4.6 mm tall, 1 cm proud
                    // of the front) is too thin to be held from above and below, and the hand
                    // held that way reaches into the table or the fronts above: it is held
                    // across its width, the hand turned a quarter, its long side along the front,
                    // the fingertips against the front; pitched down like the grasp round a bar,
                    // so that over a drawer low on its cabinet the hand stays above the table.
                    let rot = self.turned_near(sim, &front_grasp(pull, DRAWER_PITCH));
                    let a = column(&rot, 2);
                    let h = grip.center();
                    tracing::debug!(part, ?grip, "short pull: held across its width");
                    self.work_rot = Some(rot);
                    let stage = add(h, scale(a, -0.14));
                    self.approach_front(sim, task, h, pull, stage);
                    self.mv(stage, rot, OPEN, 0.01, 0.8);
                    self.mv(add(h, scale(a, -0.05)), rot, OPEN, 0.003, 0.4);
                    self.mv_to_contact(
                        add(h, scale(a, 0.02)),
                        rot,
                        OPEN,
                        0.003,
                        self.settings.contact_speed,
                    );
                    self.squeeze();
                    self.then(Stage::Grabbed);
                } else if opening {
                    // From the front, pitched down by DRAWER_PITCH, fingers closing vertically
                    // round the bar, opened just enough for it.
                    let rot = self.front_grasp_near(sim, pull);
                    self.work_rot = Some(rot);
                    let a = column(&rot, 2);
                    let stage = add(h, scale(a, -0.14));
                    self.approach_front(sim, task, h, pull, stage);
                    // The fingers close on the way (6 steps in all), then open for the bar.
                    self.mv(stage, rot, CLOSE, 0.01, 0.8);
                    self.hold(CLOSE, 2);
                    self.hold(OPEN, 3);
                    self.mv(add(h, scale(a, -0.05)), rot, 0.0, 0.003, 0.4);
                    self.mv_to_contact(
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
                        // A short pull's drawer: the nearer turn, as when it was opened. A bar's:
                        // always the same turn (the nearer one takes LIBERO-10's bottom drawer
                        // of the white cabinet 408 control steps to shut, against 199).
                        rot = if short.is_some() {
                            self.turned_near(sim, &rot)
                        } else {
                            turned(&rot, 1.0)
                        };
                        tracing::debug!(part, "low front: pushing with the hand turned");
                    }
                    self.work_rot = Some(rot);
                    let stage = add(h, scale(a, -0.14));
                    self.approach_front(sim, task, h, pull, stage);
                    self.mv(stage, rot, CLOSE, 0.01, 0.8);
                    self.mv(front, rot, CLOSE, 0.005, 0.5);
                    // In past the shut position by 9 cm, so that the front is pushed home.
                    let q = joint_q(sim, j).unwrap_or(0.0);
                    let push = add(front, scale(pull, -(q.abs() + 0.09)));
                    self.mv_within(push, rot, CLOSE, 0.005, 0.5, 120);
                    self.then(Stage::Pulled);
                }
            }
            Stage::Grabbed => {
                if tracing::enabled!(tracing::Level::DEBUG) {
                    let m = sim.model();
                    tracing::debug!(
                        opening = self.gripper.opening(sim),
                        hand = ?self.gripper.pose(sim).0,
                        "drawer handle grabbed"
                    );
                    for c in sim.contacts() {
                        if self.gripper.geoms.contains(&c.geom1)
                            || self.gripper.geoms.contains(&c.geom2)
                        {
                            tracing::debug!(
                                geom1 = ?m.name(ObjKind::Geom, c.geom1),
                                geom2 = ?m.name(ObjKind::Geom, c.geom2),
                                "grabbed: gripper contact"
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
                // Out to 5 mm short of the end stop: a pull into the stop stalls the move.
                let q = joint_q(sim, j).unwrap_or(0.0);
                let [lo, hi] = m.jnt_range(j).unwrap_or([-0.16, 0.01]);
                let end = if out < 0.0 { lo } else { hi };
                let to = add(p, scale(pull, ((end - q).abs() - 0.005).max(0.02)));
                self.mv_within(to, rot, CLOSE, 0.005, 0.55, 120);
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
}

/// The widest handle (m, across the front) the open fingers take from the side.
const SHORT_PULL: f64 = 0.06;

/// The handle of a drawer as the fingers meet it, when it is a short pull: the drawer's parts
/// (their bounds) that stand out as far as its outermost part `handle` does along `pull` (a bar
/// and its posts, not the front behind them), when together they are at most [`SHORT_PULL`]
/// wide across the front and less tall than wide.
fn short_pull(parts: impl Iterator<Item = Aabb>, handle: &Aabb, pull: [f64; 3]) -> Option<Aabb> {
    let out = |b: &Aabb| {
        (0..3)
            .map(|i| if pull[i] >= 0.0 { b.max[i] } else { b.min[i] } * pull[i])
            .sum::<f64>()
    };
    let front = out(handle);
    let mut grip = Aabb::EMPTY;
    for b in parts {
        if !b.is_empty() && out(&b) >= front - 0.006 {
            grip.grow(b.min);
            grip.grow(b.max);
        }
    }
    let across = unit(crate::math::cross(pull, [0.0, 0.0, 1.0]));
    let size = sub(grip.max, grip.min);
    let width = (across[0] * size[0]).abs() + (across[1] * size[1]).abs();
    (width <= SHORT_PULL && size[2] < width).then_some(grip)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_tests_come_from_the_class_table() {
        // A LIBERO drawer is open past −0.14 (pulled out along −axis) and shut above 0.
        let (open, close) = joint_tests("white_cabinet").unwrap();
        assert!(open.holds(-0.15) && !open.holds(-0.13));
        assert!(close.holds(0.001) && !close.holds(-0.001));
        // A stove's knob: on and off.
        let (on, off) = joint_tests("flat_stove").unwrap();
        assert!(on.holds(0.5) && !on.holds(0.49));
        assert!(off.holds(-0.01) && !off.holds(0.0));
        // The way a drawer comes out: the wooden and white cabinets' towards −axis, the short
        // cabinet's towards +axis.
        for (cabinet, out) in [
            ("wooden_cabinet", -1.0),
            ("white_cabinet", -1.0),
            ("short_cabinet", 1.0),
        ] {
            let (open, _) = joint_tests(cabinet).unwrap();
            assert_eq!(direction(&open), out, "{cabinet}");
        }
        // Neither openable nor switchable, or unknown.
        assert!(joint_tests("akita_black_bowl").is_none());
        assert!(joint_tests("no_such_thing").is_none());
    }

    fn bx(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb { min, max }
    }

    #[test]
    fn a_short_pull_is_its_bar_and_posts_and_a_long_bar_is_not_one() {
        // The short cabinet's middle drawer (pulled out along +y): its front, a 2 mm bar and
        // two posts 1 cm proud of it, 4.7 cm wide and 4.6 mm tall together.
        let front = bx([-0.087, -0.219, 0.519], [0.106, -0.209, 0.561]);
        let bar = bx([-0.001, -0.201, 0.541], [0.02, -0.199, 0.545]);
        let posts = [
            bx([-0.012, -0.208, 0.541], [0.004, -0.199, 0.545]),
            bx([0.016, -0.21, 0.541], [0.03, -0.198, 0.545]),
            bx([0.028, -0.209, 0.541], [0.033, -0.205, 0.545]),
            bx([-0.014, -0.209, 0.541], [-0.009, -0.205, 0.545]),
        ];
        let parts = [front, bar].into_iter().chain(posts);
        let grip = short_pull(parts, &bar, [0.0, 1.0, 0.0]).expect("a short pull");
        assert!((grip.max[0] - grip.min[0] - 0.047).abs() < 1e-9, "{grip:?}");
        assert!(
            grip.min[1] > front.max[1] - 0.002,
            "the front is not part of it"
        );
        // The same parts pulled along −y: the front stands out furthest, and it is wide.
        let turned = [front, bar].into_iter().chain(posts);
        assert!(short_pull(turned, &front, [0.0, -1.0, 0.0]).is_none());
        // The wooden cabinet's bottom drawer: a bar 8.9 cm long on two standoffs.
        let bar = bx([-0.032, -0.208, 0.474], [0.057, -0.193, 0.49]);
        let standoffs = [
            bx([-0.025, -0.229, 0.477], [-0.015, -0.208, 0.488]),
            bx([0.04, -0.229, 0.477], [0.05, -0.208, 0.488]),
        ];
        let parts = [bar].into_iter().chain(standoffs);
        assert!(short_pull(parts, &bar, [0.0, 1.0, 0.0]).is_none());
    }
}
