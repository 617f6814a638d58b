//! Structured object representations: what the generation prompts and the rules know about each
//! object of a scene — its category, its affordances (from the asset class table) and where it
//! stands.

use cerebra_assets::ClassInfo;
use serde::Serialize;

use crate::scenes::GenScene;

/// One object or fixture as the generator describes it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ObjectRep {
    /// Instance name (`butter_1`).
    pub instance: String,
    /// Category (`butter`).
    pub category: String,
    /// `object` (movable) or `fixture`.
    pub kind: &'static str,
    /// Affordances from the class table (`graspable`, `container`, …).
    pub affordances: Vec<&'static str>,
    /// Where it stands: the init region key, or the fixture it is part of.
    pub spatial_context: String,
    /// Region sites it provides (`basket_1_contain_region`).
    pub regions: Vec<String>,
}

/// The structured representation of every object and fixture in `scene`, workspace excluded.
pub fn represent(scene: &GenScene) -> Vec<ObjectRep> {
    let d = scene.def;
    let at = |inst: &str| {
        d.place
            .iter()
            .find(|(o, _)| *o == inst)
            .map(|(_, r)| r.to_string())
            .unwrap_or_else(|| format!("{}_table_region", d.workspace))
    };
    let regions = |inst: &str| {
        d.sites
            .iter()
            .filter(|(_, f)| *f == inst)
            .map(|(s, f)| format!("{f}_{s}"))
            .collect::<Vec<_>>()
    };
    let mut out = Vec::new();
    for (kind, list) in [("fixture", d.fixtures), ("object", d.objects)] {
        for (inst, cat) in list {
            if *inst == d.workspace {
                continue;
            }
            let affordances = ClassInfo::of(cat)
                .map(|c| c.affordances().iter().map(|a| a.as_str()).collect())
                .unwrap_or_default();
            out.push(ObjectRep {
                instance: inst.to_string(),
                category: cat.to_string(),
                kind,
                affordances,
                spatial_context: at(inst),
                regions: regions(inst),
            });
        }
    }
    out
}

/// Objects sampled from the scene: `k` of its movable objects (all when `k` is larger), drawn by
/// `draw` (an index source), in scene order.
pub fn sample(scene: &GenScene, k: usize, mut draw: impl FnMut(usize) -> usize) -> Vec<ObjectRep> {
    let all: Vec<ObjectRep> = represent(scene);
    let mut movable: Vec<ObjectRep> = all.iter().filter(|o| o.kind == "object").cloned().collect();
    let mut keep = Vec::new();
    while keep.len() < k && !movable.is_empty() {
        let i = draw(movable.len()) % movable.len();
        keep.push(movable.remove(i));
    }
    let mut out: Vec<ObjectRep> = all.into_iter().filter(|o| o.kind == "fixture").collect();
    keep.sort_by_key(|o| scene.def.objects.iter().position(|(n, _)| *n == o.instance));
    out.extend(keep);
    out
}
