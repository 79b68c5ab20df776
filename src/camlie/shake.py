"""Hand-held shake: a seeded, smooth noise twist on top of a path, zero at its ``steady`` keys.

At clock time ``t`` the shaken pose is ``P(t) [[Exp(phi), rho], [0, 1]]`` (in the camera's own
axes: the centre moved by ``R rho``, then turned by ``Exp(phi)``), with the shake's twist
(translation first) ``(rho, phi) = w(t) (m s_p(t), a s_r(t))``, ``a`` the amplitude in radians and
``m`` in metres (docs/math.md section 7.4):

- ``s_r``, ``s_p``: uniform cubic B-splines (C2) of seeded control vectors, uniform in the unit
  ball, knots ``1 / (KNOTS_PER_CYCLE hz)`` seconds apart from the path's start (a loop: a whole
  number of knots round it, the controls periodic, so the seam stays smooth). A point of the
  B-spline is a convex combination of four controls, so ``|s| <= 1``: the shake turns the camera by
  at most ``a`` and moves its centre by at most ``m``;
- ``w``: the product of the ramps ``S(min(1, |t - t_k| / r))`` of the nearest steady key on
  either side, ``S(u) = 6u^5 - 15u^4 + 10u^3``, ``r = 1 / hz``: 0 with its first two derivatives
  at a steady key, 1 a cycle away, C2 everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from camlie import se3, so3
from camlie.bspline import flat_basis
from camlie.errors import InputError, option
from camlie.timing import ease, ease_rates

KNOTS_PER_CYCLE = 5
"""Noise knots per cycle of ``hz``: a cubic B-spline of independent controls crosses zero about 0.39
times per knot (measured), so at 5 knots a cycle about ``2 hz`` times a second, as a sinusoid of
``hz`` does."""


@dataclass(frozen=True)
class Shake:
    """A hand-held shake: at most ``degrees`` of rotation and ``metres`` of displacement (in the
    camera's own axes), wandering about ``hz`` times a second, the same for the same ``seed``."""

    degrees: float = 0.5
    metres: float = 0.0
    hz: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("degrees", "metres"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0):
                raise InputError(f"the shake's {option(name, where='shake')} must be a finite number, 0 or more, not {value!r}")
        if not (isinstance(self.hz, (int, float)) and np.isfinite(self.hz) and self.hz > 0):
            raise InputError(f"the shake's {option('hz', where='shake')} must be a positive number of cycles a second, not {self.hz!r}")
        if not (isinstance(self.seed, (int, np.integer)) and not isinstance(self.seed, bool) and self.seed >= 0):
            raise InputError(f"the shake's {option('seed', where='shake')} must be a whole number, 0 or more, not {self.seed!r}")


class ShakeNoise:
    """:class:`Shake` laid on a path from ``start`` to ``end`` seconds (``loop``: periodic), zero at
    ``steady`` clock times: made once (the seeded controls), then ``noise(times)`` gives the twists
    ``(N, 6)``."""

    def __init__(self, shake: Shake, start: float, end: float, steady: np.ndarray, loop: bool) -> None:
        span = end - start
        knots = span * KNOTS_PER_CYCLE * shake.hz
        self.count = max(4, round(knots)) if loop else int(np.floor(knots)) + 4
        self.step = span / self.count if loop else 1 / (KNOTS_PER_CYCLE * shake.hz)
        self.start, self.loop, self.ramp = start, loop, 1 / shake.hz
        rng = np.random.default_rng(shake.seed)
        scale = np.repeat([shake.metres, np.radians(shake.degrees)], 3)
        controls = np.hstack([_in_ball(rng, self.count), _in_ball(rng, self.count)]) * scale  # as the twists: translation first
        self.controls = np.vstack([controls, controls[:3]])  # a loop's next three, wrapped round
        steady = np.sort(np.asarray(steady, dtype=float))
        self.steady = np.concatenate([steady - span, steady, steady + span]) if loop else steady

    def __call__(self, times: np.ndarray) -> np.ndarray:
        """The shake's twists ``(N, 6)`` at clock ``times`` (translation first, radians)."""
        return self.jet(times, 0)[0]

    def jet(self, times: np.ndarray, order: int = 2) -> list[np.ndarray]:
        """The twists ``(N, 6)`` and their first ``order`` time derivatives (per second): the
        B-spline's by its basis's derivatives, times the window's (the product rule)."""
        times = np.asarray(times, dtype=float)
        u = (times - self.start) / self.step
        first = np.floor(u)
        index = first.astype(np.int64)
        index = index % self.count if self.loop else np.clip(index, 0, self.count - 4)
        s = u - first if self.loop else u - index  # past the last knot by rounding (clipped): the last segment's polynomial
        noise = [sum(weights[:, j, None] * self.controls[index + j] for j in range(4)) / self.step**k
                 for k, weights in ((k, flat_basis(s, k)) for k in range(order + 1))]
        return _product(noise, [w[:, None] for w in self.window(times, order)])

    def window(self, times: np.ndarray, order: int = 0) -> list[np.ndarray]:
        """``w(t)`` (the ramps of the nearest steady key on either side; 1 with none) and its first
        ``order`` time derivatives."""
        out = [np.ones(len(times))] + [np.zeros(len(times))] * order
        right = np.searchsorted(self.steady, times)
        for keys, valid in ((self.steady[np.minimum(right, len(self.steady) - 1)], right < len(self.steady)),
                            (self.steady[np.maximum(right - 1, 0)], right > 0)) if len(self.steady) else ():
            u = np.where(valid, np.minimum(1.0, np.abs(times - keys) / self.ramp), 1.0)
            ramp = [ease(u, 0.0, 1.0, "smoother")]
            if order:  # its rates by the chain rule through u = |t - t_k| / r
                du = np.where(u < 1.0, np.sign(times - keys) / self.ramp, 0.0)
                slope, bend = ease_rates(u, 0.0, 1.0, "smoother")
                ramp += [slope * du, bend * du * du][:order]
            out = _product(out, ramp)
        return out

    def rates(self, times: np.ndarray, first: np.ndarray, second: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
        """The body twist rate of the shaken poses ``P O`` (``O = [[Q, rho], [0, 1]]``, ``Q =
        Exp(phi)``) from the unshaken ones' ``first = (v, w)`` and its derivative ``second`` (or
        ``None``): ``v' = Q^T (v + w x rho + rho')``, ``w' = Q^T w + W`` with ``W = J_r(phi) phi'``
        (the body rate of ``Q``), and their derivatives by ``d(Q^T x)/dt = Q^T x' - W x Q^T x`` and
        ``W' = J_r(phi) phi'' + dJ_r(phi)[phi'] phi'`` (docs/math.md section 7.4)."""
        jet = self.jet(times, 1 if second is None else 2)
        twist, d_twist = jet[0], jet[1]
        rho, phi, d_rho, d_phi = twist[:, :3], twist[:, 3:], d_twist[:, :3], d_twist[:, 3:]
        turn_back = np.swapaxes(so3.exp(phi), -1, -2)
        back = lambda x: np.einsum("nij,nj->ni", turn_back, x)  # noqa: E731  # Q^T x
        spin = so3.right_jacobian_times(phi, d_phi)
        v, w = first[:, :3], first[:, 3:]
        moved = v + np.cross(w, rho) + d_rho
        shaken = np.hstack([back(moved), back(w) + spin])
        if second is None:
            return shaken, None
        dd_twist = jet[2]
        dv, dw = second[:, :3], second[:, 3:]
        d_moved = dv + np.cross(dw, rho) + np.cross(w, d_rho) + dd_twist[:, :3]
        d_spin = so3.right_jacobian_times(phi, dd_twist[:, 3:]) + so3.right_jacobian_derivative(phi, d_phi, d_phi)
        return shaken, np.hstack([back(d_moved) - np.cross(spin, back(moved)), back(dw) - np.cross(spin, back(w)) + d_spin])


def _product(a: list[np.ndarray], b: list[np.ndarray]) -> list[np.ndarray]:
    """The jet (value and its derivatives, up to the second) of a product, from the factors' jets."""
    out = [a[0] * b[0]]
    if len(a) > 1:
        out.append(a[1] * b[0] + a[0] * b[1])
    if len(a) > 2:
        out.append(a[2] * b[0] + 2 * a[1] * b[1] + a[0] * b[2])
    return out


def offsets(twists: np.ndarray) -> np.ndarray:
    """The shake's rigid motions ``[[Exp(phi), rho], [0, 1]]`` of twists ``(rho, phi)`` ``(N, 6)``."""
    return se3.compose(so3.exp(twists[:, 3:]), twists[:, :3])


def shaken(poses: np.ndarray, twists: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """``poses @ offset`` (``offsets(twists)``, in the camera's axes), the poses left exactly as they
    were where the twist is 0."""
    out = poses @ offset
    still = ~np.any(twists != 0, axis=-1)
    out[still] = poses[still]
    return out


def _in_ball(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` points uniform in the unit ball: a normal direction at radius ``U^(1/3)``."""
    direction = rng.standard_normal((count, 3))
    return direction / np.linalg.norm(direction, axis=-1, keepdims=True) * rng.random(count)[:, None] ** (1 / 3)
