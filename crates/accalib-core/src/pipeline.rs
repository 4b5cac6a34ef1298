//! The whole calibration, the one entry point the adapters call: check that the readings
//! follow the plan (docs/method.md 3.6), iterate (docs/method.md 5.2), and with a budget
//! resolve it (each entry given, from the data or stated as assumed, docs/method.md 4.8),
//! attach the guaranteed intervals of the residual equation (docs/method.md 4.9) or the reason
//! there are none (docs/method.md 4.10), and run the consistency check, optionally
//! re-calibrating without inconsistent positions.
//!
//! Entry points: [`CalibrateRequest`], [`calibrate`], [`Calibration`].

use crate::error::Result;
use crate::guarantee::budget::{Budget, BudgetSpec, Guaranteed, Refusal};
use crate::guarantee::consistency::{InconsistentPosition, bound_and_check};
use crate::method::estimate::Estimator;
use crate::method::iterate::IterationOptions;
use crate::method::observe::Observations;
use crate::method::param::PARAM_COUNT;
use crate::method::plan::Plan;
use crate::method::result::{Fit, IterationRecord, Parameters, PositionResidual, Stop, TriadModel};
use crate::method::vector::{Carrier, MountingRotation};
use crate::method::weighted::PointEstimate;
use serde::{Deserialize, Serialize};

/// Everything a calibration needs besides the data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub struct CalibrateRequest {
    /// The estimator and iteration options.
    pub options: IterationOptions,
    /// The error budget; with it the result carries the resolved budget (every entry with its
    /// source), guaranteed intervals or the reason there are none, residual bounds and the
    /// consistency check. Entries left out are taken from the data or stated as assumed.
    pub budget: Option<BudgetSpec>,
    /// Re-calibrate without the positions the consistency check rejects, when the remaining
    /// positions still identify every parameter.
    pub drop_inconsistent: bool,
}

setters!(CalibrateRequest {
    options: IterationOptions,
    drop_inconsistent: bool
});

impl CalibrateRequest {
    /// This request with the budget set: `Some(PriorBudget)` (every entry given),
    /// `Some(BudgetSpec)` (some entries given, the others from the data), or `None` (no
    /// guarantee asked for).
    #[must_use]
    pub fn budget<B: Into<BudgetSpec>>(mut self, value: Option<B>) -> Self {
        self.budget = value.map(Into::into);
        self
    }
}

/// The result of a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The run-time model.
    pub model: TriadModel<f64>,
    /// The final parameters.
    pub parameters: Parameters,
    /// Which of the 9 parameters (docs/method.md 2.2 order) were estimated.
    pub identified: [bool; PARAM_COUNT],
    /// The estimator used.
    pub estimator: Estimator,
    /// Every iteration, first to last.
    pub iterations: Vec<IterationRecord>,
    /// Why the iteration stopped.
    pub stop: Stop,
    /// Per-position residuals.
    pub residuals: Vec<PositionResidual>,
    /// The plan's name.
    pub plan: String,
    /// g', the local gravity in the reading unit.
    pub g: f64,
    /// The budget used, every entry with its source, when a budget was asked for.
    #[serde(default)]
    pub budget: Option<Budget>,
    /// Guaranteed intervals, when the budget supports them.
    #[serde(default)]
    pub guaranteed: Option<Guaranteed>,
    /// Why there is no guarantee, when a budget was asked for and none is given.
    #[serde(default)]
    pub no_guarantee: Option<Refusal>,
    /// Positions the consistency check rejected (empty when consistent or not checked).
    #[serde(default)]
    pub inconsistent_positions: Vec<InconsistentPosition>,
    /// The gyro triad of the same session, calibrated in this accelerometer's frame
    /// (docs/method.md 10.11), when the recording had one.
    #[serde(default)]
    pub gyro: Option<crate::gyro::GyroCalibration>,
    /// The rotation of the block's frame Op* against the stand, when the vector measurement
    /// identified it (a precise stand, docs/method.md 4.12).
    #[serde(default)]
    pub mounting_rotation: Option<MountingRotation>,
    /// Which measurements (norm, vector or both) carried each parameter, in the order of
    /// docs/method.md 2.2; `None` where not identified.
    #[serde(default)]
    pub carried_by: [Option<Carrier>; PARAM_COUNT],
    /// What the weighted point estimate found (the model error the poses share, the directions
    /// held at the prior's centre; docs/method.md 4.14), for [`Estimator::Regularised`] and [`Estimator::Weighted`].
    #[serde(default)]
    pub point_estimate: Option<PointEstimate>,
}

impl Calibration {
    /// Whether the iteration converged (or ran the fixed number of iterations asked for).
    pub fn converged(&self) -> bool {
        self.stop != Stop::MaxIterations
    }

    /// The one-line verdict: what is guaranteed under which budget, or why nothing is
    /// ([`crate::guarantee::budget::verdict`]).
    pub fn verdict(&self) -> String {
        crate::guarantee::budget::verdict(
            self.budget.as_ref(),
            self.guaranteed.as_ref(),
            self.no_guarantee.as_ref(),
        )
    }

    /// The same calibration with `offset` added to every bias (the model's, the parameters',
    /// every iteration's and the guaranteed intervals'): biases in the input's units when the
    /// readings were brought into range by subtracting an offset (raw units).
    pub fn shift_bias(&mut self, offset: [f64; 3]) {
        let shifted = |b: [f64; 3]| std::array::from_fn(|i| b[i] + offset[i]);
        self.model = self.model.with_bias(shifted(self.model.bias()));
        self.parameters.bias = shifted(self.parameters.bias);
        for r in self.iterations.iter_mut() {
            r.model = r.model.with_bias(shifted(r.model.bias()));
            r.parameters.bias = shifted(r.parameters.bias);
        }
        if let Some(g) = self.guaranteed.as_mut() {
            for (i, iv) in g.intervals.bias.iter_mut().enumerate() {
                if let Some([lo, hi]) = iv {
                    *iv = Some([*lo + offset[i], *hi + offset[i]]);
                }
            }
        }
    }

    /// A calibration from the iteration's fit, without a budget.
    pub fn from_fit(fit: Fit) -> Calibration {
        Calibration {
            model: fit.model,
            parameters: fit.parameters,
            identified: fit.identified,
            estimator: fit.estimator,
            iterations: fit.iterations,
            stop: fit.stop,
            residuals: fit.residuals,
            plan: fit.plan,
            g: fit.g,
            budget: None,
            guaranteed: None,
            no_guarantee: None,
            inconsistent_positions: Vec::new(),
            gyro: None,
            carried_by: std::array::from_fn(|j| fit.identified[j].then_some(Carrier::Norm)),
            mounting_rotation: None,
            point_estimate: None,
        }
    }
}

impl CalibrateRequest {
    /// Check the iteration options and the budget.
    pub fn validate(&self) -> Result<()> {
        self.options.validate()?;
        if let Some(b) = &self.budget {
            b.validate()?;
        }
        Ok(())
    }
}

/// The point estimator a calibration uses (docs/method.md 4.14): the one asked for, except
/// that the closed form on a plan without one falls back to least squares. The guaranteed
/// intervals do not depend on it (they are the bounding estimator's, evaluated at the point
/// estimate, docs/method.md 4.9).
pub fn default_estimator(plan: &Plan, requested: Estimator, _with_budget: bool) -> Estimator {
    match requested {
        Estimator::Closed if !plan.has_closed_form() => Estimator::LeastSquares,
        other => other,
    }
}

/// Calibrate: check the readings against the plan, iterate, then (with a budget) resolve the
/// budget, bound and check.
pub fn calibrate(obs: &Observations, request: &CalibrateRequest) -> Result<Calibration> {
    request.validate()?;
    if !request.options.refine_directions {
        crate::method::diagnose::diagnose(obs)?;
    }
    let mut options = request.options.clone();
    options.estimator = default_estimator(obs.plan(), options.estimator, request.budget.is_some());
    match &request.budget {
        None => {
            let est = crate::method::estimate::LinearEstimator::build_v(
                obs.plan(),
                &obs.unit_vectors(),
                options.estimator,
            )?;
            let (fit, point) = crate::method::iterate::iterate_from(obs, &est, &options, None)?;
            let mut cal = Calibration::from_fit(fit);
            cal.point_estimate = point;
            Ok(cal)
        }
        Some(spec) => {
            let checked = bound_and_check(obs, spec, &options, request.drop_inconsistent)?;
            let mut cal = Calibration::from_fit(checked.fit);
            cal.budget = Some(checked.budget);
            cal.guaranteed = checked.guaranteed;
            cal.no_guarantee = checked.refusal;
            cal.inconsistent_positions = checked.inconsistent_positions;
            cal.mounting_rotation = checked.mounting_rotation;
            cal.carried_by = checked.carried_by;
            cal.point_estimate = checked.point_estimate;
            Ok(cal)
        }
    }
}
