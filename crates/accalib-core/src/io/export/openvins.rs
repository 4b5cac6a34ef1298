//! The IMU intrinsics YAML of OpenVINS and Kalibr-style stacks (docs/method.md 9.11): under
//! `imu0`, `Ta` and `R_IMUtoACC` for the accelerometer, `Tw`, `R_IMUtoGYRO` and `Tg` for the
//! gyro, `model` `kalibr` (the default; `calibrated` is the same) or `rpng`.
//!
//! OpenVINS reads Da = Ta⁻¹ and keeps only its lower triangle (`kalibr`) or its upper triangle
//! (`rpng`), takes R_ACCtoIMU = R_IMUtoACCᵀ, and corrects a = R_ACCtoIMU · Da · (a_m − b_a)
//! (`VioManagerOptions::print_and_load_state`, `Propagator`): the file holds the *inverse*
//! factors of the correction. accalib writes M⁻¹ = R L (L lower triangular with a positive
//! diagonal, R a rotation), Ta = L⁻¹, R_IMUtoACC = Rᵀ. OpenVINS estimates the bias b_a online
//! and reads none from this file: accalib's bias goes into the key `accalib_accelerometer_bias`,
//! which OpenVINS ignores and `accalib import` reads. The noise densities, topic and rate
//! are not accalib's to know: the keys are meant to be merged into the user's
//! `kalibr_imu_chain.yaml`.

use super::text::{comment_block, f64_text, list3};
use super::yaml::{Node, parse};
use super::{AccelUnit, Context, Format, Read};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// The key holding accalib's accelerometer bias (m/s²) in an OpenVINS export.
pub const OPENVINS_BIAS_KEY: &str = "accalib_accelerometer_bias";

/// The key of accalib's gyro bias (rad/s) in an OpenVINS file, which OpenVINS does not read
/// (it estimates the gyro bias online).
pub const OPENVINS_GYRO_BIAS_KEY: &str = "accalib_gyro_bias";

/// M⁻¹ = R L: Gram–Schmidt on the columns from the last (twice, for orthogonality to rounding).
fn rotation_times_lower(a: &Matrix3<f64>) -> Option<(Matrix3<f64>, Matrix3<f64>)> {
    let mut r = Matrix3::zeros();
    let mut l = Matrix3::zeros();
    for j in (0..3).rev() {
        let mut v: Vector3<f64> = a.column(j).into();
        for _ in 0..2 {
            for k in j + 1..3 {
                let rk: Vector3<f64> = r.column(k).into();
                let c = rk.dot(&v);
                l[(k, j)] += c;
                v -= rk * c;
            }
        }
        let n = v.norm();
        if !(n > 0.0) {
            return None;
        }
        l[(j, j)] = n;
        r.set_column(j, &(v / n));
    }
    (r.determinant() > 0.0).then_some((r, l))
}

fn yaml_matrix(m: &Matrix3<f64>) -> String {
    (0..3)
        .map(|i| {
            format!(
                "    - [{}, {}, {}]\n",
                f64_text(m[(i, 0)]),
                f64_text(m[(i, 1)]),
                f64_text(m[(i, 2)])
            )
        })
        .collect()
}

pub(super) fn write(ctx: &mut Context<'_>) -> Result<String> {
    let m = &ctx.model;
    let inv = Matrix3::from_fn(|i, j| m.inverse[i][j]);
    let (r, l) = rotation_times_lower(&inv).ok_or_else(|| Error::NotRepresentable {
        format: "openvins".into(),
        message: "the calibration's matrix has no factorisation into a rotation and a triangular matrix with a positive diagonal (it reflects an axis); the calibration file is corrupted".into(),
    })?;
    let ta = l.try_inverse().ok_or_else(|| Error::NotRepresentable {
        format: "openvins".into(),
        message: "the triangular factor is singular; the calibration file is corrupted".into(),
    })?;
    let ta = Matrix3::from_fn(|i, j| if j > i { 0.0 } else { ta[(i, j)] });
    ctx.notes.push(format!(
        "OpenVINS estimates the accelerometer bias online and reads none from this file: accalib's bias is in `{OPENVINS_BIAS_KEY}` (m/s^2), which OpenVINS ignores; subtract it from the readings before OpenVINS if you want it applied"
    ));
    let mut lines = ctx.header_lines(Format::Openvins);
    lines.push(String::new());
    lines.push("OpenVINS corrects a = R_ACCtoIMU * Da * (a_m - b_a) with Da = inv(Ta) (its lower triangle, model kalibr) and R_ACCtoIMU = R_IMUtoACC^T, a_m in m/s^2.".into());
    lines.push("Merge the keys under imu0 into the imu0 section of your kalibr_imu_chain.yaml; keep its noise densities, rostopic, time_offset and update_rate.".into());
    let mut out = String::from("%YAML:1.0\n");
    out.push_str(&comment_block(&lines, "# "));
    out.push_str("imu0:\n  model: \"kalibr\"\n");
    out.push_str("  Ta:\n");
    out.push_str(&yaml_matrix(&ta));
    out.push_str("  R_IMUtoACC:\n");
    out.push_str(&yaml_matrix(&r.transpose()));
    let gyro = ctx.gyro;
    match &gyro {
        Some(g) => {
            let ginv = Matrix3::from_fn(|i, j| g.model.inverse[i][j]);
            let (gr, gl) = rotation_times_lower(&ginv).ok_or_else(|| Error::NotRepresentable {
                format: "openvins".into(),
                message: "the gyro matrix has no rotation-triangular factorisation".into(),
            })?;
            let tw = gl.try_inverse().ok_or_else(|| Error::NotRepresentable {
                format: "openvins".into(),
                message:
                    "the gyro's triangular factor is singular; the calibration file is corrupted"
                        .into(),
            })?;
            // Lower triangular, so that its inverse is exactly the triangle OpenVINS keeps.
            let tw = Matrix3::from_fn(|i, j| if j > i { 0.0 } else { tw[(i, j)] });
            out.push_str("  Tw:\n");
            out.push_str(&yaml_matrix(&tw));
            out.push_str("  R_IMUtoGYRO:\n");
            out.push_str(&yaml_matrix(&gr.transpose()));
        }
        None => {
            out.push_str("  # no gyro calibration: the identity gyro model\n  Tw:\n");
            out.push_str(&yaml_matrix(&Matrix3::identity()));
            out.push_str("  R_IMUtoGYRO:\n");
            out.push_str(&yaml_matrix(&Matrix3::identity()));
        }
    }
    out.push_str("  Tg:\n");
    let tg = gyro
        .and_then(|g| g.g_sensitivity)
        .map_or_else(Matrix3::zeros, |t| Matrix3::from_fn(|i, j| t[i][j]));
    out.push_str(&yaml_matrix(&tg));
    if let Some(g) = &gyro {
        out.push_str(&format!(
            "  {OPENVINS_GYRO_BIAS_KEY}: {}  # rad/s, not read by OpenVINS\n",
            list3(&g.model.offset)
        ));
    }
    out.push_str(&format!(
        "  {OPENVINS_BIAS_KEY}: {}  # m/s^2, not read by OpenVINS\n",
        list3(&m.offset)
    ));
    Ok(out)
}

pub(super) fn read(text: &str, label: &str) -> Result<Read> {
    let root = parse(text, label)?;
    let imu = match root.get("imu0") {
        Some(n) => n,
        None if root.get("Ta").is_some() => &root,
        None => {
            return Err(Error::Parse {
                path: label.to_string(),
                line: None,
                column: None,
                message: "no `imu0` section with `Ta`: not an OpenVINS / Kalibr IMU file".into(),
            });
        }
    };
    let ta = imu
        .get("Ta")
        .ok_or_else(|| Error::Parse {
            path: label.to_string(),
            line: Some(imu.line()),
            column: None,
            message: "`imu0` has no `Ta`: the file holds no accelerometer intrinsics to import"
                .into(),
        })?
        .matrix3("Ta", label)?;
    let r_imu_to_acc = match imu.get("R_IMUtoACC") {
        Some(n) => n.matrix3("R_IMUtoACC", label)?,
        None => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let lower = match imu.get("model").and_then(Node::as_str) {
        None | Some("kalibr" | "calibrated") => true,
        Some("rpng") => false,
        Some(other) => {
            return Err(Error::Parse {
                path: label.to_string(),
                line: imu.get("model").map(Node::line),
                column: None,
                message: format!("model `{other}`: OpenVINS knows kalibr, calibrated and rpng"),
            });
        }
    };
    let ta = Matrix3::from_fn(|i, j| ta[i][j]);
    let r = Matrix3::from_fn(|i, j| r_imu_to_acc[i][j]);
    let off_rotation = (r.transpose() * r - Matrix3::identity()).abs().max();
    if !(off_rotation <= 1e-6) || !(r.determinant() > 0.0) {
        return Err(Error::Parse {
            path: label.to_string(),
            line: imu.get("R_IMUtoACC").map(Node::line),
            column: None,
            message: format!(
                "`R_IMUtoACC` is not a rotation (R^T R differs from I by {off_rotation:.2e}, or det R <= 0)"
            ),
        });
    }
    let da = ta.try_inverse().ok_or_else(|| Error::Parse {
        path: label.to_string(),
        line: imu.get("Ta").map(Node::line),
        column: None,
        message: "`Ta` is singular; the file is corrupted".into(),
    })?;
    let kept = Matrix3::from_fn(|i, j| {
        if (lower && j <= i) || (!lower && j >= i) {
            da[(i, j)]
        } else {
            0.0
        }
    });
    let dropped = (da - kept).abs().max();
    let mut notes = Vec::new();
    if dropped > 1e-12 {
        notes.push(format!(
            "OpenVINS keeps only the {} triangle of inv(Ta) (model {}); the other entries (up to {dropped:.3e}) are dropped here as OpenVINS drops them",
            if lower { "lower" } else { "upper" },
            if lower { "kalibr" } else { "rpng" }
        ));
    }
    // The gyro section is OpenVINS's, not carried by an import (an accalib calibration's gyro
    // comes from a recording): say so when it holds anything but the identity model.
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut gyro_parts = Vec::new();
    for (key, nominal) in [
        ("Tw", identity),
        ("R_IMUtoGYRO", identity),
        ("Tg", [[0.0; 3]; 3]),
    ] {
        if let Some(n) = imu.get(key) {
            let m = n.matrix3(key, label)?;
            let off = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| (m[i][j] - nominal[i][j]).abs())
                .fold(0.0f64, f64::max);
            if off > 1e-12 {
                gyro_parts.push(key);
            }
        }
    }
    if imu.get(OPENVINS_GYRO_BIAS_KEY).is_some() {
        gyro_parts.push(OPENVINS_GYRO_BIAS_KEY);
    }
    if !gyro_parts.is_empty() {
        notes.push(format!(
            "the file's gyro calibration ({}) is not imported: an import carries the accelerometer only (calibrate the gyro from a recording with --gyro-columns)",
            gyro_parts.join(", ")
        ));
    }
    let correction = r.transpose() * kept;
    let a = correction.try_inverse().ok_or_else(|| Error::Parse {
        path: label.to_string(),
        line: None,
        column: None,
        message: "the correction R_ACCtoIMU * Da is singular; the file is corrupted".into(),
    })?;
    let offset = match imu.get(OPENVINS_BIAS_KEY) {
        Some(n) => {
            let v = n.numbers(3, OPENVINS_BIAS_KEY, label)?;
            [v[0], v[1], v[2]]
        }
        None => {
            notes.push("the file has no accelerometer bias (OpenVINS estimates it online): the imported calibration has zero bias; calibrate the bias or take it from OpenVINS's estimate".into());
            [0.0; 3]
        }
    };
    Ok(Read {
        matrix: std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)])),
        offset,
        input: AccelUnit::MetersPerSecond2,
        output: AccelUnit::MetersPerSecond2,
        notes,
    })
}
