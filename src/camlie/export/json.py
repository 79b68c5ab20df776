"""``json``: the whole path with every representation of each frame.

``{"camlie": version, "method", "curve", "axes", "rigid", "length_scale"?, "frames": [{"frame", "time", "position",
"quaternion": {"x", "y", "z", "w"}, "pose", "extrinsic", "fov"?}]}``; ``pose`` is camera-to-world
and ``extrinsic`` world-to-camera, as nested rows. For ``linear``, ``extrinsic`` is the raw lerped
matrix and ``pose`` its inverse.
"""

from __future__ import annotations

import json
from typing import BinaryIO

from camlie._version import __version__
from camlie.export.text import CHUNK
from camlie.export import Options
from camlie.path import CameraPath


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    head = {"camlie": __version__, "method": path.method, "curve": path.curve, "axes": path.axes, "rigid": path.rigid}
    if path.length_scale is not None:
        head["length_scale"] = path.length_scale
    stream.write(json.dumps(head)[:-1].encode() + b', "frames": [\n')
    fov = None if path.fov is None else path.fov.tolist()
    for start in range(0, len(path), CHUNK):
        stop = min(start + CHUNK, len(path))
        rows = []
        for i, t, c, q, p, e in zip(
            range(start, stop),
            path.times[start:stop].tolist(),
            path.positions[start:stop].tolist(),
            path.quaternions[start:stop].tolist(),
            path.poses[start:stop].tolist(),
            path.extrinsics[start:stop].tolist(),
        ):
            frame = {"frame": i, "time": t, "position": c, "quaternion": dict(zip("xyzw", q)), "pose": p, "extrinsic": e}
            if fov is not None:
                frame["fov"] = fov[i]
            rows.append(json.dumps(frame))
        stream.write(((",\n" if start else "") + ",\n".join(rows)).encode())
        options.advance(stop - start)
    stream.write(b"\n]}\n")
