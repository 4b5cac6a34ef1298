//! The gyro model chosen by its error on motions it did not see (docs/method.md 10.12): a
//! factory-calibrated gyro with a wandering bias (hand-held MEMS) is left at its nominal scale
//! and axes when fitting them would only fit the integration error, and never predicts the
//! motions of the rest of the session worse than the nominal gyro; an uncalibrated gyro gets
//! its whole matrix. Run with `-- --nocapture` for the figures.

use accalib_core::gyro::GyroModel;
use accalib_core::gyro::select::GyroModelKind;
use accalib_core::gyro::{
    AccelReference, GyroOptions, GyroRecording, StaticInterval, calibrate_gyro, evaluate_motions,
};
use accalib_core::simulate::{GyroSim, Rng, SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{Noise, Plan, Simulation, TriadModel};

fn session(seed: u64, gyro: GyroSim, poses: usize, block_bound: f64) -> SimulatedSession {
    let mut rng = Rng::new(seed ^ 0x5E1E);
    let dirs: Vec<[f64; 3]> = (0..poses)
        .map(|_| {
            let v = nalgebra::Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            [v.x, v.y, v.z]
        })
        .collect();
    let sim = Simulation::new(Plan::optimal18(), seed)
        .block_bound(block_bound)
        .noise(Noise::Gaussian { sigma: 1e-3 });
    let opts = SessionOptions::default()
        .dwell_s(3.0)
        .dwell_jitter_s(1.0)
        .move_s(2.0)
        .initial_rest_s(2.0)
        .settle_amplitude(0.005)
        .poses(Some(dirs))
        .gyro(Some(gyro));
    simulate_session(&sim, &opts).unwrap()
}

fn exact_accel(s: &SimulatedSession) -> AccelReference {
    AccelReference::new(
        TriadModel::new(s.truth.bias, s.truth.matrix).unwrap(),
        s.g_assumed,
    )
}

/// Calibrate on the rests of the first half of the session; carry the verticals across the
/// motions of the second half with the calibration and with the nominal gyro (the same bias,
/// nominal scale and axes): (chosen model, held-out RMS, nominal held-out RMS, in-sample RMS).
fn split_run(s: &SimulatedSession, options: &GyroOptions) -> (GyroModelKind, f64, f64, f64) {
    let g = s.gyro.as_ref().unwrap();
    let rec = GyroRecording {
        times: &s.times,
        accel: &s.readings,
        gyro: &g.readings,
    };
    let accel = exact_accel(s);
    let half = g.rests.len() / 2;
    let first: Vec<StaticInterval> = g.rests[..half].to_vec();
    let second: Vec<StaticInterval> = g.rests[half..].to_vec();
    let cal = calibrate_gyro(&rec, &accel, &first, &[], options).unwrap();
    let nominal = GyroModel::new(
        cal.bias,
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        None,
    )
    .unwrap();
    let rms = |m: &GyroModel<f64>| {
        let c = evaluate_motions(&rec, &accel, m, &second, None).unwrap();
        (c.iter().map(|c| c.residual_deg.powi(2)).sum::<f64>() / c.len() as f64).sqrt()
    };
    let chosen = cal.model_choice.as_ref().unwrap().chosen;
    (
        chosen,
        rms(&cal.model),
        rms(&nominal),
        cal.residuals.motion_rms_deg.unwrap(),
    )
}

/// A factory-calibrated IMU (the gyro's misalignments and scale errors and the accelerometer's
/// within 2e-4, so that the gyro in the accelerometer's frame is nominal too) whose gyro bias
/// wanders:
/// the chosen model never carries the held-out motions worse than the nominal gyro.
#[test]
fn a_factory_calibrated_gyro_is_not_fitted_to_its_integration_error() {
    let mut worse = Vec::new();
    let mut full_worse = 0;
    let mut counts = std::collections::BTreeMap::new();
    for seed in 0..12u64 {
        let gyro = GyroSim::default()
            .matrix_bound(1e-4)
            .bias_bound(1e-2)
            .bias_walk(3e-4)
            .noise(Noise::Gaussian { sigma: 3e-3 });
        let s = session(100 + seed, gyro, 40, 2e-4);
        let (chosen, held, nominal, inside) = split_run(&s, &GyroOptions::default());
        let full = GyroOptions::default().model(Some(GyroModelKind::MatrixAndGSensitivity));
        let (_, held_full, _, inside_full) = split_run(&s, &full);
        full_worse += usize::from(held_full > nominal);
        *counts.entry(chosen.as_str()).or_insert(0) += 1;
        eprintln!(
            "seed {seed}: chosen {chosen}, held-out {held:.3}° (nominal {nominal:.3}°, the full model fitted anyway {held_full:.3}° with {inside_full:.3}° in-sample), in-sample {inside:.3}°"
        );
        if held > nominal * (1.0 + 1e-9) {
            worse.push((seed, chosen, held, nominal));
        }
    }
    eprintln!(
        "models chosen: {counts:?}; the full model fitted anyway is worse than the nominal gyro on {full_worse} of 12"
    );
    assert!(worse.is_empty(), "{worse:?}");
    // What the choice avoids: fitted to the integration error, the full model carries the
    // unseen motions worse than the nominal gyro on most sessions.
    assert!(full_worse >= 6, "{full_worse}");
}

/// An uncalibrated gyro (errors of 2e-2): the full matrix is fitted and predicts the held-out
/// motions far better than the nominal gyro.
#[test]
fn an_uncalibrated_gyro_gets_its_whole_matrix() {
    for seed in 0..4u64 {
        let gyro = GyroSim::default()
            .matrix_bound(2e-2)
            .bias_bound(1e-2)
            .noise(Noise::Gaussian { sigma: 1e-3 });
        let s = session(200 + seed, gyro, 30, 2e-2);
        let (chosen, held, nominal, _) = split_run(&s, &GyroOptions::default());
        eprintln!("seed {seed}: chosen {chosen}, held-out {held:.3}° (nominal {nominal:.3}°)");
        assert!(
            matches!(
                chosen,
                GyroModelKind::Matrix | GyroModelKind::MatrixAndGSensitivity
            ),
            "seed {seed}: {chosen}"
        );
        assert!(held < 0.5 * nominal, "seed {seed}: {held} vs {nominal}");
    }
}
