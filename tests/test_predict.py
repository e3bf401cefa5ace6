"""Predictive squat-to-stand with OpenSim Moco (paretoexo.predict) on the Moco squat-to-stand
example model (3 DOF, 9 muscles, pelvis welded), on a coarse mesh.

References are independent of the code under test: the task's own boundary conditions
(the end pose), the bounds set on the CoordinateActuators (OpenSim's control bounds),
and optimality itself: the unassisted problem is the assisted one with the device held
at 0, so the assisted optimum's muscle effort cannot be above it (up to IPOPT's
convergence tolerance on the objective).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from paretoexo.errors import InputError

CONFIG = "studies/predict_squat.toml"
CAP = 30.0      # N m, every device joint
#: The front reports reductions to 0.1 % of the unassisted solve: two solves of one
#: problem agree when they agree to that (IPOPT's tolerance bounds its optimality
#: conditions, not the objective).
REPORTED = 1e-3


#: The tests solve the small task on a coarse mesh, within CI time; the study runs the
#: config's (its motions are resolved there, the report's mesh study).
COARSE_MESH = 10


@pytest.fixture(scope="module")
def config(raw_data):
    from dataclasses import replace

    from paretoexo.predict.sweep import load_config

    config = load_config(CONFIG, "squat3dof", data_root=raw_data)
    return replace(config, settings=replace(config.settings, num_mesh_intervals=COARSE_MESH))


@pytest.fixture(scope="module")
def swept(config, tmp_path_factory):
    """The sweep of the config's small task with one bound, CAP: the unassisted solve, then
    the assisted one warm-started from it; the front CSV and the tracking comparison."""
    from dataclasses import replace

    from paretoexo.predict.command import run_predict

    out = tmp_path_factory.mktemp("predict")
    summary = run_predict(replace(config, caps=[CAP], compare_tracking=True), out,
                          log=lambda *a, **k: None)
    return out, summary


@pytest.fixture(scope="module")
def solved(config, swept):
    from paretoexo.predict.sweep import load_result

    out, summary = swept
    base, assisted = (load_result(out / "cache" / f"{row['cache_key']}.npz")
                      for row in summary["rows"])
    return config.task, base, assisted


def test_both_solves_converge_and_reach_the_end_pose(solved):
    task, base, assisted = solved
    for r in (base, assisted):
        assert r.success, (r.status, r.iterations)
        # the end pose is an equality bound of the NLP: met within the constraint tolerance
        assert r.pose_error(task, "final") < 1e-3
        assert r.pose_error(task, "initial") < 1e-3
        assert np.allclose(r.qdot[[0, -1]], 0.0, atol=1e-3)


def test_device_torque_is_within_its_bounds_and_used(solved):
    task, _, assisted = solved
    assert assisted.actuators == ["hip_r", "knee_r", "ankle_r"]
    tau = assisted.device_torque
    assert np.max(np.abs(tau)) <= CAP * (1 + 1e-6)
    assert np.max(np.abs(tau)) > 1.0            # the device does work, N m
    assert assisted.positive_power_W_per_kg > 0


def test_assistance_lowers_muscle_effort(solved):
    _, base, assisted = solved
    assert assisted.muscle_effort < base.muscle_effort
    assert base.device_torque.shape[1] == 0 and base.positive_power_W_per_kg == 0.0


def test_bad_bounds_are_clear_errors(config):
    from paretoexo.predict.problem import device_caps

    with pytest.raises(InputError, match="caps.hip"):
        device_caps(config.task, {"hip": -5.0})
    with pytest.raises(InputError, match="caps.hip"):
        device_caps(config.task, {"hip": float("nan")})
    with pytest.raises(InputError, match="not a device joint"):
        device_caps(config.task, {"shoulder": 10.0})


def test_config_errors_name_the_field(tmp_path, raw_data):
    from paretoexo.predict.sweep import load_config

    text = open(CONFIG).read()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('caps_Nm = ["inf", 60, 30, 15, 0]', 'caps_Nm = [30, -1]'))
    with pytest.raises(InputError, match=r"predict.caps_Nm\[1\]"):
        load_config(bad, data_root=raw_data)
    bad.write_text(text.replace("knee_angle_r = [-114.6, 0.0]", "knee_angle_r = [0.0, -114.6]"))
    with pytest.raises(InputError, match="lower < upper"):
        load_config(bad, data_root=raw_data)
    bad.write_text(text.replace("ankle_angle_r = -28.65", "ankle_angle_r = -60"))
    with pytest.raises(InputError, match="outside bounds"):
        load_config(bad, data_root=raw_data)
    assert "free_rest_helper = true" in text
    bad.write_text(text.replace("free_rest_helper = true", 'free_rest_helper = "yes"'))
    with pytest.raises(InputError, match=r"task\.squat2d\.solver\.free_rest_helper: .*true "
                       "or false"):
        load_config(bad, "squat2d", data_root=raw_data)
    bad.write_text(text.replace("max_iterations = 150", "max_iterations = 0"))
    with pytest.raises(InputError, match=r"task\.squat2d\.solver\.stage\.max_iterations"):
        load_config(bad, "squat2d", data_root=raw_data)


def test_front_marks_follow_non_dominance():
    """Hand-made rows: the front is the set no other row beats in both objectives."""
    from paretoexo.sweep.pareto import non_dominated

    reduction = [0.0, 10.0, 8.0, math.nan]
    power = [0.0, 0.5, 0.6, 0.1]
    assert list(non_dominated(reduction, power)) == [True, True, False, False]


def test_front_is_among_converged_resolved_motions():
    """Hand-made rows: the front marks the non-dominated rows among those that converged
    and are resolved; a better row that is not resolved or did not converge is left out
    (with it, the 50 % row would be dominated), and an unresolved unassisted row leaves
    no front at all."""
    from paretoexo.predict.sweep import mark_front

    def row(config, reduction, power, success=True, resolved=True):
        return {"config": config, "success": success, "resolved": resolved,
                "effort_reduction_pct": reduction, "metabolic_reduction_pct": reduction,
                "positive_power_W_per_kg": power}

    rows = [row("none", 0.0, 0.0), row("hip+knee", 50.0, 1.0),
            row("hip+knee", 60.0, 0.9, resolved=False), row("hip+knee", 70.0, 0.5, False)]
    marked = mark_front(rows)
    assert [r["on_front_effort"] for r in marked] == [True, True, False, False]
    assert [r["on_front_metabolic"] for r in marked] == [True, True, False, False]
    rows[0]["resolved"] = False
    assert not any(r["on_front_effort"] for r in mark_front(rows))


def test_front_csv_and_cache(swept, config):
    """The CSV has one row per solve with the Pareto-row columns; a second run reads every
    solve from the cache and writes the same rows."""
    import csv
    from dataclasses import replace

    from paretoexo.predict.command import run_predict

    out, summary = swept
    rows = list(csv.DictReader(open(out / "predict_front.csv")))
    assert [r["label"] for r in rows] == ["unassisted", f"hip{CAP:g}_knee{CAP:g}_ankle{CAP:g}"]
    assert rows[1]["hip_cap_Nm"] == f"{CAP:g}" and rows[0]["hip_cap_Nm"] == ""
    # on the tests' coarse mesh the motions meet the dynamics only at their collocation
    # points (the residual guideline's worst ratio 2.3 and 6.6 here, 0.02 and 0.42 on the
    # study's 80 intervals): not resolved, so not on the front
    assert [r["resolved"] for r in rows] == ["False", "False"]
    assert all(float(r["spline_residual_guideline_ratio"]) > 1 for r in rows)
    assert [r["on_front_effort"] for r in rows] == ["False", "False"]
    assert float(rows[1]["effort_reduction_pct"]) > 0
    again = run_predict(replace(config, caps=[CAP], compare_tracking=False), out,
                        log=lambda *a, **k: None)
    assert all(r["cached"] for r in again["rows"])
    keep = ("muscle_effort", "metabolic_W_per_kg", "positive_power_W_per_kg", "cache_key")
    assert [{k: r[k] for k in keep} for r in again["rows"]] == \
        [{k: r[k] for k in keep} for r in summary["rows"]]


def test_refinement_resolves_the_motion_further(swept, config, tmp_path):
    """One round of mesh refinement on the tests' coarse unassisted solve (its guideline
    ratio above 1, :func:`test_front_csv_and_cache`): the intervals where the spline
    residual exceeds the guideline are split and the solve repeated from the coarse
    solution; it converges on the finer mesh to a motion closer to the model's dynamics
    (a smaller worst ratio, OpenSim's forward dynamics on the new solution)."""
    from dataclasses import replace

    from paretoexo.predict.residuals import multibody_residuals
    from paretoexo.predict.sweep import mesh_columns, refined_solve, write_model

    out, summary = swept
    coarse = summary["rows"][0]
    caps = {j: 0.0 for j in config.task.joints}
    settings = replace(config.settings, refine_rounds=1)
    result, key, _, _, refined = refined_solve(config.task, caps, settings, out / "cache",
                                               tmp_path / "unassisted", None, "linear",
                                               log=lambda *a, **k: None)
    assert key != coarse["cache_key"] and result.success and result.warm_started
    assert refined.num_mesh_intervals > COARSE_MESH == len(np.diff(config.settings
                                                                   .mesh_points()))
    columns = mesh_columns(config.task, result.options)
    assert columns["mesh_intervals"] == refined.num_mesh_intervals
    assert columns["shortest_interval_s"] < config.task.duration / COARSE_MESH
    model = write_model(config.task, caps, tmp_path / "model.osim")
    ratio = multibody_residuals(model, out / "cache" / f"{key}.sto", "speeds") \
        .guideline_ratio()[0]
    assert ratio < coarse["spline_residual_guideline_ratio"]


def test_tracking_comparison_is_reported(swept):
    """The per-frame QP ran on each predicted motion: its activations are a feasible,
    bounded solution of the same task, and the differences to Moco are numbers."""
    _, summary = swept
    assert len(summary["tracking"]) == 2
    for t in summary["tracking"]:
        assert 0 <= t["activation_rms_difference"] <= 1
        assert math.isfinite(t["metabolic_difference_W_per_kg"])
    # one-leg device: the QP takes Moco's device torques as given
    assert summary["tracking"][1]["prescribed_from_moco"] == ["hip_r", "knee_r", "ankle_r"]


def test_residuals_of_the_solutions_meet_ipopts_tolerance(swept, config):
    """OpenSim's forward dynamics at each converged solution's states and controls leaves
    residual generalized forces M (udot_solution - udot_model) within IPOPT's constraint
    tolerance (N m)."""
    _, summary = swept
    tolerance = config.settings.constraint_tolerance
    for row in summary["rows"]:
        assert row["success"]
        assert row["largest_residual_moment_Nm"] <= tolerance, row["label"]
        assert row["largest_residual_force_N"] == 0.0          # welded pelvis: no translation


def test_residual_moves_by_the_actuator_force(squat2d, raw_data, tmp_path):
    """On the 2D model (no kinematic constraints) with the device, at the grounded guess: a
    device control raised by du at one mesh point moves that point's residual on that
    coordinate by exactly -du tau_ref (hand computation: the actuator's generalized force
    is u tau_ref, and M (udot_model' - udot_model) is that force) and no other residual."""
    import opensim as osim

    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.residuals import multibody_residuals
    from paretoexo.predict.solve import initial_guess, task_study
    from paretoexo.predict.sweep import load_config

    settings = load_config(CONFIG, "squat2d", data_root=raw_data).settings
    caps = device_caps(squat2d, {j: 50.0 for j in squat2d.joints})
    model, _, _, study, solver, _ = task_study(squat2d, caps, settings, tmp_path / "s")
    assert model.getConstraintSet().getSize() == 0
    model_file = tmp_path / "model.osim"
    model.printToXML(str(model_file))
    guess = initial_guess(squat2d, model, solver, settings)   # the solver lives in study
    base = multibody_residuals(model_file, guess)
    control = next(n for n in guess.getControlNames() if n.endswith("exo_knee_l"))
    values = np.asarray(guess.getControlMat(control), float).ravel()
    point, du = 7, 0.1
    values[point] += du
    guess.setControl(control, osim.Vector(values.tolist()))
    moved = multibody_residuals(model_file, guess)
    change = moved.residual - base.residual
    knee = base.coordinates.index("knee_angle_l")
    assert change[point, knee] == pytest.approx(-du * squat2d.torque_reference, rel=1e-9)
    change[point, knee] = 0.0
    assert np.max(np.abs(change)) < 1e-9 * squat2d.torque_reference
    # the net generalized force (actuators off, at the model's accelerations) is the
    # actuators' own: it rises by du tau_ref on that coordinate at that point, nowhere else
    net = moved.net - base.net
    assert net[point, knee] == pytest.approx(du * squat2d.torque_reference, rel=1e-9)
    net[point, knee] = 0.0
    assert np.max(np.abs(net)) < 1e-9 * squat2d.torque_reference
    # and it is the actuators' generalized force, computed the other way: each muscle's
    # tendon force times its moment arm about the knee, plus the device's u tau_ref
    check = osim.Model(str(model_file))
    state = check.initSystem()
    values = np.asarray(guess.getStatesTrajectoryMat(), float)[point]
    for name, value in zip(guess.getStateNames(), values):
        check.setStateVariableValue(state, name, float(value))
    controls = dict(zip(guess.getControlNames(),
                        np.asarray(guess.getControlsTrajectoryMat(), float)[point]))
    actuators = check.getActuators()
    check.realizeVelocity(state)
    paths = [actuators.get(k).getAbsolutePathString() for k in range(actuators.getSize())]
    check.setControls(state, osim.Vector([float(controls[p]) for p in paths]))
    check.realizeDynamics(state)
    coordinate = check.getCoordinateSet().get("knee_angle_l")
    muscles = check.getMuscles()
    expected = sum(muscles.get(k).computeMomentArm(state, coordinate)
                   * muscles.get(k).getTendonForce(state) for k in range(muscles.getSize()))
    expected += float(controls[control]) * squat2d.torque_reference
    assert abs(expected) > 1.0
    assert moved.net[point, knee] == pytest.approx(expected, rel=1e-6)


def test_explicit_mode_residual_uses_the_speeds_derivative(squat2d, raw_data, tmp_path):
    """Without acceleration variables (Moco's explicit mode) the residual takes the
    accelerations from a spline through the speeds. For speeds quadratic in time, u = b t +
    c t^2 (c differing per coordinate), the spline is exact, so the residual equals the
    implicit-mode residual of the same states and controls carrying the hand-computed
    accelerations udot = b + 2 c t."""
    from dataclasses import replace

    import opensim as osim

    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.residuals import multibody_residuals
    from paretoexo.predict.solve import initial_guess, task_study
    from paretoexo.predict.sweep import load_config

    def osim_vector(values):
        return osim.Vector([float(v) for v in values])

    settings = load_config(CONFIG, "squat2d", data_root=raw_data).settings
    caps = device_caps(squat2d, {j: 50.0 for j in squat2d.joints})
    guesses = {}
    for mode in ("explicit", "implicit"):
        s = replace(settings, multibody_dynamics_mode=mode)
        model, _, _, study, solver, _ = task_study(squat2d, caps, s, tmp_path / mode)
        guesses[mode] = initial_guess(squat2d, model, solver, s)
    model_file = tmp_path / "model.osim"
    model.printToXML(str(model_file))
    explicit, implicit = guesses["explicit"], guesses["implicit"]
    assert not list(explicit.getDerivativeNames())
    time = np.asarray(explicit.getTimeMat(), float).ravel()
    assert np.allclose(time, np.asarray(implicit.getTimeMat(), float).ravel())
    speeds = [n for n in explicit.getStateNames() if n.endswith("/speed")]
    for k, name in enumerate(speeds):
        b, c = 0.3 + 0.1 * k, -0.2 + 0.05 * k
        explicit.setState(name, osim_vector(b * time + c * time ** 2))
        implicit.setDerivative(name.replace("/speed", "/accel"), osim_vector(b + 2 * c * time))
    for name in explicit.getStateNames():
        implicit.setState(name, osim_vector(np.asarray(explicit.getStateMat(name)).ravel()))
    for name in explicit.getControlNames():
        implicit.setControl(name, osim_vector(np.asarray(explicit.getControlMat(name)).ravel()))
    spline = multibody_residuals(model_file, explicit)
    exact = multibody_residuals(model_file, implicit)
    assert spline.coordinates == exact.coordinates
    scale = np.max(np.abs(exact.residual))
    assert scale > 1.0
    assert np.max(np.abs(spline.residual - exact.residual)) < 1e-9 * scale
    # asked for the speeds' spline, the implicit trajectory's residual is the explicit one's,
    # even where its own accelerations are wrong
    accel = implicit.getDerivativeNames()[0]
    wrong = np.asarray(implicit.getDerivativeMat(accel), float).ravel() + 5.0
    implicit.setDerivative(accel, osim_vector(wrong))
    assert np.max(np.abs(multibody_residuals(model_file, implicit).residual
                         - spline.residual)) > 1e-3 * scale
    assert np.max(np.abs(multibody_residuals(model_file, implicit, "speeds").residual
                         - spline.residual)) < 1e-9 * scale


def test_residual_guideline_thresholds(squat2d):
    """The guideline's bounds (Hicks et al. 2015) by hand: 5 % of m g on the base's
    translations, 1 % of m g times the centre-of-mass height on its rotation, max(1 N m,
    5 % of the peak net moment) on a joint; the ratio is the worst |r| / bound."""
    from paretoexo.predict.residuals import Residuals

    r = Residuals(time=np.array([0.0, 1.0]), coordinates=["tilt", "ty", "knee", "toe"],
                  residual=np.array([[3.0, -20.0, 1.0, 0.5], [-1.0, 5.0, -6.0, 0.0]]),
                  translational=np.array([False, True, False, False]),
                  net=np.array([[0.0, 0.0, -80.0, 10.0], [0.0, 0.0, 40.0, -12.0]]),
                  floating=np.array([True, True, False, False]),
                  weight_N=600.0, com_height_m=0.9)
    assert r.thresholds() == pytest.approx([5.4, 30.0, 4.0, 1.0])
    ratio, where, at = r.guideline_ratio()
    assert (ratio, where, at) == (pytest.approx(1.5), "knee", 1.0)


def test_residual_weight_is_the_models_bodies(squat2d, raw_data, tmp_path):
    """m g of the residuals is the sum of the bodies' masses in the model file (its XML, not
    read through OpenSim) times the file's gravity; the device adds no mass."""
    import xml.etree.ElementTree as ET

    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.residuals import multibody_residuals
    from paretoexo.predict.solve import initial_guess, task_study
    from paretoexo.predict.sweep import load_config

    root = ET.parse(squat2d.model).getroot()
    mass = sum(float(b.findtext("mass")) for b in root.iter("Body"))
    element = root.find(".//gravity")                # absent: OpenSim's default, 9.80665
    gravity = (np.linalg.norm([float(v) for v in element.text.split()])
               if element is not None else 9.80665)
    settings = load_config(CONFIG, "squat2d", data_root=raw_data).settings
    caps = device_caps(squat2d, {j: 50.0 for j in squat2d.joints})
    model, _, _, study, solver, _ = task_study(squat2d, caps, settings, tmp_path / "s")
    model_file = tmp_path / "model.osim"
    model.printToXML(str(model_file))
    res = multibody_residuals(model_file, initial_guess(squat2d, model, solver, settings))
    assert res.weight_N == pytest.approx(mass * gravity, rel=1e-12)



@pytest.mark.parametrize("scheme", ["trapezoidal", "hermite-simpson", "legendre-gauss-3",
                                    "legendre-gauss-radau-3", "legendre-gauss-radau-5"])
def test_guess_grid_is_mocos(squat2d, raw_data, scheme, tmp_path):
    """The static guess has as many times as Moco's own grid for the transcription (the
    guess Moco's solver creates for the same mesh; the 2D model, without kinematic
    constraints, takes every scheme)."""
    from dataclasses import replace

    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.solve import task_study
    from paretoexo.predict.sweep import load_config

    settings = replace(load_config(CONFIG, "squat2d", data_root=raw_data).settings,
                       transcription=scheme, num_mesh_intervals=4)
    caps = device_caps(squat2d, {j: 0.0 for j in squat2d.joints})
    _, _, _, study, solver, _ = task_study(squat2d, caps, settings, tmp_path)
    assert settings.num_grid_points() == solver.createGuess().getNumTimes()


def test_refined_mesh_reaches_moco(squat2d, raw_data, tmp_path):
    """A non-uniform mesh (interval ends as fractions of the duration) is the mesh Moco
    solves on: the guess its solver creates has the transcription's grid over those
    intervals, the mesh points among its times (Radau: every third time)."""
    from dataclasses import replace

    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.solve import task_study
    from paretoexo.predict.sweep import load_config

    settings = replace(load_config(CONFIG, "squat2d", data_root=raw_data).settings,
                       transcription="legendre-gauss-radau-3").with_mesh((0.0, 0.1, 0.15, 1.0))
    caps = device_caps(squat2d, {j: 0.0 for j in squat2d.joints})
    _, _, _, study, solver, _ = task_study(squat2d, caps, settings, tmp_path)
    time = np.asarray(solver.createGuess().getTimeMat()).ravel()   # (study kept alive)
    assert len(time) == settings.num_grid_points() == 3 * 3 + 1
    np.testing.assert_allclose(time[::3], np.array([0.0, 0.1, 0.15, 1.0]) * squat2d.duration,
                               atol=1e-12)
    for bad in ((0.0, 0.5), (0.1, 1.0), (0.0, 0.6, 0.4, 1.0)):
        with pytest.raises(ValueError, match="mesh"):
            settings.with_mesh(bad if bad[-1] == 1.0 else bad + (0.9,))


def test_refined_mesh_splits_where_not_resolved():
    """By hand: on a 2 s task with interval ends (0, 0.25, 0.5, 1), i.e. (0, 0.5, 1, 2) s,
    grid times every 0.25 s, the worst guideline ratios per interval are 20, 3 (at its
    start, 0.5 s) and 1000, ends included; the first is split into ceil(20^(1/3)) + 1 = 4
    parts, the second into ceil(3^(1/3)) + 1 = 3, the third into the most parts (8); a
    mesh within the guideline everywhere is unchanged."""
    from paretoexo.predict.mesh import interval_errors, refined_mesh

    mesh = np.array([0.0, 0.25, 0.5, 1.0])
    time = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ratio = np.array([0.2, 20.0, 3.0, 0.9, 0.3, 1000.0, 0.1, 0.1, 0.1])
    errors = interval_errors(mesh, 2.0, time, ratio)
    np.testing.assert_array_equal(errors, [20.0, 3.0, 1000.0])
    refined = refined_mesh(mesh, errors)
    np.testing.assert_allclose(refined, np.concatenate(
        [np.arange(0.0, 0.25, 0.0625), 0.25 + np.arange(3) / 12, 0.5 + np.arange(9) / 16]))
    np.testing.assert_array_equal(refined_mesh(mesh, [1.0, 0.2, 0.99]), mesh)
    assert len(refined_mesh(mesh, [27.0, 0.0, 0.0])) == len(mesh) + 3   # 27^(1/3) = 3: 4 parts


@pytest.mark.parametrize("cap", [0.0, 30.0])
def test_rest_start_is_held_in_equilibrium(squat2d, tmp_path, cap):
    """The rest start's fixed initial activations and controls (static optimization,
    :func:`rest_equilibrium`) hold the body: OpenSim's forward dynamics at the rest state
    with them gives every coordinate an acceleration whose generalized force M udot is
    within 1e-3 N / N m of 0 (the equilibrium is solved to Clarabel's accuracy; body weight
    is 610 N), where the initial activations of a solve without it (0.012 at the soleus)
    let the ankles accelerate at 3300 rad/s^2. The problem's initial bounds are those
    values (Moco's own state and control info)."""
    import opensim as osim

    from paretoexo.predict.problem import build_model, build_study, device_caps
    from paretoexo.predict.rest import rest_equilibrium, rest_on_contacts, rest_state
    from paretoexo.predict.residuals import speed_index
    from paretoexo.predict.spec import SolverSettings

    caps = device_caps(squat2d, {j: cap for j in squat2d.joints})
    model, muscles, device = build_model(squat2d, caps, tmp_path)
    rest = rest_on_contacts(squat2d, model)
    held = rest_equilibrium(squat2d, model, rest)
    state = rest_state(squat2d, model, rest)
    forceset = model.getMuscles()
    for k in range(forceset.getSize()):
        m = forceset.get(k)
        m.setActivation(state, held[f"{m.getAbsolutePathString()}/activation"])
    actuators = model.getActuators()
    controls = osim.Vector(actuators.getSize(), 0.0)
    for k in range(actuators.getSize()):
        if osim.CoordinateActuator.safeDownCast(actuators.get(k)) is not None:
            controls.set(k, held[actuators.get(k).getAbsolutePathString()])
    model.realizeVelocity(state)
    model.setControls(state, controls)
    model.realizeAcceleration(state)
    cs = model.getCoordinateSet()
    udot = osim.Vector(state.getNU(), 0.0)
    for k in range(cs.getSize()):
        udot.set(speed_index(state, cs.get(k)), cs.get(k).getAccelerationValue(state))
    force = osim.Vector(state.getNU(), 0.0)
    model.getMatterSubsystem().multiplyByM(state, udot, force)
    assert max(abs(force.get(j)) for j in range(state.getNU())) < 1e-3
    exo = [v for path, v in held.items() if "/exo_" in path]
    assert len(exo) == (6 if cap else 0)
    assert all(abs(v) <= cap / squat2d.torque_reference + 1e-9 for v in exo)
    if not cap:
        assert 0.5 < held["/forceset/vasti_r/activation"] < 1.0   # the vasti hold the knees
    def initial_bounds(hold_rest):
        study, _ = build_study(squat2d, model, muscles, device,
                               SolverSettings(num_mesh_intervals=4), hold_rest=hold_rest)
        rep = study.getProblem().createRep()
        out = {}
        for path in held:   # (set, lower, upper), read while the rep lives
            bounds = (rep.getStateInfo(path) if path.endswith("/activation") else
                      rep.getControlInfo(path)).getInitialBounds()
            out[path] = (bounds.isSet(), bounds.getLower(), bounds.getUpper())
        return out

    for path, (_, lower, upper) in initial_bounds(True).items():
        assert lower == upper == pytest.approx(held[path], abs=1e-12)
    for is_set, _, _ in initial_bounds(False).values():   # a free-rest helper: none
        assert not is_set


@pytest.fixture(scope="module")
def squat2d(raw_data):
    from paretoexo.predict.sweep import load_config

    return load_config(CONFIG, "squat2d", data_root=raw_data).task


def _sphere_bottoms(osim, model, state):
    """(x of the centre, height of the lowest point) of every ContactSphere, in ground."""
    out = []
    geometry = model.getContactGeometrySet()
    for k in range(geometry.getSize()):
        sphere = osim.ContactSphere.safeDownCast(geometry.get(k))
        if sphere is not None:
            c = sphere.getFrame().findStationLocationInGround(state, sphere.get_location())
            out.append((c.get(0), c.get(1) - sphere.getRadius()))
    return out


def test_grounded_guess_stands_on_the_floor(squat2d, tmp_path):
    """The 2D model's grounded guess (built, not solved): at every time, at rest, OpenSim's
    foot-ground forces (SmoothSphereHalfSpaceForce, their sphere-side Y record) carry the
    body weight m g; the lowest sphere stays where it started (no sliding); the joints
    start and end at the task's poses; at the start, where the pelvis tilt is free, the
    centre of mass lies above the supporting sphere (static balance on a point)."""
    import opensim as osim

    from paretoexo.predict.problem import build_model, device_caps, grounded_path

    task = squat2d
    model, _, _ = build_model(task, device_caps(task, None), tmp_path)
    time = np.linspace(0.0, task.duration, 5)
    names, q = grounded_path(task, model, time, task.floating)
    cs = model.getCoordinateSet()
    weight = model.getTotalMass(model.initSystem()) * 9.80665
    lowest_x = []
    for i in range(len(time)):
        state = model.initSystem()
        for k, name in enumerate(names):
            cs.get(name).setValue(state, q[i, k], False)
            cs.get(name).setSpeedValue(state, 0.0)
        model.realizeDynamics(state)
        forces = model.getForceSet()
        lift = sum(forces.get(k).getRecordValues(state).get(1) for k in range(forces.getSize())
                   if forces.get(k).getConcreteClassName() == "SmoothSphereHalfSpaceForce")
        assert lift == pytest.approx(weight, rel=1e-6)
        spheres = _sphere_bottoms(osim, model, state)
        x, bottom = min(spheres, key=lambda s: s[1])
        assert bottom < 0                       # in the floor, as the contact needs
        lowest_x.append(x)
        if i == 0:
            assert model.calcMassCenterPosition(state).get(0) == pytest.approx(x, abs=1e-6)
    assert np.ptp(lowest_x) < 1e-9
    for which, row in (("initial", 0), ("final", -1)):
        pose = task.initial if which == "initial" else task.final
        for name, value in pose.items():
            if not isinstance(value, tuple) and name not in task.floating[1:]:
                assert q[row, names.index(name)] == pytest.approx(value, abs=1e-9)


def test_task_solver_settings_and_sweep_orders(config, squat2d, tmp_path, raw_data):
    """``[task.NAME.solver]`` overrides ``[solver]`` for that task only (the file's own
    numbers); the continuation order solves every bound from the largest down and the
    unassisted problem last, the rising order the unassisted problem first and then every
    bound from the smallest up; the order is not part of a solve's cache key."""
    import tomllib
    from dataclasses import replace

    from paretoexo.predict.sweep import cache_key, load_config, sweep_caps

    doc = tomllib.loads(open(CONFIG).read())
    assert load_config(CONFIG, "squat3dof", data_root=raw_data).settings.num_mesh_intervals \
        == doc["solver"]["num_mesh_intervals"]
    two_d = load_config(CONFIG, "squat2d", data_root=raw_data)
    assert two_d.settings.num_mesh_intervals == \
        doc["task"]["squat2d"]["solver"]["num_mesh_intervals"]
    assert two_d.settings.max_iterations == doc["solver"]["max_iterations"]
    labels = [next(iter(c.values())) for c in
              sweep_caps(squat2d, [0, 30, math.inf, 60], "continuation")]
    assert labels == [math.inf, 60, 30, 0.0]
    assert [next(iter(c.values())) for c in sweep_caps(squat2d, [30, 0, math.inf])] == \
        [0.0, math.inf, 30]
    assert [next(iter(c.values())) for c in
            sweep_caps(squat2d, [60, 0, math.inf, 30, 60], "rising")] == [0.0, 30, 60, math.inf]
    caps = {j: 30.0 for j in squat2d.joints}
    assert cache_key(replace(squat2d, sweep_order="rising"), caps, two_d.settings, "linear") \
        == cache_key(squat2d, caps, two_d.settings, "linear")
    bad = tmp_path / "bad.toml"
    bad.write_text(open(CONFIG).read().replace('guess = "grounded"', 'guess = "straight"'))
    with pytest.raises(InputError, match="task.squat2d.guess"):
        load_config(bad, "squat2d", data_root=raw_data)


def test_warm_start_reproduces_the_direct_solve(config, swept, tmp_path):
    """The unassisted problem warm-started from the assisted solution (states, controls
    and the implicit mode's accelerations copied) converges to the direct solve's optimum:
    the same objective and muscle effort to the precision the front reports (0.1 % of the
    unassisted solve, :data:`REPORTED`) and the same end pose."""
    import opensim as osim

    from paretoexo.predict.solve import solve_task
    from paretoexo.predict.sweep import load_result

    out, summary = swept
    base_key, assisted_key = (row["cache_key"] for row in summary["rows"])
    direct = load_result(out / "cache" / f"{base_key}.npz")
    previous = osim.MocoTrajectory(str(out / "cache" / f"{assisted_key}.sto"))
    warm, _ = solve_task(config.task, None, config.settings, tmp_path, previous)
    assert warm.success and warm.warm_started, (warm.status, warm.iterations)
    assert warm.objective == pytest.approx(direct.objective, rel=REPORTED)
    assert warm.muscle_effort == pytest.approx(direct.muscle_effort, rel=REPORTED)
    assert warm.pose_error(config.task, "final") < 1e-3


def test_staging_settings_are_read_and_checked(tmp_path, raw_data):
    """The 2D task's helper stages, IPOPT options and helper settings are the file's own
    values ("inf": a helper without reserves); a helper solve runs at the ``stage`` table's
    settings over the task's; a stage without a reserve weight, an IPOPT option that is not
    a number or a word and a bad helper setting are errors naming the field; the options
    reach ``ipopt.opt`` in the solve folder."""
    import tomllib

    from paretoexo.predict.solve import write_ipopt_options
    from paretoexo.predict.sweep import load_config

    doc = tomllib.loads(open(CONFIG).read())["task"]["squat2d"]["solver"]
    settings = load_config(CONFIG, "squat2d", data_root=raw_data).settings
    assert settings.stages == tuple((float(s["reserve_weight"]), s.get("tracking_weight", 0.0))
                                    for s in doc["stages"])
    assert dict(settings.ipopt_options) == doc["ipopt_options"]
    helper = settings.for_stage()
    assert helper.max_iterations == doc["stage"]["max_iterations"]
    assert helper.convergence_tolerance == doc["stage"]["convergence_tolerance"]
    assert dict(helper.ipopt_options) == doc["stage"]["ipopt_options"]
    assert helper.num_mesh_intervals == settings.num_mesh_intervals == doc["num_mesh_intervals"]
    shared = tomllib.loads(open(CONFIG).read())["solver"]
    assert settings.convergence_tolerance == doc.get("convergence_tolerance",
                                                     shared["convergence_tolerance"])
    write_ipopt_options(tmp_path, settings)
    lines = (tmp_path / "ipopt.opt").read_text().splitlines()
    assert sorted(lines) == sorted(f"{k} {v}" for k, v in doc["ipopt_options"].items())
    text = open(CONFIG).read()
    for old, new, field in (("{reserve_weight = 0.001,", "{", "solver.stages[0]"),
                            ('mu_strategy = "monotone"', "mu_strategy = [1]",
                             "solver.ipopt_options.mu_strategy"),
                            ("max_iterations = 150", "max_iterations = 0",
                             "solver.stage.max_iterations"),
                            ("max_iterations = 150", "stages = []", "solver.stage.stages")):
        bad = tmp_path / "bad.toml"
        bad.write_text(text.replace(old, new, 1))
        with pytest.raises(InputError, match=field.replace("[", r"\[").replace("]", r"\]")):
            load_config(bad, "squat2d", data_root=raw_data)


def test_helper_stage_leaves_the_optimum_unchanged(config, tmp_path):
    """A helper solve (reserves on every coordinate, tracking the static guess) before the
    unassisted solve changes only its start: the solve warm-started from the helper ends
    at an optimum of the task's own problem, so the task solved afresh from that solution
    (IPOPT from a small barrier) stays there: the same objective to the precision the
    front reports (:data:`REPORTED`; near an optimum the objective is flat and its parts,
    such as the muscle effort, move more within IPOPT's tolerance). Left with the helper's
    reserves (cheap at this weight) it would not be an optimum of the task without them.
    Not compared: the objectives reached from different starts. On this coarse mesh the
    task has several local optima, and which one the staged solve reaches moved with
    what the process had run before (0.413, 0.430 and 0.451 from the same inputs)."""
    import opensim as osim
    from dataclasses import replace

    from paretoexo.predict.solve import solve_task
    from paretoexo.predict.sweep import run_sweep

    staged = replace(config, caps=[0.0], settings=replace(
        config.settings, stages=((1e-3, 1.0),), reserves="all"))
    helpers = []
    solves = run_sweep(staged, tmp_path / "cache", tmp_path / "work",
                       log=lambda *a, **k: None, stages=helpers)
    assert [h[0] for h in helpers] == ["unassisted_stage1"]
    (caps, result, key, _), = solves
    assert result.success and result.warm_started, (result.status, result.iterations)
    start = osim.MocoTrajectory(str(tmp_path / "cache" / f"{key}.sto"))
    again, _ = solve_task(config.task, caps, replace(
        config.settings, ipopt_options=(("mu_init", 1e-6),)), tmp_path / "again", start)
    assert again.success, (again.status, again.iterations)
    assert again.objective == pytest.approx(result.objective, rel=REPORTED)


def test_helper_without_reserves_is_the_task_itself(squat2d, raw_data, tmp_path):
    """A helper stage with an unaffordable (infinite) reserve weight and no tracking is the
    task's own MocoStudy with its rest start free (``hold_rest=False``), goal for goal and
    actuator for actuator (the same XML), solved at the helpers' settings; a finite weight
    adds a reserve on every coordinate the task sets."""
    from paretoexo.predict.problem import device_caps
    from paretoexo.predict.solve import reserved_coordinates, task_study
    from paretoexo.predict.sweep import load_config

    settings = load_config(CONFIG, "squat2d", data_root=raw_data).settings
    caps = device_caps(squat2d, {j: 0.0 for j in squat2d.joints})

    def study_xml(stage, folder, hold_rest=True):
        model, _, _, study, _, used = task_study(squat2d, caps, settings, tmp_path / folder,
                                                 stage, hold_rest)
        path = tmp_path / f"{folder}.omoco"
        study.printToXML(str(path))
        names = [model.getActuators().get(k).getName()
                 for k in range(model.getActuators().getSize())]
        return path.read_text(), names, used

    task_xml, task_names, task_settings = study_xml(None, "task", hold_rest=False)
    helper_xml, helper_names, helper_settings = study_xml((math.inf, 0.0), "helper")
    assert helper_names == task_names and not any(n.startswith("reserve_") for n in task_names)
    assert helper_settings == settings.for_stage() and task_settings == settings
    solver_lines = ("optim_", "<solver", "scale_variables_using_bounds")   # the settings
    strip = lambda xml: "\n".join(line for line in xml.splitlines()  # noqa: E731
                                  if not any(s in line for s in solver_lines))
    assert strip(helper_xml) == strip(task_xml)
    _, reserve_names, _ = study_xml((1.0, 0.0), "reserves")
    assert sorted(n for n in reserve_names if n.startswith("reserve_")) == \
        sorted(f"reserve_{c}" for c in reserved_coordinates(squat2d, settings))


def test_rest_start_is_static_equilibrium_on_the_contacts(squat2d, tmp_path):
    """``initial_base = "at-rest"``: in the initial pose, at rest, with the base at the
    tilt and height of :func:`rest_on_contacts` and the joints locked, OpenSim's forward
    dynamics leaves the base unaccelerated (contacts and gravity in balance); 1 mm higher
    it falls. The MocoProblem's initial values are these."""
    from dataclasses import replace

    from paretoexo.predict.problem import build_model, device_caps
    from paretoexo.predict.rest import coordinate_paths, rest_on_contacts
    from paretoexo.predict.solve import task_study
    from paretoexo.predict.spec import SolverSettings

    task = replace(squat2d, initial_base="at-rest")
    model, _, _ = build_model(task, device_caps(task, None), tmp_path)
    rest = rest_on_contacts(task, model)
    tilt, _, height = task.floating
    cs = model.getCoordinateSet()

    def base_accelerations(lift=0.0):
        state = model.initSystem()
        for k in range(cs.getSize()):
            c = cs.get(k)
            value = rest.get(c.getName(), task.initial.get(c.getName(), c.getValue(state)))
            c.setValue(state, float(value) + (lift if c.getName() == height else 0.0), False)
            c.setSpeedValue(state, 0.0)
            if c.getName() not in task.floating:
                c.setLocked(state, True)
        model.realizeAcceleration(state)
        return [cs.get(n).getAccelerationValue(state) for n in task.floating]

    assert np.abs(base_accelerations()) == pytest.approx(0.0, abs=1e-4)   # m/s^2, rad/s^2
    assert base_accelerations(0.001)[2] < -0.5       # released 1 mm up: falls
    _, _, _, study, _, _ = task_study(task, device_caps(task, None),
                                      SolverSettings(num_mesh_intervals=4), tmp_path / "study")
    phase = study.getProblem().getPhase(0)
    paths = coordinate_paths(model)
    for name, value in rest.items():
        bounds = phase.getStateInfo(f"{paths[name]}/value").getInitialBounds()
        assert bounds.getLower() == bounds.getUpper() == pytest.approx(value, abs=1e-12)


def test_rest_start_errors_name_the_field(squat2d, tmp_path, raw_data):
    from dataclasses import replace

    from paretoexo.predict.problem import build_model, device_caps
    from paretoexo.predict.rest import rest_on_contacts
    from paretoexo.predict.spec import task_from

    doc = {"name": "squat2d", "model": str(squat2d.model), "pelvis": "welded",
           "duration": 2.0, "joints": ["hip"], "sides": ["r"], "initial_base": "at-rest",
           "initial": {"hip_flexion_r": 80.0}, "final": {"hip_flexion_r": 0.0}}
    with pytest.raises(InputError, match="initial_base.*free pelvis"):
        task_from("squat.toml", doc, raw_data)
    fixed = replace(squat2d, initial_base="at-rest",
                    initial=dict(squat2d.initial, pelvis_ty=0.8))
    model, _, _ = build_model(fixed, device_caps(fixed, None), tmp_path)
    with pytest.raises(InputError, match=r"initial\.pelvis_ty.*is fixed"):
        rest_on_contacts(fixed, model)


def test_planted_spheres_are_bounded_at_their_initial_position(squat2d, tmp_path, raw_data):
    """``planted``: the MocoProblem holds each named contact sphere's centre (ground x,
    evaluated by Moco's own constraint at the initial state) within ``planted_slip`` of
    where OpenSim puts that sphere at the rest start, and its height at most the sphere's
    radius (from the model file) plus ``planted_slip`` above the floor; unknown spheres and
    a free initial base are clear errors."""
    import opensim as osim
    from dataclasses import replace

    from paretoexo.predict.problem import build_model, device_caps
    from paretoexo.predict.rest import pose_at, rest_on_contacts
    from paretoexo.predict.solve import task_study
    from paretoexo.predict.spec import SolverSettings, task_from

    task = replace(squat2d, planted=("front_r", "heel_l"), planted_slip=0.004)
    model, _, _, study, _, _ = task_study(task, device_caps(task, None),
                                          SolverSettings(num_mesh_intervals=4), tmp_path)
    rest = rest_on_contacts(task, model)
    rep = study.getProblem().createRep()
    state = rep.getModelBase().initSystem()
    cs = rep.getModelBase().getCoordinateSet()
    for k in range(cs.getSize()):
        c = cs.get(k)
        c.setValue(state, float(rest.get(c.getName(), pose_at(task, c.getName(), "initial",
                                                              c.getValue(state)))), False)
    spheres = rep.getModelBase().getContactGeometrySet()
    phase = study.getProblem().getPhase(0)
    forward = cs.get(task.floating[1])

    up = cs.get(task.floating[2])

    def moco_value(name, shift, coordinate=forward, constraint="planted"):
        """Moco's constraint value (the planted station's x less the lower bound, or its
        height for the floor's) with the base moved by ``shift`` along ``coordinate``."""
        base = coordinate.getValue(state)
        coordinate.setValue(state, base + shift, False)
        rep.getModelBase().realizeVelocity(state)
        path = rep.getPathConstraint(f"{constraint}_{name}")
        errors = osim.Vector(path.getConstraintInfo().getNumEquations(), 0.0)
        path.calcPathConstraintErrors(state, errors)
        coordinate.setValue(state, base, False)
        rep.getModelBase().realizePosition(state)
        return errors.get(0)

    rep.getModelBase().realizePosition(state)
    import xml.etree.ElementTree as ET

    radius = {e.get("name"): float(e.findtext("radius"))
              for e in ET.parse(squat2d.model).getroot().iter("ContactSphere")}
    for name in task.planted:
        sphere = osim.ContactSphere.safeDownCast(spheres.get(name))
        x0 = sphere.getFrame().findStationLocationInGround(state, sphere.get_location()).get(0)
        assert moco_value(name, 0.0) == pytest.approx(0.004, abs=1e-12)
        assert moco_value(name, 0.03) == pytest.approx(0.034, abs=1e-12)   # a slide of 3 cm
        bound = osim.MocoOutputBoundConstraint.safeDownCast(phase.getPathConstraint(
            f"planted_{name}"))
        zero = osim.Vector(1, 0.0)
        assert bound.getLowerBound().calcValue(zero) == pytest.approx(x0 - 0.004, abs=1e-12)
        assert bound.getUpperBound().calcValue(zero) == pytest.approx(x0 + 0.004, abs=1e-12)
        # on the floor: the centre's height at most the radius (the model file's) + slip;
        # Moco's value is the height less that bound (positive: lifted off)
        y0 = sphere.getFrame().findStationLocationInGround(state, sphere.get_location()).get(1)
        above = y0 - radius[name] - 0.004
        assert moco_value(name, 0.0, up, "on_floor") == pytest.approx(above, abs=1e-12)
        assert moco_value(name, 0.05, up, "on_floor") == pytest.approx(above + 0.05, abs=1e-12)
        floor = osim.MocoOutputBoundConstraint.safeDownCast(phase.getPathConstraint(
            f"on_floor_{name}"))
        assert floor.getUpperBound().calcValue(zero) == pytest.approx(radius[name] + 0.004,
                                                                      abs=1e-12)
    with pytest.raises(InputError, match="contact sphere 'toe_r'"):
        build_model(replace(task, planted=("toe_r",)), device_caps(task, None), tmp_path)
    doc = {"model": str(squat2d.model), "pelvis": "free", "duration": 2.0, "joints": ["hip"],
           "sides": ["r"], "planted": ["front_r"], "initial": {"hip_flexion_r": 80.0},
           "final": {"hip_flexion_r": 0.0}}
    with pytest.raises(InputError, match="planted.*at-rest"):
        task_from("squat.toml", doc, raw_data)
