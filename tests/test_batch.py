"""The batched solve of a cap grid (paretoexo.core.solve.solve_batch) against the
one-at-a-time solve, which is itself checked against cvxpy and OpenSim in test_solve.py.

Tolerances. Both solves stop where the equilibrium residual of the dual Newton iteration is
below 1e-10 max|b| (newton.dual_newton) and pass the same optimality certificate
(kkt_tol = 1e-6 on the projection residuals). The QP is strictly convex, so both are the
unique optimum to that accuracy: activations agree to 1e-6 (the certificate's tolerance),
device torques to 1e-6 w_exo^2-scaled units, objectives to 1e-9 relative.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from paretoexo.config import subjects_dir
from paretoexo.core.solve import solve, solve_batch
from paretoexo.core.solve.batch import looseness_levels
from paretoexo.errors import SolverError
from paretoexo.io.trial import Trial
from paretoexo.sweep.points import sweep_points
from paretoexo.sweep.simulate import simulate, simulate_points
from test_solve import leg_trial

GRID = (70.0, 50.0, 30.0, 10.0)
CAPS = [None] + [{"hip": h, "knee": k} for h in GRID for k in GRID]


def assert_same_optimum(batched, single):
    assert batched.solver["kkt"]["stationarity_a"] <= 1e-6
    assert np.max(np.abs(batched.activations - single.activations)) <= 1e-6
    assert np.max(np.abs(batched.device_torques - single.device_torques), initial=0.0) <= 1e-3
    assert abs(batched.objective - single.objective) <= 1e-9 * max(1.0, single.objective)
    assert np.max(np.abs(batched.residual)) <= 1e-6 * max(1.0, np.max(np.abs(single.residual)))
    assert batched.caps == single.caps and batched.actuators == single.actuators


BUNDLES = sorted(subjects_dir().glob("*/*.npz"))


@pytest.mark.slow
@pytest.mark.parametrize("path", BUNDLES, ids=[f"{p.parent.name}/{p.stem}" for p in BUNDLES])
def test_batched_equals_one_at_a_time_on_every_bundle(path):
    trial = Trial.load(path)
    # the rigid batch (compliant tendons: tests/test_tendon.py); gait2392: see test_solve.py
    options = {"passive": False, "tendon": "rigid"} if "gait2392" in path.name else {"tendon": "rigid"}
    for config in ("mono", "bi"):
        batch = solve_batch(trial, config, CAPS, **options)
        assert len(batch) == len(CAPS)
        for caps, got in zip(CAPS, batch):
            assert_same_optimum(got, solve(trial, config, caps, **options))
    none, = solve_batch(trial, "none", [None], **options)
    assert_same_optimum(none, solve(trial, "none", **options))


@pytest.mark.parametrize("knee_sign", [1, -1])
def test_warm_start_never_changes_a_result(knee_sign):
    """The same cap vectors in the grid order, reversed, shuffled and each alone (a cold
    start from the unbounded solution) give the same optima."""
    trial = leg_trial(knee_sign=knee_sign, n=40)
    rng = np.random.default_rng(3)
    caps = [None] + [{"hip": float(h), "knee": float(k)}
                     for h, k in rng.uniform(0.5, 60.0, size=(30, 2))]
    forward = solve_batch(trial, "bi", caps)
    backward = solve_batch(trial, "bi", caps[::-1])[::-1]
    order = rng.permutation(len(caps))
    shuffled = solve_batch(trial, "bi", [caps[i] for i in order])
    shuffled = [shuffled[list(order).index(i)] for i in range(len(caps))]
    for i, c in enumerate(caps):
        alone, = solve_batch(trial, "bi", [c])
        for other in (backward[i], shuffled[i], alone):
            assert_same_optimum(other, forward[i])


def test_infeasible_pair_is_reported_in_its_place():
    """Without reserves the muscles cannot carry 4x the moments: with small caps the QP is
    infeasible (test_solve.py checks the message of solve()), with large caps the device
    carries the rest. The batch reports each pair, it does not stop."""
    trial = leg_trial(scale_moments=4.0)
    caps = [{"hip": 1.0, "knee": 1.0}, None, {"hip": 900.0, "knee": 900.0}, {"hip": 2.0, "knee": 1.0}]
    out = solve_batch(trial, "bi", caps, reserves=False)
    assert isinstance(out[0], SolverError) and isinstance(out[3], SolverError)
    assert "infeasible without reserves" in str(out[0])
    for i in (1, 2):
        assert not isinstance(out[i], SolverError)
        assert_same_optimum(out[i], solve(trial, "bi", caps[i], reserves=False))


def test_not_optimal_pair_is_reported_on_the_batched_path():
    """The batched Newton path applies the same certificate: an unreachable kkt_tol makes
    every pair a SolverError in its place."""
    trial = leg_trial()
    message = r"equilibrium residual|not optimal"
    with pytest.raises(SolverError, match=message):
        solve(trial, "bi", {"hip": 10, "knee": 10}, kkt_tol=1e-300)
    out = solve_batch(trial, "bi", [None, {"hip": 10, "knee": 10}], kkt_tol=1e-300)
    assert all(isinstance(x, SolverError) and re.search(message, str(x)) for x in out)


def test_zero_caps_and_duplicates_in_one_batch():
    """A cap of 0 fixes its actuators (a different set of unknowns); duplicate caps give
    the same result."""
    trial = leg_trial()
    caps = [{"hip": 0.0, "knee": 20.0}, {"hip": 20.0, "knee": 0.0}, {"hip": 20.0, "knee": 20.0},
            {"hip": 20.0, "knee": 20.0}, {"hip": 0.0, "knee": 0.0}]
    out = solve_batch(trial, "mono", caps)
    for c, got in zip(caps, out):
        assert_same_optimum(got, solve(trial, "mono", c))
    assert np.array_equal(out[2].activations, out[3].activations)


def test_looseness_levels_of_a_grid():
    # ranks: hip inf 0, 70 1, 50 2; knee the same; level = their sum
    caps = np.array([[np.inf, np.inf], [70, 70], [70, 50], [50, 70], [50, 50]])
    assert looseness_levels(caps).tolist() == [0, 2, 3, 3, 4]


def test_simulate_points_equals_simulate():
    trial = leg_trial(n=30)
    points = sweep_points({"bi", "mono"}, (40.0, 20.0), (30.0, 10.0))
    for point, got in zip(points, simulate_points(trial, points)):
        ref = simulate(trial, point)
        assert got.point == point
        assert got.metabolic_W_per_kg == pytest.approx(ref.metabolic_W_per_kg, rel=1e-9)
        assert got.muscle_metabolic_W_per_kg == pytest.approx(ref.muscle_metabolic_W_per_kg,
                                                              rel=1e-9)
        assert np.allclose(got.torque_profile, ref.torque_profile, rtol=0, atol=1e-6)
