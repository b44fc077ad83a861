"""check_options of the Pendulum env: one-line ConfigErrors for bad or unknown env.kwargs."""

import pytest

from irlbench.envs.pendulum import check_options
from irlbench.errors import ConfigError


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"g": 0}, "env.kwargs.g must be > 0 (got 0.0)"),
        ({"g": -9.81}, "env.kwargs.g must be > 0 (got -9.81)"),
        ({"g": "ten"}, "env.kwargs.g must be > 0 (got 'ten')"),
        ({"render_mode": "window"}, "env.kwargs.render_mode must be null, 'human' or 'rgb_array' (got 'window')"),
        ({"gravity": 9.81}, "env.kwargs.gravity is not an option of pendulum (accepted: g, render_mode)"),
    ],
)
def test_bad_pendulum_options_raise_one_line(kwargs, message):
    with pytest.raises(ConfigError) as raised:
        check_options(kwargs)
    assert str(raised.value) == f"invalid config: {message}"


def test_good_pendulum_options_pass():
    check_options({})
    check_options({"g": 9.81, "render_mode": None})
