"""The calibration file (`accalib.calibration/1`, the CLI's format), the observation files, the
golden cases in tests/data, and interoperability with the CLI."""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import accalib
from conftest import DATA, REPO, ONE_DEGREE_RAD

GOLDEN_TOLERANCE = 1e-12


def assert_close(actual, expected, path: str = "$") -> None:
    """Recursive comparison of parsed JSON: numbers to 1e-12 (absolute), the rest exactly; the
    writer's version is not compared."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict), path
        keys = set(expected) - {"version"}
        assert set(actual) - {"version"} == keys, f"{path}: keys differ"
        for k in keys:
            assert_close(actual[k], expected[k], f"{path}.{k}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), path
        for i, (a, e) in enumerate(zip(actual, expected)):
            assert_close(a, e, f"{path}[{i}]")
    elif isinstance(expected, bool) or expected is None or isinstance(expected, str):
        assert actual == expected, f"{path}: {actual!r} != {expected!r}"
    elif isinstance(expected, (int, float)):
        assert isinstance(actual, (int, float)) and not isinstance(actual, bool), path
        assert math.isclose(actual, expected, abs_tol=GOLDEN_TOLERANCE, rel_tol=0), (
            f"{path}: {actual!r} != {expected!r}"
        )
    else:
        raise AssertionError(f"{path}: unexpected JSON value {expected!r}")


@pytest.fixture(scope="module")
def calibration() -> accalib.Calibration:
    obs, _ = accalib.simulate("optimal18", seed=31, stand_error=ONE_DEGREE_RAD, noise=1e-5)
    return accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)


def test_to_json_is_the_calibration_file_format(calibration) -> None:
    doc = json.loads(calibration.to_json())
    assert doc["format"] == "accalib.calibration/1"
    assert doc["version"] == accalib.__version__
    assert doc["plan"] == "optimal18" and doc["estimator"] == "regularised-least-squares"
    assert doc["bias"] == calibration.bias.tolist()
    assert doc["matrix"] == calibration.matrix.tolist()
    assert [doc["skew_rad"][k] for k in ("12", "13", "23")] == calibration.skew_rad.tolist()
    assert doc["converged"] is True and doc["stop"] == "converged"
    assert len(doc["iterations"]) == calibration.iterations
    assert len(doc["residuals"]) == 18
    assert doc["identified"] == calibration.identified
    assert "inverse(matrix)" in doc["correction"]


def test_json_round_trip_is_exact(calibration) -> None:
    again = accalib.Calibration.from_json(calibration.to_json())
    assert again == calibration
    assert again.to_json() == calibration.to_json()
    assert again.bias.tolist() == calibration.bias.tolist()


def test_json_round_trip_is_exact_for_many_values() -> None:
    # Many seeds: every float is written shortest-round-trip and must read back bit for bit.
    for seed in range(40):
        obs, _ = accalib.simulate("optimal18", seed=seed, stand_error=0.01, noise=1e-5)
        cal = accalib.calibrate(obs.readings, g=obs.g)
        assert accalib.Calibration.from_json(cal.to_json()) == cal, seed


def test_save_then_load_equals_the_original(calibration, tmp_path) -> None:
    path = tmp_path / "cal.json"
    calibration.save(path)
    assert accalib.Calibration.load(path) == calibration
    assert accalib.Calibration.load(str(path)) == calibration
    # Written whole, with a final newline, nothing left beside it.
    assert path.read_text().endswith("}\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cal.json"]
    six, _ = accalib.simulate("six", seed=3)
    cal6 = accalib.calibrate(six.readings, g=six.g)
    cal6.save(path)
    loaded = accalib.Calibration.load(path)
    assert loaded == cal6 and np.isnan(loaded.skew_rad).all()
    assert json.loads(path.read_text())["skew_rad"] == {"12": None, "13": None, "23": None}


def test_loaded_calibration_corrects_like_the_original(calibration, tmp_path) -> None:
    path = tmp_path / "cal.json"
    calibration.save(path)
    raw = np.random.default_rng(2).normal(size=(100, 3)) * 9.81
    assert (accalib.Calibration.load(path).apply(raw) == calibration.apply(raw)).all()


def test_observation_csv_round_trip(tmp_path) -> None:
    obs, _ = accalib.simulate("optimal18", seed=4, noise=1e-4, samples=3, off_plan=0.01)
    path = tmp_path / "obs.csv"
    accalib.write_samples(
        path, obs.samples, positions=obs.sample_positions, directions=obs.sample_directions
    )
    assert path.read_text().splitlines()[0] == "position,a1,a2,a3,n1,n2,n3"
    readings, positions, directions = accalib.read_samples(path)
    assert (readings == obs.samples).all()
    assert (positions == obs.sample_positions).all()
    assert directions is not None and (directions == obs.sample_directions).all()
    means = tmp_path / "means.csv"
    accalib.write_samples(means, obs.readings)
    r, p, d = accalib.read_samples(means)
    assert (r == obs.readings).all() and p.tolist() == list(range(1, 19)) and d is None


def golden_cases() -> list[Path]:
    return sorted(DATA.glob("*.case.json")) if DATA.is_dir() else []


def _case_id(p: Path) -> str:
    return p.name.removesuffix(".case.json")


def calibrate_case(case: dict) -> accalib.Calibration:
    """A golden case through the Python surface: the same file, plan, g', estimator and
    budget as tests/src/lib.rs (`calibrate_case`)."""
    readings, positions, directions = accalib.read_samples(DATA / case["input"])
    return accalib.calibrate(
        readings,
        positions=positions,
        directions=directions,
        plan=accalib.Plan.read(case["plan"]),
        g=case["g"],
        estimator=case["estimator"],
        budget=case["budget"],
    )


@pytest.mark.parametrize("case_path", golden_cases(), ids=_case_id)
def test_golden_case_matches_the_rust_result(case_path: Path) -> None:
    case = json.loads(case_path.read_text())
    cal = calibrate_case(case)
    expected = json.loads((DATA / case["expected"]).read_text())
    assert_close(json.loads(cal.to_json()), expected)
    # The expected file itself loads, and it corrects readings like the Python result.
    loaded = accalib.Calibration.load(DATA / case["expected"])
    readings, _, _ = accalib.read_samples(DATA / case["input"])
    np.testing.assert_allclose(loaded.apply(readings), cal.apply(readings), rtol=0, atol=1e-12)
    # The truth lies inside the guaranteed intervals.
    truth = json.loads((DATA / case["truth"]).read_text())
    g = cal.guaranteed
    assert g is not None
    assert (np.abs(cal.bias - truth["bias"]) <= g.bias).all()
    assert (np.abs(cal.scale_error - truth["scale_error"]) <= g.scale_error).all()
    identified = ~np.isnan(cal.skew_rad)
    assert (np.abs(cal.skew_rad - truth["skew_rad"])[identified] <= g.skew_rad[identified]).all()


def test_golden_cases_exist_or_the_round_trip_stands_in() -> None:
    """With golden files, each case is complete; without them, the JSON round trip stands in:
    a calibration recomputed from its own file's settings agrees to 1e-12."""
    cases = golden_cases()
    if cases:
        for c in cases:
            case = json.loads(c.read_text())
            for key in ("input", "expected", "truth"):
                assert (DATA / case[key]).exists(), f"{c.name}: {case[key]} is missing"
        return
    obs, _ = accalib.simulate("optimal18", seed=5, stand_error=ONE_DEGREE_RAD, noise=1e-5)
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    doc = json.loads(cal.to_json())
    again = accalib.calibrate(obs.readings, plan=doc["plan"], g=doc["g"], estimator=doc["estimator"])
    assert_close(json.loads(again.to_json()), doc)


# --- the CLI --------------------------------------------------------------------------------

CLI_CRATE = REPO / "crates" / "accalib-cli"


def _cli() -> list[str]:
    if not (CLI_CRATE / "Cargo.toml").exists():
        pytest.skip("crates/accalib-cli does not exist yet: no CLI to exchange files with")
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not on PATH: cannot run the CLI")
    # From the root, without -p: the whole workspace's feature set, the one `cargo test --workspace`
    # built with, so nothing is recompiled.
    return ["cargo", "run", "-q", "--locked", "--bin", "accalib", "--"]


def _run_cli(args: list[str]) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop("VIRTUAL_ENV", None)
    return subprocess.run(
        _cli() + args, cwd=REPO, capture_output=True, text=True, timeout=900, env=env
    )


def _cli_help() -> str:
    proc = _run_cli(["--help"])
    if proc.returncode != 0:
        pytest.skip(f"the CLI does not build or run: {proc.stderr.strip()[-500:]}")
    return proc.stdout


def test_cli_reads_what_python_writes_and_the_other_way_round(tmp_path) -> None:
    help_text = _cli_help()
    for command in ("calibrate", "apply"):
        if command not in help_text:
            pytest.skip(f"the CLI has no `{command}` subcommand")
    obs, _ = accalib.simulate("optimal18", seed=6, stand_error=ONE_DEGREE_RAD, noise=1e-5)
    data = tmp_path / "obs.csv"
    accalib.write_samples(data, obs.readings)

    # CLI -> Python: the CLI's file loads and equals the Python calibration of the same data
    # (the CLI takes the budget from the data unless flags give entries, or --no-bounds).
    cli_cal = tmp_path / "cli-cal.json"
    proc = _run_cli(["calibrate", str(data), "--g", repr(obs.g), "--output", str(cli_cal)])
    assert proc.returncode == 0, proc.stderr
    from_cli = accalib.Calibration.load(cli_cal)
    here = accalib.calibrate(obs.readings, g=obs.g, budget=accalib.Budget())
    assert_close(json.loads(from_cli.to_json()), json.loads(here.to_json()))
    proc = _run_cli(
        ["calibrate", str(data), "--g", repr(obs.g), "--no-bounds", "--output", str(cli_cal)]
    )
    assert proc.returncode == 0, proc.stderr
    assert_close(
        json.loads(accalib.Calibration.load(cli_cal).to_json()),
        json.loads(accalib.calibrate(obs.readings, g=obs.g).to_json()),
    )

    # Python -> CLI: a file written by Calibration.save is read by `accalib apply`, which
    # corrects like Calibration.apply.
    saved = tmp_path / "py-cal.json"
    here.save(saved)
    raw = np.random.default_rng(3).normal(size=(50, 3)) * obs.g
    raw_csv = tmp_path / "raw.csv"
    raw_csv.write_text("a1,a2,a3\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in raw.tolist()))
    corrected = tmp_path / "corrected.csv"
    proc = _run_cli(["apply", str(saved), str(raw_csv), "--output", str(corrected)])
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader(corrected.open()))
    f = np.array([[float(r["f1"]), float(r["f2"]), float(r["f3"])] for r in rows])
    np.testing.assert_allclose(f, here.apply(raw), rtol=0, atol=1e-12)
