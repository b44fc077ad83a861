"""Every command that rebuilds a committed report is the one the report states at its top: the script that
produces it runs that command, the README and docs name no other, and ``irlbench.report.rebuild`` reads it."""

from __future__ import annotations

import math
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from irlbench.errors import InputError
from irlbench.report.committed import committed_reports, recorded_command
from tests.conftest import REPO

REPORTS = committed_reports(REPO / "reports")
# the scripts that build a report (the others take arguments, e.g. archive_sweep.sh)
SCRIPTS = [s for s in sorted((REPO / "multirun_scripts").glob("*.sh")) if "python -m irlbench.report " in s.read_text()]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
# tiago_reach_long.sh picks its two methods from a committed table unless METHODS names them
SCRIPT_ENV = {"METHODS": "exbal texb"}


def _out(argv: list[str]) -> str | None:
    at = argv.index("--out") + 1 if "--out" in argv else len(argv)
    return argv[at] if at < len(argv) else None


def report_commands_of(script: Path, tmp_path: Path) -> list[list[str]]:
    """The ``python -m irlbench.report`` commands ``script`` runs, recorded by a ``python`` that runs nothing."""
    log, shim = tmp_path / f"{script.stem}.log", tmp_path / "bin" / "python"
    shim.parent.mkdir(exist_ok=True)
    record = f"open({str(log)!r}, 'a').write(shlex.join(sys.argv) + '\\n')"
    shim.write_text(f"#!{sys.executable}\nimport shlex, sys\n{record}\n")
    shim.chmod(0o755)
    env = {**os.environ, **SCRIPT_ENV, "PATH": f"{shim.parent}{os.pathsep}{os.environ['PATH']}"}
    subprocess.run(["bash", str(script)], cwd=REPO, env=env, check=True, capture_output=True)
    lines = log.read_text().splitlines() if log.is_file() else []
    return [["python", *shlex.split(line)[1:]] for line in lines if shlex.split(line)[1:3] == ["-m", "irlbench.report"]]


@pytest.fixture(scope="module")
def produced(tmp_path_factory) -> dict[str, list[tuple[str, list[str]]]]:
    """report folder (as --out names it) -> [(script, command)] over every multirun script."""
    found: dict[str, list[tuple[str, list[str]]]] = {}
    for script in SCRIPTS:
        for argv in report_commands_of(script, tmp_path_factory.mktemp(script.stem)):
            found.setdefault(_out(argv), []).append((script.name, argv))
    return found


@pytest.mark.slow  # runs every report-building script (with a python that records its arguments)
@pytest.mark.parametrize("report", REPORTS, ids=lambda p: p.name)
def test_a_committed_report_is_built_by_one_script_with_the_command_it_states(report, produced):
    stated = recorded_command(report)
    out = _out(stated)
    assert out == str(report.relative_to(REPO)), f"{report.name}: its command writes to {out}"
    missing = [a for a in stated[3:] if a.startswith("reports/data/") and not (REPO / a).is_dir()]
    assert not missing, f"{report.name}: its command reads folders that are not committed: {missing}"
    scripts = produced.get(out, [])
    assert len(scripts) == 1, f"{out} is built by {len(scripts)} scripts: {[s for s, _ in scripts]}"
    script, argv = scripts[0]
    assert argv == stated, f"{script} runs\n  {shlex.join(argv)}\nbut {out}/report.md states\n  {shlex.join(stated)}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(REPO)))
def test_the_docs_name_no_rebuild_command_of_their_own(page):
    """A page rebuilds a committed report with ``irlbench.report.rebuild``, or with the report's own command."""
    stated = {_out(recorded_command(r)): recorded_command(r) for r in REPORTS}
    text = re.sub(r"\\\n\s*", " ", page.read_text())
    for line in re.findall(r"python -m irlbench\.report [^`\n]*", text):
        argv = shlex.split(line)
        if _out(argv) in stated:
            assert argv == stated[_out(argv)], f"{page.name}: `{line}` is not the command of {_out(argv)}"


def test_rebuild_reads_the_stated_command_and_refuses_a_report_without_one(tmp_path):
    (tmp_path / "report.md").write_text(
        "# irlbench report: x\n\nRegenerate with:\n\n```\npython -m irlbench.report a 'b c' --out r --name x\n```\n"
    )
    assert recorded_command(tmp_path) == ["python", "-m", "irlbench.report", "a", "b c", "--out", "r", "--name", "x"]
    (tmp_path / "report.md").write_text("# notes\n\n```\nrm -rf /\n```\n")
    with pytest.raises(InputError, match="states no 'Regenerate with:' command"):
        recorded_command(tmp_path)
    with pytest.raises(InputError, match="no report to rebuild here"):
        recorded_command(tmp_path / "absent")


def _fake_report(folder: Path, env: str, rows: list[tuple[str, float, float, float, int, float]]) -> None:
    folder.mkdir(parents=True)
    command = f"python -m irlbench.report reports/data/{folder.name} --out reports/{folder.name} --name {folder.name}"
    (folder / "report.md").write_text(f"# irlbench report\n\nRegenerate with:\n\n```\n{command}\n```\n")
    columns = ["env", "method", "n_runs", "n_envs", "iqm_normalized_score", "ci_low", "ci_high"]
    aggregate = [(env, m, n, 1, iqm, low, high) for m, iqm, low, high, n, _ in rows] + [("all", "texb", 9, 2, 0, 0, 0)]
    pd.DataFrame(aggregate, columns=columns).to_csv(folder / "aggregate.csv", index=False)
    final = pd.DataFrame([(env, m, s) for m, *_, s in rows], columns=["env", "method", "success_rate_mean"])
    final.to_csv(folder / "final_performance.csv", index=False)


def test_the_index_has_a_row_per_env_and_label_and_the_command_of_each_report(tmp_path):
    from irlbench.report.index import render

    _fake_report(
        tmp_path / "beta",
        "tiago_reach",
        [("texb", 0.826, 0.741, 0.834, 5, 0.04), ("oracle", 1.07, 1.04, 1.11, 5, 0.94)],
    )
    _fake_report(tmp_path / "alpha", "halfcheetah", [("gail[use_action=true]", 0.9634, 0.9, 1.0, 5, math.nan)])
    text = render(tmp_path)
    rows = [line for line in text.splitlines() if line.startswith("| [")]
    assert (
        rows[0] == "| [alpha](alpha/report.md) | halfcheetah | `gail[use_action=true]` | 0.96 [0.90, 1.00] | n/a | 5 |"
    )
    assert rows[1] == "| [beta](beta/report.md) | tiago_reach | `texb` | 0.83 [0.74, 0.83] | 0.04 | 5 |"
    assert (
        "| [beta](beta/report.md) | `python -m irlbench.report reports/data/beta --out reports/beta --name beta` |"
        in rows
    )
    assert len(rows) == 3 + 2  # the all-env row is no row of its own
    with pytest.raises(InputError, match="no report folder"):
        render(tmp_path / "alpha")


def test_the_committed_index_is_what_the_committed_reports_give():
    from irlbench.report.index import FILENAME, render

    assert (REPO / "reports" / FILENAME).read_text() == render(REPO / "reports"), (
        "reports/README.md is stale: python -m irlbench.report.index"
    )
