//! The raw binary recording reader: little-endian interleaved f32 or f64 frames of `channels`
//! values at a stated rate, read in bounded memory; every triad of a frame (accelerometers, a
//! gyro) by channel index, in one pass.
//!
//! Entry points: [`read_bytes`] (the crate reads files through `for_each_record`).

use crate::error::{Error, Result};
use crate::recording::common::{BinaryType, check_rate, parse_err};
use crate::recording::table::{Column, Triad};
use std::io::Read;
use std::path::Path;

/// The channel indices of the triads, checked against the frame.
fn channel_indices(channels: usize, triads: &[Triad]) -> Result<Vec<usize>> {
    if !(3..=4096).contains(&channels) {
        return Err(Error::InvalidOption {
            option: "channels".into(),
            reason: format!("a frame has 3 to 4096 values, not {channels}"),
        });
    }
    if triads.is_empty() {
        return Err(Error::InvalidOption {
            option: "channels".into(),
            reason: "no triad to read from the frames".into(),
        });
    }
    let mut out = Vec::with_capacity(3 * triads.len());
    for t in triads {
        for c in &t.columns {
            match c {
                Column::Index(i) if *i < channels => out.push(*i),
                Column::Index(i) => {
                    return Err(Error::InvalidOption {
                        option: "channels".into(),
                        reason: format!(
                            "a frame of {channels} values cannot hold channel {i} of `{}` (channels are numbered from 0; for one accelerometer, three channels from --first-accel)",
                            crate::io::columns::quote(&t.name)
                        ),
                    });
                }
                Column::Name(n) => {
                    return Err(Error::InvalidOption {
                        option: "channels".into(),
                        reason: format!(
                            "a binary frame has no column names; give `{}` by channel index",
                            crate::io::columns::quote(n)
                        ),
                    });
                }
            }
        }
    }
    Ok(out)
}

/// Pass every frame's triads to `push` until it returns `Ok(false)`.
pub(crate) fn read(
    path: &Path,
    dtype: BinaryType,
    channels: usize,
    triads: &[Triad],
    rate_hz: f64,
    push: &mut impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<()> {
    let label = path.display().to_string();
    let file =
        std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the recording"))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    read_from(file, len, &label, dtype, channels, triads, rate_hz, push)
}

/// One accelerometer triad from `first_accel`, passed by value: the hot path of
/// [`crate::recording::for_each_sample`] (the same checks as [`read`]).
pub(crate) fn read_one(
    path: &Path,
    dtype: BinaryType,
    channels: usize,
    first_accel: usize,
    rate_hz: f64,
    push: &mut impl FnMut(f64, [f64; 3]) -> Result<bool>,
) -> Result<()> {
    let label = path.display().to_string();
    let dt = 1.0 / check_rate(rate_hz)?;
    let triads = [Triad::accel(
        "accel",
        [0, 1, 2].map(|k| Column::Index(first_accel.saturating_add(k))),
    )];
    channel_indices(channels, &triads)?;
    let width = match dtype {
        BinaryType::F32 => 4,
        BinaryType::F64 => 8,
    };
    let frame = width * channels;
    let file =
        std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the recording"))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    check_length(len, frame, channels, width, &label)?;
    let mut reader = file;
    let mut buf = vec![0u8; chunk_bytes(len, frame)];
    let mut index = 0usize;
    loop {
        let filled = fill(&mut reader, &mut buf, path)?;
        if filled == 0 {
            break;
        }
        for chunk in buf[..filled - filled % frame].chunks_exact(frame) {
            // The three channels are contiguous: one slice, one bounds check.
            let bytes = &chunk[first_accel * width..(first_accel + 3) * width];
            let a: [f64; 3] = match dtype {
                BinaryType::F32 => std::array::from_fn(|k| {
                    f32::from_le_bytes(bytes[4 * k..4 * k + 4].try_into().expect("4 bytes")) as f64
                }),
                BinaryType::F64 => std::array::from_fn(|k| {
                    f64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"))
                }),
            };
            if a.iter().any(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    what: format!("frame {} of {label}", index + 1),
                    value: a
                        .iter()
                        .copied()
                        .find(|v| !v.is_finite())
                        .unwrap_or(f64::NAN),
                });
            }
            if !push(index as f64 * dt, a)? {
                return Ok(());
            }
            index += 1;
        }
        if filled < buf.len() {
            break;
        }
    }
    Ok(())
}

/// The buffer of whole frames read at once: about 4 MiB, or the whole file when it is smaller
/// (a batch reads thousands of small files; zeroing 4 MiB for each was most of a unit's time).
/// `len` 0 (unknown) takes the 4 MiB.
fn chunk_bytes(len: u64, frame: usize) -> usize {
    let most = frame * (4usize << 20).div_ceil(frame);
    match usize::try_from(len) {
        Ok(n) if n > 0 => most.min(n.div_ceil(frame).max(1) * frame),
        _ => most,
    }
}

/// Read until `buf` is full or the input ends; the bytes read (large reads straight from the
/// file: no buffer in between).
fn fill(reader: &mut impl Read, buf: &mut [u8], path: &Path) -> Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        let n = reader
            .read(&mut buf[filled..])
            .map_err(|e| Error::io(path, e, "read failed"))?;
        if n == 0 {
            break;
        }
        filled += n;
    }
    Ok(filled)
}

/// A file of whole frames, or the error naming the trailing bytes.
fn check_length(len: u64, frame: usize, channels: usize, width: usize, label: &str) -> Result<()> {
    if !len.is_multiple_of(frame as u64) {
        return Err(parse_err(
            label,
            None,
            None,
            format!(
                "the file is {len} bytes, not a whole number of {frame}-byte frames ({channels} × {}): truncated mid-frame ({} trailing bytes), or wrong channel count or type",
                if width == 4 { "f32" } else { "f64" },
                len % frame as u64
            ),
        ));
    }
    Ok(())
}

/// Pass every frame of raw binary bytes in memory to `f` (tests and fuzzing).
pub fn read_bytes(
    bytes: &[u8],
    dtype: BinaryType,
    channels: usize,
    triads: &[Triad],
    rate_hz: f64,
    mut f: impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<()> {
    read_from(
        bytes,
        bytes.len() as u64,
        "the bytes",
        dtype,
        channels,
        triads,
        rate_hz,
        &mut f,
    )
}

#[allow(clippy::too_many_arguments)]
fn read_from(
    file: impl Read,
    len: u64,
    label: &str,
    dtype: BinaryType,
    channels: usize,
    triads: &[Triad],
    rate_hz: f64,
    push: &mut impl FnMut(f64, &[[f64; 3]]) -> Result<bool>,
) -> Result<()> {
    let path = Path::new(label);
    let dt = 1.0 / check_rate(rate_hz)?;
    let idx = channel_indices(channels, triads)?;
    let mut out = vec![[0.0; 3]; triads.len()];
    let width = match dtype {
        BinaryType::F32 => 4,
        BinaryType::F64 => 8,
    };
    let frame = width * channels;
    check_length(len, frame, channels, width, label)?;
    let mut reader = file;
    let mut buf = vec![0u8; chunk_bytes(len, frame)];
    let mut index = 0usize;
    'frames: loop {
        let filled = fill(&mut reader, &mut buf, path)?;
        if filled == 0 {
            break;
        }
        for chunk in buf[..filled - filled % frame].chunks_exact(frame) {
            let value = |c: usize| -> f64 {
                let o = c * width;
                match dtype {
                    BinaryType::F32 => {
                        f32::from_le_bytes(chunk[o..o + 4].try_into().expect("4 bytes")) as f64
                    }
                    BinaryType::F64 => {
                        f64::from_le_bytes(chunk[o..o + 8].try_into().expect("8 bytes"))
                    }
                }
            };
            // One triad (the usual case) without the general loop.
            let finite = if let [a, b, c] = idx[..] {
                out[0] = [value(a), value(b), value(c)];
                out[0].iter().all(|v| v.is_finite())
            } else {
                let mut finite = true;
                for (k, t) in idx.chunks_exact(3).enumerate() {
                    out[k] = [value(t[0]), value(t[1]), value(t[2])];
                    finite &= out[k].iter().all(|v| v.is_finite());
                }
                finite
            };
            if !finite {
                return Err(Error::NonFinite {
                    what: format!("frame {} of {label}", index + 1),
                    value: out
                        .iter()
                        .flatten()
                        .copied()
                        .find(|v| !v.is_finite())
                        .unwrap_or(f64::NAN),
                });
            }
            if !push(index as f64 * dt, &out)? {
                break 'frames;
            }
            index += 1;
        }
        if filled < buf.len() {
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_buffer_is_the_file_when_smaller_and_whole_frames_of_4_mib_otherwise() {
        // 12-byte frames (3 × f32).
        assert_eq!(chunk_bytes(62_000 * 12, 12), 62_000 * 12);
        assert_eq!(chunk_bytes(12, 12), 12);
        let most = chunk_bytes(1 << 40, 12);
        assert_eq!(most % 12, 0);
        assert!((4 << 20..(4 << 20) + 12).contains(&most));
        assert_eq!(chunk_bytes(0, 12), most);
        // A length not a whole number of frames (refused before reading) still rounds up.
        assert_eq!(chunk_bytes(13, 12), 24);
    }

    #[test]
    fn every_frame_is_read_whatever_the_buffer() {
        let frames: Vec<[f32; 4]> = (0..1000).map(|i| [i as f32, 1.0, 2.0, 3.0]).collect();
        let bytes: Vec<u8> = frames
            .iter()
            .flat_map(|f| f.iter().flat_map(|v| v.to_le_bytes()))
            .collect();
        let triads = [Triad::accel("accel", [1, 2, 3].map(Column::Index))];
        let mut seen = Vec::new();
        read_bytes(&bytes, BinaryType::F32, 4, &triads, 100.0, |t, a| {
            seen.push((t, a[0]));
            Ok(true)
        })
        .unwrap();
        assert_eq!(seen.len(), 1000);
        assert_eq!(seen[999].1, [1.0, 2.0, 3.0]);
        assert!((seen[999].0 - 9.99).abs() < 1e-12);
    }
}
