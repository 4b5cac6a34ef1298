//! Which format a recording file is in, from its first bytes (the format's magic) and then its
//! extension (docs/method.md 8.1): so that a MAT, NPY or MCAP file given without its reader is
//! named as such instead of being parsed as lines of text, and a file of a format accalib does
//! not read (HDF5, MAT v7.3, a ROS 1 bag, a ROS 2 SQLite bag) is refused with what to do.
//!
//! Entry points: [`sniff`], [`Sniffed`].

use crate::recording::table::FileFormat;
use std::path::Path;

/// What the first bytes (and the extension) of a file say it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sniffed {
    /// A format accalib reads.
    Format(FileFormat),
    /// A binary format accalib does not read, in words, with what to do instead.
    Unsupported(&'static str),
    /// Nothing recognised: text, unless the extension names raw binary.
    Unknown,
}

/// The magic numbers of the formats, by their first bytes.
const MAGIC: [(&[u8], Sniffed); 9] = [
    (b"\x93NUMPY", Sniffed::Format(FileFormat::Npy)),
    (b"PK\x03\x04", Sniffed::Format(FileFormat::Npz)),
    (b"\x89MCAP", Sniffed::Format(FileFormat::Mcap)),
    (b"ULog\x01\x12\x35", Sniffed::Format(FileFormat::Ulog)),
    (
        b"\x89HDF\r\n\x1a\n",
        Sniffed::Unsupported(
            "an HDF5 file (MATLAB's -v7.3 MAT format): save it again with `save(FILE, VAR, '-v7')` or `-v6` in MATLAB, or export the matrix as CSV",
        ),
    ),
    (
        b"SQLite format 3\0",
        Sniffed::Unsupported(
            "an SQLite database (a ROS 2 bag in the sqlite3 storage): convert it to MCAP with `ros2 bag convert` (storage `mcap`), or export the topic as CSV",
        ),
    ),
    (
        b"#ROSBAG V2.0",
        Sniffed::Unsupported(
            "a ROS 1 bag: convert it to MCAP (`mcap convert in.bag out.mcap`), or export the topic as CSV with `rostopic echo -b in.bag -p /imu`",
        ),
    ),
    (
        b"\x1f\x8b",
        Sniffed::Unsupported("a gzip-compressed file: decompress it first (`gunzip FILE`)"),
    ),
    (
        b"(\xb5/\xfd",
        Sniffed::Unsupported("a zstd-compressed file: decompress it first (`unzstd FILE`)"),
    ),
];

/// The format of a file whose first bytes are `head` and whose name is `path`.
pub fn sniff(head: &[u8], path: &Path) -> Sniffed {
    for (magic, what) in MAGIC {
        if head.starts_with(magic) {
            return what;
        }
    }
    // MAT v5: a 116-byte text header starting "MATLAB 5.0 MAT-file", version 0x0100 at 124..126.
    // MAT v5 (also -v6 and the compressed -v7): a 116-byte text header "MATLAB 5.0 MAT-file".
    if head.starts_with(b"MATLAB 5.0 MAT-file") {
        return Sniffed::Format(FileFormat::Mat);
    }
    if head.starts_with(b"MATLAB 7.3 MAT-file") {
        return Sniffed::Unsupported(
            "a MATLAB -v7.3 MAT file (HDF5): save it again with `save(FILE, VAR, '-v7')` in MATLAB, or export the matrix as CSV",
        );
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "f32" => Sniffed::Format(FileFormat::F32),
        "f64" => Sniffed::Format(FileFormat::F64),
        "mat" if !looks_like_text(head) => Sniffed::Format(FileFormat::Mat),
        "npy" => Sniffed::Format(FileFormat::Npy),
        "npz" => Sniffed::Format(FileFormat::Npz),
        "mcap" => Sniffed::Format(FileFormat::Mcap),
        "ulg" | "ulog" => Sniffed::Format(FileFormat::Ulog),
        "db3" => Sniffed::Unsupported(
            "a ROS 2 bag in the sqlite3 storage: convert it to MCAP with `ros2 bag convert` (storage `mcap`), or export the topic as CSV",
        ),
        "bag" => Sniffed::Unsupported(
            "a ROS 1 bag: convert it to MCAP (`mcap convert in.bag out.mcap`), or export the topic as CSV",
        ),
        _ if !looks_like_text(head) => Sniffed::Unsupported(
            "a binary file of a format accalib does not know (it is not text: it holds NUL or control bytes); give its format with --format (f32, f64, mat, npy, npz, mcap, ulog), or export the data as CSV",
        ),
        _ => Sniffed::Unknown,
    }
}

/// Whether bytes look like text: no NUL byte and few control bytes in the first 4 KiB.
pub fn looks_like_text(head: &[u8]) -> bool {
    let h = &head[..head.len().min(4096)];
    if h.contains(&0) {
        return false;
    }
    let control = h
        .iter()
        .filter(|&&b| b < 0x20 && !matches!(b, b'\n' | b'\r' | b'\t' | 0x0c))
        .count();
    control * 100 <= h.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn magic_and_extension() {
        let p = Path::new("x.csv");
        assert_eq!(
            sniff(b"\x93NUMPY\x01\x00", p),
            Sniffed::Format(FileFormat::Npy)
        );
        let mut mat = b"MATLAB 5.0 MAT-file, Platform: GLNXA64".to_vec();
        mat.resize(128, b' ');
        mat[124] = 0x00;
        mat[125] = 0x01;
        mat[126] = b'I';
        mat[127] = b'M';
        assert_eq!(sniff(&mat, p), Sniffed::Format(FileFormat::Mat));
        assert!(matches!(
            sniff(b"\x89HDF\r\n\x1a\nxx", p),
            Sniffed::Unsupported(_)
        ));
        assert_eq!(sniff(b"t,a1\n", p), Sniffed::Unknown);
        assert_eq!(
            sniff(b"t,a1\n", Path::new("x.F64")),
            Sniffed::Format(FileFormat::F64)
        );
        assert!(matches!(
            sniff(b"\x00\x01\x02\x03", p),
            Sniffed::Unsupported(_)
        ));
    }
}
