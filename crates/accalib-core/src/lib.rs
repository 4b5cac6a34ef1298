//! # accalib-core
//!
//! Calibration of accelerometer triads with guaranteed accuracy: the optimal 18-position plan,
//! the norm measurement that makes rough angular information enough, closed-form optimal
//! estimates, the iterated procedure with its Lyapunov / geometric-mean step, and guaranteed
//! error bounds from linear programming. The mathematics is in the project's `MATH.md`; every
//! module names the section it implements.

pub mod bound;
pub mod check;
pub mod error;
pub mod estimate;
pub mod format;
pub mod guarantee;
pub mod iterate;
pub mod linalg;
pub mod lp;
pub mod model;
pub mod observe;
pub mod param;
pub mod pipeline;
pub mod plan;
pub mod simulate;

pub use bound::{Budget, NoiseBound, PlanBounds, plan_bounds};
pub use error::{Error, ErrorKind, Result};
pub use estimate::{Estimator, LinearEstimator};
pub use iterate::{CalibrationOptions, MatrixUpdate, calibrate};
pub use model::{
    Calibration, Corrector, Guaranteed, InconsistentPosition, IterationRecord, Parameters,
    PositionResidual, PriorBudget, Stop, TriadModel,
};
pub use observe::{Observations, PositionData, STANDARD_GRAVITY_MPS2, Sample};
pub use param::{PARAM_COUNT, Param};
pub use pipeline::{CalibrateRequest, run};
pub use plan::{Plan, PlanKind};
pub use simulate::{Block, Noise, SimulatedData, Simulation, Truth, simulate};
