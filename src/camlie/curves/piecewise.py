"""``piecewise``: the geodesic of the method between each pair of neighbouring keys (C0)."""

from __future__ import annotations

import numpy as np

from camlie.methods import Method
from camlie.timing import locate


def evaluate(method: Method, points: np.ndarray, key_times: np.ndarray, times: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Points at ``times``: on segment ``k``, ``geodesic(points[k], tangent[k], s)`` with ``s`` the
    fraction of the segment's time span."""
    tangents = method.tangents(points, up)
    segment, s = locate(key_times, times)
    if len(tangents) == 1:
        return method.geodesic(points[:1], tangents, s)
    return method.geodesic(points[:-1], tangents, s, segment)
