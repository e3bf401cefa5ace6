"""The figures of a study's report (paper Fig. 4-6): the Pareto fronts, the ideal versus
inertia-adjusted and net fronts, the assistance torque profiles, each with its caption;
:func:`report_figures` returns them by name and :func:`write_figures` writes each as an SVG
(plotly's static export through kaleido and the system's Chromium). The page that holds them:
:mod:`paretoexo.analysis.report`."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from paretoexo.errors import InputError
from paretoexo.core.device import JOINTS
from paretoexo.analysis.stats import ALPHA, StatsResult, compute_stats, config_values
from paretoexo.analysis.selection import select_design
from paretoexo.analysis.bands import band_trace, bar_buttons, errors
from paretoexo.analysis.labels import FONT_SIZE, LabelPlacer, Panel, panel
from paretoexo.analysis.tables import StudyTables, as_tables, point_key
from paretoexo.io.storage import atomic_write_text
from paretoexo.sweep.outputs import profile_stem

CONFIG_NAMES = {"mono": "mono-articular", "bi": "bi-articular"}
PLOT_CONFIG = {"displaylogo": False, "responsive": False}


# -- reading -------------------------------------------------------------------------------

def metabolic_conventions(pareto: pd.DataFrame) -> list[str]:
    """The metabolic conventions (e.g. "whole-body (muscles + basal)") the numbers use."""
    if "metabolic_convention" not in pareto.columns:
        return ["not stated"]
    return sorted({str(v) for v in pareto["metabolic_convention"].dropna() if str(v)})


def config_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """Summary rows of the assisted points, one design per configuration (designs of one
    configuration simulate identically; the first design by name stands for it)."""
    return config_values(summary[(summary["config"] != "none")
                                 & (summary["label"] != "unassisted")])


def _order(values, first=("noload", "mono")) -> list[str]:
    values = sorted({str(v) for v in values})
    return [v for v in first if v in values] + [v for v in values if v not in first]


def configs_in(frame) -> list[str]:
    return _order(frame["config"], first=("mono", "bi"))


def conditions_in(frame) -> list[str]:
    return _order(frame["condition"], first=("noload", "loaded"))


def mean_profiles(profiles: dict, pareto: pd.DataFrame, config: str, condition: str,
                  label: str, hip, knee, signs: dict | None = None) -> dict[str, np.ndarray]:
    """Mean over the trials of one condition of a point's profiles on each trial's own
    cycle side: ``percent``, ``<joint>_actuator``, ``<joint>_joint``, ``<joint>_net``. With
    ``signs`` (trial key -> the knee coordinate's sign, :func:`knee_signs`) the knee's joint
    torque and net moment are made flexion-positive (multiplied by the sign)."""
    rows = pareto[(pareto["config"] == config) & (pareto["condition"] == condition)
                  & (pareto["label"] == label)].drop_duplicates("trial_key")
    stacks: dict[str, list[np.ndarray]] = {}
    for _, row in rows.iterrows():
        trial = str(row["trial_key"])
        where = Path("trials", trial, "profiles", profile_stem(config, label, hip, knee) + ".csv")
        values = _trial_profile(profiles.get((trial, point_key(config, label, hip, knee))),
                                where, str(row.get("side", "r")))
        sign = (signs or {}).get(trial)
        if sign is not None:
            values["knee_joint"], values["knee_net"] = (sign * values["knee_joint"],
                                                        sign * values["knee_net"])
        for name, v in values.items():
            stacks.setdefault(name, []).append(v)
    return {name: np.mean(np.vstack(v), axis=0) for name, v in stacks.items()}


def _trial_profile(frame: pd.DataFrame | None, path: Path, side: str) -> dict[str, np.ndarray]:
    if frame is None:
        raise InputError(path, None, "missing; expected the point's torque profiles")
    if "percent_cycle" not in frame.columns:
        raise InputError(path, "column 'percent_cycle'", "missing")
    side = side if side in ("r", "l") else "r"
    keys = {f"{joint}_{kind}": column for joint in JOINTS
            for kind, column in (("actuator", f"{joint}_{side}_actuator_torque"),
                                 ("joint", f"{joint}_{side}_joint_torque"),
                                 ("net", f"{joint}_{side}_net_moment"))}
    for column in keys.values():
        if column not in frame.columns:
            raise InputError(path, f"column '{column}'", "missing")
    try:                                  # the columns as read (numbers)
        values = np.column_stack([frame[c].to_numpy(float) for c in keys.values()])
    except (TypeError, ValueError):       # a text cell somewhere: name its column
        values = np.column_stack([pd.to_numeric(frame[c], errors="coerce").to_numpy(float)
                                  for c in keys.values()])
    finite = np.isfinite(values).all(axis=0)
    if not finite.all():
        column = list(keys.values())[int(np.flatnonzero(~finite)[0])]
        raise InputError(path, f"column '{column}'", "has a non-numeric value")
    out = {"percent": frame["percent_cycle"].to_numpy(float)}
    out.update({key: values[:, k] for k, key in enumerate(keys)})
    return out


# -- figures -------------------------------------------------------------------------------

#: Every figure has this size (px): the page is laid out for a 1400 px window, and the label
#: placement (:mod:`paretoexo.analysis.labels`) works in these pixels.
FIG_WIDTH = 1300
MARGIN = {"l": 80, "r": 280, "t": 70, "b": 70}
#: Marker symbols, one per design of a configuration (open ones for the penalised fronts).
DESIGN_SYMBOLS = ("circle", "square", "triangle-up", "diamond", "cross", "x", "pentagon")
DASHES = ("dash", "dot", "dashdot", "longdash", "longdashdot")
#: Colours per configuration, one per design (light to dark), so colour alone tells designs
#: apart and the family tells the configuration.
DESIGN_COLOURS = {"mono": ("#1f77b4", "#17becf", "#2ca02c", "#9467bd", "#8c564b"),
                  "bi": ("#d62728", "#ff7f0e", "#e377c2", "#bcbd22", "#7f7f7f")}
AXIS_STYLE = {"zeroline": True, "zerolinecolor": "#444444", "zerolinewidth": 1,
              "showline": True, "linecolor": "#888888", "mirror": True, "ticks": "outside"}


def _mark(stats: StatsResult | None, config: str, condition: str, label: str) -> str:
    """"*" where a point's mean reduction differs significantly from the ideal's."""
    if stats is None or label == "ideal":
        return ""
    row = stats.point_test(config, condition, label)
    return "*" if row is not None and row.get("significant") else ""


def matched_label(stats: StatsResult | None, config: str, condition: str) -> str:
    if stats is None:
        return ""
    hit = stats.matched[(stats.matched["config"] == config)
                        & (stats.matched["condition"] == condition)]
    return "" if hit.empty else str(hit["label"].iloc[0])


def point_ties(cell: pd.DataFrame) -> dict[str, list[str]]:
    """Representative label -> every label that solves the same problem (the summary's
    ``same_as``), the representative first."""
    same = cell["same_as"].fillna("").astype(str) if "same_as" in cell.columns \
        else pd.Series("", index=cell.index)
    groups: dict[str, list[str]] = {}
    for label, rep in zip(cell["label"].astype(str), same):
        groups.setdefault(rep or label, []).append(label)
    return groups


def tie_label(label: str, ties: dict[str, list[str]]) -> str:
    """``Ea = Eb = Ec`` for a representative of tied points, else the label."""
    return " = ".join(ties.get(label, [label]))


def distinct_points(cell: pd.DataFrame) -> pd.DataFrame:
    """The rows that stand for themselves (not a tie of a larger-cap point)."""
    if "same_as" not in cell.columns:
        return cell
    return cell[cell["same_as"].fillna("").astype(str) == ""]


def _padded(values, pad: float = 0.07, include_zero: bool = False) -> list[float]:
    values = [float(v) for v in values if np.isfinite(v)]
    if include_zero:
        values.append(0.0)
    lo, hi = (min(values), max(values)) if values else (0.0, 1.0)
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    return [lo - pad * span, hi + pad * span]


def _hover(what: str) -> str:
    return ("%{text}<br>f2 %{x:.3f} W/kg<br>" + what + " %{y:.2f} %<extra></extra>")


def _axis_names(row: int, col: int, ncols: int) -> tuple[str, str]:
    k = (row - 1) * ncols + col
    return ("xaxis" if k == 1 else f"xaxis{k}"), ("yaxis" if k == 1 else f"yaxis{k}")


def _base_layout(fig, height: int, title: str) -> None:
    fig.update_layout(width=FIG_WIDTH, height=height, autosize=False, template="plotly_white",
                      title={"text": title, "x": 0.0, "xanchor": "left", "font": {"size": 15}},
                      margin=MARGIN, hovermode="closest",
                      legend={"x": 1.02, "xanchor": "left", "y": 1.0, "yanchor": "top",
                              "font": {"size": 11}, "tracegroupgap": 4})
    fig.update_xaxes(**AXIS_STYLE)
    fig.update_yaxes(**AXIS_STYLE)


def _label_points(fig, placer: LabelPlacer, pan: Panel, refs: tuple[str, str],
                  items: list[tuple[float, float, str]], colour: str = "#222222",
                  always: bool = False) -> None:
    """Annotate ``items`` (x, y, text), in priority order, where a free place is found
    (``always``: above-left of the point where none is). The annotations are added to the
    layout at once: plotly validates the whole tuple again on every ``add_annotation``."""
    xref, yref = refs
    new = []
    for x, y, text in items:
        where = placer.place(pan.pixel(x, y), text, pan.area)
        if where is None and always:
            where = (-60.0, -45.0)
        if where is None:
            continue
        new.append({"x": x, "y": y, "xref": xref, "yref": yref, "text": text,
                    "showarrow": True, "arrowhead": 0, "arrowwidth": 0.8,
                    "arrowcolor": "#888888", "standoff": 3, "ax": where[0], "ay": where[1],
                    "font": {"size": FONT_SIZE, "color": colour},
                    "bgcolor": "rgba(255, 255, 255, 0.85)", "borderpad": 1})
    if new:
        fig.layout.annotations = tuple(fig.layout.annotations) + tuple(new)


def _refs(xaxis: str, yaxis: str) -> tuple[str, str]:
    return xaxis.replace("axis", ""), yaxis.replace("axis", "")


def _front_items(front: pd.DataFrame, f1: str, ties: dict, marks: dict, matched: str,
                 first: tuple[str, ...] = ("ideal",)) -> list[tuple[float, float, str]]:
    """The labels of a front's distinct points, in placement priority: ``first`` labels,
    the matched one, then the rest from the ends of the front inwards."""
    rows = []
    for _, r in distinct_points(front).sort_values("power_W_per_kg_mean").iterrows():
        text = tie_label(r["label"], ties) + marks.get(r["label"], "")
        if r["label"] == matched:
            text += " (matches ideal)"
        rows.append((float(r["power_W_per_kg_mean"]), float(r[f1]), text, r["label"]))
    ends = []
    while rows:
        ends.append(rows.pop())
        if rows:
            ends.append(rows.pop(0))
    rank = {lb: k for k, lb in enumerate(first + (matched,))}
    ends.sort(key=lambda r: rank.get(r[3], len(rank)))
    return [(x, y, t) for x, y, t, _ in ends]


def pareto_front_figure(summary: pd.DataFrame, stats: StatsResult | None, convention: str):
    """Fig. 4: mean f1 versus mean f2 per configuration (rows) and condition (columns), on
    shared axes; the non-dominated front of the means joined and labelled, dominated points
    as open markers (hover for their labels), thin SD bars that the buttons toggle."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    cells = config_summary(summary)
    configs, conditions = configs_in(cells), conditions_in(cells)
    titles = [f"{CONFIG_NAMES.get(c, c)}, {cond}" for c in configs for cond in conditions]
    fig = make_subplots(rows=len(configs), cols=len(conditions), subplot_titles=titles,
                        horizontal_spacing=0.07, vertical_spacing=0.14)
    f1 = "metabolic_reduction_pct_mean"
    bars, placed = [], []
    for i, config in enumerate(configs, 1):
        colour = DESIGN_COLOURS.get(config, ("#444444",))[0]
        for j, condition in enumerate(conditions, 1):
            cell = cells[(cells["config"] == config) & (cells["condition"] == condition)]
            ties = point_ties(cell)
            nd = cell["non_dominated"].astype(bool)
            dominated, front = cell[~nd], cell[nd].sort_values("power_W_per_kg_mean")
            name = CONFIG_NAMES.get(config, config)
            marks = {lb: _mark(stats, config, condition, lb) for lb in cell["label"]}
            matched = matched_label(stats, config, condition)
            band = band_trace(front, "metabolic_reduction_pct", colour,
                              f"{name}: 95 % CI of the front's f1", f"{config}-band", j == 1)
            if band is not None:
                fig.add_trace(band, row=i, col=j)
                bars.append(None)
            fig.add_trace(go.Scatter(
                x=dominated["power_W_per_kg_mean"], y=dominated[f1], mode="markers",
                text=[lb + marks.get(lb, "") for lb in dominated["label"]],
                name=f"{name}: dominated points",
                legendgroup=f"{config}-dominated", showlegend=j == 1,
                marker={"color": "#ffffff", "size": 7, "symbol": "circle",
                        "line": {"color": colour, "width": 1.5}},
                hovertemplate=_hover("f1"), **errors(dominated, "metabolic_reduction_pct", "sd")),
                row=i, col=j)
            symbols = ["star" if lb == matched else ("diamond" if lb == "ideal" else "circle")
                       for lb in front["label"]]
            fig.add_trace(go.Scatter(
                x=front["power_W_per_kg_mean"], y=front[f1], mode="lines+markers",
                text=[tie_label(lb, ties) + marks.get(lb, "")
                      + (" (matches ideal)" if lb == matched else "") for lb in front["label"]],
                name=f"{name}: non-dominated front", legendgroup=f"{config}-front",
                showlegend=j == 1, line={"color": colour, "width": 2},
                marker={"color": colour, "size": [13 if s != "circle" else 8 for s in symbols],
                        "symbol": symbols, "line": {"color": "#ffffff", "width": 0.5}},
                hovertemplate=_hover("f1"), **errors(front, "metabolic_reduction_pct", "sd")),
                row=i, col=j)
            bars += [{k: errors(part, "metabolic_reduction_pct", k) for k in ("sd", "ci")}
                     for part in (dominated, front)]
            placed.append((i, j, cell, front, ties, marks, matched))
    x_range = _padded(cells["power_W_per_kg_mean"])
    y_range = _padded(cells[f1], include_zero=False)
    fig.update_xaxes(range=x_range, title_text="device power f2 (W/kg)")
    fig.update_yaxes(range=y_range, title_text="metabolic reduction f1 (%)")
    height = 120 + 430 * len(configs)
    _base_layout(fig, height, f"Fig. 4. Pareto fronts, mean over trials ({convention} rate)")
    fig.update_layout(updatemenus=bar_buttons(bars))
    placer = LabelPlacer()
    for i, j, cell, front, ties, marks, matched in placed:
        xaxis, yaxis = _axis_names(i, j, len(conditions))
        pan = panel(fig, xaxis, yaxis)
        placer.add_markers([pan.pixel(x, y) for x, y in
                            zip(cell["power_W_per_kg_mean"], cell[f1])])
    for i, j, cell, front, ties, marks, matched in placed:
        xaxis, yaxis = _axis_names(i, j, len(conditions))
        _label_points(fig, placer, panel(fig, xaxis, yaxis), _refs(xaxis, yaxis),
                      _front_items(front, f1, ties, marks, matched))
    return fig


def pareto_caption(convention: str) -> str:
    return (f"Fig. 4. Metabolic reduction f1 ({convention} rate, ideal basis: device "
            "massless) against device power f2 = (1 / (m T)) ∫ Σ |τ ω| dt, both legs, in W/kg; "
            "each marker is the mean over trials of one design point. Filled markers joined by "
            "a line: the non-dominated front of the means (diamond: the uncapped ideal "
            "device; star: the torque-limited device that matches the ideal, Table II); open "
            "markers: dominated points. Thin bars: ± 1 SD over trials; the buttons above the plot "
            "switch them to the 95 % bootstrap interval of the mean over subjects "
            "(pareto_summary.csv *_ci_low, *_ci_high) or hide them; shaded band: that "
            "interval of the mean f1 along each front (several subjects only). All panels share both axes. Labels: hip cap letter A, B, … from the "
            "largest cap down, knee cap letter a, b, … likewise; tied points (caps that never "
            "bind solve the same problem) are one marker labelled “Ea = Eb = Ec”; "
            f"* = reduction differs from the ideal’s, p < {ALPHA:g}. Labels are drawn where "
            "they fit; hover any marker for its label and values.")


#: The bases of Fig. 6: (reduction column, non-dominance flag, what the name says).
PENALISED_BASES = {"adjusted": ("adjusted_metabolic_reduction_pct", "non_dominated_adjusted",
                                "inertia-adjusted"),
                   "net": ("net_metabolic_reduction_pct", "non_dominated_net", "net")}

BASES_SENTENCE = (
    "Ideal basis: f1 = 100 (U − A) / U, the device massless. Inertia-adjusted basis (the "
    "paper’s): 100 (U − A) / (U + ΔMC), the saving of powering the device relative to "
    "wearing it unpowered. Net basis: 100 (U − A − ΔMC) / U, the saving relative to walking "
    "without the device (U, A: unassisted and assisted metabolic rate; ΔMC: the Browning "
    "mass and reflected-inertia penalty of the design, W/kg).")


def design_styles(assisted: pd.DataFrame) -> dict[str, tuple[str, str, str, str]]:
    """Design -> (configuration, colour, marker symbol, dash): a colour and a marker of its
    own for every design, the colour family telling the configuration."""
    out = {}
    pairs = assisted[["design", "config"]].drop_duplicates()
    for config in configs_in(pairs):
        colours = DESIGN_COLOURS.get(config, ("#444444",))
        names = sorted(pairs[pairs["config"] == config]["design"])
        for k, d in enumerate(names):
            symbol = DESIGN_SYMBOLS[len(out) % len(DESIGN_SYMBOLS)]   # one per design
            out[d] = (config, colours[k % len(colours)], symbol, DASHES[k % len(DASHES)])
    return out


def inertia_figure(summary: pd.DataFrame, convention: str, picks: dict | None = None,
                   basis: str = "adjusted"):
    """Fig. 6 per condition (rows): (a) the ideal-basis fronts of the configurations and the
    inertia-adjusted fronts of every design on one plot, (b) the net-basis fronts; front
    points labelled where they fit, the selected design (``picks``: condition -> summary
    row, on ``basis``) annotated. The unpenalised ideal is left off the penalised fronts."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    assisted = summary[(summary["config"] != "none") & (summary["label"] != "unassisted")]
    conditions = conditions_in(assisted)
    titles = [t for cond in conditions for t in (f"(a) ideal vs inertia-adjusted, {cond}",
                                                 f"(b) net (vs no device), {cond}")]
    fig = make_subplots(rows=len(conditions), cols=2, subplot_titles=titles,
                        horizontal_spacing=0.09, vertical_spacing=0.16)
    per_config, styles = config_summary(summary), design_styles(assisted)
    labels: list[tuple[int, int, str, pd.DataFrame, str, dict]] = []
    ys = {1: [], 2: []}
    bars: list[dict | None] = []
    for i, condition in enumerate(conditions, 1):
        for config in configs_in(per_config):
            cell = per_config[(per_config["config"] == config)
                              & (per_config["condition"] == condition)]
            front = cell[cell["non_dominated"].astype(bool)].sort_values("power_W_per_kg_mean")
            colour = DESIGN_COLOURS.get(config, ("#444444",))[0]
            fig.add_trace(go.Scatter(
                x=front["power_W_per_kg_mean"], y=front["metabolic_reduction_pct_mean"],
                mode="lines+markers", text=[tie_label(lb, point_ties(cell)) for lb in front["label"]],
                name=f"ideal basis: every {CONFIG_NAMES.get(config, config)} design",
                legendgroup=f"ideal-{config}", showlegend=i == 1,
                line={"color": colour, "width": 2.5},
                marker={"color": colour, "size": 7, "symbol": "circle"},
                hovertemplate=_hover("f1"), **errors(front, "metabolic_reduction_pct", "sd")),
                row=i, col=1)
            bars.append({k: errors(front, "metabolic_reduction_pct", k) for k in ("sd", "ci")})
            ys[1] += list(front["metabolic_reduction_pct_mean"])
            labels.append((i, 1, "metabolic_reduction_pct_mean", front, colour, point_ties(cell)))
        for design, (config, colour, symbol, dash) in styles.items():
            cell = assisted[(assisted["design"] == design) & (assisted["condition"] == condition)
                            & (assisted["label"] != "ideal")]
            for col, (f1, flag, what) in enumerate(PENALISED_BASES.values(), 1):
                finite = cell[np.isfinite(cell[f"{f1}_mean"].astype(float))]
                front = finite[finite[flag].astype(bool)].sort_values("power_W_per_kg_mean")
                if front.empty:
                    continue
                fig.add_trace(go.Scatter(
                    x=front["power_W_per_kg_mean"], y=front[f"{f1}_mean"], mode="lines+markers",
                    text=list(front["label"]), name=f"{what}: {design}",
                    legendgroup=f"{what}-{design}", showlegend=i == 1,
                    line={"color": colour, "dash": dash, "width": 1.8},
                    marker={"color": colour, "size": 9, "symbol": f"{symbol}-open",
                            "line": {"color": colour, "width": 2}},
                    hovertemplate=_hover(what), **errors(front, f1, "sd")), row=i, col=col)
                bars.append({k: errors(front, f1, k) for k in ("sd", "ci")})
                ys[col] += list(front[f"{f1}_mean"])
                labels.append((i, col, f"{f1}_mean", front, colour, {}))
    x_range = _padded(assisted["power_W_per_kg_mean"])
    fig.update_xaxes(range=x_range, title_text="device power f2 (W/kg)")
    for i in range(1, len(conditions) + 1):
        fig.update_yaxes(range=_padded(ys[1], include_zero=True),
                         title_text="metabolic reduction (%)", row=i, col=1)
        fig.update_yaxes(range=_padded(ys[2], include_zero=True),
                         title_text="net metabolic reduction (%)", row=i, col=2)
    _base_layout(fig, 140 + 470 * len(conditions),
                 f"Fig. 6. Fronts without and with the device’s mass and reflected inertia "
                 f"({convention} rate)")
    fig.update_layout(updatemenus=bar_buttons(bars))
    placer = LabelPlacer()
    for i, col, f1, front, _, _ in labels:
        pan = panel(fig, *_axis_names(i, col, 2))
        placer.add_markers([pan.pixel(x, y) for x, y in zip(front["power_W_per_kg_mean"],
                                                             front[f1])])
    for i, condition in enumerate(conditions, 1):
        pick = (picks or {}).get(condition)
        if pick is not None:
            col = 1 if basis == "adjusted" else 2
            xaxis, yaxis = _axis_names(i, col, 2)
            f1 = PENALISED_BASES[basis][0]
            _label_points(fig, placer, panel(fig, xaxis, yaxis), _refs(xaxis, yaxis),
                          [(float(pick["power_W_per_kg_mean"]), float(pick[f"{f1}_mean"]),
                            f"selected: {pick['design']} {pick['label']}")], always=True)
    for i, col, f1, front, colour, ties in labels:
        xaxis, yaxis = _axis_names(i, col, 2)
        _label_points(fig, placer, panel(fig, xaxis, yaxis), _refs(xaxis, yaxis),
                      _front_items(front, f1, ties, {}, ""), colour=colour)
    return fig


def inertia_caption(convention: str) -> str:
    return (f"Fig. 6. Non-dominated fronts of the mean design points ({convention} rate) "
            "against device power f2 (W/kg), on shared power axes. (a) Solid lines, filled "
            "circles: the ideal-basis front of each configuration (its designs simulate alike); "
            "dashed lines, open markers: the inertia-adjusted front of each design; (b) the "
            "net-basis fronts (below zero: walking with the device costs more than without "
            "it). Every design has its own colour and marker (blue family: mono-articular, "
            "red family: bi-articular). The uncapped ideal device, massless, is left off the "
            "penalised fronts. " + BASES_SENTENCE + " Means over trials; thin bars: ± 1 SD over "
            "trials, or (buttons above the plot) the 95 % bootstrap interval of the mean over "
            "subjects, or none. Labels where they fit; hover for the rest.")


def knee_signs(provenance: dict, pareto: pd.DataFrame) -> dict[str, int | None]:
    """Trial key -> the knee coordinate's sign (+1 flexion-positive, -1 flexion-negative)
    from the provenance's bundle records (``knee_flexion_sign``); None where not recorded."""
    by_path = {str(b.get("path")): b.get("knee_flexion_sign")
               for b in provenance.get("bundles", []) if isinstance(b, dict)}
    out = {}
    if "bundle" not in pareto.columns:
        return {str(k): None for k in pareto.get("trial_key", pd.Series(dtype=str)).unique()}
    for key, bundle in pareto[["trial_key", "bundle"]].drop_duplicates().itertuples(index=False):
        sign = by_path.get(str(bundle))
        out[str(key)] = int(sign) if sign in (1, -1, 1.0, -1.0) else None
    return out


def profile_figure(profiles: dict, pareto: pd.DataFrame, summary: pd.DataFrame, config: str,
                   condition: str, signs: dict | None = None):
    """Fig. 5: the assistance torque of every distinct non-dominated device of one
    configuration and condition, mean over trials: (top) the joint-space torque the device
    applies beside the net joint moment from inverse dynamics, both flexion-positive where
    the bundles record the knee sign (else both in the model's sign), (bottom) the
    actuator-space torques; line colour = device power f2 (colour bar)."""
    import plotly.graph_objects as go
    from plotly.colors import sample_colorscale
    from plotly.subplots import make_subplots

    cells = config_summary(summary)
    cell = cells[(cells["config"] == config) & (cells["condition"] == condition)]
    ties = point_ties(cell)
    front = distinct_points(cell[cell["non_dominated"].astype(bool)]).sort_values(
        "power_W_per_kg_mean")
    flexion = _knee_flexion_positive(pareto, config, condition, signs or {})
    space = profile_axis_titles(config, flexion)
    fig = make_subplots(rows=2, cols=2, subplot_titles=[t for t, _ in space],
                        horizontal_spacing=0.09, vertical_spacing=0.16, shared_xaxes=True)
    powers = front["power_W_per_kg_mean"].to_numpy(float)
    lo, hi = (float(powers.min()), float(powers.max())) if len(powers) else (0.0, 1.0)
    net = None
    traces, cells_of = [], []         # added in one call: plotly lays out each call anew
    for (_, point), power in zip(front.iterrows(), powers):
        prof = mean_profiles(profiles, pareto, config, condition, point["label"],
                             point["hip_cap_Nm"], point["knee_cap_Nm"], signs)
        net = prof
        ideal = point["label"] == "ideal"
        colour = "#000000" if ideal else sample_colorscale(
            "Viridis", [(power - lo) / (hi - lo) if hi > lo else 0.5])[0]
        caps = "uncapped" if ideal else f"{caps_text(point)} N m"
        name = f"{tie_label(point['label'], ties)} ({caps}, {power:.2f} W/kg)"
        for k, (row, col, column) in enumerate(_PROFILE_PANELS):
            traces.append(go.Scatter(
                x=prof["percent"], y=prof[column], mode="lines", name=name,
                line={"color": colour, "width": 3 if ideal else 1.6},
                legendgroup=point["label"], showlegend=k == 0,
                hovertemplate=f"{point['label']}: %{{y:.1f}} N m at %{{x:.0f}} %<extra></extra>"))
            cells_of.append((row, col))
    if net is not None:
        for col, joint in enumerate(JOINTS, 1):
            traces.append(go.Scatter(
                x=net["percent"], y=net[f"{joint}_net"], mode="lines",
                line={"color": "#555555", "dash": "dash", "width": 2.5},
                name="net joint moment (inverse dynamics)", legendgroup="net",
                showlegend=col == 1))
            cells_of.append((1, col))
    if traces:
        fig.add_traces(traces, rows=[r for r, _ in cells_of], cols=[c for _, c in cells_of])
    if len(powers) and hi > lo:
        fig.add_trace(go.Scatter(
            x=[None], y=[None], mode="markers", showlegend=False, hoverinfo="skip",
            marker={"color": [lo, hi], "colorscale": "Viridis", "cmin": lo, "cmax": hi,
                    "showscale": True, "colorbar": {
                        "title": {"text": "device power f2 of a torque-limited point (W/kg)",
                                  "side": "top"},
                        "orientation": "h", "x": 0.5, "xanchor": "center", "y": -0.16,
                        "yanchor": "top", "len": 0.6, "thickness": 12}}), row=2, col=1)
    for k, (row, col, _) in enumerate(_PROFILE_PANELS):
        fig.update_xaxes(title_text="gait cycle (%)", range=[0, 100], showticklabels=True,
                         row=row, col=col)
        fig.update_yaxes(title_text=space[k][1], row=row, col=col)
    n_entries = len(front) + 1
    height = max(820, 160 + 22 * n_entries)
    _base_layout(fig, height, f"Fig. 5. Assistance torques of the non-dominated "
                              f"{CONFIG_NAMES.get(config, config)} devices, {condition}")
    fig.update_layout(margin={**MARGIN, "b": 150})
    return fig


#: (row, column, profile key) of the four panels of Fig. 5.
_PROFILE_PANELS = ((1, 1, "hip_joint"), (1, 2, "knee_joint"), (2, 1, "hip_actuator"),
                   (2, 2, "knee_actuator"))


def _knee_flexion_positive(pareto: pd.DataFrame, config: str, condition: str,
                           signs: dict) -> bool:
    keys = pareto[(pareto["config"] == config) & (pareto["condition"] == condition)]["trial_key"]
    known = [signs.get(str(k)) for k in keys.unique()]
    return bool(known) and all(s is not None for s in known)


def profile_axis_titles(config: str, flexion_positive: bool) -> list[tuple[str, str]]:
    """(panel title, y-axis title) of the four panels of Fig. 5."""
    knee = ("knee, joint space (knee_angle), flexion +" if flexion_positive
            else "knee, joint space (knee_angle), the model's sign")
    knee_act = ("knee actuator (bi-articular: shank on trunk), actuator space" if config == "bi"
                else "knee actuator, actuator space")
    knee_act_sign = ("+ = shank rotated anteriorly" if config == "bi" else "flexion +")
    return [("hip, joint space (hip_flexion), flexion +",
             "hip moment, flexion + (N m)"),
            (knee, "knee moment, " + ("flexion +" if flexion_positive else "model sign")
             + " (N m)"),
            ("hip actuator, actuator space", "hip actuator torque, flexion + (N m)"),
            (knee_act, f"knee actuator torque, {knee_act_sign} (N m)")]


def profile_caption(config: str, condition: str, flexion_positive: bool) -> str:
    name = CONFIG_NAMES.get(config, config)
    sign = ("Both joints are shown flexion-positive: the hip coordinate hip_flexion as in "
            "the model; the knee coordinate knee_angle as in flexion-positive models "
            "(Rajagopal 2016) and with its sign flipped where the model's knee is "
            "flexion-negative (gait2392 family, bundle metadata knee_flexion_sign)."
            if flexion_positive else
            "The bundles do not record the knee coordinate's sign, so the knee is shown in "
            "each model's own sign of knee_angle.")
    bi = (" For the bi-articular device the hip joint receives hip + knee actuator torque and "
          "the knee joint the knee actuator's torque (J^-T τ, METHOD.md section 4)."
          if config == "bi" else "")
    return (f"Fig. 5 ({name}, {condition}). Top: the torque the device applies on each joint "
            "(joint space, N m) beside the net joint moment from inverse dynamics (dashed), "
            "mean over trials on each trial's own cycle side; where the device torque follows "
            f"the dashed line it takes over the muscles' moment. {sign} Bottom: the actuator "
            "torques a controller tracks (actuator space): hip actuator flexion-positive, mono "
            "knee actuator flexion-positive, bi-articular knee actuator about the common axis "
            f"(positive rotates the shank anteriorly).{bi} Lines: every distinct point of the "
            "non-dominated front (tied points once), black = the uncapped ideal device, colour "
            "= device power f2 of the torque-limited points (colour bar).")


# -- tables --------------------------------------------------------------------------------


FIGURE_NAMES = {"fig4_pareto_fronts": "fig-pareto", "fig6_inertia_fronts": "fig-inertia"}


def _profile_name(config: str, condition: str) -> str:
    return f"fig5_profiles_{slug(config)}_{slug(condition)}"


def report_figures(tables: StudyTables | Path | str, stats: StatsResult | None = None) -> dict:
    """Every figure of the report by name (``fig4_pareto_fronts``, ``fig6_inertia_fronts``,
    ``fig5_profiles_<config>_<condition>`` and the overlays of
    :func:`paretoexo.analysis.overlays.overlay_figures`), each a plotly Figure whose ``layout.meta``
    holds its caption (``{"caption": ...}``)."""
    tables = as_tables(tables)
    pareto, summary = tables.pareto, tables.summary
    stats = compute_stats(tables) if stats is None else stats
    convention = " and ".join(metabolic_conventions(pareto))
    picks = select_design(summary, tables.selection)
    basis = tables.selection.get("basis", "adjusted")
    figures = {"fig4_pareto_fronts": (pareto_front_figure(summary, stats, convention),
                                      pareto_caption(convention)),
               "fig6_inertia_fronts": (inertia_figure(summary, convention, picks, basis),
                                       inertia_caption(convention))}
    signs = knee_signs(tables.provenance, pareto)
    cells = config_summary(summary)
    for config in configs_in(cells):
        for condition in conditions_in(cells):
            flexion = _knee_flexion_positive(pareto, config, condition, signs)
            fig = profile_figure(tables.profiles, pareto, summary, config, condition,
                                 signs if flexion else None)
            figures[_profile_name(config, condition)] = (
                fig, profile_caption(config, condition, flexion))
    from paretoexo.analysis.overlays import overlay_figures

    figures.update(overlay_figures(tables, convention))
    for fig, caption in figures.values():
        fig.update_layout(meta={"caption": caption})
    return {name: fig for name, (fig, _) in figures.items()}


def write_figures(folder, figures: dict) -> list[Path]:
    """Write every figure as an SVG (``<name>.svg``, plotly's static export through kaleido
    and the system's Chromium, one browser for all) and ``captions.md`` with each caption,
    in ``folder``; return the paths. Each file is written beside its place and renamed in."""
    import importlib.util
    import os
    import tempfile

    import plotly.io as pio

    folder = Path(folder)
    if importlib.util.find_spec("kaleido") is None:
        raise InputError(folder, "static images", "need the kaleido package (pip install "
                         "'kaleido>=1.0'; it draws with the system's Chromium)")
    folder.mkdir(parents=True, exist_ok=True)
    names = sorted(figures)
    with tempfile.TemporaryDirectory(dir=folder, prefix=".figures-") as tmp:
        paths = [Path(tmp) / f"{n}.svg" for n in names]
        try:
            pio.write_images([figures[n] for n in names], paths, format="svg")
        except (RuntimeError, OSError, ValueError) as exc:
            raise InputError(folder, "static images",
                             f"kaleido could not draw them ({type(exc).__name__}: {exc}); it "
                             "needs Chromium installed (apt-get install chromium)") from None
        written = []
        for name, path in zip(names, paths):
            os.replace(path, folder / path.name)
            written.append(folder / path.name)
    captions = "".join(f"## {n}.svg\n\n{caption_of(figures[n])}\n\n" for n in names)
    written.append(atomic_write_text(folder / "captions.md", "# Figures\n\n" + captions))
    return written


def caption_of(fig) -> str:
    meta = fig.layout.meta
    return str(meta.get("caption", "")) if isinstance(meta, dict) else ""


def caps_text(row) -> str:
    if row["label"] == "ideal":
        return "uncapped"
    return f"{row['hip_cap_Nm']:g} / {row['knee_cap_Nm']:g}"


def slug(text: str) -> str:
    """``text`` as an HTML id fragment (letters, digits, ``-`` and ``_`` only)."""
    import re

    return re.sub(r"[^A-Za-z0-9_-]+", "_", str(text))
