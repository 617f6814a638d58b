//! Errors of the world crate: one type per domain.

use std::path::PathBuf;

/// A BDDL scene could not be read or does not make a consistent symbolic state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The BDDL text does not parse (reported by `cerebra-bddl`).
    #[error("line {line}, column {col}: {message}{}", hint.as_ref().map(|h| format!(" (hint: {h})")).unwrap_or_default())]
    Syntax {
        /// 1-based line.
        line: u32,
        /// 1-based column.
        col: u32,
        /// What is wrong.
        message: String,
        /// How to fix it, when the parser knows.
        hint: Option<String>,
    },
    /// An `:init` atom is not understood or names something undeclared.
    #[error("line {line}: {message}")]
    Init {
        /// 1-based line.
        line: u32,
        /// What is wrong.
        message: String,
    },
    /// A movable object has no placement in `:init`.
    #[error("object '{0}' has no placement in (:init)")]
    Unplaced(String),
}

/// A predicate could not be built from words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("bad predicate {words:?}: {reason}")]
pub struct PredicateError {
    /// The words given.
    pub words: Vec<String>,
    /// Why they do not form a predicate.
    pub reason: String,
}

/// A skill call string could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("bad skill call '{text}': {reason}")]
pub struct SkillParseError {
    /// The text given.
    pub text: String,
    /// Why it is not a skill call.
    pub reason: String,
}

/// A skill's preconditions do not hold, so the symbolic executor refuses it (the state is unchanged).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SkillError {
    /// The name is not an object, fixture, region or part of this scene.
    #[error("unknown name '{0}'")]
    Unknown(String),
    /// The object is a fixture or region and cannot be moved.
    #[error("'{0}' is not a movable object")]
    NotMovable(String),
    /// The object is hidden (inside a closed container) or not in the scene view.
    #[error("'{0}' is not visible")]
    NotVisible(String),
    /// The gripper already holds an object.
    #[error("the gripper already holds '{0}'")]
    HandFull(String),
    /// The skill needs the given object in the gripper.
    #[error("the gripper does not hold '{0}'")]
    NotHeld(String),
    /// Something stands on the object.
    #[error("'{0}' has '{1}' on top of it")]
    NotClear(String, String),
    /// The region is inside a closed container.
    #[error("'{0}' is inside a closed container")]
    Inaccessible(String),
    /// The argument is not a place an object can go.
    #[error("'{0}' is not a place to put things")]
    NotAPlace(String),
    /// The part is already in the requested state.
    #[error("'{0}' is already {1}")]
    AlreadyThere(String, &'static str),
    /// The name has no openable part, or several (name the drawer).
    #[error("'{0}' cannot be opened or closed by that name")]
    NotOpenable(String),
    /// The name has no switch.
    #[error("'{0}' has no switch")]
    NotSwitchable(String),
    /// The held object cannot pour.
    #[error("'{0}' cannot pour")]
    CannotPour(String),
    /// Push and pull slide objects between regions of the same workspace.
    #[error("'{0}' is not on the workspace surface")]
    NotOnWorkspace(String),
    /// An object cannot be put on or in itself.
    #[error("'{0}' cannot go onto itself")]
    SelfTarget(String),
}

/// A task spec or case folder is broken. Each problem names the file and, where known, the line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct TaskError {
    /// The file at fault.
    pub path: PathBuf,
    /// 1-based line, when known.
    pub line: Option<u32>,
    /// What is wrong.
    pub message: String,
}

impl TaskError {
    /// A problem in `path` without a line.
    pub fn new(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        TaskError {
            path: path.into(),
            line: None,
            message: message.into(),
        }
    }

    /// A problem at `line` of `path`.
    pub fn at(path: impl Into<PathBuf>, line: u32, message: impl Into<String>) -> Self {
        TaskError {
            path: path.into(),
            line: Some(line),
            message: message.into(),
        }
    }
}

/// A step's text could not be grounded into a skill of the scene (the "cannot ground" failure).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot ground '{text}': {reason}")]
pub struct GroundError {
    /// The step text given.
    pub text: String,
    /// What could not be resolved.
    pub reason: GroundReason,
}

/// Why a step's text could not be grounded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GroundReason {
    /// No action verb was recognised.
    #[error(
        "no action recognised (expected pick, place, put, stack, open, close, turn on/off, pour, push, pull or lift)"
    )]
    NoAction,
    /// The text holds more than one step.
    #[error("it holds more than one step ('{0}' starts another); ground one step at a time")]
    SeveralSteps(String),
    /// A required phrase is missing (the object, or where it goes).
    #[error("no {0} given")]
    Missing(&'static str),
    /// A phrase names nothing of that kind in the scene.
    #[error("'{phrase}' names no {role} in the scene")]
    Unknown {
        /// The phrase, as written.
        phrase: String,
        /// What it should have named (`movable object`, `door or drawer`, ...).
        role: &'static str,
    },
    /// A phrase fits several scene names equally well.
    #[error("'{phrase}' is ambiguous: it could be {}", candidates.join(", "))]
    Ambiguous {
        /// The phrase, as written.
        phrase: String,
        /// The scene names it fits.
        candidates: Vec<String>,
    },
    /// The canonical call syntax is malformed.
    #[error("{0}")]
    Call(String),
}
