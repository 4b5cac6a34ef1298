"""Every rejection path of the Python surface: the specific exception class and its message.

Messages are matched on their stable, informative part (what was wrong and what to do).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import accalib


@pytest.fixture(scope="module")
def data() -> accalib.Observations:
    obs, _ = accalib.simulate("optimal18", seed=21, stand_error=0.01, noise=1e-5)
    return obs


def raises_input(message: str):
    """An InputError (which is also a ValueError) whose message contains `message`."""
    return pytest.raises(accalib.InputError, match=re.escape(message))


def test_input_errors_are_value_errors(data) -> None:
    with pytest.raises(ValueError, match=re.escape("readings must have shape (N, 3)")):
        accalib.calibrate(data.readings[:, :2], g=data.g)
    with pytest.raises(accalib.AccalibError, match=re.escape("got shape (18, 2)")):
        accalib.calibrate(data.readings[:, :2], g=data.g)


def test_wrong_number_of_columns(data) -> None:
    with raises_input(
        "readings must have shape (N, 3), one row per position or sample and one column per "
        "axis; got shape (18, 2)"
    ) as info:
        accalib.calibrate(data.readings[:, :2], g=data.g)
    assert info.value.variant == "Conversion"


def test_one_dimensional_reading(data) -> None:
    with raises_input(
        "readings must have shape (N, 3), one row per position or sample and one column per "
        "axis; got shape (3,) (a single reading must still be 2-D: use shape (1, 3))"
    ):
        accalib.calibrate(data.readings[0], g=data.g)


def test_transposed_readings(data) -> None:
    with raises_input("got shape (3, 18) (is it transposed?"):
        accalib.calibrate(data.readings.T, g=data.g)


def test_three_dimensional_readings(data) -> None:
    with raises_input("got shape (1, 18, 3)"):
        accalib.calibrate(data.readings[None], g=data.g)


def test_empty_readings(data) -> None:
    with raises_input(
        "readings is empty (shape (0, 3)); give one mean reading per plan position, or raw "
        "samples with their positions"
    ):
        accalib.calibrate(np.empty((0, 3)), g=data.g)
    with raises_input("readings must have shape (N, 3)"):
        accalib.calibrate([], g=data.g)
    with raises_input("got shape (0,)"):
        accalib.calibrate([], plan="six", g=data.g)


def test_not_numbers(data) -> None:
    with raises_input("readings is a string; expected an array of numbers of shape (N, 3)"):
        accalib.calibrate("1,2,3", g=data.g)  # type: ignore[arg-type]
    with raises_input("readings cannot be read as an array of numbers of shape (N, 3)"):
        accalib.calibrate([[1.0, 2.0, 3.0], [1.0, 2.0]], g=data.g)
    with raises_input("readings cannot be read as an array of numbers of shape (N, 3)"):
        accalib.calibrate([["a", "b", "c"]], g=data.g)
    with raises_input("readings has complex values; expected real numbers of shape (N, 3)"):
        accalib.calibrate(data.readings + 0j, g=data.g)
    with raises_input("readings is None; expected an array of shape (N, 3)"):
        accalib.calibrate(None, g=data.g)  # type: ignore[arg-type]


def test_nan_reading(data) -> None:
    r = data.readings.copy()
    r[2, 1] = np.nan
    with raises_input(
        "reading of position 3, axis a2 is not a finite number (NaN); remove or repair that value"
    ) as info:
        accalib.calibrate(r, plan="optimal18", g=data.g)
    assert info.value.variant == "NonFinite"
    r[2, 1] = np.inf
    with raises_input("reading of position 3, axis a2 is not a finite number (inf)"):
        accalib.calibrate(r, plan="optimal18", g=data.g)


def test_nan_sample(data) -> None:
    samples = np.repeat(data.readings, 2, axis=0)
    labels = np.repeat(np.arange(1, 19), 2)
    samples[5, 0] = np.nan
    with raises_input("reading of sample 6 (position 3), axis a1 is not a finite number (NaN)"):
        accalib.calibrate(samples, positions=labels, plan="optimal18", g=data.g)


def test_nan_direction_and_g(data) -> None:
    d = data.directions.copy()
    d[4, 2] = np.nan
    with raises_input("direction of position 5, component n3 is not a finite number (NaN)"):
        accalib.calibrate(data.readings, plan="optimal18", directions=d, g=data.g)
    with raises_input("g' (the local gravity in the reading unit) is not a finite number (NaN)"):
        accalib.calibrate(data.readings, plan="optimal18", g=float("nan"))
    with raises_input("invalid option `g`: g' must be positive"):
        accalib.calibrate(data.readings, plan="optimal18", g=-9.81)


def test_readings_count_does_not_match_the_plan(data) -> None:
    with raises_input(
        "number of readings for plan `optimal18`: expected 18, found 17; give one mean reading "
        "per plan position, in plan order"
    ) as info:
        accalib.calibrate(data.readings[:17], plan="optimal18", g=data.g)
    assert info.value.variant == "CountMismatch"


def test_positions_length_mismatch(data) -> None:
    with raises_input(
        "positions has 17 labels but readings has 18 rows; give one position label per reading row"
    ):
        accalib.calibrate(data.readings, positions=np.arange(1, 18), plan="optimal18", g=data.g)


def test_directions_length_mismatch(data) -> None:
    with raises_input(
        "directions has 17 rows but readings has 18; give one measured direction per position, "
        "in the same order as the readings"
    ):
        accalib.calibrate(data.readings, directions=data.directions[:17], g=data.g)
    # With labelled samples, per-position directions are counted against the plan.
    samples = np.repeat(data.readings, 2, axis=0)
    labels = np.repeat(np.arange(1, 19), 2)
    with raises_input("number of measured directions: expected 18, found 17"):
        accalib.calibrate(
            samples, positions=labels, directions=data.directions[:17], plan="optimal18", g=data.g
        )
    with raises_input("directions must have shape (N, 3)"):
        accalib.calibrate(data.readings, directions=data.directions[:, :2], g=data.g)


def test_bad_position_labels(data) -> None:
    labels = np.arange(1, 19)
    with raises_input("positions[0] = 0 is not a position number; positions are whole numbers"):
        accalib.calibrate(data.readings, positions=labels - 1, plan="optimal18", g=data.g)
    with raises_input("positions[2] = 2.5 is not a position number"):
        accalib.calibrate(
            data.readings, positions=[1, 2, 2.5] + list(range(4, 19)), plan="optimal18", g=data.g
        )
    with raises_input("sample 18 is labelled position 19, but plan `optimal18` has positions 1 to 18"):
        accalib.calibrate(data.readings, positions=labels + 1, plan="optimal18", g=data.g)
    with raises_input("there are no samples for position(s) 18"):
        bad = labels.copy()
        bad[-1] = 17
        accalib.calibrate(data.readings, positions=bad, plan="optimal18", g=data.g)
    with raises_input("positions go up to 1000000000 but there are only 18 samples"):
        bad = labels.copy()
        bad[-1] = 10**9
        accalib.calibrate(data.readings, positions=bad, directions=data.directions, g=data.g)
    with raises_input("positions must be one-dimensional, shape (N,); got shape (18, 1)"):
        accalib.calibrate(data.readings, positions=labels[:, None], plan="optimal18", g=data.g)


def test_unknown_plan_name(data) -> None:
    msg = (
        "unknown plan `seventeen`; the built-in plans are optimal18, six, twelve, fourteen, or "
        "give the directions of a user plan"
    )
    with raises_input(msg) as info:
        accalib.calibrate(data.readings, plan="seventeen", g=data.g)
    assert info.value.variant == "InvalidPlan"
    with raises_input(msg):
        accalib.Plan.by_name("seventeen")
    with raises_input("plan must be an accalib.Plan or the name of a built-in plan"):
        accalib.calibrate(data.readings, plan=18, g=data.g)  # type: ignore[arg-type]


def test_plan_cannot_be_inferred() -> None:
    obs, _ = accalib.simulate("fourteen", seed=1)
    with raises_input(
        "the data have 14 positions, which matches no built-in plan by count (optimal18 has 18, "
        "six has 6); name the plan"
    ):
        accalib.calibrate(obs.readings, g=obs.g)


def test_unknown_estimator_name(data) -> None:
    with raises_input(
        "invalid option `estimator`: unknown estimator `newton`; choose regularised-least-squares "
        "(the default), weighted-least-squares, least-squares, minimax or closed"
    ) as info:
        accalib.calibrate(data.readings, g=data.g, estimator="newton")
    assert info.value.variant == "InvalidOption"


def test_unit_mix_up_readings_in_g_with_g_in_mps2(data) -> None:
    in_g = data.readings / data.g
    with pytest.raises(
        accalib.InputError,
        match=r"^the readings have a median norm of 1\.\d{6}, which is 0\.10\d\d times the "
        r"local gravity g' = 9\.80665 given for them; the readings look like they are in g: "
        r"pass g = 1$",
    ) as info:
        accalib.calibrate(in_g)  # g defaults to 9.80665
    assert info.value.variant == "UnitMismatch"
    with raises_input("the readings look like they are in m/s² while g' was given in g: pass g = 9.80665"):
        accalib.calibrate(data.readings, g=1.0)


def test_one_reading_out_of_range(data) -> None:
    r = data.readings.copy()
    r[4] *= 1.5
    with pytest.raises(
        accalib.InputError,
        match=r"^position 5: the reading norm is 1\.5\d{3} g', far outside the method's range",
    ):
        accalib.calibrate(r, g=data.g)


def test_bad_iterations_and_budget(data) -> None:
    with raises_input("iterations must be a positive number of iterations"):
        accalib.calibrate(data.readings, g=data.g, iterations=-1)
    with raises_input("invalid option `max_iterations`: must be between 1 and 1000, got 0"):
        accalib.calibrate(data.readings, g=data.g, iterations=0)
    with raises_input(
        "budget: unknown key(s) `nosie`; the accepted keys are `bias_bound`, `g_error`, "
        "`noise`, `prior_bound`, `stand_error`"
    ):
        accalib.calibrate(data.readings, g=data.g, budget={"nosie": 1e-5})
    with raises_input(
        "budget: expected a number (the same bound on every axis) or a list of three numbers"
    ):
        accalib.calibrate(data.readings, g=data.g, budget={"noise": "small"})
    with raises_input("budget: invalid type: string \"wide\", expected f64"):
        accalib.calibrate(data.readings, g=data.g, budget={"prior_bound": "wide"})
    with raises_input("noise must be one bound for every axis or three (axes 1, 2, 3); got 2 values"):
        accalib.Budget(noise=[1e-5, 2e-5])
    with raises_input("the budget's noise bound of axis 2 must be a number between 0 and 0.1"):
        accalib.calibrate(data.readings, g=data.g, budget={"noise": [1e-5, 0.5, 1e-5]})
    with raises_input("budget[\"noise\"] is not a finite number (NaN); give a finite value"):
        accalib.calibrate(data.readings, g=data.g, budget={"noise": float("nan")})
    with raises_input("budget must be None, a dict with keys prior_bound"):
        accalib.calibrate(data.readings, g=data.g, budget=1e-5)  # type: ignore[arg-type]


def test_bad_plan_directions() -> None:
    with raises_input("direction of position 2 has norm 2.000000, not 1"):
        accalib.Plan.from_directions([[1, 0, 0], [2, 0, 0]])
    with raises_input("no data in the plan's list of directions"):
        accalib.Plan.from_directions(np.empty((0, 3)))
    with raises_input("directions must have shape (N, 3)"):
        accalib.Plan.from_directions([1, 0, 0])


def test_not_identifiable() -> None:
    plan = accalib.Plan.from_directions(np.eye(3), name="three")
    readings = np.eye(3) * 9.81
    with pytest.raises(
        accalib.IdentifiabilityError,
        match=re.escape("not identifiable: [") + ".*" + re.escape(
            "plan `three` cannot determine them (rank of H(n) is 3); biases and scale errors "
            "need each axis both up and down"
        ),
    ) as info:
        accalib.calibrate(readings, plan=plan, g=9.81)
    assert not isinstance(info.value, ValueError)
    assert info.value.variant == "NotIdentifiable"


def test_divergence_outside_the_method_range() -> None:
    # A bias of 0.27 g is outside the method's small-error range (0.25).
    block = {"x": np.zeros((3, 3)), "bias": [0.27, 0.0, 0.0]}
    obs, _ = accalib.simulate("six", seed=1, block=block, g=1.0)
    with pytest.raises(
        accalib.ConvergenceError,
        match=re.escape("the iteration diverged at iteration 1")
        + ".*"
        + re.escape("the method assumes small errors"),
    ) as info:
        accalib.calibrate(obs.readings, plan="six", g=1.0)
    assert info.value.variant == "Diverged"


def test_apply_shape_errors(data) -> None:
    cal = accalib.calibrate(data.readings, g=data.g)
    with raises_input("raw must have shape (N, 3)"):
        cal.apply(np.zeros((5, 2)))
    with raises_input("raw must have shape (3,) (one reading) or (M, 3) (M readings); got shape (2,)"):
        cal.apply(np.zeros(2))
    with raises_input("raw must have shape (3,) (one reading) or (M, 3) (M readings); got shape (4,)"):
        cal.apply([1.0, 2.0, 3.0, 4.0])
    # One reading, as a list or a (3,) array, is corrected to shape (3,).
    one = cal.apply([1.0, 2.0, 3.0])
    assert one.shape == (3,)
    np.testing.assert_array_equal(one, cal.apply(np.array([[1.0, 2.0, 3.0]]))[0])
    np.testing.assert_array_equal(cal.apply(np.array([1, 2, 3])), one)


def test_bad_files(tmp_path) -> None:
    # A missing file is an OSError (issue 10), not bad content.
    with pytest.raises(FileNotFoundError, match=re.escape("cannot read the calibration file")):
        accalib.Calibration.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "accalib.calibration/1"}')
    with raises_input("not a valid accalib calibration file"):
        accalib.Calibration.load(bad)
    with raises_input(
        "<string>:1:0: not a valid accalib calibration file: EOF while parsing a value"
    ):
        accalib.Calibration.from_json("")
    csv = tmp_path / "in.csv"
    csv.write_text("position,a1,a_2,a3\n1,1,2,3\n")
    with raises_input("missing column(s) `a2` (is `a_2` meant to be `a2`?)"):
        accalib.read_samples(csv)
    # A directory that does not exist is a file error (an OSError), not bad input.
    cal = accalib.calibrate(accalib.simulate("six", seed=1)[0].readings, g=9.81)
    with pytest.raises(FileNotFoundError, match=re.escape("cannot create the output file")):
        cal.save(tmp_path / "no-such-dir" / "cal.json")


def test_simulate_and_bound_options() -> None:
    with raises_input("invalid option `stand_error`: must be a number between 0 and 0.5, got 2"):
        accalib.simulate("six", seed=1, stand_error=2.0)
    with raises_input("unknown noise_kind `pink`; choose uniform or gaussian"):
        accalib.simulate("six", seed=1, noise=1e-5, noise_kind="pink")
    with raises_input("block: missing field `bias`"):
        accalib.simulate("six", seed=1, block={"x": np.zeros((3, 3))})
    with raises_input("invalid option `noise`: the noise bound must be a positive number"):
        accalib.bound("optimal18", noise=0.0)
    with raises_input("number of per-position noise bounds: expected 18, found 3"):
        accalib.bound("optimal18", noise=[1e-5, 1e-5, 1e-5], per_axis=False)
    with raises_input("per-axis noise is one bound for every axis or three (axes 1, 2, 3); got 2"):
        accalib.bound("optimal18", noise=[1e-5, 1e-5])
    with raises_input("each per-axis noise bound must be a positive number (in g'), got -1"):
        accalib.bound("optimal18", noise=[1e-5, -1.0, 1e-5])
    with raises_input("unknown plan `nine`"):
        accalib.bound("nine", noise=1e-5)
