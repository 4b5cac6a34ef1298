//! Production batches (docs/method.md 12): thousands of units in one run, each calibrated as
//! `accalib calibrate` would, each signed off against a specification, the fleet at a glance.
//!
//! * [`manifest`]: the list of units (a CSV `unit,file,...` or a folder);
//! * [`request`]: one unit, what it shares with the others ([`BatchContext`]: one value per
//!   plan), and [`calibrate_unit`];
//! * [`spec`]: the specification and the verdict (`pass`, `fail`, `no-guarantee`, `error`)
//!   with its reasons;
//! * [`summary`]: the summary row of a unit, and the one accessor of a parameter's interval;
//! * [`fleet`]: robust z-scores across the fleet, suspect units;
//! * [`diagnose`]: a dead axis, positions recorded out of order;
//! * [`run`]: the batch into an output folder, in parallel, resumable, interruptible
//!   ([`run_batch`]); and units in memory ([`calibrate_all`]).

pub mod diagnose;
pub mod fleet;
pub mod manifest;
pub mod request;
pub mod run;
pub mod spec;
pub mod summary;

pub use fleet::{Fleet, MIN_FLEET, ParamStats, SUSPECT_Z, robust_stats};
pub use manifest::{Manifest, ManifestEntry, folder_manifest, parse_manifest, read_manifest};
pub use request::{
    BatchContext, HoldOut, UnitInput, UnitOutcome, UnitRequest, calibrate_unit, holdout_rms,
};
pub use run::{
    BatchControl, BatchOptions, BatchProgress, BatchReport, JOURNAL, SUMMARY_CSV, SUMMARY_JSONL,
    calibrate_all, fingerprint, fleet_of, run_batch, unit_file,
};
pub use spec::{Limit, Limits, Spec, Verdict, parse_spec, read_spec, sign_off};
pub use summary::{ParamSummary, UnitSummary, parameter_interval};
