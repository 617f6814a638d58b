//! RoboCerebra's goal.json monitor, as the problem classes of its LIBERO fork evaluate it
//! (docs/protocol.md §3.1–3.2): per-object ordered goal lists advanced at most one item per
//! check, the pseudo-predicates `pick` and `pour` that watch an object over time, the
//! leave-the-table rule, and the skip-orientation flag a resume sets.
//!
//! [`GoalMonitor::eval_item`] evaluates one goal.json item (`[verb, subj]` or
//! `[verb, subj, target]`) against the simulator; [`GoalMonitor::check`] is the fork's
//! `_check_success(goal)`, which a physical backend calls after every env step.
//!
//! What differs between the fork's three classes ([`MonitorRules::of`]):
//! - the pour turn threshold: 0.2 in the coffee-table class, 0.1 in kitchen and study;
//! - the leave-the-table rule compares the target with the name `coffee_table_table_region` in all
//!   three classes (kitchen and study copy it verbatim), so it applies only in the coffee-table
//!   scene; elsewhere `in <table>_table_region` is evaluated directly;
//! - the skip-orientation flag: the coffee-table and study classes clear it at the end of every
//!   check, kitchen only when a pick consumes it.

use std::collections::BTreeMap;

use cerebra_assets::robocerebra::COMMON_CHECK_INSIDE_REGIONS;

use cerebra_scene::{ComposedScene, ProblemClass};
use cerebra_sim::Sim;

use crate::predicates::eval_atom;
use crate::{EnvError, body_of};

/// `pick_log_length`: entries kept in the pick and pour logs.
pub const PICK_LOG: usize = 40;
/// Pick: the object's quaternion may change at most this much (raw 2-norm) over the log.
pub const PICK_QUAT_THRESHOLD: f64 = 0.1;
/// Pour: the two bodies must come closer than this at some time in the log.
pub const POUR_DISTANCE: f64 = 0.3;
/// Pour quaternion change threshold in the coffee-table class (`DEFAULT_POUR_QUAT_THRESHOLD`).
pub const POUR_QUAT_THRESHOLD_COFFEE: f64 = 0.2;
/// Pour quaternion change threshold in the kitchen and study classes.
pub const POUR_QUAT_THRESHOLD: f64 = 0.1;
/// The table-region name the fork's leave-the-table rule compares with, in all three classes.
pub const TABLE_RULE_REGION: &str = "coffee_table_table_region";

/// Targets of the fork's `MULTI_REGION_OBJECT_REGIONS`: a 3-item goal naming one of these as its
/// target is always false there (it looks for region attributes an object state never has).
pub const MULTI_REGION_OBJECTS: [&str; 9] = [
    "microwave_1",
    "short_cabinet_1",
    "short_fridge_1",
    "wooden_cabinet_1",
    "white_cabinet_1",
    "white_storage_box_1",
    "wooden_shelf_1",
    "wooden_two_layer_shelf_1",
    "bowl_drainer_1",
];

/// What one of the fork's classes does differently.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorRules {
    /// The scene's own table region (tracked after the common regions).
    pub table_region: &'static str,
    /// The name the leave-the-table rule compares goal targets with.
    pub table_rule_region: &'static str,
    /// Pour: `a` must turn more than this over the log.
    pub pour_quat_threshold: f64,
    /// The skip-orientation flag is cleared at the end of every check (else only by a pick).
    pub clear_skip_every_check: bool,
}

impl MonitorRules {
    /// The kitchen class's rules.
    pub const KITCHEN: MonitorRules = MonitorRules {
        table_region: "kitchen_table_table_region",
        table_rule_region: TABLE_RULE_REGION,
        pour_quat_threshold: POUR_QUAT_THRESHOLD,
        clear_skip_every_check: false,
    };

    /// The rules of the fork's coffee-table, kitchen and study classes; `None` for the others,
    /// which have no goal.json monitor (the fork's living-room version is overwritten by a second
    /// definition in the same file).
    pub fn of(class: ProblemClass) -> Option<MonitorRules> {
        Some(match class {
            ProblemClass::CoffeeTable => MonitorRules {
                table_region: "coffee_table_table_region",
                table_rule_region: TABLE_RULE_REGION,
                pour_quat_threshold: POUR_QUAT_THRESHOLD_COFFEE,
                clear_skip_every_check: true,
            },
            ProblemClass::Kitchen => MonitorRules::KITCHEN,
            ProblemClass::Study => MonitorRules {
                table_region: "study_table_table_region",
                table_rule_region: TABLE_RULE_REGION,
                pour_quat_threshold: POUR_QUAT_THRESHOLD,
                clear_skip_every_check: true,
            },
            _ => return None,
        })
    }

    /// The rules of `class`, or, for a class the fork gives no goal.json monitor (LIBERO's stock
    /// classes, which Cerebra's own tasks also use), the kitchen class's over the class's own
    /// table region.
    pub fn for_class(class: ProblemClass) -> MonitorRules {
        MonitorRules::of(class).unwrap_or(MonitorRules {
            table_region: match class {
                ProblemClass::LivingRoom => "living_room_table_table_region",
                ProblemClass::Tabletop => "main_table_table_region",
                ProblemClass::Floor => "floor_table_region",
                _ => MonitorRules::KITCHEN.table_region,
            },
            ..MonitorRules::KITCHEN
        })
    }
}

fn qdist(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// State of the pick monitor for one object.
#[derive(Debug, Clone, Default)]
struct PickState {
    log: Vec<[f64; 4]>,
    last_regions: Option<Vec<String>>,
}

/// State of the pour monitor for one object pair.
#[derive(Debug, Clone, Default)]
struct PourState {
    log: Vec<([f64; 3], [f64; 4], [f64; 3])>,
}

/// The pick and pour logs of one episode and the skip-orientation flag.
#[derive(Debug, Clone, Default)]
pub struct Monitors {
    picks: BTreeMap<String, PickState>,
    pours: BTreeMap<(String, String), PourState>,
    /// Skip the quaternion test of the next pick (set after a teleport).
    pub skip_pick_quat_once: bool,
    /// Whether a pick that uses the flag also clears it (the kitchen class); otherwise the flag
    /// stays until the end of the check.
    pub pick_consumes_skip: bool,
}

impl Monitors {
    /// Empty logs under `rules`: where the class does not clear the skip flag after every check,
    /// the pick that uses it consumes it.
    pub fn new(rules: &MonitorRules) -> Monitors {
        Monitors {
            pick_consumes_skip: !rules.clear_skip_every_check,
            ..Monitors::default()
        }
    }

    /// Clears every log and the flag.
    pub fn reset(&mut self) {
        self.picks.clear();
        self.pours.clear();
        self.skip_pick_quat_once = false;
    }

    /// One evaluation of `(pick obj)`: `quat` is the object's body quaternion, `regions` the
    /// tracked regions containing it now (empty for none). True when the object was in some
    /// tracked region at the previous evaluation and is in none now, and its orientation changed
    /// by at most the threshold over the log (unless the skip flag is set). The last regions are
    /// updated on every evaluation; the first one only records them.
    pub fn pick(&mut self, obj: &str, quat: [f64; 4], regions: &[String]) -> bool {
        let st = self.picks.entry(obj.to_string()).or_default();
        st.log.push(quat);
        if st.log.len() > PICK_LOG {
            st.log.remove(0);
        }
        let curr: Vec<String> = if regions.is_empty() {
            vec!["None".into()]
        } else {
            regions.to_vec()
        };
        let Some(prev) = st.last_regions.replace(curr.clone()) else {
            return false;
        };
        let none = ["None".to_string()];
        let lifted = prev != none && curr == none;
        if !lifted {
            return false;
        }
        if self.skip_pick_quat_once {
            if self.pick_consumes_skip {
                self.skip_pick_quat_once = false;
            }
            return true;
        }
        match (st.log.first(), st.log.last()) {
            (Some(a), Some(b)) if st.log.len() >= 2 => qdist(b, a) <= PICK_QUAT_THRESHOLD,
            _ => true,
        }
    }

    /// One evaluation of `(pour a b)` with body positions and `a`'s quaternion. True once the
    /// 40-entry log is full, the bodies came within 0.3 m, and `a` turned more than `threshold`
    /// between the first and the last entry.
    pub fn pour(
        &mut self,
        a: &str,
        b: &str,
        pa: [f64; 3],
        qa: [f64; 4],
        pb: [f64; 3],
        threshold: f64,
    ) -> bool {
        let st = self
            .pours
            .entry((a.to_string(), b.to_string()))
            .or_default();
        st.log.push((pa, qa, pb));
        if st.log.len() > PICK_LOG {
            st.log.remove(0);
        }
        if st.log.len() < PICK_LOG {
            return false;
        }
        let min_d = st
            .log
            .iter()
            .map(|(p1, _, p2)| {
                ((p1[0] - p2[0]).powi(2) + (p1[1] - p2[1]).powi(2) + (p1[2] - p2[2]).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        let turned = qdist(&st.log[st.log.len() - 1].1, &st.log[0].1);
        min_d < POUR_DISTANCE && turned > threshold
    }
}

/// One goal.json: per object key, its items in completion order (`[verb, subj(, target)]`, verb
/// lower-case), keys in file order.
pub type GoalLists = Vec<(String, Vec<Vec<String>>)>;

/// What one check returns: the fork's `(completion, total_completed, all_done)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckResult {
    /// Per goal key, the percentage of its items completed.
    pub completion: Vec<(String, f64)>,
    /// Items completed over all keys (resume-forced ones included).
    pub total_completed: usize,
    /// Every item of every key completed.
    pub all_done: bool,
}

/// RoboCerebra's goal.json monitor for one episode of one scene.
#[derive(Debug, Clone)]
pub struct GoalMonitor {
    rules: MonitorRules,
    tracked: Vec<String>,
    goal: GoalLists,
    progress: Vec<usize>,
    has_left_table: BTreeMap<String, bool>,
    monitors: Monitors,
}

impl GoalMonitor {
    /// The monitor of `goal` in `scene`, whose class must be the coffee table, kitchen or study.
    /// Tracked regions: the common list, then the scene's table region, each kept only if the
    /// BDDL defines it.
    pub fn new(scene: &ComposedScene, goal: GoalLists) -> Result<GoalMonitor, EnvError> {
        let rules = MonitorRules::of(scene.class)
            .ok_or_else(|| EnvError::NoMonitor(format!("{:?}", scene.class)))?;
        let keys: Vec<String> = scene.spec.regions.iter().map(|r| r.key()).collect();
        let tracked = COMMON_CHECK_INSIDE_REGIONS
            .iter()
            .map(|(c, s)| format!("{c}_1_{s}"))
            .chain([rules.table_region.to_string()])
            .filter(|r| keys.iter().any(|k| k == r))
            .collect();
        let goal: GoalLists = goal
            .into_iter()
            .map(|(k, items)| {
                let items = items
                    .into_iter()
                    .map(|mut it| {
                        if let Some(v) = it.first_mut() {
                            *v = v.to_lowercase();
                        }
                        it
                    })
                    .collect();
                (k, items)
            })
            .collect();
        let progress = vec![0; goal.len()];
        Ok(GoalMonitor {
            rules,
            tracked,
            goal,
            progress,
            has_left_table: BTreeMap::new(),
            monitors: Monitors::new(&rules),
        })
    }

    /// The class's rules.
    pub fn rules(&self) -> MonitorRules {
        self.rules
    }

    /// The tracked regions, in the fork's order.
    pub fn tracked_regions(&self) -> &[String] {
        &self.tracked
    }

    /// The goal lists.
    pub fn goal(&self) -> &GoalLists {
        &self.goal
    }

    /// Items completed per goal key, in key order.
    pub fn progress(&self) -> impl Iterator<Item = (&str, usize)> {
        self.goal
            .iter()
            .zip(&self.progress)
            .map(|((k, _), &p)| (k.as_str(), p))
    }

    /// Whether the leave-the-table rule has seen `obj` leave the table.
    pub fn has_left_table(&self, obj: &str) -> bool {
        self.has_left_table.get(obj).copied().unwrap_or(false)
    }

    /// The skip-orientation flag.
    pub fn skip_pick_quat_once(&self) -> bool {
        self.monitors.skip_pick_quat_once
    }

    /// Sets the skip-orientation flag (the evaluator does this after each teleport to an anchor).
    pub fn set_skip_pick_quat_once(&mut self) {
        self.monitors.skip_pick_quat_once = true;
    }

    /// The fork's `_reset_success_buffers`: progress, flags and logs cleared.
    pub fn reset(&mut self) {
        self.progress.iter_mut().for_each(|p| *p = 0);
        self.has_left_table.clear();
        self.monitors.reset();
    }

    /// Resume's forced completion: the key's progress becomes at least `n` (capped at its length).
    pub fn force_progress(&mut self, key: &str, n: usize) {
        if let Some(i) = self.goal.iter().position(|(k, _)| k == key) {
            let n = n.min(self.goal[i].1.len());
            self.progress[i] = self.progress[i].max(n);
        }
    }

    /// The tracked regions that contain `obj` now, in the fork's order.
    pub fn regions_of(
        &self,
        scene: &ComposedScene,
        sim: &Sim,
        obj: &str,
    ) -> Result<Vec<String>, EnvError> {
        let mut out = Vec::new();
        for r in &self.tracked {
            if eval_atom(scene, sim, &["in".to_string(), obj.to_string(), r.clone()])? {
                out.push(r.clone());
            }
        }
        Ok(out)
    }

    /// Evaluates one goal.json item as the fork's `_eval_predicate` does: `pick` and `pour` through
    /// their monitors (which log on every call), a 3-item goal whose target is a multi-region
    /// object is false, anything else is LIBERO's predicate. Call it once per env step per item
    /// that is being watched, as the fork does: the monitors count calls.
    pub fn eval_item(
        &mut self,
        scene: &ComposedScene,
        sim: &Sim,
        item: &[String],
    ) -> Result<bool, EnvError> {
        let bad = || EnvError::Atom(item.join(" "));
        let verb = item.first().ok_or_else(bad)?.to_lowercase();
        let pose = |name: &str| -> Result<([f64; 3], [f64; 4]), EnvError> {
            let b = body_of(sim, name).ok_or_else(bad)?;
            Ok((sim.xpos(b).ok_or_else(bad)?, sim.xquat(b).ok_or_else(bad)?))
        };
        match (verb.as_str(), item.len()) {
            ("pick", 2) => {
                let (_, q) = pose(&item[1])?;
                let regions = self.regions_of(scene, sim, &item[1])?;
                Ok(self.monitors.pick(&item[1], q, &regions))
            }
            ("pour", 3) => {
                let (pa, qa) = pose(&item[1])?;
                let (pb, _) = pose(&item[2])?;
                let th = self.rules.pour_quat_threshold;
                Ok(self.monitors.pour(&item[1], &item[2], pa, qa, pb, th))
            }
            (_, 3) if MULTI_REGION_OBJECTS.contains(&item[2].as_str()) => Ok(false),
            (_, 2 | 3) => {
                let mut atom = item.to_vec();
                atom[0] = verb;
                eval_atom(scene, sim, &atom)
            }
            _ => Err(bad()),
        }
    }

    /// The fork's `_check_success(goal)`: for each key, the current item only; one whose target
    /// is the rule's table name first needs the key's object out of that region, then back in;
    /// a success advances the key by one. Then the skip flag is cleared where the class does so.
    pub fn check(&mut self, scene: &ComposedScene, sim: &Sim) -> Result<CheckResult, EnvError> {
        let mut completion = Vec::with_capacity(self.goal.len());
        for i in 0..self.goal.len() {
            let (key, items) = &self.goal[i];
            let total = items.len();
            let at = self.progress[i];
            if at >= total {
                completion.push((key.clone(), 100.0));
                continue;
            }
            let (key, item) = (key.clone(), items[at].clone());
            let success = if item.len() == 3 && item[2] == self.rules.table_rule_region {
                let atom = ["in".to_string(), key.clone(), item[2].clone()];
                let in_table = self.eval_item(scene, sim, &atom)?;
                let left = self.has_left_table.entry(key.clone()).or_insert(false);
                if !*left {
                    if !in_table {
                        *left = true;
                    }
                    false
                } else {
                    in_table
                }
            } else {
                self.eval_item(scene, sim, &item)?
            };
            if success {
                self.progress[i] += 1;
            }
            completion.push((key, self.progress[i] as f64 / total as f64 * 100.0));
        }
        let total_completed = self.progress.iter().sum();
        let all = self.goal.iter().map(|(_, l)| l.len()).sum::<usize>();
        if self.rules.clear_skip_every_check {
            self.monitors.skip_pick_quat_once = false;
        }
        Ok(CheckResult {
            completion,
            total_completed,
            all_done: total_completed == all,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const Q: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

    fn table() -> Vec<String> {
        vec!["coffee_table_table_region".into()]
    }

    #[test]
    fn pick_needs_leaving_the_regions_without_tumbling() {
        let mut m = Monitors::default();
        assert!(!m.pick("bowl", Q, &table()));
        assert!(!m.pick("bowl", Q, &table()));
        assert!(m.pick("bowl", Q, &[]));
        let mut m = Monitors::default();
        assert!(!m.pick("bowl", Q, &table()));
        assert!(!m.pick("bowl", [0.0, 1.0, 0.0, 0.0], &[]));
    }

    #[test]
    fn pick_updates_its_last_regions_on_every_call() {
        let mut m = Monitors::default();
        assert!(!m.pick("bowl", Q, &table()));
        // lifted but turned: suppressed, and the last regions become 'None'
        assert!(!m.pick("bowl", [0.7, 0.7, 0.0, 0.0], &[]));
        // upright again while still lifted: None -> None is no pick
        assert!(!m.pick("bowl", Q, &[]));
        assert!(!m.pick("bowl", Q, &table()));
        // the log's first entry is upright, the last too
        assert!(m.pick("bowl", Q, &[]));
    }

    #[test]
    fn an_object_that_starts_in_no_region_is_never_picked() {
        let mut m = Monitors::default();
        for _ in 0..5 {
            assert!(!m.pick("milk", Q, &[]));
        }
    }

    #[test]
    fn the_skip_flag_passes_a_turned_pick_and_the_kitchen_consumes_it() {
        for consumes in [false, true] {
            let mut m = Monitors {
                pick_consumes_skip: consumes,
                skip_pick_quat_once: true,
                ..Monitors::default()
            };
            assert!(!m.pick("bowl", Q, &table()));
            assert!(m.skip_pick_quat_once);
            assert!(m.pick("bowl", [0.0, 1.0, 0.0, 0.0], &[]));
            assert_eq!(m.skip_pick_quat_once, !consumes);
        }
    }

    fn pour_run(threshold: f64, degrees_per_call: f64) -> Option<usize> {
        let mut m = Monitors::default();
        (0..80).find(|&k| {
            let a = (k as f64 * degrees_per_call).to_radians() / 2.0;
            m.pour(
                "wine_bottle_1",
                "plate_1",
                [0.0; 3],
                [a.cos(), a.sin(), 0.0, 0.0],
                [0.1, 0.0, 0.0],
                threshold,
            )
        })
    }

    #[test]
    fn pour_needs_a_full_log_proximity_and_a_turn_over_the_scene_threshold() {
        // 0.45 deg per call: 17.55 deg over the 40 entries, a quaternion change of 0.153
        assert_eq!(pour_run(POUR_QUAT_THRESHOLD, 0.45), Some(39));
        assert_eq!(pour_run(POUR_QUAT_THRESHOLD_COFFEE, 0.45), None);
        assert_eq!(pour_run(POUR_QUAT_THRESHOLD_COFFEE, 1.5), Some(39));
        let mut m = Monitors::default();
        for k in 0..40 {
            let a = (k as f64 * 3.0f64).to_radians() / 2.0;
            let far = m.pour(
                "a",
                "b",
                [0.0; 3],
                [a.cos(), a.sin(), 0.0, 0.0],
                [0.5, 0.0, 0.0],
                0.1,
            );
            assert!(!far);
        }
    }

    #[test]
    fn rules_per_class() {
        let c = MonitorRules::of(ProblemClass::CoffeeTable).unwrap();
        let k = MonitorRules::of(ProblemClass::Kitchen).unwrap();
        let s = MonitorRules::of(ProblemClass::Study).unwrap();
        assert_eq!(
            (
                c.pour_quat_threshold,
                k.pour_quat_threshold,
                s.pour_quat_threshold
            ),
            (0.2, 0.1, 0.1)
        );
        assert_eq!(
            (
                c.clear_skip_every_check,
                k.clear_skip_every_check,
                s.clear_skip_every_check
            ),
            (true, false, true)
        );
        // the rule's name is the coffee table's everywhere: it never matches a kitchen or study
        // table region
        for r in [c, k, s] {
            assert_eq!(r.table_rule_region, "coffee_table_table_region");
        }
        assert_eq!(k.table_region, "kitchen_table_table_region");
        assert_eq!(s.table_region, "study_table_table_region");
        assert!(MonitorRules::of(ProblemClass::LivingRoom).is_none());
        assert!(MonitorRules::of(ProblemClass::Tabletop).is_none());
        // the fallback for LIBERO's classes is the kitchen's rules on the class's own table
        for c in [
            ProblemClass::LivingRoom,
            ProblemClass::Tabletop,
            ProblemClass::Floor,
        ] {
            let r = MonitorRules::for_class(c);
            assert_eq!(r.table_region, format!("{}_table_region", c.workspace()));
            assert_eq!(r.pour_quat_threshold, k.pour_quat_threshold);
        }
    }
}
