"""The scores of one solved design point (METHOD.md section 5): f1, f2 and what a designer
reads beside them (peak power and torque, time at the cap, reserve use, muscle impulse)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paretoexo.core.device import JOINTS, actuator_joint


@dataclass
class PowerScores:
    """Device power criteria of one solution, W/kg (body mass), both legs summed."""

    power: dict[str, float]            # f2 per joint: (1/(m T)) int |tau omega| dt
    total_power: float                  # f2
    peak_positive_power: dict[str, float]
    peak_torque: dict[str, float]       # N m, max over both legs
    rms_torque: dict[str, float]        # N m, RMS over the cycle and both legs
    fraction_at_cap: dict[str, float]   # fraction of frames any side of the joint is at its cap


def device_power(time, torques, velocities, names, mass, caps=None,
                 cap_tolerance: float = 1e-6) -> PowerScores:
    """f2 = (1 / (m T)) * integral |tau * omega| dt per joint (METHOD.md section 5).

    ``torques`` and ``velocities`` are in actuator space (n x actuators): for a bi-articular
    device the knee actuator's velocity is hip + knee velocity. The peak positive power is
    the maximum over the cycle of the summed positive power of a joint's actuators.
    """
    time = np.asarray(time, float)
    duration = time[-1] - time[0]
    torques = np.asarray(torques, float)
    power_t = torques * np.asarray(velocities, float)
    out = {k: {} for k in ("power", "peak", "ptorque", "rms", "atcap")}
    for joint in JOINTS:
        cols = [i for i, n in enumerate(names) if actuator_joint(n) == joint]
        if not cols:
            continue
        p = power_t[:, cols]
        tau = torques[:, cols]
        out["power"][joint] = float(np.trapezoid(np.abs(p).sum(axis=1), time)) / (mass * duration)
        out["peak"][joint] = float(np.clip(p, 0, None).sum(axis=1).max()) / mass
        out["ptorque"][joint] = float(np.abs(tau).max())
        out["rms"][joint] = float(np.sqrt(np.mean(tau ** 2)))
        cap = None if caps is None else caps.get(joint)
        if cap is None:
            out["atcap"][joint] = 0.0
        else:
            at = np.abs(tau) >= cap - cap_tolerance * max(cap, 1.0)
            out["atcap"][joint] = float(np.mean(at.any(axis=1)))
    return PowerScores(out["power"], float(sum(out["power"].values())), out["peak"],
                       out["ptorque"], out["rms"], out["atcap"])


def reserve_use(solution) -> tuple[float, float, bool]:
    """RMS and max |reserve| (N m) over the coordinates muscles or the device act on (the
    others are carried by residual actuators by construction), and the solver's flag."""
    cols = [solution.coordinates.index(c) for c in solution.coupled_coordinates]
    reserves = np.asarray(solution.reserves, float)[:, cols]
    if reserves.size == 0:
        return 0.0, 0.0, False
    return (float(np.sqrt(np.mean(reserves ** 2))), float(np.abs(reserves).max()),
            solution.leans_on_reserves)


def muscle_impulse(time, muscles, forces) -> dict[str, float]:
    """Integral of each muscle's tendon force over the cycle (N s)."""
    impulses = np.trapezoid(np.asarray(forces, float), np.asarray(time, float), axis=0)
    return dict(zip(muscles, impulses.tolist()))
