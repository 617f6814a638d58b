//! Checking a parsed [`Problem`] against LIBERO's rules and a [`Vocabulary`] of categories.

use std::collections::HashMap;

use crate::ast::{Atom, Declaration, Ident, InstanceKind, Problem, ProblemClass, WORKSPACE_NAMES};
use crate::{CategoryRole, Diagnostic, Span, Vocabulary};

/// LIBERO's predicate registry (`predicates/__init__.py`) with the argument counts its evaluator can
/// call (`_eval_predicate` passes one or two arguments).
pub const PREDICATES: [(&str, &[usize]); 10] = [
    ("true", &[1, 2]),
    ("false", &[1, 2]),
    ("in", &[2]),
    ("on", &[2]),
    ("up", &[1]),
    ("open", &[1]),
    ("close", &[1]),
    ("turnon", &[1]),
    ("turnoff", &[1]),
    ("printjointstate", &[1]),
];

/// Checks `problem` and returns every diagnostic found, sorted by position.
///
/// Errors are what LIBERO would reject or fail on while building or checking the task; warnings are
/// what it accepts but probably not as meant (a region on an undeclared instance, which LIBERO skips).
/// The checks:
/// - the problem name is one of LIBERO's problem classes ([`ProblemClass`]) and the domain is `robosuite`;
/// - instance names are unique, and each category is declared in one group (LIBERO keeps only the
///   last group of a category);
/// - categories are known to `vocabulary` (with "did you mean" hints), and workspaces are fixtures;
/// - region keys are unique; region targets are declared instances or workspaces; a region on a
///   workspace has `:ranges` with `x_min <= x_max` and `y_min <= y_max`; a region on any other
///   instance names a site that the instance's category provides;
/// - atoms in `:init` and `:goal` use a registered predicate ([`PREDICATES`]) with a valid argument
///   count, and their arguments are declared instances or region keys;
/// - `:obj_of_interest` names resolve.
pub fn validate(problem: &Problem, vocabulary: &dyn Vocabulary) -> Vec<Diagnostic> {
    let mut v = Validator {
        problem,
        vocabulary,
        out: Vec::new(),
        instances: HashMap::new(),
        regions: HashMap::new(),
    };
    v.header();
    v.declarations();
    v.regions();
    for atom in &problem.init {
        v.atom(atom, ":init");
    }
    for atom in problem.goal_atoms() {
        v.atom(atom, ":goal");
    }
    v.obj_of_interest();
    v.placements();
    let mut out = v.out;
    out.sort_by_key(|d| d.span.start);
    out
}

/// What a region key resolves to.
#[derive(Clone, Copy)]
struct RegionInfo {
    /// The target is neither declared nor a workspace: LIBERO skips the region.
    dangling: bool,
}

struct Validator<'a> {
    problem: &'a Problem,
    vocabulary: &'a dyn Vocabulary,
    out: Vec<Diagnostic>,
    /// Declared instance name -> (category, role, kind, name span).
    instances: HashMap<&'a str, (&'a str, Option<CategoryRole>, InstanceKind, Span)>,
    /// Region key -> info.
    regions: HashMap<String, RegionInfo>,
}

impl<'a> Validator<'a> {
    fn error(&mut self, code: &'static str, span: Span, message: String, hint: Option<String>) {
        let mut d = Diagnostic::error(code, span, message);
        d.hint = hint;
        self.out.push(d);
    }

    fn warning(&mut self, code: &'static str, span: Span, message: String, hint: Option<String>) {
        let mut d = Diagnostic::warning(code, span, message);
        d.hint = hint;
        self.out.push(d);
    }

    fn header(&mut self) {
        let p = self.problem;
        if p.problem_class().is_none() {
            let names = ProblemClass::ALL.map(ProblemClass::name);
            let hint = match closest(&p.name.name, names.iter().copied()) {
                Some(best) => format!("did you mean {best:?}?"),
                None => format!("LIBERO's problem classes are {}", names.join(", ")),
            };
            self.error(
                "unknown-problem-class",
                p.name.span,
                format!("unknown problem class {:?}", p.name.raw),
                Some(hint),
            );
        }
        match &p.domain {
            Some(d) if d.name != "robosuite" => self.error(
                "bad-domain",
                d.span,
                format!("domain must be \"robosuite\", found {:?}", d.raw),
                Some("LIBERO raises on any other domain".into()),
            ),
            Some(_) => {}
            None => self.warning(
                "missing-domain",
                p.span,
                "missing (:domain robosuite)".into(),
                Some("LIBERO files declare (:domain robosuite) after the problem name".into()),
            ),
        }
        for clause in &p.unknown {
            if clause.head.name == ":scene_properties" && !clause.body.is_empty() {
                self.error(
                    "scene-properties",
                    clause.head.span,
                    "unsupported non-empty clause \":scene_properties\"".into(),
                    Some("LIBERO's reader for it refers to an undefined variable and raises; remove the clause".into()),
                );
            } else {
                self.warning(
                    "unknown-clause",
                    clause.head.span,
                    format!("unknown clause {:?}", clause.head.raw),
                    Some("LIBERO ignores it".into()),
                );
            }
        }
        if p.goal.is_none() {
            self.warning(
                "missing-goal",
                p.span,
                "missing (:goal ...)".into(),
                Some("without a goal the task can never succeed; add (:goal (And ...))".into()),
            );
        }
    }

    fn declarations(&mut self) {
        let p = self.problem;
        let mut workspaces: Vec<&Ident> = Vec::new();
        for (groups, kind) in [
            (&p.fixtures, InstanceKind::Fixture),
            (&p.objects, InstanceKind::Object),
        ] {
            self.groups(groups, kind, &mut workspaces);
        }
        if let [first, extra, ..] = workspaces.as_slice() {
            self.warning(
                "extra-workspace",
                extra.span,
                format!("second workspace fixture {:?}", extra.raw),
                Some(format!(
                    "the arena provides one workspace; {:?} is already declared at line {}",
                    first.raw, first.span.line
                )),
            );
        }
        if let (Some(class), Some(ws)) = (p.problem_class(), workspaces.first())
            && ws.name != class.workspace()
        {
            self.warning(
                "workspace-mismatch",
                ws.span,
                format!(
                    "workspace {:?} does not match problem class {:?}",
                    ws.raw,
                    class.name()
                ),
                Some(format!("that class's arena is {:?}", class.workspace())),
            );
        }
    }

    fn groups(
        &mut self,
        groups: &'a [Declaration],
        kind: InstanceKind,
        workspaces: &mut Vec<&'a Ident>,
    ) {
        let mut categories: HashMap<&str, Span> = HashMap::new();
        for g in groups {
            let category = g
                .category
                .as_ref()
                .map_or(kind.default_category(), |c| c.name.as_str());
            let role = self.vocabulary.role(category);
            match &g.category {
                Some(c) => {
                    if let Some(first) = categories.insert(&c.name, c.span) {
                        self.error(
                            "split-category",
                            c.span,
                            format!("category {:?} is declared in two groups", c.raw),
                            Some(format!(
                                "LIBERO keeps only the last group of a category and drops the instances of the group at line {}; list them together: `a b - {}`",
                                first.line, c.name
                            )),
                        );
                    }
                    if role.is_none() {
                        let suggestions = self.vocabulary.suggest(&c.name);
                        let hint = match suggestions.as_slice() {
                            [] => None,
                            [one] => Some(format!("did you mean {one:?}?")),
                            [one, two, ..] => Some(format!("did you mean {one:?} or {two:?}?")),
                        };
                        self.error(
                            "unknown-category",
                            c.span,
                            format!("unknown category {:?}", c.raw),
                            hint,
                        );
                    }
                    if role == Some(CategoryRole::Workspace) {
                        if kind == InstanceKind::Object {
                            self.error(
                                "workspace-object",
                                c.span,
                                format!("workspace {:?} is declared as an object", c.raw),
                                Some("declare workspaces under :fixtures".into()),
                            );
                        } else {
                            workspaces.extend(g.names.iter());
                        }
                    }
                }
                None if role.is_none() => {
                    for name in &g.names {
                        self.error(
                            "untyped",
                            name.span,
                            format!("{} {:?} has no category", category, name.raw),
                            Some(format!("write `{} - category`", name.raw)),
                        );
                    }
                }
                None => {}
            }
            for name in &g.names {
                if let Some((_, _, _, first)) = self.instances.get(name.name.as_str()) {
                    let first = *first;
                    self.error(
                        "duplicate-instance",
                        name.span,
                        format!("duplicate instance name {:?}", name.raw),
                        Some(format!(
                            "it is first declared at line {}:{}",
                            first.line, first.col
                        )),
                    );
                    continue;
                }
                self.instances
                    .insert(&name.name, (category, role, kind, name.span));
            }
        }
    }

    fn regions(&mut self) {
        let p = self.problem;
        let class_workspace = p.problem_class().map(ProblemClass::workspace);
        let mut seen: HashMap<String, Span> = HashMap::new();
        for r in &p.regions {
            let key = r.key();
            if let Some(first) = seen.insert(key.clone(), r.name.span) {
                self.error(
                    "duplicate-region",
                    r.name.span,
                    format!("duplicate region {key:?}"),
                    Some(format!(
                        "a region with this key is already defined at line {}",
                        first.line
                    )),
                );
            }
            let target = r.target.name.as_str();
            let declared = self.instances.get(target).copied();
            let workspace = match declared {
                Some((_, role, _, _)) => role == Some(CategoryRole::Workspace),
                None => WORKSPACE_NAMES.contains(&target),
            };
            let dangling = declared.is_none() && !workspace;
            self.regions.insert(key.clone(), RegionInfo { dangling });
            if dangling {
                self.warning(
                    "undeclared-target",
                    r.target.span,
                    format!("region target {:?} is not declared", r.target.raw),
                    Some(format!(
                        "LIBERO skips this region; declare {:?} under :fixtures or :objects, or remove the region",
                        r.target.name
                    )),
                );
            } else if workspace {
                if let Some(ws) = class_workspace
                    && declared.is_none()
                    && target != ws
                {
                    self.warning(
                        "workspace-mismatch",
                        r.target.span,
                        format!(
                            "region targets workspace {:?}, but this problem class uses {ws:?}",
                            r.target.raw
                        ),
                        Some(format!("target {ws:?} instead")),
                    );
                }
                if r.ranges.is_empty() {
                    self.error(
                        "missing-ranges",
                        r.name.span,
                        format!("workspace region {key:?} has no :ranges"),
                        Some("add (:ranges ((x_min y_min x_max y_max)))".into()),
                    );
                }
                for rect in &r.ranges {
                    for (lo, hi, axis) in [
                        (&rect.x_min, &rect.x_max, "x"),
                        (&rect.y_min, &rect.y_max, "y"),
                    ] {
                        if lo.value > hi.value {
                            self.error(
                                "inverted-range",
                                lo.span,
                                format!(
                                    "{axis}_min {} is greater than {axis}_max {}",
                                    lo.text, hi.text
                                ),
                                Some("ranges are written (x_min y_min x_max y_max)".into()),
                            );
                        }
                    }
                }
            } else if let Some((category, _, _, _)) = declared
                && let Some(sites) = self.vocabulary.sites(category)
                && !sites.contains(&r.name.name)
            {
                let hint = match closest(&r.name.name, sites.iter().map(String::as_str)) {
                    Some(best) => format!("did you mean {best:?}?"),
                    None if sites.is_empty() => format!("{category:?} has no region sites"),
                    None => format!("its sites are {}", sites.join(", ")),
                };
                self.error(
                    "unknown-site",
                    r.name.span,
                    format!("{category:?} has no site {:?}", r.name.raw),
                    Some(hint),
                );
            }
            if r.yaw_rotation.len() > 1 {
                self.warning(
                    "extra-yaw",
                    r.yaw_rotation[0].span,
                    format!("region {key:?} has {} yaw rotations", r.yaw_rotation.len()),
                    Some("LIBERO uses only the last (lo hi) pair".into()),
                );
            }
            if let Some(rgba) = &r.rgba {
                for n in &rgba.values {
                    if !(0.0..=1.0).contains(&n.value) {
                        self.warning(
                            "rgba-range",
                            n.span,
                            format!("rgba value {} is outside [0, 1]", n.text),
                            None,
                        );
                    }
                }
            }
        }
    }

    /// The known names an argument may refer to, for "did you mean" hints.
    fn names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self.instances.keys().copied().collect();
        names.extend(self.regions.keys().map(String::as_str));
        names.sort_unstable();
        names
    }

    fn resolve(&mut self, arg: &Ident, context: &str) {
        if self.instances.contains_key(arg.name.as_str()) {
            return;
        }
        match self.regions.get(&arg.name) {
            Some(info) if info.dangling => self.error(
                "dangling-region",
                arg.span,
                format!("region {:?} belongs to an undeclared instance", arg.raw),
                Some(
                    "LIBERO skips regions whose target is not declared; declare the target".into(),
                ),
            ),
            Some(_) => {}
            None => {
                let names = self.names();
                let hint = closest(&arg.name, names.iter().copied())
                    .map(|best| format!("did you mean {best:?}?"))
                    .or_else(|| {
                        Some(format!(
                            "{context} names must be declared instances or region keys ({{target}}_{{region}})"
                        ))
                    });
                self.error(
                    "unknown-name",
                    arg.span,
                    format!("unknown instance or region {:?}", arg.raw),
                    hint,
                );
            }
        }
    }

    fn atom(&mut self, atom: &Atom, context: &str) {
        let pred = atom.predicate.name.as_str();
        match PREDICATES.iter().find(|(name, _)| *name == pred) {
            None => {
                let hint = if matches!(pred, "pick" | "pour") {
                    format!("{pred:?} exists only in RoboCerebra's goal.json, not in BDDL")
                } else if let Some(best) = closest(pred, PREDICATES.iter().map(|(n, _)| *n)) {
                    format!("did you mean {best:?}?")
                } else {
                    let names: Vec<_> = PREDICATES.iter().map(|(n, _)| *n).collect();
                    format!("LIBERO's predicates are {}", names.join(", "))
                };
                self.error(
                    "unknown-predicate",
                    atom.predicate.span,
                    format!("unknown predicate {:?}", atom.predicate.raw),
                    Some(hint),
                );
            }
            Some((_, arities)) if !arities.contains(&atom.args.len()) => {
                let expected = arities
                    .iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(" or ");
                let plural = if arities == &[1] {
                    "argument"
                } else {
                    "arguments"
                };
                self.error(
                    "arity",
                    atom.span,
                    format!(
                        "predicate {:?} takes {expected} {plural}, found {}",
                        atom.predicate.raw,
                        atom.args.len()
                    ),
                    None,
                );
            }
            Some(_) => {}
        }
        for arg in &atom.args {
            self.resolve(arg, context);
        }
    }

    /// `(On X _)` / `(In X _)` in `:init` place X: X must be an instance, placed once; every
    /// instance but the workspace should be placed.
    fn placements(&mut self) {
        let p = self.problem;
        let mut placed: HashMap<&str, Span> = HashMap::new();
        for atom in &p.init {
            let pred = atom.predicate.name.as_str();
            let Some(x) = atom.args.first() else { continue };
            if !PREDICATES.iter().any(|(name, _)| *name == pred) && atom.args.len() == 2 {
                // A misspelt placement, already reported: do not also call its object unplaced.
                placed.entry(&x.name).or_insert(x.span);
                continue;
            }
            if !matches!(pred, "on" | "in") {
                continue;
            }
            if !self.instances.contains_key(x.name.as_str()) {
                if self.regions.contains_key(&x.name) {
                    self.error(
                        "place-region",
                        x.span,
                        format!(":init places region {:?}, which is not an instance", x.raw),
                        Some(format!(
                            "the first argument of {:?} in :init is the object or fixture to place",
                            atom.predicate.raw
                        )),
                    );
                }
                continue;
            }
            if let Some(first) = placed.insert(&x.name, x.span) {
                self.warning(
                    "placed-twice",
                    x.span,
                    format!("{:?} is placed twice in :init", x.raw),
                    Some(format!(
                        "LIBERO adds a sampler for each placement; the first is at line {}",
                        first.line
                    )),
                );
            }
        }
        for i in p.instances() {
            let role = self.instances.get(i.name.name.as_str()).and_then(|e| e.1);
            if role == Some(CategoryRole::Workspace) || placed.contains_key(i.name.name.as_str()) {
                continue;
            }
            self.warning(
                "unplaced",
                i.name.span,
                format!("{:?} is never placed in :init", i.name.raw),
                Some(format!(
                    "LIBERO leaves it at the world origin; add (On {} <region>) to :init",
                    i.name.raw
                )),
            );
        }
    }

    fn obj_of_interest(&mut self) {
        for name in &self.problem.obj_of_interest {
            self.resolve(name, ":obj_of_interest");
        }
    }
}

/// The candidate closest to `word` by edit distance, when it is close enough to be a likely typo
/// (at most one edit per three characters); ties go to the alphabetically first. For "did you mean"
/// hints, e.g. in a [`Vocabulary::suggest`] implementation.
pub fn did_you_mean<'c>(
    word: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> Option<&'c str> {
    closest(word, candidates)
}

pub(crate) fn closest<'c>(
    word: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> Option<&'c str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, *c))
        .map(|(_, c)| c)
}

/// Edit distance over characters, counting an adjacent transposition as one edit (optimal string
/// alignment), so that `opne` is one edit from `open`.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let width = b.len() + 1;
    let mut d = vec![0usize; (a.len() + 1) * width];
    for i in 0..=a.len() {
        d[i * width] = i;
    }
    for (j, cell) in d.iter_mut().enumerate().take(width) {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut best = (d[(i - 1) * width + j] + 1)
                .min(d[i * width + j - 1] + 1)
                .min(d[(i - 1) * width + j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[(i - 2) * width + j - 2] + 1);
            }
            d[i * width + j] = best;
        }
    }
    d[a.len() * width + b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse;

    struct Vocab;
    impl Vocabulary for Vocab {
        fn role(&self, category: &str) -> Option<CategoryRole> {
            match category {
                "table" | "kitchen_table" => Some(CategoryRole::Workspace),
                "plate" | "akita_black_bowl" | "wooden_cabinet" => Some(CategoryRole::Model),
                _ => None,
            }
        }
        fn sites(&self, category: &str) -> Option<Vec<String>> {
            match category {
                "wooden_cabinet" => Some(vec!["top_region".into(), "top_side".into()]),
                "plate" | "akita_black_bowl" => Some(Vec::new()),
                _ => None,
            }
        }
        fn suggest(&self, category: &str) -> Vec<String> {
            closest(category, ["plate", "akita_black_bowl", "wooden_cabinet"])
                .map(str::to_string)
                .into_iter()
                .collect()
        }
    }

    const GOOD: &str = "(define (problem LIBERO_Tabletop_Manipulation)
  (:domain robosuite)
  (:regions
    (plate_region (:target main_table) (:ranges ((0 0 0.1 0.1))))
    (top_region (:target wooden_cabinet_1)))
  (:fixtures main_table - table wooden_cabinet_1 - wooden_cabinet)
  (:objects plate_1 - plate)
  (:obj_of_interest plate_1 wooden_cabinet_1_top_region)
  (:init (On plate_1 main_table_plate_region) (Open wooden_cabinet_1_top_region) (On wooden_cabinet_1 main_table_plate_region))
  (:goal (And (In plate_1 wooden_cabinet_1_top_region))))";

    fn check(src: &str) -> Vec<String> {
        let p = parse(src).unwrap();
        validate(&p, &Vocab)
            .iter()
            .map(|d| {
                format!(
                    "{}:{}: {}: {}",
                    d.span.line, d.span.col, d.severity, d.message
                )
            })
            .collect()
    }

    fn check_errors(src: &str) -> Vec<String> {
        check(src)
            .into_iter()
            .filter(|d| d.contains(": error: "))
            .collect()
    }

    fn hints(src: &str) -> Vec<Option<String>> {
        validate(&parse(src).unwrap(), &Vocab)
            .into_iter()
            .filter(|d| d.is_error())
            .map(|d| d.hint)
            .collect()
    }

    #[test]
    fn good_is_clean() {
        assert_eq!(check(GOOD), Vec::<String>::new());
    }

    #[test]
    fn header_checks() {
        let src = GOOD.replace(
            "LIBERO_Tabletop_Manipulation",
            "LIBERO_Tabletop_Manipulatoin",
        );
        assert_eq!(
            check(&src),
            ["1:18: error: unknown problem class \"LIBERO_Tabletop_Manipulatoin\""]
        );
        assert_eq!(
            hints(&src),
            [Some(
                "did you mean \"libero_tabletop_manipulation\"?".into()
            )]
        );
        let src = GOOD.replace("(:domain robosuite)", "(:domain mujoco)");
        assert_eq!(
            check(&src),
            ["2:12: error: domain must be \"robosuite\", found \"mujoco\""]
        );
        let src = GOOD.replace("(:domain robosuite)", "");
        assert_eq!(check(&src), ["1:1: warning: missing (:domain robosuite)"]);
    }

    #[test]
    fn unknown_clauses() {
        let src = GOOD.replace(
            "(:domain robosuite)",
            "(:domain robosuite) (:Extra 1) (:scene_properties (:floor x))",
        );
        assert_eq!(
            check(&src),
            [
                "2:24: warning: unknown clause \":Extra\"",
                "2:35: error: unsupported non-empty clause \":scene_properties\""
            ]
        );
    }

    #[test]
    fn declaration_checks() {
        let src = GOOD.replace(
            "plate_1 - plate)",
            "plate_1 - plate plate_1 - akita_black_bowl)",
        );
        assert_eq!(
            check_errors(&src),
            ["7:29: error: duplicate instance name \"plate_1\""]
        );
        let src = GOOD.replace("plate_1 - plate)", "plate_1 - plate bowl_1 - plates)");
        assert_eq!(
            check_errors(&src),
            ["7:38: error: unknown category \"plates\""]
        );
        assert_eq!(hints(&src), [Some("did you mean \"plate\"?".into())]);
        let src = GOOD.replace("plate_1 - plate)", "plate_1 - plate plate_2 - plate)");
        assert_eq!(
            check_errors(&src),
            ["7:39: error: category \"plate\" is declared in two groups"]
        );
        let src = GOOD.replace("plate_1 - plate)", "plate_1 - plate stray)");
        assert_eq!(
            check_errors(&src),
            ["7:29: error: object \"stray\" has no category"]
        );
    }

    #[test]
    fn region_checks() {
        let src = GOOD.replace("(0 0 0.1 0.1)", "(0.2 0 0.1 0.1)");
        assert_eq!(
            check(&src),
            ["4:51: error: x_min 0.2 is greater than x_max 0.1"]
        );
        let src = GOOD.replace(" (:ranges ((0 0 0.1 0.1)))", "");
        assert_eq!(
            check(&src),
            ["4:6: error: workspace region \"main_table_plate_region\" has no :ranges"]
        );
        let src = GOOD.replace("(top_region (:target", "(topp_region (:target");
        let got = check(&src);
        assert_eq!(
            got[0],
            "5:6: error: \"wooden_cabinet\" has no site \"topp_region\""
        );
        assert_eq!(hints(&src)[0], Some("did you mean \"top_region\"?".into()));
        let src = GOOD.replace(
            "(top_region (:target wooden_cabinet_1))",
            "(x (:target ghost_1))",
        );
        let got = check(&src);
        assert_eq!(
            got[0],
            "5:17: warning: region target \"ghost_1\" is not declared"
        );
        assert_eq!(
            got[1],
            "8:29: error: unknown instance or region \"wooden_cabinet_1_top_region\""
        );
        assert_eq!(got.len(), 4);
    }

    #[test]
    fn atom_checks() {
        let src = GOOD.replace("(Open wooden", "(Opne wooden");
        assert_eq!(check(&src), ["9:48: error: unknown predicate \"Opne\""]);
        assert_eq!(hints(&src), [Some("did you mean \"open\"?".into())]);
        let src = GOOD.replace(
            "(Open wooden_cabinet_1_top_region)",
            "(Open plate_1 plate_1)",
        );
        assert_eq!(
            check(&src),
            ["9:47: error: predicate \"Open\" takes 1 argument, found 2"]
        );
        let src = GOOD.replace("(In plate_1", "(pick plate_1");
        assert_eq!(
            hints(&src),
            [Some(
                "\"pick\" exists only in RoboCerebra's goal.json, not in BDDL".into()
            )]
        );
        let src = GOOD.replace(
            "(On plate_1 main_table_plate_region)",
            "(On plate_1 main_table_plate_regoin)",
        );
        assert_eq!(
            check(&src),
            ["9:22: error: unknown instance or region \"main_table_plate_regoin\""]
        );
        let src = GOOD.replace("(:obj_of_interest plate_1", "(:obj_of_interest plate_9");
        assert_eq!(
            check(&src),
            ["8:21: error: unknown instance or region \"plate_9\""]
        );
    }

    #[test]
    fn placement_checks() {
        let src = GOOD.replace("(:init (On plate_1 main_table_plate_region)", "(:init");
        assert_eq!(
            check(&src),
            ["7:13: warning: \"plate_1\" is never placed in :init"]
        );
        let src = GOOD.replace(
            "(:init (On plate_1 main_table_plate_region)",
            "(:init (On plate_1 main_table_plate_region) (On plate_1 main_table_plate_region)",
        );
        assert_eq!(
            check(&src),
            ["9:51: warning: \"plate_1\" is placed twice in :init"]
        );
        let src = GOOD.replace(
            "(Open wooden_cabinet_1_top_region)",
            "(Open wooden_cabinet_1_top_region) (On wooden_cabinet_1_top_region plate_1)",
        );
        assert_eq!(
            check(&src),
            [
                "9:86: error: :init places region \"wooden_cabinet_1_top_region\", which is not an instance"
            ]
        );
    }

    #[test]
    fn distances() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(closest("onn", ["on", "in", "open"]), Some("on"));
        assert_eq!(edit_distance("opne", "open"), 1);
        assert_eq!(closest("zzzzzz", ["on", "in"]), None);
    }
}
