//! Files of other loggers' formats, written the way those loggers write them, for the tests and
//! the benches (docs/method.md 8.1): MATLAB MAT v5 (plain and compressed, as `save -v6` / `-v7`
//! write them), NumPy `.npy` (by `npyz`) and `.npz`, ROS 2 bags in MCAP with
//! `sensor_msgs/msg/Imu` in CDR (by the `mcap` and `cdr` crates), PX4 ULog logs with
//! `sensor_combined` and `sensor_accel` as PX4's logger lays them out. None of these is a mock of
//! a reader: each is the format as its specification (and its owner's writer) defines it.

use std::io::{Seek, Write};
use std::path::Path;

/// One sample of an IMU: time (s), accelerometer (m/s²), gyro (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Time, s.
    pub t: f64,
    /// Accelerometer, m/s².
    pub accel: [f64; 3],
    /// Gyro, rad/s.
    pub gyro: [f64; 3],
}

fn pad8(v: &mut Vec<u8>) {
    while !v.len().is_multiple_of(8) {
        v.push(0);
    }
}

fn tag(v: &mut Vec<u8>, kind: u32, bytes: usize) {
    v.extend_from_slice(&kind.to_le_bytes());
    v.extend_from_slice(&(bytes as u32).to_le_bytes());
}

/// A MAT v5 miMATRIX element of a real double matrix (`rows` × `cols`, values column-major).
fn mat_matrix(name: &str, rows: usize, cols: usize, column_major: &[f64]) -> Vec<u8> {
    assert_eq!(column_major.len(), rows * cols);
    let mut body = Vec::new();
    // Array flags: miUINT32 (6), 8 bytes: class mxDOUBLE_CLASS (6), no flags; nzmax 0.
    tag(&mut body, 6, 8);
    body.extend_from_slice(&6u32.to_le_bytes());
    body.extend_from_slice(&0u32.to_le_bytes());
    // Dimensions: miINT32 (5).
    tag(&mut body, 5, 8);
    body.extend_from_slice(&(rows as i32).to_le_bytes());
    body.extend_from_slice(&(cols as i32).to_le_bytes());
    // Name: miINT8 (1).
    tag(&mut body, 1, name.len());
    body.extend_from_slice(name.as_bytes());
    pad8(&mut body);
    // Real part: miDOUBLE (9).
    tag(&mut body, 9, column_major.len() * 8);
    for v in column_major {
        body.extend_from_slice(&v.to_le_bytes());
    }
    pad8(&mut body);
    let mut out = Vec::new();
    tag(&mut out, 14, body.len());
    out.extend_from_slice(&body);
    out
}

/// The 128-byte header of a little-endian MAT v5 file.
fn mat_header() -> Vec<u8> {
    let mut h =
        b"MATLAB 5.0 MAT-file, Platform: GLNXA64, Created on: Mon Dec  1 10:00:00 2025".to_vec();
    h.resize(116, b' ');
    h.extend_from_slice(&[0u8; 8]);
    h.extend_from_slice(&0x0100u16.to_le_bytes());
    h.extend_from_slice(b"IM");
    h
}

/// Write a MAT v5 file of real double matrices (name, rows, cols, column-major values);
/// `compressed`: each variable in a miCOMPRESSED element, as `save -v7` does.
pub fn write_mat(
    path: &Path,
    vars: &[(&str, usize, usize, &[f64])],
    compressed: bool,
) -> std::io::Result<()> {
    let mut out = mat_header();
    for (name, rows, cols, data) in vars {
        let m = mat_matrix(name, *rows, *cols, data);
        if compressed {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(&m)?;
            let zbytes = z.finish()?;
            tag(&mut out, 15, zbytes.len());
            out.extend_from_slice(&zbytes);
        } else {
            out.extend_from_slice(&m);
        }
    }
    std::fs::write(path, out)
}

/// Write a 2-D float64 `.npy` (`rows` × `cols`, row-major values) with `npyz`.
pub fn write_npy(path: &Path, rows: usize, cols: usize, row_major: &[f64]) -> std::io::Result<()> {
    use npyz::WriterBuilder;
    let f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[rows as u64, cols as u64])
        .writer(f)
        .begin_nd()?;
    w.extend(row_major.iter().copied())?;
    w.finish()
}

/// The bytes of an `.npy` file with a given dtype description (`<f8`, `[('t', '<f8'), ...]`),
/// order and shape, and its raw data bytes (NPY format version 1.0).
pub fn npy_bytes(descr: &str, fortran: bool, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let shape_text = match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut dict = format!(
        "{{'descr': {descr}, 'fortran_order': {}, 'shape': {shape_text}, }}",
        if fortran { "True" } else { "False" }
    );
    let total = 10 + dict.len() + 1;
    let pad = (64 - total % 64) % 64;
    dict.push_str(&" ".repeat(pad));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.extend_from_slice(data);
    out
}

/// Write an `.npz` archive of `.npy` entries (name → bytes), stored or deflated as `np.savez`
/// and `np.savez_compressed` do.
pub fn write_npz(
    path: &Path,
    entries: &[(&str, Vec<u8>)],
    compressed: bool,
) -> std::io::Result<()> {
    let f = std::fs::File::create(path)?;
    let mut z = zip::ZipWriter::new(f);
    let options = zip::write::SimpleFileOptions::default().compression_method(if compressed {
        zip::CompressionMethod::Deflated
    } else {
        zip::CompressionMethod::Stored
    });
    for (name, bytes) in entries {
        z.start_file(format!("{name}.npy"), options)
            .map_err(std::io::Error::other)?;
        z.write_all(bytes)?;
    }
    z.finish().map_err(std::io::Error::other)?;
    Ok(())
}

/// `builtin_interfaces/msg/Time`.
#[derive(serde::Serialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

/// `std_msgs/msg/Header`.
#[derive(serde::Serialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}

#[derive(serde::Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(serde::Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

/// `sensor_msgs/msg/Imu`.
#[derive(serde::Serialize)]
struct Imu {
    header: Header,
    orientation: Quaternion,
    orientation_covariance: [f64; 9],
    angular_velocity: Vector3,
    angular_velocity_covariance: [f64; 9],
    linear_acceleration: Vector3,
    linear_acceleration_covariance: [f64; 9],
}

/// The `ros2msg` schema rosbag2 writes for `sensor_msgs/msg/Imu` (its definition and the
/// definitions it depends on).
pub const IMU_MSG: &str = "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n================================================================================\nMSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n================================================================================\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";

/// The CDR bytes of one `sensor_msgs/msg/Imu` at epoch time `t0 + s.t`.
pub fn imu_cdr(s: &ImuSample, t0_ns: i64, frame: &str) -> Vec<u8> {
    let ns = t0_ns + (s.t * 1e9).round() as i64;
    let m = Imu {
        header: Header {
            stamp: Time {
                sec: (ns.div_euclid(1_000_000_000)) as i32,
                nanosec: ns.rem_euclid(1_000_000_000) as u32,
            },
            frame_id: frame.to_string(),
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        orientation_covariance: [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        angular_velocity: Vector3 {
            x: s.gyro[0],
            y: s.gyro[1],
            z: s.gyro[2],
        },
        angular_velocity_covariance: [0.0; 9],
        linear_acceleration: Vector3 {
            x: s.accel[0],
            y: s.accel[1],
            z: s.accel[2],
        },
        linear_acceleration_covariance: [0.0; 9],
    };
    cdr::serialize::<_, _, cdr::CdrLe>(&m, cdr::Infinite).expect("an Imu serialises")
}

/// Write a ROS 2 bag in MCAP as rosbag2 does: the `sensor_msgs/msg/Imu` schema (`ros2msg`),
/// the IMU topic (CDR), other topics beside it (`(topic, schema name, payloads)`), chunks
/// compressed with zstd (rosbag2's default) and the summary; message times from `t0_ns`.
pub fn write_mcap<W: Write + Seek>(
    w: W,
    topic: &str,
    samples: &[ImuSample],
    t0_ns: i64,
    others: &[(&str, &str, Vec<Vec<u8>>)],
) -> mcap::McapResult<()> {
    let mut out = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("ros2")
        .create(w)?;
    let schema = out.add_schema("sensor_msgs/msg/Imu", "ros2msg", IMU_MSG.as_bytes())?;
    let channel = out.add_channel(schema, topic, "cdr", &Default::default())?;
    let mut other_ids = Vec::new();
    for (t, s, _) in others {
        let sid = out.add_schema(s, "ros2msg", b"")?;
        other_ids.push(out.add_channel(sid, t, "cdr", &Default::default())?);
    }
    for (k, s) in samples.iter().enumerate() {
        let data = imu_cdr(s, t0_ns, "imu_link");
        let log = (t0_ns + (s.t * 1e9).round() as i64 + 150_000) as u64;
        out.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                log_time: log,
                publish_time: log,
            },
            &data,
        )?;
        for (j, (_, _, payloads)) in others.iter().enumerate() {
            if let Some(p) = payloads.get(k) {
                out.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: other_ids[j],
                        sequence: k as u32,
                        log_time: log,
                        publish_time: log,
                    },
                    p,
                )?;
            }
        }
    }
    out.finish()?;
    Ok(())
}

/// A ULog record: size (u16), type, payload.
fn ulog_record(out: &mut impl Write, kind: u8, payload: &[u8]) -> std::io::Result<()> {
    out.write_all(&(payload.len() as u16).to_le_bytes())?;
    out.write_all(&[kind])?;
    out.write_all(payload)
}

/// `sensor_combined` as PX4's logger defines it.
pub const SENSOR_COMBINED: &str = "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t gyro_clipping;uint8_t accel_calibration_count;uint8_t gyro_calibration_count;";

/// `sensor_accel` as PX4's logger defines it.
pub const SENSOR_ACCEL: &str = "sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;uint8_t samples;uint8_t[4] _padding0;";

/// `sensor_gyro` as PX4's logger defines it.
pub const SENSOR_GYRO: &str = "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;uint8_t samples;uint8_t[4] _padding0;";

/// A PX4 ULog log (version 1, with the flag bits, info and a parameter) logging
/// `sensor_combined` (msg_id 0), `sensor_accel` instance 0 (msg_id 1) and `sensor_gyro`
/// instance 0 (msg_id 2) for every sample, timestamps in µs from `t0_us`; interleaved as PX4's
/// logger writes them. `cut`: bytes removed from the end (a log cut short by a power loss).
pub fn ulog_bytes(samples: &[ImuSample], t0_us: u64, cut: usize) -> Vec<u8> {
    let mut out = Vec::new();
    write_ulog(&mut out, samples.iter().copied(), t0_us).expect("writing to memory");
    let keep = out.len().saturating_sub(cut);
    out.truncate(keep);
    out
}

/// [`ulog_bytes`] streamed to a writer (for logs too large to hold in memory).
pub fn write_ulog(
    out: &mut impl Write,
    samples: impl Iterator<Item = ImuSample>,
    t0_us: u64,
) -> std::io::Result<()> {
    let mut head = b"ULog\x01\x12\x35".to_vec();
    head.push(1);
    head.extend_from_slice(&t0_us.to_le_bytes());
    out.write_all(&head)?;
    ulog_record(out, b'B', &[0u8; 40])?;
    let mut info = vec![b"char[3] sys_name".len() as u8];
    info.extend_from_slice(b"char[3] sys_name");
    info.extend_from_slice(b"PX4");
    ulog_record(out, b'I', &info)?;
    for f in [SENSOR_COMBINED, SENSOR_ACCEL, SENSOR_GYRO] {
        ulog_record(out, b'F', f.as_bytes())?;
    }
    let mut param = vec![b"int32_t SYS_AUTOSTART".len() as u8];
    param.extend_from_slice(b"int32_t SYS_AUTOSTART");
    param.extend_from_slice(&4001i32.to_le_bytes());
    ulog_record(out, b'P', &param)?;
    for (id, name) in [
        (0u16, "sensor_combined"),
        (1, "sensor_accel"),
        (2, "sensor_gyro"),
    ] {
        let mut a = vec![0u8];
        a.extend_from_slice(&id.to_le_bytes());
        a.extend_from_slice(name.as_bytes());
        ulog_record(out, b'A', &a)?;
    }
    let mut c = Vec::with_capacity(64);
    let mut d = Vec::with_capacity(64);
    for s in samples {
        let ts = t0_us + (s.t * 1e6).round() as u64;
        c.clear();
        c.extend_from_slice(&0u16.to_le_bytes());
        c.extend_from_slice(&ts.to_le_bytes());
        for g in s.gyro {
            c.extend_from_slice(&(g as f32).to_le_bytes());
        }
        c.extend_from_slice(&4000u32.to_le_bytes());
        c.extend_from_slice(&0i32.to_le_bytes());
        for a in s.accel {
            c.extend_from_slice(&(a as f32).to_le_bytes());
        }
        c.extend_from_slice(&4000u32.to_le_bytes());
        c.extend_from_slice(&[0, 0, 1, 1]);
        ulog_record(out, b'D', &c)?;
        for (id, v) in [(1u16, s.accel), (2, s.gyro)] {
            d.clear();
            d.extend_from_slice(&id.to_le_bytes());
            d.extend_from_slice(&(ts + 100).to_le_bytes());
            d.extend_from_slice(&ts.to_le_bytes());
            d.extend_from_slice(&(0x00_2d_01_11u32 + id as u32).to_le_bytes());
            for x in v {
                d.extend_from_slice(&(x as f32).to_le_bytes());
            }
            d.extend_from_slice(&41.5f32.to_le_bytes());
            d.extend_from_slice(&0u32.to_le_bytes());
            d.extend_from_slice(&[0, 0, 0, 1]);
            ulog_record(out, b'D', &d)?;
        }
    }
    Ok(())
}
