"""Prescribed device torques, passive elements fitted to the ideal torque and assistance
laws (paretoexo.assist; paretoexo.solve(..., device_torque=)).

References: the unassisted and ideal solves themselves (a prescribed zero torque and the
ideal's own torque must give their muscles back: the same QP with the device's share moved
to the right-hand side), synthetic springs with known parameters, a forward-kinematics
hand computation of the gravitational moment (generalized force -dV/dq by central
differences of the potential energy), and the closed-form energy of a spring.
"""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from paretoexo import solve
from paretoexo.core.device import build_device
from paretoexo.errors import InputError
from paretoexo.io.trial import Trial

#: The Newton path's residuals reach ~1e-12 (paretoexo.options, kkt_tol); activations of two
#: solves of the same problem agree far inside this.
NEWTON_TOL = 1e-9


@pytest.fixture(scope="module")
def gait10(subjects):
    return Trial.load(subjects / "subject01" / "gait10dof18musc_walk_r1.npz")


@pytest.fixture(scope="module")
def rajagopal(subjects):
    return Trial.load(subjects / "subject11" / "rajagopal2016_walk_r1.npz")


# -- prescribed torques --------------------------------------------------------------------

@pytest.mark.parametrize("config", ["mono", "bi"])
def test_prescribed_zero_torque_is_the_unassisted_solve(gait10, config):
    unassisted = solve(gait10, "none")
    zero = solve(gait10, config, device_torque=np.zeros((gait10.n_frames, 4)))
    assert np.max(np.abs(zero.activations - unassisted.activations)) < NEWTON_TOL
    assert np.max(np.abs(zero.reserves - unassisted.reserves)) < NEWTON_TOL * 1e3
    assert abs(zero.objective - unassisted.objective) < NEWTON_TOL * max(1.0, unassisted.objective)
    assert not zero.device_torques.any()
    assert zero.solver["device_torque"] == "prescribed"


@pytest.mark.parametrize("config", ["mono", "bi"])
def test_prescribing_the_ideal_torque_reproduces_the_ideal_solve(gait10, config):
    # to the Newton tolerance with rigid tendons (compliant: tests/test_tendon.py, to theirs)
    ideal = solve(gait10, config, tendon="rigid")
    given = solve(gait10, config, device_torque=ideal.device_torques, tendon="rigid")
    assert np.max(np.abs(given.activations - ideal.activations)) < NEWTON_TOL
    assert np.max(np.abs(given.muscle_forces - ideal.muscle_forces)) < NEWTON_TOL * 1e4
    np.testing.assert_array_equal(given.device_torques, ideal.device_torques)
    assert abs(given.objective - ideal.objective) < NEWTON_TOL * max(1.0, ideal.objective)


def test_joint_space_torque_equals_its_actuator_space_torque(gait10):
    """Named joint-space columns become the actuator torques that apply them (bi: through
    the parallelogram map, M_a^-1)."""
    ideal = solve(gait10, "bi", tendon="rigid")
    names = ["hip_flexion_r", "knee_angle_r", "hip_flexion_l", "knee_angle_l"]
    joint = {c: ideal.device_joint_torques[:, gait10.coordinate_index(c)] for c in names}
    given = solve(gait10, "bi", device_torque=joint, tendon="rigid")
    assert np.max(np.abs(given.device_torques - ideal.device_torques)) < 1e-9
    assert np.max(np.abs(given.activations - ideal.activations)) < NEWTON_TOL


def test_prescribed_torque_on_the_clarabel_path(gait10):
    """The stacked-QP path solves the same shifted problem (polished by Newton)."""
    ideal = solve(gait10, "mono")
    given = solve(gait10, "mono", device_torque=ideal.device_torques, path="clarabel")
    assert np.max(np.abs(given.activations - ideal.activations)) < 1e-6


def test_prescribed_torque_errors(gait10):
    n = gait10.n_frames
    with pytest.raises(InputError, match=r"shape \(74, 4\); expected \(75, 4\)"):
        solve(gait10, "mono", device_torque=np.zeros((n - 1, 4)))
    bad = np.zeros((n, 4))
    bad[10, 1] = np.nan
    with pytest.raises(InputError, match=r"device_torque\[knee_r\].*nan at frame 10"):
        solve(gait10, "mono", device_torque=bad)
    bad[10, 1] = np.inf
    with pytest.raises(InputError, match="expected finite"):
        solve(gait10, "mono", device_torque=bad)
    with pytest.raises(InputError, match=r"device_torque\['knee_x'\].*did you mean"):
        solve(gait10, "mono", device_torque={"knee_x": np.zeros(n)})
    with pytest.raises(InputError, match=r"device_torque\['knee_r'\].*shape \(3,\)"):
        solve(gait10, "mono", device_torque={"knee_r": np.zeros(3)})
    with pytest.raises(InputError, match="mixes actuator and joint"):
        solve(gait10, "mono", device_torque={"knee_r": np.zeros(n),
                                             "hip_flexion_l": np.zeros(n)})
    with pytest.raises(InputError, match="config='none'"):
        solve(gait10, "none", device_torque=np.zeros((n, 0)))
    with pytest.raises(InputError, match="not bounded by caps"):
        solve(gait10, "mono", caps={"hip": 30, "knee": 30}, device_torque=np.zeros((n, 4)))


def test_measured_profile_is_resampled_onto_the_frames(gait10, tmp_path):
    """A profile written at the trial's own percent points gives the torque back; one on a
    coarser grid is its linear interpolation; a profile short of the cycle, or with a NaN,
    is refused naming the file and the column."""
    import pandas as pd

    from paretoexo.assist.profile import resampled_profile

    ideal = solve(gait10, "mono")
    path = tmp_path / "measured.csv"
    pd.DataFrame({"percent_cycle": gait10.percent_cycle,
                  "knee_r": ideal.device_torques[:, 1]}).to_csv(path, index=False)
    torque = resampled_profile(path, gait10)
    assert np.max(np.abs(torque["knee_r"] - ideal.device_torques[:, 1])) < 1e-12
    sol = solve(gait10, "mono", device_torque=torque)
    assert np.max(np.abs(sol.device_torques[:, 1] - ideal.device_torques[:, 1])) < 1e-12
    assert not sol.device_torques[:, [0, 2, 3]].any()
    from paretoexo.io.storage import write_table

    sto = tmp_path / "measured.sto"      # an OpenSim table over its own time axis
    write_table(sto, time=2.0 + gait10.percent_cycle / 100.0, columns=["knee_angle_r"],
                data=ideal.device_joint_torques[:, [gait10.coordinate_index("knee_angle_r")]],
                name="measured", in_degrees=False)
    joint = solve(gait10, "mono", device_torque=resampled_profile(sto, gait10))
    # the .sto holds the torques to its printed precision (10 significant digits)
    np.testing.assert_allclose(joint.device_torques[:, 1], ideal.device_torques[:, 1],
                               rtol=1e-8, atol=1e-8)
    per_kg = tmp_path / "per_kg.csv"
    pd.DataFrame({"percent_cycle": [0.0, 50.0, 100.0], "hip_flexion_r": [0.0, 1.0, 0.0]}
                 ).to_csv(per_kg, index=False)
    hip = resampled_profile(per_kg, gait10, per_kg=True)["hip_flexion_r"]
    p = gait10.percent_cycle
    np.testing.assert_allclose(hip, gait10.mass * np.where(p <= 50, p / 50, (100 - p) / 50),
                               atol=1e-12)
    short = tmp_path / "short.csv"
    pd.DataFrame({"percent_cycle": [0.0, 60.0], "knee_r": [1.0, 2.0]}).to_csv(short, index=False)
    with pytest.raises(InputError, match="short.csv.*spans 0-60"):
        resampled_profile(short, gait10)
    nan = tmp_path / "nan.csv"
    nan.write_text("percent_cycle,knee_r\n0,1\n50,nan\n100,1\n")
    with pytest.raises(InputError, match="nan.csv, column 'knee_r'"):
        resampled_profile(nan, gait10)
    wrong = tmp_path / "wrong.csv"
    pd.DataFrame({"percent_cycle": [0.0, 100.0], "ankle_r": [1.0, 1.0]}).to_csv(wrong, index=False)
    with pytest.raises(InputError, match="ankle_r"):
        solve(gait10, "mono", device_torque=resampled_profile(wrong, gait10))


# -- passive elements ----------------------------------------------------------------------

def _angles(trial, device):
    from paretoexo.assist.kinematics import actuator_angles, actuator_velocities

    return actuator_angles(trial, device), actuator_velocities(trial, device)


@pytest.mark.parametrize("config", ["mono", "bi"])
def test_spring_over_the_cycle_recovers_stiffness_and_neutral_angle(gait10, config):
    from paretoexo.assist.spring import fit_passive

    device = build_device(gait10, config)
    theta, _ = _angles(gait10, device)
    K = np.array([60.0, 25.0, 40.0, 10.0])
    theta0 = np.array([0.2, -0.1, 0.05, -0.3])
    ideal = -K * (theta - theta0)
    torque, fits = fit_passive(gait10, device, ideal, window="cycle")
    for j, fit in enumerate(fits):
        assert fit.stiffness_Nm_per_rad == pytest.approx(K[j], rel=1e-9)
        assert fit.neutral_rad == pytest.approx(theta0[j], abs=1e-9)
        assert fit.damping_Nms_per_rad == 0.0
        assert fit.r2 == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(torque, ideal, atol=1e-8)


def test_clutched_spring_and_damper_recover_parameters_and_window(gait10):
    """A spring engaged unloaded at 20 % and released at 60 % (one of the candidate
    windows), with a damper: the fit picks that window and the parameters back."""
    from paretoexo.assist.phases import span_mask
    from paretoexo.assist.spring import deflection, fit_passive

    device = build_device(gait10, "mono")
    theta, omega = _angles(gait10, device)
    mask = span_mask(gait10.percent_cycle, 20.0, 60.0)
    K, c = 80.0, 2.0
    ideal = np.zeros_like(theta)
    for j in range(4):
        ideal[:, j] = np.where(mask, -K * deflection(theta[:, j], mask) - c * omega[:, j], 0.0)
    torque, fits = fit_passive(gait10, device, ideal, window="fit", damper=True)
    for fit in fits:
        assert fit.window == (20.0, 60.0)
        assert fit.neutral_rad is None
        assert fit.stiffness_Nm_per_rad == pytest.approx(K, rel=1e-8)
        assert fit.damping_Nms_per_rad == pytest.approx(c, rel=1e-8)
    np.testing.assert_allclose(torque, ideal, atol=1e-8)


def test_passive_element_returns_what_it_stores(gait10):
    """A pure spring's work over the closed cycle is minus its energy change E(end) -
    E(start) (closed form), i.e. ~0 up to the kinematics' non-closure; a clutched spring's
    is minus what is left at release (<= 0); a damper only dissipates."""
    from paretoexo.assist.spring import ElementFit, element_energy

    device = build_device(gait10, "mono")
    theta, omega = _angles(gait10, device)
    spring = ElementFit("hip_r", "cycle", 50.0, 0.1, 0.0, 0.0, 1.0)
    energy = element_energy(gait10, device, spring)
    closed = 0.5 * 50.0 * ((theta[-1, 0] - 0.1) ** 2 - (theta[0, 0] - 0.1) ** 2)
    assert energy.released_J == pytest.approx(closed, abs=1e-12)
    assert abs(energy.spring_work_J + closed) < 0.02 * energy.peak_stored_J
    assert energy.passive
    clutched = ElementFit("knee_r", (20.0, 60.0), 80.0, None, 1.5, 0.0, 1.0)
    e = element_energy(gait10, device, clutched)
    assert e.released_J >= 0.0 and e.damper_work_J < 0.0
    assert e.net_work_J < 0.0
    assert e.passive
    assert abs(e.spring_work_J + e.released_J) < 0.02 * e.peak_stored_J


# -- assistance laws -----------------------------------------------------------------------

def _de_leva():
    from paretoexo.design.penalties import default_anthropometry_path

    with open(default_anthropometry_path(), "rb") as f:
        return tomllib.load(f)["male"]


def _potential(trial, q, side, sign):
    """V = g sum m y_com of thigh, shank + patella and foot (at the ankle), by planar
    forward kinematics from the hip (segments hanging from the downward vertical, rotated by
    their absolute angle about the mediolateral axis)."""
    leva = _de_leva()
    mass = dict(zip(trial.bodies, trial.body_masses))
    m_t = mass[f"femur_{side}"]
    m_s = mass[f"tibia_{side}"] + mass.get(f"patella_{side}", 0.0)
    m_f = sum(mass[f"{b}_{side}"] for b in ("talus", "calcn", "toes"))
    seg = trial.metadata["segments"]
    L_t, L_s = seg[f"thigh_length_{side}"], seg[f"shank_length_{side}"]
    c = trial.coordinates
    phi_t = q[c.index("pelvis_tilt")] + q[c.index(f"hip_flexion_{side}")]
    phi_s = phi_t - sign * q[c.index(f"knee_angle_{side}")]
    y_knee = -L_t * math.cos(phi_t)
    y_thigh = -leva["thigh"]["com_fraction"] * L_t * math.cos(phi_t)
    y_shank = y_knee - leva["shank"]["com_fraction"] * L_s * math.cos(phi_s)
    y_ankle = y_knee - L_s * math.cos(phi_s)
    return 9.80665 * (m_t * y_thigh + m_s * y_shank + m_f * y_ankle)


@pytest.mark.parametrize("bundle", ["gait10", "rajagopal"])
def test_pendulum_law_against_the_gravitational_moment_by_hand(bundle, request):
    """u = -a G with G = -dV/dq (central differences of the hand potential), at a few
    frames, on a flexion-negative (gait10dof18musc) and a flexion-positive knee."""
    from paretoexo.assist.laws import Law, law_torque

    trial = request.getfixturevalue(bundle)
    device = build_device(trial, "mono")
    sign = device.knee_flexion_sign
    law = Law("p", "pendulum", "mono", ("hip", "knee"), "cycle", {"fraction": (0.5,)})
    torque = law_torque(trial, device, law, {"fraction": 0.5})
    h = 1e-6
    for t in (0, trial.n_frames // 3, 2 * trial.n_frames // 3):
        for j, name in enumerate(device.actuators):
            joint, side = name.split("_")
            coord = trial.coordinate_index(f"{'hip_flexion' if joint == 'hip' else 'knee_angle'}_{side}")
            up, down = trial.q[t].copy(), trial.q[t].copy()
            up[coord] += h
            down[coord] -= h
            G = -(_potential(trial, up, side, sign) - _potential(trial, down, side, sign)) / (2 * h)
            expected = -0.5 * G * (sign if joint == "knee" else 1.0)   # u = M_a^-1 tau
            assert torque[t, j] == pytest.approx(expected, rel=1e-6, abs=1e-8)


def test_rotational_and_damped_laws_by_hand(gait10):
    from paretoexo.assist.laws import Law, law_torque

    device = build_device(gait10, "mono")
    theta, omega = _angles(gait10, device)
    rot = Law("r", "rotational", "mono", ("knee",), "cycle",
              {"stiffness_Nm_per_rad": (4.0,), "theta_ref_rad": (0.1,)})
    torque = law_torque(gait10, device, rot, {"stiffness_Nm_per_rad": 4.0, "theta_ref_rad": 0.1})
    k = gait10.coordinate_index("knee_angle_r")
    # flexion angle of a flexion-negative knee is -q
    np.testing.assert_allclose(torque[:, 1], -4.0 * (-gait10.q[:, k] - 0.1), atol=1e-12)
    assert not torque[:, [0, 2]].any()
    pend = Law("p", "pendulum", "mono", ("knee",), (60.0, 100.0), {"fraction": (1.0,)})
    damped = Law("d", "damped_pendulum", "mono", ("knee",), (60.0, 100.0),
                 {"fraction": (1.0,), "damping_Nms_per_rad": (0.5,)})
    p = law_torque(gait10, device, pend, {"fraction": 1.0})
    d = law_torque(gait10, device, damped, {"fraction": 1.0, "damping_Nms_per_rad": 0.5})
    swing = gait10.percent_cycle >= 60.0
    np.testing.assert_allclose(d[swing, 1], p[swing, 1] - 0.5 * omega[swing, 1], atol=1e-12)
    assert not d[~swing].any()


def test_law_file_errors(tmp_path):
    from paretoexo.assist.laws import load_laws

    laws = load_laws()
    assert {law.law for law in laws} == {"rotational", "pendulum", "damped_pendulum"}
    bad = tmp_path / "laws.toml"
    bad.write_text('[x]\nlaw = "pendulum"\nfractoin = [0.5]\n')
    with pytest.raises(InputError, match=r"laws.toml, \[x\].fractoin: unknown key; did you mean"):
        load_laws(bad)
    bad.write_text('[x]\nlaw = "pendulum"\nfraction = [0.5]\njoints = ["ankle"]\n')
    with pytest.raises(InputError, match=r"\[x\].joints"):
        load_laws(bad)
    bad.write_text('[x]\nlaw = "spring"\n')
    with pytest.raises(InputError, match=r"\[x\].law.*rotational"):
        load_laws(bad)


def test_assist_family_scores_every_point(gait10, raw_data):
    """Laws and springs scored like design points: every muscle's impulse, device power, the
    saving kept relative to the ideal (100 % for the ideal itself). The shipped pendulum law
    acts in swing: the phases come from the bundle's GRF (raw data)."""
    from paretoexo.assist.evaluate import assist_family, savings
    from paretoexo.assist.laws import load_laws

    points = assist_family(gait10, ("mono",), load_laws(names=["pendulum"]), ["cycle"])
    rows = {r["label"]: r for r in savings(points)}
    assert rows["ideal"]["saving_kept_pct"] == pytest.approx(100.0)
    assert set(rows) == {"unassisted", "ideal", "spring_cycle", "pendulum_a0.25",
                         "pendulum_a0.5", "pendulum_a0.78", "pendulum_a1"}
    law = next(p for p in points if p.label == "pendulum_a0.5")
    assert set(law.result.muscle_impulse) == set(gait10.muscles)
    assert law.result.point.hip_cap == 0.0
    assert law.result.point.knee_cap == pytest.approx(np.abs(law.torque[:, [1, 3]]).max(), rel=1e-6)
    assert rows["spring_cycle"]["passive"] is True


def test_stance_and_swing_windows_from_the_bundle_grf(rajagopal, raw_data):
    """Stance is where the leg's vertical GRF is >= 20 N: the cycle starts at the right
    heel strike, so frame 0 is stance and swing begins around 60 % of the cycle."""
    from paretoexo.assist.phases import leg_phases, window_mask

    phases = leg_phases(rajagopal)
    stance = window_mask(rajagopal, "stance", "r", phases)
    assert stance[0] and not stance[-2]
    toe_off = rajagopal.percent_cycle[np.flatnonzero(~stance)[0]]
    assert 55.0 < toe_off < 70.0
    assert np.array_equal(window_mask(rajagopal, "swing", "r", phases), ~stance)


# -- the study's [assist] table ------------------------------------------------------------

def _study_file(tmp_path, subjects, assist: str):
    path = tmp_path / "assist.toml"
    bundle = subjects / "subject01" / "gait10dof18musc_walk_r1.npz"
    path.write_text(f'[trials]\nbundles = ["{bundle}"]\n[designs]\nfiles = ["mono-articular"]\n'
                    f'[caps]\nhip = [40]\nknee = [40]\n[assist]\n{assist}\n')
    return path


def test_assist_table_errors(tmp_path, subjects):
    from paretoexo.study.spec import load_study

    with pytest.raises(InputError, match=r"assist.sprngs.*did you mean 'springs'"):
        load_study(_study_file(tmp_path, subjects, 'sprngs = ["cycle"]'))
    with pytest.raises(InputError, match=r"assist.springs.*'always'"):
        load_study(_study_file(tmp_path, subjects, 'springs = ["always"]'))
    with pytest.raises(InputError, match=r"law 'pendulam'.*did you mean 'pendulum'"):
        load_study(_study_file(tmp_path, subjects, 'include = ["pendulam"]'))


def test_study_runs_the_assist_families(tmp_path, subjects, raw_data):
    """A study with ``[assist]``: the law and spring points join the Pareto rows as their
    own design families (non-dominance flagged within each), with their profiles, the
    savings table and the report section."""
    import pandas as pd

    from paretoexo.study.runner import run_study
    from paretoexo.study.spec import load_study

    study = load_study(_study_file(tmp_path, subjects,
                                   'include = ["pendulum"]\nsprings = ["cycle"]'))
    result = run_study(study, out_dir=tmp_path / "out", use_cache=False, progress=lambda m: None)
    pareto = pd.read_csv(result.out_dir / "pareto_all.csv")
    assert (pareto["design"] == "mono-articular+law:pendulum").sum() == 4
    assert (pareto["design"] == "mono-articular+spring").sum() == 1
    law = pareto[pareto["design"] == "mono-articular+law:pendulum"]
    assert law["non_dominated"].any()
    assert (law["hip_cap_Nm"] == 0.0).all() and (law["knee_cap_Nm"] > 0).all()
    savings = pd.read_csv(result.out_dir / "assist.csv")
    assert savings.loc[savings["label"] == "ideal", "saving_kept_pct"].iloc[0] == pytest.approx(100.0)
    un = pareto.loc[pareto["config"] == "none", "metabolic_W_per_kg"].iloc[0]
    a1 = savings[savings["label"] == "pendulum_a1"].iloc[0]
    assert a1["saving_W_per_kg"] == pytest.approx(un - a1["metabolic_W_per_kg"], abs=1e-8)  # CSVs: 10 digits
    profiles = list((result.out_dir / "trials").glob("*/profiles/mono_pendulum_a1_*.csv"))
    assert len(profiles) == 1
    report = (result.out_dir / "report.html").read_text()
    assert "buildable devices" in report and "fig-assist-mono" in report


def test_assist_needs_a_design_of_each_configuration(tmp_path, subjects):
    from paretoexo.study.runner import run_study
    from paretoexo.study.spec import load_study

    study = load_study(_study_file(tmp_path, subjects, 'configs = ["bi"]\nsprings = ["cycle"]'))
    with pytest.raises(InputError, match=r"\[designs\]: has no bi design"):
        run_study(study, out_dir=tmp_path / "out", use_cache=False, progress=lambda m: None)


def test_fitted_window_without_the_grf(gait10):
    """Where the bundle's GRF cannot be read the fitted window tries the cycle and the spans
    only; a stance window is an error naming what is missing."""
    from dataclasses import replace

    from paretoexo.assist.spring import fit_passive

    bare = replace(gait10, metadata={k: v for k, v in gait10.metadata.items() if k != "sources"})
    device = build_device(bare, "mono")
    theta, _ = _angles(bare, device)
    _, fits = fit_passive(bare, device, -30.0 * theta, window="fit")
    assert all(f.window not in ("stance", "swing") for f in fits)
    assert all(f.window == "cycle" for f in fits)       # a whole-cycle spring is exact here
    with pytest.raises(InputError, match="metadata 'sources'"):
        fit_passive(bare, device, -30.0 * theta, window="stance")
