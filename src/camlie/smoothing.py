"""Smoothing a recorded camera path: a C2 spline on the group near every pose, not through them.

:func:`fit_smoothing` fits a :class:`~camlie.bspline.GroupBSpline` (``lie``: SE(3); ``quaternion``:
R^3 x SO(3)) to all poses ``Z_k`` at times ``t_k`` by Gauss-Newton on the group, minimising
(``docs/math.md`` section 9)::

    sum_k rho(|W r_k|) + sum_i |P (d_{i+1} - d_i)|^2,     r_k = Log(T(t_k)^-1 Z_k)

with ``W = diag(1/s_t I, 1/s_r I)`` the per-axis noise (metres, radians) that makes the residual
unit-free, ``rho`` a robust loss (Huber, then Cauchy), and ``P`` the penalty on the second
difference of the control twists that sets the cut-off period (seconds). The normal equations are
banded (24 wide: a pose moves 4 controls); one banded Cholesky per iteration, linear in the poses.

Conventions: camera-to-world poses in any camera axes (every number is unchanged by a fixed
change of camera axes or of world frame); times in seconds, strictly increasing.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from camlie import so3, soa
from camlie.choices import LOSSES as LOSSES  # the losses' names, defined in camlie.choices
from camlie.choices import Loss, SmoothMethod
from camlie.bspline import GROUPS, GroupBSpline, Pose, flat_basis, segment_sum
from camlie.errors import CamlieWarning, InputError, option

CHI3_MEDIAN = 1.5381722544550522
"""The median of a chi distribution with 3 degrees of freedom: ``|n| / CHI3_MEDIAN`` estimates the
per-axis sigma of isotropic Gaussian noise ``n`` from the median of its norms."""

WIENER_WINDOW = 11.0 / 20.0
"""``Var(second difference of window means) = WIENER_WINDOW q T^3`` per axis for windows of ``T``
seconds of a path whose velocity is a Brownian motion of intensity ``q`` (section 9.4)."""

PERIOD_GAIN = 1.5
"""The default period is the posterior mean's (section 9.4) times this: real motions are smoother
than a Brownian velocity at the scales noise hides, and the posterior mean's period under-smooths
them. Calibrated on the orbits and fly-throughs of tests/smoothing_cases.py (at 1 cm to 10 cm and
0.1 to 2 degrees it lowers every error, by 5% to 25%; bench/bench_smooth.py shows both)."""

KNOTS_PER_PERIOD = 8
"""Knot spacing: the cut-off period over this (at least the median step between poses)."""

HUBER = 1.5
"""Huber's threshold, in noise sigmas per axis (times ``sqrt(6)`` on the 6-vector's norm)."""

CAUCHY = 2.5
"""Cauchy's scale, in noise sigmas per axis (times ``sqrt(6)`` on the norm)."""


LEAST_SQUARES_START = 1
"""Plain least squares' iterations from the nearest poses: robust weights judged at a start far
from the fit (further than the noise) would call every pose an outlier; one step lands within a
fraction of the noise of the least-squares fit (the next step is about 0.3 sigma)."""

HUBER_WARM_UP = 6
"""Huber's iterations before Cauchy's (or before ``max_residual`` judges the poses): enough to
leave the outliers behind, as Huber's fit is convex."""

WARM_UP_TOLERANCE = 0.05
"""Huber's warm-up ends when its largest control step is below this many noise sigmas: it only
brings Cauchy's fit near its minimum (Gauss-Newton steps there fall about twentyfold each)."""

STEP_TOLERANCE = 1e-3
"""Converged when the largest control step is below this many noise sigmas: IRLS converges
linearly, at a rate ``r`` of 0.5 to 0.9 on real recordings, which leaves about ``step/(1 - r)``,
a hundredth of the noise at most."""

STALLED = 1e-13
"""Also converged when a step lowers the cost by less than this fraction of it (rounding: a fit
that is exact, or noise-free, has control steps at the data's rounding, far below any sigma)."""

FIT_ITERATIONS = 100

CHUNK = 1 << 14
"""Poses per chunk of the normal equations (bounds their memory to ~80 MB)."""


@dataclass(frozen=True)
class Noise:
    """Per-axis noise sigmas: translation (metres, scene units) and rotation (radians)."""

    translation: float
    rotation: float


def three_point_residuals(times: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each interior pose's distance from the chord of its neighbours, in translation (world,
    units) and rotation (body, radians), each divided by ``sqrt(1 + a^2 + b^2)`` (``a``, ``b`` the
    chord's time weights), so that for isotropic noise of sigma ``s`` per axis their norms follow
    ``s chi_3`` (section 9.4)."""
    dt = np.diff(times)
    a = dt[1:] / (dt[1:] + dt[:-1])  # weight of the previous pose
    b = 1.0 - a
    norm = np.sqrt(1.0 + a * a + b * b)
    c = poses[:, :3, 3]
    move = c[1:-1] - a[:, None] * c[:-2] - b[:, None] * c[2:]
    r = poses[:, :3, :3]
    back = so3.log(np.swapaxes(r[1:-1], -1, -2) @ r[:-2])
    ahead = so3.log(np.swapaxes(r[1:-1], -1, -2) @ r[2:])
    turn = a[:, None] * back + b[:, None] * ahead
    return np.linalg.norm(move, axis=-1) / norm, np.linalg.norm(turn, axis=-1) / norm


NOISE_SPREAD = 1e-3
"""Neither channel's noise is taken below this fraction of the other's (through the length scale):
a path that turns at a constant rate has no rotation noise to find, and weighing its rotations
1e12 times its centres would leave the normal equations no digits for the centres."""


def estimate_noise(times: np.ndarray, poses: np.ndarray) -> Noise:
    """Per-axis noise from the median of :func:`three_point_residuals` over ``CHI3_MEDIAN`` (robust
    to outliers; a smooth path's own curvature adds ``|C''| dt^2 / 2`` at most); each at least
    ``NOISE_SPREAD`` of the other in the length scale ``L`` (:func:`camlie.timing.default_length_scale`,
    units per radian), and above the rounding of the data."""
    from camlie.timing import default_length_scale

    move, turn = three_point_residuals(times, poses)
    extent = 1.0 + float(np.max(np.abs(poses[:, :3, 3])))
    translation, rotation = float(np.median(move)) / CHI3_MEDIAN, float(np.median(turn)) / CHI3_MEDIAN
    scale = default_length_scale(poses)
    return Noise(max(translation, NOISE_SPREAD * rotation * scale, 1e-12 * extent),
                 max(rotation, NOISE_SPREAD * translation / scale, 1e-12))


def _window_means(times: np.ndarray, values: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Means of ``values`` over consecutive windows of ``width`` seconds, and their sample counts
    (empty windows dropped)."""
    edges = times[0] + width * np.arange(int((times[-1] - times[0]) // width) + 1)
    index = np.searchsorted(times, edges)
    sums = np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(values, axis=0)])
    counts = np.diff(index)
    keep = counts > 0
    return ((sums[index[1:]] - sums[index[:-1]])[keep] / counts[keep, None]), counts[keep]


def motion_intensity(times: np.ndarray, values: np.ndarray, sigma: float, width: float) -> float:
    """``q`` (units^2/s^3 per axis) of a path ``values`` ``(N, 3)`` read as noise of ``sigma``
    per axis on a motion whose velocity is a Brownian motion of intensity ``q``: the variance of
    the second differences of its ``width``-second window means, less their noise, over
    ``WIENER_WINDOW width^3``. ``None``-free: at least a tiny positive number."""
    means, counts = _window_means(times, values, width)
    if len(means) < 3:
        return 0.0
    second = means[2:] - 2.0 * means[1:-1] + means[:-2]
    noise = sigma**2 * np.mean(1.0 / counts[2:] + 4.0 / counts[1:-1] + 1.0 / counts[:-2])
    spread = float(np.median(np.einsum("ij,ij->i", second, second))) / 3.0 / 0.7887  # chi^2_3 median / 3
    return max(spread - float(noise), 0.0) / (WIENER_WINDOW * width**3)


def default_period(times: np.ndarray, values: np.ndarray, sigma: float) -> float:
    """The cut-off period (seconds) of one channel: the smoothing spline that is the posterior
    mean for noise ``sigma`` at ``f`` poses a second on a motion of intensity ``q`` has
    ``mu = sigma^2 / (f q)``, response ``1/(1 + mu w^4)``, half at the period ``2 pi mu^(1/4)``;
    ``q`` measured at windows of half that period, iterated to a fixed point; times
    ``PERIOD_GAIN`` (section 9.4)."""
    span = float(times[-1] - times[0])
    rate = (len(times) - 1) / span
    shortest, longest = 4.0 * float(np.median(np.diff(times))), span / 2.0
    period = min(max(1.0, shortest), longest)
    for _ in range(8):
        q = motion_intensity(times, values, sigma, period / 2.0)
        new = longest if q <= 0.0 else PERIOD_GAIN * 2.0 * math.pi * (sigma**2 / (rate * q)) ** 0.25
        new = min(max(new, shortest), longest)
        if abs(new - period) <= 1e-3 * period:
            return new
        period = new
    return period


def _channels(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The centres, and the rotation vectors ``log(R_m^T R_k)`` of the rotations relative to the
    middle pose's (unchanged by a change of world, turned by a change of camera axes): the
    values whose window means :func:`motion_intensity` reads."""
    rotation = poses[:, :3, :3]
    return poses[:, :3, 3], so3.log(np.swapaxes(rotation[len(rotation) // 2], -1, -2) @ rotation)


@dataclass(frozen=True)
class Scale:
    """The smoothing of a fit: the cut-off period (seconds) of translation and of rotation, and
    whether each came from the data (default) or from the caller."""

    translation: float
    rotation: float
    given: bool


def default_scale(times: np.ndarray, poses: np.ndarray, noise: Noise) -> Scale:
    """:func:`default_period` of the centres and of the rotations."""
    centres, turns = _channels(poses)
    return Scale(default_period(times, centres, noise.translation), default_period(times, turns, noise.rotation), False)


@dataclass(frozen=True)
class SmoothingFit:
    """What :func:`fit_smoothing` found: the spline, the noise and scale it used, and per pose the
    residual ``|translation|`` (units, world), its rotation angle (radians), the normalised
    residual ``|W r| / sqrt(6)`` (about 1 for an inlier), its final robust weight and whether
    ``max_residual`` rejected it; the iterations and whether they converged."""

    spline: GroupBSpline
    noise: Noise
    scale: Scale
    loss: str
    translation_residual: np.ndarray
    rotation_residual: np.ndarray
    normalised_residual: np.ndarray
    weights: np.ndarray
    rejected: np.ndarray
    iterations: int
    converged: bool


def _norms(rows: np.ndarray) -> np.ndarray:
    """The norms of the columns of ``rows``."""
    return np.sqrt(np.sum(np.square(rows), axis=0))


def _physical_residuals(errors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pose, the distance of the centres (units) and the angle between the rotations (radians),
    from the residuals ``(6, N)``."""
    return _norms(errors[:3]), _norms(errors[3:])


def _robust(norm: np.ndarray, loss: str) -> tuple[np.ndarray, np.ndarray]:
    """IRLS weights and the loss of whitened residual norms ``norm`` (6 axes)."""
    if loss == "l2":
        return np.ones_like(norm), 0.5 * norm * norm
    if loss == "huber":
        k = HUBER * math.sqrt(6.0)
        weight = np.where(norm <= k, 1.0, k / np.maximum(norm, 1e-300))
        return weight, np.where(norm <= k, 0.5 * norm * norm, k * (norm - 0.5 * k))
    c = CAUCHY * math.sqrt(6.0)
    ratio = (norm / c) ** 2
    return 1.0 / (1.0 + ratio), 0.5 * c * c * np.log1p(ratio)


BLOCKS = 4
"""Block bandwidth of the normal equations: a pose moves the 4 controls of its segment."""


def _add_products(blocks: np.ndarray, mats: list[np.ndarray], weights: np.ndarray | None = None) -> None:
    """Add ``H = J^T diag(weights) J`` to its lower block band ``blocks[c, o] = H[c + o, c]`` ``(M, BLOCKS,
    6, 6)``, window by window: window ``s`` couples controls ``s .. s + K - 1`` through ``J_s =
    [mats[0][s] .. mats[K-1][s]]`` (``(count, 6, 6)`` each); its block ``(k, j)`` is ``weights[s, k, j]
    mats[k][s]^T mats[j][s]`` (``weights`` ``(count, K, K)``, default 1); only those with ``k >= j``
    are made."""
    count = len(mats[0])
    product = np.empty((count, 6, 6))
    scale = None if weights is None else np.ascontiguousarray(weights.transpose(1, 2, 0))[..., None, None]
    for k in range(len(mats)):
        turned = np.swapaxes(mats[k], 1, 2)
        for j in range(k + 1):
            np.matmul(turned, mats[j], out=product)
            if scale is not None:
                product *= scale[k, j]
            blocks[j:j + count, k - j] += product


_ROWS = np.arange(6 * BLOCKS)[:, None] + np.arange(6)[None, :]
"""``d + b`` of the band's entry ``(d, 6 c + b)``: the matrix's row ``6 c + d + b``."""


def _band(blocks: np.ndarray) -> np.ndarray:
    """The lower band storage ``band[r - c, c] = H[r, c]`` ``(6 BLOCKS, 6 M)`` of the lower block band
    ``blocks`` (:func:`_add_products`): ``band[d, 6 c + b] = blocks[c, o, a, b]`` for ``6 o + a = d + b``."""
    padded = np.concatenate([blocks, np.zeros((len(blocks), 1, 6, 6))], 1)
    gathered = padded[:, _ROWS // 6, _ROWS % 6, np.arange(6)[None, :]]  # (M, 6 BLOCKS, 6)
    return np.ascontiguousarray(gathered.transpose(1, 0, 2)).reshape(6 * BLOCKS, -1)


_PAIRS = np.triu_indices(4)
"""The pairs ``k <= j`` of a segment's four controls."""


class _Problem:
    """The cost of one fit, its value and its normal equations at a spline's controls; the poses
    ``data`` as structures of arrays (:func:`camlie.soa.from_matrices`)."""

    def __init__(self, times: np.ndarray, data: Pose, whiten: np.ndarray, penalty: np.ndarray,
                 loss: str, keep: np.ndarray) -> None:
        self.times, self.data, self.whiten, self.penalty, self.loss, self.keep = times, data, whiten, penalty, loss, keep

    def chunks(self) -> Iterator[tuple[slice, Pose]]:
        """The poses ``CHUNK`` at a time: their slice and the data there."""
        for lo in range(0, len(self.times), CHUNK):
            part = slice(lo, lo + CHUNK)
            yield part, (self.data[0][:, part], self.data[1][:, part], self.data[2][:, part])

    def errors(self, spline: GroupBSpline) -> np.ndarray:
        """``e_k`` ``(6, N)``, the residuals of the poses from the spline (:meth:`Group.error_soa`)."""
        g = spline.group
        return np.concatenate([g.error_soa(spline.poses(self.times[part]), data) for part, data in self.chunks()], -1)

    def normal_equations(self, spline: GroupBSpline) -> tuple[np.ndarray, np.ndarray, float]:
        """The banded Gauss-Newton matrix (lower storage, 24 rows), the exact gradient of the IRLS
        cost, and the robust cost (the poses kept, plus the penalty) at ``spline``. The data's matrix takes each control's step to its segments' poses
        as a rigid attachment to the segment's middle ``T_m``, weighted by the B-spline basis ``B``:
        ``sum_n w_n B_nk B_nj (W A_k)^T (W A_j)``, ``A_k = Ad_{T_m^-1 C_{i+k}}``: it sets the
        steps, not the minimum (section 9.2)."""
        g = spline.group
        m = len(spline.controls)
        blocks = np.zeros((m, BLOCKS, 6, 6))
        at_controls, at_increments = np.zeros((m, 6)), np.zeros((m - 1, 6))
        whiten = self.whiten[:, None]
        white2 = whiten * whiten
        pairs = np.zeros((m - 3, len(_PAIRS[0])))
        cost = 0.0
        for part, data in self.chunks():
            keep = self.keep[part]
            weights = []

            def pull(pose: Pose) -> np.ndarray:
                nonlocal cost
                e = g.error_soa(pose, data)
                w, loss = _robust(_norms(e * whiten), self.loss)
                w = w * keep
                cost += float(np.sum(loss[keep]))
                weights.append(w)
                return (w * white2) * e  # d/de of the cost is -(this): e moves by -de

            _, segment, u, controls, increments = spline.pull(self.times[part], pull)
            at_controls -= controls
            at_increments -= increments
            basis = flat_basis(u).T * np.sqrt(weights[0])
            pairs += segment_sum(segment, basis[_PAIRS[0]] * basis[_PAIRS[1]], m - 3)
        gradient = spline.through_increments(at_controls, at_increments)
        outer = np.zeros((m - 3, 4, 4))
        outer[:, _PAIRS[0], _PAIRS[1]] = pairs
        outer[:, _PAIRS[1], _PAIRS[0]] = pairs
        # a control's step reaches the poses of its segments as a rigid attachment to the segment's middle
        middle = spline.poses(spline.start + (np.arange(m - 3) + 0.5) * spline.spacing)
        cv, cw, ct = spline.parts[0]
        attach = [g.adjoint_soa(g.between_soa(middle, (cv[:, k:k + m - 3], cw[:, k:k + m - 3], ct[:, k:k + m - 3])))
                  * self.whiten[:, None] for k in range(4)]  # Ad_{T_m^-1 C_{i+k}}
        _add_products(blocks, attach, outer)
        d = spline.parts[1].T
        inverse, carry = spline.increment_jacobians
        carried = inverse @ carry  # J_l(d)^-1
        # a_i = d_{i+1} - d_i, i = 1 .. M-2: d/dC_{i-1} = J_l(d_i)^-1, d/dC_i = -J_l(d_{i+1})^-1 - J_r(d_i)^-1,
        # d/dC_{i+1} = J_r(d_{i+1})^-1
        jac = [p * self.penalty[:, None] for p in (carried[:-1], -carried[1:] - inverse[:-1], inverse[1:])]
        second = np.diff(d, axis=0) * self.penalty
        _add_products(blocks, jac)
        for k in range(3):
            gradient[k:k + len(second)] += np.matmul(second[:, None, :], jac[k])[:, 0]  # J^T a, per term
        flat = gradient.reshape(-1)
        return _band(blocks), flat, cost + 0.5 * float(np.sum(second * second))


def _step(spline: GroupBSpline, delta: np.ndarray) -> GroupBSpline:
    g = spline.group
    return GroupBSpline(spline.method, spline.start, spline.spacing, g.compose(spline.controls, g.exp(delta.reshape(-1, 6))))


def _solve(band: np.ndarray, gradient: np.ndarray, damping: float) -> np.ndarray:
    from scipy.linalg import solveh_banded

    damped = band.copy()
    damped[0] += damping * band[0] + 1e-12 * float(np.mean(band[0]))
    return -solveh_banded(damped, gradient, lower=True, check_finite=False)


def _initial(method: str, times: np.ndarray, poses: np.ndarray, start: float, spacing: float, count: int) -> np.ndarray:
    """Control ``j`` at the pose nearest ``start + (j - 1) spacing`` (where the spline passes near it)."""
    at = start + (np.arange(count) - 1.0) * spacing
    index = np.clip(np.searchsorted(times, at), 1, len(times) - 1)
    index -= (at - times[index - 1]) < (times[index] - at)
    return poses[index].copy()


def _descend(problem: _Problem, spline: GroupBSpline, scale: np.ndarray, limit: int,
             tolerance: float = STEP_TOLERANCE) -> tuple[GroupBSpline, int, bool]:
    """Levenberg-damped Gauss-Newton on the group from ``spline``: IRLS weights recomputed at every
    step, a step kept when it lowers the robust cost (the normal equations at the trial give its
    cost, and are the next step's when it is kept). ``scale`` turns a control step into noise
    sigmas for the convergence test, passed when the largest step is below ``tolerance``."""
    damping = 1e-6
    band, gradient, cost = problem.normal_equations(spline)
    for iteration in range(1, limit + 1):
        while True:
            delta = _solve(band, gradient, damping)
            trial = _step(spline, delta)
            equations = problem.normal_equations(trial)
            if equations[2] <= cost or damping > 1e8:
                break
            damping *= 10.0
        new = equations[2]
        if new > cost:
            return spline, iteration, False
        damping = max(damping / 10.0, 1e-9)
        settled = cost - new <= STALLED * cost  # what is left is rounding
        spline, cost = trial, new
        band, gradient = equations[0], equations[1]
        if settled or float(np.max(np.abs(delta.reshape(-1, 6) * scale))) < tolerance:
            return spline, iteration, True
    return spline, limit, False


def fit_smoothing(times: np.ndarray, poses: np.ndarray, *, method: SmoothMethod = "lie", smoothing: float | None = None,
                  loss: Loss = "cauchy", max_residual: tuple[float, float] | None = None,
                  noise: Noise | None = None) -> SmoothingFit:
    """Fit the smoothing spline to ``poses`` ``(N, 4, 4)`` (rigid, camera-to-world) at ``times``.

    ``smoothing``: the cut-off period in seconds (motion with shorter periods is smoothed away: the
    response is ``1/(1 + (period f)^4)``, half at ``f = 1/period``), for both translation and
    rotation; default: one per channel from the data (:func:`default_scale`). ``loss``: ``cauchy``
    (default; Huber's convex fit first, then Cauchy's) or ``huber``. ``max_residual``: ``(units,
    degrees)``; poses further than either from the Huber fit are left out (weight 0). ``noise``:
    per-axis sigmas (default :func:`estimate_noise`), the units of the residuals.
    """
    times = np.asarray(times, dtype=float)
    poses = np.asarray(poses, dtype=float)
    if method not in GROUPS:
        raise InputError(f"{option('method', method)} cannot smooth; use one of {', '.join(GROUPS)}")
    if loss not in LOSSES:
        raise InputError(f"{option('loss', loss)} is not a loss; use one of {', '.join(LOSSES)}")
    if len(times) < 4:
        raise InputError(f"smoothing needs at least 4 poses, not {len(times)}")
    if smoothing is not None and not (math.isfinite(smoothing) and smoothing > 0):
        raise InputError(f"{option('smoothing', smoothing)} must be a positive number of seconds")
    if max_residual is not None and not all(math.isfinite(v) and v > 0 for v in max_residual):
        raise InputError(f"{option('max_residual')} must be two positive numbers (units, degrees), not {max_residual}")
    noise = noise or estimate_noise(times, poses)
    scale = default_scale(times, poses, noise) if smoothing is None else Scale(smoothing, smoothing, True)
    span = float(times[-1] - times[0])
    rate = (len(times) - 1) / span
    spacing = max(min(scale.translation, scale.rotation) / KNOTS_PER_PERIOD, float(np.median(np.diff(times))))
    segments = max(1, int(math.ceil(span / spacing - 1e-9)))
    spacing = span / segments
    whiten = np.repeat([1.0 / noise.translation, 1.0 / noise.rotation], 3)
    # the penalty: lambda = tau^4 f / dt^3 per channel, tau = period / (2 pi) (section 9.3)
    tau = np.repeat([scale.translation, scale.rotation], 3) / (2.0 * math.pi)
    penalty = whiten * np.sqrt(tau**4 * rate / spacing**3)
    controls = _initial(method, times, poses, float(times[0]), spacing, segments + 3)
    spline = GroupBSpline(method, float(times[0]), spacing, controls)
    keep = np.ones(len(times), dtype=bool)
    sigma = whiten
    data = soa.from_matrices(poses)
    spline, used, _ = _descend(_Problem(times, data, whiten, penalty, "l2", keep), spline, sigma, LEAST_SQUARES_START)
    last = loss == "huber" and max_residual is None  # Huber's fit is the fit
    problem = _Problem(times, data, whiten, penalty, "huber", keep)
    spline, more, converged = _descend(problem, spline, sigma, FIT_ITERATIONS if last else HUBER_WARM_UP,
                                       STEP_TOLERANCE if last else WARM_UP_TOLERANCE)
    used += more
    if max_residual is not None:
        moved, turned = _physical_residuals(problem.errors(spline))
        keep = (moved <= max_residual[0]) & (turned <= math.radians(max_residual[1]))
        if np.count_nonzero(keep) < 4:
            raise InputError(f"{option('max_residual')} leaves {np.count_nonzero(keep)} poses; smoothing needs 4")
    problem = _Problem(times, data, whiten, penalty, loss, keep)
    if loss != "huber" or max_residual is not None:
        spline, more, converged = _descend(problem, spline, sigma, FIT_ITERATIONS)
        used += more
    if not converged:
        warnings.warn(f"the smoothing fit did not settle in {used} iterations; the path may be off the best fit",
                      CamlieWarning, stacklevel=2)
    errors = problem.errors(spline)
    moved, turned = _physical_residuals(errors)
    normalised = _norms(errors * whiten[:, None]) / math.sqrt(6.0)
    weights = _robust(normalised * math.sqrt(6.0), loss)[0] * keep
    return SmoothingFit(spline, noise, scale, loss, moved, turned, normalised, weights, ~keep, used, converged)
