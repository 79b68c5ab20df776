"""Orientation modes: where the camera looks, other than along the keys' own orientations.

- ``target``: at the keys' ``look_at`` targets, themselves interpolated between keys by the same
  curve, so an orbit around an object stays centred on it between keys, not only at them;
- ``path``: along its direction of motion (follow-path).

Both keep the camera level with the world up (its x axis horizontal) and its centre exactly on the
curve, so every frame is rigid whatever the method.
"""

from __future__ import annotations

import numpy as np

from camlie.errors import InputError, frame_number, shown_time
from camlie.keyframes import look_at_rotations

ORIENTS = ("keys", "target", "path")


def aim(centres: np.ndarray, targets: np.ndarray, up: np.ndarray, times: np.ndarray, what: str) -> np.ndarray:
    """OpenGL camera-to-world rotations of cameras at ``centres`` looking towards ``targets``.

    A frame whose direction is zero or straight along ``up`` has no level orientation: an
    :class:`InputError` names its time. ``what`` says what the direction is, for that message.
    """
    forward = targets - centres
    size = np.linalg.norm(forward, axis=-1)
    stopped = size <= 1e-9 * max(float(np.median(size)), 1e-300)
    if np.any(stopped):
        i = int(np.flatnonzero(stopped)[0])
        raise InputError(f"at t = {shown_time(times[i])} s (frame {frame_number(i)}) {what} is zero, so the camera has no direction to look along")
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    vertical = np.linalg.norm(np.cross(forward / size[:, None], up), axis=-1) < 1e-9
    if np.any(vertical):
        i = int(np.flatnonzero(vertical)[0])
        raise InputError(f"at t = {shown_time(times[i])} s (frame {frame_number(i)}) {what} is straight along the world up, so the camera cannot be kept level")
    return look_at_rotations(centres, targets, up, "opengl")
