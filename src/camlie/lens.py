"""The lens of a pinhole camera: focal length on a sensor, and fields of view, for a render aspect.

A lens is given per key as one of ``fov`` (vertical degrees), ``focal_length`` (millimetres, on a
``sensor`` ``[width, height]`` mm, default :data:`DEFAULT_SENSOR`) or ``hfov`` (horizontal
degrees). Turning one into another needs the render ``aspect`` (width / height); the focal length
follows Blender's sensor fit ``AUTO``: the larger image dimension spans the sensor's *width*
(the sensor height is not used), so with ``w = sensor width``::

    aspect >= 1 (landscape):  tan(hfov / 2) = w / (2 f),  tan(fov / 2) = tan(hfov / 2) / aspect
    aspect <  1 (portrait):   tan(fov / 2)  = w / (2 f),  tan(hfov / 2) = tan(fov / 2) * aspect

Every lens is therefore ``tan(fov / 2) = c / f`` for one constant ``c`` (given the aspect and the
sensor), so camlie interpolates ``zoom = log tan(fov / 2)``: that is ``log c - log f``, the log of
the focal length up to sign and a constant, whichever field the keys used, and any value maps back
to a fov strictly between 0 and 180 degrees and a positive focal length (docs/math.md section 10.1).
Geometry only: numpy and camlie.choices (a leaf).
"""

from __future__ import annotations

import numpy as np

from camlie.choices import LENS_FIELDS

DEFAULT_SENSOR = (36.0, 24.0)
"""Sensor ``(width, height)`` in millimetres of a ``focal_length`` without one: full frame (Blender's
default sensor width, 36 mm)."""


def fit_width(aspect: float) -> float:
    """The factor ``k`` with ``tan(fov / 2) = k * sensor_width / (2 f)``: ``1 / aspect`` for a
    landscape image (the width spans the sensor's width), 1 for a portrait one (its height does)."""
    return 1.0 / aspect if aspect >= 1.0 else 1.0


def zoom_of(kind: str, values: np.ndarray, aspect: float, sensor_width: float = DEFAULT_SENSOR[0]) -> np.ndarray:
    """``log tan(fov / 2)`` of lenses given as ``kind`` (``fov``, ``focal_length`` or ``hfov``)."""
    values = np.asarray(values, dtype=float)
    if kind == "fov":
        return np.log(np.tan(np.radians(values) / 2.0))
    if kind == "hfov":
        return np.log(np.tan(np.radians(values) / 2.0) / aspect)
    if kind == "focal_length":
        return np.log(fit_width(aspect) * sensor_width / (2.0 * values))
    raise ValueError(f"unknown lens field {kind!r}; one of {', '.join(LENS_FIELDS)}")


def lens_of_zoom(kind: str, zoom: np.ndarray, aspect: float, sensor_width: float = DEFAULT_SENSOR[0]) -> np.ndarray:
    """The lenses given as ``kind`` of ``zoom = log tan(fov / 2)``: :func:`zoom_of`'s inverse."""
    if kind == "fov":
        return fov_of_zoom(zoom)
    if kind == "hfov":
        return np.degrees(2.0 * np.arctan(np.exp(zoom) * aspect))
    return focal_length_of_zoom(zoom, aspect, sensor_width)


def depths(points: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Depths of ``points`` ``(N, 3)`` along the viewing axes (``-z``) of OpenGL camera-to-world
    ``poses`` ``(N, 4, 4)``: a focus distance, or a dolly-zoom subject's distance."""
    return -np.einsum("ni,ni->n", points - poses[:, :3, 3], poses[:, :3, 2])


def fov_of_zoom(zoom: np.ndarray) -> np.ndarray:
    """Vertical fov (degrees) of ``zoom = log tan(fov / 2)``."""
    return np.degrees(2.0 * np.arctan(np.exp(zoom)))


def focal_length_of_zoom(zoom: np.ndarray, aspect: float, sensor_width: float = DEFAULT_SENSOR[0]) -> np.ndarray:
    """Focal length (mm) on a sensor ``sensor_width`` mm wide of ``zoom = log tan(fov / 2)``."""
    return fit_width(aspect) * sensor_width / (2.0 * np.exp(zoom))


def focal_length_mm(fov: np.ndarray, aspect: float, sensor_width: float = DEFAULT_SENSOR[0]) -> np.ndarray:
    """Focal length (mm) of a vertical ``fov`` (degrees) on a sensor ``sensor_width`` mm wide, with
    sensor fit ``AUTO`` for an image of ``aspect`` (width / height): what Blender's and USD's
    cameras take (USD's ``focalLength`` with ``horizontalAperture = sensor_width`` for a landscape
    image)."""
    return focal_length_of_zoom(zoom_of("fov", fov, aspect), aspect, sensor_width)
