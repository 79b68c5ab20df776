"""``piecewise``: the geodesic of the method between each pair of neighbouring keys (C0)."""

from __future__ import annotations

import numpy as np

from camlie.curves import Shape
from camlie.methods import Method
from camlie.timing import locate


def evaluate(method: Method, points: np.ndarray, knots: np.ndarray, times: np.ndarray, up: np.ndarray, shape: Shape) -> np.ndarray:
    """On segment ``k``, ``geodesic(points[k], tangent[k], s)`` with ``s`` the fraction of its time.

    Holds and loops need nothing more: a held key is a corner like any other.
    """
    tangents = method.tangents(points, up)
    segment, s = locate(knots, times)
    if len(tangents) == 1:
        return method.geodesic(points[:1], tangents, s)
    return method.geodesic(points[:-1], tangents, s, segment)
