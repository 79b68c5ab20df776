"""The pinhole camera behind the formats that carry intrinsics (COLMAP, NeRF, nerfstudio, glTF):
its default field of view and render size, its focal lengths, and the names of its frames.

camlie's cameras are ideal pinholes: square pixels, the principal point at the image centre, no
distortion. When the keys' capture had more (:attr:`Keyframes.lens`), :func:`render_size`, which
every writer with intrinsics calls once, says so in a :class:`~camlie.errors.CamlieNotice`."""

from __future__ import annotations

import warnings

import numpy as np

from camlie.errors import CamlieNotice, InputError
from camlie.export import Options
from camlie.path import CameraPath

DEFAULT_FOV = 50.0
"""Vertical field of view (degrees) of a path without one."""
DEFAULT_SIZE = (1920, 1080)
"""Render ``(width, height)`` in pixels without ``--size``."""


def render_size(options: Options, path: CameraPath) -> tuple[int, int]:
    """``(width, height)``: ``options.size``, else the size of the keys' images (``path.size``),
    else :data:`DEFAULT_SIZE`; and a notice of the lens details the pinhole drops, if any."""
    if path.keys is not None and path.keys.lens is not None:
        warnings.warn(path.keys.lens, CamlieNotice, stacklevel=3)
    if options.size is None:
        return DEFAULT_SIZE if path.size is None else path.size
    width, height = options.size
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v > 0 for v in (width, height)):
        raise InputError(f"--size must be two positive whole numbers of pixels, WIDTHxHEIGHT, not {width}x{height}")
    return int(width), int(height)


def vertical_fovs(path: CameraPath) -> np.ndarray:
    """The path's vertical fov per frame (degrees), or :data:`DEFAULT_FOV` on every frame."""
    return np.full(len(path), DEFAULT_FOV) if path.fov is None else np.asarray(path.fov, dtype=float)


def focal_lengths(fov: np.ndarray, height: int) -> np.ndarray:
    """Focal lengths in pixels of a pinhole camera ``height`` pixels high with vertical ``fov`` (degrees)."""
    return 0.5 * height / np.tan(np.radians(fov) / 2.0)


def frame_names(count: int, template: str = "frame_{}.png") -> list[str]:
    """``frame_00000.png`` ...: frames numbered from 0, 5 digits or as many as the count needs."""
    width = max(5, len(str(count - 1)))
    return [template.format(f"{i:0{width}d}") for i in range(count)]
