//! Rendering the catalog for `cerebra assets list` and `cerebra assets show`: plain text for humans and
//! versioned JSON reports for computers. The CLI only prints what these return.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Serialize;

use crate::catalog::{Catalog, CatalogEntry, role_str};
use crate::classes::{Articulation, Rotation};

/// Schema identifier of [`ListReport`].
pub const LIST_SCHEMA: &str = "cerebra.assets.list/1";
/// Schema identifier of [`ShowReport`].
pub const SHOW_SCHEMA: &str = "cerebra.assets.show/1";

/// The JSON report of `cerebra assets list --output-format json`.
///
/// ```json
/// { "schema": "cerebra.assets.list/1",
///   "assets_dir": "/home/u/.cache/cerebra/libero/assets",
///   "count": 55, "unavailable": 3,
///   "entries": [ { "name": "alphabet_soup", "kind": "hope", "role": "model", … }, … ] }
/// ```
///
/// Each entry is a [`CatalogEntry`] serialized field by field: `name`, `aliases`, `class_name`,
/// `kind` (`hope|scanned|turbosquid|articulated|workspace`), `role` (`model|workspace`), `section`
/// (`objects|fixtures|both`), `file` (relative to `assets_dir`, or null), `unavailable` (reason or null),
/// `model_name`, `rotation` (`{"mode":"single","axis":"x","range":[lo,hi]}` or
/// `{"mode":"composed","steps":[{"axis":…,"range":…},…]}`, radians), `placement`
/// (`bottom_offset`, `top_offset` as xyz metres, `horizontal_radius`), `sites` (`name`, `type`, `size`,
/// `pos`, `quat_wxyz`, `body`, `joints`), `joints` (`name`, `type`, `range`, `axis`, `damping`, `body`),
/// `articulation` (`{"model":"open_close","open":{"cmp":"lt","value":-0.14},"close":…,"open_init":[…],
/// "close_init":[…]}`, `{"model":"on_off","on":…,"off":…,"on_init":…,"off_init":…}`,
/// `{"model":"unimplemented"}` or null), `affordances` (list of
/// `graspable|container|openable|switchable|pourable|surface`), `robocerebra_movable`, `problem_classes`.
/// Fields may be added in later versions of the schema.
#[derive(Debug, Clone, Serialize)]
pub struct ListReport<'a> {
    /// [`LIST_SCHEMA`].
    pub schema: &'static str,
    /// The LIBERO asset tree the files are relative to.
    pub assets_dir: PathBuf,
    /// Number of entries.
    pub count: usize,
    /// Number of entries without assets.
    pub unavailable: usize,
    /// The entries, in catalog order.
    pub entries: &'a [CatalogEntry],
}

/// The JSON report of `cerebra assets show NAME --output-format json`: `schema` ([`SHOW_SCHEMA`]),
/// `path` (the absolute file path, or null) and `entry` (one entry, as in [`ListReport`]).
#[derive(Debug, Clone, Serialize)]
pub struct ShowReport<'a> {
    /// [`SHOW_SCHEMA`].
    pub schema: &'static str,
    /// The absolute path of the entry's file, when it has one.
    pub path: Option<PathBuf>,
    /// The entry.
    pub entry: &'a CatalogEntry,
}

/// The report behind `cerebra assets list --output-format json`; serialize it with `serde_json`.
pub fn list_report(catalog: &Catalog) -> ListReport<'_> {
    ListReport {
        schema: LIST_SCHEMA,
        assets_dir: catalog.assets_dir().to_owned(),
        count: catalog.len(),
        unavailable: catalog
            .entries()
            .iter()
            .filter(|e| !e.is_available())
            .count(),
        entries: catalog.entries(),
    }
}

/// The report behind `cerebra assets show NAME --output-format json`.
pub fn show_report<'a>(catalog: &Catalog, entry: &'a CatalogEntry) -> ShowReport<'a> {
    ShowReport {
        schema: SHOW_SCHEMA,
        path: catalog.file_path(entry),
        entry,
    }
}

/// `cerebra assets list` for humans: one row per entry (category, kind, section, number of sites and
/// joints, affordances, file or `(no assets)`), then a count line. Ends with a newline.
pub fn render_list_text(catalog: &Catalog) -> String {
    let header = [
        "CATEGORY",
        "KIND",
        "SECTION",
        "SITES",
        "JOINTS",
        "AFFORDANCES",
        "FILE",
    ];
    let rows: Vec<[String; 7]> = catalog
        .entries()
        .iter()
        .map(|e| {
            [
                e.name.clone(),
                e.kind.as_str().to_owned(),
                e.section.as_str().to_owned(),
                e.sites.len().to_string(),
                e.joints.len().to_string(),
                join_or_dash(e.affordances.iter().map(|a| a.as_str())),
                e.file.clone().unwrap_or_else(|| "(no assets)".to_owned()),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let mut line = |cells: &[&str]| {
        let mut l = String::new();
        for (i, cell) in cells.iter().enumerate() {
            if i + 1 == cells.len() {
                l.push_str(cell);
            } else {
                let _ = write!(l, "{cell:<w$}  ", w = widths[i]);
            }
        }
        out.push_str(l.trim_end());
        out.push('\n');
    };
    line(&header);
    for row in &rows {
        let cells: Vec<&str> = row.iter().map(String::as_str).collect();
        line(&cells);
    }
    let missing = catalog
        .entries()
        .iter()
        .filter(|e| !e.is_available())
        .count();
    let _ = writeln!(
        out,
        "{} categories ({} without assets)",
        catalog.len(),
        missing
    );
    out
}

/// `cerebra assets show NAME` for humans: a block with everything the entry holds (file and absolute
/// path, class, rotation, placement, each site with size, position and moving joints, each joint with its
/// range, and the articulation thresholds). Ends with a newline.
pub fn render_show_text(catalog: &Catalog, entry: &CatalogEntry) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{} ({})", entry.name, entry.class_name);
    let field = |o: &mut String, k: &str, v: &str| {
        let _ = writeln!(o, "  {:<13}{v}", format!("{k}:"));
    };
    field(&mut o, "kind", entry.kind.as_str());
    field(
        &mut o,
        "role",
        &format!(
            "{}, usually under :{}",
            role_str(entry.role),
            entry.section.as_str()
        ),
    );
    if !entry.aliases.is_empty() {
        field(&mut o, "aliases", &entry.aliases.join(", "));
    }
    match (&entry.file, &entry.unavailable) {
        (Some(file), _) => {
            field(&mut o, "file", file);
            if let Some(path) = catalog.file_path(entry) {
                field(&mut o, "path", &path.display().to_string());
            }
        }
        (None, why) => field(
            &mut o,
            "file",
            &format!("none ({})", why.as_deref().unwrap_or("no assets")),
        ),
    }
    if let Some(model) = &entry.model_name {
        field(&mut o, "model", model);
    }
    if !entry.problem_classes.is_empty() {
        field(&mut o, "problems", &entry.problem_classes.join(", "));
    }
    field(
        &mut o,
        "affordances",
        &join_or_dash(entry.affordances.iter().map(|a| a.as_str())),
    );
    if let Some(rot) = &entry.rotation {
        field(
            &mut o,
            "rotation",
            &format!("{} (movable placement)", rotation_text(rot)),
        );
    }
    if let Some(p) = &entry.placement {
        let text = format!(
            "bottom_offset z {}, top_offset z {}, horizontal_radius {}",
            p.bottom_offset[2], p.top_offset[2], p.horizontal_radius
        );
        field(&mut o, "placement", &text);
    }
    field(
        &mut o,
        "robocerebra",
        if entry.robocerebra_movable {
            "in MOVABLE_OBJECT_LIST"
        } else {
            "not in MOVABLE_OBJECT_LIST"
        },
    );
    if !entry.sites.is_empty() {
        let _ = writeln!(o, "  sites ({}):", entry.sites.len());
        let w = entry.sites.iter().map(|s| s.name.len()).max().unwrap_or(0);
        for s in &entry.sites {
            let mut line = format!(
                "    {:<w$}  {:<9} size {}  pos {}  body {}",
                s.name,
                s.site_type.as_str(),
                nums(&s.size),
                nums(&s.pos),
                if s.body.is_empty() { "-" } else { &s.body }
            );
            if !s.joints.is_empty() {
                let _ = write!(line, "  joints {}", s.joints.join(", "));
            }
            o.push_str(&line);
            o.push('\n');
        }
    }
    if !entry.joints.is_empty() {
        let _ = writeln!(o, "  joints ({}):", entry.joints.len());
        let w = entry.joints.iter().map(|j| j.name.len()).max().unwrap_or(0);
        for j in &entry.joints {
            let range = j.range.map_or_else(
                || "unlimited".to_owned(),
                |r| format!("[{}, {}]", r[0], r[1]),
            );
            let _ = writeln!(
                o,
                "    {:<w$}  {:<6} range {range}  axis {}  body {}",
                j.name,
                j.joint_type.as_str(),
                nums(&j.axis),
                j.body
            );
        }
    }
    match &entry.articulation {
        Some(Articulation::OpenClose {
            open,
            close,
            open_init,
            close_init,
        }) => {
            let _ = writeln!(
                o,
                "  articulation: open/close (open if any joint, closed if all)"
            );
            let _ = writeln!(
                o,
                "    open:   {open}  init [{}, {}]",
                open_init[0], open_init[1]
            );
            let _ = writeln!(
                o,
                "    close:  {close}  init [{}, {}]",
                close_init[0], close_init[1]
            );
        }
        Some(Articulation::OnOff {
            on,
            off,
            on_init,
            off_init,
        }) => {
            let _ = writeln!(o, "  articulation: on/off (on if any joint, off if all)");
            let _ = writeln!(o, "    on:     {on}  init [{}, {}]", on_init[0], on_init[1]);
            let _ = writeln!(
                o,
                "    off:    {off}  init [{}, {}]",
                off_init[0], off_init[1]
            );
        }
        Some(Articulation::Unimplemented) => {
            let _ = writeln!(
                o,
                "  articulation: none implemented in LIBERO (its predicates raise)"
            );
        }
        None => {}
    }
    o
}

fn rotation_text(rot: &Rotation) -> String {
    let steps: Vec<String> = rot
        .steps()
        .iter()
        .map(|s| {
            format!(
                "{} [{:.4}, {:.4}] rad",
                s.axis.as_str(),
                s.range[0],
                s.range[1]
            )
        })
        .collect();
    steps.join(" then ")
}

fn nums(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    parts.join(" ")
}

fn join_or_dash<'a>(items: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<&str> = items.collect();
    if v.is_empty() {
        "-".to_owned()
    } else {
        v.join(",")
    }
}
