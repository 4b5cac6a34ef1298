//! The command line: the subcommands, their shared value parsers, and [`run`], which dispatches
//! to one module per subcommand and returns the exit status.
//!
//! Entry points: [`Cli`], [`run`].

use crate::error::Result;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Calibrate accelerometer triads with guaranteed accuracy (Matasov's method): the optimal
/// 18-position plan on a rough stand, the norm measurement, the iterated estimate and its
/// guaranteed error bounds.
///
/// Exit status: 0 success; 1 calibrated but a check failed (inconsistent positions, not
/// converged); 2 bad input or usage.
#[derive(Debug, Parser)]
#[command(name = "accalib", version, propagate_version = true)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands (their `--help` is the doc comment of their argument struct).
#[derive(Debug, Subcommand)]
#[allow(missing_docs)]
pub enum Command {
    Calibrate(Box<crate::calibrate::CalibrateArgs>),
    Batch(Box<crate::batch::BatchArgs>),
    Plan(crate::plan::PlanArgs),
    Bound(crate::bound::BoundArgs),
    Design(crate::design::DesignArgs),
    Simulate(crate::simulate::SimulateArgs),
    Segments(Box<crate::segments::SegmentsArgs>),
    Apply(crate::apply::ApplyArgs),
    Report(crate::report::ReportArgs),
    Export(crate::export::ExportArgs),
    Import(crate::import::ImportArgs),
}

/// The command line with every option that takes a number accepting a value that starts with
/// `-` (`--g -9.8`, `--noise -1`, `--g-error -1e-4`, `--raw-offset -5,0,3`): the value parser
/// then says what range is valid, instead of clap taking `-9.8` for an unknown flag. Options
/// that take a file or a name (value names with a `.`, `FILE`, `NAME` or `RECORDING`) accept
/// negative numbers only, so `-o --json` is still a usage error.
pub fn command() -> clap::Command {
    use clap::CommandFactory;
    fn negatives(c: clap::Command) -> clap::Command {
        c.mut_args(|a| {
            if !a.get_action().takes_values() || a.is_positional() {
                return a;
            }
            let names: Vec<String> = a
                .get_value_names()
                .unwrap_or_default()
                .iter()
                .map(|n| n.to_string())
                .collect();
            let path_like = names.iter().any(|n| {
                n.contains('.')
                    || n.contains("FILE")
                    || n.contains("NAME")
                    || n.contains("RECORDING")
            });
            if path_like {
                a.allow_negative_numbers(true)
            } else {
                a.allow_hyphen_values(true)
            }
        })
        .mut_subcommands(negatives)
    }
    negatives(Cli::command())
}

/// Parse the process's arguments ([`command`]); exits with clap's message and status 2 on a
/// usage error.
pub fn parse() -> Cli {
    use clap::FromArgMatches;
    let matches = command().get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// Run one subcommand.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Calibrate(a) => crate::calibrate::run(&a),
        Command::Batch(a) => crate::batch::run(&a),
        Command::Plan(a) => crate::plan::run(&a),
        Command::Bound(a) => crate::bound::run(&a),
        Command::Design(a) => crate::design::run(&a),
        Command::Simulate(a) => crate::simulate::run(&a),
        Command::Apply(a) => crate::apply::run(&a),
        Command::Report(a) => crate::report::run(&a),
        Command::Segments(a) => crate::segments::run(&a),
        Command::Export(a) => crate::export::run(&a),
        Command::Import(a) => crate::import::run(&a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
        command().debug_assert();
    }
}
