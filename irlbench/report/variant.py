"""What a job is a variant of, as its label says it: the method plus every setting that can change a result.

The variants of a sweep are compared, never pooled: ``texb[alpha=0.2]`` beside ``texb``, ``texb[tuned/pendulum]``
beside both, and ``transfer[<source variant>]`` for a fresh agent trained on another job's frozen reward.
"""

from __future__ import annotations

from irlbench.algos.transfer import TRANSFER
from irlbench.config import RESULT_NEUTRAL_KEYS
from irlbench.report.defaults import restates_default

TRANSFER_KEYS = ("transfer", "method.reward")  # which source a transfer job trains on: its label says it instead
IDENTITY_KEYS = ("method", "env", "seed", "experiment")  # what a job is, reported in their own columns
SHORT_PREFIXES = ("method.", "demos.")  # shown without their group: texb[alpha=0.2]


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
