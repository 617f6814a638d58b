//! A learned System 1 behind a policy server: the observation mapping, action chunks, settle
//! steps, per-query latency, retries with backoff, and the episode-level fault.
//!
//! # Timing
//! At the start of an episode ([`Policy::begin_episode`]) the policy first emits
//! [`ChunkConfig::settle_steps`] no-op actions (`[0, 0, 0, 0, 0, 0, −1]`: openpi's LIBERO example
//! waits ten steps for objects to settle). Then, whenever its queue is empty, it queries the
//! server and queues the first [`ChunkConfig::replan_steps`] actions of the chunk (openpi: 5);
//! one action leaves the queue per control step. At a subgoal switch ([`Policy::reset`]) the queue
//! is kept, as RoboCerebra's evaluator keeps it, unless [`ChunkConfig::clear_queue_on_switch`].
//! A learned policy never declares a step done, except after [`ChunkConfig::subgoal_steps`]
//! actions when that is set (so a free-running planner gets the word back).
//!
//! # Failures
//! A query that fails to connect, times out or loses its connection is retried after a backoff
//! that doubles ([`Connection::retries`], [`Connection::backoff_ms`]), each time on a fresh
//! connection. When the retries are spent, or the server reports an error, the policy is dead
//! for the rest of the episode: every call answers [`PolicyStatus::Failed`] with a reason naming
//! the URL, at once, and [`Policy::fault`] says so, so the run can mark the episode interrupted
//! (and run it again later). The next episode tries the server again.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use cerebra_env::GymObservation;

use crate::mapping::ObsMapping;
use crate::transport::{Transport, TransportError};
use crate::{Policy, PolicyError, PolicyInput, PolicyOutput, PolicyStatus, StepCommand};

/// How the gripper dimension of the server's actions is turned into the env's (−1 open, +1
/// close).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GripperMode {
    /// As sent (openpi's LIBERO policies speak the env's convention).
    #[default]
    Raw,
    /// `sign(2g − 1)`, then negated: OpenVLA's `[0, 1]` open-to-close convention, as
    /// RoboCerebra's evaluator post-processes OpenVLA actions.
    BinarizeInvert,
    /// `sign(2g − 1)` only.
    Binarize,
}

impl GripperMode {
    fn apply(self, g: f64) -> f64 {
        let sign = |x: f64| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        match self {
            GripperMode::Raw => g,
            GripperMode::Binarize => sign(2.0 * g - 1.0),
            GripperMode::BinarizeInvert => -sign(2.0 * g - 1.0),
        }
    }
}

/// Chunk handling and episode timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChunkConfig {
    /// Actions of each chunk run open-loop before the next query (fewer when the chunk is
    /// shorter). Default 5 (openpi's `replan_steps`); RoboCerebra's OpenVLA-OFT uses 8.
    pub replan_steps: usize,
    /// Drop the queued actions at a subgoal switch. Default false: RoboCerebra's evaluator keeps
    /// the queue, so leftovers of the previous step's chunk run after the switch.
    pub clear_queue_on_switch: bool,
    /// No-op steps at the start of every episode before the first query. Default 10 (openpi's
    /// `num_steps_wait`; RoboCerebra's evaluator waits 15).
    pub settle_steps: usize,
    /// Report a step done after this many actions (`None`: never; the protocol's segment time
    /// ends it). Default none.
    pub subgoal_steps: Option<usize>,
}

impl Default for ChunkConfig {
    fn default() -> Self {
        ChunkConfig {
            replan_steps: 5,
            clear_queue_on_switch: false,
            settle_steps: 10,
            subgoal_steps: None,
        }
    }
}

/// Everything that decides what a learned policy does (stored with results).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LearnedConfig {
    /// The request built from each observation.
    pub mapping: ObsMapping,
    /// Chunks and timing.
    pub chunk: ChunkConfig,
    /// Gripper post-processing. Default raw.
    pub gripper: GripperMode,
    /// Side of the camera frames rendered for the policy before the mapping resizes them.
    /// Default 256 (LIBERO's and RoboCerebra's `camera_heights`).
    pub camera_size: usize,
}

impl Default for LearnedConfig {
    fn default() -> Self {
        LearnedConfig::openpi()
    }
}

impl LearnedConfig {
    /// openpi's LIBERO example.
    pub fn openpi() -> LearnedConfig {
        LearnedConfig {
            mapping: ObsMapping::openpi_libero(),
            chunk: ChunkConfig::default(),
            gripper: GripperMode::Raw,
            camera_size: 256,
        }
    }

    /// OpenVLA's REST deploy, post-processed as RoboCerebra's evaluator does (binarized and
    /// inverted gripper), one action per query unless the server sends chunks.
    pub fn openvla() -> LearnedConfig {
        LearnedConfig {
            mapping: ObsMapping::openvla(),
            gripper: GripperMode::BinarizeInvert,
            ..LearnedConfig::openpi()
        }
    }
}

/// How the client treats its connection (not part of the results' configuration).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Deadline of each connect and each read. Default 30 s (a cold model's first query).
    pub timeout: Duration,
    /// Retries of a query after a connect failure, timeout or lost connection. Default 3.
    pub retries: u32,
    /// First backoff; it doubles per retry. Default 500 ms.
    pub backoff_ms: u64,
    /// Open a fresh connection for every episode (a restarted server is picked up between
    /// episodes, and replay servers, which keep one cursor per connection, restart). Default true.
    pub per_episode: bool,
}

impl Default for Connection {
    fn default() -> Self {
        Connection {
            timeout: Duration::from_secs(30),
            retries: 3,
            backoff_ms: 500,
            per_episode: true,
        }
    }
}

/// Latency of the queries of an episode or run, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LatencySummary {
    /// Queries.
    pub queries: usize,
    /// Mean.
    pub mean_ms: f64,
    /// Median (nearest rank).
    pub p50_ms: f64,
    /// 95th percentile (nearest rank).
    pub p95_ms: f64,
    /// Maximum.
    pub max_ms: f64,
}

impl LatencySummary {
    /// The summary of samples (zeros when there are none).
    pub fn of(samples: &[f64]) -> LatencySummary {
        if samples.is_empty() {
            return LatencySummary::default();
        }
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let rank = |p: f64| s[((p * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1];
        LatencySummary {
            queries: s.len(),
            mean_ms: s.iter().sum::<f64>() / s.len() as f64,
            p50_ms: rank(0.5),
            p95_ms: rank(0.95),
            max_ms: s[s.len() - 1],
        }
    }
}

/// A learned System 1 behind a [`Transport`].
pub struct LearnedPolicy {
    config: LearnedConfig,
    conn: Connection,
    transport: Box<dyn Transport>,
    instruction: Option<String>,
    queue: VecDeque<[f64; 7]>,
    settle_left: usize,
    acted: usize,
    dead: Option<String>,
    latencies: Vec<f64>,
    sleep: fn(Duration),
}

impl std::fmt::Debug for LearnedPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LearnedPolicy")
            .field("url", &self.transport.url())
            .field("queued", &self.queue.len())
            .field("dead", &self.dead)
            .finish_non_exhaustive()
    }
}

impl LearnedPolicy {
    /// A policy over a transport.
    pub fn new(transport: Box<dyn Transport>, config: LearnedConfig, conn: Connection) -> Self {
        let settle_left = config.chunk.settle_steps;
        LearnedPolicy {
            config,
            conn,
            transport,
            instruction: None,
            queue: VecDeque::new(),
            settle_left,
            acted: 0,
            dead: None,
            latencies: Vec::new(),
            sleep: std::thread::sleep,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LearnedConfig {
        &self.config
    }

    /// Actions queued from the last chunk.
    pub fn queued(&self) -> usize {
        self.queue.len()
    }

    /// Replaces the sleep used for backoffs (tests).
    pub fn with_sleep(mut self, sleep: fn(Duration)) -> Self {
        self.sleep = sleep;
        self
    }

    fn query(&mut self, obs: &GymObservation) -> Result<Vec<[f64; 7]>, String> {
        let instruction = self.instruction.clone().unwrap_or_default();
        let t0 = Instant::now();
        let request =
            self.config.mapping.build(obs, &instruction).map_err(|e| {
                format!("building the observation for {}: {e}", self.transport.url())
            })?;
        let mut attempt = 0u32;
        let mut first: Option<TransportError> = None;
        loop {
            match self.transport.infer(&request) {
                Ok(chunk) => {
                    self.latencies.push(t0.elapsed().as_secs_f64() * 1e3);
                    return Ok(chunk);
                }
                Err(e) if e.retryable() && attempt < self.conn.retries => {
                    first.get_or_insert(e);
                    let wait = self.conn.backoff_ms.saturating_mul(1 << attempt.min(16));
                    (self.sleep)(Duration::from_millis(wait));
                    attempt += 1;
                }
                Err(e) => return Err(self.reason(first.as_ref(), &e, attempt)),
            }
        }
    }

    fn reason(
        &self,
        first: Option<&TransportError>,
        last: &TransportError,
        retries: u32,
    ) -> String {
        let what = match first {
            Some(f) if f != last => format!("{f}; after {retries} retries: {last}"),
            Some(_) => format!("{last} (after {retries} retries)"),
            None => last.to_string(),
        };
        format!(
            "policy server {} ({}): {what}",
            self.transport.url(),
            self.transport.protocol()
        )
    }
}

impl Policy for LearnedPolicy {
    fn name(&self) -> String {
        self.transport.protocol().into()
    }

    fn begin_episode(&mut self) {
        self.queue.clear();
        self.settle_left = self.config.chunk.settle_steps;
        self.acted = 0;
        self.dead = None;
        self.latencies.clear();
        if self.conn.per_episode {
            self.transport.close();
        }
    }

    fn reset(&mut self, step: &StepCommand) -> Result<(), PolicyError> {
        self.instruction = Some(step.instruction.clone());
        self.acted = 0;
        if self.config.chunk.clear_queue_on_switch {
            self.queue.clear();
        }
        Ok(())
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<PolicyOutput, PolicyError> {
        self.next_action(input.obs)
    }

    fn fault(&self) -> Option<String> {
        self.dead.clone()
    }

    fn latencies_ms(&self) -> Vec<f64> {
        self.latencies.clone()
    }

    fn cameras(&self) -> (Vec<String>, usize) {
        (self.config.mapping.cameras(), self.config.camera_size)
    }

    /// True when the next call queries the server: the settle steps are over and the queue is
    /// empty (or may be emptied by a subgoal switch, when switches clear it).
    fn wants_images(&self) -> bool {
        self.config.chunk.clear_queue_on_switch || (self.settle_left == 0 && self.queue.is_empty())
    }
}

impl LearnedPolicy {
    /// [`Policy::act`] on the observation alone (a learned policy reads nothing else).
    ///
    /// # Errors
    /// [`PolicyError::NoStep`] before the first [`Policy::reset`].
    pub fn next_action(&mut self, obs: &GymObservation) -> Result<PolicyOutput, PolicyError> {
        if self.instruction.is_none() {
            return Err(PolicyError::NoStep);
        }
        if let Some(why) = &self.dead {
            return Ok(PolicyOutput {
                actions: Vec::new(),
                status: PolicyStatus::Failed(why.clone()),
            });
        }
        if self
            .config
            .chunk
            .subgoal_steps
            .is_some_and(|n| self.acted >= n)
        {
            return Ok(PolicyOutput {
                actions: Vec::new(),
                status: PolicyStatus::Done,
            });
        }
        let action = if self.settle_left > 0 {
            self.settle_left -= 1;
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]
        } else {
            if self.queue.is_empty() {
                match self.query(obs) {
                    Ok(chunk) => {
                        let n = self.config.chunk.replan_steps.max(1).min(chunk.len());
                        let g = self.config.gripper;
                        self.queue.extend(chunk.into_iter().take(n).map(|mut a| {
                            a[6] = g.apply(a[6]);
                            a
                        }));
                    }
                    Err(why) => {
                        self.dead = Some(why.clone());
                        return Ok(PolicyOutput {
                            actions: Vec::new(),
                            status: PolicyStatus::Failed(why),
                        });
                    }
                }
            }
            match self.queue.pop_front() {
                Some(a) => a,
                None => {
                    return Ok(PolicyOutput {
                        actions: Vec::new(),
                        status: PolicyStatus::Failed("the server sent an empty chunk".into()),
                    });
                }
            }
        };
        self.acted += 1;
        Ok(PolicyOutput {
            actions: vec![action],
            status: PolicyStatus::Acting,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::Request;
    use std::sync::{Arc, Mutex};

    /// A transport that answers chunks numbered by query, or fails as told.
    struct Fake {
        queries: Arc<Mutex<Vec<String>>>,
        fail: Arc<Mutex<Vec<TransportError>>>,
    }

    impl Transport for Fake {
        fn url(&self) -> &str {
            "ws://fake:1"
        }
        fn protocol(&self) -> &'static str {
            "openpi"
        }
        fn infer(&mut self, r: &Request) -> Result<Vec<[f64; 7]>, TransportError> {
            if let Some(e) = self.fail.lock().unwrap().pop() {
                return Err(e);
            }
            let mut q = self.queries.lock().unwrap();
            let prompt = match r.get("prompt") {
                Some(crate::wire::Field::Text(t)) => t.clone(),
                _ => String::new(),
            };
            q.push(prompt);
            let n = q.len() as f64;
            Ok((0..10)
                .map(|i| [n, f64::from(i), 0.0, 0.0, 0.0, 0.0, 1.0])
                .collect())
        }
        fn close(&mut self) {}
    }

    type Shared<T> = Arc<Mutex<Vec<T>>>;

    fn policy(chunk: ChunkConfig) -> (LearnedPolicy, Shared<String>, Shared<TransportError>) {
        let queries = Arc::new(Mutex::new(Vec::new()));
        let fail = Arc::new(Mutex::new(Vec::new()));
        let mut cfg = LearnedConfig::openpi();
        cfg.chunk = chunk;
        cfg.mapping.images.clear();
        cfg.mapping.state_key = None;
        let p = LearnedPolicy::new(
            Box::new(Fake {
                queries: queries.clone(),
                fail: fail.clone(),
            }),
            cfg,
            Connection {
                backoff_ms: 1,
                ..Connection::default()
            },
        )
        .with_sleep(|_| {});
        (p, queries, fail)
    }

    fn act(p: &mut LearnedPolicy, obs: &cerebra_env::GymObservation) -> PolicyOutput {
        p.next_action(obs).unwrap()
    }

    #[test]
    fn settle_then_chunks_of_replan_steps_and_the_queue_survives_a_switch() {
        let (mut p, queries, _) = policy(ChunkConfig {
            settle_steps: 2,
            ..ChunkConfig::default()
        });
        let obs = cerebra_env::GymObservation::default();
        p.begin_episode();
        p.reset(&StepCommand {
            instruction: "a".into(),
            skill: None,
        })
        .unwrap();
        let mut got = Vec::new();
        for _ in 0..4 {
            got.push(act(&mut p, &obs).actions[0]);
        }
        assert_eq!(got[0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!(got[1], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        assert_eq!((got[2][0], got[2][1]), (1.0, 0.0));
        assert_eq!(p.queued(), 3);
        // A switch keeps the queue: three more of chunk 1, then chunk 2 with the new prompt.
        p.reset(&StepCommand {
            instruction: "b".into(),
            skill: None,
        })
        .unwrap();
        for i in 2..5 {
            assert_eq!(act(&mut p, &obs).actions[0][..2], [1.0, f64::from(i)]);
        }
        assert_eq!(act(&mut p, &obs).actions[0][..2], [2.0, 0.0]);
        assert_eq!(*queries.lock().unwrap(), vec!["a".to_string(), "b".into()]);
        assert_eq!(p.latencies_ms().len(), 2);
    }

    #[test]
    fn clearing_at_a_switch_queries_again() {
        let (mut p, queries, _) = policy(ChunkConfig {
            settle_steps: 0,
            clear_queue_on_switch: true,
            ..ChunkConfig::default()
        });
        let obs = cerebra_env::GymObservation::default();
        p.begin_episode();
        p.reset(&StepCommand {
            instruction: "a".into(),
            skill: None,
        })
        .unwrap();
        act(&mut p, &obs);
        p.reset(&StepCommand {
            instruction: "b".into(),
            skill: None,
        })
        .unwrap();
        assert_eq!(act(&mut p, &obs).actions[0][..2], [2.0, 0.0]);
        assert_eq!(queries.lock().unwrap().len(), 2);
    }

    #[test]
    fn retries_then_a_dead_server_fails_the_episode_naming_the_url() {
        let (mut p, _, fail) = policy(ChunkConfig {
            settle_steps: 0,
            ..ChunkConfig::default()
        });
        let obs = cerebra_env::GymObservation::default();
        p.begin_episode();
        p.reset(&StepCommand {
            instruction: "a".into(),
            skill: None,
        })
        .unwrap();
        // Two transient failures are retried away.
        fail.lock().unwrap().extend([
            TransportError::Connect("refused".into()),
            TransportError::Timeout(Duration::from_secs(1)),
        ]);
        assert_eq!(act(&mut p, &obs).status, PolicyStatus::Acting);
        // Four in a row exhaust the three retries.
        for _ in 0..4 {
            act(&mut p, &obs);
        }
        assert_eq!(p.queued(), 0);
        fail.lock()
            .unwrap()
            .extend(std::iter::repeat_with(|| TransportError::Connect("refused".into())).take(4));
        let out = act(&mut p, &obs);
        let PolicyStatus::Failed(why) = &out.status else {
            panic!("{out:?}")
        };
        assert!(
            why.contains("ws://fake:1") && why.contains("after 3 retries"),
            "{why}"
        );
        assert_eq!(p.fault().as_deref(), Some(why.as_str()));
        // Dead for the rest of the episode, alive again in the next.
        assert!(matches!(act(&mut p, &obs).status, PolicyStatus::Failed(_)));
        p.begin_episode();
        p.reset(&StepCommand {
            instruction: "a".into(),
            skill: None,
        })
        .unwrap();
        assert_eq!(act(&mut p, &obs).status, PolicyStatus::Acting);
        assert!(p.fault().is_none());
    }

    #[test]
    fn openvla_grippers_are_binarized_and_inverted() {
        assert_eq!(GripperMode::BinarizeInvert.apply(0.9), -1.0);
        assert_eq!(GripperMode::BinarizeInvert.apply(0.1), 1.0);
        assert_eq!(GripperMode::Raw.apply(0.3), 0.3);
    }

    #[test]
    fn latency_percentiles_use_nearest_rank() {
        let s: Vec<f64> = (1..=100).map(f64::from).collect();
        let l = LatencySummary::of(&s);
        assert_eq!((l.p50_ms, l.p95_ms, l.max_ms), (50.0, 95.0, 100.0));
        assert_eq!(l.mean_ms, 50.5);
    }
}
