"""Which command-line settings only restate a default: ``method.alpha=0.05`` where TEXB's default is 0.05.

Such a setting changes nothing (the job's config hash is that of the defaults), so it makes no variant of
its own: the job is labelled, and pooled, with the defaults. The default is what ``conf/`` composes to for
the job's other overrides, with this irlbench's configuration files.
"""

from __future__ import annotations

from functools import cache

import yaml
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

_ABSENT = object()


@cache
def _composed(overrides: tuple[str, ...]):
    """The config ``python -m irlbench.run <overrides>`` composes, or None where it does not compose (a
    setting that no longer exists, an option of a plugin not installed here)."""
    try:
        if GlobalHydra.instance().is_initialized():  # inside a Hydra app: a sweep's report callback
            return compose(config_name="config", overrides=list(overrides))
        from irlbench.run import config_dir

        with initialize_config_dir(config_dir=config_dir(), version_base="1.3"):
            return compose(config_name="config", overrides=list(overrides))
    except (HydraException, OmegaConfBaseException):
        return None


def restates_default(override: str, overrides: tuple[str, ...]) -> bool:
    """Whether ``override`` (``key=value``, one of ``overrides``) sets the value its key composes to without it."""
    key, value = override.lstrip("+~").split("=", 1)
    others = tuple(o for o in overrides if o != override)
    config = _composed(others)
    if config is None:
        return False
    default = OmegaConf.select(config, key, default=_ABSENT, throw_on_missing=False)
    if default is _ABSENT:
        return False
    try:
        given = yaml.safe_load(value)
    except yaml.YAMLError:
        return False
    default = OmegaConf.to_container(default, resolve=True) if OmegaConf.is_config(default) else default
    return type(given) in (int, float, bool, str, list, dict, type(None)) and given == default
