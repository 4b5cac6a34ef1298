//! Human output: aligned text tables and the number formats every subcommand shares, plus the
//! `--format table|csv|json` switch. Machine output (CSV, JSON) and the tables are rendered from
//! the same values.
//!
//! The tables and the number format are the report crate's ([`accalib_report`]): bounds round up,
//! interval ends outward, estimates to the nearest.
//!
//! Entry points: [`Table`], [`Format`], [`sci`], [`bound_opt`].

/// The output format of `plan` and `bound`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Aligned text tables for a person.
    Table,
    /// Comma-separated values (summary lines as `#` comments).
    Csv,
    /// One JSON document.
    Json,
}

pub use accalib_report::{Align, Table};

/// A value (an estimate, a statistic) in scientific notation, to the nearest
/// ([`accalib_report::number::estimate`]).
pub use accalib_report::number::estimate as sci;

/// A bound of an optional value, rounded up, `none` when absent
/// ([`accalib_report::number::bound_opt`]).
pub use accalib_report::number::bound_opt;

/// The shortest decimal of a number that reads back the same, in scientific notation outside
/// [1e-3, 1e5) (`1e-5`, `0.02`, `0`).
pub fn short(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A direction component with six decimals (`-0.707107`, `1.000000`).
pub fn fixed6(v: f64) -> String {
    // Avoid printing `-0.000000`.
    let v = if v.abs() < 5e-7 { 0.0 } else { v };
    format!("{v:.6}")
}

/// One CSV record of text fields (quoted where needed).
pub fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    // Writing into memory cannot fail.
    let _ = w.write_record(fields);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_line_quotes_commas() {
        assert_eq!(
            csv_line(&["a".into(), "b, c".into()]),
            "a,\"b, c\"\n".to_string()
        );
        assert_eq!(fixed6(-1e-9), "0.000000");
        assert_eq!(sci(0.00123, 2), "1.23e-03");
        assert_eq!(sci(-12345.0, 1), "-1.2e+04");
        assert_eq!(sci(0.0, 3), "0");
        assert_eq!(sci(f64::NAN, 3), "NaN");
        assert_eq!(short(1e-5), "1e-5");
        assert_eq!(short(0.02), "0.02");
        assert_eq!(short(0.0), "0");
    }
}
