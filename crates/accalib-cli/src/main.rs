//! `accalib`: calibrate accelerometer triads with guaranteed accuracy from the command line.
//!
//! This file only parses the arguments and hands them to [`cli::run`]; every subcommand lives in
//! its own module and every number comes from `accalib-core`. Exit codes: 0 success, 1 calibrated
//! but a check failed, 2 bad input or usage (see [`error`]).

mod apply;
mod args;
mod batch;
mod bound;
mod calibrate;
mod cli;
mod design;
mod error;
mod export;
mod gyro;
mod import;
mod io;
mod plan;
mod recording;
mod render;
mod report;
mod segments;
mod sensors;
mod simulate;

use std::process::ExitCode;

fn main() -> ExitCode {
    io::remove_temporaries_on_signals();
    let args = cli::parse();
    match cli::run(args) {
        Ok(code) => code,
        Err(e) => error::report(&e),
    }
}
