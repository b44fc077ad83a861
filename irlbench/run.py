"""Entry point: ``python -m irlbench.run [overrides]`` (add ``-m`` for a sweep).

Composes ``conf/config.yaml``, validates it into typed schemas (one-line error before any
training), and runs one job in Hydra's output folder. In a sweep a failed job is recorded in its
``summary.json`` and the sweep goes on; a finished job (status ok, same config) is skipped.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import CompactHydraException
from hydra.types import RunMode
from omegaconf import DictConfig

from irlbench.config import to_run_config
from irlbench.errors import ConfigError, InputError
from irlbench.hydra_checks import check_choices, one_line
from irlbench.trainer import Job, finished_summary

log = logging.getLogger("irlbench")


def config_dir() -> str:
    """conf/ inside an installed package, else the source checkout's top-level conf/."""
    packaged = Path(__file__).resolve().parent / "conf"
    return str(packaged if packaged.is_dir() else Path(__file__).resolve().parents[1] / "conf")


def fail(exc: Exception) -> NoReturn:
    print(f"irlbench: {exc}", file=sys.stderr)
    sys.exit(2)


def run_hydra_main(hydra_main: Callable[[], object]) -> None:
    """Run a ``@hydra.main`` function from the command line with Hydra's composition errors (unknown key,
    wrong type, unknown group option) as one line and exit 2 (``irlbench.hydra_checks.one_line``).
    ``HYDRA_FULL_ERROR=1`` is Hydra's supported switch to raise them instead of printing them; it is set
    for this call only, and a user who set it gets Hydra's full traceback as before."""
    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        hydra_main()
        return
    before = os.environ.get("HYDRA_FULL_ERROR")
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        hydra_main()
    except CompactHydraException as exc:
        fail(ConfigError(one_line(exc, config_dir())))
    finally:
        if before is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = before


@hydra.main(config_path=config_dir(), config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float | None:
    try:
        check_choices(HydraConfig.get().runtime.choices, cfg.env.name)
        run = to_run_config(cfg)
    except ConfigError as exc:
        fail(exc)
    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    if multirun:
        run.progress_bar = False  # parallel jobs' bars would interleave; each job logs its result
    out_dir = Path(hydra_cfg.runtime.output_dir)
    try:
        done = finished_summary(out_dir, run) if run.resume else None
    except InputError as exc:  # a summary.json this irlbench cannot read: never overwritten silently
        fail(exc)
    if done is not None:
        log.info("already finished in %s (status ok, same config): skipped", out_dir)
        return done.final_return
    job = Job(run, out_dir, overrides=list(hydra_cfg.overrides.task))
    try:
        summary = job.execute()
    except InputError as exc:  # bad input found once the job started (e.g. a demos file): one line
        if multirun:
            return None  # recorded as failed in summary.json; the other jobs go on
        fail(exc)
    except Exception:
        if multirun:
            return None
        raise
    return summary.final_return if summary.final is not None else None


if __name__ == "__main__":
    run_hydra_main(main)
