//! Source positions.

use serde::Serialize;

/// Where a node sits in the source text.
///
/// `start..end` are byte offsets into the source; `line` and `col` are 1-based and give the position of
/// `start` (columns count characters, not bytes). A node built in code rather than parsed carries
/// [`Span::default()`], which is all zeros.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize)]
pub struct Span {
    /// Byte offset of the first byte.
    pub start: usize,
    /// Byte offset one past the last byte.
    pub end: usize,
    /// 1-based line of `start` (0 for a span that was not parsed).
    pub line: u32,
    /// 1-based column of `start`, in characters (0 for a span that was not parsed).
    pub col: u32,
}

impl Span {
    /// A span from `start` to `end` whose first byte is at `line:col`.
    pub fn new(start: usize, end: usize, line: u32, col: u32) -> Self {
        Span {
            start,
            end,
            line,
            col,
        }
    }

    /// The smallest span covering `self` and `other` (position taken from the earlier one).
    pub fn to(self, other: Span) -> Span {
        let (first, _) = if self.start <= other.start {
            (self, other)
        } else {
            (other, self)
        };
        Span {
            start: first.start,
            end: self.end.max(other.end),
            line: first.line,
            col: first.col,
        }
    }

    /// Whether this span points into parsed text (line and column are known).
    pub fn is_known(&self) -> bool {
        self.line > 0
    }

    /// The text this span covers, when it lies inside `src` on character boundaries.
    pub fn text<'a>(&self, src: &'a str) -> Option<&'a str> {
        src.get(self.start..self.end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn to_covers_both() {
        let a = Span::new(4, 6, 1, 5);
        let b = Span::new(10, 12, 2, 3);
        assert_eq!(a.to(b), Span::new(4, 12, 1, 5));
        assert_eq!(b.to(a), Span::new(4, 12, 1, 5));
    }

    #[test]
    fn text_is_checked() {
        let s = Span::new(0, 3, 1, 1);
        assert_eq!(s.text("abcdef"), Some("abc"));
        assert_eq!(Span::new(0, 99, 1, 1).text("abc"), None);
        assert!(!Span::default().is_known());
    }
}
