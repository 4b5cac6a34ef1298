"""Production batches from Python (issue 21, docs/method.md 12): ``accalib.calibrate_many``
names every faulty unit with its reason and covers every good unit's truth with its guaranteed
intervals; ``Batch.from_rows`` re-signs gathered rows against a spec; and a Dask local cluster
(``distributed``, two worker processes) spreads a fleet over its workers with plain arrays in
and plain rows out, the fleet's statistics computed from the gathered rows as in one call.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import accalib

PARAMS = [f"bias_{i}" for i in (1, 2, 3)] + [f"scale_error_{i}" for i in (1, 2, 3)] + [
    "skew_12",
    "skew_13",
    "skew_23",
]
DETECTOR = accalib.SegmentOptions(min_dwell_s=1.25)
G = 9.81  # the simulated sessions' local gravity, m/s² (g' of the readings)


def session(seed: int, bound: float = 2e-3) -> tuple[accalib.Recording, accalib.Truth]:
    """An 18-position raw session, 200 samples per pose (2.5 s at 80 Hz), small errors."""
    return accalib.simulate_session(
        "optimal18",
        seed=seed,
        noise=1e-5,
        stand_error=0.02,
        rate_hz=80.0,
        dwell_s=2.5,
        dwell_jitter_s=0.0,
        move_s=1.0,
        settle_s=0.05,
        initial_rest_s=2.0,
        block_bound=bound,
        bias_bound=bound,
    )


def truth_values(t: accalib.Truth) -> list[float]:
    return [*t.bias, *t.scale_error, *t.skew_rad]


@pytest.fixture(scope="module")
def fleet() -> tuple[list[tuple[np.ndarray, np.ndarray]], list[accalib.Truth]]:
    units, truths = [], []
    for k in range(16):
        rec, truth = session(300 + k, bound=3e-2 if k == 11 else 2e-3)
        times = np.asarray(rec.times)
        accel = np.array(rec.accel)
        if k == 5:  # a dead axis
            accel[:, 1] = 0.0
        if k == 8:  # a glitch: position 7 reads 5e-4 high during its dwell
            start, end = truth.dwells[6]
            inside = (times >= start) & (times < end)
            accel[inside] *= 1.0 + 5e-4
        units.append((times, accel))
        truths.append(truth)
    return units, truths


def test_calibrate_many_names_the_faults_and_covers_the_truth(fleet) -> None:
    units, truths = fleet
    names = [f"u{k:02}" for k in range(len(units))]
    batch = accalib.calibrate_many(units, names=names, options=DETECTOR, threads=2, g=G)
    assert len(batch) == 16
    assert batch.counts == {"pass": 14, "fail": 0, "no-guarantee": 1, "error": 1}
    assert not batch.all_passed
    by = {u.name: u for u in batch.units}
    assert by["u05"].verdict == "error"
    assert by["u05"].reason.startswith("axis 2 does not follow the orientation"), by["u05"].reason
    assert by["u05"].calibration is None
    assert by["u08"].verdict == "no-guarantee"
    assert "position(s) 7 are inconsistent" in by["u08"].reason
    # The damaged unit passes (no spec) but stands out from the fleet.
    assert by["u11"].verdict == "pass"
    assert by["u11"].suspect, by["u11"].z
    assert {s[0] for s in batch.suspects} == {"u11"}
    for k, (name, truth) in enumerate(zip(names, truths)):
        if k in (5, 8):
            continue
        u = by[name]
        assert u.verdict == "pass", u
        assert isinstance(u.calibration, accalib.Calibration)
        for p, t in zip(PARAMS, truth_values(truth)):
            value, lo, hi, half = u.parameters[p]
            assert lo <= t <= hi, (name, p, t, lo, hi)
            # The guaranteed interval need not be centred on the estimate (docs/method.md
            # 4.14): the half-width is the larger distance from the estimate to its ends.
            assert half is not None and max(value - lo, hi - value) <= half * (1 + 1e-9)
    text = str(batch)
    assert "16 of 16 units: 14 pass, 0 fail, 1 no-guarantee, 1 error" in text
    assert batch.svg().startswith("<svg")
    assert "<svg" in batch._repr_html_()
    assert batch.stats["bias_1"]["count"] == 15


def test_rows_are_plain_and_re_signed_against_a_spec(fleet) -> None:
    units, _ = fleet
    batch = accalib.calibrate_many(units[9:13], rate=None, options=DETECTOR, g=G)
    rows = pickle.loads(pickle.dumps(batch.rows()))
    assert [r["unit"] for r in rows] == ["unit-0", "unit-1", "unit-2", "unit-3"]
    spec = {"plans": {"optimal18": {"scale_error": {"min": -5e-3, "max": 5e-3}}}}
    again = accalib.Batch.from_rows(rows, spec=spec)
    verdicts = [u.verdict for u in again.units]
    assert verdicts == ["pass", "pass", "fail", "pass"], [u.reason for u in again.units]
    assert "is above the limit 0.005" in again.units[2].reason or "below the limit -0.005" in again.units[2].reason
    assert again.units[2].calibration is None
    assert accalib.Batch.from_rows(rows).counts["pass"] == 4


def test_bad_input_is_named() -> None:
    rec, _ = session(1)
    with pytest.raises(accalib.InputError, match="without times; give the sample rate"):
        accalib.calibrate_many([np.array(rec.accel)])
    with pytest.raises(accalib.InputError, match="names has 2 entries but there are 1 units"):
        accalib.calibrate_many([rec], names=["a", "b"])
    with pytest.raises(accalib.InputError, match="tuple of 3 items"):
        accalib.calibrate_many([(1, 2, 3)])
    with pytest.raises(accalib.InputError, match=r"units\[0\]: 2 times but 3 readings"):
        accalib.calibrate_many([([0.0, 1.0], np.zeros((3, 3)))])
    with pytest.raises(accalib.InputError, match="unknown key `bias_9`"):
        accalib.calibrate_many([rec], spec={"plans": {"*": {"bias_9": {"max": 1}}}})
    with pytest.raises(accalib.InputError, match="threads must be at least 1"):
        accalib.calibrate_many([rec], threads=0)
    with pytest.raises(accalib.InputError, match="suspect_z must be a positive number"):
        accalib.calibrate_many([rec], options=DETECTOR, suspect_z=-1.0)
    # A unit that cannot be calibrated is a verdict, not an exception.
    batch = accalib.calibrate_many([(np.arange(10) / 80.0, np.zeros((10, 3)))])
    assert batch.units[0].verdict == "error"
    assert batch.units[0].reason


def _calibrate_chunk(chunk: list[tuple[str, np.ndarray, np.ndarray]]) -> list[dict]:
    """What a Dask worker runs: plain arrays in, plain rows out."""
    import accalib as worker_accalib

    batch = worker_accalib.calibrate_many(
        [(t, a) for _, t, a in chunk],
        names=[n for n, _, _ in chunk],
        options=worker_accalib.SegmentOptions(min_dwell_s=1.25),
        threads=1,
        g=9.81,
    )
    return batch.rows()


def test_a_dask_local_cluster_spreads_the_fleet(fleet) -> None:
    from distributed import Client, LocalCluster

    units, _ = fleet
    named = [(f"u{k:02}", t, a) for k, (t, a) in enumerate(units)]
    chunks = [named[i::4] for i in range(4)]
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, Client(cluster) as client:
        futures = client.map(_calibrate_chunk, chunks)
        gathered = client.gather(futures)
    rows = [r for part in gathered for r in part]
    assert sorted(r["unit"] for r in rows) == [n for n, _, _ in named]
    fleet_batch = accalib.Batch.from_rows(rows)
    one_call = accalib.calibrate_many(
        [(t, a) for _, t, a in named], names=[n for n, _, _ in named], options=DETECTOR, g=G
    )
    by = {u.name: u for u in one_call.units}
    for u in fleet_batch.units:
        assert u.verdict == by[u.name].verdict
        assert u.parameters == by[u.name].parameters
        assert u.z == pytest.approx(by[u.name].z)
    assert {s[0] for s in fleet_batch.suspects} == {"u11"}
