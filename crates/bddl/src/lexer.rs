//! Tokens and S-expressions with spans, as bddl's `scan_tokens` reads them: `;` starts a comment that
//! runs to the end of the line, and a token is `(`, `)` or a run of characters that are neither
//! whitespace nor parentheses.

use crate::ast::ClauseKind;
use crate::{ParseError, Span};

/// Deepest nesting accepted; LIBERO files nest 5 deep, so this only stops pathological input.
pub(crate) const MAX_DEPTH: usize = 64;

/// A token that is not a parenthesis.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Word<'a> {
    pub(crate) text: &'a str,
    pub(crate) span: Span,
}

/// A parenthesised list.
#[derive(Debug, Clone)]
pub(crate) struct List<'a> {
    pub(crate) items: Vec<Sx<'a>>,
    /// From `(` to `)` inclusive.
    pub(crate) span: Span,
    /// The closing `)`.
    pub(crate) close: Span,
}

/// An S-expression.
#[derive(Debug, Clone)]
pub(crate) enum Sx<'a> {
    Word(Word<'a>),
    List(List<'a>),
}

impl Sx<'_> {
    pub(crate) fn span(&self) -> Span {
        match self {
            Sx::Word(w) => w.span,
            Sx::List(l) => l.span,
        }
    }
}

/// Walks the source, keeping line and column.
struct Cursor<'a> {
    src: &'a str,
    pos: usize,
    line: u32,
    col: u32,
}

impl<'a> Cursor<'a> {
    fn peek(&self) -> Option<char> {
        self.src[self.pos..].chars().next()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        if c == '\n' {
            self.line = self.line.saturating_add(1);
            self.col = 1;
        } else {
            self.col = self.col.saturating_add(1);
        }
        Some(c)
    }

    fn here(&self, len: usize) -> Span {
        Span::new(self.pos, self.pos + len, self.line, self.col)
    }
}

fn is_word_char(c: char) -> bool {
    !(c.is_whitespace() || c == '(' || c == ')' || c == ';')
}

/// Reads the whole text into its top-level S-expressions.
pub(crate) fn read(src: &str) -> Result<Vec<Sx<'_>>, ParseError> {
    let mut cur = Cursor {
        src,
        pos: 0,
        line: 1,
        col: 1,
    };
    // Open lists: the span of their `(` and their items so far.
    let mut stack: Vec<(Span, Vec<Sx<'_>>)> = Vec::new();
    let mut top: Vec<Sx<'_>> = Vec::new();
    // The first clause head (`:objects`, ...) met deeper than directly inside the top-level list,
    // with the list it sits in: the likely place of a missing `)` if the file ends unbalanced.
    let mut misplaced: Option<(Span, Word<'_>)> = None;
    while let Some(c) = cur.peek() {
        if c == ';' {
            while let Some(c) = cur.peek() {
                if c == '\n' {
                    break;
                }
                cur.bump();
            }
        } else if c.is_whitespace() {
            cur.bump();
        } else if c == '(' {
            let open = cur.here(1);
            if stack.len() >= MAX_DEPTH {
                return Err(ParseError::new(
                    "too-deep",
                    open,
                    format!("lists nest deeper than {MAX_DEPTH} levels"),
                )
                .hint("BDDL problems nest only a few levels; check for runaway parentheses"));
            }
            cur.bump();
            stack.push((open, Vec::new()));
        } else if c == ')' {
            let close = cur.here(1);
            cur.bump();
            let Some((open, items)) = stack.pop() else {
                // With a single stray `)` inside the file, the top-level list closes early at that
                // `)`, the rest reads as more top-level lists, and the last `)` matches nothing:
                // point at the early close.
                if let [Sx::List(first), _, ..] = top.as_slice() {
                    return Err(ParseError::new("unbalanced-paren", first.close, "unexpected \")\"")
                        .hint(format!(
                            "this closes the list opened at line {}, and the file goes on after it; remove it",
                            first.span.line
                        )));
                }
                return Err(
                    ParseError::new("unbalanced-paren", close, "unexpected \")\"")
                        .hint("this closes nothing; remove it or add the \"(\" it should match"),
                );
            };
            let list = Sx::List(List {
                items,
                span: Span::new(open.start, close.end, open.line, open.col),
                close,
            });
            match stack.last_mut() {
                Some((_, items)) => items.push(list),
                None => top.push(list),
            }
        } else {
            let start = cur.here(0);
            while cur.peek().is_some_and(is_word_char) {
                cur.bump();
            }
            let span = Span::new(start.start, cur.pos, start.line, start.col);
            let word = Sx::Word(Word {
                text: &src[start.start..cur.pos],
                span,
            });
            if let Sx::Word(w) = word
                && misplaced.is_none()
                && stack.len() > 2
                && stack.last().is_some_and(|(_, items)| items.is_empty())
                && w.text.starts_with(':')
                && ClauseKind::from_head(&w.text.to_lowercase()).is_some()
            {
                misplaced = Some((stack[stack.len() - 2].0, w));
            }
            match stack.last_mut() {
                Some((_, items)) => items.push(word),
                None => top.push(word),
            }
        }
    }
    if let (Some((parent, head)), false) = (misplaced, stack.is_empty()) {
        return Err(ParseError::new("unbalanced-paren", parent, "unclosed \"(\"").hint(format!(
            "the clause {:?} at line {} starts inside this list; add the missing \")\" before it",
            head.text, head.span.line
        )));
    }
    if let Some((open, _)) = stack.last() {
        let depth = stack.len();
        return Err(
            ParseError::new("unbalanced-paren", *open, "unclosed \"(\"").hint(format!(
                "this list is never closed ({depth} \")\" missing at the end of the file)"
            )),
        );
    }
    Ok(top)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(sx: &Sx<'_>) -> String {
        match sx {
            Sx::Word(w) => w.text.to_string(),
            Sx::List(l) => format!(
                "({})",
                l.items.iter().map(shape).collect::<Vec<_>>().join(" ")
            ),
        }
    }

    #[test]
    fn reads_nested_lists_and_comments() {
        let e = read("; head\n(a)\n  )").unwrap_err();
        assert_eq!((e.span.line, e.span.col), (3, 3));
        assert_eq!(e.message, "unexpected \")\"");
        let top = read("(a (b c) ;x)\n d)").unwrap();
        assert_eq!(top.len(), 1);
        assert_eq!(shape(&top[0]), "(a (b c) d)");
        let Sx::List(l) = &top[0] else { panic!() };
        assert_eq!(l.span, Span::new(0, 16, 1, 1));
        assert_eq!(l.items[1].span(), Span::new(3, 8, 1, 4));
        assert_eq!(l.items[2].span(), Span::new(14, 15, 2, 2));
    }

    #[test]
    fn a_semicolon_ends_a_word() {
        let top = read("(a;b c\nd)").unwrap();
        assert_eq!(shape(&top[0]), "(a d)");
    }

    #[test]
    fn columns_count_characters() {
        let top = read("(é x)").unwrap();
        let Sx::List(l) = &top[0] else { panic!() };
        assert_eq!(l.items[1].span(), Span::new(4, 5, 1, 4));
    }

    #[test]
    fn unclosed_reports_innermost() {
        let e = read("(a\n  (b (c)").unwrap_err();
        assert_eq!((e.span.line, e.span.col), (2, 3));
        assert_eq!(e.message, "unclosed \"(\"");
    }

    #[test]
    fn a_stray_close_points_at_the_early_end() {
        let e = read("(define (a))\n (b)\n)").unwrap_err();
        assert_eq!((e.span.line, e.span.col), (1, 12));
    }

    #[test]
    fn an_unclosed_clause_is_found_by_the_next_clause_head() {
        let e = read("(define\n (:objects a - b\n (:init (on a b)))").unwrap_err();
        assert_eq!((e.span.line, e.span.col), (2, 2));
        assert!(e.hint.unwrap_or_default().contains("\":init\" at line 3"));
    }

    #[test]
    fn depth_is_limited() {
        let deep = "(".repeat(MAX_DEPTH + 1);
        assert_eq!(read(&deep).unwrap_err().code, "too-deep");
        let ok = format!("{}{}", "(".repeat(MAX_DEPTH), ")".repeat(MAX_DEPTH));
        assert!(read(&ok).is_ok());
    }
}
