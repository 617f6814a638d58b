//! The `cerebra` command: argument parsing, printing and exit codes. No domain logic lives here.

mod commands;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Cerebra: the RoboCerebra benchmark for long-horizon manipulation, on MuJoCo with LIBERO's assets.
#[derive(Debug, Parser)]
#[command(name = "cerebra", version, about, propagate_version = true)]
struct Cli {
    /// Hide progress bars (also when stderr is not a terminal or with JSON output).
    #[arg(long, global = true, env = "CEREBRA_NO_PROGRESS", value_parser = clap::builder::BoolishValueParser::new())]
    no_progress: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Report what is installed where, versions, and whether an offscreen frame renders.
    Doctor(commands::doctor::Args),
    /// Check and format LIBERO BDDL task files.
    #[command(subcommand)]
    Bddl(commands::bddl::Cmd),
    /// Browse the LIBERO asset catalog.
    #[command(subcommand)]
    Assets(commands::assets::Cmd),
    /// Build a LIBERO task's MuJoCo scene: probe a state, render a camera, export the MJCF.
    #[command(subcommand)]
    Scene(commands::scene::Cmd),
    /// Task specs and RoboCerebraBench case folders: check, import, export, the starter suite.
    #[command(subcommand)]
    Task(commands::task::Cmd),
    /// Generate verified long-horizon tasks (embedded generator or LLM cascade) into task folders.
    Gen(Box<commands::r#gen::Args>),
    /// Evaluate a System 2 planner (parallel, resumable, shardable); prints results tables or JSON.
    Eval(Box<commands::eval::Args>),
    /// Merge shard journals of one evaluation into one result.
    Merge(commands::merge::Args),
    /// Throughput benchmarks.
    #[command(subcommand)]
    Bench(commands::bench::Cmd),
    /// Record GT-plan demonstrations with the scripted System 1 in physics (parallel, resumable).
    Collect(commands::dataset::CollectArgs),
    /// Render the camera observations of recorded demonstrations (sharded).
    Render(commands::dataset::RenderArgs),
    /// Demonstration sets: case folders, round-trip verification, the progress set.
    #[command(subcommand)]
    Dataset(commands::dataset::DatasetCmd),
    /// Suite statistics (the paper's Fig. 3) as tables and plots.
    Stats(commands::dataset::StatsArgs),
}

/// Debug output of the libraries (the scripted skills' stages and decisions) goes to stderr when
/// `CEREBRA_LOG` names what to show, in `tracing`'s filter syntax: `CEREBRA_LOG=cerebra_skills=debug`,
/// `=trace` for every control step.
fn init_log() {
    if let Ok(filter) = std::env::var("CEREBRA_LOG") {
        let filter = tracing_subscriber::EnvFilter::try_new(&filter).unwrap_or_else(|e| {
            eprintln!("warning: CEREBRA_LOG='{filter}': {e}; logging nothing");
            tracing_subscriber::EnvFilter::new("off")
        });
        tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .init();
    }
}

fn main() -> ExitCode {
    init_log();
    let cli = Cli::parse();
    let global = output::Global {
        no_progress: cli.no_progress,
    };
    let result = match cli.command {
        Command::Doctor(args) => commands::doctor::run(&global, args),
        Command::Bddl(cmd) => commands::bddl::run(&global, cmd),
        Command::Assets(cmd) => commands::assets::run(&global, cmd),
        Command::Scene(cmd) => commands::scene::run(&global, cmd),
        Command::Task(cmd) => commands::task::run(&global, cmd),
        Command::Gen(args) => commands::r#gen::run(&global, *args),
        Command::Eval(args) => commands::eval::run(&global, *args),
        Command::Merge(args) => commands::merge::run(&global, args),
        Command::Bench(cmd) => commands::bench::run(&global, cmd),
        Command::Collect(args) => commands::dataset::collect(&global, args),
        Command::Render(args) => commands::dataset::render(&global, args),
        Command::Dataset(cmd) => commands::dataset::dataset(&global, cmd),
        Command::Stats(args) => commands::dataset::stats_cmd(&global, args),
    };
    output::exit(result)
}
