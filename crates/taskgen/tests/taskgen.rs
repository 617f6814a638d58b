//! The generation pipeline: determinism, the compile rules, rejection at every stage (the LLM
//! cascade against a local server speaking the chat-completions wire protocol), resumable runs,
//! and one verification by execution in physics.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use cerebra_bench::starter::{Draft, SceneDef, compile};
use cerebra_planners::mock_server::{MockServer, Reply};
use cerebra_taskgen::embedded::{LEN_MEAN, candidate};
use cerebra_taskgen::llm::{Cascade, CascadeConfig};
use cerebra_taskgen::pipeline::{self, Embedded, GenConfig, Quiet, VerifyLevel};
use cerebra_taskgen::scenes::{
    COFFEE, COFFEE_CABINET, COFFEE_MICROWAVE, COFFEE_SHORT, LIVING_ROOM,
};
use cerebra_taskgen::scripted_model;
use cerebra_taskgen::stats::SuiteStats;
use cerebra_taskgen::verify::{self, Stage};
use cerebra_world::{ActionType, MemoryNotes, TaskType};
use serde_json::Value;

use cerebra_testkit::Scratch;

fn scratch(name: &str) -> Scratch {
    Scratch::new(&format!("cerebra-taskgen-{}-{name}", std::process::id()))
}

fn spec_json(d: &Draft) -> String {
    let t = compile(d).expect("compiles");
    serde_json::to_string(&t.spec).unwrap() + &t.bddl
}

#[test]
fn same_seed_same_tasks_and_other_seeds_differ() {
    let mut same = 0;
    for t in TaskType::ALL {
        for i in 0..5 {
            let a = candidate(7, t, None, i, &[], LEN_MEAN);
            let b = candidate(7, t, None, i, &[], LEN_MEAN);
            assert_eq!(spec_json(&a.draft), spec_json(&b.draft), "{}", a.id);
            let c = candidate(8, t, None, i, &[], LEN_MEAN);
            same += usize::from(spec_json(&a.draft) == spec_json(&c.draft).replace("_s8_", "_s7_"));
        }
    }
    assert!(
        same < 10,
        "{same} of 30 candidates did not change with the seed"
    );
}

#[test]
fn generated_candidates_pass_the_symbolic_loop_and_cover_the_paper_statistics() {
    let mut tasks = Vec::new();
    let mut rejected = 0;
    for t in TaskType::ALL {
        for i in 0..25 {
            let c = candidate(11, t, None, i, &[], LEN_MEAN);
            let task =
                verify::compile_checked(&c.draft, None).expect("the generator's drafts compile");
            match verify::verify_symbolic(&task) {
                Ok(()) => tasks.push(task),
                Err(_) => rejected += 1,
            }
            if t.is_memory() {
                assert!(!c.draft.memory.hidden_objects.is_empty(), "{}", c.id);
            }
        }
    }
    assert!(
        rejected * 10 < 150,
        "{rejected} of 150 rejected symbolically"
    );
    let s = SuiteStats::of(&tasks);
    assert!(
        (7.0..=12.0).contains(&s.mean_steps),
        "mean steps {}",
        s.mean_steps
    );
    // The paper's range: from 2 steps to over 20.
    assert!(s.min_steps >= 2 && s.max_steps > 20, "{s:?}");
    // Tasks keep to a theme (the paper: 3.5 action categories per task); without it they use
    // more than five.
    assert!(
        s.mean_categories_per_task < 5.0,
        "{} action categories per task",
        s.mean_categories_per_task
    );
    // RoboCerebraBench's make-up: most tasks on the coffee table, a few in the kitchen; pour
    // one of the commonest steps.
    let coffee = s.per_problem["libero_coffee_table_manipulation"];
    let kitchen = s.per_problem["libero_kitchen_tabletop_manipulation"];
    assert_eq!(s.per_problem.len(), 2, "{:?}", s.per_problem);
    assert!(coffee > 3 * kitchen, "{:?}", s.per_problem);
    let steps: usize = s.action_counts.values().sum();
    assert!(
        s.action_counts["pour"] * 12 > steps,
        "{} pours in {steps} steps",
        s.action_counts["pour"]
    );
    // Things are set down `in` a region, as RoboCerebraBench writes it: `place_on` only where
    // `place_in` is skipped.
    assert_eq!(s.action_counts["place_on"], 0, "{:?}", s.action_counts);
    // Every action type is generated somewhere: the scenes drawn by default, those only named
    // (the living room's plate is the only slide its zones credit), and `place_on` without
    // `place_in`.
    let mut named = tasks;
    for scene in cerebra_taskgen::scenes::SCENES
        .iter()
        .filter(|s| s.weight == 0)
    {
        for i in 0..10 {
            let c = candidate(11, TaskType::Ideal, Some(scene), i, &[], LEN_MEAN);
            named.push(verify::compile_checked(&c.draft, None).expect("compiles"));
        }
    }
    for i in 0..10 {
        let c = candidate(
            11,
            TaskType::Ideal,
            None,
            i,
            &[ActionType::PlaceIn],
            LEN_MEAN,
        );
        let t = verify::compile_checked(&c.draft, None).expect("compiles");
        assert!(
            t.spec
                .steps
                .iter()
                .all(|s| s.skill.action != ActionType::PlaceIn),
            "{}",
            c.id
        );
        named.push(t);
    }
    let all = SuiteStats::of(&named);
    for a in ActionType::ALL {
        assert!(
            all.action_counts[a.name()] > 0,
            "no {} step in {all:?}",
            a.name()
        );
    }
}

#[test]
fn no_object_is_put_back_where_it_was_picked_up() {
    // A pick followed by a placement whose goal already held before the pick (a pour in
    // between excepted) moves nothing: a planner reading the goal would skip both steps.
    let mut placements = 0;
    for t in TaskType::ALL {
        for i in 0..25 {
            let c = candidate(5, t, None, i, &[], LEN_MEAN);
            let task = verify::compile_checked(&c.draft, None).expect("compiles");
            let Ok(anchors) = task.anchors() else {
                continue;
            };
            let steps = &task.spec.steps;
            for (p, step) in steps.iter().enumerate() {
                use ActionType::*;
                if !matches!(step.skill.action, PlaceOn | PlaceIn | Stack) {
                    continue;
                }
                let o = step.skill.object();
                let Some(k) = (0..p)
                    .rev()
                    .find(|&k| steps[k].skill.action == Pick && steps[k].skill.object() == o)
                else {
                    continue;
                };
                if steps[k..p].iter().any(|s| s.skill.action == Pour) {
                    continue;
                }
                placements += 1;
                let before = &anchors[k];
                assert!(
                    !step.goals.iter().all(|g| before.eval(&task.info, &g.pred)),
                    "{}: step {} ({}) puts the {o} back where step {} picked it up",
                    c.id,
                    p + 1,
                    step.skill,
                    k + 1
                );
            }
        }
    }
    assert!(placements > 100, "{placements} placements looked at");
}

#[test]
fn a_pick_names_where_the_object_was_put() {
    // A step instruction is all a System 1 sees: "from the table" for an object on the cabinet
    // sends it to the wrong place.
    let mut looked = 0;
    for t in TaskType::ALL {
        for i in 0..25 {
            let c = candidate(5, t, None, i, &[], LEN_MEAN);
            let scene = cerebra_taskgen::scenes::scene(c.scene).expect("a known scene");
            let mut put: std::collections::BTreeMap<String, String> = Default::default();
            for (instr, skill, _) in &c.draft.steps {
                let k = cerebra_world::Skill::parse(skill).unwrap();
                let o = k.object().to_string();
                match k.action {
                    ActionType::Pick => {
                        if let Some(r) = put.remove(&o)
                            && let Some((_, phrase)) = scene.spots.iter().find(|(s, _)| *s == r)
                        {
                            looked += 1;
                            assert!(
                                instr.ends_with(&format!("from {phrase}")),
                                "{}: \"{instr}\" for the {o} put on {r}",
                                c.id
                            );
                        }
                    }
                    ActionType::PlaceOn | ActionType::PlaceIn | ActionType::Stack => {
                        put.insert(o, k.args[1].clone());
                    }
                    _ => {}
                }
            }
        }
    }
    assert!(looked > 10, "{looked} picks of a moved object looked at");
}

#[test]
fn the_committed_suite_is_what_the_generator_writes() {
    // Every task folder of suite/robocerebra is its candidate, rebuilt from the seed, type and
    // index its gen.json records: a generator change that alters the suite fails here until the
    // suite is regenerated.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../suite/robocerebra");
    let mut n = 0;
    for split in ["test", "train"] {
        for dir in cerebra_world::discover(&root.join(split)) {
            let prov: Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join("gen.json")).unwrap())
                    .unwrap();
            assert_eq!(
                prov["generator"],
                cerebra_taskgen::embedded::GENERATOR,
                "{dir:?}"
            );
            let t = dir
                .parent()
                .and_then(|p| p.file_name())
                .and_then(|f| TaskType::parse(&f.to_string_lossy()))
                .expect("a task type folder");
            let c = candidate(
                prov["seed"].as_u64().unwrap(),
                t,
                None,
                prov["index"].as_u64().unwrap(),
                &[],
                LEN_MEAN,
            );
            let task = verify::compile_checked(&c.draft, None).expect("compiles");
            let committed: Value =
                serde_json::from_str(&std::fs::read_to_string(dir.join("task.json")).unwrap())
                    .unwrap();
            assert_eq!(
                serde_json::to_value(&task.spec).unwrap(),
                committed,
                "{dir:?}"
            );
            let bddl = std::fs::read_to_string(dir.join(&task.spec.scene)).unwrap();
            assert_eq!(task.bddl, bddl, "{dir:?}");
            n += 1;
        }
    }
    assert_eq!(n, 160);
}

#[test]
fn a_hidden_object_starts_inside_its_drawer() {
    // LIBERO's sampler drops the pudding from its bottom_site offset (6 cm) above the top
    // drawer's region: it comes to rest on the cabinet, in view (RoboCerebra's `In`, 5 cm higher
    // than the region, still calls that inside). Seated, it lies in the drawer.
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let mut d = draft_in(
        &cerebra_taskgen::scenes::KITCHEN,
        &[
            ("open the top drawer", "open(wooden_cabinet_1_top_region)"),
            ("pick up the pudding", "pick(chocolate_pudding_1)"),
        ],
        &["(Open wooden_cabinet_1_top_region)"],
    );
    let region = "wooden_cabinet_1_top_region";
    d.place = vec![("chocolate_pudding_1".into(), region.into())];
    d.memory.hidden_objects = vec!["chocolate_pudding_1".into()];
    let task = verify::compile_checked(&d, None).expect("compiles");
    let scene = cerebra_bench::backend::compose(&task, &home).expect("composes");
    let inside = |sim: &mut cerebra_sim::Sim| {
        for _ in 0..200 {
            sim.step();
        }
        let o = scene.scene.object("chocolate_pudding_1").unwrap();
        cerebra_skills::geometry::strictly_in_region(sim, o, region).unwrap()
    };
    let mut plain = scene.reset(0, None).expect("reset");
    assert!(
        !inside(&mut plain),
        "LIBERO's placement now lands in the drawer"
    );
    let mut seated = scene.reset(0, None).expect("reset");
    let seats = cerebra_bench::backend::hidden_seats(&task, &scene);
    assert_eq!(seats.len(), 1);
    cerebra_bench::backend::seat_hidden(&mut seated, &seats);
    assert!(inside(&mut seated));
    // Verification by execution checks it before the first step.
    let v = verify::verify_physical(&task, &home, 300).expect("verified");
    assert!(v.passed());
}

#[test]
fn an_object_is_stored_beside_one_hidden_in_the_middle_drawer_and_both_come_out() {
    // The middle drawer stands out under the top one: the butter (7.6 cm across the drawer) is
    // taken with the hand lying across the drawer, and the popcorn is set down beside it in the
    // part of the drawer that is out in the open, not at the region's centre where the butter
    // lies nor under the drawer above.
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let middle = "wooden_cabinet_1_middle_region";
    let mut d = draft_in(
        &COFFEE_CABINET,
        &[
            ("open the middle drawer", &format!("open({middle})")),
            ("pick up the popcorn", "pick(popcorn_1)"),
            (
                "put it in the middle drawer",
                &format!("place_in(popcorn_1, {middle})"),
            ),
            ("pick up the butter", "pick(butter_1)"),
            (
                "put it on the table",
                "place_on(butter_1, coffee_table_table_region)",
            ),
        ],
        &[
            &format!("(In popcorn_1 {middle})"),
            "(On butter_1 coffee_table_table_region)",
        ],
    );
    d.place = vec![("butter_1".into(), middle.into())];
    d.memory.hidden_objects = vec!["butter_1".into()];
    let task = verify::compile_checked(&d, None).expect("compiles");
    let v = verify::verify_physical(&task, &home, 300).expect("stored and taken out");
    assert!(v.passed());
    assert_eq!(v.ticks.len(), 5);
}

#[test]
fn the_bowl_is_heated_in_the_microwave_on_the_coffee_table_within_the_released_budget() {
    // The door is opened with the handle bar held across, the bowl set inside, and the door
    // pushed shut: every step within the 150 control steps the released evaluator gives.
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let heat = "microwave_1_heating_region";
    let d = draft_in(
        &COFFEE_MICROWAVE,
        &[
            ("open the microwave", "open(microwave_1)"),
            ("pick up the bowl", "pick(akita_black_bowl_1)"),
            (
                "put it in the microwave",
                &format!("place_in(akita_black_bowl_1, {heat})"),
            ),
            ("close the microwave", "close(microwave_1)"),
        ],
        &[
            &format!("(In akita_black_bowl_1 {heat})"),
            "(Close microwave_1)",
        ],
    );
    let task = verify::compile_checked(&d, None).expect("compiles");
    let v = verify::verify_physical(&task, &home, 150).expect("heated within the budget");
    assert!(v.passed());
    assert_eq!(v.ticks.len(), 4);
}

#[test]
fn the_butter_comes_out_of_the_short_cabinets_bottom_drawer_within_the_released_budget() {
    // The short cabinet's pulls are 4.6 mm tall and 1 cm proud of the front: the hand takes one
    // across its width, turned a quarter, and stays above the table 2.6 cm below the bottom
    // drawer's pull; the butter is set down clear of the open drawer's front, and the drawer is
    // pushed shut with the hand turned the nearer way.
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let bottom = "short_cabinet_1_bottom_region";
    let mut d = draft_in(
        &COFFEE_SHORT,
        &[
            ("open the bottom drawer", &format!("open({bottom})")),
            ("pick up the butter", "pick(butter_1)"),
            (
                "put it on the table",
                "place_in(butter_1, coffee_table_table_region)",
            ),
            ("close the bottom drawer", &format!("close({bottom})")),
        ],
        &[
            "(In butter_1 coffee_table_table_region)",
            &format!("(Close {bottom})"),
        ],
    );
    d.place = vec![("butter_1".into(), bottom.into())];
    d.memory.hidden_objects = vec!["butter_1".into()];
    let task = verify::compile_checked(&d, None).expect("compiles");
    let v = verify::verify_physical(&task, &home, 150).expect("taken out within the budget");
    assert!(v.passed());
    assert_eq!(v.ticks.len(), 4);
}

#[test]
fn skipped_action_types_never_appear() {
    let skip = [
        ActionType::Pour,
        ActionType::Push,
        ActionType::Pull,
        ActionType::Lift,
    ];
    for t in TaskType::ALL {
        for i in 0..20 {
            let c = candidate(3, t, None, i, &skip, LEN_MEAN);
            for (_, k, _) in &c.draft.steps {
                let k = cerebra_world::Skill::parse(k).unwrap();
                assert!(!skip.contains(&k.action), "{}: {k}", c.id);
            }
        }
    }
}

fn draft(steps: &[(&str, &str)], goal: &[&str]) -> Draft {
    draft_in(&COFFEE, steps, goal)
}

fn draft_in(scene: &'static SceneDef, steps: &[(&str, &str)], goal: &[&str]) -> Draft {
    Draft {
        id: "t".into(),
        task_type: TaskType::Ideal,
        scene,
        instruction: "pack the soup".into(),
        place: vec![],
        extra: vec![],
        goal: goal.iter().map(|g| g.to_string()).collect(),
        steps: steps
            .iter()
            .map(|(i, k)| (i.to_string(), k.to_string(), false))
            .collect(),
        disturbances: vec![],
        memory: MemoryNotes::default(),
        mismatch: None,
    }
}

#[test]
fn compile_rules_and_their_rejections() {
    let ok = draft(
        &[
            ("pick up the soup", "pick(alphabet_soup_1)"),
            (
                "put it in the basket",
                "place_in(alphabet_soup_1, basket_1_contain_region)",
            ),
        ],
        &["(In alphabet_soup_1 basket_1_contain_region)"],
    );
    let t = verify::compile_checked(&ok, None).unwrap();
    assert_eq!(t.spec.steps.len(), 2);
    assert_eq!(t.spec.anchors.len(), 2);
    assert_eq!(t.spec.steps[1].goals[0].object, "alphabet_soup_1");
    assert_eq!(
        t.spec.steps[1].related_objects,
        vec!["alphabet_soup_1".to_string()]
    );
    assert!(
        t.bddl
            .contains("(In alphabet_soup_1 basket_1_contain_region)")
    );
    verify::verify_symbolic(&t).unwrap();

    let one = draft(
        &[("pick up the soup", "pick(alphabet_soup_1)")],
        &["(Open x)"],
    );
    assert_eq!(
        verify::compile_checked(&one, None).unwrap_err().stage,
        Stage::Compile
    );
    let no_goal = draft(
        &[
            ("a", "pick(alphabet_soup_1)"),
            ("b", "place_on(alphabet_soup_1, plate_1)"),
        ],
        &[],
    );
    assert!(
        verify::compile_checked(&no_goal, None)
            .unwrap_err()
            .reason
            .contains("goal")
    );
    let bad_call = draft(
        &[
            ("a", "grab(alphabet_soup_1)"),
            ("b", "place_on(alphabet_soup_1, plate_1)"),
        ],
        &["(On alphabet_soup_1 plate_1)"],
    );
    assert_eq!(
        verify::compile_checked(&bad_call, None).unwrap_err().stage,
        Stage::Compile
    );

    // Preconditions across steps: placing before picking fails the symbolic loop.
    let order = draft(
        &[
            (
                "put it in the basket",
                "place_in(alphabet_soup_1, basket_1_contain_region)",
            ),
            ("pick up the soup", "pick(alphabet_soup_1)"),
        ],
        &["(In alphabet_soup_1 basket_1_contain_region)"],
    );
    let t = verify::compile_checked(&order, None).unwrap();
    let r = verify::verify_symbolic(&t).unwrap_err();
    assert_eq!(r.stage, Stage::Symbolic);
    assert!(r.reason.contains("step 1"), "{}", r.reason);
    // Postconditions: a BDDL goal the plan does not reach.
    let goal = draft(
        &[
            ("pick up the soup", "pick(alphabet_soup_1)"),
            (
                "put it in the basket",
                "place_in(alphabet_soup_1, basket_1_contain_region)",
            ),
        ],
        &["(On butter_1 plate_1)"],
    );
    let t = verify::compile_checked(&goal, None).unwrap();
    let r = verify::verify_symbolic(&t).unwrap_err();
    assert!(
        r.reason.contains("(on butter_1 plate_1)") || r.reason.contains("On butter_1"),
        "{}",
        r.reason
    );
    // A hidden object in plain sight.
    let mut seen = draft(
        &[
            ("pick up the soup", "pick(alphabet_soup_1)"),
            (
                "put it in the basket",
                "place_in(alphabet_soup_1, basket_1_contain_region)",
            ),
        ],
        &["(In alphabet_soup_1 basket_1_contain_region)"],
    );
    seen.memory.hidden_objects = vec!["butter_1".into()];
    let t = verify::compile_checked(&seen, None).unwrap();
    assert!(
        verify::verify_symbolic(&t)
            .unwrap_err()
            .reason
            .contains("in sight")
    );
}

fn scripted_server() -> MockServer {
    MockServer::start(|r| {
        let prompt = scripted_model::prompt_of(&r.json());
        Reply::chat(&scripted_model::answer(&prompt), 10, 10)
    })
    .expect("a local port")
}

#[test]
fn the_llm_cascade_rejects_flawed_candidates_at_every_stage() {
    let server = scripted_server();
    let out = scratch("llm");
    let cascade = Cascade::new(CascadeConfig {
        base_url: server.url(),
        model: "scripted".into(),
        api_key: Some("sk-test-never-logged".into()),
        timeout_ms: 5000,
        seed: 5,
        scene: None,
    })
    .unwrap();
    let cfg = GenConfig {
        seed: 5,
        count: 4,
        out: out.to_path_buf(),
        types: vec![TaskType::Ideal, TaskType::MemoryExploration],
        verify: VerifyLevel::Symbolic,
        workers: 2,
        step_budget: 600,
        max_candidates: 8,
        home: None,
    };
    let s = pipeline::run(&cascade, &cfg, None, &Quiet).unwrap();
    // Indices 0 and 7 of each type are the scripted model's sound answers.
    assert_eq!(s.written, 4, "{s:?}");
    // Five requests per candidate that reaches stage 5; the stages ask in order.
    let log = server.log();
    let bodies: Vec<Value> = log.iter().map(|r| r.json()).collect();
    assert!(bodies.iter().all(|b| b["model"] == "scripted"));
    assert!(
        log.iter()
            .all(|r| r.header("authorization") == Some("Bearer sk-test-never-logged"))
    );
    let text = std::fs::read_to_string(pipeline::rejections_path(&out)).unwrap();
    let stages: BTreeSet<String> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<Value>(l).unwrap()["stage"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    for want in [
        "task_steps",
        "steps_verification",
        "primitive_actions",
        "affordances",
        "format_verification",
        "symbolic",
    ] {
        assert!(stages.contains(want), "no rejection at {want}: {text}");
    }
    assert!(!text.contains("sk-test"), "the key is never logged");
    // The accepted tasks record the prompt version and load as tasks.
    let found = cerebra_world::discover(&out);
    assert_eq!(found.len(), 4);
    for d in found {
        let g: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("gen.json")).unwrap()).unwrap();
        assert_eq!(g["prompt_version"], "v1");
        let t = cerebra_world::load_any(&d).unwrap();
        assert!(t.check().is_empty());
    }
}

#[test]
fn an_interrupted_run_resumes_without_judging_again() {
    let out = scratch("resume");
    let src = Embedded {
        seed: 4,
        scene: None,
        skip: vec![],
        mean_steps: LEN_MEAN,
    };
    let mut cfg = GenConfig {
        seed: 4,
        count: 6,
        out: out.to_path_buf(),
        types: vec![],
        verify: VerifyLevel::Symbolic,
        workers: 1,
        step_budget: 600,
        max_candidates: 50,
        home: None,
    };
    let first = pipeline::run(&src, &cfg, None, &Quiet).unwrap();
    assert_eq!(first.written, 6);
    let listing = |d: &Path| {
        let mut v: Vec<String> = cerebra_world::discover(d)
            .iter()
            .map(|p| std::fs::read_to_string(p.join("task.json")).unwrap())
            .collect();
        v.sort();
        v
    };
    let before = listing(&out);
    // A larger count judges only the new candidates.
    cfg.count = 12;
    let second = pipeline::run(&src, &cfg, None, &Quiet).unwrap();
    assert_eq!(second.written, 12);
    assert!(second.resumed >= first.judged, "{second:?}");
    assert!(second.judged < 12 + 6, "{second:?}");
    let after = listing(&out);
    assert!(before.iter().all(|t| after.contains(t)));
    // The same run again judges nothing; a task folder of an earlier run that this one does
    // not write (its verdict changed since) is removed, a folder without gen.json is left.
    let stale = out.join("Ideal").join("ideal_coffee_s4_0999");
    let kept = out.join("Ideal").join("notes");
    for d in [&stale, &kept] {
        std::fs::create_dir_all(d).unwrap();
    }
    std::fs::write(stale.join("gen.json"), "{}").unwrap();
    let log = || std::fs::read_to_string(pipeline::rejections_path(&out)).unwrap();
    let logged = log();
    let third = pipeline::run(&src, &cfg, None, &Quiet).unwrap();
    assert_eq!(third.judged, 0);
    // Nothing judged, nothing logged again (duplicates included).
    assert_eq!(log(), logged);
    assert_eq!(
        third.removed,
        vec!["Ideal/ideal_coffee_s4_0999".to_string()]
    );
    assert!(!stale.exists() && kept.exists());
    assert_eq!(listing(&out), after);
}

#[test]
fn verification_by_execution_runs_the_gt_plan_in_physics() {
    let home = cerebra_assets::Install::discover()
        .expect("a cache root")
        .root()
        .to_path_buf();
    let steps = [
        ("pick up the alphabet soup", "pick(alphabet_soup_1)"),
        (
            "place it into the basket",
            "place_in(alphabet_soup_1, basket_1_contain_region)",
        ),
    ];
    let goal = ["(In alphabet_soup_1 basket_1_contain_region)"];
    let ok = draft(&steps, &goal);
    let t = verify::compile_checked(&ok, None).unwrap();
    let v = verify::verify_physical(&t, &home, 600).expect("the scripted System 1 packs the soup");
    assert!(v.passed());
    assert_eq!(v.ticks.len(), 2);
    assert!(v.ticks.iter().all(|&n| n > 0 && n <= 600), "{:?}", v.ticks);
    assert!(
        t.spec.scene.starts_with("COFFEE_TABLESCENE_"),
        "{}",
        t.spec.scene
    );
    // The same packing on the living-room table: the soup stands taller than LIBERO's zone of that
    // table reaches, so the monitor the evaluation runs never credits its pick, and the
    // verification rejects the task although the soup ends in the basket.
    let unseen = draft_in(&LIVING_ROOM, &steps, &goal);
    let t = verify::compile_checked(&unseen, None).unwrap();
    let e = verify::verify_physical(&t, &home, 600).expect_err("an uncredited pick");
    assert!(
        e.reason
            .contains("transitions not credited: (pick alphabet_soup_1)"),
        "{}",
        e.reason
    );
}

/// A source that proposes every embedded candidate twice under two ids.
struct Twice(Embedded);

impl pipeline::Source for Twice {
    fn generator(&self) -> String {
        "twice".into()
    }
    fn prompt_version(&self) -> String {
        "none".into()
    }
    fn propose(
        &self,
        t: TaskType,
        index: u64,
    ) -> Result<cerebra_taskgen::embedded::Candidate, verify::Rejection> {
        let mut c = self.0.propose(t, index / 2)?;
        c.id = format!("{}_{index}", c.id);
        c.draft.id = c.id.clone();
        c.index = index;
        Ok(c)
    }
    fn label(&self, t: TaskType, index: u64) -> (String, &'static str) {
        let (id, scene) = self.0.label(t, index / 2);
        (format!("{id}_{index}"), scene)
    }
}

#[test]
fn a_candidate_repeating_an_accepted_task_is_rejected_as_a_duplicate() {
    let out = scratch("duplicates");
    let src = Twice(Embedded {
        seed: 5,
        scene: None,
        skip: vec![],
        mean_steps: LEN_MEAN,
    });
    for workers in [1, 2] {
        let _ = std::fs::remove_dir_all(&out);
        let cfg = GenConfig {
            seed: 5,
            count: 3,
            out: out.to_path_buf(),
            types: vec![TaskType::Ideal],
            verify: VerifyLevel::Symbolic,
            workers,
            step_budget: 600,
            max_candidates: 20,
            home: None,
        };
        let s = pipeline::run(&src, &cfg, None, &Quiet).unwrap();
        assert_eq!(s.written, 3, "{s:?}");
        let tasks: Vec<String> = cerebra_world::discover(&out)
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        // `<embedded id ending in its index>_<index>`: only the first of each pair is written.
        let first_of_pair = |id: &str| {
            let mut parts = id.rsplit('_');
            let index: u64 = parts.next().unwrap().parse().unwrap();
            let embedded: u64 = parts.next().unwrap().parse().unwrap();
            index == 2 * embedded
        };
        assert!(tasks.iter().all(|id| first_of_pair(id)), "{tasks:?}");
        let log = std::fs::read_to_string(out.join("rejections.jsonl")).unwrap();
        let dups = log.lines().filter(|l| l.contains("\"duplicate\"")).count();
        assert!(dups >= 2, "workers {workers}: {log}");
        assert!(log.contains("the same task as ideal_"), "{log}");
    }
}
