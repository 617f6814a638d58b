//! The catalog: one [`CatalogEntry`] per category, class knowledge joined with facts read from the files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cerebra_bddl::{CategoryRole, Vocabulary};
use serde::Serialize;

use crate::classes::{
    Affordance, Articulation, AssetKind, CLASSES, ClassSpec, FileRule, Rotation, Section,
};
use crate::error::{Error, Result};
use crate::install::Install;
use crate::mjcf::{self, Joint, Placement, Site};
use crate::robocerebra::MOVABLE_OBJECT_LIST;

pub use crate::render::{
    ListReport, ShowReport, list_report, render_list_text, render_show_text, show_report,
};

/// Everything the project knows about one BDDL category.
///
/// Fields marked *(file)* are read from the MJCF file when the catalog is loaded; the rest comes from the
/// hand-written class table. This is also the JSON shape of an entry (see [`list_report`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CatalogEntry {
    /// The BDDL category, lower-case, e.g. `wooden_cabinet`.
    pub name: String,
    /// Other names that resolve to this entry (`main_table` for `table`).
    pub aliases: Vec<String>,
    /// LIBERO's Python class (the arena class for workspaces), e.g. `WoodenCabinet`, `TableArena`.
    pub class_name: String,
    /// Asset family.
    pub kind: AssetKind,
    /// [`CategoryRole::Workspace`] for workspaces, [`CategoryRole::Model`] otherwise; serialized as
    /// `"workspace"` / `"model"`.
    #[serde(serialize_with = "serialize_role")]
    pub role: CategoryRole,
    /// The BDDL section files usually put it in.
    pub section: Section,
    /// The MJCF file, relative to LIBERO's asset tree with `/` separators (for workspaces, the arena's scene
    /// XML under `scenes/`). `None` when no asset exists.
    pub file: Option<String>,
    /// Why there is no file, when there is none (e.g. `cherries`, `corn`, `mayo`).
    pub unavailable: Option<String>,
    /// *(file)* The `<mujoco model="…">` name.
    pub model_name: Option<String>,
    /// Sampler rotation of LIBERO's class for a movable instance; `None` for workspaces.
    pub rotation: Option<Rotation>,
    /// *(file)* Placement metadata (bottom/top offsets, horizontal radius); `None` for workspaces and
    /// unavailable entries.
    pub placement: Option<Placement>,
    /// *(file)* Region sites, without the placement sites; empty for workspaces.
    pub sites: Vec<Site>,
    /// *(file)* Articulation joints with their XML ranges; empty for rigid objects.
    pub joints: Vec<Joint>,
    /// LIBERO's open/close or on/off thresholds for this class, when it has joints.
    pub articulation: Option<Articulation>,
    /// What it affords.
    pub affordances: Vec<Affordance>,
    /// Whether RoboCerebra's `MOVABLE_OBJECT_LIST` names it (random disturbances may move it).
    pub robocerebra_movable: bool,
    /// For workspaces, the lower-cased LIBERO problem classes built on it.
    pub problem_classes: Vec<String>,
}

fn serialize_role<S: serde::Serializer>(
    role: &CategoryRole,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(role_str(*role))
}

pub(crate) fn role_str(role: CategoryRole) -> &'static str {
    match role {
        CategoryRole::Workspace => "workspace",
        _ => "model",
    }
}

impl CatalogEntry {
    /// Whether the category has an asset file.
    pub fn is_available(&self) -> bool {
        self.file.is_some()
    }

    /// Whether it is a workspace.
    pub fn is_workspace(&self) -> bool {
        self.role == CategoryRole::Workspace
    }

    /// The region site called `name` (before prefixing).
    pub fn site(&self, name: &str) -> Option<&Site> {
        self.sites.iter().find(|s| s.name == name)
    }

    /// The joint called `name` (before prefixing).
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Site names, in file order.
    pub fn site_names(&self) -> Vec<String> {
        self.sites.iter().map(|s| s.name.clone()).collect()
    }

    /// Whether it affords `a`.
    pub fn affords(&self, a: Affordance) -> bool {
        self.affordances.contains(&a)
    }

    fn from_spec(spec: &ClassSpec) -> CatalogEntry {
        let (file, unavailable) = file_of(spec);
        CatalogEntry {
            name: spec.name.to_owned(),
            aliases: spec.aliases.iter().map(|a| (*a).to_owned()).collect(),
            class_name: spec.class.to_owned(),
            kind: spec.kind,
            role: if spec.kind == AssetKind::Workspace {
                CategoryRole::Workspace
            } else {
                CategoryRole::Model
            },
            section: spec.section,
            file,
            unavailable,
            model_name: None,
            rotation: spec.rot.rotation(),
            placement: None,
            sites: Vec::new(),
            joints: Vec::new(),
            articulation: spec.articulation.map(|a| a.model()),
            affordances: spec.affordances.to_vec(),
            robocerebra_movable: MOVABLE_OBJECT_LIST.contains(&spec.name),
            problem_classes: spec.problems.iter().map(|p| (*p).to_owned()).collect(),
        }
    }
}

/// The file of a row, relative to LIBERO's asset tree, or why there is none.
pub(crate) fn file_of(spec: &ClassSpec) -> (Option<String>, Option<String>) {
    match spec.file {
        FileRule::Standard => (standard_file(spec.kind, spec.name), None),
        FileRule::Named(dir) => (standard_file(spec.kind, dir), None),
        FileRule::Scene(scene) => (Some(format!("scenes/{scene}")), None),
        FileRule::Unavailable(why) => (None, Some(why.to_owned())),
    }
}

fn standard_file(kind: AssetKind, dir: &str) -> Option<String> {
    match kind {
        AssetKind::Articulated => Some(format!("articulated_objects/{dir}.xml")),
        other => other
            .family_dir()
            .map(|family| format!("{family}/{dir}/{dir}.xml")),
    }
}

/// Every category the project knows: LIBERO's registered object classes (HOPE, scanned, turbosquid,
/// articulated) and its workspaces, with the facts read from the installed MJCF files.
///
/// ```no_run
/// use cerebra_assets::{Catalog, Install};
///
/// let install = Install::discover()?;
/// let catalog = Catalog::load(&install)?;
/// let cabinet = catalog.lookup("wooden_cabinet")?;
/// assert!(cabinet.site("top_region").is_some());
/// print!("{}", cerebra_assets::render_list_text(&catalog));
/// # Ok::<(), cerebra_assets::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Catalog {
    assets_dir: PathBuf,
    entries: Vec<CatalogEntry>,
    index: BTreeMap<String, usize>,
}

impl Catalog {
    /// Loads the catalog from an installation's LIBERO asset tree.
    ///
    /// Fails with [`Error::Missing`] when the asset tree or an entry's file is absent, or with an XML/MJCF
    /// error naming the file; [`Error::hint`] then says to run `setup/setup.sh`.
    pub fn load(install: &Install) -> Result<Catalog> {
        Catalog::load_from(&install.libero_assets_dir())
    }

    /// Loads the catalog from a LIBERO asset tree at `assets_dir` (the folder holding
    /// `articulated_objects/`, `stable_hope_objects/`, …).
    pub fn load_from(assets_dir: &Path) -> Result<Catalog> {
        if !assets_dir.is_dir() {
            return Err(Error::Missing {
                what: "libero asset tree".into(),
                path: assets_dir.to_owned(),
            });
        }
        let mut entries = Vec::with_capacity(CLASSES.len());
        for spec in CLASSES {
            let mut entry = CatalogEntry::from_spec(spec);
            if let Some(rel) = &entry.file {
                let path = assets_dir.join(rel);
                if entry.is_workspace() {
                    mjcf::check_mjcf_file(&path)?;
                } else {
                    let facts = mjcf::read_object_mjcf(&path)?;
                    if !facts.has_object_body {
                        return Err(Error::Mjcf {
                            path,
                            message: "no worldbody/body/body[@name='object'] root".into(),
                        });
                    }
                    entry.model_name = Some(facts.model);
                    entry.placement = facts.placement;
                    entry.sites = facts.sites;
                    entry.joints = facts.joints;
                }
            }
            entries.push(entry);
        }
        entries.sort_by(|a, b| (a.kind, &a.name).cmp(&(b.kind, &b.name)));
        let mut index = BTreeMap::new();
        for (i, e) in entries.iter().enumerate() {
            index.insert(e.name.clone(), i);
            for alias in &e.aliases {
                index.insert(alias.clone(), i);
            }
        }
        Ok(Catalog {
            assets_dir: assets_dir.to_owned(),
            entries,
            index,
        })
    }

    /// The category names of the class table, without reading any file (for completions and quick checks).
    pub fn known_categories() -> Vec<&'static str> {
        CLASSES.iter().map(|c| c.name).collect()
    }

    /// The LIBERO asset tree the catalog was read from.
    pub fn assets_dir(&self) -> &Path {
        &self.assets_dir
    }

    /// All entries, ordered by kind (HOPE, scanned, turbosquid, articulated, workspace), then name.
    pub fn entries(&self) -> &[CatalogEntry] {
        &self.entries
    }

    /// Number of entries (aliases not counted).
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the catalog is empty (never, once loaded).
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The entry for a category or alias; case-insensitive.
    pub fn get(&self, name: &str) -> Option<&CatalogEntry> {
        let key = name.trim().to_ascii_lowercase();
        self.index.get(&key).map(|&i| &self.entries[i])
    }

    /// Like [`Catalog::get`], but an unknown name is an [`Error::UnknownCategory`] carrying suggestions.
    pub fn lookup(&self, name: &str) -> Result<&CatalogEntry> {
        self.get(name).ok_or_else(|| Error::UnknownCategory {
            name: name.to_owned(),
            suggestions: self.suggest(name),
        })
    }

    /// The workspace entry a LIBERO problem class is built on, e.g.
    /// `LIBERO_Kitchen_Tabletop_Manipulation` → `kitchen_table`; case-insensitive.
    pub fn workspace_for_problem(&self, problem: &str) -> Option<&CatalogEntry> {
        let key = problem.trim().to_ascii_lowercase();
        self.entries
            .iter()
            .find(|e| e.problem_classes.contains(&key))
    }

    /// The absolute path of an entry's file, when it has one.
    pub fn file_path(&self, entry: &CatalogEntry) -> Option<PathBuf> {
        entry.file.as_ref().map(|rel| self.assets_dir.join(rel))
    }

    /// Close matches for an unknown name, best first (at most 5): a small edit distance, one name containing
    /// the other, or every `_`-separated word of the query appearing in the candidate (`akita_bowl` →
    /// `akita_black_bowl`). Word and containment matches rank first, then by edit distance.
    pub fn suggest(&self, name: &str) -> Vec<String> {
        let query = name.trim().to_ascii_lowercase();
        if query.is_empty() {
            return Vec::new();
        }
        let limit = (query.chars().count() / 3).max(2);
        let query_words: Vec<&str> = query.split('_').filter(|w| !w.is_empty()).collect();
        let mut scored: Vec<(u8, usize, &str)> = self
            .index
            .keys()
            .filter_map(|candidate| {
                let d = edit_distance(&query, candidate);
                let contains = query.len() >= 3
                    && (candidate.contains(&query) || query.contains(candidate.as_str()));
                let words = !query_words.is_empty()
                    && query_words
                        .iter()
                        .all(|w| candidate.split('_').any(|c| c == *w));
                let tier = if contains || words { 0 } else { 1 };
                (tier == 0 || d <= limit).then_some((tier, d, candidate.as_str()))
            })
            .collect();
        scored.sort();
        let mut out: Vec<String> = Vec::new();
        for (_, _, candidate) in scored {
            let canonical = self.get(candidate).map_or(candidate, |e| e.name.as_str());
            if canonical != query && !out.iter().any(|o| o == canonical) {
                out.push(canonical.to_owned());
            }
            if out.len() == 5 {
                break;
            }
        }
        out
    }
}

impl Vocabulary for Catalog {
    fn role(&self, category: &str) -> Option<CategoryRole> {
        self.get(category).map(|e| e.role)
    }

    fn sites(&self, category: &str) -> Option<Vec<String>> {
        self.get(category).map(|e| {
            if e.is_workspace() {
                Vec::new()
            } else {
                e.site_names()
            }
        })
    }

    fn suggest(&self, category: &str) -> Vec<String> {
        Catalog::suggest(self, category)
    }
}

/// Levenshtein distance over chars.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_basics() {
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("plate", "plate"), 0);
        assert_eq!(edit_distance("ketchp", "ketchup"), 1);
    }

    #[test]
    fn standard_files_follow_liberos_rule() {
        assert_eq!(
            standard_file(AssetKind::Hope, "milk").as_deref(),
            Some("stable_hope_objects/milk/milk.xml")
        );
        assert_eq!(
            standard_file(AssetKind::Articulated, "microwave").as_deref(),
            Some("articulated_objects/microwave.xml")
        );
        assert_eq!(standard_file(AssetKind::Workspace, "floor"), None);
    }

    #[test]
    fn missing_tree_is_a_typed_error() {
        let err = Catalog::load_from(Path::new("/nonexistent/assets")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "missing libero asset tree at /nonexistent/assets"
        );
        assert!(err.hint().is_some_and(|h| h.contains("setup/setup.sh")));
    }
}
