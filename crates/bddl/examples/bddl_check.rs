//! Parses and validates BDDL files and prints the diagnostics, the way a command-line checker would.
//!
//! ```text
//! cargo run -p cerebra-bddl --example bddl_check -- path/to/task.bddl ...
//! ```
//!
//! Without the asset catalog this knows no categories: every category counts as a model with unknown
//! sites, except the workspace categories.

use std::process::ExitCode;

use cerebra_bddl::{CategoryRole, Diagnostic, Vocabulary, WORKSPACE_CATEGORIES, parse, validate};

/// Accepts every category.
struct Permissive;

impl Vocabulary for Permissive {
    fn role(&self, category: &str) -> Option<CategoryRole> {
        if WORKSPACE_CATEGORIES.contains(&category) {
            Some(CategoryRole::Workspace)
        } else if category == "object" || category == "fixture" {
            None
        } else {
            Some(CategoryRole::Model)
        }
    }

    fn sites(&self, _category: &str) -> Option<Vec<String>> {
        None
    }
}

fn main() -> ExitCode {
    let mut errors = 0;
    for path in std::env::args().skip(1) {
        let src = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{path}: error: cannot read: {e}");
                errors += 1;
                continue;
            }
        };
        let diagnostics: Vec<Diagnostic> = match parse(&src) {
            Ok(problem) => validate(&problem, &Permissive),
            Err(e) => vec![e.into()],
        };
        for d in &diagnostics {
            eprintln!("{}\n", d.render(&path, Some(&src)));
        }
        errors += diagnostics.iter().filter(|d| d.is_error()).count();
    }
    if errors > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
