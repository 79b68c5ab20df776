"""``gltf``: a glTF 2.0 scene with one animated perspective camera, buffer embedded as base64.

One scene, one node ``camera`` holding camera 0, and one animation ``camera path`` with two LINEAR
channels on that node, ``translation`` (camera centres) and ``rotation`` (camera-to-world
quaternions, ``x, y, z, w``), sharing one time accessor. :func:`build` makes the JSON document and
its binary buffer; this module embeds the buffer as a ``data:`` URI, :mod:`camlie.export.glb` puts
the same two in a GLB container.

- Camera axes are glTF's own (OpenGL: the camera looks down its -Z, +Y up), whatever the path's
  axes: the writer converts with ``path.to_axes("opengl")``.
- Times start at 0 (glTF requires ``t >= 0``): the file holds ``t - t[0]``, and the animation's
  ``extras.camlie.start_time`` keeps ``t[0]`` so the original times can be recovered.
- Precision: glTF stores every value as float32 (about 7 significant digits). Positions, times and
  quaternions are rounded once, from float64; quaternions are re-normalised in float64 first and
  keep their frame-to-frame sign continuity. Times must stay strictly increasing after rounding,
  so a path with more frames than float32 can tell apart over its duration (frames closer than
  about ``duration * 1e-7`` seconds) is refused with :class:`~camlie.errors.InputError`.
- The field of view is not animated (core glTF cannot animate camera properties; that needs the
  ``KHR_animation_pointer`` extension): ``yfov`` is the first frame's ``fov``, or 50 degrees
  without one, and a varying ``fov`` gives a :class:`~camlie.errors.CamlieWarning`.
  ``znear`` is 0.01; there is no ``zfar`` (an infinite projection) and no ``aspectRatio`` (the
  viewport's is used).
"""

from __future__ import annotations

import base64
import json
import math
import warnings
from typing import Any, BinaryIO

import numpy as np

from camlie import __version__
from camlie.errors import CamlieWarning, InputError
from camlie.export import Options
from camlie.path import CameraPath

DEFAULT_FOV = 50.0
"""Vertical field of view (degrees) of the camera when the path has none."""
ZNEAR = 0.01

FLOAT = 5126  # glTF componentType FLOAT
_URI_PLACEHOLDER = "@@camlie-buffer-uri@@"


def build(path: CameraPath) -> tuple[dict[str, Any], bytes]:
    """The glTF JSON document (buffer 0 without a ``uri``) and the bytes of its binary buffer."""
    n = len(path)
    if n == 0:
        raise InputError("cannot write a glTF file of a path with no frames")
    gl = path.to_axes("opengl")

    times = np.asarray(gl.times, dtype=np.float64)
    positions = np.asarray(gl.positions, dtype=np.float64)
    quats = np.asarray(gl.quaternions, dtype=np.float64)
    for name, values in (("times", times), ("positions", positions), ("rotations", quats)):
        if not np.all(np.isfinite(values)):
            raise InputError(f"cannot write glTF: the path's {name} are not all finite numbers")

    with np.errstate(over="ignore"):
        t32 = (times - times[0]).astype("<f4")
        p32 = positions.astype("<f4")
    if not np.all(np.isfinite(t32)) or not np.all(np.isfinite(p32)):
        raise InputError("cannot write glTF: a time or camera position is beyond float32's range (about 3.4e38)")
    _check_increasing(t32, times)
    q32 = (quats / np.sqrt(np.einsum("ij,ij->i", quats, quats))[:, None]).astype("<f4")

    blobs = [t32.tobytes(), p32.tobytes(), q32.tobytes()]
    views, offset = [], 0
    for blob in blobs:  # every view is a multiple of 4 bytes long, so all stay 4-byte aligned
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob)})
        offset += len(blob)
    binary = b"".join(blobs)

    accessors = [
        _accessor(0, n, "SCALAR", t32[:, None]),
        _accessor(1, n, "VEC3", p32),
        _accessor(2, n, "VEC4", q32),
    ]
    document: dict[str, Any] = {
        "asset": {"version": "2.0", "generator": f"camlie {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{
            "name": "camera",
            "camera": 0,
            "translation": p32[0].tolist(),
            "rotation": q32[0].tolist(),
        }],
        "cameras": [{
            "name": "camera",
            "type": "perspective",
            "perspective": {"yfov": math.radians(_first_fov(path)), "znear": ZNEAR},
        }],
        "animations": [{
            "name": "camera path",
            "samplers": [
                {"input": 0, "output": 1, "interpolation": "LINEAR"},
                {"input": 0, "output": 2, "interpolation": "LINEAR"},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "translation"}},
                {"sampler": 1, "target": {"node": 0, "path": "rotation"}},
            ],
            "extras": {"camlie": {"start_time": float(times[0]), "method": path.method, "curve": path.curve}},
        }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    return document, binary


def dumps(document: dict[str, Any], **kwargs: Any) -> bytes:
    """The document as UTF-8 JSON (no NaN or infinity)."""
    return json.dumps(document, allow_nan=False, **kwargs).encode("utf-8")


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    document, binary = build(path)
    document["buffers"][0]["uri"] = _URI_PLACEHOLDER
    head, tail = dumps(document, indent=1).split(_URI_PLACEHOLDER.encode(), 1)
    # The base64 text goes straight to the stream: no JSON-escaped copy of a large buffer.
    stream.write(head)
    stream.write(b"data:application/octet-stream;base64,")
    stream.write(base64.b64encode(binary))
    stream.write(tail)
    stream.write(b"\n")
    options.advance(len(path))


def _accessor(view: int, count: int, kind: str, values: np.ndarray) -> dict[str, Any]:
    """An accessor of float32 ``values`` ``(count, k)``, with ``min``/``max`` taken from exactly the
    float32 numbers written (a float32 converts to a Python float, and back, exactly)."""
    return {
        "bufferView": view,
        "componentType": FLOAT,
        "count": count,
        "type": kind,
        "min": values.min(axis=0).astype(np.float64).tolist(),
        "max": values.max(axis=0).astype(np.float64).tolist(),
    }


def _check_increasing(t32: np.ndarray, times: np.ndarray) -> None:
    steps = np.diff(t32)
    bad = np.flatnonzero(~(steps > 0))
    if len(bad) == 0:
        return
    i = int(bad[0])
    if not times[i + 1] > times[i]:
        raise InputError(f"cannot write glTF: frame times must increase, but frame {i + 1} "
                         f"({float(times[i + 1])!r} s) does not come after frame {i} ({float(times[i])!r} s)")
    span = float(times[-1] - times[0])
    step = float(np.spacing(np.float32(span)))  # float32's resolution at the end of the path
    raise InputError(
        f"cannot write glTF: too many frames for float32 time resolution: frames {i} and {i + 1} "
        f"({float(times[i] - times[0]):.10g} s and {float(times[i + 1] - times[0]):.10g} s after the "
        f"start) round to the same float32 time. glTF stores times as float32, which over {span:g} s "
        f"tells apart only frames at least about {step:.3g} s apart. Use fewer frames (a lower fps) or "
        f"a longer duration, or write a full-precision format (csv, npy)")


def _first_fov(path: CameraPath) -> float:
    if path.fov is None or len(path.fov) == 0:
        return DEFAULT_FOV
    fov = np.asarray(path.fov, dtype=np.float64)
    first = float(fov[0])
    if not (np.isfinite(first) and 0.0 < first < 180.0):
        raise InputError(f"cannot write glTF: the field of view must be between 0 and 180 degrees, not {first!r}")
    if fov.max() - fov.min() > 1e-9 * max(abs(first), 1.0):
        warnings.warn(
            f"the field of view changes along the path ({fov.min():g} to {fov.max():g} degrees), but "
            f"a glTF camera cannot animate it; the file keeps the first frame's {first:g} degrees",
            CamlieWarning, stacklevel=5)
    return first
