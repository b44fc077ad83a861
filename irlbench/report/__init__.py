"""Comparison report of a sweep: ``python -m irlbench.report <sweep_dir>...`` (see ``build``)."""

__all__ = ["ReportError", "build_report"]


def __getattr__(name: str):
    # On first use only: every run imports submodules of this package (the sweep-report callback, report.load for
    # the archive), and the report's own imports (seaborn, scipy.stats, matplotlib) took 1.6 s of each start-up.
    if name in __all__:
        from irlbench.report import build

        return getattr(build, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
