//! Integration tests against the installed LIBERO data. They fail (never skip) when it is missing.

mod bddl_scan;
mod catalog;
mod files;
mod install;
mod render;
mod robocerebra;
mod testutil;
