"""One predictive solve: the MocoStudy of :mod:`.problem` solved, its trajectories read
back in SI units, and its scores.

Scores (per solve, over the whole movement, T = duration):

* muscle effort ``(1/T) int sum_i a_i^2 dt`` (the muscle term of seed Eq. 2, trapezoid on
  the mesh);
* metabolic rate: OpenSim's ``Umberger2010MuscleMetabolicsProbe``
  (:func:`paretoexo.opensim.probe.opensim_probe`) on the processed (DeGrooteFregly, rigid
  tendon) model at the solution's activations, excitations and kinematics, with the
  specific tensions and slow-twitch ratios of
  :func:`paretoexo.opensim.energetics.energetics_parameters`; muscles only and with basal,
  W/kg of the model's mass;
* device power: mean positive mechanical power ``(1/(m T)) int sum_j max(tau_j w_j, 0) dt``
  and the project's f2 ``(1/(m T)) int sum_j |tau_j w_j| dt`` (METHOD.md section 5), with
  ``tau_j`` the CoordinateActuator's generalized force and ``w_j`` its coordinate's speed.

A solve that IPOPT does not finish is kept (``MocoSolution.unseal``) with ``success``
false, IPOPT's ``status`` and its iterations: reported, never dropped.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from paretoexo.predict.problem import (active_actuators, build_model, build_study,
                                       coordinate_paths, device_caps, foot_on_floor_height,
                                       grounded_guess, linear_guess, pose_at, warm_guess)
from paretoexo.predict.spec import SolverSettings, Task


#: How far (m) the guess's lowest contact sphere sinks into the floor: about the static
#: penetration of the 2D gait model's foot spheres under body weight, so that the guess's
#: contacts carry the body instead of letting it fall.
GUESS_PENETRATION = 0.005


@dataclass
class PredictResult:
    """What one predictive solve gave, on its mesh (SI units; angles in rad)."""

    caps: dict                      # {joint: N m}, 0 = no actuator, inf = uncapped
    time: np.ndarray
    coordinates: list[str]
    q: np.ndarray                   # (n x c)
    qdot: np.ndarray
    muscles: list[str]
    activation: np.ndarray          # (n x m)
    excitation: np.ndarray
    actuators: list[str]            # hip_r, knee_r, ... (those that exist)
    device_torque: np.ndarray       # (n x d) N m, generalized force on the coordinate
    device_speed: np.ndarray        # (n x d) rad/s, the coordinate speed
    per_muscle_W: np.ndarray        # (n x m) the probe
    basal_W: np.ndarray             # (n,)
    mass: float
    success: bool
    status: str
    iterations: int
    objective: float
    solve_seconds: float
    probe_seconds: float
    warm_started: bool
    options: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    def average(self, values) -> float:
        return float(np.trapezoid(np.asarray(values, float), self.time)) / self.duration

    @property
    def muscle_effort(self) -> float:
        return self.average(np.sum(self.activation ** 2, axis=1))

    @property
    def muscle_metabolic_W_per_kg(self) -> float:
        return self.average(self.per_muscle_W.sum(axis=1)) / self.mass

    @property
    def metabolic_W_per_kg(self) -> float:
        return self.muscle_metabolic_W_per_kg + self.average(self.basal_W) / self.mass

    def joint_power(self) -> np.ndarray:
        return self.device_torque * self.device_speed

    @property
    def positive_power_W_per_kg(self) -> float:
        if not self.actuators:
            return 0.0
        return self.average(np.clip(self.joint_power(), 0.0, None).sum(axis=1)) / self.mass

    @property
    def power_W_per_kg(self) -> float:
        if not self.actuators:
            return 0.0
        return self.average(np.abs(self.joint_power()).sum(axis=1)) / self.mass

    def peak_torque(self, joint: str) -> float:
        cols = [k for k, a in enumerate(self.actuators) if a.partition("_")[0] == joint]
        return float(np.max(np.abs(self.device_torque[:, cols]))) if cols else 0.0

    def pose_error(self, task: Task, which: str) -> float:
        """Largest |q - target| (rad or m) over the coordinates with a fixed ``which``
        (``"initial"``/``"final"``) value, at the first/last mesh point."""
        row = 0 if which == "initial" else -1
        errors = [abs(self.q[row, self.coordinates.index(n)] - v)
                  for n, v in (task.initial if row == 0 else task.final).items()
                  if not isinstance(v, tuple)]
        return float(max(errors)) if errors else 0.0


def _column(names: list[str], wanted: str) -> int:
    if wanted not in names:
        from paretoexo.errors import InputError

        raise InputError("MocoSolution", wanted, "missing")
    return names.index(wanted)


def read_solution(task: Task, model, muscles, device, solution):
    """(time, coordinates, q, qdot, activation, excitation, torque, speed) in SI units."""
    time = np.asarray(solution.getTimeMat(), float)
    states = np.asarray(solution.getStatesTrajectoryMat(), float).reshape(len(time), -1)
    controls = np.asarray(solution.getControlsTrajectoryMat(), float).reshape(len(time), -1)
    state_names, control_names = list(solution.getStateNames()), list(solution.getControlNames())
    paths = coordinate_paths(model)
    coords = list(paths)
    q = np.column_stack([states[:, _column(state_names, f"{paths[c]}/value")] for c in coords])
    qdot = np.column_stack([states[:, _column(state_names, f"{paths[c]}/speed")] for c in coords])
    forceset = {model.getActuators().get(k).getName(): model.getActuators().get(k)
                .getAbsolutePathString() for k in range(model.getActuators().getSize())}
    act = np.column_stack([states[:, _column(state_names, f"{forceset[m]}/activation")]
                           for m in muscles])
    exc = np.column_stack([controls[:, _column(control_names, forceset[m])] for m in muscles])
    n = len(time)
    torque = np.zeros((n, len(device)))
    speed = np.zeros((n, len(device)))
    for j, name in enumerate(device):
        torque[:, j] = controls[:, _column(control_names, forceset[name])] * task.torque_reference
        speed[:, j] = qdot[:, coords.index(task.coordinate_of(name.removeprefix("exo_")))]
    return time, coords, q, qdot, act, exc, torque, speed


def initial_guess(task: Task, model, solver, settings: SolverSettings, previous=None):
    """A warm start from ``previous`` (a neighbouring solve's MocoTrajectory) or the static
    guess of ``task.guess``: ``"grounded"`` (:func:`.problem.grounded_guess`, feet on the
    floor, base balanced) or ``"linear"`` (:func:`.problem.linear_guess`; with a free
    pelvis its height puts the feet on the floor at both ends)."""
    n_times = settings.num_grid_points()
    if task.guess == "grounded":
        guess = grounded_guess(task, model, solver, n_times, task.floating)
        return warm_guess(guess, previous) if previous is not None else guess
    heights = None
    if task.pelvis == "free":
        cs = model.getCoordinateSet()
        state = model.initSystem()
        poses = []
        for which in ("initial", "final"):
            poses.append({cs.get(k).getName(): pose_at(task, cs.get(k).getName(), which,
                                                       cs.get(k).getValue(state))
                          for k in range(cs.getSize()) if cs.get(k).getName() != "pelvis_ty"})
        heights = {"pelvis_ty": tuple(foot_on_floor_height(model, p, penetration=GUESS_PENETRATION)
                                      for p in poses)}
    guess = linear_guess(task, model, solver, n_times, heights)
    return warm_guess(guess, previous) if previous is not None else guess


def reserved_coordinates(task: Task, settings: SolverSettings) -> tuple:
    """The coordinates that get a reserve in a helper solve: the floating base (none with a
    welded pelvis), or with ``settings.reserves = "all"`` every coordinate the task sets."""
    if settings.reserves == "all":
        return tuple(sorted(set(task.initial) | set(task.final) | set(task.bounds)))
    return task.floating if task.pelvis == "free" else ()


def write_ipopt_options(workdir: Path, settings: SolverSettings) -> None:
    """``workdir/ipopt.opt`` with ``settings.ipopt_options`` (IPOPT reads the file from
    the folder it runs in), or no such file without options."""
    path = Path(workdir) / "ipopt.opt"
    if settings.ipopt_options:
        path.write_text("".join(f"{k} {v}\n" for k, v in settings.ipopt_options))
    elif path.exists():
        path.unlink()


def task_study(task: Task, caps: dict, settings: SolverSettings, workdir: Path, stage=None,
               hold_rest: bool = True):
    """(model, muscles, device, MocoStudy, solver, settings) of one solve of
    :func:`solve_task` (``caps`` as :func:`.problem.device_caps` returns them), before its
    guess is set. A rest start is held in equilibrium only in the task's own solves with
    ``hold_rest`` (:func:`.problem.build_study`); helper stages leave it free."""
    reserves = reserved_coordinates(task, settings) if stage and math.isfinite(stage[0]) else ()
    if stage:
        settings = settings.for_stage()
    model, muscles, device = build_model(task, caps, workdir, reserves, settings.reserve_force)
    static = None
    if stage and stage[1] > 0:
        _, solver = build_study(task, model, muscles, device, settings)
        static = initial_guess(task, model, solver, settings)
    study, solver = build_study(task, model, muscles, device, settings, stage, static,
                                hold_rest=hold_rest and not stage)
    return model, muscles, device, study, solver, settings


def solve_task(task: Task, caps, settings: SolverSettings, workdir: Path, previous=None,
               stage=None, hold_rest: bool = True):
    """Solve ``task`` with the device ``caps`` (see :func:`.problem.device_caps`): returns
    (:class:`PredictResult`, the MocoSolution for warm starts). ``stage``: a helper solve's
    (reserve weight, tracking weight) of :attr:`SolverSettings.stages`, solved at the
    helpers' settings (:meth:`SolverSettings.for_stage`): the task with reserves
    (:func:`reserved_coordinates`, none at an infinite weight) and a term tracking the
    static guess's coordinates (:func:`.problem.build_study`); None: the task itself.
    ``hold_rest`` False: the task with its rest start's activations free
    (:func:`task_study`)."""
    from paretoexo.opensim.model import working_folder

    workdir = Path(workdir).resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    caps = device_caps(task, caps)
    model, muscles, device, study, solver, settings = task_study(task, caps, settings, workdir,
                                                                 stage, hold_rest)
    solver.setGuess(initial_guess(task, model, solver, settings, previous))
    write_ipopt_options(workdir, settings)
    started = _time.perf_counter()
    with working_folder(workdir):       # Moco's delete_this_to_stop_optimization file
        solution = study.solve()
    solve_seconds = _time.perf_counter() - started
    if not solution.success():
        solution.unseal()
    solution.write(str(workdir / "solution.sto"))
    model_file = workdir / "predict_model.osim"
    model.printToXML(str(model_file))
    time, coords, q, qdot, act, exc, torque, speed = read_solution(task, model, muscles,
                                                                    device, solution)
    started = _time.perf_counter()
    per_muscle, basal = probe_rates(model_file, time, coords, q, qdot, muscles, act, exc)
    probe_seconds = _time.perf_counter() - started
    mass = task.mass or float(model.getTotalMass(model.initSystem()))
    result = PredictResult(
        caps=caps, time=time, coordinates=coords, q=q, qdot=qdot, muscles=muscles,
        activation=act, excitation=exc, actuators=active_actuators(task, caps),
        device_torque=torque, device_speed=speed, per_muscle_W=per_muscle, basal_W=basal,
        mass=mass, success=bool(solution.success()), status=str(solution.getStatus()),
        iterations=int(solution.getNumIterations()), objective=float(solution.getObjective()),
        solve_seconds=solve_seconds, probe_seconds=probe_seconds,
        warm_started=previous is not None, options=settings.record())
    return result, solution


def probe_rates(model_file, time, coords, q, qdot, muscles, act, exc):
    """Per-muscle and basal rates (W) of OpenSim's Umberger probe (module docstring)."""
    from paretoexo.opensim.energetics import energetics_parameters
    from paretoexo.opensim.probe import opensim_probe

    sigma, ratio, _ = energetics_parameters(model_file, muscles)
    probe = opensim_probe(model_file, time, coords, q, qdot, muscles, np.clip(act, 0, 1),
                          np.clip(exc, 0, 1), sigma, ratio, rigid_tendon=True)
    return probe.per_muscle, probe.basal


def cap_label(caps: dict) -> str:
    """``unassisted``, ``ideal`` or ``hip40_knee40_ankle40`` (N m)."""
    if all(c == 0 for c in caps.values()):
        return "unassisted"
    if all(math.isinf(c) for c in caps.values()):
        return "ideal"
    return "_".join(f"{j}{c:g}" for j, c in caps.items())
