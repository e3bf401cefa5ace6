"""Mutation check of the headline outputs: break the code on purpose, one mutation at a time,
and see whether the tests notice.

Each mutation replaces one exact piece of source text (it must occur exactly once) with a
plausible mistake in the computation of a Pareto row, a penalty, the summary over trials, a
profile file, a prescribed device torque, the tendon balance, the batched compliant sweep, a
joint reaction, a predictive solve's residual, helper, start at rest, planted feet or mesh
refinement, or a cache key's code digest. For each, the tests that guard those outputs run (the fast
headline tests, or the mutation's own); a mutant is *killed* when they fail.
The source is always restored, also on Ctrl-C.

    .venv/bin/python tools/mutation_check.py            # every mutation
    .venv/bin/python tools/mutation_check.py --list     # what they are

Prints one line per mutant and the score (killed / total); exits 1 if any survives.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The tests that guard the headline outputs (all run without OpenSim, in seconds).
TESTS = ["tests/test_assembly.py", "tests/test_penalties.py", "tests/test_sweep.py",
         "tests/test_pareto.py"]

#: The tests that guard the device-in-the-loop extensions (prescribed torques, compliant
#: tendons, joint loads): each mutation of these names its own, some with OpenSim.
PRESCRIBED_TESTS = ["tests/test_assist.py", "-k", "prescrib"]
TENDON_TESTS = ["tests/test_tendon.py", "-k", "equilibrium"]
BATCH_TENDON_TESTS = ["tests/test_tendon.py", "-k", "compliant_batch"]
END_TENDON_TESTS = ["tests/test_tendon.py", "-k", "end_balances or compliant_batch"]
LOADS_TESTS = ["tests/test_loads.py", "-k", "joint_reaction_analysis or exact or balances"]
RESIDUAL_TESTS = ["tests/test_predict.py", "-k", "residual_moves or helper_without"]
SOURCE_TESTS = ["tests/test_storage.py", "-k", "source_digest"]
EXPLICIT_TESTS = ["tests/test_predict.py", "-k", "explicit_mode"]
GUIDELINE_TESTS = ["tests/test_predict.py", "-k", "guideline"]
GRID_TESTS = ["tests/test_predict.py", "-k", "grid_is"]
FRONT_TESTS = ["tests/test_predict.py", "-k", "front_is_among"]
REST_TESTS = ["tests/test_predict.py", "-k", "rest_start_is or planted"]
MESH_TESTS = ["tests/test_predict.py", "-k", "refined_mesh"]
EQUILIBRIUM_TESTS = ["tests/test_predict.py", "-k", "held_in_equilibrium"]
HELPER_TESTS = ["tests/test_predict.py", "-k", "helper_stage_leaves"]

#: (name, file, original text, mutated text[, the tests that guard it; default TESTS])
MUTATIONS = [
    ("non-dominance flags all False", "paretoexo/sweep/table.py",
     "r[flag] = bool(keep)", "r[flag] = False"),
    ("adjusted f1 ignores the inertia penalty", "paretoexo/design/penalties.py",
     "dmc = pen.total_W_per_kg", "dmc = pen.mass_W_per_kg"),
    ("ideal device penalised as capped at 0 N m", "paretoexo/sweep/table.py",
     "adj = adjusted(design, result.point.hip_cap, result.point.knee_cap,",
     "adj = adjusted(design, result.point.hip_cap or 0.0, result.point.knee_cap or 0.0,"),
    ("actuator and joint profile columns swapped", "paretoexo/sweep/outputs.py",
     "data += [result.torque_profile[:, i], result.joint_profile[:, i],",
     "data += [result.joint_profile[:, i], result.torque_profile[:, i],"),
    ("summary fronts inverted", "paretoexo/study/summary.py",
     "out.loc[block.index, flag] = non_dominated(", "out.loc[block.index, flag] = ~non_dominated("),
    ("basal ignored while the CSV says whole-body", "paretoexo/sweep/simulate.py",
     "return self.metabolic_W_per_kg if basal else self.muscle_metabolic_W_per_kg",
     "return self.muscle_metabolic_W_per_kg"),
    ("adjusted f1 on the net basis", "paretoexo/design/penalties.py",
     "return 100.0 * (mc_unassisted - mc_assisted) / (mc_unassisted + penalty)",
     "return 100.0 * (mc_unassisted - mc_assisted - penalty) / mc_unassisted"),
    ("Table I masses counted for one leg", "paretoexo/design/designs.py",
     'return 2.0 if self.leg_masses == "per leg" else 1.0',
     'return 1.0 if self.leg_masses == "per leg" else 1.0'),
    ("summary SD with ddof=0", "paretoexo/study/summary.py",
     'grouped[m].std(ddof=1)', 'grouped[m].std(ddof=0)'),
    ("f1 against the assisted rate", "paretoexo/design/penalties.py",
     "return 100.0 * (mc_unassisted - mc_assisted) / mc_unassisted",
     "return 100.0 * (mc_unassisted - mc_assisted) / mc_assisted"),
    ("device power without the absolute value", "paretoexo/sweep/scores.py",
     "np.trapezoid(np.abs(p).sum(axis=1), time)", "np.trapezoid(p.sum(axis=1), time)"),
    ("non-dominance keeps weakly dominated points", "paretoexo/sweep/pareto.py",
     "if start == 0 or group_min < best_b:", "if start == 0 or group_min <= best_b:"),
    ("batched non-dominance: duplicates dominate each other", "paretoexo/sweep/pareto.py",
     "dominates = (aj <= ai) & (bj <= bi) & ((aj < ai) | (bj < bi))",
     "dominates = (aj <= ai) & (bj <= bi)"),
    ("prescribed device torque added to the moment balance", "paretoexo/core/solve/problem.py",
     "b -= device.joint_torques(prescribed)[:, coupled]",
     "b += device.joint_torques(prescribed)[:, coupled]", PRESCRIBED_TESTS),
    ("tendon balance without the pennation projection", "paretoexo/core/tendon.py",
     "return fibre * cos_a - ft, dg, fl, fpe, fv, ft", "return fibre - ft, dg, fl, fpe, fv, ft",
     TENDON_TESTS),
    ("compliant batch copies the ideal where a cap binds", "paretoexo/core/solve/compliant_batch.py",
     "np.any(u0 > devices[p].caps[prob.free][None], axis=1)",
     "np.any(u0 > 2.0 * devices[p].caps[prob.free][None], axis=1)", BATCH_TENDON_TESTS),
    ("tendon bracket-end balance without the pennation projection", "paretoexo/core/tendon.py",
     "out[2 * i, e] = fl * fv * w / np.sqrt(w * w + h[k] ** 2)", "out[2 * i, e] = fl * fv",
     END_TENDON_TESTS),
    ("compliant batch keeps the ideal's activations at the rows' frames",
     "paretoexo/core/solve/compliant_batch.py",
     "a[frames], u[frames], r[frames] = a_rows[:, 0], u_rows[:, 0], r_rows[:, 0]",
     "u[frames], r[frames] = u_rows[:, 0], r_rows[:, 0]", BATCH_TENDON_TESTS),
    ("compliant batch reuses a looser solution beyond the caps",
     "paretoexo/core/solve/compliant_batch.py",
     "fits = np.all(np.abs(u) <= caps[None], axis=1)", "fits = np.ones(len(u), bool)",
     BATCH_TENDON_TESTS),
    ("joint reactions without the muscles' own contribution", "paretoexo/loads/mapping.py",
     "return (self.R0 + np.einsum(\"njkm,nm->njk\", self.A, forces)",
     "return (self.R0 + 0.0 * np.einsum(\"njkm,nm->njk\", self.A, forces)", LOADS_TESTS),
    ("predictive residual with the accelerations' difference reversed",
     "paretoexo/predict/residuals.py",
     "difference.set(j, float(udot[i, k]) - model_udot[k])",
     "difference.set(j, model_udot[k] - float(udot[i, k]))",
     RESIDUAL_TESTS),
    ("net generalized force with the actuators left on", "paretoexo/predict/residuals.py",
     "actuators.get(k).setAppliesForce(state, False)",
     "actuators.get(k).setAppliesForce(state, True)", RESIDUAL_TESTS),
    ("the speeds' spline not taken when asked for", "paretoexo/predict/residuals.py",
     'if kind == "solution" and all(', "if all(", EXPLICIT_TESTS),
    ("the joints' residual bound at 50 % of the peak net moment",
     "paretoexo/predict/residuals.py", "joint = np.maximum(1.0, 0.05 * peak_net)",
     "joint = np.maximum(1.0, 0.5 * peak_net)", GUIDELINE_TESTS),
    ("unresolved motions on the predictive front", "paretoexo/predict/sweep.py",
     'return bool(row["success"] and row["resolved"])', 'return bool(row["success"])',
     FRONT_TESTS),
    ("the planted spheres' floor bound without the radius", "paretoexo/predict/problem.py",
     "floor.setUpperBound(osim.Constant(radius + task.planted_slip))",
     "floor.setUpperBound(osim.Constant(task.planted_slip))", REST_TESTS),
    ("a refined mesh not given to Moco", "paretoexo/predict/problem.py",
     "    if settings.mesh:\n        solver.setMesh(", "    if False:\n        solver.setMesh(",
     MESH_TESTS),
    ("refinement splits an interval one part too few", "paretoexo/predict/mesh.py",
     "min(max_split, _parts(error, order) + 1)", "min(max_split, _parts(error, order))",
     MESH_TESTS),
    ("refinement judges an interval without its ends", "paretoexo/predict/mesh.py",
     "inside = (time >= a - tol) & (time <= b + tol)",
     "inside = (time > a + tol) & (time < b - tol)", MESH_TESTS),
    ("the rest start's activations left free", "paretoexo/predict/problem.py",
     "    if rest is not None and hold_rest:\n        hold_rest_start(",
     "    if False:\n        hold_rest_start(", EQUILIBRIUM_TESTS),
    ("the rest equilibrium without the muscles' passive force", "paretoexo/predict/rest.py",
     "gain[joints] @ a + passive[joints] + drive[joints] @ u == tau0[joints]",
     "gain[joints] @ a + drive[joints] @ u == tau0[joints]", EQUILIBRIUM_TESTS),
    ("the Radau grid counted like the Gauss grid", "paretoexo/predict/spec.py",
     "            return n * degree + 1", "            return n * (degree + 1) + 1",
     GRID_TESTS),
    ("explicit-mode residual from a natural spline (zero end curvature)",
     "paretoexo/predict/residuals.py", "CubicSpline(time, speeds, axis=0)",
     "CubicSpline(time, speeds, axis=0, bc_type=\"natural\")", EXPLICIT_TESTS),
    ("a helper solve without reserves gets reserves", "paretoexo/predict/solve.py",
     "reserved_coordinates(task, settings) if stage and math.isfinite(stage[0]) else ()",
     "reserved_coordinates(task, settings) if stage else ()", RESIDUAL_TESTS),
    ("the rest start's tilt left where the pose puts it", "paretoexo/predict/rest.py",
     "    pose[tilt] = balanced_tilt(model, pose, task.floating,\n",
     "    pose[tilt] = 0.0 * balanced_tilt(model, pose, task.floating,\n", REST_TESTS),
    ("the rest start's height not given to the problem", "paretoexo/predict/problem.py",
     "    _set_state_info(problem, task, coordinate_paths(model), rest)",
     "    _set_state_info(problem, task, coordinate_paths(model))", REST_TESTS),
    ("planted feet held in height instead of forward position", "paretoexo/predict/problem.py",
     "bound.setOutputIndex(0)", "bound.setOutputIndex(1)", REST_TESTS),
    ("the task's own solves keep a helper's reserves", "paretoexo/predict/sweep.py",
     "solve_task(task, caps, settings, workdir, previous, stage, hold_rest)",
     "solve_task(task, caps, settings, workdir, previous, stage or (1e-3, 0.0), hold_rest)",
     HELPER_TESTS),
    ("cache keys hash the docstrings too", "paretoexo/io/source.py",
     "node.body = _without_docstring(node.body)", "node.body = node.body", SOURCE_TESTS),
]


def run_tests(tests=TESTS) -> bool:
    """True when the guarding ``tests`` (pytest arguments) pass."""
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                           *tests], cwd=ROOT, capture_output=True, text=True)
    return proc.returncode == 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    args = parser.parse_args(argv)
    mutations = MUTATIONS
    if args.list:
        for name, rel, *_ in mutations:
            print(f"{rel}: {name}")
        return 0
    for tests in {tuple(m[4]) if len(m) > 4 else tuple(TESTS) for m in mutations}:
        if not run_tests(tests):
            print(f"the guarding tests {' '.join(tests)} fail on the unmutated code; fix that "
                  "first", file=sys.stderr)
            return 2
    killed = 0
    for name, rel, original, mutated, *guard in mutations:
        path = ROOT / rel
        source = path.read_text()
        if source.count(original) != 1:
            print(f"  skipped  {name}: the text to mutate occurs {source.count(original)} times in {rel}")
            continue
        try:
            path.write_text(source.replace(original, mutated))
            survived = run_tests(guard[0] if guard else TESTS)
        finally:
            path.write_text(source)
        killed += not survived
        print(f"  {'SURVIVED' if survived else 'killed  '} {name} ({rel})", flush=True)
    print(f"mutation score: {killed}/{len(mutations)} killed")
    return 0 if killed == len(mutations) else 1


if __name__ == "__main__":
    sys.exit(main())
