"""The report's first screen: the headline table, the short summary, the improvement matrix, the learning-curve
panels. Hand tables and hand-made job folders, no training."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from test_report_records import make_job

from irlbench.report import curve_panels, headline, headline_plots, stats
from irlbench.report.load import load_records
from irlbench.report.summary import summary_lines
from irlbench.report.tables import compute_tables
from irlbench.robustness import NOMINAL
from irlbench.summary import JobSummary
from tests.helpers import label_variant, with_variants

REPS = 200
# normalized scores (random -100, expert 0): the defaults rank gail > texb > exbal, the tuned set texb > gail
SCORES = {
    "gail": [0.85, 0.9, 0.95],
    "texb": [0.4, 0.5, 0.6],
    "exbal": [0.1, 0.2, 0.45],
    "texb[tuned/e]": [0.7, 0.8, 0.9],
    "gail[tuned/e]": [0.3, 0.2, 0.1],
    "oracle": [1.0, 0.99, 0.98],
}


def _ok(scores: dict[str, list[float]]) -> pd.DataFrame:
    rows = [
        {
            "env": "e",
            "method": label,
            "algorithm": label.split("[")[0],
            "seed": seed,
            "final_return": -100.0 + 100.0 * score,
            "random_return_mean": -100.0,
            "expert_return_mean": 0.0,
            "final_success_rate": 0.25 * seed if label.startswith("texb") else math.nan,
        }
        for label, values in scores.items()
        for seed, score in enumerate(values)
    ]
    return with_variants(pd.DataFrame(rows))


def _headline(ok: pd.DataFrame) -> pd.DataFrame:
    transfer = pd.DataFrame(
        {
            "env": ["e", "e"],
            "method": ["transfer[gail]", "transfer[gail][env.kwargs.m=1.2]"],
            "verdict": ["transfers", "does not transfer"],
        }
    )
    robustness = pd.DataFrame(
        {
            "env": "e",
            "method": "gail",
            "perturbation": [NOMINAL, "obs_noise_std", "obs_noise_std"],
            "level": [0.0, 0.05, 0.1],
            "n_runs": 3,
            "iqm_score": [0.8, 0.6, 0.3],
        }
    )
    claims = pd.DataFrame(
        {
            "env": "e",
            "subject": ["gail", "gail", "gail", "texb", "all"],
            "verdict": ["confirmed", "confirmed", "contradicted", "neither", "confirmed"],
        }
    )
    variants = {label: label_variant(label) for label in [*ok["method"], *transfer["method"]]}
    return headline.headline_table(ok, stats.aggregate_iqm(ok, REPS), transfer, robustness, claims, variants, REPS)


def test_the_headline_ranks_each_variant_set_and_compares_each_method_with_its_next_ranked():
    table = _headline(_ok(SCORES)).set_index("method")
    assert list(table.index) == ["gail", "texb", "exbal", "texb[tuned/e]", "gail[tuned/e]"]  # references: none
    assert list(table["variant_set"]) == ["defaults"] * 3 + ["[tuned/e]"] * 2
    assert list(table["rank"]) == [1, 2, 3, 1, 2]
    assert table.loc["gail", "next_method"] == "texb" and table.loc["texb", "next_method"] == "exbal"
    assert table.loc["gail", "p_over_next"] == 1.0
    assert table.loc["texb", "p_over_next"] == pytest.approx(8 / 9)  # 0.4 loses to exbal's 0.45 only
    assert pd.isna(table.loc["exbal", "next_method"]) and pd.isna(table.loc["exbal", "p_over_next"])
    assert table.loc["texb[tuned/e]", "next_method"] == "gail[tuned/e]"  # never a label of another set
    assert table.loc["texb", "success_rate"] == pytest.approx(0.25) and pd.isna(table.loc["gail", "success_rate"])


def test_the_next_ranked_cell_gives_no_verdict_where_either_side_has_fewer_than_three_runs():
    scores = {"gail": [0.85, 0.9, 0.95], "texb": [0.4, 0.5], "exbal": [0.1, 0.2, 0.45], "twcirl": [0.0, 0.05, 0.02]}
    view = headline.headline_view(_headline(_ok(scores))).set_index("method")
    assert view.loc["1. gail", "vs. next-ranked"] == "no verdict vs texb (fewer than 3 runs on a side)"
    assert view.loc["2. texb", "vs. next-ranked"] == "no verdict vs exbal (fewer than 3 runs on a side)"
    assert view.loc["3. exbal", "vs. next-ranked"].startswith("P(> twcirl) = 1.00 [")
    assert view.loc["4. twcirl", "vs. next-ranked"] == "lowest of its set"


def test_the_headline_states_transfer_robustness_and_claims_per_method():
    table = _headline(_ok(SCORES)).set_index("method")
    assert table.loc["gail", "transfer"] == "same env: transfers; env.kwargs.m=1.2: does not transfer"
    assert table.loc["texb", "transfer"] == headline.NO_TRANSFER  # transfer[gail] is not texb's
    assert table.loc["gail", "robustness"] == "loses half at obs_noise_std 0.1 (0.30)"
    assert table.loc["texb", "robustness"] == headline.NO_ROBUSTNESS
    assert (table.loc["gail", "claims_confirmed"], table.loc["gail", "claims_contradicted"]) == (2, 1)
    assert (table.loc["texb", "claims_confirmed"], table.loc["texb", "claims_contradicted"]) == (0, 0)


def test_the_improvement_matrix_has_one_half_on_its_diagonal_and_the_pairs_probability_elsewhere():
    ok = _ok({k: SCORES[k] for k in ("gail", "texb", "exbal")})
    matrix = stats.probability_of_improvement_matrix(ok, {"e": ["texb", "exbal", "gail"]}, REPS)
    cells = matrix.set_index(["method", "over"])["probability_of_improvement"]
    assert len(cells) == 9 and [cells[(m, m)] for m in ("texb", "exbal", "gail")] == [0.5] * 3
    assert cells[("texb", "exbal")] == pytest.approx(8 / 9) and cells[("exbal", "texb")] == pytest.approx(1 / 9)
    assert list(matrix["method"].unique()) == ["texb", "exbal", "gail"]  # the order asked for
    pairwise = stats.probability_of_improvement(ok, "texb", reps=REPS).set_index("over")
    row = matrix[(matrix["method"] == "texb") & (matrix["over"] == "gail")].iloc[0]
    assert (row.ci_low, row.ci_high) == (pairwise.loc["gail", "ci_low"], pairwise.loc["gail", "ci_high"])


def test_the_summary_keeps_at_most_twelve_bullets_whatever_the_number_of_labels(tmp_path):
    finals = {"texb": [-10, -40, -25], "gail": [-50, -30, -80], "exbal": [-60, -20, -45], "oracle": [0, -3, -1]}
    # one summary sentence per env-option set and per warning: each kind must still be one bullet
    settings = [[]] + [[f"ppo.n_epochs={n}"] for n in range(2, 5)] + [[f"env.kwargs.m=1.{k}"] for k in range(1, 6)]
    for method, values in finals.items():
        for extra in settings:
            for seed, final in enumerate(values):
                job = make_job(tmp_path / f"{method}{extra}{seed}", method, seed, [-100.0, final + seed])
                summary = JobSummary.load(job)
                replace(summary, overrides=[*summary.overrides, *extra], config_hash=f"{job.name}").save(job)
    for method in ("texb", "oracle"):
        source = {"method": method, "overrides": [], "config_hash": f"{method}-0-3", "path": "x"}
        for seed in range(3):
            make_job(tmp_path / f"t{method}{seed}", "transfer", 100 + seed, [-100.0, -seed], source=source)
    make_job(tmp_path / "old", "texb", 9, [-100.0, -5.0], protocol=2)  # a warning
    tables = compute_tables(load_records([tmp_path]), reps=REPS)
    assert tables.aggregate["method"].nunique() > 30
    lines = summary_lines(tables)
    assert len(lines) <= headline.MAX_BULLETS == 12
    assert not any(line.startswith("P(") for line in lines)
    assert any(line.startswith("Warning") for line in lines)


LABELS = with_variants(
    pd.DataFrame(
        {
            "method": ["texb", "gail", "oracle", "texb[tuned/e]", "gail[env.kwargs.m=1.2]", "oracle[ppo.n_epochs=5]"],
            "algorithm": ["texb", "gail", "oracle", "texb", "gail", "oracle"],
            "source": [None] * 6,
        }
    )
)


def test_the_first_curve_panel_holds_exactly_the_defaults_and_the_oracle():
    panels = curve_panels.curve_panels(LABELS, set(LABELS["method"]))
    assert [p.title for p in panels] == ["defaults", "[env.kwargs.m=1.2]", "[ppo.n_epochs=5]", "[tuned/e]"]
    assert panels[0].labels == ["gail", "oracle", "texb"]
    assert panels[0].varies == {"gail": None, "oracle": None, "texb": None}
    assert panels[3].varies == {"texb[tuned/e]": "texb"}  # the defaults it varies, drawn faintly


def test_transfer_panels_group_by_env_and_draw_their_sources_faintly():
    labels = with_variants(
        pd.DataFrame(
            {
                "method": ["transfer[texb]", "transfer[texb][env.kwargs.m=1.2]", "transfer[oracle]"],
                "algorithm": "transfer",
                "source": ["texb", "texb", "oracle"],
            }
        )
    )
    panels = curve_panels.curve_panels(labels, {"texb"})
    assert [(p.title, p.labels) for p in panels] == [
        ("transfer", ["transfer[oracle]", "transfer[texb]"]),
        ("transfer [env.kwargs.m=1.2]", ["transfer[texb][env.kwargs.m=1.2]"]),
    ]
    assert panels[0].varies == {"transfer[oracle]": None, "transfer[texb]": "texb"}  # no oracle curve given


def test_the_curve_figure_draws_the_defaults_in_its_first_panel_and_each_variant_in_its_own(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(curve_panels, "save_figure", lambda fig, stem: figures.append(fig))
    curves = pd.DataFrame(
        {
            "method": np.repeat(LABELS["method"], 2),
            "path": np.repeat(LABELS["method"], 2),
            "timesteps": [0, 100] * len(LABELS),
            "eval_return_mean": -10.0,
        }
    )
    jobs = LABELS.assign(expert_return_mean=0.0, random_return_mean=-20.0)
    curve_panels.plot_curve_panels(curves, jobs, "e", tmp_path / "curves")
    axes = figures[0].axes
    assert len(axes) == 4 and axes[0].get_title() == "e: defaults"
    assert [t.get_text() for t in axes[0].get_legend().get_texts()][:3] == ["gail (n=1)", "oracle (n=1)", "texb (n=1)"]
    assert next(t.get_text() for t in axes[3].get_legend().get_texts()) == "texb[tuned/e] (n=1)"
    assert len(axes[3].lines) == 2 + 2  # the faint texb, texb[tuned/e], the expert and random levels


@pytest.mark.parametrize("with_success", [True, False], ids=["success", "no success"])
def test_the_headline_figure_draws_the_success_rate_beside_the_score_only_where_the_env_has_one(
    tmp_path, monkeypatch, with_success
):
    figures = []
    monkeypatch.setattr(headline_plots, "save_figure", lambda fig, stem: figures.append(fig))
    ok = _ok({k: SCORES[k] for k in ("texb", "gail", "oracle")})
    if not with_success:
        ok["final_success_rate"] = math.nan
    aggregate = stats.aggregate_iqm(ok, REPS)
    scores = aggregate.set_index("method").loc[headline.headline_labels(ok, aggregate)["e"]].reset_index()
    variants = dict(zip(ok["method"], ok["variant"]))
    headline_plots.plot_headline("e", scores, headline.success_intervals(ok, REPS), tmp_path / "headline", variants)
    axes = figures[0].axes
    assert [t.get_text() for t in axes[0].get_yticklabels()] == ["gail (n=3)", "texb (n=3)", "oracle (n=3)"]
    assert len(axes) == (2 if with_success else 1)
    if with_success:  # texb's bar alone (gail and the oracle have no success rate), the middle row
        bars = axes[1].patches
        assert len(bars) == 1 and bars[0].get_y() == pytest.approx(1 - 0.3)


def test_a_sweep_without_any_label_at_the_defaults_says_so_instead_of_an_empty_ranking(tmp_path):
    for method, finals in {"texb": [-10, -20, -15], "gail": [-60, -50, -70]}.items():
        for seed, final in enumerate(finals):  # every job sets one result-changing option, as one demos.path does
            job = make_job(tmp_path / f"{method}{seed}", method, seed, [-100.0, final])
            summary = JobSummary.load(job)
            replace(summary, overrides=[*summary.overrides, "ppo.n_epochs=4"], config_hash=job.name).save(job)
    lines = summary_lines(compute_tables(load_records([tmp_path]), reps=REPS))
    assert any(
        line.startswith("No label runs at the defaults: every job sets a result-changing option") for line in lines
    )
    assert not any(line.startswith("Ranking at the defaults") for line in lines)
