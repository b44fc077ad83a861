"""Method registry: keys are the names of the Hydra ``method`` group (``conf/method/<name>.yaml``)."""

from irlbench.algos.base import Method, MethodContext
from irlbench.algos.exbal import ExbalIRL
from irlbench.algos.gail import Gail
from irlbench.algos.oracle import Oracle
from irlbench.algos.texb import TexbIRL
from irlbench.algos.twcirl import TwCirl

METHODS: dict[str, type[Method]] = {
    "gail": Gail,
    "texb": TexbIRL,
    "oracle": Oracle,
    "exbal": ExbalIRL,
    "twcirl": TwCirl,
}

__all__ = ["METHODS", "Method", "MethodContext"]
