//! The embedded generator: seeded procedural composition of household activities (packing
//! groceries, setting the table, tidying up, storing things away, cooking, preparing drinks) over
//! the roles of a [`GenScene`], with the variants each task type needs. It needs no model: the same
//! seed, type, scene and index always give the same candidate.

use std::collections::BTreeMap;

use cerebra_bench::starter::{Draft, memory, paper_rd};
use cerebra_world::{ActionType, Mismatch, TaskType, catalog::display_name};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::scenes::{GenScene, SCENES};

/// The generator's name and version, recorded in every task it writes.
pub const GENERATOR: &str = "cerebra-taskgen embedded/11";

/// The default mean and the spread of the target step count. RoboCerebra reports a mean of 9.1
/// steps from 2 to over 20 (the released benchmark 9.4, from 4 to 15); the target is lower
/// because the memory types add a retrieval to it, and longer tasks end early (past `ENOUGH`
/// steps a task ends rather than take up a new kind of action, and a scene can run out of
/// activities); the spread is wide for the paper's long tail.
pub const LEN_MEAN: f64 = 7.5;
const LEN_SD: f64 = 4.5;

/// How often an activity keeps to the action types the task already uses.
const THEME: f64 = 0.95;

/// Steps (those still to come included) after which a task ends, most of the time, rather than
/// take up a new kind of action.
const ENOUGH: usize = 8;

/// How often an object may be moved from spot to spot in one task. Tidying repeats the pick and
/// the place without new kinds of action: three moves bring the mean length near RoboCerebra's
/// 9.1 steps while the action categories per task stay near its 3.5 (two moves: 7.9 steps).
const MOVES: u8 = 3;

/// A generated candidate before verification.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Its id (also the task id): `<type prefix>_<scene>_s<seed>_<index>`.
    pub id: String,
    /// The run seed.
    pub seed: u64,
    /// Its index among the candidates of its type.
    pub index: u64,
    /// The scene key.
    pub scene: &'static str,
    /// The activities it is made of (`pack`, `store`, …).
    pub activities: Vec<&'static str>,
    /// The draft to compile.
    pub draft: Draft,
}

/// The short id prefix of a task type.
pub fn prefix(t: TaskType) -> &'static str {
    match t {
        TaskType::Ideal => "ideal",
        TaskType::MemoryExecution => "exe",
        TaskType::MemoryExploration => "exp",
        TaskType::Mix => "mix",
        TaskType::ObservationMismatching => "om",
        TaskType::RandomDisturbance => "rd",
    }
}

/// The scenes a task type can use: the memory types and Mix need a closed container.
pub fn scenes_for(t: TaskType) -> Vec<&'static GenScene> {
    SCENES
        .iter()
        .filter(|s| s.weight > 0)
        .filter(|s| !needs_container(t) || (!closed_parts(s).is_empty() && !s.hideable.is_empty()))
        .collect()
}

/// The scene of `pool` that the draw `u` (uniform over `u64`) selects, by the scenes' weights.
pub fn draw_scene(pool: &[&'static GenScene], u: u64) -> &'static GenScene {
    let total: u64 = pool.iter().map(|s| u64::from(s.weight)).sum();
    let mut at = u % total.max(1);
    for s in pool {
        if at < u64::from(s.weight) {
            return s;
        }
        at -= u64::from(s.weight);
    }
    pool[0]
}

fn needs_container(t: TaskType) -> bool {
    t.is_memory() || t == TaskType::Mix
}

/// A seeded stream per (seed, type, index): candidates do not depend on one another.
fn rng_for(seed: u64, t: TaskType, index: u64) -> ChaCha8Rng {
    let ty = TaskType::ALL.iter().position(|x| *x == t).unwrap_or(0) as u64;
    let mut s = seed ^ 0x9e37_79b9_7f4a_7c15;
    s = s.wrapping_mul(0x100_0000_01b3) ^ (ty + 1);
    s = s.wrapping_mul(0x100_0000_01b3) ^ index.wrapping_add(0x51);
    ChaCha8Rng::seed_from_u64(s)
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn pick_one<'a, T>(rng: &mut ChaCha8Rng, v: &'a [T]) -> Option<&'a T> {
    if v.is_empty() {
        None
    } else {
        Some(&v[(rng.next_u64() % v.len() as u64) as usize])
    }
}

/// A target step count: a rounded normal around `mean` ([`LEN_MEAN`] by default), 2 to 22.
fn target_len(rng: &mut ChaCha8Rng, mean: f64) -> usize {
    let u1 = unit(rng).max(1e-12);
    let u2 = unit(rng);
    let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
    (mean + LEN_SD * z).round().clamp(2.0, 22.0) as usize
}

/// Where things are while a task is being composed.
struct Board<'s> {
    scene: &'s GenScene,
    table: String,
    /// Object → free on the table (true) or put away (false).
    free: BTreeMap<&'static str, bool>,
    /// Spots and stack bases already occupied.
    taken: Vec<&'static str>,
    /// The spot a free object was last put on (absent: where it started, the whole table).
    at: BTreeMap<&'static str, &'static str>,
    /// How often each object has been moved to a spot (at most [`MOVES`] times).
    moved: BTreeMap<&'static str, u8>,
    stove_on: bool,
    cooked: bool,
    /// Pourers that have poured (once each: pouring again repeats the step for nothing).
    poured: Vec<&'static str>,
    slid: u8,
    steps: Vec<(String, String, bool)>,
    goal: Vec<String>,
    phrases: Vec<String>,
    activities: Vec<&'static str>,
    /// Action types no activity may use.
    skip: Vec<ActionType>,
    /// Action types steps still to come will use (a hidden object's retrieval).
    planned: Vec<ActionType>,
    /// Steps still to come (a hidden object's retrieval).
    to_come: usize,
    /// A container no activity opens: where the object a later search looks for is hidden
    /// (opening it for something else would show the object).
    sealed: Option<&'static str>,
}

/// The action types an activity uses, where `put` sets a thing down on a spot (`place_in`, or
/// `place_on` where `place_in` is skipped).
pub fn actions_of(activity: &str, put: ActionType) -> Vec<ActionType> {
    use ActionType::*;
    match activity {
        "pack" => vec![Pick, PlaceIn],
        "serve" => vec![Pick, Stack],
        "tidy" => vec![Pick, put],
        "inspect" => vec![Pick, Lift, put],
        "store" | "heat" => vec![Open, Pick, PlaceIn, Close],
        "cook" => vec![TurnOn, Pick, put],
        "preheat" => vec![TurnOn],
        "pour" => vec![Pick, Pour, put],
        "slide" => vec![Push, Pull],
        _ => vec![],
    }
}

/// Where a retrieved object goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Way {
    /// Into the scene's container.
    Container,
    /// On a stack base.
    Base,
    /// Down on a free spot.
    Spot,
    /// Poured into something, then down on a spot.
    Pour,
}

impl Way {
    /// The action types it takes, where `put` sets a thing down on a spot.
    fn actions(self, put: ActionType) -> Vec<ActionType> {
        match self {
            Way::Container => vec![ActionType::PlaceIn],
            Way::Base => vec![ActionType::Stack],
            Way::Spot => vec![put],
            Way::Pour => vec![ActionType::Pour, put],
        }
    }
}

fn n(inst: &str) -> String {
    display_name(inst)
}

impl<'s> Board<'s> {
    fn new(scene: &'s GenScene, skip: &[ActionType]) -> Self {
        let mut free = BTreeMap::new();
        for o in scene
            .graspable
            .iter()
            .chain(scene.hideable)
            .chain(scene.cookware)
            .chain(scene.pourers)
        {
            free.insert(*o, true);
        }
        Board {
            scene,
            table: display_name(scene.def.workspace),
            free,
            taken: Vec::new(),
            at: BTreeMap::new(),
            moved: BTreeMap::new(),
            stove_on: false,
            cooked: false,
            poured: Vec::new(),
            slid: 0,
            steps: Vec::new(),
            goal: Vec::new(),
            phrases: Vec::new(),
            activities: Vec::new(),
            skip: skip.to_vec(),
            planned: Vec::new(),
            to_come: 0,
            sealed: None,
        }
    }

    /// Marks a spot used; the whole table takes any number of objects.
    fn take_spot(&mut self, r: &'static str) {
        if !r.ends_with("_table_region") {
            self.taken.push(r);
        }
    }

    /// The free spots `o` can be moved to: not where it is, so that the move does something
    /// (an object on the whole table goes to a surface, and back).
    fn spots_for(&self, o: &str) -> Vec<(&'static str, &'static str)> {
        let here = self
            .at
            .get(o)
            .map(|r| r.to_string())
            .unwrap_or_else(|| format!("{}_table_region", self.scene.def.workspace));
        self.scene
            .spots
            .iter()
            .copied()
            .filter(|(r, _)| !self.taken.contains(r) && *r != here)
            .collect()
    }

    /// The pourers free to pour: on the table, and not poured yet.
    fn pourers(&self, hidden: Option<&str>) -> Vec<&'static str> {
        let mut ps = self.free_objects(self.scene.pourers, hidden);
        ps.retain(|p| !self.poured.contains(p));
        ps
    }

    /// What can be poured into: the scene's pour targets that are not put away, hidden or the
    /// pourer itself.
    fn pour_targets(&self, hidden: Option<&str>, pourer: Option<&str>) -> Vec<&'static str> {
        self.scene
            .pour_targets
            .iter()
            .copied()
            .filter(|t| {
                self.free.get(t) != Some(&false) && Some(*t) != hidden && Some(*t) != pourer
            })
            .collect()
    }

    /// The drawers an activity may open: all but the sealed one.
    fn open_drawers(&self) -> Vec<(&'static str, &'static str)> {
        self.scene
            .drawers
            .iter()
            .copied()
            .filter(|(d, _)| Some(*d) != self.sealed)
            .collect()
    }

    fn step(&mut self, instr: String, skill: String) {
        self.steps.push((instr, skill, false));
    }

    /// The action types the steps so far use, and those planned.
    fn used(&self) -> Vec<ActionType> {
        let mut v = self.planned.clone();
        for (_, skill, _) in &self.steps {
            if let Ok(k) = cerebra_world::Skill::parse(skill)
                && !v.contains(&k.action)
            {
                v.push(k.action);
            }
        }
        v
    }

    /// The objects free to be put away in a drawer: those of the scene's [`GenScene::hideable`]
    /// that System 1 also moves on the table (what fits a drawer without blocking it).
    fn storable(&self, hidden: Option<&str>) -> Vec<&'static str> {
        self.free_objects(self.scene.hideable, hidden)
            .into_iter()
            .filter(|o| self.scene.graspable.contains(o))
            .collect()
    }

    fn free_objects(&self, pool: &[&'static str], hidden: Option<&str>) -> Vec<&'static str> {
        pool.iter()
            .copied()
            .filter(|o| self.free.get(o) == Some(&true) && Some(*o) != hidden)
            .collect()
    }

    /// Picks `o` up from `from`, or from the spot it was last put on.
    fn pick(&mut self, o: &str, from: &str) {
        let mut from = from.to_string();
        // The spot it stood on is free again.
        if let Some(r) = self.at.remove(o) {
            self.taken.retain(|t| *t != r);
            if let Some((_, phrase)) = self.scene.spots.iter().find(|(k, _)| *k == r) {
                from = (*phrase).to_string();
            }
        }
        // A moved object's earlier final condition no longer holds.
        self.goal.retain(|g| {
            !g.starts_with(&format!("(On {o} ")) && !g.starts_with(&format!("(In {o} "))
        });
        self.step(
            format!("pick up the {} from {from}", n(o)),
            format!("pick({o})"),
        );
    }

    /// One activity chosen at random among those that still apply; false when none does.
    fn activity(&mut self, rng: &mut ChaCha8Rng, hidden: Option<&str>) -> bool {
        let s = self.scene;
        let mut options: Vec<&'static str> = Vec::new();
        let movers = self.free_objects(s.graspable, hidden);
        let ok = |list: &[&'static str]| -> Vec<&'static str> {
            if list.is_empty() {
                movers.clone()
            } else {
                movers
                    .iter()
                    .copied()
                    .filter(|o| list.contains(o))
                    .collect()
            }
        };
        let packers = ok(s.pack_ok);
        // Stacking takes the reliable stackers, a hidden object's retrieval excepted.
        let stackers: Vec<&'static str> = self
            .free_objects(s.stack_ok, hidden)
            .into_iter()
            .filter(|o| {
                self.free.get(o) == Some(&true)
                    && s.graspable.iter().chain(s.hideable).any(|g| g == o)
            })
            .collect();
        if !movers.is_empty() && !s.containers.is_empty() && !packers.is_empty() {
            options.extend(["pack", "pack"]);
        }
        if !stackers.is_empty() && s.stack_bases.iter().any(|b| !self.taken.contains(b)) {
            options.push("serve");
        }
        let tidy: Vec<&'static str> = movers
            .iter()
            .copied()
            .filter(|o| {
                self.moved.get(o).copied().unwrap_or(0) < MOVES && !self.spots_for(o).is_empty()
            })
            .collect();
        if !movers.is_empty() {
            if !tidy.is_empty() {
                options.push("tidy");
                if s.can_lift {
                    options.push("inspect");
                }
            }
            if !self.open_drawers().is_empty() && !self.storable(hidden).is_empty() {
                options.push("store");
            }
            if !packers.is_empty() && s.door.is_some_and(|(d, _, _)| Some(d) != self.sealed) {
                options.push("heat");
            }
        }
        if s.stove.is_some() && !self.cooked {
            options.push(if self.free_objects(s.cookware, hidden).is_empty() {
                "preheat"
            } else {
                "cook"
            });
        }
        if !self.pourers(hidden).is_empty()
            && !self.pour_targets(hidden, None).is_empty()
            && s.spots.iter().any(|(r, _)| !self.taken.contains(r))
        {
            // RoboCerebra's commonest chain of one object: pick it, pour it, put it back (pour
            // is a sixth of the released benchmark's goal items).
            options.extend(["pour", "pour", "pour", "pour"]);
        }
        // The plate is slid when nothing is stacked on it; nothing is stacked on it after.
        if let Some((o, _, _)) = s.slide
            && (self.slid == 1 || (self.slid == 0 && !self.taken.contains(&o)))
        {
            options.push("slide");
        }
        let put = self.put();
        options.retain(|o| !actions_of(o, put).iter().any(|a| self.skip.contains(a)));
        // Tasks keep to a theme, as a household activity repeats its motions (RoboCerebra: about
        // 3.5 action categories per task): after the first step, most of the time only the
        // activities that add the fewest action types to the task's are drawn.
        let used = self.used();
        // Pouring joins any theme of putting things somewhere, as RoboCerebra's commonest chain of
        // one object does (pick it, pour it into something, put it back).
        let new_categories = |o: &str| {
            actions_of(o, put)
                .iter()
                .filter(|a| !used.contains(a) && **a != ActionType::Pour)
                .count()
        };
        let fewest = options.iter().map(|o| new_categories(o)).min().unwrap_or(0);
        let themed: Vec<&'static str> = options
            .iter()
            .copied()
            .filter(|o| new_categories(o) == fewest)
            .collect();
        let keep = !used.is_empty() && unit(rng) < THEME;
        // A task long enough already ends rather than take up a new kind of action.
        if keep && fewest > 0 && self.steps.len() + self.to_come >= ENOUGH {
            return false;
        }
        let from = if keep { &themed } else { &options };
        let Some(&act) = pick_one(rng, from) else {
            return false;
        };
        let table = format!("the {}", self.table);
        match act {
            "pack" => {
                let o = *pick_one(rng, &packers).unwrap_or(&packers[0]);
                let (c, cp) = *pick_one(rng, s.containers).unwrap_or(&s.containers[0]);
                self.pick(o, &table);
                self.step(
                    format!("place the {} into {cp}", n(o)),
                    format!("place_in({o}, {c})"),
                );
                self.goal.push(format!("(In {o} {c})"));
                self.phrases.push(format!("put the {} in {cp}", n(o)));
                self.free.insert(o, false);
            }
            "serve" => {
                let o = *pick_one(rng, &stackers).unwrap_or(&stackers[0]);
                let bases: Vec<&'static str> = s
                    .stack_bases
                    .iter()
                    .copied()
                    .filter(|b| !self.taken.contains(b) && *b != o)
                    .collect();
                let Some(&b) = pick_one(rng, &bases) else {
                    return true;
                };
                self.pick(o, &table);
                self.step(
                    format!("stack the {} on the {}", n(o), n(b)),
                    format!("stack({o}, {b})"),
                );
                self.goal.push(format!("(On {o} {b})"));
                self.phrases
                    .push(format!("serve the {} on the {}", n(o), n(b)));
                self.taken.push(b);
                self.free.insert(o, false);
            }
            "tidy" | "inspect" => {
                let o = *pick_one(rng, &tidy).unwrap_or(&tidy[0]);
                let spots = self.spots_for(o);
                let (r, rp) = spots[(rng.next_u64() % spots.len() as u64) as usize];
                self.pick(o, &table);
                if act == "inspect" {
                    self.step(
                        format!("lift the {} up to look at it", n(o)),
                        format!("lift({o})"),
                    );
                    self.phrases
                        .push(format!("check the {} and leave it at {rp}", n(o)));
                } else {
                    self.phrases.push(format!("move the {} to {rp}", n(o)));
                }
                self.set_down(o, r, rp);
                self.take_spot(r);
                self.at.insert(o, r);
                *self.moved.entry(o).or_default() += 1;
            }
            "store" => {
                let pool = self.storable(hidden);
                let o = *pick_one(rng, &pool).unwrap_or(&pool[0]);
                let drawers = self.open_drawers();
                let (d, dp) = *pick_one(rng, &drawers).unwrap_or(&drawers[0]);
                self.store(o, d, dp, &table);
            }
            "heat" => {
                let o = *pick_one(rng, &packers).unwrap_or(&packers[0]);
                let Some((door, region, dp)) = s.door else {
                    return false;
                };
                self.step(format!("open {dp}"), format!("open({door})"));
                self.pick(o, &table);
                self.step(
                    format!("place the {} into {dp}", n(o)),
                    format!("place_in({o}, {region})"),
                );
                self.step(format!("close {dp}"), format!("close({door})"));
                self.goal.push(format!("(In {o} {region})"));
                self.goal.push(format!("(Close {door})"));
                self.phrases
                    .push(format!("heat the {} in {dp} and close it", n(o)));
                self.free.insert(o, false);
            }
            "cook" => {
                let Some((stove, cook)) = s.stove else {
                    return false;
                };
                let pots = self.free_objects(s.cookware, hidden);
                let p = *pick_one(rng, &pots).unwrap_or(&pots[0]);
                if !self.stove_on {
                    self.step("turn on the flat stove".into(), format!("turn_on({stove})"));
                    self.stove_on = true;
                }
                self.pick(p, &table);
                self.set_down(p, cook, &format!("the cook region of the {}", n(stove)));
                if unit(rng) < 0.5 && !self.skip.contains(&ActionType::TurnOff) {
                    self.step(
                        "turn off the flat stove".into(),
                        format!("turn_off({stove})"),
                    );
                    self.goal.push(format!("(TurnOff {stove})"));
                    self.phrases
                        .push(format!("warm the {} on the stove and switch it off", n(p)));
                    self.stove_on = false;
                } else {
                    self.goal.push(format!("(TurnOn {stove})"));
                    self.phrases
                        .push(format!("turn on the stove and put the {} on it", n(p)));
                }
                self.cooked = true;
                self.free.insert(p, false);
            }
            "preheat" => {
                let Some((stove, _)) = s.stove else {
                    return false;
                };
                self.step("turn on the flat stove".into(), format!("turn_on({stove})"));
                if unit(rng) < 0.5 && !self.skip.contains(&ActionType::TurnOff) {
                    self.step(
                        "turn off the flat stove".into(),
                        format!("turn_off({stove})"),
                    );
                    self.goal.push(format!("(TurnOff {stove})"));
                    self.phrases
                        .push("switch the stove on to warm it up, then off again".into());
                } else {
                    self.goal.push(format!("(TurnOn {stove})"));
                    self.phrases.push("turn on the stove".into());
                    self.stove_on = true;
                }
                self.cooked = true;
            }
            "pour" => {
                let ps = self.pourers(hidden);
                let p = *pick_one(rng, &ps).unwrap_or(&ps[0]);
                self.poured.push(p);
                let ts = self.pour_targets(hidden, Some(p));
                let Some(&t) = pick_one(rng, &ts) else {
                    return true;
                };
                let spots: Vec<(&'static str, &'static str)> = s
                    .spots
                    .iter()
                    .copied()
                    .filter(|(r, _)| !self.taken.contains(r))
                    .collect();
                let (r, rp) = spots[(rng.next_u64() % spots.len() as u64) as usize];
                self.pick(p, &table);
                self.pour_and_set_down(p, t, r, rp);
                self.at.insert(p, r);
                self.phrases.push(format!(
                    "pour from the {} into the {} and set it down at {rp}",
                    n(p),
                    n(t)
                ));
                self.take_spot(r);
            }
            "slide" => {
                let Some((o, far, near)) = s.slide else {
                    return false;
                };
                if self.slid == 0 {
                    self.step(
                        format!("push the {} away across the {}", n(o), self.table),
                        format!("push({o}, {far})"),
                    );
                    self.phrases.push(format!("push the {} away", n(o)));
                } else {
                    self.step(
                        format!("pull the {} back towards the robot", n(o)),
                        format!("pull({o}, {near})"),
                    );
                    self.phrases.push(format!("pull the {} back", n(o)));
                }
                self.slid += 1;
                if !self.taken.contains(&o) {
                    self.taken.push(o);
                }
                self.goal.retain(|g| !g.starts_with(&format!("(On {o} ")));
                self.goal.push(format!(
                    "(On {o} {})",
                    if self.slid == 1 { far } else { near }
                ));
                self.free.insert(o, true);
            }
            _ => return false,
        }
        self.activities.push(act);
        true
    }

    /// How a thing is set down on a spot: `place_in` the spot's region, as RoboCerebraBench
    /// writes every put-down on a region (the table, a cabinet's top, the stove's cook region:
    /// `in`; `on` only onto an object, the rack), or `place_on` where `place_in` is skipped.
    fn put(&self) -> ActionType {
        if self.skip.contains(&ActionType::PlaceIn) {
            ActionType::PlaceOn
        } else {
            ActionType::PlaceIn
        }
    }

    /// The ways this task may put a retrieved object somewhere ([`put_ways`] less `skip`).
    fn put_ways(&self) -> Vec<Way> {
        let put = self.put();
        put_ways(self.scene)
            .into_iter()
            .filter(|w| !w.actions(put).iter().any(|a| self.skip.contains(a)))
            .collect()
    }

    /// Chooses now where a retrieved object will go, so that the work in between can keep to it:
    /// its actions join `planned` (a pour is followed by a place).
    fn plan_retrieval(&mut self, rng: &mut ChaCha8Rng) {
        let ways = self.put_ways();
        if let Some(w) = usual_way(rng, &ways) {
            self.planned.extend(w.actions(self.put()));
        }
    }

    /// The held `o` poured into `t`, then set down on the spot `r` (phrase `rp`): RoboCerebra's
    /// chain of one object after its pick.
    fn pour_and_set_down(&mut self, o: &str, t: &str, r: &str, rp: &str) {
        self.step(
            format!("pour from the {} into the {}", n(o), n(t)),
            format!("pour({o}, {t})"),
        );
        self.set_down(o, r, rp);
    }

    /// Sets `o` down on the spot `r` (phrase `rp`), by [`Board::put`]: `in` the spot's region, as
    /// RoboCerebraBench writes its put-backs (`in X coffee_table_table_region`), or `on` it.
    fn set_down(&mut self, o: &str, r: &str, rp: &str) {
        let put = self.put();
        let pred = if put == ActionType::PlaceIn {
            "In"
        } else {
            "On"
        };
        self.step(
            format!("place the {} on {rp}", n(o)),
            format!("{}({o}, {r})", put.name()),
        );
        self.goal.push(format!("({pred} {o} {r})"));
    }

    fn store(&mut self, o: &str, d: &str, dp: &str, from: &str) {
        self.step(format!("open {dp}"), format!("open({d})"));
        self.pick(o, from);
        self.step(
            format!("place the {} into {dp}", n(o)),
            format!("place_in({o}, {d})"),
        );
        self.step(format!("close {dp}"), format!("close({d})"));
        self.goal.push(format!("(In {o} {d})"));
        self.goal.push(format!("(Close {d})"));
        self.phrases
            .push(format!("put the {} away in {dp} and close it", n(o)));
        if let Some(k) = self.free.keys().find(|k| **k == o).copied() {
            self.free.insert(k, false);
        }
        self.activities.push("store");
    }

    /// The search-and-retrieve steps for an object hidden in `part`: open (explore), pick, put it
    /// somewhere in view, close.
    fn retrieve(
        &mut self,
        rng: &mut ChaCha8Rng,
        h: &'static str,
        part: &str,
        pp: &str,
        explore: bool,
    ) {
        let why = if explore {
            format!("open {pp} to look for the {}", n(h))
        } else {
            format!("open {pp} again, where the {} is", n(h))
        };
        self.steps.push((why, format!("open({part})"), explore));
        self.pick(h, pp);
        let s = self.scene;
        let spots: Vec<(&'static str, &'static str)> = s
            .spots
            .iter()
            .copied()
            .filter(|(r, _)| !self.taken.contains(r))
            .collect();
        let bases: Vec<&'static str> = s
            .stack_bases
            .iter()
            .copied()
            .filter(|b| !self.taken.contains(b))
            .collect();
        let verb = if explore { "find" } else { "take out" };
        // Where it goes: a container, a stack base or a spot, most of the time one whose action
        // the task already uses.
        let ways: Vec<Way> = self
            .put_ways()
            .into_iter()
            .filter(|w| match w {
                Way::Base => !bases.is_empty(),
                Way::Spot => !spots.is_empty(),
                Way::Pour => {
                    !spots.is_empty()
                        && s.pourers.contains(&h)
                        && !self.pour_targets(None, Some(h)).is_empty()
                }
                Way::Container => true,
            })
            .collect();
        let used = self.used();
        let put = self.put();
        let familiar: Vec<Way> = ways
            .iter()
            .copied()
            .filter(|w| w.actions(put).iter().all(|a| used.contains(a)))
            .collect();
        let way = if familiar.is_empty() {
            usual_way(rng, &ways)
        } else if unit(rng) < THEME {
            pick_one(rng, &familiar).copied()
        } else {
            pick_one(rng, &ways).copied()
        };
        if way == Some(Way::Container) {
            let (c, cp) = s.containers[0];
            self.step(
                format!("place the {} into {cp}", n(h)),
                format!("place_in({h}, {c})"),
            );
            self.goal.push(format!("(In {h} {c})"));
            self.phrases
                .push(format!("{verb} the {} and put it in {cp}", n(h)));
        } else if way == Some(Way::Base) {
            let b = *pick_one(rng, &bases).unwrap_or(&bases[0]);
            self.step(
                format!("stack the {} on the {}", n(h), n(b)),
                format!("stack({h}, {b})"),
            );
            self.goal.push(format!("(On {h} {b})"));
            self.phrases
                .push(format!("{verb} the {} and put it on the {}", n(h), n(b)));
            self.taken.push(b);
        } else if way == Some(Way::Pour) {
            let ts = self.pour_targets(None, Some(h));
            let t = *pick_one(rng, &ts).unwrap_or(&ts[0]);
            let (r, rp) = *pick_one(rng, &spots).unwrap_or(&spots[0]);
            self.pour_and_set_down(h, t, r, rp);
            self.phrases.push(format!(
                "{verb} the {}, pour it into the {} and set it down at {rp}",
                n(h),
                n(t)
            ));
            self.poured.push(h);
            self.take_spot(r);
        } else if way == Some(Way::Spot) {
            let (r, rp) = *pick_one(rng, &spots).unwrap_or(&spots[0]);
            self.set_down(h, r, rp);
            self.phrases
                .push(format!("{verb} the {} and put it at {rp}", n(h)));
            self.take_spot(r);
        }
        self.step(format!("close {pp}"), format!("close({part})"));
        self.goal.push(format!("(Close {part})"));
        self.free.insert(h, false);
    }
}

/// Where a retrieved object goes when the task has no way of its own yet: most of the time on a
/// surface (the way the tidying around it puts things), else any.
fn usual_way(rng: &mut ChaCha8Rng, ways: &[Way]) -> Option<Way> {
    if ways.contains(&Way::Spot) && unit(rng) < THEME {
        Some(Way::Spot)
    } else {
        pick_one(rng, ways).copied()
    }
}

/// The ways a scene has of putting a retrieved object somewhere: a container, a stack base, a spot.
fn put_ways(s: &GenScene) -> Vec<Way> {
    let mut v = Vec::new();
    if !s.containers.is_empty() {
        v.push(Way::Container);
    }
    if !s.stack_bases.is_empty() {
        v.push(Way::Base);
    }
    if !s.spots.is_empty() {
        v.push(Way::Spot);
    }
    // RoboCerebra's chain of a found object: pour it into something, then put it down.
    if !s.pourers.is_empty() && !s.pour_targets.is_empty() && !s.spots.is_empty() {
        v.push(Way::Pour);
    }
    v
}

/// Joins instruction phrases: "a, b, then c".
fn join(phrases: &[String]) -> String {
    match phrases {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{}, then {last}", rest.join(", ")),
    }
}

/// The closed parts of a scene and their phrases (drawers, then the door).
fn closed_parts(s: &GenScene) -> Vec<(&'static str, &'static str)> {
    let mut v: Vec<(&'static str, &'static str)> = s.drawers.to_vec();
    if let Some((d, _, p)) = s.door {
        v.push((d, p));
    }
    v
}

/// The places worth searching: every drawer of the scene.
fn search_targets(s: &GenScene) -> Vec<&'static str> {
    s.drawers.iter().map(|(p, _)| *p).collect()
}

/// The region a part encloses (objects hidden "in" it are placed there).
fn enclosed_region(s: &GenScene, part: &str) -> String {
    match s.door {
        Some((d, r, _)) if d == part => r.to_string(),
        _ => part.to_string(),
    }
}

/// Candidate `index` of type `t` for `seed`, on `scene` (or a scene drawn from those the type can
/// use), with no activity that uses an action type in `skip`.
pub fn candidate(
    seed: u64,
    t: TaskType,
    scene: Option<&'static GenScene>,
    index: u64,
    skip: &[ActionType],
    mean_steps: f64,
) -> Candidate {
    let mut rng = rng_for(seed, t, index);
    let pool = scenes_for(t);
    let s: &'static GenScene = match scene {
        Some(s) => s,
        None => draw_scene(&pool, rng.next_u64()),
    };
    let len = target_len(&mut rng, mean_steps);
    let mut b = Board::new(s, skip);
    let mut place: Vec<(String, String)> = Vec::new();
    let mut mem = cerebra_world::MemoryNotes::default();
    let parts = closed_parts(s);
    // The hidden object and its container, for the memory types and Mix.
    let hidden: Option<(&'static str, &'static str, &'static str)> =
        if needs_container(t) && !parts.is_empty() {
            let h = *pick_one(&mut rng, s.hideable).unwrap_or(&s.hideable[0]);
            let (p, pp) = *pick_one(&mut rng, &parts).unwrap_or(&parts[0]);
            place.push((h.to_string(), enclosed_region(s, p)));
            Some((h, p, pp))
        } else {
            None
        };
    let hid = hidden.map(|h| h.0);
    match (t, hidden) {
        (TaskType::MemoryExploration, Some((h, p, pp))) => {
            // Search first, then whatever else the task asks.
            b.retrieve(&mut rng, h, p, pp, true);
            b.activities.push("search");
            while b.steps.len() < len && b.activity(&mut rng, hid) {}
            mem = memory(&[h], &search_targets(s), &[]);
        }
        (TaskType::MemoryExecution, Some((h, p, pp))) => {
            // The robot opens the container for another reason and sees the object, closes it,
            // does something else, and comes back for it.
            let others = b.storable(Some(h));
            // Half the time (always when there is nothing else to put away, or nothing would be
            // left on the table for the work in between) the robot only looks into the container
            // and closes it.
            let spare = b.free_objects(s.graspable, Some(h)).len() > 1;
            if others.is_empty() || !spare || unit(&mut rng) < 0.5 {
                b.step(
                    format!("open {pp} to check what is inside"),
                    format!("open({p})"),
                );
                b.step(format!("close {pp}"), format!("close({p})"));
                b.phrases.push(format!("check what is in {pp}"));
                b.activities.push("check");
            } else if p == s.door.map(|d| d.0).unwrap_or("") {
                let o = *pick_one(&mut rng, &others).unwrap_or(&others[0]);
                let region = enclosed_region(s, p);
                b.step(format!("open {pp}"), format!("open({p})"));
                b.pick(o, &format!("the {}", b.table));
                b.step(
                    format!("place the {} into {pp}", n(o)),
                    format!("place_in({o}, {region})"),
                );
                b.step(format!("close {pp}"), format!("close({p})"));
                b.goal.push(format!("(In {o} {region})"));
                b.phrases
                    .push(format!("heat the {} in {pp} and close it", n(o)));
                b.free.insert(o, false);
                b.activities.push("heat");
            } else {
                let o = *pick_one(&mut rng, &others).unwrap_or(&others[0]);
                let table = format!("the {}", b.table);
                b.store(o, p, pp, &table);
            }
            // Where the object will go is chosen now, so that the work in between can keep to it.
            b.planned = vec![ActionType::Pick];
            b.plan_retrieval(&mut rng);
            b.to_come = 4;
            let budget = len.saturating_sub(b.steps.len() + 4).max(2);
            let start = b.steps.len();
            while b.steps.len() - start < budget && b.activity(&mut rng, hid) {}
            b.retrieve(&mut rng, h, p, pp, false);
            b.activities.push("recall");
            mem = memory(&[h], &[], &[]);
        }
        (TaskType::Mix, Some((h, p, pp))) => {
            b.planned = vec![ActionType::Open, ActionType::Pick, ActionType::Close];
            b.plan_retrieval(&mut rng);
            b.to_come = 4;
            b.sealed = Some(p);
            while b.steps.len() + 4 < len && b.activity(&mut rng, hid) {}
            if b.steps.is_empty() {
                b.activity(&mut rng, hid);
            }
            b.retrieve(&mut rng, h, p, pp, true);
            b.activities.push("search");
            mem = memory(&[h], &search_targets(s), &[]);
        }
        _ => while b.steps.len() < len && b.activity(&mut rng, None) {},
    }
    // Goals that later steps undo (a stove turned on, then off) keep only their last state.
    let mut goal: Vec<String> = Vec::new();
    for g in b.goal.iter().rev() {
        if !goal.contains(g) {
            goal.push(g.clone());
        }
    }
    goal.reverse();
    let id = format!("{}_{}_s{seed}_{index:04}", prefix(t), s.key);
    let disturbances = match t {
        TaskType::RandomDisturbance => paper_rd(1),
        TaskType::Mix => paper_rd(2),
        _ => vec![],
    };
    let draft = Draft {
        id: id.clone(),
        task_type: t,
        scene: s.def,
        instruction: join(&b.phrases),
        place,
        extra: vec![],
        goal,
        steps: b.steps,
        disturbances,
        memory: mem,
        mismatch: t.is_mismatch().then_some(Mismatch::StepsDone { count: 1 }),
    };
    Candidate {
        id,
        seed,
        index,
        scene: s.key,
        activities: b.activities,
        draft,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_are_drawn_by_weight_and_unweighted_ones_never() {
        let pool = scenes_for(TaskType::Ideal);
        assert!(pool.iter().all(|s| s.weight > 0));
        let total: u64 = pool.iter().map(|s| u64::from(s.weight)).sum();
        let mut seen: BTreeMap<&str, u64> = BTreeMap::new();
        for u in 0..total * 100 {
            *seen.entry(draw_scene(&pool, u).key).or_default() += 1;
        }
        for s in &pool {
            assert_eq!(seen[s.key], 100 * u64::from(s.weight), "{}", s.key);
        }
        // The memory types need a drawer to hide things in: the coffee table's three cabinets and
        // the kitchen's.
        let keys: Vec<&str> = scenes_for(TaskType::MemoryExploration)
            .iter()
            .map(|s| s.key)
            .collect();
        assert_eq!(
            keys,
            ["coffee_cabinet", "coffee_rack", "coffee_short", "kitchen"]
        );
    }
}
