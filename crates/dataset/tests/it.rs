//! Demonstrations end to end: one starter variant collected in physics, resumed, written as a
//! case folder and a LeRobot dataset, both reloaded and replayed to the recorded final
//! predicates; the progress set built from it; `cerebra stats` figures of a split suite; and
//! attempts on the kitchen's cabinet top from a placement System 1 once failed.

use std::path::{Path, PathBuf};

use cerebra_dataset::collect::{self, CollectConfig};
use cerebra_dataset::{cases, progress_set, stats, suite};

use cerebra_testkit::Scratch;

fn home() -> PathBuf {
    cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf()
}

fn starter() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../suite/starter")
}

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-dataset-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir").flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).expect("copy");
        }
    }
}

#[test]
fn a_demonstration_round_trips_through_case_folders_and_lerobot() {
    let out = scratch("demos");
    // A one-variant suite: the drawer-and-stove task, whose GT plan the scripted System 1 completes.
    let suite_dir = out.join("suite");
    copy_dir(
        &starter().join("Ideal/ideal_kitchen_drawer_stove"),
        &suite_dir.join("Ideal/ideal_kitchen_drawer_stove"),
    );
    let variants = suite::load(&suite_dir).expect("variants");
    assert_eq!(variants[0].id, "Ideal/ideal_kitchen_drawer_stove");
    let demos = out.join("demos");
    let mut cfg = CollectConfig::new(home(), demos.clone());
    cfg.per_variant = 1;
    cfg.max_attempts = 2;
    cfg.quiet = true;
    let sum = collect::collect(&variants, &cfg).expect("collect");
    assert_eq!(sum.per_variant[0].successes, 1, "{sum:?}");
    let done = collect::finished(&demos).expect("records");
    let (json, t) = &done[0];
    assert!(t.success);
    assert_eq!(t.steps.len(), variants[0].task.spec.steps.len());
    // Ranges tile the trajectory: step 1 starts at frame 0 and each ends where the next starts.
    assert_eq!(t.steps[0].start, 0);
    for w in t.steps.windows(2) {
        assert_eq!(w[0].end, w[1].start);
    }
    assert_eq!(t.steps.last().map(|s| s.end), Some(t.frames));
    // The task's final goal holds at the end of a successful demonstration.
    for g in variants[0].task.final_goal() {
        let v = t
            .final_predicates
            .iter()
            .find(|p| p.predicate == g.to_string());
        assert!(
            v.is_none_or(|p| p.holds),
            "{g} does not hold: {:?}",
            t.final_predicates
        );
    }
    assert!(collect::demo_path(json).is_file());

    // A rerun finds the variant complete and runs nothing.
    let again = collect::collect(&variants, &cfg).expect("resume");
    assert_eq!(again.attempts_run, 0);
    assert_eq!(again.resumed, done.len());

    // A task reworded since (a step's instruction): the recordings stand, their wording follows.
    let mut reworded = variants.clone();
    reworded[0].task.spec.steps[0].instruction = "open the top drawer, please".into();
    let r = collect::collect(&reworded, &cfg).expect("reworded");
    assert_eq!(
        (r.attempts_run, r.refreshed.clone()),
        (0, vec![t.variant.clone()])
    );
    let kept = cases::load_task(&demos, &t.variant).expect("kept task");
    assert_eq!(
        kept.spec.steps[0].instruction,
        "open the top drawer, please"
    );
    let rec = collect::Trajectory::read(json).expect("record");
    assert_eq!(rec.steps[0].instruction, "open the top drawer, please");
    assert_eq!(rec.steps[1..], t.steps[1..]);
    // A task whose plan changed is refused, naming the variant; nothing is rewritten.
    let mut changed = variants.clone();
    changed[0].task.spec.steps[0]
        .related_objects
        .push("plate_1".into());
    let e = collect::collect(&changed, &cfg).expect_err("another task");
    assert!(
        e.to_string().contains(&t.variant) && !e.to_string().contains("  "),
        "{e}"
    );
    assert_eq!(collect::Trajectory::read(json).expect("record"), rec);
    collect::collect(&variants, &cfg).expect("the original wording back");

    // Case folder: the evaluator's files, ranges read back, replayed in physics.
    let cases_dir = out.join("cases");
    let written = cases::export_cases(&demos, &cases_dir, 1).expect("cases");
    assert_eq!(written.len(), 1);
    let case = &written[0].dir;
    for f in [
        "goal.json",
        "task_description.txt",
        "task_description.json",
        "demo.hdf5",
    ] {
        assert!(case.join(f).is_file(), "{f} missing");
    }
    let text = std::fs::read_to_string(case.join("task_description.txt")).expect("description");
    let desc = cerebra_world::case_folder::parse_description(&text);
    let starts: Vec<u64> = desc
        .steps
        .iter()
        .filter_map(|(_, a, _)| a.map(|a| a.start))
        .collect();
    assert_eq!(
        starts,
        t.steps.iter().map(|s| s.start as u64).collect::<Vec<_>>()
    );
    let rt = cases::verify_case(case, &home()).expect("case round trip");
    assert!(rt.ok(), "{rt:?}");
    assert!(
        rt.max_state_diff < 1e-6,
        "replay drifted by {}",
        rt.max_state_diff
    );

    // LeRobot: written without videos (none rendered), read back and replayed.
    let lr = out.join("lerobot");
    let problem = cases::load_task(&demos, &t.variant)
        .expect("the variant's task")
        .scene
        .problem;
    let s =
        cerebra_dataset::lerobot::write(&demos, &lr, &home(), 1, Some(&problem)).expect("lerobot");
    assert_eq!((s.episodes, s.frames), (1, t.frames));
    assert!(s.videos.is_empty() && s.videos_missing.is_some());
    let info: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(lr.join("meta/info.json")).expect("info.json"),
    )
    .expect("json");
    assert_eq!(info["codebase_version"], "v3.0");
    // Another problem class has no trajectories here: a clear error, the dataset left alone.
    let none = cerebra_dataset::lerobot::write(&demos, &lr, &home(), 1, Some("no_such_problem"))
        .expect_err("no trajectories of that class");
    assert!(none.to_string().contains("no_such_problem"), "{none}");
    assert!(lr.join("meta/info.json").exists());
    assert_eq!(info["features"]["observation.state"]["shape"][0], 8);
    let eps = cerebra_dataset::lerobot::read_episodes(&lr).expect("read back");
    assert_eq!(eps[0].actions.len(), t.frames);
    let rts = cerebra_dataset::lerobot::verify(&lr, &demos, &home()).expect("lerobot round trip");
    assert!(rts[0].ranges_match);
    assert_eq!(rts[0].from_state.as_ref(), Some(&t.final_predicates));

    // Progress set: every completed step gives a complete and a truncated clip.
    let clips = progress_set::build(&demos).expect("clips");
    let complete = clips.iter().filter(|c| c.label == "complete").count();
    assert_eq!(complete, t.steps.len());
    assert!(clips.iter().all(|c| c.start < c.end && c.end <= t.frames));
}

#[test]
fn stats_count_splits_steps_and_action_categories() {
    let root = scratch("stats");
    let s = starter();
    copy_dir(&s.join("Ideal"), &root.join("test/Ideal"));
    copy_dir(&s.join("Mix"), &root.join("train/Mix"));
    let variants = suite::load(&root).expect("variants");
    let st = stats::suite_stats(&root, &variants);
    assert_eq!((st.test_tasks, st.train_tasks, st.unsplit_tasks), (3, 3, 0));
    let steps: usize = variants.iter().map(|v| v.task.spec.steps.len()).sum();
    assert_eq!(st.action_types.values().sum::<usize>(), steps);
    assert_eq!(st.action_types.len(), 12);
    assert!((st.mean_steps - steps as f64 / 6.0).abs() < 1e-12);
    assert_eq!(st.steps_histogram.values().sum::<usize>(), 6);
    assert!(st.categories_histogram.keys().all(|k| *k >= 1 && *k <= 12));
    let md = stats::markdown(&st);
    assert!(md.contains("| place_in |"));
    assert!(stats::latex(&st).contains("place\\_in"));
    let files = cerebra_dataset::plot::plot_all(&st, &home(), &root.join("plots")).expect("plots");
    assert_eq!(files.len(), 6);
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
    {
        let bytes = std::fs::read(f).expect("png");
        assert_eq!(&bytes[1..4], b"PNG");
    }
}

#[test]
fn the_cabinet_top_is_a_place_to_put_things() {
    // Two training variants of suite 4 (the first four steps of one, the whole other), from a
    // placement (reset seed 1) that System 1 failed: the pudding, taken from the top drawer, goes
    // on the cabinet's top and the hand, over the cabinet, must come round the open drawer to
    // push it shut (the straight way ran into the drawer); the butter goes on the cabinet's top
    // while the pudding lies in the drawer under it (the pudding counted as standing on the top,
    // so the butter was sent to a corner out of reach), and is lifted from there (the full lift
    // took the arm to the top of its reach and twisted the hand for the steps after).
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/cabinet-top");
    let variants = suite::load(&dir).expect("the tasks");
    assert_eq!(variants.len(), 2);
    for variant in &variants {
        let (rec, _) = collect::run_attempt(variant, &home(), 1, 0, 600).expect("an attempt");
        assert_eq!(rec.placement_seed, 1);
        assert!(rec.success, "{}: {:?}", variant.id, rec.steps);
        // Both end with the pudding on the cabinet's top and the drawer shut.
        for goal in [
            "(on chocolate_pudding_1 wooden_cabinet_1_top_side)",
            "(close wooden_cabinet_1_top_region)",
        ] {
            let p = rec.final_predicates.iter().find(|p| p.predicate == goal);
            assert!(p.is_some_and(|p| p.holds), "{}: {goal}: {p:?}", variant.id);
        }
    }
}
