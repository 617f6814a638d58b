//! Numbers as LIBERO reads them: `float(x)` for `:ranges` and `:rgba`, and Python `eval(x)` with `pi`
//! defined for `:yaw_rotation`. The evaluator accepts the expressions such files use: decimal
//! literals, `pi` (also `np.pi` and `math.pi`), unary `+`/`-` and binary `+ - * /`, with the usual
//! precedence and no parentheses (a BDDL token cannot hold one).

/// Why a token is not a number, lower-case.
pub(crate) type NumberError = String;

/// A plain decimal literal (`0.5`, `-1`, `.25`, `1e-3`), as Python's `float()` accepts them.
pub(crate) fn literal(text: &str) -> Result<f64, NumberError> {
    let body = text.strip_prefix(['+', '-']).unwrap_or(text);
    if !is_decimal(body) {
        return Err(format!("bad number {text:?}"));
    }
    finite(
        text.parse::<f64>()
            .map_err(|_| format!("bad number {text:?}"))?,
        text,
    )
}

/// Digits with an optional fraction and exponent, at least one digit before the exponent.
fn is_decimal(s: &str) -> bool {
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let mut dots = 0;
    let mut digits = 0;
    for c in mantissa.chars() {
        match c {
            '0'..='9' => digits += 1,
            '.' => dots += 1,
            _ => return false,
        }
    }
    if digits == 0 || dots > 1 {
        return false;
    }
    match exponent {
        None => true,
        Some(e) => {
            let e = e.strip_prefix(['+', '-']).unwrap_or(e);
            !e.is_empty() && e.bytes().all(|b| b.is_ascii_digit())
        }
    }
}

fn finite(v: f64, text: &str) -> Result<f64, NumberError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("number {text:?} is out of range"))
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Op(char),
}

fn tokens(text: &str) -> Result<Vec<Tok>, NumberError> {
    let bad = || format!("bad number {text:?}");
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if matches!(c, b'+' | b'-' | b'*' | b'/') {
            out.push(Tok::Op(c as char));
            i += 1;
        } else if c.is_ascii_digit() || c == b'.' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            // An exponent: e, an optional sign, digits.
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    while j < b.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let lit = &text[start..i];
            if !is_decimal(lit) {
                return Err(bad());
            }
            out.push(Tok::Num(lit.parse::<f64>().map_err(|_| bad())?));
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'.') {
                i += 1;
            }
            match text[start..i].to_ascii_lowercase().as_str() {
                "pi" | "np.pi" | "math.pi" => out.push(Tok::Num(std::f64::consts::PI)),
                name => {
                    return Err(format!("unknown name {name:?} in number {text:?}"));
                }
            }
        } else {
            return Err(bad());
        }
    }
    Ok(out)
}

/// Evaluates an expression token (`3.14159`, `pi`, `-pi/2`, `2*pi/3`).
pub(crate) fn expression(text: &str) -> Result<f64, NumberError> {
    let toks = tokens(text)?;
    let bad = || format!("bad number {text:?}");
    let mut pos = 0;
    // A unary operand: any run of signs, then a number.
    let operand = |pos: &mut usize| -> Result<f64, NumberError> {
        let mut negative = false;
        loop {
            match toks.get(*pos) {
                Some(Tok::Op('-')) => negative = !negative,
                Some(Tok::Op('+')) => {}
                Some(Tok::Num(v)) => {
                    *pos += 1;
                    return Ok(if negative { -v } else { *v });
                }
                _ => return Err(bad()),
            }
            *pos += 1;
        }
    };
    // A product: operands joined by * and /.
    let product = |pos: &mut usize| -> Result<f64, NumberError> {
        let mut acc = operand(pos)?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = toks.get(*pos) {
            *pos += 1;
            let rhs = operand(pos)?;
            if *op == '*' {
                acc *= rhs;
            } else if rhs == 0.0 {
                return Err(format!("division by zero in number {text:?}"));
            } else {
                acc /= rhs;
            }
        }
        Ok(acc)
    };
    let mut acc = product(&mut pos)?;
    while let Some(Tok::Op(op @ ('+' | '-'))) = toks.get(pos) {
        pos += 1;
        let rhs = product(&mut pos)?;
        acc = if *op == '+' { acc + rhs } else { acc - rhs };
    }
    if pos != toks.len() {
        return Err(bad());
    }
    finite(acc, text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn literals() {
        for (t, v) in [
            ("0.0", 0.0),
            ("-0.07500000000000001", -0.07500000000000001),
            ("1", 1.0),
            (".5", 0.5),
            ("5.", 5.0),
            ("+2", 2.0),
            ("1e-3", 1e-3),
            ("2.5E+2", 250.0),
        ] {
            assert_eq!(literal(t), Ok(v), "{t}");
        }
        for t in [
            "", "-", ".", "pi", "1.2.3", "1e", "inf", "nan", "0x10", "1_0", "--1", "1e999",
        ] {
            assert!(literal(t).is_err(), "{t}");
        }
        assert_eq!(literal("abc"), Err("bad number \"abc\"".into()));
    }

    #[test]
    fn expressions() {
        for (t, v) in [
            ("pi", PI),
            ("-pi/2", -PI / 2.0),
            ("PI", PI),
            ("np.pi", PI),
            ("2.6614", 2.6614),
            ("2*pi/3", 2.0 * PI / 3.0),
            ("1-2*3", -5.0),
            ("--1", 1.0),
            ("1e-3*2", 2e-3),
            ("1+-1", 0.0),
        ] {
            assert_eq!(expression(t), Ok(v), "{t}");
        }
        for t in [
            "",
            "pi*",
            "*2",
            "1/0",
            "tau",
            "1 2",
            "2pi",
            "1e999*1e999",
            "()",
        ] {
            assert!(expression(t).is_err(), "{t}");
        }
        assert_eq!(
            expression("1/0"),
            Err("division by zero in number \"1/0\"".into())
        );
    }
}
