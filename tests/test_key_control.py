"""Per-key control (:mod:`camlie.easing`, :mod:`camlie.curves.legs`): a key's ``ease_in`` and
``ease_out``, the ``interpolation`` of the leg leaving it (``smooth``, ``linear``, ``step``), and its
own ``overshoot``.

- The legs' clocks (property tests): monotone, every knot kept exactly, ``w'`` and ``w''`` equal
  to central differences of ``w`` (to 1e-6 of the leg's speed scale at a step of 1e-5 of the leg:
  the differences' own error is ``h^2 w''' / 6``, about 1e-9 here), speed 0 at an eased end and 1
  (the curve's own) at the others, at most ``1 + 15/16``.
- On the spline: every key passed at its time, exactly; at an eased key the body twist rate is 0
  (to 1e-12 of the path's mean rate); continuity measured by :func:`camlie.metrics.classify_jumps`
  as in tests/test_curves.py: ``c2`` with ``smooth`` eases stays C2, a ``linear`` ease is C1; the
  path through space is the same as without eases (positions of the eased path are positions of
  the plain one at the re-timed clock, to 1e-12).
- ``linear`` legs equal the method's geodesic between their keys (the two-key path) to 1e-12, and
  the other legs are the curve without linear legs, bit for bit; their lens channels are straight.
- ``step`` legs hold their first key bit for bit until the next key's time.
- A key's ``overshoot: none`` limits its own tangents: the legs between two limited keys stay in
  their hull (as tests/test_overshoot.py), the keys not limited keep the default's tangents.
- Files: the fields read, refused with the keyframe and field named, written back by
  ``camlie.keyfile.dump`` and read again to the same keys; the CLI through a subprocess.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import camlie
from camlie.choices import EASE_CURVES
from camlie.easing import leg_clocks
from camlie.errors import CamlieWarning, InputError
from camlie.keyfile import dump
from camlie.keyframes import Keyframes
from camlie.metrics import classify_jumps
from camlie.spline import CameraSpline
from tests.strategies import generic_key_sets, quiet
from tests.test_overshoot import beyond_turn, legs, outside_box, zigzag
from tests.test_spline import check_rates

SOME = settings(max_examples=25, deadline=None)


@st.composite
def clocks(draw):
    """Knots, per-key eases (each leg's two adding up to at most 1) and their curves."""
    count = draw(st.integers(2, 6))
    knots = np.concatenate([[draw(st.floats(-5, 5))], draw(st.lists(st.floats(0.2, 3.0), min_size=count - 1, max_size=count - 1))])
    knots = np.cumsum(knots)
    fraction = st.one_of(st.just(0.0), st.floats(0.05, 0.5))  # w''' ~ 12 / a^3 sets the differences' error
    ease_in = np.array([0.0] + [draw(fraction) for _ in range(count - 1)])
    ease_out = np.array([draw(fraction) for _ in range(count - 1)] + [0.0])
    curves = np.array([draw(st.sampled_from(EASE_CURVES)) for _ in range(count)])
    return knots, ease_in, ease_out, curves


@SOME
@given(case=clocks())
def test_a_legs_clock_keeps_its_knots_and_is_monotone_with_the_rates_it_claims(case):
    knots, ease_in, ease_out, curves = case
    clock = leg_clocks(ease_in, ease_out, curves, None, knots, False)
    if clock is None:
        assert not ease_in.any() and not ease_out.any()
        return
    assert np.array_equal(clock(knots), knots)
    h = np.diff(knots)
    u = np.linspace(0.0, 1.0, 2001)[1:-1]
    taus = (knots[:-1, None] + h[:, None] * u).ravel()
    warped = clock(taus)
    assert np.all(np.diff(warped) >= 0)
    first, second = clock.rates(taus)
    step = 1e-5 * np.repeat(h, len(u))
    # away from the ramps' ends, where the third derivative jumps (w'' too for a linear ramp) and differences straddle it
    at = np.tile(u, len(h))
    a, b = np.repeat(clock.start, len(u)), np.repeat(clock.end, len(u))
    corner = ((a > 0) & (np.abs(at - a) < 3e-5)) | ((b > 0) & (np.abs(at - (1 - b)) < 3e-5))
    linear = np.repeat((clock.start_ramp == 0) | (clock.end_ramp == 0), len(u))
    central = (clock(taus + step) - clock(taus - step)) / (2 * step)
    assert np.abs(first - central)[~(corner & linear)].max() <= 1e-6
    d_first = (clock.rates(taus + step)[0] - clock.rates(taus - step)[0]) / (2 * step)
    assert np.abs(second - d_first)[~corner].max() <= 1e-5 / h.min()
    eased = (ease_in > 0) | (ease_out > 0)
    leaving = clock.rates(knots[:-1])[0]  # the speed leaving each key, and arriving at each (just before it)
    arriving = clock.rates(np.nextafter(knots[1:], -np.inf))[0]
    np.testing.assert_allclose(leaving, np.where(eased[:-1], 0.0, 1.0), rtol=0, atol=0)
    np.testing.assert_allclose(arriving, np.where(eased[1:], 0.0, 1.0), rtol=0, atol=1e-9)
    assert first.max() <= 1 + 15 / 16 + 1e-12 and first.min() >= 0.0


def test_two_eases_over_more_than_the_leg_are_refused_naming_both_keys():
    with pytest.raises(InputError, match=r"keyframe 2, field 'ease_in': is 0.6 and keyframe 1's 'ease_out' is 0.5"):
        leg_clocks(np.array([0, 0, 0.6]), np.array([0, 0.5, 0]), None, None, np.array([0.0, 1.0, 2.0]), False)


def flythrough(**fields) -> Keyframes:
    keys = camlie.read_keyframes("examples/flythrough.yaml")
    return replace(keys, _poses_checked=True, **{name: np.asarray(value) for name, value in fields.items()})


EASED = dict(ease_in=[0, 0.4, 0, 0.3, 0, 0.5], ease_out=[0.3, 0.4, 0, 0.2, 0, 0])


@pytest.mark.parametrize("curve", ["catmull-rom", "c2", "piecewise"])
@pytest.mark.parametrize("method", ["lie", "quaternion"])
def test_eased_keys_are_passed_at_their_times_at_rest(curve, method):
    keys = flythrough(**EASED)
    spline = CameraSpline(keys, curve=curve, method=method)
    assert np.array_equal(spline(keys.times).poses, keys.poses)
    rates = spline(keys.times, order=1)
    mean = np.abs(spline(spline.frame_times(400), order=1)).mean()
    eased = (keys.ease_in > 0) | (keys.ease_out > 0)
    assert np.abs(rates[eased]).max() <= 1e-12 * mean
    assert np.linalg.norm(rates[~eased], axis=1).min() > 1e-3 * mean  # the others pass moving


@pytest.mark.parametrize("ramp, continuity", [("smooth", "C2"), ("smoother", "C2"), ("linear", "C1")])
def test_c2_stays_c2_through_smooth_eases_and_a_linear_ramp_is_c1(ramp, continuity):
    keys = flythrough(**EASED, ease_curve=[ramp] * 6)
    spline = CameraSpline(keys, curve="c2")
    result = classify_jumps(lambda t: spline(t).poses, spline.key_times)
    assert result["irregular"] == [] and result["continuity"] == continuity, result


def test_eases_retime_the_path_and_keep_its_way_through_space():
    plain = CameraSpline(flythrough())
    eased = CameraSpline(flythrough(**EASED))
    times = eased.frame_times(500)
    np.testing.assert_allclose(eased(times).poses, plain(eased.motion(times)).poses, rtol=0, atol=1e-12)
    assert not np.allclose(eased(times).poses, plain(times).poses)


@pytest.mark.parametrize("curve", ["catmull-rom", "c2"])
@pytest.mark.parametrize("method", ["lie", "quaternion"])
def test_a_linear_leg_is_the_methods_geodesic_and_the_other_legs_are_unchanged(curve, method):
    kinds = ["smooth", "smooth", "linear", "smooth", "smooth", "smooth"]
    keys, plain_keys = flythrough(interpolation=kinds), flythrough()
    spline, plain = CameraSpline(keys, curve=curve, method=method), CameraSpline(plain_keys, curve=curve, method=method)
    t0, t1 = keys.times[2], keys.times[3]
    on_leg = np.linspace(t0, t1, 41)
    two = CameraSpline(Keyframes.from_poses(keys.poses[2:4], times=keys.times[2:4]), method=method)
    np.testing.assert_allclose(spline(on_leg).poses, two(on_leg).poses, rtol=0, atol=1e-12)
    elsewhere = spline.frame_times(301)
    elsewhere = elsewhere[(elsewhere < t0) | (elsewhere > t1)]
    assert np.array_equal(spline(elsewhere).poses, plain(elsewhere).poses)
    assert classify_jumps(lambda t: spline(t).poses, spline.key_times)["continuity"] == "C0"


def test_a_linear_legs_lens_is_straight_between_its_keys():
    keys = flythrough(interpolation=["smooth", "linear", "smooth", "smooth", "smooth", "smooth"], fov=[50, 40, 30, 35, 60, 45])
    spline = CameraSpline(keys)
    t = np.linspace(keys.times[1], keys.times[2], 21)
    zoom = np.log(np.tan(np.radians(spline(t).fov) / 2))
    line = np.linspace(zoom[0], zoom[-1], 21)
    np.testing.assert_allclose(zoom, line, rtol=0, atol=1e-12)


@pytest.mark.parametrize("curve", ["catmull-rom", "c2"])
def test_a_step_leg_holds_its_first_key_then_cuts_to_the_next(curve):
    keys = flythrough(interpolation=["smooth", "smooth", "step", "smooth", "smooth", "smooth"], fov=[50, 40, 30, 35, 60, 45])
    spline = CameraSpline(keys, curve=curve)
    during = np.linspace(keys.times[2], keys.times[3], 50, endpoint=False)
    path = spline(during)
    assert np.array_equal(path.poses, np.broadcast_to(keys.poses[2], path.poses.shape))
    assert np.array_equal(path.fov, np.full(50, 30.0))
    assert np.array_equal(spline(keys.times[3:4]).poses[0], keys.poses[3])
    assert np.array_equal(spline(during, order=1), np.zeros((50, 6)))
    arriving = spline(np.array([keys.times[2] - 1e-7, keys.times[3] + 1e-7]), order=1)  # at rest before and after the cut
    assert np.abs(arriving).max() < 1e-5


def test_a_keys_overshoot_keeps_both_its_legs_in_their_box():
    keys = zigzag()
    allowed = CameraSpline(keys, method="quaternion")
    every = CameraSpline(keys, method="quaternion", overshoot="none")
    own = CameraSpline(replace(keys, overshoot=np.array(["none"] * 5), _poses_checked=True), method="quaternion")
    times = allowed.frame_times(301)
    assert np.array_equal(own(times).poses, every(times).poses)
    some = CameraSpline(replace(keys, overshoot=np.array(["allow", "allow", "allow", "none", "allow"]), _poses_checked=True),
                        method="quaternion")
    path, at_keys = legs(some, 5)
    default = legs(allowed, 5)[0]
    # the default leaves the box on legs 0 and 2; marking key 3 keeps legs 2 and 3 (which meet there) in
    # theirs, and leaves leg 0 (keys 0 and 1, not neighbours of key 3) as it was
    assert outside_box(default[2:3], at_keys[2:4]) > 1e-2 and outside_box(default[0:1], at_keys[0:2]) > 1e-2
    for leg in (2, 3):
        assert outside_box(path[leg:leg + 1], at_keys[leg:leg + 2]) <= 1e-12, leg
        assert beyond_turn(path[leg:leg + 1], at_keys[leg:leg + 2]) <= 1e-12, leg
    np.testing.assert_array_equal(path[0], default[0])


def test_marking_one_key_does_not_push_its_leg_out_past_the_other():
    """Keys at x = 0, 3, 3.1, 6 with key 1 marked: limiting key 1 alone flattened it and let key 2's
    tangent swing the leg back past key 1 (x 2.874, where the default reaches 2.945); key 2, its
    neighbour, is limited too, so the leg stays between them."""
    poses = np.tile(np.eye(4), (4, 1, 1))
    poses[:, 0, 3], poses[:, 1, 3] = [0.0, 3.0, 3.1, 6.0], [0.0, 0.0, 0.1, 0.0]
    keys = Keyframes.from_poses(poses, times=[0.0, 1.0, 2.0, 3.0], overshoot=["allow", "none", "allow", "allow"])
    path, at_keys = legs(CameraSpline(keys, method="quaternion"), 4)
    assert outside_box(path[0:2], at_keys[0:3]) <= 1e-12 and outside_box(path[1:2], at_keys[1:3]) <= 1e-12


def test_a_keys_overshoot_with_c2_is_said_to_do_nothing():
    keys = replace(zigzag(), overshoot=np.array(["allow", "none", "allow", "allow", "allow"]), _poses_checked=True)
    with pytest.warns(CamlieWarning, match=r"keyframe 1's 'overshoot: none' limits .*c2's tangents come from one solve"):
        marked = CameraSpline(keys, curve="c2")
    times = marked.frame_times(101)
    assert np.array_equal(marked(times).poses, CameraSpline(zigzag(), curve="c2")(times).poses)


def test_compare_and_plot_run_on_the_per_key_example(tmp_path):
    for args in (["compare", "examples/shots.yaml"], ["plot", "examples/shots.yaml", "-c", "catmull-rom,c2,piecewise",
                                                      "-o", str(tmp_path / "shots.png")]):
        run = subprocess.run([sys.executable, "-m", "camlie", *args], capture_output=True, text=True)
        assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
        assert "keyframe 3's 'overshoot: none'" in run.stderr  # said once for c2, not refused


def test_constant_speed_refuses_a_keys_ease():
    with pytest.raises(InputError, match="constant.*cannot ease to rest or step at keyframe 0"):
        CameraSpline(flythrough(**EASED), speed="constant")


@SOME
@given(keys=generic_key_sets(3, 6, 0.3, 1.5), data=st.data())
def test_random_keys_with_eases_steps_and_linear_legs_pass_every_key(keys, data):
    poses, times = keys
    n = len(poses)
    kinds = np.array(data.draw(st.lists(st.sampled_from(["smooth", "linear", "step"]), min_size=n, max_size=n)))
    ease = data.draw(st.lists(st.sampled_from([0.0, 0.25, 0.5]), min_size=n, max_size=n))
    spline = quiet(CameraSpline, Keyframes.from_poses(poses, times=times, interpolation=kinds, ease_in=ease, ease_out=ease[::-1]),
                   curve=data.draw(st.sampled_from(["catmull-rom", "c2"])))
    np.testing.assert_allclose(spline(times).poses, poses, rtol=0, atol=1e-12 * (1 + np.abs(poses).max()))
    frames = spline.sample(200)
    assert np.isfinite(frames.poses).all()


KEYS = """\
keyframes:
  - {time: 0, position: [0, 0, 0], look_at: [0, 0, -5], ease_out: 0.4}
  - {time: 2, position: [2, 0, 0], look_at: [0, 0, -5], ease_in: smoother, interpolation: linear}
  - {time: 3, position: [3, 1, 0], look_at: [0, 0, -5], interpolation: hold, overshoot: none}
  - {time: 5, position: [4, 1, 2], look_at: [0, 0, -5], ease_out: 0.5, ease_curve: linear}
  - {time: 6, position: [4, 2, 2], look_at: [0, 0, -5]}
"""


def test_the_fields_read_and_write_back(tmp_path):
    source = tmp_path / "keys.yaml"
    source.write_text(KEYS)
    keys = camlie.read_keyframes(source)
    np.testing.assert_array_equal(keys.ease_in, [0, 0.5, 0, 0, 0])
    np.testing.assert_array_equal(keys.ease_out, [0.4, 0, 0, 0.5, 0])
    assert keys.ease_curve.tolist() == ["smooth", "smoother", "smooth", "linear", "smooth"]
    assert keys.interpolation.tolist() == ["smooth", "linear", "step", "smooth", "smooth"]
    assert keys.overshoot.tolist() == ["allow", "allow", "none", "allow", "allow"]
    again = tmp_path / "again.yaml"
    dump.write_keyframes(keys, again)
    back = camlie.read_keyframes(again)
    for name in ("ease_in", "ease_out", "ease_curve", "interpolation", "overshoot"):
        assert getattr(back, name).tolist() == getattr(keys, name).tolist(), name
    times = np.linspace(0, 6, 61)
    assert np.array_equal(CameraSpline(back)(times).poses, CameraSpline(keys)(times).poses)


@pytest.mark.parametrize("line, message", [
    ("ease_in: 1.5", "keyframe 1, field 'ease_in': is 1.5; an ease is the fraction of the leg"),
    ("ease_in: fast", "keyframe 1, field 'ease_in': is 'fast'; give a fraction of the leg from 0 to 1, or a named curve"),
    ("ease_in: true", "keyframe 1, field 'ease_in': is True; give a fraction of the leg from 0 to 1"),
    ("overshoot: no", "field 'overshoot': is False (YAML reads a bare yes, no, on or off as true or false"),
    ("interpolation: bezier", "keyframe 1, field 'interpolation': is 'bezier'; choose"),
    ("ease_in: 0.7", "keyframe 1, field 'ease_in': is 0.7 and keyframe 0's 'ease_out' is 0.4"),
    ("ease_in: linear, ease_out: smooth", "keyframe 1, field 'ease_curve': the eases name 'linear' (ease_in) and 'smooth' (ease_out)"),
])
def test_bad_fields_are_refused_naming_the_key_and_field(tmp_path, line, message):
    source = tmp_path / "keys.yaml"
    source.write_text(KEYS.replace("ease_in: smoother, interpolation: linear", line))
    out = tmp_path / "out.csv"
    run = subprocess.run([sys.executable, "-m", "camlie", "interp", str(source), "-n", "20", "-o", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 2 and message in run.stderr and "Traceback" not in run.stderr, run.stderr
    assert not out.exists()


def test_the_cli_writes_a_path_that_steps_and_eases(tmp_path):
    source = tmp_path / "keys.yaml"
    source.write_text(KEYS)
    run = subprocess.run([sys.executable, "-m", "camlie", "interp", str(source), "--fps", "10", "-f", "csv"],
                         capture_output=True, text=True, check=True)
    rows = np.array([line.split(",") for line in run.stdout.splitlines() if line[:1].isdigit()], dtype=float)
    held = rows[(rows[:, 1] >= 3) & (rows[:, 1] < 5)]
    assert len(held) == 20 and np.all(held[:, 2:] == held[0, 2:])
    assert np.allclose(held[0, 2:5], [3, 1, 0], rtol=0, atol=1e-15)
    start = rows[:3, 2]  # eased out of the first key: slow, then faster
    assert 0 < start[1] - start[0] < start[2] - start[1]


@pytest.mark.parametrize("curve", ["catmull-rom", "c2", "piecewise"])
@pytest.mark.parametrize("method", ["lie", "quaternion"])
def test_the_rates_of_eased_linear_and_step_legs_agree_with_central_differences(method, curve):
    """tests/test_spline.py's check of the rates (order 1 and 2) against differences of the poses,
    away from the keys and the ramps' ends (where the clock's third derivative jumps)."""
    keys = flythrough(**EASED, interpolation=["smooth", "smooth", "linear", "step", "smooth", "smooth"])
    with pytest.warns(CamlieWarning, match="keyframe 3's 'ease_out' is on a leg that steps"):
        spline = CameraSpline(keys, curve=curve, method=method)
    clock = spline._legs
    assert clock is not None
    h = np.diff(clock.knots)
    ramps = np.concatenate([clock.knots[:-1] + clock.start * h, clock.knots[1:] - clock.end * h])
    check_rates(spline, marks=ramps)


def test_validate_says_what_each_leg_does():
    """``camlie validate``'s segments (camlie.report.segment_table) note linear and step legs and
    the eases, the ones a key's one ease implies too (examples/shots.yaml's key 1 eases in, so out)."""
    from camlie.report import segment_table

    notes = [row["notes"] for row in segment_table(camlie.read_keyframes("examples/shots.yaml"))]
    assert notes == ["eases out over 0.5 of it; eases in over 0.4 of it", "linear (the geodesic); eases out over 0.4 of it",
                     "step: stays at key 2, cuts to key 3", "", "eases in over 0.5 of it"]


def test_a_linear_legs_lens_eases_with_the_camera_at_resting_keys():
    """A linear leg from a held key to a step (both resting keys): the pose's geodesic eases in and out
    there, and so does the lens: its rate is 0 leaving the hold and arriving at the step."""
    keys = flythrough(interpolation=["smooth", "linear", "step", "smooth", "smooth", "smooth"], fov=[50, 40, 30, 35, 60, 45],
                      holds=[0, 0.5, 0, 0, 0, 0])
    spline = CameraSpline(keys)
    leaving, arriving = keys.times[1] + 0.5, keys.times[2]
    rates = spline.channels(np.array([leaving, arriving - 1e-9]), order=1)["fov"]
    assert np.abs(rates).max() < 1e-6, rates
    twist = spline(np.array([leaving, arriving - 1e-9]), order=1)
    assert np.abs(twist).max() < 1e-6


def test_no_times_give_empty_rates_with_linear_legs():
    spline = CameraSpline(flythrough(interpolation=["smooth", "linear", "smooth", "smooth", "smooth", "smooth"]))
    assert spline(np.array([]), order=1).shape == (0, 6) and spline(np.array([]), order=2).shape == (0, 6)


def test_orient_path_names_the_step_where_the_camera_rests():
    keys = flythrough(interpolation=["smooth", "smooth", "step", "smooth", "smooth", "smooth"])
    with pytest.raises(InputError, match=r"rests at keyframe 2 \(either side of a step, the camera rests\).*drop the step"):
        quiet(CameraSpline, keys, orient="path")(keys.times)


def test_fields_that_do_nothing_say_so():
    with pytest.warns(CamlieWarning, match="keyframe 5's interpolation 'linear' is for the leg leaving it"):
        CameraSpline(flythrough(interpolation=["smooth"] * 5 + ["linear"]))
    with pytest.warns(CamlieWarning, match="keyframe 3's 'ease_in' is on a leg that steps"):
        spline = CameraSpline(flythrough(interpolation=["smooth", "smooth", "step", "smooth", "smooth", "smooth"],
                                         ease_in=[0, 0, 0, 1.0, 0, 0]))
    assert spline._legs is not None and spline._legs.start[3] == 0.0  # not a whole-leg ease out of key 3


def test_the_library_takes_what_files_take():
    keys = Keyframes.from_poses(flythrough().poses, ease_in=[0, "smoother", 0, 0.25, 0, 0], interpolation=["hold"] + ["smooth"] * 5)
    assert keys.ease_in.tolist() == [0, 0.5, 0, 0.25, 0, 0] and keys.ease_curve[1] == "smoother"
    assert keys.interpolation[0] == "step"
    with pytest.raises(InputError) as raised:
        Keyframes.from_poses(flythrough().poses, ease_in=[0, np.inf, 0, 0, 0, 0])
    assert str(raised.value).count("keyframe 1, field 'ease_in'") == 1


def test_validate_refuses_eases_that_interp_refuses(tmp_path):
    source = tmp_path / "sum.yaml"
    source.write_text(KEYS.replace("ease_in: smoother, interpolation: linear", "ease_in: 0.7"))
    for command in (["validate", str(source)], ["interp", str(source), "-n", "10", "-f", "csv"]):
        run = subprocess.run([sys.executable, "-m", "camlie", *command], capture_output=True, text=True)
        assert run.returncode == 2 and "together 1.1 of the leg" in run.stderr, (command, run.stderr)
