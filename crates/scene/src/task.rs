//! The parts of a LIBERO BDDL problem that scene building needs.
//!
//! The file is read by `cerebra-bddl` (the project's one BDDL parser); [`ProblemSpec`] is the
//! flat, lower-cased view of it that the MJCF builder, the samplers and the predicates use.

use crate::SceneError;

/// A region of the `(:regions …)` clause.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionSpec {
    /// Name as written (`plate_region`).
    pub name: String,
    /// `(:target …)`.
    pub target: String,
    /// `(:ranges ((x0 y0 x1 y1) …))`.
    pub ranges: Vec<[f64; 4]>,
    /// `(:yaw_rotation ((lo hi) …))`, default `[(0, 0)]`.
    pub yaw_rotation: Vec<[f64; 2]>,
    /// `(:rgba (r g b a))`, default `(0, 0, 1, 0)`.
    pub rgba: [f64; 4],
}

impl RegionSpec {
    /// LIBERO's key, `target_name`.
    pub fn key(&self) -> String {
        format!("{}_{}", self.target, self.name)
    }
}

/// The problem: what the scene builder, the samplers and the predicates read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProblemSpec {
    /// `(problem NAME)`, lower-cased.
    pub problem: String,
    /// Free words of `(:language …)`.
    pub language: String,
    /// Regions in file order.
    pub regions: Vec<RegionSpec>,
    /// Fixtures `(instance, category)` in file order.
    pub fixtures: Vec<(String, String)>,
    /// Movable objects `(instance, category)` in file order (this fixes the qpos layout).
    pub objects: Vec<(String, String)>,
    /// `(:init …)` atoms, each `[pred, args…]`.
    pub init: Vec<Vec<String>>,
    /// `(:goal (and …))` atoms.
    pub goal: Vec<Vec<String>>,
}

impl ProblemSpec {
    /// Reads a BDDL problem from text with `cerebra-bddl`'s parser; `origin` names it in
    /// errors (rendered with line, column and hint).
    pub fn parse(src: &str, origin: &str) -> Result<ProblemSpec, SceneError> {
        let problem = cerebra_bddl::parse(src).map_err(|e| SceneError::Bddl {
            path: origin.to_string(),
            message: e.to_diagnostic().render(origin, Some(src)),
        })?;
        Ok(ProblemSpec::from_problem(&problem))
    }

    /// The scene builder's view of a parsed problem: lower-cased names (LIBERO's), untyped
    /// instances under `fixture` / `object`, a missing yaw range as `(0 0)` and a missing
    /// colour as `(0 0 1 0)`, as LIBERO reads them.
    pub fn from_problem(problem: &cerebra_bddl::Problem) -> ProblemSpec {
        let pairs = |it: &mut dyn Iterator<Item = cerebra_bddl::Instance<'_>>| {
            it.map(|i| (i.name.name.clone(), i.category.to_string()))
                .collect::<Vec<_>>()
        };
        let atom = |a: &cerebra_bddl::Atom| -> Vec<String> {
            std::iter::once(a.predicate.name.clone())
                .chain(a.args.iter().map(|x| x.name.clone()))
                .collect()
        };
        ProblemSpec {
            problem: problem.name.name.clone(),
            language: problem.language_instruction(),
            regions: problem
                .regions
                .iter()
                .map(|r| RegionSpec {
                    name: r.name.name.clone(),
                    target: r.target.name.clone(),
                    ranges: r
                        .ranges
                        .iter()
                        .map(|q| [q.x_min.value, q.y_min.value, q.x_max.value, q.y_max.value])
                        .collect(),
                    yaw_rotation: if r.yaw_rotation.is_empty() {
                        vec![[0.0, 0.0]]
                    } else {
                        r.yaw_rotation
                            .iter()
                            .map(|y| [y.lo.value, y.hi.value])
                            .collect()
                    },
                    rgba: r.rgba.as_ref().map_or([0.0, 0.0, 1.0, 0.0], |c| {
                        [
                            c.values[0].value,
                            c.values[1].value,
                            c.values[2].value,
                            c.values[3].value,
                        ]
                    }),
                })
                .collect(),
            fixtures: pairs(&mut problem.fixtures()),
            objects: pairs(&mut problem.objects()),
            init: problem.init.iter().map(atom).collect(),
            goal: problem.goal_atoms().iter().map(atom).collect(),
        }
    }

    /// The region with LIBERO key `key`.
    pub fn region(&self, key: &str) -> Option<&RegionSpec> {
        self.regions.iter().find(|r| r.key() == key)
    }

    /// The category of an object or fixture instance.
    pub fn category_of(&self, name: &str) -> Option<&str> {
        self.objects
            .iter()
            .chain(self.fixtures.iter())
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.as_str())
    }

    /// Whether `name` is a movable object.
    pub fn is_object(&self, name: &str) -> bool {
        self.objects.iter().any(|(n, _)| n == name)
    }
}
