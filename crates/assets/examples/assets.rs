//! Prints the catalog the way `cerebra assets` does.
//!
//! ```text
//! cargo run -p cerebra-assets --example assets                   # list
//! cargo run -p cerebra-assets --example assets -- wooden_cabinet # show one
//! cargo run -p cerebra-assets --example assets -- --json basket  # JSON
//! ```

use std::process::ExitCode;

use cerebra_assets::{Catalog, Install};

fn main() -> ExitCode {
    match run() {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(err) => {
            eprintln!("error: {err}");
            if let Some(hint) = err.hint() {
                eprintln!("hint: {hint}");
            }
            ExitCode::from(2)
        }
    }
}

fn run() -> cerebra_assets::Result<String> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.first().is_some_and(|a| a == "--json");
    if json {
        args.remove(0);
    }
    let install = Install::discover()?;
    install.require()?;
    let catalog = Catalog::load(&install)?;
    let to_json = |v: &dyn erased::Json| v.pretty() + "\n";
    Ok(match args.first() {
        None if json => to_json(&cerebra_assets::list_report(&catalog)),
        None => cerebra_assets::render_list_text(&catalog),
        Some(name) => {
            let entry = catalog.lookup(name)?;
            if json {
                to_json(&cerebra_assets::show_report(&catalog, entry))
            } else {
                cerebra_assets::render_show_text(&catalog, entry)
            }
        }
    })
}

mod erased {
    /// Pretty JSON for either report.
    pub trait Json {
        fn pretty(&self) -> String;
    }

    impl<T: serde::Serialize> Json for T {
        fn pretty(&self) -> String {
            serde_json::to_string_pretty(self).unwrap_or_default()
        }
    }
}
