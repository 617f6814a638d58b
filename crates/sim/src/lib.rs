//! MuJoCo simulation.
