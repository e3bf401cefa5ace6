"""Benchmark: a synthetic cohort at the paper's size through the study runner, and how the
cost per simulation grows with the grid and the number of frames.

    .venv/bin/python benchmarks/scale.py [--subjects 7 --conditions 2 --trials 3]
                                         [--profile scale.prof] [--no-curve]
                                         [--tendon rigid|model]

The cohort: the bundled Rajagopal 2016 walking cycles replicated as 7 subjects x 2 conditions x
3 trials (42 trials; the paper's protocol), each copy's net joint moments scaled by a small
random factor per coordinate (1 +- 2 %, seeded) so that no two trials are the same problem,
written as bundles to a temporary folder. With the paper's 5 x 5 grid and two configurations a
trial has 53 simulations (unassisted, and per configuration the ideal and 25 cap pairs): 2226
in all (the paper counts 2142, 51 per trial). The study runs with 1 and 2 jobs from an empty
cache, in this one process, so that the figures are side by side (the libraries the outputs
use are imported first, and their import time printed apart). Per run, where the time goes:
the study runner's stages (:class:`paretoexo.study.runner.Reporter`: solving, tables,
statistics, report, ...) in wall seconds, in seconds of this process's processor time (all
its threads; the workers' not counted) and as a share of the wall time. ``--profile FILE``
writes a cProfile of the one-job run (``python -m pstats FILE``). Then the solving time per
simulation of one trial as the grid grows (1 x 1 to 21 x 21) and as the frames grow (every
4th, 2nd and every frame of subject 11). Prints tables; asserts nothing (absolute times on
shared machines are noisy: compare the shares and ratios, and measure when ``uptime`` shows
the machine quiet).
"""
from __future__ import annotations

import argparse
import cProfile
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from paretoexo.config import REPO_ROOT
from paretoexo.design.designs import load_design
from paretoexo.io.trial import Trial
from paretoexo.study.runner import run_study
from paretoexo.study.spec import Study
from paretoexo.sweep.points import PAPER_CAPS, sweep_points
from paretoexo.sweep.simulate import simulate_points

SOURCES = sorted(REPO_ROOT.glob("subjects/*/rajagopal2016_walk_r1.npz"))
DESIGNS = [REPO_ROOT / "designs" / "bi-articular.toml", REPO_ROOT / "designs" / "mono-articular.toml"]


def perturbed(trial: Trial, rng: np.random.Generator, subject: str, condition: str,
              trial_id: str) -> Trial:
    """A copy of ``trial`` with its net moments scaled by 1 +- 2 % per coordinate."""
    scale = 1.0 + 0.02 * rng.standard_normal(len(trial.coordinates))
    meta = dict(trial.metadata, subject=subject, condition=condition, trial=trial_id)
    return dataclasses.replace(trial, moments=trial.moments * scale, metadata=meta)


def cohort(folder: Path, subjects: int, conditions: int, trials: int, seed: int = 0) -> list[Path]:
    rng = np.random.default_rng(seed)
    base = [Trial.load(p) for p in SOURCES]
    paths = []
    for s in range(subjects):
        for c in range(conditions):
            for t in range(trials):
                trial = perturbed(base[(s + c + t) % len(base)], rng, f"S{s + 1:02d}",
                                  ("noload", "loaded")[c % 2], f"walk{t + 1}")
                paths.append(trial.save(folder / f"S{s + 1:02d}" / f"c{c}_t{t}.npz"))
    return paths


class StageClock:
    """A study Reporter that keeps every stage's wall seconds and this process's processor
    seconds (``time.process_time``, all its threads) since the previous stage; the solving's
    processor seconds end at the last solved group."""

    def __init__(self):
        self.rows: list[list] = []
        self._cpu = time.process_time()
        self._solved_cpu = None

    def message(self, text):
        pass

    def detail(self, text):
        pass

    def solving(self, total):
        self._cpu = time.process_time()

    def solved(self, trial, config, points, seconds):
        self._solved_cpu = time.process_time()

    def stage(self, name, seconds):
        now = time.process_time()
        if self._solved_cpu is not None and not self.rows:
            self.rows.append(["solving", np.nan, self._solved_cpu - self._cpu])
            self._cpu = self._solved_cpu
        self.rows.append([name, seconds, now - self._cpu])
        self._cpu = now

    def close(self):
        pass


def time_cohort(paths: list[Path], jobs: int, tmp: Path, profile: Path | None = None,
                tendon: str = "model"):
    """One study run from an empty cache: (simulations, wall s, solving s, stage rows)."""
    study = Study(name=f"scale_{jobs}", source=None, bundles=paths, design_files=DESIGNS,
                  hip_caps=PAPER_CAPS, knee_caps=PAPER_CAPS, out_dir=tmp / f"out{jobs}",
                  solve_options={"tendon": tendon})
    clock = StageClock()
    profiler = cProfile.Profile() if profile else None
    start = time.perf_counter()
    if profiler:
        profiler.enable()
    result = run_study(study, jobs=jobs, cache_dir=tmp / f"cache{jobs}", progress=clock)
    if profiler:
        profiler.disable()
        profiler.dump_stats(profile)
    wall = time.perf_counter() - start
    for row in clock.rows:
        if row[0] == "solving":
            row[1] = result.solve_seconds
    return result.n_simulations, wall, result.solve_seconds, clock.rows


def print_stages(jobs: int, wall: float, stages) -> None:
    """The stage table of one run: wall s, processor s of this process, share of the wall."""
    print(f"\nwhere the time goes, {jobs} job{'s' if jobs > 1 else ''} "
          f"(wall {wall:.2f} s):")
    print(f"  {'stage':40s} {'wall s':>8s} {'cpu s':>8s} {'share':>7s}")
    counted = 0.0
    for name, seconds, cpu in stages:
        share = "" if np.isnan(seconds) else f"{100 * seconds / wall:6.1f}%"
        counted += 0.0 if np.isnan(seconds) else seconds
        print(f"  {name:40s} {_number(seconds):>8s} {_number(cpu):>8s} {share:>7s}")
    rest = wall - counted
    print(f"  {'rest (plan, cache keys, loads, swap)':40s} {rest:8.2f} {'':>8s} "
          f"{100 * rest / wall:6.1f}%")


def _number(value: float) -> str:
    return "" if np.isnan(value) else f"{value:.2f}"


def import_seconds() -> float:
    """Import what the outputs use (so that neither timed run pays for it); seconds."""
    start = time.perf_counter()
    import importlib

    for name in ("scipy.stats", "paretoexo.analysis.stats", "paretoexo.analysis.uncertainty",
                 "paretoexo.analysis.figures", "paretoexo.analysis.report"):
        importlib.import_module(name)
    return time.perf_counter() - start


def per_simulation(trial: Trial, caps) -> float:
    """Seconds per simulation of one trial, both configurations, batched."""
    points = sweep_points({"bi", "mono"}, caps, caps)
    start = time.perf_counter()
    simulate_points(trial, points)
    return (time.perf_counter() - start) / len(points)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subjects", type=int, default=7)
    parser.add_argument("--conditions", type=int, default=2)
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--profile", type=Path, help="write a cProfile of the 1-job run here")
    parser.add_argument("--no-curve", action="store_true", help="skip the cost-curve tables")
    parser.add_argument("--tendon", choices=("rigid", "model"), default="model",
                        help="solver option tendon of the cohort runs (default model, the "
                             "solver's default)")
    args = parser.parse_args(argv)
    print(f"imports of the output stages: {import_seconds():.2f} s (before the timed runs)")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        paths = cohort(tmp / "bundles", args.subjects, args.conditions, args.trials)
        print(f"cohort: {len(paths)} trials from {len(SOURCES)} bundled Rajagopal cycles, "
              f"{[load_design(d).name for d in DESIGNS]}, the paper's 5 x 5 grid, "
              f"{args.tendon} tendons")
        runs = {jobs: time_cohort(paths, jobs, tmp, args.profile if jobs == 1 else None,
                                  args.tendon)
                for jobs in (1, 2)}
    print(f"\n{'jobs':>4s} {'simulations':>11s} {'wall s':>8s} {'solving s':>9s} {'sims/s':>8s}")
    for jobs, (n, wall, solving, _) in runs.items():
        print(f"{jobs:4d} {n:11d} {wall:8.2f} {solving:9.2f} {n / wall:8.1f}"
              f"   (speed-up {runs[1][1] / wall:.2f}x)")
    for jobs, (_, wall, _, stages) in runs.items():
        print_stages(jobs, wall, stages)
    if args.no_curve:
        return 0
    trial = Trial.load(REPO_ROOT / "subjects" / "subject11" / "rajagopal2016_walk_r1.npz")
    print("\ncost per simulation as the grid grows (subject 11, both configurations, batched):")
    print(f"{'grid':>8s} {'simulations':>11s} {'ms/sim':>8s}")
    for n in (1, 3, 5, 11, 21):
        caps = tuple(np.linspace(70.0, 30.0, n)) if n > 1 else (50.0,)
        points = 1 + 2 * (1 + n * n)
        print(f"{n:>3d} x {n:<3d} {points:11d} {1000 * per_simulation(trial, caps):8.2f}")
    print("\ncost per simulation as the frames grow (subject 11, 5 x 5 grid):")
    print(f"{'frames':>8s} {'ms/sim':>8s}")
    for step in (4, 2, 1):
        rows = np.arange(0, trial.n_frames, step)
        thinned = trial.subset(rows) if hasattr(trial, "subset") else _every(trial, rows)
        print(f"{thinned.n_frames:8d} {1000 * per_simulation(thinned, PAPER_CAPS):8.2f}")
    return 0


def _every(trial: Trial, rows: np.ndarray) -> Trial:
    """The trial on the frames ``rows`` (every per-frame array sliced)."""
    n = trial.n_frames
    changes = {f.name: getattr(trial, f.name)[rows] for f in dataclasses.fields(trial)
               if isinstance(getattr(trial, f.name), np.ndarray)
               and getattr(trial, f.name).shape[:1] == (n,)}
    return dataclasses.replace(trial, **changes)


if __name__ == "__main__":
    sys.exit(main())
