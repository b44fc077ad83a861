"""Demonstrations from what users have (irlbench.demo_sources): an .npz, imitation's trajectories, a Minari
dataset, an SB3 expert; and the one-line refusals of what is none of them."""

from __future__ import annotations

import zipfile

import gymnasium as gym
import numpy as np
import pytest
import yaml
from imitation.data import serialize
from imitation.data.types import Trajectory, TrajectoryWithRew
from stable_baselines3 import PPO, SAC

from irlbench.demo_sources import demonstrations_for, load_path, record_policy, reference_expert
from irlbench.demos import CHECKSUM_FILE, Demonstrations, store_demonstrations
from irlbench.errors import ConfigError, DemonstrationsError, InputError
from irlbench.expert import detect_algorithm, load_policy
from tests.helpers import compose_run

# Two Pendulum episodes of 3 steps, every value distinct: a swapped trajectory, step or field shows.
OBSERVATIONS = [
    np.arange(12, dtype=np.float32).reshape(4, 3) / 7 - 0.5,
    np.arange(12, 24, dtype=np.float32).reshape(4, 3),
]
ACTIONS = [np.array([[0.5], [-1.0], [1.75]], np.float32), np.array([[-0.25], [1.5], [0.125]], np.float32)]
REWARDS = [np.array([-1.0, -2.0, -3.5]), np.array([-0.5, -0.25, -4.0])]
RETURNS = [-6.5, -4.75]
SUCCESSES = [True, False]  # the first episode ends in success
TERMINALS = [False, True]  # imitation's `terminal`: the first is cut by its time limit, the second terminates


@pytest.fixture(scope="module")
def env():
    return gym.make("Pendulum-v1")


def assert_hand_data(demos: Demonstrations, returns=RETURNS):
    assert demos.env_id == "Pendulum-v1"
    np.testing.assert_array_equal(demos.observations, np.concatenate(OBSERVATIONS))
    np.testing.assert_array_equal(demos.actions, np.concatenate(ACTIONS))
    np.testing.assert_array_equal(demos.returns, returns)
    assert demos.successes.tolist() == SUCCESSES


def imitation_trajectories(with_rewards: bool = True, observations=OBSERVATIONS, actions=ACTIONS) -> list:
    trajectories = []
    for obs, acts, rews, success, terminal in zip(observations, actions, REWARDS, SUCCESSES, TERMINALS):
        infos = np.array([{} for _ in acts[1:]] + [{"is_success": success}])
        if with_rewards:
            trajectories.append(
                TrajectoryWithRew(obs=obs, acts=acts, infos=infos, terminal=terminal, rews=rews[: len(acts)])
            )
        else:
            trajectories.append(Trajectory(obs=obs, acts=acts, infos=infos, terminal=terminal))
    return trajectories


def test_an_npz_loads_as_saved(tmp_path, env):
    path = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS, ACTIONS, RETURNS, SUCCESSES).save(
        tmp_path / "d.npz"
    )
    assert_hand_data(load_path(path, env))


def test_imitation_trajectories_round_trip_through_its_serialize(tmp_path, env):
    serialize.save(tmp_path / "trajectories", imitation_trajectories())
    assert_hand_data(load_path(tmp_path / "trajectories", env))


def test_imitation_trajectories_without_rewards_have_unrecorded_returns(tmp_path, env):
    serialize.save(tmp_path / "trajectories", imitation_trajectories(with_rewards=False))
    demos = load_path(tmp_path / "trajectories", env)
    assert np.isnan(demos.returns).all()  # never a silent 0
    np.testing.assert_array_equal(demos.actions, np.concatenate(ACTIONS))


def test_imitation_trajectories_of_different_lengths_load_with_their_end_flags(tmp_path, env):
    shorter = [OBSERVATIONS[0], OBSERVATIONS[1][:3]]
    serialize.save(tmp_path / "trajectories", imitation_trajectories(True, shorter, [ACTIONS[0], ACTIONS[1][:2]]))
    demos = load_path(tmp_path / "trajectories", env)
    np.testing.assert_array_equal(demos.lengths, [len(ACTIONS[0]), 2])
    np.testing.assert_array_equal(demos.observations, np.concatenate(shorter))
    np.testing.assert_array_equal(demos.terminated, TERMINALS)
    np.testing.assert_array_equal(demos.truncated, [True, False])


def test_a_minari_dataset_loads_by_local_path(tmp_path, env, monkeypatch):
    minari = pytest.importorskip("minari", reason="minari is an optional extra: pip install irlbench[minari]")
    from minari.data_collector import EpisodeBuffer

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    buffers = [
        EpisodeBuffer(
            id=i,
            observations=obs,
            actions=acts,
            rewards=list(rews),
            terminations=[False] * 3,
            truncations=[False, False, True],
            # a column per step: minari 0.5.4's arrow storage cannot read back scalar infos it wrote
            infos={"success": np.array([[False], [False], [False], [success]])},
        )
        for i, (obs, acts, rews, success) in enumerate(zip(OBSERVATIONS, ACTIONS, REWARDS, SUCCESSES))
    ]
    minari.create_dataset_from_buffers("pendulum/hand-v0", buffers, env="Pendulum-v1", data_format="arrow")
    assert_hand_data(load_path(tmp_path / "pendulum" / "hand-v0", env))
    assert_hand_data(load_path(tmp_path / "pendulum" / "hand-v0" / "data", env))


def test_a_minari_dataset_without_minari_names_the_extra(tmp_path, env, monkeypatch):
    (tmp_path / "dataset" / "data").mkdir(parents=True)
    (tmp_path / "dataset" / "data" / "metadata.json").write_text("{}")
    monkeypatch.setitem(__import__("sys").modules, "minari", None)  # import minari raises ImportError
    with pytest.raises(DemonstrationsError) as err:
        load_path(tmp_path / "dataset", env)
    assert str(err.value) == (
        f"demos.path {tmp_path / 'dataset'} is a Minari dataset: pip install irlbench[minari] to read it"
    )


@pytest.fixture(scope="module")
def unfitted_ppo(tmp_path_factory):
    """An untrained PPO expert on Pendulum: its deterministic actions are its policy's, not the scripted
    expert's (which swings up: returns about -150 against about -1,200 here)."""
    path = tmp_path_factory.mktemp("expert") / "expert.zip"
    model = PPO(
        "MlpPolicy", "Pendulum-v1", n_steps=64, batch_size=64, seed=3, device="cpu", policy_kwargs={"ortho_init": False}
    )  # torch's default init: actions of order 0.1, where SB3's orthogonal init gives about 1e-4
    model.save(path)
    return path, model


def test_an_sb3_expert_records_its_deterministic_episodes(unfitted_ppo, env):
    path, model = unfitted_ppo
    assert detect_algorithm(path) == "ppo"
    demos = record_policy(load_policy(path, None, env), "Pendulum-v1", 3, seed=2)
    assert (demos.n_trajectories, demos.lengths.tolist(), demos.env_id) == (3, [200] * 3, "Pendulum-v1")
    assert demos.truncated.all() and not demos.terminated.any()  # Pendulum-v1 ends by its time limit
    acted_on = np.concatenate([obs[:-1] for obs in demos.episode_observations])
    expected, _ = model.predict(acted_on, deterministic=True)
    np.testing.assert_allclose(demos.actions, expected, atol=1e-6)
    first, _ = gym.make("Pendulum-v1").reset(seed=2 * 100_003)  # record_expert's episode seeds
    np.testing.assert_array_equal(demos.observations[0], first)
    assert np.all(demos.returns < 0) and not demos.successes.any()


def test_a_job_with_an_expert_trains_on_its_recording_and_scores_against_it(unfitted_ppo, env, tmp_path):
    path, model = unfitted_ppo
    run = compose_run(f"demos.expert={path}", "demos.n_trajectories=2", f"demos.cache_dir={tmp_path / 'cache'}")
    demos = demonstrations_for(run, env)
    expected, _ = model.predict(demos.episode_observations[1][:-1], deterministic=True)
    np.testing.assert_allclose(demos.episode_actions[1], expected, atol=1e-6)
    observations = demos.observations[:5]
    given = model.predict(observations, deterministic=True)[0]
    np.testing.assert_allclose(reference_expert(run, env)(observations), given, atol=1e-6)
    assert not (tmp_path / "cache").exists()  # the scripted expert recorded nothing
    scripted = reference_expert(compose_run(), env)(observations)
    assert not np.allclose(scripted, given, atol=1e-2)


def test_the_algorithm_is_read_from_the_zip_or_named(tmp_path, env):
    SAC("MlpPolicy", "Pendulum-v1", buffer_size=100, seed=0, device="cpu").save(tmp_path / "sac.zip")
    assert detect_algorithm(tmp_path / "sac.zip") == "sac"
    with pytest.raises(InputError) as err:
        load_policy(tmp_path / "sac.zip", "ppo", env)
    assert str(err.value).startswith(f"demos.expert {tmp_path / 'sac.zip'} does not load as PPO (")
    assert "\n" not in str(err.value)


def test_a_zip_that_is_not_sb3_is_refused_in_one_line(tmp_path, env):
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as archive:
        archive.writestr("readme.txt", "not a model")
    (tmp_path / "text.zip").write_text("plain text")
    for name in ("other.zip", "text.zip"):
        with pytest.raises(InputError) as err:
            load_policy(tmp_path / name, None, env)
        message = str(err.value)
        assert message.startswith(f"demos.expert {tmp_path / name} is not a Stable-Baselines3 model zip (")
        assert message.endswith("): give a file written by PPO.save or SAC.save") and "\n" not in message


def test_an_expert_of_another_env_is_refused(unfitted_ppo):
    with pytest.raises(InputError) as err:
        load_policy(unfitted_ppo[0], None, gym.make("MountainCarContinuous-v0"))
    assert str(err.value) == (
        f"demos.expert {unfitted_ppo[0]}: its observation (3,) / action (1,) shapes do not match env "
        "MountainCarContinuous-v0 ((2,) / (1,))"
    )


def test_a_missing_path_is_refused_naming_what_is_accepted(tmp_path, env):
    with pytest.raises(DemonstrationsError) as err:
        load_path(tmp_path / "nowhere", env)
    assert str(err.value) == (
        f"demos.path {tmp_path / 'nowhere'} does not exist: give an .npz written by "
        "irlbench.demos.Demonstrations.save, a directory written by imitation.data.serialize.save, or a Minari "
        "dataset directory"
    )
    with pytest.raises(InputError) as err:
        load_policy(tmp_path / "nowhere.zip", None, env)
    assert str(err.value) == (
        f"demos.expert {tmp_path / 'nowhere.zip'} does not exist: give a Stable-Baselines3 model zip (PPO.save, "
        "SAC.save)"
    )


def test_a_directory_that_is_not_imitations_is_refused(tmp_path, env):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "episodes.csv").write_text("obs,act\n")
    with pytest.raises(DemonstrationsError) as err:
        load_path(tmp_path / "mine", env)
    assert str(err.value).startswith(
        f"demos.path {tmp_path / 'mine'} is a directory of neither imitation's trajectories (dataset_info.json, "
        "state.json) nor a Minari dataset (metadata.json): give an .npz"
    )


def test_trajectories_of_another_obs_dim_are_refused(tmp_path, env):
    wide = [np.concatenate([obs, obs[:, :1]], axis=1) for obs in OBSERVATIONS]
    serialize.save(tmp_path / "wide", imitation_trajectories(observations=wide))
    with pytest.raises(DemonstrationsError) as err:
        load_path(tmp_path / "wide", env)
    assert str(err.value) == (
        f"demos.path {tmp_path / 'wide'}: obs dim 4 / action dim (1,) do not match env Pendulum-v1 "
        "(obs (3,), action (1,))"
    )


def test_a_directory_must_hold_demos_n_trajectories(tmp_path, env):
    serialize.save(tmp_path / "trajectories", imitation_trajectories())
    run = compose_run(f"demos.path={tmp_path / 'trajectories'}", "demos.n_trajectories=5")
    with pytest.raises(DemonstrationsError) as err:
        demonstrations_for(run, env)
    assert str(err.value) == (
        f"demos.path {tmp_path / 'trajectories'} holds 2 trajectories, demos.n_trajectories is 5: set "
        "demos.n_trajectories=2 (all of them are used)"
    )


def test_a_path_and_an_expert_together_are_refused(tmp_path):
    with pytest.raises(ConfigError) as err:
        compose_run(f"demos.path={tmp_path / 'd.npz'}", f"demos.expert={tmp_path / 'e.zip'}")
    assert str(err.value) == (
        f"invalid config: demos.path must be null when demos.expert is set (one source of demonstrations; "
        f"demos.expert={tmp_path / 'e.zip'}: give demos.expert=null with demos.path) (got '{tmp_path / 'd.npz'}')"
    )
    # HalfCheetah's demos default to the committed expert: a file of one's own replaces it as the message says
    path = tmp_path / "d.npz"
    assert compose_run("env=halfcheetah", f"demos.path={path}", "demos.expert=null").demos.path == str(path)


@pytest.mark.slow
def test_the_trainer_takes_demonstrations_and_the_expert_level_from_demos_expert(unfitted_ppo, tmp_path):
    from irlbench.evaluation import Evaluator, evaluation_seeds
    from irlbench.trainer import Job

    path, _ = unfitted_ppo
    run = compose_run("method=oracle", f"demos.expert={path}", f"demos.cache_dir={tmp_path / 'cache'}")
    job = Job(run, tmp_path / "job")
    job.setup()
    env = gym.make("irlbench/Pendulum-v1")
    recorded = record_policy(load_policy(path, None, env), "irlbench/Pendulum-v1", run.demos.n_trajectories, run.seed)
    assert Demonstrations.load(job.staging / "demos.npz").checksum() == recorded.checksum()
    evaluator = Evaluator("irlbench/Pendulum-v1", {}, evaluation_seeds(run.seed, run.experiment.n_final_eval_episodes))
    given = evaluator.evaluate(load_policy(path, None, env)).metrics()["eval_return_mean"]
    assert job.summary.reference.expert_return_mean == pytest.approx(given, rel=1e-9)
    assert given < -400  # far from the scripted expert's (about -150): the levels are not the scripted expert's


def archived_job(archive, name: str, demos: Demonstrations, seed: int, **demos_config) -> None:
    """A job of ``archive`` as the archive keeps it: its config and its demonstrations' checksum, the file stored
    in ``archive/demos``."""
    job_dir = archive / "sweep" / name
    job_dir.mkdir(parents=True)
    config = {"env": {"name": "pendulum"}, "demos": {"n_trajectories": 2, "path": None, **demos_config}, "seed": seed}
    (job_dir / "config.yaml").write_text(yaml.safe_dump(config))
    (job_dir / CHECKSUM_FILE).write_text(store_demonstrations(demos, archive / "demos") + "\n")


def test_a_recording_the_archive_holds_is_trained_on_rather_than_recorded_again(tmp_path, env):
    archive = tmp_path / "archive"
    hand = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS, ACTIONS, RETURNS, SUCCESSES)
    reversed_ = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS[::-1], ACTIONS[::-1], RETURNS[::-1], SUCCESSES)
    archived_job(archive, "texb_seed0", hand, seed=0)
    archived_job(archive, "gail_seed0", hand, seed=0)  # the sweep's other methods share the recording
    archived_job(archive, "texb_seed1", reversed_, seed=1)
    archived_job(archive, "own_file_seed0", reversed_, seed=0, path="mine.npz")  # not a recording: passed over
    archived_job(archive, "expert_seed0", reversed_, seed=0, expert=str(tmp_path / "expert.zip"))  # another source
    cache = tmp_path / "cache"

    def trained_on(seed: int) -> Demonstrations:
        run = compose_run(
            "demos.n_trajectories=2", f"demos.archive={archive}", f"demos.cache_dir={cache}", f"seed={seed}"
        )
        return demonstrations_for(run, env)

    assert_hand_data(trained_on(0))
    assert trained_on(1).checksum() == reversed_.checksum()
    assert not cache.exists()  # nothing recorded
    recorded = trained_on(2)  # the archive holds no seed 2: recorded here, as without demos.archive
    assert cache.is_dir() and recorded.lengths.tolist() == [200, 200]


def test_a_recording_seed_gives_every_job_that_seeds_recording_here_and_from_the_archive(tmp_path, env):
    cache = tmp_path / "cache"

    def trained_on(seed: int, *extra: str) -> Demonstrations:
        run = compose_run("demos.n_trajectories=2", f"demos.cache_dir={cache}", f"seed={seed}", *extra)
        return demonstrations_for(run, env)

    own = {seed: trained_on(seed).checksum() for seed in (3, 5)}
    assert own[3] != own[5]
    assert trained_on(5, "demos.recording_seed=3").checksum() == own[3]  # recorded here: seed 3's episodes
    archive = tmp_path / "archive"
    hand = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS, ACTIONS, RETURNS, SUCCESSES)
    archived_job(archive, "texb_seed1", hand, seed=1, recording_seed=4)  # seed 1 trained on seed 4's recording
    assert trained_on(2, f"demos.archive={archive}", "demos.recording_seed=4").checksum() == hand.checksum()
    assert trained_on(4, f"demos.archive={archive}").checksum() == hand.checksum()
    assert trained_on(1, f"demos.archive={archive}").checksum() != hand.checksum()  # its own seed's: recorded here


def test_a_negative_recording_seed_is_refused_in_one_line():
    with pytest.raises(ConfigError) as err:
        compose_run("demos.recording_seed=-1")
    assert str(err.value) == (
        "invalid config: demos.recording_seed must be null (each job's own seed) or a seed >= 0 (got -1)"
    )


def test_two_recordings_of_one_source_in_the_archive_are_refused_naming_both(tmp_path, env):
    archive = tmp_path / "archive"
    hand = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS, ACTIONS, RETURNS, SUCCESSES)
    other = Demonstrations.from_episodes("Pendulum-v1", OBSERVATIONS[::-1], ACTIONS[::-1], RETURNS, SUCCESSES)
    archived_job(archive, "texb_seed0", hand, seed=0)
    archived_job(archive, "gail_seed0", other, seed=0)
    run = compose_run("demos.n_trajectories=2", f"demos.archive={archive}", "seed=0")
    with pytest.raises(DemonstrationsError) as err:
        demonstrations_for(run, env)
    message = str(err.value)
    assert message.startswith(f"demos.archive {archive} holds 2 recordings of pendulum's n_trajectories=2 seed=0: ")
    assert hand.checksum() in message and other.checksum() in message and "\n" not in message


def test_an_archive_that_does_not_exist_is_refused_in_one_line(tmp_path):
    with pytest.raises(ConfigError) as err:
        compose_run(f"demos.archive={tmp_path / 'none'}")
    assert str(err.value) == (
        "invalid config: demos.archive must be null or an existing folder of archived sweeps (e.g. reports/data) "
        f"(got '{tmp_path / 'none'}')"
    )
