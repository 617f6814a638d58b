//! What the symbolic world knows about categories, taken from the asset catalog's class table
//! (`cerebra_assets::ClassInfo`, which reads no file): which parts open and close, which switch on
//! and off, which region sites a closed part encloses (objects there are neither visible nor
//! reachable), and which categories can pour.
//!
//! | category | part (predicate argument) | encloses | LIBERO joint |
//! |---|---|---|---|
//! | `wooden_cabinet`, `white_cabinet`, `short_cabinet` | `<inst>_top_region`, `<inst>_middle_region`, `<inst>_bottom_region` (drawers) | the same region | `top_level`, `middle_level`, `bottom_level` |
//! | `microwave` | `<inst>` (door) | `<inst>_heating_region` | `microjoint` |
//! | `short_fridge` | `<inst>` (door) | `<inst>_upper_region`, `<inst>_middle_region`, `<inst>_lower_region` | `fridge_door_joint_0` |
//! | `flat_stove` | switch `<inst>` | — | `button` |
//!
//! As in LIBERO, `Open(inst)` holds when any of an instance's parts is open and `Close(inst)` when all are
//! closed. Parts that `:init` does not mention start closed (LIBERO leaves such drawers at qpos 0, which
//! is neither open nor closed by its thresholds; the symbolic world resolves that to closed).
//! Categories the class table does not know have no parts, no switch and cannot pour.

use cerebra_assets::{Affordance, ClassInfo};

pub use cerebra_assets::OpenablePart;

/// The doors and drawers of `category`.
pub fn parts(category: &str) -> &'static [OpenablePart] {
    ClassInfo::of(category).map_or(&[], |c| c.openable_parts())
}

/// Whether instances of `category` have an on/off switch.
pub fn has_switch(category: &str) -> bool {
    ClassInfo::of(category).is_some_and(|c| c.is_switch())
}

/// Whether a held object of `category` can pour: any graspable one. RoboCerebra's pour is a
/// geometric check (held near the target, turned past the class threshold), and its benchmark
/// pours boxes too ("place cream cheese into white bowl" is `pour cream_cheese_1 white_bowl_1`).
/// The class table's `pourable` (bottles, sauces, cartons, bowls, mugs) says what holds a liquid.
pub fn can_pour(category: &str) -> bool {
    ClassInfo::of(category)
        .is_some_and(|c| c.affords(Affordance::Pourable) || c.affords(Affordance::Graspable))
}

/// Whether objects of `category` take several things at once (containers and surfaces: bowls,
/// plates, baskets, trays, racks).
pub fn holds_several(category: &str) -> bool {
    ClassInfo::of(category)
        .is_some_and(|c| c.affords(Affordance::Container) || c.affords(Affordance::Surface))
}

/// A readable name for an instance: `akita_black_bowl_1` → `akita black bowl`.
pub fn display_name(instance: &str) -> String {
    let base = match instance.rsplit_once('_') {
        Some((b, n)) if n.chars().all(|c| c.is_ascii_digit()) => b,
        _ => instance,
    };
    base.replace('_', " ")
}
