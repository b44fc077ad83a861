"""Tuning configuration: the tune config has irlbench.run's groups, every search space is of its method's
own fields and within its schema, tuning seeds avoid the report's, a trial job is a plain RunConfig."""

import dataclasses
import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import irlbench.tune.schema  # noqa: F401  (stores tune_run_config)
from irlbench.config import RunConfig, to_run_config
from irlbench.errors import ConfigError
from irlbench.registry import METHODS
from irlbench.run import config_dir
from irlbench.tune.schema import REPORT_SEEDS, TuneRunConfig
from irlbench.tune.space import SearchParam, check_space, trial_run_config
from tests.conftest import REPO
from tests.helpers import compose_run

CONF = Path(config_dir())
TUNED_METHODS = sorted(set(METHODS) - {"oracle", "transfer"})  # both learn no reward: nothing to tune
RUN_GROUPS = ("method", "env", "ppo", "demos", "experiment", "logger")


def compose_tune(*overrides: str) -> TuneRunConfig:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return to_run_config(compose("tune", overrides=list(overrides)))


def _choices(config_name: str, *overrides: str) -> dict:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name, overrides=list(overrides), return_hydra_config=True)
    return {group: cfg.hydra.runtime.choices[group] for group in RUN_GROUPS}


@pytest.mark.parametrize("overrides", [(), ("method=gail", "env=tiago_reach", "experiment=paper")])
def test_tune_config_composes_the_groups_of_irlbench_run(overrides):
    assert _choices("tune", *overrides) == _choices("config", *overrides)


def test_irlbench_run_has_no_tune_key():
    run = compose_run()
    assert type(run) is RunConfig and not hasattr(run, "tune")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        assert "tune" not in compose("config")


def test_every_learning_method_has_one_search_space():
    assert {p.stem for p in (CONF / "tune_space").glob("*.yaml")} == set(TUNED_METHODS)


def _yaml_value(value) -> str:
    return "null" if value is None else repr(value)


@pytest.mark.slow
@pytest.mark.parametrize("method", TUNED_METHODS)
def test_search_space_is_the_methods_own_fields_within_its_schema(method):
    space = OmegaConf.to_container(OmegaConf.load(CONF / "tune_space" / f"{method}.yaml"))
    fields = {f.name for f in dataclasses.fields(METHODS[method].config_class)}
    assert 4 <= len(space) <= 6  # comparable breadth across methods
    for name, entry in space.items():
        assert name in fields - {"name"}, f"{method}: {name} is no field of its schema"
        assert entry["source"].strip(), f"{method}.{name} names no source"
        values = entry["choices"] if entry["type"] == "categorical" else [entry["low"], entry["high"]]
        for value in values:  # each bound alone passes the method's and RunConfig's checks at the tuning budget
            run = compose_run(f"method={method}", "experiment=quick", f"method.{name}={_yaml_value(value)}")
            assert getattr(run.method, name) == value
    assert compose_tune(f"method={method}").tune.space.keys() == space.keys()


@pytest.mark.parametrize("seeds", ["[100,4]", "[0]", "[5]", "[9,100]", "[100,100]", "[]"])
def test_tuning_seeds_must_be_distinct_and_not_the_reports(seeds):
    with pytest.raises(ConfigError) as err:
        compose_tune(f"tune.seeds={seeds}")
    assert str(err.value).startswith("invalid config: tune.seeds must be") and "\n" not in str(err.value)


def test_the_reserved_seeds_cover_every_committed_report_job():
    """REPORT_SEEDS is the one list of the reports' training seeds: each committed job (but the transfer
    jobs, whose seeds are their sources' + 100) trained on one of them."""
    seeds = {
        (record["method"], record["seed"])
        for path in (REPO / "reports" / "data").glob("**/summary.json")
        for record in [json.loads(path.read_text())]
    }
    assert seeds, "no committed job found"
    assert {seed for method, seed in seeds if method != "transfer"} <= set(REPORT_SEEDS)
    assert max(seed for method, seed in seeds if method != "transfer") == REPORT_SEEDS.stop - 1  # none idle


@pytest.mark.parametrize(
    "override, message",
    [
        ("tune.space.alpha.low=0 tune.space.alpha.log=false", "tune.space.alpha allows 0.0, which the schema refuses"),
        ("tune.space.margin.low=1", "tune.space.margin.low/high must be numbers with low < high"),
        ("tune.n_trials=0", "tune.n_trials must be >= 1"),
    ],
)
def test_a_bad_space_or_budget_fails_in_one_line(override, message):
    with pytest.raises(ConfigError) as err:
        compose_tune("method=texb", *override.split())
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_space_entry_must_name_a_field_of_the_method():
    tuning = compose_tune("method=texb")
    tuning.tune.space["hidden"] = SearchParam(type="int", low=8, high=64, source="a typo of hidden_size")
    with pytest.raises(ConfigError, match="tune.space.hidden must be a field of method texb"):
        check_space(tuning, tuning.tune.space, tuning.tune.seeds[0])


def test_a_trial_job_is_the_study_config_with_the_params_and_seed():
    tuning = compose_tune("method=gail", "method.hidden_size=64")
    run = trial_run_config(tuning, {"disc_learning_rate": 3e-4, "n_disc_updates_per_round": 16}, seed=101)
    assert type(run) is RunConfig and run.seed == 101 and not run.progress_bar
    assert (run.method.disc_learning_rate, run.method.n_disc_updates_per_round) == (3e-4, 16)
    assert run.method.hidden_size == 64 and run.ppo == tuning.ppo and run.experiment.name == "quick"
    assert tuning.method.disc_learning_rate == 1e-3  # the study's config is left as it was
    with pytest.raises(ConfigError, match="method.n_disc_updates_per_round"):
        trial_run_config(tuning, {"n_disc_updates_per_round": 0}, seed=101)
