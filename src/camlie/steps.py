"""Frame steps of a dense path: the poses checked, made rigid, and measured step by step.

The shared ground of :mod:`camlie.metrics` (a dense path's numbers) and :mod:`camlie.jumps` (the
probes at keys). Conventions (``docs/math.md`` section 6): poses ``M_j = [[R_j, C_j], [0, 1]]``
camera-to-world; steps ``xi_j = log(M_j^-1 M_{j+1}) = (rho_j, phi_j)`` (translation first, body
frame); the screw length of a step is ``sqrt(L^2 |phi|^2 + |rho|^2)`` with ``L`` in units per radian.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from camlie import se3
from camlie.errors import InputError

EPS = float(np.finfo(float).eps)

STILL_ULPS = 1e3
"""A channel whose mean step is below ``STILL_ULPS * eps`` (rotation, radians) or
``STILL_ULPS * eps * (1 + max |C|)`` (translation) is still: rounding, not motion. Its coefficient of
variation and the jumps normalised by its mean speed are ``None``."""


def as_poses(poses: Any, name: str = "poses") -> np.ndarray:
    """``poses`` as a float64 ``(N, 4, 4)`` array; an :class:`~camlie.errors.InputError` naming
    ``name`` (and the first non-finite frame) otherwise."""
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise InputError(f"{name} must have shape (N, 4, 4), not {poses.shape}")
    if not np.all(np.isfinite(poses)):
        frame = int(np.flatnonzero(~np.all(np.isfinite(poses), axis=(1, 2)))[0])
        raise InputError(f"{name}: frame {frame} has a non-finite entry")
    return poses


def rigid_poses(poses: np.ndarray) -> np.ndarray:
    """The poses with non-rigid rotation blocks replaced by their nearest rotations
    (:func:`camlie.se3.nearest_rigid`); rigid input comes back unchanged (up to the bottom row)."""
    return se3.nearest_rigid(poses)


def relative_twists(poses: np.ndarray) -> np.ndarray:
    """``xi_j = log(M_j^-1 M_{j+1})``, shape ``(N - 1, 6)``, of rigid poses ``(N, 4, 4)``; the
    relative motions are formed blockwise (:func:`camlie.se3.relative`), so large world
    coordinates cancel before the log."""
    return se3.log(se3.relative(poses[:-1], poses[1:]))



@dataclass
class Steps:
    """Per-step measures of rigid poses (see :func:`step_measures`): the twists ``xi``, the turn
    angles ``|phi|``, the centre distances, the screw lengths, ``|rho|^2``, and which channels are still."""

    xi: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    screw: np.ndarray
    rho2: np.ndarray
    still_rotation: bool
    still_translation: bool

    @property
    def still_screw(self) -> bool:
        return self.still_rotation and self.still_translation


def step_measures(poses: np.ndarray, length_scale: float) -> Steps:
    """Per-step rotation angle, centre distance and screw length of rigid poses, and stillness."""
    xi = relative_twists(poses)
    centre = poses[:, :3, 3]
    rotation = np.linalg.norm(xi[:, 3:], axis=-1)
    translation = np.linalg.norm(np.diff(centre, axis=0), axis=-1)
    rho2 = np.einsum("ij,ij->i", xi[:, :3], xi[:, :3])
    screw = np.sqrt(length_scale**2 * rotation**2 + rho2)
    still_rotation = float(np.mean(rotation)) <= STILL_ULPS * EPS
    still_translation = float(np.mean(translation)) <= STILL_ULPS * EPS * (1.0 + float(np.max(np.abs(centre))))
    return Steps(xi, rotation, translation, screw, rho2, still_rotation, still_translation)
