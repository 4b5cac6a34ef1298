//! Human output: aligned text tables and the number formats every subcommand shares, plus the
//! `--format table|csv|json` switch. Machine output (CSV, JSON) and the tables are rendered from
//! the same values.
//!
//! Entry points: [`Table`], [`Format`], [`sci`], [`sci_opt`].

use std::fmt::Write as _;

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

/// Column alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Left aligned (text).
    Left,
    /// Right aligned (numbers).
    Right,
}

/// A text table with a header row, columns separated by two spaces.
#[derive(Debug, Clone)]
pub struct Table {
    headers: Vec<String>,
    align: Vec<Align>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with the given headers and alignments (one per column).
    pub fn new(columns: &[(&str, Align)]) -> Table {
        Table {
            headers: columns.iter().map(|(h, _)| h.to_string()).collect(),
            align: columns.iter().map(|(_, a)| *a).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row; missing cells are left empty, extra cells are dropped.
    pub fn row(&mut self, cells: Vec<String>) {
        let mut cells = cells;
        cells.resize(self.headers.len(), String::new());
        self.rows.push(cells);
    }

    /// The table as text, every line indented by `indent` spaces and ending in a newline.
    pub fn render(&self, indent: usize) -> String {
        let width = |c: usize| {
            std::iter::once(&self.headers[c])
                .chain(self.rows.iter().map(|r| &r[c]))
                .map(|s| display_width(s))
                .max()
                .unwrap_or(0)
        };
        let widths: Vec<usize> = (0..self.headers.len()).map(width).collect();
        let mut out = String::new();
        let mut line = |cells: &[String]| {
            let mut l = " ".repeat(indent);
            for (c, cell) in cells.iter().enumerate() {
                let pad = widths[c] - display_width(cell);
                let last = c + 1 == cells.len();
                match self.align[c] {
                    Align::Right => {
                        l.push_str(&" ".repeat(pad));
                        l.push_str(cell);
                    }
                    Align::Left => {
                        l.push_str(cell);
                        if !last {
                            l.push_str(&" ".repeat(pad));
                        }
                    }
                }
                if !last {
                    l.push_str("  ");
                }
            }
            let _ = writeln!(out, "{}", l.trim_end());
        };
        line(&self.headers);
        for r in &self.rows {
            line(r);
        }
        out
    }
}

/// The number of columns a cell takes: its characters less combining marks (the bar of δ̄).
fn display_width(s: &str) -> usize {
    s.chars()
        .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
        .count()
}

pub use accalib_report::sci;

/// The shortest decimal of a number that reads back the same, in scientific notation outside
/// [1e-3, 1e5) (`1e-5`, `0.02`, `0`).
pub fn short(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// [`sci`] for an optional value, `none` when absent.
pub fn sci_opt(v: Option<f64>, digits: usize, none: &str) -> String {
    v.map_or_else(|| none.to_string(), |v| sci(v, digits))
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
    fn table_aligns_columns() {
        let mut t = Table::new(&[("name", Align::Left), ("value", Align::Right)]);
        t.row(vec!["a".into(), "1.0".into()]);
        t.row(vec!["longer".into(), "-22.5".into()]);
        assert_eq!(
            t.render(2),
            "  name    value\n  a         1.0\n  longer  -22.5\n"
        );
    }

    #[test]
    fn combining_marks_take_no_column() {
        let mut t = Table::new(&[("δ̄", Align::Left), ("x", Align::Left)]);
        t.row(vec!["ab".into(), "1".into()]);
        assert_eq!(t.render(0), "δ̄   x\nab  1\n");
    }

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
