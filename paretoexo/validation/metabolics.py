"""Agreement of ParetoExo's muscle energetics with OpenSim's Umberger2010MuscleMetabolicsProbe.

Run by ``scripts/compare_metabolics.py [--step K] [--bundles GLOB ...]`` (:func:`report`,
which works in a temporary folder: OpenSim writes opensim.log into the working directory).

A. The tutorial's CMC states (gait10dof18musc, 0.63-1.89 s; every K-th frame):
   1. our formulas on OpenSim's muscle quantities versus OpenSim 4.6's probe (rigid tendon,
      and compliant tendon with the CMC fibre-length states);
   2. rigid versus compliant tendon (same q, u, activations, excitations);
   3. OpenSim 4.6's probe versus the tutorial's stored probe output (an OpenSim 3.x run),
      with 4.6's defaults and with the 3.x behaviour (no Bhargava recruitment, no negative
      work, no non-negative-total rule).
B. Every bundle under subjects/ (or --bundles): metabolics() on the bundle versus OpenSim's
   probe evaluated by OpenSim on the same states, for static-optimisation activations
   (paretoexo.core.solve, unassisted) and, for gait10dof18musc, the CMC activations/excitations
   interpolated at the bundle's times. Whole body within 1 %, each muscle within 2 %.
"""
from __future__ import annotations

import os
import tempfile
import time as _time

import numpy as np

from paretoexo.config import data_path, subjects_dir
from paretoexo.core import metabolics as M
from paretoexo.io.storage import read_table
from paretoexo.io.trial import Trial
from paretoexo.opensim.energetics import energetics_parameters
from paretoexo.opensim.muscles import NO_RIGID_TENDON
from paretoexo.opensim.probe import opensim_metabolics, opensim_probe, trial_model_path

CMC = ("Tutorials", "Design_to_Reduce_Metabolic_Cost", "CMC", "ResultsCMC")
PROBE_MODEL = ("Models", "Gait10dof18musc", "subject01_metabolics.osim")
OPENSIM3 = M.EnergeticsOptions(use_bhargava_recruitment_model=False,
                               include_negative_mechanical_work=False,
                               forbid_negative_total_power=False, basal_rate_on=False)


def rel(a, b):
    return (np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b))


def cmc_states(step):
    import opensim as osim

    states = read_table(data_path(*CMC, "walk_subject_states.sto"))
    controls = read_table(data_path(*CMC, "walk_subject_controls.sto"))
    probes = read_table(data_path(*CMC, "walk_subject_MetabolicsReporter_probes.sto"))
    model_path = data_path(*PROBE_MODEL)
    model = osim.Model(str(model_path))
    muscles = [model.getMuscles().get(i).getName() for i in range(model.getMuscles().getSize())]
    coords = [model.getCoordinateSet().get(i).getName()
              for i in range(model.getCoordinateSet().getSize())]
    rows = np.arange(0, len(states.time), step)

    def cols(table, names, suffix=""):
        return np.column_stack([table.column(n + suffix)[rows] for n in names])

    mus = [model.getMuscles().get(n) for n in muscles]
    return dict(model=model_path, muscles=muscles, coords=coords, time=states.time[rows],
                q=cols(states, coords), qdot=cols(states, coords, "_u"),
                a=cols(states, muscles, ".activation"),
                lf=cols(states, muscles, ".fiber_length"), u=cols(controls, muscles),
                probes=probes, rows=rows,
                f0=np.array([m.getMaxIsometricForce() for m in mus]),
                l0=np.array([m.getOptimalFiberLength() for m in mus]),
                vmax=np.array([m.getMaxContractionVelocity() for m in mus]))


def section_a(step):
    s = cmc_states(step)
    sigma, ratio, prov = energetics_parameters(s["model"], s["muscles"])
    print(f"A. CMC states of the metabolic-cost tutorial: {len(s['time'])} frames "
          f"{s['time'][0]:.3f}-{s['time'][-1]:.3f} s, {len(s['muscles'])} muscles")
    print(f"   parameters: {prov}")
    evs = {}
    for rigid in (True, False):
        for name, opts in (("4.6 defaults", M.EnergeticsOptions(basal_rate_on=False)),
                           ("3.x behaviour", OPENSIM3)):
            t0 = _time.perf_counter()
            ev = opensim_probe(s["model"], s["time"], s["coords"], s["q"], s["qdot"],
                               s["muscles"], s["a"], s["u"], sigma, ratio, opts,
                               rigid_tendon=rigid, fiber_lengths=s["lf"])
            wall = _time.perf_counter() - t0
            mass = M.muscle_mass(s["f0"], sigma, s["l0"], opts.density)
            terms = M.umberger_heat_and_work(ev.excitation, ev.activation, ev.fiber_length
                                             / s["l0"], ev.fiber_velocity,
                                             ev.active_fiber_force, ev.fl_active, s["l0"],
                                             s["vmax"], ratio, mass, opts)
            ours = sum(terms) * mass
            tendon = "rigid" if rigid else "compliant"
            print(f"   A1 {tendon:9s} {name:13s}: OpenSim {ev.average(ev.total):8.2f} W, "
                  f"ours {M.cycle_average(ev.time, ours.sum(1)):8.2f} W, max |diff| any "
                  f"muscle/frame {np.abs(ours - ev.per_muscle).max():.2e} W "
                  f"(OpenSim probe {wall:.2f} s)")
            evs[(rigid, name)] = ev
    r, c = evs[(True, "4.6 defaults")], evs[(False, "4.6 defaults")]
    print(f"   A2 rigid vs compliant tendon (4.6 defaults): {r.average(r.total):.1f} W vs "
          f"{c.average(c.total):.1f} W ({100 * rel(r.average(r.total), c.average(c.total)):+.1f} %)")
    vel_rms = np.sqrt(np.mean((r.fiber_velocity - c.fiber_velocity) ** 2, axis=0))
    len_rms = np.sqrt(np.mean((r.fiber_length - c.fiber_length) ** 2, axis=0))
    pm_r, pm_c = r.average(r.per_muscle), c.average(c.per_muscle)
    print("      muscle        rigid W  compl. W   fibre-length rms diff  fibre-vel rms diff")
    for j, m in enumerate(s["muscles"]):
        print(f"      {m:12s} {pm_r[j]:8.1f} {pm_c[j]:9.1f}   {len_rms[j] * 1000:10.2f} mm"
              f"         {vel_rms[j]:8.3f} m/s")

    probes = s["probes"]
    stored_total = np.interp(s["time"], probes.time, probes.column("metabolics_TOTAL"))
    print(f"   A3 stored tutorial probe (OpenSim 3.x CMC run, compliant): "
          f"{M.cycle_average(s['time'], stored_total):.1f} W on these frames "
          f"({M.cycle_average(probes.time, probes.column('metabolics_TOTAL')):.1f} W on all)")
    for name in ("4.6 defaults", "3.x behaviour"):
        ev = evs[(False, name)]
        print(f"      OpenSim 4.6 probe, {name:13s}, same states: {ev.average(ev.total):.1f} W "
              f"({100 * rel(ev.average(ev.total), M.cycle_average(s['time'], stored_total)):+.1f} %)")
    ev = evs[(False, "3.x behaviour")]
    print("      per muscle, 3.x behaviour vs stored: median |rel diff| over frames, cycle avg")
    for j, m in enumerate(s["muscles"]):
        stored = np.interp(s["time"], probes.time, probes.column("metabolics_" + m))
        d = np.median(np.abs(rel(ev.per_muscle[:, j], stored)))
        avg = rel(ev.average(ev.per_muscle[:, j]), M.cycle_average(s["time"], stored))
        print(f"      {m:12s} {100 * d:8.3f} %  {100 * avg:+8.3f} %")


def cmc_activity(trial):
    states = read_table(data_path(*CMC, "walk_subject_states.sto"))
    controls = read_table(data_path(*CMC, "walk_subject_controls.sto"))
    a = np.column_stack([np.interp(trial.time, states.time, states.column(m + ".activation"))
                         for m in trial.muscles])
    u = np.column_stack([np.interp(trial.time, controls.time, controls.column(m))
                         for m in trial.muscles])
    return a, u


def compare_bundle(trial, label, a, u=None):
    t0 = _time.perf_counter()
    ref = opensim_metabolics(trial, a, u)
    t_ref = _time.perf_counter() - t0
    note = ""
    if not np.array_equal(ref.activation, a):
        # Thelen2003Muscle keeps activation >= its minimum (0.01): compare on those.
        note = (f" [OpenSim raised {np.mean(ref.activation != a):.0%} of activations to "
                f"its minimum {ref.activation.min():.3f}; ours uses the same]")
        a = ref.activation
    t0 = _time.perf_counter()
    ours = M.metabolics(trial, a, u)  # OpenSim's defaults: basal on, probe total = whole body
    t_ours = _time.perf_counter() - t0
    if trial.metadata.get("_no_rigid_tendon"):
        # OpenSim cannot hold these states; check the formulas on OpenSim's own quantities.
        o = ours.options
        terms = M.umberger_heat_and_work(ref.excitation, ref.activation, ref.fiber_length
                                         / trial.optimal_fiber_length, ref.fiber_velocity,
                                         ref.active_fiber_force, ref.fl_active,
                                         trial.optimal_fiber_length,
                                         trial.max_contraction_velocity,
                                         trial.slow_twitch_ratio, ours.muscle_mass, o)
        on_theirs = sum(terms) * ours.muscle_mass
        print(f"   {label}: NOT COMPARABLE on rigid-tendon states: ours "
              f"{ours.whole_body_average_per_kg:.3f} W/kg, OpenSim "
              f"{ref.average(ref.total) / trial.mass:.3f} W/kg with compliant-tendon fibre "
              f"velocities (max |v_OpenSim - v_rigid| "
              f"{np.abs(trial.fiber_velocity - ref.fiber_velocity).max():.1e} m/s){note}")
        print(f"      our formulas on OpenSim's own muscle quantities: max |diff| "
              f"{np.abs(on_theirs - ref.per_muscle).max():.1e} W (probe max "
              f"{np.abs(ref.per_muscle).max():.0f} W)")
        return None
    whole, whole_ref = ours.whole_body_average, ref.average(ref.total)
    pm = rel(ours.per_muscle_average, ref.average(ref.per_muscle))
    worst = int(np.argmax(np.abs(pm)))
    print(f"   {label}: whole body (muscles + basal) ours {whole:8.2f} W = "
          f"{ours.whole_body_average_per_kg:6.3f} W/kg, OpenSim {whole_ref:8.2f} W, diff "
          f"{100 * rel(whole, whole_ref):+.1e} %; muscles only {ours.muscles_average_per_kg:6.3f}"
          f" W/kg; max per-muscle |diff| {100 * abs(pm[worst]):.1e} % ({trial.muscles[worst]})"
          f"; time ours {t_ours * 1000:.1f} ms, OpenSim {t_ref:.2f} s{note}")
    print(f"      states: max |fibre length - OpenSim| "
          f"{np.abs(trial.fiber_length - ref.fiber_length).max():.1e} m, "
          f"velocity {np.abs(trial.fiber_velocity - ref.fiber_velocity).max():.1e} m/s; "
          "terms (W): " + ", ".join(f"{k} {v:.1f}" for k, v in ours.term_averages.items()))
    return rel(whole, whole_ref), np.max(np.abs(pm))


def section_b(paths):
    print("B. Bundles: metabolics() versus OpenSim's probe on the same states")
    worst = [0.0, 0.0]
    for path in paths:
        trial = Trial.load(path)
        print(f"  {path.relative_to(subjects_dir()) if path.is_relative_to(subjects_dir()) else path}"
              f": {trial.n_frames} frames, {len(trial.muscles)} muscles, {trial.mass:.1f} kg; "
              f"energetics: {trial.metadata.get('energetics_source', '?')}")
        results = []
        import opensim as osim

        model = osim.Model(str(trial_model_path(trial)))
        classes = {model.getMuscles().get(i).getConcreteClassName()
                   for i in range(model.getMuscles().getSize())}
        if classes & set(NO_RIGID_TENDON):
            trial.metadata["_no_rigid_tendon"] = True
            print(f"   muscles are {', '.join(sorted(classes))}: OpenSim 4.6 cannot ignore "
                  "their tendon compliance, so its probe sees the rigid-tendon fibre length "
                  "with a compliant-tendon fibre velocity")
        try:
            from paretoexo.core.solve import solve

            sol = solve(trial, tendon="rigid")      # the bundle's states, as the probe's
            results.append(compare_bundle(trial, "static optimisation (u = a)",
                                          sol.activations))
        except ImportError as exc:
            print(f"   (no solver: {exc})")
        if "hamstrings_r" in trial.muscles:
            a, u = cmc_activity(trial)
            results.append(compare_bundle(trial, "CMC activations (u = a)        ", a))
            results.append(compare_bundle(trial, "CMC activations, CMC excitations", a, u))
        for r in (r for r in results if r is not None):
            worst = [max(worst[0], abs(r[0])), max(worst[1], r[1])]
    print(f"   worst whole-body |diff| {100 * worst[0]:.2e} % (limit 1 %), worst per-muscle "
          f"{100 * worst[1]:.2e} % (limit 2 %)")
    return worst[0] <= 0.01 and worst[1] <= 0.02


def report(step: int = 5, paths=None) -> bool:
    """Print sections A (CMC states, every ``step``-th frame) and B (the bundles ``paths``,
    default every .npz under ``subjects/``) in a temporary working folder (OpenSim writes
    opensim.log there); True when B is within its limits."""
    paths = [p.resolve() for p in (paths or sorted(subjects_dir().rglob("*.npz")))]
    old = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            section_a(step)
            return section_b(paths)
        finally:
            os.chdir(old)
