//! `accalib plan`: a plan's positions with operator instructions (which axes point up, which
//! turn from the previous position, [`accalib_core::Plan::instructions`]) and its guaranteed
//! noise factors: the guaranteed error of each parameter per unit noise bound, for per-axis
//! and for scalar noise (docs/method.md 4.1, [`accalib_core::plan_bounds`]).
//!
//! Entry points: [`PlanArgs`], [`run`].

use crate::error::{Context, Result};
use crate::render::{Align, Format, Table, bound_opt, csv_line, fixed6};
use accalib_core::io::read_plan;
use accalib_core::{Param, Plan, PlanBudget, plan_bounds};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Show a plan: its positions with operator instructions and its guaranteed noise factors.
///
/// A noise factor is the guaranteed error of a parameter divided by the noise bound δ̄ (both in
/// units of g'; rounded up): "per-axis" when each accelerometer's noise is bounded by δ̄,
/// "scalar" when the noise of each norm measurement is. The CSV output is itself a plan file
/// (header `n1,n2,n3`); its summary lines are `#` comments. The plan is given as the argument
/// or, as for `bound`, with --plan.
#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// A built-in plan (optimal18, six, twelve, fourteen) or a plan file (CSV with the header
    /// `n1,n2,n3`, or JSON `{"directions": [[n1, n2, n3], ...]}`) [default: optimal18].
    #[arg(value_name = "NAME|FILE")]
    pub plan: Option<String>,

    /// The plan, as `bound --plan` takes it (instead of the argument).
    #[arg(long = "plan", value_name = "NAME|FILE", conflicts_with = "plan")]
    pub plan_flag: Option<String>,

    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,

    /// Write the output here (whole or not at all; never over the plan file) instead of
    /// printing it.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,

    #[command(flatten)]
    pub force: crate::io::ForceArg,
}

impl PlanArgs {
    /// The plan asked for: --plan, the argument, or optimal18.
    fn plan_name(&self) -> &str {
        self.plan_flag
            .as_deref()
            .or(self.plan.as_deref())
            .unwrap_or(Plan::NAMES[0])
    }
}

/// One position of a plan, as printed.
#[derive(Debug, Serialize)]
struct PositionOut {
    position: usize,
    direction: [f64; 3],
    instruction: String,
}

/// The plan as printed by `--format json`.
#[derive(Debug, Serialize)]
struct PlanOut {
    plan: String,
    positions: Vec<PositionOut>,
    identified: Vec<&'static str>,
    noise_factors: BTreeMap<&'static str, BTreeMap<&'static str, Option<f64>>>,
}

fn strip_position_prefix(position: usize, text: &str) -> String {
    let prefix = format!("position {position}: ");
    text.strip_prefix(&prefix).unwrap_or(text).to_string()
}

/// Run `accalib plan`.
pub fn run(args: &PlanArgs) -> Result<ExitCode> {
    let name = args.plan_name();
    let guard = crate::io::guard(crate::io::file_input(Some(name)), args.force);
    if let Some(out) = &args.output {
        crate::io::check_outputs(&guard, &[out])?;
    }
    let plan = read_plan(name).context(|| format!("cannot use the plan `{name}`"))?;
    let what = || format!("cannot compute the noise factors of plan `{}`", plan.name());
    let per_axis = plan_bounds(&plan, None, &PlanBudget::per_axis(1.0)).context(what)?;
    let scalar = plan_bounds(&plan, None, &PlanBudget::scalar(1.0)).context(what)?;
    let none = [None; accalib_core::PARAM_COUNT];
    let fa = per_axis.factors().unwrap_or(none);
    let fs = scalar.factors().unwrap_or(none);
    let positions: Vec<PositionOut> = plan
        .directions()
        .iter()
        .zip(plan.instructions())
        .enumerate()
        .map(|(s, (n, text))| PositionOut {
            position: s + 1,
            direction: *n,
            instruction: strip_position_prefix(s + 1, &text),
        })
        .collect();
    let identified: Vec<&'static str> = plan.identified_params().iter().map(|p| p.name()).collect();
    let text = match args.format {
        Format::Json => {
            let mut factors = BTreeMap::new();
            for (key, f) in [("per_axis", &fa), ("scalar", &fs)] {
                let m: BTreeMap<&'static str, Option<f64>> = Param::ALL
                    .iter()
                    .map(|p| (p.name(), f[p.index()]))
                    .collect();
                factors.insert(key, m);
            }
            let out = PlanOut {
                plan: plan.name().to_string(),
                positions,
                identified,
                noise_factors: factors,
            };
            let mut s = serde_json::to_string_pretty(&out)
                .map_err(|e| crate::error::CliError::Input(e.to_string()))?;
            s.push('\n');
            s
        }
        Format::Csv => {
            let mut s = String::new();
            let _ = writeln!(
                s,
                "# plan {}: {} positions; identifies {}",
                plan.name(),
                plan.len(),
                identified.join(" ")
            );
            let _ = writeln!(
                s,
                "# guaranteed noise factor (guaranteed error / noise bound), per-axis and scalar noise:"
            );
            for p in Param::ALL {
                let _ = writeln!(
                    s,
                    "# {} {} {}",
                    p.name(),
                    bound_opt(fa[p.index()], 6, "not-identified"),
                    bound_opt(fs[p.index()], 6, "not-identified")
                );
            }
            s.push_str(&csv_line(&[
                "position".into(),
                "n1".into(),
                "n2".into(),
                "n3".into(),
                "instruction".into(),
            ]));
            for p in &positions {
                s.push_str(&csv_line(&[
                    p.position.to_string(),
                    fixed6(p.direction[0]),
                    fixed6(p.direction[1]),
                    fixed6(p.direction[2]),
                    p.instruction.clone(),
                ]));
            }
            s
        }
        Format::Table => {
            let mut s = String::new();
            let _ = writeln!(
                s,
                "Plan {}: {} positions; identifies {} of {} parameters ({})",
                plan.name(),
                plan.len(),
                identified.len(),
                accalib_core::PARAM_COUNT,
                identified.join(", ")
            );
            let _ = writeln!(
                s,
                "  directions: the specific force (pointing up) in stand coordinates; turns: about the block's own axes, right-hand rule (+90° about +p3 turns p1 towards p2)"
            );
            let mut t = Table::new(&[
                ("position", Align::Right),
                ("n1", Align::Right),
                ("n2", Align::Right),
                ("n3", Align::Right),
                ("operator instruction", Align::Left),
            ]);
            for p in &positions {
                t.row(vec![
                    p.position.to_string(),
                    fixed6(p.direction[0]),
                    fixed6(p.direction[1]),
                    fixed6(p.direction[2]),
                    p.instruction.clone(),
                ]);
            }
            s.push_str(&t.render(2));
            let _ = writeln!(
                s,
                "\nGuaranteed noise factors (guaranteed error / noise bound δ̄, both in g')"
            );
            let mut t = Table::new(&[
                ("parameter", Align::Left),
                ("per-axis noise", Align::Right),
                ("scalar noise", Align::Right),
            ]);
            for p in Param::ALL {
                t.row(vec![
                    p.name().into(),
                    bound_opt(fa[p.index()], 4, "not identified"),
                    bound_opt(fs[p.index()], 4, "not identified"),
                ]);
            }
            s.push_str(&t.render(2));
            s
        }
    };
    match &args.output {
        Some(path) => {
            crate::io::write_file(path, text.as_bytes(), &guard, "the plan")?;
            crate::io::print(&format!(
                "plan {} written to {}\n",
                plan.name(),
                path.display()
            ))?;
        }
        None => crate::io::print(&text)?,
    }
    Ok(ExitCode::SUCCESS)
}
