//! Small rotation and vector helpers (row-major 3×3 matrices, as MuJoCo stores them).

/// A row-major 3×3 rotation.
pub type Mat3 = [f64; 9];

/// The identity rotation.
pub const IDENTITY: Mat3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

/// `a − b`.
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `s · a`.
pub fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// Euclidean norm.
pub fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a / |a|` (zero stays zero).
pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n < 1e-12 { a } else { scale(a, 1.0 / n) }
}

/// `R · v`.
pub fn mat_vec(r: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        r[0] * v[0] + r[1] * v[1] + r[2] * v[2],
        r[3] * v[0] + r[4] * v[1] + r[5] * v[2],
        r[6] * v[0] + r[7] * v[1] + r[8] * v[2],
    ]
}

/// `Rᵀ · v`.
pub fn mat_t_vec(r: &Mat3, v: [f64; 3]) -> [f64; 3] {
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
pub fn from_columns(x: [f64; 3], y: [f64; 3], z: [f64; 3]) -> Mat3 {
    [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]]
}

/// Column `i` of `r`.
pub fn column(r: &Mat3, i: usize) -> [f64; 3] {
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
pub fn axis_angle(r: &Mat3) -> [f64; 3] {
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

/// Yaw of a direction in the xy plane.
pub fn yaw_of(v: [f64; 3]) -> f64 {
    v[1].atan2(v[0])
}

/// `a` wrapped into (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    }
    if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_angle_of_z_rotation() {
        let v = axis_angle(&rot_z(0.7));
        assert!((v[2] - 0.7).abs() < 1e-12 && v[0].abs() < 1e-12);
        let v = axis_angle(&rot_z(std::f64::consts::PI));
        assert!((norm(v) - std::f64::consts::PI).abs() < 1e-9);
        assert!((v[2].abs() - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn rot_axis_matches_rot_z() {
        let a = rot_axis([0.0, 0.0, 1.0], 0.3);
        let b = rot_z(0.3);
        assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12));
    }

    #[test]
    fn wrap_range() {
        assert!((wrap(3.5) - (3.5 - std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(wrap(0.25), 0.25);
    }
}
