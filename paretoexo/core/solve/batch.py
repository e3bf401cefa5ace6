"""Every cap vector of one trial and device configuration in one vectorised solve.

The per-frame problems of Eq. 4 for one trial and configuration share everything but the
device bounds: A (moment balance), b, the muscle bounds, w_r and the Hessian. So all cap
vectors of a sweep are solved by one batched dual Newton iteration
(:func:`paretoexo.core.solve.newton.dual_newton` with P cap vectors), in waves from the
loosest caps to the tightest, each frame problem warm-started from the multipliers of the
nearest cap vector already solved. The dual is strictly concave (w_r > 0), so its
maximiser is unique and the start changes the iterations, never the result beyond the
Newton tolerance. Every result passes the same optimality check (:mod:`.kkt`) as
:func:`paretoexo.core.solve.solve`; a cap vector whose frames the batch does not bring to
convergence, or whose options the Newton path does not cover, is solved on its own by
:func:`~paretoexo.core.solve.solve` (with its Clarabel fallback). A cap vector that fails
(infeasible, not optimal) is reported in its place as the :class:`SolverError`, not raised.
With compliant tendons (``tendon = "model"``) the batch is
:func:`paretoexo.core.solve.compliant_batch.solve_compliant_batch`.
"""
from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np

from paretoexo.core.device import build_device
from paretoexo.core.solve.kkt import check_optimality_batch, raise_if_not_optimal
from paretoexo.core.solve.newton import Dual, dual_newton, newton_info, polishable, primal_from_dual
from paretoexo.core.solve.problem import build_problem
from paretoexo.core.solve.solution import Solution, assemble_batch
from paretoexo.errors import SolverError
from paretoexo.options import SOLVER_DEFAULTS, validate_solver_options

#: Looseness levels (module docstring) solved together in one wave.
WAVE_LEVELS = 2

#: Cap vectors assembled into Solutions together.
ASSEMBLY_CHUNK = 16


def looseness_levels(caps: np.ndarray) -> np.ndarray:
    """(P,) the level of each cap vector (P x d): the sum over actuators of the rank of its
    cap among the distinct caps of that actuator, largest (or uncapped) first. Level 0 is
    the loosest; a cap vector's neighbours one grid step tighter are one level up."""
    levels = np.zeros(len(caps), int)
    if caps.shape[1] == 0:
        return levels
    for column in np.unique(caps, axis=1).T:
        distinct = np.unique(column)[::-1]
        levels += np.searchsorted(-distinct, -column)
    return levels


def cap_distance(caps: np.ndarray, solved: np.ndarray) -> np.ndarray:
    """(P, S) max-norm distance in N m between cap vectors, an uncapped actuator counted at
    twice the largest finite cap (so every capped vector is nearer its capped neighbours)."""
    if caps.shape[1] == 0:
        return np.zeros((len(caps), len(solved)))
    finite = caps[np.isfinite(caps)]
    ceiling = 2.0 * (float(finite.max()) if finite.size else 1.0)
    a, b = np.minimum(caps, ceiling), np.minimum(solved, ceiling)
    return np.max(np.abs(a[:, None, :] - b[None, :, :]), axis=-1)


def solve_waves(prob, caps: np.ndarray):
    """Batched Newton over the cap vectors ``caps`` (P x d) of one problem, in waves of
    :data:`WAVE_LEVELS` looseness levels, each frame problem started from the multipliers
    of the nearest cap vector solved before (the first wave from the unbounded solution).
    A cap vector that a looser solved one already satisfies (its device torques within
    these caps at every frame) has that solution exactly (the optimum over a set is the
    optimum over any subset that holds it; the projections of its multipliers onto these
    caps are the same torques) and is not iterated. Returns lambda
    (n x P x k), the per-frame-problem converged flags (n x P) and each cap vector's
    iterations."""
    n, k = prob.b.shape
    P = len(caps)
    lam = np.zeros((n, P, k))
    converged = np.zeros((n, P), bool)
    iterations = np.zeros(P, int)
    peaks = np.full(caps.shape, np.inf)          # max_t |u| of each solved cap vector
    levels = looseness_levels(caps)
    solved = np.zeros(P, bool)
    MH = prob.M @ np.linalg.inv(prob.H) if len(prob.H) else prob.M
    for first in range(0, int(levels.max()) + 1, WAVE_LEVELS):
        wave = np.flatnonzero((levels >= first) & (levels < first + WAVE_LEVELS))
        done = np.flatnonzero(solved)
        wave = _reuse_looser(wave, done, caps, levels, peaks, lam, converged, solved)
        if not len(wave):
            continue
        if len(done):
            nearest = done[np.argmin(cap_distance(caps[wave], caps[done]), axis=1)]
            start = lam[:, nearest, :]
        else:
            start = Dual(prob, caps[wave]).unconstrained_start()
        lam[:, wave], converged[:, wave], iterations[wave] = dual_newton(
            prob, start, caps=caps[wave])
        solved[wave] = converged[:, wave].all(axis=0)
        torque = np.minimum(np.abs(prob.w_exo ** 2 * lam[:, wave] @ MH), caps[wave][None])
        peaks[wave] = np.max(torque, axis=0, initial=0.0)
        for p in wave[np.argsort(levels[wave], kind="stable")]:   # within the wave too
            looser = np.flatnonzero(solved & (levels < levels[p]))
            if solved[p]:
                _reuse_looser(np.array([p]), looser, caps, levels, peaks, lam, converged, solved)
    return lam, converged, iterations


def _reuse_looser(wave, done, caps, levels, peaks, lam, converged, solved):
    """Give every cap vector of ``wave`` that a solved looser one of ``done`` satisfies
    (caps at least as large, peak device torques within these caps) the solution of the
    loosest such one (the lowest level, then the first), so that cap vectors with the same
    optimum get the same numbers; returns the others."""
    if not len(done):
        return wave
    rest = []
    for p in wave:
        fits = np.all(caps[done] >= caps[p], axis=1) & np.all(peaks[done] <= caps[p], axis=1)
        if fits.any():
            candidates = done[fits]
            q = candidates[np.lexsort((candidates, levels[candidates]))[0]]
            lam[:, p], converged[:, p], solved[p] = lam[:, q], True, True
            peaks[p] = peaks[q]
        else:
            rest.append(p)
    return np.array(rest, int)


def solve_batch(trial, config: str = "none", caps_list=(None,), **options
                ) -> list[Solution | SolverError]:
    """Solve ``trial`` with device ``config`` for every caps of ``caps_list`` (each None =
    ideal, or ``{"hip": N m, "knee": N m}``), options as :func:`~paretoexo.core.solve.solve`.
    Returns one entry per caps, in order: the :class:`Solution` (equal to the one-at-a-time
    solve within the solver tolerance, module docstring), or the :class:`SolverError` that
    solve would raise for it. Options and every caps are validated before any work starts."""
    from paretoexo.core.solve import compliant_tendons, note_rigid_tendons, solve

    opts = dict(SOLVER_DEFAULTS, **validate_solver_options(options, source="solve_batch()"))
    if (compliant_tendons(trial, opts) and opts["path"] == "newton"
            and not opts["activation_dynamics"]):    # compliant tendons: .compliant_batch
        from paretoexo.core.solve.compliant_batch import solve_compliant_batch

        return solve_compliant_batch(trial, config, list(caps_list), opts, solve)
    devices = [build_device(trial, config, caps) for caps in caps_list]
    out: list = [None] * len(devices)
    groups: dict[tuple, list[int]] = {}
    for i, device in enumerate(devices):       # capped at 0 = a different set of unknowns
        groups.setdefault(tuple(device.caps > 0), []).append(i)
    for members in groups.values():
        prob = build_problem(trial, devices[members[0]], opts)
        batched = [i for i in members if opts["path"] == "newton"
                   and not compliant_tendons(trial, opts) and polishable(
            replace(prob, caps=devices[i].caps[prob.free].astype(float)), opts)]
        if batched:
            _solve_group(trial, devices, prob, opts, batched, out)
            for i in batched:
                if isinstance(out[i], Solution):
                    note_rigid_tendons(out[i], opts)
        for i in members:
            if out[i] is None:
                out[i] = _solve_alone(solve, trial, config, caps_list[i], options)
    return out


def _solve_alone(solve, trial, config, caps, options):
    try:
        return solve(trial, config, caps, **options)
    except SolverError as exc:
        return exc


def _solve_group(trial, devices, prob, opts, members, out) -> None:
    """The batched Newton solve of ``members`` (indices into ``devices``, one free-actuator
    set, one problem ``prob``); fills ``out`` with the Solutions and SolverErrors of the
    cap vectors whose every frame converged, leaves the others None."""
    start = _time.perf_counter()
    caps = np.array([devices[i].caps[prob.free] for i in members], float).reshape(
        len(members), len(prob.free))
    lam, converged, iterations = solve_waves(prob, caps)
    done = [p for p in range(len(members)) if converged[:, p].all()]
    if not done:
        return
    lam = lam[:, done]
    a, u, r = primal_from_dual(prob, lam, caps[done])
    kkt = check_optimality_batch(prob, caps[done], a, u, r, lam)
    share = (_time.perf_counter() - start) / len(members)
    infos = []
    for j, p in enumerate(done):
        info = newton_info(prob, int(iterations[p]), share, None, pairs=len(members))
        info.pop("lambda")
        info.update(wall_time=share, kkt=kkt[j])
        infos.append(info)
    sols = []
    for c in range(0, len(done), ASSEMBLY_CHUNK):   # small blocks stay in cache
        part = slice(c, c + ASSEMBLY_CHUNK)
        sols += assemble_batch(trial, [devices[members[p]] for p in done[part]], prob, opts,
                               a[:, part], u[:, part], r[:, part], infos[part])
    for p, sol in zip(done, sols):
        try:
            raise_if_not_optimal(sol, trial)
            out[members[p]] = sol
        except SolverError as exc:
            out[members[p]] = exc
