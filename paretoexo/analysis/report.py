"""The HTML report of a study output folder (paper Sec. IV-V, Fig. 4-6, Table II).

``write_report(out_dir)`` reads the folder ``paretoexo run`` writes (``pareto_all.csv``,
``pareto_summary.csv``, ``trials/<trial>/profiles/*.csv``, ``provenance.json``) and writes
``out_dir/report.html``: one self-contained, offline page (plotly.js embedded once, no
network access), laid out for a 1400 px window, with

* Pareto fronts per configuration and condition on shared axes, mean f1 versus mean f2 over
  trials, thin SD bars the reader can hide, the non-dominated points joined and labelled
  where a label fits (:mod:`paretoexo.analysis.labels`), ties merged (Fig. 4);
* the ideal fronts of the configurations and the inertia-adjusted and net fronts of every
  design, each design in its own colour and marker (Fig. 6);
* the assistance torques of the non-dominated devices over the gait cycle: joint-space
  torque beside the net joint moment in one stated sign, actuator-space torque in its own
  panels (Fig. 5);
* the Table II analogue: ideal device versus the torque-limited device that matches its
  metabolic reduction (:func:`paretoexo.analysis.stats.matched_points` defines "matches");
* the significance marks and ANOVA tables of :mod:`paretoexo.analysis.stats`;
* reserve use per trial, the data dictionary of every output column
  (:mod:`paretoexo.sweep.columns`) and the provenance of every input.

Every figure has a caption below it; the figures themselves are built in
:mod:`paretoexo.analysis.figures` (:func:`~paretoexo.analysis.figures.report_figures`, and
:func:`~paretoexo.analysis.figures.write_figures` for the SVGs).
"""
from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np
import pandas as pd

from paretoexo.analysis.figures import (CONFIG_NAMES, PENALISED_BASES, PLOT_CONFIG, caps_text,
                                       caption_of, conditions_in, config_summary, configs_in,
                                       distinct_points, matched_label, metabolic_conventions,
                                       point_ties, report_figures, tie_label,
                                       write_figures)
from paretoexo.analysis.tasks import tasks_html
from paretoexo.analysis.overlays import comparison_html, front_comparisons, hypervolume_html
from paretoexo.analysis.stats import ALPHA, OUTCOME_NAMES, StatsResult, compute_stats, format_test
from paretoexo.analysis.selection import (KNEE_PLACEMENT, MUSCLE_GROUPS, degradation_table,
                                          muscle_group_columns, placement_table,
                                          select_design, selection_table)
from paretoexo.analysis.tables import StudyTables, as_tables
from paretoexo.assist.report import assist_html
from paretoexo.io.storage import atomic_write_text
from paretoexo.options import describe_tendons
from paretoexo.sweep.columns import PARETO_ALL, SUMMARY_ONLY, PROFILE, Column

def fronts_table_html(summary: pd.DataFrame) -> str:
    """The non-dominated points of every front, without (per configuration) and with the
    mass/inertia penalties (per design), in order of power: what a designer picks from.
    Tied points (the summary's ``same_as``) are one row, ``Ea = Eb = Ec``."""
    assisted = summary[(summary["config"] != "none") & (summary["label"] != "unassisted")]
    lines = ["<div class='wide'><table class='data'><thead><tr><th>front</th><th>design</th>"
             "<th>condition</th><th>point</th><th>hip / knee cap (N m)</th>"
             "<th>f1 reduction (%)</th><th>f2 power (W/kg)</th><th>hip power (W/kg)</th>"
             "<th>knee power (W/kg)</th></tr></thead><tbody>"]
    blocks = [("without mass/inertia", config_summary(summary), "non_dominated",
               "metabolic_reduction_pct")]
    blocks.append(("inertia-adjusted", assisted, "non_dominated_adjusted",
                   "adjusted_metabolic_reduction_pct"))
    for front_name, frame, flag, f1 in blocks:
        if flag not in frame.columns:
            continue
        for (design, condition), cell in frame.groupby(["design", "condition"], sort=True):
            ties = point_ties(cell) if flag == "non_dominated" else {}
            front = cell[cell[flag].astype(bool)]
            front = (distinct_points(front) if ties else front).sort_values("power_W_per_kg_mean")
            for _, row in front.iterrows():
                lines.append(
                    f"<tr><td>{front_name}</td><td>{html.escape(design)}</td>"
                    f"<td>{html.escape(condition)}</td>"
                    f"<td>{html.escape(tie_label(row['label'], ties))}</td>"
                    f"<td>{caps_text(row)}</td><td>{_mean_sd(row, f1)}</td>"
                    f"<td>{_mean_sd(row, 'power_W_per_kg')}</td>"
                    f"<td>{_mean_sd(row, 'hip_power_W_per_kg')}</td>"
                    f"<td>{_mean_sd(row, 'knee_power_W_per_kg')}</td></tr>")
    lines.append("</tbody></table></div>")
    return "\n".join(lines)


def front_counts_html(summary: pd.DataFrame) -> str:
    """Why so many points are non-dominated: per configuration and condition, the points,
    the non-dominated ones, how many of those are ties, and how monotone the front is."""
    cells = config_summary(summary)
    rows = []
    for (config, condition), cell in cells.groupby(["config", "condition"], sort=True):
        nd = cell[cell["non_dominated"].astype(bool)]
        distinct = distinct_points(nd)
        rows.append(f"<tr><td>{html.escape(CONFIG_NAMES.get(config, config))}</td>"
                    f"<td>{html.escape(condition)}</td><td>{len(cell)}</td><td>{len(nd)}</td>"
                    f"<td>{len(nd) - len(distinct)}</td><td>{len(distinct)}</td></tr>")
    return ("<p class='note'>Why most points are non-dominated: lowering a cap that binds "
            "lowers both the reduction f1 and the power f2, so the points of a cap grid lie "
            "along one monotone trade-off and few are beaten on both scores at once; and points "
            "whose caps never bind (fraction_at_cap 0) solve the same problem as a larger-cap "
            "point and tie with it (column <code>same_as</code> of pareto_summary.csv). Ties "
            "are counted once below and merged in the figures and tables.</p>"
            "<table class='data'><thead><tr><th>configuration</th><th>condition</th>"
            "<th>points</th><th>non-dominated</th><th>of them ties</th>"
            "<th>distinct front points</th></tr></thead><tbody>" + "".join(rows)
            + "</tbody></table>")


TABLE_COLUMNS = [("hip_power_W_per_kg", "hip power (W/kg)"),
                 ("knee_power_W_per_kg", "knee power (W/kg)"),
                 ("power_W_per_kg", "total power f2 (W/kg)"),
                 ("metabolic_reduction_pct", "metabolic reduction f1 (%)"),
                 ("hip_peak_positive_power_W_per_kg", "max hip power (W/kg)"),
                 ("knee_peak_positive_power_W_per_kg", "max knee power (W/kg)")]


def _number(value: float) -> str:
    """Two decimals, or two significant digits for small magnitudes (an SD of 0.004)."""
    return f"{value:.2f}" if value == 0 or abs(value) >= 0.1 else f"{value:.2g}"


def _mean_sd(row, metric: str) -> str:
    mean, sd = row[f"{metric}_mean"], row.get(f"{metric}_sd", np.nan)
    if pd.isna(mean):
        return "–"
    return _number(mean) + ("" if pd.isna(sd) else f" ± {_number(sd)}")


def table2_html(summary: pd.DataFrame, stats: StatsResult | None) -> str:
    """Table II analogue: ideal versus the matched torque-limited device, mean ± SD over
    trials, superscript letters where the two differ significantly (footnotes give F(df),
    p)."""
    cells = config_summary(summary)
    head = "".join(f"<th>{html.escape(t)}</th>" for _, t in TABLE_COLUMNS)
    lines = ["<table class='data'><thead><tr><th>configuration</th><th>device</th>"
             f"<th>condition</th>{head}</tr></thead><tbody>"]
    notes, untested = [], set()
    for config in configs_in(cells):
        for condition in conditions_in(cells):
            cell = cells[(cells["config"] == config) & (cells["condition"] == condition)]
            matched = matched_label(stats, config, condition)
            letters = {}
            for metric, _ in TABLE_COLUMNS:
                row = stats.device_test(config, condition, metric) if stats and matched else None
                if row is None:
                    continue
                if row.get("significant"):
                    letter = chr(ord("a") + len(notes))
                    letters[metric] = letter
                    notes.append(f"<sup>{letter}</sup> {html.escape(OUTCOME_NAMES[metric])}, "
                                 f"{html.escape(config)} {html.escape(condition)}: "
                                 f"{html.escape(format_test(row))}")
                elif pd.isna(row.get("statistic")):
                    untested.add(str(row.get("note", "")))
            for label in ("ideal", matched):
                if not label:
                    continue
                point = cell[cell["label"] == label]
                if point.empty:
                    continue
                point = point.iloc[0]
                device = "ideal" if label == "ideal" else f"limited “{html.escape(label)}”"
                values = "".join(
                    f"<td>{_mean_sd(point, m)}"
                    + (f"<sup>{letters[m]}</sup>" if m in letters else "") + "</td>"
                    for m, _ in TABLE_COLUMNS)
                lines.append(f"<tr><td>{html.escape(CONFIG_NAMES.get(config, config))}</td>"
                             f"<td>{device}</td><td>{html.escape(condition)}</td>{values}</tr>")
            if not matched:
                lines.append(f"<tr><td>{html.escape(CONFIG_NAMES.get(config, config))}</td>"
                             f"<td colspan='{len(TABLE_COLUMNS) + 2}'>no torque-limited device "
                             f"matches the ideal in {html.escape(condition)}</td></tr>")
    lines.append("</tbody></table>")
    if notes:
        lines.append("<p class='note'>Superscripts: ideal and matched device differ, one-way "
                     f"repeated-measures ANOVA, p &lt; {ALPHA:g}.<br>" + "<br>".join(notes) + "</p>")
    if untested:
        lines.append("<p class='note'>Ideal versus matched device: "
                     + "; ".join(html.escape(u) for u in sorted(untested)) + ".</p>")
    return "\n".join(lines)


def degradation_html(pareto: pd.DataFrame) -> str:
    """Median and IQR of ``degradation_pct`` over the torque-limited points of each trial's
    ideal-basis front, per design and condition (:func:`selection.degradation_table`)."""
    table = degradation_table(pareto)
    if table.empty:
        return "<p>No front point with a finite degradation.</p>"
    rows = "".join(
        f"<tr><td>{html.escape(CONFIG_NAMES.get(r.config, r.config))}</td>"
        f"<td>{html.escape(r.design)}</td><td>{html.escape(r.condition)}</td>"
        f"<td>{r.n_points} ({r.n_trials} trials)</td><td>{_number(r.median_pct)}</td>"
        f"<td>{_number(r.iqr_pct)} ({_number(r.p25_pct)}–{_number(r.p75_pct)})</td></tr>"
        for r in table.itertuples())
    return ("<table class='data'><thead><tr><th>configuration</th><th>design</th>"
            "<th>condition</th><th>front points</th><th>median degradation (%)</th>"
            "<th>IQR (p25–p75) (%)</th></tr></thead>"
            f"<tbody>{rows}</tbody></table>")


def placement_html(summary: pd.DataFrame) -> str:
    """The knee-actuator placements against the knee placement
    (:func:`selection.placement_table`)."""
    table = placement_table(summary)
    if table.empty:
        return (f"<p>No placement comparison: the study has no design "
                f"‘{html.escape(KNEE_PLACEMENT)}’ (the knee placement) with other designs of "
                "its configuration.</p>")
    rows = "".join(
        f"<tr><td>{html.escape(r.design)}</td><td>{html.escape(r.reference)}</td>"
        f"<td>{html.escape(r.condition)}</td><td>{r.n_cap_pairs}</td>"
        f"<td>{_number(r.median_improvement_pct)}</td><td>{_number(r.iqr_improvement_pct)}</td>"
        f"<td>{_number(r.median_difference_pp)}</td><td>{_number(r.iqr_difference_pp)}</td></tr>"
        for r in table.itertuples())
    return ("<table class='data'><thead><tr><th>placement (design)</th><th>against</th>"
            "<th>condition</th><th>cap pairs</th><th>median improvement (%)</th>"
            "<th>IQR (%)</th><th>median difference (pp)</th><th>IQR (pp)</th></tr></thead>"
            f"<tbody>{rows}</tbody></table>")


def _selection_rule_text(selection: dict) -> str:
    if not selection:
        return ("<p>The study file has no <code>[selection]</code> table, so no design is "
                "picked; the table lists the inertia-adjusted front.</p>")
    limit = selection.get("max_power_W_per_kg")
    within = "any mean power" if limit is None else f"mean power ≤ {limit:g} W/kg"
    what = PENALISED_BASES[selection["basis"]][2]
    return (f"<p>Rule <code>{html.escape(selection['rule'])}</code> (study file "
            f"<code>[selection]</code>): among the front points of the <b>{what}</b> basis, "
            f"the design with the highest mean {what} reduction and {within}; ties go to "
            "less power. The ideal device is no candidate (it has no mass or inertia).</p>")


def selection_html(tables: StudyTables, picks: dict) -> str:
    """The front points a design is picked from, with the cost of carrying and the change of
    the key muscles' activity, the selected one marked (:func:`selection.selection_table`)."""
    table = selection_table(tables.summary, tables.pareto, tables.muscle_impulse,
                            tables.selection)
    parts = [_selection_rule_text(tables.selection)]
    for condition, pick in picks.items():
        parts.append(f"<p><b>{html.escape(condition)}:</b> " + (
            "no front point within the power limit." if pick is None else
            f"selected {html.escape(pick['design'])} “{html.escape(pick['label'])}” (hip / knee "
            f"cap {caps_text(pick)} N m): f1 {_mean_sd(pick, 'metabolic_reduction_pct')} %, "
            f"inertia-adjusted {_mean_sd(pick, 'adjusted_metabolic_reduction_pct')} %, net "
            f"{_mean_sd(pick, 'net_metabolic_reduction_pct')} %, power "
            f"{_mean_sd(pick, 'power_W_per_kg')} W/kg.") + "</p>")
    metrics = [(m, t) for m, t in (
        ("metabolic_reduction_pct", "f1 (%)"),
        ("adjusted_metabolic_reduction_pct", "f1 adjusted (%)"),
        ("net_metabolic_reduction_pct", "net (%)"), ("power_W_per_kg", "power f2 (W/kg)"),
        ("hip_peak_positive_power_W_per_kg", "CoC: max hip power (W/kg)"),
        ("knee_peak_positive_power_W_per_kg", "CoC: max knee power (W/kg)"))]
    metrics += [(f"{g}_impulse_change_pct", f"{g} impulse Δ (%)") for g in MUSCLE_GROUPS]
    head = "".join(f"<th>{html.escape(t)}</th>" for _, t in metrics)
    lines = ["<table class='data'><thead><tr><th>design</th><th>condition</th><th>point</th>"
             f"<th>hip / knee cap (N m)</th>{head}<th>within limit</th></tr></thead><tbody>"]
    for _, row in table.iterrows():
        cls = " class='sig'" if row["selected"] else ""
        label = html.escape(row["label"]) + (" (selected)" if row["selected"] else "")
        lines.append(f"<tr{cls}><td>{html.escape(row['design'])}</td>"
                     f"<td>{html.escape(row['condition'])}</td><td>{label}</td>"
                     f"<td>{caps_text(row)}</td>"
                     + "".join(f"<td>{_mean_sd(row, m)}</td>" for m, _ in metrics)
                     + f"<td>{'yes' if row['within_power_limit'] else 'no'}</td></tr>")
    lines.append("</tbody></table>")
    parts.append("\n".join(lines))
    parts.append(_muscle_groups_note(tables.muscle_impulse))
    return "\n".join(parts)


def _muscle_groups_note(impulse: pd.DataFrame) -> str:
    """Which muscles of the study's models make up each key group."""
    muscles = [c for c in impulse.columns if c not in ("trial_key", "config", "label")]
    if not muscles:
        return ("<p class='warn'>No muscle impulses in the results "
                "(trials/&lt;trial&gt;/muscle_impulse_Ns.csv); the muscle columns are empty.</p>")
    groups = muscle_group_columns(muscles)
    text = "; ".join(f"{html.escape(g)}: {html.escape(', '.join(m) or 'none in the model')}"
                     for g, m in groups.items())
    return ("<p class='note'>Change of muscle activity = change of muscle impulse (the "
            "integral of tendon force over the cycle, N s, summed over the group’s muscles "
            "of both legs) against the same trial unassisted, 100 (I − I<sub>unassisted</sub>) "
            "/ I<sub>unassisted</sub>, mean ± SD over trials; activations themselves are not "
            f"stored. Groups: {text}. CoC (cost of carrying, paper Sec. III-A): the mean ± SD "
            "over trials of each actuator’s maximum positive power.</p>")


def matching_html(stats: StatsResult | None) -> str:
    """How the matched devices were chosen, per configuration and condition."""
    if stats is None or stats.matched.empty:
        return "<p>No matched devices (no ideal point in the results).</p>"
    rows = "".join(f"<tr><td>{html.escape(CONFIG_NAMES.get(m['config'], m['config']))}</td>"
                   f"<td>{html.escape(m['condition'])}</td><td>{html.escape(m['label'] or '-')}</td>"
                   f"<td>{html.escape(m['rule'])}</td></tr>" for _, m in stats.matched.iterrows())
    return ("<table class='data'><thead><tr><th>configuration</th><th>condition</th>"
            f"<th>matched</th><th>why</th></tr></thead><tbody>{rows}</tbody></table>")


# -- statistics and provenance tables ------------------------------------------------------

def stats_html(stats: StatsResult | None) -> str:
    """The tests that were run, one row each, with statistic, df, p, corrected p and effect
    size (:func:`paretoexo.analysis.stats.compact_table`), the significant ones highlighted,
    and one sentence per family on the tests that were not run."""
    from paretoexo.analysis.stats import compact_table

    if stats is None:
        return "<p>No statistics.</p>"
    compact = compact_table(stats)
    parts = []
    if compact.rows.empty:
        parts.append("<p>No test could be run.</p>")
    else:
        head = ("<table class='data'><thead><tr><th>family</th><th>outcome</th><th>subset</th>"
                "<th>test</th><th>effect</th><th>n</th><th>statistic</th><th>df</th><th>p</th>"
                "<th>corrected p</th><th>effect size</th></tr></thead><tbody>")
        lines = [head]
        for _, r in compact.rows.iterrows():
            style = " class='sig'" if r["significant"] else ""
            corrected = ("" if pd.isna(r["p_corrected"]) else
                         f"{_p_text(r['p_corrected'])} ({html.escape(str(r['correction']))})")
            lines.append(
                f"<tr{style}><td>{html.escape(str(r['family']))}</td>"
                f"<td>{html.escape(OUTCOME_NAMES.get(r['outcome'], str(r['outcome'])))}</td>"
                f"<td>{html.escape(str(r['subset']))}</td><td>{html.escape(str(r['test']))}</td>"
                f"<td>{html.escape(str(r['effect']))}</td><td>{r['n_subjects']}</td>"
                f"<td>{html.escape(str(r['statistic']))}</td><td>{html.escape(str(r['df']))}</td>"
                f"<td>{_p_text(r['p'])}</td><td>{corrected}</td>"
                f"<td>{html.escape(str(r['effect_size']))}</td></tr>")
        lines.append("</tbody></table>")
        parts.append("\n".join(lines))
    for family, sentence in compact.not_run.items():
        parts.append(f"<p class='note'>{html.escape(sentence)}</p>")
    return "\n".join(parts)


def _p_text(p) -> str:
    return "" if pd.isna(p) else ("&lt; 0.001" if p < 0.001 else f"{float(p):.3f}")


def provenance_html(provenance: dict, digests: dict[str, str]) -> str:
    """Every input as a definition list and tables: the study file and options, the code
    version, git commit and package versions, the trial bundles with their sources, the
    designs and the result files this report was built from."""
    study = provenance["study"]
    packages = provenance.get("packages") or provenance.get("libraries") or {}
    commit = str(provenance.get("git_commit", "not recorded"))
    if provenance.get("git_modified"):
        commit += " (with uncommitted changes to tracked files)"
    items = [("study file", f"<code>{_esc(study.get('file', ''))}</code>"),
             ("study sha256", f"<code class='hash'>{_esc(study.get('sha256', ''))}</code>"),
             ("description", _esc(study.get("description", "") or "–")),
             ("hip caps (N m)", _esc(_listing(study.get("hip_caps_Nm")))),
             ("knee caps (N m)", _esc(_listing(study.get("knee_caps_Nm")))),
             ("basal rate in f1", _esc(study.get("basal_in_f1", "not recorded"))),
             ("solver options", _options_html(study.get("solver"))),
             ("tendons", _esc(describe_tendons(study.get("solver")))),
             ("metabolic options", _options_html(study.get("metabolics"))),
             ("design selection", _options_html(study.get("selection"))),
             ("code version (simulation code hash)",
              f"<code>{_esc(provenance['code_version'])}</code>"),
             ("git commit", f"<code class='hash'>{_esc(commit)}</code>"),
             ("package versions", _inline_html(packages))]
    other = {k: v for k, v in study.items() if k not in {
        "file", "sha256", "description", "hip_caps_Nm", "knee_caps_Nm", "basal_in_f1",
        "solver", "metabolics", "selection"}}
    if other:
        items.append(("other study settings", _options_html(other)))
    parts = ["<dl class='prov'>" + "".join(f"<dt>{k}</dt><dd>{v}</dd>" for k, v in items)
             + "</dl>"]
    keys = ["path", "sha256", "subject", "condition", "trial", "side", "model",
            "knee_flexion_sign", "opensim_version", "cycle_start", "cycle_end", "mass"]
    parts.append(_dict_table("Trial bundles (cycle in s, mass in kg; knee_flexion_sign: +1 "
                             "flexion-positive knee coordinate, -1 flexion-negative)",
                             provenance["bundles"], keys))
    parts.append(_dict_table("Raw data the bundles were prepared from (paths under the "
                             "named root)", bundle_sources(provenance["bundles"]),
                             ["role", "path", "root", "sha256", "bundles"]))
    parts.append(_dict_table("Designs", provenance["designs"], ["path", "sha256", "name", "config"]))
    files = [{"path": name, "sha256": sha} for name, sha in digests.items()]
    parts.append(_dict_table("Result files read by this report", files, ["path", "sha256"]))
    return "\n".join(parts)


def _esc(value) -> str:
    return html.escape("" if value is None else str(value))


def _listing(values) -> str:
    if values is None:
        return "not recorded"
    return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)


def _options_html(options) -> str:
    """A mapping as ``key = value`` items (``defaults`` where empty)."""
    if options is None:
        return "not recorded"
    if not isinstance(options, dict):
        return _esc(options)
    if not options:
        return "defaults"
    return "<ul class='kv'>" + "".join(
        f"<li><code>{_esc(k)}</code> = {_esc(json.dumps(v) if isinstance(v, (dict, list)) else v)}"
        "</li>" for k, v in sorted(options.items())) + "</ul>"


def _inline_html(options) -> str:
    """A mapping as one wrapped line, ``name version · name version``."""
    if not isinstance(options, dict) or not options:
        return _esc(options or "not recorded")
    return " · ".join(f"<code>{_esc(k)}</code> {_esc(v)}" for k, v in sorted(options.items()))


def bundle_sources(bundles: list[dict]) -> list[dict]:
    """Every distinct raw source of the bundles (role, path, root, sha256) with the number of
    bundles that used it (``bundles``); a source given as plain text is its path."""
    seen: dict[tuple, dict] = {}
    for bundle in bundles:
        for src in bundle.get("sources") or []:
            src = src if isinstance(src, dict) else {"path": str(src)}
            key = tuple(str(src.get(k, "")) for k in ("role", "path", "root", "sha256"))
            entry = seen.setdefault(key, {**dict(zip(("role", "path", "root", "sha256"), key)),
                                          "bundles": 0})
            entry["bundles"] += 1
    return list(seen.values())


def _cell_html(key: str, value) -> str:
    if isinstance(value, (list, tuple)):
        value = "; ".join(str(v) for v in value)
    if key in ("sha256", "path"):
        return f"<code class='hash'>{_esc(value)}</code>"
    return _esc("not recorded" if value is None else value)


def _dict_table(caption: str, items: list[dict], keys: list[str]) -> str:
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join("<tr>" + "".join(f"<td>{_cell_html(k, item.get(k))}</td>" for k in keys)
                   + "</tr>" for item in items)
    return (f"<div class='wide'><table class='data prov'><caption>{html.escape(caption)}"
            f"</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>")


def dictionary_html(pareto: pd.DataFrame, summary: pd.DataFrame) -> str:
    """The data dictionary (:mod:`paretoexo.sweep.columns`) of the columns of this study's
    pareto_all.csv and pareto_summary.csv."""
    from paretoexo.sweep.columns import summary_column

    def table(columns: list[Column]) -> str:
        rows = "".join(f"<tr><td><code>{_esc(c.name)}</code></td><td>{_esc(c.unit or '–')}</td>"
                       f"<td>{_esc(c.meaning)}</td><td>{_esc(c.empty or '–')}</td></tr>"
                       for c in columns)
        return ("<div class='wide'><table class='data dict'><thead><tr><th>column</th>"
                "<th>unit</th><th>meaning</th><th>empty (or 0) in</th></tr></thead>"
                f"<tbody>{rows}</tbody></table></div>")

    known = {c.name: c for c in PARETO_ALL}
    extra = [c for c in pareto.columns if c not in known]
    parts = ["<h3>pareto_all.csv (one row per trial, design and point)</h3>",
             table([known[c] for c in pareto.columns if c in known])]
    if extra:
        parts.append(f"<p class='warn'>Columns without an entry: {_esc(', '.join(extra))}.</p>")
    summary_only = [summary_column(c) for c in summary.columns
                    if c in {s.name for s in SUMMARY_ONLY}]
    parts += ["<h3>pareto_summary.csv (one row per configuration, design, condition and "
              "point)</h3>",
              "<p class='note'>The same identifying columns, and for every metric column "
              "<code>m</code> above the columns <code>m_mean</code> and <code>m_sd</code>: mean "
              "and SD (ddof 1) over trials, the SD empty where a row has one trial. The "
              "non_dominated flags are recomputed on the means. Besides:</p>",
              table(summary_only),
              "<h3>trials/&lt;trial&gt;/profiles/*.csv</h3>", table(PROFILE)]
    return "\n".join(parts)


def reserves_html(pareto: pd.DataFrame) -> str:
    """Per trial whose solutions lean on reserve actuators: how many points, how large the
    reserve torques are (``reserve_max_Nm``, ``reserve_rms_Nm``), whether the unassisted
    solution leans too (then the trial's data, not the device, need the reserves) and, where
    the Pareto table records it, where in the cycle and on which coordinate the peak is."""
    if "leans_on_reserves" not in pareto.columns:
        return "<p>The results do not record reserve use.</p>"
    leans = pareto["leans_on_reserves"].astype(str).str.lower() == "true"
    assisted = pareto["config"] != "none"
    if not leans[assisted].any():
        return "<p>No solution leans on reserve actuators.</p>"
    where = [c for c in ("reserve_peak_percent_cycle", "reserve_peak_coordinate")
             if c in pareto.columns]
    rows = []
    for key, trial in pareto[leans].groupby("trial_key", sort=True):
        points = trial[trial["config"] != "none"]
        total = int(((pareto["trial_key"] == key) & assisted).sum())
        unassisted = pareto[(pareto["trial_key"] == key) & ~assisted]
        un_leans = bool((unassisted["leans_on_reserves"].astype(str).str.lower() == "true").any())
        peak = ", ".join(f"{_esc(v)}" for v in trial[where].drop_duplicates().astype(str)
                         .agg(" on ".join, axis=1)) if where else "not recorded"
        rows.append(f"<tr><td>{_esc(trial['subject'].iloc[0])}</td><td><code>{_esc(key)}</code>"
                    f"</td><td>{len(points)} of {total}</td>"
                    f"<td>{_range(points['reserve_max_Nm'])}</td>"
                    f"<td>{_range(points['reserve_rms_Nm'])}</td>"
                    f"<td>{'yes' if un_leans else 'no'}"
                    + (f" ({_number(float(unassisted['reserve_max_Nm'].iloc[0]))} N m)"
                       if len(unassisted) else "") + f"</td><td>{peak}</td></tr>")
    note = ("" if where else
            "<p class='note'>Where in the cycle the reserve peaks is not in the results (the "
            "Pareto table has no reserve_peak_percent_cycle column).</p>")
    return ("<p class='warn'>Some solutions lean on reserve actuators (a reserve above "
            "max(1 N m, 5 % of the coordinate's peak net moment) in some frame; column "
            "leans_on_reserves): their metabolic numbers understate the muscles' work. Where "
            "the unassisted solution leans on them as much, the trial's data need the reserves "
            "whatever the device does.</p>"
            "<table class='data'><thead><tr><th>subject</th><th>trial</th>"
            "<th>points leaning</th><th>largest reserve torque (N m)</th>"
            "<th>reserve RMS (N m)</th><th>unassisted leans too</th>"
            "<th>peak at (% cycle, coordinate)</th></tr></thead><tbody>" + "".join(rows)
            + "</tbody></table>" + note)


def _range(values: pd.Series) -> str:
    lo, hi = float(values.min()), float(values.max())
    return _number(lo) if np.isclose(lo, hi, rtol=1e-3) else f"{_number(lo)}–{_number(hi)}"


# -- the page ------------------------------------------------------------------------------

STYLE = """
body { font-family: sans-serif; margin: 1.2em auto; max-width: 1320px; padding: 0 16px;
       color: #222; box-sizing: border-box; }
h1 { font-size: 1.6em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1.05em; margin-bottom: 0.2em; }
table.data { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
table.data td, table.data th { border: 1px solid #ccc; padding: 3px 6px; text-align: left;
                               vertical-align: top; }
table.data caption { text-align: left; font-weight: bold; padding: 4px 0; }
table.dict td:nth-child(3) { max-width: 640px; }
div.wide { max-width: 100%; overflow-x: auto; }
tr.sig td { background: #fff3cd; }
.note { font-size: 0.85em; color: #444; } .warn { color: #a00; }
code { font-size: 0.9em; } code.hash { overflow-wrap: anywhere; word-break: break-all; }
table.prov td { max-width: 420px; overflow-wrap: anywhere; }
ul.kv { margin: 0; padding-left: 1.1em; }
dl.prov { display: grid; grid-template-columns: max-content 1fr; gap: 4px 14px;
          font-size: 0.9em; } dl.prov dt { font-weight: bold; } dl.prov dd { margin: 0; }
figure.fig { margin: 0.8em 0 1.6em 0; }
figure.fig figcaption { font-size: 0.85em; color: #333; max-width: 1300px; margin-top: 4px; }
"""


def _figure_div(fig, div_id: str, caption: str) -> str:
    """A figure and its caption below it."""
    div = fig.to_html(full_html=False, include_plotlyjs=False, div_id=div_id,
                      config=PLOT_CONFIG)
    return (f"<figure class='fig'>{div}<figcaption>{html.escape(caption)}</figcaption>"
            "</figure>")


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _overview_html(pareto: pd.DataFrame, conventions: list[str]) -> str:
    assisted = pareto[pareto["config"] != "none"]
    convention = " and ".join(conventions)
    parts = [
        f"<p><b>Metabolic convention:</b> every metabolic rate and reduction (f1) in this "
        f"report is the <b>{html.escape(convention)}</b> rate, normalised by body mass (W/kg); "
        f"f1 = 100 (MC<sub>unassisted</sub> − MC<sub>assisted</sub>) / MC<sub>unassisted</sub>. "
        f"Device power f2 = (1 / (m T)) ∫ Σ |τ ω| dt over both legs (W/kg).</p>",
        f"<p>{_count(pareto['subject'].nunique(), 'subject')}, "
        f"{_count(pareto['condition'].nunique(), 'condition')} "
        f"({html.escape(', '.join(conditions_in(pareto)))}), "
        f"{_count(pareto['trial_key'].nunique(), 'trial')}; designs: "
        f"{html.escape(', '.join(sorted(set(assisted['design']))))}; "
        f"{len(assisted)} simulated design points (trial × design × point). Means and SDs "
        "are over trials; the statistics use subject-level values.</p>"]
    if len(conventions) > 1:
        parts.append("<p class='warn'>The results mix metabolic conventions; compare with "
                     "care.</p>")
    parts += [tasks_html(pareto), reserves_html(pareto)]  # tasks: paretoexo.analysis.tasks
    return "\n".join(parts)


#: Figure name (the static image's file stem) -> (section title, HTML id).


def joint_loads_section(pareto: pd.DataFrame) -> list[str]:
    """The joint-loads section where the study computed them (``[loads] joint_loads``)."""
    if not any(c.startswith("knee_compression_") for c in pareto.columns):
        return []
    from paretoexo.loads.report import joint_loads_html

    return ["<h2>Joint loads (hip and knee, OpenSim mechanics)</h2>", joint_loads_html(pareto)]


def report_html(tables: StudyTables | Path | str, stats: StatsResult | None = None,
                figures: dict | None = None, folder=None) -> str:
    """The report page of a study (its tables, or its output folder) as one HTML string;
    ``figures``: :func:`report_figures` of the same tables (computed here when omitted);
    ``folder``: the study folder (its ``verification.csv``, :mod:`paretoexo.verify.report`)."""
    import plotly.offline
    from paretoexo.verify.report import verification_html
    folder = Path(tables) if isinstance(tables, (str, Path)) else folder
    tables = as_tables(tables)
    pareto, summary, provenance = tables.pareto, tables.summary, tables.provenance
    stats = compute_stats(tables) if stats is None else stats
    figures = report_figures(tables, stats) if figures is None else figures
    conventions = metabolic_conventions(pareto)
    convention = " and ".join(conventions)
    name = html.escape(tables.name)
    picks = select_design(summary, tables.selection)

    def figure(key: str, div_id: str) -> str:
        return _figure_div(figures[key], div_id, caption_of(figures[key]))

    profile_divs = [figure(k, "fig-profiles-" + k[len("fig5_profiles_"):].replace("_", "-", 1))
                    for k in figures if k.startswith("fig5_profiles_")]
    description = str(provenance["study"].get("description", "") or "")
    body = [f"<h1>ParetoExo report: {name}</h1>",
            f"<p>{html.escape(description)}</p>" if description else "",
            _overview_html(pareto, conventions),
            "<h2>Pareto fronts (Fig. 4)</h2>", figure("fig4_pareto_fronts", "fig-pareto"),
            front_counts_html(summary),
            "<h2>Each subject's own front (Fig. 4b)</h2>", figure("fig4b_subject_fronts", "fig-subjects"),
            "<h2>Ideal versus inertia-adjusted fronts (Fig. 6)</h2>",
            figure("fig6_inertia_fronts", "fig-inertia"),
            "<h2>Degradation of the front points under mass and inertia</h2>",
            "<p class='note'>degradation = 100 (f1 − f1<sub>adj</sub>) / f1, computed per trial "
            "for every torque-limited point on that trial’s own ideal-basis front, then pooled "
            "over the trials: median and interquartile range (numpy’s linear percentiles). "
            "The paper reports medians of 38.67 % (bi) and 50.72 % (mono).</p>",
            degradation_html(pareto),
            "<h2>Placement of the mono-articular knee actuator</h2>",
            "<p class='note'>Improvement of a placement over the knee placement "
            f"(‘{html.escape(KNEE_PLACEMENT)}’): at each cap pair (hip, knee), the relative "
            "change of the mean inertia-adjusted reduction over trials, 100 (A<sub>p</sub> − "
            "A<sub>knee</sub>) / A<sub>knee</sub> (cap pairs with A<sub>knee</sub> &gt; 0), and "
            "the difference A<sub>p</sub> − A<sub>knee</sub> in percentage points; median and "
            "IQR over the cap grid. The paper (Supplementary S5) reports 9.50 % for the upper "
            "thigh and 3.21 % for the upper shank.</p>",
            placement_html(summary),
            "<h2>Design selection (Sec. V-C)</h2>",
            selection_html(tables, picks),
            "<h2>Non-dominated designs</h2>",
            "<p class='note'>Mean ± SD over trials, in order of power; the inertia-adjusted "
            "fronts add the Browning mass and reflected-inertia penalties of each design. "
            "Ties (Ea = Eb = Ec) are one row.</p>",
            fronts_table_html(summary),
            "<h2>How good each front is as a whole (hypervolume)</h2>",
            hypervolume_html(tables),
            "<h2>Optimised versus grid fronts (Fig. 7)</h2>",
            (figure("fig7_optimized_fronts", "fig-optimized")
             if "fig7_optimized_fronts" in figures else ""),
            comparison_html(front_comparisons(tables), tables.optimized is not None),
            "<h2>Assistance torque profiles of the non-dominated devices (Fig. 5)</h2>",
            *profile_divs,
            assist_html(tables),
            *joint_loads_section(pareto),
            "<h2>Ideal versus matched torque-limited devices (Table II)</h2>",
            "<p>“Matches”: among the non-dominated torque-limited points of the mean front, in "
            f"order of increasing power, the first whose mean reduction is at most "
            f"{stats.tolerance_pp:g} percentage points below the ideal’s and, where testable "
            f"(3 or more subjects), not significantly different from it (one-way "
            f"repeated-measures ANOVA on subject-level values, p ≥ {ALPHA:g}). Mean ± SD over "
            f"trials; {html.escape(convention)} metabolic rate.</p>",
            table2_html(summary, stats), matching_html(stats),
            "<h2>Statistics</h2>",
            "<p>Shapiro-Wilk normality, repeated-measures ANOVA of configuration × condition "
            "on subject-level values (a subject's trials averaged; pingouin), with Mauchly's "
            "test and the Greenhouse-Geisser correction for factors of more than two levels, "
            "partial eta squared, one-way repeated-measures follow-ups and Holm-adjusted paired "
            f"t tests (Cohen's d_z) where an effect is significant, alpha = {ALPHA:g} (paper "
            f"Sec. IV). Highlighted rows: significant (on the corrected p where corrected). "
            "Every test with the reason of those not run: <code>stats.csv</code>, "
            "<code>stats.md</code>.</p>",
            stats_html(stats), verification_html(folder),
            "<h2>Data dictionary</h2>", dictionary_html(pareto, summary),
            "<h2>Provenance</h2>", provenance_html(provenance, tables.digests)]
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>ParetoExo report: {name}</title><style>{STYLE}</style>"
            f"<script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script>"
            "</head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def write_report(out_dir, stats: StatsResult | None = None, figures_dir=None) -> Path:
    """Write ``out_dir/report.html`` atomically and return its path. ``stats``: the result of
    :func:`paretoexo.analysis.stats.run_stats` on the same folder (computed here when omitted);
    ``figures_dir``: where :func:`write_figures` puts the static images (none when omitted)."""
    out_dir = Path(out_dir)
    tables = as_tables(out_dir)
    stats = compute_stats(tables) if stats is None else stats
    figures = report_figures(tables, stats)
    if figures_dir is not None:
        write_figures(figures_dir, figures)
    return atomic_write_text(out_dir / "report.html",
                             report_html(tables, stats, figures, folder=out_dir))
