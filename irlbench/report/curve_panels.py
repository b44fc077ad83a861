"""Learning curves as the paper draws them: the first panel holds the methods and the oracle at their defaults
(the paper's Figure 5); each further variant set (tuned, trained under noise, a feature ablation, the transfers
into one env) has a panel of its own, the defaults it varies drawn faintly beside it.

A label's set is what it changes from its algorithm's defaults (``variant.Variant.set_name``); a transfer job's set
is ``transfer`` plus the env options it ran under, and what it varies is its source's curve.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter

from irlbench.algos.transfer import TRANSFER
from irlbench.report.plots import mean_std_over_seeds, measured_metrics, paper_style, save_figure
from irlbench.report.variant import DEFAULTS, REFERENCE_METHOD

FAINT_ALPHA = 0.3


@dataclass(frozen=True)
class Panel:
    """One panel: its title, the labels drawn in full, and per label the defaults' label it varies (drawn faintly;
    None where that label has no curve here)."""

    title: str
    labels: list[str]
    varies: dict[str, str | None]


def curve_panels(labels: pd.DataFrame, defaults: set[str]) -> list[Panel]:
    """The panels of one env's figure. ``labels``: rows of the jobs table, with ``method`` (the label),
    ``algorithm``, ``source`` (a transfer job's source label, else None) and ``variant``; ``defaults``: the labels
    whose curves can be drawn faintly. The defaults set first (the learned methods and the oracle at their
    defaults), then the other sets sorted by name."""
    sets: dict[str, dict[str, str | None]] = {}
    for row in labels.drop_duplicates("method").sort_values("method").itertuples():
        if row.algorithm == TRANSFER:
            name = TRANSFER if row.variant.env_base is None else f"{TRANSFER} [{row.variant.env_options_text}]"
            sets.setdefault(name, {})[row.method] = row.source if row.source in defaults else None
        else:
            name = row.variant.set_name
            varied = None if name == DEFAULTS or row.algorithm not in defaults else row.algorithm
            sets.setdefault(name, {})[row.method] = varied
    order = sorted(sets, key=lambda name: (name != DEFAULTS, name))
    return [Panel(name, list(sets[name]), sets[name]) for name in order]


def curve_colors(labels: pd.DataFrame) -> dict[str, tuple]:
    """One colour per learned algorithm (a transfer in its source's), the oracle black: a method keeps its colour
    in every panel."""
    algorithm = dict(zip(labels["method"], labels["algorithm"]))
    keys = {
        row.method: algorithm.get(row.source, row.source) if row.algorithm == TRANSFER else row.algorithm
        for row in labels.itertuples()
    }
    learned = sorted({k for k in keys.values() if k != REFERENCE_METHOD})
    palette = dict(zip(learned, sns.color_palette("colorblind", max(len(learned), 1))))
    return {m: (0.0, 0.0, 0.0) if k == REFERENCE_METHOD else palette[k] for m, k in keys.items()}


def _draw(ax, summary: pd.DataFrame, label: str, color, faint: bool, dashed: bool) -> None:
    rows = summary[summary["method"] == label]
    line = {"color": color, "ls": "--" if dashed else "-"}
    if faint:
        ax.plot(rows["timesteps"], rows["mean"], lw=1.0, alpha=FAINT_ALPHA, **line)
        return
    ax.plot(rows["timesteps"], rows["mean"], lw=1.6, label=f"{label} (n={rows['n'].max()})", **line)
    ax.fill_between(
        rows["timesteps"], rows["mean"] - rows["std"], rows["mean"] + rows["std"], color=color, alpha=0.15, lw=0
    )


def plot_curve_panels(
    curves: pd.DataFrame, jobs: pd.DataFrame, env: str, stem: Path, faint: pd.DataFrame | None = None
) -> list[Path]:
    """One row of panels per ``curve_panels`` set, one column per ``plots.measured_metrics`` (mean +- std over
    seeds). ``curves``: the drawn labels' curves on ``env``; ``faint``: the curves of the defaults they vary
    (default: ``curves`` itself); ``jobs``: every job of ``env`` (the jobs table's rows: labels, algorithms,
    sources, reference levels), so a method has one colour in every figure."""
    faint = curves if faint is None else faint
    colors = curve_colors(jobs)
    jobs = jobs[jobs["method"].isin(set(curves["method"]))]
    panels = curve_panels(jobs, set(faint["method"]))
    metrics = measured_metrics(curves)
    with paper_style():
        fig = Figure(figsize=(4.6 * len(metrics) + 2.6, 2.7 * len(panels)), layout="constrained")
        axes = fig.subplots(len(panels), len(metrics), sharex=True, squeeze=False)
        for column, metric in enumerate(metrics):
            summary = mean_std_over_seeds(curves, metric.column)
            faint_summary = mean_std_over_seeds(faint, metric.column)
            for panel, ax in zip(panels, axes[:, column]):
                for label in panel.labels:
                    varied = panel.varies[label]
                    if varied is not None:
                        _draw(ax, faint_summary, varied, colors.get(label), True, varied == REFERENCE_METHOD)
                    dashed = colors[label] == (0.0, 0.0, 0.0)
                    _draw(ax, summary, label, colors[label], False, dashed)
                for level, ls in ((jobs[metric.expert_level].mean(), ":"), (jobs[metric.random_level].mean(), "-.")):
                    if np.isfinite(level):
                        ax.axhline(level, color="0.4", ls=ls, lw=1.0)
                ax.set(ylabel=metric.label, title=f"{env}: {panel.title}")
        for ax, panel in zip(axes[:, -1], panels):
            handles, names = ax.get_legend_handles_labels()
            extra = [Line2D([], [], color="0.4", ls=":"), Line2D([], [], color="0.4", ls="-.")]
            extra_names = ["expert", "random"]
            if any(v is not None for v in panel.varies.values()):
                extra.append(Line2D([], [], color="0.3", alpha=FAINT_ALPHA))
                extra_names.append("faint: the defaults it varies")
            ax.legend(
                handles + extra, names + extra_names, fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1.0)
            )
        for ax in axes[-1]:
            ax.set(xlabel="environment steps")
            ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x / 1000:g}k"))
        return save_figure(fig, stem)
