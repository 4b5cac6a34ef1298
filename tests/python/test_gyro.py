"""The gyro stage from Python (issue 11, docs/method.md 10.11): a recording with a gyro triad,
calibrate_recording(..., gyro_unit=... | gyro_raw_scale=...), cal.gyro, cal.apply(raw, gyro=...),
the gyro section of the calibration file, and the refusals."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import accalib

REAL = pathlib.Path(__file__).resolve().parents[1] / "data" / "real"

# imucal 2.6.0 on its own session (tests/data/real/README.md).
IMUCAL_B_G = np.array([-0.599669, -0.369843, 0.058774])  # deg/s
IMUCAL_K_G = np.array([1.027924, 0.982428, 0.998310])


def imucal_recording() -> accalib.Recording:
    return accalib.Recording.read(
        REAL / "imucal_example_ferraris_session.csv",
        index_column="n_samples",
        rate_hz=102.4,
        accel_columns=("acc_x", "acc_y", "acc_z"),
        gyro_columns=("gyr_x", "gyr_y", "gyr_z"),
    )


def test_imucal_session_with_its_section_list() -> None:
    cal = accalib.calibrate_recording(
        imucal_recording(),
        plan="six",
        g=9.81,
        sections=REAL / "imucal_example_ferraris_session_list.json",
        gyro_unit="deg/s",
    )
    gyro = cal.gyro
    assert gyro is not None
    assert gyro.unit == "deg/s"
    assert "known-rotations" in gyro.method
    assert np.max(np.abs(gyro.bias - IMUCAL_B_G)) <= 0.01, gyro.bias
    assert np.max(np.abs(gyro.scale_error - (IMUCAL_K_G - 1.0))) <= 3e-3, gyro.scale_error
    assert gyro.matrix.shape == (3, 3) and gyro.cross_axis.shape == (6,)
    assert "GyroCalibration" in repr(gyro)
    # The file keeps the gyro section; loading gives the same gyro back.
    back = accalib.Calibration.from_json(cal.to_json())
    assert back.gyro is not None
    np.testing.assert_array_equal(back.gyro.matrix, gyro.matrix)
    # Correcting both triads: at rest the rate is near zero, and (f, w) keep the rows.
    rec = imucal_recording()
    f, w = cal.apply(rec.accel[:200], gyro=rec.gyro[:200])
    assert f.shape == (200, 3) and w.shape == (200, 3)
    np.testing.assert_allclose(f, cal.apply(rec.accel[:200]))
    np.testing.assert_allclose(w, gyro.apply(rec.gyro[:200], f))
    assert np.max(np.abs(np.mean(w, axis=0))) < math.radians(0.05)


def test_xsens_first_60_percent_from_the_datasheet_scale() -> None:
    rec = accalib.Recording.read(
        REAL / "imu_tk_xsens_acc.txt",
        time_column=0,
        accel_columns=(1, 2, 3),
        gyro_path=REAL / "imu_tk_xsens_gyro.txt",
        raw_units="auto",
    )
    cal = accalib.calibrate_recording(
        rec, plan="auto", g=9.81744, gyro_raw_scale=4770.0, rows="..60%"
    )
    gyro = cal.gyro
    assert gyro is not None and gyro.converged
    assert gyro.unit == "raw"
    # The fitted scale is within a few per cent of the datasheet's 4770 counts per rad/s.
    assert np.all(np.abs(np.diag(gyro.matrix) / 4770.0 - 1.0) < 0.05), gyro.matrix


def test_gyro_refusals_name_what_is_wrong() -> None:
    rec = accalib.Recording.from_arrays(
        np.tile([0.0, 0.0, 9.81], (100, 1)), rate_hz=100.0
    )
    with pytest.raises(accalib.InputError, match="no gyro triad"):
        accalib.calibrate_recording(rec, gyro_unit="rad/s")
    with pytest.raises(accalib.InputError, match="not both"):
        accalib.calibrate_recording(rec, gyro_unit="rad/s", gyro_raw_scale=4770.0)
    with pytest.raises(accalib.InputError, match="positive number of raw units per rad/s"):
        accalib.calibrate_recording(rec, gyro_raw_scale=-1.0)
    with pytest.raises(accalib.InputError, match="latitude is for the gyro stage"):
        accalib.calibrate_recording(rec, latitude=45.0)
    # Rows without the gyro select the accelerometer's rows (issue 19); these 60 constant
    # samples hold no static interval long enough.
    with pytest.raises(accalib.InputError, match="static"):
        accalib.calibrate_recording(rec, rows="..60%")
    with pytest.raises(accalib.InputError, match="gyro unit|rad/s"):
        accalib.calibrate_recording(rec, gyro_unit="furlongs")
    with pytest.raises(accalib.InputError, match="not a row range"):
        accalib.calibrate_recording(rec, gyro_unit="rad/s", rows="sixty")
    cal = accalib.calibrate(
        np.array(
            [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float
        )
        * 9.81,
        plan="six",
        g=9.81,
    )
    assert cal.gyro is None
    with pytest.raises(accalib.InputError, match="this calibration has no gyro"):
        cal.apply(np.zeros((2, 3)), gyro=np.zeros((2, 3)))
