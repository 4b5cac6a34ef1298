//! `accalib bound`: evaluate a plan under a noise bound: the guaranteed error of every
//! parameter's optimal linear estimate, the LP of docs/method.md (4.1), (4.2) solved by
//! [`accalib_core::plan_bounds`], with the optimal weights on request.
//!
//! Entry points: [`BoundArgs`], [`run`].

use crate::error::{CliError, Context, Result};
use crate::render::{Align, Format, Table, bound_opt, csv_line, sci, short};
use accalib_core::io::read_plan;
use accalib_core::{Param, PlanBounds, PlanBudget, plan_bounds};
use std::fmt::Write as _;
use std::process::ExitCode;

/// How the noise bound applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NoiseModel {
    /// Each accelerometer's noise in a position mean is at most δ̄ (position s then gets
    /// δ̄‖n_s‖₁ on its norm measurement).
    PerAxis,
    /// The noise of each position's norm measurement is at most δ̄.
    Scalar,
}

/// Evaluate a plan: the guaranteed error of every parameter under a noise bound.
///
/// Biases are in units of g' (give --g to see them in the reading unit too), scale errors are
/// dimensionless, skew angles in rad. Parameters the plan does not identify are marked so.
#[derive(Debug, clap::Args)]
pub struct BoundArgs {
    /// A built-in plan (optimal18, six, twelve, fourteen) or a plan file (CSV with the header
    /// `n1,n2,n3`, or JSON `{"directions": [[n1, n2, n3], ...]}`).
    #[arg(long, value_name = "NAME|FILE")]
    pub plan: String,

    /// The noise bound δ̄, in units of g': one number, or three separated by commas (per axis,
    /// `1e-5,3e-5,1e-4`; with `--noise-model per-axis` only).
    #[arg(long, value_name = "D|D1,D2,D3", value_parser = crate::args::per_axis_noise)]
    pub noise: accalib_core::PerAxis,

    /// How the noise bound applies.
    #[arg(long, value_enum, default_value_t = NoiseModel::PerAxis)]
    pub noise_model: NoiseModel,

    /// Bound ε̄ on the relative error of g', |g' − g|/g' (a systematic error common to all
    /// positions).
    #[arg(long, value_name = "E", default_value_t = PlanBudget::per_axis(1.0).g_error, value_parser = crate::args::non_negative)]
    pub g_error: f64,

    /// g' in the reading unit: also show the bias bounds in the reading unit.
    #[arg(long, value_name = "VALUE", value_parser = crate::args::positive)]
    pub g: Option<f64>,

    /// Also show the optimal weights of each parameter's estimate, one per position.
    #[arg(long)]
    pub weights: bool,

    /// Output format (JSON holds everything: bounds, weights, certificates, solver status).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

fn status_text(b: &accalib_core::guarantee::plan_bounds::ParamBound) -> String {
    b.status
        .as_ref()
        .map_or_else(|| "-".to_string(), |s| format!("{s:?}"))
}

/// The guaranteed noise factors: bound / δ̄, relative to the largest of differing per-axis
/// bounds (the core's [`PlanBounds::factors_relative_to`]).
fn factors(bounds: &PlanBounds, args: &BoundArgs) -> [Option<f64>; 9] {
    bounds
        .factors()
        .unwrap_or_else(|| bounds.factors_relative_to(args.noise.max()))
}

/// Run `accalib bound`.
pub fn run(args: &BoundArgs) -> Result<ExitCode> {
    let plan = read_plan(&args.plan).context(|| format!("cannot use the plan `{}`", args.plan))?;
    let d = args.noise.0;
    let equal = d.iter().all(|v| *v == d[0]);
    let mut budget = match (args.noise_model, equal) {
        (NoiseModel::PerAxis, _) => PlanBudget::per_axis_values(&plan, d),
        (NoiseModel::Scalar, true) => PlanBudget::scalar(d[0]),
        (NoiseModel::Scalar, false) => {
            return Err(CliError::Input(
                "a scalar noise bound applies to the norm measurement of every position: give one value, or use --noise-model per-axis for three".into(),
            ));
        }
    };
    budget.g_error = args.g_error;
    let bounds = plan_bounds(&plan, None, &budget)
        .context(|| format!("cannot evaluate plan `{}`", plan.name()))?;
    let text = match args.format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&bounds)
                .map_err(|e| CliError::Input(e.to_string()))?;
            s.push('\n');
            s
        }
        Format::Csv => render_csv(&bounds, args),
        Format::Table => render_table(&bounds, args, plan.len()),
    };
    crate::io::print(&text)?;
    Ok(ExitCode::SUCCESS)
}

fn render_csv(bounds: &PlanBounds, args: &BoundArgs) -> String {
    let f = factors(bounds, args);
    let n = bounds.params.first().map_or(0, |p| p.weights.len());
    let mut header = vec![
        "parameter".to_string(),
        "guaranteed_error".into(),
        "factor".into(),
    ];
    if args.g.is_some() {
        header.push("guaranteed_error_reading_unit".into());
    }
    header.push("status".into());
    if args.weights {
        header.extend((1..=n).map(|s| format!("w{s}")));
    }
    let mut s = csv_line(&header);
    for b in &bounds.params {
        let mut row = vec![
            b.param.name().to_string(),
            bound_opt(b.bound, 9, ""),
            bound_opt(f[b.param.index()], 9, ""),
        ];
        if let Some(g) = args.g {
            row.push(if b.param.index() < 3 {
                bound_opt(b.bound.map(|v| v * g), 9, "")
            } else {
                String::new()
            });
        }
        row.push(status_text(b));
        if args.weights {
            row.extend(b.weights.iter().map(|w| format!("{w}")));
        }
        s.push_str(&csv_line(&row));
    }
    s
}

fn render_table(bounds: &PlanBounds, args: &BoundArgs, positions: usize) -> String {
    let f = factors(bounds, args);
    let mut s = String::new();
    let n = args.noise.0;
    let noise_text = if n.iter().all(|v| *v == n[0]) {
        short(n[0])
    } else {
        format!(
            "{}, {}, {} (axes 1, 2, 3; factors relative to the largest)",
            short(n[0]),
            short(n[1]),
            short(n[2])
        )
    };
    let _ = writeln!(
        s,
        "Plan {} ({positions} positions): guaranteed errors for {} noise δ̄ = {noise_text} g', ε̄g = {}",
        bounds.plan,
        match args.noise_model {
            NoiseModel::PerAxis => "per-axis",
            NoiseModel::Scalar => "scalar",
        },
        short(bounds.budget.g_error)
    );
    let mut cols = vec![
        ("parameter", Align::Left),
        ("guaranteed error", Align::Right),
        ("unit", Align::Left),
        ("factor (/δ̄)", Align::Right),
    ];
    if args.g.is_some() {
        cols.push(("in reading unit", Align::Right));
    }
    cols.push(("LP status", Align::Left));
    let mut t = Table::new(&cols);
    for b in &bounds.params {
        let unit = match b.param.index() {
            0..=2 => "g'",
            3..=5 => "1",
            _ => "rad",
        };
        let mut row = vec![
            b.param.name().to_string(),
            bound_opt(b.bound, 4, "not identified"),
            unit.into(),
            bound_opt(f[b.param.index()], 4, "-"),
        ];
        if let Some(g) = args.g {
            row.push(if b.param.index() < 3 {
                bound_opt(b.bound.map(|v| v * g), 4, "-")
            } else {
                String::new()
            });
        }
        row.push(status_text(b));
        t.row(row);
    }
    s.push_str(&t.render(2));
    if args.weights {
        let _ = writeln!(
            s,
            "\nOptimal weights l (estimate = Σ l_s z_s over the positions s)"
        );
        let mut cols: Vec<(String, Align)> = vec![("position".into(), Align::Right)];
        cols.extend(
            Param::ALL
                .iter()
                .map(|p| (p.name().to_string(), Align::Right)),
        );
        let refs: Vec<(&str, Align)> = cols.iter().map(|(h, a)| (h.as_str(), *a)).collect();
        let mut t = Table::new(&refs);
        for sidx in 0..positions {
            let mut row = vec![(sidx + 1).to_string()];
            for b in &bounds.params {
                row.push(if b.bound.is_some() {
                    let w = b.weights.get(sidx).copied().unwrap_or(0.0);
                    if w == 0.0 { "0".into() } else { sci(w, 3) }
                } else {
                    "-".into()
                });
            }
            t.row(row);
        }
        s.push_str(&t.render(2));
    }
    s
}
