"""Mesh refinement where a predicted motion is not resolved in time.

A direct-collocation solution meets the dynamics at its collocation points only. Where the
motion changes faster than the mesh (a heel landing on its contact), the residual from the
speeds' spline (:mod:`.residuals`) exceeds the residual guideline of Hicks et al. 2015
between the points, and the solve's numbers depend on the mesh. As in the mesh refinement
of direct collocation (Betts 2010, Practical Methods for Optimal Control, Sec. 4.7), the
intervals where that error is too large are split and the problem solved again from the
coarser solution, until the motion is resolved:

* an interval's error is the worst guideline ratio (|r| / bound, :meth:`Residuals
  .ratio_by_time`) at the grid times inside it, its ends included;
* an interval whose error ``e`` exceeds 1 is split into ``n`` equal parts,
  ``n = min(max_split, ceil(e ** (1 / order)) + 1)``: for a residual falling as the
  interval length to the power ``order``, ``ceil(e ** (1 / order))`` parts bring it to
  the bound, and one more leaves a margin for the motion moving as the mesh changes;
  the other intervals are kept.
"""
from __future__ import annotations

import math

import numpy as np


def interval_errors(mesh, duration: float, time, ratio) -> np.ndarray:
    """(N,) the worst of ``ratio`` (per grid time) over each interval of ``mesh`` (interval
    ends in fractions of ``duration``), its ends included; 0 for an interval without a
    grid time."""
    mesh = np.asarray(mesh, float) * duration
    time, ratio = np.asarray(time, float), np.asarray(ratio, float)
    tol = 1e-9 * duration
    out = np.zeros(len(mesh) - 1)
    for k, (a, b) in enumerate(zip(mesh[:-1], mesh[1:])):
        inside = (time >= a - tol) & (time <= b + tol)
        out[k] = ratio[inside].max() if inside.any() else 0.0
    return out


def refined_mesh(mesh, errors, order: float = 3.0, max_split: int = 8) -> np.ndarray:
    """``mesh`` (interval ends, ascending) with each interval whose error (``errors``, one
    per interval, :func:`interval_errors`) exceeds 1 split into equal parts (module
    docstring); unchanged where every error is at most 1."""
    mesh = np.asarray(mesh, float)
    errors = np.asarray(errors, float)
    if len(errors) != len(mesh) - 1:
        raise ValueError(f"{len(errors)} errors for {len(mesh) - 1} mesh intervals")
    points = [mesh[0]]
    for a, b, error in zip(mesh[:-1], mesh[1:], errors):
        parts = 1 if not error > 1.0 else min(max_split, _parts(error, order) + 1)
        points.extend(np.linspace(a, b, parts + 1)[1:])
    return np.array(points)


def _parts(error: float, order: float) -> int:
    """ceil(error ** (1 / order)), an exact root (27 ** (1 / 3)) not rounded up."""
    root = error ** (1.0 / order)
    return math.ceil(root - 1e-9 * root)
