"""Shared by the text writers: numbers at full float64 precision, formatted a chunk at a time; the
chunks of a path with the number of each one's first frame; and the header comment that records a
path's camera axes.

Every float is written as its shortest round-trip repr (``%r``, what ``repr(float)`` and
``json.dumps`` give): the shortest text that reads back to the same double. :class:`Rows` makes a
chunk's text in numpy, without a Python object per number: each column's texts as fixed-width
``uint8`` slots (:mod:`camlie.export.shortest`, NUL-padded), the row template's literal text
between them, a block of rows in one array (transposed into text order, its NUL bytes dropped by
one ``bytes.translate``). It formats each
number only once: a column that holds one value in the whole chunk (the ``0 0 0 1`` row of a pose,
a constant fov) goes in as text, and a column equal to another (a JSON frame's ``position`` and
its pose's last column) reuses that one's slots. The text is the same as formatting every row
with ``row % tuple(r)``. A chunk is formatted :data:`SLICE` rows at a time, which bounds the
memory its slots take.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from typing import BinaryIO, Union

import numpy as np

from camlie._version import __version__
from camlie.path import CameraPath, PathFrames

SLICE = 5_000
"""Rows formatted at a time by :meth:`Rows.write` (and :func:`slices`)."""

ASSEMBLED = 1 << 19
"""Bytes of rows (padding included) assembled at a time by :meth:`Rows.joined`."""

FIELD = re.compile(r"%%|%[-#0 +]*\d*(?:\.\d+)?[a-zA-Z]")
"""A ``%`` conversion of a row template (or ``%%``, a literal percent sign)."""

Field = Union[bytes, np.ndarray]
"""A column's text in a chunk: the one text of a constant column, or slots ``(width, N)`` ``uint8``
(NUL-padded, one column of slots a row)."""


def slices(block: np.ndarray) -> Iterator[np.ndarray]:
    """``block`` :data:`SLICE` rows at a time."""
    for lo in range(0, len(block), SLICE):
        yield block[lo:lo + SLICE]


class Rows:
    """The rows of a ``%`` template ``row`` whose fields each take one number of a row of a block,
    in order, joined by ``separator``: the text of a chunk's ``(N, fields)`` block is
    ``separator.join(row % tuple(r) for r in block)``, each column formatted once even where it
    repeats (:meth:`fields`) and the rows assembled in one array (:meth:`joined`)."""

    def __init__(self, row: str, separator: str = "") -> None:
        if "\0" in row + separator:
            raise ValueError("a row template without NUL characters (the padding of its fields)")
        parts = FIELD.split(row)
        specs = FIELD.findall(row)
        self.literals = [parts[0]]
        self.specs: list[str] = []
        for spec, text in zip(specs, parts[1:]):
            if spec == "%%":
                self.literals[-1] += "%" + text
            else:
                self.specs.append(spec)
                self.literals.append(text)
        self.separator = separator

    def write(self, stream: BinaryIO, block: np.ndarray, after: bool = False) -> None:
        """Write the rows of ``block`` to ``stream``, :data:`SLICE` rows at a time (so the slots held
        at once stay small), after a ``separator`` if ``after`` (rows written before, as a JSON
        array's previous items)."""
        separator = self.separator.encode()
        last = separator if after and len(block) else b""
        for part in slices(block):
            for piece in self.pieces(self.fields(part), len(part)):
                stream.write(last)
                last = piece
        stream.write(last[: len(last) - len(separator)] if len(block) else last)

    def text(self, block: np.ndarray) -> str:
        """The rows of ``block`` ``(N, fields)``, a float per field (``%d`` fields take whole numbers)."""
        return self.chunk(block).decode()

    def chunk(self, block: np.ndarray) -> bytes:
        """:meth:`text` as bytes."""
        return self.joined(self.fields(block), len(block))

    def fields(self, block: np.ndarray) -> list[Field]:
        """The text of each column of ``block`` ``(N, fields)``: a constant column's as its text, the
        others as slots; ``%r`` columns formatted in one :func:`~camlie.export.shortest.floats`."""
        from camlie.export import shortest

        block = np.ascontiguousarray(block, dtype=float)
        count, width = block.shape
        if width != len(self.specs):
            raise ValueError(f"a row of {len(self.specs)} fields, not {width}")
        if not count:
            return [b""] * width
        bits = block.view(np.int64)
        constant = bits[0] == bits[-1]  # bit for bit (-0.0 is not 0.0): the candidates, then all their rows
        constant[constant] = np.all(bits[:, constant] == bits[0, constant], axis=0)
        head = block[0].tolist()
        fields: list[Field | None] = [(self.specs[j] % head[j]).encode() if constant[j] else None for j in range(width)]
        varying = np.flatnonzero(~constant).tolist()
        copies = {j: i for j, i in self._copies(bits, varying).items() if self.specs[i] == self.specs[j]}
        own = [j for j in varying if j not in copies]
        floats = [j for j in own if self.specs[j] == "%r"]
        if floats:
            slots = shortest.floats(block[:, floats].T.ravel()).reshape(-1, len(floats), count)
            for i, j in enumerate(floats):
                fields[j] = slots[:, i]
        for j in own:
            if fields[j] is None:
                fields[j] = _other(self.specs[j], block[:, j])
        for j, i in copies.items():
            fields[j] = fields[i]  # a copy takes its first equal column's text
        return [field if field is not None else b"" for field in fields]

    def joined(self, fields: list[Field], count: int) -> bytes:
        """The ``count`` rows of the template with ``fields`` (by column, as :meth:`fields` gives
        them) between its literal texts, joined by the separator."""
        text = b"".join(self.pieces(fields, count))
        return text[: len(text) - len(self.separator.encode())]

    def pieces(self, fields: list[Field], count: int) -> Iterator[bytes]:
        """:meth:`joined`'s text, each row followed by the separator, in pieces of
        :data:`ASSEMBLED` bytes (padding included): a cache-sized block of rows at a time, whose
        transpose into text order is the cost."""
        parts: list[np.ndarray] = []  # the literal texts as (length, 1) columns, the fields' slots
        literal = self.literals[0].encode()
        for field, text in zip(fields, self.literals[1:]):
            if isinstance(field, bytes):
                literal += field + text.encode()
            else:
                parts += [np.frombuffer(literal, dtype=np.uint8)[:, None], field]
                literal = text.encode()
        parts.append(np.frombuffer(literal + self.separator.encode(), dtype=np.uint8)[:, None])
        width = sum(len(part) for part in parts)
        step = max(1, ASSEMBLED // width)
        for lo in range(0, count, step):
            rows = np.empty((width, min(step, count - lo)), dtype=np.uint8)
            at = 0
            for part in parts:
                rows[at:at + len(part)] = part if part.shape[1] == 1 else part[:, lo:lo + step]
                at += len(part)
            yield rows.T.tobytes().translate(None, b"\0")

    @staticmethod
    def _copies(bits: np.ndarray, columns: list[int]) -> dict[int, int]:
        """Each of ``columns`` of ``bits`` ``(N, M)`` equal bit for bit to an earlier one of them: that
        earlier column's index (the first equal one)."""
        first: dict[tuple[int, int], list[int]] = {}  # columns that differ at the ends differ
        copies = {}
        for j in columns:
            same = first.setdefault((int(bits[0, j]), int(bits[-1, j])), [])
            equal = next((i for i in same if np.array_equal(bits[:, i], bits[:, j])), None)
            if equal is None:
                same.append(j)
            else:
                copies[j] = equal
        return copies


def _other(spec: str, column: np.ndarray) -> np.ndarray:
    """The slots of a column of a conversion other than ``%r``: ``%d`` and ``%0Nd`` of whole numbers
    ``>= 0`` in numpy (:func:`~camlie.export.shortest.integers`), any other by ``%`` itself."""
    from camlie.export import shortest

    if shortest.INTEGER.fullmatch(spec) and np.all(np.isfinite(column)) and column.min() > -1:
        return shortest.integers(column.astype(np.int64), spec)
    texts = np.array([(spec % value).encode() for value in column.tolist()], dtype=bytes)
    return np.ascontiguousarray(texts.view(np.uint8).reshape(len(texts), -1).T)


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
    Rows(separator.join(["%d"] * int_columns + ["%r"] * (width - int_columns)) + "\n").write(stream, columns)
    advance(len(columns))


def numbered(path: PathFrames, size: int) -> Iterator[tuple[int, CameraPath]]:
    """The chunks of ``path`` (``size`` frames each, the last maybe fewer), each with the number of its first frame."""
    first = 0
    for chunk in path.chunks(size):
        yield first, chunk
        first += len(chunk)


def json_matrix(rows: int = 4, columns: int = 4) -> str:
    """The template of a ``rows`` x ``columns`` matrix as ``json.dumps`` writes nested rows."""
    return "[" + ", ".join(["[" + ", ".join(["%r"] * columns) + "]"] * rows) + "]"


def header_comment(path: CameraPath | PathFrames) -> bytes:
    """The first line of camlie's text outputs that have comments (CSV, TUM):
    ``# camlie VERSION METHOD path, camera axes AXES``, which camlie's readers honour, so the file
    reads back as the same cameras with no option."""
    return f"# camlie {__version__} {path.method} path, camera axes {path.axes}\n".encode()
