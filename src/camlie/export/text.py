"""Shared by the text writers: rows of numbers at full float64 precision, the chunks of a path
with the number of each one's first frame, and the header comment that records a path's camera axes."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import BinaryIO

import numpy as np

from camlie._version import __version__
from camlie.path import CameraPath, PathFrames


def write_rows(
    stream: BinaryIO,
    columns: np.ndarray,
    separator: str,
    advance: Callable[[int], None],
    int_columns: int = 0,
) -> None:
    """Write ``columns`` ``(N, M)`` (a chunk's) as lines; floats as their shortest round-trip repr
    (``%r``), the first ``int_columns`` as integers (``%d`` of a float that holds one); then ``advance(N)``."""
    columns = columns + 0.0  # -0.0 prints as 0.0
    width = columns.shape[1]
    line = separator.join(["%d"] * int_columns + ["%r"] * (width - int_columns)) + "\n"
    rows = columns.tolist()
    stream.write("".join([line % tuple(row) for row in rows]).encode())
    advance(len(columns))


def numbered(path: PathFrames, size: int) -> Iterator[tuple[int, CameraPath]]:
    """The chunks of ``path`` (``size`` frames each, the last maybe fewer), each with the number of its first frame."""
    first = 0
    for chunk in path.chunks(size):
        yield first, chunk
        first += len(chunk)


def joined(first: int, rows: list[str]) -> bytes:
    """A chunk's JSON array items, with the comma that follows the previous chunk's (none before frame 0)."""
    return ((",\n" if first else "") + ",\n".join(rows)).encode()


def header_comment(path: CameraPath | PathFrames) -> bytes:
    """The first line of camlie's text outputs that have comments (CSV, TUM):
    ``# camlie VERSION METHOD path, camera axes AXES``, which camlie's readers honour, so the file
    reads back as the same cameras with no option."""
    return f"# camlie {__version__} {path.method} path, camera axes {path.axes}\n".encode()
