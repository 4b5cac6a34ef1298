//! imucal's `FerrarisCalibrationInfo` JSON (docs/method.md 9.5): `_format_version` 2.0.0,
//! `cal_type` `Ferraris`, the accelerometer as raw = K_a R_a a + b_a (K_a diagonal, R_a with
//! unit rows; imucal corrects a = R_a⁻¹ K_a⁻¹ (raw − b_a)), output in `acc_unit` (m/s²) from
//! raw readings in `from_acc_unit`; the gyro as raw = K_g R_g ω + K_ga a + b_g in `gyr_unit`.
//! imucal builds the object from every key of the file, so nothing else may be in it: the
//! notes go into its `comment` field.

use super::{AccelUnit, Context, Format, GyroUnit, ImportOptions, Read, parse_error};
use crate::error::{Error, Result};
use serde_json::{Map, Value, json};

/// imucal's calibration format version (`imucal.calibration_info._CAL_FORMAT_VERSION`).
pub const IMUCAL_FORMAT_VERSION: &str = "2.0.0";

/// imucal's name of a unit: its own spellings for m/s², g, mg, `a.u.` for raw counts.
fn unit_name(u: AccelUnit) -> &'static str {
    match u {
        AccelUnit::Counts => "a.u.",
        other => other.as_str(),
    }
}

fn matrix_value(m: &[[f64; 3]; 3]) -> Value {
    json!(m)
}

pub(super) fn write(ctx: &Context<'_>) -> Result<String> {
    let m = &ctx.model;
    // The one conversion (docs/method.md 10.8): raw = K_a R_a a + b_a with a in m/s², the
    // reading unit being `ctx.units.mps2` m/s² (so imucal's g is g' in m/s²); the gyro's
    // raw = K_g R_g w + K_ga a + b_g with w in deg/s.
    let g_mps2 = ctx.cal.g * ctx.units.mps2;
    let (gyro_unit, identity_gyro) = match &ctx.gyro {
        Some(g) => (g.output, false),
        None => (
            ctx.options
                .gyro_unit
                .unwrap_or(GyroUnit::DegPerSecond)
                .as_str(),
            true,
        ),
    };
    // Without a gyro, an identity model in the output unit: M = (raw per rad/s) I with one raw
    // unit per output unit.
    let per_rad = if gyro_unit == "rad/s" {
        1.0
    } else {
        180.0 / std::f64::consts::PI
    };
    let identity = accalib_model::GyroModel::new(
        [0.0; 3],
        [
            [per_rad, 0.0, 0.0],
            [0.0, per_rad, 0.0],
            [0.0, 0.0, per_rad],
        ],
        None,
    )
    .expect("a scaled identity is a model");
    let gyro_model = ctx.cal.gyro.as_ref().map_or(identity, |g| g.model);
    let conv = crate::gyro::convention::to_imucal(&ctx.cal.model, ctx.cal.g, g_mps2, &gyro_model);
    // to_imucal gives K_g per deg/s; per rad/s it is 180/π times that.
    let kg_factor = if gyro_unit == "rad/s" {
        180.0 / std::f64::consts::PI
    } else {
        1.0
    };
    let diag = |k: [f64; 3], f: f64| -> [[f64; 3]; 3] {
        std::array::from_fn(|i| std::array::from_fn(|j| if i == j { k[i] * f } else { 0.0 }))
    };
    let k_a = diag(conv.k_a, 1.0);
    let r_a = conv.r_a;
    let (k_g, r_g, k_ga, b_g) = if identity_gyro {
        let id = diag([1.0; 3], 1.0);
        (id, id, [[0.0; 3]; 3], [0.0; 3])
    } else {
        (diag(conv.k_g, kg_factor), conv.r_g, conv.k_ga, conv.b_g)
    };
    let from_gyr_unit = match &ctx.gyro {
        Some(g) if g.input == "raw" => "a.u.",
        Some(g) => g.input,
        None => gyro_unit,
    };
    let mut comment = ctx.header_lines(Format::Imucal);
    comment.push(format!(
        "accelerometer: raw = K_a R_a a + b_a, a = inv(R_a) inv(K_a) (raw - b_a) in {} from raw readings in {}",
        unit_name(m.output),
        unit_name(m.input)
    ));
    let mut obj = Map::new();
    obj.insert("acc_unit".into(), json!(unit_name(m.output)));
    obj.insert("gyr_unit".into(), json!(gyro_unit));
    obj.insert("from_acc_unit".into(), json!(unit_name(m.input)));
    obj.insert("from_gyr_unit".into(), json!(from_gyr_unit));
    obj.insert("comment".into(), json!(comment.join("\n")));
    obj.insert("K_a".into(), matrix_value(&k_a));
    obj.insert("R_a".into(), matrix_value(&r_a));
    obj.insert("b_a".into(), json!(conv.b_a));
    obj.insert("K_g".into(), matrix_value(&k_g));
    obj.insert("R_g".into(), matrix_value(&r_g));
    obj.insert("K_ga".into(), matrix_value(&k_ga));
    obj.insert("b_g".into(), json!(b_g));
    obj.insert("cal_type".into(), json!("Ferraris"));
    obj.insert("_format_version".into(), json!(IMUCAL_FORMAT_VERSION));
    let mut text =
        serde_json::to_string_pretty(&Value::Object(obj)).map_err(|e| Error::NotRepresentable {
            format: "imucal".into(),
            message: format!("cannot write JSON: {e}"),
        })?;
    text.push('\n');
    Ok(text)
}

fn field<'a>(obj: &'a Map<String, Value>, key: &str, label: &str) -> Result<&'a Value> {
    obj.get(key).ok_or_else(|| {
        parse_error(
            label,
            None,
            format!(
                "the imucal file has no `{key}`; is it an imucal FerrarisCalibrationInfo JSON?"
            ),
        )
    })
}

fn number(v: &Value, what: &str, label: &str) -> Result<f64> {
    v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
        parse_error(
            label,
            None,
            format!("`{what}` must hold finite numbers, found {v}"),
        )
    })
}

fn vector(obj: &Map<String, Value>, key: &str, label: &str) -> Result<[f64; 3]> {
    let v = field(obj, key, label)?;
    let a = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
        parse_error(
            label,
            None,
            format!("`{key}` must be a list of 3 numbers, found {v}"),
        )
    })?;
    Ok([
        number(&a[0], key, label)?,
        number(&a[1], key, label)?,
        number(&a[2], key, label)?,
    ])
}

fn matrix(obj: &Map<String, Value>, key: &str, label: &str) -> Result<[[f64; 3]; 3]> {
    let v = field(obj, key, label)?;
    let rows = v.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
        parse_error(
            label,
            None,
            format!("`{key}` must be a 3 x 3 matrix (3 rows of 3 numbers), found {v}"),
        )
    })?;
    let mut m = [[0.0; 3]; 3];
    for (i, r) in rows.iter().enumerate() {
        let r = r.as_array().filter(|a| a.len() == 3).ok_or_else(|| {
            parse_error(
                label,
                None,
                format!("row {} of `{key}` must be 3 numbers, found {r}", i + 1),
            )
        })?;
        for j in 0..3 {
            m[i][j] = number(&r[j], key, label)?;
        }
    }
    Ok(m)
}

fn unit_field(obj: &Map<String, Value>, key: &str, label: &str) -> Result<Option<AccelUnit>> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => s.parse::<AccelUnit>().map(Some).map_err(|_| {
            parse_error(
                label,
                None,
                format!("`{key}` is `{s}`, not an accelerometer unit accalib knows (m/s^2, g, mg, a.u. for raw counts)"),
            )
        }),
        Some(v) => Err(parse_error(label, None, format!("`{key}` must be a unit name, found {v}"))),
    }
}

pub(super) fn read(text: &str, label: &str, options: &ImportOptions) -> Result<Read> {
    let value: Value = serde_json::from_str(text).map_err(|e| Error::Parse {
        path: label.to_string(),
        line: Some(e.line()),
        column: Some(e.column()),
        message: format!("not an imucal calibration JSON: {e}"),
    })?;
    let obj = value
        .as_object()
        .ok_or_else(|| parse_error(label, None, "an imucal calibration is a JSON object".into()))?;
    match obj.get("_format_version").and_then(Value::as_str) {
        Some(IMUCAL_FORMAT_VERSION) => {}
        Some(other) => {
            return Err(parse_error(
                label,
                None,
                format!(
                    "imucal format version `{other}`; accalib reads version {IMUCAL_FORMAT_VERSION} (imucal 2.x); convert older files with imucal.legacy"
                ),
            ));
        }
        None => {
            return Err(parse_error(
                label,
                None,
                format!(
                    "the file has no `_format_version`: it is an imucal 1.x file or not an imucal file; convert it with imucal.legacy to version {IMUCAL_FORMAT_VERSION}"
                ),
            ));
        }
    }
    match obj.get("cal_type").and_then(Value::as_str) {
        Some("Ferraris" | "Turntable") => {}
        other => {
            return Err(parse_error(
                label,
                None,
                format!(
                    "cal_type {other:?}: accalib reads imucal's Ferraris and Turntable calibrations (FerrarisCalibrationInfo)"
                ),
            ));
        }
    }
    let k_a = matrix(obj, "K_a", label)?;
    let r_a = matrix(obj, "R_a", label)?;
    let b_a = vector(obj, "b_a", label)?;
    let output = unit_field(obj, "acc_unit", label)?.unwrap_or(AccelUnit::MetersPerSecond2);
    if output == AccelUnit::Counts {
        return Err(parse_error(
            label,
            None,
            "`acc_unit` (the calibrated unit) must be a physical unit (m/s^2, g or mg)".into(),
        ));
    }
    let file_unit = unit_field(obj, "from_acc_unit", label)?;
    let input = match (file_unit, options.unit) {
        (Some(f), Some(o)) if f != o => {
            return Err(Error::InvalidOption {
                option: "unit".into(),
                reason: format!(
                    "{label} says its raw readings are in {f} (from_acc_unit), not {o}; leave the unit out or correct the file"
                ),
            });
        }
        (Some(f), _) => f,
        (None, Some(o)) => o,
        (None, None) => {
            return Err(Error::InvalidOption {
                option: "unit".into(),
                reason: format!(
                    "{label} does not say the unit of its raw readings (`from_acc_unit` is null); give it (m/s^2, g, mg or counts)"
                ),
            });
        }
    };
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| k_a[i][k] * r_a[k][j]).sum();
        }
    }
    let mut notes = Vec::new();
    let gyro_identity = ["K_g", "R_g"].iter().all(|k| {
        matrix(obj, k, label).is_ok_and(|g| {
            (0..3).all(|i| (0..3).all(|j| (g[i][j] - if i == j { 1.0 } else { 0.0 }).abs() == 0.0))
        })
    }) && matrix(obj, "K_ga", label)
        .is_ok_and(|g| g.iter().flatten().all(|v| *v == 0.0))
        && vector(obj, "b_g", label).is_ok_and(|b| b.iter().all(|v| *v == 0.0));
    if !gyro_identity {
        notes.push("the file's gyro calibration (K_g, R_g, K_ga, b_g) is not imported: an import carries the accelerometer only (calibrate the gyro from a recording with --gyro-columns)".into());
    }
    Ok(Read {
        matrix: m,
        offset: b_a,
        input,
        output,
        notes,
    })
}
