//! Deliberately broken files under `tests/broken/`. The first line of each states what must be
//! reported: `; expect: LINE:COL: MESSAGE` for an error (the first error in the file, from the parser
//! or else from the validator) or `; expect-warning: LINE:COL: MESSAGE` for a warning in a file with no
//! errors.

use std::path::PathBuf;

use cerebra_bddl::{Diagnostic, Severity, parse, validate};

use crate::vocab::TestVocab;

struct Case {
    name: String,
    src: String,
    severity: Severity,
    expected: String,
}

fn cases() -> Vec<Case> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("broken");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/broken exists")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "bddl"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let src = std::fs::read_to_string(&p).expect("readable");
            let first = src.lines().next().unwrap_or("");
            let (severity, expected) = if let Some(rest) = first.strip_prefix("; expect: ") {
                (Severity::Error, rest)
            } else if let Some(rest) = first.strip_prefix("; expect-warning: ") {
                (Severity::Warning, rest)
            } else {
                panic!("{name}: the first line must be `; expect: LINE:COL: MESSAGE`");
            };
            let expected = expected.to_string();
            Case {
                name,
                src,
                severity,
                expected,
            }
        })
        .collect()
}

fn short(d: &Diagnostic) -> String {
    format!("{}:{}: {}", d.span.line, d.span.col, d.message)
}

/// All diagnostics for a file: the parse error alone, or the validator's list.
fn diagnose(src: &str) -> Vec<Diagnostic> {
    match parse(src) {
        Err(e) => vec![e.into()],
        Ok(p) => validate(&p, &TestVocab),
    }
}

#[test]
fn there_are_enough_broken_files() {
    let cases = cases();
    assert!(cases.len() >= 20, "only {} broken files", cases.len());
    let parse_errors = cases.iter().filter(|c| parse(&c.src).is_err()).count();
    assert!(parse_errors >= 10, "{parse_errors} parse errors");
    assert!(cases.len() - parse_errors >= 10, "too few validation cases");
}

#[test]
fn each_reports_what_it_expects() {
    let mut failures = Vec::new();
    for case in cases() {
        let diagnostics = diagnose(&case.src);
        let errors: Vec<&Diagnostic> = diagnostics.iter().filter(|d| d.is_error()).collect();
        let got = match case.severity {
            Severity::Error => errors.first().map(|d| short(d)),
            Severity::Warning if !errors.is_empty() => {
                Some(format!("unexpected error {}", short(errors[0])))
            }
            Severity::Warning => diagnostics
                .iter()
                .map(short)
                .find(|s| *s == case.expected)
                .or_else(|| diagnostics.first().map(short)),
        };
        if got.as_deref() != Some(case.expected.as_str()) {
            failures.push(format!(
                "{}: expected {:?}, got {:?}",
                case.name, case.expected, got
            ));
        }
        // Every diagnostic renders with a caret on the right line and carries a hint or a clear message.
        for d in &diagnostics {
            let rendered = d.render(&case.name, Some(&case.src));
            let line = case.src.lines().nth(d.span.line as usize - 1).unwrap_or("");
            assert!(rendered.contains(line), "{rendered}");
            assert!(!d.message.ends_with('.'), "{}", d.message);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn base_file_is_clean() {
    // The broken files are all one small change away from a clean file.
    let case = cases()
        .into_iter()
        .find(|c| c.name == "unknown_predicate.bddl")
        .expect("exists");
    let fixed = case.src.replacen("(onn ", "(On ", 1);
    let diagnostics = diagnose(&fixed);
    assert!(diagnostics.is_empty(), "{diagnostics:?}");
}
