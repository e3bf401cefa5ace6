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
is from the model's dynamics (discretisation included).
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

    def largest(self, translational: bool) -> tuple[float, str, float]:
        """(|r| max, coordinate, time) over the translational or rotational coordinates."""
        cols = np.flatnonzero(self.translational == translational)
        if not len(cols):
            return 0.0, "", float("nan")
        block = np.abs(self.residual[:, cols])
        i, j = np.unravel_index(np.argmax(block), block.shape)
        return float(block[i, j]), self.coordinates[cols[j]], float(self.time[i])


def _speed_index(state, coordinate) -> int:
    """The coordinate's index in the state's generalized speeds U."""
    before = [state.getU().get(j) for j in range(state.getNU())]
    value = coordinate.getSpeedValue(state)
    coordinate.setSpeedValue(state, value + 1.0)
    moved = [j for j in range(state.getNU()) if state.getU().get(j) != before[j]]
    coordinate.setSpeedValue(state, value)
    if len(moved) != 1:
        raise ValueError(f"coordinate {coordinate.getName()} moves {len(moved)} speeds")
    return moved[0]


def multibody_residuals(model_file, trajectory) -> Residuals:
    """:class:`Residuals` of ``trajectory`` (a MocoTrajectory or its ``.sto``) on the model
    of ``model_file`` (the model Moco solved); without accelerations in the trajectory
    (explicit mode) from the speeds' spline (module docstring)."""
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
    if all(a in derivative_names for a in accel):
        udot = derivatives[:, [derivative_names.index(a) for a in accel]]
    else:
        speeds = states[:, [state_names.index(f"{c.getAbsolutePathString()}/speed")
                            for c in coordinates]]
        udot = CubicSpline(time, speeds, axis=0)(time, 1)
    actuators = model.getActuators()
    control_cols = [control_names.index(actuators.get(k).getAbsolutePathString())
                    for k in range(actuators.getSize())]
    speed = [_speed_index(state, c) for c in coordinates]
    matter = model.getMatterSubsystem()
    residual = np.zeros((n, len(coordinates)))
    for i in range(n):
        state.setTime(float(time[i]))
        for k, name in enumerate(state_names):
            model.setStateVariableValue(state, name, float(states[i, k]))
        model.realizeVelocity(state)
        model.setControls(state, osim.Vector([float(controls[i, c]) for c in control_cols]))
        model.realizeAcceleration(state)
        difference = osim.Vector(state.getNU(), 0.0)
        for k, (c, j) in enumerate(zip(coordinates, speed)):
            difference.set(j, float(udot[i, k]) - c.getAccelerationValue(state))
        force = osim.Vector(state.getNU(), 0.0)
        matter.multiplyByM(state, difference, force)
        residual[i] = [force.get(j) for j in speed]
    translational = np.array([c.getMotionType() == osim.Coordinate.Translational
                              for c in coordinates])
    return Residuals(time=time, coordinates=[c.getName() for c in coordinates],
                     residual=residual, translational=translational)
