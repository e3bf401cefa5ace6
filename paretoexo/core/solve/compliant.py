"""Compliant tendons in the redundancy solve (solver option ``tendon = "model"``).

Every muscle whose model gives it a compliant tendon (bundle array ``tendon_compliant``)
has its fibre length from the quasi-static tendon-fibre equilibrium at the solved activation
(:mod:`paretoexo.core.tendon`); the others keep the bundle's rigid-tendon states. The QP of
Eq. 4 is linear in a only for a fixed fibre state, so the two are solved jointly by a damped
fixed point (sequential QP):

1. start from the rigid-tendon solution a_0;
2. at a_k solve the equilibrium for every compliant muscle and frame: fibre length l_M,
   velocity, pennation, f_L, f_V, f_PE, and from them the force capacity
   F0 f_L f_V cos(alpha) and passive force F0 (f_PE + beta v~) cos(alpha), so that
   a_k Fcap + Fpass is the tendon force F0 f_T at a_k exactly;
3. solve the QP with that force model for a_QP (the dual Newton iteration warm-started from
   the last multipliers, :class:`WarmQP`; a full solve where it does not apply);
4. stop when max |a_QP - a_k| <= ``tendon_tol``; else a_{k+1} = a_k + w (a_QP - a_k), the
   relaxation w halved (down to 1/8) whenever the largest change grows. The returned
   solution is the full solve (any path, with its optimality check) at the last fibre state.

On subject 11 (46 compliant tendons of 80) the change falls by a factor of about 5 per
iteration: 8-9 iterations from the rigid solution to 1e-6.

Fibre velocity. v_M = v_MT cos(alpha) at the equilibrium fibre length
(:func:`paretoexo.core.tendon._balance`): the musculotendon velocity taken
up by the fibre, the tendon's own rate of stretch neglected in the velocity only. Two
alternatives were tried on subject 11 and do not converge: the frame-to-frame change of the
equilibrium fibre length (central differences in time) couples neighbouring frames through
f_V and the damping, and the long-tendon muscles' fibre length is so sensitive to activation
that the scheme oscillated (300 iterations, relaxation down to 1/8: activation changes of
0.15 remained at gasmed_r); OpenSim's own initial-equilibrium estimate (v_MT shared between
tendon and fibre by their stiffnesses, as in ``Millard2012EquilibriumMuscle::
estimateMuscleFiberState``) is discontinuous for unloaded muscles at a slack tendon, where
both stiffnesses vanish, and flips between the taut and the slack state (normalised velocity
changes of 0.2-0.3 at 10 % of the elements after 80 passes). The choice made overstates
the fibre speed of long-tendon muscles while their tendon stretches or recoils: an
approximation of the velocity, not of the force balance.

At the fixed point moment equilibrium holds with the true tendon forces, and the QP is
optimal for the force model linearised there (a stationary point of the scheme, not the
optimum of the nonlinear problem: the cost of an activation change through the fibre
length, d F_T/da - Fcap, is not in the QP's gradient). The returned :class:`Solution`
carries the fibre states (``fibres``, every muscle, n x m) that the energetics must use, and
``solver["tendon"]``: iterations, the last activation change, the equilibrium residual
|a Fcap + Fpass - F0 f_T(a)| / F0 at the returned activations, and the counts of elements
where the fibre sits at its minimum length or the tendon is slack
(:mod:`paretoexo.core.tendon`). If the scheme does not converge within
``tendon_iterations`` a SolverError names the frames and the worst muscle.
"""
from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np

from paretoexo.core.device import build_device
from paretoexo.core.solve.newton import dual_newton, polishable, primal_from_dual
from paretoexo.core.solve.problem import build_problem, prescribed_torques
from paretoexo.core.tendon import TendonModel
from paretoexo.errors import SolverError

#: The fibre-state arrays a compliant tendon changes (Trial names).
FIBRE_ARRAYS = ("fiber_length", "fiber_velocity", "pennation", "fl_active", "fv",
                "fl_passive", "force_capacity", "passive_force")
#: Smallest relaxation of the fixed point.
MIN_RELAXATION = 0.125


def solve_compliant(trial, config, caps, opts, rigid_solve, device_torque=None):
    """The solution of ``trial`` with compliant tendons by the sequential scheme of the
    module docstring; ``rigid_solve`` is :func:`paretoexo.core.solve.solve` (with the
    prescribed ``device_torque``, if any, bound), called with ``tendon="rigid"`` on the
    trial with the current fibre states."""
    start = _time.perf_counter()
    model = TendonModel.from_trial(trial)
    rigid = dict(opts, tendon="rigid")
    sol = rigid_solve(trial, config, caps, **rigid)
    c = model.compliant
    if not len(c):
        sol.fibres = {k: np.asarray(getattr(trial, k)).copy() for k in FIBRE_ARRAYS}
        sol.solver["tendon"] = {"compliant_muscles": 0, "iterations": 0, "converged": True}
        return sol
    tol, most = float(opts["tendon_tol"]), int(opts["tendon_iterations"])
    l_mt, v_mt = trial.mt_length[:, c], trial.mt_velocity[:, c]
    a = sol.activations[:, c].copy()
    warm = WarmQP(trial, config, caps, opts, sol, device_torque)
    relax, previous, w = 1.0, np.inf, None
    for done in range(1, most + 1):
        state = model.solve_equilibrium(a, l_mt, v_mt, start=w)
        w = state.fiber_length * state.cos_alpha
        current = with_fibres(trial, c, state)
        a_qp = warm.activations(current)
        if a_qp is None:                   # the warm start does not apply: a full solve
            a_qp = rigid_solve(current, config, caps, **rigid).activations
        da = np.abs(a_qp[:, c] - a)
        change = float(da.max())
        if change <= tol:
            break
        if change > previous:
            relax = max(0.5 * relax, MIN_RELAXATION)
        previous = change
        a = a + relax * (a_qp[:, c] - a)
    sol = rigid_solve(current, config, caps, **rigid)
    da = np.abs(sol.activations[:, c] - a)
    check = model.solve_equilibrium(sol.activations[:, c], l_mt, v_mt, start=w)
    residual = np.abs(sol.muscle_forces[:, c] - check.tendon_force) / model.max_isometric_force
    residual = np.where(check.clamped | check.slack, 0.0, residual)
    bad = (da > tol) | (residual > tol)
    info = {"compliant_muscles": int(len(c)), "iterations": done,
            "converged": not bad.any(), "relaxation": relax,
            "activation_change": float(da.max()),
            "equilibrium_residual": float(residual.max()),
            "unconverged_frames": [int(t) for t in np.flatnonzero(bad.any(axis=1))],
            "clamped": int(state.clamped.sum()), "slack": int(state.slack.sum()),
            "velocity": "v_MT cos(alpha) at the equilibrium fibre length"}
    if bad.any():
        raise SolverError(not_converged_message(trial, c, da, residual, tol, done))
    sol.fibres = fibre_arrays(trial, c, state)
    sol.solver["tendon"] = info
    sol.solver["wall_time"] = _time.perf_counter() - start
    return sol


class WarmQP:
    """The QP of one fibre state after another, each dual Newton solve
    (:func:`paretoexo.core.solve.newton.dual_newton`) started from the last one's
    multipliers (lambda = r / w_r^2 with reserves): the fibre states change little between
    iterations, so a few Newton steps suffice. Where the Newton path does not apply
    (:func:`~paretoexo.core.solve.newton.polishable`) or does not converge,
    :meth:`activations` returns None and the caller solves in full."""

    def __init__(self, trial, config, caps, opts, sol, device_torque=None):
        self.device = build_device(trial, config, caps)
        self.opts = opts
        self.given = (None if device_torque is None
                      else prescribed_torques(trial, self.device, device_torque))
        prob = build_problem(trial, self.device, opts, prescribed=self.given)
        self.usable = opts["path"] == "newton" and polishable(prob, opts)
        self.lam = sol.reserves[:, prob.coupled] / prob.w_r ** 2 if self.usable else None

    def activations(self, trial):
        if not self.usable:
            return None
        prob = build_problem(trial, self.device, self.opts, prescribed=self.given)
        lam, converged, _ = dual_newton(prob, self.lam.copy())
        if not converged.all():
            return None
        self.lam = lam
        return primal_from_dual(prob, lam)[0]


def fibre_arrays(trial, c, state) -> dict:
    """The bundle's fibre-state arrays (:data:`FIBRE_ARRAYS`, n x m) with the compliant
    muscles' columns ``c`` from the equilibrium ``state``."""
    out = {k: np.asarray(getattr(trial, k), float).copy() for k in FIBRE_ARRAYS}
    for k in FIBRE_ARRAYS:
        out[k][:, c] = getattr(state, k)
    return out


def with_fibres(trial, c, state):
    """``trial`` with the fibre states of :func:`fibre_arrays` (what the rigid QP reads)."""
    return replace(trial, **fibre_arrays(trial, c, state))


def not_converged_message(trial, c, da, residual, tol, iterations) -> str:
    """Where the scheme did not converge: the frame and muscle of the largest activation
    change or equilibrium residual."""
    worst = np.maximum(da, residual)
    t, i = np.unravel_index(int(np.argmax(worst)), worst.shape)
    frames = np.flatnonzero((worst > tol).any(axis=1))
    return (f"{trial.source}: compliant-tendon equilibrium did not converge in {iterations} "
            f"iterations at {len(frames)} frame(s) ({', '.join(str(f) for f in frames[:10])}"
            f"{', ...' if len(frames) > 10 else ''}); worst at frame {t} "
            f"(t = {trial.time[t]:.4f} s), muscle '{trial.muscles[c[i]]}': activation change "
            f"{da[t, i]:.3g}, equilibrium residual "
            f"{residual[t, i]:.3g} F0 (tolerance {tol:g})")
