"""``kitti``: KITTI odometry poses, the row-major 3x4 ``[R | t]`` of each frame on one line.

Camera-to-world in OpenCV camera axes (x right, y down, z forward), whatever the path's axes: the
writer converts with ``path.to_axes("opencv")``. No header and no times (KITTI keeps timestamps
in a separate ``times.txt``). Numbers at full float64 precision (shortest round-trip repr). A
path that is not rigid (``linear``) is written with each frame's nearest rotation, since KITTI
tools expect rigid poses.
"""

from __future__ import annotations

from typing import BinaryIO

from camlie import se3
from camlie.export import Options
from camlie.export.text import write_rows
from camlie.path import PathFrames


def write(path: PathFrames, stream: BinaryIO, options: Options) -> None:
    for cv in path.to_axes("opencv").chunks(options.chunk):
        poses = se3.compose(cv.rotations, cv.positions)
        write_rows(stream, poses[:, :3, :].reshape(-1, 12), " ", options.advance)
