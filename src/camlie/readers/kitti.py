"""``kitti``: KITTI odometry poses, 12 numbers per line, the row-major 3x4 ``[R | t]``.

- Camera-to-world (camera ``i`` to camera 0's frame, the world of a KITTI sequence), in OpenCV
  camera axes (x right, y down, z forward): **opencv**.
- No times: key ``k`` is at ``k`` seconds unless ``--duration`` spreads the keys (KITTI keeps its
  timestamps in a separate ``times.txt``).
- The world up is ``-y`` (camera 0's y points down), which only breaks the tie of an exact half
  turn between two keys.
- Rotations are checked as in keyframe files (:data:`camlie.keyframes.ROUNDING_TOL`): rounded
  text is projected onto SO(3) silently, or with a warning naming the line where it is further off
  than rounding explains; a matrix that is not a rotation is an error naming the line, unless
  ``repair``.
"""

from __future__ import annotations

import numpy as np

from camlie import formats
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.readers._common import Pick, check_axes, data_lines, keyed_by_lines, numeric_rows, picked, rigid

FIELDS = [f"r{i}{j}" if j < 3 else f"t{i}" for i in range(3) for j in range(4)]
LINE = "a KITTI line is the row-major 3x4 matrix [R | t] (12 numbers)"
AXES = formats.assumed_axes("kitti")
UP = (0.0, -1.0, 0.0)


def parse(
    text: str, name: str = "<kitti>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a KITTI poses file (see the module docstring for the conventions)."""
    check_axes(axes, "kitti", AXES)
    lines = list(data_lines(text))
    if not lines:
        raise InputError(f"has no poses; {LINE}", name)
    with keyed_by_lines(name):
        values, numbers = numeric_rows(lines, FIELDS, LINE)
    index = picked(pick, len(values), name)
    values, numbers = values[index], numbers[index]
    poses = np.zeros((len(values), 4, 4))
    poses[:, :3, :] = values.reshape(-1, 3, 4)
    poses[:, 3, 3] = 1.0
    with keyed_by_lines(name, numbers, index):
        return Keyframes._trusted(poses=rigid(poses, "pose", repair), axes=AXES, up=np.array(UP))

