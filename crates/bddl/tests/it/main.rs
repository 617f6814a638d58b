//! Integration tests of cerebra-bddl: the shipped LIBERO files, deliberately broken files, and
//! property tests of the parser and printer.

mod broken;
mod libero;
mod props;
mod spans;
mod vocab;
