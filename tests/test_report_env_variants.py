"""Training in a changed env against nominal: ranks and comparisons on the seeds both have, on hand scores."""

from __future__ import annotations

import pandas as pd

from irlbench.report.env_variants import summary_lines, variant_table
from tests.helpers import with_variants

NOISE = "env.kwargs.obs_noise_std=0.1"


def _jobs(scores: dict[str, list[float]]) -> pd.DataFrame:
    """One job per score, seeds 0, 1, ...; random level 0 and expert level 1, so the return is the score."""
    rows = [
        {"env": "e", "method": label, "seed": seed, "final_return": score}
        for label, values in scores.items()
        for seed, score in enumerate(values)
    ]
    return with_variants(pd.DataFrame(rows).assign(random_return_mean=0.0, expert_return_mean=1.0))


JOBS = _jobs(
    {
        "texb": [0.9, 0.8, 0.85, 0.88, 0.82, 0.1],  # seed 5 has no noisy twin: left out of the nominal side
        "exbal": [0.7, 0.75, 0.72, 0.71, 0.74],
        "gail": [0.5, 0.6, 0.55, 0.52, 0.58],
        f"texb[{NOISE}]": [0.4, 0.45, 0.42, 0.44, 0.41],
        f"exbal[{NOISE}]": [0.8, 0.85, 0.9, 0.88, 0.82],
        f"gail[{NOISE}]": [0.45, 0.58, 0.52, 0.5, 0.56],  # its CI reaches below nominal's, and they overlap
        f"oracle[{NOISE}]": [1.0, 1.0, 1.0],  # a reference: never ranked
        f"transfer[texb][{NOISE}]": [0.95, 0.95, 0.95],  # a transfer: never ranked
        f"twcirl[{NOISE}]": [0.99, 0.99, 0.99],  # its base is not in the input
        "texb[env.kwargs.m=1.2]": [0.3, 0.3, 0.3],  # alone in its set with a base: a rank of one says nothing
        "twcirl[env.kwargs.m=1.2]": [0.2, 0.2, 0.2],
    }
)


def test_members_are_ranked_in_the_changed_env_and_nominal_on_shared_seeds():
    table = variant_table(JOBS, reps=200).set_index("method")
    assert sorted(table.index) == ["exbal", "gail", "texb"] and set(table["env_options"]) == {NOISE}
    assert table.loc["texb", "seeds"] == "0, 1, 2, 3, 4" and (table["n_runs"] == 5).all()
    assert round(table.loc["texb", "nominal_iqm_normalized_score"], 4) == 0.85  # 0.8375 with seed 5's 0.1
    assert table["rank"].to_dict() == {"exbal": 1, "gail": 2, "texb": 3}
    assert table["nominal_rank"].to_dict() == {"exbal": 2, "gail": 3, "texb": 1}
    assert table["versus_nominal"].to_dict() == {
        "exbal": "above nominal",
        "gail": "like nominal (CIs overlap)",
        "texb": "below nominal",
    }
    assert summary_lines(variant_table(JOBS, reps=200)) == [
        (
            f"Trained with {NOISE} on e (seeds 0, 1, 2, 3, 4), the learned rewards rank exbal (0.85) > gail (0.53) > "
            "texb (0.42); nominal on the same seeds, texb (0.85) > exbal (0.72) > gail (0.55): the ranking changes "
            "(exbal 2 -> 1, gail 3 -> 2, texb 1 -> 3); against nominal: exbal above nominal, gail like nominal, "
            "texb below nominal."
        )
    ]


def test_a_ranking_that_holds_says_so_and_few_seeds_give_no_comparison():
    three = JOBS[JOBS["seed"] < 3]  # 3 shared seeds: the intervals are not compared
    assert set(variant_table(three, reps=200)["versus_nominal"]) == {"too few runs (fewer than 5 shared seeds)"}
    tied = {"texb": [0.875, 0.75], "gail": [0.8125] * 2, f"texb[{NOISE}]": [0.75, 0.5], f"gail[{NOISE}]": [0.625] * 2}
    table = variant_table(_jobs(tied), reps=200)
    assert table["rank"].tolist() == table["nominal_rank"].tolist() == [1, 1]  # a tie shares the better rank
    assert set(table["versus_nominal"]) == {"too few runs (fewer than 5 shared seeds)"}
    assert summary_lines(table)[0].split(": ")[1].startswith("the ranking holds; against nominal")
    assert variant_table(_jobs({"texb": [0.9, 0.8, 0.7]}), reps=200).empty
