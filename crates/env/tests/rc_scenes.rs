//! Fidelity against RoboCerebra's LIBERO fork: the JSON files in `tests/golden_rc/` were dumped by
//! `tools/reference/rc_dump.py` from the fork (commit 7def88e over hf-libero 0.1.4, robosuite
//! 1.4.1, MuJoCo 3.2.7) for the three tasks of `tools/reference/rc_bddl/` (coffee table, kitchen,
//! study). Checked here: the problem class's cameras, the region sites' world poses, the object and
//! fixture poses after `seed(0)`, `reset()`, and the goal.json monitor over the scripted run
//! (ten no-op steps, then teleports, the skip flag and bare checks): after every event the total,
//! `all_done`, per-key progress, the skip flag, the leave-the-table flags and the tracked regions
//! holding each object must equal the fork's.

use std::path::{Path, PathBuf};

use cerebra_env::monitors::{GoalLists, GoalMonitor};
use cerebra_env::{CompiledTask, body_of};
use cerebra_scene::{AssetPaths, Flavor};
use cerebra_sim::{ObjKind, Sim};
use serde_json::Value;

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

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

fn goldens() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden_rc");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 3, "expected the coffee, kitchen and study dumps");
    v
}

fn teleport(sim: &mut Sim, name: &str, pos: &[f64], quat: &[f64]) {
    let m = sim.model();
    let j = m.id(ObjKind::Joint, &format!("{name}_joint0")).unwrap();
    let (qa, va) = (m.jnt_qposadr(j).unwrap(), m.jnt_dofadr(j).unwrap());
    sim.qpos_mut()[qa..qa + 3].copy_from_slice(pos);
    sim.qpos_mut()[qa + 3..qa + 7].copy_from_slice(quat);
    sim.qvel_mut()[va..va + 6].iter_mut().for_each(|v| *v = 0.0);
    sim.forward();
}

struct Figures {
    cam_err: f64,
    site_err: f64,
    pose_err: f64,
    checks: usize,
    mismatches: Vec<String>,
}

fn compare(path: &Path, assets: &AssetPaths) -> Figures {
    let d: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let bddl = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/reference/rc_bddl")
        .join(d["bddl"].as_str().unwrap());
    assert_eq!(Flavor::of_file(&bddl), Flavor::RoboCerebra);
    let task = CompiledTask::load(&bddl, assets).unwrap();
    assert_eq!(task.scene.flavor, Flavor::RoboCerebra);
    let m = &task.model;
    assert_eq!(m.nq() as u64, d["nq"].as_u64().unwrap(), "nq");
    assert_eq!(m.nv() as u64, d["nv"].as_u64().unwrap(), "nv");
    let mut f = Figures {
        cam_err: 0.0,
        site_err: 0.0,
        pose_err: 0.0,
        checks: 0,
        mismatches: Vec::new(),
    };
    // cameras, in the model's order
    let names: Vec<String> = (0..m.ncam())
        .filter_map(|i| m.name(ObjKind::Camera, i).map(str::to_string))
        .collect();
    let want: Vec<String> = d["cameras"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, want, "camera names and order");
    for (i, c) in d["cameras"].as_array().unwrap().iter().enumerate() {
        f.cam_err = f
            .cam_err
            .max(dist(&m.cam_pos(i).unwrap(), &arr(&c["pos"])))
            .max(dist(&m.cam_quat(i).unwrap(), &arr(&c["quat"])));
    }
    // after reset
    let (mut sim, mut ctl) = task.reset_with_controller(0, None).unwrap();
    for (name, s) in d["sites"].as_object().unwrap() {
        let id = m
            .id(ObjKind::Site, name)
            .unwrap_or_else(|| panic!("site {name}"));
        f.site_err = f
            .site_err
            .max(dist(&sim.site_xpos(id).unwrap(), &arr(&s["world_pos"])))
            .max(dist(&m.site_size(id).unwrap(), &arr(&s["size"])));
    }
    for (name, p) in d["reset_poses"].as_object().unwrap() {
        let b = body_of(&sim, name).unwrap_or_else(|| panic!("body {name}"));
        f.pose_err = f
            .pose_err
            .max(dist(&sim.xpos(b).unwrap(), &arr(&p["pos"])))
            .max(dist(&sim.xquat(b).unwrap(), &arr(&p["quat_wxyz"])));
    }
    // the monitor over the script
    let goal: GoalLists = d["goal"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, items)| {
            let items = items.as_array().unwrap().iter().map(strings).collect();
            (k.clone(), items)
        })
        .collect();
    let mut mon = GoalMonitor::new(&task.scene, goal).unwrap();
    let tracked = strings(&d["tracked_regions"]);
    assert_eq!(mon.tracked_regions(), tracked.as_slice(), "tracked regions");
    let events = d["events"].as_array().unwrap();
    let checks = d["checks"].as_array().unwrap();
    let movables: Vec<String> = task.scene.movables().map(|o| o.name.clone()).collect();
    for (k, (ev, want)) in events.iter().zip(checks).enumerate() {
        match ev["op"].as_str().unwrap() {
            "step" => {
                let a = arr(&ev["action"]);
                let a7: [f64; 7] = a.try_into().unwrap();
                ctl.step(&mut sim, &a7);
            }
            "teleport" => teleport(
                &mut sim,
                ev["obj"].as_str().unwrap(),
                &arr(&ev["pos"]),
                &arr(&ev["quat"]),
            ),
            "skip_flag" => mon.set_skip_pick_quat_once(),
            "check" => {}
            other => panic!("unknown event {other}"),
        }
        let got = mon.check(&task.scene, &sim).unwrap();
        f.checks += 1;
        let mut bad = Vec::new();
        if got.total_completed as u64 != want["total"].as_u64().unwrap() {
            bad.push(format!(
                "total {} vs {}",
                got.total_completed, want["total"]
            ));
        }
        if got.all_done != want["all_done"].as_bool().unwrap() {
            bad.push("all_done".into());
        }
        for (key, p) in mon.progress() {
            if p as u64 != want["progress"][key].as_u64().unwrap() {
                bad.push(format!("progress {key} {p} vs {}", want["progress"][key]));
            }
            if mon.has_left_table(key) != want["has_left_table"][key].as_bool().unwrap() {
                bad.push(format!("has_left_table {key}"));
            }
        }
        if mon.skip_pick_quat_once() != want["skip_pick_quat_once"].as_bool().unwrap() {
            bad.push("skip flag".into());
        }
        for o in &movables {
            let r = mon.regions_of(&task.scene, &sim, o).unwrap();
            if r != strings(&want["regions"][o]) {
                bad.push(format!("regions of {o}: {r:?} vs {}", want["regions"][o]));
            }
        }
        if !bad.is_empty() {
            f.mismatches.push(format!(
                "{} event {k} ({ev}): {}",
                d["bddl"],
                bad.join("; ")
            ));
        }
    }
    f
}

#[test]
fn robocerebra_scenes_match_the_fork() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    if !home.join("libero/assets").is_dir() {
        eprintln!(
            "LIBERO assets missing under {}: run setup/setup.sh",
            home.display()
        );
        return;
    }
    let assets = AssetPaths::under(&home);
    let mut all = Vec::new();
    for g in goldens() {
        let f = compare(&g, &assets);
        eprintln!(
            "{}: cameras {:.2e}, sites {:.2e}, reset poses {:.2e}, {} checks, {} differ",
            g.file_name().unwrap().to_string_lossy(),
            f.cam_err,
            f.site_err,
            f.pose_err,
            f.checks,
            f.mismatches.len()
        );
        for m in f.mismatches.iter().take(10) {
            eprintln!("  {m}");
        }
        assert!(f.cam_err < 1e-6, "camera poses differ by {}", f.cam_err);
        assert!(f.site_err < 1e-9, "region sites differ by {}", f.site_err);
        assert!(f.pose_err < 1e-9, "reset poses differ by {}", f.pose_err);
        all.extend(f.mismatches);
    }
    assert!(
        all.is_empty(),
        "{} monitor checks differ from the fork",
        all.len()
    );
}

#[test]
fn multi_region_targets_are_false_and_resume_forces_progress() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    if !home.join("libero/assets").is_dir() {
        return;
    }
    let bddl = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tools/reference/rc_bddl/KITCHEN_TABLESCENE_rc_check.bddl");
    let task = CompiledTask::load(&bddl, &AssetPaths::under(&home)).unwrap();
    let sim = task.reset(0, None).unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let goal: GoalLists = vec![(
        "plate_1".into(),
        vec![
            s(&["pick", "plate_1"]),
            s(&["In", "plate_1", "kitchen_table_table_region"]),
        ],
    )];
    let mut mon = GoalMonitor::new(&task.scene, goal).unwrap();
    // the fork looks for region attributes on the object state: a fixture as target is false
    for verb in ["in", "on"] {
        let item = s(&[verb, "plate_1", "wooden_cabinet_1"]);
        assert!(!mon.eval_item(&task.scene, &sim, &item).unwrap());
    }
    // verbs are lower-cased; `in` on the table region is evaluated directly in the kitchen
    assert!(
        mon.eval_item(
            &task.scene,
            &sim,
            &s(&["in", "plate_1", "kitchen_table_table_region"])
        )
        .unwrap()
    );
    mon.force_progress("plate_1", 1);
    let r = mon.check(&task.scene, &sim).unwrap();
    assert_eq!((r.total_completed, r.all_done), (2, true));
    mon.reset();
    assert_eq!(mon.progress().map(|(_, p)| p).sum::<usize>(), 0);
    // classes without the monitor
    assert!(GoalMonitor::new(&task.scene, vec![]).is_ok());
}
