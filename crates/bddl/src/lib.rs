//! LIBERO BDDL: parser, printer and validator.

mod vocabulary;

pub use vocabulary::{CategoryRole, Vocabulary};
