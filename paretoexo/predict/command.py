"""``paretoexo predict CONFIG.toml``: the predictive sweep of a config
(``studies/predict_squat.toml``), its front CSV and, with ``compare_tracking``, the
per-frame QP on every converged predicted motion (:mod:`paretoexo.predict.track`).

    paretoexo predict CONFIG.toml [--task NAME] [--out DIR] [--cache DIR] [--mesh N]

Writes ``DIR/predict_front.csv`` (one row per solve, :func:`.sweep.front_rows`, with the
largest multibody residual of each solution recomputed by OpenSim at the solution's own
accelerations and at those of its speeds' spline, with the residual guideline's verdict,
:mod:`paretoexo.predict.residuals`) and ``DIR/predict_summary.json`` (the rows, the
tracking comparisons, wall times).
"""
from __future__ import annotations

import json
import math
import time as _time
from dataclasses import replace
from pathlib import Path


def add_predict_arguments(subparsers):
    p = subparsers.add_parser("predict", help="predictive squat-to-stand with OpenSim Moco: "
                              "a sweep of device torque bounds and its predictive front")
    p.add_argument("config", help="predict config (TOML), e.g. studies/predict_squat.toml")
    p.add_argument("--task", default=None, help="the [task.NAME] to run (default: "
                   "[predict] task)")
    p.add_argument("--out", default=None, help="output folder (default reports/<name>)")
    p.add_argument("--cache", default=None, help="solve cache (default <out>/cache)")
    p.add_argument("--mesh", type=int, default=None,
                   help="number of mesh intervals (default: the config's [solver])")
    p.set_defaults(func=run_command)


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def run_predict(config, out: Path, cache: Path | None = None, log=print) -> dict:
    """The sweep, the front CSV and (optionally) the tracking comparisons; returns the
    summary document written to ``out/predict_summary.json``."""
    from paretoexo.io.storage import atomic_write_text
    from paretoexo.predict.residuals import multibody_residuals_by
    from paretoexo.predict.solve import cap_label
    from paretoexo.predict.sweep import (front_rows, mark_front, run_sweep, write_csv,
                                         write_model)
    from paretoexo.predict.track import compare

    out = Path(out)
    cache = Path(cache) if cache else out / "cache"
    started = _time.perf_counter()
    helpers = []
    solves = run_sweep(config, cache, out / "work", log=log, stages=helpers)
    rows = front_rows(config.task, solves)
    models = {}
    (out / "work").mkdir(parents=True, exist_ok=True)
    for row, (caps, _, key, _) in zip(rows, solves):
        models[key] = out / "work" / f"{key}_model.osim"
        write_model(config.task, caps, models[key])
        node, spline = multibody_residuals_by(models[key], cache / f"{key}.sto",
                                              ("solution", "speeds"))
        row.update(residual_columns(node))
        row.update(smoothness_columns(spline))
    write_csv(out / "predict_front.csv", mark_front(rows))
    tracking = []
    if config.compare_tracking:
        for caps, result, key, _ in solves:
            label = cap_label(caps)
            if not result.success:
                tracking.append({"label": label, "skipped": "the Moco solve did not converge"})
                continue
            model_file = models[key]
            row = compare(config.task, result, model_file, out / "work" / f"track_{label}")
            tracking.append({"label": label, **row})
            log(f"  tracking vs predictive, {label}: activation RMS difference "
                f"{row['activation_rms_difference']:.3f}, effort QP {row['qp_effort']:.4f} "
                f"vs Moco {row['moco_effort']:.4f}", flush=True)
    summary = {"config": config.source, "name": config.name, "task": config.task.record(),
               "solver": config.settings.record(), "rows": rows, "tracking": tracking,
               "stages": [stage_row(*h) for h in helpers],
               "wall_seconds": _time.perf_counter() - started}
    atomic_write_text(out / "predict_summary.json",
                      json.dumps(_json_safe(summary), indent=1, default=str))
    return summary


def residual_columns(residuals, prefix: str = "largest_residual") -> dict:
    """A solve's largest multibody residual (:mod:`paretoexo.predict.residuals`) as front
    columns ``<prefix>_force_N`` and ``<prefix>_moment_Nm``, each with its coordinate
    (``<prefix>_force_at``, ``<prefix>_moment_at``)."""
    out = {}
    for kind, unit, translational in (("force", "N", True), ("moment", "Nm", False)):
        value, where, _ = residuals.largest(translational)
        out[f"{prefix}_{kind}_{unit}"] = value
        out[f"{prefix}_{kind}_at"] = where
    return out


def smoothness_columns(residuals) -> dict:
    """A solve's residual with the accelerations of the speeds' spline (the motion as a
    smooth curve, :mod:`paretoexo.predict.residuals`): its largest force and moment, the
    worst ratio to the residual guideline and ``resolved`` (within it everywhere). A
    converged solve that is not resolved meets the dynamics only at its collocation points:
    a coarse mesh, or accelerations alternating between points."""
    out = residual_columns(residuals, "spline_residual")
    ratio, where, at = residuals.guideline_ratio()
    out["spline_residual_guideline_ratio"] = ratio
    out["spline_residual_worst_at"] = f"{where} t={at:.3f} s"
    out["resolved"] = bool(ratio <= 1.0)
    return out


def stage_row(label: str, result, key: str, hit: bool) -> dict:
    """A helper solve's summary: IPOPT's outcome and the muscle effort of its iterate."""
    return {"label": label, "success": result.success, "status": result.status,
            "iterations": result.iterations, "objective": result.objective,
            "solve_seconds": round(result.solve_seconds, 3), "cached": hit,
            "muscle_effort": result.muscle_effort, "cache_key": key}


def run_command(args) -> int:
    from paretoexo.errors import InputError
    from paretoexo.predict.sweep import load_config

    config = load_config(args.config, args.task)
    if args.mesh is not None:
        if args.mesh < 2:
            raise InputError("--mesh", str(args.mesh), "expected at least 2 mesh intervals")
        config = replace(config, settings=replace(config.settings,
                                                  num_mesh_intervals=args.mesh))
    out = Path(args.out) if args.out else Path("reports") / config.name
    print(f"predict {config.name}: task {config.task.name} ({config.task.model.name}), "
          f"{config.settings.num_mesh_intervals} mesh intervals", flush=True)
    summary = run_predict(config, out, args.cache)
    failed = [r["label"] for r in summary["rows"] if not r["success"]]
    coarse = [r["label"] for r in summary["rows"] if r["success"] and not r["resolved"]]
    print(f"wrote {out / 'predict_front.csv'} ({len(summary['rows'])} solves"
          + (f"; NOT converged: {', '.join(failed)}" if failed else "")
          + (f"; converged but NOT resolved in time (the spline residual exceeds the "
             f"residual guideline; a finer mesh, or solver.refine_rounds?): "
             f"{', '.join(coarse)}" if coarse else "")
          + ")")
    return 0
