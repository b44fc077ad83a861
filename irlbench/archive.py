"""What a committed sweep keeps: ``python -m irlbench.archive SWEEP_DIR DEST_DIR``
(multirun_scripts/archive_sweep.sh), or ``python -m irlbench.archive --in-place DIR`` to slim an archive.
An archive is itself a sweep folder: copied back to ``multirun/<sweep>``, a re-run of the sweep skips its
finished jobs, and archiving the grown sweep keeps them as they were.

Per job, only what a report or a documented command reads, each once:

- ``summary.json``, ``config.yaml``, ``metrics.csv``, ``reward.pt``: the report; ``eval_rollouts.npz``
  cut to what the report reads: the observations of its first episodes (``report.load.agent_state_episodes``),
  and none where the report reads no agent states (``agent_states_read``: an env without a state reward, a
  reward r(s, a));
- ``policy.zip`` and ``vecnormalize.pkl`` (pictures, ``irlbench.robustness``, evaluating a saved policy
  elsewhere; ``--pictured-policies``: only those the pictures replay, the data budget's rule), the policy
  re-saved as the policy that acts: SB3 stores Adam's moments beside the weights (two
  thirds of the file) and the critic beside the actor (half the weights), which only continued training
  would read; ``PPO.load`` gives the same actions from either file;
- the demonstrations, each content once: in the store ``demos/`` beside the archive (``DEST_DIR/../demos``, so
  ``reports/data/demos`` for ``reports/data/<sweep>``) as ``<checksum>.npz``, the job keeping ``demos.sha256``
  (``irlbench.demos`` describes the store and how a job finds it); a job already archived points to a stored file
  that is copied into this store; nothing is recorded again;
- ``git.diff``, the uncommitted changes of a job that ran from a dirty tree: such jobs (``git_revision`` ending in
  ``+dirty``) are refused, before anything is copied, unless ``--allow-dirty``, and then only where each holds one.

``--in-place --record-missing`` recovers an archive whose jobs point to demonstrations stored nowhere (archives
before the store): it records the scripted expert with this checkout, each (env, n_trajectories, seed) once, and
stores the recording; where its checksum is not the job's, the job points to it and keeps the fact in
``demos.rerecorded.json`` (``irlbench.demos.Rerecording``), which the report's provenance lists.

Not kept: ``reward_model.pt`` (``reward.pt`` is the same reward), Hydra's ``.hydra/`` and the logs; of a
reward-transfer job, its ``reward.pt`` (its source's, copied), its ``eval_rollouts.npz`` and its demonstrations
(the report reads a job's agent states and demonstrations only to score its own learned reward; the transfer
method reads no demonstrations) and its policy (no report replays it).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from irlbench.algos.transfer import TRANSFER
from irlbench.demo_sources import stored_recording_seed
from irlbench.demos import (
    CHECKSUM_FILE,
    JOB_FILE,
    RERECORDED_FILE,
    STORE,
    Demonstrations,
    Rerecording,
    record_expert,
    recording_platform,
    scripted_source,
    store_demonstrations,
    stored_file,
)
from irlbench.envs import ENVS
from irlbench.errors import DemonstrationsError, InputError, fail
from irlbench.policy_files import acting_policy
from irlbench.report.load import EVAL_ROLLOUTS, agent_state_episodes
from irlbench.summary import JobSummary, find_job_dirs

POLICY = "policy.zip"
GIT_DIFF = "git.diff"  # beside summary.json: the tracked files' uncommitted changes of a dirty-tree run
REWARD = "reward.pt"
KEPT = (
    "summary.json",
    "config.yaml",
    "metrics.csv",
    REWARD,
    EVAL_ROLLOUTS,
    CHECKSUM_FILE,  # so that an archive, or a sweep resumed from one, archives again without loss
    RERECORDED_FILE,
    GIT_DIFF,
    "vecnormalize.pkl",
    "robustness.csv",  # python -m irlbench.robustness, read by the report
)
POLICY_FILES = (POLICY, "vecnormalize.pkl")


def archive_job(job_dir: Path, dest: Path, store: Path, *, keep_policy: bool = True, keep_reward: bool = True) -> None:
    """Copies what is kept of one job into ``dest`` (created), its demonstrations into ``store``, then slims it
    there; ``keep_reward=False`` drops the reward and what only serves to score it: the evaluation rollouts and the
    demonstrations (the report reads a job's demonstrations only to score its own reward, ``report.load``)."""
    dest.mkdir(parents=True, exist_ok=True)
    scoring = (REWARD, EVAL_ROLLOUTS, CHECKSUM_FILE, RERECORDED_FILE)
    dropped = (() if keep_policy else POLICY_FILES) + (() if keep_reward else scoring)
    for name in (n for n in KEPT if n not in dropped):
        if (job_dir / name).is_file():
            shutil.copy2(job_dir / name, dest / name)
    if keep_reward and (job_dir / JOB_FILE).is_file():
        shutil.copy2(job_dir / JOB_FILE, dest / JOB_FILE)
    elif keep_reward and (job_dir / CHECKSUM_FILE).is_file():
        checksum = (job_dir / CHECKSUM_FILE).read_text().strip()
        if not (store / f"{checksum}.npz").is_file():
            store.mkdir(parents=True, exist_ok=True)
            shutil.copy2(stored_file(job_dir, checksum), store / f"{checksum}.npz")
    if keep_policy and (job_dir / POLICY).is_file():
        acting_policy(job_dir / POLICY, dest / POLICY)
    slim_job(dest, store)


def unstored_demonstrations(jobs: list[Path], store: Path) -> list[Path]:
    """The jobs whose ``demos.sha256`` (and no ``demos.npz``) names a file neither in ``store`` nor in the
    store of a folder above the job."""
    unstored = []
    for job in jobs:
        if (job / JOB_FILE).is_file() or not (job / CHECKSUM_FILE).is_file():
            continue
        checksum = (job / CHECKSUM_FILE).read_text().strip()
        if not (store / f"{checksum}.npz").is_file() and stored_file(job, checksum) is None:
            unstored.append(job)
    return unstored


def check_clean(jobs: list[Path], allow_dirty: bool) -> None:
    """A one-line InputError where jobs ran from a dirty tree, unless ``allow_dirty`` and each holds its diff."""
    dirty = [job for job in jobs if JobSummary.load(job).git_revision.endswith("+dirty")]
    if dirty and not allow_dirty:
        raise InputError(
            f"{len(dirty)} of {len(jobs)} jobs ran from a dirty tree (git_revision ...+dirty), e.g. {dirty[0]}: "
            f"archive runs of a committed revision, or pass --allow-dirty where each job holds its {GIT_DIFF}"
        )
    undocumented = [job for job in dirty if not (job / GIT_DIFF).is_file()]
    if undocumented:
        raise InputError(
            f"--allow-dirty: {len(undocumented)} jobs ran from a dirty tree and hold no {GIT_DIFF}, e.g. "
            f"{undocumented[0]}: what their tree held is unknown"
        )


def agent_states_only(rollouts_npz: Path) -> None:
    """Cuts ``eval_rollouts.npz`` to what the report reads, in place: the observations of its first episodes
    (``report.load.agent_state_episodes``). The per-episode true rewards and successes go: the reports read
    only their means (``metrics.csv``), and an episode's length is where its states' NaN padding starts. A file
    that holds no more is left byte for byte."""
    with np.load(rollouts_npz) as rollouts:
        names, observations = rollouts.files, rollouts["observations"]
    n_episodes = agent_state_episodes(*observations.shape[1:])
    if names == ["observations"] and len(observations) <= n_episodes:
        return
    tmp = rollouts_npz.with_name(rollouts_npz.name + ".tmp.npz")
    np.savez_compressed(tmp, observations=observations[:n_episodes])
    tmp.replace(rollouts_npz)


def agent_states_read(summary: JobSummary) -> bool:
    """Whether a report reads the job's agent states: only reward recovery does, and only for a reward r(s) on an
    env with a state reward (``report.recovery.job_recovery``). An env this process does not know keeps them."""
    if summary.reward_takes_actions:
        return False
    return summary.env not in ENVS or ENVS[summary.env].has_state_reward


def slim_job(job_dir: Path, store: Path) -> None:
    """In place: the demonstrations into ``store`` (the job keeps their checksum), the evaluation rollouts to
    what the report reads, the policy to the policy that acts (``acting_policy``)."""
    if (job_dir / JOB_FILE).is_file():
        checksum = store_demonstrations(Demonstrations.load(job_dir / JOB_FILE), store)
        (job_dir / CHECKSUM_FILE).write_text(checksum + "\n")
        (job_dir / JOB_FILE).unlink()
    if (job_dir / EVAL_ROLLOUTS).is_file():
        if agent_states_read(JobSummary.load(job_dir)):
            agent_states_only(job_dir / EVAL_ROLLOUTS)
        else:
            (job_dir / EVAL_ROLLOUTS).unlink()
    if (job_dir / POLICY).is_file():
        acting_policy(job_dir / POLICY, job_dir / POLICY)


def adopt_recording(job_dir: Path, demos: Demonstrations, store: Path, code_revision: str) -> bool:
    """Stores ``demos``, a new recording of what a job's ``demos.sha256`` names; where it is another content,
    points the job to it and records that in ``demos.rerecorded.json``. True where it is the job's own."""
    original = (job_dir / CHECKSUM_FILE).read_text().strip()
    checksum = store_demonstrations(demos, store)
    if checksum != original:
        Rerecording(original, checksum, code_revision, recording_platform()).save(job_dir)
        (job_dir / CHECKSUM_FILE).write_text(checksum + "\n")
    return checksum == original


def record_missing(jobs: list[Path], store: Path) -> None:
    """``adopt_recording`` for every job in ``unstored_demonstrations(jobs)``, with this checkout's
    ``record_expert``, each (env, n_trajectories, seed) recorded once (the seed: the job's ``demos.recording_seed``
    where it set one)."""
    from irlbench.trainer import git_revision  # the trainer's imports (SB3) only where something is recorded

    recordings: dict[tuple[str, int, int], Demonstrations] = {}
    revision = git_revision()
    for job in unstored_demonstrations(jobs, store):
        env, n_trajectories, _ = scripted_source(job)
        source = (env, n_trajectories, stored_recording_seed(OmegaConf.load(job / "config.yaml")))
        if source not in recordings:
            recordings[source] = record_expert(*source)
        own = adopt_recording(job, recordings[source], store, revision)
        print(f"{job}: {'recovered' if own else 're-recorded'}")


@dataclass(frozen=True)
class _PictureCandidate:
    """What ``picture_records`` reads of a job: a full ``JobRecord`` would load the demonstrations, which a sweep
    resumed from its archive holds only in the archive's store."""

    path: Path
    summary: JobSummary
    label: str


def pictured_jobs(jobs: list[Path]) -> set[Path]:
    """The jobs whose policies the report's pictures replay (``report.pictures.picture_records``: per env that
    renders, the lowest-seed finished oracle and TEXB job): what ``--pictured-policies`` keeps the policy of."""
    from irlbench.report.pictures import picture_records
    from irlbench.report.variant import summary_variant

    summaries = {job: JobSummary.load(job) for job in jobs}
    finished = [_PictureCandidate(job, s, summary_variant(s).label) for job, s in summaries.items() if s.status == "ok"]
    return {record.path for chosen in picture_records(finished).values() for record in chosen.values()}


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
    policies.add_argument(
        "--pictured-policies",
        action="store_true",
        help="keep only the policies the report's pictures replay (run irlbench.robustness on the sweep first)",
    )
    parser.add_argument(
        "--allow-dirty", action="store_true", help=f"archive jobs of a dirty tree too, where each holds its {GIT_DIFF}"
    )
    parser.add_argument(
        "--record-missing",
        action="store_true",
        help="with --in-place: record and store the demonstrations that jobs point to but no store holds",
    )
    args = parser.parse_args(argv)
    if args.in_place == (args.dest is not None):
        parser.error("give DEST_DIR, or --in-place without it")
    if args.record_missing and not args.in_place:
        parser.error("--record-missing goes with --in-place")
    jobs = job_dirs(args.source)
    if not jobs:
        sys.exit(f"irlbench: no job (summary.json) under {args.source}")
    archive = (args.source if args.in_place else args.dest).resolve()
    store = archive.parent / STORE
    try:
        if archive == store:
            raise InputError(f"the archive {archive} would be its own demonstrations store: name it otherwise")
        if args.in_place:
            if args.record_missing:
                record_missing(jobs, store)
            for job in jobs:
                slim_job(job, store)
        else:
            check_clean(jobs, args.allow_dirty)
            unstored = unstored_demonstrations(jobs, store)
            if unstored:
                raise DemonstrationsError(
                    f"{len(unstored)} jobs point to demonstrations stored nowhere above them nor in {store}, e.g. "
                    f"{unstored[0]}: run python -m irlbench.archive --in-place --record-missing on their archive"
                )
            pictured = pictured_jobs(jobs) if args.pictured_policies else None
            shutil.rmtree(args.dest, ignore_errors=True)
            for job in jobs:
                method = JobSummary.load(job).method
                # A transfer job's reward.pt is its source's, and no report replays its policy.
                original = method != TRANSFER
                wanted = (
                    not args.no_policies
                    and (args.policies is None or method in args.policies)
                    and (pictured is None or job in pictured)
                )
                keep_policy = original and wanted
                archive_job(
                    job,
                    args.dest / job.relative_to(args.source.resolve()),
                    store,
                    keep_policy=keep_policy,
                    keep_reward=original,
                )
    except InputError as exc:
        fail(exc)
    target = args.source if args.in_place else args.dest
    size = sum(f.stat().st_size for f in target.rglob("*") if f.is_file())
    print(f"archived {len(jobs)} jobs in {target} ({size / 2**20:.1f} MiB), their demonstrations in {store}")


if __name__ == "__main__":
    main()
