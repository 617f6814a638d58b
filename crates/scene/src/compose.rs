//! BDDL problem → one MJCF document, merged and named as robosuite 1.4 + LIBERO do it.
//!
//! Order of the world body: arena, robot (with gripper and mount), movable objects in
//! `(:objects)` order, fixtures in `(:fixtures)` order. That order fixes LIBERO's qpos layout:
//! 7 arm joints, 2 fingers, one free joint per object, then the fixtures' articulations.

use std::path::{Path, PathBuf};

use cerebra_assets::{ClassInfo, Install};

use crate::SceneError;
use crate::problem::{Flavor, ProblemClass};
use crate::task::ProblemSpec;
use crate::xml::{Element, floats, fmt_floats};

/// Where the installed assets live.
#[derive(Debug, Clone)]
pub struct AssetPaths {
    /// LIBERO's `assets/` tree.
    pub libero: PathBuf,
    /// robosuite's `models/assets/` tree (base.xml, robots, grippers, mounts).
    pub robosuite: PathBuf,
}

impl AssetPaths {
    /// The asset trees of an installation (the cache layout is [`Install`]'s).
    pub fn of(install: &Install) -> AssetPaths {
        AssetPaths {
            libero: install.libero_assets_dir(),
            robosuite: install.robosuite_assets_dir(),
        }
    }

    /// Paths under a setup cache root: [`AssetPaths::of`] the installation at `home`.
    pub fn under(home: &Path) -> AssetPaths {
        AssetPaths::of(&Install::at(home))
    }

    /// The installation [`Install::discover`] finds (`$CEREBRA_HOME`, else
    /// `$XDG_CACHE_HOME/cerebra`, else `~/.cache/cerebra`).
    pub fn discover() -> Result<AssetPaths, cerebra_assets::Error> {
        Ok(AssetPaths::of(&Install::discover()?))
    }
}

/// A site inside an object or fixture, as LIBERO's `SiteObject` records it.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteInfo {
    /// Prefixed site name (`wooden_cabinet_1_top_region`).
    pub name: String,
    /// Half sizes as written in the XML.
    pub size: Vec<f64>,
    /// Prefixed joints that move the site (direct joints of its deepest body).
    pub joints: Vec<String>,
}

/// One instantiated object or fixture.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectInfo {
    /// BDDL instance name.
    pub name: String,
    /// BDDL category.
    pub category: String,
    /// Movable (free joint) or fixture.
    pub movable: bool,
    /// `bottom_site` position.
    pub bottom_offset: [f64; 3],
    /// `top_site` position.
    pub top_offset: [f64; 3],
    /// x of `horizontal_radius_site`.
    pub horizontal_radius: f64,
    /// Articulation joints, prefixed, in XML order.
    pub joints: Vec<String>,
    /// Sites below the root body.
    pub sites: Vec<SiteInfo>,
    /// Collision geoms (group 0), prefixed names.
    pub contact_geoms: Vec<String>,
}

/// A composed scene: the MJCF and what LIBERO knows about its parts.
#[derive(Debug, Clone)]
pub struct ComposedScene {
    /// The problem.
    pub spec: ProblemSpec,
    /// Its class.
    pub class: ProblemClass,
    /// Whose version of the class (LIBERO's, or RoboCerebra's fork's).
    pub flavor: Flavor,
    /// Movable objects then fixtures, in LIBERO's order.
    pub objects: Vec<ObjectInfo>,
    /// The MJCF document.
    pub mjcf: Element,
}

impl ComposedScene {
    /// Reads a BDDL file and composes its scene, in RoboCerebra's version of the class when the
    /// file is named as RoboCerebraBench names its BDDL files ([`Flavor::of_file`]).
    pub fn from_bddl_file(path: &Path, assets: &AssetPaths) -> Result<ComposedScene, SceneError> {
        ComposedScene::from_bddl_file_as(path, assets, Flavor::of_file(path))
    }

    /// Reads a BDDL file and composes its scene in the given flavor.
    pub fn from_bddl_file_as(
        path: &Path,
        assets: &AssetPaths,
        flavor: Flavor,
    ) -> Result<ComposedScene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let spec = ProblemSpec::parse(&text, &path.display().to_string())?;
        compose_as(spec, assets, flavor)
    }

    /// Composes the scene of BDDL text; `name` (the file it came from) is used in error messages
    /// and, as for a file, chooses the flavor ([`Flavor::of_file`]).
    pub fn from_bddl_text(
        text: &str,
        name: &str,
        assets: &AssetPaths,
    ) -> Result<ComposedScene, SceneError> {
        let spec = ProblemSpec::parse(text, name)?;
        compose_as(spec, assets, Flavor::of_file(Path::new(name)))
    }

    /// The MJCF text.
    pub fn mjcf_text(&self) -> String {
        self.mjcf.to_xml()
    }

    /// An object or fixture by instance name.
    pub fn object(&self, name: &str) -> Option<&ObjectInfo> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// Movable objects in `(:objects)` order.
    pub fn movables(&self) -> impl Iterator<Item = &ObjectInfo> {
        self.objects.iter().filter(|o| o.movable)
    }
}

const NAMED_ATTRS: [&str; 28] = [
    "class",
    "childclass",
    "name",
    "objname",
    "material",
    "texture",
    "joint",
    "joint1",
    "joint2",
    "jointinparent",
    "geom",
    "geom1",
    "geom2",
    "mesh",
    "fixed",
    "actuator",
    "tendon",
    "tendon1",
    "tendon2",
    "slidesite",
    "cranksite",
    "body",
    "body1",
    "body2",
    "hfield",
    "target",
    "prefix",
    "site",
];

const SECTIONS: [&str; 7] = [
    "worldbody",
    "actuator",
    "sensor",
    "asset",
    "tendon",
    "equality",
    "contact",
];

/// robosuite's `MujocoXML.__init__`: ensure sections, inline default classes (one level),
/// drop `<default>`, make asset file paths absolute.
fn load_mjcf(path: &Path) -> Result<Element, SceneError> {
    let mut root = Element::read(path)?;
    for s in SECTIONS {
        root.child_or_insert(s);
    }
    let default = root.child_or_insert("default").clone();
    let mut classes: Vec<(Option<String>, Vec<Element>)> = Vec::new();
    for cls in &default.children {
        classes.push((cls.get("class").map(str::to_string), cls.children.clone()));
    }
    let mut missing = None;
    root.walk_mut(&mut |e| {
        if let Some(c) = e.remove("class") {
            match classes
                .iter()
                .find(|(k, _)| k.as_deref() == Some(c.as_str()))
            {
                Some((_, tags)) => {
                    if let Some(d) = tags.iter().find(|t| t.tag == e.tag) {
                        for (k, v) in &d.attrs {
                            if e.get(k).is_none() {
                                e.set(k, v.clone());
                            }
                        }
                    }
                }
                None => missing = Some(c),
            }
        }
    });
    if let Some(c) = missing {
        return Err(SceneError::Asset {
            path: path.display().to_string(),
            message: format!("default class {c:?} is not defined"),
        });
    }
    root.children.retain(|c| c.tag != "default");
    let folder = path.parent().unwrap_or(Path::new("."));
    if let Some(asset) = root.child_mut("asset") {
        for a in &mut asset.children {
            if let Some(f) = a.get("file") {
                let abs = normalize(&folder.join(f));
                a.set("file", abs.display().to_string());
            }
        }
    }
    Ok(root)
}

fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

fn add_prefix(root: &mut Element, prefix: &str) {
    root.walk_mut(&mut |e| {
        for (k, v) in e.attrs.iter_mut() {
            if NAMED_ATTRS.contains(&k.as_str()) && !v.starts_with(prefix) {
                *v = format!("{prefix}{v}");
            }
        }
    });
}

fn recolor_collision(root: &mut Element, rgba: [f64; 4], skip_name: Option<&str>) {
    root.walk_mut(&mut |e| {
        if e.tag == "geom"
            && matches!(e.get("group"), None | Some("0"))
            && (skip_name.is_none() || e.get("name") != skip_name)
        {
            e.set("rgba", fmt_floats(&rgba));
            e.remove("material");
        }
    });
}

/// robosuite `MujocoXMLModel`: name unnamed geoms `g{n}_col` / `g{n}_vis`.
fn name_model_geoms(root: &mut Element) {
    let (mut col, mut vis) = (0, 0);
    root.walk_mut(&mut |e| {
        if e.tag == "geom" && e.get("name").is_none() {
            match e.get("group") {
                Some("1") => {
                    e.set("name", format!("g{vis}_vis"));
                    vis += 1;
                }
                _ => {
                    e.set("name", format!("g{col}_col"));
                    col += 1;
                }
            }
        }
    });
}

fn section(root: &mut Element, tag: &str) -> Vec<Element> {
    root.child_mut(tag)
        .map(|s| std::mem::take(&mut s.children))
        .unwrap_or_default()
}

/// `MujocoXML.merge_assets`: append assets whose (tag, name) is not present yet.
fn merge_assets(dst: &mut Element, assets: Vec<Element>) {
    let asset = dst.child_or_insert("asset");
    for a in assets {
        let dup = asset
            .children
            .iter()
            .any(|b| b.tag == a.tag && b.get("name") == a.get("name"));
        if !dup {
            asset.children.push(a);
        }
    }
}

/// `MujocoXML.merge`: bodies into `into` (a body name, or the world body), then assets,
/// actuators, sensors, tendons, equalities and contacts.
fn merge(dst: &mut Element, mut other: Element, into: Option<&str>) -> Result<(), SceneError> {
    let bodies = section(&mut other, "worldbody");
    {
        let wb = dst.child_or_insert("worldbody");
        let target = match into {
            None => wb,
            Some(name) => wb
                .find_named_mut("body", name)
                .ok_or_else(|| SceneError::Asset {
                    path: "robot".into(),
                    message: format!("no body {name:?} to merge into"),
                })?,
        };
        target.children.extend(bodies);
    }
    let assets = section(&mut other, "asset");
    merge_assets(dst, assets);
    for s in ["actuator", "sensor", "tendon", "equality", "contact"] {
        let items = section(&mut other, s);
        dst.child_or_insert(s).children.extend(items);
    }
    Ok(())
}

fn v3(s: Option<&str>) -> [f64; 3] {
    let v = s.map(floats).unwrap_or_default();
    [
        v.first().copied().unwrap_or(0.0),
        v.get(1).copied().unwrap_or(0.0),
        v.get(2).copied().unwrap_or(0.0),
    ]
}

/// The XML file of a category: the class table's file rule (`cerebra-assets`), if it is installed.
/// Workspaces have none (they are part of the arena).
pub fn object_xml(assets: &AssetPaths, category: &str) -> Option<PathBuf> {
    let info = ClassInfo::of(category).filter(|c| !c.is_workspace())?;
    let path = assets.libero.join(info.file()?);
    path.is_file().then_some(path)
}

/// robosuite `MujocoXMLObject` (obj_type "all", no duplicated collision geoms).
/// Categories whose `bottom_site` RoboCerebra's fork moves to z 0 (`plate.xml`, `white_bowl.xml`,
/// `popcorn.xml`, `cookies.xml` in its asset tree), so they are placed at table height.
pub const ROBOCEREBRA_BOTTOM_AT_ZERO: [&str; 4] = ["cookies", "plate", "white_bowl", "popcorn"];

fn load_object(
    assets: &AssetPaths,
    name: &str,
    category: &str,
    movable: bool,
    flavor: Flavor,
) -> Result<(ObjectInfo, Element, Vec<Element>), SceneError> {
    let path = object_xml(assets, category).ok_or_else(|| SceneError::UnknownCategory {
        category: category.to_string(),
        instance: name.to_string(),
    })?;
    let mut root = load_mjcf(&path)?;
    let bad = |m: &str| SceneError::Asset {
        path: path.display().to_string(),
        message: m.to_string(),
    };
    let outer = root
        .child("worldbody")
        .and_then(|w| w.child("body"))
        .ok_or_else(|| bad("no top-level body"))?
        .clone();
    let site_pos = |n: &str| outer.find_named("site", n).and_then(|s| s.get("pos"));
    let mut bottom_offset = v3(site_pos("bottom_site"));
    if flavor == Flavor::RoboCerebra && ROBOCEREBRA_BOTTOM_AT_ZERO.contains(&category) {
        bottom_offset[2] = 0.0;
    }
    let top_offset = v3(site_pos("top_site"));
    let horizontal_radius = v3(site_pos("horizontal_radius_site"))[0];
    let mut obj = outer
        .children
        .iter()
        .find(|c| c.tag == "body" && c.get("name") == Some("object"))
        .ok_or_else(|| bad("no body named 'object'"))?
        .clone();
    obj.set("name", "main");
    // Unnamed geoms become g{i}, i counting all geoms in document order.
    let mut k = 0;
    rename_geoms_in_order(&mut obj, &mut k);
    if movable {
        obj.children.push(
            Element::new("joint")
                .with("type", "free")
                .with("damping", "0.0005")
                .with("name", "joint0"),
        );
    }
    obj.children.push(
        Element::new("site")
            .with("pos", "0 0 0")
            .with("size", "0.002 0.002 0.002")
            .with("rgba", "1 0 0 0")
            .with("type", "sphere")
            .with("group", "0")
            .with("name", "default_site"),
    );
    let prefix = format!("{name}_");
    add_prefix(&mut obj, &prefix);
    let mut asset = root
        .child_mut("asset")
        .cloned()
        .unwrap_or(Element::new("asset"));
    add_prefix(&mut asset, &prefix);

    let mut joints = Vec::new();
    let mut contact_geoms = Vec::new();
    obj.walk(&mut |e| {
        if e.tag == "joint"
            && e.get("type") != Some("free")
            && let Some(n) = e.get("name")
        {
            joints.push(n.to_string());
        }
        if e.tag == "geom"
            && matches!(e.get("group"), None | Some("0"))
            && let Some(n) = e.get("name")
        {
            contact_geoms.push(n.to_string());
        }
    });
    let sites = site_infos(&obj);
    Ok((
        ObjectInfo {
            name: name.to_string(),
            category: category.to_string(),
            movable,
            bottom_offset,
            top_offset,
            horizontal_radius,
            joints,
            sites,
            contact_geoms,
        },
        obj,
        asset.children,
    ))
}

fn rename_geoms_in_order(e: &mut Element, k: &mut usize) {
    for c in &mut e.children {
        if c.tag == "geom" {
            if c.get("name").is_none() {
                c.set("name", format!("g{k}"));
            }
            *k += 1;
        }
        rename_geoms_in_order(c, k);
    }
}

/// LIBERO's site walk: for each descendant body in document order, its descendant sites and
/// direct joints; stop at the first body without sites; the last body containing a site wins.
fn site_infos(obj: &Element) -> Vec<SiteInfo> {
    let mut all_sites: Vec<(String, Vec<f64>)> = Vec::new();
    obj.walk(&mut |e| {
        if e.tag == "site"
            && let Some(n) = e.get("name")
        {
            all_sites.push((n.to_string(), e.get("size").map(floats).unwrap_or_default()));
        }
    });
    let mut bodies: Vec<&Element> = Vec::new();
    fn collect<'a>(e: &'a Element, out: &mut Vec<&'a Element>) {
        for c in &e.children {
            if c.tag == "body" {
                out.push(c);
                collect(c, out);
            }
        }
    }
    collect(obj, &mut bodies);
    let mut joints_of: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for b in bodies {
        let mut sites = Vec::new();
        b.walk(&mut |e| {
            if e.tag == "site"
                && let Some(n) = e.get("name")
            {
                sites.push(n.to_string());
            }
        });
        if sites.is_empty() {
            break;
        }
        let joints: Vec<String> = b
            .children
            .iter()
            .filter(|c| c.tag == "joint")
            .filter_map(|c| c.get("name").map(str::to_string))
            .collect();
        for s in sites {
            joints_of.insert(s, joints.clone());
        }
    }
    all_sites
        .into_iter()
        .map(|(name, size)| SiteInfo {
            joints: joints_of.get(&name).cloned().unwrap_or_default(),
            name,
            size,
        })
        .collect()
}

/// The texture swaps of RoboCerebra's scene XMLs: `(scene class, texture name, file under assets/)`.
/// The coffee table top loads `textures/table_light_wood.png` (not the marble), the kitchen table
/// `textures/table_light_wood_512.png`, a file the fork adds to LIBERO's tree (used when the
/// installed tree has it).
pub const ROBOCEREBRA_TEXTURES: [(ProblemClass, &str, &str); 2] = [
    (
        ProblemClass::CoffeeTable,
        "tex-short_coffee_table",
        "textures/table_light_wood.png",
    ),
    (
        ProblemClass::Kitchen,
        "tex-table",
        "textures/table_light_wood_512.png",
    ),
];

fn arena(
    class: ProblemClass,
    flavor: Flavor,
    assets: &AssetPaths,
    spec: &ProblemSpec,
) -> Result<Element, SceneError> {
    let path = assets.libero.join(class.scene_xml());
    let mut root = load_mjcf(&path)?;
    if flavor == Flavor::RoboCerebra {
        let asset = root.child_or_insert("asset");
        for (c, tex, file) in ROBOCEREBRA_TEXTURES {
            let path = assets.libero.join(file);
            // Only where the installed tree has the file: LIBERO's own tree lacks the fork's
            // `table_light_wood_512.png`, and then the kitchen keeps LIBERO's wood texture.
            if c == class
                && path.is_file()
                && let Some(t) = asset.find_named_mut("texture", tex)
            {
                t.set("file", path.display().to_string());
            }
        }
    }
    let wb_name = class.workspace_body();
    {
        let (floor_tex, wall_tex) = class.styles();
        let asset = root.child_or_insert("asset");
        for (tex, file) in [("texplane", floor_tex), ("tex-wall", wall_tex)] {
            if let Some(t) = asset.find_named_mut("texture", tex)
                && let Some(cur) = t.get("file")
            {
                let dir = Path::new(cur).parent().unwrap_or(Path::new("/"));
                t.set("file", dir.join(file).display().to_string());
            }
        }
    }
    if matches!(class, ProblemClass::Tabletop | ProblemClass::Kitchen) {
        let full = class.table_full_size();
        let half = [full[0] / 2.0, full[1] / 2.0, full[2] / 2.0];
        let offset = class.workspace_offset();
        let center = [
            0.0 + offset[0],
            0.0 + offset[1],
            (0.0 + -half[2]) + offset[2],
        ];
        let wb = root.child_or_insert("worldbody");
        if let Some(floor) = wb
            .children
            .iter_mut()
            .find(|c| c.tag == "geom" && c.get("name") == Some("floor"))
        {
            floor.set("pos", fmt_floats(&[0.0, 0.0, 0.0]));
        }
        if let Some(table) = wb.find_named_mut("body", "table") {
            table.set("pos", fmt_floats(&center));
            for c in &mut table.children {
                match (c.tag.as_str(), c.get("name")) {
                    ("geom", Some("table_collision")) => {
                        c.set("size", fmt_floats(&half));
                        if let Some(f) = class.table_friction() {
                            c.set("friction", fmt_floats(&f));
                        }
                    }
                    ("geom", Some("table_visual")) => c.set("size", fmt_floats(&half)),
                    ("site", Some("table_top")) => c.set("pos", fmt_floats(&[0.0, 0.0, half[2]])),
                    _ => {}
                }
            }
            let dx = [0.1, -0.1, -0.1, 0.1];
            let dy = [0.1, 0.1, -0.1, -0.1];
            for (k, (ddx, ddy)) in dx.iter().zip(dy.iter()).enumerate() {
                let leg_name = format!("table_leg{}_visual", k + 1);
                if let Some(leg) = table
                    .children
                    .iter_mut()
                    .find(|c| c.get("name") == Some(&leg_name))
                {
                    let mut x = 0.0;
                    if half[0] > (ddx * 2.0f64).abs() {
                        x += ddx.signum() * half[0] - ddx;
                    }
                    let mut y = 0.0;
                    if half[1] > (ddy * 2.0f64).abs() {
                        y += ddy.signum() * half[1] - ddy;
                    }
                    let z = (offset[2] - half[2]) / 2.0;
                    leg.set("pos", fmt_floats(&[x, y, -z]));
                    leg.set("size", fmt_floats(&[0.025, z]));
                }
            }
        }
    }
    // Arena collision geoms are recoloured (all but the floor).
    if let Some(wb) = root.child_mut("worldbody") {
        recolor_collision(wb, [0.5, 0.5, 0.0, 1.0], Some("floor"));
    }
    // Cameras.
    {
        let wb = root.child_or_insert("worldbody");
        for cam in class.cameras_for(flavor) {
            if let Some(c) = wb.find_named_mut("camera", cam.name) {
                c.set("pos", fmt_floats(&cam.pos));
                c.set("quat", fmt_floats(&cam.quat));
            } else {
                wb.children.push(
                    Element::new("camera")
                        .with("name", cam.name)
                        .with("pos", fmt_floats(&cam.pos))
                        .with("quat", fmt_floats(&cam.quat)),
                );
            }
        }
    }
    // Region sites on the workspace.
    let ws = class.workspace();
    let mut sites = Vec::new();
    for r in &spec.regions {
        let key = r.key();
        if !key.contains(ws) {
            continue;
        }
        let Some(rg) = r.ranges.first() else {
            return Err(SceneError::UnresolvedRegion(key));
        };
        let size = [(rg[2] - rg[0]) / 2.0, (rg[3] - rg[1]) / 2.0, 0.007];
        let pos = class.zone_pos_for(flavor, &key, (rg[2] + rg[0]) / 2.0, (rg[3] + rg[1]) / 2.0);
        sites.push(
            Element::new("site")
                .with("name", key)
                .with("pos", fmt_floats(&pos))
                .with("quat", "1 0 0 0")
                .with("rgba", fmt_floats(&r.rgba))
                .with("size", fmt_floats(&size))
                .with("type", "box"),
        );
    }
    let wb = root.child_or_insert("worldbody");
    let body = wb
        .find_named_mut("body", wb_name)
        .ok_or_else(|| SceneError::Asset {
            path: path.display().to_string(),
            message: format!("no workspace body {wb_name:?}"),
        })?;
    body.children.extend(sites);
    Ok(root)
}

fn robot(class: ProblemClass, assets: &AssetPaths) -> Result<Element, SceneError> {
    let rs = &assets.robosuite;
    let mut robot = load_mjcf(&rs.join("robots/panda/robot.xml"))?;
    name_model_geoms(&mut robot);
    add_prefix(&mut robot, "robot0_");
    if let Some(wb) = robot.child_mut("worldbody") {
        recolor_collision(wb, [0.0, 0.5, 0.0, 1.0], None);
    }
    // robosuite RobotModel: damping 0.1, armature 5/(i+1), frictionloss 0.1 on the arm joints;
    // then MountedPanda / OnTheGroundPanda set damping (0.1 ×5, 0.01 ×2).
    let damping = [0.1, 0.1, 0.1, 0.1, 0.1, 0.01, 0.01];
    let mut j = 0;
    robot.child_mut("worldbody").into_iter().for_each(|wb| {
        wb.walk_mut(&mut |e| {
            if e.tag == "joint" && j < damping.len() {
                if e.get("frictionloss").is_none() {
                    e.set("frictionloss", format!("{:?}", 0.1));
                }
                if e.get("damping").is_none() {
                    e.set("damping", format!("{:?}", 0.1));
                }
                if e.get("armature").is_none() {
                    e.set("armature", format!("{:?}", 5.0 / (j as f64 + 1.0)));
                }
                e.set("damping", format!("{:?}", damping[j]));
                j += 1;
            }
        })
    });
    let root_name = "robot0_base";
    let base_offset = {
        let wb = robot.child("worldbody");
        v3(wb.and_then(|w| w.child("body")).and_then(|b| b.get("pos")))
    };
    let bottom_offset;
    {
        // MountedPanda has a Rethink mount; OnTheGroundPanda robosuite's empty NullMount.
        let (file, top, bottom) = if class.mounted() {
            (
                "mounts/rethink_mount.xml",
                [0.0, 0.0, -0.01],
                [0.0, 0.0, -0.922],
            )
        } else {
            ("mounts/null_mount.xml", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
        };
        let mut mount = load_mjcf(&rs.join(file))?;
        name_model_geoms(&mut mount);
        add_prefix(&mut mount, "mount0_");
        if let Some(wb) = mount.child_mut("worldbody") {
            recolor_collision(wb, [0.5, 0.5, 0.0, 1.0], None);
        }
        let pos = [
            base_offset[0] - top[0],
            base_offset[1] - top[1],
            base_offset[2] - top[2],
        ];
        if let Some(b) = mount
            .child_mut("worldbody")
            .and_then(|w| w.children.iter_mut().find(|c| c.tag == "body"))
        {
            b.set("pos", fmt_floats(&pos));
        }
        merge(&mut robot, mount, Some(root_name))?;
        bottom_offset = [
            (bottom[0] - top[0]) + base_offset[0],
            (bottom[1] - top[1]) + base_offset[1],
            (bottom[2] - top[2]) + base_offset[2],
        ];
    }
    let mut gripper = load_mjcf(&rs.join("grippers/panda_gripper.xml"))?;
    name_model_geoms(&mut gripper);
    add_prefix(&mut gripper, "gripper0_");
    if let Some(wb) = gripper.child_mut("worldbody") {
        recolor_collision(wb, [0.0, 0.0, 0.5, 1.0], None);
    }
    merge(&mut robot, gripper, Some("robot0_right_hand"))?;
    let xpos = class.robot_xpos();
    let pos = [
        xpos[0] - bottom_offset[0],
        xpos[1] - bottom_offset[1],
        xpos[2] - bottom_offset[2],
    ];
    if let Some(b) = robot
        .child_mut("worldbody")
        .and_then(|w| w.find_named_mut("body", root_name))
    {
        b.set("pos", fmt_floats(&pos));
    }
    Ok(robot)
}

/// Composes the MJCF of a problem with LIBERO's classes.
pub fn compose(spec: ProblemSpec, assets: &AssetPaths) -> Result<ComposedScene, SceneError> {
    compose_as(spec, assets, Flavor::Libero)
}

/// Composes the MJCF of a problem with the classes of `flavor`.
pub fn compose_as(
    spec: ProblemSpec,
    assets: &AssetPaths,
    flavor: Flavor,
) -> Result<ComposedScene, SceneError> {
    let class = ProblemClass::from_problem(&spec.problem)?;
    let base_path = assets.robosuite.join("base.xml");
    let mut world = Element::read(&base_path)?;
    for s in SECTIONS {
        world.child_or_insert(s);
    }
    let ar = arena(class, flavor, assets, &spec)?;
    merge(&mut world, ar, None)?;
    let rb = robot(class, assets)?;
    merge(&mut world, rb, None)?;
    let mut objects = Vec::new();
    let mut bodies = Vec::new();
    let mut all_assets = Vec::new();
    for (name, cat) in &spec.objects {
        let (info, body, assets_) = load_object(assets, name, cat, true, flavor)?;
        objects.push(info);
        bodies.push(body);
        all_assets.push(assets_);
    }
    for (name, cat) in &spec.fixtures {
        if ClassInfo::of(cat).is_some_and(|c| c.is_workspace()) {
            continue;
        }
        let (info, body, assets_) = load_object(assets, name, cat, false, flavor)?;
        objects.push(info);
        bodies.push(body);
        all_assets.push(assets_);
    }
    for (body, a) in bodies.into_iter().zip(all_assets) {
        merge_assets(&mut world, a);
        world.child_or_insert("worldbody").children.push(body);
    }
    // What LIBERO hides at reset: robot, gripper and mount sites (robosuite's
    // `set_sites_visibility(False)` flips their alpha negative) and the stove's burner indicator
    // (shown only while the stove is on). Written with alpha 0, which MuJoCo 3.17 does not draw.
    // Visual only: sites carry no physics.
    let burners: Vec<String> = objects
        .iter()
        .filter(|o| o.category == "flat_stove")
        .map(|o| format!("{}_burner", o.name))
        .collect();
    world.walk_mut(&mut |e| {
        if e.tag == "site" {
            let name = e.get("name").unwrap_or("");
            let hidden = ["robot0_", "gripper0_", "mount0_"]
                .iter()
                .any(|p| name.starts_with(p))
                || burners.iter().any(|b| b == name);
            if let Some(rgba) = e.get("rgba").map(floats)
                && rgba.len() == 4
                && (rgba[3] < 0.0 || hidden)
            {
                e.set("rgba", fmt_floats(&[rgba[0], rgba[1], rgba[2], 0.0]));
            }
        }
    });
    // Offscreen buffer large enough for any camera size we render at.
    let visual = world.child_or_insert("visual");
    visual.child_or_insert("global").attrs.extend([
        ("offwidth".into(), "1024".into()),
        ("offheight".into(), "1024".into()),
    ]);
    Ok(ComposedScene {
        spec,
        class,
        flavor,
        objects,
        mjcf: world,
    })
}
