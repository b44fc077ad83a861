"""``python -m irlbench.tune [overrides]``: run, resume or join the study of one env and method.

Composes ``conf/tune.yaml`` (the groups of ``irlbench.run`` plus ``tune``), validates it into
``TuneRunConfig`` (one-line error before any trial), then runs trials until the study has
``tune.n_trials`` (``irlbench.tune.budget``). Start the same command in several processes, with
``tune.worker=0,1,...`` each, to share the study; re-run it to resume an interrupted one.
"""

from __future__ import annotations

import shlex

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

import irlbench.registry  # stores the method, env, ppo, ... schemas in the ConfigStore
import irlbench.tune.schema  # noqa: F401  (stores tune_run_config)
from irlbench.config import to_run_config
from irlbench.errors import ConfigError, fail
from irlbench.hydra_checks import check_choices
from irlbench.run import config_dir, run_hydra_main

COMMAND = "python -m irlbench.tune"


def command_line(overrides: list[str]) -> str:
    """The command that reproduces the study: this one, without the worker index."""
    kept = [o for o in overrides if not o.startswith("tune.worker=")]
    return " ".join([COMMAND, *map(shlex.quote, kept)])


@hydra.main(config_path=config_dir(), config_name="tune", version_base="1.3")
def main(cfg: DictConfig) -> float | None:
    from irlbench.tune.study import run_study  # after the config is valid: it imports the trainer

    overrides = list(HydraConfig.get().overrides.task)
    try:
        check_choices(HydraConfig.get().runtime.choices, cfg.env.name)
        tuning = to_run_config(cfg)
        study = run_study(tuning, overrides, command_line(overrides))
    except ConfigError as exc:
        fail(exc)
    completed = [t for t in study.trials if t.value is not None]
    return max(t.value for t in completed) if completed else None


if __name__ == "__main__":
    run_hydra_main(main)
