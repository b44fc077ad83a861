"""render_frames: one frame per ``every`` steps of a seeded episode, or a skip naming the missing GL.

Headless machines render with ``MUJOCO_GL=egl`` set for the whole pytest run (mujoco reads it at import).
"""

import os
import pathlib

_LOCAL_MENAGERIE = pathlib.Path(__file__).resolve().parents[2] / "shared" / "menagerie"
if _LOCAL_MENAGERIE.is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(_LOCAL_MENAGERIE))

import gymnasium as gym
import numpy as np
import pytest

from irlbench.envs.tiago_reach import TiagoReachEnv, TiagoReachExpert
from irlbench.envs.tiago_render import render_frames


def test_render_frames_every_k_steps_or_skip():
    env = gym.wrappers.TimeLimit(TiagoReachEnv(render_mode="rgb_array", render_size=(48, 64)), max_episode_steps=10)
    try:
        env.reset(seed=0)
        env.render()
    except RuntimeError as e:
        env.close()
        pytest.skip(f"no OpenGL backend for MUJOCO_GL={os.environ.get('MUJOCO_GL')}: {e}")
    frames = render_frames(env, TiagoReachExpert.for_env(env), seed=0, every=5)
    env.close()
    assert len(frames) == 3  # reset, step 5, step 10
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[-1])  # the arm moved
