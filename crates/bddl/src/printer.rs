//! Writing a [`Problem`] back as BDDL text, in a canonical layout close to LIBERO's own files.

use std::fmt::Write;

use crate::ast::{Atom, Declaration, Goal, Ident, Number, Problem, Region, SExpr};

/// How [`print_with`] writes names.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Case {
    /// Names, predicates and words as written ([`Ident::raw`]). The default.
    #[default]
    Original,
    /// Everything lower-cased, as LIBERO sees it.
    Lower,
}

/// Options for [`print_with`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct PrintOptions {
    /// How names are written. By default, as written in the source.
    pub case: Case,
}

impl PrintOptions {
    /// Options that write names in `case`.
    #[must_use]
    pub fn case(mut self, case: Case) -> Self {
        self.case = case;
        self
    }
}

/// Prints `problem` in the canonical layout, keeping names as written.
///
/// Clauses come in a fixed order (problem, domain, requirements, language, regions, fixtures, objects,
/// obj_of_interest, init, goal, then unknown clauses in file order); comments are not kept. Keywords
/// (`define`, `:target`, ...) are written lower-case. Numbers are written as they were read. List
/// clauses are always written, even when empty.
pub fn print(problem: &Problem) -> String {
    print_with(problem, &PrintOptions::default())
}

/// Prints `problem` with `options`; see [`print()`].
pub fn print_with(problem: &Problem, options: &PrintOptions) -> String {
    let mut p = Printer {
        out: String::new(),
        case: options.case,
    };
    p.problem(problem);
    p.out
}

struct Printer {
    out: String,
    case: Case,
}

impl Printer {
    fn id<'a>(&self, ident: &'a Ident) -> std::borrow::Cow<'a, str> {
        match self.case {
            Case::Original => std::borrow::Cow::Borrowed(ident.raw.as_str()),
            Case::Lower => std::borrow::Cow::Borrowed(ident.name.as_str()),
        }
    }

    fn num<'a>(&self, n: &'a Number) -> std::borrow::Cow<'a, str> {
        match self.case {
            Case::Original => std::borrow::Cow::Borrowed(n.text.as_str()),
            Case::Lower => std::borrow::Cow::Owned(n.text.to_lowercase()),
        }
    }

    fn line(&mut self, indent: usize, text: &str) {
        for _ in 0..indent {
            self.out.push(' ');
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    fn words(&self, words: &[Ident]) -> String {
        words
            .iter()
            .map(|w| self.id(w))
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn problem(&mut self, p: &Problem) {
        let name = self.id(&p.name).into_owned();
        self.line(0, &format!("(define (problem {name})"));
        if let Some(domain) = &p.domain {
            let d = self.id(domain).into_owned();
            self.line(2, &format!("(:domain {d})"));
        }
        if let Some(req) = &p.requirements {
            let text = self.words(req);
            self.line(2, &clause_line(":requirements", &text));
        }
        if let Some(lang) = &p.language {
            let text = self.words(&lang.words);
            self.line(2, &clause_line(":language", &text));
        }

        self.line(2, "(:regions");
        for r in &p.regions {
            self.region(r);
        }
        self.line(2, ")");
        self.out.push('\n');

        self.typed_list(":fixtures", &p.fixtures);
        self.out.push('\n');
        self.typed_list(":objects", &p.objects);
        self.out.push('\n');

        self.line(2, "(:obj_of_interest");
        for name in &p.obj_of_interest {
            let n = self.id(name).into_owned();
            self.line(4, &n);
        }
        self.line(2, ")");
        self.out.push('\n');

        self.line(2, "(:init");
        for a in &p.init {
            let text = self.atom(a);
            self.line(4, &text);
        }
        self.line(2, ")");

        if let Some(goal) = &p.goal {
            self.out.push('\n');
            self.line(2, "(:goal");
            match goal {
                Goal::Atom(a) => {
                    let text = self.atom(a);
                    self.line(4, &text);
                }
                Goal::And { keyword, atoms, .. } => {
                    let kw = self.id(keyword).into_owned();
                    if atoms.len() <= 1 {
                        let inner: String =
                            atoms.iter().map(|a| format!(" {}", self.atom(a))).collect();
                        self.line(4, &format!("({kw}{inner})"));
                    } else {
                        self.line(4, &format!("({kw}"));
                        for a in atoms {
                            let text = self.atom(a);
                            self.line(6, &text);
                        }
                        self.line(4, ")");
                    }
                }
            }
            self.line(2, ")");
        }

        for clause in &p.unknown {
            self.out.push('\n');
            let mut text = format!("({}", self.id(&clause.head));
            for item in &clause.body {
                text.push(' ');
                self.sexpr(item, &mut text);
            }
            text.push(')');
            self.line(2, &text);
        }
        self.out.push('\n');
        self.line(0, ")");
    }

    fn region(&mut self, r: &Region) {
        let name = self.id(&r.name).into_owned();
        let target = self.id(&r.target).into_owned();
        self.line(4, &format!("({name}"));
        self.line(8, &format!("(:target {target})"));
        if !r.ranges.is_empty() {
            self.line(8, "(:ranges (");
            for rect in &r.ranges {
                let text = format!(
                    "({} {} {} {})",
                    self.num(&rect.x_min),
                    self.num(&rect.y_min),
                    self.num(&rect.x_max),
                    self.num(&rect.y_max)
                );
                self.line(12, &text);
            }
            self.line(10, ")");
            self.line(8, ")");
        }
        if !r.yaw_rotation.is_empty() {
            self.line(8, "(:yaw_rotation (");
            for yaw in &r.yaw_rotation {
                let text = format!("({} {})", self.num(&yaw.lo), self.num(&yaw.hi));
                self.line(12, &text);
            }
            self.line(10, ")");
            self.line(8, ")");
        }
        if let Some(rgba) = &r.rgba {
            let v = &rgba.values;
            let text = format!(
                "(:rgba ({} {} {} {}))",
                self.num(&v[0]),
                self.num(&v[1]),
                self.num(&v[2]),
                self.num(&v[3])
            );
            self.line(8, &text);
        }
        self.line(4, ")");
    }

    fn typed_list(&mut self, head: &str, groups: &[Declaration]) {
        self.line(2, &format!("({head}"));
        for g in groups {
            let mut text = self.words(&g.names);
            if let Some(c) = &g.category {
                let _ = write!(text, " - {}", self.id(c));
            }
            self.line(4, &text);
        }
        self.line(2, ")");
    }

    fn atom(&self, a: &Atom) -> String {
        let mut text = format!("({}", self.id(&a.predicate));
        for arg in &a.args {
            text.push(' ');
            text.push_str(&self.id(arg));
        }
        text.push(')');
        text
    }

    fn sexpr(&self, e: &SExpr, out: &mut String) {
        match e {
            SExpr::Atom(w) => out.push_str(&self.id(w)),
            SExpr::List(items, _) => {
                out.push('(');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    self.sexpr(item, out);
                }
                out.push(')');
            }
        }
    }
}

/// `(head words)`, or `(head)` when there are none.
fn clause_line(head: &str, words: &str) -> String {
    if words.is_empty() {
        format!("({head})")
    } else {
        format!("({head} {words})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::{Language, Rect, YawRange};
    use crate::parse;

    fn built() -> Problem {
        let mut p = Problem::new("LIBERO_Tabletop_Manipulation");
        p.language = Some(Language::new("Put the bowl on the plate"));
        let mut r = Region::new("plate_region", "main_table");
        r.ranges.push(Rect::new(-0.1, -0.2, 0.1, 0.2));
        r.yaw_rotation
            .push(YawRange::new(0.0, std::f64::consts::PI));
        p.regions.push(r);
        p.regions.push(Region::new("top_side", "wooden_cabinet_1"));
        p.fixtures
            .push(Declaration::new(["main_table"], Some("table")));
        p.fixtures.push(Declaration::new(
            ["wooden_cabinet_1"],
            Some("wooden_cabinet"),
        ));
        p.objects.push(Declaration::new(["plate_1"], Some("plate")));
        p.obj_of_interest.push(Ident::new("plate_1"));
        p.init
            .push(Atom::new("On", ["plate_1", "main_table_plate_region"]));
        p.goal = Some(Goal::and(vec![Atom::new(
            "On",
            ["plate_1", "wooden_cabinet_1_top_side"],
        )]));
        p
    }

    #[test]
    fn canonical_layout() {
        let text = print(&built());
        let expected = "\
(define (problem LIBERO_Tabletop_Manipulation)
  (:domain robosuite)
  (:language Put the bowl on the plate)
  (:regions
    (plate_region
        (:target main_table)
        (:ranges (
            (-0.1 -0.2 0.1 0.2)
          )
        )
        (:yaw_rotation (
            (0.0 3.141592653589793)
          )
        )
    )
    (top_side
        (:target wooden_cabinet_1)
    )
  )

  (:fixtures
    main_table - table
    wooden_cabinet_1 - wooden_cabinet
  )

  (:objects
    plate_1 - plate
  )

  (:obj_of_interest
    plate_1
  )

  (:init
    (On plate_1 main_table_plate_region)
  )

  (:goal
    (And (On plate_1 wooden_cabinet_1_top_side))
  )

)
";
        assert_eq!(text, expected);
        assert_eq!(parse(&text).unwrap(), built());
    }

    #[test]
    fn lower_case_and_unknown_clauses() {
        let mut p =
            parse("(define (problem A) (:Foo (X y) z) (:goal (And (On a b) (In c D))))").unwrap();
        let text = print_with(&p, &PrintOptions::default().case(Case::Lower));
        assert!(text.contains("(:foo (x y) z)"), "{text}");
        assert!(text.contains("      (in c d)\n"), "{text}");
        assert!(text.starts_with("(define (problem a)\n"), "{text}");
        assert_eq!(parse(&text).unwrap(), p);
        p.goal = None;
        assert!(!print(&p).contains(":goal"));
    }
}
