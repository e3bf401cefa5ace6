"""Actuator modules as data (``designs/actuators/*.toml``) and a design with its module
replaced (METHOD.md section 7; seed paper Sec. III-C, Table I).

A module is a motor: peak motor torque tau_m (N m), rotor inertia J (kg m^2) and, where its
data sheet gives it, its mass m (kg). Geared to a joint cap C it needs the transmission
ratio N = C / tau_m and reflects N^2 J onto the segment it drives
(:meth:`paretoexo.design.designs.Actuator.reflected_inertia`).

Schema (unknown keys are errors)::

    name = "paper-module"             # str, the name a study's [optimize] table uses
    description = "..."               # optional str
    source = "..."                    # required str: the data sheet (or paper) of the numbers
    peak_motor_torque = "2 N m"
    motor_inertia = "5.06e-4 kg m^2"
    mass = "1.5 kg"                   # optional; without it the module can replace only
                                      # one of the same torque and inertia (dm unknown)
    peak_output_torque = "24.8 N m"   # optional, with gear_ratio: a geared module's data
    gear_ratio = 10                   # sheet form; then peak_motor_torque = output / ratio
                                      # (given as well, the two must agree)

A geared module (motor and built-in gear, as catalogue actuators are sold) is the same model:
its rotor inertia J sits behind the built-in ratio g, and the module's output peak torque T_out
= g tau_m, so a cap C needs the external ratio C / T_out and reflects (g C / T_out)^2 J =
(C / tau_m)^2 J onto the segment: N = C / tau_m counts both ratios.

Replacing a design's module (:func:`with_actuator`): every joint gets the new tau_m and J;
the mass changes by dm = m_new - m_old per actuator, added to the segment its
``mounted_on`` names (per side as the design's ``leg_masses`` counts it: one actuator per
joint and side, so one part of dm per ``[actuators.<joint>]`` on a "per leg" file, two on a
"both legs" file), at that segment's mass-weighted centre of mass (the motor's own position
is not in the design files). dm needs both masses; a module without a mass can replace
only a module with the same torque and inertia (then dm = 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from paretoexo.config import designs_dir
from paretoexo.design.designs import (JOINTS, Design, MassPart, Segment, _did_you_mean,
                                      _no_unknown, _require, parse_quantity)
from paretoexo.errors import InputError

#: Relative tolerance for "the same module" (the torque and inertia as written in two files).
SAME_MODULE_RTOL = 1e-9


@dataclass(frozen=True)
class ActuatorModule:
    """One catalogue entry: peak motor torque (N m), rotor inertia (kg m^2), mass (kg or
    None where the designs' segment masses include it)."""

    name: str
    peak_motor_torque: float
    motor_inertia: float
    mass: float | None
    source: str
    description: str = ""
    path: str = "<memory>"
    #: The data sheet's peak torque at the module's output (N m) and built-in gear ratio,
    #: where the entry gives them (None for a bare motor).
    peak_output_torque: float | None = None
    gear_ratio: float | None = None

    def same_motor(self, peak_motor_torque: float, motor_inertia: float) -> bool:
        """Whether this module has the given torque and inertia (within
        :data:`SAME_MODULE_RTOL`)."""
        return (math.isclose(self.peak_motor_torque, peak_motor_torque, rel_tol=SAME_MODULE_RTOL)
                and math.isclose(self.motor_inertia, motor_inertia, rel_tol=SAME_MODULE_RTOL,
                                 abs_tol=1e-15))


def actuators_dir() -> Path:
    """The shipped actuator catalogue."""
    return designs_dir() / "actuators"


def parse_actuator(doc: dict, source="<memory>") -> ActuatorModule:
    """An :class:`ActuatorModule` from a parsed TOML document; errors name ``source``."""
    allowed = {"name", "description", "source", "peak_motor_torque", "motor_inertia", "mass",
               "peak_output_torque", "gear_ratio"}
    _no_unknown(doc, allowed, source, "")
    name = _require(doc, "name", source, "")
    if not isinstance(name, str) or not name.strip():
        raise InputError(source, "name", "expected a non-empty string")
    where = _require(doc, "source", source, "")
    if not isinstance(where, str) or not where.strip():
        raise InputError(source, "source", "expected the data sheet the numbers come from")
    output, ratio = _geared(doc, source)
    if "peak_motor_torque" not in doc and output is None:
        _require(doc, "peak_motor_torque", source, "")
    peak = (parse_quantity(doc["peak_motor_torque"], "N m", source, "peak_motor_torque")
            if "peak_motor_torque" in doc else output / ratio)
    if peak <= 0:
        raise InputError(source, "peak_motor_torque", f"is {peak} N m; must be positive")
    if output is not None and not math.isclose(peak, output / ratio, rel_tol=GEARED_RTOL):
        raise InputError(source, "peak_motor_torque",
                         f"is {peak:g} N m but peak_output_torque / gear_ratio = "
                         f"{output:g} / {ratio:g} = {output / ratio:g} N m")
    inertia = parse_quantity(_require(doc, "motor_inertia", source, ""), "kg m^2", source,
                             "motor_inertia")
    if inertia < 0:
        raise InputError(source, "motor_inertia", "cannot be negative")
    mass = None
    if "mass" in doc:
        mass = parse_quantity(doc["mass"], "kg", source, "mass")
        if mass < 0:
            raise InputError(source, "mass", f"is {mass} kg; a mass cannot be negative")
    return ActuatorModule(name=name, peak_motor_torque=peak, motor_inertia=inertia, mass=mass,
                          source=where, description=str(doc.get("description", "")),
                          path=str(source), peak_output_torque=output, gear_ratio=ratio)


#: Agreement of peak_motor_torque with peak_output_torque / gear_ratio where both are given
#: (the data sheet's rounding: three significant digits).
GEARED_RTOL = 5e-3


def _geared(doc: dict, source) -> tuple[float | None, float | None]:
    """(peak output torque N m, gear ratio) of a geared module's entry, or (None, None);
    one without the other is an error."""
    if "peak_output_torque" not in doc and "gear_ratio" not in doc:
        return None, None
    for key in ("peak_output_torque", "gear_ratio"):
        if key not in doc:
            other = "gear_ratio" if key == "peak_output_torque" else "peak_output_torque"
            raise InputError(source, key, f"missing; {other} needs it (a geared module "
                             "gives both)")
    output = parse_quantity(doc["peak_output_torque"], "N m", source, "peak_output_torque")
    if output <= 0:
        raise InputError(source, "peak_output_torque", f"is {output} N m; must be positive")
    ratio = doc["gear_ratio"]
    if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not math.isfinite(ratio):
        raise InputError(source, "gear_ratio", f"expected a plain number (output to motor "
                         f"speed, e.g. 10 for 10:1); got {ratio!r}")
    if ratio < 1:
        raise InputError(source, "gear_ratio", f"is {ratio}; a reduction is at least 1")
    return output, float(ratio)


def load_actuator(path) -> ActuatorModule:
    """Load one actuator file (``designs/actuators/NAME.toml``)."""
    from paretoexo.io.storage import read_toml

    path = Path(path)
    if not path.is_file():
        raise InputError(path, None, "no such actuator file")
    return parse_actuator(read_toml(path, "an actuator TOML file"), path)


def load_catalogue(folder=None) -> dict[str, ActuatorModule]:
    """Every module of a catalogue folder (default the shipped one), by name; two files
    with one name are an error."""
    folder = Path(folder) if folder is not None else actuators_dir()
    modules: dict[str, ActuatorModule] = {}
    for path in sorted(folder.glob("*.toml")):
        module = load_actuator(path)
        if module.name in modules:
            raise InputError(path, "name", f"'{module.name}' is also the name of "
                             f"{modules[module.name].path}")
        modules[module.name] = module
    return modules


def find_actuator(name: str, catalogue: dict[str, ActuatorModule], source,
                  field: str) -> ActuatorModule:
    """The module called ``name``, or one loaded from ``name`` as a path to a ``.toml``;
    an unknown name is an error listing the catalogue."""
    if name in catalogue:
        return catalogue[name]
    if name.endswith(".toml") and Path(name).is_file():
        return load_actuator(name)
    raise InputError(source, field, f"unknown actuator '{name}'{_did_you_mean(name, catalogue)}"
                     f"; expected one of {', '.join(sorted(catalogue)) or 'none'} "
                     "(designs/actuators/*.toml) or the path of an actuator file")


def design_module(design: Design, catalogue: dict[str, ActuatorModule]) -> ActuatorModule | None:
    """The catalogue module with the design's peak motor torque and inertia, if any."""
    act = design.actuators[JOINTS[0]]
    for module in catalogue.values():
        if module.same_motor(act.peak_motor_torque, act.motor_inertia):
            return module
    return None


def mass_change(design: Design, module: ActuatorModule,
                catalogue: dict[str, ActuatorModule]) -> float:
    """dm = m_new - m_old of one actuator (kg) when ``module`` replaces the design's own."""
    act = design.actuators[JOINTS[0]]
    if module.same_motor(act.peak_motor_torque, act.motor_inertia):
        return 0.0
    old = design_module(design, catalogue)
    if module.mass is None or old is None or old.mass is None:
        missing = (f"'{module.name}' ({module.path}) has no mass" if module.mass is None else
                   f"the design's own module ({act.peak_motor_torque:g} N m, "
                   f"{act.motor_inertia:g} kg m^2) has no catalogue entry with a mass")
        raise InputError(design.path, "actuator", f"cannot be replaced by '{module.name}': "
                         f"{missing}, so the mass change is unknown")
    return module.mass - old.mass


def _segment_with(segment: Segment, mass: float, what: str) -> Segment:
    """``segment`` with one more part of ``mass`` kg at the segment's own centre of mass."""
    if mass == 0.0:
        return segment
    if segment.parts and segment.parts[0].com_offset is not None:
        total = segment.mass
        com = sum(p.mass * p.com_offset for p in segment.parts) / total
        part = MassPart(what=what, mass=mass, com_offset=com,
                        com_from=segment.parts[0].com_from)
    else:
        part = MassPart(what=what, mass=mass)
    return replace(segment, parts=segment.parts + (part,))


def with_actuator(design: Design, module: ActuatorModule,
                  catalogue: dict[str, ActuatorModule] | None = None) -> Design:
    """``design`` with every joint's module replaced by ``module`` (module docstring):
    the new torque and inertia on every actuator, dm per actuator on its ``mounted_on``
    segment. The name becomes ``<design>+<module>`` unless the module is the design's own."""
    catalogue = load_catalogue() if catalogue is None else catalogue
    dm = mass_change(design, module, catalogue)
    act = design.actuators[JOINTS[0]]
    if module.same_motor(act.peak_motor_torque, act.motor_inertia):
        return design
    segments = dict(design.segments)
    # a "per leg" file describes one side (one actuator per joint); a "both legs" file
    # holds totals (two actuators per joint)
    per_file = 2.0 if design.leg_masses == "both legs" else 1.0
    for joint in JOINTS:
        seg = design.actuators[joint].mounted_on
        segments[seg] = _segment_with(segments[seg], dm * per_file,
                                      f"{joint} module change to {module.name}")
    actuators = {j: replace(a, peak_motor_torque=module.peak_motor_torque,
                            motor_inertia=module.motor_inertia)
                 for j, a in design.actuators.items()}
    return replace(design, name=f"{design.name}+{module.name}", segments=segments,
                   actuators=actuators)
