//! `accalib design`: the plan of N positions that minimises the guaranteed bound over the
//! orientations a stand can reach ([`accalib_core::design_plan`], docs/method.md 11), with its
//! certificate (the designed bound, the best built-in plan the stand reaches, a lower bound for
//! any N-position plan from the set, the D-optimal plan from the same candidates), operator
//! instructions in the stand's coordinates, and the plan file that `calibrate --plan` and
//! `bound --plan` read.
//!
//! Entry points: [`DesignArgs`], [`run`].

use crate::bound::NoiseModel;
use crate::error::{CliError, Context, Result};
use crate::render::{Align, Format, Table, bound_opt, fixed6};
use accalib_core::design::{Design, DesignOptions, Objective, Reachable, design_plan};
use accalib_core::{PARAM_COUNT, Param};
use accalib_report::number::{Notation, Rounding, format as number};
use std::path::PathBuf;
use std::process::ExitCode;

/// Design a plan for your stand: the N positions, among the orientations the fixture can
/// reach, that minimise the guaranteed error bound, with a certificate of how close to optimal
/// they are.
///
/// Reachable sets (--reachable): `sphere[:STEP_DEG]` (every direction on a 15° grid);
/// `cone:THETA_DEG[,STEP_DEG]` (at most θ from level, n3 ≥ cos θ: a vehicle that cannot be
/// inverted); `gimbal:LIMIT_DEG,STEP_DEG` (two axes, outer α and inner β within ±LIMIT in steps
/// of STEP, n = (sin β, −sin α cos β, cos α cos β)); `turntable:STEP_DEG[,p1,p2,p3]` (a
/// horizontal table axis, the block mounted with the listed axes along it; all three when none
/// is listed); `cube-bench` (the 6 faces and 12 edges of a cube laid on a bench); a built-in
/// plan's name or a plan file (CSV with the header `n1,n2,n3`) listing candidate directions.
///
/// The bounds are guaranteed errors per unit noise bound (the factors of `accalib bound`)
/// unless --noise is given. The plan file (-o) starts with the certificate in `#` lines; run it
/// with `calibrate --plan FILE --estimator minimax`, whose guarantee is the designed bound.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// The orientations the stand can reach (see above).
    #[arg(long, value_name = "SPEC")]
    pub reachable: String,

    /// The number of positions N (at least 9).
    #[arg(short = 'n', long = "positions", value_name = "N")]
    pub positions: usize,

    /// What to minimise: `worst` (the largest of the nine guaranteed errors), `sum`,
    /// `weighted:C1,...,C9` (weights in the order bias_1..3, scale_error_1..3, skew_12, skew_13,
    /// skew_23) or `force` (the corrected specific force, every component and direction).
    #[arg(long, value_name = "OBJECTIVE", default_value = "worst", value_parser = objective)]
    pub objective: Objective,

    /// The noise bound δ̄, in units of g': one number, or three separated by commas (per axis;
    /// with `--noise-model per-axis` only). Default 1: the bounds are noise factors.
    #[arg(long, value_name = "D|D1,D2,D3", value_parser = crate::args::per_axis_noise)]
    pub noise: Option<accalib_core::PerAxis>,

    /// How the noise bound applies.
    #[arg(long, value_enum, default_value_t = NoiseModel::PerAxis)]
    pub noise_model: NoiseModel,

    /// Bound ε̄ on the relative error of g' (adds ε̄ to every scale-error bound).
    #[arg(long, value_name = "E", default_value_t = DesignOptions::default().g_error, value_parser = crate::args::non_negative)]
    pub g_error: f64,

    /// The stand's orientation error ν̄ in rad: a rough stand adds √3 ν̄ (b + 2a‖n‖₁) to the
    /// noise bound of each position (docs/method.md 11.5).
    #[arg(long, value_name = "RAD", default_value_t = DesignOptions::default().stand_error, value_parser = crate::args::non_negative)]
    pub stand_error: f64,

    /// The prior bound a on the entries of the matrix X that the stand error multiplies.
    #[arg(long, value_name = "A", default_value_t = DesignOptions::default().prior_bound, value_parser = crate::args::non_negative)]
    pub prior_bound: f64,

    /// The prior bound b on the normalised biases that the stand error multiplies.
    #[arg(long, value_name = "B", default_value_t = DesignOptions::default().bias_bound, value_parser = crate::args::non_negative)]
    pub bias_bound: f64,

    /// Write the plan file here (CSV with the header `position,n1,n2,n3,instruction` after the
    /// certificate in `#` lines), whole or not at all.
    #[arg(short = 'o', long, value_name = "PLAN.csv")]
    pub output: Option<PathBuf>,

    /// Output format on stdout (CSV: the plan file itself; JSON: the design and its whole
    /// certificate).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

fn objective(s: &str) -> std::result::Result<Objective, String> {
    Objective::parse(s).map_err(|e| e.to_string())
}

/// Run `accalib design`.
pub fn run(args: &DesignArgs) -> Result<ExitCode> {
    let reachable = Reachable::parse(&args.reachable)
        .context(|| format!("cannot use the reachable set `{}`", args.reachable))?;
    let mut options = DesignOptions::default()
        .objective(args.objective.clone())
        .scalar_noise(args.noise_model == NoiseModel::Scalar)
        .g_error(args.g_error)
        .stand_error(args.stand_error)
        .prior_bound(args.prior_bound)
        .bias_bound(args.bias_bound);
    if let Some(noise) = args.noise {
        options = options.noise(noise);
    }
    let design = design_plan(&reachable, args.positions, &options).context(|| {
        format!(
            "cannot design {} positions from `{}`",
            args.positions, args.reachable
        )
    })?;
    if let Some(path) = &args.output {
        design
            .write_plan_file(path)
            .context(|| format!("cannot write the plan file `{}`", path.display()))?;
    }
    let text = match args.format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&design)
                .map_err(|e| CliError::Input(e.to_string()))?;
            s.push('\n');
            s
        }
        Format::Csv => design.plan_file_text(),
        Format::Table => render_table(&design),
    };
    crate::io::print(&text)?;
    Ok(ExitCode::SUCCESS)
}

fn render_table(d: &Design) -> String {
    let mut s = String::new();
    let lines = d.summary_lines();
    // The last line (the designed bounds) is the first column of the table below.
    for (i, l) in lines.iter().take(lines.len().saturating_sub(1)).enumerate() {
        s.push_str(if i == 0 { "" } else { "  " });
        s.push_str(l);
        s.push('\n');
    }
    s.push('\n');
    let mut t = Table::new(&[
        ("position", Align::Right),
        ("n1", Align::Right),
        ("n2", Align::Right),
        ("n3", Align::Right),
        ("operator instruction", Align::Left),
    ]);
    for p in &d.positions {
        t.row(vec![
            p.position.to_string(),
            fixed6(p.direction[0]),
            fixed6(p.direction[1]),
            fixed6(p.direction[2]),
            p.instruction.clone(),
        ]);
    }
    s.push_str(&t.render(2));
    s.push_str("\nGuaranteed errors (per unit noise bound unless --noise was given)\n");
    let best = d
        .best_named
        .as_ref()
        .and_then(|n| d.named.iter().find(|c| &c.name == n));
    let best_head = best.map_or("best built-in".to_string(), |c| c.name.clone());
    let mut t = Table::new(&[
        ("parameter", Align::Left),
        ("designed", Align::Right),
        ("every candidate", Align::Right),
        (best_head.as_str(), Align::Right),
        ("D-optimal", Align::Right),
    ]);
    for j in 0..PARAM_COUNT {
        t.row(vec![
            Param::ALL[j].name().to_string(),
            bound_opt(Some(d.bounds[j]), 4, "-"),
            // A lower bound rounds down: never printed above what it stands for.
            number(
                d.lower_bound.all_candidates[j],
                Notation::Scientific,
                4,
                Rounding::Down,
            ),
            best.map_or("-".into(), |c| bound_opt(c.bounds[j], 4, "not identified")),
            bound_opt(d.d_optimal.bounds[j], 4, "not identified"),
        ]);
    }
    s.push_str(&t.render(2));
    s
}
