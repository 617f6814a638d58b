//! Every category and object-region named by the 130 installed LIBERO tasks resolves in the catalog.

use std::collections::{BTreeMap, BTreeSet};

use cerebra_assets::{Catalog, CatalogEntry};
use cerebra_bddl::{CategoryRole, Vocabulary};

use crate::testutil::{Sexp, catalog, install, parse_sexp, typed_list};

struct Task {
    file: String,
    instances: Vec<(String, String)>,
    regions: Vec<(String, String)>,
}

fn tasks() -> Vec<Task> {
    let files = install().bddl_files().expect("listing the bddl files");
    assert_eq!(
        files.len(),
        130,
        "LIBERO ships 130 tasks; run setup/setup.sh again if some are missing"
    );
    files
        .iter()
        .map(|path| {
            let text = std::fs::read_to_string(path).expect("reading a bddl file");
            let root = parse_sexp(&text);
            let mut instances = Vec::new();
            for section in [":objects", ":fixtures"] {
                instances.extend(typed_list(root.clause(section).unwrap_or(&[])));
            }
            let regions = root
                .clause(":regions")
                .unwrap_or(&[])
                .iter()
                .filter_map(|r| {
                    let name = r.list().first()?.atom()?.to_owned();
                    let target = Sexp::List(r.list()[1..].to_vec());
                    let target = target.clause(":target")?.first()?.atom()?.to_owned();
                    Some((name, target))
                })
                .collect();
            Task {
                file: path.display().to_string(),
                instances,
                regions,
            }
        })
        .collect()
}

/// The category of a region target: its declared category, else the instance name without `_N`.
fn target_entry<'a>(catalog: &'a Catalog, task: &Task, target: &str) -> Option<&'a CatalogEntry> {
    if let Some((_, cat)) = task.instances.iter().find(|(name, _)| name == target) {
        return catalog.get(cat);
    }
    let stem = target
        .rsplit_once('_')
        .filter(|(_, n)| n.chars().all(|c| c.is_ascii_digit()))
        .map(|(s, _)| s);
    catalog.get(stem.unwrap_or(target))
}

#[test]
fn every_bddl_category_resolves() {
    let catalog = catalog();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for task in tasks() {
        assert!(
            !task.instances.is_empty(),
            "{}: no instances scanned",
            task.file
        );
        let mut in_file = BTreeSet::new();
        for (name, category) in &task.instances {
            let entry = catalog.get(category).unwrap_or_else(|| {
                panic!("{}: {name} - {category} is not in the catalog", task.file)
            });
            assert!(
                entry.is_available(),
                "{}: {category} has no assets",
                task.file
            );
            in_file.insert(category.clone());
        }
        for category in in_file {
            *seen.entry(category).or_default() += 1;
        }
    }
    // The number of files using each category, as docs/libero.md §3.1 measured.
    for (category, count) in [
        ("akita_black_bowl", 55),
        ("plate", 50),
        ("kitchen_table", 50),
        ("wooden_cabinet", 38),
        ("flat_stove", 34),
        ("table", 20),
        ("microwave", 6),
        ("yellow_book", 4),
    ] {
        assert_eq!(seen.get(category), Some(&count), "{category}");
    }
    assert_eq!(seen.len(), 26 + 12, "26 object and 12 fixture categories");
}

#[test]
fn workspaces_have_the_workspace_role() {
    let catalog = catalog();
    let workspaces: BTreeSet<&str> = [
        "table",
        "main_table",
        "kitchen_table",
        "living_room_table",
        "study_table",
        "coffee_table",
        "floor",
    ]
    .into();
    for task in tasks() {
        for (_, category) in &task.instances {
            let role = catalog.role(category);
            let expected = if workspaces.contains(category.as_str()) {
                CategoryRole::Workspace
            } else {
                CategoryRole::Model
            };
            assert_eq!(role, Some(expected), "{}: {category}", task.file);
        }
    }
    for w in workspaces {
        assert_eq!(catalog.role(w), Some(CategoryRole::Workspace), "{w}");
        assert_eq!(catalog.sites(w), Some(Vec::new()), "{w}");
    }
}

#[test]
fn every_object_region_is_a_site_of_its_target() {
    let catalog = catalog();
    let mut checked = 0;
    for task in tasks() {
        for (region, target) in &task.regions {
            let entry = target_entry(catalog, &task, target).unwrap_or_else(|| {
                panic!("{}: region {region} targets unknown {target}", task.file)
            });
            if entry.is_workspace() {
                continue;
            }
            let sites = catalog.sites(&entry.name).unwrap();
            assert!(
                sites.contains(region),
                "{}: region {region} on {target} ({}) is not a site; it has {sites:?}",
                task.file,
                entry.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 400, "only {checked} object regions checked");
}

#[test]
fn every_problem_class_has_a_workspace_that_the_file_declares() {
    let catalog = catalog();
    for path in install().bddl_files().unwrap() {
        let text = std::fs::read_to_string(&path).unwrap();
        let root = parse_sexp(&text);
        let problem = root
            .clause("problem")
            .and_then(|p| p.first()?.atom().map(str::to_owned));
        let problem = problem.unwrap_or_else(|| panic!("{}: no problem name", path.display()));
        let workspace = catalog
            .workspace_for_problem(&problem)
            .unwrap_or_else(|| panic!("{}: no workspace for {problem}", path.display()));
        let fixtures = typed_list(root.clause(":fixtures").unwrap_or(&[]));
        assert!(
            fixtures
                .iter()
                .any(|(_, cat)| catalog.get(cat).map(|e| &e.name) == Some(&workspace.name)),
            "{}: {problem} is built on {}, which the file does not declare",
            path.display(),
            workspace.name
        );
    }
}
