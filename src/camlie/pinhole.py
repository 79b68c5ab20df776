"""The ideal pinhole camera of camlie's outputs: square pixels, the principal point at the centre,
no distortion, a vertical field of view ``fov`` (degrees).

A camera ``h`` pixels high has the focal length ``f = h / (2 tan(fov / 2))`` pixels; a frustum
``d`` deep is ``2 d tan(fov / 2)`` high. A path without a field of view has :data:`DEFAULT_FOV`.
Geometry only (numpy, no camlie imports): the writers' intrinsics (:mod:`camlie.export.intrinsics`)
and the plots' frusta both build on it.
"""

from __future__ import annotations

import numpy as np

DEFAULT_FOV = 50.0
"""Vertical field of view (degrees) of a path without one."""
DEFAULT_SIZE = (1920, 1080)
"""Render ``(width, height)`` in pixels without ``--size`` or the keys' own image size; its aspect
turns a ``focal_length`` or ``hfov`` into the vertical fov (:mod:`camlie.lens`)."""


def focal_lengths(fov: np.ndarray, height: float) -> np.ndarray:
    """Focal lengths in pixels of a pinhole camera ``height`` pixels high with vertical ``fov`` (degrees)
    (in any unit of length: of an aperture ``height`` high, in its unit)."""
    return 0.5 * height / np.tan(np.radians(fov) / 2.0)
