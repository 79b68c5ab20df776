"""camlie's closed choices, each defined once: a ``Literal`` type and the tuple of its values.

The library's signatures take the ``Literal`` types (``CameraSpline(keys, method: MethodName = "lie", ...)``)
and check values against the tuples (``typing.get_args`` of the type, in the order shown in
messages and ``--help``); the CLI's options are typed with the same ``Literal`` s, so its
choices are the library's. A leaf: it imports nothing of camlie, so every layer can use it. (The
format names are the records of :mod:`camlie.formats`, not a closed choice.)
"""

from __future__ import annotations

from typing import Literal, get_args

MethodName = Literal["lie", "quaternion", "linear"]
"""An interpolation method (:mod:`camlie.methods`): SE(3), slerp + lerp, matrix lerp."""
METHOD_NAMES: tuple[MethodName, ...] = get_args(MethodName)

CurveName = Literal["piecewise", "catmull-rom", "c2"]
"""A curve through the keys (:mod:`camlie.curves`), by the derivatives it keeps: C0, C1, C2."""
CURVE_NAMES: tuple[CurveName, ...] = get_args(CurveName)

Axes = Literal["opengl", "opencv"]
"""Camera axes (:mod:`camlie.axes`): x right, y up, looks down -z; or x right, y down, looks down +z."""
AXES: tuple[Axes, ...] = get_args(Axes)

WorldUp = Literal["y", "z"]
"""The world's up axis of a glTF output (:mod:`camlie.export.gltf.camera`)."""
WORLD_UPS: tuple[WorldUp, ...] = get_args(WorldUp)

Timing = Literal["given", "uniform", "chord", "centripetal"]
"""How keys are spread in time (:func:`camlie.timing.schedule`)."""
TIMINGS: tuple[Timing, ...] = get_args(Timing)

Speed = Literal["natural", "constant"]
"""The curve's own speed, or re-timed to constant speed along its length."""
SPEEDS: tuple[Speed, ...] = get_args(Speed)

Ease = Literal["none", "smooth", "smoother"]
"""Easing in and out of the path's ends (:func:`camlie.timing.ease`)."""
EASES: tuple[Ease, ...] = get_args(Ease)

Orient = Literal["keys", "target", "path"]
"""Where the camera looks (:mod:`camlie.orient`): the keys' orientations, their targets, along the motion."""
ORIENTS: tuple[Orient, ...] = get_args(Orient)

Ends = Literal["natural", "chord"]
"""The end conditions of the ``c2`` curve."""
ENDS: tuple[Ends, ...] = get_args(Ends)

Extrapolate = Literal["refuse", "hold"]
"""Times asked for outside a path's span: refused (an error naming the first), or the camera held
at the nearest end (:func:`camlie.timing.within`)."""
EXTRAPOLATIONS: tuple[Extrapolate, ...] = get_args(Extrapolate)

Overshoot = Literal["allow", "none"]
"""Whether ``catmull-rom`` may leave its keys' hull between them, or is clamped to it."""
OVERSHOOTS: tuple[Overshoot, ...] = get_args(Overshoot)

EaseCurve = Literal["linear", "smooth", "smoother"]
"""The shape of a key's own ease (:mod:`camlie.easing`): the speed's ramp to and from rest, ``x``,
``3x^2 - 2x^3`` or ``6x^5 - 15x^4 + 10x^3``."""
EASE_CURVES: tuple[EaseCurve, ...] = get_args(EaseCurve)

Interpolation = Literal["smooth", "linear", "step"]
"""How the leg leaving a key is interpolated: with the path's curve, as the method's geodesic
between its two keys, or not at all (the camera stays at the key, then cuts to the next)."""
INTERPOLATIONS: tuple[Interpolation, ...] = get_args(Interpolation)

SmoothMethod = Literal["lie", "quaternion"]
"""The groups a recording is smoothed on (:mod:`camlie.smoothing`): SE(3), or R^3 x SO(3)."""
SMOOTH_METHODS: tuple[SmoothMethod, ...] = get_args(SmoothMethod)

Loss = Literal["cauchy", "huber"]
"""The robust loss of a smoothing fit: Cauchy's (outliers barely count) or Huber's (convex)."""
LOSSES: tuple[Loss, ...] = get_args(Loss)

PATH_CHANNELS = ("fov", "focal_length", "focus_distance", "fstop", "roll")
"""A path's optional per-frame channels, in the order of the CSV and JSON columns (vertical fov in
degrees, focal length in mm, focus distance in m, f-number, roll in degrees)."""
CHANNEL_UNITS = {"fov": "deg", "focal_length": "mm", "focus_distance": "m", "fstop": "", "roll": "deg"}
"""The unit of each of :data:`PATH_CHANNELS` (the f-number has none)."""
LENS_FIELDS = ("fov", "focal_length", "hfov")
"""The ways a key gives its lens; at most one per key, the same for every key."""
KEY_CHANNELS = ("fov", "focal_length", "hfov", "focus_distance", "focus_target", "dolly_zoom", "fstop", "roll")
"""A key's channel fields (the lens, the focus, a dolly zoom's subject, the f-stop, the roll), in
the order keyframe files and ``camlie validate`` show them."""

PathKind = Literal["orbit", "ellipse", "spiral", "tour"]
"""A path generated from a capture (:mod:`camlie.generators`)."""
PATH_KINDS: tuple[PathKind, ...] = get_args(PathKind)
