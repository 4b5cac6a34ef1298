//! The gyro stage (docs/method.md 10): the gyro triad of an IMU calibrated from the same
//! session as its accelerometer, in the accelerometer's calibrated frame, so both triads come
//! out in one frame.
//!
//! The model is raw = M_g ω + b_g + G f (docs/method.md 10.1), ω in rad/s in Op*
//! (docs/method.md 2.4), M_g = s (I + X_g) with s the nominal scale, f the corrected
//! accelerometer output. The methods, all from one recording in memory:
//!
//! 1. the bias from the static intervals, with a drift check and, with a latitude, the
//!    vertical Earth rate removed (docs/method.md 10.2);
//! 2. the motions between static poses: the calibrated gyro carries one pose's measured
//!    vertical into the next (imu_tk's way), fitted by Levenberg–Marquardt (docs/method.md
//!    10.3, 10.4);
//! 3. annotated rotations of known angle or rate (Ferraris, turntables; docs/method.md 10.5);
//! 4. the g-sensitivity when the static poses identify it (docs/method.md 10.6);
//! 5. first-order guaranteed half-widths from the LP machinery on the linearised rows, with
//!    the consistency check (docs/method.md 10.7).
//!
//! Entry points: [`calibrate_gyro`] (with [`GyroOptions`], [`GyroRecording`],
//! [`AccelReference`], [`StaticInterval`], [`KnownRotation`]) giving a [`GyroCalibration`];
//! [`evaluate_motions`] checks a calibration on other motions; [`convention`] converts to
//! imucal's and imu_tk's conventions; [`calibrate_imu`] runs both sensors on a recording
//! (docs/method.md 10.11).
//!
//! ## Example
//!
//! A simulated session on the six faces with a gyro: the accelerometer by the recording
//! chain, then the gyro from the same samples and the detector's static intervals.
//!
//! ```
//! use accalib_core::gyro::{AccelReference, GyroOptions, GyroRecording, StaticInterval, calibrate_gyro};
//! use accalib_core::recording::{RawUnits, RecordingSource, SegmentOptions, calibrate_recording};
//! use accalib_core::simulate::{GyroSim, SessionOptions, simulate_session};
//! use accalib_core::{CalibrateRequest, Noise, Plan, PlanChoice, Simulation};
//!
//! let sim = Simulation::new(Plan::optimal18(), 5).noise(Noise::Gaussian { sigma: 1e-4 });
//! let gyro = GyroSim::default().noise(Noise::Gaussian { sigma: 1e-3 }); // rad/s
//! let s = simulate_session(&sim, &SessionOptions::default().rate_hz(50.0).gyro(Some(gyro)))?;
//! let source = RecordingSource::Memory { readings: &s.readings, times: Some(&s.times), rate_hz: None };
//! let plan = PlanChoice::Plan(Plan::optimal18());
//! let rc = calibrate_recording(&source, &plan, RawUnits::Physical, s.g_assumed,
//!     &SegmentOptions::default(), &CalibrateRequest::default())?;
//! let g = s.gyro.as_ref().expect("a gyro was simulated");
//! let recording = GyroRecording { times: &s.times, accel: &s.readings, gyro: &g.readings };
//! let statics = StaticInterval::from_segments(rc.matched.segmentation.segments.iter());
//! let cal = calibrate_gyro(&recording, &AccelReference::from_calibration(&rc.calibration),
//!     &statics, &[], &GyroOptions::default())?;
//! for i in 0..3 {
//!     assert!((cal.scale_error[i] - g.truth.scale_error[i]).abs() < 5e-4);
//! }
//! // At run time: ω = M⁻¹ (raw − b − G f), in rad/s in the accelerometer's frame.
//! let f = rc.calibration.model.correct(s.readings[0]);
//! let w = cal.model.correct(g.readings[0], f);
//! assert!(w.iter().all(|v| v.abs() < 1e-2)); // at rest
//! # Ok::<(), accalib_core::Error>(())
//! ```

mod bounds;
pub mod budget;
mod calibrate;
pub mod convention;
pub mod input;
mod integrate;
mod lm;
mod motions;
pub mod options;
pub mod param;
pub mod pipeline;
pub mod result;
pub mod select;
mod statics;

pub use accalib_model::GyroModel;
pub use budget::{
    BudgetEntry, BudgetSource, DEFAULT_DIRECTION_ERROR, DEFAULT_ROTATION_ANGLE_ERROR,
    DEFAULT_ROTATION_AXIS_ERROR, EARTH_RATE_RAD_S, GYRO_GUARANTEE_STATEMENT, GyroBudget,
    GyroBudgetUsed,
};
pub use calibrate::{GYRO_INFORMATIVE, calibrate_gyro, evaluate_motions};
pub use input::{
    AccelReference, DEFAULT_ROTATION_ANGLE_DEG, GyroRecording, GyroUnit, KnownRotation,
    RotationKind, StaticInterval,
};
pub use options::{
    GSensitivity, GSensitivityStatus, GYRO_METHOD_RANGE, GYRO_RANK_TOLERANCE, GyroEstimator,
    GyroMethod, GyroOptions, MIN_ROTATION_SENSITIVITY, SPREAD_LIMIT,
};
pub use param::{GYRO_PARAM_COUNT, GyroParam};
pub use pipeline::{
    ImuCalibration, ImuOptions, ImuSamples, RowBound, RowRange, calibrate_imu,
    calibrate_imu_samples, gyro_from_recording, gyro_unit_from_rotations, known_rotations,
    read_imu_samples,
};
pub use result::{
    GyroCalibration, GyroConsistency, GyroIntervals, GyroResiduals, GyroStandardErrors,
    InconsistentRow, MotionCheck, MotionResult, RotationResult, RowKind, StaticResult,
};
pub use statics::G_SENSITIVITY_RANK_TOLERANCE;
