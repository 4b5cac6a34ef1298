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
    recording, truth = accalib.simulate_session(plan, seed=seed, **options)
    return recording.times, recording.accel, truth


def errors(cal: accalib.Calibration, truth: accalib.Truth) -> np.ndarray:
    """Absolute errors (3, 3): bias / g', scale error (relative to g'), skew angle (rad)."""
    return np.array(
        [
            np.abs(cal.bias - truth.bias) / truth.g_assumed,
            np.abs(cal.scale_error - truth.scale_error_relative_to_assumed_g),
            np.abs(cal.skew_rad - truth.skew_rad),
        ]
    )


def assert_inside_guaranteed(cal: accalib.Calibration, truth: accalib.Truth) -> None:
    g = cal.guaranteed
    assert g is not None
    for name, err in [
        ("bias", np.abs(cal.bias - truth.bias)),
        ("scale_error", np.abs(cal.scale_error - truth.scale_error_relative_to_assumed_g)),
        ("skew_rad", np.abs(cal.skew_rad - truth.skew_rad)),
    ]:
        half = np.asarray(getattr(g, name))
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

    seg = accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan=plan, g=g)
    assert (seg.matching is not None) and seg.matching.plan == accalib.Plan.by_name(plan)
    assert seg.detection.floor_source == "initial rest", seg.summary()
    assert seg.matching.coverage is not None and len(seg.matching.coverage) == n
    assert all(len(c) >= 1 for c in seg.matching.coverage), seg.matching.coverage
    kept = seg.detection.kept
    assert sorted({s.position for s in kept}) == list(range(1, n + 1)), seg.summary()
    for s in kept:
        start, end = truth.dwells[s.position - 1]
        assert start <= s.start_s < s.end_s <= end, (s, start, end)
        assert s.reason is None and s.samples > 100
    for s in seg.detection.segments:
        assert s.kept == (s.reason is None)
    assert seg.detection.samples == len(times) and seg.detection.threshold > seg.detection.noise_floor > 0
    assert seg.detection.norm_trace.shape[1] == 2 and seg.detection.norm_trace.shape[0] == seg.detection.windows
    np.testing.assert_allclose(np.median(seg.detection.norm_trace[:, 1]), g, rtol=0.05)

    cal = accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan=plan, g=g, budget=BUDGET)
    assert cal.segmentation == seg, "calibrate and segment see the same segments"
    assert cal.plan == plan and cal.g == g and cal.converged
    if plan == "optimal18":  # the plan of a recording unless told otherwise
        assert accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), g=g, budget=BUDGET) == cal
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
    seg = accalib.segment(accalib.Recording.from_arrays(raw, times=times))
    assert not (seg.matching is not None)
    assert seg.matching is None
    assert len(seg.detection) == len(seg.detection.segments) >= 6
    assert all(s.position is None for s in seg.detection.segments)
    means = seg.detection.kept_means()
    assert means.shape == (len(seg.detection.kept), 3) and means.dtype == np.float64
    np.testing.assert_array_equal(means, np.array([s.mean for s in seg.detection.kept]))
    s = seg.detection.kept[0]
    assert s.index == 1 and s.mean.shape == (3,) and s.spread.shape == (3,)
    assert re.match(r"Segment\(index=1, [\d.]+-[\d.]+ s, samples=\d+, kept\)", repr(s)), repr(s)
    summary = seg.summary()
    assert summary.startswith(f"{len(times)} samples over ") and "noise floor" in summary
    assert repr(seg) == f"Segmentation({summary})"
    d = seg.detection.to_dict()
    assert d["samples"] == len(times) and len(d["segments"]) == len(seg.detection)
    assert d["segments"][0]["status"] == {"status": "kept"}
    assert seg.to_dict()["matching"] is None and seg.to_dict()["detection"]["samples"] == len(times)
    assert repr(seg.detection) == f"Detection({summary})"

    matched = accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan=accalib.Plan.six(), g=truth.g_assumed)
    assert matched != seg and "matched to plan" in repr(matched)
    assert matched.matching.plan == accalib.Plan.six() and matched.to_dict()["matching"]["plan"] == "six"
    assert repr(matched.matching).startswith('Matching(plan="six", 6 positions, g=')
    obs = matched.matching.observations
    assert obs is not None and len(obs) == 6 and obs.g == matched.matching.g == truth.g_assumed
    by_index = {s.index: s.samples for s in matched.detection.segments}
    expected_counts = [sum(by_index[i] for i in c) for c in matched.matching.coverage]
    assert obs.counts.tolist() == expected_counts
    np.testing.assert_array_equal(matched.matching.offset, np.zeros(3))
    # The observations reproduce the calibration from the recording.
    cal = accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", g=truth.g_assumed)
    again = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    assert again == cal
    # The attached segmentation is not part of the calibration file.
    assert accalib.Calibration.from_json(cal.to_json()) == cal
    assert accalib.Calibration.from_json(cal.to_json()).segmentation is None
    assert accalib.calibrate(truth.hand_cut, plan="six", g=truth.g_assumed).segmentation is None


def test_rate_instead_of_times_and_detector_options() -> None:
    times, raw, truth = session("six", 8)
    by_rate = accalib.segment(accalib.Recording.from_arrays(raw, rate_hz=100.0), plan="six", g=truth.g_assumed)
    assert len(by_rate.matching.coverage) == 6
    # A minimum dwell longer than every dwell rejects everything, and says so.
    strict = accalib.segment(accalib.Recording.from_arrays(raw, times=times), options=accalib.SegmentOptions(min_dwell_s=60.0))
    assert strict.detection.kept == [] and len(strict.detection.segments) >= 6
    assert all(s.reason.startswith("too short") for s in strict.detection.segments)
    assert "rejected: " in strict.summary() and "too short" in strict.summary()
    with raises_input("no rest at all was found"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", options=accalib.SegmentOptions(min_dwell_s=60.0))
    # Option values are validated by the core.
    with raises_input("invalid option `window_s`: must be a positive number, got -1"):
        accalib.segment(accalib.Recording.from_arrays(raw, times=times), options=accalib.SegmentOptions(window_s=-1.0))
    with raises_input("invalid option `floor_quantile`: must be between 0 and 1, got 2"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", options=accalib.SegmentOptions(floor_quantile=2.0))


# ---------------------------------------------------------------------------------------------
# Raw units.


@pytest.mark.parametrize("seed", range(3))
def test_adc_counts_calibrate_as_well_as_physical_units(seed: int) -> None:
    times, phys, truth = session("optimal18", 300 + seed)
    times_c, counts, truth_c = session("optimal18", 300 + seed, adc=ADC)
    np.testing.assert_array_equal(times, times_c)
    assert truth_c.bias.tolist() == truth.bias.tolist()
    g, g_true = truth.g_assumed, truth.g_true
    rp = accalib.calibrate_recording(accalib.Recording.from_arrays(phys, times=times), plan="optimal18", g=g, budget=BUDGET)
    rc = accalib.calibrate_recording(accalib.Recording.from_arrays(counts, times=times, raw_units="auto"), plan="optimal18", budget=BUDGET)
    seg = rc.segmentation
    assert seg is not None and len(seg.matching.coverage) == 18
    assert any(n.startswith("raw units: coarse fit") for n in seg.matching.notes), seg.matching.notes
    scale = rc.g
    assert scale == seg.matching.g and abs(scale / 4096.0 - 1) < 0.05
    assert np.all(np.abs(seg.matching.offset - ADC["offset"]) < 0.05 * 4096.0)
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
    default = accalib.calibrate_recording(accalib.Recording.from_arrays(counts, times=times), plan="optimal18", budget=BUDGET)
    assert default == rc
    # A nominal offset and scale given by the caller.
    nominal = accalib.calibrate_recording(accalib.Recording.from_arrays(counts, times=times, raw_units=(ADC["offset"], 4096.0)), plan="optimal18")
    np.testing.assert_array_equal(nominal.segmentation.matching.offset, ADC["offset"])
    assert nominal.g == 4096.0
    assert np.all(np.abs(nominal.bias - bias_counts) / 4096.0 < 1e-4)


def test_quantized_adc_counts() -> None:
    times, counts, truth = session("six", 11, adc={**ADC, "quantize": True})
    assert np.all(counts == np.round(counts))
    cal = accalib.calibrate_recording(accalib.Recording.from_arrays(counts.astype(np.int32), times=times, raw_units="auto"), plan="six")
    bias_counts = np.asarray(ADC["offset"]) + 4096.0 * truth.bias / truth.g_true
    assert np.all(np.abs(cal.bias - bias_counts) < 2.0), (cal.bias, bias_counts)


def test_segment_resolves_raw_units_as_calibrate_does() -> None:
    times, counts, _ = session("six", 12, adc=ADC)
    auto = accalib.segment(accalib.Recording.from_arrays(counts, times=times, raw_units="auto"), plan="six")
    assert len(auto.matching.coverage) == 6
    # Left at "physical", counts thousands of times g switch to the coarse fit.
    assert accalib.segment(accalib.Recording.from_arrays(counts, times=times), plan="six") == auto
    assert accalib.calibrate_recording(accalib.Recording.from_arrays(counts, times=times), plan="six").segmentation == auto
    # Counts with a g' near their norm are taken at their word: the offset of several
    # thousand counts then puts every segment far from the plan's directions.
    with raises_input("position(s) 1, 2, 3, 4, 5, 6 of plan `six` not found in the recording"):
        accalib.segment(accalib.Recording.from_arrays(counts, times=times, raw_units="physical"), plan="six", g=float(np.median(np.linalg.norm(counts, axis=1))))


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
    cal = accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="auto", g=g, budget=BUDGET)
    seg = cal.segmentation
    assert seg is not None and seg.matching.plan is not None and seg.matching.plan.name == "auto"
    assert len(seg.matching.coverage) == n and len(seg.matching.plan) == n, seg.summary()
    assert [s.position for s in seg.detection.kept] == list(range(1, n + 1))
    # The point estimate is the default; no closed form for the data's own directions, so the
    # guaranteed set is bounded through the minimax estimator (docs/method.md 4.14).
    assert cal.estimator == "regularised-least-squares"
    assert cal.guaranteed is not None and cal.guaranteed.bounding_estimator == "minimax"
    e = errors(cal, truth)
    g_half = cal.guaranteed
    print(
        f"auto, {n} poses: errors bias {e[0].max():.1e} g, scale {e[1].max():.1e}, "
        f"skew {e[2].max():.1e} rad; guaranteed skew {np.max(g_half.skew_rad):.2e} rad"
    )
    assert e[0].max() < 2e-4 and e[1].max() < 3e-4 and e[2].max() < 3e-4
    assert_inside_guaranteed(cal, truth)
    # The auto plan's guaranteed noise factors, on the refined directions: all nine identified.
    assert seg.matching.factors is not None and len(seg.matching.factors) == 9
    assert all(np.isfinite(v) and 0.0 < v < 100.0 for v in seg.matching.factors.values()), seg.matching.factors
    # segment(plan="auto") gives the same matching (its factors are on the unrefined directions).
    other = accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="auto", g=g)
    assert other.detection.segments == seg.detection.segments and other.matching.coverage == seg.matching.coverage
    assert other.matching.factors is not None and abs(other.matching.factors["skew_12"] / seg.matching.factors["skew_12"] - 1) < 0.2


def test_auto_plan_needs_enough_varied_poses() -> None:
    # Only the six faces: the skew angles are not identified from the data's own directions.
    times, raw, truth = session("six", 13)
    with pytest.raises(accalib.InputError, match=r"expected 9, found 6"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="auto", g=truth.g_assumed)



def test_auto_plan_of_only_the_six_faces_is_not_identifiable() -> None:
    faces = np.repeat(accalib.Plan.six().directions, 2, axis=0)
    times, raw, truth = session("six", 14, poses=faces, stand_error=0.0)
    with pytest.raises(accalib.IdentifiabilityError, match="do not determine them"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="auto", g=truth.g_assumed)


# ---------------------------------------------------------------------------------------------
# Files.


def write_csv(path, times, raw, header="t,ax,ay,az,gx") -> None:
    gyro = np.zeros((len(times), 1))
    np.savetxt(path, np.column_stack([times, raw, gyro]), delimiter=",", header=header,
               comments="", fmt="%.17g")


def test_csv_and_binary_files_give_the_arrays_segmentation(tmp_path) -> None:
    times, raw, truth = session("optimal18", 21)
    g = truth.g_assumed
    memory = accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="optimal18", g=g)
    p = tmp_path / "session.csv"
    write_csv(p, times, raw)
    assert accalib.segment(accalib.Recording.read(p), plan="optimal18", g=g) == memory
    assert accalib.segment(accalib.Recording.read(str(p)), plan="optimal18", g=g) == memory
    # Named columns, and a CSV without a time column at a stated rate.
    q = tmp_path / "named.csv"
    write_csv(q, times, raw, header="clock,x,y,z,gyro")
    named = accalib.segment(accalib.Recording.read(q, time_column="clock", accel_columns=("x", "y", "z")), plan="optimal18", g=g)
    assert named == memory
    r = tmp_path / "norate.csv"
    np.savetxt(r, raw, delimiter=",", header="a1,a2,a3", comments="", fmt="%.17g")
    by_rate = accalib.segment(accalib.Recording.read(r, rate_hz=100.0))
    assert by_rate == accalib.segment(accalib.Recording.from_arrays(raw, rate_hz=100.0))
    cal = accalib.calibrate_recording(accalib.Recording.read(p), plan="optimal18", g=g, budget=BUDGET)
    assert cal == accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="optimal18", g=g, budget=BUDGET)
    assert_inside_guaranteed(cal, truth)

    # Binary f32, six channels per frame (gyros first), accelerometers from channel 3.
    frames = np.zeros((len(times), 6), dtype="<f4")
    frames[:, 3:] = raw
    b = tmp_path / "session.f32"
    frames.tofile(b)
    binary = accalib.segment(accalib.Recording.read(b, binary="f32", channels=6, first_accel=3, rate_hz=100.0), plan="optimal18", g=g)
    assert binary == accalib.segment(accalib.Recording.from_arrays(raw.astype(np.float32), rate_hz=100.0), plan="optimal18", g=g)
    assert len(binary.matching.coverage) == 18
    # The extension alone says binary (as on the command line; it was read as CSV before).
    by_ext = accalib.Recording.read(b, channels=6, first_accel=3, rate_hz=100.0)
    np.testing.assert_array_equal(by_ext.accel, raw.astype(np.float32))
    assert accalib.segment(by_ext, plan="optimal18", g=g) == binary
    # The gyro triad of the frames is kept beside the accelerometer.
    frames[:, :3] = 0.01
    frames.tofile(b)
    both = accalib.Recording.read(b, channels=6, accel_columns=[3, 4, 5], gyro_columns=[0, 1, 2], rate_hz=100.0)
    assert both.kinds == {"accel": "accelerometer", "gyro": "gyro"}
    np.testing.assert_allclose(both.gyro, 0.01, rtol=1e-6)
    np.testing.assert_array_equal(both.accel, by_ext.accel)
    # Frames of up to 4096 values, as the core allows (Python capped them at 1024 before).
    wide = np.zeros((len(times), 2000), dtype="<f4")
    wide[:, 1990:1993] = raw
    w = tmp_path / "wide.f32"
    wide.tofile(w)
    wide_rec = accalib.Recording.read(w, channels=2000, first_accel=1990, rate_hz=100.0)
    np.testing.assert_array_equal(wide_rec.accel, by_ext.accel)
    # A path is read with the default reader options.
    assert accalib.segment(str(p), plan="optimal18", g=g) == memory
    # ... streamed by the core's reader (never held whole), with the same result as in memory.
    assert accalib.calibrate_recording(p, plan="optimal18", g=g) == accalib.calibrate_recording(
        accalib.Recording.read(p), plan="optimal18", g=g
    )
    with pytest.raises(accalib.InputError, match="no accelerometer `imu2`; its accelerometers are"):
        accalib.segment(str(p), plan="optimal18", g=g, sensor="imu2")
    # Binary f64 with just the three channels (the defaults).
    d = tmp_path / "session.f64"
    raw.astype("<f8").tofile(d)
    assert accalib.segment(accalib.Recording.read(d, binary="f64", rate_hz=100.0)) == accalib.segment(accalib.Recording.from_arrays(raw, rate_hz=100.0))
    cal64 = accalib.calibrate_recording(accalib.Recording.read(d, binary="f64", rate_hz=100.0), plan="optimal18", g=g)
    assert len(cal64.segmentation.matching.coverage) == 18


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
    seg = accalib.segment(accalib.Recording.from_arrays(raw, times=t))
    assert seg.detection.kept == [], seg.summary()
    with raises_input("no data in the static intervals of the recording; no rest at all was found: ") as info:
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=t), plan="six", g=9.81)
    assert info.value.variant == "Empty"
    message = str(info.value)
    assert "6000 samples over 60.0 s" in message and "noise floor" in message
    assert "the block must dwell still in each position for at least the minimum dwell" in message
    with raises_input("no rest at all was found"):
        accalib.segment(accalib.Recording.from_arrays(raw, times=t), plan="optimal18", g=9.81)


def test_too_few_static_segments_say_what_was_found_and_seen() -> None:
    times, raw, truth = session("six", 1)
    keep = times < truth.dwells[3][0]
    with raises_input("static segments found in the recording: expected 6, found 3; too few static segments for the plan; the detector saw: ") as info:
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw[keep], times=times[keep]), plan="six", g=truth.g_assumed)
    assert info.value.variant == "CountMismatch"
    message = str(info.value)
    assert f"{keep.sum()} samples over " in message
    assert "noise floor" in message and "(initial rest)" in message and "3 kept" in message
    # The 18-position plan asks for 18.
    times, raw, truth = session("six", 2)
    with raises_input("expected 18, found 6"):
        accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="optimal18", g=truth.g_assumed)


def test_a_missing_position_is_named() -> None:
    # Position 4 (-p2 up) replaced by a pose between three axes that matches no position.
    poses = accalib.Plan.six().directions.copy()
    poses[3] = [1.0, 1.0, 1.0]
    times, raw, truth = session("six", 3, poses=poses, stand_error=0.0)
    seg = accalib.segment(accalib.Recording.from_arrays(raw, times=times))
    assert len(seg.detection.kept) == 6
    with raises_input("position(s) 4 of plan `six` not found in the recording; the detector saw: ") as info:
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", g=truth.g_assumed)
    assert info.value.variant == "BadPosition"


def test_a_doubled_position_is_named() -> None:
    poses = np.vstack([accalib.Plan.six().directions, [[-1.0, 0.0, 0.0]]])
    times, raw, truth = session("six", 4, poses=poses, stand_error=0.0)
    with raises_input("position 2 was recorded twice: segments 2 (") as info:
        accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="six", g=truth.g_assumed)
    assert info.value.variant == "BadPosition"
    assert "remove one dwell or use a plan that repeats the position" in str(info.value)
    with raises_input("position 2 was recorded twice"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", g=truth.g_assumed)


def test_non_monotonic_duplicated_or_mismatched_times() -> None:
    times, raw, _ = session("six", 5)
    backwards = times.copy()
    backwards[[3, 4]] = backwards[[4, 3]]
    with raises_input("the recording:5: time goes backwards (0.04 then 0.03): the time column must increase strictly") as info:
        accalib.segment(accalib.Recording.from_arrays(raw, times=backwards))
    assert info.value.variant == "Parse"
    duplicated = times.copy()
    duplicated[4] = duplicated[3]
    with raises_input("the recording:5: duplicated time 0.03: the time column must increase strictly"):
        accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=duplicated), plan="six")
    with raises_input(f"number of times: expected {len(times)}, found {len(times) - 1}; give one time per reading") as info:
        accalib.segment(accalib.Recording.from_arrays(raw, times=times[:-1]))
    assert info.value.variant == "CountMismatch"
    with raises_input("times must be one-dimensional, shape (N,); got shape (4370, 1)"):
        accalib.segment(accalib.Recording.from_arrays(raw[:4370], times=times[:4370, None]))
    with raises_input("sample 3 of the recording is not a finite number (NaN)"):
        bad = times.copy()
        bad[2] = np.nan
        accalib.segment(accalib.Recording.from_arrays(raw, times=bad))
    with raises_input("invalid option `rate_hz`: the recording has no times; give the sample rate"):
        accalib.segment(accalib.Recording.from_arrays(raw))
    with raises_input("invalid option `rate_hz`: the sample rate must be a positive number of Hz, got -100"):
        accalib.segment(accalib.Recording.from_arrays(raw, rate_hz=-100.0))


def test_files_truncated_or_malformed(tmp_path) -> None:
    times, raw, _ = session("six", 6)
    p = tmp_path / "full.csv"
    write_csv(p, times, raw)
    text = p.read_text()
    truncated = tmp_path / "truncated.csv"
    truncated.write_text(text[: text.rindex(",")])  # the last row loses its last field
    lines = text.count("\n")
    with raises_input(f"{truncated}:{lines}: the row has 4 fields, the header 5: the file is truncated mid-row") as info:
        accalib.segment(accalib.Recording.read(truncated))
    assert info.value.variant == "Parse"
    with raises_input("the file is truncated mid-row"):
        accalib.calibrate_recording(accalib.Recording.read(truncated), plan="six")
    with pytest.raises(
        FileNotFoundError, match=re.escape(f"{tmp_path / 'missing.csv'}: cannot open the recording: ")
    ):
        accalib.segment(accalib.Recording.read(tmp_path / "missing.csv"))
    f = tmp_path / "session.f32"
    raw.astype("<f4").tofile(f)
    cut = tmp_path / "cut.f32"
    cut.write_bytes(f.read_bytes()[:-5])
    with raises_input("frames (3 × f32): truncated mid-frame (7 trailing bytes)"):
        accalib.segment(accalib.Recording.read(cut, binary="f32", rate_hz=100.0))
    nocols = tmp_path / "nocols.csv"
    nocols.write_text("t,x,y,z\n0,0,0,9.8\n")
    with raises_input("no accelerometer columns found"):
        accalib.segment(accalib.Recording.read(nocols))
    with raises_input("no accelerometer `accel` column `q`; the header has `t,x,y,z`"):
        accalib.segment(accalib.Recording.read(nocols, accel_columns=["x", "y", "q"]))


def test_argument_combinations_that_mean_nothing(tmp_path) -> None:
    times, raw, _ = session("six", 9)
    p = tmp_path / "s.csv"
    write_csv(p, times, raw)
    rec = accalib.Recording.from_arrays(raw, times=times)
    # How a path is read is the core's decision (the CLI's too).
    with raises_input("s.csv` is a raw binary recording, which has no time stamps; give its sample rate (Hz)"):
        accalib.Recording.read(p, binary="f32")
    with raises_input("unknown binary type `int16`; choose f32 (little-endian float32) or f64"):
        accalib.Recording.read(p, binary="int16", rate_hz=100.0)
    with raises_input("is read as raw binary, which has no columns or lines; `time_column` is for text recordings"):
        accalib.Recording.read(p, binary="f64", rate_hz=100.0, time_column="t")
    (tmp_path / "s.bin").write_bytes(b"")
    with raises_input("`" + str(tmp_path / "s.bin") + "` is a binary recording (.bin) of unknown element type"):
        accalib.Recording.read(tmp_path / "s.bin", rate_hz=100.0)
    with raises_input("a frame has 3 to 4096 values, not 5000"):
        accalib.Recording.read(tmp_path / "s.bin", binary="f32", rate_hz=100.0, channels=5000)
    with raises_input("accel_columns must be three columns"):
        accalib.Recording.read(p, accel_columns=["ax", "ay"])
    with raises_input("raw is a pandas DataFrame; use Recording.from_dataframe"):
        pd = pytest.importorskip("pandas")
        accalib.Recording.from_arrays(pd.DataFrame(raw, columns=["ax", "ay", "az"]), times=times)
    with raises_input("df must be a pandas DataFrame with named columns; got a value of type ndarray"):
        accalib.Recording.from_dataframe(raw)
    with raises_input("gyro has 5 rows but raw has"):
        accalib.Recording.from_arrays(raw, times=times, gyro=np.zeros((5, 3)))
    with raises_input("unknown raw_units `counts`; raw_units must be \"physical\""):
        accalib.Recording.from_arrays(raw, times=times, raw_units="counts")
    with raises_input("the offset of raw_units must have shape (3,), one offset per axis; got 2 values"):
        accalib.Recording.from_arrays(raw, times=times, raw_units=([0.0, 0.0], 1.0))
    with raises_input("the scale of raw_units must be a number"):
        accalib.Recording.from_arrays(raw, times=times, raw_units=([0.0, 0.0, 0.0], "x"))
    with raises_input("invalid option `raw scale`: the nominal scale must be positive"):
        accalib.segment(rec.with_raw_units(([0.0, 0.0, 0.0], -1.0)), plan="six")
    with raises_input("unknown plan `seven`"):
        accalib.segment(rec, plan="seven")
    with raises_input("the recording has no accelerometer `imu2`; its accelerometers are accel"):
        accalib.segment(rec, sensor="imu2")
    with raises_input("give the static intervals either as sections= (imucal's section list) or as segments="):
        accalib.segment(rec, sections=p, segments=p)
    with raises_input("recording must be an accalib.Recording (Recording.read(path, ...), Recording.from_arrays"):
        accalib.segment(raw)
    with raises_input("recording must be an accalib.Recording"):
        accalib.calibrate_recording(42)
    with pytest.raises(TypeError, match="'options'"):
        accalib.segment(rec, options={"min_dwell_s": 1.0})
    # Without a plan, a recording is taken to follow the optimal 18-position plan.
    with raises_input("static segments found in the recording: expected 18, found 6"):
        accalib.calibrate_recording(rec)
    # calibrate takes readings; a recording goes to calibrate_recording.
    with raises_input("readings is a Recording; calibrate a whole recording with accalib.calibrate_recording"):
        accalib.calibrate(rec, plan="six")
    for old in ("raw", "rate_hz", "min_dwell_s", "raw_units", "path"):
        with pytest.raises(TypeError, match=f"unexpected keyword argument '{old}'"):
            accalib.calibrate(raw[:6], plan="six", **{old: 1.0})
    with raises_input("readings is None; expected an array of shape (N, 3)"):
        accalib.calibrate(None)
    with raises_input("raw must have shape (N, 3)"):
        accalib.Recording.from_arrays(raw[:, :2], times=times)
    with raises_input("no data in the recording; it has no samples"):
        accalib.Recording.from_arrays(np.empty((0, 3)), rate_hz=100.0)


def test_simulate_session_options() -> None:
    rec, truth = accalib.simulate_session("six", seed=1)
    assert isinstance(rec, accalib.Recording) and isinstance(truth, accalib.Truth)
    times, raw = rec.times, rec.accel
    again, truth_again = accalib.simulate_session("six", seed=1)
    np.testing.assert_array_equal(raw, again.accel)
    assert truth == truth_again
    assert not np.array_equal(raw, accalib.simulate_session("six", seed=2)[0].accel)
    assert np.all(np.diff(times) > 0) and raw.dtype == np.float64
    assert len(rec) == len(times) and rec.gyro is None and rec.raw_units == "physical"
    assert rec.kinds == {"accel": "accelerometer"} and rec.rate_hz is None and rec.path is None
    assert repr(rec).startswith(f"Recording({len(rec)} samples, ")
    assert truth.directions.shape == (6, 3) and truth.hand_cut.shape == (6, 3)
    assert truth.block is None and set(truth.to_dict()) >= {"dwells", "hand_cut", "g_true"}
    # A slower rate and longer dwells give fewer, longer samples.
    rec2, truth2 = accalib.simulate_session("six", seed=1, rate_hz=50.0, dwell_s=8.0,
                                            dwell_jitter_s=0.0, move_s=1.0, initial_rest_s=0.0)
    t2 = rec2.times
    # Each dwell is dwell_s of rest after the settling has decayed to the noise (here none, so
    # to 1e-7 g): settle_s * ln(settle_amplitude / 1e-7) with the defaults 0.3 s and 0.02 g.
    settle = 0.3 * np.log(0.02 / 1e-7)
    np.testing.assert_allclose(np.diff(truth2.dwells, axis=1)[1:, 0], 8.0 + settle, atol=0.021)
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
    long = accalib.Recording.from_arrays(np.tile(raw, (640, 1)), rate_hz=100.0)  # about 8 million samples
    window: list[float] = []

    def worker() -> None:
        t0 = time.perf_counter()
        accalib.segment(long)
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


def test_the_settling_is_trimmed_by_the_data_unless_asked_not_to() -> None:
    # A slow, large settling after each move (0.6 s time constant, 0.05 g): the detector trims
    # what the window means show beyond trim_s (docs/method.md 4.8); trim_by_data=False keeps
    # exactly trim_s off each end, so its intervals are longer and start in the settling.
    rec, _ = accalib.simulate_session("six", seed=7, noise=1e-4, settle_s=0.6, settle_amplitude=0.05)
    by_data = accalib.segment(rec, options=accalib.SegmentOptions())
    fixed = accalib.segment(rec, options=accalib.SegmentOptions(trim_by_data=False))
    assert accalib.SegmentOptions(trim_by_data=False).trim_by_data is False
    assert "trim_by_data=False" in repr(accalib.SegmentOptions(trim_by_data=False))
    a = {round(s.end_s): s for s in by_data.detection.kept}
    b = {round(s.end_s): s for s in fixed.detection.kept}
    common = [k for k in a if k in b]
    assert len(common) >= 4
    assert all(a[k].start_s >= b[k].start_s for k in common)
    assert sum(b[k].samples - a[k].samples for k in common) > 0
