//! The gyro stage (issue 11, docs/method.md 10): recovery on simulated sessions, convergence
//! from nominal (property test), coverage of the first-order intervals, the known-angle and
//! known-rate rotations, the Earth rate, imu_tk's and imucal's real sessions, and every
//! rejection with its message.

use accalib_core::gyro::{
    AccelReference, BudgetSource, GSensitivity, GSensitivityStatus, GyroBudget, GyroCalibration,
    GyroEstimator, GyroMethod, GyroModel, GyroOptions, GyroRecording, GyroUnit, KnownRotation,
    StaticInterval, calibrate_gyro, evaluate_motions,
};
use accalib_core::method::estimate::Estimator;
use accalib_core::recording::{
    RawUnits, RecordingSource, Segment, SegmentOptions, calibrate_recording, detect,
};
use accalib_core::simulate::{
    GyroSim, Rng, SessionOptions, SimRotation, SimulatedSession, simulate_session,
};
use accalib_core::{
    CalibrateRequest, Error, IterationOptions, Noise, Observations, Plan, PlanChoice, PriorBudget,
    Simulation, TriadModel, calibrate,
};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// Helpers

/// Random hand-held poses: directions spread over the sphere.
fn random_poses(rng: &mut Rng, n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|_| {
            let v = [rng.normal(), rng.normal(), rng.normal()];
            let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / norm, v[1] / norm, v[2] / norm]
        })
        .collect()
}

/// A short hand-held session with a gyro, small enough for debug-build loops (accelerometer
/// noise 1e-4 g per sample).
fn small_session(seed: u64, gyro: GyroSim, poses: usize, rate_hz: f64) -> SimulatedSession {
    session_with(seed, gyro, poses, rate_hz, Noise::Gaussian { sigma: 1e-4 })
}

fn session_with(
    seed: u64,
    gyro: GyroSim,
    poses: usize,
    rate_hz: f64,
    accel_noise: Noise,
) -> SimulatedSession {
    let mut rng = Rng::new(seed ^ 0xABCD);
    let sim = Simulation::new(Plan::optimal18(), seed).noise(accel_noise);
    let opts = SessionOptions::default()
        .rate_hz(rate_hz)
        .dwell_s(4.0)
        .dwell_jitter_s(0.5)
        .move_s(2.0)
        .initial_rest_s(2.0)
        .settle_amplitude(0.005)
        .poses(Some(random_poses(&mut rng, poses)))
        .gyro(Some(gyro));
    simulate_session(&sim, &opts).unwrap()
}

/// The accelerometer of a simulated session calibrated by the recording chain, and the static
/// intervals its detector kept. With a plan and an accelerometer budget, the pose directions
/// carry the accelerometer's guaranteed error; the `auto` plan without a budget leaves the
/// direction error to the gyro budget's assumption.
fn accel_of(
    s: &SimulatedSession,
    plan: PlanChoice,
    budget: Option<PriorBudget>,
) -> Option<(AccelReference, Vec<StaticInterval>)> {
    let src = RecordingSource::Memory {
        readings: &s.readings,
        times: Some(&s.times),
        rate_hz: None,
    };
    let request = CalibrateRequest::default().budget(budget);
    let rc = calibrate_recording(
        &src,
        &plan,
        RawUnits::Physical,
        s.g_assumed,
        &SegmentOptions::default(),
        &request,
    )
    .ok()?;
    Some((
        AccelReference::from_calibration(&rc.calibration),
        StaticInterval::from_segments(rc.matched.segmentation.segments.iter()),
    ))
}

/// The exact accelerometer of a simulated session (its truth).
fn exact_accel(s: &SimulatedSession) -> AccelReference {
    AccelReference::new(
        TriadModel::new(s.truth.bias, s.truth.matrix).unwrap(),
        s.g_assumed,
    )
}

fn recording<'a>(s: &'a SimulatedSession) -> GyroRecording<'a> {
    GyroRecording {
        times: &s.times,
        accel: &s.readings,
        gyro: &s.gyro.as_ref().unwrap().readings,
    }
}

/// Errors of a calibration against the simulated truth: bias (raw), scale errors, cross terms.
fn gyro_errors(c: &GyroCalibration, s: &SimulatedSession) -> ([f64; 3], [f64; 3], [f64; 6]) {
    let t = &s.gyro.as_ref().unwrap().truth;
    (
        std::array::from_fn(|i| c.bias[i] - t.bias[i]),
        std::array::from_fn(|i| c.scale_error[i] - t.scale_error[i]),
        std::array::from_fn(|i| c.cross_axis[i] - t.cross_axis[i]),
    )
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

// ---------------------------------------------------------------------------------------------
// Simulated sessions

/// White noise: the errors are at the white-noise standard errors the calibration reports
/// (docs/method.md 10.7), over the full chain (the accelerometer calibrated by the recording
/// chain, the static intervals from its detector).
#[test]
fn simulated_sessions_recover_to_the_noise_floor() {
    let mut z2 = 0.0;
    let mut count = 0.0;
    let mut worst_z: f64 = 0.0;
    let mut worst_scale: f64 = 0.0;
    let mut worst_bias: f64 = 0.0;
    let mut done = 0;
    for seed in 0..20u64 {
        let gyro = GyroSim::default()
            .noise(Noise::Gaussian { sigma: 2e-3 })
            .g_sensitivity_bound(2e-3);
        let s = small_session(seed, gyro, 14, 100.0);
        let Some((accel, statics)) = accel_of(&s, PlanChoice::Auto, None) else {
            continue;
        };
        let c = calibrate_gyro(
            &recording(&s),
            &accel,
            &statics,
            &[],
            &GyroOptions::default(),
        )
        .unwrap();
        assert_eq!(c.method, GyroMethod::Motions);
        assert_eq!(c.g_sensitivity_status, GSensitivityStatus::Estimated);
        done += 1;
        let (b, k, x) = gyro_errors(&c, &s);
        let se = &c.standard_errors;
        for i in 0..3 {
            let z = k[i] / se.scale_error[i];
            z2 += z * z;
            count += 1.0;
            worst_z = worst_z.max(z.abs());
            worst_bias = worst_bias.max((b[i] / se.bias[i]).abs());
        }
        for i in 0..6 {
            let z = x[i] / se.cross_axis[i];
            z2 += z * z;
            count += 1.0;
            worst_z = worst_z.max(z.abs());
        }
        worst_scale = worst_scale.max(max_abs(&k));
        // Inside the guaranteed intervals too.
        let iv = c.intervals.as_ref().expect("consistent with the budget");
        for i in 0..3 {
            assert!(k[i].abs() <= iv.scale_error[i], "seed {seed}");
            assert!(b[i].abs() <= iv.bias[i], "seed {seed}");
        }
    }
    let rms_z = (z2 / count).sqrt();
    eprintln!(
        "{done} sessions: RMS of error / standard error {rms_z:.2}, largest {worst_z:.2}; largest scale error {worst_scale:.2e}; largest bias error / standard error {worst_bias:.2}"
    );
    assert!(done >= 18);
    // At the noise floor: the errors are the white-noise standard errors' size.
    assert!(rms_z > 0.5 && rms_z < 1.6, "{rms_z}");
    assert!(worst_z < 5.0, "{worst_z}");
    assert!(worst_bias < 5.0, "{worst_bias}");
    assert!(worst_scale < 1e-3, "{worst_scale}");
}

/// Noise-free: from the nominal start the fit converges to the truth, up to the integration
/// error of the sampled path (O(h²), docs/method.md 10.3).
#[test]
fn noise_free_sessions_converge_to_the_truth() {
    for (rate, limit) in [(100.0, 4e-5), (400.0, 3e-6)] {
        let gyro = GyroSim::default()
            .matrix_bound(2e-2)
            .bias_bound(2e-2)
            .g_sensitivity_bound(2e-3);
        let s = small_session(3, gyro, 12, rate);
        let c = calibrate_gyro(
            &recording(&s),
            &exact_accel(&s),
            &s.gyro.as_ref().unwrap().rests,
            &[],
            &GyroOptions::default(),
        )
        .unwrap();
        let (b, k, x) = gyro_errors(&c, &s);
        eprintln!(
            "{rate} Hz, noise-free: scale {:.1e}, cross {:.1e}, bias {:.1e} rad/s",
            max_abs(&k),
            max_abs(&x),
            max_abs(&b)
        );
        assert!(c.converged);
        assert!(max_abs(&k) < limit && max_abs(&x) < limit, "{k:?} {x:?}");
        // The accelerometer's noise (1e-4 g) seen through the g-sensitivity: about 1e-8 rad/s.
        assert!(max_abs(&b) < 1e-7, "{b:?}");
    }
}

proptest! {
    // 12 cases in the normal suite; GYRO_CASES=400 for a longer run (400 of 400 passed).
    #![proptest_config(ProptestConfig {
        cases: std::env::var("GYRO_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(12),
        ..ProptestConfig::default()
    })]

    /// From the nominal scale and axes, on random gyros (X_g up to 3e-2, biases up to 5e-2
    /// rad/s, g-sensitivity up to 3e-3 rad/s per g) and random poses, noise-free, the fit
    /// converges to the truth up to the integration error (a few 1e-6 at 200 Hz).
    #[test]
    fn the_fit_converges_from_nominal(seed in 0u64..1_000_000, a in 1e-3f64..3e-2, b in 1e-3f64..5e-2) {
        let gyro = GyroSim::default()
            .matrix_bound(a)
            .bias_bound(b)
            .g_sensitivity_bound(3e-3)
            .scale(4770.0)
            .offset([32768.0; 3]);
        let s = session_with(seed, gyro, 12, 200.0, Noise::None);
        let c = calibrate_gyro(
            &recording(&s),
            &exact_accel(&s),
            &s.gyro.as_ref().unwrap().rests,
            &[],
            &GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 }),
        )
        .unwrap();
        let (bias, k, x) = gyro_errors(&c, &s);
        prop_assert!(c.converged);
        prop_assert!(max_abs(&k) < 2e-5, "{:?}", k);
        prop_assert!(max_abs(&x) < 2e-5, "{:?}", x);
        prop_assert!(max_abs(&bias) / 4770.0 < 1e-9, "{:?}", bias);
    }
}

/// One coverage trial on the 18-position plan held by hand (a rough stand): the accelerometer
/// calibrated with its own guaranteed intervals (bounded noise), so the pose directions carry a
/// guaranteed error; the gyro with bounded noise (half uniform per sample, half a constant
/// offset per stretch of the session, the kind of error averaging does not remove), the
/// budget given with the true bound, an Earth rate in half the trials (its latitude given to
/// the calibration in two thirds of those), and g-sensitivity in half.
fn coverage_trial(seed: u64) -> Option<(f64, f64, f64, f64)> {
    let mut rng = Rng::new(seed ^ 0xC0FE);
    let u = [1e-3, 3e-3, 1e-2][(seed % 3) as usize];
    let latitude = seed.is_multiple_of(2).then(|| rng.symmetric(80.0));
    let gyro = GyroSim::default()
        .noise(Noise::Uniform { bound: 0.5 * u })
        .matrix_bound(2e-2)
        .g_sensitivity_bound(if seed % 4 < 2 { 2e-3 } else { 0.0 })
        .latitude_deg(latitude);
    let sim =
        Simulation::rough_stand(Plan::optimal18(), seed).noise(Noise::Uniform { bound: 1e-4 });
    let opts = SessionOptions::default()
        .rate_hz(50.0)
        .dwell_s(4.0)
        .dwell_jitter_s(0.5)
        .move_s(2.0)
        .initial_rest_s(2.0)
        .settle_amplitude(0.005)
        .gyro(Some(gyro));
    let mut s = simulate_session(&sim, &opts).ok()?;
    // The constant part, ±u/2 per axis: in one trial of two it changes every 0.7 s; in the
    // other it has one sign at rest and the opposite during every move (per axis), so that the
    // bias taken at rest errs by u during the moves: the worst kind for the scale.
    {
        let dwells = s.dwells.clone();
        let g = s.gyro.as_mut().unwrap();
        let signs = [0, 1, 2].map(|_| if rng.unit() < 0.5 { -0.5 * u } else { 0.5 * u });
        let mut offset = [0.0; 3];
        let mut next = 0.0;
        for (i, r) in g.readings.iter_mut().enumerate() {
            let t = s.times[i];
            if seed % 4 == 1 || seed % 4 == 3 {
                let resting = dwells.iter().any(|&(_, a, b)| t >= a && t < b);
                offset = signs.map(|v| if resting { v } else { -v });
            } else if t >= next {
                offset = [0, 1, 2].map(|_| if rng.unit() < 0.5 { -0.5 * u } else { 0.5 * u });
                next = t + 0.7;
            }
            for k in 0..3 {
                r[k] += offset[k];
            }
        }
    }
    let (accel, statics) = accel_of(
        &s,
        PlanChoice::Plan(Plan::optimal18()),
        Some(PriorBudget::default().noise(1.1e-4)),
    )?;
    let options = GyroOptions::default()
        .latitude_deg(latitude.filter(|_| seed % 3 != 1))
        .g_sensitivity(if seed.is_multiple_of(5) {
            GSensitivity::Off
        } else {
            GSensitivity::Auto
        })
        .budget(
            GyroBudget::default()
                .sample_noise(Some(u))
                .g_sensitivity(Some(2e-3)),
        );
    let c = calibrate_gyro(&recording(&s), &accel, &statics, &[], &options).ok()?;
    let iv = c.intervals.as_ref()?;
    let (b, k, x) = gyro_errors(&c, &s);
    let mut worst = (0.0f64, 0.0f64, 0.0f64, c.consistency.ratio);
    for i in 0..3 {
        worst.0 = worst.0.max(b[i].abs() / iv.bias[i]);
        worst.1 = worst.1.max(k[i].abs() / iv.scale_error[i]);
    }
    for i in 0..6 {
        worst.2 = worst.2.max(x[i].abs() / iv.cross_axis[i]);
    }
    Some(worst)
}

fn coverage(trials: u64) {
    let mut n = 0;
    let mut skipped = 0;
    let mut worst = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for seed in 0..trials {
        match coverage_trial(seed) {
            Some(w) => {
                n += 1;
                worst.0 = worst.0.max(w.0);
                worst.1 = worst.1.max(w.1);
                worst.2 = worst.2.max(w.2);
                worst.3 = worst.3.max(w.3);
                assert!(
                    w.0 <= 1.0 && w.1 <= 1.0 && w.2 <= 1.0,
                    "seed {seed}: the truth is outside an interval: {w:?}"
                );
            }
            None => skipped += 1,
        }
    }
    eprintln!(
        "{n} calibrations, {skipped} skipped: largest |error| / half-width: bias {:.3}, scale {:.3}, cross-axis {:.3}; largest consistency ratio {:.3}",
        worst.0, worst.1, worst.2, worst.3
    );
    assert!(
        skipped * 20 <= trials as usize,
        "{skipped} of {trials} trials skipped"
    );
}

/// The truth lies inside every interval (the quick variant of the 1,000-trial test below).
#[test]
fn intervals_contain_the_truth() {
    coverage(60);
}

/// The truth lies inside every interval in 1,000 calibrations. Long in a debug build: run with
/// `cargo test --release -p accalib-core --test gyro -- --ignored --nocapture`.
#[test]
#[ignore]
fn intervals_contain_the_truth_in_1000_trials() {
    coverage(1000);
}

// ---------------------------------------------------------------------------------------------
// Known rotations (Ferraris, turntables) and the Earth rate

/// A Ferraris session: the six faces, a −360° turn about the vertical in the +x, +y and +z
/// faces. The accelerometer is the exact one: a six-position accelerometer calibration does not
/// determine the accelerometer's skew, hence not its frame Op*, and the gyro comes out in
/// whatever frame the accelerometer calibration defines.
fn ferraris_session(seed: u64, noise: f64) -> (SimulatedSession, AccelReference) {
    let faces = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let turn = |pose| SimRotation {
        pose,
        angle_rad: -2.0 * std::f64::consts::PI,
        duration_s: 4.0,
    };
    let gyro = GyroSim::default()
        .noise(Noise::Gaussian { sigma: noise })
        .g_sensitivity_bound(1e-3)
        .scale(180.0 / std::f64::consts::PI)
        .rotations(vec![turn(1), turn(3), turn(5)]);
    let sim = Simulation::new(Plan::six(), seed).noise(Noise::Gaussian { sigma: 1e-4 });
    let opts = SessionOptions::default()
        .dwell_s(8.0)
        .poses(Some(faces))
        .gyro(Some(gyro));
    let s = simulate_session(&sim, &opts).unwrap();
    let accel = exact_accel(&s);
    (s, accel)
}

#[test]
fn ferraris_rotations_alone_and_with_the_motions() {
    for seed in 0..4u64 {
        let (s, accel) = ferraris_session(seed, 1e-3);
        let g = s.gyro.as_ref().unwrap();
        assert_eq!(g.rotations.len(), 3);
        let unit = GyroOptions::new(GyroUnit::DegPerSecond);
        // Known rotations for the matrix, the rests for the bias and g-sensitivity: imucal's
        // own method.
        let alone = calibrate_gyro(
            &recording(&s),
            &accel,
            &g.rests,
            &g.rotations,
            &unit.clone().motions(false),
        )
        .unwrap();
        assert_eq!(alone.method, GyroMethod::KnownRotations);
        // Both, with every rest.
        let both = calibrate_gyro(&recording(&s), &accel, &g.rests, &g.rotations, &unit).unwrap();
        assert_eq!(both.method, GyroMethod::MotionsAndKnownRotations);
        for c in [&alone, &both] {
            let (b, k, x) = gyro_errors(c, &s);
            let se = &c.standard_errors;
            eprintln!(
                "seed {seed}, {}: scale {:.1e} (standard error {:.1e}), cross {:.1e} ({:.1e}), bias {:.1e} deg/s; rotations RMS {:.3}°",
                c.method.as_str(),
                max_abs(&k),
                se.scale_error[0],
                max_abs(&x),
                se.cross_axis[0],
                max_abs(&b),
                c.residuals.rotation_rms_deg.unwrap()
            );
            // At the noise floor: a turn's angle with white noise of 1e-3 rad/s over 4 s is
            // known to about 2e-4 rad of 2π.
            for i in 0..3 {
                assert!(k[i].abs() < 5.0 * se.scale_error[i], "{k:?} {se:?}");
            }
            for i in 0..6 {
                assert!(x[i].abs() < 5.0 * se.cross_axis[i], "{x:?} {se:?}");
            }
            assert!(max_abs(&k) < 3e-4 && max_abs(&x) < 5e-4, "{k:?} {x:?}");
            let iv = c.intervals.as_ref().unwrap();
            for i in 0..3 {
                assert!(k[i].abs() <= iv.scale_error[i] && b[i].abs() <= iv.bias[i]);
            }
        }
        // The constant-rate part of each turn as a turntable segment of known rate.
        let rate = calibrate_gyro(
            &recording(&s),
            &accel,
            &g.rests,
            &g.rate_segments,
            &unit.clone().motions(false),
        )
        .unwrap();
        let (_, k, x) = gyro_errors(&rate, &s);
        assert!(max_abs(&k) < 2e-4 && max_abs(&x) < 5e-4, "{k:?} {x:?}");
    }
}

/// A navigation-grade gyro (bias 1e-5 rad/s, below the Earth rate; noise 1e-6 rad/s) at a
/// latitude: with the latitude the vertical Earth rate is removed and only the horizontal part
/// is left to the budget; without it, the whole Earth rate is. Both intervals hold.
#[test]
fn the_earth_rate_with_and_without_the_latitude() {
    let mut with_sq = 0.0;
    let mut without_sq = 0.0;
    let mut hw = (0.0f64, 0.0f64);
    for seed in 0..8u64 {
        let gyro = GyroSim::default()
            .bias_bound(1e-5)
            .noise(Noise::Gaussian { sigma: 1e-6 })
            .latitude_deg(Some(48.0));
        let s = small_session(seed, gyro, 12, 100.0);
        let accel = exact_accel(&s);
        let rests = &s.gyro.as_ref().unwrap().rests;
        for latitude in [Some(48.0), None] {
            let options = GyroOptions::default()
                .latitude_deg(latitude)
                .g_sensitivity(GSensitivity::Off)
                .budget(GyroBudget::default().direction(Some(1e-5)));
            let c = calibrate_gyro(&recording(&s), &accel, rests, &[], &options).unwrap();
            let (b, _, _) = gyro_errors(&c, &s);
            let iv = c.intervals.as_ref().unwrap();
            for i in 0..3 {
                assert!(
                    b[i].abs() <= iv.bias[i],
                    "{latitude:?}: {b:?} {:?}",
                    iv.bias
                );
            }
            let e2: f64 = b.iter().map(|v| v * v).sum();
            match latitude {
                Some(_) => {
                    with_sq += e2;
                    hw.0 = hw.0.max(iv.bias[0]);
                    assert_eq!(c.budget.earth_rate.source, BudgetSource::Given);
                }
                None => {
                    without_sq += e2;
                    hw.1 = hw.1.max(iv.bias[0]);
                    assert_eq!(c.budget.earth_rate.source, BudgetSource::Assumed);
                }
            }
        }
    }
    let (with, without) = ((with_sq / 24.0).sqrt(), (without_sq / 24.0).sqrt());
    eprintln!(
        "bias error RMS with the latitude {with:.2e} rad/s (half-width {:.2e}), without {without:.2e} (half-width {:.2e}); Earth rate 7.29e-5",
        hw.0, hw.1
    );
    assert!(with < without, "{with:e} {without:e}");
    assert!(hw.0 < hw.1);
}

/// The minimax estimator: its half-widths are the LP optimum, never above the least-squares
/// ones, and its intervals hold.
#[test]
fn minimax_half_widths_are_at_most_the_least_squares_ones() {
    for seed in 0..3u64 {
        let gyro = GyroSim::default().noise(Noise::Uniform { bound: 1e-3 });
        let s = small_session(seed, gyro, 12, 100.0);
        let accel = exact_accel(&s);
        let rests = &s.gyro.as_ref().unwrap().rests;
        let base = GyroOptions::default().budget(
            GyroBudget::default()
                .sample_noise(Some(1e-3))
                .direction(Some(1e-5)),
        );
        let ls = calibrate_gyro(&recording(&s), &accel, rests, &[], &base).unwrap();
        let mm = calibrate_gyro(
            &recording(&s),
            &accel,
            rests,
            &[],
            &base.clone().estimator(GyroEstimator::Minimax),
        )
        .unwrap();
        let (a, b) = (ls.intervals.clone().unwrap(), mm.intervals.clone().unwrap());
        let (_, k, x) = gyro_errors(&mm, &s);
        for p in 0..9 {
            assert!(b.matrix_error[p] <= a.matrix_error[p] * (1.0 + 1e-6), "{p}");
        }
        for i in 0..3 {
            assert!(k[i].abs() <= b.scale_error[i]);
        }
        for i in 0..6 {
            assert!(x[i].abs() <= b.cross_axis[i]);
        }
        eprintln!(
            "seed {seed}: scale half-widths least squares {:.2e}, minimax {:.2e}",
            a.scale_error[0], b.scale_error[0]
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Real sessions (tests/data/real, README there)

fn real(name: &str) -> String {
    let path = format!(
        "{}/../../tests/data/real/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// imu_tk's whitespace-separated `t x y z` rows.
fn read_imu_tk(name: &str) -> (Vec<f64>, Vec<[f64; 3]>) {
    let mut t = Vec::new();
    let mut v = Vec::new();
    for line in real(name).lines() {
        let x: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        if x.len() == 4 {
            t.push(x[0]);
            v.push([x[1], x[2], x[3]]);
        }
    }
    (t, v)
}

/// The accelerometer of the Xsens session's first part: the recording chain with the `auto`
/// plan and raw units auto when it accepts the session; until issue 9's identifiability fix it
/// refuses it ("not identifiable: skew_13"), and the same least-squares iteration on the
/// detector's segment means is built here instead (budget-free, directions refined).
fn xsens_accel(t: &[f64], a: &[[f64; 3]]) -> (AccelReference, &'static str) {
    let g_mag = 9.81744; // imu_tk's test app
    let src = RecordingSource::Memory {
        readings: a,
        times: Some(t),
        rate_hz: None,
    };
    match calibrate_recording(
        &src,
        &PlanChoice::Auto,
        RawUnits::Auto,
        g_mag,
        &SegmentOptions::default(),
        &CalibrateRequest::default(),
    ) {
        Ok(rc) => (
            AccelReference::from_calibration(&rc.calibration),
            "calibrate_recording (auto plan, raw units auto)",
        ),
        Err(Error::NotIdentifiable { .. }) => {
            let seg = detect(&src, &SegmentOptions::default()).unwrap();
            let kept: Vec<&Segment> = seg.kept().collect();
            // The datasheet's offset and scale (32768 counts, ~414 counts per m/s²).
            let offset = 32768.0;
            let gp = 414.0 * g_mag;
            let readings: Vec<[f64; 3]> = kept.iter().map(|s| s.mean.map(|v| v - offset)).collect();
            let dirs: Vec<[f64; 3]> = readings
                .iter()
                .map(|r| {
                    let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                    r.map(|v| v / n)
                })
                .collect();
            let plan = Plan::from_directions("xsens", &dirs).unwrap();
            let obs = Observations::from_means(&plan, &readings, gp).unwrap();
            let request = CalibrateRequest::default().options(
                IterationOptions::default()
                    .refine_directions(true)
                    .estimator(Estimator::LeastSquares)
                    .max_iterations(50),
            );
            let cal = calibrate(&obs, &request).unwrap();
            let b = cal.model.bias();
            let model = cal.model.with_bias(b.map(|v| v + offset));
            (
                AccelReference::new(model, cal.g),
                "least squares on the detector's segment means (the auto plan refuses the session)",
            )
        }
        Err(e) => panic!("{e}"),
    }
}

/// imu_tk's Xsens log: fitted on the first 60 % of the rows with only the datasheet's nominal
/// scale, checked on every motion between two static poses of the last 40 %.
#[test]
fn xsens_hold_out_motions() {
    let (t, a) = read_imu_tk("imu_tk_xsens_acc.txt");
    let (tg, g) = read_imu_tk("imu_tk_xsens_gyro.txt");
    assert_eq!(t, tg, "identical time stamps");
    let n = t.len() * 6 / 10;
    let (accel, how) = xsens_accel(&t[..n], &a[..n]);
    let seg = detect(
        &RecordingSource::Memory {
            readings: &a[..n],
            times: Some(&t[..n]),
            rate_hz: None,
        },
        &SegmentOptions::default(),
    )
    .unwrap();
    let statics = StaticInterval::from_segments(seg.segments.iter());
    let fit_part = GyroRecording {
        times: &t[..n],
        accel: &a[..n],
        gyro: &g[..n],
    };
    let c = calibrate_gyro(
        &fit_part,
        &accel,
        &statics,
        &[],
        &GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 }),
    )
    .unwrap();
    let hold = GyroRecording {
        times: &t[n..],
        accel: &a[n..],
        gyro: &g[n..],
    };
    let seg2 = detect(
        &RecordingSource::Memory {
            readings: &a[n..],
            times: Some(&t[n..]),
            rate_hz: None,
        },
        &SegmentOptions::default(),
    )
    .unwrap();
    let statics2 = StaticInterval::from_segments(seg2.segments.iter());
    let rms = |m: &GyroModel<f64>| -> (usize, f64) {
        let checks = evaluate_motions(&hold, &accel, m, &statics2, None).unwrap();
        let s: f64 = checks.iter().map(|c| c.residual_deg.powi(2)).sum();
        (checks.len(), (s / checks.len() as f64).sqrt())
    };
    let (motions, fitted) = rms(&c.model);
    // Datasheet scales, the initial rest's bias, no misalignment (imu_tk's comparison).
    let nominal = GyroModel::new(
        c.statics[0].mean,
        [[4770.0, 0.0, 0.0], [0.0, 4770.0, 0.0], [0.0, 0.0, 4770.0]],
        None,
    )
    .unwrap();
    let (_, datasheet) = rms(&nominal);
    let tk = accalib_core::gyro::convention::to_imu_tk(&accel.model, accel.g, 9.81744, &c.model);
    eprintln!(
        "Xsens: accelerometer by {how}; {} static poses and {} motions fitted (residual RMS {:.3}°), {motions} hold-out motions: RMS {fitted:.3}° calibrated, {datasheet:.3}° with the datasheet scale (imu_tk: 0.70° and 3.7°); imu_tk's 1/K = ({:.2}, {:.2}, {:.2}) counts per rad/s, bias ({:.2}, {:.2}, {:.2}); g-sensitivity {:?}",
        c.statics.len(),
        c.motions.len(),
        c.residuals.motion_rms_deg.unwrap(),
        1.0 / tk.gyro.scale[0],
        1.0 / tk.gyro.scale[1],
        1.0 / tk.gyro.scale[2],
        c.bias[0],
        c.bias[1],
        c.bias[2],
        c.g_sensitivity_status,
    );
    assert!(motions >= 10);
    assert!(fitted <= 0.70, "{fitted}");
    assert!(datasheet > 2.0, "{datasheet}");
    // The first-order intervals of the scale and cross terms are wide on this hand-held log
    // (± 0.2–0.5): the note names every one and the budget entry that makes most of it (the
    // sample-noise bound, summed over every sample of each motion) and what would narrow it.
    let iv = c.intervals.as_ref().expect("a consistent gyro budget");
    let wide: Vec<String> = (0..3)
        .filter(|&i| iv.scale_error[i] > accalib_core::gyro::GYRO_INFORMATIVE)
        .map(|i| format!("gyro_scale_{} ± ", i + 1))
        .collect();
    assert!(!wide.is_empty());
    let note = c
        .notes
        .iter()
        .find(|n| n.starts_with("wide gyro intervals"))
        .unwrap_or_else(|| panic!("no note on the wide intervals: {:?}", c.notes));
    for w in &wide {
        assert!(note.contains(w.as_str()), "{w} not in {note}");
    }
    assert!(
        note.contains("the sample-noise bound") && note.contains("would narrow it"),
        "{note}"
    );
}

/// imucal's example session with its own section list: the six faces (bias, g-sensitivity) and
/// the three −360° rotations x_rot, y_rot, z_rot, at 102.4 Hz, gyro in deg/s.
#[test]
fn imucal_example_session() {
    let rate = 102.4;
    let mut t = Vec::new();
    let mut acc = Vec::new();
    let mut gyr = Vec::new();
    let text = real("imucal_example_ferraris_session.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (c_n, c_g, c_a) = (col("n_samples"), col("gyr_x"), col("acc_x"));
    for line in lines {
        let x: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
        t.push(x[c_n] / rate);
        gyr.push([x[c_g], x[c_g + 1], x[c_g + 2]]);
        acc.push([x[c_a], x[c_a + 1], x[c_a + 2]]);
    }
    // The section list: {"x_p": {"start": 540, "end": 1271}, ...}, sample indices.
    let list: serde_json::Value =
        serde_json::from_str(&real("imucal_example_ferraris_session_list.json")).unwrap();
    let section = |name: &str| -> (usize, usize) {
        let s = &list[name];
        (
            s["start"].as_u64().unwrap() as usize,
            s["end"].as_u64().unwrap() as usize,
        )
    };
    let faces = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"];
    let interval = |(s, e): (usize, usize)| (s as f64 / rate, (e - 1) as f64 / rate);
    // The accelerometer from the six faces' means (imucal's grav = 9.81).
    let means: Vec<[f64; 3]> = faces
        .iter()
        .map(|f| {
            let (s, e) = section(f);
            let mut m = [0.0; 3];
            for a in &acc[s..e] {
                for k in 0..3 {
                    m[k] += a[k] / (e - s) as f64;
                }
            }
            m
        })
        .collect();
    let obs = Observations::from_means(&Plan::six(), &means, 9.81).unwrap();
    let acal = calibrate(&obs, &CalibrateRequest::default()).unwrap();
    let accel = AccelReference::new(acal.model, acal.g);
    let statics: Vec<StaticInterval> = faces
        .iter()
        .map(|f| {
            let (a, b) = interval(section(f));
            StaticInterval::new(a, b)
        })
        .collect();
    let rotations: Vec<KnownRotation> = ["x_rot", "y_rot", "z_rot"]
        .iter()
        .map(|r| {
            let (a, b) = interval(section(r));
            KnownRotation::angle_deg(a, b, accalib_core::gyro::DEFAULT_ROTATION_ANGLE_DEG).label(r)
        })
        .collect();
    let rec = GyroRecording {
        times: &t,
        accel: &acc,
        gyro: &gyr,
    };
    // imucal 2.6.0 on the same session (tests/data/real/README.md).
    let b_g = [-0.599669, -0.369843, 0.058774];
    let k_g = [1.027924, 0.982428, 0.998310];
    let k_ga = [
        [0.000390, -0.000458, -0.000030],
        [0.000432, 0.000487, 0.000618],
        [0.000100, -0.000091, 0.000236],
    ];
    for motions in [true, false] {
        let c = calibrate_gyro(
            &rec,
            &accel,
            &statics,
            &rotations,
            &GyroOptions::new(GyroUnit::DegPerSecond).motions(motions),
        )
        .unwrap();
        let db: Vec<f64> = (0..3).map(|i| c.bias[i] - b_g[i]).collect();
        let dk: Vec<f64> = (0..3).map(|i| c.scale_error[i] - (k_g[i] - 1.0)).collect();
        let im = accalib_core::gyro::convention::to_imucal(&accel.model, accel.g, 9.81, &c.model);
        eprintln!(
            "imucal session, {}: bias {:?} deg/s (imucal's {b_g:?}, differences {db:?}); scale errors {:?} (imucal's diag K_g − 1, differences {dk:?}); diag K_g in imucal's form {:?}; rotations {:?}",
            c.method.as_str(),
            c.bias,
            c.scale_error,
            im.k_g,
            c.rotations
                .iter()
                .map(|r| r.measured_deg)
                .collect::<Vec<_>>()
        );
        assert_eq!(c.rotations.len(), 3);
        assert_eq!(c.g_sensitivity_status, GSensitivityStatus::Estimated);
        for i in 0..3 {
            assert!(db[i].abs() <= 0.01, "bias {i}: {}", db[i]);
            assert!(dk[i].abs() <= 3e-3, "scale {i}: {}", dk[i]);
            // imucal's K_g is our row norm: the form reproduces 1 + k exactly.
            assert!((im.k_g[i] - (1.0 + c.scale_error[i])).abs() < 1e-12);
            // The g-sensitivity is imucal's K_ga (deg/s per m/s²), from the same six faces.
            for j in 0..3 {
                assert!(
                    (im.k_ga[i][j] - k_ga[i][j]).abs() < 3e-5,
                    "K_ga {i}{j}: {:?}",
                    im.k_ga
                );
            }
        }
        eprintln!("  K_ga {:?}", im.k_ga);
    }
}

// ---------------------------------------------------------------------------------------------
// Bad input: every rejection with its variant and message

fn base_session() -> SimulatedSession {
    small_session(
        11,
        GyroSim::default().noise(Noise::Gaussian { sigma: 1e-4 }),
        10,
        50.0,
    )
}

fn run(
    s: &SimulatedSession,
    times: &[f64],
    accel: &[[f64; 3]],
    gyro: &[[f64; 3]],
    statics: &[StaticInterval],
    rotations: &[KnownRotation],
    options: &GyroOptions,
) -> Error {
    calibrate_gyro(
        &GyroRecording { times, accel, gyro },
        &exact_accel(s),
        statics,
        rotations,
        options,
    )
    .unwrap_err()
}

#[test]
fn bad_input_is_rejected_with_a_specific_error() {
    let s = base_session();
    let g = s.gyro.as_ref().unwrap();
    let rests = &g.rests;
    let o = GyroOptions::default();
    let (t, a, w) = (&s.times[..], &s.readings[..], &g.readings[..]);

    // Mismatched lengths.
    let e = run(&s, t, a, &w[..w.len() - 1], rests, &[], &o);
    assert!(matches!(e, Error::CountMismatch { .. }), "{e}");
    assert!(e.to_string().contains("number of gyro samples"), "{e}");

    // Times that go backwards.
    let mut tb = t.to_vec();
    tb.swap(100, 101);
    let e = run(&s, &tb, a, w, rests, &[], &o);
    assert!(
        matches!(
            e,
            Error::Parse {
                line: Some(102),
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("time goes backwards"), "{e}");

    // A NaN in the gyro readings.
    let mut wn = w.to_vec();
    wn[7][1] = f64::NAN;
    let e = run(&s, t, a, &wn, rests, &[], &o);
    assert!(matches!(e, Error::NonFinite { .. }), "{e}");
    assert!(e.to_string().contains("gyro reading of sample 8"), "{e}");

    // No static interval; too few poses.
    let e = run(&s, t, a, w, &[], &[], &o);
    assert!(
        matches!(
            e,
            Error::CountMismatch {
                expected: 1,
                found: 0,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("the gyro bias comes from the rests"),
        "{e}"
    );
    let e = run(&s, t, a, w, &rests[..1], &[], &o);
    assert!(
        matches!(
            e,
            Error::CountMismatch {
                expected: 2,
                found: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("too few poses"), "{e}");
    let e = run(&s, t, a, w, rests, &[], &o.clone().motions(false));
    assert!(e.to_string().contains("needs annotated rotations"), "{e}");

    // An interval outside the recording, intervals out of order.
    let outside = [rests[0], StaticInterval::new(1e4, 1e4 + 5.0)];
    let e = run(&s, t, a, w, &outside, &[], &o);
    assert!(matches!(e, Error::BadPosition { position: 2, .. }), "{e}");
    assert!(e.to_string().contains("it needs at least two"), "{e}");
    let swapped = [rests[1], rests[0]];
    let e = run(&s, t, a, w, &swapped, &[], &o);
    assert!(
        e.to_string().contains("in time order, without overlaps"),
        "{e}"
    );
    let backwards = [rests[0], StaticInterval::new(50.0, 49.0)];
    let e = run(&s, t, a, w, &backwards, &[], &o);
    assert!(e.to_string().contains("start < end"), "{e}");

    // A rotation that overlaps a rest; a zero angle.
    let r = KnownRotation::angle_deg(rests[1].start_s, rests[1].end_s, -360.0).label("x_rot");
    let e = run(&s, t, a, w, rests, std::slice::from_ref(&r), &o);
    assert!(matches!(e, Error::BadPosition { position: 1, .. }), "{e}");
    assert!(
        e.to_string().contains("rotation 1 (`x_rot`)")
            && e.to_string().contains("overlaps static interval 2"),
        "{e}"
    );
    let mid = 0.5 * (rests[0].end_s + rests[1].start_s);
    let zero = KnownRotation::angle_deg(mid - 0.3, mid + 0.3, 0.0);
    let e = run(&s, t, a, w, rests, &[zero], &o);
    assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
    assert!(e.to_string().contains("nonzero"), "{e}");

    // A rest where the accelerometer does not read 1 g' (a wrong g' or calibration).
    let wrong = calibrate_gyro(
        &recording(&s),
        &AccelReference::new(exact_accel(&s).model, 2.0 * s.g_assumed),
        rests,
        &[],
        &o,
    )
    .unwrap_err();
    assert!(matches!(wrong, Error::BadPosition { .. }), "{wrong}");
    assert!(wrong.to_string().contains("not a rest"), "{wrong}");
    let e = calibrate_gyro(
        &recording(&s),
        &AccelReference::new(exact_accel(&s).model, -1.0),
        rests,
        &[],
        &o,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("g' must be a positive number"),
        "{e}"
    );

    // Every rest drifting.
    let e = run(&s, t, a, w, rests, &[], &o.clone().drift_limit(1e-12));
    assert!(matches!(e, Error::Empty { .. }), "{e}");
    assert!(e.to_string().contains("drifts beyond"), "{e}");

    // The g-sensitivity asked for, with two poses.
    let e = run(
        &s,
        t,
        a,
        w,
        &rests[..2],
        &[],
        &o.clone().g_sensitivity(GSensitivity::Estimate),
    );
    assert!(matches!(e, Error::NotIdentifiable { .. }), "{e}");
    assert!(e.to_string().contains("gyro_g_sensitivity"), "{e}");
}

#[test]
fn rotations_too_small_to_identify_the_scales() {
    // Poses a few degrees apart and no turn about the vertical: the motions hardly rotate.
    let poses: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let a = 0.02 * i as f64;
            [a.sin(), 0.0, a.cos()]
        })
        .collect();
    let sim = Simulation::new(Plan::optimal18(), 4);
    let opts = SessionOptions::default()
        .poses(Some(poses))
        .gyro(Some(GyroSim::default().heading_bound(0.0)));
    let s = simulate_session(&sim, &opts).unwrap();
    let e = calibrate_gyro(
        &recording(&s),
        &exact_accel(&s),
        &s.gyro.as_ref().unwrap().rests,
        &[],
        &GyroOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::NotIdentifiable { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("rotations too small to identify the scales"),
        "{text}"
    );
    assert!(
        text.contains("gyro_scale_1") && text.contains("gyro_scale_3"),
        "{text}"
    );
}

#[test]
fn bad_options_are_rejected() {
    let cases: Vec<(GyroOptions, &str)> = vec![
        (GyroOptions::default().latitude_deg(Some(100.0)), "latitude"),
        (
            GyroOptions::new(GyroUnit::Raw { per_rad_s: 0.0 }),
            "positive number of raw units per rad/s",
        ),
        (
            GyroOptions::default().budget(GyroBudget::default().sample_noise(Some(-1.0))),
            "gyro budget sample_noise",
        ),
        (
            GyroOptions::default().budget(GyroBudget::default().earth_rate(Some(1.0))),
            "gyro budget earth_rate",
        ),
        (GyroOptions::default().max_iterations(0), "max_iterations"),
        (GyroOptions::default().tolerance(0.0), "tolerance"),
        (GyroOptions::default().drift_limit(f64::NAN), "drift_limit"),
    ];
    for (o, text) in cases {
        let e = o.validate().unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
        assert!(e.to_string().contains(text), "{e} (expected {text})");
    }
    assert!(GyroOptions::default().validate().is_ok());
    let e = "rpm".parse::<GyroUnit>().unwrap_err();
    assert!(e.to_string().contains("unknown gyro unit `rpm`"), "{e}");
    assert_eq!("deg/s".parse::<GyroUnit>().unwrap(), GyroUnit::DegPerSecond);
    assert_eq!("RAD/S".parse::<GyroUnit>().unwrap(), GyroUnit::RadPerSecond);
    // The simulator's gyro recipe.
    let sim = Simulation::new(Plan::six(), 1);
    for (g, text) in [
        (GyroSim::default().scale(0.0), "gyro scale"),
        (GyroSim::default().matrix_bound(0.5), "gyro matrix_bound"),
        (
            GyroSim::default().rotations(vec![SimRotation {
                pose: 9,
                angle_rad: 1.0,
                duration_s: 1.0,
            }]),
            "pose 9 does not exist",
        ),
        (
            GyroSim::default().rotations(vec![SimRotation {
                pose: 1,
                angle_rad: 1.0,
                duration_s: 10.0,
            }]),
            "must be at least 2 s longer",
        ),
    ] {
        let e = simulate_session(&sim, &SessionOptions::default().gyro(Some(g))).unwrap_err();
        assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
        assert!(e.to_string().contains(text), "{e} (expected {text})");
    }
}

/// The gyro draws from its own generator: a session's accelerometer readings are the same with
/// and without it, so adding a gyro changes no accelerometer test or golden file.
#[test]
fn the_gyro_leaves_the_accelerometer_readings_unchanged() {
    let sim = Simulation::rough_stand(Plan::optimal18(), 9).noise(Noise::Gaussian { sigma: 1e-4 });
    let plain = simulate_session(&sim, &SessionOptions::default()).unwrap();
    let with = simulate_session(
        &sim,
        &SessionOptions::default().gyro(Some(GyroSim::default().latitude_deg(Some(30.0)))),
    )
    .unwrap();
    assert_eq!(plain.readings, with.readings);
    assert_eq!(plain.times, with.times);
    assert!(plain.gyro.is_none());
    let g = with.gyro.unwrap();
    assert_eq!(g.readings.len(), with.times.len());
    // The truth is in Op*: its matrix reproduces the scale errors as row norms.
    let m = g.truth.model.matrix();
    for i in 0..3 {
        let norm = (m[i][0].powi(2) + m[i][1].powi(2) + m[i][2].powi(2)).sqrt();
        assert!((norm - 1.0 - g.truth.scale_error[i]).abs() < 1e-14);
    }
}

/// Data that contradict the budget (noise ten times the bound given) are flagged, and no
/// interval is reported: a guarantee on them would be wrong.
#[test]
fn data_that_contradict_the_budget_get_no_intervals() {
    let gyro = GyroSim::default().noise(Noise::Uniform { bound: 1e-2 });
    let s = small_session(21, gyro, 12, 100.0);
    let rests = &s.gyro.as_ref().unwrap().rests;
    let tight = GyroOptions::default().budget(
        GyroBudget::default()
            .sample_noise(Some(1e-3))
            .integration(Some(1e-6))
            .direction(Some(1e-6)),
    );
    let c = calibrate_gyro(&recording(&s), &exact_accel(&s), rests, &[], &tight).unwrap();
    assert!(!c.consistency.consistent);
    assert!(c.consistency.ratio > 1.0, "{}", c.consistency.ratio);
    assert!(c.intervals.is_none());
    assert!(!c.consistency.rows.is_empty());
    assert!(
        c.notes
            .iter()
            .any(|n| n.contains("contradict the gyro budget")),
        "{:?}",
        c.notes
    );
    // With the true bound the same data are consistent and the intervals hold.
    let honest = GyroOptions::default().budget(
        GyroBudget::default()
            .sample_noise(Some(1e-2))
            .direction(Some(1e-5)),
    );
    let c = calibrate_gyro(&recording(&s), &exact_accel(&s), rests, &[], &honest).unwrap();
    assert!(c.consistency.consistent, "{:?}", c.consistency);
    let (_, k, _) = gyro_errors(&c, &s);
    let iv = c.intervals.unwrap();
    for i in 0..3 {
        assert!(k[i].abs() <= iv.scale_error[i]);
    }
}

/// Issue 20: `simulate --plan optimal18 --continuous --gyro --noise 1e-4 --rate 5000` wrote NaN
/// gyro values in 86 % of the rows (from about 3000 Hz: the re-anchoring of the attitude after
/// each move took the arccosine of a cosine that rounding put above 1). Every reading of the
/// session is finite at 5 kHz, and the gyro readings at rest are the model's bias plus noise.
#[test]
fn a_session_at_5000_hz_has_finite_gyro_readings() {
    let sim = Simulation::new(Plan::optimal18(), 1).noise(Noise::Uniform { bound: 1e-4 });
    let opts = SessionOptions::default()
        .rate_hz(5000.0)
        .gyro(Some(GyroSim::default()));
    let s = simulate_session(&sim, &opts).unwrap();
    let g = s.gyro.as_ref().unwrap();
    assert_eq!(g.readings.len(), s.times.len());
    let bad = g
        .readings
        .iter()
        .filter(|r| r.iter().any(|v| !v.is_finite()))
        .count();
    assert_eq!(
        bad,
        0,
        "{bad} of {} gyro rows are not finite",
        g.readings.len()
    );
    assert!(s.readings.iter().flatten().all(|v| v.is_finite()));
}
