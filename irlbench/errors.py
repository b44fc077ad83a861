"""Exceptions with one-line messages meant for the person running an experiment."""

from __future__ import annotations

import sys
from typing import NoReturn


class InputError(ValueError):
    """Bad input from the user: reported as one line (exit code 2), never as a traceback."""


class ConfigError(InputError):
    """A configuration value is invalid; raised before any training starts."""


class DemonstrationsError(InputError):
    """A demonstrations file is missing, truncated or does not match the environment."""


class DivergenceError(FloatingPointError):
    """A loss or reward became NaN/inf; the run stops and is recorded as diverged."""

    def __init__(self, what: str, timesteps: int | None = None):
        self.what = what
        self.timesteps = timesteps
        where = "" if timesteps is None else f" at timestep {timesteps}"
        super().__init__(f"non-finite {what}{where}")


class RenderUnavailableError(RuntimeError):
    """An env cannot render offscreen here (no OpenGL backend); the message says which backend was tried."""


def fail(exc: Exception) -> NoReturn:
    """Report ``exc`` as one line on stderr and exit 2: how every command refuses bad input."""
    print(f"irlbench: {exc}", file=sys.stderr)
    sys.exit(2)
