//! LIBERO's problem classes: arena, workspace geometry, robot base, cameras; and the versions of
//! the coffee-table, kitchen and study classes in RoboCerebra's LIBERO fork ([`Flavor`]).

use crate::SceneError;

/// One of LIBERO's problem classes (`(problem NAME)` in a BDDL file).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProblemClass {
    /// `Libero_Tabletop_Manipulation` (`main_table`).
    Tabletop,
    /// `Libero_Kitchen_Tabletop_Manipulation` (`kitchen_table`).
    Kitchen,
    /// `Libero_Living_Room_Tabletop_Manipulation` (`living_room_table`).
    LivingRoom,
    /// `Libero_Study_Tabletop_Manipulation` (`study_table`).
    Study,
    /// `Libero_Floor_Manipulation` (`floor`).
    Floor,
    /// `Libero_Coffee_Table_Manipulation` (`coffee_table`).
    CoffeeTable,
}

/// A camera LIBERO sets on the arena: name, position, quaternion (wxyz), optional fovy.
#[derive(Debug, Clone, Copy)]
pub struct CameraSpec {
    /// Camera name.
    pub name: &'static str,
    /// World position.
    pub pos: [f64; 3],
    /// Orientation, wxyz.
    pub quat: [f64; 4],
}

/// Whose version of a problem class a scene is built with.
///
/// RoboCerebra's benchmark runs on a fork of LIBERO that redefines the coffee-table, kitchen and
/// study classes under LIBERO's own problem names (docs/protocol.md §4.1, §6.2–6.3): other
/// cameras, table-region zones at the table top, wider containment margins, a higher drop for the
/// study's movable objects and a few asset edits. The other classes are the same in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Flavor {
    /// LIBERO as released (hf-libero 0.1.4).
    #[default]
    Libero,
    /// RoboCerebra's LIBERO fork (the `LIBERO/` folder of the released RoboCerebra code).
    RoboCerebra,
}

/// File-name prefixes of RoboCerebraBench's BDDL files, one per scene.
pub const ROBOCEREBRA_PREFIXES: [&str; 3] = [
    "COFFEE_TABLESCENE_",
    "KITCHEN_TABLESCENE_",
    "STUDY_TABLESCENE_",
];

impl Flavor {
    /// RoboCerebra for a BDDL file named as RoboCerebraBench names them
    /// (`COFFEE_TABLESCENE_…`, `KITCHEN_TABLESCENE_…`, `STUDY_TABLESCENE_…`), else LIBERO.
    pub fn of_file(path: &std::path::Path) -> Flavor {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if ROBOCEREBRA_PREFIXES.iter().any(|p| name.starts_with(p)) {
            Flavor::RoboCerebra
        } else {
            Flavor::Libero
        }
    }
}

/// A region's containment test margins: `(extra above the box, extra below the box)` in m.
///
/// LIBERO: 0 above, 0.01 below, for object sites and table zones alike. RoboCerebra's fork
/// (`objects/site_object.py`, `objects/target_zones.py`): 0.05 above for both, 0.02 below an object
/// or fixture site, 0.01 below a table zone.
pub fn containment_margins(flavor: Flavor, table_zone: bool) -> (f64, f64) {
    match (flavor, table_zone) {
        (Flavor::Libero, _) => (0.0, 0.01),
        (Flavor::RoboCerebra, false) => (0.05, 0.02),
        (Flavor::RoboCerebra, true) => (0.05, 0.01),
    }
}

const FRONT: [f64; 4] = [0.560842, 0.430646, 0.430646, 0.560842];
// LIBERO writes 0.707107, not 1/√2; kept as written.
#[allow(clippy::approx_constant)]
const BIRD: CameraSpec = CameraSpec {
    name: "birdview",
    pos: [-0.2, 0.0, 3.0],
    quat: [0.707107, 0.0, 0.0, 0.707107],
};
const SIDE: CameraSpec = CameraSpec {
    name: "sideview",
    pos: [-0.0565177, 1.27612, 1.48796],
    quat: [0.00990507, 0.00687796, 0.591223, 0.806418],
};
const GALLERY: CameraSpec = CameraSpec {
    name: "galleryview",
    pos: [2.84455, 2.12797, 3.12862],
    quat: [0.422614, 0.233744, 0.416469, 0.770269],
};
const PAPER_Q: [f64; 4] = [0.512987, 0.352991, 0.442988, 0.644983];
const TABLE_AGENT_Q: [f64; 4] = [0.638018, 0.30485, 0.30485, 0.638018];
/// The agentview orientation RoboCerebra's fork writes in all three scenes.
const RC_AGENT_Q: [f64; 4] = [
    0.6380177736282349,
    0.3048497438430786,
    0.30484986305236816,
    0.6380177736282349,
];
const RC_GALLERY: CameraSpec = CameraSpec {
    name: "galleryview",
    pos: [2.844547668904445, 2.1279684793440667, 3.128616846013882],
    quat: [
        0.42261379957199097,
        0.23374411463737488,
        0.41646939516067505,
        0.7702690958976746,
    ],
};
const GROUND_AGENT_Q: [f64; 4] = [0.618217, 0.343231, 0.343231, 0.618218];

impl ProblemClass {
    /// From the lower-cased `(problem …)` name.
    pub fn from_problem(name: &str) -> Result<ProblemClass, SceneError> {
        Ok(match name.to_lowercase().as_str() {
            "libero_tabletop_manipulation" => ProblemClass::Tabletop,
            "libero_kitchen_tabletop_manipulation" => ProblemClass::Kitchen,
            "libero_living_room_tabletop_manipulation" => ProblemClass::LivingRoom,
            "libero_study_tabletop_manipulation" => ProblemClass::Study,
            "libero_floor_manipulation" => ProblemClass::Floor,
            "libero_coffee_table_manipulation" => ProblemClass::CoffeeTable,
            other => return Err(SceneError::UnknownProblem(other.to_string())),
        })
    }

    /// The workspace (table or floor) name regions refer to.
    pub fn workspace(self) -> &'static str {
        match self {
            ProblemClass::Tabletop => "main_table",
            ProblemClass::Kitchen => "kitchen_table",
            ProblemClass::LivingRoom => "living_room_table",
            ProblemClass::Study => "study_table",
            ProblemClass::Floor => "floor",
            ProblemClass::CoffeeTable => "coffee_table",
        }
    }

    /// The arena body that region sites are added to.
    pub fn workspace_body(self) -> &'static str {
        match self {
            ProblemClass::Tabletop | ProblemClass::Kitchen => "table",
            ProblemClass::LivingRoom => "living_room_table",
            ProblemClass::Study => "study_table",
            ProblemClass::Floor => "floor",
            ProblemClass::CoffeeTable => "coffee_table",
        }
    }

    /// Scene XML under LIBERO's assets.
    pub fn scene_xml(self) -> &'static str {
        match self {
            ProblemClass::Tabletop => "scenes/libero_tabletop_base_style.xml",
            ProblemClass::Kitchen => "scenes/libero_kitchen_tabletop_base_style.xml",
            ProblemClass::LivingRoom => "scenes/libero_living_room_tabletop_base_style.xml",
            ProblemClass::Study => "scenes/libero_study_base_style.xml",
            ProblemClass::Floor => "scenes/libero_floor_base_style.xml",
            ProblemClass::CoffeeTable => "scenes/libero_coffee_table_base_style.xml",
        }
    }

    /// `(floor texture, wall texture)` files.
    pub fn styles(self) -> (&'static str, &'static str) {
        match self {
            ProblemClass::Kitchen => ("gray_ceramic_tile.png", "yellow_linen_wall_texture.png"),
            ProblemClass::LivingRoom | ProblemClass::CoffeeTable => {
                ("seamless_wood_planks_floor.png", "light-gray-plaster.png")
            }
            _ => ("light-gray-floor-tile.png", "light-gray-plaster.png"),
        }
    }

    /// Table full size (x, y, thickness).
    pub fn table_full_size(self) -> [f64; 3] {
        match self {
            ProblemClass::LivingRoom => [0.70, 1.6, 0.024],
            ProblemClass::CoffeeTable => [0.70, 1.6, 0.024],
            _ => [1.0, 1.2, 0.05],
        }
    }

    /// The workspace offset.
    pub fn workspace_offset(self) -> [f64; 3] {
        match self {
            ProblemClass::Tabletop | ProblemClass::Kitchen => [0.0, 0.0, 0.90],
            ProblemClass::LivingRoom | ProblemClass::CoffeeTable => [0.0, 0.0, 0.41],
            ProblemClass::Study => [-0.2, 0.0, 0.867],
            ProblemClass::Floor => [0.0, 0.0, -0.035],
        }
    }

    /// Fixture z offset (`self.z_offset`).
    pub fn z_offset(self) -> f64 {
        match self {
            ProblemClass::Floor => -0.025,
            _ => 0.01 - self.table_full_size()[2],
        }
    }

    /// Table friction written into the table collision geom (table arenas only).
    pub fn table_friction(self) -> Option<[f64; 3]> {
        match self {
            ProblemClass::Tabletop => Some([0.6, 0.005, 0.0001]),
            ProblemClass::Kitchen => Some([1.0, 0.005, 0.0001]),
            _ => None,
        }
    }

    /// Whether the Panda stands on a Rethink mount (else on the ground).
    pub fn mounted(self) -> bool {
        matches!(
            self,
            ProblemClass::Tabletop | ProblemClass::Kitchen | ProblemClass::Study
        )
    }

    /// `base_xpos_offset` for this class.
    pub fn robot_xpos(self) -> [f64; 3] {
        let l = self.table_full_size()[0];
        match self {
            ProblemClass::Tabletop | ProblemClass::Kitchen => [-0.16 - l / 2.0, 0.0, 0.0],
            ProblemClass::Study => [-0.25 - l / 2.0, 0.0, 0.0],
            ProblemClass::LivingRoom => [-0.16 - l / 2.0, 0.0, 0.42],
            ProblemClass::CoffeeTable => [-0.16 - l / 2.0, 0.0, 0.41],
            ProblemClass::Floor => [-0.6, 0.0, 0.0],
        }
    }

    /// Local position of a TargetZone site in the workspace body, from the region centre.
    pub fn zone_pos(self, cx: f64, cy: f64) -> [f64; 3] {
        let o = self.workspace_offset();
        match self {
            ProblemClass::Kitchen => [cx + o[0], cy + o[1], o[2] + -0.90],
            ProblemClass::Study => [cx + o[0], cy + o[1], o[2]],
            ProblemClass::LivingRoom => [cx + o[0], cy + o[1], o[2]],
            _ => [cx, cy, 0.02],
        }
    }

    /// Local position of a TargetZone site for `flavor`. RoboCerebra's fork puts the zone of the
    /// region named `…table_region` at the table top (coffee z 0.42; kitchen 0.93 − 0.90 in the
    /// table body, world 0.905; study 0.87) and leaves the other zones at TargetZone's default z
    /// (0.02; kitchen 0.02 − 0.90), under the tables.
    pub fn zone_pos_for(self, flavor: Flavor, region: &str, cx: f64, cy: f64) -> [f64; 3] {
        if flavor == Flavor::Libero || !self.has_robocerebra_version() {
            return self.zone_pos(cx, cy);
        }
        let table = region.contains("table_region");
        let o = self.workspace_offset();
        match self {
            ProblemClass::CoffeeTable => [cx, cy, if table { 0.42 } else { 0.02 }],
            ProblemClass::Kitchen => [cx + o[0], cy + o[1], if table { 0.93 } else { 0.02 } - 0.90],
            _ => [cx + o[0], cy + o[1], if table { 0.87 } else { 0.02 }],
        }
    }

    /// Whether RoboCerebra's fork redefines this class (coffee table, kitchen, study).
    pub fn has_robocerebra_version(self) -> bool {
        matches!(
            self,
            ProblemClass::CoffeeTable | ProblemClass::Kitchen | ProblemClass::Study
        )
    }

    /// The z offset of a movable object's table-region sampler: 0.01 (LIBERO's
    /// `TableRegionSampler`), 0.05 in RoboCerebra's study class.
    pub fn object_z_offset(self, flavor: Flavor) -> f64 {
        match (flavor, self) {
            (Flavor::RoboCerebra, ProblemClass::Study) => 0.05,
            _ => 0.01,
        }
    }

    /// The cameras the class sets for `flavor`, in the order it sets them. RoboCerebra's fork:
    /// coffee agentview (1.28792, 0, 1.61553), galleryview, canonical_agentview; kitchen agentview
    /// (0.85861, 0, 1.81035), frontview, galleryview (no paperview); study agentview
    /// (0.95861, 0, 1.81035), frontview, galleryview, paperview. Cameras the scene XML already has
    /// (frontview, birdview, sideview) keep its poses.
    pub fn cameras_for(self, flavor: Flavor) -> Vec<CameraSpec> {
        if flavor == Flavor::Libero || !self.has_robocerebra_version() {
            return self.cameras();
        }
        let agent = |pos| CameraSpec {
            name: "agentview",
            pos,
            quat: RC_AGENT_Q,
        };
        let front = CameraSpec {
            name: "frontview",
            pos: [1.0, 0.0, 1.48],
            quat: [0.56, 0.43, 0.43, 0.56],
        };
        match self {
            ProblemClass::CoffeeTable => vec![
                agent([1.2879197620252157, 0.0, 1.6155250360558634]),
                RC_GALLERY,
                CameraSpec {
                    name: "canonical_agentview",
                    pos: [0.5386131746834771, 0.0, 0.7903500240372423],
                    quat: RC_AGENT_Q,
                },
            ],
            ProblemClass::Kitchen => vec![
                agent([0.8586131746834771, 0.0, 1.8103500240372423]),
                front,
                RC_GALLERY,
            ],
            _ => vec![
                agent([0.9586131746834771, 0.0, 1.8103500240372423]),
                front,
                RC_GALLERY,
                CameraSpec {
                    name: "paperview",
                    pos: [2.1, 0.535, 2.075],
                    quat: [0.513, 0.353, 0.443, 0.645],
                },
            ],
        }
    }

    /// The cameras LIBERO sets, in the order it sets them.
    pub fn cameras(self) -> Vec<CameraSpec> {
        let front = |pos| CameraSpec {
            name: "frontview",
            pos,
            quat: FRONT,
        };
        let agent = |pos, quat| CameraSpec {
            name: "agentview",
            pos,
            quat,
        };
        let paper = |pos| CameraSpec {
            name: "paperview",
            pos,
            quat: PAPER_Q,
        };
        match self {
            ProblemClass::Tabletop => vec![
                front([1.0, 0.0, 1.48]),
                BIRD,
                agent([0.6586131746834771, 0.0, 1.6103500240372423], TABLE_AGENT_Q),
                SIDE,
                GALLERY,
            ],
            ProblemClass::Kitchen => vec![
                front([1.0, 0.0, 1.48]),
                BIRD,
                agent([0.6586131746834771, 0.0, 1.6103500240372423], TABLE_AGENT_Q),
                SIDE,
                GALLERY,
                paper([2.1, 0.535, 2.075]),
            ],
            ProblemClass::Study => vec![
                front([1.0, 0.0, 1.48]),
                BIRD,
                agent([0.4586131746834771, 0.0, 1.6103500240372423], TABLE_AGENT_Q),
                SIDE,
                GALLERY,
                paper([2.1, 0.535, 2.075]),
            ],
            ProblemClass::LivingRoom | ProblemClass::CoffeeTable => vec![
                front([1.5, 0.0, 0.9]),
                BIRD,
                agent([0.6065773716836134, 0.0, 0.96], GROUND_AGENT_Q),
                SIDE,
                GALLERY,
                paper([2.1, 0.735, 1.875]),
            ],
            ProblemClass::Floor => vec![
                front([1.0, 0.0, 0.65]),
                BIRD,
                agent(
                    [0.8965773716836134, 5.216182733499864e-07, 0.65],
                    GROUND_AGENT_Q,
                ),
                SIDE,
                GALLERY,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(class: ProblemClass, flavor: Flavor, name: &str) -> Option<CameraSpec> {
        class
            .cameras_for(flavor)
            .into_iter()
            .find(|c| c.name == name)
    }

    #[test]
    fn robocerebra_agentviews() {
        let rc = Flavor::RoboCerebra;
        let near = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-5);
        let coffee = cam(ProblemClass::CoffeeTable, rc, "agentview").unwrap();
        assert!(near(coffee.pos, [1.28792, 0.0, 1.61553]));
        let kitchen = cam(ProblemClass::Kitchen, rc, "agentview").unwrap();
        assert!(near(kitchen.pos, [0.85861, 0.0, 1.81035]));
        let study = cam(ProblemClass::Study, rc, "agentview").unwrap();
        assert!(near(study.pos, [0.95861, 0.0, 1.81035]));
        for c in [coffee, kitchen, study] {
            assert!((c.quat[0] - 0.638018).abs() < 1e-6 && (c.quat[1] - 0.30485).abs() < 1e-6);
        }
        assert!(cam(ProblemClass::CoffeeTable, rc, "canonical_agentview").is_some());
        assert!(cam(ProblemClass::Kitchen, rc, "paperview").is_none());
        assert!(cam(ProblemClass::Study, rc, "paperview").is_some());
        // LIBERO's own classes are untouched
        for class in [
            ProblemClass::Kitchen,
            ProblemClass::Study,
            ProblemClass::CoffeeTable,
        ] {
            let a = cam(class, Flavor::Libero, "agentview").unwrap();
            let b = class
                .cameras()
                .into_iter()
                .find(|c| c.name == "agentview")
                .unwrap();
            assert_eq!(a.pos, b.pos);
        }
        assert_eq!(
            ProblemClass::Tabletop.cameras_for(rc).len(),
            ProblemClass::Tabletop.cameras().len()
        );
    }

    #[test]
    fn robocerebra_table_zones_sit_at_the_table_top() {
        let rc = Flavor::RoboCerebra;
        let z = |c: ProblemClass, r: &str| c.zone_pos_for(rc, r, 0.1, 0.2);
        // coffee: z 0.42 in the coffee table body (at the origin), the others at 0.02
        assert_eq!(
            z(ProblemClass::CoffeeTable, "coffee_table_table_region"),
            [0.1, 0.2, 0.42]
        );
        assert_eq!(
            z(ProblemClass::CoffeeTable, "coffee_table_a_init_region"),
            [0.1, 0.2, 0.02]
        );
        // kitchen: 0.93 − 0.90 in the table body at z 0.875, world 0.905; the others −0.88
        let k = z(ProblemClass::Kitchen, "kitchen_table_table_region");
        assert!((k[2] - 0.03).abs() < 1e-12 && (0.875 + k[2] - 0.905).abs() < 1e-12);
        let k = z(ProblemClass::Kitchen, "kitchen_table_a_init_region");
        assert!((k[2] + 0.88).abs() < 1e-12);
        // study: workspace offset in x, z 0.87 for the table region
        assert_eq!(
            z(ProblemClass::Study, "study_table_table_region"),
            [-0.1, 0.2, 0.87]
        );
        assert_eq!(
            z(ProblemClass::Study, "study_table_a_init_region"),
            [-0.1, 0.2, 0.02]
        );
        // LIBERO's zones are unchanged
        for c in [
            ProblemClass::Kitchen,
            ProblemClass::Study,
            ProblemClass::CoffeeTable,
        ] {
            assert_eq!(
                c.zone_pos_for(Flavor::Libero, "x_table_region", 0.1, 0.2),
                c.zone_pos(0.1, 0.2)
            );
        }
    }

    #[test]
    fn robocerebra_margins_and_drops() {
        assert_eq!(containment_margins(Flavor::Libero, false), (0.0, 0.01));
        assert_eq!(containment_margins(Flavor::Libero, true), (0.0, 0.01));
        assert_eq!(
            containment_margins(Flavor::RoboCerebra, false),
            (0.05, 0.02)
        );
        assert_eq!(containment_margins(Flavor::RoboCerebra, true), (0.05, 0.01));
        assert_eq!(
            ProblemClass::Study.object_z_offset(Flavor::RoboCerebra),
            0.05
        );
        assert_eq!(ProblemClass::Study.object_z_offset(Flavor::Libero), 0.01);
        assert_eq!(
            ProblemClass::Kitchen.object_z_offset(Flavor::RoboCerebra),
            0.01
        );
        assert_eq!(
            ProblemClass::CoffeeTable.object_z_offset(Flavor::RoboCerebra),
            0.01
        );
    }

    #[test]
    fn flavor_from_robocerebra_file_names() {
        use std::path::Path;
        let rc = |n: &str| Flavor::of_file(Path::new(n));
        assert_eq!(
            rc("Ideal/case1/COFFEE_TABLESCENE_x.bddl"),
            Flavor::RoboCerebra
        );
        assert_eq!(rc("KITCHEN_TABLESCENE_x.bddl"), Flavor::RoboCerebra);
        assert_eq!(rc("STUDY_TABLESCENE_x.bddl"), Flavor::RoboCerebra);
        assert_eq!(rc("libero_90/KITCHEN_SCENE3_x.bddl"), Flavor::Libero);
        assert_eq!(rc("STUDY_SCENE1_x.bddl"), Flavor::Libero);
        assert_eq!(rc("scene.bddl"), Flavor::Libero);
    }
}
