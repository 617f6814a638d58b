//! Runs the GT plan of one LIBERO task under the scripted controller and prints what happens.
//! `cargo run --release -p cerebra-skills --example run_task -- SUITE/TASK ROW [verbose]`
//! `CEREBRA_LOG=cerebra_skills=trace` shows every move the skills make.

use cerebra_env::{CompiledTask, Env, EnvConfig};
use cerebra_skills::{Command, Settings, SkillRunner};

fn main() {
    if let Ok(filter) = std::env::var("CEREBRA_LOG") {
        tracing_subscriber::fmt()
            .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
            .with_writer(std::io::stderr)
            .init();
    }
    let args: Vec<String> = std::env::args().collect();
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bddl = home
        .join("libero/bddl_files")
        .join(format!("{}.bddl", args[1]));
    let row: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let verbose = args.get(3).is_some();
    let (suite, name) = args[1].split_once('/').unwrap();
    let init = home
        .join("libero/init_files")
        .join(suite)
        .join(format!("{name}.pruned_init"));
    let task = CompiledTask::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let text = std::fs::read_to_string(&bddl).unwrap();
    let scene = cerebra_world::Scene::parse(&text).unwrap();
    let plan = cerebra_planners::full_plan(&scene).unwrap();
    let state = cerebra_env::init_row(&init, row).unwrap();
    let cfg = EnvConfig {
        cameras: vec![],
        horizon: 100_000,
        ..EnvConfig::default()
    };
    let mut env = Env::new(task.clone(), cfg);
    env.reset(0, Some(&state)).unwrap();
    for _ in 0..10 {
        env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
    }
    {
        let sim = env.sim().unwrap();
        let m = sim.model();
        let site = m
            .id(cerebra_sim::ObjKind::Site, "gripper0_grip_site")
            .unwrap();
        println!(
            "site xmat {:?}",
            sim.site_xmat(site)
                .unwrap()
                .map(|x| (x * 1000.0).round() / 1000.0)
        );
        for j in ["gripper0_finger_joint1", "gripper0_finger_joint2"] {
            let id = m.id(cerebra_sim::ObjKind::Joint, j).unwrap();
            println!(
                "{j} axis {:?}",
                sim.joint_axis(id)
                    .unwrap()
                    .map(|x| (x * 1000.0).round() / 1000.0)
            );
        }
    }
    println!(
        "plan: {}",
        plan.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(" ; ")
    );
    let mut total = 0;
    for skill in &plan {
        let mut r = match SkillRunner::new(&task, env.sim().unwrap(), skill, Settings::default()) {
            Ok(r) => r,
            Err(f) => {
                println!("{skill}: {f}");
                break;
            }
        };
        let end = loop {
            match r.next(&task, env.sim().unwrap()) {
                Command::Act(a) => {
                    let res = env.step(a).unwrap();
                    if verbose && r.steps() % 5 == 0 {
                        let p = &res.obs.vectors["robot0_eef_pos"];
                        let rot = env
                            .sim()
                            .unwrap()
                            .site_xmat(
                                env.sim()
                                    .unwrap()
                                    .model()
                                    .id(cerebra_sim::ObjKind::Site, "gripper0_grip_site")
                                    .unwrap(),
                            )
                            .unwrap();
                        print!(
                            "yaw {:.2} q {:?}",
                            rot[3].atan2(rot[0]),
                            env.sim().unwrap().qpos()[..7]
                                .iter()
                                .map(|x| (x * 100.0).round() / 100.0)
                                .collect::<Vec<_>>()
                        );
                        println!(
                            "  {:4} eef ({:.3} {:.3} {:.3}) grip {:.3} a {:?}",
                            r.steps(),
                            p[0],
                            p[1],
                            p[2],
                            env.sim().unwrap().qpos()[7] - env.sim().unwrap().qpos()[8],
                            a.map(|x| (x * 100.0).round() / 100.0)
                        );
                        let sim = env.sim().unwrap();
                        let m = sim.model();
                        if let Some(b) = skill
                            .args
                            .first()
                            .and_then(|a| cerebra_env::body_of(sim, a))
                        {
                            let ob = cerebra_skills::geometry::world_bounds(
                                sim,
                                &cerebra_skills::geometry::collision_geoms(
                                    sim,
                                    task.scene.object(&skill.args[0]).unwrap(),
                                ),
                            );
                            println!(
                                "      bounds {:?}..{:?}",
                                ob.min.map(|x| (x * 1000.0).round() / 1000.0),
                                ob.max.map(|x| (x * 1000.0).round() / 1000.0)
                            );
                            println!(
                                "      {} at {:?} zrow {:?}",
                                skill.args[0],
                                sim.xpos(b).unwrap().map(|x| (x * 1000.0).round() / 1000.0),
                                &sim.xmat(b).unwrap().map(|x| (x * 1000.0).round() / 1000.0)[6..]
                            );
                        }
                        for c in sim.contacts() {
                            let n1 = m.name(cerebra_sim::ObjKind::Geom, c.geom1).unwrap_or("?");
                            let n2 = m.name(cerebra_sim::ObjKind::Geom, c.geom2).unwrap_or("?");
                            let arg = skill.args.first().map(String::as_str).unwrap_or("-");
                            if n1.starts_with("gripper0")
                                || n2.starts_with("gripper0")
                                || n1.starts_with(arg)
                                || n2.starts_with(arg)
                            {
                                let r = |g: usize| {
                                    let b = cerebra_skills::geometry::world_bounds(sim, &[g]);
                                    format!(
                                        "[{:?}..{:?}]",
                                        b.min.map(|x| (x * 1000.0).round() / 1000.0),
                                        b.max.map(|x| (x * 1000.0).round() / 1000.0)
                                    )
                                };
                                println!(
                                    "      touch {n1} {} {n2} {} {:.4}",
                                    r(c.geom1),
                                    r(c.geom2),
                                    c.dist
                                );
                            }
                        }
                    }
                }
                c => break c,
            }
        };
        total += r.steps();
        println!("{skill}: {:?} after {} steps", end, r.steps());
        if end != Command::Done {
            break;
        }
    }
    let goal = task.evaluate_goal(env.sim().unwrap()).unwrap();
    println!(
        "goal {} after {total} steps: {:?}",
        goal.success,
        goal.atoms
            .iter()
            .map(|a| (a.pred.clone(), a.args.clone(), a.value))
            .collect::<Vec<_>>()
    );
}
