"""``overshoot="none"``: ``catmull-rom``'s tangents limited so that a leg stays in its keys' hull.

Leg ``i`` from ``P_i`` to ``P_{i+1}`` (chord ``xi_i``, ``h_i`` seconds) has control legs
``a = h_i w_i / 3`` from ``P_i`` and ``b = h_i w'_{i+1} / 3`` back from ``P_{i+1}`` (as
``-b``), both compared with the chord, the same vector seen from either end
(``log(P_{i+1}, P_i) = -xi_i``). Each is scaled down, never up, so that:

- per coordinate ``j`` of the translation (of every coordinate for ``linear``): ``0 <= a_j / xi_ij
  <= 1``, zero where the chord's coordinate is 0 or the tangent points away (a key that is an
  extremum of the coordinate gets a flat tangent, as Blender's auto-clamped handles). The control
  points then lie between the keys per coordinate (and the cubic is monotone there:
  Fritsch-Carlson's box ``alpha, beta <= 3``), and so does the Bezier, in their convex hull;
- the rotation part ``u`` (for the rigid methods; the chord turns ``theta``, ``gamma`` the angle
  between ``u`` and the chord's axis): ``|u| <= min(theta, 4 atan2(sin(theta/2) cos(gamma),
  cos(theta/2)))`` and 0 for ``cos(gamma) <= 0``. The control rotations then lie within ``theta``
  of both keys (on unit quaternions, ``<q_i Exp(u), q_{i+1}> >= cos(theta/2)`` solved for ``|u|``),
  and so does every point of De Casteljau's slerps while those balls are convex (``theta`` below 90
  degrees): the rotation never turns further from either key than the keys from each other.

The leaving and arriving tangents of a key are scaled by the smaller of their two factors (per
translation coordinate; one for the rotation), so a key keeps one velocity: the curve stays C1,
catmull-rom's class, its acceleration jumping at the keys (docs/math.md section 4.4). A key's own
``overshoot: none`` limits its tangents alone: its legs stay in their hull where their other key is
limited too (a leg's Bezier is in the hull of its control points).
"""

from __future__ import annotations

import numpy as np

from camlie.methods import Method


def clamped(method: Method, chords: np.ndarray, h: np.ndarray, leaving: np.ndarray, arriving: np.ndarray,
            closed: bool, limited: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``leaving`` (at the start of each segment) and ``arriving`` (at its end) tangents ``(S, dim)``
    scaled down into the hull of their legs' ``chords`` (``h`` the legs' durations) at the keys
    ``limited`` marks (a boolean per key; the others keep theirs)."""
    start = _factors(method, chords, h[:, None] * leaving / 3)
    end = _factors(method, chords, h[:, None] * arriving / 3)
    # a key's factor: the smaller of the leg it leaves (start[k]) and the leg it ends (end[k - 1])
    before = np.roll(end, 1, axis=0)
    if not closed:
        before[0] = 1.0  # the open start has no leg arriving at it
    key = np.where(limited[: len(start), None], np.minimum(start, before), 1.0)
    return leaving * key, arriving * np.roll(key, -1, axis=0)


def _factors(method: Method, chords: np.ndarray, legs: np.ndarray) -> np.ndarray:
    """Per segment and coordinate, the factor in ``[0, 1]`` that brings the control ``legs`` into
    their chords' hull (the rotation's three coordinates share one)."""
    out = np.ones_like(legs)
    flat = slice(None) if not method.rigid else slice(0, 3)
    x, d = legs[:, flat], chords[:, flat]
    toward = x * d > 0
    out[:, flat] = np.where(toward, np.minimum(1.0, np.abs(d) / np.where(toward, np.abs(x), 1.0)), np.where(x == 0, 1.0, 0.0))
    if method.rigid:
        u, phi = legs[:, 3:], chords[:, 3:]
        size, theta = np.linalg.norm(u, axis=-1), np.linalg.norm(phi, axis=-1)
        along = np.einsum("ij,ij->i", u, phi) / np.where(theta > 0, theta, 1.0)  # |u| cos(gamma)
        cos_gamma = along / np.where(size > 0, size, 1.0)
        limit = np.minimum(theta, 4 * np.arctan2(np.sin(theta / 2) * np.maximum(cos_gamma, 0.0), np.cos(theta / 2)))
        out[:, 3:] = np.where(size > limit, limit / np.where(size > 0, size, 1.0), 1.0)[:, None]
    return out
