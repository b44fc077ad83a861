"""Comparison report of a sweep: ``python -m irlbench.report <sweep_dir>...`` (see ``build``)."""

from irlbench.report.build import ReportError, build_report

__all__ = ["ReportError", "build_report"]
