//! The consistency check tied to the budget (set-membership): placeholder being written.

use crate::error::Result;
use crate::model::{Calibration, PriorBudget};
use crate::observe::Observations;
use crate::pipeline::CalibrateRequest;

/// Attach bounds and run the consistency check.
pub fn check_and_bound(
    _obs: &Observations,
    cal: Calibration,
    _budget: &PriorBudget,
    _request: &CalibrateRequest,
) -> Result<Calibration> {
    Ok(cal)
}
