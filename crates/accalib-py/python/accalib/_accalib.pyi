# Hand-written stubs of the Rust extension module, checked against the built module by
# `python -m mypy.stubtest accalib._accalib` (scripts/test-python.sh).

import os
from collections.abc import Sequence
from typing import Any, ClassVar, Literal, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "Plan",
    "Budget",
    "Calibration",
    "GyroCalibration",
    "Guaranteed",
    "IterationRecord",
    "NoGuarantee",
    "InconsistentPosition",
    "BudgetEntry",
    "BudgetUsed",
    "PlanBounds",
    "Design",
    "Truth",
    "calibrate",
    "calibrate_recording",
    "calibrate_many",
    "Batch",
    "UnitResult",
    "Observations",
    "simulate",
    "simulate_session",
    "Recording",
    "SegmentOptions",
    "Segment",
    "Detection",
    "Matching",
    "Segmentation",
    "segment",
    "bound",
    "design",
    "read_samples",
    "write_samples",
    "import_calibration",
    "read_recording",
    "__version__",
    "AccalibError",
    "InputError",
    "FileError",
    "FileMissingError",
    "FilePermissionError",
    "FileIsDirectoryError",
    "IdentifiabilityError",
    "ConvergenceError",
    "SolverError",
]

__version__: str

_ArrayLike = npt.ArrayLike
_F64_1D = np.ndarray[tuple[int], np.dtype[np.float64]]
_F64_2D = np.ndarray[tuple[int, int], np.dtype[np.float64]]
_I64_1D = np.ndarray[tuple[int], np.dtype[np.int64]]
_Path = str | os.PathLike[str]
_RawUnits = Literal["physical", "auto"] | tuple[_ArrayLike, float]
_Estimator = Literal[
    "regularised-least-squares", "weighted-least-squares", "closed", "least-squares", "minimax"
]
_NoiseKind = Literal["uniform", "gaussian"]
_BinaryType = Literal["f32", "f64"]
_FileFormat = Literal["text", "csv", "f32", "f64", "mat", "npy", "npz", "mcap", "ulog"]
_StopReason = Literal["converged", "fixed-count", "max-iterations"]
_GuaranteeKind = Literal["a-priori", "a-posteriori"]

class AccalibError(Exception):
    """Base class of every error accalib raises."""

    variant: str
    """The core error variant (``"UnitMismatch"``, ``"CountMismatch"``, ...), ``"Conversion"``
    for a shape or type problem found before the core was called."""

class InputError(AccalibError, ValueError):
    """Bad input: a shape, a value, a unit, a name or an option is wrong."""

class FileError(AccalibError, OSError):
    """A file could not be read or written. Also an OSError."""

    path: str
    """The file concerned."""

class FileMissingError(FileError, FileNotFoundError):
    """The file does not exist. Also a FileNotFoundError."""

class FilePermissionError(FileError, PermissionError):
    """The file may not be read or written. Also a PermissionError."""

class FileIsDirectoryError(FileError, IsADirectoryError):
    """A directory was given where a file is needed. Also an IsADirectoryError."""

class IdentifiabilityError(AccalibError):
    """The plan or the directions cannot determine a parameter."""

class ConvergenceError(AccalibError):
    """The iteration moved away from a solution."""

class SolverError(AccalibError):
    """A linear program was not solved."""

@final
class Plan:
    """A calibration plan: the nominal direction of the specific force per position."""

    NAMES: ClassVar[list[str]]
    __hash__: ClassVar[None]  # type: ignore[assignment]
    @staticmethod
    def optimal18() -> Plan: ...
    @staticmethod
    def six() -> Plan: ...
    @staticmethod
    def twelve() -> Plan: ...
    @staticmethod
    def fourteen() -> Plan: ...
    @staticmethod
    def by_name(name: str) -> Plan: ...
    @staticmethod
    def from_directions(directions: _ArrayLike, name: str = "user") -> Plan: ...
    @staticmethod
    def read(name_or_path: _Path) -> Plan: ...
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def directions(self) -> _F64_2D:
        """Unit directions, shape (N, 3)."""
    @property
    def identifiable(self) -> list[str]: ...
    @property
    def rank(self) -> int: ...
    def instructions(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Budget:
    """The error budget (relative to g', angles in rad); entries left out come from the data."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __new__(
        cls,
        *,
        prior_bound: float | None = None,
        bias_bound: float | None = None,
        stand_error: float | None = None,
        noise: float | Sequence[float] | None = None,
        g_error: float | None = None,
    ) -> Budget: ...
    @staticmethod
    def paper() -> Budget: ...
    @property
    def prior_bound(self) -> float | None: ...
    @property
    def bias_bound(self) -> float | None: ...
    @property
    def stand_error(self) -> float | None: ...
    @property
    def noise(self) -> tuple[float, float, float] | None: ...
    @property
    def g_error(self) -> float | None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Calibration:
    """The result of a calibration (immutable)."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def bias(self) -> _F64_1D:
        """Biases, shape (3,), reading unit."""
    @property
    def scale_error(self) -> _F64_1D:
        """Scale errors, shape (3,), relative to g'."""
    @property
    def skew_rad(self) -> _F64_1D:
        """Skew angles phi_12, phi_13, phi_23, shape (3,), rad; NaN where not identified."""
    @property
    def matrix(self) -> _F64_2D:
        """The symmetric matrix I + Z, shape (3, 3)."""
    @property
    def identified(self) -> list[str]: ...
    @property
    def guaranteed(self) -> Guaranteed | None: ...
    @property
    def budget(self) -> BudgetUsed | None: ...
    @property
    def no_guarantee(self) -> NoGuarantee | None: ...
    @property
    def verdict(self) -> str: ...
    @property
    def residuals(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def iterations(self) -> int: ...
    @property
    def trace(self) -> list[IterationRecord]: ...
    @property
    def stop(self) -> _StopReason: ...
    @property
    def converged(self) -> bool: ...
    @property
    def inconsistent_positions(self) -> list[InconsistentPosition]: ...
    @property
    def estimator(self) -> _Estimator: ...
    @property
    def plan(self) -> str: ...
    @property
    def g(self) -> float: ...
    @property
    def point_estimate(self) -> dict[str, Any] | None:
        """What the regularised point estimate found: ``model_error_rms`` and ``held`` (the
        cross terms held towards the prior's centre); None for the other estimators."""
    @property
    def mounting_rotation(self) -> dict[str, Any] | None:
        """The block's rotation against the stand when the vector measurement identified it
        (``rotation_vector``, ``matrix``, ``half_width_rad``); None on a rough stand."""
    @property
    def carried_by(self) -> dict[str, Literal["norm", "vector", "norm+vector"]]: ...
    @property
    def gyro(self) -> GyroCalibration | None:
        """The gyro triad's calibration (from ``calibrate_recording(..., gyro_unit=...)``), or None."""
    @property
    def segmentation(self) -> Segmentation | None:
        """For a calibration from a recording: its static intervals and their plan positions
        (not part of the calibration file, nor of ``==`` and pickling). None otherwise."""
    @property
    def holdout(self) -> dict[str, Any] | None:
        """The hold-out score of ``calibrate_recording(..., holdout=...)``: ``recording``,
        ``sensor``, ``windows``, ``rms``, ``worst``, ``residuals``, ``description``; else None."""
    @overload
    def apply(self, raw: _ArrayLike, gyro: None = None) -> npt.NDArray[np.float64]: ...
    @overload
    def apply(
        self, raw: _ArrayLike, gyro: _ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Correct one raw reading (3,) -> (3,), or M readings (M, 3) -> (M, 3); with ``gyro``
        (M, 3) raw gyro readings of the same rows, the tuple (f, w), w in rad/s."""
    @property
    def import_notes(self) -> list[str]:
        """What an import could not carry over; empty unless the calibration was imported."""
    def __str__(self) -> str:
        """The report ``accalib calibrate`` prints: the verdict, the parameters with their
        guaranteed intervals (bounds rounded up, intervals outward), the budget, the residuals,
        the iteration trace, the gyro."""
    def _repr_html_(self) -> str:
        """The same report as HTML, with the report picture (SVG) folded under it."""
    def export(
        self,
        format: str,
        *,
        unit: str | None = None,
        output_unit: str | None = None,
        gravity: float | None = None,
        name: str | None = None,
        gyro_unit: str | None = None,
    ) -> str:
        """The calibration exported to ``format`` (imucal, c-header, rust, px4, ardupilot,
        openvins, ros-imu-calib), as the file's text."""
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Calibration: ...
    def save(self, path: _Path, *, force: bool = False) -> None:
        """Write the calibration file (whole or not at all); a read-only file only with
        ``force=True``."""
    @staticmethod
    def load(path: _Path) -> Calibration: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Guaranteed:
    """The guaranteed intervals of the true parameters (not centred on the reported values in
    general) and their half-widths around the reported parameters."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def intervals(self) -> _F64_2D:
        """[lo, hi] per parameter, shape (9, 2), parameter order (biases in the reading unit)."""
    @property
    def bounding_estimator(self) -> Literal["closed", "minimax"]: ...
    @property
    def wide(self) -> list[dict[str, Any]]:
        """The intervals too wide to be informative, each with why and what would narrow it."""
    @property
    def bias(self) -> _F64_1D: ...
    @property
    def scale_error(self) -> _F64_1D: ...
    @property
    def skew_rad(self) -> _F64_1D: ...
    @property
    def kind(self) -> _GuaranteeKind: ...
    @property
    def statement(self) -> str: ...
    @property
    def contraction(self) -> float: ...
    @property
    def per_iteration(self) -> _F64_2D:
        """Half-widths per iteration, shape (K, 9), parameter order (bias in g')."""
    def by_name(self) -> dict[str, float]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class IterationRecord:
    """One iteration of the procedure."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def iteration(self) -> int: ...
    @property
    def update(self) -> float: ...
    @property
    def z_rms(self) -> float: ...
    @property
    def bias(self) -> _F64_1D: ...
    @property
    def scale_error(self) -> _F64_1D: ...
    @property
    def skew_rad(self) -> _F64_1D: ...
    @property
    def matrix(self) -> _F64_2D: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class NoGuarantee:
    """Why a calibration carries no guarantee."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def reason(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def details(self) -> dict[str, Any]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class InconsistentPosition:
    """A position the consistency check rejected."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def position(self) -> int: ...
    @property
    def residual(self) -> float: ...
    @property
    def bound(self) -> float: ...
    @property
    def dropped(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class BudgetEntry:
    """One entry of the budget a calibration used, with its source."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def value(self) -> float: ...
    @property
    def source(self) -> Literal["given", "from-data", "assumed", "raised", "not-used"]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class BudgetUsed:
    """The budget a calibration used: every entry with its value and source."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def prior_bound(self) -> BudgetEntry: ...
    @property
    def bias_bound(self) -> BudgetEntry: ...
    @property
    def stand_error(self) -> BudgetEntry: ...
    @property
    def g_error(self) -> BudgetEntry: ...
    @property
    def noise(self) -> _F64_1D: ...
    @property
    def noise_source(self) -> str: ...
    def describe(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class PlanBounds:
    """Guaranteed errors of a plan under a noise budget (``accalib.bound``)."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def plan(self) -> str: ...
    @property
    def parameters(self) -> list[str]: ...
    @property
    def bound(self) -> _F64_1D: ...
    @property
    def factor(self) -> _F64_1D | None: ...
    @property
    def bias_g(self) -> _F64_1D: ...
    @property
    def scale_error(self) -> _F64_1D: ...
    @property
    def skew_rad(self) -> _F64_1D: ...
    @property
    def weights(self) -> _F64_2D: ...
    @property
    def certificate(self) -> _F64_2D: ...
    @property
    def status(self) -> list[str | None]: ...
    @property
    def lp_iterations(self) -> list[int]: ...
    @property
    def budget(self) -> dict[str, Any]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Design:
    """A plan designed for a stand and its certificate (``accalib.design``)."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def reachable(self) -> str: ...
    @property
    def plan(self) -> Plan: ...
    @property
    def directions(self) -> _F64_2D: ...
    @property
    def instructions(self) -> list[str]: ...
    @property
    def value(self) -> float: ...
    @property
    def bounds(self) -> _F64_1D: ...
    @property
    def lower_bound(self) -> float: ...
    @property
    def lower_bound_method(self) -> str: ...
    @property
    def gap(self) -> float: ...
    @property
    def best_named(self) -> str | None: ...
    @property
    def d_optimal_value(self) -> float | None: ...
    @property
    def d_optimal_directions(self) -> _F64_2D: ...
    @property
    def candidates(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    def plan_file_text(self) -> str: ...
    def write(self, path: _Path) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Truth:
    """The exact parameters of a simulated block."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def bias(self) -> _F64_1D: ...
    @property
    def scale_error(self) -> _F64_1D: ...
    @property
    def scale_error_relative_to_assumed_g(self) -> _F64_1D: ...
    @property
    def skew_rad(self) -> _F64_1D: ...
    @property
    def matrix(self) -> _F64_2D: ...
    @property
    def g_true(self) -> float: ...
    @property
    def g_assumed(self) -> float: ...
    @property
    def block(self) -> dict[str, Any] | None: ...
    @property
    def dwells(self) -> _F64_2D | None: ...
    @property
    def directions(self) -> _F64_2D | None: ...
    @property
    def hand_cut(self) -> _F64_2D | None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class GyroCalibration:
    """The gyro triad's calibration: raw = matrix @ w + bias + g_sensitivity @ f, w in rad/s
    in the accelerometer's calibrated frame."""

    @property
    def bias(self) -> _F64_1D: ...
    @property
    def matrix(self) -> _F64_2D: ...
    @property
    def scale_error(self) -> _F64_1D: ...
    @property
    def cross_axis(self) -> _F64_1D: ...
    @property
    def g_sensitivity(self) -> _F64_2D | None: ...
    @property
    def unit(self) -> Literal["rad/s", "deg/s", "raw"]: ...
    @property
    def method(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def intervals(self) -> dict[str, Any] | None: ...
    @property
    def residuals(self) -> dict[str, Any]: ...
    @property
    def notes(self) -> list[str]: ...
    def apply(self, raw: _ArrayLike, specific_force: _ArrayLike | None = None) -> _F64_2D: ...
    def to_dict(self) -> dict[str, Any]: ...

@final
class Observations:
    """Simulated observations: per-position means and the raw samples behind them."""

    @property
    def plan(self) -> Plan: ...
    @property
    def g(self) -> float: ...
    @property
    def readings(self) -> _F64_2D: ...
    @property
    def directions(self) -> _F64_2D: ...
    @property
    def measured_directions(self) -> bool: ...
    @property
    def positions(self) -> _I64_1D: ...
    @property
    def counts(self) -> _I64_1D: ...
    @property
    def spread(self) -> _F64_2D: ...
    @property
    def samples(self) -> _F64_2D: ...
    @property
    def sample_positions(self) -> _I64_1D: ...
    @property
    def sample_directions(self) -> _F64_2D | None: ...
    def __len__(self) -> int: ...

def calibrate(
    readings: _ArrayLike,
    *,
    plan: Plan | str | None = None,
    directions: _ArrayLike | None = None,
    positions: _ArrayLike | None = None,
    g: float = 9.80665,
    iterations: int | None = None,
    estimator: _Estimator = "regularised-least-squares",
    budget: Budget | dict[str, Any] | None = None,
    drop_inconsistent: bool = False,
) -> Calibration:
    """Calibrate an accelerometer triad from per-position means or labelled samples
    (``readings``; with ``positions`` one row per sample). ``g`` defaults to 9.80665 (standard
    gravity, m/s²). ``plan="auto"`` calibrates a table without directions (pre-averaged poses
    or labelled samples) with the data's own directions."""

def calibrate_recording(
    recording: Recording | _Path | Sequence[Recording | _Path],
    *,
    plan: Plan | str | None = None,
    g: float = 9.80665,
    iterations: int | None = None,
    estimator: _Estimator = "regularised-least-squares",
    budget: Budget | dict[str, Any] | None = None,
    drop_inconsistent: bool = False,
    options: SegmentOptions | None = None,
    sections: _Path | None = None,
    segments: _Path | None = None,
    sensor: str | None = None,
    gyro: bool | None = None,
    gyro_unit: Literal["rad/s", "deg/s", "auto"] | None = None,
    gyro_raw_scale: float | None = None,
    latitude: float | None = None,
    rotation_angle: float | None = None,
    rows: str | None = None,
    holdout: Recording | _Path | None = None,
) -> Calibration:
    """Calibrate from a whole recording (or a list of recordings of one unit, each its own):
    static intervals found (or given), matched to ``plan`` (``"auto"``: the data's own
    directions; default optimal18, six with imucal's section list) and calibrated; the result's
    ``segmentation`` is set. With ``gyro_unit`` or ``gyro_raw_scale`` (raw units per rad/s) the
    recording's gyro triad is calibrated too, in the accelerometer's frame (``cal.gyro``;
    ``gyro_unit="auto"``: the unit told by the section list's rotations); so it is when
    ``sections`` names rotations and the recording has a gyro (``gyro=False``: the
    accelerometer alone);
    ``sections`` rotations (imucal's x_rot, y_rot, z_rot) are taken as ``rotation_angle`` degrees
    (default -360), ``latitude`` removes the vertical Earth rate, and ``rows`` (``"A..B"``,
    ``"..60%"``) selects the rows. ``holdout``: ``cal.holdout`` scores the result on that
    recording (RMS over its static windows of |c|/g' - 1)."""

_Verdict = Literal["pass", "fail", "no-guarantee", "error"]

@final
class UnitResult:
    """One unit of a batch: its verdict and reasons, its parameters with their guaranteed
    intervals and fleet z-scores, and its calibration."""

    @property
    def name(self) -> str: ...
    @property
    def verdict(self) -> _Verdict: ...
    @property
    def reasons(self) -> list[str]: ...
    @property
    def reason(self) -> str: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def suspect(self) -> list[str]: ...
    @property
    def parameters(
        self,
    ) -> dict[str, tuple[float | None, float | None, float | None, float | None]]: ...
    @property
    def z(self) -> dict[str, float | None]: ...
    @property
    def holdout_rms(self) -> float | None: ...
    @property
    def calibration(self) -> Calibration | None: ...
    def to_dict(self) -> dict[str, Any]: ...

@final
class Batch:
    """A batch of units: every unit's result, the verdict counts, the fleet's statistics and
    the suspect units; ``str()`` is its report, ``_repr_html_`` adds the fleet picture."""

    @property
    def units(self) -> list[UnitResult]: ...
    @property
    def counts(self) -> dict[_Verdict, int]: ...
    @property
    def all_passed(self) -> bool: ...
    @property
    def suspects(self) -> list[tuple[str, str, float, float]]: ...
    @property
    def stats(self) -> dict[str, dict[str, float] | None]: ...
    def rows(self) -> list[dict[str, Any]]: ...
    def svg(self) -> str: ...
    @staticmethod
    def from_rows(
        rows: Sequence[dict[str, Any]],
        *,
        spec: _Path | dict[str, Any] | None = None,
        suspect_z: float = 3.5,
    ) -> Batch: ...
    def __len__(self) -> int: ...
    def _repr_html_(self) -> str: ...

def calibrate_many(
    units: Sequence[_ArrayLike | tuple[_ArrayLike, _ArrayLike] | Recording],
    *,
    names: Sequence[str] | None = None,
    rate: float | None = None,
    plan: Plan | str = "optimal18",
    g: float = 9.80665,
    iterations: int | None = None,
    estimator: _Estimator = "closed",
    budget: Budget | dict[str, Any] | None = None,
    drop_inconsistent: bool = False,
    options: SegmentOptions | None = None,
    spec: _Path | dict[str, Any] | None = None,
    threads: int | None = None,
    suspect_z: float = 3.5,
) -> Batch:
    """Calibrate many units in one call, in parallel with the GIL released, each as
    ``calibrate_recording`` would (budget from the data unless given), each signed off
    against ``spec``; units are (N, 3) arrays with ``rate``, ``(times, readings)`` pairs or
    Recordings. A unit that cannot be calibrated gets the verdict ``"error"``."""

def simulate(
    plan: Plan | str,
    *,
    seed: int,
    stand_error: float | None = None,
    noise: float | None = None,
    noise_kind: _NoiseKind = "uniform",
    samples: int | None = None,
    block: dict[str, Any] | None = None,
    off_plan: float | None = None,
    g: float | None = None,
    mount_error: float | None = None,
    block_bound: float | None = None,
    bias_bound: float | None = None,
    g_relative_error: float | None = None,
    g_relative_error_bound: float | None = None,
) -> tuple[Observations, Truth]:
    """Simulate a calibration run from an explicit seed."""

def simulate_session(
    plan: Plan | str,
    *,
    seed: int,
    stand_error: float | None = None,
    noise: float | None = None,
    noise_kind: _NoiseKind = "uniform",
    rate_hz: float | None = None,
    dwell_s: float | None = None,
    dwell_jitter_s: float | None = None,
    move_s: float | None = None,
    initial_rest_s: float | None = None,
    settle_s: float | None = None,
    settle_amplitude: float | None = None,
    motion_amplitude: float | None = None,
    adc: dict[str, Any] | None = None,
    poses: _ArrayLike | None = None,
    block: dict[str, Any] | None = None,
    g: float | None = None,
    mount_error: float | None = None,
    block_bound: float | None = None,
    bias_bound: float | None = None,
    g_relative_error: float | None = None,
    g_relative_error_bound: float | None = None,
) -> tuple[Recording, Truth]:
    """Simulate a continuous session: the recording (``times`` (M,) s, ``accel`` (M, 3)) and
    the truth (with ``dwells`` (P, 2), ``directions`` (P, 3), ``hand_cut`` (P, 3))."""

@final
class Segment:
    """One candidate static interval of a recording."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def index(self) -> int:
        """1-based candidate number, time order."""
    @property
    def start_s(self) -> float: ...
    @property
    def end_s(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def mean(self) -> _F64_1D:
        """Mean reading, shape (3,), input unit."""
    @property
    def spread(self) -> _F64_1D:
        """Standard deviation per axis, shape (3,), input unit."""
    @property
    def kept(self) -> bool: ...
    @property
    def reason(self) -> str | None:
        """Why it was rejected; None when kept."""
    @property
    def position(self) -> int | None:
        """The matched 1-based plan position; None before matching or when rejected."""
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Detection:
    """What the static-interval detector saw in a recording."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def segments(self) -> list[Segment]: ...
    @property
    def kept(self) -> list[Segment]: ...
    @property
    def noise_floor(self) -> float: ...
    @property
    def floor_source(self) -> Literal["initial rest", "quantile"]: ...
    @property
    def threshold(self) -> float: ...
    @property
    def windows(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def norm_trace(self) -> _F64_2D:
        """Time (s) and norm of the window mean (input unit), shape (K, 2)."""
    def summary(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def kept_means(self) -> _F64_2D:
        """Means of the kept segments, shape (K, 3), input unit."""
    def __len__(self) -> int: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Matching:
    """What matching the kept segments to a plan decided."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def plan(self) -> Plan: ...
    @property
    def coverage(self) -> list[list[int]]: ...
    @property
    def offset(self) -> _F64_1D: ...
    @property
    def g(self) -> float: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def observations(self) -> Observations: ...
    @property
    def factors(self) -> dict[str, float] | None: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

@final
class Segmentation:
    """The static intervals of a recording: ``detection`` and (with a plan) ``matching``."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    @property
    def detection(self) -> Detection: ...
    @property
    def matching(self) -> Matching | None: ...
    def summary(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, value: object, /) -> bool: ...  # type: ignore[override]

@final
class SegmentOptions:
    """The static-interval detector's options, with the core's defaults."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __new__(
        cls,
        *,
        window_s: float = 0.25,
        threshold: float = 4.0,
        min_dwell_s: float = 2.0,
        trim_s: float = 0.25,
        initial_rest_s: float = 2.0,
        floor_quantile: float = 0.1,
        drift_factor: float = 2.0,
        trim_by_data: bool = True,
    ) -> SegmentOptions: ...
    @property
    def window_s(self) -> float: ...
    @property
    def threshold(self) -> float: ...
    @property
    def min_dwell_s(self) -> float: ...
    @property
    def trim_s(self) -> float: ...
    @property
    def initial_rest_s(self) -> float: ...
    @property
    def floor_quantile(self) -> float: ...
    @property
    def drift_factor(self) -> float: ...
    @property
    def trim_by_data(self) -> bool: ...
    def to_dict(self) -> dict[str, float | bool]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

_Column = str | int
_Columns = Sequence[_Column] | str

@final
class Recording:
    """A recording of a calibration session in memory: times (or a rate), every triad read
    (accelerometers, the gyro when read) and the readings' units."""

    @staticmethod
    def from_arrays(
        raw: _ArrayLike,
        *,
        times: _ArrayLike | None = None,
        rate_hz: float | None = None,
        gyro: _ArrayLike | None = None,
        raw_units: _RawUnits = "physical",
    ) -> Recording: ...
    @staticmethod
    def from_dataframe(
        df: Any,
        *,
        time_column: str | None = None,
        accel_columns: Sequence[str] | None = None,
        rate_hz: float | None = None,
        raw_units: _RawUnits = "physical",
    ) -> Recording: ...
    @staticmethod
    def read(
        path: _Path,
        *,
        time_column: _Column | None = None,
        time_unit: Literal["s", "ms", "us", "ns"] | None = None,
        index_column: _Column | None = None,
        accel_columns: _Columns | Sequence[_Columns] | None = None,
        sensors: dict[str, _Columns] | None = None,
        gyro_columns: _Columns | None = None,
        gyro_path: _Path | None = None,
        delimiter: Literal["comma", "semicolon", "tab", "whitespace"] | None = None,
        skip_rows: int | None = None,
        header: bool | None = None,
        rate_hz: float | None = None,
        binary: _BinaryType | None = None,
        channels: int | None = None,
        first_accel: int | None = None,
        format: _FileFormat | None = None,
        topic: str | None = None,
        rows: str | None = None,
        raw_units: _RawUnits = "physical",
    ) -> Recording: ...
    def with_raw_units(self, raw_units: _RawUnits) -> Recording: ...
    @property
    def times(self) -> _F64_1D | None: ...
    @property
    def rate_hz(self) -> float | None: ...
    @property
    def accel(self) -> _F64_2D: ...
    @property
    def gyro(self) -> _F64_2D | None: ...
    @property
    def sensors(self) -> dict[str, _F64_2D]: ...
    @property
    def kinds(self) -> dict[str, Literal["accelerometer", "gyro"]]: ...
    @property
    def raw_units(self) -> str | tuple[_F64_1D, float]: ...
    @property
    def layout(self) -> list[dict[str, Any]]: ...
    @property
    def path(self) -> str | None: ...
    def __len__(self) -> int: ...

def segment(
    recording: Recording | _Path,
    *,
    plan: Plan | str | None = None,
    g: float = 9.80665,
    options: SegmentOptions | None = None,
    sections: _Path | None = None,
    segments: _Path | None = None,
    sensor: str | None = None,
) -> Segmentation:
    """Find the static intervals of a recording and, with ``plan`` (a name, a Plan or
    ``"auto"``), match them to its positions."""

def bound(
    plan: Plan | str,
    *,
    noise: float | _ArrayLike,
    per_axis: bool = True,
    g_error: float = 0.0,
    directions: _ArrayLike | None = None,
) -> PlanBounds:
    """Guaranteed errors of a plan under a noise budget: ``noise`` one bound, three per-axis
    bounds (``per_axis=True``) or one per position on the norm measurement
    (``per_axis=False``)."""

def design(
    reachable: str | os.PathLike[str] | _ArrayLike,
    n: int,
    *,
    objective: str | None = None,
    noise: float | Sequence[float] | None = None,
    per_axis: bool = True,
    g_error: float | None = None,
    stand_error: float | None = None,
    prior_bound: float | None = None,
    bias_bound: float | None = None,
) -> Design:
    """Design an N-position plan for the orientations a stand can reach, with a certificate."""

def read_samples(path: _Path) -> tuple[_F64_2D, _I64_1D, _F64_2D | None]:
    """Read an observation file: readings (M, 3), positions (M,), directions (M, 3) or None."""

def read_recording(
    path: _Path,
    *,
    time_column: _Column | None = None,
    time_unit: Literal["s", "ms", "us", "ns"] | None = None,
    index_column: _Column | None = None,
    accel_columns: _Columns | Sequence[_Columns] | None = None,
    sensors: dict[str, _Columns] | None = None,
    gyro_columns: _Columns | None = None,
    gyro_path: _Path | None = None,
    delimiter: Literal["comma", "semicolon", "tab", "whitespace"] | None = None,
    skip_rows: int | None = None,
    header: bool | None = None,
    rate_hz: float | None = None,
    binary: _BinaryType | None = None,
    channels: int | None = None,
    first_accel: int | None = None,
    format: _FileFormat | None = None,
    topic: str | None = None,
    rows: str | None = None,
    raw_units: _RawUnits = "physical",
) -> Recording:
    """Read a recording file whole: the same as ``Recording.read``."""

def write_samples(
    path: _Path,
    readings: _ArrayLike,
    *,
    positions: _ArrayLike | None = None,
    directions: _ArrayLike | None = None,
    force: bool = False,
) -> None:
    """Write an observation CSV file (a read-only file only with ``force=True``)."""

def import_calibration(
    path: _Path,
    format: str,
    *,
    unit: str | None = None,
    gravity: float | None = None,
) -> Calibration:
    """Import a calibration from an imucal, OpenVINS or ROS imu_calib file (the model and g';
    no iteration trace, residuals or guarantee)."""
