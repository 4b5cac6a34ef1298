//! The MATLAB MAT v5 reader (feature `mat`, the `matfile` crate; docs/method.md 8.1): the files
//! `save(FILE, ...)` writes with `-v6` or `-v7` (compressed), as labs' logging scripts save them.
//!
//! * **One numeric matrix** (`data = [t, acc, gyr]`, N × 10): its columns are the table's, by index
//!   from 0 (a MAT matrix has no column names); a matrix stored with the samples along its rows
//!   (10 × N, fewer than 65 rows and more columns) is read transposed, and the layout says so.
//! * **Several variables of one length** (`t` N × 1, `acc` N × 3, `gyr` N × 3): one table whose
//!   columns are named after them, `t`, `acc_1`, `acc_2`, `acc_3`, ... (a vector by its name, a
//!   matrix's columns numbered from 1 as MATLAB does), so the conventional names find the time
//!   and the accelerometer by themselves.
//! * [`crate::recording::ReadOptions::topic`] names the variable (or the length) to read when the
//!   file holds others; every variable is listed in the layout with its shape.
//!
//! Units are the file's (MAT files state none); times in seconds unless the column's name or
//! the options say otherwise. The matrix is read whole (the format is column-major and usually
//! compressed), so memory grows with the file: 8 bytes per value read.
//!
//! Entry points: `open` (crate-internal: the sources call it).

use crate::error::{Error, Result};
use crate::io::columns::quote;
use crate::recording::common::parse_err;
use crate::recording::table::{Defaults, FileFormat, Layout, ReadOptions, Rows, Table, resolve};
use std::path::Path;

/// Channel `c` of an array as f64 (column-major storage of `rows` × `cols`; `transposed`: the
/// samples run along the columns), and whether the array is complex.
fn channel(
    data: &matfile::NumericData,
    rows: usize,
    samples: usize,
    c: usize,
    transposed: bool,
) -> (Vec<f64>, bool) {
    use matfile::NumericData as D;
    let index = |j: usize| {
        if transposed {
            j * rows + c
        } else {
            c * rows + j
        }
    };
    macro_rules! take {
        ($real:expr, $imag:expr) => {
            (
                (0..samples).map(|j| $real[index(j)] as f64).collect(),
                $imag.is_some(),
            )
        };
    }
    match data {
        D::Double { real, imag } => take!(real, imag),
        D::Single { real, imag } => take!(real, imag),
        D::Int8 { real, imag } => take!(real, imag),
        D::UInt8 { real, imag } => take!(real, imag),
        D::Int16 { real, imag } => take!(real, imag),
        D::UInt16 { real, imag } => take!(real, imag),
        D::Int32 { real, imag } => take!(real, imag),
        D::UInt32 { real, imag } => take!(real, imag),
        D::Int64 { real, imag } => take!(real, imag),
        D::UInt64 { real, imag } => take!(real, imag),
    }
}

/// The number of values an array holds.
fn data_len(data: &matfile::NumericData) -> usize {
    use matfile::NumericData as D;
    match data {
        D::Double { real, .. } => real.len(),
        D::Single { real, .. } => real.len(),
        D::Int8 { real, .. } => real.len(),
        D::UInt8 { real, .. } => real.len(),
        D::Int16 { real, .. } => real.len(),
        D::UInt16 { real, .. } => real.len(),
        D::Int32 { real, .. } => real.len(),
        D::UInt32 { real, .. } => real.len(),
        D::Int64 { real, .. } => real.len(),
        D::UInt64 { real, .. } => real.len(),
    }
}

/// A variable as a table block: its name, samples (rows) and channels (columns), transposed
/// when the samples run along its rows.
struct Block {
    name: String,
    samples: usize,
    channels: usize,
    transposed: bool,
    shape: (usize, usize),
}

fn block(a: &matfile::Array) -> Option<Block> {
    let size = a.size();
    if size.len() != 2 || size.contains(&0) {
        return None;
    }
    let (r, c) = (size[0], size[1]);
    // A damaged file can state dimensions its data does not fill.
    if r.checked_mul(c) != Some(data_len(a.data())) {
        return None;
    }
    let transposed = r < c && r < 65;
    let (samples, channels) = if transposed { (c, r) } else { (r, c) };
    Some(Block {
        name: a.name().to_string(),
        samples,
        channels,
        transposed,
        shape: (r, c),
    })
}

/// The rows of a MAT table: the selected columns, read whole.
struct MatRows {
    columns: Vec<Vec<f64>>,
    row: usize,
    len: usize,
}

impl Rows for MatRows {
    fn next_row(&mut self, out: &mut [f64]) -> Result<bool> {
        if self.row >= self.len {
            return Ok(false);
        }
        for (k, c) in self.columns.iter().enumerate() {
            let v = c[self.row];
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    what: format!(
                        "sample {} (row {} from 0) of the MAT variable",
                        self.row + 1,
                        self.row
                    ),
                    value: v,
                });
            }
            out[k] = v;
        }
        self.row += 1;
        Ok(true)
    }

    fn place(&self) -> Option<usize> {
        None
    }
}

/// Open a MAT v5 file as a table.
pub(crate) fn open(path: &Path, options: &ReadOptions) -> Result<Table<'static>> {
    let label = path.display().to_string();
    let file =
        std::fs::File::open(path).map_err(|e| Error::io(path, e, "cannot open the recording"))?;
    let reader = std::io::BufReader::new(file);
    let mat = matfile::MatFile::parse(reader).map_err(|e| match e {
        matfile::Error::IOError(e) => Error::io(path, e, "cannot read the MAT file"),
        other => parse_err(
            &label,
            None,
            None,
            format!(
                "not a MAT v5 file that can be read ({other}); accalib reads the numeric matrices of files saved with `save(FILE, VAR, '-v7')` or `-v6` (not -v7.3)"
            ),
        ),
    })?;
    table_of(&mat, &label, options)
}

/// The table of a parsed MAT file (also used by the tests and the fuzz harness on bytes).
pub(crate) fn table_of(
    mat: &matfile::MatFile,
    label: &str,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let arrays: Vec<(&matfile::Array, Block)> = mat
        .arrays()
        .iter()
        .filter_map(|a| block(a).map(|b| (a, b)))
        .collect();
    let listing: Vec<String> = arrays
        .iter()
        .map(|(_, b)| format!("{} ({} × {})", b.name, b.shape.0, b.shape.1))
        .collect();
    if arrays.is_empty() {
        return Err(parse_err(
            label,
            None,
            None,
            "the MAT file holds no numeric matrix (structs, cells, strings and sparse matrices are not read); save the samples as one matrix, e.g. `data = [t, acc, gyr]; save(FILE, 'data', '-v7')`".into(),
        ));
    }
    // The variables read: the one named, else one matrix of at least three channels, else
    // every variable of the most common length.
    let chosen: Vec<usize> = match &options.topic {
        Some(name) => match arrays.iter().position(|(_, b)| b.name == *name) {
            Some(i) => vec![i],
            None => {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the MAT file has no numeric variable `{}`; it holds {}",
                        quote(name),
                        listing.join(", ")
                    ),
                ));
            }
        },
        None => {
            let wide: Vec<usize> = (0..arrays.len())
                .filter(|&i| arrays[i].1.channels >= 3)
                .collect();
            let mut lengths: Vec<usize> = arrays.iter().map(|(_, b)| b.samples).collect();
            lengths.sort_unstable();
            lengths.dedup();
            let longest = *lengths.last().expect("nonempty");
            let same: Vec<usize> = (0..arrays.len())
                .filter(|&i| arrays[i].1.samples == longest)
                .collect();
            if wide.len() == 1 && same.len() == 1 {
                wide
            } else if same.iter().map(|&i| arrays[i].1.channels).sum::<usize>() >= 3 {
                same
            } else {
                return Err(parse_err(
                    label,
                    None,
                    None,
                    format!(
                        "the MAT file holds no matrix of three or more channels to read as a recording; it holds {}; name the variable (--topic NAME)",
                        listing.join(", ")
                    ),
                ));
            }
        }
    };
    let one = chosen.len() == 1;
    let samples = arrays[chosen[0]].1.samples;
    // The columns: (array, channel) with their names when several variables make the table.
    let mut columns: Vec<(usize, usize)> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    for &i in &chosen {
        let b = &arrays[i].1;
        for c in 0..b.channels {
            columns.push((i, c));
            names.push(if b.channels == 1 {
                b.name.to_ascii_lowercase()
            } else {
                format!("{}_{}", b.name.to_ascii_lowercase(), c + 1)
            });
        }
    }
    let mut layout = Layout::new(FileFormat::Mat);
    layout.width = columns.len();
    layout.header = (!one).then(|| names.clone());
    layout.table = Some(
        chosen
            .iter()
            .map(|&i| arrays[i].1.name.clone())
            .collect::<Vec<_>>()
            .join(", "),
    );
    layout.tables = listing;
    if let Some(b) = chosen.iter().map(|&i| &arrays[i].1).find(|b| b.transposed) {
        layout.notes.push(format!(
            "`{}` is {} × {}: read with the samples along its columns (one sample per column)",
            b.name, b.shape.0, b.shape.1
        ));
    }
    resolve(label, &mut layout, options, &Defaults::default())?;
    let selection = layout.selection();
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(selection.len());
    for &s in &selection {
        let (ai, c) = columns[s];
        let (a, b) = &arrays[ai];
        let (col, complex) = channel(a.data(), b.shape.0, b.samples, c, b.transposed);
        if complex {
            return Err(parse_err(
                label,
                None,
                None,
                format!(
                    "the variable `{}` is complex; the readings must be real numbers",
                    quote(&b.name)
                ),
            ));
        }
        data.push(col);
    }
    let rows = MatRows {
        columns: data,
        row: 0,
        len: samples,
    };
    Ok(Table::new(label.to_string(), layout, Box::new(rows)))
}

/// A table of MAT bytes in memory (the fuzz harness).
pub(crate) fn table_of_bytes(
    bytes: &[u8],
    label: &str,
    options: &ReadOptions,
) -> Result<Table<'static>> {
    let mat = matfile::MatFile::parse(bytes).map_err(|e| {
        parse_err(
            label,
            None,
            None,
            format!("not a MAT v5 file that can be read ({e})"),
        )
    })?;
    table_of(&mat, label, options)
}
