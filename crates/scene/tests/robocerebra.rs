//! RoboCerebra's asset edits, on the installed LIBERO tree: the fork's `bottom_site` at z 0 for
//! cookies, plate, white_bowl and popcorn, its coffee-table texture, and LIBERO's scenes unchanged.

use std::path::Path;

use cerebra_scene::{AssetPaths, ComposedScene, Flavor};

fn scene(flavor: Flavor) -> Option<ComposedScene> {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    if !home.join("libero/assets").is_dir() {
        eprintln!(
            "LIBERO assets missing under {}: run setup/setup.sh",
            home.display()
        );
        return None;
    }
    let bddl = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/reference/rc_bddl/COFFEE_TABLESCENE_rc_check.bddl");
    Some(ComposedScene::from_bddl_file_as(&bddl, &AssetPaths::under(&home), flavor).unwrap())
}

#[test]
fn bottom_sites_and_texture() {
    let (Some(rc), Some(lib)) = (scene(Flavor::RoboCerebra), scene(Flavor::Libero)) else {
        return;
    };
    for cat in ["cookies", "plate"] {
        let o = |s: &ComposedScene| {
            s.objects
                .iter()
                .find(|o| o.category == cat)
                .unwrap()
                .bottom_offset[2]
        };
        assert_eq!(o(&rc), 0.0, "{cat} in RoboCerebra's tree");
        assert!((o(&lib) + 0.06).abs() < 1e-12, "{cat} in LIBERO's tree");
    }
    let milk = |s: &ComposedScene| s.object("milk_1").unwrap().bottom_offset;
    assert_eq!(milk(&rc), milk(&lib), "milk is not edited");
    let tex = |s: &ComposedScene| {
        s.mjcf
            .find_named("texture", "tex-short_coffee_table")
            .and_then(|t| t.get("file"))
            .unwrap_or_default()
            .to_string()
    };
    assert!(
        tex(&rc).ends_with("textures/table_light_wood.png"),
        "{}",
        tex(&rc)
    );
    assert!(tex(&lib).ends_with("Marble062_COL_4K.png"), "{}", tex(&lib));
}

/// BDDL text is composed in the flavor its file name selects, as a file is: the same text named
/// as RoboCerebraBench names its files gets the fork's classes, under `scene.bddl` LIBERO's.
#[test]
fn text_takes_the_flavor_of_its_file_name() {
    let Some(rc) = scene(Flavor::RoboCerebra) else {
        return;
    };
    let home = cerebra_assets::Install::discover()
        .unwrap()
        .root()
        .to_path_buf();
    let bddl = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/reference/rc_bddl/COFFEE_TABLESCENE_rc_check.bddl");
    let text = std::fs::read_to_string(&bddl).unwrap();
    let assets = AssetPaths::under(&home);
    let named = |name: &str| ComposedScene::from_bddl_text(&text, name, &assets).unwrap();
    let as_rc = named("case/COFFEE_TABLESCENE_rc_check.bddl");
    assert_eq!(as_rc.mjcf_text(), rc.mjcf_text());
    let as_libero = named("task/scene.bddl");
    assert_ne!(as_libero.mjcf_text(), rc.mjcf_text());
}
