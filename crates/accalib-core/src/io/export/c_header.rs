//! The C99 header (docs/method.md 9.6, 9.12): `static const` values in double and float, and
//! `static inline` correction and prediction functions for both; no allocation, no library
//! calls, no `#include`. Compiles cleanly with `gcc -std=c99 -Wall -Wextra -Werror` (every
//! constant is used by a function, so none is unused). A gyro with a g-sensitivity gets its
//! matrix `NAME_GYRO_G_SENSITIVITY` and functions that take the corrected specific force.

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

/// The constants and functions of one triad, in one precision. With `g_sensitivity` (the
/// gyro's G, raw units per unit of `force_unit`) the functions take the corrected specific
/// force `f` too: raw = matrix * w + bias + G * f.
#[allow(clippy::too_many_arguments)]
fn triad(
    out: &mut String,
    upper: &str,
    lower: &str,
    m: &FormatModel,
    (input, output, quantity): (&str, &str, &str),
    float: bool,
    what: &str,
    g_sensitivity: Option<(&[[f64; 3]; 3], &str)>,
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
    if let Some((g, force_unit)) = g_sensitivity {
        let gs = format!("{upper}_G_SENSITIVITY{cs}");
        out.push_str(&format!(
            "/* {what}, {ty}: the g-sensitivity G ({input} per {force_unit} of the corrected specific force f, row-major): raw = matrix * w + bias + G * f. */\n"
        ));
        out.push_str(&format!(
            "static const {ty} {gs}[3][3] = {};\n\n",
            matrix(g, lit)
        ));
        let lines = [
            format!(
                "/* Correct one raw reading r ({input}) taken with the corrected specific force f ({force_unit}, from the accelerometer's correction): w = inverse * (r - bias - G * f), the {quantity} in {output}. r and w may be the same array. */"
            ),
            format!(
                "static inline void {lower}_correct{sfx}(const {ty} r[3], const {ty} f[3], {ty} w[3])"
            ),
            "{".to_string(),
            format!(
                "    const {ty} d0 = r[0] - {b}[0] - ({gs}[0][0] * f[0] + {gs}[0][1] * f[1] + {gs}[0][2] * f[2]);"
            ),
            format!(
                "    const {ty} d1 = r[1] - {b}[1] - ({gs}[1][0] * f[0] + {gs}[1][1] * f[1] + {gs}[1][2] * f[2]);"
            ),
            format!(
                "    const {ty} d2 = r[2] - {b}[2] - ({gs}[2][0] * f[0] + {gs}[2][1] * f[1] + {gs}[2][2] * f[2]);"
            ),
            format!("    w[0] = {inv}[0][0] * d0 + {inv}[0][1] * d1 + {inv}[0][2] * d2;"),
            format!("    w[1] = {inv}[1][0] * d0 + {inv}[1][1] * d1 + {inv}[1][2] * d2;"),
            format!("    w[2] = {inv}[2][0] * d0 + {inv}[2][1] * d1 + {inv}[2][2] * d2;"),
            "}".to_string(),
            String::new(),
            format!(
                "/* The raw reading the model predicts for w ({output}) with the corrected specific force f ({force_unit}): r = matrix * w + bias + G * f. w and r may be the same array. */"
            ),
            format!(
                "static inline void {lower}_predict{sfx}(const {ty} w[3], const {ty} f[3], {ty} r[3])"
            ),
            "{".to_string(),
            format!("    const {ty} w0 = w[0];"),
            format!("    const {ty} w1 = w[1];"),
            format!("    const {ty} w2 = w[2];"),
            format!(
                "    r[0] = {mat}[0][0] * w0 + {mat}[0][1] * w1 + {mat}[0][2] * w2 + {b}[0] + {gs}[0][0] * f[0] + {gs}[0][1] * f[1] + {gs}[0][2] * f[2];"
            ),
            format!(
                "    r[1] = {mat}[1][0] * w0 + {mat}[1][1] * w1 + {mat}[1][2] * w2 + {b}[1] + {gs}[1][0] * f[0] + {gs}[1][1] * f[1] + {gs}[1][2] * f[2];"
            ),
            format!(
                "    r[2] = {mat}[2][0] * w0 + {mat}[2][1] * w1 + {mat}[2][2] * w2 + {b}[2] + {gs}[2][0] * f[0] + {gs}[2][1] * f[1] + {gs}[2][2] * f[2];"
            ),
            "}".to_string(),
            String::new(),
        ];
        for l in lines {
            out.push_str(&l);
            out.push('\n');
        }
        return;
    }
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
    for float in [false, true] {
        triad(
            &mut out,
            &upper,
            &lower,
            &ctx.model,
            acc,
            float,
            "Accelerometer",
            None,
        );
    }
    match &ctx.gyro {
        Some(g) => {
            let gl = format!("{lower}_gyro");
            let gu = gl.to_ascii_uppercase();
            let units = (g.input, g.output, "angular rate (accelerometer frame)");
            let force_unit = ctx.model.output.to_string();
            let gs = g.g_sensitivity.as_ref().map(|m| (m, force_unit.as_str()));
            for float in [false, true] {
                triad(&mut out, &gu, &gl, &g.model, units, float, "Gyro", gs);
            }
        }
        None => out.push_str(
            "/* No gyro calibration: the calibration has none (calibrate with --gyro-columns). */\n\n",
        ),
    }
    out.push_str(&format!("#endif /* {guard} */\n"));
    out
}
