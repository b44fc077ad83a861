"""Method registry: keys are the names of the Hydra ``method`` group (``conf/method/<name>.yaml``)."""

from irlbench.algos.base import Method, MethodContext
from irlbench.algos.oracle import Oracle
from irlbench.algos.texb import TexbIRL

METHODS: dict[str, type[Method]] = {
    "texb": TexbIRL,
    "oracle": Oracle,
}

__all__ = ["METHODS", "Method", "MethodContext"]
