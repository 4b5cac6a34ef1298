//! Shared helpers for the accalib benchmarks: the simulated production batch of the batch
//! benchmark (issue 21, docs/method.md 12): 18-position raw sessions with 200 samples per
//! pose, written as raw f32 frames with a manifest, and the unit requests `accalib batch --raw
//! --rate 80 --min-dwell 1.25` makes of them.

use accalib_core::batch::{UnitInput, UnitRequest};
use accalib_core::recording::{BinaryType, Intervals, RawUnits, RecordingSource, SegmentOptions};
use accalib_core::simulate::{SessionOptions, SimulatedSession, simulate_session};
use accalib_core::{BudgetSpec, CalibrateRequest, Noise, Plan, PlanChoice, Simulation};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The sample rate of the batch's sessions (Hz).
pub const RATE_HZ: f64 = 80.0;

/// The timeline: 18 poses of 200 samples (2.5 s at 80 Hz), moves of 1 s, settling 0.05 s.
pub fn session_options() -> SessionOptions {
    SessionOptions::default()
        .rate_hz(RATE_HZ)
        .dwell_s(2.5)
        .dwell_jitter_s(0.0)
        .move_s(1.0)
        .settle_s(0.05)
        .initial_rest_s(2.0)
}

/// The detector of the batch (`--min-dwell 1.25`: a 2.5 s dwell trimmed and settled).
pub fn detector() -> SegmentOptions {
    SegmentOptions::default().min_dwell_s(1.25)
}

/// Unit `k` of the batch: a rough stand (2e-2 rad), errors within 2e-3, noise 1e-5 g.
pub fn batch_unit(k: usize) -> SimulatedSession {
    let sim = Simulation::rough_stand(Plan::optimal18(), 1_000_000 + k as u64)
        .block_bound(2e-3)
        .bias_bound(2e-3)
        .noise(Noise::Uniform { bound: 1e-5 });
    simulate_session(&sim, &session_options()).expect("the batch's recipe is valid")
}

/// The name of unit `k`.
pub fn unit_name(k: usize) -> String {
    format!("unit-{k:05}")
}

/// The file of unit `k` in `dir`.
pub fn unit_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("{}.f32", unit_name(k)))
}

/// The raw f32 frames of unit `k`, as [`write_batch`] writes them.
pub fn unit_bytes(k: usize) -> Vec<u8> {
    let s = batch_unit(k);
    let mut bytes = Vec::with_capacity(s.readings.len() * 12);
    for r in &s.readings {
        for v in r {
            bytes.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    bytes
}

/// Whether `dir` holds the `n` units the current simulator writes: the manifest is complete
/// and unit 0 is byte for byte what [`unit_bytes`] gives (units written by an older simulator
/// are stale and must be written again).
pub fn batch_is_current(dir: &Path, n: usize) -> bool {
    std::fs::read_to_string(dir.join("units.csv")).is_ok_and(|m| m.lines().count() == n + 1)
        && std::fs::read(unit_path(dir, 0)).is_ok_and(|b| b == unit_bytes(0))
}

/// Write units 0..n as raw f32 frames and the manifest `units.csv`, in parallel.
pub fn write_batch(dir: &Path, n: usize) -> std::io::Result<()> {
    (0..n)
        .into_par_iter()
        .try_for_each(|k| std::fs::write(unit_path(dir, k), unit_bytes(k)))?;
    let mut m = String::from("unit,file\n");
    for k in 0..n {
        m.push_str(&format!("{},{}.f32\n", unit_name(k), unit_name(k)));
    }
    std::fs::write(dir.join("units.csv"), m)
}

/// The request of unit `k` as `accalib batch --raw --rate 80 --min-dwell 1.25` makes it (the
/// plan shared by every unit, the budget from the data).
pub fn unit_request(dir: &Path, k: usize, plan: &PlanChoice) -> UnitRequest {
    let path = unit_path(dir, k);
    UnitRequest {
        unit: unit_name(k),
        input: UnitInput::Recording {
            source: RecordingSource::Binary {
                path: path.clone(),
                dtype: BinaryType::F32,
                channels: 3,
                first_accel: 0,
                rate_hz: RATE_HZ,
            },
            intervals: Intervals::Detect(detector()),
            plan: plan.clone(),
            units: RawUnits::Physical,
            imu: None,
        },
        g: accalib_core::STANDARD_GRAVITY_MPS2,
        request: CalibrateRequest::default().budget(Some(BudgetSpec::from_data())),
        holdout: None,
        inputs: vec![path],
        settings: "bench".into(),
    }
}
