"""The design optimisation (paretoexo.optimize): a closed-form problem with a known front,
the bundled subject 11 against the 5 x 5 grid, reproducibility, the actuator catalogue and
the [optimize] table's errors."""
from pathlib import Path

import numpy as np
import pytest

from paretoexo.analysis.quality import hypervolume, reference_point
from paretoexo.config import REPO_ROOT
from paretoexo.design.actuators import (find_actuator, load_catalogue, parse_actuator,
                                        with_actuator)
from paretoexo.design.designs import load_design
from paretoexo.design.penalties import penalties
from paretoexo.errors import InputError
from paretoexo.optimize.driver import SearchSpace, optimise
from paretoexo.optimize.spec import validate_optimize
from paretoexo.study.spec import load_study

SUBJECT11 = REPO_ROOT / "subjects" / "subject11" / "rajagopal2016_walk_r1.npz"

# -- a closed-form problem ---------------------------------------------------------------
# a = |x - P|^2 / 100, b = |x - Q|^2 / 100 over the caps x = (hip, knee): the Pareto set is
# the segment PQ and the front sqrt(a) + sqrt(b) = |PQ| / 10 (both minimised).
P, Q = np.array([40.0, 60.0]), np.array([60.0, 40.0])


def _closed_form(candidates, penalty=None):
    x = np.array([[c.hip_cap, c.knee_cap] for c in candidates])
    a = ((x - P) ** 2).sum(axis=1) / 100
    b = ((x - Q) ** 2).sum(axis=1) / 100
    extra = np.array([(penalty or {}).get(c.design, 0.0) for c in candidates])
    return np.column_stack([a + extra, b + extra])


def _distance_to_segment(x):
    t = np.clip(((x - P) @ (Q - P)) / ((Q - P) @ (Q - P)), 0, 1)
    return np.linalg.norm(x - (P + t[:, None] * (Q - P)), axis=1), t


SPACE = SearchSpace((30.0, 70.0), (30.0, 70.0), ("d",), ("m",), resolution=0.01)


def test_recovers_the_known_front():
    run = optimise(_closed_form, SPACE, 2, population=24, generations=40, seed=2)
    x = np.array([[run.candidates[i].hip_cap, run.candidates[i].knee_cap] for i in run.front])
    F = run.objectives[run.front]
    d = np.linalg.norm(Q - P) / 10
    s = np.linspace(0, 1, 20001)
    exact_front = np.column_stack([(s * d) ** 2, ((1 - s) * d) ** 2])   # a, b from 0 to 8
    # the stated accuracy at this budget (24 x 40): mean distance to the exact front (GD)
    # below 0.3 % of its extent (8), no point farther than 2.5 %, and no gap (IGD < 0.05)
    from pymoo.indicators.gd import GD
    from pymoo.indicators.igd import IGD

    assert GD(exact_front)(F) < 0.025 and IGD(exact_front)(F) < 0.05
    nearest = np.min(np.linalg.norm(F[:, None, :] - exact_front[None, ::10, :], axis=2), axis=1)
    assert nearest.max() < 0.2
    # ... the designs lie along the Pareto set, the segment PQ, over its whole length
    distance, t = _distance_to_segment(x)
    assert np.median(distance) < 1.0
    assert t.min() < 0.05 and t.max() > 0.95
    # the front dominates at least 98 % of the exact front's hypervolume (ref (8, 8))
    exact = hypervolume(-(s * d) ** 2, ((1 - s) * d) ** 2, (-8.0, 8.0))
    assert hypervolume(-F[:, 0], F[:, 1], (-8.0, 8.0)) >= 0.98 * exact


def test_discrete_choice_keeps_the_better_design():
    space = SearchSpace((30.0, 70.0), (30.0, 70.0), ("good", "worse"), ("m",), resolution=0.01)
    run = optimise(lambda c: _closed_form(c, {"worse": 1.0}), space, 2, population=20,
                   generations=20, seed=1)
    assert {run.candidates[i].design for i in run.front} == {"good"}
    assert {c.design for c in run.candidates} == {"good", "worse"}   # both were tried


def test_same_seed_same_result():
    one = optimise(_closed_form, SPACE, 2, population=10, generations=5, seed=7)
    two = optimise(_closed_form, SPACE, 2, population=10, generations=5, seed=7)
    other = optimise(_closed_form, SPACE, 2, population=10, generations=5, seed=8)
    assert one.candidates == two.candidates and np.array_equal(one.objectives, two.objectives)
    assert one.candidates != other.candidates


def test_progress_line_per_generation():
    lines = []
    optimise(_closed_form, SPACE, 2, population=8, generations=3, seed=1,
             progress=lambda *a: lines.append(a))
    assert [g for g, *_ in lines] == [1, 2, 3]


# -- subject 11: the optimised front against the 5 x 5 grid -------------------------------

def _study(tmp_path, optimize: str, caps: str = "") -> Path:
    path = tmp_path / "study.toml"
    path.write_text(f"""
[trials]
bundles = ["{SUBJECT11}"]
[designs]
files = ["bi-articular"]
{caps}
[output]
folder = "{tmp_path / 'out'}"
[optimize]
{optimize}
""")
    return path


def test_subject11_optimised_front_covers_the_grid(tmp_path):
    from paretoexo.io.trial import Trial
    from paretoexo.optimize.command import optimize_study, write_front
    from paretoexo.sweep import sweep_trial

    study = load_study(_study(tmp_path, "population = 16\ngenerations = 12\nseed = 3"))
    run = optimize_study(study, use_cache=False, progress=lambda m: None)
    rows, _ = sweep_trial(Trial.load(SUBJECT11), [load_design("bi-articular")])
    grid = [r for r in rows if r["non_dominated_adjusted"]]
    assert run.front["basis"].eq("adjusted").all() and len(grid) >= 2
    everything = [r["power_W_per_kg"] for r in rows] + run.front["power_W_per_kg"].tolist()
    ref = reference_point(everything)
    hv_grid = hypervolume([r["adjusted_metabolic_reduction_pct"] for r in grid],
                          [r["power_W_per_kg"] for r in grid], ref)
    hv_opt = hypervolume(run.front["f1_pct"], run.front["power_W_per_kg"], ref)
    assert hv_opt >= hv_grid > 0
    # NSGA-II (16 x 12, seed 3) reaches the low-power corner (30, 30) N m that bounds the
    # grid's front; with 12 x 8 it stops short of it and falls 3 % below the grid
    path = write_front(run.front, study.out_dir)
    assert path.name == "optimized_front.csv" and path.read_text().startswith("design,config")
    assert run.front["hip_cap_Nm"].between(30, 70).all()


# -- the actuator catalogue ---------------------------------------------------------------

def _module(tmp_path, name, torque, inertia, mass=None):
    text = (f'name = "{name}"\nsource = "test data"\npeak_motor_torque = "{torque} N m"\n'
            f'motor_inertia = "{inertia} kg m^2"\n' + (f'mass = "{mass} kg"\n' if mass else ""))
    (tmp_path / f"{name}.toml").write_text(text)


def test_replacing_the_module_moves_mass_and_inertia(tmp_path):
    _module(tmp_path, "reference", 2, 5.06e-4, 0.6)
    _module(tmp_path, "lighter-rotor", 3, 2e-4, 0.9)
    catalogue = load_catalogue(tmp_path)
    bi = with_actuator(load_design("bi-articular"), catalogue["lighter-rotor"], catalogue)
    # both bi actuators sit at the waist: per side 4.5 + 2 x 0.3 kg, both sides counted
    assert bi.added_mass("waist") == pytest.approx(2 * (4.5 + 2 * 0.3))
    assert bi.total_mass == pytest.approx(12.8 + 4 * 0.3)
    pen = penalties(bi, {"hip": 45.0, "knee": 45.0}, 6.5)
    # Eq. 8 by hand: 0.045 x 10.2 + 0.075 x 2.0 + 0.076 x 1.8
    assert pen.mass_W_per_kg == pytest.approx(0.045 * 10.2 + 0.075 * 2.0 + 0.076 * 1.8)
    # N = 45 / 3 = 15, N^2 J = 225 x 2e-4
    assert pen.reflected_inertia["hip"] == pytest.approx(225 * 2e-4)
    mono = with_actuator(load_design("mono-articular"), catalogue["lighter-rotor"], catalogue)
    assert mono.added_mass("thigh") == pytest.approx(2 * (2.5 + 0.3))    # the knee unit's
    assert mono.added_mass("waist") == pytest.approx(2 * (3.0 + 0.3))    # the hip unit's


def test_the_paper_module_leaves_a_design_as_it_is():
    catalogue = load_catalogue()
    design = load_design("bi-articular")
    assert "paper-module" in catalogue
    assert with_actuator(design, catalogue["paper-module"], catalogue) is design


def test_the_paper_modules_mass_is_what_moves_with_the_knee_module():
    """Table I's masses, as the shipped designs hold them: from mono to bi the knee module
    moves from the thigh to the waist and its mass with it (identical modules, placement
    decides the segment masses), so thigh loss = waist gain = one module's mass."""
    mono, bi = load_design("mono-articular"), load_design("bi-articular")
    assert mono.actuators["knee"].mounted_on == "thigh" and bi.actuators["knee"].mounted_on == "waist"
    moved_to_waist = bi.segments["waist"].mass - mono.segments["waist"].mass
    left_thigh = mono.segments["thigh"].mass - bi.segments["thigh"].mass
    assert moved_to_waist == pytest.approx(left_thigh, abs=1e-12)
    assert load_catalogue()["paper-module"].mass == pytest.approx(moved_to_waist, abs=1e-12)
    assert mono.segments["shank"].mass == pytest.approx(bi.segments["shank"].mass)


def test_a_module_of_unknown_mass_change_is_refused(tmp_path):
    _module(tmp_path, "no-mass", 3, 2e-4)
    catalogue = {**load_catalogue(), **load_catalogue(tmp_path)}
    with pytest.raises(InputError, match="no-mass.*has no mass"):
        with_actuator(load_design("bi-articular"), catalogue["no-mass"], catalogue)
    with pytest.raises(InputError, match="unknown actuator 'paper-modul'.*did you mean"):
        find_actuator("paper-modul", catalogue, "s.toml", "optimize.actuators")
    with pytest.raises(InputError, match="source"):
        parse_actuator({"name": "x", "peak_motor_torque": "2 N m", "motor_inertia": "1 kg m^2"})


# -- the [optimize] table -----------------------------------------------------------------

@pytest.mark.parametrize("table, field, message", [
    ({"hip": [70, 30]}, "optimize.hip", "lower bound must be below"),
    ({"knee": [30]}, "optimize.knee", "expected bounds"),
    ({"hip": [30, 2000]}, "optimize.hip", "within 0-1000"),
    ({"actuators": ["maxon-unknown"]}, "optimize.actuators", "unknown actuator"),
    ({"actuators": []}, "optimize.actuators", "is empty"),
    ({"designs": []}, "optimize.designs", "is empty"),
    ({"basis": "ideal"}, "optimize.basis", "expected one of"),
    ({"population": 2}, "optimize.population", ">= 4"),
    ({"generatons": 3}, "optimize.generatons", "did you mean 'generations'"),
])
def test_bad_tables_name_the_key(table, field, message):
    with pytest.raises(InputError, match=message) as err:
        validate_optimize(table, "study.toml", (30.0, 70.0), (30.0, 70.0))
    assert err.value.field == field and err.value.source == "study.toml"


def test_study_file_errors_and_defaults(tmp_path):
    study = load_study(_study(tmp_path, "seed = 4", caps='[caps]\nhip = "30:70:10"\nknee = [30, 50]'))
    assert study.hip_caps == (30.0, 40.0, 50.0, 60.0, 70.0)
    assert study.optimize["hip"] == (30.0, 70.0) and study.optimize["knee"] == (30.0, 50.0)
    assert study.optimize["actuators"] == ["paper-module"] and study.optimize["seed"] == 4
    with pytest.raises(InputError, match="caps.hip.*STOP must not be below START"):
        load_study(_study(tmp_path, "", caps='[caps]\nhip = "70:30:10"'))
    with pytest.raises(InputError, match=r"study.toml, optimize.hip: .*lower bound"):
        load_study(_study(tmp_path, "hip = [50, 50]"))
    with pytest.raises(InputError, match="optimize.knee.*one value"):
        load_study(_study(tmp_path, "", caps="[caps]\nknee = [40]"))


def test_unknown_design_or_trial_is_named(tmp_path):
    from paretoexo.optimize.command import optimize_study

    study = load_study(_study(tmp_path, 'designs = ["mono-articular"]'))
    with pytest.raises(InputError, match="optimize.designs.*not a design of the study"):
        optimize_study(study, use_cache=False, progress=lambda m: None)
    study = load_study(_study(tmp_path, 'trials = "subject99__walk"'))
    with pytest.raises(InputError, match="optimize.trials.*not a trial of the study"):
        optimize_study(study, use_cache=False, progress=lambda m: None)
