"""The report: tables computed from the loaded jobs (``load.JobRecord``; no table opens a file), a
generated summary, report.md (``templates/report.md.j2``) + figures + CSVs.

Everything is written into a staging folder beside ``out_dir`` and moved into place at the end,
so a reader never sees a half-built report and a failed build leaves the previous one intact.
"""

from __future__ import annotations

import math
import os
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.envs import ENVS
from irlbench.errors import InputError
from irlbench.evaluation import PROTOCOL_VERSION
from irlbench.report import (
    claims,
    curve_panels,
    curve_stats,
    env_variants,
    headline,
    headline_plots,
    intervals,
    pictures,
    plots,
    provenance,
    recovery,
    robustness,
    stats,
    transfer,
)
from irlbench.report.collect import (
    REFERENCE_LABELS,
    TRANSFER_REFERENCE,
    curves_table,
    is_reference,
    is_transfer,
    jobs_table,
    named,
    ok_jobs,
)
from irlbench.report.load import JobRecord, load_records
from irlbench.report.paths import readable
from irlbench.summary import STATUSES

JOB_TABLE_COLUMNS = ["method", "env", "seed", "experiment", "status", "timesteps_done", "wall_time_s"]
PROBLEM_COLUMNS = ["method", "env", "seed", "status", "diverged_at_timestep", "error", "path"]


class ReportError(InputError):
    """The report cannot be built from these inputs (no jobs, unsafe output folder)."""


@dataclass
class Tables:
    """Everything the report states, computed from the loaded jobs alone."""

    records: list[JobRecord]  # every job, sorted as ``jobs``
    jobs: pd.DataFrame
    final_performance: pd.DataFrame
    aggregate: pd.DataFrame
    probability_of_improvement: pd.DataFrame
    recovery_per_job: pd.DataFrame
    reward_recovery: pd.DataFrame
    landscape_jobs: list[JobRecord]  # per env with a landscape, the job per method its figure shows
    transfer: pd.DataFrame  # reward transfer: transfer[<source>] jobs vs their sources (transfer.transfer_table)
    curve_stats: pd.DataFrame  # per env and method: learning-curve statistics (curve_stats.curve_statistics)
    claims: pd.DataFrame  # the paper's claims, one verdict per rule and variant set (claims.claims_table)
    claims_files: list[tuple[str, Path, str]]  # per env with a rules file: env, file, its git revision
    robustness_scores: pd.DataFrame  # per job, perturbation and level: scores (robustness.robustness_scores)
    robustness: pd.DataFrame  # per env, label, perturbation and level: IQM score with CI (robustness.robustness_table)
    env_variants: pd.DataFrame  # trained in a changed env vs nominal, same seeds (env_variants.variant_table)
    provenance: pd.DataFrame  # per env, each combination of package versions and platform (provenance.provenance_table)
    target: str  # the method whose probability of improvement over the others is reported
    headline_labels: dict[str, list[str]]  # per env: the defaults set and the references (headline.headline_labels)
    improvement_matrix: pd.DataFrame  # P(row > column) over headline_labels (stats.probability_of_improvement_matrix)
    headline: pd.DataFrame | None = None  # the first screen's table (headline.headline_table), from the tables above

    @property
    def problems(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] != "ok"][PROBLEM_COLUMNS]

    @property
    def ok_records(self) -> list[JobRecord]:
        return [r for r in self.records if r.ok]


def compute_tables(
    records: list[JobRecord],
    reps: int = intervals.DRAWS,
    target: str = stats.TARGET_METHOD,
    claims_dir: Path | None = None,
) -> Tables:
    """Every table of the report from ``records``; ``claims_dir``: the folder of ``<env>.yaml`` claims files
    (default: the packaged conf/claims)."""
    jobs = jobs_table(records)
    ok = ok_jobs(jobs)
    finished = [r for r in records if r.ok]
    per_job = recovery.recovery_table(finished)
    per_job_curves = curve_stats.per_job_curve_stats(curves_table(finished), ok)
    aggregate = stats.aggregate_iqm(ok, reps)
    robustness_scores = robustness.robustness_scores(finished)
    headline_labels = headline.headline_labels(ok, aggregate)
    tables = Tables(
        records=records,
        jobs=jobs,
        final_performance=stats.final_performance(ok),
        aggregate=aggregate,
        probability_of_improvement=stats.probability_of_improvement(ok, target, reps=reps),
        recovery_per_job=per_job,
        reward_recovery=recovery.recovery_summary(per_job),
        landscape_jobs=plots.landscape_records(finished),
        transfer=transfer.transfer_table(ok, transfer.source_jobs(records), reps),
        curve_stats=curve_stats.curve_statistics(per_job_curves),
        claims=claims.claims_table(ok, per_job_curves, aggregate, claims_dir or claims.claims_dir(), recovery=per_job),
        claims_files=claims.rules_files(list(ok["env"].unique()), claims_dir or claims.claims_dir()),
        robustness_scores=robustness_scores,
        robustness=robustness.robustness_table(robustness_scores, reps),
        env_variants=env_variants.variant_table(ok, reps),
        provenance=provenance.provenance_table([r.summary for r in records]),
        target=target,
        headline_labels=headline_labels,
        improvement_matrix=stats.probability_of_improvement_matrix(ok, headline_labels, reps),
    )
    tables.headline = headline.headline_table(ok, aggregate, tables.transfer, tables.robustness, tables.claims, reps)
    return tables


# -- generated summary ---------------------------------------------------------------------------
def _ci(row) -> str:
    return f"[{row.ci_low:.2f}, {row.ci_high:.2f}]"


def _names(labels) -> str:
    return ", ".join(named(label) for label in labels)


def _learning(labels: pd.Series) -> pd.Series:
    """Which labels are learned-reward methods trained directly: neither references nor transfer jobs."""
    return ~labels.map(is_reference) & ~labels.map(is_transfer)


def _untrained_level(env: str, aggregate: pd.DataFrame, curve_table: pd.DataFrame) -> list[str]:
    """Where each learned-reward method ends against the untrained policy: the range of the score at step 0
    over the learned-reward methods' jobs, and the methods whose final IQM does not rise above its top."""
    curves = curve_table[(curve_table["env"] == env) & _learning(curve_table["method"])].dropna(
        subset=["initial_score_min", "initial_score_max"]
    )
    if curves.empty:
        return []
    low, high = curves["initial_score_min"].min(), curves["initial_score_max"].max()
    rows = aggregate[(aggregate["env"] == env) & aggregate["method"].isin(curves["method"])]
    stuck = rows[rows["iqm_normalized_score"] <= high]["method"].tolist()
    line = (
        f"The untrained policy on {env} (the evaluation at step 0 of each learned-reward job) scores "
        f"{low:.2f} to {high:.2f}; "
    )
    if stuck:
        return [line + f"final IQM at or below {high:.2f}: {_names(stuck)}."]
    return [line + "every learned-reward method's final IQM is above it."]


def _recovery_summary(reward_recovery: pd.DataFrame) -> list[str]:
    uniform = reward_recovery[
        (reward_recovery["state_set"] == "uniform") & ~reward_recovery["method"].map(is_reference)
    ].dropna(subset=["epic_mean"])
    lines = []
    for env, rows in uniform.groupby("env", sort=True):
        best = rows.sort_values("epic_mean").iloc[0]
        lines.append(
            f"Closest learned reward to the true one on {env} (uniform states; references excluded): {best.method}, "
            f"EPIC {best.epic_mean:.3f}, Pearson {best.pearson_mean:.2f} (n={best.n})."
        )
    return lines


PROTOCOL_CHANGES = {  # what each evaluation protocol version changed (irlbench.evaluation, docs/protocol.md)
    2: "fixed the evaluation episodes and put every method in one training loop",
    3: "gave each seed its own evaluation episodes and 50 final episodes, reference levels on the final ones",
}


def _data_warnings(jobs: pd.DataFrame) -> list[str]:
    lines = []
    runs = ok_jobs(jobs).groupby(["env", "method"]).size()
    few = runs[runs < stats.MIN_INTERVAL_RUNS]
    if len(few):
        cells = ", ".join(f"{method} on {env} (n={n})" for (env, method), n in few.items())
        lines.append(
            f"Warning: fewer than {stats.MIN_INTERVAL_RUNS} finished runs for {cells}; with so few runs the "
            "bootstrap intervals understate the uncertainty, and no verdict compares them."
        )
    if jobs["experiment"].nunique() > 1:
        pooled = ", ".join(sorted(jobs["experiment"].unique()))
        lines.append(f"Warning: jobs of several experiments are pooled ({pooled}).")
    for version, old in jobs[jobs["protocol_version"] < PROTOCOL_VERSION].groupby("protocol_version"):
        revisions = ", ".join(sorted({str(rev)[:7] for rev in old["git_revision"]}))
        changes = "; ".join(f"version {v} {PROTOCOL_CHANGES[v]}" for v in range(version + 1, PROTOCOL_VERSION + 1))
        lines.append(
            f"Warning: {len(old)} of {len(jobs)} jobs ran under evaluation protocol version {version} "
            f"(revisions {revisions}), older than this irlbench's {PROTOCOL_VERSION} ({changes}); their numbers "
            "are not comparable with later runs."
        )
    stale = provenance.stale_revisions([str(rev) for rev in jobs["git_revision"]])
    if stale:
        shown = ", ".join(dict.fromkeys(rev[:7] for rev in stale))  # a revision once, dirty or not
        lines.append(
            f"Warning: jobs of revisions {shown} ran on training and evaluation code that has changed since "
            f"(`git diff {stale[0][:7]} -- {shlex.join(provenance.RESULT_CODE)}`): whether this irlbench gives "
            "their numbers is not checked; rerun the sweep to compare with it."
        )
    if jobs["protocol_version"].nunique() > 1:
        lines.append(
            "Jobs of several evaluation protocol versions: no statistic pools them; jobs older than the newest "
            "version here are labelled `<label> (protocol <version>)`."
        )
    ok = ok_jobs(jobs)
    duplicated = ok[ok.duplicated(["method", "env", "seed", "experiment"], keep=False)]
    if len(duplicated):  # counted twice in every statistic
        keys = sorted({f"{r.method}/{r.env}/seed {r.seed}" for r in duplicated.itertuples()})
        lines.append(f"Warning: the same method/env/seed finished in several job folders: {', '.join(keys)}.")
    return lines


def _one_bullet(lines: list[str]) -> list[str]:
    return [" ".join(lines)] if lines else []


def summary_lines(tables: Tables) -> list[str]:
    """The text summary, produced from the tables (no hand-written claims): one bullet per kind of statement,
    every env and label inside it, so there are never more than ``headline.MAX_BULLETS``."""
    jobs, problems = tables.jobs, tables.problems
    counts = jobs["status"].value_counts()
    shown = [s for s in STATUSES if s != "interrupted" or counts.get(s, 0)]  # interrupted: only where some are
    lines = [f"{len(jobs)} jobs: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in shown) + "."]
    lines += headline.summary_bullets(tables.aggregate, tables.improvement_matrix, tables.headline_labels)
    envs = sorted(tables.headline_labels)
    lines += _one_bullet([line for env in envs for line in _untrained_level(env, tables.aggregate, tables.curve_stats)])
    lines += _one_bullet(_recovery_summary(tables.reward_recovery))
    lines += transfer.summary_lines(tables.transfer)
    lines += _one_bullet(env_variants.summary_lines(tables.env_variants))
    if len(problems):
        shown = [f"{j.method} on {j.env}, seed {j.seed} ({j.status})" for j in problems.itertuples()]
        jobs_word = "job" if len(problems) == 1 else "jobs"
        lines.append(f"{len(problems)} {jobs_word} did not finish (errors in section 1): {', '.join(shown)}.")
    warnings = _data_warnings(jobs) + provenance.rerecorded_demonstrations(tables.records)
    return lines + _one_bullet([*warnings, provenance.provenance_line(tables.provenance)])


# -- markdown --------------------------------------------------------------------------------------
def _cell(value) -> str:
    if isinstance(value, (float, np.floating)):
        if math.isnan(value):
            return "n/a"
        return f"{value:.1f}" if abs(value) >= 100 else f"{value:.3f}"
    if value is None:
        return ""
    return " ".join(str(value).split()).replace("|", "\\|")


def markdown_table(df: pd.DataFrame) -> str:
    if df.empty:
        return "_(none)_"
    lines = ["| " + " | ".join(df.columns) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def _pm(mean, std) -> str:
    return f"{_cell(mean)} ± {_cell(std)}"


def _performance_view(final: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": final["env"],
            "method": final["method"],
            "n": final["n"],
            "return (mean ± std)": [_pm(m, s) for m, s in zip(final["return_mean"], final["return_std"])],
            "return IQM": final["return_iqm"],
            "norm. score mean": final["normalized_score_mean"],
            "norm. score IQM": final["normalized_score_iqm"],
            "success rate": final["success_rate_mean"],
            "wall time (s)": final["wall_time_s_mean"],
        }
    )


def _curve_stats_view(table: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": table["env"],
            "method": table["method"],
            "n": table["n"],
            f"steps to {curve_stats.THRESHOLD:g} (median, reached)": [
                curve_stats.steps_text(*row)
                for row in zip(table["steps_to_threshold_median"], table["n_reached"], table["n"])
            ],
            f"score at {curve_stats.EARLY_FRACTION:.0%} of budget": [
                _pm(m, s) for m, s in zip(table["early_score_mean"], table["early_score_std"])
            ],
            "early dip": table["early_dip_mean"],
            "late drops": table["late_drops_mean"],
            "largest fall": table["largest_fall_mean"],
            "final below peak": table["final_below_peak_mean"],
            "score at step 0": table["initial_score_mean"],
            "reward/step first eval": table["initial_reward_per_step_mean"],
            "reward/step last eval": table["final_reward_per_step_mean"],
            "final score std": table["final_score_std"],
        }
    )


def _aggregate_view(aggregate: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": aggregate["env"],
            "method": aggregate["method"],
            "n runs": aggregate["n_runs"],
            "IQM norm. score": aggregate["iqm_normalized_score"],
            "95% CI": [_ci(r) for r in aggregate.itertuples()],
        }
    )


def _improvement_view(poi: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": poi["env"],
            "P(X > Y)": [f"P({x} > {y})" for x, y in zip(poi["method"], poi["over"])],
            "n (X, Y)": [f"{a}, {b}" for a, b in zip(poi["n_runs"], poi["n_runs_over"])],
            "probability": poi["probability_of_improvement"],
            "95% CI": [_ci(r) for r in poi.itertuples()],
        }
    )


def _recovery_view(summary: pd.DataFrame) -> pd.DataFrame:
    view = summary[["env", "method", "state_set", "n"]].copy()
    for metric in ("pearson", "spearman", "epic"):
        view[metric] = [_pm(m, s) for m, s in zip(summary[f"{metric}_mean"], summary[f"{metric}_std"])]
    return view


def _transfer_view(table: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": table["env"],
            "transfer": table["method"],
            "n": table["n_runs"],
            "IQM norm. score": table["iqm_normalized_score"],
            "95% CI": [_ci(r) for r in table.itertuples()],
            "source n": table["n_source_runs"],
            "IQM while learning": table["learning_iqm_normalized_score"],
            "95% CI while learning": [_ci_or_na(r.learning_ci_low, r.learning_ci_high) for r in table.itertuples()],
            "verdict": table["verdict"],
            "vs. while learning": table["versus_learning"],
        }
    )


def _env_variants_view(table: pd.DataFrame) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "env": table["env"],
            "trained with": table["env_options"],
            "method": table["method"],
            "seeds": table["seeds"],
            "IQM norm. score": table["iqm_normalized_score"],
            "95% CI": [_ci(r) for r in table.itertuples()],
            "rank": table["rank"],
            "IQM nominal": table["nominal_iqm_normalized_score"],
            "95% CI nominal": [_ci_or_na(r.nominal_ci_low, r.nominal_ci_high) for r in table.itertuples()],
            "rank nominal": table["nominal_rank"],
            "vs. nominal": table["versus_nominal"],
        }
    )


def _claims_view(table: pd.DataFrame) -> pd.DataFrame:
    view = table[["env", "variant_set", "figure", "quote", "quantity", "values", "verdict", "reason"]].copy()
    postdate = ~table["rules_predate_jobs"].astype(bool)
    view.loc[postdate, "verdict"] = view.loc[postdate, "verdict"] + " (rules postdate these jobs)"
    return view.rename(columns={"variant_set": "variant set", "quote": "statement"})


def _ci_or_na(low, high) -> str:
    return "n/a" if pd.isna(low) else f"[{low:.2f}, {high:.2f}]"


TEMPLATES = jinja2.Environment(
    loader=jinja2.PackageLoader("irlbench.report", "templates"),
    undefined=jinja2.StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
    keep_trailing_newline=True,
    autoescape=False,  # markdown, not HTML
)


def _landscape_panels(tables: Tables, figures: dict) -> list[dict]:
    """Per env of the ok jobs: its landscape's description (None: the env defines none), the job per method
    its figure shows, the figure."""
    panels = []
    for env in sorted({r.summary.env for r in tables.ok_records}):
        landscape = ENVS[env].landscape()
        shown = [r for r in tables.landscape_jobs if r.summary.env == env]
        panels.append(
            {
                "env": env,
                "description": None if landscape is None else landscape.description,
                "shown": ", ".join(f"{r.label}: seed {r.summary.seed}" for r in shown) or "none",
                "figure": figures["landscapes"].get(env),
            }
        )
    return panels


def _coverage(per_job: pd.DataFrame) -> list[tuple[str, int, str]]:
    """Per env: the size and, in the env's own words, the definition of its uniform state set."""
    uniform = per_job[per_job["state_set"] == "uniform"]
    return [
        (env, int(rows["n_states"].iloc[0]), ENVS[env].coverage_description())
        for env, rows in uniform.groupby("env", sort=True)
    ]


def render_markdown(tables: Tables, title: str, sweep_dirs: list[Path], command: str, figures: dict) -> str:
    """report.md: ``templates/report.md.j2`` filled with the tables' numbers and the figures' paths."""
    views = {
        "jobs": markdown_table(tables.jobs[JOB_TABLE_COLUMNS]),
        "problems": markdown_table(tables.problems),
        "curve_stats": markdown_table(_curve_stats_view(tables.curve_stats)),
        "recovery": markdown_table(_recovery_view(tables.reward_recovery)),
        "performance": markdown_table(_performance_view(tables.final_performance)),
        "aggregate": markdown_table(_aggregate_view(tables.aggregate)),
        "improvement": markdown_table(_improvement_view(tables.probability_of_improvement)),
        "transfer": None if tables.transfer.empty else markdown_table(_transfer_view(tables.transfer)),
        "claims": None if tables.claims.empty else markdown_table(_claims_view(tables.claims)),
        "robustness": None if tables.robustness.empty else markdown_table(robustness.wide_view(tables.robustness)),
        "env_variants": None if tables.env_variants.empty else markdown_table(_env_variants_view(tables.env_variants)),
        "headline": markdown_table(headline.headline_view(tables.headline)),
    }
    return TEMPLATES.get_template("report.md.j2").render(
        title=title,
        command=command,
        inputs=[readable(d) for d in sweep_dirs],
        std_note=stats.STD_NOTE,
        summary=summary_lines(tables),
        tables=views,
        figures=figures,
        threshold=f"{curve_stats.THRESHOLD:g}",
        landscapes=_landscape_panels(tables, figures),
        coverage=_coverage(tables.recovery_per_job),
        target=tables.target,
        transfer_label=TRANSFER,
        transfer_reference=TRANSFER_REFERENCE,
        interval_method=intervals.method_note(figures["reps"]),
        references=[f"`{label}`" for label in REFERENCE_LABELS],
        claims_files=[(env, readable(path), revision) for env, path, revision in tables.claims_files],
        min_runs=stats.MIN_RUNS,
        min_interval_runs=stats.MIN_INTERVAL_RUNS,
        picture_methods=pictures.PICTURE_METHODS,
        pictures=figures["pictures"],
        robustness_lines=robustness.half_score_lines(tables.robustness),
        env_variant_lines=env_variants.summary_lines(tables.env_variants),
        half=robustness.HALF,
    )


# -- writing ---------------------------------------------------------------------------------------
def regenerate_command(sweep_dirs: list[Path], out_dir: Path, name: str, reps: int, target: str) -> str:
    args = ["python", "-m", "irlbench.report", *map(readable, sweep_dirs), "--out", readable(out_dir), "--name", name]
    args += ["--reps", str(reps)] if reps != intervals.DRAWS else []
    return shlex.join(args + (["--target", target] if target != stats.TARGET_METHOD else []))


def _write_outputs(tables: Tables, staging: Path, title: str, sweep_dirs: list[Path], command: str, reps: int) -> None:
    figure_dir = staging / "figures"
    figure_dir.mkdir(parents=True)
    tables.jobs.to_csv(staging / "jobs.csv", index=False)
    tables.final_performance.to_csv(staging / "final_performance.csv", index=False)
    tables.recovery_per_job.to_csv(staging / "reward_recovery.csv", index=False)
    tables.reward_recovery.to_csv(staging / "reward_recovery_summary.csv", index=False)
    tables.aggregate.to_csv(staging / "aggregate.csv", index=False)
    tables.probability_of_improvement.to_csv(staging / "probability_of_improvement.csv", index=False)
    tables.transfer.to_csv(staging / "transfer.csv", index=False)
    tables.curve_stats.to_csv(staging / "curve_statistics.csv", index=False)
    tables.claims.to_csv(staging / "claims.csv", index=False)
    tables.robustness.to_csv(staging / "robustness.csv", index=False)
    tables.robustness_scores.to_csv(staging / "robustness_scores.csv", index=False)
    tables.env_variants.to_csv(staging / "env_variants.csv", index=False)
    tables.provenance.to_csv(staging / "provenance.csv", index=False)
    figures = {"curves": {}, "transfer_curves": {}, "landscapes": {}, "robustness": {}, "reps": reps}
    finished = tables.ok_records
    figures["pictures"] = pictures.draw_pictures(finished, figure_dir)
    trained = [r for r in finished if r.source is None]  # transfer jobs: section 6's figure of their own
    figures["curves"] = _plot_curves(trained, tables.jobs, figure_dir, "learning_curves")
    transfers = [r for r in finished if r.source is not None]
    figures["transfer_curves"] = _plot_curves(transfers, tables.jobs, figure_dir, "transfer_learning_curves", trained)
    figures.update(_write_first_screen(tables, staging, figure_dir))
    for env in sorted({r.summary.env for r in tables.landscape_jobs}):
        panels = [r for r in tables.landscape_jobs if r.summary.env == env]
        plots.plot_reward_landscapes(env, panels, figure_dir / f"reward_landscapes_{env}")
        figures["landscapes"][env] = f"figures/reward_landscapes_{env}.png"
    for env, rows in tables.robustness.groupby("env", sort=True):
        plots.plot_robustness(env, rows, figure_dir / f"robustness_{env}")
        figures["robustness"][env] = f"figures/robustness_{env}.png"
    (staging / "report.md").write_text(render_markdown(tables, title, sweep_dirs, command, figures))


def _plot_curves(
    records: list[JobRecord], jobs: pd.DataFrame, figure_dir: Path, prefix: str, defaults: list[JobRecord] | None = None
) -> dict[str, str]:
    """Per env of ``records``: their learning curves, a panel per variant set (``curve_panels``), as
    ``figures/<prefix>_<env>.png``; env -> that path. ``jobs``: the jobs table, for the records' labels and
    reference levels; ``defaults``: the jobs whose curves the panels draw faintly (default: ``records``)."""
    paths = {}
    shown = jobs[jobs["path"].isin({readable(r.path) for r in records + (defaults or [])})]
    faint = curves_table(records if defaults is None else defaults)
    for env, env_curves in curves_table(records).groupby("env", sort=True):
        stem = figure_dir / f"{prefix}_{env}"
        curve_panels.plot_curve_panels(env_curves, shown[shown["env"] == env], env, stem, faint[faint["env"] == env])
        paths[env] = f"figures/{prefix}_{env}.png"
    return paths


def _write_first_screen(tables: Tables, staging: Path, figure_dir: Path) -> dict:
    """headline.csv, probability_of_improvement_matrix.csv and, per env, the headline and matrix figures."""
    tables.headline.to_csv(staging / "headline.csv", index=False)
    tables.improvement_matrix.to_csv(staging / "probability_of_improvement_matrix.csv", index=False)
    success = headline.success_intervals(ok_jobs(tables.jobs))
    figures = {"headline": {}, "improvement_matrix": {}}
    for env, labels in tables.headline_labels.items():
        scores = tables.aggregate[tables.aggregate["env"] == env].set_index("method").loc[labels].reset_index()
        headline_plots.plot_headline(env, scores, success[success["env"] == env], figure_dir / f"headline_{env}")
        figures["headline"][env] = f"figures/headline_{env}.png"
        matrix = tables.improvement_matrix[tables.improvement_matrix["env"] == env]
        headline_plots.plot_improvement_matrix(env, matrix, labels, figure_dir / f"improvement_matrix_{env}")
        figures["improvement_matrix"][env] = f"figures/improvement_matrix_{env}.png"
    return figures


def _check_replaceable(out_dir: Path) -> None:
    """Only an earlier report (or an empty folder) is ever replaced."""
    if out_dir.exists() and any(out_dir.iterdir()) and not (out_dir / "report.md").is_file():
        raise ReportError(f"{out_dir} exists and is not a report folder (no report.md): refusing to replace it")


def build_report(
    sweep_dirs: list[Path],
    out_dir: Path,
    name: str | None = None,
    reps: int = intervals.DRAWS,
    target: str = stats.TARGET_METHOD,
) -> Path:
    """Read every job below ``sweep_dirs`` and write the report into ``out_dir``; returns report.md."""
    sweep_dirs = [Path(d).resolve() for d in sweep_dirs]
    out_dir = Path(out_dir).resolve()
    name = name or sweep_dirs[0].name
    missing = [str(d) for d in sweep_dirs if not d.is_dir()]
    if missing:
        raise ReportError(f"not a folder: {', '.join(missing)}")
    records = load_records(sweep_dirs)
    if not records:
        raise ReportError(f"no job (summary.json) below {', '.join(map(str, sweep_dirs))}")
    _check_replaceable(out_dir)
    tables = compute_tables(records, reps, target)
    command = regenerate_command(sweep_dirs, out_dir, name, reps, target)
    staging = out_dir.with_name(f".{out_dir.name}.partial-{os.getpid()}")
    shutil.rmtree(staging, ignore_errors=True)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    try:
        _write_outputs(tables, staging, f"irlbench report: {name}", sweep_dirs, command, reps)
        old = out_dir.with_name(f".{out_dir.name}.old-{os.getpid()}")
        if out_dir.exists():
            out_dir.replace(old)
        staging.replace(out_dir)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out_dir / "report.md"
