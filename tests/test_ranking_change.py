"""The ranking-change table: a report's aggregate.csv at an older commit beside today's, on hand values."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from irlbench.report.ranking_change import compare, main

AGGREGATE = "env,method,n_runs,n_envs,iqm_normalized_score,ci_low,ci_high\n"
JOBS = "method,seed,protocol_version\n"


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True).stdout.strip()


def _write(report: Path, aggregate_rows: list[str], job_rows: list[str]) -> None:
    report.mkdir(parents=True, exist_ok=True)
    (report / "aggregate.csv").write_text(AGGREGATE + "\n".join(aggregate_rows) + "\n")
    (report / "jobs.csv").write_text(JOBS + "\n".join(job_rows) + "\n")


@pytest.fixture
def history(tmp_path: Path) -> tuple[Path, str]:
    """A repo whose report was committed once (protocol 2, 'frozen' transfer label), then rebuilt."""
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    _git(repo, "config", "user.email", "t@t")
    _git(repo, "config", "user.name", "t")
    report = repo / "reports" / "env"
    _write(
        report,
        [
            "e,texb,2,1,0.91,0.80,0.95",
            "e,gail,2,1,0.62,0.40,0.70",
            "e,exbal,2,1,0.13,-0.30,0.28",
            "e,frozen[texb],2,1,-3.1,-4.0,-2.2",
            "e,oracle,2,1,1.20,1.18,1.22",
        ],
        ["texb,0,2", "texb,1,2", "gail,0,2", "gail,1,2", "exbal,0,2", "exbal,1,2", "frozen[texb],0,2"],
    )
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "before")
    before = _git(repo, "rev-parse", "HEAD")
    _write(
        report,
        [
            "e,texb,3,1,0.74,0.60,0.88",
            "e,gail,3,1,0.57,0.41,0.66",
            "e,exbal,3,1,0.83,0.70,0.90",
            "e,exbal[features=raw],3,1,0.21,0.10,0.30",
            "e,transfer[texb],3,1,0.35,0.20,0.50",
            "e,transfer[gail],3,1,0.47,0.30,0.60",
            "e,transfer[texb][env.kwargs.m=1.2],3,1,0.90,0.80,0.95",  # above every nominal one: not ranked among them
            "e,gail[env.kwargs.obs_noise_std=0.1],3,1,0.95,0.90,0.97",
            "e,oracle,3,1,1.19,1.17,1.21",
        ],
        ["texb,0,3", "gail,0,3", "exbal,0,3", "transfer[texb],0,3", "oracle,0,3", "oracle,1,2"],
    )
    return report, before


def test_ranks_pair_by_label_with_the_old_transfer_name_and_leave_references_unranked(history):
    report, before = history
    table = compare(report, before)
    assert table.loc["exbal", ["rank_before", "rank_after"]].tolist() == [3, 1]
    assert table.loc["texb", ["rank_before", "rank_after"]].tolist() == [1, 2]
    assert table.loc["gail", ["rank_before", "rank_after"]].tolist() == [2, 3]
    assert table.loc["exbal[features=raw]", "rank_after"] == 4  # new label, ranked among the trained ones only
    # frozen[texb] at the old commit is today's transfer[texb]; transfer jobs rank among themselves
    assert table.loc["transfer[texb]", ["iqm_normalized_score_before", "rank_before", "rank_after"]].tolist() == [
        -3.1,
        1,
        2,
    ]
    # a shifted env or a noisy one is its own family
    assert table.loc["transfer[texb][env.kwargs.m=1.2]", "rank_after"] == 1
    assert table.loc["gail[env.kwargs.obs_noise_std=0.1]", "rank_after"] == 1
    assert "frozen[texb]" not in table.index
    assert table.loc["oracle"].isna()[["rank_before", "rank_after"]].all()
    assert table.loc["texb", ["protocol_before", "protocol_after"]].tolist() == ["2", "3"]
    assert table.loc["oracle", "protocol_after"] == "2,3"  # mixed protocols are shown, not hidden
    assert table.index.tolist()[:4] == ["exbal", "texb", "gail", "exbal[features=raw]"]  # trained, by rank after


def test_the_markdown_file_names_its_command_and_the_moves(history, capsys):
    report, before = history
    out = report.parent / "changes.md"
    assert main(["--since", before, str(report), "--out", str(out)]) == 0
    text = out.read_text()
    assert f"python -m irlbench.report.ranking_change --since {before} {report} --out {out}" in text
    assert "| `exbal` | 0.13 [-0.30, 0.28] (n=2, p2) | 3 | 0.83 [0.70, 0.90] (n=3, p3) | 1 | +2 |" in text
    assert "| `texb` | 0.91 [0.80, 0.95] (n=2, p2) | 1 | 0.74 [0.60, 0.88] (n=3, p3) | 2 | -1 |" in text
    assert "| `transfer[gail]` | — | — | 0.47 [0.30, 0.60] (n=3, p?) | 1 | new |" in text


def test_an_unknown_revision_is_one_line(history, capsys):
    report, _ = history
    assert main(["--since", "no-such-rev", str(report), "--out", str(report / "x.md")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "irlbench.report.ranking_change: --since 'no-such-rev' is not a commit of this checkout"
        " (give a hash, tag or branch)"
    )
    assert not (report / "x.md").exists()
