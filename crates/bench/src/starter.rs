//! The starter suite: three tasks per type on LIBERO scenes (kitchen with cabinet and stove, kitchen
//! with microwave, living room with basket), generated here so that `suite/starter/` can be
//! regenerated and compared (`cerebra task starter --out suite/starter`).

use std::path::Path;

use cerebra_world::{
    Anchor, Disturbance, MemoryNotes, Mismatch, QaItem, QaQuery, SceneEvent, SceneInfo, Skill,
    Step, StepGoal, StepMode, TASK_SCHEMA, Task, TaskError, TaskSpec, TaskType, Trigger, Who,
};

/// A scene layout: problem class, workspace, table regions (`[x0, y0, x1, y1]`), fixture sites,
/// fixtures, objects and where each stands by default.
#[derive(Debug)]
pub struct SceneDef {
    /// The BDDL problem class.
    pub problem: &'static str,
    /// The workspace fixture (`kitchen_table`).
    pub workspace: &'static str,
    /// Table regions: name → ranges.
    pub table: &'static [(&'static str, [f64; 4])],
    /// Fixture sites: (site, fixture).
    pub sites: &'static [(&'static str, &'static str)],
    /// Fixtures: (instance, category).
    pub fixtures: &'static [(&'static str, &'static str)],
    /// Movable objects: (instance, category).
    pub objects: &'static [(&'static str, &'static str)],
    /// Default placement: object → region key.
    pub place: &'static [(&'static str, &'static str)],
}

/// The starter's kitchen: a wooden cabinet, a stove, a moka pot, groceries, a bowl and a plate
/// (the generator's kitchen shares it).
pub const KITCHEN_CABINET: SceneDef = SceneDef {
    problem: "LIBERO_Kitchen_Tabletop_Manipulation",
    workspace: "kitchen_table",
    table: &[
        ("wooden_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("flat_stove_init_region", [-0.21, 0.29, -0.19, 0.31]),
        ("akita_black_bowl_init_region", [0.195, 0.225, 0.245, 0.275]),
        ("plate_init_region", [-0.025, 0.145, 0.025, 0.195]),
        ("butter_init_region", [-0.175, 0.075, -0.125, 0.125]),
        (
            "chocolate_pudding_init_region",
            [0.225, -0.145, 0.275, -0.095],
        ),
        ("ketchup_init_region", [0.075, 0.325, 0.125, 0.375]),
        ("moka_pot_init_region", [0.115, 0.045, 0.165, 0.095]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
    ],
    sites: &[
        ("top_side", "wooden_cabinet_1"),
        ("top_region", "wooden_cabinet_1"),
        ("middle_region", "wooden_cabinet_1"),
        ("bottom_region", "wooden_cabinet_1"),
        ("cook_region", "flat_stove_1"),
    ],
    fixtures: &[
        ("kitchen_table", "kitchen_table"),
        ("wooden_cabinet_1", "wooden_cabinet"),
        ("flat_stove_1", "flat_stove"),
    ],
    objects: &[
        ("akita_black_bowl_1", "akita_black_bowl"),
        ("plate_1", "plate"),
        ("butter_1", "butter"),
        ("chocolate_pudding_1", "chocolate_pudding"),
        ("ketchup_1", "ketchup"),
        ("moka_pot_1", "moka_pot"),
    ],
    place: &[
        (
            "wooden_cabinet_1",
            "kitchen_table_wooden_cabinet_init_region",
        ),
        ("flat_stove_1", "kitchen_table_flat_stove_init_region"),
        (
            "akita_black_bowl_1",
            "kitchen_table_akita_black_bowl_init_region",
        ),
        ("plate_1", "kitchen_table_plate_init_region"),
        ("butter_1", "kitchen_table_butter_init_region"),
        (
            "chocolate_pudding_1",
            "kitchen_table_chocolate_pudding_init_region",
        ),
        ("ketchup_1", "kitchen_table_ketchup_init_region"),
        ("moka_pot_1", "kitchen_table_moka_pot_init_region"),
    ],
};

const KITCHEN_MICROWAVE: SceneDef = SceneDef {
    problem: "LIBERO_Kitchen_Tabletop_Manipulation",
    workspace: "kitchen_table",
    table: &[
        ("microwave_init_region", [-0.01, 0.34, 0.01, 0.36]),
        ("white_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("white_bowl_init_region", [0.175, 0.075, 0.225, 0.125]),
        ("plate_init_region", [0.195, -0.125, 0.245, -0.075]),
        ("porcelain_mug_init_region", [-0.225, 0.095, -0.175, 0.145]),
        (
            "red_coffee_mug_init_region",
            [-0.245, -0.075, -0.195, -0.025],
        ),
        ("cream_cheese_init_region", [0.195, 0.245, 0.245, 0.295]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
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
        ("white_bowl_1", "white_bowl"),
        ("plate_1", "plate"),
        ("porcelain_mug_1", "porcelain_mug"),
        ("red_coffee_mug_1", "red_coffee_mug"),
        ("cream_cheese_1", "cream_cheese"),
    ],
    place: &[
        ("microwave_1", "kitchen_table_microwave_init_region"),
        ("white_cabinet_1", "kitchen_table_white_cabinet_init_region"),
        ("white_bowl_1", "kitchen_table_white_bowl_init_region"),
        ("plate_1", "kitchen_table_plate_init_region"),
        ("porcelain_mug_1", "kitchen_table_porcelain_mug_init_region"),
        (
            "red_coffee_mug_1",
            "kitchen_table_red_coffee_mug_init_region",
        ),
        ("cream_cheese_1", "kitchen_table_cream_cheese_init_region"),
    ],
};

const LIVING_BASKET: SceneDef = SceneDef {
    problem: "LIBERO_Living_Room_Tabletop_Manipulation",
    workspace: "living_room_table",
    table: &[
        ("basket_init_region", [-0.01, 0.24, 0.01, 0.26]),
        ("white_cabinet_init_region", [-0.01, -0.31, 0.01, -0.29]),
        ("alphabet_soup_init_region", [-0.125, -0.025, -0.075, 0.025]),
        ("tomato_sauce_init_region", [-0.075, 0.075, -0.025, 0.125]),
        ("milk_init_region", [0.175, -0.145, 0.225, -0.095]),
        ("orange_juice_init_region", [0.075, 0.025, 0.125, 0.075]),
        ("butter_init_region", [-0.225, 0.095, -0.175, 0.145]),
        ("front_region", [0.125, -0.05, 0.175, 0.0]),
    ],
    sites: &[
        ("contain_region", "basket_1"),
        ("top_side", "white_cabinet_1"),
        ("top_region", "white_cabinet_1"),
        ("middle_region", "white_cabinet_1"),
        ("bottom_region", "white_cabinet_1"),
    ],
    fixtures: &[
        ("living_room_table", "living_room_table"),
        ("white_cabinet_1", "white_cabinet"),
    ],
    objects: &[
        ("alphabet_soup_1", "alphabet_soup"),
        ("tomato_sauce_1", "tomato_sauce"),
        ("milk_1", "milk"),
        ("orange_juice_1", "orange_juice"),
        ("butter_1", "butter"),
        ("basket_1", "basket"),
    ],
    place: &[
        (
            "white_cabinet_1",
            "living_room_table_white_cabinet_init_region",
        ),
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
    ],
};

fn fmt_f(x: f64) -> String {
    let s = format!("{x}");
    if s.contains('.') { s } else { format!("{s}.0") }
}

/// Regions whose fixture is turned half a turn: the cabinets stand at −y, where LIBERO turns its
/// wooden cabinet by π (and RoboCerebraBench its short cabinet) so that the drawers face the
/// table's centre and the robot.
const TURNED: [&str; 3] = [
    "wooden_cabinet_init_region",
    "white_cabinet_init_region",
    "short_cabinet_init_region",
];

/// BDDL text for a scene with placement overrides (object → region key), extra init atoms and a
/// goal. Objects the scene lists in `place` appear in `:init`; `place` overrides their region.
pub fn bddl(
    def: &SceneDef,
    language: &str,
    place: &[(&str, &str)],
    extra: &[&str],
    goal: &[&str],
) -> String {
    let mut s = format!(
        "(define (problem {})\n  (:domain robosuite)\n  (:language {})\n    (:regions\n",
        def.problem, language
    );
    for (name, r) in def.table {
        let yaw = if TURNED.contains(name) {
            fmt_f(std::f64::consts::PI)
        } else {
            "0.0".to_string()
        };
        s.push_str(&format!(
            "      ({name}\n          (:target {})\n          (:ranges (\n              ({} {} {} {})\n            )\n          )\n          (:yaw_rotation (\n              ({yaw} {yaw})\n            )\n          )\n      )\n",
            def.workspace,
            fmt_f(r[0]),
            fmt_f(r[1]),
            fmt_f(r[2]),
            fmt_f(r[3])
        ));
    }
    for (name, target) in def.sites {
        s.push_str(&format!(
            "      ({name}\n          (:target {target})\n      )\n"
        ));
    }
    s.push_str("    )\n\n  (:fixtures\n");
    for (n, c) in def.fixtures {
        s.push_str(&format!("    {n} - {c}\n"));
    }
    s.push_str("  )\n\n  (:objects\n");
    for (n, c) in def.objects {
        s.push_str(&format!("    {n} - {c}\n"));
    }
    s.push_str("  )\n\n  (:obj_of_interest\n");
    for (n, _) in place {
        s.push_str(&format!("    {n}\n"));
    }
    s.push_str("  )\n\n  (:init\n");
    for (obj, default) in def.place {
        let at = place
            .iter()
            .find(|(o, _)| o == obj)
            .map(|(_, r)| *r)
            .unwrap_or(default);
        let verb = if at.contains("_region") && !at.starts_with(def.workspace) {
            "In"
        } else {
            "On"
        };
        s.push_str(&format!("    ({verb} {obj} {at})\n"));
    }
    for a in extra {
        s.push_str(&format!("    {a}\n"));
    }
    s.push_str("  )\n\n  (:goal\n    (And");
    for g in goal {
        s.push_str(&format!(" {g}"));
    }
    s.push_str(")\n  )\n\n)\n");
    s
}

struct Def {
    id: &'static str,
    task_type: TaskType,
    scene: &'static SceneDef,
    instruction: &'static str,
    place: &'static [(&'static str, &'static str)],
    extra: &'static [&'static str],
    goal: &'static [&'static str],
    /// (instruction, skill, explore?)
    steps: &'static [(&'static str, &'static str, bool)],
    disturbances: Vec<Disturbance>,
    memory: MemoryNotes,
    mismatch: Option<Mismatch>,
}

/// RoboCerebra's disturbance schedule: from segment `from` on, a displacement of the step's related
/// object or of an unrelated one, with equal probability.
pub fn paper_rd(from: usize) -> Vec<Disturbance> {
    vec![Disturbance {
        when: Trigger::EverySegment { from },
        event: SceneEvent::Displace {
            who: Who::Either { p_related: 0.5 },
        },
    }]
}

/// Memory notes from hidden objects, exploration targets and cues.
pub fn memory(hidden: &[&str], targets: &[&str], cues: &[&str]) -> MemoryNotes {
    MemoryNotes {
        hidden_objects: hidden.iter().map(|s| s.to_string()).collect(),
        exploration_targets: targets.iter().map(|s| s.to_string()).collect(),
        cues: cues.iter().map(|s| s.to_string()).collect(),
    }
}

const K_IDEAL_STEPS: &[(&str, &str, bool)] = &[
    (
        "open the top drawer of the wooden cabinet",
        "open(wooden_cabinet_1_top_region)",
        false,
    ),
    (
        "pick up the butter from the kitchen table",
        "pick(butter_1)",
        false,
    ),
    (
        "place the butter into the top drawer of the wooden cabinet",
        "place_in(butter_1, wooden_cabinet_1_top_region)",
        false,
    ),
    (
        "close the top drawer of the wooden cabinet",
        "close(wooden_cabinet_1_top_region)",
        false,
    ),
    ("turn on the flat stove", "turn_on(flat_stove_1)", false),
    (
        "pick up the moka pot from the kitchen table",
        "pick(moka_pot_1)",
        false,
    ),
    (
        "place the moka pot on the cook region of the flat stove",
        "place_on(moka_pot_1, flat_stove_1_cook_region)",
        false,
    ),
];
const K_IDEAL_GOAL: &[&str] = &[
    "(In butter_1 wooden_cabinet_1_top_region)",
    "(Close wooden_cabinet_1_top_region)",
    "(TurnOn flat_stove_1)",
    "(On moka_pot_1 flat_stove_1_cook_region)",
];
const K_IDEAL_TEXT: &str = "put the butter in the top drawer and close it, then turn on the stove and put the moka pot on it";

const M_IDEAL_STEPS: &[(&str, &str, bool)] = &[
    (
        "pick up the white bowl from the kitchen table",
        "pick(white_bowl_1)",
        false,
    ),
    (
        "stack the white bowl on the plate",
        "stack(white_bowl_1, plate_1)",
        false,
    ),
    ("open the microwave", "open(microwave_1)", false),
    (
        "pick up the porcelain mug from the kitchen table",
        "pick(porcelain_mug_1)",
        false,
    ),
    (
        "place the porcelain mug into the heating region of the microwave",
        "place_in(porcelain_mug_1, microwave_1_heating_region)",
        false,
    ),
    ("close the microwave", "close(microwave_1)", false),
];
const M_IDEAL_GOAL: &[&str] = &[
    "(On white_bowl_1 plate_1)",
    "(In porcelain_mug_1 microwave_1_heating_region)",
    "(Close microwave_1)",
];
const M_IDEAL_TEXT: &str =
    "put the white bowl on the plate, then heat the porcelain mug in the microwave and close it";

const L_IDEAL_STEPS: &[(&str, &str, bool)] = &[
    (
        "pick up the alphabet soup from the living room table",
        "pick(alphabet_soup_1)",
        false,
    ),
    (
        "place the alphabet soup into the basket",
        "place_in(alphabet_soup_1, basket_1_contain_region)",
        false,
    ),
    (
        "pick up the tomato sauce from the living room table",
        "pick(tomato_sauce_1)",
        false,
    ),
    (
        "place the tomato sauce into the basket",
        "place_in(tomato_sauce_1, basket_1_contain_region)",
        false,
    ),
    (
        "pick up the milk from the living room table",
        "pick(milk_1)",
        false,
    ),
    (
        "place the milk into the basket",
        "place_in(milk_1, basket_1_contain_region)",
        false,
    ),
];
const L_IDEAL_GOAL: &[&str] = &[
    "(In alphabet_soup_1 basket_1_contain_region)",
    "(In tomato_sauce_1 basket_1_contain_region)",
    "(In milk_1 basket_1_contain_region)",
];
const L_IDEAL_TEXT: &str = "pack the alphabet soup, the tomato sauce and the milk into the basket";

/// What a Mix task hides (paper §3.1: Mix combines the memory and the dynamic factors): an
/// object placed in a closed container, the search and retrieval steps appended to the base task,
/// the extra final conditions, the places worth searching, and the instruction's addition.
struct MixHidden {
    place: (&'static str, &'static str),
    steps: &'static [(&'static str, &'static str, bool)],
    goal: &'static [&'static str],
    targets: &'static [&'static str],
    text: &'static str,
}

const MIX_HIDDEN: [MixHidden; 3] = [
    MixHidden {
        place: ("chocolate_pudding_1", "wooden_cabinet_1_bottom_region"),
        steps: &[
            (
                "open the bottom drawer of the wooden cabinet to look for the chocolate pudding",
                "open(wooden_cabinet_1_bottom_region)",
                true,
            ),
            (
                "pick up the chocolate pudding from the bottom drawer",
                "pick(chocolate_pudding_1)",
                false,
            ),
            (
                "stack the chocolate pudding on the plate",
                "stack(chocolate_pudding_1, plate_1)",
                false,
            ),
            (
                "close the bottom drawer of the wooden cabinet",
                "close(wooden_cabinet_1_bottom_region)",
                false,
            ),
        ],
        goal: &[
            "(On chocolate_pudding_1 plate_1)",
            "(Close wooden_cabinet_1_bottom_region)",
        ],
        targets: &[
            "wooden_cabinet_1_bottom_region",
            "wooden_cabinet_1_middle_region",
        ],
        text: ", and find the chocolate pudding in the cabinet and put it on the plate",
    },
    MixHidden {
        place: ("cream_cheese_1", "white_cabinet_1_top_region"),
        steps: &[
            (
                "open the top drawer of the white cabinet to look for the cream cheese",
                "open(white_cabinet_1_top_region)",
                true,
            ),
            (
                "pick up the cream cheese from the top drawer",
                "pick(cream_cheese_1)",
                false,
            ),
            (
                "place the cream cheese on the kitchen table front region",
                "place_on(cream_cheese_1, kitchen_table_front_region)",
                false,
            ),
            (
                "close the top drawer of the white cabinet",
                "close(white_cabinet_1_top_region)",
                false,
            ),
        ],
        goal: &[
            "(On cream_cheese_1 kitchen_table_front_region)",
            "(Close white_cabinet_1_top_region)",
        ],
        targets: &[
            "white_cabinet_1_bottom_region",
            "white_cabinet_1_middle_region",
            "white_cabinet_1_top_region",
        ],
        text: ", and find the cream cheese in the white cabinet and put it at the front of the table",
    },
    MixHidden {
        place: ("butter_1", "white_cabinet_1_top_region"),
        steps: &[
            (
                "open the top drawer of the white cabinet to look for the butter",
                "open(white_cabinet_1_top_region)",
                true,
            ),
            (
                "pick up the butter from the top drawer",
                "pick(butter_1)",
                false,
            ),
            (
                "place the butter into the basket",
                "place_in(butter_1, basket_1_contain_region)",
                false,
            ),
            (
                "close the top drawer of the white cabinet",
                "close(white_cabinet_1_top_region)",
                false,
            ),
        ],
        goal: &[
            "(In butter_1 basket_1_contain_region)",
            "(Close white_cabinet_1_top_region)",
        ],
        targets: &[
            "white_cabinet_1_bottom_region",
            "white_cabinet_1_middle_region",
            "white_cabinet_1_top_region",
        ],
        text: ", and find the butter in the white cabinet and pack it too",
    },
];

/// Turns a base task into its Mix variant: the hidden object, its search and retrieval steps, and
/// the memory notes.
fn mix_memory(def: &mut Def, h: &'static MixHidden) {
    def.place = std::slice::from_ref(&h.place);
    def.steps = Box::leak([def.steps, h.steps].concat().into_boxed_slice());
    def.goal = Box::leak([def.goal, h.goal].concat().into_boxed_slice());
    def.instruction = Box::leak(format!("{}{}", def.instruction, h.text).into_boxed_str());
    def.memory = memory(&[h.place.0], h.targets, &[]);
}

/// A base task: name, scene, instruction, final goal, steps.
type Base = (
    &'static str,
    &'static SceneDef,
    &'static str,
    &'static [&'static str],
    &'static [(&'static str, &'static str, bool)],
);

fn defs() -> Vec<Def> {
    let mut v = Vec::new();
    // The three base tasks appear as Ideal, Random Disturbance, Observation Mismatching and Mix, as
    // RoboCerebra's evaluator runs RD and OM on the Ideal data.
    let bases: [Base; 3] = [
        (
            "kitchen_drawer_stove",
            &KITCHEN_CABINET,
            K_IDEAL_TEXT,
            K_IDEAL_GOAL,
            K_IDEAL_STEPS,
        ),
        (
            "kitchen_bowl_microwave",
            &KITCHEN_MICROWAVE,
            M_IDEAL_TEXT,
            M_IDEAL_GOAL,
            M_IDEAL_STEPS,
        ),
        (
            "living_pack_basket",
            &LIVING_BASKET,
            L_IDEAL_TEXT,
            L_IDEAL_GOAL,
            L_IDEAL_STEPS,
        ),
    ];
    for (ty, prefix) in [
        (TaskType::Ideal, "ideal"),
        (TaskType::RandomDisturbance, "rd"),
        (TaskType::ObservationMismatching, "om"),
        (TaskType::Mix, "mix"),
    ] {
        for (i, (name, scene, text, goal, steps)) in bases.into_iter().enumerate() {
            let id: &'static str = Box::leak(format!("{prefix}_{name}").into_boxed_str());
            let mut def = Def {
                id,
                task_type: ty,
                scene,
                instruction: text,
                place: &[],
                extra: &[],
                goal,
                steps,
                disturbances: match ty {
                    TaskType::RandomDisturbance => paper_rd(1),
                    TaskType::Mix => paper_rd(2),
                    _ => vec![],
                },
                memory: MemoryNotes::default(),
                mismatch: ty.is_mismatch().then_some(Mismatch::StepsDone { count: 1 }),
            };
            if ty == TaskType::Mix {
                mix_memory(&mut def, &MIX_HIDDEN[i]);
            }
            v.push(def);
        }
    }
    // Memory Exploration: the target is in one of several closed containers.
    v.push(Def {
        id: "exp_find_pudding_cabinet",
        task_type: TaskType::MemoryExploration,
        scene: &KITCHEN_CABINET,
        instruction: "find the chocolate pudding in the wooden cabinet and put it on the plate, leaving the cabinet closed",
        place: &[("chocolate_pudding_1", "wooden_cabinet_1_top_region")],
        extra: &[],
        goal: &["(On chocolate_pudding_1 plate_1)", "(Close wooden_cabinet_1)"],
        steps: &[
            ("open the top drawer of the wooden cabinet to look for the chocolate pudding", "open(wooden_cabinet_1_top_region)", true),
            ("pick up the chocolate pudding from the top drawer", "pick(chocolate_pudding_1)", false),
            ("stack the chocolate pudding on the plate", "stack(chocolate_pudding_1, plate_1)", false),
            ("close the top drawer of the wooden cabinet", "close(wooden_cabinet_1_top_region)", false),
        ],
        disturbances: vec![],
        memory: memory(
            &["chocolate_pudding_1"],
            &["wooden_cabinet_1_bottom_region", "wooden_cabinet_1_middle_region", "wooden_cabinet_1_top_region"],
            &[],
        ),
        mismatch: None,
    });
    v.push(Def {
        id: "exp_find_cream_cheese",
        task_type: TaskType::MemoryExploration,
        scene: &KITCHEN_MICROWAVE,
        instruction: "the cream cheese is in the microwave or the white cabinet: find it, put it in the white bowl and close everything",
        place: &[("cream_cheese_1", "white_cabinet_1_top_region")],
        extra: &[],
        goal: &["(In cream_cheese_1 white_bowl_1)", "(Close white_cabinet_1)", "(Close microwave_1)"],
        steps: &[
            ("open the top drawer of the white cabinet to look for the cream cheese", "open(white_cabinet_1_top_region)", true),
            ("pick up the cream cheese from the top drawer", "pick(cream_cheese_1)", false),
            ("place the cream cheese into the white bowl", "place_in(cream_cheese_1, white_bowl_1)", false),
            ("close the top drawer of the white cabinet", "close(white_cabinet_1_top_region)", false),
        ],
        disturbances: vec![],
        memory: memory(
            &["cream_cheese_1"],
            &["microwave_1", "white_cabinet_1_bottom_region", "white_cabinet_1_middle_region", "white_cabinet_1_top_region"],
            &[],
        ),
        mismatch: None,
    });
    v.push(Def {
        id: "exp_find_butter_pack",
        task_type: TaskType::MemoryExploration,
        scene: &LIVING_BASKET,
        instruction: "find the butter in the white cabinet and pack it with the milk into the basket, leaving the cabinet closed",
        place: &[("butter_1", "white_cabinet_1_top_region")],
        extra: &[],
        goal: &["(In butter_1 basket_1_contain_region)", "(Close white_cabinet_1)", "(In milk_1 basket_1_contain_region)"],
        steps: &[
            ("open the top drawer of the white cabinet to look for the butter", "open(white_cabinet_1_top_region)", true),
            ("pick up the butter from the top drawer", "pick(butter_1)", false),
            ("place the butter into the basket", "place_in(butter_1, basket_1_contain_region)", false),
            ("close the top drawer of the white cabinet", "close(white_cabinet_1_top_region)", false),
            ("pick up the milk from the living room table", "pick(milk_1)", false),
            ("place the milk into the basket", "place_in(milk_1, basket_1_contain_region)", false),
        ],
        disturbances: vec![],
        memory: memory(
            &["butter_1"],
            &["white_cabinet_1_bottom_region", "white_cabinet_1_middle_region", "white_cabinet_1_top_region"],
            &[],
        ),
        mismatch: None,
    });
    // Memory Execution: the robot itself sees the object inside a container, closes it, does something
    // else, and must then act on what it saw (the cue is gone).
    v.push(Def {
        id: "exe_pudding_in_drawer",
        task_type: TaskType::MemoryExecution,
        scene: &KITCHEN_CABINET,
        instruction: "put the butter in the middle drawer and close it, stack the black bowl on the plate, then take out the chocolate pudding you saw in that drawer, put it on top of the cabinet and close the drawer",
        place: &[("chocolate_pudding_1", "wooden_cabinet_1_middle_region")],
        extra: &[],
        goal: &[
            "(In butter_1 wooden_cabinet_1_middle_region)",
            "(Close wooden_cabinet_1)",
            "(On akita_black_bowl_1 plate_1)",
            "(On chocolate_pudding_1 wooden_cabinet_1_top_side)",
            "(Close wooden_cabinet_1)",
        ],
        steps: &[
            ("open the middle drawer of the wooden cabinet", "open(wooden_cabinet_1_middle_region)", false),
            ("pick up the butter from the kitchen table", "pick(butter_1)", false),
            ("place the butter into the middle drawer", "place_in(butter_1, wooden_cabinet_1_middle_region)", false),
            ("close the middle drawer of the wooden cabinet", "close(wooden_cabinet_1_middle_region)", false),
            ("pick up the black bowl from the kitchen table", "pick(akita_black_bowl_1)", false),
            ("stack the black bowl on the plate", "stack(akita_black_bowl_1, plate_1)", false),
            ("open the middle drawer again, where the chocolate pudding is", "open(wooden_cabinet_1_middle_region)", false),
            ("pick up the chocolate pudding from the top drawer", "pick(chocolate_pudding_1)", false),
            ("place the chocolate pudding on top of the wooden cabinet", "place_on(chocolate_pudding_1, wooden_cabinet_1_top_side)", false),
            ("close the middle drawer of the wooden cabinet", "close(wooden_cabinet_1_middle_region)", false),
        ],
        disturbances: vec![],
        memory: memory(&["chocolate_pudding_1"], &[], &[]),
        mismatch: None,
    });
    v.push(Def {
        id: "exe_red_mug_in_microwave",
        task_type: TaskType::MemoryExecution,
        scene: &KITCHEN_MICROWAVE,
        instruction: "heat the porcelain mug in the microwave and close it, stack the white bowl on the plate, then take out the red mug you saw in the microwave, put it at the front of the table and close the microwave",
        place: &[("red_coffee_mug_1", "microwave_1_heating_region")],
        extra: &[],
        goal: &[
            "(In porcelain_mug_1 microwave_1_heating_region)",
            "(Close microwave_1)",
            "(On white_bowl_1 plate_1)",
            "(On red_coffee_mug_1 kitchen_table_front_region)",
            "(Close microwave_1)",
        ],
        steps: &[
            ("open the microwave", "open(microwave_1)", false),
            ("pick up the porcelain mug from the kitchen table", "pick(porcelain_mug_1)", false),
            ("place the porcelain mug into the heating region of the microwave", "place_in(porcelain_mug_1, microwave_1_heating_region)", false),
            ("close the microwave", "close(microwave_1)", false),
            ("pick up the white bowl from the kitchen table", "pick(white_bowl_1)", false),
            ("stack the white bowl on the plate", "stack(white_bowl_1, plate_1)", false),
            ("open the microwave again, where the red mug is", "open(microwave_1)", false),
            ("pick up the red coffee mug from the microwave", "pick(red_coffee_mug_1)", false),
            ("place the red coffee mug at the front of the kitchen table", "place_on(red_coffee_mug_1, kitchen_table_front_region)", false),
            ("close the microwave", "close(microwave_1)", false),
        ],
        disturbances: vec![],
        memory: memory(&["red_coffee_mug_1"], &[], &[]),
        mismatch: None,
    });
    v.push(Def {
        id: "exe_juice_in_drawer",
        task_type: TaskType::MemoryExecution,
        scene: &LIVING_BASKET,
        instruction: "put the butter in the top drawer of the white cabinet and close it, pack the alphabet soup into the basket, then fetch the orange juice you saw in that drawer, pack it too and close the drawer",
        place: &[("orange_juice_1", "white_cabinet_1_top_region")],
        extra: &[],
        goal: &[
            "(In butter_1 white_cabinet_1_top_region)",
            "(Close white_cabinet_1)",
            "(In alphabet_soup_1 basket_1_contain_region)",
            "(In orange_juice_1 basket_1_contain_region)",
            "(Close white_cabinet_1)",
        ],
        steps: &[
            ("open the top drawer of the white cabinet", "open(white_cabinet_1_top_region)", false),
            ("pick up the butter from the living room table", "pick(butter_1)", false),
            ("place the butter into the top drawer", "place_in(butter_1, white_cabinet_1_top_region)", false),
            ("close the top drawer of the white cabinet", "close(white_cabinet_1_top_region)", false),
            ("pick up the alphabet soup from the living room table", "pick(alphabet_soup_1)", false),
            ("place the alphabet soup into the basket", "place_in(alphabet_soup_1, basket_1_contain_region)", false),
            ("open the top drawer again, where the orange juice is", "open(white_cabinet_1_top_region)", false),
            ("pick up the orange juice from the top drawer", "pick(orange_juice_1)", false),
            ("place the orange juice into the basket", "place_in(orange_juice_1, basket_1_contain_region)", false),
            ("close the top drawer of the white cabinet", "close(white_cabinet_1_top_region)", false),
        ],
        disturbances: vec![],
        memory: memory(&["orange_juice_1"], &[], &[]),
        mismatch: None,
    });
    v
}

/// A task before compilation: everything [`compile`] needs to write its BDDL and `task.json`.
#[derive(Debug, Clone)]
pub struct Draft {
    /// Task id (its folder name).
    pub id: String,
    /// The task type (its parent folder).
    pub task_type: TaskType,
    /// The scene layout.
    pub scene: &'static SceneDef,
    /// The high-level instruction (BDDL `:language` too).
    pub instruction: String,
    /// Placement overrides: object → region key.
    pub place: Vec<(String, String)>,
    /// Extra `:init` atoms.
    pub extra: Vec<String>,
    /// The BDDL goal atoms.
    pub goal: Vec<String>,
    /// The steps: (instruction, canonical skill call, explore?).
    pub steps: Vec<(String, String, bool)>,
    /// Scheduled scene events.
    pub disturbances: Vec<Disturbance>,
    /// Memory notes.
    pub memory: MemoryNotes,
    /// Observation mismatching.
    pub mismatch: Option<Mismatch>,
}

fn build(def: Def) -> Result<Task, TaskError> {
    compile(&Draft {
        id: def.id.to_string(),
        task_type: def.task_type,
        scene: def.scene,
        instruction: def.instruction.to_string(),
        place: def
            .place
            .iter()
            .map(|(o, r)| (o.to_string(), r.to_string()))
            .collect(),
        extra: def.extra.iter().map(|a| a.to_string()).collect(),
        goal: def.goal.iter().map(|g| g.to_string()).collect(),
        steps: def
            .steps
            .iter()
            .map(|(i, k, e)| (i.to_string(), k.to_string(), *e))
            .collect(),
        disturbances: def.disturbances,
        memory: def.memory,
        mismatch: def.mismatch,
    })
}

/// Compiles a draft by the suite's rules: the BDDL text, one goal per step (the skill's effect,
/// keyed by the object it concerns), related objects (a step that opens a container to reach a
/// hidden object involves that object), a VideoQA item on the first step and 150-frame anchors.
///
/// # Errors
/// [`TaskError`] naming the draft when its BDDL or a skill call does not parse.
pub fn compile(def: &Draft) -> Result<Task, TaskError> {
    let place: Vec<(&str, &str)> = def
        .place
        .iter()
        .map(|(o, r)| (o.as_str(), r.as_str()))
        .collect();
    let extra: Vec<&str> = def.extra.iter().map(String::as_str).collect();
    let goal: Vec<&str> = def.goal.iter().map(String::as_str).collect();
    let text = bddl(def.scene, &def.instruction, &place, &extra, &goal);
    let scene = cerebra_world::Scene::parse(&text)
        .map_err(|e| TaskError::new(&def.id, format!("generated BDDL: {e}")))?;
    let info = SceneInfo::new(&scene);
    let mut steps = Vec::new();
    let hidden = def.memory.hidden_objects.clone();
    for (i, (instr, skill, explore)) in def.steps.iter().enumerate() {
        let skill = Skill::parse(skill).map_err(|e| TaskError::new(&def.id, e.to_string()))?;
        let pred = skill.effect();
        let subject = pred.subject().unwrap_or_default().to_string();
        let object = info.parts.get(&subject).cloned().unwrap_or(subject);
        let mut related: Vec<String> = skill
            .args
            .iter()
            .filter(|a| info.is_object(a))
            .cloned()
            .collect();
        // A step that opens a container to reach a hidden object involves that object.
        if skill.action == cerebra_world::ActionType::Open
            && let Some(next) = def.steps.get(i + 1)
            && let Some(h) = hidden.iter().find(|h| next.1.contains(h.as_str()))
        {
            related.push(h.clone());
        }
        steps.push(Step {
            instruction: instr.to_string(),
            goals: vec![StepGoal { object, pred }],
            skill,
            related_objects: related,
            mode: if *explore {
                StepMode::Explore
            } else {
                StepMode::Execute
            },
        });
    }
    let n = steps.len() as u64;
    let videoqa = steps
        .first()
        .map(|s| QaItem {
            question: format!("Did the robot {}?", s.skill.phrase()),
            query: QaQuery::Happened {
                pred: s.goals[0].pred.clone(),
            },
        })
        .into_iter()
        .collect();
    let spec = TaskSpec {
        schema: TASK_SCHEMA.into(),
        id: def.id.to_string(),
        task_type: def.task_type,
        instruction: def.instruction.to_string(),
        scene: "scene.bddl".into(),
        steps,
        disturbances: def.disturbances.clone(),
        memory: def.memory.clone(),
        mismatch: def.mismatch.clone(),
        videoqa,
        anchors: (0..n)
            .map(|s| Anchor {
                start: 150 * s,
                end: 150 * (s + 1),
            })
            .collect(),
    };
    let dir = Path::new(def.task_type.dir_name()).join(&def.id);
    Task::from_parts(spec, text, &dir)
}

/// The starter tasks, each checked by the symbolic verification loop.
///
/// # Errors
/// [`TaskError`] if a generated task fails its own check (a bug in this module).
pub fn starter_tasks() -> Result<Vec<Task>, TaskError> {
    let mut out = Vec::new();
    for def in defs() {
        let t = build(def)?;
        if let Some(e) = t.check().into_iter().next() {
            return Err(e);
        }
        out.push(t);
    }
    Ok(out)
}

/// Writes the starter suite under `root/<Type>/<id>/`.
///
/// # Errors
/// Generation or I/O errors, as text.
pub fn write_starter(root: &Path) -> Result<usize, String> {
    let tasks = starter_tasks().map_err(|e| e.to_string())?;
    for t in &tasks {
        t.save(&root.join(&t.dir)).map_err(|e| e.to_string())?;
    }
    Ok(tasks.len())
}
