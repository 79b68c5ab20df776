"""``catmull-rom``'s De Casteljau construction for the rigid methods, evaluated in quaternion form.

The curve is defined by :class:`~camlie.curves.catmull_rom.CatmullRom` (three geodesics along the
fitted control legs, then two levels of ``between``); this module evaluates the same construction
with a rotation as a unit quaternion ``(v, w)`` and a pose as ``(v, w, t)``, structure of arrays
(``(3, n)`` vectors, ``(n,)`` scalars), with everything that does not depend on the frame made
once per segment. With ``L_j`` the legs from control point ``c_j`` to ``c_{j+1}`` and
``E_j(u) = Exp(u L_j)``, ``c_{j+1} = c_j E_j(1)``, so the relative poses De Casteljau takes logs of
need no inverse::

    A_j = c_j E_j(s),  X_j = A_j^-1 A_{j+1} = E_j(1 - s) E_{j+1}(s)        (j = 0, 1)
    B_j = A_j X_j^s,   Y = B_0^-1 B_1 = X_0^(1-s) X_1^s,   P = A_0 X_0^s Y^s

``X^u = Exp(u Log X)`` (the geodesic ``between`` takes, angle in ``[0, pi]``) comes without the
log: for ``X = (v, w, t)`` with ``w >= 0``, ``alpha = atan2(|v|, w)`` (half the angle), its
rotation is ``(sin(u alpha) v / |v|, cos(u alpha))`` and, ``V(u phi) u V(phi)^-1 t`` being
``u`` along the axis and ``(e^(i u theta) - 1)/(e^(i theta) - 1) = e^(i (u-1) alpha) sin(u alpha) /
sin(alpha)`` across it, its translation is::

    u t + g1 v x t - g2 v x (v x t),   r = sin(u alpha)/|v|,
    g1 = r sin((u-1) alpha)/|v|,  g2 = (r cos((u-1) alpha) - u)/|v|^2

(each coefficient's cancellation at small angles is matched by its vector's size, so the error
stays at the rounding of ``t``). ``quaternion`` uses the same rotations and lerps the centres
(De Casteljau on ``R^3``). Every operation is elementwise, one frame at a time (no reduction, no
matrix product), so a frame's bits do not depend on the frames evaluated with it.
"""

from __future__ import annotations

import numpy as np

from camlie import soa

CHUNK = 1 << 13
"""Frames evaluated together: the construction's temporaries for them stay in cache."""
RUN = 512
"""A segment with at least this many frames in a row uses its constants as scalars, not gathered."""
LEG = {"axis": slice(0, 3), "half": slice(3, 4), "sinh": slice(4, 5), "cosh": slice(5, 6),
       "rho": slice(6, 9), "w1": slice(9, 12), "w2": slice(12, 15)}
"""Rows of a control leg's constants: its unit axis, half angle and its sine and cosine; for
``lie``, the translation ``rho`` and ``phi x rho / theta^2``, ``phi x (phi x rho) / theta^3``."""


class _Power:
    """A pose ``X`` prepared for its powers ``X^u``: the sign making ``w >= 0``, ``|v|``, the half
    angle ``alpha`` and (with a translation) ``v x t``, ``v x (v x t)``."""

    def __init__(self, x: tuple) -> None:
        v, w, t = x
        sign = np.copysign(1.0, w)
        self.v, self.w, self.t = v * sign, np.abs(w), t
        self.norm = np.sqrt(soa.dot(self.v, self.v))
        self.alpha = np.arctan2(self.norm, self.w)
        self.inv = (self.norm > soa.TINY) / np.maximum(self.norm, soa.TINY)
        if t is not None:
            self.vt = soa.cross(self.v, t)
            self.vvt = soa.cross(self.v, self.vt)

    def at(self, u: np.ndarray, sin: np.ndarray, cos: np.ndarray, part: slice = slice(None)) -> tuple:
        """``X^u`` (of the batch's ``part``) from ``sin(u alpha)``, ``cos(u alpha)``."""
        inv, v = self.inv[part], self.v[part]
        r = sin * inv
        if self.t is None:
            return r * v, cos, None
        w, norm = self.w[part], self.norm[part]
        late = sin * w - cos * norm  # sin((u - 1) alpha)
        back = cos * w + sin * norm  # cos((u - 1) alpha)
        g1 = r * late * inv
        g2 = (r * back - u) * (inv * inv)
        return r * v, cos, u * self.t[part] + g1 * self.vt[part] - g2 * self.vvt[part]

    def power(self, u: np.ndarray) -> tuple:
        angle = u * self.alpha
        return self.at(u, np.sin(angle), np.cos(angle))


class Construction:
    """The per-segment constants of De Casteljau's construction on ``lie`` (``screw``) or
    ``quaternion`` control points, and its evaluation at ``(segment, s)``.

    ``starts``: the control points ``c_0, c_1, c_2`` of every segment ``(S, 4, 4)`` and ``legs``
    the tangents between them ``(S, 6)``, as :class:`~camlie.curves.catmull_rom.CatmullRom` fits
    them (``(rho, phi)`` twists for ``lie``, ``(dC, phi)`` for ``quaternion``).
    """

    def __init__(self, starts: tuple[np.ndarray, ...], legs: list[np.ndarray], screw: bool) -> None:
        self.screw = screw
        rows: list[np.ndarray] = []
        for leg in legs:
            phi = leg[:, 3:]
            theta = np.linalg.norm(phi, axis=-1)
            big = theta > soa.TINY
            inv = np.where(big, 1.0, 0.0) / np.where(big, theta, 1.0)
            half = 0.5 * theta
            rows += [(inv[:, None] * phi).T, half[None], np.sin(half)[None], np.cos(half)[None]]
            if screw:
                rho = leg[:, :3]
                phi_rho = np.cross(phi, rho)
                rows += [rho.T, (phi_rho * (inv * inv)[:, None]).T, (np.cross(phi, phi_rho) * (inv * inv * inv)[:, None]).T]
        self.leg_rows = sum(len(r) for r in rows) // 3
        rows += list(soa.from_matrices(starts[0]))
        if not screw:
            rows += [x[:, :3, 3].T for x in starts[1:]] + [leg[:, :3].T for leg in legs]
        self.table = np.ascontiguousarray(np.vstack(rows))

    def __call__(self, segment: np.ndarray, s: np.ndarray) -> np.ndarray:
        """The poses ``(N, 4, 4)`` at local parameters ``s`` of segments ``segment``: a run of
        frames on one segment with its constants as scalars, short runs together with their
        constants gathered, at most :data:`CHUNK` frames at a time."""
        n = len(s)
        out = np.empty((n, 4, 4))
        out[:, 3, :] = (0.0, 0.0, 0.0, 1.0)
        ends = np.append(np.flatnonzero(np.diff(segment)) + 1, n)  # where each run ends
        lo = 0
        while lo < n:
            end = int(ends[np.searchsorted(ends, lo, side="right")])
            if end - lo >= RUN:
                hi = min(end, lo + CHUNK)
                k = int(segment[lo])
                self._evaluate(self.table[:, k : k + 1], s[lo:hi], out[lo:hi])
            else:
                hi = min(lo + CHUNK, n)
                self._evaluate(self.table[:, segment[lo:hi]], s[lo:hi], out[lo:hi])
            lo = hi
        return out

    def _legs(self, c: np.ndarray, u: np.ndarray, sin: np.ndarray, cos: np.ndarray) -> tuple:
        """``E_j(u)`` for the legs ``c`` (a batch) from ``sin(u theta_j / 2)``, ``cos(u theta_j / 2)``."""
        v = sin * c[:, LEG["axis"]]
        if not self.screw:
            return v, cos, None
        sin2 = sin + sin
        t = u * c[:, LEG["rho"]] + (sin2 * sin) * c[:, LEG["w1"]] + (2.0 * u * c[:, LEG["half"]] - sin2 * cos) * c[:, LEG["w2"]]
        return v, cos, t

    def _evaluate(self, c: np.ndarray, s: np.ndarray, out: np.ndarray) -> None:
        s = s[None]
        late = 1.0 - s
        rows = 3 * self.leg_rows
        legs = c[:rows].reshape(3, self.leg_rows, -1)
        angle = s * legs[:, LEG["half"]]
        sin, cos = np.sin(angle), np.cos(angle)
        e = self._legs(legs, s, sin, cos)
        sh, ch = legs[:2, LEG["sinh"]], legs[:2, LEG["cosh"]]  # E_j(1 - s): sin, cos of half_j - s half_j
        f = self._legs(legs[:2], late, sh * cos[:2] - ch * sin[:2], ch * cos[:2] + sh * sin[:2])
        x = _Power(soa.compose(f, tuple(None if p is None else p[1:] for p in e)))
        angle = s * x.alpha
        sin, cos = np.sin(angle), np.cos(angle)
        xs = x.at(s, sin, cos)
        first = slice(0, 1)
        x0late = x.at(late, x.norm[first] * cos[first] - x.w[first] * sin[first],
                      x.w[first] * cos[first] + x.norm[first] * sin[first], first)
        y = _Power(soa.compose(x0late, tuple(None if p is None else p[1] for p in xs)))
        local = soa.compose(soa.compose(tuple(None if p is None else p[0] for p in e),
                                        tuple(None if p is None else p[0] for p in xs)), y.power(s))
        start = c[rows : rows + 3], c[rows + 3 : rows + 4], c[rows + 4 : rows + 7]
        v, w, t = soa.compose(start if self.screw else (start[0], start[1], None), local)
        v, w = v.reshape(3, -1), w.reshape(1, -1)
        soa.write_matrices(v, w, None if t is None else t.reshape(3, -1), out)
        if not self.screw:
            out[:, :3, 3] = _centres(c[rows + 4 :], s).T


def _centres(c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """De Casteljau on the control centres ``c`` (rows: ``c_0, c_1, c_2`` and the legs), lerps as
    ``quaternion``'s ``between`` makes them."""
    level = [c[3 * j : 3 * j + 3] + s * c[9 + 3 * j : 12 + 3 * j] for j in range(3)]
    while len(level) > 1:
        level = [a + s * (b - a) for a, b in zip(level[:-1], level[1:])]
    return level[0]
