"""Uniform cumulative cubic B-splines on the pose groups, and their Jacobians in the control poses.

Two groups, named as camlie's methods (``docs/math.md`` section 9.1): ``lie`` is SE(3), with
twists ``(rho, phi)`` (translation first) and ``Exp`` the screw; ``quaternion`` is R^3 x SO(3),
the direct product, ``(c, R) (c', R') = (c + c', R R')``, ``Exp(rho, phi) = (rho, exp(phi))``.
Poses are camera-to-world ``(N, 4, 4)`` matrices in both.

With control poses ``C_0 .. C_{M-1}`` at knot spacing ``dt`` from ``start``, the time ``t`` in
segment ``i`` (``u = (t - start)/dt - i`` in ``[0, 1]``) is the pose::

    T(t) = C_i Exp(b1(u) d_{i+1}) Exp(b2(u) d_{i+2}) Exp(b3(u) d_{i+3}),   d_j = Log(C_{j-1}^-1 C_j)

with the cumulative basis ``b1 = (5 + 3u - 3u^2 + u^3)/6``, ``b2 = (1 + 3u + 3u^2 - 2u^3)/6``,
``b3 = u^3/6``: C2 in time, in a group's own terms, so a change of world (left) and of camera
axes (right, a rotation) move the curve as they move its controls.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from camlie import se3, so3, soa
from camlie.errors import InputError


def _exp(xi: np.ndarray, screw: bool) -> np.ndarray:
    """``Exp`` of twists ``(..., 6)`` as 4x4 matrices, through quaternions (:func:`camlie.soa.exp`):
    the screw's (SE(3)), or with the translation ``rho`` itself (R^3 x SO(3))."""
    flat = np.asarray(xi, dtype=float).reshape(-1, 6)
    return soa.matrices(*soa.exp(np.ascontiguousarray(flat.T), screw)).reshape(np.shape(xi)[:-1] + (4, 4))


Pose = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A stack of poses as structures of arrays (:mod:`camlie.soa`): quaternion ``(v, w)`` and translation ``t``."""


class Group:
    """The group operations the spline needs: on stacks of 4x4 pose matrices and of twists ``(..., 6)``
    (per control), and on poses as structures of arrays (:data:`Pose`) and twists ``(6, n)`` (per sample)."""

    name: str
    screw: bool
    """Whether ``Exp`` is the screw's (SE(3)) or keeps ``rho`` as the translation (R^3 x SO(3))."""

    def compose(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``a^-1 b``."""
        raise NotImplementedError

    def exp(self, xi: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def log(self, a: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def right_jacobian_inverse(self, xi: np.ndarray) -> np.ndarray:
        """``J_r(xi)^-1`` as 6x6 matrices (``Exp(xi + e) ~ Exp(xi) Exp(J_r(xi) e)``)."""
        raise NotImplementedError

    def compose_soa(self, a: Pose, b: Pose) -> Pose:
        """``a b``."""
        raise NotImplementedError

    def between_soa(self, a: Pose, b: Pose) -> Pose:
        """``a^-1 b``."""
        raise NotImplementedError

    def error_soa(self, a: Pose, b: Pose) -> np.ndarray:
        """The residual ``(6, n)`` of pose ``b`` from ``a``: ``(translation, log(R_a^T R_b))``, the
        translation ``c_b - c_a`` in ``a``'s body axes (``lie``) or in the world's (``quaternion``),
        whose perturbation ``a Exp(e)`` moves it by ``-e`` to first order (``docs/math.md`` section 9.2)."""
        raise NotImplementedError

    def adjoint_soa(self, a: Pose) -> np.ndarray:
        """``Ad_a`` ``(n, 6, 6)``: ``a Exp(x) a^-1 = Exp(Ad_a x)``; here the rotation block."""
        out = np.zeros((a[0].shape[-1], 6, 6))
        soa.write_rotations(a[0], a[1], out[:, 3:, 3:])
        return out

    def adjoint_pull_soa(self, a: Pose, w: np.ndarray) -> np.ndarray:
        """``Ad_{a^-1}^T w`` per pose, ``w`` ``(6, n)``, without the matrices."""
        raise NotImplementedError

    def jacobian_pull_soa(self, xi: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``J_r(xi)^T w`` per twist, ``xi`` and ``w`` ``(6, n)``, without the matrices."""
        raise NotImplementedError


def _turn_coefficients(phi: np.ndarray, first: bool) -> tuple[np.ndarray, ...]:
    """``(B, C)``, and with ``first`` ``(B1, C1)`` too, of ``|phi|`` for ``phi`` ``(3, n)``
    (:func:`camlie.so3.first_jacobian_coefficients`), each ``(1, n)``."""
    u = soa.dot(phi, phi)
    scalars = so3.first_jacobian_coefficients(u, float(np.max(u, initial=0.0)))
    return scalars if first else scalars[:2]


class SE3(Group):
    name = "lie"
    screw = True

    def compose(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``a b``, the 4x4 product (its bottom row comes out exactly ``0 0 0 1``)."""
        return np.matmul(a, b)

    def between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return se3.relative(a, b)

    def exp(self, xi: np.ndarray) -> np.ndarray:
        return _exp(xi, screw=True)

    def log(self, a: np.ndarray) -> np.ndarray:
        return se3.log(a)

    def right_jacobian_inverse(self, xi: np.ndarray) -> np.ndarray:
        return se3.right_jacobian_inverse(xi)

    def compose_soa(self, a: Pose, b: Pose) -> Pose:
        return soa.compose(a, b)  # type: ignore[no-any-return]  # soa.compose's tuples

    def between_soa(self, a: Pose, b: Pose) -> Pose:
        back = -a[0]
        return (*soa.multiply(back, a[1], b[0], b[1]), soa.rotate(back, a[1], b[2] - a[2]))

    def error_soa(self, a: Pose, b: Pose) -> np.ndarray:
        back = -a[0]
        v, w = soa.multiply(back, a[1], b[0], b[1])
        return np.concatenate([soa.rotate(back, a[1], b[2] - a[2]), soa.log_rotation(v, w)])

    def adjoint_soa(self, a: Pose) -> np.ndarray:
        """``[[R, t^ R], [0, R]]``."""
        out = super().adjoint_soa(a)
        out[:, :3, :3] = out[:, 3:, 3:]
        for c in range(3):  # t^ R: t x each column of R
            out[:, :3, 3 + c] = so3.cross(a[2].T, out[:, 3:, 3 + c])
        return out

    def adjoint_pull_soa(self, a: Pose, w: np.ndarray) -> np.ndarray:
        """``(R w_t, t x R w_t + R w_b)``."""
        top = soa.rotate(a[0], a[1], w[:3])
        return np.concatenate([top, soa.cross(a[2], top) + soa.rotate(a[0], a[1], w[3:])])

    def jacobian_pull_soa(self, xi: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``J_r(xi) = [[J(phi), dJ(phi)[rho]], [0, J(phi)]]`` (``J`` SO(3)'s) and ``J(phi)^T = J(-phi)``:
        ``(J(m) w_t, J(m) w_b - dJ(m)[rho] w_t)``, ``m = -phi``, with ``dJ(m)[psi] z = -B1 (m.psi) m x z -
        B psi x z + C1 (m.psi) m x (m x z) + C (psi x (m x z) + m x (psi x z))`` (``docs/math.md`` section 2.4)."""
        minus, rho, top = -xi[3:], xi[:3], w[:3]
        b, c, b1, c1 = _turn_coefficients(minus, True)
        turned_top, mz, mmz = soa.jacobian_times(minus, top, b, c)
        turned_bottom = soa.jacobian_times(minus, w[3:], b, c)[0]
        along = soa.dot(minus, rho)
        psi_z = soa.cross(rho, top)
        derivative = (c1 * along) * mmz - (b1 * along) * mz - b * psi_z + c * (soa.cross(rho, mz) + soa.cross(minus, psi_z))
        return np.concatenate([turned_top, turned_bottom - derivative])


class Product(Group):
    name = "quaternion"
    screw = False

    def compose(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return se3.compose(a[..., :3, :3] @ b[..., :3, :3], a[..., :3, 3] + b[..., :3, 3])

    def between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return se3.compose(np.swapaxes(a[..., :3, :3], -1, -2) @ b[..., :3, :3], b[..., :3, 3] - a[..., :3, 3])

    def exp(self, xi: np.ndarray) -> np.ndarray:
        return _exp(xi, screw=False)

    def log(self, a: np.ndarray) -> np.ndarray:
        return np.concatenate([a[..., :3, 3], so3.log(a[..., :3, :3])], -1)

    def right_jacobian_inverse(self, xi: np.ndarray) -> np.ndarray:  # SO(3)'s J_r(phi)^-1 = V(-phi)^-1
        out = np.zeros(xi.shape[:-1] + (6, 6))
        out[..., :3, :3] = np.eye(3)
        out[..., 3:, 3:] = se3.left_jacobian_inverse(-xi[..., 3:])
        return out

    def compose_soa(self, a: Pose, b: Pose) -> Pose:
        return (*soa.multiply(a[0], a[1], b[0], b[1]), a[2] + b[2])

    def between_soa(self, a: Pose, b: Pose) -> Pose:
        return (*soa.multiply(-a[0], a[1], b[0], b[1]), b[2] - a[2])

    def error_soa(self, a: Pose, b: Pose) -> np.ndarray:
        return np.concatenate([b[2] - a[2], soa.log_rotation(*soa.multiply(-a[0], a[1], b[0], b[1]))])

    def adjoint_soa(self, a: Pose) -> np.ndarray:
        """``[[I, 0], [0, R]]``."""
        out = super().adjoint_soa(a)
        out[:, [0, 1, 2], [0, 1, 2]] = 1.0
        return out

    def adjoint_pull_soa(self, a: Pose, w: np.ndarray) -> np.ndarray:
        return np.concatenate([w[:3], soa.rotate(a[0], a[1], w[3:])])

    def jacobian_pull_soa(self, xi: np.ndarray, w: np.ndarray) -> np.ndarray:
        minus = -xi[3:]
        return np.concatenate([w[:3], soa.jacobian_times(minus, w[3:], *_turn_coefficients(minus, False))[0]])


GROUPS: dict[str, Group] = {"lie": SE3(), "quaternion": Product()}
"""The groups by method name."""


def cumulative_basis(u: np.ndarray, order: int = 0) -> np.ndarray:
    """``(b1, b2, b3)(u)`` ``(N, 3)`` of the uniform cubic B-spline, cumulative; or their ``order``-th
    derivative in ``u`` (1 or 2)."""
    u2 = u * u
    if order == 1:
        return np.stack([(1.0 - 2.0 * u + u2) / 2.0, (1.0 + 2.0 * u - 2.0 * u2) / 2.0, u2 / 2.0], -1)
    if order == 2:
        return np.stack([u - 1.0, 1.0 - 2.0 * u, u], -1)
    u3 = u2 * u
    return np.stack([(5.0 + 3.0 * u - 3.0 * u2 + u3) / 6.0, (1.0 + 3.0 * u + 3.0 * u2 - 2.0 * u3) / 6.0, u3 / 6.0], -1)


@dataclass(frozen=True)
class GroupBSpline:
    """A uniform cumulative cubic B-spline on a :class:`Group`: ``M = S + 3`` control poses, ``S``
    segments of ``spacing`` seconds from ``start`` to ``end = start + S spacing``."""

    method: str
    start: float
    spacing: float
    controls: np.ndarray

    @property
    def group(self) -> Group:
        return GROUPS[self.method]

    @property
    def segments(self) -> int:
        return len(self.controls) - 3

    @property
    def end(self) -> float:
        return self.start + self.segments * self.spacing

    def locate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment ``i`` and ``u`` in ``[0, 1]`` of each time; times outside ``[start, end]``
        (beyond rounding) are an :class:`~camlie.errors.InputError`."""
        times = np.asarray(times, dtype=float)
        x = (times - self.start) / self.spacing
        slack = 1e-9 * max(1.0, float(self.segments))
        outside = ~((x >= -slack) & (x <= self.segments + slack))
        if np.any(outside):
            k = int(np.flatnonzero(outside)[0])
            raise InputError(f"time {times[k]!r} (number {k}) is outside the smoothed path's span, "
                             f"{self.start!r} to {self.end!r} s; smoothing does not extrapolate")
        segment = np.clip(np.floor(x).astype(int), 0, self.segments - 1)
        return segment, np.clip(x - segment, 0.0, 1.0)

    def increments(self) -> np.ndarray:
        """``d_j = Log(C_{j-1}^-1 C_j)`` for ``j = 1 .. M-1``, shape ``(M - 1, 6)``."""
        return self.group.log(self.group.between(self.controls[:-1], self.controls[1:]))

    @cached_property
    def parts(self) -> tuple[Pose, np.ndarray]:
        """The controls as structures of arrays and the increments ``(6, M - 1)``, made once."""
        return soa.from_matrices(self.controls), np.ascontiguousarray(self.increments().T)

    @cached_property
    def increment_jacobians(self) -> tuple[np.ndarray, np.ndarray]:
        """Per increment ``d``, ``G = J_r(d)^-1`` and ``E = Ad_{Exp(-d)}`` ``(M - 1, 6, 6)``:
        a control ``C_j Exp(delta_j)`` moves ``d_{j+1}`` by ``G (delta_{j+1} - E delta_j)``."""
        g, d = self.group, self.parts[1]
        return g.right_jacobian_inverse(d.T), g.adjoint_soa(soa.exp(-d, g.screw))

    def __call__(self, times: np.ndarray) -> np.ndarray:
        """The poses ``(N, 4, 4)`` at ``times`` (seconds, within ``[start, end]``)."""
        times = np.asarray(times, dtype=float)
        out = np.empty(times.shape + (4, 4))
        for lo in range(0, len(times), CHUNK):
            soa.write_matrices(*self.poses(times[lo:lo + CHUNK]), out[lo:lo + CHUNK])
        return out

    def poses(self, times: np.ndarray) -> Pose:
        """The poses at ``times`` as structures of arrays."""
        return self._evaluate(*self.locate(times))[0]

    def _evaluate(self, segment: np.ndarray, u: np.ndarray) -> tuple[Pose, list[Pose], list[np.ndarray], np.ndarray]:
        """Per sample, the pose, the tails ``P_j = A_{j+1} .. A_3`` (``j = 0, 1, 2``) of the factors
        ``A_j = Exp(x_j)``, the tangents ``x_j = b_j d_{i+j}`` ``(6, n)`` and the basis ``b`` ``(3, n)``."""
        g = self.group
        (cv, cw, ct), d = self.parts
        b = cumulative_basis(u).T
        x = [b[j] * d[:, segment + j] for j in range(3)]
        tails = [soa.exp(x[2], g.screw)]
        for j in (1, 0):
            tails.insert(0, g.compose_soa(soa.exp(x[j], g.screw), tails[0]))
        return g.compose_soa((cv[:, segment], cw[:, segment], ct[:, segment]), tails[0]), tails, x, b

    def pullback(self, times: np.ndarray, v: Callable[[Pose], np.ndarray]) -> tuple[Pose, np.ndarray, np.ndarray, np.ndarray]:
        """The poses ``T`` at ``times`` (structures of arrays), their segments and ``u``, and
        ``sum_n (de_n/dC)^T v_n`` ``(M, 6)`` for ``v = v(T)`` ``(6, N)``: how ``sum_n v_n . e_n``
        changes as ``C_j`` moves to ``C_j Exp(delta_j)``, where ``T_n Exp(e_n)`` is the moved
        spline at ``times[n]``: :meth:`pull`, then :meth:`through_increments`."""
        pose, segment, u, at_controls, at_increments = self.pull(times, v)
        return pose, segment, u, self.through_increments(at_controls, at_increments)

    def pull(self, times: np.ndarray, v: Callable[[Pose], np.ndarray]) -> tuple[Pose, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`pullback` in two parts, each linear in ``v``: onto the controls directly ``(M, 6)``
        and onto the increments ``(M - 1, 6)``. By the chain rule through the product
        (``docs/math.md`` section 9.2), with ``P_j = A_{j+1} .. A_3``, ``x_j = b_j d_{i+j}``, ``G =
        J_r(d)^-1`` and ``E = Ad_{Exp(-d)}``::

            e = Ad_{P_0^-1} delta_0 + sum_j Ad_{P_j^-1} J_r(x_j) b_j G_j (delta_j - E_j delta_{j-1})

        transposed onto ``v`` one vector at a time (no matrix per pose); the part on the increments
        is the pull through ``J_r(x_j) b_j``, before ``G`` and ``E``."""
        g = self.group
        segment, u = self.locate(times)
        pose, tails, x, b = self._evaluate(segment, u)
        pulled_by = v(pose)
        m = len(self.controls)
        at_controls = segment_sum(segment, g.adjoint_pull_soa(tails[0], pulled_by), m)
        at_increments = np.zeros((m - 1, 6))
        for j in range(3):
            w = pulled_by if j == 2 else g.adjoint_pull_soa(tails[j + 1], pulled_by)
            at_increments += segment_sum(segment + j, b[j] * g.jacobian_pull_soa(x[j], w), m - 1)
        return pose, segment, u, at_controls, at_increments

    def through_increments(self, at_controls: np.ndarray, at_increments: np.ndarray) -> np.ndarray:
        """The pull on the controls ``(M, 6)`` of :meth:`pull`'s two parts: ``z`` on the increments
        reaches ``C_j`` as ``G_j^T z_j - E_{j+1}^T G_{j+1}^T z_{j+1}``."""
        inverse, carry = self.increment_jacobians
        y = np.matmul(np.swapaxes(inverse, 1, 2), at_increments[:, :, None])  # G^T z, per increment
        out = at_controls.copy()
        out[1:] += y[:, :, 0]
        out[:-1] -= np.matmul(np.swapaxes(carry, 1, 2), y)[:, :, 0]  # E^T y
        return out


CHUNK = 1 << 14
"""Samples per chunk where the spline is evaluated whole (:meth:`GroupBSpline.__call__`)."""


def segment_sum(index: np.ndarray, rows: np.ndarray, size: int) -> np.ndarray:
    """``out[k] = sum of rows[:, n] where index[n] == k``, ``(size, rows)`` for ``rows`` ``(r, n)``
    (a bincount per row)."""
    return np.stack([np.bincount(index, row, minlength=size) for row in rows], -1)


def flat_basis(u: np.ndarray, order: int = 0) -> np.ndarray:
    """The uniform cubic B-spline basis ``(B_0 .. B_3)(u)`` ``(N, 4)``: ``B_k = b_k - b_{k+1}`` of
    :func:`cumulative_basis` (``b_0 = 1``, ``b_4 = 0``), the weights of the controls in a flat space;
    or their ``order``-th derivative in ``u``."""
    b = cumulative_basis(u, order)
    return np.concatenate([float(order == 0) - b[:, :1], b[:, :2] - b[:, 1:], b[:, 2:]], -1)
