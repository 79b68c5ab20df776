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

from camlie import so3

CHUNK = 1 << 13
"""Frames evaluated together: the construction's temporaries for them stay in cache."""
RUN = 256
"""A segment with at least this many frames in a chunk uses its constants as scalars, not gathered."""
_TINY = 1e-100
"""Below this ``|v|`` (half-angle sine) the cross terms, of size ``|v| |t|``, are dropped."""


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    np.subtract(a[1] * b[2], a[2] * b[1], out=out[0])
    np.subtract(a[2] * b[0], a[0] * b[2], out=out[1])
    np.subtract(a[0] * b[1], a[1] * b[0], out=out[2])
    return out


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _qmul(v1: np.ndarray, w1: np.ndarray, v2: np.ndarray, w2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The quaternion product ``(v1, w1) (v2, w2)``."""
    return w1 * v2 + w2 * v1 + _cross(v1, v2), w1 * w2 - _dot(v1, v2)


def _rotate(v: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``R(v, w) t = t + w u + v x u`` with ``u = 2 v x t``."""
    u = _cross(v, t)
    u += u
    return t + w * u + _cross(v, u)


def _compose(a: tuple, b: tuple) -> tuple:
    """The pose product ``a b`` of poses ``(v, w, t)`` (``t`` is ``None`` for rotations alone)."""
    v, w = _qmul(a[0], a[1], b[0], b[1])
    return v, w, None if a[2] is None else a[2] + _rotate(a[0], a[1], b[2])


class _Power:
    """A pose ``X`` prepared for its powers ``X^u``: the sign making ``w >= 0``, ``|v|``, the half
    angle and (with a translation) ``v x t``, ``v x (v x t)``."""

    def __init__(self, x: tuple) -> None:
        v, w, t = x
        sign = np.copysign(1.0, w)
        self.v, self.w, self.t = v * sign, np.abs(w), t
        self.norm = np.sqrt(_dot(self.v, self.v))
        self.alpha = np.arctan2(self.norm, self.w)
        self.inv = 1.0 / np.maximum(self.norm, _TINY)
        self.big = self.norm > _TINY
        if t is not None:
            self.vt = _cross(self.v, t)
            self.vvt = _cross(self.v, self.vt)

    def at(self, u: np.ndarray | float, sin: np.ndarray, cos: np.ndarray) -> tuple:
        """``X^u`` from ``sin(u alpha)``, ``cos(u alpha)``."""
        r = sin * self.inv
        if self.t is None:
            return r * self.v, cos, None
        late = sin * self.w - cos * self.norm  # sin((u - 1) alpha)
        back = cos * self.w + sin * self.norm  # cos((u - 1) alpha)
        g1 = np.where(self.big, r * late * self.inv, 0.0)
        g2 = np.where(self.big, (r * back - u) * self.inv * self.inv, 0.0)
        return r * self.v, cos, u * self.t + g1 * self.vt - g2 * self.vvt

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
        q0 = so3.quat_from_matrix(starts[0][:, :3, :3])  # (S, 4), (x, y, z, w)
        v0, w0 = q0[:, :3].T, q0[:, 3]
        for leg in legs:
            phi = leg[:, 3:]
            theta = np.linalg.norm(phi, axis=-1)
            safe = np.where(theta > _TINY, theta, 1.0)
            axis = np.where(theta > _TINY, 1.0, 0.0)[:, None] * phi / safe[:, None]
            half = 0.5 * theta
            rows += [axis.T, half[None], np.sin(half)[None], np.cos(half)[None]]
            if screw:
                rho = leg[:, :3]
                phi_rho = np.cross(phi, rho)
                rows += [rho.T, (phi_rho / safe[:, None] ** 2).T, (np.cross(phi, phi_rho) / safe[:, None] ** 3).T]
        rows += [v0, w0[None], starts[0][:, :3, 3].T]
        if not screw:
            rows += [s[:, :3, 3].T for s in starts[1:]] + [leg[:, :3].T for leg in legs]
        self.table = np.ascontiguousarray(np.vstack(rows))
        self._layout()

    def _layout(self) -> None:
        """Row slices of :attr:`table` for each constant."""
        names: list[tuple[str, int]] = []
        for j in range(3):
            names += [(f"axis{j}", 3), (f"half{j}", 1), (f"sinh{j}", 1), (f"cosh{j}", 1)]
            if self.screw:
                names += [(f"rho{j}", 3), (f"w1_{j}", 3), (f"w2_{j}", 3)]
        names += [("v0", 3), ("w0", 1), ("t0", 3)]
        if not self.screw:
            names += [("c1", 3), ("c2", 3), ("d0", 3), ("d1", 3), ("d2", 3)]
        self.rows: dict[str, slice | int] = {}
        at = 0
        for name, size in names:
            self.rows[name] = slice(at, at + size) if size == 3 else at
            at += size

    def __call__(self, segment: np.ndarray, s: np.ndarray) -> np.ndarray:
        """The poses ``(N, 4, 4)`` at local parameters ``s`` of segments ``segment``."""
        n = len(s)
        out = np.empty((n, 4, 4))
        out[:, 3, :] = (0.0, 0.0, 0.0, 1.0)
        for lo in range(0, n, CHUNK):
            hi = min(lo + CHUNK, n)
            seg = segment[lo:hi]
            bounds = np.concatenate([[0], np.flatnonzero(np.diff(seg)) + 1, [hi - lo]])
            if (hi - lo) >= RUN * (len(bounds) - 1):  # long runs: one segment's constants as scalars
                for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
                    k = int(seg[a])
                    self._evaluate(self.table[:, k : k + 1], s[lo + a : lo + b], out[lo + a : lo + b])
            else:
                self._evaluate(self.table[:, seg], s[lo:hi], out[lo:hi])
        return out

    def _leg(self, c: np.ndarray, j: int, u: np.ndarray, sin: np.ndarray, cos: np.ndarray) -> tuple:
        """``E_j(u)`` from ``sin(u theta_j / 2)``, ``cos(u theta_j / 2)``."""
        r = self.rows
        v = sin * c[r[f"axis{j}"]]
        if not self.screw:
            return v, cos, None
        sin2 = 2.0 * sin
        t = u * c[r[f"rho{j}"]] + (sin2 * sin) * c[r[f"w1_{j}"]] + (2.0 * u * c[r[f"half{j}"]] - sin2 * cos) * c[r[f"w2_{j}"]]
        return v, cos, t

    def _evaluate(self, c: np.ndarray, s: np.ndarray, out: np.ndarray) -> None:
        r = self.rows
        late = 1.0 - s
        legs = []
        for j in range(3):
            angle = s * c[r[f"half{j}"]]
            legs.append((np.sin(angle), np.cos(angle)))
        e0 = self._leg(c, 0, s, *legs[0])
        e1 = self._leg(c, 1, s, *legs[1])
        e2 = self._leg(c, 2, s, *legs[2])
        f = []
        for j in range(2):  # E_j(1 - s) from E_j(s): sin and cos of half_j - s half_j
            sin, cos = legs[j]
            sh, ch = c[r[f"sinh{j}"]], c[r[f"cosh{j}"]]
            f.append(self._leg(c, j, late, sh * cos - ch * sin, ch * cos + sh * sin))
        x0 = _Power(_compose(f[0], e1))
        x1 = _Power(_compose(f[1], e2))
        angle = s * x0.alpha
        sin, cos = np.sin(angle), np.cos(angle)
        x0s = x0.at(s, sin, cos)
        x0late = x0.at(late, x0.norm * cos - x0.w * sin, x0.w * cos + x0.norm * sin)
        y = _Power(_compose(x0late, x1.power(s)))
        local = _compose(_compose(e0, x0s), y.power(s))
        v0, w0 = c[r["v0"]], c[r["w0"]]
        v, w = _qmul(v0, w0, local[0], local[1])
        _write_rotation(v, w, out)
        if self.screw:
            out[:, :3, 3] = (c[r["t0"]] + _rotate(v0, w0, local[2])).T
        else:
            out[:, :3, 3] = _centres(c, r, s, late).T


def _centres(c: np.ndarray, r: dict, s: np.ndarray, late: np.ndarray) -> np.ndarray:
    """De Casteljau on the control centres, lerps as ``quaternion``'s ``between`` makes them."""
    level = [c[r[p]] + s * c[r[d]] for p, d in (("t0", "d0"), ("c1", "d1"), ("c2", "d2"))]
    while len(level) > 1:
        level = [a + s * (b - a) for a, b in zip(level[:-1], level[1:])]
    return level[0]


def _write_rotation(v: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    """The rotation matrices of unit quaternions ``(v, w)`` into ``out[:, :3, :3]``."""
    x, y, z = v
    x2, y2, z2 = x + x, y + y, z + z
    xx, yy, zz = x * x2, y * y2, z * z2
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    out[:, 0, 0] = 1.0 - (yy + zz)
    out[:, 0, 1] = xy - wz
    out[:, 0, 2] = xz + wy
    out[:, 1, 0] = xy + wz
    out[:, 1, 1] = 1.0 - (xx + zz)
    out[:, 1, 2] = yz - wx
    out[:, 2, 0] = xz - wy
    out[:, 2, 1] = yz + wx
    out[:, 2, 2] = 1.0 - (xx + yy)
