"""The body at rest on its contacts, and the muscles holding it there: the rest start of a
predictive task with ``initial_base = "at-rest"`` (:mod:`.problem`).

The floating base's initial tilt puts the centre of mass above the contact spheres it
stands on (:func:`balanced_tilt`) and its height is the one at which the contacts carry
the body weight (:func:`weight_bearing_depth`): :func:`rest_on_contacts`. The initial
activations and controls are the static optimization that holds every joint there in
equilibrium at zero accelerations (:func:`rest_equilibrium`), fixed in the problem by
:func:`hold_rest_start`.
"""
from __future__ import annotations

import math

import numpy as np

from paretoexo.errors import InputError
from paretoexo.predict.spec import Task


def coordinate_paths(model) -> dict[str, str]:
    cs = model.getCoordinateSet()
    return {cs.get(k).getName(): cs.get(k).getAbsolutePathString() for k in range(cs.getSize())}


def pose_at(task: Task, name: str, which: str, default: float) -> float:
    value = (task.initial if which == "initial" else task.final).get(name, default)
    return 0.5 * (value[0] + value[1]) if isinstance(value, tuple) else value


def _lowest_sphere(model, state) -> tuple[float, float]:
    """(x, bottom y) in ground of the model's lowest ContactSphere (state realized to
    position): its centre's x and the height of its lowest point."""
    import opensim as osim

    geometry = model.getContactGeometrySet()
    best = (math.nan, math.inf)
    for k in range(geometry.getSize()):
        sphere = osim.ContactSphere.safeDownCast(geometry.get(k))
        if sphere is None:
            continue
        centre = sphere.getFrame().findStationLocationInGround(state, sphere.get_location())
        bottom = centre.get(1) - sphere.getRadius()
        if bottom < best[1]:
            best = (centre.get(0), bottom)
    if not math.isfinite(best[1]):
        raise InputError(model.getName(), "ContactGeometrySet", "no ContactSphere to stand on")
    return best


def contact_lift(model, state) -> float:
    """The vertical (ground +y) force (N) of every ``SmoothSphereHalfSpaceForce`` on its
    sphere (``Force.getRecordValues``, label ``<name>.Sphere.force.Y``); ``state``
    realized to dynamics."""
    forces = model.getForceSet()
    total = 0.0
    for k in range(forces.getSize()):
        force = forces.get(k)
        if force.getConcreteClassName() == "SmoothSphereHalfSpaceForce":
            total += force.getRecordValues(state).get(1)
    return total


def weight_bearing_depth(model, state, height: str, weight: float,
                         deepest: float = 0.05) -> float:
    """Move the ``height`` coordinate (the pelvis height, the body at rest) until the
    contacts' vertical force (:func:`contact_lift`) equals ``weight`` (N), by bisection on
    the lowest sphere's depth in the floor within [0, ``deepest``] m: the static
    penetration. Returns the depth (m)."""
    cs = model.getCoordinateSet()
    coordinate = cs.get(height)
    model.realizePosition(state)
    start = coordinate.getValue(state) - _lowest_sphere(model, state)[1]   # depth 0

    def lift(depth):
        coordinate.setValue(state, start - depth, False)
        model.realizeDynamics(state)
        return contact_lift(model, state)

    lo, hi = 0.0, deepest
    if lift(hi) < weight:
        raise InputError(model.getName(), "contacts", f"carry {lift(hi):.0f} N at "
                         f"{deepest} m depth, less than the body weight {weight:.0f} N")
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if lift(mid) < weight else (lo, mid)
    lift(0.5 * (lo + hi))
    return 0.5 * (lo + hi)


def grounded_pose(model, state, pose: dict, floating, anchor_x=None):
    """Set ``pose`` (SI), at rest, and move the floating base (tilt, forward, height
    coordinate names) so that the contacts carry the body weight
    (:func:`weight_bearing_depth`) and, with ``anchor_x``, the lowest contact sphere sits
    at that x (no sliding). Returns (CoM x, the lowest sphere's x)."""
    cs = model.getCoordinateSet()
    _, forward, height = floating
    for name, value in pose.items():
        cs.get(name).setValue(state, float(value), False)
    for k in range(cs.getSize()):
        cs.get(k).setSpeedValue(state, 0.0)
    weight = model.getTotalMass(state) * -model.getGravity().get(1)
    weight_bearing_depth(model, state, height, weight)
    if anchor_x is not None:
        x = _lowest_sphere(model, state)[0]
        cs.get(forward).setValue(state, cs.get(forward).getValue(state) + anchor_x - x, False)
    model.realizePosition(state)
    return model.calcMassCenterPosition(state).get(0), _lowest_sphere(model, state)[0]


def balanced_tilt(model, pose: dict, floating, bounds) -> float:
    """The base tilt within ``bounds`` (rad) at which the whole-body centre of mass
    (``Model.calcMassCenterPosition``) lies above the lowest contact sphere (static
    balance on a point support: no gravity moment about the contact), by bisection on
    CoM x - sphere x; the bound nearer to balance where there is no root inside."""
    tilt = floating[0]
    state = model.initSystem()
    cs = model.getCoordinateSet()
    for name, value in pose.items():
        cs.get(name).setValue(state, float(value), False)

    def gap(value):
        cs.get(tilt).setValue(state, float(value), False)
        model.realizePosition(state)
        return model.calcMassCenterPosition(state).get(0) - _lowest_sphere(model, state)[0]

    lo, hi = bounds
    g_lo, g_hi = gap(lo), gap(hi)
    if g_lo * g_hi > 0:
        return lo if abs(g_lo) < abs(g_hi) else hi
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        g_mid = gap(mid)
        if g_mid * g_lo > 0:
            lo, g_lo = mid, g_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def rest_on_contacts(task: Task, model) -> dict[str, float]:
    """{tilt: rad, height: m} of the floating base (``task.floating``) at which the body, in
    the task's initial joint pose and at rest, stands on its contacts: the tilt that puts
    the centre of mass above the lowest contact sphere (:func:`balanced_tilt`, within the
    tilt's bounds, as the grounded guess) and the height at which the contacts carry the
    body weight (:func:`weight_bearing_depth`). Static equilibrium of the base at t = 0,
    where a free initial height would let the body start in the air and fall onto its
    feet. Both must lie in the task's initial ranges."""
    tilt, _, height = task.floating
    cs = model.getCoordinateSet()
    state = model.initSystem()
    pose = {n: pose_at(task, n, "initial", cs.get(n).getValue(state))
            for n in coordinate_paths(model) if n not in (tilt, height)}
    pose[tilt] = balanced_tilt(model, pose, task.floating,
                               task.bounds.get(tilt, (-math.pi / 2, math.pi / 2)))
    state = model.initSystem()
    com_x, contact_x = grounded_pose(model, state, pose, task.floating)
    if abs(com_x - contact_x) > 1e-6:
        raise InputError(task.source, f"task.{task.name}.bounds.{tilt}",
                         f"no tilt in it puts the centre of mass above the contacts "
                         f"({1000 * (com_x - contact_x):.1f} mm off at the nearest bound)")
    rest = {tilt: pose[tilt], height: cs.get(height).getValue(state)}
    for name, value in rest.items():
        allowed = task.initial.get(name, (-math.inf, math.inf))
        if not isinstance(allowed, tuple):
            raise InputError(task.source, f"task.{task.name}.initial.{name}",
                             "is fixed; expected a range (or none) with initial_base = "
                             "'at-rest', which sets it from the statics")
        if not allowed[0] <= value <= allowed[1]:
            raise InputError(task.source, f"task.{task.name}.initial.{name}",
                             f"is [{allowed[0]:g}, {allowed[1]:g}] (SI); the body stands "
                             f"on its contacts at {value:.4f}")
    return rest


def rest_state(task: Task, model, rest: dict):
    """The model's state at t = 0 of an ``at-rest`` task: the initial pose with the base at
    ``rest`` (:func:`rest_on_contacts`), every speed 0, realized to position."""
    cs = model.getCoordinateSet()
    state = model.initSystem()
    for k in range(cs.getSize()):
        c = cs.get(k)
        c.setValue(state, float(rest.get(c.getName(), pose_at(task, c.getName(), "initial",
                                                              c.getValue(state)))), False)
        c.setSpeedValue(state, 0.0)
    model.realizePosition(state)
    return state


def _inverse_dynamics(model, state, inverse, coordinates) -> np.ndarray:
    """Each coordinate's generalized force that OpenSim's inverse dynamics needs at zero
    accelerations with the forces that apply in ``state``."""
    import opensim as osim

    tau = inverse.solve(state, osim.Vector(state.getNU(), 0.0))
    return np.array([tau.get(k) for k in coordinates])


def rest_equilibrium(task: Task, model, rest: dict) -> dict[str, float]:
    """{activation state or control path: value} at t = 0 holding the rest start in
    equilibrium, every acceleration 0 (static optimization): minimise the task's cost
    integrand at rest (e = a), ``(w_a + w_e) sum a_i^2 + w_tau sum u_dev^2 + w_m sum u_m^2``,
    subject to, on every coordinate but the floating base's (whose statics
    :func:`rest_on_contacts` set), sum_i a_i G_i + P + sum_k u_k F_k e_k = tau_0. ``tau_0``
    is OpenSim's inverse dynamics at zero accelerations with every actuator off (gravity,
    contacts), ``P`` the muscles' passive part (all at activation 0) and ``G_i`` muscle
    i's generalized force per unit activation, both from the same inverse dynamics (rigid
    tendons at rest: a muscle's force is linear in its activation); ``F_k`` a
    CoordinateActuator's optimal force on its coordinate. Reserves (helper solves) are 0.
    Activations and controls within their bounds (cvxpy, Clarabel)."""
    import cvxpy as cp
    import opensim as osim

    from paretoexo.predict.residuals import speed_index

    state = rest_state(task, model, rest)
    cs = model.getCoordinateSet()
    coords = [cs.get(k) for k in range(cs.getSize())]
    speed = [speed_index(state, c) for c in coords]
    joints = [k for k, c in enumerate(coords) if c.getName() not in task.floating]
    inverse = osim.InverseDynamicsSolver(model)
    actuators = model.getActuators()
    muscles = model.getMuscles()
    for k in range(actuators.getSize()):
        actuators.get(k).setAppliesForce(state, False)
    model.realizeDynamics(state)
    tau0 = _inverse_dynamics(model, state, inverse, speed)
    for k in range(muscles.getSize()):
        muscles.get(k).setAppliesForce(state, True)
        muscles.get(k).setActivation(state, 0.0)
    model.realizeDynamics(state)
    passive = tau0 - _inverse_dynamics(model, state, inverse, speed)
    gain = np.zeros((len(coords), muscles.getSize()))
    for i in range(muscles.getSize()):
        muscles.get(i).setActivation(state, 1.0)
        model.realizeDynamics(state)
        gain[:, i] = tau0 - _inverse_dynamics(model, state, inverse, speed) - passive
        muscles.get(i).setActivation(state, 0.0)
    coordinate_actuators = []
    for k in range(actuators.getSize()):
        ca = osim.CoordinateActuator.safeDownCast(actuators.get(k))
        if ca is not None:
            coordinate_actuators.append(ca)
        actuators.get(k).setAppliesForce(state, True)
    a = cp.Variable(muscles.getSize())
    u = cp.Variable(len(coordinate_actuators))
    drive = np.zeros((len(coords), len(coordinate_actuators)))
    weights, constraints = np.zeros(len(coordinate_actuators)), []
    for k, ca in enumerate(coordinate_actuators):
        drive[[c.getName() for c in coords].index(ca.getCoordinate().getName()), k] = \
            ca.getOptimalForce()
        name = ca.getName()
        if name.startswith("reserve_"):
            constraints.append(u[k] == 0)
            continue
        weights[k] = task.device_weight if name.startswith("exo_") else \
            task.model_actuator_weight
        for bound, sign in ((ca.getMinControl(), 1), (ca.getMaxControl(), -1)):
            if math.isfinite(bound):
                constraints.append(sign * (u[k] - bound) >= 0)
    lo = np.array([muscles.get(i).getMinControl() for i in range(muscles.getSize())])
    hi = np.array([muscles.get(i).getMaxControl() for i in range(muscles.getSize())])
    constraints += [a >= lo, a <= hi,
                    gain[joints] @ a + passive[joints] + drive[joints] @ u == tau0[joints]]
    cost = (task.muscle_weight + task.excitation_weight) * cp.sum_squares(a) \
        + cp.sum(cp.multiply(weights, cp.square(u)))
    problem = cp.Problem(cp.Minimize(cost), constraints)
    problem.solve(solver=cp.CLARABEL)
    if problem.status not in ("optimal", "optimal_inaccurate"):
        raise InputError(task.source, f"task.{task.name}.initial",
                         f"the muscles cannot hold the initial pose at rest ({problem.status})")
    out = {f"{muscles.get(i).getAbsolutePathString()}/activation": float(np.clip(
        a.value[i], lo[i], hi[i])) for i in range(muscles.getSize())}
    out.update({ca.getAbsolutePathString(): float(u.value[k])
                for k, ca in enumerate(coordinate_actuators)})
    return out


def hold_rest_start(osim, problem, model, equilibrium: dict) -> None:
    """Fix the initial activations and controls at ``equilibrium``
    (:func:`rest_equilibrium`): the body starts at rest, its muscles holding the pose,
    not merely still. Without it the initial activations are free, and the first point of
    a Radau grid is not a collocation point, so a solve may start with an impulsive
    transient far faster than its mesh (the heels dropping, the squat2d diagnosis)."""
    actuators = model.getActuators()
    for k in range(actuators.getSize()):
        actuator = osim.ScalarActuator.safeDownCast(actuators.get(k))
        path = actuator.getAbsolutePathString()
        bounds = [actuator.getMinControl(), actuator.getMaxControl()]
        if f"{path}/activation" in equilibrium:
            problem.setStateInfo(f"{path}/activation", bounds,
                                 equilibrium[f"{path}/activation"])
        else:
            problem.setControlInfo(path, bounds, equilibrium[path])
