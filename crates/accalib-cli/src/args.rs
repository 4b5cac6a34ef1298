//! The value parsers of the command line's options (numbers in range, per-axis noise
//! bounds), shared by every subcommand: a leaf module that imports no subcommand.
//!
//! Entry points: [`positive`], [`non_negative`], [`finite`], [`per_axis_noise`].

use accalib_core::PerAxis;

fn parse_f64(s: &str) -> std::result::Result<f64, String> {
    let q = accalib_core::io::columns::quote(s);
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{q}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{q}` is not a finite number"))
    }
}

/// A finite number greater than zero.
pub fn positive(s: &str) -> std::result::Result<f64, String> {
    let v = parse_f64(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "out of range: must be greater than zero, got {}",
            s.trim()
        ))
    }
}

/// A finite number of at least zero.
pub fn non_negative(s: &str) -> std::result::Result<f64, String> {
    let v = parse_f64(s)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "out of range: must be zero or more, got {}",
            s.trim()
        ))
    }
}

/// Any finite number.
pub fn finite(s: &str) -> std::result::Result<f64, String> {
    parse_f64(s)
}

/// A per-axis noise bound: one number for every axis, or three separated by commas.
pub fn per_axis_noise(s: &str) -> std::result::Result<PerAxis, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let values = parts
        .iter()
        .map(|p| positive(p))
        .collect::<std::result::Result<Vec<f64>, String>>()?;
    match values.as_slice() {
        [v] => Ok(PerAxis::from(*v)),
        [a, b, c] => Ok(PerAxis([*a, *b, *c])),
        _ => Err(format!(
            "give one noise bound for every axis or three separated by commas (axes 1, 2, 3), got {} values in `{s}`",
            values.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_parsers_reject_nan_and_signs() {
        assert!(positive("NaN").is_err());
        assert!(positive("0").is_err());
        assert_eq!(positive("1e-5"), Ok(1e-5));
        assert!(non_negative("-1").is_err());
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(finite("inf").is_err());
        assert!(finite("abc").unwrap_err().contains("not a number"));
    }

    #[test]
    fn per_axis_noise_takes_one_or_three_values() {
        assert_eq!(per_axis_noise("1e-5"), Ok(PerAxis::from(1e-5)));
        assert_eq!(
            per_axis_noise("1e-5, 2e-5,3e-5"),
            Ok(PerAxis([1e-5, 2e-5, 3e-5]))
        );
        assert!(
            per_axis_noise("1e-5,2e-5")
                .unwrap_err()
                .contains("got 2 values")
        );
        assert!(
            per_axis_noise("-1")
                .unwrap_err()
                .contains("greater than zero")
        );
    }
}
