"""Configuration: groups match the registries, bad values fail in one line before training."""

from pathlib import Path

import pytest

from irlbench.envs import ENVS
from irlbench.errors import ConfigError
from irlbench.registry import METHODS
from irlbench.run import config_dir
from tests.helpers import compose_run, method_overrides

CONF = Path(config_dir())


def test_method_group_matches_registry():
    assert {p.stem for p in (CONF / "method").glob("*.yaml")} == set(METHODS)


def test_env_ppo_and_demos_groups_match_registry():
    for group in ("env", "ppo", "demos"):
        assert {p.stem for p in (CONF / group).glob("*.yaml")} == set(ENVS), group


@pytest.mark.parametrize("name", sorted(METHODS))
def test_every_method_composes_with_its_schema(name, tmp_path):
    run = compose_run(f"method={name}", *method_overrides(name, tmp_path))
    assert isinstance(run.method, METHODS[name].config_class) and run.method.name == name


def test_ppo_group_follows_env():
    assert compose_run().ppo.gamma == 0.9  # RL Zoo's Pendulum setting


@pytest.mark.parametrize(
    "override, field",
    [
        ("method.alpha=0", "method.alpha"),
        ("method.alpha=-1", "method.alpha"),
        ("method.updates_per_round=0", "method.updates_per_round"),
        ("method.delta=-0.1", "method.delta"),
        ("method.update_every=0", "method.update_every"),
        ("method.update_every=999999", "method.update_every"),
        ("method=twcirl method.update_every=999999", "method.update_every"),
        ("method.lambda_cross=0 method.temporal_weight=0", "method.lambda_cross + method.temporal_weight"),
        ("experiment.total_timesteps=100", "experiment.total_timesteps"),
        ("ppo.gamma=1.5", "ppo.gamma"),
        ("demos.n_trajectories=0", "demos.n_trajectories"),
        ("env=tiago_reach env.kwargs.max_pos_step=-1", "env.kwargs.max_pos_step"),
        ("+env.kwargs.g=-3", "env.kwargs.g"),
        ("ppo.clip_observations=0", "ppo.clip_observations"),
    ],
)
def test_invalid_values_name_the_field(override, field):
    with pytest.raises(ConfigError) as err:
        compose_run(*override.split())
    message = str(err.value)
    assert field in message and "\n" not in message


def test_cli_config_error_is_one_line_and_exits_2(cli):
    run_dir, proc = cli("method.alpha=-1", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["irlbench: invalid config: method.alpha must be > 0 (got -1.0)"]
    assert not (run_dir / "summary.json").exists()


def test_cli_unknown_method_lists_the_options(cli):
    _, proc = cli("method=nope", check=False)
    assert proc.returncode != 0
    assert "method" in proc.stderr and "texb" in proc.stderr and "oracle" in proc.stderr


def test_cli_wrong_type_is_refused_by_the_schema(cli):
    _, proc = cli("method.alpha=abc", check=False)
    assert proc.returncode != 0
    assert "method.alpha" in proc.stderr and "could not be converted to Float" in proc.stderr


def test_settings_that_cannot_change_a_result_are_listed_once():
    from hydra import compose, initialize_config_dir

    from irlbench.config import RESULT_NEUTRAL_KEYS
    from irlbench.trainer import config_hash

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", return_hydra_config=True)
    assert list(cfg.hydra.job.config.override_dirname.exclude_keys) == list(RESULT_NEUTRAL_KEYS)
    base = config_hash(compose_run())
    for override in ("torch_threads=2", "demos.cache_dir=/elsewhere", "progress_bar=true", "logger=wandb"):
        assert config_hash(compose_run(override)) == base, override
    assert config_hash(compose_run("ppo.learning_rate=0.002")) != base


def test_config_imports_no_method():
    """The registry sits atop the imports: config.py (schemas) imports no method, not even lazily."""
    import ast

    import irlbench.config

    tree = ast.parse(Path(irlbench.config.__file__).read_text())
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert not {m for m in imported if m and m.startswith(("irlbench.algos", "irlbench.registry"))}


def test_the_env_registry_is_the_one_source_of_gym_id_and_horizon():
    import dataclasses

    import gymnasium as gym

    from irlbench.config import EnvConfig

    assert "gym_id" not in {f.name for f in dataclasses.fields(EnvConfig)}
    for info in ENVS.values():
        assert gym.spec(info.gym_id).max_episode_steps == info.horizon
    from omegaconf import OmegaConf

    for path in (CONF / "env").glob("*.yaml"):
        env = OmegaConf.load(path)
        assert not {"gym_id", "horizon"} & {*env, *env.kwargs}, path
