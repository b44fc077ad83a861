"""The comparison report: statistics on hand values, and reports built from a real tiny sweep."""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import REPO
from omegaconf import OmegaConf

from irlbench.report import ReportError, build_report, curve_panels, plots
from irlbench.report.hydra_callback import BuildReport
from irlbench.report.markdown import markdown_table
from irlbench.report.plots import mean_std_over_seeds
from irlbench.report.recovery import coverage_states, epic_distance, pearson, recovery_summary, spearman
from irlbench.report.stats import final_performance, iqm, normalized_score
from tests.helpers import label_variant, with_variants

REPS = 200  # bootstrap replications: enough to exercise the CIs, fast


# -- statistics on hand values ---------------------------------------------------------------------
def test_epic_distance_is_zero_for_positive_affine_and_one_for_sign_flip():
    r = np.random.default_rng(0).normal(size=500)
    assert epic_distance(2 * r + 3, r) == pytest.approx(0.0, abs=1e-6)
    assert epic_distance(-r, r) == pytest.approx(1.0)
    assert math.isnan(epic_distance(np.ones(10), np.arange(10.0)))  # a constant reward has no direction


def test_recovery_metrics_keep_nine_decimals_so_kernel_last_bits_do_not_reach_the_tables():
    r = np.random.default_rng(0).normal(size=500)
    # an affine copy, up to noise far below the grid: exactly 0 and 1 (EPIC's square root would turn a
    # 1e-16 correlation deficit into 7e-9)
    assert epic_distance(2 * r + 3 + 1e-12 * np.random.default_rng(1).normal(size=500), r) == 0.0
    assert pearson(-r + 5, r) == -1.0
    noisy = r + 0.3 * np.random.default_rng(2).normal(size=500)
    assert pearson(noisy, r) == round(pearson(noisy, r), 9) != round(pearson(noisy, r), 8)


def test_correlations():
    x = np.arange(10.0)
    assert pearson(x, 3 * x - 1) == pytest.approx(1.0)
    assert spearman(x, x**3) == pytest.approx(1.0)  # monotone, not linear
    assert pearson(x, x**3) < 1.0


def test_rewards_closer_than_the_resolution_tie_so_rounding_cannot_order_them():
    learned = np.array([0.0, 1.0, 1.0 + 1e-12, 2.0])  # the middle two differ only by a machine's rounding
    true = np.array([0.0, 2.0, 1.0, 3.0])
    assert spearman(learned, true) == pytest.approx(np.sqrt(0.9))  # ranks 1, 2.5, 2.5, 4; untied it would be 0.8
    assert spearman(learned + 1e-3 * np.array([0, 0, 1, 0]), true) == pytest.approx(0.8)  # a real gap still counts


def test_a_figures_png_is_saved_on_a_palette_and_rebuilds_byte_for_byte(tmp_path):
    from matplotlib.figure import Figure
    from PIL import Image

    fig = Figure()
    fig.add_subplot().imshow(np.linspace(0.0, 1.0, 400 * 300).reshape(300, 400), cmap="viridis")  # many colours
    first = [p.read_bytes() for p in plots.save_figure(fig, tmp_path / "a")]
    again = [p.read_bytes() for p in plots.save_figure(fig, tmp_path / "b")]
    with Image.open(tmp_path / "a.png") as png:
        assert png.mode == "P" and len(png.getcolors()) <= plots.PNG_COLORS
    assert (tmp_path / "a.pdf").stat().st_size > 0 and first == again


def test_pendulum_coverage_states_are_the_landscape_grid():
    from irlbench.envs import ENVS

    pendulum = coverage_states("pendulum")
    assert pendulum.shape == (101 * 101, 3) and pendulum.dtype == np.float32
    assert np.allclose(np.hypot(pendulum[:, 0], pendulum[:, 1]), 1.0) and np.abs(pendulum[:, 2]).max() == 8.0
    assert np.array_equal(pendulum, ENVS["pendulum"].landscape().grid()[2])


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm([1, 2, 3, 4, 5, 6, 7, 100]) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    assert iqm([2.0]) == 2.0
    assert math.isnan(iqm([]))


def test_normalized_score():
    assert normalized_score(-500.0, -1000.0, 0.0) == pytest.approx(0.5)
    assert normalized_score(-1000.0, -1000.0, 0.0) == pytest.approx(0.0)
    assert normalized_score(0.0, -1000.0, 0.0) == pytest.approx(1.0)
    assert np.isnan(normalized_score(1.0, 5.0, 5.0))  # no gap between random and expert: undefined


def test_curves_interpolate_seeds_onto_common_timesteps_without_extrapolating():
    curves = pd.DataFrame(
        {
            "method": "m",
            "path": ["a", "a", "b", "b", "b"],
            "timesteps": [0, 100, 0, 50, 200],
            "eval_return_mean": [0.0, 10.0, 0.0, 5.0, 20.0],
        }
    )
    summary = mean_std_over_seeds(curves).set_index("timesteps")
    assert list(summary.index) == [0, 50, 100, 200]
    assert summary.loc[50, "mean"] == pytest.approx(5.0)  # seed a interpolated to 5 at t=50
    assert summary.loc[100, "mean"] == pytest.approx((10.0 + 10.0) / 2)
    assert summary.loc[200, "n"] == 1 and summary.loc[200, "mean"] == pytest.approx(20.0)


def test_every_std_over_seeds_is_the_sample_std():
    """Curve bands, final-performance and recovery tables: ddof = 1; NaN (no band) for a single seed."""
    curves = pd.DataFrame(
        {
            "method": "m",
            "path": ["a", "b", "c", "a"],
            "timesteps": [0, 0, 0, 10],
            "eval_return_mean": [1.0, 2.0, 6.0, 3.0],
        }
    )
    summary = mean_std_over_seeds(curves).set_index("timesteps")
    assert summary.loc[0, "std"] == pytest.approx(2.6458, abs=1e-4)  # ddof = 0 would give 2.160
    assert summary.loc[10, "n"] == 1 and math.isnan(summary.loc[10, "std"])
    jobs = pd.DataFrame(
        {
            "env": "e",
            "method": "m",
            "seed": [0, 1, 2],
            "final_return": [1.0, 2.0, 6.0],
            "random_return_mean": 0.0,
            "expert_return_mean": 10.0,
            "final_success_rate": np.nan,
            "wall_time_s": 1.0,
        }
    )
    assert final_performance(jobs)["return_std"].iloc[0] == pytest.approx(2.6458, abs=1e-4)
    per_job = pd.DataFrame(
        {
            "env": "e",
            "method": "m",
            "seed": [0, 1, 2],
            "state_set": "uniform",
            "n_states": 5,
            "pearson": [1.0, 2.0, 6.0],
            "spearman": 0.0,
            "epic": 0.0,
        }
    )
    assert recovery_summary(per_job)["pearson_std"].iloc[0] == pytest.approx(2.6458, abs=1e-4)


@pytest.mark.parametrize("success", [[0.0, 0.75], [np.nan, np.nan]], ids=["reports success", "no success"])
def test_learning_curves_show_success_rate_only_where_the_env_reports_it(tmp_path, monkeypatch, success):
    figures = []
    monkeypatch.setattr(curve_panels, "save_figure", lambda fig, stem: figures.append(fig))
    curves = pd.DataFrame(
        {
            "method": "texb",
            "path": "a",
            "timesteps": [0, 100],
            "eval_return_mean": [-20.0, -4.0],
            "eval_success_rate": success,
        }
    )
    jobs = pd.DataFrame(
        {
            "method": ["texb"],
            "algorithm": ["texb"],
            "source": [None],
            "expert_return_mean": [-6.5],
            "random_return_mean": [-21.0],
            "expert_success_rate": [0.95],
            "random_success_rate": [0.05],
        }
    )
    curve_panels.plot_curve_panels(curves, with_variants(jobs), "env", tmp_path / "curves")
    axes = figures[0].axes
    assert [ax.get_ylabel() for ax in axes] == (
        ["true episode return", "success rate"] if np.isfinite(success[0]) else ["true episode return"]
    )
    assert list(axes[0].lines[0].get_ydata()) == [-20.0, -4.0]
    assert [line.get_ydata()[0] for line in axes[0].lines[1:]] == [-6.5, -21.0]  # expert, random returns
    if len(axes) == 2:
        assert list(axes[1].lines[0].get_ydata()) == [0.0, 0.75]
        assert [line.get_ydata()[0] for line in axes[1].lines[1:]] == [0.95, 0.05]  # expert, random success


def test_the_summary_names_the_methods_that_end_at_the_untrained_level():
    from irlbench.report.summary import _untrained_level

    aggregate = pd.DataFrame(
        {
            "env": ["e", "e", "e", "e", "e"],
            "method": ["texb", "gail", "twcirl", "oracle", "transfer[texb]"],
            "iqm_normalized_score": [0.91, 0.62, 0.37, 1.2, 0.1],
        }
    )
    curves = pd.DataFrame(
        {
            "env": ["e"] * 5,
            "method": ["texb", "gail", "twcirl", "oracle", "transfer[texb]"],
            "initial_score_min": [0.28, 0.26, 0.27, 0.1, 0.05],  # references and transfers set no level
            "initial_score_max": [0.39, 0.33, 0.35, 0.9, 0.8],
        }
    )
    level = "The untrained policy on e (the evaluation at step 0 of each learned-reward job)"
    variants = {label: label_variant(label) for label in aggregate["method"]}
    assert _untrained_level("e", aggregate, curves, variants) == [
        f"{level} scores 0.26 to 0.39; final IQM at or below 0.39: twcirl."
    ]
    assert _untrained_level("e", aggregate.assign(iqm_normalized_score=0.5), curves, variants)[0].endswith(
        "every learned-reward method's final IQM is above it."
    )
    assert _untrained_level("other", aggregate, curves, variants) == []


def test_curve_statistics_on_a_hand_curve():
    from irlbench.report.curve_stats import curve_statistics, job_curve_stats, per_job_curve_stats

    # random -100, expert 0: normalized scores 0.1, 0.0, 0.5, 0.9, 0.7, 0.85 at steps 0..500
    curve = pd.DataFrame(
        {
            "timesteps": [300, 0, 100, 200, 400, 500],
            "eval_return_mean": [-10.0, -90, -100, -50, -30, -15],
            "eval_reward_per_step": [-0.1, -0.9, -1.0, -0.5, -0.3, -0.15],
        }
    )
    got = job_curve_stats(curve, random_level=-100.0, expert_level=0.0)
    assert got["steps_to_threshold"] == 300  # the first evaluation at or above 0.8
    assert got["early_score"] == pytest.approx(0.0)  # nearest to 25% of 500: step 100
    assert got["early_dip"] == pytest.approx(0.1)  # from 0.1 down to 0.0 in the first half (steps <= 250)
    assert got["late_drops"] == pytest.approx(0.2)  # second half (steps >= 250): 0.9 -> 0.7, then up to 0.85
    assert got["largest_fall"] == pytest.approx(0.2)  # from the 0.9 peak to 0.7 (the early 0.1 -> 0.0 is smaller)
    assert got["final_below_peak"] == pytest.approx(0.05)  # recovered to 0.85 of the 0.9 peak
    assert (got["initial_reward_per_step"], got["final_reward_per_step"]) == (-0.9, -0.15)
    assert got["initial_score"] == pytest.approx(0.1)  # step 0, not the first row given (step 300)
    assert math.isnan(job_curve_stats(curve[curve["timesteps"] > 0], -100.0, 0.0)["initial_score"])  # no step 0
    never = job_curve_stats(curve.assign(eval_return_mean=-60.0), -100.0, 0.0)
    assert math.isinf(never["steps_to_threshold"]) and never["early_dip"] == 0 and never["late_drops"] == 0
    assert never["largest_fall"] == 0 and never["final_below_peak"] == 0
    ok = pd.DataFrame(
        {"env": "e", "method": "m", "path": ["a", "b"], "random_return_mean": -100.0, "expert_return_mean": 0.0}
    )
    curves = pd.concat([curve.assign(path="a"), curve.assign(path="b", eval_return_mean=-60.0)])
    table = curve_statistics(per_job_curve_stats(curves, ok))
    row = table.iloc[0]
    assert (row.n, row.n_reached, row.steps_to_threshold_median) == (2, 1, math.inf)  # 300 and never
    assert row.final_score_std == pytest.approx(np.std([0.85, 0.4], ddof=1))
    assert (row.initial_score_min, row.initial_score_mean, row.initial_score_max) == pytest.approx((0.1, 0.25, 0.4))


def test_markdown_table_escapes_cells():
    table = markdown_table(pd.DataFrame({"error": ["a | b\nc"], "x": [float("nan")]}))
    assert "a \\| b c" in table and "n/a" in table


# -- reports from a real sweep -----------------------------------------------------------------------
COMMITTED = REPO / "reports" / "data"


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    """texb and oracle, seeds 0 and 1: four committed jobs of pendulum-paper (a real sweep's output, as a user's
    archive holds it) and their demonstrations, in a folder of their own. The current trainer's output is read
    by the report in tests/test_sweep.py's five-method sweep."""
    root = tmp_path_factory.mktemp("report_sweep")
    for method in ("texb", "oracle"):
        for seed in (0, 1):
            job = COMMITTED / "pendulum-paper" / f"env=pendulum,experiment=paper,method={method},seed={seed}"
            shutil.copytree(job, root / "sweep" / job.name)
            demos = f"{(job / 'demos.sha256').read_text().strip()}.npz"
            (root / "demos").mkdir(exist_ok=True)
            shutil.copy(COMMITTED / "demos" / demos, root / "demos" / demos)
    return root / "sweep"


def _read(out: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(out / name)


@pytest.mark.slow
def test_report_cli_on_a_real_sweep(sweep, tmp_path):
    out = tmp_path / "report"
    args = [sys.executable, "-m", "irlbench.report", str(sweep), "--out", str(out), "--reps", str(REPS)]
    proc = subprocess.run(
        args, cwd=tmp_path, check=False, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)}
    )
    assert proc.returncode == 0, proc.stderr
    for name in (
        "report.md",
        "jobs.csv",
        "final_performance.csv",
        "reward_recovery.csv",
        "aggregate.csv",
        "env_variants.csv",
        "figures/learning_curves_pendulum.png",
        "figures/learning_curves_pendulum.pdf",
        "figures/reward_landscapes_pendulum.png",
        "figures/reward_landscapes_pendulum.pdf",
    ):
        assert (out / name).is_file(), name
    jobs = _read(out, "jobs.csv")
    assert sorted(zip(jobs["method"], jobs["seed"])) == [("oracle", 0), ("oracle", 1), ("texb", 0), ("texb", 1)]
    final = _read(out, "final_performance.csv")
    assert sorted(final["method"]) == ["oracle", "texb"] and (final["n"] == 2).all()
    recovery = _read(out, "reward_recovery.csv")
    assert len(recovery) == 4 * 3  # every job with reward.pt, on the uniform, expert and agent states
    oracle = recovery[recovery["method"] == "oracle"]
    assert np.allclose(oracle["pearson"], 1.0, atol=1e-5) and np.allclose(oracle["epic"], 0.0, atol=1e-3)
    aggregate = _read(out, "aggregate.csv")
    assert sorted(aggregate["method"]) == ["oracle", "texb"]
    assert (aggregate["ci_low"] <= aggregate["iqm_normalized_score"]).all()
    assert (aggregate["iqm_normalized_score"] <= aggregate["ci_high"]).all()
    report = (out / "report.md").read_text()
    # paths below the working folder are shown relative to it; others stay absolute
    assert f"python -m irlbench.report {sweep} --out report " in report and f"`{sweep}`" in report
    for heading in (
        "## 1. Jobs",
        "## 2. Learning curves",
        "## 3. Reward landscapes",
        "## 4. Reward recovery",
        "## 5. Final performance",
        "P(texb > oracle)",
        "## 8. The paper's claims",
        "conf/claims/pendulum.yaml` at revision",
        "_(no verdict: no variant set holds a rule's subject",  # texb and the oracle: no competitor
        "stratified percentile bootstrap, exact",
        "### Training in a changed env",
        "_(no learned-reward method trained with env options of its own",
    ):
        assert heading in report


def _add_job(sweep_dir: Path, template: Path, **changes) -> Path:
    """A job folder copied from ``template`` whose summary.json says what ``changes`` say."""
    job = sweep_dir / f"crafted_{changes['status']}"
    shutil.copytree(template, job)
    summary = json.loads((job / "summary.json").read_text())
    summary.update(changes)
    summary.pop("final")
    for artifact in ("reward.pt", "eval_rollouts.npz", "policy.zip"):
        (job / artifact).unlink(missing_ok=True)
    (job / "summary.json").write_text(json.dumps(summary))
    return job


@pytest.mark.slow
def test_report_lists_failed_and_diverged_jobs_from_several_folders(sweep, tmp_path):
    extra = tmp_path / "extra_sweep"
    template = next(sweep.glob("**/summary.json")).parent
    _add_job(extra, template, status="failed", seed=7, error="RuntimeError: simulated crash")
    _add_job(
        extra, template, status="diverged", seed=8, error="learned reward is not finite", diverged_at_timestep=2048
    )
    report = build_report([sweep, extra], tmp_path / "out", reps=REPS).read_text()
    assert "RuntimeError: simulated crash" in report and "learned reward is not finite" in report
    assert "6 jobs: 4 ok, 1 diverged, 1 failed." in report
    final = _read(tmp_path / "out", "final_performance.csv")
    assert (final["n"] == 2).all()  # only ok jobs enter statistics


@pytest.mark.slow
def test_report_of_a_sweep_where_every_job_failed(sweep, tmp_path):
    only_failed = tmp_path / "failed_sweep"
    job = _add_job(only_failed, next(sweep.glob("**/summary.json")).parent, status="failed", error="OSError: x")
    summary = json.loads((job / "summary.json").read_text())
    summary.pop("reference")  # a job that failed before its reference levels were measured
    (job / "summary.json").write_text(json.dumps(summary))
    report = build_report([only_failed], tmp_path / "out", reps=REPS).read_text()
    assert "OSError: x" in report and "1 jobs: 0 ok, 0 diverged, 1 failed." in report


@pytest.mark.slow
def test_report_refuses_to_replace_a_folder_that_is_not_a_report(sweep, tmp_path):
    (tmp_path / "precious.txt").write_text("keep me")
    with pytest.raises(ReportError, match="not a report folder"):
        build_report([sweep], tmp_path, reps=REPS)
    assert (tmp_path / "precious.txt").read_text() == "keep me"


@pytest.mark.slow
def test_hydra_callback_builds_the_sweep_report_and_never_raises(sweep, tmp_path, caplog):
    copy = tmp_path / "sweep"
    shutil.copytree(sweep, copy)
    shutil.copytree(sweep.parent / "demos", tmp_path / "demos")
    BuildReport().on_multirun_end(OmegaConf.create({"hydra": {"sweep": {"dir": str(copy)}}}))
    assert (copy / "report" / "report.md").is_file()
    with caplog.at_level(logging.ERROR):
        BuildReport().on_multirun_end(OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path / "empty")}}}))
    assert "could not build the sweep report" in caplog.text


def test_ablation_variants_are_labelled_not_pooled():
    from irlbench.report.variant import variant_label

    assert variant_label("texb", ["method=texb", "seed=0", "env=pendulum"]) == "texb"
    assert variant_label("texb", ["method.alpha=0.2", "seed=1", "demos.cache_dir=/tmp/x"]) == "texb[alpha=0.2]"
    assert (
        variant_label("gail", ["demos.n_trajectories=5", "method.use_action=true"])
        == "gail[n_trajectories=5, use_action=true]"
    )
    # a tuned config (conf/method/tuned/<env>/<method>.yaml) is its own variant, beside the default's
    assert variant_label("gail", ["method=tuned/pendulum/gail", "seed=3"]) == "gail[tuned/pendulum]"
    assert (
        variant_label("gail", ["seed=1", "method=tuned/pendulum/gail", "method.hidden_size=64"])
        == "gail[tuned/pendulum, hidden_size=64]"
    )


def test_the_published_halfcheetah_gail_has_the_label_its_claims_name():
    from irlbench.report.variant import variant_label

    # conf/claims/halfcheetah.yaml names gail[use_action=true]: the state-action D in experiment halfcheetah, whose
    # published discriminator settings (conf/method_experiment/gail_halfcheetah.yaml) are the defaults there
    published = ["experiment=halfcheetah", "method=gail", "method.use_action=true", "method.demo_batch_size=8192"]
    assert variant_label("gail", [*published, "seed=3"]) == "gail[use_action=true]"
    assert variant_label("gail", ["experiment=halfcheetah", "method=gail", "seed=3"]) == "gail"
    # elsewhere the published batch is a setting of its own
    assert variant_label("gail", ["experiment=paper", "method.demo_batch_size=8192"]) == "gail[demo_batch_size=8192]"


def test_a_setting_that_restates_its_default_makes_no_variant():
    from irlbench.report.variant import variant_label

    # TEXB's alpha defaults to 0.05; Pendulum's demos to 10 trajectories, TIAGo's to 100
    assert variant_label("texb", ["env=pendulum", "method=texb", "method.alpha=0.05", "seed=2"]) == "texb"
    assert variant_label("texb", ["env=pendulum", "method.alpha=0.5", "seed=2"]) == "texb[alpha=0.5]"
    assert variant_label("gail", ["env=pendulum", "demos.n_trajectories=10", "seed=0"]) == "gail"
    assert variant_label("gail", ["env=tiago_reach", "demos.n_trajectories=10"]) == "gail[n_trajectories=10]"
    # the default of the composed config, the experiment's included: smoke records 4 demonstrations
    assert variant_label("texb", ["experiment=smoke", "demos.n_trajectories=4"]) == "texb"
    # a setting that no longer composes is kept: the report cannot tell what it restated
    assert variant_label("texb", ["method.no_such_key=1"]) == "texb[no_such_key=1]"


def test_a_shifted_env_variant_is_drawn_in_its_base_colour():
    from irlbench.report.variant import Variant

    texb, shift = Variant("texb"), (("env.kwargs.m", "1.2"),)
    shifted = Variant("transfer", env_options=shift, source=texb)
    assert shifted.label == "transfer[texb][env.kwargs.m=1.2]"
    assert shifted.env_base == Variant("transfer", source=texb) and shifted.env_options_text == "env.kwargs.m=1.2"
    noisy = Variant("gail", env_options=(("env.kwargs.obs_noise_std", "0.1"),), protocol=2)
    assert noisy.env_base == Variant("gail", protocol=2) and noisy.env_base.label == "gail (protocol 2)"
    mixed = Variant("texb", settings=(("alpha", "0.2"),), env_options=shift)
    for variant in (mixed, Variant("exbal", settings=(("features", "raw"),))):
        assert variant.env_base is None  # more than the env differs, or not the env at all
    transfers = [shifted, Variant("transfer", source=Variant("gail")), Variant("transfer", source=texb)]
    colors = plots.method_colors([*transfers, Variant("transfer", env_options=shift, source=Variant("oracle"))])
    assert colors["transfer[texb][env.kwargs.m=1.2]"] == colors["transfer[texb]"] != colors["transfer[gail]"]
    assert colors["transfer[oracle][env.kwargs.m=1.2]"] == (0.0, 0.0, 0.0)


def test_every_setting_that_can_change_a_result_makes_a_variant():
    from irlbench.report.variant import variant_label

    overrides = [
        "experiment=paper",
        "ppo.learning_rate=0.001",
        "env.kwargs.n_substeps=10",
        "logger=wandb",
        "logger.wandb.mode=online",
        "torch_threads=2",
        "sweep_name=x",
        "experiment.total_timesteps=500",
    ]
    assert (
        variant_label("oracle", overrides)
        == "oracle[env.kwargs.n_substeps=10, experiment.total_timesteps=500, ppo.learning_rate=0.001]"
    )


@pytest.mark.slow
def test_target_method_of_the_improvement_probabilities(sweep, tmp_path):
    report = build_report([sweep], tmp_path / "out", reps=REPS, target="oracle").read_text()
    assert "### Probability of improvement of oracle" in report and "P(oracle > texb)" in report
    assert "--target oracle" in report  # the regenerate command keeps it


def test_robustness_figure_draws_an_env_variant_hollow_in_its_base_colour(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, stem: figures.append(fig) or [])
    rows = [
        (method, perturbation, level, score)
        for method, score in (("texb", 0.8), ("texb[env.kwargs.obs_noise_std=0.1]", 0.6))
        for perturbation, level in (("nominal", 0.0), ("obs_noise_std", 0.1))
    ]
    table = pd.DataFrame(rows, columns=["method", "perturbation", "level", "iqm_score"]).assign(
        ci_low=lambda t: t["iqm_score"] - 0.1, ci_high=lambda t: t["iqm_score"] + 0.1, n_runs=3
    )
    variants = {label: label_variant(label) for label in table["method"]}
    plots.plot_robustness("pendulum", table, tmp_path / "robustness", variants)
    lines = {bars.get_label(): bars.lines[0] for bars in figures[0].axes[0].containers}  # errorbar's data line
    base, variant = lines["texb (n=3)"], lines["texb[env.kwargs.obs_noise_std=0.1] (n=3)"]
    assert base.get_color() == variant.get_color()
    assert variant.get_markerfacecolor() == "white" and base.get_markerfacecolor() != "white"
