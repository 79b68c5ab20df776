"""``npy``: an ``(N, 4, 4)`` float64 NumPy array of camera-to-world poses (``numpy.load`` reads it)."""

from __future__ import annotations

from typing import BinaryIO

import numpy as np

from camlie.export import Options
from camlie.path import CameraPath


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    np.save(stream, np.ascontiguousarray(path.poses, dtype=np.float64), allow_pickle=False)
    options.advance(len(path))
