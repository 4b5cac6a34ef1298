//! `accalib calibrate`: read observations, average the samples of each position, calibrate
//! with [`accalib_core::calibrate`] (the iterated procedure of docs/method.md 5.2, the guaranteed intervals
//! of docs/method.md 4.5 and the consistency check), print a report a person can sign off or the
//! calibration file as JSON, and write the calibration file. With `--raw RECORDING` the whole
//! chain of a continuous recording runs instead
//! ([`accalib_core::recording::calibrate_recording_with_progress`]: detect the static intervals,
//! match them to the plan or take their own directions, bring raw units into range), and the
//! report adds the segment table, the coverage of the plan and the notes.
//!
//! Exit status 1 when the calibration was computed but a check failed: no guarantee (the data
//! contradict the budget, or it would be vacuous), the iteration did not converge
//! ([`accalib_core::Stop::MaxIterations`]), or positions are inconsistent with the budget.
//!
//! Entry points: [`CalibrateArgs`], [`run`].

use crate::args::per_axis_noise;
use crate::error::{CliError, Context, EXIT_CHECK_FAILED, Result};
use crate::recording::{
    DetectorArgs, ReaderArgs, UnitsArgs, detection_progress, plan_choice, plan_name,
    render_matching, render_reading, render_segments,
};
use accalib_core::io::{OutputGuard, infer_plan, read_sample_table};
use accalib_core::recording::{
    GyroProbe, HoldoutScore, Intervals, RecordingSource, RowRange, calibrate_recordings,
    calibrate_table, gyro_choice, holdout_error,
};
use accalib_core::{BudgetSpec, PerAxis};
use accalib_core::{
    CalibrateRequest, Calibration, Estimator, IterationOptions, Observations, STANDARD_GRAVITY_MPS2,
};
use accalib_core::{PlanChoice, TriadModel};
use accalib_report::{ReportContext, calibration_report, check_failures};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The estimator of the point estimate (the guaranteed intervals are the closed form's or the
/// minimax estimator's whichever is chosen; docs/method.md 4.14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EstimatorArg {
    /// Least squares iterated to convergence, with the cross terms the poses barely determine
    /// held at the prior's centre: the most accurate on unseen poses (the default).
    #[value(
        name = "regularised-least-squares",
        alias = "regularized-least-squares",
        alias = "auto"
    )]
    RegularisedLeastSquares,
    /// As the default, each pose weighed by the noise its own samples show.
    #[value(name = "weighted-least-squares", alias = "weighted")]
    WeightedLeastSquares,
    /// The closed form, optimal in the guaranteed sense for the 18- and 6-position plans
    /// (other plans fall back to least squares, and the report says so).
    Closed,
    /// The optimal guaranteed estimator from linear programming, for any plan.
    Minimax,
    /// Plain least squares on the actual directions (every pose weighed alike, every direction
    /// fitted).
    LeastSquares,
}

impl From<EstimatorArg> for Estimator {
    fn from(e: EstimatorArg) -> Estimator {
        match e {
            EstimatorArg::RegularisedLeastSquares => Estimator::Regularised,
            EstimatorArg::WeightedLeastSquares => Estimator::Weighted,
            EstimatorArg::Closed => Estimator::Closed,
            EstimatorArg::Minimax => Estimator::Minimax,
            EstimatorArg::LeastSquares => Estimator::LeastSquares,
        }
    }
}

impl From<Estimator> for EstimatorArg {
    fn from(e: Estimator) -> EstimatorArg {
        match e {
            Estimator::Regularised => EstimatorArg::RegularisedLeastSquares,
            Estimator::Weighted => EstimatorArg::WeightedLeastSquares,
            Estimator::Closed => EstimatorArg::Closed,
            Estimator::Minimax => EstimatorArg::Minimax,
            Estimator::LeastSquares => EstimatorArg::LeastSquares,
        }
    }
}

/// Calibrate a triad from the readings of a test plan and print a report to sign off.
///
/// INPUT is CSV with a header `position,a1,a2,a3` and optionally `n1,n2,n3` (the measured
/// direction of the specific force in stand coordinates, pointing up; needed for user plans and
/// table angle sensors), one row per sample or per averaged position, positions numbered from 1
/// in plan order; or JSON, an array of objects with the same fields (file name ending in
/// `.json`). The samples of each position are averaged. Any other table of samples or poses
/// (another delimiter or header, a MAT or NumPy file; --accel-columns names the readings) is
/// read too: with a position column (position, pose, pos) labelled samples, without one each
/// row is a pose. `--plan auto` calibrates a table without directions (pre-averaged poses or
/// labelled samples) by the norm relation with the data's own directions, readings in ADC
/// counts brought into range as for a recording (--raw-auto, --raw-offset/--raw-scale).
///
/// --raw RECORDING... instead takes the whole log of a calibration session (delimited text as
/// devices write it, raw binary .f32/.f64, MATLAB MAT v5, NumPy .npy/.npz, ROS 2 bags in MCAP,
/// PX4 ULog; see the Recording options): the static intervals are found (or taken from
/// --sections / --segments), matched to the plan (default optimal18, or six for imucal's
/// section list; `auto` uses the data's own directions, for a hand-held session), readings in
/// ADC counts or with large offsets are brought into range (--raw-auto, or
/// --raw-offset/--raw-scale), and the report adds the segment table. Several recordings of one
/// unit (`--raw a.csv b.csv c.csv`, one file per log or per pose) are calibrated together, each
/// file's intervals found on its own; --holdout FILE (or --holdout-rows, rows of the same file)
/// scores the result on a recording it did not see: the RMS over its static windows of
/// |c|/g' - 1, c = M⁻¹(a - b). Several accelerometers (--sensor NAME=A,B,C, or --accel-columns
/// more than once) give one calibration each, -o OUT.json writing OUT.NAME.json for each (all or
/// none).
///
/// With gyro columns (--gyro-columns gx,gy,gz beside --accel-columns, or --gyro-file FILE)
/// the gyro triad is calibrated too, in the accelerometer's calibrated frame, from the same
/// static intervals: the bias at rest, the matrix from the motions between the poses and the
/// annotated rotations of --sections (imucal's x_rot, y_rot, z_rot at --rotation-angle,
/// default -360°), the g-sensitivity when the poses identify it, first-order guaranteed
/// intervals. The unit is --gyro-unit rad/s|deg/s or --gyro-raw-scale S (counts per rad/s),
/// or without either the one the section list's rotations tell (the report says so);
/// --rows A..B (or `..60%`) uses part of the recording. A section list that names rotations
/// calibrates the gyro too when the recording has gyro columns found by their names
/// (gyr_x,gyr_y,gyr_z, ...), as the report says; --no-gyro calibrates the accelerometer alone.
/// The report adds a gyro section and the calibration file a `gyro` section.
///
/// The budget: every entry you give (--noise, --stand-error, --prior-bound, --bias-bound,
/// --g-error) is used as given; every entry you leave out is taken from the data (the noise:
/// each position's own samples and the model error the positions show; the bias prior: the
/// estimate) or stated as assumed (stand error 0.02 rad, prior a 0.02 raised to contain the
/// estimate, g' error 1e-4). The report and the calibration file say which, entry by entry.
///
/// Prints the verdict first (guaranteed under which budget, or why not), then the parameters
/// with their guaranteed intervals in the reading unit and in engineering units, the budget,
/// the per-position residuals (fit and drop-one) against their bounds, the iteration trace and
/// the inconsistent positions; `--json` prints the calibration file instead. Exit status 1
/// when a check failed (no guarantee, not converged, inconsistent positions), 2 on bad input
/// (including readings that do not follow the plan: swapped positions, flipped or swapped
/// axes, wrong labels are named).
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Observation file (.csv, or .json), or any table of samples or poses.
    #[arg(value_name = "INPUT", required_unless_present = "raw", conflicts_with_all = ["raw", "DetectorArgs", "GyroArgs", "holdout", "holdout_rows"])]
    pub input: Option<PathBuf>,

    /// Calibrate from continuous recordings of the session instead of INPUT (one or several
    /// files of one unit, each its own recording); see the Recording, detection and raw-unit
    /// options.
    #[arg(long, value_name = "RECORDING", num_args = 1..)]
    pub raw: Vec<PathBuf>,

    /// Score the calibration on this recording (read with the same options): the hold-out
    /// error, the RMS over its static windows of |c|/g' - 1.
    #[arg(long, value_name = "FILE")]
    pub holdout: Option<PathBuf>,

    /// Score the calibration on these rows (A..B, or `rest`: the rows --rows leaves out) of the
    /// --holdout file, or of the (first) recording without one.
    #[arg(long, value_name = "A..B|rest")]
    pub holdout_rows: Option<String>,

    #[command(flatten)]
    pub flags: CalibrateFlags,

    /// Print the calibration file (JSON, `accalib.calibration/1`) instead of the report.
    #[arg(long, help_heading = None)]
    pub json: bool,

    /// Write the calibration file here (whole or not at all; never over an input). With several
    /// accelerometers, OUT.NAME.json for each.
    #[arg(short, long, value_name = "CAL.json", help_heading = None)]
    pub output: Option<PathBuf>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// The flags of a calibration, shared by `accalib calibrate` and `accalib batch` (every unit of
/// a batch is calibrated as `calibrate` would with them): the plan, g', the estimator, the
/// budget, the recording's reader, detector, raw units and gyro.
#[derive(Debug, Clone, clap::Args)]
pub struct CalibrateFlags {
    /// The plan that was run: optimal18, six, twelve, fourteen, a plan file (CSV with the
    /// header `n1,n2,n3`, or JSON `{"directions": [[n1, n2, n3], ...]}`), or `auto` (the
    /// directions the data show). Default: optimal18 for 18 positions, six for 6, otherwise the
    /// measured directions n1,n2,n3. With --raw: six with imucal's section list, else optimal18.
    #[arg(long, value_name = "NAME|FILE|auto")]
    pub plan: Option<String>,

    /// g', the local gravity in the readings' unit: 9.80665 (or your local value) for m/s², 1
    /// for g, 1000 for mg.
    #[arg(long, value_name = "VALUE", default_value_t = STANDARD_GRAVITY_MPS2, value_parser = crate::args::positive)]
    pub g: f64,

    /// Run exactly N iterations (2 is the paper's procedure) instead of iterating until the
    /// update is below the tolerance.
    #[arg(long, value_name = "N")]
    pub iterations: Option<usize>,

    /// The estimator of the reported values (the guaranteed intervals do not depend on it).
    #[arg(long, value_enum, default_value_t = EstimatorArg::from(Estimator::default()))]
    pub estimator: EstimatorArg,

    /// Budget: bound δ̄ on each accelerometer's noise in a position mean, in units of g': one
    /// number for every axis, or three separated by commas (1e-5,3e-5,1e-4). Default: from the
    /// data (each position's own samples, and the model error the positions show).
    #[arg(long, value_name = "D|D1,D2,D3", value_parser = per_axis_noise)]
    pub noise: Option<PerAxis>,

    /// Budget: bound ν̄ on each component of the unknown stand (orientation) error per
    /// position, in rad. Default: assumed 0.02 on a stand (the data cannot check it); not used
    /// with `--plan auto`.
    #[arg(long, value_name = "NU", value_parser = crate::args::non_negative)]
    pub stand_error: Option<f64>,

    /// Budget: bound a on every entry of the block's error matrix (scale errors and
    /// misalignments), dimensionless. Default: assumed 0.02, raised to contain the estimate.
    #[arg(long, value_name = "A", value_parser = crate::args::non_negative)]
    pub prior_bound: Option<f64>,

    /// Budget: bound b on every bias, in units of g'. Default: from the estimate and its
    /// interval.
    #[arg(long, value_name = "B", value_parser = crate::args::non_negative)]
    pub bias_bound: Option<f64>,

    /// Budget: bound ε̄ on the relative error of g', |g' − g|/g'. Default: assumed 1e-4.
    #[arg(long, value_name = "E", value_parser = crate::args::non_negative)]
    pub g_error: Option<f64>,

    /// Do not compute guaranteed intervals, residual bounds or the consistency check.
    #[arg(long, conflicts_with = "drop_inconsistent")]
    pub no_bounds: bool,

    /// Re-calibrate without the positions the consistency check rejects (when the remaining
    /// positions still identify every parameter).
    #[arg(long)]
    pub drop_inconsistent: bool,

    #[command(flatten)]
    pub reader: ReaderArgs,

    #[command(flatten)]
    pub detector: DetectorArgs,

    #[command(flatten)]
    pub units: UnitsArgs,

    #[command(flatten)]
    pub gyro: crate::gyro::GyroArgs,
}

impl CalibrateArgs {
    /// What `-o` may not overwrite: the observations, every recording with its sections,
    /// segments and gyro file, the hold-out recording, and the plan file.
    fn output_guard(&self) -> OutputGuard {
        let mut inputs: Vec<PathBuf> = self.input.iter().cloned().collect();
        let raws: Vec<&Path> = self.raw.iter().map(PathBuf::as_path).collect();
        if !raws.is_empty() {
            inputs.extend(
                self.flags
                    .reader
                    .inputs(&raws)
                    .into_iter()
                    .map(Path::to_path_buf),
            );
        }
        inputs.extend(self.holdout.iter().cloned());
        inputs.extend(crate::io::file_input(self.flags.plan.as_deref()));
        crate::io::guard(inputs, self.force)
    }
}

impl CalibrateFlags {
    /// The core's request: the estimator, the iterations and the budget (every entry given
    /// used as given, the others from the data).
    pub fn request(&self) -> CalibrateRequest {
        let mut options = match self.iterations {
            Some(n) => IterationOptions::fixed_iterations(n),
            None => IterationOptions::default(),
        };
        options.estimator = self.estimator.into();
        let budget = (!self.no_bounds).then(|| {
            let mut b = BudgetSpec::from_data();
            if let Some(v) = self.prior_bound {
                b = b.prior_bound(v);
            }
            if let Some(v) = self.bias_bound {
                b = b.bias_bound(v);
            }
            if let Some(v) = self.stand_error {
                b = b.stand_error(v);
            }
            if let Some(v) = self.noise {
                b = b.noise(v);
            }
            if let Some(v) = self.g_error {
                b = b.g_error(v);
            }
            b
        });
        CalibrateRequest::default()
            .options(options)
            .budget(budget)
            .drop_inconsistent(self.drop_inconsistent)
    }
}

/// Run `accalib calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<ExitCode> {
    let guard = args.output_guard();
    if let Some(out) = &args.output {
        crate::io::check_outputs(&guard, &[out])?;
    }
    if !args.raw.is_empty() {
        return run_raw(args, &guard);
    }
    let Some(input_path) = &args.input else {
        return Err(CliError::Input(
            "give the observation file INPUT, or a recording with --raw RECORDING".into(),
        ));
    };
    for (given, flag) in [
        (args.flags.reader.sections.is_some(), "--sections"),
        (args.flags.reader.segments.is_some(), "--segments"),
        (args.flags.reader.gyro_file.is_some(), "--gyro-file"),
        (args.flags.reader.rows.is_some(), "--rows"),
    ] {
        if given {
            return Err(CliError::Input(format!(
                "{flag} is for a recording (--raw RECORDING), not for a table of samples or poses"
            )));
        }
    }
    let input = input_path.display().to_string();
    let table = read_sample_table(input_path, &args.flags.reader.options(false))
        .context(|| "cannot read the observations".to_string())?;
    let reading = table
        .layout
        .as_ref()
        .map(|l| {
            l.describe()
                .iter()
                .map(|x| format!("  {x}\n"))
                .collect::<String>()
        })
        .unwrap_or_default();
    let choice = match &args.flags.plan {
        Some(p) => plan_choice(p)?,
        None => PlanChoice::Plan(infer_plan(&table.samples).context(|| {
            "cannot tell which plan the data follow; name it with --plan (or --plan auto for the data's own directions)".into()
        })?),
    };
    let request = args.flags.request();
    let plan = match choice {
        PlanChoice::Plan(p) => p,
        PlanChoice::Auto => {
            let tc = calibrate_table(
                &table.samples,
                Some(&PlanChoice::Auto),
                args.flags.units.units(),
                args.flags.g,
                &request,
            )
            .context(|| format!("cannot calibrate from `{input}` with plan `auto`"))?;
            let cal = &tc.calibration;
            return finish(args, &guard, cal, &request, || {
                let mut text = calibration_report(
                    cal,
                    &ReportContext {
                        source: Some(&input),
                        observations: Some(&tc.observations),
                        request: Some(&request),
                        gyro_rows: None,
                    },
                )
                .to_text();
                let _ = writeln!(
                    text,
                    "\nThe table ({} rows, {})",
                    table.samples.len(),
                    if table.labelled {
                        "labelled samples"
                    } else {
                        "one row per pose"
                    }
                );
                text.push_str(&reading);
                for n in &tc.notes {
                    let _ = writeln!(text, "  note: {n}");
                }
                text
            });
        }
    };
    let obs = Observations::from_samples(&plan, &table.samples, args.flags.g).context(|| {
        format!(
            "the observations in `{input}` do not fit plan `{}` with g' = {}",
            plan.name(),
            args.flags.g
        )
    })?;
    let cal = accalib_core::calibrate(&obs, &request)
        .context(|| format!("cannot calibrate from `{input}`"))?;
    finish(args, &guard, &cal, &request, || {
        let mut text = calibration_report(
            &cal,
            &ReportContext {
                source: Some(&input),
                observations: Some(&obs),
                request: Some(&request),
                gyro_rows: None,
            },
        )
        .to_text();
        if !reading.is_empty() {
            let _ = writeln!(text, "\nThe table ({} rows)", table.samples.len());
            text.push_str(&reading);
        }
        text
    })
}

/// The hold-out asked for (`--holdout FILE`, `--holdout-rows A..B|rest`): the source and its
/// label, or `None`.
fn holdout_source(args: &CalibrateArgs) -> Result<Option<(RecordingSource<'static>, String)>> {
    if args.holdout.is_none() && args.holdout_rows.is_none() {
        return Ok(None);
    }
    let path = args.holdout.as_ref().unwrap_or(&args.raw[0]);
    let src = args.flags.reader.whole_source(path, false)?;
    let label = path.display().to_string();
    let Some(rows) = &args.holdout_rows else {
        return Ok(Some((src, label)));
    };
    let range: RowRange = if rows.trim().eq_ignore_ascii_case("rest") {
        args.flags.reader
            .rows
            .as_ref()
            .and_then(RowRange::complement)
            .ok_or_else(|| {
                CliError::Input(
                    "--holdout-rows rest scores the rows --rows leaves out, which needs --rows with one open end (`..60%` or `30000..`)".into(),
                )
            })?
    } else {
        rows.parse::<RowRange>()
            .map_err(|e| CliError::Input(format!("--holdout-rows: {e}")))?
    };
    let src = src
        .rows(&range)
        .context(|| format!("cannot use the rows {range} of `{label}`"))?;
    Ok(Some((src, format!("{label} rows {range}"))))
}

/// The hold-out score of one accelerometer's calibration, as report lines.
fn score(
    holdout: &Option<(RecordingSource<'static>, String)>,
    sensor: Option<&str>,
    model: &TriadModel<f64>,
    g: f64,
    detector: &DetectorArgs,
) -> Result<Option<HoldoutScore>> {
    let Some((src, label)) = holdout else {
        return Ok(None);
    };
    let (bar, mut progress) = detection_progress("scoring on the hold-out recording");
    let done = holdout_error(
        src,
        label,
        sensor,
        model,
        g,
        &Intervals::Detect(detector.options()),
        &mut progress,
    );
    bar.finish_and_clear();
    done.map(Some)
        .context(|| format!("cannot score the calibration on `{label}`"))
}

/// `calibrate --raw`: the whole chain on continuous recordings (one calibration per
/// accelerometer when the recording has several, [`crate::sensors`]).
fn run_raw(args: &CalibrateArgs, guard: &OutputGuard) -> Result<ExitCode> {
    let raws: Vec<&Path> = args.raw.iter().map(|p| p.as_path()).collect();
    let input = raws
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let intervals = args.flags.reader.intervals(&args.flags.detector)?;
    // Whether the gyro is calibrated is the core's decision (asked for, or inferred from a
    // section list with rotations); its note goes into the report.
    let read = args.flags.reader.options(false);
    let gyro = gyro_choice(
        match raws[..] {
            [one] => GyroProbe::File(one, &read),
            _ => GyroProbe::Several,
        },
        &intervals,
        args.flags.gyro.given().is_some(),
        args.flags.gyro.no_gyro,
    );
    let imu = args.flags.gyro.options(
        gyro.stage,
        args.flags.reader.rows,
        intervals.annotated_rotations(),
    )?;
    let mut notes: Vec<String> = gyro.note.into_iter().collect();
    let plan = match &args.flags.plan {
        Some(p) => plan_choice(p)?,
        None => {
            let (plan, why) = accalib_core::recording::default_plan(&intervals);
            notes.extend(why);
            plan
        }
    };
    let request = args.flags.request();
    let holdout = holdout_source(args)?;
    if let Some(options) = imu {
        if raws.len() > 1 {
            return Err(CliError::Input(
                "the gyro stage integrates the motions between the poses of one recording: give one recording with the gyro (the others can score the accelerometer with --holdout, or be calibrated without the gyro flags)".into(),
            ));
        }
        let source = args.flags.reader.whole_source(raws[0], gyro.find_columns)?;
        return run_imu(
            args, guard, &input, &source, &intervals, &plan, &request, &options, &notes, &holdout,
        );
    }
    let sources: Vec<RecordingSource<'static>> = raws
        .iter()
        .map(|p| args.flags.reader.source(p, false))
        .collect::<Result<_>>()?;
    let labels: Vec<String> = raws.iter().map(|p| p.display().to_string()).collect();
    let (bar, mut progress) = detection_progress("calibrating from the recording");
    let done = calibrate_recordings(
        &sources,
        &labels,
        &intervals,
        &plan,
        args.flags.units.units(),
        args.flags.g,
        &request,
        &mut progress,
    );
    bar.finish_and_clear();
    let mut sensors = done.context(|| {
        format!(
            "cannot calibrate from the recording{} `{input}` with plan `{}`",
            if raws.len() > 1 { "s" } else { "" },
            plan_name(&plan)
        )
    })?;
    let mut reading: String = sources.iter().map(render_reading).collect();
    for n in &notes {
        let _ = writeln!(reading, "  note: {n}");
    }
    if sensors.len() > 1 {
        for s in sensors.iter() {
            if let Some(sc) = score(
                &holdout,
                Some(&s.triad.name),
                &s.result.calibration.model,
                s.result.calibration.g,
                &args.flags.detector,
            )? {
                let _ = writeln!(
                    reading,
                    "  accelerometer {}: {}",
                    s.triad.name,
                    sc.describe()
                );
            }
        }
        let out = crate::sensors::SensorsOutput {
            output: args.output.as_deref(),
            guard,
            json: args.json,
        };
        return crate::sensors::finish(&out, &input, &reading, &plan, &sensors, &request);
    }
    let rc = sensors.remove(0).result;
    let cal = &rc.calibration;
    let scored = score(&holdout, None, &cal.model, cal.g, &args.flags.detector)?;
    if let (true, Some(sc)) = (args.json, &scored) {
        // The JSON is the calibration file; the hold-out goes beside it.
        eprintln!("{}", sc.describe());
    }
    finish(args, guard, cal, &request, || {
        let mut text = calibration_report(
            cal,
            &ReportContext {
                source: Some(&input),
                observations: Some(&rc.matched.observations),
                request: Some(&request),
                gyro_rows: None,
            },
        )
        .to_text();
        if let Some(sc) = &scored {
            let _ = writeln!(text, "\nHold-out\n  {}", sc.describe());
        }
        let _ = writeln!(text, "\nSegments of the recording");
        text.push_str(&reading);
        text.push_str(&render_segments(&rc.matched.segmentation));
        let _ = writeln!(text, "\nCoverage of plan {}", plan_name(&plan));
        text.push_str(&render_matching(&rc.matched));
        text
    })
}

/// `calibrate --raw` with gyro columns: both sensors ([`accalib_core::gyro::calibrate_imu`]),
/// the report with the gyro section.
#[allow(clippy::too_many_arguments)]
fn run_imu(
    args: &CalibrateArgs,
    guard: &OutputGuard,
    input: &str,
    source: &RecordingSource<'_>,
    intervals: &Intervals,
    plan: &PlanChoice,
    request: &CalibrateRequest,
    options: &accalib_core::gyro::ImuOptions,
    notes: &[String],
    holdout: &Option<(RecordingSource<'static>, String)>,
) -> Result<ExitCode> {
    let (bar, mut progress) = detection_progress("calibrating from the recording");
    let done = accalib_core::gyro::calibrate_imu(
        source,
        intervals,
        plan,
        args.flags.units.units(),
        args.flags.g,
        request,
        options,
        &mut progress,
    );
    bar.finish_and_clear();
    let imu = done.context(|| {
        format!(
            "cannot calibrate the accelerometer and gyro from the recording `{input}` with plan `{}`",
            plan_name(plan)
        )
    })?;
    let mut reading = render_reading(source);
    for n in notes {
        let _ = writeln!(reading, "  note: {n}");
    }
    let rc = &imu.accel;
    let cal = &rc.calibration;
    let scored = score(holdout, None, &cal.model, cal.g, &args.flags.detector)?;
    if let (true, Some(sc)) = (args.json, &scored) {
        eprintln!("{}", sc.describe());
    }
    finish(args, guard, cal, request, || {
        // The gyro section is part of the report of a calibration with a gyro.
        let mut text = calibration_report(
            cal,
            &ReportContext {
                source: Some(input),
                observations: Some(&rc.matched.observations),
                request: Some(request),
                gyro_rows: Some((imu.rows.0, imu.rows.1, imu.total_rows)),
            },
        )
        .to_text();
        if let Some(sc) = &scored {
            let _ = writeln!(text, "\nHold-out (accelerometer)\n  {}", sc.describe());
        }
        let _ = writeln!(text, "\nSegments of the recording");
        text.push_str(&reading);
        text.push_str(&render_segments(&rc.matched.segmentation));
        let _ = writeln!(text, "\nCoverage of plan {}", plan_name(plan));
        text.push_str(&render_matching(&rc.matched));
        text
    })
}

/// Write the calibration file, print the report (or the JSON), and turn the checks into the
/// exit status.
fn finish(
    args: &CalibrateArgs,
    guard: &OutputGuard,
    cal: &Calibration,
    request: &CalibrateRequest,
    report: impl FnOnce() -> String,
) -> Result<ExitCode> {
    if let Some(path) = &args.output {
        cal.save_guarded(path, guard)
            .context(|| "cannot write the calibration file".into())?;
    }
    if args.json {
        let mut text = cal.to_json();
        text.push('\n');
        crate::io::print(&text)?;
    } else {
        let mut text = report();
        if let Some(path) = &args.output {
            let _ = writeln!(text, "\nCalibration file written to {}", path.display());
        }
        crate::io::print(&text)?;
    }
    // The gyro's checks are among them when the calibration has a gyro.
    let failures = check_failures(cal, Some(request.options.tolerance));
    if failures.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for f in &failures {
            eprintln!("check failed: {f}");
        }
        Ok(ExitCode::from(EXIT_CHECK_FAILED))
    }
}
