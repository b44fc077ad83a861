"""Speed checks: the MuJoCo envs' cost and expert quality, and a job's cost against bare PPO.

python -m irlbench.perf env [--env tiago_reach] [--steps N] [--repeats R] [--n-substeps K ...]
    env steps/s next to its physical lower bound -- bare ``mujoco.mj_step`` x substeps plus
    one IK solve per control step, timed in the same run -- their ratio, and the share of an
    env step spent in each part (IK, physics substeps, observation). Several --n-substeps
    values are timed side by side, interleaved repeat by repeat.
python -m irlbench.perf expert [--env tiago_reach] [--episodes N]
    the scripted expert's success rate and mean final position error over seeded episodes.
python -m irlbench.perf expert --env tiago_push [--episodes N] [--seeds S ...]
    the push expert on job seeds S's first N final-evaluation episodes (the evaluator's own, protocol 3):
    success rate and final cube-to-goal distance per seed.
python -m irlbench.perf env-pair [--envs A B] [--steps N] [--repeats R]
    random-action env steps/s of two envs and each one's physics + IK bound, interleaved repeat by repeat
    (the same load on both), and the ratio of their env steps/s.
python -m irlbench.perf reach [--rot-range R ...] [--samples N] [--starts K]
    offline IK reachability: the fraction of targets (the 8 box corners x the 8 orientation
    extremes, and N uniform samples) that IK reaches from the nominal arm pose, and from the
    nominal pose or any of K random starts.
python -m irlbench.perf overhead [--env tiago_reach] [--steps N] [--runs R] [--method oracle] [override ...]
    an irlbench job against bare SB3 PPO with the same settings, one process per run, alternating: the
    medians of wall time and peak memory, their ratios, and the split of the job's time by part. Any env
    the run knows: ``--env gym --method texb env.id=<id> demos.path=<file>``, a plugin's with its
    ``hydra.searchpath=[pkg://...]``. The other commands time the TIAGo++ envs' physics and IK: TIAGo only.
"""

from __future__ import annotations

import argparse
import itertools
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mink
import mujoco
import numpy as np
from hydra.errors import CompactHydraException

from irlbench.envs.tiago_push import TiagoPushEnv, TiagoPushExpert
from irlbench.envs.tiago_reach import TARGET_POS_HIGH, TARGET_POS_LOW, TiagoReachEnv, TiagoReachExpert
from irlbench.envs.tiago_scene import ARM_JOINTS, EE_SITE, matrix_to_rotvec, rotvec_to_matrix
from irlbench.errors import InputError
from irlbench.hydra_checks import one_line

ENVS = {"tiago_reach": (TiagoReachEnv, TiagoReachExpert), "tiago_push": (TiagoPushEnv, TiagoPushExpert)}


def horizon(name: str) -> int:
    """Episode length, as the env registry (the one source of truth) states it."""
    from irlbench.envs import ENVS as REGISTRY

    return REGISTRY[name].horizon


def _rate(run, steps: int) -> float:
    """Steps per second of one ``run(steps)``."""
    start = time.perf_counter()
    run(steps)
    return steps / (time.perf_counter() - start)


def _random_actions(env: TiagoReachEnv, steps: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return rng.uniform(-1.0, 1.0, (steps, env.action_space.shape[0])).astype(np.float32)


PARTS = ("IK solve", "mj_step substeps", "observation")


class EnvBench:
    """Timings of one env configuration: whole env steps, the physics + IK bound, and step parts.

    Each ``run_*`` does one repeat and appends to the lists, so that several configurations can be
    timed interleaved (side by side under the same machine load).
    """

    def __init__(self, env: TiagoReachEnv, steps: int, horizon: int):
        self.env, self.steps, self.horizon = env, steps, horizon
        self.actions = _random_actions(env, steps)
        self.controls = np.empty((steps, env.model.nu))
        self.env_rates, self.bound_rates = [], []
        self.part_seconds = {part: [] for part in PARTS}

    def run_env(self) -> None:
        """Env steps/s under random actions; records the controls for the bound's replay."""
        env = self.env

        def run(n: int) -> None:
            env.reset(seed=0)
            for i in range(n):
                if i % self.horizon == self.horizon - 1:
                    env.reset()
                env.step(self.actions[i])
                self.controls[i] = env.data.ctrl

        self.env_rates.append(_rate(run, self.steps))

    def run_bound(self) -> None:
        """Control steps/s of the unavoidable work: one IK solve and the substeps, replaying the
        env run's controls so the physics does the same work (same motion, same constraints)."""
        env = self.env
        model, data = env.model, mujoco.MjData(env.model)
        site = data.site(env.ee_site_id)
        nominal_qpos, arm = env.nominal_qpos, env.arm_qpos_indices

        def run(n: int) -> None:
            data.qpos[:] = nominal_qpos
            mujoco.mj_forward(model, data)
            for i in range(n):
                if i % self.horizon == self.horizon - 1:
                    mujoco.mj_resetData(model, data)
                    data.qpos[:] = nominal_qpos
                rotation = mink.SO3.from_matrix(site.xmat.reshape(3, 3))
                target = mink.SE3.from_rotation_and_translation(rotation, site.xpos)
                env.ik.solve(data.qpos[arm], target, env.control_dt)
                data.ctrl[:] = self.controls[i]
                mujoco.mj_step(model, data, nstep=env.n_substeps)

        self.bound_rates.append(_rate(run, len(self.controls)))

    def run_parts(self) -> None:
        """Seconds per step in each part of ``env.step``, calling its own pieces in order."""
        env, clock = self.env, time.perf_counter
        totals = dict.fromkeys(PARTS, 0.0)
        env.reset(seed=0)
        for i in range(self.steps):
            if i % self.horizon == self.horizon - 1:
                env.reset()
            t0 = clock()
            env.apply_action(self.actions[i])
            t1 = clock()
            env.simulate()
            t2 = clock()
            env.observe()
            t3 = clock()
            for part, seconds in zip(PARTS, (t1 - t0, t2 - t1, t3 - t2)):
                totals[part] += seconds
        for part in PARTS:
            self.part_seconds[part].append(totals[part] / self.steps)

    def report(self, label: str) -> None:
        env_rate, bound_rate = statistics.median(self.env_rates), statistics.median(self.bound_rates)
        print(
            f"{label}: {self.env.n_substeps} substeps x {self.env.model.opt.timestep * 1e3:g} ms, "
            f"{self.steps} steps, median of {len(self.env_rates)}"
        )
        print(f"  env steps/s          {env_rate:9.1f}   ({1e3 / env_rate:.3f} ms per step)")
        print(f"  bound steps/s        {bound_rate:9.1f}   (mj_step x {self.env.n_substeps} + 1 IK solve)")
        print(f"  ratio env / bound    {env_rate / bound_rate:9.3f}")
        medians = {part: statistics.median(seconds) for part, seconds in self.part_seconds.items()}
        total = sum(medians.values())
        for part, seconds in medians.items():
            print(f"  {part:<20} {seconds * 1e6:7.1f} us  {seconds / total:6.1%} of the parts")


def bench_env(name: str, steps: int, repeats: int, substeps: list[int] | None = None) -> None:
    env_class, _ = ENVS[name]
    benches = {}
    for n in substeps or [None]:
        env = env_class() if n is None else env_class(n_substeps=n)
        env.reset(seed=0)
        benches[f"{name} n_substeps={env.n_substeps}"] = EnvBench(env, steps, horizon(name))
    for _ in range(repeats):  # interleaved: every configuration sees the same load
        for bench in benches.values():
            bench.run_env()
            bench.run_bound()
            bench.run_parts()
    for label, bench in benches.items():
        bench.report(label)
    if len(benches) > 1:
        first, *others = benches.items()
        for label, bench in others:
            ratio = statistics.median(bench.env_rates) / statistics.median(first[1].env_rates)
            print(f"  env steps/s {label} / {first[0]}: {ratio:.2f}")


def bench_expert(name: str, episodes: int) -> None:
    env_class, expert_class = ENVS[name]
    env = env_class()
    expert = expert_class.for_env(env)
    successes, final_d_pos = [], []
    steps = horizon(name)
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        for _ in range(steps):
            obs, _, _, _, info = env.step(expert(obs))
        successes.append(info["is_success"])
        final_d_pos.append(info["d_pos"])
    print(f"{name} expert over {episodes} seeded episodes (seeds 0..{episodes - 1}, {steps} steps each):")
    print(f"  success rate at the final step  {np.mean(successes):.3f}")
    print(f"  mean final d_pos                {np.mean(final_d_pos) * 100:.2f} cm")
    print(f"  median final d_pos              {np.median(final_d_pos) * 100:.2f} cm")


def bench_push_expert(seeds: list[int], episodes: int) -> None:
    from irlbench.evaluation import evaluation_seeds

    env = TiagoPushEnv()
    expert = TiagoPushExpert.for_env(env)
    steps = horizon("tiago_push")
    print(f"tiago_push expert on the first {episodes} final-evaluation episodes of seeds {seeds} ({steps} steps each):")
    all_successes = []
    for seed in seeds:
        successes, final_d_goal = [], []
        for reset_seed in evaluation_seeds(seed, episodes):
            obs, info = env.reset(seed=reset_seed)
            for _ in range(steps):
                obs, _, _, _, info = env.step(expert(obs))
            successes.append(info["is_success"])
            final_d_goal.append(info["d_goal"])
        all_successes += successes
        print(
            f"  seed {seed}: success {np.mean(successes):.2f} ({sum(successes)}/{episodes}), final cube-goal "
            f"distance median {np.median(final_d_goal) * 100:.2f} cm, max {np.max(final_d_goal) * 100:.2f} cm"
        )
    print(f"  all: success {np.mean(all_successes):.3f}")


def bench_env_pair(names: list[str], steps: int, repeats: int) -> None:
    """Env steps/s and bounds of two envs, interleaved repeat by repeat."""
    benches = {}
    for name in names:
        env = ENVS[name][0]()
        env.reset(seed=0)
        benches[name] = EnvBench(env, steps, horizon(name))
    for _ in range(repeats):
        for bench in benches.values():
            bench.run_env()
            bench.run_bound()
            bench.run_parts()
    for name, bench in benches.items():
        bench.report(name)
    (first, first_bench), (second, second_bench) = benches.items()
    ratio = statistics.median(second_bench.env_rates) / statistics.median(first_bench.env_rates)
    print(f"  env steps/s {second} / {first}: {ratio:.2f}")


class PoseIK:
    """Iterated (Gauss-Newton) IK to a fixed pose on the right arm of ``env``'s model; the rest frozen."""

    def __init__(self, env: TiagoReachEnv):
        self.env = env
        self.configuration = mink.Configuration(env.model, env.nominal_qpos)
        self.frame_task = mink.FrameTask(EE_SITE, "site", position_cost=1.0, orientation_cost=1.0, lm_damping=1e-2)
        self.posture_task = mink.PostureTask(env.model, cost=1e-4)
        self.limits = [mink.ConfigurationLimit(env.model)]
        self.constraints = env.ik.constraints

    def solve(self, pos: np.ndarray, rotvec: np.ndarray, arm_qpos: np.ndarray, iters: int = 60) -> tuple[float, float]:
        """Final (position error in m, rotation error in rad) from ``arm_qpos``."""
        qpos = self.env.nominal_qpos
        qpos[self.env.arm_qpos_indices] = arm_qpos
        self.configuration.update(qpos)
        self.posture_task.set_target(qpos)
        rotation = rotvec_to_matrix(rotvec)
        self.frame_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), pos))
        site = self.configuration.data.site(self.env.ee_site_id)
        for _ in range(iters):
            velocity = mink.solve_ik(
                self.configuration,
                [self.frame_task, self.posture_task],
                1.0,
                solver="daqp",
                damping=1e-3,
                limits=self.limits,
                constraints=self.constraints,
            )
            self.configuration.integrate_inplace(velocity, 1.0)
            d_pos = float(np.linalg.norm(site.xpos - pos))
            d_rot = float(np.linalg.norm(matrix_to_rotvec(rotation @ site.xmat.reshape(3, 3).T)))
            if d_pos < 2e-3 and d_rot < 1e-2:
                break
        return d_pos, d_rot


def reach_targets(rot_range: float, samples: int, seed: int = 0) -> dict[str, list]:
    """Box corners x orientation extremes, and uniform samples as the env draws them."""
    corners = [
        (np.array(corner), np.array(rotvec))
        for corner in itertools.product(*zip(TARGET_POS_LOW, TARGET_POS_HIGH))
        for rotvec in itertools.product((-rot_range, rot_range), repeat=3)
    ]
    rng = np.random.default_rng(seed)
    uniform = [
        (rng.uniform(TARGET_POS_LOW, TARGET_POS_HIGH), rng.uniform(-rot_range, rot_range, 3)) for _ in range(samples)
    ]
    return {"corners x extremes": corners, "uniform": uniform}


def bench_reach(
    name: str, rot_ranges: list[float], samples: int, starts: int, tol_pos: float = 5e-3, tol_rot: float = 2e-2
) -> None:
    env_class, _ = ENVS[name]
    env = env_class()
    ik = PoseIK(env)
    lo, hi = env.model.jnt_range[[env.model.joint(j).id for j in ARM_JOINTS]].T
    nominal = env.nominal_qpos[env.arm_qpos_indices]
    rng = np.random.default_rng(1)
    print(
        f"{name}: IK reach ({tol_pos * 1e3:g} mm, {tol_rot:g} rad) "
        f"from the nominal pose / from it or {starts} random starts"
    )
    for rot_range in rot_ranges:
        for kind, targets in reach_targets(rot_range, samples).items():
            from_nominal = from_any = 0
            for pos, rotvec in targets:
                d_pos, d_rot = ik.solve(pos, rotvec, nominal)
                reached = d_pos < tol_pos and d_rot < tol_rot
                from_nominal += reached
                for _ in range(starts if not reached else 0):
                    d_pos, d_rot = ik.solve(pos, rotvec, rng.uniform(lo + 0.1, hi - 0.1), iters=100)
                    if d_pos < tol_pos and d_rot < tol_rot:
                        reached = True
                        break
                from_any += reached
            n = len(targets)
            print(
                f"  rot range {rot_range:.3f} rad  {kind:<19} {n:4d} targets  "
                f"{from_nominal / n:.3f} / {from_any / n:.3f}"
            )


# -- a job's cost against bare PPO ----------------------------------------------------------------------
EXPERIMENTS = {"tiago_reach": "tiago", "pendulum": "paper"}  # each env's budget settings
JOB_PARTS = (
    "ppo_rollouts",
    "ppo_updates",
    "reward_updates",
    "evaluations",
    "final_evaluation",
    "reference_levels",
    "demonstrations",
)


def compose_job(env: str, steps: int, method: str, overrides: list[str]):
    """The RunConfig of ``python -m irlbench.run env=<env> method=<method>`` at the env's budget settings
    (``EXPERIMENTS``) with ``steps`` env steps."""
    from hydra import compose, initialize_config_dir

    from irlbench.config import to_run_config
    from irlbench.run import config_dir

    with initialize_config_dir(config_dir=config_dir(), version_base="1.3"):
        cfg = compose(
            "config",
            overrides=[
                f"env={env}",
                f"method={method}",
                f"experiment={EXPERIMENTS.get(env, 'paper')}",
                f"experiment.total_timesteps={steps}",
                "progress_bar=false",
                "resume=false",
                *overrides,
            ],
        )
    return to_run_config(cfg)


def bare_ppo(run) -> None:
    """SB3 PPO alone with the job's settings: the same env, seeds, PPO arguments and VecNormalize; no
    demonstrations, method, evaluations or artifacts."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from irlbench.envs import ENVS as REGISTRY
    from irlbench.trainer import rounded_budget

    torch.set_num_threads(run.torch_threads)
    set_random_seed(run.seed)
    ppo_cfg = run.ppo
    venv = make_vec_env(
        REGISTRY[run.env.name].gym_id,
        n_envs=ppo_cfg.n_envs,
        seed=run.seed,
        env_kwargs=dict(run.env.kwargs),
        vec_env_cls=DummyVecEnv,
    )
    if ppo_cfg.normalize_observations or ppo_cfg.normalize_rewards:
        venv = VecNormalize(
            venv,
            norm_obs=ppo_cfg.normalize_observations,
            norm_reward=ppo_cfg.normalize_rewards,
            clip_obs=ppo_cfg.clip_observations,
            gamma=ppo_cfg.gamma,
        )
    ppo = PPO(ppo_cfg.policy, venv, seed=run.seed, device=run.device, verbose=0, **ppo_cfg.sb3_kwargs())
    ppo.learn(rounded_budget(run.experiment.total_timesteps, ppo_cfg.rollout_size))


def one_run(kind: str, env: str, steps: int, method: str, overrides: list[str], out_dir: str) -> None:
    """A child of ``overhead``: one irlbench job (``kind == "job"``, its folder ``out_dir``) or bare PPO."""
    run = compose_job(env, steps, method, overrides)
    if kind == "bare":
        bare_ppo(run)
    else:
        from irlbench.trainer import Job

        Job(run, Path(out_dir)).execute()


def _timed_child(args: list[str]) -> tuple[float, float, float]:
    """(wall seconds, CPU seconds, peak RSS in MiB) of ``python -m irlbench.perf <args>`` in its own process."""
    with tempfile.TemporaryFile() as stderr:
        start = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "irlbench.perf", *args], stdout=subprocess.DEVNULL, stderr=stderr
        )
        _, status, usage = os.wait4(proc.pid, 0)  # this child's own rusage
        wall = time.perf_counter() - start
        if os.waitstatus_to_exitcode(status) != 0:
            stderr.seek(0)
            raise RuntimeError(f"timed run {' '.join(args)} failed:\n{stderr.read().decode()[-2000:]}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024  # Linux reports ru_maxrss in KiB


def env_steps_per_second(env: str, steps: int = 1000) -> float:
    """Env steps per CPU second under uniform random actions in the action space, a reset at each episode's
    end (the protocol's own steps' speed; CPU time, as other processes' load does not count in it)."""
    import gymnasium as gym

    from irlbench.envs import ENVS as REGISTRY

    instance = gym.make(REGISTRY[env].gym_id)
    space = instance.action_space
    rng = np.random.default_rng(0)
    instance.reset(seed=0)
    start = time.process_time()
    for _ in range(steps):
        _, _, terminated, truncated, _ = instance.step(rng.uniform(space.low, space.high).astype(np.float32))
        if terminated or truncated:
            instance.reset()
    return steps / (time.process_time() - start)


def final_episode_runs(run) -> int:
    """Runs of the final episodes in a job: the final evaluation and the reference levels that are rolled out
    (random, and the scripted expert where the env has one; else the expert's level is the demonstrations')."""
    from irlbench.envs import ENVS as REGISTRY

    return 3 if REGISTRY[run.env.name].has_expert else 2


def protocol_env_steps(run, periodic_evaluations: int) -> int:
    """Env steps the evaluation protocol itself runs in a job (at most: an episode may end early): periodic
    and final evaluations, and the reference levels on the final episodes."""
    from irlbench.envs import ENVS as REGISTRY

    experiment, horizon = run.experiment, REGISTRY[run.env.name].horizon
    final = final_episode_runs(run) * experiment.n_final_eval_episodes
    return horizon * (periodic_evaluations * experiment.n_eval_episodes + final)


def overhead(env: str, steps: int, runs: int, method: str, overrides: list[str]) -> None:
    import pandas as pd

    from irlbench.demo_sources import recording_seed
    from irlbench.demos import load_or_record
    from irlbench.envs import ENVS as REGISTRY
    from irlbench.summary import JobSummary

    run = compose_job(env, steps, method, overrides)  # checks the config before any timing
    name = run.env.name  # the registry's: gym:<id> for env=gym
    if REGISTRY[name].has_expert and not run.demos.path:  # recorded once: every job finds them cached
        load_or_record(name, run.demos.n_trajectories, recording_seed(run), run.demos.cache_dir)
    walls, cpus, peaks = {"job": [], "bare": []}, {"job": [], "bare": []}, {"job": [], "bare": []}
    timings, periodic = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            for kind in ("job", "bare") if i % 2 == 0 else ("bare", "job"):  # alternating: the same load on each
                out_dir = str(Path(tmp) / f"job{i}")
                wall, cpu, peak = _timed_child(["one-run", kind, env, str(steps), method, out_dir, *overrides])
                walls[kind].append(wall)
                cpus[kind].append(cpu)
                peaks[kind].append(peak)
                if kind == "job":
                    timings.append(JobSummary.load(out_dir).timings)
                    periodic.append(len(pd.read_csv(Path(out_dir) / "metrics.csv")) - 1)
    rate = env_steps_per_second(name)
    wall = {kind: statistics.median(values) for kind, values in walls.items()}
    cpu = {kind: statistics.median(values) for kind, values in cpus.items()}
    peak = {kind: statistics.median(values) for kind, values in peaks.items()}
    protocol_s = protocol_env_steps(run, periodic[0]) / rate
    print(
        f"{name}, method={method}, {run.experiment.total_timesteps} steps (experiment {run.experiment.name}"
        f"{', ' + ' '.join(overrides) if overrides else ''}): medians of {runs} alternating runs per side"
    )
    for label, medians, unit in (("wall", wall, "s"), ("CPU", cpu, "s"), ("peak RSS", peak, "MiB")):
        job, bare = medians["job"], medians["bare"]
        print(f"  {label:<9} job {job:7.1f} {unit:<3} bare PPO {bare:7.1f} {unit:<3} ratio {job / bare:.3f}")
    print(
        f"  protocol: {protocol_env_steps(run, periodic[0])} env steps ({periodic[0]} periodic evaluations x "
        f"{run.experiment.n_eval_episodes}, final + reference levels {final_episode_runs(run)} x "
        f"{run.experiment.n_final_eval_episodes}"
        f" episodes) at {rate:.0f} env steps per CPU second = {protocol_s:.1f} s"
    )
    for label, medians in (("wall", wall), ("CPU", cpu)):
        goal = 1.10 * medians["bare"] + protocol_s
        print(f"  goal {label} <= 1.10 x bare + protocol = {goal:.1f} s: job {medians['job']:.1f} s")
    for kind, label in (("job", "job"), ("bare", "bare PPO")):
        shown = zip(walls[kind], cpus[kind], peaks[kind])
        runs_shown = ", ".join(f"{w:.1f} s ({c:.1f} s CPU) {p:.0f} MiB" for w, c, p in shown)
        print(f"  every run, {label}: {runs_shown}")
    print("  job's time by part (median s, share of the job's wall time):")
    parts = {part: statistics.median(t.get(part, 0.0) for t in timings) for part in JOB_PARTS}
    parts["other"] = wall["job"] - sum(parts.values())  # imports, env and PPO setup, artifacts
    for part, seconds in parts.items():
        print(f"    {part:<18} {seconds:7.1f} s  {seconds / wall['job']:6.1%}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m irlbench.perf", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    env_parser = sub.add_parser("env", help="env steps/s vs the physical lower bound")
    env_parser.add_argument("--env", default="tiago_reach", choices=sorted(ENVS))
    env_parser.add_argument("--steps", type=int, default=500)
    env_parser.add_argument("--repeats", type=int, default=5)
    env_parser.add_argument("--n-substeps", type=int, nargs="+", default=None, help="default: the env's")
    expert_parser = sub.add_parser("expert", help="scripted expert success rate")
    expert_parser.add_argument("--env", default="tiago_reach", choices=sorted(ENVS))
    expert_parser.add_argument("--episodes", type=int, default=100)
    expert_parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4], help="tiago_push: job seeds")
    pair_parser = sub.add_parser("env-pair", help="env steps/s of two envs, interleaved")
    pair_parser.add_argument("--envs", nargs=2, default=["tiago_reach", "tiago_push"], choices=sorted(ENVS))
    pair_parser.add_argument("--steps", type=int, default=500)
    pair_parser.add_argument("--repeats", type=int, default=5)
    reach_parser = sub.add_parser("reach", help="offline IK reachability scan of the target box")
    reach_parser.add_argument("--env", default="tiago_reach", choices=["tiago_reach"])
    reach_parser.add_argument("--rot-range", type=float, nargs="+", default=None, help="default: the env's, and pi/4")
    reach_parser.add_argument("--samples", type=int, default=100)
    reach_parser.add_argument("--starts", type=int, default=3)
    overhead_parser = sub.add_parser("overhead", help="an irlbench job's wall time and peak memory against bare PPO")
    overhead_parser.add_argument(
        "--env", default="tiago_reach", help="any env option of the run (env=gym: give env.id=<id> as an override)"
    )
    overhead_parser.add_argument("--steps", type=int, default=102_400, help="env steps of every run")
    overhead_parser.add_argument("--runs", type=int, default=3, help="runs of each side, alternating")
    overhead_parser.add_argument("--method", default="oracle")
    overhead_parser.add_argument(
        "overrides", nargs="*", help="Hydra overrides of the job, e.g. experiment.n_eval_episodes=20"
    )
    child_parser = sub.add_parser("one-run", help="one timed run of overhead (its child process)")
    child_parser.add_argument("kind", choices=("job", "bare"))
    for name in ("env", "steps", "method", "out_dir"):
        child_parser.add_argument(name, type=int if name == "steps" else str)
    child_parser.add_argument("overrides", nargs="*")
    args = parser.parse_args(argv)
    try:
        run_command(args)
    except InputError as exc:  # e.g. the TIAGo model unavailable offline, a refused override
        print(f"irlbench.perf: {exc}", file=sys.stderr)
        return 2
    except CompactHydraException as exc:  # compose_job's overrides: Hydra's composition errors
        from irlbench.run import config_dir

        print(f"irlbench.perf: {one_line(exc, config_dir())}", file=sys.stderr)
        return 2
    return 0


def run_command(args: argparse.Namespace) -> None:
    if args.command == "overhead":
        overhead(args.env, args.steps, args.runs, args.method, args.overrides)
    elif args.command == "one-run":
        one_run(args.kind, args.env, args.steps, args.method, args.overrides, args.out_dir)
    elif args.command == "env":
        bench_env(args.env, args.steps, args.repeats, args.n_substeps)
    elif args.command == "env-pair":
        bench_env_pair(args.envs, args.steps, args.repeats)
    elif args.command == "expert" and args.env == "tiago_push":
        bench_push_expert(args.seeds, args.episodes)
    elif args.command == "reach":
        rot_ranges = args.rot_range or sorted({ENVS[args.env][0]().target_rot_range, float(np.pi / 4)})
        bench_reach(args.env, rot_ranges, args.samples, args.starts)
    else:
        bench_expert(args.env, args.episodes)


if __name__ == "__main__":
    sys.exit(main())
