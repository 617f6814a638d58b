//! LIBERO's reset-time placement: the draws `reset()` makes from NumPy's global generator
//! after `np.random.seed(s)`, in LIBERO's order, with its rotation conventions and quirks.
//!
//! Order: 7 `randn` (robot initialisation noise, magnitude 0 but drawn), the Open/Close/
//! TurnOn/TurnOff property samplers (LIBERO keeps one copy per model load: a fresh environment
//! that has been reset once holds two), then the workspace samplers in `(:init)` order.
//! Fixtures get proper wxyz yaw quaternions; movable objects get LIBERO's xyzw arrays,
//! which LIBERO writes unchanged into the wxyz free-joint slots (replicated here).

use cerebra_assets::{Articulation, Axis, AxisRotation, ClassInfo, Rotation};
use cerebra_geom::{mat_vec, quat_mul_xyzw, quat_wxyz_to_mat, quat_xyzw_about};

use crate::compose::ObjectInfo;
use crate::rng::RandomState;
use crate::{ComposedScene, ProblemClass, SceneError};

/// A sampled pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// World position (for fixtures: `body_pos` relative to the world body).
    pub pos: [f64; 3],
    /// Quaternion as written into MuJoCo (wxyz slot order).
    pub quat: [f64; 4],
}

/// LIBERO's per-class rotation (`self.rotation`, `self.rotation_axis`), from the class table of
/// `cerebra-assets`; a category without one (a workspace, an unknown class) gets none (x, 0).
pub fn rotation_of(category: &str) -> Rotation {
    ClassInfo::of(category)
        .and_then(|c| c.rotation())
        .unwrap_or(Rotation::Single {
            rotation: AxisRotation {
                axis: Axis::X,
                range: [0.0, 0.0],
            },
        })
}

fn xyzw_axis(axis: Axis, a: f64) -> [f64; 4] {
    let index = match axis {
        Axis::X => 0,
        Axis::Y => 1,
        Axis::Z => 2,
    };
    quat_xyzw_about(index, a)
}

fn uniform_range(rng: &mut RandomState, lo: f64, hi: f64) -> f64 {
    // np.random.uniform(high=max, low=min)
    rng.uniform(lo.min(hi), lo.max(hi))
}

fn sample_object_quat(rng: &mut RandomState, rot: &Rotation) -> [f64; 4] {
    match rot {
        Rotation::Single { rotation } => {
            let a = uniform_range(rng, rotation.range[0], rotation.range[1]);
            xyzw_axis(rotation.axis, a)
        }
        Rotation::Composed { steps } => {
            let mut q = [0.0, 0.0, 0.0, 1.0];
            for step in steps {
                let a = uniform_range(rng, step.range[0], step.range[1]);
                q = quat_mul_xyzw(xyzw_axis(step.axis, a), q);
            }
            q
        }
    }
}

/// The joint range LIBERO's property samplers draw from for `(open|close|turnon|turnoff)`: the
/// `*_init` ranges of the class table's articulation model.
fn property_range(category: &str, state: &str) -> Option<(f64, f64)> {
    let r = match (ClassInfo::of(category)?.articulation()?, state) {
        (Articulation::OpenClose { open_init, .. }, "open") => open_init,
        (Articulation::OpenClose { close_init, .. }, "close") => close_init,
        (Articulation::OnOff { on_init, .. }, "turnon") => on_init,
        (Articulation::OnOff { off_init, .. }, "turnoff") => off_init,
        _ => return None,
    };
    Some((r[0], r[1]))
}

/// `site_pos(site, joint values)`: a site's world position at the start of the reset.
pub type SitePosFn<'a> = dyn FnMut(&str, &[(String, f64)]) -> Option<[f64; 3]> + 'a;

/// Poses of everything the samplers place, by instance name, in placement order, and the
/// joint values the Open/Close/TurnOn/TurnOff samplers wrote.
#[derive(Debug, Clone, Default)]
pub struct ResetDraws {
    /// `(instance, pose, is_fixture)`.
    pub placed: Vec<(String, Placement, bool)>,
    /// `(joint name, value)`, in the order written (later writes win).
    pub joints: Vec<(String, f64)>,
}

impl ResetDraws {
    /// The pose of one instance.
    pub fn get(&self, name: &str) -> Option<&Placement> {
        self.placed
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, p, _)| p)
    }
}

/// Replays LIBERO's `reset()` draws after `np.random.seed(seed)` on an environment whose
/// model has been loaded `loads` times (2 for a fresh environment after its first reset).
///
/// `site_pos(site, joints)` must return the world position of a site with every fixture at the
/// origin, objects at their model defaults and the given joint values (LIBERO reads
/// `site_xpos` after `mj_step1` at that point of the reset); it is called only for tasks that
/// place objects on sites of other objects.
pub fn reset_draws(
    scene: &ComposedScene,
    seed: u32,
    loads: usize,
    site_pos: &mut SitePosFn<'_>,
) -> Result<ResetDraws, SceneError> {
    let mut rng = RandomState::new(seed);
    for _ in 0..7 {
        rng.randn();
    }
    let spec = &scene.spec;
    // Property samplers, one copy per model load, each in (:init) order.
    let mut props = Vec::new();
    for atom in &spec.init {
        let pred = atom.first().map(String::as_str).unwrap_or("");
        if matches!(pred, "open" | "close" | "turnon" | "turnoff") {
            let Some(target) = atom.get(1) else { continue };
            // The atom names an object, or a region of a fixture.
            let owner = scene
                .objects
                .iter()
                .find(|o| &o.name == target || o.sites.iter().any(|s| &s.name == target));
            if let Some(o) = owner
                && let Some(r) = property_range(&o.category, pred)
            {
                let joints = if &o.name == target {
                    o.joints.clone()
                } else {
                    o.sites
                        .iter()
                        .find(|s| &s.name == target)
                        .map(|s| s.joints.clone())
                        .unwrap_or_default()
                };
                props.push((r, joints));
            }
        }
    }
    let mut joint_values = Vec::new();
    for _ in 0..loads {
        for ((lo, hi), joints) in &props {
            let v = uniform_range(&mut rng, *lo, *hi);
            for j in joints {
                joint_values.push((j.clone(), v));
            }
        }
    }
    let class = scene.class;
    let ws_offset = class.workspace_offset();
    let boundary = matches!(
        class,
        ProblemClass::Tabletop | ProblemClass::Floor | ProblemClass::CoffeeTable
    );
    let mut out = ResetDraws {
        placed: Vec::new(),
        joints: joint_values,
    };
    // (pos, radius, top_z) of placed things, for the validity test.
    let mut placed: Vec<([f64; 3], f64, f64)> = Vec::new();
    for atom in &spec.init {
        if atom.len() != 3 || atom[0] != "on" {
            continue;
        }
        let (obj_name, region_key) = (&atom[1], &atom[2]);
        let Some(region) = spec.region(region_key) else {
            continue;
        };
        if scene.object(&region.target).is_some() {
            continue; // placed later, on a site of an object or fixture
        }
        let Some(obj) = scene.object(obj_name) else {
            continue;
        };
        let Some(rect) = region.ranges.first().copied() else {
            continue;
        };
        let r = obj.horizontal_radius;
        let b = obj.bottom_offset[2];
        if !obj.movable {
            let yaw = region.yaw_rotation.last().copied().unwrap_or([0.0, 0.0]);
            let x = rng.uniform(rect[0], rect[2]) + ws_offset[0];
            let y = rng.uniform(rect[1], rect[3]) + ws_offset[1];
            let z = class.z_offset() + ws_offset[2] - b;
            let a = uniform_range(&mut rng, yaw[0], yaw[1]);
            let quat = [(a / 2.0).cos(), 0.0, 0.0, (a / 2.0).sin()];
            record(&mut placed, &mut out, obj, [x, y, z], quat, true);
            continue;
        }
        let (bx, by) = if boundary { (r, r) } else { (0.0, 0.0) };
        place_by_rejection(
            &mut rng,
            obj,
            [rect[0] + bx, rect[2] - bx],
            [rect[1] + by, rect[3] - by],
            [[ws_offset[0], 0.0], [ws_offset[1], 0.0]],
            class.object_z_offset(scene.flavor) + ws_offset[2] - b,
            &mut placed,
            &mut out,
        )?;
    }
    // Objects on sites of objects or fixtures (`SiteRegionRandomSampler`), in (:init) order,
    // then objects in such sites (`InSiteRegionRandomSampler`: the site centre, no top offset).
    let site_atoms: Vec<&Vec<String>> = spec
        .init
        .iter()
        .filter(|a| a.len() == 3 && a[0] == "on")
        .chain(spec.init.iter().filter(|a| a.len() == 3 && a[0] == "in"))
        .collect();
    for atom in site_atoms {
        let inside = atom[0] == "in";
        let (obj_name, region_key) = (&atom[1], &atom[2]);
        let Some(region) = spec.region(region_key) else {
            continue;
        };
        let Some(reference) = scene.object(&region.target) else {
            continue;
        };
        let Some(obj) = scene.object(obj_name) else {
            continue;
        };
        let Some(ref_place) = out.get(&reference.name).copied() else {
            return Err(SceneError::Placement(obj.name.clone()));
        };
        let size = reference
            .sites
            .iter()
            .find(|s| &s.name == region_key)
            .map(|s| s.size.clone())
            .ok_or_else(|| SceneError::UnresolvedRegion(region_key.clone()))?;
        let (hx, hy) = (
            size.first().copied().unwrap_or(0.0),
            size.get(1).copied().unwrap_or(0.0),
        );
        let sp = site_pos(region_key, &out.joints)
            .ok_or_else(|| SceneError::UnresolvedRegion(region_key.clone()))?;
        let r3 = quat_wxyz_to_mat(ref_place.quat);
        let off = mat_vec(&r3, sp);
        let top = if inside { 0.0 } else { reference.top_offset[2] };
        let base = [ref_place.pos[0], ref_place.pos[1], ref_place.pos[2] + top];
        let r = obj.horizontal_radius;
        let (hx, hy, rb) = if inside { (0.0, 0.0, 0.0) } else { (hx, hy, r) };
        let b = obj.bottom_offset[2];
        place_by_rejection(
            &mut rng,
            obj,
            [-hx / 2.0 + rb, hx / 2.0 - rb],
            [-hy / 2.0 + rb, hy / 2.0 - rb],
            [[base[0], off[0]], [base[1], off[1]]],
            0.0 + base[2] + off[2] - b,
            &mut placed,
            &mut out,
        )?;
    }
    // Objects stacked on objects (`ObjectBasedSampler`): at the reference's xy, on its top.
    for atom in &spec.init {
        if atom.len() != 3 || atom[0] != "on" || !spec.is_object(&atom[2]) {
            continue;
        }
        let (Some(obj), Some(reference)) = (scene.object(&atom[1]), scene.object(&atom[2])) else {
            continue;
        };
        let Some(ref_place) = out.get(&reference.name).copied() else {
            return Err(SceneError::Placement(obj.name.clone()));
        };
        let x = rng.uniform(0.0, 0.0) + ref_place.pos[0];
        let y = rng.uniform(0.0, 0.0) + ref_place.pos[1];
        // ObjectBasedSampler's z_offset is 0.01.
        let z = 0.01 + (ref_place.pos[2] + reference.top_offset[2]) - obj.bottom_offset[2];
        let quat = sample_object_quat(&mut rng, &rotation_of(&obj.category));
        record(&mut placed, &mut out, obj, [x, y, z], quat, false);
    }
    Ok(out)
}

/// LIBERO's rejection loop for movable objects: up to 5000 draws of `x = uniform(x_range) + offsets[0][0] +
/// offsets[0][1]` (and likewise y, added left to right as LIBERO does) at height `z`; the first draw whose
/// footprint clears everything already placed is kept, then its orientation is drawn.
#[allow(clippy::too_many_arguments)]
fn place_by_rejection(
    rng: &mut RandomState,
    obj: &ObjectInfo,
    x_range: [f64; 2],
    y_range: [f64; 2],
    offsets: [[f64; 2]; 2],
    z: f64,
    placed: &mut Vec<([f64; 3], f64, f64)>,
    out: &mut ResetDraws,
) -> Result<(), SceneError> {
    let (r, b) = (obj.horizontal_radius, obj.bottom_offset[2]);
    let rot = rotation_of(&obj.category);
    for _ in 0..5000 {
        let x = rng.uniform(x_range[0], x_range[1]) + offsets[0][0] + offsets[0][1];
        let y = rng.uniform(y_range[0], y_range[1]) + offsets[1][0] + offsets[1][1];
        let valid = placed.iter().all(|(p, ro, top)| {
            let d = ((x - p[0]).powi(2) + (y - p[1]).powi(2)).sqrt();
            !(d <= ro + r && z - p[2] <= top - b)
        });
        if valid {
            let quat = sample_object_quat(rng, &rot);
            record(placed, out, obj, [x, y, z], quat, false);
            return Ok(());
        }
    }
    Err(SceneError::Placement(obj.name.clone()))
}

/// Records a placement: in the validity list (`pos`, horizontal radius, top offset) that later draws
/// must clear, and in the reset draws (`fixture` marks a fixture body pose rather than a free joint).
fn record(
    placed: &mut Vec<([f64; 3], f64, f64)>,
    out: &mut ResetDraws,
    obj: &ObjectInfo,
    pos: [f64; 3],
    quat: [f64; 4],
    fixture: bool,
) {
    placed.push((pos, obj.horizontal_radius, obj.top_offset[2]));
    out.placed
        .push((obj.name.clone(), Placement { pos, quat }, fixture));
}
