//! All 130 BDDL files LIBERO ships, read from the installed data (`setup/setup.sh` puts them under
//! `<root>/libero/bddl_files`): each parses, round-trips through the printer and validates clean.

use std::path::{Path, PathBuf};

use cerebra_bddl::{Case, Diagnostic, PrintOptions, Severity, parse, print, print_with, validate};

use crate::{spans, vocab::TestVocab};

/// The data root: `$CEREBRA_HOME`, else `$XDG_CACHE_HOME/cerebra`, else `~/.cache/cerebra`.
fn data_root() -> PathBuf {
    let nonempty = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(home) = nonempty("CEREBRA_HOME") {
        return PathBuf::from(home);
    }
    if let Some(cache) = nonempty("XDG_CACHE_HOME") {
        return PathBuf::from(cache).join("cerebra");
    }
    let home = nonempty("HOME").map(PathBuf::from).unwrap_or_default();
    home.join(".cache").join("cerebra")
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries =
        std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()));
    for entry in entries {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            collect(&path, out);
        } else if path.extension().is_some_and(|e| e == "bddl") {
            out.push(path);
        }
    }
}

/// The shipped files with their text, sorted by path. Fails (does not skip) when they are missing.
fn libero_files() -> Vec<(String, String)> {
    let dir = data_root().join("libero").join("bddl_files");
    assert!(
        dir.is_dir(),
        "LIBERO BDDL files not found at {}: run setup/setup.sh (or set CEREBRA_HOME to the data root)",
        dir.display()
    );
    let mut paths = Vec::new();
    collect(&dir, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
            let name = p.strip_prefix(&dir).unwrap_or(&p).display().to_string();
            (name, text)
        })
        .collect()
}

#[test]
fn there_are_130_files() {
    let files = libero_files();
    assert_eq!(files.len(), 130, "expected LIBERO's 130 BDDL files");
    let suites = [
        "libero_10/",
        "libero_90/",
        "libero_goal/",
        "libero_object/",
        "libero_spatial/",
    ];
    let counts: Vec<usize> = suites
        .iter()
        .map(|s| files.iter().filter(|(n, _)| n.starts_with(s)).count())
        .collect();
    assert_eq!(counts, [10, 90, 10, 10, 10]);
}

#[test]
fn all_parse_round_trip_and_have_true_spans() {
    let mut failures = Vec::new();
    for (name, src) in libero_files() {
        let problem = match parse(&src) {
            Ok(p) => p,
            Err(e) => {
                failures.push(Diagnostic::from(e).render(&name, Some(&src)));
                continue;
            }
        };
        if let Err(e) = spans::check(&src, &problem) {
            failures.push(format!("{name}: {e}"));
        }
        let printed = print(&problem);
        match parse(&printed) {
            Ok(again) if again == problem => {
                if print(&again) != printed {
                    failures.push(format!("{name}: printing is not a fixed point"));
                }
                if let Err(e) = spans::check(&printed, &again) {
                    failures.push(format!("{name} (printed): {e}"));
                }
            }
            Ok(_) => failures.push(format!("{name}: reparsed problem differs")),
            Err(e) => failures.push(format!(
                "{name}: printed text does not parse: {e}\n{printed}"
            )),
        }
        let lower = print_with(&problem, &PrintOptions::default().case(Case::Lower));
        if parse(&lower).ok().as_ref() != Some(&problem) {
            failures.push(format!("{name}: lower-case print does not round-trip"));
        }
        // The semantic content LIBERO reads survives: names are lower-cased, the instruction joined.
        assert_eq!(problem.name.name, problem.name.raw.to_lowercase());
        assert!(!problem.language_instruction().is_empty(), "{name}");
        assert!(problem.problem_class().is_some(), "{name}");
        assert!(problem.workspace().is_some(), "{name}");
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn all_validate_clean() {
    let mut failures = Vec::new();
    let mut warnings = 0;
    for (name, src) in libero_files() {
        let problem = parse(&src).expect("parses");
        for d in validate(&problem, &TestVocab) {
            match d.severity {
                Severity::Error => failures.push(d.render(&name, Some(&src))),
                // LIBERO's libero_goal files declare two regions on a bowl drainer that is not in
                // the scene; LIBERO skips them, and so this is a warning.
                Severity::Warning
                    if d.code == "undeclared-target" && name.starts_with("libero_goal/") =>
                {
                    warnings += 1;
                }
                Severity::Warning => failures.push(d.render(&name, Some(&src))),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} diagnostics:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert_eq!(
        warnings, 20,
        "two undeclared-target warnings in each libero_goal file"
    );
}

#[test]
fn clause_statistics_match_the_reference() {
    // Atom counts over the 130 files, as measured on LIBERO (docs/libero.md §1.1).
    let mut goal = std::collections::BTreeMap::<String, usize>::new();
    let mut init = std::collections::BTreeMap::<String, usize>::new();
    for (_, src) in libero_files() {
        let p = parse(&src).expect("parses");
        for a in p.goal_atoms() {
            *goal.entry(a.predicate.name.clone()).or_default() += 1;
        }
        for a in &p.init {
            *init.entry(a.predicate.name.clone()).or_default() += 1;
        }
        assert!(matches!(p.goal, Some(cerebra_bddl::Goal::And { .. })));
    }
    let goal: Vec<_> = goal.into_iter().collect();
    let init: Vec<_> = init.into_iter().collect();
    let s = |v: &[(String, usize)]| {
        v.iter()
            .map(|(k, n)| format!("{k} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    assert_eq!(
        s(&goal),
        "close 11, in 63, on 61, open 7, turnoff 1, turnon 8"
    );
    assert_eq!(s(&init), "close 3, in 1, on 647, open 22, turnon 3");
}
