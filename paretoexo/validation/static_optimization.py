"""Our unassisted redundancy QP versus OpenSim's own StaticOptimization on the same trial.

Used by ``scripts/compare_static_optimization.py [BUNDLE ...] [--out reports/examples]``
(which prints :func:`compare`'s figures per bundle), ``tests/test_solve.py`` and
``benchmarks/solve.py``.

For each bundle, OpenSim's ``AnalyzeTool`` runs a ``StaticOptimization`` analysis
(``use_muscle_physiology`` on, activation exponent 2) on the model, motion, external loads
and coordinate filter the bundle was prepared from (its ``sources`` and ``options``),
over the bundle's cycle. Like with like:

* reserves: a ``CoordinateActuator`` of optimal force 1 N m (control unbounded) on every
  coordinate of the bundle that a muscle crosses, so OpenSim's cost (tau / 1 N m)^2 is our
  (tau_r / w_r)^2 with w_r = 1 N m; on the coordinates no muscle crosses (pelvis, lumbar,
  arms) they decouple in both, and there they get 100 N m: the weight cannot change the
  muscle solution, and with 1 N m on Rajagopal's light forearms IPOPT's constraint
  Jacobian is badly scaled;
* passive forces: StaticOptimization overrides each muscle's whole tension with
  ``a * calcInextensibleTendonActiveFiberForce(s, 1)`` (StaticOptimizationTarget::
  computeAcceleration), i.e. it leaves passive fibre force out; we therefore compare our
  QP with ``passive=False`` (and report the passive=True difference too);
* bounds: OpenSim's lower bound is each muscle's ``min_control`` (0.01 in these models);
  the reference model copy sets it to 0, the bound of our QP;
* force capacity: SO's capacity is ``Muscle::calcInextensibleTendonActiveFiberForce(s, 1)``;
  for Millard2012 muscles that (deprecated) code path uses its own force-velocity curve
  object and gives more than the muscle's reported F0 fl fv cos(alpha) (the bundle's
  ``force_capacity``): soleus_r of gait10dof18musc at frame 10, 6267 N against 5609 N, the
  same fl, fv multiplier, fibre length, velocity and pennation. :func:`opensim_muscle_data`
  evaluates SO's capacity at every bundle frame; the comparison reports both our QP on the
  bundle's capacities (the pipeline) and our QP on SO's capacities (the optimiser, like
  with like: the thresholds apply there);
* frames where OpenSim's IPOPT reports failure ("could not find a solution", read from
  its log) are listed and left out of the RMS;
* moment arms: SO's constraint matrix comes from the model's dynamics, i.e. OpenSim's own
  moment arms; :func:`opensim_muscle_data` evaluates ``Muscle::computeMomentArm`` at every
  frame, the like-with-like QP uses them, and muscles whose bundle moment arm differs by
  more than 2 mm are listed;
* net moments: SO balances the accelerations of its own spline of the motion; the net
  moments it implies (its muscles on its capacities plus its reserves) are compared with
  the bundle's ID moments, and our QP is also solved on those (the optimiser alone);
* tendons rigid: the model copy sets ``ignore_tendon_compliance`` where the muscle type
  has it, as the bundle's prepare did (SO's force capacity assumes an inextensible tendon
  anyway);
* the optimiser keeps OpenSim's defaults (convergence 1e-4, 100 iterations; ``--tight``
  asks 1e-8 and 1000, which IPOPT often cannot reach and which costs ~10x the time).

:func:`compare` gives, per bundle, the median and maximum over muscles of the RMS
activation difference (the acceptance bounds are 0.02 and 0.05), the muscles outside 0.02,
and the wall times.
"""
from __future__ import annotations

import math
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from paretoexo.core.solve import solve
from paretoexo.errors import InputError
from paretoexo.io.storage import read_table, sha256_file
from paretoexo.io.trial import Trial
from paretoexo.opensim.dynamics import external_loads_for
from paretoexo.opensim.ik import inverse_kinematics
from paretoexo.opensim.strength import apply_trial_muscles


def _source_item(trial: Trial, role: str) -> dict:
    for item in trial.metadata.get("sources", []):
        if item.get("role") == role:
            return item
    raise InputError(trial.source, f"metadata 'sources' role '{role}'",
                     "missing; the bundle does not say which file it was prepared from")


def motion_file(trial: Trial, workdir: Path) -> Path:
    """The motion the bundle was prepared from. Where prepare computed IK itself (role
    'motion (IK computed)', not kept), rerun OpenSim's IK with the recorded markers and
    setup; the sha256 of the result is checked against the recorded one."""
    roles = [item.get("role", "") for item in trial.metadata.get("sources", [])]
    if "motion" in roles:
        return trial.source_path("motion")
    computed = [r for r in roles if r.startswith("motion (IK computed")]
    if not computed:
        raise InputError(trial.source, "metadata 'sources'", "names no motion")
    recorded = _source_item(trial, computed[0])
    out = inverse_kinematics(trial.source_path("model"), trial.source_path("markers"),
                             trial.source_path("ik_setup"), workdir)
    if sha256_file(out) != recorded.get("sha256"):
        print("  note: recomputed IK differs from the bundle's (sha256); q compared below",
              file=sys.stderr)
    return out


def reference_model(trial: Trial, workdir: Path, residual_force: float = 100.0) -> Path:
    """The bundle's model with reserve CoordinateActuators on every bundle coordinate
    (1 N m where a muscle crosses, ``residual_force`` on the others, which decouple, so
    their weight cannot change the muscle solution and a stronger one keeps IPOPT's
    problem well scaled), muscle min_control 0, rigid tendons and the bundle's F0 and vmax,
    written to ``workdir``."""
    crossed = np.max(np.abs(trial.moment_arms), axis=(0, 2)) >= 1e-6
    import opensim as osim

    model = osim.Model(str(trial.source_path("model")))
    apply_trial_muscles(model, trial)    # the bundle's F0 and vmax (muscle_scaling)
    for i in range(model.getMuscles().getSize()):
        mus = model.getMuscles().get(i)
        typed = osim.Millard2012EquilibriumMuscle.safeDownCast(mus)
        if typed is not None:
            typed.set_ignore_tendon_compliance(True)
            typed.set_minimum_activation(0.0)   # allowed with a rigid tendon
        mus.setMinControl(0.0)
    for name, muscle_driven in zip(trial.coordinates, crossed):
        act = osim.CoordinateActuator(name)
        act.setName(f"reserve_{name}")
        act.setOptimalForce(1.0 if muscle_driven else float(residual_force))
        act.setMinControl(-math.inf)
        act.setMaxControl(math.inf)
        model.addForce(act)
    model.finalizeConnections()
    out = workdir / "so_model.osim"
    model.printToXML(str(out))
    return out


def opensim_muscle_data(trial: Trial, model_file, coordinates=None):
    """What SO itself uses at every bundle frame, on the reference model copy: each
    muscle's force at full activation, ``calcInextensibleTendonActiveFiberForce(s, 1)``
    (n x m, N), and OpenSim's moment arms ``Muscle::computeMomentArm`` (n x c x m, m) about
    ``coordinates`` (indices into the bundle's; default those some bundle moment arm
    crosses; zero elsewhere)."""
    import opensim as osim

    if coordinates is None:
        coordinates = [int(k) for k in
                       np.flatnonzero(np.max(np.abs(trial.moment_arms), axis=(0, 2)) >= 1e-6)]
    model = osim.Model(str(model_file))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    capacity = np.zeros((trial.n_frames, len(trial.muscles)))
    arms = np.zeros_like(trial.moment_arms)
    for f in range(trial.n_frames):
        for k, name in enumerate(trial.coordinates):
            coords.get(name).setValue(state, float(trial.q[f, k]), False)
            coords.get(name).setSpeedValue(state, float(trial.qdot[f, k]))
        model.assemble(state)
        model.realizeVelocity(state)
        for i, name in enumerate(trial.muscles):
            mus = muscles.get(name)
            capacity[f, i] = mus.calcInextensibleTendonActiveFiberForce(state, 1.0)
            for k in coordinates:
                arms[f, k, i] = mus.computeMomentArm(state, coords.get(trial.coordinates[k]))
    return capacity, arms


def run_opensim_so(trial: Trial, workdir, convergence: float = 1e-4,
                   max_iterations: int = 100, residual_force: float = 100.0) -> dict:
    """OpenSim StaticOptimization on the bundle's cycle. Returns time (s), activations
    (n x m, bundle muscle order, at the bundle's frames), reserves (n x c) and the wall
    time of ``AnalyzeTool.run`` (s)."""
    import opensim as osim

    workdir = Path(workdir).resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    model_file = reference_model(trial, workdir, residual_force)
    loads = external_loads_for(trial.source_path("external_loads"), trial.source_path("grf"),
                               workdir)
    filter_hz = trial.metadata.get("options", {}).get("filter_hz")
    tool = osim.AnalyzeTool()
    tool.setName("so")
    tool.setModelFilename(str(model_file))
    tool.setCoordinatesFileName(str(motion_file(trial, workdir)))
    tool.setLowpassCutoffFrequency(-1.0 if filter_hz is None else float(filter_hz))
    tool.setExternalLoadsFileName(str(loads))
    tool.setInitialTime(float(trial.time[0]) - 1e-6)
    tool.setFinalTime(float(trial.time[-1]) + 1e-6)
    tool.setResultsDir(str(workdir))
    so = osim.StaticOptimization()
    so.setUseMusclePhysiology(True)
    so.setActivationExponent(2.0)
    so.setConvergenceCriterion(float(convergence))
    so.setMaxIterations(int(max_iterations))
    so.setStartTime(float(trial.time[0]) - 1e-6)
    so.setEndTime(float(trial.time[-1]) + 1e-6)
    tool.updAnalysisSet().cloneAndAppend(so)
    setup = workdir / "so_setup.xml"
    tool.printToXML(str(setup))
    runner = osim.AnalyzeTool(str(setup), True)
    old = os.getcwd()
    os.chdir(workdir)          # OpenSim writes opensim.log into the working folder
    log = workdir / "so_run.log"
    log.unlink(missing_ok=True)
    osim.Logger.removeFileSink()
    osim.Logger.addFileSink(str(log))
    try:
        start = time.perf_counter()
        try:
            ok = runner.run()
        except RuntimeError as exc:
            tail = log.read_text().strip().splitlines()[-6:] if log.is_file() else []
            raise InputError(model_file, "StaticOptimization",
                             f"OpenSim's AnalyzeTool failed: {exc}; log: {' | '.join(tail)}") from None
        wall = time.perf_counter() - start
    finally:
        osim.Logger.removeFileSink()
        os.chdir(old)
    failed = [float(m) for m in re.findall(r"could not find a solution at time = ([-0-9.eE+]+?)\.?\s",
                                            log.read_text())]
    out = workdir / "so_StaticOptimization_activation.sto"
    if not ok or not out.is_file():
        raise InputError(model_file, "StaticOptimization", "OpenSim's AnalyzeTool failed")
    table = read_table(out)
    # the activation file holds control = force / optimal force for CoordinateActuators
    crossed = np.max(np.abs(trial.moment_arms), axis=(0, 2)) >= 1e-6
    forces = np.where(crossed, 1.0, float(residual_force))
    rows = [int(np.argmin(np.abs(table.time - t))) for t in trial.time]
    gap = float(np.max(np.abs(table.time[rows] - trial.time)))
    failed_rows = np.array([any(abs(t - f) < 1e-4 for f in failed) for t in table.time[rows]])
    return {"time": table.time[rows], "time_gap": gap, "model_file": str(model_file),
            "failed": failed_rows,
            "activations": np.column_stack([table.column(m)[rows] for m in trial.muscles]),
            "reserves": np.column_stack([table.column(f"reserve_{c}")[rows] * optimal
                                         for c, optimal in zip(trial.coordinates, forces)]),
            "wall_time": wall, "frames": len(table.time)}


def _rms_per_muscle(ours, theirs, frames) -> np.ndarray:
    return np.sqrt(np.mean((ours[frames] - theirs[frames]) ** 2, axis=0))


def compare(trial: Trial, workdir, opensim_result=None, **so_options) -> dict:
    """RMS over the cycle of (ours - OpenSim) activation per muscle. ``like``: our QP on
    SO's own force capacities, without passive force, over the frames OpenSim solved;
    ``pipeline``: our QP on the bundle's capacities without passive force; ``default``:
    the bundle's capacities with passive force on. All with rigid tendons, as SO has them."""
    import dataclasses

    ref = opensim_result or run_opensim_so(trial, workdir, **so_options)
    capacity, arms = opensim_muscle_data(trial, ref["model_file"])
    same = dataclasses.replace(trial, force_capacity=capacity, moment_arms=arms,
                               source=trial.source + " [SO capacity, OpenSim moment arms]")
    start = time.perf_counter()
    like = solve(same, "none", passive=False, tendon="rigid")   # SO's rigid tendons
    wall = time.perf_counter() - start
    pipeline = solve(trial, "none", passive=False, tendon="rigid")
    default = solve(trial, "none", tendon="rigid")
    coupled = [trial.coordinate_index(c) for c in like.coupled_coordinates]
    solved = ~ref["failed"]
    frames = np.flatnonzero(solved)
    # the net moments OpenSim's SO balanced: its muscles (own capacities) plus reserves
    implied = trial.moments.copy()
    implied[:, coupled] = (np.einsum("nkm,nm->nk", arms[:, coupled, :],
                                     capacity * ref["activations"]) + ref["reserves"][:, coupled])
    mismatch = np.sqrt(np.mean((implied[frames] - trial.moments[frames]) ** 2, axis=0))
    optimiser = solve(dataclasses.replace(same, moments=implied), "none", passive=False,
                      tendon="rigid")
    rms_optimiser = _rms_per_muscle(optimiser.activations, ref["activations"], frames)
    rms = _rms_per_muscle(like.activations, ref["activations"], frames)
    everywhere = _rms_per_muscle(like.activations, ref["activations"], slice(None))
    rms_pipeline = _rms_per_muscle(pipeline.activations, ref["activations"], frames)
    rms_default = _rms_per_muscle(default.activations, ref["activations"], frames)
    ratio = capacity / np.maximum(trial.force_capacity, 1e-9)
    arm_gap = np.max(np.abs(arms - trial.moment_arms), axis=0)          # (c, m)
    arm_outliers = {f"{trial.muscles[i]}@{trial.coordinates[k]}":
                    [round(float(np.max(np.abs(trial.moment_arms[:, k, i]))), 4),
                     round(float(np.max(np.abs(arms[:, k, i]))), 4)]
                    for k, i in zip(*np.nonzero(arm_gap > 2e-3))}
    return {
        "bundle": trial.source, "model": trial.metadata.get("model"),
        "frames": trial.n_frames, "muscles": len(trial.muscles),
        "time_gap_s": ref["time_gap"],
        "opensim_failed_times": [round(float(t), 4) for t in trial.time[~solved]],
        "median_rms": float(np.median(rms)), "max_rms": float(np.max(rms)),
        "worst_muscle": trial.muscles[int(np.argmax(rms))],
        "outside_0.02": {m: round(float(v), 4) for m, v in zip(trial.muscles, rms) if v > 0.02},
        "median_rms_all_frames": float(np.median(everywhere)),
        "max_rms_all_frames": float(np.max(everywhere)),
        "median_rms_pipeline": float(np.median(rms_pipeline)),
        "max_rms_pipeline": float(np.max(rms_pipeline)),
        "median_rms_with_passive": float(np.median(rms_default)),
        "max_rms_with_passive": float(np.max(rms_default)),
        "median_rms_same_moments": float(np.median(rms_optimiser)),
        "max_rms_same_moments": float(np.max(rms_optimiser)),
        "moment_mismatch_rms_Nm": {trial.coordinates[k]: round(float(mismatch[k]), 3)
                                   for k in coupled},
        "moment_arm_outliers_bundle_vs_opensim_max_abs_m": arm_outliers,
        "so_capacity_over_bundle": {"median": float(np.median(ratio)),
                                    "min": float(np.min(ratio)), "max": float(np.max(ratio))},
        "rms_per_muscle": {m: float(v) for m, v in zip(trial.muscles, rms)},
        "opensim_so_wall_s": ref["wall_time"], "ours_wall_s": wall,
    }
