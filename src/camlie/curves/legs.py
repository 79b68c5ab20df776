"""A curve whose marked legs are the method's geodesic between their keys (a key's ``interpolation:
linear``), the path's curve on the others; C0 where the two meet, as in Blender when a linear
segment follows a Bezier one."""

from __future__ import annotations

import numpy as np

from camlie.curves import Curve, Shape, fit_curve, get_curve
from camlie.curves.piecewise import Piecewise
from camlie.methods import Method
from camlie.methods.base import Jet
from camlie.timing import locate


class LinearLegs(Curve):
    """``smooth`` (the path's curve, fitted through every key as without linear legs) on the legs
    that ``shape.linear`` leaves, :class:`~camlie.curves.piecewise.Piecewise` on the ones it marks."""

    def __init__(self, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape,
                 smooth: type[Curve]) -> None:
        super().__init__(method, points, knots, up, shape)
        self.linear = shape.linear_legs(len(points) - 1)
        self.curves = (smooth(method, points, knots, up, shape), Piecewise(method, points, knots, up, shape))

    def _parts(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The indices of ``taus`` on smooth legs and on linear ones."""
        straight = self.linear[locate(self.knots, taus)[0]]
        return np.flatnonzero(~straight), np.flatnonzero(straight)

    def __call__(self, taus: np.ndarray) -> np.ndarray:
        taus = np.asarray(taus, dtype=float)
        parts = self._parts(taus)
        out = np.empty((len(taus),) + self.points.shape[1:])
        for curve, part in zip(self.curves, parts):
            if len(part):
                out[part] = curve(taus[part])
        return out

    def jet(self, taus: np.ndarray) -> Jet:
        taus = np.asarray(taus, dtype=float)
        jets = [(part, curve.jet(taus[part])) for curve, part in zip(self.curves, self._parts(taus)) if len(part)]
        point, rate, accel = (np.empty((len(taus),) + getattr(jets[0][1], name).shape[1:]) for name in ("point", "rate", "accel"))
        for part, jet in jets:
            point[part], rate[part], accel[part] = jet.point, jet.rate, jet.accel
        return Jet(point, rate, accel)


def fit_legs(name: str, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> Curve:
    """:func:`~camlie.curves.fit_curve`, with the legs that ``shape.linear`` marks the method's
    geodesic (a :class:`LinearLegs`) where there are any and the curve is not ``piecewise`` already."""
    curve = fit_curve(name, method, points, knots, up, shape)
    if isinstance(curve, Piecewise) or not shape.linear_legs(len(points) - 1).any():
        return curve
    return LinearLegs(method, points, knots, up, shape, get_curve(name))
