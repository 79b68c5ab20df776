"""Curves: how a method's geodesics are strung through many keys.

- ``piecewise``: the geodesic between each pair of neighbouring keys (C0: kinks at the keys, the
  paper's Fig. 10);
- ``catmull-rom``: a cubic Bezier per segment evaluated by De Casteljau with geodesics, tangents
  from the neighbouring keys and key times, Kochanek-Bartels tension/continuity/bias (C1, local);
- ``c2``: cubics in the tangent space of each key with rates at the keys from one banded solve
  (C2, global), the counterpart of scipy's ``RotationSpline`` for the method's space.

A curve is ``evaluate(method, points, knots, times, up, shape) -> points``: the method's points at
the keys, their knot times, the times to sample, the world up (for 180-degree ties) and the
:class:`Shape`. Adding a curve means adding one module here and a line in ``CURVES``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from camlie.choices import CURVE_NAMES as CURVE_NAMES  # the curves' names, defined in camlie.choices
from camlie.errors import InputError
from camlie.methods import Method


@dataclass(frozen=True)
class Shape:
    """How a curve passes through its keys.

    ``tension``, ``continuity``, ``bias``: Kochanek-Bartels parameters (``catmull-rom``);
    ``ends``: ``natural`` (no acceleration at the ends) or ``chord`` (end rates of the first and
    last chord), for ``c2``; ``closed``: the last point is the first again and the curve is
    periodic there; ``still``: a boolean per key, true where the curve comes to rest (a hold).
    """

    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    ends: str = "natural"
    closed: bool = False
    still: np.ndarray | None = None

    def is_still(self, count: int) -> np.ndarray:
        return np.zeros(count, dtype=bool) if self.still is None else np.asarray(self.still, dtype=bool)

    def single_geodesic(self, count: int) -> bool:
        """Whether a smooth curve through ``count`` keys is just the geodesic between two (open,
        neither resting): every curve then equals ``piecewise``."""
        return count == 2 and not self.closed and not self.is_still(2).any()


Curve = Callable[[Method, np.ndarray, np.ndarray, np.ndarray, np.ndarray, Shape], np.ndarray]



def smoothness(curve: str, shape: Shape) -> int:
    """How many derivatives the curve keeps continuous at its keys: 0 (kinks), 1 or 2."""
    return {"piecewise": 0, "catmull-rom": 0 if shape.continuity else 1, "c2": 2}[curve]


def get_curve(name: str) -> Curve:
    """The curve called ``name`` (its module is imported on first use)."""
    import importlib

    if name not in CURVE_NAMES:
        raise InputError(f"unknown curve {name!r}; choose one of {', '.join(CURVE_NAMES)}")
    return importlib.import_module(f"camlie.curves.{name.replace('-', '_')}").evaluate
