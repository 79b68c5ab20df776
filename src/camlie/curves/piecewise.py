"""``piecewise``: the geodesic of the method between each pair of neighbouring keys (C0)."""

from __future__ import annotations

import numpy as np

from camlie.curves import Curve, Shape, rescaled
from camlie.methods import Method
from camlie.methods.base import Jet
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
        return self.method.geodesic(self.points[:-1], self.tangents, self._eased(segment, s)[0], segment)

    def jet(self, taus: np.ndarray) -> Jet:
        segment, s = locate(self.knots, taus)
        eased, rate, accel = self._eased(segment, s)
        h = np.diff(self.knots)[segment]
        return rescaled(self.method.geodesic_jet(self.points[:-1], self.tangents, eased, segment), rate / h, accel / h**2)

    def _eased(self, segment: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The legs' parameter, eased at held keys, with its first two derivatives in ``s``."""
        still = self.shape.is_still(len(self.points))
        one, zero = np.ones_like(s), np.zeros_like(s)
        if not still.any():
            return s, one, zero
        starts, stops = still[:-1][segment], still[1:][segment]
        cases = [starts & stops, starts, stops]
        return (np.select(cases, [s * s * (3 - 2 * s), s * s * (2 - s), s + s * s * (1 - s)], s),
                np.select(cases, [6 * s * (1 - s), s * (4 - 3 * s), 1 + s * (2 - 3 * s)], one),
                np.select(cases, [6 - 12 * s, 4 - 6 * s, 2 - 6 * s], zero))
