//! MuJoCo simulation: the only crate of the workspace that links `mujoco-rs`.
//!
//! - [`Model`] compiles MJCF text (from `cerebra-scene`) and resolves names to ids once.
//! - [`Sim`] owns one `MjData` on a shared model: step, forward, flat state, contacts,
//!   kinematics (site poses, Jacobians, the mass matrix) and actuator controls.
//! - [`Renderer`] draws RGB and depth images offscreen through EGL, one renderer per thread,
//!   with the visual meshes at a chosen [`MeshDetail`].
//! - [`mujoco_version`] and [`render_check`] are what `cerebra doctor` reports.
//!
//! What this crate does not do: it knows no BDDL, no LIBERO naming and no control law.
//! Every id handed to MuJoCo is validated first, because MuJoCo's errors abort the process.
//!
//! ```
//! use cerebra_sim::{Model, ObjKind, Sim};
//!
//! // A 10 cm cube dropped from 0.5 m comes to rest on the floor and touches it.
//! let model = Model::from_xml_str(
//!     r#"<mujoco>
//!       <option timestep="0.002"/>
//!       <worldbody>
//!         <geom name="floor" type="plane" size="1 1 0.1"/>
//!         <body name="cube" pos="0 0 0.5">
//!           <freejoint/>
//!           <geom name="cube" type="box" size="0.05 0.05 0.05" mass="0.1"/>
//!         </body>
//!       </worldbody>
//!     </mujoco>"#,
//! )?;
//! assert_eq!((model.nq(), model.nv()), (7, 6));
//! let mut sim = Sim::new(&model)?;
//! let cube = sim.id(ObjKind::Body, "cube")?;
//! for _ in 0..500 {
//!     sim.step();
//! }
//! assert!((sim.time() - 1.0).abs() < 1e-9);
//! let z = sim.xpos(cube).unwrap()[2];
//! assert!((z - 0.05).abs() < 2e-3, "the cube's centre is at {z} m");
//! assert!(sim.contacts().iter().any(|c| c.dist < 1e-3));
//! # Ok::<(), cerebra_sim::SimError>(())
//! ```

mod error;
mod lod;
mod model;
mod render;
mod sim;

pub use error::SimError;
pub use lod::{MeshCounts, MeshDetail};
pub use model::{Model, ObjKind};
pub use render::{
    MAX_MARKERS, Marker, RenderReport, RenderSettings, Renderer, flip_rows, render_check,
};
pub use sim::{Contact, Sim};

/// The version string of the MuJoCo library loaded at run time, e.g. `"3.17.0"`.
pub fn mujoco_version() -> String {
    mujoco_rs::mujoco_version().to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_the_pinned_one() {
        assert_eq!(super::mujoco_version(), "3.17.0");
    }
}
