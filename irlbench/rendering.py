"""Offscreen frames of an episode, and of a finished job's final policy (the report's pictures).

An env renders offscreen when its ``EnvInfo.picture_kwargs`` say how (TIAGo reach: MuJoCo's Renderer).

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` once, when ``mujoco`` is imported, and a backend that
cannot work may abort the whole process (GLFW without a display: SIGABRT, which nothing can catch). So
``replay_job`` renders in a child process, under a backend chosen by ``gl_backend``: ``MUJOCO_GL`` where
the user set it; otherwise the first of GLFW (only with a display), EGL, OSMesa that renders a test frame
in a child of its own. A child that fails or dies is a one-line ``RenderUnavailableError``, never the
caller's death. Headless Linux needs the Debian packages libegl1, libgl1 and libgl1-mesa-dri (EGL on
Mesa's software renderer where there is no GPU) or libosmesa6.
"""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
from omegaconf import OmegaConf
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench.envs import ENVS
from irlbench.errors import InputError, RenderUnavailableError
from irlbench.evaluation import EVAL_SEED_BASE, evaluation_seed, saved_policy
from irlbench.summary import JobSummary

OFFSCREEN_BACKENDS = ("egl", "osmesa")  # tried in this order where MUJOCO_GL is unset and there is no display
RENDER_TIMEOUT_S = 600  # a child that renders longer is treated as hung (e.g. waiting for a display)
_RENDER_UNAVAILABLE_EXIT = 3  # the child's exit status where it cannot render (message on stderr)
_PROBE = """
import mujoco
model = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size="1"/></worldbody></mujoco>')
renderer = mujoco.Renderer(model, 8, 8)
renderer.update_scene(mujoco.MjData(model))
renderer.render()
renderer.close()
"""


def render_frames(
    env, policy: Callable[[np.ndarray], np.ndarray], seed: int, every: int = 1
) -> tuple[list[np.ndarray], np.ndarray, dict]:
    """RGB frames [H, W, 3] uint8 of one episode of ``policy`` from ``env.reset(seed=seed)`` (the reset
    state, then every ``every``-th step, until the episode ends), its first observation and the info of
    its last step.

    ``env`` must be made with ``render_mode="rgb_array"``. This renders in the calling process, under the
    backend its ``mujoco`` import chose; ``replay_job`` is the safe entry point.
    """
    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    obs, info = env.reset(seed=seed)
    first, frames = obs, [env.render()]
    step, done = 0, False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        step += 1
        done = terminated or truncated
        if step % every == 0:
            frames.append(env.render())
    return frames, first, info


@functools.cache
def gl_backend() -> str:
    """The ``MUJOCO_GL`` value rendering children run under: the caller's own where set, else the first
    candidate that renders a test frame in a child process. No working one: ``RenderUnavailableError``
    naming each candidate and why it failed."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    candidates = ("glfw", *OFFSCREEN_BACKENDS) if has_display else OFFSCREEN_BACKENDS
    failures = []
    for backend in candidates:
        why = _child_failure(_run_child(["-c", _PROBE], backend, timeout=60), backend)
        if why is None:
            return backend
        failures.append(why)
    raise RenderUnavailableError(
        f"no OpenGL backend works here ({'; '.join(failures)}); install libegl1 libgl1 libgl1-mesa-dri "
        "(or libosmesa6), or set MUJOCO_GL"
    )


ACTORS = ("policy", "expert")  # what a replay renders: the job's final policy, or the env's scripted expert


@dataclass
class JobReplay:
    """Frames of a job's final policy (or of the env's scripted expert) on the job's first evaluation episode."""

    frames: list[np.ndarray]
    steps: list[int]  # the env step of each frame (0: the reset state)
    initial_observation: np.ndarray  # that of the job's evaluation episode 0
    success: bool | None  # info["is_success"] at the last step; None where the env reports none


def replay_job(job_dir: Path, n_frames: int, actor: str = "policy") -> JobReplay:
    """Replays a finished job's final policy (``evaluation.saved_policy``), or with ``actor="expert"`` the
    env's scripted expert, on the job's evaluation episode 0 (as in every evaluation of the job, under the
    job's evaluation protocol), rendering ``n_frames`` frames evenly over the episode, at the env's picture
    settings, in a child process under ``gl_backend()``.

    Raises ``RenderUnavailableError`` (one line) where no backend works or the child fails to render or
    dies; ``RuntimeError`` where the child fails otherwise.
    """
    if actor not in ACTORS:
        raise ValueError(f"actor must be one of {ACTORS}, got {actor!r}")
    backend = gl_backend()
    with tempfile.TemporaryDirectory(prefix="irlbench-replay-") as tmp:
        out = Path(tmp) / "replay.npz"
        try:
            child = _run_child(
                ["-m", "irlbench.rendering", str(job_dir), str(n_frames), str(out), actor], backend, RENDER_TIMEOUT_S
            )
        except subprocess.TimeoutExpired:
            raise RenderUnavailableError(
                f"rendering {job_dir} under MUJOCO_GL={backend} did not finish in {RENDER_TIMEOUT_S} s"
            ) from None
        if child.returncode == 1:
            raise RuntimeError(f"replaying {job_dir} failed: {_last_line(child.stderr)}")
        why = _child_failure(child, backend)
        if why is not None:
            raise RenderUnavailableError(f"{why} (rendering {job_dir})")
        with np.load(out) as replay:
            success = int(replay["success"])
            return JobReplay(
                frames=list(replay["frames"]),
                steps=replay["steps"].tolist(),
                initial_observation=replay["initial_observation"],
                success=None if success < 0 else bool(success),
            )


def _run_child(args: list[str], backend: str, timeout: float) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": backend}
    return subprocess.run(
        [sys.executable, *args], check=False, env=env, capture_output=True, text=True, timeout=timeout
    )


def _child_failure(child: subprocess.CompletedProcess, backend: str) -> str | None:
    """Why a rendering child failed, as one line naming the backend; None where it succeeded."""
    if child.returncode == 0:
        return None
    if child.returncode < 0:
        return f"MUJOCO_GL={backend}: the process died of {signal.Signals(-child.returncode).name}"
    return f"MUJOCO_GL={backend}: {_last_line(child.stderr)}"


def _last_line(text: str) -> str:
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1].strip() if lines else "no message"


def _replay_in_this_process(job_dir: Path, n_frames: int, actor: str) -> JobReplay:
    config = OmegaConf.to_container(OmegaConf.load(job_dir / "config.yaml"))
    info = ENVS[config["env"]["name"]]
    if info.picture_kwargs is None:
        raise ValueError(f"env {info.name} defines no offscreen pictures (EnvInfo.picture_kwargs)")
    env = gym.make(info.gym_id, **config["env"]["kwargs"], **info.picture_kwargs)
    try:
        if actor == "expert":
            act = info.make_expert(env.unwrapped)
        else:
            act = _one_observation_at_a_time(saved_policy(job_dir, DummyVecEnv([lambda: env])))
        every = max(1, info.horizon // max(1, n_frames - 1))
        if JobSummary.load(job_dir).protocol_version >= 3:
            episode_seed = evaluation_seed(config["seed"], 0)
        else:  # protocols 1 and 2: episode i of seed s reset with s + 1,000,000 + i
            episode_seed = config["seed"] + EVAL_SEED_BASE
        frames, first, last_info = render_frames(env, act, episode_seed, every)
    finally:
        env.close()
    success = last_info.get("is_success")
    return JobReplay(frames, [i * every for i in range(len(frames))], first, None if success is None else bool(success))


def _one_observation_at_a_time(policy: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    return lambda obs: policy(obs[None])[0]


def _replay_child(job_dir: str, n_frames: str, out: str, actor: str) -> int:
    """The child of ``replay_job``: writes the replay to ``out`` (.npz); exit status 3 without a backend or
    without what the env needs (an InputError, e.g. the TIAGo model offline): the report then says why."""
    try:
        replay = _replay_in_this_process(Path(job_dir), int(n_frames), actor)
    except (RenderUnavailableError, InputError) as e:
        print(str(e).splitlines()[0], file=sys.stderr)
        return _RENDER_UNAVAILABLE_EXIT
    np.savez(
        out,
        frames=np.stack(replay.frames),
        steps=np.asarray(replay.steps),
        initial_observation=replay.initial_observation,
        success=-1 if replay.success is None else int(replay.success),
    )
    return 0


if __name__ == "__main__":
    sys.exit(_replay_child(*sys.argv[1:]))
