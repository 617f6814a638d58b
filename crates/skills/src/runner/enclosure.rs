//! Regions under a fixed roof (a microwave's cavity, a shelf's compartment), entered
//! sideways: finding one, and the hand pose that sets a held object into it.

use cerebra_env::CompiledTask;
use cerebra_sim::{ObjKind, Sim};

use super::hand::{FINGER_BOX, HAND_BOX, box_overlap};
use super::{SkillRunner, robot_base};
use crate::geometry::{Aabb, collision_geoms, world_bounds};
use crate::math::{Mat3, add, column, mat_mul, scale, unit};

/// A region under a fixed roof (a microwave's cavity, a shelf's compartment): entered sideways.
#[derive(Debug, Clone)]
pub(super) struct Enclosure {
    /// The region's centre.
    pub(super) centre: [f64; 3],
    /// Half extents along the world axes.
    pub(super) ext: [f64; 3],
    /// The top of the floor under the centre.
    pub(super) floor: f64,
    /// The bottom of the roof over the centre.
    pub(super) ceiling: f64,
    /// The roof's and walls' geoms (the region's body's, less those under the floor).
    pub(super) roof: Vec<usize>,
    /// Outward horizontal normal of the open side.
    pub(super) out: [f64; 3],
}

impl SkillRunner {
    /// Bounding boxes of the movable objects other than `name`.
    pub(super) fn other_boxes(&self, task: &CompiledTask, sim: &Sim, name: &str) -> Vec<Aabb> {
        task.scene
            .movables()
            .filter(|m| m.name != name)
            .map(|m| world_bounds(sim, &collision_geoms(sim, m)))
            .filter(|b| !b.is_empty())
            .collect()
    }
}

/// Where the hand goes to set an object (its box `local` and origin `origin` in the hand
/// frame, the hand now at `r0`) into enclosure `e`: `(rotation, grip point, deepest reach of
/// the object along the inward normal from the grip)`. Tried in order: the hand as it is, then
/// turned about world z so that its fingers close across the normal and tilted about that
/// closing axis towards the opening by up to 90° (the object tilting with it); each set with
/// the object's centre at, in front of or behind the region's centre. It fits when the object
/// clears the roof, the hand and fingers keep out of the roof's box and the object's origin
/// lands inside the region.
pub(super) fn insert_pose(
    sim: &Sim,
    e: &Enclosure,
    local: &Aabb,
    origin: [f64; 3],
    r0: &Mat3,
    others: &[Aabb],
) -> Option<(Mat3, [f64; 3], f64)> {
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let pick = |bit: usize, k: usize| {
                if i & bit == 0 {
                    local.min[k]
                } else {
                    local.max[k]
                }
            };
            [pick(1, 0), pick(2, 1), pick(4, 2)]
        })
        .collect();
    let n = scale(e.out, -1.0);
    let roof: Vec<Aabb> = e.roof.iter().map(|&g| world_bounds(sim, &[g])).collect();
    let inside = |q: [f64; 3]| (0..2).all(|i| (q[i] - e.centre[i]).abs() < e.ext[i] - 0.01);
    let side = unit(crate::math::cross([0.0, 0.0, 1.0], e.out));
    // The forearm trails the hand out of the opening: nothing may stand in that corridor
    // (35 cm long, 10 cm wide) at the hand's height.
    let corridor_clear = |at: [f64; 3]| {
        others.iter().all(|b| {
            if b.max[2] < at[2] - 0.06 || b.min[2] > at[2] + 0.06 {
                return true;
            }
            (0..=14).all(|k| {
                let q = add(at, scale(e.out, 0.05 + 0.3 * k as f64 / 14.0));
                !b.covers_xy(q[0], q[1], 0.05)
            })
        })
    };
    let pose_for = |r: &Mat3, depth: f64, lateral: f64| {
        let world: Vec<[f64; 3]> = corners
            .iter()
            .map(|c| crate::math::mat_vec(r, *c))
            .collect();
        let lo = world.iter().map(|w| w[2]).fold(f64::INFINITY, f64::min);
        let hi = world.iter().map(|w| w[2]).fold(f64::NEG_INFINITY, f64::max);
        let mid = crate::math::mat_vec(r, local.center());
        let deep = world
            .iter()
            .map(|w| crate::math::dot(*w, n))
            .fold(f64::NEG_INFINITY, f64::max);
        let c = add(add(e.centre, scale(n, depth)), scale(side, lateral));
        let at = [c[0] - mid[0], c[1] - mid[1], e.floor + 0.012 - lo];
        let f1 = at[2] + hi < e.ceiling - 0.004;
        let ov = box_overlap(&roof, at, r, HAND_BOX) + box_overlap(&roof, at, r, FINGER_BOX);
        let f3 = inside(add(at, crate::math::mat_vec(r, origin)));
        tracing::trace!(
            approach_z = column(r, 2)[2],
            depth,
            height = hi - lo,
            room = e.ceiling - e.floor,
            overlap = ov,
            origin_inside = f3,
            "enclosure pose tried"
        );
        let fits = f1 && ov == 0.0 && f3 && corridor_clear(at);
        (at, deep, fits, e.ceiling - e.floor - (hi - lo))
    };
    // The closing axis nearer the hand's now first: the smaller turn.
    let mut x1 = unit(crate::math::cross([0.0, 0.0, 1.0], n));
    if crate::math::dot(x1, column(r0, 0)) < 0.0 {
        x1 = scale(x1, -1.0);
    }
    let mut cands: Vec<Mat3> = vec![*r0];
    for sign in [1.0, -1.0] {
        let x = scale(x1, sign);
        let down_rot =
            crate::math::from_columns(x, crate::math::cross([0.0, 0.0, -1.0], x), [0.0, 0.0, -1.0]);
        for k in 0..=6 {
            let a = k as f64 * std::f64::consts::FRAC_PI_2 / 6.0;
            for s in [1.0, -1.0] {
                let r = mat_mul(&crate::math::rot_axis(x, s * a), &down_rot);
                if crate::math::dot(column(&r, 2), n) >= -1e-9 {
                    cands.push(r);
                }
            }
        }
    }
    let reach = (0..3).map(|i| (e.out[i] * e.ext[i]).abs()).sum::<f64>();
    // The first that leaves 2 cm under the roof, else the one that leaves most.
    let mut best: Option<(Mat3, [f64; 3], f64, f64)> = None;
    let width = (0..3).map(|i| (side[i] * e.ext[i]).abs()).sum::<f64>();
    let laterals = [0.0, 0.3, -0.3, 0.6, -0.6].map(|f| f * width);
    for (r, depth, lateral) in laterals.iter().flat_map(|&l| {
        cands
            .iter()
            .flat_map(move |r| [-0.3, 0.0, -0.6, 0.3, -0.8, -1.0].map(|d| (*r, d, l)))
    }) {
        {
            let (at, deep, fits, room) = pose_for(&r, depth * reach, lateral);
            if !fits {
                continue;
            }
            if room >= 0.02 {
                return Some((r, at, deep));
            }
            if best.is_none_or(|b| room > b.3) {
                best = Some((r, at, deep, room));
            }
        }
    }
    best.map(|(r, at, deep, _)| (r, at, deep))
}

/// The least height (m) between an enclosure's floor and its roof.
const MIN_OPENING: f64 = 0.03;

/// The enclosure of region `target` when a fixed roof of its own body covers it: the floor
/// and roof over its centre, and the open side facing the robot most.
pub(super) fn enclosure(task: &CompiledTask, sim: &Sim, target: &str) -> Option<Enclosure> {
    let m = sim.model();
    let site = m.id(ObjKind::Site, target)?;
    let body = m.site_body(site)?;
    let owner = task
        .scene
        .objects
        .iter()
        .find(|o| o.sites.iter().any(|s| s.name == target))?;
    let geoms: Vec<usize> = collision_geoms(sim, owner)
        .into_iter()
        .filter(|&g| m.geom_body(g) == Some(body))
        .collect();
    let c = sim.site_xpos(site)?;
    let h = m.site_size(site)?;
    let r = sim.site_xmat(site)?;
    let ext: [f64; 3] =
        std::array::from_fn(|row| (0..3).map(|i| (r[3 * row + i] * h[i]).abs()).sum::<f64>());
    let mut floor = f64::NEG_INFINITY;
    let mut over = Vec::new();
    for &g in &geoms {
        let b = world_bounds(sim, &[g]);
        if b.is_empty() || !b.covers_xy(c[0], c[1], 0.0) {
            continue;
        }
        if b.max[2] <= c[2] + 0.02 {
            floor = floor.max(b.max[2]);
        } else if b.min[2] >= c[2] - 0.02 {
            // A roof spans the region's footprint (a basket's handle arching over does not).
            let spans = (0..2)
                .all(|i| b.max[i].min(c[i] + ext[i]) - b.min[i].max(c[i] - ext[i]) > 1.2 * ext[i]);
            if spans {
                over.push((g, b.min[2]));
            }
        }
    }
    if !floor.is_finite() {
        floor = c[2] - ext[2];
    }
    // A roof leaves room for something under it: a plate lying on the floor (a stove's burner
    // over its body) is the surface to set things on, not a roof.
    over.retain(|&(_, z)| z >= floor + MIN_OPENING);
    let ceiling = over.iter().map(|&(_, z)| z).fold(f64::INFINITY, f64::min);
    if !ceiling.is_finite() || ceiling - c[2] > 0.35 {
        return None;
    }
    let mut roof: Vec<usize> = over.into_iter().map(|(g, _)| g).collect();
    // The hand keeps out of the walls round the opening too.
    for &g in &geoms {
        let b = world_bounds(sim, &[g]);
        tracing::trace!(
            geom = ?m.name(ObjKind::Geom, g),
            min = ?b.min.map(|x| (x * 1000.0).round() / 1000.0),
            max = ?b.max.map(|x| (x * 1000.0).round() / 1000.0),
            "enclosure geom"
        );
        if !b.is_empty() && b.max[2] > floor + 0.002 && !roof.contains(&g) {
            roof.push(g);
        }
    }
    let mid = 0.5 * (floor + ceiling);
    let base = robot_base(sim);
    let to_robot = unit([base[0] - c[0], base[1] - c[1], 0.0]);
    let boxes: Vec<Aabb> = geoms.iter().map(|&g| world_bounds(sim, &[g])).collect();
    let blocked = |u: [f64; 3]| {
        let reach = (0..3).map(|i| (u[i] * ext[i]).abs()).sum::<f64>();
        (0..=8).any(|k| {
            let t = 0.5 * reach + (0.5 * reach + 0.06) * k as f64 / 8.0;
            let q = [c[0] + u[0] * t, c[1] + u[1] * t, mid];
            boxes
                .iter()
                .any(|b| (0..3).all(|i| q[i] > b.min[i] && q[i] < b.max[i]))
        })
    };
    let out = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
    ]
    .into_iter()
    .filter(|u| !blocked(*u))
    .max_by(|a, b| crate::math::dot(*a, to_robot).total_cmp(&crate::math::dot(*b, to_robot)))?;
    Some(Enclosure {
        centre: c,
        ext,
        floor,
        ceiling,
        roof,
        out,
    })
}
