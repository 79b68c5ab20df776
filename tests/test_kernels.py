"""The curves' fast kernels evaluate the same curves as their definitions.

- ``catmull-rom`` for ``lie`` and ``quaternion`` (:mod:`camlie.curves.casteljau`, quaternion
  structure of arrays in world coordinates) against De Casteljau's construction as
  :class:`~camlie.curves.catmull_rom.CatmullRom` defines it, written out here with the methods'
  own ``geodesic`` and ``between`` (4x4 matrices, ``se3.log``/``exp``): max abs difference of the
  4x4 poses under 1e-12 over random key sets in every angle regime, open, closed, held and
  Kochanek-Bartels shapes, at random times, the knots and just before them;
- ``exp_at`` of ``lie`` and ``quaternion`` (``c2``'s evaluation, :func:`camlie.soa.exp_at`)
  against the method's ``exp`` by 4x4 matrices (``se3.times_exp`` for ``lie``), angles from 0
  (exactly, and 1e-120) to pi;
- both are chunk invariant: any subset of the frames, in either of the construction's branches
  (a segment's run with scalar constants, short runs gathered), gives the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from camlie import se3
from camlie.curves import Shape, fit_curve
from camlie.curves import casteljau as casteljau_module
from camlie.errors import InputError
from camlie.methods import get_method
from camlie.timing import locate
from tests.strategies import RIGID, pose_lists, quiet, twists

TOLERANCE = 1e-12
"""Max abs difference of the 4x4 poses (centres within 10 m of the origin)."""


def de_casteljau(curve, taus: np.ndarray) -> np.ndarray:
    """The reference: ``CatmullRom``'s construction by the method's 4x4 geodesics and ``between``."""
    method = curve.method
    segment, s = locate(curve.knots, taus)
    level = [method.geodesic(x, leg, s, segment) for x, leg in zip(curve.starts, curve.legs)]
    while len(level) > 1:
        level = [method.between(x, y, s) for x, y in zip(level[:-1], level[1:])]
    return level[0]


def sample_times(knots: np.ndarray, rng: np.random.Generator, count: int = 400) -> np.ndarray:
    """Random times over the knots (sorted, as frames come), the knots and just before each."""
    inside = rng.uniform(knots[0], knots[-1], count)
    return np.sort(np.concatenate([inside, knots, np.nextafter(knots[1:], -np.inf)]))


shapes = st.fixed_dictionaries({
    "closed": st.booleans(),
    "tcb": st.sampled_from([(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (-0.4, 0.3, 0.6), (0.2, -0.5, -0.3)]),
    "held": st.sampled_from(["none", "first", "inner", "all"]),
})


def fitted(method_name: str, poses: np.ndarray, knots: np.ndarray, options: dict):
    method = get_method(method_name)
    points = method.encode(poses)
    count = len(points)
    if options["closed"]:
        points = np.concatenate([points, points[:1]])
        knots = np.append(knots, knots[-1] + 1.3)
    still = {"none": np.zeros(len(points), bool), "first": np.arange(len(points)) == 0,
             "inner": np.arange(len(points)) == count // 2, "all": np.ones(len(points), bool)}[options["held"]]
    if options["closed"]:
        still[-1] = still[0]
    shape = Shape(*options["tcb"], closed=options["closed"], still=still)
    try:
        return quiet(fit_curve, "catmull-rom", method, points, knots, np.array([0.0, 1.0, 0.0]), shape)
    except InputError:  # a control leg of half a turn: refused, whichever evaluation
        assume(False)


@pytest.mark.parametrize("method_name", RIGID)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(poses=pose_lists(3, 6, max_step_angle=2.5, max_translation=10.0), options=shapes, seed=st.integers(0, 2**32 - 1))
def test_catmull_rom_is_de_casteljaus_construction(method_name, poses, options, seed):
    rng = np.random.default_rng(seed)
    knots = np.cumsum(np.concatenate([[rng.uniform(-3, 3)], rng.uniform(0.3, 2.0, len(poses) - 1)]))
    curve = fitted(method_name, poses, knots, options)
    assert curve._construction is not None
    taus = sample_times(curve.knots, rng)
    assert np.max(np.abs(curve(taus) - de_casteljau(curve, taus))) < TOLERANCE


@pytest.mark.parametrize("method_name", RIGID)
def test_catmull_rom_through_many_keys_in_both_branches(method_name):
    """100 keys turning up to ~1.5 rad a step (one exactly still, one pure translation) with 60,000
    frames (240 to 960 a segment: runs with scalar constants and gathered ones in one call) and
    3,000 (short runs only, gathered)."""
    rng = np.random.default_rng(5)
    steps = [se3.exp(np.concatenate([rng.normal(size=3), rng.normal(size=3) * rng.uniform(0, 0.6)])) for _ in range(99)]
    steps[10] = np.eye(4)
    steps[20][:3, :3] = np.eye(3)
    poses = np.array(_chain(steps))
    knots = np.cumsum(np.concatenate([[0.0], rng.uniform(0.5, 2.0, 99)]))
    curve = fitted(method_name, poses, knots, {"closed": False, "tcb": (0.0, 0.0, 0.0), "held": "none"})
    for count in (60_000, 3_000):
        taus = np.linspace(knots[0], knots[-1], count)
        runs = np.bincount(locate(knots, taus)[0])
        assert runs.min() < casteljau_module.RUN and (runs.max() >= casteljau_module.RUN) == (count > 50_000)
        whole = curve(taus)
        assert np.max(np.abs(whole - de_casteljau(curve, taus))) < TOLERANCE
        picked = np.sort(rng.choice(count, 777, replace=False))
        assert np.array_equal(curve(taus[picked]), whole[picked])  # any subset: the same bits
        for size in (1, 5, casteljau_module.RUN + 3):
            parts = [curve(taus[lo : lo + size]) for lo in range(0, 4 * casteljau_module.RUN, size)]
            assert np.array_equal(np.concatenate(parts)[: 4 * casteljau_module.RUN], whole[: 4 * casteljau_module.RUN])


def _chain(steps: list[np.ndarray]) -> list[np.ndarray]:
    out = [np.eye(4)]
    for step in steps:
        out.append(out[-1] @ step)
        out[-1][3] = (0.0, 0.0, 0.0, 1.0)
    return out


@pytest.mark.parametrize("method_name", RIGID)
@settings(max_examples=100, deadline=None)
@given(xi=st.lists(twists(max_rho=10.0), min_size=1, max_size=8), seed=st.integers(0, 2**32 - 1))
def test_exp_at_is_exp_of_the_start(method_name, xi, seed):
    """``exp_at`` (quaternions) is the method's ``exp`` by 4x4 matrices at the gathered starts."""
    method = get_method(method_name)
    rng = np.random.default_rng(seed)
    xi = np.array(xi)
    starts = np.array([se3.exp(np.concatenate([rng.normal(size=3) * 3, rng.normal(size=3)])) for _ in range(3)])
    segment = rng.integers(0, 3, len(xi))
    assert np.max(np.abs(method.exp_at(starts, xi, segment) - method.exp(starts[segment], xi))) < TOLERANCE


def test_exp_at_at_angles_zero_tiny_and_half_a_turn():
    xi = np.zeros((6, 6))
    xi[:, :3] = [1.0, -2.0, 0.5]
    xi[1, 3], xi[2, 4], xi[3, 5], xi[4, 3:] = 1e-120, 1e-60, 1e-8, [np.pi, 0.0, 0.0]
    xi[5, 3:] = np.array([1.0, 2.0, -0.7]) / np.linalg.norm([1.0, 2.0, -0.7]) * (np.pi - 1e-9)
    start = se3.exp(np.array([[0.3, -1.0, 2.0, 0.4, -0.2, 0.9]]))
    assert np.max(np.abs(se3.exp_at(start, xi) - se3.times_exp(start, xi))) < TOLERANCE
    assert np.array_equal(se3.exp_at(start, xi)[3], se3.exp_at(start, xi[3:4])[0])
