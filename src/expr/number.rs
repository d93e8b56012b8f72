//! SPICE number literals: `1.5k`, `10meg`, `3mil`, `96.4nF`, `1e-3`, `.5`, `5.`.
//!
//! A number is a decimal mantissa, an optional exponent (`e`/`E`, optional sign, at least one
//! digit), an optional engineering suffix and then any run of ASCII letters, which is ignored
//! (`10kOhm` = 1e4, `1V` = 1). Suffixes, case-insensitive: `f` 1e-15, `p` 1e-12, `n` 1e-9,
//! `u` 1e-6, `m` 1e-3, `k` 1e3, `meg` 1e6, `g` 1e9, `t` 1e12, `mil` 25.4e-6; `meg` and `mil`
//! are recognised before `m`; `%` (nothing after it) is 1e-2, so `5%` = 0.05. An `e` that does not start a valid exponent makes the text
//! malformed (`1e`, `2eV`), as it would otherwise be read as a unit.

/// The result of scanning a number at some position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Scan {
    /// No number starts here (the first character is not a digit or `.digit`).
    NotANumber,
    /// A well-formed number: its value and the byte length consumed (trailing letters included).
    Number(f64, usize),
    /// Something that starts like a number but is malformed (for example `1e`).
    Malformed(usize),
}

/// Scans an unsigned SPICE number at the start of `b`.
pub(crate) fn scan_number(b: &[u8]) -> Scan {
    let mut i = 0;
    let digits = |b: &[u8], mut i: usize| {
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let int_end = digits(b, 0);
    let mut had_digits = int_end > 0;
    i = int_end.max(i);
    if i < b.len() && b[i] == b'.' {
        let frac_end = digits(b, i + 1);
        if frac_end > i + 1 {
            had_digits = true;
        }
        if had_digits {
            i = frac_end;
        }
    }
    if !had_digits {
        return Scan::NotANumber;
    }
    let mantissa_end = i;
    let mut exp_end = mantissa_end;
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let k = digits(b, j);
        if k == j {
            // `1e`, `1e+`, `2eV`: not a number.
            let mut end = j;
            while end < b.len() && b[end].is_ascii_alphanumeric() {
                end += 1;
            }
            return Scan::Malformed(end.max(i + 1));
        }
        exp_end = k;
    }
    // The mantissa is plain ASCII, which Rust's float parser accepts (also `5.` and `.5`).
    let Ok(mantissa) = std::str::from_utf8(&b[..mantissa_end]) else {
        return Scan::Malformed(exp_end);
    };
    let exponent: i64 = if exp_end > mantissa_end {
        let Ok(t) = std::str::from_utf8(&b[mantissa_end + 1..exp_end]) else {
            return Scan::Malformed(exp_end);
        };
        // Saturate absurd exponents; they overflow to inf or 0 anyway.
        t.parse::<i64>()
            .unwrap_or(if t.starts_with('-') {
                -100_000
            } else {
                100_000
            })
            .clamp(-100_000, 100_000)
    } else {
        0
    };
    let mut end = exp_end;
    let rest = &b[exp_end..];
    let lower = |k: usize| rest.get(k).map(|c| c.to_ascii_lowercase());
    // Power-of-ten suffixes shift the decimal exponent, so `96.4n` is the double nearest
    // to 96.4e-9 (no extra rounding from a multiplication).
    let three = (lower(0), lower(1), lower(2));
    let (power, factor) = if rest.first() == Some(&b'%') {
        // A percentage (PSpice `DEV=1%`): nothing may follow it.
        end += 1;
        if end < b.len() && b[end].is_ascii_alphanumeric() {
            return Scan::Malformed(end + 1);
        }
        (-2, 1.0)
    } else if rest.starts_with("µ".as_bytes()) || rest.starts_with("μ".as_bytes()) {
        // The micro sign (U+00B5) and the Greek mu (U+03BC), both two bytes in UTF-8.
        end += 2;
        (-6, 1.0)
    } else if three == (Some(b'm'), Some(b'e'), Some(b'g')) {
        end += 3;
        (6, 1.0)
    } else if three == (Some(b'm'), Some(b'i'), Some(b'l')) {
        end += 3;
        (0, 25.4e-6)
    } else {
        let p = match lower(0) {
            Some(b'f') => Some(-15),
            Some(b'p') => Some(-12),
            Some(b'n') => Some(-9),
            Some(b'u') => Some(-6),
            Some(b'm') => Some(-3),
            Some(b'k') => Some(3),
            Some(b'g') => Some(9),
            Some(b't') => Some(12),
            _ => None,
        };
        if p.is_some() {
            end += 1;
        }
        (p.unwrap_or(0), 1.0)
    };
    while end < b.len() && b[end].is_ascii_alphabetic() {
        end += 1;
    }
    let text = format!("{mantissa}e{}", exponent + power);
    let Ok(value) = text.parse::<f64>() else {
        return Scan::Malformed(end);
    };
    Scan::Number(value * factor, end)
}

/// Parses a whole string as a SPICE number with an optional leading sign; `None` unless the
/// entire string (after trimming surrounding whitespace) is one number.
///
/// ```
/// use resona::netlist::parse_number;
/// assert_eq!(parse_number("10kOhm"), Some(1e4));
/// assert_eq!(parse_number("1meg"), Some(1e6));
/// assert_eq!(parse_number("1m"), Some(1e-3));
/// assert_eq!(parse_number("1e"), None);
/// ```
pub fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim();
    let (sign, body) = match s.as_bytes().first() {
        Some(b'-') => (-1.0, &s[1..]),
        Some(b'+') => (1.0, &s[1..]),
        _ => (1.0, s),
    };
    match scan_number(body.as_bytes()) {
        Scan::Number(v, n) if n == body.len() => Some(sign * v),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-30)
    }

    /// Every suffix, case variations, units after the suffix, and the exponent forms.
    #[test]
    fn suffixes_and_units() {
        let cases = [
            ("1", 1.0),
            ("1.5", 1.5),
            (".5", 0.5),
            ("5.", 5.0),
            ("1e-3", 1e-3),
            ("1.5E+6", 1.5e6),
            ("2f", 2e-15),
            ("2p", 2e-12),
            ("2n", 2e-9),
            ("2u", 2e-6),
            ("2m", 2e-3),
            ("2M", 2e-3),
            ("2k", 2e3),
            ("2K", 2e3),
            ("2meg", 2e6),
            ("2MEG", 2e6),
            ("2Meg", 2e6),
            ("2g", 2e9),
            ("2t", 2e12),
            ("3mil", 3.0 * 25.4e-6),
            ("10kOhm", 1e4),
            ("96.4nF", 96.4e-9),
            ("1V", 1.0),
            ("2.2uF", 2.2e-6),
            ("1MEG", 1e6),
            ("1mV", 1e-3),
            ("1e3k", 1e6),
            ("-5", -5.0),
            ("+5", 5.0),
            ("15.00E-12", 15e-12),
            ("1%", 0.01),
            ("2.5%", 0.025),
            ("1e1%", 0.1),
        ];
        for (s, v) in cases {
            let got = parse_number(s);
            assert!(
                got.is_some_and(|g| close(g, v)),
                "{s}: got {got:?}, want {v}"
            );
        }
    }

    /// Malformed or non-numeric strings are rejected.
    #[test]
    fn rejects() {
        for s in [
            "", "e5", "1e", "1E+", "abc", ".", "-", "1.2.3", "1k5", "inf", "nan", "1 2", "2eV",
            "1%k", "%",
        ] {
            assert_eq!(parse_number(s), None, "{s:?}");
        }
    }
}
