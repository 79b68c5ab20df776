"""Shared by the text writers: rows of numbers, formatted in chunks, at full float64 precision, and
the header comment that records a path's camera axes."""

from __future__ import annotations

from collections.abc import Callable
from typing import BinaryIO

import numpy as np

from camlie._version import __version__
from camlie.path import CameraPath

CHUNK = 50_000
"""Rows formatted and written at a time (the unit of progress)."""


def write_rows(
    stream: BinaryIO,
    columns: np.ndarray,
    separator: str,
    advance: Callable[[int], None],
    int_columns: int = 0,
) -> None:
    """Write ``columns`` ``(N, M)`` as lines; floats as their shortest round-trip repr (``%r``),
    the first ``int_columns`` as integers."""
    columns = columns + 0.0  # -0.0 prints as 0.0
    width = columns.shape[1]
    line = separator.join(["%d"] * int_columns + ["%r"] * (width - int_columns)) + "\n"
    for start in range(0, len(columns), CHUNK):
        block = columns[start : start + CHUNK]
        rows = block.tolist()
        if int_columns:
            rows = [[int(x) for x in row[:int_columns]] + row[int_columns:] for row in rows]
        stream.write("".join([line % tuple(row) for row in rows]).encode())
        advance(len(block))


def header_comment(path: CameraPath) -> bytes:
    """The first line of camlie's text outputs that have comments (CSV, TUM):
    ``# camlie VERSION METHOD path, camera axes AXES``, which camlie's readers honour, so the file
    reads back as the same cameras with no option."""
    return f"# camlie {__version__} {path.method} path, camera axes {path.axes}\n".encode()
