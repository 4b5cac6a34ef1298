//! The one format of every number accalib prints (docs/method.md 8, "Printed numbers"): a
//! bound, a half-width or a worst case rounds *up*, the ends of an interval round *outward*
//! (the lower end down, the upper end up), a point estimate rounds to the nearest. A printed
//! bound read back is never below the value it stands for, and a printed interval read back
//! always contains the interval computed; the text report, the gyro table, `accalib bound`,
//! the SVG picture, Python's `repr`, `str` and HTML and every export's comments print through
//! here.
//!
//! Directed rounding works on the shortest decimal that reads back to the value (Rust's
//! `{:e}`): its digits beyond the last printed one are dropped (toward zero), and the last
//! printed digit is raised by one when rounding away from zero dropped a non-zero digit. Since
//! that decimal reads back to the value and reading back is monotonic, the printed number read
//! back is on the promised side of the value (the f64 it stands for).
//!
//! Entry points: [`format()`], [`Rounding`], [`Notation`]; the shorthands [`estimate`],
//! [`bound`], [`bound_opt`], [`interval`], [`interval_of`], [`short_bound`].

/// Which way a printed number may differ from the value it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rounding {
    /// To the nearest printable number (point estimates, statistics).
    Nearest,
    /// Toward +∞: never below the value (bounds, half-widths, worst cases, interval upper ends).
    Up,
    /// Toward −∞: never above the value (interval lower ends).
    Down,
}

/// How a number is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Notation {
    /// `digits` digits after the point and a signed exponent of at least two digits
    /// (`-1.2345e-03`, `4.31e+02`); exactly zero prints as `0`. The tables' format.
    Scientific,
    /// `digits` digits after the point and Rust's exponent (`1.177e-2`); zero prints as `0`.
    /// The format of messages and notes.
    Compact,
    /// `digits` digits after the point, no exponent (`0.0044`, `8121.8`).
    Fixed,
    /// `digits` significant digits, trailing zeros dropped: positional in [1e-3, 1e5),
    /// Rust's exponent outside (`0.0183`, `3.454e-6`, `2e-5`); zero prints as `0`. The format
    /// of budget entries.
    Short,
}

/// The most digits a number is printed with (more than an f64 holds are never asked for).
const MAX_DIGITS: usize = 30;

/// A finite value's shortest decimal: its digits (no leading zeros) and the power of ten of
/// the first digit. Zero has no digits.
fn shortest(v: f64) -> (Vec<u8>, i32) {
    let s = format!("{:e}", v.abs());
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let digits: Vec<u8> = mantissa
        .bytes()
        .filter(u8::is_ascii_digit)
        .map(|b| b - b'0')
        .collect();
    if digits.iter().all(|d| *d == 0) {
        return (Vec::new(), 0);
    }
    (digits, exp)
}

/// Keep `keep` leading digits of `digits` (first digit at 10^`exp`), rounding the magnitude
/// toward zero or away from it. Returns the kept digits and the power of ten of the first; a
/// carry out of the first digit adds a digit in front (the caller decides what to drop).
fn directed(digits: &[u8], exp: i32, keep: i64, away: bool) -> (Vec<u8>, i32) {
    let keep_n = keep.max(0) as usize;
    let mut kept: Vec<u8> = digits.iter().copied().take(keep_n).collect();
    kept.resize(keep_n, 0);
    let dropped_nonzero = digits.iter().skip(keep_n).any(|d| *d != 0);
    let mut exp = exp;
    if keep <= 0 {
        // Every digit is beyond the last printed position: the result is 0 or one unit of it.
        let last = exp + 1 - keep as i32; // the power of ten of the last printed digit
        return if away && dropped_nonzero {
            (vec![1], last)
        } else {
            (Vec::new(), exp)
        };
    }
    if away && dropped_nonzero {
        let mut i = kept.len();
        loop {
            if i == 0 {
                kept.insert(0, 1);
                exp += 1;
                break;
            }
            i -= 1;
            if kept[i] == 9 {
                kept[i] = 0;
            } else {
                kept[i] += 1;
                break;
            }
        }
    }
    (kept, exp)
}

fn exponent_text(exp: i32, padded: bool) -> String {
    if padded {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("e{sign}{:02}", exp.unsigned_abs())
    } else {
        format!("e{exp}")
    }
}

/// Scientific text of kept digits (first at 10^exp) with `after` digits after the point.
fn scientific_text(negative: bool, kept: &[u8], exp: i32, after: usize, padded: bool) -> String {
    let mut s = String::new();
    if negative {
        s.push('-');
    }
    s.push((b'0' + kept[0]) as char);
    if after > 0 {
        s.push('.');
        for k in 0..after {
            s.push((b'0' + kept.get(k + 1).copied().unwrap_or(0)) as char);
        }
    }
    s.push_str(&exponent_text(exp, padded));
    s
}

/// Positional text of kept digits (first at 10^exp) with `after` digits after the point.
fn fixed_text(negative: bool, kept: &[u8], exp: i32, after: usize) -> String {
    let digit_at = |p: i32| -> u8 {
        // The digit at 10^p.
        let idx = exp - p;
        if idx < 0 {
            0
        } else {
            kept.get(idx as usize).copied().unwrap_or(0)
        }
    };
    let mut s = String::new();
    let zero = kept.iter().all(|d| *d == 0);
    if negative && !zero {
        s.push('-');
    }
    let top = exp.max(0);
    for p in (0..=top).rev() {
        s.push((b'0' + digit_at(p)) as char);
    }
    if after > 0 {
        s.push('.');
        for p in 1..=after as i32 {
            s.push((b'0' + digit_at(-p)) as char);
        }
    }
    s
}

fn trim_fraction(s: &str) -> String {
    let (mantissa, exp) = match s.find('e') {
        Some(i) => (&s[..i], &s[i..]),
        None => (s, ""),
    };
    let mantissa = if mantissa.contains('.') {
        mantissa.trim_end_matches('0').trim_end_matches('.')
    } else {
        mantissa
    };
    format!("{mantissa}{exp}")
}

/// `v` written in `notation` with `digits` digits (after the point, or significant for
/// [`Notation::Short`]), rounded as `rounding` says. NaN prints as `NaN`, infinities as `inf`
/// and `-inf`.
pub fn format(v: f64, notation: Notation, digits: usize, rounding: Rounding) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let digits = digits.min(MAX_DIGITS);
    let negative = v < 0.0;
    // Away from zero for a positive value rounded up or a negative one rounded down.
    let away = match rounding {
        Rounding::Nearest => None,
        Rounding::Up => Some(!negative),
        Rounding::Down => Some(negative),
    };
    let (ds, exp) = shortest(v);
    match notation {
        Notation::Scientific | Notation::Compact => {
            if ds.is_empty() {
                return "0".into();
            }
            let padded = notation == Notation::Scientific;
            let Some(away) = away else {
                let s = format!("{v:.digits$e}");
                let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
                return format!("{m}{}", exponent_text(e.parse().unwrap_or(0), padded));
            };
            let (mut kept, exp) = directed(&ds, exp, digits as i64 + 1, away);
            kept.truncate(digits + 1);
            scientific_text(negative, &kept, exp, digits, padded)
        }
        Notation::Fixed => {
            let Some(away) = away else {
                let s = format!("{v:.digits$}");
                return match s.strip_prefix('-') {
                    Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.into(),
                    _ => s,
                };
            };
            if ds.is_empty() {
                return fixed_text(false, &[], 0, digits);
            }
            let keep = exp as i64 + 1 + digits as i64;
            let (kept, exp) = directed(&ds, exp, keep, away);
            fixed_text(negative, &kept, exp, digits)
        }
        Notation::Short => {
            if ds.is_empty() {
                return "0".into();
            }
            let sig = digits.max(1);
            // The first digit after rounding decides positional or exponent form.
            let first_exp = match away {
                None => {
                    let s = format!("{:.*e}", sig - 1, v.abs());
                    s.split_once('e')
                        .and_then(|(_, e)| e.parse().ok())
                        .unwrap_or(exp)
                }
                Some(away) => directed(&ds, exp, sig as i64, away).1,
            };
            if (-3..5).contains(&first_exp) {
                let after = (sig as i32 - 1 - first_exp).max(0) as usize;
                trim_fraction(&format(v, Notation::Fixed, after, rounding))
            } else {
                trim_fraction(&format(v, Notation::Compact, sig - 1, rounding))
            }
        }
    }
}

/// A point estimate in [`Notation::Scientific`], rounded to the nearest.
pub fn estimate(v: f64, digits: usize) -> String {
    format(v, Notation::Scientific, digits, Rounding::Nearest)
}

/// A bound, half-width or worst case in [`Notation::Scientific`], rounded up.
pub fn bound(v: f64, digits: usize) -> String {
    format(v, Notation::Scientific, digits, Rounding::Up)
}

/// [`bound`] of an optional value, `none` when absent.
pub fn bound_opt(v: Option<f64>, digits: usize, none: &str) -> String {
    v.map_or_else(|| none.to_string(), |v| bound(v, digits))
}

/// A bound in [`Notation::Short`] (four significant digits), rounded up: budget entries.
pub fn short_bound(v: f64) -> String {
    format(v, Notation::Short, 4, Rounding::Up)
}

/// The interval `[lo, hi]` in `notation`: `lo` rounded down, `hi` rounded up.
pub fn interval(lo: f64, hi: f64, notation: Notation, digits: usize) -> (String, String) {
    (
        format(lo, notation, digits, Rounding::Down),
        format(hi, notation, digits, Rounding::Up),
    )
}

/// The interval `value ± half_width` computed outward (each end one step of f64 beyond the
/// rounded sum), so that it contains the exact interval whatever the rounding of `v ± h`.
/// Non-finite ends are returned as they come.
pub fn interval_of(value: f64, half_width: f64) -> (f64, f64) {
    let lo = value - half_width;
    let hi = value + half_width;
    (
        if lo.is_finite() { lo.next_down() } else { lo },
        if hi.is_finite() { hi.next_up() } else { hi },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn read(s: &str) -> f64 {
        s.parse::<f64>()
            .unwrap_or_else(|e| panic!("`{s}` does not read back: {e}"))
    }

    #[test]
    fn the_issue_figures_round_outward() {
        // `± 4.30e-05` for 4.3021e-05, and 1.17621e-2 stated as 1.176e-2.
        assert_eq!(bound(4.3021e-05, 2), "4.31e-05");
        assert_eq!(
            format(1.17621e-2, Notation::Compact, 3, Rounding::Up),
            "1.177e-2"
        );
        assert_eq!(estimate(4.3021e-05, 2), "4.30e-05");
        assert_eq!(
            interval(2.02302e-2, 2.03158e-2, Notation::Scientific, 3).0,
            "2.023e-02"
        );
        assert_eq!(
            interval(2.02302e-2, 2.03158e-2, Notation::Scientific, 3).1,
            "2.032e-02"
        );
        assert_eq!(
            format(-2.5e-3, Notation::Scientific, 1, Rounding::Up),
            "-2.5e-03"
        );
        assert_eq!(
            format(-2.51e-3, Notation::Scientific, 1, Rounding::Up),
            "-2.5e-03"
        );
        assert_eq!(
            format(-2.51e-3, Notation::Scientific, 1, Rounding::Down),
            "-2.6e-03"
        );
        // A carry into a new decade.
        assert_eq!(bound(9.9991, 2), "1.00e+01");
        assert_eq!(format(9.9991, Notation::Fixed, 2, Rounding::Up), "10.00");
        assert_eq!(format(0.00044, Notation::Fixed, 3, Rounding::Up), "0.001");
        assert_eq!(format(0.00044, Notation::Fixed, 3, Rounding::Down), "0.000");
        assert_eq!(
            format(-0.00044, Notation::Fixed, 3, Rounding::Down),
            "-0.001"
        );
        assert_eq!(format(-0.00044, Notation::Fixed, 3, Rounding::Up), "0.000");
        assert_eq!(
            format(-0.00004, Notation::Fixed, 3, Rounding::Nearest),
            "0.000"
        );
        assert_eq!(format(123.456, Notation::Fixed, 1, Rounding::Up), "123.5");
        assert_eq!(format(0.0, Notation::Scientific, 3, Rounding::Up), "0");
        assert_eq!(format(0.0, Notation::Fixed, 2, Rounding::Up), "0.00");
        assert_eq!(
            format(f64::NAN, Notation::Scientific, 3, Rounding::Up),
            "NaN"
        );
        assert_eq!(estimate(-12345.0, 1), "-1.2e+04");
        assert_eq!(estimate(0.00123, 2), "1.23e-03");
        // Budget entries: four significant digits, up, trimmed.
        assert_eq!(short_bound(2e-5), "2e-5");
        assert_eq!(short_bound(0.02), "0.02");
        assert_eq!(short_bound(3.4531e-6), "3.454e-6");
        assert_eq!(short_bound(0.018301), "0.01831");
        assert_eq!(short_bound(1e-4), "1e-4");
        assert_eq!(short_bound(0.0), "0");
        assert_eq!(short_bound(99999.9), "1e5");
        // Exact values print exactly in every direction.
        for r in [Rounding::Up, Rounding::Down, Rounding::Nearest] {
            assert_eq!(format(0.5, Notation::Scientific, 3, r), "5.000e-01");
            assert_eq!(format(1.25, Notation::Fixed, 2, r), "1.25");
        }
    }

    #[test]
    fn interval_of_contains_the_exact_interval() {
        let (lo, hi) = interval_of(0.1, 0.2);
        assert!(lo < 0.1 - 0.2 && hi > 0.1 + 0.2);
        assert_eq!(interval_of(f64::INFINITY, 1.0).1, f64::INFINITY);
    }

    fn notation() -> impl Strategy<Value = Notation> {
        prop_oneof![
            Just(Notation::Scientific),
            Just(Notation::Compact),
            Just(Notation::Fixed),
            Just(Notation::Short),
        ]
    }

    /// Values over the whole range a report can print: mantissas in [-10, 10) times 10^-300
    /// .. 10^300, exact integers, and tiny magnitudes.
    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            (-10.0f64..10.0, -300i32..300).prop_map(|(m, e)| m * 10f64.powi(e)),
            (-10.0f64..10.0, -20i32..20).prop_map(|(m, e)| m * 10f64.powi(e)),
            (-1_000_000i64..1_000_000).prop_map(|n| n as f64),
            any::<f64>().prop_filter("finite", |v| v.is_finite()),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        /// A printed bound is never below its value, a printed lower end never above, and a
        /// printed interval always contains the interval (each read back as an f64).
        #[test]
        fn printed_bounds_never_undershoot(v in value(), digits in 0usize..14, n in notation()) {
            // Positional text of 1e300 is 300 digits long: keep Fixed to moderate magnitudes.
            prop_assume!(n != Notation::Fixed || v.abs() < 1e25);
            let up = read(&format(v, n, digits, Rounding::Up));
            let down = read(&format(v, n, digits, Rounding::Down));
            let near = read(&format(v, n, digits, Rounding::Nearest));
            prop_assert!(up >= v, "{v:e} up {digits} {n:?}: {up:e}");
            prop_assert!(down <= v, "{v:e} down {digits} {n:?}: {down:e}");
            prop_assert!(down <= near && near <= up, "{v:e}: {down:e} {near:e} {up:e}");
            // Tight: up and down are neighbours (at most one unit of the last digit apart,
            // which is at most 10^(1 - digits) relative in the exponent forms).
            if matches!(n, Notation::Scientific | Notation::Compact) && v != 0.0 {
                let unit = 10f64.powi(1 - digits as i32) * v.abs();
                prop_assert!(up - down <= unit * (1.0 + 1e-9), "{v:e}: {down:e}..{up:e}");
            }
        }

        #[test]
        fn printed_intervals_contain_the_true_one(
            v in value(), h in (0.0f64..10.0, -300i32..300).prop_map(|(m, e)| m * 10f64.powi(e)),
            digits in 0usize..10,
        ) {
            let (lo, hi) = interval_of(v, h);
            prop_assume!(lo.is_finite() && hi.is_finite());
            let (a, b) = interval(lo, hi, Notation::Scientific, digits);
            prop_assert!(read(&a) <= v - h && read(&b) >= v + h, "{v:e} ± {h:e}: [{a}, {b}]");
            prop_assert!(read(&bound(h, digits)) >= h);
        }
    }
}
