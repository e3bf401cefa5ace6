"""The simulation cache: one verified ``.npz`` per simulation, keyed by what decides its result.

The key hashes the simulation's inputs (the bundle's bytes, the configuration, the caps, the
solver and metabolic options), the code that computes a simulation (its syntax, not its
docstrings or comments, :mod:`paretoexo.io.source`: the bundle reader, the device, solver
and energetics, the simulation and its scores; not the tables, writers or reports) and the
versions of the numerical libraries it runs on. A
point's label is presentation and is not in the key: adding a cap to a grid relabels the
points but reuses every finished simulation.

Each entry records its own key and the sha256 of its payload. An entry that is corrupt,
truncated or filed under another key is reported with its path and recomputed, never used.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import warnings
from functools import lru_cache
from pathlib import Path

from paretoexo.io.source import source_digest
from paretoexo.io.storage import atomic_write_bytes, sync_filesystem
from paretoexo.sweep.points import DesignPoint
from paretoexo.sweep.simulate import (PointResult, point_result_digest, point_result_from_bytes,
                                      point_result_to_bytes)

#: Modules and packages whose source decides a simulation's result.
SIMULATION_CODE = ("paretoexo.io.trial", "paretoexo.core", "paretoexo.options",
                   "paretoexo.sweep.points",
                   "paretoexo.sweep.scores", "paretoexo.sweep.simulate")

#: Libraries whose version can change a simulation's numbers.
SIMULATION_LIBRARIES = ("numpy", "scipy", "clarabel", "cvxpy")


def _sources(name: str) -> list[Path]:
    module = importlib.import_module(name)
    path = Path(module.__file__)
    if path.name == "__init__.py":
        return sorted(path.parent.rglob("*.py"))
    return [path]


@lru_cache(maxsize=1)
def code_version() -> str:
    """A hash of the source of :data:`SIMULATION_CODE` and the versions of
    :data:`SIMULATION_LIBRARIES`."""
    from paretoexo import __version__

    h = hashlib.sha256(__version__.encode())
    h.update(source_digest([p for name in SIMULATION_CODE for p in _sources(name)]).encode())
    h.update(json.dumps(library_versions(), sort_keys=True).encode())
    return h.hexdigest()[:16]


def library_versions() -> dict[str, str]:
    """The installed versions of :data:`SIMULATION_LIBRARIES`."""
    from paretoexo.study.environment import installed_versions

    return installed_versions(SIMULATION_LIBRARIES)


@lru_cache(maxsize=1)
def loads_code_version() -> str:
    """A hash of the source of :mod:`paretoexo.loads` (the joint-load figures a result
    carries when a study asks for them)."""
    return source_digest(_sources("paretoexo.loads"))[:16]


def simulation_key(bundle_sha: str, point: DesignPoint, solve_options: dict,
                   metabolic_options: dict, code: str, joint_loads: bool = False) -> str:
    """The cache key of one simulation (labels are not part of it). A result with joint
    loads is another entry than one without, keyed on the loads' source too."""
    doc = {"bundle": bundle_sha, "config": point.config, "hip": point.hip_cap,
           "knee": point.knee_cap, "solver": solve_options,
           "metabolics": metabolic_options, "code": code}
    if joint_loads:
        doc["loads"] = loads_code_version()
    payload = json.dumps(doc, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:24]


class SimulationCache:
    """A folder of verified simulation results, ``<folder>/<key>.npz``."""

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.npz"

    def store(self, key: str, result: PointResult, durable: bool = True) -> Path:
        """Write a result atomically, recording its key and the sha256 of its body
        (``durable=False``: no fsync; :meth:`store_all` makes a batch durable at once)."""
        record = point_result_to_bytes(result, extra={
            "cache_key": key, "content_sha256": point_result_digest(result)})
        return atomic_write_bytes(self.path(key), record, durable)

    def store_all(self, pairs) -> None:
        """Store every (key, result) of ``pairs``, then flush them to disk with one
        :func:`paretoexo.io.storage.sync_filesystem` (one call, not one fsync per entry)."""
        pairs = list(pairs)
        for key, result in pairs:
            self.store(key, result, durable=False)
        if pairs:
            sync_filesystem(self.folder)

    def load(self, key: str, point: DesignPoint) -> PointResult | None:
        """The stored result of ``key``, relabelled as ``point``; None if absent. A corrupt
        entry or one filed under another key warns with its path, is removed and gives None
        (it is then recomputed)."""
        path = self.path(key)
        if not path.exists():
            return None
        try:
            result, meta = point_result_from_bytes(path.read_bytes())
            if meta.get("cache_key") != key:
                problem = f"it records the key {meta.get('cache_key')!r}"
            elif meta.get("content_sha256") != point_result_digest(result):
                problem = "its content does not match its recorded sha256"
            else:
                problem = None
        except Exception as exc:  # noqa: BLE001 - any unreadable entry is recomputed
            problem = f"it cannot be read ({type(exc).__name__}: {exc})"
        if problem is not None:
            warnings.warn(f"{path}: cache entry ignored and recomputed: {problem}", stacklevel=2)
            path.unlink(missing_ok=True)
            return None
        same = (result.point.config, result.point.hip_cap, result.point.knee_cap) == \
            (point.config, point.hip_cap, point.knee_cap)
        if not same:
            warnings.warn(f"{path}: cache entry holds another design point and is recomputed",
                          stacklevel=2)
            path.unlink(missing_ok=True)
            return None
        result.point = point
        return result
