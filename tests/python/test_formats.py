"""Every logger's file from Python (issue 19, docs/method.md 8.1-8.2): ``Recording.read`` hands the
path and the keyword arguments to the core, which picks the reader (text with text columns and
``#`` headers, NumPy ``.npy`` / ``.npz`` written by numpy itself, a MATLAB MAT v5 file) and the
same decisions as the CLI; ``calibrate_recording`` takes several recordings of one unit and a
hold-out recording, and scores the result on it (``cal.holdout``).
"""

from __future__ import annotations

import pathlib
import struct

import numpy as np
import pytest

import accalib


def session(seed: int, poses: int | None = None):
    rng = np.random.default_rng(seed)
    kwargs = dict(stand_error=0.0, noise=1e-4, noise_kind="gaussian")
    if poses is not None:
        d = rng.normal(size=(poses, 3))
        kwargs["poses"] = d / np.linalg.norm(d, axis=1, keepdims=True)
        rec, truth = accalib.simulate_session("optimal18", seed=40, **kwargs)
    else:
        rec, truth = accalib.simulate_session("optimal18", seed=seed, **kwargs)
    return rec.times, rec.accel, truth


def mat_v5(path, name: str, matrix: np.ndarray) -> None:
    """A MAT v5 file of one real double matrix, as MATLAB's `save -v6` writes it."""
    rows, cols = matrix.shape

    def tag(kind: int, n: int) -> bytes:
        return struct.pack("<II", kind, n)

    def pad(b: bytes) -> bytes:
        return b + b"\0" * (-len(b) % 8)

    body = tag(6, 8) + struct.pack("<II", 6, 0)
    body += tag(5, 8) + struct.pack("<ii", rows, cols)
    body += pad(tag(1, len(name)) + name.encode())
    data = matrix.astype("<f8").tobytes(order="F")
    body += pad(tag(9, len(data)) + data)
    header = b"MATLAB 5.0 MAT-file, written by the test".ljust(116, b" ") + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    path.write_bytes(header + tag(14, len(body)) + body)


def test_text_columns_and_a_comment_header(tmp_path):
    t, a, _ = session(3)
    p = tmp_path / "mac.csv"
    with open(p, "w") as f:
        f.write("mac,sensor,time,ax,ay,az\n")
        for ti, ai in zip(t.tolist(), a.tolist()):
            f.write(f"00:1a:7d:da:71:13,imu9,{ti!r},{ai[0]!r},{ai[1]!r},{ai[2]!r}\n")
    rec = accalib.Recording.read(p)
    np.testing.assert_array_equal(rec.accel, a)
    assert rec.layout[0]["ignored_columns"] == ["mac", "sensor"]
    q = tmp_path / "hash.txt"
    with open(q, "w") as f:
        f.write("# time tx ty tz\n")
        for ti, ai in zip(t.tolist(), a.tolist()):
            f.write(f"{ti!r} {ai[0]!r} {ai[1]!r} {ai[2]!r} \n")
    rec = accalib.Recording.read(q, accel_columns=("tx", "ty", "tz"))
    np.testing.assert_array_equal(rec.accel, a)
    assert "comment line 1" in rec.layout[0]["description"][0]
    with pytest.raises(accalib.InputError, match=r"appears 2 times \(columns 1 and 4"):
        (tmp_path / "dup.csv").write_text("time,a1,a2,a3,a1\n0,1,0,0,1\n0.01,1,0,0,1\n")
        accalib.Recording.read(tmp_path / "dup.csv")


def test_numpy_and_mat_files_written_by_their_owners(tmp_path):
    t, a, _ = session(5)
    data = np.column_stack([t, a, np.zeros((len(t), 6))])
    np.save(tmp_path / "log.npy", data)
    rec = accalib.Recording.read(tmp_path / "log.npy", time_column=0, accel_columns=(1, 2, 3))
    np.testing.assert_array_equal(rec.accel, a)
    assert rec.layout[0]["format"] == "npy"
    np.savez_compressed(tmp_path / "log.npz", t=t, acc=a, gyr=np.zeros_like(a))
    rec = accalib.Recording.read(tmp_path / "log.npz")
    np.testing.assert_array_equal(rec.accel, a)
    np.testing.assert_array_equal(rec.times, t)
    mat_v5(tmp_path / "log.mat", "data", data)
    rec = accalib.Recording.read(tmp_path / "log.mat", time_column=0, accel_columns=(1, 2, 3), gyro_columns=(4, 5, 6))
    np.testing.assert_array_equal(rec.accel, a)
    assert rec.layout[0]["table"] == "data"
    with pytest.raises(accalib.InputError, match=r"no numeric variable `imu`"):
        accalib.Recording.read(tmp_path / "log.mat", topic="imu")
    with pytest.raises(accalib.InputError, match=r"not a text recording"):
        accalib.Recording.read(tmp_path / "log.npy", format="text")


def test_several_recordings_rows_and_a_hold_out(tmp_path):
    files = []
    for k, epoch in enumerate([1.733e9, 1.733e9 + 2000.0, 1.733e9 + 4100.0]):
        t, a, truth = session(60 + k, poses=16)
        p = tmp_path / f"log{k}.csv"
        with open(p, "w") as f:
            f.write("timestamp,ax,ay,az\n")
            for ti, ai in zip(t.tolist(), a.tolist()):
                f.write(f"{epoch + ti:.4f},{ai[0]!r},{ai[1]!r},{ai[2]!r}\n")
        files.append(p)
    cal = accalib.calibrate_recording(files[:2], plan="auto", g=truth.g_assumed, holdout=files[2])
    assert len(cal.segmentation.detection.kept) >= 32
    h = cal.holdout
    assert h["windows"] == 16 and h["rms"] < 1e-4, h["description"]
    one = accalib.calibrate_recording(files[0], plan="auto", g=truth.g_assumed, rows="..80%")
    assert one.holdout is None
    with pytest.raises(accalib.InputError, match="the gyro stage integrates the motions between the poses of one recording"):
        accalib.calibrate_recording(files[:2], plan="auto", gyro_unit="rad/s")


REAL = pathlib.Path(__file__).resolve().parents[1] / "data" / "real"
SEEDS = pathlib.Path(__file__).resolve().parents[1] / "fuzz" / "seeds"


def test_imucal_section_list_without_a_plan_is_plan_six():
    rec = accalib.Recording.read(REAL / "imucal_example_ferraris_session.csv", rate_hz=102.4)
    sections = REAL / "imucal_example_ferraris_session_list.json"
    without = accalib.calibrate_recording(rec, sections=sections, g=9.81)
    six = accalib.calibrate_recording(rec, plan="six", sections=sections, g=9.81)
    assert without.plan == "six"
    assert without == six
    # The gyro's unit told by the list's three -360° rotations: deg/s, as given.
    imu = accalib.Recording.read(
        REAL / "imucal_example_ferraris_session.csv",
        rate_hz=102.4,
        gyro_columns=("gyr_x", "gyr_y", "gyr_z"),
    )
    auto = accalib.calibrate_recording(imu, sections=sections, g=9.81, gyro_unit="auto")
    deg = accalib.calibrate_recording(imu, sections=sections, g=9.81, gyro_unit="deg/s")
    assert auto == deg and auto.gyro is not None
    notes = auto.segmentation.matching.notes
    assert any("deg/s inferred from the 3 annotated rotation(s)" in n for n in notes), notes
    # Without a section list there is no rotation to tell the unit.
    t, a, truth = session(9)
    still = accalib.Recording.from_arrays(a, times=t, gyro=np.zeros_like(a))
    with pytest.raises(accalib.InputError, match="no annotated rotation"):
        accalib.calibrate_recording(still, g=truth.g_assumed, gyro_unit="auto")
    # The optimal 18-position plan does not fit imucal's six faces.
    with pytest.raises(accalib.InputError):
        accalib.calibrate_recording(rec, plan="optimal18", sections=sections, g=9.81)


def test_pre_averaged_poses_and_labelled_samples_with_plan_auto():
    _, _, truth = session(7, poses=30)
    means = truth.hand_cut
    assert means is not None and means.shape == (30, 3)
    g = truth.g_assumed
    # One row of three means per pose, in g: no labels, no directions.
    with pytest.raises(accalib.InputError, match="auto"):
        accalib.calibrate(means / g, g=1.0)
    cal = accalib.calibrate(means / g, plan="auto", g=1.0, budget={})
    assert cal.plan == "auto"
    np.testing.assert_allclose(cal.bias * g, truth.bias, atol=3e-4 * g)
    notes = cal.segmentation.matching.notes
    assert any("only means are given" in n for n in notes), notes
    # Labelled samples: a position number and three readings per row.
    reps = 20
    wobble = 1e-4 * np.cos(np.arange(len(means) * reps))[:, None]
    samples = np.repeat(means, reps, axis=0) + wobble
    positions = np.repeat(np.arange(1, len(means) + 1), reps)
    lab = accalib.calibrate(samples, positions=positions, plan="auto", g=g, budget={})
    np.testing.assert_allclose(lab.bias, truth.bias, atol=3e-4 * g)
    assert not any("only means are given" in n for n in lab.segmentation.matching.notes)
    with pytest.raises(accalib.InputError, match="drop directions="):
        accalib.calibrate(means, plan="auto", directions=means / np.linalg.norm(means, axis=1, keepdims=True))


@pytest.mark.parametrize(("seed", "fmt"), [("mcap/bag", "mcap"), ("ulog/log", "ulog")])
def test_a_ros2_bag_and_a_px4_log_are_read_by_the_wheel(tmp_path, seed, fmt):
    # The fuzz seeds are small files of each format written by the Rust tests' writers (their
    # first byte is the harness's options).
    path = tmp_path / f"log.{'mcap' if fmt == 'mcap' else 'ulg'}"
    path.write_bytes((SEEDS / seed).read_bytes()[1:])
    rec = accalib.Recording.read(path)
    assert rec.layout[0]["format"] == fmt
    assert rec.accel.shape[1] == 3 and len(rec) > 10
    # Near 1 g at rest, in m/s² as both formats define.
    assert 5.0 < np.median(np.linalg.norm(rec.accel, axis=1)) < 15.0


def test_a_section_list_with_rotations_calibrates_the_gyro():
    # imucal's list names three rotations and the recording has a gyro: the gyro is calibrated
    # too, with its unit told by the rotations, and the notes say so; gyro=False skips it, with
    # the same accelerometer result.
    sections = REAL / "imucal_example_ferraris_session_list.json"
    imu = accalib.Recording.read(
        REAL / "imucal_example_ferraris_session.csv",
        rate_hz=102.4,
        gyro_columns=("gyr_x", "gyr_y", "gyr_z"),
    )
    inferred = accalib.calibrate_recording(imu, sections=sections, g=9.81)
    assert inferred.gyro is not None and inferred.gyro.unit == "deg/s"
    assert inferred == accalib.calibrate_recording(imu, sections=sections, g=9.81, gyro_unit="auto")
    notes = inferred.segmentation.matching.notes
    assert any(
        "the section list names 3 rotation(s) and the recording has a gyro triad: the gyro is calibrated too" in n
        and "Python gyro=False" in n
        for n in notes
    ), notes
    alone = accalib.calibrate_recording(imu, sections=sections, g=9.81, gyro=False)
    assert alone.gyro is None
    np.testing.assert_array_equal(alone.bias, inferred.bias)
    np.testing.assert_array_equal(alone.matrix, inferred.matrix)
    assert not any("the gyro is calibrated too," in n for n in alone.segmentation.matching.notes)
    with pytest.raises(accalib.InputError, match="gyro=False calibrates the accelerometer alone"):
        accalib.calibrate_recording(imu, sections=sections, g=9.81, gyro=False, gyro_unit="deg/s")
    # Without a gyro triad nothing is inferred.
    acc = accalib.Recording.read(REAL / "imucal_example_ferraris_session.csv", rate_hz=102.4)
    assert accalib.calibrate_recording(acc, sections=sections, g=9.81).gyro is None


def imu_cdr(t_ns: int, accel, gyro) -> bytes:
    """One ``sensor_msgs/msg/Imu`` in little-endian CDR, as rosbag2 stores it (the encapsulation
    header, then the fields aligned to their size from after it)."""
    frame = b"imu_link\0"
    body = struct.pack("<iI", t_ns // 1_000_000_000, t_ns % 1_000_000_000)
    body += struct.pack("<I", len(frame)) + frame
    body += b"\0" * (-len(body) % 8)
    body += struct.pack("<4d", 0.0, 0.0, 0.0, 1.0) + struct.pack("<9d", -1.0, *[0.0] * 8)
    body += struct.pack("<3d", *gyro) + struct.pack("<9d", *[0.0] * 9)
    body += struct.pack("<3d", *accel) + struct.pack("<9d", *[0.0] * 9)
    return b"\0\x01\0\0" + body


IMU_MSG = (
    "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
    "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
    "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n"
)


def write_mcap(path, topic: str, times, accel, t0_ns: int) -> None:
    """A ROS 2 bag in MCAP as the Rust tests' writer makes it (tests/src/formats.rs), without
    chunks or summary: the ``ros2msg`` schema of ``sensor_msgs/msg/Imu``, one CDR channel, one
    message per sample stamped ``t0_ns + t``."""

    def s(text: str) -> bytes:
        b = text.encode()
        return struct.pack("<I", len(b)) + b

    def record(op: int, content: bytes) -> bytes:
        return struct.pack("<BQ", op, len(content)) + content

    out = bytearray(b"\x89MCAP0\r\n")
    out += record(0x01, s("ros2") + s("accalib tests"))
    out += record(0x03, struct.pack("<H", 1) + s("sensor_msgs/msg/Imu") + s("ros2msg") + s(IMU_MSG))
    out += record(0x04, struct.pack("<HH", 1, 1) + s(topic) + s("cdr") + struct.pack("<I", 0))
    for k, (t, a) in enumerate(zip(times.tolist(), accel.tolist())):
        ns = t0_ns + round(t * 1e9)
        head = struct.pack("<HIQQ", 1, k, ns + 150_000, ns + 150_000)
        out += record(0x05, head + imu_cdr(ns, a, (0.0, 0.0, 0.0)))
    out += record(0x0F, struct.pack("<I", 0))
    out += record(0x02, struct.pack("<QQI", 0, 0, 0))
    out += b"\x89MCAP0\r\n"
    path.write_bytes(bytes(out))


SENSOR_ACCEL = (
    "sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;"
    "float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;uint8_t samples;"
    "uint8_t[4] _padding0;"
)


def write_ulog(path, times, accel, t0_us: int) -> None:
    """A PX4 ULog log as the Rust tests' writer makes it (tests/src/formats.rs), logging
    ``sensor_accel`` instance 0 for every sample: the header, flag bits, an info and a parameter
    message, the format, the subscription and the data, timestamps in µs from ``t0_us``."""

    def record(kind: bytes, payload: bytes) -> bytes:
        return struct.pack("<H", len(payload)) + kind + payload

    out = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", t0_us))
    out += record(b"B", b"\0" * 40)
    out += record(b"I", bytes([len(b"char[3] sys_name")]) + b"char[3] sys_name" + b"PX4")
    out += record(b"F", SENSOR_ACCEL.encode())
    out += record(b"P", bytes([len(b"int32_t SYS_AUTOSTART")]) + b"int32_t SYS_AUTOSTART" + struct.pack("<i", 4001))
    out += record(b"A", b"\0" + struct.pack("<H", 1) + b"sensor_accel")
    for t, a in zip(times.tolist(), accel.tolist()):
        ts = t0_us + round(t * 1e6)
        body = struct.pack("<HQQI3ffI", 1, ts + 100, ts, 0x002D0112, *a, 41.5, 0) + bytes([0, 0, 0, 1])
        out += record(b"D", body)
    path.write_bytes(bytes(out))


@pytest.mark.parametrize("fmt", ["mcap", "ulog"])
def test_a_ros2_bag_and_a_px4_log_calibrate_as_their_samples_in_memory(tmp_path, fmt):
    t, a, truth = session(33)
    g = truth.g_assumed
    if fmt == "mcap":
        path = tmp_path / "bag_0.mcap"
        write_mcap(path, "/imu/data_raw", t, a, 1_733_050_000_000_000_000)
        written = a
    else:
        path = tmp_path / "log.ulg"
        write_ulog(path, t, a, 1_000_000)
        written = a.astype(np.float32).astype(np.float64)  # ULog logs float32
    rec = accalib.Recording.read(path)
    assert rec.layout[0]["format"] == fmt
    # The samples read are those written (in m/s², as both formats define), at their times.
    np.testing.assert_array_equal(rec.accel, written)
    np.testing.assert_allclose(rec.times - rec.times[0], t - t[0], atol=2e-6)
    memory = accalib.Recording.from_arrays(written, times=rec.times)
    from_file = accalib.calibrate_recording(path, g=g)
    from_memory = accalib.calibrate_recording(memory, g=g)
    assert from_file.plan == "optimal18"
    np.testing.assert_array_equal(from_file.bias, from_memory.bias)
    np.testing.assert_array_equal(from_file.matrix, from_memory.matrix)
    assert from_file == from_memory
    np.testing.assert_allclose(from_file.bias, truth.bias, atol=2e-3)
