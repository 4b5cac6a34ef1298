//! Issue 20, "no printed number optimistic": every bound, half-width and interval the command
//! line prints, read back, is at least (outside) the value it stands for in the machine
//! output: the calibration report against its own `--json`, the residual bounds, the gyro
//! table, `accalib bound` against its JSON, and the picture's captions.

mod common;

use common::*;
use serde_json::Value;

fn num(s: &str) -> f64 {
    s.trim()
        .parse()
        .unwrap_or_else(|e| panic!("`{s}` is not a number: {e}"))
}

/// The rows of the table under `heading` (the lines after its header, up to a blank line or
/// a line that is not indented), split at runs of two or more spaces.
fn table(text: &str, heading: &str) -> Vec<Vec<String>> {
    let start = text
        .find(&format!("\n{heading}\n"))
        .unwrap_or_else(|| panic!("no `{heading}` in:\n{text}"));
    text[start + heading.len() + 2..]
        .lines()
        .skip(1)
        .take_while(|l| {
            l.starts_with("  ") && !l.trim().is_empty() && !l.starts_with("  guaranteed")
        })
        .map(|l| {
            l.trim()
                .split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .map(String::from)
                .collect()
        })
        .collect()
}

#[test]
fn the_report_never_prints_a_bound_below_its_value() {
    let dir = scratch("printed-bounds");
    let input = example("rough18.csv");
    let text = accalib_in(&dir, &["calibrate", s(&input)]);
    text.expect_code(0);
    let json = accalib_in(&dir, &["calibrate", s(&input), "--json"]);
    let v: Value = serde_json::from_str(&json.stdout).unwrap();
    let g = &v["guaranteed"];
    let mut checked = 0;
    for row in table(&text.stdout, "Parameters") {
        let name = row[0].as_str();
        let iv = &g["intervals"];
        let (value, hw, want) = match name.split_once('_').unwrap() {
            ("bias", k) => {
                let i = k.parse::<usize>().unwrap() - 1;
                (v["bias"][i].as_f64(), g["bias"][i].as_f64(), &iv["bias"][i])
            }
            ("scale", k) => {
                let i = k.trim_start_matches("error_").parse::<usize>().unwrap() - 1;
                (
                    v["scale_error"][i].as_f64(),
                    g["scale_error"][i].as_f64(),
                    &iv["scale_error"][i],
                )
            }
            (_, k) => (
                v["skew_rad"][k].as_f64(),
                g["skew_rad"][k].as_f64(),
                &iv["skew_rad"][k],
            ),
        };
        let (value, hw) = (value.unwrap(), hw.unwrap());
        let (wlo, whi) = (want[0].as_f64().unwrap(), want[1].as_f64().unwrap());
        assert!(num(&row[2]) >= hw, "{name}: ± {} < {hw:e}", row[2]);
        // The half-width is the largest distance from the estimate to an end of the interval.
        assert!(
            value - hw <= wlo * (1.0 + 1e-12) + 1e-300 && value + hw >= whi * (1.0 - 1e-12),
            "{name}: {value:e} ± {hw:e} does not contain [{wlo:e}, {whi:e}]"
        );
        let (lo, hi) = row[3].trim_matches(['[', ']']).split_once(',').unwrap();
        assert!(
            num(lo) <= wlo && num(hi) >= whi,
            "{name}: {} for [{wlo:e}, {whi:e}]",
            row[3]
        );
        checked += 1;
    }
    assert_eq!(checked, 9);
    // The residuals' bounds (the fit's and the drop-one's).
    let rows = table(&text.stdout, "Residuals per position (relative to g')");
    assert_eq!(rows.len(), 18);
    for (row, r) in rows.iter().zip(v["residuals"].as_array().unwrap()) {
        for (cell, key) in [(5, "bound"), (7, "drop_one_bound")] {
            let want = r[key].as_f64().unwrap();
            let printed = if row[cell].starts_with("0 (exact)") {
                0.0
            } else {
                num(&row[cell])
            };
            assert!(
                printed >= want,
                "position {}: {key} {} < {want:e}",
                row[0],
                row[cell]
            );
            checked += 1;
        }
    }
    // The picture's captions: `name = value ± half-width`.
    accalib_in(&dir, &["calibrate", s(&input), "-o", "cal.json"]).expect_code(0);
    accalib_in(&dir, &["report", "cal.json", "-o", "cal.svg"]).expect_code(0);
    let svg = std::fs::read_to_string(dir.join("cal.svg")).unwrap();
    let caption = |name: &str| -> f64 {
        let at = svg.find(&format!("{name} = ")).unwrap();
        let rest = &svg[at..];
        let pm = rest.find("± ").unwrap();
        num(rest[pm + "± ".len()..].split([' ', '<']).next().unwrap())
    };
    assert!(caption("bias_1") >= g["bias"][0].as_f64().unwrap());
    assert!(caption("skew_13") >= g["skew_rad"]["13"].as_f64().unwrap());
    assert!(checked >= 9 + 36);
}

#[test]
fn bound_never_prints_a_bound_below_its_value() {
    for plan in ["optimal18", "six", "fourteen"] {
        let table = accalib(&["bound", "--plan", plan, "--noise", "1e-5", "--g", "9.80665"]);
        table.expect_code(0);
        let json = accalib(&[
            "bound", "--plan", plan, "--noise", "1e-5", "--format", "json",
        ]);
        let v: Value = serde_json::from_str(&json.stdout).unwrap();
        let csv = accalib(&[
            "bound", "--plan", plan, "--noise", "1e-5", "--format", "csv",
        ]);
        for (p, row) in v["params"].as_array().unwrap().iter().zip(
            table
                .stdout
                .lines()
                .filter(|l| l.starts_with("  ") && !l.trim_start().starts_with("parameter")),
        ) {
            let Some(b) = p["bound"].as_f64() else {
                continue;
            };
            let cells: Vec<&str> = row.split_whitespace().collect();
            assert!(
                num(cells[1]) >= b,
                "{plan} {}: {} < {b:e}",
                cells[0],
                cells[1]
            );
            assert!(num(cells[3]) >= b / 1e-5, "{plan} factor {}", cells[3]);
            let line = csv
                .stdout
                .lines()
                .find(|l| l.starts_with(cells[0]))
                .unwrap();
            assert!(
                num(line.split(',').nth(1).unwrap()) >= b,
                "{plan} csv: {line}"
            );
        }
    }
}

#[test]
fn the_gyro_table_never_prints_a_bound_below_its_value() {
    let dir = scratch("printed-gyro");
    let real = repo_root().join("tests/data/real");
    let session = real.join("imucal_example_ferraris_session.csv");
    let sections = real.join("imucal_example_ferraris_session_list.json");
    let args = [
        "calibrate",
        "--raw",
        s(&session),
        "--index-column",
        "n_samples",
        "--rate",
        "102.4",
        "--accel-columns",
        "acc_x,acc_y,acc_z",
        "--gyro-columns",
        "gyr_x,gyr_y,gyr_z",
        "--sections",
        s(&sections),
        "--plan",
        "six",
        "--g",
        "9.81",
        "--gyro-unit",
        "deg/s",
    ];
    let text = accalib_in(&dir, &args);
    text.expect_code(0);
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let v: Value = serde_json::from_str(&accalib_in(&dir, &with_json).stdout).unwrap();
    let iv = &v["gyro"]["intervals"];
    let start = text.stdout.find("± guaranteed (1st order)").unwrap();
    let rows: Vec<Vec<&str>> = text.stdout[start..]
        .lines()
        .skip(1)
        .take(12)
        .map(|l| l.split_whitespace().collect())
        .collect();
    let wanted: Vec<f64> = ["bias", "scale_error", "cross_axis"]
        .iter()
        .flat_map(|k| {
            iv[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
        })
        .collect();
    assert_eq!(wanted.len(), 12);
    for (row, want) in rows.iter().zip(&wanted) {
        assert!(num(row[2]) >= *want, "{}: {} < {want:e}", row[0], row[2]);
    }
    // The picture has the gyro panel: the motions' residual angles and each gyro bias and
    // scale error with its interval, the half-widths rounded up.
    let mut to_file = args.to_vec();
    to_file.extend(["-o", "imu.cal.json"]);
    accalib_in(&dir, &to_file).expect_code(0);
    accalib_in(&dir, &["report", "imu.cal.json", "-o", "imu.svg"]).expect_code(0);
    let svg = std::fs::read_to_string(dir.join("imu.svg")).unwrap();
    assert!(
        svg.contains("residual angle of each motion between poses"),
        "no gyro panel"
    );
    for (k, name) in ["gyro_bias_1", "gyro_bias_2", "gyro_bias_3"]
        .iter()
        .enumerate()
    {
        let at = svg
            .find(&format!("{name} = "))
            .unwrap_or_else(|| panic!("no {name} in the picture"));
        let rest = &svg[at..];
        let pm = rest.find("± ").unwrap();
        let printed = num(rest[pm + "± ".len()..].split([' ', '<']).next().unwrap());
        assert!(
            printed >= wanted[k],
            "{name}: {printed:e} < {:e}",
            wanted[k]
        );
    }
}
