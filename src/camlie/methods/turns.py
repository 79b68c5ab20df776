"""The relative rotation of each segment, and the rule for segments that turn half a turn.

At exactly 180 degrees a rotation has two shortest turns (about ``+a`` and ``-a``); the log
returns either, by rounding. camlie chooses, deterministically, the turning axis ``a`` (in world
coordinates) with

1. a positive dot product with the previous segment's turning axis, where that segment turns by
   more than ``MIN_TURN`` (a noise-level turn does not decide) and the product is not ~0;
2. else a positive dot product with the world ``up``, where that is not ~0;
3. else its first non-zero component positive,

and warns, naming the segment: a key added between the two is what really decides. Segments within
``NEAR_PI`` of 180 degrees get a warning that small changes to the keys can flip the direction.
"""

from __future__ import annotations

import warnings

import numpy as np

from camlie import so3
from camlie.errors import CamlieWarning

TIE = 1e-9
"""A segment turning within this many radians of pi is a tie, broken by the rule above."""
NEAR_PI = 1e-3
"""Within this many radians of pi, the turning direction is fragile and a warning says so."""
MIN_TURN = 1e-3
"""A previous segment turning less than this many radians has no turning axis for the rule."""
_ZERO_DOT = 1e-6


def relative_rotvecs(rotations: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Body-frame rotation vectors ``phi_k`` with ``R_{k+1} = R_k exp(phi_k)``, ties broken.

    A broken tie may return ``|phi| = 2 pi - theta`` slightly over pi: the same rotation, turned
    the chosen way.
    """
    phi = so3.log(np.swapaxes(rotations[:-1], -1, -2) @ rotations[1:])
    theta = np.linalg.norm(phi, axis=-1)
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    for k in np.flatnonzero(theta > np.pi - NEAR_PI).tolist():
        degrees = np.degrees(theta[k])
        where = f"segment {k} (keyframes {k} -> {k + 1})"
        if theta[k] <= np.pi - TIE:
            warnings.warn(
                f"{where} turns {degrees:.4f} degrees, within {NEAR_PI:g} rad of 180: small changes to the keys "
                "can flip its turning direction; add a key in between to fix it", CamlieWarning, stacklevel=3)
            continue
        axis_body = phi[k] / theta[k]
        axis = rotations[k] @ axis_body
        sign, rule = _tie_sign(axis, _previous_axis(rotations, phi, k), up)
        if sign < 0:
            phi[k] = -axis_body * (2.0 * np.pi - theta[k])
            axis = -axis
        warnings.warn(
            f"{where} turns 180 degrees, which has two shortest turns; turning about world axis "
            f"[{', '.join(f'{x + 0.0:.4g}' for x in axis)}] (chosen by {rule}). A key added in between chooses the direction",
            CamlieWarning, stacklevel=3)
    return phi


def turn_note(theta: float) -> str:
    """A short note on a segment's turning angle: a 180-degree tie, near 180 degrees, or nothing."""
    if theta > np.pi - TIE:
        return "180 deg: tie broken by rule"
    if theta > np.pi - NEAR_PI:
        return "near 180 deg: direction fragile"
    return ""


def _previous_axis(rotations: np.ndarray, phi: np.ndarray, k: int) -> np.ndarray | None:
    if k == 0:
        return None
    theta = np.linalg.norm(phi[k - 1])
    return None if theta < MIN_TURN else rotations[k - 1] @ (phi[k - 1] / theta)


def _tie_sign(axis: np.ndarray, previous: np.ndarray | None, up: np.ndarray) -> tuple[float, str]:
    if previous is not None:
        dot = float(axis @ previous)
        if abs(dot) > _ZERO_DOT:
            return np.sign(dot), "the previous segment's turning axis"
    dot = float(axis @ up)
    if abs(dot) > _ZERO_DOT:
        return np.sign(dot), "the world up"
    first = axis[np.flatnonzero(np.abs(axis) > _ZERO_DOT)[0]]
    return np.sign(first), "its first non-zero component positive"
