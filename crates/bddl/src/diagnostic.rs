//! Errors and diagnostics with source positions.

use std::fmt;

use serde::Serialize;

use crate::Span;

/// How serious a [`Diagnostic`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// LIBERO would accept the file, but it probably does not do what its author meant.
    Warning,
    /// LIBERO would reject the file or fail while building or checking the task.
    Error,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Warning => "warning",
            Severity::Error => "error",
        })
    }
}

/// A problem found in a BDDL file, with the span it is about.
///
/// `Display` writes `line:col: severity: message` and, when there is one, a second line
/// `  hint: ...`. [`Diagnostic::render`] adds the file name and, given the source, the offending line
/// with a caret under the column.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// A stable, kebab-case identifier of the check (`unknown-predicate`, `unbalanced-paren`, ...).
    pub code: &'static str,
    /// What the diagnostic is about.
    pub span: Span,
    /// Lower-case, no trailing period, bad values quoted.
    pub message: String,
    /// How to fix it, when there is something useful to say.
    pub hint: Option<String>,
}

impl Diagnostic {
    /// An error.
    pub fn error(code: &'static str, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code,
            span,
            message: message.into(),
            hint: None,
        }
    }

    /// A warning.
    pub fn warning(code: &'static str, span: Span, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    /// The same diagnostic with a hint.
    #[must_use]
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Renders as `file:line:col: severity: message`, then, when `source` is given, the source line
    /// and a caret under the column, then `  hint: ...`.
    pub fn render(&self, file: &str, source: Option<&str>) -> String {
        let mut out = format!(
            "{file}:{}:{}: {}: {}",
            self.span.line, self.span.col, self.severity, self.message
        );
        if let Some(src) = source
            && self.span.is_known()
            && let Some(line) = src.lines().nth(self.span.line as usize - 1)
        {
            let number = self.span.line.to_string();
            let pad = " ".repeat(number.len());
            let caret_pad: String = line
                .chars()
                .take(self.span.col.saturating_sub(1) as usize)
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            out.push_str(&format!(
                "\n{pad} |\n{number} | {line}\n{pad} | {caret_pad}^"
            ));
        }
        if let Some(hint) = &self.hint {
            out.push_str("\n  hint: ");
            out.push_str(hint);
        }
        out
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {}: {}",
            self.span.line, self.span.col, self.severity, self.message
        )?;
        if let Some(hint) = &self.hint {
            write!(f, "\n  hint: {hint}")?;
        }
        Ok(())
    }
}

/// Why [`crate::parse`] rejected a text: the first syntax or structure error, with its span.
///
/// `Display` writes `line:col: message`; convert it into a [`Diagnostic`] (via `From`) to render it
/// with a file name and hint.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}:{}: {message}", span.line, span.col)]
#[non_exhaustive]
pub struct ParseError {
    /// A stable, kebab-case identifier of the error, as in [`Diagnostic::code`].
    pub code: &'static str,
    /// Where the error is.
    pub span: Span,
    /// Lower-case, no trailing period, bad values quoted.
    pub message: String,
    /// How to fix it, when there is something useful to say.
    pub hint: Option<String>,
}

impl ParseError {
    pub(crate) fn new(code: &'static str, span: Span, message: impl Into<String>) -> Self {
        ParseError {
            code,
            span,
            message: message.into(),
            hint: None,
        }
    }

    #[must_use]
    pub(crate) fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// This error as an error-severity [`Diagnostic`].
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code: self.code,
            span: self.span,
            message: self.message.clone(),
            hint: self.hint.clone(),
        }
    }
}

impl From<ParseError> for Diagnostic {
    fn from(e: ParseError) -> Self {
        Diagnostic {
            severity: Severity::Error,
            code: e.code,
            span: e.span,
            message: e.message,
            hint: e.hint,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_with_caret_and_hint() {
        let d = Diagnostic::error(
            "unknown-predicate",
            Span::new(6, 9, 2, 3),
            "unknown predicate \"onn\"",
        )
        .with_hint("did you mean \"on\"?");
        let src = "(a\n  (onn x y))\n";
        assert_eq!(
            d.render("t.bddl", Some(src)),
            "t.bddl:2:3: error: unknown predicate \"onn\"\n  |\n2 |   (onn x y))\n  |   ^\n  hint: did you mean \"on\"?"
        );
        assert_eq!(
            d.to_string(),
            "2:3: error: unknown predicate \"onn\"\n  hint: did you mean \"on\"?"
        );
        assert_eq!(
            d.render("t.bddl", None),
            "t.bddl:2:3: error: unknown predicate \"onn\"\n  hint: did you mean \"on\"?"
        );
    }

    #[test]
    fn render_survives_bad_spans() {
        let d = Diagnostic::warning("x", Span::new(0, 0, 99, 99), "m");
        assert_eq!(d.render("f", Some("one line")), "f:99:99: warning: m");
        let d = Diagnostic::warning("x", Span::default(), "m");
        assert_eq!(d.render("f", Some("one line")), "f:0:0: warning: m");
    }

    #[test]
    fn parse_error_converts() {
        let e = ParseError::new("bad-number", Span::new(0, 1, 1, 1), "bad number \"x\"").hint("h");
        assert_eq!(e.to_string(), "1:1: bad number \"x\"");
        let d: Diagnostic = e.clone().into();
        assert_eq!(d, e.to_diagnostic());
        assert!(d.is_error());
    }
}
