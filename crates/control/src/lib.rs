//! robosuite 1.4's `OSC_POSE` controller and the Panda gripper ramp, as pure math.
//!
//! The simulator supplies the kinematics of each substep ([`ArmState`]: grip-site pose,
//! Jacobians, joint-space inertia, bias forces); this crate returns joint torques. Nothing here
//! links MuJoCo.
//!
//! Per substep (25 per 20 Hz control step): on the first, [`Osc::set_goal`] re-bases the goal on
//! the current pose; on every one, [`Osc::torques`] applies
//! `τ = Jᵀ[Λp F; Λr T] + bias + Nᵀ M (kp_null (q0 − q) − kd_null q̇)`, clipped to the actuator
//! range, and [`GripperRamp::step`] moves the finger targets by 0.01 of their range.
//!
//! ```
//! use cerebra_control::GripperRamp;
//!
//! // The Panda's finger actuators: joint 1 in [0, 0.04] m, joint 2 in [−0.04, 0] m.
//! let ranges = [[0.0, 0.04], [-0.04, 0.0]];
//! let mut ramp = GripperRamp::default();
//! // A close command (+1) moves each finger a hundredth of its normalised range per substep:
//! // after the 25 substeps of one control step the fingers are a quarter of the way in.
//! let mut targets = [0.0; 2];
//! for _ in 0..25 {
//!     targets = ramp.step(1.0, ranges);
//! }
//! assert!((ramp.current[0] + 0.25).abs() < 1e-12);
//! assert!((targets[0] - 0.015).abs() < 1e-12 && (targets[1] + 0.015).abs() < 1e-12);
//! ```

mod linalg;

use cerebra_geom::{column, cross, mat_mul};

/// robosuite `axisangle2quat` then `quat2mat` (from `cerebra-geom`).
pub use cerebra_geom::axis_angle_to_mat;
pub use linalg::{Mat, inv, pinv_sym};

/// OSC_POSE settings (robosuite's `osc_pose.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct OscConfig {
    /// Stiffness for (x, y, z, rx, ry, rz). Default 150 each.
    pub kp: [f64; 6],
    /// Damping ratio; `kd = 2 √kp · ratio`. Default 1.
    pub damping_ratio: f64,
    /// Output scale of a unit action: 0.05 m and 0.5 rad. Inputs are clipped to ±1.
    pub output_max: [f64; 6],
    /// Nullspace posture stiffness. Default 10 (damping `2 √10`).
    pub kp_null: f64,
}

impl Default for OscConfig {
    fn default() -> Self {
        OscConfig {
            kp: [150.0; 6],
            damping_ratio: 1.0,
            output_max: [0.05, 0.05, 0.05, 0.5, 0.5, 0.5],
            kp_null: 10.0,
        }
    }
}

/// The arm's kinematic state at one substep, restricted to the 7 arm dofs.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmState {
    /// Grip-site world position.
    pub ee_pos: [f64; 3],
    /// Grip-site world rotation, row-major 3×3.
    pub ee_ori: [f64; 9],
    /// Translational Jacobian, 3×7 row-major.
    pub jp: [f64; 21],
    /// Rotational Jacobian, 3×7 row-major.
    pub jr: [f64; 21],
    /// Arm joint positions.
    pub q: [f64; 7],
    /// Arm joint velocities.
    pub qd: [f64; 7],
    /// Arm block of the joint-space inertia matrix, 7×7 row-major.
    pub mass: [f64; 49],
    /// Arm bias forces (gravity, Coriolis).
    pub bias: [f64; 7],
}

/// The OSC_POSE controller's state: goal pose and nullspace target.
#[derive(Debug, Clone, PartialEq)]
pub struct Osc {
    /// Settings.
    pub config: OscConfig,
    /// Goal position (world).
    pub goal_pos: [f64; 3],
    /// Goal rotation (world), row-major.
    pub goal_ori: [f64; 9],
    /// Nullspace posture target (joints at controller creation).
    pub initial_joint: [f64; 7],
}

/// robosuite `orientation_error(desired, current)`: ½ Σ columnᵢ(current) × columnᵢ(desired).
pub fn orientation_error(desired: &[f64; 9], current: &[f64; 9]) -> [f64; 3] {
    let mut e = [0.0; 3];
    for i in 0..3 {
        let c = cross(column(current, i), column(desired, i));
        for k in 0..3 {
            e[k] += c[k];
        }
    }
    e.map(|x| 0.5 * x)
}

impl Osc {
    /// A controller created at reset: the goal is the current pose, the nullspace target the
    /// current joints.
    pub fn new(config: OscConfig, state: &ArmState) -> Osc {
        Osc {
            config,
            goal_pos: state.ee_pos,
            goal_ori: state.ee_ori,
            initial_joint: state.q,
        }
    }

    /// First substep of a control step: `a[0:3]` translation, `a[3:6]` axis-angle, each in
    /// [−1, 1], world frame. The orientation goal changes only if some rotation component is
    /// exactly non-zero (robosuite's `math.isclose(x, 0)`).
    pub fn set_goal(&mut self, action: &[f64; 6], state: &ArmState) {
        let mut s = [0.0; 6];
        for i in 0..6 {
            let a = action[i].clamp(-1.0, 1.0);
            let scale = (2.0 * self.config.output_max[i]).abs() / 2.0;
            s[i] = a * scale;
        }
        if s[3..6].iter().any(|&x| x != 0.0) {
            let r = axis_angle_to_mat([s[3], s[4], s[5]]);
            self.goal_ori = mat_mul(&r, &state.ee_ori);
        }
        self.goal_pos = [
            state.ee_pos[0] + s[0],
            state.ee_pos[1] + s[1],
            state.ee_pos[2] + s[2],
        ];
    }

    /// Joint torques for one substep, clipped to `[lo, hi]` per joint.
    pub fn torques(&self, st: &ArmState, lo: &[f64; 7], hi: &[f64; 7]) -> [f64; 7] {
        let kp = self.config.kp;
        let kd: Vec<f64> = kp
            .iter()
            .map(|k| 2.0 * k.sqrt() * self.config.damping_ratio)
            .collect();
        let jp = Mat::from_slice(3, 7, &st.jp);
        let jr = Mat::from_slice(3, 7, &st.jr);
        let qd = Mat::from_slice(7, 1, &st.qd);
        let v = jp.mul(&qd);
        let w = jr.mul(&qd);
        let pe = [
            self.goal_pos[0] - st.ee_pos[0],
            self.goal_pos[1] - st.ee_pos[1],
            self.goal_pos[2] - st.ee_pos[2],
        ];
        let oe = orientation_error(&self.goal_ori, &st.ee_ori);
        let force: Vec<f64> = (0..3)
            .map(|i| pe[i] * kp[i] + (-v.at(i, 0)) * kd[i])
            .collect();
        let torque: Vec<f64> = (0..3)
            .map(|i| oe[i] * kp[3 + i] + (-w.at(i, 0)) * kd[3 + i])
            .collect();
        let m = Mat::from_slice(7, 7, &st.mass);
        let minv = inv(&m).unwrap_or_else(|| Mat::eye(7));
        let j = jp.vstack(&jr);
        let lam_full = pinv_sym(&j.mul(&minv).mul(&j.t()));
        let lam_pos = pinv_sym(&jp.mul(&minv).mul(&jp.t()));
        let lam_ori = pinv_sym(&jr.mul(&minv).mul(&jr.t()));
        let jbar = minv.mul(&j.t()).mul(&lam_full);
        let null = Mat::eye(7).sub(&jbar.mul(&j));
        let df = lam_pos.mul(&Mat::from_slice(3, 1, &force));
        let dt = lam_ori.mul(&Mat::from_slice(3, 1, &torque));
        let wrench = df.vstack(&dt);
        let mut tau = j.t().mul(&wrench);
        let kv_null = self.config.kp_null.sqrt() * 2.0;
        let posture: Vec<f64> = (0..7)
            .map(|i| self.config.kp_null * (self.initial_joint[i] - st.q[i]) - kv_null * st.qd[i])
            .collect();
        let pose_torques = m.mul(&Mat::from_slice(7, 1, &posture));
        let nt = null.t().mul(&pose_torques);
        let mut out = [0.0; 7];
        for i in 0..7 {
            *tau.at_mut(i, 0) += st.bias[i];
            out[i] = (tau.at(i, 0) + nt.at(i, 0)).clamp(lo[i], hi[i]);
        }
        out
    }
}

/// The Panda gripper's action ramp (robosuite 1.4, speed 0.01 per substep).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GripperRamp {
    /// Normalised finger command in [−1, 1]², starting at 0 at reset.
    pub current: [f64; 2],
}

impl GripperRamp {
    /// One substep with gripper action `a` (only its sign matters: −1 opens, +1 closes);
    /// returns the two finger position targets for actuator ranges `ranges`.
    pub fn step(&mut self, a: f64, ranges: [[f64; 2]; 2]) -> [f64; 2] {
        let s = if a > 0.0 {
            1.0
        } else if a < 0.0 {
            -1.0
        } else {
            0.0
        };
        self.current[0] = (self.current[0] - 0.01 * s).clamp(-1.0, 1.0);
        self.current[1] = (self.current[1] + 1.0 * 0.01 * s).clamp(-1.0, 1.0);
        let mut out = [0.0; 2];
        for i in 0..2 {
            let (lo, hi) = (ranges[i][0], ranges[i][1]);
            out[i] = 0.5 * (hi + lo) + 0.5 * (hi - lo) * self.current[i];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gripper_ramp_moves_one_percent_per_substep() {
        let mut g = GripperRamp::default();
        let r = [[0.0, 0.04], [-0.04, 0.0]];
        let c = g.step(1.0, r);
        assert!((c[0] - 0.0198).abs() < 1e-12 && (c[1] + 0.0198).abs() < 1e-12);
        for _ in 0..300 {
            g.step(1.0, r);
        }
        assert_eq!(g.current, [-1.0, 1.0]);
    }

    #[test]
    fn orientation_error_of_a_small_yaw() {
        let r = axis_angle_to_mat([0.0, 0.0, 0.1]);
        let i = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let e = orientation_error(&r, &i);
        assert!((e[2] - 0.1f64.sin()).abs() < 1e-12);
    }
}
