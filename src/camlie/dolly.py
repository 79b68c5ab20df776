"""Dolly zoom: the lens that keeps a subject's image size while the camera moves.

A subject point ``S`` at depth ``d = (S - C) . (-R e_z)`` along the viewing axis (OpenGL axes) has
an extent ``r`` parallel to the image plane imaged ``r F / d`` long, with the focal length in pixels
``F = (h / 2) / tan(fov / 2)`` (a focal length in mm is ``F`` times a constant). The image size is
constant when ``tan(fov / 2) d`` is, that is when the lens's zoom ``z = log tan(fov / 2)``
(:mod:`camlie.lens`) is ``z = L - log d`` for a level ``L``, the focal length proportional to ``d``.

Consecutive keys with the same subject (:func:`camlie.keyframes.dolly_follows`) make one dolly
zoom. Its first key ``a`` gives the lens, so ``L = z_a + log d_a``; each later key of it gets the
lens ``z_k = L - log d_k`` (its depth from the key's pose as the path passes it), which the
channel curve then passes through, and every frame on a leg between two of its keys gets
``z = L - log d(t)`` from its own pose (docs/math.md section 10.4). Inside a dolly zoom the lens is
as smooth as the camera's motion; where one starts or ends the lens's rate jumps (C0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from camlie.keyframes import Keyframes, depths_in_front, dolly_follows
from camlie.lens import DEFAULT_SENSOR, depths, lens_of_zoom, zoom_of


@dataclass(frozen=True)
class Dolly:
    """Per leg ``k`` (key ``k`` to ``k + 1``; a loop's closing leg never): whether it is on a dolly
    zoom (``legs``), its subject ``(legs, 3)`` and its level ``L`` (``NaN`` elsewhere)."""

    legs: np.ndarray
    subjects: np.ndarray
    levels: np.ndarray

    def zoom(self, leg: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The frames on dolly legs (a mask over ``leg``, the frames' legs) and their zoom
        ``L - log d`` from their OpenGL ``poses`` ``(N, 4, 4)``; frames whose subject is not in
        front of the camera (``d <= 0``) are left out."""
        inside = leg < len(self.legs)
        leg = np.minimum(leg, len(self.legs) - 1)
        on = self.legs[leg] & inside
        depth = depths(self.subjects[leg[on]], poses[on])
        ahead = depth > 0
        on[np.flatnonzero(on)[~ahead]] = False
        return on, self.levels[leg[on]] - np.log(depth[ahead])


def fit_dolly(keys: Keyframes, poses: np.ndarray, aspect: float) -> tuple[dict[str, np.ndarray], Dolly] | None:
    """The keys' lens (``{field: values}``, the keys' own lens field) with the values their dolly
    zooms give them, and the :class:`Dolly` of the legs, from the keys' OpenGL ``poses`` as the path passes them; ``None``
    without a dolly zoom of two keys or more. A subject behind its key's camera is refused."""
    follows = dolly_follows(keys.dolly_zoom)
    if not follows.any():
        return None
    assert keys.dolly_zoom is not None  # follows is all False without one
    kind = keys.lens_kind
    assert kind is not None  # Keyframes needs a lens with a dolly zoom
    width = (keys.sensor or DEFAULT_SENSOR)[0]
    subjects = keys.dolly_zoom
    given = ~np.isnan(subjects[:, 0])
    depth = np.full(len(keys), np.nan)
    depth[given] = depths_in_front(subjects[given], poses[given], np.flatnonzero(given), "dolly_zoom",
                                   "a dolly zoom keeps a subject the camera looks towards")
    starts = np.flatnonzero(~follows)
    start = starts[np.searchsorted(starts, np.arange(len(keys)), side="right") - 1]  # each key's dolly zoom's first key
    lenses = np.array(getattr(keys, kind), dtype=float)
    level = zoom_of(kind, lenses[start], aspect, width) + np.log(depth[start])
    lenses[follows] = lens_of_zoom(kind, level[follows] - np.log(depth[follows]), aspect, width)
    legs = follows[1:]
    dolly = Dolly(legs=legs, subjects=np.where(legs[:, None], subjects[1:], np.nan), levels=np.where(legs, level[1:], np.nan))
    return {kind: lenses}, dolly
