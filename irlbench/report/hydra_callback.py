"""Hydra callback: build the sweep's report when a multirun ends.

Enable it in conf/config.yaml::

    hydra:
      callbacks:
        report:
          _target_: irlbench.report.hydra_callback.BuildReport
"""

from __future__ import annotations

import logging
from pathlib import Path

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

log = logging.getLogger(__name__)


class BuildReport(Callback):
    """Writes ``<sweep_dir>/report/``. Never raises: a report problem must not fail a finished sweep."""

    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        try:
            # imported here: every run instantiates this callback, and the report's imports (seaborn, scipy,
            # matplotlib) took 1.6 s of each job's start-up
            from irlbench.report.build import build_report

            sweep_dir = Path(config.hydra.sweep.dir)
            report = build_report([sweep_dir], sweep_dir / "report")
            log.info("sweep report: %s", report)
        except Exception:
            log.exception("could not build the sweep report (the sweep's results are unaffected)")
