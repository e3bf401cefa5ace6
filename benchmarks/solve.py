"""How fast is the redundancy QP? The paper's whole sweep versus one OpenSim SO run.

Usage::

    .venv/bin/python benchmarks/solve.py [BUNDLE] [--no-opensim] [--profile]

On the bundled Rajagopal 2016 trial (80 muscles) it prints the wall time of the
unassisted solve, of one capped solve (bi-articular, hip 40 / knee 50 N m, the paper's
"Dc"), of the 53-solve sweep (unassisted, ideal mono, ideal bi, 25 cap pairs x 2
configurations from 30-70 N m) one at a time and batched (``solve_batch``: every cap pair of a
configuration in one vectorised call), of a 21 x 21 grid (30-70 N m in 2 N m steps, 883
solves) batched, and, in the same run, of OpenSim's StaticOptimization
(AnalyzeTool, use_muscle_physiology, OpenSim's default optimiser settings) on the same
cycle, with the ratio. ``--profile`` breaks the sweep's time down by stage.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from paretoexo.core.solve import DEFAULTS, solve, solve_batch  # noqa: E402
from paretoexo.io.trial import Trial  # noqa: E402
from paretoexo.options import validate_solver_options  # noqa: E402

CAPS = (30.0, 40.0, 50.0, 60.0, 70.0)


def sweep_cases():
    """The paper's 53 solves per trial (METHOD.md section 6)."""
    cases = [("none", None), ("mono", None), ("bi", None)]
    for config in ("mono", "bi"):
        cases += [(config, {"hip": h, "knee": k}) for h in CAPS for k in CAPS]
    return cases


#: Every figure but the compliant-tendon lines is of the rigid-tendon QP (as OpenSim's
#: StaticOptimization, which it is compared with).
RIGID = {"tendon": "rigid"}


def timed(fn, *args, **kwargs):
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def run_sweep(trial, path="newton"):
    """Every case of the sweep; returns the solutions and the summed solver-side times."""
    stats = {"clarabel_setup": 0.0, "clarabel_solve": 0.0, "solve_calls": 0.0}
    sols = []
    for config, caps in sweep_cases():
        sol, wall = timed(solve, trial, config, caps, path=path, tendon="rigid")
        stats["clarabel_setup"] += sol.solver.get("setup_time", 0.0)
        stats["clarabel_solve"] += sol.solver.get("solve_time", 0.0)
        stats["solve_calls"] += wall
        sols.append(sol)
    return sols, stats


def run_batched(trial, caps=CAPS, tendon="rigid", **options):
    """The sweep of ``caps`` x ``caps`` per configuration, one batched call each (solver
    ``options``, e.g. tendon="model"); returns the number of solves."""
    grid = [None] + [{"hip": h, "knee": k} for h in caps for k in caps]
    out = solve_batch(trial, "none", [None], tendon=tendon, **options)
    for config in ("mono", "bi"):
        out += solve_batch(trial, config, grid, tendon=tendon, **options)
    failed = [o for o in out if isinstance(o, Exception)]
    if failed:
        raise failed[0]
    return len(out)


def compliant_vs_rigid(trial, repeats: int = 5) -> str:
    """Compliant against rigid tendons, one capped solve (bi Dc) and the batched sweep,
    each pair run back to back ``repeats`` times (best of each: the host's load varies
    between runs more than between the two of a pair)."""
    caps = {"hip": 40.0, "knee": 50.0}
    solve(trial, "bi", caps, tendon="model")                  # warm-up (numba)
    run_batched(trial, tendon="model")
    best = {key: np.inf for key in ("one", "one_c", "sweep", "sweep_c")}
    for _ in range(repeats):
        for key, fn, options in (("one", solve, {"tendon": "rigid"}),
                                 ("one_c", solve, {"tendon": "model"})):
            best[key] = min(best[key], timed(fn, trial, "bi", caps, **options)[1])
        for key, options in (("sweep", {"tendon": "rigid"}), ("sweep_c", {"tendon": "model"})):
            best[key] = min(best[key], timed(run_batched, trial, **options)[1])
    return (f"one capped solve (bi Dc), compliant tendons: {best['one_c']:7.3f} s  "
            f"({best['one_c'] / best['one']:.1f}x the rigid solve, {best['one']:.3f} s; "
            f"best of {repeats} pairs)\n"
            f"53-solve sweep batched, compliant tendons: {best['sweep_c']:7.3f} s  "
            f"({best['sweep_c'] / best['sweep']:.1f}x the rigid batched sweep, "
            f"{best['sweep']:.3f} s; best of {repeats} pairs; goal <= 3x)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = [REPO / "subjects" / "subject11" / "rajagopal2016_walk_r1.npz"]
    parser.add_argument("bundle", nargs="?", type=Path, default=default[0] if default else None)
    parser.add_argument("--no-opensim", action="store_true")
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--out", type=Path, default=None,
                        help="also write the summary lines to this text file")
    args = parser.parse_args(argv)
    lines = []

    def print(text=""):                       # noqa: A001 - keep the summary for --out
        lines.append(str(text))
        sys.stdout.write(str(text) + "\n")
        sys.stdout.flush()

    trial = Trial.load(args.bundle)
    shown = args.bundle.resolve()
    shown = shown.relative_to(REPO) if shown.is_relative_to(REPO) else shown
    print(f"{shown}: {trial.n_frames} frames, {len(trial.muscles)} muscles, "
          f"{len(trial.coordinates)} coordinates")
    solve(trial, "none", **RIGID)                          # warm-up (imports)
    unassisted, t_none = timed(solve, trial, "none", **RIGID)
    capped, t_cap = timed(solve, trial, "bi", {"hip": 40, "knee": 50}, **RIGID)
    print(f"unassisted solve (newton): {t_none:7.3f} s  ({unassisted.solver['iterations']} "
          f"Newton iterations over {trial.n_frames} frames at once)")
    print(f"one capped solve (bi Dc):  {t_cap:7.3f} s  ({capped.solver['iterations']} iterations)")
    checks = 1000
    _, t_check = timed(lambda: [validate_solver_options(DEFAULTS) for _ in range(checks)])
    print(f"option validation (every option, paretoexo.options): {1e6 * t_check / checks:7.1f} us "
          f"per solve() call")
    stacked, t_stacked = timed(solve, trial, "none", path="clarabel", **RIGID)
    print(f"unassisted, stacked Clarabel QP: {t_stacked:7.3f} s  ({stacked.solver['variables']} "
          f"variables, {stacked.solver['constraints']} constraint rows, "
          f"{stacked.solver['iterations']} IPM iterations)")
    ref, t_ref = timed(solve, trial, "none", path="cvxpy", **RIGID)
    print(f"unassisted, reference cvxpy path: {t_ref:7.3f} s  (per-frame DPP)")
    (sols, stats), t_sweep = timed(run_sweep, trial)
    print(f"53-solve sweep (newton):   {t_sweep:7.3f} s")
    run_batched(trial)                                     # warm-up
    n_batch, t_batch = timed(run_batched, trial)
    print(f"{n_batch}-solve sweep batched:   {t_batch:7.3f} s  ({t_sweep / t_batch:.1f}x the "
          f"one-at-a-time sweep; goal <= 0.3 s)")
    if trial.has_tendon_curves:
        print(compliant_vs_rigid(trial))
    fine = tuple(float(c) for c in np.linspace(30.0, 70.0, 21))
    n_fine, t_fine = timed(run_batched, trial, fine)
    print(f"21 x 21 grid batched ({n_fine} solves): {t_fine:7.3f} s  "
          f"({1e3 * t_fine / n_fine:.2f} ms a solve; goal <= 3 s)")
    (_, stats_c), t_sweep_c = timed(run_sweep, trial, "clarabel")
    print(f"53-solve sweep (stacked Clarabel): {t_sweep_c:7.3f} s  (matrix building "
          f"{stats_c['clarabel_setup']:.2f} s, Clarabel solve {stats_c['clarabel_solve']:.2f} s)")
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        run_sweep(trial)
        prof.disable()
        print("profile of the sweep (cumulative, top 14):")
        pstats.Stats(prof, stream=sys.stdout).sort_stats("cumulative").print_stats(14)
    if not args.no_opensim:
        from paretoexo.validation.static_optimization import run_opensim_so

        with tempfile.TemporaryDirectory() as tmp:
            so = run_opensim_so(trial, tmp)
        rms = np.sqrt(np.mean((solve(trial, "none", passive=False, **RIGID).activations
                               - so["activations"]) ** 2, axis=0))
        print(f"OpenSim StaticOptimization: {so['wall_time']:7.3f} s  (AnalyzeTool.run, "
              f"{so['frames']} frames; activation RMS vs ours, passive off: median "
              f"{np.median(rms):.4f}, max {np.max(rms):.4f})")
        print(f"ratio OpenSim SO / batched 53-solve sweep {so['wall_time'] / t_batch:.1f}, "
              f"/ batched 21 x 21 grid {so['wall_time'] / t_fine:.2f}")
        print(f"ratio OpenSim SO / 53-solve sweep: newton {so['wall_time'] / t_sweep:.1f}, "
              f"stacked Clarabel {so['wall_time'] / t_sweep_c:.1f} (goal > 1); "
              f"OpenSim SO / one solve: {so['wall_time'] / t_none:.0f}")
    if args.out:
        import platform

        header = f"# benchmarks/solve.py on {platform.node()} ({os.cpu_count()} CPUs), " \
                 f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
        args.out.write_text("\n".join([header] + lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
