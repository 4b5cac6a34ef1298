//! Exports and imports (docs/method.md 9): every format's file, read back with the format's
//! own equation, reproduces `apply`; the per-axis formats stay within their stated worst case
//! on 1,000 random orientations and that worst case is within 10% of the true one; the C
//! header compiles with `gcc -std=c99 -Wall -Wextra -Werror` and a driver's output matches;
//! the Rust export compiles in a scratch crate against accalib-model and corrects like
//! `apply`; every refusal has its error.

use accalib_core::io::export::{
    AccelUnit, ExportOptions, Format, ImportOptions, correction_error_bound, export, import,
};
use accalib_core::{
    CalibrateRequest, Calibration, Error, Plan, PriorBudget, Simulation, TriadModel, calibrate,
    simulate,
};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A small deterministic generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (v >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [self.next(), self.next(), self.next()];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }
}

fn simulated(seed: u64) -> (Calibration, accalib_core::Truth) {
    let data = simulate(&Simulation::rough_stand(Plan::optimal18(), seed)).unwrap();
    let request = CalibrateRequest::default().budget(Some(PriorBudget::default().noise(1.1e-5)));
    (calibrate(&data.observations, &request).unwrap(), data.truth)
}

/// The example data of the repository, calibrated (m/s²).
fn example() -> Calibration {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let samples = accalib_core::io::read_samples(&root.join("examples/data/rough18.csv")).unwrap();
    let plan = accalib_core::io::infer_plan(&samples).unwrap();
    let obs = accalib_core::Observations::from_samples(&plan, &samples, 9.80665).unwrap();
    let request = CalibrateRequest::default().budget(Some(PriorBudget::default().noise(2e-5)));
    calibrate(&obs, &request).unwrap()
}

fn readings(cal: &Calibration, n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let u = rng.unit();
            let f = u.map(|x| x * cal.g);
            cal.model.predict(f)
        })
        .collect()
}

fn close(a: [f64; 3], b: [f64; 3], rel: f64, what: &str) {
    let scale = b.iter().map(|x| x.abs()).fold(1e-300, f64::max);
    for k in 0..3 {
        assert!(
            (a[k] - b[k]).abs() <= rel * scale,
            "{what}: {a:?} vs {b:?} (relative tolerance {rel})"
        );
    }
}

fn mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
}

fn inv(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    accalib_core::model::inverse_f64(m).unwrap().0
}

fn json_matrix(v: &serde_json::Value) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| v[i][j].as_f64().unwrap()))
}

fn json_vector(v: &serde_json::Value) -> [f64; 3] {
    std::array::from_fn(|i| v[i].as_f64().unwrap())
}

// ---------------------------------------------------------------- imucal

#[test]
fn imucal_equation_reproduces_apply_and_imports_back() {
    let cal = example();
    let e = export(&cal, Format::Imucal, &ExportOptions::default()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    assert_eq!(v["_format_version"], "2.0.0");
    assert_eq!(v["cal_type"], "Ferraris");
    assert_eq!(v["acc_unit"], "m/s^2");
    assert_eq!(v["from_acc_unit"], "m/s^2");
    assert!(
        v["comment"]
            .as_str()
            .unwrap()
            .contains("no gyro calibration")
    );
    assert!(e.notes.iter().any(|n| n.contains("no gyro calibration")));
    let k = json_matrix(&v["K_a"]);
    let r = json_matrix(&v["R_a"]);
    let b = json_vector(&v["b_a"]);
    for i in 0..3 {
        let norm: f64 = r[i].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-15, "R_a rows are unit vectors");
    }
    // imucal: a = inv(R_a) inv(K_a) (raw - b_a).
    let (ri, ki) = (inv(&r), inv(&k));
    for raw in readings(&cal, 50, 1) {
        let d = [raw[0] - b[0], raw[1] - b[1], raw[2] - b[2]];
        close(
            mul(&ri, mul(&ki, d)),
            cal.model.correct(raw),
            1e-13,
            "imucal",
        );
    }
    let back = import(&e.text, Format::Imucal, &ImportOptions::default(), "x.json").unwrap();
    let c = &back.calibration;
    assert_eq!(c.g, cal.g);
    assert!(c.guaranteed.is_none() && c.iterations.is_empty());
    assert_eq!(c.plan, "imported from imucal");
    for i in 0..3 {
        assert!((c.model.bias()[i] - cal.model.bias()[i]).abs() < 1e-15);
        for j in 0..3 {
            assert!((c.model.matrix()[i][j] - cal.model.matrix()[i][j]).abs() < 1e-14);
        }
        assert!((c.parameters.scale_error[i] - cal.parameters.scale_error[i]).abs() < 1e-13);
        assert!(
            (c.parameters.skew_rad[i].unwrap() - cal.parameters.skew_rad[i].unwrap()).abs() < 1e-13
        );
    }
    // The identity gyro section in rad/s, on request.
    let o =
        ExportOptions::default().gyro_unit(Some(accalib_core::io::export::GyroUnit::RadPerSecond));
    let r: serde_json::Value =
        serde_json::from_str(&export(&cal, Format::Imucal, &o).unwrap().text).unwrap();
    assert_eq!(
        (r["gyr_unit"].as_str(), r["from_gyr_unit"].as_str()),
        (Some("rad/s"), Some("rad/s"))
    );
    assert_eq!(
        json_matrix(&r["K_g"]),
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );
    // The imported calibration exports to the same file, but for the comment's provenance.
    let again = export(c, Format::Imucal, &ExportOptions::default()).unwrap();
    let w: serde_json::Value = serde_json::from_str(&again.text).unwrap();
    for key in ["K_a", "R_a", "b_a"] {
        let (x, y) = (&v[key], &w[key]);
        let flat = |z: &serde_json::Value| -> Vec<f64> {
            z.as_array()
                .unwrap()
                .iter()
                .flat_map(|r| match r.as_array() {
                    Some(a) => a.iter().map(|q| q.as_f64().unwrap()).collect::<Vec<_>>(),
                    None => vec![r.as_f64().unwrap()],
                })
                .collect()
        };
        for (p, q) in flat(x).iter().zip(flat(y)) {
            assert!((p - q).abs() < 1e-14, "{key}");
        }
    }
}

#[test]
fn imucal_of_readings_in_g_and_counts_outputs_mps2() {
    let (cal, _) = simulated(3);
    // The same block in g: readings and bias divided by g'.
    let mut in_g = cal.clone();
    in_g.g = 1.0;
    in_g.model = TriadModel::new(cal.model.bias().map(|b| b / cal.g), cal.model.matrix()).unwrap();
    let e = export(&in_g, Format::Imucal, &ExportOptions::default()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    assert_eq!(v["from_acc_unit"], "g");
    let (k, r, b) = (
        json_matrix(&v["K_a"]),
        json_matrix(&v["R_a"]),
        json_vector(&v["b_a"]),
    );
    let (ri, ki) = (inv(&r), inv(&k));
    for raw in readings(&in_g, 20, 2) {
        let d = [raw[0] - b[0], raw[1] - b[1], raw[2] - b[2]];
        let want = in_g.model.correct(raw).map(|x| x * 9.80665);
        close(mul(&ri, mul(&ki, d)), want, 1e-13, "imucal from g");
    }
    // Counts: 16384 counts per g' and a local gravity of 9.81 m/s².
    let mut counts = cal.clone();
    counts.g = 16384.0;
    counts.model = TriadModel::new(
        cal.model.bias().map(|b| b / cal.g * 16384.0),
        cal.model.matrix(),
    )
    .unwrap();
    let o = ExportOptions::default().gravity_mps2(9.81);
    let e = export(&counts, Format::Imucal, &o).unwrap();
    let v: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    assert_eq!(v["from_acc_unit"], "a.u.");
    let (k, r, b) = (
        json_matrix(&v["K_a"]),
        json_matrix(&v["R_a"]),
        json_vector(&v["b_a"]),
    );
    let (ri, ki) = (inv(&r), inv(&k));
    for raw in readings(&counts, 20, 3) {
        let d = [raw[0] - b[0], raw[1] - b[1], raw[2] - b[2]];
        let want = counts.model.correct(raw).map(|x| x * 9.81 / 16384.0);
        close(mul(&ri, mul(&ki, d)), want, 1e-13, "imucal from counts");
    }
    // Imported back (from_acc_unit a.u.): the model is the same up to the choice of g'.
    let back = import(
        &e.text,
        Format::Imucal,
        &ImportOptions::default().gravity_mps2(9.81),
        "c",
    )
    .unwrap()
    .calibration;
    for raw in readings(&counts, 20, 4) {
        let want = counts.model.correct(raw).map(|x| x / counts.g);
        let got = back.model.correct(raw).map(|x| x / back.g);
        close(got, want, 1e-12, "counts import");
    }
}

// ---------------------------------------------------------------- C header

/// Compile `header` with a driver whose `main` body is `body` (gcc, warnings denied) and run
/// it: its stdout, one line of numbers per printed line.
fn run_c(header: &str, body: &str, dir: &Path) -> Vec<Vec<f64>> {
    std::fs::write(dir.join("accel.h"), header).unwrap();
    let driver = format!(
        "#include <stdio.h>\n#include \"accel.h\"\nint main(void)\n{{\n{body}    return 0;\n}}\n"
    );
    std::fs::write(dir.join("driver.c"), driver).unwrap();
    let out = Command::new("gcc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
            "driver.c",
            "-o",
            "driver",
        ])
        .current_dir(dir)
        .output()
        .expect("gcc runs (the C export is tested with gcc)");
    assert!(
        out.status.success(),
        "gcc -std=c99 -Wall -Wextra -Werror failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(dir.join("driver")).output().unwrap();
    assert!(run.status.success());
    String::from_utf8(run.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn run_c_driver(header: &str, inputs: &[[f64; 3]], dir: &Path) -> Vec<[f64; 6]> {
    let mut body = String::from("    static const double IN[][3] = {\n");
    for r in inputs {
        body.push_str(&format!(
            "        {{ {:e}, {:e}, {:e} }},\n",
            r[0], r[1], r[2]
        ));
    }
    body.push_str(&format!(
        "    }};\n    int i;\n    for (i = 0; i < {}; i++) {{\n        double f[3];\n        float a[3], g[3];\n        accel_correct(IN[i], f);\n        a[0] = (float)IN[i][0]; a[1] = (float)IN[i][1]; a[2] = (float)IN[i][2];\n        accel_correct_f(a, g);\n        printf(\"%.17g %.17g %.17g %.9g %.9g %.9g\\n\", f[0], f[1], f[2], (double)g[0], (double)g[1], (double)g[2]);\n    }}\n",
        inputs.len()
    ));
    run_c(header, &body, dir)
        .into_iter()
        .map(|v| std::array::from_fn(|i| v[i]))
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("export-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn c_header_compiles_warning_free_and_matches_apply() {
    let cal = example();
    let e = export(&cal, Format::CHeader, &ExportOptions::default()).unwrap();
    assert!(e.text.contains("static const double ACCEL_BIAS[3]"));
    assert!(e.text.contains("No gyro calibration"));
    assert!(!e.text.contains("#include"), "the header needs no library");
    let inputs = readings(&cal, 200, 5);
    let out = run_c_driver(&e.text, &inputs, &scratch("c"));
    assert_eq!(out.len(), inputs.len());
    for (raw, o) in inputs.iter().zip(&out) {
        let want = cal.model.correct(*raw);
        close([o[0], o[1], o[2]], want, 1e-12, "C double");
        close([o[3], o[4], o[5]], want, 1e-6, "C float");
    }
    // In another output unit (g), with another name.
    let o = ExportOptions::default()
        .output_unit(Some(AccelUnit::G))
        .name(Some("imu0".into()));
    let e = export(&cal, Format::CHeader, &o).unwrap();
    assert!(e.text.contains("static inline void imu0_correct(") && e.text.contains("IMU0_INVERSE"));
}

// ---------------------------------------------------------------- Rust

/// Paste `code` into a scratch crate depending on accalib-model, with `main_body` as its
/// `main` (warnings denied), run it and return its stdout.
fn run_pasted_rust(code: &str, main_body: &str, dir: &Path) -> String {
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../accalib-model");
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"pasted\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n[dependencies]\naccalib-model = {{ path = {:?}, default-features = false }}\n\n[workspace]\n",
            model.canonicalize().unwrap()
        ),
    )
    .unwrap();
    let main = format!("#![deny(warnings)]\n{code}\nfn main() {{\n{main_body}}}\n");
    std::fs::write(dir.join("src/main.rs"), main).unwrap();
    let out = Command::new(env!("CARGO"))
        .args(["run", "--quiet", "--offline"])
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the pasted Rust export does not build or run:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn rust_export_compiles_against_accalib_model_and_matches_apply() {
    let cal = example();
    let e = export(&cal, Format::Rust, &ExportOptions::default()).unwrap();
    let inputs = readings(&cal, 50, 6);
    let mut main = String::from("    ACCEL.check(1e-12).expect(\"a consistent model\");\n");
    for r in &inputs {
        main.push_str(&format!(
            "    {{ let f = ACCEL.correct([{:e}, {:e}, {:e}]); let g = ACCEL_F32.correct([{:e}f32, {:e}f32, {:e}f32]); println!(\"{{:e}} {{:e}} {{:e}} {{:e}} {{:e}} {{:e}}\", f[0], f[1], f[2], g[0], g[1], g[2]); }}\n",
            r[0], r[1], r[2], r[0], r[1], r[2]
        ));
    }
    let text = run_pasted_rust(&e.text, &main, &scratch("rust"));
    for (raw, line) in inputs.iter().zip(text.lines()) {
        let v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        let want = cal.model.correct(*raw);
        close([v[0], v[1], v[2]], want, 1e-12, "Rust f64");
        close([v[3], v[4], v[5]], want, 1e-6, "Rust f32");
    }
}

// ---------------------------------------------------------------- per-axis formats

fn px4_values(text: &str) -> ([f64; 3], [f64; 3]) {
    let mut off = [f64::NAN; 3];
    let mut scale = [f64::NAN; 3];
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let cols: Vec<&str> = line.split('\t').collect();
        assert_eq!(cols.len(), 5, "{line}");
        assert_eq!((cols[0], cols[1], cols[4]), ("1", "1", "9"));
        // PX4 stores float32: parse as the autopilot does.
        let v = cols[3].parse::<f32>().unwrap() as f64;
        let axis = ["X", "Y", "Z"]
            .iter()
            .position(|a| cols[2].contains(&format!("_{a}")))
            .unwrap();
        if cols[2].ends_with("OFF") {
            off[axis] = v;
        } else {
            scale[axis] = v;
        }
    }
    (off, scale)
}

fn ardupilot_values(text: &str) -> ([f64; 3], [f64; 3]) {
    let mut off = [f64::NAN; 3];
    let mut scale = [f64::NAN; 3];
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let (name, v) = line.split_once(',').unwrap();
        let v = v.parse::<f32>().unwrap() as f64;
        let axis = ["_X", "_Y", "_Z"]
            .iter()
            .position(|a| name.ends_with(a))
            .unwrap();
        match &name[..11] {
            "INS_ACCOFFS" => off[axis] = v,
            "INS_ACCSCAL" => scale[axis] = v,
            other => panic!("{other}"),
        }
    }
    (off, scale)
}

/// The largest error of the per-axis correction over the sphere, by optimisation: the best of
/// 2,000 random directions refined by a shrinking random search.
fn true_worst_case(cal: &Calibration, off: [f64; 3], scale: [f64; 3], seed: u64) -> f64 {
    let err = |u: [f64; 3]| -> f64 {
        let f = u.map(|x| x * cal.g);
        let a = cal.model.predict(f);
        let e: [f64; 3] = std::array::from_fn(|i| (a[i] - off[i]) * scale[i] - f[i]);
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() / cal.g
    };
    let mut rng = Rng(seed);
    let mut best = [1.0, 0.0, 0.0];
    let mut value = 0.0;
    for _ in 0..2000 {
        let u = rng.unit();
        let v = err(u);
        if v > value {
            value = v;
            best = u;
        }
    }
    let mut step = 0.1;
    while step > 1e-9 {
        let mut improved = false;
        for _ in 0..50 {
            let d = rng.unit();
            let c: [f64; 3] = std::array::from_fn(|i| best[i] + step * d[i]);
            let n = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let c = c.map(|x| x / n);
            let v = err(c);
            if v > value {
                value = v;
                best = c;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    value
}

fn check_per_axis(format: Format, values: fn(&str) -> ([f64; 3], [f64; 3]), seed: u64) {
    let (cal, _) = simulated(seed);
    let e = export(&cal, format, &ExportOptions::default()).unwrap();
    let fit = e.per_axis.unwrap();
    let (off, scale) = values(&e.text);
    assert_eq!(
        (off, scale),
        (fit.offset, fit.scale),
        "the file holds the fit"
    );
    assert!(
        e.text.contains(&format!("{:.3e} g'", fit.worst_case)),
        "the worst case is in the file's comments"
    );
    assert!(
        fit.worst_case > 1e-4,
        "a rough block has a visible cross-axis error: {}",
        fit.worst_case
    );
    // 1,000 random orientations stay within the stated worst case.
    let mut rng = Rng(seed + 100);
    let mut seen = 0.0f64;
    for _ in 0..1000 {
        let u = rng.unit();
        let f = u.map(|x| x * cal.g);
        let a = cal.model.predict(f);
        let err: [f64; 3] = std::array::from_fn(|i| (a[i] - off[i]) * scale[i] - f[i]);
        let e = (err[0] * err[0] + err[1] * err[1] + err[2] * err[2]).sqrt() / cal.g;
        assert!(
            e <= fit.worst_case * (1.0 + 1e-9),
            "{e} > stated {}",
            fit.worst_case
        );
        seen = seen.max(e);
    }
    // The stated worst case is within 10% of the true one (found by optimisation).
    let truth = true_worst_case(&cal, off, scale, seed + 200);
    assert!(truth <= fit.worst_case * (1.0 + 1e-9));
    assert!(
        fit.worst_case <= 1.1 * truth,
        "stated {} vs true {truth}",
        fit.worst_case
    );
    assert!(seen <= truth * (1.0 + 1e-9));
    println!(
        "{format} seed {seed}: stated worst case {:.6e} g', true {truth:.6e} (ratio {:.9}), largest of 1,000 random {seen:.6e}",
        fit.worst_case,
        fit.worst_case / truth
    );
    // The scales are optimal: no per-axis scale found by a random search does better.
    let m = cal.model.matrix();
    let norm = |s: [f64; 3]| -> f64 {
        let e: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|j| s[i] * m[i][j] - if i == j { 1.0 } else { 0.0 })
        });
        nalgebra::Matrix3::from_fn(|i, j| e[i][j])
            .singular_values()
            .max()
    };
    let mut rng = Rng(seed + 300);
    let mut best = scale;
    let mut value = norm(best);
    let mut step = 1e-2;
    while step > 1e-10 {
        let mut improved = false;
        for _ in 0..60 {
            let c: [f64; 3] = std::array::from_fn(|i| best[i] + step * rng.next());
            let v = norm(c);
            if v < value {
                value = v;
                best = c;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    assert!(
        fit.matrix_part <= value * (1.0 + 1e-6) + 1e-7,
        "the exported scales ({}) are not the minimum ({value})",
        fit.matrix_part
    );
    // With the guarantee: the bound on the exported correction includes the worst case.
    let g = e.guaranteed_error.expect("the calibration has a guarantee");
    assert!(g >= fit.worst_case, "{g} < {}", fit.worst_case);
    assert!(e.text.contains("guaranteed:"), "{}", e.text);
}

#[test]
fn px4_per_axis_equations_stay_within_the_stated_worst_case() {
    check_per_axis(Format::Px4, px4_values, 11);
    check_per_axis(Format::Px4, px4_values, 12);
}

#[test]
fn ardupilot_per_axis_equations_stay_within_the_stated_worst_case() {
    check_per_axis(Format::Ardupilot, ardupilot_values, 13);
    check_per_axis(Format::Ardupilot, ardupilot_values, 14);
}

#[test]
fn per_axis_worst_case_of_a_single_skew_is_half_the_angle() {
    // A block with only φ12 = 2e-3 rad: Z has z12 = z21 ≈ −φ/2, and the per-axis worst case is
    // |φ|/2 to first order (docs/method.md 9.2).
    let phi = 2e-3;
    let gram = accalib_core::method::param::scale_skew_to_gram(&[0.0; 3], &[phi, 0.0, 0.0]);
    let p = nalgebra::Matrix3::from_fn(|i, j| gram[i][j]).symmetric_eigen();
    let sqrt = p.eigenvectors
        * nalgebra::Matrix3::from_diagonal(&p.eigenvalues.map(f64::sqrt))
        * p.eigenvectors.transpose();
    let mut cal = example();
    cal.model = TriadModel::new(
        [0.01, 0.02, 0.03],
        std::array::from_fn(|i| std::array::from_fn(|j| sqrt[(i, j)])),
    )
    .unwrap();
    cal.guaranteed = None;
    let e = export(&cal, Format::Px4, &ExportOptions::default()).unwrap();
    let w = e.per_axis.unwrap().worst_case;
    assert!(
        (w - phi / 2.0).abs() < 1e-6 * phi + 1e-7,
        "{w} vs {}",
        phi / 2.0
    );
    assert!(e.guaranteed_error.is_none());
}

#[test]
fn guaranteed_bounds_hold_against_the_truth() {
    for seed in [21, 22, 23] {
        let (cal, truth) = simulated(seed);
        let mut rng = Rng(seed);
        for format in [Format::Imucal, Format::Px4] {
            let e = export(&cal, format, &ExportOptions::default()).unwrap();
            let bound = e.guaranteed_error.unwrap();
            let (c, o) = match &e.per_axis {
                Some(p) => (
                    std::array::from_fn(|i| {
                        std::array::from_fn(|j| if i == j { p.scale[i] } else { 0.0 })
                    }),
                    p.offset,
                ),
                None => (cal.model.inverse(), cal.model.bias()),
            };
            for _ in 0..500 {
                let u = rng.unit();
                let f = u.map(|x| x * truth.g_true);
                let a: [f64; 3] = std::array::from_fn(|i| {
                    (0..3).map(|j| truth.matrix[i][j] * f[j]).sum::<f64>() + truth.bias[i]
                });
                let d = [a[0] - o[0], a[1] - o[1], a[2] - o[2]];
                let fh = mul(&c, d);
                let err =
                    ((fh[0] - f[0]).powi(2) + (fh[1] - f[1]).powi(2) + (fh[2] - f[2]).powi(2))
                        .sqrt()
                        / truth.g_true;
                assert!(
                    err <= bound,
                    "{format}: error {err} above the guaranteed {bound}"
                );
            }
        }
        // Without a guarantee there is no bound.
        let mut plain = cal.clone();
        plain.guaranteed = None;
        assert!(correction_error_bound(&plain, &nalgebra::Matrix3::identity()).is_none());
    }
}

// ---------------------------------------------------------------- OpenVINS, ROS imu_calib

fn yaml_rows(text: &str, key: &str) -> [[f64; 3]; 3] {
    let lines: Vec<&str> = text.lines().collect();
    let i = lines
        .iter()
        .position(|l| l.trim() == format!("{key}:"))
        .unwrap();
    std::array::from_fn(|r| {
        let row = lines[i + 1 + r]
            .trim()
            .trim_start_matches("- [")
            .trim_end_matches(']');
        let v: Vec<f64> = row.split(',').map(|x| x.trim().parse().unwrap()).collect();
        [v[0], v[1], v[2]]
    })
}

fn yaml_list(text: &str, key: &str) -> Vec<f64> {
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{key}:")))
        .unwrap();
    let inner = line.split_once('[').unwrap().1.split_once(']').unwrap().0;
    inner
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect()
}

#[test]
fn openvins_equation_reproduces_apply_and_imports_back() {
    let (cal, _) = simulated(31);
    let e = export(&cal, Format::Openvins, &ExportOptions::default()).unwrap();
    assert!(e.text.starts_with("%YAML:1.0\n"));
    let ta = yaml_rows(&e.text, "Ta");
    let r_imu_to_acc = yaml_rows(&e.text, "R_IMUtoACC");
    assert_eq!(
        yaml_rows(&e.text, "Tw"),
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    );
    let bias = yaml_list(&e.text, "accalib_accelerometer_bias");
    // OpenVINS (kalibr model): Da = lower triangle of inv(Ta), a = R_IMUtoACC^T Da (a_m - b).
    let da = inv(&ta);
    for i in 0..3 {
        for j in i + 1..3 {
            assert_eq!(ta[i][j], 0.0);
            assert!(da[i][j].abs() < 1e-15, "inv(Ta) is lower triangular");
        }
    }
    let rt: [[f64; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r_imu_to_acc[j][i]));
    for raw in readings(&cal, 50, 7) {
        let d = [raw[0] - bias[0], raw[1] - bias[1], raw[2] - bias[2]];
        close(
            mul(&rt, mul(&da, d)),
            cal.model.correct(raw),
            1e-13,
            "openvins",
        );
    }
    assert!(
        e.notes
            .iter()
            .any(|n| n.contains("estimates the accelerometer bias online"))
    );
    let back = import(
        &e.text,
        Format::Openvins,
        &ImportOptions::default(),
        "k.yaml",
    )
    .unwrap();
    for raw in readings(&cal, 20, 8) {
        close(
            back.calibration.model.correct(raw),
            cal.model.correct(raw),
            1e-12,
            "openvins import",
        );
    }
    // A Kalibr file without accalib's bias key imports with zero bias, and says so.
    let no_bias: String = e
        .text
        .lines()
        .filter(|l| !l.contains("accalib_accelerometer_bias"))
        .map(|l| format!("{l}\n"))
        .collect();
    let back = import(
        &no_bias,
        Format::Openvins,
        &ImportOptions::default(),
        "k.yaml",
    )
    .unwrap();
    assert_eq!(back.calibration.model.bias(), [0.0; 3]);
    assert!(back.notes.iter().any(|n| n.contains("zero bias")));
}

#[test]
fn ros_imu_calib_equation_reproduces_apply_and_imports_back() {
    let (cal, _) = simulated(32);
    let e = export(&cal, Format::RosImuCalib, &ExportOptions::default()).unwrap();
    let sm = yaml_list(&e.text, "SM");
    let bias = yaml_list(&e.text, "bias");
    assert_eq!((sm.len(), bias.len()), (9, 3));
    // imu_calib: corrected = SM * raw - bias, SM row-major.
    for raw in readings(&cal, 50, 9) {
        let c: [f64; 3] =
            std::array::from_fn(|i| (0..3).map(|j| sm[3 * i + j] * raw[j]).sum::<f64>() - bias[i]);
        close(c, cal.model.correct(raw), 1e-13, "imu_calib");
    }
    let back = import(
        &e.text,
        Format::RosImuCalib,
        &ImportOptions::default(),
        "c.yaml",
    )
    .unwrap();
    let c = back.calibration;
    for i in 0..3 {
        assert!((c.model.bias()[i] - cal.model.bias()[i]).abs() < 1e-12);
        for j in 0..3 {
            assert!((c.model.matrix()[i][j] - cal.model.matrix()[i][j]).abs() < 1e-13);
        }
    }
    // The block style yaml-cpp writes reads as well.
    let block = format!(
        "SM:\n{}bias:\n{}",
        sm.iter()
            .map(|v| format!("  - {v:e}\n"))
            .collect::<String>(),
        bias.iter()
            .map(|v| format!("  - {v:e}\n"))
            .collect::<String>()
    );
    let back = import(
        &block,
        Format::RosImuCalib,
        &ImportOptions::default(),
        "b.yaml",
    )
    .unwrap();
    for raw in readings(&cal, 10, 10) {
        close(
            back.calibration.model.correct(raw),
            cal.model.correct(raw),
            1e-12,
            "block style",
        );
    }
}

#[test]
fn import_of_a_rotated_peer_calibration_keeps_the_norm_and_names_the_rotation() {
    // A ROS file whose corrected frame is rotated by 0.01 rad about z from Op*.
    let (cal, _) = simulated(33);
    let (c, s) = (0.01f64.cos(), 0.01f64.sin());
    let q = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
    let sm: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).map(|k| q[i][k] * cal.model.inverse()[k][j]).sum())
    });
    let bias = mul(&sm, cal.model.bias());
    let text = format!(
        "SM: [{}]\nbias: [{}, {}, {}]\n",
        sm.iter()
            .flatten()
            .map(|v| format!("{v:e}"))
            .collect::<Vec<_>>()
            .join(", "),
        bias[0],
        bias[1],
        bias[2]
    );
    let back = import(
        &text,
        Format::RosImuCalib,
        &ImportOptions::default(),
        "r.yaml",
    )
    .unwrap();
    assert!(
        back.notes
            .iter()
            .any(|n| n.contains("rotated by 1.000e-2 rad")),
        "{:?}",
        back.notes
    );
    for raw in readings(&cal, 20, 11) {
        close(
            back.calibration.model.correct(raw),
            cal.model.correct(raw),
            1e-12,
            "rotated import",
        );
    }
}

// ---------------------------------------------------------------- refusals

#[test]
fn ardupilot_refuses_offsets_and_scales_outside_its_ranges() {
    let mut cal = example();
    cal.model = TriadModel::new([3.6, 0.0, 0.0], cal.model.matrix()).unwrap();
    let e = export(&cal, Format::Ardupilot, &ExportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::NotRepresentable { format, .. } if format == "ardupilot"),
        "{e:?}"
    );
    let text = e.to_string();
    assert!(
        text.contains("INS_ACCOFFS_X would be 3.6000 m/s^2") && text.contains("+-3.5"),
        "{text}"
    );
    let mut cal = example();
    cal.model = TriadModel::new(
        [0.0; 3],
        [[1.3, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    )
    .unwrap();
    let e = export(&cal, Format::Ardupilot, &ExportOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("INS_ACCSCAL_X would be 0.7692") && text.contains("0.8 to 1.2"),
        "{text}"
    );
    // PX4 takes the same calibration (it has no such range).
    assert!(export(&cal, Format::Px4, &ExportOptions::default()).is_ok());
}

#[test]
fn counts_cannot_go_to_formats_that_read_mps2() {
    let mut cal = example();
    cal.g = 16384.0;
    for f in [
        Format::Px4,
        Format::Ardupilot,
        Format::Openvins,
        Format::RosImuCalib,
    ] {
        let e = export(&cal, f, &ExportOptions::default()).unwrap_err();
        assert!(matches!(e, Error::NotRepresentable { .. }), "{f}: {e:?}");
        assert!(e.to_string().contains("already converted to m/s^2"), "{e}");
    }
}

#[test]
fn options_that_do_not_fit_are_refused() {
    let cal = example();
    let e = export(
        &cal,
        Format::Px4,
        &ExportOptions::default().unit(Some(AccelUnit::G)),
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::InvalidOption { option, .. } if option == "unit"),
        "{e:?}"
    );
    assert!(e.to_string().contains("look like m/s^2"), "{e}");
    let e = export(
        &cal,
        Format::Px4,
        &ExportOptions::default().output_unit(Some(AccelUnit::G)),
    )
    .unwrap_err();
    assert!(e.to_string().contains("fixed output unit"), "{e}");
    let e = export(
        &cal,
        Format::CHeader,
        &ExportOptions::default().name(Some("3d".into())),
    )
    .unwrap_err();
    assert!(e.to_string().contains("is not an identifier"), "{e}");
    let e = export(
        &cal,
        Format::CHeader,
        &ExportOptions::default().output_unit(Some(AccelUnit::Counts)),
    )
    .unwrap_err();
    assert!(e.to_string().contains("counts as the output unit"), "{e}");
    let e = export(
        &cal,
        Format::Imucal,
        &ExportOptions::default().gravity_mps2(1.0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("between 9.7 and 9.9"), "{e}");
}

#[test]
fn formats_without_a_full_model_as_data_are_not_imported() {
    for f in [
        Format::Px4,
        Format::Ardupilot,
        Format::CHeader,
        Format::Rust,
    ] {
        let e = import("x", f, &ImportOptions::default(), "x").unwrap_err();
        assert!(
            matches!(&e, Error::InvalidOption { option, .. } if option == "format"),
            "{e:?}"
        );
        assert!(e.to_string().contains("cannot be imported"), "{e}");
    }
}

#[test]
fn bad_peer_files_are_refused_with_what_is_wrong() {
    let o = ImportOptions::default();
    let e = import("{\"cal_type\": \"Ferraris\"}", Format::Imucal, &o, "a.json").unwrap_err();
    assert!(e.to_string().contains("no `_format_version`"), "{e}");
    let e = import(
        "{\"_format_version\": \"3.0.0\"}",
        Format::Imucal,
        &o,
        "a.json",
    )
    .unwrap_err();
    assert!(e.to_string().contains("version `3.0.0`"), "{e}");
    let cal = example();
    let text = export(&cal, Format::Imucal, &ExportOptions::default())
        .unwrap()
        .text;
    let e = import(
        &text.replace("\"K_a\"", "\"K_x\""),
        Format::Imucal,
        &o,
        "a.json",
    )
    .unwrap_err();
    assert!(e.to_string().contains("has no `K_a`"), "{e}");
    let counts = text.replace("\"from_acc_unit\": \"m/s^2\"", "\"from_acc_unit\": \"g\"");
    let e = import(&counts, Format::Imucal, &o, "a.json").unwrap_err();
    assert!(
        matches!(&e, Error::InvalidOption { option, .. } if option == "unit"),
        "{e:?}"
    );
    assert!(e.to_string().contains("scale error"), "{e}");
    let null_unit = text.replace("\"from_acc_unit\": \"m/s^2\"", "\"from_acc_unit\": null");
    let e = import(&null_unit, Format::Imucal, &o, "a.json").unwrap_err();
    assert!(e.to_string().contains("does not say the unit"), "{e}");
    assert!(
        import(
            &null_unit,
            Format::Imucal,
            &o.clone().unit(Some(AccelUnit::MetersPerSecond2)),
            "a.json"
        )
        .is_ok()
    );
    let e = import(
        "SM: [1, 0, 0]\nbias: [0, 0, 0]\n",
        Format::RosImuCalib,
        &o,
        "r.yaml",
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Parse { line: Some(1), .. })
            && e.to_string().contains("list of 9 numbers"),
        "{e}"
    );
    let e = import(
        "imu0:\n  Tw: [[1,0,0],[0,1,0],[0,0,1]]\n",
        Format::Openvins,
        &o,
        "k.yaml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("no `Ta`"), "{e}");
    let e = import(
        "imu0:\n  Ta: [[1,0,0],[0,1,0],[0,0,1]]\n  R_IMUtoACC: [[2,0,0],[0,1,0],[0,0,1]]\n",
        Format::Openvins,
        &o,
        "k.yaml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("not a rotation"), "{e}");
}

// ---------------------------------------------------------------- stated bounds (issue 20)

/// The numbers an export states after `marker` (`at most X g' (Y m/s^2)`), in its file text
/// and its notes.
fn stated_after(e: &accalib_core::io::export::Export, marker: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for line in e.text.lines().chain(e.notes.iter().map(String::as_str)) {
        let mut rest = line;
        while let Some(i) = rest.find(marker) {
            rest = &rest[i + marker.len()..];
            let first: String = rest.chars().take_while(|c| !c.is_whitespace()).collect();
            let second = rest
                .split_once("g' (")
                .map(|(_, r)| {
                    r.chars()
                        .take_while(|c| !c.is_whitespace())
                        .collect::<String>()
                })
                .unwrap_or_default();
            out.push((first.parse().unwrap(), second.parse().unwrap()));
        }
    }
    out
}

/// Every export (PX4, ArduPilot, C, Rust, imucal, OpenVINS, ROS): every bound it states, in
/// its comments and its notes, is at least the value it stands for (rounded up, never to the
/// nearest: 1.17621e-2 is stated as 1.177e-2, not 1.176e-2).
#[test]
fn every_stated_bound_is_at_least_its_value() {
    for (what, cal) in [
        ("example", example()),
        ("seed 41", simulated(41).0),
        ("seed 42", simulated(42).0),
    ] {
        let mps2 = AccelUnit::infer(cal.g).in_mps2().unwrap();
        for format in Format::ALL {
            let e = export(&cal, format, &ExportOptions::default()).unwrap();
            let guaranteed = e.guaranteed_error.expect("a guaranteed calibration");
            let stated = stated_after(&e, "correction is at most ");
            assert!(
                !stated.is_empty(),
                "{what} {format}: no guaranteed bound stated"
            );
            for (g_units, si) in stated {
                assert!(
                    g_units >= guaranteed,
                    "{what} {format}: {g_units:e} < {guaranteed:e}"
                );
                let want = guaranteed * cal.g * mps2;
                assert!(si >= want, "{what} {format}: {si:e} m/s^2 < {want:e}");
            }
            if let Some(p) = &e.per_axis {
                let stated = stated_after(&e, "costs at most ");
                assert!(!stated.is_empty(), "{what} {format}: no worst case stated");
                for (g_units, si) in stated {
                    assert!(
                        g_units >= p.worst_case,
                        "{what} {format}: {g_units:e} < {:e}",
                        p.worst_case
                    );
                    let want = p.worst_case * cal.g * mps2;
                    assert!(si >= want, "{what} {format}: {si:e} m/s^2 < {want:e}");
                }
            }
        }
    }
}

// ---------------------------------------------------------------- the gyro in the exports

fn real(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/real")
        .join(name)
}

/// imucal's Ferraris session with its section list: an accelerometer and a gyro (deg/s) with
/// an estimated g-sensitivity, readings in m/s².
fn imu_calibration() -> Calibration {
    use accalib_core::gyro::{GyroOptions, GyroUnit, ImuOptions, calibrate_imu};
    use accalib_core::recording::{
        Column, Intervals, RawUnits, ReadOptions, RecordingSource, TextSource, Triad, read_sections,
    };
    let name = |n: &str| Column::Name(n.into());
    let source = RecordingSource::Text(TextSource {
        path: real("imucal_example_ferraris_session.csv"),
        format: ReadOptions::default()
            .index_column(Some(name("n_samples")))
            .rate_hz(Some(102.4))
            .triads(vec![
                Triad::accel("accel", [name("acc_x"), name("acc_y"), name("acc_z")]),
                Triad::gyro("gyro", [name("gyr_x"), name("gyr_y"), name("gyr_z")]),
            ]),
        companions: Vec::new(),
    });
    let sections = read_sections(&real("imucal_example_ferraris_session_list.json")).unwrap();
    let imu = calibrate_imu(
        &source,
        &Intervals::Given(sections),
        &accalib_core::PlanChoice::Plan(Plan::six()),
        RawUnits::Physical,
        9.81,
        &CalibrateRequest::default(),
        &ImuOptions::new(GyroOptions::new(GyroUnit::DegPerSecond)),
        &mut |_| {},
    )
    .unwrap();
    let cal = imu.accel.calibration;
    assert!(cal.gyro.as_ref().unwrap().model.g_sensitivity().is_some());
    cal
}

/// Raw accelerometer and gyro readings of the calibration's model at random attitudes and
/// rates (deg/s-sized).
fn imu_readings(cal: &Calibration, n: usize, seed: u64) -> Vec<([f64; 3], [f64; 3])> {
    let gyro = cal.gyro.as_ref().unwrap();
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let f = rng.unit().map(|x| x * cal.g);
            let w = [rng.next(), rng.next(), rng.next()];
            (cal.model.predict(f), gyro.model.predict(w, f))
        })
        .collect()
}

/// The C header and the Rust code carry the gyro's g-sensitivity: their corrections, given
/// the corrected specific force, reproduce accalib's ω = M⁻¹ (r − b − G f).
#[test]
fn code_exports_carry_the_gyro_g_sensitivity() {
    let cal = imu_calibration();
    let gyro = cal.gyro.as_ref().unwrap();
    let inputs = imu_readings(&cal, 40, 9);
    let c = export(&cal, Format::CHeader, &ExportOptions::default()).unwrap();
    assert!(
        c.text
            .contains("static const double ACCEL_GYRO_G_SENSITIVITY[3][3]")
    );
    assert!(
        !c.notes.iter().any(|n| n.contains("is not in it")),
        "{:?}",
        c.notes
    );
    let mut body = String::new();
    for (a, r) in &inputs {
        body.push_str(&format!(
            "    {{\n        const double a[3] = {{ {:e}, {:e}, {:e} }};\n        const double r[3] = {{ {:e}, {:e}, {:e} }};\n        double f[3], w[3];\n        float af[3], rf[3], ff[3], wf[3];\n        int k;\n        accel_correct(a, f);\n        accel_gyro_correct(r, f, w);\n        for (k = 0; k < 3; k++) {{ af[k] = (float)a[k]; rf[k] = (float)r[k]; }}\n        accel_correct_f(af, ff);\n        accel_gyro_correct_f(rf, ff, wf);\n        printf(\"%.17g %.17g %.17g %.9g %.9g %.9g\\n\", w[0], w[1], w[2], (double)wf[0], (double)wf[1], (double)wf[2]);\n    }}\n",
            a[0], a[1], a[2], r[0], r[1], r[2]
        ));
    }
    let out = run_c(&c.text, &body, &scratch("c-gyro"));
    assert_eq!(out.len(), inputs.len());
    for ((a, r), o) in inputs.iter().zip(&out) {
        let want = gyro.model.correct(*r, cal.model.correct(*a));
        close([o[0], o[1], o[2]], want, 1e-10, "C gyro double");
        close([o[3], o[4], o[5]], want, 1e-4, "C gyro float");
    }

    let rs = export(&cal, Format::Rust, &ExportOptions::default()).unwrap();
    assert!(rs.text.contains("accalib_model::GyroModel<f64>"));
    let mut main = String::from(
        "    ACCEL_GYRO.check(1e-9).expect(\"a consistent gyro model\");\n    assert!(ACCEL_GYRO.g_sensitivity().is_some());\n",
    );
    for (a, r) in &inputs {
        main.push_str(&format!(
            "    {{ let w = ACCEL_GYRO.correct([{:e}, {:e}, {:e}], ACCEL.correct([{:e}, {:e}, {:e}])); println!(\"{{:e}} {{:e}} {{:e}}\", w[0], w[1], w[2]); }}\n",
            r[0], r[1], r[2], a[0], a[1], a[2]
        ));
    }
    let text = run_pasted_rust(&rs.text, &main, &scratch("rust-gyro"));
    for ((a, r), line) in inputs.iter().zip(text.lines()) {
        let v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        let want = gyro.model.correct(*r, cal.model.correct(*a));
        close([v[0], v[1], v[2]], want, 1e-10, "Rust gyro");
    }
}

fn transpose(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

fn lower(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| if j <= i { m[i][j] } else { 0.0 }))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// OpenVINS's own equations (`VioManagerOptions::print_and_load_state`, `Propagator`):
/// Dw = inv(Tw) and Da = inv(Ta), their lower triangles kept (model kalibr),
/// R_GYROtoIMU = R_IMUtoGYROᵀ, R_ACCtoIMU = R_IMUtoACCᵀ, and
/// a = R_ACCtoIMU Da (a_m − b_a), ω = R_GYROtoIMU Dw (ω_m − b_g − Tg a), ω_m in rad/s (the
/// driver's conversion by the nominal scale). With a gyro frame rotated by 0.4 rad against the
/// accelerometer's (so that R_IMUtoGYRO and its transpose differ by far more than the
/// tolerance), the file reproduces accalib's corrected rate, the other convention does not,
/// and the import carries the accelerometer back and says the gyro section is not imported.
#[test]
fn openvins_gyro_convention_follows_openvins_and_round_trips() {
    let mut cal = imu_calibration();
    let rotation = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(nalgebra::Vector3::new(1.0, -2.0, 0.5)),
        0.4,
    );
    {
        let g = cal.gyro.as_mut().unwrap();
        let m = nalgebra::Matrix3::from_fn(|i, j| g.model.matrix()[i][j]);
        let turned = rotation.matrix() * m;
        let turned = std::array::from_fn(|i| std::array::from_fn(|j| turned[(i, j)]));
        g.model =
            accalib_core::gyro::GyroModel::new(g.model.bias(), turned, g.model.g_sensitivity())
                .unwrap();
    }
    let gyro = cal.gyro.clone().unwrap();
    let nominal = gyro.unit.per_rad_s();
    let e = export(&cal, Format::Openvins, &ExportOptions::default()).unwrap();
    let (ta, r_acc) = (yaml_rows(&e.text, "Ta"), yaml_rows(&e.text, "R_IMUtoACC"));
    let (tw, r_gyro, tg) = (
        yaml_rows(&e.text, "Tw"),
        yaml_rows(&e.text, "R_IMUtoGYRO"),
        yaml_rows(&e.text, "Tg"),
    );
    let b_a = yaml_list(&e.text, "accalib_accelerometer_bias");
    let b_g = yaml_list(&e.text, "accalib_gyro_bias");
    let (da, dw) = (lower(&inv(&ta)), lower(&inv(&tw)));
    let mut worst_other: f64 = 0.0;
    for (a_m, raw) in imu_readings(&cal, 50, 11) {
        let a_hat = mul(
            &transpose(&r_acc),
            mul(&da, sub(a_m, [b_a[0], b_a[1], b_a[2]])),
        );
        let w_m = raw.map(|x| x / nominal);
        let d = sub(sub(w_m, [b_g[0], b_g[1], b_g[2]]), mul(&tg, a_hat));
        let w = mul(&transpose(&r_gyro), mul(&dw, d));
        let want = gyro.model.correct(raw, cal.model.correct(a_m));
        close(w, want, 1e-9, "OpenVINS gyro");
        let other = mul(&r_gyro, mul(&dw, d));
        let n = want.iter().map(|x| x * x).sum::<f64>().sqrt();
        worst_other = worst_other.max(
            (0..3)
                .map(|k| (other[k] - want[k]).abs())
                .fold(0.0, f64::max)
                / n,
        );
    }
    assert!(
        worst_other > 0.1,
        "the rotation does not tell R_IMUtoGYRO from its transpose ({worst_other:e})"
    );
    let back = import(
        &e.text,
        Format::Openvins,
        &ImportOptions::default(),
        "k.yaml",
    )
    .unwrap();
    for (a, _) in imu_readings(&cal, 20, 12) {
        close(
            back.calibration.model.correct(a),
            cal.model.correct(a),
            1e-12,
            "openvins import",
        );
    }
    assert!(back.calibration.gyro.is_none());
    let note = back
        .notes
        .iter()
        .find(|n| n.contains("gyro calibration"))
        .unwrap_or_else(|| panic!("no note on the gyro: {:?}", back.notes));
    assert!(
        note.contains("Tw") && note.contains("R_IMUtoGYRO") && note.contains("not imported"),
        "{note}"
    );
    // A file with the identity gyro imports without that note.
    let (plain, _) = simulated(31);
    let e = export(&plain, Format::Openvins, &ExportOptions::default()).unwrap();
    let back = import(
        &e.text,
        Format::Openvins,
        &ImportOptions::default(),
        "k.yaml",
    )
    .unwrap();
    assert!(
        !back.notes.iter().any(|n| n.contains("gyro calibration")),
        "{:?}",
        back.notes
    );
}
