//! Errors of scene building.

use thiserror::Error;

/// Everything that can go wrong turning a BDDL problem into MJCF.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A file could not be read.
    #[error("could not read {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// Cause.
        message: String,
    },
    /// An XML file is malformed.
    #[error("malformed XML in {path}: {message}")]
    Xml {
        /// The file.
        path: String,
        /// Cause.
        message: String,
    },
    /// A BDDL file is malformed.
    #[error("malformed BDDL in {path}: {message}")]
    Bddl {
        /// The file.
        path: String,
        /// Cause.
        message: String,
    },
    /// The problem class is not one LIBERO has.
    #[error("unknown problem class {0:?}")]
    UnknownProblem(String),
    /// An object category has no asset.
    #[error("no asset for category {category:?} (instance {instance:?})")]
    UnknownCategory {
        /// Category.
        category: String,
        /// Instance.
        instance: String,
    },
    /// A region names something that has no matching site.
    #[error("region {0:?} resolves to no site")]
    UnresolvedRegion(String),
    /// An asset file lacks an element LIBERO requires.
    #[error("{path}: {message}")]
    Asset {
        /// The file.
        path: String,
        /// What is missing.
        message: String,
    },
    /// The placement sampler gave up.
    #[error("could not place {0:?} after 5000 tries")]
    Placement(String),
    /// An init-state file is malformed.
    #[error("malformed init-state file {path}: {message}")]
    InitFile {
        /// The file.
        path: String,
        /// Cause.
        message: String,
    },
}
