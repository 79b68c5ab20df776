"""What every interpolation method provides."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Method(ABC):
    """A space of camera poses with its geodesics, as the curves need it.

    Poses come in as camera-to-world matrices in OpenGL axes and are encoded as the method's
    points (a pose matrix, or for ``linear`` the world-to-camera matrix it lerps). Tangents are
    vectors of ``dim`` numbers at a point: ``exp(a, log(a, b)) == b``, and the geodesic from ``a``
    along ``v`` is ``exp(a, s v)``. ``right_jacobian(v)`` maps the rate of a moving tangent
    ``p(t)`` to the velocity of ``exp(a, p(t))`` (the identity in a flat space).
    """

    name: str
    dim: int
    rigid: bool = True
    """Whether every output is a rigid transform."""

    def encode(self, poses: np.ndarray) -> np.ndarray:
        """The method's points for camera-to-world poses ``(K, 4, 4)``."""
        return np.asarray(poses, dtype=float)

    def decode(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Camera-to-world poses of points, and the raw world-to-camera matrices when the method
        has them (``linear``), else ``None``."""
        return points, None

    @abstractmethod
    def log(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Tangent at ``a`` whose geodesic reaches ``b`` at ``s = 1`` (stacks of points)."""

    @abstractmethod
    def exp(self, a: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The point reached from ``a`` along tangent ``v``."""

    def exp_at(self, start: np.ndarray, v: np.ndarray, segment: np.ndarray) -> np.ndarray:
        """``exp(start[segment], v)``: per-sample tangents from per-segment points."""
        return self.exp(start[segment], v)

    def right_jacobian(self, v: np.ndarray) -> np.ndarray:
        """``J_r(v)``, shape ``(..., dim, dim)``."""
        return np.broadcast_to(np.eye(self.dim), np.shape(v)[:-1] + (self.dim, self.dim))

    def right_jacobian_inverse(self, v: np.ndarray) -> np.ndarray:
        """``J_r(v)^-1``."""
        return self.right_jacobian(v)

    def between(self, a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The points ``u`` of the way along the geodesics from ``a`` to ``b`` (per sample)."""
        return self.exp(a, np.asarray(u, dtype=float)[..., None] * self.log(a, b))

    @abstractmethod
    def tangents(self, points: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Tangent of each segment ``points[k] -> points[k + 1]``, shape ``(K - 1, d)``."""

    @abstractmethod
    def geodesic(self, start: np.ndarray, tangent: np.ndarray, s: np.ndarray, segment: np.ndarray | None = None) -> np.ndarray:
        """Points ``s`` of the way along ``tangent[k]`` from ``start[k]``, ``k = segment``."""
