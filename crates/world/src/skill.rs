//! Skill calls: the subgoals System 2 emits and System 1 executes, in 12 action types.
//!
//! The paper groups primitive actions into 12 categories without listing them in code; Cerebra uses
//! these, chosen so that every LIBERO/RoboCerebra predicate has an action that makes it true:
//!
//! | # | action | canonical call | makes true |
//! |---|---|---|---|
//! | 1 | pick | `pick(obj)` | `pick obj` |
//! | 2 | place on | `place_on(obj, surface)` | `on obj surface` |
//! | 3 | place in | `place_in(obj, region)` | `in obj region` |
//! | 4 | stack | `stack(obj, other_obj)` | `on obj other_obj` |
//! | 5 | open | `open(part)` | `open part` |
//! | 6 | close | `close(part)` | `close part` |
//! | 7 | turn on | `turn_on(obj)` | `turnon obj` |
//! | 8 | turn off | `turn_off(obj)` | `turnoff obj` |
//! | 9 | pour | `pour(obj, target)` | `pour obj target` |
//! | 10 | push | `push(obj, region)` | `on obj region` (slides it away, hand empty) |
//! | 11 | pull | `pull(obj, region)` | `on obj region` (slides it closer, hand empty) |
//! | 12 | lift | `lift(obj)` | `up obj` |
//!
//! The canonical text (`place_in(ketchup_1, basket_1_contain_region)`) is what plan accuracy (Acc_P)
//! compares, exactly, after normalising case and spaces.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::SkillParseError;

/// The 12 action types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionType {
    /// Grasp and lift an object from where it stands.
    Pick,
    /// Put the held object on a surface, fixture or region.
    PlaceOn,
    /// Put the held object into a container region.
    PlaceIn,
    /// Put the held object on top of another movable object.
    Stack,
    /// Open a door or drawer.
    Open,
    /// Close a door or drawer.
    Close,
    /// Switch an appliance on.
    TurnOn,
    /// Switch an appliance off.
    TurnOff,
    /// Pour from the held object onto or into a target.
    Pour,
    /// Slide an object away across the workspace without grasping it.
    Push,
    /// Slide an object closer across the workspace without grasping it.
    Pull,
    /// Raise the held object high.
    Lift,
}

impl ActionType {
    /// All 12, in table order.
    pub const ALL: [ActionType; 12] = [
        ActionType::Pick,
        ActionType::PlaceOn,
        ActionType::PlaceIn,
        ActionType::Stack,
        ActionType::Open,
        ActionType::Close,
        ActionType::TurnOn,
        ActionType::TurnOff,
        ActionType::Pour,
        ActionType::Push,
        ActionType::Pull,
        ActionType::Lift,
    ];

    /// The canonical function name (`place_in`).
    pub fn name(self) -> &'static str {
        match self {
            ActionType::Pick => "pick",
            ActionType::PlaceOn => "place_on",
            ActionType::PlaceIn => "place_in",
            ActionType::Stack => "stack",
            ActionType::Open => "open",
            ActionType::Close => "close",
            ActionType::TurnOn => "turn_on",
            ActionType::TurnOff => "turn_off",
            ActionType::Pour => "pour",
            ActionType::Push => "push",
            ActionType::Pull => "pull",
            ActionType::Lift => "lift",
        }
    }

    /// Number of arguments.
    pub fn arity(self) -> usize {
        match self {
            ActionType::Pick
            | ActionType::Open
            | ActionType::Close
            | ActionType::TurnOn
            | ActionType::TurnOff
            | ActionType::Lift => 1,
            _ => 2,
        }
    }

    /// Parses a function name; accepts `turnon`, `turn-on`, `place in` style variants.
    pub fn from_name(s: &str) -> Option<ActionType> {
        let n: String = s
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect();
        ActionType::ALL
            .into_iter()
            .find(|a| a.name().replace('_', "") == n)
    }
}

/// One skill call: an action type and its arguments (instance, part or region names).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Skill {
    /// The action type.
    pub action: ActionType,
    /// The arguments, lower-case: the object first, then the target.
    pub args: Vec<String>,
}

impl Skill {
    /// A call with checked arity.
    ///
    /// # Errors
    /// [`SkillParseError`] when the number of arguments is wrong.
    pub fn new(action: ActionType, args: &[&str]) -> Result<Skill, SkillParseError> {
        if args.len() != action.arity() {
            return Err(SkillParseError {
                text: format!("{}({})", action.name(), args.join(", ")),
                reason: format!("'{}' takes {} argument(s)", action.name(), action.arity()),
            });
        }
        Ok(Skill {
            action,
            args: args.iter().map(|a| a.trim().to_lowercase()).collect(),
        })
    }

    /// Parses `place_in(ketchup_1, basket_1_contain_region)`.
    ///
    /// # Errors
    /// [`SkillParseError`] naming what is wrong.
    pub fn parse(text: &str) -> Result<Skill, SkillParseError> {
        let bad = |reason: &str| SkillParseError {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let t = text.trim();
        let open = t.find('(').ok_or_else(|| bad("expected name(args)"))?;
        if !t.ends_with(')') {
            return Err(bad("expected a closing ')'"));
        }
        let action = ActionType::from_name(&t[..open]).ok_or_else(|| bad("unknown action type"))?;
        let inner = &t[open + 1..t.len() - 1];
        let args: Vec<&str> = inner
            .split(',')
            .map(|a| a.trim().trim_matches(|c| c == '"' || c == '\''))
            .filter(|a| !a.is_empty())
            .collect();
        if args.iter().any(|a| a.contains(char::is_whitespace)) {
            return Err(bad("arguments are single names"));
        }
        Skill::new(action, &args).map_err(|e| bad(&e.reason))
    }

    /// The object the skill acts on (first argument).
    pub fn object(&self) -> &str {
        &self.args[0]
    }

    /// The target (second argument), if any.
    pub fn target(&self) -> Option<&str> {
        self.args.get(1).map(String::as_str)
    }

    /// The key transition the skill is meant to make true (`place_in(a, r)` → `in a r`, `stack(a, b)`
    /// → `on a b`, `push(a, r)` → `on a r`, `lift(a)` → `up a`, ...).
    pub fn effect(&self) -> crate::Predicate {
        use crate::Predicate as P;
        let a = self.object().to_string();
        let t = self.target().unwrap_or_default().to_string();
        match self.action {
            ActionType::Pick => P::Pick(a),
            ActionType::PlaceIn => P::In(a, t),
            ActionType::PlaceOn | ActionType::Stack | ActionType::Push | ActionType::Pull => {
                P::On(a, t)
            }
            ActionType::Open => P::Open(a),
            ActionType::Close => P::Close(a),
            ActionType::TurnOn => P::TurnOn(a),
            ActionType::TurnOff => P::TurnOff(a),
            ActionType::Pour => P::Pour(a, t),
            ActionType::Lift => P::Up(a),
        }
    }

    /// A short English instruction: "place the ketchup in the basket contain region".
    pub fn phrase(&self) -> String {
        use crate::catalog::display_name as d;
        let o = d(self.object());
        let t = self.target().map(d).unwrap_or_default();
        match self.action {
            ActionType::Pick => format!("pick up the {o}"),
            ActionType::PlaceOn => format!("place the {o} on the {t}"),
            ActionType::PlaceIn => format!("place the {o} in the {t}"),
            ActionType::Stack => format!("stack the {o} on the {t}"),
            ActionType::Open => format!("open the {o}"),
            ActionType::Close => format!("close the {o}"),
            ActionType::TurnOn => format!("turn on the {o}"),
            ActionType::TurnOff => format!("turn off the {o}"),
            ActionType::Pour => format!("pour the {o} into the {t}"),
            ActionType::Push => format!("push the {o} to the {t}"),
            ActionType::Pull => format!("pull the {o} to the {t}"),
            ActionType::Lift => format!("lift the {o} up"),
        }
    }
}

impl fmt::Display for Skill {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}({})", self.action.name(), self.args.join(", "))
    }
}

impl TryFrom<String> for Skill {
    type Error = SkillParseError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        Skill::parse(&s)
    }
}

impl From<Skill> for String {
    fn from(s: Skill) -> Self {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_print() {
        let s = Skill::parse(" Place_In( ketchup_1 ,basket_1_contain_region ) ").unwrap();
        assert_eq!(
            s.to_string(),
            "place_in(ketchup_1, basket_1_contain_region)"
        );
        assert_eq!(Skill::parse(&s.to_string()).unwrap(), s);
        assert_eq!(
            Skill::parse("turnon(flat_stove_1)").unwrap().action,
            ActionType::TurnOn
        );
    }

    #[test]
    fn errors_say_why() {
        assert!(
            Skill::parse("pick ketchup")
                .unwrap_err()
                .reason
                .contains("name(args)")
        );
        assert!(
            Skill::parse("grab(a)")
                .unwrap_err()
                .reason
                .contains("unknown")
        );
        assert!(
            Skill::parse("pick(a, b)")
                .unwrap_err()
                .reason
                .contains("takes 1")
        );
    }

    #[test]
    fn twelve_distinct_names() {
        let mut names: Vec<_> = ActionType::ALL.iter().map(|a| a.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 12);
    }
}
