"""TIAGo push's hand-crafted task features phi_task(s): where the tool is against the cube, where the
cube is against the goal, and how fast both move.

Torch only (no MuJoCo), so a reward built on them exports to TorchScript and loads anywhere. The push
env's observation layout, ``OBSERVATION_NAMES``, is defined here for the same reason (the env and its
reward read it from here).

The 8 features (``PUSH_TASK_FEATURES``), all in the table's plane but the speeds:

- cube - tip (2) and its norm d_tip;
- goal - cube (2) and its norm d_goal (the success distance);
- the cube's speed |v_cube| and the tool's |v_ee|.

They are translation invariant: tool, cube and goal moved together give the same features.
"""

from __future__ import annotations

import torch
from torch import nn

OBSERVATION_NAMES = (
    *("ee_x", "ee_y", "ee_z", "ee_rotvec_x", "ee_rotvec_y", "ee_rotvec_z"),  # the ee site, as reach's
    *("ee_vx", "ee_vy", "ee_vz", "ee_wx", "ee_wy", "ee_wz"),
    *("tip_x", "tip_y", "tip_z"),  # the tool's tip
    *("cube_x", "cube_y", "cube_z", "cube_sin_yaw", "cube_cos_yaw"),
    *("cube_vx", "cube_vy", "cube_vz", "cube_yaw_rate"),
    *("goal_x", "goal_y"),
    *("reference_x", "reference_y"),  # where the tool is being driven (its IK target)
)


def _span(first: str, length: int) -> slice:
    start = OBSERVATION_NAMES.index(first)
    return slice(start, start + length)


TIP, CUBE, GOAL = _span("tip_x", 2), _span("cube_x", 2), _span("goal_x", 2)  # (x, y) of each
CUBE_VELOCITY, EE_VELOCITY = _span("cube_vx", 3), _span("ee_vx", 3)

PUSH_TASK_FEATURES = (
    "tip_to_cube_x",
    "tip_to_cube_y",
    "d_tip",
    "cube_to_goal_x",
    "cube_to_goal_y",
    "d_goal",
    "cube_speed",
    "tool_speed",
)


class TiagoPushTaskFeatures(nn.Module):
    """phi_task(s) of the module docstring: [B, 28] raw observations -> [B, 8]."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        tip_to_cube = obs[:, CUBE] - obs[:, TIP]
        cube_to_goal = obs[:, GOAL] - obs[:, CUBE]
        return torch.cat(
            [
                tip_to_cube,
                torch.linalg.vector_norm(tip_to_cube, dim=-1, keepdim=True),
                cube_to_goal,
                torch.linalg.vector_norm(cube_to_goal, dim=-1, keepdim=True),
                torch.linalg.vector_norm(obs[:, CUBE_VELOCITY], dim=-1, keepdim=True),
                torch.linalg.vector_norm(obs[:, EE_VELOCITY], dim=-1, keepdim=True),
            ],
            dim=-1,
        )
