"""What the TIAGo++ tasks share: the model, the fixed base, gravity compensation, the right arm, its IK.

Frame: everything is expressed in the robot's ``base_link`` frame. The model's free joint is removed,
so ``base_link`` is welded at the world origin and the world frame *is* the base frame (x forward,
y left, z up; base_link sits at floor level).

``tiago_arm_spec`` is the scene every task starts from: the menagerie ``pal_tiago_dual`` position-control
scene with the base fixed, the end-effector site ``EE_SITE`` on the right wrist and gravity compensation
on every robot body. A task adds its own bodies to that spec (after the gravity compensation, so they
fall under gravity) and compiles it with ``compile_scene``. ``TiagoArmEnv`` holds what every task env
does with it: one ``MjData``, the differential IK of the 7 right-arm joints (mink's tasks, daqp) that
turns an end-effector pose target into the arm's position targets, 40 ms control steps of
``n_substeps`` physics steps, the arm-dynamics options (``ArmDynamics``) and offscreen rendering.
Torso, head, left arm and grippers hold a fixed nominal configuration.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import daqp
import gymnasium as gym
import mink
import mujoco
import numpy as np

from irlbench.errors import InputError, RenderUnavailableError

ARM_JOINTS = tuple(f"arm_right_{i}_joint" for i in range(1, 8))
NOMINAL_HELD_QPOS = {
    "torso_lift_joint": 0.25,  # m, range [0, 0.35]
    "gripper_right_left_finger_joint": 0.04,  # open, clear of the 0.045 limit
    "gripper_right_right_finger_joint": 0.04,
}  # every other held joint (head, left arm, left gripper) stays at 0

EE_SITE = "ee"
# Between the fingertips, 0.23 m along arm_right_7_link's z axis. In the frame FORWARD_QUAT the
# x axis is the approach direction, i.e. it is the identity when the gripper points along base +x
# with the fingers closing horizontally.
EE_SITE_POS = (0.0, 0.0, 0.23)
FORWARD_QUAT = np.array([0.5, 0.5, -0.5, 0.5])
# Nominal gripper orientation (base frame): Rz(0.8) @ Ry(0.35) @ Rx(-0.6) applied to "forward".
NOMINAL_EE_ROTVEC = np.array([-0.7019, 0.0841, 0.8726])
CONTROL_DT = 0.04  # s per action, whatever n_substeps is


class TiagoModelUnavailableError(InputError, RuntimeError):
    """The pal_tiago_dual model is neither downloadable nor found locally (a one-line error)."""


def load_tiago_spec() -> mujoco.MjSpec:
    """The unedited ``pal_tiago_dual`` position-control scene from mujoco-menagerie."""
    import mujoco_menagerie

    try:
        return mujoco_menagerie.get("pal_tiago_dual").spec("scene_position")
    except mujoco_menagerie.MenagerieError as e:
        raise TiagoModelUnavailableError(
            "the TIAGo++ model could not be loaded; connect to the internet so mujoco-menagerie "
            f"can download it, or set MENAGERIE_ROOT to a local menagerie tree ({e})"
        ) from e


def tiago_arm_spec() -> mujoco.MjSpec:
    """The shared scene: fixed base, end-effector site, gravity compensation on every robot body.

    Bodies a task adds to it afterwards get no gravity compensation (gravcomp is a body's own field).
    """
    spec = load_tiago_spec()
    spec.delete(spec.joint("reference"))  # with a free base the robot falls
    spec.body("arm_right_7_link").add_site(name=EE_SITE, pos=EE_SITE_POS, quat=ee_site_quat())
    for body in spec.bodies:
        body.gravcomp = 1.0
    return spec


def compile_scene(spec: mujoco.MjSpec, filter_held_contacts: bool = True, task_bodies: tuple[str, ...] = ()):
    """Compile ``spec``; with ``filter_held_contacts``, skip the collision checks between two held robot
    bodies (see ``filter_held_contacts``). The geoms of ``task_bodies`` (a task's own objects) keep the
    collision flags the task set in the spec."""
    model = spec.compile()
    if filter_held_contacts:
        task = np.isin(model.geom_bodyid, [model.body(name).id for name in task_bodies])
        _filter_held_contacts(model, ~task)
    return model


@dataclass(frozen=True)
class TaskExports:
    """What a TIAGo++ task module gives the registry (``irlbench.envs.TiagoTaskInfo``), as its ``TASK``."""

    env: type  # the gymnasium env class; its kwargs are the task's env options
    expert: type  # the scripted expert, with ``for_env(unwrapped_env)``
    observation_spread: np.ndarray  # each dimension's spread over expert states (the noise wrappers' unit)
    option_rules: dict  # env option -> (rule, check)
    state_reward: Callable  # torch [B, obs_dim] -> [B]
    coverage_states: Callable  # (n, rng) -> float32 [m, obs_dim]
    coverage_description: str
    check_options: Callable | None = None  # (kwargs, rules) -> None, where options constrain each other


@dataclass(frozen=True)
class ArmDynamics:
    """Scale factors of the right arm's dynamics (``env.kwargs`` ``arm_kp_scale``, ``arm_mass_scale``,
    ``arm_damping_scale``; 1 = the menagerie model), for robustness tests under a dynamics shift.

    - ``kp_scale``: the position gain kp of the 7 arm joints' position actuators (their kv is kept);
    - ``mass_scale``: the masses and rotational inertias of arm_right_1_link .. arm_right_7_link (a denser arm
      of the same shape; gravity compensation still cancels its weight);
    - ``damping_scale``: the 7 arm joints' damping.
    """

    kp_scale: float = 1.0
    mass_scale: float = 1.0
    damping_scale: float = 1.0

    def apply(self, model: mujoco.MjModel) -> None:
        joints = [model.joint(name).id for name in ARM_JOINTS]
        actuators = np.flatnonzero(np.isin(model.actuator_trnid[:, 0], joints) & (model.actuator_biasprm[:, 1] != 0))
        assert len(actuators) == len(joints)  # one position actuator per arm joint
        model.actuator_gainprm[actuators, 0] *= self.kp_scale  # force = kp * ctrl - kp * qpos - kv * qvel
        model.actuator_biasprm[actuators, 1] *= self.kp_scale
        links = [model.body(f"arm_right_{i}_link").id for i in range(1, 8)]
        model.body_mass[links] *= self.mass_scale
        model.body_inertia[links] *= self.mass_scale
        model.dof_damping[model.jnt_dofadr[joints]] *= self.damping_scale


def moving_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Mask of the geoms on the right arm (arm_right_1_link's subtree: links 1-7, the fingers, a held tool)."""
    root = model.body("arm_right_1_link").id
    in_arm = np.zeros(model.nbody, dtype=bool)
    for body in range(model.nbody):  # parents come before children
        in_arm[body] = body == root or (body > 0 and in_arm[model.body_parentid[body]])
    return in_arm[model.geom_bodyid]


def _filter_held_contacts(model: mujoco.MjModel, robot: np.ndarray) -> None:
    """Skip collision checks between two held bodies (base, wheels, torso, head, left arm, floor) among the
    ``robot`` geoms (a mask).

    Contract: every contact the robot makes with itself has a right-arm geom in it (tested on reach: the
    arm touches itself, the torso and the head, the held bodies never touch each other since they keep
    their nominal pose), so filtering the held-held pairs changes nothing but the collision cost.
    Held geoms keep contype 1 and get conaffinity 0, so they collide with the arm (conaffinity 1) only.
    Only bit 1 is set, so a task geom whose conaffinity has bit 1 still collides with every robot geom.
    """
    collides = robot & ((model.geom_contype != 0) | (model.geom_conaffinity != 0))
    moving = moving_geoms(model)
    model.geom_contype[collides] = 1
    model.geom_conaffinity[collides] = moving[collides].astype(model.geom_conaffinity.dtype)


# MuJoCo's own conversions: scipy's Rotation costs more per call than a physics substep.
def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    angle = float(np.linalg.norm(rotvec))
    if angle > 0.0:
        mujoco.mju_axisAngle2Quat(quat, np.asarray(rotvec, dtype=np.float64) / angle, angle)
    return quat


def ee_site_quat(nominal_rotvec: np.ndarray = NOMINAL_EE_ROTVEC) -> np.ndarray:
    """Site quaternion in arm_right_7_link making ``nominal_rotvec`` the site's identity."""
    inverse, quat = np.empty(4), np.empty(4)
    mujoco.mju_negQuat(inverse, rotvec_to_quat(nominal_rotvec))
    mujoco.mju_mulQuat(quat, FORWARD_QUAT, inverse)
    return quat


def rotvec_to_matrix(rotvec: np.ndarray) -> np.ndarray:
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, rotvec_to_quat(rotvec))
    return matrix.reshape(3, 3)


def matrix_to_rotvec(matrix: np.ndarray) -> np.ndarray:
    quat, rotvec = np.empty(4), np.empty(3)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(matrix, dtype=np.float64).ravel())
    mujoco.mju_quat2Vel(rotvec, quat, 1.0)  # axis * angle with the angle in [-pi, pi]
    return rotvec


class ArmIK:
    """One differential-IK step on the right arm; every other dof is frozen.

    The QP is mink's (frame + posture tasks, configuration limits, frozen dofs), solved over the 7
    arm dofs alone: freezing the other dofs as equality constraints, as ``mink.solve_ik`` does, has
    the same solution, and the 7-variable box-bounded QP skips most of the per-step assembly
    (tested against ``mink.solve_ik``).
    """

    DAMPING = 1e-3
    LIMIT_GAIN = 0.95  # mink.ConfigurationLimit's default

    def __init__(self, model: mujoco.MjModel, arm_qadr: np.ndarray, arm_dofs: np.ndarray, nominal_qpos: np.ndarray):
        self.arm_qadr = arm_qadr
        self.arm_dofs = arm_dofs
        self.qpos = nominal_qpos.copy()
        self.configuration = mink.Configuration(model, self.qpos)
        # Position outweighs orientation so that, where joint limits bind, the gripper keeps closing
        # in on the target (the reach reward weights d_rot by 0.1).
        self.frame_task = mink.FrameTask(EE_SITE, "site", position_cost=1.0, orientation_cost=0.3)
        # Small pull towards the nominal arm pose resolves the 7-dof arm's redundancy.
        self.posture_task = mink.PostureTask(model, cost=1e-3)
        self.posture_task.set_target(nominal_qpos)
        self.tasks = [self.frame_task, self.posture_task]
        self.limits = [mink.ConfigurationLimit(model, gain=self.LIMIT_GAIN)]
        frozen = sorted(set(range(model.nv)) - set(arm_dofs.tolist()))
        self.constraints = [mink.DofFreezingTask(model, frozen)]
        arm_joints = model.dof_jntid[arm_dofs]
        assert np.all(model.jnt_type[arm_joints] == mujoco.mjtJoint.mjJNT_HINGE)  # qpos += dq below
        self.lower, self.upper = model.jnt_range[arm_joints].T
        self._no_rows = np.zeros((0, len(arm_dofs)))

    def solve(self, arm_qpos: np.ndarray, target: mink.SE3, dt: float) -> np.ndarray:
        """Full qpos one control step from ``arm_qpos`` towards the end-effector ``target``."""
        del dt  # the QP is posed in displacements; mink divides and multiplies by dt again
        # Held joints enter at their nominal values (the measured ones differ by servo error).
        self.qpos[self.arm_qadr] = arm_qpos
        self.configuration.update(self.qpos)
        self.frame_task.set_target(target)
        hessian = np.eye(len(self.arm_dofs)) * self.DAMPING
        linear = np.zeros(len(self.arm_dofs))
        for task in self.tasks:
            weighted_jacobian, weighted_error, mu = task.compute_qp_residual(self.configuration)
            jacobian = weighted_jacobian[:, self.arm_dofs]
            hessian += jacobian.T @ jacobian + mu * np.eye(len(self.arm_dofs))
            linear -= weighted_error @ jacobian
        upper = self.LIMIT_GAIN * (self.upper - arm_qpos)
        lower = -self.LIMIT_GAIN * (arm_qpos - self.lower)
        delta, _, exitflag, _ = daqp.solve(hessian, linear, self._no_rows, upper, lower, np.zeros(len(upper), np.intc))
        if exitflag < 1:
            raise mink.NoSolutionFound("daqp")
        qpos = self.qpos.copy()
        qpos[self.arm_qadr] += delta
        return qpos


class TiagoArmEnv(gym.Env):
    """The part of a TIAGo task env that drives the arm: a subclass passes its compiled (shared, read-only)
    model and nominal arm pose, and implements ``reset``, ``step`` and ``observe``.

    What changes as an env runs (state, controls, contacts, mocap bodies) is in its own ``MjData``, its
    IK solver's ``mink.Configuration`` and its renderer, never in the model.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}  # noqa: RUF012 (gymnasium's class attribute)

    def __init__(
        self,
        model: mujoco.MjModel,
        nominal_arm_qpos: np.ndarray,
        *,
        n_substeps: int,
        camera: mujoco.MjvCamera,
        render_mode: str | None,
        render_size: tuple[int, int],
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.n_substeps = int(n_substeps)
        self.render_mode = render_mode
        self.render_size = render_size
        self._render_camera = camera
        self._renderer = None
        self.model = model
        self.data = mujoco.MjData(self.model)
        self.control_dt = CONTROL_DT
        self._site_id = self.model.site(EE_SITE).id
        arm_ids = [self.model.joint(name).id for name in ARM_JOINTS]
        self._arm_qadr = self.model.jnt_qposadr[arm_ids]
        self._arm_dofs = self.model.jnt_dofadr[arm_ids]
        # Position actuators drive single joints: ctrl target = that joint's qpos.
        self._position_actuators = np.flatnonzero(self.model.actuator_biasprm[:, 1] != 0)
        self._actuator_qadr = self.model.jnt_qposadr[self.model.actuator_trnid[self._position_actuators, 0]]
        self._nominal_qpos = self._make_nominal_qpos(nominal_arm_qpos)
        self.ik = ArmIK(self.model, self._arm_qadr, self._arm_dofs, self._nominal_qpos)  # this env's own

    @property
    def nominal_qpos(self) -> np.ndarray:
        """The full qpos of the nominal configuration (a copy): resets add noise to its arm joints."""
        return self._nominal_qpos.copy()

    @property
    def arm_qpos_indices(self) -> np.ndarray:
        """Where the 7 right-arm joints (``ARM_JOINTS``, in order) sit in qpos."""
        return self._arm_qadr.copy()

    @property
    def ee_site_id(self) -> int:
        """The model id of the end-effector site ``EE_SITE``."""
        return self._site_id

    def _make_nominal_qpos(self, nominal_arm_qpos: np.ndarray) -> np.ndarray:
        qpos = self.model.qpos0.copy()
        qpos[self._arm_qadr] = nominal_arm_qpos
        for name, value in NOMINAL_HELD_QPOS.items():
            qpos[self.model.jnt_qposadr[self.model.joint(name).id]] = value
        return qpos

    def _reset_robot(self, init_noise: float) -> None:
        """Every body at the model's qpos0 except the robot, which starts at rest in its nominal pose with
        uniform noise of +-``init_noise`` on the arm joints, holding it (the controls are that pose)."""
        mujoco.mj_resetData(self.model, self.data)
        qpos = self._nominal_qpos.copy()
        qpos[self._arm_qadr] += self.np_random.uniform(-init_noise, init_noise, len(self._arm_qadr))
        self.data.qpos[:] = qpos
        self.data.ctrl[self._position_actuators] = qpos[self._actuator_qadr]

    def drive_towards(self, target: mink.SE3) -> None:
        """Arm position targets one IK step towards the end-effector pose ``target`` (held joints: nominal)."""
        qpos_target = self.ik.solve(self.data.qpos[self._arm_qadr], target, self.control_dt)
        self.data.ctrl[self._position_actuators] = qpos_target[self._actuator_qadr]

    def simulate(self) -> None:
        """One control step of physics; positions and velocities of frames then match the new state."""
        mujoco.mj_step(self.model, self.data, nstep=self.n_substeps)
        # mj_step leaves xpos/cvel at the state before its last integration: refresh what
        # observations and the next IK target read (site pose, site velocity).
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_comVel(self.model, self.data)

    def _ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        site = self.data.site(self._site_id)
        return site.xpos.copy(), site.xmat.reshape(3, 3).copy()

    def _ee_state(self) -> np.ndarray:
        """ee position (3), rotation vector (3), linear velocity (3), angular velocity (3), base frame."""
        ee_pos, ee_mat = self._ee_pose()
        velocity = np.zeros(6)  # [angular, linear], world-aligned axes at the site
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_SITE, self._site_id, velocity, 0)
        return np.concatenate([ee_pos, matrix_to_rotvec(ee_mat), velocity[3:], velocity[:3]])

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            height, width = self.render_size
            try:
                self._renderer = mujoco.Renderer(self.model, height, width)
            except Exception as e:  # mujoco raises different types per missing GL backend
                raise RenderUnavailableError(
                    f"{type(self).__name__} rgb_array rendering needs an OpenGL backend; none could be created "
                    f"(MUJOCO_GL={os.environ.get('MUJOCO_GL', 'unset')}; try MUJOCO_GL=egl or osmesa): {e}"
                ) from e
        self._renderer.update_scene(self.data, camera=self._render_camera)
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
