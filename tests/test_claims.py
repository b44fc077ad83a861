"""The paper's claims as rules: verdicts on hand-made curves, and the rules files' schema."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from irlbench.report.build import _claims_view
from irlbench.report.claims import (
    ClaimsError,
    claims_dir,
    claims_table,
    load_rules,
    rules_predate_jobs,
    rules_revision,
)
from irlbench.report.curve_stats import curve_statistics, per_job_curve_stats, steps_text

OSCILLATES = """
claims:
  - id: twcirl-oscillates
    figure: Figure 3
    quote: "TW-CIRL oscillates"
    quantity: late_drops
    subject: twcirl
    more: higher
    contradicted: [ranks_last]
"""

# normalized scores at steps 0, 100, ..., 600 (random -100, expert 0); the second half: steps 300-600
WOBBLY = [0.0, 0.5, 0.9, 0.4, 0.8, 0.3, 0.7]  # late drops: 0.8 -> 0.3: 0.5
SMOOTH = [0.0, 0.3, 0.6, 0.7, 0.75, 0.8, 0.85]  # late drops 0
SLIGHT = [0.0, 0.4, 0.7, 0.8, 0.7, 0.9, 0.9]  # late drops: 0.8 -> 0.7: 0.1


def tables(curves: dict[str, list[list[float]]]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """ok jobs and their metrics.csv rows: one job per curve, method -> its seeds' scores."""
    ok, rows = [], []
    for method, seeds in curves.items():
        for seed, scores in enumerate(seeds):
            path = f"{method}/{seed}"
            ok.append({"env": "toy", "method": method, "algorithm": method, "seed": seed, "path": path})
            rows += [
                {"path": path, "timesteps": 100 * i, "eval_return_mean": 100 * s - 100} for i, s in enumerate(scores)
            ]
    ok = pd.DataFrame(ok).assign(random_return_mean=-100.0, expert_return_mean=0.0)
    return ok, per_job_curve_stats(pd.DataFrame(rows), ok)


def verdicts(tmp_path: Path, rules: str, curves: dict) -> pd.DataFrame:
    (tmp_path / "toy.yaml").write_text(rules)
    ok, per_job = tables(curves)
    return claims_table(ok, per_job, pd.DataFrame(columns=["env", "method"]), tmp_path)


def test_a_statement_about_one_method_holds_only_where_it_shows_it_most(tmp_path):
    curves = {"twcirl": [WOBBLY] * 3, "texb": [SMOOTH, SLIGHT, SMOOTH], "gail": [SLIGHT] * 3}
    row = verdicts(tmp_path, OSCILLATES, curves).iloc[0]
    assert row.verdict == "confirmed" and row.variant_set == "defaults" and row.quote == "TW-CIRL oscillates"
    assert row["values"] == "gail 0.1, texb 0.0333, twcirl 0.5"  # means over seeds
    swapped = {"twcirl": [SMOOTH] * 3, "texb": [WOBBLY, SLIGHT, SLIGHT], "gail": [SLIGHT, WOBBLY, SLIGHT]}
    assert verdicts(tmp_path, OSCILLATES, swapped).iloc[0].verdict == "contradicted"  # ranks last
    middle = {"twcirl": [SLIGHT] * 3, "texb": [WOBBLY] * 3, "gail": [SMOOTH] * 3}
    assert verdicts(tmp_path, OSCILLATES, middle).iloc[0].verdict == "neither"


def test_a_tie_neither_confirms_nor_contradicts(tmp_path):
    top = verdicts(tmp_path, OSCILLATES, {"twcirl": [WOBBLY] * 3, "texb": [WOBBLY] * 3, "gail": [SMOOTH] * 3})
    assert top.iloc[0].verdict == "neither"  # not more than the others
    bottom = verdicts(tmp_path, OSCILLATES, {"twcirl": [SMOOTH] * 3, "texb": [SMOOTH] * 3, "gail": [WOBBLY] * 3})
    assert bottom.iloc[0].verdict == "neither"  # tied with texb: not behind every other
    assert bottom.iloc[0].reason.startswith("twcirl ranks 2 of 3, tied with texb")


def test_no_verdict_under_the_protocols_minimum_of_runs(tmp_path):
    curves = {"twcirl": [SMOOTH] * 2, "texb": [WOBBLY] * 3, "gail": [WOBBLY] * 2}  # twcirl last, on 2 runs
    row = verdicts(tmp_path, OSCILLATES, curves).iloc[0]
    assert row.verdict == "too few runs" and row.reason == "fewer than 3 runs: gail (2), twcirl (2)"
    assert row["values"] == "gail 0.5, texb 0.5, twcirl 0"  # the values are still shown


def reaching(at: int | None) -> list[float]:
    """A curve at steps 0..600 that reaches 0.8 at step 100 * ``at`` and stays (None: never gets there)."""
    return [0.5] * 7 if at is None else [0.5] * at + [0.9] * (7 - at)


def test_a_seed_that_never_reaches_the_threshold_counts_as_never_in_the_median(tmp_path):
    rules = """
claims:
  - {id: gail-fastest, figure: Figure 3, quote: "GAIL is the fastest", quantity: steps_to_threshold,
     subject: gail, more: lower, contradicted: [ranks_last]}
"""
    gail = [reaching(at) for at in (1, 1, 2, 2, 2, 3, 3, 4, 5, None)]  # over the 9 that reach it: 200
    texb = [reaching(at) for at in (1, 1, 2, 2, 2, 3, 3, 3, 3, 3)]
    curves = {"gail": gail, "texb": texb, "twcirl": [reaching(None)] * 10}
    row = verdicts(tmp_path, rules, curves).iloc[0]
    assert row["values"] == "gail 250 (9/10), texb 250 (10/10), twcirl never (0/10)"  # the 10th is never
    assert row.verdict == "neither"  # tied with texb (confirmed on the 9 reached)
    statistics = curve_statistics(tables(curves)[1]).set_index("method")
    assert statistics.loc["gail", ["steps_to_threshold_median", "n_reached", "n"]].tolist() == [250, 9, 10]
    assert statistics.loc["twcirl", "steps_to_threshold_median"] == math.inf
    half = curve_statistics(tables({"gail": gail[-2:]})[1]).iloc[0]  # 500 and never: the median is never
    assert steps_text(half.steps_to_threshold_median, half.n_reached, half.n) == "never (1/2)"
    assert steps_text(53_248.0, 9, 10) == "53,248 (9/10)"


def git(repository: Path, *args: str) -> str:
    identity = ["-c", "user.name=t", "-c", "user.email=t@t"]
    return subprocess.run(
        ["git", *identity, *args], cwd=repository, check=True, capture_output=True, text=True
    ).stdout.strip()


def test_jobs_that_ran_before_their_rules_were_committed_are_flagged(tmp_path):
    git(tmp_path, "init", "-q")
    (tmp_path / "code.py").write_text("x = 1\n")
    git(tmp_path, "add", "code.py")
    git(tmp_path, "commit", "-qm", "code")
    before = git(tmp_path, "rev-parse", "HEAD")
    (tmp_path / "toy.yaml").write_text(OSCILLATES)
    git(tmp_path, "add", "toy.yaml")
    git(tmp_path, "commit", "-qm", "rules")
    rules = rules_revision(tmp_path / "toy.yaml")
    assert rules == git(tmp_path, "rev-parse", "HEAD") != before
    assert rules_predate_jobs(tmp_path / "toy.yaml", rules, [rules, f"{rules}+dirty"])
    for revision in (before, f"{before}+dirty", "unknown", "0" * 40):  # "0" * 40: a commit git does not know
        assert not rules_predate_jobs(tmp_path / "toy.yaml", rules, [rules, revision]), revision
    assert not rules_predate_jobs(tmp_path / "toy.yaml", "uncommitted", [rules])
    ok, per_job = tables({"twcirl": [WOBBLY] * 3, "texb": [SMOOTH] * 3, "gail": [SLIGHT] * 3})
    ok["git_revision"] = rules
    assert claims_table(ok, per_job, pd.DataFrame(columns=["env", "method"]), tmp_path).iloc[0].rules_predate_jobs
    ok.loc[ok["method"] == "gail", "git_revision"] = f"{before}+dirty"  # one judged method's jobs ran before
    table = claims_table(ok, per_job, pd.DataFrame(columns=["env", "method"]), tmp_path)
    assert not table.iloc[0].rules_predate_jobs
    assert _claims_view(table).iloc[0].verdict == "confirmed (rules postdate these jobs)"


def test_references_and_transfers_never_compete_and_each_variant_set_is_checked(tmp_path):
    curves = {"twcirl": [WOBBLY] * 3, "texb": [SMOOTH] * 3, "twcirl[tuned/toy]": [SMOOTH] * 3}
    curves |= {"texb[tuned/toy]": [WOBBLY] * 3, "oracle": [WOBBLY, WOBBLY], "transfer[texb]": [WOBBLY]}
    (tmp_path / "toy.yaml").write_text(OSCILLATES)
    ok, per_job = tables(curves)
    ok["algorithm"] = ok["method"].str.split("[").str[0]
    table = claims_table(ok, per_job, pd.DataFrame(columns=["env", "method"]), tmp_path).set_index("variant_set")
    assert table.loc["defaults", "verdict"] == "confirmed"  # the oracle's drops are as large, but it is a reference
    assert table.loc["[tuned/toy]", "verdict"] == "contradicted"
    assert "oracle" not in table.loc["defaults", "values"] and "transfer" not in table.loc["defaults", "values"]


def test_an_interval_statement_compares_the_final_iqm_intervals(tmp_path):
    rules = """
claims:
  - {id: matches, figure: Figure 5, quote: "TEXB then matches EXBAL and GAIL", kind: matches, quantity: final_iqm,
     subject: texb, methods: [texb, exbal, gail]}
"""
    (tmp_path / "toy.yaml").write_text(rules)
    ok, per_job = tables({"texb": [SMOOTH] * 5, "exbal": [SMOOTH] * 5, "gail": [SMOOTH] * 5})
    aggregate = pd.DataFrame(
        {
            "env": "toy",
            "method": ["texb", "exbal", "gail"],
            "iqm_normalized_score": [0.9, 0.1, 0.7],
            "ci_low": [0.85, -0.4, 0.5],
            "ci_high": [0.95, 0.3, 0.86],
        }
    )
    assert claims_table(ok, per_job, aggregate, tmp_path).iloc[0].verdict == "confirmed"
    aggregate.loc[aggregate["method"] == "gail", ["ci_low", "ci_high"]] = [0.96, 0.99]
    assert claims_table(ok, per_job, aggregate, tmp_path).iloc[0].verdict == "contradicted"
    four = ok[ok["seed"] < 4]  # it compares intervals: 5 runs a method
    assert claims_table(four, per_job, aggregate, tmp_path).iloc[0].verdict == "too few runs"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("claims: {}", "a list under 'claims'"),
        ("claims:\n  - {id: a, figure: F, quote: q, quantity: wobble, subject: x}", "unknown quantity 'wobble'"),
        ("claims:\n  - {id: a, figure: F, quote: q, quantity: late_drops}", "needs a subject"),
        ("claims:\n  - {id: a, figure: F, quantity: late_drops, subject: x}", "missing quote"),
        ("claims:\n  - {id: a, figure: F, quote: q, quantity: late_drops, subject: x, more: up}", "higher or lower"),
        (
            "claims:\n  - {id: a, figure: F, quote: q, quantity: late_drops, subject: x, contradicted: [never]}",
            "contradicted: unknown never",
        ),
        ("claims: [a: b", "not valid YAML"),
    ],
)
def test_a_rules_file_off_the_schema_is_a_one_line_error(tmp_path, text, message):
    path = tmp_path / "toy.yaml"
    path.write_text(text)
    with pytest.raises(ClaimsError, match=message) as error:
        load_rules(path)
    assert "\n" not in str(error.value) and str(path) in str(error.value)


def test_the_committed_rules_files_follow_the_schema(tmp_path):
    for env in ("pendulum", "tiago_reach"):
        rules = load_rules(claims_dir() / f"{env}.yaml")
        assert len(rules) >= 7 and all(rule.quote for rule in rules)
    outside = tmp_path / "toy.yaml"
    outside.write_text(OSCILLATES)
    assert rules_revision(outside) == "uncommitted"  # no git repository there
