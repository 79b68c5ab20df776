"""The hand-held shake (:mod:`camlie.shake`): reproducible from its seed, within its amplitude,
zero at ``steady`` keys, C2, rigid, at the frequency it is given; and through the CLI.

- One seed gives the same bytes (whatever frames are asked for together), another seed other poses.
- Amplitude: the shaken pose turns at most ``degrees`` from the unshaken one and its centre moves
  at most ``metres`` (``1e-12`` of rounding), and over a long path it gets past half of each (the
  bound is not loose by orders of magnitude).
- A steady key's frame is the unshaken key exactly (bit for bit).
- C2: :func:`camlie.metrics.classify_jumps` (as in tests/test_curves.py) at the noise's knots, the
  steady keys, their ramps' ends and the keys, on a ``c2`` base path, finds no jump.
- Rigid: ``|R^T R - I| < 1e-13``, ``det R = 1``.
- Frequency: the rotation's coordinates cross zero ``2 hz`` times a second within 25%, over 200
  cycles (the B-spline's measured 0.39 crossings a knot, 5 knots a cycle).
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie import so3
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.metrics import classify_jumps
from camlie.shake import KNOTS_PER_CYCLE, Shake, ShakeNoise
from camlie.spline import CameraSpline
from tests.test_spline import check_rates, keys_through_a_scene
from tests.strategies import rot

SOME = settings(max_examples=15, deadline=None)


def keys(steady=(True, False, False, True, False)) -> Keyframes:
    """Five keys round a scene, 1.3 to 2.1 s apart, some marked steady."""
    positions = np.array([[5.0, 1.5, 0.0], [1.0, 1.0, -5.0], [-4.0, 2.5, -1.0], [-1.0, 1.5, 6.0], [4.0, 0.5, 4.0]])
    poses = np.tile(np.eye(4), (5, 1, 1))
    poses[:, :3, :3] = [rot("y", a) @ rot("x", -0.2) for a in (1.6, 3.0, 4.3, 5.8, 7.0)]
    poses[:, :3, 3] = positions
    return Keyframes.from_poses(poses, times=np.array([0.0, 1.5, 2.8, 4.9, 6.3]), steady=np.array(steady))


def angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(so3.log(np.swapaxes(a[:, :3, :3], -1, -2) @ b[:, :3, :3]), axis=-1)


@SOME
@given(seed=st.integers(0, 2**32), degrees=st.floats(0.1, 5.0), metres=st.floats(0.0, 0.2), hz=st.floats(0.5, 8.0))
def test_within_its_amplitude_rigid_and_reproducible(seed, degrees, metres, hz):
    times = np.linspace(0.0, 6.3, 2001)
    plain = CameraSpline(keys())(times).poses
    shake = Shake(degrees=degrees, metres=metres, hz=hz, seed=seed)
    shaken = CameraSpline(keys(), shake=shake)(times).poses
    turn = np.degrees(angles(plain, shaken))
    move = np.linalg.norm(shaken[:, :3, 3] - plain[:, :3, 3], axis=-1)
    assert turn.max() <= degrees * (1 + 1e-12)
    assert move.max() <= metres * (1 + 1e-12) + 1e-12
    assert so3.orthonormality_error(shaken[:, :3, :3]).max() < 1e-13
    np.testing.assert_allclose(np.linalg.det(shaken[:, :3, :3]), 1.0, rtol=0, atol=1e-13)
    again = CameraSpline(keys(), shake=Shake(degrees=degrees, metres=metres, hz=hz, seed=seed))
    assert np.array_equal(np.vstack([again(times[::2]).poses, again(times[1::2]).poses]),
                          np.vstack([shaken[::2], shaken[1::2]]))  # the same bytes, in any batches
    other = CameraSpline(keys(), shake=Shake(degrees=degrees, metres=metres, hz=hz, seed=seed + 1))(times).poses
    assert np.degrees(angles(other, shaken)).max() > 0.01 * degrees


def test_the_amplitude_is_reached_within_a_factor_of_two():
    noise = ShakeNoise(Shake(degrees=2.0, metres=0.05, hz=3.0, seed=7), 0.0, 100.0, np.array([]), loop=False)
    twists = noise(np.linspace(0.0, 100.0, 100_001))
    assert 0.5 < np.degrees(np.linalg.norm(twists[:, 3:], axis=-1).max()) / 2.0 <= 1.0
    assert 0.5 < np.linalg.norm(twists[:, :3], axis=-1).max() / 0.05 <= 1.0


@pytest.mark.parametrize("hz", [0.5, 2.0, 7.0])
def test_it_wanders_at_its_frequency(hz):
    seconds = 200 / hz
    noise = ShakeNoise(Shake(degrees=1.0, hz=hz, seed=3), 0.0, seconds, np.array([]), loop=False)
    rotation = noise(np.linspace(0.0, seconds, 200 * 200))[:, 3:]
    crossings = np.mean([np.count_nonzero(np.diff(np.sign(rotation[:, i]))) for i in range(3)]) / seconds
    assert crossings == pytest.approx(2 * hz, rel=0.25)


def test_steady_keys_are_the_unshaken_keys_exactly():
    spline = CameraSpline(keys(), shake=Shake(degrees=3.0, metres=0.1, seed=1))
    plain = CameraSpline(keys())
    at = spline.key_times[[0, 3]]
    assert np.array_equal(spline(at).poses, plain(at).poses)
    assert np.array_equal(spline(at).poses, keys().poses[[0, 3]])
    moved = spline.key_times[[1, 2, 4]]
    assert np.all(angles(spline(moved).poses, plain(moved).poses) > 0)  # the other keys shake


@pytest.mark.parametrize("method", ["lie", "quaternion"])
@pytest.mark.parametrize("seed", [0, 5])
def test_the_shaken_path_is_c2(method, seed):
    shake = Shake(degrees=2.0, metres=0.05, hz=1.5, seed=seed)
    spline = CameraSpline(keys(), method=method, curve="c2", shake=shake)
    steady = spline.key_times[[0, 3]]
    knots = np.arange(0.0, 6.3, 1 / (KNOTS_PER_CYCLE * shake.hz))
    probes = np.unique(np.concatenate([knots, spline.key_times, steady + 1 / shake.hz, steady - 1 / shake.hz, [6.3]]))
    probes = probes[(probes >= 0) & (probes <= 6.3)]
    probes = probes[np.concatenate([[True], np.diff(probes) > 0.02])]  # no two probes closer than 0.02 s
    result = classify_jumps(lambda t: spline(t).poses, probes)
    assert result["irregular"] == [] and result["continuity"] == "C2", result


def test_a_loop_shakes_seamlessly():
    spline = CameraSpline(keys(steady=(False,) * 5), loop=True, shake=Shake(degrees=2.0, metres=0.05, seed=2))
    ends = spline(np.array([spline.start, spline.end])).poses
    np.testing.assert_allclose(ends[0], ends[1], rtol=0, atol=1e-12)
    result = classify_jumps(lambda t: spline(t).poses, spline.key_times, closed=True)
    assert result["keys"] and all(row["velocity_class"] == "smooth" for row in result["keys"]), result


@pytest.mark.parametrize("options", [{}, {"loop": True}, {"orient": "target"}, {"curve": "c2", "method": "quaternion"}],
                         ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()) or "default")
def test_a_shaken_paths_rates_agree_with_central_differences(options):
    """As tests/test_spline.py checks every spline's rates, away from the keys and from the shake's
    own knots (where its third derivative jumps), with steady keys (the window's ramps) and a roll."""
    scene = replace(keys_through_a_scene(), steady=np.array([True, False, False, True, False]),
                    roll=np.array([0.0, 10.0, -5.0, 0.0, 20.0]), _poses_checked=True)
    spline = CameraSpline(scene, shake=Shake(degrees=2.0, metres=0.05, hz=0.7, seed=4), **options)
    noise = spline._noise
    assert noise is not None
    knots = noise.start + noise.step * np.arange(-noise.count, 2 * noise.count + 4)
    ramps = np.concatenate([noise.steady - noise.ramp, noise.steady + noise.ramp])  # the window's C2 joins
    check_rates(spline, marks=np.concatenate([knots, ramps]))


@pytest.mark.parametrize("bad, field", [({"degrees": -1.0}, "degrees"), ({"metres": float("nan")}, "metres"),
                                        ({"hz": 0.0}, "hz"), ({"seed": -2}, "seed"), ({"seed": 1.5}, "seed")])
def test_a_bad_shake_is_named(bad, field):
    with pytest.raises(InputError, match=field):
        Shake(**bad)


YAML = """
keyframes:
  - {time: 0, position: [0, 0, 5], look_at: [0, 0, 0], steady: true}
  - {time: 2, position: [5, 1, 0], look_at: [0, 0, 0]}
  - {time: 4, position: [0, 2, -5], look_at: [0, 0, 0]}
  - {time: 6, position: [-5, 0, 0], look_at: [0, 0, 0], steady: true}
"""


def camlie(*args, stdin=YAML):
    return subprocess.run([sys.executable, "-m", "camlie", *args], input=stdin, capture_output=True, text=True)


def frames(out: str) -> np.ndarray:
    return np.loadtxt([line for line in out.splitlines() if not line.startswith("#")][1:], delimiter=",")


def test_cli_shake_is_reproducible_and_zero_at_steady_keys():
    one = camlie("interp", "-", "-n", "61", "--shake", "1,0.02", "--shake-hz", "3", "--shake-seed", "4")
    assert one.returncode == 0, one.stderr
    assert one.stdout == camlie("interp", "-", "-n", "61", "--shake", "1,0.02", "--shake-hz", "3", "--shake-seed", "4").stdout
    other = camlie("interp", "-", "-n", "61", "--shake", "1,0.02", "--shake-hz", "3", "--shake-seed", "5")
    plain = frames(camlie("interp", "-", "-n", "61").stdout)
    a, b = frames(one.stdout), frames(other.stdout)
    assert not np.allclose(a, b)
    assert np.array_equal(a[[0, -1]], plain[[0, -1]])  # the steady keys
    assert np.abs(a[:, 2:5] - plain[:, 2:5]).max() <= 0.02


@pytest.mark.parametrize("args, words", [(["--shake", "1,x"], "DEG or DEG,M"), (["--shake", "-1"], "--shake"),
                                         (["--shake", "1,2,3"], "DEG or DEG,M")])
def test_cli_bad_shake(args, words):
    result = camlie("interp", "-", "-n", "5", *args)
    assert result.returncode == 2 and words in result.stderr and "Traceback" not in result.stderr, result.stderr
    assert result.stdout == ""


def test_cli_shake_options_alone_are_ignored_with_a_warning():
    result = camlie("interp", "-", "-n", "5", "--shake-seed", "3")
    assert result.returncode == 0 and "--shake-hz and --shake-seed shape a --shake" in result.stderr


def test_the_schema_describes_steady():
    result = camlie("schema", stdin="")
    steady = json.loads(result.stdout)["$defs"]["Keyframe"]["properties"]["steady"]
    assert "shake" in steady["description"]
