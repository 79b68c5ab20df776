"""``tum``: the TUM RGB-D trajectory format, ``timestamp tx ty tz qx qy qz qw`` per line.

Camera-to-world, scalar-last quaternion, space separated, ``#`` comments: what evo and the TUM
benchmark tools read.
"""

from __future__ import annotations

from typing import BinaryIO

import numpy as np

from camlie.export.text import write_rows
from camlie.export import Options
from camlie.path import CameraPath


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    stream.write(f"# camlie {path.method} path, camera axes {path.axes}\n# timestamp tx ty tz qx qy qz qw\n".encode())
    write_rows(stream, np.hstack([path.times[:, None], path.positions, path.quaternions]), " ", options.advance)
