"""``nerfstudio``: a nerfstudio ``camera_path.json``, as its viewer, its Blender add-on or camlie write it.

Camera-to-world poses in OpenGL camera axes (x right, y up, looking down -z): **opengl**; ``fov``
is the vertical field of view in degrees. The world up is ``+z`` (nerfstudio's), which only breaks
the tie of an exact half turn between two keys. Two parts of the file can be read:

- ``camera_path`` (the default, :func:`parse`): the dense frames that ``ns-render camera-path``
  renders, ``{camera_to_world: 16 numbers, row-major, fov, aspect}`` each. Times: ``ns-render``
  plays the frames at ``len(camera_path) / seconds`` frames per second, so frame ``i`` is at
  ``i * seconds / len(camera_path)`` (the first at 0); without ``seconds`` (or with ``fps`` only,
  ``i / fps``), key ``k`` is at ``k`` seconds.
- ``keyframes`` (:func:`parse_keyframes`, the reader named ``nerfstudio-keyframes``): the viewer's
  own keys, ``{matrix, fov, ...}``. ``matrix`` is 16 numbers whose order depends on the writer: a
  list from the viser viewer (nerfstudio >= 1.0) is **row-major**; a string holding a list, from
  the legacy three.js viewer and the Blender add-on (three.js ``Matrix4.toArray()``), is
  **column-major**. A matrix whose bottom row is not ``0 0 0 1`` in its expected order but is in
  the other is read in the other order. Times, as each viewer plays them:

  - the viser viewer's transitions: ``default_transition_sec``, or a keyframe's
    ``override_transition_sec`` when ``override_transition_enabled``, is the time from the
    previous keyframe to this one (keyframe 0's is a loop's closing leg);
  - else the legacy viewer's ``properties`` ``TIME``: a fraction ``0..1`` of ``seconds`` (read as
    seconds without it); with ``is_cycle`` the viewer plays keyframe ``k`` of ``n`` at
    ``TIME * (n - 1) / n`` of ``seconds`` and the first again at ``seconds``, so the keys are
    ``TIME * seconds * (n - 1) / n`` and the closing leg ends at ``seconds``;
  - else none.

  ``is_cycle`` makes the keys a loop (:attr:`Keyframes.loop`, with the closing leg's
  :attr:`Keyframes.loop_seconds`), and ``fps`` is :attr:`Keyframes.fps`, so that
  :func:`camlie.interpolate` by default renders the frames the viewer rendered: ``fps`` per
  second over the path, the end (a loop's seam) one step after the last frame.

Both parts: ``render_width`` x ``render_height`` is :attr:`Keyframes.size`, the default render size.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from camlie import formats
from camlie.errors import InputError, Problem, option
from camlie.keyframes import Keyframes
from camlie.sources import parse_json
from camlie.readers._common import Pick, check_axes, is_number, keyed_by_lines, mapping, matrix, number, picked, plain_array, rigid

AXES = formats.assumed_axes("nerfstudio")
UP = (0.0, 0.0, 1.0)
_BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])


def parse(
    text: str, name: str = "<camera_path.json>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the dense ``camera_path`` of a nerfstudio camera path file."""
    check_axes(axes, "nerfstudio", AXES)
    document = parse_json(text, name)
    with keyed_by_lines(name):
        return from_document(document, repair=repair, name=name, pick=pick)


def parse_keyframes(
    text: str, name: str = "<camera_path.json>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the ``keyframes`` of a nerfstudio camera path file (the viewer's own keys)."""
    check_axes(axes, "nerfstudio", AXES)
    document = parse_json(text, name)
    with keyed_by_lines(name):
        return from_document(document, repair=repair, part="keyframes", name=name, pick=pick)


def from_document(
    document: Any, *, repair: bool = False, part: str = "camera_path", name: str = "<camera_path.json>", pick: Pick | None = None,
) -> Keyframes:
    """Keys from a parsed camera path file's ``camera_path`` or ``keyframes``, those ``pick`` chooses
    (all by default): the frames of ``camera_path`` before they are checked, at their times in the
    whole path; the ``keyframes`` (a few, whose times and loop depend on every one) once read."""
    top = mapping(document, "a nerfstudio camera path document")
    items = top.get(part)
    if not isinstance(items, list) or len(items) < 2:
        have = f"{len(items)} item(s)" if isinstance(items, list) else f"no '{part}' list"
        hint = f" ({option('format', 'nerfstudio-keyframes', where='load')} reads the keyframes instead)" if part == "camera_path" and isinstance(top.get("keyframes"), list) else ""
        raise InputError([Problem(f"has {have}; a camera path needs at least 2{hint}", field=part)])
    index = picked(pick, len(items), name)
    dense = part == "camera_path"
    field = "camera_to_world" if dense else "matrix"
    chosen = [items[i] for i in index] if dense else items
    plain = dense and all(isinstance(item, dict) for item in chosen)
    poses = plain_array([item.get(field) for item in chosen], (16,)) if plain else None
    fov = plain_array([item.get("fov") for item in chosen], ()) if poses is not None else None
    with keyed_by_lines(name, keys=index if dense else None):
        if poses is None or fov is None:
            poses, fov = _items(chosen, part, field)
        poses = rigid(poses.reshape(-1, 4, 4), field, repair)
        size = _size(top)
        if dense:
            times = _path_times(top, len(items))
            return Keyframes._trusted(poses=poses, times=None if times is None else times[index], fov=fov, axes=AXES, up=np.array(UP), size=size)
    times, loop_seconds = _key_times(top, items)
    fps = number(top["fps"], "", None, "fps", positive=True) if top.get("fps") is not None else None
    keys = Keyframes._trusted(poses=poses, times=times, fov=fov, axes=AXES, up=np.array(UP), size=size,
                              loop=top.get("is_cycle") is True, loop_seconds=loop_seconds, fps=fps)
    return keys if len(index) == len(keys) else keys.select(index)


def _items(items: list[Any], part: str, field: str) -> tuple[np.ndarray, np.ndarray]:
    """Poses and fov item by item, with every problem found."""
    problems: list[Problem] = []
    poses = np.tile(np.eye(4), (len(items), 1, 1))
    fov = np.zeros(len(items))
    for k, item in enumerate(items):
        try:
            item = mapping(item, f"an item of '{part}'", k, part)
            poses[k] = matrix(item.get(field), "", k, field) if part == "camera_path" else _keyframe_matrix(item.get(field), k)
            fov[k] = number(item.get("fov"), "", k, "fov", positive=True)
        except InputError as error:
            problems += error.problems
    if problems:
        raise InputError(problems)
    return poses, fov


def _keyframe_matrix(value: Any, k: int) -> np.ndarray:
    column_major = isinstance(value, str)
    if column_major:
        try:
            value = json.loads(value)
        except (json.JSONDecodeError, RecursionError):
            raise InputError([Problem(f"is a string that does not hold a JSON list of 16 numbers: {value[:40]!r}", k, "matrix")]) from None
    if not (isinstance(value, list) and len(value) == 16 and all(is_number(x) for x in value)):
        raise InputError([Problem(f"should be 16 numbers (a 4x4 matrix), not {str(value)[:40]}", k, "matrix")])
    rows = np.array(value, dtype=float).reshape(4, 4)
    expected, other = (rows.T, rows) if column_major else (rows, rows.T)
    if not np.allclose(expected[3], _BOTTOM, rtol=0, atol=1e-9) and np.allclose(other[3], _BOTTOM, rtol=0, atol=1e-9):
        return other
    return expected


def _path_times(top: dict[str, Any], n: int) -> np.ndarray | None:
    if top.get("seconds") is not None:
        seconds = number(top["seconds"], "", None, "seconds", positive=True)
        return np.arange(n) * (seconds / n)
    if top.get("fps") is not None:
        return np.arange(n) / number(top["fps"], "", None, "fps", positive=True)
    return None


def _size(top: dict[str, Any]) -> tuple[int, int] | None:
    """``(render_width, render_height)`` when both are whole numbers of pixels."""
    values: list[Any] = [top.get(key) for key in ("render_width", "render_height")]
    if all(is_number(v) and float(v).is_integer() and 0 < v < 1e6 for v in values):
        return int(values[0]), int(values[1])
    return None


def _key_times(top: dict[str, Any], items: list[dict[str, Any]]) -> tuple[np.ndarray | None, float | None]:
    """The keyframes' times, and a loop's closing leg (see the module docstring)."""
    cycle = top.get("is_cycle") is True
    if top.get("default_transition_sec") is not None:
        default = number(top["default_transition_sec"], "", None, "default_transition_sec", positive=True)
        steps = [
            number(item["override_transition_sec"], "", k, "override_transition_sec", positive=True)
            if item.get("override_transition_enabled") is True and item.get("override_transition_sec") is not None else default
            for k, item in enumerate(items)
        ]
        return np.concatenate([[0.0], np.cumsum(steps[1:])]), (steps[0] if cycle else None)
    fractions = [_legacy_time(item.get("properties")) for item in items]
    if not all(t is not None for t in fractions):
        return None, None
    seconds = number(top["seconds"], "", None, "seconds", positive=True) if top.get("seconds") is not None else 1.0
    share = (len(items) - 1) / len(items) if cycle else 1.0
    times = np.array(fractions, dtype=float) * (seconds * share)
    closing = seconds - times[-1] if cycle else None
    if closing is not None and not closing > 0:
        raise InputError([Problem(f"the last keyframe's TIME plays at {times[-1]:g} s, not before the end of the loop at "
                                  f"{seconds:g} s ('seconds'), so the loop has no closing leg", len(items) - 1, "properties")])
    return times, closing


def _legacy_time(properties: Any) -> float | None:
    """``TIME`` from the legacy viewer's ``properties``, a string like ``[["FOV",50],["TIME",0]]``."""
    if not isinstance(properties, str):
        return None
    try:
        pairs = json.loads(properties)
    except (json.JSONDecodeError, RecursionError):
        return None
    if isinstance(pairs, list):
        for pair in pairs:
            if isinstance(pair, list) and len(pair) == 2 and pair[0] == "TIME" and is_number(pair[1]):
                return float(pair[1])
    return None
