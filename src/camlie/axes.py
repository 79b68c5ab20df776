"""Camera axes conventions, and the one conversion between them.

- ``opengl``: x right, y up, the camera looks down -z (glTF, Blender, three.js, nerfstudio).
- ``opencv``: x right, y down, the camera looks down +z (OpenCV, COLMAP, KITTI).

Going from one to the other is a right-multiplication of the camera-to-world pose by
``diag(1, -1, -1, 1)`` (the camera turned half a turn about its own x axis). It commutes with every
interpolation method, so camlie converts once at the edges and interpolates in ``opengl``.
"""

from __future__ import annotations

import numpy as np

from camlie.choices import AXES as AXES  # the choice and its values, defined in camlie.choices
from camlie.choices import Axes as Axes

FLIP = np.array([1.0, -1.0, -1.0, 1.0])


def convert_poses(poses: np.ndarray, source: str, target: str) -> np.ndarray:
    """Camera-to-world poses in ``source`` camera axes, re-expressed in ``target`` axes."""
    poses = np.asarray(poses, dtype=float)
    return poses if source == target else poses * FLIP


def convert_extrinsics(extrinsics: np.ndarray, source: str, target: str) -> np.ndarray:
    """World-to-camera matrices in ``source`` camera axes, re-expressed in ``target`` axes."""
    extrinsics = np.asarray(extrinsics, dtype=float)
    return extrinsics if source == target else extrinsics * FLIP[:, None]
