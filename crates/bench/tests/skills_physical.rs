//! The scripted System 1 in MuJoCo on real LIBERO tasks (a few fast episodes; the full sweep is
//! `cerebra bench skills`).

use cerebra_bench::skills_bench::run_one;
use cerebra_policies::{Policy, PolicyInput, PolicyStatus, ScriptedPolicy, StepCommand};
use cerebra_skills::Settings;

fn home() -> std::path::PathBuf {
    cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf()
}

#[test]
fn pick_and_place_into_the_basket_succeeds() {
    let r = run_one(
        &home(),
        "libero_object",
        "pick_up_the_alphabet_soup_and_place_it_in_the_basket",
        0,
        &Settings::default(),
    )
    .unwrap();
    assert!(r.error.is_none(), "{r:?}");
    assert_eq!(r.skills.len(), 2, "{r:?}");
    assert!(r.skills.iter().all(|s| s.ok), "{r:?}");
    assert!(r.success, "{r:?}");
}

#[test]
fn bowl_onto_the_plate_succeeds() {
    let r = run_one(
        &home(),
        "libero_spatial",
        "pick_up_the_black_bowl_between_the_plate_and_the_ramekin_and_place_it_on_the_plate",
        1,
        &Settings::default(),
    )
    .unwrap();
    assert!(r.success, "{r:?}");
    assert!(r.success_step.is_some_and(|s| s <= 230), "{r:?}");
}

#[test]
fn a_step_without_skill_is_grounded_from_its_text_or_fails_clearly() {
    let home = home();
    let bddl = home.join(
        "libero/bddl_files/libero_object/pick_up_the_alphabet_soup_and_place_it_in_the_basket.bddl",
    );
    let task =
        cerebra_env::CompiledTask::load(&bddl, &cerebra_scene::AssetPaths::under(&home)).unwrap();
    let scene = cerebra_world::Scene::parse(&std::fs::read_to_string(&bddl).unwrap()).unwrap();
    let info = std::sync::Arc::new(cerebra_world::SceneInfo::new(&scene));
    let mut env = cerebra_env::Env::new(
        task.clone(),
        cerebra_env::EnvConfig {
            cameras: vec![],
            ..Default::default()
        },
    );
    let obs = env.reset(0, None).unwrap();
    let mut p = ScriptedPolicy::new(Settings::default(), Some(info));
    p.reset(&StepCommand {
        instruction: "pick up the alphabet soup".into(),
        skill: None,
    })
    .unwrap();
    let out = p
        .act(&PolicyInput {
            obs: &obs,
            task: &task,
            sim: env.sim().unwrap(),
        })
        .unwrap();
    assert_eq!(out.status, PolicyStatus::Acting);
    assert_eq!(
        p.skill().map(|s| s.to_string()).as_deref(),
        Some("pick(alphabet_soup_1)")
    );
    assert_eq!(out.actions.len(), 1);
    assert!(out.actions[0].iter().all(|a| a.abs() <= 1.0));
    p.reset(&StepCommand {
        instruction: "juggle the teapot".into(),
        skill: None,
    })
    .unwrap();
    let out = p
        .act(&PolicyInput {
            obs: &obs,
            task: &task,
            sim: env.sim().unwrap(),
        })
        .unwrap();
    match out.status {
        PolicyStatus::Failed(r) => assert!(r.starts_with("cannot_ground"), "{r}"),
        s => panic!("expected a grounding failure, got {s:?}"),
    }
    let unknown = cerebra_world::Skill::parse("pick(teapot_1)").unwrap();
    p.reset(&StepCommand::from_skill(&unknown)).unwrap();
    let out = p
        .act(&PolicyInput {
            obs: &obs,
            task: &task,
            sim: env.sim().unwrap(),
        })
        .unwrap();
    match out.status {
        PolicyStatus::Failed(r) => assert!(r.contains("teapot_1"), "{r}"),
        s => panic!("expected an unsupported failure, got {s:?}"),
    }
}

#[test]
fn a_drawer_left_open_is_filled_before_it_is_closed() {
    // The drawer starts open; the GT plan puts the bowl in and closes it, without closing it
    // first and opening it again.
    let r = run_one(
        &home(),
        "libero_10",
        "KITCHEN_SCENE4_put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet_and_close_it",
        0,
        &Settings::default(),
    )
    .unwrap();
    let actions: Vec<&str> = r.skills.iter().map(|s| s.action.as_str()).collect();
    assert_eq!(actions, ["pick", "place_in", "close"], "{r:?}");
    assert!(r.success, "{r:?}");
}

#[test]
fn the_mug_goes_into_the_microwave_sideways() {
    // The cavity is lower than the mug held from above: the mug is set down, grasped again,
    // turned on its side and slid in through the open side; then the door is closed.
    let r = run_one(
        &home(),
        "libero_10",
        "KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it",
        0,
        &Settings::default(),
    )
    .unwrap();
    let place = r
        .skills
        .iter()
        .find(|s| s.action == "place_in")
        .expect("a place_in step");
    assert!(place.ok, "{r:?}");
    assert!(r.success, "{r:?}");
}
