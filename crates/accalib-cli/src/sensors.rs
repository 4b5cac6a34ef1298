//! `calibrate --raw` with several accelerometers in one recording (`--sensor NAME=A,B,C` or
//! `--accel-columns` more than once): one calibration per accelerometer from
//! [`accalib_core::recording::calibrate_sensors`], a report section each, and with
//! `-o OUT.json` one calibration file each, `OUT.NAME.json`, written all or none
//! ([`accalib_core::io::commit_all`]). `--json` prints `{"sensors": [{"name", "calibration"}]}`.
//!
//! Entry points: [`output_path`], [`SensorsOutput`], [`finish`].

use crate::error::{CliError, Context, EXIT_CHECK_FAILED, Result};
use crate::recording::{plan_name, render_matching, render_segments};
use accalib_core::PlanChoice;
use accalib_core::io::{AtomicFile, commit_all};
use accalib_core::recording::SensorCalibration;
use accalib_report::{ReportContext, calibration_report, check_failures};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `OUT.json` → `OUT.NAME.json` (the name before the extension, or appended without one).
pub fn output_path(out: &Path, name: &str) -> PathBuf {
    match (out.file_stem(), out.extension()) {
        (Some(stem), Some(ext)) => out.with_file_name(format!(
            "{}.{name}.{}",
            stem.to_string_lossy(),
            ext.to_string_lossy()
        )),
        _ => PathBuf::from(format!("{}.{name}", out.display())),
    }
}

/// Where the calibrations of several sensors go: `-o OUT.json` (one file per sensor, never
/// one of the input files) and `--json`.
pub struct SensorsOutput<'a> {
    /// `-o`: the calibration files' common name.
    pub output: Option<&'a Path>,
    /// The command's inputs (never overwritten) and `--force`.
    pub guard: &'a accalib_core::io::OutputGuard,
    /// `--json`: print the calibrations as JSON.
    pub json: bool,
}

/// Write every sensor's calibration file (all or none), print the reports (or the JSON) and
/// turn the checks of all sensors into the exit status.
pub fn finish(
    out: &SensorsOutput<'_>,
    input: &str,
    reading: &str,
    plan: &PlanChoice,
    sensors: &[SensorCalibration],
    request: &accalib_core::CalibrateRequest,
) -> Result<ExitCode> {
    let mut written = Vec::new();
    if let Some(file) = out.output {
        let paths: Vec<PathBuf> = sensors
            .iter()
            .map(|s| output_path(file, &s.triad.name))
            .collect();
        let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
        crate::io::check_outputs(out.guard, &refs)?;
        let mut files = Vec::new();
        for (s, path) in sensors.iter().zip(paths) {
            let mut f = AtomicFile::create_guarded(&path, out.guard)
                .context(|| "cannot write the calibration files".into())?;
            let mut text = s.result.calibration.to_json();
            text.push('\n');
            f.write_all(text.as_bytes())
                .context(|| format!("cannot write `{}`", path.display()))?;
            files.push(f);
            written.push(path);
        }
        commit_all(files).context(|| "cannot write the calibration files".into())?;
    }
    if out.json {
        let doc = serde_json::json!({
            "sensors": sensors.iter().map(|s| {
                let cal: serde_json::Value = serde_json::from_str(&s.result.calibration.to_json())
                    .unwrap_or(serde_json::Value::Null);
                serde_json::json!({"name": s.triad.name, "calibration": cal})
            }).collect::<Vec<_>>()
        });
        let mut text =
            serde_json::to_string_pretty(&doc).map_err(|e| CliError::Input(e.to_string()))?;
        text.push('\n');
        crate::io::print(&text)?;
    } else {
        let mut text = String::new();
        let _ = writeln!(
            text,
            "accalib calibration of {input}: {} accelerometers, one calibration each (the static intervals found on `{}`)",
            sensors.len(),
            sensors[0].triad.name
        );
        text.push_str(reading);
        for s in sensors {
            let cols: Vec<String> = s.triad.columns.iter().map(|c| c.to_string()).collect();
            let _ = writeln!(
                text,
                "\n=== accelerometer {} (columns {}) ===\n",
                s.triad.name,
                cols.join(",")
            );
            let rc = &s.result;
            let source = format!("{input} [{}]", s.triad.name);
            text.push_str(
                &calibration_report(
                    &rc.calibration,
                    &ReportContext {
                        source: Some(&source),
                        observations: Some(&rc.matched.observations),
                        request: Some(request),
                        gyro_rows: None,
                    },
                )
                .to_text(),
            );
            let _ = writeln!(text, "\nSegments of the recording");
            text.push_str(&render_segments(&rc.matched.segmentation));
            let _ = writeln!(text, "\nCoverage of plan {}", plan_name(plan));
            text.push_str(&render_matching(&rc.matched));
        }
        for p in &written {
            let _ = writeln!(text, "\nCalibration file written to {}", p.display());
        }
        crate::io::print(&text)?;
    }
    let mut failed = false;
    for s in sensors {
        for f in check_failures(&s.result.calibration, Some(request.options.tolerance)) {
            eprintln!("check failed: accelerometer {}: {f}", s.triad.name);
            failed = true;
        }
    }
    Ok(if failed {
        ExitCode::from(EXIT_CHECK_FAILED)
    } else {
        ExitCode::SUCCESS
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_paths_carry_the_sensor_name() {
        assert_eq!(
            output_path(Path::new("out/cal.json"), "imu2"),
            PathBuf::from("out/cal.imu2.json")
        );
        assert_eq!(output_path(Path::new("cal"), "a"), PathBuf::from("cal.a"));
    }
}
