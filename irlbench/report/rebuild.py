"""``python -m irlbench.report.rebuild REPORT_DIR... | --all``: rebuild committed reports by the command each
``report.md`` states at its top (``build.regenerate_command``), so that no rebuild command is typed anywhere else."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from irlbench.errors import InputError
from irlbench.report.__main__ import main as report_main
from irlbench.report.committed import committed_reports, recorded_command
from irlbench.report.index import write_index


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m irlbench.report.rebuild", description=__doc__.split("\n")[0])
    parser.add_argument("reports", nargs="*", type=Path, help="report folders, e.g. reports/pendulum")
    parser.add_argument("--all", type=Path, nargs="?", const=Path("reports"), help="every report below this folder")
    args = parser.parse_args(argv)
    folders = [*args.reports, *(committed_reports(args.all) if args.all else [])]
    if not folders:
        parser.error("name report folders or give --all")
    try:
        commands = [recorded_command(folder) for folder in folders]  # every one checked before any is built
    except InputError as exc:
        print(f"irlbench.report.rebuild: {exc}", file=sys.stderr)
        return 2
    for command in commands:
        print(f"$ {shlex.join(command)}", file=sys.stderr)
        if status := report_main(command[3:]):
            return status
    for root in sorted({folder.resolve().parent for folder in folders}):
        print(write_index(root), file=sys.stderr)  # the table across reports follows every rebuild
    return 0


if __name__ == "__main__":
    sys.exit(main())
