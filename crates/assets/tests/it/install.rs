//! The installation the setup step made is complete and described by its manifest.

use crate::testutil::install;

#[test]
fn installation_is_complete() {
    let install = install();
    let report = install.check();
    assert!(report.is_complete(), "{}", report.render_text());
    assert!(report.render_text().contains("is complete"));
    assert!(install.mujoco_library().is_file());
    assert!(install.init_dir().join("libero_10").is_dir());
}

#[test]
fn manifest_lists_the_pinned_packages() {
    let manifest = install().manifest().expect("manifest.json parses");
    assert_eq!(manifest.schema, "cerebra.install/1");
    assert_eq!(
        manifest.package("mujoco").map(|p| p.version.as_str()),
        Some("3.17.0")
    );
    assert_eq!(
        manifest.package("robosuite").map(|p| p.version.as_str()),
        Some("1.4.1")
    );
    assert_eq!(
        manifest.package("hf-libero").map(|p| p.version.as_str()),
        Some("0.1.4")
    );
    for i in 1..=5 {
        assert!(
            manifest
                .package(&format!("libero-pro-benchmark-assets-{i}"))
                .is_some(),
            "asset pack {i}"
        );
    }
    for p in &manifest.packages {
        assert_eq!(p.sha256.len(), 64, "{}", p.name);
    }
}
