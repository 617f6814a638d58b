//! Shared helpers: the installation and catalog, loaded once, and a tiny BDDL token scanner.

use std::sync::OnceLock;

use cerebra_assets::{Catalog, Install, SETUP_HINT};

/// The installation named by the environment; panics with the setup hint when anything is missing.
pub fn install() -> Install {
    let install = Install::discover().unwrap_or_else(|e| panic!("{e}\nhint: {SETUP_HINT}"));
    if let Err(e) = install.require() {
        panic!("the installed LIBERO/robosuite data is missing: {e}\nhint: {SETUP_HINT}");
    }
    install
}

/// The catalog of the installation, loaded once.
pub fn catalog() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| {
        Catalog::load(&install())
            .unwrap_or_else(|e| panic!("cannot load the catalog: {e}\nhint: {SETUP_HINT}"))
    })
}

/// A parenthesised expression: an atom or a list.
#[derive(Debug, Clone)]
pub enum Sexp {
    Atom(String),
    List(Vec<Sexp>),
}

impl Sexp {
    pub fn atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom(a) => Some(a),
            Sexp::List(_) => None,
        }
    }

    pub fn list(&self) -> &[Sexp] {
        match self {
            Sexp::List(v) => v,
            Sexp::Atom(_) => &[],
        }
    }

    /// The clause `(head …)` among this list's children.
    pub fn clause(&self, head: &str) -> Option<&[Sexp]> {
        self.list()
            .iter()
            .find(|c| c.list().first().and_then(Sexp::atom) == Some(head))
            .map(|c| &c.list()[1..])
    }
}

/// Tokenizes like bddl's `scan_tokens`: strips `;` comments, lower-cases, splits on parentheses and space.
pub fn parse_sexp(text: &str) -> Sexp {
    let mut stack: Vec<Vec<Sexp>> = vec![Vec::new()];
    for line in text.lines() {
        let line = line.split(';').next().unwrap_or("").to_lowercase();
        let spaced = line.replace('(', " ( ").replace(')', " ) ");
        for tok in spaced.split_whitespace() {
            match tok {
                "(" => stack.push(Vec::new()),
                ")" => {
                    let done = stack.pop().expect("unbalanced");
                    stack.last_mut().expect("unbalanced").push(Sexp::List(done));
                }
                atom => stack
                    .last_mut()
                    .expect("unbalanced")
                    .push(Sexp::Atom(atom.to_owned())),
            }
        }
    }
    assert_eq!(stack.len(), 1, "unbalanced parentheses");
    let mut top = stack.pop().unwrap();
    assert_eq!(top.len(), 1, "more than one top-level expression");
    top.pop().unwrap()
}

/// `name - category` pairs of a typed list (`:objects`, `:fixtures`).
pub fn typed_list(items: &[Sexp]) -> Vec<(String, String)> {
    let atoms: Vec<&str> = items.iter().filter_map(Sexp::atom).collect();
    let mut out = Vec::new();
    let mut pending: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < atoms.len() {
        if atoms[i] == "-" && i + 1 < atoms.len() {
            for name in pending.drain(..) {
                out.push((name.to_owned(), atoms[i + 1].to_owned()));
            }
            i += 2;
        } else {
            pending.push(atoms[i]);
            i += 1;
        }
    }
    out
}
