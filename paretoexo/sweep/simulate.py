"""One simulation: solve a design point on a trial and score it (METHOD.md sections 3-5).

This module and :mod:`paretoexo.sweep.scores` decide a simulation's result; the study cache
keys on their source (and the solver's), not on the writers'.
"""
from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass

import numpy as np

from paretoexo.core.device import actuator_coordinate
from paretoexo.errors import SolverError
from paretoexo.io.storage import npz_bytes
from paretoexo.sweep.points import DesignPoint
from paretoexo.sweep.scores import PowerScores, device_power, muscle_impulse, reserve_use

#: The profile grid: 0, 1, ..., 100 % of the cycle.
PERCENT = np.linspace(0.0, 100.0, 101)


@dataclass
class PointResult:
    """Everything the sweep keeps of one design point."""

    point: DesignPoint
    metabolic_W_per_kg: float           # whole body: muscles + basal
    muscle_metabolic_W_per_kg: float    # muscles only
    power: PowerScores | None
    reserve_rms_Nm: float
    reserve_max_Nm: float
    leans_on_reserves: bool
    muscle_impulse: dict[str, float]    # N s
    objective: float
    percent: np.ndarray                 # 0..100
    actuator_names: list[str]
    torque_profile: np.ndarray          # (101 x actuators) N m, actuator space
    joint_profile: np.ndarray           # (101 x actuators) N m, joint space
    net_moments: np.ndarray             # (101 x actuators) N m, ID net moments on the joints
    joint_loads: dict | None = None     # paretoexo.loads.metrics figures; None: not computed

    def relabelled(self, point: DesignPoint) -> "PointResult":
        """The same result presented as ``point`` (same configuration and caps, its label)."""
        from dataclasses import replace

        return replace(self, point=point)

    def metabolic(self, basal: bool) -> float:
        """The metabolic rate f1 is scored on: whole body (``basal``) or muscles only, W/kg."""
        return self.metabolic_W_per_kg if basal else self.muscle_metabolic_W_per_kg


def simulate(trial, point: DesignPoint, solve_options=None, metabolic_options=None,
             joint_loads: bool = False, loads_cache=None) -> PointResult:
    """Solve one design point and score it (METHOD.md sections 3-5); with ``joint_loads``,
    also its hip and knee joint loads (:func:`paretoexo.loads.metrics.point_loads`, the
    trial's reaction map cached in ``loads_cache``)."""
    from paretoexo.core.solve import solve

    energetics = energetics_options(metabolic_options)
    sol = solve(trial, config=point.config, caps=point.caps, **dict(solve_options or {}))
    return with_loads(score(trial, point, sol, energetics), trial, sol, joint_loads,
                      loads_cache)


def with_loads(result: PointResult, trial, sol, joint_loads: bool, loads_cache=None
               ) -> PointResult:
    """``result`` with its joint-load figures where ``joint_loads`` asks for them."""
    if not joint_loads:
        return result
    from paretoexo.loads.metrics import point_loads

    result.joint_loads = point_loads(trial, sol, loads_cache)
    return result


def simulate_points(trial, points, solve_options=None, metabolic_options=None,
                    joint_loads: bool = False, loads_cache=None
                    ) -> list[PointResult | SolverError]:
    """Solve and score many design points of one trial: the points of each configuration in
    one batched solve (:func:`paretoexo.core.solve.solve_batch`), each result equal to
    :func:`simulate`'s within the solver tolerance. A point whose solve fails is reported in
    its place as the :class:`SolverError`. ``joint_loads``, ``loads_cache``: as
    :func:`simulate`."""
    from paretoexo.core.solve import solve_batch

    energetics = energetics_options(metabolic_options)
    out: list = [None] * len(points)
    by_config: dict[str, list[int]] = {}
    for i, point in enumerate(points):
        by_config.setdefault(point.config, []).append(i)
    for config, members in by_config.items():
        sols = solve_batch(trial, config, [points[i].caps for i in members],
                           **dict(solve_options or {}))
        for i, sol in zip(members, sols):
            out[i] = sol if isinstance(sol, SolverError) else with_loads(
                score(trial, points[i], sol, energetics), trial, sol, joint_loads, loads_cache)
    return out


def energetics_options(metabolic_options=None):
    """The :class:`~paretoexo.core.metabolics.EnergeticsOptions` of ``metabolic_options``
    (validated as :func:`paretoexo.core.metabolics.metabolic_rate` does), basal rate on:
    one energetics evaluation then gives both the whole-body and the muscles-only rate."""
    from paretoexo.core.metabolics import EnergeticsOptions
    from paretoexo.options import validate_metabolic_options

    opts = validate_metabolic_options(dict(metabolic_options or {}, basal=True),
                                      source="metabolic_rate()", warn=False)
    opts.pop("basal")
    return EnergeticsOptions(basal_rate_on=True, **opts)


def score(trial, point: DesignPoint, sol, energetics) -> PointResult:
    """The scores of one solved design point (METHOD.md section 5): whole-body and
    muscles-only metabolic rate (one Umberger/Uchida evaluation, ``energetics``), device
    power, reserve use, muscle impulse and the torque profiles."""
    from paretoexo.core.metabolics import metabolics

    rates = metabolics(trial, sol.activations, getattr(sol, "excitations", None),
                       options=energetics, fibres=sol.fibres)
    rms, rmax, leans = reserve_use(sol)
    names = list(sol.actuators)
    if names:
        power = device_power(trial.time, sol.device_torques, sol.actuator_velocities, names,
                             trial.mass, point.caps)
        torque_profile = trial.at_percent(sol.device_torques, PERCENT)
        joint_cols = [trial.coordinate_index(actuator_coordinate(n)) for n in names]
        joint_profile = trial.at_percent(sol.device_joint_torques[:, joint_cols], PERCENT)
        net = trial.at_percent(trial.moments[:, joint_cols], PERCENT)
    else:
        power = None
        torque_profile = joint_profile = net = np.zeros((len(PERCENT), 0))
    return PointResult(point=point, metabolic_W_per_kg=float(rates.whole_body_average_per_kg),
                       muscle_metabolic_W_per_kg=float(rates.muscles_average_per_kg),
                       power=power,
                       reserve_rms_Nm=rms, reserve_max_Nm=rmax, leans_on_reserves=leans,
                       muscle_impulse=muscle_impulse(trial.time, trial.muscles, sol.muscle_forces),
                       objective=float(sol.objective), percent=PERCENT.copy(),
                       actuator_names=names, torque_profile=torque_profile,
                       joint_profile=joint_profile, net_moments=net)


# -- a point result as bytes (the study cache; no pickle) ----------------------------------

_ARRAYS = ("percent", "torque_profile", "joint_profile", "net_moments")


def _scalars(result: PointResult) -> dict:
    loads = {} if result.joint_loads is None else {"joint_loads": result.joint_loads}
    return {**loads,
        "point": asdict(result.point),
        "metabolic_W_per_kg": result.metabolic_W_per_kg,
        "muscle_metabolic_W_per_kg": result.muscle_metabolic_W_per_kg,
        "power": None if result.power is None else asdict(result.power),
        "reserve_rms_Nm": result.reserve_rms_Nm, "reserve_max_Nm": result.reserve_max_Nm,
        "leans_on_reserves": result.leans_on_reserves,
        "muscle_impulse": result.muscle_impulse, "objective": result.objective,
        "actuator_names": result.actuator_names,
    }


def point_result_digest(result: PointResult) -> str:
    """sha256 of a result's content (its scalars as canonical JSON and its arrays' bytes),
    independent of how the ``.npz`` was compressed or when it was written."""
    import hashlib

    h = hashlib.sha256(json.dumps(_scalars(result), sort_keys=True).encode())
    for k in _ARRAYS:
        a = np.ascontiguousarray(getattr(result, k), dtype=float)
        h.update(f"{k}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def point_result_to_bytes(result: PointResult, extra: dict | None = None) -> bytes:
    """A point result as ``.npz`` bytes: scalars as JSON metadata (with ``extra``), arrays as
    arrays."""
    meta = {**_scalars(result), **(extra or {})}
    return npz_bytes({"__metadata__": np.array(json.dumps(meta, sort_keys=True)),
                      **{k: getattr(result, k) for k in _ARRAYS}})


def point_result_from_bytes(payload: bytes) -> tuple[PointResult, dict]:
    """The inverse of :func:`point_result_to_bytes`: the result and its whole metadata."""
    with np.load(io.BytesIO(payload), allow_pickle=False) as npz:
        meta = json.loads(str(npz["__metadata__"]))
        arrays = {k: npz[k] for k in _ARRAYS}
    power = None if meta["power"] is None else PowerScores(**meta["power"])
    result = PointResult(point=DesignPoint(**meta["point"]),
                         metabolic_W_per_kg=meta["metabolic_W_per_kg"],
                         muscle_metabolic_W_per_kg=meta["muscle_metabolic_W_per_kg"],
                         power=power, reserve_rms_Nm=meta["reserve_rms_Nm"],
                         reserve_max_Nm=meta["reserve_max_Nm"],
                         leans_on_reserves=meta["leans_on_reserves"],
                         muscle_impulse=meta["muscle_impulse"], objective=meta["objective"],
                         actuator_names=meta["actuator_names"],
                         joint_loads=meta.get("joint_loads"), **arrays)
    return result, meta
