//! Checks that every span of a parsed problem points at the text it claims to.

use cerebra_bddl::{Ident, Number, Problem, SExpr, Span};

/// The 1-based line and column (in characters) of byte `offset`.
fn line_col(src: &str, offset: usize) -> (u32, u32) {
    let before = &src[..offset];
    let line = before.matches('\n').count() as u32 + 1;
    let col = before.rsplit('\n').next().unwrap_or("").chars().count() as u32 + 1;
    (line, col)
}

fn span_ok(src: &str, span: Span, what: &str) -> Result<(), String> {
    if src.get(span.start..span.end).is_none() {
        return Err(format!("{what}: span {span:?} is not inside the text"));
    }
    let (line, col) = line_col(src, span.start);
    if (line, col) != (span.line, span.col) {
        return Err(format!(
            "{what}: span {span:?} says {}:{}, offset is at {line}:{col}",
            span.line, span.col
        ));
    }
    Ok(())
}

fn ident_ok(src: &str, id: &Ident) -> Result<(), String> {
    span_ok(src, id.span, &id.raw)?;
    let text = &src[id.span.start..id.span.end];
    if text != id.raw {
        return Err(format!("ident {:?} spans {text:?}", id.raw));
    }
    if id.name != id.raw.to_lowercase() {
        return Err(format!("ident {:?} has name {:?}", id.raw, id.name));
    }
    Ok(())
}

fn number_ok(src: &str, n: &Number) -> Result<(), String> {
    span_ok(src, n.span, &n.text)?;
    let text = &src[n.span.start..n.span.end];
    if text != n.text {
        return Err(format!("number {:?} spans {text:?}", n.text));
    }
    Ok(())
}

/// A list span must start with `(` and end with `)`.
fn list_ok(src: &str, span: Span, what: &str) -> Result<(), String> {
    span_ok(src, span, what)?;
    let text = &src[span.start..span.end];
    if !(text.starts_with('(') && text.ends_with(')')) {
        return Err(format!("{what} spans {text:?}"));
    }
    Ok(())
}

fn sexpr_ok(src: &str, e: &SExpr) -> Result<(), String> {
    match e {
        SExpr::Atom(id) => ident_ok(src, id),
        SExpr::List(items, span) => {
            list_ok(src, *span, "list")?;
            items.iter().try_for_each(|i| sexpr_ok(src, i))
        }
    }
}

/// Checks every span in `p` against `src`, the text it was parsed from.
pub fn check(src: &str, p: &Problem) -> Result<(), String> {
    list_ok(src, p.span, "define")?;
    ident_ok(src, &p.name)?;
    for (kind, span) in &p.clauses {
        list_ok(src, *span, kind.head())?;
    }
    if let Some(d) = &p.domain {
        ident_ok(src, d)?;
    }
    for w in p.requirements.iter().flatten() {
        ident_ok(src, w)?;
    }
    if let Some(l) = &p.language {
        list_ok(src, l.span, "language")?;
        l.words.iter().try_for_each(|w| ident_ok(src, w))?;
    }
    for r in &p.regions {
        list_ok(src, r.span, "region")?;
        ident_ok(src, &r.name)?;
        ident_ok(src, &r.target)?;
        for rect in &r.ranges {
            list_ok(src, rect.span, "rect")?;
            for n in [&rect.x_min, &rect.y_min, &rect.x_max, &rect.y_max] {
                number_ok(src, n)?;
            }
        }
        for y in &r.yaw_rotation {
            list_ok(src, y.span, "yaw")?;
            number_ok(src, &y.lo)?;
            number_ok(src, &y.hi)?;
        }
        if let Some(c) = &r.rgba {
            list_ok(src, c.span, "rgba")?;
            c.values.iter().try_for_each(|n| number_ok(src, n))?;
        }
    }
    for g in p.fixtures.iter().chain(&p.objects) {
        span_ok(src, g.span, "declaration")?;
        g.names.iter().try_for_each(|n| ident_ok(src, n))?;
        if let Some(c) = &g.category {
            ident_ok(src, c)?;
        }
    }
    p.obj_of_interest
        .iter()
        .try_for_each(|n| ident_ok(src, n))?;
    if let Some(g) = &p.goal {
        list_ok(src, g.span(), "goal")?;
        if let cerebra_bddl::Goal::And { keyword, .. } = g {
            ident_ok(src, keyword)?;
        }
    }
    for a in p.init.iter().chain(p.goal_atoms()) {
        list_ok(src, a.span, "atom")?;
        ident_ok(src, &a.predicate)?;
        a.args.iter().try_for_each(|n| ident_ok(src, n))?;
    }
    for u in &p.unknown {
        list_ok(src, u.span, "unknown clause")?;
        ident_ok(src, &u.head)?;
        u.body.iter().try_for_each(|e| sexpr_ok(src, e))?;
    }
    Ok(())
}
