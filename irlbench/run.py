"""Entry point: ``python -m irlbench.run [overrides]`` (add ``-m`` for a sweep).

Composes ``conf/config.yaml``, validates it into typed schemas (one-line error before any
training), and runs one job in Hydra's output folder. In a sweep a failed job is recorded in its
``summary.json`` and the sweep goes on; a finished job (status ok, same config) is skipped, and a finished job of
another config is never replaced unless ``overwrite=true``. With ``dirty_tree=refuse`` a checkout with uncommitted
changes is refused before any job (``irlbench.origin.RefuseDirtyTree`` in a sweep). Ctrl-C or SIGTERM records the
job as interrupted and exits 130.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import CompactHydraException
from hydra.types import RunMode
from omegaconf import DictConfig

from irlbench.config import to_run_config
from irlbench.errors import ConfigError, InputError, fail
from irlbench.hydra_checks import check_choices, one_line
from irlbench.origin import check_clean_tree
from irlbench.trainer import Job, JobInterrupted, finished_summary

log = logging.getLogger("irlbench")


def config_dir() -> str:
    """conf/ inside an installed package, else the source checkout's top-level conf/."""
    packaged = Path(__file__).resolve().parent / "conf"
    return str(packaged if packaged.is_dir() else Path(__file__).resolve().parents[1] / "conf")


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
        check_clean_tree(run.dirty_tree)
        done = finished_summary(out_dir, run)  # refuses another config's result, or an unreadable summary.json
    except InputError as exc:
        if multirun:  # this job only: the others go on, and nothing is written here
            log.error("irlbench: %s", exc)
            return None
        fail(exc)
    if done is not None and run.resume:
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
    except (KeyboardInterrupt, JobInterrupted) as exc:  # already recorded in summary.json as interrupted
        reason = exc if isinstance(exc, JobInterrupted) else "KeyboardInterrupt"
        print(f"irlbench: interrupted ({reason}): recorded in {out_dir / 'summary.json'}", file=sys.stderr)
        sys.exit(130)
    return summary.final_return if summary.final is not None else None


if __name__ == "__main__":
    run_hydra_main(main)
