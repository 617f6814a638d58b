//! Every one of LIBERO's 130 tasks composes and compiles, and every row of every `.init` and
//! `.pruned_init` file loads into it (width `1 + nq + nv`, finite kinematics after `mj_forward`).

use cerebra_env::CompiledTask;
use cerebra_scene::AssetPaths;
use cerebra_scene::init_file::InitStates;

#[test]
fn all_130_tasks_compose_and_every_init_row_loads() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bddl_root = home.join("libero/bddl_files");
    assert!(
        bddl_root.is_dir(),
        "LIBERO data missing under {}: run setup/setup.sh first",
        home.display()
    );
    let assets = AssetPaths::under(&home);
    let mut tasks = 0;
    let mut rows = 0;
    let mut problems = Vec::new();
    for suite in [
        "libero_spatial",
        "libero_object",
        "libero_goal",
        "libero_10",
        "libero_90",
    ] {
        let mut files: Vec<_> = std::fs::read_dir(bddl_root.join(suite))
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "bddl"))
            .collect();
        files.sort();
        for f in files {
            let stem = f.file_stem().unwrap().to_str().unwrap().to_string();
            let task = match CompiledTask::load(&f, &assets) {
                Ok(t) => t,
                Err(e) => {
                    problems.push(format!("{suite}/{stem}: {e}"));
                    continue;
                }
            };
            tasks += 1;
            let mut sim = match task.reset(0, None) {
                Ok(s) => s,
                Err(e) => {
                    problems.push(format!("{suite}/{stem}: reset: {e}"));
                    continue;
                }
            };
            for ext in ["init", "pruned_init"] {
                let p = home
                    .join("libero/init_files")
                    .join(suite)
                    .join(format!("{stem}.{ext}"));
                if !p.exists() {
                    continue;
                }
                let states = InitStates::read(&p).unwrap();
                for (k, row) in states.rows.iter().enumerate() {
                    match sim.set_flat_state(row) {
                        Ok(()) if sim.qpos().iter().all(|x| x.is_finite()) => rows += 1,
                        Ok(()) => {
                            problems.push(format!("{suite}/{stem}.{ext} row {k}: non-finite state"))
                        }
                        Err(e) => problems.push(format!("{suite}/{stem}.{ext} row {k}: {e}")),
                    }
                }
            }
        }
    }
    eprintln!("{tasks} tasks composed, {rows} init rows loaded");
    assert!(problems.is_empty(), "{problems:#?}");
    assert_eq!(tasks, 130);
}
