//! The gyro stage in the recording pipeline (issue 11, docs/method.md 10.11): [`calibrate_imu`]
//! on imu_tk's Xsens log (fit on the first 60 % of the rows, checked on the last 40 %) and on
//! imucal's session with its section list; the calibration file's gyro section (round trip,
//! refusals of edited files, old files without it); the row ranges; the errors.

use accalib_core::gyro::{
    AccelReference, GyroOptions, GyroUnit, ImuOptions, RowBound, RowRange, StaticInterval,
    calibrate_imu, evaluate_motions, read_imu_samples,
};
use accalib_core::recording::{
    Column, Intervals, RawUnits, ReadOptions, RecordingSource, SegmentOptions, TextSource, Triad,
    detect, read_sections,
};
use accalib_core::{CalibrateRequest, Calibration, Plan, PlanChoice};
use std::path::PathBuf;

fn real(name: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/../../tests/data/real/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn idx(i: usize) -> Column {
    Column::Index(i)
}

/// imu_tk's two logs (`t x y z`, no header) read in step.
fn xsens_source() -> RecordingSource<'static> {
    let fmt = |t: Triad| {
        ReadOptions::default()
            .time_column(Some(idx(0)))
            .triads(vec![t])
    };
    RecordingSource::Text(TextSource {
        path: real("imu_tk_xsens_acc.txt"),
        format: fmt(Triad::accel("accel", [idx(1), idx(2), idx(3)])),
        companions: vec![(
            real("imu_tk_xsens_gyro.txt"),
            fmt(Triad::gyro("gyro", [idx(1), idx(2), idx(3)])),
        )],
    })
}

fn xsens_options() -> ImuOptions {
    ImuOptions::new(GyroOptions::new(GyroUnit::Raw { per_rad_s: 4770.0 }))
        .rows(Some(RowRange::first_percent(60.0)))
}

/// imu_tk's Xsens log through the pipeline: both sensors from the first 60 % of the rows (the
/// accelerometer by the `auto` plan, raw units auto), then the hold-out motions of the last
/// 40 %: the calibrated gyro carries each pose's vertical into the next within 0.70° RMS.
#[test]
fn xsens_through_the_pipeline() {
    let src = xsens_source();
    let imu = calibrate_imu(
        &src,
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Auto,
        RawUnits::Auto,
        9.81744,
        &CalibrateRequest::default(),
        &xsens_options(),
        &mut |_| {},
    )
    .unwrap();
    let total = imu.total_rows;
    assert_eq!(imu.rows, (0, total * 6 / 10));
    let gyro = imu.gyro();
    let accel = AccelReference::from_calibration(&imu.accel.calibration);
    // The hold-out part: its own static intervals, the calibration fitted above.
    let hold = read_imu_samples(
        &src,
        Some(&RowRange {
            start: Some(RowBound::Percent(60.0)),
            end: None,
        }),
    )
    .unwrap();
    assert_eq!(hold.first_row, imu.rows.1);
    let seg = detect(&hold.accel_source(), &SegmentOptions::default()).unwrap();
    let statics = StaticInterval::from_segments(seg.segments.iter());
    let checks = evaluate_motions(&hold.recording(), &accel, &gyro.model, &statics, None).unwrap();
    let rms =
        (checks.iter().map(|c| c.residual_deg.powi(2)).sum::<f64>() / checks.len() as f64).sqrt();
    eprintln!(
        "Xsens via calibrate_imu: rows {:?} of {total}, {} poses, {} motions fitted (RMS {:.3}°); {} hold-out motions: RMS {rms:.3}° (imu_tk 0.70°)",
        imu.rows,
        gyro.statics.len(),
        gyro.motions.len(),
        gyro.residuals.motion_rms_deg.unwrap(),
        checks.len()
    );
    assert!(checks.len() >= 10);
    assert!(rms <= 0.70, "{rms}");
}

fn imucal_source() -> RecordingSource<'static> {
    let name = |n: &str| Column::Name(n.into());
    RecordingSource::Text(TextSource {
        path: real("imucal_example_ferraris_session.csv"),
        format: ReadOptions::default()
            .index_column(Some(name("n_samples")))
            .rate_hz(Some(102.4))
            .triads(vec![
                Triad::accel("accel", [name("acc_x"), name("acc_y"), name("acc_z")]),
                Triad::gyro("gyro", [name("gyr_x"), name("gyr_y"), name("gyr_z")]),
            ]),
        companions: Vec::new(),
    })
}

fn imucal_run(options: &ImuOptions) -> accalib_core::Result<accalib_core::gyro::ImuCalibration> {
    let sections = read_sections(&real("imucal_example_ferraris_session_list.json")).unwrap();
    calibrate_imu(
        &imucal_source(),
        &Intervals::Given(sections),
        &PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        9.81,
        &CalibrateRequest::default(),
        options,
        &mut |_| {},
    )
}

/// Without a gyro unit, the section list's rotations tell it: imucal's gyro reads deg/s (the
/// three −360° turns measure 180/π times that taken as rad/s), and the calibration is the one
/// with deg/s given; the note says so and how to override it. Without rotations the unit must
/// be given; readings whose rotations fit neither unit are refused with what was measured.
#[test]
fn the_gyro_unit_is_told_by_the_annotated_rotations() {
    let given = imucal_run(&ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))).unwrap();
    let inferred = imucal_run(&ImuOptions::default().unit_from_rotations(true)).unwrap();
    assert_eq!(inferred.gyro(), given.gyro());
    assert_eq!(inferred.gyro().unit, GyroUnit::DegPerSecond);
    let note = inferred
        .accel
        .matched
        .notes
        .iter()
        .find(|n| n.contains("the gyro unit was not given"))
        .unwrap_or_else(|| panic!("{:?}", inferred.accel.matched.notes));
    assert!(
        note.contains("deg/s inferred from the 3 annotated rotation(s)"),
        "{note}"
    );
    assert!(
        note.contains("(`x_rot`) stated as -360°, measured -370.0°"),
        "{note}"
    );
    assert!(note.contains("give the gyro unit to use another"), "{note}");
    // A stated angle that fits neither unit (the turns were -360°, not 90°).
    let e = imucal_run(
        &ImuOptions::default()
            .unit_from_rotations(true)
            .rotation_angle_deg(90.0),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("the annotated rotations do not tell it: with the readings taken as rad/s, rotation 1 (`x_rot`) stated as 90°, measured"),
        "{e}"
    );
    assert!(
        e.contains("give the gyro unit (--gyro-unit rad/s|deg/s"),
        "{e}"
    );
    // No rotations: detected intervals only.
    let e = calibrate_imu(
        &xsens_source(),
        &Intervals::Detect(SegmentOptions::default()),
        &PlanChoice::Auto,
        RawUnits::Auto,
        9.81744,
        &CalibrateRequest::default(),
        &ImuOptions::default()
            .unit_from_rotations(true)
            .rows(Some(RowRange::first_percent(60.0))),
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("the gyro unit is not given and there is no annotated rotation"),
        "{e}"
    );
}

/// imucal's session with its own section list (six faces, x_rot, y_rot, z_rot at −360°): the
/// gyro bias within 0.01 deg/s of imucal's b_g, the scale errors within 3e-3 of its
/// diag(K_g) − 1 (tests/data/real/README.md).
#[test]
fn imucal_through_the_pipeline() {
    let imu = imucal_run(&ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))).unwrap();
    let c = imu.gyro();
    let b_g = [-0.599669, -0.369843, 0.058774];
    let k_g = [1.027924, 0.982428, 0.998310];
    eprintln!(
        "imucal via calibrate_imu ({}): bias {:?} deg/s (imucal {b_g:?}), scale errors {:?} (imucal diag K_g − 1 {:?})",
        c.method.as_str(),
        c.bias,
        c.scale_error,
        k_g.map(|k| k - 1.0)
    );
    if let Some(m) = &c.model_choice {
        eprintln!(
            "imucal gyro model {} over {} motions: {}",
            m.chosen,
            m.motions,
            m.candidates
                .iter()
                .map(|s| format!(
                    "{} {:.3}° (in-sample {:.3}°)",
                    s.model, s.held_out_rms_deg, s.in_sample_rms_deg
                ))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    assert_eq!(c.rotations.len(), 3);
    assert_eq!(c.rotations[0].label.as_deref(), Some("x_rot"));
    for i in 0..3 {
        assert!((c.bias[i] - b_g[i]).abs() <= 0.01, "bias {i}: {:?}", c.bias);
        assert!(
            (c.scale_error[i] - (k_g[i] - 1.0)).abs() <= 3e-3,
            "scale {i}: {:?}",
            c.scale_error
        );
    }
    // A wrong expected angle (+360°) turns the fit away: the rotations' residuals say so.
    let wrong = imucal_run(
        &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond).motions(false))
            .rotation_angle_deg(360.0),
    );
    match wrong {
        Err(_) => {}
        Ok(w) => assert!(
            w.gyro().residuals.rotation_rms_deg.unwrap() > 1.0
                || w.gyro().intervals.is_none()
                || !w.gyro().converged,
            "{:?}",
            w.gyro().residuals
        ),
    }
}

/// The calibration file carries the gyro: a round trip keeps every field; an old file without
/// it still loads; edited gyro sections are refused naming the field.
#[test]
fn the_calibration_file_carries_the_gyro() {
    let imu = imucal_run(&ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))).unwrap();
    let cal = &imu.accel.calibration;
    let text = cal.to_json();
    let mut back = Calibration::from_json(&text, "cal.json").unwrap();
    // X = matrix / nominal − I is recomputed on load: equal to rounding.
    let (x0, x1) = (
        cal.gyro.as_ref().unwrap().matrix_error,
        back.gyro.as_ref().unwrap().matrix_error,
    );
    for i in 0..3 {
        for j in 0..3 {
            assert!((x0[i][j] - x1[i][j]).abs() < 1e-14);
        }
    }
    back.gyro.as_mut().unwrap().matrix_error = x0;
    assert!(&back == cal, "the round trip changed the calibration");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let g = &v["gyro"];
    for key in [
        "bias",
        "matrix",
        "scale_error",
        "cross_axis",
        "g_sensitivity",
        "method",
        "residuals",
        "intervals",
        "statics",
        "rotations",
        "correction",
    ] {
        assert!(!g[key].is_null(), "gyro.{key} missing");
    }
    assert_eq!(g["method"], "motions-and-known-rotations");
    // w = inverse(matrix) (raw − bias − G f): the file's numbers reproduce the model.
    let raw = [1.0, -2.0, 0.5];
    let f = [0.0, 0.0, 9.81];
    let w = back.gyro.as_ref().unwrap().model.correct(raw, f);
    assert_eq!(w, cal.gyro.as_ref().unwrap().model.correct(raw, f));

    // An old file (no gyro key) and an explicit null load, without a gyro.
    let mut old = v.clone();
    old.as_object_mut().unwrap().remove("gyro");
    assert!(
        Calibration::from_json(&old.to_string(), "old.json")
            .unwrap()
            .gyro
            .is_none()
    );
    old["gyro"] = serde_json::Value::Null;
    assert!(
        Calibration::from_json(&old.to_string(), "old.json")
            .unwrap()
            .gyro
            .is_none()
    );
    let accel_only = serde_json::to_string_pretty(&{
        let mut c = cal.clone();
        c.gyro = None;
        c
    })
    .unwrap();
    assert!(
        Calibration::from_json(&Calibration::from_json(&text, "x").unwrap().to_json(), "x")
            .unwrap()
            .gyro
            .is_some()
    );
    assert!(accel_only.contains("\"gyro\": null"));

    let refused = |edit: &dyn Fn(&mut serde_json::Value)| -> String {
        let mut e = v.clone();
        edit(&mut e["gyro"]);
        Calibration::from_json(&e.to_string(), "cal.json")
            .unwrap_err()
            .to_string()
    };
    let m = refused(&|g| g["matrix"][0][0] = serde_json::json!(0.0));
    assert!(
        m.contains("field `gyro.scale_error`") || m.contains("field `gyro.matrix`"),
        "{m}"
    );
    let m = refused(&|g| g["matrix"][1][0] = serde_json::json!(30.0));
    assert!(
        m.contains("field `gyro.matrix`") && m.contains("range"),
        "{m}"
    );
    let m = refused(&|g| g["scale_error"][2] = serde_json::json!(0.5));
    assert!(m.contains("field `gyro.scale_error`"), "{m}");
    let m = refused(&|g| g["cross_axis"][0] = serde_json::json!(0.1));
    assert!(m.contains("field `gyro.cross_axis`"), "{m}");
    let m = refused(&|g| g["bias"] = serde_json::json!([1.0, 2.0]));
    assert!(m.contains("not a valid accalib calibration file"), "{m}");
    let m = refused(&|g| g["g_sensitivity"] = serde_json::Value::Null);
    assert!(m.contains("field `gyro.g_sensitivity`"), "{m}");
    let m = refused(&|g| g["nominal_scale"] = serde_json::json!(1.0));
    assert!(m.contains("field `gyro.nominal_scale`"), "{m}");
    let m = refused(&|g| g["intervals"]["bias"][1] = serde_json::json!(-1.0));
    assert!(m.contains("field `gyro.intervals`"), "{m}");
    let m = refused(&|g| g["unit"] = serde_json::json!({"kind": "raw", "per_rad_s": -3.0}));
    assert!(m.contains("field `gyro.unit`"), "{m}");
}

#[test]
fn row_ranges_parse_and_are_checked() {
    let r: RowRange = "..60%".parse().unwrap();
    assert_eq!(r, RowRange::first_percent(60.0));
    assert_eq!(r.resolve(1000).unwrap(), (0, 600));
    let r: RowRange = "100..200".parse().unwrap();
    assert_eq!(r.resolve(1000).unwrap(), (100, 200));
    assert_eq!(
        "100..".parse::<RowRange>().unwrap().resolve(150).unwrap(),
        (100, 150)
    );
    for bad in ["100", "a..b", "5..5", "..120%", "60%..50%"] {
        let e = bad.parse::<RowRange>().unwrap_err().to_string();
        assert!(e.contains("rows"), "{bad}: {e}");
    }
    let e = RowRange::rows(2000, 3000)
        .resolve(1000)
        .unwrap_err()
        .to_string();
    assert!(e.contains("hold no row"), "{e}");
    // Through the reader: rows past the end.
    let e = read_imu_samples(
        &xsens_source(),
        Some(&RowRange::rows(10_000_000, 10_000_001)),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("hold no row"), "{e}");
}

#[test]
fn a_recording_without_gyro_or_with_bad_options_is_refused() {
    let src = RecordingSource::Text(TextSource {
        path: real("imucal_example_ferraris_session.csv"),
        format: ReadOptions::default()
            .index_column(Some(Column::Name("n_samples".into())))
            .rate_hz(Some(102.4))
            .triads(vec![Triad::accel(
                "accel",
                ["acc_x", "acc_y", "acc_z"].map(|n| Column::Name(n.into())),
            )]),
        companions: Vec::new(),
    });
    let e = read_imu_samples(&src, None).unwrap_err().to_string();
    assert!(
        e.contains("no gyro triad") && e.contains("--gyro-columns"),
        "{e}"
    );
    let e = imucal_run(
        &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond)).rotation_angle_deg(0.0),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("rotation angle"), "{e}");
    // Sections outside the rows used.
    let e = imucal_run(
        &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))
            .rows(Some(RowRange::rows(0, 3000))),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("outside the rows used"), "{e}");
    // An interval that starts inside the rows but ends after them (z_a ends at 5983).
    let e = imucal_run(
        &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))
            .rows(Some(RowRange::rows(0, 5500))),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("outside the rows used") && e.contains("z_a"),
        "{e}"
    );
}

/// The exports write the gyro where their format has a gyro section (docs/method.md 9.12):
/// imucal's K_g, R_g, K_ga, b_g reproduce accalib's corrected rate with imucal's own formula;
/// OpenVINS gets Tw, R_IMUtoGYRO and Tg; the C and Rust code the gyro triad.
#[test]
fn exports_write_the_gyro() {
    use accalib_core::io::export::{ExportOptions, Format, export};
    let imu = imucal_run(&ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))).unwrap();
    let cal = &imu.accel.calibration;
    let gyro = cal.gyro.as_ref().unwrap();
    let e = export(cal, Format::Imucal, &ExportOptions::default()).unwrap();
    assert!(
        !e.notes.iter().any(|n| n.contains("no gyro calibration")),
        "{:?}",
        e.notes
    );
    let v: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    let m3 = |k: &str| -> [[f64; 3]; 3] { serde_json::from_value(v[k].clone()).unwrap() };
    let v3 = |k: &str| -> [f64; 3] { serde_json::from_value(v[k].clone()).unwrap() };
    let conv = accalib_core::gyro::convention::ImucalCalibration {
        k_a: std::array::from_fn(|i| m3("K_a")[i][i]),
        r_a: m3("R_a"),
        b_a: v3("b_a"),
        k_g: std::array::from_fn(|i| m3("K_g")[i][i]),
        r_g: m3("R_g"),
        k_ga: m3("K_ga"),
        b_g: v3("b_g"),
    };
    assert_eq!(v["gyr_unit"], "deg/s");
    assert_eq!(v["from_gyr_unit"], "deg/s");
    let raw_a = [0.3, 9.7, -0.2];
    let raw_g = [10.0, -3.0, 1.0];
    let f = cal.model.correct(raw_a);
    let w = gyro.model.correct(raw_g, f);
    let a = conv.correct_acc(raw_a);
    let wd = conv.correct_gyr(raw_g, a);
    for k in 0..3 {
        assert!((wd[k] - w[k].to_degrees()).abs() < 1e-9, "{wd:?} {w:?}");
        // imucal's K_g over its nominal 1 (deg/s) is 1 + the scale error.
        assert!((conv.k_g[k] - (1.0 + gyro.scale_error[k])).abs() < 1e-12);
    }
    // rad/s on request: K_g per rad/s.
    let e = export(
        cal,
        Format::Imucal,
        &ExportOptions::default().gyro_unit(Some(GyroUnit::RadPerSecond)),
    )
    .unwrap();
    let r: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    assert_eq!(r["gyr_unit"], "rad/s");
    let k0 = r["K_g"][0][0].as_f64().unwrap();
    assert!((k0 - conv.k_g[0].to_degrees()).abs() < 1e-9 * k0);
    let e = export(
        cal,
        Format::Imucal,
        &ExportOptions::default().gyro_unit(Some(GyroUnit::Raw { per_rad_s: 5.0 })),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("deg/s or rad/s"), "{e}");
    // OpenVINS: Tg nonzero, the gyro bias in rad/s.
    let o = export(cal, Format::Openvins, &ExportOptions::default()).unwrap();
    assert!(o.text.contains("accalib_gyro_bias"), "{}", o.text);
    assert!(!o.text.contains("no gyro calibration"));
    // The code exports: the gyro triad with its g-sensitivity (tests/export.rs compiles them
    // and checks their corrections).
    for f in [Format::CHeader, Format::Rust] {
        let c = export(cal, f, &ExportOptions::default()).unwrap();
        assert!(c.text.to_ascii_uppercase().contains("ACCEL_GYRO"), "{f:?}");
        assert!(
            c.text.to_ascii_uppercase().contains("G_SENSITIVITY"),
            "{f:?}: no g-sensitivity in the file"
        );
    }
    // Per-axis formats have no gyro section, and say the gyro is not in the file.
    let p = export(cal, Format::Px4, &ExportOptions::default()).unwrap();
    assert!(
        p.notes.iter().any(|n| n.contains("no gyro section")),
        "{:?}",
        p.notes
    );
}

/// The section list may state a rotation's angle (`angle_deg`) or a turntable's rate
/// (`rate_deg_s`, docs/method.md 10.5): imucal's list with `"angle_deg": -360` written out gives
/// exactly the default's calibration; a label outside imucal's with a rate becomes a
/// constant-rate segment of that rate over its samples; the refusals name the section.
#[test]
fn section_lists_state_angles_and_turntable_rates() {
    use accalib_core::recording::annotations::{KnownMotion, parse_sections};
    let text = std::fs::read_to_string(real("imucal_example_ferraris_session_list.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for k in ["x_rot", "y_rot", "z_rot"] {
        v[k]["angle_deg"] = serde_json::json!(-360.0);
    }
    let stated = parse_sections(&v.to_string(), "list.json").unwrap();
    assert!(
        stated
            .rotations
            .iter()
            .all(|r| r.known == Some(KnownMotion::AngleDeg(-360.0)))
    );
    let run = |a: accalib_core::recording::Annotations| {
        calibrate_imu(
            &imucal_source(),
            &Intervals::Given(a),
            &PlanChoice::Plan(Plan::six()),
            RawUnits::Physical,
            9.81,
            &CalibrateRequest::default(),
            &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond)),
            &mut |_| {},
        )
        .unwrap()
    };
    let default = imucal_run(&ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond))).unwrap();
    let explicit = run(stated);
    assert_eq!(explicit.gyro().bias, default.gyro().bias);
    assert_eq!(explicit.gyro().scale_error, default.gyro().scale_error);

    // A turntable segment: any label, its rate, its samples as the times of its first and
    // last sample (imucal's slice, end excluded).
    let mut t = v.clone();
    t["turntable_1"] = serde_json::json!({"start": 100, "end": 200, "rate_deg_s": 10.0});
    let a = parse_sections(&t.to_string(), "list.json").unwrap();
    let turn = a
        .rotations
        .iter()
        .find(|r| r.label.as_deref() == Some("turntable_1"))
        .unwrap();
    assert_eq!(turn.known, Some(KnownMotion::RateDegS(10.0)));
    let samples = read_imu_samples(&imucal_source(), None).unwrap();
    let known = accalib_core::gyro::known_rotations(&samples, &a.rotations, -360.0).unwrap();
    let k = known
        .iter()
        .find(|r| r.label.as_deref() == Some("turntable_1"))
        .unwrap();
    assert_eq!(
        k,
        &accalib_core::gyro::KnownRotation::rate_deg_s(
            samples.times[100],
            samples.times[199],
            10.0
        )
        .label("turntable_1")
    );

    // Refusals: both kinds, a zero, a static face with an angle, an unknown label without one.
    for (edit, needle) in [
        (
            serde_json::json!({"start": 1, "end": 9, "angle_deg": 90, "rate_deg_s": 5}),
            "gives both `angle_deg` and `rate_deg_s`",
        ),
        (
            serde_json::json!({"start": 1, "end": 9, "rate_deg_s": 0}),
            "a rotation of 0 is no rotation",
        ),
        (
            serde_json::json!({"start": 1, "end": 9, "angle_deg": "ninety"}),
            "`angle_deg` must be a finite number",
        ),
        (
            serde_json::json!({"start": 1, "end": 9}),
            "needs its `angle_deg` or its turntable rate `rate_deg_s`",
        ),
    ] {
        let mut bad = v.clone();
        bad["spin"] = edit;
        let e = parse_sections(&bad.to_string(), "list.json").unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
        assert!(e.to_string().contains("list.json"), "{e}");
    }
    let mut face = v.clone();
    face["x_p"]["angle_deg"] = serde_json::json!(90);
    let e = parse_sections(&face.to_string(), "list.json").unwrap_err();
    assert!(e.to_string().contains("is a static face"), "{e}");
}

/// Issue 20: a section list whose rotation angles are wrong, gyro columns in another order,
/// the accelerometer's columns given as the gyro's, or the wrong unit made the fit diverge or
/// say "not identifiable" with accelerometer advice. Each now names its cause.
#[test]
fn gyro_failures_name_their_cause() {
    let opts = |unit| ImuOptions::new(GyroOptions::new(unit));
    for (angle, needle) in [
        (
            90.0,
            "is stated as 90° about the vertical (right-handed about up), but the gyro at its nominal scale measures -370",
        ),
        (360.0, "is stated as 360°"),
    ] {
        let e = imucal_run(&opts(GyroUnit::DegPerSecond).rotation_angle_deg(angle))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("rotation `x_rot`") || e.contains("(`x_rot`)"),
            "{e}"
        );
        assert!(e.contains(needle), "{e}");
    }
    let e = imucal_run(&opts(GyroUnit::RadPerSecond))
        .unwrap_err()
        .to_string();
    assert!(e.contains("deg/s read as rad/s"), "{e}");
    let run = |gyro: [&str; 3]| {
        let name = |n: &str| Column::Name(n.into());
        let source = RecordingSource::Text(TextSource {
            path: real("imucal_example_ferraris_session.csv"),
            format: ReadOptions::default()
                .index_column(Some(name("n_samples")))
                .rate_hz(Some(102.4))
                .triads(vec![
                    Triad::accel("accel", [name("acc_x"), name("acc_y"), name("acc_z")]),
                    Triad::gyro("gyro", gyro.map(name)),
                ]),
            companions: Vec::new(),
        });
        let sections = read_sections(&real("imucal_example_ferraris_session_list.json")).unwrap();
        calibrate_imu(
            &source,
            &Intervals::Given(sections),
            &PlanChoice::Plan(Plan::six()),
            RawUnits::Physical,
            9.81,
            &CalibrateRequest::default(),
            &opts(GyroUnit::DegPerSecond),
            &mut |_| {},
        )
        .unwrap_err()
        .to_string()
    };
    let e = run(["gyr_y", "gyr_x", "gyr_z"]);
    assert!(
        e.contains("the gyro columns are mixed up") && e.contains("in the order 2, 1, 3"),
        "{e}"
    );
    let e = run(["gyr_x", "gyr_z", "gyr_y"]);
    assert!(e.contains("in the order 1, 3, 2"), "{e}");
    let e = run(["acc_x", "acc_y", "acc_z"]);
    assert!(
        e.contains("mean reading at rest differs between static poses")
            && e.contains("are they the accelerometer's?"),
        "{e}"
    );
    assert!(
        !e.contains("diverged") && !e.contains("bring the readings nearer"),
        "{e}"
    );
}
