"""The vectorised path: semismooth Newton on the per-frame dual, all frames (and all cap
vectors of a batch) at once.

With a reserve on every coupled coordinate the per-frame QP (Eq. 4) has the multipliers
lambda = r / w_r^2 and the primal values are projections of them (the optimality
certificate, :mod:`paretoexo.core.solve.kkt`). Equilibrium then becomes one equation in
lambda per frame,

    G(lambda) = A a*(lambda) + M u*(lambda) + r*(lambda) - b = 0,

solved by semismooth Newton on every frame at once (:func:`dual_newton`), each step an
ascent direction of the concave dual with Armijo backtracking, started from the unbounded
solution. It applies with reserves, without activation dynamics, and with a diagonal device
metric or no caps (:func:`polishable`); the same iteration polishes the stacked Clarabel
result (:func:`polish`).

Batches. The per-frame problems of one trial and device configuration differ between cap
vectors only in the bounds of u: A, M, b, w_r and the Hessian are shared. :class:`Dual`
therefore holds P cap vectors at once, lambda as an (n, P, k) array (frame-major, so that
every product with A_t is one matrix product per frame over all P), and the Newton
iteration runs on all n P frame problems together; each frame problem is independent, so
the result of a frame does not depend on what else is in the batch.
"""
from __future__ import annotations

import time as _time

import numpy as np

from paretoexo.core.solve.problem import Problem


def polishable(prob: Problem, opts) -> bool:
    """Whether the dual Newton iteration applies: reserves on, no activation dynamics
    (frames independent), and a diagonal device metric H or no capped actuator (else the
    projection of u is not a clip)."""
    diagonal = np.allclose(prob.H, np.diag(np.diag(prob.H)))
    return (prob.reserves and not opts["activation_dynamics"]
            and (diagonal or not np.isfinite(prob.caps).any()))


class Dual:
    """The per-frame dual of Eq. 4 with reserves (module docstring) for P cap vectors
    ``caps`` (P x d; default the problem's own, P = 1): for multipliers lambda (n x P x k)
    the minimisers a* = clip(A' lambda, 0, 1), u* = clip(w_exo^2 H^-1 M' lambda, -cap, cap),
    r* = w_r^2 lambda, the concave dual value

        g(lambda) = 2 lambda.b - sum w_r^2 lambda^2 + sum(a*^2 - 2 a* z) + u*'H u*/w_exo^2 - 2 u*.y

    (z = A' lambda, y = M' lambda) and its gradient -2 G(lambda), with the equilibrium
    residual G(lambda) = A a* + M u* + r* - b. Valid for a diagonal H, or any H when no
    actuator is capped."""

    def __init__(self, prob: Problem, caps=None, frame_caps=None):
        self.A, self.M = prob.A, prob.M
        self.AT = np.ascontiguousarray(prob.A.transpose(0, 2, 1))     # (n, m, k)
        self.b = prob.b[:, None, :]                                     # (n, 1, k)
        self.w2, self.we2, self.H = prob.w_r ** 2, prob.w_exo ** 2, prob.H
        caps = prob.caps[None, :] if caps is None else np.asarray(caps, float)
        self.caps = caps[None, :, :]                                    # (1, P, d)
        #: one cap vector per frame problem (P = 1): no products shared between cap vectors
        self._per_frame = frame_caps is not None
        if self._per_frame:
            self.caps = np.asarray(frame_caps, float)[:, None, :]      # (n, 1, d)
        self.MH = prob.M @ np.linalg.inv(prob.H) if len(prob.H) else prob.M
        k = prob.M.shape[0]
        #: Qd[e, (k, j)] = M_ke (H^-1 M')_ej: the device part of the Jacobian is Du Qd
        self.Qd = np.einsum("ke,je->ekj", self.M, self.MH).reshape(-1, k * k)
        self._Q = None
        self._frames = None              # the frames of Q this dual covers (None: all)

    def restrict(self, frames, pairs) -> "Dual":
        """The same dual on a sub-rectangle of the frame problems: frame indices ``frames``
        and cap-vector indices ``pairs``."""
        sub = object.__new__(Dual)
        sub.__dict__.update(self.__dict__)
        sub.A, sub.AT, sub.b = self.A[frames], self.AT[frames], self.b[frames]
        sub.caps = (self.caps[frames] if len(self.caps) > 1 else self.caps)[:, pairs]
        if not self._per_frame:
            sub._Q = self.outer_products()
            sub._frames = frames
        return sub

    @property
    def pairs(self) -> int:
        return self.caps.shape[1]

    def primal(self, lam):
        z = np.matmul(lam, self.A)                                      # (n, P, m)
        v = self.we2 * lam @ self.MH                                    # (n, P, d)
        a = np.minimum(np.maximum(z, 0.0), 1.0)        # clip(z, 0, 1), faster than np.clip
        return z, v, a, np.minimum(np.maximum(v, -self.caps), self.caps)

    def value_and_residual(self, lam):
        """g(lambda) and G(lambda) (class docstring), from one evaluation of the minimisers."""
        z, _, a, u = self.primal(lam)
        y = lam @ self.M
        value = (2 * np.sum(lam * self.b, -1) - np.sum(self.w2 * lam ** 2, -1)
                 + np.sum(a * a - 2 * a * z, -1)
                 + np.sum((u @ self.H) * u, -1) / self.we2 - 2 * np.sum(u * y, -1))
        return value, np.matmul(a, self.AT) + u @ self.M.T + self.w2 * lam - self.b

    def outer_products(self):
        """Q_t[i, (k, j)] = A_tki A_tji (n x m x k^2): then A_t D A_t' = D Q_t is one matrix
        product per frame over every frame problem of the batch."""
        if self._Q is None:
            n, k, m = self.A.shape
            self._Q = np.einsum("nkm,njm->nmkj", self.A, self.A).reshape(n, m, k * k)
        return self._Q

    def jacobian(self, lam):
        """dG/dlambda (n x P x k x k): A D_a A' + w_exo^2 M D_u H^-1 M' + diag(w_r^2), with
        D the free (unclipped) variables."""
        z, v, _, _ = self.primal(lam)
        n, P, k = lam.shape
        Da = ((z > 0.0) & (z < 1.0)).astype(float)
        Du = (np.abs(v) < self.caps).astype(float)
        if self._per_frame:              # one problem per frame: A_t D A_t' directly
            J = np.matmul(self.A * Da, self.AT).reshape(n, 1, k * k)
            J += self.we2 * (Du @ self.Qd)
            J = J.reshape(n, P, k, k)
            J[..., np.arange(k), np.arange(k)] += self.w2
            return J
        Q = self.outer_products()
        if self._frames is None:
            J = np.matmul(Da, Q)
        else:                            # one product per frame, Q not copied
            J = np.empty((n, P, k * k))
            for i, t in enumerate(self._frames):
                np.matmul(Da[i], Q[t], out=J[i])
        J += self.we2 * (Du @ self.Qd)
        J = J.reshape(n, P, k, k)
        J[..., np.arange(k), np.arange(k)] += self.w2
        return J

    def unconstrained_start(self):
        """Multipliers of the problem without bounds, (n x P x k): (A A' + w_exo^2 M H^-1 M'
        + diag(w_r^2)) lambda = b, the same for every cap vector."""
        J = np.matmul(self.A, self.AT) + self.we2 * (self.M @ self.MH.T)[None]
        k = J.shape[-1]
        J[:, np.arange(k), np.arange(k)] += self.w2
        lam = np.linalg.solve(J, self.b[:, 0, :, None])[..., 0]
        return np.repeat(lam[:, None, :], self.pairs, axis=1)


def dual_newton(prob: Problem, lam, iterations: int = 200, tol: float = 1e-10, caps=None,
                frame_caps=None):
    """Semismooth Newton on G(lambda) = 0, batched over frames (and the cap vectors
    ``caps``, P x d, with lambda n x P x k; without ``caps`` lambda is n x k; or one cap
    vector per frame, ``frame_caps`` n x d, with lambda n x k), each step
    J^-1 G an ascent direction of the concave dual g (J is positive definite), with Armijo
    backtracking on g per frame problem. A frame problem whose line search finds no ascent
    stops there. Returns lambda, the converged flags (max |G| <= tol * max(1, max |b|)) per
    frame problem and the number of iterations."""
    single = caps is None
    dual = Dual(prob, caps, frame_caps)
    lam = lam[:, None, :] if single else lam
    scale = tol * max(1.0, float(np.max(np.abs(prob.b), initial=0.0)))
    g, G = dual.value_and_residual(lam)
    stalled = np.zeros(G.shape[:2], bool)
    done = 0
    for done in range(1, iterations + 1):
        todo = (np.max(np.abs(G), axis=-1) > scale * 1e-2) & ~stalled
        if not todo.any():
            break
        # the rectangle of frames and cap vectors that still iterate; the rest stay as they are
        frames, pairs = np.flatnonzero(todo.any(axis=1)), np.flatnonzero(todo.any(axis=0))
        box = np.ix_(frames, pairs)
        whole = len(frames) == todo.shape[0] and len(pairs) == todo.shape[1]
        sub = dual if whole else dual.restrict(frames, pairs)
        lam_box, G_box, g_box, todo_box = lam[box], G[box], g[box], todo[box]
        lam_box, g_box, G_box, accepted = newton_step(sub, lam_box, G_box, g_box, todo_box)
        lam[box], g[box], G[box] = lam_box, g_box, G_box
        stalled[box] |= ~accepted
    converged = np.max(np.abs(G), axis=-1) <= scale
    if single:
        return lam[:, 0, :], converged[:, 0], done
    return lam, converged, done


def newton_step(dual: Dual, lam, G, g, todo):
    """One semismooth Newton step on the frame problems ``todo``: the direction -J^-1 G,
    then Armijo backtracking (at most 30 halvings) on the dual value g per frame problem.
    Returns the new lambda, g, G and the flags of the frame problems that took a step (or
    had none to take)."""
    step = np.zeros_like(lam)
    step[todo] = -np.linalg.solve(dual.jacobian(lam)[todo], G[todo][..., None])[..., 0]
    slope = -2.0 * np.sum(G * step, axis=-1)            # grad g . step > 0
    t = np.where(todo, 1.0, 0.0)
    accepted = ~todo
    for _ in range(30):
        cand = lam + t[..., None] * step
        g_cand, G_cand = dual.value_and_residual(cand)
        ok = ~accepted & (g_cand >= g + 1e-4 * t * slope - 1e-13 * np.abs(g))
        lam = np.where(ok[..., None], cand, lam)
        g = np.where(ok, g_cand, g)
        G = np.where(ok[..., None], G_cand, G)
        accepted |= ok
        if accepted.all():
            break
        t = np.where(accepted, t, 0.5 * t)
    return lam, g, G, accepted


def primal_from_dual(prob: Problem, lam, caps=None):
    """(a, u, r) of multipliers lambda (n x k, or n x P x k with ``caps``)."""
    if caps is None:
        _, _, a, u = Dual(prob).primal(lam[:, None, :])
        return a[:, 0], u[:, 0], prob.w_r ** 2 * lam
    _, _, a, u = Dual(prob, caps).primal(lam)
    return a, u, prob.w_r ** 2 * lam


def polish(prob: Problem, lam, a0, u0, r0):
    """Refine an interior-point solution to the exact optimum by :func:`dual_newton`
    from the Clarabel multipliers; a frame Newton does not bring to convergence keeps the
    Clarabel values. Returns a, u, r, lambda and the number of Newton iterations."""
    lam, converged, done = dual_newton(prob, lam)
    a, u, r = primal_from_dual(prob, lam)
    keep = ~converged[:, None]
    a, u, r = (np.where(keep, x0, x) for x, x0 in ((a, a0), (u, u0), (r, r0)))
    return a, u, r, r / prob.w_r ** 2, done


def newton_info(prob: Problem, iterations: int, seconds: float, lam, pairs: int = 1) -> dict:
    """The solver record of a Newton solve (``pairs`` frame problems per frame solved
    together)."""
    n, k, m = prob.A.shape
    return {"path": "newton", "status": "Solved", "iterations": iterations,
            "solve_time": seconds, "setup_time": 0.0,
            "variables": int(n * (m + prob.M.shape[1] + k)), "constraints": int(n * k),
            "batch": pairs, "lambda": lam}


def solve_newton(prob: Problem):
    """The vectorised path: :func:`dual_newton` from the unbounded solution on every
    frame at once. Returns ((a, u, r, info), 0), or (None, number of frames) if some frames
    do not converge (the caller then solves the stacked Clarabel QP)."""
    start = _time.perf_counter()
    lam, converged, done = dual_newton(prob, Dual(prob).unconstrained_start()[:, 0, :])
    if not converged.all():
        return None, int(np.sum(~converged))
    a, u, r = primal_from_dual(prob, lam)
    return (a, u, r, newton_info(prob, done, _time.perf_counter() - start, lam)), 0
