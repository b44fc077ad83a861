"""``python -m irlbench.report.ranking_change --since REV REPORT_DIR... --out FILE``: how each committed
report's ranking moved since an earlier git revision.

For every report folder, the ``aggregate.csv`` committed at ``REV`` is paired with the one in the working
tree, label by label, and written as one markdown table per report: IQM with its 95% interval, seeds,
evaluation protocol (from ``jobs.csv``) and rank, before and after. Ranks order the learned rewards by IQM
(1 = highest) within their family, trained directly or by reward transfer, in the nominal env or one env
variant (a shift, a noise level); references are shown, never ranked. The file starts with the command that
rebuilds it, so no number in it is typed by hand.
"""

from __future__ import annotations

import argparse
import io
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.errors import InputError
from irlbench.report.variant import REFERENCE_METHOD

# Transfer jobs were labelled frozen[<source>] until e4dbc4c renamed the method; older revisions are read
# under today's name so that the same jobs pair up.
LEGACY_PREFIXES = {"frozen[": f"{TRANSFER}["}
# A committed aggregate.csv holds labels only (a Variant's fields are never written), and the one of an older
# revision cannot be rebuilt: this module alone reads what a job is back from its label.
PROTOCOL_SUFFIX = re.compile(r" \(protocol \d+\)$")
ENV_OPTIONS_GROUP = re.compile(r"^(?P<base>.+)\[(?P<settings>env\.kwargs\.[^\[\]]*)\]$")  # "<label>[env.kwargs...]"
FAMILY_TRAINED, FAMILY_TRANSFER, FAMILY_REFERENCE = "trained", "transfer", "reference"
COLUMNS = ("iqm_normalized_score", "ci_low", "ci_high", "n_runs", "protocol", "rank")


def _git(cwd: Path | str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", "-C", str(cwd), *args], check=False, capture_output=True, text=True)


def _git_show(revision: str, path: Path) -> str | None:
    """The file at ``path`` as committed at ``revision``; None where it did not exist there."""
    toplevel = _git(path.parent, "rev-parse", "--show-toplevel")
    if toplevel.returncode != 0:
        raise InputError(f"{path.parent} is not inside a git checkout; --since needs the report's history")
    repo = toplevel.stdout.strip()
    if _git(repo, "rev-parse", "--verify", "--quiet", f"{revision}^{{commit}}").returncode != 0:
        raise InputError(f"--since {revision!r} is not a commit of this checkout (give a hash, tag or branch)")
    shown = _git(repo, "show", f"{revision}:{path.resolve().relative_to(repo).as_posix()}")
    return shown.stdout if shown.returncode == 0 else None


def _renamed(label: str) -> str:
    for old, new in LEGACY_PREFIXES.items():
        if label.startswith(old):
            return new + label[len(old) :]
    return label


def _is_reference(label: str) -> bool:
    """The oracle in any variant, and the transfer of the oracle's reward (``Variant.is_reference``)."""
    base = PROTOCOL_SUFFIX.sub("", label)
    heads = (f"{REFERENCE_METHOD}[", f"{TRANSFER}[{REFERENCE_METHOD}]", f"{TRANSFER}[{REFERENCE_METHOD}[")
    return base == REFERENCE_METHOD or base.startswith(heads)


def _env_options(label: str) -> str | None:
    """The env options a label differs by from its base alone (``Variant.env_base``), as the label shows them."""
    match = ENV_OPTIONS_GROUP.match(PROTOCOL_SUFFIX.sub("", label))
    if match is None or not all(s.startswith("env.kwargs.") for s in match["settings"].split(", ")):
        return None
    return match["settings"]


def family(label: str) -> str:
    """Trained directly or by transfer, and in which env: a shifted transfer or a noisy training run is
    ranked against its own kind only ("transfer in env.kwargs.m=1.2"), never among the nominal ones."""
    if _is_reference(label):
        return FAMILY_REFERENCE
    kind = FAMILY_TRANSFER if label.startswith(f"{TRANSFER}[") else FAMILY_TRAINED
    env_options = _env_options(label)
    return kind if env_options is None else f"{kind} in {env_options}"


def _family_order(name: str) -> tuple[int, str]:
    """Trained, then transfers, then references; the nominal env before its variants."""
    kind = name.split(" in ", 1)[0]
    return {FAMILY_TRAINED: 0, FAMILY_TRANSFER: 1, FAMILY_REFERENCE: 2}[kind], name


def ranked(aggregate: pd.DataFrame, jobs: pd.DataFrame | None) -> pd.DataFrame:
    """One row per label: the aggregate's IQM and interval, the protocol(s) of its jobs, and its rank among
    the learned rewards of its family (references get none)."""
    table = aggregate.assign(method=aggregate["method"].map(_renamed)).set_index("method")
    if jobs is not None and "protocol_version" in jobs:
        protocols = jobs.assign(method=jobs["method"].map(_renamed)).groupby("method")["protocol_version"]
        table["protocol"] = protocols.agg(lambda v: ",".join(str(p) for p in sorted(set(v.dropna().astype(int)))))
        table["protocol"] = table["protocol"].fillna("")  # a label with no job rows (an old jobs.csv left it out)
    else:
        table["protocol"] = ""
    table["family"] = [family(label) for label in table.index]
    learned = table["family"] != FAMILY_REFERENCE
    table["rank"] = pd.NA
    table.loc[learned, "rank"] = (
        table[learned].groupby("family")["iqm_normalized_score"].rank(ascending=False, method="min").astype(int)
    )
    return table[["family", *COLUMNS]]


def _read(text: str | None) -> pd.DataFrame | None:
    return None if text is None else pd.read_csv(io.StringIO(text))


def compare(report_dir: Path, since: str) -> pd.DataFrame:
    """Before (at ``since``) and after (the working tree) for one report, outer-joined on the label."""
    aggregate_now = report_dir / "aggregate.csv"
    if not aggregate_now.is_file():
        raise InputError(f"{aggregate_now} not found: give report folders that hold an aggregate.csv")
    jobs_now = report_dir / "jobs.csv"
    after = ranked(pd.read_csv(aggregate_now), pd.read_csv(jobs_now) if jobs_now.is_file() else None)
    aggregate_then = _read(_git_show(since, aggregate_now))
    before = (
        ranked(aggregate_then, _read(_git_show(since, jobs_now)))
        if aggregate_then is not None
        else pd.DataFrame(columns=["family", *COLUMNS])
    )
    both = before.join(after, how="outer", lsuffix="_before", rsuffix="_after")
    both["family"] = both["family_after"].fillna(both["family_before"])
    return (
        both.assign(_order=both["family"].map(_family_order))
        .sort_values(["_order", "rank_after", "rank_before"])
        .drop(columns=["_order", "family_before", "family_after"])
    )


def _score(row: pd.Series, when: str) -> str:
    if pd.isna(row[f"iqm_normalized_score_{when}"]):
        return "—"
    return (
        f"{row[f'iqm_normalized_score_{when}']:.2f} [{row[f'ci_low_{when}']:.2f}, {row[f'ci_high_{when}']:.2f}]"
        f" (n={int(row[f'n_runs_{when}'])}, p{row[f'protocol_{when}'] or '?'})"
    )


def _rank(value) -> str:
    return "—" if pd.isna(value) else str(int(value))


def _move(row: pd.Series) -> str:
    if pd.isna(row["rank_before"]) or pd.isna(row["rank_after"]):
        return "new" if pd.isna(row["rank_before"]) and not pd.isna(row["rank_after"]) else ""
    change = int(row["rank_before"]) - int(row["rank_after"])
    return "=" if change == 0 else f"{change:+d}"


def markdown(tables: dict[str, pd.DataFrame], since: str, command: str) -> str:
    lines = [
        "# What changed in the rankings",
        "",
        (
            f"Generated by `{command}`; do not edit. Each report's `aggregate.csv` at `{since}` (before) beside"
            " the committed one (after). Score: IQM of the normalized final score [95% interval] (n seeds, pN:"
            " evaluation protocol N, p? where the report's jobs.csv does not list the label). Rank: among the"
            " learned rewards trained the same way (directly, or by reward transfer) in the same env (nominal, or"
            " one shift or noise level), 1 = highest IQM; references"
            " are not ranked. Move: places gained (+) or lost (-). A label present on one side only has no move."
        ),
    ]
    for name, table in tables.items():
        lines += ["", f"## {name}", "", "| label | before | rank | after | rank | move |", "|---|---|---|---|---|---|"]
        for label, row in table.iterrows():
            lines.append(
                f"| `{label}` | {_score(row, 'before')} | {_rank(row['rank_before'])} | {_score(row, 'after')}"
                f" | {_rank(row['rank_after'])} | {_move(row)} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m irlbench.report.ranking_change", description="How each report's ranking moved since REV."
    )
    parser.add_argument("report_dirs", nargs="+", type=Path, help="committed report folders (each with aggregate.csv)")
    parser.add_argument("--since", required=True, help="the git revision to compare against (hash, tag or branch)")
    parser.add_argument("--out", type=Path, required=True, help="markdown file to write")
    args = parser.parse_args(argv)
    command = shlex.join(
        [
            "python",
            "-m",
            "irlbench.report.ranking_change",
            "--since",
            args.since,
            *map(str, args.report_dirs),
            "--out",
            str(args.out),
        ]
    )
    try:
        tables = {str(d): compare(d, args.since) for d in args.report_dirs}
    except InputError as exc:
        print(f"irlbench.report.ranking_change: {exc}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(markdown(tables, args.since, command))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
