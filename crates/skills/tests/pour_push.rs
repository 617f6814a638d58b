//! Pour and push in MuJoCo on real LIBERO scenes, checked with the benchmark's own predicates:
//! RoboCerebra's pour monitor fed from the simulator at every control step, and `On` for the
//! region a push ends in.

use cerebra_env::monitors::{MonitorRules, Monitors};
use cerebra_env::{CompiledTask, Env, EnvConfig};
use cerebra_skills::{Command, Settings, SkillRunner};
use cerebra_world::Skill;

fn env_for(suite: &str, task: &str, row: usize) -> (CompiledTask, Env) {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bddl = home
        .join("libero/bddl_files")
        .join(suite)
        .join(format!("{task}.bddl"));
    let init = home
        .join("libero/init_files")
        .join(suite)
        .join(format!("{task}.pruned_init"));
    let t = CompiledTask::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let state = cerebra_env::init_row(&init, row).unwrap();
    let mut env = Env::new(
        t.clone(),
        EnvConfig {
            cameras: vec![],
            horizon: 100_000,
            ..EnvConfig::default()
        },
    );
    env.reset(0, Some(&state)).unwrap();
    for _ in 0..10 {
        env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
    }
    (t, env)
}

/// Runs `skill` to its end, calling `each` after every control step.
fn run(task: &CompiledTask, env: &mut Env, skill: &str, mut each: impl FnMut(&Env)) -> Command {
    let skill = Skill::parse(skill).unwrap();
    let mut r = SkillRunner::new(task, env.sim().unwrap(), &skill, Settings::default()).unwrap();
    loop {
        match r.next(task, env.sim().unwrap()) {
            Command::Act(a) => {
                env.step(a).unwrap();
                each(env);
            }
            end => return end,
        }
    }
}

#[test]
fn pouring_the_wine_bottle_into_the_bowl_satisfies_the_pour_monitor() {
    let (task, mut env) = env_for(
        "libero_10",
        "KITCHEN_SCENE4_put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet_and_close_it",
        0,
    );
    assert_eq!(
        run(&task, &mut env, "pick(wine_bottle_1)", |_| {}),
        Command::Done
    );
    let rules = MonitorRules::for_class(task.scene.class);
    let mut monitors = Monitors::new(&rules);
    let mut held = false;
    let end = run(
        &task,
        &mut env,
        "pour(wine_bottle_1, akita_black_bowl_1)",
        |env| {
            let sim = env.sim().unwrap();
            let a = cerebra_env::body_of(sim, "wine_bottle_1").unwrap();
            let b = cerebra_env::body_of(sim, "akita_black_bowl_1").unwrap();
            held |= monitors.pour(
                "wine_bottle_1",
                "akita_black_bowl_1",
                sim.xpos(a).unwrap(),
                sim.xquat(a).unwrap(),
                sim.xpos(b).unwrap(),
                rules.pour_quat_threshold,
            );
        },
    );
    assert_eq!(end, Command::Done);
    assert!(held, "the pour monitor never fired");
}

#[test]
fn pushing_the_plate_slides_it_into_the_region_without_lifting_it() {
    let (task, mut env) = env_for("libero_goal", "push_the_plate_to_the_front_of_the_stove", 0);
    let sim = env.sim().unwrap();
    let plate = cerebra_env::body_of(sim, "plate_1").unwrap();
    let z0 = sim.xpos(plate).unwrap()[2];
    let region = ["on", "plate_1", "main_table_stove_front_region"].map(String::from);
    assert!(
        !cerebra_env::predicates::eval_atom(&task.scene, sim, &region).unwrap(),
        "the plate starts outside the region"
    );
    let mut top = z0;
    let end = run(
        &task,
        &mut env,
        "push(plate_1, main_table_stove_front_region)",
        |env| {
            top = top.max(env.sim().unwrap().xpos(plate).unwrap()[2]);
        },
    );
    assert_eq!(end, Command::Done);
    let sim = env.sim().unwrap();
    assert!(cerebra_env::predicates::eval_atom(&task.scene, sim, &region).unwrap());
    assert!(top < z0 + 0.01, "the plate rose {:.3} m", top - z0);
}
