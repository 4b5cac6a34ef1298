//! The Rust export (docs/method.md 9.7, 9.12): `const` values of [`accalib_model::TriadModel`]
//! in f64 and f32, built with [`accalib_model::TriadModel::from_parts`] from the bias, the
//! matrix and its inverse, ready to paste into a crate that depends on `accalib-model`
//! (`no_std`); the gyro as an [`accalib_model::GyroModel`] with its g-sensitivity (when the
//! calibration estimated one). `TriadModel::check` and `GyroModel::check` verify a pasted value.

use super::text::{comment_block, f32_text, f64_text};
use super::{Context, Format, FormatModel, GyroFormat};

fn vector(v: &[f64; 3], lit: fn(f64) -> String) -> String {
    format!("[{}, {}, {}]", lit(v[0]), lit(v[1]), lit(v[2]))
}

fn matrix(m: &[[f64; 3]; 3], lit: fn(f64) -> String) -> String {
    format!(
        "[\n        {},\n        {},\n        {},\n    ]",
        vector(&m[0], lit),
        vector(&m[1], lit),
        vector(&m[2], lit)
    )
}

fn constant(out: &mut String, name: &str, m: &FormatModel, units: (&str, &str, &str), what: &str) {
    let (input, output, quantity) = units;
    for (ty, suffix, lit) in [
        ("f64", "", f64_text as fn(f64) -> String),
        ("f32", "_F32", f32_text as fn(f64) -> String),
    ] {
        out.push_str(&format!(
            "/// {what} ({ty}): `{name}{suffix}.correct(a)` = inverse · (a − bias), a raw reading in {input} to the {quantity} in {output}.\n"
        ));
        out.push_str(&format!(
            "pub const {name}{suffix}: accalib_model::TriadModel<{ty}> = accalib_model::TriadModel::from_parts(\n    {},\n    {},\n    {},\n);\n\n",
            vector(&m.offset, lit),
            matrix(&m.matrix, lit),
            matrix(&m.inverse, lit)
        ));
    }
}

/// The gyro as `accalib_model::GyroModel` consts (f64, f32): raw = matrix · ω + bias +
/// g_sensitivity · f, f the accelerometer's corrected output in `force_unit`.
fn gyro_constant(out: &mut String, name: &str, g: &GyroFormat, force_unit: &str) {
    let m = &g.model;
    for (ty, suffix, lit) in [
        ("f64", "", f64_text as fn(f64) -> String),
        ("f32", "_F32", f32_text as fn(f64) -> String),
    ] {
        let gs = match &g.g_sensitivity {
            Some(s) => format!("Some({})", matrix(s, lit)),
            None => "None".to_string(),
        };
        out.push_str(&format!(
            "/// The gyro calibration ({ty}): `{name}{suffix}.correct(r, f)` = inverse · (r − bias − g_sensitivity · f), a raw reading in {} to the angular rate (accelerometer frame) in {}, f the accelerometer's corrected output in {force_unit}{}.\n",
            g.input,
            g.output,
            if g.g_sensitivity.is_some() {
                ""
            } else {
                " (no g-sensitivity was estimated: f is not used)"
            }
        ));
        out.push_str(&format!(
            "pub const {name}{suffix}: accalib_model::GyroModel<{ty}> = accalib_model::GyroModel::from_parts(\n    {},\n    {},\n    {},\n    {gs},\n);\n\n",
            vector(&m.offset, lit),
            matrix(&m.matrix, lit),
            matrix(&m.inverse, lit)
        ));
    }
}

pub(super) fn write(ctx: &Context<'_>) -> String {
    let name = ctx.name().to_ascii_uppercase();
    let mut lines = ctx.header_lines(Format::Rust);
    lines.push(String::new());
    lines.push(format!(
        "`{name}` (f64) and `{name}_F32` (f32): TriadModel::from_parts(bias, matrix, inverse); the corrected readings are in the frame of the calibration (Op*, the block frame closest to the sensitive axes). Paste into a crate that depends on accalib-model (no_std); `{name}.check(1e-12)` verifies the pasted value."
    ));
    let mut out = comment_block(&lines, "// ");
    out.push('\n');
    let (i, o) = (ctx.model.input.to_string(), ctx.model.output.to_string());
    constant(
        &mut out,
        &name,
        &ctx.model,
        (&i, &o, "specific force"),
        "The accelerometer calibration",
    );
    match &ctx.gyro {
        Some(g) => gyro_constant(
            &mut out,
            &format!("{name}_GYRO"),
            g,
            &ctx.model.output.to_string(),
        ),
        None => out.push_str(
            "// No gyro calibration: the calibration has none (calibrate with --gyro-columns).\n",
        ),
    }
    out
}
