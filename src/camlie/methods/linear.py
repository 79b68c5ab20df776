"""``linear``: the paper's baseline, element-wise lerp of world-to-camera matrices.

``E(s) = (1 - s) E0 + s E1`` (the paper's ``M0 + s (T - I) M0``). The result is not rigid: its
rotation part shrinks and shears between the keys (the paper's Fig. 1(a)), and at 180 degrees it
passes through a singular matrix. Poses are the matrix inverses of ``E(s)``.
"""

from __future__ import annotations

import numpy as np

from camlie import se3, so3
from camlie.errors import InputError, option, shown_time
from camlie.methods.base import Jet, Method


class Linear(Method):
    name = "linear"
    dim = 16
    rigid = False

    def log(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return (b - a).reshape(np.shape(a)[:-2] + (16,))

    def exp(self, a: np.ndarray, v: np.ndarray) -> np.ndarray:
        return a + v.reshape(v.shape[:-1] + (4, 4))

    def encode(self, poses: np.ndarray) -> np.ndarray:
        return se3.inverse(poses)

    def decode(self, points: np.ndarray, times: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
        """Poses ``E^-1``; a singular ``E`` (keys half a turn apart) has none and is refused, naming
        its time when ``times`` are given."""
        singular = np.abs(np.linalg.det(points[:, :3, :3])) < 1e-12
        if np.any(singular):
            frame = int(np.flatnonzero(singular)[0])
            where = f"frame {frame}" if times is None else f"t = {shown_time(times[frame])} s"
            raise InputError(
                f"method 'linear' lerps the matrices through a singular one at {where} (keys half a turn apart), "
                f"so that frame has no camera pose; use {option('method', 'lie')} or {option('method', 'quaternion')}, "
                "or add a key in between")
        return np.linalg.inv(points), points

    def right_jacobian_times(self, v: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The space is flat: ``J_r = I``."""
        return np.broadcast_to(z, np.broadcast_shapes(np.shape(v), np.shape(z)))

    right_jacobian_inverse_times = right_jacobian_times

    def body_twist(self, jet: Jet) -> tuple[np.ndarray, np.ndarray]:
        """For the pose ``P = E^-1`` (not rigid): ``Omega = P^-1 P' = -E' E^-1`` and
        ``Omega' = -E'' E^-1 + (E' E^-1)^2``, read as ``(Omega[:3, 3], vee(Omega[:3, :3]))``, the
        translation column and the vector of the skew-symmetric part of the 3x3 block (the body
        twist when ``E`` is rigid; ``docs/math.md`` section 3.6)."""
        inverse = np.linalg.inv(jet.point)
        shape = jet.point.shape
        velocity = jet.rate.reshape(shape) @ inverse
        omega = -velocity
        change = -jet.accel.reshape(shape) @ inverse + velocity @ velocity
        return _vee(omega), _vee(change)

    def tangents(self, points: np.ndarray, up: np.ndarray) -> np.ndarray:
        return self.log(points[:-1], points[1:])

    def geodesic(self, start: np.ndarray, tangent: np.ndarray, s: np.ndarray, segment: np.ndarray | None = None) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        start = start if segment is None else start[segment]
        tangent = tangent if segment is None else tangent[segment]
        return start + s[..., None, None] * tangent.reshape(tangent.shape[:-1] + (4, 4))


def _vee(matrix: np.ndarray) -> np.ndarray:
    """``(M[:3, 3], vee(M[:3, :3]))``: a 4x4 matrix read as a twist, the 3x3 block's skew part only."""
    return np.concatenate([matrix[..., :3, 3], so3.vee(matrix[..., :3, :3])], -1)
