"""Bad input on the command line: one line naming what is wrong and what is accepted, exit 2, nothing run.

The entry points run in-process (``run_hydra_main`` as ``python -m`` calls it): Hydra parses ``sys.argv``.
"""

from __future__ import annotations

import sys

import pytest

from irlbench.run import main as run_main
from irlbench.run import run_hydra_main
from irlbench.tune.__main__ import main as tune_main


def one_line_exit_2(entry, args: list[str], monkeypatch, capsys) -> str:
    monkeypatch.delenv("HYDRA_FULL_ERROR", raising=False)
    monkeypatch.setattr(sys, "argv", ["irlbench", *args])
    with pytest.raises(SystemExit) as exited:
        run_hydra_main(entry)
    assert exited.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize(
    "override, expected",
    [
        ("method.alpah=0.2", "method.alpah: no such key in method; its keys, closest first: alpha, "),
        ("seed=abc", "seed: Value 'abc' of type 'str' could not be converted to Integer"),
        ("method=texbb", "method=texbb is no option of method; its options, closest first: texb, exbal, "),
        ("method=tuned/pendulum/texbb", "its options, closest first: tuned/pendulum/texb, tuned/pendulum/exbal, "),
        (
            "method=texb_config",
            "method=texb_config is a schema, not an option of method; its options, closest first: texb,",
        ),
    ],
)
def test_hydra_errors_are_one_line_with_the_valid_choices_closest_first(
    override, expected, tmp_path, monkeypatch, capsys
):
    line = one_line_exit_2(run_main, [override, f"hydra.run.dir={tmp_path / 'run'}"], monkeypatch, capsys)
    assert line.startswith("irlbench: invalid config: ") and expected in line
    assert "_config" not in line.replace("texb_config is a schema", "")  # the schemas are no options
    assert not (tmp_path / "run" / "summary.json").exists()  # nothing ran


def test_the_tuning_entry_point_reports_hydra_errors_the_same_way(tmp_path, monkeypatch, capsys):
    line = one_line_exit_2(tune_main, ["method=gaill", f"hydra.run.dir={tmp_path / 'run'}"], monkeypatch, capsys)
    assert "method=gaill is no option of method; its options, closest first: gail," in line
    line = one_line_exit_2(tune_main, ["tune.n_trial=3", f"hydra.run.dir={tmp_path / 'run'}"], monkeypatch, capsys)
    assert "tune.n_trial: no such key in tune; its keys, closest first: n_trials," in line


def test_an_output_folder_that_cannot_be_created_is_refused(monkeypatch, capsys):
    line = one_line_exit_2(run_main, ["hydra.run.dir=/proc/irlbench-x"], monkeypatch, capsys)
    assert line.startswith("irlbench: invalid config: hydra.run.dir /proc/irlbench-x cannot be created")
    line = one_line_exit_2(run_main, ["-m", "seed=0", "hydra.sweep.dir=/proc/irlbench-y"], monkeypatch, capsys)
    assert "hydra.sweep.dir /proc/irlbench-y cannot be created" in line


def test_zero_parallel_jobs_are_refused(tmp_path, monkeypatch, capsys):
    args = ["-m", "seed=0", "hydra.launcher.n_jobs=0", f"hydra.sweep.dir={tmp_path / 'sweep'}"]
    line = one_line_exit_2(run_main, args, monkeypatch, capsys)
    assert "hydra.launcher.n_jobs must be >= 1, or negative" in line
    assert not (tmp_path / "sweep").exists()
