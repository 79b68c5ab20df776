"""The text writers' numbers are exact: every float is written as its shortest round-trip repr and
reads back as the same double, bit for bit, whatever the chunks.

- :class:`camlie.export.text.Rows`, which formats a chunk at a time (constant columns as text,
  repeated columns once), gives the text of formatting row by row (``row % tuple(r)``) on any
  block, adversarial values included (subnormals, -0.0, 1e300, values that need 17 digits);
- each of the seven text writers, on a path of adversarial numbers written 3 frames a chunk
  (formatted 2 rows at a time), writes
  what the writer wrote frame by frame before it formatted chunks (the oracles below, one per
  format, with ``json.dumps`` of per-frame dicts for the JSON formats), and the floats read back
  are the doubles written, bit for bit (-0.0 included where the format keeps it).
"""

from __future__ import annotations

import json
import struct
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import camlie
import camlie.export
import camlie.export.text
from camlie import se3, so3
from camlie.export.text import Rows
from camlie.path import CameraPath

ADVERSARIAL = [0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1e300, -1e300, 0.1,
               0.30000000000000004, 1 / 3, -2 / 3, 1e16, 1e15, 9007199254740993.0, 123456789.12345679,
               float(np.nextafter(1.0, 2.0)), 1e-5, 1e22, 5e-7, 1.0, -1.0]
"""Values whose text is easy to get wrong: zeros of both signs, subnormals, the normal range's
ends, 17-digit values, the switch points of repr's exponent notation."""

numbers = st.one_of(st.sampled_from(ADVERSARIAL), st.floats(allow_nan=False, allow_infinity=False))


def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def same(a: object, b: object) -> bool:
    """``a == b`` with floats equal bit for bit (so -0.0 is not 0.0), types equal, keys in order."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return bits(a) == bits(b)  # type: ignore[arg-type]
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)  # type: ignore[call-overload, index]
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))  # type: ignore[arg-type]
    return a == b


# --- Rows: any block ---------------------------------------------------------------------------


@st.composite
def blocks(draw: st.DrawFn) -> np.ndarray:
    """Blocks of 1 to 6 rows whose columns are drawn fresh, constant, or a copy of an earlier one."""
    rows, width = draw(st.integers(1, 6)), draw(st.integers(1, 7))
    columns: list[list[float]] = []
    for _ in range(width):
        kind = draw(st.sampled_from(["fresh", "constant", "copy"] if columns else ["fresh", "constant"]))
        if kind == "fresh":
            columns.append(draw(st.lists(numbers, min_size=rows, max_size=rows)))
        elif kind == "constant":
            columns.append([draw(numbers)] * rows)
        else:
            columns.append(list(draw(st.sampled_from(columns))))
    return np.array(columns, dtype=float).T.copy()


@settings(max_examples=150, deadline=None)
@given(blocks(), st.sampled_from([",", " ", ", "]), st.booleans())
def test_rows_are_the_text_of_formatting_row_by_row_and_read_back_exactly(block, separator, json_like):
    row = (", " if json_like else separator).join(["%r"] * block.shape[1])  # JSON: json.dumps's separator
    rows = Rows(f"[{row}]" if json_like else row + "\n", ",\n" if json_like else "")
    text = rows.text(block)
    assert text == ",\n".join(f"[{row}]" % tuple(r) for r in block.tolist()) if json_like else \
        "".join(row % tuple(r) + "\n" for r in block.tolist())
    lines = json.loads(f"[{text}]") if json_like else [[float(x) for x in line.split(separator)] for line in text.splitlines()]
    assert same(lines, block.tolist())


def test_rows_whole_number_fields_and_literal_percent():
    """``%d`` and ``%05d`` fields (frame numbers, file names) and a literal ``%%`` around the numbers."""
    block = np.array([[0.0, 7.0, 0.1, 0.1], [1.0, 7.0, -0.0, -0.0], [2.0, 7.0, 5e-324, 5e-324]])
    rows = Rows("%d frame_%05d.png 100%% %r %r\n")
    assert rows.text(block) == "".join("%d frame_%05d.png 100%% %r %r\n" % tuple(r) for r in block.tolist())
    assert rows.text(block[:0]) == ""
    with pytest.raises(ValueError, match="4 fields"):
        rows.text(block[:, :3])


def test_rows_other_conversions_are_percent_formatting():
    """Conversions other than ``%r``, and ``%d`` of a negative number, are formatted by ``%`` itself."""
    block = np.array([[-3.0, 2.5, 7.0, 0.1, 1.0], [12.0, -0.25, 8.0, 1e-7, 2.0], [5.0, 1e20, 9.0, 3.0, 3.0]])
    row = "%d %.3f %5d %r %03d\n"
    assert Rows(row).text(block) == "".join(row % tuple(r) for r in block.tolist())
    with pytest.raises(ValueError, match="NUL"):
        Rows("%r\0")


# --- each writer: a path of adversarial numbers ------------------------------------------------

N = 8


def adversarial_path() -> CameraPath:
    """Eight frames: exact axis-aligned rotations (0, -0.0, 1 and a half turn) and generic ones,
    centres and times from :data:`ADVERSARIAL`, a fov that changes every frame."""
    generic = [so3.exp(np.array(v)) for v in ([0.3, -1.2, 0.5], [2.0, 0.1, -0.7], [-0.4, 0.4, 3.0], [1e-9, 0.0, 2e-9])]
    quarter = np.array([[0.0, -0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    rotations = np.stack([np.eye(3), quarter, np.diag([1.0, -1.0, -1.0]), *generic, np.eye(3)])
    centres = np.array([[-0.0, 0.0, 5e-324], [1e300, -1e300, 0.1], [2.2250738585072014e-308, 2.225073858507201e-308, 1 / 3],
                        [9007199254740993.0, 1e16, 1e15], [123456789.12345679, -0.30000000000000004, 1.0000000000000002],
                        [1e-5, 1e22, 5e-7], [0.0, 0.0, 0.0], [-2 / 3, 1e-300, -5e-324]])
    times = np.array([0.0, 5e-324, 1e-300, 0.1, 0.30000000000000004, 1 / 3, 1e15, 1e300])
    fov = np.array([55.0, 55.00000000000001, 1e-3, 179.9, 0.1, 90.0, 1 / 3, 100.0])
    return CameraPath(times=times, poses=se3.compose(rotations, centres), fov=fov, axes="opengl", method="lie", curve="c2")


def oracle(fmt: str, path: CameraPath) -> tuple[list[str], list[object]]:
    """What each writer wrote frame by frame, before it formatted chunks: its data lines (or JSON
    items), and the doubles they hold (per line, the floats after any frame number; for the JSON
    formats, each frame's object)."""
    frame = np.arange(len(path), dtype=float)[:, None]
    cv, gl = path.to_axes("opencv"), path.to_axes("opengl")
    if fmt in ("csv", "tum", "kitti", "colmap"):
        if fmt == "csv":
            columns = np.hstack([frame, path.times[:, None], path.positions, path.quaternions, path.fov[:, None]]) + 0.0
            line, numbers = "%d," + ",".join(["%r"] * 9) + "\n", columns[:, 1:]
        elif fmt == "tum":
            columns = np.hstack([cv.times[:, None], cv.positions, cv.quaternions]) + 0.0
            line, numbers = " ".join(["%r"] * 8) + "\n", columns
        elif fmt == "kitti":
            columns = se3.compose(cv.rotations, cv.positions)[:, :3, :].reshape(-1, 12) + 0.0
            line, numbers = " ".join(["%r"] * 12) + "\n", columns
        else:
            x, y, z, w = cv.quaternions.T
            numbers = np.hstack([np.stack([w, -x, -y, -z], -1), -np.einsum("nji,nj->ni", cv.rotations, cv.positions)]) + 0.0
            columns = np.hstack([frame + 1, numbers, frame + 1, frame])
            line = "%d %r %r %r %r %r %r %r %d frame_%05d.png\n\n"
        return [line % tuple(row) for row in columns.tolist()], numbers.tolist()
    if fmt == "json":
        objects = [{"frame": i, "time": t, "position": c, "quaternion": dict(zip("xyzw", q)), "pose": p, "extrinsic": e, "fov": f}
                   for i, t, c, q, p, e, f in zip(range(len(path)), path.times.tolist(), path.positions.tolist(),
                                                  path.quaternions.tolist(), path.poses.tolist(), path.extrinsics.tolist(), path.fov.tolist())]
    else:
        poses = se3.compose(gl.rotations, gl.positions) + 0.0
        if fmt == "nerf":
            focal = (1080 / (2.0 * np.tan(np.radians(gl.fov) / 2.0))).tolist()
            objects = [{"file_path": f"images/frame_{i:05d}.png", "transform_matrix": p, "time": t, "fl_x": f, "fl_y": f}
                       for i, (p, t, f) in enumerate(zip(poses.tolist(), gl.times.tolist(), focal))]
        else:
            objects = [{"camera_to_world": p, "fov": f, "aspect": 1920 / 1080} for p, f in zip(poses.reshape(-1, 16).tolist(), gl.fov.tolist())]
    return [json.dumps(o) for o in objects], list(objects)


@pytest.mark.parametrize("fmt", ["csv", "tum", "kitti", "json", "nerf", "nerfstudio", "colmap"])
def test_each_writer_writes_every_double_exactly(fmt, tmp_path, monkeypatch):
    monkeypatch.setattr(camlie.export, "CHUNK", 3)  # three chunks, the last shorter
    monkeypatch.setattr(camlie.export.text, "SLICE", 2)  # each formatted 2 rows at a time
    path = adversarial_path()
    target = tmp_path / ("images.txt" if fmt == "colmap" else f"path.{fmt}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # nerfstudio: the frames are not evenly spaced in time
        camlie.write(path, target, format=fmt)
    text = target.read_text()
    lines, written = oracle(fmt, path)
    if fmt in ("json", "nerf", "nerfstudio"):
        assert same(json.loads(text)["camera_path" if fmt == "nerfstudio" else "frames"], written)  # floats bit for bit
        assert text.endswith(",\n".join(lines) + "\n]}\n")  # the old writer's text
        return
    data = [line for line in text.splitlines(keepends=True) if not line.startswith("#")][1 if fmt == "csv" else 0:]
    assert "".join(data) == "".join(lines)  # the old writer's text
    fields = [line.replace(",", " ").split() for line in data if line.strip()]
    read = [[float(v) for v in f[1:8]] if fmt == "colmap" else [float(v) for v in f[fmt == "csv":]] for f in fields]
    assert len(read) == N and same(read, written)  # floats bit for bit
