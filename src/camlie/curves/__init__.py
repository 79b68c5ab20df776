"""Curves: how a method's geodesics are strung through many keys.

- ``piecewise``: the geodesic between each pair of neighbouring keys (C0: kinks at the keys, the
  paper's Fig. 10);
- ``catmull-rom``: a cubic Bezier per segment evaluated by De Casteljau with geodesics, tangents
  from the neighbouring keys and key times, Kochanek-Bartels tension/continuity/bias (C1, local);
- ``c2``: cubics in the tangent space of each key with rates at the keys from one banded solve
  (C2, global), the counterpart of scipy's ``RotationSpline`` for the method's space.

A curve is a :class:`Curve`, fitted once to the method's points at the keys, their knot times, the
world up (for 180-degree ties) and the :class:`Shape`, then evaluated at any motion times:
``fit_curve(name, method, points, knots, up, shape)(taus) -> points``. Adding a curve means adding
one module here with a :class:`Curve` subclass, its name in :data:`camlie.choices.CurveName` and its
line in ``CURVES``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from camlie.choices import CURVE_NAMES as CURVE_NAMES  # the curves' names, defined in camlie.choices
from camlie.errors import InputError
from camlie.methods import Method
from camlie.methods.base import Jet


@dataclass(frozen=True)
class Shape:
    """How a curve passes through its keys.

    ``tension``, ``continuity``, ``bias``: Kochanek-Bartels parameters (``catmull-rom``);
    ``ends``: ``natural`` (no acceleration at the ends) or ``chord`` (end rates of the first and
    last chord), for ``c2``; ``closed``: the last point is the first again and the curve is
    periodic there; ``still``: a boolean per key, true where the curve comes to rest (a hold);
    ``overshoot``: ``allow``, or ``none`` (``catmull-rom``'s tangents limited to each leg's hull);
    ``limited``: a boolean per key, true where that key's tangents are limited so (with ``allow``);
    ``linear``: a boolean per leg, true where the leg is the method's geodesic between its keys
    (:mod:`camlie.curves.legs`; the curve is C0 at its ends).
    """

    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    ends: str = "natural"
    closed: bool = False
    still: np.ndarray | None = None
    overshoot: str = "allow"
    limited: np.ndarray | None = None
    linear: np.ndarray | None = None

    def is_still(self, count: int) -> np.ndarray:
        return np.zeros(count, dtype=bool) if self.still is None else np.asarray(self.still, dtype=bool)

    def limited_keys(self, count: int) -> np.ndarray | None:
        """Per key of ``count``: whether its tangents keep to their legs' hull; ``None`` where none does."""
        if self.overshoot == "none":
            return np.ones(count, dtype=bool)
        return None if self.limited is None or not np.any(self.limited) else np.asarray(self.limited, dtype=bool)

    def linear_legs(self, legs: int) -> np.ndarray:
        """Per leg of ``legs``: whether it is the method's geodesic between its keys."""
        return np.zeros(legs, dtype=bool) if self.linear is None else np.asarray(self.linear, dtype=bool)

    def single_geodesic(self, count: int) -> bool:
        """Whether a smooth curve through ``count`` keys is just the geodesic between two (open,
        neither resting): every curve then equals ``piecewise``."""
        return count == 2 and not self.closed and not self.is_still(2).any()


class Curve(ABC):
    """A curve through the method's ``points`` at motion times ``knots``, fitted when made (tangents,
    control points, a spline's solve), so that evaluating it costs only the evaluation."""

    def __init__(self, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> None:
        self.method, self.points, self.knots, self.up, self.shape = method, points, knots, up, shape

    @abstractmethod
    def __call__(self, taus: np.ndarray) -> np.ndarray:
        """The method's points at motion times ``taus`` (clamped to the knots)."""

    @abstractmethod
    def jet(self, taus: np.ndarray) -> Jet:
        """The points at ``taus`` with their first two derivatives in motion time, in closed form
        from the curve's construction (the method's jets, docs/math.md section 3.6)."""


def rescaled(jet: Jet, rate: np.ndarray, accel: np.ndarray) -> Jet:
    """``jet`` (in ``s``) re-expressed in a parameter ``tau`` with ``ds/dtau = rate`` and
    ``d2s/dtau2 = accel`` (per sample): the chain rule ``x' s'`` and ``x'' s'^2 + x' s''``."""
    rate, accel = np.asarray(rate, dtype=float)[..., None], np.asarray(accel, dtype=float)[..., None]
    return Jet(jet.point, jet.rate * rate, jet.accel * rate**2 + jet.rate * accel)


CURVES = {"piecewise": "piecewise:Piecewise", "catmull-rom": "catmull_rom:CatmullRom", "c2": "c2:C2"}
"""Each curve's module in this package and its class, imported on first use."""


def smoothness(curve: str, shape: Shape) -> int:
    """How many derivatives the curve keeps continuous at its keys: 0 (kinks), 1 or 2."""
    if shape.linear is not None and np.any(shape.linear):
        return 0
    return {"piecewise": 0, "catmull-rom": 0 if shape.continuity else 1, "c2": 2}[curve]


def get_curve(name: str) -> type[Curve]:
    """The curve class called ``name`` (its module is imported on first use)."""
    import importlib

    if name not in CURVE_NAMES:
        raise InputError(f"unknown curve {name!r}; choose one of {', '.join(CURVE_NAMES)}")
    module, cls = CURVES[name].split(":")
    curve: type[Curve] = getattr(importlib.import_module(f"camlie.curves.{module}"), cls)
    return curve


def fit_curve(name: str, method: Method, points: np.ndarray, knots: np.ndarray, up: np.ndarray, shape: Shape) -> Curve:
    """Curve ``name`` fitted through ``points`` at ``knots``. Two keys (open, neither resting) make
    the geodesic between them whatever the curve, so that is ``piecewise``'s. (Legs that
    ``shape.linear`` marks: :func:`camlie.curves.legs.fit_legs`.)"""
    return get_curve("piecewise" if shape.single_geodesic(len(points)) else name)(method, points, knots, up, shape)
