//! The LIBERO asset catalog, and where the installed files live.
//!
//! # Overview
//!
//! - [`Install`] locates the per-user cache that `setup/setup.sh` fills (`$CEREBRA_HOME`, else
//!   `$XDG_CACHE_HOME/cerebra`, else `~/.cache/cerebra`), names every path in it (LIBERO assets, BDDL and
//!   init files, robosuite's Panda models and controller configs, MuJoCo's library), reads
//!   `manifest.json` ([`Manifest`]) and [`Install::check`]s what is missing.
//! - [`Catalog`] holds one [`CatalogEntry`] per category: every object and fixture class LIBERO registers
//!   (HOPE groceries, Google-scanned bowls and plates, Turbosquid models, articulated fixtures) and the
//!   six workspaces. Class knowledge (family, file rule, sampler rotation, articulation thresholds,
//!   affordances, openable parts) is one hand-written table; sites, joints, joint ranges and placement
//!   offsets are read from the installed MJCF files when the catalog loads. [`ClassInfo`] reads the
//!   table alone, with no installation (the symbolic world uses it).
//! - `Catalog` implements [`cerebra_bddl::Vocabulary`], so the BDDL validator can check categories and
//!   region names against the real assets.
//! - [`render_list_text`], [`render_show_text`], [`list_report`] and [`show_report`] render the catalog for
//!   `cerebra assets list|show` (text, or versioned JSON).
//! - [`robocerebra`] holds RoboCerebra's hard-coded category lists.
//!
//! This crate reads files only; it does not build scenes (that is `scene`) or link MuJoCo (`sim`).
//!
//! ```no_run
//! use cerebra_assets::{Affordance, Catalog, Install};
//!
//! let install = Install::discover()?;
//! install.require()?; // Error::Incomplete, with a hint to run setup/setup.sh
//! let catalog = Catalog::load(&install)?;
//! let stove = catalog.lookup("flat_stove")?;
//! assert!(stove.affords(Affordance::Switchable));
//! assert_eq!(stove.joint("button").and_then(|j| j.range), Some([-0.005, 2.1]));
//! # Ok::<(), cerebra_assets::Error>(())
//! ```

pub mod catalog;
mod classes;
mod error;
mod install;
pub mod mjcf;
mod render;
pub mod robocerebra;

pub use catalog::{Catalog, CatalogEntry};
pub use classes::{
    Affordance, Articulation, AssetKind, Axis, AxisRotation, ClassInfo, Cmp, JointTest,
    OpenablePart, Rotation, Section, category_of_class,
};
pub use error::{Error, Result, SETUP_HINT};
pub use install::{
    CheckItem, CheckReport, Install, MUJOCO_VERSION, Manifest, ManifestPackage, resolve_root,
};
pub use mjcf::{Joint, JointType, Placement, Site, SiteType};
pub use render::{
    LIST_SCHEMA, ListReport, SHOW_SCHEMA, ShowReport, list_report, render_list_text,
    render_show_text, show_report,
};
