"""The core: keyframes in, a dense camera path out."""

from __future__ import annotations

import numpy as np

from camlie.curves import get_curve
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.methods import get_method
from camlie.path import CameraPath
from camlie import axes as axes_mod, timing


def interpolate(
    keys: Keyframes,
    frames: int | None = None,
    *,
    fps: float | None = None,
    duration: float | None = None,
    method: str = "lie",
    curve: str = "piecewise",
    axes: str | None = None,
) -> CameraPath:
    """Interpolate ``keys`` into a dense path.

    ``frames`` evenly spaced frames from the first key to the last (both exactly), or ``fps``
    frames per second (default 30); ``duration`` spreads keys without times evenly over that many
    seconds. ``method`` is ``lie`` (screw motions in SE(3), the default), ``quaternion`` (slerp and
    lerp) or ``linear`` (matrix lerp, not rigid). The path's poses use the keys' camera axes unless
    ``axes`` says otherwise. Frames at a key's time reproduce that key exactly.
    """
    if axes is not None and axes not in axes_mod.AXES:
        raise InputError(f"unknown axes {axes!r}; choose one of {', '.join(axes_mod.AXES)}")
    solver = get_method(method)
    evaluate = get_curve(curve)
    key_times = timing.key_times(keys.times, len(keys), duration)
    times = timing.sample_times(key_times, frames, fps)
    gl_poses = axes_mod.convert_poses(keys.poses, keys.axes, "opengl")
    points = solver.encode(gl_poses)
    out = evaluate(solver, points, key_times, times, keys.up)

    at = np.minimum(np.searchsorted(key_times, times), len(key_times) - 1)
    on_key = key_times[at] == times
    out[on_key] = points[at[on_key]]
    poses, raw = solver.decode(out)
    poses[on_key] = gl_poses[at[on_key]]

    fov = None if keys.fov is None else np.interp(times, key_times, keys.fov)
    path = CameraPath(times=times, poses=poses, fov=fov, axes="opengl", method=method, curve=curve, raw_extrinsics=raw)
    return path.to_axes(axes or keys.axes)
