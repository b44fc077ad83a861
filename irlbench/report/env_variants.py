"""Training in a changed env against the nominal one: does a method keep its rank when it learns under noise or
a dynamics shift?

A *variant set* is every learned-reward label trained with the same env options of its own
(``texb[env.kwargs.obs_noise_std=0.1]``, ``variant.Variant.env_base``) whose base label (``texb``) is in the
input too; references and transfer jobs are left out. For each member, on the seeds it shares with its base,
the IQM normalized score with its 95% CI (the bootstrap of section 5) in the changed env and at the base's
nominal settings, and the method's rank among the set's members in each (1 = highest IQM; a tie shares the
better rank).

Rules, fixed before the first training-under-noise job ran: *the ranking holds* in an env when every member
keeps its rank, else the moves are listed; per member, *below* / *above nominal* when the two CIs do not
overlap, else *like nominal*; *too few runs* with fewer than ``stats.MIN_INTERVAL_RUNS`` shared seeds. A set needs two
members, or a rank says nothing.
"""

from __future__ import annotations

import pandas as pd

from irlbench.report import stats
from irlbench.report.collect import variants_of
from irlbench.report.variant import Variant, settings_text

COLUMNS = [
    "env",
    "env_options",
    "method",
    "seeds",
    "n_runs",
    "iqm_normalized_score",
    "ci_low",
    "ci_high",
    "rank",
    "nominal_iqm_normalized_score",
    "nominal_ci_low",
    "nominal_ci_high",
    "nominal_rank",
    "versus_nominal",
]
MIN_MEMBERS = 2


def _variant_sets(variants: dict[str, Variant]) -> dict[str, dict[str, str]]:
    """env options (as labels show them) -> {variant label: base label}, for learned-reward labels trained
    directly (``variants``: label -> Variant)."""
    learned = {variant for variant in variants.values() if variant.is_learned}
    sets: dict[tuple, dict[str, str]] = {}
    for variant in sorted(learned, key=lambda v: v.label):
        if variant.env_base in learned:
            sets.setdefault(variant.env_options, {})[variant.label] = variant.env_base.label
    return {settings_text(options): members for options, members in sets.items() if len(members) >= MIN_MEMBERS}


def versus_nominal(row) -> str:
    if row.n_runs < stats.MIN_INTERVAL_RUNS:
        return f"{stats.TOO_FEW_RUNS} (fewer than {stats.MIN_INTERVAL_RUNS} shared seeds)"
    side = stats.interval_side(row.ci_low, row.ci_high, row.nominal_ci_low, row.nominal_ci_high)
    return "like nominal (CIs overlap)" if side is None else f"{side} nominal"


def _iqm_by_label(jobs: pd.DataFrame, reps: int) -> pd.DataFrame:
    return stats.aggregate_iqm(jobs, reps).set_index("method")[["n_runs", "iqm_normalized_score", "ci_low", "ci_high"]]


def variant_table(ok: pd.DataFrame, reps: int = stats.DRAWS) -> pd.DataFrame:
    """Per env, variant set and member: scores and ranks in the changed env and nominal (module docstring)."""
    rows = []
    for env, env_jobs in ok.groupby("env", sort=True):
        for options, members in _variant_sets(variants_of(env_jobs)).items():
            changed, nominal, seeds = [], [], {}
            for label, base in members.items():
                shared = set(env_jobs.loc[env_jobs["method"] == label, "seed"]) & set(
                    env_jobs.loc[env_jobs["method"] == base, "seed"]
                )
                seeds[label] = sorted(shared)
                on_shared = env_jobs["seed"].isin(shared)
                changed.append(env_jobs[on_shared & (env_jobs["method"] == label)])
                # labelled as the variant, so the two tables line up member by member
                nominal.append(env_jobs[on_shared & (env_jobs["method"] == base)].assign(method=label))
            scores = _iqm_by_label(pd.concat(changed), reps)
            nominal_scores = _iqm_by_label(pd.concat(nominal), reps).drop(columns="n_runs").add_prefix("nominal_")
            table = scores.join(nominal_scores, how="inner")
            for rank, score in (("rank", "iqm_normalized_score"), ("nominal_rank", "nominal_iqm_normalized_score")):
                table[rank] = table[score].rank(ascending=False, method="min").astype(int)
            for label, row in table.iterrows():
                rows.append(
                    {
                        **row.to_dict(),
                        "env": env,
                        "env_options": options,
                        "method": members[label],
                        "seeds": ", ".join(str(s) for s in seeds[label]),
                    }
                )
    table = pd.DataFrame(rows, columns=COLUMNS)
    table["versus_nominal"] = [versus_nominal(r) for r in table.itertuples()]
    return table.astype({"n_runs": int, "rank": int, "nominal_rank": int})


def _ordering(rows: pd.DataFrame, score: str) -> str:
    ordered = rows.sort_values([score, "method"], ascending=[False, True])
    return " > ".join(f"{r.method} ({getattr(r, score):.2f})" for r in ordered.itertuples())


def summary_lines(table: pd.DataFrame) -> list[str]:
    """One sentence per env and variant set: the two rankings and whether the ranking holds."""
    lines = []
    for (env, options), rows in table.groupby(["env", "env_options"], sort=True):
        moves = [f"{r.method} {r.nominal_rank} -> {r.rank}" for r in rows.itertuples() if r.rank != r.nominal_rank]
        verdict = "the ranking holds" if not moves else f"the ranking changes ({', '.join(moves)})"
        shifted = [f"{r.method} {r.versus_nominal.split(' (')[0]}" for r in rows.itertuples()]
        seeds = sorted({s for text in rows["seeds"] for s in text.split(", ") if s}, key=int)
        lines.append(
            f"Trained with {options} on {env} (seeds {', '.join(seeds)}), the learned rewards rank "
            f"{_ordering(rows, 'iqm_normalized_score')}; nominal on the same seeds, "
            f"{_ordering(rows, 'nominal_iqm_normalized_score')}: {verdict}; against nominal: {', '.join(shifted)}."
        )
    return lines
