"""What every interpolation method provides."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Method(ABC):
    """A space of camera poses with its geodesics.

    Poses come in as camera-to-world matrices in OpenGL axes and are encoded as the method's
    points (a pose matrix, or for ``linear`` the world-to-camera matrix it lerps). A segment from
    point ``a`` to point ``b`` has a tangent ``v`` with ``geodesic(a, v, 1) == b``.
    """

    name: str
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
    def tangents(self, points: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Tangent of each segment ``points[k] -> points[k + 1]``, shape ``(K - 1, d)``."""

    @abstractmethod
    def geodesic(self, start: np.ndarray, tangent: np.ndarray, s: np.ndarray, segment: np.ndarray | None = None) -> np.ndarray:
        """Points ``s`` of the way along ``tangent[k]`` from ``start[k]``, ``k = segment``."""
