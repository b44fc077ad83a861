"""Figures, PNG + PDF at paper size: learning curves (return; success rate where the env reports it) and
reward landscapes (for envs that define one).

Figures are ``matplotlib.figure.Figure`` objects rendered by the Agg (PNG) and PDF canvases,
never pyplot: no GUI backend, no global figure state inside a Hydra process.
"""

from __future__ import annotations

import io
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.figure import Figure
from PIL import Image

from irlbench.envs import ENVS, Landscape
from irlbench.report.recovery import evaluate_reward, true_reward
from irlbench.report.robustness import NOMINAL, is_expert, nominal_x, perturbation_order
from irlbench.report.stats import sample_std
from irlbench.report.variant import Variant

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

MAX_EXPERT_MARKERS = 2000  # enough to show where the expert goes without hiding the landscape
COLORMAP = "viridis"


@contextmanager
def paper_style():
    """seaborn's paper look, local to one figure (no global rcParams change)."""
    with matplotlib.rc_context({**sns.axes_style("whitegrid"), **sns.plotting_context("paper", font_scale=1.1)}):
        yield


PNG_DPI = 150  # the PNG is for reading the report on screen, the PDF for a paper; 200 dpi took 1.3-1.4x the bytes
# A committed PNG is rewritten by every rebuild: on a 256-colour palette the report's figures took a third of the
# bytes of full colour (2026-12-18: 263 KB -> 82 KB for the Pendulum learning curves), with no visible change.
PNG_COLORS = 256


def save_figure(fig: Figure, stem: Path) -> list[Path]:
    paths = [stem.with_suffix(".png"), stem.with_suffix(".pdf")]
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=PNG_DPI, bbox_inches="tight")
    with Image.open(buffer) as image:
        palette = image.convert("RGB").quantize(PNG_COLORS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    palette.save(paths[0], optimize=True)
    fig.savefig(paths[1], bbox_inches="tight", metadata={"CreationDate": None})  # byte-identical rebuilds
    return paths


def method_colors(variants: list[Variant]) -> dict[str, tuple]:
    """label -> a stable colour per variant (sorted labels), the oracle and its transfer in black; a variant in env
    options alone (a shifted or noisy env, ``Variant.env_base``) in the colour of its base."""
    key = {v: v.env_base or v for v in variants}
    learned = sorted({key[v] for v in variants if not v.is_reference}, key=lambda v: v.label)
    colors = dict(zip(learned, sns.color_palette("colorblind", max(len(learned), 1))))
    return {v.label: (0.0, 0.0, 0.0) if v.is_reference else colors[key[v]] for v in variants}


def mean_std_over_seeds(curves: pd.DataFrame, value: str = "eval_return_mean") -> pd.DataFrame:
    """Per method: mean, std (``stats.sample_std``: ddof = 1, NaN where n = 1) and n over seeds on the union
    of evaluation timesteps. Each seed is interpolated only inside its own range (never extrapolated), so n
    can vary along the curve."""
    rows = []
    for method, per_method in curves.groupby("method", sort=True):
        grid = np.unique(per_method["timesteps"].to_numpy())
        values = []
        for _, seed_rows in per_method.groupby("path"):
            seed_rows = seed_rows.sort_values("timesteps")
            t, y = seed_rows["timesteps"].to_numpy(), seed_rows[value].to_numpy()
            values.append(np.where((grid >= t.min()) & (grid <= t.max()), np.interp(grid, t, y), np.nan))
        values = np.array(values)
        n = np.sum(~np.isnan(values), axis=0)
        rows.append(
            pd.DataFrame(
                {
                    "method": method,
                    "timesteps": grid,
                    "mean": np.nanmean(values, axis=0),
                    "std": sample_std(values, axis=0),
                    "n": n,
                }
            )
        )
    return pd.concat(rows, ignore_index=True)


@dataclass(frozen=True)
class CurveMetric:
    """One learning-curve panel: a metrics.csv column and the summary.json reference levels drawn with it."""

    column: str
    label: str
    expert_level: str
    random_level: str


CURVE_METRICS = (
    CurveMetric("eval_return_mean", "true episode return", "expert_return_mean", "random_return_mean"),
    CurveMetric("eval_success_rate", "success rate", "expert_success_rate", "random_success_rate"),
)


def measured_metrics(curves: pd.DataFrame) -> list[CurveMetric]:
    """The panels these curves have values for: the return always, the success rate where the env reports
    ``info["is_success"]`` (Pendulum does not: its column is all NaN)."""
    return [m for m in CURVE_METRICS if m.column in curves and np.isfinite(curves[m.column].to_numpy(float)).any()]


def min_max(z: np.ndarray) -> np.ndarray:
    """Scaled to [0, 1]; a constant panel becomes all zeros."""
    span = z.max() - z.min()
    return (z - z.min()) / span if span > 0 else np.zeros_like(z)


def landscape_records(ok: list[JobRecord]) -> list[JobRecord]:
    """Per env with a landscape and per label, its lowest-seed job with a reward (what a panel shows), sorted
    by env and label; no transfer job (its reward is its source's, which has its own panel)."""
    chosen: dict[tuple[str, str], JobRecord] = {}
    for record in sorted(ok, key=lambda r: (r.summary.env, r.label, r.summary.seed)):
        if record.reward is not None and record.source is None and ENVS[record.summary.env].landscape() is not None:
            chosen.setdefault((record.summary.env, record.label), record)
    return list(chosen.values())


def _expert_axes(record: JobRecord, landscape: Landscape) -> tuple[np.ndarray, np.ndarray]:
    obs = record.expert_states
    return landscape.to_axes(obs[:: max(1, len(obs) // MAX_EXPERT_MARKERS)])


def plot_reward_landscapes(env: str, panels: list[JobRecord], stem: Path) -> list[Path]:
    """True reward, then one panel per job of ``panels`` (jobs of ``env``, from ``landscape_records``) on the
    env's landscape; each panel min-max normalized, expert states of that panel's job as white crosses (the
    true-reward panel shows the expert states of the lowest-seed job)."""
    landscape = ENVS[env].landscape()
    x, _, obs = landscape.grid()
    lowest_seed = min(panels, key=lambda r: r.summary.seed)
    fields = [("true reward", true_reward(env, obs), lowest_seed)]
    fields += [(f"{r.label} (seed {r.summary.seed})", evaluate_reward(r.reward, obs), r) for r in panels]
    with paper_style():
        fig = Figure(figsize=(2.4 * len(fields) + 0.6, 2.6))
        axes = fig.subplots(1, len(fields), sharey=True, squeeze=False)[0]
        _draw_landscapes(fig, axes, fields, landscape, x.shape)
        return save_figure(fig, stem)


def _draw_landscapes(fig: Figure, axes, fields: list, landscape: Landscape, shape: tuple) -> None:
    extent = (*landscape.x_range, *landscape.y_range)
    for ax, (title, reward, record) in zip(axes, fields):
        image = ax.imshow(
            min_max(reward.reshape(shape)),
            origin="lower",
            extent=extent,
            aspect="auto",
            cmap=COLORMAP,
            vmin=0.0,
            vmax=1.0,
            interpolation="nearest",  # each grid cell as evaluated; smoothed, the PNG took 1.5x the bytes
        )
        expert_x, expert_y = _expert_axes(record, landscape)
        ax.scatter(expert_x, expert_y, marker="x", s=6, lw=0.5, color="white")
        ax.set(title=title, xlabel=landscape.x_label, xlim=extent[:2], ylim=extent[2:])
        ax.grid(False)
    axes[0].set_ylabel(landscape.y_label)
    fig.colorbar(image, ax=list(axes), label="normalized reward", fraction=0.03, pad=0.02)


def plot_robustness(env: str, table: pd.DataFrame, stem: Path, variants: dict[str, Variant]) -> list[Path]:
    """One panel per perturbation of ``table`` (``report.robustness.robustness_table`` rows of ``env``): IQM
    score on the nominal scale vs level, 95% CI bars; the nominal level is x = 0 (noise) or 1 (dynamics);
    references black (oracle dashed), the expert grey dotted, an env variant hollow in its base's colour."""
    nominal = table[table["perturbation"] == NOMINAL]
    shifted = table[table["perturbation"] != NOMINAL]
    panels = sorted(shifted["perturbation"].unique(), key=perturbation_order)
    colors = method_colors([variants[m] for m in table["method"].unique() if not is_expert(variants[m])])
    with paper_style():
        fig = Figure(figsize=(2.6 * len(panels) + 1.8, 3.0), layout="constrained")
        axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
        for ax, perturbation in zip(axes, panels):
            rows = pd.concat(
                [nominal.assign(level=nominal_x(perturbation)), shifted[shifted["perturbation"] == perturbation]]
            )
            for method, per_method in rows.groupby("method", sort=True):
                per_method = per_method.sort_values("level")
                score = per_method["iqm_score"]
                variant = variants[method]
                expert = is_expert(variant)
                ax.errorbar(
                    per_method["level"],
                    score,
                    yerr=[score - per_method["ci_low"], per_method["ci_high"] - score],
                    color="0.4" if expert else colors[method],
                    ls=":" if expert else "--" if variant.is_reference else "-",
                    marker="o",
                    ms=3,
                    mfc="white" if variant.env_base else None,  # its base's colour: hollow tells apart
                    lw=1.3,
                    capsize=2,
                    label=f"{method} (n={per_method['n_runs'].max()})",
                )
            ax.set(title=perturbation, xlabel="noise std" if nominal_x(perturbation) == 0 else "factor")
        axes[0].set(ylabel=f"IQM score (nominal scale), {env}")
        axes[-1].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
        return save_figure(fig, stem)
