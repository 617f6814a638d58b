//! The benchmark harness: episodes on the symbolic backend, the six task types, protocols and
//! switching modes, metrics, the resumable journal, shards and reports.

pub mod episode;
pub mod starter;
