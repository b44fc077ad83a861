"""Committed reports as files: which folders hold one, and the command each ``report.md`` states at its top
(``build.regenerate_command``)."""

from __future__ import annotations

import shlex
from pathlib import Path

from irlbench.errors import InputError

PREFIX = ["python", "-m", "irlbench.report"]
MARKER = "Regenerate with:"


def recorded_command(report_dir: Path) -> list[str]:
    """The command at the top of ``report_dir/report.md``, as argv (``python -m irlbench.report ...``)."""
    path = Path(report_dir) / "report.md"
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: no report to rebuild here ({exc.strerror})") from None
    _, found, rest = text.partition(MARKER)
    lines = rest.split("```", 2)
    argv = shlex.split(lines[1]) if found and len(lines) == 3 else []
    if argv[:3] != PREFIX:
        raise InputError(f"{path}: the report states no '{MARKER}' command of the form '{shlex.join(PREFIX)} ...'")
    return argv


def committed_reports(root: Path) -> list[Path]:
    """Every report folder below ``root`` (those holding a report.md), sorted."""
    return sorted(p.parent for p in Path(root).glob("*/report.md"))
