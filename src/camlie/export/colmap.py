"""``colmap``: a COLMAP text model's ``images.txt``, and the ``cameras.txt`` beside it.

- ``images.txt``: COLMAP's header comments, then per frame ``IMAGE_ID QW QX QY QZ TX TY TZ
  CAMERA_ID NAME`` and an empty line of 2D points. World-to-camera: ``q`` (scalar **first**) and
  ``t = -R^T C`` map world points into the camera, in OpenCV camera axes (x right, y down, z
  forward), whatever the path's axes. ``IMAGE_ID`` counts from 1; ``NAME`` is
  ``frame_00000.png`` for frame 0 (as :mod:`camlie.export.nerf` names them), so COLMAP's readers,
  and camlie's (which sort by name), keep the frame order. Quaternions are sign-continuous from
  frame to frame. A path that is not rigid (``linear``) is written with each frame's nearest
  rotation. No times: COLMAP has none.
- ``cameras.txt``: ``PINHOLE`` cameras, ``WIDTH HEIGHT fx fy cx cy``, from the vertical ``fov``
  (50 degrees when the path has none) and the render size (``--size``, default 1920x1080), with
  square pixels and the principal point at the centre. One camera (``CAMERA_ID`` 1) for all
  frames when the fov is constant; one per frame (``CAMERA_ID`` = ``IMAGE_ID``) when it varies,
  so that a zoom survives.
- The format cannot be told from an extension (``images.txt`` is ``.txt``): ``-o images.txt``
  picks it by name, any other name needs ``-f colmap``. ``cameras.txt`` is written into the
  directory of the output file, atomically like it; written to standard output (or a stream)
  only ``images.txt`` is written, with a :class:`~camlie.errors.CamlieWarning`.
"""

from __future__ import annotations

import warnings
from typing import BinaryIO

import numpy as np

from camlie.errors import CamlieWarning, InputError, option
from camlie.export import Options, atomic_output
from camlie.export.intrinsics import focal_lengths, frame_names, render_size, vertical_fovs
from camlie.export.text import CHUNK
from camlie.path import CameraPath

CAMERAS = "cameras.txt"


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    if options.target is not None and options.target.name.lower() == CAMERAS:
        raise InputError(f"cannot write images.txt to '{options.target}': COLMAP needs that name for the cameras; use {option('target', 'images.txt')}")
    cv = path.to_axes("opencv")
    n = len(cv)
    width, height = render_size(options, cv)
    focal = focal_lengths(vertical_fovs(cv), height)
    varying = bool(np.any(focal != focal[0]))
    x, y, z, w = cv.quaternions.T  # camera-to-world; world-to-camera is the conjugate
    q = np.stack([w, -x, -y, -z], -1)
    t = -np.einsum("nji,nj->ni", cv.rotations, cv.positions)  # -R^T C
    columns = np.hstack([q, t]) + 0.0
    names = frame_names(n)
    stream.write(
        "# Image list with two lines of data per image:\n"
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
        f"# Number of images: {n}, mean observations per image: 0\n".encode())
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        stream.write("".join(
            "%d %r %r %r %r %r %r %r %d %s\n\n" % (i + 1, *row, i + 1 if varying else 1, names[i])
            for i, row in zip(range(start, stop), columns[start:stop].tolist())
        ).encode())
        options.advance(stop - start)
    if options.target is None:
        warnings.warn(f"COLMAP's cameras.txt is written beside images.txt only in a file ({option('target')}); standard output "
                      "gets images.txt alone", CamlieWarning, stacklevel=2)
        return
    rows = [(1, focal[0])] if not varying else list(zip(range(1, n + 1), focal.tolist()))
    with atomic_output(options.target.with_name(CAMERAS)) as cameras:
        cameras.write(
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            f"# Number of cameras: {len(rows)}\n".encode())
        cameras.write("".join(
            "%d PINHOLE %d %d %r %r %r %r\n" % (camera_id, width, height, float(f), float(f), width / 2.0, height / 2.0)
            for camera_id, f in rows
        ).encode())
