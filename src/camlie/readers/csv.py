"""``csv``: camlie's own CSV output, ``frame,time,x,y,z,qx,qy,qz,qw`` (plus ``fov``), as
:mod:`camlie.export.csv` writes it.

- Camera-to-world: the camera centre ``x, y, z`` and the camera-to-world quaternion, scalar last.
- Times: the ``time`` column (a row repeating the time of the row before is dropped, with a
  warning, as in :mod:`camlie.readers.tum`); the channels ``fov`` (vertical degrees),
  ``focus_distance``, ``fstop`` and ``roll`` from their columns when there are some, and
  ``focal_length`` (on a 36 x 24 mm sensor) only without ``fov``; a frame's pose includes its
  roll, which the key keeps as ``roll`` instead (:func:`camlie.readers._common.path_channels`).
- Camera axes: camlie writes them in the first line, ``# camlie VERSION METHOD path, camera axes
  AXES``; that is honoured, so a camlie CSV reads back as the same cameras. A CSV without that line
  (written by camlie before 0.3, or by hand) is taken as **opengl**, camlie's default.
  ``axes=`` (``--in-axes``) overrides both.
- ``#`` lines are comments (``pandas.read_csv(path, comment="#")`` reads the same table).
- Columns are found by their header names, so extra columns are ignored.
"""

from __future__ import annotations

import numpy as np

from camlie import formats, se3, so3
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.choices import PATH_CHANNELS
from camlie.readers._common import Pick, data_lines, path_channels, declared_axes, keyed_by_lines, numeric_rows, picked, unit_quaternions, unrepeated

REQUIRED = ["time", "x", "y", "z", "qx", "qy", "qz", "qw"]
DEFAULT_AXES = formats.assumed_axes("csv")


def parse(
    text: str, name: str = "<csv>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a camlie CSV path (see the module docstring for the conventions)."""
    del repair  # quaternions are always rotations; nothing to repair
    lines = list(data_lines(text))
    if not lines:
        raise InputError("is empty; a camlie CSV starts with the header 'frame,time,x,y,z,qx,qy,qz,qw'", name)
    header = [column.strip().lower() for column in lines[0][1].split(",")]
    missing = [column for column in REQUIRED if column not in header]
    if missing:
        raise InputError(
            f"line {lines[0][0]}: the header {lines[0][1][:60]!r} lacks the column(s) {', '.join(missing)}; "
            "a camlie CSV starts with 'frame,time,x,y,z,qx,qy,qz,qw'", name)
    if len(lines) < 3:
        raise InputError(f"has {len(lines) - 1} row(s); a camera path needs at least 2", name)
    what = f"a row has {len(header)} comma-separated numbers, one per header column"
    with keyed_by_lines(name):
        values, numbers = numeric_rows(lines[1:], header, what, separator=",")
    index = picked(pick, len(values), name)
    index = index[unrepeated(values[index, header.index("time")], numbers[index], name)]
    values, numbers = values[index], numbers[index]
    column = {c: values[:, header.index(c)] for c in REQUIRED + [c for c in PATH_CHANNELS if c in header]}
    with keyed_by_lines(name, numbers, index):
        q = unit_quaternions(np.stack([column[c] for c in ("qx", "qy", "qz", "qw")], -1), "qx qy qz qw", lambda k: f"line {numbers[k]}", name)
        axes = axes or declared_axes(text) or DEFAULT_AXES
        poses, channels = path_channels(column, se3.compose(so3.matrix_from_quat(q), np.stack([column[c] for c in "xyz"], -1)), axes)
        return Keyframes.from_poses(poses, axes=axes, times=column["time"], **channels)
