//! Continuous recordings of a whole calibration session: one streaming reader per format
//! (delimited text, raw binary, MATLAB MAT v5, NumPy NPY/NPZ, ROS 2 bags in MCAP, PX4 ULog, arrays
//! in memory) into one table type, static-interval detection, raw units, matching to a plan (or
//! the data's own directions, docs/method.md 3.5), several recordings and the hold-out error
//! (docs/method.md 8.2), and the whole chain to a calibration. Memory does not grow with the length
//! of the recording (MAT files excepted: their matrix is read whole, docs/method.md 8.1).

pub mod annotations;
pub mod binary;
pub mod chain;
pub(crate) mod common;
pub mod detect;
#[doc(hidden)]
pub mod fuzzing;
pub mod holdout;
#[cfg(feature = "mat")]
pub mod mat;
pub mod matching;
#[cfg(feature = "mcap")]
pub mod mcap;
pub(crate) mod memory;
#[cfg(feature = "npy")]
pub mod npy;
pub mod poses;
pub mod records;
pub mod rows;
pub mod sniff;
pub mod source;
pub mod table;
pub mod text;
#[cfg(feature = "ulog")]
pub mod ulog;
pub mod units;

pub use annotations::{Annotations, Interval, interval_statistics, read_sections, read_segments};
pub use chain::{
    GyroChoice, GyroProbe, Intervals, RecordingCalibration, SensorCalibration, calibrate_recording,
    calibrate_recording_with_progress, calibrate_recordings, calibrate_segmentation,
    calibrate_sensors, combine_segmentations, default_plan, gyro_choice, segmentations,
};
pub use detect::{
    FloorSource, Progress, RejectReason, Segment, SegmentOptions, SegmentStatus, Segmentation,
    detect, detect_with_progress,
};
pub use holdout::{HoldoutScore, StaticNorms, holdout_error};
pub use matching::{
    DEFAULT_RECORDING_PLAN, FactorWarning, MATCH_ANGLE, Matched, WEAK_FACTOR, match_segments,
    weak_parameters,
};
pub use poses::{TableCalibration, calibrate_table, pose_segmentation};
pub use rows::{RowBound, RowRange};
pub use source::{
    BinaryType, RecordingInfo, RecordingSource, SourceInfo, WholeRecording, for_each_record,
    for_each_sample, inspect, read_whole, source_for_path,
};
pub use table::{
    Column, FileFormat, Layout, NamedColumns, NamedTime, ReadOptions, SensorKind, TimeUnit, Triad,
    named_columns, parse_columns,
};
pub use text::{Delimiter, PassThrough, TextSource};
pub use units::RawUnits;
