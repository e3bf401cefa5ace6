"""The HTML report (paper Fig. 4-6, Table II) and the statistics on a real study output: the
quick study (``studies/quick.toml``) run into a temporary folder once per session. The page
is loaded from a local file in headless Chromium: no console errors, no network requests,
every figure drawn and not blank, plotly.js embedded once. Significance marks are checked on
results with a known effect (6 synthetic subjects). The figures are checked as a reader sees
them: labels that do not overlap (their bounding boxes in the browser), a caption and axis
titles with units on every figure, a page that fits a 1400 px window, static images beside
the page; the data dictionary covers every output column."""
from __future__ import annotations

import json
import os
import re
import shutil
import sys
from pathlib import Path

import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from browser import Browser, chromium_binary, ink, png_pixels  # noqa: E402
from synthetic_results import metrics_with, write_results  # noqa: E402

from paretoexo.errors import InputError  # noqa: E402
from paretoexo.analysis.report import report_html, write_report  # noqa: E402
from paretoexo.analysis.stats import compute_stats, run_stats  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
BANNER = "* plotly.js v"


@pytest.fixture(scope="session")
def quick_study(tmp_path_factory) -> Path:
    """The real quick study's output folder (the study runner, solver, metabolics and
    penalties on the committed subject01 bundles)."""
    from paretoexo.study import load_study, run_study

    out = tmp_path_factory.mktemp("quick")
    run_study(load_study(REPO / "studies" / "quick.toml"), jobs=1, out_dir=out,
              progress=lambda message: None)
    return out


@pytest.fixture(scope="session")
def quick_report(quick_study) -> tuple[Path, str]:
    stats = run_stats(quick_study)
    path = write_report(quick_study, stats=stats, figures_dir=quick_study / "figures")
    return path, path.read_text()


@pytest.fixture(scope="module")
def chromium() -> str:
    binary = chromium_binary()
    if binary is None:
        message = "Chromium is not installed (apt-get install chromium); the browser test needs it"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"CI=true but {message}")
        pytest.skip(message)
    return binary


def _figure_ids(page: str) -> list[str]:
    return re.findall(r'<div id="(fig-[^"]+)" class="plotly-graph-div"', page)


def test_report_is_self_contained_with_plotly_once(quick_report):
    import plotly.offline

    path, page = quick_report
    assert path.name == "report.html"
    assert page.count(BANNER) == 1
    figures = _figure_ids(page)
    # Fig. 4, each subject's front, Fig. 6, and one profile figure per configuration and
    # condition; no optimised front in the folder: no Fig. 7
    assert figures[:3] == ["fig-pareto", "fig-subjects", "fig-inertia"]
    assert "fig-optimized" not in figures and "No optimised front" in page
    assert {"fig-profiles-mono-walk", "fig-profiles-bi-walk"} <= set(figures)
    assert page.count("Plotly.newPlot(") == len(figures)
    outside = page.replace(plotly.offline.get_plotlyjs(), "")
    assert not re.findall(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", outside)
    assert "<script src" not in outside


def test_report_loads_in_chromium(quick_report, chromium):
    path, page = quick_report
    figures = _figure_ids(page)
    browser = Browser(chromium)
    try:
        browser.open(path)
        all_drawn = browser.wait_until(
            "Array.from(document.querySelectorAll('.js-plotly-plot')).every(d => "
            "d._fullLayout && d.querySelectorAll('.scatterlayer .trace').length > 0)")
        drawn = browser.evaluate(
            "Array.from(document.querySelectorAll('.js-plotly-plot')).map(d => [d.id, "
            "d.querySelectorAll('.main-svg').length, "
            "d.querySelectorAll('.scatterlayer .trace').length])")
        shots = {fig: ink(png_pixels(browser.screenshot(f"#{fig}"))) for fig in figures}
        problems = browser.problems()
        urls = browser.requested_urls()
    finally:
        browser.close()
    assert problems == []
    assert all_drawn, drawn
    assert urls == [path.resolve().as_uri()]
    assert [d[0] for d in drawn] == figures
    assert all(svgs >= 1 and traces >= 2 for _, svgs, traces in drawn), drawn
    for fig, (colours, inked) in shots.items():
        assert colours >= 50 and inked > 0.02, (fig, colours, inked)


def test_browser_check_catches_errors_and_blank_figures(tmp_path, chromium):
    """The checks above can fail: an uncaught error, console.error, a failed load and an
    empty figure are all seen."""
    page = tmp_path / "broken.html"
    page.write_text("<html><body><div id='fig-empty' style='width:600px;height:300px'></div>"
                    "<script>console.error('broken figure'); notAFunction();</script>"
                    "<img src='missing.png'></body></html>")
    browser = Browser(chromium)
    try:
        browser.open(page)
        colours, inked = ink(png_pixels(browser.screenshot("#fig-empty")))
        problems = browser.problems()
    finally:
        browser.close()
    assert any("console.error: broken figure" in p for p in problems)
    assert any("notAFunction" in p for p in problems)
    assert colours < 50 and inked < 0.02


def test_report_content_real_study(quick_study, quick_report):
    _, page = quick_report
    provenance = json.loads((quick_study / "provenance.json").read_text())
    # which metabolic convention the numbers use
    conventions = set(pd.read_csv(quick_study / "pareto_all.csv")["metabolic_convention"])
    assert len(conventions) == 1
    assert f"<b>{next(iter(conventions))}</b> rate" in page
    # provenance of every input
    for bundle in provenance["bundles"]:
        assert bundle["path"] in page and bundle["sha256"] in page
    for design in provenance["designs"]:
        assert design["sha256"] in page and design["name"] in page
    assert provenance["study"]["sha256"] in page and provenance["code_version"] in page
    # Table II: ideal and the matched device of both configurations
    stats = compute_stats(quick_study)
    for _, m in stats.matched.iterrows():
        assert m["label"], m["rule"]  # the quick study's fronts reach the ideal's reduction
        assert f"limited “{m['label']}”" in page
        assert f"{m['label']} (matches ideal)" in page
    # one subject: the statistics say so instead of printing numbers
    import plotly.offline

    assert "too few subjects (1 with every cell; needs at least 3)" in page
    assert not re.search(r"F\(\d+, \d+\) =", page.replace(plotly.offline.get_plotlyjs(), ""))


def test_stats_real_study(quick_study):
    result = run_stats(quick_study)
    table = pd.read_csv(quick_study / "stats.csv")
    anova = table[table["test"].str.startswith("rm_anova")]
    assert len(anova) == len(result.table[result.table["test"].str.startswith("rm_anova")]) > 0
    assert anova["statistic"].isna().all()
    assert anova["note"].str.startswith("not tested").all()
    summary = pd.read_csv(quick_study / "pareto_summary.csv")
    front = summary[summary["non_dominated"] & (summary["label"] != "ideal")]
    for _, m in result.matched.iterrows():
        cell = front[(front["config"] == m["config"]) & (front["condition"] == m["condition"])]
        ideal = summary[(summary["config"] == m["config"]) & (summary["label"] == "ideal")
                        & (summary["condition"] == m["condition"])]
        within = cell[cell["metabolic_reduction_pct_mean"]
                      >= ideal["metabolic_reduction_pct_mean"].iloc[0] - result.tolerance_pp]
        # matched = the lowest-power non-dominated point within the tolerance
        assert m["label"] == within.sort_values("power_W_per_kg_mean")["label"].iloc[0]


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> Path:
    return write_results(tmp_path_factory.mktemp("synthetic"), metrics_with(3.0), profiles=True)


@pytest.fixture(scope="module")
def synthetic_stats(synthetic):
    return compute_stats(synthetic)


def test_report_carries_significance_marks(synthetic, synthetic_stats):
    page = write_report(synthetic, stats=synthetic_stats).read_text()
    # Table II: ideal vs matched "Ab" power differs in every subject -> superscripts + F(1, 5)
    assert "limited “Ab”" in page
    assert re.search(r"<sup>[a-z]</sup> power \(W/kg\), bi noload: F\(1, 5\) = [0-9.]+, p", page)
    # Fig. 4: points whose reduction differs from the ideal's carry a star, Ab matches
    assert '"Ac*"' in page and '"Ab (matches ideal)"' in page
    assert "<tr class='sig'>" in page


def test_report_single_trial_without_sd(tmp_path):
    """One subject, one trial: no SD anywhere, the report still says what it has."""
    folder = write_results(tmp_path, metrics_with(3.0), n_subjects=1, trials=1,
                           conditions=("noload",), caps=(70.0, 30.0), profiles=True)
    page = write_report(folder).read_text()
    assert "too few subjects (1 with every cell; needs at least 3)" in page
    assert "x one condition only" in page          # the reason, counted per family
    assert page.count(BANNER) == 1 and len(_figure_ids(page)) == 5


def test_report_is_deterministic(synthetic, synthetic_stats):
    assert report_html(synthetic, synthetic_stats) == report_html(synthetic, synthetic_stats)


def test_malformed_folder_names_file_and_column(synthetic, synthetic_stats, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(synthetic, bad)
    profile = next((bad / "trials").glob("*/profiles/bi_ideal.csv"))
    pd.read_csv(profile).drop(columns=["knee_r_net_moment"]).to_csv(profile, index=False)
    stats = synthetic_stats  # the profiles do not enter the statistics
    with pytest.raises(InputError, match=r"bi_ideal\.csv, column 'knee_r_net_moment': missing"):
        report_html(bad, stats)
    (bad / "provenance.json").unlink()
    with pytest.raises(InputError, match=r"provenance\.json: missing"):
        report_html(bad, stats)


def test_report_inertia_fronts_degradation_placement_selection(quick_study, quick_report):
    """Fig. 6 with both bases on one plot and the net panel, the degradation and selection
    tables; the selected design is the one a brute-force scan of pareto_summary.csv finds,
    and its muscle-impulse change matches the per-trial CSVs summed by hand."""
    import numpy as np

    from paretoexo.analysis.figures import BASES_SENTENCE
    from paretoexo.analysis.tables import read_tables

    _, page = quick_report
    tables = read_tables(quick_study)
    assert tables.selection == {"rule": "max_reduction", "basis": "adjusted",
                                "max_power_W_per_kg": 2.5}
    # brute force: the best buildable adjusted-front mean within 2.5 W/kg
    summary = pd.read_csv(quick_study / "pareto_summary.csv")
    best = None
    for _, row in summary.iterrows():
        if (row["non_dominated_adjusted"] and row["label"] not in ("ideal", "unassisted")
                and row["power_W_per_kg_mean"] <= 2.5
                and (best is None or row["adjusted_metabolic_reduction_pct_mean"]
                     > best["adjusted_metabolic_reduction_pct_mean"])):
            best = row
    assert f"selected: {best['design']} {best['label']}\"" in page    # the Fig. 6 annotation
    assert f"{best['label']} (selected)</td>" in page                    # the selection table
    assert html_escape(BASES_SENTENCE) in page
    for title in ("(a) ideal vs inertia-adjusted, walk", "(b) net (vs no device), walk",
                  "ideal basis: every bi-articular design", "inertia-adjusted: mono-articular",
                  "net: bi-articular"):
        assert title in page, title
    # muscle impulses in memory = the per-trial files; the gluteus change of the selected
    # design by hand (gait10dof18musc: glut_max_l + glut_max_r)
    changes = []
    for key in sorted(tables.pareto["trial_key"].unique()):
        csv = pd.read_csv(quick_study / "trials" / key / "muscle_impulse_Ns.csv")
        mine = tables.muscle_impulse[tables.muscle_impulse["trial_key"] == key]
        assert np.allclose(mine[csv.columns[2:]].to_numpy(float), csv.iloc[:, 2:].to_numpy(float))
        glut = csv["glut_max_l"] + csv["glut_max_r"]
        unassisted = glut[csv["label"] == "unassisted"].iloc[0]
        point = glut[(csv["config"] == best["config"]) & (csv["label"] == best["label"])].iloc[0]
        changes.append(100 * (point - unassisted) / unassisted)
    from paretoexo.analysis.selection import selection_table

    table = selection_table(tables.summary, tables.pareto, tables.muscle_impulse,
                            tables.selection)
    picked = table[table["selected"]].iloc[0]
    assert picked["gluteus_impulse_change_pct_mean"] == pytest.approx(np.mean(changes))
    assert picked["gluteus_impulse_change_pct_sd"] == pytest.approx(np.std(changes, ddof=1))
    assert "glut_max_l, glut_max_r" in page and "<h2>Design selection (Sec. V-C)</h2>" in page
    # degradation: the median over the front points of both trials, by numpy
    pareto = pd.read_csv(quick_study / "pareto_all.csv")
    for design in ("bi-articular", "mono-articular"):
        values = pareto[(pareto["design"] == design) & pareto["non_dominated"]
                        & (pareto["label"] != "ideal")]["degradation_pct"].to_numpy(float)
        median = np.median(values)
        text = f"{median:.2f}" if abs(median) >= 0.1 else f"{median:.2g}"
        assert re.search(rf"<td>{re.escape(design)}</td><td>walk</td><td>{len(values)} \(2 "
                         rf"trials\)</td><td>{re.escape(text)}</td>", page), design
    # one mono design only: the placement comparison says why it is empty
    assert "No placement comparison" in page


def html_escape(text: str) -> str:
    import html

    return html.escape(text)


# -- what a reader sees ----------------------------------------------------------------------

UNIT = re.compile(r"\((%|W/kg|N m)\)")

#: Per figure: its id, the caption below it, the titles of its axes, the bounding boxes of
#: its annotation texts (point labels and subplot titles) and of its legend entries.
FIGURE_FACTS = """
Array.from(document.querySelectorAll('.js-plotly-plot')).map(d => {
  const fig = d.closest('figure');
  const cap = fig ? fig.querySelector('figcaption') : null;
  const box = e => { const r = e.getBoundingClientRect();
                     return [r.left, r.top, r.right, r.bottom, e.textContent]; };
  return {id: d.id, caption: cap ? cap.textContent : '',
          xtitles: Array.from(d.querySelectorAll('.xtitle, [class^=x][class$=title]'))
                        .map(e => e.textContent),
          ytitles: Array.from(d.querySelectorAll('.ytitle, [class^=y][class$=title]'))
                        .map(e => e.textContent),
          labels: Array.from(d.querySelectorAll('.annotation .annotation-text'))
                       .filter(e => e.textContent.trim()).map(box),
          legend: Array.from(d.querySelectorAll('.legend .legendtext')).map(box),
          scroll: (d.querySelector('.legend .scrollbar') || {getAttribute: () => null})
                  .getAttribute('height')};
})
"""


def _overlaps(boxes):
    """Pairs of boxes (left, top, right, bottom, text) whose areas intersect."""
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            if min(a[2], b[2]) - max(a[0], b[0]) > 0.5 and min(a[3], b[3]) - max(a[1], b[1]) > 0.5:
                out.append((a[4], b[4]))
    return out


def test_report_reads_as_published(quick_report, chromium):
    """In a 1400 px window: the page does not scroll sideways; every figure has a caption
    below it and axis titles with units; no two labels (or legend entries) overlap; the
    ideal device is labelled on both Pareto fronts; legends do not scroll."""
    path, _ = quick_report
    browser = Browser(chromium, width=1400, height=2000)
    try:
        browser.open(path)
        assert browser.wait_until(
            "Array.from(document.querySelectorAll('.js-plotly-plot')).every(d => d._fullLayout"
            " && d.querySelectorAll('.annotation').length > 0)")
        width = browser.evaluate("document.documentElement.scrollWidth")
        facts = browser.evaluate(FIGURE_FACTS)
    finally:
        browser.close()
    assert width <= 1400, width
    assert len(facts) >= 4
    for fig in facts:
        assert fig["caption"].startswith("Fig. "), fig["id"]
        assert fig["xtitles"] and all(UNIT.search(t) for t in fig["xtitles"]), fig
        assert fig["ytitles"] and all(UNIT.search(t) for t in fig["ytitles"]), fig
        assert _overlaps(fig["labels"]) == [], (fig["id"], _overlaps(fig["labels"]))
        assert _overlaps(fig["legend"]) == [], fig["id"]
        assert fig["scroll"] in (None, "0"), fig["id"]      # the legend fits, no scroll bar
    pareto = next(f for f in facts if f["id"] == "fig-pareto")
    texts = [b[4] for b in pareto["labels"]]
    assert sum(t.startswith("ideal") for t in texts) == 2, texts   # mono and bi panels
    assert len(texts) >= 2 + 12, texts                           # titles + front labels
    profiles = [f for f in facts if f["id"].startswith("fig-profiles")]
    for fig in profiles:
        assert any("net joint moment" in b[4] for b in fig["legend"]), fig["id"]
        assert any("flexion +" in t for t in fig["ytitles"]), fig["ytitles"]


def test_static_images_beside_the_report(quick_study, quick_report):
    """Every figure of the report as an SVG in figures/, with its axis titles and its caption
    in figures/captions.md."""
    import xml.etree.ElementTree as ET

    from paretoexo.analysis.figures import report_figures
    from paretoexo.analysis.tables import read_tables

    folder = quick_study / "figures"
    figures = report_figures(read_tables(quick_study), run_stats(quick_study))
    assert set(figures) == {"fig4_pareto_fronts", "fig4b_subject_fronts", "fig6_inertia_fronts",
                            "fig5_profiles_mono_walk", "fig5_profiles_bi_walk"}
    captions = (folder / "captions.md").read_text()
    for name, fig in figures.items():
        svg = (folder / f"{name}.svg").read_text()
        root = ET.fromstring(svg)
        assert root.tag.endswith("svg")
        assert float(root.get("width")) == fig.layout.width
        assert "device power f2 (W/kg)" in svg or "gait cycle (%)" in svg
        assert fig.layout.meta["caption"] in captions


def test_profiles_one_convention_per_panel(quick_study):
    """Fig. 5 in flexion-positive joint space: for gait10dof18musc (knee_angle
    flexion-negative, knee_flexion_sign -1) the knee's joint torque and net moment are the
    profile file's columns negated, and the mono knee actuator (flexion-positive by
    definition) equals the knee's joint-space torque."""
    import numpy as np

    from paretoexo.analysis.figures import knee_signs, mean_profiles
    from paretoexo.analysis.tables import read_tables

    tables = read_tables(quick_study)
    signs = knee_signs(tables.provenance, tables.pareto)
    assert set(signs.values()) == {-1}
    prof = mean_profiles(tables.profiles, tables.pareto, "mono", "walk", "ideal", None, None,
                         signs)
    files = [pd.read_csv(p) for p in sorted((quick_study / "trials").glob(
        "*/profiles/mono_ideal.csv"))]
    sides = [tables.pareto[tables.pareto["trial_key"] == p.parts[-3]]["side"].iloc[0]
             for p in sorted((quick_study / "trials").glob("*/profiles/mono_ideal.csv"))]
    net = np.mean([-f[f"knee_{s}_net_moment"] for f, s in zip(files, sides)], axis=0)
    joint = np.mean([-f[f"knee_{s}_joint_torque"] for f, s in zip(files, sides)], axis=0)
    assert np.allclose(prof["knee_net"], net) and np.allclose(prof["knee_joint"], joint)
    assert np.allclose(prof["knee_actuator"], prof["knee_joint"], atol=1e-9)


def test_every_output_column_in_the_dictionary(quick_study):
    """Every column of pareto_all.csv and pareto_summary.csv (and of a profile CSV) has an
    entry with a meaning; reports/README.md carries the generated dictionary."""
    from paretoexo.sweep.columns import PROFILE, pareto_column, readme_text, summary_column

    pareto = pd.read_csv(quick_study / "pareto_all.csv")
    summary = pd.read_csv(quick_study / "pareto_summary.csv")
    assert all(pareto_column(c).meaning for c in pareto.columns)
    assert all(summary_column(c).meaning for c in summary.columns)
    profile = pd.read_csv(next((quick_study / "trials").glob("*/profiles/bi_ideal.csv")))
    patterns = {c.name for c in PROFILE}
    assert all(re.sub(r"^(hip|knee)_[rl]_", "<actuator>_", c) in patterns
               for c in profile.columns)
    readme = (REPO / "reports" / "README.md").read_text()
    assert readme_text(readme) == readme, "regenerate: columns.write_readme()"
    page = (quick_study / "report.html").read_text()
    for column in pareto.columns:
        assert f"<code>{column}</code>" in page, column


def test_summary_carries_every_numeric_column(quick_study):
    """pareto_summary.csv: mean and SD (ddof 1) of every numeric column of pareto_all.csv,
    checked by hand on one point; the count of trials leaning on reserves."""
    import numpy as np

    pareto = pd.read_csv(quick_study / "pareto_all.csv")
    summary = pd.read_csv(quick_study / "pareto_summary.csv")
    skip = {"hip_cap_Nm", "knee_cap_Nm"}
    numeric = [c for c in pareto.columns if pd.api.types.is_numeric_dtype(pareto[c])
               and pareto[c].dtype != bool and c not in skip]
    assert "objective" in numeric and "reserve_max_Nm" in numeric
    row = summary[(summary["design"] == "bi-articular") & (summary["label"] == "Cd")].iloc[0]
    rows = pareto[(pareto["design"] == "bi-articular") & (pareto["label"] == "Cd")]
    assert len(rows) == 2
    for c in numeric:
        values = rows[c].to_numpy(float)
        # the CSVs keep 10 significant digits: each value is off by up to 5e-10 of itself
        digits = 1e-9 * float(np.max(np.abs(values))) + 1e-12
        assert row[f"{c}_mean"] == pytest.approx(np.mean(values), rel=1e-9, abs=digits), c
        assert row[f"{c}_sd"] == pytest.approx(np.std(values, ddof=1), rel=1e-9, abs=digits), c
    assert row["n_trials_leaning_on_reserves"] == int(rows["leans_on_reserves"].sum())


def test_ties_are_points_whose_caps_never_bind(quick_study):
    """same_as, brute force over every pair of points of a design: B ties with an earlier
    (larger-cap) A exactly where, for each joint, the caps are equal or the cap binds in no
    frame of any trial for either, and then every trial's f1 and f2 agree."""
    import numpy as np

    pareto = pd.read_csv(quick_study / "pareto_all.csv")
    summary = pd.read_csv(quick_study / "pareto_summary.csv")
    summary["same_as"] = summary["same_as"].fillna("")
    n_ties = 0
    for design, cell in summary[summary["label"] != "unassisted"].groupby("design"):
        trials = pareto[pareto["design"] == design]
        rows = list(cell.itertuples())
        for k, b in enumerate(rows):
            expected = ""
            for a in rows[:k]:
                same = True
                for joint in ("hip", "knee"):
                    ca, cb = (getattr(r, f"{joint}_cap_Nm") for r in (a, b))
                    free = all(trials[trials["label"] == r.label][f"{joint}_fraction_at_cap"]
                               .eq(0).all() or r.label == "ideal" for r in (a, b))
                    same &= (ca == cb) or (np.isnan(ca) and np.isnan(cb)) or free
                if same:
                    expected = a.label
                    break
            assert b.same_as == expected, (design, b.label)
            if expected:
                n_ties += 1
                pa = trials[trials["label"] == expected].sort_values("trial_key")
                pb = trials[trials["label"] == b.label].sort_values("trial_key")
                for column in ("metabolic_reduction_pct", "power_W_per_kg"):
                    assert np.allclose(pa[column], pb[column], rtol=1e-6, atol=0)
    assert n_ties > 0


def test_profile_files_carry_the_labels(quick_study):
    """Profile files are named configuration_label_caps; each label matches its caps in
    pareto_all.csv."""
    pareto = pd.read_csv(quick_study / "pareto_all.csv")
    key = pareto["trial_key"].iloc[0]
    names = sorted(p.stem for p in (quick_study / "trials" / key / "profiles").glob("*.csv"))
    capped = pareto[(pareto["trial_key"] == key) & pareto["hip_cap_Nm"].notna()]
    expected = sorted([f"{r.config}_{r.label}_hip{r.hip_cap_Nm:g}_knee{r.knee_cap_Nm:g}"
                       for r in capped.itertuples()] + ["bi_ideal", "mono_ideal"])
    assert names == expected


def test_provenance_git_commit_and_packages(quick_study):
    """provenance.json names the checkout's commit (git itself asked here) and the installed
    version of every package the results pass through."""
    import importlib.metadata
    import subprocess

    provenance = json.loads((quick_study / "provenance.json").read_text())
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True,
                          text=True)
    assert provenance["git_commit"] == (head.stdout.strip() if head.returncode == 0
                                        else "unknown")
    for name in ("numpy", "numba", "pandas", "plotly", "opensim", "statsmodels", "cvxpy"):
        assert provenance["packages"][name] == importlib.metadata.version(name)
    assert {b["knee_flexion_sign"] for b in provenance["bundles"]} == {-1}
    page = (quick_study / "report.html").read_text()
    assert provenance["git_commit"] in page
    assert f"<code>plotly</code> {importlib.metadata.version('plotly')}" in page
    assert "<dt>tendons</dt><dd>the model&#x27;s own: compliant" in page   # the default


def test_reader_checks_can_fail(tmp_path, chromium):
    """The checks above see overlapping labels, a missing caption, axis titles without units
    and a page wider than the window."""
    import plotly.graph_objects as go
    import plotly.offline

    fig = go.Figure(go.Scatter(x=[0, 1], y=[0, 1]))
    fig.add_annotation(x=0.5, y=0.5, text="first label", showarrow=False)
    fig.add_annotation(x=0.5, y=0.5, text="second label", showarrow=False)
    fig.update_layout(width=600, height=400, xaxis_title="power", yaxis_title="reduction")
    div = fig.to_html(full_html=False, include_plotlyjs=False, div_id="fig-bad")
    page = tmp_path / "bad.html"
    page.write_text(f"<html><head><script>{plotly.offline.get_plotlyjs()}</script></head><body>"
                    f"{div}<div style='width:2000px'>wide</div></body></html>")
    browser = Browser(chromium, width=1400, height=900)
    try:
        browser.open(page)
        assert browser.wait_until("document.querySelector('.annotation') !== null")
        width = browser.evaluate("document.documentElement.scrollWidth")
        (facts,) = browser.evaluate(FIGURE_FACTS)
    finally:
        browser.close()
    assert width > 1400
    assert facts["caption"] == ""
    assert not any(UNIT.search(t) for t in facts["xtitles"] + facts["ytitles"])
    assert _overlaps(facts["labels"]) == [("first label", "second label")]


# -- overlays: each subject's front, the optimised front, the bootstrap intervals ----------

def _brute_front(points: dict) -> set:
    """Labels of the non-dominated points of {label: (f1, power)}, by comparing every pair
    (maximise f1, minimise power; equal points do not dominate each other)."""
    out = set()
    for a, (f1, p) in points.items():
        if not any(g1 >= f1 and gp <= p and (g1 > f1 or gp < p)
                   for b, (g1, gp) in points.items() if b != a):
            out.add(a)
    return out


@pytest.fixture(scope="module")
def spread(tmp_path_factory) -> Path:
    """Four synthetic subjects whose cap losses differ, so that their own fronts differ, with
    the bootstrap columns merged into the summary as the study runner does."""
    from paretoexo.analysis.uncertainty import KEY_COLUMNS, bootstrap_summary

    def metrics(s, condition, t, config, hip, knee):
        base = metrics_with(3.0)(s, condition, t, config, hip, knee)
        if hip is not None:     # subject s pays (s + 1) x more for a small knee cap
            base["reduction"] -= 0.02 * (s + 1) * (70 - knee) * (1 + 0.3 * ((hip + s) % 3))
        return base

    folder = write_results(tmp_path_factory.mktemp("spread"), metrics, n_subjects=4,
                           conditions=("noload",), profiles=True)
    pareto = pd.read_csv(folder / "pareto_all.csv")
    summary = pd.read_csv(folder / "pareto_summary.csv")
    extra = bootstrap_summary(pareto, seed=0, n_resamples=500)
    summary.merge(extra, on=KEY_COLUMNS, how="left").to_csv(folder / "pareto_summary.csv",
                                                            index=False)
    return folder


def test_subject_fronts_are_each_subjects_own_non_dominated_set(spread):
    from paretoexo.analysis.overlays import subject_front_figure, subject_fronts
    from paretoexo.analysis.tables import read_tables

    pareto = pd.read_csv(spread / "pareto_all.csv")
    fronts = subject_fronts(pareto)
    tables = read_tables(spread)
    fig = subject_front_figure(tables.pareto, tables.summary, "whole-body")
    lines = {}
    for trace in fig.data:
        if trace.legendgroup == "subjects":
            who = tuple(trace.text[0].split(":")[0].split(", "))      # subject, configuration
            lines.setdefault(who, []).append((list(trace.x), list(trace.y)))
    distinct = set()
    for subject in sorted(pareto["subject"].unique()):
        for config in ("mono", "bi"):
            rows = pareto[(pareto["subject"] == subject) & (pareto["config"] == config)]
            points = {}       # the subject's mean over its trials, by hand
            for label, block in rows.groupby("label"):
                points[label] = (block["metabolic_reduction_pct"].mean(),
                                 block["power_W_per_kg"].mean())
            expected = _brute_front(points)
            mine = fronts[(fronts["subject"] == subject) & (fronts["config"] == config)]
            assert set(mine[mine["non_dominated"]]["label"]) == expected, (subject, config)
            distinct.add(frozenset(expected))
            ordered = sorted((points[lb][1], points[lb][0]) for lb in expected)
            (drawn,) = lines[subject, f"{config}-articular"]      # one line per panel
            assert drawn[0] == pytest.approx([p for p, _ in ordered])
            assert drawn[1] == pytest.approx([f for _, f in ordered])
    assert len(distinct) >= 2         # the subjects' fronts do differ


def test_front_figures_carry_the_bootstrap_intervals(spread):
    """Fig. 4's band outlines the summary's 95 % interval of the mean f1 along each front;
    its "95 % CI bars" button sets bars from mean to each bound, the SD button ± 1 SD."""
    import numpy as np

    from paretoexo.analysis.figures import pareto_front_figure
    from paretoexo.analysis.tables import read_tables

    summary = pd.read_csv(spread / "pareto_summary.csv")
    fig = pareto_front_figure(read_tables(spread).summary, None, "whole-body")
    bi = summary[(summary["config"] == "bi") & summary["non_dominated"]].sort_values(
        "power_W_per_kg_mean")
    band = next(t for t in fig.data if t.fill == "toself" and t.legendgroup == "bi-band")
    n = len(bi)
    assert list(band.x[:n]) == pytest.approx(bi["power_W_per_kg_mean"].tolist())
    assert list(band.y[:n]) == pytest.approx(bi["metabolic_reduction_pct_ci_high"].tolist())
    assert list(band.y[n:2 * n]) == pytest.approx(bi["metabolic_reduction_pct_ci_low"][::-1].tolist())
    assert (bi["metabolic_reduction_pct_ci_low"] <= bi["metabolic_reduction_pct_mean"]).all()
    buttons = {b.label: b for b in fig.layout.updatemenus[0].buttons}
    assert list(buttons) == ["SD bars", "95 % CI bars", "no bars"]
    indices = buttons["95 % CI bars"].args[1]
    front = next(k for k, t in enumerate(fig.data) if t.name == "bi-articular: non-dominated front")
    ci = buttons["95 % CI bars"].args[0]["error_y"][indices.index(front)]
    high = bi["metabolic_reduction_pct_ci_high"] - bi["metabolic_reduction_pct_mean"]
    low = bi["metabolic_reduction_pct_mean"] - bi["metabolic_reduction_pct_ci_low"]
    assert ci["array"] == pytest.approx(high.tolist()) and ci["arrayminus"] == pytest.approx(low.tolist())
    sd = buttons["SD bars"].args[0]["error_y"][indices.index(front)]
    assert sd["array"] == pytest.approx(bi["metabolic_reduction_pct_sd"].tolist())
    assert np.all(np.isfinite(ci["array"]))


def _staircase_area(f1, power, ref) -> float:
    """Hypervolume by hand: the union of rectangles [ref f1, f1_i] x [power_i, ref power],
    summed as horizontal strips between consecutive powers."""
    pts = sorted((p, f) for f, p in zip(f1, power) if f > ref[0] and p < ref[1])
    area, best = 0.0, ref[0]
    edges = [p for p, _ in pts] + [ref[1]]
    for k, (p, f) in enumerate(pts):
        best = max(best, f)
        area += (best - ref[0]) * (edges[k + 1] - p)
    return area


def test_optimized_front_overlay(spread, tmp_path, chromium):
    """With optimized_front.csv in the folder, Fig. 7 draws its points over the grid front of
    each design (and of both together), with the hypervolume of both at one reference point in
    the panel title (areas by hand), and the report's table counts the points each front
    dominates (every pair compared) and says where each offers more."""
    from paretoexo.analysis.figures import report_figures
    from paretoexo.analysis.tables import read_tables

    folder = tmp_path / "with-optimized"
    shutil.copytree(spread, folder)
    summary = pd.read_csv(folder / "pareto_summary.csv")
    grid = summary[(summary["design"] == "bi-articular") & summary["non_dominated_adjusted"]]
    g1 = grid["adjusted_metabolic_reduction_pct_mean"].to_numpy()
    g2 = grid["power_W_per_kg_mean"].to_numpy()
    # an optimised front: 0.5 pp above the grid's at the grid's own powers but the most
    # frugal one, and one point beyond the grid's least frugal one
    order = g2.argsort()
    o2 = list(g2[order][1:]) + [g2.max() * 1.05]
    o1 = list(g1[order][1:] + 0.5) + [g1.max() + 0.7]
    rows = [{"design": "bi-articular", "config": "bi", "actuator": "paper-module",
             "device": "bi-articular", "hip_cap_Nm": 40.0 + k, "knee_cap_Nm": 50.0,
             "basis": "adjusted", "f1_pct": f, "power_W_per_kg": p, "device_mass_kg": 12.8,
             "n_trials": 12, "generation": 3, "condition": "noload"}
            for k, (f, p) in enumerate(zip(o1, o2))]
    pd.DataFrame(rows).to_csv(folder / "optimized_front.csv", index=False)
    tables = read_tables(folder)
    stats = compute_stats(tables)
    figures = report_figures(tables, stats)
    fig = figures["fig7_optimized_fronts"]
    optimized = [t for t in fig.data if t.legendgroup == "optimized"]
    assert len(optimized) == 1                    # one design: no "every design" panel
    assert list(optimized[0].x) == pytest.approx(sorted(o2))
    assert list(optimized[0].y) == pytest.approx([f for _, f in sorted(zip(o2, o1))])
    grid_trace = next(t for t in fig.data if t.legendgroup == "grid-front")
    assert sorted(grid_trace.x) == pytest.approx(sorted(g2))
    noload = summary[(summary["condition"] == "noload") & (summary["label"] != "unassisted")]
    ref = (0.0, 1.1 * max(noload["power_W_per_kg_mean"].max(), max(o2)))
    title = fig.layout.annotations[0].text
    hv = re.search(r"grid ([0-9.]+), optimized ([0-9.]+) %·W/kg", title)
    assert float(hv.group(1)) == pytest.approx(_staircase_area(g1, g2, ref), abs=0.005)
    assert float(hv.group(2)) == pytest.approx(_staircase_area(o1, o2, ref), abs=0.005)
    assert f"{ref[1]:.3g} W/kg" in fig.layout.meta["caption"]
    # the table: grid points some optimised point dominates, and the other way, by hand
    beaten = sum(any(f >= a and p <= b and (f > a or p < b) for f, p in zip(o1, o2))
                 for a, b in zip(g1, g2))
    beating = sum(any(f >= a and p <= b and (f > a or p < b) for f, p in zip(g1, g2))
                  for a, b in zip(o1, o2))
    assert beaten == len(g1) - 1 and beating == 0
    page = report_html(tables, stats, figures)
    path = folder / "report.html"
    path.write_text(page)
    assert (f"<td>{beaten} of {len(g1)}</td><td>{beating} of {len(o1)}</td>") in page
    # below the optimised front's most frugal point only the grid has a point; above it the
    # optimised front is 0.5 pp higher
    lo, first = g2[order][1], g2[order][0]
    assert f"grid {first:.2f}–{lo:.2f} W/kg (only it has a point); optimized {lo:.2f}–" in page
    assert "fig-optimized" in _figure_ids(page)
    browser = Browser(chromium)
    try:
        browser.open(path)
        drawn = browser.wait_until("!!(d => d && d._fullLayout)(document.getElementById('fig-optimized'))")
        ci = browser.evaluate(
            "(() => { const d = document.getElementById('fig-pareto');"
            " const b = d.layout.updatemenus[0].buttons[1];"
            " Plotly.restyle(d, b.args[0], b.args[1]);"
            " return d._fullData.filter(t => t.error_y && t.error_y.visible).length; })()")
        problems = browser.problems()
    finally:
        browser.close()
    assert drawn and ci > 0 and problems == []
