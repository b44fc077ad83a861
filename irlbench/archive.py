"""What a committed sweep keeps: ``python -m irlbench.archive SWEEP_DIR DEST_DIR``
(multirun_scripts/archive_sweep.sh), or ``python -m irlbench.archive --in-place DIR`` to slim an archive.
An archive is itself a sweep folder: copied back to ``multirun/<sweep>``, a re-run of the sweep skips its
finished jobs, and archiving the grown sweep keeps them as they were.

Per job, only what a report or a documented command reads, each once:

- ``summary.json``, ``config.yaml``, ``metrics.csv``, ``reward.pt``: the report; ``eval_rollouts.npz``
  cut to what the report reads: the observations of its first episodes (``report.load.AGENT_STATE_EPISODES``);
- ``policy.zip`` and ``vecnormalize.pkl`` (pictures, ``irlbench.robustness``, evaluating a saved policy
  elsewhere), the policy re-saved as the policy that acts: SB3 stores Adam's moments beside the weights (two
  thirds of the file) and the critic beside the actor (half the weights), which only continued training
  would read; ``PPO.load`` gives the same actions from either file;
- the demonstrations: ``demos.npz`` where they came from a user's file, else ``demos.sha256``, checked
  first to record again bit for bit (``irlbench.demos.job_demonstrations`` reads either).

Not kept: ``reward_model.pt`` (``reward.pt`` is the same reward), Hydra's ``.hydra/`` and the logs; of a
reward-transfer job, its ``reward.pt`` (its source's, copied), its ``eval_rollouts.npz`` (the report reads a job's
agent states only to score its own learned reward) and its policy (no report replays it).
"""

from __future__ import annotations

import argparse
import io
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import torch

from irlbench.algos.transfer import TRANSFER
from irlbench.demos import CHECKSUM_FILE, JOB_FILE, store_checksum
from irlbench.errors import InputError
from irlbench.report.load import AGENT_STATE_EPISODES, EVAL_ROLLOUTS
from irlbench.summary import JobSummary, find_job_dirs

POLICY = "policy.zip"
REWARD = "reward.pt"
KEPT = (
    "summary.json",
    "config.yaml",
    "metrics.csv",
    REWARD,
    EVAL_ROLLOUTS,
    JOB_FILE,
    CHECKSUM_FILE,  # so that an archive, or a sweep resumed from one, archives again without loss
    "vecnormalize.pkl",
    "robustness.csv",  # python -m irlbench.robustness, read by the report
)
POLICY_FILES = (POLICY, "vecnormalize.pkl")
OPTIMIZER_ENTRY = "policy.optimizer.pth"  # in SB3's zip: the optimizer's state_dict
POLICY_WEIGHTS_ENTRY = "policy.pth"  # the policy's state_dict
# The critic's own layers in an ActorCriticPolicy whose actor and critic share no layer (SB3's default for
# net_arch=[...]); zeroed, they deflate to nearly nothing: half of a policy's weights.
CRITIC_PREFIXES = ("mlp_extractor.value_net.", "value_net.")


def acting_policy(policy_zip: Path, out: Path) -> None:
    """Writes SB3's ``policy_zip`` to ``out`` as the policy that acts: the optimizer's state emptied (its param
    groups kept) and the critic's weights zeroed, every entry deflated. ``PPO.load`` reads it as before and its
    actions are bit for bit the trained policy's (the actor shares no layer with the critic); its value
    estimates are 0, so it cannot continue training, which no report or documented command does."""
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(policy_zip) as source, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as slim:
        for entry in source.infolist():
            data = source.read(entry)
            if entry.filename == OPTIMIZER_ENTRY:
                state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
                data = _saved({**state, "state": {}})
            elif entry.filename == POLICY_WEIGHTS_ENTRY:
                weights = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
                critic = {k: torch.zeros_like(v) for k, v in weights.items() if k.startswith(CRITIC_PREFIXES)}
                data = _saved({**weights, **critic})
            slim.writestr(zipfile.ZipInfo(entry.filename, entry.date_time), data, zipfile.ZIP_DEFLATED)
    tmp.replace(out)


def _saved(state: dict) -> bytes:
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()


def archive_job(job_dir: Path, dest: Path, *, keep_policy: bool = True, keep_reward: bool = True) -> None:
    """Copies what is kept of one job into ``dest`` (created), then slims it there; ``keep_reward=False`` drops
    the reward and the evaluation rollouts that only serve to score it."""
    dest.mkdir(parents=True, exist_ok=True)
    dropped = (() if keep_policy else POLICY_FILES) + (() if keep_reward else (REWARD, EVAL_ROLLOUTS))
    for name in (n for n in KEPT if n not in dropped):
        if (job_dir / name).is_file():
            shutil.copy2(job_dir / name, dest / name)
    if keep_policy and (job_dir / POLICY).is_file():
        acting_policy(job_dir / POLICY, dest / POLICY)
    slim_job(dest)


def agent_states_only(rollouts_npz: Path, n_episodes: int) -> None:
    """Cuts ``eval_rollouts.npz`` to what the report reads, in place: the observations of its first
    ``n_episodes``. The per-episode true rewards and successes go: the reports read only their means
    (``metrics.csv``), and an episode's length is where its states' NaN padding starts. A file that holds no
    more is left byte for byte."""
    with np.load(rollouts_npz) as rollouts:
        names, observations = rollouts.files, rollouts["observations"]
    if names == ["observations"] and len(observations) <= n_episodes:
        return
    tmp = rollouts_npz.with_name(rollouts_npz.name + ".tmp.npz")
    np.savez_compressed(tmp, observations=observations[:n_episodes])
    tmp.replace(rollouts_npz)


def slim_job(job_dir: Path) -> None:
    """In place: scripted-expert demos to their checksum, the evaluation rollouts to what the report reads,
    the policy to the policy that acts (``acting_policy``)."""
    if (job_dir / JOB_FILE).is_file() and not store_checksum(job_dir):
        print(f"kept {job_dir / JOB_FILE}: a demos.path file, or not what the scripted expert records", file=sys.stderr)
    if (job_dir / EVAL_ROLLOUTS).is_file():
        agent_states_only(job_dir / EVAL_ROLLOUTS, AGENT_STATE_EPISODES)
    if (job_dir / POLICY).is_file():
        acting_policy(job_dir / POLICY, job_dir / POLICY)


def job_dirs(root: Path) -> list[Path]:
    """Every job folder under ``root`` (``summary.find_job_dirs``, resolved) but those of a report or Hydra's logs."""
    root = root.resolve()
    return [d for d in find_job_dirs([root]) if not {".hydra", "report", "partial"} & set(d.relative_to(root).parts)]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m irlbench.archive", description="Keep what reports read of a sweep, each thing once."
    )
    parser.add_argument("source", type=Path, help="a sweep folder (with --in-place: an archive to slim)")
    parser.add_argument("dest", type=Path, nargs="?", help="the archive folder to write (replaced)")
    parser.add_argument("--in-place", action="store_true", help="slim SOURCE itself")
    policies = parser.add_mutually_exclusive_group()
    policies.add_argument(
        "--policies", nargs="+", metavar="METHOD", help="keep the policies of these methods only (default: all)"
    )
    policies.add_argument("--no-policies", action="store_true", help="keep no policy (no command replays them)")
    args = parser.parse_args(argv)
    if args.in_place == (args.dest is not None):
        parser.error("give DEST_DIR, or --in-place without it")
    jobs = job_dirs(args.source)
    if not jobs:
        sys.exit(f"irlbench: no job (summary.json) under {args.source}")
    try:
        if args.in_place:
            for job in jobs:
                slim_job(job)
        else:
            shutil.rmtree(args.dest, ignore_errors=True)
            for job in jobs:
                method = JobSummary.load(job).method
                # A transfer job's reward.pt is its source's, and no report replays its policy.
                original = method != TRANSFER
                wanted = not args.no_policies and (args.policies is None or method in args.policies)
                keep_policy = original and wanted
                archive_job(
                    job,
                    args.dest / job.relative_to(args.source.resolve()),
                    keep_policy=keep_policy,
                    keep_reward=original,
                )
    except InputError as exc:
        sys.exit(f"irlbench: {exc}")
    target = args.source if args.in_place else args.dest
    size = sum(f.stat().st_size for f in target.rglob("*") if f.is_file())
    print(f"archived {len(jobs)} jobs in {target} ({size / 2**20:.1f} MiB)")


if __name__ == "__main__":
    main()
