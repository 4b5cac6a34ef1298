//! The error budget a guarantee assumes, where each of its entries comes from, and the
//! guaranteed half-widths or the reason there are none (docs/method.md 4.8, 4.10).
//!
//! A budget is asked for as a [`BudgetSpec`]: each entry given, or left to the calibration.
//! The calibration resolves it into a [`Budget`] whose every entry carries its
//! [`BudgetSource`]: *given*, *from the data* (and by which [`DataMethod`]), *assumed* (a
//! stated default the data cannot check, [`ASSUMED_PRIOR_BOUND`], [`ASSUMED_STAND_ERROR`],
//! [`ASSUMED_G_ERROR`]), *raised* (an assumed prior raised so that the estimate and its
//! interval lie inside it) or *not used*. Nothing is applied silently: the resolved budget is
//! part of every result, and [`verdict`] states it in one line.
//!
//! Entry points: [`BudgetSpec`], [`PriorBudget`], [`Budget`], [`Guaranteed`], [`Refusal`],
//! [`verdict`].

use crate::error::{Error, Result};
use crate::io::number::short_bound;
use crate::method::param::PARAM_COUNT;
use serde::{Deserialize, Deserializer, Serialize};

/// The prior a = bound on every |x_ij|, assumed when not given (the paper's value,
/// docs/method.md 0.6); raised when the estimate needs more.
pub const ASSUMED_PRIOR_BOUND: f64 = 2e-2;

/// The stand error ν̄ (rad per component, per position), assumed when not given for a plan
/// run on a stand (docs/method.md 0.6). The norm measurement sees it only at second order, so
/// the data cannot check it.
pub const ASSUMED_STAND_ERROR: f64 = 2e-2;

/// The g' error ε̄_g = |g' − g|/g', assumed when not given (docs/method.md 0.6): g' is taken to
/// be the local gravity to 1e-4. The data cannot check it (scale factors are relative to g').
pub const ASSUMED_G_ERROR: f64 = 1e-4;

/// Per-axis noise bounds: one value for every axis, or one per axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub struct PerAxis(pub [f64; 3]);

impl From<f64> for PerAxis {
    fn from(v: f64) -> PerAxis {
        PerAxis([v; 3])
    }
}

impl From<[f64; 3]> for PerAxis {
    fn from(v: [f64; 3]) -> PerAxis {
        PerAxis(v)
    }
}

impl<'de> Deserialize<'de> for PerAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<PerAxis, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            One(f64),
            Three([f64; 3]),
        }
        match Either::deserialize(d) {
            Ok(Either::One(v)) => Ok(PerAxis([v; 3])),
            Ok(Either::Three(v)) => Ok(PerAxis(v)),
            Err(_) => Err(serde::de::Error::custom(
                "expected a number (the same bound on every axis) or a list of three numbers (axes 1, 2, 3)",
            )),
        }
    }
}

impl PerAxis {
    /// The largest of the three.
    pub fn max(&self) -> f64 {
        self.0.iter().copied().fold(0.0, f64::max)
    }
}

/// A budget whose every entry is given (relative to g', angles in rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PriorBudget {
    /// Bound a on every entry of the block's error matrix X (|x_ij| ≤ a).
    pub prior_bound: f64,
    /// Bound b on |Δ0_i|/g'.
    pub bias_bound: f64,
    /// Bound ν̄ on each component of the unknown stand (orientation) error, per position.
    pub stand_error: f64,
    /// Bound δ̄ on each accelerometer's noise of a position mean, in g', per axis (a single
    /// number in a file means the same bound on every axis).
    pub noise: PerAxis,
    /// Bound ε̄_g on |g' − g|/g'.
    pub g_error: f64,
}

setters!(PriorBudget {
    prior_bound: f64,
    bias_bound: f64,
    stand_error: f64,
    g_error: f64
});

impl PriorBudget {
    /// This budget with the noise bound δ̄ set: one value for every axis, or `[δ̄1, δ̄2, δ̄3]`.
    #[must_use]
    pub fn noise(mut self, value: impl Into<PerAxis>) -> Self {
        self.noise = value.into();
        self
    }

    /// The paper's budget (docs/method.md 0.6): a = b = ν̄ = 2e-2, δ̄ = 1e-5, ε̄_g = 1e-4. It is
    /// used only where a caller asks for it; the calibration never fills an entry from it.
    pub fn paper() -> Self {
        PriorBudget {
            prior_bound: 2e-2,
            bias_bound: 2e-2,
            stand_error: 2e-2,
            noise: PerAxis([1e-5; 3]),
            g_error: 1e-4,
        }
    }

    /// Check every entry: finite, within its range, and positive noise bounds.
    pub fn validate(&self) -> Result<()> {
        BudgetSpec::from(*self).validate()
    }
}

impl Default for PriorBudget {
    /// [`PriorBudget::paper`].
    fn default() -> Self {
        PriorBudget::paper()
    }
}

/// The budget a calibration is asked to use: each entry given (`Some`) or left to the
/// calibration (`None`), which then takes it from the data or states what it assumes
/// (docs/method.md 4.8). `BudgetSpec::default()` gives no entry.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub struct BudgetSpec {
    /// Bound a on every |x_ij|; `None`: assumed [`ASSUMED_PRIOR_BOUND`], raised to contain the
    /// estimate when needed.
    #[serde(default)]
    pub prior_bound: Option<f64>,
    /// Bound b on |Δ0_i|/g'; `None`: from the estimate and its interval.
    #[serde(default)]
    pub bias_bound: Option<f64>,
    /// Bound ν̄ on each component of the stand error; `None`: assumed
    /// [`ASSUMED_STAND_ERROR`] on a stand, not used with directions from the data.
    #[serde(default)]
    pub stand_error: Option<f64>,
    /// Bound δ̄ per axis on the noise of a position mean (g'); `None`: from the data.
    #[serde(default)]
    pub noise: Option<PerAxis>,
    /// Bound ε̄_g on |g' − g|/g'; `None`: assumed [`ASSUMED_G_ERROR`].
    #[serde(default)]
    pub g_error: Option<f64>,
}

impl BudgetSpec {
    /// No entry given: everything from the data or stated as assumed.
    pub fn from_data() -> Self {
        BudgetSpec::default()
    }

    /// This spec with a given.
    #[must_use]
    pub fn prior_bound(mut self, value: f64) -> Self {
        self.prior_bound = Some(value);
        self
    }

    /// This spec with b given.
    #[must_use]
    pub fn bias_bound(mut self, value: f64) -> Self {
        self.bias_bound = Some(value);
        self
    }

    /// This spec with ν̄ given.
    #[must_use]
    pub fn stand_error(mut self, value: f64) -> Self {
        self.stand_error = Some(value);
        self
    }

    /// This spec with δ̄ given: one value for every axis, or `[δ̄1, δ̄2, δ̄3]`.
    #[must_use]
    pub fn noise(mut self, value: impl Into<PerAxis>) -> Self {
        self.noise = Some(value.into());
        self
    }

    /// This spec with ε̄_g given.
    #[must_use]
    pub fn g_error(mut self, value: f64) -> Self {
        self.g_error = Some(value);
        self
    }

    /// Check every given entry: finite, within its range, positive noise bounds.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("prior_bound", self.prior_bound, 0.2),
            ("bias_bound", self.bias_bound, 0.2),
            ("stand_error", self.stand_error, 0.5),
            ("g_error", self.g_error, 0.1),
        ];
        for (name, v, max) in fields {
            if let Some(v) = v
                && (!v.is_finite() || !(0.0..=max).contains(&v))
            {
                return Err(Error::InvalidOption {
                    option: name.into(),
                    reason: format!(
                        "the budget's {name} must be a number between 0 and {max}, got {v}"
                    ),
                });
            }
        }
        if let Some(PerAxis(n)) = self.noise {
            for (k, &v) in n.iter().enumerate() {
                if !v.is_finite() || !(0.0..=0.1).contains(&v) {
                    return Err(Error::InvalidOption {
                        option: "noise".into(),
                        reason: format!(
                            "the budget's noise bound of axis {} must be a number between 0 and 0.1 (in g'), got {v}",
                            k + 1
                        ),
                    });
                }
                if v <= 0.0 {
                    return Err(Error::InvalidOption {
                        option: "noise".into(),
                        reason: format!(
                            "the noise bound of axis {} must be positive: no real reading is noise-free; give the bound on each accelerometer's error of a position mean, in g' (for example 1e-5), or leave it out to take it from the data",
                            k + 1
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

impl From<PriorBudget> for BudgetSpec {
    fn from(b: PriorBudget) -> BudgetSpec {
        BudgetSpec {
            prior_bound: Some(b.prior_bound),
            bias_bound: Some(b.bias_bound),
            stand_error: Some(b.stand_error),
            noise: Some(b.noise),
            g_error: Some(b.g_error),
        }
    }
}

/// How an entry was taken from the data (docs/method.md 4.8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum DataMethod {
    /// κ times the standard error of each position mean, from the batch means of its own
    /// samples (which covers correlated noise up to the batch length), pooled per axis over
    /// the positions.
    BatchMeans {
        /// The multiple of the standard error.
        kappa: f64,
        /// The batch length that gave the largest standard error, in samples.
        batch_samples: f64,
        /// The same in seconds, when the sample times are known.
        batch_s: Option<f64>,
    },
    /// The reading's quantisation step (a mean is never taken to be better than it).
    Quantisation,
    /// The model error that leave-one-out predictions show: the largest of
    /// |prediction residual| / ‖n‖₁ over the positions (non-linearity, hysteresis).
    LeaveOneOut,
    /// The estimate and its half-width (a bound the estimate needs).
    Estimate,
}

impl DataMethod {
    /// In words, for reports.
    pub fn describe(&self) -> String {
        match self {
            DataMethod::BatchMeans {
                kappa,
                batch_samples,
                batch_s,
            } => match batch_s {
                Some(t) => format!(
                    "per-axis batch means of {} s, {kappa} standard errors",
                    short(*t)
                ),
                None => {
                    let m = batch_samples.round();
                    format!(
                        "per-axis batch means of {m} sample{}, {kappa} standard errors",
                        if m == 1.0 { "" } else { "s" }
                    )
                }
            },
            DataMethod::Quantisation => "the readings' quantisation step".into(),
            DataMethod::LeaveOneOut => "leave-one-out prediction residuals".into(),
            DataMethod::Estimate => "the estimate and its interval".into(),
        }
    }
}

/// Where a budget entry comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "kebab-case")]
pub enum BudgetSource {
    /// Given by the caller (a flag, an argument).
    Given,
    /// Measured from the data.
    FromData {
        /// How.
        #[serde(flatten)]
        method: DataMethod,
    },
    /// A stated default that the data cannot check.
    Assumed,
    /// The assumed value was below what the estimate needs; raised so that the estimate and
    /// its interval lie inside.
    Raised {
        /// The assumed value it was raised from.
        assumed: f64,
    },
    /// Not used by this calibration.
    NotUsed,
}

impl BudgetSource {
    /// In words, for reports: `given`, `from the data (…)`, `assumed`, `assumed …, raised`,
    /// `not used`.
    pub fn describe(&self) -> String {
        match self {
            BudgetSource::Given => "given".into(),
            BudgetSource::FromData { method } => format!("from the data ({})", method.describe()),
            BudgetSource::Assumed => "assumed".into(),
            BudgetSource::Raised { assumed } => format!(
                "assumed {}, raised to contain the estimate and its interval",
                short(*assumed)
            ),
            BudgetSource::NotUsed => "not used".into(),
        }
    }
}

/// One budget entry and its source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BudgetEntry {
    /// The value.
    pub value: f64,
    /// Where it comes from.
    #[serde(flatten)]
    pub source: BudgetSource,
}

impl BudgetEntry {
    /// A given value.
    pub fn given(value: f64) -> Self {
        BudgetEntry {
            value,
            source: BudgetSource::Given,
        }
    }

    /// An assumed value.
    pub fn assumed(value: f64) -> Self {
        BudgetEntry {
            value,
            source: BudgetSource::Assumed,
        }
    }
}

/// What the data said about the noise, part by part (normalised: units of g').
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NoiseDetails {
    /// κ × the standard error of the worst position mean, per axis (batch means), when the
    /// positions carry their samples' statistics.
    pub batch_means: Option<[f64; 3]>,
    /// The quantisation step per axis, when seen.
    pub quantisation: Option<[f64; 3]>,
    /// The model-error level from leave-one-out predictions, when the plan has enough
    /// redundant positions.
    pub leave_one_out: Option<f64>,
    /// The smallest uniform per-axis bound the data allow (the Chebyshev residual: with a
    /// smaller one no parameter vector explains every position), when computed.
    pub chebyshev_floor: Option<f64>,
    /// Positions whose leave-one-out residual was set aside as a glitch (more than five times
    /// the largest of the others), 1-based.
    pub set_aside: Vec<usize>,
}

/// The noise entry: per axis, with its source; per position when it differs between
/// positions (a bound from each position's own samples).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseEntry {
    /// Per axis, the largest bound over the positions (g').
    pub value: [f64; 3],
    /// Where it comes from (for data: the part that decided the largest value).
    #[serde(flatten)]
    pub source: BudgetSource,
    /// Per position (plan order), when the bounds differ between positions.
    #[serde(default)]
    pub per_position: Option<Vec<[f64; 3]>>,
    /// What the data said, when the noise was taken from the data or checked against it.
    #[serde(default)]
    pub details: Option<NoiseDetails>,
}

/// The budget a calibration used, each entry with its source (docs/method.md 4.8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Budget {
    /// Bound a on every |x_ij|.
    pub prior_bound: BudgetEntry,
    /// Bound b on |Δ0_i|/g'.
    pub bias_bound: BudgetEntry,
    /// Bound ν̄ on each component of each position's stand error (rad).
    pub stand_error: BudgetEntry,
    /// Bound δ̄ on each accelerometer's noise of a position mean (g').
    pub noise: NoiseEntry,
    /// Bound ε̄_g on |g' − g|/g'.
    pub g_error: BudgetEntry,
}

impl Budget {
    /// The one-line account of the budget: every entry with its value and source.
    pub fn describe(&self) -> String {
        let n = &self.noise;
        let noise = if n.value.iter().all(|v| *v == n.value[0]) {
            format!("{} g'", short_bound(n.value[0]))
        } else {
            format!(
                "{}, {}, {} g' (axes 1, 2, 3)",
                short_bound(n.value[0]),
                short_bound(n.value[1]),
                short_bound(n.value[2])
            )
        };
        let per_pos = if n.per_position.is_some() {
            " at the worst position"
        } else {
            ""
        };
        let entry = |name: &str, e: &BudgetEntry, unit: &str| match e.source {
            BudgetSource::NotUsed => format!("{name} not used"),
            _ => format!(
                "{name} {} {}{unit}",
                e.source.describe(),
                short_bound(e.value)
            ),
        };
        format!(
            "noise {} {noise}{per_pos}; {}; {}; {}; {}",
            n.source.describe(),
            entry("stand error", &self.stand_error, " rad"),
            entry("prior a", &self.prior_bound, ""),
            entry("bias prior b", &self.bias_bound, " g'"),
            entry("g' error", &self.g_error, ""),
        )
    }
}

/// The guaranteed intervals [lo, hi] of the true parameters (docs/method.md 4.9, 4.14): the
/// guaranteed set is a property of the data and the budget, not of the point estimate, so an
/// interval need not be centred on the reported value (it need not even contain it, when the
/// point estimate holds a barely determined direction at the prior's centre).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GuaranteedIntervals {
    /// Biases, in the reading unit.
    pub bias: [Option<[f64; 2]>; 3],
    /// Scale errors (physical scale).
    pub scale_error: [Option<[f64; 2]>; 3],
    /// Skew angles (rad).
    pub skew_rad: [Option<[f64; 2]>; 3],
}

impl GuaranteedIntervals {
    /// The interval of parameter `j` in the order of docs/method.md 2.2 (bias in the reading
    /// unit).
    pub fn get(&self, j: usize) -> Option<[f64; 2]> {
        match j {
            0..=2 => self.bias[j],
            3..=5 => self.scale_error[j - 3],
            _ => self.skew_rad.get(j - 6).copied().flatten(),
        }
    }
}

/// The half-lengths of a guaranteed interval beyond which it is reported as wide, with the
/// budget entry that makes it so and what data would narrow it (docs/method.md 4.16): the
/// accuracy a consumer-MEMS calibration must reach to be of use — bias 5e-3 g', scale error
/// 5e-3, skew angle 1e-2 rad.
pub const INFORMATIVE: [f64; 3] = [5e-3, 5e-3, 1e-2];

/// A guaranteed interval wider than [`INFORMATIVE`], and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WideInterval {
    /// The parameter.
    pub parameter: String,
    /// Its interval's half-length (bias in g', scale error, skew angle in rad).
    pub half_length: f64,
    /// The fraction of the bound that is the noise budget (the rest: the direction errors and
    /// the prior).
    pub noise_share: f64,
    /// The parameter's noise factor on these positions: its bound per unit per-axis noise
    /// (the optimal plan's are 1, 1 and 2.83).
    pub factor: f64,
    /// The explanation and what would narrow it, in words.
    pub message: String,
}

/// The guaranteed intervals of the true parameters, and their half-widths around the reported
/// parameters (the largest distance from the reported value to an end of its interval, so that
/// value ± half-width contains the interval).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guaranteed {
    /// Biases, in the reading unit: half-widths around the reported biases.
    pub bias: [Option<f64>; 3],
    /// Scale errors (against the physical scale; includes ε̄_g): half-widths.
    pub scale_error: [Option<f64>; 3],
    /// Skew angles (rad): half-widths.
    pub skew_rad: [Option<f64>; 3],
    /// The guaranteed intervals themselves (not centred on the reported values in general).
    #[serde(default)]
    pub intervals: GuaranteedIntervals,
    /// The intervals wider than [`INFORMATIVE`], each with the budget entry that makes it
    /// wide and what data would narrow it (docs/method.md 4.16).
    #[serde(default)]
    pub wide: Vec<WideInterval>,
    /// The estimator whose bound this is (the closed form or the minimax estimator,
    /// docs/method.md 4.14), whatever estimator gave the reported values.
    #[serde(default = "default_bounding")]
    pub bounding_estimator: crate::method::estimate::Estimator,
    /// How the half-widths were obtained.
    pub kind: GuaranteeKind,
    /// What exactly is guaranteed.
    pub statement: String,
    /// The half-width of each iteration's estimate, first to last (normalised: bias in g').
    pub per_iteration: Vec<[Option<f64>; PARAM_COUNT]>,
    /// An upper bound on the spectral radius of the direction-error matrix Ḡ
    /// (docs/method.md 4.9): how much the direction errors amplify the noise part, 1/(1 − ρ).
    #[serde(default)]
    pub contraction: f64,
}

fn default_bounding() -> crate::method::estimate::Estimator {
    crate::method::estimate::Estimator::Closed
}

/// How a guarantee's half-widths were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GuaranteeKind {
    /// From the budget alone (the iteration chain of earlier versions; no longer produced).
    APriori,
    /// From the residual equation at the estimate (docs/method.md 4.9): the data at the
    /// reported estimate and the budget.
    APosteriori,
}

impl GuaranteeKind {
    /// The spelling used in files and reports: `a-priori`, `a-posteriori`.
    pub fn as_str(self) -> &'static str {
        match self {
            GuaranteeKind::APriori => "a-priori",
            GuaranteeKind::APosteriori => "a-posteriori",
        }
    }
}

impl std::fmt::Display for GuaranteeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The statement attached to every guaranteed interval.
pub const GUARANTEE_STATEMENT: &str = "Guaranteed: if each accelerometer's error on each position mean is within the noise budget (in g'), every component of each position's unknown orientation error within stand_error (rad; on a stand), every entry of the block's error matrix within prior_bound (which bounds the rotation of the calibrated frame against the block by prior_bound*(1 + 2*prior_bound) per component and the cross terms the plan does not identify) and |g'-g|/g' within g_error, then every true parameter lies within its guaranteed interval (scale errors against the physical scale, so g_error is included). The intervals are those of the guaranteed (closed-form or minimax) estimator, evaluated at the reported estimate; they need not be centred on it, and the half-width is the largest distance from the reported value to an end of its interval (docs/method.md 4.9, 4.14). Every remainder is bounded; with directions from the data the bound is the least fixed point of its equation reached from below, which assumes the estimate lies in that fixed point's basin (the iteration's convergence puts it there).";

/// Why a calibration carries no guarantee.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum RefusalReason {
    /// An estimate lies beyond its given prior, even allowing for its interval.
    EstimateBeyondPrior {
        /// The parameter (`scale_error_3`, `bias_2`, ...).
        parameter: String,
        /// Its estimate (normalised: bias in g').
        estimate: f64,
        /// The bound the prior implies for it.
        prior: f64,
        /// The budget entry (`prior_bound` or `bias_bound`).
        entry: String,
        /// The smallest value of that entry the estimate allows.
        supported: f64,
    },
    /// The data contradict the given noise bound: no parameter vector explains every
    /// position within it.
    NoiseContradicted {
        /// The given bound (largest axis, g').
        given: f64,
        /// The smallest uniform bound the data allow.
        floor: f64,
    },
    /// A given noise bound is below the standard error of the position means that their own
    /// samples show: every position inside it at once is implausible.
    NoiseBelowScatter {
        /// The axis (1-based).
        axis: usize,
        /// The given bound (g').
        given: f64,
        /// The standard error of the worst position mean on that axis (g').
        standard_error: f64,
        /// The bound the data give (κ standard errors, g').
        supported: f64,
    },
    /// Positions are inconsistent with the budget (and were not dropped).
    InconsistentPositions {
        /// 1-based position numbers.
        positions: Vec<usize>,
    },
    /// The direction errors are too large for the plan's weights: the bound does not
    /// contract (the spectral radius of Ḡ is at least 1).
    NotContracting {
        /// The bound on the spectral radius.
        rho: f64,
        /// The largest stand error with which it would, when one exists.
        supported_stand_error: Option<f64>,
    },
    /// A half-width is beyond its prior: the interval says nothing the prior did not.
    Vacuous {
        /// The parameter.
        parameter: String,
        /// Its half-width (normalised).
        half_width: f64,
        /// The prior bound of that parameter.
        prior: f64,
    },
    /// The noise could not be taken from the data (no samples per position and too few
    /// redundant positions) and was not given.
    NoiseNotDerivable,
    /// The bound left the range where it is defined (a remaining error as large as the
    /// calibration itself).
    OutOfRange,
}

/// No guarantee: why, in words, with the budget the data would support.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refusal {
    /// Why.
    #[serde(flatten)]
    pub reason: RefusalReason,
    /// The explanation a person reads: which assumption fails, and what would hold.
    pub message: String,
}

/// A budget value as reports print it: four significant digits, in scientific notation outside
/// [1e-3, 1e5) (`4.883e-4`, `0.0271`, `2e-5`).
pub fn short(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s.parse::<f64>().ok() == Some(v) || v.abs() >= 1e-3 {
            s
        } else {
            format!("{v}")
        }
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// The one-line verdict of a calibration: what is guaranteed and under which budget, or why
/// nothing is.
pub fn verdict(
    budget: Option<&Budget>,
    guaranteed: Option<&Guaranteed>,
    refusal: Option<&Refusal>,
) -> String {
    match (budget, guaranteed, refusal) {
        (Some(b), Some(_), _) => format!("guaranteed under: {}", b.describe()),
        (_, _, Some(r)) => format!("no guarantee: {}", r.message),
        (None, _, None) => "no guarantee computed (no budget asked for)".into(),
        (Some(b), None, None) => format!("no guarantee under: {}", b.describe()),
    }
}
