"""Rotations and rigid motions as structures of arrays, for kernels over many frames.

A rotation is a unit quaternion ``(v, w)``: ``v`` its vector part ``(..., 3, n)``, ``w`` its
scalar part ``(..., 1, n)`` (scalars keep a vector axis of 1, so they broadcast against vectors;
``n`` may be 1, a constant broadcast over the frames; ``...`` a batch of several at once); a pose
``[[R, t], [0, 1]]`` is ``(v, w, t)`` with ``t`` ``(..., 3, n)``. Every function is elementwise over the frames (no
reduction, no matrix product), so a frame's bits do not depend on the frames computed with it.
"""

from __future__ import annotations

import numpy as np

TINY = 1e-100
"""Below this angle (or half-angle sine) terms of size ``angle * |t|`` are dropped."""


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` along the vector axis."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0:1, :], a[..., 1:2, :], a[..., 2:3, :]
    b0, b1, b2 = b[..., 0:1, :], b[..., 1:2, :], b[..., 2:3, :]
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0:1, :])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1:2, :])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2:3, :])
    return out


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a . b`` along the vector axis, summed in order (a scalar, ``(..., 1, n)``)."""
    return a[..., 0:1, :] * b[..., 0:1, :] + a[..., 1:2, :] * b[..., 1:2, :] + a[..., 2:3, :] * b[..., 2:3, :]


def matvec(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``m x`` for per-frame matrices ``m`` ``(r, c, n)`` and vectors ``x`` ``(c, n)``: ``(r, n)``,
    summed over ``c`` in order."""
    out = m[:, 0] * x[0]
    for j in range(1, len(x)):
        out += m[:, j] * x[j]
    return out


def sincos(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``sin(2 h)`` and ``cos(2 h)`` of ``h = half`` from its tangent ``t``: ``2t / (1 + t^2)`` and
    ``(1 - t)(1 + t) / (1 + t^2)``, one transcendental where ``np.sin`` and ``np.cos`` are one each
    (a libm call an element where numpy has no SIMD kernel for them); within a few ulps (absolute)
    for ``|h| <= pi/4``, the angles the construction gives it."""
    t = np.tan(half)
    inv = 1.0 / (1.0 + t * t)
    return (t + t) * inv, ((1.0 - t) * (1.0 + t)) * inv


def multiply(v1: np.ndarray, w1: np.ndarray, v2: np.ndarray, w2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The quaternion product ``(v1, w1) (v2, w2)`` (Hamilton)."""
    return w1 * v2 + w2 * v1 + cross(v1, v2), w1 * w2 - dot(v1, v2)


def rotate(v: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``R(v, w) t = t + w u + v x u`` with ``u = 2 v x t``."""
    u = cross(v, t)
    u += u
    return t + w * u + cross(v, u)


def compose(a: tuple, b: tuple) -> tuple:
    """The product ``a b`` of poses ``(v, w, t)``; with ``t`` ``None``, of rotations alone."""
    v, w = multiply(a[0], a[1], b[0], b[1])
    return v, w, None if a[2] is None else a[2] + rotate(a[0], a[1], b[2])


def exp(xi: np.ndarray, screw: bool = True) -> tuple:
    """The pose ``exp(xi)`` of twists ``xi = (rho, phi)`` ``(6, n)``: ``(sin(th/2) phi/th,
    cos(th/2))`` and ``V rho = rho + B phi x rho + C phi x (phi x rho)`` with ``B = 2 sin^2(th/2)/th^2``,
    ``C = (th - sin th)/th^3`` (their cancellation at small angles is matched by the size of the
    vectors they scale, so the translation's error stays at the rounding of ``rho``). Not
    ``screw`` (``quaternion``'s R^3 x SO(3)): the translation is ``rho`` itself."""
    rho, phi = xi[..., :3, :], xi[..., 3:, :]
    theta = np.sqrt(dot(phi, phi))
    half = 0.5 * theta
    sin, cos = np.sin(half), np.cos(half)
    inv = (theta > TINY) / np.maximum(theta, TINY)
    scaled = sin * inv
    if not screw:
        return phi * scaled, cos, rho
    phi_rho = cross(phi, rho)
    b = 2.0 * scaled * scaled
    c = (theta - 2.0 * sin * cos) * (inv * inv * inv)
    return phi * scaled, cos, rho + b * phi_rho + c * cross(phi, phi_rho)


def log_rotation(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The rotation vector ``(3, n)`` of unit quaternions ``(v, w)``, angle in ``[0, pi]``: ``theta =
    2 atan2(|v|, |w|)``, ``phi = sign(w) theta v / |v|`` (``w = -0`` counted positive) (below ``so3.TAYLOR_ROTVEC``, ``theta / |v|``
    by its Taylor series), as :func:`camlie.so3.rotvec_from_quat`."""
    from camlie.so3 import rotvec_scale

    scale = rotvec_scale(np.sqrt(dot(v, v)), np.abs(w))
    return v * np.where(w < 0.0, -scale, scale)


def jacobian_times(m: np.ndarray, z: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J(m) z = z - B m x z + C m x (m x z)`` (``J(m) = J_r(m)``, SO(3)'s right Jacobian, for the
    coefficients ``B``, ``C`` of ``|m|``), with ``m x z`` and ``m x (m x z)``, which its derivative reuses."""
    mz = cross(m, z)
    mmz = cross(m, mz)
    return z - b * mz + c * mmz, mz, mmz


CHUNK = 1 << 13
"""Samples per chunk of :func:`exp_at`: its temporaries stay in cache."""


def exp_at(start: np.ndarray, xi: np.ndarray, segment: np.ndarray | None, screw: bool = True) -> np.ndarray:
    """``start[segment] exp(xi)`` ``(N, 4, 4)`` for per-segment poses ``start`` ``(K, 4, 4)`` and
    per-sample tangents ``xi`` ``(N, 6)``: :func:`exp`, then the product with the start's
    quaternion; its translation turned by the start (``screw``, SE(3)) or added to the start's
    centre (R^3 x SO(3)). :data:`CHUNK` samples at a time."""
    v0, w0, t0 = from_matrices(np.asarray(start, dtype=float).reshape(-1, 4, 4))
    n = len(xi)
    out = np.empty((n, 4, 4))
    for lo in range(0, n, CHUNK):
        hi = min(lo + CHUNK, n)
        k = np.zeros(hi - lo, dtype=int) if segment is None else segment[lo:hi]
        qv, qw, move = exp(np.ascontiguousarray(np.asarray(xi[lo:hi], dtype=float).T), screw)
        v, w, t = v0[:, k], w0[:, k], t0[:, k]
        write_matrices(*multiply(v, w, qv, qw), t + (rotate(v, w, move) if screw else move), out[lo:hi])
    return out


def from_matrices(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(v, w, t)`` of poses ``(K, 4, 4)``: ``v`` ``(3, K)``, ``w`` ``(1, K)``, ``t`` ``(3, K)``."""
    from camlie import so3

    q = so3.quat_from_matrix(poses[:, :3, :3])
    return np.ascontiguousarray(q[:, :3].T), np.ascontiguousarray(q[:, 3:].T), np.ascontiguousarray(poses[:, :3, 3].T)


def matrices(v: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The ``(n, 4, 4)`` pose matrices of ``(v, w, t)``."""
    out = np.empty((v.shape[-1], 4, 4))
    write_matrices(v, w, t, out)
    return out


def write_matrices(v: np.ndarray, w: np.ndarray, t: np.ndarray, out: np.ndarray) -> None:
    """The poses ``[[R, t], [0, 1]]`` ``(n, 4, 4)`` of unit quaternions ``(v, w)`` (``(3, n)``,
    ``(1, n)``) and translations ``t`` ``(3, n)`` into ``out``: made component by component in a
    ``(4, 4, n)`` buffer, then copied into ``out`` in one pass (``out``'s frames are 128 bytes
    apart, so writing it a component at a time would stream it through the cache sixteen times)."""
    m = np.empty((4, 4, v.shape[-1]))
    _rotation_into(v, w, m)
    m[:3, 3] = t
    m[3] = _BOTTOM
    out[...] = m.transpose(2, 0, 1)


def write_rotations(v: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    """The rotation matrices ``(n, 3, 3)`` of unit quaternions ``(v, w)`` into ``out`` (as
    :func:`write_matrices`, through a ``(3, 3, n)`` buffer)."""
    m = np.empty((3, 3, v.shape[-1]))
    _rotation_into(v, w, m)
    out[...] = m.transpose(2, 0, 1)


def _rotation_into(v: np.ndarray, w: np.ndarray, m: np.ndarray) -> None:
    """``R(q)``'s entries ``m[i, j]`` ``(n,)``, ``i, j < 3``, of unit quaternions ``(v, w)``."""
    x, y, z = v
    w = w[0]
    x2, y2, z2 = x + x, y + y, z + z
    xx, yy, zz = x * x2, y * y2, z * z2
    xy, xz, yz = x * y2, x * z2, y * z2
    wx, wy, wz = w * x2, w * y2, w * z2
    np.subtract(1.0, np.add(yy, zz, out=m[0, 0]), out=m[0, 0])
    np.subtract(xy, wz, out=m[0, 1])
    np.add(xz, wy, out=m[0, 2])
    np.add(xy, wz, out=m[1, 0])
    np.subtract(1.0, np.add(xx, zz, out=m[1, 1]), out=m[1, 1])
    np.subtract(yz, wx, out=m[1, 2])
    np.subtract(xz, wy, out=m[2, 0])
    np.add(yz, wx, out=m[2, 1])
    np.subtract(1.0, np.add(xx, yy, out=m[2, 2]), out=m[2, 2])


_BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])[:, None]
"""The bottom row of a pose, a column to broadcast over the frames."""


class Curvature:
    """``dJ(phi)[chi] chi`` and ``dJ_r(xi)[z] z`` (SO(3)'s right Jacobian ``J``, SE(3)'s ``J_r``) for
    fixed ``phi`` (and ``rho``) ``(3, n)``, ``xi = (rho, phi)``, ``z = (zeta, chi)``: the quadratic
    forms ``c2`` evaluates in every iteration, with what depends on ``xi`` alone made once. With
    ``psi = z``, the cross products of ``docs/math.md`` section 2.4 reduce by
    ``a x (b x c) = b (a.c) - c (a.b)`` to three; with ``a = phi.chi``, ``e = phi.zeta``,
    ``g = rho.chi``, ``s = e + g``, ``m = chi.zeta``, ``n = chi.chi``, ``r = phi.rho``,
    ``k1 = C1 t^2 + C`` and ``u = C1 a^2 + C n``::

        dJ(phi)[chi] chi = -B1 a phi x chi + u phi - k1 a chi
        move = -(B1 s + B2 r a) phi x chi - B1 a (phi x zeta + rho x chi) + u rho - k1 a zeta
               + (2 C1 a s + 2 C m + C2 r a^2 + C1 r n) phi - (k1 s + (C2 t^2 + 3 C1) r a) chi

    the first three rows of ``dJ_r(xi)[z] z`` being ``move``, the last three ``dJ(phi)[chi] chi``."""

    def __init__(self, phi: np.ndarray, rho: np.ndarray | None = None) -> None:
        from camlie import so3

        self.phi, self.rho = phi, rho
        t2 = dot(phi, phi)
        _, self.c, self.b1, self.c1, b2, c2 = (k[..., 0] for k in so3.jacobian_coefficients(np.sqrt(t2)))
        self.k1 = self.c1 * t2 + self.c
        if rho is not None:
            r = dot(phi, rho)
            self.b2r, self.c2r, self.c1r = b2 * r, c2 * r, self.c1 * r
            self.k2 = (c2 * t2 + 3.0 * self.c1) * r

    def turn(self, chi: np.ndarray) -> np.ndarray:
        """``dJ(phi)[chi] chi`` ``(3, n)``."""
        return self._turn(chi)[0]

    def _turn(self, chi: np.ndarray) -> tuple[np.ndarray, ...]:
        """``dJ(phi)[chi] chi``, then ``phi x chi``, ``a``, ``n`` and ``u`` for the move."""
        phi = self.phi
        a, n = dot(phi, chi), dot(chi, chi)
        u = self.c1 * a * a + self.c * n
        phi_chi = cross(phi, chi)
        return -self.b1 * a * phi_chi + u * phi - self.k1 * a * chi, phi_chi, a, n, u

    def twist(self, z: np.ndarray) -> np.ndarray:
        """``dJ_r(xi)[z] z`` ``(6, n)`` for ``z = (zeta, chi)`` ``(6, n)`` (needs ``rho``)."""
        phi, rho, b1, c, c1, k1 = self.phi, self.rho, self.b1, self.c, self.c1, self.k1
        assert rho is not None
        zeta, chi = z[..., :3, :], z[..., 3:, :]
        out = np.empty(np.broadcast_shapes(z.shape, phi.shape[:-2] + (6, phi.shape[-1])))
        out[..., 3:, :], phi_chi, a, n, u = self._turn(chi)
        s = dot(phi, zeta) + dot(rho, chi)
        m = dot(chi, zeta)
        out[..., :3, :] = (-(b1 * s + self.b2r * a) * phi_chi - b1 * a * (cross(phi, zeta) + cross(rho, chi)) + u * rho
                           - k1 * a * zeta + (2.0 * (c1 * a * s + c * m) + self.c2r * a * a + self.c1r * n) * phi
                           - (k1 * s + self.k2 * a) * chi)
        return out
