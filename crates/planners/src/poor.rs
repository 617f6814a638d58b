//! Deliberately poor planners, to show the metrics separate good plans from bad ones.

use std::sync::Arc;

use cerebra_world::{ActionType, QaQuery, SceneInfo, Skill};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::{Brief, Decision, GtPlanner, Mode, Observation, Planner, PlannerError};

/// The GT plan cut after its first half (rounded up): later steps are never attempted.
#[derive(Debug, Clone)]
pub struct TruncatedPlanner(GtPlanner);

impl TruncatedPlanner {
    /// Keeps the first `ceil(n/2)` of the `(skill, explore?)` steps.
    pub fn new(mut steps: Vec<(Skill, bool)>) -> TruncatedPlanner {
        let keep = steps.len().div_ceil(2);
        steps.truncate(keep);
        TruncatedPlanner(GtPlanner::new(steps))
    }
}

impl Planner for TruncatedPlanner {
    fn name(&self) -> String {
        "truncated".into()
    }
    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError> {
        self.0.begin(brief)
    }
    fn plan(&mut self, obs: &Observation) -> Result<Vec<Decision>, PlannerError> {
        self.0.plan(obs)
    }
    fn next(&mut self, obs: &Observation) -> Result<Decision, PlannerError> {
        self.0.next(obs)
    }
    fn observe(&mut self, obs: &Observation) {
        self.0.observe(obs);
    }
    fn answer(&mut self, q: &str, query: &QaQuery) -> Result<bool, PlannerError> {
        self.0.answer(q, query)
    }
}

/// Uniformly random skill calls over the scene's names (seeded), random VideoQA answers.
#[derive(Debug, Clone)]
pub struct RandomPlanner {
    rng: ChaCha8Rng,
    info: Option<Arc<SceneInfo>>,
    len: usize,
    issued: usize,
}

impl RandomPlanner {
    /// A random planner emitting `len` subgoals per episode, seeded.
    pub fn new(seed: u64, len: usize) -> RandomPlanner {
        RandomPlanner {
            rng: ChaCha8Rng::seed_from_u64(seed),
            info: None,
            len,
            issued: 0,
        }
    }

    fn pick<'a>(&mut self, v: &'a [String]) -> &'a str {
        if v.is_empty() {
            return "";
        }
        &v[(self.rng.next_u64() % v.len() as u64) as usize]
    }

    fn random_skill(&mut self) -> Option<Skill> {
        let info = self.info.clone()?;
        let a = ActionType::ALL[(self.rng.next_u64() % 12) as usize];
        let objects = info.objects.clone();
        let places: Vec<String> = info
            .regions
            .keys()
            .cloned()
            .chain(info.objects.iter().cloned())
            .collect();
        let parts: Vec<String> = info.parts.keys().cloned().collect();
        let switches: Vec<String> = info.switches.iter().cloned().collect();
        let args: Vec<String> = match a {
            ActionType::Open | ActionType::Close => vec![self.pick(&parts).to_string()],
            ActionType::TurnOn | ActionType::TurnOff => vec![self.pick(&switches).to_string()],
            ActionType::Pick | ActionType::Lift => vec![self.pick(&objects).to_string()],
            _ => vec![
                self.pick(&objects).to_string(),
                self.pick(&places).to_string(),
            ],
        };
        if args.iter().any(String::is_empty) {
            let o = self.pick(&objects).to_string();
            return Skill::new(ActionType::Pick, &[&o]).ok();
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        Skill::new(a, &refs).ok()
    }
}

impl Planner for RandomPlanner {
    fn name(&self) -> String {
        "random".into()
    }
    fn begin(&mut self, brief: &Brief) -> Result<(), PlannerError> {
        self.info = Some(brief.scene.clone());
        self.issued = 0;
        Ok(())
    }
    fn plan(&mut self, _obs: &Observation) -> Result<Vec<Decision>, PlannerError> {
        Ok((0..self.len)
            .filter_map(|_| self.random_skill())
            .map(|s| Decision::act(s, Mode::Execute))
            .collect())
    }
    fn next(&mut self, _obs: &Observation) -> Result<Decision, PlannerError> {
        if self.issued >= self.len {
            return Ok(Decision::finished());
        }
        self.issued += 1;
        let mode = if self.rng.next_u32().is_multiple_of(2) {
            Mode::Execute
        } else {
            Mode::Explore
        };
        Ok(match self.random_skill() {
            Some(s) => Decision::act(s, mode),
            None => Decision::finished(),
        })
    }
    fn answer(&mut self, _q: &str, _query: &QaQuery) -> Result<bool, PlannerError> {
        Ok(self.rng.next_u32().is_multiple_of(2))
    }
}
