//! Catalog facts checked against docs/libero.md §2.3 and §3.1.

use cerebra_assets::{
    Affordance, Articulation, AssetKind, Axis, Cmp, JointTest, JointType, Rotation, Section,
    SiteType,
};
use cerebra_bddl::Vocabulary;

use crate::testutil::catalog;

/// name, type, range, axis
type JointRow = (String, JointType, Option<[f64; 2]>, [f64; 3]);

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn size_and_families() {
    let catalog = catalog();
    assert_eq!(catalog.len(), 55);
    let count = |k: AssetKind| catalog.entries().iter().filter(|e| e.kind == k).count();
    assert_eq!(count(AssetKind::Hope), 17);
    assert_eq!(count(AssetKind::Scanned), 7);
    assert_eq!(count(AssetKind::Turbosquid), 15);
    assert_eq!(count(AssetKind::Articulated), 10);
    assert_eq!(count(AssetKind::Workspace), 6);
}

#[test]
fn region_sites_liberos_regions_reference() {
    let catalog = catalog();
    for (category, sites) in [
        (
            "wooden_cabinet",
            &["top_side", "top_region", "middle_region", "bottom_region"][..],
        ),
        (
            "white_cabinet",
            &["top_side", "top_region", "middle_region", "bottom_region"],
        ),
        ("flat_stove", &["cook_region", "burner"]),
        ("microwave", &["top_side", "heating_region"]),
        ("basket", &["contain_region"]),
        ("wooden_tray", &["contain_region"]),
        (
            "desk_caddy",
            &[
                "left_contain_region",
                "right_contain_region",
                "back_contain_region",
                "front_contain_region",
            ],
        ),
        ("wine_rack", &["top_region"]),
        (
            "wooden_two_layer_shelf",
            &["top_side", "top_region", "bottom_region"],
        ),
        (
            "short_fridge",
            &["upper_region", "middle_region", "lower_region"],
        ),
        (
            "short_cabinet",
            &["top_region", "middle_region", "bottom_region"],
        ),
        ("bowl_drainer", &["left_region", "right_region"]),
        (
            "white_storage_box",
            &["top_side", "bottom_side", "left_side", "right_side"],
        ),
        (
            "wooden_shelf",
            &["top_side", "top_region", "middle_region", "bottom_region"],
        ),
        ("dining_set_group", &["center_region"]),
    ] {
        let mut got = catalog
            .sites(category)
            .unwrap_or_else(|| panic!("{category} unknown"));
        got.sort();
        let mut want: Vec<String> = sites.iter().map(|s| (*s).to_owned()).collect();
        want.sort();
        assert_eq!(got, want, "{category}");
    }
    // Placement sites are metadata, never regions.
    for e in catalog.entries() {
        for s in &e.sites {
            assert!(
                !["bottom_site", "top_site", "horizontal_radius_site"].contains(&s.name.as_str()),
                "{}",
                e.name
            );
        }
    }
}

#[test]
fn site_geometry_matches_the_reference() {
    let catalog = catalog();
    let size = |cat: &str, site: &str| catalog.get(cat).unwrap().site(site).unwrap().size.clone();
    let near =
        |got: Vec<f64>, want: [f64; 3]| got.iter().zip(want).all(|(g, w)| close(*g, w, 6e-4));
    assert!(near(
        size("wooden_cabinet", "top_side"),
        [0.125, 0.094, 0.0015]
    ));
    assert!(near(
        size("wooden_cabinet", "middle_region"),
        [0.0299, 0.0756, 0.1022]
    ));
    assert!(near(
        size("flat_stove", "cook_region"),
        [0.075, 0.075, 0.0025]
    ));
    assert!(near(size("microwave", "top_side"), [0.12, 0.0835, 0.005]));
    assert!(near(
        size("microwave", "heating_region"),
        [0.12, 0.0835, 0.08]
    ));
    assert!(near(
        size("basket", "contain_region"),
        [0.061, 0.061, 0.069]
    ));
    assert!(near(
        size("wine_rack", "top_region"),
        [0.101, 0.022, 0.0025]
    ));
    let cabinet = catalog.get("wooden_cabinet").unwrap();
    let top = cabinet.site("top_region").unwrap();
    assert_eq!(top.site_type, SiteType::Box);
    assert!(close(top.pos[2], 0.186, 1e-3));
    let w = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        top.quat_wxyz
            .iter()
            .zip([w, 0.0, w, 0.0])
            .all(|(g, e)| close(*g, e, 1e-5))
    );
    // Drawer regions move with their drawer; the top surface does not.
    assert_eq!(top.joints, vec!["top_level".to_owned()]);
    assert_eq!(
        cabinet.site("middle_region").unwrap().joints,
        vec!["middle_level".to_owned()]
    );
    assert!(cabinet.site("top_side").unwrap().joints.is_empty());
    for (cat, site) in [
        ("flat_stove", "cook_region"),
        ("microwave", "heating_region"),
        ("basket", "contain_region"),
    ] {
        assert!(
            catalog
                .get(cat)
                .unwrap()
                .site(site)
                .unwrap()
                .joints
                .is_empty(),
            "{cat} {site}"
        );
    }
    // Object-frame heights order the drawers and shelves (bodies above them are rotated and offset).
    let z = |cat: &str, site: &str| catalog.get(cat).unwrap().site(site).unwrap().pos_in_object[2];
    assert!(close(z("wooden_cabinet", "top_region"), 0.186, 1e-3));
    assert!(close(z("wooden_cabinet", "top_side"), 0.2215, 1e-3));
    assert!(z("short_cabinet", "top_region") > z("short_cabinet", "middle_region"));
    assert!(z("short_cabinet", "middle_region") > z("short_cabinet", "bottom_region"));
    assert!(z("short_fridge", "upper_region") > z("short_fridge", "middle_region"));
    assert!(z("short_fridge", "middle_region") > z("short_fridge", "lower_region"));
    assert!(
        z("wooden_two_layer_shelf", "top_region") > z("wooden_two_layer_shelf", "bottom_region")
    );
    for e in catalog.entries() {
        for s in &e.sites {
            assert!(
                s.pos_in_object[2] > -0.05,
                "{} {} below the object: {:?}",
                e.name,
                s.name,
                s.pos_in_object
            );
        }
    }
    let stove_site = catalog.get("flat_stove").unwrap().site("burner").unwrap();
    assert_eq!(stove_site.site_type, SiteType::Cylinder);
}

#[test]
fn joints_are_read_from_the_xml() {
    let catalog = catalog();
    let joints = |cat: &str| -> Vec<JointRow> {
        catalog
            .get(cat)
            .unwrap()
            .joints
            .iter()
            .map(|j| (j.name.clone(), j.joint_type, j.range, j.axis))
            .collect()
    };
    let s = |n: &str| n.to_owned();
    assert_eq!(
        joints("microwave"),
        vec![(
            s("microjoint"),
            JointType::Hinge,
            Some([-2.094, 0.0]),
            [0.0, 0.0, 1.0]
        )]
    );
    for cab in ["wooden_cabinet", "white_cabinet"] {
        let names: Vec<String> = joints(cab).into_iter().map(|j| j.0).collect();
        assert_eq!(
            names,
            ["top_level", "middle_level", "bottom_level"],
            "{cab}"
        );
        for j in joints(cab) {
            assert_eq!(
                (j.1, j.2, j.3),
                (JointType::Slide, Some([-0.16, 0.01]), [0.0, 1.0, 0.0]),
                "{cab}"
            );
        }
    }
    let short: Vec<String> = joints("short_cabinet").into_iter().map(|j| j.0).collect();
    assert_eq!(short, ["middle_level", "top_region", "bottom_region"]);
    for j in joints("short_cabinet") {
        assert_eq!(
            (j.1, j.2, j.3),
            (JointType::Slide, Some([-0.005, 0.16]), [1.0, 0.0, 0.0])
        );
    }
    assert_eq!(
        joints("short_fridge"),
        vec![(
            s("fridge_door_joint_0"),
            JointType::Hinge,
            Some([0.0, 2.7]),
            [0.0, 1.0, 0.0]
        )]
    );
    assert_eq!(
        joints("flat_stove"),
        vec![(
            s("button"),
            JointType::Hinge,
            Some([-0.005, 2.1]),
            [0.0, 0.0, 1.0]
        )]
    );
    assert_eq!(
        catalog
            .get("flat_stove")
            .unwrap()
            .joint("button")
            .unwrap()
            .damping,
        Some(1.0)
    );
    // Classes LIBERO does not implement still list their joints (but no thresholds).
    assert_eq!(joints("window")[0].0, "window_slide");
    assert_eq!(joints("faucet")[0].0, "knob_Joint_1");
    assert_eq!(joints("slide_cabinet")[0].0, "slidedoor_joint");
    assert_eq!(joints("basin_faucet")[0].0, "hinge");
    // Rigid objects have none.
    for e in catalog
        .entries()
        .iter()
        .filter(|e| e.kind != AssetKind::Articulated)
    {
        assert!(e.joints.is_empty(), "{} has joints {:?}", e.name, e.joints);
    }
}

#[test]
fn articulation_thresholds_match_the_reference_table() {
    let catalog = catalog();
    let t = |cmp, value| JointTest { cmp, value };
    let open_close = |cat: &str| match catalog.get(cat).unwrap().articulation.clone() {
        Some(Articulation::OpenClose {
            open,
            close,
            open_init,
            close_init,
        }) => (open, close, open_init, close_init),
        other => panic!("{cat}: {other:?}"),
    };
    assert_eq!(
        open_close("microwave"),
        (
            t(Cmp::Lt, -1.3),
            t(Cmp::Gt, -0.005),
            [-2.094, -1.3],
            [-0.005, 0.0]
        )
    );
    for cab in ["wooden_cabinet", "white_cabinet"] {
        assert_eq!(
            open_close(cab),
            (
                t(Cmp::Lt, -0.14),
                t(Cmp::Gt, 0.0),
                [-0.16, -0.14],
                [0.0, 0.005]
            )
        );
    }
    assert_eq!(
        open_close("short_cabinet"),
        (
            t(Cmp::Gt, 0.10),
            t(Cmp::Lt, 0.0),
            [0.10, 0.16],
            [-0.005, 0.0]
        )
    );
    assert_eq!(
        open_close("short_fridge"),
        (t(Cmp::Gt, 2.0), t(Cmp::Lt, 0.0), [2.0, 2.7], [-0.005, 0.0])
    );
    match catalog.get("flat_stove").unwrap().articulation.clone() {
        Some(Articulation::OnOff {
            on,
            off,
            on_init,
            off_init,
        }) => {
            assert_eq!(
                (on, off, on_init, off_init),
                (t(Cmp::Ge, 0.5), t(Cmp::Lt, 0.0), [0.5, 2.1], [-0.005, 0.0])
            );
        }
        other => panic!("flat_stove: {other:?}"),
    }
    for cat in ["slide_cabinet", "window", "faucet", "basin_faucet"] {
        assert_eq!(
            catalog.get(cat).unwrap().articulation,
            Some(Articulation::Unimplemented),
            "{cat}"
        );
    }
    // Every init range lies inside the joint's XML range (LIBERO's fridge close range starts
    // 5 mm below the door's range; MuJoCo's limit then pushes back), and satisfies its own test.
    for e in catalog.entries() {
        let Some(art) = &e.articulation else {
            assert!(
                e.kind != AssetKind::Articulated,
                "{} lacks an articulation model",
                e.name
            );
            continue;
        };
        let ranges: Vec<[f64; 2]> = e.joints.iter().filter_map(|j| j.range).collect();
        let (pos, neg, pos_init, neg_init) = match art {
            Articulation::OpenClose {
                open,
                close,
                open_init,
                close_init,
            } => (open, close, open_init, close_init),
            Articulation::OnOff {
                on,
                off,
                on_init,
                off_init,
            } => (on, off, on_init, off_init),
            _ => continue,
        };
        for r in &ranges {
            for v in [pos_init[0], pos_init[1], neg_init[0], neg_init[1]] {
                assert!(
                    v >= r[0] - 0.005 - 1e-9 && v <= r[1] + 1e-9,
                    "{}: init {v} outside {r:?}",
                    e.name
                );
            }
        }
        let mid = |r: &[f64; 2]| 0.5 * (r[0] + r[1]);
        assert!(pos.holds(mid(pos_init)), "{}", e.name);
        assert!(neg.holds(mid(neg_init)), "{}", e.name);
        assert!(
            !pos.holds(mid(neg_init)) && !neg.holds(mid(pos_init)),
            "{}",
            e.name
        );
    }
}

#[test]
fn placement_metadata_is_read_from_the_files() {
    let catalog = catalog();
    let p = |cat: &str| {
        let p = catalog
            .get(cat)
            .unwrap()
            .placement
            .unwrap_or_else(|| panic!("{cat} has no placement"));
        (p.bottom_offset[2], p.top_offset[2], p.horizontal_radius)
    };
    assert_eq!(p("alphabet_soup"), (-0.04, 0.04, 0.025));
    assert_eq!(p("bbq_sauce"), (-0.06, 0.06, 0.015));
    assert_eq!(p("butter"), (-0.02, 0.02, 0.02));
    assert_eq!(p("cream_cheese"), (-0.025, 0.025, 0.03));
    assert_eq!(p("milk").2, 0.03);
    assert_eq!(p("akita_black_bowl"), (-0.06, 0.04, 0.025));
    for cat in [
        "wooden_cabinet",
        "white_cabinet",
        "short_cabinet",
        "flat_stove",
        "short_fridge",
    ] {
        assert_eq!(p(cat), (-0.045, 0.045, 0.045), "{cat}");
    }
    assert_eq!(p("microwave"), (-0.06, 0.06, 0.015));
    for e in catalog
        .entries()
        .iter()
        .filter(|e| e.is_available() && !e.is_workspace())
    {
        assert!(e.placement.is_some(), "{} lacks placement sites", e.name);
    }
}

#[test]
fn rotations_follow_liberos_classes() {
    let catalog = catalog();
    let single = |cat: &str| match catalog.get(cat).unwrap().rotation.clone() {
        Some(Rotation::Single { rotation }) => (rotation.axis, rotation.range),
        other => panic!("{cat}: {other:?}"),
    };
    let h = std::f64::consts::FRAC_PI_2;
    let q = std::f64::consts::FRAC_PI_4;
    assert_eq!(single("cookies"), (Axis::X, [h, h]));
    assert_eq!(single("alphabet_soup"), (Axis::Z, [h, h]));
    assert_eq!(single("tomato_sauce"), (Axis::Z, [h, h]));
    assert_eq!(single("cream_cheese"), (Axis::X, [0.0, 0.0]));
    assert_eq!(single("akita_black_bowl"), (Axis::X, [h, h]));
    assert_eq!(single("rack"), (Axis::X, [0.0, 0.0]));
    assert_eq!(single("wine_bottle"), (Axis::X, [0.0, 0.0]));
    assert_eq!(single("white_storage_box"), (Axis::Y, [0.0, 0.0]));
    assert_eq!(single("black_book"), (Axis::X, [-h, -q]));
    assert_eq!(single("porcelain_mug"), (Axis::X, [-h, -h]));
    assert_eq!(single("microwave"), (Axis::X, [q, h]));
    assert_eq!(single("flat_stove"), (Axis::Y, [0.0, 0.0]));
    for cat in [
        "ketchup",
        "macaroni_and_cheese",
        "mayo",
        "milk",
        "orange_juice",
        "salad_dressing",
        "new_salad_dressing",
    ] {
        let steps = catalog.get(cat).unwrap().rotation.as_ref().unwrap().steps();
        let steps: Vec<(Axis, [f64; 2])> = steps.iter().map(|s| (s.axis, s.range)).collect();
        assert_eq!(steps, vec![(Axis::X, [h, h]), (Axis::Z, [h, h])], "{cat}");
    }
    for w in catalog.entries().iter().filter(|e| e.is_workspace()) {
        assert!(w.rotation.is_none(), "{}", w.name);
    }
}

#[test]
fn unavailable_categories_are_marked_not_invented() {
    let catalog = catalog();
    let missing: Vec<&str> = catalog
        .entries()
        .iter()
        .filter(|e| !e.is_available())
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(missing, ["cherries", "corn", "mayo"]);
    for name in missing {
        let e = catalog.get(name).unwrap();
        assert!(e.unavailable.is_some() && e.sites.is_empty() && e.placement.is_none());
        let dir = catalog.assets_dir().join("stable_hope_objects").join(name);
        assert!(
            !dir.exists(),
            "{} now exists: the catalog should use it",
            dir.display()
        );
    }
    let rack = catalog.get("rack").unwrap();
    assert_eq!(
        rack.file.as_deref(),
        Some("stable_scanned_objects/simple_rack/simple_rack.xml")
    );
}

#[test]
fn affordances_agree_with_sites_and_joints() {
    let catalog = catalog();
    for e in catalog.entries() {
        if e.sites.iter().any(|s| s.name.contains("contain_region")) {
            assert!(e.affords(Affordance::Container), "{}", e.name);
        }
        if e.site("top_side").is_some() || e.site("cook_region").is_some() {
            assert!(e.affords(Affordance::Surface), "{}", e.name);
        }
        match &e.articulation {
            Some(Articulation::OpenClose { .. }) => {
                assert!(e.affords(Affordance::Openable), "{}", e.name)
            }
            Some(Articulation::OnOff { .. }) => {
                assert!(e.affords(Affordance::Switchable), "{}", e.name)
            }
            _ => {}
        }
        if e.affords(Affordance::Graspable) {
            assert!(
                e.section != Section::Fixtures && !e.is_workspace(),
                "{} is a graspable fixture",
                e.name
            );
        }
    }
    for cat in ["wine_bottle", "moka_pot", "red_coffee_mug", "ketchup"] {
        assert!(
            catalog.get(cat).unwrap().affords(Affordance::Pourable),
            "{cat}"
        );
    }
    for cat in ["plate", "table", "kitchen_table", "floor"] {
        assert!(
            catalog.get(cat).unwrap().affords(Affordance::Surface),
            "{cat}"
        );
    }
    for cat in ["flat_stove", "faucet"] {
        assert!(
            catalog.get(cat).unwrap().affords(Affordance::Switchable),
            "{cat}"
        );
    }
}

#[test]
fn vocabulary_lookup_and_suggestions() {
    let catalog = catalog();
    assert_eq!(
        catalog.get("MAIN_TABLE").map(|e| e.name.as_str()),
        Some("table")
    );
    assert!(catalog.role("no_such_thing").is_none());
    assert!(catalog.sites("no_such_thing").is_none());
    assert_eq!(
        Vocabulary::suggest(catalog, "ketchp")
            .first()
            .map(String::as_str),
        Some("ketchup")
    );
    assert_eq!(
        Vocabulary::suggest(catalog, "wodden_cabinet")
            .first()
            .map(String::as_str),
        Some("wooden_cabinet")
    );
    let cabinets = catalog.suggest("cabinet");
    for c in [
        "wooden_cabinet",
        "white_cabinet",
        "short_cabinet",
        "slide_cabinet",
    ] {
        assert!(cabinets.iter().any(|s| s == c), "{cabinets:?}");
    }
    assert!(catalog.suggest("").is_empty());
    assert!(catalog.suggest("zzzzzzzzzzzzzzzzzzzz").is_empty());
    let err = catalog.lookup("akita_bowl").unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown category \"akita_bowl\", did you mean one of \"akita_black_bowl\", \"white_bowl\"?"
    );
    let err = catalog.lookup("zzzzzzzzzzzz").unwrap_err();
    assert_eq!(err.to_string(), "unknown category \"zzzzzzzzzzzz\"");
}

#[test]
fn openable_parts_name_sites_of_the_files() {
    let catalog = catalog();
    let mut with_parts = 0;
    for e in catalog.entries() {
        let info = cerebra_assets::ClassInfo::of(&e.name).unwrap();
        assert_eq!(info.affordances(), e.affordances.as_slice(), "{}", e.name);
        assert_eq!(info.articulation(), e.articulation, "{}", e.name);
        for part in info.openable_parts() {
            for site in part.site.iter().chain(part.encloses) {
                assert!(e.site(site).is_some(), "{}: no site '{site}'", e.name);
            }
        }
        with_parts += usize::from(!info.openable_parts().is_empty());
    }
    // wooden/white/short cabinets, microwave, short fridge.
    assert_eq!(with_parts, 5);
}
