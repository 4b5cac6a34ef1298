//! `accalib simulate`: a realistic calibration data set from an explicit seed, so a newcomer
//! can try the whole loop without a stand ([`accalib_core::simulate()`], the recipe of docs/method.md
//! 6.1 on a rough stand by default), written as observation CSV with its exact truth as JSON.
//! With `--continuous`, a whole session as one recording instead
//! ([`accalib_core::simulate::simulate_session`]: dwells, moves between the positions, settling
//! transients, noise, an optional ADC), written as `time,a1,a2,a3` CSV for `accalib segments`
//! and `accalib calibrate --raw`; with `--gyro` a gyro triad too (`g1,g2,g3` in rad/s: the
//! rotations between the poses, noise, bias, scale, cross-axis terms, g-sensitivity) and its
//! truth under `gyro` in the truth file (docs/method.md 10.11).
//!
//! Entry points: [`SimulateArgs`], [`run`].

use crate::error::{CliError, Context, Result};
use crate::render::{Align, Table, sci};
use accalib_core::io::{AtomicFile, commit_all, read_plan, write_samples_csv};
use accalib_core::simulate::{Adc, GyroSim, SessionOptions, simulate_session};
use accalib_core::{Block, Noise, STANDARD_GRAVITY_MPS2, Simulation, Truth, simulate};
use indicatif::ProgressBar;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The distribution of each sample's noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NoiseKind {
    /// Uniform in ±D g per axis (the bounded-error model the guarantees assume).
    Uniform,
    /// Gaussian with standard deviation D g per axis.
    Gaussian,
}

fn rough() -> Simulation {
    Simulation::rough_stand(accalib_core::Plan::six(), 0)
}

fn session() -> SessionOptions {
    SessionOptions::default()
}

/// Simulate a calibration run on a stand: observation CSV and its exact truth.
///
/// Defaults are the core's rough stand (docs/method.md 6.1): a random block with scale errors,
/// misalignments and biases up to 2e-2, unknown stand errors up to 2e-2 rad per position and an
/// error of g' up to 1e-4. The true gravity is 9.80665 (m/s²), the default g' of `calibrate`;
/// the summary prints the g' the simulated engineer believes (`--g` for `calibrate`). The same
/// seed gives the same data on every machine.
///
/// --continuous writes the whole session as one recording (`time,a1,a2,a3`, one row per
/// sample at --rate): an initial rest, a dwell in each position, moves between them with
/// dynamic acceleration and settling transients, and the noise of --noise; --adc-scale turns
/// the readings into whole ADC counts.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The plan run on the stand: optimal18, six, twelve, fourteen, or a plan file.
    #[arg(long, value_name = "NAME|FILE")]
    pub plan: String,

    /// The seed of the random generator.
    #[arg(long, value_name = "S")]
    pub seed: u64,

    /// Bound on each component of the unknown stand error per position (rad).
    #[arg(long, value_name = "NU", default_value_t = rough().stand_error, value_parser = crate::args::non_negative)]
    pub stand_error: f64,

    /// Bound on each component of an unknown constant mounting rotation (rad).
    #[arg(long, value_name = "RAD", default_value_t = rough().mount_error, value_parser = crate::args::non_negative)]
    pub mount_error: f64,

    /// Known deviation of each position from the plan (rad); the CSV then carries the measured
    /// directions n1,n2,n3.
    #[arg(long, value_name = "RAD", default_value_t = rough().off_plan, value_parser = crate::args::non_negative)]
    pub off_plan: f64,

    /// Noise of each sample, per axis, in g (see --noise-kind). Default: no noise.
    #[arg(long, value_name = "D", value_parser = crate::args::non_negative)]
    pub noise: Option<f64>,

    /// The distribution of the noise.
    #[arg(long, value_enum, default_value_t = NoiseKind::Uniform)]
    pub noise_kind: NoiseKind,

    /// Samples per position.
    #[arg(long, value_name = "N", default_value_t = rough().samples, conflicts_with = "continuous")]
    pub samples: usize,

    /// Write a continuous recording of the whole session (`time,a1,a2,a3`) instead of
    /// observations per position. Needs --noise: the detector finds the rests against the
    /// sensor's noise (1e-4 is a typical MEMS value).
    #[arg(long, requires = "noise")]
    pub continuous: bool,

    /// Continuous: simulate a gyro triad too, written as the columns g1,g2,g3 (rad/s) after
    /// a1,a2,a3; its truth (bias, matrix, scale errors, cross-axis terms, g-sensitivity) goes
    /// under `gyro` in the truth file.
    #[arg(long, requires = "continuous")]
    pub gyro: bool,

    /// Gyro: Gaussian noise of each sample (rad/s, per axis).
    #[arg(long, value_name = "SIGMA", requires = "gyro", default_value_t = 1e-3, value_parser = crate::args::non_negative)]
    pub gyro_noise: f64,

    /// Gyro: bound on every entry of the random g-sensitivity (rad/s per g).
    #[arg(long, value_name = "B", requires = "gyro", default_value_t = 1e-3, value_parser = crate::args::non_negative)]
    pub gyro_g_sensitivity: f64,

    /// Continuous: the sample rate (Hz).
    #[arg(long, value_name = "HZ", requires = "continuous", default_value_t = session().rate_hz, value_parser = crate::args::positive)]
    pub rate: f64,

    /// Continuous: the dwell in each position (s), plus a random extra of up to
    /// --dwell-jitter.
    #[arg(long, value_name = "S", requires = "continuous", default_value_t = session().dwell_s, value_parser = crate::args::positive)]
    pub dwell: f64,

    /// Continuous: the largest random extra dwell per position (s).
    #[arg(long, value_name = "S", requires = "continuous", default_value_t = session().dwell_jitter_s, value_parser = crate::args::non_negative)]
    pub dwell_jitter: f64,

    /// Continuous: the ADC's zero (counts per axis); needs --adc-scale.
    #[arg(long, value_name = "X,Y,Z", requires = "adc_scale", value_parser = crate::recording::three_numbers, allow_hyphen_values = true)]
    pub adc_offset: Option<[f64; 3]>,

    /// Continuous: record in whole ADC counts, counts = offset + COUNTS_PER_G · reading / g.
    #[arg(long, value_name = "COUNTS_PER_G", requires = "continuous", value_parser = crate::args::positive)]
    pub adc_scale: Option<f64>,

    /// The block: `random` (drawn from the seed) or a JSON file
    /// `{"x": [[..3], [..3], [..3]], "bias": [..3], "pendulosity": [..3]}` (x: scale errors on
    /// the diagonal, misalignments off it; bias in the reading unit; pendulosity optional).
    #[arg(long, value_name = "random|FILE", default_value = "random")]
    pub block: String,

    /// Bound on every entry of a random block's error matrix.
    #[arg(long, value_name = "A", default_value_t = rough().block_bound, value_parser = crate::args::non_negative)]
    pub block_bound: f64,

    /// Bound on a random block's biases, in g.
    #[arg(long, value_name = "B", default_value_t = rough().bias_bound, value_parser = crate::args::non_negative)]
    pub bias_bound: f64,

    /// The true local gravity, in the reading unit.
    #[arg(long, value_name = "VALUE", default_value_t = STANDARD_GRAVITY_MPS2, value_parser = crate::args::positive)]
    pub g: f64,

    /// A fixed relative error ε of the g' given with the data: g' = g (1 + ε).
    #[arg(long, value_name = "EPS", default_value_t = rough().g_relative_error, value_parser = crate::args::finite, allow_negative_numbers = true)]
    pub g_error: f64,

    /// A random relative error of g', uniform in ±this, added to --g-error.
    #[arg(long, value_name = "E", default_value_t = rough().g_relative_error_bound, value_parser = crate::args::non_negative)]
    pub g_error_bound: f64,

    /// Write the observation CSV here (whole or not at all; with --truth, both files or
    /// neither).
    #[arg(short, long, value_name = "DATA.csv")]
    pub output: PathBuf,

    /// Write the exact truth here as JSON (bias, scale_error, skew_rad, matrix, g_true,
    /// g_assumed).
    #[arg(long, value_name = "TRUTH.json")]
    pub truth: Option<PathBuf>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

/// Counts the lines written, to drive the progress bar.
struct CountingWriter<'a, W: Write> {
    inner: W,
    bar: &'a ProgressBar,
    pending: u64,
}

impl<W: Write> Write for CountingWriter<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pending += buf[..n].iter().filter(|&&b| b == b'\n').count() as u64;
        if self.pending >= 65_536 {
            self.bar.inc(self.pending);
            self.pending = 0;
        }
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.bar.inc(self.pending);
        self.pending = 0;
        self.inner.flush()
    }
}

fn read_block(path: &str) -> Result<Block> {
    let text =
        std::fs::read_to_string(path).context(|| format!("cannot read the block file `{path}`"))?;
    serde_json::from_str(&text).map_err(|e| {
        CliError::Input(format!(
            "{path}:{}:{}: not a block: {}; expected {{\"x\": [[x11, x12, x13], [x21, x22, x23], [x31, x32, x33]], \"bias\": [b1, b2, b3]}}",
            e.line(),
            e.column(),
            accalib_core::io::columns::quote(&e.to_string())
        ))
    })
}

/// Run `accalib simulate`.
pub fn run(args: &SimulateArgs) -> Result<ExitCode> {
    let plan = read_plan(&args.plan).context(|| format!("cannot use the plan `{}`", args.plan))?;
    let block = match args.block.as_str() {
        "random" => None,
        path => Some(read_block(path)?),
    };
    let mut sim = Simulation::rough_stand(plan, args.seed);
    sim.block = block;
    sim.block_bound = args.block_bound;
    sim.bias_bound = args.bias_bound;
    sim.g = args.g;
    sim.g_relative_error = args.g_error;
    sim.g_relative_error_bound = args.g_error_bound;
    sim.stand_error = args.stand_error;
    sim.mount_error = args.mount_error;
    sim.off_plan = args.off_plan;
    sim.samples = args.samples;
    sim.noise = match (args.noise, args.noise_kind) {
        (None, _) => Noise::None,
        (Some(bound), NoiseKind::Uniform) => Noise::Uniform { bound },
        (Some(sigma), NoiseKind::Gaussian) => Noise::Gaussian { sigma },
    };
    if args.continuous {
        return run_continuous(args, &sim);
    }
    let data = simulate(&sim).context(|| "cannot simulate".into())?;

    let bar = crate::io::progress_bar(data.samples.len() as u64, "writing samples", false);
    let (mut out, truth) = start_outputs(args, &data.truth, None)?;
    {
        let mut w = CountingWriter {
            inner: out.writer(),
            bar: &bar,
            pending: 0,
        };
        write_samples_csv(&data.samples, &mut w)
            .and_then(|()| w.flush())
            .context(|| format!("cannot write `{}`", args.output.display()))?;
    }
    bar.finish_and_clear();
    finish_outputs(out, truth)?;

    let mut s = String::new();
    let _ = writeln!(
        s,
        "Simulated plan {} with seed {}: {} positions × {} samples = {} rows written to {}",
        sim.plan.name(),
        sim.seed,
        sim.plan.len(),
        sim.samples,
        data.samples.len(),
        args.output.display()
    );
    if let Some(path) = &args.truth {
        let _ = writeln!(s, "Truth written to {}", path.display());
    }
    s.push_str(&truth_table(&data.truth));
    let _ = writeln!(
        s,
        "Calibrate with: accalib calibrate {} --plan {} --g {}",
        args.output.display(),
        args.plan,
        data.truth.g_assumed
    );
    crate::io::print(&s)?;
    Ok(ExitCode::SUCCESS)
}

/// Open every output before anything is written (a missing directory, a device or an input as
/// the target stops the command with nothing written), with the truth's text ready.
fn start_outputs(
    args: &SimulateArgs,
    truth: &Truth,
    adc: Option<&Adc>,
) -> Result<(AtomicFile, Option<AtomicFile>)> {
    start_outputs_with(args, truth, adc, None)
}

/// [`start_outputs`] with a gyro's truth under `gyro`.
fn start_outputs_with(
    args: &SimulateArgs,
    truth: &Truth,
    adc: Option<&Adc>,
    gyro: Option<&serde_json::Value>,
) -> Result<(AtomicFile, Option<AtomicFile>)> {
    let mut inputs: Vec<&Path> = vec![Path::new(&args.plan), Path::new(&args.block)];
    inputs.retain(|p| p.is_file());
    let guard = crate::io::guard(inputs, args.force);
    let mut outputs: Vec<&Path> = vec![&args.output];
    outputs.extend(args.truth.as_deref());
    crate::io::check_outputs(&guard, &outputs)?;
    let out = AtomicFile::create_guarded(&args.output, &guard)
        .context(|| "cannot write the data".into())?;
    let truth_file = match &args.truth {
        None => None,
        Some(path) => {
            let mut f = AtomicFile::create_guarded(path, &guard)
                .context(|| "cannot write the truth file".into())?;
            f.write_all(truth_text(truth, adc, gyro)?.as_bytes())
                .context(|| format!("cannot write `{}`", path.display()))?;
            Some(f)
        }
    };
    Ok((out, truth_file))
}

/// Commit the data and the truth together: both files appear, or neither.
fn finish_outputs(out: AtomicFile, truth: Option<AtomicFile>) -> Result<()> {
    let mut files = vec![out];
    files.extend(truth);
    commit_all(files).context(|| "cannot write the output files".into())
}

fn truth_text(
    truth: &Truth,
    adc: Option<&Adc>,
    gyro: Option<&serde_json::Value>,
) -> Result<String> {
    let mut value = serde_json::to_value(truth).map_err(|e| CliError::Input(e.to_string()))?;
    if let (Some(g), Some(map)) = (gyro, value.as_object_mut()) {
        map.insert("gyro".into(), g.clone());
    }
    if let (Some(adc), Some(map)) = (adc, value.as_object_mut()) {
        map.insert(
            "adc".into(),
            serde_json::to_value(adc).map_err(|e| CliError::Input(e.to_string()))?,
        );
    }
    let mut text =
        serde_json::to_string_pretty(&value).map_err(|e| CliError::Input(e.to_string()))?;
    text.push('\n');
    Ok(text)
}

/// `simulate --continuous`: one recording of the whole session.
fn run_continuous(args: &SimulateArgs, sim: &Simulation) -> Result<ExitCode> {
    let adc = args.adc_scale.map(|counts_per_g| Adc {
        offset: args.adc_offset.unwrap_or([0.0; 3]),
        counts_per_g,
        quantize: true,
    });
    let opts = SessionOptions::default()
        .rate_hz(args.rate)
        .dwell_s(args.dwell)
        .dwell_jitter_s(args.dwell_jitter)
        .adc(adc)
        .gyro(args.gyro.then(|| {
            GyroSim::default()
                .noise(if args.gyro_noise > 0.0 {
                    Noise::Gaussian {
                        sigma: args.gyro_noise,
                    }
                } else {
                    Noise::None
                })
                .g_sensitivity_bound(args.gyro_g_sensitivity)
        }));
    let data = simulate_session(sim, &opts).context(|| "cannot simulate the session".into())?;
    let bar = crate::io::progress_bar(data.times.len() as u64, "writing the recording", false);
    let gyro_truth = data.gyro.as_ref().map(|g| {
        let t = &g.truth;
        serde_json::json!({
            "unit": "rad/s",
            "bias": t.bias,
            "matrix": t.model.matrix(),
            "scale_error": t.scale_error,
            "cross_axis": t.cross_axis,
            "matrix_error": t.matrix_error,
            "g_sensitivity": t.g_sensitivity,
            "model": "g = matrix * w + bias + g_sensitivity * f, w in rad/s in the accelerometer's calibrated frame (Op*), f the accelerometer's corrected output",
        })
    });
    let (mut out, truth) =
        start_outputs_with(args, &data.truth, adc.as_ref(), gyro_truth.as_ref())?;
    {
        let mut w = CountingWriter {
            inner: out.writer(),
            bar: &bar,
            pending: 0,
        };
        let mut write = || -> std::io::Result<()> {
            match &data.gyro {
                None => accalib_core::io::write_recording_csv(&mut w, &data.times, &data.readings)?,
                Some(g) => {
                    writeln!(w, "time,a1,a2,a3,g1,g2,g3")?;
                    for ((t, a), r) in data.times.iter().zip(&data.readings).zip(&g.readings) {
                        writeln!(
                            w,
                            "{t},{},{},{},{},{},{}",
                            a[0], a[1], a[2], r[0], r[1], r[2]
                        )?;
                    }
                }
            }
            w.flush()
        };
        write().context(|| format!("cannot write `{}`", args.output.display()))?;
    }
    bar.finish_and_clear();
    finish_outputs(out, truth)?;
    let duration = data.times.last().copied().unwrap_or(0.0);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Simulated a continuous session of plan {} with seed {}: {} dwells, {} samples at {} Hz over {duration:.1} s written to {}",
        sim.plan.name(),
        sim.seed,
        data.dwells.len(),
        data.times.len(),
        args.rate,
        args.output.display()
    );
    if let Some(a) = &adc {
        let _ = writeln!(
            s,
            "Readings in whole ADC counts: counts = [{}, {}, {}] + {} · reading / g",
            a.offset[0], a.offset[1], a.offset[2], a.counts_per_g
        );
    }
    if let Some(path) = &args.truth {
        let _ = writeln!(s, "Truth written to {}", path.display());
    }
    s.push_str(&truth_table(&data.truth));
    let _ = writeln!(
        s,
        "Inspect with:   accalib segments {} --plan {}{}",
        args.output.display(),
        args.plan,
        if adc.is_some() { " --raw-auto" } else { "" }
    );
    let _ = writeln!(
        s,
        "Calibrate with: accalib calibrate --raw {} --plan {} --g {}{}{}",
        args.output.display(),
        args.plan,
        data.g_assumed,
        if adc.is_some() { " --raw-auto" } else { "" },
        if data.gyro.is_some() {
            " --accel-columns a1,a2,a3 --gyro-columns g1,g2,g3 --gyro-unit rad/s"
        } else {
            ""
        }
    );
    crate::io::print(&s)?;
    Ok(ExitCode::SUCCESS)
}

/// The truth and g' as a small table.
fn truth_table(t: &Truth) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "True gravity g = {}; the g' given with the data is {} (relative error {:.3e})",
        t.g_true,
        t.g_assumed,
        t.g_assumed / t.g_true - 1.0
    );
    let mut tab = Table::new(&[
        ("truth", Align::Left),
        ("1", Align::Right),
        ("2", Align::Right),
        ("3", Align::Right),
    ]);
    let row = |name: &str, v: &[f64; 3]| {
        let mut r = vec![name.to_string()];
        r.extend(v.iter().map(|x| sci(*x, 6)));
        r
    };
    tab.row(row("bias (reading unit)", &t.bias));
    tab.row(row("scale_error", &t.scale_error));
    tab.row(row("skew_rad (12, 13, 23)", &t.skew_rad));
    s.push_str(&tab.render(2));
    s
}
