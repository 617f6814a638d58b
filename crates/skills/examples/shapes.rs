//! Prints the grasp-relevant shape of every movable object in every LIBERO scene.
use cerebra_env::CompiledTask;
use std::collections::BTreeMap;
fn main() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let mut seen = BTreeMap::new();
    for suite in [
        "libero_spatial",
        "libero_object",
        "libero_goal",
        "libero_10",
        "libero_90",
    ] {
        let dir = home.join("libero/bddl_files").join(suite);
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "bddl"))
            .collect();
        files.sort();
        for f in files {
            let task = CompiledTask::load(&f, &cerebra_scene::AssetPaths::under(&home)).unwrap();
            let sim = task.reset(0, None).unwrap();
            for o in task.scene.movables() {
                if seen.contains_key(&o.category) {
                    continue;
                }
                let (dir, hl, hs, c) = cerebra_skills::geometry::planar_shape(&sim, o).unwrap();
                let b = cerebra_skills::geometry::world_bounds(
                    &sim,
                    &cerebra_skills::geometry::collision_geoms(&sim, o),
                );
                let body = cerebra_env::body_of(&sim, &o.name).unwrap();
                let p = sim.xpos(body).unwrap();
                seen.insert(o.category.clone(), format!("long {:.3} short {:.3} h {:.3} origin-bottom {:.3} centre-origin ({:.3},{:.3}) ngeoms {} dir ({:.2},{:.2})",
                    2.0*hl, 2.0*hs, b.max[2]-b.min[2], p[2]-b.min[2], c[0]-p[0], c[1]-p[1], cerebra_skills::geometry::collision_geoms(&sim, o).len(), dir[0], dir[1]));
            }
        }
    }
    for (k, v) in seen {
        println!("{k:28} {v}");
    }
}
