//! Property tests: random problems survive print → parse, and no input makes the parser panic.

use cerebra_bddl::{
    Atom, Declaration, Goal, Ident, Language, Number, Problem, Rect, Region, Rgba, SExpr, Span,
    UnknownClause, YawRange, parse, print, validate,
};
use proptest::prelude::*;

use crate::{spans, vocab::TestVocab};

fn ident() -> impl Strategy<Value = Ident> {
    "[a-zA-Z_][a-zA-Z0-9_]{0,10}".prop_map(Ident::new)
}

/// Any word a BDDL token may hold, including odd punctuation and non-ASCII letters.
fn word() -> impl Strategy<Value = Ident> {
    "[a-zA-Z0-9_.,:'!?é-]{1,8}".prop_map(Ident::new)
}

fn number() -> impl Strategy<Value = Number> {
    prop_oneof![
        (-2.0f64..2.0).prop_map(Number::new),
        any::<f64>()
            .prop_filter("finite", |v| v.is_finite())
            .prop_map(Number::new),
        Just(Number::new(0.0)),
        Just(Number::new(-0.0)),
        Just(Number::new(-0.07500000000000001)),
    ]
}

/// Yaw values may be expressions.
fn yaw_number() -> impl Strategy<Value = Number> {
    use std::f64::consts::PI;
    let expr = |text: &str, value: f64| Number {
        value,
        text: text.into(),
        span: Span::default(),
    };
    prop_oneof![
        number(),
        Just(expr("pi", PI)),
        Just(expr("-pi/2", -PI / 2.0)),
        Just(expr("2*pi/3", 2.0 * PI / 3.0)),
        Just(expr("PI", PI)),
        Just(expr("2.6614", 2.6614)),
    ]
}

fn region() -> impl Strategy<Value = Region> {
    (
        ident(),
        ident(),
        prop::collection::vec((number(), number(), number(), number()), 0..3),
        prop::collection::vec((yaw_number(), yaw_number()), 0..3),
        prop::option::of((number(), number(), number(), number())),
    )
        .prop_map(|(name, target, ranges, yaw, rgba)| Region {
            name,
            target,
            ranges: ranges
                .into_iter()
                .map(|(a, b, c, d)| Rect {
                    x_min: a,
                    y_min: b,
                    x_max: c,
                    y_max: d,
                    span: Span::default(),
                })
                .collect(),
            yaw_rotation: yaw
                .into_iter()
                .map(|(lo, hi)| YawRange {
                    lo,
                    hi,
                    span: Span::default(),
                })
                .collect(),
            rgba: rgba.map(|(a, b, c, d)| Rgba {
                values: [a, b, c, d],
                span: Span::default(),
            }),
            span: Span::default(),
        })
}

fn declarations() -> impl Strategy<Value = Vec<Declaration>> {
    (
        prop::collection::vec((prop::collection::vec(ident(), 1..4), ident()), 0..4),
        prop::collection::vec(ident(), 0..3),
    )
        .prop_map(|(groups, untyped)| {
            let mut out: Vec<Declaration> = groups
                .into_iter()
                .map(|(names, category)| Declaration {
                    names,
                    category: Some(category),
                    span: Span::default(),
                })
                .collect();
            if !untyped.is_empty() {
                out.push(Declaration {
                    names: untyped,
                    category: None,
                    span: Span::default(),
                });
            }
            out
        })
}

fn atom() -> impl Strategy<Value = Atom> {
    (ident(), prop::collection::vec(ident(), 0..4)).prop_map(|(predicate, args)| Atom {
        predicate,
        args,
        span: Span::default(),
    })
}

const CONNECTIVES: [&str; 7] = ["and", "or", "not", "imply", "forall", "exists", "when"];

fn goal() -> impl Strategy<Value = Option<Goal>> {
    prop_oneof![
        Just(None),
        (
            prop_oneof![Just("And"), Just("and"), Just("AND")],
            prop::collection::vec(atom(), 0..4)
        )
            .prop_map(|(kw, atoms)| Some(Goal::And {
                keyword: Ident::new(kw),
                atoms,
                span: Span::default(),
            })),
        atom()
            .prop_filter("not a connective", |a| !CONNECTIVES
                .contains(&a.predicate.name.as_str()))
            .prop_map(|a| Some(Goal::Atom(a))),
    ]
}

fn sexpr() -> impl Strategy<Value = SExpr> {
    let leaf = word().prop_map(SExpr::Atom);
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop::collection::vec(inner, 0..4).prop_map(|items| SExpr::List(items, Span::default()))
    })
}

fn unknown() -> impl Strategy<Value = UnknownClause> {
    ("x[a-z_]{0,6}", prop::collection::vec(sexpr(), 0..3)).prop_map(|(head, body)| UnknownClause {
        head: Ident::new(format!(":{head}")),
        body,
        span: Span::default(),
    })
}

prop_compose! {
    fn problem()(
        name in ident(),
        domain in prop::option::of(ident()),
        requirements in prop::option::of(prop::collection::vec(word(), 0..3)),
        language in prop::option::of(prop::collection::vec(word(), 0..6)),
        regions in prop::collection::vec(region(), 0..4),
        fixtures in declarations(),
        objects in declarations(),
        obj_of_interest in prop::collection::vec(ident(), 0..3),
        init in prop::collection::vec(atom(), 0..5),
        goal in goal(),
        unknown in prop::collection::vec(unknown(), 0..2),
    ) -> Problem {
        let mut p = Problem::new("x");
        p.name = name;
        p.domain = domain;
        p.requirements = requirements;
        p.language = language.map(|words| Language { words, span: Span::default() });
        p.regions = regions;
        p.fixtures = fixtures;
        p.objects = objects;
        p.obj_of_interest = obj_of_interest;
        p.init = init;
        p.goal = goal;
        p.unknown = unknown;
        p
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn print_parse_round_trips(p in problem()) {
        let text = print(&p);
        let again = parse(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&again, &p);
        // Spelling survives too: printing again gives the same text.
        prop_assert_eq!(print(&again), text.clone());
        spans::check(&text, &again).map_err(TestCaseError::fail)?;
        let _ = validate(&again, &TestVocab);
    }
}

/// Tokens that BDDL files are made of, to build plausible garbage.
const TOKENS: &[&str] = &[
    "(",
    "(",
    "(",
    ")",
    ")",
    ")",
    "define",
    "problem",
    ":domain",
    "robosuite",
    ":language",
    ":regions",
    ":target",
    ":ranges",
    ":yaw_rotation",
    ":rgba",
    ":fixtures",
    ":objects",
    ":obj_of_interest",
    ":init",
    ":goal",
    "And",
    "or",
    "not",
    "On",
    "In",
    "Open",
    "-",
    "- ",
    "plate_1",
    "main_table",
    "main_table_plate_region",
    "table",
    "plate",
    "0.1",
    "-pi/2",
    "1e999",
    "1/0",
    "x",
    ";",
    "; c\n",
    "\n",
    " ",
    "\t",
    "é",
    "\u{0}",
    "LIBERO_Tabletop_Manipulation",
    "(:ranges ((",
    "))",
];

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(TOKENS), 0..120)
        .prop_map(|toks| toks.iter().map(|t| format!("{t} ")).collect())
}

/// Parses `src` and, when it parses, checks that printing round-trips.
fn no_panic(src: &str) -> Result<(), TestCaseError> {
    if let Ok(p) = parse(src) {
        spans::check(src, &p).map_err(TestCaseError::fail)?;
        let text = print(&p);
        let again = parse(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(&again, &p);
        let _ = validate(&p, &TestVocab);
    }
    Ok(())
}

const SAMPLE: &str = "(define (problem LIBERO_Tabletop_Manipulation)
  (:domain robosuite)
  (:language Put the bowl on the plate)
  (:regions (bowl_region (:target main_table) (:ranges ((-0.1 -0.1 0.0 0.0))) (:yaw_rotation ((0 pi)))))
  (:fixtures main_table - table)
  (:objects bowl_1 - akita_black_bowl plate_1 - plate)
  (:obj_of_interest bowl_1)
  (:init (On bowl_1 main_table_bowl_region))
  (:goal (And (On bowl_1 plate_1))))";

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn any_text_never_panics(src in "\\PC*") {
        no_panic(&src)?;
    }

    #[test]
    fn token_soup_never_panics(src in soup()) {
        no_panic(&src)?;
    }

    #[test]
    fn wrapped_soup_never_panics(src in soup()) {
        no_panic(&format!("(define (problem p) {src})"))?;
    }

    #[test]
    fn mutated_files_never_panic(cuts in prop::collection::vec((0usize..SAMPLE.len(), 0usize..4, prop::sample::select(TOKENS)), 1..6)) {
        let mut src = SAMPLE.to_string();
        for (at, len, insert) in cuts {
            let mut at = at.min(src.len());
            while !src.is_char_boundary(at) {
                at -= 1;
            }
            let mut end = (at + len).min(src.len());
            while !src.is_char_boundary(end) {
                end -= 1;
            }
            src.replace_range(at..end.max(at), insert);
        }
        no_panic(&src)?;
    }
}
