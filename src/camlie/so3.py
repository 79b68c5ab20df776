"""Rotations: the group SO(3), its Lie algebra so(3), and the representations camlie reads and writes.

Every function works on stacks: a leading batch shape ``...`` is carried through, and a single
rotation is the batch case with no leading axes. Conventions, stated once:

- a rotation vector ``phi`` (shape ``(..., 3)``) is ``axis * angle`` in radians, ``theta = |phi|``;
- quaternions are scalar-last ``(x, y, z, w)``, as in scipy and glTF;
- ``hat(phi)`` is the skew matrix with ``hat(phi) @ v == cross(phi, v)``.

Closed forms follow ``docs/math.md`` section 1: ``exp(phi) = cos(theta) I + A hat(phi) + B phi phi^T`` with
``A = sin(theta)/theta`` and ``B = (1 - cos(theta))/theta^2``; the log goes through a quaternion
(Shepperd's rule) and ``atan2``, so it is exact up to and including 180 degrees.
"""

from __future__ import annotations

import math

import numpy as np

# Below TAYLOR_CD the coefficients C and D switch from their closed forms, which lose about
# 6 eps/theta^2 and 12 eps/theta^2 to cancellation, to their power series, summed far enough that
# both sides of the switch agree to about 1e-14 (``docs/math.md`` section 1.3).
TAYLOR_CD = 0.5
TAYLOR_ROTVEC = 1e-3
"""Below this angle ``theta / sin(theta / 2)`` uses its Taylor series."""
_C_SERIES = tuple((-1) ** k / math.factorial(2 * k + 3) for k in range(9))
"""``C = (t - sin t)/t^3 = sum_k (-1)^k t^2k / (2k + 3)!``."""
_D_SERIES = (
    1 / 12, 1 / 720, 1 / 30240, 1 / 1209600, 1 / 47900160, 691 / 1307674368000, 1 / 74724249600,
    3617 / 10670622842880000, 43867 / 5109094217170944000, 174611 / 802857662698291200000,
)
"""``D = sum_n |B_2n| t^(2n - 2) / (2n)!`` (Bernoulli numbers), from ``x cot x``'s series."""


def _series(coefficients: tuple[float, ...], t2: np.ndarray) -> np.ndarray:
    """``sum_k coefficients[k] * t2^k`` by Horner's rule."""
    total = np.full_like(t2, coefficients[-1])
    for c in coefficients[-2::-1]:
        total = total * t2 + c
    return total


def hat(phi: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix of ``phi``: ``hat(phi) @ v == cross(phi, v)``."""
    phi = np.asarray(phi, dtype=float)
    x, y, z = phi[..., 0], phi[..., 1], phi[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2
    )


def vee(omega: np.ndarray) -> np.ndarray:
    """Inverse of :func:`hat` (reads the antisymmetric part)."""
    omega = np.asarray(omega, dtype=float)
    return 0.5 * np.stack(
        [
            omega[..., 2, 1] - omega[..., 1, 2],
            omega[..., 0, 2] - omega[..., 2, 0],
            omega[..., 1, 0] - omega[..., 0, 1],
        ],
        -1,
    )


def coefficients(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coefficients of the SO(3)/SE(3) exponential at angle ``theta``.

    ``A = sin(t)/t``, ``B = (1 - cos t)/t^2`` and ``C = (t - sin t)/t^3``. ``A`` and ``B`` are
    sinc forms (``B = sinc(t/2)^2 / 2`` does not cancel), exact at 0; ``C`` switches to its power
    series below ``TAYLOR_CD``.
    """
    theta = np.asarray(theta, dtype=float)
    a = np.sinc(theta / np.pi)
    b = 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2
    small = theta < TAYLOR_CD
    ts = np.where(small, 1.0, theta)
    c = np.where(small, _series(_C_SERIES, theta * theta), (ts - np.sin(ts)) / ts**3)
    return a, b, c


def coefficient_d(theta: np.ndarray) -> np.ndarray:
    """``D = (1 - (t/2) cot(t/2))/t^2`` of ``V^-1 = I - Phi/2 + D Phi^2``, finite for ``t < 2 pi``.

    Computed from ``cos(t/2)/sin(t/2)``, which stays accurate near ``pi``; its power series below
    ``TAYLOR_CD``.
    """
    theta = np.asarray(theta, dtype=float)
    small = theta < TAYLOR_CD
    half = 0.5 * np.where(small, 1.0, theta)
    closed = (1.0 - half * np.cos(half) / np.sin(half)) / (4.0 * half * half)
    return np.where(small, _series(_D_SERIES, theta * theta), closed)


JACOBIAN_SERIES_TERMS = 20
"""Terms of the power series of ``B`` and ``C``'s derivatives in ``u = theta^2``
(``docs/math.md`` section 2.4): the first left out is under ``2e-20`` for ``theta <= 2 pi``."""


def _series_derivatives(k: int, order: int) -> tuple[float, ...]:
    """Coefficients in ``u`` of ``d^m/du^m sum_n (-1)^n u^n / (2n + k)!``, scaled by ``2^m``."""
    return tuple(2**order * (-1) ** n * math.perm(n, order) / math.factorial(2 * n + k)
                 for n in range(order, order + JACOBIAN_SERIES_TERMS))


_JACOBIAN_SERIES = {(k, m): _series_derivatives(k, m) for k in (2, 3) for m in (0, 1, 2)}


def jacobian_coefficients(theta: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(B, C, B1, C1, B2, C2)``: ``B`` and ``C`` of :func:`coefficients` and, as functions of
    ``u = theta^2``, ``B1 = 2 dB/du``, ``C1 = 2 dC/du``, ``B2 = 4 d^2B/du^2``, ``C2 = 4 d^2C/du^2``
    (so that moving ``phi`` along ``psi`` changes ``B`` at the rate ``B1 (phi . psi)``), by their power
    series, entire in ``u``, ``JACOBIAN_SERIES_TERMS`` terms each; each with a trailing axis of 1."""
    theta = np.asarray(theta, dtype=float)
    _, b, c = coefficients(theta)
    u = theta * theta
    rest = (_series(_JACOBIAN_SERIES[k, m], u) for m in (1, 2) for k in (2, 3))
    return tuple(w[..., None] for w in (b, c, *rest))


def first_jacobian_coefficients(u: np.ndarray, largest: float) -> tuple[np.ndarray, ...]:
    """``(B, C, B1, C1)`` of :func:`jacobian_coefficients` at ``u = theta^2`` (any shape, no
    trailing axis added), each by its power series in ``u`` up to the first term under ``2^-56``
    of the series' first at ``largest`` (the largest ``u``; the series alternate, their terms falling
    for ``u <= pi^2``, so the rest is under that): a few terms for small turns."""
    out = []
    for m in (0, 1):
        for k in (2, 3):
            coefficients = _JACOBIAN_SERIES[k, m]
            bound = abs(coefficients[0]) * 2.0**-56
            terms = next((n for n, c in enumerate(coefficients) if n and abs(c) * largest**n < bound), len(coefficients))
            out.append(_series(coefficients[:terms], u))
    return out[0], out[1], out[2], out[3]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over (broadcast) stacks of 3-vectors, by components into one output array (several
    times faster than ``np.cross`` on ``(N, 3)``)."""
    out = np.empty(np.broadcast_shapes(np.shape(a), np.shape(b)))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out


def right_jacobian_times(phi: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``J_r(phi) z = z - B phi x z + C phi x (phi x z)``, without forming the matrix."""
    phi, z = np.asarray(phi, dtype=float), np.asarray(z, dtype=float)
    _, b, c = coefficients(np.linalg.norm(phi, axis=-1))
    phi_z = cross(phi, z)
    return z - b[..., None] * phi_z + c[..., None] * cross(phi, phi_z)


def right_jacobian_inverse_times(phi: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``J_r(phi)^-1 z = z + phi x z / 2 + D phi x (phi x z)`` (``D`` of :func:`coefficient_d`)."""
    phi, z = np.asarray(phi, dtype=float), np.asarray(z, dtype=float)
    d = coefficient_d(np.linalg.norm(phi, axis=-1))
    phi_z = cross(phi, z)
    return z + 0.5 * phi_z + d[..., None] * cross(phi, phi_z)


def right_jacobian_derivative(phi: np.ndarray, psi: np.ndarray, z: np.ndarray, scalars: tuple[np.ndarray, ...] | None = None) -> np.ndarray:
    """``dJ_r(phi)[psi] z``, the change of ``J_r(phi) z = z - B phi x z + C phi x (phi x z)`` as
    ``phi`` moves along ``psi``::

        -B1 (phi.psi) phi x z - B psi x z + C1 (phi.psi) phi x (phi x z) + C (psi x (phi x z) + phi x (psi x z))

    ``scalars``: :func:`jacobian_coefficients` of ``|phi|``, when the caller has them.
    """
    phi, psi, z = (np.asarray(a, dtype=float) for a in (phi, psi, z))
    b, c, b1, c1, _, _ = jacobian_coefficients(np.linalg.norm(phi, axis=-1)) if scalars is None else scalars
    dot = np.sum(phi * psi, axis=-1, keepdims=True)
    phi_z, psi_z = cross(phi, z), cross(psi, z)
    return -b1 * dot * phi_z - b * psi_z + c1 * dot * cross(phi, phi_z) + c * (cross(psi, phi_z) + cross(phi, psi_z))


def right_jacobian_second_derivative(phi: np.ndarray, r: np.ndarray, psi: np.ndarray, z: np.ndarray,
                                     scalars: tuple[np.ndarray, ...] | None = None) -> np.ndarray:
    """``d^2 J_r(phi)[r, psi] z``, the mixed second derivative (symmetric in ``r`` and ``psi``) of
    ``J_r(phi) z`` (``docs/math.md`` section 2.4); ``scalars`` as for
    :func:`right_jacobian_derivative`."""
    phi, r, psi, z = (np.asarray(a, dtype=float) for a in (phi, r, psi, z))
    b, c, b1, c1, b2, c2 = jacobian_coefficients(np.linalg.norm(phi, axis=-1)) if scalars is None else scalars
    dot = lambda x, y: np.sum(x * y, axis=-1, keepdims=True)  # noqa: E731
    phi_r, phi_psi, r_psi = dot(phi, r), dot(phi, psi), dot(r, psi)
    phi_z, psi_z, r_z = cross(phi, z), cross(psi, z), cross(r, z)
    return (-(b2 * phi_r * phi_psi + b1 * r_psi) * phi_z - b1 * (phi_psi * r_z + phi_r * psi_z)
            + (c2 * phi_r * phi_psi + c1 * r_psi) * cross(phi, phi_z)
            + c1 * phi_psi * (cross(r, phi_z) + cross(phi, r_z)) + c1 * phi_r * (cross(psi, phi_z) + cross(phi, psi_z))
            + c * (cross(psi, r_z) + cross(r, psi_z)))


def exp(phi: np.ndarray) -> np.ndarray:
    """Rotation matrix ``exp(hat(phi)) = cos(t) I + A hat(phi) + B phi phi^T`` (Rodrigues)."""
    phi = np.asarray(phi, dtype=float)
    theta = np.linalg.norm(phi, axis=-1)
    a, b, _ = coefficients(theta)
    eye = np.eye(3)
    return (
        np.cos(theta)[..., None, None] * eye
        + a[..., None, None] * hat(phi)
        + b[..., None, None] * phi[..., :, None] * phi[..., None, :]
    )


def log(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix, with angle in ``[0, pi]``.

    At exactly ``pi`` both ``+pi a`` and ``-pi a`` are logs; which one is returned is an accident of
    rounding, so callers that care (a 180-degree segment) choose the sign themselves.
    """
    return rotvec_from_quat(quat_from_matrix(rotation))


def quat_from_matrix(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(x, y, z, w)`` with ``w >= 0`` by Shepperd's rule.

    Of the four algebraically equal formulas, each row uses the one whose pivot (``1 + trace`` or
    ``1 - trace + 2 R_ii``) is largest, so none divides by a small number.
    """
    r = np.asarray(rotation, dtype=float)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = (
        (r[..., i, 0], r[..., i, 1], r[..., i, 2]) for i in range(3)
    )
    trace = r00 + r11 + r22
    choice = np.argmax(np.stack([r00, r11, r22, trace], -1), axis=-1)
    candidates = (
        (1.0 - trace + 2.0 * r00, r10 + r01, r20 + r02, r21 - r12),
        (r01 + r10, 1.0 - trace + 2.0 * r11, r21 + r12, r02 - r20),
        (r02 + r20, r12 + r21, 1.0 - trace + 2.0 * r22, r10 - r01),
        (r21 - r12, r02 - r20, r10 - r01, 1.0 + trace),
    )
    q = np.empty(r.shape[:-2] + (4,))
    for component in range(4):
        q[..., component] = np.choose(choice, [c[component] for c in candidates])
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:] < 0.0, -q, q)


def matrix_from_quat(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix of a quaternion ``(x, y, z, w)``; the quaternion is normalised first."""
    q = np.asarray(quat, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def rotvec_from_quat(quat: np.ndarray) -> np.ndarray:
    """Rotation vector of a unit quaternion: ``theta = 2 atan2(|v|, |w|)``, ``phi = theta v / sin(theta/2)``."""
    q = np.asarray(quat, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(q[..., 3:] < 0.0, -q, q)
    v = q[..., :3]
    return rotvec_scale(np.linalg.norm(v, axis=-1), q[..., 3])[..., None] * v


def rotvec_scale(sin_half: np.ndarray, cos_half: np.ndarray) -> np.ndarray:
    """``theta / sin(theta / 2)`` of quaternions with ``|v| = sin_half`` and ``|w| = cos_half``, ``theta =
    2 atan2(|v|, |w|)`` in ``[0, pi]``: the rotation vector is this times ``v`` (below
    :data:`TAYLOR_ROTVEC`, by its Taylor series ``2 + theta^2 / 12 + 7 theta^4 / 2880``)."""
    theta = 2.0 * np.arctan2(sin_half, cos_half)
    small = theta <= TAYLOR_ROTVEC
    theta2 = theta * theta
    return np.where(small, 2.0 + theta2 / 12.0 + 7.0 * theta2 * theta2 / 2880.0, theta / np.where(small, 1.0, sin_half))


def continuous_quats(quat: np.ndarray) -> np.ndarray:
    """Flip signs along the first axis so that neighbouring quaternions have ``q_i . q_{i+1} >= 0``.

    ``q`` and ``-q`` are one rotation, but a consumer that blends neighbours (glTF LINEAR slerp,
    a video editor) would take the long way round at a flip.
    """
    q = np.asarray(quat, dtype=float)
    if len(q) < 2:
        return q.copy()
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    signs = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
    out = q.copy()
    out[1:] *= signs[:, None]
    return out


_AXIS = {"x": 0, "y": 1, "z": 2}


def from_euler(order: str, angles: np.ndarray, degrees: bool = True) -> np.ndarray:
    """Rotation matrix from Euler angles, with scipy's meaning of ``order``.

    Lower case (``"xyz"``) is extrinsic: rotate about the fixed world axes x, then y, then z, so
    ``R = Rz @ Ry @ Rx``. Upper case (``"XYZ"``) is intrinsic: about the moving axes, ``R = Rx @ Ry @ Rz``.
    ``order`` has 1 to 3 axes, neighbours distinct; ``angles`` has one angle per axis (a scalar
    for one axis), with a leading batch shape.
    """
    lower = order.lower()
    if (not (order.islower() or order.isupper()) or not 1 <= len(order) <= 3 or set(lower) - set("xyz")
            or any(a == b for a, b in zip(lower, lower[1:]))):
        raise ValueError(f"order must be 1 to 3 of x, y, z, all lower or all upper case, neighbours different, not {order!r}")
    angles = np.asarray(angles, dtype=float)
    if len(order) == 1 and (angles.ndim == 0 or angles.shape[-1] != 1):
        angles = angles[..., None]
    if degrees:
        angles = np.deg2rad(angles)
    elementary = [exp(np.eye(3)[_AXIS[axis.lower()]] * angles[..., i, None]) for i, axis in enumerate(order)]
    result = elementary[0]
    for r in elementary[1:]:
        result = r @ result if order.islower() else result @ r
    return result


def project(matrix: np.ndarray) -> np.ndarray:
    """Nearest rotation in the Frobenius norm (the orthogonal polar factor), by SVD with a det fix."""
    u, _, vt = np.linalg.svd(np.asarray(matrix, dtype=float))
    det = np.linalg.det(u @ vt)
    u = u.copy()
    u[..., :, 2] *= np.where(det < 0.0, -1.0, 1.0)[..., None]
    return u @ vt


def orthonormality_error(matrix: np.ndarray) -> np.ndarray:
    """``|R^T R - I|_F``: zero for a rotation (or a reflection; check the determinant too)."""
    m = np.asarray(matrix, dtype=float)
    return np.linalg.norm(np.swapaxes(m, -1, -2) @ m - np.eye(3), axis=(-2, -1))
