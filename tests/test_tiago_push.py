"""TIAGo++ push env: the shared scene keeps reach as it was; contacts, expert, options, features, smoke runs."""

import os
import pathlib

_LOCAL_MENAGERIE = pathlib.Path(__file__).resolve().parents[2] / "shared" / "menagerie"
if _LOCAL_MENAGERIE.is_dir():  # machines without internet carry a local copy of the model
    os.environ.setdefault("MENAGERIE_ROOT", str(_LOCAL_MENAGERIE))

import numpy as np
import torch

from irlbench.envs.tiago_reach import TiagoReachEnv

torch.set_num_threads(1)

# A reach episode (reset seed 7, the actions of _reach_actions) observed at steps 0, 6 and 12, recorded
# with the code before the shared scene module (tiago_scene) existed, commit 4d4ac1a.
REACH_RECORDED = np.array(
    [
        [0.674755, -0.1440735, 0.7373418, -0.0111989, 0.002728, 0.0052788, 0.0, 0.0, 0.0]
        + [0.0, 0.0, 0.0, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
        [0.6778656, -0.1568909, 0.857775, -0.2323986, -0.8160406, 0.3704664, -0.1151184, -0.1197787, 0.6247852]
        + [0.8622795, -2.0806108, 1.1507031, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
        [0.6357459, -0.1830322, 1.0166664, -0.2834453, -1.5739007, 0.4757407, -0.2024427, -0.1073116, 0.7397326]
        + [0.5744484, -3.0433509, 0.3854553, 0.7231843, -0.0608792, 0.743587, -0.206264, -0.2320322, -0.2567],
    ]
)


def _reach_actions() -> np.ndarray:
    rng = np.random.default_rng(3)
    return np.clip(np.array([0.9, -0.6, 0.4, 0.3, -0.5, 0.7]) + 0.3 * rng.uniform(-1, 1, (12, 6)), -1, 1)


def test_reach_moves_as_before_the_shared_scene_module():
    """Tolerance 1e-6: MuJoCo + mink differ across CPUs in the last bits (docs/tiago_reach.md), never by this."""
    env = TiagoReachEnv()
    observations = [env.reset(seed=7)[0]]
    for action in _reach_actions():
        observations.append(env.step(action.astype(np.float32))[0])
    np.testing.assert_allclose(np.array(observations)[[0, 6, 12]], REACH_RECORDED, rtol=1e-6, atol=1e-6)
