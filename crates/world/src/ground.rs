//! Grounding a step's text into a [`Skill`] of a scene: no simulator, only the names a
//! [`SceneInfo`] holds.
//!
//! [`ground`] accepts
//! - the canonical call syntax, `place_in(ketchup_1, basket_1_contain_region)` (an argument the
//!   scene does not know is read as a phrase: `pick(ketchup)` → `pick(ketchup_1)`);
//! - Cerebra's own phrasing ([`Skill::phrase`]): "place the ketchup in the basket 1 contain region";
//! - RoboCerebraBench's step strings: "pick up the cookies from coffee table", "place down the
//!   cookies into basket in contain region", "open the short cabinet in middle region", "pour out
//!   wine from the wine bottle onto the plate";
//! - LIBERO's single-clause language: "open the top drawer of the cabinet", "put the bowl on the
//!   plate", "pick up the alphabet soup and place it in the basket" (a pick followed by a place of
//!   the same object grounds to the place, which makes the goal true).
//!
//! Nouns resolve to scene names through the instance and category names and their trailing words
//! (`akita_black_bowl_1`: "akita black bowl", "black bowl", "bowl", "bowl 1"), the class table's
//! other words ([`cerebra_assets::ClassInfo::nouns`]: "wine", "white mug", "frying pan"), plurals,
//! and region phrases ("top drawer of the wooden cabinet", "basket in contain region", "wooden
//! cabinet top side", "front of the table"). A bare container or fixture resolves by the
//! preposition: *in* the basket is `basket_1_contain_region`, *on* the stove `flat_stove_1_cook_region`,
//! *on* the cabinet `wooden_cabinet_1_top_side`, *on* the table the whole-table region; *on* a
//! movable object is [`ActionType::Stack`].
//!
//! Every word of a noun phrase must be accounted for, so "the red bowl" does not ground to the
//! black one; what follows a picked object's locative ("from the coffee table", "between the plate
//! and the ramekin") and purpose clauses ("to look for the ketchup", ", where the juice is") are
//! ignored. Anything unknown, ambiguous or made of several steps is a [`GroundError`].

use cerebra_assets::ClassInfo;

use crate::catalog::display_name;
use crate::error::{GroundError, GroundReason};
use crate::scene::WORKSPACES;
use crate::skill::{ActionType, Skill};
use crate::state::SceneInfo;

/// Grounds one step's text into a skill call on the scene's names.
///
/// ```
/// use cerebra_world::{Scene, SceneInfo, ground};
/// let scene = Scene::parse("(define (problem p)
///   (:regions (contain_region (:target basket_1)))
///   (:fixtures coffee_table - coffee_table)
///   (:objects cookies_1 - cookies basket_1 - basket)
///   (:init (On cookies_1 coffee_table_table_region) (On basket_1 coffee_table_table_region)))")?;
/// let info = SceneInfo::new(&scene);
/// let s = ground("place down the cookies into basket in contain region", &info)?;
/// assert_eq!(s.to_string(), "place_in(cookies_1, basket_1_contain_region)");
/// assert_eq!(ground("pick up the cookies from coffee table", &info)?.to_string(), "pick(cookies_1)");
/// assert!(ground("open the fridge", &info).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`GroundError`] naming the text and what could not be resolved: no action, several steps, a
/// phrase that names nothing of the needed kind, or one that fits several names.
pub fn ground(text: &str, info: &SceneInfo) -> Result<Skill, GroundError> {
    let err = |reason| GroundError {
        text: text.trim().to_string(),
        reason,
    };
    let t = strip_step_label(text.trim());
    if is_call(t) {
        return ground_call(t, info).map_err(err);
    }
    let clauses = clauses(t);
    let Some((first, rest)) = clauses.split_first() else {
        return Err(err(GroundReason::NoAction));
    };
    for c in rest {
        let w = skip_fillers(c);
        if w.first().is_some_and(|x| is_verb(&x.norm)) {
            return Err(err(GroundReason::SeveralSteps(join_raw(w))));
        }
    }
    ground_clause(first, info).map_err(err)
}

/// One word: as written (lower case) and normalised (singular).
#[derive(Debug, Clone)]
struct Word {
    raw: String,
    norm: String,
}

/// What a phrase must name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// A movable object.
    Movable,
    /// Where a held object goes (or what it is poured into): objects, fixtures, regions, the table.
    Target(Prep),
    /// A door or drawer.
    Part,
    /// An appliance with a switch.
    Switch,
    /// A table zone (push and pull).
    Zone,
}

impl Role {
    fn describe(self) -> &'static str {
        match self {
            Role::Movable => "movable object",
            Role::Target(_) => "object, fixture or region",
            Role::Part => "door or drawer",
            Role::Switch => "appliance with a switch",
            Role::Zone => "table zone",
        }
    }
}

/// How the target relates to the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Prep {
    In,
    On,
}

const VERBS: &[&str] = &[
    "pick", "grab", "grasp", "take", "get", "fetch", "retrieve", "place", "put", "set", "drop",
    "move", "pack", "bring", "transfer", "return", "insert", "stack", "open", "close", "shut",
    "turn", "switch", "pour", "push", "slide", "pull", "drag", "lift", "raise",
];

const FILLERS: &[&str] = &[
    "please", "now", "then", "next", "first", "finally", "and", "also", "after", "that", "lastly",
];

/// Words that carry no name: articles, prepositions, particles, pronouns.
const STOPWORDS: &[&str] = &[
    "the", "a", "an", "of", "in", "into", "inside", "on", "onto", "at", "to", "from", "it", "its",
    "them", "this", "some", "up", "down", "again", "with", "over", "within", "atop", "toward",
    "towards", "is", "are", "located", "placed", "there",
];

/// Words that name a region without distinguishing it ("contain region", "compartment").
const GENERIC: &[&str] = &[
    "region",
    "area",
    "zone",
    "compartment",
    "part",
    "space",
    "spot",
    "contain",
];

/// Where a picked object's description ends and its location begins.
const LOCATIVES: &[&str] = &[
    "from", "on", "in", "inside", "at", "near", "next", "beside", "between", "behind", "under",
    "by", "of", "onto", "into", "to", "left", "right", "front", "closest", "nearest", "which",
];

/// Where a purpose or relative clause starts.
const CLAUSE_ENDS: &[&str] = &["where", "so", "because", "while", "since", "until", "which"];

/// Verbs of a purpose clause ("to look for the ketchup").
const PURPOSE: &[&str] = &[
    "look", "find", "see", "check", "reveal", "search", "make", "access", "free", "heat", "cook",
    "warm", "keep", "clear",
];

fn is_verb(w: &str) -> bool {
    VERBS.contains(&w)
}

fn singular(w: &str) -> String {
    if w.len() <= 3 || w.bytes().all(|b| b.is_ascii_digit()) {
        return w.to_string();
    }
    if let Some(b) = w.strip_suffix("ies") {
        return format!("{b}y");
    }
    if let Some(b) = w.strip_suffix("ie") {
        return format!("{b}y");
    }
    for e in ["xes", "ches", "shes", "sses"] {
        if w.ends_with(e) {
            return w[..w.len() - 2].to_string();
        }
    }
    if w.ends_with('s') && !["ss", "us", "is"].iter().any(|e| w.ends_with(e)) {
        return w[..w.len() - 1].to_string();
    }
    if w == "surface" {
        return "side".into();
    }
    w.to_string()
}

/// Normalised words of a name or phrase (`akita_black_bowl` → `akita black bowl`).
fn norm_words(s: &str) -> Vec<String> {
    s.split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| singular(&w.to_ascii_lowercase()))
        .collect()
}

fn words(s: &str) -> Vec<Word> {
    s.split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| {
            let raw = w.to_ascii_lowercase();
            Word {
                norm: singular(&raw),
                raw,
            }
        })
        .collect()
}

fn join_raw(w: &[Word]) -> String {
    w.iter()
        .map(|x| x.raw.as_str())
        .collect::<Vec<_>>()
        .join(" ")
}

fn strip_step_label(t: &str) -> &str {
    let lower = t.to_ascii_lowercase();
    if lower.starts_with("step")
        && let Some((head, tail)) = t.split_once(':')
        && head[4..]
            .trim()
            .bytes()
            .all(|b| b.is_ascii_digit() || b == b' ')
    {
        return tail.trim();
    }
    t
}

fn is_call(t: &str) -> bool {
    t.split_once('(').is_some_and(|(head, _)| {
        let h = head.trim();
        !h.is_empty() && !h.contains(char::is_whitespace)
    })
}

/// The text's clauses (split at punctuation), each cut before a purpose or relative clause.
fn clauses(t: &str) -> Vec<Vec<Word>> {
    t.split([',', ';', '.', '!', '?'])
        .map(|c| {
            let w = words(c);
            let end = (0..w.len())
                .find(|&i| {
                    CLAUSE_ENDS.contains(&w[i].norm.as_str())
                        || (w[i].norm == "to"
                            && w.get(i + 1)
                                .is_some_and(|n| PURPOSE.contains(&n.norm.as_str())))
                })
                .unwrap_or(w.len());
            w[..end].to_vec()
        })
        .filter(|c| !c.is_empty())
        .collect()
}

fn skip_fillers(w: &[Word]) -> &[Word] {
    let i = w
        .iter()
        .position(|x| !FILLERS.contains(&x.norm.as_str()))
        .unwrap_or(w.len());
    &w[i..]
}

/// What one clause asks for, before its phrases are resolved.
enum Intent<'a> {
    /// Pick, lift, open, close, turn on or off: one phrase.
    One(ActionType, &'a [Word]),
    /// Place or stack: the object, the preposition, the target.
    Place {
        obj: &'a [Word],
        prep: Prep,
        target: &'a [Word],
        stack: bool,
    },
    /// Pour: the source, the target, and the phrase before "from" ("pour out the milk from the
    /// milk container": the milk) when the source does not resolve.
    Pour(&'a [Word], &'a [Word], &'a [Word]),
    /// Push or pull: the object, the zone.
    Slide(ActionType, &'a [Word], &'a [Word]),
}

fn ground_clause(clause: &[Word], info: &SceneInfo) -> Result<Skill, GroundReason> {
    let w = skip_fillers(clause);
    // "pick up X and place it in Y": split at a conjunction followed by a verb.
    let split = (1..w.len()).find_map(|i| {
        if !matches!(w[i].norm.as_str(), "and" | "then") {
            return None;
        }
        let rest = skip_fillers(&w[i..]);
        rest.first()
            .is_some_and(|x| is_verb(&x.norm))
            .then_some((i, rest))
    });
    let (w, second) = match split {
        Some((i, rest)) => (&w[..i], Some(rest)),
        None => (w, None),
    };
    let first = intent(w)?;
    let intent = match (first, second) {
        (i, None) => i,
        (Intent::One(ActionType::Pick, picked), Some(rest)) => match intent(rest)? {
            Intent::Place {
                obj,
                prep,
                target,
                stack,
            } if content(obj).is_empty() => Intent::Place {
                obj: picked,
                prep,
                target,
                stack,
            },
            _ => return Err(GroundReason::SeveralSteps(join_raw(rest))),
        },
        (_, Some(rest)) => return Err(GroundReason::SeveralSteps(join_raw(rest))),
    };
    let mk = |a: ActionType, args: &[&str]| {
        Skill::new(a, args).map_err(|e| GroundReason::Call(e.reason))
    };
    match intent {
        Intent::One(a, np) => {
            let role = match a {
                ActionType::Open | ActionType::Close => Role::Part,
                ActionType::TurnOn | ActionType::TurnOff => Role::Switch,
                _ => Role::Movable,
            };
            mk(a, &[&resolve(np, role, info)?])
        }
        Intent::Place {
            obj,
            prep,
            target,
            stack,
        } => {
            let o = resolve(obj, Role::Movable, info)?;
            let t = resolve(target, Role::Target(prep), info)?;
            let a = if info.is_object(&t) && (prep == Prep::On || stack) {
                ActionType::Stack
            } else if prep == Prep::In {
                ActionType::PlaceIn
            } else {
                ActionType::PlaceOn
            };
            mk(a, &[&o, &t])
        }
        Intent::Pour(src, target, before) => {
            let o = resolve(src, Role::Movable, info).or_else(|e| {
                if content(before).is_empty() {
                    Err(e)
                } else {
                    resolve(before, Role::Movable, info)
                }
            })?;
            let t = if content(target).is_empty() {
                info.table_region
                    .clone()
                    .ok_or(GroundReason::Missing("target to pour into"))?
            } else {
                resolve(target, Role::Target(Prep::On), info)?
            };
            mk(ActionType::Pour, &[&o, &t])
        }
        Intent::Slide(a, obj, zone) => {
            let o = resolve(obj, Role::Movable, info)?;
            let z = resolve(zone, Role::Zone, info)?;
            mk(a, &[&o, &z])
        }
    }
}

fn intent(w: &[Word]) -> Result<Intent<'_>, GroundReason> {
    let Some(v) = w.first() else {
        return Err(GroundReason::NoAction);
    };
    // Particles: "pick up", "place down", "put back", "take out".
    let skip = w[1..]
        .iter()
        .take_while(|x| matches!(x.norm.as_str(), "up" | "down" | "back" | "out" | "away"))
        .count();
    let rest = &w[1 + skip..];
    let n = |i: usize| rest.get(i).map(|x| x.norm.as_str());
    Ok(match v.norm.as_str() {
        "pick" | "grab" | "grasp" | "take" | "get" | "fetch" | "retrieve" => {
            Intent::One(ActionType::Pick, rest)
        }
        "lift" | "raise" => Intent::One(ActionType::Lift, rest),
        "open" => Intent::One(ActionType::Open, rest),
        "close" | "shut" => Intent::One(ActionType::Close, rest),
        "turn" | "switch" => {
            let (on, np) = match (n(0), rest.last().map(|x| x.norm.as_str())) {
                (Some("on"), _) => (true, &rest[1..]),
                (Some("off"), _) => (false, &rest[1..]),
                (_, Some("on")) => (true, &rest[..rest.len() - 1]),
                (_, Some("off")) => (false, &rest[..rest.len() - 1]),
                _ => return Err(GroundReason::NoAction),
            };
            let a = if on {
                ActionType::TurnOn
            } else {
                ActionType::TurnOff
            };
            Intent::One(a, np)
        }
        "place" | "put" | "set" | "drop" | "move" | "pack" | "bring" | "transfer" | "return"
        | "insert" | "stack" => {
            let (obj, prep, target) =
                split_target(rest).ok_or(GroundReason::Missing("place to put it"))?;
            Intent::Place {
                obj,
                prep,
                target,
                stack: v.norm == "stack",
            }
        }
        "pour" => {
            // "pour out the milk from the milk container": no target, poured over the table.
            let (obj, _, target) = split_target(rest).unwrap_or((rest, Prep::On, &[]));
            // "pour out wine from the wine bottle": the bottle is what is held.
            let (src, before) = match obj.iter().position(|x| x.norm == "from") {
                Some(i) => (&obj[i + 1..], &obj[..i]),
                None => (obj, &obj[..0]),
            };
            Intent::Pour(src, target, before)
        }
        "push" | "slide" | "pull" | "drag" => {
            let a = if matches!(v.norm.as_str(), "push" | "slide") {
                ActionType::Push
            } else {
                ActionType::Pull
            };
            let (obj, _, target) =
                split_target(rest).ok_or(GroundReason::Missing("place to slide it to"))?;
            Intent::Slide(a, obj, target)
        }
        _ => return Err(GroundReason::NoAction),
    })
}

/// Splits "X into Y" at the first placing preposition: (X, in or on, Y).
fn split_target(w: &[Word]) -> Option<(&[Word], Prep, &[Word])> {
    let n = |i: usize| w.get(i).map_or("", |x| x.norm.as_str());
    (0..w.len()).find_map(|i| {
        let (prep, skip) = match n(i) {
            // "on top of X", "on the top of X": X's surface (the fixture rule gives its top side).
            "on" if n(i + 1) == "top" && n(i + 2) == "of" => (Prep::On, 3),
            "on" if n(i + 1) == "the" && n(i + 2) == "top" && n(i + 3) == "of" => (Prep::On, 4),
            // "in front of X": a zone named after X.
            "in" if n(i + 1) == "front" => (Prep::On, 1),
            "inside" if n(i + 1) == "of" => (Prep::In, 2),
            "in" | "into" | "inside" | "within" => (Prep::In, 1),
            "on" | "onto" | "atop" | "at" | "to" | "toward" | "towards" | "over" => (Prep::On, 1),
            _ => return None,
        };
        let target = if n(i) == "in" && n(i + 1) == "front" {
            &w[i + 1..]
        } else {
            &w[i + skip..]
        };
        Some((&w[..i], prep, target))
    })
}

/// The words of a phrase that carry a name.
fn content(np: &[Word]) -> Vec<&Word> {
    np.iter()
        .filter(|w| !STOPWORDS.contains(&w.norm.as_str()))
        .collect()
}

/// A scene name a phrase may mean.
enum Cand<'a> {
    /// An object, fixture or workspace instance.
    Instance(&'a str),
    /// A region (or drawer) by key.
    Region(&'a str),
}

fn resolve(np: &[Word], role: Role, info: &SceneInfo) -> Result<String, GroundReason> {
    // A picked object's description ends where its location begins.
    let np = if matches!(role, Role::Movable) {
        let end = np
            .iter()
            .position(|w| LOCATIVES.contains(&w.norm.as_str()))
            .unwrap_or(np.len());
        // "pick up the cookies" keeps its particle out of the way; an object named only by a
        // locative word ("the front") is not cut to nothing.
        if content(&np[..end]).is_empty() {
            np
        } else {
            &np[..end]
        }
    } else {
        np
    };
    let words: Vec<&str> = content(np).iter().map(|w| w.norm.as_str()).collect();
    let phrase = join_raw(np);
    if words.is_empty() {
        return Err(GroundReason::Missing(match role {
            Role::Movable => "object",
            Role::Target(_) => "place to put it",
            Role::Part => "door or drawer",
            Role::Switch => "appliance",
            Role::Zone => "table zone",
        }));
    }
    let workspace = |n: &str| {
        info.categories
            .get(n)
            .is_some_and(|c| WORKSPACES.contains(&c.as_str()))
    };
    // A table zone is named with a relation ("right of the plate", "front region"); "the left
    // plate" is a plate, not the zone `plate_left_region`.
    let relational = role == Role::Zone
        || np.iter().any(|w| {
            matches!(
                w.norm.as_str(),
                "of" | "next"
                    | "between"
                    | "behind"
                    | "beside"
                    | "near"
                    | "region"
                    | "area"
                    | "zone"
            )
        });
    let mut cands: Vec<Cand> = Vec::new();
    match role {
        Role::Movable => cands.extend(info.objects.iter().map(|o| Cand::Instance(o))),
        Role::Switch => cands.extend(info.switches.iter().map(|o| Cand::Instance(o))),
        Role::Part => {
            cands.extend(
                info.fixtures
                    .iter()
                    .filter(|f| !info.parts_of(f).is_empty())
                    .map(|f| Cand::Instance(f)),
            );
            cands.extend(
                info.parts
                    .keys()
                    .filter(|p| info.regions.contains_key(*p))
                    .map(|p| Cand::Region(p)),
            );
        }
        Role::Zone => cands.extend(
            info.regions
                .iter()
                .filter(|(_, r)| r.on_workspace)
                .map(|(k, _)| Cand::Region(k)),
        ),
        Role::Target(_) => {
            cands.extend(info.objects.iter().map(|o| Cand::Instance(o)));
            cands.extend(info.fixtures.iter().map(|o| Cand::Instance(o)));
            cands.extend(
                info.categories
                    .keys()
                    .filter(|k| workspace(k))
                    .map(|k| Cand::Instance(k)),
            );
            cands.extend(info.regions.keys().map(|k| Cand::Region(k)));
        }
    }
    let fits: Vec<&Cand> = cands
        .iter()
        .filter(|c| {
            let mut used = vec![false; words.len()];
            let ok = match c {
                Cand::Instance(i) => {
                    let ok = match_instance(info, i, &words, &mut used);
                    // "the door of the microwave", "the microwave door"
                    if ok && role == Role::Part {
                        mark(&words, &mut used, |w| w == "door");
                    }
                    ok
                }
                Cand::Region(k) => {
                    (relational
                        || info.regions.get(*k).is_none_or(|r| !r.on_workspace)
                        || info.table_region.as_deref() == Some(*k))
                        && match_region(info, k, role, &words, &mut used)
                }
            };
            ok && used.iter().all(|u| *u)
        })
        .collect();
    // A table zone named after an object ("plate_region") yields to the object itself.
    let zone = |c: &&Cand| matches!(c, Cand::Region(k) if info.regions.get(*k).is_some_and(|r| r.on_workspace));
    let fits: Vec<&Cand> = if role != Role::Zone && fits.iter().any(|c| !zone(c)) {
        fits.into_iter().filter(|c| !zone(c)).collect()
    } else {
        fits
    };
    let mut keys: Vec<String> = Vec::new();
    for c in fits {
        let k = finish(c, role, info, &phrase)?;
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    match keys.len() {
        0 => Err(GroundReason::Unknown {
            phrase,
            role: role.describe(),
        }),
        1 => Ok(keys.remove(0)),
        _ => {
            keys.sort();
            Err(GroundReason::Ambiguous {
                phrase,
                candidates: keys,
            })
        }
    }
}

/// The argument a fitting candidate stands for in `role`.
fn finish(c: &Cand, role: Role, info: &SceneInfo, phrase: &str) -> Result<String, GroundReason> {
    let inst = match c {
        Cand::Region(k) => return Ok((*k).to_string()),
        Cand::Instance(i) => *i,
    };
    let ambiguous = |mut candidates: Vec<String>| {
        candidates.sort();
        GroundReason::Ambiguous {
            phrase: phrase.to_string(),
            candidates,
        }
    };
    match role {
        Role::Part => match info.parts_of(inst).as_slice() {
            [one] => Ok((*one).to_string()),
            many => Err(ambiguous(many.iter().map(|p| p.to_string()).collect())),
        },
        Role::Target(prep) => {
            if info
                .categories
                .get(inst)
                .is_some_and(|c| WORKSPACES.contains(&c.as_str()))
            {
                return Ok(info
                    .table_region
                    .clone()
                    .unwrap_or_else(|| inst.to_string()));
            }
            let own: Vec<(&str, &str)> = info
                .regions
                .iter()
                .filter(|(_, r)| r.target == inst)
                .filter_map(|(k, _)| {
                    k.strip_prefix(inst)
                        .and_then(|s| s.strip_prefix('_'))
                        .map(|s| (k.as_str(), s))
                })
                .collect();
            match prep {
                Prep::In => {
                    let inside: Vec<String> = own
                        .iter()
                        .filter(|(_, n)| !matches!(*n, "top_side" | "cook_region"))
                        .map(|(k, _)| k.to_string())
                        .collect();
                    match inside.len() {
                        0 => Ok(inst.to_string()),
                        1 => Ok(inside[0].clone()),
                        _ => Err(ambiguous(inside)),
                    }
                }
                Prep::On if info.is_object(inst) => Ok(inst.to_string()),
                Prep::On => Ok(["top_side", "cook_region", "contain_region", "top_region"]
                    .iter()
                    .find_map(|s| own.iter().find(|(_, n)| n == s).map(|(k, _)| k.to_string()))
                    .unwrap_or_else(|| inst.to_string())),
            }
        }
        Role::Movable | Role::Switch | Role::Zone => Ok(inst.to_string()),
    }
}

/// Marks every unused word `f` accepts; returns how many.
fn mark(words: &[&str], used: &mut [bool], f: impl Fn(&str) -> bool) -> usize {
    let mut n = 0;
    for (w, u) in words.iter().zip(used.iter_mut()) {
        if !*u && f(w) {
            *u = true;
            n += 1;
        }
    }
    n
}

/// The ways to name an instance, longest first: the instance's and its category's words and
/// their trailing words ("akita black bowl", "black bowl", "bowl"), and the class table's nouns.
fn forms(inst: &str, category: Option<&str>) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    let class = category.and_then(ClassInfo::of);
    let bases = [Some(display_name(inst)), category.map(str::to_string)];
    let class_name = class.map(|c| c.name().to_string());
    for base in bases.iter().chain([&class_name]).flatten() {
        let w = norm_words(base);
        for i in 0..w.len() {
            let tail = &w[i..];
            if tail[0] != "and" && !tail[0].bytes().all(|b| b.is_ascii_digit()) {
                out.push(tail.to_vec());
            }
        }
    }
    for n in class.map_or(&[][..], |c| c.nouns()) {
        out.push(norm_words(n));
    }
    out.sort_by(|a, b| b.len().cmp(&a.len()).then(a.cmp(b)));
    out.dedup();
    out
}

/// Finds the longest way of naming `inst` among the unused words and marks it, with the
/// instance number right after it ("bowl 2"). A different number rules the instance out.
fn match_instance(info: &SceneInfo, inst: &str, words: &[&str], used: &mut [bool]) -> bool {
    let number = inst
        .rsplit_once('_')
        .map(|(_, n)| n)
        .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    for f in forms(inst, info.categories.get(inst).map(String::as_str)) {
        let len = f.len();
        if len == 0 {
            continue;
        }
        let Some(start) = (0..words.len().saturating_sub(len - 1))
            .find(|&s| (0..len).all(|j| !used[s + j] && words[s + j] == f[j]))
        else {
            continue;
        };
        for u in &mut used[start..start + len] {
            *u = true;
        }
        if let Some(next) = words.get(start + len)
            && next.bytes().all(|b| b.is_ascii_digit())
        {
            if Some(*next) != number {
                for u in &mut used[start..start + len] {
                    *u = false;
                }
                return false;
            }
            used[start + len] = true;
        }
        return true;
    }
    false
}

/// Whether the words name region `key`: its owner if they mention it ("the top drawer" alone is
/// fine when one cabinet has one), every distinguishing word of its name (a table zone's words
/// that name an instance, `desk_caddy` in `desk_caddy_right_region`, may name it any way: "right
/// of the caddy"), and, for a region with none ("contain_region"), a word such as "region" or
/// "drawer". A contain region is reached *in* it, or named as such ("contain", "compartment").
fn match_region(
    info: &SceneInfo,
    key: &str,
    role: Role,
    words: &[&str],
    used: &mut [bool],
) -> bool {
    for with_owner in [true, false] {
        let mut u = used.to_vec();
        if match_region_with(info, key, role, words, &mut u, with_owner) {
            used.copy_from_slice(&u);
            return true;
        }
    }
    false
}

fn match_region_with(
    info: &SceneInfo,
    key: &str,
    role: Role,
    words: &[&str],
    used: &mut [bool],
    with_owner: bool,
) -> bool {
    let Some(r) = info.regions.get(key) else {
        return false;
    };
    let name = key
        .strip_prefix(r.target.as_str())
        .and_then(|s| s.strip_prefix('_'))
        .unwrap_or(key);
    if with_owner && !match_instance(info, &r.target, words, used) {
        return false;
    }
    let all = norm_words(name);
    let mut distinct: Vec<String> = all
        .iter()
        .filter(|w| !GENERIC.contains(&w.as_str()))
        .cloned()
        .collect();
    if r.on_workspace {
        for inst in info.objects.iter().chain(&info.fixtures) {
            let Some(cat) = info.categories.get(inst) else {
                continue;
            };
            let c = norm_words(cat);
            let Some(at) = (0..distinct.len())
                .find(|&i| distinct.len() - i >= c.len() && distinct[i..i + c.len()] == c[..])
            else {
                continue;
            };
            if match_instance(info, inst, words, used) {
                distinct.drain(at..at + c.len());
                break;
            }
        }
    }
    for d in &distinct {
        let Some(i) = (0..words.len()).find(|&i| !used[i] && words[i] == d) else {
            return false;
        };
        used[i] = true;
    }
    let mut named = mark(words, used, |w| GENERIC.contains(&w));
    // "the top drawer": a drawer is a region that is also a part.
    if info.parts.contains_key(key) {
        named += mark(words, used, |w| w == "drawer" || w == "layer");
    }
    if all.iter().any(|w| w == "contain") && named == 0 && role != Role::Target(Prep::In) {
        return false;
    }
    !distinct.is_empty() || named > 0
}

/// The canonical call, with arguments the scene does not know read as phrases.
fn ground_call(t: &str, info: &SceneInfo) -> Result<Skill, GroundReason> {
    let s = Skill::parse(t).map_err(|e| GroundReason::Call(e.reason))?;
    let mut args = Vec::new();
    for (i, a) in s.args.iter().enumerate() {
        if info.knows(a) {
            args.push(a.clone());
            continue;
        }
        let role = match (s.action, i) {
            (ActionType::Open | ActionType::Close, _) => Role::Part,
            (ActionType::TurnOn | ActionType::TurnOff, _) => Role::Switch,
            (_, 0) => Role::Movable,
            (ActionType::Push | ActionType::Pull, _) => Role::Zone,
            (ActionType::PlaceIn, _) => Role::Target(Prep::In),
            _ => Role::Target(Prep::On),
        };
        args.push(resolve(&words(a), role, info)?);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    Skill::new(s.action, &args).map_err(|e| GroundReason::Call(e.reason))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;
    use crate::case_folder::infer_skill;
    use crate::spec::StepGoal;

    /// A RoboCerebra-style coffee-table scene (the released BDDLs are not public; this uses
    /// their problem class, region naming and categories).
    const COFFEE: &str = "(define (problem LIBERO_Coffee_Table_Manipulation)
  (:domain robosuite)
  (:language organize the table)
  (:regions
    (table_region (:target coffee_table))
    (basket_init_region (:target coffee_table))
    (front_region (:target coffee_table))
    (contain_region (:target basket_1))
    (top_region (:target short_cabinet_1))
    (middle_region (:target short_cabinet_1))
    (bottom_region (:target short_cabinet_1))
    (top_side (:target wooden_cabinet_1))
    (top_region (:target wooden_cabinet_1))
    (middle_region (:target wooden_cabinet_1))
    (bottom_region (:target wooden_cabinet_1))
    (cook_region (:target flat_stove_1))
    (heating_region (:target microwave_1)))
  (:fixtures coffee_table - coffee_table basket_1 - basket short_cabinet_1 - short_cabinet
    wooden_cabinet_1 - wooden_cabinet flat_stove_1 - flat_stove microwave_1 - microwave
    dining_set_group_1 - dining_set_group)
  (:objects cookies_1 - cookies wine_bottle_1 - wine_bottle plate_1 - plate
    chefmate_8_frypan_1 - chefmate_8_frypan chocolate_pudding_1 - chocolate_pudding
    akita_black_bowl_1 akita_black_bowl_2 - akita_black_bowl white_yellow_mug_1 - white_yellow_mug
    macaroni_and_cheese_1 - macaroni_and_cheese)
  (:init (On cookies_1 coffee_table_table_region) (On wine_bottle_1 coffee_table_table_region)
    (On plate_1 coffee_table_table_region) (On chefmate_8_frypan_1 coffee_table_table_region)
    (In chocolate_pudding_1 wooden_cabinet_1_top_region)
    (On akita_black_bowl_1 coffee_table_table_region) (On akita_black_bowl_2 plate_1)
    (On white_yellow_mug_1 coffee_table_table_region)
    (On macaroni_and_cheese_1 coffee_table_table_region)))";

    fn info(src: &str) -> SceneInfo {
        SceneInfo::new(&Scene::parse(src).unwrap())
    }

    fn g(text: &str, info: &SceneInfo) -> String {
        match ground(text, info) {
            Ok(s) => s.to_string(),
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn robocerebra_step_strings() {
        let i = info(COFFEE);
        for (text, want) in [
            ("pick up the cookies from coffee table", "pick(cookies_1)"),
            (
                "place down the cookies into basket in contain region",
                "place_in(cookies_1, basket_1_contain_region)",
            ),
            (
                "place down the wine onto coffee table",
                "place_on(wine_bottle_1, coffee_table_table_region)",
            ),
            (
                "open the short cabinet in middle region",
                "open(short_cabinet_1_middle_region)",
            ),
            (
                "close the top drawer of the wooden cabinet",
                "close(wooden_cabinet_1_top_region)",
            ),
            (
                "pour out wine from the wine bottle onto the plate",
                "pour(wine_bottle_1, plate_1)",
            ),
            ("turn on the stove", "turn_on(flat_stove_1)"),
            ("turn the stove off", "turn_off(flat_stove_1)"),
            (
                "place the plate on dining set group",
                "place_on(plate_1, dining_set_group_1)",
            ),
            (
                "place frypan on wooden cabinet top side",
                "place_on(chefmate_8_frypan_1, wooden_cabinet_1_top_side)",
            ),
            (
                "pick up the chocolate pudding from wooden cabinet",
                "pick(chocolate_pudding_1)",
            ),
            ("Step: pick up the cookies", "pick(cookies_1)"),
            ("open the microwave door", "open(microwave_1)"),
            (
                "put the frying pan on the stove",
                "place_on(chefmate_8_frypan_1, flat_stove_1_cook_region)",
            ),
            (
                "put the cookies in the microwave",
                "place_in(cookies_1, microwave_1_heating_region)",
            ),
            (
                "put the wine bottle on top of the wooden cabinet",
                "place_on(wine_bottle_1, wooden_cabinet_1_top_side)",
            ),
            (
                "place the yellow and white mug at the front of the table",
                "place_on(white_yellow_mug_1, coffee_table_front_region)",
            ),
            (
                "pick up the macaroni and cheese",
                "pick(macaroni_and_cheese_1)",
            ),
            ("pick up the akita black bowl 2", "pick(akita_black_bowl_2)"),
            (
                "stack the plate on the bowl 1",
                "stack(plate_1, akita_black_bowl_1)",
            ),
            ("lift the wine bottle up", "lift(wine_bottle_1)"),
            (
                "push the plate to the front region",
                "push(plate_1, coffee_table_front_region)",
            ),
        ] {
            assert_eq!(g(text, &i), want, "{text}");
        }
    }

    #[test]
    fn call_syntax() {
        let i = info(COFFEE);
        let want = "place_in(cookies_1, basket_1_contain_region)";
        assert_eq!(g(want, &i), want);
        assert_eq!(
            g("Place_In( cookies_1 , basket_1_contain_region )", &i),
            want
        );
        // Names the scene does not know are read as phrases.
        assert_eq!(g("place_in(cookies, basket)", &i), want);
        assert_eq!(g("turnon(stove)", &i), "turn_on(flat_stove_1)");
        let e = ground("pick(cookies_1, plate_1)", &i).unwrap_err();
        assert!(matches!(e.reason, GroundReason::Call(_)), "{e}");
        let e = ground("pick(unicorn_1)", &i).unwrap_err();
        assert!(e.to_string().contains("unicorn"), "{e}");
    }

    #[test]
    fn ambiguity_and_unknown_words_are_errors() {
        let i = info(COFFEE);
        let e = ground("pick up the black bowl", &i).unwrap_err();
        assert_eq!(e.text, "pick up the black bowl");
        assert_eq!(
            e.reason,
            GroundReason::Ambiguous {
                phrase: "the black bowl".into(),
                candidates: vec!["akita_black_bowl_1".into(), "akita_black_bowl_2".into()],
            }
        );
        assert!(
            e.to_string()
                .starts_with("cannot ground 'pick up the black bowl': ")
        );
        // A cabinet with three drawers: which one?
        let e = ground("open the wooden cabinet", &i).unwrap_err();
        assert!(
            matches!(&e.reason, GroundReason::Ambiguous { candidates, .. } if candidates.len() == 3),
            "{e}"
        );
        // "the top drawer" is in both cabinets.
        let e = ground("open the top drawer", &i).unwrap_err();
        assert!(matches!(e.reason, GroundReason::Ambiguous { .. }), "{e}");
        let e = ground("pick up the red bowl", &i).unwrap_err();
        assert_eq!(
            e.reason,
            GroundReason::Unknown {
                phrase: "the red bowl".into(),
                role: "movable object",
            }
        );
        let e = ground("pick up the unicorn", &i).unwrap_err();
        assert!(
            e.to_string()
                .contains("'the unicorn' names no movable object"),
            "{e}"
        );
        assert!(matches!(
            ground("dance with the cookies", &i).unwrap_err().reason,
            GroundReason::NoAction
        ));
        assert!(matches!(
            ground("turn on the cookies", &i).unwrap_err().reason,
            GroundReason::Unknown { .. }
        ));
        assert!(matches!(
            ground("put the cookies", &i).unwrap_err().reason,
            GroundReason::Missing(_)
        ));
        assert!(matches!(
            ground("", &i).unwrap_err().reason,
            GroundReason::NoAction
        ));
        // Two steps in one.
        for two in [
            "put the cookies in the basket and close the microwave",
            "open the microwave, then put the cookies in it",
        ] {
            let e = ground(two, &i).unwrap_err();
            assert!(matches!(e.reason, GroundReason::SeveralSteps(_)), "{e}");
        }
    }

    /// LIBERO scenes from the installed cache, when there is one.
    fn libero_scenes() -> Vec<(String, Scene)> {
        let Ok(install) = cerebra_assets::Install::discover() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for p in install.bddl_files().unwrap_or_default() {
            if let Ok(t) = std::fs::read_to_string(&p)
                && let Ok(s) = Scene::parse(&t)
            {
                out.push((p.display().to_string(), s));
            }
        }
        out
    }

    const LIBERO_KITCHEN: &str = "(define (problem LIBERO_Kitchen_Tabletop_Manipulation)
  (:language open the top drawer of the cabinet)
  (:regions (cabinet_region (:target kitchen_table)) (stove_front_region (:target kitchen_table))
    (plate_right_region (:target kitchen_table))
    (top_region (:target wooden_cabinet_1)) (middle_region (:target wooden_cabinet_1))
    (bottom_region (:target wooden_cabinet_1)) (top_side (:target wooden_cabinet_1))
    (cook_region (:target flat_stove_1)))
  (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet flat_stove_1 - flat_stove)
  (:objects akita_black_bowl_1 - akita_black_bowl plate_1 - plate porcelain_mug_1 - porcelain_mug)
  (:init (On akita_black_bowl_1 kitchen_table_cabinet_region) (On plate_1 kitchen_table_cabinet_region)
    (On porcelain_mug_1 kitchen_table_cabinet_region)))";

    #[test]
    fn libero_language() {
        let i = info(LIBERO_KITCHEN);
        for (text, want) in [
            (
                "open the top drawer of the cabinet",
                "open(wooden_cabinet_1_top_region)",
            ),
            (
                "open the middle drawer of the cabinet",
                "open(wooden_cabinet_1_middle_region)",
            ),
            ("turn on the stove", "turn_on(flat_stove_1)"),
            (
                "put the bowl on the plate",
                "stack(akita_black_bowl_1, plate_1)",
            ),
            (
                "put the bowl on the stove",
                "place_on(akita_black_bowl_1, flat_stove_1_cook_region)",
            ),
            (
                "put the bowl on top of the cabinet",
                "place_on(akita_black_bowl_1, wooden_cabinet_1_top_side)",
            ),
            (
                "push the plate to the front of the stove",
                "push(plate_1, kitchen_table_stove_front_region)",
            ),
            (
                "put the white mug to the right of the plate",
                "place_on(porcelain_mug_1, kitchen_table_plate_right_region)",
            ),
            (
                "pick up the black bowl and place it in the top drawer",
                "place_in(akita_black_bowl_1, wooden_cabinet_1_top_region)",
            ),
        ] {
            assert_eq!(g(text, &i), want, "{text}");
        }
        let e = ground(
            "put the black bowl in the top drawer of the cabinet and close it",
            &i,
        )
        .unwrap_err();
        assert_eq!(e.reason, GroundReason::SeveralSteps("close it".into()));
        let basket = info(
            "(define (problem LIBERO_Living_Room_Tabletop_Manipulation)
  (:regions (basket_init_region (:target living_room_table)) (contain_region (:target basket_1)))
  (:fixtures living_room_table - living_room_table)
  (:objects alphabet_soup_1 - alphabet_soup cream_cheese_1 - cream_cheese basket_1 - basket)
  (:init (On alphabet_soup_1 living_room_table_basket_init_region)
    (On cream_cheese_1 living_room_table_basket_init_region)
    (On basket_1 living_room_table_basket_init_region)))",
        );
        for (text, want) in [
            (
                "pick up the alphabet soup and place it in the basket",
                "place_in(alphabet_soup_1, basket_1_contain_region)",
            ),
            (
                "pick up the cream cheese box and put it in the basket",
                "place_in(cream_cheese_1, basket_1_contain_region)",
            ),
            ("pick up the alphabet soup", "pick(alphabet_soup_1)"),
        ] {
            assert_eq!(g(text, &basket), want, "{text}");
        }
        let e = ground(
            "put both the alphabet soup and the cream cheese box in the basket",
            &basket,
        )
        .unwrap_err();
        assert!(matches!(e.reason, GroundReason::Unknown { .. }), "{e}");
    }

    /// Grounds a skill's own phrase back. Where the scene holds two instances of a category the
    /// phrase drops the number ("the akita black bowl"), and grounding must say it is ambiguous
    /// rather than pick one.
    fn round_trip(skill: &Skill, info: &SceneInfo, at: &str) -> bool {
        let text = skill.phrase();
        match ground(&text, info) {
            Ok(s) => {
                assert_eq!(&s, skill, "{at}: '{text}'");
                true
            }
            Err(GroundError {
                reason: GroundReason::Ambiguous { candidates, .. },
                ..
            }) if skill.args.iter().any(|a| candidates.contains(a)) => false,
            Err(e) => panic!("{at}: {skill}: {e}"),
        }
    }

    #[test]
    fn starter_suite_steps_ground() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suite/starter");
        let dirs = crate::discover(&root);
        assert!(dirs.len() >= 18, "{}", root.display());
        let (mut steps, mut text_ok) = (0, 0);
        for d in dirs {
            let task = crate::load_any(&d).unwrap();
            for step in &task.spec.steps {
                let at = format!("{}: '{}'", d.display(), step.instruction);
                steps += 1;
                assert!(round_trip(&step.skill, &task.info, &at), "{at}");
                assert_eq!(
                    ground(&step.skill.to_string(), &task.info).unwrap(),
                    step.skill
                );
                // The authored instruction: right, or a clear refusal, never another skill.
                match ground(&step.instruction, &task.info) {
                    Ok(s) => {
                        assert_eq!(s, step.skill, "{at}");
                        text_ok += 1;
                    }
                    Err(e) => eprintln!("{at}: {e}"),
                }
            }
        }
        eprintln!("starter: {text_ok}/{steps} instructions ground");
        assert_eq!(text_ok, steps);
    }

    #[test]
    fn libero_goals_round_trip() {
        let scenes = libero_scenes();
        if scenes.is_empty() {
            eprintln!("no LIBERO installation: skipped (run setup/setup.sh)");
            return;
        }
        let (mut n, mut exact, mut lang_ok, mut lang_n) = (0, 0, 0, 0);
        let mut wrong = Vec::new();
        for (path, scene) in &scenes {
            let info = SceneInfo::new(scene);
            let goals: Vec<StepGoal> = scene
                .goal
                .iter()
                .filter_map(|a| crate::Predicate::from_words(&a.words).ok())
                .map(|pred| StepGoal {
                    object: String::new(),
                    pred,
                })
                .collect();
            for g in &goals {
                let Some(skill) = infer_skill(std::slice::from_ref(g), &info) else {
                    continue;
                };
                n += 1;
                exact += usize::from(round_trip(&skill, &info, path));
            }
            if let [g] = goals.as_slice() {
                lang_n += 1;
                let skill = infer_skill(std::slice::from_ref(g), &info).unwrap();
                // LIBERO's own sentence: its goal's skill, or an error; never another skill.
                match ground(&scene.language, &info) {
                    // Push and pull make the same `on` as the place LIBERO's goal implies.
                    Ok(s)
                        if s == skill
                            || (s.action == ActionType::Push && s.effect() == skill.effect()) =>
                    {
                        lang_ok += 1
                    }
                    Ok(s) => {
                        wrong.push(format!("{path}: '{}' -> {s}, goal {skill}", scene.language))
                    }
                    Err(e) => eprintln!("{path}: {e}"),
                }
            }
        }
        eprintln!(
            "LIBERO: {exact}/{n} goal phrases round trip (the rest ambiguous), \
             {lang_ok}/{lang_n} single-goal sentences ground"
        );
        assert!(n > 100 && exact * 10 > n * 7, "{exact}/{n}");
        // LIBERO's sentence says "the right compartment of the caddy" where the goal is the zone
        // to the right of it: grounding follows the sentence.
        assert!(
            wrong
                .iter()
                .all(|w| w.contains("right compartment of the caddy")),
            "{wrong:#?}"
        );
        assert!(lang_ok * 10 > lang_n * 6, "{lang_ok}/{lang_n}");
    }

    proptest::proptest! {
        #[test]
        fn never_panics(text in "\\PC{0,80}") {
            let i = info(COFFEE);
            let _ = ground(&text, &i);
        }

        #[test]
        fn never_panics_on_scene_words(
            ws in proptest::collection::vec(proptest::sample::select(vec![
                "pick", "up", "place", "put", "the", "and", "it", "in", "on", "top", "of", "drawer",
                "cabinet", "basket", "contain", "region", "1", "2", "bowl", "black", "turn", "off",
                "pour", "from", "wine", "push", "to", "front", "(", ")", ",", "_", "step:", "open",
                "then", "stack", "lift", "table", "side", "door",
            ]), 0..14)
        ) {
            let i = info(COFFEE);
            let text = ws.join(" ");
            if let Ok(s) = ground(&text, &i) {
                for a in &s.args {
                    proptest::prop_assert!(i.knows(a), "{} -> {}", text, s);
                }
            }
        }
    }
}
