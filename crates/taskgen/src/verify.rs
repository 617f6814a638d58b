//! The verification loops: rule checks on the compiled task, the symbolic loop (every step's
//! preconditions hold where it runs and its goals hold after it; the BDDL goal holds at the end),
//! and verification by execution (the GT plan under the scripted System 1 in physics reaches every
//! step's goals).

use std::path::Path;

use cerebra_bench::backend::{GtVerification, PhysicalBackend, compose, verify_gt};
use cerebra_bench::starter::{Draft, compile};
use cerebra_world::Task;

/// Where a candidate was rejected, in pipeline order. The LLM stages come first; the embedded
/// generator starts at [`Stage::Compile`].
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Stage 1 of the LLM cascade: task and steps generation.
    TaskSteps,
    /// Stage 2: task and steps verification.
    StepsVerification,
    /// Stage 3: primitive actions.
    PrimitiveActions,
    /// Stage 4: affordances.
    Affordances,
    /// Stage 5: format verification.
    FormatVerification,
    /// Rule-based compilation into BDDL, steps and goals (and the BDDL vocabulary check).
    Compile,
    /// The symbolic verification loop.
    Symbolic,
    /// The same task (type, plan and scene) as one already accepted.
    Duplicate,
    /// Verification by execution in physics.
    Physical,
}

impl Stage {
    /// The snake-case name used in logs.
    pub fn name(self) -> &'static str {
        match self {
            Stage::TaskSteps => "task_steps",
            Stage::StepsVerification => "steps_verification",
            Stage::PrimitiveActions => "primitive_actions",
            Stage::Affordances => "affordances",
            Stage::FormatVerification => "format_verification",
            Stage::Compile => "compile",
            Stage::Symbolic => "symbolic",
            Stage::Duplicate => "duplicate",
            Stage::Physical => "physical",
        }
    }
}

/// A rejection: the stage and the reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rejection {
    /// Where.
    pub stage: Stage,
    /// Why.
    pub reason: String,
}

impl Rejection {
    /// A rejection at `stage`.
    pub fn new(stage: Stage, reason: impl Into<String>) -> Self {
        Rejection {
            stage,
            reason: reason.into(),
        }
    }
}

/// Compiles a draft and checks it by rule: at least two steps, a non-empty goal and instruction,
/// every skill's arguments declared, and (given the asset catalog) LIBERO's BDDL rules.
///
/// # Errors
/// A [`Stage::Compile`] rejection naming the problem.
pub fn compile_checked(
    draft: &Draft,
    vocabulary: Option<&dyn cerebra_bddl::Vocabulary>,
) -> Result<Task, Rejection> {
    let bad = |m: String| Rejection::new(Stage::Compile, m);
    if draft.steps.len() < 2 {
        return Err(bad(format!(
            "{} step(s); a task has at least 2",
            draft.steps.len()
        )));
    }
    if draft.goal.is_empty() {
        return Err(bad("empty goal".into()));
    }
    if draft.instruction.trim().is_empty() {
        return Err(bad("empty instruction".into()));
    }
    let mut task = compile(draft).map_err(|e| bad(e.to_string()))?;
    // A scene of one of RoboCerebra's classes is named as RoboCerebraBench names its BDDL files,
    // so it is built with the fork's versions of the classes (cameras, table zones, offsets), as
    // its exported case folder is.
    let problem = draft.scene.problem.to_lowercase();
    if cerebra_scene::ProblemClass::from_problem(&problem)
        .is_ok_and(cerebra_scene::ProblemClass::has_robocerebra_version)
    {
        let prefix = cerebra_world::case_folder::scene_prefix(&problem);
        task.spec.scene = format!("{prefix}{}.bddl", draft.id);
    }
    if let Some(e) = task.check_bddl(vocabulary).into_iter().next() {
        return Err(bad(e.to_string()));
    }
    Ok(task)
}

/// What makes two tasks the same for a suite: the type, the plan's skills and the scene with its
/// goal (the BDDL less its language line), whatever their ids and wording.
pub fn content_key(task: &Task) -> String {
    let skills: Vec<String> = task
        .spec
        .steps
        .iter()
        .map(|s| s.skill.to_string())
        .collect();
    format!(
        "{}|{}|{}",
        task.spec.task_type.dir_name(),
        skills.join(";"),
        task.bddl_without_language()
    )
}

/// The symbolic verification loop: [`Task::check`] (names, anchors, the canonical plan reaching
/// every step's goals from the state the previous step left), then the BDDL goal in the state after
/// the last step, and every hidden object really out of sight at the start.
///
/// # Errors
/// A [`Stage::Symbolic`] rejection naming the first failure.
pub fn verify_symbolic(task: &Task) -> Result<(), Rejection> {
    let bad = |m: String| Rejection::new(Stage::Symbolic, m);
    if let Some(e) = task.check().into_iter().next() {
        return Err(bad(e.message));
    }
    // The anchors are the state before every step and, last, the state after the plan.
    let states = task.anchors().map_err(bad)?;
    let Some(end) = states.last() else {
        return Err(bad("no steps".into()));
    };
    for p in task.final_goal() {
        if !end.eval(&task.info, &p) {
            return Err(bad(format!(
                "the task's goal {p} does not hold after the last step"
            )));
        }
    }
    let start = task.start_state();
    for h in &task.spec.memory.hidden_objects {
        if start.visible(&task.info, h) {
            return Err(bad(format!("hidden object '{h}' is in sight at the start")));
        }
    }
    Ok(())
}

/// Verification by execution: the GT plan under the scripted System 1 from the seed-0 reset, every
/// step within `budget` control steps and its goals holding after it.
///
/// # Errors
/// A [`Stage::Physical`] rejection with the step that failed and why, or why the scene did not load.
pub fn verify_physical(
    task: &Task,
    home: &Path,
    budget: usize,
) -> Result<GtVerification, Rejection> {
    let scene = compose(task, home).map_err(|e| Rejection::new(Stage::Physical, e.message))?;
    let v = verify_gt(task, scene, PhysicalBackend::scripted(task), budget);
    match &v.failure {
        Some(f) => Err(Rejection::new(Stage::Physical, f.clone())),
        None if v.passed() => Ok(v),
        None => Err(Rejection::new(
            Stage::Physical,
            format!("{} of {} steps done", v.steps_done, v.steps),
        )),
    }
}
