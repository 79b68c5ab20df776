"""The paper's nine synthetic cases (Fig. 2) as geometry, with two keys.

Each case is a motion ``D`` of the camera from a start camera ``S`` (identity, or a random pose),
given in the start camera's frame: the end key is ``S @ D``. So "translate 50 along X" moves the
camera 50 along its own x axis, and "rotate 90 deg about X" turns it about its own x axis; from the
identity these are the world axes.

The paper interpolates world-to-camera extrinsics ``M`` with ``T = Mt Ms^-1`` and
``M(t) = exp(t log T) Ms``; camlie's lie method on camera-to-world poses gives exactly the inverse
path (docs/math.md section 3.5, inversion), checked here against scipy's expm/logm.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie import se3
from camlie.errors import CamlieWarning, InputError
from camlie.keyframes import Keyframes
from camlie.spline import interpolate
from tests.strategies import METHODS, PI, RIGID, pose_matrix, poses, rigidity_errors, rot, scale

TOL = 1e-12
FRAMES = 21  # odd: frame 10 is the midpoint s = 1/2
MID = FRAMES // 2
EX, EY, EZ = np.eye(3)

CASES = {
    "a": pose_matrix(np.eye(3), 50 * EX),
    "b": pose_matrix(rot("x", PI / 2), 50 * EX),
    "c": pose_matrix(rot("x", PI / 2), 50 * EY),
    "d": pose_matrix(rot("z", PI / 2), np.zeros(3)),
    "e": pose_matrix(np.eye(3), 50 * (EX + EZ)),
    "f": pose_matrix(np.eye(3), 50 * (EX + EY + EZ)),
    "g": pose_matrix(rot("z", PI / 2), 50 * (EY + EZ)),
    "h": pose_matrix(rot("z", PI / 2), 50 * (EX + EY)),
    "i": pose_matrix(rot("z", PI), 50 * (EX + EY + EZ)),
}
TRANSLATIONS = ["a", "e", "f"]
QUARTER_TURNS = ["b", "c", "d", "g", "h"]
S = np.linspace(0.0, 1.0, FRAMES)

starts = st.one_of(st.just(np.eye(4)), poses())
CASE_SETTINGS = settings(max_examples=15, deadline=None)


def keys_of(case, start):
    end = start @ CASES[case]
    end[3] = [0.0, 0.0, 0.0, 1.0]
    return np.stack([start, end])


def run(keys, method, frames=FRAMES, up=(0.0, 1.0, 0.0)):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore" if method == "linear" else "error", CamlieWarning)
        return interpolate(Keyframes.from_poses(keys, up=np.array(up)), frames=frames, method=method)


def close(actual, expected, *refs, tol=TOL):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale(expected, *refs))


# ---------------------------------------------------------------------------------------------
# Every case, every method: keys hit; lie and quaternion rigid


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", [c for c in CASES if c != "i"])
@CASE_SETTINGS
@given(start=starts)
def test_case_keys_and_rigidity(case, method, start):
    keys = keys_of(case, start)
    path = run(keys, method)
    close(path.poses[[0, -1]], keys)
    if method != "linear":
        ortho, det, bottom = rigidity_errors(path.poses)
        assert ortho < TOL and det < TOL and bottom == 0.0


# ---------------------------------------------------------------------------------------------
# Pure translations (a, e, f): straight, evenly spaced, orientation constant, for every method


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("case", TRANSLATIONS)
@CASE_SETTINGS
@given(start=starts)
def test_pure_translation_is_a_straight_even_dolly(case, method, start):
    keys = keys_of(case, start)
    path = run(keys, method)
    c0, c1 = keys[:, :3, 3]
    close(path.positions, c0 + S[:, None] * (c1 - c0), keys)
    close(path.poses[:, :3, :3], np.broadcast_to(start[:3, :3], (FRAMES, 3, 3)))
    steps = np.linalg.norm(np.diff(path.positions, axis=0), axis=1)
    close(steps, np.full(FRAMES - 1, np.linalg.norm(c1 - c0) / (FRAMES - 1)), keys)


# ---------------------------------------------------------------------------------------------
# (b) rotation about X with translation along X: a screw along X, centres on a straight line


@CASE_SETTINGS
@given(start=starts)
def test_case_b_lie_centres_move_straight_along_the_screw_axis(start):
    keys = keys_of("b", start)
    path = run(keys, "lie")
    c0 = start[:3, 3]
    axis = start[:3, :3] @ EX
    close(path.positions, c0 + 50 * S[:, None] * axis, keys)
    # The camera turns about that same axis, evenly: R(s) = R0 Rx(s pi/2).
    close(path.poses[:, :3, :3], start[:3, :3] @ np.array([rot("x", s * PI / 2) for s in S]))


# ---------------------------------------------------------------------------------------------
# (c) rotation about X with translation along Y: no pitch, centres on a circular arc (lie) or the
# chord (quaternion)


def _fixed_axis_point(motion):
    """The point q (with q . x = 0) that a pure rotation about an axis parallel to x keeps fixed:
    (R - I) q = -t, solved independently of camlie."""
    r, t = motion[:3, :3], motion[:3, 3]
    q, *_ = np.linalg.lstsq(r - np.eye(3), -t, rcond=None)
    close(r @ q + t, q, motion)  # really a fixed point: the motion has no pitch
    return q


@CASE_SETTINGS
@given(start=starts)
def test_case_c_lie_centres_on_a_circular_arc(start):
    keys = keys_of("c", start)
    path = run(keys, "lie")
    q = start[:3, :3] @ _fixed_axis_point(CASES["c"]) + start[:3, 3]  # a point of the screw axis
    axis = start[:3, :3] @ EX
    rel = path.positions - q
    radius = 50 / (2 * np.sin(PI / 4))  # chord 50 subtending 90 degrees
    # Coplanar: in the plane through the start centre perpendicular to the axis ...
    close(rel @ axis, np.zeros(FRAMES), keys)
    # ... at constant distance from the axis ...
    close(np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1), np.full(FRAMES, radius), keys)
    # ... and turning evenly along the arc (equal chords).
    steps = np.linalg.norm(np.diff(path.positions, axis=0), axis=1)
    close(steps, np.full(FRAMES - 1, 2 * radius * np.sin(PI / 4 / (FRAMES - 1))), keys)


@CASE_SETTINGS
@given(start=starts)
def test_case_c_quaternion_centres_on_the_chord(start):
    keys = keys_of("c", start)
    path = run(keys, "quaternion")
    c0, c1 = keys[:, :3, 3]
    close(path.positions, c0 + S[:, None] * (c1 - c0), keys)
    # The chord's midpoint is r cos 45 = 25 from the axis, where the lie arc stays at r = 35.36.
    q = start[:3, :3] @ _fixed_axis_point(CASES["c"]) + start[:3, 3]
    lie_mid = run(keys, "lie").positions[MID]
    np.testing.assert_allclose(np.linalg.norm(path.positions[MID] - q), 25.0, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(lie_mid - path.positions[MID]), 50 / (2 * np.sin(PI / 4)) - 25.0, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# linear: the camera shrinks mid-path (Fig. 1(a))


@pytest.mark.parametrize("case", QUARTER_TURNS)
@CASE_SETTINGS
@given(start=starts)
def test_linear_shrinks_the_camera_mid_path(case, start):
    """At the midpoint of a 90-degree turn, the lerped extrinsic's rotation part has singular
    values (1, cos 45, cos 45): it shrinks by 0.707 across the turning axis (so the pose, its
    inverse, grows by 1.414)."""
    keys = keys_of(case, start)
    path = run(keys, "linear")
    sv = np.linalg.svd(path.raw_extrinsics[MID, :3, :3], compute_uv=False)
    np.testing.assert_allclose(sv, [1.0, np.sqrt(0.5), np.sqrt(0.5)], rtol=0, atol=1e-12)
    assert sv[1] < 1 and sv[2] < 1
    np.testing.assert_allclose(np.linalg.svd(path.poses[MID, :3, :3], compute_uv=False), [np.sqrt(2), np.sqrt(2), 1.0], rtol=0, atol=1e-12)
    # The paper's formula: M(t) = M0 + t (T - I) M0 with T = M1 M0^-1.
    m0, m1 = se3.inverse(keys)
    t = m1 @ np.linalg.inv(m0)
    close(path.raw_extrinsics, m0 + S[:, None, None] * ((t - np.eye(4)) @ m0), m0, m1)


def test_linear_case_i_passes_through_a_singular_matrix():
    with pytest.raises(InputError, match="singular"):
        run(keys_of("i", np.eye(4)), "linear")


# ---------------------------------------------------------------------------------------------
# The paper's formulation: extrinsics, T = Mt Ms^-1, M(t) = exp(t log T) Ms


@pytest.mark.parametrize("case", [c for c in CASES if c != "i"])
@CASE_SETTINGS
@given(start=starts)
def test_paper_extrinsic_formula_is_the_inverse_of_lie_on_poses(case, start):
    keys = keys_of(case, start)
    path = run(keys, "lie")
    ms, mt = se3.inverse(keys)
    x = scipy.linalg.logm(mt @ np.linalg.inv(ms))
    assert np.abs(np.imag(x)).max() < 1e-12  # rotations under 180 degrees have a real log
    paper = np.array([scipy.linalg.expm(s * np.real(x)) @ ms for s in S])
    close(path.extrinsics, paper, ms, mt)
    close(se3.inverse(paper), path.poses, keys)
    # And camlie on the extrinsics given as such (Keyframes.from_extrinsics) is the same path.
    from_e = run(Keyframes.from_extrinsics(np.stack([ms, mt])).poses, "lie")
    close(from_e.poses, path.poses, keys)


# ---------------------------------------------------------------------------------------------
# (i) rotation of 180 degrees about Z: a tie, broken by the rule of camlie.methods.turns


@pytest.mark.parametrize("method", RIGID)
@pytest.mark.parametrize(
    "up, rule, sign",
    [((0.0, 1.0, 0.0), "first non-zero component positive", 1.0), ((0.0, 0.0, 1.0), "world up", 1.0), ((0.0, 0.0, -1.0), "world up", -1.0)],
)
def test_case_i_half_turn(method, up, rule, sign):
    keys = keys_of("i", np.eye(4))
    with pytest.warns(CamlieWarning, match=rule):
        path = interpolate(Keyframes.from_poses(keys, up=np.array(up)), frames=FRAMES, method=method)
    close(path.poses[[0, -1]], keys)
    close(path.poses[MID, :3, :3], rot("z", sign * PI / 2))
    ortho, det, bottom = rigidity_errors(path.poses)
    assert ortho < TOL and det < TOL and bottom == 0.0
    if method == "lie":
        # The chosen screw: turning about +-z while its centre ends at (50, 50, 50).
        turn = np.array([rot("z", sign * s * PI) for s in S])
        close(path.poses[:, :3, :3], turn)
        steps = se3.log(se3.inverse(path.poses[:-1]) @ path.poses[1:])
        close(steps[:, 3:], np.tile([0.0, 0.0, sign * PI / (FRAMES - 1)], (FRAMES - 1, 1)))
        close(steps, np.broadcast_to(steps[0], steps.shape), keys)
    else:
        close(path.positions, S[:, None] * 50 * (EX + EY + EZ), keys)
