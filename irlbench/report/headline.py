"""The report's first screen: which method wins, by how much, and does it succeed.

- ``headline_labels``: per env, what the headline figure and the improvement matrix show: the learned-reward
  methods at their defaults (a label equal to its algorithm's name), best IQM first, then the references.
- ``headline_table``: one row per learned-reward label and env, grouped by variant set (``variant_set``), ranked
  by IQM inside its set; each row compared with the next-ranked label of its set (P(row > next), the bootstrap
  of ``stats.probability_of_improvement``), its transfer verdicts, where it loses half its score under
  perturbation (``robustness.half_score``) and its claims (``claims.claims_table``) confirmed / contradicted.
- ``summary_bullets``: the summary's ranking and margin bullets, one bullet per kind whatever the number of
  labels, so the summary stays short.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from irlbench.report import robustness, stats
from irlbench.report.claim_verdicts import CONFIRMED, CONTRADICTED
from irlbench.report.collect import REFERENCE_LABELS, learned_jobs
from irlbench.report.intervals import DRAWS, bootstrap_interval
from irlbench.report.variant import DEFAULTS, Variant

MAX_BULLETS = 12  # the summary: one bullet per kind of statement (summary.summary_lines), at most this many kinds
NO_TRANSFER = "no transfer job"
NO_ROBUSTNESS = "not run"
COLUMNS = [
    "env",
    "variant_set",
    "rank",
    "method",
    "n_runs",
    "iqm_normalized_score",
    "ci_low",
    "ci_high",
    "success_rate",
    "success_ci_low",
    "success_ci_high",
    "next_method",
    "next_n_runs",
    "p_over_next",
    "p_over_next_ci_low",
    "p_over_next_ci_high",
    "transfer",
    "robustness",
    "claims_confirmed",
    "claims_contradicted",
]


def _ranked(aggregate: pd.DataFrame, env: str, labels) -> pd.DataFrame:
    rows = aggregate[(aggregate["env"] == env) & aggregate["method"].isin(list(labels))]
    return rows.sort_values(["iqm_normalized_score", "method"], ascending=[False, True])


def headline_labels(ok: pd.DataFrame, aggregate: pd.DataFrame) -> dict[str, list[str]]:
    """env -> the learned-reward labels of the defaults set (best IQM first), then the references, of those with an
    IQM in ``aggregate``; an env without any is left out."""
    labels = {}
    for env, rows in ok.groupby("env", sort=True):
        defaults = learned_jobs(rows)
        defaults = defaults[defaults["variant"].map(lambda variant: variant.is_default).astype(bool)]["method"].unique()
        scored = set(aggregate.loc[aggregate["env"] == env, "method"])  # labels with a normalized score
        references = [r for r in REFERENCE_LABELS if r in scored]
        if len(_ranked(aggregate, env, defaults)) or references:
            labels[env] = _ranked(aggregate, env, defaults)["method"].tolist() + references
    return labels


def success_intervals(ok: pd.DataFrame, reps: int = DRAWS) -> pd.DataFrame:
    """Per env and label with a success rate: the mean final success rate over its runs with a 95% CI
    (``intervals``, the bootstrap of every other interval of the report)."""
    rows = []
    for (env, method), cell in ok.groupby(["env", "method"], sort=True):
        values = cell["final_success_rate"].dropna().to_numpy(np.float64)
        if not len(values):
            continue
        interval = bootstrap_interval([values], lambda strata: strata[0].mean(axis=1), reps)
        rows.append(
            {
                "env": env,
                "method": method,
                "success_rate": interval.point,
                "ci_low": interval.low,
                "ci_high": interval.high,
            }
        )
    return pd.DataFrame(rows, columns=["env", "method", "success_rate", "ci_low", "ci_high"])


def transfer_text(transfer_table: pd.DataFrame, env: str, source: Variant, variants: dict[str, Variant]) -> str:
    """The verdicts of ``transfer[<source>]`` on ``env``, in its own env and in each changed one (``variants``:
    label -> Variant of the transfer jobs)."""
    rows = transfer_table[transfer_table["env"] == env]
    parts = []
    for row in rows.itertuples():
        variant = variants[row.method]
        if (variant.env_base or variant) == Variant(variant.method, source=source):
            parts.append(f"{variant.env_options_text if variant.env_base else 'same env'}: {row.verdict}")
    return "; ".join(parts) or NO_TRANSFER


def robustness_text(robustness_table: pd.DataFrame, env: str, label: str) -> str:
    """Where ``label`` loses half its nominal score on ``env`` (``robustness.half_score``)."""
    rows = robustness_table[(robustness_table["env"] == env) & (robustness_table["method"] == label)]
    result = robustness.half_score(rows) if len(rows) else None
    if result is None:
        return NO_ROBUSTNESS
    if result.no_statement:
        return f"no statement ({result.no_statement})"
    return f"loses half at {', '.join(result.lost)}" if result.lost else "keeps more than half at every level"


def _claim_counts(claims_table: pd.DataFrame, env: str, label: str) -> tuple[float, float]:
    """(confirmed, contradicted) among the claims whose subject is ``label``; NaN where ``env`` has no claims."""
    rows = claims_table[claims_table["env"] == env]
    if rows.empty:
        return np.nan, np.nan
    verdicts = rows.loc[rows["subject"] == label, "verdict"]
    return int((verdicts == CONFIRMED).sum()), int((verdicts == CONTRADICTED).sum())


def _set_order(name: str) -> tuple:
    return name != DEFAULTS, name


def headline_table(
    ok: pd.DataFrame,
    aggregate: pd.DataFrame,
    transfer_table: pd.DataFrame,
    robustness_table: pd.DataFrame,
    claims_table: pd.DataFrame,
    variants: dict[str, Variant],
    reps: int = DRAWS,
) -> pd.DataFrame:
    """The headline table (module docstring), columns ``COLUMNS``: per env, variant sets defaults first, rank 1
    the best IQM of its set; the last of a set has no next-ranked label (NaN). ``variants``: label -> Variant of
    every label of the tables (``tables.Tables.variants``)."""
    success = success_intervals(ok, reps).set_index(["env", "method"])
    rows = []
    for env, env_jobs in learned_jobs(ok).groupby("env", sort=True):
        matrices = stats.score_matrices(ok[ok["env"] == env], [env])
        sets: dict[tuple, list[Variant]] = {}
        for variant in sorted(set(env_jobs["variant"]), key=lambda v: v.label):
            sets.setdefault(variant.variant_set, []).append(variant)
        for members in sorted(sets.values(), key=lambda members: _set_order(members[0].set_name)):
            name = members[0].set_name
            ranked = _ranked(aggregate, env, [v.label for v in members]).reset_index(drop=True)
            for rank, row in ranked.iterrows():
                after = ranked.iloc[rank + 1] if rank + 1 < len(ranked) else None
                p = (
                    stats.pair_improvement(matrices[row.method], matrices[after.method], reps)
                    if after is not None
                    else None
                )
                rate = success.loc[(env, row.method)] if (env, row.method) in success.index else None
                confirmed, contradicted = _claim_counts(claims_table, env, row.method)
                rows.append(
                    {
                        "env": env,
                        "variant_set": name,
                        "rank": rank + 1,
                        "method": row.method,
                        "n_runs": row.n_runs,
                        "iqm_normalized_score": row.iqm_normalized_score,
                        "ci_low": row.ci_low,
                        "ci_high": row.ci_high,
                        "success_rate": np.nan if rate is None else rate.success_rate,
                        "success_ci_low": np.nan if rate is None else rate.ci_low,
                        "success_ci_high": np.nan if rate is None else rate.ci_high,
                        "next_method": None if after is None else after.method,
                        "next_n_runs": np.nan if after is None else after.n_runs,
                        "p_over_next": np.nan if p is None else p.point,
                        "p_over_next_ci_low": np.nan if p is None else p.low,
                        "p_over_next_ci_high": np.nan if p is None else p.high,
                        "transfer": transfer_text(transfer_table, env, variants[row.method], variants),
                        "robustness": robustness_text(robustness_table, env, row.method),
                        "claims_confirmed": confirmed,
                        "claims_contradicted": contradicted,
                    }
                )
    return pd.DataFrame(rows, columns=COLUMNS)


def _interval(point, low, high) -> str:
    return "n/a" if pd.isna(point) else f"{point:.2f} [{low:.2f}, {high:.2f}]"


def _versus_next(row) -> str:
    """The "vs. next-ranked" cell: P(row > next) with its CI, or no verdict where either side has fewer than
    ``stats.MIN_RUNS`` runs (the summary's and the claims' rule; headline.csv keeps the number)."""
    if pd.isna(row.next_method):
        return "lowest of its set"
    if min(row.n_runs, row.next_n_runs) < stats.MIN_RUNS:
        return f"no verdict vs {row.next_method} (fewer than {stats.MIN_RUNS} runs on a side)"
    return f"P(> {row.next_method}) = {_interval(row.p_over_next, row.p_over_next_ci_low, row.p_over_next_ci_high)}"


def headline_view(table: pd.DataFrame) -> pd.DataFrame:
    """The headline table as report.md shows it."""
    claims = [
        "n/a" if pd.isna(a) else f"{int(a)} / {int(b)}"
        for a, b in zip(table["claims_confirmed"], table["claims_contradicted"])
    ]
    versus = [_versus_next(row) for row in table.itertuples()]
    view = pd.DataFrame(
        {
            "env": table["env"],
            "variant set": table["variant_set"],
            "method": [f"{rank}. {method}" for rank, method in zip(table["rank"], table["method"])],
            "n": table["n_runs"],
            "IQM norm. score [95% CI]": [
                _interval(*r) for r in zip(table["iqm_normalized_score"], table["ci_low"], table["ci_high"])
            ],
            "success": [
                _interval(*r) for r in zip(table["success_rate"], table["success_ci_low"], table["success_ci_high"])
            ],
            "vs. next-ranked": versus,
            "transfer": table["transfer"],
            "robustness": table["robustness"],
            "claims confirmed / contradicted": claims,
        }
    )
    return view.drop(columns="success") if table["success_rate"].isna().all() else view  # no env reports success


# -- summary bullets ---------------------------------------------------------------------------------------
def _decided(row) -> bool:
    return min(row.n_runs, row.n_runs_over) >= stats.MIN_RUNS


def summary_bullets(
    aggregate: pd.DataFrame, matrix: pd.DataFrame, labels: dict[str, list[str]], variants: dict[str, Variant]
) -> list[str]:
    """The ranking of the defaults set per env, the clear margins and the inconclusive pairs of ``matrix``
    (``stats.probability_of_improvement_matrix`` over ``labels``), and the labels not clearly above random:
    one bullet each, the envs joined inside it (``variants``: label -> Variant)."""
    ranking, clear, unclear, few = [], [], [], []
    for env in sorted(labels):
        rows = _ranked(aggregate, env, labels[env])
        shown = [f"{r.method} {_interval(r.iqm_normalized_score, r.ci_low, r.ci_high)}" for r in rows.itertuples()]
        learned = [text for text, label in zip(shown, rows["method"]) if not variants[label].is_reference]
        references = [text for text, label in zip(shown, rows["method"]) if variants[label].is_reference]
        ranking.append(
            f"on {env}: {', '.join(learned)}" + (f"; references {', '.join(references)}" if references else "")
        )
        pairs = matrix[(matrix["env"] == env) & (matrix["method"] != matrix["over"])]
        wins = [
            f"{r.method} > {r.over} ({r.probability_of_improvement:.2f})"
            for r in pairs.itertuples()
            if _decided(r) and r.ci_low > 0.5
        ]
        ties = [
            f"{r.method} vs {r.over}"
            for r in pairs.itertuples()
            if _decided(r) and r.ci_low <= 0.5 <= r.ci_high and r.method < r.over
        ]
        undecided = sorted(
            {f"{r.method} vs {r.over}" for r in pairs.itertuples() if not _decided(r) and r.method < r.over}
        )
        clear += [f"on {env}: {', '.join(wins)}"] if wins else []
        unclear += [f"on {env}: {', '.join(ties)}"] if ties else []
        few += [f"on {env}: {', '.join(undecided)}"] if undecided else []
    if not ranking:  # every job sets a result-changing option (e.g. one demos.path for the whole sweep)
        alone = (
            "No label runs at the defaults: every job sets a result-changing option, so the headline table ranks "
            "each variant set on its own."
        )
        return [alone, *_random_level(aggregate, variants)]
    lead = "Ranking at the defaults (IQM normalized score [95% CI], best first; the headline table ranks every set)"
    bullets = [f"{lead} {'; '.join(ranking)}."]
    if clear:
        bullets.append(f"Clearly better (P(row > column) CI above 0.5, the matrix figure) {'; '.join(clear)}.")
    else:
        bullets.append("No method of the defaults is clearly better than another (no P(improvement) CI above 0.5).")
    if unclear:
        bullets.append(f"Inconclusive (P(improvement) CI contains 0.5) {'; '.join(unclear)}.")
    if few:
        bullets.append(f"No verdict (fewer than {stats.MIN_RUNS} runs on a side) {'; '.join(few)}.")
    bullets += _random_level(aggregate, variants)
    return bullets


def _random_level(aggregate: pd.DataFrame, variants: dict[str, Variant]) -> list[str]:
    """Every label whose IQM CI does not clear the random policy, in one bullet (or that every label does)."""
    rows = aggregate[aggregate["n_runs"] >= stats.MIN_RUNS]
    below = rows[rows["ci_low"] <= 0]
    few = aggregate[aggregate["n_runs"] < stats.MIN_RUNS]
    parts = [f"{variants[r.method].named()} on {r.env}" for r in below.itertuples()]
    line = (
        f"Not clearly above random (IQM CI reaches 0 or below): {', '.join(parts)}."
        if parts
        else "Every label with enough runs is clearly above random (IQM CI lower bound > 0)."
    )
    if len(few):
        names = ", ".join(f"{variants[r.method].named()} on {r.env}" for r in few.itertuples())
        line += f" No verdict for {names}: fewer than {stats.MIN_RUNS} runs."
    return [line]
