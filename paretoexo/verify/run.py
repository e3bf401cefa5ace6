"""Verify design points of a trial with OpenSim's dynamic solvers, cached, against the QP.

Methods (:data:`METHODS`): ``moco`` (:func:`paretoexo.verify.moco.solve_point`, OpenSim's
MocoInverse) and ``cmc`` (:func:`paretoexo.verify.cmc.solve_point`, OpenSim's CMCTool),
each scored by OpenSim's Umberger probe. :func:`verify_point` reads one point's solve from
the cache and sets beside it the QP's own result for the same point
(:func:`paretoexo.sweep.simulate.simulate`, default options) and every method's
per-muscle metabolic rates. :func:`verify` solves the missing (method, point) pairs in
parallel (joblib, one process each), then builds the rows and adds each assisted point's
saving against the unassisted one of the same method. A solve that fails is reported in
its row (``error``) and never cached; the other points go on.

Cache: ``<cache>/<key>.npz``, key = sha256 of the bundle file, the point, the method's
options (and the files its set-up reads), the OpenSim version and the source of the modules
that decide the result (:data:`RESULT_SOURCES`); a run takes tens of seconds to minutes, a
hit milliseconds.

Besides the probe on each method's own muscles, each row carries
``qp_energetics_W_per_kg``: the QP's own energetics (:func:`paretoexo.core.metabolics.metabolics`
on the bundle's rigid-tendon Millard fibre states) fed with the method's activations and
excitations at the bundle's frames. The two split a gap between the methods into the
muscles' recruitment (same energetics, different activations) and the muscle model the
energetics are evaluated on.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import time as _time
import traceback
from pathlib import Path

import numpy as np

from paretoexo.io.source import source_digest
from paretoexo.io.storage import sha256_file
from paretoexo.sweep.points import DesignPoint
from paretoexo.verify.cmc import CmcOptions, CmcPointResult
from paretoexo.verify.moco import MocoOptions, MocoPointResult

#: Muscle groups whose change the report lists (Rajagopal 2016 and gait2392-family names).
GROUPS = {"vasti": ("vasint", "vaslat", "vasmed", "vasti", "vas_int", "vas_lat", "vas_med"),
          "rectus femoris": ("recfem", "rect_fem"),
          "hamstrings": ("bflh", "semimem", "semiten", "hamstrings", "semimem", "bifemlh"),
          "gluteus maximus": ("glmax1", "glmax2", "glmax3", "glut_max"),
          "iliopsoas": ("iliacus", "psoas", "iliopsoas"),
          "plantarflexors": ("soleus", "gasmed", "gaslat", "gastroc", "med_gas", "lat_gas")}

#: The verification methods: name -> (options class, result class, display name).
METHODS = {"moco": (MocoOptions, MocoPointResult, "MocoInverse"),
           "cmc": (CmcOptions, CmcPointResult, "CMC")}

_MOCO_ARRAYS = ("time", "activation", "excitation", "device_torque", "device_power",
                "per_muscle_W")

#: The modules that decide a cached result, per method (the set-up, the device, the probe,
#: the muscles).
RESULT_SOURCES = {"moco": ("verify/moco.py", "verify/model.py", "opensim/probe.py",
                           "opensim/strength.py"),
                  "cmc": ("verify/cmc.py", "verify/cmc_setups.toml", "verify/model.py",
                          "verify/moco.py", "opensim/probe.py", "opensim/strength.py")}


def method_of(o) -> str:
    for name, (cls, _, _) in METHODS.items():
        if isinstance(o, cls):
            return name
    raise TypeError(f"not verification options: {o!r}")


def _source_digest(method: str = "moco") -> str:
    package = Path(__file__).resolve().parents[1]
    return source_digest(package / name for name in RESULT_SOURCES[method])


def _setup_files(trial, o) -> dict:
    """sha256 of the files a CMC set-up reads (tasks, reserves, constraints)."""
    from paretoexo.verify.cmc import pipeline_setup

    s = pipeline_setup(trial, o)
    return {k: sha256_file(s[k]) for k in ("tasks", "actuators", "constraints") if s.get(k)}


def cache_key(trial_path, point: DesignPoint, o, trial=None) -> str:
    """The cache key of ``point`` solved with options ``o`` (the method follows from
    their class); MocoInverse keys are those of earlier releases."""
    import opensim as osim

    method = method_of(o)
    doc = {"bundle": sha256_file(trial_path), "config": point.config, "caps": point.caps,
           "options": o.record(), "opensim": osim.GetVersion(), "code": _source_digest(method)}
    if method == "moco":
        doc["paths"] = sha256_file(o.paths) if o.paths else None
    else:
        from paretoexo.io.trial import Trial

        doc["method"] = method
        doc["setup_files"] = _setup_files(trial or Trial.load(trial_path), o)
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:32]


def _arrays_of(cls) -> tuple:
    return getattr(cls, "ARRAYS", _MOCO_ARRAYS)


def _save(path: Path, r) -> None:
    arrays = _arrays_of(type(r))
    meta = {f.name: getattr(r, f.name) for f in dataclasses.fields(r) if f.name not in arrays}
    meta["__class__"] = type(r).__name__
    buf = io.BytesIO()
    np.savez_compressed(buf, __metadata__=np.array(json.dumps(meta, default=float)),
                        **{k: getattr(r, k) for k in arrays})
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{id(buf)}.tmp")
    tmp.write_bytes(buf.getvalue())
    tmp.replace(path)


def _load(path: Path):
    with np.load(path, allow_pickle=False) as npz:
        meta = json.loads(str(npz["__metadata__"]))
        cls = {c.__name__: c for _, c, _ in METHODS.values()}[meta.pop("__class__",
                                                                        "MocoPointResult")]
        arrays = {k: npz[k] for k in _arrays_of(cls)}
    return cls(**meta, **arrays)


def group_rates(muscles, per_muscle_W_per_kg) -> dict[str, float]:
    """Summed rate (W/kg) of each :data:`GROUPS` group present (both legs)."""
    out = {}
    for group, stems in GROUPS.items():
        idx = [i for i, m in enumerate(muscles) if m.rsplit("_", 1)[0] in stems]
        if idx:
            out[group] = float(np.sum(np.asarray(per_muscle_W_per_kg)[idx]))
    return out


def qp_result(trial, point: DesignPoint) -> dict:
    """The QP's own result for ``point``: muscles-only W/kg, device scores, per-group rates."""
    from paretoexo.core.metabolics import metabolics
    from paretoexo.core.solve import solve
    from paretoexo.sweep.simulate import simulate

    started = _time.perf_counter()
    r = simulate(trial, point)
    sol = solve(trial, config=point.config, caps=point.caps)
    per_muscle = metabolics(trial, sol.activations,
                            fibres=sol.fibres).per_muscle_average_per_kg
    return {"muscles_W_per_kg": r.muscle_metabolic_W_per_kg,
            "whole_body_W_per_kg": r.metabolic_W_per_kg,
            "device": None if r.power is None else
            {"power_W_per_kg": r.power.power, "peak_torque_Nm": r.power.peak_torque,
             "rms_torque_Nm": r.power.rms_torque},
            "reserve_rms_Nm": r.reserve_rms_Nm, "groups_W_per_kg": group_rates(trial.muscles, per_muscle),
            "seconds": _time.perf_counter() - started}


def _frames(trial, idx):
    """The bundle restricted to frames ``idx`` (per-frame arrays only)."""
    from dataclasses import replace

    from paretoexo.io.trial import FRAME_COORD, FRAME_MUSCLE

    return replace(trial, **{k: np.asarray(getattr(trial, k))[idx]
                             for k in ("time",) + FRAME_COORD + ("moment_arms",) + FRAME_MUSCLE})


def qp_window(trial, point: DesignPoint, window) -> dict:
    """The QP's muscle rate averaged over the bundle's frames inside ``window`` (an OpenSim
    solve of that window is compared with it): the per-frame QP of the whole cycle, its
    energetics (:func:`paretoexo.core.metabolics.metabolics`, at the solution's own fibre
    states) on those frames."""
    from paretoexo.core.metabolics import metabolics
    from paretoexo.core.solve import solve

    t0, t1 = float(window[0]), float(window[1])
    idx = np.flatnonzero((trial.time >= t0 - 1e-9) & (trial.time <= t1 + 1e-9))
    sol = solve(trial, config=point.config, caps=point.caps)
    fibres = None if sol.fibres is None else {k: np.asarray(v)[idx] for k, v in sol.fibres.items()}
    m = metabolics(_frames(trial, idx), np.asarray(sol.activations)[idx], fibres=fibres)
    return {"muscles_W_per_kg": m.muscles_average_per_kg,
            "groups_W_per_kg": group_rates(trial.muscles, m.per_muscle_average_per_kg),
            "window": [float(trial.time[idx[0]]), float(trial.time[idx[-1]])]}


def device_summary(trial, point: DesignPoint, r) -> dict | None:
    """Device scores of a solved point: torques from the method, actuator speeds by the
    device map (as the QP's), and OpenSim's own actuator power."""
    from paretoexo.core.device import build_device
    from paretoexo.sweep.scores import device_power
    from paretoexo.verify.moco import trial_kinematics_at

    if not r.actuators:
        return None
    device = build_device(trial, point.config, point.caps)
    _, qdot = trial_kinematics_at(trial, r.time)
    scores = device_power(r.time, r.device_torque, device.actuator_velocities(qdot),
                          r.actuators, trial.mass, point.caps)
    duration = r.time[-1] - r.time[0]
    opensim_power = {a: float(np.trapezoid(np.abs(r.device_power[:, j]), r.time)
                              / duration / trial.mass) for j, a in enumerate(r.actuators)}
    return {"power_W_per_kg": scores.power, "peak_torque_Nm": scores.peak_torque,
            "rms_torque_Nm": scores.rms_torque,
            "max_abs_torque_per_actuator_Nm":
                {a: float(np.max(np.abs(r.device_torque[:, j])))
                 for j, a in enumerate(r.actuators)},
            "opensim_abs_power_W_per_kg_per_actuator": opensim_power}


def method_summary(trial, point: DesignPoint, r) -> dict:
    """The numbers of a solved point (either method): muscles W/kg, the QP's energetics on
    its activations, groups, device, solver diagnostics."""
    per_muscle = r.per_muscle_average_W_per_kg(trial.mass)
    qp_energetics = qp_energetics_of(trial, r)
    out = {"muscles_W_per_kg": r.muscles_W_per_kg,
           "qp_energetics_W_per_kg": qp_energetics.muscles_average_per_kg,
           "qp_energetics_groups_W_per_kg": group_rates(
               trial.muscles, qp_energetics.per_muscle_average_per_kg),
           "whole_body_W_per_kg": r.muscles_W_per_kg + r.basal_W_per_kg,
           "groups_W_per_kg": group_rates(r.muscles, per_muscle),
           "reserve_rms_Nm": r.reserve_rms_Nm, "success": r.success,
           "solve_seconds": r.solve_seconds, "samples": int(len(r.time)),
           "options": r.options, "device": device_summary(trial, point, r)}
    if isinstance(r, MocoPointResult):
        out.update(objective=r.objective, iterations=r.iterations,
                   probe_seconds=r.probe_seconds, mesh_points=int(len(r.time)))
    else:
        out.update(residual_force_rms_N=r.residual_force_rms_N,
                   residual_moment_rms_Nm=r.residual_moment_rms_Nm,
                   max_tracking_error_deg=r.max_tracking_error_deg, setup=r.setup)
    return out


#: The name earlier releases gave :func:`method_summary`.
moco_summary = method_summary
def qp_energetics_of(trial, r: MocoPointResult):
    """The QP's energetics on Moco's activations and excitations, linearly interpolated at
    the bundle's frames inside the solved window (the whole cycle by default)."""
    from paretoexo.core.metabolics import metabolics

    inside = (trial.time >= r.time[0] - 1e-9) & (trial.time <= r.time[-1] + 1e-9)
    if not np.all(inside):
        return _window_energetics(trial, r, inside)

    def at_frames(values):
        return np.clip(np.column_stack([np.interp(trial.time, r.time, values[:, i])
                                        for i in range(values.shape[1])]), 0.0, 1.0)

    return metabolics(trial, at_frames(r.activation), at_frames(r.excitation))


def _window_energetics(trial, r, inside):
    """As :func:`qp_energetics_of`, on the bundle's frames inside a solved window."""
    from paretoexo.core.metabolics import metabolics

    part = _frames(trial, np.flatnonzero(inside))

    def at_frames(values):
        return np.clip(np.column_stack([np.interp(part.time, r.time, values[:, i])
                                        for i in range(values.shape[1])]), 0.0, 1.0)

    return metabolics(part, at_frames(r.activation), at_frames(r.excitation))


def _as_method_options(o) -> dict:
    """``{method: options}`` from one options object, a sequence of them or a dict."""
    if isinstance(o, dict):
        return {method_of(v): v for v in o.values()}
    if isinstance(o, (list, tuple)):
        return {method_of(v): v for v in o}
    return {method_of(o): o}


def solve_to_cache(trial_path, point: DesignPoint, o, path: Path, workdir: Path) -> str | None:
    """Solve one (method, point) and store it at ``path``; None, or the error's message
    (a failed solve is not cached). Runs in a worker process."""
    import os

    from paretoexo.io.trial import Trial
    from paretoexo.verify import cmc, moco

    method = method_of(o)
    solver = {"moco": moco.solve_point, "cmc": cmc.solve_point}[method]
    work = Path(workdir) / f"{method}_{point.key}"
    work.mkdir(parents=True, exist_ok=True)
    old = os.getcwd()
    os.chdir(work)        # OpenSim writes opensim.log into the working folder
    try:
        trial = Trial.load(trial_path)
        _save(Path(path), solver(trial, point.config, point.caps, o, work))
        return None
    except Exception as exc:          # reported in the row, never hidden
        return f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=3)}"
    finally:
        os.chdir(old)


def solve_missing(trial_path, trial, points, methods: dict, cache: Path, workdir: Path,
                  jobs: int = 1, log=print) -> dict:
    """Solve every (method, point) not in the cache, ``jobs`` at a time (joblib processes);
    returns ``{(method, point.key): (cache path, was cached, error or None, wall s)}``."""
    from joblib import Parallel, delayed

    from paretoexo.errors import InputError

    plan, todo = {}, []
    for p in points:
        for method, o in methods.items():
            try:
                path = Path(cache) / f"{cache_key(trial_path, p, o, trial)}.npz"
            except InputError as exc:     # a set-up that cannot be read: the row says so
                plan[(method, p.key)] = [None, False, f"InputError: {exc}", 0.0]
                log(f"  {METHODS[method][2]} {p.key}: FAILED: {exc}", flush=True)
                continue
            plan[(method, p.key)] = [path, path.is_file(), None, 0.0]
            if not path.is_file():
                todo.append((method, p, o, path))
    if todo:
        log(f"  solving {len(todo)} of {len(plan)} (method, point) pairs, {jobs} at a time: "
            + ", ".join(f"{m}:{p.key}" for m, p, _, _ in todo), flush=True)

    def timed(p, o, path):
        started = _time.perf_counter()
        return solve_to_cache(trial_path, p, o, path, workdir), _time.perf_counter() - started

    if jobs > 1 and len(todo) > 1:      # workers that end with this process (a kill)
        from joblib import parallel_config

        from paretoexo.study.workers import worker_options

        with parallel_config(backend="loky", n_jobs=min(jobs, len(todo)), **worker_options()):
            out = Parallel()(delayed(timed)(p, o, path) for _, p, o, path in todo)
    else:
        out = [timed(p, o, path) for _, p, o, path in todo]
    for (method, p, _, _), (error, seconds) in zip(todo, out):
        plan[(method, p.key)][2:] = [error, seconds]
        log(f"  {METHODS[method][2]} {p.key}: " + (f"FAILED: {error.splitlines()[0]}"
                                                   if error else f"solved in {seconds:.0f} s"),
            flush=True)
    return plan


def verify_point(trial, trial_path, point: DesignPoint, o, cache: Path, workdir: Path,
                 solved: dict | None = None) -> dict:
    """One point: every method (cached; solved here if ``solved`` lacks it) and the QP,
    with each method's difference from the QP."""
    methods = _as_method_options(o)
    if solved is None:
        solved = solve_missing(trial_path, trial, [point], methods, cache, workdir)
    row = {"point": point.key, "label": point.label, "config": point.config,
           "caps": point.caps, "qp": qp_result(trial, point), "methods": list(methods),
           "differences_W_per_kg": {}}
    window = next((o.window for o in methods.values() if o.window is not None), None)
    if window is not None:
        row["qp_window"] = qp_window(trial, point, window)
    for method in methods:
        path, hit, error, seconds = solved[(method, point.key)]
        if error is not None:
            row[method] = {"error": error, "success": False, "wall_seconds": seconds}
            continue
        row[method] = method_summary(trial, point, _load(path))
        row[method]["cached"] = hit
        qp = row.get("qp_window", row["qp"])     # like with like: the same window
        row["differences_W_per_kg"][method] = (row[method]["muscles_W_per_kg"]
                                               - qp["muscles_W_per_kg"])
    row["cached"] = all(row[m].get("cached", False) for m in methods)
    if "moco" in row["differences_W_per_kg"]:
        row["difference_W_per_kg"] = row["differences_W_per_kg"]["moco"]
    return row


def _saving(base: dict, x: dict) -> None:
    x["saving_W_per_kg"] = base["muscles_W_per_kg"] - x["muscles_W_per_kg"]
    x["saving_percent"] = 100.0 * x["saving_W_per_kg"] / base["muscles_W_per_kg"]
    x["group_change_percent"] = {
        g: 100.0 * (x["groups_W_per_kg"][g] - v) / v if v > 0 else math.nan
        for g, v in base["groups_W_per_kg"].items()}


def add_savings(rows: list[dict]) -> list[dict]:
    """Each assisted row's saving against the unassisted row (same method): W/kg and % of
    the unassisted muscle cost; also per group. A method that failed on either has none."""
    base = next((r for r in rows if r["config"] == "none"), None)
    if base is None:
        return rows
    for r in rows:
        _saving(base["qp"], r["qp"])
        if "qp_window" in r and "qp_window" in base:
            _saving(base["qp_window"], r["qp_window"])
        for method in r.get("methods", ["moco"]):
            b, x = base.get(method, {}), r.get(method, {})
            if "error" in b or "error" in x or not b or not x:
                continue
            _saving(b, x)
            x["qp_energetics_saving_W_per_kg"] = b["qp_energetics_W_per_kg"] \
                - x["qp_energetics_W_per_kg"]
            x["qp_energetics_saving_percent"] = 100.0 * x["qp_energetics_saving_W_per_kg"] \
                / b["qp_energetics_W_per_kg"]
    return rows


def verify(trial_path, points, o, cache: Path, workdir: Path, log=print,
           jobs: int = 1) -> list[dict]:
    """Every point with every method of ``o`` (one options object, or several: MocoOptions,
    CmcOptions), the unassisted point first if absent: the missing solves in parallel
    (:func:`solve_missing`), then :func:`verify_point` rows and :func:`add_savings`."""
    from paretoexo.io.trial import Trial

    trial_path = Path(trial_path)
    trial = Trial.load(trial_path)
    methods = _as_method_options(o)
    points = list(points)
    if not any(p.config == "none" for p in points):
        points.insert(0, DesignPoint("none", None, None, "unassisted"))
    solved = solve_missing(trial_path, trial, points, methods, cache, workdir, jobs, log)
    rows = []
    for p in points:
        started = _time.perf_counter()
        row = verify_point(trial, trial_path, p, methods, cache, workdir, solved)
        row["wall_seconds"] = _time.perf_counter() - started + sum(
            solved[(m, p.key)][3] for m in methods)
        rows.append(row)
        parts = [f"{METHODS[m][2]} " + ("failed" if "error" in row[m] else
                                        f"{row[m]['muscles_W_per_kg']:.3f} W/kg")
                 for m in methods]
        log(f"  {p.key}: " + ", ".join(parts) + f", QP {row['qp']['muscles_W_per_kg']:.3f} W/kg",
            flush=True)
    return add_savings(rows)


def failures(rows) -> list[str]:
    """``"<method> <point>: <first line of the error>"`` for every failed solve."""
    return [f"{METHODS[m][2]} {r['point']}: {r[m]['error'].splitlines()[0]}"
            for r in rows for m in r.get("methods", []) if "error" in r.get(m, {})]
