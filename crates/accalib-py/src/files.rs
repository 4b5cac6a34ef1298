//! `accalib.read_samples` and `accalib.write_samples`: the observation file format shared with
//! the CLI ([`accalib_core::format`]): CSV with `position,a1,a2,a3[,n1,n2,n3]`, or JSON.

use crate::convert::{array_n3, position_labels, rows3};
use crate::errors::{CoreError, input_error};
use accalib_core::Sample;
use accalib_core::io::{
    OutputGuard, read_samples as core_read, write_atomic_with_guarded, write_samples_csv,
};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// The arrays `read_samples` returns.
type SampleArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
    Option<Bound<'py, PyArray2<f64>>>,
);

/// Read an observation file (the CLI's input format).
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     A ``.csv`` file with a header ``position,a1,a2,a3`` and optionally ``n1,n2,n3``, or a
///     ``.json`` array of ``{"position", "a1", "a2", "a3"[, "n1", "n2", "n3"]}`` objects.
///
/// Returns
/// -------
/// readings : numpy.ndarray, shape (M, 3), float64
///     One row per sample (or per averaged position), in the file's unit.
/// positions : numpy.ndarray, shape (M,), int64
///     The 1-based position of every row.
/// directions : numpy.ndarray, shape (M, 3), float64, or None
///     The measured directions when the file has them.
///
/// Raises
/// ------
/// InputError
///     When the file cannot be read or parsed (the message names the line and column).
#[pyfunction]
pub fn read_samples(py: Python<'_>, path: PathBuf) -> PyResult<SampleArrays<'_>> {
    let samples = py.detach(|| core_read(&path)).map_err(CoreError)?;
    let readings: Vec<[f64; 3]> = samples.iter().map(|s| s.reading).collect();
    let positions: Vec<i64> = samples.iter().map(|s| s.position as i64).collect();
    let directions: Option<Vec<[f64; 3]>> = samples.iter().map(|s| s.direction).collect();
    Ok((
        array_n3(py, &readings),
        positions.into_pyarray(py),
        directions.map(|d| array_n3(py, &d)),
    ))
}

/// Write an observation CSV file (the CLI's input format), whole or not at all.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
/// readings : array_like, shape (M, 3)
///     One row per sample or per position.
/// positions : array_like of int, shape (M,), optional
///     The 1-based position of every row; None numbers the rows 1 to M (one mean per
///     position).
/// directions : array_like, shape (M, 3), optional
///     Measured directions, written as ``n1,n2,n3``.
/// force : bool, optional
///     Replace the file even when it is read-only (default False: a read-only file is
///     refused with a ``FilePermissionError``).
#[pyfunction]
#[pyo3(signature = (path, readings, *, positions = None, directions = None, force = false))]
pub fn write_samples(
    py: Python<'_>,
    path: PathBuf,
    readings: &Bound<'_, PyAny>,
    positions: Option<&Bound<'_, PyAny>>,
    directions: Option<&Bound<'_, PyAny>>,
    force: bool,
) -> PyResult<()> {
    let readings = rows3(readings, "readings")?;
    let positions = match positions.filter(|p| !p.is_none()) {
        None => (1..=readings.len()).collect(),
        Some(p) => position_labels(p)?,
    };
    if positions.len() != readings.len() {
        return Err(input_error(format!(
            "positions has {} labels but readings has {} rows; give one position label per reading row",
            positions.len(),
            readings.len()
        )));
    }
    let directions = match directions.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => {
            let d = rows3(d, "directions")?;
            if d.len() != readings.len() {
                return Err(input_error(format!(
                    "directions has {} rows but readings has {}; give one direction per reading row",
                    d.len(),
                    readings.len()
                )));
            }
            Some(d)
        }
    };
    let samples: Vec<Sample> = readings
        .iter()
        .zip(&positions)
        .enumerate()
        .map(|(i, (r, &p))| Sample {
            position: p,
            reading: *r,
            direction: directions.as_ref().map(|d| d[i]),
        })
        .collect();
    let guard = OutputGuard::default().force(force);
    py.detach(|| write_atomic_with_guarded(&path, &guard, |w| write_samples_csv(&samples, w)))
        .map_err(CoreError)?;
    Ok(())
}
