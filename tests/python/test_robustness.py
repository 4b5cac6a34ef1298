"""No input crashes the interpreter or panics across the boundary: every odd input either
calibrates or raises an ordinary exception (an AccalibError, or TypeError/OverflowError for
an argument of the wrong Python type). A Rust panic would surface as
pyo3_runtime.PanicException, a BaseException, which these tests do not accept."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import accalib

ACCEPTED = (accalib.AccalibError, TypeError, OverflowError)


def outcome(fn) -> str:
    try:
        fn()
    except ACCEPTED as e:
        return type(e).__name__
    return "ok"


@pytest.fixture(scope="module")
def good() -> accalib.Observations:
    return accalib.simulate("optimal18", seed=3, stand_error=0.01, noise=1e-5)[0]


ODD_ARRAYS = [
    np.zeros((18, 3)),
    np.full((18, 3), 1e308),
    np.full((18, 3), -1e308),
    np.full((18, 3), 5e-324),
    np.full((18, 3), np.inf),
    np.full((18, 3), np.nan),
    np.zeros((0, 3)),
    np.zeros((1, 3)),
    np.zeros((10**5, 3)),
    np.zeros((18, 0)),
    np.zeros((0,)),
    np.zeros(()),
    np.zeros((2, 2, 3)),
    np.ones((18, 3), dtype=np.complex128),
    np.ones((18, 3), dtype=bool),
    np.array([["x"] * 3] * 18),
    np.array([[object()] * 3] * 18, dtype=object),
    [[1, 2, 3], [4, 5]],
    [[None, None, None]],
    {"a": 1},
    object(),
    3.0,
]


@pytest.mark.parametrize("index", range(len(ODD_ARRAYS)))
def test_odd_readings(index: int, good) -> None:
    value = ODD_ARRAYS[index]
    for plan in (None, "optimal18", "six"):
        outcome(lambda: accalib.calibrate(value, plan=plan, g=good.g))
        outcome(lambda: accalib.calibrate(value, plan=plan, g=good.g, budget={"noise": 1e-5}))
    outcome(lambda: accalib.calibrate(good.readings, directions=value, g=good.g))
    outcome(lambda: accalib.calibrate(good.readings, positions=value, g=good.g))
    outcome(lambda: accalib.Plan.from_directions(value))
    cal = accalib.calibrate(good.readings, g=good.g)
    outcome(lambda: cal.apply(value))
    outcome(lambda: accalib.bound("optimal18", noise=value))


def test_odd_options(good) -> None:
    r = good.readings
    seen = set()
    for g, iterations, estimator in itertools.product(
        [0.0, -1.0, 1e-300, 1e300, float("inf"), float("nan"), 9.81],
        [None, 0, 1, 1000, 1001, 10**6, -5, 2**70],
        ["closed", "minimax", "least-squares", "", "CLOSED", "x" * 1000],
    ):
        seen.add(
            outcome(lambda: accalib.calibrate(r, g=g, iterations=iterations, estimator=estimator))
        )
    assert "ok" in seen and "InputError" in seen
    for budget in [
        {"noise": -1.0},
        {"noise": 0.0},
        {"noise": 1e300},
        {"stand_error": float("inf")},
        {"prior_bound": 10.0},
        {"g_error": -1e-3},
        {"noise": [1e-5]},
        {1: 2},
        {"noise": None},
    ]:
        outcome(lambda: accalib.calibrate(r, g=good.g, budget=budget))  # noqa: B023
    # Degenerate plans.
    for directions in ([[1, 0, 0]], [[1, 0, 0]] * 18, [[0, 0, 1], [0, 0, -1]] * 9):
        plan = accalib.Plan.from_directions(directions)
        readings = np.asarray(directions, float) * good.g
        for est in ("closed", "minimax", "least-squares"):
            assert outcome(lambda: accalib.calibrate(readings, plan=plan, g=good.g, estimator=est)) != "ok"
        outcome(lambda: accalib.bound(plan, noise=1e-5))


def test_odd_simulations() -> None:
    for kwargs in [
        {"seed": -1},
        {"seed": 2**64},
        {"seed": 1, "samples": 0},
        {"seed": 1, "samples": -1},
        {"seed": 1, "stand_error": -0.1},
        {"seed": 1, "noise": -1.0},
        {"seed": 1, "noise": float("nan")},
        {"seed": 1, "g": 0.0},
        {"seed": 1, "block": {"x": [[0.5] * 3] * 3, "bias": [0, 0, 0]}},
        {"seed": 1, "block": {"x": "eye", "bias": [0, 0, 0]}},
        {"seed": 1, "block_bound": 1.0},
        {"seed": 1, "off_plan": 0.5, "samples": 2},
    ]:
        outcome(lambda: accalib.simulate("optimal18", **kwargs))  # noqa: B023


def test_odd_files(tmp_path) -> None:
    for text in ["", "{}", "[]", "null", '{"format": 1}', "x" * 10000, "\x00\xff"]:
        outcome(lambda: accalib.Calibration.from_json(text))  # noqa: B023
        p = tmp_path / "f.csv"
        p.write_text(text)
        outcome(lambda: accalib.read_samples(p))  # noqa: B023
        outcome(lambda: accalib.Plan.read(p))  # noqa: B023
    outcome(lambda: accalib.Calibration.load(tmp_path))
    outcome(lambda: accalib.read_samples(tmp_path / "missing.csv"))
