//! Files: the observation input, plan files, the calibration file, the recording CSV accalib
//! writes, CSV column names, exports to and imports from other tools' formats ([`export`]) and
//! writes that land whole or not at all, and the one format of every printed number
//! ([`number`]: bounds round up, interval ends outward). Everything the CLI and the Python package read or
//! write goes through here, so both read and write the same formats.

pub mod atomic;
pub mod calibration_file;
pub mod columns;
pub mod export;
pub mod number;
pub mod plan_file;
pub mod recording_file;
pub mod samples;

pub use atomic::{
    AtomicFile, OutputGuard, check_not_input, commit_all, remove_pending, resolve_output,
    write_atomic, write_atomic_guarded, write_atomic_with, write_atomic_with_guarded,
};
pub use calibration_file::{CALIBRATION_FORMAT, CORRECTION_TEXT, CalibrationFile};
pub use plan_file::{infer_plan, parse_plan, read_plan, read_plan_choice};
pub use recording_file::{RECORDING_HEADER, write_recording_csv};
pub use samples::{
    POSITION_NAMES, SampleTable, parse_samples_csv, parse_samples_json, read_sample_table,
    read_samples, write_samples_csv,
};
