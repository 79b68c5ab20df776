"""``keys``: camlie's own keyframe files (YAML or JSON), read by :mod:`camlie.load`.

The file says its camera axes itself (``axes:``, default opengl).
"""

from __future__ import annotations

from camlie.keyframes import Keyframes
from camlie.load import parse_keyframes
from camlie.readers._common import check_axes


def parse(text: str, name: str = "<keyframes>", *, repair: bool = False, axes: str | None = None) -> Keyframes:
    """Keys from the text of a keyframe file (see :func:`camlie.load.parse_keyframes`)."""
    keys = parse_keyframes(text, name, repair=repair)
    check_axes(axes, "keyframe", keys.axes)
    return keys
