"""The redundancy QP (paretoexo.core.solve) and the device map (paretoexo.core.device).

Small trials built here from physical reasoning (closed-form optima, sign conventions),
then the committed bundles (two solver paths agree, optimality, identities) and OpenSim's
own StaticOptimization and TorqueActuator on the raw models.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from paretoexo.core.device import build_device
from paretoexo.errors import InputError, SolverError
from paretoexo.core.solve import solve
from paretoexo.io.trial import Trial
from paretoexo.options import OptionWarning

# muscle: (name, hip moment arm m, knee moment arm m in FLEXION-POSITIVE terms, F0 N)
LEG_MUSCLES = [
    ("iliacus", 0.040, 0.0, 1200.0),
    ("glut_max", -0.055, 0.0, 1800.0),
    ("vasti", 0.0, -0.045, 5000.0),
    ("hamstrings", -0.060, 0.030, 2700.0),
    ("rect_fem", 0.035, -0.045, 1100.0),
    ("gastroc", 0.0, 0.020, 2500.0),
]


def leg_trial(knee_sign=1, n=25, passive=True, scale_moments=1.0) -> Trial:
    """Two legs, five coordinates (pelvis_tilt free of muscles), six muscles a leg, a
    smooth gait-like moment pattern (flexion-positive), knee coordinate sign ``knee_sign``."""
    coords = ["pelvis_tilt", "hip_flexion_r", "knee_angle_r", "hip_flexion_l", "knee_angle_l"]
    muscles = [f"{name}_{side}" for side in "rl" for name, *_ in LEG_MUSCLES]
    m, c = len(muscles), len(coords)
    time = np.linspace(0.0, 1.1, n)
    phase = 2 * np.pi * time / 1.1
    R = np.zeros((n, c, m))
    for s, side in enumerate("rl"):
        hip, knee = 1 + 2 * s, 2 + 2 * s
        for i, (_, r_hip, r_knee, _) in enumerate(LEG_MUSCLES):
            j = s * len(LEG_MUSCLES) + i
            R[:, hip, j] = r_hip * (1 + 0.1 * np.sin(phase))
            R[:, knee, j] = knee_sign * r_knee * (1 + 0.1 * np.cos(phase))
    F0 = 2.5 * np.tile([p[3] for p in LEG_MUSCLES], 2)
    capacity = F0 * (0.7 + 0.3 * np.cos(phase + np.arange(m)[:, None] * 0.3).T)
    passive_force = (0.02 * F0 * (1 + np.sin(phase + np.arange(m)[:, None]).T)) if passive \
        else np.zeros((n, m))
    hip_flex = 60.0 * np.sin(phase) - 20.0 * np.cos(2 * phase)
    knee_flex = -45.0 * np.sin(phase + 0.8) + 15.0 * np.sin(3 * phase)
    moments = np.zeros((n, c))
    moments[:, 0] = 30.0 * np.sin(phase)
    moments[:, 1], moments[:, 2] = hip_flex, knee_sign * knee_flex
    moments[:, 3], moments[:, 4] = np.roll(hip_flex, n // 2), knee_sign * np.roll(knee_flex, n // 2)
    moments *= scale_moments
    q = np.zeros((n, c))
    q[:, 1] = 0.5 * np.sin(phase)
    q[:, 2] = knee_sign * (0.6 + 0.5 * np.sin(phase - 1.0))
    q[:, 3], q[:, 4] = np.roll(q[:, 1], n // 2), np.roll(q[:, 2], n // 2)
    qdot = np.gradient(q, time, axis=0)
    ones = np.ones((n, m))
    return Trial(time=time, coordinates=coords, muscles=muscles, q=q, qdot=qdot,
                 moments=moments, moment_arms=R, mt_length=0.4 * ones,
                 mt_velocity=0.0 * ones, fiber_length=0.1 * ones, fiber_velocity=0.0 * ones,
                 pennation=0.0 * ones, fl_active=ones, fv=ones, fl_passive=0.0 * ones,
                 force_capacity=capacity, passive_force=passive_force,
                 max_isometric_force=F0, optimal_fiber_length=np.full(m, 0.1),
                 tendon_slack_length=np.full(m, 0.3), pennation_at_optimal=np.zeros(m),
                 max_contraction_velocity=np.full(m, 10.0), specific_tension=np.full(m, 0.6e6),
                 slow_twitch_ratio=np.full(m, 0.5), body_masses=np.zeros(0),
                 metadata={"mass": 75.0, "knee_flexion_sign": knee_sign},
                 source=f"synthetic(knee_sign={knee_sign})")


# -- closed forms -------------------------------------------------------------------------
def test_single_joint_optimum_matches_hand_solution():
    """One coupled coordinate, interior optimum: a_i = A_i lambda, r = w^2 lambda,
    lambda = b / (sum A_i^2 + w^2), with A_i = R_i Fcap_i (Lagrange on Eq. 4, METHOD.md 3)."""
    one = _one_dof_trial()
    s1 = solve(one, "none")
    A1 = one.moment_arms[:, 1, :] * one.force_capacity
    lam1 = one.moments[:, 1] / (np.sum(A1 ** 2, axis=1) + 1.0)
    assert np.allclose(s1.activations, A1 * lam1[:, None], atol=1e-7)
    assert np.allclose(s1.reserves[:, 1], lam1, atol=1e-7)
    assert np.allclose(s1.frame_objective, np.sum((A1 * lam1[:, None]) ** 2, 1) + lam1 ** 2,
                       rtol=1e-7)


def _one_dof_trial() -> Trial:
    """Pelvis + one hinge crossed by two flexors, positive moments small enough that no
    bound is active: the interior closed form holds at every frame."""
    t = leg_trial(n=6, passive=False)
    keep_c = [0, 1]
    keep_m = [0, 1]
    arrays = {}
    for name in Trial.array_names():
        v = getattr(t, name)
        if name == "moment_arms":
            v = v[:, keep_c][:, :, keep_m]
        elif name in ("q", "qdot", "moments"):
            v = v[:, keep_c]
        elif v.ndim == 2:
            v = v[:, keep_m]
        elif v.ndim == 1 and name not in ("time", "body_masses"):
            v = v[keep_m]
        arrays[name] = v
    arrays["moments"] = arrays["moments"] * np.array([1.0, 0.3])
    arrays["moment_arms"] = np.abs(arrays["moment_arms"])
    arrays["moments"][:, 1] = np.abs(arrays["moments"][:, 1])
    return Trial(coordinates=["pelvis_tilt", "hip_flexion_r"],
                 muscles=[t.muscles[j] for j in keep_m], metadata=dict(t.metadata),
                 source="synthetic-1dof", **arrays)


def _kkt_projection_gap(trial, sol, w_r=1.0, w_exo=1000.0):
    """Stationarity recomputed here from the bundle arrays: lambda = r / w_r^2, then
    a = clip(sum_k R_ki Fcap_i lambda_k, 0, 1) and u = clip(w_exo^2 M' lambda, +-cap)."""
    device = build_device(trial, sol.config, {j: c for j, c in sol.caps.items()} or None)
    lam = sol.reserves / w_r ** 2
    coupled = [trial.coordinate_index(c) for c in sol.coupled_coordinates]
    A = trial.moment_arms[:, coupled, :] * trial.force_capacity[:, None, :]
    a_star = np.clip(np.einsum("nkm,nk->nm", A, lam[:, coupled]), 0, 1)
    u_star = np.clip(w_exo ** 2 * lam @ device.map, -device.caps, device.caps)
    return (np.max(np.abs(sol.activations - a_star)),
            np.max(np.abs(sol.device_torques - u_star), initial=0.0) / w_exo ** 2)


@pytest.mark.parametrize("config,caps", [("none", None), ("mono", {"hip": 20, "knee": 15}),
                                         ("bi", {"hip": 25, "knee": 10}), ("bi", None)])
def test_optimality_certificate_and_equilibrium(config, caps):
    trial = leg_trial(knee_sign=-1)
    sol = solve(trial, config, caps)
    assert np.max(np.abs(sol.residual)) < 1e-8
    gap_a, gap_u = _kkt_projection_gap(trial, sol)
    assert gap_a < 1e-5 and gap_u < 1e-9
    assert np.all(sol.activations >= 0) and np.all(sol.activations <= 1)
    assert np.all(np.abs(sol.device_torques) <= sol.device_torques * 0 + [
        sol.caps[j.split("_")[0]] for j in sol.actuators] + 1e-7) if sol.actuators else True


@pytest.mark.parametrize("path", ["newton", "clarabel"])
@pytest.mark.parametrize("options", [{}, {"passive": False}, {"activation_dynamics": True},
                                     {"device_cost": "joint"}])
def test_fast_paths_agree_with_reference_on_synthetic_trial(options, path):
    trial = leg_trial(knee_sign=1)
    for config, caps in [("none", None), ("mono", {"hip": 20, "knee": 15}), ("bi", {"hip": 25})]:
        fast = solve(trial, config, caps, path=path, **options)
        ref = solve(trial, config, caps, path="cvxpy", **options)
        if path == "clarabel" or options.get("activation_dynamics"):
            assert fast.solver["path"] == "clarabel"
        elif not options:
            assert fast.solver["path"] == "newton"
        assert abs(fast.objective - ref.objective) <= 1e-6 * ref.objective
        assert np.max(np.abs(fast.activations - ref.activations)) < 1e-4
        # device torques are weakly determined (gradient 1/w_exo^2): 1e-2 N m
        assert np.max(np.abs(fast.device_torques - ref.device_torques), initial=0) < 1e-2


def test_decoupled_coordinates_carry_their_own_moment():
    trial = leg_trial()
    sol = solve(trial, "mono")
    assert sol.decoupled_coordinates == ["pelvis_tilt"]
    assert np.allclose(sol.reserves[:, 0], trial.moments[:, 0])
    louder = leg_trial()
    louder.moments[:, 0] *= 10.0
    assert solve(louder, "mono").objective == pytest.approx(sol.objective, rel=1e-9)


@pytest.mark.parametrize("knee_sign", [1, -1])
def test_bi_map_signs_and_power_equivalence(knee_sign):
    """Paper Eq. 1-2 in common-axis terms: bi knee actuator = tibia relative to trunk, so
    hip coordinate gets tau_h + tau_k and the knee coordinate -knee_sign * tau_k; a
    positive bi knee torque flexes the hip and extends the knee (rectus-femoris-like)."""
    trial = leg_trial(knee_sign=knee_sign)
    bi, mono = build_device(trial, "bi"), build_device(trial, "mono")
    hip, knee = trial.coordinate_index("hip_flexion_r"), trial.coordinate_index("knee_angle_r")
    k = bi.actuators.index("knee_r")
    assert bi.map[hip, k] == 1.0 and bi.map[knee, k] == -knee_sign
    assert mono.map[knee, mono.actuators.index("knee_r")] == knee_sign
    # flexion-positive joint torques of a positive bi knee torque: hip flexes, knee extends
    tau = np.zeros(4)
    tau[k] = 1.0
    joint = bi.joint_torques(tau[None])[0]
    assert joint[hip] > 0 and knee_sign * joint[knee] < 0
    # bi knee velocity: hip flexion speed minus knee flexion speed (shank vs trunk)
    omega = bi.actuator_velocities(trial.qdot)[:, k]
    assert np.allclose(omega, trial.qdot[:, hip] - knee_sign * trial.qdot[:, knee])
    # power equivalence tau_act . omega_act = tau_joint . qdot, both configurations
    rng = np.random.default_rng(1)
    for dev in (bi, mono):
        u = rng.normal(size=(trial.n_frames, 4))
        p_act = np.sum(u * dev.actuator_velocities(trial.qdot), axis=1)
        p_joint = np.sum(dev.joint_torques(u) * trial.qdot, axis=1)
        assert np.allclose(p_act, p_joint)


@pytest.mark.parametrize("knee_sign", [1, -1])
def test_uncapped_mono_and_bi_identity(knee_sign):
    """Same joint-space problem when uncapped and the device cost is on joint torques."""
    trial = leg_trial(knee_sign=knee_sign)
    mono = solve(trial, "mono", device_cost="joint")
    bi = solve(trial, "bi", device_cost="joint")
    assert np.max(np.abs(mono.activations - bi.activations)) < 1e-5
    assert np.max(np.abs(mono.device_joint_torques - bi.device_joint_torques)) < 1e-5 * 1000
    assert np.allclose(mono.device_joint_torques, bi.device_joint_torques, atol=1e-5, rtol=1e-5)
    assert bi.objective == pytest.approx(mono.objective, rel=1e-7)


def test_actuator_space_cost_difference_scales_as_inverse_w_exo_squared():
    """With the paper's actuator-space device cost, ideal mono and bi differ only through
    the O(1/w_exo^2) device term: doubling w_exo cuts the activation gap about 4 times."""
    trial = leg_trial()
    gaps = []
    for w in (4000.0, 8000.0):
        m, b = solve(trial, "mono", w_exo=w), solve(trial, "bi", w_exo=w)
        gaps.append(np.max(np.abs(m.activations - b.activations)))
    assert 3.5 < gaps[0] / gaps[1] < 4.5


@pytest.mark.parametrize("config", ["mono", "bi"])
def test_device_acts(config):
    trial = leg_trial()
    none = solve(trial, "none")
    zero = solve(trial, config, {"hip": 0, "knee": 0})
    assert np.max(np.abs(zero.activations - none.activations)) < 1e-7
    assert zero.objective == pytest.approx(none.objective, rel=1e-9)
    assert np.all(zero.device_torques == 0) and np.all(zero.active_caps)
    ideal = solve(trial, config)
    assert ideal.objective_terms["muscles"].sum() < 0.2 * none.objective_terms["muscles"].sum()
    assert not ideal.active_caps.any()
    grid = [0.0, 5.0, 15.0, 30.0, math.inf]
    objective = {(h, k): solve(trial, config, {"hip": h, "knee": k}).objective
                 for h in grid for k in grid}
    for (h, k), value in objective.items():
        for (h2, k2), other in objective.items():
            if h2 >= h and k2 >= k:
                assert other <= value * (1 + 1e-8) + 1e-10
    capped = solve(trial, config, {"hip": 15, "knee": 5})
    limit = np.array([15.0 if a.startswith("hip") else 5.0 for a in capped.actuators])
    assert np.all(np.abs(capped.device_torques) <= limit + 1e-6)
    assert capped.active_caps.any()
    at_cap = np.abs(capped.device_torques) > limit - 1e-4
    assert np.array_equal(at_cap, capped.active_caps)


def test_activation_dynamics_bounds_and_cost():
    trial = leg_trial(n=40)
    so = solve(trial, "none")
    cmc = solve(trial, "none", activation_dynamics=True, tau_act=0.05, tau_deact=0.2)
    a, dt = cmc.activations, np.diff(trial.time)[:, None]
    assert np.all(a[1:] <= 1 - (1 - a[:-1]) * np.exp(-dt / 0.05) + 1e-7)
    assert np.all(a[1:] >= a[:-1] * np.exp(-dt / 0.2) - 1e-7)
    assert cmc.objective > so.objective * 1.001            # the bounds bind here
    assert np.max(np.abs(cmc.residual)) < 1e-8
    # the per-frame solution violates them (else the test says nothing)
    s = so.activations
    assert np.any(s[:-1] * np.exp(-dt / 0.2) - s[1:] > 1e-3)
    # very fast dynamics: the bounds are slack and the solution is static optimisation
    with pytest.warns(OptionWarning) as odd:            # far faster than any muscle
        fast = solve(trial, "none", activation_dynamics=True, tau_act=1e-6, tau_deact=1e-6)
    assert {str(w.message).split(":")[0] for w in odd} == {"solve(), solver.tau_act",
                                                           "solve(), solver.tau_deact"}
    assert np.max(np.abs(fast.activations - so.activations)) < 1e-5


def test_reserve_flag():
    assert not solve(leg_trial(), "none").leans_on_reserves
    weak = solve(leg_trial(scale_moments=4.0), "none")
    assert weak.leans_on_reserves and "knee_angle_r" in weak.flagged_coordinates
    k = weak.coordinates.index("knee_angle_r")
    flagged = weak.reserve_flags[:, k]
    peak = np.max(np.abs(leg_trial(scale_moments=4.0).moments[:, k]))
    assert np.all(np.abs(weak.reserves[flagged, k]) > max(1.0, 0.05 * peak))


def test_bad_input_messages():
    trial = leg_trial()
    with pytest.raises(InputError, match=r"config: is 'tri'; expected one of 'none', 'mono', 'bi'"):
        solve(trial, "tri")
    with pytest.raises(InputError, match=r"caps\['ankle'\]: unknown joint"):
        solve(trial, "mono", {"ankle": 10})
    with pytest.raises(InputError, match=r"caps\['hip'\]: is -5; expected a non-negative"):
        solve(trial, "bi", {"hip": -5})
    with pytest.raises(InputError, match=r"caps: given with config='none'"):
        solve(trial, "none", {"hip": 10})
    with pytest.raises(InputError, match=r"solve\(\), solver.path: is 'ipopt'; expected one of "
                                         r"'clarabel', 'newton', 'cvxpy'"):
        solve(trial, "mono", path="ipopt")
    with pytest.raises(InputError, match=r"solver.w_exoo: unknown solver option; did you mean "
                                         r"'w_exo'\?"):
        solve(trial, "mono", w_exoo=10)
    trial.metadata.pop("knee_flexion_sign")
    with pytest.raises(InputError, match=r"synthetic\(knee_sign=1\), metadata 'knee_flexion_sign'"):
        solve(trial, "bi")
    no_knee = leg_trial()
    no_knee.coordinates[4] = "knee_r_angle"
    with pytest.raises(InputError, match=r"coordinate 'knee_angle_l': not in this trial"):
        solve(no_knee, "mono")


def test_infeasible_without_reserves_names_frame_and_coordinate():
    trial = leg_trial(scale_moments=4.0)
    with pytest.raises(SolverError, match=r"infeasible without reserves.*at frame \d+ "
                                          r"\(t = [0-9.]+ s\) coordinate '(hip|knee)_"):
        solve(trial, "none", reserves=False)
    # feasible without reserves: the multipliers come from the solver
    ok = solve(leg_trial(scale_moments=0.5), "none", reserves=False)
    assert np.all(ok.reserves[:, 1:] == 0) and ok.solver["kkt"]["stationarity_a"] < 1e-5


# -- committed bundles --------------------------------------------------------------------
def _bundles(pattern):
    from paretoexo.config import subjects_dir

    return sorted(subjects_dir().glob(f"*/{pattern}"))


# gait2392 bundles: their rigid-tendon passive forces are far beyond what the model's
# muscles can balance (rect_fem fibre at 1.85 optimal lengths, 330 N m passive hip
# moment), so the default solution lives on reserves; compared here without passive force.
# The rigid-tendon QP's own identities (compliant tendons: tests/test_tendon.py).
RIGID = {"tendon": "rigid"}
BUNDLE_CASES = [(p, RIGID) for p in _bundles("gait10dof18musc_*.npz")] \
    + [(p, {"passive": False, **RIGID}) for p in _bundles("gait2392_*_r1.npz")] \
    + [(p, RIGID) for p in _bundles("rajagopal*_r1.npz")]


@pytest.mark.slow
@pytest.mark.parametrize("path,options", BUNDLE_CASES,
                         ids=[f"{p.parent.name}/{p.stem}" for p, _ in BUNDLE_CASES])
def test_solver_paths_agree_on_bundles(path, options):
    trial = Trial.load(path)
    for config, caps in [("none", None), ("mono", {"hip": 30, "knee": 20}),
                         ("bi", {"hip": 20, "knee": 30}), ("bi", None)]:
        ref = solve(trial, config, caps, path="cvxpy", **options)
        for fast_path in ("newton", "clarabel"):
            fast = solve(trial, config, caps, path=fast_path, **options)
            assert fast.solver["path"] == fast_path
            assert abs(fast.objective - ref.objective) <= 1e-6 * ref.objective, config
            assert np.max(np.abs(fast.activations - ref.activations)) < 1e-4, config
            assert np.max(np.abs(fast.residual)) < 1e-6
            gap_a, gap_u = _kkt_projection_gap(trial, fast)
            assert gap_a < 1e-6 and gap_u < 1e-9


@pytest.mark.parametrize("path", _bundles("gait10dof18musc_*_r1.npz") + _bundles("rajagopal*_r1.npz"))
def test_device_acts_on_bundle(path):
    trial = Trial.load(path)
    none = solve(trial, "none", **RIGID)
    if "gait10dof" in path.name:
        assert not none.leans_on_reserves
    for config in ("mono", "bi"):
        zero = solve(trial, config, {"hip": 0, "knee": 0}, **RIGID)
        assert np.max(np.abs(zero.activations - none.activations)) < 1e-7
        ideal = solve(trial, config, **RIGID)
        assert ideal.objective_terms["muscles"].sum() < none.objective_terms["muscles"].sum()
        values = [solve(trial, config, {"hip": c, "knee": c}, **RIGID).objective
                  for c in (10, 30, 60)]
        assert none.objective >= values[0] >= values[1] >= values[2] >= ideal.objective
    mono = solve(trial, "mono", device_cost="joint", **RIGID)
    bi = solve(trial, "bi", device_cost="joint", **RIGID)
    assert np.max(np.abs(mono.activations - bi.activations)) < 1e-5
    assert np.max(np.abs(mono.device_joint_torques - bi.device_joint_torques)) < 1e-5


def _generalized_force_of_torque(model_path, body_a, body_b):
    """Generalized forces OpenSim computes for a TorqueActuator of 1 N m about the ground
    z axis on ``body_a`` (reaction on ``body_b``), at the default pose: the difference of
    two InverseDynamicsSolver solves, keyed by coordinate name."""
    import opensim as osim

    model = osim.Model(str(model_path))
    for i in range(model.getForceSet().getSize()):
        model.getForceSet().get(i).set_appliesForce(False)
    probe = osim.TorqueActuator(model.getBodySet().get(body_a), model.getBodySet().get(body_b),
                                osim.Vec3(0, 0, 1), True)
    probe.setName("probe")
    probe.setOptimalForce(1.0)
    model.addForce(probe)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    index = {}
    for j in range(coords.getSize()):       # mobility index of each coordinate
        before = np.array([state.getU().get(i) for i in range(state.getNU())])
        coords.get(j).setSpeedValue(state, 1.0)
        after = np.array([state.getU().get(i) for i in range(state.getNU())])
        coords.get(j).setSpeedValue(state, 0.0)
        index[coords.get(j).getName()] = int(np.argmax(np.abs(after - before)))
    probe.overrideActuation(state, True)
    solver = osim.InverseDynamicsSolver(model)
    udot = osim.Vector(state.getNU(), 0.0)
    taus = []
    for value in (0.0, 1.0):
        probe.setOverrideActuation(state, value)
        tau = solver.solve(state, udot)
        taus.append(np.array([tau.get(i) for i in range(tau.size())]))
    applied = taus[0] - taus[1]          # ID residual falls by what the actuator supplies
    return {name: float(applied[i]) for name, i in index.items()}


@pytest.mark.parametrize("model,sign", [
    ("Pipelines/Gait10dof18musc/OutputReference/subject01.osim", -1),
    ("Models/Rajagopal/Rajagopal2016.osim", +1)])
def test_device_map_matches_opensim_torque_actuators(raw_data, in_tmp, model, sign):
    """The paper's actuators as OpenSim TorqueActuators (Fig. 1): bi knee = torque on the
    tibia from the trunk/pelvis, mono knee = tibia from femur, hip = femur from pelvis, all
    about the common mediolateral (ground z) axis. OpenSim's generalized forces must have
    the signs of our map columns; the Rajagopal walker knee couples its secondary
    rotations to knee_angle, so its ratio is 1.02 rather than 1 at the default pose."""
    trial = leg_trial(knee_sign=sign)
    bi, mono = build_device(trial, "bi"), build_device(trial, "mono")
    hip, knee = trial.coordinate_index("hip_flexion_r"), trial.coordinate_index("knee_angle_r")
    path = raw_data / model
    for side_body, column in [(("tibia_r", "pelvis"), bi.map[:, bi.actuators.index("knee_r")]),
                              (("femur_r", "pelvis"), bi.map[:, bi.actuators.index("hip_r")])]:
        q = _generalized_force_of_torque(path, *side_body)
        assert q["hip_flexion_r"] == pytest.approx(column[hip], abs=1e-9)
        assert q["knee_angle_r"] == pytest.approx(column[knee], rel=0.05, abs=1e-9)
        others = [v for k, v in q.items() if k not in ("hip_flexion_r", "knee_angle_r")]
        assert np.max(np.abs(others)) < 1e-9
    # mono knee: a knee-flexion torque is a -z torque on the tibia relative to the femur
    q = _generalized_force_of_torque(path, "tibia_r", "femur_r")
    flexion_column = mono.map[:, mono.actuators.index("knee_r")]
    assert -q["knee_angle_r"] == pytest.approx(flexion_column[knee], rel=0.05)
    assert abs(q["hip_flexion_r"]) < 1e-9


def _compare_module():
    from paretoexo.validation import static_optimization

    return static_optimization


@pytest.mark.slow
@pytest.mark.parametrize("path", _bundles("gait10dof18musc_walk_r1.npz"))
def test_unassisted_agrees_with_opensim_static_optimization(raw_data, in_tmp, path):
    """OpenSim's AnalyzeTool + StaticOptimization (use_muscle_physiology, exponent 2) on the
    model, motion, loads and filter the bundle came from, with 1 N m reserves: like with
    like our QP has no passive force (SO overrides the whole tension with a Fcap)."""
    trial = Trial.load(path)
    res = _compare_module().compare(trial, in_tmp)
    assert res["time_gap_s"] < 1e-5
    assert res["median_rms"] <= 0.02 and res["max_rms"] <= 0.05, res["outside_0.02"]
    # and the passive forces are the one thing that separates our default from SO
    assert res["median_rms_with_passive"] > res["median_rms"]


from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=15, deadline=None)
@given(scale=st.floats(0.05, 6.0), hip=st.one_of(st.none(), st.floats(0.0, 80.0)),
       knee=st.one_of(st.none(), st.floats(0.0, 80.0)), config=st.sampled_from(["mono", "bi"]),
       knee_sign=st.sampled_from([1, -1]), seed=st.integers(0, 1000))
def test_newton_and_stacked_qp_agree_on_random_trials(scale, hip, knee, config, knee_sign, seed):
    """The vectorised dual Newton and the stacked interior-point QP reach the same optimum
    on perturbed trials (weak to strong moments, any caps, either knee convention)."""
    trial = leg_trial(knee_sign=knee_sign, n=12, scale_moments=scale)
    rng = np.random.default_rng(seed)
    trial.moments[:, 1:] += rng.normal(scale=10.0, size=trial.moments[:, 1:].shape)
    caps = {"hip": hip, "knee": knee}
    newton = solve(trial, config, caps, path="newton")
    stacked = solve(trial, config, caps, path="clarabel", polish=False)
    assert newton.solver["path"] == "newton"
    assert newton.objective == pytest.approx(stacked.objective, rel=1e-6, abs=1e-9)
    # the raw interior point is ~1e-4 accurate at degenerate bounds (no polish here)
    assert np.max(np.abs(newton.activations - stacked.activations)) < 1e-3
    gap_a, gap_u = _kkt_projection_gap(trial, newton)
    assert gap_a < 1e-9 and gap_u < 1e-12
