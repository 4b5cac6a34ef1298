//! The one entry point the adapters call: calibrate observations, attach the guaranteed
//! intervals of a budget (MATH.md 4.5, [`crate::guarantee`]) and run the consistency check
//! ([`crate::check`]), optionally re-calibrating without inconsistent positions.
//!
//! Entry points: [`CalibrateRequest`], [`run`].

use crate::error::Result;
use crate::iterate::{CalibrationOptions, calibrate};
use crate::model::{Calibration, PriorBudget};
use crate::observe::Observations;
use serde::{Deserialize, Serialize};

/// Everything a calibration run needs besides the data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CalibrateRequest {
    /// The estimator and iteration options.
    pub options: CalibrationOptions,
    /// The a-priori error budget; with it, the result carries guaranteed intervals, residual
    /// bounds and the consistency check.
    pub budget: Option<PriorBudget>,
    /// Re-calibrate without the positions the consistency check rejects, when the remaining
    /// positions still identify every parameter.
    pub drop_inconsistent: bool,
}

/// Calibrate, then (with a budget) bound and check.
pub fn run(obs: &Observations, request: &CalibrateRequest) -> Result<Calibration> {
    match &request.budget {
        None => calibrate(obs, &request.options),
        Some(budget) => crate::check::check_and_bound(obs, budget, request),
    }
}
