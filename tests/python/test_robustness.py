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
    """``"ok"`` or the class name of the ordinary exception raised; an AccalibError must say
    what was wrong (a message of a sentence at least)."""
    try:
        fn()
    except ACCEPTED as e:
        if isinstance(e, accalib.AccalibError):
            assert len(str(e)) >= 20, repr(e)
        return type(e).__name__
    return "ok"


def expect(fn, cls: str, start: str) -> None:
    """``fn()`` succeeds (``cls == "ok"``) or raises exactly ``cls`` with a message starting with
    ``start``."""
    try:
        fn()
    except ACCEPTED as e:
        assert (type(e).__name__, str(e)[: len(start)]) == (cls, start), repr(e)
        return
    assert cls == "ok", f"expected {cls}: {start}"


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


# (calibrate(value, plan="optimal18"), cal.apply(value), Recording.from_arrays(value, rate_hz=100)):
# the class and the start of the message, or ("ok", "").
ODD_OUTCOMES = [
    (
        ('InputError', 'the readings have a median norm of 0.000000, which is 0.0000 times'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'the readings have a median norm of inf, which is inf times the local'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'the readings have a median norm of inf, which is inf times the local'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'the readings have a median norm of 0.000000, which is 0.0000 times'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'reading of position 1, axis a1 is not a finite number (inf); remove'),
        ('ok', ''),
        ('InputError', 'sample 1 of the recording is not a finite number (inf); remove or'),
    ),
    (
        ('InputError', 'reading of position 1, axis a1 is not a finite number (NaN); remove'),
        ('ok', ''),
        ('InputError', 'sample 1 of the recording is not a finite number (NaN); remove or'),
    ),
    (
        ('InputError', 'readings is empty (shape (0, 3)); give one mean reading per plan'),
        ('ok', ''),
        ('InputError', 'no data in the recording; it has no samples; record the whole'),
    ),
    (
        ('InputError', 'number of readings for plan `optimal18`: expected 18, found 1; give'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'number of readings for plan `optimal18`: expected 18, found 100000;'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'readings must have shape (N, 3), one row per position or sample and'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
    ),
    (
        ('InputError', 'readings must have shape (N, 3), one row per position or sample and'),
        ('InputError', 'raw must have shape (3,) (one reading) or (M, 3) (M readings); got'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
    ),
    (
        ('InputError', 'readings must have shape (N, 3), one row per position or sample and'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
    ),
    (
        ('InputError', 'readings must have shape (N, 3), one row per position or sample and'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
    ),
    (
        ('InputError', 'readings has complex values; expected real numbers of shape (N, 3)'),
        ('InputError', 'raw has complex values; expected real numbers of shape (N, 3)'),
        ('InputError', 'raw has complex values; expected real numbers of shape (N, 3)'),
    ),
    (
        ('InputError', 'the readings have a median norm of 1.732051, which is 0.1766 times'),
        ('ok', ''),
        ('ok', ''),
    ),
    (
        ('InputError', 'readings cannot be read as an array of numbers of shape (N, 3): could'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): could not'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): could not'),
    ),
    (
        ('InputError', 'readings cannot be read as an array of numbers of shape (N, 3):'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
    ),
    (
        ('InputError', 'readings cannot be read as an array of numbers of shape (N, 3):'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): setting an'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): setting an'),
    ),
    (
        ('InputError', 'number of readings for plan `optimal18`: expected 18, found 1; give'),
        ('ok', ''),
        ('InputError', 'sample 1 of the recording is not a finite number (NaN); remove or'),
    ),
    (
        ('InputError', 'readings cannot be read as an array of numbers of shape (N, 3):'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
    ),
    (
        ('InputError', 'readings cannot be read as an array of numbers of shape (N, 3):'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
        ('InputError', 'raw cannot be read as an array of numbers of shape (N, 3): float()'),
    ),
    (
        ('InputError', 'readings must have shape (N, 3), one row per position or sample and'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
        ('InputError', 'raw must have shape (N, 3), one row per position or sample and one'),
    ),
]


@pytest.mark.parametrize("index", range(len(ODD_ARRAYS)))
def test_odd_readings(index: int, good) -> None:
    value = ODD_ARRAYS[index]
    cal = accalib.calibrate(good.readings, g=good.g)
    on_calibrate, on_apply, on_recording = ODD_OUTCOMES[index]
    expect(lambda: accalib.calibrate(value, plan="optimal18", g=good.g), *on_calibrate)
    expect(lambda: cal.apply(value), *on_apply)
    expect(lambda: accalib.Recording.from_arrays(value, rate_hz=100.0), *on_recording)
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
    for budget, cls, start in [
        ({"noise": -1.0}, "InputError", "invalid option `noise`: the budget's noise bound of axis 1"),
        ({"noise": 0.0}, "InputError", "invalid option `noise`: the noise bound of axis 1 must be po"),
        ({"noise": 1e300}, "InputError", "invalid option `noise`: the budget's noise bound of axis 1"),
        ({"stand_error": float("inf")}, "InputError", 'budget["stand_error"] is not a finite number (inf)'),
        ({"prior_bound": 10.0}, "InputError", "invalid option `prior_bound`: the budget's prior_bound must"),
        ({"g_error": -1e-3}, "InputError", "invalid option `g_error`: the budget's g_error must be a num"),
        ({"noise": [1e-5]}, "InputError", "budget: expected a number (the same bound on every axis) or"),
        ({1: 2}, "InputError", "budget: keys must be strings, got 1"),
        ({"noise": None}, "ok", ""),
    ]:
        expect(lambda: accalib.calibrate(r, g=good.g, budget=budget), cls, start)  # noqa: B023
    # Degenerate plans: the parameters they cannot determine are named, by every estimator;
    # their plan bounds are computed (None where not identified).
    for directions, lost in (
        ([[1, 0, 0]], '["bias_1", "bias_2", "bias_3", "scale_erro'),
        ([[1, 0, 0]] * 18, '["bias_1", "bias_2", "bias_3", "scale_erro'),
        ([[0, 0, 1], [0, 0, -1]] * 9, '["bias_1", "bias_2", "scale_error_1", "sca'),
    ):
        plan = accalib.Plan.from_directions(directions)
        readings = np.asarray(directions, float) * good.g
        for est in ("closed", "minimax", "least-squares"):
            expect(
                lambda: accalib.calibrate(readings, plan=plan, g=good.g, estimator=est),  # noqa: B023
                "IdentifiabilityError",
                "not identifiable: " + lost,
            )
        expect(lambda: accalib.bound(plan, noise=1e-5), "ok", "")  # noqa: B023


# The class and the start of the message of each odd simulation below, or ("ok", "").
SIM_OUTCOMES = [
    ('OverflowError', "can't convert negative int to unsigned"),
    ('OverflowError', 'int too big to convert'),
    ('InputError', 'invalid option `samples`: must be between 1 and 2 000 000'),
    ('OverflowError', "can't convert negative int to unsigned"),
    ('InputError', 'invalid option `stand_error`: must be a number between 0'),
    ('InputError', 'invalid option `noise`: must be a number between 0 and 0.1,'),
    ('InputError', 'invalid option `noise`: must be a number between 0 and 0.1,'),
    ('InputError', 'invalid option `g`: must be positive, got 0'),
    ('InputError', 'the readings have a median norm of 16.268045, which is'),
    ('InputError', 'block: invalid type: string "eye", expected an array of'),
    ('InputError', 'invalid option `block_bound`: must be a number between 0'),
    ('ok', ''),
]
SESSION_OUTCOMES = [
    ('ok', ''),
    ('InputError', 'invalid option `rate_hz`: the session would hold about'),
    ('InputError', 'invalid option `rate_hz`: must be positive, got NaN'),
    ('InputError', 'invalid option `rate_hz`: the session would hold about'),
    ('InputError', 'invalid option `dwell_s`: must be positive, got -1'),
    ('ok', ''),
    ('InputError', 'invalid option `dwell_jitter_s`: must be a number >= 0, got'),
    ('InputError', 'invalid option `initial_rest_s`: must be a number >= 0, got'),
    ('InputError', 'invalid option `settle_s`: must be a positive number of'),
    ('ok', ''),
    ('InputError', 'invalid option `settle_amplitude`: must be a number between'),
    ('InputError', 'invalid option `motion_amplitude`: must be a number >= 0,'),
    ('InputError', 'no data in the poses; give at least one direction, or none'),
    ('InputError', 'invalid option `poses`: poses[0] = [0.0, 0.0, 0.0] is not a'),
    ('InputError', 'invalid option `poses`: poses[0] = [NaN, 0.0, 0.0] is not a'),
    ('InputError', 'invalid option `poses`: poses[0] = [1e308, 1e308, 1e308] is'),
    ('ok', ''),
    ('InputError', 'poses must have shape (N, 3), one row per position or'),
    ('InputError', 'adc["counts_per_g"] is not a finite number (NaN); give a'),
    ('InputError', 'sample 1 of the recording is not a finite number (inf);'),
    ('InputError', 'adc: invalid length 2, expected an array of length 3'),
    ('InputError', 'adc: invalid type: string "counts", expected struct Adc'),
    ('InputError', 'invalid option `noise`: must be a number between 0 and 0.1,'),
    ('InputError', 'unknown noise_kind `pink`; choose uniform or gaussian'),
    ('OverflowError', "can't convert negative int to unsigned"),
    ('InputError', 'invalid option `g`: must be positive, got 0'),
]


def test_odd_simulations() -> None:
    for kwargs, (cls, start) in zip([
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
    ], SIM_OUTCOMES, strict=True):
        expect(lambda: accalib.simulate("optimal18", **kwargs), cls, start)  # noqa: B023


FILE_OUTCOMES = [  # Calibration.from_json, read_samples, Plan.read of each text
    (('InputError', '<string>:1:0: not a valid accalib calibration file: EOF'), ('InputError', 'TMP/f.csv: the file is empty; expected a'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:2: not a valid accalib calibration file: missing'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:2: not a valid accalib calibration file: invalid'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:4: not a valid accalib calibration file: invalid'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:12: not a valid accalib calibration file:'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:1: not a valid accalib calibration file:'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
    (('InputError', '<string>:1:1: not a valid accalib calibration file:'), ('InputError', 'TMP/f.csv:1: missing column(s) `position`,'), ('InputError', 'TMP/f.csv:1: missing column `n1`; a plan file')),
]


def test_odd_files(tmp_path) -> None:
    texts = ["", "{}", "[]", "null", '{"format": 1}', "x" * 10000, "\x00\xff"]
    for text, outcomes in zip(texts, FILE_OUTCOMES, strict=True):
        (c1, m1), (c2, m2), (c3, m3) = (
            (c, m.replace("TMP", str(tmp_path))) for c, m in outcomes
        )
        expect(lambda: accalib.Calibration.from_json(text), c1, m1)  # noqa: B023
        p = tmp_path / "f.csv"
        p.write_text(text)
        expect(lambda: accalib.read_samples(p), c2, m2)  # noqa: B023
        expect(lambda: accalib.Plan.read(p), c3, m3)  # noqa: B023
    expect(lambda: accalib.Calibration.load(tmp_path), "FileIsDirectoryError",
           f"{tmp_path}: cannot read the calibration file: Is a directory")
    expect(lambda: accalib.read_samples(tmp_path / "missing.csv"), "FileMissingError",
           f"{tmp_path / 'missing.csv'}: cannot open the input file: No such file")


@pytest.fixture(scope="module")
def recording() -> tuple[np.ndarray, np.ndarray]:
    rec, _ = accalib.simulate_session("six", seed=5, noise=2e-4, noise_kind="gaussian")
    return rec.times, rec.accel


def test_odd_recordings(recording) -> None:
    times, raw = recording
    for value in ODD_ARRAYS:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(value, rate_hz=100.0)))  # noqa: B023
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(value, times=np.arange(len(value)) * 0.01 if hasattr(value, "__len__") else value)))  # noqa: B023
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=value)))  # noqa: B023
        for plan in ("six", "auto", "optimal18"):
            outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(value, rate_hz=100.0), plan=plan))  # noqa: B023
            outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(value, rate_hz=100.0, raw_units="auto"), plan=plan))  # noqa: B023
    for t in [times[::-1], np.zeros_like(times), times * 1e300, times * 1e-300, times + 1e300,
              times.astype(np.float32), np.full_like(times, np.inf), -times]:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=t)))  # noqa: B023
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=t), plan="six"))  # noqa: B023
    # Readings that are huge, tiny, constant or saturated, with and without raw units.
    for scale in (1e300, 1e-300, 5e-324, 0.0, -1.0):
        for units in (None, "auto", ([0.0, 0.0, 0.0], 1.0)):
            outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw * scale, times=times, raw_units=units), plan="six"))  # noqa: B023
            outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw * scale, times=times, raw_units=units), plan="auto"))  # noqa: B023
    outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(np.clip(raw, -5, 5), times=times), plan="six"))


def test_odd_recording_options(recording) -> None:
    times, raw = recording
    rec = accalib.Recording.from_arrays(raw, times=times)
    seen = set()
    values = [0.0, -1.0, 5e-324, 1e-300, 1e300, float("inf"), float("nan"), 0.5, 30.0]
    for name in ("window_s", "threshold", "min_dwell_s", "trim_s", "initial_rest_s",
                 "floor_quantile", "drift_factor"):
        for v in values:
            try:
                options = accalib.SegmentOptions(**{name: v})
            except accalib.InputError as e:
                # Checked where the options are made, naming the option.
                assert str(e).startswith(f"invalid option `{name}`: must be "), str(e)
                assert not (np.isfinite(v) and v > 0 and (name != "floor_quantile" or v <= 1)), (name, v)
                seen.add("invalid")
                continue
            assert getattr(options, name) == v
            seen.add(outcome(lambda: accalib.segment(rec, options=options)))  # noqa: B023
            outcome(lambda: accalib.calibrate_recording(rec, plan="six", options=options))  # noqa: B023
    assert seen == {"ok", "invalid"}
    for rate in values + [10**400, 2**70]:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, rate_hz=rate)))  # noqa: B023
    for units in ["", "AUTO", "counts", (1, 2), ([np.nan] * 3, 1.0), ([0, 0, 0], np.nan),
                  ([0, 0, 0], 0.0), ([1e308] * 3, 1e-308), 3, [[0, 0, 0], 1.0, 2], {"a": 1},
                  ([0, 0, 0], [1.0]), (np.zeros((2, 3)), 1.0), ("abc", 1.0)]:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=times, raw_units=units), plan="six"))  # noqa: B023
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times, raw_units=units), plan="six"))  # noqa: B023
    for plan in ["auto", " Auto ", "", "x" * 1000, 3, None, accalib.Plan.from_directions([[1, 0, 0]]),
                 accalib.Plan.optimal18(), accalib.Plan.fourteen()]:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan=plan))  # noqa: B023
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan=plan, estimator="minimax"))  # noqa: B023
    for g in [0.0, -1.0, float("nan"), float("inf"), 1e-300, 1e300]:
        outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="six", g=g))  # noqa: B023
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="auto", g=g))  # noqa: B023
    for budget in [{"noise": 0.0}, {"stand_error": 1e300}, {"noise": -1}]:
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="auto", budget=budget))  # noqa: B023


def test_odd_recording_files(tmp_path, recording) -> None:
    times, raw = recording
    p = tmp_path / "r.csv"
    contents = [
        b"",
        b"\n\n\n",
        b"t,ax,ay,az\n",
        b"\xff\xfe\x00\x01",
        b"t,ax,ay,az\n0,1,2\n",
        b"t,ax,ay,az\n0,a,b,c\n",
        b"t,ax,ay,az\n0,1e999,0,0\n",
        b"t,ax,ay,az\nnan,0,0,9.8\n",
        b"x" * 10000,
        b"ax,ay,az\n" + b"0,0,9.8\n" * 10,
        b"t,ax,ay,az,ax\n0,0,0,0,0\n",
        b'"unterminated\n1,2',
        b"t,ax,ay,az\n" + b"0,0,0,9.8\n" * 3,
        b"\xef\xbb\xbft,ax,ay,az\n0,0,0,9.8\n0.01,0,0,9.8\n",
        raw.astype("<f4").tobytes()[:1000],
    ]
    for content in contents:
        p.write_bytes(content)
        outcome(lambda: accalib.segment(accalib.Recording.read(p)))  # noqa: B023
        outcome(lambda: accalib.segment(accalib.Recording.read(p, rate_hz=100.0)))  # noqa: B023
        outcome(lambda: accalib.calibrate_recording(accalib.Recording.read(p), plan="six"))  # noqa: B023
        for dtype in ("f32", "f64"):
            for channels, first in [(3, 0), (0, 0), (2, 0), (4, 2), (3, 1), (10**6, 0),
                                    (2**62, 0), (2**64 - 1, 2**64 - 1), (3, 2**64 - 1)]:
                outcome(lambda: accalib.segment(accalib.Recording.read(p, binary=dtype, channels=channels, first_accel=first, rate_hz=100.0)))  # noqa: B023
    for path in [tmp_path, tmp_path / "missing.csv", "a\0b", ""]:
        outcome(lambda: accalib.segment(accalib.Recording.read(path)))  # noqa: B023
        outcome(lambda: accalib.segment(accalib.Recording.read(path, binary="f32", rate_hz=1.0)))  # noqa: B023
    for columns in [("t", "t", "t"), ("ax",) * 3, [], None, [1, 2, 3], "abc"]:
        p.write_bytes(b"t,ax,ay,az\n0,0,0,9.8\n")
        outcome(lambda: accalib.segment(accalib.Recording.read(p, accel_columns=columns)))  # noqa: B023
        outcome(lambda: accalib.segment(accalib.Recording.read(p, time_column="ax", accel_columns=columns)))  # noqa: B023


def test_odd_sessions() -> None:
    for kwargs, (cls, start) in zip([
        {"rate_hz": 1e-300},
        {"rate_hz": 1e300},
        {"rate_hz": float("nan")},
        {"dwell_s": 1e300},
        {"dwell_s": -1.0},
        {"move_s": 5e-324},
        {"dwell_jitter_s": float("nan")},
        {"initial_rest_s": -5.0},
        {"settle_s": 0.0},
        {"settle_s": 5e-324},
        {"settle_amplitude": 1e300},
        {"motion_amplitude": float("inf")},
        {"poses": np.zeros((0, 3))},
        {"poses": [[0, 0, 0]]},
        {"poses": [[np.nan, 0, 0]]},
        {"poses": [[1e308, 1e308, 1e308]]},
        {"poses": np.ones((10**4, 3))},
        {"poses": [1, 2, 3]},
        {"adc": {"offset": [0, 0, 0], "counts_per_g": float("nan"), "quantize": True}},
        {"adc": {"offset": [1e308] * 3, "counts_per_g": 1e308, "quantize": True}},
        {"adc": {"offset": [0, 0], "counts_per_g": 1.0, "quantize": False}},
        {"adc": "counts"},
        {"noise": 0.5},
        {"noise_kind": "pink"},
        {"seed": -1},
        {"g": 0.0},
    ], SESSION_OUTCOMES, strict=True):
        kwargs = {"seed": 1, **kwargs}
        expect(lambda: accalib.simulate_session("six", **kwargs), cls, start)  # noqa: B023
        if cls == "ok":
            rec, _ = accalib.simulate_session("six", **kwargs)
            times, raw = rec.times, rec.accel
            outcome(lambda: accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="six"))  # noqa: B023
            outcome(lambda: accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times, raw_units="auto"), plan="auto"))  # noqa: B023
