defaults:
  - env_config
  - _self_
name: tiago_reach
kwargs:  # passed to gymnasium.make(gym_id, **kwargs); defaults of irlbench.envs.tiago_reach.TiagoReachEnv
  max_pos_step: 0.02        # end-effector translation per control step at |action| = 1 (m)
  max_rot_step: 0.1         # end-effector rotation per control step at |action| = 1 (rad)
  n_substeps: 20            # 2 ms physics steps per control step: 40 ms control, 4 s episodes
  target_rot_range: 0.5236  # per-axis bound of the target rotation vector (rad, pi/6)
  pos_threshold: 0.02       # info["is_success"]: position error below this (m) ...
  rot_threshold: 0.1        # ... and rotation-vector error below this (rad)
  init_noise: 0.02          # uniform noise on the nominal right-arm joints at reset (rad)
