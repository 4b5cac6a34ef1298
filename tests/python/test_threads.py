"""Calibrations release the GIL: Python keeps running while one is computed, and two threads
calibrate concurrently.

The first test is a yes/no observation that does not depend on the machine's load: while a
long calibration runs in a worker thread, the main thread keeps executing Python bytecode. If
the GIL were held during the Rust computation, the main thread could not run at all between
the call's start and end (apart from one switch interval at either edge, excluded by margins).
The second shows two threads calibrating at the same time, again by a yes/no observation (the
calls of one thread fall inside the other's call). The third measures the speed-up of two
threads on two cores, with retries and a margin; it is skipped, saying so, when other processes
hold the cores so that no speed-up can be measured.
"""

from __future__ import annotations

import os
import sys
import threading
import time

import numpy as np
import pytest

import accalib

EDGE_MARGIN_S = 0.03


@pytest.fixture(scope="module")
def big() -> accalib.Observations:
    """The 18 optimal directions repeated 2000 times: one calibration of it takes a while."""
    directions = np.tile(accalib.Plan.optimal18().directions, (2000, 1))
    plan = accalib.Plan.from_directions(directions, name="optimal18 x 2000")
    obs, _ = accalib.simulate(plan, seed=1, stand_error=0.01, noise=1e-5)
    return obs


def long_calibration(obs: accalib.Observations) -> accalib.Calibration:
    return accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, iterations=1000)


@pytest.fixture()
def fast_switching():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-3)
    yield
    sys.setswitchinterval(old)


def test_python_runs_while_a_calibration_computes(big, fast_switching) -> None:
    window: list[float] = []

    def worker() -> None:
        t0 = time.perf_counter()
        long_calibration(big)
        window.extend([t0, time.perf_counter()])

    thread = threading.Thread(target=worker)
    ticks: list[float] = []
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())
    thread.join()
    t0, t1 = window
    duration = t1 - t0
    assert duration > 4 * EDGE_MARGIN_S, f"the calibration took only {duration:.3f} s"
    inside = [t for t in ticks if t0 + EDGE_MARGIN_S < t < t1 - EDGE_MARGIN_S]
    covered = (inside[-1] - inside[0]) / (duration - 2 * EDGE_MARGIN_S) if inside else 0.0
    print(f"calibration {duration:.3f} s; main thread ran {len(inside)} loop turns inside it")
    assert len(inside) > 100, (
        f"the main thread ran only {len(inside)} times during a {duration:.3f} s calibration: "
        "the GIL was not released"
    )
    assert covered > 0.5, f"the main thread ran in only {covered:.0%} of the calibration"


def minimax_batch(obs: accalib.Observations, n: int) -> list[tuple[float, float]]:
    """n minimax calibrations (9 LPs each, about 10 ms), with each call's start and end."""
    spans = []
    for _ in range(n):
        t0 = time.perf_counter()
        accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g, estimator="minimax")
        spans.append((t0, time.perf_counter()))
    return spans


def test_two_threads_calibrate_at_the_same_time(big, fast_switching) -> None:
    """While thread A runs one long calibration, thread B completes many calibrations whose
    start and end both fall inside A's call. With the GIL held during the computation B could
    run only at the edges of A's call (one switch interval and at most one of its own calls at
    each edge), whatever the machine's load."""
    small, _ = accalib.simulate("optimal18", seed=2, stand_error=0.01, noise=1e-5)
    minimax_batch(small, 1)  # warm up
    window: list[float] = []
    b_spans: list[tuple[float, float]] = []
    a_started = threading.Event()
    a_done = threading.Event()

    def thread_a() -> None:
        a_started.set()
        t0 = time.perf_counter()
        long_calibration(big)
        window.extend([t0, time.perf_counter()])
        a_done.set()

    def thread_b() -> None:
        a_started.wait()
        while not a_done.is_set():
            b_spans.extend(minimax_batch(small, 1))

    threads = [threading.Thread(target=thread_a), threading.Thread(target=thread_b)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    t0, t1 = window
    inside = [(s, e) for s, e in b_spans if t0 < s and e < t1]
    one_call = min(e - s for s, e in b_spans)
    print(
        f"thread A: one calibration of {t1 - t0:.3f} s; thread B: {len(inside)} calibrations "
        f"of at least {one_call * 1e3:.1f} ms each inside it"
    )
    assert len(inside) >= 10, (
        f"only {len(inside)} of thread B's calibrations ran inside thread A's: not concurrent"
    )


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores to run concurrently")
def test_two_threads_are_faster_than_one() -> None:
    obs, _ = accalib.simulate("optimal18", seed=2, stand_error=0.01, noise=1e-5)
    n = 20
    minimax_batch(obs, 2)  # warm up
    ratios = []
    for _attempt in range(6):
        t = time.perf_counter()
        minimax_batch(obs, n)
        minimax_batch(obs, n)
        sequential = time.perf_counter() - t

        barrier = threading.Barrier(2)

        def run() -> None:
            barrier.wait()
            minimax_batch(obs, n)

        threads = [threading.Thread(target=run) for _ in range(2)]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        parallel = time.perf_counter() - t
        ratios.append(parallel / sequential)
        if ratios[-1] < 0.85:
            break
    print(f"two threads / one thread doing the same work: {', '.join(f'{r:.2f}' for r in ratios)}")
    # Serialised by the GIL the ratio would be 1.0 or more; concurrent on two free cores about
    # 0.5. Other processes taking the cores away make it larger: then this cannot be shown.
    if min(ratios) >= 0.85:
        load = os.getloadavg()[0]
        if load > 1.2:
            pytest.skip(
                f"machine loaded by other processes (1-min load average {load:.1f} on "
                f"{os.cpu_count()} cores): a speed-up cannot be measured; ratios {ratios}"
            )
    assert min(ratios) < 0.85, f"two threads were not faster than one: ratios {ratios}"
