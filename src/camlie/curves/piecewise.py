"""``piecewise``: the geodesic of the method between each pair of neighbouring keys (C0)."""

from __future__ import annotations

import numpy as np

from camlie.curves import Shape
from camlie.methods import Method
from camlie.timing import locate


def evaluate(method: Method, points: np.ndarray, knots: np.ndarray, times: np.ndarray, up: np.ndarray, shape: Shape) -> np.ndarray:
    """On segment ``k``, ``geodesic(points[k], tangent[k], s)`` with ``s`` the fraction of its time.

    A leg into or out of a held key eases there, so the camera comes to rest and leaves it
    smoothly: ``s`` becomes ``s + s^2 - s^3`` (stopping at the end), ``2 s^2 - s^3`` (starting from
    rest) or ``3 s^2 - 2 s^3`` (both), each with speed 1 at the leg's other end, which stays a
    corner like every other key.
    """
    tangents = method.tangents(points, up)
    segment, s = locate(knots, times)
    still = shape.is_still(len(points))
    if still.any():
        starts, stops = still[:-1][segment], still[1:][segment]
        s = np.select([starts & stops, starts, stops], [s * s * (3 - 2 * s), s * s * (2 - s), s + s * s * (1 - s)], s)
    if len(tangents) == 1:
        return method.geodesic(points[:1], tangents, s)
    return method.geodesic(points[:-1], tangents, s, segment)
