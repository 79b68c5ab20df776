"""Scalar channels along the path (the lens's zoom, focus distance, f-stop, roll): one cubic Hermite
per leg through the keys' values at the pose's knots (motion time), fitted with the pose's curve.

A channel value ``y_k`` per key, a leg ``k`` from knot ``t_k`` to ``t_{k+1}`` (``h_k`` long, chord
slope ``d_k = (y_{k+1} - y_k) / h_k``), and slopes ``m`` leaving and arriving at each key
(docs/math.md section 10.2):

- ``piecewise``: ``m = d_k`` on both ends of leg ``k``: the straight line between the keys (C0);
  so too, whatever the curve, a leg whose first key's ``interpolation`` is ``linear``; 0 at a held
  end (``y0 + dy (s + s^2 - s^3)`` into a hold, as the pose eases there).
- ``catmull-rom``: the Kochanek-Bartels slopes of :mod:`camlie.curves.catmull_rom` with the same
  tension, continuity and bias (Catmull-Rom's ``(h_k d_{k-1} + h_{k-1} d_k) / (h_{k-1} + h_k)``
  by default), natural open ends (``m_0 = (3 d_0 - m_1) / 2``), zero at held keys: C1.
- ``c2``: the cubic spline, C2 at its keys (``m_{k-1} / h_{k-1} + 2 (1/h_{k-1} + 1/h_k) m_k +
  m_{k+1} / h_k = 3 (d_{k-1} / h_{k-1} + d_k / h_k)``; ends ``natural`` or ``chord``, cyclic for a
  loop), with ``m_k = 0`` fixed at held keys and at keys where the channel turns back
  (``d_{k-1} d_k <= 0``, a local extremum or a flat leg): C1 there, C2 at every other key.

Then the monotone pass (Fritsch-Carlson): a leg whose cubic is not monotone (its derivative
changes sign on the leg; a flat leg must stay flat) gets its end slopes clipped into
``0 <= m / d_k <= 3``, a region where a cubic Hermite is monotone. The region of monotone slopes
is closed under shrinking either slope towards 0, so clipping one leg keeps its neighbours
monotone, and every leg stays between its keys' values: no overshoot. A C1 curve keeps one slope
per key (clipped for both its legs), so it stays C1; ``c2`` fixes the clipped slopes and solves
again (until every leg is monotone), so it is C1 at the clipped keys and C2 at the others.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from camlie.curves import Shape
from camlie.keyframes import Keyframes
from camlie.timing import locate

MONOTONE_BOX = 3.0
"""Slopes ``0 <= m / d <= 3`` at both ends of a leg make its cubic Hermite monotone (Fritsch and
Carlson 1980: the square ``[0, 3]^2`` lies in the monotone region)."""


ROUNDING = 1e-12
"""A leg's derivative may dip this far below 0 (relative to its chord) and count as monotone: the
rounding of slopes clipped onto the box's corner ``(3, 3)``, where the minimum is exactly 0."""


class Channel:
    """Values ``(K, C)`` at ``knots`` (``K`` of them, or ``K + 1`` for a loop, whose last value is
    the first again), interpolated with ``curve`` and ``shape``; call it at motion times.

    Its continuity class at the keys is its curve's, but ``c2`` columns are C1 only at the keys in
    ``c1_keys`` ``(K, C)``: held keys, keys where the column turns back, and clipped keys."""

    def __init__(self, values: np.ndarray, knots: np.ndarray, curve: str, shape: Shape) -> None:
        y = np.asarray(values, dtype=float).reshape(len(values), -1)
        if shape.closed:
            y = np.vstack([y, y[:1]])
        self.knots, self.values = knots, y
        h = np.diff(knots)
        chord = np.diff(y, axis=0) / h[:, None]
        n = len(y)
        still = shape.is_still(n)
        self.c1_keys = np.zeros(y.shape, dtype=bool)
        if curve == "piecewise" or shape.single_geodesic(n):
            self.leaving, self.arriving = chord.copy(), chord.copy()
        elif curve == "c2":
            columns = [_monotone_c2(y[:, c], h, chord[:, c], still, shape) for c in range(y.shape[1])]
            slopes = np.column_stack([slope for slope, _ in columns])
            self.c1_keys = np.column_stack([fixed for _, fixed in columns])
            self.leaving, self.arriving = slopes[:-1].copy(), slopes[1:].copy()
        else:
            self.leaving, self.arriving = _kochanek_bartels(chord, h, still, shape)
            self.c1_keys = _monotone(self.leaving, self.arriving, chord, shared=shape.continuity == 0, closed=shape.closed)
        linear = shape.linear_legs(len(h))  # a linear leg: the straight line between its keys' values,
        self.leaving[linear], self.arriving[linear] = chord[linear], chord[linear]
        self.leaving[linear & still[:-1]] = 0.0  # easing at a resting key, as the pose's geodesic does there
        self.arriving[linear & still[1:]] = 0.0

    @property
    def flat_legs(self) -> np.ndarray:
        """Per leg: whether the channel rests there (the same value at both ends, slopes 0)."""
        return np.all((self.values[1:] == self.values[:-1]) & (self.leaving == 0) & (self.arriving == 0), axis=1)

    @cached_property
    def _powers(self) -> np.ndarray:
        """Per leg ``(legs, 4, C)``: the cubic in ``s`` as ``y0 + s (c1 + s (c2 + s c3))``, from the
        Hermite form (``c1 = h m0``, ``c2 = 3 dy - 2 h m0 - h m1``, ``c3 = h m0 + h m1 - 2 dy``)."""
        h = np.diff(self.knots)[:, None]
        y0, dy, m0, m1 = self.values[:-1], np.diff(self.values, axis=0), self.leaving * h, self.arriving * h
        return np.stack([y0, m0, 3 * dy - 2 * m0 - m1, m0 + m1 - 2 * dy], axis=1)

    def __call__(self, taus: np.ndarray, order: int = 0) -> np.ndarray:
        """The values ``(N, C)`` at motion times ``taus`` (clamped to the knots), or their ``order``-th
        derivative (1 or 2) in motion time. Exactly ``y_k`` at ``s = 0`` and on a flat leg."""
        k, s = locate(self.knots, np.asarray(taus, dtype=float))
        y0, c1, c2, c3 = np.moveaxis(self._powers[k], 1, 0)
        s = s[:, None]
        if order == 0:
            return y0 + s * (c1 + s * (c2 + s * c3))
        h = (self.knots[k + 1] - self.knots[k])[:, None]
        if order == 1:
            return (c1 + s * (2 * c2 + 3 * s * c3)) / h
        if order == 2:
            return (2 * c2 + 6 * s * c3) / (h * h)
        raise ValueError(f"order must be 0, 1 or 2, not {order!r}")


def _kochanek_bartels(chord: np.ndarray, h: np.ndarray, still: np.ndarray, shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """The slopes leaving and arriving at each leg's ends, as :func:`camlie.curves.catmull_rom.control_points`
    makes the pose's tangents (the same weights, holds and natural ends)."""
    legs = len(h)
    tension, cont, bias = shape.tension, shape.continuity, shape.bias
    a = (1 - tension) * (1 + cont) * (1 + bias)
    b = (1 - tension) * (1 - cont) * (1 - bias)
    c = (1 - tension) * (1 - cont) * (1 + bias)
    d = (1 - tension) * (1 + cont) * (1 - bias)
    into = np.arange(legs) - 1
    if not shape.closed:
        into[0] = 0
    h_in, h_out = h[into][:, None], h[:, None]
    v_in, v_out = chord[into], chord
    leaving = (a * h_out * v_in + b * h_in * v_out) / (h_in + h_out)
    arriving = np.roll((c * h_out * v_in + d * h_in * v_out) / (h_in + h_out), -1, axis=0)
    leaving[still[:-1]] = 0.0
    arriving[still[1:]] = 0.0
    if not shape.closed:
        if not still[0]:
            leaving[0] = (3 * chord[0] - arriving[0]) / 2
        if not still[-1]:
            arriving[-1] = (3 * chord[-1] - leaving[-1]) / 2
    return leaving, arriving


def _turning(chord: np.ndarray, closed: bool) -> np.ndarray:
    """Per key ``(K, C)``: true where the channel turns back or rests (``d_{k-1} d_k <= 0``); open
    ends never (they have one leg)."""
    before = np.vstack([chord[-1:] if closed else chord[:1], chord])
    after = np.vstack([chord, chord[:1] if closed else chord[-1:]])
    turning = before * after <= 0
    if not closed:
        turning[0], turning[-1] = chord[0] == 0, chord[-1] == 0
    return turning


def _monotone_c2(y: np.ndarray, h: np.ndarray, chord: np.ndarray, still: np.ndarray, shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """One column's ``c2`` slopes at the keys and the keys where it is only C1 (a fixed slope): 0 at
    held and turning keys; then, while a leg is not monotone, its clipped slopes are fixed too and
    the rest solved again, so that C2 is lost only at the clipped keys themselves."""
    closed = shape.closed
    count = len(y) - 1 if closed else len(y)  # the unknowns: a loop's last key is its first
    fixed = (_turning(chord[:, None], closed)[:, 0] | still)[:count]
    values = np.zeros(count)
    for _ in range(count + 1):
        slopes = _c2_solve(h, chord, fixed, values, shape)
        leaving, arriving = slopes[:-1, None].copy(), slopes[1:, None].copy()
        if not _monotone(leaving, arriving, chord[:, None], shared=True, closed=closed).any():
            break
        clipped = np.append(leaving[:, 0], arriving[-1, 0])[:count]
        moved = clipped != slopes[:count]
        fixed, values = fixed | moved, np.where(moved, clipped, values)
    else:  # pragma: no cover - each round fixes a key more; the clipped slopes, not solved again
        slopes = np.append(leaving[:, 0], arriving[-1, 0])
    c1 = np.append(fixed, fixed[:1]) if closed else fixed.copy()
    if not closed:
        c1[0] = c1[-1] = False  # an open end has one leg: nothing to be continuous with
    return slopes, c1


def _c2_solve(h: np.ndarray, chord: np.ndarray, fixed: np.ndarray, values: np.ndarray, shape: Shape) -> np.ndarray:
    """The slopes of the cubic spline that is C2 at every key but the ``fixed`` ones, whose slopes
    are ``values`` (one banded solve, cyclic for a loop; ends ``natural`` or ``chord``)."""
    from camlie.curves.banded import BlockTridiagonal

    closed = shape.closed
    n = len(fixed)
    hi = 1.0 / h
    k = np.arange(n)
    prev, nxt = (k - 1) % len(h), k % len(h)
    lower, upper = hi[prev].copy(), hi[nxt].copy()
    diag = 2 * (hi[prev] + hi[nxt])
    rhs = 3 * (chord[prev] * hi[prev] + chord[nxt] * hi[nxt])
    fixed, values = fixed.copy(), values.copy()
    if not closed:
        lower[0] = upper[-1] = 0.0
        if shape.ends == "chord":
            for end in (0, -1):
                if not fixed[end]:
                    fixed[end], values[end] = True, chord[end]
        else:  # natural: no second derivative at the ends
            diag[0], upper[0], rhs[0] = 2 * hi[0], hi[0], 3 * chord[0] * hi[0]
            diag[-1], lower[-1], rhs[-1] = 2 * hi[-1], hi[-1], 3 * chord[-1] * hi[-1]
    lower[fixed], upper[fixed], diag[fixed], rhs[fixed] = 0.0, 0.0, 1.0, values[fixed]
    block = lambda a: a[:, None, None]  # noqa: E731
    slopes = BlockTridiagonal(block(lower), block(diag), block(upper), cyclic=closed).solve(rhs[:, None])[:, 0]
    return np.append(slopes, slopes[:1]) if closed else slopes


def _monotone(leaving: np.ndarray, arriving: np.ndarray, chord: np.ndarray, shared: bool, closed: bool) -> np.ndarray:
    """Clip, in place, the end slopes of the legs that are not monotone into ``[0, 3] d``; with
    ``shared`` slopes (C1) a key's one slope is clipped for both its legs. The keys clipped ``(K, C)``."""
    keys = len(chord) + 1
    clipped = np.zeros((keys,) + chord.shape[1:], dtype=bool)
    for _ in range(3):  # one pass suffices (see the module docstring); the loop checks it
        bad = ~_monotone_legs(leaving, arriving, chord)
        if not bad.any():
            return clipped
        lo_leg = np.where(bad, np.minimum(0.0, MONOTONE_BOX * chord), -np.inf)
        hi_leg = np.where(bad, np.maximum(0.0, MONOTONE_BOX * chord), np.inf)
        if shared:  # a key's bounds: both its legs'
            lo = np.full((keys,) + chord.shape[1:], -np.inf)
            hi = np.full_like(lo, np.inf)
            lo[:-1], hi[:-1] = lo_leg, hi_leg
            lo[1:], hi[1:] = np.maximum(lo[1:], lo_leg), np.minimum(hi[1:], hi_leg)
            if closed:
                lo[0] = lo[-1] = np.maximum(lo[0], lo[-1])
                hi[0] = hi[-1] = np.minimum(hi[0], hi[-1])
            leaving[:] = np.clip(leaving, lo[:-1], hi[:-1])
            arriving[:] = np.clip(arriving, lo[1:], hi[1:])
        else:
            leaving[:] = np.clip(leaving, lo_leg, hi_leg)
            arriving[:] = np.clip(arriving, lo_leg, hi_leg)
        clipped[:-1] |= bad
        clipped[1:] |= bad
    raise AssertionError("the monotone pass did not settle")  # pragma: no cover


def _monotone_legs(leaving: np.ndarray, arriving: np.ndarray, chord: np.ndarray) -> np.ndarray:
    """Whether each leg's cubic Hermite is monotone ``(legs, C)``: with ``a = m_0 / d``, ``b = m_1 / d``
    its derivative is ``d (3 (a + b - 2) s^2 + (6 - 4a - 2b) s + a)``, non-negative on [0, 1] when
    ``a, b >= 0`` and the parabola's minimum inside the leg (if any) is too; a flat leg when both slopes are 0."""
    flat = chord == 0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        a, b = leaving / chord, arriving / chord
        qa, qb = 3 * (a + b - 2), 6 - 4 * a - 2 * b
        vertex = -qb / (2 * qa)
        inside = (qa > 0) & (vertex > 0) & (vertex < 1)
        ok = (a >= 0) & (b >= 0) & ~(inside & (a - qb * qb / (4 * qa) < -ROUNDING))
    return np.where(flat, (leaving == 0) & (arriving == 0), ok)


LOG_CHANNELS = ("focus_distance", "fstop")
"""Channels interpolated as their logarithm (positive, and geometric: equal ratios in equal times):
the lens's zoom is ``log tan(fov / 2)`` already (:mod:`camlie.lens`); ``roll`` is interpolated as it is."""


class KeyChannels:
    """The keys' lens, focus, f-stop and roll fitted along the path's knots with its curve.

    The lens (any of ``fov``, ``focal_length``, ``hfov``) as ``zoom = log tan(fov / 2)`` for the
    render ``aspect`` (:mod:`camlie.lens`); ``focus_distance`` and ``fstop`` as logarithms; ``roll``
    in degrees. :meth:`values` gives each frame's ``fov`` (whenever there is a lens),
    ``focal_length`` (when the keys gave one), ``focus_distance``, ``fstop`` and ``roll``, each the
    key's own value exactly where a frame is at a key; :meth:`rates` their time derivatives."""

    def __init__(self, keys: Keyframes, knots: np.ndarray, curve: str, shape: Shape, aspect: float) -> None:
        from camlie import lens

        self.aspect = aspect
        self.sensor = keys.sensor or lens.DEFAULT_SENSOR
        self.lens_kind = keys.lens_kind
        given: dict[str, np.ndarray] = {}
        if self.lens_kind is not None:
            given["zoom"] = lens.zoom_of(self.lens_kind, getattr(keys, self.lens_kind), aspect, self.sensor[0])
        for name in ("focus_distance", "fstop", "roll"):
            value = getattr(keys, name)
            if value is not None:
                given[name] = np.log(value) if name in LOG_CHANNELS else np.asarray(value, dtype=float)
        self.columns = tuple(given)
        """The names of the channel's columns: ``zoom`` (the lens), ``focus_distance``, ``fstop``, ``roll``."""
        self.curve = Channel(np.column_stack(list(given.values())), knots, curve, shape)
        self._keys, self._count = keys, len(keys)

    def column(self, name: str, taus: np.ndarray, order: int = 0) -> np.ndarray:
        """Column ``name`` (in its interpolated units: degrees for ``roll``) or its ``order``-th
        derivative in motion time, at ``taus``."""
        return self.curve(taus, order)[:, self.columns.index(name)]

    def lens(self, zoom: np.ndarray) -> dict[str, np.ndarray]:
        """The per-frame lens columns of ``zoom = log tan(fov / 2)``: ``fov``, and ``focal_length``
        when the keys gave one."""
        from camlie import lens

        out = {"fov": lens.fov_of_zoom(zoom)}
        if self.lens_kind == "focal_length":
            out["focal_length"] = lens.focal_length_of_zoom(zoom, self.aspect, self.sensor[0])
        return out

    def values(self, taus: np.ndarray, at_key: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Each channel at motion times ``taus``; ``at_key`` ``(N,)`` the key index of frames at a key
        (``-1`` elsewhere), which take the key's own value."""

        out: dict[str, np.ndarray] = {}
        keys = self._keys
        if at_key is not None:  # a frame on a leg where every channel rests has its start key's values
            leg = locate(self.curve.knots, taus)[0]
            at_key = np.where((at_key < 0) & self.curve.flat_legs[leg], leg, at_key)
        on = None if at_key is None else at_key >= 0
        values = self.curve(taus)
        for name, value in zip(self.columns, values.T):
            if name == "zoom":
                out.update(self.lens(value))
                if on is not None and at_key is not None and self.lens_kind in out:  # the key's own lens, exactly
                    out[self.lens_kind][on] = getattr(keys, self.lens_kind)[at_key[on] % self._count]
                continue
            value = np.exp(value) if name in LOG_CHANNELS else value.copy()
            if on is not None:
                assert at_key is not None  # given with on
                value[on] = getattr(keys, name)[at_key[on] % self._count]
            out[name] = value
        return out

    def lens_rates(self, zoom: np.ndarray, d1: np.ndarray, d2: np.ndarray, order: int) -> dict[str, np.ndarray]:
        """The lens columns' ``order``-th time derivative from ``zoom`` and its time derivatives
        ``d1``, ``d2`` (see :meth:`rates`)."""
        out = {"fov": np.degrees((d1, d2 - d1 * d1 * np.tanh(zoom))[order - 1] / np.cosh(zoom))}
        if self.lens_kind == "focal_length":
            from camlie import lens

            f = lens.focal_length_of_zoom(zoom, self.aspect, self.sensor[0])
            out["focal_length"] = -f * d1 if order == 1 else f * (d1 * d1 - d2)
        return out

    def rates(self, taus: np.ndarray, rate: np.ndarray, accel: np.ndarray, order: int) -> dict[str, np.ndarray]:
        """The channels' ``order``-th time derivative (1 or 2) at motion times ``taus``, with
        ``d tau/dt = rate`` and ``d2 tau/dt2 = accel``: the chain rule through the clock, then
        through the logarithms (``x = e^u``: ``x' = x u'``, ``x'' = x (u'' + u'^2)``) and the zoom
        (``fov = 2 atan(e^z)``: ``fov' = z' / cosh z``, ``fov'' = (z'' - z'^2 tanh z) / cosh z``,
        in degrees; ``f = c e^-z``: ``f' = -f z'``, ``f'' = f (z'^2 - z'')``)."""
        out: dict[str, np.ndarray] = {}
        jets = [self.curve(taus, k).T for k in (0, 1, 2)]
        for name, u, du, ddu in zip(self.columns, *jets):
            d1 = du * rate
            d2 = ddu * rate**2 + du * accel
            if name == "zoom":
                out.update(self.lens_rates(u, d1, d2, order))
            elif name in LOG_CHANNELS:
                x = np.exp(u)
                out[name] = x * d1 if order == 1 else x * (d2 + d1 * d1)
            else:
                out[name] = d1 if order == 1 else d2
        return out
