//! Prints an object's pose over the first steps of a task's init row with the arm still.
//! `cargo run --release -p cerebra-skills --example probe -- SUITE/TASK ROW OBJECT [STEPS]`
use cerebra_env::{CompiledTask, Env, EnvConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bddl = home
        .join("libero/bddl_files")
        .join(format!("{}.bddl", args[1]));
    let row: usize = args[2].parse().unwrap();
    let obj = &args[3];
    let steps: usize = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(20);
    let (suite, name) = args[1].split_once('/').unwrap();
    let init = home
        .join("libero/init_files")
        .join(suite)
        .join(format!("{name}.pruned_init"));
    let task = CompiledTask::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let state = cerebra_env::init_row(&init, row).unwrap();
    let cfg = EnvConfig {
        cameras: vec![],
        horizon: 100_000,
        ..EnvConfig::default()
    };
    let mut env = Env::new(task.clone(), cfg);
    env.reset(0, Some(&state)).unwrap();
    let o = task.scene.object(obj).unwrap().clone();
    {
        let sim = env.sim().unwrap();
        let m = sim.model();
        let root = cerebra_env::body_of(sim, obj).unwrap();
        let mass: f64 = (0..m.nbody())
            .filter(|&b| {
                let mut x = b;
                loop {
                    if x == root {
                        return true;
                    }
                    match m.body_parent(x) {
                        Some(p) if p != x => x = p,
                        _ => return false,
                    }
                }
            })
            .filter_map(|b| m.body_mass(b))
            .sum();
        println!("{obj}: mass {mass:.3} kg");
    }
    for k in 0..steps {
        let sim = env.sim().unwrap();
        let b = cerebra_env::body_of(sim, obj).unwrap();
        let wb = cerebra_skills::geometry::world_bounds(
            sim,
            &cerebra_skills::geometry::collision_geoms(sim, &o),
        );
        let r = |v: &[f64]| {
            v.iter()
                .map(|x| (x * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        };
        println!(
            "{k} pos {:?} xmat {:?} bounds {:?}..{:?}",
            r(&sim.xpos(b).unwrap()),
            r(&sim.xmat(b).unwrap()),
            r(&wb.min),
            r(&wb.max)
        );
        env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
    }
}
