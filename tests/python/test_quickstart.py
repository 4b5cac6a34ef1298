"""The README's Python quickstart, executed.

The README keeps its Python quickstart as the first ```python block after the
`<!-- python-quickstart -->` marker (and before `<!-- /python-quickstart -->` or a second
marker). When the README has that block, it is run as is; this file's own copy below is always
run too, so the snippet is tested before it lands in the README.
"""

from __future__ import annotations

import os
import pathlib
import re
import tempfile

import pytest

from conftest import REPO

QUICKSTART = '''
import pathlib
import tempfile

import numpy as np
import accalib

# A simulated run of the optimal 18-position plan on a rough stand (1° per position), m/s².
obs, truth = accalib.simulate(accalib.Plan.optimal18(), seed=7, stand_error=0.01745, noise=1e-5)

# Calibrate the per-position mean readings (N, 3); with a budget the result carries
# guaranteed intervals and the consistency check.
cal = accalib.calibrate(obs.readings, plan="optimal18", g=obs.g,
                        budget={"noise": 2e-5, "stand_error": 0.02})
print(repr(cal))                                 # <Calibration plan="optimal18" ... iterations=...: guaranteed under: ...>
print(cal)                                       # the report `accalib calibrate` prints
print(cal.verdict)                               # guaranteed under: noise given 2e-5 g'; ...
assert cal.budget.prior_bound.source == "assumed"   # left out: stated, never silent
bounds = cal.guaranteed                          # an accalib.Guaranteed; None without a budget
assert bounds is not None
print("skew angles (rad):", cal.skew_rad, "+-", bounds.skew_rad)
assert np.all(np.abs(cal.skew_rad - truth.skew_rad) <= bounds.skew_rad)
print(cal.trace[-1])                             # IterationRecord(iteration=..., update=..., z_rms=...)

# Correct raw readings, one (3,) or any (M, 3) array, in Rust; keep the calibration file (the
# CLI's format). In a notebook a calibration shows as a table (its _repr_html_).
f = cal.apply(obs.readings)
assert np.allclose(np.linalg.norm(f, axis=1), obs.g, rtol=1e-4)
assert cal.apply(obs.readings[0]).shape == (3,)
out = pathlib.Path(tempfile.mkdtemp())          # a scratch folder: nothing is written here
cal.save(out / "calibration.json")
assert accalib.Calibration.load(out / "calibration.json") == cal

# Raw samples with their position labels work the same way; budget={} takes every entry
# from the data (the noise from each position's own samples), per-axis noise is a list.
raw, _ = accalib.simulate("optimal18", seed=7, noise=1e-4, samples=50)
cal2 = accalib.calibrate(raw.samples, positions=raw.sample_positions, g=raw.g, budget={})
assert cal2.budget.noise_source == "from-data"
cal3 = accalib.calibrate(raw.samples, positions=raw.sample_positions, g=raw.g,
                         budget={"noise": [3e-5, 3e-5, 4e-5]})

# Before running a plan: its guaranteed error per unit of noise.
print(accalib.bound("optimal18", noise=1e-5).factor)   # numpy (9,): guaranteed error per unit of noise
print(accalib.bound("optimal18", noise=[1e-5, 2e-5, 4e-5]))   # per-axis noise: an accalib.PlanBounds

# Bad input raises a specific exception that says what to do.
try:
    accalib.calibrate(obs.readings / obs.g)      # readings in g, but g' defaults to m/s²
except accalib.InputError as e:
    print(e)                                      # "... the readings look like they are in g: pass g = 1"
'''

MARKER = "<!-- python-quickstart -->"
END_MARKERS = ("<!-- /python-quickstart -->", MARKER)


def readme_quickstart() -> str | None:
    readme = REPO / "README.md"
    if not readme.exists():
        return None
    text = readme.read_text(encoding="utf-8")
    start = text.find(MARKER)
    if start < 0:
        return None
    rest = text[start + len(MARKER) :]
    ends = [i for i in (rest.find(m) for m in END_MARKERS) if i >= 0]
    if ends:
        rest = rest[: min(ends)]
    block = re.search(r"```python\n(.*?)```", rest, re.DOTALL)
    return block.group(1) if block else None


def run_snippet(code: str, tmp_path, monkeypatch) -> pathlib.Path:
    """Run `code` in `tmp_path / "cwd"` (returned), its temporary folders in `tmp_path / "tmp"`."""
    where = tmp_path / "cwd"
    where.mkdir()
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    cwd = os.getcwd()
    os.chdir(where)
    try:
        exec(compile(code, "quickstart", "exec"), {"__name__": "__quickstart__"})
    finally:
        os.chdir(cwd)
    return where


def test_quickstart_copy_runs(tmp_path, capsys, monkeypatch) -> None:
    where = run_snippet(QUICKSTART, tmp_path, monkeypatch)
    out = capsys.readouterr().out
    assert out.startswith('<Calibration plan="optimal18" estimator="regularised-least-squares" iterations=')
    assert "the readings look like they are in g: pass g = 1" in out
    # str(cal) is the report `accalib calibrate` prints; the file went to a scratch folder.
    assert "\nParameters\n" in out and "Iteration trace" in out
    assert list(where.iterdir()) == []


def test_readme_quickstart_runs(tmp_path, monkeypatch) -> None:
    code = readme_quickstart()
    if code is None:
        pytest.skip("README.md has no ```python block after <!-- python-quickstart --> yet")
    run_snippet(code, tmp_path, monkeypatch)
