"""In-process composition of the real Hydra config, for tests that need a RunConfig."""

from __future__ import annotations

from hydra import compose, initialize_config_dir

from irlbench.config import RunConfig, to_run_config
from irlbench.run import config_dir


def compose_run(*overrides: str) -> RunConfig:
    with initialize_config_dir(config_dir=config_dir(), version_base="1.3"):
        cfg = compose("config", overrides=["experiment=smoke", "progress_bar=false", *overrides])
    return to_run_config(cfg)
