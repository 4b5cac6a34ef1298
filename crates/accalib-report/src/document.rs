//! A report as a list of blocks (lines, headings, tables), rendered as text for the command
//! line and Python's `str`, or as HTML for a notebook: one report, two renderings of the same
//! cells.
//!
//! Entry points: [`Report`], [`Block`].

use crate::table::{Table, escape};

/// One part of a report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A line of text (its leading spaces are the indentation of the text form).
    Line(String),
    /// A section heading (a blank line before it in the text form).
    Heading(String),
    /// A table, indented by this many spaces in the text form.
    Table(Table, usize),
}

/// A report: blocks in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    blocks: Vec<Block>,
}

impl Report {
    /// An empty report.
    pub fn new() -> Report {
        Report::default()
    }

    /// Append a line.
    pub fn line(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Line(text.into()));
    }

    /// Append a section heading.
    pub fn heading(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Heading(text.into()));
    }

    /// Append a table indented by `indent` spaces.
    pub fn table(&mut self, table: Table, indent: usize) {
        self.blocks.push(Block::Table(table, indent));
    }

    /// Append the blocks of another report.
    pub fn append(&mut self, other: Report) {
        self.blocks.extend(other.blocks);
    }

    /// The blocks.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// The report as text, every line ending in a newline.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for b in &self.blocks {
            match b {
                Block::Line(l) => {
                    s.push_str(l);
                    s.push('\n');
                }
                Block::Heading(h) => {
                    s.push('\n');
                    s.push_str(h);
                    s.push('\n');
                }
                Block::Table(t, indent) => s.push_str(&t.render(*indent)),
            }
        }
        s
    }

    /// The report as HTML: headings `<h4>`, lines `<p>`, tables `<table>`, in one `<div>`.
    pub fn to_html(&self) -> String {
        let mut s = String::from("<div class=\"accalib-report\">");
        for b in &self.blocks {
            match b {
                Block::Line(l) if l.trim().is_empty() => {}
                Block::Line(l) => {
                    s.push_str("<p>");
                    s.push_str(&escape(l.trim()));
                    s.push_str("</p>");
                }
                Block::Heading(h) => {
                    s.push_str("<h4>");
                    s.push_str(&escape(h));
                    s.push_str("</h4>");
                }
                Block::Table(t, _) => s.push_str(&t.to_html()),
            }
        }
        s.push_str("</div>");
        s
    }
}
