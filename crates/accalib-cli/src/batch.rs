//! `accalib batch`: a production line's batch (docs/method.md 12): every unit of a manifest
//! (or a folder) calibrated as `accalib calibrate` would with the flags given
//! ([`CalibrateFlags`], each unit's manifest columns on top), in parallel, signed off against
//! a spec, into an output folder that a rerun resumes; the fleet's picture and report. Every
//! number and decision is the core's ([`accalib_core::batch`]); this module turns flags and
//! manifest columns into the core's unit requests, shows the progress and prints the report.
//!
//! Exit status: 0 when every unit passed; 1 when a unit did not (fail, no-guarantee or
//! error); 2 on bad input (the manifest, the spec, the flags); 128 + the signal when
//! interrupted (the summary of the units done is written first).
//!
//! Entry points: [`BatchArgs`], [`run`].

use crate::calibrate::CalibrateFlags;
use crate::error::{CliError, Context, EXIT_CHECK_FAILED, Result};
use accalib_core::batch::{
    BatchContext, BatchControl, BatchOptions, BatchProgress, BatchReport, HoldOut, Manifest,
    ManifestEntry, SUSPECT_Z, UnitInput, UnitRequest, read_manifest, read_spec, run_batch,
};
use accalib_core::io::OutputGuard;
use accalib_core::{Plan, PlanChoice};
use accalib_report::{FleetView, fleet_report, fleet_svg};
use clap::{CommandFactory, FromArgMatches};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The picture of the fleet, in the output folder.
pub const FLEET_SVG: &str = "fleet.svg";

/// Calibrate a production batch: every unit of a manifest, each signed off against a spec.
///
/// MANIFEST is CSV with the header `unit,file`: one line per unit, its name (letters, digits,
/// `_`, `-`, `.`; it names OUT_DIR/UNIT.json) and its file (more files separated by `;`: a
/// recording and its companion gyro log, as --gyro-file). Further columns are flags of that
/// unit, named as calibrate's flags without the dashes (`plan`, `noise`, `stand-error`,
/// `sections`, `raw-scale`, ...; an empty cell keeps the batch's value), and `holdout`: a
/// second recording of the unit whose static poses give its hold-out error. Relative paths are
/// taken from the manifest's folder. MANIFEST may also be a folder: every file in it is one
/// unit, named by its file name.
///
/// Every unit is calibrated as `accalib calibrate` would with the flags given (observation
/// files, or recordings with --raw), in parallel over the cores, with a progress bar (units
/// done, rate, time left, failures so far). A unit that fails does not stop the others.
///
/// Written to OUT_DIR, each whole or not at all: UNIT.json (each unit's calibration file),
/// summary.csv and summary.jsonl (one row per unit: its verdict `pass`, `fail`,
/// `no-guarantee` or `error` and the reason, the units it stands out from (robust z-score
/// beyond --suspect-z: `suspect`), every parameter with its guaranteed interval and z-score,
/// the hold-out error), fleet.svg (each parameter's distribution across the fleet with the
/// spec's limits and the suspect units) and journal.jsonl (the units done: a rerun skips
/// those whose files and flags are unchanged, unless --force; units in error are tried
/// again). Ctrl-C stops starting units, lets those being calibrated finish, and writes the
/// summary of every unit done (press it again to stop at once).
///
/// The spec (--spec SPEC.json, `accalib.spec/1`) limits, per plan, each parameter's
/// guaranteed interval (`min`, `max`: the whole interval must lie within) and half-width
/// (`max_half_width`), and the hold-out error (`holdout_rms`: `max`); see docs/method.md 12.2.
///
/// Exit status 0 only when every unit passed; 1 when any did not; 2 on bad input; 128 + the
/// signal number when interrupted.
#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    /// The units: a manifest (CSV `unit,file[,flag columns]`) or a folder of unit files.
    #[arg(value_name = "MANIFEST.csv|FOLDER")]
    pub manifest: PathBuf,

    /// The output folder (created when missing).
    #[arg(short, long, value_name = "OUT_DIR")]
    pub output: PathBuf,

    /// The units' files are continuous recordings of the session (as `calibrate --raw
    /// RECORDING`); without it they are observation files (as `calibrate INPUT`).
    #[arg(long)]
    pub raw: bool,

    /// Sign every unit off against this specification (JSON, `accalib.spec/1`). Without it a
    /// unit passes when it is guaranteed and its checks pass.
    #[arg(long, value_name = "SPEC.json")]
    pub spec: Option<PathBuf>,

    /// Calibrating threads (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// A unit is suspect on a parameter when its robust z-score across the fleet is beyond
    /// this.
    #[arg(long, value_name = "Z", default_value_t = SUSPECT_Z, value_parser = crate::args::positive)]
    pub suspect_z: f64,

    /// Calibrate every unit again, even those a previous run finished, and replace read-only
    /// output files. An output that is one of the inputs is refused whatever this says.
    #[arg(long)]
    pub force: bool,

    #[command(flatten)]
    pub flags: CalibrateFlags,
}

/// The flags of one unit: calibrate's flags parsed again with the unit's columns.
#[derive(Debug, clap::Parser)]
#[command(name = "unit", no_binary_name = true)]
struct UnitFlags {
    #[command(flatten)]
    flags: CalibrateFlags,
}

/// Columns whose value is a path, taken from the manifest's folder.
const PATH_COLUMNS: [&str; 4] = ["sections", "segments", "gyro-file", "holdout"];

/// The parser of a unit's columns: calibrate's flags without their defaults (a column given
/// changes only its own flag).
fn unit_command() -> clap::Command {
    UnitFlags::command().mut_args(|a| {
        let a = a.default_value(None);
        if a.get_action().takes_values() && !a.is_positional() {
            a.allow_hyphen_values(true)
        } else {
            a
        }
    })
}

/// The flag columns the manifest may have: calibrate's flags (long names) and `holdout`.
fn known_columns(cmd: &clap::Command) -> Vec<String> {
    let mut v: Vec<String> = cmd
        .get_arguments()
        .filter_map(|a| a.get_long().map(String::from))
        .collect();
    v.push("holdout".into());
    v
}

/// The cause chain of a CLI error, as one line.
fn chain(e: &CliError) -> String {
    let mut s = e.to_string();
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        let m = c.to_string();
        if !s.ends_with(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        cause = c.source();
    }
    s
}

/// A manifest cell that names a file: relative to the manifest's folder.
fn from_base(base: &Path, value: &str) -> PathBuf {
    let p = Path::new(value);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// Everything the units share, made once.
struct Batch<'a> {
    args: &'a BatchArgs,
    manifest: &'a Manifest,
    command: clap::Command,
    base_plan: Option<BasePlan>,
    ctx: &'a BatchContext,
}

/// The plan of the batch's flags, parsed once for every unit without a `plan` column.
enum BasePlan {
    Observations(Option<Plan>),
    Recording(PlanChoice),
}

impl Batch<'_> {
    /// A unit's flags: the batch's, with its columns on top.
    fn unit_flags(&self, e: &ManifestEntry) -> Result<(CalibrateFlags, Option<PathBuf>)> {
        let mut holdout = None;
        let mut argv: Vec<String> = Vec::new();
        for (name, value) in &e.flags {
            if name == "holdout" {
                holdout = Some(from_base(&self.manifest.base, value));
                continue;
            }
            let value = if PATH_COLUMNS.contains(&name.as_str())
                || (name == "plan" && self.manifest.base.join(value).is_file())
            {
                from_base(&self.manifest.base, value).display().to_string()
            } else {
                value.clone()
            };
            let takes_value = self
                .command
                .get_arguments()
                .find(|a| a.get_long() == Some(name.as_str()))
                .is_some_and(|a| a.get_action().takes_values());
            if takes_value {
                argv.push(format!("--{name}={value}"));
            } else {
                match value.to_ascii_lowercase().as_str() {
                    "1" | "true" | "yes" | "y" => argv.push(format!("--{name}")),
                    "0" | "false" | "no" | "n" => {}
                    _ => {
                        return Err(CliError::Input(format!(
                            "column `{name}`: `{value}` is not yes or no (the flag --{name} takes no value)"
                        )));
                    }
                }
            }
        }
        let mut flags = self.args.flags.clone();
        if !argv.is_empty() {
            let m = self
                .command
                .clone()
                .try_get_matches_from(&argv)
                .map_err(|err| {
                    CliError::Input(format!(
                        "its manifest columns ({}) are not valid flags: {}",
                        argv.join(" "),
                        err.render()
                            .to_string()
                            .lines()
                            .next()
                            .unwrap_or("")
                            .trim_start_matches("error: ")
                    ))
                })?;
            flags
                .update_from_arg_matches(&m)
                .map_err(|err| CliError::Input(format!("its manifest columns: {err}")))?;
        }
        Ok((flags, holdout))
    }

    fn request(&self, e: &ManifestEntry) -> Result<UnitRequest> {
        let (mut flags, holdout) = self.unit_flags(e)?;
        let own_plan = e.flags.iter().any(|(n, _)| n == "plan");
        let mut inputs = e.files.clone();
        inputs.extend(crate::io::file_input(flags.plan.as_deref()));
        let data = &e.files[0];
        let input = if self.args.raw {
            if e.files.len() > 2 {
                return Err(CliError::Input(format!(
                    "{} files are listed; a unit has its recording and at most one companion (its gyro log, as --gyro-file)",
                    e.files.len()
                )));
            }
            if let Some(g) = e.files.get(1) {
                flags.reader.gyro_file = Some(g.clone());
            }
            let intervals = flags.reader.intervals(&flags.detector)?;
            inputs.extend(flags.reader.sections.iter().cloned());
            inputs.extend(flags.reader.segments.iter().cloned());
            let plan = match (&self.base_plan, own_plan) {
                (Some(BasePlan::Recording(p)), false) => p.clone(),
                _ => match flags.plan.as_deref() {
                    Some(p) => crate::recording::plan_choice(p)?,
                    // As `calibrate --raw`: six with imucal's section list, else optimal18.
                    None => accalib_core::recording::default_plan(&intervals).0,
                },
            };
            // As `calibrate --raw`: the core decides whether the gyro is calibrated.
            let read = flags.reader.options(false);
            let gyro = accalib_core::recording::gyro_choice(
                accalib_core::recording::GyroProbe::File(data, &read),
                &intervals,
                flags.gyro.given().is_some(),
                flags.gyro.no_gyro,
            );
            let imu = flags.gyro.options(
                gyro.stage,
                flags.reader.rows,
                intervals.annotated_rotations(),
            )?;
            let source = if imu.is_some() {
                flags.reader.whole_source(data, gyro.find_columns)?
            } else {
                flags.reader.source(data, false)?
            };
            UnitInput::Recording {
                source,
                intervals,
                plan,
                units: flags.units.units(),
                imu,
            }
        } else {
            if e.files.len() > 1 {
                return Err(CliError::Input(format!(
                    "{} files are listed; a unit of observations has one file (give --raw for recordings)",
                    e.files.len()
                )));
            }
            let plan = match (&self.base_plan, own_plan) {
                (Some(BasePlan::Observations(p)), false) => p.clone(),
                _ => flags
                    .plan
                    .as_deref()
                    .map(|p| {
                        accalib_core::io::read_plan(p)
                            .context(|| format!("cannot use the plan `{p}`"))
                    })
                    .transpose()?,
            };
            UnitInput::Observations {
                path: data.clone(),
                plan,
            }
        };
        let holdout = match holdout {
            None => None,
            Some(h) => {
                inputs.push(h.clone());
                Some(if self.args.raw {
                    let mut reader = flags.reader.clone();
                    reader.gyro_file = None;
                    HoldOut::Recording(reader.source(&h, false)?, flags.detector.options())
                } else {
                    HoldOut::Observations(h)
                })
            }
        };
        Ok(UnitRequest {
            unit: e.unit.clone(),
            input,
            g: flags.g,
            request: flags.request(),
            holdout,
            inputs,
            settings: format!("raw={} {:?}", self.args.raw, flags),
        })
    }
}

/// The progress bar's callback: units done, rate, time left, failures so far.
fn progress(total: usize) -> (indicatif::ProgressBar, impl Fn(BatchProgress) + Sync) {
    let bar = crate::io::progress_bar(total as u64, "calibrating", false);
    let driven = bar.clone();
    let callback = move |p: BatchProgress| {
        driven.set_position(p.done as u64);
        if p.failures > 0 || p.skipped > 0 {
            driven.set_message(format!(
                "calibrating ({} not passed{})",
                p.failures,
                if p.skipped > 0 {
                    format!(", {} done before", p.skipped)
                } else {
                    String::new()
                }
            ));
        }
    };
    (bar, callback)
}

/// Run `accalib batch`.
pub fn run(args: &BatchArgs) -> Result<ExitCode> {
    let manifest = read_manifest(&args.manifest).context(|| "cannot read the manifest".into())?;
    let command = unit_command();
    let known = known_columns(&command);
    if let Some(bad) = manifest.flag_columns.iter().find(|c| !known.contains(c)) {
        return Err(CliError::Input(format!(
            "the manifest's column `{bad}` is not a flag of a unit; the flag columns are calibrate's flags without the dashes ({}) and holdout",
            known[..known.len() - 1].join(", ")
        )));
    }
    let spec = args
        .spec
        .as_deref()
        .map(|p| read_spec(p).context(|| "cannot read the spec".into()))
        .transpose()?;
    if args.output.is_file() {
        return Err(CliError::Input(format!(
            "the output `{}` is a file; give a folder (-o OUT_DIR), created when missing",
            args.output.display()
        )));
    }
    // Check the batch's flags once, on their own, before any unit.
    let base_plan = if args.raw {
        BasePlan::Recording(crate::recording::plan_choice(
            args.flags
                .plan
                .as_deref()
                .unwrap_or(accalib_core::recording::DEFAULT_RECORDING_PLAN),
        )?)
    } else {
        BasePlan::Observations(
            args.flags
                .plan
                .as_deref()
                .map(|p| {
                    accalib_core::io::read_plan(p).context(|| format!("cannot use the plan `{p}`"))
                })
                .transpose()?,
        )
    };
    let mut inputs: Vec<PathBuf> = vec![args.manifest.clone()];
    inputs.extend(args.spec.iter().cloned());
    inputs.extend(crate::io::file_input(args.flags.plan.as_deref()));
    // The fleet picture is written after the units: check it now, with the core's outputs
    // (run_batch checks those before the first unit).
    let svg_path = args.output.join(FLEET_SVG);
    let guard = OutputGuard::new(&inputs).force(args.force);
    guard
        .check(&svg_path)
        .context(|| "cannot write the fleet picture".into())?;
    let ctx = BatchContext::new(spec);
    let batch = Batch {
        args,
        manifest: &manifest,
        command,
        base_plan: Some(base_plan),
        ctx: &ctx,
    };
    let names: Vec<String> = manifest.entries.iter().map(|e| e.unit.clone()).collect();
    let prepare = |i: usize| {
        batch
            .request(&manifest.entries[i])
            .map(|mut r| {
                if let UnitInput::Recording { plan, .. } = &mut r.input {
                    *plan = match plan {
                        PlanChoice::Plan(p) => PlanChoice::Plan(batch.ctx.share(p.clone())),
                        PlanChoice::Auto => PlanChoice::Auto,
                    };
                }
                r
            })
            .map_err(|e| chain(&e))
    };
    let options = BatchOptions::new(&args.output)
        .redo(args.force)
        .force(args.force)
        .threads(args.threads.map(usize::from))
        .suspect_z(args.suspect_z)
        .inputs(inputs.clone());
    let (bar, callback) = progress(names.len());
    let control = BatchControl {
        cancel: crate::io::stop_gracefully(),
        progress: &callback,
    };
    let done = run_batch(&names, &prepare, &ctx, &options, &control);
    bar.finish_and_clear();
    let report =
        done.context(|| format!("cannot run the batch into `{}`", args.output.display()))?;
    let label = args.manifest.display().to_string();
    let limits = report
        .main_plan
        .as_deref()
        .and_then(|p| ctx.spec.as_ref().and_then(|s| s.limits(p)));
    let view = FleetView {
        label: &label,
        total: report.total,
        counts: report.counts,
        interrupted: report.interrupted,
        fleet: &report.fleet,
        values: &report.values,
        suspects: &report.suspects,
        not_passed: &report.not_passed,
        limits,
        plan: report.main_plan.as_deref(),
    };
    let svg = fleet_svg(&view).map_err(|e| CliError::Render(e.0))?;
    crate::io::write_file(&svg_path, svg.as_bytes(), &guard, "the fleet picture")?;
    let mut text = fleet_report(&view).to_text();
    text.push_str(&written(&report, &args.output));
    crate::io::print(&text)?;
    if let Some(sig) = crate::io::stop_signal() {
        eprintln!(
            "interrupted: {} of {} units done; run the same command again to finish the others",
            report.counts.iter().sum::<usize>(),
            report.total
        );
        return Ok(ExitCode::from((128 + sig).clamp(0, 255) as u8));
    }
    if report.all_passed() {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::from(EXIT_CHECK_FAILED))
    }
}

/// Where everything was written, and how long it took.
fn written(report: &BatchReport, out: &Path) -> String {
    format!(
        "\n{} units calibrated, {} done before, in {:.1} s; written to {}: one UNIT.json per calibrated unit, {}, {}, {}\n",
        report.calibrated,
        report.skipped,
        report.elapsed.as_secs_f64(),
        out.display(),
        accalib_core::batch::SUMMARY_CSV,
        accalib_core::batch::SUMMARY_JSONL,
        FLEET_SVG
    )
}
