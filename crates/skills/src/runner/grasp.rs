//! Grasp synthesis: candidate grip points and hand yaws on an object, from its footprint
//! (across the short side), its rim (bowls, mugs) or its narrow ends (handles), ranked by a
//! dry run of the hand's box model against the other objects.

use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};

use super::hand::hand_overlap;
use super::{Failure, SkillRunner, horizontal_reach, robot_base};
use crate::geometry::{Aabb, collision_geoms, obstacle_geoms, planar_shape, world_bounds};
use crate::math::{add, column, rot_z, scale, sub, unit, yaw_of};

/// A grasp: grip-site point and hand yaw.
#[derive(Debug, Clone, Copy)]
pub(super) struct Grasp {
    /// Where the grip site goes.
    pub(super) point: [f64; 3],
    /// The world direction the fingers close along (the grip site's x axis).
    pub(super) yaw: f64,
    /// Lean the approach away from the robot (a fallback near the edge of the reach).
    pub(super) tilt: bool,
    /// Roll of the hand about its closing axis (rad): a lean that keeps the wrist clear of
    /// something overhead (an open drawer) while the fingers still straddle the same point.
    pub(super) lean: f64,
    /// Tilt of the closing axis out of the horizontal (rad, about the site's y axis): one end
    /// of the hand rises over something beside the object.
    pub(super) pitch: f64,
}

/// The widest side the open fingers close across, with 1 mm to spare on each side: the pads of
/// LIBERO's Panda gripper open 7.9 cm apart (finger joints at 0.04 m).
const SPAN: f64 = 0.077;

impl SkillRunner {
    /// The grasps to try on `name`, best first: across its short side when that fits in the
    /// hand, otherwise by its handle (elongated objects) and round its rim; those whose hand
    /// would hit something go last, varied (deeper, rolled, the closing axis tilted) when all
    /// would. At most three, and a leaning copy of the best far from the robot.
    pub(super) fn grasp_candidates(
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
            // Along the long side too, when the open fingers span it: the hand then lies across
            // the other way (over a drawer's sides rather than under the drawer above).
            if 2.0 * half_long < SPAN {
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
        if tracing::enabled!(tracing::Level::DEBUG) {
            for (i, o, g) in &scored {
                tracing::debug!(
                    object = name,
                    candidate = i,
                    overlap = o,
                    point = ?g.point,
                    yaw = g.yaw,
                    "grasp candidate"
                );
                let rot = self.grasp_rot(sim, g);
                for &ob in &obstacles {
                    let d = hand_overlap(sim, &[ob], g.point, &rot);
                    if d > 1e-4 {
                        let b = world_bounds(sim, &[ob]);
                        tracing::debug!(
                            candidate = i,
                            geom = ?sim.model().name(ObjKind::Geom, ob),
                            by = d,
                            min = ?b.min,
                            max = ?b.max,
                            "grasp candidate hits"
                        );
                    }
                }
            }
        }
        let mut out: Vec<Grasp> = scored.into_iter().map(|(_, _, g)| g).collect();
        out.truncate(3);
        // Far from the robot, the best grasp again, leaning outwards, as a last try.
        if let Some(first) = out.first().copied()
            && horizontal_reach(sim, first.point) > 0.6
        {
            out.push(Grasp {
                tilt: true,
                ..first
            });
        }
        tracing::debug!(
            object = name,
            bounds = ?b,
            ?centre,
            half_long,
            half_short,
            grasps = ?out,
            "grasps planned"
        );
        Ok(out)
    }
}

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
