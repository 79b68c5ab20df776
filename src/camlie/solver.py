"""The core: keyframes in, a dense camera path out.

The steps, each in its own module: the keys' :class:`~camlie.timing.Schedule` (times, holds,
``--timing``, the loop's closing leg); the frame times; the clock bent by ``--ease``; the motion
time, standing still during holds; with ``--speed constant``, the knot times that cover equal
lengths of the curve; the curve (:mod:`camlie.curves`) through the method's points
(:mod:`camlie.methods`); and the orientation mode (:mod:`camlie.orient`).
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from camlie import axes as axes_mod
from camlie import se3
from camlie import timing as clock
from camlie.curves import CURVE_NAMES, Shape, get_curve, smoothness
from camlie.errors import CamlieNotice, CamlieWarning, InputError, NotRigidWarning, option
from camlie.keyframes import Keyframes, look_at_rotations
from camlie.methods import Method, get_method
from camlie.orient import ORIENTS, aim
from camlie.path import CameraPath

SPEEDS = ("natural", "constant")
ENDS = ("natural", "chord")
ARC_SAMPLES = 1 << 18
"""Curve samples behind ``--speed constant``'s length-to-time table: 4096 per segment up to this
many in all (at least 16 per segment). Dense enough that the table's own structure stays below
what ``camlie compare`` resolves at the keys, so a re-timed path keeps its continuity class."""


def interpolate(
    keys: Keyframes,
    frames: int | None = None,
    *,
    fps: float | None = None,
    times: np.ndarray | None = None,
    duration: float | None = None,
    method: str = "lie",
    curve: str = "catmull-rom",
    timing: str = "given",
    length_scale: float | None = None,
    speed: str = "natural",
    ease: str = "none",
    loop: bool | None = None,
    loop_seconds: float | None = None,
    open_seam: bool = False,
    orient: str = "keys",
    tension: float = 0.0,
    continuity: float = 0.0,
    bias: float = 0.0,
    ends: str = "natural",
    axes: str | None = None,
) -> CameraPath:
    """Interpolate ``keys`` into a dense path.

    Frames: ``frames`` evenly spaced from the path's start to its end (both exactly), or ``fps``
    per second (default 30), or the clock ``times`` given. With none of these and keys that carry
    their file's frame rate (``keys.fps``, a nerfstudio camera path), the frames are the file's
    own: ``fps`` per second from the start, ``ceil(duration * fps)`` of them, the end (a loop's
    seam) one step after the last, as nerfstudio renders a path. ``duration`` spreads keys without
    times evenly over that many seconds.

    Shape: ``method`` ``lie`` (SE(3), the paper's), ``quaternion`` (slerp + lerp) or ``linear``
    (matrix lerp, not rigid); ``curve`` ``catmull-rom`` (C1, the default), ``c2`` (C2) or
    ``piecewise`` (the paper's C0 chaining), with Kochanek-Bartels ``tension``, ``continuity``,
    ``bias`` and ``c2``'s ``ends`` (``natural`` or ``chord``). ``loop`` closes the path back to the
    first key (default ``keys.loop``; a closing leg of ``loop_seconds``, else the keys' own
    ``keys.loop_seconds``, else the mean leg); ``open_seam`` leaves out the repeated last frame.

    Timing: ``timing`` ``given``, ``uniform``, ``chord`` or ``centripetal`` (legs in
    proportion to 1, ``d`` or ``sqrt d`` with ``d^2 = L^2 |phi|^2 + |t|^2``, ``L = length_scale``
    metres per radian, default from the keys); ``speed="constant"`` re-times the path by its length
    in that metric; ``ease`` ``smooth`` or ``smoother`` starts and stops gently. Keys may ``hold``.

    ``orient``: ``keys`` (the keys' orientations, interpolated), ``target`` (aim at the keys'
    ``look_at`` targets, interpolated) or ``path`` (look along the motion). The poses use the keys'
    camera axes unless ``axes`` says otherwise; with ``orient="keys"``, frames where the curve is
    at a key reproduce it.
    """
    _check_choice("axes", axes, axes_mod.AXES, allow_none=True)
    _check_choice("speed", speed, SPEEDS)
    _check_choice("ends", ends, ENDS)
    _check_choice("orient", orient, ORIENTS)
    _check_choice("curve", curve, CURVE_NAMES)
    solver = get_method(method)
    evaluate = get_curve(curve)
    _check_orientations(keys, orient)

    if loop is None:
        loop = keys.loop
    if loop and loop_seconds is None and timing == "given":
        loop_seconds = keys.loop_seconds
    count = len(keys)
    points = solver.encode(axes_mod.convert_poses(keys.poses, keys.axes, "opengl"))
    holds = np.zeros(count) if keys.holds is None else np.asarray(keys.holds, dtype=float)
    still = holds > 0
    if loop:
        if np.allclose(keys.poses[-1], keys.poses[0], rtol=0, atol=1e-12):
            warnings.warn(f"keyframe {count - 1} is keyframe 0 again, and {option('loop', True)} adds a closing leg after it; "
                          "drop the last key to close the loop once", CamlieWarning, stacklevel=2)
        points = np.concatenate([points, points[:1]])
        still = np.append(still, still[0])
    if length_scale is not None and not (np.isfinite(length_scale) and length_scale > 0):
        raise InputError(f"{option('length_scale')} must be a positive number of metres per radian, not {length_scale:g}")
    if length_scale is None and (timing in ("chord", "centripetal") or speed == "constant"):
        length_scale = clock.default_length_scale(keys.poses)
    distances = None
    if timing in ("chord", "centripetal"):
        assert length_scale is not None  # the default was set above
        distances = step_lengths(solver, points[:-1], points[1:], length_scale)
    plan = clock.schedule(keys.times, holds, count, duration=duration, timing=timing, distances=distances,
                           loop_seconds=loop_seconds, closed=loop)
    if times is None:
        times = frame_times(keys, plan.start, plan.end, frames, fps, open_seam=loop and open_seam).between(0)
    else:
        times = np.asarray(times, dtype=float)
    motion = plan.motion_time(clock.ease(times, plan.start, plan.end, ease))
    shape = Shape(tension, continuity, bias, ends, closed=loop, still=still)
    if speed == "constant":
        if still.any():
            k = int(np.flatnonzero(still)[0])
            raise InputError(f"{option('speed', 'constant')} keeps the camera moving, so it cannot rest at keyframe {k}'s 'hold'; drop one of the two")
        samples = min(4096 * (len(points) - 1), max(ARC_SAMPLES, 16 * (len(points) - 1)))
        assert length_scale is not None  # the default was set above
        motion, shares = clock.arc_length_knots(
            motion, plan.knots,
            lambda taus: step_lengths(solver, *_pairs(evaluate(solver, points, plan.knots, taus, keys.up, shape)), length_scale),
            samples, smoothness=smoothness(curve, shape), closed=loop)
        passed = plan.start + (plan.end - plan.start) * shares
    else:
        passed = plan.arrivals

    out = evaluate(solver, points, plan.knots, motion, keys.up, shape)
    at = np.minimum(np.searchsorted(plan.knots, motion), len(plan.knots) - 1)
    on_key = plan.knots[at] == motion
    out[on_key] = points[at[on_key]]
    with warnings.catch_warnings():
        if orient != "keys":  # the orientation is replaced below, so the frames end up rigid
            warnings.simplefilter("ignore", NotRigidWarning)
        poses, raw = solver.decode(out)
    poses[on_key] = axes_mod.convert_poses(keys.poses, keys.axes, "opengl")[at[on_key] % count]

    if orient != "keys":
        poses[:, :3, :3] = _orientations(orient, solver, evaluate, keys, points, plan, motion, poses, shape, times)
        raw = None
        at_keys = axes_mod.convert_poses(keys.poses, keys.axes, "opengl").copy()  # the path's keys: as the path looks there
        at_keys[:, :3, :3] = _orientations(orient, solver, evaluate, keys, points, plan, plan.knots[:count], at_keys, shape,
                                           plan.arrivals[:count])
        keys = replace(keys, poses=axes_mod.convert_poses(at_keys, "opengl", keys.axes), oriented=None)
    fov = None if keys.fov is None else np.interp(motion, plan.knots, np.append(keys.fov, keys.fov[0]) if loop else keys.fov)
    path = CameraPath(times=times, poses=poses, fov=fov, axes="opengl", method=method, curve=curve,
                      raw_extrinsics=raw, key_times=clock.unease(passed, plan.start, plan.end, ease),
                      length_scale=length_scale, size=keys.size, keys=keys)
    return path.to_axes(axes or keys.axes)


def frame_times(keys: Keyframes, start: float, end: float, frames: int | None = None, fps: float | None = None, *,
                open_seam: bool = False) -> clock.FrameTimes:
    """The frame times of :func:`interpolate` over ``[start, end]``, made a piece at a time: ``frames``
    evenly, or ``fps`` per second; with neither, the keys' file's own frames where it has a frame
    rate (``keys.fps``, with a notice), else 30 per second. ``open_seam`` (a loop's) leaves out
    the last frame; with ``frames``, the ``frames`` are then evenly spaced up to one step before the end."""
    span = np.array([start, end])
    if frames is None and fps is None and keys.fps is not None:  # the file's own frames
        steps = max(2, int(np.ceil((end - start) * keys.fps * (1 - 1e-12))))
        own = clock.frame_grid(span, fps=keys.fps).head(steps)
        warnings.warn(f"frames at the keys' file's {keys.fps:g} fps, as nerfstudio renders them: {steps} over "
                      f"{end - start:g} s, the end one step after the last ({option('frames')} or "
                      f"{option('fps')} for others)", CamlieNotice, stacklevel=3)
        return own
    if open_seam and frames is not None:  # n frames, the seam's step after the last
        return clock.frame_grid(span, frames + 1, None).head(frames)
    grid = clock.frame_grid(span, frames, fps)
    return grid.head(len(grid) - 1) if open_seam else grid


def step_lengths(method: Method, a: np.ndarray, b: np.ndarray, length_scale: float) -> np.ndarray:
    """Lengths ``sqrt(L^2 |phi|^2 + |t|^2)`` of the steps from points ``a`` to ``b``: the screw
    ``(rho, phi)`` for ``lie``; the centre's displacement and the rotation angle for the others
    (``linear`` on the nearest rigid poses)."""
    if not method.rigid:
        a, b = (_nearest_rigid(x) for x in (a, b))
        method = get_method("quaternion")
    v = method.log(a, b)
    return np.sqrt(length_scale**2 * np.einsum("ij,ij->i", v[:, 3:], v[:, 3:]) + np.einsum("ij,ij->i", v[:, :3], v[:, :3]))


def _nearest_rigid(points: np.ndarray) -> np.ndarray:
    """The rigid poses nearest to the inverses of ``linear``'s world-to-camera matrices."""
    return se3.nearest_rigid(np.linalg.inv(points))


def _pairs(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return points[:-1], points[1:]


def _orientations(orient: str, solver: Method, evaluate, keys: Keyframes, points: np.ndarray, plan: clock.Schedule,
                  motion: np.ndarray, poses: np.ndarray, shape: Shape, times: np.ndarray) -> np.ndarray:
    """The rotations of ``target`` (aim at the interpolated targets) or ``path`` (look ahead)."""
    centres = poses[:, :3, 3]
    if orient == "target":
        assert keys.targets is not None  # _check_orientations refused keys without targets
        targets = keys.targets if not shape.closed else np.vstack([keys.targets, keys.targets[:1]])
        flat = get_method("quaternion")
        target_points = se3.compose(np.eye(3), targets)
        aims = evaluate(flat, target_points, plan.knots, motion, keys.up, shape)[:, :3, 3]
        return aim(centres, aims, keys.up, times, "the direction to the target")
    if shape.is_still(len(points)).any():
        k = int(np.flatnonzero(shape.is_still(len(points)))[0])
        raise InputError(f"{option('orient', 'path')} looks along the motion, but the camera rests at keyframe {k} "
                         f"('hold'), where it has no direction; drop the hold or use {option('orient', 'keys')} or "
                         f"{option('orient', 'target')}")
    span = plan.knots[-1] - plan.knots[0]
    step = 1e-6 * span
    if shape.closed:  # round the seam: the same direction at the last frame as at the first
        ahead = plan.knots[0] + np.mod(motion + step - plan.knots[0], span)
        behind = plan.knots[0] + np.mod(motion - step - plan.knots[0], span)
    else:
        ahead = np.clip(motion + step, plan.knots[0], plan.knots[-1])
        behind = np.clip(motion - step, plan.knots[0], plan.knots[-1])
    centre = lambda tau: _centres(solver, evaluate(solver, points, plan.knots, tau, keys.up, shape))  # noqa: E731
    velocity = centre(ahead) - centre(behind)
    return aim(centres, centres + velocity, keys.up, times, "the velocity (the camera stops there)")


def _centres(method: Method, points: np.ndarray) -> np.ndarray:
    return (_nearest_rigid(points) if not method.rigid else points)[:, :3, 3]


def _check_orientations(keys: Keyframes, orient: str) -> None:
    if orient == "keys" and keys.oriented is not None and not keys.oriented.all():
        missing = np.flatnonzero(~keys.oriented)
        raise InputError(
            f"keyframe{'s' if len(missing) > 1 else ''} {', '.join(map(str, missing[:8]))} "
            f"{'have' if len(missing) > 1 else 'has'} a position but no orientation: add one of 'quaternion', "
            f"'euler', 'rotvec', 'rotation' or 'look_at', or let the camera look along its motion with {option('orient', 'path')}")
    if orient == "target":
        targets = keys.targets
        if targets is None or np.isnan(targets[:, 0]).any():
            missing = np.arange(len(keys)) if targets is None else np.flatnonzero(np.isnan(targets[:, 0]))
            raise InputError(
                f"{option('orient', 'target')} aims at the keys' 'look_at' targets, but keyframe{'s' if len(missing) > 1 else ''} "
                f"{', '.join(map(str, missing[:20]))} {'have' if len(missing) > 1 else 'has'} none; give every key a look_at")
        level = look_at_rotations(keys.positions, targets, keys.up, keys.axes)
        rolled = np.flatnonzero(np.abs(level - keys.poses[:, :3, :3]).max(axis=(1, 2)) > 1e-9)
        if len(rolled):
            warnings.warn(
                f"{option('orient', 'target')} keeps the camera level with the world up, so the roll of keyframe"
                f"{'s' if len(rolled) > 1 else ''} {', '.join(map(str, rolled[:20]))} (its own 'up') is not kept",
                CamlieWarning, stacklevel=3)
    if orient == "path" and (keys.oriented is None or keys.oriented.any()):
        warnings.warn(f"{option('orient', 'path')} ignores the keys' orientations: the camera looks along its motion",
                      CamlieWarning, stacklevel=3)


def _check_choice(name: str, value: object, choices: tuple[str, ...], allow_none: bool = False) -> None:
    if (value is None and allow_none) or value in choices:
        return
    raise InputError(f"unknown {option(name)} {value!r}; choose one of {', '.join(choices)}")
