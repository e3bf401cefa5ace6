"""The model with the device and the MocoStudy of a predictive task (seed
``squat-to-stand-predictive.txt`` Sec. 2; OpenSim Moco, Dembia et al. 2020).

Model. Muscles become ``DeGrooteFregly2016Muscle`` (``replaceMuscles``; the 2D gait model's
are already), with rigid tendons (``set_ignore_tendon_compliance``, as the per-frame QP),
activation dynamics on, max isometric force x ``max_isometric_force_scale`` and the
active force-length width x ``active_width`` (the Moco squat-to-stand example uses 2 and
1.5), passive fibre force kept unless ``passive = false``. Muscles and contacts declared
under ``<components>`` are moved into the ForceSet first (the file as XML), so that
``Model.getMuscles`` and the Umberger probe see them. The device: one ``CoordinateActuator``
``exo_<joint>_<side>`` per actuator with ``optimal_force = tau_ref`` (seed Eq. 1,
``tau = u tau_ref``) and control bounds ``+/- cap / tau_ref`` (Eq. 6); a joint capped at 0
has no actuator.

Problem. ``MocoProblem.setTimeBounds(0, T)``; ``setStateInfo`` for each coordinate with
its bounds (Eq. 4), initial and final value (Eq. 8-9; a ``[lo, hi]`` pair leaves the value
free within it); every speed zero at both ends; with ``initial_base = "at-rest"`` the
floating base's initial tilt and height are those at which the initial pose stands at rest
on the contacts (:func:`.rest.rest_on_contacts`), its initial activations and controls
those that hold every joint there in equilibrium (:func:`.rest.rest_equilibrium`,
:func:`.rest.hold_rest_start`), and ``planted`` contact spheres keep their
initial forward position and stay on the floor (:func:`add_planted`). Cost (Eq. 2), both
terms divided by T (``setDivideByDuration``):

    J = (1/T) [ w_a sum_i int a_i^2 dt + w_tau sum_j int (tau_j / tau_ref)^2 dt
                + w_e sum_i int e_i^2 dt + w_m sum_k int u_k^2 dt ]

``MocoSumSquaredStateGoal`` on the activations (``muscle_cost = "activation"``, the seed's
a_i; ``"excitation"`` puts w_a on the excitations instead, as Moco's squat example does) and
``MocoControlGoal`` on the controls: the device's (w_tau = ``device_weight``; the seed has
tau_ref = 1 N m, w_tau = 1), the excitations (w_e, a small regulariser, 0 = none) and
the model's own actuators such as the 2D model's lumbar (w_m = ``model_actuator_weight``).
Solver: ``MocoCasADiSolver`` with :class:`paretoexo.predict.spec.SolverSettings`.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from paretoexo.errors import InputError
from paretoexo.predict.rest import (balanced_tilt, coordinate_paths, grounded_pose,
                                    hold_rest_start, pose_at, rest_equilibrium,
                                    rest_on_contacts, rest_state)
from paretoexo.predict.spec import SolverSettings, Task

#: The guess's muscle activation (and, in the grounded guess, excitation).
GUESS_ACTIVATION = 0.1
MUSCLE_CLASSES = ("DeGrooteFregly2016Muscle", "Millard2012EquilibriumMuscle", "Thelen2003Muscle")


def forceset_model_file(model_path: Path, workdir: Path) -> Path:
    """The model file with every force under the model's ``<components>`` moved into its
    ForceSet (XML edit; returns the original path where nothing needs moving)."""
    tree = ET.parse(model_path)
    model = tree.getroot().find("Model")
    components = model.find("components") if model is not None else None
    if components is None or len(components) == 0:
        return Path(model_path)
    objects = model.find("ForceSet/objects")
    if objects is None:
        raise InputError(model_path, "ForceSet", "missing: cannot move the <components> forces")
    for element in list(components):
        components.remove(element)
        objects.append(element)
    out = Path(workdir) / f"{Path(model_path).stem}_forceset.osim"
    out.parent.mkdir(parents=True, exist_ok=True)
    tree.write(out, encoding="UTF-8", xml_declaration=True)
    return out


def device_caps(task: Task, caps) -> dict[str, float]:
    """``caps``: None (unassisted), one number for every joint, or ``{joint: N m}``; a cap
    is a non-negative torque bound, ``inf`` uncapped. Returns ``{joint: cap}`` of the
    task's joints (0 = no actuator)."""
    if caps is None:
        return {j: 0.0 for j in task.joints}
    if not isinstance(caps, dict):
        caps = {j: caps for j in task.joints}
    out = {}
    for joint in task.joints:
        value = caps.get(joint, 0.0)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value) \
                or value < 0:
            raise InputError(task.source, f"caps.{joint}", f"is {value!r}; expected a "
                             "non-negative torque bound in N m (inf for uncapped)")
        out[joint] = float(value)
    unknown = set(caps) - set(task.joints)
    if unknown:
        raise InputError(task.source, f"caps.{sorted(unknown)[0]}",
                         f"not a device joint of this task; expected one of {', '.join(task.joints)}")
    return out


def active_actuators(task: Task, caps: dict[str, float]) -> list[str]:
    """The device actuators ``<joint>_<side>`` that exist (cap > 0)."""
    return [a for a in task.actuators() if caps[a.partition("_")[0]] > 0]


def _configure_muscles(osim, model, task: Task) -> list[str]:
    muscles = model.updMuscles()
    names = []
    for k in range(muscles.getSize()):
        m = muscles.get(k)
        m.set_ignore_activation_dynamics(False)
        m.set_ignore_tendon_compliance(True)
        m.set_max_isometric_force(task.max_isometric_force_scale * m.get_max_isometric_force())
        dgf = osim.DeGrooteFregly2016Muscle.safeDownCast(m)
        if dgf is None:
            raise InputError(task.model, f"muscle '{m.getName()}'",
                             "is not a DeGrooteFregly2016Muscle after replaceMuscles")
        dgf.set_active_force_width_scale(task.active_width)
        dgf.set_ignore_passive_fiber_force(not task.passive)
        names.append(m.getName())
    return names


def _add_device(osim, model, task: Task, caps: dict[str, float]) -> list[str]:
    coordinates = model.getCoordinateSet()
    names = []
    for actuator in active_actuators(task, caps):
        coordinate = task.coordinate_of(actuator)
        if coordinates.getIndex(coordinate) < 0:
            raise InputError(task.model, f"coordinate '{coordinate}'",
                             f"missing: the device actuator {actuator} needs it")
        ca = osim.CoordinateActuator(coordinate)
        ca.setName(f"exo_{actuator}")
        ca.setOptimalForce(task.torque_reference)
        cap = caps[actuator.partition("_")[0]]
        bound = cap / task.torque_reference if math.isfinite(cap) else math.inf
        ca.setMinControl(-bound)
        ca.setMaxControl(bound)
        model.addForce(ca)
        names.append(ca.getName())
    return names


def add_reserves(osim, model, coordinates, optimal_force: float) -> list[str]:
    """One unbounded ``CoordinateActuator`` ``reserve_<coordinate>`` per coordinate, with
    ``optimal_force`` (N or N m per unit control): the helper solves' reserves on the
    floating base (:func:`paretoexo.predict.sweep.staged_start`)."""
    names = []
    for coordinate in coordinates:
        ca = osim.CoordinateActuator(coordinate)
        ca.setName(f"reserve_{coordinate}")
        ca.setOptimalForce(float(optimal_force))
        ca.setMinControl(-math.inf)
        ca.setMaxControl(math.inf)
        model.addForce(ca)
        names.append(ca.getName())
    return names


def build_model(task: Task, caps: dict[str, float], workdir: Path, reserves=(),
                reserve_force: float = 100.0):
    """(model, muscle names, device actuator names) of the module docstring, with a reserve
    (:func:`add_reserves`) on each coordinate of ``reserves``."""
    import opensim as osim

    model = osim.Model(str(forceset_model_file(task.model, workdir)))
    model.finalizeConnections()
    if any(model.getMuscles().get(k).getConcreteClassName() != "DeGrooteFregly2016Muscle"
           for k in range(model.getMuscles().getSize())):
        osim.DeGrooteFregly2016Muscle.replaceMuscles(model)
    muscles = _configure_muscles(osim, model, task)
    device = _add_device(osim, model, task, caps)
    add_reserves(osim, model, reserves, reserve_force)
    add_planted_stations(osim, model, task.planted)
    model.finalizeConnections()
    model.initSystem()
    return model, muscles, device


def add_planted_stations(osim, model, spheres) -> list[str]:
    """A ``Station`` ``planted_<sphere>`` at the centre of each named ``ContactSphere``, on
    its frame: the points :func:`add_planted` holds in place."""
    names = []
    geometry = model.getContactGeometrySet()
    for name in spheres:
        if not geometry.contains(name):
            raise InputError(model.getName(), f"contact sphere '{name}'", "not in the model; "
                             "expected one of " + ", ".join(
                                 geometry.get(k).getName() for k in range(geometry.getSize())))
        sphere = geometry.get(name)
        station = osim.Station(osim.PhysicalFrame.safeDownCast(sphere.getFrame()),
                               sphere.get_location())
        station.setName(f"planted_{name}")
        model.addComponent(station)
        names.append(station.getName())
    return names


def add_planted(osim, problem, task: Task, model, rest: dict) -> None:
    """Path constraints keeping each planted sphere's centre (:func:`add_planted_stations`)
    within ``task.planted_slip`` of its forward (ground x) position in the initial state
    (the initial pose with the base at ``rest``) and on the floor, its lowest point at most
    ``task.planted_slip`` above it (ground y; the contact's half-space is y = 0): a foot
    that stays planted neither slides nor lifts off. ``MocoOutputBoundConstraint`` on the
    station's ``location`` output, indices 0 and 1."""
    state = rest_state(task, model, rest)
    for name in task.planted:
        station = osim.Station.safeDownCast(model.getComponent(f"/planted_{name}"))
        x0 = station.getLocationInGround(state).get(0)
        bound = osim.MocoOutputBoundConstraint()
        bound.setName(f"planted_{name}")
        bound.setOutputPath(f"{station.getAbsolutePathString()}|location")
        bound.setOutputIndex(0)
        bound.setLowerBound(osim.Constant(x0 - task.planted_slip))
        bound.setUpperBound(osim.Constant(x0 + task.planted_slip))
        problem.addPathConstraint(bound)
        radius = osim.ContactSphere.safeDownCast(model.getContactGeometrySet().get(name)) \
            .getRadius()
        floor = osim.MocoOutputBoundConstraint()
        floor.setName(f"on_floor_{name}")
        floor.setOutputPath(f"{station.getAbsolutePathString()}|location")
        floor.setOutputIndex(1)
        floor.setUpperBound(osim.Constant(radius + task.planted_slip))
        problem.addPathConstraint(floor)


def _set_state_info(problem, task: Task, paths: dict[str, str], initial=None) -> None:
    """Bounds, initial and final values of the coordinates (module docstring); ``initial``
    ({coordinate: value}) fixes initial values over the task's."""
    initial = dict(task.initial, **(initial or {}))
    for name in set(initial) | set(task.final) | set(task.bounds):
        if name not in paths:
            raise InputError(task.source, f"task.{task.name}: coordinate '{name}'",
                             f"not in {task.model.name}; expected one of {', '.join(paths)}")
        lo, hi = task.bounds.get(name, (-math.inf, math.inf))
        args = [f"{paths[name]}/value", [lo, hi]]
        for pose in (initial, task.final):
            value = pose.get(name)
            args.append([] if value is None else list(value) if isinstance(value, tuple)
                        else value)
        problem.setStateInfo(*args)
    problem.setStateInfoPattern("/jointset/.*/speed", [], 0, 0)


def _add_cost(osim, problem, task: Task, model, muscles, device,
              reserve_weight: float = 0.0) -> None:
    control = osim.MocoControlGoal("effort")
    control.setDivideByDuration(True)
    actuators = model.getActuators()
    muscle_on_controls = task.muscle_cost == "excitation"
    for k in range(actuators.getSize()):
        name = actuators.get(k).getName()
        path = actuators.get(k).getAbsolutePathString()
        if name in device:
            w = task.device_weight
        elif name in muscles:
            w = task.muscle_weight if muscle_on_controls else task.excitation_weight
        elif name.startswith("reserve_"):
            w = reserve_weight
        else:
            w = task.model_actuator_weight
        control.setWeightForControl(path, w)
    problem.addGoal(control)
    if not muscle_on_controls:
        act = osim.MocoSumSquaredStateGoal("activation_effort", task.muscle_weight)
        act.setPattern(".*/activation")
        act.setDivideByDuration(True)
        problem.addGoal(act)


def add_tracking(osim, problem, reference, weight: float) -> None:
    """A ``MocoStateTrackingGoal`` (``weight``, divided by T) towards the coordinate values
    of ``reference`` (a MocoTrajectory: the static guess), every coordinate weighted 1."""
    table = reference.exportToStatesTable()
    labels = list(table.getColumnLabels())
    for label in labels:
        if not label.endswith("/value"):
            table.removeColumn(label)
    goal = osim.MocoStateTrackingGoal("track_guess", float(weight))
    goal.setReference(osim.TableProcessor(table))
    goal.setAllowUnusedReferences(True)
    goal.setDivideByDuration(True)
    problem.addGoal(goal)


def build_study(task: Task, model, muscles, device, settings: SolverSettings, stage=None,
                reference=None, hold_rest: bool = True):
    """The MocoStudy (module docstring) and its CasADi solver. ``stage``: a helper solve's
    (reserve weight, tracking weight) (:attr:`SolverSettings.stages`): the model's
    ``reserve_*`` actuators cost ``reserve weight (u)^2`` (an infinite weight: the model has
    none) and, with a tracking weight, the coordinates track ``reference``
    (:func:`add_tracking`). ``hold_rest``: a rest start (``initial_base = "at-rest"``) has
    its initial activations and controls held in equilibrium (:func:`hold_rest_start`);
    False leaves them free (a helper solve)."""
    import opensim as osim

    study = osim.MocoStudy()
    study.setName(task.name)
    problem = study.updProblem()
    problem.setModelAsCopy(model)
    problem.setTimeBounds(0.0, task.duration)
    rest = rest_on_contacts(task, model) if task.initial_base == "at-rest" else None
    _set_state_info(problem, task, coordinate_paths(model), rest)
    if rest is not None and hold_rest:
        hold_rest_start(osim, problem, model, rest_equilibrium(task, model, rest))
    if task.planted:
        add_planted(osim, problem, task, model, rest)
    reserve_weight = stage[0] if stage and math.isfinite(stage[0]) else 0.0
    _add_cost(osim, problem, task, model, muscles, device, reserve_weight)
    if stage and stage[1] > 0:
        add_tracking(osim, problem, reference, stage[1])
    solver = study.initCasADiSolver()
    solver.set_num_mesh_intervals(int(settings.num_mesh_intervals))
    if settings.mesh:
        solver.setMesh(osim.StdVectorDouble(list(settings.mesh)))
    solver.set_optim_convergence_tolerance(float(settings.convergence_tolerance))
    solver.set_optim_constraint_tolerance(float(settings.constraint_tolerance))
    solver.set_optim_max_iterations(int(settings.max_iterations))
    solver.set_transcription_scheme(settings.transcription)
    solver.set_optim_hessian_approximation(settings.hessian)
    solver.set_parallel(int(settings.parallel))
    solver.set_multibody_dynamics_mode(settings.multibody_dynamics_mode)
    solver.set_optim_sparsity_detection(settings.sparsity_detection)
    solver.set_optim_finite_difference_scheme(settings.finite_difference_scheme)
    solver.set_optim_ipopt_print_level(int(settings.print_level))
    solver.set_scale_variables_using_bounds(bool(settings.scale_variables_using_bounds))
    return study, solver


def _vector(values):
    import opensim as osim

    return osim.Vector.createFromMat(np.ascontiguousarray(np.asarray(values, float).ravel()))


def smoothstep(n_times: int, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """s(t) = 3 tau^2 - 2 tau^3 on tau = t / T and its time derivative: a path from 0 to
    1 with zero speed at both ends (the task's end speeds)."""
    tau = np.linspace(0.0, 1.0, int(n_times))
    return 3 * tau ** 2 - 2 * tau ** 3, 6 * tau * (1 - tau) / duration


def linear_guess(task: Task, model, solver, n_times: int, heights=None):
    """A guess moving every coordinate from its initial to its final value along
    :func:`smoothstep` (the model assembled at every time, so that coupled coordinates
    follow their couplers), activations 0.1, device controls 0, other variables Moco's
    bounds guess. ``heights``: {coordinate: (initial, final)} overriding the poses (the
    pelvis height that puts the feet on the floor, :func:`foot_on_floor_height`)."""
    guess = solver.createGuess("bounds")
    guess.resampleWithNumTimes(int(n_times))
    time = np.linspace(0.0, task.duration, int(n_times))
    guess.setTime(_vector(time))
    shape, rate = smoothstep(n_times, task.duration)
    paths = coordinate_paths(model)
    cs = model.getCoordinateSet()
    state = model.initSystem()
    ends = {}
    for name in paths:
        default = cs.get(name).getValue(state)
        ends[name] = (pose_at(task, name, "initial", default), pose_at(task, name, "final", default))
        if heights and name in heights:
            ends[name] = heights[name]
    q = np.zeros((len(time), len(paths)))
    names = list(paths)
    for i in range(len(time)):
        for k, name in enumerate(names):
            a, b = ends[name]
            cs.get(name).setValue(state, a + (b - a) * shape[i], False)
        model.assemble(state)
        q[i] = [cs.get(name).getValue(state) for name in names]
    _set_guess_kinematics(guess, paths, names, time, q, consistent_excitation=False)
    return guess


def _tilt_path(task: Task, model, joints: list[dict], shape, floating) -> np.ndarray:
    """The base tilt at each guess time: balanced (:func:`balanced_tilt`) for that time's
    joint angles, shifted along ``shape`` so that a fixed initial or final tilt of the
    task is met at its end."""
    tilt = floating[0]
    bounds = task.bounds.get(tilt, (-math.pi / 2, math.pi / 2))
    balanced = np.array([balanced_tilt(model, pose, floating, bounds) for pose in joints])
    fixed = [(task.initial if w == "initial" else task.final).get(tilt)
             for w in ("initial", "final")]
    start, end = (balanced[k] if isinstance(v, tuple) or v is None else v
                  for k, v in zip((0, -1), fixed))
    return balanced + (start - balanced[0]) * (1 - shape) + (end - balanced[-1]) * shape


def grounded_path(task: Task, model, time: np.ndarray, floating):
    """(names, q) of a guess standing on the floor (:func:`grounded_guess`)."""
    paths = coordinate_paths(model)
    names = list(paths)
    cs = model.getCoordinateSet()
    state = model.initSystem()
    defaults = {n: cs.get(n).getValue(state) for n in names}
    ends = {w: {n: pose_at(task, n, w, defaults[n]) for n in names if n not in floating}
            for w in ("initial", "final")}
    shape, _ = smoothstep(len(time), task.duration)
    joints = [{n: ends["initial"][n] + (ends["final"][n] - ends["initial"][n]) * s
               for n in ends["initial"]} for s in shape]
    tilts = _tilt_path(task, model, joints, shape, floating)
    q = np.zeros((len(time), len(names)))
    state = model.initSystem()
    anchor = None
    for i, pose in enumerate(joints):
        _, x = grounded_pose(model, state, dict(pose, **{floating[0]: tilts[i]}), floating,
                              anchor)
        anchor = x if anchor is None else anchor
        q[i] = [cs.get(n).getValue(state) for n in names]
    return names, q


def grounded_guess(task: Task, model, solver, n_times: int, floating):
    """A guess standing on the floor: the joints move from the initial to the final pose
    along :func:`smoothstep`, the base tilt keeps the centre of mass above the contact
    (:func:`balanced_tilt`, shifted to meet a fixed end tilt, :func:`_tilt_path`), and at
    every time the base height makes the contacts carry the body weight at rest (the
    static penetration, :func:`weight_bearing_depth`) and the forward position keeps the
    lowest contact sphere at the x where it started (no sliding): a guess whose contact
    forces balance gravity;
    speeds by finite differences, zero at the ends; activations and excitations 0.1
    (activation dynamics at rest), device controls 0, the rest Moco's bounds guess."""
    guess = solver.createGuess("bounds")
    guess.resampleWithNumTimes(int(n_times))
    time = np.linspace(0.0, task.duration, int(n_times))
    guess.setTime(_vector(time))
    names, q = grounded_path(task, model, time, floating)
    _set_guess_kinematics(guess, coordinate_paths(model), names, time, q)
    return guess


def _set_guess_kinematics(guess, paths, names, time, q, consistent_excitation=True) -> None:
    """Coordinates and their speeds (finite differences, zero at the ends) of ``q``;
    activations :data:`GUESS_ACTIVATION`, with ``consistent_excitation`` the excitations
    too (activation dynamics at rest: da/dt = 0 needs e = a, where Moco's bounds guess
    puts them at 0.5), device controls 0."""
    qdot = np.gradient(q, time, axis=0)
    qdot[[0, -1]] = 0.0
    for k, name in enumerate(names):
        guess.setState(f"{paths[name]}/value", _vector(q[:, k]))
        guess.setState(f"{paths[name]}/speed", _vector(qdot[:, k]))
    activations = {name.removesuffix("/activation") for name in guess.getStateNames()
                   if name.endswith("/activation")}
    for name in activations:
        guess.setState(f"{name}/activation", _vector(np.full(len(time), GUESS_ACTIVATION)))
    for name in guess.getControlNames():
        if name.startswith("/forceset/exo_"):
            guess.setControl(name, _vector(np.zeros(len(time))))
        elif name in activations and consistent_excitation:
            guess.setControl(name, _vector(np.full(len(time), GUESS_ACTIVATION)))


def foot_on_floor_height(model, pose: dict, coordinate: str = "pelvis_ty",
                         penetration: float = 0.0) -> float:
    """The value of ``coordinate`` (the pelvis height) at which the lowest contact sphere
    reaches ``penetration`` (m) into the model's contact half space (its plane through the
    ground origin, normal +y: the 2D gait model's floor), with the other coordinates at
    ``pose`` (SI)."""
    import opensim as osim

    state = model.initSystem()
    cs = model.getCoordinateSet()
    for name, value in pose.items():
        cs.get(name).setValue(state, float(value), False)
    cs.get(coordinate).setValue(state, 0.0, False)
    model.assemble(state)
    model.realizePosition(state)
    geometry = model.getContactGeometrySet()
    lowest = math.inf
    for k in range(geometry.getSize()):
        sphere = osim.ContactSphere.safeDownCast(geometry.get(k))
        if sphere is None:
            continue
        centre = sphere.getFrame().findStationLocationInGround(state, sphere.get_location())
        lowest = min(lowest, centre.get(1) - sphere.getRadius())
    if not math.isfinite(lowest):
        raise InputError(model.getName(), "ContactGeometrySet", "no ContactSphere to stand on")
    return -lowest - penetration


def warm_guess(fresh, previous):
    """``fresh`` (a guess of this problem) with every state, control and derivative (the
    implicit mode's accelerations ``<coordinate>/accel``, MocoTrajectory.setDerivative)
    that ``previous`` (a neighbouring solve's MocoTrajectory) also has, resampled to its
    times: without the accelerations an implicit-mode warm start violates its own
    multibody residuals."""
    fresh.resampleWithNumTimes(previous.getNumTimes())
    fresh.setTime(previous.getTime())
    names = set(previous.getStateNames())
    for name in fresh.getStateNames():
        if name in names:
            fresh.setState(name, _vector(previous.getStateMat(name)))
    names = set(previous.getControlNames())
    for name in fresh.getControlNames():
        if name in names:
            fresh.setControl(name, _vector(previous.getControlMat(name)))
    names = set(previous.getDerivativeNames())
    for name in fresh.getDerivativeNames():
        if name in names:
            fresh.setDerivative(name, _vector(previous.getDerivativeMat(name)))
    return fresh
