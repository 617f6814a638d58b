//! The symbolic world: static scene knowledge ([`SceneInfo`]), the discrete state ([`WorldState`]),
//! predicate evaluation and the skill operators with their preconditions and effects.
//!
//! Everything here is deterministic and allocation-light: applying a skill is a handful of map
//! look-ups, which is what lets a planner be measured on thousands of episodes.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use crate::catalog;
use crate::error::{SceneError, SkillError};
use crate::predicate::Predicate;
use crate::scene::{Scene, WORKSPACES};
use crate::skill::{ActionType, Skill};

/// Where a movable object is.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Loc {
    /// In or on a region (a workspace zone or a fixture site), by region key.
    Region(String),
    /// Standing directly on another movable object.
    On(String),
    /// In the gripper.
    Held,
}

/// Static knowledge about one region.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RegionInfo {
    /// The workspace or instance the region belongs to.
    pub target: String,
    /// The region lies on the workspace surface (a table zone).
    pub on_workspace: bool,
    /// The part whose closing hides this region.
    pub enclosed_by: Option<String>,
}

/// What never changes during an episode: names, categories, regions, parts and switches.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SceneInfo {
    /// Category of every object and fixture.
    pub categories: BTreeMap<String, String>,
    /// Movable objects, in BDDL order.
    pub objects: Vec<String>,
    /// Fixture instances (workspaces excluded), in BDDL order.
    pub fixtures: Vec<String>,
    /// Regions by key (the whole-table region is always present).
    pub regions: BTreeMap<String, RegionInfo>,
    /// Openable parts → owning instance.
    pub parts: BTreeMap<String, String>,
    /// Instances with switches.
    pub switches: BTreeSet<String>,
    /// The whole-table region key, `<workspace>_table_region`.
    pub table_region: Option<String>,
}

/// The part key of an openable part of `inst`: its region site's key, or the instance (a door).
fn part_name(inst: &str, p: &catalog::OpenablePart) -> String {
    match p.site {
        Some(s) => format!("{inst}_{s}"),
        None => inst.to_string(),
    }
}

/// `(region key, part key)` for every region of `inst` (of `category`) that a part of it encloses.
fn enclosures<'a>(inst: &'a str, category: &str) -> impl Iterator<Item = (String, String)> + 'a {
    catalog::parts(category).iter().flat_map(move |p| {
        let part = part_name(inst, p);
        p.encloses
            .iter()
            .map(move |r| (format!("{inst}_{r}"), part.clone()))
    })
}

impl SceneInfo {
    /// Builds the static knowledge of a scene.
    pub fn new(scene: &Scene) -> SceneInfo {
        let mut info = SceneInfo::default();
        for (n, c) in scene.objects.iter().chain(&scene.fixtures) {
            info.categories.insert(n.clone(), c.clone());
        }
        info.objects = scene.objects.iter().map(|(n, _)| n.clone()).collect();
        info.fixtures = scene
            .fixtures
            .iter()
            .filter(|(_, c)| !WORKSPACES.contains(&c.as_str()))
            .map(|(n, _)| n.clone())
            .collect();
        let mut enclosed: BTreeMap<String, String> = BTreeMap::new();
        for inst in &info.fixtures.clone() {
            let cat = info.categories[inst].clone();
            for p in catalog::parts(&cat) {
                info.parts.insert(part_name(inst, p), inst.clone());
            }
            enclosed.extend(enclosures(inst, &cat));
            if catalog::has_switch(&cat) {
                info.switches.insert(inst.clone());
            }
        }
        for (key, r) in &scene.regions {
            info.regions.insert(
                key.clone(),
                RegionInfo {
                    target: r.target.clone(),
                    on_workspace: WORKSPACES.contains(&r.target.as_str()),
                    enclosed_by: enclosed.get(key).cloned(),
                },
            );
        }
        if let Some(ws) = scene.workspace() {
            let key = format!("{ws}_table_region");
            info.regions.entry(key.clone()).or_insert(RegionInfo {
                target: ws.to_string(),
                on_workspace: true,
                enclosed_by: None,
            });
            info.table_region = Some(key);
        }
        info
    }

    /// Whether `name` is a movable object.
    pub fn is_object(&self, name: &str) -> bool {
        self.objects.iter().any(|o| o == name)
    }

    /// Whether `name` is known at all (object, fixture, region or part).
    pub fn knows(&self, name: &str) -> bool {
        self.categories.contains_key(name)
            || self.regions.contains_key(name)
            || self.parts.contains_key(name)
    }

    /// Adds a region the BDDL does not declare: the site `region` of the scene instance `owner`
    /// (RoboCerebraBench goals name such sites, which its evaluator finds in the simulator).
    pub fn imply_region(&mut self, region: &str, owner: &str) {
        let category = self.categories.get(owner).cloned().unwrap_or_default();
        let enclosed_by = enclosures(owner, &category)
            .find(|(r, _)| r == region)
            .map(|(_, part)| part);
        self.regions
            .entry(region.to_string())
            .or_insert(RegionInfo {
                target: owner.to_string(),
                on_workspace: false,
                enclosed_by,
            });
    }

    /// The scene instance a name like `<instance>_<site>` belongs to (the longest instance that
    /// prefixes it), for sites the BDDL does not declare as regions.
    pub fn site_owner(&self, name: &str) -> Option<String> {
        self.categories
            .keys()
            .filter(|i| {
                name.strip_prefix(i.as_str())
                    .and_then(|r| r.strip_prefix('_'))
                    .is_some_and(|site| !site.is_empty())
            })
            .max_by_key(|i| i.len())
            .cloned()
    }

    /// The parts an instance owns, in name order.
    pub fn parts_of(&self, inst: &str) -> Vec<&str> {
        self.parts
            .iter()
            .filter(|(_, o)| o.as_str() == inst)
            .map(|(p, _)| p.as_str())
            .collect()
    }

    /// Workspace regions (table zones), excluding the whole-table region.
    pub fn workspace_regions(&self) -> Vec<&str> {
        self.regions
            .iter()
            .filter(|(k, r)| r.on_workspace && Some(k.as_str()) != self.table_region.as_deref())
            .map(|(k, _)| k.as_str())
            .collect()
    }

    /// Whether a region `r` satisfies a target `b` (equal, the whole-table region, or a site of `b`).
    pub fn region_matches(&self, r: &str, b: &str) -> bool {
        if r == b {
            return true;
        }
        if self.table_region.as_deref() == Some(b) {
            return self.regions.get(r).is_some_and(|i| i.on_workspace);
        }
        self.regions.get(r).is_some_and(|i| i.target == b)
    }
}

/// The discrete state of a symbolic episode.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct WorldState {
    /// Location of every movable object the state knows.
    pub objects: BTreeMap<String, Loc>,
    /// Open (`true`) or closed state of every part.
    pub open: BTreeMap<String, bool>,
    /// On (`true`) or off state of every switch.
    pub switches: BTreeMap<String, bool>,
    /// The object in the gripper.
    pub held: Option<String>,
    /// The held object has been lifted high (`up`).
    pub lifted: bool,
    /// `(source, target)` pairs poured so far.
    pub poured: BTreeSet<(String, String)>,
}

impl WorldState {
    /// The state described by the BDDL `:init` atoms.
    ///
    /// # Errors
    /// [`SceneError`] naming the line of an atom that mentions an unknown name, and unplaced objects.
    pub fn from_scene(scene: &Scene, info: &SceneInfo) -> Result<WorldState, SceneError> {
        let mut s = WorldState::default();
        for p in info.parts.keys() {
            s.open.insert(p.clone(), false);
        }
        for sw in &info.switches {
            s.switches.insert(sw.clone(), false);
        }
        for atom in &scene.init {
            let w = &atom.words;
            let err = |m: String| SceneError::Init {
                line: atom.line,
                message: m,
            };
            match (w[0].as_str(), w.len()) {
                ("on" | "in", 3) => {
                    let (x, y) = (&w[1], &w[2]);
                    if info.is_object(x) {
                        let loc = if info.regions.contains_key(y) {
                            Loc::Region(y.clone())
                        } else if info.is_object(y) {
                            Loc::On(y.clone())
                        } else if let Some(site) = fixture_surface(info, y) {
                            Loc::Region(site)
                        } else {
                            return Err(err(format!("'{y}' is not a declared region or object")));
                        };
                        s.objects.insert(x.clone(), loc);
                    } else if !info.categories.contains_key(x) {
                        return Err(err(format!(
                            "'{x}' is not declared in :objects or :fixtures"
                        )));
                    }
                }
                ("open" | "close", 2) => {
                    let v = w[0] == "open";
                    let parts: Vec<String> = if info.parts.contains_key(&w[1]) {
                        vec![w[1].clone()]
                    } else {
                        info.parts_of(&w[1])
                            .into_iter()
                            .map(str::to_string)
                            .collect()
                    };
                    if parts.is_empty() {
                        return Err(err(format!("'{}' has no door or drawer", w[1])));
                    }
                    for p in parts {
                        s.open.insert(p, v);
                    }
                }
                ("turnon" | "turnoff", 2) => {
                    if !info.switches.contains(&w[1]) {
                        return Err(err(format!("'{}' has no switch", w[1])));
                    }
                    s.switches.insert(w[1].clone(), w[0] == "turnon");
                }
                _ => return Err(err(format!("unsupported :init atom ({})", w.join(" ")))),
            }
        }
        if let Some(o) = info.objects.iter().find(|o| !s.objects.contains_key(*o)) {
            return Err(SceneError::Unplaced(o.clone()));
        }
        Ok(s)
    }

    /// The region an object is in, following what it stands on; `None` when held or unknown.
    pub fn region_of(&self, obj: &str) -> Option<&str> {
        let mut cur = obj;
        for _ in 0..32 {
            match self.objects.get(cur)? {
                Loc::Region(r) => return Some(r),
                Loc::On(o) => cur = o,
                Loc::Held => return None,
            }
        }
        None
    }

    /// Whether a region is hidden inside a closed part.
    pub fn region_hidden(&self, info: &SceneInfo, region: &str) -> bool {
        info.regions
            .get(region)
            .and_then(|r| r.enclosed_by.as_ref())
            .is_some_and(|p| !self.open.get(p).copied().unwrap_or(false))
    }

    /// Whether an object can be seen: not inside a closed container (directly or under what it stands on).
    pub fn visible(&self, info: &SceneInfo, obj: &str) -> bool {
        let mut cur = obj;
        for _ in 0..32 {
            match self.objects.get(cur) {
                None => return false,
                Some(Loc::Held) => return true,
                Some(Loc::Region(r)) => return !self.region_hidden(info, r),
                Some(Loc::On(o)) => cur = o,
            }
        }
        false
    }

    /// The object standing directly on `obj`, if any.
    pub fn on_top_of(&self, obj: &str) -> Option<&str> {
        self.objects.iter().find_map(|(k, l)| match l {
            Loc::On(o) if o == obj => Some(k.as_str()),
            _ => None,
        })
    }

    /// Evaluates a predicate. Names the state does not know make it false.
    pub fn eval(&self, info: &SceneInfo, p: &Predicate) -> bool {
        match p {
            Predicate::True => true,
            Predicate::False => false,
            Predicate::Pick(a) => self.held.as_deref() == Some(a),
            Predicate::Up(a) => self.held.as_deref() == Some(a) && self.lifted,
            // Poured, or set into the target: RoboCerebraBench writes "place the cream cheese into
            // the white bowl" as `pour cream_cheese_1 white_bowl_1`, which its geometric check
            // credits as the object comes over the bowl.
            Predicate::Pour(a, b) => {
                self.poured.contains(&(a.clone(), b.clone()))
                    || match self.objects.get(a) {
                        Some(Loc::On(o)) => o == b,
                        Some(Loc::Region(r)) => info.regions.get(r).is_some_and(|i| i.target == *b),
                        _ => false,
                    }
            }
            Predicate::On(a, b) => match self.objects.get(a) {
                Some(Loc::On(o)) if info.is_object(b) => o == b,
                Some(Loc::Region(r)) if !info.is_object(b) => info.region_matches(r, b),
                _ => false,
            },
            Predicate::In(a, b) => {
                if info.is_object(b) {
                    let mut cur = a.as_str();
                    for _ in 0..32 {
                        match self.objects.get(cur) {
                            Some(Loc::On(o)) if o == b => return true,
                            Some(Loc::On(o)) => cur = o,
                            _ => return false,
                        }
                    }
                    false
                } else {
                    self.region_of(a).is_some_and(|r| info.region_matches(r, b))
                }
            }
            Predicate::Open(x) => match self.open.get(x) {
                Some(v) => *v,
                None => info
                    .parts_of(x)
                    .iter()
                    .any(|p| self.open.get(*p) == Some(&true)),
            },
            Predicate::Close(x) => match self.open.get(x) {
                Some(v) => !*v,
                None => {
                    let ps = info.parts_of(x);
                    !ps.is_empty() && ps.iter().all(|p| self.open.get(*p) == Some(&false))
                }
            },
            Predicate::TurnOn(x) => self.switches.get(x) == Some(&true),
            Predicate::TurnOff(x) => self.switches.get(x) == Some(&false),
        }
    }

    /// Applies a skill: checks its preconditions and, when they hold, changes the state.
    ///
    /// # Errors
    /// [`SkillError`] when a precondition fails; the state is then unchanged.
    pub fn apply(&mut self, info: &SceneInfo, skill: &Skill) -> Result<(), SkillError> {
        let obj = skill.object();
        if !info.knows(obj) {
            return Err(SkillError::Unknown(obj.to_string()));
        }
        if let Some(t) = skill.target()
            && !info.knows(t)
        {
            return Err(SkillError::Unknown(t.to_string()));
        }
        match skill.action {
            ActionType::Pick => {
                self.need_movable_visible(info, obj)?;
                if let Some(h) = &self.held {
                    return Err(SkillError::HandFull(h.clone()));
                }
                if let Some(top) = self.on_top_of(obj) {
                    return Err(SkillError::NotClear(obj.into(), top.into()));
                }
                self.objects.insert(obj.to_string(), Loc::Held);
                self.held = Some(obj.to_string());
                self.lifted = false;
            }
            ActionType::PlaceOn | ActionType::PlaceIn | ActionType::Stack => {
                self.need_held(obj)?;
                let t = skill.target().unwrap_or_default();
                if t == obj {
                    return Err(SkillError::SelfTarget(obj.into()));
                }
                let loc = if info.is_object(t) {
                    self.need_movable_visible(info, t)?;
                    // A bowl, plate, basket, tray or rack takes several things; a box or a can
                    // takes one.
                    let holds_several = info
                        .categories
                        .get(t)
                        .is_some_and(|c| catalog::holds_several(c));
                    if let Some(top) = self.on_top_of(t)
                        && !holds_several
                    {
                        return Err(SkillError::NotClear(t.into(), top.into()));
                    }
                    Loc::On(t.to_string())
                } else if skill.action == ActionType::Stack {
                    return Err(SkillError::NotMovable(t.into()));
                } else {
                    let r = self.place_region(info, t)?;
                    Loc::Region(r)
                };
                self.objects.insert(obj.to_string(), loc);
                self.held = None;
                self.lifted = false;
            }
            ActionType::Open | ActionType::Close => {
                let want = skill.action == ActionType::Open;
                let part = self.single_part(info, obj)?;
                if let Some(h) = &self.held {
                    return Err(SkillError::HandFull(h.clone()));
                }
                if self.open.get(&part) == Some(&want) {
                    return Err(SkillError::AlreadyThere(
                        obj.into(),
                        if want { "open" } else { "closed" },
                    ));
                }
                self.open.insert(part, want);
            }
            ActionType::TurnOn | ActionType::TurnOff => {
                let want = skill.action == ActionType::TurnOn;
                if !info.switches.contains(obj) {
                    return Err(SkillError::NotSwitchable(obj.into()));
                }
                if let Some(h) = &self.held {
                    return Err(SkillError::HandFull(h.clone()));
                }
                if self.switches.get(obj) == Some(&want) {
                    return Err(SkillError::AlreadyThere(
                        obj.into(),
                        if want { "on" } else { "off" },
                    ));
                }
                self.switches.insert(obj.to_string(), want);
            }
            ActionType::Pour => {
                self.need_held(obj)?;
                let cat = info.categories.get(obj).map(String::as_str).unwrap_or("");
                if !catalog::can_pour(cat) {
                    return Err(SkillError::CannotPour(obj.into()));
                }
                let t = skill.target().unwrap_or_default();
                if t == obj {
                    return Err(SkillError::SelfTarget(obj.into()));
                }
                if info.is_object(t) {
                    if !self.visible(info, t) {
                        return Err(SkillError::NotVisible(t.into()));
                    }
                } else {
                    self.place_region(info, t)?;
                }
                self.poured.insert((obj.to_string(), t.to_string()));
            }
            ActionType::Push | ActionType::Pull => {
                self.need_movable_visible(info, obj)?;
                if let Some(h) = &self.held {
                    return Err(SkillError::HandFull(h.clone()));
                }
                let here = match self.objects.get(obj) {
                    Some(Loc::Region(r)) if info.regions.get(r).is_some_and(|i| i.on_workspace) => {
                        r
                    }
                    _ => return Err(SkillError::NotOnWorkspace(obj.into())),
                };
                let _ = here;
                let t = skill.target().unwrap_or_default();
                if !info.regions.get(t).is_some_and(|i| i.on_workspace) {
                    return Err(SkillError::NotOnWorkspace(t.into()));
                }
                self.objects
                    .insert(obj.to_string(), Loc::Region(t.to_string()));
            }
            ActionType::Lift => {
                self.need_held(obj)?;
                if self.lifted {
                    return Err(SkillError::AlreadyThere(obj.into(), "lifted"));
                }
                self.lifted = true;
            }
        }
        Ok(())
    }

    fn need_movable_visible(&self, info: &SceneInfo, obj: &str) -> Result<(), SkillError> {
        if !info.is_object(obj) {
            return Err(SkillError::NotMovable(obj.into()));
        }
        if !self.visible(info, obj) {
            return Err(SkillError::NotVisible(obj.into()));
        }
        Ok(())
    }

    fn need_held(&self, obj: &str) -> Result<(), SkillError> {
        if self.held.as_deref() != Some(obj) {
            return Err(SkillError::NotHeld(obj.into()));
        }
        Ok(())
    }

    fn place_region(&self, info: &SceneInfo, t: &str) -> Result<String, SkillError> {
        let r = if info.regions.contains_key(t) {
            t.to_string()
        } else if let Some(s) = fixture_surface(info, t) {
            s
        } else {
            return Err(SkillError::NotAPlace(t.into()));
        };
        if self.region_hidden(info, &r) {
            return Err(SkillError::Inaccessible(r));
        }
        Ok(r)
    }

    fn single_part(&self, info: &SceneInfo, name: &str) -> Result<String, SkillError> {
        if info.parts.contains_key(name) {
            return Ok(name.to_string());
        }
        match info.parts_of(name).as_slice() {
            [one] => Ok(one.to_string()),
            _ => Err(SkillError::NotOpenable(name.into())),
        }
    }

    /// Moves an object somewhere without the robot (a disturbance or a scene event). A held object
    /// is dropped from the gripper; objects standing on it move with it.
    pub fn displace(&mut self, obj: &str, to: Loc) {
        if self.held.as_deref() == Some(obj) {
            self.held = None;
            self.lifted = false;
        }
        self.objects.insert(obj.to_string(), to);
    }
}

/// The surface region of a fixture named as a target (`wooden_cabinet_1` → `wooden_cabinet_1_top_side`).
fn fixture_surface(info: &SceneInfo, name: &str) -> Option<String> {
    if !info.categories.contains_key(name) || info.is_object(name) {
        return None;
    }
    ["top_side", "cook_region", "contain_region", "top_region"]
        .iter()
        .map(|s| format!("{name}_{s}"))
        .find(|k| info.regions.contains_key(k))
}

/// What a planner can see of a symbolic state: visible objects and where they are, the parts and
/// switches of fixtures (always visible), and the gripper. Objects inside closed containers are absent.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct View {
    /// Visible movable objects and their locations.
    pub objects: BTreeMap<String, Loc>,
    /// Every part's open state.
    pub open: BTreeMap<String, bool>,
    /// Every switch's state.
    pub switches: BTreeMap<String, bool>,
    /// The held object.
    pub held: Option<String>,
    /// Pours seen so far (they leave visible traces).
    pub poured: BTreeSet<(String, String)>,
}

impl View {
    /// The view of `state`.
    pub fn of(info: &SceneInfo, state: &WorldState) -> View {
        View {
            objects: state
                .objects
                .iter()
                .filter(|(k, _)| state.visible(info, k))
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
            open: state.open.clone(),
            switches: state.switches.clone(),
            held: state.held.clone(),
            poured: state.poured.clone(),
        }
    }

    /// A state holding only what the view shows (for evaluating predicates on beliefs).
    pub fn to_state(&self) -> WorldState {
        WorldState {
            objects: self.objects.clone(),
            open: self.open.clone(),
            switches: self.switches.clone(),
            held: self.held.clone(),
            lifted: false,
            poured: self.poured.clone(),
        }
    }

    /// A compact text rendering for language models, one fact a line.
    pub fn describe(&self) -> String {
        let mut out = String::new();
        for (o, l) in &self.objects {
            let at = match l {
                Loc::Region(r) => format!("in/on region {r}"),
                Loc::On(x) => format!("on {x}"),
                Loc::Held => "in the gripper".into(),
            };
            out.push_str(&format!("- {o}: {at}\n"));
        }
        for (p, v) in &self.open {
            out.push_str(&format!("- {p}: {}\n", if *v { "open" } else { "closed" }));
        }
        for (s, v) in &self.switches {
            out.push_str(&format!("- {s}: {}\n", if *v { "on" } else { "off" }));
        }
        out.push_str(&format!(
            "- gripper: {}\n",
            self.held.as_deref().unwrap_or("empty")
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "(define (problem LIBERO_Kitchen_Tabletop_Manipulation)
  (:regions
    (a_region (:target kitchen_table))
    (b_region (:target kitchen_table))
    (cabinet_region (:target kitchen_table))
    (top_region (:target wooden_cabinet_1))
    (middle_region (:target wooden_cabinet_1))
    (bottom_region (:target wooden_cabinet_1))
    (top_side (:target wooden_cabinet_1))
    (cook_region (:target flat_stove_1)))
  (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet flat_stove_1 - flat_stove)
  (:objects ketchup_1 - ketchup akita_black_bowl_1 - akita_black_bowl plate_1 - plate)
  (:init (On plate_1 kitchen_table_a_region) (On akita_black_bowl_1 plate_1)
         (In ketchup_1 wooden_cabinet_1_middle_region)
         (On wooden_cabinet_1 kitchen_table_cabinet_region)))";

    fn world() -> (SceneInfo, WorldState) {
        let scene = Scene::parse(SRC).unwrap();
        let info = SceneInfo::new(&scene);
        let state = WorldState::from_scene(&scene, &info).unwrap();
        (info, state)
    }

    fn sk(s: &str) -> Skill {
        Skill::parse(s).unwrap()
    }

    #[test]
    fn hidden_objects_need_opening() {
        let (info, mut s) = world();
        assert!(!s.visible(&info, "ketchup_1"));
        assert!(!View::of(&info, &s).objects.contains_key("ketchup_1"));
        assert_eq!(
            s.apply(&info, &sk("pick(ketchup_1)")),
            Err(SkillError::NotVisible("ketchup_1".into()))
        );
        s.apply(&info, &sk("open(wooden_cabinet_1_middle_region)"))
            .unwrap();
        assert!(s.eval(&info, &Predicate::Open("wooden_cabinet_1".into())));
        assert!(!s.eval(&info, &Predicate::Close("wooden_cabinet_1".into())));
        s.apply(&info, &sk("pick(ketchup_1)")).unwrap();
        assert!(s.eval(&info, &Predicate::Pick("ketchup_1".into())));
        s.apply(&info, &sk("place_on(ketchup_1, wooden_cabinet_1)"))
            .unwrap();
        assert!(s.eval(
            &info,
            &Predicate::On("ketchup_1".into(), "wooden_cabinet_1_top_side".into())
        ));
    }

    #[test]
    fn stacks_and_table_region() {
        let (info, mut s) = world();
        let bowl_on_plate = Predicate::On("akita_black_bowl_1".into(), "plate_1".into());
        assert!(s.eval(&info, &bowl_on_plate));
        assert!(s.eval(
            &info,
            &Predicate::In(
                "akita_black_bowl_1".into(),
                "kitchen_table_table_region".into()
            )
        ));
        assert!(matches!(
            s.apply(&info, &sk("pick(plate_1)")),
            Err(SkillError::NotClear(..))
        ));
        s.apply(&info, &sk("pick(akita_black_bowl_1)")).unwrap();
        assert!(matches!(
            s.apply(&info, &sk("pick(plate_1)")),
            Err(SkillError::HandFull(_))
        ));
        assert!(matches!(
            s.apply(
                &info,
                &sk("place_in(akita_black_bowl_1, wooden_cabinet_1_top_region)")
            ),
            Err(SkillError::Inaccessible(_))
        ));
        s.apply(&info, &sk("lift(akita_black_bowl_1)")).unwrap();
        assert!(s.eval(&info, &Predicate::Up("akita_black_bowl_1".into())));
        s.apply(&info, &sk("pour(akita_black_bowl_1, plate_1)"))
            .unwrap();
        s.apply(
            &info,
            &sk("place_on(akita_black_bowl_1, kitchen_table_b_region)"),
        )
        .unwrap();
        s.apply(&info, &sk("push(plate_1, kitchen_table_b_region)"))
            .unwrap();
        assert!(s.eval(
            &info,
            &Predicate::Pour("akita_black_bowl_1".into(), "plate_1".into())
        ));
        s.apply(&info, &sk("turn_on(flat_stove_1)")).unwrap();
        assert!(s.eval(&info, &Predicate::TurnOn("flat_stove_1".into())));
        assert!(matches!(
            s.apply(&info, &sk("turn_on(flat_stove_1)")),
            Err(SkillError::AlreadyThere(..))
        ));
        assert!(matches!(
            s.apply(&info, &sk("open(wooden_cabinet_1)")),
            Err(SkillError::NotOpenable(_))
        ));
    }

    #[test]
    fn failed_skills_leave_state_unchanged() {
        let (info, mut s) = world();
        let before = s.clone();
        for bad in [
            "pick(nothing_1)",
            "stack(plate_1, plate_1)",
            "close(wooden_cabinet_1_top_region)",
        ] {
            assert!(s.apply(&info, &sk(bad)).is_err(), "{bad}");
        }
        assert_eq!(s, before);
    }

    #[test]
    fn init_errors_name_the_line() {
        let src = SRC.replace(
            "(On plate_1 kitchen_table_a_region)",
            "(On plate_1 nowhere)",
        );
        let scene = Scene::parse(&src).unwrap();
        let info = SceneInfo::new(&scene);
        let e = WorldState::from_scene(&scene, &info).unwrap_err();
        assert!(e.to_string().starts_with("line 13:"), "{e}");
        assert!(e.to_string().contains("nowhere"), "{e}");
    }
}
