"""The legs' own clocks: a key's ease into and out of it, and legs that step (docs/math.md section 11).

Each leg ``k`` from knot ``t_k`` to ``t_{k+1}`` (``h`` long, ``u = (tau - t_k) / h``) may re-time
the curve within it, ``tau -> t_k + h w(u)``, keeping its ends (``w(0) = 0``, ``w(1) = 1``), so that
the camera passes every key when it did and the path through space is the same.

Easing: a fraction ``a`` of the leg at its start (the ``ease_out`` of its first key) and ``b`` at
its end (the ``ease_in`` of the next), ``a + b <= 1``, over which the speed ramps from rest and back
to it along a ramp ``R`` (``R(0) = 0``, ``R(1) = 1``, mean 1/2: ``linear`` ``x``, ``smooth``
``3x^2 - 2x^3``, ``smoother`` ``6x^5 - 15x^4 + 10x^3``). The speed ``w'(u)`` is

    ``A_a(u) + A_b(1 - u) - 1 + c B(u)``,  ``A_a(u) = R(min(u / a, 1))``,  ``B(u) = 30 u^2 (1 - u)^2``,

(a key's one ease given is both: the camera that comes to rest at a key leaves it from rest),
with ``c = (a + b) / 2`` the time the ramps lose, made up by the bump ``B`` (``int B = 1``, zero
with its slope at both ends). It is 0 at an eased end and 1 (the curve's own speed) at the others,
never negative, at most ``1 + 15/16`` times the curve's; ``w''`` is 0 at both ends for ``smooth``
and ``smoother`` ramps (the path keeps C2 through an eased key) and ``1/a`` for ``linear`` (a
constant push off from rest, C1). Integrated:

    ``w(u) = I_a(u) + (1 - b/2) - I_b(1 - u) - u + c S(u)``,  ``I_a(u) = a P(min(u / a, 1)) + max(u - a, 0)``,

``P`` the ramp's integral (``P(1) = 1/2``) and ``S(u) = 6u^5 - 15u^4 + 10u^3`` the bump's.

Stepping: a ``step`` leg keeps the camera at its first key (``w = 0``) until the next key's time,
where it cuts to that key (``w(1) = 1``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from camlie.choices import EASE_CURVES
from camlie.errors import CamlieWarning, InputError, Problem
from camlie.timing import ease, ease_rates, locate


def _ramps(x: np.ndarray, kind: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ramp ``kind`` (an index into :data:`~camlie.choices.EASE_CURVES`) at ``x`` in ``[0, 1]``: its
    value ``R``, integral ``P`` and slope ``R'``."""
    x2 = x * x
    value = np.choose(kind, [x, x2 * (3 - 2 * x), x2 * x * (x * (6 * x - 15) + 10)])
    integral = np.choose(kind, [x2 / 2, x2 * x * (1 - x / 2), x2 * x2 * (x * (x - 3) + 2.5)])
    slope = np.choose(kind, [np.ones_like(x), 6 * x * (1 - x), 30 * x2 * (1 - x) ** 2])
    return value, integral, slope


def _side(u: np.ndarray, fraction: np.ndarray, kind: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``I(u)``, ``A(u)`` and ``A'(u)`` of a side easing over ``fraction`` (``u`` itself, 1 and 0
    where the fraction is 0)."""
    eased = fraction > 0
    x = np.where(eased, np.minimum(u / np.where(eased, fraction, 1.0), 1.0), 1.0)
    value, integral, slope = _ramps(x, kind)
    ramping = eased & (u < fraction)
    return (np.where(eased, fraction * integral + np.maximum(u - fraction, 0.0), u), np.where(eased, value, 1.0),
            np.where(ramping, slope / np.where(eased, fraction, 1.0), 0.0))


@dataclass(frozen=True)
class LegClocks:
    """Per leg (``knots`` ``(legs + 1,)``): the eased fractions at its ``start`` and ``end``, their
    ramps (indices into :data:`~camlie.choices.EASE_CURVES`), and whether it ``steps``."""

    knots: np.ndarray
    start: np.ndarray
    end: np.ndarray
    start_ramp: np.ndarray
    end_ramp: np.ndarray
    steps: np.ndarray

    def _warp(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The leg of each of ``taus``, its ``u``, and ``w(u)``, ``w'(u)``, ``w''(u)``."""
        leg, u = locate(self.knots, taus)
        a, b = self.start[leg], self.end[leg]
        i_a, r_a, d_a = _side(u, a, self.start_ramp[leg])
        i_b, r_b, d_b = _side(1 - u, b, self.end_ramp[leg])
        c = (a + b) / 2
        bump, slope = ease_rates(u, 0.0, 1.0, "smoother")  # B and B': the smoother ease's rates; S is the ease
        w = i_a + (1 - b / 2) - i_b - u + c * ease(u, 0.0, 1.0, "smoother")
        dw = r_a + r_b - 1 + c * bump
        ddw = d_a - d_b + c * slope
        step = self.steps[leg]
        w = np.where(step, 0.0, np.clip(w, 0.0, 1.0))
        w[u == 0.0], w[u == 1.0] = 0.0, 1.0  # the knots exactly
        return leg, u, w, np.where(step, 0.0, dw), np.where(step, 0.0, ddw)

    def __call__(self, taus: np.ndarray) -> np.ndarray:
        """The re-timed motion times ``t_k + h w(u)``; ``taus`` on legs with no ease nor step unchanged."""
        return self.jet(taus)[0]

    def rates(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``d/dtau`` of the re-timing and its second derivative at ``taus``: ``w'(u)``, ``w''(u) / h``."""
        return self.jet(taus)[1:]

    def jet(self, taus: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The re-timed motion times (:meth:`__call__`) and their two derivatives (:meth:`rates`), at once."""
        taus = np.asarray(taus, dtype=float)
        leg, _, w, dw, ddw = self._warp(taus)
        h = np.diff(self.knots)[leg]
        plain = ~(self.steps | (self.start > 0) | (self.end > 0))[leg]
        return np.where(plain, taus, self.knots[leg] + h * w), dw, ddw / h


def leg_kinds(interpolation: np.ndarray | None, count: int, closed: bool) -> np.ndarray:
    """The interpolation of the leg leaving each of ``count`` keys (``smooth`` where not given); the
    last key of an open path leaves none, so its own is said to do nothing (a warning) and is
    ``smooth``."""
    kind = np.full(count, "smooth") if interpolation is None else np.array(interpolation, dtype=str)
    if not closed and kind[-1] != "smooth":
        warnings.warn(f"keyframe {count - 1}'s interpolation '{kind[-1]}' is for the leg leaving it, and the last key of "
                      "an open path leaves none: it does nothing (with a loop it is the closing leg's)", CamlieWarning, stacklevel=3)
        kind[-1] = "smooth"
    return kind


def key_eases(ease_in: np.ndarray | None, ease_out: np.ndarray | None, count: int) -> tuple[np.ndarray, np.ndarray]:
    """The eases into and out of each of ``count`` keys ``(K,)`` as the path takes them: a key
    with one ease given has the other too, as long (the camera that comes to rest at a key leaves
    from rest)."""
    into, out = (np.zeros(count) if v is None else np.asarray(v, dtype=float) for v in (ease_in, ease_out))
    return np.where(into > 0, into, out), np.where(out > 0, out, into)


def leg_clocks(ease_in: np.ndarray | None, ease_out: np.ndarray | None, curves: np.ndarray | None,
               steps: np.ndarray | None, knots: np.ndarray, closed: bool) -> LegClocks | None:
    """The legs' clocks of keys with ``ease_in`` and ``ease_out`` fractions ``(K,)`` (0: none) shaped
    by ``curves`` ``(K,)`` (names of :data:`~camlie.choices.EASE_CURVES`; default ``smooth``), and
    ``steps`` ``(K,)`` true where the leg leaving a key steps; ``None`` where no key has any. A leg
    whose two eases add up to more than 1 is refused, naming both keys. A key with one ease has the
    other too, as long: the camera that stops at a key leaves it from rest (and the speed stays
    continuous there)."""
    count = len(knots) - 1 + (not closed)
    if not any(v is not None and np.any(v) for v in (ease_in, ease_out, steps)):
        return None
    into_given, out_given = (np.zeros(count) if v is None else np.asarray(v, dtype=float).copy() for v in (ease_in, ease_out))
    ramp = np.full(count, EASE_CURVES.index("smooth")) if curves is None else np.array([EASE_CURVES.index(c) for c in curves])
    first = np.arange(len(knots) - 1)
    nxt = (first + 1) % count
    stepping = (np.zeros(count, dtype=bool) if steps is None else np.asarray(steps, dtype=bool))[first]  # per leg
    for given, keys, name in ((out_given, first[stepping], "ease_out"), (into_given, nxt[stepping], "ease_in")):
        for k in keys[given[keys] > 0]:  # a cut's sides: the camera rests there anyway
            warnings.warn(f"keyframe {k}'s '{name}' is on a leg that steps (the camera stays, then cuts): it does nothing",
                          CamlieWarning, stacklevel=3)
        given[keys] = 0.0
    into, out = key_eases(into_given, out_given, count)
    total = out[first] + into[nxt]
    over = np.flatnonzero((total > 1.0) & ~stepping)
    if len(over):
        said = lambda value, given, other: f"{value:g}" + ("" if given else f" (its '{other}': the camera stops there)")  # noqa: E731
        raise InputError([Problem(f"is {said(into[nxt[k]], into_given[nxt[k]] > 0, 'ease_out')} and keyframe {k}'s 'ease_out' "
                                  f"is {said(out[k], out_given[k] > 0, 'ease_in')}: together {total[k]:g} of the leg between "
                                  "them, more than all of it; make them add up to 1 or less", int(nxt[k]), "ease_in")
                          for k in over])
    return LegClocks(knots=knots, start=np.where(stepping, 0.0, out[first]), end=np.where(stepping, 0.0, into[nxt]),
                     start_ramp=ramp[first], end_ramp=ramp[nxt], steps=stepping)
