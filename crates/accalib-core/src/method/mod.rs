//! The method itself (docs/method.md 1–5): the parameter vector and regressor, the plans, the
//! observations and their norm measurement, the linear estimators (closed form, least squares,
//! minimax), the vector measurement beside the norm (docs/method.md 4.11) and the iterated
//! correction.

pub mod diagnose;
pub mod estimate;
pub mod iterate;
pub(crate) mod minimax;
pub mod mismatch;
pub mod observe;
pub mod param;
pub mod plan;
pub mod result;
pub mod vector;
pub mod weighted;
