"""Offscreen pictures: the GL backend chosen where ``MUJOCO_GL`` is unset, frames of a seeded episode, a
finished job's final policy replayed on its first evaluation episode, and the report's pictures section,
which builds (saying why) where a backend fails or its renderer dies.

Rendering runs in child processes (``irlbench.rendering``), so this pytest process never renders itself:
a backend that aborts (GLFW without a display) cannot take the test run down.
"""

import os
import pathlib
import shutil
import subprocess
import sys
import textwrap
from ctypes.util import find_library

import numpy as np
import pytest
from helpers import compose_run

from irlbench import rendering
from irlbench.errors import RenderUnavailableError
from irlbench.rendering import OFFSCREEN_BACKENDS, gl_backend, replay_job
from irlbench.report import build_report
from irlbench.trainer import Job

HEADLESS = ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")


def headless_env(**extra: str) -> dict[str, str]:
    """This process's environment without a display or a GL choice, plus ``extra``."""
    return {**{k: v for k, v in os.environ.items() if k not in HEADLESS}, **extra}


def run_python(code: str, env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code), *args],
        check=False,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.fixture
def fresh_backend_choice():
    """``gl_backend`` chooses again under this test's environment, and again after it."""
    gl_backend.cache_clear()
    yield
    gl_backend.cache_clear()


@pytest.fixture
def working_backend(fresh_backend_choice) -> str:
    try:
        return gl_backend()
    except RenderUnavailableError as e:
        pytest.skip(str(e))


@pytest.fixture(scope="module")
def oracle_job(tmp_path_factory) -> pathlib.Path:
    """A finished TIAGo oracle job (smoke budget, normalized observations as in the TIAGo PPO), seed 3."""
    root = tmp_path_factory.mktemp("pictures")
    run = compose_run(
        "env=tiago_reach",
        "method=oracle",
        "seed=3",
        "experiment.n_eval_episodes=2",
        "experiment.n_final_eval_episodes=2",
        f"demos.cache_dir={root / 'demos'}",
    )
    Job(run, root / "sweep" / "oracle").execute()
    return root / "sweep" / "oracle"


@pytest.mark.slow
def test_unset_mujoco_gl_headless_picks_an_offscreen_backend_and_replays(oracle_job):
    """A reader's shell: no MUJOCO_GL, no display. The replay works, or says in one line why not."""
    child = run_python(
        f"""
        from pathlib import Path
        from irlbench.errors import RenderUnavailableError
        from irlbench.rendering import gl_backend, replay_job
        try:
            replay = replay_job(Path({str(oracle_job)!r}), n_frames=3)
        except RenderUnavailableError as e:
            print("unavailable:", e)
        else:
            print(gl_backend(), len(replay.frames), replay.frames[0].shape)
        """,
        headless_env(),
    )
    assert child.returncode == 0, child.stderr
    if child.stdout.startswith("unavailable:"):
        assert child.stdout.count("\n") == 1 and "install libegl1" in child.stdout
        assert not (find_library("EGL") or find_library("OSMesa")), f"a GL library is installed: {child.stdout}"
        pytest.skip(child.stdout.strip())
    backend, n_frames, shape = child.stdout.split(maxsplit=2)
    assert backend in OFFSCREEN_BACKENDS
    assert (n_frames, shape.strip()) == ("3", "(360, 480, 3)")  # TIAGo's picture size


def test_set_mujoco_gl_is_used_as_given(fresh_backend_choice, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    assert gl_backend() == "osmesa"


@pytest.mark.slow
def test_render_frames_every_k_steps(working_backend, tmp_path):
    """``render_frames`` in a child whose MUJOCO_GL is set to the chosen backend."""
    child = run_python(
        """
        import sys
        import gymnasium as gym
        import numpy as np
        from irlbench.envs.tiago_reach import TiagoReachEnv, TiagoReachExpert
        from irlbench.rendering import render_frames
        env = gym.wrappers.TimeLimit(TiagoReachEnv(render_mode="rgb_array", render_size=(48, 64)), max_episode_steps=10)
        frames, first, last_info = render_frames(env, TiagoReachExpert.for_env(env), seed=0, every=5)
        reset = TiagoReachEnv().reset(seed=0)[0]
        np.savez(sys.argv[1], frames=np.stack(frames), first=first, reset=reset, d_pos=last_info["d_pos"])
        """,
        headless_env(MUJOCO_GL=working_backend),
        str(tmp_path / "frames.npz"),
    )
    assert child.returncode == 0, child.stderr
    with np.load(tmp_path / "frames.npz") as out:
        frames, first, reset, d_pos = out["frames"], out["first"], out["reset"], float(out["d_pos"])
    assert frames.shape == (3, 48, 64, 3) and frames.dtype == np.uint8  # reset, step 5, step 10
    assert not np.array_equal(frames[0], frames[-1])  # the arm moved
    np.testing.assert_array_equal(first, reset)
    assert d_pos < 0.2  # the last step's info: the expert closes in on the target


@pytest.mark.slow
def test_replay_is_the_saved_policy_on_evaluation_episode_0(oracle_job, working_backend):
    replay = replay_job(oracle_job, n_frames=6)
    assert replay.steps == [0, 20, 40, 60, 80, 100] and len(replay.frames) == 6  # TIAGo's horizon: 100 steps
    with np.load(oracle_job / "eval_rollouts.npz") as rollouts:
        np.testing.assert_array_equal(
            replay.initial_observation, rollouts["observations"][0, 0]
        )  # protocol 3: 1e6 + 3 * 1e3
    assert isinstance(replay.success, bool)


@pytest.mark.slow
def test_a_backend_that_cannot_render_is_one_line(oracle_job, fresh_backend_choice, monkeypatch):
    """GLFW without a display: MuJoCo's default, which aborted the report's process before."""
    for name in HEADLESS:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    with pytest.raises(RenderUnavailableError, match=r"^MUJOCO_GL=glfw: .*OpenGL") as caught:
        replay_job(oracle_job, n_frames=2)
    assert "\n" not in str(caught.value) and str(oracle_job) in str(caught.value)


@pytest.mark.slow
def test_report_shows_the_pictures_or_says_why_not(oracle_job, working_backend, tmp_path, monkeypatch):
    report = build_report([oracle_job.parent], tmp_path / "report", reps=20).read_text()
    section = report[report.index("## 7. Pictures") :]
    assert "![scene tiago_reach](figures/scene_tiago_reach.png)" in section
    assert (
        "oracle, seed 3: " in section and "![oracle tiago_reach](figures/filmstrip_tiago_reach_oracle.png)" in section
    )
    assert "Missing: texb: no finished job." in section
    assert (tmp_path / "report" / "figures" / "filmstrip_tiago_reach_oracle.png").stat().st_size > 0
    # the scripted expert on the same episode, before the methods (it needs no policy of its own)
    assert "the scripted expert on the episode of oracle, seed 3: succeeds at the last step" in section
    assert section.index("filmstrip_tiago_reach_expert.png") < section.index("filmstrip_tiago_reach_oracle.png")

    def renderer_aborts(args, backend, timeout):  # the renderer's process dies as GLFW's abort() kills it
        return subprocess.run(
            [sys.executable, "-c", "import os, signal; os.kill(os.getpid(), signal.SIGABRT)"], check=False
        )

    monkeypatch.setattr(rendering, "_run_child", renderer_aborts)
    section = build_report([oracle_job.parent], tmp_path / "report", reps=20).read_text().split("## 7. Pictures")[1]
    assert f"Missing: oracle (seed 3): MUJOCO_GL={working_backend}: the process died of SIGABRT" in section
    assert "figures/" not in section


@pytest.mark.slow
def test_report_says_a_policy_is_missing(oracle_job, tmp_path):
    archived = tmp_path / "archive" / "oracle"
    shutil.copytree(oracle_job, archived, ignore=shutil.ignore_patterns("policy.zip"))
    section = build_report([archived.parent], tmp_path / "report", reps=20).read_text().split("## 7. Pictures")[1]
    assert f"Missing: oracle (seed 3): no policy.zip in {archived}" in section
    assert "Missing: expert" not in section  # the expert acts without the job's policy
