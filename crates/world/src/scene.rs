//! The facts of a BDDL scene the symbolic world needs: objects, fixtures, regions and `:init` atoms.
//!
//! The reader here is deliberately small: it tokenizes the s-expression (with `;` comments, case-folded
//! like LIBERO's `scan_tokens`) and extracts the clauses the symbolic backend uses, keeping the line of
//! every atom so errors can point at it. Full parsing, printing and vocabulary validation belong to
//! `cerebra-bddl`; this module only reads.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::SceneError;

/// A parsed s-expression node with the 1-based line where it starts.
#[derive(Debug, Clone, PartialEq)]
enum Sx {
    Atom(String, u32),
    List(Vec<Sx>, u32),
}

impl Sx {
    fn line(&self) -> u32 {
        match self {
            Sx::Atom(_, l) | Sx::List(_, l) => *l,
        }
    }
    fn atom(&self) -> Option<&str> {
        match self {
            Sx::Atom(a, _) => Some(a),
            Sx::List(..) => None,
        }
    }
    fn list(&self) -> Option<&[Sx]> {
        match self {
            Sx::List(v, _) => Some(v),
            Sx::Atom(..) => None,
        }
    }
}

fn tokenize(src: &str) -> Result<Sx, SceneError> {
    let mut stack: Vec<(Vec<Sx>, u32)> = Vec::new();
    let mut top: Option<Sx> = None;
    for (i, raw) in src.lines().enumerate() {
        let line = i as u32 + 1;
        let text = raw.split(';').next().unwrap_or("");
        let mut chars = text.char_indices().peekable();
        while let Some((start, c)) = chars.next() {
            match c {
                '(' => stack.push((Vec::new(), line)),
                ')' => {
                    let (items, l) = stack.pop().ok_or(SceneError::Syntax {
                        line,
                        message: "unbalanced ')'".into(),
                    })?;
                    let node = Sx::List(items, l);
                    match stack.last_mut() {
                        Some((parent, _)) => parent.push(node),
                        None => {
                            if top.is_some() {
                                return Err(SceneError::Syntax {
                                    line,
                                    message: "more than one top-level expression".into(),
                                });
                            }
                            top = Some(node);
                        }
                    }
                }
                c if c.is_whitespace() => {}
                _ => {
                    let mut end = start + c.len_utf8();
                    while let Some(&(j, d)) = chars.peek() {
                        if d.is_whitespace() || d == '(' || d == ')' {
                            break;
                        }
                        end = j + d.len_utf8();
                        chars.next();
                    }
                    let atom = Sx::Atom(text[start..end].to_lowercase(), line);
                    match stack.last_mut() {
                        Some((parent, _)) => parent.push(atom),
                        None => {
                            return Err(SceneError::Syntax {
                                line,
                                message: format!(
                                    "token '{}' outside any expression",
                                    &text[start..end]
                                ),
                            });
                        }
                    }
                }
            }
        }
    }
    if let Some((_, l)) = stack.last() {
        return Err(SceneError::Syntax {
            line: *l,
            message: "unclosed '('".into(),
        });
    }
    top.ok_or(SceneError::Syntax {
        line: 1,
        message: "empty file".into(),
    })
}

/// A region declared in `:regions`, stored under LIBERO's key `<target>_<name>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// The key, `<target>_<name>` (e.g. `kitchen_table_plate_init_region`, `wooden_cabinet_1_top_region`).
    pub key: String,
    /// The region's own name (`plate_init_region`, `top_region`).
    pub name: String,
    /// The workspace or instance the region belongs to.
    pub target: String,
    /// Line of the declaration.
    pub line: u32,
}

/// One `:init` or `:goal` atom, lower-cased, with its line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Atom {
    /// Predicate name and arguments, e.g. `["on", "plate_1", "kitchen_table_plate_init_region"]`.
    pub words: Vec<String>,
    /// Line in the BDDL file.
    pub line: u32,
}

/// What the symbolic world reads from a BDDL scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// `(problem NAME)`, lower-cased.
    pub problem: String,
    /// `(:language ...)` joined with spaces.
    pub language: String,
    /// Movable objects: instance → category, in file order.
    pub objects: Vec<(String, String)>,
    /// Fixtures: instance → category, in file order (workspaces included).
    pub fixtures: Vec<(String, String)>,
    /// Regions by key.
    pub regions: BTreeMap<String, Region>,
    /// `:init` atoms in file order.
    pub init: Vec<Atom>,
    /// `:goal` atoms (the conjunction, `and` stripped).
    pub goal: Vec<Atom>,
}

/// Workspace category names: regions that target them are placement zones on a table or the floor.
pub const WORKSPACES: [&str; 7] = [
    "main_table",
    "table",
    "kitchen_table",
    "living_room_table",
    "study_table",
    "coffee_table",
    "floor",
];

impl Scene {
    /// Reads the scene facts from BDDL text.
    ///
    /// # Errors
    /// [`SceneError`] naming the line for syntax errors and malformed clauses.
    pub fn parse(src: &str) -> Result<Scene, SceneError> {
        let top = tokenize(src)?;
        let items = top.list().unwrap_or(&[]);
        if items.first().and_then(Sx::atom) != Some("define") {
            return Err(SceneError::Syntax {
                line: top.line(),
                message: "top level must be (define ...)".into(),
            });
        }
        let mut scene = Scene::default();
        for clause in &items[1..] {
            let Some(parts) = clause.list() else {
                continue;
            };
            let Some(head) = parts.first().and_then(Sx::atom) else {
                continue;
            };
            let rest = &parts[1..];
            match head {
                "problem" => {
                    scene.problem = rest.first().and_then(Sx::atom).unwrap_or("").to_string();
                }
                ":language" => {
                    scene.language = rest
                        .iter()
                        .filter_map(Sx::atom)
                        .collect::<Vec<_>>()
                        .join(" ");
                }
                ":objects" => scene.objects = typed_list(rest, "object"),
                ":fixtures" => scene.fixtures = typed_list(rest, "fixture"),
                ":regions" => {
                    for r in rest {
                        let region = parse_region(r)?;
                        scene.regions.insert(region.key.clone(), region);
                    }
                }
                ":init" => scene.init = atoms(rest)?,
                ":goal" => {
                    let mut g = rest;
                    if let Some(Sx::List(inner, _)) = rest.first()
                        && inner.first().and_then(Sx::atom) == Some("and")
                    {
                        g = &inner[1..];
                    }
                    scene.goal = atoms(g)?;
                }
                _ => {}
            }
        }
        Ok(scene)
    }

    /// The category of an object or fixture instance.
    pub fn category(&self, name: &str) -> Option<&str> {
        self.objects
            .iter()
            .chain(&self.fixtures)
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.as_str())
    }

    /// Whether `name` is a movable object.
    pub fn is_object(&self, name: &str) -> bool {
        self.objects.iter().any(|(n, _)| n == name)
    }

    /// Whether `name` is a fixture instance.
    pub fn is_fixture(&self, name: &str) -> bool {
        self.fixtures.iter().any(|(n, _)| n == name)
    }

    /// The workspace of this scene (`kitchen_table`, ...), from the fixtures or the region targets.
    pub fn workspace(&self) -> Option<&str> {
        self.fixtures
            .iter()
            .map(|(_, c)| c.as_str())
            .chain(self.regions.values().map(|r| r.target.as_str()))
            .find(|c| WORKSPACES.contains(c))
    }

    /// The whole-table region key, `<workspace>_table_region` (it need not be declared).
    pub fn table_region(&self) -> Option<String> {
        self.workspace().map(|w| format!("{w}_table_region"))
    }
}

fn typed_list(items: &[Sx], default: &str) -> Vec<(String, String)> {
    let words: Vec<&str> = items.iter().filter_map(Sx::atom).collect();
    let mut out = Vec::new();
    let mut pending: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < words.len() {
        if words[i] == "-" && i + 1 < words.len() {
            for n in pending.drain(..) {
                out.push((n.to_string(), words[i + 1].to_string()));
            }
            i += 2;
        } else {
            pending.push(words[i]);
            i += 1;
        }
    }
    for n in pending {
        out.push((n.to_string(), default.to_string()));
    }
    out
}

fn parse_region(r: &Sx) -> Result<Region, SceneError> {
    let parts = r.list().ok_or(SceneError::Syntax {
        line: r.line(),
        message: "a region must be a list".into(),
    })?;
    let name = parts.first().and_then(Sx::atom).ok_or(SceneError::Syntax {
        line: r.line(),
        message: "a region needs a name".into(),
    })?;
    let target = parts[1..]
        .iter()
        .filter_map(Sx::list)
        .find(|l| l.first().and_then(Sx::atom) == Some(":target"))
        .and_then(|l| l.get(1).and_then(Sx::atom))
        .ok_or(SceneError::Syntax {
            line: r.line(),
            message: format!("region '{name}' has no (:target ...)"),
        })?;
    Ok(Region {
        key: format!("{target}_{name}"),
        name: name.to_string(),
        target: target.to_string(),
        line: r.line(),
    })
}

fn atoms(items: &[Sx]) -> Result<Vec<Atom>, SceneError> {
    items
        .iter()
        .map(|a| {
            let l = a.list().ok_or(SceneError::Syntax {
                line: a.line(),
                message: "expected an atom like (On a b)".into(),
            })?;
            let words: Option<Vec<String>> =
                l.iter().map(|w| w.atom().map(str::to_string)).collect();
            let words = words.filter(|w| !w.is_empty()).ok_or(SceneError::Syntax {
                line: a.line(),
                message: "atoms take plain names as arguments".into(),
            })?;
            Ok(Atom {
                words,
                line: a.line(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "(define (problem LIBERO_Kitchen_Tabletop_Manipulation)
  (:domain robosuite)
  (:language Put the bowl ; comment
     on the plate)
  (:regions
    (plate_init_region (:target kitchen_table) (:ranges ((0 0 0.1 0.1))))
    (top_region (:target wooden_cabinet_1)))
  (:fixtures kitchen_table - kitchen_table wooden_cabinet_1 - wooden_cabinet)
  (:objects akita_black_bowl_1 akita_black_bowl_2 - akita_black_bowl plate_1 - plate)
  (:init (On plate_1 kitchen_table_plate_init_region) (Open wooden_cabinet_1_top_region))
  (:goal (And (On akita_black_bowl_1 plate_1))))";

    #[test]
    fn reads_clauses() {
        let s = Scene::parse(SRC).unwrap();
        assert_eq!(s.problem, "libero_kitchen_tabletop_manipulation");
        assert_eq!(s.language, "put the bowl on the plate");
        assert_eq!(s.objects.len(), 3);
        assert_eq!(s.category("akita_black_bowl_2"), Some("akita_black_bowl"));
        assert!(s.regions.contains_key("wooden_cabinet_1_top_region"));
        assert_eq!(s.init[1].words, ["open", "wooden_cabinet_1_top_region"]);
        assert_eq!(s.init[1].line, 10);
        assert_eq!(s.goal.len(), 1);
        assert_eq!(s.workspace(), Some("kitchen_table"));
    }

    #[test]
    fn syntax_errors_name_the_line() {
        let e = Scene::parse("(define\n (problem x)\n (:init (On a b)").unwrap_err();
        assert!(e.to_string().contains("unclosed"), "{e}");
        let e = Scene::parse("(define (problem x)))").unwrap_err();
        assert!(e.to_string().contains("unbalanced"), "{e}");
    }
}
