//! The scenes tasks are generated on: RoboCerebra's three problem classes (coffee table, kitchen,
//! study) and two LIBERO layouts (the kitchen with a microwave, the living room with a basket), each
//! a [`SceneDef`] plus the roles its objects and fixtures can play in an activity.

use cerebra_bench::starter::{KITCHEN_CABINET as STARTER_KITCHEN, SceneDef};

/// The whole-table region every generated scene defines (`<table>_table_region`), the zone
/// RoboCerebra's monitor tracks for a pick from the table: it covers every placement.
const TABLE_REGION: (&str, [f64; 4]) = ("table_region", [-0.35, -0.5, 0.35, 0.5]);

/// A scene with the roles the generator composes activities from. Every name is an instance, part
/// or region key of the scene's BDDL.
#[derive(Debug)]
pub struct GenScene {
    /// Short key (`coffee`), used in task ids and `--scene`.
    pub key: &'static str,
    /// How often the scene is drawn when none is named, relative to the others (0: only when
    /// named). The weights give RoboCerebraBench's make-up: most tasks on the coffee table (55 of
    /// its 60 cases), a few in the kitchen, none in the study.
    pub weight: u32,
    /// The layout.
    pub def: &'static SceneDef,
    /// Small objects to pick up and move.
    pub graspable: &'static [&'static str],
    /// The graspable objects that go into the containers, and behind the door, reliably (all of
    /// them when empty).
    pub pack_ok: &'static [&'static str],
    /// The graspable objects that stack on the stack bases reliably (all of them when empty).
    pub stack_ok: &'static [&'static str],
    /// Containers on the table: (region or object to `place_in`, phrase).
    pub containers: &'static [(&'static str, &'static str)],
    /// Movable objects others can be stacked on.
    pub stack_bases: &'static [&'static str],
    /// Free table regions to `place_on`: (region key, phrase).
    pub spots: &'static [(&'static str, &'static str)],
    /// Drawers: (part, phrase).
    pub drawers: &'static [(&'static str, &'static str)],
    /// Objects that fit a drawer without blocking it: the hidden objects of the memory types,
    /// in any of the scene's drawers (or behind its door).
    pub hideable: &'static [&'static str],
    /// A hinged door with the region it encloses: (part, region, phrase).
    pub door: Option<(&'static str, &'static str, &'static str)>,
    /// A stove: (switch instance, cook region).
    pub stove: Option<(&'static str, &'static str)>,
    /// Objects that go on the stove.
    pub cookware: &'static [&'static str],
    /// Objects to pour from.
    pub pourers: &'static [&'static str],
    /// Pour targets (objects).
    pub pour_targets: &'static [&'static str],
    /// An object slid on the table: (object, far region, near region).
    pub slide: Option<(&'static str, &'static str, &'static str)>,
    /// Objects can be lifted to LIBERO's `up` height (1.0 m), which a low table puts out of reach.
    pub can_lift: bool,
}

/// RoboCerebra's coffee table: groceries, a basket, a plate and a bowl.
pub const COFFEE: SceneDef = SceneDef {
    problem: "LIBERO_Coffee_Table_Manipulation",
    workspace: "coffee_table",
    table: &[
        TABLE_REGION,
        ("basket_init_region", [-0.01, 0.24, 0.01, 0.26]),
        ("plate_init_region", [0.095, -0.225, 0.145, -0.175]),
        ("alphabet_soup_init_region", [-0.125, -0.025, -0.075, 0.025]),
        ("tomato_sauce_init_region", [-0.075, 0.075, -0.025, 0.125]),
        ("cream_cheese_init_region", [0.175, -0.025, 0.225, 0.025]),
        ("butter_init_region", [-0.225, 0.095, -0.175, 0.145]),
        (
            "akita_black_bowl_init_region",
            [-0.175, -0.225, -0.125, -0.175],
        ),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
        ("left_region", [-0.05, -0.15, 0.0, -0.1]),
        ("far_region", [0.175, 0.125, 0.225, 0.175]),
        ("near_region", [-0.025, 0.125, 0.025, 0.175]),
        ("wooden_tray_init_region", [-0.01, -0.34, 0.01, -0.32]),
    ],
    sites: &[
        ("contain_region", "basket_1"),
        ("contain_region", "wooden_tray_1"),
    ],
    fixtures: &[("coffee_table", "coffee_table")],
    objects: &[
        ("basket_1", "basket"),
        ("wooden_tray_1", "wooden_tray"),
        ("plate_1", "plate"),
        ("alphabet_soup_1", "alphabet_soup"),
        ("tomato_sauce_1", "tomato_sauce"),
        ("cream_cheese_1", "cream_cheese"),
        ("butter_1", "butter"),
        ("akita_black_bowl_1", "akita_black_bowl"),
    ],
    place: &[
        ("basket_1", "coffee_table_basket_init_region"),
        ("wooden_tray_1", "coffee_table_wooden_tray_init_region"),
        ("plate_1", "coffee_table_plate_init_region"),
        ("alphabet_soup_1", "coffee_table_alphabet_soup_init_region"),
        ("tomato_sauce_1", "coffee_table_tomato_sauce_init_region"),
        ("cream_cheese_1", "coffee_table_cream_cheese_init_region"),
        ("butter_1", "coffee_table_butter_init_region"),
        (
            "akita_black_bowl_1",
            "coffee_table_akita_black_bowl_init_region",
        ),
    ],
};

/// RoboCerebra's coffee table with the fixtures most of its real cases have: a wooden cabinet (three
/// drawers and a top) and a flat stove, with boxed groceries, a bowl and a plate.
pub const COFFEE_CABINET: SceneDef = SceneDef {
    problem: "LIBERO_Coffee_Table_Manipulation",
    workspace: "coffee_table",
    table: &[
        TABLE_REGION,
        ("wooden_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("flat_stove_init_region", [-0.01, 0.31, 0.01, 0.33]),
        ("white_bowl_init_region", [0.14, 0.09, 0.16, 0.11]),
        ("plate_init_region", [0.16, -0.04, 0.18, -0.02]),
        ("butter_init_region", [-0.13, 0.04, -0.11, 0.06]),
        ("cream_cheese_init_region", [-0.17, 0.14, -0.15, 0.16]),
        ("chocolate_pudding_init_region", [0.0, 0.11, 0.02, 0.13]),
        ("cookies_init_region", [-0.21, 0.25, -0.19, 0.27]),
        ("popcorn_init_region", [0.09, 0.21, 0.11, 0.23]),
    ],
    sites: &[
        ("top_side", "wooden_cabinet_1"),
        ("top_region", "wooden_cabinet_1"),
        ("middle_region", "wooden_cabinet_1"),
        ("bottom_region", "wooden_cabinet_1"),
        ("cook_region", "flat_stove_1"),
    ],
    fixtures: &[
        ("coffee_table", "coffee_table"),
        ("wooden_cabinet_1", "wooden_cabinet"),
        ("flat_stove_1", "flat_stove"),
    ],
    objects: &[
        ("white_bowl_1", "white_bowl"),
        ("plate_1", "plate"),
        ("butter_1", "butter"),
        ("cream_cheese_1", "cream_cheese"),
        ("chocolate_pudding_1", "chocolate_pudding"),
        ("cookies_1", "cookies"),
        ("popcorn_1", "popcorn"),
    ],
    place: &[
        (
            "wooden_cabinet_1",
            "coffee_table_wooden_cabinet_init_region",
        ),
        ("flat_stove_1", "coffee_table_flat_stove_init_region"),
        ("white_bowl_1", "coffee_table_white_bowl_init_region"),
        ("plate_1", "coffee_table_plate_init_region"),
        ("butter_1", "coffee_table_butter_init_region"),
        ("cream_cheese_1", "coffee_table_cream_cheese_init_region"),
        (
            "chocolate_pudding_1",
            "coffee_table_chocolate_pudding_init_region",
        ),
        ("cookies_1", "coffee_table_cookies_init_region"),
        ("popcorn_1", "coffee_table_popcorn_init_region"),
    ],
};

/// RoboCerebra's coffee table with the fixtures of its other cases: a white cabinet, a flat stove
/// with the Chefmate frying pan on it, a rack, groceries and a white bowl.
pub const COFFEE_RACK: SceneDef = SceneDef {
    problem: "LIBERO_Coffee_Table_Manipulation",
    workspace: "coffee_table",
    table: &[
        TABLE_REGION,
        ("white_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("flat_stove_init_region", [-0.01, 0.31, 0.01, 0.33]),
        ("rack_init_region", [0.15, 0.11, 0.17, 0.13]),
        ("white_bowl_init_region", [0.16, -0.09, 0.18, -0.07]),
        ("butter_init_region", [-0.13, 0.04, -0.11, 0.06]),
        ("cream_cheese_init_region", [-0.17, 0.14, -0.15, 0.16]),
        ("popcorn_init_region", [0.0, 0.11, 0.02, 0.13]),
        ("cookies_init_region", [-0.21, 0.25, -0.19, 0.27]),
    ],
    sites: &[
        ("top_side", "white_cabinet_1"),
        ("top_region", "white_cabinet_1"),
        ("middle_region", "white_cabinet_1"),
        ("bottom_region", "white_cabinet_1"),
        ("cook_region", "flat_stove_1"),
    ],
    fixtures: &[
        ("coffee_table", "coffee_table"),
        ("white_cabinet_1", "white_cabinet"),
        ("flat_stove_1", "flat_stove"),
    ],
    objects: &[
        ("chefmate_8_frypan_1", "chefmate_8_frypan"),
        ("rack_1", "rack"),
        ("white_bowl_1", "white_bowl"),
        ("butter_1", "butter"),
        ("cream_cheese_1", "cream_cheese"),
        ("popcorn_1", "popcorn"),
        ("cookies_1", "cookies"),
    ],
    place: &[
        ("white_cabinet_1", "coffee_table_white_cabinet_init_region"),
        ("flat_stove_1", "coffee_table_flat_stove_init_region"),
        ("chefmate_8_frypan_1", "flat_stove_1_cook_region"),
        ("rack_1", "coffee_table_rack_init_region"),
        ("white_bowl_1", "coffee_table_white_bowl_init_region"),
        ("butter_1", "coffee_table_butter_init_region"),
        ("cream_cheese_1", "coffee_table_cream_cheese_init_region"),
        ("popcorn_1", "coffee_table_popcorn_init_region"),
        ("cookies_1", "coffee_table_cookies_init_region"),
    ],
};

/// RoboCerebra's kitchen: a wooden cabinet, a stove, a moka pot, groceries, a bowl and a plate.
pub const KITCHEN: SceneDef = SceneDef {
    table: &[
        TABLE_REGION,
        ("wooden_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("flat_stove_init_region", [-0.21, 0.29, -0.19, 0.31]),
        ("akita_black_bowl_init_region", [0.195, 0.225, 0.245, 0.275]),
        ("plate_init_region", [-0.025, 0.145, 0.025, 0.195]),
        ("butter_init_region", [-0.175, 0.075, -0.125, 0.125]),
        (
            "chocolate_pudding_init_region",
            [-0.225, -0.145, -0.175, -0.095],
        ),
        ("ketchup_init_region", [0.075, 0.325, 0.125, 0.375]),
        ("moka_pot_init_region", [0.115, 0.045, 0.165, 0.095]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
        ("left_region", [-0.05, -0.1, 0.0, -0.05]),
    ],
    ..STARTER_KITCHEN
};

/// RoboCerebra's study: mugs, a plate, two cans, a basket and a wooden cabinet.
pub const STUDY: SceneDef = SceneDef {
    problem: "LIBERO_Study_Tabletop_Manipulation",
    workspace: "study_table",
    table: &[
        TABLE_REGION,
        ("wooden_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("basket_init_region", [-0.01, 0.24, 0.01, 0.26]),
        ("porcelain_mug_init_region", [-0.025, -0.025, 0.025, 0.025]),
        ("red_coffee_mug_init_region", [0.175, 0.125, 0.225, 0.175]),
        (
            "white_yellow_mug_init_region",
            [-0.175, 0.075, -0.125, 0.125],
        ),
        ("plate_init_region", [0.145, -0.125, 0.195, -0.075]),
        (
            "alphabet_soup_init_region",
            [-0.175, -0.125, -0.125, -0.075],
        ),
        ("tomato_sauce_init_region", [-0.05, 0.1, 0.0, 0.15]),
        ("front_region", [0.125, 0.0, 0.175, 0.05]),
        ("left_region", [0.0, -0.15, 0.05, -0.1]),
    ],
    sites: &[
        ("contain_region", "basket_1"),
        ("top_side", "wooden_cabinet_1"),
        ("top_region", "wooden_cabinet_1"),
        ("middle_region", "wooden_cabinet_1"),
        ("bottom_region", "wooden_cabinet_1"),
    ],
    fixtures: &[
        ("study_table", "study_table"),
        ("wooden_cabinet_1", "wooden_cabinet"),
    ],
    objects: &[
        ("basket_1", "basket"),
        ("porcelain_mug_1", "porcelain_mug"),
        ("red_coffee_mug_1", "red_coffee_mug"),
        ("white_yellow_mug_1", "white_yellow_mug"),
        ("plate_1", "plate"),
        ("alphabet_soup_1", "alphabet_soup"),
        ("tomato_sauce_1", "tomato_sauce"),
    ],
    place: &[
        ("wooden_cabinet_1", "study_table_wooden_cabinet_init_region"),
        ("basket_1", "study_table_basket_init_region"),
        ("porcelain_mug_1", "study_table_porcelain_mug_init_region"),
        ("red_coffee_mug_1", "study_table_red_coffee_mug_init_region"),
        (
            "white_yellow_mug_1",
            "study_table_white_yellow_mug_init_region",
        ),
        ("plate_1", "study_table_plate_init_region"),
        ("alphabet_soup_1", "study_table_alphabet_soup_init_region"),
        ("tomato_sauce_1", "study_table_tomato_sauce_init_region"),
    ],
};

/// RoboCerebra's coffee table with a microwave (its door opening towards the table's middle), a
/// mug, a bowl, a plate and groceries.
pub const COFFEE_MICROWAVE: SceneDef = SceneDef {
    problem: "LIBERO_Coffee_Table_Manipulation",
    workspace: "coffee_table",
    table: &[
        TABLE_REGION,
        ("microwave_init_region", [-0.01, 0.34, 0.01, 0.36]),
        ("plate_init_region", [0.16, -0.24, 0.18, -0.22]),
        ("akita_black_bowl_init_region", [0.15, -0.02, 0.17, 0.0]),
        ("porcelain_mug_init_region", [-0.15, -0.12, -0.13, -0.10]),
        ("butter_init_region", [-0.12, 0.06, -0.10, 0.08]),
        ("popcorn_init_region", [0.0, -0.1, 0.02, -0.08]),
    ],
    sites: &[
        ("heating_region", "microwave_1"),
        ("top_side", "microwave_1"),
    ],
    fixtures: &[
        ("coffee_table", "coffee_table"),
        ("microwave_1", "microwave"),
    ],
    objects: &[
        ("plate_1", "plate"),
        ("akita_black_bowl_1", "akita_black_bowl"),
        ("porcelain_mug_1", "porcelain_mug"),
        ("butter_1", "butter"),
        ("popcorn_1", "popcorn"),
    ],
    place: &[
        ("microwave_1", "coffee_table_microwave_init_region"),
        ("plate_1", "coffee_table_plate_init_region"),
        (
            "akita_black_bowl_1",
            "coffee_table_akita_black_bowl_init_region",
        ),
        ("porcelain_mug_1", "coffee_table_porcelain_mug_init_region"),
        ("butter_1", "coffee_table_butter_init_region"),
        ("popcorn_1", "coffee_table_popcorn_init_region"),
    ],
};

/// RoboCerebra's coffee table with the short cabinet of its "into the short cabinet" cases (three
/// drawers with short pulls), a plate, a bowl and groceries, clear of where the drawers open.
pub const COFFEE_SHORT: SceneDef = SceneDef {
    problem: "LIBERO_Coffee_Table_Manipulation",
    workspace: "coffee_table",
    table: &[
        TABLE_REGION,
        ("short_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("plate_init_region", [0.16, 0.06, 0.18, 0.08]),
        ("akita_black_bowl_init_region", [-0.02, 0.22, 0.0, 0.24]),
        ("butter_init_region", [-0.15, 0.06, -0.13, 0.08]),
        ("cream_cheese_init_region", [-0.21, -0.13, -0.19, -0.11]),
        ("tomato_sauce_init_region", [0.12, 0.22, 0.14, 0.24]),
        ("chocolate_pudding_init_region", [0.0, 0.06, 0.02, 0.08]),
    ],
    sites: &[
        ("top_region", "short_cabinet_1"),
        ("middle_region", "short_cabinet_1"),
        ("bottom_region", "short_cabinet_1"),
    ],
    fixtures: &[
        ("coffee_table", "coffee_table"),
        ("short_cabinet_1", "short_cabinet"),
    ],
    objects: &[
        ("plate_1", "plate"),
        ("akita_black_bowl_1", "akita_black_bowl"),
        ("butter_1", "butter"),
        ("cream_cheese_1", "cream_cheese"),
        ("tomato_sauce_1", "tomato_sauce"),
        ("chocolate_pudding_1", "chocolate_pudding"),
    ],
    place: &[
        ("short_cabinet_1", "coffee_table_short_cabinet_init_region"),
        ("plate_1", "coffee_table_plate_init_region"),
        (
            "akita_black_bowl_1",
            "coffee_table_akita_black_bowl_init_region",
        ),
        ("butter_1", "coffee_table_butter_init_region"),
        ("cream_cheese_1", "coffee_table_cream_cheese_init_region"),
        ("tomato_sauce_1", "coffee_table_tomato_sauce_init_region"),
        (
            "chocolate_pudding_1",
            "coffee_table_chocolate_pudding_init_region",
        ),
    ],
};

/// LIBERO's kitchen with a microwave and a white cabinet.
pub const KITCHEN_MICROWAVE: SceneDef = SceneDef {
    problem: "LIBERO_Kitchen_Tabletop_Manipulation",
    workspace: "kitchen_table",
    table: &[
        TABLE_REGION,
        ("microwave_init_region", [-0.01, 0.34, 0.01, 0.36]),
        ("white_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("akita_black_bowl_init_region", [0.175, 0.075, 0.225, 0.125]),
        ("plate_init_region", [0.195, -0.125, 0.245, -0.075]),
        ("porcelain_mug_init_region", [-0.225, 0.095, -0.175, 0.145]),
        (
            "red_coffee_mug_init_region",
            [-0.245, -0.075, -0.195, -0.025],
        ),
        ("cream_cheese_init_region", [0.195, 0.245, 0.245, 0.295]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
        ("left_region", [-0.05, -0.15, 0.0, -0.1]),
    ],
    sites: &[
        ("heating_region", "microwave_1"),
        ("top_side", "microwave_1"),
        ("top_side", "white_cabinet_1"),
        ("top_region", "white_cabinet_1"),
        ("middle_region", "white_cabinet_1"),
        ("bottom_region", "white_cabinet_1"),
    ],
    fixtures: &[
        ("kitchen_table", "kitchen_table"),
        ("microwave_1", "microwave"),
        ("white_cabinet_1", "white_cabinet"),
    ],
    objects: &[
        ("akita_black_bowl_1", "akita_black_bowl"),
        ("plate_1", "plate"),
        ("porcelain_mug_1", "porcelain_mug"),
        ("red_coffee_mug_1", "red_coffee_mug"),
        ("cream_cheese_1", "cream_cheese"),
    ],
    place: &[
        ("microwave_1", "kitchen_table_microwave_init_region"),
        ("white_cabinet_1", "kitchen_table_white_cabinet_init_region"),
        (
            "akita_black_bowl_1",
            "kitchen_table_akita_black_bowl_init_region",
        ),
        ("plate_1", "kitchen_table_plate_init_region"),
        ("porcelain_mug_1", "kitchen_table_porcelain_mug_init_region"),
        (
            "red_coffee_mug_1",
            "kitchen_table_red_coffee_mug_init_region",
        ),
        ("cream_cheese_1", "kitchen_table_cream_cheese_init_region"),
    ],
};

/// LIBERO's living room with a basket and groceries.
pub const LIVING_ROOM: SceneDef = SceneDef {
    problem: "LIBERO_Living_Room_Tabletop_Manipulation",
    workspace: "living_room_table",
    table: &[
        TABLE_REGION,
        ("basket_init_region", [-0.01, 0.24, 0.01, 0.26]),
        ("alphabet_soup_init_region", [-0.125, -0.025, -0.075, 0.025]),
        ("tomato_sauce_init_region", [-0.075, 0.075, -0.025, 0.125]),
        ("milk_init_region", [0.175, -0.145, 0.225, -0.095]),
        ("orange_juice_init_region", [0.075, 0.025, 0.125, 0.075]),
        ("butter_init_region", [-0.225, 0.095, -0.175, 0.145]),
        ("plate_init_region", [-0.175, -0.225, -0.125, -0.175]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
        // Clear of the plate's slide.
        ("left_region", [0.075, -0.325, 0.125, -0.275]),
        // The plate's slide: 10 cm straight away from where it starts, into a zone deep enough
        // for the scripted push, which leaves the plate 2 to 4 cm short of the centre here, with
        // nothing behind the plate for the hand; then back past its start, to a region it does
        // not start in.
        ("far_region", [-0.1, -0.25, 0.0, -0.15]),
        ("near_region", [-0.225, -0.25, -0.175, -0.2]),
    ],
    sites: &[("contain_region", "basket_1")],
    fixtures: &[("living_room_table", "living_room_table")],
    objects: &[
        ("alphabet_soup_1", "alphabet_soup"),
        ("tomato_sauce_1", "tomato_sauce"),
        ("milk_1", "milk"),
        ("orange_juice_1", "orange_juice"),
        ("butter_1", "butter"),
        ("basket_1", "basket"),
        ("plate_1", "plate"),
    ],
    place: &[
        ("basket_1", "living_room_table_basket_init_region"),
        (
            "alphabet_soup_1",
            "living_room_table_alphabet_soup_init_region",
        ),
        (
            "tomato_sauce_1",
            "living_room_table_tomato_sauce_init_region",
        ),
        ("milk_1", "living_room_table_milk_init_region"),
        (
            "orange_juice_1",
            "living_room_table_orange_juice_init_region",
        ),
        ("butter_1", "living_room_table_butter_init_region"),
        ("plate_1", "living_room_table_plate_init_region"),
    ],
};

/// Every scene, RoboCerebra's three first.
pub const SCENES: [GenScene; 9] = [
    GenScene {
        key: "coffee",
        weight: 3,
        def: &COFFEE,
        graspable: &["alphabet_soup_1", "tomato_sauce_1", "cream_cheese_1"],
        pack_ok: &["alphabet_soup_1", "tomato_sauce_1", "cream_cheese_1"],
        stack_ok: &["cream_cheese_1", "alphabet_soup_1"],
        containers: &[
            ("basket_1_contain_region", "the basket"),
            ("wooden_tray_1_contain_region", "the wooden tray"),
        ],
        stack_bases: &["plate_1"],
        // RoboCerebra's fork puts every table zone but the whole-table one under the table, so
        // only the whole table (and surfaces of objects) can be a goal there.
        spots: &[("coffee_table_table_region", "the coffee table")],
        drawers: &[],
        hideable: &[],
        door: None,
        stove: None,
        cookware: &[],
        // Poured over the bowl, the cans end where the arm cannot turn them back upright within a
        // segment: they pour onto the plate.
        pourers: &["alphabet_soup_1", "tomato_sauce_1", "cream_cheese_1"],
        pour_targets: &["plate_1"],
        // The push and pull regions would be under the table too.
        slide: None,
        can_lift: false,
    },
    GenScene {
        key: "coffee_cabinet",
        weight: 5,
        def: &COFFEE_CABINET,
        graspable: &[
            "butter_1",
            "cream_cheese_1",
            "chocolate_pudding_1",
            "cookies_1",
            "popcorn_1",
        ],
        pack_ok: &[],
        stack_ok: &[],
        // Things go into the bowl by a pour, as RoboCerebraBench's "place the cream cheese into
        // the white bowl" is: the bowl has no region of its own to be `in`.
        containers: &[],
        stack_bases: &["plate_1"],
        spots: &[
            ("coffee_table_table_region", "the coffee table"),
            ("wooden_cabinet_1_top_side", "the top of the wooden cabinet"),
        ],
        // The bottom drawer's handle lies 3 cm above the table: the scripted System 1 cannot
        // get its hand round it ("blocked").
        drawers: &[
            (
                "wooden_cabinet_1_top_region",
                "the top drawer of the wooden cabinet",
            ),
            (
                "wooden_cabinet_1_middle_region",
                "the middle drawer of the wooden cabinet",
            ),
        ],
        // What RoboCerebraBench hides in this cabinet's drawers (the butter, the white bowl),
        // and the popcorn. The pudding is left out: 8.0 cm long, lying across the drawer, it is
        // wider than the open fingers (7.9 cm), and across its short side the hand lies along
        // the drawer, under the drawer above.
        hideable: &["butter_1", "popcorn_1", "white_bowl_1"],
        door: None,
        stove: Some(("flat_stove_1", "flat_stove_1_cook_region")),
        cookware: &[],
        pourers: &[
            "butter_1",
            "cream_cheese_1",
            "chocolate_pudding_1",
            "cookies_1",
            "popcorn_1",
        ],
        pour_targets: &["white_bowl_1", "plate_1"],
        slide: None,
        can_lift: false,
    },
    GenScene {
        key: "coffee_rack",
        weight: 3,
        def: &COFFEE_RACK,
        graspable: &["butter_1", "cream_cheese_1", "popcorn_1", "cookies_1"],
        pack_ok: &[],
        stack_ok: &[],
        containers: &[],
        stack_bases: &["rack_1"],
        spots: &[
            ("coffee_table_table_region", "the coffee table"),
            ("white_cabinet_1_top_side", "the top of the white cabinet"),
        ],
        drawers: &[
            (
                "white_cabinet_1_top_region",
                "the top drawer of the white cabinet",
            ),
            (
                "white_cabinet_1_middle_region",
                "the middle drawer of the white cabinet",
            ),
        ],
        hideable: &["butter_1", "popcorn_1"],
        door: None,
        stove: Some(("flat_stove_1", "flat_stove_1_cook_region")),
        cookware: &[],
        pourers: &["butter_1", "cream_cheese_1", "popcorn_1", "cookies_1"],
        pour_targets: &["chefmate_8_frypan_1", "white_bowl_1"],
        slide: None,
        can_lift: false,
    },
    GenScene {
        key: "coffee_microwave",
        weight: 2,
        def: &COFFEE_MICROWAVE,
        graspable: &[
            "porcelain_mug_1",
            "akita_black_bowl_1",
            "butter_1",
            "popcorn_1",
        ],
        // What goes into the microwave within a segment.
        pack_ok: &["akita_black_bowl_1"],
        stack_ok: &[
            "porcelain_mug_1",
            "akita_black_bowl_1",
            "butter_1",
            "popcorn_1",
        ],
        containers: &[],
        stack_bases: &["plate_1"],
        spots: &[("coffee_table_table_region", "the coffee table")],
        drawers: &[],
        hideable: &[],
        door: Some(("microwave_1", "microwave_1_heating_region", "the microwave")),
        stove: None,
        cookware: &[],
        pourers: &["butter_1", "popcorn_1"],
        pour_targets: &["akita_black_bowl_1", "plate_1"],
        slide: None,
        can_lift: false,
    },
    GenScene {
        key: "coffee_short",
        weight: 2,
        def: &COFFEE_SHORT,
        graspable: &[
            "butter_1",
            "cream_cheese_1",
            "tomato_sauce_1",
            "chocolate_pudding_1",
        ],
        pack_ok: &[],
        stack_ok: &[],
        containers: &[],
        stack_bases: &["plate_1"],
        spots: &[("coffee_table_table_region", "the coffee table")],
        drawers: &[
            (
                "short_cabinet_1_top_region",
                "the top drawer of the short cabinet",
            ),
            (
                "short_cabinet_1_middle_region",
                "the middle drawer of the short cabinet",
            ),
            (
                "short_cabinet_1_bottom_region",
                "the bottom drawer of the short cabinet",
            ),
        ],
        // What comes out of every drawer within a segment: the cream cheese and the pudding do
        // not come out of the lower two (under the drawer above, the hand finds no grasp round
        // them); the tomato sauce stands too tall for a shut drawer.
        hideable: &["butter_1"],
        door: None,
        stove: None,
        cookware: &[],
        pourers: &[
            "butter_1",
            "cream_cheese_1",
            "tomato_sauce_1",
            "chocolate_pudding_1",
        ],
        pour_targets: &["akita_black_bowl_1", "plate_1"],
        slide: None,
        can_lift: false,
    },
    GenScene {
        key: "kitchen",
        weight: 1,
        def: &KITCHEN,
        // The scripted System 1 does not finish picking the bowl here within a segment (it
        // stands past the reach of a top-down grasp).
        graspable: &["butter_1", "chocolate_pudding_1"],
        pack_ok: &[],
        stack_ok: &["butter_1", "chocolate_pudding_1"],
        containers: &[],
        stack_bases: &["plate_1"],
        // RoboCerebra's fork puts every table zone but the whole-table one under the table, so
        // only the whole table (and surfaces of objects) can be a goal there.
        spots: &[
            ("kitchen_table_table_region", "the kitchen table"),
            ("wooden_cabinet_1_top_side", "the top of the wooden cabinet"),
            ("flat_stove_1_cook_region", "the flat stove"),
        ],
        drawers: &[
            (
                "wooden_cabinet_1_top_region",
                "the top drawer of the wooden cabinet",
            ),
            (
                "wooden_cabinet_1_middle_region",
                "the middle drawer of the wooden cabinet",
            ),
        ],
        // RoboCerebraBench's kitchen hides the butter in this cabinet; the pudding is too long
        // for the open fingers across the drawer (see the coffee table's cabinet).
        hideable: &["butter_1"],
        door: None,
        stove: Some(("flat_stove_1", "flat_stove_1_cook_region")),
        // The scripted System 1 misses the cook region with the moka pot more often than not:
        // the stove is switched on and off without it.
        cookware: &[],
        // The ketchup lies higher than the fork's table zone reaches, so its pick is never
        // credited: it is not poured.
        pourers: &[],
        pour_targets: &[],
        slide: None,
        can_lift: true,
    },
    GenScene {
        key: "study",
        weight: 0,
        def: &STUDY,
        // The tomato sauce, dropped from the fork's 5 cm above the desk, ends up where the
        // scripted System 1 finds no reachable grasp.
        graspable: &["alphabet_soup_1", "porcelain_mug_1"],
        pack_ok: &["alphabet_soup_1"],
        stack_ok: &["alphabet_soup_1"],
        containers: &[("basket_1_contain_region", "the basket")],
        stack_bases: &["plate_1"],
        // RoboCerebra's fork puts every table zone but the whole-table one under the table, so
        // only the whole table (and surfaces of objects) can be a goal there.
        spots: &[
            ("study_table_table_region", "the study table"),
            ("wooden_cabinet_1_top_side", "the top of the wooden cabinet"),
        ],
        // The scripted System 1 finds this cabinet's drawers blocked from the study's robot
        // position: the cabinet serves as a surface only.
        drawers: &[],
        hideable: &[],
        door: None,
        stove: None,
        cookware: &[],
        // The mug tilts in the grasp, past the monitor's pick threshold: it is not poured.
        pourers: &[],
        pour_targets: &[],
        slide: None,
        can_lift: true,
    },
    GenScene {
        key: "kitchen_microwave",
        weight: 0,
        def: &KITCHEN_MICROWAVE,
        graspable: &["porcelain_mug_1", "red_coffee_mug_1", "akita_black_bowl_1"],
        pack_ok: &["akita_black_bowl_1"],
        stack_ok: &["porcelain_mug_1"],
        containers: &[],
        stack_bases: &["plate_1"],
        spots: &[
            (
                "kitchen_table_front_region",
                "the front of the kitchen table",
            ),
            (
                "kitchen_table_left_region",
                "the left side of the kitchen table",
            ),
        ],
        drawers: &[(
            "white_cabinet_1_top_region",
            "the top drawer of the white cabinet",
        )],
        hideable: &[],
        door: Some(("microwave_1", "microwave_1_heating_region", "the microwave")),
        stove: None,
        cookware: &[],
        pourers: &["red_coffee_mug_1"],
        pour_targets: &["akita_black_bowl_1"],
        slide: None,
        can_lift: true,
    },
    GenScene {
        key: "living_room",
        weight: 0,
        def: &LIVING_ROOM,
        // LIBERO's zones of this table lie at its top, low enough that the cans and cartons
        // standing on it are outside them: the monitor never credits their pick. Flat things
        // (the butter, the plate) are inside.
        graspable: &["butter_1"],
        pack_ok: &["butter_1"],
        stack_ok: &["butter_1"],
        containers: &[("basket_1_contain_region", "the basket")],
        stack_bases: &["plate_1"],
        spots: &[
            (
                "living_room_table_front_region",
                "the front of the living room table",
            ),
            (
                "living_room_table_left_region",
                "the left side of the living room table",
            ),
        ],
        drawers: &[],
        hideable: &[],
        door: None,
        stove: None,
        cookware: &[],
        pourers: &[],
        pour_targets: &[],
        // The only scene whose zones credit a slide (RoboCerebra's fork puts the others' zones
        // under the table).
        slide: Some((
            "plate_1",
            "living_room_table_far_region",
            "living_room_table_near_region",
        )),
        can_lift: false,
    },
];

/// The scene with key `key`.
pub fn scene(key: &str) -> Option<&'static GenScene> {
    SCENES.iter().find(|s| s.key == key)
}
