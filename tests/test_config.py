"""Configuration: groups match the registries, bad values fail in one line before training."""

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from irlbench.config import to_run_config
from irlbench.envs import ENVS
from irlbench.errors import ConfigError
from irlbench.registry import METHODS
from irlbench.run import config_dir
from tests.conftest import REPO
from tests.helpers import compose_run, method_overrides

CONF = Path(config_dir())


def test_method_group_matches_registry():
    assert {p.stem for p in (CONF / "method").glob("*.yaml")} == set(METHODS)


# The option of the env group that is any Gymnasium env (conf/env/gym.yaml), named gym:<id> in ENVS.
GYM_ENV_OPTIONS = {"gym"}


def test_env_ppo_and_demos_groups_match_registry():
    builtin = {name for name in ENVS if not name.startswith("gym:")}
    for group in ("env", "ppo", "demos"):
        assert {p.stem for p in (CONF / group).glob("*.yaml")} == builtin | GYM_ENV_OPTIONS, group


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
        ("env.kwargs.g=-3", "env.kwargs.g"),
        ("ppo.clip_observations=0", "ppo.clip_observations"),
    ],
)
def test_invalid_values_name_the_field(override, field):
    with pytest.raises(ConfigError) as err:
        compose_run(*override.split())
    message = str(err.value)
    assert field in message and "\n" not in message


@pytest.mark.slow
def test_cli_config_error_is_one_line_and_exits_2(cli):
    run_dir, proc = cli("method.alpha=-1", check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["irlbench: invalid config: method.alpha must be > 0 (got -1.0)"]
    assert not (run_dir / "summary.json").exists()


@pytest.mark.slow
def test_cli_unknown_method_lists_the_options(cli):
    _, proc = cli("method=nope", check=False)
    assert proc.returncode != 0
    assert "method" in proc.stderr and "texb" in proc.stderr and "oracle" in proc.stderr


@pytest.mark.slow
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


def test_a_later_field_counts_in_the_hash_only_away_from_what_earlier_jobs_did():
    from irlbench.config import LATER_FIELDS
    from irlbench.trainer import config_hash

    defaults = [OmegaConf.structured(compose_run(f"method={name}")) for name in METHODS if name != "transfer"]
    for key, earlier_behaviour in LATER_FIELDS.items():
        found = [OmegaConf.select(default, key, default="absent") for default in defaults]
        assert {value for value in found if value != "absent"} == {earlier_behaviour}, key
    assert config_hash(compose_run("demos.recording_seed=0")) != config_hash(compose_run())
    gail = compose_run("method=gail")
    assert config_hash(compose_run("method=gail", "method.gen_replay_buffer_capacity=512")) != config_hash(gail)


def test_the_committed_push_jobs_resume_under_this_schema():
    """The push sweep runs session by session (docs/tiago_push.md): each committed job's config, composed again
    from its folder name (the sweep's overrides), has the job's stored hash, so the resumed sweep skips the job
    instead of refusing it. A schema field added outside ``LATER_FIELDS``, or a changed push default, fails here."""
    from hydra import compose, initialize_config_dir

    from irlbench.summary import JobSummary
    from irlbench.trainer import config_hash

    jobs = sorted((REPO / "reports" / "data").glob("tiago_push-*/*/summary.json"))
    assert len(jobs) >= 19  # the gate's 5 oracle jobs and the comparison's first 14
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for summary_file in jobs:
            run = to_run_config(compose("config", overrides=summary_file.parent.name.split(",")))
            assert config_hash(run) == JobSummary.load(summary_file.parent).config_hash, summary_file.parent.name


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
        own = {"gym_id"} if path.stem in GYM_ENV_OPTIONS else {"gym_id", "horizon"}  # env.horizon: ids without one
        assert not own & {*env, *env.get("kwargs", {})}, path


def _schema_options() -> list[tuple[str, Path]]:
    """(group, option file) of every YAML that starts from a schema, conf/config.yaml and conf/tune.yaml included."""
    options = [("", CONF / "config.yaml"), ("", CONF / "tune.yaml")]
    for group in ("method", "env", "ppo", "demos", "logger"):
        options += [(group, path) for path in sorted((CONF / group).rglob("*.yaml"))]
    return options


def _schema_of(group: str, path: Path) -> type:
    """The dataclass named first in the option's defaults list (``<name>_config``), from the ConfigStore."""
    from hydra.core.config_store import ConfigStore
    from omegaconf import OmegaConf

    import irlbench.tune.schema  # noqa: F401  (stores tune_run_config)

    entry = OmegaConf.load(path).defaults[0]
    if group and (path.parent / f"{entry}.yaml").is_file():  # a preset of another option (env/halfcheetah: gym)
        return _schema_of(group, path.parent / f"{entry}.yaml")
    node = ConfigStore.instance().load(f"{group}/{entry}.yaml" if group else f"{entry}.yaml").node
    return OmegaConf.get_type(node)


def _defaulted_fields(schema: type) -> dict[str, object]:
    """Fields of ``schema`` (and of the dataclasses it nests) that have a value other than MISSING, by dotted name."""
    import dataclasses
    import typing

    from omegaconf import MISSING

    found = {}
    for f in dataclasses.fields(schema):
        if f.default_factory is not dataclasses.MISSING or f.default not in (dataclasses.MISSING, MISSING):
            found[f.name] = f.default
        nested = [t for t in typing.get_args(typing.get_type_hints(schema)[f.name]) if dataclasses.is_dataclass(t)]
        for t in nested:
            found |= {f"{f.name}.{k}": v for k, v in _defaulted_fields(t).items()}
    return found


@pytest.mark.parametrize("group, path", _schema_options(), ids=lambda x: str(x).rsplit("conf/", 1)[-1])
def test_each_value_is_written_once_in_the_schema_or_in_the_yaml(group, path):
    """A schema field is MISSING (its value stands in the YAML) unless irlbench.config.SCHEMA_DEFAULTS lists it,
    and then no YAML restates its default (an option may set another value: conf/demos/halfcheetah.yaml's expert)."""
    from omegaconf import OmegaConf

    from irlbench.config import SCHEMA_DEFAULTS

    schema = _schema_of(group, path)
    allowed = {name for cls in schema.__mro__ for name in SCHEMA_DEFAULTS.get(cls.__name__, ())}
    defaulted = _defaulted_fields(schema)
    assert set(defaulted) <= allowed, f"{schema.__name__} has defaults {sorted(set(defaulted) - allowed)}"
    yaml = OmegaConf.to_container(OmegaConf.load(path))
    repeated = sorted(key for key, value in defaulted.items() if key in yaml and yaml[key] == value)
    assert not repeated, f"{path} repeats schema defaults {repeated}"


TUNING_EXPERIMENTS = {"pendulum": "quick", "tiago_reach": "tiago"}  # the budgets of the committed studies


@pytest.mark.parametrize(
    "group, path", [o for o in _schema_options() if o[0]], ids=lambda x: str(x).rsplit("conf/", 1)[-1]
)
def test_each_yaml_composes_to_a_complete_config(group, path, tmp_path):
    """Every option of every group gives a config without a MISSING value (to_run_config refuses one)."""
    option = str(path.relative_to(CONF / group).with_suffix(""))
    extra = method_overrides(option, tmp_path) if group == "method" else []
    extra += ["env=tiago_reach"] if (group, option) == ("env", "tiago_reach") else []
    if group == "env" and option == "gym":  # no scripted expert: a demonstrations file is required
        extra += ["env.id=Pendulum-v1", f"demos.path={tmp_path / 'demos.npz'}"]
    if option.startswith("tuned/"):  # a tuned config is checked in the env and at the budget it was tuned at
        env = option.split("/")[1]
        extra += [f"env={env}", f"experiment={TUNING_EXPERIMENTS[env]}"]
    run = compose_run(f"{group}={option}", *extra)
    assert getattr(run, group) is not None


def test_the_tuning_config_composes_complete_for_every_space():
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from irlbench.tune.schema import TuneRunConfig

    for space in sorted((CONF / "tune_space").glob("*.yaml")):
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            cfg = compose("tune", overrides=[f"method={space.stem}"])
        assert not OmegaConf.missing_keys(cfg), space
        assert isinstance(OmegaConf.to_object(cfg), TuneRunConfig)
