//! Place on, place in and stack: the object in the hand is set over its target and let go, or
//! set into an enclosure sideways, or set down to be grasped again in a way that fits one.

use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};
use cerebra_world::ActionType;

use super::enclosure::{Enclosure, enclosure, insert_pose};
use super::hand::hand_floor;
use super::motion::{CEILING, CLOSE, OPEN};
use super::{Command, Failure, SkillRunner, Stage};
use crate::geometry::{SiteBox, collision_geoms, obstacle_geoms, surface_at, world_bounds};
use crate::math::{add, column, mat_mul, norm, rot_z, scale, sub, unit};

impl SkillRunner {
    /// Place on, place in and stack, with the object in the hand: into an enclosure sideways
    /// ([`SkillRunner::insert`]; set down and grasped again when the grasp does not fit);
    /// otherwise over the target ([`SkillRunner::place_target`]), turned to fit the region,
    /// down to just above the surface and let go ([`Stage::Start`]); out and up
    /// ([`Stage::Released`]); checked by the skill's effect ([`SkillRunner::verify`]).
    pub(super) fn place(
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
                if rest != origin {
                    tracing::debug!(
                        object = name,
                        ?origin,
                        ?rest,
                        "held tilted: aiming where it comes to rest"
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
                if tracing::enabled!(tracing::Level::DEBUG) {
                    tracing::debug!(
                        object = name,
                        target,
                        ?xy,
                        surface,
                        hang,
                        turn,
                        ?release,
                        floor,
                        bounds = ?ob,
                        "place target"
                    );
                    if let Some(site) = sim.model().id(ObjKind::Site, &target) {
                        tracing::debug!(
                            at = ?sim.site_xpos(site),
                            half = ?sim.model().site_size(site),
                            xmat = ?sim.site_xmat(site),
                            "place region"
                        );
                    }
                    for &g in &others {
                        let b = world_bounds(sim, &[g]);
                        if b.covers_xy(release[0], release[1], 0.12) && b.max[2] > surface + 0.005 {
                            tracing::debug!(
                                geom = ?sim.model().name(ObjKind::Geom, g),
                                min = ?b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                max = ?b.max.map(|x| (x * 1000.0).round() / 1000.0),
                                "near the release"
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
            tracing::debug!(object = name, enclosure = ?e, held = ?local, "insert: no pose fits");
            return Ok(false);
        };
        let n = scale(e.out, -1.0);
        // Back out along the normal until the object's deepest point clears the opening.
        let front = crate::math::dot(e.centre, n)
            - (0..3).map(|i| (e.out[i] * e.ext[i]).abs()).sum::<f64>();
        let shift = (crate::math::dot(at, n) + deep - front + 0.04).max(0.04);
        let stage = add(at, scale(e.out, shift));
        tracing::debug!(
            object = name,
            enclosure = ?e,
            ?at,
            ?stage,
            turned = rot != r0,
            held = ?local,
            "insert"
        );
        let skip = [name];
        if tracing::enabled!(tracing::Level::DEBUG) {
            for other in task.scene.movables().filter(|m| m.name != name) {
                tracing::debug!(
                    other = other.name,
                    bounds = ?world_bounds(sim, &collision_geoms(sim, other)),
                    "insert: other object"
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
        tracing::debug!(object = name, at = ?down, "insert: setting it down to grasp it again");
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
