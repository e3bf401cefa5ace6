"""Running a study: every simulation (cached, in parallel), then the tables, statistics and
report, written as one set.

Data flow: study file -> :class:`~paretoexo.study.spec.Study` -> simulations
(:func:`paretoexo.sweep.simulate.simulate`, cached by :class:`SimulationCache`) -> each
trial's Pareto rows (:func:`paretoexo.sweep.table.pareto_rows`) -> the summary over trials
-> :class:`~paretoexo.analysis.tables.StudyTables` -> statistics and report, in memory ->
the output folder, written beside the old one and swapped in whole (a kill leaves the old
complete set or the new one, never a mix, never stale files).
"""
from __future__ import annotations

import os
import sys
import time as _time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from paretoexo.config import REPO_ROOT
from paretoexo.errors import InputError
from paretoexo.io.storage import sha256_file
from paretoexo.study.cache import SimulationCache, code_version, library_versions, simulation_key
from paretoexo.study.spec import Study
from paretoexo.study.folder import KEPT_ACROSS_RUNS, write_study
from paretoexo.study.workers import worker_options
from paretoexo.sweep.points import sweep_points


@dataclass
class StudyResult:
    out_dir: Path
    n_simulations: int
    n_solved: int
    wall_time_s: float
    files: list[Path]
    up_to_date: bool = False        # the outputs were already those of these inputs
    solve_seconds: float = 0.0      # wall time of the simulations

    @property
    def n_cached(self) -> int:
        return self.n_simulations - self.n_solved


def default_cache_dir(out: Path) -> Path:
    """Where a study keeps its simulations: ``<parent>/.cache/<name>`` beside its output
    folder, so that the output folder can be replaced whole."""
    return out.parent / ".cache" / out.name


def load_designs(study: Study):
    """The study's designs; two different designs under one name are an error."""
    from paretoexo.design.designs import load_design

    designs, seen = [], {}
    for path in study.design_files:
        design = load_design(path)
        if design.name in seen:
            raise InputError(study.source or "command line", "designs.files",
                             f"'{path}' and '{seen[design.name]}' are both named "
                             f"'{design.name}'; give each design its own name")
        seen[design.name] = path
        designs.append(design)
    return designs


def trial_key(bundle: Path) -> str:
    """``subjects/subject01/gait10dof18musc_walk_r1.npz`` -> ``subject01__gait10dof18musc_walk_r1``."""
    try:
        rel = bundle.resolve().relative_to((REPO_ROOT / "subjects").resolve())
        parts = rel.with_suffix("").parts
    except ValueError:
        parts = (bundle.parent.name, bundle.stem)
    return "__".join(parts)


def display_path(path: Path) -> str:
    """A path as the user named it, relative to the repository where it is inside it."""
    try:
        return str(Path(os.path.abspath(path)).relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def _solve_group(bundle, points, keys, solve_options: dict, metabolic_options: dict,
                 cache_dir: str | None, trial=None, joint_loads: bool = False):
    """Worker: solve the points of one trial and configuration in one batched call
    (:func:`paretoexo.sweep.simulate.simulate_points`); with a cache, store each result as
    soon as the group is done (a kill loses at most the groups in flight). ``trial``: the
    loaded bundle where the caller has it (same process), else it is read here. Returns
    the (key, result) pairs and the seconds it took; a point that fails raises its
    SolverError after the others are stored."""
    from paretoexo.errors import SolverError
    from paretoexo.io.trial import Trial
    from paretoexo.sweep.simulate import simulate_points

    start = _time.perf_counter()
    trial = trial if trial is not None else Trial.load(bundle)
    results = simulate_points(trial, points, solve_options, metabolic_options,
                              joint_loads=joint_loads)
    failed = next((r for r in results if isinstance(r, SolverError)), None)
    if cache_dir is not None:
        SimulationCache(cache_dir).store_all((k, r) for k, r in zip(keys, results)
                                             if not isinstance(r, SolverError))
    if failed is not None:
        raise failed
    return list(zip(keys, results)), _time.perf_counter() - start


class Reporter:
    """What a study run tells as it goes; this one tells nothing (the command line's
    :class:`paretoexo.cli.TerminalReporter` draws a progress bar)."""

    def message(self, text: str) -> None:
        """A line the user should see (the plan of the run, what is up to date)."""

    def detail(self, text: str) -> None:
        """A line for ``--verbose`` only."""

    def solving(self, total: int) -> None:
        """The simulations begin: ``total`` of them to solve."""

    def solved(self, trial: str, config: str, points: int, seconds: float) -> None:
        """One group (a trial and a configuration) is solved."""

    def stage(self, name: str, seconds: float) -> None:
        """An output stage (tables, statistics, report, writing) took ``seconds``."""

    def close(self) -> None:
        """The run is over (also after an error)."""


class CallbackReporter(Reporter):
    """Every message, group and stage as a text line to ``callback`` (e.g. ``print``)."""

    def __init__(self, callback):
        self.callback, self.done, self.total = callback, 0, 0

    def message(self, text):
        self.callback(text)

    def solving(self, total):
        self.total = total

    def solved(self, trial, config, points, seconds):
        self.done += points
        self.callback(f"  [{self.done}/{self.total}] {trial} {config}: {points} points "
                      f"in {seconds:.2f} s")

    def stage(self, name, seconds):
        self.callback(f"  {name}: {seconds:.2f} s")


def as_reporter(progress) -> Reporter:
    """``progress`` as a :class:`Reporter`: None = one that prints lines to stderr, a
    callable = lines to it, a Reporter (or an object with its methods) as it is."""
    if hasattr(progress, "solved"):              # a Reporter, or one of the same shape
        return progress
    if progress is None:
        return CallbackReporter(lambda msg: print(msg, file=sys.stderr, flush=True))
    return CallbackReporter(progress)


def run_study(study: Study, jobs: int = 1, backend: str = "loky", scheduler: str | None = None,
              out_dir=None, progress=None, cache_dir=None, use_cache: bool = True,
              figures: bool = False) -> StudyResult:
    """Run every simulation of the study (cached ones are reused), then write the outputs,
    unless the output folder already holds exactly the outputs of these inputs (then
    nothing is rewritten: ``StudyResult.up_to_date``). ``use_cache=False`` solves
    everything in memory and keeps nothing but the outputs. ``progress``: a
    :class:`Reporter`, or a callable given each line (default: lines to stderr).
    ``figures``: also write every figure as an SVG in ``figures/`` (plotly's static export
    through kaleido and the system's Chromium; ``paretoexo run`` does)."""
    reporter = as_reporter(progress)
    try:
        return _run(study, jobs, backend, scheduler, out_dir, reporter, cache_dir, use_cache,
                    figures)
    finally:
        reporter.close()


def _run(study, jobs, backend, scheduler, out_dir, reporter, cache_dir, use_cache, figures):
    start = _time.perf_counter()
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise InputError("run_study()", "jobs", f"is {jobs!r}; expected a whole number >= 1")
    if backend not in ("loky", "dask"):
        raise InputError("run_study()", "backend", f"is {backend!r}; expected 'loky' or 'dask'")
    out = Path(out_dir) if out_dir else study.out_dir
    if out.exists() and not out.is_dir():
        raise InputError(out, None, "is a file; expected an output folder")
    from paretoexo.io.trial import Trial

    # every bundle is checked before any work starts, and read once
    trials = {bundle: Trial.load(bundle) for bundle in study.bundles}
    designs = load_designs(study)
    if study.assist:                 # every [assist] configuration has a design, checked now
        from paretoexo.assist.study import check_configs

        check_configs(study.assist, designs, study.source or "command line")
    points = sweep_points({d.config for d in designs}, study.hip_caps, study.knee_caps)
    cache = SimulationCache(cache_dir or default_cache_dir(out)) if use_cache else None
    code = code_version()
    keys, results, todo = {}, {}, []
    for bundle in study.bundles:
        sha = sha256_file(bundle)
        for point in points:
            key = simulation_key(sha, point, study.solve_options, study.metabolic_options, code,
                                 study.joint_loads)
            keys[bundle, point] = key
            found = cache.load(key, point) if cache is not None else None
            if found is None:
                todo.append((bundle, point, key))
            else:
                results[key] = found
    todo = whole_groups(todo, keys, results)
    n_tasks = len(keys)
    groups = task_groups(todo)
    reporter.message(f"study {study.name}: {len(study.bundles)} trials x {len(points)} points = "
                     f"{n_tasks} simulations, {n_tasks - len(todo)} cached, {len(todo)} to "
                     f"solve in {len(groups)} batches ({jobs} job{'s' if jobs != 1 else ''}, "
                     f"backend {backend})")
    stamp = outputs_stamp(study, designs, out, [keys[k] for k in sorted(
        keys, key=lambda bp: (str(bp[0]), bp[1].key))], figures) if cache is not None else None
    if not todo and stamp is not None and outputs_up_to_date(cache, stamp, out):
        reporter.message(f"study {study.name}: every simulation cached and {display_path(out)} "
                         f"already holds their outputs; nothing to do")
        return StudyResult(out, n_tasks, 0, _time.perf_counter() - start,
                           sorted(p for p in out.rglob("*") if p.is_file()), up_to_date=True)
    reporter.solving(len(todo))
    solve_start = _time.perf_counter()
    for key, result in _execute(groups, study, cache, jobs, backend, scheduler, reporter, trials):
        results[key] = result
    solve_seconds = _time.perf_counter() - solve_start
    by_bundle = {b: [results[keys[b, p]].relabelled(p) for p in points] for b in study.bundles}
    tables_start = _time.perf_counter()
    tables, trial_files = assemble(study, designs, by_bundle, trials)
    reporter.stage("tables", _time.perf_counter() - tables_start)
    files = write_study(out, tables, trial_files, reporter, figures,
                        jobs if backend == "loky" else 1)
    if stamp is not None:
        record_outputs(cache, stamp, out)
    return StudyResult(out, n_tasks, len(todo), _time.perf_counter() - start, files,
                       solve_seconds=solve_seconds)


def whole_groups(todo, keys: dict, results: dict) -> list:
    """``todo`` with every point of each (bundle, configuration) that has one: a batched
    solve warm-starts each cap pair from its neighbours and shares the exact solution of
    pairs whose caps do not bind, so its results depend on which pairs it solves together
    (by round-off). Solving a group whole, always, makes a resumed or partly cached study
    give the same bytes as one run straight through; the cached results of such a group
    are replaced."""
    missing = {(bundle, point.config) for bundle, point, _ in todo}
    whole = [(bundle, point, key) for (bundle, point), key in keys.items()
             if (bundle, point.config) in missing]
    for _, _, key in whole:
        results.pop(key, None)
    return whole


def task_groups(todo) -> list[tuple]:
    """The to-solve tasks grouped per (bundle, configuration), in order: one batched solve
    each. Returns (bundle, points, keys) triples."""
    groups: dict = {}
    for bundle, point, key in todo:
        group = groups.setdefault((bundle, point.config), ([], []))
        group[0].append(point)
        group[1].append(key)
    return [(bundle, pts, ks) for (bundle, _), (pts, ks) in groups.items()]


def _solve_trial(bundle, groups, solve_options: dict, metabolic_options: dict,
                 cache_dir: str | None, trial=None, joint_loads: bool = False):
    """Worker: every (points, keys) group of one trial (:func:`_solve_group` each, the bundle
    read once). Returns each group's (pairs, seconds); the first group that failed raises
    its SolverError after every group is solved and stored."""
    from paretoexo.errors import SolverError
    from paretoexo.io.trial import Trial

    trial = trial if trial is not None else Trial.load(bundle)
    done, failed = [], None
    for points, keys in groups:
        try:
            done.append(_solve_group(bundle, points, keys, solve_options, metabolic_options,
                                     cache_dir, trial, joint_loads=joint_loads))
        except SolverError as exc:
            failed = failed or exc
    if failed is not None:
        raise failed
    return done


def trial_chunks(groups) -> list[tuple]:
    """The task ``groups`` gathered per bundle, in order: one call per trial, so that a
    worker reads each bundle once and the results come back in few, large messages.
    Returns (bundle, [(points, keys), ...]) pairs."""
    chunks: dict = {}
    for bundle, points, keys in groups:
        chunks.setdefault(bundle, []).append((points, keys))
    return list(chunks.items())


def _execute(groups, study, cache, jobs, backend, scheduler, reporter, trials=None):
    """Solve the task ``groups`` with joblib (``loky`` processes or a Dask cluster), one
    call per trial (:func:`trial_chunks`), yielding (key, result) as each trial finishes.
    In this process (one job) the loaded ``trials`` are used; workers read their bundle."""
    if not groups:
        return
    from joblib import Parallel, delayed, parallel_config

    folder = None if cache is None else str(cache.folder)
    in_workers = backend == "loky" and jobs != 1
    here = not in_workers and backend == "loky"
    calls = (delayed(_solve_trial)(str(b), chunk, study.solve_options,
                                   study.metabolic_options, folder,
                                   trials.get(b) if here and trials else None,
                                   joint_loads=study.joint_loads)
             for b, chunk in trial_chunks(groups))
    label = {str(b): trial_key(b) for b, _, _ in groups}
    config = {tuple(ks): pts[0].config for _, pts, ks in groups}
    bundle_of = {tuple(ks): str(b) for b, _, ks in groups}
    client = None
    if backend == "dask":
        client = _dask_client(scheduler)
    try:
        with parallel_config(backend=backend, n_jobs=jobs,
                             **(worker_options() if in_workers else {})):
            for done in Parallel(return_as="generator_unordered")(calls):
                for pairs, seconds in done:
                    ks = tuple(k for k, _ in pairs)
                    reporter.solved(label[bundle_of[ks]], config[ks], len(pairs), seconds)
                    yield from pairs
    finally:
        if client is not None:
            client.close()


# -- an output folder that is already up to date -------------------------------------------

def outputs_stamp(study: Study, designs, out: Path, keys, figures: bool = False) -> str:
    """sha256 of everything a study's outputs depend on besides the simulations' own
    inputs (already in their cache ``keys``): the study's settings, the design files, the
    output folder's name, the files other commands keep in it that the report reads
    (:data:`KEPT_ACROSS_RUNS`), the source of the whole package and the versions of the
    libraries the tables, statistics and report use."""
    import hashlib
    import json

    import paretoexo

    package = Path(paretoexo.__file__).resolve().parent
    h = hashlib.sha256(json.dumps({
        "name": study.name, "source": None if study.source is None else sha256_file(study.source),
        "bundles": [display_path(b) for b in study.bundles],
        "designs": [sha256_file(p) for p in study.design_files],
        "caps": [list(study.hip_caps), list(study.knee_caps)], "basal": study.basal,
        "selection": study.selection, "description": study.description,
        "assist": dict(study.assist, laws_sha256=sha256_file(study.assist["laws"]))
        if study.assist else {},
        "solver": study.solve_options, "metabolics": study.metabolic_options,
        "out": display_path(out), "keys": list(keys), "figures": figures,
        "kept": {name: sha256_file(out / name) for name in KEPT_ACROSS_RUNS
                 if (out / name).is_file()},
        "libraries": output_library_versions()}, sort_keys=True, default=str).encode())
    for path in sorted(package.rglob("*")):
        if path.is_file() and path.suffix in (".py", ".toml", ".md", ".js", ".html"):
            h.update(str(path.relative_to(package)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def output_library_versions() -> dict:
    """The versions of the libraries a study's simulations, tables, statistics and report
    depend on."""
    from paretoexo.study.cache import SIMULATION_LIBRARIES
    from paretoexo.study.environment import installed_versions

    return installed_versions(SIMULATION_LIBRARIES + ("pandas", "plotly", "pingouin", "kaleido"))


def _stamp_path(cache: SimulationCache) -> Path:
    return cache.folder / "outputs.json"


def _folder_digest(out: Path) -> dict:
    return {str(p.relative_to(out)): sha256_file(p) for p in sorted(out.rglob("*")) if p.is_file()}


def outputs_up_to_date(cache: SimulationCache, stamp: str, out: Path) -> bool:
    """Whether ``out`` holds exactly the files recorded with ``stamp`` (each file's sha256
    checked, so an edited or removed output is rewritten)."""
    import json

    try:
        record = json.loads(_stamp_path(cache).read_text())
    except (OSError, ValueError):
        return False
    return (record.get("stamp") == stamp and out.is_dir()
            and record.get("files") == _folder_digest(out))


def record_outputs(cache: SimulationCache, stamp: str, out: Path) -> None:
    """Record what ``out`` now holds and the ``stamp`` of the inputs it was made from."""
    import json

    from paretoexo.io.storage import atomic_write_text

    atomic_write_text(_stamp_path(cache), json.dumps(
        {"stamp": stamp, "files": _folder_digest(out)}, indent=1, sort_keys=True))


def _dask_client(scheduler: str | None):
    """A client of the Dask scheduler at ``scheduler``, or a clear error."""
    if not scheduler:
        raise InputError("command line", "--scheduler", "the dask backend needs a scheduler address")
    try:
        from distributed import Client
    except ImportError:
        raise InputError("command line", "--backend dask",
                         "needs the dask extra: .venv/bin/pip install -e '.[dask]'") from None
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError("command line", "--scheduler",
                         f"no Dask scheduler answers at {scheduler!r} ({exc})") from None


def assemble(study: Study, designs, by_bundle: dict, trials: dict):
    """Every trial's Pareto rows and profiles, the summary over trials and the provenance,
    in memory; and, per trial, what its own folder holds. ``trials``: the loaded bundles,
    by path."""
    from paretoexo.analysis.tables import StudyTables
    from paretoexo.study.summary import summary_with_uncertainty
    from paretoexo.sweep.outputs import muscle_impulse_frame, pareto_frame, profile_frame
    from paretoexo.sweep.table import pareto_rows

    all_rows, profiles, trial_files, impulses, assisted = [], {}, [], [], []
    for bundle in study.bundles:
        trial = trials[bundle]
        results = by_bundle[bundle]
        rows = pareto_rows(trial, results, designs, basal=study.basal)
        if study.assist:
            results = results + _assist_points(study, designs, trial, results, rows, assisted)
        key = trial_key(bundle)
        for r in rows:
            r["bundle"] = display_path(bundle)
            r["trial_key"] = key
        for r in results:
            if r.actuator_names:
                profiles[key, r.point.key] = profile_frame(r)
        impulse = muscle_impulse_frame(results)
        impulse.insert(0, "trial_key", key)
        impulses.append(impulse)
        trial_files.append((key, trial, results, rows))
        all_rows.extend(rows)
    pareto = pareto_frame(all_rows)
    tables = StudyTables(name=study.name, pareto=pareto, summary=summary_with_uncertainty(pareto),
                         provenance=provenance(study, designs, trials), profiles=profiles,
                         selection=dict(study.selection),
                         muscle_impulse=pd.concat(impulses, ignore_index=True))
    if study.assist:
        tables.assist = pd.DataFrame(assisted)
    return tables, trial_files


def _assist_points(study: Study, designs, trial, results, rows: list, assisted: list) -> list:
    """The ``[assist]`` families of one trial (:func:`paretoexo.assist.study.assist_rows`):
    their Pareto rows appended to ``rows``, their savings to ``assisted``; returns their
    PointResults (profiles and muscle impulses are written like the sweep's)."""
    from paretoexo.assist.study import assist_rows

    unassisted = next(r for r in results if r.point.kind == "unassisted")
    extra, extra_results, table = assist_rows(trial, study.assist, designs, unassisted,
                                              study.solve_options, study.metabolic_options,
                                              study.basal)
    rows.extend(extra)
    assisted.extend(table)
    return extra_results


def provenance(study: Study, designs, trials: dict) -> dict:
    """Every input of the study with its sha256 (each bundle with the knee coordinate's sign,
    which the report's torque axes state), the code version, the git commit of the checkout
    and the versions of the numerical libraries and of every package the results pass through.
    ``trials``: the loaded bundles, by path (their metadata is recorded)."""
    from paretoexo.study.environment import git_commit, package_versions

    bundles = []
    for b in study.bundles:
        meta = trials[b].metadata
        bundles.append({"path": display_path(b), "sha256": sha256_file(b),
                        **{k: meta.get(k) for k in ("subject", "condition", "trial", "side",
                                                    "model", "knee_flexion_sign",
                                                    "opensim_version", "sources",
                                                    "cycle_start", "cycle_end", "mass")}})
    git = git_commit(REPO_ROOT)
    return {
        "study": {"file": "command line" if study.source is None else display_path(study.source),
                  "sha256": "" if study.source is None else sha256_file(study.source),
                  "description": study.description, "hip_caps_Nm": list(study.hip_caps),
                  "knee_caps_Nm": list(study.knee_caps), "solver": study.solve_options,
                  "metabolics": study.metabolic_options, "basal_in_f1": study.basal,
                  "selection": study.selection},
        "bundles": bundles,
        "designs": [{"path": display_path(p), "sha256": sha256_file(p), "name": d.name,
                     "config": d.config} for p, d in zip(study.design_files, designs)],
        "code_version": code_version(),
        "git_commit": git["commit"],
        "git_modified": git["modified"],
        "libraries": library_versions(),
        "packages": package_versions(),
    }


def run_study_command(args) -> int:
    """``paretoexo run STUDY.toml`` (:func:`paretoexo.cli.run_command`)."""
    from paretoexo.cli import run_command

    return run_command(args)
