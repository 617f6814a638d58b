//! Poses and rotations: the small math every layer shares.
//!
//! Vectors are `[f64; 3]`; rotations are row-major 3×3 matrices ([`Mat3`], as MuJoCo stores
//! `xmat`); quaternions are `[f64; 4]` and every function that takes one says its order in its
//! name (`wxyz`, MuJoCo's, or `xyzw`, robosuite's and LIBERO's observations). The formulas follow
//! robosuite's `transform_utils` term for term, so results match it to the last bit where the
//! callers need that (OSC goals, LIBERO's placement).
//!
//! No dependencies, no allocation.
//!
//! ```
//! use cerebra_geom::{axis_angle, column, mat_vec, rot_z};
//!
//! // A quarter turn about z takes x to y, and its axis-angle is (0, 0, π/2).
//! let r = rot_z(std::f64::consts::FRAC_PI_2);
//! let y = mat_vec(&r, [1.0, 0.0, 0.0]);
//! assert!((y[1] - 1.0).abs() < 1e-12 && y[0].abs() < 1e-12);
//! assert!((axis_angle(&r)[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
//! assert_eq!(column(&r, 2), [0.0, 0.0, 1.0]);
//! ```

use std::f64::consts::{PI, TAU};

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// A row-major 3×3 rotation.
pub type Mat3 = [f64; 9];

/// The identity rotation.
pub const IDENTITY: Mat3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// `a − b`.
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s · a`.
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Euclidean norm.
pub fn norm(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Dot product.
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a / |a|` (zero stays zero).
pub fn unit(a: Vec3) -> Vec3 {
    let n = norm(a);
    if n < 1e-12 { a } else { scale(a, 1.0 / n) }
}

/// `R · v`.
pub fn mat_vec(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
        r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
        r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
    ]
}

/// `Rᵀ · v`.
pub fn mat_t_vec(r: &Mat3, v: Vec3) -> Vec3 {
    [
        r[0] * v[0] + r[3] * v[1] + r[6] * v[2],
        r[1] * v[0] + r[4] * v[1] + r[7] * v[2],
        r[2] * v[0] + r[5] * v[1] + r[8] * v[2],
    ]
}

/// `A · B`.
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            m[i * 3 + j] = (0..3).map(|k| a[i * 3 + k] * b[k * 3 + j]).sum();
        }
    }
    m
}

/// `Aᵀ`.
pub fn transpose(a: &Mat3) -> Mat3 {
    [a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]]
}

/// The matrix whose columns are `x`, `y`, `z`.
pub fn from_columns(x: Vec3, y: Vec3, z: Vec3) -> Mat3 {
    [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]]
}

/// Column `i` of `r`.
pub fn column(r: &Mat3, i: usize) -> Vec3 {
    [r[i], r[3 + i], r[6 + i]]
}

/// Rotation by `a` radians about the unit `axis` (Rodrigues).
pub fn rot_axis(axis: [f64; 3], a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    let [x, y, z] = axis;
    let t = 1.0 - c;
    [
        c + x * x * t,
        x * y * t - z * s,
        x * z * t + y * s,
        y * x * t + z * s,
        c + y * y * t,
        y * z * t - x * s,
        z * x * t - y * s,
        z * y * t + x * s,
        c + z * z * t,
    ]
}

/// Rotation by `a` radians about world z.
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]
}

/// The rotation vector (axis · angle) of `r`, angle in [0, π].
pub fn axis_angle(r: &Mat3) -> Vec3 {
    let cos = ((r[0] + r[4] + r[8] - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let v = [r[7] - r[5], r[2] - r[6], r[3] - r[1]];
    let s = norm(v);
    if angle < 1e-9 {
        return [0.0; 3];
    }
    if s > 1e-6 {
        return scale(v, angle / s);
    }
    // Near π: the axis is the column of (R + I) with the largest norm.
    let cols = [
        [r[0] + 1.0, r[3], r[6]],
        [r[1], r[4] + 1.0, r[7]],
        [r[2], r[5], r[8] + 1.0],
    ];
    let best = cols
        .iter()
        .copied()
        .max_by(|a, b| norm(*a).total_cmp(&norm(*b)))
        .unwrap_or([1.0, 0.0, 0.0]);
    scale(unit(best), angle)
}

/// robosuite `axisangle2quat` then `quat2mat`: the rotation of an axis-angle vector (angle = its
/// norm; below 1e-15 the identity).
pub fn axis_angle_to_mat(v: Vec3) -> Mat3 {
    let angle = norm(v);
    if angle.abs() < 1e-15 {
        return IDENTITY;
    }
    let axis = [v[0] / angle, v[1] / angle, v[2] / angle];
    let s = (angle / 2.0).sin();
    quat_xyzw_to_mat([axis[0] * s, axis[1] * s, axis[2] * s, (angle / 2.0).cos()])
}

/// robosuite `quat2mat`: the row-major rotation of an xyzw quaternion, normalised first (a
/// quaternion of squared norm below 1e-16 gives the identity).
pub fn quat_xyzw_to_mat(q: [f64; 4]) -> Mat3 {
    let [x, y, z, w] = q;
    let n = x * x + y * y + z * z + w * w;
    if n < 1e-16 {
        return IDENTITY;
    }
    let s = 2.0 / n;
    let (xx, yy, zz) = (x * x * s, y * y * s, z * z * s);
    let (xy, xz, yz) = (x * y * s, x * z * s, y * z * s);
    let (wx, wy, wz) = (w * x * s, w * y * s, w * z * s);
    [
        1.0 - (yy + zz),
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - (xx + zz),
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - (xx + yy),
    ]
}

/// [`quat_xyzw_to_mat`] of a wxyz quaternion (MuJoCo's order).
pub fn quat_wxyz_to_mat(q: [f64; 4]) -> Mat3 {
    let [w, x, y, z] = q;
    quat_xyzw_to_mat([x, y, z, w])
}

/// The xyzw quaternion of a rotation by `angle` about coordinate axis `axis` (0 = x, 1 = y,
/// anything else = z).
pub fn quat_xyzw_about(axis: usize, angle: f64) -> [f64; 4] {
    let (s, c) = ((angle / 2.0).sin(), (angle / 2.0).cos());
    match axis {
        0 => [s, 0.0, 0.0, c],
        1 => [0.0, s, 0.0, c],
        _ => [0.0, 0.0, s, c],
    }
}

/// robosuite `quat_multiply(q1, q0)` on xyzw quaternions: `q1 ⊗ q0`.
pub fn quat_mul_xyzw(q1: [f64; 4], q0: [f64; 4]) -> [f64; 4] {
    let [x0, y0, z0, w0] = q0;
    let [x1, y1, z1, w1] = q1;
    [
        x1 * w0 + y1 * z0 - z1 * y0 + w1 * x0,
        -x1 * z0 + y1 * w0 + z1 * x0 + w1 * y0,
        x1 * y0 - y1 * x0 + z1 * w0 + w1 * z0,
        -x1 * x0 - y1 * y0 - z1 * z0 + w1 * w0,
    ]
}

/// Hamilton product `a ⊗ b` of wxyz quaternions.
pub fn quat_mul_wxyz(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// A wxyz quaternion scaled to unit norm (zero gives the identity).
pub fn quat_normalized_wxyz(q: [f64; 4]) -> [f64; 4] {
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 0.0 {
        q.map(|x| x / n)
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

/// `v` rotated by the unit wxyz quaternion `q` (`q ⊗ v ⊗ q*`).
pub fn quat_rotate_wxyz(q: [f64; 4], v: Vec3) -> Vec3 {
    let qv = quat_mul_wxyz(
        quat_mul_wxyz(q, [0.0, v[0], v[1], v[2]]),
        [q[0], -q[1], -q[2], -q[3]],
    );
    [qv[1], qv[2], qv[3]]
}

/// Yaw of a direction in the xy plane.
pub fn yaw_of(v: Vec3) -> f64 {
    v[1].atan2(v[0])
}

/// `a` wrapped into (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = a % TAU;
    if x > PI {
        x -= TAU;
    }
    if x <= -PI {
        x += TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < tol)
    }

    #[test]
    fn axis_angle_of_z_rotation() {
        let v = axis_angle(&rot_z(0.7));
        assert!((v[2] - 0.7).abs() < 1e-12 && v[0].abs() < 1e-12);
        let v = axis_angle(&rot_z(PI));
        assert!((norm(v) - PI).abs() < 1e-9);
        assert!((v[2].abs() - PI).abs() < 1e-9);
    }

    #[test]
    fn axis_angle_round_trips() {
        for v in [[0.1, -0.2, 0.3], [0.0, 0.0, 1.2], [-0.5, 0.4, 0.0]] {
            assert!(close(&axis_angle(&axis_angle_to_mat(v)), &v, 1e-12));
        }
        assert_eq!(axis_angle_to_mat([0.0; 3]), IDENTITY);
        assert!(close(
            &axis_angle_to_mat([0.0, 0.0, 0.4]),
            &rot_z(0.4),
            1e-15
        ));
    }

    #[test]
    fn quaternion_orders_agree() {
        let q = quat_xyzw_about(2, 0.9);
        let m = quat_xyzw_to_mat(q);
        assert!(close(&m, &rot_z(0.9), 1e-15));
        assert_eq!(quat_wxyz_to_mat([q[3], q[0], q[1], q[2]]), m);
        // xyzw and wxyz products are the same rotation.
        let (a, b) = (quat_xyzw_about(0, 0.3), quat_xyzw_about(1, -1.1));
        let p = quat_mul_xyzw(a, b);
        let w = |q: [f64; 4]| [q[3], q[0], q[1], q[2]];
        assert!(close(&w(p), &quat_mul_wxyz(w(a), w(b)), 1e-15));
        let v = [0.3, -0.7, 0.2];
        let r = quat_rotate_wxyz(quat_normalized_wxyz(w(p)), v);
        assert!(close(&r, &mat_vec(&quat_xyzw_to_mat(p), v), 1e-15));
        assert_eq!(quat_normalized_wxyz([0.0; 4]), [1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn matrix_helpers() {
        let (a, b) = (rot_z(0.3), axis_angle_to_mat([0.2, 0.1, -0.4]));
        assert!(close(&mat_mul(&a, &transpose(&a)), &IDENTITY, 1e-15));
        let v = [1.0, 2.0, 3.0];
        assert!(close(&mat_t_vec(&b, mat_vec(&b, v)), &v, 1e-12));
        let m = from_columns(column(&b, 0), column(&b, 1), column(&b, 2));
        assert_eq!(m, b);
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(unit([0.0; 3]), [0.0; 3]);
    }

    #[test]
    fn wrap_range() {
        assert!((wrap(3.5) - (3.5 - TAU)).abs() < 1e-12);
        assert_eq!(wrap(0.25), 0.25);
        assert!((wrap(-3.5) - (TAU - 3.5)).abs() < 1e-12);
    }
}
