"""Robustness: each job's saved policy under the perturbation grid of ``python -m irlbench.robustness``
(its ``robustness.csv``), and the expert's under the same perturbations.

Scores are on the **nominal scale**: (return at the level - random's nominal return) / (expert's nominal
return - random's nominal return), with the job's own nominal reference levels. So the expert's score falls
where a perturbation makes the task itself harder, and an agent's score is comparable across levels (the
per-level normalization of ``robustness.csv``'s ``normalized_score`` is shown beside it,
``iqm_score_at_level``: 1 for the expert at every level).

The half-score rule (``half_score_lines``): a method *loses half its nominal score* at a level where the IQM
over its jobs is at most half its nominal IQM. Noise levels are read in increasing order and the first such
level is named; each dynamics factor (x0.8, x1.2) is a direction of its own. No statement where the nominal
IQM is not above 0 (no better than random) or where fewer than ``stats.MIN_RUNS`` jobs have the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import pandas as pd

from irlbench.report import stats
from irlbench.report.intervals import DRAWS, bootstrap_interval
from irlbench.report.variant import Variant, job_variant
from irlbench.robustness import NOISE_OPTIONS, NOMINAL

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

EXPERT = "expert"  # the scripted expert under the job's perturbations; a reference, like the oracle
HALF = 0.5
SCORE_COLUMNS = ["env", "method", "seed", "perturbation", "level", "score", "score_at_level", "success_rate"]
COLUMNS = [
    "env",
    "method",
    "perturbation",
    "level",
    "n_runs",
    "iqm_score",
    "ci_low",
    "ci_high",
    "iqm_score_at_level",
    "success_rate_mean",
]


def expert_variant(record: JobRecord) -> Variant:
    """``expert``, plus the job's own env options (``expert[env.kwargs.obs_noise_std=0.03]``): the expert
    under other nominal options is another reference level, never pooled."""
    env_options = [o for o in record.summary.overrides if o.lstrip("+~").startswith("env.")]
    return job_variant(EXPERT, env_options)


def is_expert(variant: Variant) -> bool:
    """The scripted expert, in any variant (``expert_variant``)."""
    return variant.method == EXPERT


def variants(records: list[JobRecord]) -> dict[str, Variant]:
    """label -> Variant of every label the robustness tables of ``records`` hold: the agents' and the experts'."""
    return {v.label: v for r in records if r.robustness is not None for v in (r.variant, expert_variant(r))}


def _named(variant: Variant) -> str:
    """The oracle (``Variant.is_reference``) and the expert, in any variant, are references."""
    return f"{variant.label} (reference)" if variant.is_reference or is_expert(variant) else variant.label


def _job_scores(record: JobRecord) -> pd.DataFrame:
    table = record.robustness
    nominal = table[table["perturbation"] == NOMINAL].set_index("policy")["return_mean"]
    frames = []
    for policy, label in (("agent", record.label), (EXPERT, expert_variant(record).label)):
        rows = table[table["policy"] == policy]
        frames.append(
            pd.DataFrame(
                {
                    "env": record.summary.env,
                    "method": label,
                    "seed": record.summary.seed,
                    "perturbation": rows["perturbation"].to_numpy(),
                    "level": rows["level"].to_numpy(),
                    "score": stats.normalized_score(rows["return_mean"], nominal["random"], nominal[EXPERT]),
                    "score_at_level": rows["normalized_score"].to_numpy(),
                    "success_rate": rows["success_rate"].to_numpy(),
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def robustness_scores(records: list[JobRecord]) -> pd.DataFrame:
    """One row per job (and per seed for the expert, whose rows every job of a seed shares), perturbation and
    level: the scores (module docstring)."""
    frames = [_job_scores(r) for r in records if r.ok and r.robustness is not None]
    if not frames:
        return pd.DataFrame(columns=SCORE_COLUMNS)
    scores = pd.concat(frames, ignore_index=True)
    return scores.drop_duplicates(["env", "method", "seed", "perturbation", "level"]).reset_index(drop=True)


def robustness_table(scores: pd.DataFrame, reps: int = DRAWS) -> pd.DataFrame:
    """Per env, method, perturbation and level: IQM score over jobs with its 95% CI (``intervals``, the same
    bootstrap as the aggregate table), the IQM of the per-level normalized score, the mean success rate."""
    rows = []
    for (env, method, perturbation, level), cell in scores.groupby(["env", "method", "perturbation", "level"]):
        values = cell["score"].dropna().to_numpy()
        if not len(values):
            continue
        interval = bootstrap_interval([values], stats.iqm_of_resamples, reps)
        rows.append(
            {
                "env": env,
                "method": method,
                "perturbation": perturbation,
                "level": level,
                "n_runs": len(values),
                "iqm_score": interval.point,
                "ci_low": interval.low,
                "ci_high": interval.high,
                "iqm_score_at_level": stats.iqm(cell["score_at_level"].dropna()),
                "success_rate_mean": cell["success_rate"].mean(),
            }
        )
    return pd.DataFrame(rows, columns=COLUMNS)


def directions(perturbation: str, levels) -> list[tuple[str, list[float]]]:
    """The grid's directions away from nominal for one perturbation: a noise option is one direction (its
    levels increasing); a dynamics option has one per factor below and above 1, each a direction of its own."""
    levels = sorted(float(v) for v in levels)
    if perturbation in NOISE_OPTIONS:
        return [(perturbation, levels)]
    down = sorted((v for v in levels if v < 1), reverse=True)
    up = [v for v in levels if v > 1]
    return [(f"{perturbation} x{v:g}", [v]) for v in down + up]


def nominal_x(perturbation: str) -> float:
    """Where the nominal level sits on a perturbation's axis: noise std 0, dynamics factor 1."""
    return 0.0 if perturbation in NOISE_OPTIONS else 1.0


def level_name(perturbation: str, level: float) -> str:
    return f"{perturbation} {level:g}" if perturbation in NOISE_OPTIONS else f"{perturbation} x{level:g}"


@dataclass(frozen=True)
class HalfScore:
    """One method's half-score result on one env (module docstring): ``lost`` names each direction's first level
    at or below half the nominal IQM with its score, ``kept`` the directions without one; ``no_statement`` says
    why there is none (then both are empty)."""

    nominal_iqm: float
    n_runs: int
    lost: list[str]
    kept: list[str]
    no_statement: str | None = None


def half_score(rows: pd.DataFrame) -> HalfScore | None:
    """The half-score rule on one env's and method's rows of ``robustness_table``; None without a nominal row."""
    nominal = rows[rows["perturbation"] == NOMINAL]
    if nominal.empty:
        return None
    base = nominal.iloc[0]
    if base.n_runs < stats.MIN_RUNS:
        return HalfScore(base.iqm_score, base.n_runs, [], [], f"fewer than {stats.MIN_RUNS} runs")
    if not base.iqm_score > 0:
        return HalfScore(
            base.iqm_score, base.n_runs, [], [], f"nominal IQM score {base.iqm_score:.2f}, not above random"
        )
    lost, kept = [], []
    shifted = rows[rows["perturbation"] != NOMINAL]
    for perturbation in sorted(shifted["perturbation"].unique(), key=perturbation_order):
        by_level = shifted[shifted["perturbation"] == perturbation].set_index("level")["iqm_score"]
        for direction, levels in directions(perturbation, by_level.index):
            first = next((v for v in levels if by_level[v] <= HALF * base.iqm_score), None)
            (kept if first is None else lost).append(
                direction if first is None else f"{level_name(perturbation, first)} ({by_level[first]:.2f})"
            )
    return HalfScore(base.iqm_score, base.n_runs, lost, kept)


def half_score_lines(table: pd.DataFrame, variants: dict[str, Variant]) -> list[str]:
    """Per env and method, the levels where it loses half its nominal score (module docstring); ``variants``:
    label -> Variant (``variants``)."""
    lines = []
    for (env, method), rows in table.groupby(["env", "method"], sort=True):
        result, name = half_score(rows), _named(variants[method])
        if result is None:
            continue
        if result.no_statement:
            lines.append(f"{name} on {env}: no statement ({result.no_statement}).")
            continue
        lost, kept = result.lost, result.kept
        where = f"loses half at {', '.join(lost)}" if lost else "keeps more than half at every level of the grid"
        rest = f"; keeps more than half at {', '.join(kept)}" if lost and kept else ""
        lines.append(f"{name} on {env} (nominal IQM score {result.nominal_iqm:.2f}, n={result.n_runs}): {where}{rest}.")
    return lines


def perturbation_order(perturbation: str) -> tuple:
    """Nominal first, then observation noise, action noise, and the dynamics options by name."""
    rank = {NOMINAL: 0, **{option: i + 1 for i, option in enumerate(NOISE_OPTIONS)}}
    return rank.get(perturbation, len(rank)), perturbation


def wide_view(table: pd.DataFrame) -> pd.DataFrame:
    """Per env and method: n (jobs at the nominal level) and the IQM score at every level, a column each."""
    if table.empty:
        return pd.DataFrame()
    ordered = table.sort_values(
        ["perturbation", "level"], key=lambda c: c.map(perturbation_order) if c.name == "perturbation" else c
    )
    view = ordered.assign(column=[_column(p, v) for p, v in zip(ordered["perturbation"], ordered["level"])])
    wide = view.pivot_table(index=["env", "method"], columns="column", values="iqm_score", aggfunc="first")
    wide = wide.reindex(columns=list(dict.fromkeys(view["column"])))
    n = view[view["perturbation"] == NOMINAL].set_index(["env", "method"])["n_runs"].reindex(wide.index)
    wide.insert(0, "n", ["" if pd.isna(v) else int(v) for v in n])
    return wide.reset_index().rename(columns={"method": "policy"})


def _column(perturbation: str, level: float) -> str:
    return "nominal" if perturbation == NOMINAL else level_name(perturbation, level)
