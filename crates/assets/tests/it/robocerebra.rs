//! RoboCerebra's hard-coded lists resolve in the catalog.

use cerebra_assets::robocerebra::{
    COMMON_CHECK_INSIDE_REGIONS, MOVABLE_OBJECT_LIST, SCENE_FIXTURES,
};

use crate::testutil::catalog;

#[test]
fn movable_object_list_resolves() {
    let catalog = catalog();
    assert_eq!(MOVABLE_OBJECT_LIST.len(), 30);
    for name in MOVABLE_OBJECT_LIST {
        let e = catalog
            .get(name)
            .unwrap_or_else(|| panic!("{name} is not in the catalog"));
        assert!(e.is_available(), "{name} has no assets");
        assert!(e.robocerebra_movable, "{name}");
    }
    let flagged = catalog
        .entries()
        .iter()
        .filter(|e| e.robocerebra_movable)
        .count();
    assert_eq!(flagged, 30);
}

#[test]
fn check_inside_regions_are_sites() {
    let catalog = catalog();
    for (category, site) in COMMON_CHECK_INSIDE_REGIONS {
        let e = catalog
            .get(category)
            .unwrap_or_else(|| panic!("{category} is not in the catalog"));
        assert!(e.site(site).is_some(), "{category} has no site {site}");
    }
}

#[test]
fn scene_fixtures_resolve() {
    let catalog = catalog();
    for name in SCENE_FIXTURES {
        let e = catalog
            .get(name)
            .unwrap_or_else(|| panic!("{name} is not in the catalog"));
        assert!(e.is_available() && !e.sites.is_empty(), "{name}");
    }
}
