"""Issue 20 from Python: one report on every surface (``str(cal)``, its HTML, the picture), no
printed bound below its value (the report, the reprs), files never lost (a read-only target
needs ``force=True``), implausible calibration files refused, the import's notes, per-axis
noise in ``bound()``."""

from __future__ import annotations

import json
import os
import re
import stat

import numpy as np
import pytest

import accalib


@pytest.fixture(scope="module")
def guaranteed() -> accalib.Calibration:
    obs, _ = accalib.simulate(accalib.Plan.optimal18(), seed=12, stand_error=0.01745, noise=1e-5)
    return accalib.calibrate(obs.readings, plan="optimal18", g=obs.g, budget={"noise": 2e-5})


def parameter_rows(text: str) -> dict[str, list[str]]:
    """The cells of the report's parameter table, by parameter name."""
    block = text.split("\nParameters\n")[1].split("\n  guaranteed")[0]
    rows = {}
    for line in block.splitlines()[1:]:
        cells = re.split(r"\s{2,}", line.strip())
        rows[cells[0]] = cells
    return rows


def test_str_is_the_report_with_bounds_rounded_outward(guaranteed) -> None:
    cal = guaranteed
    text = str(cal)
    assert text.startswith(cal.verdict)
    for heading in ("Parameters", "Budget (relative to g', angles in rad)", "Iteration trace"):
        assert f"\n{heading}\n" in text, heading
    g = cal.guaranteed
    values = list(cal.bias) + list(cal.scale_error) + list(cal.skew_rad)
    halves = list(g.bias) + list(g.scale_error) + list(g.skew_rad)
    rows = parameter_rows(text)
    assert len(rows) == 9
    for j, (name, v, h) in enumerate(zip(cal.identified, values, halves)):
        cells = rows[name]
        assert float(cells[2]) >= h, (name, cells[2], h)
        # The printed interval contains the guaranteed one (rounded outward); it need not be
        # centred on the estimate, and the half-width is the larger distance to its ends.
        lo, hi = (float(x) for x in cells[3].strip("[]").split(","))
        true_lo, true_hi = g.intervals[j]
        assert lo <= true_lo and hi >= true_hi, (name, cells[3], true_lo, true_hi)
        assert v - h <= true_lo + 1e-15 * abs(v) and true_hi <= v + h + 1e-15 * abs(v), (name, v, h)
    # The HTML is the same report: every cell of the parameter table is in it.
    html = cal._repr_html_()
    for cells in rows.values():
        for c in cells:
            assert c in html, c


def test_reprs_round_their_bounds_up(guaranteed) -> None:
    g = guaranteed.guaranteed
    text = repr(g)
    printed = [float(x) for x in re.findall(r"[-+]?\d\.\d+e[-+]?\d+", text)]
    actual = list(g.bias) + list(g.scale_error) + list(g.skew_rad)
    assert len(printed) == 9
    assert all(p >= a for p, a in zip(printed, actual)), (text, actual)
    b = accalib.bound("optimal18", noise=1e-5)
    printed = [float(x) for x in re.findall(r"\d\.\d+e[-+]?\d+", repr(b))]
    assert all(p >= a for p, a in zip(printed, b.bound)), repr(b)


def test_bound_takes_per_axis_noise() -> None:
    d = [1e-5, 2e-5, 4e-5]
    b = accalib.bound("optimal18", noise=d)
    # Per-axis bounds are the per-position bounds sum_k |n_k| d_k on the norm measurement
    # (docs/method.md 2.2), the same LP.
    n = accalib.Plan.optimal18().directions
    same_lp = accalib.bound("optimal18", noise=np.abs(n) @ np.array(d), per_axis=False)
    np.testing.assert_allclose(b.bound, same_lp.bound, rtol=1e-12)
    # Less noise on two axes: no bound larger than with 4e-5 on all three (to the LP solver's
    # accuracy, 1e-6 relative), the biases of the quieter axes far smaller.
    one = accalib.bound("optimal18", noise=4e-5)
    assert (b.bound <= one.bound * (1 + 1e-6)).all()
    assert b.bound[0] < 0.3 * one.bound[0] and b.bound[1] < 0.6 * one.bound[1]
    # The factors are relative to the largest, as `accalib bound --noise 1e-5,2e-5,4e-5` prints.
    np.testing.assert_allclose(b.factor, b.bound / 4e-5, rtol=1e-12)
    same = accalib.bound("optimal18", noise=[2e-5, 2e-5, 2e-5])
    np.testing.assert_allclose(same.bound, accalib.bound("optimal18", noise=2e-5).bound)


def test_import_notes_are_exposed(guaranteed, tmp_path) -> None:
    path = tmp_path / "k.yaml"
    path.write_text(guaranteed.export("openvins"))
    back = accalib.import_calibration(path, "openvins")
    assert any("carries the model and g' only" in n for n in back.import_notes), back.import_notes
    assert guaranteed.import_notes == []
    text = guaranteed.export("openvins")
    bare = "\n".join(l for l in text.splitlines() if "accalib_accelerometer_bias" not in l)
    path.write_text(bare)
    back = accalib.import_calibration(path, "openvins")
    assert any("zero bias" in n for n in back.import_notes), back.import_notes


def test_absurd_calibration_files_are_refused(guaranteed, tmp_path) -> None:
    v = json.loads(guaranteed.to_json())
    v["bias"][0] = 1e300
    path = tmp_path / "bias.json"
    path.write_text(json.dumps(v))
    with pytest.raises(accalib.InputError, match=re.escape("field `bias`: bias[0] = 1e300 is beyond any accelerometer's range")):
        accalib.Calibration.load(path)


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
def test_a_read_only_file_is_replaced_only_when_forced(guaranteed, tmp_path) -> None:
    path = tmp_path / "ro.json"
    path.write_text("keep")
    path.chmod(stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
    with pytest.raises(accalib.FilePermissionError, match="read-only"):
        guaranteed.save(path)
    assert path.read_text() == "keep"
    with pytest.raises(accalib.FilePermissionError, match="read-only"):
        accalib.write_samples(path, np.eye(3))
    guaranteed.save(path, force=True)
    assert accalib.Calibration.load(path) == guaranteed
