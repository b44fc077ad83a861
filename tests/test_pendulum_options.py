"""The Pendulum description's option check: one-line ConfigErrors for bad or unknown env.kwargs."""

import pytest

from irlbench.envs import ENVS
from irlbench.errors import ConfigError


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"g": 0}, "env.kwargs.g must be > 0 (got 0.0)"),
        ({"g": -9.81}, "env.kwargs.g must be > 0 (got -9.81)"),
        ({"g": "ten"}, "env.kwargs.g must be > 0 (got 'ten')"),
        ({"render_mode": "window"}, "env.kwargs.render_mode must be null, 'human' or 'rgb_array' (got 'window')"),
        (
            {"gravity": 9.81},
            (
                "env.kwargs.gravity is not an option of pendulum "
                "(accepted: g, m, l, obs_noise_std, action_noise_std, render_mode)"
            ),
        ),
    ],
)
def test_bad_pendulum_options_raise_one_line(kwargs, message):
    with pytest.raises(ConfigError) as raised:
        ENVS["pendulum"].check_options(kwargs)
    assert str(raised.value) == f"invalid config: {message}"


def test_good_pendulum_options_pass():
    ENVS["pendulum"].check_options({})
    ENVS["pendulum"].check_options({"g": 9.81, "render_mode": None})


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_a_pendulum_run_never_imports_mujoco():
    """The env registry describes TIAGo reach without importing its module (and so MuJoCo)."""
    import subprocess
    import sys

    code = (
        "import sys, gymnasium as gym\n"
        "from irlbench.envs import ENVS\n"
        "from irlbench.config import EnvConfig\n"
        "EnvConfig(name='pendulum', kwargs={'g': 9.81})\n"
        "env = gym.make(ENVS['pendulum'].gym_id); env.reset(seed=0); ENVS['pendulum'].make_expert(env)\n"
        "assert ENVS['tiago_reach'].horizon == 100\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'mink', 'irlbench')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "mujoco" not in out and "mink" not in out and "irlbench.envs.tiago_reach" not in out, out
