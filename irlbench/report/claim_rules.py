"""The rules file of the paper's claims: ``conf/claims/<env>.yaml`` holds each statement, quoted, the quantity
that checks it (``claim_quantities``) and what counts as confirmed or contradicted (``claim_verdicts``); this
module reads and validates it (``load_rules``), and ``claims.claims_table`` judges every rule.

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

Quantities: ``claim_quantities.QUANTITIES``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from irlbench.errors import InputError
from irlbench.report.claim_quantities import OTHER_TABLES, QUANTITIES, SPREAD_SUMMARIES

NAMED_KINDS = ("competitive", "outperforms", "exceeds", "published")  # rules that name labels (module docstring)
INTERVAL_KINDS = ("matches", "competitive", "outperforms")  # the kinds of quantity final_iqm
KINDS = ("ranks", "matches", "all_within", *NAMED_KINDS)
CONTRADICTIONS = ("ranks_last", "misses_at_least", "beaten_beyond_spread")


class ClaimsError(InputError):
    """A claims file that does not follow the schema (one line: the file, the claim, what is wrong)."""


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
