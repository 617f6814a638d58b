//! Fidelity against LIBERO itself: the JSON files in `tests/golden/` were dumped by
//! `tools/reference/dump.py` from robosuite 1.4.1 + hf-libero 0.1.4 (MuJoCo 3.2.7) after
//! `seed(0)`, `reset()`, `set_init_state(row)`. Set `CEREBRA_REF_DUMPS` to a folder of such
//! dumps to compare all of them (the test prints the agreement figures).
//!
//! `*.mj317.json` are the same dumps made with LIBERO running on MuJoCo 3.17.0, Cerebra's own
//! version (`tools/reference/libero_on_mujoco317.py`), for rows that diverge against 3.2.7. They
//! must agree within the usual tolerances with no `KNOWN_DIVERGENT` exemption: the divergence is
//! the MuJoCo version, not Cerebra.

use std::path::{Path, PathBuf};

use cerebra_env::{CompiledTask, init_row};
use cerebra_scene::AssetPaths;
use serde_json::Value;

fn home_or_hint() -> PathBuf {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    assert!(
        home.join("libero/bddl_files").is_dir(),
        "LIBERO data missing under {}: run setup/setup.sh first",
        home.display()
    );
    home
}

/// Rows whose objects diverge after the action sequence for reasons outside this code:
/// chaotic contact (LIBERO itself moves them centimetres under a 1e-12 nudge of the state), or
/// an object settling differently under MuJoCo 3.17 than under the reference's 3.2.7 (the robot
/// and every other object agree there to 1e-8 m). The divergence is still printed.
const KNOWN_DIVERGENT: &[(&str, usize, &str)] = &[
    (
        "KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet",
        0,
        "butters: chaotic in LIBERO itself",
    ),
    (
        "KITCHEN_SCENE4_put_the_wine_bottle_in_the_bottom_drawer_of_the_cabinet",
        0,
        "wine bottle tips: chaotic in LIBERO itself",
    ),
    (
        "LIVING_ROOM_SCENE1_put_both_the_alphabet_soup_and_the_cream_cheese_box_in_the_basket",
        0,
        "alphabet soup slides 6.3 mm further while settling from its init height (MuJoCo 3.17 vs 3.2.7)",
    ),
];

#[derive(Default, Debug)]
struct Tally {
    states: usize,
    nq_ok: usize,
    max_obj_err: f64,
    max_eef_err: f64,
    atoms: usize,
    atoms_ok: usize,
    fixture_max_err: f64,
    act_states: usize,
    act_eef_max: f64,
    act_obj_max: f64,
    act_obj_worst: String,
    act_atoms: usize,
    act_atoms_ok: usize,
    act_over: Vec<String>,
    reset_states: usize,
    reset_exact: usize,
    reset_max_err: f64,
    reset_over: Vec<String>,
    failures: Vec<String>,
    mj317_states: usize,
}

fn arr(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn compare(path: &Path, home: &Path, t: &mut Tally) {
    let d: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let suite = d["suite"].as_str().unwrap();
    let task = d["task"].as_str().unwrap();
    let row = d["row"].as_u64().unwrap() as usize;
    let bddl = home
        .join("libero/bddl_files")
        .join(suite)
        .join(format!("{task}.bddl"));
    let init = home
        .join("libero/init_files")
        .join(suite)
        .join(format!("{task}.pruned_init"));
    let assets = AssetPaths::under(home);
    let tk = match CompiledTask::load(&bddl, &assets) {
        Ok(tk) => tk,
        Err(e) => {
            t.failures.push(format!("{task}: {e}"));
            return;
        }
    };
    // The sampler alone: reset() without an init row must give LIBERO's sampled qpos.
    if let Some(rq) = d.get("reset_qpos").map(arr).filter(|v| !v.is_empty()) {
        match tk.reset(0, None) {
            Ok(s0) => {
                let e = s0
                    .qpos()
                    .iter()
                    .zip(&rq)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f64, f64::max);
                t.reset_states += 1;
                if e == 0.0 {
                    t.reset_exact += 1;
                }
                t.reset_max_err = t.reset_max_err.max(e);
                if e > 1e-8 {
                    t.reset_over
                        .push(format!("{task} row {row}: sampled qpos off by {e:.2e}"));
                }
            }
            Err(e) => t.reset_over.push(format!("{task}: reset failed: {e}")),
        }
    }
    let row_v = init_row(&init, row).unwrap();
    let (mut sim, mut ctl) = tk.reset_with_controller(0, Some(&row_v)).unwrap();
    let p = tk.probe(&sim).unwrap();
    t.states += 1;
    if p.nq as u64 == d["nq"].as_u64().unwrap() && p.nv as u64 == d["nv"].as_u64().unwrap() {
        t.nq_ok += 1;
    } else {
        t.failures.push(format!(
            "{task}: nq/nv {}/{} vs {}/{}",
            p.nq, p.nv, d["nq"], d["nv"]
        ));
    }
    let l = &d["loaded"];
    for (name, pose) in l["objects"].as_object().unwrap() {
        match p.objects.get(name) {
            Some(mine) => {
                let e = dist(&mine.pos, &arr(&pose["pos"]));
                if e > 1e-6 {
                    t.failures
                        .push(format!("{task} row {row}: {name} off by {e:.3e} m"));
                }
                t.max_obj_err = t.max_obj_err.max(e);
            }
            None => t.failures.push(format!("{task}: no object {name}")),
        }
    }
    for (name, fb) in d["fixture_bodies"].as_object().unwrap() {
        if let Some(mine) = p.objects.get(name) {
            t.fixture_max_err = t
                .fixture_max_err
                .max(dist(&mine.pos, &arr(&fb["body_pos"])));
        }
    }
    t.max_eef_err = t.max_eef_err.max(dist(&p.eef_pos, &arr(&l["eef_pos"])));
    for (mine, theirs) in p
        .goal
        .atoms
        .iter()
        .zip(l["goal"]["atoms"].as_array().unwrap())
    {
        t.atoms += 1;
        if Some(mine.value) == theirs["value"].as_bool() {
            t.atoms_ok += 1;
        } else {
            t.failures.push(format!(
                "{task} row {row}: {} {:?} = {} (LIBERO {})",
                mine.pred, mine.args, mine.value, theirs["value"]
            ));
        }
    }
    // After the fixed action sequence.
    let actions: Vec<Vec<f64>> = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/reference/actions.json"),
        )
        .unwrap(),
    )
    .unwrap();
    for a in &actions {
        let a7 = [a[0], a[1], a[2], a[3], a[4], a[5], a[6]];
        ctl.step(&mut sim, &a7);
    }
    let q = tk.probe(&sim).unwrap();
    let l = &d["after_actions"];
    t.act_states += 1;
    let eef = dist(&q.eef_pos, &arr(&l["eef_pos"]));
    t.act_eef_max = t.act_eef_max.max(eef);
    let mut worst = 0.0f64;
    let mut worst_name = String::new();
    for (name, pose) in l["objects"].as_object().unwrap() {
        if let Some(mine) = q.objects.get(name) {
            let e = dist(&mine.pos, &arr(&pose["pos"]));
            if e > worst {
                worst = e;
                worst_name = name.clone();
            }
            if e > t.act_obj_max {
                t.act_obj_max = e;
                t.act_obj_worst = format!("{task} row {row} {name}");
            }
        }
    }
    let mj317 = path.to_string_lossy().ends_with(".mj317.json");
    t.mj317_states += mj317 as usize;
    let known = !mj317
        && KNOWN_DIVERGENT
            .iter()
            .any(|(k, r, _)| *k == task && *r == row);
    if eef > 1e-3 || (worst > 5e-3 && !known) {
        let tag = if mj317 {
            " (LIBERO on MuJoCo 3.17)"
        } else {
            ""
        };
        t.act_over.push(format!(
            "{task} row {row}{tag}: eef {eef:.2e} m, worst object {worst_name} {worst:.2e} m"
        ));
    }
    for (mine, theirs) in q
        .goal
        .atoms
        .iter()
        .zip(l["goal"]["atoms"].as_array().unwrap())
    {
        t.act_atoms += 1;
        if Some(mine.value) == theirs["value"].as_bool() {
            t.act_atoms_ok += 1;
        } else {
            t.act_over.push(format!(
                "{task} row {row}: after actions {} {:?} = {}",
                mine.pred, mine.args, mine.value
            ));
        }
    }
}

fn run(dir: &Path) -> Tally {
    let home = home_or_hint();
    let mut t = Tally::default();
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    for f in files {
        compare(&f, &home, &mut t);
    }
    eprintln!(
        "states {} | nq/nv equal {} | max object error {:.3e} m | max fixture error {:.3e} m | max eef error {:.3e} m | goal atoms agreeing {}/{}",
        t.states, t.nq_ok, t.max_obj_err, t.fixture_max_err, t.max_eef_err, t.atoms_ok, t.atoms
    );
    eprintln!(
        "after {} actions: states {} | max eef error {:.3e} m | max object error {:.3e} m ({}) | goal atoms agreeing {}/{} | over 1 mm / 5 mm: {}",
        20,
        t.act_states,
        t.act_eef_max,
        t.act_obj_max,
        t.act_obj_worst,
        t.act_atoms_ok,
        t.act_atoms,
        t.act_over.len()
    );
    eprintln!(
        "fresh reset (seed 0, no init row): states {} | bit-identical qpos {} | max error {:.3e}",
        t.reset_states, t.reset_exact, t.reset_max_err
    );
    for f in t.reset_over.iter().take(20) {
        eprintln!("  reset: {f}");
    }
    for f in t.act_over.iter().take(200) {
        eprintln!("  over: {f}");
    }
    for f in t.failures.iter().take(40) {
        eprintln!("  {f}");
    }
    t
}

#[test]
fn committed_golden_states_match_libero() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let t = run(&dir);
    assert!(t.states > 0 && t.mj317_states > 0);
    assert!(t.failures.is_empty(), "{} disagreements", t.failures.len());
    assert!(
        t.act_eef_max < 1e-3,
        "eef after actions off by {} m",
        t.act_eef_max
    );
    assert!(t.act_over.is_empty(), "after actions: {:?}", t.act_over);
    assert_eq!(
        t.act_atoms, t.act_atoms_ok,
        "goal atoms after actions disagree"
    );
    assert!(
        t.reset_max_err < 1e-9 && t.reset_over.is_empty(),
        "sampler: {:?}",
        t.reset_over
    );
}

#[test]
fn all_reference_dumps_if_given() {
    let Some(dir) = std::env::var_os("CEREBRA_REF_DUMPS") else {
        return;
    };
    let t = run(Path::new(&dir));
    assert!(t.failures.is_empty(), "{} disagreements", t.failures.len());
}
