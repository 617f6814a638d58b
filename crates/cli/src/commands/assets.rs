//! `cerebra assets list|show`.

use anyhow::Context;
use cerebra_assets::{Catalog, Install};

use crate::output::{Global, OutputFormat, Status, print_json, print_stdout};

/// Asset catalog subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Cmd {
    /// List every category in the catalog.
    List {
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
    /// Show one category in detail: file, kind, sites, joints with thresholds, affordances.
    Show {
        /// Category name, e.g. `wooden_cabinet`.
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        output_format: OutputFormat,
    },
}

/// Loads the catalog from the installed LIBERO assets.
pub fn load_catalog() -> anyhow::Result<Catalog> {
    let install = Install::discover()?;
    install.require()?;
    Catalog::load(&install).context("could not load the asset catalog")
}

/// Runs an assets subcommand.
pub fn run(_global: &Global, cmd: Cmd) -> anyhow::Result<Status> {
    let catalog = load_catalog()?;
    match cmd {
        Cmd::List { output_format } => match output_format {
            OutputFormat::Json => print_json(&cerebra_assets::list_report(&catalog))?,
            OutputFormat::Text => print_stdout(&cerebra_assets::render_list_text(&catalog))?,
        },
        Cmd::Show {
            name,
            output_format,
        } => {
            let entry = catalog.lookup(&name.to_lowercase())?;
            match output_format {
                OutputFormat::Json => print_json(&cerebra_assets::show_report(&catalog, entry))?,
                OutputFormat::Text => {
                    print_stdout(&cerebra_assets::render_show_text(&catalog, entry))?
                }
            }
        }
    }
    Ok(Status::Success)
}
