"""TIAGo++ right-arm push: slide a cube across a table to a sampled goal with a tool held in the gripper.

The robot, its fixed base, gravity compensation, the arm's IK and the 40 ms control step are those of
the reach task (``irlbench.envs.tiago_scene``); everything is in the base_link frame (x forward, y left,
z up). Design and measurements: docs/tiago_push.md.

Scene (added after the robot's gravity compensation, so the cube falls under gravity):

- a table, its top at ``TABLE_TOP_Z`` = 0.60 m, x in [0.40, 1.00], y in [-0.55, 0.35];
- a cube of edge ``cube_size`` (default 4.5 cm) and 0.1 kg (times ``cube_mass_scale``) on a free joint,
  its own box collision geom; the table's sliding friction ``TABLE_FRICTION`` (times
  ``table_friction_scale``) governs the cube-table contact (the table's geom has the higher priority);
- the tool: a vertical rod (capsule, radius ``TOOL_RADIUS``, ``TOOL_LENGTH`` long) welded to the wrist
  between the fingertips, its lower end, the tip (site ``tip``), ``TIP_HEIGHT`` above the table. The
  rod keeps the gripper 5 cm above the cube's top, so only the tool touches the cube; the fingers
  (convex hulls 3.2 cm apart) would make a ragged, orientation-dependent pusher;
- a goal marker (no contacts) on the table.

Collision bits: the robot's geoms use bit 1 (``tiago_scene.compile_scene``), the table bit 2 only, the
cube both: the cube touches the table, the floor and every robot geom; the robot never touches the table
(the tool's height is held above it).

Episodes: the cube starts at rest, its centre uniform in ``region`` = [x_low, x_high, y_low, y_high]
(default x in [0.58, 0.73], y in [-0.25, 0.00]), yaw uniform in [-pi/4, pi/4]; the goal lies
``goal_distance`` (uniform in [low, high], default [0.08, 0.12] m) from the cube's start in a direction
uniform in ``goal_angle`` (radians from the robot's forward axis x; default within 60 degrees of it, a push away
from the robot), redrawn until it lies in ``region`` (the cube too, when 50 goals in a row miss). The tool starts
at ``TIP_HOME`` (in front of the region), the arm at rest in the nominal push pose plus ``init_noise``.

Control: an action (dx, dy) in [-1, 1]^2 moves the tool's reference, a point in the table's plane, by up
to ``max_pos_step``; each step one IK solve drives the arm towards the tip at the reference, the tool
height and the nominal gripper orientation. The reference is kept within ``MAX_LEAD`` of the tip and
inside the reachable area. Reach's increments from the measured pose do not carry over: the TIAGo arm's
servos (joint damping 40 N m s, friction loss 1 N m against kp 80-1500) realize only 10-30 % of one
step's increment in 40 ms and bend its direction, so a tool driven that way crawls and drifts; a
reference that the arm follows does not. Planar actions because the task is planar: the tool's height
and orientation only add ways to fail (lifting over the cube, pressing into the table) and dimensions PPO
must learn to hold still, and reach already tests 6-D pose control.

Observation (``OBSERVATION_NAMES``, 28 dims): the reach env's arm state (ee position, rotation vector,
linear and angular velocity of the ``ee`` site), the tip position, the cube's position, yaw (sin, cos),
linear velocity and yaw rate, the goal's (x, y) and the tool's reference (x, y).

Reward (state only): -(|tip - push point| + 2 |cube - goal|), both distances in the table's plane (x, y). The
push point lies ``PUSH_POINT_OFFSET`` behind the cube's centre on the line from the goal through the cube: where
the tool touches a default cube to push it straight at the goal. Pushing from there keeps the first term still
while the second falls; the reward of the first probes, -(|tip - cube| + 2 |cube - goal|), rewarded standing at
any side of the cube, and PPO learned to stand there without pushing (docs/tiago_push.md, "The oracle gate").
Success: the cube's centre within ``success_threshold`` (3 cm, two thirds of the cube's edge) of the goal at the
episode's end.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import gymnasium as gym
import mink
import mujoco
import numpy as np
import torch

from irlbench.envs.base import OptionRule, non_negative, number, one_of, positive, positive_integer_pair
from irlbench.envs.base import check_options as check_env_options
from irlbench.envs.tiago_push_features import CUBE, GOAL, OBSERVATION_NAMES, TIP
from irlbench.envs.tiago_scene import (
    CONTROL_DT,
    ArmDynamics,
    TaskExports,
    TiagoArmEnv,
    compile_scene,
    ee_site_quat,
    tiago_arm_spec,
)
from irlbench.errors import ConfigError

OBS_DIM = len(OBSERVATION_NAMES)
ACT_DIM = 2
# Per-dimension std of the expert's states (demos.expert_state_spread): obs_noise_std's unit.
OBSERVATION_SPREAD = np.array(
    [0.05351, 0.06411, 0.001691, 0.002978, 0.006043, 0.01823, 0.04695, 0.05942, 0.01276, 0.04718, 0.04904]
    + [0.08348, 0.05344, 0.06411, 0.001997, 0.03651, 0.0622, 0.0001144, 0.6275, 0.3221, 0.02981, 0.02576]
    + [0.007349, 0.3947, 0.02189, 0.05952, 0.05313, 0.06533]
)

TABLE_TOP_Z = 0.60
TABLE_X = (0.40, 1.00)
TABLE_Y = (-0.55, 0.35)
TABLE_FRICTION = 0.5  # sliding; torsional and rolling as MuJoCo's defaults
CUBE_FRICTION = 0.5  # the cube-tool contact (the larger of the two geoms' friction)
CUBE_MASS = 0.1  # kg
TOOL_RADIUS = 0.01
TOOL_LENGTH = 0.08
MAX_LEAD = 0.03  # m: the tool's reference stays this close to the tip
TIP_HEIGHT = 0.015  # the tip's centre above the table top: the rod's end clears it by 5 mm
FINGERTIP_OFFSET = 0.065  # fingertips past the ee site, along the gripper's approach axis
TIP_HOME = np.array([0.53, -0.125])
# IK (irlbench.perf.PoseIK, best of 9 starts) for the tip at TIP_HOME, the tool height and the nominal
# orientation; >= 0.21 rad from every joint limit.
NOMINAL_ARM_QPOS = np.array([0.657, 1.347, 0.924, 2.135, -0.681, -1.204, 0.443])
# The tip reaches the box x in [0.52, 0.78], y in [-0.38, 0.10] at the tool height and the nominal orientation
# (IK from the reach env's nominal pose: a 3 cm grid in docs/tiago_push.md; the box's corners, edge midpoints
# and centre in tests/test_tiago_push.py). A region must leave APPROACH_MARGIN to
# its edges: room for the tool behind a cube on the region's border.
REACHABLE_TIP_X = (0.52, 0.78)
REACHABLE_TIP_Y = (-0.38, 0.10)
APPROACH_MARGIN = 0.05
REACHABLE_LOW = np.array([REACHABLE_TIP_X[0], REACHABLE_TIP_Y[0]])
REACHABLE_HIGH = np.array([REACHABLE_TIP_X[1], REACHABLE_TIP_Y[1]])
REGION_X = (REACHABLE_TIP_X[0] + APPROACH_MARGIN, REACHABLE_TIP_X[1] - APPROACH_MARGIN)
REGION_Y = (REACHABLE_TIP_Y[0] + APPROACH_MARGIN, REACHABLE_TIP_Y[1] - APPROACH_MARGIN)
CUBE_SIZE_RANGE = (0.02, 0.08)  # pushed by the tip below, passes under the gripper above
TIP_WEIGHT, GOAL_WEIGHT = 1.0, 2.0
# The push point: the default cube's half edge plus the tool's radius behind the cube's centre (a fixed offset, so
# the reward stays a function of the observation alone). Its direction, (goal - cube) / sqrt(d^2 + s^2) with
# s = DIRECTION_SMOOTHING, shrinks to the cube's centre as the cube reaches the goal instead of flipping around it.
PUSH_POINT_OFFSET = 0.0225 + TOOL_RADIUS
DIRECTION_SMOOTHING = 0.005


def _tip_offset() -> np.ndarray:
    """The tip in the ee site's frame: from the fingertips (the gripper's approach axis, arm_right_7_link's
    z, in that frame) straight down the rod. The site's frame is the base frame at the nominal orientation."""
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, ee_site_quat())
    approach = rotation.reshape(3, 3).T @ np.array([0.0, 0.0, 1.0])
    return FINGERTIP_OFFSET * approach - np.array([0.0, 0.0, TOOL_LENGTH])


TIP_OFFSET = _tip_offset()


DEFAULT_SUCCESS_THRESHOLD = 0.03  # m: two thirds of the default cube's edge (docs/tiago_push.md, "The oracle gate")


@dataclass(frozen=True)
class PushScene:
    """The options that change the compiled model: the cube's edge, the two dynamics shifts and the goal marker's
    radius (the success threshold; visual only)."""

    cube_size: float = 0.045
    cube_mass_scale: float = 1.0
    table_friction_scale: float = 1.0
    goal_radius: float = DEFAULT_SUCCESS_THRESHOLD


def build_push_model(scene: PushScene = PushScene()) -> mujoco.MjModel:
    """The push scene of the module docstring with ``scene``'s cube and table (``compiled_model`` adds the
    arm's dynamics and the timestep). Held-held robot contacts are filtered as on reach."""
    spec = tiago_arm_spec()
    spec.worldbody.add_body(name="table", pos=[sum(TABLE_X) / 2, sum(TABLE_Y) / 2, TABLE_TOP_Z - 0.02]).add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[(TABLE_X[1] - TABLE_X[0]) / 2, (TABLE_Y[1] - TABLE_Y[0]) / 2, 0.02],
        friction=[TABLE_FRICTION * scene.table_friction_scale, 0.005, 0.0001],
        priority=1,  # its friction, not the larger of the pair's, governs the cube-table contact
        contype=2,
        conaffinity=2,
        rgba=[0.55, 0.4, 0.25, 1.0],
    )
    half = scene.cube_size / 2
    cube = spec.worldbody.add_body(name="cube", pos=[0.65, -0.125, TABLE_TOP_Z + half])
    cube.add_freejoint(name="cube")
    cube.add_geom(
        name="cube",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half] * 3,
        mass=CUBE_MASS * scene.cube_mass_scale,
        friction=[CUBE_FRICTION, 0.005, 0.0001],
        contype=3,
        conaffinity=3,
        rgba=[0.1, 0.45, 0.9, 1.0],
    )
    goal = spec.worldbody.add_body(name="goal", mocap=True, pos=[0.65, -0.125, TABLE_TOP_Z])
    goal.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[scene.goal_radius, 0.001, 0],  # the success radius
        rgba=[1.0, 0.45, 0.0, 0.6],
        contype=0,
        conaffinity=0,
        group=2,
    )
    # The tool in the ee site's frame, which is the base frame at the nominal orientation the IK holds.
    site = spec.site("ee")
    tool = spec.body("arm_right_7_link").add_body(name="tool", pos=site.pos, quat=site.quat, gravcomp=1.0)
    tool.add_geom(
        name="tool",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[*(TIP_OFFSET + [0.0, 0.0, TOOL_LENGTH]), *TIP_OFFSET],
        size=[TOOL_RADIUS, 0, 0],
        mass=0.05,
        friction=[CUBE_FRICTION, 0.005, 0.0001],
        contype=1,
        conaffinity=1,
        rgba=[0.2, 0.2, 0.2, 1.0],
    )
    tool.add_site(name="tip", pos=TIP_OFFSET)
    return compile_scene(spec, task_bodies=("table", "cube", "goal"))


@functools.cache
def compiled_model(n_substeps: int, scene: PushScene, dynamics: ArmDynamics) -> mujoco.MjModel:
    """The process's one compiled push model of these options (shared, read-only; as reach's)."""
    model = build_push_model(scene)
    model.opt.timestep = CONTROL_DT / n_substeps
    dynamics.apply(model)
    return model


def push_state_reward(obs: torch.Tensor) -> torch.Tensor:
    """The env reward for a batch of observations [B, 28] -> [B] (torch ops only; ``TiagoPushEnv.step``'s)."""
    to_goal = obs[:, GOAL] - obs[:, CUBE]
    d_goal = torch.linalg.vector_norm(to_goal, dim=-1)
    direction = to_goal / torch.sqrt(d_goal**2 + DIRECTION_SMOOTHING**2).unsqueeze(-1)
    push_point = obs[:, CUBE] - PUSH_POINT_OFFSET * direction
    d_push = torch.linalg.vector_norm(obs[:, TIP] - push_point, dim=-1)
    return -(TIP_WEIGHT * d_push + GOAL_WEIGHT * d_goal)


def distances(obs: np.ndarray) -> tuple[float, float, float]:
    """(tip to cube, tip to the push point, cube to goal) in the table's plane, read off one observation."""
    to_goal = obs[GOAL] - obs[CUBE]
    d_goal = float(np.linalg.norm(to_goal))
    push_point = obs[CUBE] - PUSH_POINT_OFFSET * to_goal / np.sqrt(d_goal**2 + DIRECTION_SMOOTHING**2)
    return float(np.linalg.norm(obs[TIP] - obs[CUBE])), float(np.linalg.norm(obs[TIP] - push_point)), d_goal


# -- options -------------------------------------------------------------------------------------------
def _substeps(value) -> tuple[bool, object]:
    converted = number(value, integer=True)
    return converted is not None and converted >= 1, value


def _cube_size(value) -> tuple[bool, object]:
    converted = number(value)
    low, high = CUBE_SIZE_RANGE
    return converted is not None and low <= converted <= high, value if converted is None else converted


def _numbers(value, length: int) -> list | None:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != length:
        return None
    converted = [number(v) for v in value]
    return None if any(v is None for v in converted) else converted


def _region(value) -> tuple[bool, object]:
    box = _numbers(value, 4)
    if box is None:
        return False, value
    x_low, x_high, y_low, y_high = box
    inside = REGION_X[0] <= x_low < x_high <= REGION_X[1] and REGION_Y[0] <= y_low < y_high <= REGION_Y[1]
    return inside, box


def _goal_angle(value) -> tuple[bool, object]:
    pair = _numbers(value, 2)
    return pair is not None and -np.pi <= pair[0] < pair[1] <= np.pi, value if pair is None else pair


def _goal_distance(value) -> tuple[bool, object]:
    pair = _numbers(value, 2)
    return pair is not None and 0 < pair[0] <= pair[1], value if pair is None else pair


OPTION_RULES: dict[str, OptionRule] = {
    "max_pos_step": ("> 0", positive),
    "n_substeps": ("an integer >= 1", _substeps),
    "cube_size": (f"in [{CUBE_SIZE_RANGE[0]:g}, {CUBE_SIZE_RANGE[1]:g}] m", _cube_size),
    "region": (
        (
            f"[x_low, x_high, y_low, y_high] with low < high on the table within the tool's reach, x in "
            f"[{REGION_X[0]:.2f}, {REGION_X[1]:.2f}] and y in [{REGION_Y[0]:.2f}, {REGION_Y[1]:.2f}] m"
        ),
        _region,
    ),
    "goal_distance": ("[low, high] m with 0 < low <= high", _goal_distance),
    "goal_angle": ("[low, high] radians from the robot's forward axis with -pi <= low < high <= pi", _goal_angle),
    "success_threshold": ("> 0", positive),
    "init_noise": (">= 0", non_negative),
    "cube_mass_scale": ("> 0", positive),
    "table_friction_scale": (">= 0", non_negative),
    "arm_kp_scale": ("> 0", positive),
    "arm_mass_scale": ("> 0", positive),
    "arm_damping_scale": ("> 0", positive),
    "render_mode": ("null or 'rgb_array'", one_of(None, "rgb_array")),
    "render_size": ("[height, width] of positive integers", positive_integer_pair),
}


def check_options(kwargs: dict, rules: dict[str, OptionRule] = OPTION_RULES) -> None:
    """Raise a one-line ConfigError for the first unknown or invalid argument of ``TiagoPushEnv``, then for a
    goal distance the region cannot hold (each side at least the largest distance, so goals can be drawn)."""
    check_env_options("tiago_push", rules, kwargs)
    region = kwargs.get("region", DEFAULT_REGION)
    distance = kwargs.get("goal_distance", DEFAULT_GOAL_DISTANCE)
    side = min(region[1] - region[0], region[3] - region[2])
    if distance[1] > side:
        raise ConfigError(
            f"invalid config: env.kwargs.goal_distance {list(distance)} does not fit env.kwargs.region "
            f"{list(region)}: its largest distance must be at most the region's shorter side ({side:.3g} m)"
        )


DEFAULT_REGION = (0.58, 0.73, -0.25, 0.00)
DEFAULT_GOAL_DISTANCE = (0.08, 0.12)
DEFAULT_GOAL_ANGLE = (-np.pi / 3, np.pi / 3)  # pushes away from the robot (docs/tiago_push.md, "The oracle gate")
GOAL_DRAWS = 50


def render_camera() -> mujoco.MjvCamera:
    """A free camera on the push region from the robot's front right, tool, cube and goal in view."""
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (0.66, -0.125, TABLE_TOP_Z + 0.05)
    camera.azimuth, camera.elevation, camera.distance = 150.0, -35.0, 0.9
    return camera


class TiagoPushEnv(TiagoArmEnv):
    """Push a cube to a goal on the table with the TIAGo++ right arm (see the module docstring)."""

    def __init__(
        self,
        max_pos_step: float = 0.01,  # metres of tool motion per control step at |action| = 1
        *,
        n_substeps: int = 10,  # physics steps per 40 ms control step
        cube_size: float = 0.045,  # edge (m)
        region: tuple[float, float, float, float] = DEFAULT_REGION,  # cube starts and goals (x, x, y, y), m
        goal_distance: tuple[float, float] = DEFAULT_GOAL_DISTANCE,  # goal from the cube's start, m
        goal_angle: tuple[float, float] = DEFAULT_GOAL_ANGLE,  # the push's direction from the forward axis, rad
        success_threshold: float = DEFAULT_SUCCESS_THRESHOLD,  # success: the cube's centre this close to the goal (m)
        init_noise: float = 0.02,  # uniform noise (radians) on the nominal arm joints at reset
        cube_mass_scale: float = 1.0,  # dynamics shifts: the cube's mass, the table's sliding friction
        table_friction_scale: float = 1.0,
        arm_kp_scale: float = 1.0,  # dynamics shifts of the arm (ArmDynamics)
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
                "n_substeps": n_substeps,
                "cube_size": cube_size,
                "region": region,
                "goal_distance": goal_distance,
                "goal_angle": goal_angle,
                "success_threshold": success_threshold,
                "init_noise": init_noise,
                "cube_mass_scale": cube_mass_scale,
                "table_friction_scale": table_friction_scale,
                "arm_kp_scale": arm_kp_scale,
                "arm_mass_scale": arm_mass_scale,
                "arm_damping_scale": arm_damping_scale,
                "render_size": render_size,
            }
        )
        self.max_pos_step = float(max_pos_step)
        self.region = np.array(region, dtype=np.float64)
        self.goal_distance = np.array(goal_distance, dtype=np.float64)
        self.goal_angle = np.array(goal_angle, dtype=np.float64)
        self.success_threshold = float(success_threshold)
        self.init_noise = float(init_noise)
        self.scene = PushScene(
            float(cube_size), float(cube_mass_scale), float(table_friction_scale), float(success_threshold)
        )
        self.arm_dynamics = ArmDynamics(float(arm_kp_scale), float(arm_mass_scale), float(arm_damping_scale))
        model = compiled_model(int(n_substeps), self.scene, self.arm_dynamics)  # shared, read-only
        super().__init__(
            model,
            NOMINAL_ARM_QPOS,
            n_substeps=n_substeps,
            camera=render_camera(),
            render_mode=render_mode,
            render_size=render_size,
        )
        self.tool_height = TABLE_TOP_Z + TIP_HEIGHT  # of the tip
        self._tip_site = model.site("tip").id
        self._goal_mocap = model.body("goal").mocapid[0]
        cube_joint = model.joint("cube")
        self._cube_qadr, self._cube_dofadr = cube_joint.qposadr[0], cube_joint.dofadr[0]
        self._cube_body = model.body("cube").id
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.goal = np.zeros(2)
        self.reference = np.zeros(2)
        self._orientation = mink.SO3.identity()  # the nominal gripper orientation is the site's identity

    @property
    def cube_half_size(self) -> float:
        return self.scene.cube_size / 2

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._reset_robot(self.init_noise)
        x_low, x_high, y_low, y_high = self.region
        # The region's sides are at least the largest distance (check_options), so every direction fits from
        # some start: a cube from which GOAL_DRAWS goals all fall outside (near the region's edge that a narrow
        # goal_angle points at) is drawn again.
        goal = None
        while goal is None:
            cube = self.np_random.uniform((x_low, y_low), (x_high, y_high))
            for _ in range(GOAL_DRAWS):
                angle = self.np_random.uniform(*self.goal_angle)
                distance = self.np_random.uniform(*self.goal_distance)
                candidate = cube + distance * np.array([np.cos(angle), np.sin(angle)])
                if x_low <= candidate[0] <= x_high and y_low <= candidate[1] <= y_high:
                    goal = candidate
                    break
        yaw = self.np_random.uniform(-np.pi / 4, np.pi / 4)
        self.data.qpos[self._cube_qadr : self._cube_qadr + 3] = (*cube, TABLE_TOP_Z + self.cube_half_size)
        self.data.qpos[self._cube_qadr + 3 : self._cube_qadr + 7] = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
        self.goal = goal
        self.data.mocap_pos[self._goal_mocap] = (*goal, TABLE_TOP_Z)
        mujoco.mj_forward(self.model, self.data)
        self.reference = self.data.site(self._tip_site).xpos[:2].copy()
        obs = self.observe()
        return obs, self._info(obs)

    # step = apply_action, simulate, observe; the three are public so that profilers can time each part.
    def step(self, action):
        self.apply_action(action)
        self.simulate()
        obs = self.observe()
        info = self._info(obs)  # its distances are the reward's: computed once a step
        reward = -(TIP_WEIGHT * info["d_push"] + GOAL_WEIGHT * info["d_goal"])
        return obs, reward, False, False, info

    def apply_action(self, action) -> None:
        """Move the tool's reference by ``action`` (see the module docstring), then one IK step towards it at the
        tool height and the nominal orientation."""
        action = self._validated(action)
        tip = self.data.site(self._tip_site).xpos[:2]
        reference = self.reference + action * self.max_pos_step
        lead = reference - tip
        distance = np.linalg.norm(lead)
        if distance > MAX_LEAD:  # no wind-up: a blocked or lagging tool is never pulled harder than this
            reference = tip + lead * (MAX_LEAD / distance)
        self.reference = np.clip(reference, REACHABLE_LOW, REACHABLE_HIGH)
        site_target = np.append(self.reference - TIP_OFFSET[:2], self.tool_height - TIP_OFFSET[2])
        self.drive_towards(mink.SE3.from_rotation_and_translation(self._orientation, site_target))

    def _validated(self, action) -> np.ndarray:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (ACT_DIM,):
            raise ValueError(
                f"TiagoPush action must have shape ({ACT_DIM},) (dx, dy) in [-1, 1], got shape {action.shape}"
            )
        if not np.all(np.isfinite(action)):
            raise ValueError(f"TiagoPush action must be finite (NaN/inf found), expected values in [-1, 1]: {action}")
        return np.clip(action, -1.0, 1.0)  # out-of-bound finite values are clipped, as SB3 does

    def observe(self) -> np.ndarray:
        """The observation of the current state (``OBSERVATION_NAMES``)."""
        cube = self.data.body(self._cube_body)
        rotation = cube.xmat.reshape(3, 3)
        yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
        velocity = self.data.qvel[self._cube_dofadr : self._cube_dofadr + 6]  # free joint: world linear, local angular
        yaw_rate = (rotation @ velocity[3:])[2]
        return np.concatenate(
            [
                self._ee_state(),
                self.data.site(self._tip_site).xpos,
                cube.xpos,
                (np.sin(yaw), np.cos(yaw)),
                velocity[:3],
                (yaw_rate,),
                self.goal,
                self.reference,
            ]
        ).astype(np.float32)

    def _info(self, obs: np.ndarray) -> dict:
        d_tip, d_push, d_goal = distances(obs)
        return {"is_success": d_goal < self.success_threshold, "d_goal": d_goal, "d_tip": d_tip, "d_push": d_push}


class TiagoPushExpert:
    """Closed-loop scripted push on the observation: get behind the cube on the line from the goal through
    the cube, then push along that line, steering back onto it as the cube drifts.

    - Behind the cube (the tip within ``ALIGNED`` of the line, on the far side from the goal, near contact):
      push, aiming the tip at a point ``PUSH_DEPTH`` inside the cube's back face on the line, so the
      cube's lateral drift is corrected as the line turns with it; the speed falls off near the goal so the
      cube does not slide past it.
    - Otherwise: go to the pre-push point ``CLEARANCE`` behind the cube on the line, straight where that path
      clears the cube, else around it on a circle that clears its corners.
    """

    ALIGNED = 0.4  # lateral offset from the line, in cube half-sizes, still pushed from
    CLEARANCE = 0.02  # m between the tool and the cube's back face at the pre-push point
    PUSH_DEPTH = 0.01  # m
    STOP = 0.01  # m: the cube this close to the goal is left where it is (half the success radius)

    def __init__(self, cube_half_size: float, max_pos_step: float):
        self.half = cube_half_size
        self.max_pos_step = max_pos_step
        self.contact = cube_half_size + TOOL_RADIUS  # tip to cube centre when touching the back face
        self.circle = cube_half_size * np.sqrt(2) + TOOL_RADIUS + 0.025  # clears the corners, tool lag included

    @classmethod
    def for_env(cls, env: TiagoPushEnv) -> TiagoPushExpert:
        env = env.unwrapped
        return cls(env.cube_half_size, env.max_pos_step)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        tip, cube, goal = obs[TIP], obs[CUBE], obs[GOAL]
        to_goal = goal - cube
        distance = np.linalg.norm(to_goal)
        if distance < self.STOP:
            return np.zeros(ACT_DIM, np.float32)
        push = to_goal / distance
        side = np.array([-push[1], push[0]])
        along, lateral = (tip - cube) @ push, (tip - cube) @ side
        near_back_face = -(self.contact + self.CLEARANCE + 0.01) < along < -self.half
        behind = near_back_face and abs(lateral) < self.ALIGNED * self.half
        if behind:
            target = cube - push * (self.contact - self.PUSH_DEPTH)
            speed = np.clip(distance / 0.04, 0.3, 1.0)
        else:
            target = self._approach(tip, cube, push)
            speed = 1.0
        step = (target - tip) / self.max_pos_step
        norm = np.linalg.norm(step)
        return (step * min(1.0, speed / norm) if norm > 0 else step).astype(np.float32)

    def _approach(self, tip: np.ndarray, cube: np.ndarray, push: np.ndarray) -> np.ndarray:
        pre_push = cube - push * (self.contact + self.CLEARANCE)
        if _segment_distance(cube, tip, pre_push) >= self.contact + 0.015:
            return pre_push
        offset = tip - cube
        angle, wanted = np.arctan2(offset[1], offset[0]), np.arctan2(-push[1], -push[0])
        turn = np.sign(np.angle(np.exp(1j * (wanted - angle))))
        angle += turn * 0.5
        return cube + self.circle * np.array([np.cos(angle), np.sin(angle)])


def _segment_distance(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> float:
    """The distance from ``point`` to the segment [start, end]."""
    direction = end - start
    length2 = direction @ direction
    fraction = 0.0 if length2 == 0 else float(np.clip((point - start) @ direction / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - start - fraction * direction))


# -- analysis support: the reward-recovery coverage set ------------------------------------------------
# A box in observation space from the task's bounds (defaults of TiagoPushEnv), uniform per coordinate,
# with the tool's pose consistent with its tip:
# - tip (x, y) in the reachable area, at the tool height; the ee site at the tip minus the tool's offset;
#   ee rotation vector within +-COVERAGE_ROTVEC of the nominal orientation the IK holds;
# - ee linear velocity +-max_pos_step / control_dt per axis (0.25 m/s), angular +-COVERAGE_ANGULAR_SPEED;
# - cube (x, y) in the region widened by APPROACH_MARGIN, resting on the table, yaw uniform in [-pi, pi];
#   its velocity +-0.25 m/s in x and y (what the tool gives it), 0 in z, yaw rate +-COVERAGE_ANGULAR_SPEED;
# - goal in the region; the reference within MAX_LEAD of the tip per axis.
COVERAGE_ROTVEC = 0.05  # rad
COVERAGE_ANGULAR_SPEED = 1.0  # rad/s


def push_coverage_states(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` observations uniform in the coverage box above, float32 [n, OBS_DIM]."""
    speed = 0.01 / CONTROL_DT  # the default max_pos_step
    x_low, x_high, y_low, y_high = DEFAULT_REGION
    tip = np.column_stack(
        [rng.uniform(*REACHABLE_TIP_X, n), rng.uniform(*REACHABLE_TIP_Y, n), np.full(n, TABLE_TOP_Z + TIP_HEIGHT)]
    )
    yaw = rng.uniform(-np.pi, np.pi, n)
    cube = np.column_stack(
        [
            rng.uniform(x_low - APPROACH_MARGIN, x_high + APPROACH_MARGIN, n),
            rng.uniform(y_low - APPROACH_MARGIN, y_high + APPROACH_MARGIN, n),
            np.full(n, TABLE_TOP_Z + PushScene().cube_size / 2),
            np.sin(yaw),
            np.cos(yaw),
            rng.uniform(-speed, speed, (n, 2)),
            np.zeros(n),
            rng.uniform(-COVERAGE_ANGULAR_SPEED, COVERAGE_ANGULAR_SPEED, n),
        ]
    )
    return np.column_stack(
        [
            tip - TIP_OFFSET,
            rng.uniform(-COVERAGE_ROTVEC, COVERAGE_ROTVEC, (n, 3)),
            rng.uniform(-speed, speed, (n, 3)),
            rng.uniform(-COVERAGE_ANGULAR_SPEED, COVERAGE_ANGULAR_SPEED, (n, 3)),
            tip,
            cube,
            rng.uniform((x_low, y_low), (x_high, y_high), (n, 2)),
            tip[:, :2] + rng.uniform(-MAX_LEAD, MAX_LEAD, (n, 2)),
        ]
    ).astype(np.float32)


PUSH_COVERAGE_DESCRIPTION = (
    "uniform in a box from the task bounds: tip in the reachable area at the tool height (the ee site at the "
    f"tip minus the tool's offset, rotation vector within +-{COVERAGE_ROTVEC:g} rad), cube anywhere in the "
    f"region widened by {APPROACH_MARGIN:g} m with any yaw, goal in the region, tool and cube speeds up to "
    "0.25 m/s per axis"
)

TASK = TaskExports(
    env=TiagoPushEnv,
    expert=TiagoPushExpert,
    observation_spread=OBSERVATION_SPREAD,
    option_rules=OPTION_RULES,
    state_reward=push_state_reward,
    coverage_states=push_coverage_states,
    coverage_description=PUSH_COVERAGE_DESCRIPTION,
    check_options=check_options,
)
