"""accalib.design (docs/method.md 11): a plan designed for the orientations a stand can reach,
its certificate, the plan file, and the errors a bad SPEC, objective or count raises."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import accalib


def test_the_cube_on_a_bench_gives_the_optimal_plan_with_its_certificate() -> None:
    d = accalib.design("cube-bench", 18)
    assert isinstance(d, accalib.Design)
    assert d.value == pytest.approx(2 * math.sqrt(2), abs=1e-7)
    assert d.gap < 1e-7
    assert d.best_named == "optimal18"
    assert d.candidates == 18
    assert d.directions.shape == (18, 3)
    assert d.bounds.shape == (9,)
    assert d.instructions[0].startswith("on the bench on face")
    # The designed plan's bound is what accalib.bound computes for it.
    b = accalib.bound(d.plan, noise=1.0)
    assert np.nanmax(b.bound) == pytest.approx(d.value, abs=1e-7)
    assert d.d_optimal_directions.shape == (18, 3)
    assert d.to_dict()["lower_bound"]["method"] == d.lower_bound_method
    assert "Design(18 positions from 'cube-bench'" in repr(d)


def test_candidates_as_an_array_and_the_plan_file_read_back(tmp_path) -> None:
    dirs = accalib.Plan.optimal18().directions
    d = accalib.design(dirs, 18, noise=[1e-5, 1e-5, 2e-5])
    assert d.reachable == "directions"
    path = tmp_path / "plan.csv"
    d.write(path)
    text = path.read_text()
    assert text.startswith("# accalib design: 18 positions")
    assert d.plan_file_text() == text
    # The plan file is itself a reachable set (a plan file with the header n1,n2,n3).
    again = accalib.design(str(path), 18, noise=[1e-5, 1e-5, 2e-5])
    np.testing.assert_allclose(np.sort(again.directions, axis=0), np.sort(d.directions, axis=0), atol=1e-11)
    assert again.value == pytest.approx(d.value, rel=1e-9)


def test_the_objective_and_the_stand_budget_are_options() -> None:
    worst = accalib.design("cube-bench", 18)
    total = accalib.design("cube-bench", 18, objective="sum")
    assert total.value == pytest.approx(float(np.sum(total.bounds)), rel=1e-9)
    rough = accalib.design("cube-bench", 18, noise=1e-4, stand_error=0.02)
    assert rough.value > 1e-4 * worst.value


def test_bad_specs_objectives_and_counts_raise_input_errors() -> None:
    with pytest.raises(accalib.InputError, match=re.escape("unknown reachable set `helix`")):
        accalib.design("helix:3", 12)
    with pytest.raises(ValueError, match=re.escape("expected `gimbal:LIMIT_DEG,STEP_DEG`")):
        accalib.design("gimbal:90", 12)
    with pytest.raises(accalib.InputError, match=re.escape("at least 9 positions")):
        accalib.design("cube-bench", 5)
    with pytest.raises(accalib.InputError, match=re.escape("unknown objective `median`")):
        accalib.design("cube-bench", 12, objective="median")
    with pytest.raises(accalib.InputError, match=re.escape("noise must be one number or three")):
        accalib.design("cube-bench", 12, noise=[1.0, 2.0])
    with pytest.raises(accalib.IdentifiabilityError, match=re.escape("no plan from `turntable:30,p2`")):
        accalib.design("turntable:30,p2", 12)
