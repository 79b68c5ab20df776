"""Properties of the interpolation methods (lie, quaternion, linear) through ``interpolate`` and
through the method classes directly: rigidity, keys hit, agreement with scipy, and the 180-degree
rule of ``camlie.methods.turns`` (the invariance table is tests/test_invariance.py).

Tolerances: 1e-12 times ``1 + max |entry|`` of the poses involved, since every pose here comes from
closed forms.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import RigidTransform, Rotation, Slerp

from camlie import se3
from camlie.errors import CamlieWarning, InputError, NotRigidWarning
from camlie.keyframes import Keyframes
from camlie.methods import METHODS as METHOD_CLASSES
from camlie.methods import get_method
from camlie.methods.turns import NEAR_PI
from camlie.spline import interpolate
from tests.strategies import (
    METHODS,
    RIGID,
    PI,
    generic_pose_pairs,
    log_uniform,
    pose_lists,
    pose_matrix,
    rigidity_errors,
    rot,
    rotations,
    scale,
    translations,
    unit_vectors,
)

TOL = 1e-12
FLIP = np.diag([1.0, -1.0, -1.0, 1.0])
PROPS = settings(max_examples=40, deadline=None)

# Step angles of generic keys: up to 3 rad (172 degrees), clear of the 180-degree warnings.
# For linear, at most 2.5 rad, so the lerped matrices stay well conditioned (at 180 they are singular).
keys_generic = pose_lists(2, 5, max_step_angle=3.0)
keys_linear = pose_lists(2, 5, max_step_angle=2.5)
frames_per_segment = st.integers(1, 7)
# Long runs (>= 64 frames per segment) take the per-run matrix product branch of se3.blend.
frames_per_segment_long = st.one_of(st.integers(1, 7), st.integers(64, 90))


def keys_for(method):
    return keys_linear if method == "linear" else keys_generic


def run(keys, method, per_segment=4, frames=None, **kwargs):
    """``interpolate`` with ``per_segment`` frame steps per key interval (so keys fall on frames);
    warnings are errors for rigid methods (generic keys must not warn), ignored for linear."""
    keys = keys if isinstance(keys, Keyframes) else Keyframes.from_poses(keys)
    frames = per_segment * (len(keys) - 1) + 1 if frames is None else frames
    with warnings.catch_warnings():
        warnings.simplefilter("ignore" if method == "linear" else "error", CamlieWarning)
        return interpolate(keys, frames=frames, method=method, **{"curve": "piecewise", **kwargs})


def close(actual, expected, tol=TOL, *refs):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale(expected, *refs))


def inverse_tol(raw):
    """Poses of linear are general inverses of the lerped matrices: their rounding grows with the
    square of the condition number of the rotation block."""
    cond = np.linalg.cond(raw[:, :3, :3]).max()
    return TOL * cond**2


# ---------------------------------------------------------------------------------------------
# Method classes directly


@pytest.mark.parametrize("name", METHODS)
@settings(max_examples=40, deadline=None)
@given(keys=keys_generic, data=st.data())
def test_method_geodesic_axioms(name, keys, data):
    """``geodesic(a, v, 0) == a`` and ``geodesic(a, v, 1) == b`` for every segment a -> b, for the
    gathered (``segment``) and the single-segment call; lie and quaternion points are rigid."""
    method = get_method(name)
    assert isinstance(method, METHOD_CLASSES[name])
    points = method.encode(keys)
    tangents = method.tangents(points, np.array([0.0, 1.0, 0.0]))
    k = len(points) - 1
    assert len(tangents) == k
    seg = np.repeat(np.arange(k), 2)
    s = np.tile([0.0, 1.0], k)
    ends = method.geodesic(points[:-1], tangents, s, seg)
    close(ends[0::2], points[:-1], TOL, points)
    close(ends[1::2], points[1:], TOL, points)
    single = method.geodesic(points[:1], tangents[:1], np.array([0.0, 1.0]))
    close(single, points[:2], TOL, points)
    if method.rigid:
        n = data.draw(st.integers(1, 30))
        seg = np.array(data.draw(st.lists(st.integers(0, k - 1), min_size=n, max_size=n)))
        s = np.array(data.draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n)))
        out = method.geodesic(points[:-1], tangents, s, seg)
        ortho, det, _ = rigidity_errors(out)
        assert ortho < TOL and det < TOL
        np.testing.assert_array_equal(out[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
        poses_, raw = method.decode(out)
        assert raw is None and poses_ is out


# ---------------------------------------------------------------------------------------------
# Rigidity and keys


@pytest.mark.parametrize("method", RIGID)
@PROPS
@given(keys=keys_generic, per_segment=frames_per_segment_long)
def test_rigid_outputs(method, keys, per_segment):
    path = run(keys, method, per_segment)
    ortho, det, _ = rigidity_errors(path.poses)
    assert ortho < TOL and det < TOL
    np.testing.assert_array_equal(path.poses[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(path), 1)))
    assert path.rigid and path.raw_extrinsics is None
    # The path's quaternions: sign-continuous, and the same rotations.
    q = path.quaternions
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0.0)
    close(Rotation.from_quat(q).as_matrix(), path.rotations)


def _rounded_keys():
    """Two keys written with 8 decimals, as a text file would: |R^T R - I| ~ 1.5e-8, well inside
    Keyframes' ORTHONORMAL_TOL (1e-6), so they are accepted without a warning."""
    keys = np.stack([pose_matrix(rot([1.0, 2.0, 3.0], 0.7), [1.23456789, 2.0, 3.0]), pose_matrix(rot([-1.0, 0.5, 2.0], 2.0), [10.0, -4.0, 7.0])])
    return np.round(keys, 8)


@pytest.mark.parametrize("method", RIGID)
def test_keys_accepted_as_rigid_give_a_rigid_path(method):
    """BUG (keyframes.py): keys within ORTHONORMAL_TOL are accepted but never projected onto SO(3)
    (Keyframes.__post_init__ drops the fixed matrices check_poses returns), so every frame of a
    lie or quaternion path inherits their ~1e-8 orthonormality error; docs/math.md section 1.2 says to
    project near-orthonormal input."""
    keys = _rounded_keys()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        path = interpolate(Keyframes.from_poses(keys), frames=5, method=method, curve="piecewise")
    interior = path.poses[1:-1]
    ortho, det, _ = rigidity_errors(interior)
    assert ortho < TOL and det < TOL, f"interior frames: |R^T R - I| = {ortho:.3g}, |det - 1| = {det:.3g}"


@pytest.mark.parametrize("method", RIGID)
def test_bottom_row_within_tolerance_gives_an_exact_bottom_row(method):
    """BUG (keyframes.py / se3.screw_terms): a bottom row within BOTTOM_ROW_TOL (1e-9) of 0 0 0 1
    is accepted as is, and screw_terms copies the key's [3, 3] entry into every frame."""
    keys = np.stack([np.eye(4), pose_matrix(rot("y", 1.0), [1.0, 2.0, 3.0])])
    keys[0, 3, 3] = 1.0 + 5e-10
    path = interpolate(Keyframes.from_poses(keys), frames=5, method=method, curve="piecewise")
    np.testing.assert_array_equal(path.poses[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)))


@pytest.mark.parametrize("method", METHODS)
@PROPS
@given(keys=keys_generic, per_segment=frames_per_segment_long)
def test_keys_on_frames_are_reproduced(method, keys, per_segment):
    assume(method != "linear" or np.all(_step_angles(keys) < 2.5))
    path = run(keys, method, per_segment)
    assert len(path) == per_segment * (len(keys) - 1) + 1
    hits = path.poses[::per_segment]
    # Keys on frames (the endpoints always): to 1e-12 (today bit for bit, by solver's on_key copy).
    close(hits, keys)


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=25, deadline=None)
@given(keys=keys_linear, gaps=st.lists(st.floats(0.05, 3.0), min_size=4, max_size=4), fps=st.floats(1.0, 40.0))
def test_endpoints_exact_with_given_times_and_fps(method, keys, gaps, fps):
    times = np.concatenate([[-1.5], -1.5 + np.cumsum(gaps[: len(keys) - 1])])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        path = interpolate(Keyframes.from_poses(keys, times=times), fps=fps, method=method, curve="piecewise")
    np.testing.assert_array_equal(path.times[[0, -1]], times[[0, -1]])
    close(path.poses[[0, -1]], keys[[0, -1]])
    on_key = np.isin(path.times, times)
    idx = np.searchsorted(times, path.times[on_key])
    close(path.poses[on_key], keys[idx])


def _step_angles(keys):
    rel = np.swapaxes(keys[:-1, :3, :3], -1, -2) @ keys[1:, :3, :3]
    return np.linalg.norm(Rotation.from_matrix(rel).as_rotvec(), axis=-1)


# ---------------------------------------------------------------------------------------------
# Keys from positions, and axes (the invariance table is tests/test_invariance.py)


@settings(max_examples=25, deadline=None)
@given(keys=keys_generic, data=st.data())
def test_from_positions_is_from_poses(keys, data):
    """Keyframes.from_positions with quaternions, rotation matrices or rotation vectors gives the
    same keys (to rounding) and the same lie path as from_poses."""
    positions, r = keys[:, :3, 3], keys[:, :3, :3]
    quats = Rotation.from_matrix(r).as_quat() * data.draw(st.sampled_from([1.0, -1.0]))
    base = run(keys, "lie")
    for kwargs in (dict(quaternions=quats), dict(rotations=r), dict(rotvecs=Rotation.from_matrix(r).as_rotvec())):
        k = Keyframes.from_positions(positions, **kwargs)
        close(k.poses, keys)
        close(run(k, "lie").poses, base.poses, TOL, keys)


@settings(max_examples=25, deadline=None)
@given(positions=st.lists(translations(), min_size=2, max_size=4), target=translations(), axes=st.sampled_from(["opengl", "opencv"]))
def test_from_positions_look_at_aims_and_levels(positions, target, axes):
    positions = np.array(positions)
    forward = target - positions
    dist = np.linalg.norm(forward, axis=1)
    assume(np.all(dist > 1e-3))
    forward /= dist[:, None]
    assume(np.all(np.linalg.norm(np.cross(forward, [0.0, 1.0, 0.0]), axis=1) > 1e-3))
    keys = Keyframes.from_positions(positions, look_at=target, axes=axes)
    r = keys.poses[:, :3, :3]
    view = np.array([0.0, 0.0, -1.0]) if axes == "opengl" else np.array([0.0, 0.0, 1.0])
    close(r @ view, forward)
    np.testing.assert_allclose(r[:, :, 0] @ [0.0, 1.0, 0.0], 0.0, atol=TOL)  # x axis level
    ortho, det, _ = rigidity_errors(r)
    assert ortho < TOL and det < TOL


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=25, deadline=None)
@given(data=st.data(), target=st.sampled_from(["opencv", "opengl"]))
def test_quaternions_kept_across_an_axes_change(method, data, target):
    """CameraPath.to_axes carries cached quaternions over as q * (1, 0, 0, 0): they must still be
    the (sign-continuous) quaternions of the converted rotations."""
    keys = data.draw(keys_for(method))
    path = run(keys, method)
    _ = path.quaternions  # cache them before the change of axes
    other = path.to_axes("opencv").to_axes(target)
    q = other.quaternions
    close(Rotation.from_quat(q).as_matrix(), other.rotations)
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0.0)
    fresh = run(Keyframes.from_poses(keys), method, axes=target)
    close(Rotation.from_quat(q).as_matrix(), fresh.rotations)


# ---------------------------------------------------------------------------------------------
# lie: screw motion oracles


@PROPS
@given(pair=generic_pose_pairs(max_angle=np.radians(170)))
def test_lie_midpoint_is_the_matrix_square_root(pair):
    p0, p1 = pair
    path = run(pair, "lie", frames=3)
    root = scipy.linalg.sqrtm(se3.inverse(p0) @ p1)
    assert np.abs(np.imag(root)).max() < 1e-12
    close(path.poses[1], p0 @ np.real(root), TOL, pair)


@pytest.mark.parametrize("frame", ["body", "spatial"])
@PROPS
@given(keys=keys_generic, per_segment=st.integers(2, 9))
def test_lie_constant_twist_along_each_segment(frame, keys, per_segment):
    path = run(keys, "lie", per_segment)
    m = path.poses
    if frame == "body":
        steps = se3.log(se3.inverse(m[:-1]) @ m[1:])
    else:
        steps = se3.log(m[1:] @ se3.inverse(m[:-1]))
    steps = steps.reshape(len(keys) - 1, per_segment, 6)
    for k, seg in enumerate(steps):
        close(seg, np.broadcast_to(seg[0], seg.shape), TOL, keys)
        if frame == "body":
            close(seg[0] * per_segment, se3.log(se3.inverse(keys[k]) @ keys[k + 1]), TOL, keys)


@PROPS
@given(keys=keys_generic, per_segment=frames_per_segment)
def test_lie_matches_scipy_rigid_transform(keys, per_segment):
    """Segment k at s: ``from_matrix(P_k) * from_exp_coords(s * as_exp_coords(P_k^-1 P_{k+1}))``
    (scipy's exponential coordinates put the rotation first)."""
    path = run(keys, "lie", per_segment)
    s = np.arange(per_segment) / per_segment
    expected = []
    for k in range(len(keys) - 1):
        start = RigidTransform.from_matrix(keys[k])
        coords = RigidTransform.from_matrix(np.linalg.inv(keys[k]) @ keys[k + 1]).as_exp_coords()
        expected.append((start * RigidTransform.from_exp_coords(s[:, None] * coords)).as_matrix())
    expected.append(keys[-1:])
    close(path.poses, np.concatenate(expected), TOL, keys)


@PROPS
@given(keys=keys_generic, per_segment=frames_per_segment)
def test_piecewise_lie_is_each_pair_alone(keys, per_segment):
    """A piecewise curve is the two-key path of each neighbouring pair (local)."""
    path = run(keys, "lie", per_segment)
    for k in range(len(keys) - 1):
        pair = run(keys[k : k + 2], "lie", per_segment)
        close(path.poses[k * per_segment : (k + 1) * per_segment + 1], pair.poses, TOL, keys)


# ---------------------------------------------------------------------------------------------
# quaternion vs scipy


@PROPS
@given(keys=keys_generic, per_segment=frames_per_segment, gaps=st.lists(st.floats(0.2, 5.0), min_size=4, max_size=4))
def test_quaternion_matches_scipy_slerp_and_lerp(keys, per_segment, gaps):
    times = np.concatenate([[0.0], np.cumsum(gaps[: len(keys) - 1])])
    path = run(Keyframes.from_poses(keys, times=times), "quaternion", per_segment)
    slerp = Slerp(times, Rotation.from_matrix(keys[:, :3, :3]))
    close(path.poses[:, :3, :3], slerp(path.times).as_matrix())
    centres = np.stack([np.interp(path.times, times, keys[:, i, 3]) for i in range(3)], -1)
    close(path.positions, centres, TOL, keys)


# ---------------------------------------------------------------------------------------------
# The 180-degree rule (camlie.methods.turns)

UP = np.array([0.0, 1.0, 0.0])


def _half_turn_midpoint(method, keys, up, frames=3, match="turns 180 degrees"):
    with pytest.warns(CamlieWarning, match=match) as record:
        path = interpolate(Keyframes.from_poses(keys, up=up), frames=frames, method=method, curve="piecewise")
    # Keys hit exactly, and the poses are rigid.
    per = (frames - 1) // (len(keys) - 1)
    close(path.poses[::per], keys)
    ortho, det, _ = rigidity_errors(path.poses)
    assert ortho < TOL and det < TOL
    return path, record


def _world_turn(a, b):
    """World rotation b a^T and its rotation vector."""
    r = b @ a.T
    return r, Rotation.from_matrix(r).as_rotvec()


@pytest.mark.parametrize("method", RIGID)
@settings(max_examples=25, deadline=None)
@given(start=rotations(), up=unit_vectors(), c0=translations(), c1=translations(), up_scale=st.floats(0.1, 10.0))
def test_half_turn_about_up_turns_about_plus_up(method, start, up, c0, c1, up_scale):
    keys = np.stack([pose_matrix(start, c0), pose_matrix(rot(up, PI) @ start, c1)])
    path, record = _half_turn_midpoint(method, keys, up * up_scale, match="chosen by the world up")
    assert len(record) == 1 and "segment 0" in str(record[0].message)
    turn, _ = _world_turn(start, path.poses[1, :3, :3])
    close(turn, rot(up, PI / 2))


@pytest.mark.parametrize("method", RIGID)
@settings(max_examples=25, deadline=None)
@given(start=rotations(), a=unit_vectors(), b=unit_vectors(), alpha=st.floats(0.1, 2.5))
def test_half_turn_follows_the_previous_turn(method, start, a, b, alpha):
    """Key 1 -> 2 turns 180 degrees about b, after key 0 -> 1 turned about a: the half turn is
    about the sign of b with a positive dot with a, even when the world up says the other sign."""
    dot = float(a @ b)
    assume(abs(dot) > 0.05)
    r1 = rot(a, alpha) @ start
    r2 = rot(b, PI) @ r1
    up = -np.sign(dot) * b  # the up rule alone would choose the other sign
    keys = np.stack([pose_matrix(start, [0.0, 0.0, 0.0]), pose_matrix(r1, [1.0, 2.0, 3.0]), pose_matrix(r2, [-4.0, 5.0, 6.0])])
    path, _ = _half_turn_midpoint(method, keys, up, frames=5, match="previous segment's turning axis")
    turn, _ = _world_turn(r1, path.poses[3, :3, :3])
    close(turn, rot(np.sign(dot) * b, PI / 2))


@pytest.mark.parametrize("method", RIGID)
@settings(max_examples=25, deadline=None)
@given(start=rotations(), up=unit_vectors(), w=unit_vectors())
def test_half_turn_perpendicular_to_up_takes_first_nonzero_component_positive(method, start, up, w):
    b = np.cross(up, w)
    assume(np.linalg.norm(b) > 0.1)
    b /= np.linalg.norm(b)
    keys = np.stack([pose_matrix(start, [1.0, 0.0, 0.0]), pose_matrix(rot(b, PI) @ start, [0.0, 3.0, 0.0])])
    path, _ = _half_turn_midpoint(method, keys, up, match="first non-zero component positive")
    first = b[np.flatnonzero(np.abs(b) > 1e-6)[0]]
    turn, _ = _world_turn(start, path.poses[1, :3, :3])
    close(turn, rot(np.sign(first) * b, PI / 2))


@pytest.mark.parametrize("method", RIGID)
def test_half_turn_about_z_with_y_up(method):
    """The paper's case (i) shape: 180 degrees about world z with y up: rule 3 picks +z."""
    keys = np.stack([np.eye(4), pose_matrix(rot("z", PI), [50.0, 50.0, 50.0])])
    path, _ = _half_turn_midpoint(method, keys, UP, match="first non-zero component positive")
    close(path.poses[1, :3, :3], rot("z", PI / 2))


@pytest.mark.parametrize("method", RIGID)
@settings(max_examples=25, deadline=None)
@given(start=rotations(), axis=unit_vectors(), gap=log_uniform(2e-9, 0.99 * NEAR_PI), sign=st.sampled_from([-1.0, 1.0]))
def test_near_half_turn_warns_that_small_changes_flip(method, start, axis, gap, sign):
    """Within 1e-3 rad of 180 degrees (but not a tie) the shortest turn is taken, with a warning
    that small changes to the keys can flip it."""
    phi = sign * axis * (PI - gap)
    keys = np.stack([pose_matrix(start, [0.0, 0.0, 0.0]), pose_matrix(start @ rot(phi, np.linalg.norm(phi)), [2.0, 0.0, 0.0])])
    path, record = _half_turn_midpoint(method, keys, UP, match="small changes to the keys can flip")
    assert not any("two shortest turns" in str(w.message) for w in record)
    close(path.poses[1, :3, :3], start @ rot(phi, np.linalg.norm(phi) / 2))


@pytest.mark.parametrize("method", RIGID)
def test_no_warning_just_outside_near_pi(method):
    keys = np.stack([np.eye(4), pose_matrix(rot("x", PI - 1.01 * NEAR_PI), [1.0, 0.0, 0.0])])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        interpolate(Keyframes.from_poses(keys), frames=5, method=method, curve="piecewise")


# ---------------------------------------------------------------------------------------------
# linear: the paper's non-rigid baseline


def _quarter_turn():
    return np.stack([pose_matrix(np.eye(3), [0.0, 0.0, 0.0]), pose_matrix(rot("z", PI / 2), [4.0, 0.0, 0.0])])


def test_linear_is_not_rigid_and_warns():
    with pytest.warns(NotRigidWarning, match=r"not rigid.*orthonormality error") as record:
        path = interpolate(Keyframes.from_poses(_quarter_turn()), frames=5, method="linear")
    assert "0.707" in str(record[0].message)  # |R^T R - I| at the midpoint: sqrt(2) / 2
    assert issubclass(record[0].category, CamlieWarning)
    assert not path.rigid
    mid = path.extrinsics[2, :3, :3]
    error = np.linalg.norm(mid.T @ mid - np.eye(3))
    assert error > 0.1
    np.testing.assert_allclose(error, np.sqrt(0.5), rtol=1e-12)


def test_not_rigid_is_filtered_by_its_class_and_only_it():
    """Ignoring NotRigidWarning silences linear's warning and no other: a loop whose last key is its
    first still says so."""
    poses = _quarter_turn()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warnings.simplefilter("ignore", NotRigidWarning)
        interpolate(Keyframes.from_poses(np.concatenate([poses, poses[:1]])), frames=9, method="linear", loop=True)
    assert [w.category for w in caught] == [CamlieWarning] and "keyframe 0 again" in str(caught[0].message)


@settings(max_examples=30, deadline=None)
@given(keys=keys_linear, per_segment=frames_per_segment)
def test_linear_poses_extrinsics_and_rotations(keys, per_segment):
    path = run(keys, "linear", per_segment)
    raw = path.raw_extrinsics
    assert raw is not None and path.extrinsics is raw
    # The raw extrinsics are the lerped world-to-camera matrices.
    e = se3.inverse(keys)
    expected = [e[k] + s * (e[k + 1] - e[k]) for k in range(len(keys) - 1) for s in np.arange(per_segment) / per_segment]
    close(raw, np.concatenate([expected, e[-1:]]), TOL, e)
    # The poses are their inverses.
    close(path.poses @ raw, np.broadcast_to(np.eye(4), raw.shape), inverse_tol(raw), raw)
    # The rotations are the orthogonal polar factors of the pose blocks.
    polar = np.array([scipy.linalg.polar(m)[0] for m in path.poses[:, :3, :3]])
    close(path.rotations, polar, TOL * np.linalg.cond(path.poses[:, :3, :3]).max())
    ortho, det, _ = rigidity_errors(path.rotations)
    assert ortho < TOL and det < TOL


def test_linear_half_turn_is_singular():
    keys = np.stack([np.eye(4), pose_matrix(rot("z", PI), [1.0, 0.0, 0.0])])
    with pytest.raises(InputError, match="singular"):
        interpolate(Keyframes.from_poses(keys), frames=3, method="linear", curve="piecewise")
