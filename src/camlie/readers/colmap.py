"""``colmap``: a COLMAP text model's ``images.txt`` (and the ``cameras.txt`` beside it, for the fov).

- Each image is two lines: ``IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME``, then its 2D points
  (ignored, and possibly empty). ``#`` comment lines and blank lines between images are skipped,
  as COLMAP's own reader does.
- World-to-camera: ``q`` (scalar **first**) and ``t`` map world points into the camera, so the
  camera centre is ``-R^T t``. OpenCV camera axes (x right, y down, z forward): **opencv**.
- Order: keys are sorted by ``NAME``, in natural order (``frame_2`` before ``frame_10``), which is
  the capture order of image sequences in practice; ``IMAGE_ID`` follows registration order in
  many reconstructions and is not a time order. Names that tie keep their ``IMAGE_ID`` order.
- No times: key ``k`` is at ``k`` seconds unless ``--duration`` spreads the keys.
- Field of view: from ``cameras.txt`` when it is given (:func:`camlie.readers.load` reads the one
  beside ``images.txt``): the vertical fov ``2 atan(HEIGHT / (2 fy))`` of each image's camera, for
  the pinhole-projection models (``SIMPLE_PINHOLE``, ``PINHOLE``, ``SIMPLE_RADIAL``, ``RADIAL``,
  ``OPENCV``, ``FULL_OPENCV``). Fisheye models, unknown models or cameras missing from the file
  give no fov, with a warning.
- Image size: ``Keyframes.size`` is the ``WIDTH HEIGHT`` of the images' cameras (the most common,
  with a warning, when they differ), the default size of the outputs with intrinsics.
- What an ideal pinhole drops: per camera, its distortion parameters, a principal point off the
  image centre and ``fx != fy``, in ``Keyframes.dropped``; the outputs with intrinsics say so in a
  notice (:func:`camlie.export.intrinsics.render_size`).
- The world up is taken as ``-y`` (COLMAP's world starts as a camera frame, y down); it only breaks
  the tie of an exact half turn between two keys.
"""

from __future__ import annotations

import math
import warnings
from collections import Counter
from typing import NamedTuple

import numpy as np

from camlie import formats, so3
from camlie.errors import CamlieWarning, InputError, Problem, option
from camlie.keyframes import Keyframes
from camlie.readers._common import Pick, check_axes, keyed_by_lines, natural_key, picked, unit_quaternions

AXES = formats.assumed_axes("colmap")
UP = (0.0, -1.0, 0.0)
IMAGE_FIELDS = ["IMAGE_ID", "QW", "QX", "QY", "QZ", "TX", "TY", "TZ", "CAMERA_ID"]
IMAGE_LINE = "an images.txt image line is 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'"
CAMERA_LINE = "a cameras.txt line is 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]'"
PARAMS = {
    "SIMPLE_PINHOLE": ("f", "cx", "cy"),
    "PINHOLE": ("fx", "fy", "cx", "cy"),
    "SIMPLE_RADIAL": ("f", "cx", "cy", "k"),
    "RADIAL": ("f", "cx", "cy", "k1", "k2"),
    "OPENCV": ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2"),
    "FULL_OPENCV": ("fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"),
}
"""Pinhole-projection camera models (COLMAP's ``models.h``) -> the names of their params; those
other than ``f``, ``fx``, ``fy``, ``cx``, ``cy`` are distortion."""
CENTRE_TOL = 0.01
"""Pixels a principal point may lie off the image centre before the notes say it is dropped."""


class Camera(NamedTuple):
    """A ``cameras.txt`` line."""

    model: str
    width: int
    height: int
    params: list[float]
    line: int


def parse(
    text: str, name: str = "<images.txt>", *, repair: bool = False, axes: str | None = None,
    cameras: str | None = None, cameras_name: str = "cameras.txt", pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of an ``images.txt``; ``cameras`` is the text of its ``cameras.txt``,
    if any, for the field of view (see the module docstring for the conventions)."""
    del repair  # quaternions are always rotations; nothing to repair
    check_axes(axes, "colmap", AXES)
    with keyed_by_lines(name):
        images = _images(text)
    if not images:
        raise InputError(f"has no images; {IMAGE_LINE}, followed by a line of 2D points", name)
    images.sort(key=lambda image: (natural_key(image[3]), image[1][0]))
    index = picked(pick, len(images), name)
    images = [images[i] for i in index]
    numbers = np.array([image[0] for image in images])
    values = np.array([image[1] for image in images])
    with keyed_by_lines(name, numbers, index):
        q = unit_quaternions(values[:, [2, 3, 4, 1]], "QW QX QY QZ", lambda k: f"line {numbers[k]}", name)
        extrinsics = np.tile(np.eye(4), (len(images), 1, 1))
        extrinsics[:, :3, :3] = so3.matrix_from_quat(q)
        extrinsics[:, :3, 3] = values[:, 5:8]
        fov, size = None, None
        dropped: tuple[str, ...] = ()
        if cameras is not None:
            ids = [int(image[1][8]) for image in images]
            with keyed_by_lines(cameras_name):
                table = _cameras(cameras)
                fov = _fov(table, ids, cameras_name)
            size = _size(table, ids, cameras_name)
            dropped = _dropped(table, ids, cameras_name)
        return Keyframes.from_extrinsics(extrinsics, axes=AXES, fov=fov, up=np.array(UP), size=size, dropped=dropped)


def _images(text: str) -> list[tuple[int, list[float], int, str]]:
    """``(line number, the 9 numbers, CAMERA_ID, NAME)`` of each image line."""
    images = []
    problems: list[Problem] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line or line.startswith("#"):
            continue
        number = i
        i += 1  # the next line holds the image's 2D points, whatever it is
        parts = line.split(maxsplit=9)
        if len(parts) < 10:
            problems.append(Problem(f"line {number}: has {len(parts)} values, not 10; {IMAGE_LINE}"))
            continue
        values: list[float] = []
        for field, part in zip(IMAGE_FIELDS, parts[:9]):
            try:
                value = float(int(part)) if field.endswith("_ID") else float(part)
            except (ValueError, OverflowError):  # OverflowError: an id of 400 digits
                kind = "an integer" if field.endswith("_ID") else "a number"
                problems.append(Problem(f"line {number}: {part[:40]!r} is not {kind}; {IMAGE_LINE}", field=field))
                break
            values.append(value)
        else:
            images.append((number, values, int(values[8]), parts[9].strip()))
    if problems:
        raise InputError(problems)
    return images


def _cameras(text: str) -> dict[int, Camera]:
    """``CAMERA_ID -> Camera``."""
    cameras = {}
    problems: list[Problem] = []
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        try:
            if len(parts) < 4:
                raise ValueError(f"has {len(parts)} values")
            camera_id, model, width, height = int(parts[0]), parts[1].upper(), int(parts[2]), int(parts[3])
            params = [float(x) for x in parts[4:]]
            if not (0 < width < 2**31 and 0 < height < 2**31):
                raise ValueError("has a WIDTH or HEIGHT that is not a positive number of pixels")
        except ValueError as error:
            reason = str(error) if str(error).startswith("has ") else "has a value that is not a number"
            problems.append(Problem(f"line {number}: {reason}; {CAMERA_LINE}"))
            continue
        cameras[camera_id] = Camera(model, width, height, params, number)
    if problems:
        raise InputError(problems)
    return cameras


def _fov(cameras: dict[int, Camera], ids: list[int], cameras_name: str) -> np.ndarray | None:
    fov = []
    for camera_id in ids:
        if camera_id not in cameras:
            warnings.warn(f"{cameras_name}: has no camera {camera_id}; the keys get no field of view", CamlieWarning, stacklevel=4)
            return None
        model, width, height, params, number = cameras[camera_id]
        if model not in PARAMS:
            warnings.warn(
                f"{cameras_name}: line {number}: camera model {model} is not a pinhole projection; "
                "the keys get no field of view", CamlieWarning, stacklevel=4)
            return None
        names = PARAMS[model]
        if len(params) != len(names):
            raise InputError([Problem(f"line {number}: a {model} camera has {len(names)} parameters ({' '.join(names)}), not {len(params)}; {CAMERA_LINE}")])
        fy = params[names.index("fy" if "fy" in names else "f")]
        if not (width > 0 and height > 0 and fy > 0 and math.isfinite(fy)):
            raise InputError([Problem(f"line {number}: WIDTH ({width}), HEIGHT ({height}) and the focal length ({fy:g}) must be positive")])
        fov.append(math.degrees(2.0 * math.atan(height / (2.0 * fy))))
    return np.array(fov)


def _size(cameras: dict[int, Camera], ids: list[int], cameras_name: str) -> tuple[int, int] | None:
    """The ``(WIDTH, HEIGHT)`` of the images' cameras; the most common, with a warning, when they differ."""
    counts = Counter((cameras[i].width, cameras[i].height) for i in ids if i in cameras and cameras[i].width > 0 and cameras[i].height > 0)
    if not counts:
        return None
    (size, count), *others = counts.most_common()
    if others:
        sizes = ", ".join(f"{w}x{h} ({c} image{'s' * (c != 1)})" for (w, h), c in counts.most_common())
        warnings.warn(f"{cameras_name}: the images' cameras have {len(counts)} sizes, {sizes}; the outputs with intrinsics "
                      f"default to the most common, {size[0]}x{size[1]} ({option('size')} sets another)", CamlieWarning, stacklevel=4)
    return size


def _dropped(cameras: dict[int, Camera], ids: list[int], cameras_name: str) -> tuple[str, ...]:
    """Per camera the images use, what an ideal pinhole camera (square pixels, principal point at the
    centre, no distortion) does not keep of it."""
    notes = []
    for camera_id in sorted(set(ids) & set(cameras)):
        model, width, height, params, number = cameras[camera_id]
        if model not in PARAMS or len(params) != len(PARAMS[model]):
            continue
        value = dict(zip(PARAMS[model], params))
        lost = [f"distortion {' '.join(f'{k}={v:.6g}' for k, v in value.items() if k[0] in 'kp')}"] if any(
            v != 0 for k, v in value.items() if k[0] in "kp") else []
        if max(abs(value["cx"] - width / 2), abs(value["cy"] - height / 2)) >= CENTRE_TOL:
            lost.append(f"principal point ({value['cx']:.6g}, {value['cy']:.6g}), not the image centre ({width / 2:g}, {height / 2:g})")
        if "fx" in value and value["fx"] != value["fy"]:
            lost.append(f"fx {value['fx']:.6g} unlike fy {value['fy']:.6g} (square pixels kept from fy)")
        if lost:
            notes.append(f"{cameras_name}: camera {camera_id} ({model} {width}x{height}): {'; '.join(lost)}")
    return tuple(notes)

