//! Every file the catalog claims exists, parses, and has the files it references.

use std::path::Path;

use crate::testutil::catalog;

#[test]
fn every_claimed_file_exists_and_parses() {
    let catalog = catalog();
    for e in catalog.entries() {
        let Some(path) = catalog.file_path(e) else {
            continue;
        };
        assert!(
            path.is_file(),
            "{}: {} is missing; run setup/setup.sh",
            e.name,
            path.display()
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|err| panic!("{}: {err}", path.display()));
        assert_eq!(
            doc.root_element().tag_name().name(),
            "mujoco",
            "{}",
            path.display()
        );
        if !e.is_workspace() {
            assert!(e.model_name.is_some(), "{}", e.name);
        }
    }
}

/// robosuite resolves an object's `file=` attributes against the XML's own folder.
#[test]
fn every_referenced_mesh_and_texture_exists() {
    let catalog = catalog();
    let mut checked = 0;
    for e in catalog.entries().iter().filter(|e| !e.is_workspace()) {
        let Some(path) = catalog.file_path(e) else {
            continue;
        };
        let folder = path.parent().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        for node in doc
            .descendants()
            .filter(|n| n.has_tag_name("mesh") || n.has_tag_name("texture"))
        {
            let Some(file) = node.attribute("file") else {
                continue;
            };
            let target = folder.join(file);
            assert!(
                is_real_file(&target),
                "{}: {} references missing {}",
                e.name,
                path.display(),
                target.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} references checked");
}

/// A real file, not a Git LFS pointer left by a partial copy.
fn is_real_file(path: &Path) -> bool {
    let Ok(meta) = std::fs::metadata(path) else {
        return false;
    };
    if !meta.is_file() {
        return false;
    }
    if meta.len() < 200 {
        let head = std::fs::read(path).unwrap_or_default();
        return !head.starts_with(b"version https://git-lfs");
    }
    true
}

#[test]
fn scene_files_exist_for_every_workspace() {
    let catalog = catalog();
    for w in catalog.entries().iter().filter(|e| e.is_workspace()) {
        let path = catalog.file_path(w).unwrap();
        assert!(
            path.starts_with(catalog.assets_dir().join("scenes")),
            "{}",
            path.display()
        );
        assert!(path.is_file(), "{}", path.display());
        assert_eq!(w.problem_classes.len(), 1, "{}", w.name);
    }
}
