"""Typed tuning settings: ``TuneRunConfig`` = ``RunConfig`` + ``tune`` (``TuneConfig``), the schema of
``conf/tune.yaml`` only, so ``irlbench.run`` never sees a ``tune`` key. Stored in Hydra's ConfigStore
as ``tune_run_config`` when this module is imported (``irlbench.tune`` entry points import it).
"""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from irlbench.config import RunConfig, require
from irlbench.tune.space import SearchParam, check_space

# The training seeds of every committed report (reports/data: Pendulum 0-9, TIAGo 0-4; transfer jobs
# retrain on their sources' rewards with seed + 100), the one list the multirun_scripts' seeds must stay
# within (tests/test_tune.py checks it against every committed job): tuning on them would let a report
# measure the tuned configs on the very runs that chose them.
REPORT_SEEDS = range(10)


@dataclass
class TuneConfig:
    """Values: conf/tune.yaml (the search space: conf/tune_space/<method>.yaml)."""

    n_trials: int = MISSING  # trials run to an end per study (the same for every method; see irlbench.tune.budget)
    seeds: list[int] = MISSING  # each trial runs one job per seed
    study_name: str = MISSING
    storage: str = MISSING  # an Optuna RDB URL (sqlite:///..., postgresql://...); processes may share it
    output_dir: str = MISSING  # trial jobs: <output_dir>/trial<k>/seed<s>/
    report_dir: str = MISSING  # export: the study summary
    tuned_config_dir: str | None = MISSING  # export: writes <this>/method/tuned/...; None: the conf/ of irlbench.run
    export_dir: str = MISSING  # export, by default: <this>/conf/method/tuned/... and <this>/summary/ (a new folder)
    replace_committed: bool = MISSING  # export into tuned_config_dir and report_dir (the committed files) instead
    sampler_seed: int = MISSING  # TPE is seeded from (sampler_seed, worker, trials already in the study)
    worker: int = MISSING  # index of this process among those sharing the study (0, 1, ...), so they draw apart
    n_startup_trials: int = MISSING  # TPE's random trials before it models the objective
    heartbeat_interval: int = MISSING  # s between a running trial's heartbeats in the storage
    grace_period: int = MISSING  # s without a heartbeat after which a trial counts as interrupted (then retried)
    max_retry: int = MISSING  # retries of one interrupted trial
    space: dict[str, SearchParam] = MISSING

    def __post_init__(self):
        require(self.n_trials >= 1, "tune.n_trials", ">= 1", self.n_trials)
        require(len(self.seeds) >= 1, "tune.seeds", "a non-empty list", self.seeds)
        require(len(set(self.seeds)) == len(self.seeds), "tune.seeds", "distinct seeds", self.seeds)
        require(all(seed >= 0 for seed in self.seeds), "tune.seeds", ">= 0", self.seeds)
        require(
            not set(self.seeds) & set(REPORT_SEEDS),
            "tune.seeds",
            f"disjoint from the report's seeds {REPORT_SEEDS.start}-{REPORT_SEEDS.stop - 1}",
            self.seeds,
        )
        require(self.worker >= 0, "tune.worker", ">= 0", self.worker)
        require(self.n_startup_trials >= 1, "tune.n_startup_trials", ">= 1", self.n_startup_trials)
        require(self.heartbeat_interval >= 1, "tune.heartbeat_interval", ">= 1 (s)", self.heartbeat_interval)
        require(
            self.grace_period > self.heartbeat_interval,
            "tune.grace_period",
            f"> tune.heartbeat_interval ({self.heartbeat_interval} s)",
            self.grace_period,
        )
        require(self.max_retry >= 0, "tune.max_retry", ">= 0", self.max_retry)
        require(bool(self.space), "tune.space", "a non-empty search space (conf/tune_space/<method>.yaml)", self.space)
        for name, param in self.space.items():
            param.check(name)


@dataclass
class TuneRunConfig(RunConfig):
    tune: TuneConfig = MISSING

    def __post_init__(self):
        super().__post_init__()
        check_space(self, self.tune.space, self.tune.seeds[0])


ConfigStore.instance().store(name="tune_run_config", node=TuneRunConfig)
