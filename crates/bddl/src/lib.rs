//! LIBERO BDDL: parser, printer and validator, with source spans.
//!
//! # Brief overview
//!
//! - [`parse`] reads one `.bddl` text into a [`Problem`], a typed syntax tree in which every node that
//!   can be wrong carries a [`Span`] (byte range, 1-based line and column). It never panics; on bad
//!   input it returns the first [`ParseError`], with a message and a hint.
//! - [`print()`] writes a [`Problem`] back in a canonical layout close to LIBERO's own files. Parsing the
//!   printed text gives an equal `Problem` (`PartialEq` ignores spans and spelling).
//! - [`validate`] checks meaning against LIBERO's rules and a [`Vocabulary`] of categories (which the
//!   asset catalog implements) and returns [`Diagnostic`]s, each an error or a warning ([`Severity`]).
//!
//! BDDL is case-insensitive: LIBERO lower-cases the whole file. Every [`Ident`] holds the lower-cased
//! `name` (used for all comparisons) and the `raw` text (written back by the printer).
//!
//! The tree: a [`Problem`] holds its name, `:domain`, `:requirements`, [`Language`], [`Region`]s
//! (with [`Rect`] ranges, [`YawRange`]s and an [`Rgba`]), `:fixtures` and `:objects` as typed-list
//! [`Declaration`]s, `:obj_of_interest`, `:init` [`Atom`]s, a [`Goal`], and any [`UnknownClause`]s
//! (kept so that files round-trip). Helpers give what scene builders need: [`Problem::problem_class`],
//! [`Problem::workspace`], [`Problem::region_key`], and [`Problem::fixtures`] / [`Problem::objects`],
//! which yield [`Instance`]s in file order (the order that fixes MuJoCo's qpos layout).
//!
//! ```
//! use cerebra_bddl::{parse, print, validate, CategoryRole, Vocabulary};
//!
//! let src = "(define (problem LIBERO_Tabletop_Manipulation)
//!   (:domain robosuite)
//!   (:language Put the bowl on the plate)
//!   (:regions
//!     (bowl_region (:target main_table) (:ranges ((-0.1 -0.1 0.0 0.0))))
//!     (plate_region (:target main_table) (:ranges ((0.1 0.1 0.2 0.2)))))
//!   (:fixtures main_table - table)
//!   (:objects bowl_1 - akita_black_bowl plate_1 - plate)
//!   (:obj_of_interest bowl_1 plate_1)
//!   (:init (On bowl_1 main_table_bowl_region) (On plate_1 main_table_plate_region))
//!   (:goal (And (On bowl_1 plate_1))))";
//! let problem = parse(src)?;
//! assert_eq!(problem.objects().count(), 2);
//! assert_eq!(problem.workspace().unwrap().name.as_str(), "main_table");
//!
//! // Round trip: printing and parsing again gives the same problem.
//! assert_eq!(parse(&print(&problem))?, problem);
//!
//! // Validation against a vocabulary of categories.
//! struct Tiny;
//! impl Vocabulary for Tiny {
//!     fn role(&self, category: &str) -> Option<CategoryRole> {
//!         match category {
//!             "table" => Some(CategoryRole::Workspace),
//!             "akita_black_bowl" | "plate" => Some(CategoryRole::Model),
//!             _ => None,
//!         }
//!     }
//!     fn sites(&self, _category: &str) -> Option<Vec<String>> {
//!         Some(Vec::new())
//!     }
//! }
//! let diagnostics = validate(&problem, &Tiny);
//! assert!(diagnostics.iter().all(|d| !d.is_error()), "{diagnostics:?}");
//!
//! // Errors point at the exact place.
//! let err = parse("(define (problem x)\n  (:objects a -))").unwrap_err();
//! assert_eq!(err.to_string(), "2:15: \"-\" with no type");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Where parsing is stricter than LIBERO
//!
//! LIBERO's reader accepts some text that later crashes or silently loses data; [`parse`] rejects it
//! with a located error instead: a clause given twice, a region without `:target`, `-` with no type
//! or no names before it, a `:ranges` or `:rgba` value that Python's `float()` would reject (only
//! `:yaw_rotation` accepts expressions such as `-pi/2`), a yaw pair that is not two values, lists
//! inside atoms (`(not ...)`), `or`/`not` goals, and a `:goal` with more than one expression. Lists
//! may nest at most 64 deep. Comments are not kept, so the printer drops them.
//!
//! # What this crate does not do
//!
//! It knows no simulator and no asset files: whether a category has a model, and which sites it
//! provides, comes through [`Vocabulary`]. It does not evaluate predicates or sample placements.

mod ast;
mod diagnostic;
mod lexer;
mod number;
mod parser;
mod printer;
mod span;
mod validate;
mod vocabulary;

pub use ast::{
    Atom, ClauseKind, Declaration, Goal, Ident, Instance, InstanceKind, Language, Number, Problem,
    ProblemClass, Rect, Region, Rgba, SExpr, UnknownClause, WORKSPACE_CATEGORIES, WORKSPACE_NAMES,
    YawRange,
};
pub use diagnostic::{Diagnostic, ParseError, Severity};
pub use parser::parse;
pub use printer::{Case, PrintOptions, print, print_with};
pub use span::Span;
pub use validate::{PREDICATES, did_you_mean, validate};
pub use vocabulary::{CategoryRole, Vocabulary};
