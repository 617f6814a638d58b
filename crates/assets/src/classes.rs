//! Hand-written class knowledge: what LIBERO's Python classes say and no asset file does.
//!
//! One row per category: its LIBERO class, family, file rule, sampler rotation, articulation thresholds,
//! affordances and the section files usually put it in. Everything that a file can tell (sites, joints,
//! joint ranges, placement offsets) is read from the file instead (see [`crate::mjcf`]).

use serde::Serialize;

/// Where a category's model comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AssetKind {
    /// HOPE grocery objects, `assets/stable_hope_objects/<name>/<name>.xml`.
    Hope,
    /// Google scanned objects, `assets/stable_scanned_objects/<name>/<name>.xml`.
    Scanned,
    /// Turbosquid models, `assets/turbosquid_objects/<name>/<name>.xml`.
    Turbosquid,
    /// Articulated fixtures, `assets/articulated_objects/<name>.xml`.
    Articulated,
    /// A workspace the scene is built on; its geometry is part of the arena's scene XML.
    Workspace,
}

impl AssetKind {
    /// The asset-tree folder of the family (`None` for workspaces).
    pub fn family_dir(self) -> Option<&'static str> {
        match self {
            AssetKind::Hope => Some("stable_hope_objects"),
            AssetKind::Scanned => Some("stable_scanned_objects"),
            AssetKind::Turbosquid => Some("turbosquid_objects"),
            AssetKind::Articulated => Some("articulated_objects"),
            AssetKind::Workspace => None,
        }
    }

    /// Lower-case name, as serialized.
    pub fn as_str(self) -> &'static str {
        match self {
            AssetKind::Hope => "hope",
            AssetKind::Scanned => "scanned",
            AssetKind::Turbosquid => "turbosquid",
            AssetKind::Articulated => "articulated",
            AssetKind::Workspace => "workspace",
        }
    }
}

/// What a category affords to skills and planners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Affordance {
    /// Small and movable: can be picked up by the Panda gripper.
    Graspable,
    /// Other objects can be put in it (a bowl, basket, drawer, microwave).
    Container,
    /// Has a door or drawers: `open` / `close` apply.
    Openable,
    /// Can be turned on and off: `turnon` / `turnoff` apply.
    Switchable,
    /// Holds something that can be poured out: a liquid or sauce, or what a bowl or mug holds.
    Pourable,
    /// Other objects can be put on it (a plate, table, cabinet top).
    Surface,
}

impl Affordance {
    /// Lower-case name, as serialized.
    pub fn as_str(self) -> &'static str {
        match self {
            Affordance::Graspable => "graspable",
            Affordance::Container => "container",
            Affordance::Openable => "openable",
            Affordance::Switchable => "switchable",
            Affordance::Pourable => "pourable",
            Affordance::Surface => "surface",
        }
    }
}

/// The BDDL section LIBERO and RoboCerebra files put a category in. Descriptive only: LIBERO makes whatever
/// is under `:objects` movable (a free joint) and whatever is under `:fixtures` static, whatever its class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Section {
    /// Usually under `:objects` (movable).
    Objects,
    /// Usually under `:fixtures` (static, placed with the region's yaw).
    Fixtures,
    /// Seen in both (e.g. `basket`: an object in LIBERO, a fixture in RoboCerebra scenes).
    Both,
}

impl Section {
    /// Lower-case name, as serialized.
    pub fn as_str(self) -> &'static str {
        match self {
            Section::Objects => "objects",
            Section::Fixtures => "fixtures",
            Section::Both => "both",
        }
    }
}

/// A rotation axis of LIBERO's placement samplers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// `"x"`, `"y"` or `"z"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// One sampled rotation: an angle drawn uniformly from `range` (radians) about `axis`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisRotation {
    /// The axis.
    pub axis: Axis,
    /// `[lo, hi]`, radians.
    pub range: [f64; 2],
}

/// The rotation LIBERO's samplers give a *movable* object of this class (`rotation`, `rotation_axis`).
///
/// Beware LIBERO's convention (docs/libero.md §5.2): the movable-object samplers build an **xyzw**
/// quaternion and write it unchanged into MuJoCo's **wxyz** free-joint slots, so the stored orientation is
/// not the rotation declared here. Fixtures ignore this and use the region's `:yaw_rotation` about z.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Rotation {
    /// One axis (`rotation=(lo, hi)`, `rotation_axis=a`).
    Single {
        /// The axis and angle range.
        #[serde(flatten)]
        rotation: AxisRotation,
    },
    /// A dict rotation (`{x: (…), z: (…)}`): the per-axis quaternions are composed in this order.
    Composed {
        /// The steps, in composition order.
        steps: Vec<AxisRotation>,
    },
}

impl Rotation {
    /// The steps, one for a single-axis rotation.
    pub fn steps(&self) -> Vec<AxisRotation> {
        match self {
            Rotation::Single { rotation } => vec![*rotation],
            Rotation::Composed { steps } => steps.clone(),
        }
    }
}

/// A comparison of a joint's scalar qpos against a threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cmp {
    /// `q < value`.
    Lt,
    /// `q <= value`.
    Le,
    /// `q > value`.
    Gt,
    /// `q >= value`.
    Ge,
}

/// One of LIBERO's articulation tests: `q <cmp> value`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointTest {
    /// The comparison.
    pub cmp: Cmp,
    /// The threshold (radians or metres, like the joint).
    pub value: f64,
}

impl JointTest {
    /// Whether joint position `q` passes.
    pub fn holds(&self, q: f64) -> bool {
        match self.cmp {
            Cmp::Lt => q < self.value,
            Cmp::Le => q <= self.value,
            Cmp::Gt => q > self.value,
            Cmp::Ge => q >= self.value,
        }
    }
}

impl std::fmt::Display for JointTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let op = match self.cmp {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
        };
        write!(f, "q {op} {}", self.value)
    }
}

/// LIBERO's articulation model of a class (`objects/articulated_objects.py`, docs/libero.md §2.3).
///
/// Predicates combine the per-joint tests over all the object's (or region's) joints: `open` and `turnon`
/// hold when ANY joint passes, `close` and `turnoff` when ALL do. The `*_init` ranges are what `(:init)`
/// atoms such as `(Open x)` sample joint positions from, uniformly.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum Articulation {
    /// Doors and drawers: `open` / `close`.
    OpenClose {
        /// Per-joint test for open.
        open: JointTest,
        /// Per-joint test for closed.
        close: JointTest,
        /// `(Open x)` init range.
        open_init: [f64; 2],
        /// `(Close x)` init range.
        close_init: [f64; 2],
    },
    /// Knobs and buttons: `turnon` / `turnoff`.
    OnOff {
        /// Per-joint test for on.
        on: JointTest,
        /// Per-joint test for off.
        off: JointTest,
        /// `(TurnOn x)` init range.
        on_init: [f64; 2],
        /// `(TurnOff x)` init range.
        off_init: [f64; 2],
    },
    /// LIBERO has a class with joints but raises on every articulation predicate
    /// (`SlideCabinet`, `Window`, `Faucet`, `BasinFaucet`).
    Unimplemented,
}

impl Articulation {
    /// `open(x)`: ANY joint open. `None` when the model has no open/close predicate.
    pub fn is_open(&self, qpos: &[f64]) -> Option<bool> {
        match self {
            Articulation::OpenClose { open, .. } => Some(qpos.iter().any(|&q| open.holds(q))),
            _ => None,
        }
    }

    /// `close(x)`: ALL joints closed (true for no joints, like Python's `all([])`). `None` when the model has
    /// no open/close predicate.
    pub fn is_closed(&self, qpos: &[f64]) -> Option<bool> {
        match self {
            Articulation::OpenClose { close, .. } => Some(qpos.iter().all(|&q| close.holds(q))),
            _ => None,
        }
    }

    /// `turnon(x)`: ANY joint on. `None` when the model has no on/off predicate.
    pub fn is_on(&self, qpos: &[f64]) -> Option<bool> {
        match self {
            Articulation::OnOff { on, .. } => Some(qpos.iter().any(|&q| on.holds(q))),
            _ => None,
        }
    }

    /// `turnoff(x)`: ALL joints off. `None` when the model has no on/off predicate.
    pub fn is_off(&self, qpos: &[f64]) -> Option<bool> {
        match self {
            Articulation::OnOff { off, .. } => Some(qpos.iter().all(|&q| off.holds(q))),
            _ => None,
        }
    }
}

/// Where a category's model file is, relative to LIBERO's asset tree.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FileRule {
    /// LIBERO's rule: `<family>/<name>/<name>.xml`, or `articulated_objects/<name>.xml`.
    Standard,
    /// The class loads another asset folder's model (`rack` → `simple_rack`), in the same family.
    Named(&'static str),
    /// A scene XML under `scenes/` (workspaces).
    Scene(&'static str),
    /// Registered in LIBERO, but no asset was ever shipped.
    Unavailable(&'static str),
}

/// Sampler rotations, written as LIBERO's classes write them.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Rot {
    /// `rotation=(lo, hi)`, `rotation_axis=axis`.
    One(Axis, f64, f64),
    /// `rotation={x: (π/2, π/2), z: (π/2, π/2)}`.
    XzHalfPi,
    /// Workspaces are not placed.
    NotPlaced,
}

/// One row of the class table.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ClassSpec {
    /// BDDL category.
    pub name: &'static str,
    /// LIBERO's Python class (arena class for workspaces).
    pub class: &'static str,
    pub kind: AssetKind,
    pub file: FileRule,
    pub rot: Rot,
    pub articulation: Option<Art>,
    pub affordances: &'static [Affordance],
    pub section: Section,
    /// Other names that resolve to this entry (instance names used as categories in some files).
    pub aliases: &'static [&'static str],
    /// LIBERO problem classes that build this workspace (empty for models).
    pub problems: &'static [&'static str],
}

/// Articulation rows, named after LIBERO's classes.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Art {
    Microwave,
    DrawerCabinet,
    ShortCabinet,
    ShortFridge,
    FlatStove,
    Unimplemented,
}

/// A door or drawer of an articulated class, as the symbolic world opens and closes it.
///
/// LIBERO's `Open`/`Close` predicates name either a region of the instance (a drawer:
/// `wooden_cabinet_1_top_region`) or the instance itself (a door: `microwave_1`). A closed part hides
/// the region sites it encloses: objects in them are neither visible nor reachable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct OpenablePart {
    /// The region site the predicate names (`top_region`), or `None` for the instance itself (a door).
    pub site: Option<&'static str>,
    /// The region sites the part encloses when closed (site names, without the instance prefix).
    pub encloses: &'static [&'static str],
}

const DRAWERS: &[OpenablePart] = &[
    OpenablePart {
        site: Some("top_region"),
        encloses: &["top_region"],
    },
    OpenablePart {
        site: Some("middle_region"),
        encloses: &["middle_region"],
    },
    OpenablePart {
        site: Some("bottom_region"),
        encloses: &["bottom_region"],
    },
];

impl Art {
    /// The doors and drawers of the class (empty for switches and unimplemented models).
    pub(crate) fn parts(self) -> &'static [OpenablePart] {
        match self {
            Art::DrawerCabinet | Art::ShortCabinet => DRAWERS,
            Art::Microwave => &[OpenablePart {
                site: None,
                encloses: &["heating_region"],
            }],
            Art::ShortFridge => &[OpenablePart {
                site: None,
                encloses: &["upper_region", "middle_region", "lower_region"],
            }],
            Art::FlatStove | Art::Unimplemented => &[],
        }
    }

    pub(crate) fn model(self) -> Articulation {
        let t = |cmp, value| JointTest { cmp, value };
        match self {
            Art::Microwave => Articulation::OpenClose {
                open: t(Cmp::Lt, -1.3),
                close: t(Cmp::Gt, -0.005),
                open_init: [-2.094, -1.3],
                close_init: [-0.005, 0.0],
            },
            Art::DrawerCabinet => Articulation::OpenClose {
                open: t(Cmp::Lt, -0.14),
                close: t(Cmp::Gt, 0.0),
                open_init: [-0.16, -0.14],
                close_init: [0.0, 0.005],
            },
            Art::ShortCabinet => Articulation::OpenClose {
                open: t(Cmp::Gt, 0.10),
                close: t(Cmp::Lt, 0.0),
                open_init: [0.10, 0.16],
                close_init: [-0.005, 0.0],
            },
            Art::ShortFridge => Articulation::OpenClose {
                open: t(Cmp::Gt, 2.0),
                close: t(Cmp::Lt, 0.0),
                open_init: [2.0, 2.7],
                close_init: [-0.005, 0.0],
            },
            Art::FlatStove => Articulation::OnOff {
                on: t(Cmp::Ge, 0.5),
                off: t(Cmp::Lt, 0.0),
                on_init: [0.5, 2.1],
                off_init: [-0.005, 0.0],
            },
            Art::Unimplemented => Articulation::Unimplemented,
        }
    }
}

impl Rot {
    pub(crate) fn rotation(self) -> Option<Rotation> {
        match self {
            Rot::One(axis, lo, hi) => Some(Rotation::Single {
                rotation: AxisRotation {
                    axis,
                    range: [lo, hi],
                },
            }),
            Rot::XzHalfPi => Some(Rotation::Composed {
                steps: vec![
                    AxisRotation {
                        axis: Axis::X,
                        range: [HALF_PI, HALF_PI],
                    },
                    AxisRotation {
                        axis: Axis::Z,
                        range: [HALF_PI, HALF_PI],
                    },
                ],
            }),
            Rot::NotPlaced => None,
        }
    }
}

const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;
const QUARTER_PI: f64 = std::f64::consts::FRAC_PI_4;

use Affordance::{Container, Graspable, Openable, Pourable, Surface, Switchable};
use AssetKind::{Articulated, Hope, Scanned, Turbosquid, Workspace};
use Axis::{X, Y, Z};
use Section::{Both, Fixtures, Objects};

/// Default rotations per family (docs/libero.md §3.1).
const HOPE_ROT: Rot = Rot::One(X, HALF_PI, HALF_PI);
const SCANNED_ROT: Rot = Rot::One(X, HALF_PI, HALF_PI);
const TURBO_ROT: Rot = Rot::One(X, 0.0, 0.0);
const ARTIC_ROT: Rot = Rot::One(X, QUARTER_PI, HALF_PI);

const NO_HOPE_ASSET: &str = "registered in LIBERO's HOPE classes, but LIBERO ships no asset for it";

const fn row(
    name: &'static str,
    class: &'static str,
    kind: AssetKind,
    rot: Rot,
    affordances: &'static [Affordance],
    section: Section,
) -> ClassSpec {
    ClassSpec {
        name,
        class,
        kind,
        file: FileRule::Standard,
        rot,
        articulation: None,
        affordances,
        section,
        aliases: &[],
        problems: &[],
    }
}

impl ClassSpec {
    /// The row with a non-standard file rule.
    const fn file(mut self, rule: FileRule) -> ClassSpec {
        self.file = rule;
        self
    }

    /// The row with an articulation model.
    const fn art(mut self, a: Art) -> ClassSpec {
        self.articulation = Some(a);
        self
    }
}

const fn workspace(
    name: &'static str,
    arena: &'static str,
    scene: &'static str,
    aliases: &'static [&'static str],
    problems: &'static [&'static str],
) -> ClassSpec {
    ClassSpec {
        name,
        class: arena,
        kind: Workspace,
        file: FileRule::Scene(scene),
        rot: Rot::NotPlaced,
        articulation: None,
        affordances: &[Surface],
        section: Fixtures,
        aliases,
        problems,
    }
}

/// The class table, one row per category: name, LIBERO class, family, sampler rotation, affordances,
/// usual section, then `.file(…)` for a non-standard file and `.art(…)` for an articulation model.
/// Order: family, then LIBERO's listing order.
#[rustfmt::skip]
pub(crate) const CLASSES: &[ClassSpec] = &[
    // --- HOPE groceries (stable_hope_objects) ---
    row("alphabet_soup",                "AlphabetSoup",              Hope,        Rot::One(Z, HALF_PI, HALF_PI),      &[Graspable],                      Objects),
    row("bbq_sauce",                    "BbqSauce",                  Hope,        HOPE_ROT,                           &[Graspable, Pourable],            Objects),
    row("butter",                       "Butter",                    Hope,        Rot::One(X, 0.0, 0.0),              &[Graspable],                      Objects),
    row("cherries",                     "Cherries",                  Hope,        HOPE_ROT,                           &[Graspable],                      Objects).file(FileRule::Unavailable(NO_HOPE_ASSET)),
    row("chocolate_pudding",            "ChocolatePudding",          Hope,        Rot::One(X, 0.0, 0.0),              &[Graspable],                      Objects),
    row("cookies",                      "Cookies",                   Hope,        HOPE_ROT,                           &[Graspable],                      Objects),
    row("corn",                         "Corn",                      Hope,        HOPE_ROT,                           &[Graspable],                      Objects).file(FileRule::Unavailable(NO_HOPE_ASSET)),
    row("cream_cheese",                 "CreamCheese",               Hope,        Rot::One(X, 0.0, 0.0),              &[Graspable],                      Objects),
    row("ketchup",                      "Ketchup",                   Hope,        Rot::XzHalfPi,                      &[Graspable, Pourable],            Objects),
    row("macaroni_and_cheese",          "MacaroniAndCheese",         Hope,        Rot::XzHalfPi,                      &[Graspable],                      Objects),
    row("mayo",                         "Mayo",                      Hope,        Rot::XzHalfPi,                      &[Graspable],                      Objects).file(FileRule::Unavailable(NO_HOPE_ASSET)),
    row("milk",                         "Milk",                      Hope,        Rot::XzHalfPi,                      &[Graspable, Pourable],            Objects),
    row("orange_juice",                 "OrangeJuice",               Hope,        Rot::XzHalfPi,                      &[Graspable, Pourable],            Objects),
    row("popcorn",                      "Popcorn",                   Hope,        Rot::One(X, 0.0, 0.0),              &[Graspable],                      Objects),
    row("salad_dressing",               "SaladDressing",             Hope,        Rot::XzHalfPi,                      &[Graspable, Pourable],            Objects),
    row("new_salad_dressing",           "NewSaladDressing",          Hope,        Rot::XzHalfPi,                      &[Graspable, Pourable],            Objects),
    row("tomato_sauce",                 "TomatoSauce",               Hope,        Rot::One(Z, HALF_PI, HALF_PI),      &[Graspable, Pourable],            Objects),
    // --- Google scanned objects (stable_scanned_objects) ---
    row("akita_black_bowl",             "AkitaBlackBowl",            Scanned,     SCANNED_ROT,                        &[Graspable, Container, Pourable], Objects),
    row("white_bowl",                   "WhiteBowl",                 Scanned,     SCANNED_ROT,                        &[Graspable, Container, Pourable], Objects),
    row("plate",                        "Plate",                     Scanned,     SCANNED_ROT,                        &[Graspable, Surface],             Objects),
    row("basket",                       "Basket",                    Scanned,     SCANNED_ROT,                        &[Graspable, Container],           Both),
    row("chefmate_8_frypan",            "Chefmate8Frypan",           Scanned,     SCANNED_ROT,                        &[Graspable, Container],           Objects),
    row("glazed_rim_porcelain_ramekin", "GlazedRimPorcelainRamekin", Scanned,     SCANNED_ROT,                        &[Graspable, Container],           Objects),
    row("rack",                         "Rack",                      Scanned,     Rot::One(X, 0.0, 0.0),              &[Graspable, Surface],             Objects).file(FileRule::Named("simple_rack")),
    // --- Turbosquid models (turbosquid_objects) ---
    row("wooden_tray",                  "WoodenTray",                Turbosquid,  TURBO_ROT,                          &[Graspable, Container],           Objects),
    row("white_storage_box",            "WhiteStorageBox",           Turbosquid,  Rot::One(Y, 0.0, 0.0),              &[Container, Surface],             Fixtures),
    row("wooden_shelf",                 "WoodenShelf",               Turbosquid,  TURBO_ROT,                          &[Container, Surface],             Fixtures),
    row("wooden_two_layer_shelf",       "WoodenTwoLayerShelf",       Turbosquid,  TURBO_ROT,                          &[Container, Surface],             Fixtures),
    row("wine_rack",                    "WineRack",                  Turbosquid,  TURBO_ROT,                          &[Container],                      Fixtures),
    row("wine_bottle",                  "WineBottle",                Turbosquid,  TURBO_ROT,                          &[Graspable, Pourable],            Objects),
    row("dining_set_group",             "DiningSetGroup",            Turbosquid,  TURBO_ROT,                          &[Surface],                        Fixtures),
    row("bowl_drainer",                 "BowlDrainer",               Turbosquid,  TURBO_ROT,                          &[Container],                      Fixtures),
    row("moka_pot",                     "MokaPot",                   Turbosquid,  TURBO_ROT,                          &[Graspable, Pourable],            Objects),
    row("black_book",                   "BlackBook",                 Turbosquid,  Rot::One(X, -HALF_PI, -QUARTER_PI), &[Graspable],                      Objects),
    row("yellow_book",                  "YellowBook",                Turbosquid,  Rot::One(X, -HALF_PI, -QUARTER_PI), &[Graspable],                      Objects),
    row("red_coffee_mug",               "RedCoffeeMug",              Turbosquid,  Rot::One(X, -HALF_PI, -HALF_PI),    &[Graspable, Container, Pourable], Objects),
    row("desk_caddy",                   "DeskCaddy",                 Turbosquid,  TURBO_ROT,                          &[Container],                      Fixtures),
    row("porcelain_mug",                "PorcelainMug",              Turbosquid,  Rot::One(X, -HALF_PI, -HALF_PI),    &[Graspable, Container, Pourable], Objects),
    row("white_yellow_mug",             "WhiteYellowMug",            Turbosquid,  Rot::One(X, -HALF_PI, -HALF_PI),    &[Graspable, Container, Pourable], Objects),
    // --- Articulated fixtures (articulated_objects) ---
    row("microwave",                    "Microwave",                 Articulated, ARTIC_ROT,                          &[Openable, Container, Surface],   Fixtures).art(Art::Microwave),
    row("slide_cabinet",                "SlideCabinet",              Articulated, ARTIC_ROT,                          &[Openable, Container],            Fixtures).art(Art::Unimplemented),
    row("window",                       "Window",                    Articulated, ARTIC_ROT,                          &[Openable],                       Fixtures).art(Art::Unimplemented),
    row("faucet",                       "Faucet",                    Articulated, ARTIC_ROT,                          &[Switchable],                     Fixtures).art(Art::Unimplemented),
    row("basin_faucet",                 "BasinFaucet",               Articulated, ARTIC_ROT,                          &[Switchable],                     Fixtures).art(Art::Unimplemented),
    row("short_cabinet",                "ShortCabinet",              Articulated, ARTIC_ROT,                          &[Openable, Container],            Fixtures).art(Art::ShortCabinet),
    row("short_fridge",                 "ShortFridge",               Articulated, ARTIC_ROT,                          &[Openable, Container],            Fixtures).art(Art::ShortFridge),
    row("wooden_cabinet",               "WoodenCabinet",             Articulated, ARTIC_ROT,                          &[Openable, Container, Surface],   Fixtures).art(Art::DrawerCabinet),
    row("white_cabinet",                "WhiteCabinet",              Articulated, ARTIC_ROT,                          &[Openable, Container, Surface],   Fixtures).art(Art::DrawerCabinet),
    row("flat_stove",                   "FlatStove",                 Articulated, Rot::One(Y, 0.0, 0.0),              &[Switchable, Surface],            Fixtures).art(Art::FlatStove),
    // --- Workspaces (arenas; the file is the arena's scene XML) ---
    workspace("table",             "TableArena",           "libero_tabletop_base_style.xml",             &["main_table"], &["libero_tabletop_manipulation"]),
    workspace("kitchen_table",     "KitchenTableArena",    "libero_kitchen_tabletop_base_style.xml",     &[],             &["libero_kitchen_tabletop_manipulation"]),
    workspace("living_room_table", "LivingRoomTableArena", "libero_living_room_tabletop_base_style.xml", &[],             &["libero_living_room_tabletop_manipulation"]),
    workspace("study_table",       "StudyTableArena",      "libero_study_base_style.xml",                &[],             &["libero_study_tabletop_manipulation"]),
    workspace("coffee_table",      "CoffeeTableArena",     "libero_coffee_table_base_style.xml",         &[],             &["libero_coffee_table_manipulation"]),
    workspace("floor",             "EmptyArena",           "libero_floor_base_style.xml",                &[],             &["libero_floor_manipulation"]),
];

/// What people call a category beyond its own name, for grounding instructions ("the stove",
/// "the wine", "the white mug"). The category's name and its trailing words (`akita_black_bowl`
/// → "black bowl", "bowl") need no entry; these are the other words: LIBERO's `:language` lines
/// and RoboCerebraBench's step strings use them.
#[rustfmt::skip]
const NOUNS: &[(&str, &[&str])] = &[
    ("bbq_sauce",           &["barbecue sauce"]),
    ("cookies",             &["cookie box", "cookie"]),
    ("cream_cheese",        &["cream cheese box"]),
    ("macaroni_and_cheese", &["macaroni", "mac and cheese"]),
    ("milk",                &["milk carton", "carton of milk"]),
    ("orange_juice",        &["juice carton", "orange juice carton"]),
    ("plate",               &["dish"]),
    ("chefmate_8_frypan",   &["frying pan", "pan", "skillet"]),
    ("wine_bottle",         &["wine"]),
    ("dining_set_group",    &["dining set"]),
    ("moka_pot",            &["moka", "coffee pot"]),
    ("red_coffee_mug",      &["red mug"]),
    ("porcelain_mug",       &["white mug"]),
    ("white_yellow_mug",    &["yellow and white mug", "white and yellow mug", "yellow white mug"]),
    ("microwave",           &["microwave oven", "oven"]),
    ("short_fridge",        &["fridge", "refrigerator"]),
    ("faucet",              &["tap"]),
    ("basin_faucet",        &["tap"]),
    ("flat_stove",          &["burner", "cooktop"]),
    // LIBERO's language calls the drawer cabinets "the drawer" and the shelf "the cabinet".
    ("wooden_cabinet",      &["drawer"]),
    ("white_cabinet",       &["drawer"]),
    ("short_cabinet",       &["drawer"]),
    ("wooden_two_layer_shelf", &["cabinet"]),
];

/// The class knowledge of one category, straight from the hand-written table: no file is read, so
/// it is available without an installation (the symbolic world uses it).
///
/// ```
/// use cerebra_assets::{Affordance, ClassInfo};
///
/// let cabinet = ClassInfo::of("wooden_cabinet").unwrap();
/// assert_eq!(cabinet.openable_parts().len(), 3);
/// assert!(ClassInfo::of("Main_Table").unwrap().affords(Affordance::Surface));
/// assert!(ClassInfo::of("moka_pot").unwrap().affords(Affordance::Pourable));
/// assert!(ClassInfo::of("flat_stove").unwrap().is_switch());
/// assert!(ClassInfo::of("no_such_thing").is_none());
/// ```
#[derive(Debug, Clone, Copy)]
pub struct ClassInfo {
    spec: &'static ClassSpec,
}

impl ClassInfo {
    /// The row of a category or alias (ASCII case-insensitive).
    pub fn of(category: &str) -> Option<ClassInfo> {
        let category = category.trim();
        CLASSES
            .iter()
            .find(|c| {
                c.name.eq_ignore_ascii_case(category)
                    || c.aliases.iter().any(|a| a.eq_ignore_ascii_case(category))
            })
            .map(|spec| ClassInfo { spec })
    }

    /// The category name.
    pub fn name(&self) -> &'static str {
        self.spec.name
    }

    /// LIBERO's Python class (the arena class for workspaces).
    pub fn class_name(&self) -> &'static str {
        self.spec.class
    }

    /// The asset family.
    pub fn kind(&self) -> AssetKind {
        self.spec.kind
    }

    /// What it affords.
    pub fn affordances(&self) -> &'static [Affordance] {
        self.spec.affordances
    }

    /// Whether it affords `a`.
    pub fn affords(&self, a: Affordance) -> bool {
        self.spec.affordances.contains(&a)
    }

    /// Whether it is a workspace (a table or the floor, part of the arena).
    pub fn is_workspace(&self) -> bool {
        self.spec.kind == Workspace
    }

    /// The model file, relative to LIBERO's asset tree with `/` separators (for workspaces, the arena's
    /// scene XML under `scenes/`); `None` when LIBERO ships no asset.
    pub fn file(&self) -> Option<String> {
        crate::catalog::file_of(self.spec).0
    }

    /// The rotation LIBERO's samplers give a movable instance (see [`Rotation`]); `None` for workspaces.
    pub fn rotation(&self) -> Option<Rotation> {
        self.spec.rot.rotation()
    }

    /// LIBERO's articulation model, when the class has joints.
    pub fn articulation(&self) -> Option<Articulation> {
        self.spec.articulation.map(Art::model)
    }

    /// The doors and drawers that `open`/`close` act on, and what each hides when closed.
    pub fn openable_parts(&self) -> &'static [OpenablePart] {
        self.spec.articulation.map_or(&[], Art::parts)
    }

    /// Other words for the category in instructions ("wine" for `wine_bottle`, "white mug" for
    /// `porcelain_mug`); its own name and trailing words are not repeated here.
    pub fn nouns(&self) -> &'static [&'static str] {
        NOUNS
            .iter()
            .find(|(c, _)| *c == self.spec.name)
            .map_or(&[], |(_, n)| n)
    }

    /// Whether `turnon`/`turnoff` apply (an on/off articulation model).
    pub fn is_switch(&self) -> bool {
        matches!(self.spec.articulation, Some(a) if matches!(a.model(), Articulation::OnOff { .. }))
    }
}

/// LIBERO's category rule: split a CamelCase class name before capitals and digits, lower-case, join with `_`
/// (`Chefmate8Frypan` → `chefmate_8_frypan`).
pub fn category_of_class(class: &str) -> String {
    let mut out = String::new();
    let mut prev_digit = false;
    for (i, c) in class.chars().enumerate() {
        let digit = c.is_ascii_digit();
        if i > 0 && (c.is_uppercase() || (digit && !prev_digit)) {
            out.push('_');
        }
        out.extend(c.to_lowercase());
        prev_digit = digit;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_names_follow_liberos_rule() {
        assert_eq!(category_of_class("Chefmate8Frypan"), "chefmate_8_frypan");
        for spec in CLASSES.iter().filter(|s| s.kind != Workspace) {
            assert_eq!(category_of_class(spec.class), spec.name, "{}", spec.class);
        }
    }

    #[test]
    fn parts_belong_to_open_close_models() {
        for spec in CLASSES {
            let info = ClassInfo::of(spec.name).unwrap();
            let open_close = matches!(info.articulation(), Some(Articulation::OpenClose { .. }));
            assert_eq!(
                !info.openable_parts().is_empty(),
                open_close,
                "{}",
                spec.name
            );
            if !info.openable_parts().is_empty() {
                assert!(
                    info.affords(Openable) && info.affords(Container),
                    "{}",
                    spec.name
                );
            }
            assert_eq!(
                info.is_switch(),
                info.affords(Switchable)
                    && info
                        .articulation()
                        .is_some_and(|a| a != Articulation::Unimplemented),
                "{}",
                spec.name
            );
        }
        assert_eq!(ClassInfo::of("table").unwrap().name(), "table");
        assert_eq!(ClassInfo::of("main_table").unwrap().name(), "table");
    }

    #[test]
    fn nouns_name_known_categories() {
        for (c, _) in NOUNS {
            assert!(CLASSES.iter().any(|s| s.name == *c), "{c}");
        }
        assert_eq!(ClassInfo::of("wine_bottle").unwrap().nouns(), ["wine"]);
        assert!(ClassInfo::of("ketchup").unwrap().nouns().is_empty());
    }

    #[test]
    fn thresholds_behave_like_the_measurements() {
        let drawer = Art::DrawerCabinet.model();
        assert_eq!(drawer.is_open(&[-0.1401]), Some(true));
        assert_eq!(drawer.is_open(&[-0.13]), Some(false));
        assert_eq!(drawer.is_closed(&[0.0]), Some(false));
        assert_eq!(drawer.is_closed(&[0.005]), Some(true));
        let stove = Art::FlatStove.model();
        assert_eq!(stove.is_on(&[0.49]), Some(false));
        assert_eq!(stove.is_on(&[0.5]), Some(true));
        assert_eq!(stove.is_open(&[0.5]), None);
        assert_eq!(Art::Unimplemented.model().is_open(&[1.0]), None);
    }
}
