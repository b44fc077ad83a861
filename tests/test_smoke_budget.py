"""The smoke experiment exercises every method: each learned reward updates at least twice at its
defaults (conf/experiment/smoke.yaml); tests/test_sweep.py checks the same on real smoke jobs."""

import pytest

from irlbench.algos.base import UpdateSchedule
from irlbench.config import PeriodicRewardConfig
from irlbench.registry import METHODS
from irlbench.trainer import rounded_budget
from tests.helpers import compose_run, method_overrides

LEARNING = sorted(name for name, method in METHODS.items() if name not in ("oracle", "transfer"))


@pytest.mark.parametrize("name", LEARNING)
def test_each_method_updates_its_reward_at_least_twice_at_the_smoke_budget(name, tmp_path):
    run = compose_run(f"method={name}", *method_overrides(name, tmp_path))  # experiment=smoke, method defaults
    rollout = run.ppo.rollout_size
    rollout_ends = range(rollout, rounded_budget(run.experiment.total_timesteps, rollout) + 1, rollout)
    if isinstance(run.method, PeriodicRewardConfig):
        schedule, updates = UpdateSchedule(run.method.update_every), 0
        for steps in rollout_ends:
            if schedule.due(steps):
                schedule.mark(steps)
                updates += 1
    else:  # GAIL: discriminator steps after every rollout
        updates = len(rollout_ends)
    assert updates >= 2, f"{name}: {updates} reward update(s) in the smoke budget"
