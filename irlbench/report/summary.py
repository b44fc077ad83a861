"""The report's generated summary: one bullet per kind of statement, from the tables alone (no hand-written
claims)."""

from __future__ import annotations

import shlex

import pandas as pd

from irlbench.envs import ENVS
from irlbench.evaluation import PROTOCOL_VERSION
from irlbench.report import env_variants, headline, provenance, stats, transfer
from irlbench.report.collect import ok_jobs
from irlbench.report.tables import Tables
from irlbench.report.variant import Variant
from irlbench.summary import STATUSES


def _untrained_level(
    env: str, aggregate: pd.DataFrame, curve_table: pd.DataFrame, variants: dict[str, Variant]
) -> list[str]:
    """Where each learned-reward method ends against the untrained policy: the range of the score at step 0
    over the learned-reward methods' jobs, and the methods whose final IQM does not rise above its top
    (``variants``: label -> Variant)."""
    learning = curve_table["method"].map(lambda label: variants[label].is_learned).astype(bool)
    curves = curve_table[(curve_table["env"] == env) & learning].dropna(
        subset=["initial_score_min", "initial_score_max"]
    )
    if curves.empty:
        return []
    low, high = curves["initial_score_min"].min(), curves["initial_score_max"].max()
    rows = aggregate[(aggregate["env"] == env) & aggregate["method"].isin(curves["method"])]
    stuck = rows[rows["iqm_normalized_score"] <= high]["method"].tolist()
    line = (
        f"The untrained policy on {env} (the evaluation at step 0 of each learned-reward job) scores "
        f"{low:.2f} to {high:.2f}; "
    )
    if stuck:
        return [line + f"final IQM at or below {high:.2f}: {', '.join(variants[s].named() for s in stuck)}."]
    return [line + "every learned-reward method's final IQM is above it."]


def _recovery_summary(reward_recovery: pd.DataFrame, variants: dict[str, Variant]) -> list[str]:
    reference = reward_recovery["method"].map(lambda label: variants[label].is_reference).astype(bool)
    uniform = reward_recovery[(reward_recovery["state_set"] == "uniform") & ~reference].dropna(subset=["epic_mean"])
    lines = []
    for env, rows in uniform.groupby("env", sort=True):
        best = rows.sort_values("epic_mean").iloc[0]
        lines.append(
            f"Closest learned reward to the true one on {env} (uniform states; references excluded): {best.method}, "
            f"EPIC {best.epic_mean:.3f}, Pearson {best.pearson_mean:.2f} (n={best.n})."
        )
    return lines


def _absent_capabilities(envs: list[str]) -> list[str]:
    """Per env that lacks an optional capability (``EnvInfo``), what the report shows instead, and why."""
    lines = []
    for env in envs:
        info, absent = ENVS[env], []
        if not info.has_success:
            absent.append(
                "no success signal (success rates n/a; TW-CIRL n/a: it labels trajectories by info['is_success'])"
            )
        if not info.has_state_reward:
            absent.append("no state reward (reward recovery n/a: nothing to compare the learned reward with)")
        elif not info.has_coverage:
            absent.append("no coverage states (reward recovery on demonstration and agent states only)")
        if not info.has_expert:
            absent.append("no scripted expert (expert level: the demonstrations' mean return)")
        if absent:
            lines.append(f"{env} has {'; '.join(absent)}.")
    return lines


PROTOCOL_CHANGES = {  # what each evaluation protocol version changed (irlbench.evaluation, docs/protocol.md)
    2: "fixed the evaluation episodes and put every method in one training loop",
    3: "gave each seed its own evaluation episodes and 50 final episodes, reference levels on the final ones",
}


def _data_warnings(jobs: pd.DataFrame) -> list[str]:
    lines = []
    runs = ok_jobs(jobs).groupby(["env", "method"]).size()
    few = runs[runs < stats.MIN_INTERVAL_RUNS]
    if len(few):
        cells = ", ".join(f"{method} on {env} (n={n})" for (env, method), n in few.items())
        lines.append(
            f"Warning: fewer than {stats.MIN_INTERVAL_RUNS} finished runs for {cells}; with so few runs the "
            "bootstrap intervals understate the uncertainty, and no verdict compares them."
        )
    if jobs["experiment"].nunique() > 1:
        pooled = ", ".join(sorted(jobs["experiment"].unique()))
        lines.append(f"Warning: jobs of several experiments are pooled ({pooled}).")
    for version, old in jobs[jobs["protocol_version"] < PROTOCOL_VERSION].groupby("protocol_version"):
        revisions = ", ".join(sorted({str(rev)[:7] for rev in old["git_revision"]}))
        changes = "; ".join(f"version {v} {PROTOCOL_CHANGES[v]}" for v in range(version + 1, PROTOCOL_VERSION + 1))
        lines.append(
            f"Warning: {len(old)} of {len(jobs)} jobs ran under evaluation protocol version {version} "
            f"(revisions {revisions}), older than this irlbench's {PROTOCOL_VERSION} ({changes}); their numbers "
            "are not comparable with later runs."
        )
    # the registry's name (``algorithm``), not the label: a variant's method file is its registry's
    keys = jobs[["git_revision", "env", "experiment", "algorithm"]].astype(str)
    job_keys = list(keys.itertuples(index=False, name=None))
    stale = provenance.stale_revisions(job_keys)
    if stale:
        shown = ", ".join(dict.fromkeys(rev[:7] for rev in stale))  # a revision once, dirty or not
        first = keys[keys["git_revision"] == stale[0]].iloc[0]
        paths = provenance.job_result_paths(first["env"], first["experiment"], first["algorithm"])
        lines.append(
            f"Warning: jobs of revisions {shown} ran on training and evaluation code or configs that have changed "
            f"since (e.g. `git diff {stale[0][:7]} -- {shlex.join(paths)}`): whether this irlbench gives "
            "their numbers is not checked; rerun the sweep to compare with it."
        )
    neutral = provenance.neutral_commits(job_keys)
    if neutral:
        declared = "; ".join(f"{c[:7]} ({provenance.RESULT_NEUTRAL_COMMITS[c]})" for c in neutral)
        lines.append(
            "Jobs whose training code differs from this checkout's only by commits declared result-neutral "
            f"(`irlbench.report.provenance.RESULT_NEUTRAL_COMMITS`) count as current: {declared}."
        )
    if jobs["protocol_version"].nunique() > 1:
        lines.append(
            "Jobs of several evaluation protocol versions: no statistic pools them; jobs older than the newest "
            "version here are labelled `<label> (protocol <version>)`."
        )
    ok = ok_jobs(jobs)
    duplicated = ok[ok.duplicated(["method", "env", "seed", "experiment"], keep=False)]
    if len(duplicated):  # counted twice in every statistic
        keys = sorted({f"{r.method}/{r.env}/seed {r.seed}" for r in duplicated.itertuples()})
        lines.append(f"Warning: the same method/env/seed finished in several job folders: {', '.join(keys)}.")
    return lines


def _one_bullet(lines: list[str]) -> list[str]:
    return [" ".join(lines)] if lines else []


def summary_lines(tables: Tables) -> list[str]:
    """The text summary, produced from the tables (no hand-written claims): one bullet per kind of statement,
    every env and label inside it, so there are never more than ``headline.MAX_BULLETS``."""
    jobs, problems, variants = tables.jobs, tables.problems, tables.variants
    counts = jobs["status"].value_counts()
    shown = [s for s in STATUSES if s != "interrupted" or counts.get(s, 0)]  # interrupted: only where some are
    lines = [f"{len(jobs)} jobs: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in shown) + "."]
    lines += headline.summary_bullets(tables.aggregate, tables.improvement_matrix, tables.headline_labels, variants)
    untrained = [
        line
        for env in sorted(tables.headline_labels)
        for line in _untrained_level(env, tables.aggregate, tables.curve_stats, variants)
    ]
    lines += _one_bullet(untrained)
    lines += _one_bullet(_recovery_summary(tables.reward_recovery, variants))
    lines += _one_bullet(_absent_capabilities(sorted(set(jobs["env"]))))
    lines += transfer.summary_lines(tables.transfer, variants)
    lines += _one_bullet(env_variants.summary_lines(tables.env_variants))
    if len(problems):
        shown = [f"{j.method} on {j.env}, seed {j.seed} ({j.status})" for j in problems.itertuples()]
        jobs_word = "job" if len(problems) == 1 else "jobs"
        lines.append(f"{len(problems)} {jobs_word} did not finish (errors in section 1): {', '.join(shown)}.")
    warnings = _data_warnings(jobs) + provenance.rerecorded_demonstrations(tables.records)
    return lines + _one_bullet([*warnings, provenance.provenance_line(tables.provenance)])
