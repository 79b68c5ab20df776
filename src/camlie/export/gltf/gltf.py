"""``gltf``: camlie's glTF 2.0 camera (:mod:`camlie.export.gltf.camera`) as a ``.gltf`` JSON file.

The document indented, each embedded buffer (camlie's data; with ``scene=``, also a GLB scene's BIN
chunk) as a base64 ``data:`` URI. The base64 text goes straight to the stream, never through a
JSON-escaped copy of a large buffer.
"""

from __future__ import annotations

import base64
from typing import BinaryIO

from camlie.export import Options
from camlie.export.gltf.camera import assemble, dumps
from camlie.path import CameraPath

DATA_URI = b"data:application/octet-stream;base64,"


def write(path: CameraPath, stream: BinaryIO, options: Options) -> None:
    document, embedded = assemble(path, options, "gltf")
    marks = {index: f"@@camlie-buffer-{index}-uri@@" for index in sorted(embedded)}  # in the JSON's order
    for index, mark in marks.items():
        document["buffers"][index]["uri"] = mark
    text = dumps(document, indent=1)
    for index, mark in marks.items():
        head, text = text.split(mark.encode(), 1)
        stream.write(head)
        stream.write(DATA_URI)
        stream.write(base64.b64encode(embedded[index]))
    stream.write(text)
    stream.write(b"\n")
    options.advance(len(path))
