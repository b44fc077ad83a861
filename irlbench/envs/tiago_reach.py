"""TIAGo++ right-arm reach: drive the gripper to a sampled 6-D pose target.

Frame: everything (observation, targets, actions) is expressed in the robot's ``base_link``
frame. The model's free joint is removed, so ``base_link`` is welded at the world origin and
the world frame *is* the base frame (x forward, y left, z up; the floor is at the wheel
bottoms, base_link sits at floor level).

Targets: position uniform in x in [0.60, 0.75] m, y in [-0.30, 0.00] m, z in [0.65, 0.85] m
(base_link frame); orientation = a rotation vector drawn uniformly per axis in
[-target_rot_range, target_rot_range], applied (base frame, left-multiplied) to the nominal
gripper orientation. The end-effector site is defined so that the nominal orientation is the
identity, which keeps every rotation vector far from the pi wrap-around.

Nominal configuration: torso lift 0.25 m; nominal gripper orientation ``NOMINAL_EE_ROTVEC`` =
Rz(0.8) Ry(0.35) Rx(-0.6) of "pointing along +x, fingers closing horizontally"; nominal arm pose
by IK for the box centre at that orientation. The default ``target_rot_range`` is pi/6 per axis:
pi/4 does not fit the arm's joint limits. How both were chosen, and what was measured, is in
docs/tiago_reach.md.

Control: an action is an end-effector pose increment (dx, dy, dz, droll, dpitch, dyaw) in
[-1, 1]^6, scaled by ``max_pos_step`` / ``max_rot_step`` and applied in the base frame
(translation added, rotation left-multiplied). Differential IK (mink's tasks, daqp) on the 7
right-arm joints turns it into joint position targets for the arm's position actuators,
then ``n_substeps`` physics steps run in one 40 ms control step (the 100-step horizon of the
env registry is 4 s). Torso, head, left arm and grippers hold a fixed nominal configuration.
Gravity compensation is enabled on the robot's bodies, as on the real TIAGo, so position
targets are tracked without sag. Contacts stay enabled (the arm can touch itself, the torso and
the head); only collision checks between two held bodies are skipped. The options ``arm_kp_scale``,
``arm_mass_scale`` and ``arm_damping_scale`` shift the arm's dynamics (``ArmDynamics``, docs/robustness.md).

Reward (evaluation only): -(d_pos + 0.1 * d_rot), both read off the observation.
"""

from __future__ import annotations

import functools

import gymnasium as gym
import mink
import mujoco
import numpy as np
import torch

from irlbench.envs.base import OptionRule, non_negative, number, one_of, positive, positive_integer_pair
from irlbench.envs.base import check_options as check_env_options

# ARM_JOINTS, TiagoModelUnavailableError and load_tiago_spec are re-exported: callers name them as reach's.
from irlbench.envs.tiago_scene import (  # noqa: F401
    ARM_JOINTS,
    CONTROL_DT,
    ArmDynamics,
    TaskExports,
    TiagoArmEnv,
    TiagoModelUnavailableError,
    compile_scene,
    load_tiago_spec,
    matrix_to_rotvec,
    rotvec_to_matrix,
    rotvec_to_quat,
    tiago_arm_spec,
)

OBS_DIM = 18
ACT_DIM = 6

TARGET_POS_LOW = np.array([0.60, -0.30, 0.65])
TARGET_POS_HIGH = np.array([0.75, 0.00, 0.85])

# IK for the box centre at the nominal orientation; >= 0.29 rad from every limit.
NOMINAL_ARM_QPOS = np.array([1.136, 0.929, 0.478, 1.586, -0.546, -1.116, 0.366])

ROT_WEIGHT = 0.1
# Per-dimension std of the expert's states (demos.expert_state_spread): obs_noise_std's unit.
OBSERVATION_SPREAD = np.array(
    [0.04561, 0.06939, 0.08136, 0.291, 0.2806, 0.3018, 0.04461, 0.05219, 0.09988]
    + [0.299, 0.2522, 0.2607, 0.04753, 0.08342, 0.06204, 0.304, 0.2949, 0.3151]
)


def render_camera() -> mujoco.MjvCamera:
    """A free camera on the target box from the robot's front right, close enough to see the gripper
    and the target marker (the reach spans at most ~0.3 m)."""
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (TARGET_POS_LOW + TARGET_POS_HIGH) / 2
    camera.azimuth, camera.elevation, camera.distance = 135.0, -20.0, 1.0
    return camera


def build_tiago_model(filter_held_contacts: bool = True) -> mujoco.MjModel:
    """The reach scene: the shared TIAGo scene (``tiago_scene.tiago_arm_spec``) and a mocap target marker.

    With ``filter_held_contacts`` only contacts involving the right arm are detected (see
    ``tiago_scene.compile_scene``); the dynamics are the same, collision detection costs less.
    """
    spec = tiago_arm_spec()
    target = spec.worldbody.add_body(name="target", mocap=True, pos=[0.675, -0.15, 0.75])
    target.add_geom(
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.03, 0.01, 0.01],  # elongated along x so the marker shows the target orientation
        rgba=[1.0, 0.45, 0.0, 0.8],  # orange: apart from the robot's white, black and green
        contype=0,
        conaffinity=0,
        group=2,
    )
    return compile_scene(spec, filter_held_contacts)


@functools.cache
def compiled_model(n_substeps: int, dynamics: ArmDynamics = ArmDynamics()) -> mujoco.MjModel:  # noqa: B008 (frozen)
    """The process's one compiled reach model with timestep ``CONTROL_DT / n_substeps`` and the arm
    ``dynamics``, compiled on first use.

    Every ``TiagoReachEnv`` of those (the options that change the model) shares it: the
    model is read-only to them. What changes as an env runs (state, controls, contacts, mocap target) is
    in its own ``MjData``, its IK solver's ``mink.Configuration`` and its renderer, never in the model.
    A process with many envs (training, evaluation, the probe) thus compiles and stores the model once.
    """
    model = build_tiago_model()
    model.opt.timestep = CONTROL_DT / n_substeps  # a fixed 40 ms control step; n_substeps sets the resolution
    dynamics.apply(model)
    return model


def pose_distances(obs: np.ndarray) -> tuple[float, float]:
    """(d_pos, d_rot) between the end effector and the target, read off one observation."""
    d_pos = float(np.linalg.norm(obs[12:15] - obs[0:3]))
    d_rot = float(np.linalg.norm(obs[15:18] - obs[3:6]))
    return d_pos, d_rot


def tiago_state_reward(obs: torch.Tensor) -> torch.Tensor:
    """The env reward for a batch of observations [B, 18] -> [B] (torch ops only)."""
    d_pos = torch.linalg.vector_norm(obs[:, 12:15] - obs[:, 0:3], dim=-1)
    d_rot = torch.linalg.vector_norm(obs[:, 15:18] - obs[:, 3:6], dim=-1)
    return -(d_pos + ROT_WEIGHT * d_rot)


def _rotation_range(value) -> tuple[bool, object]:
    converted = number(value)  # below pi keeps target rotation vectors off the wrap-around
    return converted is not None and 0 < converted < np.pi, value if converted is None else converted


def _substeps(value) -> tuple[bool, object]:
    converted = number(value, integer=True)
    return converted is not None and converted >= 1, value


OPTION_RULES: dict[str, OptionRule] = {
    "max_pos_step": ("> 0", positive),
    "max_rot_step": ("> 0", positive),
    "n_substeps": ("an integer >= 1", _substeps),
    "target_rot_range": ("in (0, pi)", _rotation_range),
    "pos_threshold": ("> 0", positive),
    "rot_threshold": ("> 0", positive),
    "init_noise": (">= 0", non_negative),
    "arm_kp_scale": ("> 0", positive),
    "arm_mass_scale": ("> 0", positive),
    "arm_damping_scale": ("> 0", positive),
    "render_mode": ("null or 'rgb_array'", one_of(None, "rgb_array")),
    "render_size": ("[height, width] of positive integers", positive_integer_pair),
}


def check_options(kwargs: dict) -> None:
    """Raise a one-line ConfigError for the first unknown or invalid argument of ``TiagoReachEnv`` (its own
    check; ``ENVS["tiago_reach"].check_options`` also accepts the noise wrappers' options)."""
    check_env_options("tiago_reach", OPTION_RULES, kwargs)


class TiagoReachEnv(TiagoArmEnv):
    """Reach a 6-D end-effector pose with the TIAGo++ right arm (see the module docstring)."""

    def __init__(
        self,
        max_pos_step: float = 0.02,  # metres per control step at |action| = 1
        max_rot_step: float = 0.1,  # radians per control step at |action| = 1
        *,
        n_substeps: int = 10,  # physics steps per 40 ms control step
        target_rot_range: float = np.pi / 6,  # per-axis bound of the target rotation vector
        pos_threshold: float = 0.02,  # success: d_pos below this (metres) ...
        rot_threshold: float = 0.1,  # ... and d_rot below this (radians)
        init_noise: float = 0.02,  # uniform noise (radians) on the nominal arm joints at reset
        arm_kp_scale: float = 1.0,  # dynamics shifts: scale factors of ArmDynamics
        arm_mass_scale: float = 1.0,
        arm_damping_scale: float = 1.0,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 640),
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        check_options(
            {
                "max_pos_step": max_pos_step,
                "max_rot_step": max_rot_step,
                "n_substeps": n_substeps,
                "target_rot_range": target_rot_range,
                "pos_threshold": pos_threshold,
                "rot_threshold": rot_threshold,
                "init_noise": init_noise,
                "arm_kp_scale": arm_kp_scale,
                "arm_mass_scale": arm_mass_scale,
                "arm_damping_scale": arm_damping_scale,
                "render_size": render_size,
            }
        )
        self.max_pos_step = float(max_pos_step)
        self.max_rot_step = float(max_rot_step)
        self.target_rot_range = float(target_rot_range)
        self.pos_threshold = float(pos_threshold)
        self.rot_threshold = float(rot_threshold)
        self.init_noise = float(init_noise)
        self.arm_dynamics = ArmDynamics(float(arm_kp_scale), float(arm_mass_scale), float(arm_damping_scale))
        super().__init__(
            compiled_model(int(n_substeps), self.arm_dynamics),  # shared, read-only (see compiled_model)
            NOMINAL_ARM_QPOS,
            n_substeps=n_substeps,
            camera=render_camera(),
            render_mode=render_mode,
            render_size=render_size,
        )
        self._target_mocap = self.model.body("target").mocapid[0]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.target_pos = np.zeros(3)
        self.target_rotvec = np.zeros(3)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._reset_robot(self.init_noise)
        self.target_pos = self.np_random.uniform(TARGET_POS_LOW, TARGET_POS_HIGH)
        self.target_rotvec = self.np_random.uniform(-self.target_rot_range, self.target_rot_range, 3)
        self.data.mocap_pos[self._target_mocap] = self.target_pos
        self.data.mocap_quat[self._target_mocap] = rotvec_to_quat(self.target_rotvec)
        mujoco.mj_forward(self.model, self.data)
        obs = self.observe()
        return obs, self._info(obs)

    # step = apply_action, simulate, observe; the three are public so that profilers can time each part.
    def step(self, action):
        self.apply_action(action)
        self.simulate()
        obs = self.observe()
        d_pos, d_rot = pose_distances(obs)
        reward = -(d_pos + ROT_WEIGHT * d_rot)
        return obs, reward, False, False, self._info(obs)

    def apply_action(self, action) -> None:
        """IK from the pose increment ``action`` (checked and clipped as in ``step``) to the arm's position targets."""
        action = self._validated(action)
        ee_pos, ee_mat = self._ee_pose()
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(rotvec_to_matrix(action[3:] * self.max_rot_step) @ ee_mat),
            ee_pos + action[:3] * self.max_pos_step,
        )
        self.drive_towards(target)

    def _validated(self, action) -> np.ndarray:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (ACT_DIM,):
            raise ValueError(
                f"TiagoReach action must have shape ({ACT_DIM},) (dx, dy, dz, droll, dpitch, dyaw) "
                f"in [-1, 1], got shape {action.shape}"
            )
        if not np.all(np.isfinite(action)):
            raise ValueError(f"TiagoReach action must be finite (NaN/inf found), expected values in [-1, 1]: {action}")
        return np.clip(action, -1.0, 1.0)  # out-of-bound finite values are clipped, as SB3 does

    def observe(self) -> np.ndarray:
        """The observation of the current state (see the module docstring)."""
        return np.concatenate([self._ee_state(), self.target_pos, self.target_rotvec]).astype(np.float32)

    def _info(self, obs: np.ndarray) -> dict:
        d_pos, d_rot = pose_distances(obs)
        return {
            "is_success": d_pos < self.pos_threshold and d_rot < self.rot_threshold,
            "d_pos": d_pos,
            "d_rot": d_rot,
        }


class TiagoReachExpert:
    """Proportional controller on the end-effector pose error read from the observation.

    With the default gain 1 each step asks for the whole remaining error, clipped to one step's
    reach (the gain comparison is in docs/tiago_reach.md).
    """

    def __init__(self, gain: float = 1.0, max_pos_step: float = 0.02, max_rot_step: float = 0.1):
        self.gain = gain
        self.max_pos_step = max_pos_step
        self.max_rot_step = max_rot_step

    @classmethod
    def for_env(cls, env: TiagoReachEnv, **kwargs) -> TiagoReachExpert:
        env = env.unwrapped
        return cls(max_pos_step=env.max_pos_step, max_rot_step=env.max_rot_step, **kwargs)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        pos_error = obs[12:15] - obs[0:3]
        # Base-frame rotation taking the gripper to the target, matching the env's left-multiplied increment.
        rot_error = matrix_to_rotvec(rotvec_to_matrix(obs[15:18]) @ rotvec_to_matrix(obs[3:6]).T)
        action = np.concatenate([pos_error / self.max_pos_step, rot_error / self.max_rot_step]) * self.gain
        return np.clip(action, -1.0, 1.0).astype(np.float32)


# -- analysis support: the reward-recovery coverage set ------------------------------------------------
# A box in observation space from the task's bounds (defaults of TiagoReachEnv), uniform per coordinate:
# - target pos: the target box TARGET_POS_LOW..HIGH; target rotvec: +-target_rot_range per axis;
# - ee pos: the target box widened by COVERAGE_EE_MARGIN on every side. The EE starts within 0.02 m of the
#   box centre (reset seeds 0-49), inside the box; the margin leaves room for overshoot past a box face
#   (2.5 control steps at max_pos_step);
# - ee rotvec: +-target_rot_range per axis, every orientation between the start (rotvec within 0.05 rad of
#   0, the nominal orientation) and any target;
# - ee linear / angular velocity: +-max_pos_step / control_dt and +-max_rot_step / control_dt per axis,
#   the fastest one action can ask for (0.5 m/s and 2.5 rad/s).
COVERAGE_EE_MARGIN = 0.05  # m


def _env_default(name: str) -> float:
    import inspect

    return float(inspect.signature(TiagoReachEnv.__init__).parameters[name].default)


def tiago_coverage_bounds() -> tuple[np.ndarray, np.ndarray]:
    """(low, high) [OBS_DIM] of the coverage box described above."""
    rot, control_dt = _env_default("target_rot_range"), CONTROL_DT
    lin_vel, ang_vel = _env_default("max_pos_step") / control_dt, _env_default("max_rot_step") / control_dt
    high = np.concatenate(
        [
            TARGET_POS_HIGH + COVERAGE_EE_MARGIN,
            np.full(3, rot),
            np.full(3, lin_vel),
            np.full(3, ang_vel),
            TARGET_POS_HIGH,
            np.full(3, rot),
        ]
    )
    low = np.concatenate([TARGET_POS_LOW - COVERAGE_EE_MARGIN, -high[3:12], TARGET_POS_LOW, np.full(3, -rot)])
    return low, high


def tiago_coverage_states(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` observations uniform in ``tiago_coverage_bounds()``, float32 [n, OBS_DIM]."""
    low, high = tiago_coverage_bounds()
    return rng.uniform(low, high, (n, OBS_DIM)).astype(np.float32)


def _coverage_description() -> str:
    high = tiago_coverage_bounds()[1]
    return (
        f"uniform in a box from the task bounds: target position in the target box, ee position in that box "
        f"widened by {COVERAGE_EE_MARGIN:g} m, target and ee rotation vectors in +-{high[3]:.3f} rad per axis "
        f"(target_rot_range), ee linear / angular velocity in +-{high[6]:g} m/s / +-{high[9]:g} rad/s per axis "
        "(the largest step one action asks for)"
    )


TIAGO_COVERAGE_DESCRIPTION = _coverage_description()

TASK = TaskExports(
    env=TiagoReachEnv,
    expert=TiagoReachExpert,
    observation_spread=OBSERVATION_SPREAD,
    option_rules=OPTION_RULES,
    state_reward=tiago_state_reward,
    coverage_states=tiago_coverage_states,
    coverage_description=TIAGO_COVERAGE_DESCRIPTION,
)
