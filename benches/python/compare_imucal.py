"""accalib against imucal's FerrarisCalibration, side by side, from Python, in one run.

imucal (https://pypi.org/project/imucal/) is the Python tool users have today: the Ferraris
six-position method (Ferraris et al. 1995) takes the mean readings of six static positions
(each axis up and down) and reads bias, scale and misalignment straight off them, so every
orientation error of the stand goes into the misalignment. accalib uses only the norm of each
mean reading (plus the rough directions), so the stand's orientation error enters to second
order.

What this script does:

1. Simulates, with accalib, the same block on the six-position plan (samples per position at
   100 Hz) and on the optimal 18-position plan, on an exact stand and on a rough stand
   (stand error 1° per position: rotation-vector components uniform in ±0.01745 rad), with a
   small uniform noise.
2. Feeds imucal's FerrarisCalibration the six static regions of the six-position data (x_p =
   position 1 = +p1 up, x_a = position 2, ...). It also needs gyroscope regions: those are
   synthesised trivially (gyro at rest in the static regions, a clean -360° turn about each
   axis in the rotation regions); they do not affect its accelerometer result.
3. Compares each method's bias, scale-error and skew-angle errors against the exact truth, and
   the two six-position results against each other on the exact stand.
4. Times one calibration of each, in the same process, with the same data.

Run it with `bash benches/python/run.sh` (creates benches/.venv-bench with imucal, numpy,
pandas and accalib built from this tree; imucal is never a dependency of accalib).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import accalib

try:
    import imucal
    from imucal import FerrarisCalibration, FerrarisSignalRegions
except ImportError:  # pragma: no cover - the runner installs it
    sys.exit("imucal is not installed: run `bash benches/python/run.sh`")

FS_HZ = 100.0
SAMPLES = 100  # per static position: 1 s at 100 Hz
NOISE_G = 1e-5  # uniform per-sample noise bound per axis, in g
ONE_DEGREE_RAD = 0.01745
G = 9.81
FERRARIS_ORDER = ("x_p", "x_a", "y_p", "y_a", "z_p", "z_a")  # = accalib's Plan.six() order


@dataclass
class Params:
    bias: np.ndarray
    scale_error: np.ndarray
    skew_rad: np.ndarray  # NaN where not identified


def ferraris_regions(obs: accalib.Observations) -> FerrarisSignalRegions:
    """imucal's input from accalib's six-position samples, with trivial gyro regions."""
    acc = {
        name: obs.samples[obs.sample_positions == k]
        for k, name in enumerate(FERRARIS_ORDER, start=1)
    }
    rest = np.zeros((SAMPLES, 3))
    turns = {}
    for axis, name in enumerate("xyz"):
        gyr = np.zeros((SAMPLES, 3))
        gyr[:, axis] = -360.0 * FS_HZ / SAMPLES  # deg/s: one clockwise turn in SAMPLES samples
        turns[name] = gyr
    return FerrarisSignalRegions(
        **{f"acc_{n}": acc[n] for n in FERRARIS_ORDER},
        **{f"gyr_{n}": rest for n in FERRARIS_ORDER},
        acc_x_rot=acc["x_p"],
        acc_y_rot=acc["y_p"],
        acc_z_rot=acc["z_p"],
        gyr_x_rot=turns["x"],
        gyr_y_rot=turns["y"],
        gyr_z_rot=turns["z"],
    )


def imucal_calibrate(regions: FerrarisSignalRegions, g: float):
    return FerrarisCalibration(grav=g).compute(regions, FS_HZ, "m/s^2", "deg/s")


def imucal_params(info) -> Params:
    """imucal's model is raw = K_a R_a f + b_a, R_a with unit rows (the sensitive axes)."""
    r = info.R_a / np.linalg.norm(info.R_a, axis=1, keepdims=True)
    pairs = [(0, 1), (0, 2), (1, 2)]
    # accalib's sign (docs/method.md 1.2): the angle between axes i and j is 90° + phi_ij.
    skew = np.array([-np.arcsin(r[i] @ r[j]) for i, j in pairs])
    return Params(np.asarray(info.b_a, float), np.diag(info.K_a) - 1.0, skew)


def accalib_params(cal: accalib.Calibration) -> Params:
    return Params(cal.bias, cal.scale_error, cal.skew_rad)


def errors(p: Params, truth: accalib.Truth) -> dict[str, float]:
    def worst(a: np.ndarray, b: np.ndarray) -> float:
        d = np.abs(np.asarray(a) - np.asarray(b))
        return float(np.nan) if np.isnan(d).all() else float(np.nanmax(d))

    return {
        "bias": worst(p.bias, truth.bias),
        "scale_error": worst(p.scale_error, truth.scale_error_relative_to_assumed_g),
        "skew_rad": worst(p.skew_rad, truth.skew_rad),
    }


def simulate_pair(seed: int, stand_error: float):
    """The same block on the six-position and on the 18-position plan."""
    six, truth = accalib.simulate(
        "six", seed=seed, stand_error=stand_error, noise=NOISE_G, samples=SAMPLES, g=G
    )
    block = truth.block
    opt, truth18 = accalib.simulate(
        "optimal18",
        seed=seed + 10_000,
        stand_error=stand_error,
        noise=NOISE_G,
        samples=SAMPLES,
        g=G,
        block={"x": block["x"], "bias": block["bias"], "pendulosity": block["pendulosity"]},
    )
    assert np.allclose(truth18.skew_rad, truth.skew_rad, rtol=0, atol=0)
    return six, opt, truth


def per_call_seconds(fn: Callable[[], object], min_time: float = 0.5, repeats: int = 5) -> float:
    """Median over `repeats` of the mean time per call in a loop of at least `min_time` s."""
    fn()
    n = 1
    while True:
        t = time.perf_counter()
        for _ in range(n):
            fn()
        dt = time.perf_counter() - t
        if dt >= min_time / repeats:
            break
        n *= 2
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t) / n)
    return statistics.median(samples)


def side_by_side(
    calls: dict[str, Callable[[], object]], min_time: float = 0.1, rounds: int = 7
) -> tuple[dict[str, float], dict[str, float]]:
    """Per call, the median and the fastest of `rounds` loops of each function, the loops of
    all the functions interleaved round by round (a change of the machine's load hits them
    alike)."""
    loops = {}
    for what, fn in calls.items():
        fn()
        n = 1
        while True:
            t = time.perf_counter()
            for _ in range(n):
                fn()
            if time.perf_counter() - t >= min_time:
                break
            n *= 2
        loops[what] = n
    seen: dict[str, list[float]] = {what: [] for what in calls}
    for _ in range(rounds):
        for what, fn in calls.items():
            n = loops[what]
            t = time.perf_counter()
            for _ in range(n):
                fn()
            seen[what].append((time.perf_counter() - t) / n)
    return (
        {w: statistics.median(v) for w, v in seen.items()},
        {w: min(v) for w, v in seen.items()},
    )


def fmt(x: float) -> str:
    return "n/a (not identified)" if np.isnan(x) else f"{x:.2e}"


def fmt_time(s: float) -> str:
    return f"{s * 1e6:.1f} µs" if s < 1e-3 else f"{s * 1e3:.2f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=20, help="seeds per stand (default 20)")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args()

    stands = {"exact": 0.0, "rough (1°)": ONE_DEGREE_RAD}
    methods = (
        "imucal Ferraris, 6 positions",
        "accalib, 6 positions",
        "accalib, 6 positions, stand budget ν̄",
        "accalib, 18 positions",
    )
    worst: dict[str, dict[str, dict[str, float]]] = {}
    agreement = {"bias": 0.0, "scale_error": 0.0}
    for stand, nu in stands.items():
        worst[stand] = {m: {"bias": 0.0, "scale_error": 0.0, "skew_rad": 0.0} for m in methods}
        for t in range(args.trials):
            six, opt, truth = simulate_pair(1000 * t + 1, nu)
            results = {
                methods[0]: imucal_params(imucal_calibrate(ferraris_regions(six), six.g)),
                methods[1]: accalib_params(
                    accalib.calibrate(six.samples, positions=six.sample_positions, plan="six", g=six.g)
                ),
                # The stand's error budget given (exact stand: ν̄ = 1e-6 rad, a precision cube;
                # rough: 1°): the vector measurement carries what the directions can
                # (docs/method.md 4.11-4.13), noise from the samples.
                methods[2]: accalib_params(
                    accalib.calibrate(
                        six.samples,
                        positions=six.sample_positions,
                        plan="six",
                        g=six.g,
                        budget=accalib.Budget(
                            prior_bound=0.02,
                            bias_bound=0.02,
                            stand_error=max(nu, 1e-6),
                            g_error=1e-4,
                        ),
                    )
                ),
                methods[3]: accalib_params(
                    accalib.calibrate(
                        opt.samples, positions=opt.sample_positions, plan="optimal18", g=opt.g
                    )
                ),
            }
            for m, p in results.items():
                for k, v in errors(p, truth).items():
                    prev = worst[stand][m][k]
                    worst[stand][m][k] = v if np.isnan(prev) or np.isnan(v) else max(prev, v)
            if nu == 0.0:
                a, b = results[methods[0]], results[methods[1]]
                agreement["bias"] = max(agreement["bias"], float(np.abs(a.bias - b.bias).max()))
                agreement["scale_error"] = max(
                    agreement["scale_error"], float(np.abs(a.scale_error - b.scale_error).max())
                )

    # Timing: one calibration of the same data by each, in this process.
    six, opt, _ = simulate_pair(7, ONE_DEGREE_RAD)
    regions = ferraris_regions(six)
    plan6, plan18 = accalib.Plan.six(), accalib.Plan.optimal18()
    # The arrays taken out of the simulated sessions once, as imucal's regions are built once:
    # `Observations.samples` and `.sample_positions` copy into new arrays at every access.
    s6, p6, r6 = six.samples, six.sample_positions, six.readings
    s18, p18, r18 = opt.samples, opt.sample_positions, opt.readings
    calls = {
        "imucal FerrarisCalibration.compute (6 positions × 100 samples + gyro regions)": (
            lambda: imucal_calibrate(regions, six.g)
        ),
        "accalib.calibrate, 6 positions × 100 raw samples": (
            lambda: accalib.calibrate(s6, positions=p6, plan=plan6, g=six.g)
        ),
        "accalib.calibrate, 6 per-position means": (
            lambda: accalib.calibrate(r6, plan=plan6, g=six.g)
        ),
        "accalib.calibrate, 18 positions × 100 raw samples": (
            lambda: accalib.calibrate(s18, positions=p18, plan=plan18, g=opt.g)
        ),
        "accalib.calibrate, 18 per-position means": (
            lambda: accalib.calibrate(r18, plan=plan18, g=opt.g)
        ),
    }
    timings, fastest = side_by_side(calls)
    # Python call overhead against the Rust bench `calibrate/optimal18_to_convergence_*`:
    # the same observations (Simulation::rough_stand(optimal18, 1), uniform noise 1e-5, one
    # sample per position) calibrated from Python.
    bench_obs, _ = accalib.simulate(
        "optimal18", seed=1, stand_error=2e-2, g_relative_error_bound=1e-4, noise=1e-5
    )
    overhead = {
        "calibrate/optimal18_to_convergence (18 means, closed, default options)": per_call_seconds(
            lambda: accalib.calibrate(bench_obs.readings, plan=plan18, g=bench_obs.g)
        ),
        "calibrate/optimal18_paper_2_iterations": per_call_seconds(
            lambda: accalib.calibrate(bench_obs.readings, plan=plan18, g=bench_obs.g, iterations=2)
        ),
        "run/optimal18_with_guaranteed_intervals_and_check (budget noise 1.1e-5)": per_call_seconds(
            lambda: accalib.calibrate(
                bench_obs.readings, plan=plan18, g=bench_obs.g, budget={"noise": 1.1e-5}
            )
        ),
    }
    iterations = accalib.calibrate(bench_obs.readings, plan=plan18, g=bench_obs.g).iterations

    imucal_t = timings[next(iter(timings))]
    imucal_fast = fastest[next(iter(fastest))]
    print(f"# accalib {accalib.__version__} vs imucal {imucal.__version__}")
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}, "
        f"{args.trials} trials per stand, {SAMPLES} samples per position, noise ±{NOISE_G:g} g"
    )
    print()
    print("## Worst error against the truth over all trials and axes")
    print()
    print("| stand | method | bias (m/s²) | scale error | skew angle (rad) |")
    print("|---|---|---|---|---|")
    for stand in stands:
        for m in methods:
            e = worst[stand][m]
            print(f"| {stand} | {m} | {fmt(e['bias'])} | {fmt(e['scale_error'])} | {fmt(e['skew_rad'])} |")
    print()
    print(
        "Exact stand, the two six-position results against each other (same data): "
        f"bias {agreement['bias']:.2e} m/s², scale error {agreement['scale_error']:.2e} "
        f"(noise of a position mean: ±{NOISE_G * G:.1e} m/s² per sample, "
        f"σ ≈ {NOISE_G * G / np.sqrt(3) / np.sqrt(SAMPLES):.1e} m/s² for the mean)"
    )
    exact = worst["exact"]
    print()
    print(
        "Exact stand, accalib with the stand budget against imucal's Ferraris (worst errors, "
        "accalib / imucal; goal ≤ 2): "
        + ", ".join(
            f"{k} {exact[methods[2]][k] / exact[methods[0]][k]:.2f}"
            for k in ("bias", "scale_error", "skew_rad")
        )
    )
    rough = worst["rough (1°)"]
    skew_ratio = rough[methods[0]]["skew_rad"] / rough[methods[3]]["skew_rad"]
    print()
    print(
        f"Rough stand: imucal's six-position skew error / accalib's 18-position skew error = "
        f"{skew_ratio:.0f}× (goal ≥ 100×)"
    )
    print()
    print("## Time per calibration (7 rounds of loops, the calls interleaved, same process)")
    print()
    print("| what | per call, median | imucal / this | per call, fastest loop | imucal / this |")
    print("|---|---|---|---|---|")
    for what, s in timings.items():
        f = fastest[what]
        print(
            f"| {what} | {fmt_time(s)} | {imucal_t / s:.1f}× | {fmt_time(f)} | {imucal_fast / f:.1f}× |"
        )
    print()
    print(f"## Python call overhead (the Rust bench's data; {iterations} iterations to converge)")
    print()
    print("| Rust criterion bench | from Python, per call |")
    print("|---|---|")
    for what, s in overhead.items():
        print(f"| {what} | {fmt_time(s)} |")

    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                {
                    "worst_errors": worst,
                    "six_position_agreement_exact_stand": agreement,
                    "rough_stand_skew_ratio_imucal_over_accalib18": skew_ratio,
                    "seconds_per_call": timings,
                    "seconds_per_call_fastest": fastest,
                    "python_overhead_seconds_per_call": overhead,
                },
                f,
                indent=2,
                default=float,
            )


if __name__ == "__main__":
    main()
