//! The parts of a LIBERO BDDL problem that scene building needs.
//!
//! This is a small reader of LIBERO's BDDL with LIBERO's own semantics (the file is
//! lower-cased, `;` starts a comment, clause order does not matter). The full parser with
//! spans and diagnostics is `cerebra-bddl`; this reader only feeds the MJCF builder.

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
pub struct TaskSpec {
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

#[derive(Debug, Clone)]
enum Sx {
    Atom(String),
    List(Vec<Sx>),
}

impl Sx {
    fn atom(&self) -> Option<&str> {
        match self {
            Sx::Atom(a) => Some(a),
            Sx::List(_) => None,
        }
    }
    fn list(&self) -> &[Sx] {
        match self {
            Sx::List(l) => l,
            Sx::Atom(_) => &[],
        }
    }
}

fn tokenize(src: &str) -> Vec<String> {
    let mut toks = Vec::new();
    for line in src.lines() {
        let line = line.split(';').next().unwrap_or("").to_lowercase();
        let mut cur = String::new();
        for ch in line.chars() {
            if ch == '(' || ch == ')' || ch.is_whitespace() {
                if !cur.is_empty() {
                    toks.push(std::mem::take(&mut cur));
                }
                if !ch.is_whitespace() {
                    toks.push(ch.to_string());
                }
            } else {
                cur.push(ch);
            }
        }
        if !cur.is_empty() {
            toks.push(cur);
        }
    }
    toks
}

fn build(toks: &[String], i: &mut usize, origin: &str) -> Result<Sx, SceneError> {
    let bad = |m: &str| SceneError::Bddl {
        path: origin.to_string(),
        message: m.to_string(),
    };
    let t = toks.get(*i).ok_or_else(|| bad("unexpected end of file"))?;
    *i += 1;
    if t == "(" {
        let mut items = Vec::new();
        loop {
            match toks.get(*i).map(String::as_str) {
                None => return Err(bad("unbalanced parentheses")),
                Some(")") => {
                    *i += 1;
                    return Ok(Sx::List(items));
                }
                Some(_) => items.push(build(toks, i, origin)?),
            }
        }
    } else if t == ")" {
        Err(bad("unexpected ')'"))
    } else {
        Ok(Sx::Atom(t.clone()))
    }
}

fn eval_number(s: &str) -> Option<f64> {
    // LIBERO evaluates these tokens with Python's eval and `pi` defined.
    let s = s.trim();
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    let pi = std::f64::consts::PI;
    if s == "pi" {
        return Some(pi);
    }
    if s == "-pi" {
        return Some(-pi);
    }
    if let Some((a, b)) = s.split_once('/') {
        return Some(eval_number(a)? / eval_number(b)?);
    }
    if let Some((a, b)) = s.split_once('*') {
        return Some(eval_number(a)? * eval_number(b)?);
    }
    None
}

fn typed_list(items: &[Sx], default: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut pending: Vec<String> = Vec::new();
    let mut k = 0;
    while k < items.len() {
        let a = items[k].atom().unwrap_or("");
        if a == "-" {
            let cat = items.get(k + 1).and_then(Sx::atom).unwrap_or(default);
            for n in pending.drain(..) {
                out.push((n, cat.to_string()));
            }
            k += 2;
        } else {
            pending.push(a.to_string());
            k += 1;
        }
    }
    for n in pending {
        out.push((n, default.to_string()));
    }
    out
}

fn atoms(items: &[Sx]) -> Vec<Vec<String>> {
    items
        .iter()
        .map(|a| {
            a.list()
                .iter()
                .filter_map(|x| x.atom().map(str::to_string))
                .collect()
        })
        .collect()
}

impl TaskSpec {
    /// Reads a BDDL problem from text; `origin` names it in errors.
    pub fn parse(src: &str, origin: &str) -> Result<TaskSpec, SceneError> {
        let toks = tokenize(src);
        let mut i = 0;
        let top = build(&toks, &mut i, origin)?;
        let bad = |m: String| SceneError::Bddl {
            path: origin.to_string(),
            message: m,
        };
        let items = top.list();
        if items.first().and_then(Sx::atom) != Some("define") {
            return Err(bad("top level must be (define …)".into()));
        }
        let mut spec = TaskSpec::default();
        for clause in &items[1..] {
            let l = clause.list();
            let Some(head) = l.first().and_then(Sx::atom) else {
                continue;
            };
            match head {
                "problem" => {
                    spec.problem = l.get(1).and_then(Sx::atom).unwrap_or("").to_string();
                }
                ":language" => {
                    spec.language = l[1..]
                        .iter()
                        .filter_map(Sx::atom)
                        .collect::<Vec<_>>()
                        .join(" ");
                }
                ":fixtures" => spec.fixtures = typed_list(&l[1..], "fixture"),
                ":objects" => spec.objects = typed_list(&l[1..], "object"),
                ":init" => spec.init = atoms(&l[1..]),
                ":goal" => {
                    let g = l.get(1).map(Sx::list).unwrap_or(&[]);
                    if g.first().and_then(Sx::atom) == Some("and") {
                        spec.goal = atoms(&g[1..]);
                    } else if !g.is_empty() {
                        spec.goal = atoms(std::slice::from_ref(&l[1]));
                    }
                }
                ":regions" => {
                    for r in &l[1..] {
                        let rl = r.list();
                        let name = rl.first().and_then(Sx::atom).unwrap_or("").to_string();
                        let mut reg = RegionSpec {
                            name,
                            target: String::new(),
                            ranges: Vec::new(),
                            yaw_rotation: vec![[0.0, 0.0]],
                            rgba: [0.0, 0.0, 1.0, 0.0],
                        };
                        for attr in &rl[1..] {
                            let al = attr.list();
                            let key = al.first().and_then(Sx::atom).unwrap_or("");
                            let nums = |x: &Sx| -> Vec<f64> {
                                x.list()
                                    .iter()
                                    .filter_map(|t| t.atom().and_then(eval_number))
                                    .collect()
                            };
                            match key {
                                ":target" => {
                                    reg.target =
                                        al.get(1).and_then(Sx::atom).unwrap_or("").to_string()
                                }
                                ":ranges" => {
                                    for rect in al.get(1).map(Sx::list).unwrap_or(&[]) {
                                        let v = nums(rect);
                                        if v.len() == 4 {
                                            reg.ranges.push([v[0], v[1], v[2], v[3]]);
                                        }
                                    }
                                }
                                ":yaw_rotation" => {
                                    reg.yaw_rotation.clear();
                                    for pair in al.get(1).map(Sx::list).unwrap_or(&[]) {
                                        let v = nums(pair);
                                        if v.len() == 2 {
                                            reg.yaw_rotation.push([v[0], v[1]]);
                                        }
                                    }
                                }
                                ":rgba" => {
                                    let v = al.get(1).map(nums).unwrap_or_default();
                                    if v.len() == 4 {
                                        reg.rgba = [v[0], v[1], v[2], v[3]];
                                    }
                                }
                                _ => {}
                            }
                        }
                        spec.regions.push(reg);
                    }
                }
                _ => {}
            }
        }
        if spec.problem.is_empty() {
            return Err(bad("missing (problem NAME)".into()));
        }
        Ok(spec)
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
