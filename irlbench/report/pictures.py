"""Pictures, as the paper's Figure 2: per env that renders offscreen (``EnvInfo.picture_kwargs``), the
scene and a filmstrip of the final oracle and TEXB policies on their first evaluation episode, and of the
env's scripted expert (where it has one) on the first pictured job's episode.

Rendering needs the jobs' ``policy.zip`` (archives keep every method's unless ``KEEP_POLICIES`` narrows
them, see multirun_scripts/archive_sweep.sh) and an OpenGL backend; without either the report still builds and
says why a picture is missing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from irlbench.envs import ENVS
from irlbench.errors import RenderUnavailableError
from irlbench.rendering import replay_job
from irlbench.report.paths import readable
from irlbench.report.plots import save_figure

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

PICTURE_METHODS = ("oracle", "texb")  # the paper's Figure 2: PPO on the true reward, and TEXB
N_FRAMES = 6  # per filmstrip, evenly over the episode


@dataclass
class EnvPictures:
    """What the report shows for one env: figure paths (relative to the report) and why any is missing."""

    scene: str | None = None
    filmstrips: dict[str, str] = field(default_factory=dict)  # "expert" or a method -> path
    captions: dict[str, str] = field(default_factory=dict)  # "expert" or a method -> job, seed, final success
    missing: list[str] = field(default_factory=list)  # one line each


def picture_records(ok: list[JobRecord]) -> dict[str, dict[str, JobRecord]]:
    """Per env with pictures: per method in ``PICTURE_METHODS``, its lowest-seed finished job at the defaults,
    else (a sweep of variants only, e.g. the long-budget one) of its first variant label in sorted order."""
    chosen: dict[str, dict[str, JobRecord]] = {}
    pictured = [r for r in ok if ENVS[r.summary.env].picture_kwargs is not None and r.summary.method in PICTURE_METHODS]
    # a defaults label is the bare method name, a prefix of each of its variants' "<method>[...]": it sorts first
    for record in sorted(pictured, key=lambda r: (r.label, r.summary.seed)):
        chosen.setdefault(record.summary.env, {}).setdefault(record.summary.method, record)
    return chosen


def draw_pictures(ok: list[JobRecord], figure_dir: Path) -> dict[str, EnvPictures]:
    """Renders the pictures of every env of ``ok`` that defines them; env -> EnvPictures."""
    envs = sorted({r.summary.env for r in ok if ENVS[r.summary.env].picture_kwargs is not None})
    pictures = {env: EnvPictures() for env in envs}
    chosen = picture_records(ok)
    for env, result in pictures.items():
        env_jobs = chosen.get(env, {})
        result.missing += [f"{m}: no finished job" for m in PICTURE_METHODS if m not in env_jobs]
        if ENVS[env].has_expert and env_jobs:  # the expert on the episode of the first pictured job
            _draw_filmstrip(result, "expert", next(iter(env_jobs.values())), env, figure_dir)
        for method, job in env_jobs.items():
            _draw_filmstrip(result, method, job, env, figure_dir)
    return pictures


def _draw_filmstrip(result: EnvPictures, actor: str, job: JobRecord, env: str, figure_dir: Path) -> None:
    """Adds to ``result`` the filmstrip of ``actor`` ("expert" or the job's method) on ``job``'s evaluation
    episode 0 (and the scene, if it has none yet), or the one line saying why it is missing."""
    seed = job.summary.seed
    if actor != "expert" and job.policy is None:
        result.missing.append(f"{actor} (seed {seed}): no policy.zip in {readable(job.path)}")
        return
    try:
        replay = replay_job(job.path, N_FRAMES, actor="expert" if actor == "expert" else "policy")
    except RenderUnavailableError as e:
        result.missing.append(f"{actor} (seed {seed}): {str(e).splitlines()[0]}")
        return
    if result.scene is None:
        _save_scene(replay.frames[0], figure_dir / f"scene_{env}")
        result.scene = f"figures/scene_{env}.png"
    stem = f"filmstrip_{env}_{actor}"
    _save_filmstrip(replay.frames, replay.steps, figure_dir / stem)
    result.filmstrips[actor] = f"figures/{stem}.png"
    outcome = {True: "succeeds", False: "does not succeed", None: "no success signal"}[replay.success]
    job_name = f"{job.label}, seed {seed}"
    who = f"the scripted expert on the episode of {job_name}" if actor == "expert" else job_name
    result.captions[actor] = f"{who}: {outcome} at the last step"


def _save_scene(frame: np.ndarray, stem: Path) -> None:
    fig = Figure(figsize=(4.8, 3.6))
    ax = fig.subplots()
    ax.imshow(frame)
    ax.set_axis_off()
    save_figure(fig, stem)


def _save_filmstrip(frames: list[np.ndarray], steps: list[int], stem: Path) -> None:
    fig = Figure(figsize=(2.0 * len(frames), 1.8), layout="constrained")
    for ax, frame, step in zip(fig.subplots(1, len(frames), squeeze=False)[0], frames, steps):
        ax.imshow(frame)
        ax.set_title(f"step {step}", fontsize="small")
        ax.set_axis_off()
    save_figure(fig, stem)
