"""``tum``: the TUM RGB-D trajectory format, ``timestamp tx ty tz qx qy qz qw`` per line.

- Camera-to-world: ``t`` is the camera centre in the world, ``q`` the camera-to-world rotation,
  scalar last. Space separated; blank lines and ``#`` comments are skipped.
- Times: the timestamps, in seconds, which must not go backwards. A line that repeats the
  timestamp of the line before (trajectories merged or converted by other tools do this) is
  dropped, keeping the first pose, with one warning naming the lines.
- Camera axes: the format has no camera-axes convention of its own. The TUM RGB-D benchmark's
  poses are of the camera's optical frame (x right, y down, z forward), and so are the poses of
  the SLAM systems that write TUM files (ORB-SLAM, DSO, ...): **opencv**. A file that camlie wrote
  says its axes in its header (``# camlie 0.3.0 lie path, camera axes opencv``); that is honoured,
  so a camlie TUM file reads back as it was written. ``axes=`` (``--in-axes``) overrides both.
- Quaternions are normalised; one whose norm is off 1 by more than 0.01 gives a warning, a zero
  one is an error naming its line.
"""

from __future__ import annotations

from camlie import formats
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.readers._common import Pick, data_lines, declared_axes, keyed_by_lines, numeric_rows, picked, unit_quaternions, unrepeated

FIELDS = ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"]
LINE = "a TUM line is 'timestamp tx ty tz qx qy qz qw' (8 numbers)"
DEFAULT_AXES = formats.assumed_axes("tum")


def parse(
    text: str, name: str = "<tum>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a TUM trajectory file (see the module docstring for the conventions)."""
    del repair  # quaternions are always rotations; nothing to repair
    lines = list(data_lines(text))
    if not lines:
        raise InputError(f"has no poses; {LINE}", name)
    with keyed_by_lines(name):
        values, numbers = numeric_rows(lines, FIELDS, LINE)
    index = picked(pick, len(values), name)
    index = index[unrepeated(values[index, 0], numbers[index], name)]
    values, numbers = values[index], numbers[index]
    camera_axes = axes or declared_axes(text) or DEFAULT_AXES
    with keyed_by_lines(name, numbers, index):
        q = unit_quaternions(values[:, 4:8], "qx qy qz qw", lambda k: f"line {numbers[k]}", name)
        return Keyframes.from_positions(values[:, 1:4], quaternions=q, axes=camera_axes, times=values[:, 0])
