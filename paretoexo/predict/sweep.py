"""The epsilon-constraint sweep over predictive solves and the predictive front.

maximise the reduction of muscle effort (or of the metabolic rate) subject to device power
<= epsilon, realised as in the tracking sweep (:mod:`paretoexo.sweep.points`) by bounding
the actuators' torques: the unassisted solve, then the bounds of ``caps_Nm`` from the
largest down (or, with the task's ``sweep_order``, ``"continuation"``: the bounds from the
largest down and the unassisted solve last; ``"rising"``: the unassisted solve, then the
bounds from the smallest up), each solve warm-started from the previous one (its
neighbour on the grid).
Each solve is scored (:mod:`.solve`) and the non-dominated ones are marked with
:func:`paretoexo.sweep.pareto.non_dominated` (f1 = reduction in %, maximised; f2 = mean
positive device power in W/kg, minimised, :func:`mark_front`); a solve that did not
converge, or whose motion is not resolved in time (:mod:`.residuals`), is never on the
front, and its status, iterations and residuals stay in its row.

Cache: ``<cache>/<key>.npz`` (+ ``<key>.sto``, the MocoSolution used to warm-start the
next solve), key = sha256 of the model file, the task (not the sweep's order), the caps,
the solver settings, the guess (the neighbour's key, or "linear"), the OpenSim version and
the code of the modules that decide the result (:data:`RESULT_SOURCES`, their syntax
without docstrings: :func:`paretoexo.io.source.source_digest`), the scheme of
:mod:`paretoexo.verify.run`.
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from paretoexo.errors import InputError
from paretoexo.io.source import source_digest
from paretoexo.io.storage import atomic_write_bytes, atomic_write_text, read_toml, sha256_file
from paretoexo.predict.solve import PredictResult, cap_label, solve_task
from paretoexo.predict.spec import SolverSettings, Task, parse_caps, solver_settings, task_from

RESULT_SOURCES = ("predict/problem.py", "predict/rest.py", "predict/solve.py",
                  "predict/spec.py", "predict/residuals.py", "opensim/probe.py",
                  "opensim/energetics.py")
_ARRAYS = ("time", "q", "qdot", "activation", "excitation", "device_torque", "device_speed",
           "per_muscle_W", "basal_W")
_META = ("caps", "coordinates", "muscles", "actuators", "mass", "success", "status",
         "iterations", "objective", "solve_seconds", "probe_seconds", "warm_started", "options")


@dataclass(frozen=True)
class PredictConfig:
    """A ``studies/predict_*.toml`` file: the sweep's task, its caps and the solver."""

    name: str
    task: Task
    tasks: dict
    caps: list[float]
    settings: SolverSettings
    compare_tracking: bool
    source: str


def load_config(path, task_name: str | None = None, data_root=None) -> PredictConfig:
    """Read and check a predict config (every field; errors name the file and field).
    The solver settings are ``[solver]`` with the chosen task's ``[task.NAME.solver]``
    over them."""
    from paretoexo.config import data_dir

    path = Path(path)
    doc = read_toml(path, "predict config")
    head = doc.get("predict")
    if not isinstance(head, dict):
        raise InputError(path, "predict", "missing: expected a [predict] table")
    tasks_doc = doc.get("task")
    if not isinstance(tasks_doc, dict) or not tasks_doc:
        raise InputError(path, "task", "missing: expected [task.NAME] tables")
    root = Path(data_root) if data_root else data_dir()
    overrides = {n: t.get("solver", {}) if isinstance(t, dict) else {}
                 for n, t in tasks_doc.items()}
    tasks = {n: task_from(path, {k: v for k, v in dict(t, name=n).items() if k != "solver"},
                          root) for n, t in tasks_doc.items()}
    chosen = task_name or head.get("task")
    if chosen not in tasks:
        raise InputError(path, "predict.task", f"is {chosen!r}; expected one of "
                         f"{', '.join(tasks)}")
    if not isinstance(overrides[chosen], dict):
        raise InputError(path, f"task.{chosen}.solver", "expected a table of solver settings")
    _check_task_solver(path, chosen, overrides[chosen])
    return PredictConfig(name=str(head.get("name", path.stem)), task=tasks[chosen],
                         tasks=tasks, caps=parse_caps(path, "predict.caps_Nm",
                                                      head.get("caps_Nm")),
                         settings=solver_settings(path, dict(doc.get("solver") or {},
                                                             **overrides[chosen])),
                         compare_tracking=bool(head.get("compare_tracking", False)),
                         source=str(path))


def _check_task_solver(path: Path, name: str, table: dict) -> None:
    """Check a task's own solver table (and its ``stage`` table) under their own names,
    ``task.NAME.solver.FIELD``: the merged settings' errors would name ``solver.FIELD``."""
    solver_settings(path, {k: v for k, v in table.items() if k != "stage"},
                    f"task.{name}.solver")
    if isinstance(table.get("stage"), dict):
        solver_settings(path, table["stage"], f"task.{name}.solver.stage")


def _source_digest() -> str:
    package = Path(__file__).resolve().parents[1]
    return source_digest(package / name for name in RESULT_SOURCES)


def cache_key(task: Task, caps: dict, settings: SolverSettings, guess: str) -> str:
    import opensim as osim

    doc = {"model": sha256_file(task.model), "task": task.record(),
           "caps": {j: ("inf" if math.isinf(c) else c) for j, c in caps.items()},
           # how much IPOPT prints, whether a later solve refines the mesh and whether
           # the sweep starts from a free-rest helper decide nothing about this solve
           # (a helper's key is in its guess's)
           "solver": {k: v for k, v in settings.record().items()
                      if k not in ("print_level", "refine_rounds", "free_rest_helper")},
           "guess": guess, "opensim": osim.GetVersion(),
           "code": _source_digest()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:32]


def save_result(path: Path, r: PredictResult) -> None:
    meta = {k: getattr(r, k) for k in _META}
    meta["caps"] = {j: ("inf" if math.isinf(c) else c) for j, c in r.caps.items()}
    buf = io.BytesIO()
    np.savez_compressed(buf, __metadata__=np.array(json.dumps(meta)),
                        **{k: getattr(r, k) for k in _ARRAYS})
    atomic_write_bytes(path, buf.getvalue())


def load_result(path: Path) -> PredictResult:
    with np.load(path, allow_pickle=False) as npz:
        meta = json.loads(str(npz["__metadata__"]))
        arrays = {k: npz[k] for k in _ARRAYS}
    meta["caps"] = {j: (math.inf if c == "inf" else float(c)) for j, c in meta["caps"].items()}
    return PredictResult(**meta, **arrays)


def sweep_caps(task: Task, caps: list[float], order: str = "unassisted-first") -> list[dict]:
    """The solve order, each joint of the device alike, duplicates and 0 (= unassisted)
    once: ``"unassisted-first"``: unassisted, then every bound from the largest down;
    ``"continuation"``: every bound from the largest down, then unassisted, so that each
    solve starts from the solution with the next looser bound (a continuation in the
    torque bound, ending at the device held at 0); ``"rising"``: unassisted, then every
    bound from the smallest up, so that each solve starts from the solution with the next
    tighter bound (ending at the largest, or the ideal device)."""
    unassisted = {j: 0.0 for j in task.joints}
    values = sorted({c for c in caps if c > 0}, reverse=(order != "rising"))
    bounds = [{j: cap for j in task.joints} for cap in values]
    return bounds + [unassisted] if order == "continuation" else [unassisted] + bounds


def cached_solve(task: Task, caps: dict, settings: SolverSettings, cache: Path, workdir: Path,
                 previous, previous_key: str, stage=None, hold_rest: bool = True):
    """One solve through the cache (module docstring): (result, key, hit, trajectory).
    A helper stage's key adds the stage to the guess's and has the stage's own settings
    (:meth:`SolverSettings.for_stage`); a solve with its rest start free
    (``hold_rest=False``, :func:`staged_start`) adds ``+free-rest``."""
    import opensim as osim

    guess = previous_key if stage is None else f"{previous_key}+stage{list(stage)}"
    guess += "" if hold_rest else "+free-rest"
    key = cache_key(task, caps, settings if stage is None else settings.for_stage(), guess)
    npz, sto = cache / f"{key}.npz", cache / f"{key}.sto"
    if npz.is_file() and sto.is_file():
        return load_result(npz), key, True, osim.MocoTrajectory(str(sto))
    result, solution = solve_task(task, caps, settings, workdir, previous, stage, hold_rest)
    solution.write(str(sto))
    save_result(npz, result)
    return result, key, False, osim.MocoTrajectory(str(sto))


def _log_solve(log, label: str, result: PredictResult, hit: bool) -> None:
    log(f"  {label}: {'converged' if result.success else 'NOT converged'} "
        f"({result.status}, {result.iterations} iterations, "
        f"{'cached' if hit else f'{result.solve_seconds:.0f} s'}); effort "
        f"{result.muscle_effort:.4f}, metabolic {result.metabolic_W_per_kg:.3f} W/kg, "
        f"device +power {result.positive_power_W_per_kg:.4f} W/kg", flush=True)


def staged_start(config: PredictConfig, caps: dict, cache: Path, workdir: Path, log=print):
    """The helper solves of ``settings.stages`` for the first solve of a sweep, each
    warm-started from the one before (the first from the static guess), then, with
    ``settings.free_rest_helper`` and a rest start, the task's problem with its rest
    start free, refined (:func:`refined_solve`). Returns their rows (label, result, key,
    hit), the last one's (trajectory, key) or (None, "linear") without helpers, and the
    settings on the last helper's mesh."""
    previous, previous_key, rows = None, "linear", []
    settings = config.settings
    for k, stage in enumerate(settings.stages):
        label = f"{cap_label(caps)}_stage{k + 1}"
        result, previous_key, hit, previous = cached_solve(
            config.task, caps, settings, cache, workdir / label, previous,
            previous_key, stage)
        _log_solve(log, f"{label} (reserve weight {stage[0]:g}, tracking {stage[1]:g})",
                   result, hit)
        rows.append((label, result, previous_key, hit))
    if settings.free_rest_helper and config.task.initial_base == "at-rest":
        label = f"{cap_label(caps)}_free_rest"
        result, previous_key, hit, previous, settings = refined_solve(
            config.task, caps, settings, cache, workdir / label, previous, previous_key, log,
            hold_rest=False)
        _log_solve(log, f"{label} (initial activations free)", result, hit)
        rows.append((label, result, previous_key, hit))
    return rows, previous, previous_key, settings


def write_model(task: Task, caps: dict, path: Path) -> Path:
    """The model Moco solved (device included) as a file, for the residuals, the bundle
    and the probe."""
    from paretoexo.predict.problem import build_model, device_caps

    path.parent.mkdir(parents=True, exist_ok=True)
    model, _, _ = build_model(task, device_caps(task, caps), path.parent)
    model.printToXML(str(path))
    return path


def refined_solve(task: Task, caps: dict, settings: SolverSettings, cache: Path,
                  workdir: Path, previous, previous_key: str, log=print, hold_rest=True):
    """:func:`cached_solve`, then while the converged motion is not resolved in time (its
    spline residual beyond the guideline, :mod:`.residuals`), up to
    ``settings.refine_rounds`` times: the mesh split where it is not
    (:func:`paretoexo.predict.mesh.refined_mesh`) and the solve repeated from the last
    solution (``hold_rest``: :func:`cached_solve`). Returns (result, key, hit, trajectory,
    settings of the last solve)."""
    from paretoexo.predict.mesh import interval_errors, refined_mesh
    from paretoexo.predict.residuals import multibody_residuals

    workdir = Path(workdir)
    label = workdir.name
    result, key, hit, trajectory = cached_solve(task, caps, settings, cache, workdir,
                                                previous, previous_key, hold_rest=hold_rest)
    model = None
    for k in range(int(settings.refine_rounds)):
        if not result.success:
            break
        model = model or write_model(task, caps, workdir / f"{label}_model.osim")
        spline = multibody_residuals(model, cache / f"{key}.sto", "speeds")
        ratio = spline.ratio_by_time()
        if ratio.max() <= 1.0:
            break
        errors = interval_errors(settings.mesh_points(), task.duration, spline.time, ratio)
        settings = settings.with_mesh(refined_mesh(settings.mesh_points(), errors))
        log(f"  {label}: not resolved (guideline ratio {ratio.max():.1f} at "
            f"t = {spline.time[ratio.argmax()]:.3f} s); refined to "
            f"{settings.num_mesh_intervals} mesh intervals", flush=True)
        result, key, hit, trajectory = cached_solve(task, caps, settings, cache,
                                                    workdir.with_name(f"{label}_mesh{k + 1}"),
                                                    trajectory, key, hold_rest=hold_rest)
    return result, key, hit, trajectory, settings


def run_sweep(config: PredictConfig, cache: Path, workdir: Path, log=print, stages=None):
    """Every solve of the sweep (cached, warm-started, its mesh refined where its motion
    is not resolved, :func:`refined_solve`): a list of (caps, result, key, hit). Each
    solve starts from the previous one's solution on its mesh. The first starts from the
    helper solves of :func:`staged_start`; their rows are appended to ``stages`` when
    given."""
    cache, workdir = Path(cache), Path(workdir)
    cache.mkdir(parents=True, exist_ok=True)
    out, previous, previous_key = [], None, "linear"
    settings = config.settings
    for caps in sweep_caps(config.task, config.caps, config.task.sweep_order):
        if previous is None:
            helpers, previous, previous_key, settings = staged_start(config, caps, cache,
                                                                     workdir, log)
            if stages is not None:
                stages.extend(helpers)
        label = cap_label(caps)
        result, key, hit, trajectory, settings = refined_solve(
            config.task, caps, settings, cache, workdir / label, previous, previous_key, log)
        _log_solve(log, label, result, hit)
        out.append((caps, result, key, hit))
        previous, previous_key = trajectory, key
    return out


def _cap_text(cap: float) -> str:
    return "" if math.isinf(cap) else f"{cap:g}"


def front_rows(task: Task, solves) -> list[dict]:
    """One row per solve with the Pareto-row column conventions where they apply
    (``*_cap_Nm`` empty = uncapped, ``metabolic_reduction_pct`` against the unassisted
    solve, ``power_W_per_kg`` = f2 of METHOD.md section 5); :func:`mark_front` marks the
    front once the rows say whether each motion is resolved."""
    base = next((r for caps, r, _, _ in solves if not r.actuators), solves[0][1])
    rows = []
    for caps, r, key, hit in solves:
        ok = r.success and base.success
        row = {"task": task.name, "model": task.model.stem, "label": cap_label(caps),
               "config": "none" if not r.actuators else "+".join(task.joints)}
        row.update({f"{j}_cap_Nm": (_cap_text(c) if r.actuators else "") for j, c in caps.items()})
        row.update({
            "success": r.success, "status": r.status, "iterations": r.iterations,
            "objective": r.objective, "solve_seconds": round(r.solve_seconds, 3),
            "cached": hit, "warm_started": r.warm_started,
            "muscle_effort": r.muscle_effort,
            "effort_reduction_pct": 100.0 * (base.muscle_effort - r.muscle_effort)
            / base.muscle_effort if ok else math.nan,
            "metabolic_convention": "whole-body",
            "metabolic_W_per_kg": r.metabolic_W_per_kg,
            "muscle_metabolic_W_per_kg": r.muscle_metabolic_W_per_kg,
            "metabolic_reduction_pct": 100.0 * (base.metabolic_W_per_kg - r.metabolic_W_per_kg)
            / base.metabolic_W_per_kg if ok else math.nan,
            "positive_power_W_per_kg": r.positive_power_W_per_kg,
            "power_W_per_kg": r.power_W_per_kg})
        row.update({f"{j}_peak_torque_Nm": r.peak_torque(j) for j in task.joints})
        row["final_pose_error_deg"] = math.degrees(r.pose_error(task, "final"))
        row.update(mesh_columns(task, r.options))
        row["cache_key"] = key
        rows.append(row)
    return rows


def mesh_columns(task: Task, options: dict) -> dict:
    """The mesh a solve ran on (its settings' record): ``mesh_intervals`` and
    ``shortest_interval_s``, refined where the motion needed it (:func:`refined_solve`)."""
    mesh = options.get("mesh") or ()
    intervals = int(options["num_mesh_intervals"])
    shortest = float(np.min(np.diff(mesh))) if len(mesh) > 1 else 1.0 / intervals
    return {"mesh_intervals": intervals, "shortest_interval_s": shortest * task.duration}


def mark_front(rows: list[dict]) -> list[dict]:
    """``on_front_effort`` and ``on_front_metabolic``: the non-dominated rows (reduction
    maximised, ``positive_power_W_per_kg`` minimised) among those whose solve converged
    and whose motion is ``resolved`` (:mod:`.residuals`: within the residual guideline
    between the collocation points too), with an unassisted row that is both; a motion
    that meets the dynamics only at its collocation points is not a point of the front."""
    from paretoexo.sweep.pareto import non_dominated

    base = next((row for row in rows if row["config"] == "none"), rows[0])

    def valid(row) -> bool:
        return bool(row["success"] and row["resolved"])

    power = [row["positive_power_W_per_kg"] for row in rows]
    for metric, column in (("effort_reduction_pct", "on_front_effort"),
                           ("metabolic_reduction_pct", "on_front_metabolic")):
        f1 = [row[metric] if valid(row) and valid(base) else math.nan for row in rows]
        for row, on in zip(rows, non_dominated(f1, power)):
            row[column] = bool(on)
    return rows


def write_csv(path: Path, rows: list[dict]) -> Path:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.9g}" if isinstance(v, float) else v) for k, v in row.items()})
    return atomic_write_text(path, buf.getvalue())
