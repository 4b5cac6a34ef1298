//! Numerical building blocks private to the crate: small dense linear algebra (nalgebra for
//! 3 × 3 geometry, faer for regressors of any plan), the linear programs (clarabel) and the
//! spreading of independent pieces of work over the cores (rayon). No faer or clarabel type
//! leaves this module.

pub(crate) mod linalg;
pub(crate) mod lp;
pub(crate) mod parallel;
