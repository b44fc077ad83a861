"""The verdict of one rule (``claim_rules``) on its labels' values (``claim_quantities``), by the rule's kind."""

from __future__ import annotations

import math

import pandas as pd

from irlbench.report.claim_quantities import Value, value_text
from irlbench.report.claim_rules import INTERVAL_KINDS, Rule
from irlbench.report.stats import MIN_INTERVAL_RUNS, MIN_RUNS, TOO_FEW_RUNS, interval_side

CONFIRMED, CONTRADICTED, NEITHER = "confirmed", "contradicted", "neither"
AGREES, DISAGREES = "agrees", "disagrees"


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
    unmet += [f"below its own {rule.below_own} ({value_text(own[subject])})" if not below_own else None]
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


def _published_values(rule: Rule, subject: str, value: Value, runs: int) -> str:
    published = rule.published
    return (
        f"{subject} {value.value:,.1f} [{value.ci_low:,.1f}, {value.ci_high:,.1f}] (n={runs}); "
        f"published {published.value:,.1f} ± {published.spread:g} (n={published.n}; {published.source})"
    )


def named_verdict(
    rule: Rule, subjects: list[str], against: list[str], values: dict[str, Value], runs: pd.Series
) -> tuple[str, str, str]:
    """(verdict, reason, the values as the table shows them) of a named rule on its judged labels."""
    if rule.kind == "published":
        subject = subjects[0]
        value, n = values[subject], int(runs[subject])
        return *_published_check(rule, subject, value, n), _published_values(rule, subject, value, n)
    shown = ", ".join(f"{m} {value_text(values[m])}" for m in [*subjects, *against])
    needed = MIN_INTERVAL_RUNS if rule.kind in INTERVAL_KINDS else MIN_RUNS
    few = [m for m in [*subjects, *against] if runs[m] < needed]
    if few:
        return TOO_FEW_RUNS, f"fewer than {needed} runs: {', '.join(few)}", shown
    if rule.kind == "competitive":
        return *_competitive(subjects[0], against, values), shown
    if rule.kind == "outperforms":
        return *_outperforms(subjects[0], against, values), shown
    return *_exceeds(rule, subjects, against, values), shown
