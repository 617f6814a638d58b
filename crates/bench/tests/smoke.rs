use cerebra_bench::episode::*;
use cerebra_bench::starter::starter_tasks;
use cerebra_planners::{GtPlanner, Planner, SymbolicPlanner};

#[test]
fn smoke() {
    let tasks = starter_tasks().unwrap();
    for sw in [Switching::Anchor, Switching::Free] {
        for t in &tasks {
            let anchors = t.anchors().unwrap();
            let key = EpisodeKey { task: t.spec.id.clone(), task_type: t.spec.task_type, trial: 0, seed: 1 };
            let cfg = EpisodeConfig { switching: sw, ..EpisodeConfig::default() };
            let mut gt = GtPlanner::new(gt_steps(t));
            let r = run_episode(t, &anchors, &mut gt, &cfg, key.clone());
            let mut sy = SymbolicPlanner::new(true);
            let r2 = run_episode(t, &anchors, &mut sy as &mut dyn Planner, &cfg, key);
            println!("{sw:?} {:32} gt sr={:.2} succ={} qa={}/{} dec={}/{} | sym sr={:.2} succ={} len={} exp={} qa={}/{} dec={}/{} {:?}",
                t.spec.id, r.sr(), r.success, r.qa_correct, r.qa_total, r.decisions_correct, r.decisions_total,
                r2.sr(), r2.success, r2.len, r2.explore_actions, r2.qa_correct, r2.qa_total, r2.decisions_correct, r2.decisions_total, r2.reason);
        }
    }
}
