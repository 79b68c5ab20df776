"""``nerfstudio``: a ``camera_path.json`` that ``ns-render camera-path`` renders as it is.

``{"camera_type": "perspective", "render_height", "render_width", "fps", "seconds",
"camera_path": [{"camera_to_world", "fov", "aspect"}]}``, the keys nerfstudio's
``get_path_from_json`` and ``render.py`` read:

- ``camera_to_world``: 16 numbers, the row-major 4x4 camera-to-world, in OpenGL camera axes
  (x right, y up, looking down -z), whatever the path's axes. A path that is not rigid
  (``linear``) is written with each frame's nearest rotation.
- ``fov``: vertical, degrees (50 when the path has none); nerfstudio makes the focal length
  ``render_height / 2 / tan(fov / 2)`` from it. ``aspect`` is ``render_width / render_height``.
- ``render_width`` x ``render_height``: ``--size``, default 1920x1080.
- Timing: ``ns-render`` plays the frames at ``len(camera_path) / seconds`` frames per second. With
  frames ``dt`` apart, ``fps`` is ``1 / dt`` and ``seconds`` is ``len * dt`` (each frame shows for
  ``dt``, the last included), so a video plays at the path's own pace. Frames not evenly spaced
  in time cannot keep their timing (a :class:`~camlie.errors.CamlieWarning`; ``fps`` is then the
  mean rate).
- No ``keyframes``: the path is dense, and ``ns-render`` needs only ``camera_path``.
"""

from __future__ import annotations

import json
import warnings
from typing import BinaryIO

import numpy as np

from camlie import se3
from camlie.errors import CamlieWarning
from camlie.export import Options
from camlie.export.intrinsics import render_size, vertical_fovs
from camlie.export.text import CHUNK
from camlie.path import CameraPath

DEFAULT_FPS = 30.0
"""Frame rate written for a path whose frames all have one time."""


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    gl = path.to_axes("opengl")
    width, height = render_size(options, gl)
    n = len(gl)
    span = float(gl.times[-1] - gl.times[0]) if n > 1 else 0.0
    fps = (n - 1) / span if span > 0 else DEFAULT_FPS
    if n > 2 and span > 0:
        steps = np.diff(gl.times)
        if np.ptp(steps) > 1e-6 * span / (n - 1):
            warnings.warn(
                "the path's frames are not evenly spaced in time, but nerfstudio plays them at a constant "
                f"rate; fps is their mean rate, {fps:.6g}", CamlieWarning, stacklevel=2)
    head = {"camera_type": "perspective", "render_height": height, "render_width": width, "fps": fps, "seconds": n / fps}
    stream.write(json.dumps(head)[:-1].encode() + b', "camera_path": [\n')
    poses = (se3.compose(gl.rotations, gl.positions) + 0.0).reshape(n, 16)
    fov = vertical_fovs(gl)
    aspect = width / height
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        rows = [
            json.dumps({"camera_to_world": pose, "fov": f, "aspect": aspect})
            for pose, f in zip(poses[start:stop].tolist(), fov[start:stop].tolist())
        ]
        stream.write(((",\n" if start else "") + ",\n".join(rows)).encode())
        options.advance(stop - start)
    stream.write(b"\n]}\n")
