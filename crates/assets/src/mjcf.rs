//! Facts read from an object's MJCF file: its region sites, its joints and its placement metadata.

use std::path::Path;

use cerebra_geom::{quat_mul_wxyz, quat_normalized_wxyz, quat_rotate_wxyz};
use serde::Serialize;

use crate::error::{Error, Result};

/// Names of the three sites LIBERO reads for placement instead of treating them as regions.
pub const PLACEMENT_SITES: [&str; 3] = ["bottom_site", "top_site", "horizontal_radius_site"];

/// A MuJoCo site's geometric type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SiteType {
    /// `type="sphere"` (MuJoCo's default).
    Sphere,
    /// `type="capsule"`.
    Capsule,
    /// `type="ellipsoid"`.
    Ellipsoid,
    /// `type="cylinder"`.
    Cylinder,
    /// `type="box"`.
    Box,
    /// Anything else MuJoCo accepts (e.g. `mesh`).
    Other,
}

impl SiteType {
    fn parse(text: Option<&str>) -> SiteType {
        match text.map(str::trim) {
            None | Some("sphere") => SiteType::Sphere,
            Some("capsule") => SiteType::Capsule,
            Some("ellipsoid") => SiteType::Ellipsoid,
            Some("cylinder") => SiteType::Cylinder,
            Some("box") => SiteType::Box,
            Some(_) => SiteType::Other,
        }
    }

    /// The lower-case MJCF spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            SiteType::Sphere => "sphere",
            SiteType::Capsule => "capsule",
            SiteType::Ellipsoid => "ellipsoid",
            SiteType::Cylinder => "cylinder",
            SiteType::Box => "box",
            SiteType::Other => "other",
        }
    }
}

/// A named site of an object (a region that BDDL can target), as written in its MJCF.
///
/// The name is the one in the file; in a scene it becomes `"{instance}_{name}"`, which equals the BDDL
/// region key `"{target}_{region}"` (e.g. `top_region` → `wooden_cabinet_1_top_region`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Site {
    /// Name before prefixing, e.g. `top_region`.
    pub name: String,
    /// Geometric type.
    #[serde(rename = "type")]
    pub site_type: SiteType,
    /// MuJoCo `size`, as written: half sizes (x, y, z) for a box, (radius, half height) for a cylinder,
    /// (radius) for a sphere. Metres.
    pub size: Vec<f64>,
    /// Position in the parent body's frame, metres (default 0 0 0).
    pub pos: [f64; 3],
    /// Orientation in the parent body's frame, **wxyz** (default 1 0 0 0).
    pub quat_wxyz: [f64; 4],
    /// Position in the frame of the object's root body (`object`, which becomes `{instance}_main`): the
    /// body chain's `pos`/`quat` composed with the site's own, at joint positions 0. Metres.
    pub pos_in_object: [f64; 3],
    /// Orientation in the frame of the object's root body, **wxyz**, at joint positions 0.
    pub quat_in_object_wxyz: [f64; 4],
    /// Name of the body that holds the site (`"object"` is the object's root body, renamed `main` in a scene);
    /// empty when that body is unnamed.
    pub body: String,
    /// Joints declared directly in that body: the joints that move the site (a drawer's slide), which are
    /// the joints LIBERO's open/close checks use for this region.
    pub joints: Vec<String>,
}

/// A MuJoCo joint's type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    /// Rotation about `axis` (MuJoCo's default).
    Hinge,
    /// Translation along `axis`.
    Slide,
    /// Ball joint.
    Ball,
    /// Free joint.
    Free,
}

impl JointType {
    fn parse(text: Option<&str>) -> Option<JointType> {
        match text.map(str::trim) {
            None | Some("hinge") => Some(JointType::Hinge),
            Some("slide") => Some(JointType::Slide),
            Some("ball") => Some(JointType::Ball),
            Some("free") => Some(JointType::Free),
            Some(_) => None,
        }
    }

    /// The lower-case MJCF spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Hinge => "hinge",
            JointType::Slide => "slide",
            JointType::Ball => "ball",
            JointType::Free => "free",
        }
    }
}

/// An articulation joint of an object (drawer slide, door hinge, knob), as written in its MJCF.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    /// Name before prefixing, e.g. `top_level`; in a scene it becomes `"{instance}_{name}"`.
    pub name: String,
    /// Joint type.
    #[serde(rename = "type")]
    pub joint_type: JointType,
    /// `range` (radians for hinges, metres for slides), when the file gives one.
    pub range: Option<[f64; 2]>,
    /// Axis in the body frame (default 0 0 1).
    pub axis: [f64; 3],
    /// `damping`, when the file gives one.
    pub damping: Option<f64>,
    /// Name of the body the joint moves.
    pub body: String,
}

/// LIBERO's placement metadata, from the `bottom_site`, `top_site` and `horizontal_radius_site` positions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    /// `bottom_site` position (samplers use its z: `z = ref.z + z_offset − bottom_offset.z`), metres.
    pub bottom_offset: [f64; 3],
    /// `top_site` position (used for stacking and for the overlap test), metres.
    pub top_offset: [f64; 3],
    /// x of `horizontal_radius_site`: the footprint radius used by the collision-free sampler, metres.
    pub horizontal_radius: f64,
}

/// Everything the catalog reads from one MJCF file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MjcfFacts {
    /// The `<mujoco model="…">` name.
    pub model: String,
    /// Region sites, in file order, without the three placement sites.
    pub sites: Vec<Site>,
    /// Articulation joints (named, non-free joints in `<worldbody>`), in file order.
    pub joints: Vec<Joint>,
    /// Placement metadata, when all three placement sites are present.
    pub placement: Option<Placement>,
    /// Whether the file has LIBERO's `worldbody/body/body[@name='object']` root.
    pub has_object_body: bool,
}

/// Reads an object's MJCF file and extracts its facts.
pub fn read_object_mjcf(path: &Path) -> Result<MjcfFacts> {
    let text = crate::install::read_to_string(path, "mjcf file")?;
    parse_object_mjcf(&text, path)
}

/// Extracts the facts from MJCF text; `path` is only used in error messages.
pub fn parse_object_mjcf(text: &str, path: &Path) -> Result<MjcfFacts> {
    let doc = roxmltree::Document::parse(text).map_err(|source| Error::Xml {
        path: path.to_owned(),
        source,
    })?;
    let root = doc.root_element();
    let bad = |message: String| Error::Mjcf {
        path: path.to_owned(),
        message,
    };
    if root.tag_name().name() != "mujoco" {
        return Err(bad(format!(
            "root element is <{}>, not <mujoco>",
            root.tag_name().name()
        )));
    }
    let model = root.attribute("model").unwrap_or_default().to_owned();
    let Some(worldbody) = root.children().find(|n| n.has_tag_name("worldbody")) else {
        return Err(bad("no <worldbody>".into()));
    };
    let has_object_body = worldbody
        .children()
        .filter(|n| n.has_tag_name("body"))
        .any(|b| {
            b.children()
                .any(|c| c.has_tag_name("body") && c.attribute("name") == Some("object"))
        });

    let mut sites = Vec::new();
    let mut joints = Vec::new();
    let mut marks: [Option<[f64; 3]>; 3] = [None; 3];
    for node in worldbody.descendants().filter(|n| n.is_element()) {
        let Some(name) = node.attribute("name") else {
            continue;
        };
        let body = node.parent_element().filter(|p| p.has_tag_name("body"));
        let body_name = body
            .and_then(|b| b.attribute("name"))
            .unwrap_or_default()
            .to_owned();
        if node.has_tag_name("site") {
            let pos = vec3(node.attribute("pos"), [0.0; 3])
                .map_err(|v| bad(attr_msg("pos", name, &v)))?;
            if let Some(i) = PLACEMENT_SITES.iter().position(|s| *s == name) {
                marks[i] = Some(pos);
                continue;
            }
            let size = floats(node.attribute("size").unwrap_or(""))
                .map_err(|v| bad(attr_msg("size", name, &v)))?;
            let quat = match node.attribute("quat") {
                None => [1.0, 0.0, 0.0, 0.0],
                Some(q) => fixed::<4>(q).map_err(|v| bad(attr_msg("quat", name, &v)))?,
            };
            let joints_here = body
                .map(|b| {
                    b.children()
                        .filter(|c| c.has_tag_name("joint"))
                        .filter_map(|c| c.attribute("name").map(str::to_owned))
                        .collect()
                })
                .unwrap_or_default();
            let (pos_in_object, quat_in_object) = frame_in_object(node, pos, quat)
                .map_err(|v| bad(format!("bad body pose {v:?} above {name:?}")))?;
            sites.push(Site {
                name: name.to_owned(),
                site_type: SiteType::parse(node.attribute("type")),
                size,
                pos,
                quat_wxyz: quat,
                pos_in_object,
                quat_in_object_wxyz: quat_in_object,
                body: body_name,
                joints: joints_here,
            });
        } else if node.has_tag_name("joint") {
            let joint_type = JointType::parse(node.attribute("type"))
                .ok_or_else(|| bad(attr_msg("type", name, node.attribute("type").unwrap_or(""))))?;
            if joint_type == JointType::Free {
                continue;
            }
            let range = match node.attribute("range") {
                None => None,
                Some(r) => Some(fixed::<2>(r).map_err(|v| bad(attr_msg("range", name, &v)))?),
            };
            let axis = vec3(node.attribute("axis"), [0.0, 0.0, 1.0])
                .map_err(|v| bad(attr_msg("axis", name, &v)))?;
            let damping = match node.attribute("damping") {
                None => None,
                Some(d) => Some(
                    d.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(attr_msg("damping", name, d)))?,
                ),
            };
            joints.push(Joint {
                name: name.to_owned(),
                joint_type,
                range,
                axis,
                damping,
                body: body_name,
            });
        }
    }
    let placement = match marks {
        [Some(bottom), Some(top), Some(radius)] => Some(Placement {
            bottom_offset: bottom,
            top_offset: top,
            horizontal_radius: radius[0],
        }),
        _ => None,
    };
    Ok(MjcfFacts {
        model,
        sites,
        joints,
        placement,
        has_object_body,
    })
}

/// Checks that a file is well-formed XML with a `<mujoco>` root (used for scene files, whose contents the
/// catalog does not otherwise read).
pub fn check_mjcf_file(path: &Path) -> Result<()> {
    let text = crate::install::read_to_string(path, "mjcf file")?;
    let doc = roxmltree::Document::parse(&text).map_err(|source| Error::Xml {
        path: path.to_owned(),
        source,
    })?;
    let name = doc.root_element().tag_name().name();
    if name != "mujoco" {
        return Err(Error::Mjcf {
            path: path.to_owned(),
            message: format!("root element is <{name}>, not <mujoco>"),
        });
    }
    Ok(())
}

/// Composes the poses of the bodies between the object's root body and `node` (exclusive) with the pose
/// `(pos, quat)` that `node` has in its parent. Outside an `object` body, the chain goes up to `worldbody`.
fn frame_in_object(
    node: roxmltree::Node<'_, '_>,
    pos: [f64; 3],
    quat: [f64; 4],
) -> std::result::Result<([f64; 3], [f64; 4]), String> {
    let (mut p, mut q) = (pos, quat);
    let mut cur = node.parent_element();
    while let Some(body) =
        cur.filter(|b| b.has_tag_name("body") && b.attribute("name") != Some("object"))
    {
        let bp = vec3(body.attribute("pos"), [0.0; 3])?;
        let bq = match body.attribute("quat") {
            None => [1.0, 0.0, 0.0, 0.0],
            Some(t) => fixed::<4>(t)?,
        };
        let bq = quat_normalized_wxyz(bq);
        let r = quat_rotate_wxyz(bq, p);
        p = [bp[0] + r[0], bp[1] + r[1], bp[2] + r[2]];
        q = quat_mul_wxyz(bq, q);
        cur = body.parent_element();
    }
    Ok((p, quat_normalized_wxyz(q)))
}

fn attr_msg(attr: &str, element: &str, value: &str) -> String {
    format!("bad {attr} {value:?} on {element:?}")
}

fn floats(text: &str) -> std::result::Result<Vec<f64>, String> {
    text.split_whitespace()
        .map(|t| t.parse::<f64>().map_err(|_| text.to_owned()))
        .collect()
}

fn fixed<const N: usize>(text: &str) -> std::result::Result<[f64; N], String> {
    let v = floats(text)?;
    v.try_into().map_err(|_| text.to_owned())
}

fn vec3(text: Option<&str>, default: [f64; 3]) -> std::result::Result<[f64; 3], String> {
    match text {
        None => Ok(default),
        Some(t) => fixed::<3>(t),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<mujoco model="m">
      <default><joint damping="2"/></default>
      <worldbody><body><body name="object">
        <site name="top_side" type="box" size="0.1 0.2 0.003 " pos="0 0 .5"/>
        <body name="drawer"><joint name="slide" type="slide" range="-0.16 .01" axis="0 1 0" damping="50"/>
          <site name="inside" type="box" size="1 2 3" quat="0.707 0 0.707 0"/></body>
      </body>
      <site name="bottom_site" pos="0 0 -0.04"/><site name="top_site" pos="0 0 0.04"/>
      <site name="horizontal_radius_site" pos="0.025 0.025 0"/></body></worldbody></mujoco>"#;

    #[test]
    fn reads_sites_joints_and_placement() {
        let facts = parse_object_mjcf(SAMPLE, Path::new("x.xml")).unwrap();
        assert!(facts.has_object_body);
        assert_eq!(facts.sites.len(), 2);
        assert_eq!(facts.sites[0].size, vec![0.1, 0.2, 0.003]);
        assert_eq!(facts.sites[0].pos, [0.0, 0.0, 0.5]);
        assert!(facts.sites[0].joints.is_empty());
        assert_eq!(facts.sites[1].joints, vec!["slide".to_owned()]);
        assert_eq!(facts.sites[1].body, "drawer");
        assert_eq!(facts.sites[1].pos_in_object, [0.0, 0.0, 0.0]);
        assert_eq!(
            facts.joints.len(),
            1,
            "the unnamed default joint is not a joint"
        );
        assert_eq!(facts.joints[0].range, Some([-0.16, 0.01]));
        assert_eq!(facts.joints[0].joint_type, JointType::Slide);
        let p = facts.placement.unwrap();
        assert_eq!(
            (p.bottom_offset[2], p.top_offset[2], p.horizontal_radius),
            (-0.04, 0.04, 0.025)
        );
    }

    #[test]
    fn site_frames_compose_body_poses() {
        let text = r#"<mujoco><worldbody><body><body name="object" pos="9 9 9">
          <body name="base" pos="0 0 0.1" quat="0.7071068 0 0 0.7071068">
            <body name="drawer" pos="0.2 0 0"><site name="s" pos="0 0.1 0"/></body></body>
        </body></body></worldbody></mujoco>"#;
        let facts = parse_object_mjcf(text, Path::new("f.xml")).unwrap();
        let s = &facts.sites[0];
        // Yaw 90°: x -> y, y -> -x; the object body's own pos is not part of the frame.
        let want = [-0.1, 0.2, 0.1];
        assert!(
            s.pos_in_object
                .iter()
                .zip(want)
                .all(|(g, w)| (g - w).abs() < 1e-6),
            "{:?}",
            s.pos_in_object
        );
        assert!((s.quat_in_object_wxyz[3] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let err = parse_object_mjcf("<mujoco><worldbody>", Path::new("a.xml")).unwrap_err();
        assert!(err.to_string().starts_with("invalid xml in a.xml"), "{err}");
        let err = parse_object_mjcf("<robot/>", Path::new("b.xml")).unwrap_err();
        assert!(err.to_string().contains("not <mujoco>"), "{err}");
        let text =
            r#"<mujoco><worldbody><body pos="1 2"><site name="s"/></body></worldbody></mujoco>"#;
        let err = parse_object_mjcf(text, Path::new("d.xml")).unwrap_err();
        assert!(err.to_string().contains("bad body pose"), "{err}");
        let text = r#"<mujoco><worldbody><site name="s" size="1 x"/></worldbody></mujoco>"#;
        let err = parse_object_mjcf(text, Path::new("c.xml")).unwrap_err();
        assert_eq!(
            err.to_string(),
            r#"unexpected mjcf in c.xml: bad size "1 x" on "s""#
        );
    }
}
