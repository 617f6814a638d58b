//! The LIBERO asset catalog.
