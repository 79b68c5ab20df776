"""``nerf``: a NeRF / instant-ngp / nerfstudio ``transforms.json``.

``{"camera_angle_x", "fl_x", "fl_y", "cx", "cy", "w", "h", "frames": [{"file_path",
"transform_matrix", "time"}]}``:

- ``transform_matrix``: camera-to-world, 4 rows of 4, in OpenGL camera axes (x right, y up,
  looking down -z), whatever the path's axes. A path that is not rigid (``linear``) is written
  with each frame's nearest rotation.
- Intrinsics of a pinhole camera with square pixels and the principal point at the centre, from
  the vertical ``fov`` (50 degrees when the path has none) and the render size (``--size``,
  default 1920x1080): ``fl_y = fl_x = h / (2 tan(fov / 2))``, ``camera_angle_x = 2 atan(w / (2 fl_x))``
  (radians). When the fov varies, ``fl_x`` and ``fl_y`` go on each frame instead (nerfstudio reads
  per-frame intrinsics only when the top level has none), and the top-level ``camera_angle_x`` is
  the first frame's.
- ``file_path``: ``images/frame_00000.png`` for frame 0, and so on (numbered from 0 as camlie's
  frames are; 5 digits, more for paths of more than 100,000 frames). No images are written: the
  names are where a renderer would put them.
- ``time``: the frame's time in seconds (not D-NeRF's normalised ``[0, 1]``).

This module also holds the pinhole helpers that the colmap and nerfstudio writers share.
"""

from __future__ import annotations

import json
import math
from typing import BinaryIO

import numpy as np

from camlie import se3
from camlie.errors import InputError
from camlie.export import Options
from camlie.export.text import CHUNK
from camlie.path import CameraPath

DEFAULT_FOV = 50.0
"""Vertical field of view (degrees) of a path without one."""
DEFAULT_SIZE = (1920, 1080)
"""Render ``(width, height)`` in pixels without ``--size``."""


def render_size(options: Options) -> tuple[int, int]:
    """``(width, height)``: ``options.size``, else :data:`DEFAULT_SIZE`."""
    if options.size is None:
        return DEFAULT_SIZE
    width, height = options.size
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v > 0 for v in (width, height)):
        raise InputError(f"--size must be two positive whole numbers of pixels, WIDTHxHEIGHT, not {width}x{height}")
    return int(width), int(height)


def vertical_fovs(path: CameraPath) -> np.ndarray:
    """The path's vertical fov per frame (degrees), or :data:`DEFAULT_FOV` on every frame."""
    return np.full(len(path), DEFAULT_FOV) if path.fov is None else np.asarray(path.fov, dtype=float)


def focal_lengths(fov: np.ndarray, height: int) -> np.ndarray:
    """Focal lengths in pixels of a pinhole camera ``height`` pixels high with vertical ``fov`` (degrees)."""
    return 0.5 * height / np.tan(np.radians(fov) / 2.0)


def frame_names(count: int, template: str = "frame_{}.png") -> list[str]:
    """``frame_00000.png`` ...: frames numbered from 0, 5 digits or as many as the count needs."""
    width = max(5, len(str(count - 1)))
    return [template.format(f"{i:0{width}d}") for i in range(count)]


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    gl = path.to_axes("opengl")
    width, height = render_size(options)
    focal = focal_lengths(vertical_fovs(gl), height)
    varying = bool(np.any(focal != focal[0]))
    head: dict[str, float] = {"camera_angle_x": 2.0 * math.atan(width / (2.0 * focal[0]))}
    if not varying:
        head.update(fl_x=float(focal[0]), fl_y=float(focal[0]))
    head.update(cx=width / 2.0, cy=height / 2.0, w=width, h=height)
    stream.write(json.dumps(head)[:-1].encode() + b', "frames": [\n')
    poses = se3.compose(gl.rotations, gl.positions) + 0.0
    names = frame_names(len(gl), "images/frame_{}.png")
    for start in range(0, len(gl), CHUNK):
        stop = min(start + CHUNK, len(gl))
        rows = []
        for i, pose, t in zip(range(start, stop), poses[start:stop].tolist(), gl.times[start:stop].tolist()):
            frame = {"file_path": names[i], "transform_matrix": pose, "time": t}
            if varying:
                frame.update(fl_x=float(focal[i]), fl_y=float(focal[i]))
            rows.append(json.dumps(frame))
        stream.write(((",\n" if start else "") + ",\n".join(rows)).encode())
        options.advance(stop - start)
    stream.write(b"\n]}\n")
