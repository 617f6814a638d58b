//! A LIBERO-compatible environment on MuJoCo: compose and compile a BDDL task, reset it as
//! LIBERO does (seeded fixture placement, init rows), evaluate LIBERO's goal predicates.
//!
//! - [`CompiledTask`]: a BDDL task composed by `cerebra-scene` and compiled by `cerebra-sim`;
//!   [`CompiledTask::reset`] is LIBERO's `seed` + `reset` (+ `set_init_state`, rows read by
//!   [`init_row`]), [`CompiledTask::evaluate_goal`] its goal check.
//! - [`Env`]: the Gymnasium-shaped `reset` / `step` with LIBERO's observation keys and offscreen
//!   camera images ([`EnvConfig`], [`ObsTiming`]).
//! - [`Controller`]: the 20 Hz control loop, OSC_POSE on the arm and the gripper ramp over
//!   [`SUBSTEPS`] substeps of 2 ms.
//! - [`predicates`]: LIBERO's physical predicates; [`monitors`]: RoboCerebra's goal.json
//!   monitor; [`bench`](mod@bench): `cerebra bench sim`.
//!
//! ```
//! use cerebra_env::predicates::in_box;
//! use cerebra_env::{EnvConfig, SUBSTEPS, body_of};
//! use cerebra_sim::{Model, ObjKind, Sim};
//!
//! // LIBERO's defaults: two cameras, episodes of 1000 control steps of 25 physics substeps.
//! let config = EnvConfig::default();
//! assert_eq!(config.cameras, ["agentview", "robot0_eye_in_hand"]);
//! assert_eq!((config.horizon, SUBSTEPS), (1000, 25));
//!
//! // `in` tests an object's root body (`{name}_main`) against a region site's box, its top
//! // raised by a containment margin.
//! let model = Model::from_xml_str(
//!     r#"<mujoco><worldbody>
//!       <site name="plate_1_contain_region" type="box" pos="0 0 0.9" size="0.1 0.1 0.02"/>
//!       <body name="bowl_1_main" pos="0.05 0 0.93"/>
//!     </worldbody></mujoco>"#,
//! )?;
//! let sim = Sim::new(&model)?;
//! let bowl = sim.xpos(body_of(&sim, "bowl_1").unwrap()).unwrap();
//! let region = sim.id(ObjKind::Site, "plate_1_contain_region")?;
//! assert!(!in_box(&sim, region, bowl, (0.0, 0.0)));
//! assert!(in_box(&sim, region, bowl, (0.02, 0.0)));
//! # Ok::<(), cerebra_sim::SimError>(())
//! ```

mod control_loop;
mod env;
mod gym;
pub use control_loop::{Controller, RobotIds, SUBSTEPS};
pub use gym::{Env, EnvConfig, GymObservation, Image, ObsTiming, StepResult};
pub mod bench;
pub mod monitors;
pub mod predicates;
pub mod render_bench;
pub use env::*;
