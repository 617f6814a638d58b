//! Runs one task's GT plan over a range of init rows (like `cerebra bench skills` does for each
//! episode: seed 0, the row, ten no-op steps, then the skills) and prints each row's outcome.
//! `cargo run --release -p cerebra-skills --example rows -- SUITE/TASK [FROM] [TO]`
use cerebra_env::{CompiledTask, Env, EnvConfig};
use cerebra_skills::{Command, Settings, SkillRunner};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bddl = home
        .join("libero/bddl_files")
        .join(format!("{}.bddl", args[1]));
    let from: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let to: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(50);
    let (suite, name) = args[1].split_once('/').unwrap();
    let init = home
        .join("libero/init_files")
        .join(suite)
        .join(format!("{name}.pruned_init"));
    let task = CompiledTask::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let text = std::fs::read_to_string(&bddl).unwrap();
    let scene = cerebra_world::Scene::parse(&text).unwrap();
    let plan = cerebra_planners::full_plan(&scene).unwrap();
    let cfg = EnvConfig {
        cameras: vec![],
        horizon: 100_000,
        ..EnvConfig::default()
    };
    let mut ok = 0;
    let mut n = 0;
    for row in from..to {
        let Ok(state) = cerebra_env::init_row(&init, row) else {
            break;
        };
        let mut env = Env::new(task.clone(), cfg.clone());
        env.reset(0, Some(&state)).unwrap();
        for _ in 0..10 {
            env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
        }
        let mut total = 10;
        // The first step the goal held (the benchmark counts an episode a success from there).
        let mut held: Option<usize> = None;
        let mut outcome = String::from("plan done");
        for skill in &plan {
            let mut r =
                match SkillRunner::new(&task, env.sim().unwrap(), skill, Settings::default()) {
                    Ok(r) => r,
                    Err(f) => {
                        outcome = format!("{skill}: {f}");
                        break;
                    }
                };
            let end = loop {
                match r.next(&task, env.sim().unwrap()) {
                    Command::Act(a) => {
                        let res = env.step(a).unwrap();
                        if res.terminated && held.is_none() {
                            held = Some(total + r.steps());
                        }
                    }
                    c => break c,
                }
            };
            total += r.steps();
            if let Command::Failed(f) = end {
                outcome = format!("{skill}: {f}");
                break;
            }
        }
        let goal = task.evaluate_goal(env.sim().unwrap()).unwrap().success;
        n += 1;
        ok += held.is_some() as usize;
        println!(
            "row {row}: {} after {total} steps, goal first held at {held:?}, at the end {goal} ({outcome})",
            if held.is_some() { "ok" } else { "FAIL" }
        );
    }
    println!("{ok}/{n} succeeded");
}
