"""The predictive task and the solver settings, as data (``studies/predict_*.toml``).

A task is a MocoStudy set-up (seed ``squat-to-stand-predictive.txt`` Sec. 2.2): a model,
a duration T, the coordinates' initial and final values (Eq. 8-9) and bounds (Eq. 4), the
device (one OpenSim ``CoordinateActuator`` per assisted joint and side, torque
``tau = u tau_ref``, Eq. 1, with ``|tau| <= cap``, Eq. 6) and the cost weights of Eq. 2.
Angles are given in degrees in the file and held in radians here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from paretoexo.errors import InputError

#: Joint name -> the model coordinate stem (``<stem>_<side>``) of its CoordinateActuator.
JOINT_COORDINATES = {"hip": "hip_flexion", "knee": "knee_angle", "ankle": "ankle_angle"}
PELVIS_MODES = ("welded", "free")
MUSCLE_COSTS = ("activation", "excitation")
GUESSES = ("linear", "grounded")
INITIAL_BASES = ("free", "at-rest")
SWEEP_ORDERS = ("unassisted-first", "continuation", "rising")
#: Moco's transcriptions: the Lobatto ones (trapezoidal, Hermite-Simpson) and the
#: pseudospectral Legendre-Gauss and Legendre-Gauss-Radau of degree 1-9 per mesh interval.
TRANSCRIPTIONS = (("hermite-simpson", "trapezoidal")
                  + tuple(f"legendre-gauss-{d}" for d in range(1, 10))
                  + tuple(f"legendre-gauss-radau-{d}" for d in range(1, 10)))
HESSIANS = ("limited-memory", "exact")


@dataclass(frozen=True)
class SolverSettings:
    """MocoCasADiSolver settings (``set_num_mesh_intervals``, ``set_optim_*``)."""

    num_mesh_intervals: int = 10
    convergence_tolerance: float = 1e-2
    constraint_tolerance: float = 1e-3
    max_iterations: int = 1000
    transcription: str = "hermite-simpson"
    hessian: str = "limited-memory"
    parallel: int = 1
    multibody_dynamics_mode: str = "implicit"  # or "explicit"
    sparsity_detection: str = "random"        # of the NLP's Jacobian; "none": dense
    finite_difference_scheme: str = "forward"  # or "central"
    print_level: int = 0            # IPOPT's print level (0 silent, 5 every iteration)
    scale_variables_using_bounds: bool = False  # Moco: each NLP variable scaled by its bounds
    #: Helper solves before the task's own, each warm-started from the one before and the
    #: task's solve from the last (.sweep.staged_start): ((reserve_weight, tracking_weight),
    #: ...), the cost of the floating base's reserves ``reserve_weight (F / reserve_force)^2``
    #: (inf: no reserves) and a weight on tracking the static guess's coordinates, each at
    #: the settings of :meth:`for_stage`. Empty: no helper solves.
    stages: tuple = ()
    reserve_force: float = 100.0    # optimal force of the helper solves' reserves (N, N m)
    reserves: str = "floating"      # the helper solves' reserved coordinates: "floating", "all"
    #: The helper solves' own settings over these ((name, value), ...; ``[...solver.stage]``
    #: in the file), e.g. (("max_iterations", 150),): a helper is a guess, not a result.
    stage_solver: tuple = ()
    #: IPOPT options written to ``ipopt.opt`` in the solve folder (IPOPT reads that file),
    #: e.g. (("mu_strategy", "monotone"), ("mu_init", 1e-4)); empty: Moco's defaults.
    ipopt_options: tuple = ()
    #: Rounds of mesh refinement after a solve of the sweep whose motion is not resolved
    #: in time (:func:`paretoexo.predict.sweep.refined_solve`); 0: none.
    refine_rounds: int = 0
    #: With a rest start held in equilibrium (``initial_base = "at-rest"``), one more helper
    #: before the first solve of the sweep: the task's own problem with the initial
    #: activations and controls free, at these settings, its mesh refined like a result's
    #: (:func:`paretoexo.predict.sweep.staged_start`); the first solve starts from it on
    #: its mesh.
    free_rest_helper: bool = False
    #: The mesh as interval ends in fractions of the duration (0, ..., 1), ascending
    #: (``MocoCasADiSolver.setMesh``), set by mesh refinement, not in a file; empty:
    #: ``num_mesh_intervals`` equal intervals.
    mesh: tuple = ()

    def record(self) -> dict:
        return dict(self.__dict__)

    def with_mesh(self, mesh) -> "SolverSettings":
        """These settings on ``mesh`` (interval ends in fractions of the duration)."""
        mesh = tuple(float(x) for x in mesh)
        if len(mesh) < 2 or mesh[0] != 0.0 or mesh[-1] != 1.0 \
                or any(b <= a for a, b in zip(mesh, mesh[1:])):
            raise ValueError(f"a mesh runs from 0 to 1, ascending; got {mesh[:3]}...{mesh[-3:]}")
        return replace(self, mesh=mesh, num_mesh_intervals=len(mesh) - 1)

    def mesh_points(self) -> np.ndarray:
        """The interval ends in fractions of the duration (uniform without :attr:`mesh`)."""
        if self.mesh:
            return np.array(self.mesh)
        return np.linspace(0.0, 1.0, int(self.num_mesh_intervals) + 1)

    def num_grid_points(self) -> int:
        """The times of the transcription's grid over ``num_mesh_intervals`` intervals:
        trapezoidal N + 1, Hermite-Simpson 2N + 1 (the midpoints), Legendre-Gauss of degree
        d N (d + 1) + 1 (d interior points), Legendre-Gauss-Radau N d + 1 (the last of its
        d points is the interval's end)."""
        n = int(self.num_mesh_intervals)
        if self.transcription == "trapezoidal":
            return n + 1
        if self.transcription == "hermite-simpson":
            return 2 * n + 1
        degree = int(self.transcription.rsplit("-", 1)[1])
        if self.transcription.startswith("legendre-gauss-radau-"):
            return n * degree + 1
        return n * (degree + 1) + 1

    def for_stage(self) -> "SolverSettings":
        """The settings of a helper solve: these with :attr:`stage_solver` over them."""
        return replace(self, **dict(self.stage_solver))


@dataclass(frozen=True)
class Task:
    """One predictive task (module docstring). ``initial``/``final``/``bounds`` map a
    coordinate name to radians (m for translations); ``joints`` and ``sides`` name the
    device's actuators ``<joint>_<side>``; ``torque_reference`` is tau_ref of Eq. 1 (N m)
    and the device's cost is ``device_weight * (tau / tau_ref)^2``."""

    name: str
    model: Path
    pelvis: str
    duration: float
    initial: dict
    final: dict
    bounds: dict
    joints: tuple[str, ...]
    sides: tuple[str, ...]
    torque_reference: float = 1.0
    device_weight: float = 1.0
    muscle_weight: float = 1.0
    muscle_cost: str = "activation"
    excitation_weight: float = 0.0
    model_actuator_weight: float = 1.0
    max_isometric_force_scale: float = 1.0
    active_width: float = 1.0
    passive: bool = True
    mass: float | None = None          # body mass (kg); None: the model's
    guess: str = "linear"              # the static guess: "linear" or "grounded"
    floating: tuple[str, ...] = ("pelvis_tilt", "pelvis_tx", "pelvis_ty")  # tilt, fwd, up
    #: The floating base's initial tilt and height: "free" (within the task's initial
    #: ranges) or "at-rest" (the statics of the initial pose standing on the contacts,
    #: :func:`paretoexo.predict.rest.rest_on_contacts`).
    initial_base: str = "free"
    #: Contact spheres whose centres stay within ``planted_slip`` (m) of their initial x
    #: and whose lowest points stay within it of the floor: the feet neither step, slide
    #: nor lift off (:func:`paretoexo.predict.problem.add_planted`).
    planted: tuple[str, ...] = ()
    planted_slip: float = 0.005
    sweep_order: str = "unassisted-first"  # "continuation", "rising" (.sweep.sweep_caps)
    source: str = "<task>"

    def actuators(self) -> list[str]:
        return [f"{j}_{s}" for s in self.sides for j in self.joints]

    def coordinate_of(self, actuator: str) -> str:
        joint, _, side = actuator.partition("_")
        return f"{JOINT_COORDINATES[joint]}_{side}"

    def record(self) -> dict:
        """The task as a solve sees it (the sweep's order is not part of a solve)."""
        doc = {k: v for k, v in self.__dict__.items()
               if k not in ("source", "model", "sweep_order")}
        doc["model"] = self.model.name
        return doc


def _number(source, field_name, value, *, positive=False, minimum=None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise InputError(source, field_name, f"is {value!r}; expected a number")
    if positive and not value > 0:
        raise InputError(source, field_name, f"is {value!r}; expected a positive number")
    if minimum is not None and value < minimum:
        raise InputError(source, field_name, f"is {value!r}; expected at least {minimum}")
    return float(value)


def _choice(source, field_name, value, allowed) -> str:
    if value not in allowed:
        raise InputError(source, field_name, f"is {value!r}; expected one of "
                         f"{', '.join(allowed)}")
    return value


def _angles(source, section: str, doc) -> dict:
    """A table of coordinate values in degrees (m for names ending _tx/_ty/_tz) -> SI."""
    if not isinstance(doc, dict):
        raise InputError(source, section, "expected a table of coordinate = value")
    out = {}
    for name, value in doc.items():
        where = f"{section}.{name}"
        if isinstance(value, list):
            if len(value) != 2:
                raise InputError(source, where, f"is {value!r}; expected [lower, upper]")
            lo, hi = (_number(source, where, v) for v in value)
            if not lo < hi:
                raise InputError(source, where, f"is {value!r}; expected lower < upper")
            out[name] = tuple(_si(name, v) for v in (lo, hi))
        else:
            out[name] = _si(name, _number(source, where, value))
    return out


def _si(name: str, value: float) -> float:
    return value if name.rsplit("_", 1)[-1] in ("tx", "ty", "tz") else math.radians(value)


def check_pose_in_bounds(task: Task) -> None:
    """Every initial and final value inside its coordinate's bounds (Eq. 4, 8, 9)."""
    for which, pose in (("initial", task.initial), ("final", task.final)):
        for name, value in pose.items():
            if isinstance(value, tuple):
                continue
            lo, hi = task.bounds.get(name, (-math.inf, math.inf))
            if not lo - 1e-12 <= value <= hi + 1e-12:
                raise InputError(task.source, f"{which}.{name}",
                                 f"is {math.degrees(value):g} deg; outside bounds "
                                 f"[{math.degrees(lo):g}, {math.degrees(hi):g}] deg")


def parse_caps(source, field_name, values) -> list[float]:
    """Torque bounds of a sweep in N m: non-negative numbers, ``"inf"`` for uncapped."""
    if not isinstance(values, list) or not values:
        raise InputError(source, field_name, f"is {values!r}; expected a non-empty list of "
                         "torque bounds in N m (\"inf\" for uncapped)")
    out = []
    for k, v in enumerate(values):
        v = math.inf if v == "inf" else v
        cap = _number(source, f"{field_name}[{k}]", v)
        if cap < 0:
            raise InputError(source, f"{field_name}[{k}]",
                             f"is {v!r}; expected a non-negative torque in N m")
        out.append(cap)
    return out


def parse_stages(source, values) -> tuple:
    """``[{reserve_weight = w, tracking_weight = v}, ...]`` -> ((w, v), ...); w > 0, v >= 0;
    ``w = "inf"``: reserves that cannot be afforded, i.e. none (the task's own problem at
    the helpers' settings, :attr:`SolverSettings.stage_solver`)."""
    if not isinstance(values, list):
        raise InputError(source, "solver.stages", f"is {values!r}; expected a list of "
                         "{reserve_weight = ..., tracking_weight = ...} tables")
    out = []
    for k, stage in enumerate(values):
        where = f"solver.stages[{k}]"
        if not isinstance(stage, dict) or set(stage) - {"reserve_weight", "tracking_weight"} \
                or "reserve_weight" not in stage:
            raise InputError(source, where, f"is {stage!r}; expected {{reserve_weight = ..., "
                             "tracking_weight = ...}")
        weight = stage["reserve_weight"]
        out.append((math.inf if weight == "inf" else
                    _number(source, f"{where}.reserve_weight", weight, positive=True),
                    _number(source, f"{where}.tracking_weight",
                            stage.get("tracking_weight", 0.0), minimum=0.0)))
    return tuple(out)


def parse_ipopt_options(source, doc, where: str = "solver") -> tuple:
    """A table of IPOPT options (name = number or word) -> sorted ((name, value), ...)."""
    if not isinstance(doc, dict):
        raise InputError(source, f"{where}.ipopt_options", f"is {doc!r}; expected a table of "
                         "IPOPT option = value")
    for name, value in doc.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)) \
                or not str(name).replace("_", "").isalnum():
            raise InputError(source, f"{where}.ipopt_options.{name}",
                             f"is {value!r}; expected a number or a word")
    return tuple(sorted(doc.items()))


def solver_settings(source, doc: dict | None, where: str = "solver") -> SolverSettings:
    """:class:`SolverSettings` from a ``[solver]`` table (errors name ``where.<field>``);
    its ``stage`` table holds the helper solves' own settings, checked the same way, each
    replacing the table's (an ``ipopt_options`` table there replaces the whole table)."""
    doc = dict(doc or {})
    known = set(SolverSettings.__dataclass_fields__) - {"stage_solver", "mesh"}
    stage = doc.pop("stage", None) if where == "solver" else None
    raw = dict(doc)
    for key in doc:
        if key not in known:
            raise InputError(source, f"{where}.{key}", f"unknown; expected one of "
                             f"{', '.join(sorted(known | ({'stage'} if where == 'solver' else set())))}")
    if "stages" in doc:
        doc["stages"] = parse_stages(source, doc["stages"])
    if "ipopt_options" in doc:
        doc["ipopt_options"] = parse_ipopt_options(source, doc["ipopt_options"], where)
    s = SolverSettings(**doc)
    _number(source, f"{where}.reserve_force", s.reserve_force, positive=True)
    _choice(source, f"{where}.reserves", s.reserves, ("floating", "all"))
    _number(source, f"{where}.num_mesh_intervals", s.num_mesh_intervals, minimum=2)
    _number(source, f"{where}.convergence_tolerance", s.convergence_tolerance, positive=True)
    _number(source, f"{where}.constraint_tolerance", s.constraint_tolerance, positive=True)
    _number(source, f"{where}.max_iterations", s.max_iterations, minimum=1)
    _number(source, f"{where}.refine_rounds", s.refine_rounds, minimum=0)
    _number(source, f"{where}.parallel", s.parallel, minimum=0)
    _number(source, f"{where}.print_level", s.print_level, minimum=0)
    for flag in ("scale_variables_using_bounds", "free_rest_helper"):
        if not isinstance(getattr(s, flag), bool):
            raise InputError(source, f"{where}.{flag}",
                             f"is {getattr(s, flag)!r}; expected true or false")
    _choice(source, f"{where}.transcription", s.transcription, TRANSCRIPTIONS)
    _choice(source, f"{where}.hessian", s.hessian, HESSIANS)
    _choice(source, f"{where}.multibody_dynamics_mode", s.multibody_dynamics_mode,
            ("implicit", "explicit"))
    _choice(source, f"{where}.sparsity_detection", s.sparsity_detection,
            ("none", "random", "initial-guess"))
    _choice(source, f"{where}.finite_difference_scheme", s.finite_difference_scheme,
            ("forward", "central", "backward"))
    if stage is not None:
        if not isinstance(stage, dict):
            raise InputError(source, f"{where}.stage", f"is {stage!r}; expected a table of "
                             "solver settings for the helper solves")
        for key in ("stages", "stage"):
            if key in stage:
                raise InputError(source, f"{where}.stage.{key}", "not a helper solve's "
                                 "setting; expected it in the solver table")
        checked = solver_settings(source, {**raw, **stage}, f"{where}.stage")
        s = replace(s, stage_solver=tuple(sorted((k, getattr(checked, k)) for k in stage)))
    return s


def task_from(source, doc: dict, data_root: Path) -> Task:
    """A :class:`Task` from a ``[task.NAME]`` table; ``model`` is relative to the raw-data
    folder (``paretoexo.config.data_dir``) unless absolute."""
    doc = dict(doc)
    name = doc.pop("name", "task")
    for key in ("model", "duration", "initial", "final", "joints", "sides"):
        if key not in doc:
            raise InputError(source, f"task.{name}.{key}", "missing")
    model = Path(doc.pop("model"))
    model = model if model.is_absolute() else Path(data_root) / model
    if not model.is_file():
        raise InputError(source, f"task.{name}.model", f"no such model file {model}")
    joints = tuple(doc.pop("joints"))
    for j in joints:
        _choice(source, f"task.{name}.joints", j, tuple(JOINT_COORDINATES))
    sides = tuple(doc.pop("sides"))
    for s in sides:
        _choice(source, f"task.{name}.sides", s, ("r", "l"))
    planted = doc.pop("planted", [])
    if not isinstance(planted, list) or not all(isinstance(n, str) for n in planted):
        raise InputError(source, f"task.{name}.planted", f"is {planted!r}; expected a list "
                         "of the model's contact sphere names")
    floating = tuple(doc.pop("floating", Task.floating))
    if len(floating) != 3 or not all(isinstance(f, str) for f in floating):
        raise InputError(source, f"task.{name}.floating", f"is {floating!r}; expected the "
                         "base's [tilt, forward, height] coordinate names")
    known = set(Task.__dataclass_fields__) - {"name", "model", "joints", "sides", "source"}
    for key in doc:
        if key not in known:
            raise InputError(source, f"task.{name}.{key}", f"unknown; expected one of "
                             f"{', '.join(sorted(known))}")
    task = Task(name=name, model=model, joints=joints, sides=sides, source=str(source),
                pelvis=_choice(source, f"task.{name}.pelvis", doc.pop("pelvis", "welded"),
                               PELVIS_MODES),
                duration=_number(source, f"task.{name}.duration", doc.pop("duration"),
                                 positive=True),
                initial=_angles(source, f"task.{name}.initial", doc.pop("initial")),
                final=_angles(source, f"task.{name}.final", doc.pop("final")),
                bounds=_angles(source, f"task.{name}.bounds", doc.pop("bounds", {})),
                muscle_cost=_choice(source, f"task.{name}.muscle_cost",
                                    doc.pop("muscle_cost", "activation"), MUSCLE_COSTS),
                guess=_choice(source, f"task.{name}.guess", doc.pop("guess", "linear"),
                              GUESSES), floating=floating, planted=tuple(planted),
                initial_base=_choice(source, f"task.{name}.initial_base",
                                     doc.pop("initial_base", "free"), INITIAL_BASES),
                sweep_order=_choice(source, f"task.{name}.sweep_order",
                                    doc.pop("sweep_order", "unassisted-first"), SWEEP_ORDERS),
                **{k: _number(source, f"task.{name}.{k}", v, positive=(k in (
                    "torque_reference", "max_isometric_force_scale", "active_width")),
                    minimum=0.0) if k != "passive" else bool(v) for k, v in doc.items()})
    if task.planted and task.initial_base != "at-rest":
        raise InputError(source, f"task.{name}.planted", "needs initial_base = 'at-rest' "
                         "(the initial positions the feet keep)")
    if task.initial_base == "at-rest" and task.pelvis != "free":
        raise InputError(source, f"task.{name}.initial_base", "is 'at-rest'; expected a free "
                         "pelvis (pelvis = \"free\") to stand on the contacts")
    check_pose_in_bounds(task)
    return task
