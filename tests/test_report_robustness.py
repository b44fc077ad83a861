"""The report's Robustness section from hand-made robustness.csv files (no training, no evaluation)."""

from __future__ import annotations

import pandas as pd
import pytest

from irlbench import robustness
from irlbench.report import build_report
from irlbench.report.load import load_records
from irlbench.report.robustness import half_score_lines, robustness_scores, robustness_table, variants
from tests.test_report_records import make_job

RANDOM = -100.0
EXPERT_NOMINAL = 0.0


def grid_returns(nominal: float, **shifted: float) -> dict[tuple[str, float], float]:
    """Return per (perturbation, level) of the Pendulum grid: ``nominal`` everywhere but at the named levels,
    given as ``<option>_<level with p for .>`` (``obs_noise_std_0p03=-55``)."""
    levels = robustness.grid("pendulum", {})
    returns = {(lv.perturbation, lv.level): nominal for lv in levels}
    for key, value in shifted.items():
        option, level = key.rsplit("_", 1)
        returns[(option, float(level.replace("p", ".")))] = value
    return returns


def write_robustness(job_dir, agent: dict, expert: dict) -> None:
    rows = []
    for level in robustness.grid("pendulum", {}):
        key = (level.perturbation, level.level)
        returns = {"agent": agent[key], "expert": expert[key], "random": RANDOM}
        for policy, ret in returns.items():
            rows.append(
                {
                    "perturbation": level.perturbation,
                    "level": level.level,
                    "value": level.value,
                    "policy": policy,
                    "return_mean": ret,
                    "return_std": 1.0,
                    "success_rate": float("nan"),
                    "normalized_score": (ret - RANDOM) / (returns["expert"] - RANDOM),
                    "n_episodes": 50,
                }
            )
    pd.DataFrame(rows, columns=list(robustness.COLUMNS)).to_csv(job_dir / robustness.FILENAME, index=False)


# texb's nominal scores 0.9, 0.8, 0.7 (IQM of 3: their mean, 0.8); obs noise 0.03 takes it to 0.35 and m x1.2
# to 0.2 (both at most half of 0.8), obs noise 0.01 to 0.75 (kept). The expert falls to 0.4 at m x1.2 only.
TEXB = [
    grid_returns(n, obs_noise_std_0p01=n - 5, obs_noise_std_0p03=n - 45, obs_noise_std_0p1=n - 60, m_1p2=n - 60)
    for n in (-10.0, -20.0, -30.0)
]
EXPERT = grid_returns(EXPERT_NOMINAL, m_1p2=-60.0)


@pytest.fixture
def robust_sweep(tmp_path):
    for seed, agent in enumerate(TEXB):
        job = make_job(tmp_path / "sweep" / f"texb_{seed}", "texb", seed, [-100.0, agent[("none", 0.0)]])
        write_robustness(job, agent, EXPERT)
        oracle = make_job(tmp_path / "sweep" / f"oracle_{seed}", "oracle", seed, [-100.0, -1.0 - seed])
        write_robustness(oracle, grid_returns(-1.0 - seed), EXPERT)
    return tmp_path / "sweep"


def test_scores_are_on_the_nominal_scale_and_the_expert_counts_once_per_seed(robust_sweep):
    table = robustness_table(robustness_scores(load_records([robust_sweep])))
    cell = table.set_index(["method", "perturbation", "level"])
    assert cell.loc[("texb", "none", 0.0), "iqm_score"] == pytest.approx(0.8)
    assert cell.loc[("texb", "m", 1.2), "iqm_score"] == pytest.approx(0.2)
    # per-level normalization divides by the expert's own return there: (-80 + 100) / (-60 + 100) for seed 1
    assert cell.loc[("texb", "m", 1.2), "iqm_score_at_level"] == pytest.approx(20 / 40)
    assert cell.loc[("expert", "m", 1.2), "iqm_score"] == pytest.approx(0.4)
    assert cell.loc[("expert", "m", 1.2), "iqm_score_at_level"] == pytest.approx(1.0)
    assert cell.loc[("expert", "none", 0.0), "n_runs"] == 3  # shared by texb's and the oracle's jobs of a seed
    low, high = cell.loc[("texb", "obs_noise_std", 0.03), ["ci_low", "ci_high"]]
    assert 0.25 <= low < 0.35 < high <= 0.45


def test_the_half_score_sentence_names_the_first_level_that_halves_the_nominal_score(robust_sweep):
    records = load_records([robust_sweep])
    lines = half_score_lines(robustness_table(robustness_scores(records)), variants(records))
    texb = next(line for line in lines if line.startswith("texb on"))
    assert texb == (
        "texb on pendulum (nominal IQM score 0.80, n=3): loses half at obs_noise_std 0.03 (0.35), m x1.2 (0.20); "
        "keeps more than half at action_noise_std, g x0.8, g x1.2, l x0.8, l x1.2, m x0.8."
    )
    expert = next(line for line in lines if line.startswith("expert"))
    assert expert.startswith("expert (reference) on pendulum (nominal IQM score 1.00, n=3): loses half at m x1.2")
    assert any(line.startswith("oracle (reference) on pendulum") for line in lines)


def test_the_expert_of_jobs_with_other_env_options_is_another_reference(robust_sweep):
    job = make_job(robust_sweep / "noisy_texb_0", "texb", 0, [-100.0, -10.0])
    summary_path = job / "summary.json"
    summary_path.write_text(summary_path.read_text().replace('"seed=0"', '"seed=0", "env.kwargs.obs_noise_std=0.03"'))
    write_robustness(job, TEXB[0], grid_returns(-5.0))
    methods = set(robustness_scores(load_records([robust_sweep]))["method"])
    assert {"texb[env.kwargs.obs_noise_std=0.03]", "expert[env.kwargs.obs_noise_std=0.03]", "expert"} <= methods


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_the_report_has_a_robustness_section_with_its_figure_or_says_how_to_get_one(robust_sweep, tmp_path):
    report = build_report([robust_sweep], tmp_path / "report").read_text()
    section = report.split("## 9. Robustness", 1)[1]
    assert "- texb on pendulum (nominal IQM score 0.80, n=3): loses half at obs_noise_std 0.03" in section
    assert "![robustness pendulum](figures/robustness_pendulum.png)" in section
    assert (tmp_path / "report" / "figures" / "robustness_pendulum.png").is_file()
    assert len(pd.read_csv(tmp_path / "report" / "robustness.csv")) == 3 * 12  # texb, oracle, expert x 12 levels
    for job in robust_sweep.glob("*/robustness.csv"):
        job.unlink()
    bare = build_report([robust_sweep], tmp_path / "bare").read_text()
    assert "no job with a robustness.csv among the input folders" in bare.split("## 9. Robustness", 1)[1]
