"""nerfstudio's dataparser transform: the world ``ns-train`` trains in, and so ``ns-render`` renders in.

nerfstudio's dataparser re-orients, centres and scales the poses of a dataset's ``transforms.json``
before training, and saves what it did beside the model as ``dataparser_transforms.json``:
``{"transform": 3x4 [R | t], "scale": s}``. A camera-to-world pose ``c2w`` of the dataset becomes

    c2w' = [[R, t], [0, 0, 0, 1]] · c2w,   then   c2w'[:3, 3] *= s

so a centre ``C`` goes to ``s (R C + t)``, a rotation ``Rc`` to ``R Rc``, and a point (a key's
``look_at`` target) moves as a centre does; the world up turns with ``R``. The camera axes do not
change (the transform acts on the world side), so it applies to keys in any camera axes. The
inverse, ``C = R^T (C' / s - t)``, takes render-world poses back to the dataset's world. ``R`` is
written in float32 digits; it is used as its nearest rotation (a change below 1e-7), so that the
inverse undoes the transform to rounding.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from camlie import se3
from camlie.errors import InputError, Problem
from camlie.keyframes import ORTHONORMAL_TOL, Keyframes
from camlie.sources import parse_json, read_text
from camlie.readers._common import is_number, mapping, number
from camlie.so3 import orthonormality_error, project

Transform = tuple[np.ndarray, float]
"""``(T, s)``: the 4x4 ``[[R, t], [0, 0, 0, 1]]`` and the scale."""


def read(source: str | Path) -> Transform:
    """The transform and scale of a ``dataparser_transforms.json`` (errors name the file and field)."""
    name, text = read_text(source, None)
    try:
        return from_document(parse_json(text, name))
    except InputError as error:
        raise error.with_source(name) from None


def from_document(document: Any) -> Transform:
    """``(T, s)`` from a parsed ``dataparser_transforms.json``, checked: ``transform`` 3 (or 4) rows
    of 4 numbers whose rotation part is a rotation, ``scale`` a positive number."""
    top = mapping(document, "a dataparser_transforms.json document")
    rows = top.get("transform")
    fix = "nerfstudio writes 3 rows of 4 numbers, [R | t]"
    if not (isinstance(rows, list) and len(rows) in (3, 4)
            and all(isinstance(row, list) and len(row) == 4 and all(is_number(x) for x in row) for row in rows)):
        raise InputError([Problem(f"should be the 3x4 world transform ({fix}), not {str(rows)[:40]}", field="transform")])
    matrix = np.vstack([np.array(rows[:3], dtype=float), [0.0, 0.0, 0.0, 1.0]])
    if not np.all(np.isfinite(matrix)) or (len(rows) == 4 and rows[3] != [0, 0, 0, 1]):
        raise InputError([Problem(f"should hold finite numbers ({fix}; a fourth row is 0 0 0 1)", field="transform")])
    error = float(orthonormality_error(matrix[None, :3, :3])[0])
    if error > ORTHONORMAL_TOL or np.linalg.det(matrix[:3, :3]) <= 0:
        raise InputError([Problem(f"its left 3x3 is not a rotation (|R^T R - I| = {error:.2g}); {fix}", field="transform")])
    scale = number(top.get("scale"), "", None, "scale", positive=True)
    matrix[:3, :3] = project(matrix[:3, :3][None])[0]  # float32 digits: the nearest rotation, so the inverse is exact
    return matrix, scale


def checked(transform: tuple[Any, float]) -> Transform:
    """``(T, s)`` given in code (``T`` 3x4 or 4x4), checked as a file's are."""
    matrix, scale = transform
    return from_document({"transform": np.asarray(matrix, dtype=float).tolist(), "scale": scale})


def apply(keys: Keyframes, transform: Transform, *, inverse: bool = False) -> Keyframes:
    """``keys`` moved into the dataparser's world (or, ``inverse``, back out of it): poses,
    ``look_at`` targets and the world up (see the module docstring)."""
    matrix, scale = transform
    rotation, shift = matrix[:3, :3], matrix[:3, 3]
    if inverse:  # C = R^T (C' / s - t) = (1 / s) (R^T C' - s R^T t)
        rotation, shift, scale = rotation.T, -scale * (rotation.T @ shift), 1.0 / scale
    rotations = rotation @ keys.poses[:, :3, :3]
    centres = scale * (keys.positions @ rotation.T + shift)
    targets = None if keys.targets is None else scale * (keys.targets @ rotation.T + shift)
    return replace(keys, poses=se3.compose(rotations, centres), targets=targets, up=rotation @ keys.up)
