"""In-process composition of the real Hydra config, for tests that need a RunConfig."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir

from irlbench.config import RunConfig, to_run_config
from irlbench.run import config_dir

# Methods whose reward updates every 4096 env steps by default: update every rollout within smoke budgets.
SMOKE_OVERRIDES = {name: ["method.update_every=1024"] for name in ("texb", "exbal", "twcirl")}


def compose_run(*overrides: str) -> RunConfig:
    with initialize_config_dir(config_dir=config_dir(), version_base="1.3"):
        cfg = compose("config", overrides=["experiment=smoke", "progress_bar=false", *overrides])
    return to_run_config(cfg)


def standalone_reward(folder: Path, obs_dim: int = 3) -> Path:
    """A reward.pt with no job beside it (no summary.json): a source for the transfer method."""
    from irlbench.rewards import RewardModel, export_torchscript

    folder.mkdir(parents=True, exist_ok=True)
    return export_torchscript(RewardModel(obs_dim, hidden_size=8, n_hidden=1), obs_dim, folder / "reward.pt")


def method_overrides(name: str, folder: Path) -> list[str]:
    """What a method needs on top of ``method=<name>`` to compose: transfer needs a reward to load."""
    return [f"method.reward={standalone_reward(folder / 'transfer_source')}"] if name == "transfer" else []


def label_variant(label: str):
    """The ``Variant`` a hand-written label in a test stands for (``texb[tuned/pendulum, alpha=0.2]``,
    ``transfer[texb][env.kwargs.m=1.2]``, ``gail (protocol 2)``): tables take typed variants, tests write labels."""
    from irlbench.report.variant import ENV_OPTION_PREFIX, Variant

    head, _, protocol = label.partition(" (protocol ")
    source, method, options = None, head.split("[", 1)[0], ""
    if method == "transfer" and head.startswith("transfer["):
        depth = 0
        for end, char in enumerate(head):
            depth += {"[": 1, "]": -1}.get(char, 0)
            if char == "]" and depth == 0:
                break
        source, options = label_variant(head[len("transfer[") : end]), head[end + 1 :]
    elif "[" in head:
        options = head[len(method) :]
    shown = options[1:-1].split(", ") if options else []
    pairs = [tuple(o.split("=", 1)) for o in shown if "=" in o]
    return Variant(
        method,
        config_option=next((o for o in shown if "=" not in o), None),
        settings=tuple(sorted(p for p in pairs if not p[0].startswith(ENV_OPTION_PREFIX))),
        env_options=tuple(sorted(p for p in pairs if p[0].startswith(ENV_OPTION_PREFIX))),
        source=source,
        protocol=int(protocol.rstrip(")")) if protocol else None,
    )


def with_variants(jobs):
    """Rows of a hand-written jobs table with their ``variant`` column (``label_variant`` of each label)."""
    return jobs.assign(variant=[label_variant(label) for label in jobs["method"]])
