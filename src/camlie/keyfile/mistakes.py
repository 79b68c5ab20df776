"""Likely mistakes in a valid keyframe file, each a :class:`~camlie.errors.CamlieWarning` naming
the keys and the field: the file is used as it is, but it probably says something else than meant.

- Euler angles read as degrees (the default) that all lie within ``2*pi``, some of them non-zero
  and some not whole numbers: radians, most likely (``degrees: false``).
- A ``rotvec`` (axis times angle, radians) longer than ``2*pi``: degrees, most likely.
- A ``fov`` under :data:`NARROW_FOV` degrees: radians, most likely.
- Two consecutive keys with the same camera: a smooth curve loops out and back through such a
  pair instead of stopping; ``hold:`` rests the camera there.

Every check is a few numpy operations over all keys, so large files stay fast.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from camlie.errors import CamlieWarning

NARROW_FOV = 3.0
"""A vertical field of view under this many degrees is probably in radians (3 rad is 172 degrees)."""
TURN = 2.0 * np.pi
SAME_POSE = 1e-12
"""Consecutive poses whose entries differ by at most this (relative to the scene's scale) are one camera."""


def warn(keys: list[Any], groups: dict[str, list[int]], poses: np.ndarray, times: np.ndarray | None,
         fov: np.ndarray | None) -> None:
    """Warn of the likely mistakes among ``keys`` (validated keyframes; ``groups`` their indices
    by how each gives its pose) and their ``poses``, ``times`` and ``fov`` as built."""
    in_degrees = [k for k in groups.get("euler", []) if keys[k].euler.degrees]
    if in_degrees:
        angles = np.abs(np.array([a for k in in_degrees for a in keys[k].euler.angles]))
        if angles.max() <= TURN and angles.max() > 0 and np.any(angles != np.round(angles)):
            _warn(in_degrees, "euler", f"every angle is within 2*pi (the largest is {angles.max():.4g}), yet "
                  "the angles are read as degrees; if they are radians, add 'degrees: false'")
    members = groups.get("rotvec", [])
    if members:
        lengths = np.linalg.norm(np.array([keys[k].rotvec for k in members]), axis=1)
        long = np.flatnonzero(lengths > TURN * (1 + 1e-9))
        if len(long):
            _warn([members[i] for i in long], "rotvec", f"is {lengths[long[0]]:.4g} long, more than a full turn "
                  "(2*pi = 6.283); a rotvec is the axis times the angle in radians: degrees?")
    if fov is not None:
        narrow = np.flatnonzero(fov < NARROW_FOV)
        if len(narrow):
            value = float(fov[narrow[0]])
            _warn(list(narrow), "fov", f"is {value:g} degrees, a very narrow view; fov is the vertical field of "
                  f"view in degrees: if it is in radians, write {np.degrees(value):.4g}")
    scale = max(1.0, float(np.abs(poses[:, :3, 3]).max()))
    with np.errstate(over="ignore", invalid="ignore"):  # centres past the coordinate limit are refused by Keyframes
        same = np.all(np.abs(np.diff(poses, axis=0)) <= SAME_POSE * scale, axis=(1, 2))
    if fov is not None:
        same &= np.diff(fov) == 0
    for k in np.flatnonzero(same)[:1]:
        rest = 1.0 if times is None else float(times[k + 1] - times[k])
        warnings.warn(
            f"keyframes {k} and {k + 1} are the same camera{'' if same.sum() == 1 else f' ({same.sum()} such pairs)'}: "
            f"a smooth curve loops out and back through them instead of stopping; to rest the camera there, "
            f"give keyframe {k} 'hold: {rest:g}' and drop keyframe {k + 1}", CamlieWarning, stacklevel=4)


def _warn(members: list[int], field: str, message: str) -> None:
    shown = ", ".join(str(int(k)) for k in members[:8]) + (f" (+{len(members) - 8} more)" if len(members) > 8 else "")
    where = f"keyframe {shown}" if len(members) == 1 else f"keyframes {shown}"
    warnings.warn(f"{where}, field '{field}': {message}", CamlieWarning, stacklevel=4)
