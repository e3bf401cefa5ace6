"""Every cap vector of one trial with compliant tendons in one vectorised fixed point.

The sequential scheme of :mod:`paretoexo.core.solve.compliant` couples no frames (the fibre
velocity is v_MT cos(alpha), the equilibrium is per frame), so its fixed point is a set of
independent frame problems, and two facts make a sweep cheap:

1. A frame at which the ideal device's torques lie within a cap vector's caps has the ideal's
   solution there: its fibre state and activations are a fixed point of the capped frame
   problem too (the ideal QP's optimum at that fibre state lies inside the smaller feasible
   set, so it is that set's optimum). Those frames are copied, not solved.
2. The other (frame, cap vector) rows are iterated together: one tendon equilibrium over all
   rows (:meth:`paretoexo.core.tendon.TendonModel.solve_equilibrium`), one dual Newton solve
   over all rows with each row's own caps (:func:`~paretoexo.core.solve.newton.dual_newton`,
   ``frame_caps``). The cap vectors go in waves from the loosest to the tightest
   (:func:`paretoexo.core.solve.batch.looseness_levels`); a row starts from the nearest
   solved cap vector's row at the same frame (or the ideal's state there), and a row whose
   frame a looser solved cap vector already solves within these caps takes that solution
   (fact 1 again, with the looser vector in the ideal's place). Each row keeps its own
   relaxation (halved, down to 1/8, when its change grows), is accelerated by Anderson's
   method of depth one while its change falls (:func:`anderson_step`), and leaves the
   iteration when its activation change is at most ``tendon_tol``.

One cap vector alone (:func:`solve_frames`) is the same iteration over every frame, started
from the passive equilibrium. Cost on subject 11 (80 muscles, 46 compliant; 26 cap vectors
a configuration): about 2.4-3.4 times the rigid-tendon batch, one capped solve about 3 times
the rigid one (``benchmarks/solve.py``), against about 35 times for the sequential scheme
per cap vector.

Every cap vector then gets the QP at its final fibre state with the same optimality check
(:mod:`.kkt`) and the same equilibrium check as one compliant solve; a cap vector with a row
that does not converge, or with a cap at zero (another set of unknowns), is solved on its own
(:func:`solve_frames`, and where that does not converge the sequential scheme of
:func:`paretoexo.core.solve.compliant.solve_compliant`, which names the frame if it fails), and
so is every cap vector where the dual Newton iteration does not apply (no reserves, a
non-diagonal device metric with caps: :func:`~paretoexo.core.solve.newton.polishable`).
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace

import numpy as np

from paretoexo.core.device import build_device
from paretoexo.core.solve.compliant import FIBRE_ARRAYS, MIN_RELAXATION, solve_compliant
from paretoexo.core.solve.kkt import check_optimality_batch, raise_if_not_optimal
from paretoexo.core.solve.newton import Dual, dual_newton, polishable, primal_from_dual
from paretoexo.core.solve.problem import build_problem, prescribed_torques
from paretoexo.core.solve.solution import assemble_batch
from paretoexo.core.tendon import TendonModel
from paretoexo.errors import SolverError


@dataclass
class Rows:
    """The (frame, cap vector) rows that a cap binds on, and their iterates."""

    frame: np.ndarray        # (R,) frame index
    pair: np.ndarray         # (R,) index into the batch's cap vectors
    caps: np.ndarray         # (R, d) the row's caps on the free actuators
    a: np.ndarray            # (R, c) compliant muscles' activations, the iterate
    w: np.ndarray            # (R, c) fibre length along the tendon, m
    lam: np.ndarray          # (R, k) multipliers
    a_qp: np.ndarray         # (R, m) the QP's activations at the row's last fibre state
    fibres: dict             # FIBRE_ARRAYS name -> (R, m) the row's last fibre state
    relax: np.ndarray        # (R,)
    previous: np.ndarray     # (R,) last activation change
    change: np.ndarray       # (R,) activation change at the last iteration
    open: np.ndarray         # (R,) bool: still iterating
    failed: np.ndarray       # (R,) bool: its dual Newton solve did not converge
    residual: np.ndarray     # (R,) equilibrium residual at a_qp (F0), after the iteration
    source: np.ndarray       # (R,) the row whose converged state this one took, or -1
    iterations: np.ndarray   # (R,) fixed-point iterations the row took (its source's, if any)

    @classmethod
    def start(cls, frame, pair, caps, activations, fibres, lam, c) -> "Rows":
        """Open rows at ``frame`` / ``pair`` started from the activations (R x m), fibre
        states (FIBRE_ARRAYS name -> R x m) and multipliers (R x k) of a known solution;
        ``c`` the compliant muscles (the iterate's columns); ``caps`` R x d."""
        n = len(frame)
        fibres = {k: np.array(fibres[k], float) for k in FIBRE_ARRAYS}
        return cls(frame=frame, pair=pair, caps=np.asarray(caps, float),
                   a=activations[:, c].copy(),
                   w=(fibres["fiber_length"] * np.cos(fibres["pennation"]))[:, c],
                   lam=np.array(lam, float), a_qp=np.array(activations, float),
                   fibres=fibres, relax=np.ones(n), previous=np.full(n, np.inf),
                   change=np.full(n, np.inf), open=np.ones(n, bool),
                   failed=np.zeros(n, bool), residual=np.full(n, np.inf),
                   source=np.full(n, -1), iterations=np.zeros(n, int))


@dataclass
class FrameData:
    """What a row reads of its frame, gathered once per trial and configuration."""

    model: TendonModel
    l_mt: np.ndarray         # (n, c) the compliant muscles' musculotendon lengths, m
    v_mt: np.ndarray         # (n, c) their lengthening velocities, m/s
    ends: np.ndarray         # (4, n, c) the force balance at the bracket's ends
    arms: np.ndarray         # (n, k, m) moment arms on the problem's coupled coordinates, m
    moments: np.ndarray      # (n, k) ID moments there, N m

    @classmethod
    def of(cls, trial, model: TendonModel, prob, device=None) -> "FrameData":
        """``device``: the device whose prescribed torque (``prob.prescribed``) the moments
        carry, tau_ID - M u_given as :func:`~paretoexo.core.solve.problem.build_problem`
        forms them."""
        c = model.compliant
        l_mt, v_mt = trial.mt_length[:, c], trial.mt_velocity[:, c]
        moments = trial.moments[:, prob.coupled]
        if prob.prescribed is not None:
            moments = moments - device.joint_torques(prob.prescribed)[:, prob.coupled]
        return cls(model=model, l_mt=l_mt, v_mt=v_mt, ends=model.end_balances(l_mt, v_mt),
                   arms=np.ascontiguousarray(trial.moment_arms[:, prob.coupled, :]),
                   moments=np.ascontiguousarray(moments))

    @property
    def n_frames(self) -> int:
        return len(self.l_mt)


def solve_compliant_batch(trial, config, caps_list, opts, rigid_solve) -> list:
    """Solutions (or SolverErrors) of ``trial`` with compliant tendons for every caps of
    ``caps_list`` (module docstring); ``opts`` the full solver options (Newton path, no
    activation dynamics), ``rigid_solve`` :func:`paretoexo.core.solve.solve`."""
    start = _time.perf_counter()
    devices = [build_device(trial, config, caps) for caps in caps_list]
    out: list = [None] * len(devices)
    model = TendonModel.from_trial(trial)
    c = model.compliant
    if not all_polishable(trial, devices, opts):
        return [_alone(trial, config, caps, opts, rigid_solve) for caps in caps_list]
    # The rows form their own A and b (row_problem): the problem's are never read.
    prob = build_problem(trial, build_device(trial, config, None), opts)
    data = FrameData.of(trial, model, prob)
    try:
        ideal = solve_frames(trial, config, None, opts, rigid_solve, model, data)
    except SolverError:                 # no reference: every cap vector on its own
        return [_alone(trial, config, caps, opts, rigid_solve) for caps in caps_list]
    lam0 = ideal.reserves[:, prob.coupled] / prob.w_r ** 2
    batched = []
    for i, device in enumerate(devices):
        if not np.isfinite(device.caps).any():
            out[i] = ideal
        elif np.all(device.caps > 0) and len(c):
            batched.append(i)
    if batched:
        rows = binding_rows(ideal, devices, batched, prob, lam0, c)
        iterate_in_waves(rows, data, prob, opts, devices, batched)
        share = (_time.perf_counter() - start) / max(len(batched), 1)
        for p in batched:
            if not (rows.open | rows.failed)[rows.pair == p].any():
                out[p] = _assemble(trial, data, prob, devices[p], rows, rows.pair == p, c,
                                   opts, share, ideal)
    return [_alone(trial, config, caps, opts, rigid_solve) if result is None else result
            for caps, result in zip(caps_list, out)]


def all_polishable(trial, devices, opts) -> bool:
    """Whether the dual Newton iteration applies to every device (:func:`polishable`),
    one problem built per pattern of free and capped actuators (what it depends on)."""
    seen = set()
    for device in devices:
        key = (tuple(device.caps > 0), tuple(np.isfinite(device.caps)))
        if key not in seen:
            seen.add(key)
            if not polishable(build_problem(trial, device, opts), opts):
                return False
    return True


def _alone(trial, config, caps, opts, rigid_solve):
    """One cap vector on its own (:func:`solve_frames`), its SolverError in its place."""
    try:
        return solve_frames(trial, config, caps, opts, rigid_solve)
    except SolverError as exc:
        return exc


def solve_frames(trial, config, caps, opts, rigid_solve, model: TendonModel | None = None,
                 data: FrameData | None = None, device_torque=None):
    """One cap vector with compliant tendons: every frame a row of :func:`iterate_rows`,
    started from the passive equilibrium (a = 0) and the multipliers of the problem without
    bounds (a rigid-tendon solve first would cost as much as the first iteration and start
    it no closer: its multipliers are those of another fibre state); where a frame does not
    converge, the sequential scheme of :mod:`.compliant` (which raises the SolverError that
    names it). ``data``: the trial's :class:`FrameData` for this configuration, where
    already gathered; ``device_torque``: a prescribed device torque
    (:func:`~paretoexo.core.solve.problem.prescribed_torques`)."""
    start = _time.perf_counter()
    model = TendonModel.from_trial(trial) if model is None else model
    device = build_device(trial, config, caps)
    given = (None if device_torque is None
             else prescribed_torques(trial, device, device_torque))
    prob = build_problem(trial, device, opts, prescribed=given)
    if not (len(model.compliant) and polishable(prob, opts)):
        return solve_compliant(trial, config, caps, opts, rigid_solve, device_torque)
    n, c = trial.n_frames, model.compliant
    base = {k: np.asarray(getattr(trial, k), float) for k in FIBRE_ARRAYS}
    rows = Rows.start(np.arange(n), np.zeros(n, int),
                      np.broadcast_to(device.caps[prob.free].astype(float), (n, len(prob.free))),
                      np.zeros((n, len(trial.muscles))), base,
                      Dual(prob).unconstrained_start()[:, 0, :], c)
    data = FrameData.of(trial, model, prob, device) if data is None else data
    iterate_rows(rows, data, prob, opts)
    rows.residual[:] = equilibrium_residual(rows, data)
    sol = None
    if not (rows.open | rows.failed).any():
        sol = _assemble(trial, data, prob, device, rows, np.ones(n, bool), c, opts,
                        _time.perf_counter() - start)
    if sol is None or isinstance(sol, SolverError):
        return solve_compliant(trial, config, caps, opts, rigid_solve, device_torque)
    return sol


def binding_rows(ideal, devices, batched, prob, lam0, c) -> Rows:
    """The rows of the cap vectors ``batched`` at the frames where the ideal device's torque
    exceeds one of their caps, started from the ideal's state at that frame."""
    u0 = np.abs(ideal.device_torques[:, prob.free])
    frames, pairs = [], []
    for p in batched:
        t = np.flatnonzero(np.any(u0 > devices[p].caps[prob.free][None], axis=1))
        frames.append(t)
        pairs.append(np.full(len(t), p))
    frame, pair = np.concatenate(frames), np.concatenate(pairs)
    caps = np.array([devices[p].caps[prob.free] for p in pair], float)
    fibres = {k: np.asarray(ideal.fibres[k])[frame] for k in FIBRE_ARRAYS}
    return Rows.start(frame, pair, caps.reshape(len(frame), len(prob.free)),
                      ideal.activations[frame], fibres, lam0[frame], c)


def iterate_in_waves(rows: Rows, data: FrameData, prob, opts, devices, batched) -> None:
    """:func:`iterate_rows` on the cap vectors ``batched`` in waves from the loosest caps to
    the tightest (:func:`paretoexo.core.solve.batch.looseness_levels`), each row started
    from the row of the nearest cap vector already solved at the same frame (where that
    one's caps do not bind there, its solution is the ideal's, the start every row has)."""
    from paretoexo.core.solve.batch import cap_distance, looseness_levels

    caps = np.array([devices[p].caps[prob.free] for p in batched], float)
    levels = looseness_levels(caps)
    MH = prob.M @ np.linalg.inv(prob.H) if len(prob.H) else prob.M   # u = w_exo^2 lam MH
    solved = np.zeros(len(batched), bool)
    pair_rows = {p: np.flatnonzero(rows.pair == p) for p in batched}
    for level in range(int(levels.max()) + 1):
        wave = np.flatnonzero(levels == level)
        done = np.flatnonzero(solved)
        if len(done):
            nearest = done[np.argmin(cap_distance(caps[wave], caps[done]), axis=1)]
            for j, q in zip(wave, nearest):
                _start_from(rows, pair_rows[batched[j]], pair_rows[batched[q]],
                            data.n_frames)
                for q_loose in done[np.all(caps[done] >= caps[j], axis=1)]:
                    _reuse_looser(rows, pair_rows[batched[j]], pair_rows[batched[q_loose]],
                                  data.n_frames, MH, prob, caps[j])
        subset = np.isin(rows.pair, [batched[j] for j in wave])
        iterate_rows(rows, data, prob, opts, subset)
        solved[wave] = True
    rows.residual[:] = equilibrium_residual(rows, data)


def _start_from(rows: Rows, mine, theirs, n_frames) -> None:
    """Rows ``mine`` start from the rows ``theirs`` at the same frames, where there are."""
    index = np.full(n_frames, -1)
    index[rows.frame[theirs]] = theirs
    source = index[rows.frame[mine]]
    have = source >= 0
    dst, src = mine[have], source[have]
    for name in ("a", "w", "lam", "a_qp"):
        getattr(rows, name)[dst] = getattr(rows, name)[src]
    for k in FIBRE_ARRAYS:
        rows.fibres[k][dst] = rows.fibres[k][src]


def _reuse_looser(rows: Rows, mine, theirs, n_frames, MH, prob, caps) -> None:
    """Close the rows ``mine`` whose frame has a converged row of ``theirs`` (a cap vector
    with every cap at least ``caps``) whose device torques lie within ``caps``: the fixed
    point of the looser frame problem is one of the tighter (the argument of fact 1 of the
    module docstring), so it is taken as it is."""
    if not rows.open[mine].any():
        return
    index = np.full(n_frames, -1)
    ok = theirs[~rows.open[theirs] & ~rows.failed[theirs]]
    index[rows.frame[ok]] = ok
    source = index[rows.frame[mine]]
    have = (source >= 0) & rows.open[mine]
    if not have.any():
        return
    src = source[have]
    v = prob.w_exo ** 2 * rows.lam[src] @ MH
    u = np.minimum(np.maximum(v, -rows.caps[src]), rows.caps[src])
    fits = np.all(np.abs(u) <= caps[None], axis=1)
    dst, src = mine[have][fits], src[fits]
    for name in ("a", "w", "lam", "a_qp", "change", "relax", "previous", "iterations"):
        getattr(rows, name)[dst] = getattr(rows, name)[src]
    for k in FIBRE_ARRAYS:
        rows.fibres[k][dst] = rows.fibres[k][src]
    rows.open[dst] = False
    rows.source[dst] = np.where(rows.source[src] >= 0, rows.source[src], src)   # the root


def row_problem(data: FrameData, prob, frames, capacity, passive, opts):
    """The QP of Eq. 4 at ``frames`` (one row each) with the rows' fibre states:
    A = R Fcap, b = tau_ID - R Fpass on the coupled coordinates (as
    :func:`~paretoexo.core.solve.problem.build_problem` forms them)."""
    R = data.arms[frames]
    b = data.moments[frames]
    if opts["passive"]:
        b = b - np.matmul(R, passive[:, :, None])[:, :, 0]
    return replace(prob, A=R * capacity[:, None, :], b=b, dt=np.zeros(0))


def iterate_rows(rows: Rows, data: FrameData, prob, opts, subset=None) -> None:
    """The damped fixed point of :mod:`.compliant` on every open row (of ``subset``, a
    mask, where given) at once, until every row's activation change is at most
    ``tendon_tol`` or ``tendon_iterations`` pass."""
    tol, most = float(opts["tendon_tol"]), int(opts["tendon_iterations"])
    model, c = data.model, data.model.compliant
    subset = np.ones(len(rows.frame), bool) if subset is None else subset
    x_last, f_last = np.zeros_like(rows.a), np.zeros_like(rows.a)
    history = np.zeros(len(rows.frame), bool)
    for _ in range(most):
        idx = np.flatnonzero(rows.open & subset)
        if not len(idx):
            break
        t = rows.frame[idx]
        rows.iterations[idx] += 1
        state = model.solve_equilibrium(rows.a[idx], data.l_mt[t], data.v_mt[t],
                                        start=rows.w[idx], ends=data.ends[:, t])
        rows.w[idx] = state.fiber_length * state.cos_alpha
        cells = np.ix_(idx, c)
        for k in FIBRE_ARRAYS:
            rows.fibres[k][cells] = getattr(state, k)
        sub = row_problem(data, prob, t, rows.fibres["force_capacity"][idx],
                          rows.fibres["passive_force"][idx], opts)
        lam, converged, _ = dual_newton(sub, rows.lam[idx], frame_caps=rows.caps[idx])
        a_qp = primal_from_dual(sub, lam)[0]           # a does not depend on the caps
        rows.lam[idx], rows.a_qp[idx] = lam, a_qp
        rows.failed[idx] |= ~converged
        change = np.max(np.abs(a_qp[:, c] - rows.a[idx]), axis=1)
        rows.change[idx] = change
        done = (change <= tol) | ~converged
        grow = change > rows.previous[idx]
        rows.relax[idx] = np.where(grow, np.maximum(0.5 * rows.relax[idx], MIN_RELAXATION),
                                   rows.relax[idx])
        rows.previous[idx] = change
        x, f = rows.a[idx], a_qp[:, c] - rows.a[idx]
        step = rows.relax[idx][:, None] * f
        accelerate = history[idx] & ~grow
        step[accelerate] = anderson_step(x[accelerate], f[accelerate], x_last[idx][accelerate],
                                         f_last[idx][accelerate])
        x_last[idx], f_last[idx], history[idx] = x, f, ~grow
        rows.a[idx] = np.where(done[:, None], x, np.clip(x + step, 0.0, 1.0))
        rows.open[idx[done]] = False


def anderson_step(x, f, x_last, f_last) -> np.ndarray:
    """The Anderson (depth one) step of the fixed point a = g(a) per row: with residuals
    f = g(a) - a at the iterates x and x_last, x + f - gamma (dx + df), gamma the least-squares
    weight df.f / df.df (Walker & Ni 2011, SIAM J Numer Anal 49:1715). Its fixed points are
    those of the plain iteration; it only changes how fast a row gets there."""
    df, dx = f - f_last, x - x_last
    dd = np.sum(df * df, axis=1)
    gamma = np.where(dd > 0.0, np.sum(df * f, axis=1) / np.where(dd > 0.0, dd, 1.0), 0.0)
    return f - gamma[:, None] * (dx + df)


def equilibrium_residual(rows: Rows, data: FrameData) -> np.ndarray:
    """(R,) the largest |a Fcap + Fpass - F0 f_T(a)| / F0 over each row's compliant muscles
    at the QP's activations a (the check of one compliant solve; 0 where the fibre is at its
    minimum length or the tendon slack)."""
    model, c = data.model, data.model.compliant
    out = np.zeros(len(rows.frame))
    own = np.flatnonzero(rows.source < 0)       # a reused row's residual is its source's
    t = rows.frame[own]
    a = rows.a_qp[own][:, c]
    check = model.solve_equilibrium(a, data.l_mt[t], data.v_mt[t], start=rows.w[own],
                                    ends=data.ends[:, t])
    force = a * rows.fibres["force_capacity"][own][:, c] \
        + rows.fibres["passive_force"][own][:, c]
    residual = np.abs(force - check.tendon_force) / model.max_isometric_force
    out[own] = np.max(np.where(check.clamped | check.slack, 0.0, residual), axis=1,
                      initial=0.0)
    reused = np.flatnonzero(rows.source >= 0)
    out[reused] = out[rows.source[reused]]      # sources are rows that were iterated
    return out


def _assemble(trial, data, prob, device, rows: Rows, mine, c, opts, share, ideal=None):
    """The Solution of one cap vector from its rows ``mine``: the QP's primal values of the
    rows' multipliers at the rows' fibre states there, and where the cap vector has no row
    the ``ideal`` device's solution (every frame is a row without it); the optimality check
    of one solve on the rows' frames, taken together with the ideal's (whose values at the
    other frames are this cap vector's: within these caps nothing there changes), and the
    equilibrium check at the returned activations. Returns None where that fails (then
    solved on its own), the SolverError of the optimality check, or the Solution."""
    frames = rows.frame[mine]
    base = ideal.fibres if ideal is not None else {k: getattr(trial, k) for k in FIBRE_ARRAYS}
    fibres = {k: np.asarray(base[k], float).copy() for k in FIBRE_ARRAYS}
    for k in FIBRE_ARRAYS:
        fibres[k][frames] = rows.fibres[k][mine]
    current = replace(trial, **fibres)
    caps = device.caps[prob.free].astype(float)
    sub = replace(row_problem(data, prob, frames, rows.fibres["force_capacity"][mine],
                              rows.fibres["passive_force"][mine], opts), caps=caps)
    lam = rows.lam[mine][:, None, :]
    a_rows, u_rows, r_rows = primal_from_dual(sub, lam, caps[None])
    kkt = check_optimality_batch(sub, caps[None], a_rows, u_rows, r_rows, lam)[0]
    t, k = kkt["equilibrium_at"]
    kkt["equilibrium_at"] = (int(frames[t]) if len(frames) else 0, k)
    n = trial.n_frames
    if ideal is None:
        a, u, r = (np.zeros((n, x.shape[-1])) for x in (a_rows[:, 0], u_rows[:, 0], r_rows[:, 0]))
    else:
        a = np.array(ideal.activations, float)
        u = np.array(ideal.device_torques, float)[:, prob.free]
        r = np.array(ideal.reserves, float)[:, prob.coupled]
        kkt = worst_residuals(ideal.solver["kkt"], kkt)
    a[frames], u[frames], r[frames] = a_rows[:, 0], u_rows[:, 0], r_rows[:, 0]
    residual = rows.residual[mine]
    tol = float(opts["tendon_tol"])
    info = {"path": "newton", "status": "Solved", "iterations": None, "solve_time": share,
            "setup_time": 0.0, "wall_time": share, "kkt": kkt,
            "device_torque": "solved" if prob.prescribed is None else "prescribed",
            "tendon": {"compliant_muscles": int(len(c)), "batched": True,
                       "iterations": int(rows.iterations[mine].max(initial=0)),
                       "solved_frames": int(len(frames)),
                       "copied_frames": int(n - len(frames)),
                       "converged": bool(residual.max(initial=0.0) <= tol),
                       "activation_change": float(rows.change[mine].max(initial=0.0)),
                       "equilibrium_residual": float(residual.max(initial=0.0)),
                       "velocity": "v_MT cos(alpha) at the equilibrium fibre length"}}
    if residual.max(initial=0.0) > tol:
        return None                       # solved on its own, which names the frame
    sol = assemble_batch(current, [device], replace(prob, caps=caps), opts, a[:, None],
                         u[:, None], r[:, None], [info])[0]
    try:
        raise_if_not_optimal(sol, trial)
    except SolverError as exc:
        return exc
    sol.fibres = fibres
    return sol


def worst_residuals(one: dict, other: dict) -> dict:
    """The larger of two optimality-check records, residual by residual (the location of
    the larger equilibrium residual with it)."""
    out = {key: max(one.get(key, 0.0), value) for key, value in other.items()
           if key != "equilibrium_at"}
    source = one if one["equilibrium"] > other["equilibrium"] else other
    out["equilibrium_at"] = source["equilibrium_at"]
    return out
