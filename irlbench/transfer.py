"""``python -m irlbench.transfer <sweep_dir> [--seeds 100 ...] [--out DIR] [Hydra overrides]``

Reward transfer: for every finished (status ok) job of a sweep and every transfer seed, one job of
the ``frozen`` method that trains a fresh PPO agent on the source's ``reward.pt``, with the source's
env, env kwargs, experiment budget and PPO settings (read from its ``config.yaml`` and
``summary.json``, never from folder names). The jobs run as one Hydra multirun (joblib by default,
as ``irlbench.run -m``) into their own sweep folder, ``multirun/<source sweep>-transfer``.

Each source becomes an option of a generated config group ``transfer`` (``<out>/.transfer_conf/``,
rewritten on every call), so the sweep is ``+transfer=<labels> seed=<seeds>`` and each job's
folder is ``<label>_seed<seed>``, label = ``<source variant>_src<source seed>``: stable, so a rerun
skips finished jobs (same folder, same config hash). Oracle sources are included: their reward.pt
is the env's true state reward, the transfer's reference.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import yaml

from irlbench.report.collect import find_job_dirs, variant_label

DEFAULT_SEEDS = (100,)  # disjoint from the sources' seeds (0-4 in the published sweeps)
CONF_FOLDER = ".transfer_conf"
GROUP = "transfer"
FROZEN = "frozen"


@dataclass(frozen=True)
class Source:
    """A finished job whose reward is transferred."""

    job_dir: Path
    summary: dict
    config: dict  # its resolved config.yaml

    @property
    def label(self) -> str:
        """``<variant>_src<seed>`` with only [A-Za-z0-9._-] (a Hydra option and a folder name)."""
        variant = variant_label(self.summary["method"], self.summary.get("overrides") or [])
        variant = re.sub(r"[^A-Za-z0-9.-]+", "_", variant.replace("=", "-")).strip("_")
        return f"{variant}_src{self.summary['seed']}"


def finished_sources(sweep_dir: Path) -> list[Source]:
    """Jobs below ``sweep_dir`` with status ok, a reward.pt and a config.yaml; frozen jobs are no sources."""
    sources = []
    for job_dir in find_job_dirs([sweep_dir]):
        summary = json.loads((job_dir / "summary.json").read_text())
        if summary.get("status") != "ok" or summary.get("method") == FROZEN:
            continue
        if (job_dir / "reward.pt").is_file() and (job_dir / "config.yaml").is_file():
            sources.append(Source(job_dir, summary, yaml.safe_load((job_dir / "config.yaml").read_text())))
    return sources


def labelled(sources: list[Source]) -> dict[str, Source]:
    """label -> source; labels that two sources share (e.g. same variant and seed on two envs) get the
    source's config hash appended, which differs between any two distinct jobs."""
    counts = Counter(source.label for source in sources)
    return {source.label if counts[source.label] == 1 else f"{source.label}_{source.summary['config_hash']}": source
            for source in sorted(sources, key=lambda s: (s.label, str(s.job_dir)))}


def option_yaml(source: Source) -> str:
    """The config group option of one source: the frozen method on its reward, its env, budget and PPO."""
    config = source.config
    defaults = [{"override /method": FROZEN}, {"override /env": config["env"]["name"]},
                {"override /experiment": config["experiment"]["name"]}, "_self_"]
    body = {"defaults": defaults, "method": {"reward": str(source.job_dir)},
            "env": {"kwargs": config["env"].get("kwargs") or {}}, "experiment": config["experiment"],
            "ppo": config["ppo"]}
    return (f"# @package _global_\n# Reward transfer of {source.job_dir} (written by python -m irlbench.transfer)\n"
            + yaml.safe_dump(body, sort_keys=False))


def write_group(options: dict[str, Source], out: Path) -> Path:
    """Writes ``<out>/.transfer_conf/transfer/<label>.yaml`` for each source; returns the search-path folder."""
    conf_dir = out / CONF_FOLDER
    shutil.rmtree(conf_dir, ignore_errors=True)  # no option of a source that is gone
    (conf_dir / GROUP).mkdir(parents=True)
    for label, source in options.items():
        (conf_dir / GROUP / f"{label}.yaml").write_text(option_yaml(source))
    return conf_dir


def multirun_command(labels: list[str], seeds: list[int], out: Path, conf_dir: Path, overrides: list[str]) -> list[str]:
    return [sys.executable, "-m", "irlbench.run", "-m", f"hydra.searchpath=['file://{conf_dir}']",
            f"+{GROUP}={','.join(labels)}", f"seed={','.join(map(str, seeds))}", f"sweep_name={out.name}",
            f"hydra.sweep.dir='{out}'", f"hydra.sweep.subdir='${{hydra.runtime.choices.{GROUP}}}_seed${{seed}}'",
            *overrides]


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """Arguments, and the Hydra overrides (every ``key=value`` or ``~key`` token, wherever it stands)."""
    overrides = [arg for arg in argv if ("=" in arg and not arg.startswith("-")) or arg.startswith("~")]
    parser = argparse.ArgumentParser(prog="python -m irlbench.transfer",
                                     description="Train fresh PPO agents on the frozen rewards of a sweep's jobs.",
                                     epilog="Any key=value (or ~key) argument is passed to the Hydra multirun.")
    parser.add_argument("sweep_dir", type=Path, help="the source sweep (searched for **/summary.json)")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(DEFAULT_SEEDS),
                        help=f"PPO seeds of the transfer jobs (default: {' '.join(map(str, DEFAULT_SEEDS))})")
    parser.add_argument("--out", type=Path, help="transfer sweep folder (default: multirun/<sweep name>-transfer)")
    args = parser.parse_args([arg for arg in argv if arg not in overrides])
    return args, overrides


def main(argv: list[str] | None = None) -> int:
    args, overrides = parse_args(sys.argv[1:] if argv is None else argv)
    sweep_dir = args.sweep_dir.resolve()
    if not sweep_dir.is_dir():
        print(f"irlbench.transfer: not a folder: {sweep_dir}", file=sys.stderr)
        return 2
    options = labelled(finished_sources(sweep_dir))
    if not options:
        print(f"irlbench.transfer: no finished job with a reward.pt below {sweep_dir}", file=sys.stderr)
        return 2
    out = (args.out or Path("multirun") / f"{sweep_dir.name}-transfer").resolve()
    conf_dir = write_group(options, out)
    for label, source in options.items():
        for seed in args.seeds:
            print(f"transfer: {source.summary['method']} seed {source.summary['seed']} ({source.job_dir}) "
                  f"-> {out / f'{label}_seed{seed}'}", flush=True)
    command = multirun_command(list(options), args.seeds, out, conf_dir, overrides)
    return subprocess.run(command, env=os.environ, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
