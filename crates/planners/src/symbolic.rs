//! The built-in symbolic planner: plans towards the task's final conditions using only what it has
//! observed, remembers what it saw, and explores closed containers when a needed object is unseen.

use std::collections::BTreeSet;
use std::sync::Arc;

use cerebra_world::{ActionType, Loc, Predicate, QaQuery, SceneInfo, Skill, View, WorldState};

use crate::memory::MemoryBank;
use crate::{Brief, Decision, Mode, Observation, Planner, PlannerError, answer_from_history};

/// One chosen action.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Action {
    /// The skill.
    pub skill: Skill,
    /// Explore or execute.
    pub mode: Mode,
    /// When exploring: the object being searched for.
    pub seeking: Option<String>,
}

fn act(a: ActionType, args: &[&str], mode: Mode, seeking: Option<&str>) -> Option<Action> {
    Some(Action {
        skill: Skill::new(a, args).ok()?,
        mode,
        seeking: seeking.map(str::to_string),
    })
}

/// The next action towards `goals` in the believed state `b`.
///
/// Goals are stages worked on in order: a goal that holds is marked in `reached` and not revisited
/// while later goals are pending (so a later goal may undo an earlier one, as reopening a drawer
/// does). Once every goal has been reached, a repair pass restores any that no longer hold (after a
/// disturbance, say). `explored` lists parts already looked into. `None` when nothing is left to do
/// or nothing can be worked on.
pub fn next_action(
    info: &SceneInfo,
    b: &WorldState,
    goals: &[Predicate],
    explored: &BTreeSet<String>,
    reached: &mut BTreeSet<usize>,
) -> Option<Action> {
    for (i, g) in goals.iter().enumerate() {
        if reached.contains(&i) {
            continue;
        }
        if b.eval(info, g) {
            reached.insert(i);
            continue;
        }
        if let Some(a) = achieve(info, b, g, explored) {
            return Some(a);
        }
    }
    // Repair only what is seen to be wrong: a goal about an object whose whereabouts are unknown
    // (out of sight and not remembered) is not assumed broken.
    goals
        .iter()
        .filter(|g| !b.eval(info, g))
        .filter(|g| {
            g.args()
                .iter()
                .all(|a| !info.is_object(a) || b.objects.contains_key(*a))
        })
        .find_map(|g| achieve(info, b, g, explored))
}

fn spare_region<'a>(info: &'a SceneInfo, b: &WorldState) -> Option<&'a str> {
    let ws = info.workspace_regions();
    ws.iter()
        .find(|r| !b.objects.values().any(|l| l == &Loc::Region(r.to_string())))
        .or(ws.first())
        .copied()
}

fn free_hand(info: &SceneInfo, b: &WorldState, mode: Mode) -> Option<Action> {
    let h = b.held.as_deref()?;
    act(
        ActionType::PlaceOn,
        &[h, spare_region(info, b)?],
        mode,
        None,
    )
}

fn target_region(info: &SceneInfo, t: &str) -> Option<String> {
    if info.regions.contains_key(t) {
        return Some(t.to_string());
    }
    ["top_side", "cook_region", "contain_region", "top_region"]
        .iter()
        .map(|s| format!("{t}_{s}"))
        .find(|k| info.regions.contains_key(k))
}

fn enclosing_closed_part(info: &SceneInfo, b: &WorldState, obj: &str) -> Option<String> {
    let mut cur = obj.to_string();
    for _ in 0..32 {
        match b.objects.get(&cur)? {
            Loc::Region(r) => {
                let p = info.regions.get(r)?.enclosed_by.clone()?;
                return (!b.open.get(&p).copied().unwrap_or(false)).then_some(p);
            }
            Loc::On(o) => cur = o.clone(),
            Loc::Held => return None,
        }
    }
    None
}

fn explore(
    info: &SceneInfo,
    b: &WorldState,
    explored: &BTreeSet<String>,
    seeking: &str,
) -> Option<Action> {
    let cand = info
        .parts
        .keys()
        .find(|p| !b.open.get(*p).copied().unwrap_or(false) && !explored.contains(*p))?;
    if b.held.is_some() {
        return free_hand(info, b, Mode::Explore);
    }
    act(ActionType::Open, &[cand], Mode::Explore, Some(seeking))
}

fn obtain(
    info: &SceneInfo,
    b: &WorldState,
    a: &str,
    explored: &BTreeSet<String>,
) -> Option<Action> {
    if let Some(h) = b.held.as_deref()
        && h != a
    {
        return free_hand(info, b, Mode::Execute);
    }
    if b.held.as_deref() == Some(a) {
        return None;
    }
    if !b.objects.contains_key(a) {
        return explore(info, b, explored, a);
    }
    if let Some(p) = enclosing_closed_part(info, b, a) {
        return act(ActionType::Open, &[&p], Mode::Execute, None);
    }
    if let Some(top) = b.on_top_of(a) {
        return act(ActionType::Pick, &[top], Mode::Execute, None);
    }
    act(ActionType::Pick, &[a], Mode::Execute, None)
}

fn achieve(
    info: &SceneInfo,
    b: &WorldState,
    g: &Predicate,
    explored: &BTreeSet<String>,
) -> Option<Action> {
    match g {
        Predicate::In(a, t) | Predicate::On(a, t) => {
            let is_in = matches!(g, Predicate::In(..));
            if info.is_object(t) {
                if !b.objects.contains_key(t) {
                    return explore(info, b, explored, t);
                }
                if let Some(p) = enclosing_closed_part(info, b, t) {
                    return match b.held {
                        Some(_) => free_hand(info, b, Mode::Execute),
                        None => act(ActionType::Open, &[&p], Mode::Execute, None),
                    };
                }
            } else if let Some(r) = target_region(info, t)
                && let Some(p) = info.regions.get(&r).and_then(|i| i.enclosed_by.clone())
                && !b.open.get(&p).copied().unwrap_or(false)
            {
                return match b.held {
                    Some(_) => free_hand(info, b, Mode::Execute),
                    None => act(ActionType::Open, &[&p], Mode::Execute, None),
                };
            }
            if b.held.as_deref() == Some(a.as_str()) {
                let action = match (info.is_object(t), is_in) {
                    (true, false) => ActionType::Stack,
                    (_, true) => ActionType::PlaceIn,
                    (false, false) => ActionType::PlaceOn,
                };
                return act(action, &[a, t], Mode::Execute, None);
            }
            obtain(info, b, a, explored)
        }
        Predicate::Pick(a) => obtain(info, b, a, explored),
        Predicate::Up(a) | Predicate::Pour(a, _) => {
            if b.held.as_deref() == Some(a.as_str()) {
                return match g {
                    Predicate::Pour(_, t) => act(ActionType::Pour, &[a, t], Mode::Execute, None),
                    _ => act(ActionType::Lift, &[a], Mode::Execute, None),
                };
            }
            obtain(info, b, a, explored)
        }
        Predicate::Open(x) | Predicate::Close(x) => {
            let want = matches!(g, Predicate::Open(_));
            if b.held.is_some() {
                return free_hand(info, b, Mode::Execute);
            }
            let part = if info.parts.contains_key(x) {
                x.clone()
            } else {
                info.parts_of(x)
                    .into_iter()
                    .find(|p| b.open.get(*p).copied().unwrap_or(false) != want)?
                    .to_string()
            };
            act(
                if want {
                    ActionType::Open
                } else {
                    ActionType::Close
                },
                &[&part],
                Mode::Execute,
                None,
            )
        }
        Predicate::TurnOn(x) | Predicate::TurnOff(x) => {
            if b.held.is_some() {
                return free_hand(info, b, Mode::Execute);
            }
            let a = if matches!(g, Predicate::TurnOn(_)) {
                ActionType::TurnOn
            } else {
                ActionType::TurnOff
            };
            act(a, &[x], Mode::Execute, None)
        }
        Predicate::True | Predicate::False => None,
    }
}

/// The built-in symbolic planner.
#[derive(Debug, Clone)]
pub struct SymbolicPlanner {
    memory: MemoryBank,
    goals: Vec<Predicate>,
    reached: BTreeSet<usize>,
    info: Option<Arc<SceneInfo>>,
    history: Vec<View>,
}

impl SymbolicPlanner {
    /// A planner; `remember = false` gives the memory-less ablation.
    pub fn new(remember: bool) -> SymbolicPlanner {
        SymbolicPlanner {
            memory: MemoryBank::new(remember),
            goals: Vec::new(),
            reached: BTreeSet::new(),
            info: None,
            history: Vec::new(),
        }
    }

    fn info(&self) -> Result<Arc<SceneInfo>, PlannerError> {
        self.info
            .clone()
            .ok_or(PlannerError::Config("used before begin".into()))
    }

    /// The memory bank.
    pub fn memory(&self) -> &MemoryBank {
        &self.memory
    }
}

impl Planner for SymbolicPlanner {
    fn name(&self) -> String {
        if self.memory.remember {
            "symbolic".into()
        } else {
            "symbolic-nomem".into()
        }
    }

    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError> {
        self.memory = MemoryBank::new(self.memory.remember);
        self.goals = brief.goal.clone();
        self.reached.clear();
        self.info = Some(brief.scene.clone());
        self.history.clear();
        Ok(())
    }

    fn plan(&mut self, obs: &Observation) -> Result<Vec<Decision>, PlannerError> {
        let info = self.info()?;
        self.observe(obs);
        let mut sim = self.memory.belief(&obs.view);
        let mut explored = self.memory.explored.clone();
        let mut reached = BTreeSet::new();
        let mut out = Vec::new();
        while out.len() < 64 {
            let Some(a) = next_action(&info, &sim, &self.goals, &explored, &mut reached) else {
                break;
            };
            if sim.apply(&info, &a.skill).is_err() {
                break;
            }
            if a.skill.action == ActionType::Open {
                explored.insert(a.skill.object().to_string());
                // Open loop: guess that what is sought is in the container just opened.
                if let Some(s) = &a.seeking
                    && !sim.objects.contains_key(s)
                    && let Some((r, _)) = info
                        .regions
                        .iter()
                        .find(|(_, i)| i.enclosed_by.as_deref() == Some(a.skill.object()))
                {
                    sim.objects.insert(s.clone(), Loc::Region(r.clone()));
                }
            }
            out.push(Decision::act(a.skill, a.mode));
        }
        self.memory.plan = out
            .iter()
            .filter_map(|d| d.subgoal.as_ref().map(ToString::to_string))
            .collect();
        Ok(out)
    }

    fn next(&mut self, obs: &Observation) -> Result<Decision, PlannerError> {
        let info = self.info()?;
        self.observe(obs);
        let belief = self.memory.belief(&obs.view);
        Ok(
            match next_action(
                &info,
                &belief,
                &self.goals,
                &self.memory.explored,
                &mut self.reached,
            ) {
                Some(a) => {
                    self.memory.issued.push(a.skill.to_string());
                    Decision::act(a.skill, a.mode)
                }
                None => Decision::finished(),
            },
        )
    }

    fn observe(&mut self, obs: &Observation) {
        if let Some(info) = self.info.clone() {
            self.memory.update(&info, &obs.view, obs.tick);
        }
        if self.history.last() != Some(&obs.view) {
            self.history.push(obs.view.clone());
        }
    }

    fn answer(&mut self, _question: &str, query: &QaQuery) -> Result<bool, PlannerError> {
        let info = self.info()?;
        Ok(answer_from_history(&info, &self.history, query))
    }
}

/// The plan the symbolic planner derives for a BDDL scene's `:goal` under full observability
/// (the true state, nothing hidden): the GT plan of a LIBERO task, which has no step list.
/// A goal that closes a part another goal names comes after it: a goal that puts something
/// into a drawer left open would otherwise close the drawer first and open it again.
///
/// # Errors
/// A message naming the scene problem or the goal that no action could advance.
pub fn full_plan(scene: &cerebra_world::Scene) -> Result<Vec<Skill>, String> {
    let info = SceneInfo::new(scene);
    let mut state = WorldState::from_scene(scene, &info).map_err(|e| e.to_string())?;
    let goals: Vec<Predicate> = scene
        .goal
        .iter()
        .map(|a| Predicate::from_words(&a.words).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    // A part to be closed that another goal names (the drawer a bowl goes into) is closed
    // after that goal; other goals keep their order.
    let named_elsewhere = |p: &str, goals: &[Predicate]| {
        goals
            .iter()
            .any(|g| !matches!(g, Predicate::Close(_)) && g.args().contains(&p))
    };
    let late: Vec<bool> = goals
        .iter()
        .map(|g| matches!(g, Predicate::Close(p) if named_elsewhere(p, &goals)))
        .collect();
    let mut order: Vec<usize> = (0..goals.len()).collect();
    order.sort_by_key(|&i| late[i]);
    let goals: Vec<Predicate> = order.into_iter().map(|i| goals[i].clone()).collect();
    let explored = BTreeSet::new();
    let mut reached = BTreeSet::new();
    let mut plan = Vec::new();
    while !goals.iter().all(|g| state.eval(&info, g)) {
        if plan.len() > 4 * goals.len() + 8 {
            return Err(format!("no plan reaches the goal of '{}'", scene.problem));
        }
        let a = next_action(&info, &state, &goals, &explored, &mut reached).ok_or_else(|| {
            let open: Vec<String> = goals
                .iter()
                .filter(|g| !state.eval(&info, g))
                .map(|g| g.words().join(" "))
                .collect();
            format!(
                "nothing advances ({}) in '{}'",
                open.join("), ("),
                scene.problem
            )
        })?;
        state
            .apply(&info, &a.skill)
            .map_err(|e| format!("{}: {e}", a.skill))?;
        plan.push(a.skill);
    }
    Ok(plan)
}
