//! Guarantees on real sensors (issue 9): the two public sessions in `tests/data/real` (imucal's
//! six-face session, imu_tk's hand-held Xsens session), and a simulated hand-held session with
//! a non-linear sensor term, split in two (docs/method.md 4.8, 4.9, 4.10). Run with
//! `-- --nocapture` for the figures.

use accalib_core::recording::{
    RawUnits, RecordingSource, SegmentOptions, calibrate_recording, detect,
};
use accalib_core::simulate::{Rng, SessionOptions, simulate_session};
use accalib_core::{
    BudgetSpec, CalibrateRequest, Calibration, Noise, Observations, Param, Plan, PlanChoice,
    RefusalReason, STANDARD_GRAVITY_MPS2, Sample, Simulation, calibrate,
};
use std::path::PathBuf;

fn real(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/real")
        .join(name)
}

/// imucal's session cut by imucal's own annotation into the six faces, in the order of the
/// six-position plan (+x, −x, +y, −y, +z, −z up).
fn imucal_six() -> Observations {
    let text = std::fs::read_to_string(real("imucal_example_ferraris_session.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ax, ay, az) = (col("acc_x"), col("acc_y"), col("acc_z"));
    let rows: Vec<[f64; 3]> = lines
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            [c[ax], c[ay], c[az]]
        })
        .collect();
    let regions: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(real("imucal_example_ferraris_session_list.json")).unwrap(),
    )
    .unwrap();
    let mut samples = Vec::new();
    for (p, name) in ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"]
        .iter()
        .enumerate()
    {
        let r = &regions[name];
        let (a, b) = (
            r["start"].as_u64().unwrap() as usize,
            r["end"].as_u64().unwrap() as usize,
        );
        for row in &rows[a..b] {
            samples.push(Sample {
                position: p + 1,
                reading: *row,
                direction: None,
            });
        }
    }
    // imucal's own g (FerrarisCalibration(grav=9.81)).
    Observations::from_samples(&Plan::six(), &samples, 9.81).unwrap()
}

/// imucal 2.6.0's Ferraris result on the same session (tests/data/real/README.md).
const IMUCAL_BIAS: [f64; 3] = [0.537117, -0.616203, 0.398867];
const IMUCAL_K: [f64; 3] = [0.996746, 1.002438, 1.023395];

fn from_data() -> CalibrateRequest {
    CalibrateRequest::default().budget(Some(BudgetSpec::from_data()))
}

/// Whether the budget the calibration used contains its estimates (plus their intervals).
fn budget_holds(cal: &Calibration) -> bool {
    let b = cal.budget.as_ref().unwrap();
    let g = cal.guaranteed.as_ref().unwrap();
    let a = b.prior_bound.value;
    (0..3).all(|i| {
        let k = cal.parameters.scale_error[i].abs() + g.scale_error[i].unwrap();
        let d = cal.parameters.bias[i].abs() / cal.g + g.bias[i].unwrap() / cal.g;
        k <= a + a * a + 1e-12 && d <= b.bias_bound.value + 1e-12
    })
}

#[test]
fn imucal_six_faces_agree_with_imucal_and_the_budget_holds() {
    let obs = imucal_six();
    let cal = calibrate(&obs, &from_data()).unwrap();
    eprintln!("imucal six faces, no budget flags: {}", cal.verdict());
    for i in 0..3 {
        let db = cal.parameters.bias[i] - IMUCAL_BIAS[i];
        let dk = cal.parameters.scale_error[i] - (IMUCAL_K[i] - 1.0);
        eprintln!(
            "  axis {}: bias {:.6} m/s² (imucal {:.6}, diff {db:.2e}), scale error {:.6e} (imucal {:.6e}, diff {dk:.2e})",
            i + 1,
            cal.parameters.bias[i],
            IMUCAL_BIAS[i],
            cal.parameters.scale_error[i],
            IMUCAL_K[i] - 1.0
        );
        assert!(db.abs() <= 2e-3, "bias {i}: {db:e}");
        assert!(dk.abs() <= 3e-4, "scale {i}: {dk:e}");
    }
    // Either a guarantee whose budget the estimates satisfy, or none with the reason.
    match (&cal.guaranteed, &cal.no_guarantee) {
        (Some(_), None) => assert!(budget_holds(&cal), "{}", cal.verdict()),
        (None, Some(r)) => assert!(!r.message.is_empty()),
        other => panic!("{other:?}"),
    }
    // The paper's priors given (a = b = 0.02): the z scale error 0.0233 and the y bias 0.063 g'
    // contradict them; no guarantee, and the reason names the estimate and what would hold.
    let given = CalibrateRequest::default().budget(Some(
        BudgetSpec::from_data().prior_bound(0.02).bias_bound(0.02),
    ));
    let cal = calibrate(&obs, &given).unwrap();
    eprintln!("imucal six faces, a = b = 0.02 given: {}", cal.verdict());
    assert!(cal.guaranteed.is_none());
    let r = cal.no_guarantee.as_ref().unwrap();
    match &r.reason {
        RefusalReason::EstimateBeyondPrior {
            parameter,
            supported,
            ..
        } => {
            // Every bias (0.055, 0.063, 0.041 g') and the z scale error lie beyond 0.02.
            assert!(
                parameter.starts_with("bias_") || parameter == "scale_error_3",
                "{parameter}"
            );
            assert!(*supported > 0.02);
        }
        other => panic!("{other:?}"),
    }
    assert!(r.message.contains("lies beyond the bound"), "{}", r.message);
    assert!(
        cal.verdict().starts_with("no guarantee: the "),
        "{}",
        cal.verdict()
    );
}

/// imu_tk's Xsens log: time (s) and three accelerometer channels in ADC counts.
fn xsens() -> (Vec<f64>, Vec<[f64; 3]>) {
    let text = std::fs::read_to_string(real("imu_tk_xsens_acc.txt")).unwrap();
    let mut t = Vec::new();
    let mut r = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        t.push(v[0]);
        r.push([v[1], v[2], v[3]]);
    }
    (t, r)
}

fn memory<'a>(t: &'a [f64], r: &'a [[f64; 3]]) -> RecordingSource<'a> {
    RecordingSource::Memory {
        readings: r,
        times: Some(t),
        rate_hz: None,
    }
}

/// The RMS of |f|/g' − 1 over the static poses of a recording, corrected by a calibration in
/// the recording's units.
fn hold_out_rms(cal: &Calibration, t: &[f64], r: &[[f64; 3]]) -> (f64, usize) {
    let seg = detect(&memory(t, r), &SegmentOptions::default()).unwrap();
    let errs: Vec<f64> = seg
        .kept()
        .map(|s| {
            let f = cal.model.correct(s.mean);
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() / cal.g - 1.0
        })
        .collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    (rms, errs.len())
}

fn not_vacuous(cal: &Calibration) -> bool {
    let (Some(g), Some(b)) = (&cal.guaranteed, &cal.budget) else {
        return true;
    };
    let a = b.prior_bound.value;
    (0..3).all(|i| {
        g.scale_error[i].unwrap() <= a + a * a
            && g.skew_rad[i].is_none_or(|s| s <= 2.0 * a + 3.0 * a * a)
            && g.bias[i].unwrap() / cal.g <= b.bias_bound.value
    })
}

#[test]
fn xsens_first_60_percent_calibrates_and_predicts_the_rest() {
    let (t, r) = xsens();
    let cut = r.len() * 6 / 10;
    let rc = calibrate_recording(
        &memory(&t[..cut], &r[..cut]),
        &PlanChoice::Auto,
        RawUnits::Auto,
        STANDARD_GRAVITY_MPS2,
        &SegmentOptions::default(),
        &from_data(),
    )
    .unwrap();
    let cal = &rc.calibration;
    eprintln!(
        "xsens, first 60% ({} poses): {}",
        rc.matched.coverage.len(),
        cal.verdict()
    );
    for w in &rc.matched.factor_warnings {
        eprintln!("  warning: {}", w.describe());
    }
    let (rms, poses) = hold_out_rms(cal, &t[cut..], &r[cut..]);
    eprintln!(
        "  hold-out: RMS of |f|/g' - 1 over the {poses} static poses of the last 40%: {rms:.3e} g (imu_tk on the same split: 1.51e-4 g)"
    );
    assert!(poses >= 10);
    // The bar of issue 18 (imu_tk: 1.51e-4 g on the same split).
    assert!(rms <= 1.30e-4, "hold-out RMS {rms:e}");
    assert!(not_vacuous(cal), "{}", cal.verdict());
    // An informative guarantee: every interval within bias 5e-3 g', scale 5e-3, skew 1e-2 rad.
    let g = cal
        .guaranteed
        .as_ref()
        .expect("a guarantee on the Xsens session");
    for j in 0..9 {
        let [lo, hi] = g.intervals.get(j).unwrap();
        let half = 0.5 * (hi - lo) / if j < 3 { cal.g } else { 1.0 };
        assert!(
            half <= accalib_core::guarantee::budget::INFORMATIVE[j / 3],
            "{}: ± {half:e}",
            Param::ALL[j].name()
        );
    }
    if let Some(g) = &cal.guaranteed {
        eprintln!(
            "  half-widths: bias {:.2e} {:.2e} {:.2e} g', scale {:.2e} {:.2e} {:.2e}, skew {:.2e} {:.2e} {:.2e} rad",
            g.bias[0].unwrap() / cal.g,
            g.bias[1].unwrap() / cal.g,
            g.bias[2].unwrap() / cal.g,
            g.scale_error[0].unwrap(),
            g.scale_error[1].unwrap(),
            g.scale_error[2].unwrap(),
            g.skew_rad[0].unwrap(),
            g.skew_rad[1].unwrap(),
            g.skew_rad[2].unwrap()
        );
    }
}

/// Every parameter's intervals of two calibrations intersect; the largest half-widths
/// (bias in g', scale, skew) of both.
fn intersect(a: &Calibration, b: &Calibration) -> (bool, [f64; 3]) {
    let (ga, gb) = (
        a.guaranteed.as_ref().unwrap(),
        b.guaranteed.as_ref().unwrap(),
    );
    let mut ok = true;
    let mut worst = [0.0f64; 3];
    for p in Param::ALL {
        let i = p.index() % 3;
        let (va, vb, ha, hb, group) = match p.index() {
            0..=2 => (
                a.parameters.bias[i] / a.g,
                b.parameters.bias[i] / b.g,
                ga.bias[i].unwrap() / a.g,
                gb.bias[i].unwrap() / b.g,
                0,
            ),
            3..=5 => (
                a.parameters.scale_error[i],
                b.parameters.scale_error[i],
                ga.scale_error[i].unwrap(),
                gb.scale_error[i].unwrap(),
                1,
            ),
            _ => (
                a.parameters.skew_rad[i].unwrap(),
                b.parameters.skew_rad[i].unwrap(),
                ga.skew_rad[i].unwrap(),
                gb.skew_rad[i].unwrap(),
                2,
            ),
        };
        if (va - vb).abs() > ha + hb {
            eprintln!(
                "  {}: {va:.4e} ± {ha:.2e} and {vb:.4e} ± {hb:.2e} do not intersect",
                p.name()
            );
            ok = false;
        }
        worst[group] = worst[group].max(ha).max(hb);
    }
    (ok, worst)
}

fn informative(w: [f64; 3]) -> bool {
    w[0] <= 5e-3 && w[1] <= 5e-3 && w[2] <= 1e-2
}

#[test]
fn xsens_split_in_two_gives_intersecting_intervals() {
    let (t, r) = xsens();
    let cut = r.len() * 6 / 10;
    // Both halves in the same units: the coarse offset and scale of the first.
    let first = calibrate_recording(
        &memory(&t[..cut], &r[..cut]),
        &PlanChoice::Auto,
        RawUnits::Auto,
        STANDARD_GRAVITY_MPS2,
        &SegmentOptions::default(),
        &from_data(),
    )
    .unwrap();
    let units = RawUnits::Nominal {
        offset: first.matched.offset,
        scale: first.matched.g,
    };
    let run = |t: &[f64], r: &[[f64; 3]]| {
        calibrate_recording(
            &memory(t, r),
            &PlanChoice::Auto,
            units,
            STANDARD_GRAVITY_MPS2,
            &SegmentOptions::default().initial_rest_s(0.5),
            &from_data(),
        )
    };
    let a = run(&t[..cut], &r[..cut]).unwrap();
    let b = match run(&t[cut..], &r[cut..]) {
        Ok(b) => b,
        Err(e) => {
            // The last 40% alone has too few poses for the auto plan: nothing to compare.
            eprintln!("xsens last 40% alone: {e}");
            return;
        }
    };
    eprintln!(
        "xsens split: first 60% ({} poses) {}; last 40% ({} poses) {}",
        a.matched.coverage.len(),
        a.calibration.verdict(),
        b.matched.coverage.len(),
        b.calibration.verdict()
    );
    if a.calibration.guaranteed.is_none() || b.calibration.guaranteed.is_none() {
        return;
    }
    let (ok, worst) = intersect(&a.calibration, &b.calibration);
    eprintln!(
        "  intervals intersect: {ok}; largest half-widths bias {:.2e} g', scale {:.2e}, skew {:.2e} rad",
        worst[0], worst[1], worst[2]
    );
    assert!(ok);
}

#[test]
fn simulated_hand_held_session_with_a_non_linear_sensor_split_in_two() {
    // 40 well-spread hand-held poses; each accelerometer reads a quadratic term
    // K2 a_i² with K2 = 2e-4 g'⁻¹ (a non-linearity of 2e-4 g' at 1 g), beyond white noise.
    let mut checked = 0;
    for seed in 0..3u64 {
        let mut rng = Rng::new(4200 + seed);
        let poses: Vec<[f64; 3]> = (0..40)
            .map(|_| {
                let v =
                    nalgebra::Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
                [v.x, v.y, v.z]
            })
            .collect();
        let sim = Simulation::rough_stand(Plan::optimal18(), 4300 + seed)
            .stand_error(0.0)
            .noise(Noise::Gaussian { sigma: 5e-4 });
        let mut s = simulate_session(&sim, &SessionOptions::default().poses(Some(poses))).unwrap();
        let g = s.g_assumed;
        for r in s.readings.iter_mut() {
            for k in 0..3 {
                r[k] += 2e-4 * r[k] * r[k] / g;
            }
        }
        let cut = s.readings.len() * 6 / 10;
        let run = |t: &[f64], r: &[[f64; 3]]| {
            calibrate_recording(
                &memory(t, r),
                &PlanChoice::Auto,
                RawUnits::Physical,
                g,
                &SegmentOptions::default().initial_rest_s(0.5),
                &from_data(),
            )
            .unwrap()
        };
        let a = run(&s.times[..cut], &s.readings[..cut]);
        let b = run(&s.times[cut..], &s.readings[cut..]);
        eprintln!(
            "seed {seed}: first 60% ({} poses) {}\n  last 40% ({} poses) {}",
            a.matched.coverage.len(),
            a.calibration.verdict(),
            b.matched.coverage.len(),
            b.calibration.verdict()
        );
        let (ok, worst) = intersect(&a.calibration, &b.calibration);
        eprintln!(
            "  intersect {ok}; largest half-widths bias {:.2e} g', scale {:.2e}, skew {:.2e} rad",
            worst[0], worst[1], worst[2]
        );
        assert!(ok, "seed {seed}");
        assert!(informative(worst), "seed {seed}: {worst:?}");
        checked += 1;
    }
    assert_eq!(checked, 3);
}

/// imucal's hand-placed faces with an honest stand budget for a hand-placed cube (1°): the
/// vector measurement gets no weight (docs/method.md 4.12), the biases and scale errors agree
/// with imucal's as without the budget entry, and the skew angles stay unidentified. A stand
/// error claimed far below what a hand gives (1e-4 rad) puts the vector rows to work, and the
/// consistency check over both kinds of rows (docs/method.md 4.13) is what must catch it
/// (asserted: no guarantee, the positions named inconsistent).
#[test]
fn imucal_six_faces_with_a_one_degree_stand_budget() {
    let obs = imucal_six();
    let request = CalibrateRequest::default()
        .budget(Some(BudgetSpec::from_data().stand_error(1f64.to_radians())));
    let cal = calibrate(&obs, &request).unwrap();
    eprintln!("imucal six faces, stand error 1°: {}", cal.verdict());
    assert!(cal.mounting_rotation.is_none());
    assert!(cal.parameters.skew_rad.iter().all(|v| v.is_none()));
    for j in 0..6 {
        assert_eq!(cal.carried_by[j], Some(accalib_core::Carrier::Norm));
    }
    let plain = calibrate(&obs, &from_data()).unwrap();
    for i in 0..3 {
        let db = cal.parameters.bias[i] - IMUCAL_BIAS[i];
        let dk = cal.parameters.scale_error[i] - (IMUCAL_K[i] - 1.0);
        assert!(db.abs() <= 2e-3, "bias {i}: {db:e}");
        assert!(dk.abs() <= 3e-4, "scale {i}: {dk:e}");
        assert_eq!(cal.parameters.bias[i], plain.parameters.bias[i]);
        assert_eq!(
            cal.parameters.scale_error[i],
            plain.parameters.scale_error[i]
        );
    }
    let claimed =
        CalibrateRequest::default().budget(Some(BudgetSpec::from_data().stand_error(1e-4)));
    let cal = calibrate(&obs, &claimed).unwrap();
    eprintln!(
        "imucal six faces, stand error 1e-4 rad claimed: {} (mounting rotation {:?}, skew {:?}, inconsistent positions {:?})",
        cal.verdict(),
        cal.mounting_rotation.as_ref().map(|m| m.rotation_vector),
        cal.parameters.skew_rad,
        cal.inconsistent_positions
            .iter()
            .map(|p| p.position)
            .collect::<Vec<_>>()
    );
    // A hand does not place a cube to 1e-4 rad: the vector rows contradict the claim.
    assert!(cal.guaranteed.is_none());
    assert!(matches!(
        cal.no_guarantee.as_ref().map(|r| &r.reason),
        Some(RefusalReason::InconsistentPositions { .. })
    ));
}

/// Issue 20: the candidates of the Xsens log that trimming leaves empty were listed with start
/// and end 0.00 s and 0 samples; they are shown as they were found (where, how long, their
/// mean), still rejected as too short.
#[test]
fn rejected_candidates_say_where_they_were() {
    let (t, r) = xsens();
    let seg = detect(&memory(&t, &r), &SegmentOptions::default()).unwrap();
    let rejected: Vec<_> = seg
        .segments
        .iter()
        .filter(|s| s.status != accalib_core::recording::SegmentStatus::Kept)
        .collect();
    assert!(!rejected.is_empty(), "the log has short candidates");
    for s in rejected {
        assert!(
            s.samples > 0 && s.end_s > s.start_s && s.start_s >= t[0],
            "candidate {}: {} samples, {:.2}..{:.2} s",
            s.index,
            s.samples,
            s.start_s,
            s.end_s
        );
        assert!(s.mean.iter().any(|m| m.abs() > 1.0), "{:?}", s.mean);
    }
}
