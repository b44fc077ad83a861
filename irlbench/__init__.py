"""irlbench: inverse RL from demonstrations, benchmarked under one PPO.

Importing the package registers its gymnasium environments (``irlbench/Pendulum-v1``,
``irlbench/TiagoReach-v0``).
"""

from irlbench import envs as _register_envs  # noqa: F401

__version__ = "0.1.0"
