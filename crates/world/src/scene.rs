//! The facts of a BDDL scene the symbolic world needs: objects, fixtures, regions and `:init` atoms.
//!
//! The file is read by `cerebra-bddl`'s parser (the one BDDL reader of the workspace: strict,
//! case-folded as LIBERO's `scan_tokens`, errors at line and column with a hint); this module keeps
//! only the clauses the symbolic backend uses, with the line of every atom so that later errors can
//! point at it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::SceneError;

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
pub use cerebra_bddl::WORKSPACE_CATEGORIES as WORKSPACES;

impl Scene {
    /// Reads the scene facts from BDDL text.
    ///
    /// # Errors
    /// [`SceneError::Syntax`] with the line, column and hint of the first problem the parser finds.
    pub fn parse(src: &str) -> Result<Scene, SceneError> {
        let p = cerebra_bddl::parse(src).map_err(|e| SceneError::Syntax {
            line: e.span.line,
            col: e.span.col,
            message: e.message,
            hint: e.hint,
        })?;
        Ok(Scene::from_problem(&p))
    }

    /// The scene facts of a parsed problem.
    pub fn from_problem(p: &cerebra_bddl::Problem) -> Scene {
        let instances = |it: &mut dyn Iterator<Item = cerebra_bddl::Instance<'_>>| {
            it.map(|i| (i.name.name.clone(), i.category.to_string()))
                .collect()
        };
        let atom = |a: &cerebra_bddl::Atom| Atom {
            words: std::iter::once(&a.predicate)
                .chain(&a.args)
                .map(|w| w.name.clone())
                .collect(),
            line: a.span.line,
        };
        Scene {
            problem: p.name.name.clone(),
            language: p.language_instruction(),
            objects: instances(&mut p.objects()),
            fixtures: instances(&mut p.fixtures()),
            regions: p
                .regions
                .iter()
                .map(|r| {
                    let key = p.region_key(r);
                    let region = Region {
                        key: key.clone(),
                        name: r.name.name.clone(),
                        target: r.target.name.clone(),
                        line: r.span.line,
                    };
                    (key, region)
                })
                .collect(),
            init: p.init.iter().map(atom).collect(),
            goal: p.goal_atoms().iter().map(atom).collect(),
        }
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
        assert!(e.to_string().starts_with("line 3, column 2:"), "{e}");
        let e = Scene::parse("(define (problem x)))").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("line 1, column 21: unexpected \")\""),
            "{e}"
        );
        let e = Scene::parse("(define (problem x)\n  (:objects a -))").unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 2, column 15: \"-\" with no type (hint: write `name - category`, e.g. `plate_1 - plate`)"
        );
    }
}
