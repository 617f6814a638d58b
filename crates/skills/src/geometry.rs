//! What the skills read from the simulator: object bounds, surfaces, grippers, joints.

use cerebra_env::CompiledTask;
use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, Sim};

use crate::math::{Mat3, column, mat_t_vec, mat_vec, norm, sub};

/// An axis-aligned box `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The box that holds nothing (grows from any first point).
    pub const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// Grows the box to hold `p`.
    pub fn grow(&mut self, p: [f64; 3]) {
        for (i, v) in p.into_iter().enumerate() {
            self.min[i] = self.min[i].min(v);
            self.max[i] = self.max[i].max(v);
        }
    }

    /// Centre.
    pub fn center(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| 0.5 * (self.min[i] + self.max[i]))
    }

    /// Half sizes.
    pub fn half(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| 0.5 * (self.max[i] - self.min[i]))
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min[0] > self.max[0]
    }

    /// True when the xy footprint, grown by `margin`, contains `(x, y)`.
    pub fn covers_xy(&self, x: f64, y: f64, margin: f64) -> bool {
        x >= self.min[0] - margin
            && x <= self.max[0] + margin
            && y >= self.min[1] - margin
            && y <= self.max[1] + margin
    }
}

/// Collision geoms of an instance (every geom of its body tree that collides).
pub fn collision_geoms(sim: &Sim, obj: &ObjectInfo) -> Vec<usize> {
    let named: Vec<usize> = obj
        .contact_geoms
        .iter()
        .filter_map(|g| sim.model().id(ObjKind::Geom, g))
        .collect();
    if !named.is_empty() {
        return named;
    }
    let Some(root) = cerebra_env::body_of(sim, &obj.name) else {
        return Vec::new();
    };
    geoms_below(sim, root)
}

/// Colliding geoms of `root` and its descendants.
pub fn geoms_below(sim: &Sim, root: usize) -> Vec<usize> {
    let m = sim.model();
    let below = |mut b: usize| loop {
        if b == root {
            return true;
        }
        match m.body_parent(b) {
            Some(p) if p != b => b = p,
            _ => return false,
        }
    };
    (0..m.ngeom())
        .filter(|&g| {
            m.geom_collision(g)
                .is_some_and(|(ct, ca, _)| ct != 0 || ca != 0)
                && m.geom_body(g).is_some_and(below)
        })
        .collect()
}

/// Corners of a geom's bounding box in world coordinates.
fn corners(sim: &Sim, g: usize) -> Vec<[f64; 3]> {
    let (Some((c, h)), Some(p), Some(r)) =
        (sim.model().geom_aabb(g), sim.geom_xpos(g), sim.geom_xmat(g))
    else {
        return Vec::new();
    };
    let mut out = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let l = [c[0] + sx * h[0], c[1] + sy * h[1], c[2] + sz * h[2]];
                let w = mat_vec(&r, l);
                out.push([p[0] + w[0], p[1] + w[1], p[2] + w[2]]);
            }
        }
    }
    out
}

/// The lowest corner of the geoms' bounding boxes, in world coordinates.
pub fn lowest_point(sim: &Sim, geoms: &[usize]) -> Option<[f64; 3]> {
    geoms
        .iter()
        .flat_map(|&g| corners(sim, g))
        .min_by(|a, b| a[2].total_cmp(&b[2]))
}

/// World bounding box of geoms.
pub fn world_bounds(sim: &Sim, geoms: &[usize]) -> Aabb {
    let mut b = Aabb::EMPTY;
    for &g in geoms {
        for p in corners(sim, g) {
            b.grow(p);
        }
    }
    b
}

/// Bounding box of geoms in a frame `(origin, rotation)`.
pub fn frame_bounds(sim: &Sim, geoms: &[usize], origin: [f64; 3], rot: &Mat3) -> Aabb {
    let mut b = Aabb::EMPTY;
    for &g in geoms {
        for p in corners(sim, g) {
            b.grow(mat_t_vec(rot, sub(p, origin)));
        }
    }
    b
}

/// The highest top among `geoms` whose footprint (grown by `margin`) covers `(x, y)`.
pub fn surface_at(sim: &Sim, geoms: &[usize], x: f64, y: f64, margin: f64) -> Option<f64> {
    geoms
        .iter()
        .map(|&g| world_bounds(sim, &[g]))
        .filter(|b| !b.is_empty() && b.covers_xy(x, y, margin))
        .map(|b| b.max[2])
        .max_by(f64::total_cmp)
}

/// The long horizontal axis of an object and its half extents `(dir, half_long, half_short,
/// centre)`, from its geoms in its own body frame.
pub fn planar_shape(sim: &Sim, obj: &ObjectInfo) -> Option<([f64; 3], f64, f64, [f64; 3])> {
    let body = cerebra_env::body_of(sim, &obj.name)?;
    let origin = sim.xpos(body)?;
    let rot = sim.xmat(body)?;
    let geoms = collision_geoms(sim, obj);
    let local = frame_bounds(sim, &geoms, origin, &rot);
    if local.is_empty() {
        return None;
    }
    let centre_local = local.center();
    let centre = {
        let w = mat_vec(&rot, centre_local);
        [origin[0] + w[0], origin[1] + w[1], origin[2] + w[2]]
    };
    let half = local.half();
    // The body axes closest to horizontal carry the footprint.
    let mut axes: Vec<(usize, f64)> = (0..3).map(|i| (i, column(&rot, i)[2].abs())).collect();
    axes.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (a, b) = (axes[0].0, axes[1].0);
    let (long, short) = if half[a] >= half[b] { (a, b) } else { (b, a) };
    let mut dir = column(&rot, long);
    dir[2] = 0.0;
    let n = norm(dir).max(1e-9);
    Some((
        [dir[0] / n, dir[1] / n, 0.0],
        half[long],
        half[short],
        centre,
    ))
}

/// The robot's gripper: geoms and finger joints.
#[derive(Debug, Clone)]
pub struct Gripper {
    /// Colliding geoms of the gripper.
    pub geoms: Vec<usize>,
    /// The grip site.
    pub site: usize,
}

impl Gripper {
    /// Resolves the gripper of `sim`'s Panda.
    pub fn resolve(sim: &Sim) -> Option<Gripper> {
        let m = sim.model();
        let site = m.id(ObjKind::Site, "gripper0_grip_site")?;
        let geoms = (0..m.ngeom())
            .filter(|&g| {
                m.geom_body(g)
                    .and_then(|b| m.name(ObjKind::Body, b))
                    .is_some_and(|n| n.starts_with("gripper0_"))
                    && m.geom_collision(g)
                        .is_some_and(|(ct, ca, _)| ct != 0 || ca != 0)
            })
            .collect();
        Some(Gripper { geoms, site })
    }

    /// Distance between the fingers (0 closed, ≈ 0.08 open).
    pub fn opening(&self, sim: &Sim) -> f64 {
        sim.qpos()[7] - sim.qpos()[8]
    }

    /// True when a gripper geom touches one of `geoms`.
    pub fn touches(&self, sim: &Sim, geoms: &[usize]) -> bool {
        sim.contacts().iter().any(|c| {
            (self.geoms.contains(&c.geom1) && geoms.contains(&c.geom2))
                || (self.geoms.contains(&c.geom2) && geoms.contains(&c.geom1))
        })
    }

    /// Grip-site position and rotation.
    pub fn pose(&self, sim: &Sim) -> ([f64; 3], Mat3) {
        (
            sim.site_xpos(self.site).unwrap_or_default(),
            sim.site_xmat(self.site).unwrap_or_default(),
        )
    }
}

/// The value of a joint.
pub fn joint_q(sim: &Sim, joint: usize) -> Option<f64> {
    sim.model()
        .jnt_qposadr(joint)
        .and_then(|a| sim.qpos().get(a).copied())
}

/// A joint by prefixed name.
pub fn joint(sim: &Sim, name: &str) -> Option<usize> {
    sim.model().id(ObjKind::Joint, name)
}

/// Every colliding geom of every instance except `skip`.
pub fn obstacle_geoms(task: &CompiledTask, sim: &Sim, skip: &[&str]) -> Vec<usize> {
    task.scene
        .objects
        .iter()
        .filter(|o| !skip.contains(&o.name.as_str()))
        .flat_map(|o| collision_geoms(sim, o))
        .collect()
}

/// A box site (a region) in the world: centre, rotation (row-major, its axes the columns) and
/// half sizes along its own axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteBox {
    /// Centre.
    pub pos: [f64; 3],
    /// Rotation.
    pub xmat: [f64; 9],
    /// Half sizes.
    pub half: [f64; 3],
}

impl SiteBox {
    /// The box of site `site`; `None` when it is unknown.
    pub fn of(sim: &Sim, site: usize) -> Option<SiteBox> {
        Some(SiteBox {
            pos: sim.site_xpos(site)?,
            xmat: sim.site_xmat(site)?,
            half: sim.model().site_size(site)?,
        })
    }

    /// The box of the site named `name`.
    pub fn named(sim: &Sim, name: &str) -> Option<SiteBox> {
        SiteBox::of(sim, sim.model().id(ObjKind::Site, name)?)
    }

    /// Half the box's extent along world axis `axis` (0 x, 1 y, 2 z; it may be rotated).
    pub fn extent(&self, axis: usize) -> f64 {
        (0..3)
            .map(|j| (self.xmat[3 * axis + j] * self.half[j]).abs())
            .sum()
    }

    /// The box's two own axes nearest the horizontal (its floor plane), in axis order: `(0, 1)`
    /// for an upright box, `(1, 2)` for a drawer's region, whose x axis points down.
    pub fn plane(&self) -> (usize, usize) {
        let up = (0..3)
            .max_by(|&a, &b| self.xmat[6 + a].abs().total_cmp(&self.xmat[6 + b].abs()))
            .unwrap_or(2);
        match up {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        }
    }

    /// `p` in the box's own frame, from its centre.
    pub fn local(&self, p: [f64; 3]) -> [f64; 3] {
        mat_t_vec(&self.xmat, sub(p, self.pos))
    }

    /// Whether `p` lies inside the box (its faces included).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let d = self.local(p);
        (0..3).all(|j| d[j].abs() <= self.half[j])
    }
}

/// Sets `obj` on the floor of the box region site `region` (a drawer's `*_region`), keeping
/// its sampled xy: LIBERO's sampler drops an object from its `bottom_site` offset above the site,
/// which for some objects (the chocolate pudding's −0.06) lies above the drawer's ceiling, so the
/// object comes to rest on the cabinet, in view. Runs `mj_forward`; false when a name is unknown.
pub fn seat_in_region(sim: &mut Sim, obj: &ObjectInfo, region: &str) -> bool {
    let m = sim.model();
    let (Some(bx), Some(joint)) = (
        SiteBox::named(sim, region),
        m.id(ObjKind::Joint, &format!("{}_joint0", obj.name)),
    ) else {
        return false;
    };
    let (Some(adr), Some(dof)) = (m.jnt_qposadr(joint), m.jnt_dofadr(joint)) else {
        return false;
    };
    let floor = bx.pos[2] - bx.extent(2);
    let b = world_bounds(sim, &collision_geoms(sim, obj));
    if b.is_empty() {
        return false;
    }
    sim.qpos_mut()[adr + 2] += floor + 0.002 - b.min[2];
    for v in &mut sim.qvel_mut()[dof..dof + 6] {
        *v = 0.0;
    }
    sim.forward();
    true
}

/// Whether `obj`'s body lies inside the box region site `region`, without the margins
/// RoboCerebra's fork adds to its `In` (5 cm above a region, which counts an object resting on a
/// cabinet as inside its top drawer). `None` when a name is unknown.
pub fn strictly_in_region(sim: &Sim, obj: &ObjectInfo, region: &str) -> Option<bool> {
    let bx = SiteBox::named(sim, region)?;
    Some(bx.contains(sim.xpos(cerebra_env::body_of(sim, &obj.name)?)?))
}
