"""The files of a trial's sweep: its Pareto CSV, the muscle impulses and the assistance
profiles (CSV and OpenSim ``.sto``). Every file is written atomically and byte-reproducibly
(:func:`paretoexo.io.storage.atomic_write_bytes`: a temporary file, then a rename);
``durable=False`` leaves the fsync to the caller, who makes a whole folder durable with one
:func:`paretoexo.io.storage.sync_filesystem` (a study's staging folder before its swap)."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from paretoexo.io.storage import atomic_write_text, write_table
from paretoexo.sweep.simulate import PointResult
from paretoexo.sweep.table import PARETO_COLUMNS

#: One float format for every CSV (byte-reproducible, 10 significant digits).
FLOAT_FORMAT = "%.10g"


#: Column names that ``DataFrame.to_csv`` writes as they are (no quoting needed).
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_.\-]+")


def csv_text(frame: pd.DataFrame) -> str:
    """``frame`` as CSV text, every float as :data:`FLOAT_FORMAT`, ``\\n`` line ends: the bytes
    of ``DataFrame.to_csv(index=False, float_format=FLOAT_FORMAT)``. A table of finite and
    infinite floats only (the profiles) is formatted a row at a time (:func:`float_csv_text`),
    any other table by pandas."""
    columns = [str(c) for c in frame.columns]
    if (len(columns) and all(dtype == np.float64 for dtype in frame.dtypes)
            and all(_PLAIN_NAME.fullmatch(c) for c in columns)):
        matrix = frame.to_numpy(float)
        if not np.isnan(matrix).any():
            return float_csv_text(columns, matrix)
    return frame.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n")


def float_csv_text(columns: list[str], matrix: np.ndarray) -> str:
    """A header line and one line per row of the float ``matrix`` (no NaN), each value as
    ``FLOAT_FORMAT % value`` (printf ``%.10g``, as pandas' ``float_format`` applies it)."""
    row = ",".join([FLOAT_FORMAT] * len(columns))
    lines = [",".join(columns)]
    lines += [row % tuple(values) for values in matrix.tolist()]
    return "\n".join(lines) + "\n"


def pareto_frame(rows: list[dict]) -> pd.DataFrame:
    """Rows as a table with the :data:`PARETO_COLUMNS` first, in that order."""
    frame = pd.DataFrame(rows)
    return frame.reindex(columns=PARETO_COLUMNS + [c for c in frame.columns
                                                   if c not in PARETO_COLUMNS])


def write_pareto_csv(path, rows: list[dict], durable: bool = True) -> Path:
    """The Pareto CSV of ``rows``."""
    return atomic_write_text(path, csv_text(pareto_frame(rows)), durable)


def muscle_impulse_frame(results: list[PointResult]) -> pd.DataFrame:
    """Muscle impulse (integral of tendon force over the cycle, N s) of every muscle at every
    point, one row per point: how the device shifts the load between muscles. Muscles in
    alphabetical order (the same whether a result was just solved or read from the cache)."""
    muscles = sorted(results[0].muscle_impulse)
    return pd.DataFrame([[r.point.config, r.point.label, *(r.muscle_impulse[m] for m in muscles)]
                         for r in results], columns=["config", "label", *muscles])


def profile_frame(result: PointResult) -> pd.DataFrame:
    """A point's assistance torques over 0-100 % of the cycle: per actuator, its torque in
    actuator space, the joint torque it applies and the net joint moment (N m)."""
    cols, data = ["percent_cycle"], [np.asarray(result.percent, float)]
    for i, n in enumerate(result.actuator_names):
        cols += [f"{n}_actuator_torque", f"{n}_joint_torque", f"{n}_net_moment"]
        data += [result.torque_profile[:, i], result.joint_profile[:, i], result.net_moments[:, i]]
    return pd.DataFrame(np.column_stack(data).astype(float), columns=cols)


def profile_stem(config: str, label: str, hip_cap=None, knee_cap=None) -> str:
    """The file stem of a point's profiles: configuration, the label the report shows and the
    caps, ``bi_Ae_hip70_knee30``; ``bi_ideal`` for the uncapped device."""
    if hip_cap is None or knee_cap is None or pd.isna(hip_cap) or pd.isna(knee_cap):
        return f"{config}_{label}"
    return f"{config}_{label}_hip{float(hip_cap):g}_knee{float(knee_cap):g}"


def point_profile_stem(point) -> str:
    """:func:`profile_stem` of a :class:`~paretoexo.sweep.points.DesignPoint`."""
    return profile_stem(point.config, point.label, point.hip_cap, point.knee_cap)


def cycle_span(trial) -> tuple:
    """The start time and the duration (s) of a trial's cycle: what its profile files need
    of it (their time axis)."""
    return trial.time[0], trial.duration


def write_profiles(folder, trial, results: list[PointResult], durable: bool = True,
                   frames: dict | None = None) -> list[Path]:
    """A CSV and an OpenSim ``.sto`` (over the cycle's own time axis) per assisted point,
    named by :func:`profile_stem`. ``trial``: the trial, or its :func:`cycle_span`.
    ``frames``: the :func:`profile_frame` of each point where the caller has them, by point
    key (else they are built here)."""
    folder = Path(folder)
    start, duration = trial if isinstance(trial, tuple) else cycle_span(trial)
    written = []
    for r in results:
        if not r.actuator_names:
            continue
        frame = (frames or {}).get(r.point.key)
        frame = profile_frame(r) if frame is None else frame
        stem = point_profile_stem(r.point)
        columns, matrix = [str(c) for c in frame.columns], frame.to_numpy(float)
        written.append(atomic_write_text(folder / f"{stem}.csv", csv_text(frame), durable))
        time = start + r.percent / 100.0 * duration
        written.append(write_table(folder / f"{stem}.sto", time=time, columns=columns[1:],
                                   data=matrix[:, 1:], name=f"ParetoExo assistance {stem} (N m)",
                                   in_degrees=False, durable=durable))
    return written


def write_trial_outputs(folder, trial, results: list[PointResult], rows: list[dict],
                        durable: bool = True, frames: dict | None = None) -> list[Path]:
    """``pareto.csv``, ``muscle_impulse_Ns.csv`` and ``profiles/`` of one trial in ``folder``
    (``durable``, ``trial`` and ``frames`` as :func:`write_profiles` takes them)."""
    folder = Path(folder)
    written = [write_pareto_csv(folder / "pareto.csv", rows, durable),
               atomic_write_text(folder / "muscle_impulse_Ns.csv",
                                 csv_text(muscle_impulse_frame(results)), durable)]
    return written + write_profiles(folder / "profiles", trial, results, durable, frames)


def write_trial_folder(folder, span: tuple, results: list[PointResult], rows: list[dict]) -> int:
    """In a worker process: :func:`write_trial_outputs` into a staging folder (not durable:
    the study makes the whole folder durable before its swap), the trial given by its
    :func:`cycle_span` (the bundle's arrays need not travel). Returns the number of files
    written."""
    return len(write_trial_outputs(folder, span, results, rows, durable=False))
