//! `cerebra task check|import|export|starter`.

use std::path::{Path, PathBuf};

use cerebra_world::{TaskType, case_folder};
use serde_json::json;

use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Task subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// Check task folders and RoboCerebraBench case folders (exit 0 clean, 1 problems found).
    Check {
        /// Task or case folders, or folders containing them.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
    /// Import RoboCerebraBench case folders as Cerebra task folders.
    Import {
        /// Case folders (or folders containing them).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write `<Type>/<id>/`.
        #[arg(long)]
        out: PathBuf,
        /// Task type when neither a sidecar nor the parent folder name says it.
        #[arg(long)]
        task_type: Option<String>,
    },
    /// Export Cerebra tasks as RoboCerebraBench case folders.
    Export {
        /// Task folders (or folders containing them).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write `<Type>/<id>/`.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the built-in starter suite (three tasks per type).
    Starter {
        /// Destination.
        #[arg(long, default_value = "suite/starter")]
        out: PathBuf,
        /// Compare with what is there instead of writing (exit 1 on a difference).
        #[arg(long)]
        check: bool,
    },
}

fn expand(dirs: &[PathBuf]) -> Vec<PathBuf> {
    dirs.iter()
        .flat_map(|d| {
            let found = cerebra_world::discover(d);
            if found.is_empty() {
                vec![d.clone()]
            } else {
                found
            }
        })
        .collect()
}

/// Runs a task subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    match cmd {
        Cmd::Check {
            dirs,
            output_format,
        } => check(&dirs, output_format),
        Cmd::Import {
            dirs,
            out,
            task_type,
        } => {
            let ty = match task_type {
                Some(t) => Some(
                    TaskType::parse(&t)
                        .ok_or_else(|| anyhow::anyhow!("unknown task type '{t}'"))?,
                ),
                None => None,
            };
            let mut lines = String::new();
            let mut n = 0;
            for d in expand(&dirs) {
                let imp = case_folder::import(&d, ty)?;
                for w in &imp.warnings {
                    eprintln!("warning: {w}");
                }
                let t = imp.task;
                let mut spec_task = t.clone();
                spec_task.spec.scene = "scene.bddl".into();
                let dest = out.join(t.spec.task_type.dir_name()).join(&t.spec.id);
                spec_task.save(&dest)?;
                lines.push_str(&format!(
                    "{} -> {}: anchors from {}\n",
                    d.display(),
                    dest.display(),
                    t.anchor_source()
                ));
                n += 1;
            }
            print_stdout(&format!(
                "{lines}imported {n} case folder(s) into {}\n",
                out.display()
            ))?;
            Ok(Status::Success)
        }
        Cmd::Export { dirs, out } => {
            let mut n = 0;
            for d in expand(&dirs) {
                let t = cerebra_world::load_any(&d)?;
                case_folder::export(&t, &out.join(t.spec.task_type.dir_name()).join(&t.spec.id))?;
                n += 1;
            }
            print_stdout(&format!("exported {n} task(s) into {}\n", out.display()))?;
            Ok(Status::Success)
        }
        Cmd::Starter { out, check } => starter(&out, check),
    }
}

/// One checked folder.
struct CheckRow {
    dir: PathBuf,
    id: String,
    problems: Vec<cerebra_world::TaskError>,
    warnings: Vec<cerebra_world::TaskError>,
    /// Where its anchor states come from (when it loaded).
    anchors: Option<cerebra_world::AnchorSource>,
}

fn check(dirs: &[PathBuf], format: OutputFormat) -> anyhow::Result<Status> {
    let mut rows = Vec::new();
    let mut bad = 0;
    // The asset catalog validates the scenes' categories and sites when the data is installed.
    let catalog = super::assets::load_catalog().ok();
    if catalog.is_none() {
        eprintln!("note: no asset catalog installed; BDDL categories and sites are not checked");
    }
    let vocab = catalog.as_ref().map(|c| c as &dyn cerebra_bddl::Vocabulary);
    // A goal's undeclared site must be a site of its object's class, or RC's lookup fails.
    let sites = |t: &cerebra_world::Task| -> Vec<cerebra_world::TaskError> {
        let Some(v) = vocab else { return Vec::new() };
        t.implied_regions()
            .into_iter()
            .filter_map(|(region, owner)| {
                let category = t.info.categories.get(owner)?;
                let have = v.sites(category)?;
                let site = region.strip_prefix(owner)?.trim_start_matches('_');
                (!have.iter().any(|s| s == site)).then(|| {
                    cerebra_world::TaskError::new(
                        t.dir.join("goal.json"),
                        format!(
                            "a goal names '{region}', but '{category}' has no site '{site}' (its \
                             sites: {})",
                            have.join(", ")
                        ),
                    )
                })
            })
            .collect()
    };
    let full = |t: &cerebra_world::Task| {
        let mut p = t.check_bddl(vocab);
        p.extend(sites(t));
        p.extend(t.check());
        p
    };
    // Old list-format goals carry RC's index attribution: a plan that does not replay against
    // it is reported, not refused (the released evaluator runs such a case).
    let listed = |t: &cerebra_world::Task| {
        let mut p = t.check_bddl(vocab);
        p.extend(sites(t));
        p.extend(t.check_names());
        (p, t.check_plan().into_iter().collect::<Vec<_>>())
    };
    for d in expand(dirs) {
        let loaded = if d.join("task.json").is_file() {
            cerebra_world::Task::load(&d).map(|t| (t, vec![], false))
        } else {
            case_folder::import(&d, None).map(|i| {
                let index_steps = i.index_steps;
                (i.task, i.warnings, index_steps)
            })
        };
        let row = match loaded {
            Ok((t, mut warnings, index_steps)) => CheckRow {
                id: t.spec.id.clone(),
                problems: if index_steps {
                    let (p, plan) = listed(&t);
                    warnings.extend(plan);
                    p
                } else {
                    full(&t)
                },
                warnings,
                anchors: Some(t.anchor_source()),
                dir: d,
            },
            Err(e) => CheckRow {
                id: String::new(),
                problems: vec![e],
                warnings: vec![],
                anchors: None,
                dir: d,
            },
        };
        if !row.problems.is_empty() {
            bad += 1;
        }
        rows.push(row);
    }
    match format {
        OutputFormat::Json => print_json(&json!({
            "schema": "cerebra.task-check/1",
            "tasks": rows.iter().map(|r| json!({
                "path": r.dir.display().to_string(), "id": r.id, "ok": r.problems.is_empty(),
                "anchors": r.anchors,
                "problems": r.problems.iter().map(|e| json!({"file": e.path.display().to_string(), "line": e.line, "message": e.message})).collect::<Vec<_>>(),
                "warnings": r.warnings.iter().map(|e| e.to_string()).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        }))?,
        OutputFormat::Text => {
            let mut s = String::new();
            for r in &rows {
                if r.problems.is_empty() {
                    s.push_str(&format!("ok    {} ({})\n", r.dir.display(), r.id));
                } else {
                    s.push_str(&format!("FAIL  {}\n", r.dir.display()));
                }
                if let Some(a) = &r.anchors {
                    s.push_str(&format!("  anchors: {a}\n"));
                }
                for e in &r.problems {
                    s.push_str(&format!("  error: {e}\n"));
                }
                for e in &r.warnings {
                    s.push_str(&format!("  warning: {e}\n"));
                }
            }
            s.push_str(&format!("{} task(s), {bad} with problems\n", rows.len()));
            print_stdout(&s)?;
        }
    }
    Ok(if bad > 0 {
        Status::Failure
    } else {
        Status::Success
    })
}

fn starter(out: &Path, check: bool) -> anyhow::Result<Status> {
    if !check {
        let n = cerebra_bench::starter::write_starter(out).map_err(anyhow::Error::msg)?;
        print_stdout(&format!("wrote {n} starter tasks into {}\n", out.display()))?;
        return Ok(Status::Success);
    }
    let tmp = std::env::temp_dir().join(format!("cerebra-starter-{}", std::process::id()));
    cerebra_bench::starter::write_starter(&tmp).map_err(anyhow::Error::msg)?;
    let mut diffs = Vec::new();
    for d in cerebra_world::discover(&tmp) {
        let rel = d.strip_prefix(&tmp).unwrap_or(&d);
        for f in ["task.json", "scene.bddl"] {
            let a = std::fs::read(d.join(f)).ok();
            let b = std::fs::read(out.join(rel).join(f)).ok();
            if a != b {
                diffs.push(rel.join(f).display().to_string());
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    if diffs.is_empty() {
        print_stdout(&format!("{} matches the generator\n", out.display()))?;
        Ok(Status::Success)
    } else {
        print_stdout(&format!(
            "differs from the generator: {}\n",
            diffs.join(", ")
        ))?;
        Ok(Status::Failure)
    }
}
