# Hand-written stubs of the Rust extension module, checked against the built module by
# `python -m mypy.stubtest accalib._accalib` (scripts/test-python.sh).

import os
from typing import Any, ClassVar, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Plan",
    "Budget",
    "Calibration",
    "calibrate",
    "Observations",
    "simulate",
    "bound",
    "read_samples",
    "write_samples",
    "__version__",
    "AccalibError",
    "InputError",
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

class AccalibError(Exception):
    """Base class of every error accalib raises."""

    variant: str
    """The core error variant (``"UnitMismatch"``, ``"CountMismatch"``, ...), ``"Conversion"``
    for a shape or type problem found before the core was called."""

class InputError(AccalibError, ValueError):
    """Bad input: a shape, a value, a unit, a name or an option is wrong."""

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
    """The a-priori error budget (relative to g', angles in rad)."""

    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __new__(
        cls,
        *,
        prior_bound: float | None = None,
        bias_bound: float | None = None,
        stand_error: float | None = None,
        noise: float | None = None,
        g_error: float | None = None,
    ) -> Budget: ...
    @property
    def prior_bound(self) -> float: ...
    @property
    def bias_bound(self) -> float: ...
    @property
    def stand_error(self) -> float: ...
    @property
    def noise(self) -> float: ...
    @property
    def g_error(self) -> float: ...
    def to_dict(self) -> dict[str, float]: ...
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
    def guaranteed(self) -> dict[str, Any] | None: ...
    @property
    def residuals(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def iterations(self) -> int: ...
    @property
    def trace(self) -> list[dict[str, Any]]: ...
    @property
    def stop(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def inconsistent_positions(self) -> list[dict[str, Any]]: ...
    @property
    def estimator(self) -> str: ...
    @property
    def plan(self) -> str: ...
    @property
    def g(self) -> float: ...
    def apply(self, raw: _ArrayLike) -> _F64_2D:
        """Correct raw readings (M, 3) -> specific force (M, 3)."""
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Calibration: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def load(path: _Path) -> Calibration: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...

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
    g: float = ...,
    iterations: int | None = None,
    estimator: str = "closed",
    budget: Budget | dict[str, float] | None = None,
    drop_inconsistent: bool = False,
) -> Calibration:
    """Calibrate an accelerometer triad; ``g`` defaults to 9.80665 (standard gravity, m/s²)."""

def simulate(
    plan: Plan | str,
    *,
    seed: int,
    stand_error: float | None = None,
    noise: float | None = None,
    noise_kind: str = "uniform",
    samples: int | None = None,
    block: dict[str, Any] | None = None,
    off_plan: float | None = None,
    g: float | None = None,
    mount_error: float | None = None,
    block_bound: float | None = None,
    bias_bound: float | None = None,
    g_relative_error: float | None = None,
    g_relative_error_bound: float | None = None,
) -> tuple[Observations, dict[str, Any]]:
    """Simulate a calibration run from an explicit seed."""

def bound(
    plan: Plan | str,
    *,
    noise: float | _ArrayLike,
    per_axis: bool = True,
    g_error: float = 0.0,
    directions: _ArrayLike | None = None,
) -> dict[str, Any]:
    """Guaranteed errors of a plan under a noise budget."""

def read_samples(path: _Path) -> tuple[_F64_2D, _I64_1D, _F64_2D | None]:
    """Read an observation file: readings (M, 3), positions (M,), directions (M, 3) or None."""

def write_samples(
    path: _Path,
    readings: _ArrayLike,
    *,
    positions: _ArrayLike | None = None,
    directions: _ArrayLike | None = None,
) -> None:
    """Write an observation CSV file."""
