"""The methods, one module each, behind ``irlbench.algos.base.Method``; ``irlbench.registry`` lists them."""

from irlbench.algos.base import Method, MethodContext

__all__ = ["Method", "MethodContext"]
