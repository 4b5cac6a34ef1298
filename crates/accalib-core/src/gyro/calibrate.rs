//! The gyro stage as one call (docs/method.md 10): bias and g-sensitivity from the static
//! intervals, the matrix from the motions between poses and the annotated rotations, the
//! first-order guaranteed intervals, the consistency check, and the result.
//!
//! Entry points: [`calibrate_gyro`], [`evaluate_motions`].

use crate::error::{Error, Result};
use crate::gyro::bounds::Linearised;
use crate::gyro::budget::{
    BudgetEntry, BudgetSource, DEFAULT_DIRECTION_ERROR, DEFAULT_ROTATION_ANGLE_ERROR,
    DEFAULT_ROTATION_AXIS_ERROR, EARTH_RATE_RAD_S, GYRO_GUARANTEE_STATEMENT, GyroBudgetUsed,
};
use crate::gyro::input::{
    AccelReference, GyroRecording, KnownRotation, RotationKind, Span, StaticInterval,
    check_recording, span,
};
use crate::gyro::integrate::{integrate, log_so3};
use crate::gyro::lm::levenberg_marquardt;
use crate::gyro::motions::{Motion, Rotation, RowBudget, analyse, residuals, vertical_basis};
use crate::gyro::options::{
    GSensitivity, GSensitivityStatus, GYRO_METHOD_RANGE, GYRO_RANK_TOLERANCE, GyroEstimator,
    GyroMethod, GyroOptions, MIN_ROTATION_SENSITIVITY, SPREAD_LIMIT,
};
use crate::gyro::param::{GYRO_PARAM_COUNT, GyroParam};
use crate::gyro::result::{
    GyroCalibration, GyroConsistency, GyroIntervals, GyroResiduals, GyroStandardErrors,
    InconsistentRow, MotionCheck, MotionResult, RotationResult, RowKind, StaticResult,
};
use crate::gyro::select::{GyroModelChoice, GyroModelKind, choose, leave_motions_out};
use crate::gyro::statics::{
    StaticFit, StaticFitInput, StaticStats, fit_statics, g_identified, resolution, static_stats,
};
use accalib_model::GyroModel;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn m3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

/// The prepared session: spans, specific forces, static statistics.
struct Prepared {
    force: Vec<Vector3<f64>>,
    statics: Vec<StaticStats>,
    rotations: Vec<(Span, f64, Vector3<f64>)>,
}

fn prepare(
    rec: &GyroRecording<'_>,
    accel: &AccelReference,
    statics: &[StaticInterval],
    rotations: &[KnownRotation],
    motions: bool,
) -> Result<Prepared> {
    check_recording(rec)?;
    if !(accel.g.is_finite() && accel.g > 0.0) {
        return Err(Error::InvalidOption {
            option: "g".into(),
            reason: format!(
                "the accelerometer's g' must be a positive number in its reading unit, got {}",
                accel.g
            ),
        });
    }
    if statics.is_empty() {
        return Err(Error::CountMismatch {
            what: "static intervals".into(),
            expected: 1,
            found: 0,
            hint: "the gyro bias comes from the rests: give the static intervals of the session (the accelerometer detector's kept segments)".into(),
        });
    }
    if (statics.len() < 2 || !motions) && rotations.is_empty() {
        return Err(Error::CountMismatch {
            what: "static intervals".into(),
            expected: 2,
            found: if motions { statics.len() } else { 0 },
            hint: if motions {
                "too few poses: the gyro's scale comes from motions between two static poses or from annotated rotations of known angle; record at least two poses with a motion between them".into()
            } else {
                "the motions are not used, so the gyro's scale needs annotated rotations of known angle or rate; give them, or use the motions between the poses".into()
            },
        });
    }
    let t = rec.times;
    let mut spans = Vec::with_capacity(statics.len());
    for (i, s) in statics.iter().enumerate() {
        spans.push(span(
            t,
            s.start_s,
            s.end_s,
            &format!("static interval {}", i + 1),
            i + 1,
        )?);
    }
    for i in 1..spans.len() {
        if spans[i].first <= spans[i - 1].last {
            return Err(Error::BadPosition {
                position: i + 1,
                message: format!(
                    "static interval {} ({:.3}–{:.3} s) does not start after the end of interval {} ({:.3} s); give the static intervals in time order, without overlaps",
                    i + 1,
                    statics[i].start_s,
                    statics[i].end_s,
                    i,
                    statics[i - 1].end_s
                ),
            });
        }
    }
    let mut rot = Vec::with_capacity(rotations.len());
    for (k, r) in rotations.iter().enumerate() {
        let name = r.name(k + 1);
        let sp = span(t, r.start_s, r.end_s, &name, k + 1)?;
        let value = match r.kind {
            RotationKind::Angle { rad } => rad,
            RotationKind::Rate { rad_per_s } => rad_per_s,
        };
        if !value.is_finite() || value == 0.0 {
            return Err(Error::InvalidOption {
                option: "rotation angle".into(),
                reason: format!(
                    "{name}: the known angle or rate must be a nonzero number, got {value}"
                ),
            });
        }
        if let Some((i, _)) = spans
            .iter()
            .enumerate()
            .find(|(_, s)| s.first <= sp.last && sp.first <= s.last)
        {
            return Err(Error::BadPosition {
                position: k + 1,
                message: format!(
                    "{name} ({:.3}–{:.3} s) overlaps static interval {} ({:.3}–{:.3} s): a rotation is not a rest; fix the section list",
                    r.start_s,
                    r.end_s,
                    i + 1,
                    statics[i].start_s,
                    statics[i].end_s
                ),
            });
        }
        let angle = match r.kind {
            RotationKind::Angle { rad } => rad,
            RotationKind::Rate { rad_per_s } => rad_per_s * (t[sp.last] - t[sp.first]),
        };
        rot.push((sp, angle, Vector3::zeros()));
    }
    let force: Vec<Vector3<f64>> = rec
        .accel
        .iter()
        .map(|a| Vector3::from(accel.model.correct(*a)))
        .collect();
    for (k, (sp, _, up)) in rot.iter_mut().enumerate() {
        let f: Vector3<f64> = (sp.first..=sp.last).map(|i| force[i]).sum::<Vector3<f64>>()
            / (sp.last - sp.first + 1) as f64;
        let ratio = f.norm() / accel.g;
        if !(ratio > 0.5 && ratio < 1.5) {
            return Err(Error::BadPosition {
                position: k + 1,
                message: format!(
                    "{}: the corrected accelerometer mean is {ratio:.3} g', not a turn about the vertical at rest on a table; check the section list and the accelerometer calibration",
                    rotations[k].name(k + 1)
                ),
            });
        }
        *up = f / f.norm();
    }
    let res = resolution(rec.gyro, &spans);
    let stats: Vec<StaticStats> = spans
        .iter()
        .map(|&sp| {
            static_stats(
                rec.gyro,
                &force,
                sp,
                if res.is_finite() { res } else { 0.0 },
            )
        })
        .collect();
    for (i, st) in stats.iter().enumerate() {
        let ratio = st.force.norm() / accel.g;
        if !(ratio > 0.5 && ratio < 1.5) {
            return Err(Error::BadPosition {
                position: i + 1,
                message: format!(
                    "static interval {}: the corrected accelerometer mean is {ratio:.3} g', not a rest; check the accelerometer calibration, its g' and the interval",
                    i + 1
                ),
            });
        }
    }
    Ok(Prepared {
        force,
        statics: stats,
        rotations: rot,
    })
}

/// The motions between consecutive statics and the prepared rotations, with the raw rates
/// corrected by a bias and g-sensitivity.
fn build_rows(
    rec: &GyroRecording<'_>,
    prep: &Prepared,
    bias: &Vector3<f64>,
    gsens: Option<&Matrix3<f64>>,
) -> (Vec<Motion>, Vec<Rotation>) {
    let u_at = |i: usize| -> [f64; 3] {
        let mut u = Vector3::from(rec.gyro[i]) - bias;
        if let Some(g) = gsens {
            u -= g * prep.force[i];
        }
        [u.x, u.y, u.z]
    };
    let f_at = |i: usize| -> [f64; 3] {
        let f = prep.force[i];
        [f.x, f.y, f.z]
    };
    let mut motions = Vec::new();
    for s in 0..prep.statics.len().saturating_sub(1) {
        let a = &prep.statics[s];
        let b = &prep.statics[s + 1];
        let sp = Span {
            first: a.span.last,
            last: b.span.first,
        };
        motions.push(Motion {
            from: s,
            to: s + 1,
            span: sp,
            up_from: a.up,
            up_to: b.up,
            t: rec.times[sp.first..=sp.last].to_vec(),
            u: (sp.first..=sp.last).map(u_at).collect(),
            f: (sp.first..=sp.last).map(f_at).collect(),
        });
    }
    let rotations = prep
        .rotations
        .iter()
        .map(|&(sp, alpha, up)| Rotation {
            span: sp,
            alpha,
            up,
            basis: vertical_basis(&up),
            t: rec.times[sp.first..=sp.last].to_vec(),
            u: (sp.first..=sp.last).map(u_at).collect(),
            f: (sp.first..=sp.last).map(f_at).collect(),
        })
        .collect();
    (motions, rotations)
}

fn x_of(v: &DVector<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|a, b| v[3 * a + b])
}

/// Check that the rows identify every entry of X_g; name the ones they do not.
fn check_identifiable(j: &DMatrix<f64>, motions: usize, rotations: usize) -> Result<()> {
    let svd = j.clone().svd(false, true);
    let Some(vt) = svd.v_t else {
        return Ok(());
    };
    let s = &svd.singular_values;
    let max = s.max();
    let mut weak: Vec<&'static str> = Vec::new();
    let mut smallest = f64::INFINITY;
    for (k, &sv) in s.iter().enumerate() {
        smallest = smallest.min(sv);
        if sv < MIN_ROTATION_SENSITIVITY || sv < GYRO_RANK_TOLERANCE * max {
            for c in 0..9 {
                if vt[(k, c)].abs() > 0.3 {
                    let name = GyroParam::of_entry(c / 3, c % 3).name();
                    if !weak.contains(&name) {
                        weak.push(name);
                    }
                }
            }
        }
    }
    if weak.is_empty() {
        return Ok(());
    }
    Err(Error::NotIdentifiable {
        parameters: weak.iter().map(|s| s.to_string()).collect(),
        reason: format!(
            "the {motions} motion(s) between static poses and {rotations} annotated rotation(s) turn the gyro too little about some axis to determine them (smallest sensitivity {smallest:.3e} rad per unit, at least {MIN_ROTATION_SENSITIVITY} needed, about 3° of rotation); rotations too small to identify the scales: turn the block through large angles about all three axes between the poses"
        ),
    })
}

/// Calibrate the gyro triad of a session against its accelerometer calibration
/// (docs/method.md 10): the bias (and g-sensitivity) from the static intervals, the matrix from
/// the motions between consecutive static intervals and from the annotated rotations, with
/// first-order guaranteed intervals under the budget.
pub fn calibrate_gyro(
    recording: &GyroRecording<'_>,
    accel: &AccelReference,
    statics: &[StaticInterval],
    rotations: &[KnownRotation],
    options: &GyroOptions,
) -> Result<GyroCalibration> {
    options.validate()?;
    let prep = prepare(recording, accel, statics, rotations, options.motions)?;
    let scale = options.unit.per_rad_s();
    let g = accel.g;
    let mut notes = Vec::new();

    // --- Method 1: the rests. Drift check, noise from the data. ---
    // A rest whose gyro spread is far above the others' turns (about the vertical, which the
    // accelerometer's detector cannot see); one whose halves differ drifts.
    let spreads: Vec<f64> = prep.statics.iter().map(|s| s.spread.amax()).collect();
    let median_spread = {
        let mut v = spreads.clone();
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let mut used = Vec::new();
    for (i, st) in prep.statics.iter().enumerate() {
        if st.drift > options.drift_limit {
            notes.push(format!(
                "static interval {} drifts (its halves differ by {:.1} standard errors, limit {}): not used for the bias",
                i + 1,
                st.drift,
                options.drift_limit
            ));
        } else if spreads[i] > SPREAD_LIMIT * median_spread && spreads[i] > 0.0 {
            notes.push(format!(
                "static interval {}: the gyro's spread is {:.1} times the median of the rests (a turn the accelerometer does not see?): not used for the bias",
                i + 1,
                spreads[i] / median_spread
            ));
        } else {
            used.push(i);
        }
    }
    if used.is_empty() {
        return Err(Error::Empty {
            what: "the static intervals without gyro drift".into(),
            hint: format!(
                "every one of the {} static intervals drifts beyond {} standard errors or turns; let the gyro warm up, check the intervals, or raise the drift limit",
                prep.statics.len(),
                options.drift_limit
            ),
        });
    }
    let budget_in = &options.budget;
    let max_dev = used
        .iter()
        .map(|&i| prep.statics[i].max_deviation)
        .fold(0.0f64, f64::max);
    let res = resolution(
        recording.gyro,
        &prep.statics.iter().map(|s| s.span).collect::<Vec<_>>(),
    );
    let floor = if res.is_finite() { 0.5 * res } else { 0.0 };
    let sample_noise = match budget_in.sample_noise {
        Some(v) => BudgetEntry::new(v, BudgetSource::Given, "each sample's noise, per axis"),
        None => BudgetEntry::new(
            (max_dev.max(floor) / scale).max(1e-12),
            BudgetSource::FromData,
            "the largest deviation of a sample from its interval's mean at rest",
        ),
    };
    let mean_noise = match budget_in.mean_noise {
        Some(v) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "each static interval mean's noise, per axis",
        ),
        None => BudgetEntry::new(
            sample_noise.value,
            sample_noise.source,
            "the sample bound: bounded noise is not reduced by averaging in the worst case",
        ),
    };
    let direction = match (budget_in.direction, accel.direction_error) {
        (Some(v), _) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "each pose direction's error, per component",
        ),
        (None, Some(v)) => BudgetEntry::new(
            v,
            BudgetSource::FromData,
            "from the accelerometer calibration's guaranteed intervals",
        ),
        (None, None) => BudgetEntry::new(
            DEFAULT_DIRECTION_ERROR,
            BudgetSource::Assumed,
            "the accelerometer calibration has no guaranteed intervals",
        ),
    };
    if direction.value > 1e-2 {
        notes.push(format!(
            "the pose directions' error is {} rad ({}): the gyro's intervals are correspondingly wide",
            crate::io::number::short_bound(direction.value),
            direction.note
        ));
    }
    let rotation_axis = match budget_in.rotation_axis {
        Some(v) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "each annotated rotation's axis error",
        ),
        None => BudgetEntry::new(
            DEFAULT_ROTATION_AXIS_ERROR.max(direction.value),
            BudgetSource::Assumed,
            "a hand-held turn about the vertical",
        ),
    };
    let rotation_angle = match budget_in.rotation_angle {
        Some(v) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "each annotated rotation's angle error",
        ),
        None => BudgetEntry::new(
            DEFAULT_ROTATION_ANGLE_ERROR,
            BudgetSource::Assumed,
            "a full turn by hand, closed against a straight edge",
        ),
    };
    let lat = options.latitude_deg.map(f64::to_radians);
    let vertical_rate = lat.map(|l| EARTH_RATE_RAD_S * l.sin());
    let earth_rate = match (budget_in.earth_rate, lat) {
        (Some(v), _) => BudgetEntry::new(v, BudgetSource::Given, "the Earth-rate remainder"),
        (None, Some(l)) => BudgetEntry::new(
            EARTH_RATE_RAD_S * l.cos(),
            BudgetSource::Given,
            "Ω cos(latitude): the horizontal Earth rate of unknown heading (the vertical part is removed)",
        ),
        (None, None) => BudgetEntry::new(
            EARTH_RATE_RAD_S,
            BudgetSource::Assumed,
            "the whole Earth rate, direction unknown (no latitude given)",
        ),
    };
    let horizontal = lat.is_some();

    let g_status = match options.g_sensitivity {
        GSensitivity::Off => GSensitivityStatus::Off,
        choice => {
            if g_identified(&prep.statics, &used, g) {
                GSensitivityStatus::Estimated
            } else if choice == GSensitivity::Estimate {
                return Err(Error::NotIdentifiable {
                    parameters: vec!["gyro_g_sensitivity".into()],
                    reason: format!(
                        "the {} static poses without drift do not determine it (at least four poses, not all near one plane, are needed)",
                        used.len()
                    ),
                });
            } else {
                GSensitivityStatus::NotIdentified
            }
        }
    };
    let estimate_g = g_status == GSensitivityStatus::Estimated;
    if g_status == GSensitivityStatus::NotIdentified {
        notes.push("g-sensitivity not identified by the static poses (fewer than four, or all near one plane): not modelled".into());
    }
    let g_unmodelled = (!estimate_g).then(|| match budget_in.g_sensitivity {
        Some(v) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "an unmodelled g-sensitivity, per entry",
        ),
        None => BudgetEntry::new(
            0.0,
            BudgetSource::Assumed,
            "an unmodelled g-sensitivity is assumed absent",
        ),
    });
    let unmodelled_g_raw = g_unmodelled.as_ref().map_or(0.0, |e| e.value * scale);

    let minimax = options.estimator == GyroEstimator::Minimax;
    let static_fit = |x: &Matrix3<f64>| -> Result<StaticFit> {
        fit_statics(&StaticFitInput {
            stats: &prep.statics,
            used: &used,
            matrix: (Matrix3::identity() + x) * scale,
            g,
            vertical_rate,
            earth_remainder: (earth_rate.value, horizontal),
            mean_noise_raw: mean_noise.value * scale,
            unmodelled_g_raw,
            estimate_g,
            minimax,
        })
    };
    let mut x = Matrix3::zeros();
    let mut sfit = static_fit(&x)?;

    // --- Methods 2 and 3: the rows. ---
    let use_motions = options.motions;
    let rows_of = |sfit: &StaticFit| {
        let (m, r) = build_rows(recording, &prep, &sfit.bias, sfit.g_sensitivity.as_ref());
        (if use_motions { m } else { Vec::new() }, r)
    };
    let (mut motions, mut rots) = rows_of(&sfit);
    let method = match (motions.is_empty(), rots.is_empty()) {
        (false, true) => GyroMethod::Motions,
        (true, false) => GyroMethod::KnownRotations,
        _ => GyroMethod::MotionsAndKnownRotations,
    };
    let pooled = {
        let mut s2 = Vector3::zeros();
        let mut dof = 0.0;
        for &i in &used {
            let st = &prep.statics[i];
            s2 += st.spread.component_mul(&st.spread) * (st.samples as f64 - 1.0);
            dof += st.samples as f64 - 1.0;
        }
        (s2 / dof.max(1.0)).map(f64::sqrt)
    };
    let row_budget = RowBudget {
        noise_raw: sample_noise.value * scale,
        unmodelled_g_raw,
        g,
        earth: (earth_rate.value, horizontal),
        direction: direction.value,
        axis: rotation_axis.value,
        angle: rotation_angle.value,
        integration: budget_in.integration,
        sigma_raw: pooled,
    };
    let start = analyse(&x, scale, &motions, &rots, Some(&row_budget), vertical_rate).ok_or(
        Error::Diverged {
            iteration: 0,
            update: f64::INFINITY,
            range: GYRO_METHOD_RANGE,
        },
    )?;
    check_identifiable(&start.j, motions.len(), rots.len())?;
    // The fit's weights: each row's bound at the nominal start, kept fixed.
    let weights: Vec<f64> = start.beta.iter().map(|b| 1.0 / b).collect();
    let nominal_rotations = start.motion_rotation.clone();

    let fit_once = |x0: &Matrix3<f64>,
                    motions: &[Motion],
                    rots: &[Rotation]|
     -> Result<(Matrix3<f64>, usize, bool)> {
        let x0v = DVector::from_iterator(9, (0..9).map(|c| x0[(c / 3, c % 3)]));
        let out = levenberg_marquardt(
            x0v,
            |v, jac| {
                let xm = x_of(v);
                if xm.amax() > GYRO_METHOD_RANGE {
                    return Err(Error::Diverged {
                        iteration: 0,
                        update: xm.amax(),
                        range: GYRO_METHOD_RANGE,
                    });
                }
                let diverged = || Error::Diverged {
                    iteration: 0,
                    update: f64::INFINITY,
                    range: GYRO_METHOD_RANGE,
                };
                if jac {
                    let rows = analyse(&xm, scale, motions, rots, None, vertical_rate)
                        .ok_or_else(diverged)?;
                    let mut d = rows.d;
                    let mut j = rows.j;
                    for (i, w) in weights.iter().enumerate() {
                        d[i] *= w;
                        for c in 0..9 {
                            j[(i, c)] *= w;
                        }
                    }
                    Ok((d, Some(j)))
                } else {
                    let mut d =
                        residuals(&xm, scale, motions, rots, vertical_rate).ok_or_else(diverged)?;
                    for (i, w) in weights.iter().enumerate() {
                        d[i] *= w;
                    }
                    Ok((d, None))
                }
            },
            options.max_iterations,
            options.tolerance,
        )?;
        Ok((x_of(&out.x), out.iterations, out.converged))
    };
    let (xf, mut iterations, mut converged) = fit_once(&x, &motions, &rots)?;
    x = xf;
    if vertical_rate.is_some() {
        // The vertical Earth rate was removed with the nominal matrix: once more with the fit.
        sfit = static_fit(&x)?;
        let rebuilt = rows_of(&sfit);
        motions = rebuilt.0;
        rots = rebuilt.1;
        let (xf, it, conv) = fit_once(&x, &motions, &rots)?;
        x = xf;
        iterations += it;
        converged = conv;
    }
    if !converged {
        notes.push(format!(
            "the fit stopped after {iterations} steps without reaching the tolerance {:e}",
            options.tolerance
        ));
    }

    // --- The model, chosen by its error on the motions the fit did not see (docs/method.md
    // 10.12): each candidate refitted without each motion, on the rows linearised at the
    // full fit. With annotated rotations (a known angle or rate: the designed part of the
    // session, which no held-out motion can stand in for) the full model stays. ---
    let mut g_status = g_status;
    let choice = if motions.len() >= 3 && rots.is_empty() {
        let lin_at = |motions: &[Motion], rots: &[Rotation]| {
            analyse(&x, scale, motions, rots, None, vertical_rate).map(|r| {
                let xv = DVector::from_iterator(9, (0..9).map(|c| x[(c / 3, c % 3)]));
                let c = &r.d - &r.j * xv;
                (r.j, c)
            })
        };
        let with_g = lin_at(&motions, &rots);
        // Without the g-sensitivity: the rests' fit and the rows without it.
        let no_g = if estimate_g {
            fit_statics(&StaticFitInput {
                stats: &prep.statics,
                used: &used,
                matrix: (Matrix3::identity() + x) * scale,
                g,
                vertical_rate,
                earth_remainder: (earth_rate.value, horizontal),
                mean_noise_raw: mean_noise.value * scale,
                unmodelled_g_raw,
                estimate_g: false,
                minimax,
            })
            .ok()
            .map(|f| {
                let (m, r) = build_rows(recording, &prep, &f.bias, None);
                let m = if use_motions { m } else { Vec::new() };
                (f, m, r)
            })
        } else {
            None
        };
        let no_g_lin = no_g.as_ref().and_then(|(_, m, r)| lin_at(m, r));
        let mut candidates = Vec::new();
        let base = if estimate_g {
            no_g_lin.as_ref()
        } else {
            with_g.as_ref()
        };
        if let Some((j, c)) = base {
            for kind in [
                GyroModelKind::BiasOnly,
                GyroModelKind::Scale,
                GyroModelKind::Matrix,
            ] {
                if let Some(sc) = leave_motions_out(j, c, &weights, motions.len(), kind) {
                    candidates.push(sc);
                }
            }
        }
        if estimate_g
            && let Some((j, c)) = with_g.as_ref()
            && let Some(sc) = leave_motions_out(
                j,
                c,
                &weights,
                motions.len(),
                GyroModelKind::MatrixAndGSensitivity,
            )
        {
            candidates.push(sc);
        }
        let full = if estimate_g {
            GyroModelKind::MatrixAndGSensitivity
        } else {
            GyroModelKind::Matrix
        };
        let chosen = options
            .model
            .or_else(|| choose(&candidates))
            .unwrap_or(full);
        Some((
            GyroModelChoice {
                chosen,
                candidates,
                motions: motions.len(),
            },
            no_g,
        ))
    } else {
        None
    };
    let model_choice = match choice {
        None => None,
        Some((c, no_g)) => {
            let chosen = c.chosen;
            let score = |k: GyroModelKind| c.score(k).map(|s| s.held_out_rms_deg);
            if let (Some(mine), Some(nominal)) = (score(chosen), score(GyroModelKind::BiasOnly))
                && chosen != GyroModelKind::BiasOnly
                && mine > nominal
            {
                notes.push(format!(
                    "the {chosen} gyro model (asked for) predicts the motions it did not see worse than the nominal gyro with the rests' bias: {mine:.3}° against {nominal:.3}° RMS, each motion left out in turn"
                ));
            }
            // Without the g-sensitivity: the rests' fit and the rows without it, refitted.
            if chosen != GyroModelKind::MatrixAndGSensitivity
                && estimate_g
                && let Some((f, m, r)) = no_g
            {
                sfit = f;
                motions = m;
                rots = r;
                g_status = GSensitivityStatus::NotKept;
                notes.push("the g-sensitivity from the rests is not kept: the gyro predicts the motions it did not see better without it".into());
            }
            match chosen {
                GyroModelKind::BiasOnly => x = Matrix3::zeros(),
                GyroModelKind::Scale => {
                    x = restricted_fit(
                        &Matrix3::from_diagonal(&x.diagonal()),
                        &GyroModelKind::Scale.free(),
                        scale,
                        &motions,
                        &rots,
                        &weights,
                        vertical_rate,
                    )
                    .unwrap_or(x);
                }
                GyroModelKind::Matrix if estimate_g && g_status == GSensitivityStatus::NotKept => {
                    let (xf, it, conv) = fit_once(&x, &motions, &rots)?;
                    x = xf;
                    iterations += it;
                    converged = conv;
                }
                _ => {}
            }
            if chosen != GyroModelKind::Matrix && chosen != GyroModelKind::MatrixAndGSensitivity {
                notes.push(format!(
                    "gyro model {chosen}: the entries it leaves out stay at their nominal values, since fitting them predicted the motions the fit did not see worse (each motion left out in turn: {})",
                    c.candidates
                        .iter()
                        .map(|s| format!("{} {:.3}°", s.model, s.held_out_rms_deg))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            Some(c)
        }
    };
    let restricted = model_choice
        .as_ref()
        .is_some_and(|c| matches!(c.chosen, GyroModelKind::BiasOnly | GyroModelKind::Scale));

    // --- Method 5: the linearised rows at the fit, and the guarantee. ---
    let final_rows = analyse(&x, scale, &motions, &rots, Some(&row_budget), vertical_rate).ok_or(
        Error::Diverged {
            iteration: iterations,
            update: f64::INFINITY,
            range: GYRO_METHOD_RANGE,
        },
    )?;
    let mut systematic: Vec<(Vec<f64>, f64)> = (0..3)
        .map(|a| (final_rows.bias_columns[a].clone(), sfit.bias_half_width[a]))
        .collect();
    if let Some(ghw) = &sfit.g_half_width {
        for a in 0..3 {
            for b in 0..3 {
                systematic.push((final_rows.g_columns[3 * a + b].clone(), ghw[(a, b)]));
            }
        }
    }
    let lin = Linearised {
        j: final_rows.j.clone(),
        beta: final_rows.beta.clone(),
        systematic,
    };
    // The estimator's rows: the weighted least squares the fit solved (its own weights), or
    // the minimax rows of the LP.
    let ls_rows = {
        let w_lin = Linearised {
            beta: weights.iter().map(|w| 1.0 / w).collect(),
            ..lin.clone()
        };
        w_lin
            .least_squares_rows()
            .ok_or_else(|| Error::NotIdentifiable {
                parameters: GyroParam::ALL
                    .iter()
                    .map(|p| p.name().to_string())
                    .collect(),
                reason: "the linearised rows at the fit are singular".into(),
            })?
    };
    let (rows_l, d_final) = if minimax {
        let (l, _) = lin.minimax_rows("the minimax estimate of the gyro matrix")?;
        // One correction step: X_mm = X̂ − L_mm d(X̂) (docs/method.md 10.7).
        let step = &l * &final_rows.d;
        for c in 0..9 {
            x[(c / 3, c % 3)] -= step[c];
        }
        let d = residuals(&x, scale, &motions, &rots, vertical_rate).ok_or(Error::Diverged {
            iteration: iterations,
            update: f64::INFINITY,
            range: GYRO_METHOD_RANGE,
        })?;
        (l, d)
    } else {
        (ls_rows, final_rows.d.clone())
    };
    // A restricted model (docs/method.md 10.12): the first-order intervals are those of the
    // full model's one-step estimate from it; the distance to that estimate is added to every
    // half-width, and the consistency is judged there (the data allow the full model's
    // residuals, not only the restricted one's).
    let (offset, d_final) = if restricted && !minimax {
        let off = &rows_l * &final_rows.d;
        let d = &final_rows.d - &final_rows.j * &off;
        (Some(off), d)
    } else {
        (None, d_final)
    };

    // Half-widths of X entries, scale errors and cross-axis terms.
    let ip = Matrix3::identity() + x;
    let row_l = |c: usize| -> Vec<f64> { rows_l.row(c).iter().copied().collect() };
    let mut matrix_hw = [0.0; GYRO_PARAM_COUNT];
    for p in GyroParam::ALL {
        let (a, b) = p.entry();
        matrix_hw[p] = lin.half_width(&row_l(3 * a + b));
    }
    let scale_weights = |i: usize| -> Vec<f64> {
        let norm = ip.row(i).norm();
        let mut w = vec![0.0; rows_l.ncols()];
        for jc in 0..3 {
            let c = ip[(i, jc)] / norm;
            for (k, v) in row_l(3 * i + jc).iter().enumerate() {
                w[k] += c * v;
            }
        }
        w
    };
    if let Some(off) = &offset {
        for p in GyroParam::ALL {
            let (a, b) = p.entry();
            matrix_hw[p] += off[3 * a + b].abs();
        }
    }
    let scale_hw: [f64; 3] = std::array::from_fn(|i| {
        let w = scale_weights(i);
        let shift = offset.as_ref().map_or(0.0, |_| {
            w.iter()
                .zip(final_rows.d.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>()
                .abs()
        });
        lin.half_width(&w) + shift
    });
    let cross_hw: [f64; 6] = std::array::from_fn(|k| matrix_hw[GyroParam::CROSS[k]]);

    // Consistency: the statics' and the motions'/rotations' rows.
    let mut bad_rows = Vec::new();
    let mut quick = 0.0f64;
    for i in 0..d_final.len() {
        let r = d_final[i].abs() / lin.beta[i];
        quick = quick.max(r);
    }
    let mut ratio = if quick <= 1.0 || d_final.is_empty() {
        quick
    } else {
        lin.consistency(
            &d_final,
            "the consistency of the gyro's motions and rotations with the budget",
        )?
        .0
    };
    ratio = ratio.max(sfit.consistency);
    // At rest the true rate is constant, so with noise bounded by δ̄ no sample is more than 2δ̄
    // from its interval's mean.
    let sample_ratio: Vec<f64> = used
        .iter()
        .map(|&i| prep.statics[i].max_deviation / (2.0 * sample_noise.value * scale))
        .collect();
    ratio = sample_ratio.iter().copied().fold(ratio, f64::max);
    let consistent = ratio <= 1.0;
    if !consistent {
        for i in (0..d_final.len()).step_by(3) {
            let r = (0..3)
                .map(|c| d_final[i + c].abs() / lin.beta[i + c])
                .fold(0.0f64, f64::max);
            if r > 1.0 {
                let k = i / 3;
                let (kind, index) = if k < motions.len() {
                    (RowKind::Motion, k + 1)
                } else {
                    (RowKind::Rotation, k - motions.len() + 1)
                };
                bad_rows.push(InconsistentRow {
                    kind,
                    index,
                    ratio: r,
                });
            }
        }
        for (r, &si) in used.iter().enumerate() {
            // A static mean's residual against the first-order bound of that residual.
            let (res, bound) = sfit.residuals[r];
            let rmax = (0..3)
                .map(|c| res[c].abs() / bound[c].max(1e-300))
                .fold(0.0f64, f64::max);
            let rmax = rmax.max(sample_ratio[r]);
            if rmax > 1.0 {
                bad_rows.push(InconsistentRow {
                    kind: RowKind::Static,
                    index: si + 1,
                    ratio: rmax,
                });
            }
        }
        bad_rows.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
        notes.push(format!(
            "the data contradict the gyro budget (ratio {ratio:.3}): no guaranteed intervals"
        ));
    }

    // White-noise standard errors: the rows' covariance carried through the estimator's rows.
    let se = {
        let nr = rows_l.ncols();
        let mut cov_rows = DMatrix::zeros(nr, nr);
        for (b, c) in final_rows.cov.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    cov_rows[(3 * b + i, 3 * b + j)] = c[(i, j)];
                }
            }
        }
        let sd = |w: &[f64]| -> f64 {
            let v = DVector::from_column_slice(w);
            (v.transpose() * &cov_rows * &v)[(0, 0)].max(0.0).sqrt()
        };
        let cross: [f64; 6] = std::array::from_fn(|k| {
            let (a, b) = GyroParam::CROSS[k].entry();
            sd(&row_l(3 * a + b))
        });
        let scale_se: [f64; 3] = std::array::from_fn(|i| sd(&scale_weights(i)));
        let bias_se: [f64; 3] = std::array::from_fn(|c| {
            let l = &sfit.rows[c];
            (0..used.len())
                .map(|r| {
                    let st = &prep.statics[used[r]];
                    (l[(0, r)] * pooled[c]).powi(2) / st.samples as f64
                })
                .sum::<f64>()
                .sqrt()
        });
        GyroStandardErrors {
            noise: v3(&pooled),
            bias: bias_se,
            scale_error: scale_se,
            cross_axis: cross,
        }
    };

    // The model and the parameters.
    let matrix = ip * scale;
    let gs = sfit.g_sensitivity.as_ref().map(m3);
    let model = GyroModel::new(v3(&sfit.bias), m3(&matrix), gs).map_err(|_| Error::Diverged {
        iteration: iterations,
        update: x.amax(),
        range: GYRO_METHOD_RANGE,
    })?;
    let scale_error: [f64; 3] = std::array::from_fn(|i| ip.row(i).norm() - 1.0);
    let cross_axis: [f64; 6] = std::array::from_fn(|k| {
        let (a, b) = GyroParam::CROSS[k].entry();
        x[(a, b)]
    });

    // Reports.
    let final_rot: Vec<Matrix3<f64>> = {
        let minv = Matrix3::from_fn(|i, j| model.inverse()[i][j]);
        motions
            .iter()
            .map(|m| {
                let w: Vec<Vector3<f64>> = m.u.iter().map(|u| minv * Vector3::from(*u)).collect();
                integrate(&m.t, &w, vertical_rate.map(|om| (m.up_from, om)))
            })
            .collect()
    };
    let motion_results: Vec<MotionResult> = motions
        .iter()
        .enumerate()
        .map(|(k, m)| MotionResult {
            from: m.from + 1,
            to: m.to + 1,
            start_s: recording.times[m.span.first],
            end_s: recording.times[m.span.last],
            rotation_deg: log_so3(&final_rot[k]).norm().to_degrees(),
            residual_deg: angle_deg(&(final_rot[k].transpose() * m.up_from), &m.up_to),
            nominal_residual_deg: angle_deg(
                &(nominal_rotations[k].transpose() * m.up_from),
                &m.up_to,
            ),
            integration_error: final_rows.motion_integration[k],
        })
        .collect();
    let minv = Matrix3::from_fn(|i, j| model.inverse()[i][j]);
    let rotation_results: Vec<RotationResult> = rots
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let w = minv * r.integral();
            RotationResult {
                index: k + 1,
                label: rotations[k].label.clone(),
                start_s: recording.times[r.span.first],
                end_s: recording.times[r.span.last],
                expected_deg: r.alpha.to_degrees(),
                measured_deg: (w.dot(&r.up) - vertical_rate.unwrap_or(0.0) * r.duration())
                    .to_degrees(),
                axis_deviation_deg: angle_deg(&(w * r.alpha.signum()), &r.up),
            }
        })
        .collect();
    let rms = |v: &[f64]| -> Option<f64> {
        (!v.is_empty()).then(|| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
    };
    let mres: Vec<f64> = motion_results.iter().map(|m| m.residual_deg).collect();
    let mnom: Vec<f64> = motion_results
        .iter()
        .map(|m| m.nominal_residual_deg)
        .collect();
    let rres: Vec<f64> = rotation_results
        .iter()
        .map(|r| r.measured_deg - r.expected_deg)
        .collect();
    let static_rms: [f64; 3] = std::array::from_fn(|c| {
        let n = sfit.residuals.len().max(1) as f64;
        (sfit.residuals.iter().map(|(r, _)| r[c] * r[c]).sum::<f64>() / n).sqrt()
    });
    let statics_out: Vec<StaticResult> = prep
        .statics
        .iter()
        .enumerate()
        .map(|(i, st)| StaticResult {
            interval: i + 1,
            start_s: recording.times[st.span.first],
            end_s: recording.times[st.span.last],
            samples: st.samples,
            mean: v3(&st.mean),
            spread: v3(&st.spread),
            up: v3(&st.up),
            drift: st.drift,
            used_for_bias: used.contains(&i),
            residual: used
                .iter()
                .position(|&u| u == i)
                .map(|r| v3(&sfit.residuals[r].0)),
        })
        .collect();
    let integration = match budget_in.integration {
        Some(v) => BudgetEntry::new(
            v,
            BudgetSource::Given,
            "each motion's integration error, per component",
        ),
        None => BudgetEntry::new(
            final_rows
                .motion_integration
                .iter()
                .copied()
                .fold(0.0f64, f64::max),
            BudgetSource::FromData,
            "step doubling: the difference between the integrations at the sample step and at twice the step (three times the estimated error), each motion its own; the largest shown",
        ),
    };
    let budget = GyroBudgetUsed {
        sample_noise,
        mean_noise,
        integration,
        direction,
        rotation_axis,
        rotation_angle,
        earth_rate,
        g_sensitivity: g_unmodelled,
    };
    // Wide intervals: which budget entry makes each one wide (docs/method.md 10.7).
    if consistent {
        let mut weights: Vec<(String, f64, Vec<f64>)> = Vec::new();
        for i in 0..3 {
            weights.push((
                format!("gyro_scale_{}", i + 1),
                scale_hw[i],
                scale_weights(i),
            ));
        }
        for (k, &p) in GyroParam::CROSS.iter().enumerate() {
            let (a, b) = p.entry();
            weights.push((p.name().to_string(), cross_hw[k], row_l(3 * a + b)));
        }
        notes.extend(wide_gyro_notes(
            &lin,
            &final_rows.beta_parts,
            &weights,
            &budget,
            sfit.g_half_width.is_some(),
        ));
    }
    let intervals = consistent.then(|| GyroIntervals {
        bias: v3(&sfit.bias_half_width),
        scale_error: scale_hw,
        cross_axis: cross_hw,
        matrix_error: matrix_hw,
        g_sensitivity: sfit.g_half_width.as_ref().map(m3),
        statement: GYRO_GUARANTEE_STATEMENT.to_string(),
    });
    Ok(GyroCalibration {
        model,
        unit: options.unit,
        bias: v3(&sfit.bias),
        scale_error,
        cross_axis,
        matrix_error: m3(&x),
        g_sensitivity: gs,
        g_sensitivity_status: g_status,
        method,
        estimator: options.estimator,
        iterations,
        converged,
        statics: statics_out,
        motions: motion_results,
        rotations: rotation_results,
        residuals: GyroResiduals {
            motion_rms_deg: rms(&mres),
            motion_max_deg: mres.iter().copied().reduce(f64::max),
            nominal_motion_rms_deg: rms(&mnom),
            rotation_rms_deg: rms(&rres),
            static_rms,
        },
        budget,
        intervals,
        consistency: GyroConsistency {
            consistent,
            ratio,
            rows: bad_rows,
        },
        standard_errors: se,
        latitude_deg: options.latitude_deg,
        model_choice,
        notes,
    })
}

/// Gauss–Newton on the entries `free` of X_g only, the others held (docs/method.md 10.12): the
/// weighted residual rows of the fit, a few steps from `x0`. `None` when a step is singular or
/// leaves the method's range.
/// A gyro scale error or cross-axis term whose half-width is above this is not informative
/// (a 1 % scale error, 10 mrad of misalignment).
pub const GYRO_INFORMATIVE: f64 = 1e-2;

/// One note per group of gyro parameters whose first-order half-width is wider than
/// [`GYRO_INFORMATIVE`]: the share of the half-width each budget entry makes (the rows' bounds
/// split by entry, `motions::BETA_PARTS`, and the systematic columns of the bias and the
/// g-sensitivity), the entry that makes the most of it, and what would narrow it
/// (docs/method.md 10.7).
fn wide_gyro_notes(
    lin: &Linearised,
    parts: &[[f64; crate::gyro::motions::BETA_PARTS.len()]],
    weights: &[(String, f64, Vec<f64>)],
    budget: &GyroBudgetUsed,
    g_estimated: bool,
) -> Vec<String> {
    use crate::gyro::motions::BETA_PARTS;
    use crate::io::number::short_bound;
    // Per cause: the parameters (name, half-width, the cause's share).
    type Wide = Vec<(String, f64, f64)>;
    let mut by_cause: Vec<(usize, Wide)> = Vec::new();
    for (name, hw, l) in weights {
        if !(*hw > GYRO_INFORMATIVE) {
            continue;
        }
        // The shares: the rows' parts, then the bias's and the g-sensitivity's columns.
        let mut share = vec![0.0; BETA_PARTS.len() + 2];
        for (i, li) in l.iter().enumerate() {
            for (e, v) in parts[i].iter().enumerate() {
                share[e] += li.abs() * v;
            }
        }
        for (k, (g, w)) in lin.systematic.iter().enumerate() {
            let v = w * g.iter().zip(l).map(|(a, b)| a * b).sum::<f64>().abs();
            share[if k < 3 {
                BETA_PARTS.len()
            } else {
                BETA_PARTS.len() + 1
            }] += v;
        }
        let total: f64 = share.iter().sum();
        if !(total > 0.0) {
            continue;
        }
        let (cause, v) = share
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0), |a, (e, v)| if v > a.1 { (e, v) } else { a });
        let frac = v / total;
        match by_cause.iter_mut().find(|(c, _)| *c == cause) {
            Some((_, list)) => list.push((name.clone(), *hw, frac)),
            None => by_cause.push((cause, vec![(name.clone(), *hw, frac)])),
        }
    }
    by_cause
        .into_iter()
        .map(|(cause, list)| {
            let entry = |e: &crate::gyro::budget::BudgetEntry, unit: &str| {
                format!("{} {unit} ({}, {})", short_bound(e.value), e.source, e.note)
            };
            let (what, advice) = match cause {
                0 => (
                    format!("the sample-noise bound {}", entry(&budget.sample_noise, "rad/s")),
                    "bounded noise is summed over every sample of a motion in the worst case, so the bound grows with the motions' length: shorter, quicker turns, a quieter gyro, or turns through known angles (a section list with rotation angles, or a turntable) would narrow it",
                ),
                1 => (
                    format!("the Earth-rate remainder {}", entry(&budget.earth_rate, "rad/s")),
                    "giving the latitude (its vertical part is then removed) or shorter motions would narrow it",
                ),
                2 => (
                    format!("the integration error {}", entry(&budget.integration, "rad")),
                    "a higher sample rate would narrow it",
                ),
                3 => (
                    format!("the pose directions' error {}", entry(&budget.direction, "rad")),
                    "a tighter accelerometer calibration (more poses, or a stand plan) would narrow it",
                ),
                4 => (
                    format!(
                        "the known rotations' axis and angle errors {} and {}",
                        entry(&budget.rotation_axis, "rad"),
                        entry(&budget.rotation_angle, "rad")
                    ),
                    "a turntable, or rotations closed against a straight edge, would narrow it",
                ),
                5 => (
                    format!("the bias's interval (from the static intervals' mean noise {})", entry(&budget.mean_noise, "rad/s")),
                    "longer rests between the motions would narrow it",
                ),
                _ => (
                    match (&budget.g_sensitivity, g_estimated) {
                        (Some(e), false) => {
                            format!("the unmodelled g-sensitivity {}", entry(e, "rad/s per g'"))
                        }
                        _ => "the g-sensitivity's interval".to_string(),
                    },
                    "more static poses in different orientations would narrow it",
                ),
            };
            let names = list
                .iter()
                .map(|(n, hw, f)| format!("{n} ± {} ({:.0} %)", short_bound(*hw), 100.0 * f))
                .collect::<Vec<_>>()
                .join(", ");
            format!(
                "wide gyro intervals (informative below ± {}): {names}; the largest share of each is {what}: {advice}",
                short_bound(GYRO_INFORMATIVE)
            )
        })
        .collect()
}

fn restricted_fit(
    x0: &Matrix3<f64>,
    free: &[usize],
    scale: f64,
    motions: &[Motion],
    rots: &[Rotation],
    weights: &[f64],
    vertical_rate: Option<f64>,
) -> Option<Matrix3<f64>> {
    let mut x = *x0;
    for _ in 0..8 {
        let rows = analyse(&x, scale, motions, rots, None, vertical_rate)?;
        let k = free.len();
        let mut a = DMatrix::<f64>::zeros(k, k);
        let mut b = DVector::<f64>::zeros(k);
        for r in 0..rows.d.len() {
            let w2 = weights[r] * weights[r];
            for p in 0..k {
                let jp = rows.j[(r, free[p])];
                b[p] -= w2 * jp * rows.d[r];
                for q in 0..k {
                    a[(p, q)] += w2 * jp * rows.j[(r, free[q])];
                }
            }
        }
        let step = a.cholesky()?.solve(&b);
        for (p, &c) in free.iter().enumerate() {
            x[(c / 3, c % 3)] += step[p];
        }
        if x.amax() > GYRO_METHOD_RANGE {
            return None;
        }
        if step.amax() < 1e-12 {
            break;
        }
    }
    Some(x)
}

/// Carry each static pose's measured vertical across the motion to the next static pose with a
/// calibrated gyro, and compare it with the vertical measured there (docs/method.md 10.3): the
/// hold-out check of a calibration on another part of a session. `latitude_deg` removes the
/// vertical Earth rate as in the calibration.
pub fn evaluate_motions(
    recording: &GyroRecording<'_>,
    accel: &AccelReference,
    gyro: &GyroModel<f64>,
    statics: &[StaticInterval],
    latitude_deg: Option<f64>,
) -> Result<Vec<MotionCheck>> {
    let prep = prepare(recording, accel, statics, &[], true)?;
    // The model's own inverse (checked when the model was built with `GyroModel::new`).
    let minv = Matrix3::from_fn(|i, j| gyro.inverse()[i][j]);
    let gs = gyro
        .g_sensitivity()
        .map(|g| Matrix3::from_fn(|i, j| g[i][j]));
    let (motions, _) = build_rows(recording, &prep, &Vector3::from(gyro.bias()), gs.as_ref());
    let vertical = latitude_deg.map(|l| EARTH_RATE_RAD_S * l.to_radians().sin());
    Ok(motions
        .iter()
        .map(|mo| {
            let w: Vec<Vector3<f64>> = mo.u.iter().map(|u| minv * Vector3::from(*u)).collect();
            let r = integrate(&mo.t, &w, vertical.map(|om| (mo.up_from, om)));
            MotionCheck {
                from: mo.from + 1,
                to: mo.to + 1,
                start_s: recording.times[mo.span.first],
                end_s: recording.times[mo.span.last],
                rotation_deg: log_so3(&r).norm().to_degrees(),
                residual_deg: angle_deg(&(r.transpose() * mo.up_from), &mo.up_to),
            }
        })
        .collect())
}
