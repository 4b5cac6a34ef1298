//! `Calibration.gyro`: the gyro triad's calibration (docs/method.md 10, 10.11) as a typed,
//! frozen object: the bias in the raw unit, the matrix (raw = matrix · ω + bias + G f, ω in rad/s
//! in the accelerometer's calibrated frame), the scale errors, the cross-axis terms, the
//! g-sensitivity, the method and the first-order guaranteed intervals; `apply` corrects gyro
//! readings. The numbers are the core's [`GyroCalibration`]; nothing is computed here.
//!
//! Entry points: [`PyGyroCalibration`], [`gyro_options`].

use crate::convert::{array_1d, array_3x3, rows3, to_value};
use crate::errors::{CoreError, input_error};
use accalib_core::gyro::{GyroCalibration, GyroOptions, GyroUnit, ImuOptions, RowRange};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

/// The gyro triad's calibration, in the accelerometer's calibrated frame.
///
/// ``raw = matrix @ w + bias + g_sensitivity @ f``, ``w`` in rad/s, ``f`` the corrected
/// specific force; ``apply`` inverts it.
#[pyclass(name = "GyroCalibration", module = "accalib", frozen)]
pub struct PyGyroCalibration {
    pub(crate) inner: GyroCalibration,
}

fn some(v: &[f64]) -> Vec<Option<f64>> {
    v.iter().map(|x| Some(*x)).collect()
}

#[pymethods]
impl PyGyroCalibration {
    /// Biases b_g, in the raw gyro unit, shape (3,).
    #[getter]
    fn bias<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &some(&self.inner.bias))
    }
    /// M_g (raw units per rad/s), shape (3, 3): raw = M_g ω + b_g (+ G f).
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array_3x3(py, &self.inner.model.matrix())
    }
    /// Scale errors (diagonal of X_g), shape (3,).
    #[getter]
    fn scale_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &some(&self.inner.scale_error))
    }
    /// Cross-axis terms (the off-diagonal entries of X_g: 12, 13, 21, 23, 31, 32), shape (6,).
    #[getter]
    fn cross_axis<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array_1d(py, &some(&self.inner.cross_axis))
    }
    /// The g-sensitivity G (raw unit per accelerometer unit), shape (3, 3), or None when the
    /// data did not identify it.
    #[getter]
    fn g_sensitivity<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.g_sensitivity.as_ref().map(|g| array_3x3(py, g))
    }
    /// The unit of the raw readings: ``"rad/s"``, ``"deg/s"`` or ``"raw"``.
    #[getter]
    fn unit(&self) -> &'static str {
        self.inner.unit.as_str()
    }
    /// Which method determined the matrix.
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method.as_str()
    }
    /// Whether the fit converged.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }
    /// Fit iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }
    /// First-order guaranteed half-widths (``bias``, ``scale_error``, ``cross_axis``, ...) as a
    /// dict, or None when the budget gives no guarantee.
    #[getter]
    fn intervals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner.intervals)
    }
    /// Residual statistics of the fit (dict).
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner.residuals)
    }
    /// What the calibration noticed (list of str).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes.clone()
    }
    /// The angular rate of raw gyro readings, rad/s in the accelerometer's calibrated frame.
    ///
    /// Parameters
    /// ----------
    /// raw : array_like, shape (M, 3)
    ///     Raw gyro readings in ``unit``.
    /// specific_force : array_like, shape (M, 3), optional
    ///     The corrected accelerometer readings of the same rows (``Calibration.apply``), for
    ///     the g-sensitivity; without them it is not removed.
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (M, 3)
    #[pyo3(signature = (raw, specific_force = None))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        raw: &Bound<'py, PyAny>,
        specific_force: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = rows3(raw, "raw")?;
        let f = specific_force
            .map(|f| rows3(f, "specific_force"))
            .transpose()?;
        correct_gyro(py, &self.inner, rows, f)
    }
    /// The core's serialised form (dict).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_value(py, &self.inner)
    }
    fn __repr__(&self) -> String {
        let s = &self.inner.scale_error;
        format!(
            "<GyroCalibration {} unit={} scale_error=[{}, {}, {}] converged={}>",
            self.inner.method.as_str(),
            self.inner.unit.as_str(),
            crate::results::compact_estimate(s[0]),
            crate::results::compact_estimate(s[1]),
            crate::results::compact_estimate(s[2]),
            if self.inner.converged {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// ω for raw gyro rows (and the corrected specific force of the same rows, if given).
pub(crate) fn correct_gyro<'py>(
    py: Python<'py>,
    cal: &GyroCalibration,
    rows: Vec<[f64; 3]>,
    f: Option<Vec<[f64; 3]>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if let Some(f) = &f
        && f.len() != rows.len()
    {
        return Err(input_error(format!(
            "specific_force has {} rows but raw has {}; give one corrected accelerometer reading per gyro reading",
            f.len(),
            rows.len()
        )));
    }
    let model = cal.model;
    let m = rows.len();
    let flat: Vec<f64> = py.detach(move || {
        rows.iter()
            .enumerate()
            .flat_map(|(k, r)| match &f {
                Some(f) => model.correct(*r, f[k]),
                None => model.correct_without_specific_force(*r),
            })
            .collect()
    });
    let arr = Array2::from_shape_vec((m, 3), flat).expect("M × 3 elements (invariant)");
    Ok(arr.into_pyarray(py))
}

/// The core's IMU options from `calibrate_recording`'s gyro arguments; `None` when neither a
/// gyro unit nor a raw scale is given (the accelerometer alone is calibrated).
pub(crate) fn gyro_options(
    gyro_unit: Option<&str>,
    gyro_raw_scale: Option<f64>,
    latitude: Option<f64>,
    rotation_angle: Option<f64>,
    rows: Option<&str>,
    inferred: bool,
) -> PyResult<Option<ImuOptions>> {
    let unit = match (gyro_unit, gyro_raw_scale) {
        (Some(_), Some(_)) => {
            return Err(input_error(
                "give gyro_unit (\"rad/s\" or \"deg/s\") or gyro_raw_scale (raw units per rad/s), not both",
            ));
        }
        // `"auto"`: the unit told by the section list's rotations (the core infers it).
        (Some(u), None) if u.trim().eq_ignore_ascii_case("auto") => None,
        (Some(u), None) => Some(u.parse::<GyroUnit>().map_err(CoreError)?),
        (None, Some(s)) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(input_error(format!(
                    "gyro_raw_scale must be a positive number of raw units per rad/s (the datasheet's sensitivity); got {s}"
                )));
            }
            Some(GyroUnit::Raw { per_rad_s: s })
        }
        // The gyro stage inferred by the core (a section list with rotations): its unit too.
        (None, None) if inferred => None,
        (None, None) => {
            let given = [
                ("latitude", latitude.is_some()),
                ("rotation_angle", rotation_angle.is_some()),
            ];
            if let Some((name, _)) = given.iter().find(|(_, g)| *g) {
                return Err(input_error(format!(
                    "{name} is for the gyro stage: give gyro_unit (\"rad/s\" or \"deg/s\") or gyro_raw_scale too"
                )));
            }
            return Ok(None);
        }
    };
    let gyro = GyroOptions::default().latitude_deg(latitude);
    let mut opts = ImuOptions::new(match unit {
        Some(u) => gyro.unit(u),
        None => gyro,
    })
    .unit_from_rotations(unit.is_none());
    if let Some(a) = rotation_angle {
        opts = opts.rotation_angle_deg(a);
    }
    if let Some(r) = rows {
        opts = opts.rows(Some(r.parse::<RowRange>().map_err(CoreError)?));
    }
    opts.validate().map_err(CoreError)?;
    Ok(Some(opts))
}
