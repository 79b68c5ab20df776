"""``keys``: camlie's own keyframe files (YAML or JSON), read by :mod:`camlie.load`.

The file says its camera axes itself (``axes:``, default opengl).
"""

from __future__ import annotations

from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.load import parse_keyframes
from camlie.readers._common import check_axes


def parse(text: str, name: str = "<keyframes>", *, repair: bool = False, axes: str | None = None) -> Keyframes:
    """Keys from the text of a keyframe file (see :func:`camlie.load.parse_keyframes`)."""
    try:
        keys = parse_keyframes(text, name, repair=repair)
    except InputError:
        raise
    except ValueError as error:  # camlie.load lets Python's digit limit for integers through
        if "integer string conversion" not in str(error):
            raise
        raise InputError(f"has a number too long to read: {error}", name) from None
    check_axes(axes, "keyframe", keys.axes)
    return keys
