"""Issue 10 from Python: recordings as devices write them (``accalib.read_recording``, a pandas
DataFrame wherever a recording is accepted), file errors as ``OSError`` subclasses, hand-edited
calibration files refused naming the field, and a wrongly typed ``g`` named."""

from __future__ import annotations

import errno
import json
import os
import re

import numpy as np
import pytest

import accalib
from conftest import DATA

REAL = DATA / "real"


def test_read_recording_reads_imucal_session_as_it_is() -> None:
    rec = accalib.read_recording(
        REAL / "imucal_example_ferraris_session.csv", rate_hz=102.4
    )
    times, accel = rec.times, rec.accel
    assert accel.shape == (10376, 3) and accel.dtype == np.float64
    assert times[1] == pytest.approx(1 / 102.4)
    # The conventional names find acc_x..z, not the gyro columns before them.
    assert accel[0] == pytest.approx([10.332114257812501, -0.5795947265625, 0.51732421875])
    layout = rec.layout[0]
    assert layout["delimiter"] == "comma"
    assert layout["header"][0] == "n_samples"
    assert "sample-index column `n_samples` at 102.4 Hz" in layout["time_source"]
    with pytest.raises(accalib.InputError, match="is a sample index, not a time"):
        accalib.read_recording(REAL / "imucal_example_ferraris_session.csv")


def test_read_recording_reads_imu_tk_two_files_by_index() -> None:
    rec = accalib.read_recording(
        REAL / "imu_tk_xsens_acc.txt",
        time_column=0,
        accel_columns=(1, 2, 3),
        gyro_path=REAL / "imu_tk_xsens_gyro.txt",
    )
    assert rec.sensors["accel"].shape == (51175, 3)
    assert rec.sensors["gyro"].shape == (51175, 3)
    assert rec.kinds == {"accel": "accelerometer", "gyro": "gyro"}
    assert rec.sensors["gyro"][0] == pytest.approx([32786.0, 32429.0, 32499.0])
    assert rec.layout[0]["header"] is None
    assert rec.layout[0]["delimiter"] == "whitespace"
    # A Recording keeps its gyro triad (for the gyro stage), and read_recording is Recording.read.
    assert isinstance(rec, accalib.Recording) and len(rec) == 51175
    np.testing.assert_array_equal(rec.gyro, rec.sensors["gyro"])
    np.testing.assert_array_equal(rec.accel, rec.sensors["accel"])
    assert rec.path == str(REAL / "imu_tk_xsens_acc.txt")


def test_read_recording_metadata_and_delimiters(tmp_path) -> None:
    p = tmp_path / "logger.csv"
    p.write_text("Fs;2\nInitialization time;36.5\nax;ay;az\n" + "\n".join(
        f"9,81;0,{i};0" for i in range(5)
    ) + "\n")
    rec = accalib.read_recording(p)
    layout = rec.layout[0]
    assert layout["delimiter"] == "semicolon"
    assert layout["stated_rate_hz"] == 2.0
    assert layout["stated_start_s"] == 36.5
    assert ("Fs", "2") in layout["metadata"]
    assert rec.times == pytest.approx([36.5, 37.0, 37.5, 38.0, 38.5])
    assert rec.accel[3] == pytest.approx([9.81, 0.3, 0.0])
    with pytest.raises(accalib.InputError, match=re.escape("check the delimiter (--delimiter)")):
        accalib.read_recording(p, delimiter="comma")


def test_several_accelerometers_by_name(tmp_path) -> None:
    p = tmp_path / "board.csv"
    p.write_text("t,ax,ay,az,bx,by,bz\n" + "".join(f"{i / 10},1,2,3,4,5,6\n" for i in range(4)))
    rec = accalib.read_recording(p, sensors={"a": ("ax", "ay", "az"), "b": (4, 5, 6)})
    assert rec.sensors["b"][2] == pytest.approx([4, 5, 6])
    rec = accalib.read_recording(p, accel_columns=[("ax", "ay", "az"), ("bx", "by", "bz")])
    assert set(rec.sensors) == {"accel1", "accel2"}
    np.testing.assert_array_equal(rec.accel, rec.sensors["accel1"])
    assert rec.gyro is None


@pytest.fixture(scope="module")
def session():
    rec, truth = accalib.simulate_session("six", seed=31, noise=2e-4, noise_kind="gaussian")
    times, raw = rec.times, rec.accel
    return times, raw, truth


def test_a_dataframe_is_a_recording(session) -> None:
    pd = pytest.importorskip("pandas")
    times, raw, truth = session
    df = pd.DataFrame({"time": times, "acc_x": raw[:, 0], "acc_y": raw[:, 1], "acc_z": raw[:, 2], "temp": 21.0})
    seg = accalib.segment(accalib.Recording.from_dataframe(df), plan="six")
    ref = accalib.segment(accalib.Recording.from_arrays(raw, times=times), plan="six")
    assert seg.detection.kept_means() == pytest.approx(ref.detection.kept_means())
    cal = accalib.calibrate_recording(accalib.Recording.from_dataframe(df), plan="six", g=truth.g_assumed)
    ref_cal = accalib.calibrate_recording(accalib.Recording.from_arrays(raw, times=times), plan="six", g=truth.g_assumed)
    assert cal.bias == pytest.approx(ref_cal.bias)
    # Named columns, and a sample index with the rate.
    df2 = pd.DataFrame({"n_samples": np.arange(len(times)), "x": raw[:, 0], "y": raw[:, 1], "z": raw[:, 2]})
    rate = 1.0 / (times[1] - times[0])
    rec2 = accalib.Recording.from_dataframe(df2, rate_hz=rate, accel_columns=("x", "y", "z"))
    np.testing.assert_allclose(rec2.times, np.arange(len(times)) / rate)
    seg2 = accalib.segment(rec2, plan="six")
    assert len(seg2.detection.kept) == len(ref.detection.kept)
    with pytest.raises(accalib.InputError, match=re.escape("no accelerometer columns in the DataFrame (looked for a1,a2,a3")):
        accalib.Recording.from_dataframe(df2, rate_hz=rate)
    with pytest.raises(accalib.InputError, match=re.escape("the DataFrame's column `n_samples` is a sample index, not a time; give rate_hz=")):
        accalib.Recording.from_dataframe(df2, accel_columns=("x", "y", "z"))


def test_file_errors_are_os_errors(tmp_path) -> None:
    missing = tmp_path / "missing.json"
    with pytest.raises(FileNotFoundError) as info:
        accalib.Calibration.load(missing)
    e = info.value
    assert isinstance(e, accalib.FileMissingError)
    assert isinstance(e, accalib.FileError) and isinstance(e, accalib.AccalibError)
    assert isinstance(e, OSError)
    assert e.errno == errno.ENOENT
    assert "cannot read the calibration file" in str(e)
    with pytest.raises(IsADirectoryError):
        accalib.Calibration.load(tmp_path)
    with pytest.raises(FileNotFoundError):
        accalib.read_samples(tmp_path / "missing.csv")
    with pytest.raises(FileNotFoundError):
        accalib.read_recording(tmp_path / "missing.csv")
    with pytest.raises(accalib.FileError, match="nothing was written"):
        accalib.write_samples(tmp_path / "no-dir" / "x.csv", np.zeros((6, 3)))
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        locked = tmp_path / "locked.json"
        locked.write_text("{}")
        locked.chmod(0)
        with pytest.raises(PermissionError):
            accalib.Calibration.load(locked)


def test_hand_edited_calibration_files_name_the_field(rough18) -> None:
    obs, _ = rough18
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    good = json.loads(cal.to_json())
    cases = [
        ("matrix", lambda d: d["matrix"][0].__setitem__(0, 1e-12)),
        ("matrix", lambda d: d["matrix"][0].__setitem__(1, 0.01)),
        ("scale_error", lambda d: d["scale_error"].__setitem__(1, 0.5)),
        ("version", lambda d: d.__setitem__("version", "99.0.0")),
        ("version", lambda d: d.__setitem__("version", "banana")),
    ]
    for field, edit in cases:
        d = json.loads(json.dumps(good))
        edit(d)
        with pytest.raises(accalib.InputError, match=re.escape(f"field `{field}`")):
            accalib.Calibration.from_json(json.dumps(d))


def test_a_string_g_is_named() -> None:
    obs, _ = accalib.simulate("six", seed=1)
    with pytest.raises(TypeError) as info:
        accalib.calibrate(obs.readings, plan="six", g="9.8")  # type: ignore[arg-type]
    # The message itself names g (not only a note).
    assert str(info.value).startswith("g must be a number"), str(info.value)
    assert "got str '9.8'" in str(info.value)
    with pytest.raises(TypeError, match="^g must be a number"):
        accalib.segment(accalib.Recording.from_arrays(obs.readings, rate_hz=100.0), plan="six", g="9.8")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="^g must be a number"):
        accalib.calibrate(obs.readings, plan="six", g=True)  # type: ignore[arg-type]
    # Numbers of any kind still work.
    accalib.calibrate(obs.readings, plan="six", g=np.float32(obs.g))
    accalib.calibrate(obs.readings / obs.g, plan="six", g=1)


def test_imucal_section_list_gives_the_intervals() -> None:
    csv = REAL / "imucal_example_ferraris_session.csv"
    sections = REAL / "imucal_example_ferraris_session_list.json"
    seg = accalib.segment(accalib.Recording.read(csv, rate_hz=102.4), plan="six", sections=sections)
    assert len(seg.detection.kept) == 6
    assert [s.samples for s in seg.detection.kept] == [731, 741, 484, 412, 453, 607]
    cal = accalib.calibrate_recording(accalib.Recording.read(csv, rate_hz=102.4), plan="six", g=9.81, sections=sections)
    # imucal 2.6.0's b_a on this session (tests/data/real/README.md).
    assert cal.bias == pytest.approx([0.537117, -0.616203, 0.398867], abs=1e-3)
    with pytest.raises(accalib.InputError, match="not both"):
        accalib.segment(accalib.Recording.read(csv, rate_hz=102.4), sections=sections, segments=sections)


def test_header_less_files_by_index_in_segment() -> None:
    seg = accalib.segment(accalib.Recording.read(REAL / "imu_tk_xsens_acc.txt", time_column="0", accel_columns=(1, 2, 3)))
    assert len(seg.detection.kept) > 20
