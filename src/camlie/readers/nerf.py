"""``nerf``: a NeRF / instant-ngp / nerfstudio ``transforms.json``.

- ``frames[].transform_matrix``: camera-to-world 4x4 (rows; 3 rows with the bottom row implied are
  accepted too), in OpenGL camera axes (x right, y up, looking down -z): **opengl**.
- Order: the frames in file order (not sorted by ``file_path``): the order the file lists them in
  is the order its writer meant, and sorting names is a guess that :mod:`camlie.readers.colmap`
  needs but this format does not.
- Times: a ``time`` on every frame, in seconds, when they increase strictly (camlie's nerf writer
  puts them there); otherwise none, with a warning if they were there but out of order (D-NeRF's
  normalised times of shuffled frames). Without times key ``k`` is at ``k`` seconds.
- Field of view (vertical, degrees), per frame, with a frame's own intrinsics (nerfstudio puts
  ``fl_x``, ``fl_y``, ``w``, ``h``, ... on frames when they differ) overriding the top-level ones,
  the first that applies of: ``fl_y`` with ``h`` (``2 atan(h / (2 fl_y))``); ``camera_angle_y``
  (radians); ``camera_angle_x`` (radians) with ``w`` and ``h`` (``2 atan(tan(x / 2) h / w)``), or
  alone, assuming square images as the NeRF synthetic scenes have, with a warning; ``fl_x`` with
  ``h`` (square pixels). No intrinsics: no fov.
- The world up is ``+z`` (nerfstudio's and the NeRF synthetic scenes'); it only breaks the tie of
  an exact half turn between two keys.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from camlie.errors import CamlieWarning, InputError, Problem
from camlie.keyframes import Keyframes
from camlie.readers._common import Pick, check_axes, is_number, keyed_by_lines, mapping, matrix, number, parse_json, picked, plain_array, rigid

AXES = "opengl"
UP = (0.0, 0.0, 1.0)
INTRINSICS = {"w", "h", "fl_x", "fl_y", "camera_angle_x", "camera_angle_y"}
"""The intrinsics that decide the fov, at the top level or on a frame."""


def parse(
    text: str, name: str = "<transforms.json>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a ``transforms.json`` (see the module docstring for the conventions)."""
    check_axes(axes, "nerf", AXES)
    document = parse_json(text, name)
    with keyed_by_lines(name):
        return from_document(document, repair=repair, name=name, pick=pick)


def from_document(document: Any, *, repair: bool = False, name: str = "<transforms.json>", pick: Pick | None = None) -> Keyframes:
    """Keys from a parsed ``transforms.json``, the frames ``pick`` chooses (all by default)."""
    top = mapping(document, "a transforms.json document")
    frames = top.get("frames")
    if not isinstance(frames, list) or len(frames) < 2:
        have = f"{len(frames)} frame(s)" if isinstance(frames, list) else "no 'frames' list"
        raise InputError([Problem(f"has {have}; a transforms.json holds 'frames' with a 'transform_matrix' each, at least 2", field="frames")])
    index = picked(pick, len(frames), name)
    with keyed_by_lines(name, keys=index):
        return _from_frames(top, [frames[i] for i in index], repair, name)


def _from_frames(top: dict[str, Any], frames: list[Any], repair: bool, name: str) -> Keyframes:
    """Keys from the frames kept of a ``transforms.json`` (``top``)."""
    plain = all(isinstance(frame, dict) and INTRINSICS.isdisjoint(frame) for frame in frames)
    poses = plain_array([frame.get("transform_matrix") for frame in frames], (4, 4)) if plain else None
    if poses is not None:  # the common case: one set of intrinsics, at the top level
        value, square = _fov({}, top, None)
        fov: list[float | None] = [value] * len(frames)
    else:
        poses, fov, square = _frames(frames, top)
    poses = rigid(poses, "transform_matrix", repair)
    if square:
        warnings.warn(
            f"{name}: camera_angle_x without w and h; the vertical field of view assumes square images", CamlieWarning, stacklevel=3)
    have = [k for k, v in enumerate(fov) if v is not None]
    if 0 < len(have) < len(fov):
        warnings.warn(f"{name}: only some frames have intrinsics (frame {have[0]} does, frame {fov.index(None)} does not); the keys get no field of view", CamlieWarning, stacklevel=3)
    fovs = np.array(fov, dtype=float) if len(have) == len(fov) else None
    return Keyframes(poses=poses, times=_times(frames, name), fov=fovs, axes=AXES, up=np.array(UP))


def _frames(frames: list[Any], top: dict[str, Any]) -> tuple[np.ndarray, list[float | None], bool]:
    """Poses and fov frame by frame, with every problem found."""
    problems: list[Problem] = []
    poses = np.tile(np.eye(4), (len(frames), 1, 1))
    fov: list[float | None] = []
    square = False
    for k, frame in enumerate(frames):
        try:
            frame = mapping(frame, "a frame", k, "frames")
            poses[k] = matrix(frame.get("transform_matrix"), "", k, "transform_matrix")
            value, assumed = _fov(frame, top, k)
            fov.append(value)
            square |= assumed
        except InputError as error:
            problems += error.problems
    if problems:
        raise InputError(problems)
    return poses, fov, square


def _fov(frame: dict[str, Any], top: dict[str, Any], k: int | None) -> tuple[float | None, bool]:
    """The vertical fov in degrees of one frame (or ``None``), and whether square images were assumed."""

    def get(key: str) -> float | None:
        value = frame[key] if key in frame else top.get(key)
        if value is None:
            return None
        return number(value, "", k if key in frame else None, key, positive=True)

    h, w, fl_y, fl_x = get("h"), get("w"), get("fl_y"), get("fl_x")
    if fl_y is not None and h is not None:
        return math.degrees(2.0 * math.atan(h / (2.0 * fl_y))), False
    angle_y = get("camera_angle_y")
    if angle_y is not None:
        return math.degrees(angle_y), False
    angle_x = get("camera_angle_x")
    if angle_x is not None:
        if w is not None and h is not None:
            return math.degrees(2.0 * math.atan(math.tan(angle_x / 2.0) * h / w)), False
        return math.degrees(angle_x), True
    if fl_x is not None and h is not None:
        return math.degrees(2.0 * math.atan(h / (2.0 * fl_x))), False
    return None, False


def _times(frames: list[dict[str, Any]], name: str) -> np.ndarray | None:
    if not all("time" in frame and is_number(frame["time"]) for frame in frames):
        return None
    times = np.array([frame["time"] for frame in frames], dtype=float)
    if np.all(np.isfinite(times)) and np.all(np.diff(times) > 0):
        return times
    warnings.warn(f"{name}: the frames' 'time' values do not increase strictly; they are ignored", CamlieWarning, stacklevel=4)
    return None
