"""Shared helpers of the Python tests: repository paths and simulated data sets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import accalib

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"

# One degree, the "rough stand" of the comparisons.
ONE_DEGREE_RAD = 0.01745


@pytest.fixture(scope="session")
def exact18() -> tuple[accalib.Observations, dict]:
    """The optimal 18-position plan on an exact stand, no noise."""
    return accalib.simulate(accalib.Plan.optimal18(), seed=11)


@pytest.fixture(scope="session")
def rough18() -> tuple[accalib.Observations, dict]:
    """The optimal 18-position plan on a 1° stand with a little noise."""
    return accalib.simulate(
        accalib.Plan.optimal18(), seed=12, stand_error=ONE_DEGREE_RAD, noise=1e-5
    )


def max_abs(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
