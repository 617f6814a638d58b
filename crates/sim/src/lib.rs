//! MuJoCo simulation: the only crate of the workspace that links `mujoco-rs`.
//!
//! - [`Model`] compiles MJCF text (from `cerebra-scene`) and resolves names to ids once.
//! - [`Sim`] owns one `MjData` on a shared model: step, forward, flat state, contacts,
//!   kinematics (site poses, Jacobians, the mass matrix) and actuator controls.
//! - [`Renderer`] draws RGB and depth images offscreen through EGL, one renderer per thread.
//! - [`mujoco_version`] and [`render_check`] are what `cerebra doctor` reports.
//!
//! What this crate does not do: it knows no BDDL, no LIBERO naming and no control law.
//! Every id handed to MuJoCo is validated first, because MuJoCo's errors abort the process.

mod error;
mod model;
mod render;
mod sim;

pub use error::SimError;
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
