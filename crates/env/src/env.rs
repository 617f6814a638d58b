use std::path::Path;

use cerebra_scene::init_file::InitStates;
use cerebra_scene::placement::reset_draws;
use cerebra_scene::{AssetPaths, ComposedScene, Flavor};
use cerebra_sim::{Model, ObjKind, Sim, SimError};
use serde::Serialize;

/// Errors of the environment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvError {
    /// Scene building failed.
    #[error(transparent)]
    Scene(#[from] cerebra_scene::SceneError),
    /// MuJoCo failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An init row index is out of range.
    #[error("init row {row} requested, the file has {rows}")]
    Row {
        /// Requested.
        row: usize,
        /// Available.
        rows: usize,
    },
    /// `step` was called before `reset`.
    #[error("step before reset")]
    NotReset,
    /// `step` was called after the horizon.
    #[error("the episode ended at its horizon of {0} steps")]
    Finished(usize),
    /// A predicate names something the scene lacks.
    #[error("goal atom {0:?} names an unknown object or region")]
    Atom(String),
    /// RoboCerebra's goal.json monitor was asked for a class the fork gives none.
    #[error(
        "RoboCerebra's goal monitor exists for the coffee-table, kitchen and study classes, not {0}"
    )]
    NoMonitor(String),
    /// A benchmark worker thread panicked.
    #[error("a benchmark worker thread panicked")]
    Worker,
}

/// A composed and compiled task.
#[derive(Debug, Clone)]
pub struct CompiledTask {
    /// The scene.
    pub scene: ComposedScene,
    /// The compiled model (fixtures at the origin until a reset places them).
    pub model: Model,
}

impl CompiledTask {
    /// Composes and compiles a BDDL file; RoboCerebraBench's file names
    /// (`COFFEE_TABLESCENE_…`, …) get RoboCerebra's versions of the classes.
    pub fn load(bddl: &Path, assets: &AssetPaths) -> Result<CompiledTask, EnvError> {
        CompiledTask::load_as(bddl, assets, Flavor::of_file(bddl))
    }

    /// Composes and compiles a BDDL file with the classes of `flavor`.
    pub fn load_as(
        bddl: &Path,
        assets: &AssetPaths,
        flavor: Flavor,
    ) -> Result<CompiledTask, EnvError> {
        let scene = ComposedScene::from_bddl_file_as(bddl, assets, flavor)?;
        let model = Model::from_xml_str(&scene.mjcf_text())?;
        Ok(CompiledTask { scene, model })
    }

    /// Composes and compiles BDDL text; `name` (the file it came from) names it in errors and
    /// chooses the flavor, as for a file.
    pub fn from_bddl_text(
        text: &str,
        name: &str,
        assets: &AssetPaths,
    ) -> Result<CompiledTask, EnvError> {
        let scene = ComposedScene::from_bddl_text(text, name, assets)?;
        let model = Model::from_xml_str(&scene.mjcf_text())?;
        Ok(CompiledTask { scene, model })
    }

    /// LIBERO's benchmark flow up to the state: `seed(seed)`, `reset()` (fixture poses from the
    /// NumPy stream), then, if given, `set_init_state(row)`; otherwise the sampled object poses.
    pub fn reset(&self, seed: u32, init_row: Option<&[f64]>) -> Result<Sim, EnvError> {
        let draws = self.draws(seed)?;
        let mut sim = Sim::new(&self.model)?;
        self.apply_draws(&mut sim, &draws, true)?;
        if let Some(row) = init_row {
            sim.set_flat_state(row)?;
        }
        Ok(sim)
    }

    /// The reset draws of `seed` (fixture poses, object poses, articulation joint values).
    pub fn draws(&self, seed: u32) -> Result<cerebra_scene::placement::ResetDraws, EnvError> {
        // LIBERO reads site positions for site samplers with fixtures still at the origin.
        let mut scratch: Option<Sim> = None;
        let model = &self.model;
        let mut site_pos = |site: &str, joints: &[(String, f64)]| -> Option<[f64; 3]> {
            if scratch.is_none() {
                scratch = Sim::new(model).ok();
            }
            let s = scratch.as_mut()?;
            s.reset();
            for (j, v) in joints {
                if let Some(adr) = model
                    .id(ObjKind::Joint, j)
                    .and_then(|j| model.jnt_qposadr(j))
                {
                    s.qpos_mut()[adr] = *v;
                }
            }
            s.forward();
            s.site_xpos(model.id(ObjKind::Site, site)?)
        };
        Ok(reset_draws(&self.scene, seed, 2, &mut site_pos)?)
    }

    /// Writes reset draws into `sim`: fixture body poses (when `fixtures`; this copies the
    /// model), the robot's initial joints and gripper, articulation joints and object poses,
    /// then `mj_forward`.
    pub fn apply_draws(
        &self,
        sim: &mut Sim,
        draws: &cerebra_scene::placement::ResetDraws,
        fixtures: bool,
    ) -> Result<(), EnvError> {
        if fixtures {
            let mut poses = Vec::new();
            for (name, p, fixture) in &draws.placed {
                if let (true, Some(body)) = (*fixture, body_of(sim, name)) {
                    poses.push((body, p.pos, p.quat));
                }
            }
            sim.set_body_poses(&poses)?;
        }
        sim.reset();
        // Robot at its initial joints, gripper at its initial opening.
        let init_q = [
            0.0,
            -1.61037389e-01,
            0.00,
            -2.44459747e00,
            0.00,
            2.22675220e00,
            std::f64::consts::PI / 4.0,
        ];
        {
            let q = sim.qpos_mut();
            q[..7].copy_from_slice(&init_q);
            q[7] = 0.020833;
            q[8] = -0.020833;
        }
        for (j, v) in &draws.joints {
            if let Some(adr) = sim
                .model()
                .id(ObjKind::Joint, j)
                .and_then(|j| sim.model().jnt_qposadr(j))
            {
                sim.qpos_mut()[adr] = *v;
            }
        }
        for (name, p, fixture) in &draws.placed {
            if *fixture {
                continue;
            }
            let j = sim.model().id(ObjKind::Joint, &format!("{name}_joint0"));
            if let Some(adr) = j.and_then(|j| sim.model().jnt_qposadr(j)) {
                let q = sim.qpos_mut();
                q[adr..adr + 3].copy_from_slice(&p.pos);
                q[adr + 3..adr + 7].copy_from_slice(&p.quat);
            }
        }
        sim.ctrl_mut().iter_mut().for_each(|c| *c = 0.0);
        sim.forward();
        Ok(())
    }

    /// Like [`CompiledTask::reset`], also returning the controller LIBERO creates at reset (goal and
    /// nullspace target from the robot's initial joints, before the init row is loaded).
    pub fn reset_with_controller(
        &self,
        seed: u32,
        init_row: Option<&[f64]>,
    ) -> Result<(Sim, crate::Controller), EnvError> {
        let mut sim = self.reset(seed, None)?;
        let ctl = crate::Controller::new(&mut sim)?;
        if let Some(row) = init_row {
            sim.set_flat_state(row)?;
        }
        Ok((sim, ctl))
    }
}

/// Reads row `k` of an init-state file.
pub fn init_row(path: &Path, k: usize) -> Result<Vec<f64>, EnvError> {
    let states = InitStates::read(path)?;
    let rows = states.len();
    states
        .rows
        .into_iter()
        .nth(k)
        .ok_or(EnvError::Row { row: k, rows })
}

/// Body id of an object root (`{name}_main`).
pub fn body_of(sim: &Sim, name: &str) -> Option<usize> {
    sim.model().id(ObjKind::Body, &format!("{name}_main"))
}

/// One evaluated goal atom.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AtomValue {
    /// Predicate name.
    pub pred: String,
    /// Arguments.
    pub args: Vec<String>,
    /// Value.
    pub value: bool,
}

/// The goal conjunction.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct GoalValue {
    /// Every atom (all are evaluated).
    pub atoms: Vec<AtomValue>,
    /// Their conjunction.
    pub success: bool,
}

/// A pose.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Pose {
    /// World position.
    pub pos: [f64; 3],
    /// Orientation, wxyz.
    pub quat_wxyz: [f64; 4],
}

/// What `cerebra scene probe` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Probe {
    /// nq.
    pub nq: usize,
    /// nv.
    pub nv: usize,
    /// Every object and fixture of the BDDL file by instance name, the workspace included (the
    /// pose of the arena's workspace body: `table`, `floor`, …).
    pub objects: std::collections::BTreeMap<String, Pose>,
    /// Grip-site position.
    pub eef_pos: [f64; 3],
    /// `robot0_right_hand` orientation, xyzw.
    pub eef_quat_xyzw: [f64; 4],
    /// Finger joint positions.
    pub gripper_qpos: [f64; 2],
    /// Goal atoms.
    pub goal: GoalValue,
}

impl CompiledTask {
    /// Measures the state of `sim`.
    pub fn probe(&self, sim: &Sim) -> Result<Probe, EnvError> {
        let mut objects = std::collections::BTreeMap::new();
        for o in &self.scene.objects {
            if let Some(b) = body_of(sim, &o.name) {
                objects.insert(
                    o.name.clone(),
                    Pose {
                        pos: sim.xpos(b).unwrap_or_default(),
                        quat_wxyz: sim.xquat(b).unwrap_or_default(),
                    },
                );
            }
        }
        // The workspace instances LIBERO lists with the fixtures (`main_table - table`): the
        // arena's workspace body.
        let workspace = self.scene.class.workspace_body();
        for (name, category) in &self.scene.spec.fixtures {
            let is_workspace =
                cerebra_assets::ClassInfo::of(category).is_some_and(|c| c.is_workspace());
            if let (true, Some(b)) = (is_workspace, sim.model().id(ObjKind::Body, workspace)) {
                objects.insert(
                    name.clone(),
                    Pose {
                        pos: sim.xpos(b).unwrap_or_default(),
                        quat_wxyz: sim.xquat(b).unwrap_or_default(),
                    },
                );
            }
        }
        let site = sim.id(ObjKind::Site, "gripper0_grip_site")?;
        let hand = sim.id(ObjKind::Body, "robot0_right_hand")?;
        let q = sim.xquat(hand).unwrap_or_default();
        let goal = self.evaluate_goal(sim)?;
        Ok(Probe {
            nq: sim.model().nq(),
            nv: sim.model().nv(),
            objects,
            eef_pos: sim.site_xpos(site).unwrap_or_default(),
            eef_quat_xyzw: [q[1], q[2], q[3], q[0]],
            gripper_qpos: [sim.qpos()[7], sim.qpos()[8]],
            goal,
        })
    }

    /// Evaluates every goal atom with LIBERO's formulas.
    pub fn evaluate_goal(&self, sim: &Sim) -> Result<GoalValue, EnvError> {
        let mut atoms = Vec::new();
        let mut success = true;
        for atom in &self.scene.spec.goal {
            let value = crate::predicates::eval_atom(&self.scene, sim, atom)?;
            success = success && value;
            atoms.push(AtomValue {
                pred: atom[0].clone(),
                args: atom[1..].to_vec(),
                value,
            });
        }
        Ok(GoalValue { atoms, success })
    }
}

impl CompiledTask {
    /// Like [`CompiledTask::evaluate_goal`], with atoms that cannot be evaluated (a predicate the
    /// physical predicates lack, such as `in` between two objects) counted as false.
    pub fn evaluate_goal_lenient(&self, sim: &Sim) -> GoalValue {
        let mut atoms = Vec::new();
        let mut success = true;
        for atom in &self.scene.spec.goal {
            let value = crate::predicates::eval_atom(&self.scene, sim, atom).unwrap_or(false);
            success = success && value;
            atoms.push(AtomValue {
                pred: atom.first().cloned().unwrap_or_default(),
                args: atom.get(1..).unwrap_or_default().to_vec(),
                value,
            });
        }
        GoalValue { atoms, success }
    }
}

/// LIBERO's visual state changes, as render markers: the red burner disk of every stove that
/// is on (LIBERO toggles the burner site's alpha each step; the composed model keeps it hidden).
pub fn visual_markers(task: &CompiledTask, sim: &Sim) -> Vec<cerebra_sim::Marker> {
    let mut out = Vec::new();
    for o in task
        .scene
        .objects
        .iter()
        .filter(|o| o.category == "flat_stove")
    {
        let qs: Vec<f64> = o
            .joints
            .iter()
            .filter_map(|j| sim.model().id(ObjKind::Joint, j))
            .filter_map(|j| sim.model().jnt_qposadr(j))
            .map(|a| sim.qpos()[a])
            .collect();
        let on = cerebra_assets::ClassInfo::of(&o.category)
            .and_then(|c| c.articulation())
            .and_then(|a| a.is_on(&qs))
            .unwrap_or(false);
        if !on {
            continue;
        }
        if let Some(site) = sim.model().id(ObjKind::Site, &format!("{}_burner", o.name)) {
            out.push(cerebra_sim::Marker {
                size: sim.model().site_size(site).unwrap_or([0.0625, 0.0005, 0.0]),
                pos: sim.site_xpos(site).unwrap_or_default(),
                mat: sim.site_xmat(site).unwrap_or_default(),
                rgba: [0.9, 0.05, 0.05, 1.0],
            });
        }
    }
    out
}
