"""Issue 14 from Python: on a precise stand (ν̄ = 1e-6 rad given in the budget) the six-position
plan identifies all nine parameters through the vector measurement, reports the mounting
rotation and which measurements carried each parameter, with the truth inside the guaranteed
intervals; on a rough stand (1°) it reports what it always did."""

from __future__ import annotations

import numpy as np

import accalib

G = 9.81


def budget(stand_error: float) -> accalib.Budget:
    return accalib.Budget(
        prior_bound=0.02, bias_bound=0.02, stand_error=stand_error, noise=1e-5, g_error=1e-4
    )


def test_six_faces_on_a_precise_stand_identify_all_nine() -> None:
    for seed in range(1, 6):
        obs, truth = accalib.simulate(
            "six", seed=seed, stand_error=1e-6, noise=1e-5, g=G, block_bound=0.02, bias_bound=0.02
        )
        cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget=budget(1e-6))
        assert len(cal.identified) == 9, cal.identified
        assert not np.isnan(cal.skew_rad).any()
        assert set(cal.carried_by) == set(cal.identified)
        assert any("vector" in v for v in cal.carried_by.values()), cal.carried_by
        m = cal.mounting_rotation
        assert m is not None
        r = m["matrix"]
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-9)
        g = cal.guaranteed
        assert g is not None, cal.verdict
        assert np.all(np.abs(cal.bias - truth.bias) <= g.bias), (cal.bias, truth.bias, g.bias)
        assert np.all(
            np.abs(cal.scale_error - truth.scale_error_relative_to_assumed_g) <= g.scale_error
        )
        assert np.all(np.abs(cal.skew_rad - truth.skew_rad) <= g.skew_rad)
        # The file keeps both.
        back = accalib.Calibration.from_json(cal.to_json())
        assert back.carried_by == cal.carried_by
        assert back.mounting_rotation is not None


def test_six_faces_on_a_rough_stand_are_as_before() -> None:
    obs, _ = accalib.simulate("six", seed=3, stand_error=0.01745, noise=1e-5, g=G)
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, budget=budget(0.01745))
    plain = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert cal.mounting_rotation is None
    assert sorted(cal.identified) == sorted(plain.identified)
    assert np.isnan(cal.skew_rad).all()
    assert set(cal.carried_by.values()) == {"norm"}
    np.testing.assert_allclose(cal.bias, plain.bias, rtol=0, atol=1e-12)
    np.testing.assert_allclose(cal.scale_error, plain.scale_error, rtol=0, atol=1e-12)
