"""``tum``: the TUM RGB-D trajectory format, ``timestamp tx ty tz qx qy qz qw`` per line.

Camera-to-world, scalar-last quaternion, space separated, ``#`` comments: what evo and the TUM
benchmark tools read. The poses are of the camera's optical frame (OpenCV axes: x right, y down,
z forward), as the TUM RGB-D and the SLAM systems that write TUM files define them, whatever the
path's axes, unless the caller asks for others (``axes=``, ``--out-axes``; see
the tum record's ``write_axes`` in :mod:`camlie.formats`). The first line, ``# camlie VERSION METHOD path, camera axes
AXES``, records the axes written; camlie's TUM reader honours it.
"""

from __future__ import annotations

from typing import BinaryIO

import numpy as np

from camlie.export import Options
from camlie.export.text import header_comment, write_rows
from camlie.path import ContinuousQuaternions, PathFrames


def write(path: PathFrames, stream: BinaryIO, options: Options) -> None:
    stream.write(header_comment(path) + b"# timestamp tx ty tz qx qy qz qw\n")
    quaternions = ContinuousQuaternions()
    for chunk in path.chunks(options.chunk):
        write_rows(stream, np.hstack([chunk.times[:, None], chunk.positions, quaternions(chunk)]), " ", options.advance)
