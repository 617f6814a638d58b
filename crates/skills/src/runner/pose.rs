//! Hand orientations: the top-down grasp ([`down`]), the grasp from the front of a handle
//! ([`front_grasp`]), the lean of a grasp near the edge of the reach, and the choice among the
//! equivalent yaws of the symmetric gripper of one the wrist can reach and turn from.

use cerebra_sim::Sim;

use super::grasp::Grasp;
use super::{SkillRunner, robot_base};
use crate::math::{Mat3, column, mat_mul, norm, rot_z, scale, unit, wrap, yaw_of};

/// Horizontal distance from the robot base beyond which grasps lean outwards by [`FAR_LEAN`].
pub(super) const FAR_REACH: f64 = 0.76;

/// The outward lean (rad) of grasps beyond [`FAR_REACH`].
const FAR_LEAN: f64 = 0.15;

/// Downward pitch of the approach to a drawer handle.
pub(super) const DRAWER_PITCH: f64 = 0.45;

/// The grip-site rotation that approaches a handle against `pull` (horizontal), pitched down
/// by `pitch`, with the fingers closing in the vertical plane.
pub fn front_grasp(pull: [f64; 3], pitch: f64) -> Mat3 {
    let back = unit([-pull[0], -pull[1], 0.0]);
    let (s, c) = pitch.sin_cos();
    let z = [back[0] * c, back[1] * c, -s];
    // Closing axis: in the vertical plane of the approach, perpendicular to it, pointing down.
    let x = [back[0] * s, back[1] * s, c];
    let x = scale(x, -1.0);
    let y = crate::math::cross(z, x);
    crate::math::from_columns(x, y, z)
}

/// The top-down grip-site rotation with the fingers closing along the world direction `yaw`
/// (the site's x axis; its z axis points down).
pub fn down(yaw: f64) -> Mat3 {
    mat_mul(
        &rot_z(yaw),
        &[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0],
    )
}

impl SkillRunner {
    /// Of `yaw + kπ` (the gripper is symmetric), the one that keeps the wrist joint inside its
    /// limits while turning least.
    pub(super) fn yaw_near_current(&self, sim: &Sim, yaw: f64) -> f64 {
        self.yaw_for_turn(sim, yaw, 0.0)
    }

    /// The hand rotation for a grasp: top-down, leaning away from the robot for points near
    /// the edge of its reach (0.15 rad, up to 0.5 rad as a fallback), which buys reach without
    /// changing the grasp.
    pub(super) fn grasp_rot(&self, sim: &Sim, g: &Grasp) -> Mat3 {
        let r = down(self.yaw_near_current(sim, g.yaw));
        let r = if g.lean != 0.0 {
            mat_mul(&crate::math::rot_axis(column(&r, 0), g.lean), &r)
        } else {
            r
        };
        let r = if g.pitch != 0.0 {
            mat_mul(&crate::math::rot_axis(column(&r, 1), g.pitch), &r)
        } else {
            r
        };
        let base = robot_base(sim);
        let radial = [g.point[0] - base[0], g.point[1] - base[1], 0.0];
        let reach = norm(radial);
        let drop = (base[2] + 0.35 - g.point[2]).max(0.0);
        let tilt = if g.tilt {
            ((reach + 0.5 * drop - 0.70) * 2.0).clamp(0.25, 0.5)
        } else if reach >= FAR_REACH {
            // Near the edge of the reach an upright hand straightens the elbow against its
            // limit, where the arm can no longer pull back: lean a little.
            FAR_LEAN
        } else {
            return r;
        };
        // Lean about the horizontal axis across the radial direction: the approach then points
        // down and outwards.
        let axis = unit(crate::math::cross([0.0, 0.0, 1.0], unit(radial)));
        mat_mul(&crate::math::rot_axis(axis, -tilt), &r)
    }

    /// [`front_grasp`] for `pull`, rolled by π about the approach when that turns the wrist
    /// less from where the hand is now.
    pub(super) fn front_grasp_near(&self, sim: &Sim, pull: [f64; 3]) -> Mat3 {
        self.nearer(sim, front_grasp(pull, DRAWER_PITCH))
    }

    /// `r` turned a quarter about its approach (its z axis), so that the fingers close across
    /// where they closed before: of the two equivalent turns of the symmetric hand, the one
    /// nearer the hand's current orientation.
    pub(super) fn turned_near(&self, sim: &Sim, r: &Mat3) -> Mat3 {
        self.nearer(sim, turned(r, 1.0))
    }

    /// Of `r` and `r` rolled by π about its approach (the symmetric hand's two equivalent
    /// poses), the one whose closing axis faces the hand's current one.
    fn nearer(&self, sim: &Sim, r: Mat3) -> Mat3 {
        let (_, cur) = self.gripper.pose(sim);
        let (x, y, z) = (column(&r, 0), column(&r, 1), column(&r, 2));
        if crate::math::dot(x, column(&cur, 0)) >= 0.0 {
            r
        } else {
            crate::math::from_columns(scale(x, -1.0), scale(y, -1.0), z)
        }
    }

    /// Like [`SkillRunner::yaw_near_current`], leaving room in the wrist for a later turn of
    /// `turn` radians about world z.
    pub(super) fn yaw_for_turn(&self, sim: &Sim, yaw: f64, turn: f64) -> f64 {
        let (_, rot) = self.gripper.pose(sim);
        let cur = yaw_of(column(&rot, 0));
        // The hand's yaw turns against the wrist joint: q7 ≈ const − yaw.
        let q7 = sim.qpos()[6];
        wrist_yaw(cur, q7, yaw, turn)
    }
}

/// `r` turned a quarter about its approach (its z axis) one way (`side` 1) or the other (−1).
pub(super) fn turned(r: &Mat3, side: f64) -> Mat3 {
    let (x, y, z) = (column(r, 0), column(r, 1), column(r, 2));
    crate::math::from_columns(scale(y, side), scale(x, -side), z)
}

/// How far (rad) the wrist joint may turn either way from its centre in a planned pose.
const WRIST_LIMIT: f64 = 2.6;

/// Of `yaw + kπ`, the one nearest the hand's yaw `cur` that keeps the wrist joint (now at `q7`;
/// it turns against the hand's yaw) within ±[`WRIST_LIMIT`] rad, and within 2.7 rad of `turn` for a later
/// turn of `turn` about world z; `yaw` brought next to `cur` when none does.
fn wrist_yaw(cur: f64, q7: f64, yaw: f64, turn: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let base = cur + wrap(yaw - cur);
    [base - pi, base, base + pi]
        .into_iter()
        .filter(|y| {
            let at = q7 - (y - cur);
            at.abs() < WRIST_LIMIT && (at - turn).abs() < 2.7
        })
        .min_by(|a, b| (a - cur).abs().total_cmp(&(b - cur).abs()))
        .unwrap_or(base)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cross, dot, transpose};

    fn det(r: &Mat3) -> f64 {
        dot(column(r, 0), cross(column(r, 1), column(r, 2)))
    }

    /// Orthonormal with determinant +1.
    fn assert_rotation(r: &Mat3) {
        let rtr = mat_mul(&transpose(r), r);
        for (i, v) in rtr.iter().enumerate() {
            let want = if i % 4 == 0 { 1.0 } else { 0.0 };
            assert!((v - want).abs() < 1e-12, "RᵀR = {rtr:?}");
        }
        assert!((det(r) - 1.0).abs() < 1e-12, "det {}", det(r));
    }

    fn assert_close(a: [f64; 3], b: [f64; 3]) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-12, "{a:?} != {b:?}");
        }
    }

    #[test]
    fn down_is_a_rotation_pointing_down_with_the_fingers_along_yaw() {
        for yaw in [0.0, 0.3, -1.2, 2.0, std::f64::consts::PI, -3.0] {
            let r = down(yaw);
            assert_rotation(&r);
            assert_close(column(&r, 2), [0.0, 0.0, -1.0]);
            assert_close(column(&r, 0), [yaw.cos(), yaw.sin(), 0.0]);
            assert!((yaw_of(column(&r, 0)) - wrap(yaw)).abs() < 1e-12);
        }
    }

    #[test]
    fn front_grasp_approaches_against_the_pull_pitched_down() {
        for pull in [[1.0, 0.0, 0.0], [0.0, -2.0, 0.3], [-0.6, 0.8, -0.1]] {
            let along = unit([pull[0], pull[1], 0.0]);
            for pitch in [0.0, 0.45, 1.0] {
                let r = front_grasp(pull, pitch);
                assert_rotation(&r);
                let (x, z) = (column(&r, 0), column(&r, 2));
                // The approach: towards the handle, against the pull, tilted down by `pitch`.
                assert_close(
                    z,
                    [
                        -along[0] * pitch.cos(),
                        -along[1] * pitch.cos(),
                        -pitch.sin(),
                    ],
                );
                // The fingers close in the vertical plane of the pull, the x axis downwards.
                assert!(dot(x, cross(along, [0.0, 0.0, 1.0])).abs() < 1e-12);
                assert!((x[2] + pitch.cos()).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn wrist_yaw_is_the_equivalent_yaw_nearest_the_hand() {
        let pi = std::f64::consts::PI;
        // 3 rad is 0.14 rad short of π: turning back by 0.14 is the same grasp.
        let y = wrist_yaw(0.0, 0.0, 3.0, 0.0);
        assert!((y - (3.0 - pi)).abs() < 1e-12, "{y}");
        // Already near: no flip.
        assert!((wrist_yaw(0.5, 0.0, 0.7, 0.0) - 0.7).abs() < 1e-12);
        // Equivalent mod π, however far `yaw` is wound.
        let y = wrist_yaw(0.2, 0.1, 0.4 + 6.0 * pi, 0.0);
        assert!((y - 0.4).abs() < 1e-9, "{y}");
    }

    #[test]
    fn wrist_yaw_keeps_the_wrist_inside_its_limits() {
        let pi = std::f64::consts::PI;
        // The wrist at −2: turning the hand to +1 would take it to −3, past −2.6; the other way
        // round (1 − π) takes it to +0.14.
        let y = wrist_yaw(0.0, -2.0, 1.0, 0.0);
        assert!((y - (1.0 - pi)).abs() < 1e-12, "{y}");
        // With the wrist at +2 the nearer yaw is fine.
        assert!((wrist_yaw(0.0, 2.0, 1.0, 0.0) - 1.0).abs() < 1e-12);
        // Room for a later turn of −2 rad: yaw 0 would leave the wrist at 1, 3 rad from the
        // turn's end; π leaves it at 1 − π.
        let y = wrist_yaw(0.0, 1.0, 0.0, -2.0);
        assert!((y - pi).abs() < 1e-12, "{y}");
        // Without the later turn, 0 is kept.
        assert!(wrist_yaw(0.0, 1.0, 0.0, 0.0).abs() < 1e-12);
    }
}
