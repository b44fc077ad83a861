"""The report's tables from loaded job records: hand-made job folders, no training."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest

from irlbench.report import intervals
from irlbench.report.load import load_records
from irlbench.report.pictures import picture_records
from irlbench.report.summary import summary_lines
from irlbench.report.tables import compute_tables
from irlbench.summary import JobSummary, ReferenceLevels

REFERENCE = ReferenceLevels(
    expert_return_mean=0.0, expert_success_rate=math.nan, random_return_mean=-100.0, random_success_rate=math.nan
)


def make_job(
    folder: Path, method: str, seed: int, returns: list[float], *, protocol: int = 3, source: dict | None = None
) -> Path:
    """A finished Pendulum job: its summary (final return = the last of ``returns``) and metrics.csv."""
    folder.mkdir(parents=True)
    steps = [1000 * i for i in range(len(returns))]
    pd.DataFrame({"timesteps": steps, "eval_return_mean": returns}).to_csv(folder / "metrics.csv", index=False)
    JobSummary(
        method=method,
        env="pendulum",
        gym_id="irlbench/Pendulum-v1",
        seed=seed,
        experiment="test",
        config_hash=f"{method}-{seed}-{protocol}",
        overrides=[f"method={method}", f"seed={seed}"],
        git_revision="0123456789",
        protocol_version=protocol,
        requested_total_timesteps=steps[-1],
        total_timesteps=steps[-1],
        status="ok",
        timesteps_done=steps[-1],
        reference=REFERENCE,
        final={"eval_return_mean": returns[-1], "eval_return_std": 1.0},
        method_details={"source": source} if source else {},
        wall_time_s=1.0,
    ).save(folder)
    return folder


# normalized final scores: texb 0.9 0.6 0.75 0.8 0.95, gail 0.5 0.7 0.2, oracle 1.0 0.97 0.99
FINALS = {"texb": [-10, -40, -25, -20, -5], "gail": [-50, -30, -80], "oracle": [0, -3, -1]}


def sweep(root: Path, methods=("texb", "gail", "oracle"), protocol: int = 3) -> Path:
    for method in methods:
        for seed, final in enumerate(FINALS[method]):
            make_job(root / f"{method}_{seed}", method, seed, [-100.0, -60.0, final], protocol=protocol)
    return root


@pytest.mark.parametrize("exact", [True, False], ids=["exact", "drawn"])
def test_the_same_jobs_give_the_same_numbers_whatever_else_a_report_holds(tmp_path, monkeypatch, exact):
    """Intervals are seeded by what is compared: input order and other sweeps alongside change nothing."""
    if not exact:
        monkeypatch.setattr(intervals, "EXACT_LIMIT", 1)
    texb = sweep(tmp_path / "texb", methods=("texb",))
    others = sweep(tmp_path / "others", methods=("gail", "oracle"))
    transfer = tmp_path / "transfer"
    for seed, final in enumerate([-30.0, -35.0, -20.0, -45.0, -15.0]):
        source = {
            "method": "texb",
            "overrides": [],
            "config_hash": f"texb-{seed}-3",
            "path": str(texb / f"texb_{seed}"),
        }
        make_job(transfer / f"t{seed}", "transfer", 100 + seed, [-100.0, final], source=source)
    alone = compute_tables(load_records([texb]), reps=500).aggregate
    mixed = compute_tables(load_records([transfer, others, texb]), reps=500)
    columns = ["iqm_normalized_score", "ci_low", "ci_high"]
    row = mixed.aggregate.set_index("method").loc["texb", columns]
    assert row.equals(alone.set_index("method").loc["texb", columns])
    # the transfer table and the aggregate table: one computation for the same jobs
    transferred = mixed.transfer.set_index("method").loc["transfer[texb]", columns]
    assert transferred.equals(mixed.aggregate.set_index("method").loc["transfer[texb]", columns])
    learning = mixed.transfer.set_index("method").loc["transfer[texb]"]  # its sources: the five texb jobs
    assert (learning.learning_ci_low, learning.learning_ci_high) == (row.ci_low, row.ci_high)


def test_jobs_of_different_protocol_versions_are_never_pooled(tmp_path):
    old = sweep(tmp_path / "old", methods=("texb",), protocol=2)
    new = tmp_path / "new"
    for seed, final in enumerate([-2.0, -4.0, -6.0]):
        make_job(new / f"texb_{seed}", "texb", seed, [-100.0, final], protocol=3)
    tables = compute_tables(load_records([old, new]), reps=500)
    aggregate = tables.aggregate.set_index("method")
    assert aggregate.loc["texb", "n_runs"] == 3 and aggregate.loc["texb (protocol 2)", "n_runs"] == 5
    assert aggregate.loc["texb", "iqm_normalized_score"] == pytest.approx(0.96)  # (98 + 96 + 94) / 3 / 100
    assert "texb (protocol 2)" in tables.curve_stats["method"].tolist()
    assert any("no statistic pools them" in line for line in summary_lines(tables))


def test_references_are_labelled_and_never_ranked_as_learned(tmp_path):
    jobs = sweep(tmp_path / "sweep")
    source = {"method": "oracle", "overrides": [], "config_hash": "oracle-0-3", "path": str(jobs / "oracle_0")}
    for seed in range(3):
        make_job(tmp_path / "t" / f"o{seed}", "transfer", 100 + seed, [-100.0, 0.0 - seed], source=source)
    tables = compute_tables(load_records([jobs, tmp_path / "t"]), reps=500)
    lines = summary_lines(tables)
    ranking = next(line for line in lines if line.startswith("Ranking at the defaults"))
    learned, references = ranking.split("; references ")
    assert "on pendulum: texb " in learned and "oracle" not in learned
    assert sorted(part.split(" ")[0] for part in references.split("], ")) == ["oracle", "transfer[oracle]"]
    poi = tables.probability_of_improvement.set_index("over")
    assert poi.loc["transfer[oracle]", "over_is_reference"] and not poi.loc["gail", "over_is_reference"]


def test_the_oracles_transfer_in_a_shifted_env_is_that_shifts_reference(tmp_path):
    jobs = sweep(tmp_path / "sweep")
    for method in ("oracle", "texb"):
        source = {"method": method, "overrides": [], "config_hash": f"{method}-0-3", "path": str(jobs / f"{method}_0")}
        for seed in range(3):
            job = make_job(tmp_path / "t" / f"{method}{seed}", "transfer", 100 + seed, [-100.0, -seed], source=source)
            summary = JobSummary.load(job)
            shifted = replace(summary, overrides=[*summary.overrides, "env.kwargs.m=1.2"])
            shifted.save(job)
    lines = summary_lines(compute_tables(load_records([jobs, tmp_path / "t"]), reps=500))
    transfers = next(line for line in lines if line.startswith("Reward transfer"))
    assert "transfer[oracle][env.kwargs.m=1.2] (reference)" in transfers
    assert "transfer[texb][env.kwargs.m=1.2]" in transfers and "transfer[texb][env.kwargs.m=1.2] (" not in transfers


def test_references_are_the_oracle_and_its_transfer_in_every_variant_and_protocol():
    from irlbench.report.variant import Variant

    oracle, texb, shifted = Variant("oracle"), Variant("texb"), (("env.kwargs.m", "1.3"),)
    references = {
        "oracle": oracle,
        "oracle[ppo.learning_rate=0.001]": Variant("oracle", settings=(("ppo.learning_rate", "0.001"),)),
        "oracle (protocol 2)": Variant("oracle", protocol=2),
        "transfer[oracle]": Variant("transfer", source=oracle),
        "transfer[oracle][env.kwargs.m=1.3]": Variant("transfer", env_options=shifted, source=oracle),
        "transfer[oracle[ppo.n_epochs=5]]": Variant(
            "transfer", source=Variant("oracle", settings=(("ppo.n_epochs", "5"),))
        ),
        "transfer[oracle] (protocol 2)": Variant("transfer", source=oracle, protocol=2),
    }
    learned = {
        "texb": texb,
        "oracle2": Variant("oracle2"),
        "transfer[texb]": Variant("transfer", source=texb),
        "transfer[texb][env.kwargs.m=1.3]": Variant("transfer", env_options=shifted, source=texb),
        "gail (protocol 2)": Variant("gail", protocol=2),
    }
    for label, variant in {**references, **learned}.items():
        assert variant.label == label
        assert variant.is_reference == (label in references), label


def test_a_revision_whose_training_code_changed_since_is_named_stale_and_an_unknown_one_is_not():
    import subprocess

    from irlbench.report.provenance import REPO, job_result_paths, stale_revisions

    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True, check=False
    ).stdout.strip()
    if not head:
        pytest.skip("not a git checkout")
    paths = {
        *job_result_paths("tiago_push", "tiago_push", "oracle"),
        *job_result_paths("halfcheetah", "tiago_push", "oracle"),
    }
    if subprocess.run(["git", "diff", "--quiet", "HEAD", "--", *paths], cwd=REPO, check=False).returncode:
        pytest.skip("the training code has uncommitted changes: HEAD itself differs from it")
    protocol_2 = "7433ee152684eaa69b169eb6fcc37e51e235e746"  # the committed TIAGo sweep's revision
    push = ("tiago_push", "tiago_push", "oracle")
    assert stale_revisions(
        [(head, *push), (protocol_2, *push), (protocol_2, *push), ("unknown", *push), ("0" * 40, *push)]
    ) == [protocol_2]
    # Since the push gate's revision only conf/demos/halfcheetah.yaml changed (at 8c38ce3), and d19ea76 preceded
    # the gate's conf/ppo/tiago_push.yaml: a push job of the gate is current, HalfCheetah's file is not its own.
    gate, before_gate = "8eaed71c7715da7a328c849c8b4b568da9768d56", "d19ea76"
    assert stale_revisions([(gate, *push), (before_gate, *push)]) == [before_gate]
    assert stale_revisions([(gate, "halfcheetah", "tiago_push", "oracle")]) == [gate]


def test_a_job_current_but_for_a_declared_neutral_commit_is_current_and_the_report_names_the_commit():
    """Push jobs of 4d2649a (the sweep's revision) differ from this checkout's code by declared commits alone
    (ac02363, the config hash, and later ones), crossing a change of irlbench/demos.py that a8ff4e8 made and
    df29fb4 undid; a revision before the push gate's PPO file stays stale. Undeclared, those jobs are stale."""
    import subprocess

    import pandas as pd

    from irlbench.report.provenance import REPO, neutral_commits, stale_revisions
    from irlbench.report.summary import _data_warnings

    if subprocess.run(["git", "cat-file", "-e", "4d2649a"], cwd=REPO, capture_output=True, check=False).returncode:
        pytest.skip("not a git checkout with this history")
    config_hash_change = "ac02363fab84d7183d777ebd1ab9a7ab992a77ba"
    jobs = [("4d2649a", "tiago_push", "tiago_push", method) for method in ("texb", "oracle")]
    assert stale_revisions([*jobs, ("d19ea76", "tiago_push", "tiago_push", "oracle")]) == ["d19ea76"]
    assert neutral_commits(jobs)[0] == config_hash_change
    table = pd.DataFrame(
        [
            {"method": m, "algorithm": m, "env": e, "experiment": x, "status": "ok", "protocol_version": 3}
            | {"git_revision": r, "seed": 0}
            for r, e, x, m in jobs
        ]
    )
    (note,) = [line for line in _data_warnings(table) if "result-neutral" in line]
    assert "ac02363 (trainer.config_hash" in note
    assert not [line for line in _data_warnings(table) if "have changed since" in line]
    assert "ac02363" not in " ".join(_data_warnings(table.assign(git_revision="ac02363")))


def test_each_declared_result_neutral_commit_is_one_of_this_history_that_changed_result_code_in_order():
    import subprocess

    from irlbench.report.provenance import REPO, RESULT_CODE, RESULT_NEUTRAL_COMMITS

    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=False)

    if git("rev-parse", "HEAD").returncode:
        pytest.skip("not a git checkout")
    history = git("rev-list", "--reverse", "HEAD").stdout.split()
    declared = list(RESULT_NEUTRAL_COMMITS)
    assert all(commit in history for commit in declared), declared  # full hashes of HEAD's line
    assert sorted(declared, key=history.index) == declared
    for commit in declared:
        changed = git("diff", "--name-only", f"{commit}^", commit, "--", *RESULT_CODE, "irlbench/envs", "conf").stdout
        assert changed.strip(), f"{commit} changed no result code: nothing to declare"
        assert RESULT_NEUTRAL_COMMITS[commit].strip(), commit


def test_a_jobs_env_code_is_its_own_modules_and_the_shared_ones_not_another_envs():
    from irlbench.report.provenance import SHARED_ENV_CODE, env_code

    envs = "irlbench/envs/"
    own = {env: set(env_code(env)) - set(SHARED_ENV_CODE) for env in ("pendulum", "tiago_reach", "tiago_push")}
    assert own["pendulum"] == {envs + "pendulum.py"}
    assert own["tiago_reach"] == {envs + "tiago_reach.py", envs + "tiago_scene.py", envs + "tiago_features.py"}
    assert own["tiago_push"] == {envs + "tiago_push.py", envs + "tiago_scene.py", envs + "tiago_push_features.py"}
    assert set(env_code("gym:Pendulum-v1")) - set(SHARED_ENV_CODE) == {envs + "gym_env.py"}
    assert env_code("a_plugin_not_installed") == ("irlbench/envs",)  # its code is unknown here: all of it counts


def test_a_variants_staleness_is_judged_on_its_registry_methods_config_file():
    """texb[features=task] composes conf/method/texb.yaml: that is the file the warning checks and names."""
    import pandas as pd

    from irlbench.report.summary import _data_warnings

    protocol_2 = "7433ee152684eaa69b169eb6fcc37e51e235e746"  # a revision whose training code has changed since
    jobs = pd.DataFrame(
        [
            {
                "method": "texb[features=task]",
                "algorithm": "texb",
                "env": "tiago_reach",
                "experiment": "tiago",
                "status": "ok",
                "protocol_version": 3,
                "git_revision": protocol_2,
                "seed": seed,
            }
            for seed in range(5)
        ]
    )
    (warning,) = [line for line in _data_warnings(jobs) if "have changed since" in line]
    assert "conf/method/texb.yaml" in warning and "texb[features=task].yaml" not in warning


def test_pictures_show_the_defaults_job_else_the_first_variant():
    """A variant-only sweep (the long-budget one) still gets its pictures; where the defaults ran, they are shown."""

    def record(method: str, label: str, seed: int) -> SimpleNamespace:
        return SimpleNamespace(label=label, summary=SimpleNamespace(env="tiago_reach", method=method, seed=seed))

    records = [
        record("texb", "texb[alpha=0.1]", 0),
        record("texb", "texb", 2),
        record("texb", "texb", 1),
        record("oracle", "oracle[experiment.total_timesteps=9]", 1),
        record("oracle", "oracle[experiment.total_timesteps=10]", 3),
        record("transfer", "transfer[oracle]", 100),
        record("gail", "gail", 0),
    ]
    chosen = picture_records(records)["tiago_reach"]
    assert set(chosen) == {"texb", "oracle"}
    assert (chosen["texb"].label, chosen["texb"].summary.seed) == ("texb", 1)
    assert (chosen["oracle"].label, chosen["oracle"].summary.seed) == ("oracle[experiment.total_timesteps=10]", 3)


def test_each_record_carries_its_variant_and_the_written_jobs_table_holds_labels_only(tmp_path):
    from irlbench.report import build_report
    from irlbench.report.collect import JOB_COLUMNS
    from irlbench.report.variant import Variant

    for seed in range(2):
        make_job(tmp_path / "s" / f"new{seed}", "texb", seed, [-100.0, -10.0])
        make_job(tmp_path / "s" / f"old{seed}", "texb", seed, [-100.0, -20.0], protocol=2)
    records = load_records([tmp_path / "s"])
    assert [r.variant for r in records] == [Variant("texb")] * 2 + [Variant("texb", protocol=2)] * 2
    build_report([tmp_path / "s"], tmp_path / "out", reps=200)
    jobs = pd.read_csv(tmp_path / "out" / "jobs.csv")
    assert list(jobs.columns) == list(JOB_COLUMNS)  # the Variant column stays internal
    assert sorted(set(jobs["method"])) == ["texb", "texb (protocol 2)"]
