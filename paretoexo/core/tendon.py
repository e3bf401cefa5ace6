"""Quasi-static tendon-fibre equilibrium of Millard2012EquilibriumMuscle, without OpenSim.

For a muscle whose model gives it a compliant tendon, at activation a, musculotendon
length l_MT and normalised fibre velocity v~ = v_M / (l_opt v_max) (v_M = v_MT cos(alpha)
by default, see :mod:`paretoexo.core.solve.compliant` for why; or given), the fibre
length l_M solves the force balance along the tendon (Millard et al. 2013, J Biomech Eng 135:021005,
Eq. 8, the damped model OpenSim implements)

    F0 [a f_L(l~M) f_V(v~) + f_PE(l~M) + beta v~] cos(alpha) = F0 f_T(l~T),

l~M = l_M / l_opt, l~T = l_T / l_Ts, with the constant-thickness pennation model
(OpenSim's ``MuscleFixedWidthPennationModel``): h = l_opt sin(alpha_opt),
l_M cos(alpha) = sqrt(l_M^2 - h^2) and l_T = l_MT - l_M cos(alpha). The curves are the
model's own (:data:`paretoexo.opensim.muscles.CURVE_KINDS`), tabulated with OpenSim at
prepare time and interpolated here by cubic Hermite interpolation of OpenSim's values and
slopes (:class:`CurveTable`), linear beyond each curve's domain as OpenSim's
SmoothSegmentedFunction is.

The unknown is the fibre length along the tendon w = l_M cos(alpha), bracketed by
[w_min, l_MT - l_Ts] (w_min from OpenSim's ``getMinimumFiberLength``; at the upper end the
tendon is at its slack length and carries nothing) and found by Newton's method safeguarded
by bisection to ``EQUILIBRIUM_TOL`` F0 (:meth:`TendonModel.solve_equilibrium`; every element
is a scalar root-finding problem, compiled with numba in :func:`_equilibrium`, so that each
stops on its own and the iteration makes no array temporaries). Two states have no root
in the bracket and are reported, not hidden: a fibre at its minimum length that pulls harder
than the tendon (``clamped``, OpenSim clamps the fibre there too), and a slack tendon with a
compressive fibre force (a shortening, inactive fibre whose damping force is negative;
``slack``), where the fibre is taken at the slack-tendon length, i.e. the rigid-tendon state,
and its fibre force is carried as in the rigid-tendon model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from paretoexo.errors import InputError
from paretoexo.opensim.muscles import CURVE_KINDS

#: Equilibrium residual (fraction of F0) at which the Newton iteration stops: far below
#: OpenSim's own tolerance in ``computeInitialFiberEquilibrium`` (1e-8 F0).
EQUILIBRIUM_TOL = 1e-11
#: Newton / bisection iterations per equilibrium solve.
EQUILIBRIUM_ITERATIONS = 80
#: Bracket width (m) at which the root is located to round-off.
ROOT_WIDTH = 1e-15

#: The bundle arrays the equilibrium needs (:class:`paretoexo.io.trial.Trial`).
TENDON_ARRAYS = ("tendon_compliant", "fiber_damping", "minimum_fiber_length", "curve_rows",
                 "curve_domain", "curve_values", "curve_slopes")

#: The curves of the force balance, in the order :func:`_balance` reads their rows.
_BALANCE_CURVES = ("fl_active", "fl_passive", "fv", "tendon")
#: The FibreState arrays :func:`_equilibrium` returns, in its order.
_STATE_ARRAYS = ("fiber_length", "fiber_velocity", "pennation", "cos_alpha", "fl_active", "fv",
                 "fl_passive", "force_capacity", "passive_force", "tendon_force", "residual")


@dataclass
class CurveTable:
    """Tabulated curves: row k has ``values`` and ``slopes`` at N equally spaced nodes over
    ``domain[k]``. :meth:`evaluate` interpolates by cubic Hermite (:func:`_hermite`)."""

    domain: np.ndarray      # (K, 2)
    values: np.ndarray      # (K, N)
    slopes: np.ndarray      # (K, N)

    def __post_init__(self):
        self.flat = (np.ascontiguousarray(self.values, dtype=float).ravel(),
                     np.ascontiguousarray(self.slopes, dtype=float).ravel(),
                     np.ascontiguousarray(self.domain, dtype=float),
                     int(np.shape(self.values)[1]))

    def evaluate(self, row, x):
        """(value, slope) of curve ``row`` (int array broadcasting with ``x``) at ``x``."""
        x = np.asarray(x, float)
        row = np.broadcast_to(np.asarray(row, np.int64), x.shape)
        value, slope = _evaluate_many(*self.flat, np.ascontiguousarray(row).ravel(),
                                      np.ascontiguousarray(x).ravel())
        return value.reshape(x.shape), slope.reshape(x.shape)


@njit(cache=True)
def _hermite(values, slopes, domain, nodes, row, x):
    """(value, slope) of tabulated curve ``row`` at ``x``: the cubic Hermite polynomial of
    OpenSim's values and slopes at the nodes around x (error h^4 max|f''''|/384 where the
    curve is smooth between nodes, h^3 times the jump of f''' across a Bezier segment joint;
    OpenSim's quintic Bezier segments are C2). Beyond the domain: the end interval's
    polynomial at the end point, continued with its slope there (the end node's slope), as
    OpenSim's SmoothSegmentedFunction continues linearly."""
    lo, hi = domain[row, 0], domain[row, 1]
    step = (hi - lo) / (nodes - 1)
    xc = min(max(x, lo), hi)
    u = (xc - lo) / step
    j = min(int(u), nodes - 2)
    t = u - j
    i = row * nodes + j
    y0, y1 = values[i], values[i + 1]
    s0, s1 = slopes[i] * step, slopes[i + 1] * step
    t2 = t * t
    dy = y1 - y0
    value = y0 + t * s0 + t2 * (3 * dy - 2 * s0 - s1) + t2 * t * (s0 + s1 - 2 * dy)
    slope = (s0 + 2 * t * (3 * dy - 2 * s0 - s1) + 3 * t2 * (s0 + s1 - 2 * dy)) / step
    return value + slope * (x - xc), slope


@njit(cache=True)
def _evaluate_many(values, slopes, domain, nodes, rows, x):
    value, slope = np.empty(len(x)), np.empty(len(x))
    for e in range(len(x)):
        value[e], slope[e] = _hermite(values, slopes, domain, nodes, rows[e], x[e])
    return value, slope


@njit(cache=True)
def _bracket(l_mt, lts, h, lmin):
    """[w_min, l_MT - l_Ts] of the module docstring, the fibre length along the tendon at
    the minimum fibre length and at a slack tendon (not below w_min)."""
    w_lo = np.sqrt(max(lmin * lmin - h * h, 0.0))
    return w_lo, max(l_mt - lts, w_lo)


@njit(cache=True)
def _balance(w, a, l_mt, v_mt, v_fixed, fixed, l0, lts, h, vmax, beta, rows,
             values, slopes, domain, nodes):
    """g(w) = (fibre force along the tendon - tendon force) / F0 of the module docstring's
    balance at the fibre length along the tendon w, and dg/dw (the fibre's stiffness along
    the tendon plus the tendon's; with v_M = v_MT cos(alpha), the velocity's dependence on
    w through cos(alpha) included); then f_L, f_PE, f_V and f_T there. ``rows``: the
    muscle's four curve rows (a tuple) in :data:`_BALANCE_CURVES` order; ``fixed``: the fibre velocity is
    ``v_fixed`` (m/s)."""
    lm = np.sqrt(w * w + h * h)
    cos_a = w / lm
    if fixed:
        v, dv_dw = v_fixed / (l0 * vmax), 0.0
    else:
        v = v_mt * cos_a / (l0 * vmax)
        dv_dw = v_mt / (l0 * vmax) * h * h / lm ** 3
    r_fl, r_fpe, r_fv, r_ft = rows
    fl, dfl = _hermite(values, slopes, domain, nodes, r_fl, lm / l0)
    fpe, dfpe = _hermite(values, slopes, domain, nodes, r_fpe, lm / l0)
    fv, dfv = _hermite(values, slopes, domain, nodes, r_fv, v)
    ft, dft = _hermite(values, slopes, domain, nodes, r_ft, (l_mt - w) / lts)
    fibre = a * fl * fv + fpe + beta * v
    dfibre_dw = (a * dfl * fv + dfpe) / l0 * cos_a + (a * fl * dfv + beta) * dv_dw
    dg = dfibre_dw * cos_a + fibre * h * h / lm ** 3 + dft / lts
    return fibre * cos_a - ft, dg, fl, fpe, fv, ft


@njit(cache=True)
def _equilibrium(a, l_mt, v_mt, start, v_fixed, fixed, ends, has_ends, col, l0, lts, h, f0,
                 vmax, beta, lmin, rows, values, slopes, domain, nodes):
    """The fibre state of every element e (muscle ``col[e]``; the muscle parameters are
    indexed by column): the root of :func:`_balance` on [w_min, l_MT - l_Ts] by Newton's
    method safeguarded by bisection, from ``start[e]`` (or the bracket's middle where NaN),
    to EQUILIBRIUM_TOL or a bracket of ROOT_WIDTH; ``clamped`` where the balance is already
    >= 0 at w_min (the fibre stays there), ``slack`` where it is <= 0 at the slack-tendon
    end (the fibre is taken there); with ``has_ends`` those two tests read the balance at
    the ends from ``ends`` (:func:`_end_balances`) instead of evaluating it. Returns the
    :data:`_STATE_ARRAYS` (11 x E) and the two flags."""
    n = len(a)
    out = np.empty((11, n))
    clamped = np.zeros(n, np.bool_)
    slack = np.zeros(n, np.bool_)
    for e in range(n):
        k = col[e]
        r = (rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3])     # scalars: no array view
        ae, le, ve, vf = a[e], l_mt[e], v_mt[e], (v_fixed[e] if fixed else 0.0)
        w_lo, w_hi = _bracket(le, lts[k], h[k], lmin[k])
        w = w_lo
        if has_ends:
            clamped[e] = ae * ends[0, e] + ends[1, e] >= 0.0
            slack[e] = not clamped[e] and ae * ends[2, e] + ends[3, e] <= 0.0
            if clamped[e] or slack[e]:
                w = w_hi if slack[e] else w_lo
                g, dg, fl, fpe, fv, ft = _balance(w, ae, le, ve, vf, fixed, l0[k], lts[k],
                                                  h[k], vmax[k], beta[k], r, values, slopes,
                                                  domain, nodes)
        else:
            g, dg, fl, fpe, fv, ft = _balance(w, ae, le, ve, vf, fixed, l0[k], lts[k], h[k],
                                              vmax[k], beta[k], r, values, slopes,
                                              domain, nodes)
            clamped[e] = g >= 0.0
            if not clamped[e]:
                w = w_hi
                g, dg, fl, fpe, fv, ft = _balance(w, ae, le, ve, vf, fixed, l0[k], lts[k],
                                                  h[k], vmax[k], beta[k], r, values,
                                                  slopes, domain, nodes)
                slack[e] = g <= 0.0
        if not (clamped[e] or slack[e]):
            w = 0.5 * (w_lo + w_hi) if np.isnan(start[e]) else min(max(start[e], w_lo), w_hi)
            lo, hi = w_lo, w_hi
            for i in range(EQUILIBRIUM_ITERATIONS + 1):   # the last pass evaluates only
                g, dg, fl, fpe, fv, ft = _balance(w, ae, le, ve, vf, fixed, l0[k], lts[k],
                                                  h[k], vmax[k], beta[k], r, values,
                                                  slopes, domain, nodes)
                if (abs(g) <= EQUILIBRIUM_TOL or hi - lo <= ROOT_WIDTH
                        or i == EQUILIBRIUM_ITERATIONS):
                    break
                if g < 0.0:
                    lo = w
                elif g > 0.0:
                    hi = w
                newton = w - g / dg if dg != 0.0 else np.nan
                w = newton if lo < newton < hi else 0.5 * (lo + hi)
        lm = np.sqrt(w * w + h[k] ** 2)
        cos_a = w / lm
        velocity = vf if fixed else ve * cos_a
        v = velocity / (l0[k] * vmax[k])
        capacity = f0[k] * fl * fv * cos_a
        passive = f0[k] * (fpe + beta[k] * v) * cos_a
        out[0, e], out[1, e], out[3, e] = lm, velocity, cos_a
        out[2, e] = np.arccos(min(max(cos_a, -1.0), 1.0))
        out[4, e], out[5, e], out[6, e] = fl, fv, fpe
        out[7, e], out[8, e], out[9, e] = capacity, passive, f0[k] * ft
        out[10, e] = abs(ae * capacity + passive - f0[k] * ft) / f0[k]
    return out, clamped, slack


@njit(cache=True)
def _end_balances(l_mt, v_mt, col, l0, lts, h, vmax, beta, lmin, rows, values, slopes, domain,
                  nodes):
    """(4, E): the balance g of :func:`_balance` at w_min and at the slack-tendon end as
    a P + Q (at a fixed fibre length g is affine in a): P_min, Q_min, P_slack, Q_slack."""
    out = np.empty((4, len(l_mt)))
    for e in range(len(l_mt)):
        k = col[e]
        r = (rows[k, 0], rows[k, 1], rows[k, 2], rows[k, 3])
        for i, w in enumerate(_bracket(l_mt[e], lts[k], h[k], lmin[k])):
            g0, _, fl, _, fv, _ = _balance(w, 0.0, l_mt[e], v_mt[e], 0.0, False, l0[k], lts[k],
                                           h[k], vmax[k], beta[k], r, values, slopes, domain,
                                           nodes)
            out[2 * i, e] = fl * fv * w / np.sqrt(w * w + h[k] ** 2)    # f_L f_V cos(alpha)
            out[2 * i + 1, e] = g0
    return out


@dataclass
class FibreState:
    """The equilibrium of the compliant muscles at n frames (arrays n x c)."""

    fiber_length: np.ndarray
    fiber_velocity: np.ndarray     # m/s
    pennation: np.ndarray
    cos_alpha: np.ndarray
    fl_active: np.ndarray
    fv: np.ndarray
    fl_passive: np.ndarray
    force_capacity: np.ndarray     # F0 f_L f_V cos(alpha), N
    passive_force: np.ndarray      # F0 (f_PE + beta v~) cos(alpha), N
    tendon_force: np.ndarray       # F0 f_T(l~T), N
    residual: np.ndarray           # |fibre force along tendon - tendon force| / F0
    clamped: np.ndarray            # bool: fibre at its minimum length
    slack: np.ndarray              # bool: slack tendon, compressive fibre force


@dataclass
class TendonModel:
    """The compliant-tendon muscles of a trial and what their equilibrium needs."""

    compliant: np.ndarray          # (c,) muscle indices
    optimal_fiber_length: np.ndarray
    tendon_slack_length: np.ndarray
    width: np.ndarray              # h = l_opt sin(alpha_opt), m
    max_isometric_force: np.ndarray
    max_contraction_velocity: np.ndarray
    fiber_damping: np.ndarray
    minimum_fiber_length: np.ndarray
    rows: np.ndarray               # (c, 4) int, curve rows by CURVE_KINDS
    curves: CurveTable

    @classmethod
    def from_trial(cls, trial) -> "TendonModel":
        """The model's compliant tendons of ``trial``; InputError naming the bundle if it
        lacks the curve arrays (bundles prepared before they existed)."""
        missing = [k for k in TENDON_ARRAYS if getattr(trial, k, None) is None]
        if missing:
            raise InputError(trial.source, f"array '{missing[0]}'",
                             "missing: solver option tendon = \"model\" needs the model's "
                             "tendon flags and Millard2012 muscle curves in the bundle; "
                             "re-prepare it (paretoexo prepare; models of "
                             "Millard2012EquilibriumMuscle only) or use tendon = \"rigid\"")
        c = np.flatnonzero(np.asarray(trial.tendon_compliant) > 0.5)
        l0 = trial.optimal_fiber_length[c]
        return cls(compliant=c, optimal_fiber_length=l0,
                   tendon_slack_length=trial.tendon_slack_length[c],
                   width=l0 * np.sin(trial.pennation_at_optimal[c]),
                   max_isometric_force=trial.max_isometric_force[c],
                   max_contraction_velocity=trial.max_contraction_velocity[c],
                   fiber_damping=np.asarray(trial.fiber_damping)[c],
                   minimum_fiber_length=np.asarray(trial.minimum_fiber_length)[c],
                   rows=np.asarray(trial.curve_rows)[c].astype(int),
                   curves=CurveTable(np.asarray(trial.curve_domain),
                                     np.asarray(trial.curve_values),
                                     np.asarray(trial.curve_slopes)))

    def _kernel_arguments(self):
        """The muscle parameters and curves as :func:`_equilibrium` takes them."""
        params = tuple(np.array(x, dtype=float) for x in (
            self.optimal_fiber_length, self.tendon_slack_length, self.width,
            self.max_isometric_force, self.max_contraction_velocity, self.fiber_damping,
            self.minimum_fiber_length))
        rows = np.ascontiguousarray(
            self.rows[:, [CURVE_KINDS.index(k) for k in _BALANCE_CURVES]], dtype=np.int64)
        return params, rows

    def end_balances(self, l_mt, v_mt) -> np.ndarray:
        """(4, n, c) the force balance at both ends of the bracket as a P + Q
        (:func:`_end_balances`), at musculotendon lengths and velocities ``l_mt``, ``v_mt``
        (n x c): what :meth:`solve_equilibrium` takes as ``ends`` at these frames, so that
        repeated solves at the same frames skip those evaluations."""
        shape = np.broadcast_shapes(np.shape(l_mt), np.shape(v_mt))
        (l0, lts, h, _, vmax, beta, lmin), rows = self._kernel_arguments()
        out = _end_balances(_flat(l_mt, shape), _flat(v_mt, shape), _columns(shape),
                            l0, lts, h, vmax, beta, lmin, rows, *self.curves.flat)
        return out.reshape((4, *shape))

    def solve_equilibrium(self, a, l_mt, v_mt, start=None, fiber_velocity=None,
                          ends=None) -> FibreState:
        """The fibre state at activations ``a``, musculotendon lengths ``l_mt`` and
        lengthening velocities ``v_mt`` (n x c each, columns the compliant muscles): the
        root of the force balance on the bracket of the module docstring
        (:func:`_equilibrium`), from ``start`` (fibre lengths along the tendon, e.g. the
        last solution) or the middle of the bracket; with ``fiber_velocity`` (m/s) at that
        fibre velocity instead of v_MT cos(alpha); ``ends``: :meth:`end_balances` at these
        l_MT, v_MT (with the default fibre velocity only)."""
        if ends is not None and fiber_velocity is not None:
            raise ValueError("ends are the balance at v_M = v_MT cos(alpha); not with a "
                             "given fiber_velocity")
        shape = np.broadcast_shapes(np.shape(a), np.shape(l_mt), np.shape(v_mt))
        params, rows = self._kernel_arguments()
        flat_ends = (np.zeros((4, 1)) if ends is None else
                     np.array(np.broadcast_to(ends, (4, *shape)), dtype=float).reshape(4, -1))
        out, clamped, slack = _equilibrium(
            _flat(a, shape), _flat(l_mt, shape), _flat(v_mt, shape),
            _flat(start, shape, np.nan), _flat(fiber_velocity, shape),
            fiber_velocity is not None, flat_ends, ends is not None, _columns(shape),
            *params, rows, *self.curves.flat)
        arrays = {name: out[i].reshape(shape) for i, name in enumerate(_STATE_ARRAYS)}
        return FibreState(**arrays, clamped=clamped.reshape(shape), slack=slack.reshape(shape))


def _flat(x, shape, fill=0.0) -> np.ndarray:
    """``x`` (or ``fill`` where None) broadcast to ``shape``, as a flat writable float copy
    (numba then compiles one signature)."""
    x = np.full(shape, fill) if x is None else np.broadcast_to(np.asarray(x, float), shape)
    return np.array(x, dtype=float, order="C").ravel()


def _columns(shape) -> np.ndarray:
    """The muscle column of every element of an (n, c) array, flat."""
    return np.array(np.broadcast_to(np.arange(shape[-1]), shape)).ravel()
