"""The public API: plans, calibrate, apply, simulate, bound, budgets and the result object."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import accalib
from conftest import ONE_DEGREE_RAD, max_abs


def test_builtin_plans_have_their_sizes_and_identify_what_they_should() -> None:
    sizes = {"optimal18": 18, "six": 6, "twelve": 12, "fourteen": 14}
    for name, n in sizes.items():
        plan = accalib.Plan.by_name(name)
        assert plan.name == name
        assert plan.kind == name
        assert len(plan) == n
        d = plan.directions
        assert d.shape == (n, 3) and d.dtype == np.float64
        np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-15)
    assert accalib.Plan.optimal18() == accalib.Plan.by_name("18")
    assert accalib.Plan.six() != accalib.Plan.optimal18()
    assert accalib.Plan.optimal18().rank == 9
    assert len(accalib.Plan.optimal18().identifiable) == 9
    assert accalib.Plan.six().identifiable == [
        "bias_1",
        "bias_2",
        "bias_3",
        "scale_error_1",
        "scale_error_2",
        "scale_error_3",
    ]
    assert accalib.Plan.NAMES == ["optimal18", "six", "twelve", "fourteen"]


def test_plan_instructions_and_repr() -> None:
    plan = accalib.Plan.optimal18()
    text = plan.instructions()
    assert len(text) == 18
    assert text[0].startswith("position 1: p1 up")
    assert "p1 down" in text[1]
    assert repr(plan) == 'Plan(name="optimal18", positions=18, identifiable=all 9 parameters)'
    assert "scale_error_3" in repr(accalib.Plan.six())


def test_user_plan_from_directions_renormalises_and_keeps_the_name() -> None:
    d = accalib.Plan.optimal18().directions * (1 + 1e-4)
    plan = accalib.Plan.from_directions(d, name="mine")
    assert plan.name == "mine" and plan.kind == "user"
    np.testing.assert_allclose(plan.directions, accalib.Plan.optimal18().directions, atol=1e-15)
    # A list works as well as an array.
    assert len(accalib.Plan.from_directions(d.tolist())) == 18


def test_exact_stand_recovers_the_truth(exact18) -> None:
    obs, truth = exact18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert cal.converged and cal.stop == "converged"
    assert cal.estimator == "regularised-least-squares" and cal.plan == "optimal18" and cal.g == obs.g
    assert max_abs(cal.bias, truth.bias) < 1e-9
    assert max_abs(cal.scale_error, truth.scale_error_relative_to_assumed_g) < 1e-10
    assert max_abs(cal.skew_rad, truth.skew_rad) < 1e-10
    assert max_abs(cal.matrix, truth.matrix) < 1e-10
    for name in ("bias", "scale_error", "skew_rad"):
        a = getattr(cal, name)
        assert a.shape == (3,) and a.dtype == np.float64
    assert cal.matrix.shape == (3, 3)
    assert cal.identified == accalib.Plan.optimal18().identifiable


def test_rough_stand_is_still_accurate(rough18) -> None:
    obs, truth = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    # 1° of unknown stand error is a second-order effect for the norm measurement.
    assert max_abs(cal.skew_rad, truth.skew_rad) < 1e-3 * ONE_DEGREE_RAD
    assert max_abs(cal.scale_error, truth.scale_error_relative_to_assumed_g) < 1e-4


def test_inputs_of_every_kind_give_identical_results(exact18) -> None:
    obs, _ = exact18
    ref = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    r = obs.readings
    fortran = np.asfortranarray(r)
    strided = np.zeros((18, 6))
    strided[:, ::2] = r
    variants = {
        "list": r.tolist(),
        "tuple": tuple(map(tuple, r.tolist())),
        "fortran": fortran,
        "strided": strided[:, ::2],
        "reversed twice": r[::-1][::-1],
    }
    for label, v in variants.items():
        cal = accalib.calibrate(v, plan=obs.plan, g=obs.g)
        assert cal == ref, label
    # float32 and int inputs are accepted and converted (so results differ by rounding).
    cal32 = accalib.calibrate(r.astype(np.float32), plan="optimal18", g=obs.g)
    assert max_abs(cal32.bias, ref.bias) < 1e-5
    in_mg = np.round(r / obs.g * 1000).astype(np.int64)
    cal_int = accalib.calibrate(in_mg, plan="optimal18", g=1000)
    assert max_abs(cal_int.scale_error, ref.scale_error) < 2e-3


def test_plan_is_inferred_from_the_number_of_positions(exact18) -> None:
    obs, _ = exact18
    ref = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert accalib.calibrate(obs.readings, g=obs.g) == ref
    six, _ = accalib.simulate("six", seed=3)
    cal = accalib.calibrate(six.readings, g=six.g)
    assert cal.plan == "six"
    # The six-position plan does not identify the skew angles: NaN, and not in `identified`.
    assert np.isnan(cal.skew_rad).all()
    assert np.isfinite(cal.bias).all() and np.isfinite(cal.scale_error).all()
    assert "skew_12" not in cal.identified


def test_raw_samples_with_positions_equal_their_means() -> None:
    obs, _ = accalib.simulate("optimal18", seed=5, noise=1e-4, samples=20)
    assert obs.samples.shape == (360, 3)
    assert obs.sample_positions.shape == (360,) and obs.sample_positions.dtype == np.int64
    assert (obs.counts == 20).all()
    from_samples = accalib.calibrate(
        obs.samples, positions=obs.sample_positions, plan=obs.plan, g=obs.g
    )
    from_means = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert max_abs(from_samples.matrix, from_means.matrix) < 1e-14
    assert max_abs(from_samples.bias, from_means.bias) < 1e-13
    # Shuffled samples are grouped by their labels.
    order = np.random.default_rng(0).permutation(360)
    shuffled = accalib.calibrate(
        obs.samples[order], positions=obs.sample_positions[order], plan=obs.plan, g=obs.g
    )
    assert max_abs(shuffled.bias, from_samples.bias) < 1e-12
    # Float labels holding whole numbers are accepted.
    floats = accalib.calibrate(
        obs.samples, positions=obs.sample_positions.astype(float), plan=obs.plan, g=obs.g
    )
    assert floats == from_samples


def test_measured_directions_are_used() -> None:
    obs, truth = accalib.simulate("optimal18", seed=8, off_plan=0.05)
    assert obs.measured_directions
    assert obs.sample_directions is not None
    with_dirs = accalib.calibrate(obs.readings, plan=obs.plan, directions=obs.directions, g=obs.g)
    nominal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    err_with = max_abs(with_dirs.skew_rad, truth.skew_rad)
    err_nominal = max_abs(nominal.skew_rad, truth.skew_rad)
    # The norm measurement makes the result nearly insensitive to the directions (the point
    # of the method), yet the measured ones still remove what is left.
    assert err_with < 1e-11 and err_with < err_nominal / 10
    # Per-sample directions with labels give the same.
    per_sample = accalib.calibrate(
        obs.samples,
        positions=obs.sample_positions,
        directions=obs.sample_directions,
        plan=obs.plan,
        g=obs.g,
    )
    assert max_abs(per_sample.skew_rad, with_dirs.skew_rad) < 1e-13
    # Without a plan, measured directions make a user plan.
    user = accalib.calibrate(obs.readings[:15], directions=obs.directions[:15], g=obs.g)
    assert user.plan == "user"


def test_iterations_and_estimators(rough18) -> None:
    obs, truth = rough18
    two = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, iterations=2)
    assert two.iterations == 2 and two.stop == "fixed-count" and two.converged
    assert len(two.trace) == 2
    first = two.trace[0]
    assert isinstance(first, accalib.IterationRecord)
    assert first.iteration == 1 and first.update > 0 and first.z_rms > 0
    assert two.trace[1].matrix.shape == (3, 3) and two.trace[1].bias.shape == (3,)
    np.testing.assert_array_equal(two.trace[-1].bias, two.bias)
    assert set(first.to_dict()) >= {"iteration", "update", "z_rms", "parameters", "model"}
    assert two.trace[0] == two.trace[0] and two.trace[0] != two.trace[1]
    assert repr(first).startswith("IterationRecord(iteration=1, update=")
    free = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert 3 <= free.iterations <= 10
    for name in ("regularised-least-squares", "weighted-least-squares", "closed", "least-squares", "minimax"):
        cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, estimator=name)
        assert cal.estimator == name
        assert max_abs(cal.skew_rad, truth.skew_rad) < 1e-4
    # Spelling variants are the core's.
    assert accalib.calibrate(obs.readings, g=obs.g, estimator="least_squares").estimator == (
        "least-squares"
    )
    # The default is the same on every plan (docs/method.md 4.15), with or without a closed form.
    fourteen, _ = accalib.simulate("fourteen", seed=4)
    assert accalib.calibrate(fourteen.readings, plan="fourteen", g=fourteen.g).estimator == (
        "regularised-least-squares"
    )


def test_apply_is_the_documented_correction(rough18) -> None:
    obs, _ = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    rng = np.random.default_rng(1)
    raw = rng.normal(size=(1000, 3)) * 9.81
    out = cal.apply(raw)
    expected = np.linalg.solve(cal.matrix, (raw - cal.bias).T).T
    assert out.shape == (1000, 3) and out.dtype == np.float64
    assert max_abs(out, expected) < 1e-12
    # Corrected position readings have norm g' (up to the stand's second-order error).
    norms = np.linalg.norm(cal.apply(obs.readings), axis=1)
    assert max_abs(norms, obs.g) < 1e-3
    # Any M, lists, float32, non-contiguous views.
    assert cal.apply(np.empty((0, 3))).shape == (0, 3)
    assert max_abs(cal.apply(raw[:1].tolist()), expected[:1]) < 1e-12
    assert max_abs(cal.apply(raw[::7]), expected[::7]) < 1e-12
    assert max_abs(cal.apply(raw.astype(np.float32)), expected) < 1e-4
    # The input is not modified.
    copy = raw.copy()
    cal.apply(raw)
    assert (raw == copy).all()


def test_residuals_are_columns(rough18) -> None:
    obs, _ = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    res = cal.residuals
    assert list(res["position"]) == list(range(1, 19))
    assert res["position"].dtype == np.int64
    for key in ("norm_error_before", "norm_error_after", "fit_residual", "bound"):
        assert res[key].shape == (18,) and res[key].dtype == np.float64, key
    assert np.isnan(res["bound"]).all()  # no budget given
    assert np.abs(res["norm_error_after"]).max() < np.abs(res["norm_error_before"]).max()
    assert cal.inconsistent_positions == []
    assert cal.guaranteed is None


def test_budget_as_dict_or_object(rough18) -> None:
    obs, _ = rough18
    # No entry given: everything from the data or stated as assumed, never a silent default.
    default = accalib.Budget()
    assert default.to_dict() == {
        "prior_bound": None,
        "bias_bound": None,
        "stand_error": None,
        "noise": None,
        "g_error": None,
    }
    paper = accalib.Budget.paper().to_dict()
    assert list(paper.pop("noise")) == [1e-5, 1e-5, 1e-5]  # per axis, a float64 array
    assert paper == {"prior_bound": 2e-2, "bias_bound": 2e-2, "stand_error": 2e-2, "g_error": 1e-4}
    custom = accalib.Budget(noise=2e-5, stand_error=ONE_DEGREE_RAD)
    assert custom.noise == (2e-5, 2e-5, 2e-5) and custom.stand_error == ONE_DEGREE_RAD
    assert custom.prior_bound is None
    assert "noise=2e-5" in repr(custom)
    a = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget=custom)
    b = accalib.calibrate(
        obs.readings, plan=obs.plan, g=obs.g, budget={"noise": 2e-5, "stand_error": ONE_DEGREE_RAD}
    )
    assert a == b
    assert accalib.Budget(noise=2e-5) != default
    # Per-axis noise bounds: a list of three, in the object and in the dict.
    axes = accalib.Budget(noise=[1e-5, 3e-5, 1e-4])
    assert axes.noise == (1e-5, 3e-5, 1e-4)
    c = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget={"noise": [1e-5, 3e-5, 1e-4]})
    assert c == accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget=axes)
    assert list(c.budget.noise) == [1e-5, 3e-5, 1e-4]
    assert c.budget.noise_source == "given"
    assert list(c.budget.to_dict()["noise"]["value"]) == [1e-5, 3e-5, 1e-4]


def test_budget_sources_and_the_verdict(rough18) -> None:
    obs, truth = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget={})
    b = cal.budget
    assert isinstance(b, accalib.BudgetUsed)
    assert b.noise_source == "from-data"
    assert b.stand_error.source == "assumed" and b.stand_error.value == 0.02
    assert b.g_error.source == "assumed"
    assert b.bias_bound.source == "from-data" and b.bias_bound.to_dict()["method"] == "estimate"
    assert repr(b).startswith("BudgetUsed(noise from the data")
    assert b.describe() in cal.verdict
    assert cal.verdict.startswith("guaranteed under: noise from the data")
    assert cal.no_guarantee is None and cal.guaranteed is not None
    # A given prior the estimate contradicts: no guarantee, and the reason.
    refused = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget={"bias_bound": 1e-4})
    assert refused.guaranteed is None
    ng = refused.no_guarantee
    assert isinstance(ng, accalib.NoGuarantee)
    assert ng.reason == "estimate-beyond-prior"
    assert ng.details["entry"] == "bias_bound" and "reason" not in ng.details
    assert ng.to_dict()["reason"] == "estimate-beyond-prior" and ng.message in refused.verdict
    assert repr(ng).startswith("NoGuarantee(estimate-beyond-prior: ")
    assert refused.verdict.startswith("no guarantee: the bias_")
    assert json.loads(refused.to_json())["guaranteed"] is None
    assert json.loads(refused.to_json())["no_guarantee"]["reason"] == "estimate-beyond-prior"
    # Without a budget: no verdict beyond saying so.
    assert accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g).budget is None


def test_guaranteed_intervals_contain_the_truth(rough18) -> None:
    obs, truth = rough18
    cal = accalib.calibrate(
        obs.readings,
        plan=obs.plan,
        g=obs.g,
        budget={"noise": 2e-5, "stand_error": ONE_DEGREE_RAD},
    )
    g = cal.guaranteed
    assert g is not None
    assert isinstance(g, accalib.Guaranteed)
    for key in ("bias", "scale_error", "skew_rad"):
        v = getattr(g, key)
        assert v.shape == (3,) and v.dtype == np.float64
        assert (v > 0).all()
        np.testing.assert_array_equal(g.to_dict()[key], v)
    assert list(cal.budget.noise) == [2e-5, 2e-5, 2e-5]
    assert cal.budget.stand_error.to_dict() == {"value": ONE_DEGREE_RAD, "source": "given"}
    assert g.kind == "a-posteriori" and "Guaranteed" in g.statement
    assert 0 <= g.contraction < 1
    assert g.per_iteration.shape == (cal.iterations, 9)
    assert g.by_name()["skew_12"] == g.skew_rad[0] and g.by_name()["bias_3"] == g.bias[2]
    assert g == cal.guaranteed and repr(g).startswith("Guaranteed(a-posteriori, bias=±[")
    assert (np.abs(cal.skew_rad - truth.skew_rad) <= g.skew_rad).all()
    assert (np.abs(cal.bias - truth.bias) <= g.bias).all()
    assert (np.abs(cal.scale_error - truth.scale_error) <= g.scale_error).all()
    # Residual bounds come with the budget, and clean data are consistent.
    assert np.isfinite(cal.residuals["bound"]).all()
    assert (np.abs(cal.residuals["fit_residual"]) <= cal.residuals["bound"]).all()
    assert cal.inconsistent_positions == []
    # Six positions: no skew intervals (NaN), like the skew angles themselves.
    six, _ = accalib.simulate("six", seed=3, noise=1e-5)
    g6 = accalib.calibrate(six.readings, g=six.g, budget={"noise": 2e-5}).guaranteed
    assert g6 is not None and np.isnan(g6.skew_rad).all() and np.isfinite(g6.bias).all()


def test_consistency_check_names_a_glitch_and_can_drop_it() -> None:
    obs, truth = accalib.simulate("optimal18", seed=9, stand_error=0.01, noise=1e-5)
    readings = obs.readings.copy()
    readings[10] *= 1 + 2e-3  # position 11: a glitch far beyond the noise budget
    budget = {"noise": 2e-5}
    kept = accalib.calibrate(readings, plan=obs.plan, g=obs.g, budget=budget)
    assert [p.position for p in kept.inconsistent_positions] == [11]
    entry = kept.inconsistent_positions[0]
    assert isinstance(entry, accalib.InconsistentPosition)
    assert entry.dropped is False and abs(entry.residual) > entry.bound
    assert entry.to_dict() == {"position": 11, "residual": entry.residual, "bound": entry.bound, "dropped": False}
    assert repr(entry).startswith("InconsistentPosition(position=11, residual=")
    dropped = accalib.calibrate(readings, plan=obs.plan, g=obs.g, budget=budget, drop_inconsistent=True)
    assert [p.dropped for p in dropped.inconsistent_positions] == [True]
    assert 11 not in dropped.residuals["position"].tolist()
    # Without the glitch the result is as accurate as on clean data.
    err_kept = max_abs(kept.skew_rad, truth.skew_rad)
    err_dropped = max_abs(dropped.skew_rad, truth.skew_rad)
    assert err_dropped < err_kept / 10


def test_simulate_is_reproducible_and_validates() -> None:
    a, ta = accalib.simulate("optimal18", seed=42, stand_error=0.01, noise=1e-5)
    b, tb = accalib.simulate(accalib.Plan.optimal18(), seed=42, stand_error=0.01, noise=1e-5)
    c, _ = accalib.simulate("optimal18", seed=43, stand_error=0.01, noise=1e-5)
    assert (a.readings == b.readings).all() and not (a.readings == c.readings).all()
    assert ta.skew_rad.tolist() == tb.skew_rad.tolist()
    assert a.readings.shape == (18, 3) and a.directions.shape == (18, 3)
    assert a.positions.tolist() == list(range(1, 19))
    assert a.g == 9.81 and len(a) == 18 and not a.measured_directions
    assert a.sample_directions is None
    assert isinstance(ta, accalib.Truth) and ta == tb and ta.dwells is None
    assert repr(ta).startswith("Truth(bias=[")
    assert set(ta.to_dict()) >= {
        "bias",
        "scale_error",
        "scale_error_relative_to_assumed_g",
        "skew_rad",
        "matrix",
        "g_true",
        "g_assumed",
        "block",
    }
    assert ta.matrix.shape == (3, 3) and ta.block["x"].shape == (3, 3)
    assert "Observations(plan=\"optimal18\", positions=18" in repr(a)
    # A given block is used as is.
    block = {"x": np.diag([1e-3, -2e-3, 3e-3]), "bias": [0.01, -0.02, 0.03]}
    obs, truth = accalib.simulate("six", seed=1, block=block, g=1.0)
    np.testing.assert_allclose(truth.bias, [0.01, -0.02, 0.03])
    cal = accalib.calibrate(obs.readings, plan="six", g=1.0)
    assert max_abs(cal.scale_error, [1e-3, -2e-3, 3e-3]) < 1e-12
    # Gaussian noise and the stand's other options.
    noisy, _ = accalib.simulate("six", seed=1, noise=1e-3, noise_kind="gaussian", samples=50)
    assert noisy.spread.max() > 1e-3 * 9.81 * 0.5


def test_bound_of_the_optimal_plan() -> None:
    b = accalib.bound("optimal18", noise=1e-5)
    assert isinstance(b, accalib.PlanBounds)
    assert b == accalib.bound("optimal18", noise=1e-5)
    assert repr(b).startswith('PlanBounds(plan="optimal18", bound=[')
    d = b.to_dict()
    np.testing.assert_array_equal(d["bound"], b.bound)
    assert d["plan"] == "optimal18" and d["status"] == b.status
    assert b.plan == "optimal18"
    assert b.parameters[0] == "bias_1" and len(b.parameters) == 9
    assert b.bound.shape == (9,) and np.isfinite(b.bound).all()
    np.testing.assert_allclose(b.bound, b.factor * 1e-5, rtol=1e-12)
    assert b.weights.shape == (9, 18) and b.certificate.shape == (9, 9)
    assert all(s in ("solved", "almost solved") or s.startswith("solved") for s in b.status)
    six = accalib.bound(accalib.Plan.six(), noise=1e-5)
    assert np.isnan(six.skew_rad).all() and np.isfinite(six.bias_g).all()
    assert six.status[6] is None
    # More noise, proportionally larger bounds; g_error only adds.
    b2 = accalib.bound("optimal18", noise=2e-5)
    np.testing.assert_allclose(b2.bound, 2 * b.bound, rtol=1e-6)
    bg = accalib.bound("optimal18", noise=1e-5, g_error=1e-4)
    assert (bg.bound >= b.bound - 1e-12).all()
    # Per-position noise and actual directions.
    pp = accalib.bound("optimal18", noise=np.full(18, 1e-5), per_axis=False)
    assert pp.factor is None
    scalar = accalib.bound("optimal18", noise=1e-5, per_axis=False)
    np.testing.assert_allclose(pp.bound, scalar.bound, rtol=1e-6)
    actual = accalib.bound(
        "optimal18", noise=1e-5, directions=accalib.Plan.optimal18().directions
    )
    np.testing.assert_allclose(actual.bound, b.bound, rtol=1e-9)


def test_repr_pickle_and_equality(rough18) -> None:
    obs, _ = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    text = repr(cal)
    assert "\n" not in text
    assert text == (
        f'<Calibration plan="optimal18" estimator="regularised-least-squares" iterations={cal.iterations}: '
        f"{cal.verdict}>"
    )
    html = cal._repr_html_()
    table, picture = html.split("<details>")
    assert html.startswith('<div class="accalib-report">')
    # The parameters table: a header and 9 parameters (the report's first table).
    params = table.split("<h4>Parameters</h4>")[1].split("</table>")[0]
    assert params.count("<tr>") == 10
    assert "skew_12" in params and "guaranteed" in params
    # The report picture (accalib report's SVG) is folded under the tables.
    assert "<summary>report picture</summary>" in picture and "<svg" in picture
    guaranteed = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget={"noise": 2e-5})
    g_table, g_picture = guaranteed._repr_html_().split("<details>")
    g_params = g_table.split("<h4>Parameters</h4>")[1].split("</table>")[0]
    assert g_params.count("[") == 9 and params.count("[") == 0  # the guaranteed intervals
    assert "bias_1 = " in g_picture and " ± " in g_picture
    six, _ = accalib.simulate("six", seed=2)
    assert "not identified" in accalib.calibrate(six.readings, plan="six", g=six.g)._repr_html_()
    again = pickle.loads(pickle.dumps(cal))
    assert again == cal
    assert cal != accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, iterations=2)
    with pytest.raises(AttributeError):
        cal.bias = np.zeros(3)  # type: ignore[misc]


def test_exception_hierarchy() -> None:
    assert issubclass(accalib.InputError, accalib.AccalibError)
    assert issubclass(accalib.InputError, ValueError)
    for cls in (accalib.IdentifiabilityError, accalib.ConvergenceError, accalib.SolverError):
        assert issubclass(cls, accalib.AccalibError)
        assert not issubclass(cls, ValueError)
    assert issubclass(accalib.AccalibError, Exception)
    assert accalib.InputError.__module__ == "accalib"
    assert accalib.InputError.__name__ == "InputError"


def test_version() -> None:
    assert accalib.__version__.count(".") == 2


def test_signatures_show_the_real_defaults() -> None:
    import inspect

    def defaults(f) -> dict:
        return {
            n: p.default
            for n, p in inspect.signature(f).parameters.items()
            if p.default is not inspect.Parameter.empty
        }

    assert defaults(accalib.calibrate) == {
        "plan": None,
        "directions": None,
        "positions": None,
        "g": 9.80665,
        "iterations": None,
        "estimator": "regularised-least-squares",
        "budget": None,
        "drop_inconsistent": False,
    }
    assert list(inspect.signature(accalib.calibrate).parameters)[0] == "readings"
    rec = defaults(accalib.calibrate_recording)
    # None: six with imucal's section list, else optimal18 (as the CLI).
    assert rec["plan"] is None and rec["g"] == 9.80665 and rec["estimator"] == "regularised-least-squares"
    assert rec["options"] is None and rec["sensor"] is None
    assert defaults(accalib.segment)["g"] == 9.80665
    assert defaults(accalib.SegmentOptions) == {
        "window_s": 0.25,
        "threshold": 4.0,
        "min_dwell_s": 2.0,
        "trim_s": 0.25,
        "initial_rest_s": 2.0,
        "floor_quantile": 0.1,
        "drift_factor": 2.0,
        "trim_by_data": True,
    }
    # Binary frames hold 3 values unless told; a text file takes no frame size at all.
    assert defaults(accalib.Recording.read)["channels"] is None
    assert defaults(accalib.Recording.read)["raw_units"] == "physical"
    assert defaults(accalib.Recording.from_arrays)["raw_units"] == "physical"
    for f in (accalib.calibrate, accalib.calibrate_recording, accalib.segment, accalib.simulate):
        assert Ellipsis not in defaults(f).values(), f
    # The documented default is the one used: SegmentOptions() is the core's default.
    assert accalib.SegmentOptions() == accalib.SegmentOptions(window_s=0.25)
    assert accalib.SegmentOptions().to_dict() == defaults(accalib.SegmentOptions)
