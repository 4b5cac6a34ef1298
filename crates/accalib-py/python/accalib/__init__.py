"""accalib: calibration of accelerometer triads with guaranteed accuracy.

The optimal 18-position plan, the norm measurement that makes rough angular information
enough, closed-form and minimax estimates, the iterated procedure and guaranteed error bounds
(Matasov's method). Everything is computed in Rust (``accalib._accalib``); this package only
re-exports it.

Quickstart::

    import accalib

    obs, truth = accalib.simulate(accalib.Plan.optimal18(), seed=1, stand_error=0.01745)
    cal = accalib.calibrate(obs.readings, plan=obs.plan, g=obs.g)
    corrected = cal.apply(obs.readings)      # (N, 3) specific force, same unit as readings

A whole recording of the session (static intervals found, matched to the plan, calibrated)::

    recording, truth = accalib.simulate_session("optimal18", seed=1, noise=2e-4)
    cal = accalib.calibrate_recording(recording, plan="optimal18", g=truth.g_assumed)
    print(cal.segmentation.summary())        # what the detector saw, kept and rejected

A file: ``accalib.calibrate_recording(accalib.Recording.read("session.csv"))``.
"""

from ._accalib import (
    AccalibError,
    Batch,
    Budget,
    BudgetEntry,
    BudgetUsed,
    Calibration,
    ConvergenceError,
    Design,
    Detection,
    FileError,
    FileIsDirectoryError,
    FileMissingError,
    FilePermissionError,
    GyroCalibration,
    Guaranteed,
    IdentifiabilityError,
    InconsistentPosition,
    InputError,
    IterationRecord,
    Matching,
    NoGuarantee,
    Observations,
    Plan,
    PlanBounds,
    Recording,
    Segment,
    SegmentOptions,
    Segmentation,
    SolverError,
    Truth,
    UnitResult,
    __version__,
    bound,
    calibrate,
    calibrate_many,
    calibrate_recording,
    design,
    import_calibration,
    read_recording,
    read_samples,
    segment,
    simulate,
    simulate_session,
    write_samples,
)

__all__ = [
    "AccalibError",
    "Batch",
    "Budget",
    "BudgetEntry",
    "BudgetUsed",
    "Calibration",
    "ConvergenceError",
    "Design",
    "Detection",
    "FileError",
    "FileIsDirectoryError",
    "FileMissingError",
    "FilePermissionError",
    "GyroCalibration",
    "Guaranteed",
    "IdentifiabilityError",
    "InconsistentPosition",
    "InputError",
    "IterationRecord",
    "Matching",
    "NoGuarantee",
    "Observations",
    "Plan",
    "PlanBounds",
    "Recording",
    "Segment",
    "SegmentOptions",
    "Segmentation",
    "SolverError",
    "Truth",
    "UnitResult",
    "__version__",
    "bound",
    "calibrate",
    "calibrate_many",
    "calibrate_recording",
    "design",
    "import_calibration",
    "read_recording",
    "read_samples",
    "segment",
    "simulate",
    "simulate_session",
    "write_samples",
]
