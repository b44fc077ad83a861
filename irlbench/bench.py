"""Speed and expert-quality checks for the MuJoCo environments.

    python -m irlbench.bench env [--env tiago_reach] [--steps N] [--repeats R]
        env steps/s next to its physical lower bound -- bare ``mujoco.mj_step`` x substeps plus
        one mink IK solve per control step, timed in the same run -- and their ratio.
    python -m irlbench.bench expert [--env tiago_reach] [--episodes N]
        the scripted expert's success rate and mean final position error over seeded episodes.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mink
import mujoco
import numpy as np

from irlbench.envs.tiago_reach import HORIZON, TiagoReachEnv, TiagoReachExpert

ENVS = {"tiago_reach": (TiagoReachEnv, TiagoReachExpert)}


def _median_rate(run, steps: int, repeats: int) -> float:
    """Median over ``repeats`` of steps per second of ``run(steps)``."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        run(steps)
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def _random_actions(env: TiagoReachEnv, steps: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return rng.uniform(-1.0, 1.0, (steps, env.action_space.shape[0])).astype(np.float32)


def env_rate(env: TiagoReachEnv, steps: int, repeats: int) -> tuple[float, np.ndarray]:
    """Median env steps/s under random actions, and the actuator controls the run produced."""
    actions = _random_actions(env, steps)
    controls = np.empty((steps, env.model.nu))

    def run(n: int) -> None:
        env.reset(seed=0)
        for i in range(n):
            if i % HORIZON == HORIZON - 1:
                env.reset()
            env.step(actions[i])
            controls[i] = env.data.ctrl

    return _median_rate(run, steps, repeats), controls


def bound_rate(env: TiagoReachEnv, controls: np.ndarray, repeats: int) -> float:
    """Control steps/s of the unavoidable work: one IK solve and the substeps, replaying the
    env run's controls so the physics does the same work (same motion, same constraints)."""
    model, data = env.model, mujoco.MjData(env.model)
    ik = env._ik
    site = data.site(env._site_id)

    def run(n: int) -> None:
        data.qpos[:] = env._nominal_qpos
        mujoco.mj_forward(model, data)
        for i in range(n):
            if i % HORIZON == HORIZON - 1:
                mujoco.mj_resetData(model, data)
                data.qpos[:] = env._nominal_qpos
            target = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(site.xmat.reshape(3, 3)), site.xpos)
            ik.solve(data.qpos[env._arm_qadr], target, env.control_dt)
            data.ctrl[:] = controls[i]
            mujoco.mj_step(model, data, nstep=env.n_substeps)

    return _median_rate(run, len(controls), repeats)


def bench_env(name: str, steps: int, repeats: int) -> None:
    env_class, _ = ENVS[name]
    env = env_class()
    env.reset(seed=0)
    measured, controls = env_rate(env, steps, repeats)
    bound = bound_rate(env, controls, repeats)
    print(f"{name}: {env.n_substeps} substeps x {env.model.opt.timestep * 1e3:g} ms, {steps} steps, median of {repeats}")
    print(f"  env steps/s          {measured:9.1f}")
    print(f"  bound steps/s        {bound:9.1f}   (mj_step x {env.n_substeps} + 1 mink solve_ik)")
    print(f"  ratio env / bound    {measured / bound:9.3f}")


def bench_expert(name: str, episodes: int) -> None:
    env_class, expert_class = ENVS[name]
    env = env_class()
    expert = expert_class.for_env(env)
    successes, final_d_pos = [], []
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        for _ in range(HORIZON):
            obs, _, _, _, info = env.step(expert(obs))
        successes.append(info["is_success"])
        final_d_pos.append(info["d_pos"])
    print(f"{name} expert over {episodes} seeded episodes (seeds 0..{episodes - 1}, {HORIZON} steps each):")
    print(f"  success rate at the final step  {np.mean(successes):.3f}")
    print(f"  mean final d_pos                {np.mean(final_d_pos) * 100:.2f} cm")
    print(f"  median final d_pos              {np.median(final_d_pos) * 100:.2f} cm")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m irlbench.bench", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    env_parser = sub.add_parser("env", help="env steps/s vs the physical lower bound")
    env_parser.add_argument("--env", default="tiago_reach", choices=sorted(ENVS))
    env_parser.add_argument("--steps", type=int, default=500)
    env_parser.add_argument("--repeats", type=int, default=5)
    expert_parser = sub.add_parser("expert", help="scripted expert success rate")
    expert_parser.add_argument("--env", default="tiago_reach", choices=sorted(ENVS))
    expert_parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args(argv)
    if args.command == "env":
        bench_env(args.env, args.steps, args.repeats)
    else:
        bench_expert(args.env, args.episodes)


if __name__ == "__main__":
    main()
