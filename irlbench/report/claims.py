"""The paper's claims as rules: ``conf/claims/<env>.yaml`` holds each statement, quoted, the quantity
that checks it and what counts as confirmed or contradicted; this module computes every verdict.

A rule compares the learned-reward methods of one variant set (the labels that share a variant
suffix: the defaults ``texb, gail, ...``, the tuned ``texb[tuned/pendulum], ...``); references and
transfer jobs never compete. A statement about one method's own behaviour is comparative: it holds
only where that method shows it more than the others.

Rule kinds (``kind``):

- ``ranks`` (default): the subject's value of ``quantity`` among the compared methods, where
  ``more`` (``higher`` or ``lower``) says which way shows the statement more. Confirmed when the
  subject ranks at most ``confirmed.rank`` (default 1), its value clears ``confirmed.at_least`` (in
  the ``more`` direction) if given, and stays below its own ``confirmed.below_own`` quantity if given.
  Contradicted on any condition listed in ``contradicted``: ``ranks_last``; ``misses_at_least`` (the
  value does not clear ``confirmed.at_least``); ``beaten_beyond_spread`` (another method shows more by
  more than sqrt(s_subject^2 + s_other^2), the two methods' stds over seeds). Otherwise neither. The rank
  is 1 + the methods that show it strictly more; a tie confirms nothing (the rank must hold with ties
  counted against the subject) and contradicts nothing (``ranks_last``: strictly behind every other).
- ``matches``: the subject's final IQM interval against each compared method's: confirmed when it
  overlaps or lies above every one, contradicted when it lies below any one.
- ``all_within``: every compared method's value inside ``range``: confirmed when all are, contradicted
  when none is, else neither.
"""

from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from irlbench.algos.transfer import TRANSFER
from irlbench.errors import InputError
from irlbench.report.collect import REFERENCE_METHOD
from irlbench.report.curve_stats import EARLY_FRACTION, THRESHOLD, steps_text
from irlbench.report.stats import MIN_INTERVAL_RUNS, MIN_RUNS, TOO_FEW_RUNS, sample_std

CONFIRMED, CONTRADICTED, NEITHER = "confirmed", "contradicted", "neither"
KINDS = ("ranks", "matches", "all_within")
CONTRADICTIONS = ("ranks_last", "misses_at_least", "beaten_beyond_spread")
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


class ClaimsError(InputError):
    """A claims file that does not follow the schema (one line: the file, the claim, what is wrong)."""


@dataclass(frozen=True)
class Quantity:
    """A number per method computed from its jobs' curves (``curve_stats.per_job_curve_stats``)."""

    description: str
    column: str  # of the per-job curve statistics, or of the aggregate table for ``iqm``
    summary: str  # "mean" (with the std over seeds as spread), "median_reached", "std", "iqm"


QUANTITIES = {
    "early_score": Quantity(f"mean normalized score at {EARLY_FRACTION:.0%} of the budget", "early_score", "mean"),
    "early_dip": Quantity("mean early dip", "early_dip", "mean"),
    "late_drops": Quantity("mean late drops", "late_drops", "mean"),
    "largest_fall": Quantity("mean largest fall below an earlier peak", "largest_fall", "mean"),
    "final_below_peak": Quantity("mean final distance below the peak", "final_below_peak", "mean"),
    "initial_reward_per_step": Quantity(
        "mean true reward per step, first evaluation", "initial_reward_per_step", "mean"
    ),
    "final_reward_per_step": Quantity("mean true reward per step, last evaluation", "final_reward_per_step", "mean"),
    "steps_to_threshold": Quantity(
        f"median env steps to a score of {THRESHOLD:g} (never: infinite)", "steps_to_threshold", "median_reached"
    ),
    "final_score_std": Quantity("std of the final normalized score over seeds", "final_score", "std"),
    "final_iqm": Quantity("IQM final normalized score, 95% CI", "iqm_normalized_score", "iqm"),
}


@dataclass(frozen=True)
class Rule:
    """One statement of the paper and how it is checked (module docstring)."""

    id: str
    figure: str
    quote: str
    quantity: str
    subject: str | None = None  # the method the statement is about; None for ``all_within``
    kind: str = "ranks"
    more: str = "higher"
    methods: list[str] | None = None  # compared methods (method names); None: every learned-reward method
    rank: int = 1
    at_least: float | None = None
    below_own: str | None = None
    contradicted: list[str] = field(default_factory=list)
    range: tuple[float, float] | None = None


@dataclass(frozen=True)
class Value:
    value: float
    spread: float = math.nan  # std over seeds of the per-job values (``mean`` quantities)
    ci_low: float = math.nan
    ci_high: float = math.nan
    reached: tuple[int, int] | None = None  # (jobs that reached the threshold, jobs): ``median_reached``


# -- the rules file ------------------------------------------------------------------------------------
def _rule(data: object, where: str) -> Rule:
    if not isinstance(data, dict):
        raise ClaimsError(f"{where}: a claim is a mapping (got {type(data).__name__})")
    known = {"id", "figure", "quote", "quantity", "subject", "kind", "more", "methods", "confirmed", "contradicted"}
    known |= {"range"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ClaimsError(f"{where}: unknown keys {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    missing = [k for k in ("id", "figure", "quote", "quantity") if not data.get(k)]
    if missing:
        raise ClaimsError(f"{where}: missing {', '.join(missing)}")
    where = f"{where} ({data['id']})"
    kind = data.get("kind", "ranks")
    if kind not in KINDS:
        raise ClaimsError(f"{where}: kind {kind!r} is none of {', '.join(KINDS)}")
    if data["quantity"] not in QUANTITIES:
        raise ClaimsError(f"{where}: unknown quantity {data['quantity']!r} (known: {', '.join(QUANTITIES)})")
    if (kind == "matches") != (data["quantity"] == "final_iqm"):
        raise ClaimsError(f"{where}: kind matches goes with quantity final_iqm, and only it")
    if kind != "all_within" and not data.get("subject"):
        raise ClaimsError(f"{where}: kind {kind} needs a subject (the method the statement is about)")
    if data.get("more", "higher") not in ("higher", "lower"):
        raise ClaimsError(f"{where}: more must be higher or lower (got {data['more']!r})")
    confirmed = data.get("confirmed") or {}
    if not isinstance(confirmed, dict) or set(confirmed) - {"rank", "at_least", "below_own"}:
        raise ClaimsError(f"{where}: confirmed takes rank, at_least, below_own (got {confirmed!r})")
    if confirmed.get("below_own") is not None and confirmed["below_own"] not in QUANTITIES:
        raise ClaimsError(f"{where}: confirmed.below_own: unknown quantity {confirmed['below_own']!r}")
    contradicted = data.get("contradicted") or []
    bad = [c for c in contradicted if c not in CONTRADICTIONS]
    if bad:
        raise ClaimsError(
            f"{where}: contradicted: unknown {', '.join(map(str, bad))} (known: {', '.join(CONTRADICTIONS)})"
        )
    if "misses_at_least" in contradicted and confirmed.get("at_least") is None:
        raise ClaimsError(f"{where}: contradicted misses_at_least needs confirmed.at_least")
    window = data.get("range")
    if kind == "all_within" and (not isinstance(window, list) or len(window) != 2 or window[0] > window[1]):
        raise ClaimsError(f"{where}: kind all_within needs range: [low, high] (got {window!r})")
    return Rule(
        id=str(data["id"]),
        figure=str(data["figure"]),
        quote=" ".join(str(data["quote"]).split()),
        quantity=data["quantity"],
        subject=data.get("subject"),
        kind=kind,
        more=data.get("more", "higher"),
        methods=data.get("methods"),
        rank=int(confirmed.get("rank", 1)),
        at_least=confirmed.get("at_least"),
        below_own=confirmed.get("below_own"),
        contradicted=list(contradicted),
        range=tuple(window) if window else None,
    )


def load_rules(path: Path) -> list[Rule]:
    """The rules of one claims file, validated; ``ClaimsError`` (one line) where it breaks the schema."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as exc:
        raise ClaimsError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list):
        raise ClaimsError(f"{path}: a claims file is a mapping with a list under 'claims'")
    rules = [_rule(claim, f"{path}: claim {i + 1}") for i, claim in enumerate(data["claims"])]
    ids = [r.id for r in rules]
    duplicated = sorted({i for i in ids if ids.count(i) > 1})
    if duplicated:
        raise ClaimsError(f"{path}: claim ids used twice: {', '.join(duplicated)}")
    return rules


def claims_dir() -> Path:
    from irlbench.run import config_dir

    return Path(config_dir()) / "claims"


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


# -- values and verdicts -----------------------------------------------------------------------------------
def method_values(quantity: str, per_job: pd.DataFrame, aggregate: pd.DataFrame) -> dict[str, Value]:
    """label -> its value of ``quantity`` (``per_job``: one env's per-job curve statistics; ``aggregate``:
    that env's rows of the aggregate table)."""
    spec = QUANTITIES[quantity]
    if spec.summary == "iqm":
        return {
            r.method: Value(r.iqm_normalized_score, ci_low=r.ci_low, ci_high=r.ci_high) for r in aggregate.itertuples()
        }
    values = {}
    for label, rows in per_job.groupby("method", sort=True):
        column = rows[spec.column].to_numpy(np.float64)
        if spec.summary == "mean":
            values[label] = Value(float(np.mean(column)), spread=sample_std(column))
        elif spec.summary == "std":
            values[label] = Value(sample_std(column))
        else:  # median over every job, one that never reached it infinite (as curve_stats.curve_statistics)
            values[label] = Value(float(np.median(column)), reached=(int(np.isfinite(column).sum()), len(column)))
    return values


def _fmt(value: Value) -> str:
    if value.reached is not None:
        return steps_text(value.value, *value.reached)
    if not math.isnan(value.ci_low):
        return f"{value.value:.2f} [{value.ci_low:.2f}, {value.ci_high:.2f}]"
    return f"{value.value:,.0f}" if abs(value.value) >= 1000 else f"{value.value:.3g}"


def _shows_more(rule: Rule, a: float, b: float) -> bool:
    return a > b if rule.more == "higher" else a < b


def _ranks(rule: Rule, subject: str, values: dict[str, Value], own: dict[str, Value]) -> tuple[str, str]:
    """Rank = 1 + the methods that show it strictly more; a tie is a tie both ways: it neither confirms (the
    subject must hold its rank with every tie counted against it) nor makes it last (strictly behind all)."""
    mine = values[subject]
    ranking = sorted(values, key=lambda m: values[m].value, reverse=rule.more == "higher")
    others = [m for m in ranking if m != subject]
    ahead = [m for m in others if _shows_more(rule, values[m].value, mine.value)]
    tied = [m for m in others if m not in ahead and not _shows_more(rule, mine.value, values[m].value)]
    rank = 1 + len(ahead)
    clears = rule.at_least is None or not _shows_more(rule, rule.at_least, mine.value)
    below_own = rule.below_own is None or mine.value < own[subject].value
    ties = f", tied with {', '.join(tied)}" if tied else ""
    where = f"{subject} ranks {rank} of {len(values)}{ties} ({rule.more} shows it more)"
    holds_rank = rank + len(tied) <= rule.rank
    if holds_rank and clears and below_own:
        return CONFIRMED, where
    reasons = []
    if "ranks_last" in rule.contradicted and len(ahead) == len(others):
        reasons.append("it ranks last")
    if "misses_at_least" in rule.contradicted and not clears:
        reasons.append(f"its value misses {rule.at_least:g}")
    if "beaten_beyond_spread" in rule.contradicted:
        beyond = [
            m
            for m in ranking
            if m != subject
            and _shows_more(rule, values[m].value, mine.value)
            and abs(values[m].value - mine.value) > math.hypot(mine.spread, values[m].spread)
        ]
        if beyond:
            reasons.append(f"{', '.join(beyond)} beyond the two stds over seeds")
    if reasons:
        return CONTRADICTED, f"{where}; {'; '.join(reasons)}"
    unmet = [None if holds_rank else f"rank <= {rule.rank}" + (" without a tie" if rank <= rule.rank else "")]
    unmet += [f"at least {rule.at_least:g}" if not clears else None]
    unmet += [f"below its own {rule.below_own} ({_fmt(own[subject])})" if not below_own else None]
    return NEITHER, f"{where}; not met: {', '.join(u for u in unmet if u)}"


def _matches(subject: str, values: dict[str, Value]) -> tuple[str, str]:
    mine = values[subject]
    below = [m for m in values if m != subject and mine.ci_high < values[m].ci_low]
    if below:
        return CONTRADICTED, f"{subject}'s CI lies below that of {', '.join(below)}"
    return CONFIRMED, f"{subject}'s CI overlaps or lies above every other's"


def _all_within(rule: Rule, values: dict[str, Value]) -> tuple[str, str]:
    low, high = rule.range
    inside = [m for m, v in values.items() if low <= v.value <= high]
    where = f"{len(inside)} of {len(values)} inside [{low:g}, {high:g}]"
    return (CONFIRMED if len(inside) == len(values) else CONTRADICTED if not inside else NEITHER), where


def verdict(rule: Rule, values: dict[str, Value], own: dict[str, Value] | None = None) -> tuple[str, str]:
    """(verdict, reason) of ``rule`` on ``values`` (label -> Value of the compared methods, the subject among
    them); ``own``: the subject's values of ``rule.below_own``."""
    if rule.kind == "all_within":
        return _all_within(rule, values)
    if rule.kind == "matches":
        return _matches(rule.subject, values)
    return _ranks(rule, rule.subject, values, own or {})


# -- every claim of every env and variant set of a report --------------------------------------------------
def variant_sets(jobs: pd.DataFrame) -> dict[str, dict[str, str]]:
    """variant suffix -> {method name: label} over rows of the jobs table: ``texb[tuned/pendulum]`` is
    ``texb`` in the set ``[tuned/pendulum]``; the defaults have the suffix ""."""
    sets: dict[str, dict[str, str]] = {}
    for label, algorithm in sorted(set(zip(jobs["method"], jobs["algorithm"]))):
        sets.setdefault(label[len(algorithm) :], {})[algorithm] = label
    return sets


def _learned(ok: pd.DataFrame) -> pd.DataFrame:
    """The learned-reward methods' jobs: references and transfer jobs never compete."""
    return ok[~ok["algorithm"].isin((REFERENCE_METHOD, TRANSFER))]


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


def claims_table(ok: pd.DataFrame, per_job: pd.DataFrame, aggregate: pd.DataFrame, folder: Path) -> pd.DataFrame:
    """Every rule of ``folder/<env>.yaml`` for every env of ``ok`` that has one, on every variant set that
    holds the rule's subject and at least one other compared method; columns ``COLUMNS``.

    The verdict is "too few runs" where a compared method has fewer than ``stats.MIN_RUNS`` finished jobs
    (``stats.MIN_INTERVAL_RUNS`` for ``matches``, which compares intervals). ``rules_predate_jobs``: whether
    every judged job (the compared methods' jobs; ``ok``'s ``git_revision``, "unknown" where it has none)
    descends from the rules file's commit (``rules_predate_jobs``)."""
    rows = []
    for env, path, revision in rules_files(list(ok["env"].unique()), folder):
        learned = _learned(ok[ok["env"] == env])
        runs = learned["method"].value_counts()
        for suffix, labels in variant_sets(learned).items():
            for rule in load_rules(path):
                names = [m for m in (rule.methods or labels) if m in labels]
                if (rule.subject is not None and rule.subject not in names) or len(names) < 2:
                    continue
                compared = [labels[m] for m in names]
                env_jobs = per_job[(per_job["env"] == env) & per_job["method"].isin(compared)]
                env_aggregate = aggregate[(aggregate["env"] == env) & aggregate["method"].isin(compared)]
                values = method_values(rule.quantity, env_jobs, env_aggregate)
                if len(values) < 2 or (rule.subject is not None and labels[rule.subject] not in values):
                    continue
                own = method_values(rule.below_own, env_jobs, env_aggregate) if rule.below_own else None
                subject = labels.get(rule.subject) if rule.subject else None
                named_rule = rule if subject is None else replace(rule, subject=subject)
                needed = MIN_INTERVAL_RUNS if rule.kind == "matches" else MIN_RUNS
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
                        "variant_set": suffix or "defaults",
                        "claim": rule.id,
                        "figure": rule.figure,
                        "quote": rule.quote,
                        "quantity": QUANTITIES[rule.quantity].description,
                        "subject": subject or "all",
                        "values": ", ".join(f"{m} {_fmt(values[m])}" for m in compared if m in values),
                        "verdict": outcome,
                        "reason": reason,
                        "rules_revision": revision,
                        "rules_predate_jobs": rules_predate_jobs(path, revision, revisions),
                    }
                )
    return pd.DataFrame(rows, columns=COLUMNS)
