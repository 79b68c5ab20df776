"""``catmull-rom``: C1 and interpolating, local; a cubic Bezier per segment on the method's space.

Segment ``i`` from key ``P_i`` to ``P_{i+1}`` (``h_i`` seconds) has control points
``P_i, exp(P_i, h_i w_i / 3), exp(P_{i+1}, -h_i w'_{i+1} / 3), P_{i+1}`` and is evaluated by De
Casteljau with geodesics ``between(A, B, u)``: every level of the construction stays on the group,
so the curve keeps the method's invariances (world change, camera-frame change and inversion for
``lie``, reversal for all). ``w`` (leaving a key) and ``w'`` (arriving) are the Kochanek-Bartels
tangents from the velocities ``v = log(P_k, P_{k+1}) / h_k`` of the neighbouring chords::

    w  = (a h_k v_{k-1} + b h_{k-1} v_k) / (h_{k-1} + h_k)
    w' = (c h_k v_{k-1} + d h_{k-1} v_k) / (h_{k-1} + h_k)

with ``a = (1-T)(1+C)(1+B)``, ``b = (1-T)(1-C)(1-B)``, ``c = (1-T)(1-C)(1+B)``,
``d = (1-T)(1+C)(1-B)`` (tension, continuity, bias; all 0 is Catmull-Rom, and ``C != 0`` breaks C1
on purpose). An open end is natural: its inner control point is the geodesic midpoint of the key
and the next control point. With two keys the control points sit at thirds of the geodesic, so the
curve is that geodesic. A held key has zero tangents: the camera arrives, rests and leaves smoothly. With
``overshoot="none"`` the tangents are limited to each leg's hull (:mod:`camlie.curves.clamp`).
"""

from __future__ import annotations

import numpy as np

from camlie.curves import Curve, Shape, rescaled
from camlie.errors import InputError, option
from camlie.methods import Method
from camlie.methods.base import Jet
from camlie.timing import locate

CHUNK = 1 << 14
"""Samples evaluated together: De Casteljau's intermediate points for them fit in cache."""


def control_points(method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """The inner control points ``(c1, c2)`` of every segment, each ``(S, ...)``."""
    chords = method.tangents(points, up)
    h = np.diff(knots)
    segments = len(h)
    if shape.single_geodesic(len(points)):
        return method.exp(points[:1], chords / 3), method.exp(points[:1], 2 * chords / 3)
    v = chords / h[:, None]
    tension, cont, bias = shape.tension, shape.continuity, shape.bias
    a = (1 - tension) * (1 + cont) * (1 + bias)
    b = (1 - tension) * (1 - cont) * (1 - bias)
    c = (1 - tension) * (1 - cont) * (1 + bias)
    d = (1 - tension) * (1 + cont) * (1 - bias)
    # leaving[k]: tangent at the start of segment k; arriving[k]: at the end of segment k
    into = np.arange(segments) - 1  # the chord arriving at the start key of each segment
    if not shape.closed:
        into[0] = 0
    h_in, h_out, v_in, v_out = h[into], h, v[into], v
    leaving = (a * h_out[:, None] * v_in + b * h_in[:, None] * v_out) / (h_in + h_out)[:, None]
    arriving_next = (c * h_out[:, None] * v_in + d * h_in[:, None] * v_out) / (h_in + h_out)[:, None]
    arriving = np.roll(arriving_next, -1, axis=0)  # the tangent arriving at key k + 1
    still = shape.is_still(len(points))
    leaving[still[:-1]] = 0.0
    arriving[still[1:]] = 0.0
    if not shape.closed:  # the open ends have no neighbour: their natural control points come below
        leaving[0] = arriving[-1] = 0.0
    limited = shape.limited_keys(len(points))
    if limited is not None:
        from camlie.curves.clamp import clamped

        leaving, arriving = clamped(method, chords, h, leaving, arriving, shape.closed, limited)
    _check_legs(method, [h[:, None] * leaving / 3, h[:, None] * arriving / 3], len(points) - 1 if shape.closed else 0)
    c1 = method.exp(points[:-1], h[:, None] * leaving / 3)
    c2 = method.exp(points[1:], -h[:, None] * arriving / 3)
    if not shape.closed:
        if not still[0]:
            c1[0] = method.between(points[0], c2[0], np.array(0.5))
        if not still[-1]:
            c2[-1] = method.between(c1[-1], points[-1], np.array(0.5))
    return c1, c2


class CatmullRom(Curve):
    """De Casteljau on each segment: three geodesics along fixed control legs (fitted once), then
    two levels of geodesics between the moving points. For the rigid methods the construction is
    evaluated by :class:`~camlie.curves.casteljau.Construction` (quaternions, per-segment
    constants made here); ``linear`` and the jets use the methods' own geodesics."""

    def __init__(self, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> None:
        super().__init__(method, points, knots, up, shape)
        c1, c2 = control_points(method, points, knots, up, shape)
        self.starts = (points[:-1], c1, c2)
        self.legs = [method.log(x, y) for x, y in zip(self.starts, (c1, c2, points[1:]))]
        _check_legs(method, self.legs, len(points) - 1 if shape.closed else 0)
        self._construction = None
        if method.name in ("lie", "quaternion"):
            from camlie.curves.casteljau import Construction

            self._construction = Construction(self.starts, self.legs, screw=method.name == "lie")

    def __call__(self, taus: np.ndarray) -> np.ndarray:
        method = self.method
        segment, s = locate(self.knots, taus)
        if self._construction is not None:
            return self._construction(segment, s)
        out = np.empty((len(taus),) + self.points.shape[1:])
        for lo in range(0, len(taus), CHUNK):  # a chunk's intermediate points stay in cache
            part = slice(lo, lo + CHUNK)
            level = [method.geodesic(x, leg, s[part], segment[part]) for x, leg in zip(self.starts, self.legs)]
            while len(level) > 1:
                level = [method.between(x, y, s[part]) for x, y in zip(level[:-1], level[1:])]
            out[part] = level[0]
        return out

    def jet(self, taus: np.ndarray) -> Jet:
        """De Casteljau's construction carried with its derivatives: the control legs' geodesic
        jets, then two levels of :meth:`~camlie.methods.base.Method.between_jet`."""
        method = self.method
        segment, s = locate(self.knots, taus)
        level = [method.geodesic_jet(x, leg, s, segment) for x, leg in zip(self.starts, self.legs)]
        while len(level) > 1:
            level = [method.between_jet(x, y, s) for x, y in zip(level[:-1], level[1:])]
        h = np.diff(self.knots)[segment]
        return rescaled(level[0], 1 / h, np.zeros_like(h))


def _check_legs(method: Method, legs: list[np.ndarray], keys: int = 0) -> None:
    """A control leg (a tangent, before ``exp``; or a log between control points) turning half a
    turn or more has no shortest geodesic, and De Casteljau's would wrap round: the keys are too
    far apart for the speed their neighbours give."""
    if not method.rigid:
        return
    turns = np.stack([np.linalg.norm(leg[:, 3:], axis=-1) for leg in legs], -1)
    bad = np.flatnonzero(turns.max(axis=-1) > np.pi - 1e-6)
    if len(bad):
        k = int(bad[0])
        following = (k + 1) % keys if keys else k + 1  # a loop's closing leg ends at key 0
        raise InputError(
            f"between keyframes {k} and {following} the spline would turn 180 degrees or more in one step "
            "(the keys are far apart for the speed the neighbouring keys give); add a key in between, "
            f"or use {option('curve', 'piecewise')}")
