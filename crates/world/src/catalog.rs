//! What the symbolic world knows about articulated fixtures and containers.
//!
//! This is the symbolic counterpart of LIBERO's articulated object classes
//! (`objects/articulated_objects.py`): which parts open and close, which switch on and off, and which
//! region sites a closed part encloses (objects there are neither visible nor reachable).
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

/// An openable part declared by a category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PartSpec {
    /// Suffix appended as `<inst>_<suffix>`; `None` for the instance itself (a door).
    pub suffix: Option<&'static str>,
    /// Region names (without the instance prefix) the part encloses when closed.
    pub encloses: &'static [&'static str],
}

/// The openable parts of `category`.
pub fn parts(category: &str) -> &'static [PartSpec] {
    const DRAWERS: &[PartSpec] = &[
        PartSpec {
            suffix: Some("top_region"),
            encloses: &["top_region"],
        },
        PartSpec {
            suffix: Some("middle_region"),
            encloses: &["middle_region"],
        },
        PartSpec {
            suffix: Some("bottom_region"),
            encloses: &["bottom_region"],
        },
    ];
    const MICROWAVE: &[PartSpec] = &[PartSpec {
        suffix: None,
        encloses: &["heating_region"],
    }];
    const FRIDGE: &[PartSpec] = &[PartSpec {
        suffix: None,
        encloses: &["upper_region", "middle_region", "lower_region"],
    }];
    match category {
        "wooden_cabinet" | "white_cabinet" | "short_cabinet" => DRAWERS,
        "microwave" => MICROWAVE,
        "short_fridge" => FRIDGE,
        _ => &[],
    }
}

/// Whether instances of `category` have an on/off switch.
pub fn has_switch(category: &str) -> bool {
    matches!(category, "flat_stove")
}

/// Categories that can be poured from (bottles, pots, mugs, bowls).
pub fn can_pour(category: &str) -> bool {
    category.contains("bottle")
        || category.contains("mug")
        || category.contains("bowl")
        || category.contains("moka_pot")
        || category.contains("juice")
        || category.contains("milk")
        || category.contains("ketchup")
        || category.contains("dressing")
        || category.contains("sauce")
}

/// A readable name for an instance: `akita_black_bowl_1` → `akita black bowl`.
pub fn display_name(instance: &str) -> String {
    let base = match instance.rsplit_once('_') {
        Some((b, n)) if n.chars().all(|c| c.is_ascii_digit()) => b,
        _ => instance,
    };
    base.replace('_', " ")
}
