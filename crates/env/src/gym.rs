//! A Gymnasium-shaped environment over a LIBERO task: `reset`, `step`, flat state, LIBERO's
//! observation keys and conventions, offscreen images.

use std::collections::BTreeMap;

use cerebra_sim::{ObjKind, RenderSettings, Renderer, Sim};

use crate::{CompiledTask, Controller, EnvError, GoalValue, SUBSTEPS, body_of};

/// Environment settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    /// Cameras to render into each observation, by name (LIBERO: agentview, robot0_eye_in_hand).
    pub cameras: Vec<String>,
    /// Image width and height.
    pub image_size: usize,
    /// Also render depth (metres).
    pub depth: bool,
    /// Rendering quality (default: fast, no shadows or multisampling).
    pub render: RenderSettings,
    /// Images bottom row first, as LIBERO returns them (`IMAGE_CONVENTION = "opengl"`). Default true.
    pub opengl_rows: bool,
    /// Episode length; `step` after it is an error (LIBERO: 1000).
    pub horizon: usize,
    /// When within a step the observation is taken (default: LIBERO's timing).
    pub observation: ObsTiming,
}

/// When [`Env::step`] samples its observation.
///
/// robosuite's observables sample on a timer of one control period (0.05 s) advanced by every
/// 2 ms substep and by every forced update, which `reset()` and `set_init_state()` each do.
/// After `reset()` alone the sample falls after substep 25 of 25; after `reset()` +
/// `set_init_state()` (the benchmark flow) after substep 24; each further state load moves it
/// one substep earlier. The sample is read straight after `mj_step`, so joint positions and
/// velocities are the integrated ones while body and site poses (eef pose, object poses,
/// images) are those of that substep's start. LIBERO's datasets, and policies trained on them,
/// see exactly this.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObsTiming {
    /// LIBERO's: sampled after the substep robosuite's timer picks, read as `mj_step` leaves
    /// the data.
    #[default]
    Libero,
    /// After the last substep, with kinematics recomputed for the final state (`mj_forward`):
    /// every key describes the state the next step starts from.
    EndOfStep,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            cameras: vec!["agentview".into(), "robot0_eye_in_hand".into()],
            image_size: 128,
            depth: false,
            render: RenderSettings::fast(),
            opengl_rows: true,
            horizon: 1000,
            observation: ObsTiming::Libero,
        }
    }
}

/// One camera image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// `height × width × 3` RGB bytes.
    pub rgb: Vec<u8>,
    /// Depth in metres, if enabled.
    pub depth: Option<Vec<f32>>,
}

/// An observation with LIBERO's keys (`robot0_*`, `{object}_pos`, `{object}_quat` (xyzw),
/// `{camera}_image`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GymObservation {
    /// Vector observations by LIBERO key.
    pub vectors: BTreeMap<String, Vec<f64>>,
    /// Images by LIBERO key (`agentview_image`, …).
    pub images: BTreeMap<String, Image>,
}

/// What `step` returns.
#[derive(Debug, Clone)]
pub struct StepResult {
    /// The observation after the step.
    pub obs: GymObservation,
    /// The goal conjunction holds (LIBERO's `done`).
    pub terminated: bool,
    /// The horizon was reached.
    pub truncated: bool,
    /// Goal atoms.
    pub info: GoalValue,
}

/// The environment. Not `Send` once it renders (renderers live on their thread).
pub struct Env {
    task: CompiledTask,
    config: EnvConfig,
    sim: Option<Sim>,
    ctl: Option<Controller>,
    renderers: Vec<(usize, Renderer)>,
    steps: usize,
    last_draws: Option<(u32, cerebra_scene::placement::ResetDraws)>,
    /// The 1-based substep whose end [`ObsTiming::Libero`] samples at (robosuite's timer phase).
    sample_substep: usize,
    /// The next `step` renders no camera (its observation carries vectors only).
    skip_images: bool,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env")
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl Env {
    /// An environment on a loaded task.
    pub fn new(task: CompiledTask, config: EnvConfig) -> Env {
        Env {
            task,
            config,
            sim: None,
            ctl: None,
            renderers: Vec::new(),
            steps: 0,
            last_draws: None,
            sample_substep: SUBSTEPS,
            skip_images: false,
        }
    }

    /// The task.
    pub fn task(&self) -> &CompiledTask {
        &self.task
    }

    /// `seed(seed)` + `reset()` (+ `set_init_state(row)` when given).
    pub fn reset(
        &mut self,
        seed: u32,
        init_state: Option<&[f64]>,
    ) -> Result<GymObservation, EnvError> {
        // The same seed gives the same fixture poses: reuse the placed model and only reset the
        // data (LIBERO rebuilds everything; the result is the same state, in well under 1 ms).
        match (self.sim.as_mut(), &self.last_draws) {
            (Some(sim), Some((s, draws))) if *s == seed => {
                self.task.apply_draws(sim, draws, false)?;
                let ctl = Controller::new(sim)?;
                if let Some(row) = init_state {
                    sim.set_flat_state(row)?;
                }
                self.ctl = Some(ctl);
            }
            _ => {
                let draws = self.task.draws(seed)?;
                let mut sim = Sim::new(&self.task.model)?;
                self.task.apply_draws(&mut sim, &draws, true)?;
                let ctl = Controller::new(&mut sim)?;
                if let Some(row) = init_state {
                    sim.set_flat_state(row)?;
                }
                self.sim = Some(sim);
                self.ctl = Some(ctl);
                self.last_draws = Some((seed, draws));
            }
        }
        self.steps = 0;
        // reset()'s forced observable update leaves the timer phase at the period's end; the
        // forced update of set_init_state() moves it one substep on.
        self.sample_substep = SUBSTEPS;
        if init_state.is_some() {
            self.sample_substep = SUBSTEPS - 1;
        }
        if self.renderers.is_empty() {
            for name in self.config.cameras.clone() {
                let cam = self.task.model.require(ObjKind::Camera, &name)?;
                let r = Renderer::new(
                    &self.task.model,
                    self.config.image_size,
                    self.config.image_size,
                    self.config.render,
                    self.config.depth,
                )?;
                self.renderers.push((cam, r));
            }
        }
        self.observe()
    }

    /// Renders no camera in the observation of the next [`Env::step`] only (a policy that will
    /// not read it: the actions of a chunk run open loop). Resets and state loads always render.
    pub fn skip_images_once(&mut self) {
        self.skip_images = true;
    }

    /// One 20 Hz step of a 7-D action in [−1, 1].
    pub fn step(&mut self, action: [f64; 7]) -> Result<StepResult, EnvError> {
        let skip = std::mem::take(&mut self.skip_images);
        if self.steps >= self.config.horizon {
            return Err(EnvError::Finished(self.config.horizon));
        }
        let (Some(sim), Some(ctl)) = (self.sim.as_mut(), self.ctl.as_mut()) else {
            return Err(EnvError::NotReset);
        };
        let mut sampled = None;
        match self.config.observation {
            ObsTiming::Libero => {
                let at = self.sample_substep - 1;
                let (task, config) = (&self.task, &self.config);
                let renderers: &mut [(usize, Renderer)] =
                    if skip { &mut [] } else { &mut self.renderers };
                ctl.step_sampled(sim, &action, &mut |k, sim| {
                    if k == at {
                        sampled = Some(observe(task, config, renderers, sim));
                    }
                });
            }
            ObsTiming::EndOfStep => ctl.step(sim, &action),
        }
        self.steps += 1;
        // LIBERO checks success on the data as the last mj_step leaves it. An atom the predicates
        // cannot evaluate counts as false here (so the episode can still run); `evaluate_goal`
        // reports it.
        let info = self.task.evaluate_goal_lenient(sim);
        let obs = match sampled {
            Some(obs) => obs?,
            None => {
                sim.forward();
                let renderers: &mut [(usize, Renderer)] =
                    if skip { &mut [] } else { &mut self.renderers };
                observe(&self.task, &self.config, renderers, sim)?
            }
        };
        Ok(StepResult {
            obs,
            terminated: info.success,
            truncated: self.steps >= self.config.horizon,
            info,
        })
    }

    /// `[time, qpos…, qvel…]`.
    pub fn flat_state(&self) -> Result<Vec<f64>, EnvError> {
        Ok(self.sim.as_ref().ok_or(EnvError::NotReset)?.flat_state())
    }

    /// Loads `[time, qpos…, qvel…]` (LIBERO's `set_init_state`; the controller is untouched).
    /// Like LIBERO's forced observable update, this moves [`ObsTiming::Libero`]'s sample one
    /// substep earlier.
    pub fn set_flat_state(&mut self, state: &[f64]) -> Result<GymObservation, EnvError> {
        self.sim
            .as_mut()
            .ok_or(EnvError::NotReset)?
            .set_flat_state(state)?;
        self.sample_substep = if self.sample_substep > 1 {
            self.sample_substep - 1
        } else {
            SUBSTEPS
        };
        self.observe()
    }

    /// The simulation, for direct reads.
    pub fn sim(&self) -> Option<&Sim> {
        self.sim.as_ref()
    }

    /// The simulation, for direct writes (rendering extra frames, scene changes); the caller keeps
    /// the state consistent (call `forward` after writing positions).
    pub fn sim_mut(&mut self) -> Option<&mut Sim> {
        self.sim.as_mut()
    }

    /// The seed of the last reset (its fixture poses), if any.
    pub fn reset_seed(&self) -> Option<u32> {
        self.last_draws.as_ref().map(|(s, _)| *s)
    }

    fn observe(&mut self) -> Result<GymObservation, EnvError> {
        let sim = self.sim.as_mut().ok_or(EnvError::NotReset)?;
        observe(&self.task, &self.config, &mut self.renderers, sim)
    }
}

/// LIBERO's observation keys, read from `sim` as it stands (no forward pass).
fn observe(
    task: &CompiledTask,
    config: &EnvConfig,
    renderers: &mut [(usize, Renderer)],
    sim: &mut Sim,
) -> Result<GymObservation, EnvError> {
    {
        let mut obs = GymObservation::default();
        let q = sim.qpos().to_vec();
        let v = sim.qvel().to_vec();
        let jp: Vec<f64> = q[..7].to_vec();
        obs.vectors.insert("robot0_joint_pos".into(), jp.clone());
        obs.vectors.insert(
            "robot0_joint_pos_cos".into(),
            jp.iter().map(|x| x.cos()).collect(),
        );
        obs.vectors.insert(
            "robot0_joint_pos_sin".into(),
            jp.iter().map(|x| x.sin()).collect(),
        );
        obs.vectors
            .insert("robot0_joint_vel".into(), v[..7].to_vec());
        let site = sim.id(ObjKind::Site, "gripper0_grip_site")?;
        let hand = sim.id(ObjKind::Body, "robot0_right_hand")?;
        obs.vectors.insert(
            "robot0_eef_pos".into(),
            sim.site_xpos(site).unwrap_or_default().to_vec(),
        );
        let h = sim.xquat(hand).unwrap_or_default();
        obs.vectors
            .insert("robot0_eef_quat".into(), vec![h[1], h[2], h[3], h[0]]);
        obs.vectors
            .insert("robot0_gripper_qpos".into(), q[7..9].to_vec());
        obs.vectors
            .insert("robot0_gripper_qvel".into(), v[7..9].to_vec());
        for o in task.scene.movables() {
            if let Some(b) = body_of(sim, &o.name) {
                let p = sim.xpos(b).unwrap_or_default();
                let w = sim.xquat(b).unwrap_or_default();
                obs.vectors.insert(format!("{}_pos", o.name), p.to_vec());
                obs.vectors
                    .insert(format!("{}_quat", o.name), vec![w[1], w[2], w[3], w[0]]);
            }
        }
        let markers = crate::visual_markers(task, sim);
        for (cam, r) in renderers.iter_mut() {
            r.render_with_markers(sim, *cam, &markers)?;
            let mut rgb = r.rgb().to_vec();
            let mut depth = config.depth.then(|| r.depth().to_vec());
            if config.opengl_rows {
                cerebra_sim::flip_rows(&mut rgb, r.width() * 3);
                if let Some(d) = depth.as_mut() {
                    cerebra_sim::flip_rows(d, r.width());
                }
            }
            let name = sim
                .model()
                .name(ObjKind::Camera, *cam)
                .unwrap_or("camera")
                .to_string();
            obs.images.insert(
                format!("{name}_image"),
                Image {
                    width: r.width(),
                    height: r.height(),
                    rgb,
                    depth,
                },
            );
        }
        Ok(obs)
    }
}
