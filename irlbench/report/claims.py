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

Kinds that compare named labels (``NAMED_KINDS``), for statements across variant sets (TEXB on raw states
against EXBAL on task features) or about a label with an option (``gail[use_action=true]``). Their names
(``subject``, ``subjects``, ``against``) are labels: a bare name (``texb``) is that method's label in the
variant set judged, a name with a bracket (``exbal[features=raw]``) is that exact label. A rule that names
an exact label is judged once per env, in the defaults set (where bare names are the bare labels); one of
bare names only, in every variant set. A name without ok jobs leaves ``against``; a rule whose subject has
none, or with no ``against`` label left, gives no row. Under ``stats.MIN_RUNS`` runs of any judged label
the verdict is "too few runs" (under ``stats.MIN_INTERVAL_RUNS`` for the kinds that compare intervals,
``INTERVAL_KINDS``).

- ``competitive`` (quantity ``final_iqm``): the subject's final IQM interval against that of the best of
  ``against`` (the highest IQM): confirmed when the two overlap or the subject's lies above,
  contradicted when it lies below.
- ``outperforms`` (quantity ``final_iqm``): the subject's interval against each of ``against``: confirmed
  when it lies above every one, contradicted when it lies below any one, else neither (they overlap).
- ``exceeds`` (a quantity with a spread over seeds): every label of ``subjects`` against every label of
  ``against``: confirmed when each subject shows more (``more``) than each of them, contradicted when one
  of ``against`` shows more than a subject by more than sqrt(s_a^2 + s_b^2), the two stds over seeds,
  else neither.
- ``published`` (quantity ``final_return``): the subject's mean final return over seeds, with its 95 %
  Student-t interval, against a published mean (``published``: ``value``, ``spread`` (the published std
  over seeds), ``n`` (their seeds), ``source``, ``min_runs``): "agrees" when the published mean lies inside
  our interval widened on each side by ``spread``, "disagrees" when it lies outside, "too few runs" under
  ``min_runs`` runs of the subject.

Quantities (``QUANTITIES``) come from the per-job curve statistics, the aggregate table (``final_iqm``), the
per-job reward-recovery table (``reward_recovery_epic``, on the env's coverage states; an env without them
gives no value) or the jobs table (``final_return``).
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
from scipy import stats as scipy_stats

from irlbench.algos.transfer import TRANSFER
from irlbench.errors import InputError
from irlbench.report.collect import REFERENCE_METHOD
from irlbench.report.curve_stats import EARLY_FRACTION, THRESHOLD, steps_text
from irlbench.report.recovery import STATE_SETS
from irlbench.report.stats import MIN_INTERVAL_RUNS, MIN_RUNS, TOO_FEW_RUNS, interval_side, sample_std

CONFIRMED, CONTRADICTED, NEITHER = "confirmed", "contradicted", "neither"
AGREES, DISAGREES = "agrees", "disagrees"
NAMED_KINDS = ("competitive", "outperforms", "exceeds", "published")  # rules that name labels (module docstring)
INTERVAL_KINDS = ("matches", "competitive", "outperforms")  # the kinds of quantity final_iqm
KINDS = ("ranks", "matches", "all_within", *NAMED_KINDS)
COVERAGE = STATE_SETS[0]  # the env's uniform coverage states (recovery.py): the state space a landscape spans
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
    column: str  # of the per-job curve statistics, or (by summary) of the aggregate, recovery or jobs table
    summary: str  # "mean" (std over seeds as spread), "median_reached", "std", "iqm", "recovery", "return"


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
    "reward_recovery_epic": Quantity(
        "mean EPIC distance of the learned reward to the true one on the coverage states", "epic", "recovery"
    ),
    "final_return": Quantity("mean final true return over seeds, 95% t-interval", "final_return", "return"),
}
SPREAD_SUMMARIES = ("mean", "recovery")  # quantities with a std over seeds: the ones ``exceeds`` compares
OTHER_TABLES = ("recovery", "return")  # quantities from tables ``method_values`` does not read (``quantity_values``)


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
    subjects: list[str] | None = None  # ``exceeds``: the labels the statement is about
    against: list[str] | None = None  # named kinds: the labels the subject is compared with
    published: Published | None = None


@dataclass(frozen=True)
class Published:
    """A result someone else published, for kind ``published``."""

    value: float  # their mean
    spread: float  # their std over seeds
    n: int  # their seeds
    source: str  # where it is published, precisely enough to find the number
    min_runs: int  # our runs the check needs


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
    known |= {"range", "subjects", "against", "published"}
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
    if (kind in INTERVAL_KINDS) != (data["quantity"] == "final_iqm"):
        raise ClaimsError(f"{where}: quantity final_iqm goes with kinds {', '.join(INTERVAL_KINDS)}, and only they")
    if (kind == "published") != (data["quantity"] == "final_return"):
        raise ClaimsError(f"{where}: quantity final_return goes with kind published, and only it")
    if kind not in ("all_within", "exceeds") and not data.get("subject"):
        raise ClaimsError(f"{where}: kind {kind} needs a subject (the method the statement is about)")
    if data.get("more", "higher") not in ("higher", "lower"):
        raise ClaimsError(f"{where}: more must be higher or lower (got {data['more']!r})")
    confirmed = data.get("confirmed") or {}
    if not isinstance(confirmed, dict) or set(confirmed) - {"rank", "at_least", "below_own"}:
        raise ClaimsError(f"{where}: confirmed takes rank, at_least, below_own (got {confirmed!r})")
    if confirmed.get("below_own") is not None and confirmed["below_own"] not in QUANTITIES:
        raise ClaimsError(f"{where}: confirmed.below_own: unknown quantity {confirmed['below_own']!r}")
    if confirmed.get("below_own") in QUANTITIES and QUANTITIES[confirmed["below_own"]].summary in OTHER_TABLES:
        raise ClaimsError(f"{where}: confirmed.below_own takes a curve statistic or final_iqm")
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
    named = _named_fields(data, kind, where)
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
        **named,
    )


def _names(data: dict, key: str, where: str) -> list[str] | None:
    names = data.get(key)
    if names is None:
        return None
    if not isinstance(names, list) or not names or not all(isinstance(n, str) and n for n in names):
        raise ClaimsError(f"{where}: {key} is a list of labels (got {names!r})")
    return names


def _published(data: object, where: str) -> Published:
    fields = {"value", "spread", "n", "source", "min_runs"}
    if not isinstance(data, dict) or set(data) != fields:
        raise ClaimsError(f"{where}: kind published needs published: {{{', '.join(sorted(fields))}}} (got {data!r})")
    numbers = [data["value"], data["spread"]]
    counts = [data["n"], data["min_runs"]]
    if not all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in numbers):
        raise ClaimsError(f"{where}: published value and spread are numbers (got {numbers!r})")
    if data["spread"] < 0 or not all(isinstance(c, int) and not isinstance(c, bool) and c >= 2 for c in counts):
        raise ClaimsError(f"{where}: published spread is >= 0, n and min_runs whole numbers >= 2 (got {data!r})")
    if not isinstance(data["source"], str) or not data["source"].strip():
        raise ClaimsError(f"{where}: published source names where the number is published")
    source = " ".join(data["source"].split())
    return Published(float(data["value"]), float(data["spread"]), data["n"], source, data["min_runs"])


def _named_fields(data: dict, kind: str, where: str) -> dict:
    """The fields of the named kinds (``subjects``, ``against``, ``published``), each only where its kind takes it."""
    subjects, against = _names(data, "subjects", where), _names(data, "against", where)
    takes = {
        "subjects": kind == "exceeds",
        "against": kind in ("competitive", "outperforms", "exceeds"),
        "published": kind == "published",
    }
    for key, taken in takes.items():
        if taken != (data.get(key) is not None):
            raise ClaimsError(f"{where}: kind {kind} {'needs' if taken else 'takes no'} {key}")
    if kind == "exceeds" and data.get("subject"):
        raise ClaimsError(f"{where}: kind exceeds names its labels in subjects, not subject")
    if kind == "exceeds" and QUANTITIES[data["quantity"]].summary not in SPREAD_SUMMARIES:
        spread = [q for q, spec in QUANTITIES.items() if spec.summary in SPREAD_SUMMARIES]
        raise ClaimsError(f"{where}: kind exceeds needs a quantity with a spread over seeds ({', '.join(spread)})")
    if kind in NAMED_KINDS:
        refused = {"methods", "confirmed", "contradicted", "range"} | ({"more"} if kind != "exceeds" else set())
        if refused & set(data):
            raise ClaimsError(f"{where}: kind {kind} takes no {', '.join(sorted(refused & set(data)))}")
    if "subject" in data and not isinstance(data["subject"], str):
        raise ClaimsError(f"{where}: subject is one name (got {data['subject']!r})")
    names = [data.get("subject") or "", *(data.get("methods") or [])]
    if kind not in NAMED_KINDS and any("[" in str(name) for name in names):
        raise ClaimsError(
            f"{where}: kind {kind} compares the methods of one variant set; labels with a bracket go in kinds "
            f"{', '.join(NAMED_KINDS)}"
        )
    published = _published(data["published"], where) if kind == "published" else None
    return {"subjects": subjects, "against": against, "published": published}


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


def quantity_values(
    quantity: str,
    per_job: pd.DataFrame,
    aggregate: pd.DataFrame,
    recovery: pd.DataFrame | None = None,
    jobs: pd.DataFrame | None = None,
) -> dict[str, Value]:
    """label -> its value of ``quantity``, from the table the quantity comes from: ``method_values``' two, or
    ``recovery`` (per-job reward-recovery rows, ``recovery.recovery_table``) or ``jobs`` (ok rows of the jobs
    table); each one env's rows of the compared labels. A missing table gives no values."""
    summary = QUANTITIES[quantity].summary
    if summary == "recovery":
        return {} if recovery is None else recovery_values(recovery, QUANTITIES[quantity].column)
    if summary == "return":
        return {} if jobs is None else return_values(jobs)
    return method_values(quantity, per_job, aggregate)


def recovery_values(recovery: pd.DataFrame, metric: str) -> dict[str, Value]:
    """label -> mean and std over seeds of ``metric`` on the coverage states, over the jobs where it is defined
    (a constant reward has none); an env without coverage states has no such rows."""
    rows = recovery[recovery["state_set"] == COVERAGE].dropna(subset=[metric])
    return {
        label: Value(float(np.mean(group[metric])), spread=sample_std(group[metric]))
        for label, group in rows.groupby("method", sort=True)
    }


def mean_interval(values: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Student-t interval of the mean of ``values`` (NaN under two values): valid at a handful of seeds where a
    bootstrap's percentiles are too narrow."""
    n = len(values)
    if n < 2:
        return math.nan, math.nan
    half = scipy_stats.t.ppf(0.5 + level / 2, n - 1) * sample_std(values) / math.sqrt(n)
    mean = float(np.mean(values))
    return mean - half, mean + half


def return_values(jobs: pd.DataFrame) -> dict[str, Value]:
    """label -> mean final true return over its jobs, std over seeds as spread, 95% t-interval of the mean."""
    values = {}
    for label, rows in jobs.dropna(subset=["final_return"]).groupby("method", sort=True):
        returns = rows["final_return"].to_numpy(np.float64)
        low, high = mean_interval(returns)
        values[label] = Value(float(np.mean(returns)), spread=sample_std(returns), ci_low=low, ci_high=high)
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


def _competitive(subject: str, against: list[str], values: dict[str, Value]) -> tuple[str, str]:
    best = max(against, key=lambda m: values[m].value)
    mine, theirs = values[subject], values[best]
    side = interval_side(mine.ci_low, mine.ci_high, theirs.ci_low, theirs.ci_high)
    relation = "overlaps" if side is None else f"lies {side}"
    where = f"{subject}'s CI {relation} that of {best}, the best of {', '.join(against)}"
    return (CONTRADICTED if side == "below" else CONFIRMED), where


def _outperforms(subject: str, against: list[str], values: dict[str, Value]) -> tuple[str, str]:
    mine = values[subject]
    sides = {m: interval_side(mine.ci_low, mine.ci_high, values[m].ci_low, values[m].ci_high) for m in against}
    below = [m for m, side in sides.items() if side == "below"]
    overlapping = [m for m, side in sides.items() if side is None]
    if below:
        return CONTRADICTED, f"{subject}'s CI lies below that of {', '.join(below)}"
    if overlapping:
        return NEITHER, f"{subject}'s CI overlaps that of {', '.join(overlapping)}"
    return CONFIRMED, f"{subject}'s CI lies above that of {', '.join(against)}"


def _exceeds(rule: Rule, subjects: list[str], against: list[str], values: dict[str, Value]) -> tuple[str, str]:
    pairs = [(s, a) for s in subjects for a in against]
    behind = [(s, a) for s, a in pairs if not _shows_more(rule, values[s].value, values[a].value)]
    beyond = [
        (s, a)
        for s, a in behind
        if _shows_more(rule, values[a].value, values[s].value)
        and abs(values[a].value - values[s].value) > math.hypot(values[s].spread, values[a].spread)
    ]
    where = f"{rule.more} shows it more"
    if beyond:
        beaten = "; ".join(f"{a} above {s} beyond the two stds over seeds" for s, a in beyond)
        return CONTRADICTED, f"{where}; {beaten}"
    if behind:
        return NEITHER, f"{where}; not met: {', '.join(f'{s} more than {a}' for s, a in behind)}"
    return CONFIRMED, f"{where}; each of {', '.join(subjects)} more than {', '.join(against)}"


def _published_check(rule: Rule, subject: str, value: Value, runs: int) -> tuple[str, str]:
    published = rule.published
    if runs < published.min_runs:
        return TOO_FEW_RUNS, f"{runs} runs of {subject}; the check needs {published.min_runs}"
    low, high = value.ci_low - published.spread, value.ci_high + published.spread
    inside = low <= published.value <= high
    return (AGREES if inside else DISAGREES), (
        f"published {published.value:,.1f} {'inside' if inside else 'outside'} [{low:,.1f}, {high:,.1f}]: "
        f"our 95% CI widened on each side by their std {published.spread:g}"
    )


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
        learned = _learned(ok[ok["env"] == env])
        runs = learned["method"].value_counts()
        for suffix, labels in variant_sets(learned).items():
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


def _judged_labels(rule: Rule, suffix: str, labels: dict[str, str], present: set[str]) -> tuple[list, list] | None:
    """(subjects, against) of a named rule in the variant set ``suffix`` (``labels``: its method -> label), the
    labels without ok jobs left out of ``against``; None where the rule is not judged there (module docstring)."""
    names = [rule.subject] if rule.subject else list(rule.subjects)
    if suffix and any("[" in name for name in [*names, *(rule.against or [])]):
        return None  # an exact label is judged with the bare labels, in the defaults set only

    def label(name: str) -> str | None:
        return name if "[" in name else labels.get(name)

    subjects = [label(name) for name in names]
    if not all(s in present for s in subjects):
        return None
    against = [a for a in map(label, rule.against or []) if a in present and a not in subjects]
    return (subjects, against) if against or rule.kind == "published" else None


def _published_values(rule: Rule, subject: str, value: Value, runs: int) -> str:
    published = rule.published
    return (
        f"{subject} {value.value:,.1f} [{value.ci_low:,.1f}, {value.ci_high:,.1f}] (n={runs}); "
        f"published {published.value:,.1f} ± {published.spread:g} (n={published.n}; {published.source})"
    )


def _named_verdict(
    rule: Rule, subjects: list[str], against: list[str], values: dict[str, Value], runs: pd.Series
) -> tuple[str, str, str]:
    """(verdict, reason, the values as the table shows them) of a named rule on its judged labels."""
    if rule.kind == "published":
        subject = subjects[0]
        value, n = values[subject], int(runs[subject])
        return *_published_check(rule, subject, value, n), _published_values(rule, subject, value, n)
    shown = ", ".join(f"{m} {_fmt(values[m])}" for m in [*subjects, *against])
    needed = MIN_INTERVAL_RUNS if rule.kind in INTERVAL_KINDS else MIN_RUNS
    few = [m for m in [*subjects, *against] if runs[m] < needed]
    if few:
        return TOO_FEW_RUNS, f"fewer than {needed} runs: {', '.join(few)}", shown
    if rule.kind == "competitive":
        return *_competitive(subjects[0], against, values), shown
    if rule.kind == "outperforms":
        return *_outperforms(subjects[0], against, values), shown
    return *_exceeds(rule, subjects, against, values), shown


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
    sets.setdefault("", {})  # the exact labels' set, judged even where no bare label ran
    runs = learned["method"].value_counts()
    rows = []
    for suffix, labels in sets.items():
        for rule in (r for r in rules if r.kind in NAMED_KINDS):
            judged = _judged_labels(rule, suffix, labels, set(runs.index))
            if judged is None:
                continue
            subjects, against = judged
            compared = [*subjects, *against]
            tables = [_rows_of(table, env, compared) for table in (per_job, aggregate, recovery, learned)]
            values = quantity_values(rule.quantity, *tables)
            against = [a for a in against if a in values]
            if not all(s in values for s in subjects) or (rule.kind != "published" and not against):
                continue
            outcome, reason, shown = _named_verdict(rule, subjects, against, values, runs)
            rows.append(
                {
                    "variant_set": suffix or "defaults",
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
