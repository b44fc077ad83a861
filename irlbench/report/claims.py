"""The paper's claims judged on a report's jobs: every rule of ``conf/claims/<env>.yaml`` (``claim_rules``, whose
docstring holds the schema) on every variant set of the env (``claims_table``).

A rule compares the learned-reward methods of one variant set (the labels that share a variant
suffix: the defaults ``texb, gail, ...``, the tuned ``texb[tuned/pendulum], ...``); references and
transfer jobs never compete.
"""

from __future__ import annotations

import subprocess
from dataclasses import replace
from functools import cache
from pathlib import Path

import pandas as pd

from irlbench.report.claim_quantities import QUANTITIES, method_values, quantity_values, value_text
from irlbench.report.claim_rules import INTERVAL_KINDS, NAMED_KINDS, Rule, load_rules
from irlbench.report.claim_verdicts import named_verdict, verdict
from irlbench.report.collect import VARIANT, learned_jobs
from irlbench.report.stats import MIN_INTERVAL_RUNS, MIN_RUNS, TOO_FEW_RUNS
from irlbench.report.variant import DEFAULTS

COLUMNS = [
    "env",
    "variant_set",
    "claim",
    "figure",
    "quote",
    "quantity",
    "subject",
    "values",
    "verdict",
    "reason",
    "rules_revision",
    "rules_predate_jobs",
]


def rules_revision(path: Path) -> str:
    """The last commit of the rules file, or "uncommitted" (changed since, untracked, or no git here)."""
    path = Path(path).resolve()

    def git(*args: str) -> str:
        proc = subprocess.run(["git", *args], cwd=path.parent, capture_output=True, text=True, check=False)
        return proc.stdout.strip() if proc.returncode == 0 else ""

    try:
        revision = git("log", "-1", "--format=%H", "--", path.name)
        dirty = git("status", "--porcelain", "--", path.name)
    except OSError:  # no git executable
        return "uncommitted"
    return revision if revision and not dirty else "uncommitted"


def variant_sets(jobs: pd.DataFrame) -> dict[str, dict[str, str]]:
    """variant set name (``Variant.set_name``) -> {method name: label} over rows of the jobs table, grouped by
    their variants' fields but the method: ``texb[tuned/pendulum]`` is ``texb`` in the set ``[tuned/pendulum]``."""
    sets: dict[tuple, dict[str, str]] = {}
    names = {}
    for variant in sorted(set(jobs[VARIANT]), key=lambda v: (v.label, v.method)):
        sets.setdefault(variant.variant_set, {})[variant.method] = variant.label
        names[variant.variant_set] = variant.set_name
    return {names[key]: members for key, members in sets.items()}


def rules_files(envs: list[str], folder: Path) -> list[tuple[str, Path, str]]:
    """(env, its rules file, that file's revision) for every env of ``envs`` with a file in ``folder``."""
    paths = [(env, Path(folder) / f"{env}.yaml") for env in sorted(envs)]
    return [(env, path, rules_revision(path)) for env, path in paths if path.is_file()]


def rules_predate_jobs(rules_file: Path, rules_commit: str, job_revisions) -> bool:
    """Whether every job's git revision (a "+dirty" suffix stripped) descends from ``rules_commit`` in the
    repository that holds ``rules_file``: the rules were fixed before the jobs ran. "unknown", "uncommitted"
    and a commit git does not know there (a shallow clone) count as not descending."""
    repository = Path(rules_file).resolve().parent
    return all(_descends(repository, rules_commit, str(r).removesuffix("+dirty")) for r in set(job_revisions))


@cache  # one git call per (rules commit, job revision): a report has hundreds of rows and a few revisions
def _descends(repository: Path, ancestor: str, revision: str) -> bool:
    if "uncommitted" in (ancestor, revision) or revision in ("unknown", ""):
        return False
    try:
        proc = subprocess.run(
            ["git", "merge-base", "--is-ancestor", ancestor, revision], cwd=repository, capture_output=True, check=False
        )
    except OSError:  # no git executable
        return False
    return proc.returncode == 0  # 1: not an ancestor; 128: a commit this repository does not know


def claims_table(
    ok: pd.DataFrame,
    per_job: pd.DataFrame,
    aggregate: pd.DataFrame,
    folder: Path,
    recovery: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Every rule of ``folder/<env>.yaml`` for every env of ``ok`` that has one, on every variant set that
    holds the rule's subject and at least one other compared method (named kinds: ``named_claims``); columns
    ``COLUMNS``. ``recovery``: the per-job reward-recovery table (``recovery.recovery_table``), which the
    recovery quantities need (without it their rules give no rows).

    The verdict is "too few runs" where a compared method has fewer than ``stats.MIN_RUNS`` finished jobs
    (``stats.MIN_INTERVAL_RUNS`` for ``matches``, which compares intervals). ``rules_predate_jobs``: whether
    every judged job (the compared methods' jobs; ``ok``'s ``git_revision``, "unknown" where it has none)
    descends from the rules file's commit (``rules_predate_jobs``); for a named kind, every learned-reward
    job of the env is taken as judged (conservative: one older job flags the row)."""
    rows = []
    for env, path, revision in rules_files(list(ok["env"].unique()), folder):
        learned = learned_jobs(ok[ok["env"] == env])
        runs = learned["method"].value_counts()
        for name, labels in variant_sets(learned).items():
            for rule in load_rules(path):
                if rule.kind in NAMED_KINDS:
                    continue
                names = [m for m in (rule.methods or labels) if m in labels]
                if (rule.subject is not None and rule.subject not in names) or len(names) < 2:
                    continue
                compared = [labels[m] for m in names]
                env_jobs = per_job[(per_job["env"] == env) & per_job["method"].isin(compared)]
                env_aggregate = aggregate[(aggregate["env"] == env) & aggregate["method"].isin(compared)]
                values = quantity_values(rule.quantity, env_jobs, env_aggregate, _rows_of(recovery, env, compared))
                if len(values) < 2 or (rule.subject is not None and labels[rule.subject] not in values):
                    continue
                own = method_values(rule.below_own, env_jobs, env_aggregate) if rule.below_own else None
                subject = labels.get(rule.subject) if rule.subject else None
                named_rule = rule if subject is None else replace(rule, subject=subject)
                needed = MIN_INTERVAL_RUNS if rule.kind in INTERVAL_KINDS else MIN_RUNS
                few = [f"{m} ({runs.get(m, 0)})" for m in compared if m in values and runs.get(m, 0) < needed]
                if few:
                    outcome, reason = TOO_FEW_RUNS, f"fewer than {needed} runs: {', '.join(few)}"
                else:
                    outcome, reason = verdict(named_rule, values, own)
                judged = learned[learned["method"].isin(compared)]
                revisions = judged.get("git_revision", ["unknown"])
                rows.append(
                    {
                        "env": env,
                        "variant_set": name,
                        "claim": rule.id,
                        "figure": rule.figure,
                        "quote": rule.quote,
                        "quantity": QUANTITIES[rule.quantity].description,
                        "subject": subject or "all",
                        "values": ", ".join(f"{m} {value_text(values[m])}" for m in compared if m in values),
                        "verdict": outcome,
                        "reason": reason,
                        "rules_revision": revision,
                        "rules_predate_jobs": rules_predate_jobs(path, revision, revisions),
                    }
                )
        named = named_claims(load_rules(path), env, learned, per_job, aggregate, recovery)
        predate = rules_predate_jobs(path, revision, learned.get("git_revision", ["unknown"]))
        rows += [{"env": env, **row, "rules_revision": revision, "rules_predate_jobs": predate} for row in named]
    return pd.DataFrame(rows, columns=COLUMNS)


def _rows_of(table: pd.DataFrame | None, env: str, labels: list[str] | None = None) -> pd.DataFrame | None:
    """``table``'s rows of ``env`` (and of ``labels``, if given); None for no table."""
    if table is None:
        return None
    rows = table[table["env"] == env]
    return rows if labels is None else rows[rows["method"].isin(labels)]


def _judged_labels(rule: Rule, set_name: str, labels: dict[str, str], present: set[str]) -> tuple[list, list] | None:
    """(subjects, against) of a named rule in the variant set ``set_name`` (``labels``: its method -> label), the
    labels without ok jobs left out of ``against``; None where the rule is not judged there (``claim_rules``)."""
    names = [rule.subject] if rule.subject else list(rule.subjects)
    if set_name != DEFAULTS and any("[" in name for name in [*names, *(rule.against or [])]):
        return None  # an exact label is judged with the bare labels, in the defaults set only

    def label(name: str) -> str | None:
        return name if "[" in name else labels.get(name)

    subjects = [label(name) for name in names]
    if not all(s in present for s in subjects):
        return None
    against = [a for a in map(label, rule.against or []) if a in present and a not in subjects]
    return (subjects, against) if against or rule.kind == "published" else None


def named_claims(
    rules: list[Rule],
    env: str,
    learned: pd.DataFrame,
    per_job: pd.DataFrame,
    aggregate: pd.DataFrame,
    recovery: pd.DataFrame | None = None,
) -> list[dict]:
    """The verdicts of the named kinds' rules on ``env``: ``learned``, its learned-reward jobs; the others, the
    per-job curve statistics, the aggregate table and the per-job reward recovery. Rows of ``COLUMNS`` but env
    and rules_revision, one per rule and variant set where the rule is judged."""
    sets = variant_sets(learned)
    sets.setdefault(DEFAULTS, {})  # the exact labels' set, judged even where no bare label ran
    runs = learned["method"].value_counts()
    rows = []
    for set_name, labels in sets.items():
        for rule in (r for r in rules if r.kind in NAMED_KINDS):
            judged = _judged_labels(rule, set_name, labels, set(runs.index))
            if judged is None:
                continue
            subjects, against = judged
            compared = [*subjects, *against]
            tables = [_rows_of(table, env, compared) for table in (per_job, aggregate, recovery, learned)]
            values = quantity_values(rule.quantity, *tables)
            against = [a for a in against if a in values]
            if not all(s in values for s in subjects) or (rule.kind != "published" and not against):
                continue
            outcome, reason, shown = named_verdict(rule, subjects, against, values, runs)
            rows.append(
                {
                    "variant_set": set_name,
                    "claim": rule.id,
                    "figure": rule.figure,
                    "quote": rule.quote,
                    "quantity": QUANTITIES[rule.quantity].description,
                    "subject": ", ".join(subjects),
                    "values": shown,
                    "verdict": outcome,
                    "reason": reason,
                }
            )
    return rows
