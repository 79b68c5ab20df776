"""A dense camera path: the frames that camlie computes and writes."""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from camlie import axes as axes_mod
from camlie import se3, so3
from camlie.errors import shown_span, shown_tags

if TYPE_CHECKING:
    from camlie.keyframes import Keyframes


@dataclass(frozen=True, eq=False)
class CameraPath:
    """Frames of a camera path.

    ``times`` ``(N,)`` seconds; ``poses`` ``(N, 4, 4)`` camera-to-world in camera ``axes``;
    ``fov`` ``(N,)`` vertical degrees or ``None``. A non-rigid method (``linear``) also keeps its raw
    world-to-camera matrices in ``raw_extrinsics``, and its ``poses`` are their exact inverses.
    ``key_times`` are the moments the camera passes each key (with ``--speed constant`` or an ease,
    generally between frames), or ``None`` when not known (a path read from a file);
    ``length_scale`` the metres per radian its timing used, where it used one; ``size`` the
    ``(width, height)`` of the images of the keys' capture, if known (the default render size);
    ``keys`` the keyframes the path was interpolated through, or ``None`` (a path read from a file).
    """

    times: np.ndarray
    poses: np.ndarray
    fov: np.ndarray | None = None
    axes: str = "opengl"
    method: str = "lie"
    curve: str = "piecewise"
    raw_extrinsics: np.ndarray | None = None
    key_times: np.ndarray | None = None
    length_scale: float | None = None
    size: tuple[int, int] | None = None
    keys: "Keyframes | None" = None

    def __len__(self) -> int:
        return len(self.times)

    def __repr__(self) -> str:
        """``CameraPath(400 frames, 0 to 13.3 s, lie catmull-rom, axes opengl)``, plus ``fov`` and
        the image size where the path has them: a summary, not the arrays."""
        n = len(self.times)
        parts = [f"{n} frame{'' if n == 1 else 's'}"]
        if n:
            parts.append(shown_span(self.times[0], self.times[-1]))
        parts += [f"{self.method} {self.curve}", f"axes {self.axes}"]
        return f"CameraPath({', '.join(parts + shown_tags(self.fov, self.size))})"

    @property
    def rigid(self) -> bool:
        return self.raw_extrinsics is None

    @property
    def positions(self) -> np.ndarray:
        """Camera centres ``(N, 3)`` (for a non-rigid frame, the point its extrinsic maps to 0)."""
        return self.poses[:, :3, 3]

    @cached_property
    def rotations(self) -> np.ndarray:
        """Camera-to-world rotations ``(N, 3, 3)``; for a non-rigid path the nearest rotations
        (polar decomposition)."""
        block = self.poses[:, :3, :3]
        return block if self.rigid else so3.project(block)

    @cached_property
    def quaternions(self) -> np.ndarray:
        """Camera-to-world unit quaternions ``(N, 4)``, ``(x, y, z, w)``, sign-continuous."""
        return so3.continuous_quats(so3.quat_from_matrix(self.rotations))

    @cached_property
    def extrinsics(self) -> np.ndarray:
        """World-to-camera matrices ``(N, 4, 4)``: the raw ones of a non-rigid method, else the
        rigid inverses of ``poses``."""
        return se3.inverse(self.poses) if self.raw_extrinsics is None else self.raw_extrinsics

    def to_axes(self, axes: str) -> "CameraPath":
        """The same path with poses in other camera axes (see :mod:`camlie.axes`)."""
        if axes == self.axes:
            return self
        raw = None if self.raw_extrinsics is None else axes_mod.convert_extrinsics(self.raw_extrinsics, self.axes, axes)
        converted = replace(self, poses=axes_mod.convert_poses(self.poses, self.axes, axes), axes=axes, raw_extrinsics=raw)
        if "quaternions" in self.__dict__:  # q * (1, 0, 0, 0): the half turn about x, keeping signs continuous
            x, y, z, w = self.quaternions.T
            converted.__dict__["quaternions"] = np.stack([w, z, -y, -x], -1)
        return converted
