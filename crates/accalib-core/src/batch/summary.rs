//! The summary of a batch (docs/method.md 12.3): one row per unit with its verdict and reason,
//! every parameter with its guaranteed interval, the hold-out error and the fleet's robust
//! z-scores; written as CSV (`summary.csv`) and JSON lines (`summary.jsonl`). Every number is
//! printed by [`crate::io::number`]: estimates to the nearest, interval ends outward,
//! half-widths up.
//!
//! [`parameter_interval`] is the one place a parameter's interval is read from a calibration.
//!
//! Entry points: [`UnitSummary`], [`ParamSummary`], [`parameter_interval`], [`csv_header`],
//! [`csv_row`], [`json_line`].

use crate::batch::spec::Verdict;
use crate::io::number::{Notation, Rounding, format, interval_of};
use crate::method::param::{PARAM_COUNT, Param};
use crate::pipeline::Calibration;
use serde::{Deserialize, Serialize};

/// Significant digits after the first of the summary's numbers (scientific notation).
pub const SUMMARY_DIGITS: usize = 9;

/// One parameter of a unit: its estimate and its guaranteed interval.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamSummary {
    /// The estimate, when the plan identifies the parameter.
    pub value: Option<f64>,
    /// The guaranteed half-width, when there is a guarantee.
    pub half_width: Option<f64>,
    /// The guaranteed interval `[lo, hi]` that contains the true parameter.
    pub interval: Option<(f64, f64)>,
}

/// A parameter's estimate and guaranteed interval in a calibration: the guaranteed interval
/// itself (`guaranteed.intervals`, not centred on the estimate in general, docs/method.md
/// 4.14), or for a file written before the intervals were kept, `value ± half-width` computed
/// outward ([`interval_of`]). The batch's summary, sign-off and fleet picture read every
/// interval here.
pub fn parameter_interval(cal: &Calibration, p: Param) -> ParamSummary {
    let i = p.index() % 3;
    let g = cal.guaranteed.as_ref();
    let (value, half_width) = match p.index() / 3 {
        0 => (Some(cal.parameters.bias[i]), g.and_then(|g| g.bias[i])),
        1 => (
            Some(cal.parameters.scale_error[i]),
            g.and_then(|g| g.scale_error[i]),
        ),
        _ => (cal.parameters.skew_rad[i], g.and_then(|g| g.skew_rad[i])),
    };
    let value = value.filter(|_| cal.identified[p.index()]);
    let half_width = half_width.filter(|_| value.is_some());
    ParamSummary {
        value,
        half_width,
        interval: value.zip(half_width).map(|(v, h)| {
            g.and_then(|g| g.intervals.get(p.index()))
                .map_or_else(|| interval_of(v, h), |[lo, hi]| (lo, hi))
        }),
    }
}

/// One unit of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitSummary {
    /// The unit's name.
    pub unit: String,
    /// Its verdict.
    pub verdict: Verdict,
    /// Why (empty for a plain pass): the failed checks, the limits not met, the error.
    pub reasons: Vec<String>,
    /// The verdict of the calibration's own checks, before the spec's limits (a rerun with
    /// another spec signs the row off again from it, [`crate::batch::spec::resign`]).
    pub check_verdict: Verdict,
    /// The reasons of the checks alone.
    pub check_reasons: Vec<String>,
    /// What the production engineer should know even when the unit passes (positions recorded
    /// out of the plan's order, ...).
    #[serde(default)]
    pub notes: Vec<String>,
    /// The plan it was calibrated with.
    #[serde(default)]
    pub plan: Option<String>,
    /// g' in its reading unit.
    #[serde(default)]
    pub g: Option<f64>,
    /// The nine parameters, in the order of docs/method.md 2.2.
    pub parameters: [ParamSummary; PARAM_COUNT],
    /// The RMS of |f|/g' − 1 over the static poses of its hold-out recording.
    #[serde(default)]
    pub holdout_rms: Option<f64>,
    /// The calibration file written (its name in the output folder).
    #[serde(default)]
    pub file: Option<String>,
}

impl UnitSummary {
    /// The row of a unit that could not be calibrated.
    pub fn error(unit: &str, reason: String) -> UnitSummary {
        UnitSummary {
            unit: unit.to_string(),
            verdict: Verdict::Error,
            reasons: vec![reason.clone()],
            check_verdict: Verdict::Error,
            check_reasons: vec![reason],
            notes: Vec::new(),
            plan: None,
            g: None,
            parameters: [ParamSummary::default(); PARAM_COUNT],
            holdout_rms: None,
            file: None,
        }
    }

    /// The row of a calibrated unit, signed off against `spec` (its checks' verdict and
    /// reasons are [`crate::batch::spec::check_verdict`]'s).
    pub fn of(
        unit: &str,
        cal: &Calibration,
        (check_verdict, check_reasons): (Verdict, Vec<String>),
        notes: Vec<String>,
        holdout_rms: Option<f64>,
        spec: Option<&crate::batch::spec::Spec>,
    ) -> UnitSummary {
        let row = UnitSummary {
            unit: unit.to_string(),
            verdict: check_verdict,
            reasons: check_reasons.clone(),
            check_verdict,
            check_reasons,
            notes,
            plan: Some(cal.plan.clone()),
            g: Some(cal.g),
            parameters: Param::ALL.map(|p| parameter_interval(cal, p)),
            holdout_rms,
            file: None,
        };
        crate::batch::spec::resign(row, spec)
    }

    /// The reasons as one text (`; ` between them).
    pub fn reason(&self) -> String {
        self.reasons.join("; ")
    }

    /// Whether the unit has a calibration (every verdict but `error`).
    pub fn calibrated(&self) -> bool {
        self.verdict != Verdict::Error
    }
}

fn estimate(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| {
        format(v, Notation::Scientific, SUMMARY_DIGITS, Rounding::Nearest)
    })
}

fn rounded(v: Option<f64>, r: Rounding) -> String {
    v.map_or_else(String::new, |v| {
        format(v, Notation::Scientific, SUMMARY_DIGITS, r)
    })
}

fn z_text(z: Option<f64>) -> String {
    z.map_or_else(String::new, |z| {
        format(z, Notation::Fixed, 2, Rounding::Nearest)
    })
}

/// The columns of `summary.csv`: `unit`, `verdict`, `reason`, `suspect`, `notes`, `plan`,
/// `g`, `holdout_rms`, then for every parameter its estimate, `_lo`, `_hi`, `_half_width`
/// and `_z` (the fleet's robust z-score), then `file`.
pub fn csv_header() -> Vec<String> {
    let mut h: Vec<String> = [
        "unit",
        "verdict",
        "reason",
        "suspect",
        "notes",
        "plan",
        "g",
        "holdout_rms",
    ]
    .map(String::from)
    .to_vec();
    for p in Param::ALL {
        let n = p.name();
        h.push(n.to_string());
        for s in ["lo", "hi", "half_width", "z"] {
            h.push(format!("{n}_{s}"));
        }
    }
    h.push("file".into());
    h
}

/// A unit's cells of `summary.csv` (in [`csv_header`]'s order), with its fleet z-scores and
/// the parameters it is suspect on.
pub fn csv_row(
    row: &UnitSummary,
    z: &[Option<f64>; PARAM_COUNT],
    suspect: &[Param],
) -> Vec<String> {
    let mut c = vec![
        row.unit.clone(),
        row.verdict.as_str().to_string(),
        row.reason(),
        suspect
            .iter()
            .map(|p| p.name())
            .collect::<Vec<_>>()
            .join(" "),
        row.notes.join("; "),
        row.plan.clone().unwrap_or_default(),
        estimate(row.g),
        rounded(row.holdout_rms, Rounding::Up),
    ];
    for (k, p) in row.parameters.iter().enumerate() {
        c.push(estimate(p.value));
        c.push(rounded(p.interval.map(|i| i.0), Rounding::Down));
        c.push(rounded(p.interval.map(|i| i.1), Rounding::Up));
        c.push(rounded(p.half_width, Rounding::Up));
        c.push(z_text(z[k]));
    }
    c.push(row.file.clone().unwrap_or_default());
    c
}

/// A number of the JSON line: the printed text (a valid JSON number) or `null`.
fn json_number(text: String) -> String {
    if text.is_empty() || text == "NaN" || text.contains("inf") {
        "null".into()
    } else {
        text
    }
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

/// A unit's line of `summary.jsonl`: the same content as its CSV row, as one JSON object
/// (`parameters` keyed by name, each with `value`, `lo`, `hi`, `half_width`, `z`).
pub fn json_line(row: &UnitSummary, z: &[Option<f64>; PARAM_COUNT], suspect: &[Param]) -> String {
    let list = |v: &[String]| {
        format!(
            "[{}]",
            v.iter()
                .map(|s| json_string(s))
                .collect::<Vec<_>>()
                .join(",")
        )
    };
    let opt_str = |s: &Option<String>| s.as_deref().map_or("null".into(), json_string);
    let mut s = format!(
        "{{\"unit\":{},\"verdict\":\"{}\",\"reason\":{},\"reasons\":{},\"suspect\":{},\"notes\":{},\"plan\":{},\"g\":{},\"holdout_rms\":{},\"parameters\":{{",
        json_string(&row.unit),
        row.verdict.as_str(),
        json_string(&row.reason()),
        list(&row.reasons),
        list(
            &suspect
                .iter()
                .map(|p| p.name().to_string())
                .collect::<Vec<_>>()
        ),
        list(&row.notes),
        opt_str(&row.plan),
        json_number(estimate(row.g)),
        json_number(rounded(row.holdout_rms, Rounding::Up)),
    );
    for (k, p) in row.parameters.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        s.push_str(&format!(
            "\"{}\":{{\"value\":{},\"lo\":{},\"hi\":{},\"half_width\":{},\"z\":{}}}",
            Param::ALL[k].name(),
            json_number(estimate(p.value)),
            json_number(rounded(p.interval.map(|i| i.0), Rounding::Down)),
            json_number(rounded(p.interval.map(|i| i.1), Rounding::Up)),
            json_number(rounded(p.half_width, Rounding::Up)),
            json_number(z_text(z[k])),
        ));
    }
    s.push_str(&format!("}},\"file\":{}}}", opt_str(&row.file)));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row() -> UnitSummary {
        let mut r = UnitSummary::error("u1", "cannot read".into());
        r.verdict = Verdict::Pass;
        r.reasons.clear();
        r.check_verdict = Verdict::Pass;
        r.check_reasons.clear();
        r.parameters[0] = ParamSummary {
            value: Some(0.012345678912345),
            half_width: Some(1.00000000001e-4),
            interval: Some(interval_of(0.012345678912345, 1.00000000001e-4)),
        };
        r
    }

    #[test]
    fn printed_intervals_contain_the_computed_ones() {
        let r = row();
        let z = [Some(1.234); PARAM_COUNT];
        let cells = csv_row(&r, &z, &[Param::Bias1]);
        assert_eq!(cells.len(), csv_header().len());
        let (lo, hi) = r.parameters[0].interval.unwrap();
        assert!(cells[9].parse::<f64>().unwrap() <= lo);
        assert!(cells[10].parse::<f64>().unwrap() >= hi);
        assert!(cells[11].parse::<f64>().unwrap() >= 1.00000000001e-4);
        assert_eq!(cells[12], "1.23");
        assert_eq!(cells[3], "bias_1");
        let line = json_line(&r, &z, &[Param::Bias1]);
        let v: serde_json::Value = serde_json::from_str(&line).unwrap();
        assert_eq!(v["verdict"], "pass");
        assert!(v["parameters"]["bias_1"]["lo"].as_f64().unwrap() <= lo);
        assert!(v["parameters"]["skew_23"]["value"].is_null());
        assert_eq!(v["suspect"][0], "bias_1");
    }
}
