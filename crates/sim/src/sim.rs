//! One simulation instance: an `MjData` on a shared [`Model`].

use std::sync::Arc;

use mujoco_rs::prelude::{MjData, MjModel};

use crate::{Model, ObjKind, SimError};

/// One detected contact, as geom ids.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// First geom.
    pub geom1: usize,
    /// Second geom.
    pub geom2: usize,
    /// Signed distance (negative: penetration).
    pub dist: f64,
}

/// A simulation: model plus its data (state and all derived quantities).
///
/// `Sim` is `Send`: several can step in parallel threads on one [`Model`].
#[derive(Debug)]
pub struct Sim {
    model: Model,
    data: MjData<Arc<MjModel>>,
}

impl Sim {
    /// A fresh data block at the model's default state (`qpos0`), with `mj_forward` run.
    pub fn new(model: &Model) -> Result<Sim, SimError> {
        let data = MjData::try_new(model.raw.clone()).map_err(|e| SimError::Compile {
            message: format!("could not allocate data: {e}"),
        })?;
        let mut sim = Sim {
            model: model.clone(),
            data,
        };
        sim.forward();
        Ok(sim)
    }

    /// The model this simulation runs.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Escape hatch for the renderer.
    pub(crate) fn raw_data_mut(&mut self) -> &mut MjData<Arc<MjModel>> {
        &mut self.data
    }

    /// `mj_step`: one physics step of `timestep` seconds.
    pub fn step(&mut self) {
        self.data.step();
    }
    /// `mj_step1`: position and velocity stages (then set controls, then [`Sim::step2`]).
    pub fn step1(&mut self) {
        self.data.step1();
    }
    /// `mj_step2`: the rest of a step after [`Sim::step1`].
    pub fn step2(&mut self) {
        self.data.step2();
    }
    /// `mj_forward`: recompute everything derived from the state, without integrating.
    pub fn forward(&mut self) {
        self.data.forward();
    }
    /// `mj_resetData`: back to `qpos0`, zero velocities, time 0.
    pub fn reset(&mut self) {
        self.data.reset();
    }

    /// Simulation time in seconds.
    pub fn time(&self) -> f64 {
        self.data.ffi().time
    }
    /// Generalised positions (nq).
    pub fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }
    /// Generalised velocities (nv).
    pub fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }
    /// Mutable generalised positions. Call [`Sim::forward`] afterwards.
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        self.data.qpos_mut()
    }
    /// Mutable generalised velocities.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        self.data.qvel_mut()
    }
    /// Actuator controls (nu).
    pub fn ctrl(&self) -> &[f64] {
        self.data.ctrl()
    }
    /// Mutable actuator controls.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        self.data.ctrl_mut()
    }
    /// Bias forces `C(q, q̇)` (gravity, Coriolis, centrifugal) (nv).
    pub fn qfrc_bias(&self) -> &[f64] {
        self.data.qfrc_bias()
    }

    /// The flat state `[time, qpos…, qvel…]`, robosuite's `MjSimState.flatten()` layout.
    pub fn flat_state(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(1 + self.model.nq() + self.model.nv());
        v.push(self.time());
        v.extend_from_slice(self.qpos());
        v.extend_from_slice(self.qvel());
        v
    }

    /// Sets `[time, qpos…, qvel…]` and runs `mj_forward`, like robosuite's
    /// `set_state_from_flattened` followed by `forward`. Controls and warm start are untouched.
    pub fn set_flat_state(&mut self, state: &[f64]) -> Result<(), SimError> {
        let (nq, nv) = (self.model.nq(), self.model.nv());
        if state.len() != 1 + nq + nv {
            return Err(SimError::Length {
                what: "flat state",
                got: state.len(),
                needed: 1 + nq + nv,
            });
        }
        // SAFETY-free: writing a plain field of the data struct through the safe setter path.
        self.set_time(state[0]);
        self.data.qpos_mut().copy_from_slice(&state[1..1 + nq]);
        self.data.qvel_mut().copy_from_slice(&state[1 + nq..]);
        self.forward();
        Ok(())
    }

    /// Sets the simulation time.
    pub fn set_time(&mut self, t: f64) {
        self.data.set_time(t);
    }

    /// World position of a body frame.
    pub fn xpos(&self, body: usize) -> Option<[f64; 3]> {
        self.data.xpos().get(body).copied()
    }
    /// World orientation (wxyz) of a body frame.
    pub fn xquat(&self, body: usize) -> Option<[f64; 4]> {
        self.data.xquat().get(body).copied()
    }
    /// World rotation matrix (row-major 3×3) of a body frame.
    pub fn xmat(&self, body: usize) -> Option<[f64; 9]> {
        self.data.xmat().get(body).copied()
    }
    /// World position of a site.
    pub fn site_xpos(&self, site: usize) -> Option<[f64; 3]> {
        self.data.site_xpos().get(site).copied()
    }
    /// World rotation matrix (row-major 3×3) of a site.
    pub fn site_xmat(&self, site: usize) -> Option<[f64; 9]> {
        self.data.site_xmat().get(site).copied()
    }

    /// World position of a geom.
    pub fn geom_xpos(&self, geom: usize) -> Option<[f64; 3]> {
        self.data.geom_xpos().get(geom).copied()
    }
    /// World rotation matrix (row-major 3×3) of a geom.
    pub fn geom_xmat(&self, geom: usize) -> Option<[f64; 9]> {
        self.data.geom_xmat().get(geom).copied()
    }
    /// World position of a joint's anchor.
    pub fn joint_anchor(&self, joint: usize) -> Option<[f64; 3]> {
        self.data.xanchor().get(joint).copied()
    }
    /// World direction of a joint's axis.
    pub fn joint_axis(&self, joint: usize) -> Option<[f64; 3]> {
        self.data.xaxis().get(joint).copied()
    }
    /// True when MuJoCo flagged the state as numerically bad (NaN/Inf or diverging accelerations)
    /// since the last reset: the state should not be trusted.
    pub fn unstable(&self) -> bool {
        let w = &self.data.ffi().warning;
        // mjWARN_BADQPOS = 3, mjWARN_BADQVEL = 4, mjWARN_BADQACC = 5.
        (3..=5).any(|i| w[i].number > 0) || self.data.qpos().iter().any(|x| !x.is_finite())
    }

    /// Translational and rotational Jacobians of a site, each 3×nv row-major (`mj_jacSite`).
    pub fn jac_site(&self, site: usize) -> Result<(Vec<f64>, Vec<f64>), SimError> {
        self.data
            .try_jac_site(true, true, site)
            .map_err(|_| SimError::UnknownName {
                kind: "site",
                name: format!("#{site}"),
            })
    }

    /// The dense joint-space inertia matrix, nv×nv row-major (`mj_fullM`), written into `out`.
    pub fn full_mass_matrix(&self, out: &mut Vec<f64>) {
        let nv = self.model.nv();
        out.resize(nv * nv, 0.0);
        // The buffer has exactly nv*nv entries, so this cannot fail.
        let _ = self.data.full_m(out);
    }

    /// The contacts MuJoCo detected in the last forward pass.
    pub fn contacts(&self) -> Vec<Contact> {
        self.data
            .contact()
            .iter()
            .map(|c| Contact {
                geom1: c.geom[0].max(0) as usize,
                geom2: c.geom[1].max(0) as usize,
                dist: c.dist,
            })
            .collect()
    }

    /// Number of contacts from the last forward pass.
    pub fn ncon(&self) -> usize {
        self.data.ffi().ncon.max(0) as usize
    }

    /// Writes a body's pose relative to its parent into the model of this simulation only.
    ///
    /// LIBERO places fixtures this way (`model.body_pos/quat` at reset). The model is copied on
    /// first write so that other simulations sharing it are not affected.
    pub fn set_body_pose(
        &mut self,
        body: usize,
        pos: [f64; 3],
        quat_wxyz: [f64; 4],
    ) -> Result<(), SimError> {
        if body >= self.model.nbody() {
            return Err(SimError::UnknownName {
                kind: "body",
                name: format!("#{body}"),
            });
        }
        let mut raw: MjModel = (*self.model.raw).clone();
        raw.body_pos_mut()[body] = pos;
        raw.body_quat_mut()[body] = quat_wxyz;
        self.replace_model(raw)
    }

    /// Writes several body poses at once (one model copy), then runs `mj_forward`.
    pub fn set_body_poses(
        &mut self,
        poses: &[(usize, [f64; 3], [f64; 4])],
    ) -> Result<(), SimError> {
        let mut raw: MjModel = (*self.model.raw).clone();
        for &(body, pos, quat) in poses {
            if body >= self.model.nbody() {
                return Err(SimError::UnknownName {
                    kind: "body",
                    name: format!("#{body}"),
                });
            }
            raw.body_pos_mut()[body] = pos;
            raw.body_quat_mut()[body] = quat;
        }
        self.replace_model(raw)
    }

    fn replace_model(&mut self, raw: MjModel) -> Result<(), SimError> {
        let state = self.flat_state();
        let ctrl = self.ctrl().to_vec();
        let model = Model { raw: Arc::new(raw) };
        let data = MjData::try_new(model.raw.clone()).map_err(|e| SimError::Compile {
            message: format!("could not allocate data: {e}"),
        })?;
        self.model = model;
        self.data = data;
        self.ctrl_mut().copy_from_slice(&ctrl);
        self.set_flat_state(&state)
    }

    /// Looks an element up by name in this simulation's model.
    pub fn id(&self, kind: ObjKind, name: &str) -> Result<usize, SimError> {
        self.model.require(kind, name)
    }
}
