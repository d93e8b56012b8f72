//! SPICE number literals: `1.5k`, `10meg`, `3mil`, `96.4nF`, `1e-3`, `.5`, `5.`.
//!
//! A number is a decimal mantissa, an optional exponent (`e`/`E`, optional sign, at least one
//! digit), an optional engineering suffix and then any run of ASCII letters, which is ignored
//! (`10kOhm` = 1e4, `1V` = 1). Suffixes, case-insensitive: `f` 1e-15, `p` 1e-12, `n` 1e-9,
//! `u` 1e-6, `m` 1e-3, `k` 1e3, `meg` 1e6, `g` 1e9, `t` 1e12, `mil` 25.4e-6; `meg` and `mil`
//! are recognised before `m`. An `e` that does not start a valid exponent makes the text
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
    // The text up to exp_end is plain ASCII, which Rust's float parser accepts (it also
    // accepts `5.` and `.5`).
    let Ok(text) = std::str::from_utf8(&b[..exp_end]) else {
        return Scan::Malformed(exp_end);
    };
    let Ok(mut value) = text.parse::<f64>() else {
        return Scan::Malformed(exp_end);
    };
    let mut end = exp_end;
    let rest = &b[exp_end..];
    let lower = |k: usize| rest.get(k).map(|c| c.to_ascii_lowercase());
    let scale = if lower(0) == Some(b'm') && lower(1) == Some(b'e') && lower(2) == Some(b'g') {
        end += 3;
        1e6
    } else if lower(0) == Some(b'm') && lower(1) == Some(b'i') && lower(2) == Some(b'l') {
        end += 3;
        25.4e-6
    } else {
        let s = match lower(0) {
            Some(b'f') => 1e-15,
            Some(b'p') => 1e-12,
            Some(b'n') => 1e-9,
            Some(b'u') => 1e-6,
            Some(b'm') => 1e-3,
            Some(b'k') => 1e3,
            Some(b'g') => 1e9,
            Some(b't') => 1e12,
            _ => 1.0,
        };
        if s != 1.0 {
            end += 1;
        }
        s
    };
    while end < b.len() && b[end].is_ascii_alphabetic() {
        end += 1;
    }
    value *= scale;
    Scan::Number(value, end)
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
        ] {
            assert_eq!(parse_number(s), None, "{s:?}");
        }
    }
}
