"""Compliant tendons: the tabulated Millard2012 curves and the tendon-fibre equilibrium
(paretoexo.core.tendon) against OpenSim's own Millard2012EquilibriumMuscle, and the
sequential QP with tendon = "model" (paretoexo.core.solve.compliant).

References: OpenSim 4.6 itself: each curve's ``calcValue``/``calcDerivative``, and a
one-muscle model (the subject 11 model's muscle between ground and a block on a slider, so
that the path length is the slider coordinate) equilibrated by ``equilibrateMuscles``
(``computeInitialFiberEquilibrium``), whose fibre length, fibre velocity (the velocity at
which that state balances) and tendon force our equilibrium must reproduce at the same
activation, length and fibre velocity: 1e-6 relative (OpenSim stops at 1e-8 F0 of force
error).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from paretoexo.core.tendon import CurveTable, TendonModel
from paretoexo.errors import InputError

REPO = Path(__file__).resolve().parents[1]
MODEL = REPO / "subjects" / "subject11" / "rajagopal2016_subject11_scaled.osim"
BUNDLE = REPO / "subjects" / "subject11" / "rajagopal2016_walk_r1.npz"
#: Compliant muscles of the model with short and long tendons, pennated and not.
MUSCLES = ("soleus_r", "gasmed_r", "tibant_r", "vasint_r", "recfem_r", "glmax1_r")


@pytest.fixture(scope="module")
def osim():
    from paretoexo.opensim.model import import_opensim

    return import_opensim()


@pytest.fixture(scope="module")
def model(osim):
    m = osim.Model(str(MODEL))
    m.initSystem()
    return m


@pytest.fixture(scope="module")
def arrays(model):
    from paretoexo.opensim.muscles import tendon_curve_arrays

    return tendon_curve_arrays(model)


def millard(osim, model, name):
    return osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(name))


def test_model_flags_are_the_models_own(osim, model, arrays):
    muscles = model.getMuscles()
    flags = [0.0 if muscles.get(i).get_ignore_tendon_compliance() else 1.0
             for i in range(muscles.getSize())]
    assert arrays["tendon_compliant"].tolist() == flags
    assert int(arrays["tendon_compliant"].sum()) == 46      # of 80 (Rajagopal 2016)


def test_curves_match_opensim(osim, model, arrays):
    """Cubic Hermite interpolation of the tabulated curves against OpenSim's calcValue and
    calcDerivative, at points inside and beyond each curve's domain: within 1e-8 (values are
    O(1); Hermite error ~h^3 jump(f''') at a Bezier joint, h = domain / 4096)."""
    table = CurveTable(arrays["curve_domain"], arrays["curve_values"], arrays["curve_slopes"])
    rng = np.random.default_rng(1)
    for name in MUSCLES:
        mus = millard(osim, model, name)
        i = model.getMuscles().getIndex(name)
        curves = (mus.getActiveForceLengthCurve(), mus.getForceVelocityCurve(),
                  mus.getFiberForceLengthCurve(), mus.getTendonForceLengthCurve())
        for k, curve in enumerate(curves):
            row = int(arrays["curve_rows"][i, k])
            lo, hi = arrays["curve_domain"][row]
            x = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), 200)
            value, slope = table.evaluate(np.full(x.shape, row), x)
            ref = np.array([curve.calcValue(float(v)) for v in x])
            dref = np.array([curve.calcDerivative(float(v), 1) for v in x])
            assert np.max(np.abs(value - ref)) < 1e-8, (name, k)
            assert np.max(np.abs(slope - dref) / np.maximum(1.0, np.abs(dref))) < 1e-5, (name, k)


def one_muscle_model(osim, source):
    """``source``'s Millard2012 muscle (its parameters and curves) between the ground origin
    and a block on a slider along x: path length = the coordinate."""
    m = osim.Model()
    m.setGravity(osim.Vec3(0.0))
    block = osim.Body("block", 1.0, osim.Vec3(0.0), osim.Inertia(1e-3))
    joint = osim.SliderJoint("slider", m.getGround(), block)
    joint.updCoordinate().setName("x")
    joint.updCoordinate().setRangeMin(0.0)
    joint.updCoordinate().setRangeMax(2.0)
    m.addBody(block)
    m.addJoint(joint)
    mus = osim.Millard2012EquilibriumMuscle(source.getName(), source.getMaxIsometricForce(),
                                            source.getOptimalFiberLength(),
                                            source.getTendonSlackLength(),
                                            source.getPennationAngleAtOptimalFiberLength())
    mus.setMaxContractionVelocity(source.getMaxContractionVelocity())
    mus.set_fiber_damping(source.get_fiber_damping())
    mus.set_ignore_tendon_compliance(False)
    mus.setActiveForceLengthCurve(source.getActiveForceLengthCurve())
    mus.setForceVelocityCurve(source.getForceVelocityCurve())
    mus.setFiberForceLengthCurve(source.getFiberForceLengthCurve())
    mus.setTendonForceLengthCurve(source.getTendonForceLengthCurve())
    mus.addNewPathPoint("origin", m.getGround(), osim.Vec3(0.0))
    mus.addNewPathPoint("insertion", block, osim.Vec3(0.0))
    m.addForce(mus)
    state = m.initSystem()
    return m, state, osim.Millard2012EquilibriumMuscle.safeDownCast(m.getMuscles().get(0))


def single_model(mus, arrays, i) -> TendonModel:
    """Our equilibrium for one OpenSim muscle, its parameters read from OpenSim."""
    l0 = mus.getOptimalFiberLength()
    one = lambda x: np.array([float(x)])  # noqa: E731
    return TendonModel(
        compliant=np.array([0]), optimal_fiber_length=one(l0),
        tendon_slack_length=one(mus.getTendonSlackLength()),
        width=one(l0 * np.sin(mus.getPennationAngleAtOptimalFiberLength())),
        max_isometric_force=one(mus.getMaxIsometricForce()),
        max_contraction_velocity=one(mus.getMaxContractionVelocity()),
        fiber_damping=one(mus.get_fiber_damping()),
        minimum_fiber_length=one(mus.getMinimumFiberLength()),
        rows=arrays["curve_rows"][i:i + 1].astype(int),
        curves=CurveTable(arrays["curve_domain"], arrays["curve_values"],
                          arrays["curve_slopes"]))


def test_equilibrium_matches_opensim(osim, model, arrays):
    """At sampled (activation, l_MT, v_MT) OpenSim's equilibrated fibre length and tendon
    force, and our equilibrium at OpenSim's fibre velocity, agree to 1e-6 relative."""
    rng = np.random.default_rng(7)
    checked = 0
    for name in MUSCLES:
        source = millard(osim, model, name)
        one, state, mus = one_muscle_model(osim, source)
        ours = single_model(mus, arrays, model.getMuscles().getIndex(name))
        coord = one.getCoordinateSet().get("x")
        l0, lts = mus.getOptimalFiberLength(), mus.getTendonSlackLength()
        width = np.cos(mus.getPennationAngleAtOptimalFiberLength())
        for _ in range(12):
            a = rng.uniform(0.05, 1.0)
            l_mt = lts * rng.uniform(1.0, 1.04) + l0 * width * rng.uniform(0.6, 1.4)
            v_mt = rng.uniform(-0.5, 0.5) * l0 * mus.getMaxContractionVelocity()
            coord.setValue(state, l_mt)
            coord.setSpeedValue(state, v_mt)
            mus.setActivation(state, a)
            one.equilibrateMuscles(state)
            one.realizeDynamics(state)
            lm, vm = mus.getFiberLength(state), mus.getFiberVelocity(state)
            ft = mus.getTendonForce(state)
            if lm <= mus.getMinimumFiberLength() * (1 + 1e-9) or ft < 1e-3 * mus.getMaxIsometricForce():
                continue                       # clamped or unloaded: no balance to compare
            got = ours.solve_equilibrium(np.array([[a]]), np.array([[l_mt]]),
                                         np.array([[v_mt]]), fiber_velocity=np.array([[vm]]))
            assert abs(got.fiber_length[0, 0] - lm) <= 1e-6 * lm, (name, a, l_mt, v_mt)
            assert abs(got.tendon_force[0, 0] - ft) <= 1e-6 * ft, (name, a, l_mt, v_mt)
            assert abs(got.pennation[0, 0] - mus.getPennationAngle(state)) <= 1e-6
            checked += 1
    assert checked >= 40


@pytest.mark.parametrize("activation", [0.0, 0.02, 0.3, 1.0])
def test_end_balances_decide_as_the_balance_does(trial, activation):
    """The force balance at the bracket's ends read as P a + Q (it is affine in a at a
    fixed fibre length) decides clamped and slack fibres as evaluating the balance there
    does, and gives the same fibre states (at a = 0 about a third of subject 11's elements
    have slack tendons, so that branch is exercised)."""
    model = TendonModel.from_trial(trial)
    c = model.compliant
    l_mt, v_mt = trial.mt_length[:, c], trial.mt_velocity[:, c]
    a = np.full(l_mt.shape, activation)
    direct = model.solve_equilibrium(a, l_mt, v_mt)
    read = model.solve_equilibrium(a, l_mt, v_mt, ends=model.end_balances(l_mt, v_mt))
    assert np.array_equal(direct.clamped, read.clamped)
    assert np.array_equal(direct.slack, read.slack)
    if activation == 0.0:
        assert direct.slack.sum() > direct.slack.size / 4
    np.testing.assert_allclose(read.tendon_force, direct.tendon_force, rtol=0,
                               atol=1e-9 * model.max_isometric_force.max())
    np.testing.assert_allclose(read.fiber_length, direct.fiber_length, rtol=1e-9)


# -- the solver ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def trial(arrays):
    from paretoexo.io.trial import Trial

    base = Trial.load(BUNDLE)
    if base.has_tendon_curves:
        return base
    return replace(base, **arrays)


def test_bundle_without_tendon_curves_is_solved_rigid_and_says_so():
    """tendon = "model" (the default) on a bundle without the model's tendon curves: the
    rigid-tendon solution, recorded as such; the equilibrium itself refuses the bundle with
    an error naming it and the missing array."""
    from paretoexo.core.solve import solve, solve_batch
    from paretoexo.io.trial import TENDON_ARRAYS, Trial

    base = Trial.load(BUNDLE)
    old = replace(base, **{k: None for k in TENDON_ARRAYS})
    rigid = solve(base, "bi", {"hip": 40.0, "knee": 50.0}, tendon="rigid")
    for sol in (solve(old, "bi", {"hip": 40.0, "knee": 50.0}),
                solve_batch(old, "bi", [{"hip": 40.0, "knee": 50.0}])[0]):
        assert np.array_equal(sol.activations, rigid.activations)
        assert sol.solver["tendon"]["compliant_muscles"] == 0
        assert "rigid" in sol.solver["tendon"]["model"]
    with pytest.raises(InputError, match="re-prepare"):
        TendonModel.from_trial(old)


def test_compliant_solution_is_in_equilibrium(trial):
    """With tendon = "model": moment equilibrium with the tendon forces of the fibre states,
    each compliant muscle's force equal to F0 f_T of its equilibrium at the solved activation
    (checked by re-solving the equilibrium here), and the rigid muscles' states untouched."""
    from paretoexo.core.solve import solve

    sol = solve(trial, "bi", {"hip": 40.0, "knee": 50.0}, tendon="model")
    info = sol.solver["tendon"]
    assert info["converged"] and info["activation_change"] <= 1e-6
    model = TendonModel.from_trial(trial)
    c = model.compliant
    check = model.solve_equilibrium(sol.activations[:, c], trial.mt_length[:, c],
                                    trial.mt_velocity[:, c])
    loaded = ~(check.clamped | check.slack)
    error = np.abs(sol.muscle_forces[:, c] - check.tendon_force) / model.max_isometric_force
    assert np.max(error[loaded]) <= 1e-5
    rigid = np.setdiff1d(np.arange(len(trial.muscles)), c)
    assert np.array_equal(sol.fibres["fiber_length"][:, rigid], trial.fiber_length[:, rigid])
    assert np.max(np.abs(sol.residual)) < 1e-6


def test_compliant_prescribed_torque(trial):
    """With compliant tendons a prescribed device torque is the device's: the ideal
    device's own torque, prescribed, gives its muscles back (with u fixed at the optimum the
    rest of the optimum is optimal too, and so is its fibre state), and a zero torque gives
    the unassisted muscles; the sequential scheme agrees with the rows' one."""
    from functools import partial

    from paretoexo.core.solve import DEFAULTS, solve
    from paretoexo.core.solve.compliant import solve_compliant

    ideal = solve(trial, "bi", None, tendon="model")
    given = solve(trial, "bi", device_torque=ideal.device_torques, tendon="model")
    assert given.solver["device_torque"] == "prescribed"
    np.testing.assert_allclose(given.activations, ideal.activations, rtol=0, atol=1e-5)
    np.testing.assert_allclose(given.device_torques, ideal.device_torques, rtol=0, atol=1e-12)
    zero = np.zeros_like(ideal.device_torques)
    unassisted = solve(trial, "none", tendon="model")
    rows = solve(trial, "bi", device_torque=zero, tendon="model")
    np.testing.assert_allclose(rows.activations, unassisted.activations, rtol=0, atol=1e-5)
    opts = dict(DEFAULTS, tendon="model")
    sequential = solve_compliant(trial, "bi", None, opts, partial(solve, device_torque=zero),
                                 device_torque=zero)
    np.testing.assert_allclose(sequential.activations, rows.activations, rtol=0, atol=1e-5)


def test_energetics_use_the_solution_fibres(trial):
    """metabolic_rate of a compliant solution reads its fibre states: equal to metabolics()
    on a trial carrying those states, different from the rigid-tendon states."""
    from paretoexo.core.metabolics import metabolic_rate, metabolics
    from paretoexo.core.solve import solve

    sol = solve(trial, "none", tendon="model")
    with_states = replace(trial, **sol.fibres)
    expected = metabolics(with_states, sol.activations).muscles_average_per_kg
    assert metabolic_rate(trial, sol, basal=False) == pytest.approx(expected, rel=1e-12)
    rigid_states = metabolics(trial, sol.activations).muscles_average_per_kg
    assert abs(rigid_states - expected) > 1e-3


def test_study_scores_use_the_solution_fibres(trial):
    """The sweep's scoring (simulate, as every study runs it) reads the compliant solution's
    fibre states too: its muscle rate equals metabolics() on a trial carrying those states."""
    from paretoexo.core.metabolics import metabolics
    from paretoexo.core.solve import solve
    from paretoexo.sweep.points import DesignPoint
    from paretoexo.sweep.simulate import simulate

    result = simulate(trial, DesignPoint("none", None, None, "unassisted"), {"tendon": "model"})
    sol = solve(trial, "none", tendon="model")
    expected = metabolics(replace(trial, **sol.fibres), sol.activations)
    assert result.metabolic(basal=False) == pytest.approx(expected.muscles_average_per_kg,
                                                          rel=1e-9)


# -- the batched compliant sweep -------------------------------------------------------------
#: Caps of a batch: the paper's grid corners and middle, a knee cap the ideal device never
#: reaches, one cap at zero (another set of unknowns) and the ideal.
BATCH_CAPS = [None, {"hip": 30.0, "knee": 30.0}, {"hip": 50.0, "knee": 40.0},
              {"hip": 70.0, "knee": 70.0}, {"hip": 40.0, "knee": 1e4}, {"hip": 40.0, "knee": 0.0}]


@pytest.mark.parametrize("bundle, config", [
    (BUNDLE, "bi"), (BUNDLE, "mono"),
    (REPO / "subjects" / "subject01" / "gait10dof18musc_walk_r1.npz", "bi")])
def test_compliant_batch_equals_one_at_a_time(bundle, config):
    """solve_batch (and solve) with tendon = "model" against the sequential scheme of
    paretoexo.core.solve.compliant run on each cap vector alone: different iterations to the
    same fixed point, each stopped at an activation change of tendon_tol = 1e-6, so they
    agree to ten times that in activation; the device torques then agree to |R Fcap| da
    (about 5 cm x 5 kN x 1e-5 = 2.5e-3 N m). Every batched solution is in tendon-fibre
    equilibrium (re-solved here) and in moment equilibrium."""
    from paretoexo.core.solve import solve, solve_batch
    from paretoexo.core.solve.compliant import solve_compliant
    from paretoexo.io.trial import Trial
    from paretoexo.options import SOLVER_DEFAULTS

    trial = Trial.load(bundle)
    batch = solve_batch(trial, config, BATCH_CAPS, tendon="model")
    model = TendonModel.from_trial(trial)
    c = model.compliant
    opts = dict(SOLVER_DEFAULTS, tendon="model")
    for caps, got in zip(BATCH_CAPS, batch):
        one = solve_compliant(trial, config, caps, opts, solve)
        alone = solve(trial, config, caps, tendon="model")
        assert np.max(np.abs(alone.activations - one.activations)) <= 1e-5, caps
        assert np.max(np.abs(got.activations - one.activations)) <= 1e-5, caps
        assert np.max(np.abs(got.device_torques - one.device_torques)) <= 2.5e-3, caps
        check = model.solve_equilibrium(got.activations[:, c], trial.mt_length[:, c],
                                        trial.mt_velocity[:, c])
        loaded = ~(check.clamped | check.slack)
        error = np.abs(got.muscle_forces[:, c] - check.tendon_force) / model.max_isometric_force
        assert np.max(error[loaded]) <= 1e-5, caps
        assert np.max(np.abs(got.residual)) < 1e-6
        if caps is not None:
            assert np.all(np.abs(got.device_torques) <= np.array(
                [caps["hip"], caps["knee"]] * 2) + 1e-9)


def test_compliant_batch_copies_the_ideal_where_no_cap_binds():
    """A frame at which the ideal device's torques lie within the caps keeps the ideal's
    solution exactly; the other frames are solved (and differ)."""
    from paretoexo.core.solve import solve_batch
    from paretoexo.io.trial import Trial

    trial = Trial.load(BUNDLE)
    ideal, capped = solve_batch(trial, "bi", [None, {"hip": 40.0, "knee": 50.0}],
                                tendon="model")
    free = np.all(np.abs(ideal.device_torques) <= np.array([40.0, 50.0, 40.0, 50.0]), axis=1)
    info = capped.solver["tendon"]
    assert info["batched"] and info["copied_frames"] == int(free.sum()) > 0
    assert info["solved_frames"] == int((~free).sum()) > 0
    assert np.array_equal(capped.activations[free], ideal.activations[free])
    assert np.max(np.abs(capped.activations[~free] - ideal.activations[~free])) > 1e-3
    # caps the ideal device never reaches: no frame to solve, the ideal's solution throughout
    loose = solve_batch(trial, "bi", [{"hip": 1e4, "knee": 1e4}], tendon="model")[0]
    assert loose.solver["tendon"]["solved_frames"] == 0
    assert np.array_equal(loose.activations, ideal.activations)


def test_compliant_batch_reports_failed_cap_vectors_in_their_place():
    """Without reserves the muscles cannot carry 4x the hip and knee moments: a small cap is
    infeasible and is its SolverError in the batch, the ideal device carries the rest and
    equals its sequential solve. On the batched path (reserves on) the certificate is the one of a
    single solve: an unreachable kkt_tol makes every cap vector a SolverError in its place."""
    from paretoexo.core.solve import solve, solve_batch
    from paretoexo.core.solve.compliant import solve_compliant
    from paretoexo.errors import SolverError
    from paretoexo.io.trial import Trial
    from paretoexo.options import SOLVER_DEFAULTS

    base = Trial.load(REPO / "subjects" / "subject01" / "gait10dof18musc_walk_r1.npz")
    scale = np.array([4.0 if c.startswith(("hip_flexion", "knee_angle")) else 1.0
                      for c in base.coordinates])
    trial = replace(base, moments=scale * base.moments)
    out = solve_batch(trial, "bi", [None, {"hip": 1.0, "knee": 1.0}], tendon="model",
                      reserves=False)
    assert isinstance(out[1], SolverError) and "infeasible" in str(out[1])
    opts = dict(SOLVER_DEFAULTS, tendon="model", reserves=False)
    one = solve_compliant(trial, "bi", None, opts, solve)
    assert np.max(np.abs(out[0].activations - one.activations)) <= 1e-5
    failed = solve_batch(base, "bi", [{"hip": 40.0, "knee": 50.0}, {"hip": 30.0, "knee": 30.0}],
                         tendon="model", kkt_tol=1e-300)
    assert all(isinstance(x, SolverError) for x in failed)
