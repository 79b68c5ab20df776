"""``piecewise``: the geodesic of the method between each pair of neighbouring keys (C0)."""

from __future__ import annotations

import numpy as np

from camlie.curves import Curve, Shape
from camlie.methods import Method
from camlie.timing import locate


class Piecewise(Curve):
    """On segment ``k``, ``geodesic(points[k], tangent[k], s)`` with ``s`` the fraction of its time.

    A leg into or out of a held key eases there, so the camera comes to rest and leaves it
    smoothly: ``s`` becomes ``s + s^2 - s^3`` (stopping at the end), ``2 s^2 - s^3`` (starting from
    rest) or ``3 s^2 - 2 s^3`` (both), each with speed 1 at the leg's other end, which stays a
    corner like every other key.
    """

    def __init__(self, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> None:
        super().__init__(method, points, knots, up, shape)
        self.tangents = method.tangents(points, up)

    def __call__(self, taus: np.ndarray) -> np.ndarray:
        segment, s = locate(self.knots, taus)
        still = self.shape.is_still(len(self.points))
        if still.any():
            starts, stops = still[:-1][segment], still[1:][segment]
            s = np.select([starts & stops, starts, stops], [s * s * (3 - 2 * s), s * s * (2 - s), s + s * s * (1 - s)], s)
        if len(self.tangents) == 1:
            return self.method.geodesic(self.points[:1], self.tangents, s)
        return self.method.geodesic(self.points[:-1], self.tangents, s, segment)
