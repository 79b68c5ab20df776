"""The fitted :class:`camlie.CameraSpline`: fitted once, evaluated pointwise, and its closed-form
derivatives.

- ``spline(t, order=1)`` (the body twist rate ``vee(P^-1 dP/dt)``, translation first) and
  ``order=2`` (its time derivative) agree with central differences of ``spline(t)``'s poses to
  ``1e-6`` relative, for every method x curve, and through every re-timing and orientation mode:
  relative to the largest value of each part (translation, rotation) over the frames, and for
  ``order=2`` at least to the first order's largest divided by the duration (so that a rate that
  is constant, as on ``piecewise``'s screws, is compared with the differences' rounding, not with
  zero). The differences are the five-point stencils (truncation ``~h^4``) with a step
  ``h = 1e-3`` of the path's duration (rounding ``~1e-14 / h^2``, below ``1e-8`` of the sizes),
  at frames at least ``3h`` from the keys (where ``piecewise`` kinks and ``catmull-rom``'s
  acceleration jumps) and from the holds' ends.
- One ``c2`` solve per fitted curve, whatever the options, and none when evaluating (counted).
- Any chunking of the frame times gives the same bytes as the whole path.
"""

from __future__ import annotations

import numpy as np
import pytest

import camlie
import camlie.curves.c2 as c2_module
from camlie import so3
from camlie.keyframes import Keyframes
from camlie.spline import CameraSpline, interpolate
from tests.strategies import CURVES, METHODS, ORIENTS, SPEEDS, quiet, rot

REL = 1e-6
STEP = 1e-3
FLOOR = 1e-2
"""Sizes below this (m/s, rad/s, and per second again: the test scene spans ~10 m over 5 s) count as
this: a part that is exactly zero (a straight ``quaternion`` leg looking along itself) is compared
to 1e-8, above the noise of the differences of ``orient="path"``, whose directions are chords of
``1e-6`` of the motion time (``spline.PATH_STEP``)."""


def keys_through_a_scene(holds: bool = False) -> Keyframes:
    """Five keys aimed at moving targets, turning up to ~100 degrees between keys, uneven legs."""
    positions = np.array([[5.0, 1.5, 0.0], [1.0, 1.0, -5.0], [-4.0, 2.5, -1.0], [-1.0, 1.5, 6.0], [4.0, 0.5, 4.0]])
    targets = np.array([[0.0, 0.0, 0.0], [0.0, 0.5, 0.3], [0.5, 0.0, 1.0], [1.0, 0.2, 0.0], [0.0, 0.4, -0.5]])
    times = np.array([0.0, 1.5, 2.3, 4.0, 5.1])
    spin = np.array([rot("z", a) for a in (0.0, 0.2, -0.3, 0.1, 0.25)])  # rolled: orientations off the look-at
    from camlie.keyframes import look_at_rotations

    rotations = look_at_rotations(positions, targets, np.array([0.0, 1.0, 0.0]), "opengl") @ spin
    poses = np.tile(np.eye(4), (5, 1, 1))
    poses[:, :3, :3], poses[:, :3, 3] = rotations, positions
    hold = np.array([0.0, 0.4, 0.0, 0.0, 0.0]) if holds else None
    if holds:
        times = times + np.array([0.0, 0.0, 0.4, 0.4, 0.4])
    return Keyframes.from_poses(poses, times=times, targets=targets, holds=hold)


def finite_twists(spline: CameraSpline, times: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of the poses: ``vee(P^-1 P')`` and ``vee(P^-1 P'' - (P^-1 P')^2)``,
    with vee the translation column and the skew part's vector (the definition for non-rigid
    ``linear`` too)."""
    far_back, back, here, ahead, far_ahead = (spline(times + k * h).poses for k in (-2, -1, 0, 1, 2))
    inverse = np.linalg.inv(here)
    first = inverse @ (8 * (ahead - back) - (far_ahead - far_back)) / (12 * h)
    second = inverse @ (16 * (ahead + back) - (far_ahead + far_back) - 30 * here) / (12 * h**2) - first @ first
    return tuple(np.hstack([m[:, :3, 3], so3.vee(m[:, :3, :3])]) for m in (first, second))  # type: ignore[return-value]


def away_from(times: np.ndarray, marks: np.ndarray, gap: float) -> np.ndarray:
    return times[np.min(np.abs(times[:, None] - marks[None, :]), axis=1) > gap]


def check_rates(spline: CameraSpline, orders=(1, 2), marks=()) -> None:
    """The spline's rates against central differences of its poses (:func:`finite_twists`), away
    from its keys, holds' ends and ``marks`` (other times where a derivative jumps)."""
    h = STEP * spline.duration
    marks = np.concatenate([spline.key_times, spline.schedule.arrivals + spline.schedule.holds, marks])
    times = away_from(np.linspace(spline.start + 4 * h, spline.end - 4 * h, 157), marks, 3 * h)
    assert len(times) > 100
    expected = finite_twists(spline, times, h)
    for order in orders:
        actual = spline(times, order=order)
        want = expected[order - 1]
        for part in (slice(0, 3), slice(3, 6)):  # translation and rotation, each to its own size
            size = np.abs(want[:, part]).max()
            if order == 2:
                size = max(size, np.abs(expected[0][:, part]).max() / spline.duration)
            size = max(size, FLOOR)
            np.testing.assert_allclose(actual[:, part], want[:, part], rtol=0, atol=REL * size,
                                       err_msg=f"order {order}, {'translation' if part.start == 0 else 'rotation'}")


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_rates_agree_with_central_differences(method, curve):
    check_rates(quiet(CameraSpline, keys_through_a_scene(), method=method, curve=curve))


@pytest.mark.parametrize("options", [
    dict(loop=True), dict(speed="constant"), dict(ease="smoother"), dict(ease="smooth", speed="constant", loop=True),
    dict(timing="centripetal", tension=0.2, bias=-0.3), dict(axes="opencv"), dict(ends="chord"),
], ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()))
@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_rates_through_every_retiming(method, curve, options):
    """Constant speed on a C0 or C1 curve re-times it by a cubic Hermite table in arc length
    (docs/math.md section 5.2), C1 at each of its nodes (4096 a segment): its second derivative
    jumps there, and the differences (over several nodes) average it, so only order 1 is compared."""
    spline = quiet(CameraSpline, keys_through_a_scene(), method=method, curve=curve, **options)
    check_rates(spline, orders=(1, 2) if options.get("speed") != "constant" or curve == "c2" else (1,))


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_rates_with_holds(method, curve):
    spline = quiet(CameraSpline, keys_through_a_scene(holds=True), method=method, curve=curve)
    check_rates(spline)
    resting = np.linspace(1.5, 1.9, 7)[1:-1]  # keyframe 1 holds from 1.5 s to 1.9 s
    assert np.all(spline(resting, order=1) == 0)


@pytest.mark.parametrize("orient", [o for o in ORIENTS if o != "keys"])
@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_rates_of_the_orientation_modes(method, curve, orient):
    spline = quiet(CameraSpline, keys_through_a_scene(), method=method, curve=curve, orient=orient)
    check_rates(spline, orders=(1,) if orient == "path" else (1, 2))
    if orient == "path":
        with pytest.raises(ValueError, match="third derivative"):
            spline(np.array([1.0]), order=2)


def test_rates_are_camera_axes_aware():
    keys = keys_through_a_scene()
    times = np.linspace(0.3, 4.8, 11)
    gl, cv = (CameraSpline(keys, axes=a)(times, order=1) for a in ("opengl", "opencv"))
    np.testing.assert_array_equal(cv, gl * [1, -1, -1, 1, -1, -1])  # the half turn about x
    with pytest.raises(ValueError, match="order must be"):
        CameraSpline(keys)(times, order=3)


@pytest.mark.parametrize("options", [dict(), dict(speed="constant"), dict(orient="path"), dict(orient="target"),
                                     dict(speed="constant", orient="path", loop=True), dict(orient="target", loop=True)],
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "plain")
def test_one_c2_solve_per_fitted_curve(monkeypatch, options):
    """The pose curve is solved once (and the targets' curve once, for ``orient="target"``),
    whatever the options; evaluating, at any order, solves nothing."""
    solves = []
    original = c2_module.rates
    monkeypatch.setattr(c2_module, "rates", lambda method, *a, **k: solves.append(method.name) or original(method, *a, **k))
    spline = quiet(CameraSpline, keys_through_a_scene(), method="lie", curve="c2", **options)
    assert solves == ["lie"] + ["quaternion"] * (options.get("orient") == "target")
    solves.clear()
    times = np.linspace(spline.start, spline.end, 500)
    spline(times), spline.sample(100), spline(times, order=1)
    assert solves == []


def test_compare_fits_once_per_method_and_curve(monkeypatch):
    solves = []
    original = c2_module.rates
    monkeypatch.setattr(c2_module, "rates", lambda method, *a, **k: solves.append(method.name) or original(method, *a, **k))
    quiet(camlie.compare, keys_through_a_scene(), 200, curves=("c2",), speed="constant")
    assert sorted(solves) == sorted(METHODS)


@pytest.mark.parametrize("options", [dict(), dict(speed="constant", ease="smooth"), dict(orient="path", loop=True),
                                     dict(method="linear", orient="target")],
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "plain")
@pytest.mark.parametrize("curve", CURVES)
def test_any_chunking_gives_the_same_frames(curve, options):
    spline = quiet(CameraSpline, keys_through_a_scene(), curve=curve, **options)
    times = spline.frame_times(997)
    whole = quiet(spline, times)
    for size in (1, 7, 500):
        pieces = [quiet(spline, times[lo:lo + size]) for lo in range(0, len(times), size)]
        assert np.array_equal(np.concatenate([p.poses for p in pieces]), whole.poses)
    assert np.array_equal(quiet(interpolate, keys_through_a_scene(), 997, curve=curve, **options).poses, whole.poses)


def test_the_fitted_spline_describes_itself():
    keys = keys_through_a_scene()
    spline = CameraSpline(keys, curve="c2", loop=True, orient="target")
    assert (spline.start, spline.end) == (0.0, spline.schedule.end) and spline.duration == spline.end
    assert spline.end > keys.times[-1]  # the closing leg
    np.testing.assert_array_equal(spline.key_times[:5], keys.times)
    assert repr(spline) == f"CameraSpline(5 keys, 0 to {spline.end:g} s, lie c2, loop, orient target, axes opengl)"
    assert camlie.CameraSpline is CameraSpline and "CameraSpline" in dir(camlie)
    path = spline.sample(fps=24)
    assert path.times[0] == 0.0 and path.times[-1] == spline.end
    np.testing.assert_array_equal(path.poses, spline(path.times).poses)
    for speed in SPEEDS:
        assert len(quiet(CameraSpline, keys, speed=speed).sample(50)) == 50
