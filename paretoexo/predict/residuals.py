"""The multibody residual of a predicted motion, recomputed by OpenSim.

In Moco's implicit mode the solution carries each coordinate's acceleration ``udot`` as a
variable and enforces the equations of motion as the constraint
``M(q) udot - (f_applied(q, u, a, controls) - c(q, u)) = 0``. IPOPT reports only the
largest violation over every constraint of the NLP. Here the model itself, at every mesh
point of the solution (its coordinates, speeds, activations and controls), gives the
accelerations ``udot_model`` of its forward dynamics, and the residual generalized force is

    r = M(q) (udot_solution - udot_model)        (N on translations, N m on rotations),

per coordinate: what the solution's motion needs beyond the forces the model produces
(the pelvis rows are the force that the foot contacts and muscles do not balance). In a
model with kinematic constraints (the 3-DOF model's patella) both accelerations satisfy
the constraints, so ``r`` is the part of the solution's residual that moves the model:
its projection onto the constraints' free directions.

In Moco's explicit mode the solution has no acceleration variables: the collocation
integrates the model's own accelerations, so at a mesh point they match by construction.
There ``udot_solution`` is the derivative of a not-a-knot cubic spline through the
solution's speeds over its whole time grid (mesh points and midpoints), independent of the
collocation's own interpolant: ``r`` then measures how far the motion, as a smooth curve,
is from the model's dynamics (discretisation included). ``accelerations="speeds"`` takes
that spline in the implicit mode too: the solution's own accelerations meet the dynamics at
the mesh points to IPOPT's tolerance, the spline's show whether the motion between them
does (a motion whose accelerations alternate in sign from point to point does not).

Guideline (Hicks et al. 2015, J Biomech Eng 137:020905, on residual and reserve actuators):
the residual of a coordinate is small where it stays within
* the floating base's translations: 5 % of the peak external force, here the body weight
  m g (the contacts carry it at rest);
* the floating base's rotations: 1 % of the centre of mass height (at the last time) times
  m g;
* a joint coordinate: max(1 N m, 5 % of its peak net moment), the net moment being the
  inverse dynamics with every actuator (muscles, device, torque actuators) off and the
  contacts on, ``M udot + c - g - f_contact``, at the model's own accelerations
  ``udot_model``: the actuators' generalized force at the solution's states, whichever
  accelerations the residual takes.
:meth:`Residuals.guideline_ratio` is the largest |r| / threshold (at most 1: within).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline


@dataclass(frozen=True)
class Residuals:
    """Residual generalized forces of a trajectory on its mesh (module docstring)."""

    time: np.ndarray                 # (n,) s
    coordinates: list[str]
    residual: np.ndarray             # (n x c) N or N m
    translational: np.ndarray        # (c,) bool: N (True) or N m
    net: np.ndarray                  # (n x c) net generalized force, actuators off (N, N m)
    floating: np.ndarray             # (c,) bool: a coordinate of the joint to ground
    weight_N: float                  # m g of the model
    com_height_m: float              # the centre of mass height at the last time

    def thresholds(self) -> np.ndarray:
        """(c,) the guideline's bound on each coordinate's |r| (module docstring)."""
        peak_net = np.max(np.abs(self.net), axis=0)
        joint = np.maximum(1.0, 0.05 * peak_net)
        base = np.where(self.translational, 0.05 * self.weight_N,
                        0.01 * self.com_height_m * self.weight_N)
        return np.where(self.floating, base, joint)

    def ratio_by_time(self) -> np.ndarray:
        """(n,) the worst |r| / threshold over the coordinates at each time."""
        return np.max(np.abs(self.residual) / self.thresholds(), axis=1)

    def guideline_ratio(self) -> tuple[float, str, float]:
        """(largest |r| / threshold, coordinate, time): within the guideline at most 1."""
        ratio = np.abs(self.residual) / self.thresholds()
        i, j = np.unravel_index(np.argmax(ratio), ratio.shape)
        return float(ratio[i, j]), self.coordinates[j], float(self.time[i])

    def largest(self, translational: bool) -> tuple[float, str, float]:
        """(|r| max, coordinate, time) over the translational or rotational coordinates."""
        cols = np.flatnonzero(self.translational == translational)
        if not len(cols):
            return 0.0, "", float("nan")
        block = np.abs(self.residual[:, cols])
        i, j = np.unravel_index(np.argmax(block), block.shape)
        return float(block[i, j]), self.coordinates[cols[j]], float(self.time[i])


def speed_index(state, coordinate) -> int:
    """The coordinate's index in the state's generalized speeds U."""
    before = [state.getU().get(j) for j in range(state.getNU())]
    value = coordinate.getSpeedValue(state)
    coordinate.setSpeedValue(state, value + 1.0)
    moved = [j for j in range(state.getNU()) if state.getU().get(j) != before[j]]
    coordinate.setSpeedValue(state, value)
    if len(moved) != 1:
        raise ValueError(f"coordinate {coordinate.getName()} moves {len(moved)} speeds")
    return moved[0]


def _on_ground(coordinate) -> bool:
    """Whether the coordinate's joint hangs from ground (the floating base)."""
    return coordinate.getJoint().getParentFrame().findBaseFrame().getName() == "ground"


def multibody_residuals(model_file, trajectory, accelerations: str = "solution") -> Residuals:
    """:class:`Residuals` of ``trajectory`` (a MocoTrajectory or its ``.sto``) on the model
    of ``model_file`` (the model Moco solved). ``accelerations``: ``"solution"``, the
    trajectory's own (implicit mode; without them, explicit mode, the speeds' spline) or
    ``"speeds"``, always the speeds' spline (module docstring)."""
    return multibody_residuals_by(model_file, trajectory, (accelerations,))[0]


def multibody_residuals_by(model_file, trajectory, accelerations) -> tuple[Residuals, ...]:
    """:func:`multibody_residuals` for each entry of ``accelerations`` (``"solution"`` or
    ``"speeds"``), in one pass over the trajectory: the model's forward dynamics and net
    forces at each point are the same whichever accelerations the residual takes."""
    for kind in accelerations:
        if kind not in ("solution", "speeds"):
            raise ValueError(f"accelerations is {kind!r}; expected 'solution' or 'speeds'")
    import opensim as osim

    model = osim.Model(str(model_file))
    state = model.initSystem()
    if not isinstance(trajectory, osim.MocoTrajectory):
        trajectory = osim.MocoTrajectory(str(Path(trajectory)))
    time = np.asarray(trajectory.getTimeMat(), float).ravel()
    n = len(time)
    states = np.asarray(trajectory.getStatesTrajectoryMat(), float).reshape(n, -1)
    controls = np.asarray(trajectory.getControlsTrajectoryMat(), float).reshape(n, -1)
    derivatives = np.asarray(trajectory.getDerivativesTrajectoryMat(), float).reshape(n, -1)
    state_names = list(trajectory.getStateNames())
    control_names = list(trajectory.getControlNames())
    derivative_names = list(trajectory.getDerivativeNames())
    cs = model.getCoordinateSet()
    coordinates = [cs.get(k) for k in range(cs.getSize())]
    accel = [f"{c.getAbsolutePathString()}/accel" for c in coordinates]
    udots = []
    for kind in accelerations:
        if kind == "solution" and all(a in derivative_names for a in accel):
            udots.append(derivatives[:, [derivative_names.index(a) for a in accel]])
        else:
            speeds = states[:, [state_names.index(f"{c.getAbsolutePathString()}/speed")
                                for c in coordinates]]
            udots.append(CubicSpline(time, speeds, axis=0)(time, 1))
    actuators = model.getActuators()
    control_cols = [control_names.index(actuators.get(k).getAbsolutePathString())
                    for k in range(actuators.getSize())]
    speed = [speed_index(state, c) for c in coordinates]
    matter = model.getMatterSubsystem()
    inverse = osim.InverseDynamicsSolver(model)
    residual = np.zeros((len(udots), n, len(coordinates)))
    net = np.zeros((n, len(coordinates)))
    for i in range(n):
        state.setTime(float(time[i]))
        for k, name in enumerate(state_names):
            model.setStateVariableValue(state, name, float(states[i, k]))
        model.realizeVelocity(state)
        model.setControls(state, osim.Vector([float(controls[i, c]) for c in control_cols]))
        model.realizeAcceleration(state)
        model_udot = [c.getAccelerationValue(state) for c in coordinates]
        for r, udot in enumerate(udots):
            difference = osim.Vector(state.getNU(), 0.0)
            for k, j in enumerate(speed):
                difference.set(j, float(udot[i, k]) - model_udot[k])
            force = osim.Vector(state.getNU(), 0.0)
            matter.multiplyByM(state, difference, force)
            residual[r, i] = [force.get(j) for j in speed]
        net[i] = _net_forces(model, state, inverse, model_udot, speed)
    com_height = float(model.calcMassCenterPosition(state).get(1))
    translational = np.array([c.getMotionType() == osim.Coordinate.Translational
                              for c in coordinates])
    floating = np.array([_on_ground(c) for c in coordinates])
    weight = float(model.getTotalMass(state)) * _norm(model.getGravity())
    return tuple(Residuals(time=time, coordinates=[c.getName() for c in coordinates],
                           residual=r, translational=translational, net=net,
                           floating=floating, weight_N=weight, com_height_m=com_height)
                 for r in residual)


def _net_forces(model, state, inverse, udot, speed) -> list[float]:
    """The inverse dynamics at ``udot`` with every actuator off (contacts and passive
    forces on): each coordinate's net generalized force, then the actuators back on."""
    import opensim as osim

    actuators = model.getActuators()
    for k in range(actuators.getSize()):
        actuators.get(k).setAppliesForce(state, False)
    accel = osim.Vector(state.getNU(), 0.0)
    for k, j in enumerate(speed):
        accel.set(j, float(udot[k]))
    tau = inverse.solve(state, accel)
    for k in range(actuators.getSize()):
        actuators.get(k).setAppliesForce(state, True)
    return [tau.get(j) for j in speed]


def _norm(vec3) -> float:
    return float(np.sqrt(sum(vec3.get(k) ** 2 for k in range(3))))
