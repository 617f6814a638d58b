//! `cerebra eval`: evaluate a System 2 planner on the symbolic or the physical backend.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cerebra_bench::episode::{EpisodeConfig, ObservationMode, Protocol, Switching, TableRule};
use cerebra_bench::journal::Journal;
use cerebra_bench::progress::Bar;
use cerebra_bench::report::Results;
use cerebra_bench::run::{
    ExecOptions, PhysicalRun, PlannerChoice, RunConfig, Shard, TaskRef, execute,
};
use cerebra_planners::llm::{LlmConfig, Secret};
use cerebra_world::{AnchorSource, Task, TaskType};

use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlannerArg {
    /// The canonical steps (GT plan).
    Gt,
    /// The built-in symbolic planner with a memory bank.
    Symbolic,
    /// The symbolic planner without memory (ablation).
    SymbolicNomem,
    /// The GT plan cut in half (a deliberately poor planner).
    Truncated,
    /// Random subgoals (a deliberately poor planner).
    Random,
    /// An OpenAI-compatible model server.
    Llm,
}

/// Backends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// The discrete symbolic world.
    Symbolic,
    /// MuJoCo with LIBERO's scenes; System 1 is `--policy` (the scripted controller by default).
    Physical,
}

/// System 1 on the physical backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PolicyArg {
    /// The scripted controller (privileged: it reads the simulator).
    Scripted,
    /// A learned policy behind openpi's websocket policy server (π0, π0-FAST, OpenVLA-OFT ports).
    Openpi,
    /// A learned policy behind OpenVLA's REST deploy (`POST /act`, json-numpy bodies).
    OpenvlaRest,
}

impl PolicyArg {
    fn label(self) -> &'static str {
        match self {
            PolicyArg::Scripted => "scripted",
            PolicyArg::Openpi => "openpi",
            PolicyArg::OpenvlaRest => "openvla-rest",
        }
    }
}

/// Gripper post-processing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GripperArg {
    /// As sent (the env's −1 open / +1 close).
    Raw,
    /// `sign(2g − 1)`, negated (OpenVLA's [0, 1] convention).
    BinarizeInvert,
    /// `sign(2g − 1)`.
    Binarize,
}

/// System 1 options of `cerebra eval` (learned policies over the wire).
#[derive(Debug, clap::Args)]
pub struct PolicyArgs {
    /// System 1 on the physical backend.
    #[arg(long, value_enum, default_value = "scripted")]
    pub policy: PolicyArg,
    /// The policy server (`ws://HOST:PORT` for openpi, `http://HOST:PORT` for OpenVLA REST).
    /// Repeat it to serve parallel workers: worker w uses the (w mod n)-th; the default worker
    /// count is then the number of servers.
    #[arg(long = "policy-url")]
    pub policy_url: Vec<String>,
    /// A JSON file with the policy's settings (`mapping`, `chunk`, `gripper`, `camera_size`),
    /// merged over the protocol's preset; unknown keys are refused.
    #[arg(long)]
    pub policy_config: Option<PathBuf>,
    /// Actions of each chunk run open-loop per query (default: openpi's 5).
    #[arg(long)]
    pub replan_steps: Option<usize>,
    /// No-op steps at the start of every episode before the first query (default: openpi's 10).
    #[arg(long)]
    pub settle_steps: Option<usize>,
    /// Drop queued actions at a subgoal switch (RoboCerebra's evaluator keeps them).
    #[arg(long)]
    pub clear_queue_on_switch: bool,
    /// Report a step done after this many actions (lets a free-running planner decide again).
    #[arg(long)]
    pub subgoal_steps: Option<usize>,
    /// The `unnorm_key` sent with every request (OpenVLA REST; e.g. `libero_spatial`).
    #[arg(long)]
    pub unnorm_key: Option<String>,
    /// Gripper post-processing of the server's actions (default: raw for openpi,
    /// binarize-invert for OpenVLA REST, as RoboCerebra's evaluator treats OpenVLA).
    #[arg(long, value_enum)]
    pub gripper: Option<GripperArg>,
    /// Per-query deadline in milliseconds.
    #[arg(long, default_value_t = 30_000)]
    pub policy_timeout_ms: u64,
    /// Retries of a query after a connect failure, timeout or lost connection.
    #[arg(long, default_value_t = 3)]
    pub policy_retries: u32,
    /// First backoff in milliseconds (doubles per retry).
    #[arg(long, default_value_t = 500)]
    pub policy_backoff_ms: u64,
    /// openpi's `Authorization: Api-Key` (prefer the environment variable; never printed).
    #[arg(long, env = "CEREBRA_POLICY_API_KEY", hide_env_values = true)]
    pub policy_api_key: Option<String>,
}

/// The start-up probe of a policy server (openpi: the handshake and its metadata frame; REST: a
/// TCP connection): what it said, or why it cannot be used.
fn probe(policy: PolicyArg, url: &str) -> Result<String, String> {
    let t = std::time::Duration::from_secs(3);
    match policy {
        PolicyArg::Openpi => {
            let mut c =
                cerebra_policies::OpenpiClient::new(url, t, None).map_err(|e| e.to_string())?;
            c.connect().map_err(|e| e.to_string())?;
            let meta = c.metadata().map(ToString::to_string).unwrap_or_default();
            let meta: String = meta.chars().take(160).collect();
            cerebra_policies::Transport::close(&mut c);
            Ok(format!("reachable, metadata {meta}"))
        }
        PolicyArg::OpenvlaRest => {
            let (host, port, _) = cerebra_policies::transport::split_url(url, &["http"], 80)
                .map_err(|e| e.to_string())?;
            cerebra_policies::transport::connect(&host, port, t).map_err(|e| e.to_string())?;
            Ok("reachable".into())
        }
        PolicyArg::Scripted => Ok(String::new()),
    }
}

/// The start-up probe of an OpenAI-compatible model server: a TCP connection to its host.
fn probe_llm(base_url: &str) -> Result<(), String> {
    let default_port = if base_url.trim().starts_with("https://") {
        443
    } else {
        80
    };
    let (host, port, _) =
        cerebra_policies::transport::split_url(base_url, &["http", "https"], default_port)
            .map_err(|e| e.to_string())?;
    cerebra_policies::transport::connect(&host, port, std::time::Duration::from_secs(3))
        .map(drop)
        .map_err(|e| e.to_string())
}

fn merge_json(base: &mut serde_json::Value, over: &serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) if v.is_object() => merge_json(slot, v),
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

impl PolicyArgs {
    /// The learned policy's resolved settings (`None` for the scripted controller).
    ///
    /// # Errors
    /// An unreadable or invalid `--policy-config`.
    pub fn learned(&self) -> anyhow::Result<Option<cerebra_policies::LearnedConfig>> {
        let mut cfg = match self.policy {
            PolicyArg::Scripted => return Ok(None),
            PolicyArg::Openpi => cerebra_policies::LearnedConfig::openpi(),
            PolicyArg::OpenvlaRest => cerebra_policies::LearnedConfig::openvla(),
        };
        if let Some(path) = &self.policy_config {
            let text = std::fs::read_to_string(path)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let over: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            let mut v = serde_json::to_value(&cfg)?;
            merge_json(&mut v, &over);
            cfg = serde_json::from_value(v)
                .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        }
        if let Some(n) = self.replan_steps {
            cfg.chunk.replan_steps = n.max(1);
        }
        if let Some(n) = self.settle_steps {
            cfg.chunk.settle_steps = n;
        }
        if self.clear_queue_on_switch {
            cfg.chunk.clear_queue_on_switch = true;
        }
        if self.subgoal_steps.is_some() {
            cfg.chunk.subgoal_steps = self.subgoal_steps;
        }
        if let Some(g) = self.gripper {
            cfg.gripper = match g {
                GripperArg::Raw => cerebra_policies::GripperMode::Raw,
                GripperArg::BinarizeInvert => cerebra_policies::GripperMode::BinarizeInvert,
                GripperArg::Binarize => cerebra_policies::GripperMode::Binarize,
            };
        }
        if let Some(k) = &self.unnorm_key {
            cfg.mapping
                .extra
                .insert("unnorm_key".into(), serde_json::Value::String(k.clone()));
        }
        Ok(Some(cfg))
    }
}

/// Protocols.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProtocolArg {
    /// Closed loop: monitor, update memory, replan.
    Hpe,
    /// Plan once, then execute.
    Planner,
    /// The task's canonical steps straight to System 1.
    GtPlan,
    /// No planner: System 1 gets the whole task instruction (the paper's VLA-only baseline).
    VlaOnly,
}

/// What the planner observes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObservationArg {
    /// Camera images and the instruction (the paper's setting; needs a rendering backend).
    Images,
    /// Images plus the symbolic scene view.
    ImagesSymbolic,
    /// The symbolic scene view (the only one the symbolic backend has).
    Symbolic,
    /// Instruction and subgoal feedback only.
    Blind,
}

/// Where the leave-the-table-then-return rule applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableRuleArg {
    /// As released: the coffee table only.
    Released,
    /// Every workspace's table region (not comparable with the paper).
    Everywhere,
}

/// Switching modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SwitchingArg {
    /// Paper mode: fixed segments from anchor states.
    Anchor,
    /// Closed-loop mode: no resets.
    Free,
}

/// Table formats for text output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum TableArg {
    /// Markdown.
    #[default]
    Markdown,
    /// LaTeX tabular.
    Latex,
    /// CSV.
    Csv,
}

/// Arguments of `cerebra eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Backend.
    #[arg(long, value_enum, default_value = "symbolic")]
    pub backend: BackendArg,
    /// Planner.
    #[arg(long, value_enum, default_value = "symbolic")]
    pub planner: PlannerArg,
    /// Task folders, case folders, or folders containing them (default: suite/robocerebra/test,
    /// the 60 generated test tasks, if present; else suite/starter, else the built-in starter
    /// suite). `--tasks suite/starter` is the quick 18-task suite.
    #[arg(long, num_args = 1..)]
    pub tasks: Vec<PathBuf>,
    /// Only these task types (e.g. Ideal, Memory_Exploration, rd).
    #[arg(long = "type", num_args = 1..)]
    pub types: Vec<String>,
    /// Trials per task. Default 10, the paper's (600 rollouts over 60 tasks); the released
    /// evaluator's default is 5, and results say which was used.
    #[arg(long, default_value_t = 10)]
    pub trials: u32,
    /// Run seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Protocol.
    #[arg(long, value_enum, default_value = "hpe")]
    pub protocol: ProtocolArg,
    /// Step switching.
    #[arg(long, value_enum, default_value = "anchor")]
    pub switching: SwitchingArg,
    /// What the planner observes (recorded in every result). Default: symbolic on the symbolic
    /// backend (its only view); on the physical backend images (rendered agentview frames at every
    /// planner query: the paper's setting), or images-symbolic for the built-in symbolic planner,
    /// which reads only the facts.
    #[arg(long, value_enum)]
    pub observation: Option<ObservationArg>,
    /// Where the leave-the-table-then-return rule applies (default: as released).
    #[arg(long, value_enum, default_value = "released")]
    pub table_rule: TableRuleArg,
    /// Ticks per segment. Default: 6 subgoals on the symbolic backend, 150 control steps on the
    /// physical backend (the released evaluator's `switch_steps`).
    #[arg(long)]
    pub segment_ticks: Option<usize>,
    /// Physical backend: write a per-step JSONL rollout record of every episode under
    /// `DIR/<task>/` (default: `<report>/rollouts` when `--report` is given).
    #[arg(long)]
    pub rollouts: Option<PathBuf>,
    /// Physical backend: also write an mp4 per episode beside its rollout record, with the active
    /// subgoal written on the frame.
    #[arg(long)]
    pub video: bool,
    /// Probability that System 1 fails a valid subgoal.
    #[arg(long, default_value_t = 0.0)]
    pub executor_failure: f64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The episode journal (append-only; a rerun resumes). Default: `cerebra-runs/<config hash>.jsonl`.
    #[arg(long)]
    pub journal: Option<PathBuf>,
    /// Do not keep a journal.
    #[arg(long, conflicts_with = "journal")]
    pub no_journal: bool,
    /// Run one shard `i/n` of the job list (default from SLURM_ARRAY_TASK_ID/COUNT or
    /// JOB_COMPLETION_INDEX with CEREBRA_SHARD_COUNT).
    #[arg(long)]
    pub shard: Option<String>,
    /// How results are printed and saved.
    #[command(flatten)]
    pub results: ResultsArgs,
    /// System 1.
    #[command(flatten)]
    pub system1: PolicyArgs,
    /// LLM: base URL of the OpenAI-compatible server.
    #[arg(
        long,
        env = "OPENAI_BASE_URL",
        default_value = "http://127.0.0.1:8000/v1"
    )]
    pub llm_base_url: String,
    /// LLM: model name.
    #[arg(long, env = "OPENAI_MODEL", default_value = "gpt-4o")]
    pub llm_model: String,
    /// LLM: API key (prefer the environment variable; it is never printed or stored).
    #[arg(long, env = "OPENAI_API_KEY", hide_env_values = true)]
    pub llm_api_key: Option<String>,
    /// The blind ablation: the same as `--observation blind`.
    #[arg(long)]
    pub blind: bool,
    /// LLM: per-request timeout in milliseconds.
    #[arg(long, default_value_t = 60_000)]
    pub llm_timeout_ms: u64,
    /// LLM: retries after transient failures.
    #[arg(long, default_value_t = 3)]
    pub llm_retries: u32,
    /// LLM: first backoff in milliseconds.
    #[arg(long, default_value_t = 500)]
    pub llm_backoff_ms: u64,
    /// LLM: response cache directory.
    #[arg(long)]
    pub llm_cache: Option<PathBuf>,
    /// LLM: do not request `response_format: json_object`.
    #[arg(long)]
    pub no_json_mode: bool,
}

/// How results are printed and saved (`cerebra eval` and `cerebra merge`).
#[derive(Debug, clap::Args)]
pub struct ResultsArgs {
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub output_format: OutputFormat,
    /// Table format for text output.
    #[arg(long, value_enum, default_value_t)]
    pub table: TableArg,
    /// Also write results.json, results.md, results.tex and results.csv into this folder.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

impl ResultsArgs {
    /// Writes the report folder when one was asked for, then prints the results.
    ///
    /// # Errors
    /// I/O errors writing the report or stdout.
    pub fn emit(&self, r: &Results, label: &str) -> anyhow::Result<()> {
        if let Some(dir) = &self.report {
            r.write_all(dir)?;
            eprintln!("report: {}/results.{{json,md,tex,csv}}", dir.display());
        }
        print_results(r, self.output_format, self.table, label)
    }
}

/// The default suite of `cerebra eval`: the 60 generated RoboCerebra-scale test tasks.
pub const DEFAULT_SUITE: &str = "suite/robocerebra/test";

/// The checkout this binary was built from.
fn source_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `rel` in the installation: the nearest folder above the running binary that holds it (a
/// checkout's `target/release/cerebra`, or a copy of the repository beside an installed binary),
/// else the checkout the binary was built from. Independent of the working directory.
pub fn installed(rel: &str) -> Option<PathBuf> {
    let exe = std::env::current_exe().ok();
    let above = exe.iter().flat_map(|e| e.ancestors().skip(1));
    above
        .map(Path::to_path_buf)
        .chain(std::iter::once(source_root()))
        .map(|d| d.join(rel))
        .find(|d| d.is_dir())
        .map(|d| d.canonicalize().unwrap_or(d))
}

/// Tasks that failed to load: task key (`<type folder>/<folder name>`) → (type, error).
pub type LoadErrors = BTreeMap<String, (TaskType, String)>;

/// Loads tasks; those that fail to load are returned with their error.
pub fn load_tasks(dirs: &[PathBuf], types: &[String]) -> anyhow::Result<(Vec<Task>, LoadErrors)> {
    let wanted: Vec<TaskType> = types
        .iter()
        .map(|t| TaskType::parse(t).ok_or_else(|| anyhow::anyhow!("unknown task type '{t}'")))
        .collect::<Result<_, _>>()?;
    let keep = |t: TaskType| wanted.is_empty() || wanted.contains(&t);
    let mut tasks = Vec::new();
    let mut errors = BTreeMap::new();
    let dirs: Vec<PathBuf> = if !dirs.is_empty() {
        dirs.to_vec()
    } else if let Some(d) = installed(DEFAULT_SUITE) {
        eprintln!("tasks: the default suite, {}", d.display());
        vec![d]
    } else {
        tasks = cerebra_bench::starter::starter_tasks()?;
        eprintln!(
            "note: the default suite ({DEFAULT_SUITE}) is not beside this installation (looked \
             above {} and in {}); evaluating the {} built-in starter tasks instead (--tasks DIR \
             names a suite)",
            std::env::current_exe()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            source_root().display(),
            tasks.len()
        );
        Vec::new()
    };
    for d in &dirs {
        let found = cerebra_world::discover(d);
        if found.is_empty() {
            anyhow::bail!(
                "{}: no task folders (task.json) or case folders (goal.json + *.bddl) found",
                d.display()
            );
        }
        for f in found {
            match cerebra_world::load_any(&f) {
                Ok(t) => tasks.push(t),
                Err(e) => {
                    let id = f
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    let ty = f
                        .parent()
                        .and_then(|p| p.file_name())
                        .and_then(|n| TaskType::parse(&n.to_string_lossy()))
                        .unwrap_or(TaskType::Ideal);
                    eprintln!("warning: {e} (its episodes are recorded as failed)");
                    errors.insert(cerebra_world::task_key(ty, &id), (ty, e.to_string()));
                }
            }
        }
    }
    tasks.retain(|t| keep(t.spec.task_type));
    errors.retain(|_, (t, _)| keep(*t));
    Ok((tasks, errors))
}

/// Runs `cerebra eval`.
pub fn run(global: &Global, a: Args) -> anyhow::Result<Status> {
    let physical = a.backend == BackendArg::Physical;
    let observation = if a.blind {
        ObservationMode::Blind
    } else {
        match a.observation {
            Some(ObservationArg::Images) => ObservationMode::Images,
            Some(ObservationArg::ImagesSymbolic) => ObservationMode::ImagesSymbolic,
            Some(ObservationArg::Symbolic) => ObservationMode::Symbolic,
            Some(ObservationArg::Blind) => ObservationMode::Blind,
            // The paper's setting on physics is images; the built-in symbolic planner reads
            // only the symbolic view, so it gets the facts beside the frames.
            None if physical
                && matches!(a.planner, PlannerArg::Symbolic | PlannerArg::SymbolicNomem) =>
            {
                ObservationMode::ImagesSymbolic
            }
            None if physical => ObservationMode::Images,
            None => ObservationMode::Symbolic,
        }
    };
    if (a.video || a.rollouts.is_some()) && !physical {
        anyhow::bail!("--rollouts and --video record physical episodes; add --backend physical");
    }
    if observation.images() && !physical {
        anyhow::bail!(
            "--observation {}: the symbolic backend renders no camera images; use --observation \
             symbolic or blind",
            observation.label()
        );
    }
    let learned = a.system1.learned()?;
    if learned.is_some() && !physical {
        anyhow::bail!(
            "--policy {}: a learned System 1 acts in physics; add --backend physical",
            a.system1.policy.label()
        );
    }
    if learned.is_some() && a.system1.policy_url.is_empty() {
        anyhow::bail!(
            "--policy {} needs --policy-url (e.g. ws://127.0.0.1:8000 for openpi, \
             http://127.0.0.1:8777 for OpenVLA REST)",
            a.system1.policy.label()
        );
    }
    let mut a = a;
    if learned.is_some() {
        // One fast probe per server before anything runs: a server that cannot be reached is
        // left out, and with none left nothing could be evaluated.
        let mut dead = Vec::new();
        a.system1
            .policy_url
            .retain(|url| match probe(a.system1.policy, url) {
                Ok(said) => {
                    eprintln!("policy server {url}: {said}");
                    true
                }
                Err(e) => {
                    eprintln!("warning: policy server {url}: {e}; left out of this run");
                    dead.push(format!("{url}: {e}"));
                    false
                }
            });
        if a.system1.policy_url.is_empty() {
            anyhow::bail!(
                "no policy server could be reached ({}); nothing was evaluated",
                dead.join("; ")
            );
        }
    }
    if a.planner == PlannerArg::Llm
        && let Err(e) = probe_llm(&a.llm_base_url)
    {
        match &a.llm_cache {
            // A response cache can answer a rerun on its own.
            Some(c) => eprintln!(
                "warning: the model server {} cannot be reached ({e}); only answers cached in {} \
                 can be used",
                a.llm_base_url,
                c.display()
            ),
            None => anyhow::bail!(
                "the model server {} cannot be reached ({e}); nothing was evaluated",
                a.llm_base_url
            ),
        }
    }
    let (tasks, errors) = load_tasks(&a.tasks, &a.types)?;
    if tasks.is_empty() && errors.is_empty() {
        anyhow::bail!("no tasks to evaluate");
    }
    let with_demo = tasks
        .iter()
        .filter(|t| matches!(t.anchor_source(), AnchorSource::Demo { .. }))
        .count();
    if with_demo > 0 && !physical {
        eprintln!(
            "note: {with_demo} of {} task(s) carry demo.hdf5 anchor states; the symbolic backend \
             uses its own anchors, replayed from the canonical plan",
            tasks.len()
        );
    }
    let planner = match a.planner {
        PlannerArg::Gt => PlannerChoice::Gt,
        PlannerArg::Symbolic => PlannerChoice::Symbolic { memory: true },
        PlannerArg::SymbolicNomem => PlannerChoice::Symbolic { memory: false },
        PlannerArg::Truncated => PlannerChoice::Truncated,
        PlannerArg::Random => PlannerChoice::Random,
        PlannerArg::Llm => PlannerChoice::Llm(LlmConfig {
            base_url: a.llm_base_url.clone(),
            model: a.llm_model.clone(),
            api_key: Secret(a.llm_api_key.clone().filter(|k| !k.is_empty())),
            vision: observation.images(),
            timeout_ms: a.llm_timeout_ms,
            retries: a.llm_retries,
            backoff_ms: a.llm_backoff_ms,
            cache_dir: a.llm_cache.clone(),
            json_mode: !a.no_json_mode,
            ..LlmConfig::default()
        }),
    };
    let mut refs: Vec<TaskRef> = tasks.iter().map(TaskRef::of).collect();
    for (id, (ty, e)) in &errors {
        refs.push(TaskRef {
            id: id.clone(),
            task_type: *ty,
            digest: format!("unloadable: {e}"),
        });
    }
    let cfg = RunConfig {
        backend: if physical { "physical" } else { "symbolic" }.into(),
        policy: physical.then(|| a.system1.policy.label().to_string()),
        policy_config: learned.clone(),
        planner,
        episode: EpisodeConfig {
            protocol: match a.protocol {
                ProtocolArg::Hpe => Protocol::Hpe,
                ProtocolArg::Planner => Protocol::Planner,
                ProtocolArg::GtPlan => Protocol::GtPlan,
                ProtocolArg::VlaOnly => Protocol::VlaOnly,
            },
            observation,
            table_rule: match a.table_rule {
                TableRuleArg::Released => TableRule::Released,
                TableRuleArg::Everywhere => TableRule::Everywhere,
            },
            switching: match a.switching {
                SwitchingArg::Anchor => Switching::Anchor,
                SwitchingArg::Free => Switching::Free,
            },
            segment_ticks: a
                .segment_ticks
                .unwrap_or(if physical { 150 } else { 6 })
                .max(1),
            executor_failure: a.executor_failure.clamp(0.0, 1.0),
            ..EpisodeConfig::default()
        },
        trials: a.trials,
        seed: a.seed,
        tasks: refs,
        version: env!("CARGO_PKG_VERSION").into(),
    };
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s).map_err(anyhow::Error::msg)?),
        None => Shard::from_env(),
    };
    let all_jobs = cfg.jobs();
    let jobs = match shard {
        Some(s) => s.select(all_jobs.clone()),
        None => all_jobs.clone(),
    };
    let hash = cfg.hash();
    let journal_path = if a.no_journal {
        None
    } else {
        Some(a.journal.clone().unwrap_or_else(|| {
            let suffix = shard
                .map(|s| format!(".shard-{}-of-{}", s.index, s.count))
                .unwrap_or_default();
            PathBuf::from("cerebra-runs").join(format!("{}{suffix}.jsonl", &hash[..16]))
        }))
    };
    let (journal, done) = match &journal_path {
        Some(p) => {
            let (j, d) = Journal::open(
                p,
                &hash,
                &cfg.to_json(),
                shard.map(|s| format!("{}/{}", s.index, s.count)),
            )?;
            (Some(j), d)
        }
        None => (None, BTreeMap::new()),
    };
    if let Some(p) = &journal_path {
        eprintln!(
            "journal: {} ({} of {} episodes already recorded)",
            p.display(),
            jobs.iter().filter(|k| done.contains_key(*k)).count(),
            jobs.len()
        );
    }
    let servers = a.system1.policy_url.len();
    let threads = if a.threads == 0 && learned.is_some() {
        // One openpi server answers one query at a time: one worker per server.
        servers
    } else if a.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        a.threads
    };
    if learned.is_some() && threads > servers {
        eprintln!(
            "note: {threads} workers share {servers} policy server(s); a server answers one query \
             at a time, so workers will wait on each other"
        );
    }
    let physical_run = if physical {
        let home = cerebra_assets::Install::discover()?.root().to_path_buf();
        let t0 = std::time::Instant::now();
        let anchors = cerebra_bench::run::prepare_anchors(&tasks, &home, threads);
        for t in &tasks {
            if let Some(an) = anchors.get(&t.spec.key()) {
                eprintln!(
                    "anchors: {}: {} of {} steps from {}{}",
                    t.spec.key(),
                    an.states.len(),
                    t.spec.steps.len(),
                    an.source,
                    an.stopped
                        .as_ref()
                        .map(|w| format!(" ({w})"))
                        .unwrap_or_default()
                );
            }
        }
        eprintln!("anchors ready in {:.1} s", t0.elapsed().as_secs_f64());
        Some(PhysicalRun {
            home,
            anchors,
            rollouts: a
                .rollouts
                .clone()
                .or_else(|| a.results.report.as_ref().map(|r| r.join("rollouts"))),
            video: a.video,
            servers: a.system1.policy_url.clone(),
            connection: cerebra_policies::Connection {
                timeout: std::time::Duration::from_millis(a.system1.policy_timeout_ms.max(1)),
                retries: a.system1.policy_retries,
                backoff_ms: a.system1.policy_backoff_ms,
                ..cerebra_policies::Connection::default()
            },
            api_key: Secret(a.system1.policy_api_key.clone().filter(|k| !k.is_empty())),
        })
    } else {
        None
    };
    if a.video && physical_run.as_ref().is_some_and(|p| p.rollouts.is_none()) {
        anyhow::bail!("--video needs --rollouts DIR or --report DIR");
    }
    let bar = Bar::new(global.no_progress || a.results.output_format == OutputFormat::Json);
    let t0 = std::time::Instant::now();
    let opts = ExecOptions {
        physical: physical_run,
        threads,
        load_errors: errors
            .iter()
            .map(|(k, (_, e))| (k.clone(), e.clone()))
            .collect(),
        ..ExecOptions::default()
    };
    let records = execute(&tasks, &cfg, &jobs, &done, journal.as_ref(), &bar, &opts)?;
    eprintln!(
        "episodes: {} in {:.1} s on {threads} worker(s)",
        records.len(),
        t0.elapsed().as_secs_f64()
    );
    let results = Results::new(cfg.to_json(), &records, all_jobs.len() - records.len());
    if results.interrupted > 0 {
        eprintln!(
            "warning: {} episode(s) interrupted by the policy server (left out of the rates; \
             rerun the same command to complete them):",
            results.interrupted
        );
        for r in records
            .iter()
            .filter(|r| r.culprit == Some(cerebra_bench::episode::Culprit::Infrastructure))
            .take(10)
        {
            eprintln!(
                "  {} trial {}: {}",
                r.key.task,
                r.key.trial,
                r.reason.as_deref().unwrap_or("")
            );
        }
    }
    if let Some(l) = &results.policy_latency {
        eprintln!(
            "System 1 queries: {} · latency mean {:.2} ms, p50 {:.2} ms, p95 {:.2} ms",
            l.queries, l.mean_ms, l.p50_ms, l.p95_ms
        );
    }
    a.results.emit(&results, &cfg.planner.label())?;
    if !records.is_empty() && results.interrupted == records.len() {
        anyhow::bail!(
            "no episode could be evaluated: all {} were interrupted by the policy or model server",
            records.len()
        );
    }
    Ok(Status::Success)
}

/// Prints results in the chosen format.
pub fn print_results(
    r: &Results,
    format: OutputFormat,
    table: TableArg,
    label: &str,
) -> anyhow::Result<()> {
    match format {
        OutputFormat::Json => print_json(r),
        OutputFormat::Text => {
            let body = match table {
                TableArg::Markdown => r.markdown(),
                TableArg::Latex => r.latex(),
                TableArg::Csv => r.csv(),
            };
            let head = if table == TableArg::Markdown {
                format!(
                    "planner {label}: {} episodes, SR {:.2} (pooled {:.2}), success {:.2}; {} requests, {} prompt + {} completion tokens\n\n",
                    r.overall.episodes,
                    r.overall.SR,
                    r.overall.SR_pooled,
                    r.overall.success,
                    r.usage.requests,
                    r.usage.prompt_tokens,
                    r.usage.completion_tokens
                )
            } else {
                String::new()
            };
            print_stdout(&format!("{head}{body}"))
        }
    }
}
