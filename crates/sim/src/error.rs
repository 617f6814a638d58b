//! The error type of the simulation crate.

use thiserror::Error;

/// Everything that can go wrong when loading, stepping or rendering a model.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// MuJoCo rejected the MJCF text.
    #[error("mujoco could not compile the model: {message}")]
    Compile {
        /// MuJoCo's own message.
        message: String,
    },
    /// A name was looked up that the model does not have.
    #[error("the model has no {kind} named {name:?}")]
    UnknownName {
        /// What was looked up (body, site, joint, camera, ...).
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A flat array had the wrong length.
    #[error("{what} has {got} values, expected {needed}")]
    Length {
        /// Which array.
        what: &'static str,
        /// Length given.
        got: usize,
        /// Length needed.
        needed: usize,
    },
    /// The offscreen renderer could not be created or could not draw.
    #[error("offscreen rendering failed: {message}")]
    Render {
        /// What failed.
        message: String,
    },
    /// A requested image size exceeds what the renderer allows.
    #[error("image size {width}x{height} is not allowed: {reason}")]
    ImageSize {
        /// Requested width.
        width: usize,
        /// Requested height.
        height: usize,
        /// Why not.
        reason: &'static str,
    },
    /// Writing an image failed.
    #[error("could not write {path}: {message}")]
    Io {
        /// File path.
        path: String,
        /// Cause.
        message: String,
    },
}
