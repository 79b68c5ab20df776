"""The core: keyframes in, a fitted camera path out, evaluated at any time.

A :class:`CameraSpline` is fitted once from the keys and the path's options; the steps, each in its
own module: the keys' :class:`~camlie.timing.Schedule` (times, holds, ``timing``, the loop's
closing leg); the clock bent by ``ease``; the motion time, standing still during holds; with
``speed="constant"``, the knot times that cover equal lengths of the curve (a table made once);
the curve (:mod:`camlie.curves`) through the method's points (:mod:`camlie.methods`); and the
orientation mode (:mod:`camlie.orient`). :func:`interpolate` is the spline sampled once.

Calling the spline evaluates it: ``spline(times)`` is a :class:`~camlie.path.CameraPath`,
``spline(times, order=1)`` the body twist rate ``vee(P^-1 dP/dt)`` per second ``(N, 6)``
(translation first, in the poses' own camera axes) and ``order=2`` its time derivative, both in
closed form (docs/math.md section 7).
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from typing import Any, Literal, overload

import numpy as np

from camlie import axes as axes_mod
from camlie import se3, so3
from camlie import timing as clock
from camlie.choices import ENDS as ENDS  # the choices' values, defined in camlie.choices
from camlie.choices import SPEEDS as SPEEDS
from camlie.choices import OVERSHOOTS, Overshoot
from camlie.choices import Axes, CurveName, Ease, Ends, Extrapolate, MethodName, Orient, Speed, Timing
from camlie.curves import CURVE_NAMES, Curve, Shape, smoothness
from camlie.curves.legs import fit_legs
from camlie.channels import KeyChannels
from camlie.dolly import Dolly, fit_dolly
from camlie.easing import key_eases, leg_clocks, leg_kinds
from camlie.errors import CamlieNotice, CamlieWarning, InputError, NotRigidWarning, frame_number, option
from camlie.keyframes import Keyframes, depths_in_front, look_at_rotations, roll_rotations
from camlie.lens import DEFAULT_SENSOR, depths
from camlie.pinhole import DEFAULT_SIZE
from camlie.methods import Method, get_method
from camlie.methods.base import Jet
from camlie.orient import ORIENTS, aim, aim_rates
from camlie.path import CameraPath, PathFrames
from camlie.shake import Shake, ShakeNoise, offsets, shaken

ARC_SAMPLES = 1 << 18
"""Curve samples behind ``speed="constant"``'s length-to-time table: 4096 per segment up to this
many in all (at least 16 per segment). Dense enough that the table's own structure stays below
what ``camlie compare`` resolves at the keys, so a re-timed path keeps its continuity class."""
RIGIDITY_PROBES = 33
"""Points a segment (ends included, so the midpoint too) at which a non-rigid path's worst
orthonormality error is measured when it is fitted."""
PATH_STEP = 1e-6
"""``orient="path"`` looks along the chord from ``tau - step`` to ``tau + step`` of the curve,
``step`` this fraction of the motion time (within ~1e-12 of the tangent's direction)."""


class CameraSpline:
    """A camera path fitted once through ``keys``: call it at any clock times.

    Shape: ``method`` ``lie`` (SE(3), the paper's), ``quaternion`` (slerp + lerp) or ``linear``
    (matrix lerp, not rigid); ``curve`` ``catmull-rom`` (C1, the default), ``c2`` (C2) or
    ``piecewise`` (the paper's C0 chaining), with Kochanek-Bartels ``tension``, ``continuity``,
    ``bias`` and ``c2``'s ``ends`` (``natural`` or ``chord``); ``overshoot="none"`` limits
    ``catmull-rom``'s tangents so that each leg stays in its keys' hull (still C1;
    docs/math.md section 4.4). The keys' own per-key control (``keys.ease_in``, ``ease_out``,
    ``ease_curve``, ``interpolation``, ``overshoot``; docs/math.md section 11) re-times each leg
    within itself, makes legs linear or stepped, and limits chosen keys. ``loop`` closes the path back to the
    first key (default ``keys.loop``; a closing leg of ``loop_seconds``, else the keys' own
    ``keys.loop_seconds``, else the mean leg).

    Timing: ``timing`` ``given``, ``uniform``, ``chord`` or ``centripetal`` (legs in proportion to
    1, ``d`` or ``sqrt d`` with ``d^2 = L^2 |phi|^2 + |t|^2``, ``L = length_scale`` metres per
    radian, default from the keys); ``duration`` spreads keys without times evenly over that many
    seconds; ``speed="constant"`` re-times the path by its length in that metric; ``ease``
    ``smooth`` or ``smoother`` starts and stops gently. Keys may ``hold``.

    ``orient``: ``keys`` (the keys' orientations, interpolated), ``target`` (aim at the keys'
    ``look_at`` targets, interpolated) or ``path`` (look along the motion). The poses come in the
    keys' camera axes unless ``axes`` says otherwise; with ``orient="keys"``, frames where the curve
    is at a key reproduce it.

    The clock: ``time_offset`` seconds are added to the keys' times (path time = key time +
    ``time_offset``; ``start``, ``end``, ``key_times``, the frames and the times the spline is called
    at are all on the path's clock). Times outside ``[start, end]`` are refused with an
    :class:`InputError` naming the first (``extrapolate="refuse"``, the default), or the camera holds
    the nearest end's pose there, at rest (``extrapolate="hold"``); never extrapolated.

    ``shake``: a :class:`~camlie.shake.Shake` (``degrees``, ``metres``, ``hz``, ``seed``), seeded
    hand-held noise on top of the path (C2), zero at the keys marked ``steady``; the rates
    (``order`` 1, 2) include it.

    After fitting: ``start``, ``end`` and ``duration`` (seconds), ``key_times`` (when the camera
    passes each key: with constant speed or an ease, generally between frames), ``keys`` (the keys
    as the path passes them: re-oriented by ``orient`` ``target`` or ``path``), ``length_scale``
    (where the timing used one), ``loop``.
    """

    def __init__(
        self,
        keys: Keyframes,
        *,
        method: MethodName = "lie",
        curve: CurveName = "catmull-rom",
        timing: Timing = "given",
        length_scale: float | None = None,
        speed: Speed = "natural",
        ease: Ease = "none",
        loop: bool | None = None,
        loop_seconds: float | None = None,
        duration: float | None = None,
        orient: Orient = "keys",
        tension: float = 0.0,
        continuity: float = 0.0,
        bias: float = 0.0,
        ends: Ends = "natural",
        axes: Axes | None = None,
        size: tuple[int, int] | None = None,
        time_offset: float = 0.0,
        extrapolate: Extrapolate = "refuse",
        overshoot: Overshoot = "allow",
        shake: Shake | None = None,
    ) -> None:
        _check_choice("axes", axes, axes_mod.AXES, allow_none=True)
        _check_choice("extrapolate", extrapolate, clock.EXTRAPOLATIONS)
        offset = _offset(time_offset)
        _check_choice("speed", speed, SPEEDS)
        _check_choice("ends", ends, ENDS)
        _check_choice("orient", orient, ORIENTS)
        _check_choice("curve", curve, CURVE_NAMES)
        _check_overshoot(overshoot, curve)
        _check_shake(shake)
        solver = get_method(method)
        _check_orientations(keys, orient)
        loop = keys.loop if loop is None else loop
        if loop and loop_seconds is None and timing == "given":
            loop_seconds = keys.loop_seconds
        count = len(keys)
        opengl = axes_mod.convert_poses(keys.poses, keys.axes, "opengl")
        points = solver.encode(opengl)
        holds = np.zeros(count) if keys.holds is None else np.asarray(keys.holds, dtype=float)
        steps, linear, limited = _leg_controls(keys, curve, bool(loop))
        still = (holds > 0) | steps | np.roll(steps, 1)  # the camera rests before a cut and starts from rest after it
        if loop:
            if np.allclose(keys.poses[-1], keys.poses[0], rtol=0, atol=1e-12):
                warnings.warn(f"keyframe {count - 1} is keyframe 0 again, and {option('loop', True)} adds a closing leg after it; "
                              "drop the last key to close the loop once", CamlieWarning, stacklevel=2)
            points = np.concatenate([points, points[:1]])
            still, limited = np.append(still, still[0]), np.append(limited, limited[0])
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
        if offset:  # the path's clock; the keys' times on it too (as the path passes them, below)
            plan = replace(plan, arrivals=plan.arrivals + offset)
            keys = keys if keys.times is None else replace(keys, times=keys.times + offset, _poses_checked=True)
        shape = Shape(tension, continuity, bias, ends, closed=loop, still=still, overshoot=overshoot, limited=limited,
                      linear=linear[: len(points) - 1])
        fitted = fit_legs(curve, solver, points, plan.knots, keys.up, shape)
        legs = leg_clocks(keys.ease_in, keys.ease_out, keys.ease_curve, steps, plan.knots, bool(loop))
        arc = None
        if speed == "constant":
            if legs is not None:
                into, out = key_eases(keys.ease_in, keys.ease_out, count)
                k = int(np.flatnonzero(steps | (into > 0) | (out > 0))[0])
                raise InputError(f"{option('speed', 'constant')} keeps the camera moving, so it cannot ease to rest or step "
                                 f"at keyframe {k}; drop one of the two")
            if still.any():
                k = int(np.flatnonzero(still)[0])
                raise InputError(f"{option('speed', 'constant')} keeps the camera moving, so it cannot rest at keyframe {k}'s "
                                 "'hold'; drop one of the two")
            samples = min(4096 * (len(points) - 1), max(ARC_SAMPLES, 16 * (len(points) - 1)))
            scale = length_scale
            assert scale is not None  # the default was set above
            arc = clock.arc_length_knots(plan.knots, lambda taus: step_lengths(solver, *_pairs(fitted(taus)), scale),
                                         samples, smoothness=smoothness(curve, shape), closed=loop)
            passed = plan.start + (plan.end - plan.start) * arc.shares
        else:
            passed = plan.arrivals

        self.method, self.curve, self.orient, self.ease, self.loop = method, curve, orient, ease, bool(loop)
        self.time_offset, self.extrapolate = offset, extrapolate
        self.length_scale = length_scale
        self.axes = axes or keys.axes
        self.schedule = plan
        self.key_times = clock.unease(passed, plan.start, plan.end, ease)
        self._solver, self._fitted, self._arc, self._shape, self._input = solver, fitted, arc, shape, keys
        self._legs = legs
        self._key_poses = opengl  # the keys in OpenGL axes, put back exactly where a frame is at one
        self._aims: Curve | None = None
        if orient == "target":
            assert keys.targets is not None  # _check_orientations refused keys without targets
            targets = keys.targets if not loop else np.vstack([keys.targets, keys.targets[:1]])
            self._aims = fit_legs(curve, get_method("quaternion"), se3.compose(np.eye(3), targets), plan.knots, keys.up, shape)
        self._aim_scale: float | None = None  # set from the keys below: a frame's aim then depends on it alone
        if orient != "keys":
            at_keys = opengl.copy()  # the path's keys: as the path looks there
            at_keys[:, :3, :3] = self._orientations(plan.knots[:count], at_keys[:, :3, 3], plan.arrivals[:count])
            keys = replace(keys, poses=axes_mod.convert_poses(at_keys, "opengl", keys.axes), oriented=None)
        self.size = size or keys.size
        width, height = self.size or DEFAULT_SIZE
        self._channels: KeyChannels | None = None
        self._focus: Curve | None = None
        self._dolly: Dolly | None = None
        if keys.dolly_zoom is not None:  # the lens at the keys a dolly zoom sets; then the keys as without one
            found = fit_dolly(keys, axes_mod.convert_poses(keys.poses, keys.axes, "opengl"), width / height)
            lens: dict[str, Any] = {} if found is None else found[0]
            self._dolly = None if found is None else found[1]
            self._input = replace(self._input, dolly_zoom=None, **lens, _poses_checked=True)
            keys = replace(keys, dolly_zoom=None, **lens, _poses_checked=True)
        if any(value is not None for value in (keys.fov, keys.focal_length, keys.hfov, keys.focus_distance, keys.fstop, keys.roll)):
            self._channels = KeyChannels(self._input, plan.knots, curve, shape, width / height)
        if self._input.focus_target is not None:
            targets = self._input.focus_target if not loop else np.vstack([self._input.focus_target, self._input.focus_target[:1]])
            self._focus = fit_legs(curve, get_method("quaternion"), se3.compose(np.eye(3), targets), plan.knots, keys.up, shape)
        self.keys = self._as_passed(keys, plan.knots[:count])
        self.shake = shake
        self._noise = None
        if shake is not None:
            steady = self.key_times[:count][np.zeros(count, dtype=bool) if keys.steady is None else keys.steady]
            self._noise = ShakeNoise(shake, self.start, self.end, steady, self.loop)
        if not solver.rigid and orient == "keys":  # otherwise the orientation is replaced: rigid frames
            self._warn_not_rigid()

    def _as_passed(self, keys: Keyframes, knots: np.ndarray) -> Keyframes:
        """The keys as the path passes them: rolled by their ``roll`` (then dropped), with their lens
        as the vertical ``fov`` the path has there; a ``focus_target`` must lie in front of its key."""
        if self._channels is None and self._focus is None:
            return keys
        at = np.arange(len(keys))
        lens = {} if self._channels is None else self._channels.values(knots, at)
        poses = axes_mod.convert_poses(keys.poses, keys.axes, "opengl").copy()
        if "roll" in lens:
            poses[:, :3, :3] = poses[:, :3, :3] @ roll_rotations(lens["roll"])
        if self._focus is not None:
            assert keys.focus_target is not None  # the curve is fitted from them
            depths_in_front(keys.focus_target, poses, at, "focus_target", "focus on a point the camera looks towards")
        rolled = axes_mod.convert_poses(poses, "opengl", keys.axes)
        return replace(keys, poses=rolled, roll=None, fov=lens.get("fov", keys.fov), focal_length=None, hfov=None, _poses_checked=True)

    def channels(self, times: np.ndarray, order: int = 0) -> dict[str, np.ndarray]:
        """The path's channels at clock ``times``: ``fov`` (vertical degrees, with any lens),
        ``focal_length`` (mm, when the keys gave one), ``focus_distance`` (m), ``fstop``, ``roll``
        (degrees), the ones the keys have (each ``(N,)``, as in :class:`~camlie.path.CameraPath`);
        with ``order=1`` or ``2`` their first or second time derivative, in closed form (a dolly
        zoom's lens and a ``focus_target``'s distance from the depth's rates: :func:`_depth_rates`)."""
        asked = np.atleast_1d(np.asarray(times, dtype=float))
        times, held = clock.within(asked, self.start, self.end, self.extrapolate, clock.offset_note(self.time_offset))
        if order == 0:
            return self._path(times, asked).channels
        if order not in (1, 2):
            raise ValueError(f"order must be 0 (values), 1 or 2 (time derivatives), not {order!r}")
        rates: dict[str, np.ndarray] = {}
        taus, rate, accel = self._clock_rates(times)
        if self._channels is not None:
            rates = self._channels.rates(taus, rate, accel, order)
        poses = None if self._dolly is None and self._focus is None else self._path(times, times).to_axes("opengl").poses
        if self._dolly is not None and self._channels is not None:  # the lens from each frame's depth of the subject
            assert poses is not None  # made above for a dolly zoom
            unshaken = poses if self._noise is None else poses @ se3.inverse(offsets(self._noise(times)))  # as the zoom follows
            legs = clock.locate(self.schedule.knots, taus)[0]
            on = self._dolly.zoom(legs, unshaken)[0]
            leg = legs[on]
            depth = _depth_rates(self._dolly.subjects[leg], None, unshaken[on], *self._twists(times[on], True, shake=False))
            d, d1, d2 = depth  # the zoom L - log d and its rates
            zoom = self._channels.lens_rates(self._dolly.levels[leg] - np.log(d), -d1 / d, (d1 / d) ** 2 - d2 / d, order)
            for name, value in zoom.items():
                rates[name][on] = value
        if self._focus is not None:
            jet = self._focus.jet(taus)
            moving = (jet.rate[:, :3] * rate[:, None], jet.accel[:, :3] * rate[:, None] ** 2 + jet.rate[:, :3] * accel[:, None])
            assert poses is not None  # made above for a focus target
            rates["focus_distance"] = _depth_rates(jet.point[:, :3, 3], moving, poses, *self._twists(times, True))[order]
        for value in rates.values():
            value[held] = 0.0  # at rest, held at an end
        return rates

    def _warn_not_rigid(self) -> None:
        """Say once, when fitted, how far from rigid the path gets: the largest ``|R^T R - I|`` over
        ``RIGIDITY_PROBES`` points a segment (the same whatever frames are asked for later)."""
        knots = self.schedule.knots
        probes = (knots[:-1, None] + np.diff(knots)[:, None] * np.linspace(0, 1, RIGIDITY_PROBES)).ravel()
        error = so3.orthonormality_error(self._fitted(probes)[:, :3, :3])
        worst = int(np.argmax(error))
        if error[worst] > 1e-9:
            k = min(worst // RIGIDITY_PROBES, len(self._input) - 1)
            following = (k + 1) % len(self._input)
            warnings.warn(
                f"method '{self.method}' is not rigid: the largest orthonormality error |R^T R - I| is {error[worst]:.3g} "
                f"(between keyframes {k} and {following}); the camera shrinks and shears between keys. CSV and TUM give "
                "the nearest rotation", NotRigidWarning, stacklevel=3)

    @property
    def start(self) -> float:
        """The path's first time (the first key's), in seconds."""
        return self.schedule.start

    @property
    def end(self) -> float:
        """The path's last time: the last key's (after its hold), or a loop's seam."""
        return self.schedule.end

    @property
    def duration(self) -> float:
        """``end - start``, in seconds."""
        return self.end - self.start

    def __repr__(self) -> str:
        """``CameraSpline(7 keys, 0 to 12 s, lie catmull-rom, loop, axes opengl)``."""
        n = len(self._input)
        parts = [f"{n} key{'' if n == 1 else 's'}", f"{self.start:g} to {self.end:g} s", f"{self.method} {self.curve}"]
        parts += ["loop"] * self.loop + [f"orient {self.orient}"] * (self.orient != "keys") + [f"axes {self.axes}"]
        return f"CameraSpline({', '.join(parts)})"

    def frame_times(self, frames: int | None = None, fps: float | None = None, open_seam: bool = False) -> np.ndarray:
        """Frame times: ``frames`` evenly from the start to the end (both exactly), or ``fps`` per
        second (default 30). With neither, keys that carry their file's frame rate (``keys.fps``, a
        nerfstudio camera path) give the file's own frames: ``fps`` per second from the start,
        ``ceil(duration * fps)`` of them, the end (a loop's seam) one step after the last, as
        nerfstudio renders a path. ``open_seam`` leaves out a loop's repeated last frame (``frames``
        are then the frames before the seam)."""
        return self.frame_grid(frames, fps, open_seam).between(0)

    def frame_grid(self, frames: int | None = None, fps: float | None = None, open_seam: bool = False) -> clock.FrameTimes:
        """:meth:`frame_times` as a :class:`~camlie.timing.FrameTimes`, which makes them a piece at a
        time (for :class:`~camlie.path.PathFrames`: 20 million float64 times are 160 MB)."""
        span = np.array([self.start, self.end])
        file_fps = self._input.fps
        if frames is None and fps is None and file_fps is not None:  # the file's own frames
            steps = max(2, int(np.ceil(self.duration * file_fps * (1 - 1e-12))))
            own = clock.frame_grid(span, fps=file_fps).head(steps)
            warnings.warn(f"frames at the keys' file's {file_fps:g} fps, as nerfstudio renders them: {steps} over "
                          f"{self.duration:g} s, the end one step after the last ({option('frames')} or "
                          f"{option('fps')} for others)", CamlieNotice, stacklevel=2)
            return own
        if self.loop and open_seam and frames is not None:  # n frames, the seam's step after the last
            return clock.frame_grid(span, frames + 1, None).head(frames)
        grid = clock.frame_grid(span, frames, fps)
        return grid.head(len(grid) - 1) if self.loop and open_seam else grid

    def sample(self, frames: int | None = None, *, fps: float | None = None, open_seam: bool = False) -> CameraPath:
        """The path at :meth:`frame_times`, with its grid's frame :attr:`~camlie.path.CameraPath.rate`."""
        grid = self.frame_grid(frames, fps, open_seam)
        return replace(self(grid.between(0)), rate=grid.grid_rate)

    def frames(self, frames: int | None = None, *, fps: float | None = None, open_seam: bool = False) -> PathFrames:
        """The path at :meth:`frame_times` as :class:`~camlie.path.PathFrames`, evaluated a chunk at
        a time as it is written (``camlie.write(spline.frames(20_000_000), "path.npy")`` holds one
        chunk of frames, not 20 million); the same frames as :meth:`sample`."""
        return PathFrames.evaluated(self.frame_grid(frames, fps, open_seam), self)

    def motion(self, times: np.ndarray) -> np.ndarray:
        """The curve's parameter at clock ``times``: motion time (the whole path's ease, the holds),
        re-timed by the legs' own clocks (per-key eases, steps) or for constant speed."""
        motion = self.schedule.motion_time(clock.ease(np.asarray(times, dtype=float), self.start, self.end, self.ease))
        if self._legs is not None:
            return self._legs(motion)
        return motion if self._arc is None else self._arc(motion)

    @overload
    def __call__(self, times: np.ndarray, order: Literal[0] = 0) -> CameraPath: ...
    @overload
    def __call__(self, times: np.ndarray, order: Literal[1, 2]) -> np.ndarray: ...

    def __call__(self, times: np.ndarray, order: int = 0) -> CameraPath | np.ndarray:
        """The camera path at clock ``times`` (seconds, or one time: a path of one frame; its times
        are ``times`` exactly); outside the path's span refused, or held with ``extrapolate="hold"``
        (:func:`camlie.timing.within`). With
        ``order=1`` its body twist rate ``vee(P^-1 dP/dt)`` ``(N, 6)`` per second (translation
        ``R^T dC/dt`` first, then the body angular velocity, in the poses' camera axes; 0 where
        held); with
        ``order=2`` that rate's time derivative. Both are closed forms (docs/math.md sections 7.2
        and 7.3); ``order=2`` with ``orient="path"`` would need the curve's third derivative and is
        refused. For ``linear`` (not rigid) the rotation part is the skew part of ``P^-1 dP/dt``: its
        rate of shrink and shear is not in the six numbers."""
        asked = np.atleast_1d(np.asarray(times, dtype=float))
        times, held = clock.within(asked, self.start, self.end, self.extrapolate, clock.offset_note(self.time_offset))
        if order == 0:
            return self._path(times, asked)
        if order not in (1, 2):
            raise ValueError(f"order must be 0 (poses), 1 (body twist rates) or 2 (their derivative), not {order!r}")
        if order == 2 and self.orient == "path":
            raise ValueError("order=2 with orient='path' needs the curve's third derivative (the camera looks along "
                             "the velocity); take order=1, or orient 'keys' or 'target'")
        first, second = self._twists(times, order == 2)
        out = first if second is None else second
        out[held] = 0.0  # at rest, held at an end
        return out * np.tile(axes_mod.FLIP[:3], 2) if self.axes == "opencv" else out

    def _twists(self, times: np.ndarray, second: bool, shake: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """The body twist rate (OpenGL axes) at clock ``times`` within the span, and its derivative
        where ``second``; with the shake unless ``shake`` is false."""
        taus, rate, accel = self._clock_rates(times)
        twist, twist_rate = self._curve_twists(taus)
        first = twist * rate[:, None]
        rate_of = None if not second else twist_rate * rate[:, None] ** 2 + twist * accel[:, None]
        if self._channels is not None and "roll" in self._channels.columns:
            first, rate_of = self._rolled_rates(taus, first, rate_of, rate, accel)
        if self._noise is not None and shake:
            first, rate_of = self._noise.rates(times, first, rate_of)
        return first, rate_of

    def _rolled_rates(self, taus: np.ndarray, first: np.ndarray, second: np.ndarray | None, rate: np.ndarray,
                      accel: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """The body twist rate and (where ``second`` is given) its derivative of the poses rolled by
        ``rho`` (``R' = R Rz(-rho)``), from the unrolled ones ``first`` and ``second``: ``v' = Rz(rho) v``,
        ``w' = Rz(rho) w - rho' e_z``, and their derivatives ``Rz(rho) (v' + rho' e_z x v)``,
        ``Rz(rho) (w' + rho' e_z x w) - rho'' e_z``."""
        assert self._channels is not None
        roll = self._channels.column
        rho = np.radians(roll("roll", taus))
        d_rho = np.radians(roll("roll", taus, 1)) * rate
        turn = roll_rotations(-np.degrees(rho))  # Rz(rho)
        e_z = np.array([0.0, 0.0, 1.0])
        v, w = first[:, :3], first[:, 3:]
        rolled = np.hstack([np.einsum("nij,nj->ni", turn, v), np.einsum("nij,nj->ni", turn, w) - d_rho[:, None] * e_z])
        if second is None:
            return rolled, None
        dd_rho = np.radians(roll("roll", taus, 2) * rate**2 + roll("roll", taus, 1) * accel)
        dv, dw = second[:, :3], second[:, 3:]
        spun = lambda a, b: np.einsum("nij,nj->ni", turn, a + d_rho[:, None] * np.cross(e_z, b))  # noqa: E731
        return rolled, np.hstack([spun(dv, v), spun(dw, w) - dd_rho[:, None] * e_z])

    def _clock_rates(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The curve's parameter ``tau`` at clock ``times``, and ``d tau/dt``, ``d2 tau/dt2``:
        the chain rule through the ease, the holds (slope 0), and the legs' clocks or the
        constant-speed table."""
        eased = clock.ease(times, self.start, self.end, self.ease)
        d_ease, dd_ease = clock.ease_rates(times, self.start, self.end, self.ease)
        motion = self.schedule.motion_time(eased)
        slope = self.schedule.motion_rate(eased)
        if self._legs is not None:  # the legs' own clocks (no constant speed with them)
            taus, d_leg, dd_leg = self._legs.jet(motion)
            return taus, d_leg * slope * d_ease, dd_leg * (slope * d_ease) ** 2 + d_leg * slope * dd_ease
        if self._arc is None:
            return motion, slope * d_ease, slope * dd_ease
        d_arc, dd_arc = self._arc.rates(motion)
        return self._arc(motion), d_arc * slope * d_ease, dd_arc * (slope * d_ease) ** 2 + d_arc * slope * dd_ease

    def _curve_twists(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The body twist per unit motion time and its derivative at ``taus``, OpenGL axes."""
        jet = self._fitted.jet(taus)
        if self.orient == "keys":
            return self._solver.body_twist(jet)
        centre, velocity, acceleration = self._centre_rates(jet)
        if self._aims is not None:
            aims = self._aims.jet(taus)  # the targets' points, with (dT, 0) rates
            forward = aims.point[:, :3, 3] - centre
            rotation, omega, alpha = aim_rates(forward, aims.rate[:, :3] - velocity, aims.accel[:, :3] - acceleration, self._input.up)
        else:
            rotation, omega, alpha = aim_rates(velocity, acceleration, None, self._input.up)
        inverse = np.swapaxes(rotation, -1, -2)
        v = np.einsum("nij,nj->ni", inverse, velocity)
        dv = np.einsum("nij,nj->ni", inverse, acceleration) - np.cross(omega, v)
        return np.hstack([v, omega]), np.hstack([dv, omega if alpha is None else alpha])

    def _centre_rates(self, jet: Jet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The camera centre ``C`` in the world and its first two derivatives, from the curve's
        jet: ``C' = R v`` and ``C'' = R (v' + omega x v)`` from the body twist (rigid); for
        ``linear``, of ``P = E^-1``: ``P' = -P E' P``, ``P'' = -(P' E' P + P E'' P + P E' P')``."""
        if self._solver.rigid:
            twist, twist_rate = self._solver.body_twist(jet)
            rotation = jet.point[:, :3, :3]
            v, omega = twist[:, :3], twist[:, 3:]
            velocity = np.einsum("nij,nj->ni", rotation, v)
            return jet.point[:, :3, 3], velocity, np.einsum("nij,nj->ni", rotation, twist_rate[:, :3] + np.cross(omega, v))
        pose = np.linalg.inv(jet.point)
        d_e, dd_e = jet.rate.reshape(-1, 4, 4), jet.accel.reshape(-1, 4, 4)
        d_pose = -pose @ d_e @ pose
        dd_pose = -(d_pose @ d_e @ pose + pose @ dd_e @ pose + pose @ d_e @ d_pose)
        return pose[:, :3, 3], d_pose[:, :3, 3], dd_pose[:, :3, 3]

    def _path(self, times: np.ndarray, asked: np.ndarray) -> CameraPath:
        """The path at ``times`` (within the span), its frames at the times ``asked`` (those held at an end differ)."""
        taus = self.motion(times)
        solver, plan, keys = self._solver, self.schedule, self._input
        out = self._fitted(taus)
        at = np.minimum(np.searchsorted(plan.knots, taus), len(plan.knots) - 1)
        on_key = plan.knots[at] == taus
        out[on_key] = self._fitted.points[at[on_key]]
        poses, raw = solver.decode(out, times)
        poses[on_key] = self._key_poses[at[on_key] % len(keys)]
        if self.orient != "keys":
            poses[:, :3, :3] = self._orientations(taus, poses[:, :3, 3], times)
            raw = None
        channels: dict[str, np.ndarray] = {}
        if self._channels is not None:
            channels = self._channels.values(taus, np.where(on_key, at, -1))
            if "roll" in channels:
                turn = roll_rotations(channels["roll"])
                poses[:, :3, :3] = poses[:, :3, :3] @ turn
                if raw is not None:  # E' = Rz(rho) E, the inverse of P Rz(-rho)
                    raw[:, :3, :] = np.swapaxes(turn, -1, -2) @ raw[:, :3, :]
        if self._dolly is not None and self._channels is not None:  # a dolly zoom's lens, from each frame's pose (unshaken)
            on, zoom = self._dolly.zoom(clock.locate(plan.knots, taus)[0], poses)
            zoom = zoom[~on_key[on]]  # a key has its own lens already
            on &= ~on_key
            for name, value in self._channels.lens(zoom).items():
                channels[name][on] = value
        if self._noise is not None:
            twists = self._noise(times)
            offset = offsets(twists)
            poses = shaken(poses, twists, offset)
            if raw is not None:  # E' = offset^-1 E
                raw = se3.inverse(offset) @ raw
        if self._focus is not None:
            assert keys.focus_target is not None  # the curve is fitted from them
            targets = self._focus(taus)[:, :3, 3]
            targets[on_key] = keys.focus_target[at[on_key] % len(keys)]
            channels["focus_distance"] = self._focusdepths(targets, poses, times)
        path = CameraPath(times=asked, poses=poses, axes="opengl", method=self.method, curve=self.curve,
                          raw_extrinsics=raw, key_times=self.key_times, length_scale=self.length_scale, size=self.size,
                          keys=self.keys, sensor=None if keys.focal_length is None else (keys.sensor or DEFAULT_SENSOR),
                          rate=None, **channels)
        return path.to_axes(self.axes)

    def _focusdepths(self, targets: np.ndarray, poses: np.ndarray, times: np.ndarray) -> np.ndarray:
        """The focus targets' depths along the viewing axes of ``poses`` (OpenGL), with a warning
        where a target falls behind the camera between keys."""
        depth = depths(targets, poses)
        behind = np.flatnonzero(~(depth > 0))
        if len(behind):
            first = frame_number(int(behind[0]))
            warnings.warn(f"the focus target is behind the camera at {len(behind)} frame(s), from frame {first} "
                          f"(t = {times[behind[0]]:g} s); its focus distance there is {depth[behind[0]]:.3g} m. Add a key "
                          "in between, or focus by 'focus_distance'", CamlieWarning, stacklevel=4)
        return depth

    def _orientations(self, taus: np.ndarray, centres: np.ndarray, times: np.ndarray) -> np.ndarray:
        """The rotations of ``target`` (aim at the interpolated targets) or ``path`` (look ahead)."""
        if self._aims is not None:
            return self._aimed(centres, self._aims(taus)[:, :3, 3], times, "the direction to the target")
        still = self._shape.is_still(len(self._fitted.points))
        if still.any():
            k = int(np.flatnonzero(still)[0]) % len(self._input)
            held = self._input.holds is not None and self._input.holds[k] > 0
            why, fix = ("('hold')", "drop the hold") if held else ("(either side of a step, the camera rests)", "drop the step")
            raise InputError(f"{option('orient', 'path')} looks along the motion, but the camera rests at keyframe {k} "
                             f"{why}, where it has no direction; {fix} or use {option('orient', 'keys')} or "
                             f"{option('orient', 'target')}")
        knots = self.schedule.knots
        span = knots[-1] - knots[0]
        step = PATH_STEP * span
        if self.loop:  # round the seam: the same direction at the last frame as at the first
            ahead = knots[0] + np.mod(taus + step - knots[0], span)
            behind = knots[0] + np.mod(taus - step - knots[0], span)
        else:
            ahead = np.clip(taus + step, knots[0], knots[-1])
            behind = np.clip(taus - step, knots[0], knots[-1])
        velocity = self._centres(ahead) - self._centres(behind)
        return self._aimed(centres, centres + velocity, times, "the velocity (the camera stops there)")

    def _aimed(self, centres: np.ndarray, looks: np.ndarray, times: np.ndarray, what: str) -> np.ndarray:
        """:func:`~camlie.orient.aim`, with the length below which a direction counts as zero taken
        once, from the keys (when fitting), not from whichever frames come together."""
        if self._aim_scale is None:
            self._aim_scale = float(np.median(np.linalg.norm(looks - centres, axis=-1)))
        return aim(centres, looks, self._input.up, times, what, scale=self._aim_scale)

    def _centres(self, taus: np.ndarray) -> np.ndarray:
        """The camera centres at ``taus``: for ``linear``, the translation of ``E^-1`` (the nearest
        rigid pose keeps it, so no projection is needed for the centre alone)."""
        points = self._fitted(taus)
        return (points if self._solver.rigid else np.linalg.inv(points))[:, :3, 3]


def interpolate(
    keys: Keyframes,
    frames: int | None = None,
    *,
    fps: float | None = None,
    times: np.ndarray | None = None,
    open_seam: bool = False,
    **options: object,
) -> CameraPath:
    """``keys`` interpolated into a dense path: :class:`CameraSpline` ``(keys, **options)`` (method,
    curve, timing, speed, ease, loop, orient, time_offset, extrapolate, ...) sampled at the clock
    ``times`` (the frames' times are those exactly; outside the path's span refused unless
    ``extrapolate="hold"``), else at :meth:`CameraSpline.frame_times` ``(frames, fps, open_seam)``."""
    if times is not None and (frames is not None or fps is not None):
        raise InputError(f"give the frame {option('times')}, or {option('frames')} or {option('fps')}, not both")
    spline = CameraSpline(keys, **options)  # type: ignore[arg-type]  # CameraSpline's keywords, checked there
    return spline(np.asarray(times, dtype=float)) if times is not None else spline.sample(frames, fps=fps, open_seam=open_seam)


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


def _offset(time_offset: object) -> float:
    """``time_offset`` as a finite float, else an :class:`InputError`."""
    try:
        offset = float(time_offset)  # type: ignore[arg-type]  # anything float() takes; the rest is refused
    except (TypeError, ValueError):
        offset = float("nan")
    if not np.isfinite(offset):
        raise InputError(f"{option('time_offset')} must be a finite number of seconds, not {time_offset!r}")
    return offset


def _depth_rates(points: np.ndarray, moving: tuple[np.ndarray, np.ndarray] | None, poses: np.ndarray, first: np.ndarray,
                 second: np.ndarray | None) -> list[np.ndarray]:
    """The depth ``d = -s_z`` of ``points`` ``(N, 3)`` in the camera (OpenGL ``poses``, ``s = R^T (T -
    C)``) and its first two time derivatives, from the body twist ``first = (v, w)`` and its rate
    ``second``, the points' world velocity and acceleration ``moving`` (``None``: fixed):
    ``s' = R^T T' - w x s - v`` and ``s'' = R^T T'' - w x R^T T' - w' x s - w x s' - v'``."""
    assert second is not None  # asked for
    back = lambda x: np.einsum("nji,nj->ni", poses[:, :3, :3], x)  # noqa: E731  # R^T x
    s = back(points - poses[:, :3, 3])
    v, w, dv, dw = first[:, :3], first[:, 3:], second[:, :3], second[:, 3:]
    seen = (back(moving[0]), back(moving[1])) if moving is not None else (np.zeros_like(s), np.zeros_like(s))
    ds = seen[0] - np.cross(w, s) - v
    dds = seen[1] - np.cross(w, seen[0]) - np.cross(dw, s) - np.cross(w, ds) - dv
    return [-s[:, 2], -ds[:, 2], -dds[:, 2]]


C2_UNLIMITED = "c2's tangents come from one solve over all the keys and cannot be limited"


def _leg_controls(keys: Keyframes, curve: str, loop: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per key ``(K,)``: whether the leg leaving it steps, whether it is linear
    (:func:`camlie.easing.leg_kinds`), and whether its tangents are limited to their hull: at a key
    with ``overshoot: none`` and at its neighbours, so that both legs meeting there keep to their
    hull (``c2`` cannot: a warning, and none is limited)."""
    count = len(keys)
    kind = leg_kinds(keys.interpolation, count, loop)
    marked = np.zeros(count, dtype=bool) if keys.overshoot is None else keys.overshoot == "none"
    if curve == "c2" and marked.any():
        warnings.warn(f"keyframe {int(np.flatnonzero(marked)[0])}'s 'overshoot: none' limits {option('curve', 'catmull-rom')}'s "
                      f"tangents; {C2_UNLIMITED}: c2 goes as it goes there", CamlieWarning, stacklevel=3)
        marked[:] = False
    before, after = np.roll(marked, 1), np.roll(marked, -1)
    if not loop:
        before[0] = after[-1] = False
    return kind == "step", kind == "linear", marked | before | after


def _check_overshoot(overshoot: str, curve: str) -> None:
    _check_choice("overshoot", overshoot, OVERSHOOTS)
    if overshoot == "none" and curve == "c2":
        raise InputError(f"{option('overshoot', 'none')} limits {option('curve', 'catmull-rom')}'s tangents at each key; "
                         f"{C2_UNLIMITED}. Use {option('curve', 'catmull-rom')}")


def _check_shake(shake: object) -> None:
    if shake is not None and not isinstance(shake, Shake):
        raise InputError(f"{option('shake')} must be a camlie.Shake(degrees=..., metres=..., hz=..., seed=...), not {shake!r}")


def _check_choice(name: str, value: object, choices: tuple[str, ...], allow_none: bool = False) -> None:
    if (value is None and allow_none) or value in choices:
        return
    raise InputError(f"unknown {option(name)} {value!r}; choose one of {', '.join(choices)}")
