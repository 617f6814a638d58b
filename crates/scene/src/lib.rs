//! BDDL problem + LIBERO assets → MJCF text, with LIBERO's merge, naming and qpos layout.
//!
//! - [`ProblemSpec`] is the flat view of a BDDL problem that scene building needs, read with
//!   `cerebra-bddl` (the one BDDL parser of the workspace).
//! - [`compose`] / [`ComposedScene::from_bddl_file`] build the MJCF the way robosuite 1.4 and LIBERO
//!   merge arena, robot, gripper, mount, objects and fixtures.
//! - [`init_file`] reads LIBERO's `.init` / `.pruned_init` files without Python.
//! - [`rng`] reproduces NumPy's legacy `RandomState` (MT19937) for LIBERO's reset draws.
//!
//! This crate has no MuJoCo dependency: it produces text; `cerebra-sim` compiles it.
//!
//! ```
//! use cerebra_scene::rng::RandomState;
//!
//! // LIBERO's reset draws come from NumPy's legacy generator: `RandomState(0).random_sample()`.
//! let mut r = RandomState::new(0);
//! assert_eq!(r.random_sample(), 0.5488135039273248);
//! ```

mod compose;
mod error;
pub mod init_file;
pub mod placement;
mod problem;
pub mod rng;
mod task;
pub mod xml;

pub use compose::{
    AssetPaths, ComposedScene, ObjectInfo, ROBOCEREBRA_BOTTOM_AT_ZERO, ROBOCEREBRA_TEXTURES,
    SiteInfo, compose, compose_as, object_xml,
};
pub use error::SceneError;
pub use problem::{CameraSpec, Flavor, ProblemClass, ROBOCEREBRA_PREFIXES, containment_margins};
pub use task::{ProblemSpec, RegionSpec};
