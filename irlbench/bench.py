"""Speed and expert-quality checks for the MuJoCo environments.

    python -m irlbench.bench env [--env tiago_reach] [--steps N] [--repeats R]
        env steps/s next to its physical lower bound -- bare ``mujoco.mj_step`` x substeps plus
        one mink IK solve per control step, timed in the same run -- and their ratio.
    python -m irlbench.bench expert [--env tiago_reach] [--episodes N]
        the scripted expert's success rate and mean final position error over seeded episodes.
    python -m irlbench.bench reach [--rot-range R ...] [--samples N] [--starts K]
        offline IK reachability: the fraction of targets (the 8 box corners x the 8 orientation
        extremes, and N uniform samples) that IK reaches from the nominal arm pose, and from the
        nominal pose or any of K random starts.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

import mink
import mujoco
import numpy as np

from irlbench.envs.tiago_reach import (
    ARM_JOINTS,
    EE_SITE,
    HORIZON,
    TARGET_POS_HIGH,
    TARGET_POS_LOW,
    TiagoReachEnv,
    TiagoReachExpert,
    matrix_to_rotvec,
    rotvec_to_matrix,
)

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


class PoseIK:
    """Iterated (Gauss-Newton) IK to a fixed pose on the right arm of ``env``'s model; the rest frozen."""

    def __init__(self, env: TiagoReachEnv):
        self.env = env
        self.configuration = mink.Configuration(env.model, env._nominal_qpos)
        self.frame_task = mink.FrameTask(EE_SITE, "site", position_cost=1.0, orientation_cost=1.0, lm_damping=1e-2)
        self.posture_task = mink.PostureTask(env.model, cost=1e-4)
        self.limits = [mink.ConfigurationLimit(env.model)]
        self.constraints = env._ik.constraints

    def solve(self, pos: np.ndarray, rotvec: np.ndarray, arm_qpos: np.ndarray, iters: int = 60) -> tuple[float, float]:
        """Final (position error in m, rotation error in rad) from ``arm_qpos``."""
        qpos = self.env._nominal_qpos.copy()
        qpos[self.env._arm_qadr] = arm_qpos
        self.configuration.update(qpos)
        self.posture_task.set_target(qpos)
        rotation = rotvec_to_matrix(rotvec)
        self.frame_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), pos))
        site = self.configuration.data.site(self.env._site_id)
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
    uniform = [(rng.uniform(TARGET_POS_LOW, TARGET_POS_HIGH), rng.uniform(-rot_range, rot_range, 3)) for _ in range(samples)]
    return {"corners x extremes": corners, "uniform": uniform}


def bench_reach(name: str, rot_ranges: list[float], samples: int, starts: int, tol_pos: float = 5e-3, tol_rot: float = 2e-2) -> None:
    env_class, _ = ENVS[name]
    env = env_class()
    ik = PoseIK(env)
    lo, hi = env.model.jnt_range[[env.model.joint(j).id for j in ARM_JOINTS]].T
    nominal = env._nominal_qpos[env._arm_qadr]
    rng = np.random.default_rng(1)
    print(f"{name}: IK reach ({tol_pos * 1e3:g} mm, {tol_rot:g} rad) from the nominal pose / from it or {starts} random starts")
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
            print(f"  rot range {rot_range:.3f} rad  {kind:<19} {n:4d} targets  {from_nominal / n:.3f} / {from_any / n:.3f}")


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
    reach_parser = sub.add_parser("reach", help="offline IK reachability scan of the target box")
    reach_parser.add_argument("--env", default="tiago_reach", choices=sorted(ENVS))
    reach_parser.add_argument("--rot-range", type=float, nargs="+", default=None, help="default: the env's, and pi/4")
    reach_parser.add_argument("--samples", type=int, default=100)
    reach_parser.add_argument("--starts", type=int, default=3)
    args = parser.parse_args(argv)
    if args.command == "env":
        bench_env(args.env, args.steps, args.repeats)
    elif args.command == "reach":
        rot_ranges = args.rot_range or sorted({ENVS[args.env][0]().target_rot_range, float(np.pi / 4)})
        bench_reach(args.env, rot_ranges, args.samples, args.starts)
    else:
        bench_expert(args.env, args.episodes)


if __name__ == "__main__":
    main()
