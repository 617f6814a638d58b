//! `cerebra gen`: generate verified tasks (the embedded generator or the LLM cascade).

use std::path::PathBuf;

use cerebra_taskgen::pipeline::{
    self, Embedded, GenConfig, GenProgress, Source, Verdict, VerifyLevel,
};
use cerebra_world::TaskType;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::output::{Global, Status, print_stdout};

/// How far candidates are verified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VerifyArg {
    /// Compile rules and the symbolic loop.
    Symbolic,
    /// Also the GT plan under the scripted System 1 in physics.
    Physical,
}

/// Arguments of `cerebra gen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run seed: same seed, same tasks.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Tasks to write, spread evenly over the task types.
    #[arg(long, default_value_t = 6)]
    pub count: usize,
    /// Output folder (`<out>/<TaskType>/<id>/`, `rejections.jsonl`, `gen-progress.jsonl`, `gen.json`).
    #[arg(long)]
    pub out: PathBuf,
    /// Only these task types (e.g. Ideal, Memory_Exploration, rd).
    #[arg(long = "type", num_args = 1..)]
    pub types: Vec<String>,
    /// Only this scene (coffee, coffee_cabinet, coffee_rack, kitchen, study, kitchen_microwave,
    /// living_room).
    #[arg(long)]
    pub scene: Option<String>,
    /// Verification.
    #[arg(long, value_enum, default_value = "symbolic")]
    pub verify: VerifyArg,
    /// Parallel physical verification workers.
    #[arg(long, default_value_t = 1)]
    pub workers: usize,
    /// Control steps each step may take in physics: the released paper-mode segment (150) by
    /// default, so that every verified task fits the evaluation's default budget.
    #[arg(long, default_value_t = 150)]
    pub step_budget: usize,
    /// The embedded generator's target mean step count (a task long enough ends rather than take
    /// up a new kind of action, and a scene can run out of activities: the mean comes out lower).
    #[arg(long, default_value_t = cerebra_taskgen::embedded::LEN_MEAN)]
    pub mean_steps: f64,
    /// Leave these action types out of the embedded generator's activities.
    #[arg(long = "skip-actions", num_args = 1..)]
    pub skip_actions: Vec<String>,
    /// Candidates tried per type before giving up.
    #[arg(long, default_value_t = 400)]
    pub max_candidates: u64,
    /// Generate through this OpenAI-compatible server (the five-stage cascade) instead of the
    /// embedded generator.
    #[arg(long = "llm-url", env = "OPENAI_BASE_URL")]
    pub llm_url: Option<String>,
    /// LLM: model name.
    #[arg(long, env = "OPENAI_MODEL", default_value = "gpt-4o")]
    pub model: String,
    /// LLM: API key (prefer the environment variable; it is never printed or stored).
    #[arg(long, env = "OPENAI_API_KEY", hide_env_values = true)]
    pub api_key: Option<String>,
    /// Afterwards, rewrite the suite manifest (`<parent of --out>/manifest.json`) from every split
    /// folder there; with `--count 0` only the manifest is written.
    #[arg(long)]
    pub manifest: bool,
    /// The suite version recorded in the manifest.
    #[arg(long, default_value = "1.0")]
    pub suite_version: String,
    /// LLM: per-request timeout in milliseconds.
    #[arg(long, default_value_t = 60_000)]
    pub llm_timeout_ms: u64,
}

struct Bar(ProgressBar, std::sync::Mutex<(usize, usize)>);

impl GenProgress for Bar {
    fn start(&self, total: usize, done: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
    fn verdict(&self, v: &Verdict, written: bool) {
        if let Ok(mut c) = self.1.lock() {
            c.1 += 1;
            if v.accepted {
                c.0 += 1;
            }
            self.0.set_message(format!(
                "{} accepted of {} judged; last {} {}",
                c.0,
                c.1,
                v.candidate,
                v.stage.map_or("accepted", |s| s.name())
            ));
        }
        if written {
            self.0.inc(1);
        }
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// Runs `cerebra gen`.
pub fn run(global: &Global, a: Args) -> anyhow::Result<Status> {
    let types: Vec<TaskType> = a
        .types
        .iter()
        .map(|t| TaskType::parse(t).ok_or_else(|| anyhow::anyhow!("unknown task type '{t}'")))
        .collect::<Result<_, _>>()?;
    let scene = match &a.scene {
        None => None,
        Some(k) => Some(cerebra_taskgen::scenes::scene(k).ok_or_else(|| {
            let keys: Vec<&str> = cerebra_taskgen::scenes::SCENES
                .iter()
                .map(|s| s.key)
                .collect();
            anyhow::anyhow!("unknown scene '{k}' (known: {})", keys.join(", "))
        })?),
    };
    let verify = match a.verify {
        VerifyArg::Symbolic => VerifyLevel::Symbolic,
        VerifyArg::Physical => VerifyLevel::Physical,
    };
    let home = if verify == VerifyLevel::Physical {
        let i = cerebra_assets::Install::discover()?;
        i.require()?;
        Some(i.root().to_path_buf())
    } else {
        None
    };
    let catalog = super::assets::load_catalog().ok();
    if catalog.is_none() {
        eprintln!("note: no asset catalog installed; BDDL categories and sites are not checked");
    }
    let cfg = GenConfig {
        seed: a.seed,
        count: a.count,
        out: a.out.clone(),
        types,
        verify,
        workers: a.workers.max(1),
        step_budget: a.step_budget,
        max_candidates: a.max_candidates,
        home,
    };
    let skip = a
        .skip_actions
        .iter()
        .map(|n| {
            cerebra_world::ActionType::from_name(n)
                .ok_or_else(|| anyhow::anyhow!("unknown action type '{n}'"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let embedded = Embedded {
        seed: a.seed,
        scene,
        skip,
        mean_steps: a.mean_steps,
    };
    let llm;
    let source: &dyn Source = match &a.llm_url {
        None => &embedded,
        Some(url) => {
            llm = cerebra_taskgen::llm::Cascade::new(cerebra_taskgen::llm::CascadeConfig {
                base_url: url.clone(),
                model: a.model.clone(),
                api_key: a.api_key.clone(),
                timeout_ms: a.llm_timeout_ms,
                seed: a.seed,
                scene,
            })
            .map_err(anyhow::Error::msg)?;
            &llm
        }
    };
    let target = if global.no_progress || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(0), target);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:32} {pos}/{len} tasks  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let bar = Bar(bar, std::sync::Mutex::new((0, 0)));
    let root = a
        .out
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    if a.count == 0 {
        if a.manifest {
            let m =
                pipeline::write_manifest(&root, &a.suite_version).map_err(anyhow::Error::msg)?;
            print_stdout(&format!(
                "wrote {} ({} split(s))\n",
                root.join("manifest.json").display(),
                m["splits"].as_object().map_or(0, |s| s.len())
            ))?;
        }
        return Ok(Status::Success);
    }
    let vocab = catalog
        .as_ref()
        .map(|c| c as &(dyn cerebra_bddl::Vocabulary + Sync));
    let s = pipeline::run(source, &cfg, vocab, &bar).map_err(anyhow::Error::msg)?;
    let mut text = format!(
        "wrote {} task(s) into {} ({} candidate(s) judged, {} read back from gen-progress.jsonl)\n",
        s.written,
        a.out.display(),
        s.judged,
        s.resumed
    );
    for (t, (acc, n)) in &s.acceptance {
        text.push_str(&format!("  {t}: {acc} accepted of {n}\n"));
    }
    for (st, n) in &s.rejections {
        text.push_str(&format!("  rejected at {st}: {n}\n"));
    }
    for m in &s.short {
        text.push_str(&format!("  short: {m}\n"));
    }
    for m in &s.removed {
        text.push_str(&format!(
            "  removed (an earlier run's, not among this run's tasks): {m}\n"
        ));
    }
    text.push('\n');
    text.push_str(&s.stats.markdown());
    if a.manifest {
        pipeline::write_manifest(&root, &a.suite_version).map_err(anyhow::Error::msg)?;
        text.push_str(&format!(
            "\nwrote {}\n",
            root.join("manifest.json").display()
        ));
    }
    print_stdout(&text)?;
    Ok(if s.short.is_empty() {
        Status::Success
    } else {
        Status::Failure
    })
}
