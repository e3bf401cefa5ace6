"""What a study's provenance records about the code it ran on: the git commit of the
checkout and the versions of the packages that compute and draw its results."""
from __future__ import annotations

import importlib.metadata
import platform
import shutil
import subprocess
from pathlib import Path

#: The distributions whose versions a study records (paretoexo's dependencies and the
#: static-image exporter).
PACKAGES = ("paretoexo", "numpy", "numba", "scipy", "pandas", "cvxpy", "clarabel", "pymoo",
            "joblib", "plotly", "kaleido", "statsmodels", "opensim")


def git_commit(root: Path) -> dict[str, str | bool]:
    """``git rev-parse HEAD`` of ``root`` and whether tracked files differ from it
    (``git status --porcelain --untracked-files=no``); commit ``"unknown"`` where ``root`` is
    no git checkout or git is not installed."""
    git = shutil.which("git")
    if git is None or not (Path(root) / ".git").exists():
        return {"commit": "unknown", "modified": False}
    try:
        head = subprocess.run([git, "rev-parse", "HEAD"], cwd=root, capture_output=True,
                              text=True, timeout=30)
        status = subprocess.run([git, "status", "--porcelain", "--untracked-files=no"],
                                cwd=root, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return {"commit": "unknown", "modified": False}
    if head.returncode != 0:
        return {"commit": "unknown", "modified": False}
    return {"commit": head.stdout.strip(),
            "modified": status.returncode == 0 and bool(status.stdout.strip())}


def installed_versions(names) -> dict[str, str]:
    """The installed version of each distribution in ``names`` (``"not installed"`` where
    absent; :func:`importlib.metadata.version`)."""
    out = {}
    for name in names:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def package_versions() -> dict[str, str]:
    """The Python version and the installed version of every distribution of
    :data:`PACKAGES`."""
    return {"python": platform.python_version(), **installed_versions(PACKAGES)}
