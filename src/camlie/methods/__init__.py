"""Interpolation methods: how to move between two keyframes.

A method names a space and its shortest paths (geodesics):

- ``lie``: SE(3), the paper's screw motion ``P0 exp(s log(P0^-1 P1))``;
- ``quaternion``: SO(3) x R^3, orientation slerped, camera centre lerped;
- ``linear``: the paper's baseline, element-wise lerp of the world-to-camera matrices (not rigid).

A curve (:mod:`camlie.curves`) strings geodesics through many keys. Adding a method means adding
one module here with a :class:`~camlie.methods.base.Method` subclass and one line in ``METHODS``.
"""

from __future__ import annotations

from camlie.errors import InputError
from camlie.methods.base import Method
from camlie.methods.lie import Lie
from camlie.methods.linear import Linear
from camlie.methods.quaternion import Quaternion

METHODS: dict[str, type[Method]] = {"lie": Lie, "quaternion": Quaternion, "linear": Linear}


def get_method(name: str) -> Method:
    """The method called ``name``."""
    try:
        return METHODS[name]()
    except KeyError:
        raise InputError(f"unknown method {name!r}; choose one of {', '.join(METHODS)}") from None


__all__ = ["METHODS", "Method", "get_method"]
