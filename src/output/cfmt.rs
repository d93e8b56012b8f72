//! Numbers formatted as C's `printf` formats them (`%e`, `%.Ne`, `%g`, `%.Ng`), so
//! that tables printed the way ngspice prints them read the same to the scripts that
//! scrape them.

/// C's `%.{prec}e`: `2.197224e-03`, `-3.068523e-04`, `1.000000e+03`; `inf`, `-inf`, `nan`.
pub fn c_e(v: f64, prec: usize) -> String {
    if !v.is_finite() {
        return non_finite(v);
    }
    let s = format!("{v:.prec$e}");
    let (mant, exp) = s.split_once('e').expect("Rust's {:e} has an exponent");
    let exp: i32 = exp.parse().expect("an integer exponent");
    let sign = if exp < 0 { '-' } else { '+' };
    format!("{mant}e{sign}{:02}", exp.abs())
}

/// C's `%.{prec}g` (`prec` significant digits, trailing zeros removed, exponent form
/// below 1e-4 or from 10^prec up): `1000`, `0.814296`, `4.19098e-15`, `29.0652`.
pub fn c_g(v: f64, prec: usize) -> String {
    if !v.is_finite() {
        return non_finite(v);
    }
    let p = prec.max(1);
    if v == 0.0 {
        return if v.is_sign_negative() { "-0" } else { "0" }.to_string();
    }
    // The exponent after rounding to p significant digits.
    let e = format!("{v:.*e}", p - 1);
    let (_, exp) = e.split_once('e').expect("an exponent");
    let x: i32 = exp.parse().expect("an integer exponent");
    if x < -4 || x >= p as i32 {
        let s = c_e(v, p - 1);
        let (mant, exp) = s.split_once('e').expect("an exponent");
        format!("{}e{exp}", strip_zeros(mant))
    } else {
        let decimals = (p as i32 - 1 - x).max(0) as usize;
        strip_zeros(&format!("{v:.decimals$}")).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

fn non_finite(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values printed by ngspice 39 in tests/decks/meas and tests/decks/four.
    #[test]
    fn as_printf_prints() {
        assert_eq!(c_e(2.197225e-3, 6), "2.197225e-03");
        assert_eq!(c_e(-3.068523e-4, 6), "-3.068523e-04");
        assert_eq!(c_e(1000.0, 6), "1.000000e+03");
        assert_eq!(c_e(6.93148e-4, 5), "6.93148e-04");
        assert_eq!(c_e(0.0, 5), "0.00000e+00");
        assert_eq!(c_e(1.928655e-15, 6), "1.928655e-15");
        assert_eq!(c_e(1e100, 2), "1.00e+100");
        assert_eq!(c_e(f64::NAN, 6), "nan");
        assert_eq!(c_g(1000.0, 6), "1000");
        assert_eq!(c_g(0.814296, 6), "0.814296");
        assert_eq!(c_g(7.72718e-08, 6), "7.72718e-08");
        assert_eq!(c_g(-1.3145e-15, 5), "-1.3145e-15");
        assert_eq!(c_g(29.06524, 6), "29.0652");
        assert_eq!(c_g(0.26402, 6), "0.26402");
        assert_eq!(c_g(-98.773, 5), "-98.773");
        assert_eq!(c_g(1.0, 6), "1");
        assert_eq!(c_g(0.0, 6), "0");
        assert_eq!(c_g(0.0001, 6), "0.0001");
        assert_eq!(c_g(999999.5, 6), "1e+06");
        assert_eq!(c_g(123456.0, 6), "123456");
        assert_eq!(c_g(0.00016257, 6), "0.00016257");
    }
}
