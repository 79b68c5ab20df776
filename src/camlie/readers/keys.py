"""``keys``: camlie's own keyframe files (YAML or JSON), read by :mod:`camlie.keyfile`.

The file says its camera axes itself (``axes:``, default opengl). A ``pick`` keeps some of the
``keyframes`` before the document is checked; messages name the file's own keyframe numbers.
"""

from __future__ import annotations

from camlie.keyfile.document import keyframes_from_document
from camlie.keyfile.parse import parse_document
from camlie.keyfile.validate import validate_document
from camlie.keyframes import Keyframes
from camlie.readers._common import Pick, check_axes, keyed_by_lines, picked


def parse(
    text: str, name: str = "<keyframes>", *, repair: bool = False, axes: str | None = None, pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a keyframe file: the one path every keyframe file takes
    (``camlie.read_keyframes``, the CLI); each key is validated once (:func:`camlie.keyfile.validate.validate_document`)."""
    document = parse_document(text, name)
    index = None
    if pick is not None and isinstance(document, dict) and isinstance(document.get("keyframes"), list) and len(document["keyframes"]) >= 2:
        index = picked(pick, len(document["keyframes"]), name)
        document = {**document, "keyframes": [document["keyframes"][i] for i in index]}
    with keyed_by_lines(name, keys=index):
        keys = keyframes_from_document(validate_document(document, name), repair=repair)
    check_axes(axes, "keyframe", keys.axes)
    return keys
