//! LIBERO's observation timing (docs/libero.md §6.2): after `seed(0)`, `reset()`,
//! `set_init_state(row)` and a fixed action sequence, the observation vectors `step()` returns
//! must be LIBERO's own — sampled after substep 24 of 25, poses from that substep's start —
//! not the final simulator state. The files in `tests/golden_obs/` come from
//! `tools/reference/dump.py` through `tools/reference/obs_golden.py`.

use std::path::PathBuf;

use cerebra_env::{CompiledTask, Env, EnvConfig, GymObservation, ObsTiming, init_row};
use cerebra_scene::AssetPaths;
use serde_json::Value;

fn arr(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn max_abs(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Largest deviation per key group between an observation and LIBERO's obs dict.
#[derive(Debug, Default, Clone, Copy)]
struct Err {
    eef_pos: f64,
    eef_quat: f64,
    gripper: f64,
    joints: f64,
    objects: f64,
}

impl Err {
    fn of(obs: &GymObservation, libero: &serde_json::Map<String, Value>) -> Err {
        let mut e = Err::default();
        for (k, v) in libero {
            let want = arr(v);
            let got = obs
                .vectors
                .get(k)
                .unwrap_or_else(|| panic!("observation lacks {k}"));
            let d = max_abs(got, &want);
            let slot = match k.as_str() {
                "robot0_eef_pos" => &mut e.eef_pos,
                "robot0_eef_quat" => &mut e.eef_quat,
                "robot0_gripper_qpos" => &mut e.gripper,
                "robot0_joint_pos" => &mut e.joints,
                _ => &mut e.objects,
            };
            *slot = slot.max(d);
        }
        e
    }

    fn max(self, o: Err) -> Err {
        Err {
            eef_pos: self.eef_pos.max(o.eef_pos),
            eef_quat: self.eef_quat.max(o.eef_quat),
            gripper: self.gripper.max(o.gripper),
            joints: self.joints.max(o.joints),
            objects: self.objects.max(o.objects),
        }
    }
}

fn run(
    task: &CompiledTask,
    row: &[f64],
    actions: &[[f64; 7]],
    timing: ObsTiming,
) -> GymObservation {
    let mut env = Env::new(
        task.clone(),
        EnvConfig {
            cameras: Vec::new(),
            observation: timing,
            ..EnvConfig::default()
        },
    );
    env.reset(0, Some(row)).unwrap();
    let mut obs = None;
    for a in actions {
        obs = Some(env.step(*a).unwrap().obs);
    }
    obs.expect("at least one action")
}

#[test]
fn step_observations_follow_libero_timing() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    assert!(
        home.join("libero/bddl_files").is_dir(),
        "LIBERO data missing under {}: run setup/setup.sh first",
        home.display()
    );
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden_obs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 3,
        "golden files missing in {}",
        dir.display()
    );
    let (mut libero, mut end) = (Err::default(), Err::default());
    for f in &files {
        let g: Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        let (suite, name) = (g["suite"].as_str().unwrap(), g["task"].as_str().unwrap());
        let row_k = g["row"].as_u64().unwrap() as usize;
        let bddl = home
            .join("libero/bddl_files")
            .join(suite)
            .join(format!("{name}.bddl"));
        let init = home
            .join("libero/init_files")
            .join(suite)
            .join(format!("{name}.pruned_init"));
        let task = CompiledTask::load(&bddl, &AssetPaths::under(&home)).unwrap();
        let row = init_row(&init, row_k).unwrap();
        let actions: Vec<[f64; 7]> = g["actions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| arr(a).try_into().expect("7-D action"))
            .collect();
        let want = g["libero_obs"].as_object().unwrap();
        let l = Err::of(&run(&task, &row, &actions, ObsTiming::Libero), want);
        let e = Err::of(&run(&task, &row, &actions, ObsTiming::EndOfStep), want);
        eprintln!("{suite}/{name} row {row_k}\n  LIBERO timing: {l:?}\n  end of step:   {e:?}");
        libero = libero.max(l);
        end = end.max(e);
    }
    eprintln!("all: LIBERO timing {libero:?}\n     end of step   {end:?}");
    // Agreement with LIBERO's obs dict under its timing (measured: robot ≤ 1e-8, objects at
    // rest ≤ 5e-5 m, the settling difference between MuJoCo 3.17 and the reference's 3.2.7
    // that the state golden test also sees).
    assert!(libero.eef_pos < 1e-8, "{libero:?}");
    assert!(libero.eef_quat < 1e-7, "{libero:?}");
    assert!(libero.gripper < 1e-9, "{libero:?}");
    assert!(libero.joints < 1e-7, "{libero:?}");
    assert!(libero.objects < 1e-4, "{libero:?}");
    // And the timing is what makes it agree: end-of-step observations are off by one substep
    // of motion (≈1.5e-5 m at the eef, ≈2e-4 on the fingers after this sequence).
    assert!(
        end.eef_pos > 100.0 * libero.eef_pos,
        "{end:?} vs {libero:?}"
    );
    assert!(
        end.gripper > 100.0 * libero.gripper,
        "{end:?} vs {libero:?}"
    );
}
