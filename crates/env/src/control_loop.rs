//! The 20 Hz control loop: OSC_POSE on the arm, the gripper ramp, 25 × 2 ms substeps.

use cerebra_control::{ArmState, GripperRamp, Osc, OscConfig};
use cerebra_sim::{ObjKind, Sim, SimError};

/// Substeps per control step (0.05 s / 0.002 s).
pub const SUBSTEPS: usize = 25;

/// Model ids the controller uses, resolved once.
#[derive(Debug, Clone)]
pub struct RobotIds {
    site: usize,
    arm_qpos: [usize; 7],
    arm_dof: [usize; 7],
    arm_act: [usize; 7],
    grip_act: [usize; 2],
    lo: [f64; 7],
    hi: [f64; 7],
    grip_ranges: [[f64; 2]; 2],
}

impl RobotIds {
    /// Resolves the Panda's joints, actuators and grip site in `sim`'s model.
    pub fn resolve(sim: &Sim) -> Result<RobotIds, SimError> {
        let m = sim.model();
        let site = m.require(ObjKind::Site, "gripper0_grip_site")?;
        let mut arm_qpos = [0; 7];
        let mut arm_dof = [0; 7];
        let mut arm_act = [0; 7];
        let (mut lo, mut hi) = ([0.0; 7], [0.0; 7]);
        let nu = m.nu();
        for i in 0..7 {
            let j = m.require(ObjKind::Joint, &format!("robot0_joint{}", i + 1))?;
            arm_qpos[i] = m.jnt_qposadr(j).unwrap_or(i);
            arm_dof[i] = m.jnt_dofadr(j).unwrap_or(i);
            let a = (0..nu)
                .find(|&a| m.actuator_joint(a) == Some(j))
                .ok_or_else(|| SimError::UnknownName {
                    kind: "actuator",
                    name: format!("for robot0_joint{}", i + 1),
                })?;
            arm_act[i] = a;
            let r = m.actuator_ctrlrange(a).unwrap_or([-80.0, 80.0]);
            lo[i] = r[0];
            hi[i] = r[1];
        }
        let mut grip_act = [0; 2];
        let mut grip_ranges = [[0.0; 2]; 2];
        for i in 0..2 {
            let j = m.require(ObjKind::Joint, &format!("gripper0_finger_joint{}", i + 1))?;
            let a = (0..nu)
                .find(|&a| m.actuator_joint(a) == Some(j))
                .ok_or_else(|| SimError::UnknownName {
                    kind: "actuator",
                    name: format!("for gripper0_finger_joint{}", i + 1),
                })?;
            grip_act[i] = a;
            grip_ranges[i] = m.actuator_ctrlrange(a).unwrap_or([0.0, 0.0]);
        }
        Ok(RobotIds {
            site,
            arm_qpos,
            arm_dof,
            arm_act,
            grip_act,
            lo,
            hi,
            grip_ranges,
        })
    }

    /// Reads the arm state after a forward pass.
    pub fn arm_state(&self, sim: &Sim, mass_buf: &mut Vec<f64>) -> ArmState {
        let nv = sim.model().nv();
        let (jp_full, jr_full) = sim
            .jac_site(self.site)
            .unwrap_or_else(|_| (vec![0.0; 3 * nv], vec![0.0; 3 * nv]));
        sim.full_mass_matrix(mass_buf);
        let mut st = ArmState {
            ee_pos: sim.site_xpos(self.site).unwrap_or_default(),
            ee_ori: sim.site_xmat(self.site).unwrap_or_default(),
            jp: [0.0; 21],
            jr: [0.0; 21],
            q: [0.0; 7],
            qd: [0.0; 7],
            mass: [0.0; 49],
            bias: [0.0; 7],
        };
        for r in 0..3 {
            for (c, &d) in self.arm_dof.iter().enumerate() {
                st.jp[r * 7 + c] = jp_full[r * nv + d];
                st.jr[r * 7 + c] = jr_full[r * nv + d];
            }
        }
        for (i, &d) in self.arm_dof.iter().enumerate() {
            st.q[i] = sim.qpos()[self.arm_qpos[i]];
            st.qd[i] = sim.qvel()[d];
            st.bias[i] = sim.qfrc_bias()[d];
            for (k, &e) in self.arm_dof.iter().enumerate() {
                st.mass[i * 7 + k] = mass_buf[d * nv + e];
            }
        }
        st
    }
}

/// Controller state carried between steps.
#[derive(Debug, Clone)]
pub struct Controller {
    /// Ids.
    pub ids: RobotIds,
    /// Arm controller.
    pub osc: Osc,
    /// Gripper ramp.
    pub gripper: GripperRamp,
    mass_buf: Vec<f64>,
    // robosuite caches the kinematics and refreshes them only when `new_update` is set, which
    // happens at the end of every `run_controller`. After a reset the flag is clear, so the
    // first substep after `set_init_state` still sees the reset-time pose: the first goal is
    // re-based on the *reset* position. Replicated on purpose.
    cached: ArmState,
    new_update: bool,
}

impl Controller {
    /// Created at reset, from the state `sim` is in (robot at its initial joints).
    pub fn new(sim: &mut Sim) -> Result<Controller, SimError> {
        let ids = RobotIds::resolve(sim)?;
        sim.forward();
        let mut mass_buf = Vec::new();
        let st = ids.arm_state(sim, &mut mass_buf);
        Ok(Controller {
            osc: Osc::new(OscConfig::default(), &st),
            ids,
            gripper: GripperRamp::default(),
            mass_buf,
            cached: st,
            new_update: false,
        })
    }

    /// One 20 Hz control step of a 7-D action (translation, axis-angle, gripper).
    pub fn step(&mut self, sim: &mut Sim, action: &[f64; 7]) {
        self.step_observed(sim, action, &mut |_| {});
    }

    /// Like [`Controller::step`], calling `on_substep` with the controls of every substep just
    /// before the physics advances (for recording or replay).
    pub fn step_observed(
        &mut self,
        sim: &mut Sim,
        action: &[f64; 7],
        on_substep: &mut dyn FnMut(&[f64]),
    ) {
        self.run_substeps(sim, action, on_substep, &mut |_, _| {});
    }

    /// Like [`Controller::step`], calling `after_substep(k, sim)` once substep `k` (0-based) has
    /// integrated. As MuJoCo's `mj_step` leaves it, `sim`'s qpos and qvel are then the new
    /// ones while kinematic quantities (body and site poses, what a camera sees) are still
    /// those of the substep's start: this is where robosuite's observables sample.
    pub fn step_sampled(
        &mut self,
        sim: &mut Sim,
        action: &[f64; 7],
        after_substep: &mut dyn FnMut(usize, &mut Sim),
    ) {
        self.run_substeps(sim, action, &mut |_| {}, after_substep);
    }

    fn run_substeps(
        &mut self,
        sim: &mut Sim,
        action: &[f64; 7],
        on_substep: &mut dyn FnMut(&[f64]),
        after_substep: &mut dyn FnMut(usize, &mut Sim),
    ) {
        for k in 0..SUBSTEPS {
            // robosuite runs mj_forward, computes the controls, then mj_step (which repeats the
            // forward pass). mj_step1 / controls / mj_step2 gives the same result with one pass:
            // forward is a pure function of the state, and qacc_warmstart is only written when
            // the step integrates.
            sim.step1();
            if self.new_update {
                self.cached = self.ids.arm_state(sim, &mut self.mass_buf);
                self.new_update = false;
            }
            if k == 0 {
                let a6 = [
                    action[0], action[1], action[2], action[3], action[4], action[5],
                ];
                self.osc.set_goal(&a6, &self.cached);
            }
            // Gravity compensation is read live, the rest from the cache.
            let mut st = self.cached.clone();
            for (i, &d) in self.ids.arm_dof.iter().enumerate() {
                st.bias[i] = sim.qfrc_bias()[d];
            }
            let tau = self.osc.torques(&st, &self.ids.lo, &self.ids.hi);
            self.new_update = true;
            let g = self.gripper.step(action[6], self.ids.grip_ranges);
            let ctrl = sim.ctrl_mut();
            for i in 0..7 {
                ctrl[self.ids.arm_act[i]] = tau[i];
            }
            ctrl[self.ids.grip_act[0]] = g[0];
            ctrl[self.ids.grip_act[1]] = g[1];
            on_substep(sim.ctrl());
            sim.step2();
            after_substep(k, sim);
        }
    }
}
