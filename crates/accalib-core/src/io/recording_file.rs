//! The recording CSV accalib writes (`accalib simulate --continuous`, and what the reader of
//! [`crate::recording::text`] reads back): a header `time,a1,a2,a3` and one row per sample,
//! the time in seconds, every number the shortest decimal that reads back to the same f64.
//!
//! Entry points: [`write_recording_csv`], [`RECORDING_HEADER`].

use std::io::Write;

/// The header of a recording CSV written by accalib.
pub const RECORDING_HEADER: &str = "time,a1,a2,a3";

/// Write a recording as CSV (`time,a1,a2,a3`); `times` and `readings` have one entry per
/// sample (the shorter one ends the file).
pub fn write_recording_csv(
    mut w: impl Write,
    times: &[f64],
    readings: &[[f64; 3]],
) -> std::io::Result<()> {
    writeln!(w, "{RECORDING_HEADER}")?;
    for (t, a) in times.iter().zip(readings) {
        writeln!(w, "{t},{},{},{}", a[0], a[1], a[2])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::table::ReadOptions;
    use crate::recording::text::read_bytes;

    #[test]
    fn written_recordings_read_back_exactly() {
        let times = [0.0, 0.01, 0.02, 0.03];
        let readings = [
            [9.80665, 1e-17, -0.1],
            [1.0 / 3.0, 2.0, 3.0],
            [-0.0, 5e300, 7.0],
            [1.0, 2.0, 3.0],
        ];
        let mut buf = Vec::new();
        write_recording_csv(&mut buf, &times, &readings).unwrap();
        let mut back = Vec::new();
        read_bytes(&buf, "r.csv", &ReadOptions::default(), |t, a| {
            back.push((t, a[0]));
            Ok(true)
        })
        .unwrap();
        for (i, (t, a)) in back.iter().enumerate() {
            assert_eq!(*t, times[i]);
            assert_eq!(*a, readings[i]);
        }
    }
}
