//! Sign-off against a specification (docs/method.md 12.2): limits on each estimated parameter
//! and on each guaranteed half-width, per plan, and the verdict of a unit with its reasons.
//!
//! The spec file is JSON:
//!
//! ```json
//! {
//!   "format": "accalib.spec/1",
//!   "plans": {
//!     "optimal18": {
//!       "bias": {"min": -0.5, "max": 0.5, "max_half_width": 0.002},
//!       "scale_error": {"min": -0.02, "max": 0.02, "max_half_width": 1e-4},
//!       "skew_12": {"min": -0.01, "max": 0.01},
//!       "holdout_rms": {"max": 1e-4}
//!     },
//!     "*": {"bias": {"max_half_width": 0.01}}
//!   }
//! }
//! ```
//!
//! A plan's section is used for the units calibrated with that plan (by its name), `"*"` for
//! the others. Its keys are the parameters (`bias_1` … `skew_23`, docs/method.md 2.2) or a
//! group for all three (`bias`, `scale_error`, `skew`; a parameter's own entry wins), with
//! `min`, `max` (the reading unit for biases, the calibration file's unit; dimensionless scale
//! errors; skew angles in rad) and `max_half_width` (same units); and `holdout_rms` with `max`
//! (the RMS of |f|/g' − 1 over the hold-out recording's static poses).
//!
//! A limit on a parameter is a limit on its **guaranteed interval**: the unit passes only when
//! the whole interval lies within [min, max], so the true parameter is within the spec under
//! the budget (without a guarantee the estimate is compared, and the verdict is
//! `no-guarantee` anyway).
//!
//! The verdict ([`Verdict`]): `error` when the unit could not be calibrated; `no-guarantee`
//! when it was, without guaranteed intervals (the reason says why); `fail` when a check of the
//! calibration failed (not converged, inconsistent positions, the gyro's checks) or a limit is
//! not met; `pass` otherwise.
//!
//! Entry points: [`Spec`], [`read_spec`], [`parse_spec`], [`Limits`], [`Limit`], [`Verdict`],
//! [`sign_off`], [`check_verdict`], [`apply_spec`], [`resign`], [`check_failures`],
//! [`gyro_failures`].

use crate::error::{Error, Result};
use crate::io::columns::quote;
use crate::io::number::{Notation, Rounding, format};
use crate::method::param::{PARAM_COUNT, Param};
use crate::pipeline::Calibration;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The format tag of a spec file.
pub const SPEC_FORMAT: &str = "accalib.spec/1";

/// The limits of one quantity; each is optional.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limit {
    /// The lowest value allowed.
    #[serde(default)]
    pub min: Option<f64>,
    /// The highest value allowed.
    #[serde(default)]
    pub max: Option<f64>,
    /// The largest guaranteed half-width allowed.
    #[serde(default)]
    pub max_half_width: Option<f64>,
}

impl Limit {
    /// A limit on the estimate's interval `[lo, hi]`.
    pub fn range(min: Option<f64>, max: Option<f64>) -> Limit {
        Limit {
            min,
            max,
            max_half_width: None,
        }
    }

    fn merged_over(self, group: Limit) -> Limit {
        Limit {
            min: self.min.or(group.min),
            max: self.max.or(group.max),
            max_half_width: self.max_half_width.or(group.max_half_width),
        }
    }

    fn is_empty(&self) -> bool {
        self.min.is_none() && self.max.is_none() && self.max_half_width.is_none()
    }
}

/// The limits of one plan: one per parameter (groups already spread), and the hold-out error.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Limits {
    /// Per parameter, in the order of docs/method.md 2.2.
    pub params: [Limit; PARAM_COUNT],
    /// The largest RMS hold-out error allowed (dimensionless, relative to g').
    pub holdout_rms: Option<f64>,
}

/// A specification: the limits of each plan, by plan name (`"*"` for any other plan).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spec {
    /// (plan name, its limits), in the file's order.
    pub plans: Vec<(String, Limits)>,
}

impl Spec {
    /// The limits for units calibrated with `plan`: its own section, else `"*"`.
    pub fn limits(&self, plan: &str) -> Option<&Limits> {
        self.plans
            .iter()
            .find(|(p, _)| p == plan)
            .or_else(|| self.plans.iter().find(|(p, _)| p == "*"))
            .map(|(_, l)| l)
    }
}

/// Read a spec file ([`parse_spec`]).
pub fn read_spec(path: &Path) -> Result<Spec> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::io(path, e, "cannot read the spec"))?;
    parse_spec(&text, &path.display().to_string())
}

fn spec_error(label: &str, message: String) -> Error {
    Error::Parse {
        path: label.to_string(),
        line: None,
        column: None,
        message,
    }
}

const GROUPS: [(&str, usize); 3] = [("bias", 0), ("scale_error", 3), ("skew", 6)];

/// Parse a spec (`label` names it in messages). Every key is checked: an unknown plan
/// section key, parameter or limit is refused with the ones allowed, and every number must be
/// finite, `min` ≤ `max`, a half-width limit positive.
pub fn parse_spec(text: &str, label: &str) -> Result<Spec> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| Error::Parse {
        path: label.to_string(),
        line: Some(e.line()),
        column: Some(e.column()),
        message: format!("the spec is not valid JSON: {e}"),
    })?;
    let serde_json::Value::Object(top) = value else {
        return Err(spec_error(
            label,
            "the spec must be a JSON object with the key `plans` (`{\"plans\": {\"optimal18\": {\"bias\": {\"max_half_width\": 0.01}}}}`)".into(),
        ));
    };
    for (k, v) in &top {
        match k.as_str() {
            "format" if v.as_str() == Some(SPEC_FORMAT) => {}
            "format" => {
                return Err(spec_error(
                    label,
                    format!("the spec's format is {v}; this version reads `{SPEC_FORMAT}`"),
                ));
            }
            "plans" => {}
            other => {
                return Err(spec_error(
                    label,
                    format!(
                        "unknown key `{}` in the spec; the keys are `format` and `plans`",
                        quote(other)
                    ),
                ));
            }
        }
    }
    let Some(serde_json::Value::Object(plans)) = top.get("plans") else {
        return Err(spec_error(
            label,
            "the spec has no `plans` object; give the limits of each plan under `plans` (a plan's name, or `*` for any plan)".into(),
        ));
    };
    let mut out = Vec::new();
    for (plan, section) in plans {
        let serde_json::Value::Object(section) = section else {
            return Err(spec_error(
                label,
                format!(
                    "the section of plan `{}` must be an object of limits",
                    quote(plan)
                ),
            ));
        };
        let mut groups = [Limit::default(); 3];
        let mut own: [Option<Limit>; PARAM_COUNT] = [None; PARAM_COUNT];
        let mut limits = Limits::default();
        for (key, v) in section {
            let what = format!("plan `{}`, `{}`", quote(plan), quote(key));
            if key == "holdout_rms" {
                let l: Limit = limit(v, label, &what)?;
                if l.min.is_some() || l.max_half_width.is_some() || l.max.is_none() {
                    return Err(spec_error(
                        label,
                        format!("{what}: give only `max` (the largest RMS hold-out error)"),
                    ));
                }
                limits.holdout_rms = l.max;
                continue;
            }
            if let Some((_, k)) = GROUPS.iter().find(|(g, _)| g == key) {
                groups[k / 3] = limit(v, label, &what)?;
                continue;
            }
            match Param::ALL.iter().find(|p| p.name() == key) {
                Some(p) => own[p.index()] = Some(limit(v, label, &what)?),
                None => {
                    return Err(spec_error(
                        label,
                        format!(
                            "unknown key `{}` in the section of plan `{}`; the keys are a parameter ({}), a group (bias, scale_error, skew) or holdout_rms",
                            quote(key),
                            quote(plan),
                            Param::ALL.map(Param::name).join(", ")
                        ),
                    ));
                }
            }
        }
        for j in 0..PARAM_COUNT {
            limits.params[j] = own[j].unwrap_or_default().merged_over(groups[j / 3]);
        }
        out.push((plan.clone(), limits));
    }
    if out.is_empty() {
        return Err(spec_error(
            label,
            "the spec's `plans` is empty; give the limits of at least one plan (or `*`)".into(),
        ));
    }
    Ok(Spec { plans: out })
}

fn limit(v: &serde_json::Value, label: &str, what: &str) -> Result<Limit> {
    let l: Limit = serde_json::from_value(v.clone()).map_err(|e| {
        spec_error(
            label,
            format!("{what}: {e}; a limit is an object with `min`, `max` and `max_half_width` (numbers, each optional)"),
        )
    })?;
    for (name, x) in [
        ("min", l.min),
        ("max", l.max),
        ("max_half_width", l.max_half_width),
    ] {
        if let Some(x) = x
            && !x.is_finite()
        {
            return Err(spec_error(
                label,
                format!("{what}: `{name}` must be a finite number"),
            ));
        }
    }
    if let (Some(a), Some(b)) = (l.min, l.max)
        && a > b
    {
        return Err(spec_error(
            label,
            format!("{what}: `min` ({a}) is above `max` ({b})"),
        ));
    }
    if l.max_half_width.is_some_and(|h| !(h > 0.0)) {
        return Err(spec_error(
            label,
            format!("{what}: `max_half_width` must be positive"),
        ));
    }
    if l.is_empty() {
        return Err(spec_error(
            label,
            format!("{what}: the limit is empty; give `min`, `max` or `max_half_width`"),
        ));
    }
    Ok(l)
}

/// The outcome of a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Guaranteed, every check passed, within the spec.
    Pass,
    /// Guaranteed, but a check failed or a limit is not met.
    Fail,
    /// Calibrated without guaranteed intervals.
    NoGuarantee,
    /// Not calibrated: the unit's data could not be read or calibrated.
    Error,
}

impl Verdict {
    /// The spelling of the summary: `pass`, `fail`, `no-guarantee`, `error`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
            Verdict::NoGuarantee => "no-guarantee",
            Verdict::Error => "error",
        }
    }

    /// Every verdict, in the order of the summary's counts.
    pub const ALL: [Verdict; 4] = [
        Verdict::Pass,
        Verdict::Fail,
        Verdict::NoGuarantee,
        Verdict::Error,
    ];
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A number of a reason: four significant digits (`8.925e-3`, `5e-3`, `0.0271`).
fn compact(v: f64, rounding: Rounding) -> String {
    format(v, Notation::Short, 4, rounding)
}

/// The checks a calibration must pass (the ones `accalib calibrate` exits 1 for), in words;
/// empty when all pass. `tolerance` is the iteration's, when known.
pub fn check_failures(cal: &Calibration, tolerance: Option<f64>) -> Vec<String> {
    let mut out = Vec::new();
    if cal.stop == crate::method::result::Stop::MaxIterations {
        let u: Vec<f64> = cal.iterations.iter().map(|r| r.update).collect();
        let last = u.last().copied().unwrap_or(f64::NAN);
        let rate = (u.len() >= 2).then(|| u[u.len() - 1] / u[u.len() - 2]);
        out.push(format!(
            "the iteration did not converge in {} iterations (last update {}{}{}); the data may be outside the method's small-error range",
            cal.iterations.len(),
            format(last, Notation::Compact, 3, Rounding::Nearest),
            tolerance.map_or_else(String::new, |t| format!(", tolerance {t:e}")),
            match rate {
                Some(c) if c < 1.0 => format!(
                    "; still contracting by {} per iteration",
                    format(c, Notation::Fixed, 3, Rounding::Nearest)
                ),
                _ => String::new(),
            }
        ));
    }
    if !cal.inconsistent_positions.is_empty() {
        let list: Vec<String> = cal
            .inconsistent_positions
            .iter()
            .map(|p| p.position.to_string())
            .collect();
        let dropped = cal.inconsistent_positions.iter().all(|p| p.dropped);
        out.push(format!(
            "position(s) {} are inconsistent with the error budget{}; check those positions on the stand, or the budget",
            list.join(", "),
            if dropped {
                " (the calibration was redone without them)"
            } else {
                ""
            }
        ));
    }
    if let Some(r) = &cal.no_guarantee {
        out.push(format!("no guarantee: {}", r.message));
    }
    if let Some(g) = &cal.gyro {
        out.extend(gyro_failures(g));
    }
    out
}

/// The gyro's checks, in words (empty when all pass): not converged, or no guarantee.
pub fn gyro_failures(g: &crate::gyro::GyroCalibration) -> Vec<String> {
    let mut out = Vec::new();
    if !g.converged {
        out.push(format!(
            "gyro: the Levenberg–Marquardt fit did not converge in {} steps",
            g.iterations
        ));
    }
    if g.intervals.is_none() {
        out.push(format!(
            "gyro: no guarantee: the data contradict the gyro budget (consistency ratio {})",
            format(g.consistency.ratio, Notation::Fixed, 3, Rounding::Nearest)
        ));
    }
    out
}

/// The verdict of a calibration from its checks alone ([`check_failures`]): `no-guarantee`
/// without guaranteed intervals, `fail` when another check failed, `pass` otherwise; with the
/// reasons.
pub fn check_verdict(cal: &Calibration, tolerance: Option<f64>) -> (Verdict, Vec<String>) {
    let mut reasons = check_failures(cal, tolerance);
    let verdict = if cal.guaranteed.is_none() {
        if cal.no_guarantee.is_none() {
            reasons.push(if cal.budget.is_none() {
                "no guarantee asked for (no budget)".into()
            } else {
                "no guarantee under the budget".into()
            });
        }
        Verdict::NoGuarantee
    } else if reasons.is_empty() {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    (verdict, reasons)
}

/// The verdict of a calibrated unit and its reasons: the checks ([`check_verdict`]), then the
/// spec's limits for its plan ([`apply_spec`]). Without a spec, a unit that passes its checks
/// passes.
pub fn sign_off(
    cal: &Calibration,
    holdout_rms: Option<f64>,
    spec: Option<&Spec>,
    tolerance: Option<f64>,
) -> (Verdict, Vec<String>) {
    let (verdict, reasons) = check_verdict(cal, tolerance);
    let params = Param::ALL.map(|p| super::summary::parameter_interval(cal, p));
    apply_spec(verdict, reasons, &cal.plan, &params, holdout_rms, spec)
}

/// A stored summary row signed off again against `spec` (its checks' verdict and reasons are
/// kept; the limits are applied anew). A row of a unit in error is returned as it is.
pub fn resign(
    mut row: super::summary::UnitSummary,
    spec: Option<&Spec>,
) -> super::summary::UnitSummary {
    if row.check_verdict == Verdict::Error {
        return row;
    }
    let plan = row.plan.clone().unwrap_or_default();
    let (v, r) = apply_spec(
        row.check_verdict,
        row.check_reasons.clone(),
        &plan,
        &row.parameters,
        row.holdout_rms,
        spec,
    );
    row.verdict = v;
    row.reasons = r;
    row
}

/// The limits of `spec` for `plan` applied to the parameters' estimates and guaranteed
/// intervals (each identified parameter's interval within [min, max], its half-width within
/// `max_half_width`) and to the hold-out error; a limit not met makes a `pass` a `fail`, and
/// its reason is added.
pub fn apply_spec(
    verdict: Verdict,
    mut reasons: Vec<String>,
    plan: &str,
    params: &[super::summary::ParamSummary; PARAM_COUNT],
    holdout_rms: Option<f64>,
    spec: Option<&Spec>,
) -> (Verdict, Vec<String>) {
    let mut verdict = verdict;
    let Some(spec) = spec else {
        return (verdict, reasons);
    };
    let Some(limits) = spec.limits(plan) else {
        reasons.push(format!(
            "the spec has no limits for plan `{}` (and no `*` section)",
            quote(plan)
        ));
        if verdict == Verdict::Pass {
            verdict = Verdict::Fail;
        }
        return (verdict, reasons);
    };
    let mut beyond = Vec::new();
    for p in Param::ALL {
        let l = limits.params[p.index()];
        if l.is_empty() {
            continue;
        }
        let row = params[p.index()];
        let Some(value) = row.value else {
            if l.min.is_some() || l.max.is_some() {
                beyond.push(format!(
                    "{} is limited by the spec but plan `{}` does not identify it",
                    p.name(),
                    quote(plan)
                ));
            }
            continue;
        };
        let (lo, hi) = row.interval.unwrap_or((value, value));
        let what = if row.interval.is_some() {
            "guaranteed interval"
        } else {
            "estimate"
        };
        if let Some(min) = l.min
            && lo < min
        {
            beyond.push(if value < min {
                format!(
                    "{} = {} is below the limit {}",
                    p.name(),
                    compact(value, Rounding::Nearest),
                    compact(min, Rounding::Nearest)
                )
            } else {
                format!(
                    "{}: its {what} reaches down to {}, below the limit {} (the estimate {} is inside; the true value may not be)",
                    p.name(),
                    compact(lo, Rounding::Down),
                    compact(min, Rounding::Nearest),
                    compact(value, Rounding::Nearest)
                )
            });
        }
        if let Some(max) = l.max
            && hi > max
        {
            beyond.push(if value > max {
                format!(
                    "{} = {} is above the limit {}",
                    p.name(),
                    compact(value, Rounding::Nearest),
                    compact(max, Rounding::Nearest)
                )
            } else {
                format!(
                    "{}: its {what} reaches up to {}, above the limit {} (the estimate {} is inside; the true value may not be)",
                    p.name(),
                    compact(hi, Rounding::Up),
                    compact(max, Rounding::Nearest),
                    compact(value, Rounding::Nearest)
                )
            });
        }
        if let (Some(m), Some(h)) = (l.max_half_width, row.half_width)
            && h > m
        {
            beyond.push(format!(
                "{}: the guaranteed half-width {} is above the limit {}",
                p.name(),
                compact(h, Rounding::Up),
                compact(m, Rounding::Nearest)
            ));
        }
    }
    if let Some(m) = limits.holdout_rms {
        match holdout_rms {
            Some(r) if r > m => beyond.push(format!(
                "the hold-out error {} (RMS of |f|/g' - 1) is above the limit {}",
                compact(r, Rounding::Up),
                compact(m, Rounding::Nearest)
            )),
            Some(_) => {}
            None => beyond.push(
                "the spec limits the hold-out error but the unit has no hold-out recording".into(),
            ),
        }
    }
    if !beyond.is_empty() && verdict == Verdict::Pass {
        verdict = Verdict::Fail;
    }
    reasons.extend(beyond);
    (verdict, reasons)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_spread_and_own_entries_win() {
        let s = parse_spec(
            r#"{"format": "accalib.spec/1", "plans": {"optimal18": {"bias": {"min": -1, "max": 1, "max_half_width": 0.01}, "bias_2": {"max": 2}, "holdout_rms": {"max": 1e-4}}, "*": {"skew": {"max_half_width": 1e-3}}}}"#,
            "s.json",
        )
        .unwrap();
        let l = s.limits("optimal18").unwrap();
        assert_eq!(
            l.params[0],
            Limit {
                min: Some(-1.0),
                max: Some(1.0),
                max_half_width: Some(0.01)
            }
        );
        assert_eq!(
            l.params[1],
            Limit {
                min: Some(-1.0),
                max: Some(2.0),
                max_half_width: Some(0.01)
            }
        );
        assert!(l.params[3].is_empty());
        assert_eq!(l.holdout_rms, Some(1e-4));
        let any = s.limits("six").unwrap();
        assert_eq!(any.params[6].max_half_width, Some(1e-3));
        assert!(
            parse_spec(r#"{"plans": {"six": {"bias": {"max": 1}}}}"#, "s")
                .unwrap()
                .limits("optimal18")
                .is_none()
        );
    }

    #[test]
    fn refusals_say_what_is_allowed() {
        let cases = [
            ("[1]", "must be a JSON object"),
            ("{\"plan\": {}}", "unknown key `plan`"),
            ("{\"plans\": {}}", "is empty"),
            (
                "{\"format\": \"x\", \"plans\": {\"*\": {}}}",
                "this version reads",
            ),
            (
                "{\"plans\": {\"*\": {\"bias_4\": {\"max\": 1}}}}",
                "unknown key `bias_4`",
            ),
            (
                "{\"plans\": {\"*\": {\"bias\": {\"maximum\": 1}}}}",
                "unknown field `maximum`",
            ),
            (
                "{\"plans\": {\"*\": {\"bias\": {\"min\": 2, \"max\": 1}}}}",
                "is above `max`",
            ),
            (
                "{\"plans\": {\"*\": {\"bias\": {\"max_half_width\": 0}}}}",
                "must be positive",
            ),
            ("{\"plans\": {\"*\": {\"bias\": {}}}}", "the limit is empty"),
            (
                "{\"plans\": {\"*\": {\"holdout_rms\": {\"min\": 0}}}}",
                "give only `max`",
            ),
            ("{\"plans\": {\"*\": 3}}", "must be an object of limits"),
            ("{\"plans\": ", "not valid JSON"),
        ];
        for (text, want) in cases {
            let e = parse_spec(text, "s.json").unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
    }
}
