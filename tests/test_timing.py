"""Timing: knot spacing (``--timing``), the length scale, constant speed (``--speed constant``),
easing, holds and a loop's closing leg; checked on the Schedule directly and through
``interpolate``, with distances computed independently (scipy's ``logm`` and ``Rotation``).

Tolerances: schedules are sums and ratios, 1e-12; constant speed is a numerical re-timing, so its
coefficient of variation is held to the issue's 1e-3 (measured ~1e-4 at 400 frames, ~1e-6 at
5000) and the keys to 1e-6 at the reported key times, while every re-timed frame must lie on the
natural curve to 1e-9 (it is the same curve evaluated at another parameter).
"""

from __future__ import annotations


import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from camlie import se3, so3
from camlie import timing as clock
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.metrics import path_metrics, relative_twists
from camlie.spline import interpolate
from camlie.timing import default_length_scale
from tests.strategies import CURVES, EASES, KEYS_YAML, METHODS, SMOOTH, TIMINGS, generic_key_sets, pose_matrix, quiet, rot

FEW = settings(max_examples=6, deadline=None)
SOME = settings(max_examples=20, deadline=None)

key_sets = generic_key_sets(3, 6, 0.3, 2.0)




def _fixed_keys():
    poses = [pose_matrix(rot([0.3, -0.2, 0.9], 0.5), [1.0, 2.0, 3.0])]
    for turn, move in [(rot([1.0, 2.0, -0.5], 1.0), [1.0, 0.5, -2.0]), (rot([0.2, 1.0, 0.3], 0.3), [4.0, -1.0, 0.5]),
                       (rot([-1.0, 0.3, 0.4], 1.6), [0.5, 0.2, 0.1]), (rot([0.3, -0.4, 1.0], 0.7), [-1.5, 0.5, 2.0])]:
        poses.append(poses[-1] @ pose_matrix(turn, move))
    return np.stack(poses), np.array([0.0, 1.0, 2.3, 3.1, 4.5])


# ---------------------------------------------------------------------------------------------
# Independent distances


def _screw(a, b):
    """``(rho, phi)`` of ``log(a^-1 b)`` by scipy's matrix logarithm."""
    x = np.real(scipy.linalg.logm(np.linalg.inv(a) @ b))
    return x[:3, 3], np.array([x[2, 1], x[0, 2], x[1, 0]])


def _distances(method, poses, length_scale):
    """``d_k`` with ``d^2 = L^2 |phi|^2 + |rho|^2`` (lie) or ``L^2 |phi|^2 + |dC|^2`` (quaternion,
    and linear, whose keys are rigid)."""
    out = []
    for a, b in zip(poses[:-1], poses[1:]):
        if method == "lie":
            rho, phi = _screw(a, b)
        else:
            rho = b[:3, 3] - a[:3, 3]
            phi = Rotation.from_matrix(a[:3, :3].T @ b[:3, :3]).as_rotvec()
        out.append(np.sqrt(length_scale**2 * phi @ phi + rho @ rho))
    return np.array(out)


def _solver_steps(method, poses, length_scale):
    """Per-frame step lengths in the metric the solver re-times by."""
    if method == "lie":
        return None
    rotation = so3.project(poses[:, :3, :3])  # linear: the nearest rotations
    theta = np.linalg.norm(so3.log(np.swapaxes(rotation[:-1], -1, -2) @ rotation[1:]), axis=-1)
    return np.sqrt(length_scale**2 * theta**2 + np.sum(np.diff(poses[:, :3, 3], axis=0) ** 2, axis=-1))


def _cv(method, path, length_scale):
    if method == "lie":
        return path_metrics(path.times, path.poses, length_scale=length_scale)["cv_screw"]
    steps = _solver_steps(method, path.poses, length_scale)
    return float(steps.std() / steps.mean())


# ---------------------------------------------------------------------------------------------
# The Schedule


@SOME
@given(times=st.lists(st.floats(0.1, 3.0), min_size=2, max_size=7).map(lambda legs: -2.0 + np.concatenate([[0.0], np.cumsum(legs)])),
       data=st.data())
def test_schedule_spaces_knots_over_the_same_span(times, data):
    count = len(times)
    distances = np.array(data.draw(st.lists(st.floats(0.01, 50.0), min_size=count - 1, max_size=count - 1)))
    span = times[-1] - times[0]
    given_ = clock.schedule(times, None, count)
    np.testing.assert_array_equal(given_.arrivals, times)
    np.testing.assert_allclose(given_.knots, times - times[0], rtol=0, atol=1e-12)
    for timing, weights in (("uniform", np.ones(count - 1)), ("chord", distances), ("centripetal", np.sqrt(distances))):
        plan = clock.schedule(times, None, count, timing=timing, distances=distances)
        legs = np.diff(plan.knots)
        assert plan.start == times[0] and plan.end == pytest.approx(times[-1], abs=1e-12)
        np.testing.assert_allclose(legs, span * weights / weights.sum(), rtol=0, atol=1e-12 * span)
        np.testing.assert_allclose(plan.arrivals, times[0] + plan.knots, rtol=0, atol=1e-12)
    # without times: 1 s a leg, or an even share of --duration
    np.testing.assert_array_equal(clock.schedule(None, None, count).arrivals, np.arange(count, dtype=float))
    np.testing.assert_allclose(clock.schedule(None, None, count, duration=7.0).arrivals, np.linspace(0, 7, count), atol=1e-12)


def test_schedule_refuses_bad_input():
    times = np.array([0.0, 1.0, 2.0])
    with pytest.raises(InputError, match="unknown timing"):
        clock.schedule(times, None, 3, timing="arc")
    with pytest.raises(InputError, match="keyframes 1 and 2 are the same pose"):
        clock.schedule(times, None, 3, timing="chord", distances=np.array([1.0, 0.0]))
    with pytest.raises(InputError, match="duration spreads the keys evenly"):
        clock.schedule(times, None, 3, duration=5.0)
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(InputError, match="duration must be a positive"):
            clock.schedule(None, None, 3, duration=bad)


def test_schedule_closing_leg():
    times = np.array([0.0, 1.0, 3.0, 3.5])
    holds = np.array([0.0, 0.5, 0.0, 0.0])
    plan = clock.schedule(times, holds, 4, closed=True)
    legs = np.diff(times) - holds[:-1]  # 1.0, 1.5, 0.5: the moving parts
    assert np.diff(plan.knots)[-1] == pytest.approx(legs.mean(), abs=1e-12)
    assert plan.end == pytest.approx(3.5 + legs.mean(), abs=1e-12)
    plan = clock.schedule(times, holds, 4, closed=True, loop_seconds=2.5)
    assert np.diff(plan.knots)[-1] == 2.5 and plan.end == 6.0
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(InputError, match="loop_seconds must be a positive"):
            clock.schedule(times, None, 4, closed=True, loop_seconds=bad)
    # uniform timing: the closing leg is one more equal leg; chord: in proportion to its distance
    plan = clock.schedule(times, None, 4, closed=True, timing="uniform")
    np.testing.assert_allclose(np.diff(plan.knots), 3.5 / 3, rtol=1e-12)
    distances = np.array([1.0, 2.0, 3.0, 4.0])
    plan = clock.schedule(times, None, 4, closed=True, timing="chord", distances=distances)
    np.testing.assert_allclose(np.diff(plan.knots), 3.5 * distances / 6.0, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# --timing through interpolate


@pytest.mark.parametrize("timing", [t for t in TIMINGS if t != "given"])
@pytest.mark.parametrize("method", METHODS)
def test_interpolate_spaces_keys_by_their_distance(method, timing):
    poses, times = _fixed_keys()
    keys = Keyframes.from_poses(poses, times=times)
    for length_scale in (0.5, 2.0):
        path = quiet(interpolate, keys, frames=50, method=method, timing=timing, length_scale=length_scale)
        d = _distances(method, poses, length_scale)
        weights = {"uniform": np.ones_like(d), "chord": d, "centripetal": np.sqrt(d)}[timing]
        np.testing.assert_allclose(np.diff(path.key_times), 4.5 * weights / weights.sum(), rtol=1e-9, atol=0)
        assert path.times[0] == 0.0 and path.times[-1] == pytest.approx(4.5, abs=1e-12)
        # the keys are passed at those times
        at_keys = quiet(interpolate, keys, times=path.key_times, method=method, timing=timing, length_scale=length_scale)
        np.testing.assert_allclose(at_keys.poses, poses, rtol=0, atol=1e-12)
    # given timing ignores the length scale
    path = quiet(interpolate, keys, frames=50, method=method, length_scale=0.5)
    np.testing.assert_array_equal(path.key_times, times)


def test_chord_and_centripetal_timing_over_a_duration():
    poses, _ = _fixed_keys()
    keys = Keyframes.from_poses(poses)
    d = _distances("lie", poses, 1.0)
    path = interpolate(keys, frames=30, timing="chord", duration=9.0, length_scale=1.0)
    np.testing.assert_allclose(path.key_times, np.concatenate([[0.0], np.cumsum(9.0 * d / d.sum())]), rtol=0, atol=1e-12)


def test_timing_needs_keys_that_move():
    """A repeated key (distance exactly 0) gets no time under chord/centripetal timing: an error."""
    poses = np.stack([pose_matrix(np.eye(3), [0.0, 0.0, 0.0]), pose_matrix(np.eye(3), [1.0, 0.0, 0.0]),
                      pose_matrix(np.eye(3), [1.0, 0.0, 0.0]), pose_matrix(np.eye(3), [3.0, 0.0, 0.0])])
    keys = Keyframes.from_poses(poses, times=[0.0, 1.0, 2.0, 3.0])
    for timing in ("chord", "centripetal"):
        with pytest.raises(InputError, match="keyframes 1 and 2 are the same pose"):
            interpolate(keys, frames=20, timing=timing, length_scale=1.0)
    interpolate(keys, frames=20, timing="uniform", curve="piecewise")


@pytest.mark.parametrize("method", METHODS)
def test_repeated_turning_key_is_refused_under_chord_timing(method):
    """The same check with keys that turn: the repeated key's distance must come out exactly 0
    (a rounding-sized distance would slip through the check and give its leg ~1e-16 s)."""
    poses, times = _fixed_keys()
    repeated = np.concatenate([poses[:3], poses[2:3], poses[3:]])
    keys = Keyframes.from_poses(repeated, times=np.append(times, 6.0))
    for timing in ("chord", "centripetal"):
        with pytest.raises(InputError, match="keyframes 2 and 3 are the same pose"):
            quiet(interpolate, keys, frames=20, timing=timing, method=method)


def test_scale_pitfall_metres_to_millimetres():
    """docs/math.md section 5.1: converting metres to mm with L scaled too leaves the centripetal fractions alone;
    with L fixed they move."""
    poses, times = _fixed_keys()
    mm = poses.copy()
    mm[:, :3, 3] *= 1000.0

    def fractions(p, length_scale):
        kt = interpolate(Keyframes.from_poses(p, times=times), frames=10, timing="centripetal", length_scale=length_scale).key_times
        return (kt - kt[0]) / (kt[-1] - kt[0])

    metres = fractions(poses, 1.5)
    np.testing.assert_allclose(fractions(mm, 1500.0), metres, rtol=0, atol=1e-12)
    assert np.abs(fractions(mm, 1.5) - metres).max() > 1e-3
    # the default length scale scales with the scene, so the default fractions do not move
    np.testing.assert_allclose(fractions(mm, None), fractions(poses, None), rtol=0, atol=1e-12)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf, -np.inf])
def test_length_scale_must_be_positive(bad):
    poses, times = _fixed_keys()
    with pytest.raises(InputError, match="length_scale must be a positive number"):
        interpolate(Keyframes.from_poses(poses, times=times), frames=10, timing="chord", length_scale=bad)


@settings(max_examples=20, deadline=None)
@given(keys=key_sets)
def test_default_length_scale_comes_from_the_keys(keys):
    """median |dC| / median theta over the keys' steps, and it is what interpolate uses."""
    poses, times = keys
    distance = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=-1)
    theta = np.array([np.linalg.norm(Rotation.from_matrix(a[:3, :3].T @ b[:3, :3]).as_rotvec()) for a, b in zip(poses[:-1], poses[1:])])
    expected = np.median(distance) / np.median(theta)
    assert default_length_scale(poses) == pytest.approx(expected, rel=1e-12)
    k = Keyframes.from_poses(poses, times=times)
    implicit = interpolate(k, frames=10, timing="chord").key_times
    explicit = interpolate(k, frames=10, timing="chord", length_scale=expected).key_times
    np.testing.assert_allclose(implicit, explicit, rtol=0, atol=1e-12)


def test_default_length_scale_falls_back_without_turns_or_moves():
    pans = np.stack([pose_matrix(rot("y", 0.4 * k), [1.0, 2.0, 3.0]) for k in range(4)])
    dollies = np.stack([pose_matrix(np.eye(3), [k, 0.0, 0.0]) for k in range(4)])
    assert default_length_scale(pans) == 1.0 and default_length_scale(dollies) == 1.0
    # a mix of pure pans and pure dollies: neither 0 nor infinity
    mixed = np.stack([pose_matrix(np.eye(3), [0, 0, 0]), pose_matrix(np.eye(3), [2.0, 0, 0]),
                      pose_matrix(rot("y", 0.5), [2.0, 0, 0]), pose_matrix(rot("y", 0.5), [5.0, 0, 0])])
    assert default_length_scale(mixed) == pytest.approx(2.5 / 0.5)


# ---------------------------------------------------------------------------------------------
# --speed constant


def _arc_steps(method, evaluate, times, length_scale, sub=16):
    """Per-frame step lengths measured along the curve: each frame step split in ``sub``."""
    fine = np.concatenate([np.linspace(a, b, sub + 1)[:-1] for a, b in zip(times[:-1], times[1:])] + [times[-1:]])
    poses = evaluate(fine)
    if method == "lie":
        xi = relative_twists(poses)
        chords = np.sqrt(length_scale**2 * np.sum(xi[:, 3:] ** 2, -1) + np.sum(xi[:, :3] ** 2, -1))
    else:
        chords = _solver_steps(method, poses, length_scale)
    return chords.reshape(len(times) - 1, sub).sum(axis=1)


@pytest.mark.parametrize("curve", SMOOTH)
@pytest.mark.parametrize("method", METHODS)
@FEW
@given(keys=key_sets)
def test_constant_speed_step_lengths_are_uniform(method, curve, keys):
    """Coefficient of variation of the per-frame step, in the solver's metric and length scale,
    below 1e-3 with 400 and 5000 frames; the clock uniform; the keys passed at key_times.

    The step is measured along the curve (16 chords per frame step): a frame's chord alone is
    shorter than the arc where the curve bends sharply within one step (a Catmull-Rom near a
    cusp loses 2% on one step at 400 frames), which is geometry, not timing. At 5000 frames the
    frames' chords themselves are measured."""
    poses, times = keys
    k = Keyframes.from_poses(poses, times=times)
    length_scale = default_length_scale(poses)
    opts = dict(method=method, curve=curve, length_scale=length_scale)
    natural = quiet(interpolate, k, frames=400, **opts)
    for frames in (400, 5000):
        path = quiet(interpolate, k, frames=frames, speed="constant", **opts)
        assert len(path) == frames
        clock_times = np.linspace(times[0], times[-1], frames)
        clock_times[-1] = times[-1]
        np.testing.assert_array_equal(path.times, clock_times)
        if frames == 400:
            arcs = _arc_steps(method, lambda t: quiet(interpolate, k, times=t, speed="constant", **opts).poses, path.times, length_scale)
            assert arcs.std() / arcs.mean() < 1e-3
        else:
            assert _cv(method, path, length_scale) < 1e-3
        at_keys = quiet(interpolate, k, times=path.key_times, speed="constant", **opts)
        np.testing.assert_allclose(at_keys.poses, poses, rtol=0, atol=1e-6 * (1 + np.abs(poses).max()))
        assert path.key_times[0] == times[0] and path.key_times[-1] == times[-1]
        assert np.all(np.diff(path.key_times) > 0)
    # it does something: the natural timing is far from uniform
    assert _cv(method, natural, length_scale) > 1e-2


def _chart(reference, poses, length_scale):
    """``(dC, L phi)`` from ``reference`` to ``poses`` (projected rotations for linear)."""
    rotation = so3.project(reference[:, :3, :3])
    phi = so3.log(np.swapaxes(rotation, -1, -2) @ so3.project(poses[:, :3, :3]))
    return np.concatenate([poses[:, :3, 3] - reference[:, :3, 3], length_scale * phi], -1)


def _map_back(natural, retimed, t0, t1, length_scale):
    """For every re-timed pose, the motion time tau at which the natural curve passes through it
    (arc length on a dense grid for the first guess, then Gauss-Newton on the chart distance),
    and the remaining distance."""
    grid = np.linspace(t0, t1, 20001)
    dense = natural(grid)
    steps = np.linalg.norm(_chart(dense[:-1], dense[1:], length_scale), axis=-1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    tau = np.interp((retimed.times - t0) / (t1 - t0) * s[-1], s, grid)
    eps = 1e-6 * (t1 - t0)
    n = len(tau)
    for _ in range(5):
        lo, hi = np.clip(tau - eps, t0, t1), np.clip(tau + eps, t0, t1)
        poses = natural(np.concatenate([tau, lo, hi]))
        x = _chart(retimed.poses, poses[:n], length_scale)
        dx = (_chart(retimed.poses, poses[2 * n:], length_scale) - _chart(retimed.poses, poses[n:2 * n], length_scale)) / (hi - lo)[:, None]
        tau = np.clip(tau - np.einsum("ij,ij->i", x, dx) / np.einsum("ij,ij->i", dx, dx), t0, t1)
    residual = np.linalg.norm(_chart(retimed.poses, natural(tau), length_scale), axis=-1)
    return tau, residual


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=4, deadline=None)
@given(keys=key_sets)
def test_constant_speed_keeps_the_curve(method, curve, keys):
    """Every re-timed frame is the natural curve at some motion time (found by root finding), to
    1e-9; those motion times increase."""
    poses, times = keys
    k = Keyframes.from_poses(poses, times=times)
    length_scale = default_length_scale(poses)
    opts = dict(method=method, curve=curve, length_scale=length_scale)
    retimed = quiet(interpolate, k, frames=400, speed="constant", **opts)
    natural = lambda tau: quiet(interpolate, k, times=tau, **opts).poses  # noqa: E731
    tau, residual = _map_back(natural, retimed, times[0], times[-1], length_scale)
    if curve == "piecewise":  # Gauss-Newton's central difference straddles a kink: leave those frames
        residual = residual[np.min(np.abs(tau[:, None] - times[None, :]), axis=1) > 1e-4 * (times[-1] - times[0])]
    assert residual.max() < 1e-9 * (1 + np.abs(poses[:, :3, 3]).max())
    assert np.all(np.diff(tau) > 0)
    assert tau[0] == times[0] and tau[-1] == times[-1]


def test_constant_speed_piecewise_is_uniform_between_kinks():
    """A kinked curve's chord across a kink is shorter than the arc, so only the steps that do not
    straddle a key count; those are uniform."""
    poses, times = _fixed_keys()
    k = Keyframes.from_poses(poses, times=times)
    length_scale = default_length_scale(poses)
    path = interpolate(k, frames=1000, curve="piecewise", speed="constant", length_scale=length_scale)
    xi = relative_twists(path.poses)
    steps = np.sqrt(length_scale**2 * np.sum(xi[:, 3:] ** 2, -1) + np.sum(xi[:, :3] ** 2, -1))
    straddles = np.zeros(len(steps), dtype=bool)
    for t in path.key_times[1:-1]:
        straddles[np.searchsorted(path.times, t) - 1] = True
    clean = steps[~straddles]
    assert clean.std() / clean.mean() < 1e-3


def test_constant_speed_refuses_holds_and_stops():
    poses, times = _fixed_keys()
    held = Keyframes.from_poses(poses, holds=[0.0, 0.0, 1.0, 0.0, 0.0])
    with pytest.raises(InputError, match="speed=\"constant\".*keyframe 2's 'hold'"):
        interpolate(held, frames=50, speed="constant")
    stopped = Keyframes.from_poses(np.stack([poses[0], poses[0]]))
    with pytest.raises(InputError, match="speed=.constant. needs a camera that keeps moving"):
        interpolate(stopped, frames=50, speed="constant")
    with pytest.raises(InputError, match="unknown speed"):
        interpolate(Keyframes.from_poses(poses), frames=5, speed="fast")


def test_constant_speed_on_a_loop_is_periodic():
    """A loop re-timed: uniform step lengths all round, seam included; ends on the first key."""
    poses, times = _fixed_keys()
    k = Keyframes.from_poses(poses, times=times)
    length_scale = default_length_scale(poses)
    for curve in SMOOTH:
        path = interpolate(k, frames=800, curve=curve, loop=True, speed="constant", length_scale=length_scale)
        np.testing.assert_array_equal(path.poses[-1], poses[0])
        assert _cv("lie", path, length_scale) < 1e-3
        at_keys = interpolate(k, times=path.key_times, curve=curve, loop=True, speed="constant", length_scale=length_scale)
        np.testing.assert_allclose(at_keys.poses, np.concatenate([poses, poses[:1]]), rtol=0, atol=1e-6 * 10)


# ---------------------------------------------------------------------------------------------
# --ease


def test_ease_functions():
    """smooth = 3u^2 - 2u^3 is C1 against the rest before and after it (zero speed, acceleration
    jumps by 6); smoother = 6u^5 - 15u^4 + 10u^3 is C2 (zero speed and acceleration). Both keep
    the ends, increase, and unease inverts them."""
    start, end = -1.0, 3.0
    span = end - start
    grid = np.linspace(start, end, 4001)
    assert clock.ease(grid, start, end, "none") is grid
    for kind, acceleration in (("smooth", 6.0), ("smoother", 0.0)):
        bent = clock.ease(grid, start, end, kind)
        assert bent[0] == start and bent[-1] == end
        assert np.all(np.diff(bent) > 0)
        u = (grid - start) / span
        expected = u * u * (3 - 2 * u) if kind == "smooth" else u**3 * (u * (6 * u - 15) + 10)
        np.testing.assert_allclose(bent, start + span * expected, rtol=0, atol=1e-14)
        for h in (1e-3, 1e-4):
            for edge, sign in ((start, 1.0), (end, -1.0)):
                f = lambda t: clock.ease(np.clip(np.asarray(t, dtype=float), start, end), start, end, kind)  # noqa: E731
                inside = (f(edge + sign * h) - f(edge)) / (sign * h)  # one-sided speed inside
                assert abs(inside) < 4 * h / span  # -> 0 with h (C1 against the rest)
                second = (f(edge + 2 * sign * h) - 2 * f(edge + sign * h) + f(edge)) / h**2
                assert second * span == pytest.approx(acceleration * sign, abs=100 * h / span)
        back = clock.unease(bent, start, end, kind)
        middle = (u > 0.05) & (u < 0.95)
        np.testing.assert_allclose(back[middle], grid[middle], rtol=0, atol=1e-12)
        # at the flat ends the inverse is ill-conditioned (and is a table plus one Newton step): the
        # clock reads right to 1e-13 even where the time itself is only good to 1e-7
        np.testing.assert_allclose(back, grid, rtol=0, atol=1e-7)
        np.testing.assert_allclose(clock.ease(back, start, end, kind), bent, rtol=0, atol=1e-11)
        assert back[0] == start and back[-1] == end
    with pytest.raises(InputError, match="unknown ease"):
        clock.ease(grid, start, end, "bounce")


def _distance(a, b, length_scale=1.0):
    x = se3.log(se3.inverse(a) @ b)
    return float(np.sqrt(length_scale**2 * x[3:] @ x[3:] + x[:3] @ x[:3]))


@pytest.mark.parametrize("ease,order", list(zip(EASES, (1, 2, 3), strict=True)))
@pytest.mark.parametrize("curve", CURVES)
def test_ease_starts_and_stops_with_zero_velocity(curve, ease, order):
    """The distance covered in the first (and last) h seconds shrinks like h^order: the speed at the
    ends goes to 0 for smooth (h^2) and smoother (h^3), not without an ease (h)."""
    poses, times = _fixed_keys()
    k = Keyframes.from_poses(poses, times=times)
    path = interpolate(k, frames=200, curve=curve, ease=ease)
    np.testing.assert_array_equal(path.poses[[0, -1]], poses[[0, -1]])
    assert path.times[0] == 0.0 and path.times[-1] == 4.5
    for edge, sign, key in ((0.0, 1.0, poses[0]), (4.5, -1.0, poses[-1])):
        d = np.array([_distance(key, interpolate(k, times=np.array([edge + sign * h]), curve=curve, ease=ease).poses[0])
                      for h in (1e-2, 1e-3)])
        ratio = d[1] / d[0]  # ~ 10^-order
        assert 10.0**-order * 0.7 < ratio < 10.0**-order * 1.4, (ratio, d)
    # the keys are passed at the reported (eased) key times
    at_keys = interpolate(k, times=path.key_times, curve=curve, ease=ease)
    np.testing.assert_allclose(at_keys.poses, poses, rtol=0, atol=1e-9)
    if ease != "none":
        assert np.abs(path.key_times[1:-1] - times[1:-1]).max() > 1e-2


# ---------------------------------------------------------------------------------------------
# Holds


def _held_keys(times=True):
    poses, key_times = _fixed_keys()
    holds = np.array([0.0, 0.6, 0.0, 0.3, 0.4])
    return poses, (key_times if times else None), holds


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_hold_rests_at_the_key(method, curve):
    poses, times, holds = _held_keys()
    keys = Keyframes.from_poses(poses, times=times, holds=holds)
    path = quiet(interpolate, keys, fps=50, method=method, curve=curve)
    np.testing.assert_array_equal(path.key_times, times)
    assert path.times[-1] == pytest.approx(times[-1] + holds[-1], abs=1e-12)  # the last key holds too
    for k in np.flatnonzero(holds):
        inside = (path.times >= times[k]) & (path.times <= times[k] + holds[k])
        assert inside.sum() >= 10
        np.testing.assert_array_equal(path.poses[inside], np.broadcast_to(poses[k], path.poses[inside].shape))
        # explicitly at the hold's two ends
        ends = quiet(interpolate, keys, times=np.array([times[k], times[k] + holds[k]]), method=method, curve=curve)
        np.testing.assert_array_equal(ends.poses, np.stack([poses[k], poses[k]]))
    # and it moves again right after
    after = quiet(interpolate, keys, times=times[[1, 3]] + holds[[1, 3]] + 1e-3, method=method, curve=curve)
    assert np.abs(after.poses - poses[[1, 3]]).max() > 1e-9


def _speed(keys, t, delta, **opts):
    p = quiet(interpolate, keys, times=np.array([t - delta, t + delta]), **opts).poses
    return _distance(p[0], p[1]) / (2 * delta)


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_motion_into_and_out_of_a_hold_is_smooth(method, curve):
    """The camera slows to a stop: the speed h before the hold (and h after it) is small and
    shrinks like h, so the velocity goes to zero continuously."""
    poses, times, holds = _held_keys()
    keys = Keyframes.from_poses(poses, times=times, holds=holds)
    opts = dict(method=method, curve=curve)
    mean = _distance(poses[0], poses[1]) / (times[1] - times[0])
    for k in (1, 3):
        for edge, sign in ((times[k], -1.0), (times[k] + holds[k], 1.0)):
            speeds = [_speed(keys, edge + sign * h, h / 100, **opts) for h in (1e-2, 1e-3)]
            assert speeds[1] < 0.05 * mean
            assert 0.07 < speeds[1] / speeds[0] < 0.14, (k, edge, speeds)


def test_piecewise_eases_into_and_out_of_a_hold():
    """piecewise's legs ease at a held key (s + s^2 - s^3 arriving, 2 s^2 - s^3 leaving): the speed
    falls to zero there like h, and is the leg's mean speed at its other end."""
    poses, times, holds = _held_keys()
    keys = Keyframes.from_poses(poses, times=times, holds=holds)
    leg = times[1] - times[0]
    mean = _distance(poses[0], poses[1]) / leg
    for h in (1e-2, 1e-3):
        before = _speed(keys, times[1] - h, 1e-6, curve="piecewise")
        after = _speed(keys, times[1] + holds[1] + h, 1e-6, curve="piecewise")
        # d/dt of s + s^2 - s^3 at s = 1 - h/leg is (1 + 2s - 3s^2)/leg ~ 4 h / leg^2 (times the length)
        assert before == pytest.approx(mean * 4 * h / leg, rel=0.05)
        assert after < 10 * mean * h / (times[2] - times[1] - holds[1])
    start = _speed(keys, times[0] + 1e-4, 1e-6, curve="piecewise")
    assert start == pytest.approx(mean, rel=1e-3)  # the leg's other end: its mean speed, a corner


def test_hold_overlapping_the_next_key_is_an_error_naming_it():
    poses, _, _ = _held_keys()
    times = [0.0, 1.0, 2.0, 3.0, 4.0]
    keys = Keyframes.from_poses(poses, times=times, holds=[0.0, 0.0, 1.5, 0.0, 0.0])
    with pytest.raises(InputError, match=r"keyframe 2 holds 1\.5 s from time 2, which does not end before keyframe 3's time 3"):
        interpolate(keys, frames=10)
    # a hold that ends exactly at the next key's time leaves that leg no time either
    exact = Keyframes.from_poses(poses, times=times, holds=[0.0, 0.0, 1.0, 0.0, 0.0])
    with pytest.raises(InputError, match="keyframe 2 holds 1 s from time 2, which does not end before keyframe 3's time 3"):
        interpolate(exact, frames=10)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_hold_ending_at_the_next_key_in_decimal_is_an_error():
    """The decimal version of the exact case above: 3.1 - 2.3 - 0.8 is 9e-16 in floats."""
    poses, times, _ = _held_keys()  # times 0, 1, 2.3, 3.1, 4.5
    keys = Keyframes.from_poses(poses, times=times, holds=[0.0, 0.0, 0.8, 0.0, 0.0])
    try:
        path = interpolate(keys, fps=10)
    except InputError as error:
        assert "keyframe 2 holds 0.8 s from time 2.3" in str(error)
        return
    assert np.all(np.isfinite(path.poses)), "NaN frames"
    raise AssertionError("a hold ending at the next key's time was accepted")


def test_holds_without_times_add_to_the_duration_and_fit_a_given_one():
    poses, _, holds = _held_keys(times=False)
    keys = Keyframes.from_poses(poses, holds=holds)
    path = interpolate(keys, fps=10)
    np.testing.assert_allclose(path.key_times, np.concatenate([[0.0], np.cumsum(1.0 + holds[:-1])]), rtol=0, atol=1e-12)
    assert path.times[-1] == pytest.approx(4 + holds.sum(), abs=1e-12)
    fitted = interpolate(keys, fps=10, duration=10.0)
    assert fitted.times[-1] == pytest.approx(10.0, abs=1e-12)
    legs = (10.0 - holds.sum()) / 4
    np.testing.assert_allclose(fitted.key_times, np.concatenate([[0.0], np.cumsum(legs + holds[:-1])]), rtol=0, atol=1e-12)
    with pytest.raises(InputError, match="the holds take 1.3 s, leaving no time to move in duration=1"):
        interpolate(keys, fps=10, duration=1.0)
    exact = Keyframes.from_poses(poses, holds=[0.0, 0.5, 0.0, 0.25, 0.25])
    with pytest.raises(InputError, match="the holds take 1 s, leaving no time to move in duration=1"):
        interpolate(exact, fps=10, duration=1.0)


def test_holds_filling_the_duration_in_decimal_are_an_error():
    poses, _, holds = _held_keys(times=False)  # holds 0.6, 0.3, 0.4: 1.3 s
    keys = Keyframes.from_poses(poses, holds=holds)
    with pytest.raises(InputError, match="leaving no time to move"):
        interpolate(keys, fps=10, duration=1.3)


def test_negative_hold_is_refused():
    poses, times, _ = _held_keys()
    with pytest.raises(InputError, match="keyframe 1.*negative"):
        Keyframes.from_poses(poses, times=times, holds=[0.0, -0.5, 0.0, 0.0, 0.0])


# ---------------------------------------------------------------------------------------------
# Through the CLI

HELD_YAML = KEYS_YAML.replace("look_at: [0, 0.5, 0]}", "look_at: [0, 0.5, 0], hold: 0.5}")


def _table(text):
    lines = [line for line in text.strip().splitlines() if not line.startswith("#")]  # the axes comment
    return np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


@pytest.mark.parametrize("args", [
    ["--timing", "centripetal", "--length-scale", "2"],
    ["--timing", "chord"],
    ["--timing", "uniform"],
    ["--speed", "constant"],
    ["--speed", "constant", "--curve", "c2", "--length-scale", "3"],
    ["--ease", "smoother"],
    ["--ease", "smooth", "--duration", "6"],
])
def test_cli_timing_options(cli, write_keys, args):
    text = KEYS_YAML if "--duration" not in args else "\n".join(
        line.replace("time: 0.0, ", "").replace("time: 1.5, ", "").replace("time: 2.5, ", "").replace("time: 4.0, ", "")
        for line in KEYS_YAML.splitlines())
    result = cli("interp", str(write_keys(text)), "-n", "60", *args)
    assert result.exit_code == 0, result.stderr
    table = _table(result.stdout)
    assert len(table) == 60
    end = 6.0 if "--duration" in args else 4.0
    np.testing.assert_allclose(table[:, 1], np.linspace(0.0, end, 60), rtol=0, atol=1e-12)  # the clock is uniform
    np.testing.assert_allclose(table[[0, -1], 2:5], [[5, 1.5, 0], [0, 1.5, 6]], rtol=0, atol=1e-12)


def test_cli_hold(cli, write_keys):
    result = cli("interp", str(write_keys(HELD_YAML)), "--fps", "10")
    assert result.exit_code == 0, result.stderr
    table = _table(result.stdout)
    resting = (table[:, 1] >= 1.5) & (table[:, 1] <= 2.0)
    assert resting.sum() == 6
    np.testing.assert_array_equal(table[resting, 2:], np.broadcast_to(table[resting][0, 2:], table[resting, 2:].shape))


@pytest.mark.parametrize("yaml,args,message", [
    ("held", ["--speed", "constant"], "--speed constant keeps the camera moving, so it cannot rest at keyframe 1's 'hold'"),
    ("plain", ["--length-scale", "0", "--timing", "chord"], "not in the range x>0.0"),
    ("plain", ["--timing", "arc"], "arc"),
    ("plain", ["--ease", "bounce"], "bounce"),
    ("plain", ["--speed", "fast"], "fast"),
    ("overlap", [], "keyframe 1 holds 1.5 s from time 1.5"),
])
def test_cli_bad_timing_exits_2(cli, write_keys, yaml, args, message):
    text = {"held": HELD_YAML, "plain": KEYS_YAML, "overlap": KEYS_YAML.replace("look_at: [0, 0.5, 0]}", "look_at: [0, 0.5, 0], hold: 1.5}")}[yaml]
    result = cli("interp", str(write_keys(text)), "-n", "10", *args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr + result.stdout
