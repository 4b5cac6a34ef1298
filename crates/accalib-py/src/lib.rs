//! The Python package `accalib`: a thin PyO3 adapter over `accalib-core`. Each call converts
//! its arguments (module `convert`), releases the GIL around one core call and converts the result
//! back; every core error is raised as the class the module `errors` maps it to. No numerics live here.
//!
//! The module is declared once, below; the Python-facing API is listed in
//! `python/accalib/_accalib.pyi`, which `mypy.stubtest` checks against this module.

mod args;
mod batch;
mod bound;
mod calibration;
mod convert;
mod design;
mod errors;
mod export;
mod files;
mod gyro;
mod import;
mod plan;
mod read;
mod recording;
mod results;
mod segmentation;
mod simulate;

/// Calibration of accelerometer triads with guaranteed accuracy (Rust extension module).
#[pyo3::pymodule]
mod _accalib {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::plan::PyPlan;

    #[pymodule_export]
    use crate::calibration::{PyBudget, PyCalibration, calibrate};

    #[pymodule_export]
    use crate::results::{
        PyBudgetEntry, PyBudgetUsed, PyGuaranteed, PyInconsistentPosition, PyIterationRecord,
        PyNoGuarantee, PyPlanBounds, PyTruth,
    };

    #[pymodule_export]
    use crate::simulate::{PyObservations, simulate, simulate_session};

    #[pymodule_export]
    use crate::recording::{calibrate_recording, segment};

    #[pymodule_export]
    use crate::args::PySegmentOptions;

    #[pymodule_export]
    use crate::segmentation::{PyDetection, PyMatching, PySegment, PySegmentation};

    #[pymodule_export]
    use crate::gyro::PyGyroCalibration;

    #[pymodule_export]
    use crate::bound::bound;

    #[pymodule_export]
    use crate::batch::{PyBatch, PyUnitResult, calibrate_many};

    #[pymodule_export]
    use crate::design::{PyDesign, design};

    #[pymodule_export]
    use crate::files::{read_samples, write_samples};

    #[pymodule_export]
    use crate::import::import_calibration;

    #[pymodule_export]
    use crate::read::{PyRecording, read_recording};

    /// The accalib version.
    #[allow(non_upper_case_globals)]
    #[pymodule_export]
    const __version__: &str = env!("CARGO_PKG_VERSION");

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        crate::errors::register(m)
    }
}
