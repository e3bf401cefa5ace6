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
by bisection (:func:`solve_equilibrium`) to ``EQUILIBRIUM_TOL`` F0. Two states have no root
in the bracket and are reported, not hidden: a fibre at its minimum length that pulls harder
than the tendon (``clamped``, OpenSim clamps the fibre there too), and a slack tendon with a
compressive fibre force (a shortening, inactive fibre whose damping force is negative;
``slack``), where the fibre is taken at the slack-tendon length, i.e. the rigid-tendon state,
and its fibre force is carried as in the rigid-tendon model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paretoexo.errors import InputError
from paretoexo.opensim.muscles import CURVE_KINDS

#: Equilibrium residual (fraction of F0) at which the Newton iteration stops: far below
#: OpenSim's own tolerance in ``computeInitialFiberEquilibrium`` (1e-8 F0).
EQUILIBRIUM_TOL = 1e-11
#: Newton / bisection iterations per equilibrium solve, and velocity passes.
EQUILIBRIUM_ITERATIONS = 80
#: Bracket width (m) at which the root is located to round-off.
ROOT_WIDTH = 1e-15

#: The bundle arrays the equilibrium needs (:class:`paretoexo.io.trial.Trial`).
TENDON_ARRAYS = ("tendon_compliant", "fiber_damping", "minimum_fiber_length", "curve_rows",
                 "curve_domain", "curve_values", "curve_slopes")


#: The curves of the force balance, in the order :meth:`TendonModel.four_curves` returns.
_BALANCE_CURVES = ("fl_active", "fl_passive", "fv", "tendon")


@dataclass
class CurveTable:
    """Tabulated curves: row k has ``values`` and ``slopes`` at N equally spaced nodes over
    ``domain[k]``. :meth:`evaluate` interpolates by cubic Hermite (error h^4 max|f''''|/384
    where the curve is smooth between nodes, h^3 times the jump of f''' across a Bezier
    segment joint; OpenSim's quintic Bezier segments are C2) and extrapolates linearly with
    the end slope beyond the domain."""

    domain: np.ndarray      # (K, 2)
    values: np.ndarray      # (K, N)
    slopes: np.ndarray      # (K, N)

    def __post_init__(self):
        self._values = np.ascontiguousarray(self.values).ravel()
        self._slopes = np.ascontiguousarray(self.slopes).ravel()
        self._nodes = self.values.shape[1]

    def evaluate(self, row, x):
        """(value, slope) of curve ``row`` (int array broadcasting with ``x``) at ``x``.
        Beyond the domain the Hermite polynomial of the end interval is evaluated at the
        end point and continued with its slope there (the end node's slope)."""
        x = np.asarray(x, float)
        row = np.broadcast_to(row, x.shape)
        lo, hi = self.domain[row, 0], self.domain[row, 1]
        n = self._nodes
        step = (hi - lo) / (n - 1)
        xc = np.minimum(np.maximum(x, lo), hi)
        u = (xc - lo) / step
        j = np.minimum(u.astype(np.intp), n - 2)
        t = u - j
        i = row * n + j
        y0, y1 = self._values.take(i), self._values.take(i + 1)
        s0, s1 = self._slopes.take(i) * step, self._slopes.take(i + 1) * step
        t2 = t * t
        dy = y1 - y0
        value = y0 + t * s0 + t2 * (3 * dy - 2 * s0 - s1) + t2 * t * (s0 + s1 - 2 * dy)
        slope = (s0 + 2 * t * (3 * dy - 2 * s0 - s1) + 3 * t2 * (s0 + s1 - 2 * dy)) / step
        return value + slope * (x - xc), slope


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

    def curve(self, kind: str, x):
        return self.curves.evaluate(self.rows[:, CURVE_KINDS.index(kind)], x)

    def four_curves(self, fibre_length, velocity, tendon_length):
        """(value, slope) of f_L, f_PE (at the normalised fibre length), f_V (at the
        normalised velocity) and f_T (at the normalised tendon length), in one table
        lookup (:meth:`CurveTable.evaluate` on the four stacked)."""
        x = (fibre_length, fibre_length, velocity, tendon_length)
        shape = np.broadcast_shapes(*(np.shape(v) for v in x), self.rows.shape[:1])
        stacked = np.stack([np.broadcast_to(v, shape) for v in x])
        rows = np.stack([np.broadcast_to(self.rows[:, CURVE_KINDS.index(k)], shape)
                         for k in _BALANCE_CURVES])
        value, slope = self.curves.evaluate(rows, stacked)
        return [(value[i], slope[i]) for i in range(4)]

    def normalised_velocity(self, fiber_velocity):
        """v~ = v_M / (l_opt v_max)."""
        return fiber_velocity / (self.optimal_fiber_length * self.max_contraction_velocity)

    def balance(self, w, a, l_mt, v_mt, fiber_velocity=None):
        """g(w) = (fibre force along the tendon - tendon force) / F0 at fibre lengths along
        the tendon ``w``, with the fibre velocity of :meth:`fibre_velocity` (or the given
        ``fiber_velocity``, m/s), and dg/dw (the fibre's stiffness along the tendon plus the
        tendon's, the velocity's dependence on w through cos(alpha) included)."""
        l0, h = self.optimal_fiber_length, self.width
        lm = np.sqrt(w * w + h * h)
        cos_a = w / lm
        if fiber_velocity is None:
            v_norm = self.normalised_velocity(v_mt * cos_a)
            dv_dw = v_norm / cos_a * h * h / lm ** 3
        else:
            v_norm, dv_dw = self.normalised_velocity(fiber_velocity), 0.0
        (fl, dfl), (fpe, dfpe), (fv, dfv), (ft, dft) = self.four_curves(
            lm / l0, v_norm, (l_mt - w) / self.tendon_slack_length)
        fibre = a * fl * fv + fpe + self.fiber_damping * v_norm
        dfibre_dw = (a * dfl * fv + dfpe) / l0 * cos_a + (a * fl * dfv + self.fiber_damping) * dv_dw
        dg = dfibre_dw * cos_a + fibre * h * h / lm ** 3 + dft / self.tendon_slack_length
        return fibre * cos_a - ft, dg

    def fibre_velocity(self, w, v_mt):
        """Fibre velocity (m/s) of the musculotendon velocity taken up by the fibre at its
        equilibrium pennation, v_M = v_MT cos(alpha) (the tendon's own rate of stretch
        neglected in the velocity only; module docstring)."""
        return v_mt * w / np.sqrt(w * w + self.width ** 2)

    def root(self, w, a, l_mt, v_mt, w_lo, w_hi, open_, fiber_velocity=None):
        """The root of :meth:`balance` in w on the elements ``open_`` (the others keep
        ``w``): Newton's method safeguarded by bisection on [w_lo, w_hi], to
        ``EQUILIBRIUM_TOL`` or a bracket of ``ROOT_WIDTH``."""
        shape = open_.shape
        todo = np.flatnonzero(open_.ravel())
        w = np.array(w, float).ravel()
        fixed = fiber_velocity is not None
        a, l_mt, v_mt, lo, hi, vf = (np.broadcast_to(x, shape).ravel().copy()
                                     for x in (a, l_mt, v_mt, w_lo, w_hi,
                                               fiber_velocity if fixed else 0.0))
        cols = np.broadcast_to(np.arange(shape[-1]), shape).ravel()
        for _ in range(EQUILIBRIUM_ITERATIONS):
            if not len(todo):
                break
            g, dg = self.subset(cols[todo]).balance(w[todo], a[todo], l_mt[todo], v_mt[todo],
                                                    vf[todo] if fixed else None)
            busy = (np.abs(g) > EQUILIBRIUM_TOL) & (hi[todo] - lo[todo] > ROOT_WIDTH)
            todo, g, dg = todo[busy], g[busy], dg[busy]
            wt = w[todo]
            lo[todo] = np.where(g < 0.0, wt, lo[todo])
            hi[todo] = np.where(g > 0.0, wt, hi[todo])
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = wt - g / dg
            inside = (newton > lo[todo]) & (newton < hi[todo]) & np.isfinite(newton)
            w[todo] = np.where(inside, newton, 0.5 * (lo[todo] + hi[todo]))
        return w.reshape(shape)

    def subset(self, cols) -> "TendonModel":
        """The same model for the muscle columns ``cols`` (one entry per element)."""
        out = object.__new__(TendonModel)
        for name, value in self.__dict__.items():
            out.__dict__[name] = value if name == "curves" else value[cols]
        return out

    def solve_equilibrium(self, a, l_mt, v_mt, start=None, fiber_velocity=None) -> FibreState:
        """The fibre state at activations ``a``, musculotendon lengths ``l_mt`` and
        lengthening velocities ``v_mt`` (n x c each): the root of :meth:`balance` on the
        bracket of the module docstring, from ``start`` (fibre lengths along the tendon,
        e.g. the last solution) or the middle of the bracket; with ``fiber_velocity``
        (m/s) at that fibre velocity instead of :meth:`fibre_velocity`'s."""
        fv = fiber_velocity
        h = self.width
        w_lo = np.broadcast_to(np.sqrt(np.maximum(self.minimum_fiber_length ** 2 - h * h, 0.0)),
                               l_mt.shape).copy()
        w_hi = np.maximum(l_mt - self.tendon_slack_length, w_lo)
        clamped = self.balance(w_lo, a, l_mt, v_mt, fv)[0] >= 0.0
        slack = (self.balance(w_hi, a, l_mt, v_mt, fv)[0] <= 0.0) & ~clamped
        w = 0.5 * (w_lo + w_hi) if start is None else np.clip(start, w_lo, w_hi)
        w = self.root(w, a, l_mt, v_mt, w_lo, w_hi, ~(clamped | slack), fv)
        w = np.where(clamped, w_lo, np.where(slack, w_hi, w))
        return self.state(w, a, l_mt, v_mt, clamped, slack, fv)

    def state(self, w, a, l_mt, v_mt, clamped, slack, fiber_velocity=None) -> FibreState:
        """Every fibre quantity at fibre lengths along the tendon ``w``."""
        l0, h, f0 = self.optimal_fiber_length, self.width, self.max_isometric_force
        lm = np.sqrt(w * w + h * h)
        cos_a = w / lm
        velocity = (self.fibre_velocity(w, v_mt) if fiber_velocity is None
                    else np.broadcast_to(fiber_velocity, w.shape).astype(float))
        v_norm = self.normalised_velocity(velocity)
        (fl, _), (fpe, _), (fv, _), (ft, _) = self.four_curves(
            lm / l0, v_norm, (l_mt - w) / self.tendon_slack_length)
        capacity = f0 * fl * fv * cos_a
        passive = f0 * (fpe + self.fiber_damping * v_norm) * cos_a
        residual = np.abs(a * capacity + passive - f0 * ft) / f0
        return FibreState(fiber_length=lm, fiber_velocity=velocity, pennation=np.arccos(np.clip(cos_a, -1.0, 1.0)),
                          cos_alpha=cos_a, fl_active=fl, fv=fv, fl_passive=fpe,
                          force_capacity=capacity, passive_force=passive,
                          tendon_force=f0 * ft, residual=residual, clamped=clamped,
                          slack=slack)
