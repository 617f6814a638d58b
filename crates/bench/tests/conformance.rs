//! Conformance with the paper's metrics and the released evaluator's task-type semantics
//! (docs/protocol.md): case folders by type folder, the old goal.json format, the resume
//! rule, disturbances that cost credit, attribution, and what the planner observes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cerebra_bench::episode::{
    Culprit, EpisodeConfig, EpisodeKey, EpisodeRecord, ObservationMode, Protocol, Switching,
    run_episode,
};
use cerebra_bench::metrics::by_type;
use cerebra_bench::run::{ExecOptions, PlannerChoice, RunConfig, Silent, TaskRef, execute};
use cerebra_bench::starter::starter_tasks;
use cerebra_planners::{
    Brief, Decision, GtPlanner, Mode, Observation, Planner, PlannerError, SymbolicPlanner,
};
use cerebra_world::{Mismatch, QaQuery, Skill, Task, TaskType, Trigger, View, case_folder};

use cerebra_testkit::Scratch;

fn scratch(name: &str) -> Scratch {
    let d = Scratch::new(&format!("cerebra-conf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn starter(id: &str) -> Task {
    starter_tasks()
        .unwrap()
        .into_iter()
        .find(|t| t.spec.id == id)
        .unwrap()
}

fn key(t: &Task, trial: u32) -> EpisodeKey {
    EpisodeKey {
        task: t.spec.id.clone(),
        task_type: t.spec.task_type,
        trial,
        seed: 1000 + u64::from(trial),
    }
}

fn episode(t: &Task, planner: &mut dyn Planner, cfg: &EpisodeConfig, trial: u32) -> EpisodeRecord {
    let (anchors, why) = t.replay_anchors();
    assert!(why.is_none(), "{why:?}");
    run_episode(t, &anchors, planner, cfg, key(t, trial))
}

fn run(
    tasks: &[Task],
    planner: PlannerChoice,
    episode: EpisodeConfig,
    trials: u32,
) -> Vec<EpisodeRecord> {
    let cfg = RunConfig {
        backend: "symbolic".into(),
        planner,
        episode,
        trials,
        seed: 7,
        tasks: tasks.iter().map(TaskRef::of).collect(),
        version: "test".into(),
        policy: None,
        policy_config: None,
    };
    execute(
        tasks,
        &cfg,
        &cfg.jobs(),
        &BTreeMap::new(),
        None,
        &Silent,
        &ExecOptions::default(),
    )
    .unwrap()
}

fn mode(protocol: Protocol, switching: Switching) -> EpisodeConfig {
    EpisodeConfig {
        protocol,
        switching,
        ..EpisodeConfig::default()
    }
}

/// One exported case folder, copied under `root/<type>/case1`, with its sidecar removed so that
/// only the released files (and where the folder sits) say what it is.
fn place_case(t: &Task, root: &Path, ty: TaskType) -> PathBuf {
    let dir = root.join(ty.dir_name()).join("case1");
    case_folder::export(t, &dir).unwrap();
    std::fs::remove_file(dir.join(case_folder::SIDECAR)).unwrap();
    dir
}

#[test]
fn the_type_folder_switches_the_released_behaviour_on() {
    // A Memory Exploration task: the butter sits in a closed drawer at the start.
    let base = starter("exp_find_butter_pack");
    let root = scratch("types");
    let cfg = EpisodeConfig::default();
    for ty in TaskType::ALL {
        let dir = place_case(&base, &root, ty);
        let t = case_folder::import(&dir, None).unwrap().task;
        assert_eq!(t.spec.task_type, ty);
        let every: Vec<usize> = t
            .spec
            .disturbances
            .iter()
            .filter_map(|d| match d.when {
                Trigger::EverySegment { from } => Some(from),
                _ => None,
            })
            .collect();
        let r = episode(&t, &mut SymbolicPlanner::new(true), &cfg, 0);
        match ty {
            TaskType::RandomDisturbance => assert_eq!(every, vec![1], "{ty}"),
            TaskType::Mix => assert_eq!(every, vec![2], "{ty}"),
            _ => assert!(every.is_empty(), "{ty}"),
        }
        assert_eq!(
            t.spec.mismatch,
            ty.is_mismatch().then_some(Mismatch::StepsDone { count: 1 }),
            "{ty}"
        );
        // Disturbances move things only in RD and Mix; the lag excludes step 0 only in OM and Mix.
        assert_eq!(r.disturbances > 0, ty.is_disturbed(), "{ty}: {r:?}");
        assert_eq!(r.excluded > 0, ty.is_mismatch(), "{ty}: {r:?}");
        // Memory and Mix cases hide what the closed drawer holds; the others hide nothing.
        let hidden = &t.spec.memory.hidden_objects;
        if ty.is_memory() || ty == TaskType::Mix {
            assert_eq!(hidden, &vec!["butter_1".to_string()], "{ty}");
        } else {
            assert!(hidden.is_empty(), "{ty}");
        }
        // Explore/execute decisions are judged on the memory types only.
        assert_eq!(r.decisions_total > 0, ty.is_memory(), "{ty}: {r:?}");
    }
}

#[test]
fn an_old_format_goal_json_imports_and_evaluates_with_the_released_resume_rule() {
    // Pack three objects into the basket: steps 0..5 are pick/place pairs.
    let base = starter("ideal_living_pack_basket");
    let root = scratch("oldgoal");
    let dir = place_case(&base, &root, TaskType::Ideal);
    // The old format: each object's list, its entries mapped to steps by index in the list, so
    // steps 0 and 1 own every entry and steps 2..5 own none.
    std::fs::write(
        dir.join("goal.json"),
        r#"{
  "alphabet_soup_1": [["pick", "alphabet_soup_1"], ["in", "alphabet_soup_1", "basket_1_contain_region"]],
  "tomato_sauce_1": [["pick", "tomato_sauce_1"], ["in", "tomato_sauce_1", "basket_1_contain_region"]],
  "milk_1": [["PICK", "milk_1"], ["in", "milk_1", "basket_1_contain_region"]]
}
"#,
    )
    .unwrap();
    // Steps without entries take their skill from task_description.json.
    let desc: Vec<serde_json::Value> = base
        .spec
        .steps
        .iter()
        .map(|s| {
            serde_json::json!({"step": format!("Step: {}", s.instruction), "object": "",
                "skill": s.skill.to_string()})
        })
        .collect();
    std::fs::write(
        dir.join("task_description.json"),
        serde_json::to_string_pretty(&desc).unwrap(),
    )
    .unwrap();
    let imp = case_folder::import(&dir, None).unwrap();
    let t = imp.task;
    let owners: Vec<usize> = t.spec.steps.iter().map(|s| s.goals.len()).collect();
    assert_eq!(owners, vec![3, 3, 0, 0, 0, 0]);
    let cfg = mode(Protocol::GtPlan, Switching::Anchor);
    let r = episode(&t, &mut GtPlanner::new(vec![]), &cfg, 0);
    // Segment 0 credits the soup's pick. Segment 1 resumes at step 1, which owns entries, so the
    // step-0 picks of the sauce and the milk are forced; the soup goes in. Steps 2..5 own no entry,
    // so their resumes force nothing: the sauce and the milk going in during segments 3 and 5 are
    // credited to the agent, as the released evaluator credits later steps' transitions.
    assert_eq!((r.credited, r.forced, r.total), (4, 2, 6), "{r:?}");
    assert!(r.success, "{r:?}");
}

#[test]
fn steps_without_goal_entries_or_recorded_skills_are_grounded_from_their_text() {
    let base = starter("ideal_living_pack_basket");
    let root = scratch("ground");
    let dir = place_case(&base, &root, TaskType::Ideal);
    // Old format again: steps 2..5 own no entry, and nothing else records their skill, so the
    // import grounds the step text ("place the tomato sauce in the basket ...").
    std::fs::write(
        dir.join("goal.json"),
        r#"{
  "alphabet_soup_1": [["pick", "alphabet_soup_1"], ["in", "alphabet_soup_1", "basket_1_contain_region"]],
  "tomato_sauce_1": [["pick", "tomato_sauce_1"], ["in", "tomato_sauce_1", "basket_1_contain_region"]],
  "milk_1": [["pick", "milk_1"], ["in", "milk_1", "basket_1_contain_region"]]
}
"#,
    )
    .unwrap();
    let _ = std::fs::remove_file(dir.join("task_description.json"));
    let imp = case_folder::import(&dir, None).unwrap();
    let got: Vec<String> = imp
        .task
        .spec
        .steps
        .iter()
        .map(|s| s.skill.to_string())
        .collect();
    let want: Vec<String> = base
        .spec
        .steps
        .iter()
        .map(|s| s.skill.to_string())
        .collect();
    assert_eq!(got[2..], want[2..]);
    // A step whose text grounds to nothing names the file, the step and why.
    let text = std::fs::read_to_string(dir.join("task_description.txt")).unwrap();
    let first = base.spec.steps[3].instruction.clone();
    std::fs::write(
        dir.join("task_description.txt"),
        text.replace(&first, "juggle the teapot"),
    )
    .unwrap();
    let err = case_folder::import(&dir, None).unwrap_err().to_string();
    assert!(
        err.contains("task_description.txt") && err.contains("step 4"),
        "{err}"
    );
    assert!(err.contains("does not ground"), "{err}");
}

#[test]
fn random_disturbance_costs_a_planner_that_does_not_replan_and_not_one_that_does() {
    let tasks: Vec<Task> = starter_tasks()
        .unwrap()
        .into_iter()
        .filter(|t| t.spec.task_type == TaskType::RandomDisturbance)
        .collect();
    let anchor = mode(Protocol::Hpe, Switching::Anchor);
    // The GT planner issues each step once per segment and never looks again.
    let gt = by_type(&run(&tasks, PlannerChoice::Gt, anchor.clone(), 10));
    let sym = by_type(&run(
        &tasks,
        PlannerChoice::Symbolic { memory: true },
        anchor,
        10,
    ));
    let rd = "Random_Disturbance";
    assert!(gt[rd].SR < 90.0, "{:?}", gt[rd]);
    assert!(sym[rd].SR >= 95.0, "{:?}", sym[rd]);
    // Under HPE the planner is the one that failed to recover.
    assert!(gt[rd].failures.planner > 0);
}

#[test]
fn the_truncated_planner_scores_zero_acc_p_and_partial_credit_separately() {
    let tasks: Vec<Task> = starter_tasks()
        .unwrap()
        .into_iter()
        .filter(|t| t.spec.task_type == TaskType::Ideal)
        .collect();
    let r = by_type(&run(
        &tasks,
        PlannerChoice::Truncated,
        EpisodeConfig::default(),
        2,
    ));
    assert_eq!(r["Ideal"].Acc_P, 0.0);
    assert!(r["Ideal"].Acc_P_partial > 40.0, "{:?}", r["Ideal"]);
}

/// A planner that does the GT plan after one irrelevant subgoal, and records what it was shown.
struct Scripted {
    queue: Vec<Decision>,
    seen: Vec<(ObservationMode, View, bool)>,
}

impl Planner for Scripted {
    fn name(&self) -> String {
        "scripted".into()
    }
    fn begin(&mut self, _: &Brief) -> Result<(), PlannerError> {
        Ok(())
    }
    fn plan(&mut self, o: &Observation) -> Result<Vec<Decision>, PlannerError> {
        self.observe(o);
        Ok(self.queue.clone())
    }
    fn next(&mut self, o: &Observation) -> Result<Decision, PlannerError> {
        self.observe(o);
        Ok(if self.queue.is_empty() {
            Decision::finished()
        } else {
            self.queue.remove(0)
        })
    }
    fn observe(&mut self, o: &Observation) {
        self.seen.push((o.mode, o.view.clone(), o.image.is_some()));
    }
    fn answer(&mut self, _: &str, _: &QaQuery) -> Result<bool, PlannerError> {
        Ok(false)
    }
}

#[test]
fn acc_dec_marks_a_right_mode_on_the_wrong_target() {
    let t = starter("exe_juice_in_drawer");
    let mut queue: Vec<Decision> = vec![Decision::act(
        // The milk plays no part in this task: an execute decision, but on the wrong object.
        Skill::parse("pick(milk_1)").unwrap(),
        Mode::Execute,
    )];
    queue.push(Decision::act(
        Skill::parse("place_on(milk_1, living_room_table_milk_init_region)").unwrap(),
        Mode::Execute,
    ));
    for s in &t.spec.steps {
        queue.push(Decision::act(s.skill.clone(), Mode::Execute));
    }
    let n = queue.len();
    let mut p = Scripted {
        queue,
        seen: vec![],
    };
    let cfg = mode(Protocol::Hpe, Switching::Free);
    let r = episode(&t, &mut p, &cfg, 0);
    assert_eq!(r.decisions_total, n, "{r:?}");
    assert_eq!(r.decisions_mode_correct, n, "{r:?}");
    assert_eq!(r.decisions_correct, n - 2, "{r:?}");
}

#[test]
fn the_observation_mode_decides_what_the_planner_sees() {
    let t = starter("ideal_living_pack_basket");
    for (m, symbolic) in [
        (ObservationMode::Symbolic, true),
        (ObservationMode::Blind, false),
    ] {
        let cfg = EpisodeConfig {
            observation: m,
            ..EpisodeConfig::default()
        };
        let mut p = Scripted {
            queue: t
                .spec
                .steps
                .iter()
                .map(|s| Decision::act(s.skill.clone(), Mode::Execute))
                .collect(),
            seen: vec![],
        };
        episode(&t, &mut p, &cfg, 0);
        assert!(!p.seen.is_empty());
        for (mode, view, image) in &p.seen {
            assert_eq!(*mode, m);
            assert_eq!(view.objects.is_empty(), !symbolic, "{m:?}");
            assert!(!image, "the symbolic backend renders nothing");
        }
    }
}

#[test]
fn the_vla_only_baseline_gives_system_1_the_task_instruction() {
    let t = starter("ideal_living_pack_basket");
    let cfg = mode(Protocol::VlaOnly, Switching::Anchor);
    let r = episode(&t, &mut GtPlanner::new(vec![]), &cfg, 0);
    // The symbolic System 1 executes skills only: nothing is done, and it is the executor's.
    assert_eq!(r.credited, 0);
    assert_eq!(r.len, 0);
    assert_eq!(r.culprit, Some(Culprit::Executor));
    assert!(
        r.reason
            .as_deref()
            .unwrap_or("")
            .contains(&t.spec.instruction),
        "{r:?}"
    );
}
