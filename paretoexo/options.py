"""Option schemas: every solver and energetics option with its type, unit and plausible
range, in one place.

The redundancy solver (:func:`paretoexo.core.solve.solve`, METHOD.md section 3), the
energetics model (:func:`paretoexo.core.metabolics.metabolics`, METHOD.md section 5) and
the study file loader all validate against these tables, before any work starts:

* :func:`validate_solver_options` -- the keys of :data:`SOLVER_SCHEMA` (the solver's
  ``DEFAULTS``), e.g. the ``[solver]`` table of a study file;
* :func:`validate_metabolic_options` -- the options of the cycle-averaged metabolic rate
  (:func:`paretoexo.core.metabolics.metabolic_rate`, the ``[metabolics]`` table of a study
  file): the fields of ``EnergeticsOptions`` and ``basal``;
* :func:`validate_energetics_options` -- the fields of ``EnergeticsOptions`` alone (the
  keyword overrides of ``metabolics()``).

Each returns the given keys, normalised (numbers as ``float``, flags as ``bool``); it raises
:class:`paretoexo.errors.InputError` naming ``<section>.<key>``, what was expected and its
unit, and suggests the nearest valid name for an unknown key. A value that is possible but
physiologically or numerically odd passes with an :class:`OptionWarning`.
"""
from __future__ import annotations

import difflib
import math
import numbers
import os
import sys
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from paretoexo.errors import InputError


class OptionWarning(UserWarning):
    """An option value that is possible but outside its usual range."""


@dataclass(frozen=True)
class Option:
    """One option: ``kind`` is "bool", "number", "choice" or "weights" (a number, or a
    mapping of coordinate name -> number). Numbers must lie in the interval from ``low`` to
    ``high`` (None = unbounded; ``low_open``/``high_open`` exclude the end point) and are
    finite; outside ``usual`` they pass with an :class:`OptionWarning` saying ``odd``."""

    kind: str
    unit: str = ""
    meaning: str = ""
    default: object = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    usual: tuple[float, float] | None = None
    odd: str = ""

    def expected(self, entry: bool = False) -> str:
        """What a valid value looks like, with its unit, for error messages (``entry``: one
        value of a per-coordinate mapping)."""
        if self.kind == "bool":
            what = "true or false"
        elif self.kind == "choice":
            what = "one of " + ", ".join(repr(c) for c in self.choices)
        else:
            what = f"a finite number {self.interval()}{(' ' + self.unit) if self.unit else ''}"
            if self.kind == "weights" and not entry:
                what += ", or a mapping of coordinate name -> such a number"
        return f"{what} ({self.meaning})" if self.meaning else what

    def interval(self) -> str:
        if self.low is not None and self.high is not None:
            return (f"in {'(' if self.low_open else '['}{self.low:g}, "
                    f"{self.high:g}{')' if self.high_open else ']'}")
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"{'<' if self.high_open else '<='} {self.high:g}"
        return ""

    def contains(self, x: float) -> bool:
        if not math.isfinite(x):
            return False
        if self.low is not None and (x <= self.low if self.low_open else x < self.low):
            return False
        return not (self.high is not None and (x >= self.high if self.high_open else x > self.high))


# -- the solver's options (paretoexo.core.solve, METHOD.md section 3) ----------------------
SOLVER_SCHEMA: dict[str, Option] = {
    # Eq. 4 weighs (u / w_exo)^2 against a^2: 1 N m of device torque costs what a fully active
    # muscle costs at w_exo = 1 N m, so below that the device hardly helps (paper: 1000 N m).
    "w_exo": Option("number", "N m", "device weight", 1000.0, low=0.0, low_open=True,
                    usual=(1.0, math.inf),
                    odd="below 1 N m one N m of device torque costs more than a fully "
                        "active muscle: the device barely assists"),
    # (r / w_r)^2 against a^2: with w_r of the order of the joints' peak net moments
    # (~100 N m in walking) reserves are as cheap as muscles and carry the moments.
    "w_r": Option("weights", "N m (N on translations)", "reserve weight", 1.0,
                  low=0.0, low_open=True, usual=(0.0, 100.0),
                  odd="a reserve weight of 100 N m or more makes reserves as cheap as "
                      "muscles at walking moments: they take over the net moments"),
    "device_cost": Option("choice", meaning="device cost metric", default="actuator",
                          choices=("actuator", "joint")),
    "passive": Option("bool", meaning="include passive fibre forces", default=True),
    "reserves": Option("bool", meaning="reserves on the coupled coordinates", default=True),
    "activation_dynamics": Option("bool", meaning="first-order activation dynamics",
                                  default=False),
    # First-order activation dynamics: time constants are positive and, for skeletal muscle,
    # of the order of 10 ms (activation) and 40 ms (deactivation) (Thelen 2003; Winters 1995
    # gives 5-50 ms and 20-200 ms); a second or more is no longer a muscle.
    "tau_act": Option("number", "s", "activation time constant", 0.010, low=0.0,
                      high=1.0, low_open=True, usual=(0.005, 0.05),
                      odd="skeletal muscle activates in about 5-50 ms"),
    "tau_deact": Option("number", "s", "deactivation time constant", 0.040, low=0.0,
                        high=1.0, low_open=True, usual=(0.02, 0.2),
                        odd="skeletal muscle deactivates in about 20-200 ms"),
    "path": Option("choice", meaning="solver path", default="newton",
                   choices=("clarabel", "newton", "cvxpy")),
    # A length below which a muscle "does not cross" a coordinate over the cycle. Moment arms
    # of non-crossing pairs come out of OpenSim as exactly 0; the smallest peak moment arm of a
    # crossing muscle in the shipped bundles is 1.2 mm, of a crossed coordinate 6.8 mm
    # (gait2392): above 1 mm real muscles would be dropped and their joints' moments would go
    # to reserves unflagged.
    "moment_arm_tol": Option("number", "m", "moment arm below which a muscle does not "
                             "cross", 1e-6, low=0.0, high=1e-3, low_open=True),
    "reserve_rel": Option("number", "", "reserve flag threshold, fraction of the "
                          "coordinate's peak |tau_ID|", 0.05, low=0.0, high=1.0,
                          usual=(0.0, 0.1),
                          odd="the reserve guideline of Hicks et al. 2015 is 5 % of the "
                              "peak net moment"),
    "reserve_abs": Option("number", "N m", "reserve flag absolute floor", 1.0, low=0.0,
                          usual=(0.0, 10.0),
                          odd="reserves of 10 N m or more are unflagged: a large share of "
                              "walking joint moments"),
    # Clarabel's relative gap / feasibility tolerances: positive; looser than 1e-3 is not an
    # optimum worth reporting, tighter than ~1e-12 is below what an interior point method
    # reaches in double precision (it then stops at AlmostSolved or its iteration limit).
    "tol": Option("number", "", "Clarabel gap and feasibility tolerance", 1e-10, low=0.0,
                  high=1e-3, low_open=True, usual=(1e-12, 1e-3),
                  odd="below about 1e-12 an interior point method in double precision "
                      "cannot converge"),
    "polish": Option("bool", meaning="refine the Clarabel result by semismooth Newton",
                     default=True),
    # The optimality residuals are in activation units (a in [0, 1]) and relative to the peak
    # net moment: 1 would accept any solution. Newton / polished results reach ~1e-12, a raw
    # interior point result up to ~1e-4, so above 1e-2 the check no longer catches failures.
    "kkt_tol": Option("number", "", "largest accepted optimality residual (activation "
                      "units, equilibrium relative to the peak net moment)", 1e-3, low=0.0,
                      high=1.0, low_open=True, high_open=True, usual=(0.0, 1e-2),
                      odd="above 1e-2 the optimality check no longer catches failed solves"),
    "verbose": Option("bool", meaning="print Clarabel's progress", default=False),
    # Tendons (paretoexo.core.solve.compliant): "model" gives every muscle whose model has a
    # compliant tendon its fibre length from the tendon-fibre force balance at the solved
    # activation (rigid tendons where the bundle carries no Millard2012 tendon curves, said in
    # the solution); "rigid" uses the bundle's rigid-tendon fibre states for every muscle.
    "tendon": Option("choice", meaning="tendon model", default="model",
                     choices=("rigid", "model")),
    # The sequential scheme stops when no activation changes by more than this and no
    # normalised fibre velocity by more than this (v / (l_opt v_max)); the equilibrium
    # residual is then below it too (fraction of F0). Looser than 1e-3 is not an equilibrium.
    "tendon_tol": Option("number", "", "tendon equilibrium tolerance (activations, "
                         "normalised fibre velocity, residual as fraction of F0)", 1e-6,
                         low=0.0, high=1e-3, low_open=True, usual=(1e-10, 1e-4),
                         odd="the equilibrium is solved to ~1e-12; below 1e-10 the QP's own "
                             "tolerance decides"),
    "tendon_iterations": Option("number", "", "most sequential QP iterations of the tendon "
                                "equilibrium", 200.0, low=1.0, high=10000.0),
}

#: The solver's defaults, in schema order.
SOLVER_DEFAULTS: dict[str, object] = {name: opt.default for name, opt in SOLVER_SCHEMA.items()}


# -- the energetics options (paretoexo.core.metabolics, METHOD.md section 5) ---------------
# Defaults are EnergeticsOptions' own (OpenSim's Umberger2010MuscleMetabolicsProbe's).
def _flag(meaning: str) -> Option:
    return Option("bool", meaning=meaning)


ENERGETICS_SCHEMA: dict[str, Option] = {
    "activation_maintenance_rate_on": _flag("activation/maintenance heat"),
    "shortening_rate_on": _flag("shortening/lengthening heat"),
    "basal_rate_on": _flag("basal rate in the probe total"),
    "mechanical_work_rate_on": _flag("mechanical work rate"),
    "enforce_minimum_heat_rate_per_muscle": _flag("1 W/kg minimum heat rate per muscle"),
    # S of Umberger et al. 2003: 1.5 for primarily aerobic, 1.0 for anaerobic activity; the
    # model defines no other value, but it is a scale factor, so any positive one computes.
    "aerobic_factor": Option("number", "", "S of Umberger 2003", low=0.0, low_open=True,
                             high=10.0, usual=(1.0, 1.5),
                             odd="Umberger 2003 defines S = 1.5 (aerobic) and 1.0 "
                                 "(anaerobic)"),
    # Basal rate = c m^e W. Resting/standing adults: about 1.0-1.5 W/kg (e = 1); 0 turns the
    # basal rate off. Kleiber's allometric exponent is 0.75, the probe's default 1.
    "basal_coefficient": Option("number", "W/kg^basal_exponent", "basal rate coefficient",
                                low=0.0, high=10.0, usual=(0.5, 2.0),
                                odd="resting and standing adults spend about 1.0-1.5 W/kg "
                                    "(leave the basal rate out with basal = false)"),
    "basal_exponent": Option("number", "", "body-mass exponent of the basal rate",
                             low=0.0, high=2.0, usual=(0.67, 1.0),
                             odd="allometric exponents lie between 2/3 and 1 "
                                 "(Kleiber 0.75, OpenSim's default 1)"),
    # Scales activation, excitation and active fibre force: above 1 the scaled activations
    # exceed 1, the model's domain.
    "muscle_effort_scaling_factor": Option("number", "", "scale of activation, excitation "
                                           "and active fibre force", low=0.0, low_open=True,
                                           high=10.0, usual=(0.0, 1.0),
                                           odd="above 1 scaled activations exceed 1"),
    "use_bhargava_recruitment_model": _flag("Bhargava 2004 slow-twitch recruitment"),
    "include_negative_mechanical_work": _flag("negative fibre work counts"),
    "forbid_negative_total_power": _flag("AM + S + W >= 0 per muscle (Uchida 2016)"),
    # Skeletal muscle: 1059.7 kg/m^3 (Mendez & Keys 1960, the probe's default); soft tissues
    # lie within 900-1200 kg/m^3, so values like 1.06 (g/cm^3) are unit slips.
    "density": Option("number", "kg/m^3", "muscle density", low=500.0, high=2000.0,
                      usual=(1000.0, 1100.0),
                      odd="skeletal muscle density is about 1060 kg/m^3"),
}

#: Options of the cycle-averaged rate: ``basal`` picks the whole-body rate (muscles + basal,
#: the paper's) or the muscles alone. ``basal_rate_on`` only decides the probe total of
#: ``metabolics()``, which the cycle-averaged rate does not use, so it is not one of these.
METABOLIC_SCHEMA: dict[str, Option] = {
    **{k: v for k, v in ENERGETICS_SCHEMA.items() if k != "basal_rate_on"},
    "basal": Option("bool", meaning="whole-body rate: muscles + basal", default=True),
}


# -- validation ----------------------------------------------------------------------------
def validate_solver_options(mapping, source="solve()", section: str | None = "solver", *,
                            warn: bool = True) -> dict:
    """The solver options in ``mapping`` (keys of :data:`SOLVER_SCHEMA`), normalised; raises
    InputError(source, "<section>.<key>", ...) for an unknown key, a wrong type or a value
    out of range. Warns (:class:`OptionWarning`) where a value is possible but odd, and
    where tau_act > tau_deact (muscles activate faster than they deactivate); ``warn=False``
    checks without warning."""
    out = _validate(mapping, SOLVER_SCHEMA, source, section, "solver", warn)
    merged = dict(SOLVER_DEFAULTS, **out)
    if warn and merged["tau_act"] > merged["tau_deact"]:
        _warn(source, _field(section, "tau_act"),
              f"tau_act = {merged['tau_act']:g} s exceeds tau_deact = {merged['tau_deact']:g} s; "
              "skeletal muscle activates faster than it deactivates")
    return out


def validate_energetics_options(mapping, source="metabolics()",
                                section: str | None = "metabolics", *, warn: bool = True) -> dict:
    """The ``EnergeticsOptions`` fields in ``mapping`` (:data:`ENERGETICS_SCHEMA`),
    normalised; errors and warnings as :func:`validate_solver_options`."""
    return _validate(mapping, ENERGETICS_SCHEMA, source, section, "energetics", warn)


def validate_metabolic_options(mapping, source="metabolic_rate()",
                               section: str | None = "metabolics", *, warn: bool = True) -> dict:
    """The options of the cycle-averaged metabolic rate in ``mapping``
    (:data:`METABOLIC_SCHEMA`: the ``EnergeticsOptions`` fields but ``basal_rate_on``, and
    ``basal``), normalised; errors and warnings as :func:`validate_solver_options`."""
    if isinstance(mapping, Mapping) and "basal_rate_on" in mapping:
        raise InputError(source, _field(section, "basal_rate_on"),
                         "does not apply to the cycle-averaged rate; set 'basal' instead "
                         "(true: muscles + basal rate, false: muscles only)")
    return _validate(mapping, METABOLIC_SCHEMA, source, section, "energetics", warn)


def _validate(mapping, schema: dict[str, Option], source, section, what: str,
              warn: bool = True) -> dict:
    if mapping is None:
        return {}
    if not isinstance(mapping, Mapping):
        raise InputError(source, section,
                         f"is {mapping!r}; expected a table of {what} options")
    out = {}
    for key, value in mapping.items():
        field = _field(section, key)
        if not isinstance(key, str) or key not in schema:
            raise InputError(source, field, _unknown(key, schema, what))
        out[key] = _value(schema[key], value, source, field, warn)
    return out


def _field(section: str | None, key) -> str:
    return f"{section}.{key}" if section else str(key)


def _unknown(key, schema, what: str) -> str:
    return f"unknown {what} option; {did_you_mean(key, schema)}expected one of {', '.join(schema)}"


def _value(opt: Option, value, source, field: str, warn: bool):
    if opt.kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise InputError(source, field, f"is {value!r}; expected {opt.expected()}")
        return bool(value)
    if opt.kind == "choice":
        if not isinstance(value, str) or value not in opt.choices:
            raise InputError(source, field, f"is {value!r}; expected {opt.expected()}")
        return value
    if opt.kind == "weights" and isinstance(value, Mapping):
        return {_coordinate(opt, name, source, field):
                _number(opt, w, source, f"{field}['{name}']", warn, entry=True)
                for name, w in value.items()}
    return _number(opt, value, source, field, warn)


def _coordinate(opt: Option, name, source, field: str) -> str:
    if not isinstance(name, str) or not name:
        raise InputError(source, field, f"has key {name!r}; expected {opt.expected()}, "
                         "keyed by coordinate names")
    return name


def _number(opt: Option, value, source, field: str, warn: bool, entry: bool = False) -> float:
    """A real number (bool and strings rejected) inside the option's range, as float."""
    x = real_number(value)
    if x is None or not opt.contains(x):
        raise InputError(source, field, f"is {value!r}; expected {opt.expected(entry)}")
    if warn and opt.usual is not None and not opt.usual[0] <= x <= opt.usual[1]:
        _warn(source, field, f"is {value!r}: {opt.odd}")
    return x


def real_number(value) -> float | None:
    """``value`` as a float if it is a real number (int, float, numpy scalar; not bool, not
    a string) that a float can hold, else None."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        return float(value)
    except OverflowError:                     # an int beyond the float range
        return None


def _warn(source, field: str, message: str) -> None:
    """An OptionWarning attributed to the first caller outside this package."""
    warnings.warn(f"{source}, {field}: {message}", OptionWarning, stacklevel=_outside_level())


def _outside_level() -> int:
    """warnings.warn's stacklevel (from :func:`_warn`) of the first frame whose code lies
    outside the paretoexo package."""
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frame, level = sys._getframe(1), 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package):
        frame, level = frame.f_back, level + 1
    return level


def did_you_mean(name, valid) -> str:
    """"did you mean 'x'? " for the name of ``valid`` nearest to ``name``
    (difflib.get_close_matches, similarity ratio >= 0.6), else ""."""
    close = difflib.get_close_matches(str(name), list(valid), n=1)
    return f"did you mean '{close[0]}'? " if close else ""


def describe_tendons(options) -> str:
    """The tendons solves with solver ``options`` have (option ``tendon``, or its default),
    in words."""
    mode = (options if isinstance(options, dict) else {}).get("tendon",
                                                             SOLVER_DEFAULTS["tendon"])
    if mode == "model":
        return ("the model's own: compliant where its Millard2012 muscles have compliant "
                "tendons (rigid in bundles without tendon curves)")
    return "rigid (the bundle's rigid-tendon fibre states)"
