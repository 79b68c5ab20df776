"""``npy``: an ``(N, 4, 4)`` float64 NumPy array of camera-to-world poses (``numpy.load`` reads it).

Written a chunk at a time: the ``.npy`` header of the whole array's shape (``numpy.lib.format``,
the version ``np.save`` picks), then each chunk's poses, C order; the same bytes as ``np.save``."""

from __future__ import annotations

from typing import BinaryIO

import numpy as np

from camlie.export import Options
from camlie.path import PathFrames


def write(path: PathFrames, stream: BinaryIO, options: Options) -> None:
    from numpy.lib import format as npy

    dtype = np.dtype(np.float64)
    npy.write_array_header_1_0(stream, {"descr": npy.dtype_to_descr(dtype), "fortran_order": False, "shape": (len(path), 4, 4)})
    for chunk in path.chunks(options.chunk):
        stream.write(np.ascontiguousarray(chunk.poses, dtype=dtype).tobytes())
        options.advance(len(chunk))
