"""Pictures, as the paper's Figure 2: per env that renders offscreen (``EnvInfo.picture_kwargs``), the
scene and a filmstrip of the final oracle and TEXB policies on their first evaluation episode.

Rendering needs the jobs' ``policy.zip`` (archive them with ``KEEP_POLICIES``, see
multirun_scripts/archive_sweep.sh) and an OpenGL backend; without either the report still builds and
says why a picture is missing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from irlbench.envs import ENVS
from irlbench.errors import RenderUnavailableError
from irlbench.rendering import replay_job
from irlbench.report.plots import save_figure

PICTURE_METHODS = ("oracle", "texb")  # the paper's Figure 2: PPO on the true reward, and TEXB
N_FRAMES = 6  # per filmstrip, evenly over the episode


@dataclass
class EnvPictures:
    """What the report shows for one env: figure paths (relative to the report) and why any is missing."""

    scene: str | None = None
    filmstrips: dict[str, str] = field(default_factory=dict)  # method -> path
    captions: dict[str, str] = field(default_factory=dict)  # method -> job, seed, final success
    missing: list[str] = field(default_factory=list)  # one line each


def picture_jobs(ok: pd.DataFrame) -> pd.DataFrame:
    """Per env with pictures and per method in ``PICTURE_METHODS``: its lowest-seed finished job."""
    envs = [env for env in ok["env"].unique() if ENVS[env].picture_kwargs is not None]
    chosen = ok[ok["env"].isin(envs) & ok["method"].isin(PICTURE_METHODS)]
    return chosen.sort_values(["env", "method", "seed"]).groupby(["env", "method"], sort=True).head(1)


def draw_pictures(ok: pd.DataFrame, figure_dir: Path) -> dict[str, EnvPictures]:
    """Renders the pictures of every env of ``ok`` that defines them; env -> EnvPictures."""
    pictures = {env: EnvPictures() for env in sorted(ok["env"].unique()) if ENVS[env].picture_kwargs is not None}
    jobs = picture_jobs(ok)
    for env, result in pictures.items():
        env_jobs = jobs[jobs["env"] == env]
        result.missing += [f"{m}: no finished job" for m in PICTURE_METHODS if m not in set(env_jobs["method"])]
        for job in env_jobs.itertuples():
            if not (Path(job.path) / "policy.zip").is_file():
                result.missing.append(f"{job.method} (seed {job.seed}): no policy.zip in {job.path}")
                continue
            try:
                replay = replay_job(Path(job.path), N_FRAMES)
            except RenderUnavailableError as e:
                result.missing.append(f"{job.method} (seed {job.seed}): {str(e).splitlines()[0]}")
                continue
            if result.scene is None:
                _save_scene(replay.frames[0], figure_dir / f"scene_{env}")
                result.scene = f"figures/scene_{env}.png"
            stem = f"filmstrip_{env}_{job.method}"
            _save_filmstrip(replay.frames, replay.steps, figure_dir / stem)
            result.filmstrips[job.method] = f"figures/{stem}.png"
            outcome = {True: "succeeds", False: "does not succeed", None: "no success signal"}[replay.success]
            result.captions[job.method] = f"{job.method}, seed {job.seed}: {outcome} at the last step"
    return pictures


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
