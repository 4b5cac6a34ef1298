//! `accalib.Recording` and `accalib.read_recording` (docs/method.md 8.1): a recording in memory,
//! from arrays, a pandas DataFrame (named columns) or a file read whole through the core's
//! own path-to-source decision ([`source_for_path`]: every format it reads, every choice the
//! keyword arguments make passed as they are, [`ReadOptions`]) and readers
//! ([`accalib_core::recording::for_each_record`], [`accalib_core::recording::inspect`]), with
//! what the reader inferred (format, delimiter, header, metadata, stated rate and start, where
//! the times come from). Every triad is kept: the accelerometers and, when read, the gyro.
//!
//! Entry points: [`PyRecording`], [`read_recording`], [`dataframe_columns`], [`is_dataframe`].

use crate::args::UnitsArg;
use crate::convert::{array_n3, rows3, vector};
use crate::errors::{CoreError, input_error};
use accalib_core::io::columns::quote;
use accalib_core::recording::{
    Column, Delimiter, FileFormat, Layout, NamedTime, RawUnits, ReadOptions, RecordingSource,
    RowRange, SensorKind, TimeUnit, for_each_record, named_columns, read_whole,
};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use std::path::PathBuf;

fn column_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Column> {
    if let Ok(i) = obj.extract::<usize>() {
        return Ok(Column::Index(i));
    }
    if let Ok(s) = obj.extract::<String>() {
        return s.parse::<Column>().map_err(|e| CoreError(e).into());
    }
    Err(input_error(format!(
        "{what} must be a column name (str) or an index from 0 (int); got {}",
        obj.repr()?
    )))
}

fn columns_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[Column; 3]> {
    if obj.is_instance_of::<PyString>() {
        return accalib_core::recording::parse_columns(&obj.extract::<String>()?)
            .map_err(|e| CoreError(e).into());
    }
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>()?,
        Err(_) => Vec::new(),
    };
    if items.len() != 3 {
        return Err(input_error(format!(
            "{what} must be three columns (names or indices from 0, for example (\"ax\", \"ay\", \"az\") or (1, 2, 3)); got {}",
            obj.repr()?
        )));
    }
    Ok([
        column_arg(&items[0], what)?,
        column_arg(&items[1], what)?,
        column_arg(&items[2], what)?,
    ])
}

/// The accelerometers as the core takes them ([`ReadOptions::accelerometers`]):
/// `accel_columns` (one triple, or a list of triples for several accelerometers) or `sensors`
/// (a dict name → triple).
type Accelerometers = (Vec<[Column; 3]>, Vec<(String, [Column; 3])>);

fn accelerometers_arg(
    accel_columns: Option<&Bound<'_, PyAny>>,
    sensors: Option<&Bound<'_, PyDict>>,
) -> PyResult<Accelerometers> {
    let mut named = Vec::new();
    for (k, v) in sensors.into_iter().flat_map(|d| d.iter()) {
        let name: String = k
            .extract()
            .map_err(|_| input_error("sensors: the keys must be sensor names (str)"))?;
        let cols = columns_arg(&v, &format!("sensors[{name:?}]"))?;
        named.push((name, cols));
    }
    let Some(obj) = accel_columns else {
        return Ok((Vec::new(), named));
    };
    // A list of triples (several accelerometers) or one triple.
    let nested = !obj.is_instance_of::<PyString>()
        && obj
            .try_iter()
            .ok()
            .and_then(|mut it| it.next())
            .and_then(|first| first.ok())
            .is_some_and(|first| {
                !first.is_instance_of::<PyString>() && first.extract::<usize>().is_err()
            });
    let columns = if nested {
        obj.try_iter()?
            .map(|t| columns_arg(&t?, "accel_columns"))
            .collect::<PyResult<_>>()?
    } else {
        vec![columns_arg(obj, "accel_columns")?]
    };
    Ok((columns, named))
}

fn parse<T: std::str::FromStr<Err = accalib_core::Error>>(s: Option<&str>) -> PyResult<Option<T>> {
    s.map(|s| s.parse::<T>().map_err(|e| CoreError(e).into()))
        .transpose()
}

/// A recording of a calibration session, in memory: the sample times (or a rate), every
/// triad read (accelerometers first, and the gyro when the file has one), the units of the
/// readings and, for a file, what the reader inferred (docs/method.md 8).
///
/// Make one with ``Recording.read(path, ...)`` (a text or raw binary file, through the same
/// readers as the CLI), ``Recording.from_arrays(raw, times=... or rate_hz=...)`` or
/// ``Recording.from_dataframe(df)``; give it to ``segment`` or ``calibrate_recording``.
///
/// Attributes
/// ----------
/// times : numpy.ndarray, shape (M,), float64, or None
///     The sample times, s (None for arrays given with a rate only).
/// rate_hz : float or None
///     The sample rate given instead of times, Hz.
/// accel : numpy.ndarray, shape (M, 3), float64
///     The (first) accelerometer triad.
/// gyro : numpy.ndarray, shape (M, 3), float64, or None
///     The (first) gyro triad, when read.
/// sensors : dict of str to numpy.ndarray
///     Every triad by name, each (M, 3).
/// kinds : dict of str to str
///     Each triad's kind: ``"accelerometer"`` or ``"gyro"``.
/// raw_units : str or tuple
///     ``"physical"``, ``"auto"`` or ``(offset (3,), scale)`` (see ``from_arrays``).
/// layout : list of dict
///     For a text file, one dict per file: ``delimiter``, ``header``, ``skipped_lines``,
///     ``first_data_line``, ``metadata``, ``stated_rate_hz``, ``stated_start_s``,
///     ``time_source``, ``rate_hz``; empty otherwise.
/// path : str or None
///     The file read, or None.
#[pyclass(frozen, module = "accalib", name = "Recording")]
#[derive(Debug, Clone)]
pub struct PyRecording {
    times: Option<Vec<f64>>,
    rate_hz: Option<f64>,
    sensors: Vec<(String, SensorKind, Vec<[f64; 3]>)>,
    pub(crate) raw_units: RawUnits,
    layouts: Vec<Layout>,
    path: Option<PathBuf>,
}

impl PyRecording {
    /// The index of the accelerometer `sensor` (None: the first).
    fn accel_index(&self, sensor: Option<&str>) -> PyResult<usize> {
        let accels = || {
            self.sensors
                .iter()
                .filter(|s| s.1 == SensorKind::Accelerometer)
                .map(|s| s.0.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        match sensor {
            None => self
                .sensors
                .iter()
                .position(|s| s.1 == SensorKind::Accelerometer)
                .ok_or_else(|| input_error("the recording has no accelerometer triad")),
            Some(name) => self
                .sensors
                .iter()
                .position(|s| s.0 == name && s.1 == SensorKind::Accelerometer)
                .ok_or_else(|| {
                    input_error(format!(
                        "the recording has no accelerometer `{}`; its accelerometers are {}",
                        quote(name),
                        accels()
                    ))
                }),
        }
    }

    /// Whether the recording has a gyro triad.
    pub(crate) fn has_gyro(&self) -> bool {
        self.sensors.iter().any(|s| s.1 == SensorKind::Gyro)
    }

    /// The core's source for the accelerometer `sensor` (borrowed, in memory).
    pub(crate) fn source(&self, sensor: Option<&str>) -> PyResult<RecordingSource<'_>> {
        let k = self.accel_index(sensor)?;
        Ok(RecordingSource::Memory {
            readings: &self.sensors[k].2,
            times: self.times.as_deref(),
            rate_hz: self.rate_hz,
        })
    }

    /// The accelerometer `sensor` and the gyro triad as the core's IMU samples (rows cut to
    /// `rows`), for the gyro stage; times from the rate when the recording has none.
    pub(crate) fn imu_samples(
        &self,
        sensor: Option<&str>,
        rows: Option<&accalib_core::gyro::RowRange>,
    ) -> PyResult<accalib_core::gyro::ImuSamples> {
        let k = self.accel_index(sensor)?;
        let Some(gyro) = self.sensors.iter().find(|s| s.1 == SensorKind::Gyro) else {
            return Err(input_error(
                "the recording has no gyro triad to calibrate: give Recording.from_arrays(raw, gyro=...) or Recording.read(path, gyro_columns=...)",
            ));
        };
        let accel = &self.sensors[k].2;
        let times: Vec<f64> = match (&self.times, self.rate_hz) {
            (Some(t), _) => t.clone(),
            (None, Some(r)) => (0..accel.len()).map(|i| i as f64 / r).collect(),
            (None, None) => {
                return Err(input_error(
                    "the gyro stage integrates over time: the recording needs times or rate_hz",
                ));
            }
        };
        accalib_core::gyro::ImuSamples::from_arrays(&times, accel, &gyro.2, rows)
            .map_err(|e| CoreError(e).into())
    }

    fn memory(
        py: Python<'_>,
        readings: Vec<[f64; 3]>,
        times: Option<Vec<f64>>,
        rate_hz: Option<f64>,
        gyro: Option<Vec<[f64; 3]>>,
        raw_units: RawUnits,
    ) -> PyResult<PyRecording> {
        let mut sensors = vec![("accel".to_string(), SensorKind::Accelerometer, readings)];
        if let Some(g) = gyro {
            if g.len() != sensors[0].2.len() {
                return Err(input_error(format!(
                    "gyro has {} rows but raw has {}; give one gyro reading per accelerometer reading",
                    g.len(),
                    sensors[0].2.len()
                )));
            }
            sensors.push(("gyro".to_string(), SensorKind::Gyro, g));
        }
        let rec = PyRecording {
            times,
            rate_hz,
            sensors,
            raw_units,
            layouts: Vec::new(),
            path: None,
        };
        // The core's checks of times and rate, before anything is detected (GIL released).
        let src = rec.source(None)?;
        py.detach(|| for_each_record(&src, |_, _| Ok(true)))
            .map_err(CoreError)?;
        Ok(rec)
    }
}

impl PyRecording {
    /// A simulated session's recording (times and accelerometer readings, physical units).
    pub(crate) fn from_session(
        py: Python<'_>,
        times: Vec<f64>,
        readings: Vec<[f64; 3]>,
    ) -> PyResult<PyRecording> {
        PyRecording::memory(py, readings, Some(times), None, None, RawUnits::Physical)
    }
}

fn kind_name(k: SensorKind) -> &'static str {
    match k {
        SensorKind::Accelerometer => "accelerometer",
        SensorKind::Gyro => "gyro",
    }
}

#[pymethods]
impl PyRecording {
    /// A recording from arrays in memory.
    ///
    /// Parameters
    /// ----------
    /// raw : array_like, shape (M, 3)
    ///     The accelerometer readings, one row per sample (any unit, float or int dtype).
    /// times : array_like, shape (M,), optional
    ///     The sample times, s, strictly increasing. Else ``rate_hz``.
    /// rate_hz : float, optional
    ///     The sample rate, Hz, when there are no times.
    /// gyro : array_like, shape (M, 3), optional
    ///     The gyro readings of the same samples, carried along.
    /// raw_units : str or tuple, optional
    ///     ``"physical"`` [default] (near nominal in the unit of ``g``; switched to ``"auto"``
    ///     when the static means are far from ``g``), ``"auto"`` (ADC counts or large
    ///     offsets: a coarse offset and scale fitted to the segment means) or
    ///     ``(offset, scale)`` (offset per axis, shape (3,), input unit; input units per g').
    ///
    /// Returns
    /// -------
    /// Recording
    ///
    /// Raises
    /// ------
    /// InputError
    ///     For a wrong shape, NaN, times that do not increase strictly or do not match the
    ///     readings, a missing or invalid rate, or invalid units.
    #[staticmethod]
    #[pyo3(signature = (raw, *, times = None, rate_hz = None, gyro = None, raw_units = UnitsArg(RawUnits::Physical)))]
    #[pyo3(text_signature = "(raw, *, times=None, rate_hz=None, gyro=None, raw_units='physical')")]
    fn from_arrays(
        py: Python<'_>,
        raw: &Bound<'_, PyAny>,
        times: Option<&Bound<'_, PyAny>>,
        rate_hz: Option<f64>,
        gyro: Option<&Bound<'_, PyAny>>,
        raw_units: UnitsArg,
    ) -> PyResult<PyRecording> {
        if is_dataframe(raw) {
            return Err(input_error(
                "raw is a pandas DataFrame; use Recording.from_dataframe(df, time_column=..., accel_columns=...) to pick its columns by name",
            ));
        }
        let readings = rows3(raw, "raw")?;
        let times = times
            .filter(|t| !t.is_none())
            .map(|t| vector(t, "times"))
            .transpose()?;
        let gyro = gyro
            .filter(|g| !g.is_none())
            .map(|g| rows3(g, "gyro"))
            .transpose()?;
        let units = raw_units.0;
        PyRecording::memory(py, readings, times, rate_hz, gyro, units)
    }

    /// A recording from a pandas DataFrame with named columns.
    ///
    /// Parameters
    /// ----------
    /// df : pandas.DataFrame
    /// time_column : str, optional
    ///     The time column (s); None looks for a conventional name (``t``, ``time``, ...), then
    ///     a sample-index column (``n_samples``) with ``rate_hz``, else the row number with
    ///     ``rate_hz``.
    /// accel_columns : sequence of 3 str, optional
    ///     The accelerometer columns of axes 1, 2, 3; None looks for a conventional triple.
    /// rate_hz : float, optional
    ///     The sample rate, Hz, when there is no time column.
    /// raw_units : str or tuple, optional
    ///     As for ``from_arrays``.
    ///
    /// Returns
    /// -------
    /// Recording
    #[staticmethod]
    #[pyo3(signature = (df, *, time_column = None, accel_columns = None, rate_hz = None, raw_units = UnitsArg(RawUnits::Physical)))]
    #[pyo3(
        text_signature = "(df, *, time_column=None, accel_columns=None, rate_hz=None, raw_units='physical')"
    )]
    fn from_dataframe(
        py: Python<'_>,
        df: &Bound<'_, PyAny>,
        time_column: Option<String>,
        accel_columns: Option<&Bound<'_, PyAny>>,
        rate_hz: Option<f64>,
        raw_units: UnitsArg,
    ) -> PyResult<PyRecording> {
        if !is_dataframe(df) {
            return Err(input_error(format!(
                "df must be a pandas DataFrame with named columns; got a value of type {} (for arrays use Recording.from_arrays)",
                df.get_type().name()?
            )));
        }
        let accel = accel_columns
            .filter(|c| !c.is_none())
            .map(|c| crate::args::accel_names(c))
            .transpose()?;
        let (readings, times) =
            dataframe_columns(df, time_column.as_deref(), accel.as_ref(), rate_hz)?;
        let rate = if times.is_some() { None } else { rate_hz };
        let units = raw_units.0;
        PyRecording::memory(py, readings, times, rate, None, units)
    }

    /// Read a recording file whole (``read_recording`` is the same function).
    ///
    /// The same readers as the CLI, chosen by the file's first bytes, then its extension
    /// (docs/method.md 8.1): delimited text (comma, semicolon, tab or spaces, found from the header
    /// line or a ``#`` comment header; metadata lines before the header skipped, a rate or start
    /// time they state used when ``rate_hz`` is not given; text columns ignored; header-less
    /// files by column index), raw little-endian binary (``binary`` or the extension ``.f32`` /
    /// ``.f64``; a ``.bin`` file needs ``binary``), MATLAB MAT v5, NumPy ``.npy`` / ``.npz``,
    /// ROS 2 bags in MCAP (``sensor_msgs/msg/Imu``) and PX4 ULog logs.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    /// time_column : str or int, optional
    ///     The time column by name or index from 0 (default: a conventional name, ``t``,
    ///     ``time``, ``timestamp``, ...).
    /// time_unit : str, optional
    ///     ``"s"``, ``"ms"``, ``"us"`` or ``"ns"`` (default: the unit the column name states,
    ///     else s).
    /// index_column : str or int, optional
    ///     A sample-index column (times are index / rate_hz), such as imucal's ``n_samples``.
    /// accel_columns : sequence of 3 str or int, or a list of such, optional
    ///     The accelerometer columns (names or indices; for binary, channel indices); a list of
    ///     triples for several accelerometers (named ``accel1``, ``accel2``, ...).
    /// sensors : dict of str to sequence of 3, optional
    ///     Named accelerometers and their columns, instead of ``accel_columns``.
    /// gyro_columns : sequence of 3 str or int, optional
    ///     Gyro columns read alongside (in ``gyro_path`` when given; default (1, 2, 3) there).
    /// gyro_path : str or os.PathLike, optional
    ///     A second text file of the same session with the same time stamps (imu_tk's gyro log).
    /// delimiter : str, optional
    ///     ``"comma"``, ``"semicolon"``, ``"tab"`` or ``"whitespace"``.
    /// skip_rows : int, optional
    ///     Lines before the header (or the data) to skip (default: found).
    /// header : bool, optional
    ///     Whether there is a header line (default: found).
    /// rate_hz : float, optional
    ///     The sample rate, Hz (text without a time column; binary, where it is required).
    /// binary : str, optional
    ///     ``"f32"`` or ``"f64"``: raw binary frames of ``channels`` values.
    /// channels : int, optional
    ///     Values per binary frame (3 to 4096); None: 3.
    /// first_accel : int, optional
    ///     Binary: index of the first of the three accelerometer channels; None: 0.
    /// format : str, optional
    ///     ``"text"``, ``"f32"``, ``"f64"``, ``"mat"``, ``"npy"``, ``"npz"``, ``"mcap"`` or
    ///     ``"ulog"`` (default: from the file).
    /// topic : str, optional
    ///     MCAP: the ``sensor_msgs/msg/Imu`` topic (default: the only one); ULog: the message
    ///     (default ``sensor_accel``, or ``sensor_combined`` with a gyro; ``sensor_accel.1`` for
    ///     instance 1); MAT and NPZ: the variable.
    /// rows : str, optional
    ///     Only these rows, ``"A..B"`` (row numbers from 0, end excluded) or percentages
    ///     (``"..60%"``).
    /// raw_units : str or tuple, optional
    ///     As for ``from_arrays``.
    ///
    /// Returns
    /// -------
    /// Recording
    ///
    /// Raises
    /// ------
    /// FileMissingError, FilePermissionError, FileIsDirectoryError
    ///     When the file cannot be opened (also ``FileNotFoundError``, ... and ``OSError``).
    /// InputError
    ///     When its content cannot be read (the message names the line and column) or an
    ///     option does not fit the file.
    #[staticmethod]
    #[pyo3(signature = (path, *, time_column = None, time_unit = None, index_column = None, accel_columns = None, sensors = None, gyro_columns = None, gyro_path = None, delimiter = None, skip_rows = None, header = None, rate_hz = None, binary = None, channels = None, first_accel = None, format = None, topic = None, rows = None, raw_units = UnitsArg(RawUnits::Physical)))]
    #[pyo3(
        text_signature = "(path, *, time_column=None, time_unit=None, index_column=None, accel_columns=None, sensors=None, gyro_columns=None, gyro_path=None, delimiter=None, skip_rows=None, header=None, rate_hz=None, binary=None, channels=None, first_accel=None, format=None, topic=None, rows=None, raw_units='physical')"
    )]
    #[allow(clippy::too_many_arguments)]
    fn read(
        py: Python<'_>,
        path: PathBuf,
        time_column: Option<&Bound<'_, PyAny>>,
        time_unit: Option<&str>,
        index_column: Option<&Bound<'_, PyAny>>,
        accel_columns: Option<&Bound<'_, PyAny>>,
        sensors: Option<&Bound<'_, PyDict>>,
        gyro_columns: Option<&Bound<'_, PyAny>>,
        gyro_path: Option<PathBuf>,
        delimiter: Option<&str>,
        skip_rows: Option<usize>,
        header: Option<bool>,
        rate_hz: Option<f64>,
        binary: Option<&str>,
        channels: Option<usize>,
        first_accel: Option<usize>,
        format: Option<&str>,
        topic: Option<String>,
        rows: Option<&str>,
        raw_units: UnitsArg,
    ) -> PyResult<PyRecording> {
        let options = read_options(
            time_column,
            time_unit,
            index_column,
            accel_columns,
            sensors,
            gyro_columns,
            gyro_path,
            delimiter,
            skip_rows,
            header,
            rate_hz,
            binary,
            channels,
            first_accel,
            format,
            topic,
            rows,
        )?;
        read_source(py, &path, &options, raw_units.0)
    }

    /// The same recording with other units.
    ///
    /// Parameters
    /// ----------
    /// raw_units : str or tuple
    ///     As for ``from_arrays``.
    ///
    /// Returns
    /// -------
    /// Recording
    fn with_raw_units(&self, raw_units: UnitsArg) -> PyRecording {
        PyRecording {
            raw_units: raw_units.0,
            ..self.clone()
        }
    }

    /// The sample times, s, or None.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray1<f64>>> {
        self.times.as_ref().map(|t| t.clone().into_pyarray(py))
    }

    /// The sample rate given instead of times, or None.
    #[getter]
    fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }

    /// The first accelerometer, shape (M, 3).
    #[getter]
    fn accel<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let k = self.accel_index(None)?;
        Ok(array_n3(py, &self.sensors[k].2))
    }

    /// The first gyro, shape (M, 3), or None.
    #[getter]
    fn gyro<'py>(&self, py: Python<'py>) -> Option<Bound<'py, numpy::PyArray2<f64>>> {
        self.sensors
            .iter()
            .find(|s| s.1 == SensorKind::Gyro)
            .map(|s| array_n3(py, &s.2))
    }

    /// Every triad by name.
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, _, data) in &self.sensors {
            d.set_item(name, array_n3(py, data))?;
        }
        Ok(d)
    }

    /// Each triad's kind.
    #[getter]
    fn kinds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, kind, _) in &self.sensors {
            d.set_item(name, kind_name(*kind))?;
        }
        Ok(d)
    }

    /// The units of the readings.
    #[getter]
    fn raw_units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self.raw_units {
            RawUnits::Physical => PyString::new(py, "physical").into_any(),
            RawUnits::Auto => PyString::new(py, "auto").into_any(),
            RawUnits::Nominal { offset, scale } => PyTuple::new(
                py,
                [
                    offset.to_vec().into_pyarray(py).into_any(),
                    scale.into_pyobject(py)?.into_any(),
                ],
            )?
            .into_any(),
        })
    }

    /// What the text reader inferred, one dict per file.
    #[getter]
    fn layout<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let layouts = PyList::empty(py);
        for l in &self.layouts {
            let d = PyDict::new(py);
            d.set_item("format", l.format.name())?;
            d.set_item("delimiter", l.delimiter.map(|x| x.name()))?;
            d.set_item("header", l.header.clone())?;
            d.set_item("skipped_lines", l.skipped_lines)?;
            d.set_item("first_data_line", l.first_data_line)?;
            let pairs: Vec<Bound<'_, PyTuple>> = l
                .metadata
                .iter()
                .map(|(k, v)| PyTuple::new(py, [k.as_str(), v.as_str()]))
                .collect::<PyResult<_>>()?;
            d.set_item("metadata", pairs)?;
            d.set_item("stated_rate_hz", l.stated_rate_hz)?;
            d.set_item("stated_start_s", l.stated_start_s)?;
            d.set_item("time_source", &l.time_source)?;
            d.set_item("rate_hz", l.rate_hz)?;
            d.set_item("table", l.table.clone())?;
            d.set_item("ignored_columns", l.ignored_columns.clone())?;
            d.set_item("units", l.units.clone())?;
            d.set_item("notes", l.notes.clone())?;
            d.set_item("description", l.describe())?;
            layouts.append(d)?;
        }
        Ok(layouts)
    }

    /// The file read, or None.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.as_ref().map(|p| p.display().to_string())
    }

    /// Number of samples.
    fn __len__(&self) -> usize {
        self.sensors.first().map_or(0, |s| s.2.len())
    }

    fn __repr__(&self) -> String {
        let n = self.__len__();
        let span = match (&self.times, self.rate_hz) {
            (Some(t), _) if !t.is_empty() => format!(", {:.3} s", t[t.len() - 1] - t[0]),
            (_, Some(r)) => format!(", {r} Hz"),
            _ => String::new(),
        };
        let names: Vec<String> = self
            .sensors
            .iter()
            .map(|(n, k, _)| format!("{n} ({})", kind_name(*k)))
            .collect();
        let from = self.path.as_ref().map_or(String::new(), |p| {
            format!(", from {:?}", p.display().to_string())
        });
        format!("Recording({n} samples{span}, {}{from})", names.join(", "))
    }
}

/// The keyword arguments of `Recording.read` as the core's reading options, as they are (the
/// core decides what they mean for the file).
#[allow(clippy::too_many_arguments)]
pub(crate) fn read_options(
    time_column: Option<&Bound<'_, PyAny>>,
    time_unit: Option<&str>,
    index_column: Option<&Bound<'_, PyAny>>,
    accel_columns: Option<&Bound<'_, PyAny>>,
    sensors: Option<&Bound<'_, PyDict>>,
    gyro_columns: Option<&Bound<'_, PyAny>>,
    gyro_path: Option<PathBuf>,
    delimiter: Option<&str>,
    skip_rows: Option<usize>,
    header: Option<bool>,
    rate_hz: Option<f64>,
    binary: Option<&str>,
    channels: Option<usize>,
    first_accel: Option<usize>,
    format: Option<&str>,
    topic: Option<String>,
    rows: Option<&str>,
) -> PyResult<ReadOptions> {
    let (columns, named) = accelerometers_arg(accel_columns, sensors)?;
    let core = |e| PyErr::from(CoreError(e));
    ReadOptions::default()
        .format_or_binary(parse::<FileFormat>(format)?, binary)
        .map_err(core)?
        .topic(topic)
        .delimiter(parse::<Delimiter>(delimiter)?)
        .skip_rows(skip_rows)
        .header(header)
        .time_column(
            time_column
                .map(|c| column_arg(c, "time_column"))
                .transpose()?,
        )
        .time_unit(parse::<TimeUnit>(time_unit)?)
        .index_column(
            index_column
                .map(|c| column_arg(c, "index_column"))
                .transpose()?,
        )
        .gyro_columns(
            gyro_columns
                .map(|g| columns_arg(g, "gyro_columns"))
                .transpose()?,
        )
        .gyro_file(gyro_path)
        .rate_hz(rate_hz)
        .channels(channels)
        .first_accel(first_accel)
        .rows(parse::<RowRange>(rows)?)
        .accelerometers(columns, named)
        .map_err(core)
}

/// Read the file whole through the core ([`read_whole`]), with the GIL released.
fn read_source(
    py: Python<'_>,
    path: &std::path::Path,
    options: &ReadOptions,
    raw_units: RawUnits,
) -> PyResult<PyRecording> {
    let whole = py.detach(|| read_whole(path, options)).map_err(CoreError)?;
    let sensors = whole
        .info
        .triads
        .iter()
        .zip(whole.readings)
        .map(|(t, d)| (t.name.clone(), t.kind, d))
        .collect();
    Ok(PyRecording {
        times: Some(whole.times),
        rate_hz: None,
        sensors,
        raw_units,
        layouts: whole.info.layouts,
        path: Some(path.to_path_buf()),
    })
}

/// Read a recording file whole: the same as ``Recording.read`` (every argument alike).
///
/// Returns
/// -------
/// Recording
#[pyfunction]
#[pyo3(signature = (path, *, time_column = None, time_unit = None, index_column = None, accel_columns = None, sensors = None, gyro_columns = None, gyro_path = None, delimiter = None, skip_rows = None, header = None, rate_hz = None, binary = None, channels = None, first_accel = None, format = None, topic = None, rows = None, raw_units = UnitsArg(RawUnits::Physical)))]
#[pyo3(
    text_signature = "(path, *, time_column=None, time_unit=None, index_column=None, accel_columns=None, sensors=None, gyro_columns=None, gyro_path=None, delimiter=None, skip_rows=None, header=None, rate_hz=None, binary=None, channels=None, first_accel=None, format=None, topic=None, rows=None, raw_units='physical')"
)]
#[allow(clippy::too_many_arguments)]
pub fn read_recording(
    py: Python<'_>,
    path: PathBuf,
    time_column: Option<&Bound<'_, PyAny>>,
    time_unit: Option<&str>,
    index_column: Option<&Bound<'_, PyAny>>,
    accel_columns: Option<&Bound<'_, PyAny>>,
    sensors: Option<&Bound<'_, PyDict>>,
    gyro_columns: Option<&Bound<'_, PyAny>>,
    gyro_path: Option<PathBuf>,
    delimiter: Option<&str>,
    skip_rows: Option<usize>,
    header: Option<bool>,
    rate_hz: Option<f64>,
    binary: Option<&str>,
    channels: Option<usize>,
    first_accel: Option<usize>,
    format: Option<&str>,
    topic: Option<String>,
    rows: Option<&str>,
    raw_units: UnitsArg,
) -> PyResult<PyRecording> {
    PyRecording::read(
        py,
        path,
        time_column,
        time_unit,
        index_column,
        accel_columns,
        sensors,
        gyro_columns,
        gyro_path,
        delimiter,
        skip_rows,
        header,
        rate_hz,
        binary,
        channels,
        first_accel,
        format,
        topic,
        rows,
        raw_units,
    )
}

/// Readings, and their times when the DataFrame gives them.
pub(crate) type ReadingsAndTimes = (Vec<[f64; 3]>, Option<Vec<f64>>);

/// Whether `obj` is a pandas DataFrame (duck-typed: `columns` and `to_numpy`, not an array).
pub(crate) fn is_dataframe(obj: &Bound<'_, PyAny>) -> bool {
    obj.hasattr("columns").unwrap_or(false)
        && obj.hasattr("to_numpy").unwrap_or(false)
        && obj.hasattr("iloc").unwrap_or(false)
}

/// A DataFrame recording as readings and optional times, its columns found by the core
/// ([`named_columns`]: `accel_columns` else a conventional triple, the time column in the unit
/// its name states, else a sample-index column or the row number with `rate_hz`).
pub(crate) fn dataframe_columns(
    df: &Bound<'_, PyAny>,
    time_column: Option<&str>,
    accel_columns: Option<&[String; 3]>,
    rate_hz: Option<f64>,
) -> PyResult<ReadingsAndTimes> {
    let names: Vec<String> = df
        .getattr("columns")?
        .try_iter()?
        .map(|c| c.and_then(|c| c.str().map(|s| s.to_string())))
        .collect::<PyResult<_>>()?;
    let found = named_columns(&names, time_column, accel_columns).map_err(CoreError)?;
    let column = |i: usize| -> PyResult<Vec<f64>> {
        let col = df
            .getattr("iloc")?
            .get_item((pyo3::types::PySlice::full(df.py()), i))?;
        vector(
            &col.call_method0("to_numpy")?,
            &format!("column `{}`", quote(&names[i])),
        )
    };
    let [a, b, c] = found.accel.map(column);
    let (a, b, c) = (a?, b?, c?);
    let readings: Vec<[f64; 3]> = (0..a.len()).map(|i| [a[i], b[i], c[i]]).collect();
    let values = match found.time {
        NamedTime::Column { index, .. } | NamedTime::Index(index) => column(index)?,
        NamedTime::Rows => Vec::new(),
    };
    let times = found.times(&names, &values, rate_hz).map_err(CoreError)?;
    Ok((readings, times))
}
