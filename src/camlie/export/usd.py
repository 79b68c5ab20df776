"""``usda``: a USD stage, as text, holding one animated ``UsdGeom.Camera``, written without pxr.

The stage: ``defaultPrim = "camera"`` (the camera is the root prim), ``metersPerUnit = 1``
(camlie's units are metres), ``upAxis`` ``"Y"`` or ``"Z"`` (``world_up``, ``--world-up``: the
poses are written as they are, and the stage says which axis is up), ``timeCodesPerSecond`` and
``framesPerSecond`` the path's frame rate (:mod:`camlie.export.clock`), a frame at ``t`` seconds at
time code ``t · timeCodesPerSecond`` (the path's first time at its own time code, not 0), and
``startTimeCode``/``endTimeCode`` its first and last frames'.

The camera (``def Camera "camera"``): camera axes are USD's, OpenGL's (looking down -z, +y up); its
transform is ``xformOpOrder = ["xformOp:translate", "xformOp:orient"]``, a ``double3`` centre and a
``quatd`` camera-to-world rotation (``(w, x, y, z)``, sign-continuous), time-sampled at every
frame. Translate + orient rather than one ``xformOp:transform`` matrix: USD interpolates a
``matrix4d`` between samples entry by entry, which is not rigid (the paper's ``linear``), while it
slerps a quaternion and lerps the centre, so a renderer that samples between frames (motion blur, a
different frame rate) still gets rigid cameras. ``UsdGeomXformable.ComputeLocalToWorldTransform``
at each time code is the frame's pose (USD's row-vector matrix: its transpose). A path that is not
rigid (``linear``) is written with each frame's nearest rotation.

The lens, in tenths of a scene unit (:mod:`camlie.dcc`: 1/100 of a millimetre's unit here, so a 36 mm
aperture is 0.36): ``horizontalAperture`` 36 mm (a full-frame sensor's width), ``verticalAperture``
36 mm times the render size's height over width (``--size``, else the keys' images, else
1920x1080), and ``focalLength`` ``verticalAperture / (2 tan(fov / 2))`` of the vertical fov
(50 degrees without one), time-sampled only where it changes. ``clippingRange`` is 1 cm to
:data:`FAR` or 100 times the size of the keys' centres and targets, whichever is more (camlie knows
no scene). A path's ``focus_distance`` is ``focusDistance`` (scene units, metres) and its ``fstop``
``fStop``, each time-sampled only where it changes; without them none is written (USD's fallback
``fStop = 0``: no depth of field). These lens attributes are ``float`` in the schema (float32).

Numbers: time codes, centres and quaternions as the shortest text of each double, which USD's text
parser reads back to the same double; the float lens values as the shortest text of their float32.
The frames are written a chunk at a time (the quaternions and focal lengths go to temporary files
while the centres are written, then are copied after them), so memory does not grow with the path.
"""

from __future__ import annotations

import contextlib
import operator
import shutil
import tempfile
from collections.abc import Callable
from typing import BinaryIO

import numpy as np

from camlie import dcc
from camlie._version import __version__
from camlie.choices import WORLD_UPS
from camlie.errors import InputError
from camlie.export import Options
from camlie.export.clock import frame_numbers, frame_rate
from camlie.export.intrinsics import render_size, vertical_fovs
from camlie.export.text import Rows
from camlie.path import CameraPath, ContinuousQuaternions, PathFrames
from camlie.pinhole import DEFAULT_FOV, focal_lengths

PRIM = "camera"
"""The camera prim's name, at ``/camera``, the stage's default prim."""

LENS_ATTRIBUTES = {"focus_distance": "focusDistance", "fstop": "fStop"}
"""The path's channels a ``UsdGeom.Camera`` holds beside its focal length, by attribute."""

SENSOR_WIDTH_MM = 36.0
"""``horizontalAperture`` in millimetres: a full-frame sensor's width."""

NEAR = 0.01
"""``clippingRange``'s near plane, in scene units (metres)."""

FAR = 10_000.0
"""``clippingRange``'s far plane at least, in scene units; 100 times the keys' extent where that is more."""


TRANSLATE = Rows("        %r: (%r, %r, %r),\n")
"""A ``double3`` time sample a line, ``code: (x, y, z),``, each number its shortest round-trip text."""
ORIENT = Rows("        %r: (%r, %r, %r, %r),\n")
"""A ``quatd`` time sample a line, ``code: (w, x, y, z),``."""
SAMPLE = Rows("        %r: %r,\n")
"""A ``float`` time sample a line, ``code: value,`` (the value's slots are its float32 text)."""


def write(path: PathFrames, stream: BinaryIO, options: Options) -> None:
    if options.world_up not in WORLD_UPS:
        raise InputError(f"unknown world up axis {options.world_up!r}; choose one of {', '.join(WORLD_UPS)}")
    gl = path.to_axes("opengl")
    width, height = render_size(options, gl)
    rate = frame_rate(gl)
    n = len(gl)
    start = float(gl.times_between(0, 1)[0]) if n else 0.0
    first_code = start * rate
    last_code = first_code + float(frame_numbers(gl, rate, n - 1, gl.times_between(n - 1))[0]) if n else first_code
    horizontal = SENSOR_WIDTH_MM / dcc.MM_PER_TENTH_UNIT
    vertical = horizontal * height / width
    stream.write(_header(gl, rate, first_code, last_code, options.world_up.upper()).encode())
    stream.write((f'def Camera "{PRIM}"\n{{\n'
                  f"    float2 clippingRange = ({_float32(NEAR)}, {_float32(_far(gl))})\n"
                  f"    float horizontalAperture = {_float32(horizontal)}\n"
                  f"    float verticalAperture = {_float32(vertical)}\n"
                  '    token projection = "perspective"\n'
                  '    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:orient"]\n').encode())
    quaternions = ContinuousQuaternions()
    lens: dict[str, Callable[[CameraPath], np.ndarray]] = {
        "focalLength": lambda chunk: focal_lengths(vertical_fovs(chunk), vertical)}
    lens |= {attribute: operator.attrgetter(name) for name, attribute in LENS_ATTRIBUTES.items() if name in gl.channel_names}
    with tempfile.TemporaryFile() as orients, contextlib.ExitStack() as files:
        attributes = {name: _FloatSamples(files.enter_context(tempfile.TemporaryFile())) for name in lens}
        stream.write(b"    double3 xformOp:translate.timeSamples = {\n")
        lo = 0
        for chunk in gl.chunks(options.chunk):
            codes = first_code + frame_numbers(gl, rate, lo, chunk.times) + 0.0
            stream.write(TRANSLATE.chunk(np.column_stack([codes, chunk.positions + 0.0])))
            orients.write(ORIENT.chunk(np.column_stack([codes, quaternions(chunk)[:, [3, 0, 1, 2]] + 0.0])))
            for name, values in lens.items():
                attributes[name].add(codes, values(chunk))
            lo += len(chunk)
            options.advance(len(chunk))
        stream.write(b"    }\n    quatd xformOp:orient.timeSamples = {\n")
        orients.seek(0)
        shutil.copyfileobj(orients, stream)
        stream.write(b"    }\n")
        default = _float32(float(focal_lengths(np.array(DEFAULT_FOV), vertical)))
        for name, samples in attributes.items():
            samples.write(stream, name, default)
    stream.write(b"}\n")


class _FloatSamples:
    """A ``float`` attribute's values, a chunk at a time into ``file``: then written as one value
    where every frame's is the same, else as time samples."""

    def __init__(self, file: BinaryIO) -> None:
        self.file, self.one = file, True
        self.first: str | None = None

    def add(self, codes: np.ndarray, values: np.ndarray) -> None:
        """Time samples ``code: value,`` of a chunk: each distinct float32 value's shortest text made
        once (``str(np.float32)``) and put in as slots beside the codes' (:class:`Rows`)."""
        if not len(codes):
            return
        distinct, which = np.unique(np.asarray(values, dtype=float).astype(np.float32), return_inverse=True)
        texts = [str(value).encode() for value in distinct]
        self.first = texts[which[0]].decode() if self.first is None else self.first
        self.one = self.one and len(texts) == 1 and texts[0].decode() == self.first
        table = np.zeros((len(texts), max(map(len, texts))), dtype=np.uint8)  # NUL-padded, as Rows' slots
        for row, text in zip(table, texts):
            row[:len(text)] = np.frombuffer(text, dtype=np.uint8)
        fields = SAMPLE.fields(np.column_stack([codes, np.zeros(len(codes))]))
        fields[1] = np.ascontiguousarray(table[which.ravel()].T)
        self.file.write(SAMPLE.joined(fields, len(codes)))

    def write(self, stream: BinaryIO, name: str, default: str) -> None:
        if self.one:
            stream.write(f"    float {name} = {self.first or default}\n".encode())
            return
        stream.write(f"    float {name}.timeSamples = {{\n".encode())
        self.file.seek(0)
        shutil.copyfileobj(self.file, stream)
        stream.write(b"    }\n")


def _header(path: PathFrames, rate: float, first: float, last: float, up: str) -> str:
    """The layer's metadata (see the module docstring), with a ``doc`` naming camlie and the path."""
    return (f"#usda 1.0\n(\n"
            f'    defaultPrim = "{PRIM}"\n'
            f'    doc = "written by camlie {__version__}: a {path.method} {path.curve} camera path of {len(path)} frames"\n'
            f"    endTimeCode = {last!r}\n"
            f"    framesPerSecond = {rate!r}\n"
            f"    metersPerUnit = 1\n"
            f"    startTimeCode = {first!r}\n"
            f"    timeCodesPerSecond = {rate!r}\n"
            f'    upAxis = "{up}"\n'
            f")\n\n")


def _float32(value: float) -> str:
    """The shortest text of ``value`` rounded to float32 (what a USD ``float`` holds)."""
    return str(np.float32(value))


def _far(path: PathFrames) -> float:
    """The far clipping plane: :data:`FAR`, or 100 times the extent of the keys' centres and targets."""
    keys = path.keys
    if keys is None:
        return FAR
    points = keys.positions if keys.targets is None else np.vstack([keys.positions, keys.targets[np.isfinite(keys.targets).all(1)]])
    return max(FAR, 100.0 * float(np.linalg.norm(np.ptp(points, axis=0))))
