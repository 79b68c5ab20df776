"""Curves: how geodesics are strung through many keys.

``piecewise`` joins each pair of neighbouring keys by its geodesic (C0: continuous, with kinks at
the keys, the paper's Fig. 10). A curve takes a method, its points, the key times and the frame
times, and returns the points at the frame times; adding a curve means adding one module here.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from camlie.curves import piecewise
from camlie.errors import InputError
from camlie.methods import Method

Curve = Callable[[Method, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]

CURVES: dict[str, Curve] = {"piecewise": piecewise.evaluate}


def get_curve(name: str) -> Curve:
    """The curve called ``name``."""
    try:
        return CURVES[name]
    except KeyError:
        raise InputError(f"unknown curve {name!r}; choose one of {', '.join(CURVES)}") from None
