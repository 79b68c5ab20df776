"""``colmap``: a COLMAP text model: ``images.txt``, and beside it ``cameras.txt``, ``points3D.txt``,
``rigs.txt`` and ``frames.txt``, so that COLMAP and pycolmap load the folder as a model.

- ``images.txt``: COLMAP's header comments, then per frame ``IMAGE_ID QW QX QY QZ TX TY TZ
  CAMERA_ID NAME`` and an empty line of 2D points. World-to-camera: ``q`` (scalar **first**) and
  ``t = -R^T C`` map world points into the camera, in OpenCV camera axes (x right, y down, z
  forward), whatever the path's axes. ``IMAGE_ID`` counts from 1; ``NAME`` is
  ``frame_00000.png`` for frame 0 (as :mod:`camlie.export.nerf` names them), so COLMAP's readers,
  and camlie's (which sort by name), keep the frame order. Quaternions are sign-continuous from
  frame to frame. A path that is not rigid (``linear``) is written with each frame's nearest
  rotation. No times: COLMAP has none.
- ``cameras.txt``: ``PINHOLE`` cameras, ``WIDTH HEIGHT fx fy cx cy``, from the vertical ``fov``
  (50 degrees when the path has none) and the render size (``--size``, else the size of the keys'
  images, else 1920x1080), with square pixels and the principal point at the centre. One camera
  (``CAMERA_ID`` 1) for all frames when the fov is constant; one per frame (``CAMERA_ID`` =
  ``IMAGE_ID``) when it varies, so that a zoom survives.
- ``points3D.txt``: COLMAP's header and no points (a camera path has none; COLMAP and pycolmap
  refuse a text model without the file).
- ``rigs.txt`` and ``frames.txt`` (COLMAP >= 3.12): the trivial rig of each camera (that camera
  alone) and one frame per image, ``FRAME_ID`` = ``IMAGE_ID``, whose ``RIG_FROM_WORLD`` is the
  image's pose. COLMAP before 3.12 ignores them; COLMAP 3.12 and pycolmap 4 make the same rigs and
  frames when the files are absent, but read them when present: a ``frames.txt`` left beside the
  new ``images.txt`` by an earlier model would make the folder an inconsistent model, so camlie
  writes both.
- Every file carries ``# written by camlie VERSION`` after COLMAP's header. The side files are
  checked before anything is written (:mod:`camlie.export`): one that exists and was not written
  by camlie is refused unless ``force``.
- The format cannot be told from an extension (``images.txt`` is ``.txt``): ``-o images.txt``
  picks it by name, any other name needs ``-f colmap``. The side files go into the directory of
  the output file, atomically with it; written to standard output (or a stream) only
  ``images.txt`` is written, with a :class:`~camlie.errors.CamlieWarning`.
"""

from __future__ import annotations

import warnings
from typing import BinaryIO

import numpy as np

from camlie import formats
from camlie.errors import CamlieWarning, InputError, option
from camlie.export import Options, mark
from camlie.export.intrinsics import focal_varies, name_pattern, render_size, vertical_fovs
from camlie.export.text import Rows, numbered, slices
from camlie.path import ContinuousQuaternions, PathFrames
from camlie.pinhole import focal_lengths

SIDE_FILES = formats.get("colmap").side_files
"""The files written beside ``images.txt`` (the colmap record's ``side_files``)."""
CAMERAS, POINTS, RIGS, FRAMES = SIDE_FILES
BINARY_MODEL = ("cameras.bin", "images.bin", "points3D.bin", "rigs.bin", "frames.bin")
"""A binary model's files: COLMAP and pycolmap read them before a text model in the same folder."""


def write(path: PathFrames, stream: BinaryIO, options: Options) -> None:
    if options.target is not None:
        binary = [name for name in BINARY_MODEL if options.target.with_name(name).exists()]
        if binary:
            raise InputError(f"'{options.target.parent}' holds a binary COLMAP model ({', '.join(binary)}), which COLMAP and "
                             "pycolmap read instead of a text model beside it; write the text model into another folder")
        if options.target.name != "images.txt":
            warnings.warn(f"COLMAP reads a text model's images from 'images.txt', not '{options.target.name}': rename it "
                          "to load the model in COLMAP or pycolmap", CamlieWarning, stacklevel=2)
    cv = path.to_axes("opencv")
    n = len(cv)
    width, height = render_size(options, cv)
    varying = focal_varies(cv, height, options.chunk)  # then one camera per image, else camera 1 for all
    stream.write((
        "# Image list with two lines of data per image:\n"
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
        f"# Number of images: {n}, mean observations per image: 0\n" + mark()).encode())
    cameras = rigs = frames = None
    if options.side is None:
        warnings.warn(f"COLMAP's {', '.join(SIDE_FILES)} are written beside images.txt only in a file ({option('target')}); "
                      "standard output gets images.txt alone", CamlieWarning, stacklevel=2)
    else:
        used = n if varying else 1
        cameras = options.side(CAMERAS)
        _file(cameras, "Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
              f"# Number of cameras: {used}", "")
        _file(options.side(POINTS), "3D point list with one line of data per point:\n"
              "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n# Number of points: 0, mean track length: 0", "")
        rigs = options.side(RIGS)
        _file(rigs, "Rig calib list with one line of data per calib:\n#   RIG_ID, NUM_SENSORS, REF_SENSOR_TYPE, REF_SENSOR_ID, "
              f"SENSORS[] as (SENSOR_TYPE, SENSOR_ID, HAS_POSE, [QW, QX, QY, QZ, TX, TY, TZ])\n# Number of rigs: {used}", "")
        frames = options.side(FRAMES)
        _file(frames, "Frame list with one line of data per frame:\n#   FRAME_ID, RIG_ID, RIG_FROM_WORLD[QW, QX, QY, QZ, TX, TY, TZ], "
              f"NUM_DATA_IDS, DATA_IDS[] as (SENSOR_TYPE, SENSOR_ID, DATA_ID)\n# Number of frames: {n}", "")
    images = Rows(f"%d %r %r %r %r %r %r %r %d {name_pattern(n)}\n\n")  # IMAGE_ID, the pose, CAMERA_ID, the frame
    frame_rows = Rows("%d %d %r %r %r %r %r %r %r 1 CAMERA %d %d\n")
    camera_rows = Rows(f"%d PINHOLE {width} {height} %r %r {width / 2.0!r} {height / 2.0!r}\n")
    rig_rows = Rows("%d 1 CAMERA %d\n")
    quaternions = ContinuousQuaternions()
    for begin, chunk in numbered(cv, options.chunk):
        count, stop = len(chunk), begin + len(chunk)
        x, y, z, w = quaternions(chunk).T  # camera-to-world; world-to-camera is the conjugate
        t = -np.einsum("nji,nj->ni", chunk.rotations, chunk.positions)  # -R^T C
        image = np.arange(begin + 1, stop + 1, dtype=float)
        camera = image if varying else np.ones(count)
        block = np.column_stack([image, w, -x, -y, -z, t, camera, image - 1]) + 0.0  # -0.0 prints as 0.0
        for part in slices(block):
            fields = images.fields(part)  # each pose formatted once, for both files
            stream.write(images.joined(fields, len(part)))
            if frames is not None:
                number, pose, cam = fields[0], fields[1:8], fields[8]
                frames.write(frame_rows.joined([number, cam, *pose, cam, number], len(part)))
        if cameras is not None and rigs is not None and (varying or begin == 0):
            ids = camera if varying else camera[:1]
            focal = focal_lengths(vertical_fovs(chunk), height)[: len(ids)]
            camera_rows.write(cameras, np.column_stack([ids, focal, focal]))
            rig_rows.write(rigs, np.column_stack([ids, ids]))
        options.advance(count)


def _file(stream: BinaryIO, header: str, body: str) -> None:
    """A side file's COLMAP ``header`` comments, camlie's mark, and ``body``."""
    stream.write(("# " + header + "\n" + mark() + body).encode())
