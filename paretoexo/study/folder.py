"""The output folder of a study, replaced whole: the new set is written into a staging
folder beside the old one and swapped in atomically (:func:`replace_folder`), so a kill
leaves the old complete set or the new one, never a mix and never stale files; files other
commands write into the folder (:data:`KEPT_ACROSS_RUNS`) are carried over."""
from __future__ import annotations

import os
import shutil
import sys
import time as _time
from pathlib import Path

from paretoexo.errors import InputError

def write_study(out: Path, tables, trial_files, reporter=None,
                figures: bool = False, jobs: int = 1) -> list[Path]:
    """Write the whole output set into a fresh folder beside ``out``, then swap it in;
    each stage's time to ``reporter`` (a :class:`paretoexo.study.runner.Reporter`). With ``jobs`` > 1 the trials' folders are written by
    that many worker processes while this one computes the statistics and the report
    (:func:`start_trial_folders`)."""
    from paretoexo.analysis.figures import report_figures, write_figures
    from paretoexo.analysis.report import report_html
    from paretoexo.analysis.stats import compute_stats, stats_csv_text, stats_markdown
    from paretoexo.io.storage import atomic_write_text, sync_filesystem
    from paretoexo.sweep.outputs import csv_text

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(out, None, "is a file; expected an output folder")
    stage = out.parent / f".{out.name}.new-{os.getpid()}"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        remove_abandoned_stages(out)
        stage.mkdir()
    except OSError as exc:
        raise InputError(out, None, f"cannot write the output folder here ({exc.strerror})") from None
    trial_folders = None
    try:
        clock = _time.perf_counter()
        trial_folders = start_trial_folders(stage, tables, trial_files, jobs)
        if (out / "optimized_front.csv").is_file():     # paretoexo optimize's, kept
            import pandas as pd

            tables.optimized = pd.read_csv(out / "optimized_front.csv")
        texts = {"hypervolume.csv": csv_text(tables.hypervolume), **tables.file_texts()}
        if getattr(tables, "assist", None) is not None:    # the [assist] savings
            texts["assist.csv"] = csv_text(tables.assist)
        clock = _stage(reporter, "tables and profiles formatted", clock)
        for name, text in texts.items():
            atomic_write_text(stage / name, text, durable=False)
        clock = _stage(reporter, "tables and profiles written", clock)
        stats = compute_stats(tables)
        atomic_write_text(stage / "stats.csv", stats_csv_text(stats), durable=False)
        atomic_write_text(stage / "stats.md", stats_markdown(stats, tables.name), durable=False)
        clock = _stage(reporter, "statistics", clock)
        drawn = report_figures(tables, stats)
        atomic_write_text(stage / "report.html", report_html(tables, stats, drawn),
                          durable=False)
        clock = _stage(reporter, "report", clock)
        trial_folders()
        clock = _stage(reporter, "trial folders waited for", clock)
        if figures:
            write_figures(stage / "figures", drawn)
            _stage(reporter, "static figures", clock)
        for name in KEPT_ACROSS_RUNS:       # written by other commands into the same folder
            if (out / name).is_file():
                shutil.copy2(out / name, stage / name)
        sync_filesystem(stage)              # every file on disk before the swap
        replace_folder(stage, out)
    finally:
        if trial_folders is not None and sys.exc_info()[0] is not None:
            try:                            # the workers are done before the stage goes
                trial_folders()
            except Exception:  # noqa: BLE001 - the error in flight is the one to raise
                pass
        shutil.rmtree(stage, ignore_errors=True)
    return sorted(p for p in out.rglob("*") if p.is_file())


def start_trial_folders(stage: Path, tables, trial_files, jobs: int):
    """Write every trial's folder (:func:`paretoexo.sweep.outputs.write_trial_outputs`) under
    ``stage/trials``: here, at once, for one job; else started on ``jobs`` loky worker
    processes (the pool of the simulations, reused), one call per trial. Returns the function
    that waits for them (raising a worker's error)."""
    from paretoexo.sweep.outputs import cycle_span, write_trial_folder, write_trial_outputs

    if jobs <= 1 or len(trial_files) <= 1:
        frames: dict = {}
        for (key, point), frame in tables.profiles.items():
            frames.setdefault(key, {})[point] = frame
        for key, trial, results, rows in trial_files:
            write_trial_outputs(stage / "trials" / key, trial, results, rows, False,
                                frames.get(key))
        return lambda: None
    from joblib import Parallel, delayed, parallel_config

    calls = (delayed(write_trial_folder)(stage / "trials" / key, cycle_span(trial), results, rows)
             for key, trial, results, rows in trial_files)
    from paretoexo.study.workers import worker_options

    with parallel_config(backend="loky", n_jobs=jobs, **worker_options()):
        pending = Parallel(return_as="generator_unordered", pre_dispatch="all")(calls)
    return lambda: sum(pending)


#: Files of an output folder that other commands write (``paretoexo optimize``) and a rerun
#: of the study keeps.
KEPT_ACROSS_RUNS = ("optimized_front.csv",)


def remove_abandoned_stages(out: Path) -> None:
    """Remove the staging and old folders of ``out`` that a killed run left behind (their
    process is gone)."""
    for path in out.parent.glob(f".{out.name}.*-*"):
        kind, _, pid = path.name.rpartition("-")
        if not kind.endswith((".new", ".old")) or not pid.isdigit() or not path.is_dir():
            continue
        try:
            os.kill(int(pid), 0)
            if int(pid) != os.getpid():
                continue                    # another live run is writing it
        except ProcessLookupError:
            pass
        except PermissionError:
            continue
        shutil.rmtree(path, ignore_errors=True)


def _stage(reporter, name: str, since: float) -> float:
    now = _time.perf_counter()
    if reporter is not None:
        reporter.stage(name, now - since)
    return now


def replace_folder(new: Path, target: Path) -> None:
    """Put folder ``new`` where ``target`` is, atomically where the system can (Linux
    ``renameat2(RENAME_EXCHANGE)``), else by two renames; the old folder is removed."""
    if not target.exists():
        os.rename(new, target)
        return
    if not _exchange(new, target):
        old = target.parent / f".{target.name}.old-{os.getpid()}"
        os.rename(target, old)
        os.rename(new, target)
        new = old
    shutil.rmtree(new, ignore_errors=True)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically with renameat2(RENAME_EXCHANGE); False where unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0
