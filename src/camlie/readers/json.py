"""``json``: camlie's own JSON output, as :mod:`camlie.export.json` writes it.

- ``{"camlie": version, "axes", "rigid", "frames": [{"time", "pose", "fov"?, ...}]}``: ``pose`` is
  camera-to-world, as rows, in the document's ``axes``.
- Times: each frame's ``time``; fov: each frame's ``fov`` when every frame has one.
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
from camlie.readers._common import Pick, check_axes, keyed_by_lines, mapping, matrix, number, picked, plain_array, rigid, unit_quaternions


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
        has_fov = ["fov" in frame for frame in frames]
        fovs = plain_array([frame["fov"] for frame in frames], ()) if all(has_fov) else None
        if poses is not None and times is not None and (fovs is not None or not any(has_fov)):
            return Keyframes._trusted(poses=rigid(poses, "pose", repair), times=times, fov=fovs, axes=own)
    n = len(frames)
    poses = np.tile(np.eye(4), (n, 1, 1))
    times = np.zeros(n)
    fov: list[float | None] = []
    q = np.zeros((n, 4))
    problems: list[Problem] = []
    for k, frame in enumerate(frames):
        try:
            frame = mapping(frame, "a frame", k, "frames")
            times[k] = number(frame.get("time"), "", k, "time")
            fov.append(None if frame.get("fov") is None else number(frame["fov"], "", k, "fov", positive=True))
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
    fovs = np.array(fov, dtype=float) if all(v is not None for v in fov) else None
    return Keyframes._trusted(poses=poses, times=times, fov=fovs, axes=own)  # checked by rigid, or made of unit quaternions


def _three(value: Any, k: int) -> list[Any]:
    if not (isinstance(value, list) and len(value) == 3):
        raise InputError([Problem(f"should be 3 numbers, not {str(value)[:40]}", k, "position")])
    return value
