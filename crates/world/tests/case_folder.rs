//! Case-folder import/export round trips and precise errors for broken files.

use std::path::{Path, PathBuf};

use cerebra_world::case_folder::{self, parse_description, parse_goal_json};
use cerebra_world::{AnchorSource, Predicate, Task};

use cerebra_testkit::Scratch;

fn suite() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suite/starter")
}

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-world-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn starter() -> Vec<Task> {
    cerebra_world::discover(&suite())
        .iter()
        .map(|d| Task::load(d).unwrap())
        .collect()
}

#[test]
fn every_starter_task_survives_export_and_import() {
    let tasks = starter();
    assert_eq!(tasks.len(), 18);
    let root = scratch("roundtrip");
    for t in &tasks {
        let dir = root.join(t.spec.task_type.dir_name()).join(&t.spec.id);
        let bddl = case_folder::export(t, &dir).unwrap();
        assert!(
            bddl.file_name()
                .unwrap()
                .to_string_lossy()
                .ends_with(".bddl")
        );
        let back = case_folder::import(&dir, None).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        let mut spec = back.task.spec.clone();
        spec.scene = t.spec.scene.clone();
        assert_eq!(spec, t.spec, "{}", t.spec.id);
        assert_eq!(back.task.bddl, t.bddl);
        assert_eq!(back.task.goal_entries(), t.goal_entries());
        // Exporting the import again gives byte-identical standard files.
        let again = root.join("again").join(&t.spec.id);
        case_folder::export(&back.task, &again).unwrap();
        for f in ["goal.json", "task_description.txt", "task_description.json"] {
            assert_eq!(
                std::fs::read(dir.join(f)).unwrap(),
                std::fs::read(again.join(f)).unwrap(),
                "{f}"
            );
        }
    }
}

#[test]
fn standard_files_alone_are_enough() {
    let t = &starter()[0];
    let root = scratch("nosidecar");
    let dir = root.join("Ideal").join("case1");
    case_folder::export(t, &dir).unwrap();
    std::fs::remove_file(dir.join(case_folder::SIDECAR)).unwrap();
    let back = case_folder::import(&dir, None).unwrap().task;
    assert_eq!(back.spec.id, "case1");
    assert_eq!(back.spec.task_type, t.spec.task_type);
    assert_eq!(back.spec.steps.len(), t.spec.steps.len());
    for (a, b) in back.spec.steps.iter().zip(&t.spec.steps) {
        assert_eq!(a.skill, b.skill, "skills come from task_description.json");
        assert_eq!(a.goals, b.goals);
        assert_eq!(a.instruction, b.instruction);
    }
    assert_eq!(back.spec.anchors, t.spec.anchors);
    assert!(back.check().is_empty(), "{:?}", back.check());
}

#[test]
fn goal_json_both_formats() {
    let p = Path::new("goal.json");
    let new = r#"{"cookies_1": [{"state_pair": ["PICK", "cookies_1"], "task_step": 0},
                               {"state_pair": ["in", "cookies_1", "basket_1_contain_region"], "task_step": 1}],
                 "a_1": [{"state_pair": ["open"], "task_step": 2}]}"#;
    let (items, warnings) = parse_goal_json(p, new).unwrap();
    assert_eq!(items.len(), 2);
    assert_eq!(items[0].pred, Predicate::Pick("cookies_1".into()));
    assert_eq!(items[1].task_step, 1);
    assert_eq!(
        warnings.len(),
        1,
        "a one-word item is dropped with a warning"
    );
    assert!(warnings[0].message.contains("1 words"), "{}", warnings[0]);
    let old = r#"{"wine_bottle_1": [["pick", "wine_bottle_1"], ["on", "wine_bottle_1", "plate_1"]], "z_1": [["pick", "z_1"]]}"#;
    let (items, _) = parse_goal_json(p, old).unwrap();
    assert_eq!(
        items.iter().map(|i| i.task_step).collect::<Vec<_>>(),
        [0, 1, 0]
    );
    assert_eq!(items[2].object, "z_1", "key order is kept, not sorted");
}

#[test]
fn description_grammar() {
    let d = parse_description(
        "Task: tidy up\n\nStep: pick up the cookies from coffee table\n[0, 310]\nRelated Objects: cookies\n\
         Step 2: place down the cookies into basket\n[ 310 , 575 ]\nStep: no bracket here\nRelated Objects: plate\nTask: ignored second task line\n",
    );
    assert_eq!(d.task.as_deref(), Some("tidy up"));
    assert_eq!(d.steps.len(), 3);
    assert_eq!(d.steps[0].1.map(|a| (a.start, a.end)), Some((0, 310)));
    assert_eq!(d.steps[1].0, "place down the cookies into basket");
    assert_eq!(d.steps[1].1.map(|a| a.start), Some(310));
    assert_eq!(d.steps[2].1, None);
    assert_eq!(d.steps[2].2, ["plate"]);
    assert_eq!(d.missing_brackets, [8]);
}

fn drawer_task() -> Task {
    starter()
        .into_iter()
        .find(|t| t.spec.id == "ideal_kitchen_drawer_stove")
        .unwrap()
}

fn broken_case(name: &str, edit: impl Fn(&Path)) -> String {
    let t = &starter()[0];
    let root = scratch(name);
    let dir = root.join("Ideal").join("case1");
    case_folder::export(t, &dir).unwrap();
    edit(&dir);
    match case_folder::import(&dir, None) {
        Ok(i) => format!(
            "ok; check: {:?}",
            i.task.check().first().map(ToString::to_string)
        ),
        Err(e) => e.to_string(),
    }
}

#[test]
fn broken_files_get_precise_errors() {
    let e = broken_case("badjson", |d| {
        std::fs::write(
            d.join("goal.json"),
            "{\n  \"a_1\": [\n    {\"state_pair\": [\"pick\", \"a_1\"],, }\n  ]\n}\n",
        )
        .unwrap()
    });
    assert!(
        e.contains("goal.json:3:") && e.contains("goal.json:"),
        "{e}"
    );
    let e = broken_case("unknown", |d| {
        let g = std::fs::read_to_string(d.join("goal.json")).unwrap();
        let first = g.lines().nth(2).unwrap().to_string();
        std::fs::write(
            d.join("goal.json"),
            g.replacen(
                &first,
                &first.replace("_1\"]", "_9\"]").replacen("_1", "_9", 1),
                1,
            ),
        )
        .unwrap();
    });
    assert!(
        e.contains("goal.json:") && e.contains("_9") && e.contains("does not declare"),
        "{e}"
    );
    let e = broken_case("step", |d| {
        let g = std::fs::read_to_string(d.join("goal.json")).unwrap();
        std::fs::write(
            d.join("goal.json"),
            g.replacen("\"task_step\": 0", "\"task_step\": 42", 1),
        )
        .unwrap();
    });
    assert!(e.contains("task_step 42") && e.contains("steps"), "{e}");
    let e = broken_case("nobddl", |d| {
        for f in std::fs::read_dir(d).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|x| x == "bddl") {
                std::fs::remove_file(p).unwrap();
            }
        }
    });
    assert!(e.contains("no *.bddl"), "{e}");
    let e = broken_case("bddlsyntax", |d| {
        for f in std::fs::read_dir(d).unwrap() {
            let p = f.unwrap().path();
            if p.extension().is_some_and(|x| x == "bddl") {
                let s = std::fs::read_to_string(&p).unwrap();
                std::fs::write(&p, s.replacen("(:init", "(:init (On plate_1", 1)).unwrap();
            }
        }
    });
    assert!(e.contains(".bddl") && e.contains("line"), "{e}");
}

#[test]
fn task_json_errors_name_the_line_and_field() {
    let t = &drawer_task();
    let dir = scratch("taskjson");
    t.save(&dir).unwrap();
    let s = std::fs::read_to_string(dir.join("task.json")).unwrap();
    std::fs::write(
        dir.join("task.json"),
        s.replacen("\"instruction\"", "\"instructoin\"", 1),
    )
    .unwrap();
    let e = Task::load(&dir).unwrap_err().to_string();
    assert!(e.contains("task.json:") && e.contains("instructoin"), "{e}");
    std::fs::write(
        dir.join("task.json"),
        s.replacen("pick(butter_1)", "pick(buter_1)", 1),
    )
    .unwrap();
    let t2 = Task::load(&dir).unwrap();
    let problems = t2.check();
    assert!(
        problems.iter().any(|p| p.message.contains("'buter_1'")),
        "{problems:?}"
    );
    std::fs::write(
        dir.join("task.json"),
        s.replacen("pick(butter_1)", "grab(butter_1)", 1),
    )
    .unwrap();
    let e = Task::load(&dir).unwrap_err().to_string();
    assert!(
        e.contains("unknown action type") && e.contains("task.json:"),
        "{e}"
    );
}

#[test]
fn the_canonical_plan_is_verified_symbolically() {
    let t = &drawer_task();
    let dir = scratch("verify");
    t.save(&dir).unwrap();
    let s = std::fs::read_to_string(dir.join("task.json")).unwrap();
    // Swap the first two steps' skills: picking the butter before opening is fine, but the goals
    // then come true out of step order.
    let s2 = s.replacen(
        "open(wooden_cabinet_1_top_region)",
        "close(wooden_cabinet_1_top_region)",
        1,
    );
    std::fs::write(dir.join("task.json"), s2).unwrap();
    let problems = Task::load(&dir).unwrap().check();
    assert!(
        problems
            .iter()
            .any(|p| p.message.contains("canonical plan fails") && p.message.contains("step 1")),
        "{problems:?}"
    );
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The first starter task exported as a case folder whose steps start at frames 0, 2, 4, ...
/// (inside the 12-frame fixture demonstrations), with `demo` copied in as `demo.hdf5`; the case
/// folder lives as long as the returned scratch folder.
fn case_with_demo(name: &str, demo: Option<&str>) -> (Task, PathBuf, Scratch) {
    let mut t = starter()[0].clone();
    t.spec.anchors = (0..t.spec.steps.len() as u64)
        .map(|s| cerebra_world::Anchor {
            start: 2 * s,
            end: 2 * s + 2,
        })
        .collect();
    let root = scratch(name);
    let dir = root.join("Ideal").join("case1");
    case_folder::export(&t, &dir).unwrap();
    if let Some(f) = demo {
        std::fs::copy(fixture(f), dir.join("demo.hdf5")).unwrap();
    }
    (t, dir, root)
}

#[test]
fn demo_states_are_the_anchors() {
    for f in ["demo_plain.hdf5", "demo_gzip.hdf5"] {
        let (t, dir, _root) = case_with_demo("demo", Some(f));
        let back = case_folder::import(&dir, None).unwrap();
        assert!(back.warnings.is_empty(), "{:?}", back.warnings);
        let task = back.task;
        assert_eq!(
            task.anchor_source(),
            AnchorSource::Demo {
                frames: 12,
                width: 9
            }
        );
        let a = task.anchor_states().unwrap();
        assert_eq!(a.states.len(), t.spec.steps.len());
        for (s, state) in a.states.iter().enumerate() {
            // The fixture's rule: states[t, j] = t + j / 100, and step s starts at frame 2 s.
            let want: Vec<f64> = (0..9).map(|j| (2 * s) as f64 + j as f64 / 100.0).collect();
            assert_eq!(state, &want, "{f}, step {s}");
        }
        // Export writes the demonstration back; importing that gives the same states.
        let again = dir.parent().unwrap().join("again");
        case_folder::export(&task, &again).unwrap();
        let back2 = case_folder::import(&again, None).unwrap().task;
        assert_eq!(back2.demo, task.demo);
        // A task folder keeps it too.
        let folder = dir.parent().unwrap().join("task");
        task.save(&folder).unwrap();
        assert_eq!(Task::load(&folder).unwrap().demo, task.demo);
    }
}

#[test]
fn without_demo_the_anchors_are_replayed() {
    let (_, dir, _root) = case_with_demo("nodemo", None);
    let task = case_folder::import(&dir, None).unwrap().task;
    assert_eq!(task.anchor_source(), AnchorSource::SymbolicReplay);
    assert!(task.anchor_states().is_none());
    assert!(task.anchors().is_ok());
    assert!(!dir.join("demo.hdf5").exists());
}

#[test]
fn broken_demos_fail_the_import_naming_file_and_dataset() {
    let (_, dir, _root) = case_with_demo("baddemo", Some("demo_gzip.hdf5"));
    let path = dir.join("demo.hdf5");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = case_folder::import(&dir, None).unwrap_err().to_string();
    assert!(e.contains("demo.hdf5") && e.contains("truncated"), "{e}");
    std::fs::write(&path, b"garbage").unwrap();
    let e = case_folder::import(&dir, None).unwrap_err().to_string();
    assert!(e.contains("demo.hdf5") && e.contains("HDF5"), "{e}");
    std::fs::copy(fixture("demo_0_only.hdf5"), &path).unwrap();
    let e = case_folder::import(&dir, None).unwrap_err().to_string();
    assert!(
        e.contains("demo.hdf5") && e.contains("data/demo_1/states"),
        "{e}"
    );
    // Start frames beyond the demonstration.
    std::fs::copy(fixture("demo_plain.hdf5"), &path).unwrap();
    let d = std::fs::read_to_string(dir.join("task_description.txt")).unwrap();
    std::fs::write(
        dir.join("task_description.txt"),
        d.replacen("[2, 4]", "[30, 60]", 1),
    )
    .unwrap();
    let e = case_folder::import(&dir, None).unwrap_err().to_string();
    assert!(
        e.contains("data/demo_1/states") && e.contains("step 2 starts at frame 30"),
        "{e}"
    );
}

fn released(case: &str) -> case_folder::Imported {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/released");
    case_folder::import(&dir.join(case), None).unwrap()
}

#[test]
fn cases_in_the_released_shape_import_and_replay() {
    let ideal = released("Ideal/case1");
    let t = &ideal.task;
    let skills: Vec<String> = t.spec.steps.iter().map(|s| s.skill.to_string()).collect();
    assert_eq!(
        skills,
        [
            "pick(cream_cheese_1)",
            // The cream cheese's chain ends with the pour: the step's own place leaves it there.
            "stack(cream_cheese_1, akita_black_bowl_1)",
            "pick(tomato_sauce_1)",
            "pour(tomato_sauce_1, plate_1)",
            "place_in(tomato_sauce_1, coffee_table_table_region)",
            "turn_on(flat_stove_1)",
            "pick(chefmate_8_frypan_1)",
            "place_in(chefmate_8_frypan_1, flat_stove_1_cook_region)",
        ]
    );
    // Capitalised verbs are read, the fixture is a related object, the undeclared site is a
    // warning and a region of the stove.
    assert_eq!(
        t.spec.steps[1].goals[0].pred,
        Predicate::Pour("cream_cheese_1".into(), "akita_black_bowl_1".into())
    );
    assert_eq!(t.spec.steps[5].related_objects, ["flat_stove_1"]);
    assert!(
        ideal
            .warnings
            .iter()
            .any(|w| w.to_string().contains("flat_stove_1_cook_region")
                && w.to_string().contains("does not declare")),
        "{:?}",
        ideal.warnings
    );
    assert_eq!(
        t.implied_regions(),
        [("flat_stove_1_cook_region", "flat_stove_1")]
    );
    assert!(t.check().is_empty(), "{:?}", t.check());
    assert!(!ideal.index_steps);

    let exe = released("Memory_Execution/case1");
    let t = &exe.task;
    assert!(exe.warnings.is_empty(), "{:?}", exe.warnings);
    // The step with no goal is still a step: a pour over the table, crediting nothing.
    assert!(t.spec.steps[3].goals.is_empty());
    assert_eq!(
        t.spec.steps[3].skill.to_string(),
        "pour(milk_1, coffee_table_table_region)"
    );
    assert_eq!(
        t.spec.steps[5].skill.to_string(),
        "open(wooden_cabinet_1_top_region)"
    );
    assert_eq!(t.spec.memory.hidden_objects, ["butter_2"]);
    assert!(t.check().is_empty(), "{:?}", t.check());
    // The same case name in two type folders is two tasks.
    assert_eq!(ideal.task.spec.id, exe.task.spec.id);
    assert_ne!(ideal.task.spec.key(), exe.task.spec.key());
    assert_eq!(exe.task.spec.key(), "Memory_Execution/case1");

    // The old list format is read with RC's index attribution and reported.
    let mix = released("Mix/case1");
    assert!(mix.index_steps);
    assert!(
        mix.warnings
            .iter()
            .any(|w| w.to_string().contains("old list format")),
        "{:?}",
        mix.warnings
    );
    assert_eq!(
        mix.task.spec.steps[1].goals[0].pred,
        Predicate::Pour("cream_cheese_1".into(), "akita_black_bowl_1".into())
    );
    assert!(mix.task.check_plan().is_some());
}
