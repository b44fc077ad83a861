"""Labels and the job table: what each job is called in the report, and one row per job.

A job's label is its method plus every setting that can change a result (``variant_label``), so the
variants of a sweep are compared, never pooled. Rows come from ``load.JobRecord`` (never from files).
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.config import RESULT_NEUTRAL_KEYS
from irlbench.report.defaults import restates_default
from irlbench.report.paths import readable

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

REFERENCE_KEYS = ("expert_return_mean", "expert_success_rate", "random_return_mean", "random_success_rate")
SUMMARY_KEYS = (
    "method",
    "env",
    "seed",
    "experiment",
    "status",
    "error",
    "diverged_at_timestep",
    "timesteps_done",
    "total_timesteps",
    "wall_time_s",
    "config_hash",
    "git_revision",
    "protocol_version",
)
SOURCE_COLUMNS = ("source", "source_config_hash", "source_path")  # transfer jobs: the job whose reward they train on
JOB_COLUMNS = (
    *SUMMARY_KEYS,
    "algorithm",
    *REFERENCE_KEYS,
    "final_return",
    "final_return_std",
    "final_success_rate",
    "path",
    *SOURCE_COLUMNS,
)
REFERENCE_METHOD = "oracle"  # PPO on the true reward: a reference level, not a baseline
TRANSFER_REFERENCE = f"{TRANSFER}[{REFERENCE_METHOD}]"  # a fresh agent on the oracle's reward.pt: the true reward
REFERENCE_LABELS = (REFERENCE_METHOD, TRANSFER_REFERENCE)  # references in every table, figure and sentence
PROTOCOL_SUFFIX = re.compile(r" \(protocol \d+\)$")  # the label of jobs of an older protocol in a report
TRANSFER_KEYS = ("transfer", "method.reward")  # which source a transfer job trains on: its label says it instead
IDENTITY_KEYS = ("method", "env", "seed", "experiment")  # what a job is, reported in their own columns
SHORT_PREFIXES = ("method.", "demos.")  # shown without their group: texb[alpha=0.2]


def is_reference(label: str) -> bool:
    """Whether a label is a reference, never a learned reward: the oracle in any variant, and the transfer
    of the oracle's reward (any source variant, any setting of its own, e.g. a shifted env), of any protocol."""
    base = PROTOCOL_SUFFIX.sub("", label)
    variants = (f"{REFERENCE_METHOD}[", f"{TRANSFER_REFERENCE}[", f"{TRANSFER}[{REFERENCE_METHOD}[")
    return base in REFERENCE_LABELS or base.startswith(variants)


ENV_OPTIONS_GROUP = re.compile(r"^(?P<base>.+)\[(?P<settings>env\.kwargs\.[^\[\]]*)\]$")  # "<label>[env.kwargs...]"


def split_env_variant(label: str) -> tuple[str, str | None]:
    """(the label this one differs from by env options alone, those options): ``transfer[texb][env.kwargs.m=1.2]``
    -> (``transfer[texb]``, ``env.kwargs.m=1.2``), ``texb[env.kwargs.obs_noise_std=0.1]`` -> (``texb``, ...), the
    protocol suffix kept on the base; (label, None) where the last settings are not all env options
    (``texb[alpha=0.2, env.kwargs.m=1.2]``) or there are none."""
    suffix = PROTOCOL_SUFFIX.search(label)
    match = ENV_OPTIONS_GROUP.match(PROTOCOL_SUFFIX.sub("", label))
    if match is None or not all(s.startswith("env.kwargs.") for s in match["settings"].split(", ")):
        return label, None
    return match["base"] + (suffix.group() if suffix else ""), match["settings"]


def is_transfer(label: str) -> bool:
    """Whether a label is a reward-transfer job's: a fresh agent on another job's frozen reward."""
    return label.startswith(f"{TRANSFER}[")


def named(label: str) -> str:
    """A label as a summary sentence or ranking names it: references say so."""
    return f"{label} (reference)" if is_reference(label) else label


def _changes_results(key: str) -> bool:
    return not any(key == neutral or key.startswith(neutral + ".") for neutral in RESULT_NEUTRAL_KEYS)


def variant_label(method: str, overrides: list[str]) -> str:
    """``method``, plus every command-line setting that can change a result (``texb[alpha=0.2]``,
    ``oracle[ppo.learning_rate=0.001]``), so that the variants of a sweep are compared, never pooled. A setting
    that restates its default (``method.alpha=0.05`` for TEXB) is no variant: the job is the defaults' job.
    Overrides of a group option (``method=``, ``env=``, ``experiment=``) are the job's identity, except a
    ``method=`` option other than the method's own YAML, which leads the label: ``method=tuned/pendulum/texb``
    gives ``texb[tuned/pendulum]``, so tuned and default configs are compared, never pooled."""
    settings, config_option = [], None
    for override in overrides:
        if "=" not in override:
            continue
        key, value = override.split("=", 1)
        key = key.lstrip("+~")
        if key == "method" and value != method:  # another YAML of this method: its defaults differ
            config_option = value.removesuffix(f"/{method}")
        elif key not in IDENTITY_KEYS and _changes_results(key) and not restates_default(override, tuple(overrides)):
            settings.append((key.split(".", 1)[1] if key.startswith(SHORT_PREFIXES) else key, value))
    labels = ([config_option] if config_option else []) + [f"{k}={v}" for k, v in sorted(settings)]
    return method if not labels else f"{method}[{', '.join(labels)}]"


def _key(override: str) -> str:
    return override.split("=", 1)[0].lstrip("+~")


def source_variant(source: dict) -> str:
    """The variant label of a transfer job's source, from its ``method_details["source"]``."""
    return variant_label(str(source.get("method", "unknown")), source.get("overrides") or [])


def transfer_label(source: str, overrides: list[str]) -> str:
    """``transfer[<source variant>]`` (e.g. ``transfer[texb]``, ``transfer[texb[alpha=0.2]]``), plus the transfer
    job's own result-changing settings: transfers of different sources' methods are never pooled."""
    own = [o for o in overrides if _key(o) not in TRANSFER_KEYS and o.lstrip("+~") != f"method={TRANSFER}"]
    return variant_label(f"{TRANSFER}[{source}]", own)


def job_row(record: JobRecord) -> dict:
    """One row of the jobs table (columns ``JOB_COLUMNS``): ``method`` is the label, ``algorithm`` the
    registry name."""
    summary = record.summary
    row = {key: getattr(summary, key) for key in SUMMARY_KEYS}
    final = summary.final or {}
    row.update(
        method=record.label,
        algorithm=summary.method,
        **{key: getattr(summary.reference, key) if summary.reference else math.nan for key in REFERENCE_KEYS},
        final_return=final.get("eval_return_mean", math.nan),
        final_return_std=final.get("eval_return_std", math.nan),
        final_success_rate=final.get("eval_success_rate", math.nan),
        path=readable(record.path),
        source=record.source.label if record.source else None,
        source_config_hash=record.source.config_hash if record.source else None,
        source_path=record.source.path if record.source else None,
    )
    return row


def jobs_table(records: list[JobRecord]) -> pd.DataFrame:
    """One row per record, in the records' order (env, label, seed, path)."""
    jobs = pd.DataFrame([job_row(r) for r in records], columns=list(JOB_COLUMNS))
    return jobs.astype({"seed": int, "wall_time_s": float, **{key: float for key in REFERENCE_KEYS}})


def ok_jobs(jobs: pd.DataFrame) -> pd.DataFrame:
    """Only finished jobs enter statistics: diverged/failed ones have no final result."""
    return jobs[jobs["status"] == "ok"].reset_index(drop=True)


def curves_table(records: list[JobRecord]) -> pd.DataFrame:
    """Long table of every evaluation of ``records``: metrics.csv rows + method (the label), env, seed, path."""
    frames = [
        r.metrics.assign(method=r.label, env=r.summary.env, seed=r.summary.seed, path=readable(r.path))
        for r in records
        if not r.metrics.empty
    ]
    if not frames:
        return pd.DataFrame(columns=["method", "env", "seed", "path", "timesteps", "eval_return_mean"])
    return pd.concat(frames, ignore_index=True)
