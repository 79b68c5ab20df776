"""``nerf``: a NeRF / instant-ngp / nerfstudio ``transforms.json``.

- ``frames[].transform_matrix``: camera-to-world 4x4 (rows; 3 rows with the bottom row implied are
  accepted too), in OpenGL camera axes (x right, y up, looking down -z): **opengl**.
- Order: the frames sorted by ``file_path`` in natural order (``frame_2`` before ``frame_10``), as
  nerfstudio's dataparser sorts them (by path; the same order for zero-padded names) and as camlie's
  COLMAP reader does: ns-process-data and instant-ngp's colmap2nerf list frames in COLMAP's
  registration order, which zig-zags through the capture. A
  :class:`~camlie.errors.CamlieNotice` says when this changed the order. Frames whose ``time``
  values increase strictly in file order (camlie's own output), frames without a ``file_path``
  each, and ``order="file"`` keep the file order.
- Times: a ``time`` on every frame, in seconds, when they increase strictly (camlie's nerf writer
  puts them there); otherwise none, with a warning if they were there but out of order (D-NeRF's
  normalised times of shuffled frames). Without times key ``k`` is at ``k`` seconds.
- Field of view (vertical, degrees), per frame, with a frame's own intrinsics (nerfstudio puts
  ``fl_x``, ``fl_y``, ``w``, ``h``, ... on frames when they differ) overriding the top-level ones,
  the first that applies of: ``fl_y`` with ``h`` (``2 atan(h / (2 fl_y))``); ``camera_angle_y``
  (radians); ``camera_angle_x`` (radians) with ``w`` and ``h`` (``2 atan(tan(x / 2) h / w)``), or
  alone, assuming square images as the NeRF synthetic scenes have, with a warning; ``fl_x`` with
  ``h`` (square pixels). No intrinsics: no fov.
- Image size: ``w`` x ``h`` (a frame's own overriding the top level) is
  :attr:`~camlie.keyframes.Keyframes.size`, the default render size (the first frame's, with a
  notice, when the frames differ). What camlie's ideal pinhole outputs drop of the lens (distortion
  ``k1 k2 k3 k4 p1 p2``, the principal point ``cx cy`` off the image centre, ``fl_x != fl_y``,
  fisheye) is :attr:`~camlie.keyframes.Keyframes.dropped`, which those writers say once.
- The world up is ``+z`` (nerfstudio's and the NeRF synthetic scenes'); it only breaks the tie of
  an exact half turn between two keys.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from camlie import formats
from camlie.errors import CamlieNotice, CamlieWarning, InputError, Problem, option
from camlie.keyframes import Keyframes
from camlie.sources import parse_json
from camlie.readers._common import (Pick, check_axes, is_number, keyed_by_lines, mapping, matrix, natural_key, number,
                                    picked, plain_array, rigid)

AXES = formats.assumed_axes("nerf")
UP = (0.0, 0.0, 1.0)
INTRINSICS = {"w", "h", "fl_x", "fl_y", "camera_angle_x", "camera_angle_y"}
"""The intrinsics that decide the fov, at the top level or on a frame."""
DISTORTION = ("k1", "k2", "k3", "k4", "p1", "p2")
"""Lens distortion coefficients of a transforms.json (OpenCV's and instant-ngp's names)."""
ORDERS = ("name", "file")


def parse(
    text: str, name: str = "<transforms.json>", *, repair: bool = False, axes: str | None = None, order: str = "name",
    pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a ``transforms.json`` (see the module docstring for the conventions);
    ``order`` ``"name"`` (natural ``file_path`` order) or ``"file"``; ``pick`` chooses frames in that order."""
    check_axes(axes, "nerf", AXES)
    if order not in ORDERS:
        raise InputError(f"unknown order {order!r}; choose one of {', '.join(ORDERS)}")
    document = parse_json(text, name)
    with keyed_by_lines(name):
        return from_document(document, repair=repair, name=name, order=order, pick=pick)


def from_document(
    document: Any, *, repair: bool = False, name: str = "<transforms.json>", order: str = "name", pick: Pick | None = None,
) -> Keyframes:
    """Keys from a parsed ``transforms.json``: its frames in ``order``, those ``pick`` chooses (all by
    default); messages name the frames by their place in the file."""
    top = mapping(document, "a transforms.json document")
    frames = top.get("frames")
    if not isinstance(frames, list) or len(frames) < 2:
        have = f"{len(frames)} frame(s)" if isinstance(frames, list) else "no 'frames' list"
        raise InputError([Problem(f"has {have}; a transforms.json holds 'frames' with a 'transform_matrix' each, at least 2", field="frames")])
    times = _times(frames, name)
    ordered = _name_order(frames, name) if order == "name" and times is None else None
    index = picked(pick, len(frames), name)
    index = index if ordered is None else ordered[index]
    with keyed_by_lines(name, keys=index):
        return _from_frames(top, [frames[i] for i in index], None if times is None else times[index], repair, name)


def _from_frames(top: dict[str, Any], frames: list[Any], times: np.ndarray | None, repair: bool, name: str) -> Keyframes:
    """Keys from the frames kept of a ``transforms.json`` (``top``), in order, at ``times``."""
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
    return Keyframes._trusted(poses=poses, times=times, fov=fovs, axes=AXES, up=np.array(UP), size=_size(frames, top, name),
                              dropped=_dropped(frames, top, name))


def _name_order(frames: list[Any], name: str) -> np.ndarray | None:
    """The frames' indices in natural ``file_path`` order, or ``None`` when that is file order
    (or some frame has no ``file_path``); a notice when it is not."""
    paths = [frame.get("file_path") if isinstance(frame, dict) else None for frame in frames]
    if not all(isinstance(p, str) for p in paths):
        return None
    index = np.array(sorted(range(len(paths)), key=lambda k: natural_key(str(paths[k]))))
    if np.array_equal(index, np.arange(len(paths))):
        return None
    moved = int(np.count_nonzero(index != np.arange(len(paths))))
    warnings.warn(
        f"{name}: frames re-ordered by file_path ({moved} of {len(paths)} moved; the first is now {paths[index[0]]!r}), as "
        f"nerfstudio's dataparser does; keep file order with {option('order', 'file')}", CamlieNotice, stacklevel=4)
    return index


def _finite(value: Any) -> float | None:
    return float(value) if is_number(value) and math.isfinite(value) else None


def _size(frames: list[Any], top: dict[str, Any], name: str) -> tuple[int, int] | None:
    """The images' ``(w, h)``: a frame's own or the top level's; the first frame's when they differ."""
    sizes: list[tuple[int, int] | None] = []
    for frame in frames:
        w, h = (_finite(frame.get(key, top.get(key))) if isinstance(frame, dict) else None for key in ("w", "h"))
        sizes.append((int(w), int(h)) if w is not None and h is not None and w.is_integer() and h.is_integer() and 0 < w < 1e6 and 0 < h < 1e6 else None)
    if sizes[0] is None or any(size is None for size in sizes):
        return None
    size = sizes[0]
    if len(set(sizes)) > 1:
        warnings.warn(f"{name}: the frames have {len(set(sizes))} image sizes; outputs default to the first frame's, "
                      f"{size[0]}x{size[1]} ({option('size')} to choose)", CamlieNotice, stacklevel=4)
    return size


def _dropped(frames: list[Any], top: dict[str, Any], name: str) -> tuple[str, ...]:
    """What camlie's ideal pinhole outputs drop of this capture's lens: a note naming the file for
    each set of intrinsics (the top level's, or a frame's own) that has more than a pinhole."""
    notes: dict[str, None] = {}
    for frame in frames:
        if not isinstance(frame, dict):
            continue
        get = lambda key: frame.get(key, top.get(key))  # noqa: E731
        found = [f"distortion {' '.join(f'{key}={_finite(get(key)):g}' for key in DISTORTION if _finite(get(key)))}"]
        found = found if any(_finite(get(key)) for key in DISTORTION) else []
        if get("is_fisheye") is True or str(get("camera_model")).upper().startswith(("OPENCV_FISHEYE", "FISHEYE")):
            found.append("a fisheye projection")
        w, h, cx, cy, fx, fy = (_finite(get(key)) for key in ("w", "h", "cx", "cy", "fl_x", "fl_y"))
        if w is not None and h is not None and cx is not None and cy is not None and max(abs(cx - w / 2) / w, abs(cy - h / 2) / h) > 1e-6:
            found.append(f"principal point ({cx:g}, {cy:g}), not the image centre ({w / 2:g}, {h / 2:g})")
        if fx is not None and fy is not None and abs(fx - fy) > 1e-9 * fy:
            found.append(f"fl_x {fx:g} != fl_y {fy:g} (non-square pixels)")
        if found:
            notes[f"{name}: {'; '.join(found)}"] = None
    return tuple(notes)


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
    if not all(isinstance(frame, dict) and is_number(frame.get("time")) for frame in frames):
        return None
    times = np.array([frame["time"] for frame in frames], dtype=float)
    if np.all(np.isfinite(times)) and np.all(np.diff(times) > 0):
        return times
    warnings.warn(f"{name}: the frames' 'time' values do not increase strictly; they are ignored", CamlieWarning, stacklevel=4)
    return None
