//! The physical backend: MuJoCo with LIBERO's scenes, a System 1 [`Policy`] acting through the
//! 7-D OSC_POSE action, and facts read from the simulator with LIBERO's predicates plus
//! RoboCerebra's `pick`/`pour` monitors.
//!
//! # Time
//! One tick is one 20 Hz control step. [`Backend::execute`] asks the policy for actions, steps the
//! env, and calls the engine back after every step with `settle: false`: the engine then runs
//! exactly one goal-monitor check through [`Facts::holds`] (which advances the pick/pour logs, as
//! RC's `_check_success` does once per env step). Every other reader goes through
//! [`World::peek`], which reads a copy of the monitors and leaves them untouched.
//!
//! # Anchors
//! Paper mode teleports to the state a step began in. A task with `demo.hdf5` states uses them
//! ([`Task::anchor_states`]); otherwise [`record_anchors`] runs the GT plan once with the
//! scripted System 1 from the seed-0 reset and keeps the state at the start of every step it
//! reached ([`PhysicalAnchors`], cached on disk by [`anchors_for`]). A step the GT run could not
//! reach has no anchor, and asking for it names the step and why.
//!
//! # Episodes
//! [`Backend::start`] resets the scene with the episode seed (LIBERO's placement draws) and runs
//! ten no-op settle steps, or, with [`PhysicalOptions::start_at_anchor`] (paper mode), loads the
//! step-0 anchor as the released evaluator starts from the demonstration's first state. A
//! simulator error or an unstable state fails the running subgoal with the reason; the state is
//! then frozen, and later subgoals fail at once, so the episode ends failed and the run goes on.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use cerebra_env::monitors::{MonitorRules, Monitors};
use cerebra_env::{Env, EnvConfig, GymObservation};
use cerebra_policies::{Policy, PolicyInput, PolicyStatus, ScriptedPolicy, StepCommand};

use cerebra_scene::ObjectInfo;
use cerebra_sim::{ObjKind, RenderSettings, Renderer};
use cerebra_skills::Settings;
use cerebra_skills::geometry::{Gripper, collision_geoms};
use cerebra_world::{Facts, GoalItem, Loc, Monitor, Predicate, SceneEvent, Task, View, WorldState};
use serde::{Deserialize, Serialize};

use super::{
    Backend, BackendError, Failure, FailureKind, Flow, Outcome, SceneChange, Subgoal, Tick, World,
};
use crate::episode::TableRule;
use crate::rollout::Rollout;

/// The reset seed of recorded anchors (LIBERO's evaluators use `env.seed(0)`).
pub const ANCHOR_SEED: u32 = 0;
/// Control steps the GT run may spend on one step while recording anchors.
pub const RECORD_BUDGET: usize = 600;
/// No-op steps after a reset, gripper open (as LIBERO's evaluators settle the scene).
pub const SETTLE_STEPS: usize = 10;
/// The Random Disturbance shift in metres (RC: base y ± 0.15).
pub const MOVE_DY: f64 = 0.15;
/// Bumped whenever recorded anchors would change (their format or the way they are recorded).
const ANCHOR_FORMAT: u32 = 4;

/// A saved physical state: the reset seed (its fixture poses) and the flat MuJoCo state.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalState {
    /// The seed whose reset draws placed the fixtures.
    pub seed: u32,
    /// `[time, qpos…, qvel…]`.
    pub flat: Vec<f64>,
}

/// Anchor states of one task: `states[s]` is the state step `s` began in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicalAnchors {
    /// The reset seed the states belong to.
    pub seed: u32,
    /// One flat state per reached step.
    pub states: Vec<Vec<f64>>,
    /// Where they come from (`demo.hdf5`, or the scripted GT run).
    pub source: String,
    /// Why the GT run stopped before the last step (`None` when every step has an anchor).
    pub stopped: Option<String>,
    /// It stopped because System 1 did not complete a step (not because the scene failed).
    #[serde(default)]
    pub stopped_by_system1: bool,
}

/// Settings of a physical backend.
#[derive(Debug, Clone)]
pub struct PhysicalOptions {
    /// Start every episode from the step-0 anchor (paper mode) instead of a seeded reset.
    pub start_at_anchor: bool,
    /// Side of the rendered agentview frames (planner images, videos).
    pub image_size: usize,
}

impl Default for PhysicalOptions {
    fn default() -> Self {
        PhysicalOptions {
            start_at_anchor: false,
            image_size: 256,
        }
    }
}

fn err(message: String) -> BackendError {
    BackendError {
        backend: "physical",
        message,
        system1: false,
    }
}

/// Composes and compiles a task's BDDL into a scene.
///
/// # Errors
/// [`BackendError`] naming the task's BDDL file.
pub fn compose(task: &Task, home: &Path) -> Result<cerebra_env::CompiledTask, BackendError> {
    let name = task.dir.join(&task.spec.scene).display().to_string();
    cerebra_env::CompiledTask::from_bddl_text(
        &task.bddl,
        &name,
        &cerebra_scene::AssetPaths::under(home),
    )
    .map_err(|e| err(format!("{name}: {e}")))
}

/// A task's hidden objects with the container regions its `:init` puts them in, for
/// [`seat_hidden`].
pub fn hidden_seats(task: &Task, scene: &cerebra_env::CompiledTask) -> Vec<(ObjectInfo, String)> {
    let mut out = Vec::new();
    for h in &task.spec.memory.hidden_objects {
        let region = task
            .scene
            .init
            .iter()
            .find_map(|a| match a.words.as_slice() {
                [p, o, r] if p.eq_ignore_ascii_case("in") && o == h => Some(r.clone()),
                _ => None,
            });
        if let (Some(r), Some(o)) = (region, scene.scene.object(h))
            && scene.model.id(ObjKind::Site, &r).is_some()
        {
            out.push((o.clone(), r));
        }
    }
    out
}

/// Seats hidden objects on the floor of their containers after a fresh reset
/// ([`cerebra_skills::geometry::seat_in_region`]): LIBERO's sampler can leave one on the cabinet
/// instead, in view. Loaded states are left as they are.
pub fn seat_hidden(sim: &mut cerebra_sim::Sim, seats: &[(ObjectInfo, String)]) {
    for (o, r) in seats {
        cerebra_skills::geometry::seat_in_region(sim, o, r);
    }
}

/// The env's settings: no cameras, unless System 1 reads some ([`Policy::cameras`]); those are
/// rendered into every observation at the policy's size, bottom row first as LIBERO returns them.
fn env_config(policy: &dyn Policy) -> EnvConfig {
    let (cameras, size) = policy.cameras();
    EnvConfig {
        opengl_rows: !cameras.is_empty(),
        image_size: if cameras.is_empty() {
            EnvConfig::default().image_size
        } else {
            size
        },
        cameras,
        horizon: usize::MAX,
        ..EnvConfig::default()
    }
}

fn seed32(seed: u64) -> u32 {
    (seed ^ (seed >> 32)) as u32
}

/// The physical world of one task.
pub struct PhysicalBackend<'a> {
    task: &'a Task,
    env: Env,
    policy: Box<dyn Policy>,
    anchors: Arc<PhysicalAnchors>,
    opts: PhysicalOptions,
    monitors: Monitors,
    /// RC's tracked regions (the common inside regions and the table region, as the BDDL has them).
    pick_regions: Vec<String>,
    /// The fork's per-class monitor rules (pour threshold, when the skip flag clears).
    rules: MonitorRules,
    base_y: BTreeMap<String, f64>,
    obs: GymObservation,
    gripper: Option<Gripper>,
    /// The table's `table_top` site and collision geom.
    table: Option<(usize, usize)>,
    poured: BTreeSet<(String, String)>,
    renderer: Option<(usize, Renderer)>,
    /// A simulator error that froze the episode.
    broken: Option<String>,
    rollout: Option<Rollout>,
    ticks: usize,
    /// When tracing: every stretch of control steps since the last state load (for benchmarks).
    trace: Option<Vec<cerebra_env::bench::Segment>>,
    /// When recording: the state before every control step and the step's action (demonstrations).
    frames: Option<Vec<(Vec<f64>, [f64; 7])>>,
}

impl std::fmt::Debug for PhysicalBackend<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicalBackend")
            .field("task", &self.task.spec.id)
            .field("ticks", &self.ticks)
            .finish_non_exhaustive()
    }
}

impl<'a> PhysicalBackend<'a> {
    /// A backend over `task` (world spec) with its composed scene, anchor states and System 1.
    pub fn new(
        task: &'a Task,
        scene: cerebra_env::CompiledTask,
        anchors: Arc<PhysicalAnchors>,
        policy: Box<dyn Policy>,
        opts: PhysicalOptions,
    ) -> Self {
        let rules = MonitorRules::for_class(scene.scene.class);
        let mut pick_regions: Vec<String> =
            cerebra_assets::robocerebra::COMMON_CHECK_INSIDE_REGIONS
                .iter()
                .map(|(c, s)| format!("{c}_1_{s}"))
                .filter(|r| task.info.regions.contains_key(r))
                .collect();
        if let Some(t) = &task.info.table_region {
            pick_regions.push(t.clone());
        }
        PhysicalBackend {
            task,
            env: Env::new(scene, env_config(policy.as_ref())),
            policy,
            anchors,
            opts,
            monitors: Monitors::new(&rules),
            pick_regions,
            rules,
            base_y: BTreeMap::new(),
            obs: GymObservation::default(),
            gripper: None,
            table: None,
            poured: BTreeSet::new(),
            renderer: None,
            broken: None,
            rollout: None,
            ticks: 0,
            trace: None,
            frames: None,
        }
    }

    /// The scripted System 1 with default settings.
    pub fn scripted(task: &Task) -> Box<dyn Policy> {
        Box::new(ScriptedPolicy::new(
            Settings::default(),
            Some(task.info.clone()),
        ))
    }

    /// Whether this backend runs `task`.
    pub fn is_for(&self, task: &Task) -> bool {
        std::ptr::eq(self.task, task)
    }

    /// The System 1 label for results.
    pub fn policy_name(&self) -> String {
        self.policy.name()
    }

    /// System 1 (its episode fault and query latencies are read after an episode).
    pub fn policy(&self) -> &dyn Policy {
        self.policy.as_ref()
    }

    /// Starts writing a rollout record for the next episode (replacing any unfinished one).
    pub fn set_rollout(&mut self, rollout: Option<Rollout>) {
        self.rollout = rollout;
    }

    /// Finishes the rollout record (flushes the JSONL, writes the video); returns its files.
    ///
    /// # Errors
    /// A message naming the file that could not be written.
    pub fn finish_rollout(&mut self) -> Result<Vec<PathBuf>, String> {
        match self.rollout.take() {
            Some(r) => r.finish(),
            None => Ok(Vec::new()),
        }
    }

    /// Starts (or stops) keeping a trace of the states loaded and the actions stepped, which
    /// [`cerebra_env::bench::raw_replay_seconds`] replays with plain `mj_step`.
    pub fn set_trace(&mut self, on: bool) {
        self.trace = on.then(Vec::new);
    }

    /// The trace kept since [`set_trace`](Self::set_trace) or the last call (emptied).
    pub fn take_trace(&mut self) -> Vec<cerebra_env::bench::Segment> {
        self.trace.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Starts (or stops) recording every control step as a demonstration frame: the flat state
    /// before the step (`[time, qpos…, qvel…]`) and the action stepped, robomimic's
    /// `states[t]`/`actions[t]` pairing. Settle steps and [`step_action`](Self::step_action)
    /// count as well as the subgoals' steps.
    pub fn set_frames(&mut self, on: bool) {
        self.frames = on.then(Vec::new);
    }

    /// The frames recorded so far (kept).
    pub fn frames(&self) -> &[(Vec<f64>, [f64; 7])] {
        self.frames.as_deref().unwrap_or_default()
    }

    /// The frames recorded since [`set_frames`](Self::set_frames) or the last call (emptied).
    pub fn take_frames(&mut self) -> Vec<(Vec<f64>, [f64; 7])> {
        self.frames.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Starts an episode at `row`, a flat state loaded over the [`ANCHOR_SEED`] reset (the way
    /// RoboCerebra and LIBERO load a demonstration or init state: fixture poses from the seed-0
    /// draws, every joint from the row), or at the plain seed-0 reset when `row` is `None`. No
    /// settle steps are run; the monitors start afresh.
    ///
    /// # Errors
    /// [`BackendError`] when the reset or the state load fails.
    pub fn start_at_row(&mut self, row: Option<&[f64]>) -> Result<(), BackendError> {
        self.policy.begin_episode();
        self.monitors.reset();
        self.poured.clear();
        self.broken = None;
        self.ticks = 0;
        self.reset_to(ANCHOR_SEED, row)?;
        self.capture_base_y();
        self.trace_state();
        self.note("start", "row");
        Ok(())
    }

    /// One control step of `action` outside any subgoal (settling, replaying a demonstration).
    ///
    /// # Errors
    /// The simulator's error, or instability, as a message; the episode is then broken.
    pub fn step_action(&mut self, action: [f64; 7]) -> Result<(), String> {
        let r = self.step(action);
        if let Err(e) = &r {
            self.broken = Some(e.clone());
        }
        self.ticks += 1;
        r
    }

    /// A goal predicate read without advancing the monitors (as [`World::peek`]).
    pub fn peek_predicate(&self, p: &Predicate) -> bool {
        self.peek_inner(p)
    }

    /// The current flat state `[time, qpos…, qvel…]`.
    ///
    /// # Errors
    /// [`BackendError`] before the first start.
    pub fn flat_state(&self) -> Result<Vec<f64>, BackendError> {
        self.env
            .flat_state()
            .map_err(|e| err(format!("reading the state: {e}")))
    }

    fn capture_base_y(&mut self) {
        // RC captures the base y of every movable object once, after the scene is placed.
        self.base_y.clear();
        if let Some(sim) = self.env.sim() {
            for o in &self.task.info.objects {
                if let Some(adr) = sim
                    .model()
                    .id(ObjKind::Joint, &format!("{o}_joint0"))
                    .and_then(|j| sim.model().jnt_qposadr(j))
                {
                    self.base_y.insert(o.clone(), sim.qpos()[adr + 1]);
                }
            }
        }
    }

    /// Opens a new stretch of the trace at the current state.
    fn trace_state(&mut self) {
        if self.trace.is_none() {
            return;
        }
        let seed = self.env.reset_seed().unwrap_or(ANCHOR_SEED);
        if let (Ok(flat), Some(t)) = (self.env.flat_state(), self.trace.as_mut()) {
            t.push((seed, flat, Vec::new()));
        }
    }

    /// Control steps run since `start`.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    fn sim(&self) -> Option<&cerebra_sim::Sim> {
        self.env.sim()
    }

    fn scene(&self) -> &cerebra_scene::ComposedScene {
        &self.env.task().scene
    }

    fn atom(&self, words: &[String]) -> bool {
        let Some(sim) = self.sim() else {
            return false;
        };
        cerebra_env::predicates::eval_atom(self.scene(), sim, words).unwrap_or(false)
    }

    fn body_pose(&self, obj: &str) -> Option<([f64; 3], [f64; 4])> {
        let sim = self.sim()?;
        let b = cerebra_env::body_of(sim, obj)?;
        Some((sim.xpos(b)?, sim.xquat(b)?))
    }

    /// `in obj <table region>` as RoboCerebra's table TargetZone decides it: a zone of
    /// half-height 0.007 m on the table top with RC's margins (upper bound + 0.05 m, lower bound
    /// − 0.01 m) on the object's body position, over the whole table top in xy. The stock scene
    /// has no site for the table region, so this stands in for the fork's zone.
    fn in_table(&self, obj: &str) -> bool {
        let (Some(sim), Some((site, geom))) = (self.sim(), self.table) else {
            return false;
        };
        let Some((p, _)) = self.body_pose(obj) else {
            return false;
        };
        let top = sim.site_xpos(site).unwrap_or_default()[2];
        let b = cerebra_skills::geometry::world_bounds(sim, &[geom]);
        p[0] > b.min[0]
            && p[0] < b.max[0]
            && p[1] > b.min[1]
            && p[1] < b.max[1]
            && p[2] > top - 0.007 - 0.01
            && p[2] < top + 0.007 + 0.05
    }

    /// `in obj <site>` with RoboCerebra's containment margins (`site_object.py`,
    /// `target_zones.py`): the site's box `pos ± |R·size|`, its upper bound raised by 0.05 m and its
    /// lower bound lowered by 0.02 m for a site of an object or fixture (0.01 m for a workspace
    /// zone), strict on the object's body position. `None` when `region` is no site.
    fn in_site(&self, obj: &str, region: &str) -> Option<bool> {
        let sim = self.sim()?;
        let site = sim.model().id(ObjKind::Site, region)?;
        let (p, _) = self.body_pose(obj)?;
        let owned = self
            .scene()
            .objects
            .iter()
            .any(|o| o.sites.iter().any(|s| s.name == region));
        let margins =
            cerebra_scene::containment_margins(cerebra_scene::Flavor::RoboCerebra, !owned);
        Some(cerebra_env::predicates::in_box(sim, site, p, margins))
    }

    fn is_table(&self, region: &str) -> bool {
        self.task.info.table_region.as_deref() == Some(region)
    }

    /// `in obj region`: a region site with RoboCerebra's margins (the whole-table region too when
    /// the BDDL defines it, RC's table TargetZone), else the arena's table top for the whole-table
    /// region, else LIBERO's predicate.
    fn inside(&self, obj: &str, region: &str) -> bool {
        if let Some(v) = self.in_site(obj, region) {
            v
        } else if self.is_table(region) {
            self.in_table(obj)
        } else {
            self.atom(&["in".into(), obj.to_string(), region.to_string()])
        }
    }

    fn regions_of(&self, obj: &str) -> Vec<String> {
        self.pick_regions
            .iter()
            .filter(|r| self.inside(obj, r))
            .cloned()
            .collect()
    }

    /// Evaluates `p` against `monitors` (the live ones for the goal monitor, a copy for a peek).
    fn eval(&self, monitors: &mut Monitors, p: &Predicate) -> bool {
        match p {
            Predicate::Pick(o) => {
                let Some((_, q)) = self.body_pose(o) else {
                    return false;
                };
                let regions = self.regions_of(o);
                monitors.pick(o, q, &regions)
            }
            Predicate::Pour(a, b) => {
                let (Some((pa, qa)), Some((pb, _))) = (self.body_pose(a), self.body_pose(b)) else {
                    return false;
                };
                monitors.pour(a, b, pa, qa, pb, self.rules.pour_quat_threshold)
            }
            Predicate::True => true,
            Predicate::False => false,
            Predicate::In(o, r) => self.inside(o, r),
            other => self.atom(&other.words()),
        }
    }

    fn peek_inner(&self, p: &Predicate) -> bool {
        match p {
            Predicate::Pick(_) | Predicate::Pour(..) => {
                let mut copy = self.monitors.clone();
                self.eval(&mut copy, p)
            }
            other => self.eval(&mut Monitors::new(&self.rules), other),
        }
    }

    fn held(&self) -> Option<String> {
        let (sim, g) = (self.sim()?, self.gripper.as_ref()?);
        if g.opening(sim) <= 0.003 {
            return None;
        }
        self.task
            .info
            .objects
            .iter()
            .find(|o| {
                self.scene()
                    .object(o)
                    .is_some_and(|info| g.touches(sim, &collision_geoms(sim, info)))
            })
            .cloned()
    }

    fn hidden(&self, obj: &str) -> bool {
        self.task.info.regions.iter().any(|(r, info)| {
            info.enclosed_by.as_ref().is_some_and(|part| {
                !self.atom(&["open".into(), part.clone()]) && self.inside(obj, r)
            })
        })
    }

    /// The symbolic state read from the simulator.
    fn read_state(&self) -> WorldState {
        let info = &self.task.info;
        let held = self.held();
        let start = self.task.start_state();
        let mut objects = BTreeMap::new();
        for o in &info.objects {
            if self.body_pose(o).is_none() {
                continue;
            }
            let loc = if held.as_deref() == Some(o.as_str()) {
                Loc::Held
            } else if let Some(r) = info
                .regions
                .iter()
                .filter(|(_, ri)| !ri.on_workspace)
                .chain(info.regions.iter().filter(|(_, ri)| ri.on_workspace))
                .map(|(r, _)| r)
                .filter(|r| !self.is_table(r))
                .find(|r| self.inside(o, r))
            {
                Loc::Region(r.clone())
            } else if let Some(u) = info
                .objects
                .iter()
                .filter(|u| *u != o)
                .find(|u| self.atom(&["on".into(), o.clone(), (*u).clone()]))
            {
                Loc::On(u.clone())
            } else {
                match start.objects.get(o) {
                    Some(Loc::Region(r)) if info.regions.get(r).is_some_and(|x| x.on_workspace) => {
                        Loc::Region(r.clone())
                    }
                    _ => match &info.table_region {
                        Some(t) => Loc::Region(t.clone()),
                        None => continue,
                    },
                }
            };
            objects.insert(o.clone(), loc);
        }
        let open = info
            .parts
            .keys()
            .map(|p| (p.clone(), self.atom(&["open".into(), p.clone()])))
            .collect();
        let switches = info
            .switches
            .iter()
            .map(|s| (s.clone(), self.atom(&["turnon".into(), s.clone()])))
            .collect();
        WorldState {
            objects,
            open,
            switches,
            lifted: held.is_some(),
            held,
            poured: self.poured.clone(),
        }
    }

    fn render(&mut self) -> Option<(usize, usize, Vec<u8>)> {
        if self.renderer.is_none() {
            let model = &self.env.task().model;
            let cam = model.id(ObjKind::Camera, "agentview")?;
            let r = Renderer::new(
                model,
                self.opts.image_size,
                self.opts.image_size,
                RenderSettings::fast(),
                false,
            )
            .ok()?;
            self.renderer = Some((cam, r));
        }
        let markers = {
            let sim = self.env.sim()?;
            cerebra_env::visual_markers(self.env.task(), sim)
        };
        let (cam, r) = self.renderer.as_mut()?;
        let sim = self.env.sim_mut()?;
        r.render_with_markers(sim, *cam, &markers).ok()?;
        Some((r.width(), r.height(), r.rgb().to_vec()))
    }

    fn settle_steps(&mut self) -> Result<(), BackendError> {
        for _ in 0..SETTLE_STEPS {
            let r = self
                .env
                .step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
                .map_err(|e| err(format!("task '{}': settling: {e}", self.task.spec.id)))?;
            self.obs = r.obs;
        }
        Ok(())
    }

    fn reset_to(&mut self, seed: u32, flat: Option<&[f64]>) -> Result<(), BackendError> {
        let id = &self.task.spec.id;
        self.obs = self
            .env
            .reset(seed, flat)
            .map_err(|e| err(format!("task '{id}': reset with seed {seed}: {e}")))?;
        if flat.is_none() && !self.task.spec.memory.hidden_objects.is_empty() {
            let seats = hidden_seats(self.task, self.env.task());
            if let Some(sim) = self.env.sim_mut() {
                seat_hidden(sim, &seats);
            }
        }
        if self.gripper.is_none() {
            self.gripper = self.env.sim().and_then(Gripper::resolve);
        }
        if self.table.is_none() {
            self.table = self.env.sim().and_then(|s| {
                Some((
                    s.model().id(ObjKind::Site, "table_top")?,
                    s.model().id(ObjKind::Geom, "table_collision")?,
                ))
            });
        }
        Ok(())
    }

    fn unstable(&self) -> bool {
        self.sim().is_none_or(cerebra_sim::Sim::unstable)
    }

    /// One control step of `action`; a simulator error or instability breaks the episode.
    fn step(&mut self, action: [f64; 7]) -> Result<(), String> {
        if let Some(seg) = self.trace.as_mut().and_then(|t| t.last_mut()) {
            seg.2.push(action);
        }
        if self.frames.is_some() {
            let flat = self
                .env
                .flat_state()
                .map_err(|e| format!("reading the state: {e}"))?;
            if let Some(f) = self.frames.as_mut() {
                f.push((flat, action));
            }
        }
        if !self.policy.wants_images() {
            self.env.skip_images_once();
        }
        match self.env.step(action) {
            Ok(r) => self.obs = r.obs,
            Err(e) => return Err(format!("simulator error: {e}")),
        }
        if self.unstable() {
            return Err(
                "simulator: the state became unstable (MuJoCo flagged bad qpos, qvel or qacc)"
                    .into(),
            );
        }
        Ok(())
    }

    fn record_step(&mut self, action: &[f64; 7], subgoal: &str) {
        let Some(mut rollout) = self.rollout.take() else {
            return;
        };
        let vals: Vec<bool> = rollout
            .tracked()
            .iter()
            .map(|p| self.peek_inner(p))
            .collect();
        let v = &self.obs.vectors;
        let get = |k: &str| v.get(k).cloned().unwrap_or_default();
        rollout.step(
            self.ticks,
            subgoal,
            action,
            &get("robot0_eef_pos"),
            &get("robot0_eef_quat"),
            &get("robot0_gripper_qpos"),
            &vals,
        );
        if rollout.wants_frame(self.ticks)
            && let Some(f) = self.render()
        {
            rollout.frame(f, subgoal);
        }
        self.rollout = Some(rollout);
    }

    fn note(&mut self, event: &str, detail: &str) {
        if let Some(r) = self.rollout.as_mut() {
            r.event(self.ticks, event, detail);
        }
    }
}

impl Facts for PhysicalBackend<'_> {
    fn holds(&mut self, p: &Predicate) -> bool {
        let mut m = std::mem::take(&mut self.monitors);
        let v = self.eval(&mut m, p);
        self.monitors = m;
        if v && let Predicate::Pour(a, b) = p {
            self.poured.insert((a.clone(), b.clone()));
        }
        v
    }
}

impl World for PhysicalBackend<'_> {
    fn peek(&mut self, p: &Predicate) -> bool {
        self.peek_inner(p)
    }

    fn visible(&mut self, object: &str) -> bool {
        self.body_pose(object).is_some() && !self.hidden(object)
    }

    fn view(&mut self) -> View {
        View::of(&self.task.info, &self.read_state())
    }

    fn image(&mut self) -> Option<Vec<u8>> {
        let (w, h, rgb) = self.render()?;
        crate::rollout::png(w, h, &rgb).ok()
    }

    fn change(&mut self, change: &SceneChange) -> Result<bool, BackendError> {
        match change {
            SceneChange::Event(SceneEvent::Displace { .. }) => Err(err(
                "a seeded displacement must come as a move of a chosen object".into(),
            )),
            SceneChange::Event(ev) => Err(err(format!(
                "task '{}': the scene event {ev:?} is not supported in physics",
                self.task.spec.id
            ))),
            SceneChange::Move {
                object, direction, ..
            } => {
                if !self.task.info.is_object(object) {
                    return Err(err(format!(
                        "cannot move '{object}': not an object of the scene"
                    )));
                }
                let Some(adr) = self.sim().and_then(|s| {
                    let j = s.model().id(ObjKind::Joint, &format!("{object}_joint0"))?;
                    (s.model().jnt_type(j) == Some(0))
                        .then(|| s.model().jnt_qposadr(j))
                        .flatten()
                }) else {
                    return Ok(false);
                };
                let Some(&base) = self.base_y.get(object) else {
                    return Ok(false);
                };
                let mut flat = self
                    .env
                    .flat_state()
                    .map_err(|e| err(format!("moving '{object}': {e}")))?;
                let y = base + MOVE_DY * f64::from(*direction);
                flat[1 + adr + 1] = y;
                self.obs = self
                    .env
                    .set_flat_state(&flat)
                    .map_err(|e| err(format!("moving '{object}': {e}")))?;
                self.trace_state();
                self.note("move", &format!("{object} y={y:.3}"));
                Ok(true)
            }
        }
    }
}

impl Backend for PhysicalBackend<'_> {
    type State = PhysicalState;

    fn name(&self) -> &'static str {
        "physical"
    }

    fn start(&mut self, seed: u64) -> Result<(), BackendError> {
        self.policy.begin_episode();
        self.monitors.reset();
        self.poured.clear();
        self.broken = None;
        self.ticks = 0;
        if self.opts.start_at_anchor {
            let a = self.anchor(0)?;
            self.reset_to(a.seed, Some(&a.flat))?;
            self.monitors.skip_pick_quat_once = true;
        } else {
            self.reset_to(seed32(seed), None)?;
            self.settle_steps()?;
        }
        self.capture_base_y();
        self.trace_state();
        self.note("start", &format!("seed {seed}"));
        Ok(())
    }

    fn snapshot(&mut self) -> Result<PhysicalState, BackendError> {
        Ok(PhysicalState {
            seed: self.env.reset_seed().unwrap_or(ANCHOR_SEED),
            flat: self
                .env
                .flat_state()
                .map_err(|e| err(format!("snapshot: {e}")))?,
        })
    }

    fn restore(&mut self, state: &PhysicalState) -> Result<(), BackendError> {
        if self.env.reset_seed() == Some(state.seed) {
            self.obs = self.env.set_flat_state(&state.flat).map_err(|e| {
                err(format!(
                    "task '{}': loading a state: {e}",
                    self.task.spec.id
                ))
            })?;
        } else {
            self.reset_to(state.seed, Some(&state.flat))?;
        }
        self.broken = None;
        // RC sets `skip_pick_quat_once` after every teleport.
        self.monitors.skip_pick_quat_once = true;
        self.trace_state();
        self.note("restore", "");
        Ok(())
    }

    fn anchor(&mut self, step: usize) -> Result<PhysicalState, BackendError> {
        match self.anchors.states.get(step) {
            Some(flat) => Ok(PhysicalState {
                seed: self.anchors.seed,
                flat: flat.clone(),
            }),
            None => Err(BackendError {
                system1: self.anchors.stopped_by_system1,
                ..err(format!(
                    "task '{}' has no anchor state for step {} ({} from {}): {}",
                    self.task.spec.id,
                    step + 1,
                    self.anchors.states.len(),
                    self.anchors.source,
                    self.anchors
                        .stopped
                        .clone()
                        .unwrap_or_else(|| "the task has fewer steps".into())
                ))
            }),
        }
    }

    fn disturbance_delay(&self) -> usize {
        10
    }

    fn execute(
        &mut self,
        subgoal: &Subgoal,
        budget: usize,
        on_tick: &mut dyn FnMut(&mut dyn World, Tick) -> Flow,
    ) -> Outcome {
        let label = subgoal
            .skill
            .as_ref()
            .map_or_else(|| subgoal.instruction.clone(), ToString::to_string);
        let mut ticks = 0;
        let mut verdict: Option<Result<(), String>> = None;
        let mut queue: VecDeque<[f64; 7]> = VecDeque::new();
        if let Some(b) = &self.broken {
            verdict = Some(Err(b.clone()));
        } else if let Err(e) = self.policy.reset(&StepCommand {
            instruction: subgoal.instruction.clone(),
            skill: subgoal.skill.clone(),
        }) {
            verdict = Some(Err(format!("policy: {e}")));
        }
        while ticks < budget {
            if queue.is_empty() {
                if verdict.is_some() {
                    break;
                }
                let Some(sim) = self.env.sim() else {
                    verdict = Some(Err("the scene was not started".into()));
                    break;
                };
                let out = match self.policy.act(&PolicyInput {
                    obs: &self.obs,
                    task: self.env.task(),
                    sim,
                }) {
                    Ok(o) => o,
                    Err(e) => {
                        verdict = Some(Err(format!("policy: {e}")));
                        break;
                    }
                };
                queue.extend(out.actions);
                match out.status {
                    PolicyStatus::Acting if queue.is_empty() => {
                        verdict = Some(Err("policy: no action while acting".into()));
                    }
                    PolicyStatus::Acting => {}
                    PolicyStatus::Done => verdict = Some(Ok(())),
                    PolicyStatus::Failed(r) => {
                        // A policy server that went away freezes the episode (like a simulator
                        // error): the budget is spent at once instead of asking again per tick.
                        if self.policy.fault().is_some() {
                            self.broken = Some(r.clone());
                        }
                        verdict = Some(Err(r));
                    }
                }
                continue;
            }
            let Some(a) = queue.pop_front() else { break };
            if let Err(e) = self.step(a) {
                self.note("broken", &e);
                self.broken = Some(e.clone());
                verdict = Some(Err(e));
                break;
            }
            self.ticks += 1;
            ticks += 1;
            self.record_step(&a, &label);
            let flow = on_tick(
                self,
                Tick {
                    index: ticks - 1,
                    settle: false,
                },
            );
            if self.rules.clear_skip_every_check {
                self.monitors.skip_pick_quat_once = false;
            }
            if flow == Flow::Stop {
                break;
            }
        }
        if self.broken.is_some() {
            // A frozen episode spends the rest of the budget at once (each tick still one monitor
            // check), so it ends instead of asking the planner again at every tick.
            while ticks < budget {
                ticks += 1;
                self.ticks += 1;
                on_tick(
                    self,
                    Tick {
                        index: ticks - 1,
                        settle: false,
                    },
                );
            }
        } else if ticks == 0 && budget > 0 {
            // Every subgoal costs at least one tick (one monitor check on the unchanged state), so
            // a loop of subgoals that finish at once still runs out of time.
            ticks = 1;
            self.ticks += 1;
            on_tick(
                self,
                Tick {
                    index: 0,
                    settle: false,
                },
            );
        }
        let failure = match verdict {
            Some(Ok(())) => None,
            Some(Err(reason)) => Some(Failure {
                kind: FailureKind::System1,
                reason,
            }),
            None => Some(Failure {
                kind: FailureKind::System1,
                reason: format!("not finished within {budget} control steps"),
            }),
        };
        Outcome { ticks, failure }
    }
}

/// Records anchor states by running the GT plan with `policy` from the seed-0 reset: the state at
/// the start of every step, up to the first step System 1 does not complete within
/// [`RECORD_BUDGET`] control steps (or whose goals, other than `pick`/`pour`, do not then hold).
pub fn record_anchors(
    task: &Task,
    scene: cerebra_env::CompiledTask,
    policy: Box<dyn Policy>,
) -> PhysicalAnchors {
    gt_run(task, scene, policy, RECORD_BUDGET, false).0
}

/// The GT plan of a task executed to its end by System 1 from the seed-0 reset: verification by
/// execution for generated tasks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GtVerification {
    /// Steps completed with their goals holding.
    pub steps_done: usize,
    /// Steps of the plan.
    pub steps: usize,
    /// Control steps each completed step took.
    pub ticks: Vec<usize>,
    /// Why it stopped early (`None` when every step's goals were reached).
    pub failure: Option<String>,
}

impl GtVerification {
    /// Whether every step reached its goals.
    pub fn passed(&self) -> bool {
        self.failure.is_none() && self.steps_done == self.steps
    }
}

/// Runs the whole GT plan of `task` with `policy`, every step within `budget` control steps, with
/// the released goal monitor checked at every control step: each step must end with every one of
/// its transitions credited ([`StepJudge::credited`]).
pub fn verify_gt(
    task: &Task,
    scene: cerebra_env::CompiledTask,
    policy: Box<dyn Policy>,
    budget: usize,
) -> GtVerification {
    let (a, ticks) = gt_run(task, scene, policy, budget, true);
    GtVerification {
        steps_done: ticks.len(),
        steps: task.spec.steps.len(),
        ticks,
        failure: a.stopped,
    }
}

/// The scripted GT run behind [`record_anchors`] (which stops before executing the last step) and
/// [`verify_gt`] (which executes every step): anchors and the control steps per completed step.
fn gt_run(
    task: &Task,
    scene: cerebra_env::CompiledTask,
    policy: Box<dyn Policy>,
    budget: usize,
    all: bool,
) -> (PhysicalAnchors, Vec<usize>) {
    let empty = Arc::new(PhysicalAnchors {
        seed: ANCHOR_SEED,
        states: Vec::new(),
        source: String::new(),
        stopped: None,
        stopped_by_system1: false,
    });
    let mut b = PhysicalBackend::new(task, scene, empty, policy, PhysicalOptions::default());
    let mut out = PhysicalAnchors {
        seed: ANCHOR_SEED,
        states: Vec::new(),
        source: "the scripted GT run".into(),
        stopped: None,
        stopped_by_system1: false,
    };
    let mut ticks = Vec::new();
    if let Err(e) = b
        .reset_to(ANCHOR_SEED, None)
        .and_then(|()| b.settle_steps())
    {
        out.stopped = Some(e.message);
        return (out, ticks);
    }
    // A hidden object must be out of sight, inside its container, when the task begins.
    if all {
        for (o, r) in hidden_seats(task, b.env.task()) {
            let inside = b
                .sim()
                .and_then(|sim| cerebra_skills::geometry::strictly_in_region(sim, &o, &r));
            if inside != Some(true) {
                out.stopped = Some(format!(
                    "the hidden {} is not in {r} at the start (it comes to rest elsewhere, in view)",
                    o.name
                ));
                return (out, ticks);
            }
        }
    }
    // Verification needs every transition credited; anchors need only System 1 to have done the
    // step (whether the evaluation credits it is the evaluation's business).
    let mut judge = if all {
        StepJudge::credited(task)
    } else {
        StepJudge::reached(task)
    };
    for s in 0..task.spec.steps.len() {
        match b.snapshot() {
            Ok(st) => out.states.push(st.flat),
            Err(e) => {
                out.stopped = Some(e.message);
                return (out, ticks);
            }
        }
        if !all && s + 1 == task.spec.steps.len() {
            break;
        }
        let (n, why) = b.run_gt_step(s, budget, &mut judge);
        if let Some(why) = why {
            out.stopped = Some(format!(
                "the scripted GT run failed step {} ({}): {why}",
                s + 1,
                task.spec.steps[s].skill
            ));
            out.stopped_by_system1 = true;
            return (out, ticks);
        }
        ticks.push(n);
    }
    (out, ticks)
}

/// How a GT run judges a step: the goal monitor as the evaluation runs it (the released table
/// rule), and whether every transition must be credited by it.
#[derive(Debug, Clone)]
pub struct StepJudge {
    monitor: Monitor,
    table: Option<String>,
    credited: bool,
}

impl StepJudge {
    /// A step passes when the monitor credited every transition of it during the step, `pick`
    /// and `pour` included (verification: a run that passes is one the evaluation credits in full).
    pub fn credited(task: &Task) -> StepJudge {
        StepJudge {
            monitor: Monitor::new(task.goal_entries()),
            table: TableRule::Released.region(task),
            credited: true,
        }
    }

    /// A step passes when System 1 finished it and its state goals hold afterwards; `pick` and
    /// `pour`, events the released monitor may not credit in every scene, are not required
    /// (anchors, demonstrations).
    pub fn reached(task: &Task) -> StepJudge {
        StepJudge {
            credited: false,
            ..StepJudge::credited(task)
        }
    }

    /// The transitions of `step` not yet credited.
    fn missing(&self, step: usize) -> Vec<String> {
        let done: Vec<&GoalItem> = self.monitor.completed_items().collect();
        self.monitor
            .entries()
            .iter()
            .flat_map(|e| &e.items)
            .filter(|it| it.step == step && !done.iter().any(|d| std::ptr::eq(*d, *it)))
            .map(|it| it.pred.to_string())
            .collect()
    }
}

impl PhysicalBackend<'_> {
    /// Executes step `s` of the task's GT plan with System 1 within `budget` control steps,
    /// checking `judge`'s monitor once per control step as the evaluation does (only where it
    /// judges: [`StepJudge::credited`]). Returns the control steps taken and, unless the step
    /// passed as `judge` asks, why not.
    pub fn run_gt_step(
        &mut self,
        s: usize,
        budget: usize,
        judge: &mut StepJudge,
    ) -> (usize, Option<String>) {
        let step = &self.task.spec.steps[s];
        let sub = Subgoal {
            skill: Some(step.skill.clone()),
            instruction: step.instruction.clone(),
        };
        let table = judge.table.clone();
        let credited = judge.credited;
        let o = self.execute(&sub, budget, &mut |w, _| {
            if credited {
                judge.monitor.check_facts(table.as_deref(), w);
            }
            Flow::Continue
        });
        if let Some(f) = o.failure {
            return (o.ticks, Some(f.reason));
        }
        let why = if judge.credited {
            let missing = judge.missing(s);
            (!missing.is_empty())
                .then(|| format!("transitions not credited: {}", missing.join(", ")))
        } else {
            let missing: Vec<String> = step
                .goals
                .iter()
                .filter(|g| !matches!(g.pred, Predicate::Pick(_) | Predicate::Pour(..)))
                .filter(|g| !self.peek_inner(&g.pred))
                .map(|g| g.pred.to_string())
                .collect();
            (!missing.is_empty()).then(|| format!("goals not reached: {}", missing.join(", ")))
        };
        (o.ticks, why)
    }
}

/// The key of a task's cached anchors: its content digest, the harness version, a digest of
/// System 1's sources taken at build time (skills, policies, control, env, scene, sim; see
/// `build.rs`) and the System 1 settings.
pub fn anchor_key(task: &Task) -> String {
    let digest = crate::run::TaskRef::of(task).digest;
    cerebra_planners::llm::fnv128_hex(
        format!(
            "{digest}/{}/{ANCHOR_FORMAT}/{}/{:?}",
            env!("CARGO_PKG_VERSION"),
            env!("CEREBRA_SYSTEM1_DIGEST"),
            Settings::default()
        )
        .as_bytes(),
    )
}

/// The anchor states of `task`: the demonstration's when it has them, else the cached GT-run
/// states under `home/anchors/physical/`, recorded (and cached) when missing.
///
/// # Errors
/// [`BackendError`] when the scene cannot be composed.
pub fn anchors_for(task: &Task, home: &Path) -> Result<PhysicalAnchors, BackendError> {
    if let Some(a) = task.anchor_states() {
        return Ok(PhysicalAnchors {
            seed: ANCHOR_SEED,
            states: a.states.as_ref().clone(),
            source: "demo.hdf5".into(),
            stopped: None,
            stopped_by_system1: false,
        });
    }
    let dir = home.join("anchors").join("physical");
    let path = dir.join(format!(
        "{}-{}-{}.json",
        task.spec.task_type.dir_name(),
        task.spec.id,
        &anchor_key(task)[..16]
    ));
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Ok(a) = serde_json::from_str::<PhysicalAnchors>(&text)
    {
        return Ok(a);
    }
    let scene = compose(task, home)?;
    let a = record_anchors(task, scene, PhysicalBackend::scripted(task));
    // The cache is an optimisation: a write failure only costs a later re-recording.
    if std::fs::create_dir_all(&dir).is_ok()
        && let Ok(json) = serde_json::to_string(&a)
    {
        let tmp = path.with_extension("tmp");
        if std::fs::write(&tmp, json).is_ok() {
            let _ = std::fs::rename(&tmp, &path);
        }
    }
    Ok(a)
}
