//! Place targeting: where in a region (or on an object) a held object goes, keeping clear of
//! what already stands there, and the turn that lines it up with an elongated region.

use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};
use cerebra_world::ActionType;

use super::{Failure, SkillRunner};
use crate::geometry::{Aabb, SiteBox, collision_geoms, planar_shape, surface_at, world_bounds};
use crate::math::{add, column, wrap, yaw_of};

impl SkillRunner {
    /// The yaw turn that lines the held object's long horizontal side up with an elongated
    /// region's (0 for other targets), chosen mod π to suit the wrist.
    pub(super) fn align_turn(&self, sim: &Sim, o: &ObjectInfo, target: &str) -> f64 {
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
    pub(super) fn place_target(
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

    /// The point of a region to aim at: its centre, or, when something already stands there,
    /// the spot inside the region whose footprint keeps the widest gap to everything movable
    /// standing in it (where none keeps clear, the one furthest from their origins), never one
    /// a drawer keeps under its cabinet, nor, on a whole table, one in the way the hand takes to
    /// push an open drawer shut ([`open_drawer_ways`]). Footprints are the objects' horizontal bounds (the held
    /// object's as it hangs in the hand); the offsets run along the region's own horizontal
    /// axes (a drawer's site is turned so that its x axis points down).
    fn free_spot(&self, task: &CompiledTask, sim: &Sim, site: usize) -> [f64; 3] {
        let bx = SiteBox::of(sim, site).unwrap_or(SiteBox {
            pos: [0.0; 3],
            xmat: crate::math::IDENTITY,
            half: [0.0; 3],
        });
        let (c, h, r) = (bx.pos, bx.half, bx.xmat);
        let (u, v) = bx.plane();
        // Only objects already standing inside the region compete for it: in its footprint, and
        // not below its floor (the pudding in the drawer under the cabinet's top does not).
        let floor = c[2] - bx.extent(2);
        let inside = |q: [f64; 3]| {
            let d = bx.local(q);
            d[u].abs() < h[u] && d[v].abs() < h[v] && q[2] > floor - 0.02
        };
        let bounds = |o: &ObjectInfo| {
            Some(world_bounds(sim, &collision_geoms(sim, o))).filter(|b| !b.is_empty())
        };
        let footprint = |b: Aabb| -> Footprint {
            let (m, e) = (b.center(), b.half());
            ([m[0], m[1]], [e[0], e[1]])
        };
        let held_bounds = task.scene.object(self.skill.object()).and_then(bounds);
        let held = held_bounds.map_or([0.03; 2], |b| footprint(b).1);
        let held_height = held_bounds.map_or(0.0, |b| 2.0 * b.half()[2]);
        // Each other object's origin and footprint.
        let others: Vec<([f64; 3], Footprint)> = task
            .scene
            .movables()
            .filter(|o| o.name != self.skill.object())
            // The region's own object (a basket) does not compete for it.
            .filter(|o| {
                !o.sites
                    .iter()
                    .any(|x| sim.model().id(ObjKind::Site, &x.name) == Some(site))
            })
            .filter_map(|o| {
                let q = cerebra_env::body_of(sim, &o.name).and_then(|b| sim.xpos(b))?;
                inside(q).then_some(q).zip(bounds(o).map(footprint))
            })
            .collect();
        // The gap between the held object's footprint at `p` and the nearest other one
        // (negative when they overlap): the larger of the two axis gaps.
        let gap = |p: [f64; 3]| {
            others
                .iter()
                .map(|(_, (m, e))| {
                    let gx = (p[0] - m[0]).abs() - e[0] - held[0];
                    let gy = (p[1] - m[1]).abs() - e[1] - held[1];
                    gx.max(gy)
                })
                .fold(f64::INFINITY, f64::min)
        };
        // A drawer's region runs back into its cabinet: the part under the cabinet's geoms above
        // the region's box (the drawer above overhangs an open lower drawer) cannot be reached
        // from above.
        let top = c[2] + bx.extent(2);
        let cover: Vec<Aabb> = task
            .scene
            .objects
            .iter()
            .filter(|o| {
                o.sites.iter().any(|x| {
                    !x.joints.is_empty() && sim.model().id(ObjKind::Site, &x.name) == Some(site)
                })
            })
            .flat_map(|o| collision_geoms(sim, o))
            .map(|g| world_bounds(sim, &[g]))
            .filter(|b| b.min[2] > (top - 0.005).max(floor + held_height))
            .collect();
        // On a whole table, the way to an open drawer's front stays clear: the hand comes back
        // to close it.
        let large = h[u].min(h[v]) > 0.2;
        let ways = if large {
            open_drawer_ways(task, sim)
        } else {
            Vec::new()
        };
        let covered = |p: [f64; 3]| {
            cover.iter().chain(&ways).any(|b| {
                b.min[0] < p[0] + held[0]
                    && b.max[0] > p[0] - held[0]
                    && b.min[1] < p[1] + held[1]
                    && b.max[1] > p[1] - held[1]
            })
        };
        let clearance = |p: [f64; 3]| {
            if covered(p) {
                f64::NEG_INFINITY
            } else {
                gap(p)
            }
        };
        if clearance(c) > CLEAR {
            return c;
        }
        let mut best = (clearance(c), c);
        let along = |du: f64, dv: f64| {
            let mut l = [0.0; 3];
            l[u] = du;
            l[v] = dv;
            add(c, crate::math::mat_vec(&r, l))
        };
        if large {
            // A large region (a whole table): the clear point nearest its centre, on a 5 cm grid
            // up to 15 cm out and within the arm's comfortable reach; its far corners are out
            // of reach, and fixtures stand by its edges.
            let mut grid: Vec<[f64; 3]> = (-3..=3)
                .flat_map(|i| (-3..=3).map(move |j| (0.05 * f64::from(i), 0.05 * f64::from(j))))
                .map(|(du, dv)| along(du, dv))
                .filter(|p| super::horizontal_reach(sim, *p) < 0.7)
                .collect();
            grid.sort_by(|a, b| {
                let d = |p: &[f64; 3]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
                d(a).total_cmp(&d(b))
            });
            for p in grid {
                let d = clearance(p);
                if d > CLEAR {
                    return p;
                }
                if d > best.0 + 0.005 {
                    best = (d, p);
                }
            }
            return best.1;
        }
        // How far from the centre the held object may go: containers (`place_in`) keep its
        // footprint inside their walls; surfaces can use their edges.
        let reach = |axis: usize| {
            let w = column(&r, axis);
            let own = (w[0] * held[0]).abs() + (w[1] * held[1]).abs();
            if self.skill.action == ActionType::PlaceIn {
                (h[axis] - own - 0.005).max(0.5 * h[axis].min(own))
            } else {
                0.85 * h[axis]
            }
        };
        let (ru, rv) = (reach(u), reach(v));
        // Where no spot keeps clear (a small region), the one furthest from the others' origins.
        let spread = |p: [f64; 3]| {
            others
                .iter()
                .map(|(q, _)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min)
        };
        let scales: &[f64] = if self.skill.action == ActionType::PlaceIn {
            &[1.0, 0.5]
        } else {
            &[1.0]
        };
        let mut far = (spread(c), c);
        for f in scales {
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
                let p = along(f * ru * i, f * rv * j);
                let (d, e) = (clearance(p), spread(p));
                if d > best.0 + 0.005 {
                    best = (d, p);
                }
                if d > f64::NEG_INFINITY && e > far.0 + 0.005 {
                    far = (e, p);
                }
            }
        }
        if best.0 > 0.0 { best.1 } else { far.1 }
    }
}

/// How far (m) in front of an open drawer the hand needs the table clear to push it shut.
const DRAWER_WAY: f64 = 0.10;

/// The horizontal boxes the hand passes through to push each open drawer shut: the drawer's
/// bounds, grown by [`DRAWER_WAY`] along the way it opened and 2 cm to each side.
fn open_drawer_ways(task: &CompiledTask, sim: &Sim) -> Vec<Aabb> {
    let m = sim.model();
    let mut joints: Vec<usize> = task
        .scene
        .objects
        .iter()
        .flat_map(|o| &o.sites)
        .flat_map(|x| &x.joints)
        .filter_map(|j| crate::geometry::joint(sim, j))
        .filter(|&j| m.jnt_type(j) == Some(2))
        .collect();
    joints.sort_unstable();
    joints.dedup();
    joints
        .into_iter()
        .filter_map(|j| {
            let q = crate::geometry::joint_q(sim, j)?;
            if q.abs() < 0.03 {
                return None;
            }
            let out = crate::math::scale(crate::math::unit(sim.joint_axis(j)?), q.signum());
            let mut b = world_bounds(sim, &crate::geometry::geoms_below(sim, m.jnt_body(j)?));
            let tip = [0, 1, 2].map(|i| if out[i] >= 0.0 { b.max[i] } else { b.min[i] });
            b.grow(add(tip, crate::math::scale(out, DRAWER_WAY)));
            let side = [out[1].abs(), out[0].abs(), 0.0];
            let g = crate::math::scale(side, 0.02);
            b.grow(add(b.max, g));
            b.grow(crate::math::sub(b.min, g));
            Some(b)
        })
        .collect()
}

/// A horizontal footprint: centre and half extents (m).
type Footprint = ([f64; 2], [f64; 2]);

/// The gap (m) between footprints at which a spot counts as clear.
const CLEAR: f64 = 0.01;
