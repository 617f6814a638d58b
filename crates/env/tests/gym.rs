//! The Gymnasium-shaped environment on a real LIBERO task.

use cerebra_env::{CompiledTask, Env, EnvConfig, init_row};
use cerebra_scene::AssetPaths;

#[test]
fn reset_step_observe_and_state_round_trip() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    assert!(
        home.join("libero/bddl_files").is_dir(),
        "LIBERO data missing: run setup/setup.sh first"
    );
    let t = "pick_up_the_black_bowl_between_the_plate_and_the_ramekin_and_place_it_on_the_plate";
    let bddl = home
        .join("libero/bddl_files/libero_spatial")
        .join(format!("{t}.bddl"));
    let init = home
        .join("libero/init_files/libero_spatial")
        .join(format!("{t}.pruned_init"));
    let task = CompiledTask::load(&bddl, &AssetPaths::under(&home)).unwrap();
    let row = init_row(&init, 0).unwrap();
    let mut env = Env::new(
        task,
        EnvConfig {
            image_size: 64,
            ..EnvConfig::default()
        },
    );
    assert!(env.step([0.0; 7]).is_err(), "step before reset must fail");
    let obs = env.reset(0, Some(&row)).unwrap();
    // LIBERO's golden values after set_init_state (docs/libero.md §10.8).
    let eef = &obs.vectors["robot0_eef_pos"];
    assert!(
        (eef[0] + 0.21081).abs() < 1e-5 && (eef[2] - 1.17568).abs() < 1e-5,
        "{eef:?}"
    );
    let q = &obs.vectors["robot0_eef_quat"];
    assert!((q[0] - 0.99937).abs() < 1e-5, "xyzw {q:?}");
    let img = &obs.images["agentview_image"];
    assert_eq!(
        (img.width, img.height, img.rgb.len()),
        (64, 64, 64 * 64 * 3)
    );
    assert!(obs.images.contains_key("robot0_eye_in_hand_image"));
    let mut last = None;
    for _ in 0..5 {
        last = Some(env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap());
    }
    let r = last.unwrap();
    // After 5 steps of [0,…,0,−1]: eef (−0.21119, −0.01104, 1.17433), gripper (0.03394, −0.03395).
    let eef = &r.obs.vectors["robot0_eef_pos"];
    assert!(
        (eef[1] + 0.01104).abs() < 1e-4 && (eef[2] - 1.17433).abs() < 1e-4,
        "{eef:?}"
    );
    assert!(!r.terminated && !r.truncated);
    let s = env.flat_state().unwrap();
    env.set_flat_state(&s).unwrap();
    assert_eq!(env.flat_state().unwrap(), s);
    // A second reset with the same seed reuses the placed model: same state, same rollout.
    let again = env.reset(0, Some(&row)).unwrap();
    assert_eq!(again.vectors, obs.vectors);
    let mut last2 = None;
    for _ in 0..5 {
        last2 = Some(env.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap());
    }
    assert_eq!(
        last2.unwrap().obs.vectors,
        r.obs.vectors,
        "reset is not reproducible"
    );
}
