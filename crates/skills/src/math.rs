//! Small rotation and vector helpers (row-major 3×3 matrices, as MuJoCo stores them): the
//! workspace's one math module, `cerebra-geom`, under its old path.

pub use cerebra_geom::*;
