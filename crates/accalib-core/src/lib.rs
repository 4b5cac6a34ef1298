//! # accalib-core
//!
//! Calibration of accelerometer triads with guaranteed accuracy, by the method of A.I.
//! Matasov's school of guaranteed estimation: the optimal 18-position plan, the norm
//! measurement that makes rough angular information enough, closed-form optimal estimates, an
//! iterated correction with the exact geometric-mean (or Lyapunov) step, and guaranteed error
//! bounds from linear programming (clarabel). The mathematics is in the project's method document, `docs/method.md`;
//! every module names the section it implements.
//!
//! ## Quickstart
//!
//! Simulate a block on a rough stand (unknown orientation errors of 2e-2 rad per position),
//! calibrate it with the 18-position plan and compare with the truth:
//!
//! ```
//! use accalib_core::{CalibrateRequest, Noise, Plan, PriorBudget, Simulation, calibrate, simulate};
//!
//! // Per-axis noise of each sample, in g.
//! let sim = Simulation::rough_stand(Plan::optimal18(), 42).noise(Noise::Uniform { bound: 1e-5 });
//! let data = simulate(&sim)?;
//! let request = CalibrateRequest::default().budget(Some(PriorBudget::default().noise(1.1e-5)));
//! let cal = calibrate(&data.observations, &request)?;
//! let bounds = cal.guaranteed.as_ref().expect("a budget was given");
//! for i in 0..3 {
//!     let skew = cal.parameters.skew_rad[i].expect("the 18-position plan identifies every skew angle");
//!     println!(
//!         "axis {}: bias error {:.1e} m/s² (guaranteed ±{:.1e}), scale error {:.1e}, skew error {:.1e} rad",
//!         i + 1,
//!         cal.parameters.bias[i] - data.truth.bias[i],
//!         bounds.bias[i].unwrap(),
//!         cal.parameters.scale_error[i] - data.truth.scale_error[i],
//!         skew - data.truth.skew_rad[i],
//!     );
//!     assert!((cal.parameters.bias[i] - data.truth.bias[i]).abs() <= bounds.bias[i].unwrap());
//!     assert!((skew - data.truth.skew_rad[i]).abs() < 1e-4);
//! }
//! // At run time a navigation stack needs only the model: f = (I + Z)⁻¹ (a − Δ0).
//! let f = cal.model.correct(data.observations.positions()[0].reading);
//! assert!(((f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() / cal.g - 1.0).abs() < 1e-4);
//! # Ok::<(), accalib_core::Error>(())
//! ```
//!
//! ## Conventions
//!
//! * Parameter order q = (Δ̃1, Δ̃2, Δ̃3, x11, x22, x33, Δ12, Δ13, Δ23) and H(n) as in
//!   docs/method.md 2.2, fixed in [`method::param`].
//! * Skew angle φ_ij = θ_ij − π/2: positive when axes i and j are splayed beyond 90°
//!   (docs/method.md 1.2).
//! * Readings in any unit; g' (local gravity in that unit) is given with the data
//!   ([`STANDARD_GRAVITY_MPS2`] for m/s²). Biases come back in the reading unit, scale errors
//!   relative to g', skew angles in rad.
//! * Position numbers start at 1, in plan order (docs/method.md 3.1 for the 18-position plan).
//! * The calibrated frame is Op*, the block frame closest to the sensitive axes
//!   (docs/method.md 2.4).
//!
//! ## Stages
//!
//! The folders follow the stages of a calibration:
//!
//! * [`method`]: the parameter vector and regressor, the [`Plan`], the [`Observations`], the
//!   linear estimators and the iteration ([`iterate`]);
//! * [`guarantee`]: the plan bounds of the minimax LP ([`plan_bounds`]), the error budget
//!   ([`PriorBudget`]), the guarantee chain and the consistency check;
//! * [`pipeline`]: [`calibrate`], the whole calibration (iterate, bound, check) giving a
//!   [`Calibration`], whose [`TriadModel`] corrects readings at run time ([`TriadModel::correct`],
//!   from the `no_std` crate `accalib-model`, re-exported as [`model`]);
//! * [`io`]: the files the CLI and the Python package share (observations, plans, the
//!   calibration file), written whole or not at all;
//! * [`recording`]: a whole session recorded as one log: streaming readers, static intervals,
//!   matching to the plan or to the data's own directions, raw units, and
//!   [`recording::calibrate_recording`];
//! * [`simulate`](mod@simulate): synthetic data from an explicit seed ([`simulate()`]);
//! * [`design`]: plans designed for the orientations a stand can reach ([`design_plan`],
//!   docs/method.md 11);
//! * [`gyro`]: the gyro triad of the same session, in the accelerometer's calibrated frame
//!   ([`gyro::calibrate_gyro`], docs/method.md 10);
//! * [`batch`]: production batches, many units in one run, each signed off against a spec,
//!   the fleet's statistics, resumable ([`batch::run_batch`], docs/method.md 12).

/// Chainable setters named after the fields, for the `#[non_exhaustive]` option structs:
/// `Simulation::rough_stand(plan, 7).noise(Noise::Gaussian { sigma: 1e-5 }).samples(50)`.
macro_rules! setters {
    ($t:ident { $($f:ident : $ty:ty),* $(,)? }) => {
        impl $t {
            $(
                #[doc = concat!("This value with `", stringify!($f), "` set.")]
                #[must_use]
                pub fn $f(mut self, value: $ty) -> Self {
                    self.$f = value;
                    self
                }
            )*
        }
    };
}

pub mod batch;
pub mod design;
pub mod error;
pub mod guarantee;
pub mod gyro;
pub mod io;
pub mod method;
mod numerics;
pub mod pipeline;
pub mod recording;
pub mod simulate;

pub use accalib_model::{self as model, ModelError, TriadModel};
pub use design::{Design, DesignOptions, Objective, Reachable, design_plan};
pub use error::{Error, ErrorKind, Result};
pub use guarantee::budget::{
    Budget, BudgetEntry, BudgetSource, BudgetSpec, DataMethod, GuaranteeKind, Guaranteed,
    NoiseEntry, PerAxis, PriorBudget, Refusal, RefusalReason,
};
pub use guarantee::consistency::InconsistentPosition;
pub use guarantee::plan_bounds::{NoiseBound, PlanBounds, PlanBudget, plan_bounds};
pub use method::estimate::{Estimator, LinearEstimator};
pub use method::iterate::{IterationOptions, MatrixUpdate, iterate};
pub use method::observe::{Observations, PositionData, STANDARD_GRAVITY_MPS2, Sample};
pub use method::param::{PARAM_COUNT, Param};
pub use method::plan::{Plan, PlanChoice, PlanKind};
pub use method::result::{Fit, IterationRecord, Parameters, PositionResidual, Stop, units};
pub use method::vector::{Carrier, MixedEstimator, MountingRotation};
pub use pipeline::{CalibrateRequest, Calibration, calibrate};
pub use simulate::batch::{Block, Noise, SimulatedData, Simulation, Truth, simulate};
