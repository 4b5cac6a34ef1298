//! Throughput of the recording chain (issue 6): generate a 10-million-sample session as CSV
//! and as raw f32, then detect the static intervals and iterate, timing each and printing the
//! result. Run each step as its own process under `/usr/bin/time -v` for the peak memory:
//!
//! ```text
//! cargo build --release -p accalib-benches --bin recording_throughput
//! target/release/recording_throughput gen /tmp/rec 10000000
//! /usr/bin/time -v target/release/recording_throughput csv /tmp/rec/session.csv
//! /usr/bin/time -v target/release/recording_throughput bin /tmp/rec/session.f32 1000
//! ```
//!
//! The readers alone (docs/method.md 8.1): `gen-format DIR N FORMAT` writes the same session
//! (time, accelerometer, gyro) as `csv`, `mat` (MAT v5 -v7, compressed), `npy`, `mcap` (a ROS 2
//! bag, zstd chunks) or `ulog` (`sensor_combined` and `sensor_accel` per sample), and
//! `read FILE [T A1 A2 A3]` times one pass of the core's reader over it (accelerometer and
//! time; columns by index for MAT and NPY):
//!
//! ```text
//! target/release/recording_throughput gen-format /tmp/fmt 10000000 mat
//! /usr/bin/time -v target/release/recording_throughput read /tmp/fmt/session.mat 0 1 2 3
//! ```

use accalib_core::PlanChoice;
use accalib_core::recording::{
    BinaryType, Column, ReadOptions, RecordingSource, Triad, for_each_record, source_for_path,
};
use accalib_core::recording::{RawUnits, SegmentOptions, calibrate_recording};
use accalib_core::simulate::{SessionOptions, simulate_session};
use accalib_core::{CalibrateRequest, Noise, Plan, PriorBudget, Simulation};
use accalib_tests::formats::{ImuSample, write_mat, write_mcap, write_npy, write_ulog};
use std::io::Write;
use std::time::Instant;

fn usage() -> ! {
    eprintln!(
        "usage: recording_throughput gen DIR SAMPLES | csv FILE | bin FILE RATE_HZ | gen-format DIR SAMPLES csv|mat|npy|mcap|ulog | read FILE [T A1 A2 A3]"
    );
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("gen") if args.len() == 3 => {
            let dir = std::path::Path::new(&args[1]);
            let n: usize = args[2].parse().unwrap_or_else(|_| usage());
            std::fs::create_dir_all(dir).expect("create the output directory");
            let rate = 1000.0;
            let per_position = n as f64 / rate / 18.0;
            let opts = SessionOptions::default()
                .rate_hz(rate)
                .dwell_s(per_position - 2.5 - 0.5)
                .dwell_jitter_s(0.5)
                .initial_rest_s(0.0);
            let sim = Simulation::rough_stand(Plan::optimal18(), 1)
                .noise(Noise::Gaussian { sigma: 2e-4 });
            let s = simulate_session(&sim, &opts).expect("simulate");
            let mut csv = std::io::BufWriter::with_capacity(
                1 << 20,
                std::fs::File::create(dir.join("session.csv")).unwrap(),
            );
            writeln!(csv, "time,ax,ay,az,gx,gy,gz").unwrap();
            let mut bin = std::io::BufWriter::with_capacity(
                1 << 20,
                std::fs::File::create(dir.join("session.f32")).unwrap(),
            );
            for (t, r) in s.times.iter().zip(&s.readings) {
                writeln!(
                    csv,
                    "{:.3},{:.6},{:.6},{:.6},0.001,-0.002,0.0005",
                    t, r[0], r[1], r[2]
                )
                .unwrap();
                for v in r {
                    bin.write_all(&(*v as f32).to_le_bytes()).unwrap();
                }
            }
            println!(
                "wrote {} samples ({:.0} s at {rate} Hz)",
                s.times.len(),
                s.times.last().unwrap()
            );
        }
        Some("gen-format") if args.len() == 4 => {
            let dir = std::path::Path::new(&args[1]);
            let n: usize = args[2].parse().unwrap_or_else(|_| usage());
            std::fs::create_dir_all(dir).expect("create the output directory");
            let start = Instant::now();
            let rate = 1000.0;
            let per_position = n as f64 / rate / 18.0;
            let opts = SessionOptions::default()
                .rate_hz(rate)
                .dwell_s(per_position - 2.5 - 0.5)
                .dwell_jitter_s(0.5)
                .initial_rest_s(0.0);
            let sim = Simulation::rough_stand(Plan::optimal18(), 1)
                .noise(Noise::Gaussian { sigma: 2e-4 });
            let s = simulate_session(&sim, &opts).expect("simulate");
            let m = s.times.len();
            let gyro = |i: usize| [1e-3 * (i as f64 * 1e-3).sin(), -2e-3, 5e-4];
            match args[3].as_str() {
                "csv" => {
                    let mut csv = std::io::BufWriter::with_capacity(
                        1 << 20,
                        std::fs::File::create(dir.join("session.csv")).unwrap(),
                    );
                    writeln!(csv, "time,ax,ay,az,gx,gy,gz").unwrap();
                    for (i, (t, r)) in s.times.iter().zip(&s.readings).enumerate() {
                        let g = gyro(i);
                        writeln!(
                            csv,
                            "{t:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                            r[0], r[1], r[2], g[0], g[1], g[2]
                        )
                        .unwrap();
                    }
                }
                kind @ ("mat" | "npy") => {
                    let col = |c: usize, i: usize| match c {
                        0 => s.times[i],
                        1..=3 => s.readings[i][c - 1],
                        _ => gyro(i)[c - 4],
                    };
                    if kind == "mat" {
                        let data: Vec<f64> = (0..7)
                            .flat_map(|c| (0..m).map(move |i| col(c, i)))
                            .collect();
                        write_mat(&dir.join("session.mat"), &[("data", m, 7, &data)], true)
                            .unwrap();
                    } else {
                        let data: Vec<f64> = (0..m)
                            .flat_map(|i| (0..7).map(move |c| col(c, i)))
                            .collect();
                        write_npy(&dir.join("session.npy"), m, 7, &data).unwrap();
                    }
                }
                kind @ ("mcap" | "ulog") => {
                    let imu: Vec<ImuSample> = (0..m)
                        .map(|i| ImuSample {
                            t: s.times[i],
                            accel: s.readings[i],
                            gyro: gyro(i),
                        })
                        .collect();
                    let name = if kind == "mcap" {
                        "session.mcap"
                    } else {
                        "session.ulg"
                    };
                    let f = std::io::BufWriter::with_capacity(
                        1 << 20,
                        std::fs::File::create(dir.join(name)).unwrap(),
                    );
                    if kind == "mcap" {
                        write_mcap(f, "/imu/data", &imu, 1_733_050_000_000_000_000, &[]).unwrap();
                    } else {
                        let mut f = f;
                        write_ulog(&mut f, imu.into_iter(), 1_000_000).unwrap();
                    }
                }
                _ => usage(),
            }
            println!(
                "wrote {m} samples as {} in {:.1} s",
                args[3],
                start.elapsed().as_secs_f64()
            );
        }
        Some("read") if args.len() == 2 || args.len() == 6 => {
            let path = std::path::PathBuf::from(&args[1]);
            let mut options = ReadOptions::default();
            if args.len() == 6 {
                let idx: Vec<usize> = args[2..6]
                    .iter()
                    .map(|a| a.parse().unwrap_or_else(|_| usage()))
                    .collect();
                options = options
                    .time_column(Some(Column::Index(idx[0])))
                    .triads(vec![Triad::accel(
                        "accel",
                        [idx[1], idx[2], idx[3]].map(Column::Index),
                    )]);
            }
            let start = Instant::now();
            let source = source_for_path(&path, &options).unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(1)
            });
            let mut sum = 0.0;
            let info = for_each_record(&source, |t, a| {
                sum += t + a[0][0];
                Ok(true)
            })
            .unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(1)
            });
            let secs = start.elapsed().as_secs_f64();
            println!(
                "{}: {} rows read in {secs:.3} s: {:.2} M rows/s (checksum {sum:.6e})",
                path.display(),
                info.samples,
                info.samples as f64 / secs / 1e6
            );
        }
        Some(kind @ ("csv" | "bin")) => {
            let path = std::path::PathBuf::from(args.get(1).unwrap_or_else(|| usage()));
            let source = if kind == "csv" {
                RecordingSource::Csv {
                    path,
                    time_column: None,
                    accel_columns: None,
                    rate_hz: None,
                }
            } else {
                let rate: f64 = args
                    .get(2)
                    .and_then(|r| r.parse().ok())
                    .unwrap_or_else(|| usage());
                RecordingSource::Binary {
                    path,
                    dtype: BinaryType::F32,
                    channels: 3,
                    first_accel: 0,
                    rate_hz: rate,
                }
            };
            let request =
                CalibrateRequest::default().budget(Some(PriorBudget::default().noise(1e-5)));
            let start = Instant::now();
            let rc = calibrate_recording(
                &source,
                &PlanChoice::Plan(Plan::optimal18()),
                RawUnits::Physical,
                9.81,
                &SegmentOptions::default(),
                &request,
            )
            .unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(1)
            });
            let secs = start.elapsed().as_secs_f64();
            let seg = &rc.matched.segmentation;
            println!(
                "{kind}: {} samples, {} segments kept, detection + matching + calibration in {secs:.3} s ({:.1} M samples/s)",
                seg.samples,
                seg.kept().count(),
                seg.samples as f64 / secs / 1e6
            );
            println!("skew angles {:?}", rc.calibration.parameters.skew_rad);
        }
        _ => usage(),
    }
}
