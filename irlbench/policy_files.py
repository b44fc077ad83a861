"""SB3 policy zips as the policy that acts: what an archive keeps of a job's policy and a committed expert of
its training (``irlbench.archive``, ``irlbench.expert pick``)."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import torch

OPTIMIZER_ENTRY = "policy.optimizer.pth"  # in SB3's zip: the optimizer's state_dict
POLICY_WEIGHTS_ENTRY = "policy.pth"  # the policy's state_dict
# The critic's own layers in an ActorCriticPolicy whose actor and critic share no layer (SB3's default for
# net_arch=[...]); zeroed, they deflate to nearly nothing: half of a policy's weights.
CRITIC_PREFIXES = ("mlp_extractor.value_net.", "value_net.")


def acting_policy(policy_zip: Path, out: Path) -> None:
    """Writes SB3's ``policy_zip`` to ``out`` as the policy that acts: the optimizer's state emptied (its param
    groups kept) and the critic's weights zeroed, every entry deflated. ``PPO.load`` reads it as before and its
    actions are bit for bit the trained policy's (the actor shares no layer with the critic); its value
    estimates are 0, so it cannot continue training, which no report or documented command does."""
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(policy_zip) as source, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as slim:
        for entry in source.infolist():
            data = source.read(entry)
            if entry.filename == OPTIMIZER_ENTRY:
                state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
                data = _saved({**state, "state": {}})
            elif entry.filename == POLICY_WEIGHTS_ENTRY:
                weights = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
                critic = {k: torch.zeros_like(v) for k, v in weights.items() if k.startswith(CRITIC_PREFIXES)}
                data = _saved({**weights, **critic})
            slim.writestr(zipfile.ZipInfo(entry.filename, entry.date_time), data, zipfile.ZIP_DEFLATED)
    tmp.replace(out)


def _saved(state: dict) -> bytes:
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()
