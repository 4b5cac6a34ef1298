"""Every logger's file from Python (issue 19, docs/method.md 8.1-8.2): ``Recording.read`` hands the
path and the keyword arguments to the core, which picks the reader (text with text columns and
``#`` headers, NumPy ``.npy`` / ``.npz`` written by numpy itself, a MATLAB MAT v5 file) and the
same decisions as the CLI; ``calibrate_recording`` takes several recordings of one unit and a
hold-out recording, and scores the result on it (``cal.holdout``).
"""

from __future__ import annotations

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
    assert len(cal.segmentation.segments) >= 32
    h = cal.holdout
    assert h["windows"] == 16 and h["rms"] < 1e-4, h["description"]
    one = accalib.calibrate_recording(files[0], plan="auto", g=truth.g_assumed, rows="..80%")
    assert one.holdout is None
    with pytest.raises(accalib.InputError, match="the gyro stage integrates the motions between the poses of one recording"):
        accalib.calibrate_recording(files[:2], plan="auto", gyro_unit="rad/s")
