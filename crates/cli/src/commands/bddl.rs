//! `cerebra bddl check|fmt`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use cerebra_bddl::Diagnostic;

use crate::commands::assets::load_catalog;
use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// BDDL subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// Parse and validate files against LIBERO's rules and the asset catalog
    /// (exit 0 clean, 1 problems found, 2 could not run).
    Check {
        /// BDDL files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
        /// Treat warnings as problems (exit 1).
        #[arg(long)]
        deny_warnings: bool,
    },
    /// Print a file in canonical layout to stdout.
    Fmt {
        /// The BDDL file.
        file: PathBuf,
    },
}

/// The check result of one file, as written by `--output-format json`.
#[derive(Debug, Serialize)]
struct FileReport {
    file: String,
    /// Set when the file could not be read at all.
    read_error: Option<String>,
    diagnostics: Vec<Diagnostic>,
}

/// Runs a BDDL subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    match cmd {
        Cmd::Check {
            files,
            output_format,
            deny_warnings,
        } => check(&files, output_format, deny_warnings),
        Cmd::Fmt { file } => fmt(&file),
    }
}

fn check(files: &[PathBuf], format: OutputFormat, deny_warnings: bool) -> anyhow::Result<Status> {
    let catalog = load_catalog()?;
    let mut reports = Vec::new();
    let mut text = String::new();
    for path in files {
        let name = path.display().to_string();
        let report = match std::fs::read_to_string(path) {
            Err(e) => FileReport {
                file: name,
                read_error: Some(e.to_string()),
                diagnostics: Vec::new(),
            },
            Ok(src) => {
                let diagnostics = match cerebra_bddl::parse(&src) {
                    Err(e) => vec![e.to_diagnostic()],
                    Ok(problem) => cerebra_bddl::validate(&problem, &catalog),
                };
                for d in &diagnostics {
                    text.push_str(&d.render(&name, Some(&src)));
                    text.push('\n');
                }
                FileReport {
                    file: name,
                    read_error: None,
                    diagnostics,
                }
            }
        };
        if let Some(e) = &report.read_error {
            text.push_str(&format!(
                "{}: error: could not read the file: {e}\n",
                report.file
            ));
        }
        reports.push(report);
    }
    let unreadable = reports.iter().filter(|r| r.read_error.is_some()).count();
    let errors: usize = reports
        .iter()
        .map(|r| r.diagnostics.iter().filter(|d| d.is_error()).count())
        .sum();
    let warnings: usize = reports
        .iter()
        .map(|r| r.diagnostics.iter().filter(|d| !d.is_error()).count())
        .sum();
    let clean = reports
        .iter()
        .filter(|r| r.read_error.is_none() && r.diagnostics.is_empty())
        .count();
    match format {
        OutputFormat::Json => print_json(&serde_json::json!({
            "schema": "cerebra.bddl-check/1",
            "files": reports,
            "summary": {"files": reports.len(), "clean": clean, "errors": errors, "warnings": warnings, "unreadable": unreadable},
        }))?,
        OutputFormat::Text => {
            text.push_str(&format!(
                "{} file(s) checked: {clean} clean, {errors} error(s), {warnings} warning(s){}\n",
                reports.len(),
                if unreadable > 0 {
                    format!(", {unreadable} unreadable")
                } else {
                    String::new()
                }
            ));
            print_stdout(&text)?;
        }
    }
    Ok(if unreadable > 0 {
        anyhow::bail!("{unreadable} file(s) could not be read")
    } else if errors > 0 || (deny_warnings && warnings > 0) {
        Status::Failure
    } else {
        Status::Success
    })
}

fn fmt(path: &Path) -> anyhow::Result<Status> {
    let name = path.display().to_string();
    let src = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("could not read {name:?}: {e}"))?;
    match cerebra_bddl::parse(&src) {
        Ok(problem) => {
            print_stdout(&cerebra_bddl::print(&problem))?;
            Ok(Status::Success)
        }
        Err(e) => {
            anyhow::bail!("{}", e.to_diagnostic().render(&name, Some(&src)))
        }
    }
}
