//! The C99 header (docs/method.md 9.6): `static const` values in double and float, and
//! `static inline` correction and prediction functions for both; no allocation, no library
//! calls, no `#include`. Compiles cleanly with `gcc -std=c99 -Wall -Wextra -Werror` (every
//! constant is used by a function, so none is unused).

use super::text::{comment_block, f32_text, f64_text};
use super::{Context, Format, FormatModel};

fn c_double(v: f64) -> String {
    f64_text(v)
}

fn c_float(v: f64) -> String {
    format!("{}f", f32_text(v))
}

fn vector(v: &[f64; 3], lit: fn(f64) -> String) -> String {
    format!("{{ {}, {}, {} }}", lit(v[0]), lit(v[1]), lit(v[2]))
}

fn matrix(m: &[[f64; 3]; 3], lit: fn(f64) -> String) -> String {
    format!(
        "{{\n    {},\n    {},\n    {}\n}}",
        vector(&m[0], lit),
        vector(&m[1], lit),
        vector(&m[2], lit)
    )
}

/// The constants and functions of one triad, in one precision.
#[allow(clippy::too_many_arguments)]
fn triad(
    out: &mut String,
    upper: &str,
    lower: &str,
    m: &FormatModel,
    (input, output, quantity): (&str, &str, &str),
    float: bool,
    what: &str,
) {
    let (ty, lit, sfx): (&str, fn(f64) -> String, &str) = if float {
        ("float", c_float, "_f")
    } else {
        ("double", c_double, "")
    };
    let cs = if float { "_F" } else { "" };
    out.push_str(&format!(
        "/* {what}, {ty}: bias ({input}), matrix and its inverse (row-major). */\n"
    ));
    out.push_str(&format!(
        "static const {ty} {upper}_BIAS{cs}[3] = {};\n",
        vector(&m.offset, lit)
    ));
    out.push_str(&format!(
        "static const {ty} {upper}_MATRIX{cs}[3][3] = {};\n",
        matrix(&m.matrix, lit)
    ));
    out.push_str(&format!(
        "static const {ty} {upper}_INVERSE{cs}[3][3] = {};\n\n",
        matrix(&m.inverse, lit)
    ));
    let b = format!("{upper}_BIAS{cs}");
    let inv = format!("{upper}_INVERSE{cs}");
    let mat = format!("{upper}_MATRIX{cs}");
    let lines = [
        format!(
            "/* Correct one raw reading a ({input}): f = inverse * (a - bias), the {quantity} in {output}. a and f may be the same array. */"
        ),
        format!("static inline void {lower}_correct{sfx}(const {ty} a[3], {ty} f[3])"),
        "{".to_string(),
        format!("    const {ty} d0 = a[0] - {b}[0];"),
        format!("    const {ty} d1 = a[1] - {b}[1];"),
        format!("    const {ty} d2 = a[2] - {b}[2];"),
        format!("    f[0] = {inv}[0][0] * d0 + {inv}[0][1] * d1 + {inv}[0][2] * d2;"),
        format!("    f[1] = {inv}[1][0] * d0 + {inv}[1][1] * d1 + {inv}[1][2] * d2;"),
        format!("    f[2] = {inv}[2][0] * d0 + {inv}[2][1] * d1 + {inv}[2][2] * d2;"),
        "}".to_string(),
        String::new(),
        format!(
            "/* The raw reading the model predicts for f ({output}): a = matrix * f + bias. f and a may be the same array. */"
        ),
        format!("static inline void {lower}_predict{sfx}(const {ty} f[3], {ty} a[3])"),
        "{".to_string(),
        format!("    const {ty} f0 = f[0];"),
        format!("    const {ty} f1 = f[1];"),
        format!("    const {ty} f2 = f[2];"),
        format!("    a[0] = {mat}[0][0] * f0 + {mat}[0][1] * f1 + {mat}[0][2] * f2 + {b}[0];"),
        format!("    a[1] = {mat}[1][0] * f0 + {mat}[1][1] * f1 + {mat}[1][2] * f2 + {b}[1];"),
        format!("    a[2] = {mat}[2][0] * f0 + {mat}[2][1] * f1 + {mat}[2][2] * f2 + {b}[2];"),
        "}".to_string(),
        String::new(),
    ];
    for l in lines {
        out.push_str(&l);
        out.push('\n');
    }
}

pub(super) fn write(ctx: &Context<'_>) -> String {
    let lower = ctx.name().to_string();
    let upper = lower.to_ascii_uppercase();
    let mut lines = ctx.header_lines(Format::CHeader);
    lines.push(String::new());
    lines.push(format!(
        "Accelerometer: {lower}_correct(a, f) computes f = {upper}_INVERSE * (a - {upper}_BIAS), a raw reading in {} to the specific force in {}, in the frame of the calibration (Op*, the block frame closest to the sensitive axes); {lower}_correct_f is the same in float.",
        ctx.model.input, ctx.model.output
    ));
    lines.push("C99; no allocation, no library calls, nothing to link.".into());
    let mut out = String::from("/*\n");
    out.push_str(&comment_block(&lines, " * "));
    out.push_str(" */\n");
    let guard = format!("{upper}_ACCALIB_H");
    out.push_str(&format!("#ifndef {guard}\n#define {guard}\n\n"));
    let (i, o) = (ctx.model.input.to_string(), ctx.model.output.to_string());
    let acc = (i.as_str(), o.as_str(), "specific force");
    triad(
        &mut out,
        &upper,
        &lower,
        &ctx.model,
        acc,
        false,
        "Accelerometer",
    );
    triad(
        &mut out,
        &upper,
        &lower,
        &ctx.model,
        acc,
        true,
        "Accelerometer",
    );
    match &ctx.gyro {
        Some(g) => {
            let gl = format!("{lower}_gyro");
            let gu = gl.to_ascii_uppercase();
            let units = (g.input, g.output, "angular rate (accelerometer frame)");
            triad(&mut out, &gu, &gl, &g.model, units, false, "Gyro");
            triad(&mut out, &gu, &gl, &g.model, units, true, "Gyro");
        }
        None => out.push_str(
            "/* No gyro calibration: the calibration has none (calibrate with --gyro-columns). */\n\n",
        ),
    }
    out.push_str(&format!("#endif /* {guard} */\n"));
    out
}
