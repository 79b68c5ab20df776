"""Orientation modes: where the camera looks, other than along the keys' own orientations.

- ``target``: at the keys' ``look_at`` targets, themselves interpolated between keys by the same
  curve, so an orbit around an object stays centred on it between keys, not only at them;
- ``path``: along its direction of motion (follow-path).

Both keep the camera level with the world up (its x axis horizontal) and its centre exactly on the
curve, so every frame is rigid whatever the method. :func:`aim_rates` gives the aimed camera's
angular velocity and acceleration from the derivatives of the direction it looks along.
"""

from __future__ import annotations

import numpy as np

from camlie import so3
from camlie.choices import ORIENTS as ORIENTS  # the modes' names, defined in camlie.choices
from camlie.errors import InputError, frame_number, shown_time
from camlie.keyframes import look_at_rotations


def aim(centres: np.ndarray, targets: np.ndarray, up: np.ndarray, times: np.ndarray, what: str,
        scale: float | None = None) -> np.ndarray:
    """OpenGL camera-to-world rotations of cameras at ``centres`` looking towards ``targets``.

    A frame whose direction is zero (under ``1e-9`` of ``scale``, the directions' typical length,
    by default their median here) or straight along ``up`` has no level orientation: an
    :class:`InputError` names its time. ``what`` says what the direction is, for that message.
    """
    forward = targets - centres
    size = np.linalg.norm(forward, axis=-1)
    stopped = size <= 1e-9 * max(float(np.median(size)) if scale is None else scale, 1e-300)
    if np.any(stopped):
        i = int(np.flatnonzero(stopped)[0])
        raise InputError(f"at t = {shown_time(times[i])} s (frame {frame_number(i)}) {what} is zero, so the camera has no direction to look along")
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    vertical = np.linalg.norm(np.cross(forward / size[:, None], up), axis=-1) < 1e-9
    if np.any(vertical):
        i = int(np.flatnonzero(vertical)[0])
        raise InputError(f"at t = {shown_time(times[i])} s (frame {frame_number(i)}) {what} is straight along the world up, so the camera cannot be kept level")
    return look_at_rotations(centres, targets, up, "opengl")


def aim_rates(forward: np.ndarray, d_forward: np.ndarray, dd_forward: np.ndarray | None, up: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """The level camera looking along ``forward`` ``(N, 3)`` as it changes at ``d_forward`` (and
    ``dd_forward``): its OpenGL camera-to-world rotations ``R``, body angular velocity
    ``omega = vee(R^T R')`` and, with ``dd_forward``, ``omega' = vee(R^T R'')``.

    ``R = [r, y, -n]`` with ``n = unit(forward)``, ``r = unit(n x up)`` and ``y = r x n`` (as
    :func:`aim`), each column differentiated in closed form through :func:`_unit_rates`.
    """
    up = np.broadcast_to(np.asarray(up, dtype=float) / np.linalg.norm(up), forward.shape)
    second = dd_forward is not None
    n, dn, ddn = _unit_rates(forward, d_forward, np.zeros_like(forward) if dd_forward is None else dd_forward)
    r, dr, ddr = _unit_rates(np.cross(n, up), np.cross(dn, up), np.cross(ddn, up))
    y, dy = np.cross(r, n), np.cross(dr, n) + np.cross(r, dn)
    rotation = np.stack([r, y, -n], -1)
    omega = so3.vee(np.swapaxes(rotation, -1, -2) @ np.stack([dr, dy, -dn], -1))
    if not second:
        return rotation, omega, None
    ddy = np.cross(ddr, n) + 2 * np.cross(dr, dn) + np.cross(r, ddn)
    return rotation, omega, so3.vee(np.swapaxes(rotation, -1, -2) @ np.stack([ddr, ddy, -ddn], -1))


def _unit_rates(v: np.ndarray, dv: np.ndarray, ddv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n = v / |v|`` and its derivatives: with ``r = |v|``, ``r' = n . v'``,
    ``r'' = (|v'|^2 + v . v'' - r'^2) / r``, ``n' = (v' - r' n) / r``, ``n'' = (v'' - r'' n - 2 r' n') / r``."""
    r = np.linalg.norm(v, axis=-1, keepdims=True)
    n = v / r
    dr = np.sum(n * dv, axis=-1, keepdims=True)
    ddr = (np.sum(dv * dv, axis=-1, keepdims=True) + np.sum(v * ddv, axis=-1, keepdims=True) - dr * dr) / r
    dn = (dv - dr * n) / r
    return n, dn, (ddv - ddr * n - 2 * dr * dn) / r
