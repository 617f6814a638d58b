//! LIBERO's problem classes: arena, workspace geometry, robot base, cameras.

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
