//! Rows of a recording (docs/method.md 8.2): a range `A..B` of row numbers from 0 or percentages
//! (`..60%`), for every raw calibration (`--rows`), the hold-out rows (`--holdout-rows`) and the
//! gyro stage; [`crate::recording::RecordingSource::rows`] reads only those rows of a source.
//!
//! Entry points: [`RowRange`], [`RowBound`].

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// One end of a row range: a row number from 0, or a percentage of the recording's rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RowBound {
    /// A row number from 0 (the first data row is 0).
    Row(usize),
    /// A percentage of the rows (0 to 100), rounded down to a row.
    Percent(f64),
}

impl RowBound {
    pub(crate) fn resolve(self, total: usize) -> usize {
        match self {
            RowBound::Row(r) => r,
            RowBound::Percent(p) => ((p / 100.0) * total as f64).floor() as usize,
        }
    }

    fn parse(s: &str, what: &str) -> Result<RowBound> {
        let bad = |why: String| Error::InvalidOption {
            option: "rows".into(),
            reason: format!(
                "the {what} `{s}` {why}; write A..B with row numbers from 0 (`0..30705`) or percentages (`..60%`, `60%..`)"
            ),
        };
        if let Some(p) = s.strip_suffix('%') {
            let v: f64 = p
                .trim()
                .parse()
                .map_err(|_| bad("is not a percentage".into()))?;
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return Err(bad("is not between 0% and 100%".into()));
            }
            Ok(RowBound::Percent(v))
        } else {
            s.trim()
                .parse::<usize>()
                .map(RowBound::Row)
                .map_err(|_| bad("is not a row number".into()))
        }
    }
}

/// The rows of a recording to use, `start ≤ row < end` (`A..B`; either end may be left out,
/// or given as a percentage: `..60%` is the first 60 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RowRange {
    /// The first row (default the first of the recording).
    pub start: Option<RowBound>,
    /// The row after the last (default the end of the recording).
    pub end: Option<RowBound>,
}

impl RowRange {
    /// Rows `start ≤ row < end`, by number.
    pub fn rows(start: usize, end: usize) -> RowRange {
        RowRange {
            start: Some(RowBound::Row(start)),
            end: Some(RowBound::Row(end)),
        }
    }

    /// The first `percent` % of the rows.
    pub fn first_percent(percent: f64) -> RowRange {
        RowRange {
            start: None,
            end: Some(RowBound::Percent(percent)),
        }
    }

    /// Whether a bound is a percentage (the number of rows is needed).
    pub(crate) fn needs_total(&self) -> bool {
        matches!(self.start, Some(RowBound::Percent(_)))
            || matches!(self.end, Some(RowBound::Percent(_)))
    }

    /// The rows as numbers for a recording of `total` rows, checked: a nonempty range inside
    /// the recording.
    pub fn resolve(&self, total: usize) -> Result<(usize, usize)> {
        let a = self.start.map_or(0, |b| b.resolve(total));
        let b = self.end.map_or(total, |b| b.resolve(total));
        if a >= b || a >= total {
            return Err(Error::InvalidOption {
                option: "rows".into(),
                reason: format!(
                    "the rows {a}..{b} hold no row of the recording ({total} rows, numbered from 0); give a range A..B with A < B ≤ {total}"
                ),
            });
        }
        Ok((a, b.min(total)))
    }
}

impl std::str::FromStr for RowRange {
    type Err = Error;
    /// `A..B`, `A..`, `..B`, with row numbers from 0 or percentages (`..60%`).
    fn from_str(s: &str) -> Result<RowRange> {
        let Some((a, b)) = s.split_once("..") else {
            return Err(Error::InvalidOption {
                option: "rows".into(),
                reason: format!(
                    "`{s}` is not a row range; write A..B with row numbers from 0 (`0..30705`) or percentages (`..60%`, `60%..`)"
                ),
            });
        };
        let bound = |x: &str, what: &str| -> Result<Option<RowBound>> {
            if x.trim().is_empty() {
                Ok(None)
            } else {
                RowBound::parse(x.trim(), what).map(Some)
            }
        };
        let r = RowRange {
            start: bound(a, "start")?,
            end: bound(b, "end")?,
        };
        if let (Some(RowBound::Row(x)), Some(RowBound::Row(y))) = (r.start, r.end)
            && x >= y
        {
            return Err(Error::InvalidOption {
                option: "rows".into(),
                reason: format!("the range `{s}` is empty: the start must be below the end"),
            });
        }
        if let (Some(RowBound::Percent(x)), Some(RowBound::Percent(y))) = (r.start, r.end)
            && x >= y
        {
            return Err(Error::InvalidOption {
                option: "rows".into(),
                reason: format!("the range `{s}` is empty: the start must be below the end"),
            });
        }
        Ok(r)
    }
}

impl RowRange {
    /// The rows not in this range, when they are one range (`..B` → `B..`, `A..` → `..A`);
    /// `None` for a range with both ends (the rest is two pieces) or none.
    pub fn complement(&self) -> Option<RowRange> {
        match (self.start, self.end) {
            (None, Some(b)) => Some(RowRange {
                start: Some(b),
                end: None,
            }),
            (Some(a), None) => Some(RowRange {
                start: None,
                end: Some(a),
            }),
            _ => None,
        }
    }
}

impl std::fmt::Display for RowRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b = |x: Option<RowBound>| match x {
            None => String::new(),
            Some(RowBound::Row(r)) => r.to_string(),
            Some(RowBound::Percent(p)) => format!("{p}%"),
        };
        write!(f, "{}..{}", b(self.start), b(self.end))
    }
}
