"""Muscle redundancy with the exoskeleton in the loop (METHOD.md section 3, paper Eq. 3-4).

At every frame t the solver finds muscle activations ``a`` (m), device actuator torques
``u`` (d, actuator space, see :mod:`paretoexo.core.device`) and reserve torques ``r`` minimising

    J_t = sum_i a_i^2 + sum_j (u_j / w_exo)^2 + sum_k (r_k / w_r_k)^2          (paper Eq. 4)

subject to moment equilibrium on every *coupled* coordinate k

    sum_i R_ki (a_i Fcap_i + Fpass_i) + [M u]_k + r_k = tau_ID_k,
    0 <= a_i <= 1,   |u_j| <= cap_j.

``R`` = ``trial.moment_arms``, ``Fcap`` = ``trial.force_capacity`` (F0 fl fv cos(alpha),
rigid tendon), ``Fpass`` = ``trial.passive_force``, ``tau_ID`` = ``trial.moments``, ``M``
the device map. Defaults w_exo = 1000 N m, w_r = 1 N m (METHOD.md 3); every option, its
unit and range: :data:`paretoexo.options.SOLVER_SCHEMA`, checked before any work starts.

The parts: :mod:`.problem` (coupled coordinates, reserve weights, the device cost metric,
the problem data), :mod:`.newton` (the semismooth-Newton dual solver and polish),
:mod:`.stacked` (the stacked Clarabel QP with the activation-dynamics rows),
:mod:`.reference` (the cvxpy reference paths), :mod:`.kkt` (the optimality certificate and
failure diagnosis) and :mod:`.solution` (:class:`Solution`, the reserve flag).

Solver paths. ``path="newton"`` (default) is our vectorised solver: semismooth Newton on
the per-frame dual equation G(lambda) = A a*(lambda) + M u*(lambda) + r*(lambda) - b = 0
(the projections above), all frames at once, each step an ascent direction of the concave
dual with Armijo backtracking, started from the unbounded solution; where it does not
apply (activation dynamics, no reserves, joint-space device cost with caps) or does not
converge on some frame it falls back to ``"clarabel"``, which stacks every frame into one
sparse QP solved once by ``clarabel.DefaultSolver`` (and is then polished by the same
Newton iteration where it applies). ``path="cvxpy"`` is the reference: a cvxpy problem
with Parameters compiled once (DPP) and solved frame by frame with Clarabel (with
activation dynamics, one cvxpy problem over the cycle). Every path's result passes the
same optimality check.

Batches. :func:`solve_batch` solves every cap vector of one trial and configuration in one
vectorised Newton iteration (:mod:`.batch`), each result equal to :func:`solve`'s within the
solver tolerance, a failing cap vector reported in its place.

Compliant tendons (``tendon="model"``): Fcap and Fpass then follow from the tendon-fibre
equilibrium at the solved activations, solved jointly with the QP by a damped fixed point
(:mod:`.compliant`); on the Newton path with a solved device every frame is a row of one
vectorised iteration (:mod:`.compliant_batch`), and a batch iterates only the frames where
a cap binds.
"""
from __future__ import annotations

import time as _time
from functools import partial

from paretoexo.core.device import build_device
from paretoexo.core.solve.kkt import check_optimality, raise_if_not_optimal
from paretoexo.core.solve.newton import polishable, solve_newton
from paretoexo.core.solve.problem import (Problem, build_problem, coupled_coordinates,
                                          prescribed_torques)
from paretoexo.core.solve.reference import solve_cvxpy
from paretoexo.core.solve.solution import Solution, assemble
from paretoexo.core.solve.stacked import solve_stacked
from paretoexo.core.solve.batch import solve_batch  # noqa: E402 - needs solve's parts above
from paretoexo.errors import InputError
from paretoexo.options import SOLVER_DEFAULTS as DEFAULTS
from paretoexo.options import validate_solver_options

__all__ = ["DEFAULTS", "Solution", "coupled_coordinates", "prescribed_torques", "solve",
           "solve_batch"]


def solve(trial, config: str = "none", caps=None, device_torque=None, **options) -> Solution:
    """Resolve muscle redundancy for ``trial`` with device ``config`` ("none", "mono" or
    "bi") and torque ``caps`` (None = ideal, or ``{"hip": N m, "knee": N m}``, shared left
    and right). Options (see ``DEFAULTS`` and the module docstring): w_exo, w_r, passive,
    reserves, activation_dynamics, tau_act, tau_deact, path, moment_arm_tol, reserve_rel,
    reserve_abs, tol, polish, kkt_tol, verbose. Every option and the caps are validated
    (:func:`paretoexo.options.validate_solver_options`) before any work starts.

    ``device_torque``: a *prescribed* device torque (an (n_frames x n_actuators) array in
    actuator space, or named columns in actuator or joint space, see
    :func:`~paretoexo.core.solve.problem.prescribed_torques`). Then only muscles and
    reserves are solved, on b = tau_ID - R Fpass - M u_given, and the Solution carries the
    given torque as its device torque (no caps: a prescribed torque is not bounded)."""
    opts = dict(DEFAULTS, **validate_solver_options(options, source="solve()"))
    if device_torque is not None and caps is not None:
        raise InputError("solve()", "caps", "given with device_torque; a prescribed device "
                         "torque is not bounded by caps (leave caps None)")
    if compliant_tendons(trial, opts):     # the rows of .compliant_batch, or .compliant
        rigid_solve = partial(solve, device_torque=device_torque)
        if opts["path"] == "newton" and not opts["activation_dynamics"]:
            from paretoexo.core.solve.compliant_batch import solve_frames   # rows at once
            return solve_frames(trial, config, caps, opts, rigid_solve,
                                device_torque=device_torque)
        from paretoexo.core.solve.compliant import solve_compliant
        return solve_compliant(trial, config, caps, opts, rigid_solve, device_torque)
    device = build_device(trial, config, caps)
    given = (None if device_torque is None
             else prescribed_torques(trial, device, device_torque))
    prob = build_problem(trial, device, opts, prescribed=given)
    start = _time.perf_counter()
    a, u, r, info = _solve_path(prob, opts, trial)
    info["wall_time"] = _time.perf_counter() - start
    info["kkt"] = check_optimality(prob, a, u, r, info.pop("lambda", None),
                                    coupled_frames=bool(opts["activation_dynamics"]))
    info["device_torque"] = "solved" if given is None else "prescribed"
    sol = assemble(trial, device, prob, opts, a, u, r, info)
    raise_if_not_optimal(sol, trial)
    note_rigid_tendons(sol, opts)
    return sol


def compliant_tendons(trial, opts) -> bool:
    """Whether the solve has compliant tendons: ``tendon = "model"`` on a bundle that
    carries its model's Millard2012 tendons (:attr:`paretoexo.io.trial.Trial.
    has_tendon_curves`); a bundle without them (other muscle classes, such as gait2392's
    Thelen2003Muscle) is solved with rigid tendons, and the solution says so
    (:func:`note_rigid_tendons`)."""
    return opts["tendon"] == "model" and trial.has_tendon_curves


def note_rigid_tendons(sol, opts) -> None:
    """Record in ``sol.solver["tendon"]`` that ``tendon = "model"`` found no tendon curves
    in the bundle and the tendons were rigid."""
    if opts["tendon"] == "model":
        sol.solver["tendon"] = {"compliant_muscles": 0, "converged": True,
                                "model": "rigid: the bundle carries no Millard2012 tendon "
                                         "curves (prepared from another muscle class)"}


def _solve_path(prob: Problem, opts, trial):
    """(a, u, r, info) from the path ``opts["path"]`` names (module docstring): Newton
    where it applies, falling back to the stacked QP on frames it does not converge on."""
    if opts["path"] == "newton" and polishable(prob, opts):
        result, unconverged = solve_newton(prob)
        if result is not None:
            return result
        a, u, r, info = solve_stacked(prob, opts, trial)
        info["newton_fallback"] = unconverged
        return a, u, r, info
    if opts["path"] in ("clarabel", "newton"):
        return solve_stacked(prob, opts, trial)
    return solve_cvxpy(prob, opts, trial)
