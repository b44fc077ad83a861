"""The first screen's figures: per env, the headline interval plot (rliable's style: a bar per label from the
CI's low to high end, a tick at the point estimate) and the probability-of-improvement matrix."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from irlbench.report.plots import method_colors, paper_style, save_figure
from irlbench.report.variant import Variant

ROW_IN = 0.36  # height per label of the interval plot


def _intervals(ax, rows: pd.DataFrame, value: str, colors: list, xlabel: str) -> None:
    """rliable's ``plot_interval_estimates`` look: one horizontal bar per row from the CI's low to high end, the
    point as a black tick; the first row on top, a row without a value left empty."""
    for y, (row, color) in enumerate(zip(rows.itertuples(), colors)):
        if pd.isna(getattr(row, value)):
            continue
        y = len(rows) - 1 - y
        ax.barh(y, row.ci_high - row.ci_low, left=row.ci_low, height=0.6, color=color, alpha=0.75)
        ax.vlines(getattr(row, value), y - 0.3, y + 0.3, color="black", lw=1.5)
    ax.set(xlabel=xlabel, ylim=(-0.6, len(rows) - 0.4))
    ax.grid(axis="y", visible=False)


def plot_headline(
    env: str, scores: pd.DataFrame, success: pd.DataFrame, stem: Path, variants: dict[str, Variant]
) -> list[Path]:
    """IQM normalized score with its 95% CI per label of ``scores`` (aggregate rows, drawn top down in their order;
    references in grey), and beside it the mean success rate with its CI where ``success``
    (``headline.success_intervals`` rows) has one; ``variants``: label -> Variant."""
    shown = [variants[m] for m in scores["method"]]
    palette = method_colors(shown)
    colors = [(0.6, 0.6, 0.6) if v.is_reference else palette[v.label] for v in shown]
    success = success.set_index("method").reindex(scores["method"]).reset_index()
    with_success = success["success_rate"].notna().any()
    with paper_style():
        fig = Figure(figsize=(7.0 if with_success else 4.4, 0.9 + ROW_IN * len(scores)), layout="constrained")
        axes = fig.subplots(1, 2 if with_success else 1, sharey=True, squeeze=False)[0]
        _intervals(axes[0], scores, "iqm_normalized_score", colors, "IQM normalized score")
        names = [f"{m} (n={n})" for m, n in zip(scores["method"], scores["n_runs"])]
        axes[0].set_yticks(range(len(scores))[::-1], names)
        if with_success:
            _intervals(axes[1], success, "success_rate", colors, "success rate (mean over runs)")
            axes[1].set_xlim(-0.02, 1.02)
        fig.suptitle(f"{env}: final performance, 95% CIs")
        return save_figure(fig, stem)


def plot_improvement_matrix(env: str, matrix: pd.DataFrame, labels: list[str], stem: Path) -> list[Path]:
    """P(row > column) per cell (``stats.probability_of_improvement_matrix`` rows of ``env``), annotated with the
    probability and its CI; ``labels``: the rows' and columns' order."""
    present = [label for label in labels if label in set(matrix["method"])]
    cells = matrix.set_index(["method", "over"])
    values = np.array([[cells.loc[(a, b), "probability_of_improvement"] for b in present] for a in present])
    size = 1.1 + 0.85 * len(present)
    with paper_style():
        fig = Figure(figsize=(size + 1.0, size), layout="constrained")
        ax = fig.subplots()
        image = ax.imshow(values, cmap="RdBu", vmin=0.0, vmax=1.0)
        for i, a in enumerate(present):
            for j, b in enumerate(present):
                cell = cells.loc[(a, b)]
                text = f"{cell.probability_of_improvement:.2f}\n[{cell.ci_low:.2f}, {cell.ci_high:.2f}]"
                dark = abs(cell.probability_of_improvement - 0.5) > 0.3
                ax.text(j, i, text, ha="center", va="center", fontsize="x-small", color="white" if dark else "black")
        ax.set_xticks(range(len(present)), present, rotation=45, ha="right")
        ax.set_yticks(range(len(present)), present)
        ax.set(xlabel="column", ylabel="row", title=f"{env}: P(row > column), normalized score")
        ax.grid(False)
        fig.colorbar(image, ax=ax, label="probability of improvement", fraction=0.05)
        return save_figure(fig, stem)
