//! Predicates: the key state transitions of a task, with LIBERO/RoboCerebra names and meanings.
//!
//! | word | arity | symbolic meaning (physical counterpart) |
//! |---|---|---|
//! | `on a b` | 2 | `a` stands directly on movable `b`, or in region `b` (LIBERO `check_ontop`) |
//! | `in a b` | 2 | `a`, or what it stands on, is in region `b`; on/inside object `b` (point-in-box) |
//! | `open x` / `close x` | 1 | part `x` is open/closed; for an instance, any part open / all closed |
//! | `turnon x` / `turnoff x` | 1 | the switch of `x` is on/off (stove button ≥ 0.5 rad) |
//! | `pick a` | 1 | `a` is in the gripper (RC: it left every tracked region) |
//! | `pour a b` | 2 | `a` has been poured onto/into `b` (RC: close and tilted) |
//! | `up a` | 1 | `a` is held and lifted (LIBERO: z ≥ 1.0) |
//! | `true` / `false` | 0 | constants |
//!
//! A target equal to the whole-table region (`<workspace>_table_region`) matches any region on that
//! workspace, the symbolic form of a point-in-box test against the full table zone.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::PredicateError;

/// A ground predicate.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "Vec<String>", into = "Vec<String>")]
pub enum Predicate {
    /// `on a b`.
    On(String, String),
    /// `in a b`.
    In(String, String),
    /// `open x`.
    Open(String),
    /// `close x`.
    Close(String),
    /// `turnon x`.
    TurnOn(String),
    /// `turnoff x`.
    TurnOff(String),
    /// `pick a`.
    Pick(String),
    /// `pour a b`.
    Pour(String, String),
    /// `up a`.
    Up(String),
    /// `true`.
    True,
    /// `false`.
    False,
}

impl Predicate {
    /// Builds a predicate from lower- or mixed-case words, e.g. `["In", "a", "b"]`.
    ///
    /// # Errors
    /// [`PredicateError`] for an unknown verb or a wrong number of arguments.
    pub fn from_words<S: AsRef<str>>(words: &[S]) -> Result<Predicate, PredicateError> {
        let w: Vec<String> = words.iter().map(|s| s.as_ref().to_lowercase()).collect();
        let bad = |reason: &str| PredicateError {
            words: w.clone(),
            reason: reason.to_string(),
        };
        let verb = w.first().ok_or_else(|| bad("empty"))?;
        let n = w.len() - 1;
        let want = match verb.as_str() {
            "on" | "in" | "pour" => 2,
            "open" | "close" | "turnon" | "turnoff" | "pick" | "up" => 1,
            "true" | "false" => 0,
            _ => return Err(bad("unknown verb")),
        };
        if n != want {
            return Err(bad(&format!("'{verb}' takes {want} argument(s), got {n}")));
        }
        let a = || w[1].clone();
        let b = || w[2].clone();
        Ok(match verb.as_str() {
            "on" => Predicate::On(a(), b()),
            "in" => Predicate::In(a(), b()),
            "pour" => Predicate::Pour(a(), b()),
            "open" => Predicate::Open(a()),
            "close" => Predicate::Close(a()),
            "turnon" => Predicate::TurnOn(a()),
            "turnoff" => Predicate::TurnOff(a()),
            "pick" => Predicate::Pick(a()),
            "up" => Predicate::Up(a()),
            "true" => Predicate::True,
            _ => Predicate::False,
        })
    }

    /// The words, lower-case: `["in", "a", "b"]`.
    pub fn words(&self) -> Vec<String> {
        let (verb, args): (&str, Vec<&String>) = match self {
            Predicate::On(a, b) => ("on", vec![a, b]),
            Predicate::In(a, b) => ("in", vec![a, b]),
            Predicate::Pour(a, b) => ("pour", vec![a, b]),
            Predicate::Open(a) => ("open", vec![a]),
            Predicate::Close(a) => ("close", vec![a]),
            Predicate::TurnOn(a) => ("turnon", vec![a]),
            Predicate::TurnOff(a) => ("turnoff", vec![a]),
            Predicate::Pick(a) => ("pick", vec![a]),
            Predicate::Up(a) => ("up", vec![a]),
            Predicate::True => ("true", vec![]),
            Predicate::False => ("false", vec![]),
        };
        std::iter::once(verb.to_string())
            .chain(args.into_iter().cloned())
            .collect()
    }

    /// The names the predicate mentions.
    pub fn args(&self) -> Vec<&str> {
        match self {
            Predicate::On(a, b) | Predicate::In(a, b) | Predicate::Pour(a, b) => vec![a, b],
            Predicate::Open(a)
            | Predicate::Close(a)
            | Predicate::TurnOn(a)
            | Predicate::TurnOff(a)
            | Predicate::Pick(a)
            | Predicate::Up(a) => vec![a],
            Predicate::True | Predicate::False => vec![],
        }
    }

    /// The first argument (the goal.json subject), if any.
    pub fn subject(&self) -> Option<&str> {
        self.args().first().copied()
    }

    /// Whether the predicate describes a lasting state (`on`, `in`, `open`, ...) rather than an event
    /// that later actions undo (`pick`, `up`): lasting ones are checked again at the end of an episode.
    pub fn is_lasting(&self) -> bool {
        !matches!(self, Predicate::Pick(_) | Predicate::Up(_))
    }

    /// A short English phrase for questions and prompts: "the ketchup is in the basket contain region".
    pub fn phrase(&self) -> String {
        use crate::catalog::display_name as d;
        match self {
            Predicate::On(a, b) => format!("the {} is on the {}", d(a), d(b)),
            Predicate::In(a, b) => format!("the {} is in the {}", d(a), d(b)),
            Predicate::Pour(a, b) => format!("the {} was poured into the {}", d(a), d(b)),
            Predicate::Open(a) => format!("the {} is open", d(a)),
            Predicate::Close(a) => format!("the {} is closed", d(a)),
            Predicate::TurnOn(a) => format!("the {} is turned on", d(a)),
            Predicate::TurnOff(a) => format!("the {} is turned off", d(a)),
            Predicate::Pick(a) => format!("the {} is picked up", d(a)),
            Predicate::Up(a) => format!("the {} is lifted up", d(a)),
            Predicate::True => "true".into(),
            Predicate::False => "false".into(),
        }
    }
}

impl TryFrom<Vec<String>> for Predicate {
    type Error = PredicateError;
    fn try_from(v: Vec<String>) -> Result<Self, Self::Error> {
        Predicate::from_words(&v)
    }
}

impl From<Predicate> for Vec<String> {
    fn from(p: Predicate) -> Self {
        p.words()
    }
}

impl fmt::Display for Predicate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({})", self.words().join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_round_trip() {
        let p = Predicate::from_words(&["In", "ketchup_1", "basket_1_contain_region"]).unwrap();
        assert_eq!(
            p,
            Predicate::In("ketchup_1".into(), "basket_1_contain_region".into())
        );
        assert_eq!(Predicate::from_words(&p.words()).unwrap(), p);
        assert_eq!(p.to_string(), "(in ketchup_1 basket_1_contain_region)");
        let j = serde_json::to_string(&p).unwrap();
        assert_eq!(j, r#"["in","ketchup_1","basket_1_contain_region"]"#);
    }

    #[test]
    fn arity_is_checked() {
        let e = Predicate::from_words(&["open"]).unwrap_err();
        assert!(e.reason.contains("takes 1"), "{e}");
        assert!(Predicate::from_words(&["grasp", "a"]).is_err());
    }
}
