//! `Calibration.export`: the exports to the formats where calibrations are used, over
//! [`accalib_core::io::export`] (docs/method.md 9). Strings in (format and unit names, parsed
//! by the core), text out. The imports are in `crate::import`.

use crate::errors::CoreError;
use accalib_core::Calibration;
use accalib_core::io::export::{AccelUnit, ExportOptions, Format, GyroUnit, export};
use pyo3::prelude::*;

pub(crate) fn parse<T: std::str::FromStr<Err = accalib_core::Error>>(
    s: Option<&str>,
) -> PyResult<Option<T>> {
    s.map(str::parse::<T>)
        .transpose()
        .map_err(|e| CoreError(e).into())
}

/// The text of a calibration exported to `format` (the work of `Calibration.export`).
#[allow(clippy::too_many_arguments)]
pub fn export_text(
    py: Python<'_>,
    cal: &Calibration,
    format: &str,
    unit: Option<&str>,
    output_unit: Option<&str>,
    gravity: Option<f64>,
    name: Option<String>,
    gyro_unit: Option<&str>,
) -> PyResult<String> {
    let format: Format = format.parse().map_err(CoreError)?;
    let mut options = ExportOptions::default()
        .unit(parse::<AccelUnit>(unit)?)
        .output_unit(parse::<AccelUnit>(output_unit)?)
        .name(name)
        .gyro_unit(parse::<GyroUnit>(gyro_unit)?)
        .source("a calibration exported from Python".into());
    if let Some(g) = gravity {
        options = options.gravity_mps2(g);
    }
    let e = py
        .detach(|| export(cal, format, &options))
        .map_err(CoreError)?;
    Ok(e.text)
}
