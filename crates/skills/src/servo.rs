//! Closed-loop pose following through the 7-D OSC_POSE action.
//!
//! robosuite's OSC_POSE re-bases its goal on the current pose every step: the action's first
//! three entries scaled by 0.05 m and the next three by 0.5 rad (world-frame axis-angle) are
//! the offset of that step's goal. A waypoint is therefore reached by recomputing the offset
//! from the measured pose every step until the error is small.

use crate::math::{Mat3, axis_angle, mat_mul, norm, scale, sub, transpose};

/// Metres per unit of translation action.
pub const POS_SCALE: f64 = 0.05;
/// Radians per unit of rotation action.
pub const ROT_SCALE: f64 = 0.5;

/// A pose to reach with the gripper held at `grip` (−1 open, +1 closed, 0 keep).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Grip-site position.
    pub pos: [f64; 3],
    /// Grip-site rotation.
    pub rot: Mat3,
    /// Gripper action.
    pub grip: f64,
}

/// The action towards `target` from the pose `(pos, rot)`, with translation speed capped at
/// `speed` (a fraction of the action range) and a proportional gain `gain`.
pub fn action(pos: [f64; 3], rot: &Mat3, target: &Target, speed: f64, gain: f64) -> [f64; 7] {
    let e = sub(target.pos, pos);
    let mut t = scale(e, gain / POS_SCALE);
    // Horizontal and vertical parts are capped separately, so that a long descent still
    // corrects a small horizontal error.
    let h = (t[0] * t[0] + t[1] * t[1]).sqrt();
    if h > speed {
        t[0] *= speed / h;
        t[1] *= speed / h;
    }
    t[2] = t[2].clamp(-speed, speed);
    let w = axis_angle(&mat_mul(&target.rot, &transpose(rot)));
    let mut r = scale(w, 1.0 / ROT_SCALE);
    let rn = norm(r);
    if rn > 1.0 {
        r = scale(r, 1.0 / rn);
    }
    [t[0], t[1], t[2], r[0], r[1], r[2], target.grip]
}

/// Position and rotation errors (m, rad) of `(pos, rot)` from `target`.
pub fn error(pos: [f64; 3], rot: &Mat3, target: &Target) -> (f64, f64) {
    (
        norm(sub(target.pos, pos)),
        norm(axis_angle(&mat_mul(&target.rot, &transpose(rot)))),
    )
}
