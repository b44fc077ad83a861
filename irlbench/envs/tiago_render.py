"""Offscreen frames of a TIAGo reach episode (MuJoCo's Renderer; needs a GL backend).

Headless Linux: ``MUJOCO_GL=egl`` with the Debian packages libegl1, libgl1 and libgl1-mesa-dri
(Mesa's software renderer when there is no GPU); see docs/tiago_reach.md for what was measured.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def render_frames(env, policy: Callable[[np.ndarray], np.ndarray], seed: int, every: int = 1) -> list[np.ndarray]:
    """RGB frames [H, W, 3] uint8 of one episode of ``policy`` from ``env.reset(seed=seed)``:
    the reset state, then every ``every``-th step, until the episode ends.

    ``env`` must be made with ``render_mode="rgb_array"``; its render raises a one-line
    RuntimeError when no GL backend can be created.
    """
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    obs, _ = env.reset(seed=seed)
    frames = [env.render()]
    step, done = 0, False
    while not done:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        step += 1
        done = terminated or truncated
        if step % every == 0:
            frames.append(env.render())
    return frames
