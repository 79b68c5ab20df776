"""Properties of camlie.se3: exp/log, inverse, the left Jacobian V, and the batched geodesic.

Oracles: scipy.linalg.expm / logm of the 4x4 twist matrix, numpy's general inverse, and
expm of the 6x6 block matrix [[Phi, I], [0, 0]] whose top-right block is V = sum Phi^k/(k+1)!.
Tolerances are 1e-12 times ``1 + max |entry|`` (translations go up to ~100): measured errors are
below 5e-15 of that scale, for expm and logm too (theta < 3 for logm, whose principal log is
ill-conditioned as an eigenvalue pair approaches -1).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie import se3, so3
from tests.strategies import PI, pose_matrix, poses, rotvecs, scale, translations, twist_matrix, twists

TOL = 1e-12
FAST = settings(max_examples=150, deadline=None)


def _assert_close(actual, expected, tol=TOL, *, ref=None):
    ref = expected if ref is None else ref
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale(ref))


# ---------------------------------------------------------------------------------------------
# exp / log


@FAST
@given(poses())
def test_exp_of_log_is_identity_up_to_pi(p):
    xi = se3.log(p)
    assert np.linalg.norm(xi[3:]) <= PI + 1e-15
    _assert_close(se3.exp(xi), p)


@FAST
@given(twists(max_angle=PI - 1e-6))
def test_log_of_exp_is_identity_below_pi(xi):
    _assert_close(se3.log(se3.exp(xi)), xi)


@FAST
@given(translations(), rotvecs(min_angle=PI, max_angle=PI))
def test_log_of_exp_at_exactly_pi_is_one_of_the_two_screws(rho, phi):
    """At pi the log is set-valued: compare through exp (docs/math.md section 1.2)."""
    xi = np.concatenate([rho, phi])
    back = se3.log(se3.exp(xi))
    assert abs(np.linalg.norm(back[3:]) - PI) < 1e-12
    _assert_close(se3.exp(back), se3.exp(xi))


@FAST
@given(twists())
def test_exp_matches_scipy_expm(xi):
    _assert_close(se3.exp(xi), scipy.linalg.expm(twist_matrix(xi)))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # logm's norm estimator, on subnormal entries
@settings(max_examples=80, deadline=None)
@given(twists(max_angle=3.0))
def test_log_matches_scipy_logm(xi):
    t = se3.exp(xi)
    principal = scipy.linalg.logm(t)
    assert np.abs(np.imag(principal)).max() < 1e-12
    _assert_close(twist_matrix(se3.log(t)), np.real(principal), ref=t)


@settings(max_examples=30, deadline=None)
@given(st.lists(twists(), min_size=1, max_size=6))
def test_exp_and_log_batch_equals_single(xis):
    xis = np.array(xis)
    batch = se3.exp(xis)
    logs = se3.log(batch)
    for i, xi in enumerate(xis):
        np.testing.assert_array_equal(batch[i], se3.exp(xi))
        np.testing.assert_array_equal(logs[i], se3.log(batch[i]))


@FAST
@given(twists())
def test_exp_is_rigid_with_exact_bottom_row(xi):
    t = se3.exp(xi)
    np.testing.assert_array_equal(t[3], [0.0, 0.0, 0.0, 1.0])
    assert so3.orthonormality_error(t[:3, :3]) < TOL
    assert abs(np.linalg.det(t[:3, :3]) - 1.0) < TOL


@FAST
@given(rotvecs(min_angle=PI - 1e-9, max_angle=PI), translations())
def test_twist_with_either_sign_at_pi_reaches_the_translation(phi, t):
    """se3.twist(phi, t) is the log with the rotation vector chosen by the caller; at a tie the
    other sign, turned 2 pi - theta the other way (|phi| slightly over pi), is the same rotation."""
    theta = np.linalg.norm(phi)
    for chosen in (phi, -phi / theta * (2 * PI - theta)):
        xi = se3.twist(chosen, t)
        np.testing.assert_array_equal(xi[3:], chosen)
        _assert_close(se3.exp(xi), pose_matrix(so3.exp(phi), t))


# ---------------------------------------------------------------------------------------------
# inverse, compose


@FAST
@given(poses())
def test_inverse(p):
    inv = se3.inverse(p)
    _assert_close(inv @ p, np.eye(4), ref=p)
    _assert_close(p @ inv, np.eye(4), ref=p)
    _assert_close(inv, np.linalg.inv(p), ref=p)
    np.testing.assert_array_equal(inv[3], [0.0, 0.0, 0.0, 1.0])


@FAST
@given(st.lists(poses(), min_size=1, max_size=5))
def test_inverse_and_compose_batch(ps):
    ps = np.array(ps)
    inv = se3.inverse(ps)
    for i in range(len(ps)):
        np.testing.assert_array_equal(inv[i], se3.inverse(ps[i]))
    np.testing.assert_array_equal(se3.compose(ps[:, :3, :3], ps[:, :3, 3]), ps)


# ---------------------------------------------------------------------------------------------
# Left Jacobian V


def _v_by_expm(phi):
    """V = sum Phi^k/(k+1)! as the top-right block of expm([[Phi, I], [0, 0]])."""
    block = np.zeros((6, 6))
    block[:3, :3] = so3.hat(phi)
    block[:3, 3:] = np.eye(3)
    return scipy.linalg.expm(block)[:3, 3:]


# Twists at a 180-degree tie can turn up to 2 pi - theta, just over pi: include up to pi + 1e-3.
@FAST
@given(rotvecs(max_angle=PI + 1e-3))
def test_left_jacobian_times_its_inverse_is_identity(phi):
    v, v_inv = se3.left_jacobian(phi), se3.left_jacobian_inverse(phi)
    np.testing.assert_allclose(v @ v_inv, np.eye(3), rtol=0, atol=TOL)
    np.testing.assert_allclose(v_inv @ v, np.eye(3), rtol=0, atol=TOL)
    np.testing.assert_allclose(v, _v_by_expm(phi), rtol=0, atol=TOL)


@FAST
@given(rotvecs(), translations())
def test_exp_translation_is_v_rho(phi, rho):
    t = se3.exp(np.concatenate([rho, phi]))
    _assert_close(t[:3, 3], se3.left_jacobian(phi) @ rho, ref=rho)
    np.testing.assert_allclose(se3.left_jacobian_inverse(phi) @ t[:3, 3], rho, rtol=0, atol=TOL * scale(rho))


# ---------------------------------------------------------------------------------------------
# geodesic: start[k] @ exp(s xi[k]), through every branch of se3.blend


def _reference(start, xi, s, segment):
    """``start[k] @ exp(s xi[k])`` by the (separately checked) batched exp and a matrix product."""
    return start[segment] @ se3.exp(np.asarray(s)[:, None] * xi[segment])


unit_s = st.floats(0.0, 1.0, allow_nan=False)


@FAST
@given(poses(), twists(), st.lists(unit_s, min_size=1, max_size=20))
def test_geodesic_single_segment_broadcast(p, xi, s):
    """K = 1 without ``segment``: one matrix product of weights and terms."""
    s = np.array(s)
    out = se3.geodesic(p[None], xi[None], s)
    ref = _reference(p[None], xi[None], s, np.zeros(len(s), dtype=int))
    _assert_close(out, ref)
    np.testing.assert_array_equal(out[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(s), 1)))


@FAST
@given(poses(), twists(), st.lists(unit_s, min_size=1, max_size=20))
def test_geodesic_single_segment_with_segment_index(p, xi, s):
    """K = 1 with an explicit all-zero ``segment``."""
    s = np.array(s)
    seg = np.zeros(len(s), dtype=int)
    _assert_close(se3.geodesic(p[None], xi[None], s, seg), _reference(p[None], xi[None], s, seg))


@st.composite
def segment_problems(draw, sorted_runs: bool):
    k = draw(st.integers(2, 5))
    start = np.array([draw(poses()) for _ in range(k)])
    xi = np.array([draw(twists()) for _ in range(k)])
    if sorted_runs:
        # Long runs on each segment: n >= 32 * (number of runs + 1) takes the per-run matmul branch.
        lengths = [draw(st.integers(100, 150)) for _ in range(k)]
        segment = np.repeat(np.arange(k), lengths)
        s = np.concatenate([np.linspace(0.0, 1.0, n) for n in lengths])
    else:
        n = draw(st.integers(1, 40))  # < 64 = 32 * (fewest bounds): the gathered branch
        segment = np.array(draw(st.lists(st.integers(0, k - 1), min_size=n, max_size=n)))
        s = np.array(draw(st.lists(unit_s, min_size=n, max_size=n)))
    return start, xi, s, segment


@settings(max_examples=60, deadline=None)
@given(segment_problems(sorted_runs=False))
def test_geodesic_gathered_unsorted_segments(problem):
    start, xi, s, segment = problem
    out = se3.geodesic(start, xi, s, segment)
    _assert_close(out, _reference(start, xi, s, segment), ref=start)
    np.testing.assert_array_equal(out[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(s), 1)))


@settings(max_examples=25, deadline=None)
@given(segment_problems(sorted_runs=True))
def test_geodesic_long_sorted_runs(problem):
    start, xi, s, segment = problem
    runs = len(np.flatnonzero(np.diff(segment))) + 1
    assert len(s) >= 32 * (runs + 1)  # the per-run branch of se3.blend (its bounds has runs + 1 entries)
    _assert_close(se3.geodesic(start, xi, s, segment), _reference(start, xi, s, segment), ref=start)


def test_geodesic_gathered_in_several_chunks():
    """More than one chunk of gathered samples (se3._CHUNK), with many short runs."""
    rng = np.random.default_rng(7)
    k = 300
    xi = np.concatenate([rng.normal(size=(k, 3)) * 20, rng.normal(size=(k, 3))], 1)
    start = se3.exp(np.concatenate([rng.normal(size=(k, 3)) * 30, rng.normal(size=(k, 3))], 1))
    n = se3._CHUNK + 4321
    segment = rng.integers(0, k, size=n)
    s = rng.uniform(0.0, 1.0, size=n)
    out = se3.geodesic(start, xi, s, segment)
    ref = start[segment] @ se3.exp(s[:, None] * xi[segment])
    np.testing.assert_allclose(out, ref, rtol=0, atol=TOL * scale(start, xi))


@FAST
@given(poses(), twists())
def test_geodesic_ends(p, xi):
    out = se3.geodesic(p[None], xi[None], np.array([0.0, 1.0]))
    np.testing.assert_array_equal(out[0], p)
    _assert_close(out[1], p @ se3.exp(xi))


@pytest.mark.parametrize("n", [0, 1])
def test_geodesic_tiny_sample_counts(n):
    p = se3.exp(np.array([1.0, 2, 3, 0.1, 0.2, 0.3]))
    xi = np.array([[0.5, 0, 0, 0, 0, 1.0], [0, 1.0, 0, 1.0, 0, 0]])
    s, seg = np.full(n, 0.5), np.ones(n, dtype=int)
    out = se3.geodesic(np.stack([p, p]), xi, s, seg)
    assert out.shape == (n, 4, 4)
    if n:
        _assert_close(out[0], p @ se3.exp(0.5 * xi[1]))
