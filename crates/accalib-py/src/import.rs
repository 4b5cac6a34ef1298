//! `accalib.import_calibration`: a peer's calibration file (imucal, OpenVINS, ROS imu_calib)
//! read into a `Calibration` by [`accalib_core::io::export::import_file`] (docs/method.md 9.4).

use crate::calibration::PyCalibration;
use crate::errors::CoreError;
use crate::export::parse;
use accalib_core::io::export::{AccelUnit, Format, ImportOptions, import_file};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Import a calibration from a peer's file: imucal's ``FerrarisCalibrationInfo`` JSON
/// (``"imucal"``), the OpenVINS/Kalibr IMU intrinsics YAML (``"openvins"``) or the YAML of the
/// ROS ``imu_calib`` package (``"ros-imu-calib"``).
///
/// The result carries the model (bias and the symmetric matrix I + Z, in the frame closest to
/// the sensitive axes: a rotation of the file's frame is dropped) and g'; it has no iteration
/// trace, residuals or guarantee (``guaranteed`` is None, ``iterations`` 0), and its ``plan``
/// names the source (``"imported from imucal"``). What the import could not carry over (the
/// rotation of the peer's frame, a missing bias, a gyro section) is in its ``import_notes``.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The peer's file.
/// format : str
///     ``"imucal"``, ``"openvins"`` or ``"ros-imu-calib"``.
/// unit : str, optional
///     The unit of the raw readings when the file does not name it: ``"m/s^2"``, ``"g"``,
///     ``"mg"`` or ``"counts"``.
/// gravity : float, optional
///     The local gravity in m/s² (g' of the imported calibration; default standard gravity).
///
/// Returns
/// -------
/// Calibration
///
/// Raises
/// ------
/// InputError
///     When the file cannot be read, is not of the format, or the format cannot be imported.
#[pyfunction]
#[pyo3(signature = (path, format, *, unit = None, gravity = None))]
pub fn import_calibration(
    py: Python<'_>,
    path: PathBuf,
    format: &str,
    unit: Option<&str>,
    gravity: Option<f64>,
) -> PyResult<PyCalibration> {
    let format: Format = format.parse().map_err(CoreError)?;
    let mut options = ImportOptions::default().unit(parse::<AccelUnit>(unit)?);
    if let Some(g) = gravity {
        options = options.gravity_mps2(g);
    }
    let imported = py
        .detach(|| import_file(&path, format, &options))
        .map_err(CoreError)?;
    Ok(PyCalibration::imported(
        imported.calibration,
        imported.notes,
    ))
}
