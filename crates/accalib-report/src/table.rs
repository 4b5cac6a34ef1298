//! Aligned tables of the reports: one table renders as text (columns separated by two spaces,
//! the CLI and Python's `str`) and as HTML (Python's `_repr_html_`), from the same cells.
//!
//! Entry points: [`Table`], [`Align`].

use std::fmt::Write as _;

/// Column alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Left aligned (text).
    Left,
    /// Right aligned (numbers).
    Right,
}

/// A table with a header row.
#[derive(Debug, Clone, PartialEq)]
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

    /// The rows so far.
    pub fn rows(&self) -> &[Vec<String>] {
        &self.rows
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

    /// The table as an HTML `<table>` (cells escaped, numbers right-aligned).
    pub fn to_html(&self) -> String {
        let mut s = String::from("<table><thead><tr>");
        for h in &self.headers {
            let _ = write!(s, "<th>{}</th>", escape(h));
        }
        s.push_str("</tr></thead><tbody>");
        for r in &self.rows {
            s.push_str("<tr>");
            for (c, cell) in r.iter().enumerate() {
                match self.align[c] {
                    Align::Right => {
                        let _ = write!(s, "<td style=\"text-align:right\">{}</td>", escape(cell));
                    }
                    Align::Left => {
                        let _ = write!(s, "<td>{}</td>", escape(cell));
                    }
                }
            }
            s.push_str("</tr>");
        }
        s.push_str("</tbody></table>");
        s
    }
}

/// The number of columns a cell takes: its characters less combining marks (the bar of δ̄).
fn display_width(s: &str) -> usize {
    s.chars()
        .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
        .count()
}

/// Text escaped for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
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
        assert!(
            t.to_html()
                .contains("<td style=\"text-align:right\">-22.5</td>")
        );
    }

    #[test]
    fn combining_marks_take_no_column() {
        let mut t = Table::new(&[("δ̄", Align::Left), ("x", Align::Left)]);
        t.row(vec!["ab".into(), "1<2".into()]);
        assert_eq!(t.render(0), "δ̄   x\nab  1<2\n");
        assert!(t.to_html().contains("1&lt;2"));
    }
}
