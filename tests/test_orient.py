"""Orientation modes: ``target`` (aim at the keys' look_at targets, themselves interpolated) and
``path`` (look along the motion), both level with the world up, rigid, with the centres exactly
on the method's curve; their errors and warnings; and both through the CLI.

Tolerances: aim and level are closed forms on the centres, so 1e-12 for the camera's x axis
against the up and 1e-9 for the angle between the view and the direction to the target (measured
with atan2, which keeps its precision near 0, unlike arccos). The follow-path direction is a
finite difference in the solver and in the test: 1e-6 inside the path, 1e-5 at its two ends
(one-sided there).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie.errors import CamlieWarning, InputError
from camlie.keyframes import Keyframes
from camlie.keyfile.document import keyframes_from_document
from camlie.readers import read_keyframes
from camlie.metrics import classify_jumps
from camlie.spline import interpolate
from tests.strategies import CURVES, METHODS, ORIENTS, SMOOTH, quiet, rigidity_errors

UP = np.array([0.0, 1.0, 0.0])




def _orbit(count=5, radius=5.0, height=1.5, target=(0.0, 0.0, 0.0), **kwargs):
    """Keys on a circle around ``target``, 90 degrees apart, each aimed at it (the fifth closes
    the circle)."""
    angles = np.radians(90.0 * np.arange(count))
    centres = np.stack([radius * np.cos(angles), np.full(count, height), -radius * np.sin(angles)], -1) + [target[0], 0.0, target[2]]
    return Keyframes.from_positions(centres, look_at=target, **kwargs)


def _view(poses):
    """OpenGL cameras look along -z."""
    return -poses[:, :3, 2]


def _angle(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b))


def _check_rigid(path):
    ortho, det, bottom = rigidity_errors(path.poses)
    assert ortho < 1e-12 and det < 1e-12
    np.testing.assert_array_equal(path.poses[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (len(path), 1)))
    assert path.rigid and path.raw_extrinsics is None


def _check_level(path, up=UP):
    """The camera's x axis is horizontal: orthogonal to the world up."""
    assert np.abs(path.poses[:, :3, 0] @ (up / np.linalg.norm(up))).max() < 1e-12


# ---------------------------------------------------------------------------------------------
# --orient target


@pytest.mark.parametrize("loop", [False, True])
@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_target_orbit_aims_at_the_centre_all_along(method, curve, loop):
    keys = _orbit(4 if loop else 5)
    path = quiet(interpolate, keys, frames=201, method=method, curve=curve, orient="target", loop=loop)
    centres = path.positions
    assert _angle(_view(path.poses), -centres).max() < 1e-9
    _check_level(path)
    _check_rigid(path)
    # the centres are the method's curve, exactly as with the keys' own orientations
    plain = quiet(interpolate, keys, frames=201, method=method, curve=curve, loop=loop)
    np.testing.assert_array_equal(centres, plain.positions)
    np.testing.assert_array_equal(path.times, plain.times)
    # at the keys: the keys themselves (their look_at orientations)
    at_keys = quiet(interpolate, keys, times=plain.key_times[: len(keys)], method=method, curve=curve, orient="target", loop=loop)
    np.testing.assert_allclose(at_keys.poses, keys.poses, rtol=0, atol=1e-12)


def test_target_mode_fixes_what_quaternion_keys_miss():
    """With the keys' orientations, slerp + lerp drifts 4.5 degrees off the target between keys
    (its centres move on chords, docs/math.md section 3.2); aiming puts it back on."""
    keys = _orbit(5)
    off = interpolate(keys, frames=201, method="quaternion", curve="piecewise")
    assert np.degrees(_angle(_view(off.poses), -off.positions).max()) > 4.0
    on = interpolate(keys, frames=201, method="quaternion", curve="piecewise", orient="target")
    assert _angle(_view(on.poses), -on.positions).max() < 1e-9


def _moving_target_keys(times=(0.0, 1.0, 2.5, 3.2, 4.5)):
    centres = np.array([[0.0, 1.0, 8.0], [5.0, 1.5, 5.0], [8.0, 2.0, -1.0], [3.0, 1.0, -6.0], [-4.0, 2.5, -5.0]])
    targets = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, -1.0], [2.0, 1.0, -2.0], [0.0, 0.0, -3.0], [-1.0, 1.0, -1.0]])
    return Keyframes.from_positions(centres, look_at=targets, times=times), targets


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_moving_target_is_interpolated_by_the_curve(method, curve):
    """Targets that move between keys: every frame aims at the targets' own curve (the same
    curve on R^3: built here as a path of positions), and the camera path keeps the curve's
    smoothness class."""
    keys, targets = _moving_target_keys()
    samples = np.linspace(0.0, 4.5, 181)
    path = quiet(interpolate, keys, times=samples, method=method, curve=curve, orient="target")
    target_keys = Keyframes.from_positions(targets, rotvecs=np.zeros((5, 3)), times=keys.times)
    aims = interpolate(target_keys, times=samples, method="quaternion", curve=curve).positions
    assert _angle(_view(path.poses), aims - path.positions).max() < 1e-9
    _check_level(path)
    _check_rigid(path)
    # the targets move (so this is not the fixed-target case) and their curve is smooth
    assert np.ptp(aims, axis=0).max() > 1.0
    result = classify_jumps(lambda t: quiet(interpolate, keys, times=t, method=method, curve=curve, orient="target").poses,
                            keys.times)
    assert result["irregular"] == []
    if curve == "piecewise":
        assert result["continuity"] == "C0"
    else:
        assert all(r["velocity_class"] == "smooth" for r in result["keys"]), result["keys"]
        if curve == "c2":
            assert result["continuity"] == "C2"


def test_target_needs_a_look_at_on_every_key():
    text = """
keyframes:
  - {time: 0, position: [5, 1, 0], look_at: [0, 0, 0]}
  - {time: 1, position: [0, 1, -5], quaternion: {x: 0, y: 0, z: 0, w: 1}}
  - {time: 2, position: [-5, 1, 0], look_at: [0, 0, 0]}
  - {time: 3, position: [0, 1, 5], euler: {angles: [0, 10, 0], order: xyz}}
"""
    keys = read_keyframes(text=text, name="keys.yaml", format="keys")
    with pytest.raises(InputError, match=r'orient="target" .*keyframes 1, 3 have none'):
        interpolate(keys, frames=10, orient="target")
    interpolate(keys, frames=10)  # the keys' own orientations are fine
    one = read_keyframes(text=text.replace("euler: {angles: [0, 10, 0], order: xyz}", "look_at: [0, 0, 0]"), name="keys.yaml", format="keys")
    with pytest.raises(InputError, match=r"keyframe 1 has none"):
        interpolate(one, frames=10, orient="target")
    no_targets = Keyframes.from_poses(keys.poses)
    with pytest.raises(InputError, match=r"keyframes 0, 1, 2, 3 have none"):
        interpolate(no_targets, frames=10, orient="target")


# ---------------------------------------------------------------------------------------------
# --orient path


def _wander(times=(0.0, 1.0, 2.5, 3.2, 4.5), up=(0.0, 1.0, 0.0)):
    positions = np.array([[0.0, 0.0, 0.0], [4.0, 1.0, -2.0], [7.0, 0.5, -6.0], [9.0, 2.0, -3.0], [12.0, 1.0, 0.0]])
    return Keyframes.from_positions(positions, times=times, up=up)


def _velocity_directions(keys, samples, **opts):
    """Unit velocity of the centres by a central difference (second-order one-sided at the ends)."""
    t0, t1 = samples[0], samples[-1]
    e = 1e-5 * (t1 - t0)
    inner = samples[1:-1]
    opts = {"orient": "path", **opts}
    p = quiet(interpolate, keys, times=np.concatenate([inner - e, inner + e]), **opts).positions
    v = np.empty((len(samples), 3))
    v[1:-1] = p[len(inner):] - p[: len(inner)]
    start = quiet(interpolate, keys, times=np.array([t0, t0 + e, t0 + 2 * e]), **opts).positions
    end = quiet(interpolate, keys, times=np.array([t1 - 2 * e, t1 - e, t1]), **opts).positions
    v[0] = -3 * start[0] + 4 * start[1] - start[2]
    v[-1] = 3 * end[2] - 4 * end[1] + end[0]
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.mark.parametrize("shape", ["wander", "orbit"])
@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("method", METHODS)
def test_path_looks_along_the_velocity(method, curve, shape):
    """The orbit turns at both ends, where the solver's one-sided difference is first order: its
    end frames are about 3e-6 rad off the tangent (hence 1e-5 there)."""
    keys = _wander() if shape == "wander" else _orbit(5, times=[0.0, 1.0, 2.5, 3.2, 4.5])
    samples = np.linspace(0.0, 4.5, 151)
    if curve == "piecewise":  # no velocity at its corners: stay off the keys
        samples = samples[np.min(np.abs(samples[:, None] - keys.times), axis=1) > 1e-3]
        samples = np.concatenate([[0.0], samples, [4.5]])
    opts = dict(method=method, curve=curve)
    path = quiet(interpolate, keys, times=samples, orient="path", **opts)
    error = _angle(_view(path.poses), _velocity_directions(keys, samples, **opts))
    assert error[1:-1].max() < 1e-6
    assert error[[0, -1]].max() < 1e-5
    _check_level(path)
    _check_rigid(path)
    # the centres are the curve's: those of the same keys with their orientations (the identity
    # placeholders for keys given by position alone)
    placeholders = Keyframes.from_poses(keys.poses, times=keys.times)
    np.testing.assert_array_equal(path.positions, quiet(interpolate, placeholders, times=samples, **opts).positions)


@settings(max_examples=10, deadline=None)
@given(up=st.sampled_from([(0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (1.0, 1.0, 0.0)]), method=st.sampled_from(METHODS))
def test_path_is_level_with_any_world_up(up, method):
    keys = _wander(up=up)
    path = quiet(interpolate, keys, frames=120, method=method, orient="path")
    _check_level(path, np.array(up))
    _check_rigid(path)


def test_path_ignores_and_warns_about_the_keys_orientations():
    keys = _orbit(5)
    with pytest.warns(CamlieWarning, match="orient=\"path\" ignores the keys' orientations"):
        path = interpolate(keys, frames=50, orient="path")
    positions_only = Keyframes.from_positions(keys.positions)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CamlieWarning)
        bare = interpolate(positions_only, frames=50, orient="path", method="quaternion")
    np.testing.assert_array_equal(bare.positions, quiet(interpolate, keys, frames=50, orient="path", method="quaternion").positions)
    assert path.rigid


def test_keys_without_orientation_need_orient_path():
    positions = _wander().positions
    bare = Keyframes.from_positions(positions)
    with pytest.raises(InputError, match=r'keyframes 0, 1, 2, 3, 4 have a position but no orientation.*orient="path"'):
        interpolate(bare, frames=10)
    text = """
keyframes:
  - {position: [0, 0, 0], look_at: [0, 0, -1]}
  - {position: [4, 1, -2]}
  - {position: [7, 0.5, -6], quaternion: {x: 0, y: 0, z: 0, w: 1}}
"""
    mixed = read_keyframes(text=text, name="keys.yaml", format="keys")
    with pytest.raises(InputError, match=r"keyframe 1 has a position but no orientation"):
        interpolate(mixed, frames=10)
    with pytest.raises(InputError, match=r'orient="target" .*keyframes 1, 2 have none'):
        interpolate(mixed, frames=10, orient="target")
    quiet(interpolate, mixed, frames=10, orient="path")


@pytest.mark.parametrize("curve", CURVES)
def test_path_that_stops_is_an_error(curve):
    """Two identical keys: the camera never moves, so it has nowhere to look."""
    still = Keyframes.from_positions(np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]))
    with pytest.raises(InputError, match=r"at t = 0 s \(frame 0\) the velocity \(the camera stops there\) is zero"):
        interpolate(still, frames=10, curve=curve, orient="path")


def test_path_with_a_repeated_key_stops_on_piecewise():
    positions = _wander().positions
    repeated = Keyframes.from_positions(np.concatenate([positions[:2], positions[1:]]))
    with pytest.raises(InputError, match="the velocity .* is zero"):
        interpolate(repeated, frames=50, curve="piecewise", orient="path")


def test_path_straight_up_is_an_error():
    rising = Keyframes.from_positions(np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 2.0, 0.0]]))
    with pytest.raises(InputError, match="straight along the world up"):
        interpolate(rising, frames=10, orient="path")


@pytest.mark.parametrize("curve", SMOOTH)
def test_path_with_a_hold_is_an_error(curve):
    """During a hold the camera stops (the curve's velocity at a held key is exactly zero), so
    follow-path has no direction: the same InputError wherever the scene's origin is."""
    for offset in (1000.0, 0.0):
        positions = _wander().positions + [offset, 0.0, 0.0]
        held = Keyframes.from_positions(positions, holds=[0.0, 1.0, 0.0, 0.0, 0.0])
        with pytest.raises(InputError, match="rests at keyframe 1"):
            interpolate(held, fps=10, curve=curve, orient="path")


@pytest.mark.parametrize("orient", [o for o in ORIENTS if o != "keys"])
@pytest.mark.parametrize("method", METHODS)
def test_outputs_are_rigid_for_every_method(method, orient):
    """linear's lerped matrices are not rigid, but aiming replaces their rotation: rigid frames,
    with the centres of linear's curve."""
    keys, _ = _moving_target_keys()
    path = quiet(interpolate, keys, frames=300, method=method, orient=orient)
    _check_rigid(path)
    _check_level(path)
    plain = quiet(interpolate, keys, frames=300, method=method)
    np.testing.assert_array_equal(path.positions, plain.positions)


# ---------------------------------------------------------------------------------------------
# Through the CLI

ORBIT_YAML = """
keyframes:
  - {time: 0, position: [5, 1.5, 0], look_at: [0, 0, 0]}
  - {time: 2, position: [0, 1.5, -5], look_at: [0, 0, 0]}
  - {time: 4, position: [-5, 1.5, 0], look_at: [0, 0, 0]}
  - {time: 6, position: [0, 1.5, 5], look_at: [0, 0, 0]}
"""
POSITIONS_YAML = """
keyframes:
  - {time: 0, position: [0, 0, 0]}
  - {time: 1, position: [4, 1, -2]}
  - {time: 2.5, position: [7, 0.5, -6]}
"""


def _table(text):
    lines = [line for line in text.strip().splitlines() if not line.startswith("#")]  # the axes comment
    return np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def _csv_view(table):
    """The view direction -z of each CSV row's quaternion (x, y, z, w)."""
    from scipy.spatial.transform import Rotation

    return -Rotation.from_quat(table[:, 5:9]).as_matrix()[:, :, 2]


def test_cli_orient_target(cli, write_keys):
    result = cli("interp", str(write_keys(ORBIT_YAML)), "-n", "61", "--orient", "target", "--loop", "-m", "quaternion")
    assert result.exit_code == 0, result.stderr
    table = _table(result.stdout)
    assert len(table) == 61
    centres = table[:, 2:5]
    assert _angle(_csv_view(table), -centres).max() < 1e-9
    assert np.abs(centres[:, 1] - 1.5).max() < 1e-12
    np.testing.assert_allclose(table[-1, 2:5], [5.0, 1.5, 0.0], rtol=0, atol=1e-12)


def test_cli_orient_path(cli, write_keys):
    result = cli("interp", str(write_keys(POSITIONS_YAML)), "-n", "50", "--orient", "path")
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""  # no orientations to ignore
    assert len(_table(result.stdout)) == 50
    warned = cli("interp", str(write_keys(ORBIT_YAML)), "-n", "50", "--orient", "path")
    assert warned.exit_code == 0
    assert "--orient path ignores the keys' orientations" in warned.stderr


@pytest.mark.parametrize("text,args,message", [
    (POSITIONS_YAML, [], "have a position but no orientation"),
    (POSITIONS_YAML, ["--orient", "target"], "keyframes 0, 1, 2 have none"),
    (ORBIT_YAML.replace("look_at: [0, 0, 0]}\n  - {time: 4", "quaternion: {x: 0, y: 0, z: 0, w: 1}}\n  - {time: 4"),
     ["--orient", "target"], "keyframe 1 has none"),
    ("keyframes:\n  - {position: [1, 2, 3]}\n  - {position: [1, 2, 3]}\n", ["--orient", "path"], "the velocity (the camera stops there) is zero"),
    (POSITIONS_YAML, ["--orient", "sideways"], "sideways"),
])
def test_cli_bad_orientation_exits_2(cli, write_keys, text, args, message):
    result = cli("interp", str(write_keys(text)), "-n", "10", *args)
    assert result.exit_code == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr + result.stdout


def test_target_says_when_it_drops_a_keys_roll():
    keys = keyframes_from_document({"keyframes": [
        {"position": [5, 0, 0], "look_at": [0, 0, 0], "up": [0, 1, 1]},
        {"position": [0, 0, 5], "look_at": [0, 0, 0]},
    ]})
    with pytest.warns(CamlieWarning, match="roll of keyframe 0"):
        interpolate(keys, frames=5, orient="target")


@pytest.mark.parametrize("curve", SMOOTH)
def test_path_orientation_closes_a_loop(curve):
    """Round the seam the view direction is the same at the last frame as at the first."""
    orbit = Keyframes.from_positions([[5, 0, 0], [0, 0, -5], [-5, 0, 0], [0, 0, 5]])
    path = quiet(interpolate, orbit, frames=101, curve=curve, loop=True, orient="path")
    np.testing.assert_allclose(path.poses[-1], path.poses[0], atol=1e-12)
