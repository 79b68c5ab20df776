"""The invariance table of docs/math.md section 3.5, written once and run over every method x curve x
orientation mode of the registries (``camlie.methods.METHODS``, ``camlie.curves.CURVE_NAMES``,
``camlie.orient.ORIENTS``), through ``interpolate``; with the table's crosses shown to fail.

Where each property holds:

- change of world ``A`` (keys ``A P``, with their ``look_at`` targets and world up moved by ``A``):
  every method, curve and orientation mode;
- change of camera frame ``B`` (keys ``P B``): ``orient="keys"`` only, every curve; ``lie`` and
  ``linear`` for any ``B``, ``quaternion`` for a rotation ``B`` only (its centres move on lines,
  which ``P B`` does not keep when ``B`` translates). ``target`` and ``path`` replace the
  orientation by an aimed, level one, which ignores ``B``; the camera axes declared (``axes``)
  are the change of frame they keep: an OpenGL <-> OpenCV flip, every mode;
- extrinsics vs poses (``Keyframes.from_extrinsics`` of ``P^-1``): everything;
- inversion (``P^-1`` read as poses gives the inverse path): ``lie`` with ``orient="keys"`` only
  (``quaternion`` and ``linear`` are not inversion-invariant; an aimed orientation is not the
  inverse's);
- reversal (reversed keys at reversed times give the reversed path): ``piecewise`` and
  ``catmull-rom`` for every method; ``c2`` where its curve is flat (``linear``, and ``quaternion``'s
  R^3 centres under ``target``), not for ``lie``, nor ``quaternion``'s rotations (there its cubics
  live in the tangent space of each segment's first key, which reversal swaps); ``keys`` and
  ``target`` (the targets' curve is flat, so reversal-symmetric on every curve), not ``path``
  (reversed, the camera looks the other way along its motion).

Tolerances, on ``tol * (1 + max |entry|)``: 1e-12 for the closed-form curves (piecewise,
catmull-rom, c2 on the flat ``linear`` space); 1e-9 for ``c2`` on ``lie`` and ``quaternion``
(their key rates come from a fixed-point iteration, stopped at a relative change of 1e-12);
1e-7 for ``orient="path"``, whose direction is a central difference over 1e-6 of the span, which
scales the centres' rounding by about 1e6. ``linear`` with ``orient="keys"`` is compared on its
lerped world-to-camera matrices (its poses are general inverses, whose rounding grows with their
conditioning).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie import se3
from camlie.keyframes import Keyframes
from camlie.spline import interpolate
from tests.strategies import CURVES, ENDS, METHODS, ORIENTS, PI, RIGID, generic_key_sets, near_half_turn_keys, pose_matrix, quiet, rot, scale
from tests.strategies import poses as rigid_motions

FLIP = np.diag([1.0, -1.0, -1.0, 1.0])
CASES = settings(max_examples=6, deadline=None)

# At least 4 keys (as tests/test_curves.py), steps up to 2.5 rad so linear's matrices stay well
# conditioned; turned as a whole off the coordinate axes, so no shrunk draw moves the camera straight
# along the world up (where target and path have no level orientation).
_TILT = pose_matrix(rot([0.3, 0.2, -0.6], 0.7), [0.0, 0.0, 0.0])
key_sets = generic_key_sets(4, 6, 0.3, 2.5).map(lambda keys: (_TILT @ keys[0], keys[1]))
# 41 frames, or over 64 per segment (where se3.blend takes its per-run matrix product branch).
frame_counts = st.sampled_from([41, 401])


def tolerance(method, curve, orient):
    if orient == "path":
        return 1e-7
    return 1e-9 if curve == "c2" and method != "linear" else 1e-12


def keyframes(poses, times, **kwargs):
    """Keys at ``poses``, each with a ``look_at`` target 4 m ahead of it and 1 m to its side."""
    targets = poses[:, :3, 3] - 4.0 * poses[:, :3, 2] + poses[:, :3, 0]
    return Keyframes.from_poses(poses, times=times, **{"targets": targets, **kwargs})


def run(keys, samples, method, curve, orient, **opts):
    return quiet(interpolate, keys, times=np.asarray(samples, dtype=float), method=method, curve=curve, orient=orient, **opts)


def same(method, orient, path, poses, raw, tol, *refs):
    """``path`` is the poses expected (for linear with orient="keys": its raw world-to-camera
    matrices), to ``tol`` times ``1 + max |entry|`` of them and of ``refs``."""
    if method == "linear" and orient == "keys":
        actual, expected = path.raw_extrinsics, raw
    else:
        actual, expected = path.poses, poses
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale(expected, *refs))


def rig_offset():
    return pose_matrix(rot([-0.5, 0.2, 1.0], 0.9), [0.3, -0.8, 0.5])


def every(filter=lambda method, curve, orient: True):
    """``(method, curve, orient)`` of the registries for which ``filter`` holds."""
    return [pytest.param(m, c, o, id=f"{m}-{c}-{o}") for m in METHODS for c in CURVES for o in ORIENTS if filter(m, c, o)]


# ---------------------------------------------------------------------------------------------
# Where they hold


@pytest.mark.parametrize("method, curve, orient", every())
@CASES
@given(keys=key_sets, a=rigid_motions(), frames=frame_counts)
def test_change_of_world(method, curve, orient, keys, a, frames):
    """Keys ``A P`` (targets ``A c``, world up ``R_A up``) give the path ``A P(t)``."""
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    base = run(keyframes(poses, times), samples, method, curve, orient)
    moved_keys = keyframes(a @ poses, times, up=a[:3, :3] @ [0.0, 1.0, 0.0])
    moved = run(moved_keys, samples, method, curve, orient)
    raw = None if base.raw_extrinsics is None else base.raw_extrinsics @ se3.inverse(a)
    same(method, orient, moved, a @ base.poses, raw, tolerance(method, curve, orient), a)


@pytest.mark.parametrize("method, curve, orient", every(lambda m, c, o: o == "keys"))
@CASES
@given(keys=key_sets, b=rigid_motions(), frames=frame_counts)
def test_change_of_camera_frame(method, curve, orient, keys, b, frames):
    """Keys ``P B`` give the path ``P(t) B``; for quaternion ``B`` a rotation only."""
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    if method == "quaternion":
        b = pose_matrix(b[:3, :3], np.zeros(3))
    base = run(keyframes(poses, times), samples, method, curve, orient)
    moved = run(keyframes(poses @ b, times), samples, method, curve, orient)
    raw = None if base.raw_extrinsics is None else se3.inverse(b) @ base.raw_extrinsics
    same(method, orient, moved, base.poses @ b, raw, tolerance(method, curve, orient), b, base.poses)


@pytest.mark.parametrize("method, curve, orient", every())
@CASES
@given(keys=key_sets, frames=frame_counts)
def test_camera_axes_flip(method, curve, orient, keys, frames):
    """The same cameras declared in OpenCV axes (``P diag(1, -1, -1)``) give the same path; with
    ``orient="keys"`` the flip is also a plain change of camera frame."""
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    base = run(keyframes(poses, times), samples, method, curve, orient)
    declared = run(replace(keyframes(poses, times), poses=poses @ FLIP, axes="opencv"), samples, method, curve, orient, axes="opengl")
    tol = tolerance(method, curve, orient)
    same(method, orient, declared, base.poses, base.raw_extrinsics, tol)
    if orient == "keys":  # the path keeps the keys' axes; aimed ones are level in them, so differ by the flip
        kept = run(replace(keyframes(poses, times), axes="opencv"), samples, method, curve, orient)
        assert kept.axes == "opencv"
        same(method, orient, kept, base.poses, base.raw_extrinsics, tol)
        flipped = run(keyframes(poses @ FLIP, times), samples, method, curve, orient)
        same(method, orient, flipped, base.poses @ FLIP, None if base.raw_extrinsics is None else FLIP @ base.raw_extrinsics, tol)


@pytest.mark.parametrize("method, curve, orient", every())
@CASES
@given(keys=key_sets, frames=frame_counts)
def test_extrinsics_and_poses_agree(method, curve, orient, keys, frames):
    """Keys read as world-to-camera extrinsics ``P^-1`` give the path of the poses ``P``."""
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    base = run(keyframes(poses, times), samples, method, curve, orient)
    from_e = Keyframes.from_extrinsics(se3.inverse(poses), times=times)
    path = run(replace(from_e, targets=keyframes(poses, times).targets), samples, method, curve, orient)
    same(method, orient, path, base.poses, base.raw_extrinsics, tolerance(method, curve, orient))


@pytest.mark.parametrize("curve", CURVES)
@CASES
@given(keys=key_sets, frames=frame_counts)
def test_inversion_lie(curve, keys, frames):
    """w2c == c2w for lie: the inverse poses ``P^-1`` (read as poses) give the inverse path."""
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    base = run(keyframes(poses, times), samples, "lie", curve, "keys")
    inverted = run(keyframes(se3.inverse(poses), times), samples, "lie", curve, "keys")
    expected = se3.inverse(base.poses)
    np.testing.assert_allclose(inverted.poses, expected, rtol=0, atol=tolerance("lie", curve, "keys") * scale(expected, base.poses))


def reversible(method, curve, orient):
    """c2 is reversal-symmetric where the curve it builds is flat: linear's matrices, and the
    centres of quaternion (in R^3) when target replaces its rotations."""
    flat = method == "linear" or (method == "quaternion" and orient == "target")
    return orient != "path" and (curve != "c2" or flat)


def reversed_path(keys, samples, method, curve, orient, **opts):
    """The path of the reversed keys at reversed times, put back in forward order."""
    back = replace(keys, poses=keys.poses[::-1], times=-keys.times[::-1],
                   targets=None if keys.targets is None else keys.targets[::-1])
    path = run(back, -samples[::-1], method, curve, orient, **opts)
    return replace(path, poses=path.poses[::-1], raw_extrinsics=None if path.raw_extrinsics is None else path.raw_extrinsics[::-1])


@pytest.mark.parametrize("method, curve, orient", every(reversible))
@CASES
@given(keys=key_sets, frames=frame_counts)
def test_reversal(method, curve, orient, keys, frames):
    poses, times = keys
    samples = np.linspace(times[0], times[-1], frames)
    k = keyframes(poses, times)
    base = run(k, samples, method, curve, orient)
    same(method, orient, reversed_path(k, samples, method, curve, orient), base.poses, base.raw_extrinsics,
         tolerance(method, curve, orient))


# ---------------------------------------------------------------------------------------------
# The table's crosses: where they do not hold, they fail measurably


@pytest.mark.parametrize("curve", CURVES)
def test_quaternion_is_not_right_invariant_under_a_translating_offset(curve):
    """SO(3) x R^3 moves centres on lines, P B's on rotated offsets."""
    poses, times = near_half_turn_keys()
    samples = np.linspace(times[0], times[-1], 41)
    b = rig_offset()
    base = run(keyframes(poses, times), samples, "quaternion", curve, "keys")
    moved = run(keyframes(poses @ b, times), samples, "quaternion", curve, "keys")
    assert np.abs(moved.poses - base.poses @ b).max() > 1e-2


def test_quaternion_is_not_right_invariant_by_the_measured_gap():
    """At the midpoint of a 90-degree pan with a 5 m rig offset the gap is 5 (1 - cos 45 deg) =
    1.46; lie on the same keys is invariant."""
    keys = np.stack([np.eye(4), pose_matrix(rot("y", PI / 2), [10.0, 0.0, 0.0])])
    rig = pose_matrix(np.eye(3), [0.0, 0.0, 5.0])
    paths = {name: [run(Keyframes.from_poses(k), [0.0, 0.5, 1.0], name, "piecewise", "keys") for k in (keys, keys @ rig)]
             for name in RIGID}
    base, moved = paths["quaternion"]
    np.testing.assert_allclose(np.linalg.norm(moved.poses[1] - base.poses[1] @ rig), 5 * (1 - np.cos(PI / 4)), rtol=1e-12)
    base, moved = paths["lie"]
    np.testing.assert_allclose(moved.poses, base.poses @ rig, rtol=0, atol=1e-12 * scale(moved.poses))


@pytest.mark.parametrize("method, curve, orient", every(lambda m, c, o: o != "keys"))
def test_aimed_orientations_ignore_a_change_of_camera_frame(method, curve, orient):
    """target and path aim the camera level: keys ``P B`` do not give ``P(t) B``."""
    poses, times = near_half_turn_keys()
    samples = np.linspace(times[0], times[-1], 41)
    b = pose_matrix(rig_offset()[:3, :3], np.zeros(3))
    base = run(keyframes(poses, times), samples, method, curve, orient)
    moved = run(replace(keyframes(poses, times), poses=poses @ b), samples, method, curve, orient)
    assert np.abs(moved.poses - base.poses @ b).max() > 1e-2


@pytest.mark.parametrize("method, curve", [(m, c) for m in METHODS if m != "lie" for c in CURVES])
def test_inversion_fails_off_se3(method, curve):
    """SO(3) x R^3 and matrix lerp are not inversion-invariant."""
    poses, times = near_half_turn_keys()
    samples = np.linspace(times[0], times[-1], 41)
    base = run(keyframes(poses, times), samples, method, curve, "keys")
    inverted = run(keyframes(se3.inverse(poses), times), samples, method, curve, "keys")
    assert np.abs(inverted.poses - se3.inverse(base.poses)).max() > 1e-2


@pytest.mark.parametrize("method, curve, orient", every(lambda m, c, o: not reversible(m, c, o)))
@pytest.mark.parametrize("ends", ENDS)
def test_not_reversal_invariant(method, curve, orient, ends):
    """c2 off a flat space (its cubics live in each segment's first key's tangent space) and
    orient="path" (reversed, the camera looks backwards) are not reversal-invariant."""
    poses, times = near_half_turn_keys()
    samples = np.linspace(times[0], times[-1], 41)
    k = keyframes(poses, times)
    base = run(k, samples, method, curve, orient, ends=ends)
    assert np.abs(reversed_path(k, samples, method, curve, orient, ends=ends).poses - base.poses).max() > 1e-3
