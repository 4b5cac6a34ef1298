"""Continuous recordings from Python (issue 6): `accalib.segment`, `accalib.calibrate(raw=...)`
and `accalib.simulate_session`.

Simulated sessions of the 18- and six-position plans are segmented and matched (every position
found, every kept segment inside its dwell) and calibrate as accurately as the hand-cut means,
inside the guaranteed intervals; a session in ADC counts calibrates as well as the same session
in m/s²; the `auto` plan recovers a hand-held session of 20-40 random poses; CSV and binary
files give the same segmentation as the arrays they hold; and every rejection says what was
wrong (no rest, too few segments, a missing or doubled position, bad times, a truncated file).
"""

from __future__ import annotations

import re
import sys
import threading
import time

import numpy as np
import pytest

import accalib

# The recipe of the core's recording tests: a rough stand (2e-2 rad per position, g' within
# 1e-4), Gaussian noise of 2e-4 g per sample.
STAND = dict(stand_error=0.02, g_relative_error_bound=1e-4, noise=2e-4, noise_kind="gaussian")
# Per-position means of ~400 samples of 2e-4 g: the mean's noise is well below 3e-5 g.
BUDGET = {"noise": 3e-5}
ADC = {"offset": [20_000.0, -15_000.0, 31_000.0], "counts_per_g": 4096.0, "quantize": False}


def session(plan: str, seed: int, **kwargs):
    options = {**STAND, **kwargs}
    return accalib.simulate_session(plan, seed=seed, **options)


def errors(cal: accalib.Calibration, truth: dict) -> np.ndarray:
    """Absolute errors (3, 3): bias / g', scale error (relative to g'), skew angle (rad)."""
    return np.array(
        [
            np.abs(cal.bias - truth.bias) / truth.g_assumed,
            np.abs(cal.scale_error - truth.scale_error_relative_to_assumed_g),
            np.abs(cal.skew_rad - truth.skew_rad),
        ]
    )


def assert_inside_guaranteed(cal: accalib.Calibration, truth: dict) -> None:
    g = cal.guaranteed
    assert g is not None
    for name, err in [
        ("bias", np.abs(cal.bias - truth.bias)),
        ("scale_error", np.abs(cal.scale_error - truth.scale_error_relative_to_assumed_g)),
        ("skew_rad", np.abs(cal.skew_rad - truth.skew_rad)),
    ]:
        half = np.asarray(g[name])
        identified = np.isfinite(half)
        assert np.all(err[identified] <= half[identified]), (name, err, half)


def raises_input(message: str):
    return pytest.raises(accalib.InputError, match=re.escape(message))


# ---------------------------------------------------------------------------------------------
# Stand sessions: segmented, matched, calibrated.


@pytest.mark.parametrize("plan", ["optimal18", "six"])
@pytest.mark.parametrize("seed", range(6))
def test_stand_sessions_are_segmented_matched_and_calibrated(plan: str, seed: int) -> None:
    times, raw, truth = session(plan, 40 + seed)
    g = truth.g_assumed
    n = len(accalib.Plan.by_name(plan))
    assert raw.shape == (times.shape[0], 3) and truth.dwells.shape == (n, 2)

    seg = accalib.segment(raw, times=times, plan=plan, g=g)
    assert seg.matched and seg.plan == accalib.Plan.by_name(plan)
    assert seg.floor_source == "initial rest", seg.summary()
    assert seg.coverage is not None and len(seg.coverage) == n
    assert all(len(c) >= 1 for c in seg.coverage), seg.coverage
    kept = seg.kept
    assert sorted({s.position for s in kept}) == list(range(1, n + 1)), seg.summary()
    for s in kept:
        start, end = truth.dwells[s.position - 1]
        assert start <= s.start_s < s.end_s <= end, (s, start, end)
        assert s.reason is None and s.samples > 100
    for s in seg.segments:
        assert s.kept == (s.reason is None)
    assert seg.samples == len(times) and seg.threshold > seg.noise_floor > 0
    assert seg.norm_trace.shape[1] == 2 and seg.norm_trace.shape[0] == seg.windows
    np.testing.assert_allclose(np.median(seg.norm_trace[:, 1]), g, rtol=0.05)

    cal = accalib.calibrate(raw=raw, times=times, plan=plan, g=g, budget=BUDGET)
    assert cal.segmentation == seg, "calibrate and segment see the same segments"
    assert cal.plan == plan and cal.g == g and cal.converged
    if plan == "optimal18":  # the plan of a recording unless told otherwise
        assert accalib.calibrate(raw=raw, times=times, g=g, budget=BUDGET) == cal
    hand = accalib.calibrate(truth.hand_cut, plan=plan, g=g, budget=BUDGET)
    e_rec, e_hand = errors(cal, truth), errors(hand, truth)
    identified = np.isfinite(e_rec)
    excess = np.max((e_rec - e_hand)[identified])
    print(f"{plan} seed {seed}: worst error {np.nanmax(e_rec):.2e}, excess over hand-cut {excess:.2e}")
    assert excess < 2e-5
    # The six-position plan leaves second-order stand-error terms (2e-2 rad squared) in the
    # biases and scale errors; the optimal plan does not.
    assert np.nanmax(e_rec) < {"optimal18": 1e-4, "six": 1e-3}[plan]
    assert_inside_guaranteed(cal, truth)


def test_segmentation_objects() -> None:
    times, raw, truth = session("six", 7)
    seg = accalib.segment(raw, times=times)
    assert not seg.matched
    assert seg.plan is None and seg.coverage is None and seg.offset is None and seg.g is None
    assert seg.notes == [] and seg.observations is None
    assert len(seg) == len(seg.segments) >= 6
    assert all(s.position is None for s in seg.segments)
    means = seg.kept_means()
    assert means.shape == (len(seg.kept), 3) and means.dtype == np.float64
    np.testing.assert_array_equal(means, np.array([s.mean for s in seg.kept]))
    s = seg.kept[0]
    assert s.index == 1 and s.mean.shape == (3,) and s.spread.shape == (3,)
    assert re.match(r"Segment\(index=1, [\d.]+-[\d.]+ s, samples=\d+, kept\)", repr(s)), repr(s)
    summary = seg.summary()
    assert summary.startswith(f"{len(times)} samples over ") and "noise floor" in summary
    assert repr(seg) == f"Segmentation({summary})"
    d = seg.to_dict()
    assert d["samples"] == len(times) and len(d["segments"]) == len(seg)
    assert d["segments"][0]["status"] == {"status": "kept"}

    matched = accalib.segment(raw, times=times, plan=accalib.Plan.six(), g=truth.g_assumed)
    assert matched != seg and "matched to plan" in repr(matched)
    obs = matched.observations
    assert obs is not None and len(obs) == 6 and obs.g == matched.g == truth.g_assumed
    by_index = {s.index: s.samples for s in matched.segments}
    expected_counts = [sum(by_index[i] for i in c) for c in matched.coverage]
    assert obs.counts.tolist() == expected_counts
    np.testing.assert_array_equal(matched.offset, np.zeros(3))
    # The observations reproduce the calibration from the recording.
    cal = accalib.calibrate(raw=raw, times=times, plan="six", g=truth.g_assumed)
    again = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert again == cal
    # The attached segmentation is not part of the calibration file.
    assert accalib.Calibration.from_json(cal.to_json()) == cal
    assert accalib.Calibration.from_json(cal.to_json()).segmentation is None
    assert accalib.calibrate(truth.hand_cut, plan="six", g=truth.g_assumed).segmentation is None


def test_rate_instead_of_times_and_detector_options() -> None:
    times, raw, truth = session("six", 8)
    by_rate = accalib.segment(raw, rate_hz=100.0, plan="six", g=truth.g_assumed)
    assert len(by_rate.coverage) == 6
    # A minimum dwell longer than every dwell rejects everything, and says so.
    strict = accalib.segment(raw, times=times, min_dwell_s=60.0)
    assert strict.kept == [] and len(strict.segments) >= 6
    assert all(s.reason.startswith("too short") for s in strict.segments)
    assert "rejected: " in strict.summary() and "too short" in strict.summary()
    with raises_input("no rest at all was found"):
        accalib.calibrate(raw=raw, times=times, plan="six", min_dwell_s=60.0)
    # Option values are validated by the core.
    with raises_input("invalid option `window_s`: must be a positive number, got -1"):
        accalib.segment(raw, times=times, window_s=-1.0)
    with raises_input("invalid option `floor_quantile`: must be between 0 and 1, got 2"):
        accalib.calibrate(raw=raw, times=times, plan="six", floor_quantile=2.0)


# ---------------------------------------------------------------------------------------------
# Raw units.


@pytest.mark.parametrize("seed", range(3))
def test_adc_counts_calibrate_as_well_as_physical_units(seed: int) -> None:
    times, phys, truth = session("optimal18", 300 + seed)
    times_c, counts, truth_c = session("optimal18", 300 + seed, adc=ADC)
    np.testing.assert_array_equal(times, times_c)
    assert truth_c["bias"].tolist() == truth.bias.tolist()
    g, g_true = truth.g_assumed, truth.g_true
    rp = accalib.calibrate(raw=phys, times=times, plan="optimal18", g=g, budget=BUDGET)
    rc = accalib.calibrate(raw=counts, times=times, plan="optimal18", raw_units="auto", budget=BUDGET)
    seg = rc.segmentation
    assert seg is not None and len(seg.coverage) == 18
    assert any(n.startswith("raw units: coarse fit") for n in seg.notes), seg.notes
    scale = rc.g
    assert scale == seg.g and abs(scale / 4096.0 - 1) < 0.05
    assert np.all(np.abs(seg.offset - ADC["offset"]) < 0.05 * 4096.0)
    # Biases in counts: truth = offset + 4096 bias / g; scale factors in counts per g:
    # 4096 (1 + k); skew angles are unit-free.
    bias_counts = np.asarray(ADC["offset"]) + 4096.0 * truth.bias / g_true
    e_bias_c = np.abs(rc.bias - bias_counts) / scale
    e_bias_p = np.abs(rp.bias - truth.bias) / g
    assert np.all(e_bias_c < e_bias_p + 2e-5), (e_bias_c, e_bias_p)
    e_skew_c = np.abs(rc.skew_rad - truth.skew_rad)
    e_skew_p = np.abs(rp.skew_rad - truth.skew_rad)
    assert np.all(e_skew_c < e_skew_p + 2e-5), (e_skew_c, e_skew_p)
    e_sf = np.abs(scale * (1 + rc.scale_error) / (4096.0 * (1 + truth.scale_error)) - 1)
    e_k = np.abs(rp.scale_error - truth.scale_error_relative_to_assumed_g)
    assert np.all(e_sf < e_k + 2e-5), (e_sf, e_k)
    print(f"seed {seed}: counts bias {e_bias_c.max():.1e}, physical {e_bias_p.max():.1e} (of g)")

    # Left at "physical", the readings' norm (thousands of counts, not g) switches to the fit.
    default = accalib.calibrate(raw=counts, times=times, plan="optimal18", budget=BUDGET)
    assert default == rc
    # A nominal offset and scale given by the caller.
    nominal = accalib.calibrate(
        raw=counts, times=times, plan="optimal18", raw_units=(ADC["offset"], 4096.0)
    )
    np.testing.assert_array_equal(nominal.segmentation.offset, ADC["offset"])
    assert nominal.g == 4096.0
    assert np.all(np.abs(nominal.bias - bias_counts) / 4096.0 < 1e-4)


def test_quantized_adc_counts() -> None:
    times, counts, truth = session("six", 11, adc={**ADC, "quantize": True})
    assert np.all(counts == np.round(counts))
    cal = accalib.calibrate(raw=counts.astype(np.int32), times=times, plan="six", raw_units="auto")
    bias_counts = np.asarray(ADC["offset"]) + 4096.0 * truth.bias / truth.g_true
    assert np.all(np.abs(cal.bias - bias_counts) < 2.0), (cal.bias, bias_counts)


def test_segment_resolves_raw_units_as_calibrate_does() -> None:
    times, counts, _ = session("six", 12, adc=ADC)
    auto = accalib.segment(counts, times=times, plan="six", raw_units="auto")
    assert len(auto.coverage) == 6
    # Left at "physical", counts thousands of times g switch to the coarse fit.
    assert accalib.segment(counts, times=times, plan="six") == auto
    assert accalib.calibrate(raw=counts, times=times, plan="six").segmentation == auto
    # Counts with a g' near their norm are taken at their word: the offset of several
    # thousand counts then puts every segment far from the plan's directions.
    with raises_input("position(s) 1, 2, 3, 4, 5, 6 of plan `six` not found in the recording"):
        accalib.segment(counts, times=times, plan="six", raw_units="physical",
                        g=float(np.median(np.linalg.norm(counts, axis=1))))


# ---------------------------------------------------------------------------------------------
# The auto plan: a hand-held session of arbitrary poses.


@pytest.mark.parametrize("seed", range(4))
def test_auto_plan_recovers_a_hand_held_session(seed: int) -> None:
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(20, 41))
    poses = rng.normal(size=(n, 3))
    times, raw, truth = session("optimal18", 600 + seed, poses=poses, stand_error=0.0)
    np.testing.assert_allclose(
        truth.directions, poses / np.linalg.norm(poses, axis=1)[:, None], atol=1e-15
    )
    g = truth.g_assumed
    cal = accalib.calibrate(raw=raw, times=times, plan="auto", g=g, budget=BUDGET)
    seg = cal.segmentation
    assert seg is not None and seg.plan is not None and seg.plan.name == "auto"
    assert len(seg.coverage) == n and len(seg.plan) == n, seg.summary()
    assert [s.position for s in seg.kept] == list(range(1, n + 1))
    # No closed form for the data's own directions: with a budget the minimax estimator.
    assert cal.estimator == "minimax"
    e = errors(cal, truth)
    g_half = cal.guaranteed
    print(
        f"auto, {n} poses: errors bias {e[0].max():.1e} g, scale {e[1].max():.1e}, "
        f"skew {e[2].max():.1e} rad; guaranteed skew {np.max(g_half['skew_rad']):.2e} rad"
    )
    assert e[0].max() < 2e-4 and e[1].max() < 3e-4 and e[2].max() < 3e-4
    assert_inside_guaranteed(cal, truth)
    # The auto plan's guaranteed noise factors, on the refined directions: all nine identified.
    assert seg.factors is not None and len(seg.factors) == 9
    assert all(np.isfinite(v) and 0.0 < v < 100.0 for v in seg.factors.values()), seg.factors
    # segment(plan="auto") gives the same matching (its factors are on the unrefined directions).
    other = accalib.segment(raw, times=times, plan="auto", g=g)
    assert other.segments == seg.segments and other.coverage == seg.coverage
    assert other.factors is not None and abs(other.factors["skew_12"] / seg.factors["skew_12"] - 1) < 0.2


def test_auto_plan_needs_enough_varied_poses() -> None:
    # Only the six faces: the skew angles are not identified from the data's own directions.
    times, raw, truth = session("six", 13)
    with pytest.raises(accalib.InputError, match=r"expected 9, found 6"):
        accalib.calibrate(raw=raw, times=times, plan="auto", g=truth.g_assumed)



def test_auto_plan_of_only_the_six_faces_is_not_identifiable() -> None:
    faces = np.repeat(accalib.Plan.six().directions, 2, axis=0)
    times, raw, truth = session("six", 14, poses=faces, stand_error=0.0)
    with pytest.raises(accalib.IdentifiabilityError, match="do not determine them"):
        accalib.calibrate(raw=raw, times=times, plan="auto", g=truth.g_assumed)


# ---------------------------------------------------------------------------------------------
# Files.


def write_csv(path, times, raw, header="t,ax,ay,az,gx") -> None:
    gyro = np.zeros((len(times), 1))
    np.savetxt(path, np.column_stack([times, raw, gyro]), delimiter=",", header=header,
               comments="", fmt="%.17g")


def test_csv_and_binary_files_give_the_arrays_segmentation(tmp_path) -> None:
    times, raw, truth = session("optimal18", 21)
    g = truth.g_assumed
    memory = accalib.segment(raw, times=times, plan="optimal18", g=g)
    p = tmp_path / "session.csv"
    write_csv(p, times, raw)
    assert accalib.segment(path=p, plan="optimal18", g=g) == memory
    assert accalib.segment(path=str(p), plan="optimal18", g=g) == memory
    # Named columns, and a CSV without a time column at a stated rate.
    q = tmp_path / "named.csv"
    write_csv(q, times, raw, header="clock,x,y,z,gyro")
    named = accalib.segment(path=q, time_column="clock", accel_columns=("x", "y", "z"),
                            plan="optimal18", g=g)
    assert named == memory
    r = tmp_path / "norate.csv"
    np.savetxt(r, raw, delimiter=",", header="a1,a2,a3", comments="", fmt="%.17g")
    by_rate = accalib.segment(path=r, rate_hz=100.0)
    assert by_rate == accalib.segment(raw, rate_hz=100.0)
    cal = accalib.calibrate(path=p, plan="optimal18", g=g, budget=BUDGET)
    assert cal == accalib.calibrate(raw=raw, times=times, plan="optimal18", g=g, budget=BUDGET)
    assert_inside_guaranteed(cal, truth)

    # Binary f32, six channels per frame (gyros first), accelerometers from channel 3.
    frames = np.zeros((len(times), 6), dtype="<f4")
    frames[:, 3:] = raw
    b = tmp_path / "session.f32"
    frames.tofile(b)
    binary = accalib.segment(path=b, binary="f32", channels=6, first_accel=3, rate_hz=100.0,
                             plan="optimal18", g=g)
    assert binary == accalib.segment(raw.astype(np.float32), rate_hz=100.0, plan="optimal18", g=g)
    assert len(binary.coverage) == 18
    # Binary f64 with just the three channels (the defaults).
    d = tmp_path / "session.f64"
    raw.astype("<f8").tofile(d)
    assert accalib.segment(path=d, binary="f64", rate_hz=100.0) == accalib.segment(raw, rate_hz=100.0)
    cal64 = accalib.calibrate(path=d, binary="f64", rate_hz=100.0, plan="optimal18", g=g)
    assert len(cal64.segmentation.coverage) == 18


# ---------------------------------------------------------------------------------------------
# Bad recordings: the class and the message.


def tumbling() -> tuple[np.ndarray, np.ndarray]:
    """A minute of slow continuous tumbling: never still."""
    t = np.arange(6000) * 0.01
    raw = 9.81 * np.column_stack(
        [np.cos(0.7 * t), np.sin(0.7 * t) * np.cos(0.3 * t), np.sin(0.7 * t) * np.sin(0.3 * t)]
    )
    return t, raw


def test_a_recording_with_no_rest_at_all() -> None:
    t, raw = tumbling()
    seg = accalib.segment(raw, times=t)
    assert seg.kept == [], seg.summary()
    with raises_input("no data in the static intervals of the recording; no rest at all was found: ") as info:
        accalib.calibrate(raw=raw, times=t, plan="six", g=9.81)
    assert info.value.variant == "Empty"
    message = str(info.value)
    assert "6000 samples over 60.0 s" in message and "noise floor" in message
    assert "the block must dwell still in each position for at least the minimum dwell" in message
    with raises_input("no rest at all was found"):
        accalib.segment(raw, times=t, plan="optimal18", g=9.81)


def test_too_few_static_segments_say_what_was_found_and_seen() -> None:
    times, raw, truth = session("six", 1)
    keep = times < truth.dwells[3][0]
    with raises_input("static segments found in the recording: expected 6, found 3; too few static segments for the plan; the detector saw: ") as info:
        accalib.calibrate(raw=raw[keep], times=times[keep], plan="six", g=truth.g_assumed)
    assert info.value.variant == "CountMismatch"
    message = str(info.value)
    assert f"{keep.sum()} samples over " in message
    assert "noise floor" in message and "(initial rest)" in message and "3 kept" in message
    # The 18-position plan asks for 18.
    times, raw, truth = session("six", 2)
    with raises_input("expected 18, found 6"):
        accalib.segment(raw, times=times, plan="optimal18", g=truth.g_assumed)


def test_a_missing_position_is_named() -> None:
    # Position 4 (-p2 up) replaced by a pose between three axes that matches no position.
    poses = accalib.Plan.six().directions.copy()
    poses[3] = [1.0, 1.0, 1.0]
    times, raw, truth = session("six", 3, poses=poses, stand_error=0.0)
    seg = accalib.segment(raw, times=times)
    assert len(seg.kept) == 6
    with raises_input("position(s) 4 of plan `six` not found in the recording; the detector saw: ") as info:
        accalib.calibrate(raw=raw, times=times, plan="six", g=truth.g_assumed)
    assert info.value.variant == "BadPosition"


def test_a_doubled_position_is_named() -> None:
    poses = np.vstack([accalib.Plan.six().directions, [[-1.0, 0.0, 0.0]]])
    times, raw, truth = session("six", 4, poses=poses, stand_error=0.0)
    with raises_input("position 2 was recorded twice: segments 2 (") as info:
        accalib.segment(raw, times=times, plan="six", g=truth.g_assumed)
    assert info.value.variant == "BadPosition"
    assert "remove one dwell or use a plan that repeats the position" in str(info.value)
    with raises_input("position 2 was recorded twice"):
        accalib.calibrate(raw=raw, times=times, plan="six", g=truth.g_assumed)


def test_non_monotonic_duplicated_or_mismatched_times() -> None:
    times, raw, _ = session("six", 5)
    backwards = times.copy()
    backwards[[3, 4]] = backwards[[4, 3]]
    with raises_input("the recording:5: time goes backwards (0.04 then 0.03): the time column must increase strictly") as info:
        accalib.segment(raw, times=backwards)
    assert info.value.variant == "Parse"
    duplicated = times.copy()
    duplicated[4] = duplicated[3]
    with raises_input("the recording:5: duplicated time 0.03: the time column must increase strictly"):
        accalib.calibrate(raw=raw, times=duplicated, plan="six")
    with raises_input(f"number of times: expected {len(times)}, found {len(times) - 1}; give one time per reading") as info:
        accalib.segment(raw, times=times[:-1])
    assert info.value.variant == "CountMismatch"
    with raises_input("times must be one-dimensional, shape (N,); got shape (4370, 1)"):
        accalib.segment(raw[:4370], times=times[:4370, None])
    with raises_input("sample 3 of the recording is not a finite number (NaN)"):
        bad = times.copy()
        bad[2] = np.nan
        accalib.segment(raw, times=bad)
    with raises_input("invalid option `rate_hz`: the recording has no times; give the sample rate"):
        accalib.segment(raw)
    with raises_input("invalid option `rate_hz`: the sample rate must be a positive number of Hz, got -100"):
        accalib.segment(raw, rate_hz=-100.0)


def test_files_truncated_or_malformed(tmp_path) -> None:
    times, raw, _ = session("six", 6)
    p = tmp_path / "full.csv"
    write_csv(p, times, raw)
    text = p.read_text()
    truncated = tmp_path / "truncated.csv"
    truncated.write_text(text[: text.rindex(",")])  # the last row loses its last field
    lines = text.count("\n")
    with raises_input(f"{truncated}:{lines}: the row has 4 fields, the header 5: the file is truncated mid-row") as info:
        accalib.segment(path=truncated)
    assert info.value.variant == "Parse"
    with raises_input("the file is truncated mid-row"):
        accalib.calibrate(path=truncated, plan="six")
    with pytest.raises(
        FileNotFoundError, match=re.escape(f"{tmp_path / 'missing.csv'}: cannot open the recording: ")
    ):
        accalib.segment(path=tmp_path / "missing.csv")
    f = tmp_path / "session.f32"
    raw.astype("<f4").tofile(f)
    cut = tmp_path / "cut.f32"
    cut.write_bytes(f.read_bytes()[:-5])
    with raises_input("frames (3 × f32): truncated mid-frame (7 trailing bytes)"):
        accalib.segment(path=cut, binary="f32", rate_hz=100.0)
    nocols = tmp_path / "nocols.csv"
    nocols.write_text("t,x,y,z\n0,0,0,9.8\n")
    with raises_input("no accelerometer columns found"):
        accalib.segment(path=nocols)
    with raises_input("no accelerometer `accel` column `q`; the header has `t,x,y,z`"):
        accalib.segment(path=nocols, accel_columns=["x", "y", "q"])


def test_argument_combinations_that_mean_nothing(tmp_path) -> None:
    times, raw, _ = session("six", 9)
    p = tmp_path / "s.csv"
    write_csv(p, times, raw)
    with raises_input("give the recording either as raw= (an (M, 3) array of readings) or as path="):
        accalib.segment(raw, path=p)
    with raises_input("no recording: give raw= (an (M, 3) array of readings"):
        accalib.segment()
    with raises_input("`times` goes with raw=; a file's times come from its time column"):
        accalib.segment(path=p, times=times)
    with raises_input("`binary` describes a file given by path="):
        accalib.segment(raw, binary="f32", rate_hz=100.0)
    with raises_input("`channels` describes a raw binary file: give binary=\"f32\" or \"f64\" too"):
        accalib.segment(path=p, channels=4)
    with raises_input("a binary recording has no time stamps: give its sample rate, rate_hz= (Hz)"):
        accalib.segment(path=p, binary="f32")
    with raises_input("unknown binary type `int16`; choose f32 (little-endian float32) or f64"):
        accalib.segment(path=p, binary="int16", rate_hz=100.0)
    with raises_input("`time_column` names CSV columns"):
        accalib.segment(path=p, binary="f64", rate_hz=100.0, time_column="t")
    with raises_input("accel_columns must be three columns, names or indices from 0"):
        accalib.segment(path=p, accel_columns="ax")
    with raises_input("accel_columns must be three columns, names or indices from 0"):
        accalib.segment(path=p, accel_columns=["ax", "ay"])
    with raises_input("`raw_units` is used to match the segments to a plan; give plan= too"):
        accalib.segment(raw, times=times, raw_units="auto")
    with raises_input("`g` is used to match the segments to a plan"):
        accalib.segment(raw, times=times, g=9.81)
    with raises_input("unknown raw_units `counts`; raw_units must be \"physical\""):
        accalib.segment(raw, times=times, plan="six", raw_units="counts")
    with raises_input("the offset of raw_units must have shape (3,), one offset per axis; got 2 values"):
        accalib.segment(raw, times=times, plan="six", raw_units=([0.0, 0.0], 1.0))
    with raises_input("the scale of raw_units must be a number"):
        accalib.segment(raw, times=times, plan="six", raw_units=([0.0, 0.0, 0.0], "x"))
    with raises_input("invalid option `raw scale`: the nominal scale must be positive"):
        accalib.segment(raw, times=times, plan="six", raw_units=([0.0, 0.0, 0.0], -1.0))
    with raises_input("unknown plan `seven`"):
        accalib.segment(raw, times=times, plan="seven")
    # calibrate: a recording or readings, and nothing of the other.
    # Without a plan, a recording is taken to follow the optimal 18-position plan.
    with raises_input("static segments found in the recording: expected 18, found 6"):
        accalib.calibrate(raw=raw, times=times)
    with raises_input("give either readings (per-position means, or samples with positions=) or a recording"):
        accalib.calibrate(raw[:6], raw=raw, times=times, plan="six")
    with raises_input("`positions` goes with readings"):
        accalib.calibrate(raw=raw, times=times, plan="six", positions=np.ones(len(raw)))
    with raises_input("`rate_hz` describes a recording; give the recording as raw="):
        accalib.calibrate(raw[:6], plan="six", rate_hz=100.0)
    with raises_input("`min_dwell_s` describes a recording"):
        accalib.calibrate(raw[:6], plan="six", min_dwell_s=1.0)
    with raises_input("`raw_units` describes a recording"):
        accalib.calibrate(raw[:6], plan="six", raw_units="auto")
    with raises_input("readings is None; expected an array of shape (N, 3)"):
        accalib.calibrate()
    with raises_input("raw must have shape (N, 3)"):
        accalib.calibrate(raw=raw[:, :2], times=times, plan="six")
    with raises_input("no data in the recording; it has no samples"):
        accalib.segment(np.empty((0, 3)), rate_hz=100.0)


def test_simulate_session_options() -> None:
    times, raw, truth = accalib.simulate_session("six", seed=1)
    again = accalib.simulate_session("six", seed=1)
    np.testing.assert_array_equal(raw, again[1])
    assert not np.array_equal(raw, accalib.simulate_session("six", seed=2)[1])
    assert np.all(np.diff(times) > 0) and raw.dtype == np.float64
    assert truth.directions.shape == (6, 3) and truth.hand_cut.shape == (6, 3)
    # A slower rate and longer dwells give fewer, longer samples.
    t2, _, truth2 = accalib.simulate_session("six", seed=1, rate_hz=50.0, dwell_s=8.0,
                                             dwell_jitter_s=0.0, move_s=1.0, initial_rest_s=0.0)
    np.testing.assert_allclose(np.diff(truth2["dwells"], axis=1)[1:, 0], 8.0, atol=0.021)
    assert np.all(np.diff(t2) > 0.0199)
    with raises_input("invalid option `rate_hz`: must be positive, got 0"):
        accalib.simulate_session("six", seed=1, rate_hz=0.0)
    with raises_input("invalid option `settle_s`: must be a positive number of seconds, got 0"):
        accalib.simulate_session("six", seed=1, settle_s=0.0)
    with raises_input("invalid option `initial_rest_s`: must be a number >= 0, got inf"):
        accalib.simulate_session("six", seed=1, initial_rest_s=float("inf"))
    with raises_input("the session would hold about 1.390e9 samples, more than 20000000"):
        accalib.simulate_session("optimal18", seed=1, rate_hz=1e7)
    with raises_input("poses[1] = [0.0, 0.0, 0.0] is not a direction"):
        accalib.simulate_session("six", seed=1, poses=[[1, 0, 0], [0, 0, 0]])
    with raises_input("adc: missing field `quantize`"):
        accalib.simulate_session("six", seed=1, adc={"offset": [0, 0, 0], "counts_per_g": 1000.0})
    with raises_input("invalid option `stand_error`"):
        accalib.simulate_session("six", seed=1, stand_error=-1.0)


def test_segment_releases_the_gil() -> None:
    """While a long recording is segmented in a worker thread, the main thread keeps running
    Python (it could not if the GIL were held during the detection)."""
    times, raw, _ = session("optimal18", 31)
    long = np.tile(raw, (640, 1))  # about 8 million samples, 0.2-0.5 s
    window: list[float] = []

    def worker() -> None:
        t0 = time.perf_counter()
        accalib.segment(long, rate_hz=100.0)
        window.extend([t0, time.perf_counter()])

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-3)
    try:
        thread = threading.Thread(target=worker)
        ticks: list[float] = []
        thread.start()
        while thread.is_alive():
            ticks.append(time.perf_counter())
        thread.join()
    finally:
        sys.setswitchinterval(old)
    t0, t1 = window
    margin = 0.03
    inside = [t for t in ticks if t0 + margin < t < t1 - margin]
    print(f"segment of {len(long)} samples: {t1 - t0:.3f} s; main thread ran {len(inside)} turns")
    assert t1 - t0 > 4 * margin, f"segmentation took only {t1 - t0:.3f} s"
    assert len(inside) > 100, "the GIL was not released during the detection"
