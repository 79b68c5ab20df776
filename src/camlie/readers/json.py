"""``json``: camlie's own JSON output, as :mod:`camlie.export.json` writes it.

- ``{"camlie": version, "axes", "rigid", "frames": [{"time", "pose", "fov"?, ...}]}``: ``pose`` is
  camera-to-world, as rows, in the document's ``axes``.
- Times: each frame's ``time``; the channels (``fov``, ``focus_distance``, ``fstop``, ``roll``, and
  ``focal_length`` on the head's ``sensor`` without ``fov``) where every frame has one; a frame's
  pose includes its roll, which the key keeps as ``roll`` instead.
- A path that is not rigid (``"rigid": false``, method ``linear``) has poses that are not rigid
  transforms; its keys take each frame's ``position`` and ``quaternion`` (the nearest rotation)
  instead, with a warning.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from camlie import axes as axes_mod
from camlie.errors import CamlieWarning, InputError, Problem
from camlie.keyframes import Keyframes
from camlie.sources import parse_json
from camlie.choices import PATH_CHANNELS
from camlie.readers._common import Pick, path_channels, check_axes, keyed_by_lines, mapping, matrix, number, picked, plain_array, rigid, unit_quaternions


def parse(
    text: str, name: str = "<json>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a camlie JSON path (see the module docstring for the conventions)."""
    document = parse_json(text, name)
    with keyed_by_lines(name):
        return from_document(document, repair=repair, axes=axes, name=name, pick=pick)


def from_document(document: Any, *, repair: bool = False, axes: str | None = None, name: str = "<json>", pick: Pick | None = None) -> Keyframes:
    """Keys from a parsed camlie JSON path, the frames ``pick`` chooses (all by default)."""
    top = mapping(document, "a camlie JSON path")
    own = top.get("axes")
    if own not in axes_mod.AXES:
        raise InputError([Problem(f"should be one of {', '.join(axes_mod.AXES)}, not {own!r}", field="axes")])
    check_axes(axes, "camlie json", own)
    frames = top.get("frames")
    if not isinstance(frames, list) or len(frames) < 2:
        have = f"{len(frames)} frame(s)" if isinstance(frames, list) else "no 'frames' list"
        raise InputError([Problem(f"has {have}; a camera path needs at least 2", field="frames")])
    index = picked(pick, len(frames), name)
    with keyed_by_lines(name, keys=index):
        return _from_frames(top, [frames[i] for i in index], own, repair, name)


def _from_frames(top: dict[str, Any], frames: list[Any], own: str, repair: bool, name: str) -> Keyframes:
    """Keys from the frames kept of a camlie JSON path (``top``, in camera axes ``own``)."""
    is_rigid = top.get("rigid", True) is not False
    if is_rigid and all(isinstance(frame, dict) for frame in frames):  # the common case, at numpy's speed
        poses = plain_array([frame.get("pose") for frame in frames], (4, 4))
        times = plain_array([frame.get("time") for frame in frames], ())
        columns: dict[str, np.ndarray] = {}
        plain = poses is not None and times is not None
        for channel in PATH_CHANNELS:
            has = [channel in frame for frame in frames]
            value = plain_array([frame[channel] for frame in frames], ()) if all(has) else None
            plain &= value is not None or not any(has)
            if value is not None:
                columns[channel] = value
        if plain and poses is not None:
            unrolled, channels = path_channels(columns, rigid(poses, "pose", repair), own)
            return Keyframes._trusted(poses=unrolled, times=times, axes=own, sensor=_sensor(top, channels), **channels)
    n = len(frames)
    poses = np.tile(np.eye(4), (n, 1, 1))
    times = np.zeros(n)
    found: dict[str, list[float | None]] = {channel: [] for channel in PATH_CHANNELS}
    q = np.zeros((n, 4))
    problems: list[Problem] = []
    for k, frame in enumerate(frames):
        try:
            frame = mapping(frame, "a frame", k, "frames")
            times[k] = number(frame.get("time"), "", k, "time")
            for channel, values in found.items():
                values.append(None if frame.get(channel) is None else number(frame[channel], "", k, channel, positive=channel != "roll"))
            if is_rigid:
                poses[k] = matrix(frame.get("pose"), "", k, "pose")
            else:
                poses[k, :3, 3] = [number(x, "", k, "position") for x in _three(frame.get("position"), k)]
                quaternion = mapping(frame.get("quaternion"), "a quaternion {x, y, z, w}", k, "quaternion")
                q[k] = [number(quaternion.get(c), "", k, f"quaternion.{c}") for c in "xyzw"]
        except InputError as error:
            problems += error.problems
    if problems:
        raise InputError(problems)
    if is_rigid:
        poses = rigid(poses, "pose", repair)
    else:
        warnings.warn(
            f"{name}: the path is not rigid (method {top.get('method', 'linear')}); its keys use each frame's "
            "position and nearest rotation (its quaternion)", CamlieWarning, stacklevel=3)
        from camlie import so3

        poses[:, :3, :3] = so3.matrix_from_quat(unit_quaternions(q, "quaternion", lambda k: f"frame {k}", name))
    columns = {channel: np.array(values, dtype=float) for channel, values in found.items() if all(v is not None for v in values)}
    poses, channels = path_channels(columns, poses, own)
    return Keyframes._trusted(poses=poses, times=times, axes=own, sensor=_sensor(top, channels), **channels)  # checked by rigid, or made of unit quaternions


def _sensor(top: dict[str, Any], channels: dict[str, np.ndarray]) -> Any:
    """The head's ``sensor`` where the keys take a ``focal_length`` (checked by :class:`Keyframes`)."""
    return top.get("sensor") if "focal_length" in channels else None


def _three(value: Any, k: int) -> list[Any]:
    if not (isinstance(value, list) and len(value) == 3):
        raise InputError([Problem(f"should be 3 numbers, not {str(value)[:40]}", k, "position")])
    return value
