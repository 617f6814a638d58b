//! The typed syntax tree of a LIBERO BDDL problem.
//!
//! Names are held twice: [`Ident::name`] is lower-cased (BDDL is case-insensitive, and LIBERO lower-cases
//! the whole file before reading it) and is what every comparison uses; [`Ident::raw`] is the text as
//! written, which the printer writes back. `PartialEq` on every node compares meaning only: it ignores
//! spans, the raw spelling of names and the written form of numbers.

use serde::Serialize;

use crate::Span;

/// Implements `PartialEq` over the listed fields only (spans are left out on purpose).
macro_rules! eq_fields {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        impl PartialEq for $ty {
            fn eq(&self, other: &Self) -> bool {
                true $(&& self.$field == other.$field)*
            }
        }
    };
}

/// A name (or any other word) as written, with its lower-cased form.
#[derive(Debug, Clone, Serialize)]
pub struct Ident {
    /// Lower-cased, the form LIBERO sees.
    pub name: String,
    /// As written in the source.
    pub raw: String,
    /// Where it was written.
    pub span: Span,
}

impl Ident {
    /// A name built in code (no span). `raw` must be a BDDL token: no whitespace, `(`, `)` or `;`.
    pub fn new(raw: impl Into<String>) -> Self {
        let raw = raw.into();
        Ident {
            name: raw.to_lowercase(),
            raw,
            span: Span::default(),
        }
    }

    pub(crate) fn spanned(raw: &str, span: Span) -> Self {
        Ident {
            name: raw.to_lowercase(),
            raw: raw.to_string(),
            span,
        }
    }

    /// The lower-cased name.
    pub fn as_str(&self) -> &str {
        &self.name
    }
}

impl PartialEq for Ident {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl std::fmt::Display for Ident {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

/// A number, with the text it was written as (`0.5`, `3.14159`, `-pi/2`).
#[derive(Debug, Clone, Serialize)]
pub struct Number {
    /// Its value.
    pub value: f64,
    /// As written; the printer writes this back so files round-trip digit for digit.
    pub text: String,
    /// Where it was written.
    pub span: Span,
}

impl Number {
    /// A number built in code; its text is the shortest decimal that reads back as `value`.
    /// `value` should be finite: the parser rejects `inf` and `NaN`, so such a number does not
    /// round-trip.
    pub fn new(value: f64) -> Self {
        Number {
            value,
            text: format!("{value:?}"),
            span: Span::default(),
        }
    }
}

impl PartialEq for Number {
    fn eq(&self, other: &Self) -> bool {
        self.value == other.value
    }
}

/// A rectangle of a `:ranges` list: `(x_min y_min x_max y_max)`, relative to the workspace.
#[derive(Debug, Clone, Serialize)]
pub struct Rect {
    /// Lower x bound.
    pub x_min: Number,
    /// Lower y bound.
    pub y_min: Number,
    /// Upper x bound.
    pub x_max: Number,
    /// Upper y bound.
    pub y_max: Number,
    /// The parenthesised rectangle.
    pub span: Span,
}
eq_fields!(Rect {
    x_min,
    y_min,
    x_max,
    y_max
});

impl Rect {
    /// A rectangle built in code.
    pub fn new(x_min: f64, y_min: f64, x_max: f64, y_max: f64) -> Self {
        Rect {
            x_min: Number::new(x_min),
            y_min: Number::new(y_min),
            x_max: Number::new(x_max),
            y_max: Number::new(y_max),
            span: Span::default(),
        }
    }
}

/// A `(lo hi)` pair of a `:yaw_rotation` list, in radians. LIBERO uses only the last pair.
#[derive(Debug, Clone, Serialize)]
pub struct YawRange {
    /// Lower bound.
    pub lo: Number,
    /// Upper bound.
    pub hi: Number,
    /// The parenthesised pair.
    pub span: Span,
}
eq_fields!(YawRange { lo, hi });

impl YawRange {
    /// A pair built in code.
    pub fn new(lo: f64, hi: f64) -> Self {
        YawRange {
            lo: Number::new(lo),
            hi: Number::new(hi),
            span: Span::default(),
        }
    }
}

/// An `(:rgba r g b a)` colour.
#[derive(Debug, Clone, Serialize)]
pub struct Rgba {
    /// The four channels, in order.
    pub values: [Number; 4],
    /// The parenthesised list.
    pub span: Span,
}
eq_fields!(Rgba { values });

/// One entry of `(:regions ...)`.
///
/// LIBERO stores it under the key `{target}_{name}` ([`Region::key`]). A region on a workspace is a
/// placement zone drawn from `ranges`; a region on any other instance names a site of that instance's
/// model, and its ranges are unused.
#[derive(Debug, Clone, Serialize)]
pub struct Region {
    /// The region's own name (`plate_init_region`, `top_region`).
    pub name: Ident,
    /// `(:target NAME)`: the workspace or instance the region belongs to.
    pub target: Ident,
    /// `(:ranges ((x_min y_min x_max y_max) ...))`; empty when absent.
    pub ranges: Vec<Rect>,
    /// `(:yaw_rotation ((lo hi) ...))`; empty when absent (LIBERO then uses `(0 0)`).
    pub yaw_rotation: Vec<YawRange>,
    /// `(:rgba (r g b a))`; `None` when absent (LIBERO then uses `0 0 1 0`, invisible).
    pub rgba: Option<Rgba>,
    /// The whole parenthesised region.
    pub span: Span,
}
eq_fields!(Region {
    name,
    target,
    ranges,
    yaw_rotation,
    rgba
});

impl Region {
    /// A region built in code, with no ranges, yaw or colour.
    pub fn new(name: impl Into<String>, target: impl Into<String>) -> Self {
        Region {
            name: Ident::new(name),
            target: Ident::new(target),
            ranges: Vec::new(),
            yaw_rotation: Vec::new(),
            rgba: None,
            span: Span::default(),
        }
    }

    /// The key LIBERO stores the region under and atoms refer to it by: `{target}_{name}`, lower-cased.
    pub fn key(&self) -> String {
        format!("{}_{}", self.target.name, self.name.name)
    }
}

/// One group of a typed list: `a b - category`, or trailing names with no type.
#[derive(Debug, Clone, Serialize)]
pub struct Declaration {
    /// The instance names, in file order.
    pub names: Vec<Ident>,
    /// The category after `-`; `None` for trailing untyped names.
    pub category: Option<Ident>,
    /// From the first name to the category.
    pub span: Span,
}
eq_fields!(Declaration { names, category });

impl Declaration {
    /// A group built in code.
    pub fn new<S: Into<String>>(
        names: impl IntoIterator<Item = S>,
        category: Option<&str>,
    ) -> Self {
        Declaration {
            names: names.into_iter().map(Ident::new).collect(),
            category: category.map(Ident::new),
            span: Span::default(),
        }
    }
}

/// Whether an instance was declared under `:fixtures` or `:objects`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum InstanceKind {
    /// Static (no free joint); listed under `:fixtures`.
    Fixture,
    /// Movable (one free joint); listed under `:objects`.
    Object,
}

impl InstanceKind {
    /// The category LIBERO gives untyped names of this kind: `"fixture"` or `"object"`.
    pub fn default_category(self) -> &'static str {
        match self {
            InstanceKind::Fixture => "fixture",
            InstanceKind::Object => "object",
        }
    }
}

/// A declared instance, as yielded by [`Problem::fixtures`], [`Problem::objects`] and friends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance<'a> {
    /// The instance name (`plate_1`).
    pub name: &'a Ident,
    /// Its lower-cased category; `"fixture"`/`"object"` when it was declared without one.
    pub category: &'a str,
    /// The category as written, `None` when untyped.
    pub category_ident: Option<&'a Ident>,
    /// Fixture or object.
    pub kind: InstanceKind,
}

/// A predicate applied to names: `(On plate_1 main_table_plate_region)`.
#[derive(Debug, Clone, Serialize)]
pub struct Atom {
    /// The predicate (`on`, `in`, `open`, ...).
    pub predicate: Ident,
    /// Its arguments: instance names or region keys.
    pub args: Vec<Ident>,
    /// The parenthesised atom.
    pub span: Span,
}
eq_fields!(Atom { predicate, args });

impl Atom {
    /// An atom built in code.
    pub fn new<S: Into<String>>(predicate: &str, args: impl IntoIterator<Item = S>) -> Self {
        Atom {
            predicate: Ident::new(predicate),
            args: args.into_iter().map(Ident::new).collect(),
            span: Span::default(),
        }
    }
}

/// The body of `(:goal ...)`: LIBERO accepts a conjunction or a single atom.
#[derive(Debug, Clone, Serialize)]
pub enum Goal {
    /// `(And atom...)`; `keyword` keeps how `and` was spelled.
    And {
        /// The `and` keyword as written.
        keyword: Ident,
        /// The conjuncts, in order.
        atoms: Vec<Atom>,
        /// The parenthesised conjunction.
        span: Span,
    },
    /// A single atom.
    Atom(Atom),
}

impl Goal {
    /// A conjunction built in code.
    pub fn and(atoms: Vec<Atom>) -> Self {
        Goal::And {
            keyword: Ident::new("And"),
            atoms,
            span: Span::default(),
        }
    }

    /// The atoms LIBERO checks, in order.
    pub fn atoms(&self) -> &[Atom] {
        match self {
            Goal::And { atoms, .. } => atoms,
            Goal::Atom(atom) => std::slice::from_ref(atom),
        }
    }

    /// The span of the goal expression.
    pub fn span(&self) -> Span {
        match self {
            Goal::And { span, .. } => *span,
            Goal::Atom(atom) => atom.span,
        }
    }
}

impl PartialEq for Goal {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Goal::And { atoms: a, .. }, Goal::And { atoms: b, .. }) => a == b,
            (Goal::Atom(a), Goal::Atom(b)) => a == b,
            _ => false,
        }
    }
}

/// `(:language w1 w2 ...)`: the instruction, one word per token as written.
#[derive(Debug, Clone, Serialize)]
pub struct Language {
    /// The words; [`Ident::raw`] keeps the original capitalisation.
    pub words: Vec<Ident>,
    /// The whole clause.
    pub span: Span,
}
eq_fields!(Language { words });

impl Language {
    /// A language clause built in code from a sentence, split on whitespace.
    pub fn new(sentence: &str) -> Self {
        Language {
            words: sentence.split_whitespace().map(Ident::new).collect(),
            span: Span::default(),
        }
    }
}

/// A generic S-expression, used for clauses this crate does not model.
#[derive(Debug, Clone, Serialize)]
pub enum SExpr {
    /// A token.
    Atom(Ident),
    /// A parenthesised list.
    List(Vec<SExpr>, Span),
}

impl PartialEq for SExpr {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (SExpr::Atom(a), SExpr::Atom(b)) => a == b,
            (SExpr::List(a, _), SExpr::List(b, _)) => a == b,
            _ => false,
        }
    }
}

/// A clause LIBERO does not know (it only prints a message); kept so that files round-trip.
#[derive(Debug, Clone, Serialize)]
pub struct UnknownClause {
    /// The clause head (`:scene_properties`).
    pub head: Ident,
    /// Everything after the head.
    pub body: Vec<SExpr>,
    /// The whole clause.
    pub span: Span,
}
eq_fields!(UnknownClause { head, body });

/// The clauses of a problem, for [`Problem::clause_span`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum ClauseKind {
    /// `(problem NAME)`
    Problem,
    /// `(:domain NAME)`
    Domain,
    /// `(:requirements ...)`
    Requirements,
    /// `(:language ...)`
    Language,
    /// `(:regions ...)`
    Regions,
    /// `(:fixtures ...)`
    Fixtures,
    /// `(:objects ...)`
    Objects,
    /// `(:obj_of_interest ...)`
    ObjOfInterest,
    /// `(:init ...)`
    Init,
    /// `(:goal ...)`
    Goal,
}

impl ClauseKind {
    /// Every clause kind, in canonical order.
    pub const ALL: [ClauseKind; 10] = [
        ClauseKind::Problem,
        ClauseKind::Domain,
        ClauseKind::Requirements,
        ClauseKind::Language,
        ClauseKind::Regions,
        ClauseKind::Fixtures,
        ClauseKind::Objects,
        ClauseKind::ObjOfInterest,
        ClauseKind::Init,
        ClauseKind::Goal,
    ];

    /// The clause head as written in BDDL (`problem`, `:domain`, ...).
    pub fn head(self) -> &'static str {
        match self {
            ClauseKind::Problem => "problem",
            ClauseKind::Domain => ":domain",
            ClauseKind::Requirements => ":requirements",
            ClauseKind::Language => ":language",
            ClauseKind::Regions => ":regions",
            ClauseKind::Fixtures => ":fixtures",
            ClauseKind::Objects => ":objects",
            ClauseKind::ObjOfInterest => ":obj_of_interest",
            ClauseKind::Init => ":init",
            ClauseKind::Goal => ":goal",
        }
    }

    /// The kind whose head is `head` (lower-case).
    pub fn from_head(head: &str) -> Option<ClauseKind> {
        ClauseKind::ALL.into_iter().find(|k| k.head() == head)
    }
}

/// The problem classes LIBERO registers (`TASK_MAPPING`), which a `(problem NAME)` selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum ProblemClass {
    /// `libero_tabletop_manipulation`, workspace `main_table`.
    Tabletop,
    /// `libero_kitchen_tabletop_manipulation`, workspace `kitchen_table`.
    KitchenTabletop,
    /// `libero_living_room_tabletop_manipulation`, workspace `living_room_table`.
    LivingRoomTabletop,
    /// `libero_study_tabletop_manipulation`, workspace `study_table`.
    StudyTabletop,
    /// `libero_floor_manipulation`, workspace `floor`.
    Floor,
    /// `libero_coffee_table_manipulation`, workspace `coffee_table`.
    CoffeeTable,
}

impl ProblemClass {
    /// Every class.
    pub const ALL: [ProblemClass; 6] = [
        ProblemClass::Tabletop,
        ProblemClass::KitchenTabletop,
        ProblemClass::LivingRoomTabletop,
        ProblemClass::StudyTabletop,
        ProblemClass::Floor,
        ProblemClass::CoffeeTable,
    ];

    /// The lower-cased problem name that selects this class.
    pub fn name(self) -> &'static str {
        match self {
            ProblemClass::Tabletop => "libero_tabletop_manipulation",
            ProblemClass::KitchenTabletop => "libero_kitchen_tabletop_manipulation",
            ProblemClass::LivingRoomTabletop => "libero_living_room_tabletop_manipulation",
            ProblemClass::StudyTabletop => "libero_study_tabletop_manipulation",
            ProblemClass::Floor => "libero_floor_manipulation",
            ProblemClass::CoffeeTable => "libero_coffee_table_manipulation",
        }
    }

    /// The class a problem name selects (compared lower-cased).
    pub fn from_name(name: &str) -> Option<ProblemClass> {
        let name = name.to_lowercase();
        ProblemClass::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The workspace instance name this class's arena provides, which region keys use.
    pub fn workspace(self) -> &'static str {
        match self {
            ProblemClass::Tabletop => "main_table",
            ProblemClass::KitchenTabletop => "kitchen_table",
            ProblemClass::LivingRoomTabletop => "living_room_table",
            ProblemClass::StudyTabletop => "study_table",
            ProblemClass::Floor => "floor",
            ProblemClass::CoffeeTable => "coffee_table",
        }
    }
}

/// Workspace names LIBERO recognises in region keys (`main_table`, `kitchen_table`, ...).
pub const WORKSPACE_NAMES: [&str; 6] = [
    "main_table",
    "kitchen_table",
    "living_room_table",
    "study_table",
    "coffee_table",
    "floor",
];

/// Categories that denote a workspace (the arena's table or floor) rather than a model.
pub const WORKSPACE_CATEGORIES: [&str; 7] = [
    "table",
    "main_table",
    "kitchen_table",
    "living_room_table",
    "study_table",
    "coffee_table",
    "floor",
];

/// A parsed `(define (problem NAME) ...)`.
///
/// List clauses that were absent are empty; `domain`, `requirements`, `language` and `goal` are `None`
/// when absent. [`Problem::clause_span`] tells whether and where a clause was written.
#[derive(Debug, Clone, Serialize)]
pub struct Problem {
    /// `(problem NAME)`.
    pub name: Ident,
    /// `(:domain NAME)`; LIBERO requires `robosuite`.
    pub domain: Option<Ident>,
    /// `(:requirements ...)`; LIBERO ignores it.
    pub requirements: Option<Vec<Ident>>,
    /// `(:language ...)`.
    pub language: Option<Language>,
    /// `(:regions ...)`, in file order.
    pub regions: Vec<Region>,
    /// `(:fixtures ...)`, in file order.
    pub fixtures: Vec<Declaration>,
    /// `(:objects ...)`, in file order.
    pub objects: Vec<Declaration>,
    /// `(:obj_of_interest ...)`: instance names or region keys.
    pub obj_of_interest: Vec<Ident>,
    /// `(:init ...)`, in file order (it drives placement).
    pub init: Vec<Atom>,
    /// `(:goal ...)`.
    pub goal: Option<Goal>,
    /// Clauses LIBERO does not know, in file order.
    pub unknown: Vec<UnknownClause>,
    /// The whole `(define ...)`.
    pub span: Span,
    /// Where each known clause was written, in canonical order.
    pub clauses: Vec<(ClauseKind, Span)>,
}
eq_fields!(Problem {
    name,
    domain,
    requirements,
    language,
    regions,
    fixtures,
    objects,
    obj_of_interest,
    init,
    goal,
    unknown,
});

impl Problem {
    /// An empty problem named `name`, with `(:domain robosuite)`, built in code.
    pub fn new(name: impl Into<String>) -> Self {
        Problem {
            name: Ident::new(name),
            domain: Some(Ident::new("robosuite")),
            requirements: None,
            language: None,
            regions: Vec::new(),
            fixtures: Vec::new(),
            objects: Vec::new(),
            obj_of_interest: Vec::new(),
            init: Vec::new(),
            goal: None,
            unknown: Vec::new(),
            span: Span::default(),
            clauses: Vec::new(),
        }
    }

    /// The problem class the name selects, if LIBERO knows it.
    pub fn problem_class(&self) -> Option<ProblemClass> {
        ProblemClass::from_name(&self.name.name)
    }

    /// Where the clause was written, or `None` when it is absent (or the problem was built in code).
    pub fn clause_span(&self, kind: ClauseKind) -> Option<Span> {
        self.clauses
            .iter()
            .find(|(k, _)| *k == kind)
            .map(|(_, s)| *s)
    }

    /// The fixtures in file order.
    ///
    /// File order is LIBERO's order (and so fixes the qpos layout) whenever each category is declared
    /// in one group, which [`crate::validate`] checks.
    pub fn fixtures(&self) -> impl Iterator<Item = Instance<'_>> {
        instances_of(&self.fixtures, InstanceKind::Fixture)
    }

    /// The movable objects in file order (see [`Problem::fixtures`] about order).
    pub fn objects(&self) -> impl Iterator<Item = Instance<'_>> {
        instances_of(&self.objects, InstanceKind::Object)
    }

    /// Fixtures, then objects.
    pub fn instances(&self) -> impl Iterator<Item = Instance<'_>> {
        self.fixtures().chain(self.objects())
    }

    /// The instance named `name` (lower-cased comparison), fixtures searched first.
    pub fn instance(&self, name: &str) -> Option<Instance<'_>> {
        let name = name.to_lowercase();
        self.instances().find(|i| i.name.name == name)
    }

    /// The fixture whose category is a workspace ([`WORKSPACE_CATEGORIES`]), e.g. `main_table - table`.
    pub fn workspace(&self) -> Option<Instance<'_>> {
        self.fixtures()
            .find(|i| WORKSPACE_CATEGORIES.contains(&i.category))
    }

    /// The key LIBERO stores `region` under: `{target}_{name}` (same as [`Region::key`]).
    pub fn region_key(&self, region: &Region) -> String {
        region.key()
    }

    /// The region whose key ([`Region::key`]) is `key` (lower-cased comparison).
    pub fn region(&self, key: &str) -> Option<&Region> {
        let key = key.to_lowercase();
        self.regions.iter().find(|r| r.key() == key)
    }

    /// The goal atoms, empty when there is no goal.
    pub fn goal_atoms(&self) -> &[Atom] {
        self.goal.as_ref().map_or(&[], Goal::atoms)
    }

    /// The instruction as LIBERO's `ControlEnv` builds it: lower-cased words joined by spaces.
    pub fn language_instruction(&self) -> String {
        self.language.as_ref().map_or_else(String::new, |l| {
            l.words
                .iter()
                .map(|w| w.name.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        })
    }

    /// The instruction with its original capitalisation.
    pub fn language_original(&self) -> String {
        self.language.as_ref().map_or_else(String::new, |l| {
            l.words
                .iter()
                .map(|w| w.raw.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        })
    }
}

fn instances_of(groups: &[Declaration], kind: InstanceKind) -> impl Iterator<Item = Instance<'_>> {
    groups.iter().flat_map(move |g| {
        g.names.iter().map(move |name| Instance {
            name,
            category: g
                .category
                .as_ref()
                .map_or(kind.default_category(), |c| c.name.as_str()),
            category_ident: g.category.as_ref(),
            kind,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Problem {
        let mut p = Problem::new("LIBERO_Kitchen_Tabletop_Manipulation");
        p.fixtures = vec![
            Declaration::new(["kitchen_table"], Some("kitchen_table")),
            Declaration::new(["flat_stove_1"], Some("flat_stove")),
        ];
        p.objects = vec![
            Declaration::new(["bowl_1", "bowl_2"], Some("akita_black_bowl")),
            Declaration::new(["thing"], None),
        ];
        p.regions = vec![Region::new("cook_region", "flat_stove_1")];
        p.language = Some(Language::new("Put the Bowl on the stove"));
        p
    }

    #[test]
    fn helpers() {
        let p = sample();
        assert_eq!(p.problem_class(), Some(ProblemClass::KitchenTabletop));
        assert_eq!(
            p.workspace().map(|w| w.name.name.as_str()),
            Some("kitchen_table")
        );
        let objects: Vec<_> = p
            .objects()
            .map(|i| (i.name.name.clone(), i.category))
            .collect();
        assert_eq!(
            objects,
            [
                ("bowl_1".to_string(), "akita_black_bowl"),
                ("bowl_2".to_string(), "akita_black_bowl"),
                ("thing".to_string(), "object"),
            ]
        );
        assert_eq!(
            p.instance("FLAT_STOVE_1").map(|i| i.kind),
            Some(InstanceKind::Fixture)
        );
        assert_eq!(p.region_key(&p.regions[0]), "flat_stove_1_cook_region");
        assert!(p.region("flat_stove_1_cook_region").is_some());
        assert_eq!(p.language_instruction(), "put the bowl on the stove");
        assert_eq!(p.language_original(), "Put the Bowl on the stove");
        assert!(p.goal_atoms().is_empty());
    }

    #[test]
    fn equality_ignores_spans_and_case() {
        let a = Ident::spanned("On", Span::new(1, 3, 1, 2));
        let b = Ident::new("on");
        assert_eq!(a, b);
        let mut n = Number::new(0.5);
        n.text = "0.50".into();
        assert_eq!(n, Number::new(0.5));
        assert_ne!(Number::new(0.5), Number::new(0.25));
        assert_ne!(
            Goal::and(vec![Atom::new("on", ["a", "b"])]),
            Goal::Atom(Atom::new("on", ["a", "b"]))
        );
    }

    #[test]
    fn problem_classes() {
        for c in ProblemClass::ALL {
            assert_eq!(ProblemClass::from_name(&c.name().to_uppercase()), Some(c));
        }
        assert_eq!(ProblemClass::from_name("nope"), None);
        assert_eq!(ClauseKind::from_head(":goal"), Some(ClauseKind::Goal));
    }
}
