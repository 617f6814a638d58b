//! The symbolic backend: the discrete [`WorldState`] with skill operators as System 1.

use cerebra_world::{Facts, Loc, Predicate, SceneEvent, Task, View, WorldState, apply_fixed_event};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::{
    Backend, BackendError, Failure, FailureKind, Flow, Outcome, SceneChange, Subgoal, Tick, World,
};

/// The symbolic world of one task. System 1 is the skill operator ([`WorldState::apply`]): one tick
/// per subgoal, failing only when a precondition does not hold, or with probability
/// `executor_failure` (seeded by [`Backend::start`]) when it does.
#[derive(Debug, Clone)]
pub struct SymbolicBackend<'a> {
    task: &'a Task,
    anchors: &'a [WorldState],
    state: WorldState,
    executor_failure: f64,
    rng: ChaCha8Rng,
}

impl<'a> SymbolicBackend<'a> {
    /// A backend over `task`, whose anchor states are `anchors` ([`Task::anchors`], or a prefix of
    /// them for free-running episodes).
    pub fn new(task: &'a Task, anchors: &'a [WorldState], executor_failure: f64) -> Self {
        SymbolicBackend {
            task,
            anchors,
            state: task.start_state(),
            executor_failure,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// The current state.
    pub fn state(&self) -> &WorldState {
        &self.state
    }

    fn err(&self, message: String) -> BackendError {
        BackendError {
            backend: "symbolic",
            message,
            system1: false,
        }
    }
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

impl Facts for SymbolicBackend<'_> {
    fn holds(&mut self, p: &Predicate) -> bool {
        self.state.eval(&self.task.info, p)
    }
}

impl World for SymbolicBackend<'_> {
    fn visible(&mut self, object: &str) -> bool {
        self.state.visible(&self.task.info, object)
    }

    fn view(&mut self) -> View {
        View::of(&self.task.info, &self.state)
    }

    fn image(&mut self) -> Option<Vec<u8>> {
        None
    }

    fn change(&mut self, change: &SceneChange) -> Result<bool, BackendError> {
        match change {
            SceneChange::Event(SceneEvent::Displace { .. }) => {
                Err(self.err("a seeded displacement must come as a move of a chosen object".into()))
            }
            SceneChange::Event(ev) => {
                let before = self.state.clone();
                apply_fixed_event(&mut self.state, ev);
                Ok(self.state != before)
            }
            SceneChange::Move {
                object,
                direction,
                draw,
            } => {
                if !self.task.info.is_object(object) {
                    return Err(self.err(format!(
                        "cannot move '{object}': not an object of the scene"
                    )));
                }
                // The symbolic world cannot move what sits inside a closed container, nor a
                // container whose regions others stand in.
                if !self.state.visible(&self.task.info, object)
                    || self.task.info.regions.values().any(|r| r.target == *object)
                {
                    return Ok(false);
                }
                let here = self.state.objects.get(object).cloned();
                let choices: Vec<&str> = self
                    .task
                    .info
                    .workspace_regions()
                    .into_iter()
                    .filter(|r| here.as_ref() != Some(&Loc::Region(r.to_string())))
                    .collect();
                if choices.is_empty() {
                    return Ok(false);
                }
                // −1 starts from the first region, +1 from the last; the draw spreads the choice.
                let pick = if *direction < 0 { 0 } else { choices.len() - 1 };
                let offset = (*draw % choices.len() as u64) as usize;
                let to = choices[(pick + offset) % choices.len()].to_string();
                self.state.displace(object, Loc::Region(to));
                Ok(true)
            }
        }
    }
}

impl Backend for SymbolicBackend<'_> {
    type State = WorldState;

    fn name(&self) -> &'static str {
        "symbolic"
    }

    fn start(&mut self, seed: u64) -> Result<(), BackendError> {
        self.state = self.task.start_state();
        self.rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5379_6d62_6f6c_6963);
        Ok(())
    }

    fn snapshot(&mut self) -> Result<WorldState, BackendError> {
        Ok(self.state.clone())
    }

    fn restore(&mut self, state: &WorldState) -> Result<(), BackendError> {
        self.state = state.clone();
        Ok(())
    }

    fn anchor(&mut self, step: usize) -> Result<WorldState, BackendError> {
        self.anchors.get(step).cloned().ok_or_else(|| {
            self.err(format!(
                "task '{}' has no anchor state for step {} ({} known)",
                self.task.spec.id,
                step + 1,
                self.anchors.len()
            ))
        })
    }

    fn disturbance_delay(&self) -> usize {
        0
    }

    fn execute(
        &mut self,
        subgoal: &Subgoal,
        budget: usize,
        on_tick: &mut dyn FnMut(&mut dyn World, Tick) -> Flow,
    ) -> Outcome {
        if budget == 0 {
            return Outcome {
                ticks: 0,
                failure: Some(Failure {
                    kind: FailureKind::System1,
                    reason: "no time left for the subgoal".into(),
                }),
            };
        }
        let failure = match &subgoal.skill {
            None => Some(Failure {
                kind: FailureKind::System1,
                reason: format!(
                    "the symbolic System 1 executes skills; it cannot follow the text '{}'",
                    subgoal.instruction
                ),
            }),
            Some(skill) => {
                let mut probe = self.state.clone();
                match probe.apply(&self.task.info, skill) {
                    Err(e) => Some(Failure {
                        kind: FailureKind::Refused,
                        reason: e.to_string(),
                    }),
                    Ok(()) => {
                        if self.executor_failure > 0.0
                            && unit(&mut self.rng) < self.executor_failure
                        {
                            Some(Failure {
                                kind: FailureKind::System1,
                                reason: "System 1 did not complete the subgoal".into(),
                            })
                        } else {
                            self.state = probe;
                            None
                        }
                    }
                }
            }
        };
        on_tick(
            self,
            Tick {
                index: 0,
                settle: true,
            },
        );
        Outcome { ticks: 1, failure }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_tick_per_subgoal_with_the_effect_visible_in_the_callback() {
        let tasks = crate::starter::starter_tasks().expect("starter suite");
        let task = &tasks[0];
        let anchors = task.anchors().expect("anchors");
        let mut b = SymbolicBackend::new(task, &anchors, 0.0);
        b.start(1).expect("start");
        let skill = task.spec.steps[0].skill.clone();
        let effect = skill.effect();
        let mut seen = Vec::new();
        let out = b.execute(
            &Subgoal {
                instruction: skill.phrase(),
                skill: Some(skill.clone()),
            },
            5,
            &mut |w, t| {
                seen.push((t, w.holds(&effect)));
                Flow::Continue
            },
        );
        assert_eq!(
            out,
            Outcome {
                ticks: 1,
                failure: None
            }
        );
        assert_eq!(
            seen,
            vec![(
                Tick {
                    index: 0,
                    settle: true
                },
                true
            )]
        );
        // The same skill again is refused (its precondition no longer holds) and costs a tick.
        let again = b.execute(
            &Subgoal {
                instruction: skill.phrase(),
                skill: Some(skill),
            },
            5,
            &mut |_, _| Flow::Continue,
        );
        assert_eq!(again.ticks, 1);
        assert_eq!(again.failure.map(|f| f.kind), Some(FailureKind::Refused));
        // Anchors restore; unknown steps are errors naming the task.
        let a1 = b.anchor(1).expect("anchor 1");
        b.restore(&a1).expect("restore");
        assert_eq!(b.state(), &anchors[1]);
        let e = b.anchor(99).expect_err("no step 100");
        assert!(e.message.contains(&task.spec.id), "{e}");
    }

    #[test]
    fn moves_alternate_ends_and_text_only_subgoals_fail() {
        let tasks = crate::starter::starter_tasks().expect("starter suite");
        let task = &tasks[0];
        let anchors = task.anchors().expect("anchors");
        let mut b = SymbolicBackend::new(task, &anchors, 0.0);
        b.start(1).expect("start");
        let obj = task.info.objects[0].clone();
        let before = b.state().objects.get(&obj).cloned();
        let moved = b
            .change(&SceneChange::Move {
                object: obj.clone(),
                direction: -1,
                draw: 0,
            })
            .expect("move");
        assert!(moved);
        assert_ne!(b.state().objects.get(&obj).cloned(), before);
        assert!(
            b.change(&SceneChange::Move {
                object: "no_such_thing".into(),
                direction: 1,
                draw: 0,
            })
            .is_err()
        );
        let out = b.execute(
            &Subgoal {
                skill: None,
                instruction: task.spec.instruction.clone(),
            },
            5,
            &mut |_, _| Flow::Continue,
        );
        assert_eq!(out.failure.map(|f| f.kind), Some(FailureKind::System1));
    }
}
