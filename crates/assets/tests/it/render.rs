//! Text and JSON rendering for `cerebra assets list|show`.

use cerebra_assets::{
    LIST_SCHEMA, SHOW_SCHEMA, list_report, render_list_text, render_show_text, show_report,
};

use crate::testutil::catalog;

#[test]
fn list_text_has_a_row_per_entry() {
    let catalog = catalog();
    let text = render_list_text(catalog);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("CATEGORY"), "{}", lines[0]);
    assert_eq!(lines.len(), catalog.len() + 2);
    assert_eq!(*lines.last().unwrap(), "55 categories (3 without assets)");
    for e in catalog.entries() {
        assert!(
            lines
                .iter()
                .any(|l| l.split_whitespace().next() == Some(e.name.as_str())),
            "{}",
            e.name
        );
    }
    assert!(text.contains("(no assets)"));
    assert!(text.lines().all(|l| l == l.trim_end()));
}

#[test]
fn show_text_has_sites_joints_and_thresholds() {
    let catalog = catalog();
    let cabinet = catalog.lookup("wooden_cabinet").unwrap();
    let text = render_show_text(catalog, cabinet);
    for needle in [
        "wooden_cabinet (WoodenCabinet)",
        "articulated_objects/wooden_cabinet.xml",
        "sites (4):",
        "top_region",
        "joints top_level",
        "joints (3):",
        "range [-0.16, 0.01]",
        "open:   q < -0.14  init [-0.16, -0.14]",
        "close:  q > 0  init [0, 0.005]",
        "bottom_offset z -0.045",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let corn = render_show_text(catalog, catalog.lookup("corn").unwrap());
    assert!(corn.contains("file:        none ("), "{corn}");
    let table = render_show_text(catalog, catalog.lookup("main_table").unwrap());
    assert!(table.contains("aliases:     main_table"), "{table}");
    assert!(
        table.contains("scenes/libero_tabletop_base_style.xml"),
        "{table}"
    );
}

#[test]
fn json_reports_are_versioned_and_complete() {
    let catalog = catalog();
    let list = serde_json::to_value(list_report(catalog)).unwrap();
    assert_eq!(list["schema"], LIST_SCHEMA);
    assert_eq!(list["count"], 55);
    assert_eq!(list["unavailable"], 3);
    let entries = list["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 55);
    let stove = entries.iter().find(|e| e["name"] == "flat_stove").unwrap();
    assert_eq!(stove["kind"], "articulated");
    assert_eq!(stove["role"], "model");
    assert_eq!(stove["section"], "fixtures");
    assert_eq!(stove["articulation"]["model"], "on_off");
    assert_eq!(stove["articulation"]["on"]["cmp"], "ge");
    assert_eq!(stove["rotation"]["mode"], "single");
    assert_eq!(stove["rotation"]["axis"], "y");
    assert_eq!(stove["joints"][0]["type"], "hinge");
    assert_eq!(stove["sites"][0]["name"], "cook_region");
    assert_eq!(stove["sites"][0]["type"], "box");
    assert!(
        stove["affordances"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a == "switchable")
    );
    let floor = entries.iter().find(|e| e["name"] == "floor").unwrap();
    assert_eq!(floor["role"], "workspace");
    assert!(floor["rotation"].is_null());
    let ketchup = entries.iter().find(|e| e["name"] == "ketchup").unwrap();
    assert_eq!(ketchup["rotation"]["mode"], "composed");
    assert_eq!(ketchup["rotation"]["steps"][1]["axis"], "z");

    let basket = catalog.lookup("basket").unwrap();
    let show = serde_json::to_value(show_report(catalog, basket)).unwrap();
    assert_eq!(show["schema"], SHOW_SCHEMA);
    assert!(
        show["path"]
            .as_str()
            .unwrap()
            .ends_with("stable_scanned_objects/basket/basket.xml")
    );
    assert_eq!(show["entry"]["sites"][0]["name"], "contain_region");
}
