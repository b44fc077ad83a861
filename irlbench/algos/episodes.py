"""Complete episodes assembled from PPO's rollouts, for methods that learn from whole trajectories.

An episode holds the states the reward is paid on, s_0 .. s_{T-1} (the final observation s_T is
never rewarded, see ``irlbench.rewards``), and the env's own ``info["is_success"]`` at its last
step. Rollouts end mid-episode (e.g. 256 steps per env against Pendulum's horizon of 200), so each
env's unfinished episode is kept across rollouts and completed in a later one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback


@dataclass(frozen=True)
class Episode:
    states: np.ndarray  # [T, obs_dim] float32: s_0 .. s_{T-1}
    success: bool  # info["is_success"] at the episode's last step

    def __len__(self) -> int:
        return len(self.states)


EpisodeUpdate = Callable[[list[Episode], int], None]


class EpisodeCollector(BaseCallback):
    """Collects complete episodes; every ``every`` env steps, at a rollout end, calls
    ``update(episodes completed since the last call, num_timesteps)``.

    A due update waits for the next rollout end if no episode has completed since the last one.
    """

    def __init__(self, update: EpisodeUpdate, every: int):
        super().__init__()
        self.update, self.every = update, every
        self._partial: list[list[np.ndarray]] = []
        self._completed: list[Episode] = []
        self._last_update_at = 0

    def _on_training_start(self) -> None:
        self._partial = [[] for _ in range(self.training_env.num_envs)]

    def _on_step(self) -> bool:
        # SB3 calls this before it replaces model._last_obs by the new observations: it is still
        # s_t, the state the action was taken in; dones[i] says s_t was its episode's last state.
        states = self.model._last_obs
        for i, (done, info) in enumerate(zip(self.locals["dones"], self.locals["infos"])):
            self._partial[i].append(np.array(states[i], dtype=np.float32))
            if done:
                self._completed.append(Episode(np.stack(self._partial[i]), bool(info.get("is_success", False))))
                self._partial[i] = []
        return True

    def _on_rollout_end(self) -> None:
        num_timesteps = self.model.num_timesteps
        if num_timesteps - self._last_update_at < self.every or not self._completed:
            return
        episodes, self._completed = self._completed, []
        self._last_update_at = num_timesteps
        self.update(episodes, num_timesteps)
