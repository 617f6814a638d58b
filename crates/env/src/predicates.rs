//! LIBERO's physical predicates, evaluated from MuJoCo contacts, poses and joint positions.

use cerebra_assets::{Articulation, ClassInfo, JointTest};
use cerebra_geom::mat_vec;
use cerebra_scene::{ComposedScene, ObjectInfo, containment_margins};
use cerebra_sim::{ObjKind, Sim};

use crate::{EnvError, body_of};

enum Thing<'a> {
    Object(&'a ObjectInfo),
    /// A site of an object or fixture (with its owner), or a workspace zone (no owner).
    Site(usize, Option<&'a ObjectInfo>, Vec<String>),
}

fn resolve<'a>(scene: &'a ComposedScene, sim: &Sim, name: &str) -> Result<Thing<'a>, EnvError> {
    if let Some(o) = scene.object(name) {
        return Ok(Thing::Object(o));
    }
    let id = sim
        .model()
        .id(ObjKind::Site, name)
        .ok_or_else(|| EnvError::Atom(name.to_string()))?;
    for o in &scene.objects {
        if let Some(s) = o.sites.iter().find(|s| s.name == name) {
            return Ok(Thing::Site(id, Some(o), s.joints.clone()));
        }
    }
    Ok(Thing::Site(id, None, Vec::new()))
}

fn pos_of(sim: &Sim, o: &ObjectInfo) -> [f64; 3] {
    body_of(sim, &o.name)
        .and_then(|b| sim.xpos(b))
        .unwrap_or_default()
}

fn geom_ids(sim: &Sim, o: &ObjectInfo) -> Vec<usize> {
    o.contact_geoms
        .iter()
        .filter_map(|g| sim.model().id(ObjKind::Geom, g))
        .collect()
}

/// robosuite `check_contact`: any reported contact between a collision geom of each.
fn contact(sim: &Sim, a: &ObjectInfo, b: &ObjectInfo) -> bool {
    let ga = geom_ids(sim, a);
    let gb = geom_ids(sim, b);
    sim.contacts().iter().any(|c| {
        (ga.contains(&c.geom1) && gb.contains(&c.geom2))
            || (ga.contains(&c.geom2) && gb.contains(&c.geom1))
    })
}

fn under(sim: &Sim, site: usize, p: [f64; 3]) -> bool {
    let ps = sim.site_xpos(site).unwrap_or_default();
    let r = sim.site_xmat(site).unwrap_or_default();
    let h = sim.model().site_size(site).unwrap_or_default();
    let d = mat_vec(&r, [p[0] - ps[0], p[1] - ps[1], p[2] - ps[2]]);
    h[2] - 0.005 < d[2] && d[2] < h[2] + 0.10 && d[0].abs() < h[0] && d[1].abs() < h[1]
}

/// `in_box` of a site: `|R·size|` around the site, widened in z by `(above, below)`
/// ([`containment_margins`]), strict on both sides.
/// Whether `p` lies strictly inside site `site`'s box (`pos ± |R·size|`), its top raised by
/// `above` and its bottom lowered by `below` (see `cerebra_scene::containment_margins`).
pub fn in_box(sim: &Sim, site: usize, p: [f64; 3], (above, below): (f64, f64)) -> bool {
    let ps = sim.site_xpos(site).unwrap_or_default();
    let r = sim.site_xmat(site).unwrap_or_default();
    let h = sim.model().site_size(site).unwrap_or_default();
    let e = mat_vec(&r, h).map(f64::abs);
    let mut lb = [ps[0] - e[0], ps[1] - e[1], ps[2] - e[2]];
    lb[2] -= below;
    let mut ub = [ps[0] + e[0], ps[1] + e[1], ps[2] + e[2]];
    ub[2] += above;
    (0..3).all(|i| p[i] > lb[i] && p[i] < ub[i])
}

/// The per-joint test of `kind` (`open`, `close`, `turnon`, `turnoff`) for a category: LIBERO's
/// thresholds from the class table of `cerebra-assets`; `None` where the class has no such test.
fn joint_test(category: &str, kind: &str) -> Option<JointTest> {
    match (ClassInfo::of(category)?.articulation()?, kind) {
        (Articulation::OpenClose { open, .. }, "open") => Some(open),
        (Articulation::OpenClose { close, .. }, "close") => Some(close),
        (Articulation::OnOff { on, .. }, "turnon") => Some(on),
        (Articulation::OnOff { off, .. }, "turnoff") => Some(off),
        _ => None,
    }
}

fn joint_values(sim: &Sim, joints: &[String]) -> Vec<f64> {
    joints
        .iter()
        .filter_map(|j| sim.model().id(ObjKind::Joint, j))
        .filter_map(|j| sim.model().jnt_qposadr(j))
        .map(|a| sim.qpos()[a])
        .collect()
}

/// Evaluates one goal atom `[pred, args…]`.
pub fn eval_atom(scene: &ComposedScene, sim: &Sim, atom: &[String]) -> Result<bool, EnvError> {
    let bad = || EnvError::Atom(atom.join(" "));
    let pred = atom.first().ok_or_else(bad)?.as_str();
    match (pred, atom.len()) {
        ("true", _) => Ok(true),
        ("false", _) => Ok(false),
        ("on", 3) => {
            let Thing::Object(a) = resolve(scene, sim, &atom[1])? else {
                return Err(bad());
            };
            let pa = pos_of(sim, a);
            Ok(match resolve(scene, sim, &atom[2])? {
                Thing::Object(b) => {
                    let pb = pos_of(sim, b);
                    pb[2] <= pa[2]
                        && contact(sim, b, a)
                        && ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2)).sqrt() < 0.03
                }
                Thing::Site(s, Some(parent), _) => under(sim, s, pa) && contact(sim, parent, a),
                Thing::Site(s, None, _) => under(sim, s, pa),
            })
        }
        ("in", 3) => {
            let Thing::Object(a) = resolve(scene, sim, &atom[1])? else {
                return Err(bad());
            };
            let pa = pos_of(sim, a);
            match resolve(scene, sim, &atom[2])? {
                Thing::Site(s, owner, _) => Ok(in_box(
                    sim,
                    s,
                    pa,
                    containment_margins(scene.flavor, owner.is_none()),
                )),
                Thing::Object(_) => Err(bad()),
            }
        }
        ("up", 2) => {
            let Thing::Object(a) = resolve(scene, sim, &atom[1])? else {
                return Err(bad());
            };
            Ok(pos_of(sim, a)[2] >= 1.0)
        }
        ("open" | "close" | "turnon" | "turnoff", 2) => {
            let (category, joints) = match resolve(scene, sim, &atom[1])? {
                Thing::Object(o) => (o.category.clone(), o.joints.clone()),
                Thing::Site(_, Some(o), j) => (o.category.clone(), j),
                Thing::Site(_, None, _) => return Err(bad()),
            };
            let qs = joint_values(sim, &joints);
            let test = joint_test(&category, pred);
            let holds = |q: f64| test.is_some_and(|t| t.holds(q));
            let any = matches!(pred, "open" | "turnon");
            Ok(if any {
                qs.iter().any(|&q| holds(q))
            } else {
                qs.iter().all(|&q| holds(q))
            })
        }
        _ => Err(bad()),
    }
}
