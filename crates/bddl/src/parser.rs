//! From S-expressions to a [`Problem`], following LIBERO's `robosuite_parse_problem` but stricter where
//! LIBERO would crash later or silently drop data.

use crate::ast::{
    Atom, ClauseKind, Declaration, Goal, Ident, Language, Number, Problem, Rect, Region, Rgba,
    SExpr, UnknownClause, YawRange,
};
use crate::lexer::{self, List, Sx, Word};
use crate::{ParseError, Span, number};

type Result<T> = std::result::Result<T, ParseError>;

/// Parses one BDDL problem.
///
/// Never panics. The error is the first one found, with its span, message and hint; see
/// [`ParseError`]. Parsing checks structure only; [`crate::validate`] checks meaning.
pub fn parse(src: &str) -> Result<Problem> {
    let top = lexer::read(src)?;
    let end = end_span(src);
    let mut items = top.into_iter();
    let Some(first) = items.next() else {
        return Err(ParseError::new("empty", end, "no problem found")
            .hint("a BDDL file holds one (define (problem NAME) ...) expression"));
    };
    if let Some(extra) = items.next() {
        return Err(ParseError::new(
            "extra-expression",
            extra.span(),
            "more than one top-level expression",
        )
        .hint("a BDDL file holds exactly one (define ...); move this inside it or delete it"));
    }
    let Sx::List(define) = first else {
        return Err(missing_define(first.span(), &first));
    };
    match define.items.first() {
        Some(Sx::Word(w)) if w.text.eq_ignore_ascii_case("define") => {}
        Some(other) => return Err(missing_define(other.span(), other)),
        None => return Err(missing_define(define.span, &Sx::List(define.clone()))),
    }
    parse_define(&define)
}

/// A zero-length span at the end of the text.
fn end_span(src: &str) -> Span {
    let line = src.split('\n').count() as u32;
    let last = src.rsplit('\n').next().unwrap_or("");
    Span::new(src.len(), src.len(), line, last.chars().count() as u32 + 1)
}

fn missing_define(span: Span, found: &Sx<'_>) -> ParseError {
    ParseError::new(
        "missing-define",
        span,
        format!("expected \"define\", found {}", describe(found)),
    )
    .hint("a BDDL file starts with (define (problem NAME) ...)")
}

/// How an S-expression is named in messages.
fn describe(sx: &Sx<'_>) -> String {
    match sx {
        Sx::Word(w) => format!("{:?}", w.text),
        Sx::List(_) => "a list".to_string(),
    }
}

fn word(raw: Word<'_>) -> Ident {
    Ident::spanned(raw.text, raw.span)
}

fn parse_define(define: &List<'_>) -> Result<Problem> {
    let mut problem = Problem::new("");
    problem.domain = None;
    problem.span = define.span;
    let mut seen: Vec<(ClauseKind, Span)> = Vec::new();
    for item in &define.items[1..] {
        let Sx::List(clause) = item else {
            return Err(ParseError::new(
                "expected-clause",
                item.span(),
                format!("expected a clause, found {}", describe(item)),
            )
            .hint("clauses are lists such as (:objects ...) or (:init ...)"));
        };
        let head = match clause.items.first() {
            Some(Sx::Word(w)) => *w,
            Some(other) => {
                return Err(ParseError::new(
                    "expected-clause",
                    other.span(),
                    "a clause must start with its name, found a list",
                )
                .hint("write (:name ...), e.g. (:objects ...)"));
            }
            None => {
                return Err(
                    ParseError::new("empty-clause", clause.span, "empty clause \"()\"")
                        .hint("remove it, or give it a name such as (:init ...)"),
                );
            }
        };
        let lower = head.text.to_lowercase();
        let Some(kind) = ClauseKind::from_head(&lower) else {
            problem.unknown.push(UnknownClause {
                head: word(head),
                body: clause.items[1..].iter().map(sexpr).collect(),
                span: clause.span,
            });
            continue;
        };
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == kind) {
            return Err(ParseError::new(
                "duplicate-clause",
                clause.span,
                format!("duplicate clause {:?}", kind.head()),
            )
            .hint(format!(
                "it was already given at line {}; merge the two",
                first.line
            )));
        }
        seen.push((kind, clause.span));
        let args = &clause.items[1..];
        match kind {
            ClauseKind::Problem => problem.name = single_word(clause, args, "a problem name")?,
            ClauseKind::Domain => {
                problem.domain = Some(single_word(clause, args, "a domain name")?)
            }
            ClauseKind::Requirements => {
                problem.requirements = Some(words(args, "requirement")?);
            }
            ClauseKind::Language => {
                problem.language = Some(Language {
                    words: words(args, "language word").map_err(|e| {
                        e.hint("LIBERO drops parentheses from the instruction; write plain words")
                    })?,
                    span: clause.span,
                });
            }
            ClauseKind::Regions => {
                for r in args {
                    problem.regions.push(region(r)?);
                }
            }
            ClauseKind::Fixtures => problem.fixtures = typed_list(args)?,
            ClauseKind::Objects => problem.objects = typed_list(args)?,
            ClauseKind::ObjOfInterest => problem.obj_of_interest = words(args, "name")?,
            ClauseKind::Init => {
                for a in args {
                    problem.init.push(atom(a, "an :init atom")?);
                }
            }
            ClauseKind::Goal => problem.goal = Some(goal(clause, args)?),
        }
    }
    if !seen.iter().any(|(k, _)| *k == ClauseKind::Problem) {
        let at = define.items.first().map_or(define.span, Sx::span);
        return Err(ParseError::new("missing-problem", at, "missing (problem NAME)")
            .hint("add (problem LIBERO_Kitchen_Tabletop_Manipulation) or another problem class after define"));
    }
    seen.sort_by_key(|(k, _)| *k);
    problem.clauses = seen;
    Ok(problem)
}

fn sexpr(sx: &Sx<'_>) -> SExpr {
    match sx {
        Sx::Word(w) => SExpr::Atom(word(*w)),
        Sx::List(l) => SExpr::List(l.items.iter().map(sexpr).collect(), l.span),
    }
}

/// A clause that takes exactly one word: `(problem NAME)`, `(:domain NAME)`.
fn single_word(clause: &List<'_>, args: &[Sx<'_>], what: &str) -> Result<Ident> {
    match args {
        [Sx::Word(w)] => Ok(word(*w)),
        [] => Err(ParseError::new(
            "expected-word",
            clause.span,
            format!("expected {what}, found nothing"),
        )
        .hint(format!("write {what} after the clause name"))),
        [Sx::List(l)] => Err(ParseError::new(
            "expected-word",
            l.span,
            format!("expected {what}, found a list"),
        )
        .hint(format!("write {what} without parentheses"))),
        [_, extra, ..] => Err(ParseError::new(
            "unexpected-item",
            extra.span(),
            format!("expected one word, found another: {}", describe(extra)),
        )
        .hint(format!("this clause takes only {what}"))),
    }
}

/// Words only; `what` names one item in messages.
fn words(args: &[Sx<'_>], what: &str) -> Result<Vec<Ident>> {
    args.iter()
        .map(|a| match a {
            Sx::Word(w) => Ok(word(*w)),
            Sx::List(l) => Err(ParseError::new(
                "unexpected-list",
                l.span,
                format!("expected a {what}, found a list"),
            )
            .hint("this clause holds plain words; remove the parentheses")),
        })
        .collect()
}

/// A PDDL typed list: `a b - category c - category2 trailing...`.
fn typed_list(args: &[Sx<'_>]) -> Result<Vec<Declaration>> {
    let mut groups = Vec::new();
    let mut names: Vec<Ident> = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let w = match &args[i] {
            Sx::Word(w) => *w,
            Sx::List(l) => {
                return Err(ParseError::new(
                    "unexpected-list",
                    l.span,
                    "expected a name or \"-\", found a list",
                )
                .hint("declare instances as `name - category`, one group after another"));
            }
        };
        if w.text != "-" {
            names.push(word(w));
            i += 1;
            continue;
        }
        let category = match args.get(i + 1) {
            Some(Sx::Word(c)) if c.text != "-" => word(*c),
            Some(other) => {
                return Err(ParseError::new(
                    "missing-type",
                    w.span,
                    format!("\"-\" with no type, found {}", describe(other)),
                )
                .hint("write `name - category`, e.g. `plate_1 - plate`"));
            }
            None => {
                return Err(
                    ParseError::new("missing-type", w.span, "\"-\" with no type")
                        .hint("write `name - category`, e.g. `plate_1 - plate`"),
                );
            }
        };
        let Some(first) = names.first() else {
            return Err(ParseError::new(
                "missing-names",
                w.span,
                format!("type {:?} has no names before it", category.raw),
            )
            .hint("write `name - category`, e.g. `plate_1 - plate`"));
        };
        let span = first.span.to(category.span);
        groups.push(Declaration {
            names: std::mem::take(&mut names),
            category: Some(category),
            span,
        });
        i += 2;
    }
    if let (Some(first), Some(last)) = (names.first(), names.last()) {
        let span = first.span.to(last.span);
        groups.push(Declaration {
            names,
            category: None,
            span,
        });
    }
    Ok(groups)
}

/// `(Pred arg...)`.
fn atom(sx: &Sx<'_>, what: &str) -> Result<Atom> {
    let Sx::List(list) = sx else {
        return Err(ParseError::new(
            "expected-atom",
            sx.span(),
            format!("expected {what} such as (On a b), found {}", describe(sx)),
        )
        .hint("wrap the predicate and its arguments in parentheses"));
    };
    let Some((head, rest)) = list.items.split_first() else {
        return Err(
            ParseError::new("empty-atom", list.span, "empty atom \"()\"").hint(
                "an atom is (predicate argument...), e.g. (On plate_1 main_table_plate_region)",
            ),
        );
    };
    let Sx::Word(pred) = head else {
        return Err(ParseError::new(
            "expected-atom",
            head.span(),
            "an atom must start with a predicate name, found a list",
        )
        .hint("LIBERO atoms are flat: (predicate argument...)"));
    };
    let args = rest
        .iter()
        .map(|a| match a {
            Sx::Word(w) => Ok(word(*w)),
            Sx::List(l) => Err(ParseError::new(
                "nested-atom",
                l.span,
                format!("argument of {:?} is a list", pred.text),
            )
            .hint("LIBERO atoms take only names: (predicate name...); there is no not/or/forall")),
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Atom {
        predicate: word(*pred),
        args,
        span: list.span,
    })
}

/// `(:goal (And atom...))` or `(:goal atom)`.
fn goal(clause: &List<'_>, args: &[Sx<'_>]) -> Result<Goal> {
    let expr = match args {
        [one] => one,
        [] => {
            return Err(ParseError::new("empty-goal", clause.span, "empty goal")
                .hint("write (:goal (And (On a b) ...))"));
        }
        [_, extra, ..] => {
            return Err(ParseError::new(
                "extra-goal",
                extra.span(),
                "a goal takes one expression, found another",
            )
            .hint("LIBERO reads only the first; join them with (And ...)"));
        }
    };
    let Sx::List(list) = expr else {
        return Err(atom(expr, "a goal").unwrap_err());
    };
    match list.items.first() {
        Some(Sx::Word(w)) if w.text.eq_ignore_ascii_case("and") => {
            let atoms = list.items[1..]
                .iter()
                .map(|a| atom(a, "a conjunct"))
                .collect::<Result<Vec<_>>>()?;
            Ok(Goal::And {
                keyword: word(*w),
                atoms,
                span: list.span,
            })
        }
        Some(Sx::Word(w))
            if ["or", "not", "imply", "forall", "exists", "when"]
                .contains(&w.text.to_lowercase().as_str()) =>
        {
            Err(ParseError::new(
                "unsupported-connective",
                w.span,
                format!("unsupported goal connective {:?}", w.text),
            )
            .hint("LIBERO goals are conjunctions of atoms only: (And (P a) (Q b))"))
        }
        _ => Ok(Goal::Atom(atom(expr, "a goal")?)),
    }
}

/// `(name (:target T) (:ranges ...) (:yaw_rotation ...) (:rgba ...))`.
fn region(sx: &Sx<'_>) -> Result<Region> {
    let hint = "a region is (name (:target instance) (:ranges ((x_min y_min x_max y_max))) ...)";
    let Sx::List(list) = sx else {
        return Err(ParseError::new(
            "expected-region",
            sx.span(),
            format!("expected a region, found {}", describe(sx)),
        )
        .hint(hint));
    };
    let (name, attrs) = match list.items.split_first() {
        Some((Sx::Word(w), rest)) => (word(*w), rest),
        Some((other, _)) => {
            return Err(ParseError::new(
                "expected-region",
                other.span(),
                "a region must start with its name, found a list",
            )
            .hint(hint));
        }
        None => {
            return Err(
                ParseError::new("expected-region", list.span, "empty region \"()\"").hint(hint),
            );
        }
    };
    let mut target: Option<Ident> = None;
    let mut ranges: Option<Vec<Rect>> = None;
    let mut yaw: Option<Vec<YawRange>> = None;
    let mut rgba: Option<Rgba> = None;
    for attr in attrs {
        let attr_list = match attr {
            Sx::List(l) => l,
            Sx::Word(w) => {
                return Err(ParseError::new(
                    "expected-attribute",
                    w.span,
                    format!("expected a region attribute, found {:?}", w.text),
                )
                .hint("region attributes are lists: (:target name), (:ranges (...))"));
            }
        };
        let (key, values) = match attr_list.items.split_first() {
            Some((Sx::Word(k), rest)) => (*k, rest),
            _ => {
                return Err(ParseError::new(
                    "expected-attribute",
                    attr_list.span,
                    "expected a region attribute such as (:target name)",
                )
                .hint(hint));
            }
        };
        let lower = key.text.to_lowercase();
        let duplicate = match lower.as_str() {
            ":target" => target.is_some(),
            ":ranges" => ranges.is_some(),
            ":yaw_rotation" => yaw.is_some(),
            ":rgba" => rgba.is_some(),
            _ => {
                return Err(ParseError::new(
                    "unknown-attribute",
                    key.span,
                    format!("unknown region attribute {:?}", key.text),
                )
                .hint("LIBERO accepts only :target, :ranges, :yaw_rotation and :rgba"));
            }
        };
        if duplicate {
            return Err(ParseError::new(
                "duplicate-attribute",
                key.span,
                format!("duplicate region attribute {:?}", key.text),
            )
            .hint("give each attribute once"));
        }
        match lower.as_str() {
            ":target" => target = Some(single_word(attr_list, values, "a target name")?),
            ":ranges" => {
                let rows = one_list(attr_list, values, ":ranges", "((x_min y_min x_max y_max))")?;
                ranges = Some(
                    rows.iter()
                        .map(|r| {
                            let (v, span) =
                                numbers::<4>(r, "a range", "x_min y_min x_max y_max", false)?;
                            let [x_min, y_min, x_max, y_max] = v;
                            Ok(Rect {
                                x_min,
                                y_min,
                                x_max,
                                y_max,
                                span,
                            })
                        })
                        .collect::<Result<_>>()?,
                );
            }
            ":yaw_rotation" => {
                let rows = one_list(attr_list, values, ":yaw_rotation", "((lo hi))")?;
                yaw = Some(
                    rows.iter()
                        .map(|r| {
                            let (v, span) = numbers::<2>(r, "a yaw rotation", "lo hi", true)?;
                            let [lo, hi] = v;
                            Ok(YawRange { lo, hi, span })
                        })
                        .collect::<Result<_>>()?,
                );
            }
            _ => {
                let list = match values {
                    [one] => one,
                    _ => {
                        return Err(ParseError::new(
                            "bad-rgba",
                            attr_list.span,
                            "expected one (r g b a) list in :rgba",
                        )
                        .hint("write (:rgba (r g b a)), e.g. (:rgba (0 0 1 0.3))"));
                    }
                };
                let (values, span) = numbers::<4>(list, "an rgba colour", "r g b a", false)?;
                rgba = Some(Rgba { values, span });
            }
        }
    }
    let Some(target) = target else {
        return Err(ParseError::new(
            "missing-target",
            list.span,
            format!("region {:?} has no :target", name.raw),
        )
        .hint("add (:target workspace_or_instance), e.g. (:target main_table)"));
    };
    Ok(Region {
        name,
        target,
        ranges: ranges.unwrap_or_default(),
        yaw_rotation: yaw.unwrap_or_default(),
        rgba,
        span: list.span,
    })
}

/// The single list argument of `:ranges` / `:yaw_rotation`, as its rows.
fn one_list<'s, 'a>(
    attr: &List<'a>,
    values: &'s [Sx<'a>],
    name: &str,
    shape: &str,
) -> Result<&'s [Sx<'a>]> {
    match values {
        [Sx::List(l)] => Ok(&l.items),
        [] => Err(
            ParseError::new("bad-attribute", attr.span, format!("{name} has no values"))
                .hint(format!("write ({name} {shape})")),
        ),
        [Sx::Word(w), ..] => Err(ParseError::new(
            "bad-attribute",
            w.span,
            format!("{name} expects a list of lists, found {:?}", w.text),
        )
        .hint(format!(
            "wrap each entry in its own parentheses: ({name} {shape})"
        ))),
        [_, extra, ..] => Err(ParseError::new(
            "bad-attribute",
            extra.span(),
            format!("{name} expects one list of entries, found another list"),
        )
        .hint(format!("put all entries inside one list: ({name} {shape})"))),
    }
}

/// A list of exactly `N` numbers; expressions are allowed only where LIBERO `eval`s them.
fn numbers<const N: usize>(
    sx: &Sx<'_>,
    what: &str,
    shape: &str,
    expressions: bool,
) -> Result<([Number; N], Span)> {
    let list = match sx {
        Sx::List(l) => l,
        Sx::Word(w) => {
            return Err(ParseError::new(
                "bad-shape",
                w.span,
                format!("{what} must be a list of {N} numbers, found {:?}", w.text),
            )
            .hint(format!("write ({shape}) in its own parentheses")));
        }
    };
    if list.items.len() != N {
        return Err(ParseError::new(
            "bad-shape",
            list.span,
            format!(
                "{what} needs {N} numbers ({shape}), found {}",
                list.items.len()
            ),
        )
        .hint(format!("write ({shape})")));
    }
    let mut out: Vec<Number> = Vec::with_capacity(N);
    for item in &list.items {
        let w = match item {
            Sx::Word(w) => *w,
            Sx::List(l) => {
                return Err(ParseError::new(
                    "bad-number",
                    l.span,
                    format!("expected a number in {what}, found a list"),
                ));
            }
        };
        let value = if expressions {
            number::expression(w.text)
        } else {
            number::literal(w.text).map_err(|e| {
                if number::expression(w.text).is_ok() {
                    format!("{e}: only :yaw_rotation accepts expressions")
                } else {
                    e
                }
            })
        };
        match value {
            Ok(value) => out.push(Number {
                value,
                text: w.text.to_string(),
                span: w.span,
            }),
            Err(message) => {
                let hint = if expressions {
                    "write a decimal number or an expression of pi such as -pi/2"
                } else {
                    "LIBERO reads this with float(); write a plain decimal such as 0.25"
                };
                return Err(ParseError::new("bad-number", w.span, message).hint(hint));
            }
        }
    }
    let values: [Number; N] = out
        .try_into()
        .map_err(|_| ParseError::new("internal", list.span, "internal parser error"))?;
    Ok((values, list.span))
}

#[cfg(test)]
mod tests {
    use super::*;

    const KITCHEN: &str = "\
(define (problem LIBERO_Kitchen_Tabletop_Manipulation)
  (:domain robosuite)
  (:language put the Ketchup in the top drawer)
    (:regions
      (ketchup_init_region
          (:target kitchen_table)
          (:ranges (
              (-0.125 -0.125 -0.07500000000000001 -0.07500000000000001)
            )
          )
          (:yaw_rotation (
              (-pi/2 pi)
            )
          )
      )
      (top_region
          (:target white_cabinet_1)
      )
    )
  (:fixtures
    kitchen_table - kitchen_table
    white_cabinet_1 - white_cabinet
  )
  (:objects
    ketchup_1 ketchup_2 - ketchup
  )
  (:obj_of_interest
    ketchup_1
  )
  (:init
    (On ketchup_1 kitchen_table_ketchup_init_region)
    (Open white_cabinet_1_top_region)
  )
  (:goal
    (And (In ketchup_1 white_cabinet_1_top_region))
  )
)
";

    #[test]
    fn parses_a_libero_file() {
        let p = parse(KITCHEN).unwrap();
        assert_eq!(p.name.name, "libero_kitchen_tabletop_manipulation");
        assert_eq!(p.name.raw, "LIBERO_Kitchen_Tabletop_Manipulation");
        assert_eq!(p.name.span, Span::new(17, 53, 1, 18));
        assert_eq!(p.domain.as_ref().map(|d| d.as_str()), Some("robosuite"));
        assert_eq!(p.language_original(), "put the Ketchup in the top drawer");
        assert_eq!(p.regions.len(), 2);
        let r = &p.regions[0];
        assert_eq!(r.key(), "kitchen_table_ketchup_init_region");
        assert_eq!(r.ranges[0].x_max.value, -0.07500000000000001);
        assert_eq!(r.yaw_rotation[0].lo.value, -std::f64::consts::FRAC_PI_2);
        assert_eq!(r.yaw_rotation[0].lo.text, "-pi/2");
        assert_eq!((r.span.line, r.span.col), (5, 7));
        let objects: Vec<_> = p.objects().map(|o| o.name.name.clone()).collect();
        assert_eq!(objects, ["ketchup_1", "ketchup_2"]);
        assert_eq!(p.init.len(), 2);
        assert_eq!(p.init[0].predicate.name, "on");
        assert_eq!((p.init[0].span.line, p.init[0].span.col), (31, 5));
        assert_eq!(p.goal_atoms()[0].args[1].name, "white_cabinet_1_top_region");
        assert!(p.clause_span(ClauseKind::Goal).is_some());
        assert!(p.clause_span(ClauseKind::Requirements).is_none());
    }

    fn err(src: &str) -> (u32, u32, String) {
        let e = parse(src).unwrap_err();
        (e.span.line, e.span.col, e.message)
    }

    #[test]
    fn structure_errors() {
        assert_eq!(err(""), (1, 1, "no problem found".into()));
        assert_eq!(
            err("(problem x)").2,
            "expected \"define\", found \"problem\""
        );
        assert_eq!(err("(define (problem x)) (x)").0, 1);
        assert_eq!(
            err("(define (problem x)) (x)").2,
            "more than one top-level expression"
        );
        assert_eq!(
            err("(define (:domain robosuite))").2,
            "missing (problem NAME)"
        );
        assert_eq!(
            err("(define (problem a)\n (:init) (:init))"),
            (2, 10, "duplicate clause \":init\"".into())
        );
        assert_eq!(
            err("(define (problem a) foo)").2,
            "expected a clause, found \"foo\""
        );
        assert_eq!(err("(define (problem a) ())").2, "empty clause \"()\"");
    }

    #[test]
    fn typed_list_errors() {
        assert_eq!(
            err("(define (problem a)\n (:objects a -))"),
            (2, 14, "\"-\" with no type".into())
        );
        assert_eq!(
            err("(define (problem a) (:objects - plate))").2,
            "type \"plate\" has no names before it"
        );
        assert_eq!(
            err("(define (problem a) (:objects a - - b))").2,
            "\"-\" with no type, found \"-\""
        );
        let p = parse("(define (problem a) (:objects a b - plate c))").unwrap();
        assert_eq!(p.objects.len(), 2);
        assert_eq!(p.objects().nth(2).map(|i| i.category), Some("object"));
        assert_eq!(p.objects[0].span, Span::new(30, 41, 1, 31));
    }

    #[test]
    fn region_errors() {
        let wrap = |r: &str| format!("(define (problem a)\n (:regions\n  {r}))");
        assert_eq!(
            err(&wrap("(r (:target t) (:size 1))")),
            (3, 19, "unknown region attribute \":size\"".into())
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:ranges ((1 2 3))))")).2,
            "a range needs 4 numbers (x_min y_min x_max y_max), found 3"
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:ranges (1 2 3 4)))")).2,
            "a range must be a list of 4 numbers, found \"1\""
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:ranges ((1 2 x 4))))")),
            (3, 33, "bad number \"x\"".into())
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:ranges ((1 2 pi 4))))")).2,
            "bad number \"pi\": only :yaw_rotation accepts expressions"
        );
        assert_eq!(
            err(&wrap("(r (:ranges ((1 2 3 4))))")).2,
            "region \"r\" has no :target"
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:target u))")).2,
            "duplicate region attribute \":target\""
        );
        assert_eq!(
            err(&wrap("(r (:target t) (:rgba (1 1 1)))")).2,
            "an rgba colour needs 4 numbers (r g b a), found 3"
        );
        let p = parse(&wrap(
            "(r (:target t) (:rgba (1 0 0 0.5)) (:yaw_rotation ((0 pi) (1 2))))",
        ))
        .unwrap();
        assert_eq!(
            p.regions[0].rgba.as_ref().map(|c| c.values[3].value),
            Some(0.5)
        );
        assert_eq!(p.regions[0].yaw_rotation.len(), 2);
    }

    #[test]
    fn goal_forms() {
        let p = parse("(define (problem a) (:goal (On a b)))").unwrap();
        assert!(matches!(p.goal, Some(Goal::Atom(_))));
        let p = parse("(define (problem a) (:goal (AND)))").unwrap();
        assert!(p.goal_atoms().is_empty());
        assert_eq!(
            err("(define (problem a) (:goal (or (on a b))))").2,
            "unsupported goal connective \"or\""
        );
        assert_eq!(
            err("(define (problem a) (:goal (and (not (on a b)))))").2,
            "argument of \"not\" is a list"
        );
        assert_eq!(
            err("(define (problem a) (:goal (on a b) (on c d)))").2,
            "a goal takes one expression, found another"
        );
        assert_eq!(
            err("(define (problem a) (:init on))").2,
            "expected an :init atom such as (On a b), found \"on\""
        );
    }

    #[test]
    fn unknown_clauses_are_kept() {
        let p = parse("(define (problem a) (:scene_properties (floor wood) x))").unwrap();
        assert_eq!(p.unknown.len(), 1);
        assert_eq!(p.unknown[0].head.name, ":scene_properties");
        assert_eq!(p.unknown[0].body.len(), 2);
    }
}
