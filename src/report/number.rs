//! Numbers as people write them in a table: a few significant digits, plain decimals for
//! everyday magnitudes and `1.23×10⁻⁵` for the rest, never Rust's `1.2337e0`.

/// Superscript digits and minus, for the power of ten.
fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `v` with `sig` significant digits: `1.234`, `0.01234`, `12340`, `1.234×10⁻⁵`.
pub fn num(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "-".into()
        } else {
            format!("{v}")
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let sig = sig.max(1);
    // The exponent after rounding to `sig` digits, so 9.9996 counts as 10.00.
    let rounded: f64 = format!("{:.*e}", sig - 1, v).parse().unwrap_or(v);
    let e = rounded.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let decimals = (sig as i32 - 1 - e).max(0) as usize;
        format!("{rounded:.decimals$}")
    } else {
        let mantissa = rounded / 10f64.powi(e);
        format!("{:.*}×10{}", sig - 1, mantissa, superscript(e))
    }
}
