//! Everything a person reads of an accalib calibration, shared by the command line and the
//! Python package: the report ([`calibration_report`]: the verdict, the parameters with their
//! guaranteed intervals, the budget, the residuals, the iteration trace, the gyro), rendered
//! as text (`accalib calibrate`, Python's `str(cal)`) or HTML (`Calibration._repr_html_`);
//! the picture ([`render_svg`], `accalib report`); and the number format every one of them
//! prints with ([`number`], from the core, which the exports use too: a bound rounds up, an
//! interval outward, an estimate to the nearest). Every number comes from [`accalib_core`].
//! docs/method.md 4.8–4.10 (what the report says), 8 ("Printed numbers"), 10.11 (the gyro).
//!
//! Entry points: [`calibration_report`], [`ReportContext`], [`Report`], [`check_failures`],
//! [`render_svg`], [`Table`], [`number`]; for a batch, [`fleet_svg`] and [`fleet_report`]
//! (docs/method.md 12.4).

mod calibration;
mod document;
mod fleet;
mod gyro;
mod svg;
mod table;

pub use accalib_core::io::number;
pub use calibration::{
    ParameterRow, ReportContext, calibration_report, check_failures, parameter_rows,
};
pub use document::{Block, Report};
pub use fleet::{FleetView, LISTED, fleet_report, fleet_svg};
pub use gyro::{GyroParameterRow, gyro_failures, gyro_parameter_rows, gyro_section};
pub use svg::{RenderError, render_svg};
pub use table::{Align, Table, escape};
