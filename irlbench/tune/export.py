"""``python -m irlbench.tune.export [the study's overrides]``: the best trial as a Hydra option, and a summary.

Takes the same overrides as ``python -m irlbench.tune`` (they name the study and its storage) and writes, into
the new folder ``tune.export_dir`` (``tuning/<study>/export/``: ``conf/`` and ``summary/``), or with
``tune.replace_committed=true`` into the committed places (replacing what is there):

- ``conf/method/tuned/<env>/<method>.yaml``: ``defaults: [<method>_config, _self_]``, every field of the
  method config the study tuned from, the best trial's parameters in place (marked ``# tuned``), and a
  header naming the study, storage, budget, objective value, date and git revision. Selected with the
  one override ``method=tuned/<env>/<method>`` (a nested option of the ``method`` group; the relative
  default resolves in that group, so its schema is the method's);
- the study summary (``irlbench.tune.summary``), committed in ``tune.report_dir``.
"""

from __future__ import annotations

import datetime
from pathlib import Path

import hydra
import optuna
from omegaconf import DictConfig, OmegaConf

import irlbench.registry  # stores the method, env, ppo, ... schemas in the ConfigStore
import irlbench.tune.schema  # noqa: F401  (stores tune_run_config)
from irlbench.config import to_run_config
from irlbench.errors import InputError, fail
from irlbench.origin import git_revision
from irlbench.run import config_dir
from irlbench.tune.schema import TuneConfig
from irlbench.tune.space import method_params
from irlbench.tune.study import SETTINGS
from irlbench.tune.summary import write_summary


def tuned_config_path(root: Path, env: str, method: str) -> Path:
    return root / "method" / "tuned" / env / f"{method}.yaml"


def tuned_yaml(study: optuna.Study, settings: dict, storage: str) -> str:
    best, job = study.best_trial, settings["job"]
    method, env = job["method"]["name"], job["env"]["name"]
    tuned = method_params(best.params)
    values = {key: value for key, value in {**job["method"], **tuned}.items() if key != "name"}  # name: the schema's
    header = [
        f"# {method} tuned on {env}: python -m irlbench.run method=tuned/{env}/{method}",
        (
            f"# Best trial ({best.number}) of study {study.study_name} in {storage}: {settings['n_trials']} trials, "
            f"seeds {settings['seeds']},"
        ),
        (
            f"# experiment {job['experiment']['name']} ({job['experiment']['total_timesteps']:,} env steps per job); "
            f"objective (mean normalized final score over the tuning seeds) {best.value:.4f}."
        ),
        f"# Exported {datetime.date.today().isoformat()} at git {git_revision()} by python -m irlbench.tune.export.",
        f"# The study: {settings['command']}",
        "defaults:",
        f"  - {method}_config",
        "  - _self_",
    ]
    body = []
    for key, value in values.items():
        line = OmegaConf.to_yaml({key: value}).strip()
        body.append(f"{line}  # tuned" if key in tuned else line)
    return "\n".join(header + body) + "\n"


def export(study: optuna.Study, storage: str, *, conf_root: Path, report_dir: Path) -> tuple[Path, Path]:
    if SETTINGS not in study.user_attrs:
        raise InputError(f"study {study.study_name!r} was not made by python -m irlbench.tune (no settings)")
    settings = study.user_attrs[SETTINGS]
    if not any(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials):
        raise InputError(f"study {study.study_name!r} in {storage} has no completed trial yet")
    job = settings["job"]
    path = tuned_config_path(conf_root, job["env"]["name"], job["method"]["name"])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(tuned_yaml(study, settings, storage))
    return path, write_summary(study, settings, storage=storage, out_dir=report_dir, tuned_path=path)


def destinations(tune: TuneConfig) -> tuple[Path, Path]:
    """Where the export goes: (the conf/ root of the tuned config, the summary's folder). A new folder by default;
    the committed conf/ (or ``tune.tuned_config_dir``) and ``tune.report_dir`` only with ``tune.replace_committed``."""
    if tune.replace_committed:
        return Path(tune.tuned_config_dir or config_dir()), Path(tune.report_dir)
    return Path(tune.export_dir) / "conf", Path(tune.export_dir) / "summary"


def load_study(name: str, storage: str) -> optuna.Study:
    if storage.startswith("sqlite:///") and not Path(storage.removeprefix("sqlite:///")).expanduser().is_file():
        raise InputError(f"no study storage at {storage} (run python -m irlbench.tune first)")
    try:
        return optuna.load_study(study_name=name, storage=storage)
    except KeyError:
        raise InputError(f"no study {name!r} in {storage}") from None


@hydra.main(config_path=config_dir(), config_name="tune", version_base="1.3")
def main(cfg: DictConfig) -> None:
    try:
        tune = to_run_config(cfg).tune
        study = load_study(tune.study_name, tune.storage)
        conf_root, report_dir = destinations(tune)
        tuned, summary = export(study, tune.storage, conf_root=conf_root, report_dir=report_dir)
    except InputError as exc:
        fail(exc)
    print(f"tuned config: {tuned}\nstudy summary: {summary}")
    if not tune.replace_committed:
        print("(a new folder: tune.replace_committed=true exports into conf/ and tune.report_dir instead)")


if __name__ == "__main__":
    main()
