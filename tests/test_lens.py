"""The lens, focus, f-stop and roll channels (:mod:`camlie.lens`, :mod:`camlie.channels`).

- Each channel is its key's own value at the moment the camera passes the key (to 1e-12, relative),
  with the curve, a loop, holds, an ease and constant speed.
- Its continuity class is measured, as ``camlie.jumps`` measures the pose's: one-sided four-point
  stencils at each key at a step ``h`` and ``h / 10``; a real jump stays (ratio over 0.5), a smooth
  key's shrinks (like ``h^3`` for the velocity, ``h^2`` for the acceleration: ratio under 0.05).
  ``piecewise`` jumps in velocity (C0), ``catmull-rom`` in acceleration only (C1), ``c2`` in neither
  at keys where the channel keeps going the same way (C2).
- Monotone keys give a monotone channel, every leg between its keys' values, positive (hypothesis).
- The closed-form time derivatives agree with central differences, the pose's with a roll too.
- CSV and JSON round trips, the conflicts refused with the key and field named, the horizon level
  to 1e-12, a focus target's distance, the sensor-fit rule, the schema.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import camlie
from camlie import lens
from camlie.errors import InputError
from camlie.jumps import one_sided_derivatives
from camlie.keyframes import Keyframes
from camlie.spline import CameraSpline
from tests.strategies import CURVES
from tests.test_spline import check_rates

UP = np.array([0.0, 1.0, 0.0])
POSITIONS = np.array([[0.0, 1.6, 9.0], [1.5, 1.5, 6.5], [2.0, 1.3, 4.0], [1.0, 1.2, 2.8], [-0.5, 1.1, 2.0], [-1.5, 1.4, 1.5]])
TIMES = np.array([0.0, 1.3, 2.1, 3.6, 4.4, 6.0])
FOCAL = np.array([24.0, 28.0, 35.0, 50.0, 70.0, 85.0])  # a zoom: increasing, with uneven steps
FOCUS = np.array([9.0, 7.0, 5.5, 3.0, 2.2, 1.8])  # a focus pull: decreasing
FSTOP = np.array([2.8, 3.2, 4.0, 5.6, 8.0, 11.0])
ROLL = np.array([0.0, 4.0, 9.0, 12.0, 14.0, 15.0])
CHANNEL_KEYS = {"focal_length": FOCAL, "focus_distance": FOCUS, "fstop": FSTOP, "roll": ROLL}


def keys(**channels: object) -> Keyframes:
    """Six keys aimed at the origin with the channels given (default: all of :data:`CHANNEL_KEYS`)."""
    given = channels or CHANNEL_KEYS
    return Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES, **given)


@pytest.mark.parametrize("curve", CURVES)
@pytest.mark.parametrize("options", [{}, {"loop": True}, {"ease": "smooth"}, {"speed": "constant"}, {"orient": "target"}],
                         ids=["plain", "loop", "ease", "constant", "target"])
def test_every_channel_is_its_keys_value_when_the_camera_passes_the_key(curve, options):
    spline = CameraSpline(keys(), curve=curve, **options)
    path = spline(spline.key_times[:6])
    for name, want in CHANNEL_KEYS.items():
        got = getattr(path, name)
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12), (name, got - want)
    assert np.allclose(path.fov, lens.fov_of_zoom(lens.zoom_of("focal_length", FOCAL, 16 / 9)), rtol=1e-12)


def test_holds_rest_every_channel():
    held = Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES + np.array([0, 0, 0.5, 0.5, 0.5, 0.5]),
                                    holds=np.array([0, 0.5, 0, 0, 0, 0.0]), **CHANNEL_KEYS)
    spline = CameraSpline(held, curve="c2")
    path = spline(np.linspace(1.3, 1.8, 11))
    for name, want in CHANNEL_KEYS.items():
        assert np.all(getattr(path, name) == want[1]), name
    # the channels leave the hold smoothly: their rate is 0 at both of its ends
    for t in (1.3, 1.8):
        assert all(abs(v[0]) < 1e-9 for v in spline.channels(np.array([t]), order=1).values())


def channel_jumps(spline: CameraSpline, name: str, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Relative velocity and acceleration jumps of channel ``name`` at the interior keys, from the
    one-sided four-point stencils of :func:`camlie.jumps.one_sided_derivatives` at step ``h``."""
    times = spline.key_times[1:-1]
    offsets = np.arange(-3, 4)
    samples = spline.channels((times[:, None] + offsets * h).ravel())[name].reshape(len(times), 7, 1)
    vm, vp, am, ap = one_sided_derivatives(samples - samples[:, 3:4], h)
    speed = np.abs(vm).max() + np.abs(vp).max()
    return np.abs(vp - vm)[:, 0] / speed, np.abs(ap - am)[:, 0] / speed


@pytest.mark.parametrize("curve,smooth", [("piecewise", 0), ("catmull-rom", 1), ("c2", 2)])
@pytest.mark.parametrize("name", ["fov", "focal_length", "focus_distance", "fstop", "roll"])
def test_each_channel_has_its_curves_continuity_class(curve, smooth, name):
    spline = CameraSpline(keys(), curve=curve)
    h = 1e-3
    v1, a1 = channel_jumps(spline, name, h)
    v2, a2 = channel_jumps(spline, name, h / 10)
    if smooth == 0:
        assert np.all(v1 > 1e-3) and np.all(v2 / v1 > 0.5), (v1, v2)
        return
    assert np.all((v2 < 1e-9) | (v2 / v1 < 0.05)), (v1, v2)
    # c2 is C1 at the keys its monotone constraint fixes (held, turning or clipped keys): a jump there
    channels = spline._channels
    column = channels.columns.index("zoom" if name in ("fov", "focal_length") else name)
    c1 = np.ones(4, dtype=bool) if smooth == 1 else channels.curve.c1_keys[1:-1, column]
    assert np.all(a2[c1] / a1[c1] > 0.5) and np.all(a1[c1] > 1e-3), (a1, a2, c1)
    assert np.all((a2[~c1] < 1e-6) | (a2[~c1] / a1[~c1] < 0.05)), (a1, a2, c1)
    assert smooth == 1 or (~c1).sum() >= 2  # and C2 at most keys of these gentle channels


def test_c2_is_c1_where_the_channel_turns_back_and_c2_elsewhere():
    turning = np.array([24.0, 35.0, 50.0, 35.0, 28.0, 24.0])  # a zoom in, then out
    spline = CameraSpline(keys(focal_length=turning), curve="c2")
    channels = spline._channels
    assert channels.curve.c1_keys[:, channels.columns.index("zoom")].tolist() == [False, False, True, False, False, False]
    assert channels.column("zoom", spline.schedule.knots[2:3], 1)[0] == 0.0  # it stops to turn
    _, a1 = channel_jumps(spline, "focal_length", 1e-3)
    _, a2 = channel_jumps(spline, "focal_length", 1e-4)
    assert a2[1] / a1[1] > 0.5 and np.all(np.delete((a2 < 1e-6) | (a2 / a1 < 0.05), 1)), (a1, a2)


def sampled(spline: CameraSpline, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Channel ``name`` at 64 times a leg, per leg ``(legs, 64)``, and the key values."""
    knots = spline.key_times
    s = np.linspace(0, 1, 64)
    times = (knots[:-1, None] + np.diff(knots)[:, None] * s).ravel()
    return spline.channels(times)[name].reshape(len(knots) - 1, 64), spline.channels(knots)[name]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.05, 3.0), min_size=5, max_size=5), st.lists(st.floats(0.2, 4.0), min_size=5, max_size=5),
       st.sampled_from(CURVES), st.booleans())
def test_monotone_keys_give_a_monotone_positive_channel(steps, legs, curve, zoom_out):
    focal = 10.0 * np.cumprod(np.concatenate([[1.0], 1.0 + np.array(steps)]))[::-1 if zoom_out else 1]
    times = np.concatenate([[0.0], np.cumsum(legs)])
    k = Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=times, focal_length=focal, fstop=focal / 10)
    spline = CameraSpline(k, curve=curve)
    for name in ("focal_length", "fov", "fstop"):
        values, at_keys = sampled(spline, name)
        steps_ = np.diff(values, axis=1) * np.sign(at_keys[-1] - at_keys[0])
        assert np.all(values > 0) and np.all(steps_ >= -1e-12 * np.abs(values[:, 1:])), name


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-30.0, 30.0), min_size=6, max_size=6), st.sampled_from(CURVES), st.booleans())
def test_no_leg_overshoots_its_keys(rolls, curve, loop):
    spline = CameraSpline(keys(roll=np.array(rolls)), curve=curve, loop=loop)
    values, at_keys = sampled(spline, "roll")
    lo, hi = np.minimum(at_keys[:-1], at_keys[1:]), np.maximum(at_keys[:-1], at_keys[1:])
    assert np.all(values >= lo[:, None] - 1e-12) and np.all(values <= hi[:, None] + 1e-12)


def rate_cases(case: str) -> tuple[Keyframes, dict[str, object]]:
    """Keys and options for the rates' test: every channel; a focus target (with a roll, and with a
    shake too: the focus follows the shaken camera); examples/dolly_zoom.yaml (its lens follows the
    unshaken camera's depth of the subject)."""
    target = dict(focus_target=np.tile([0.5, 1.0, 0.0], (6, 1)), roll=ROLL)
    if case == "dolly_zoom":
        return camlie.read_keyframes("examples/dolly_zoom.yaml"), {"shake": camlie.Shake(degrees=1.0, metres=0.02, hz=0.5)}
    if case == "focus_target":
        return keys(**target), {}
    if case == "focus_target_shaken":
        return keys(**target), {"shake": camlie.Shake(degrees=1.0, metres=0.02, hz=0.5), "orient": "target"}
    return keys(), {}


@pytest.mark.parametrize("case", ["channels", "focus_target", "focus_target_shaken", "dolly_zoom"])
@pytest.mark.parametrize("curve", CURVES)
def test_channel_rates_are_the_derivatives_of_the_values(curve, case):
    given, options = rate_cases(case)
    spline = CameraSpline(given, curve=curve, ease="smooth", **options)
    times = np.linspace(spline.start + 0.05, spline.end - 0.05, 41) + 0.0123
    times = times[np.min(np.abs(times[:, None] - spline.key_times[None]), axis=1) > 0.01]
    h = 1e-4
    values = [spline.channels(times + k * h) for k in (-2, -1, 0, 1, 2)]
    first, second = spline.channels(times, 1), spline.channels(times, 2)
    for name in first:
        x = [v[name] for v in values]
        d1 = (8 * (x[3] - x[1]) - (x[4] - x[0])) / (12 * h)
        d2 = (16 * (x[3] + x[1]) - (x[4] + x[0]) - 30 * x[2]) / (12 * h * h)
        assert np.allclose(first[name], d1, rtol=1e-6, atol=1e-6 * np.abs(d1).max()), name
        assert np.allclose(second[name], d2, rtol=1e-4, atol=1e-4 * np.abs(d2).max()), name


@pytest.mark.parametrize("orient", ["keys", "target"])
@pytest.mark.parametrize("curve", ["catmull-rom", "c2"])
def test_the_poses_rates_include_the_roll(orient, curve):
    check_rates(CameraSpline(keys(roll=ROLL * 3), curve=curve, orient=orient))


@pytest.mark.parametrize("orient", ["target", "path"])
def test_the_horizon_stays_level_and_roll_turns_it(orient):
    k = Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES)
    path = _quiet(k, orient)
    right = path.poses[:, :3, 0]
    assert np.abs(right @ UP).max() < 1e-12
    rolled = _quiet(Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES, roll=ROLL), orient)
    forward = -rolled.poses[:, :3, 2]
    assert np.abs(forward - (-path.poses[:, :3, 2])).max() < 1e-12  # roll turns about the view axis only
    tilt = np.degrees(np.arcsin(rolled.poses[:, :3, 0] @ UP / np.linalg.norm(np.cross(forward, UP), axis=1)))
    assert np.allclose(tilt, -rolled.roll, atol=1e-9)  # a positive roll lowers the right side


def _quiet(k: Keyframes, orient: str) -> camlie.CameraPath:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", camlie.CamlieWarning)
        return camlie.interpolate(k, frames=500, orient=orient)


@pytest.mark.parametrize("orient", ["keys", "target"])
def test_a_focus_target_is_kept_in_focus(orient):
    subject = np.tile([0.0, 1.0, 0.0], (6, 1))
    path = camlie.interpolate(keys(focus_target=subject), frames=300, orient=orient)
    offset = subject[0] - path.positions
    depth = -np.einsum("ni,ni->n", offset, path.poses[:, :3, 2])
    assert np.allclose(path.focus_distance, depth, rtol=1e-12)
    if orient == "target":  # the camera aims at the subject: its depth is its distance
        assert np.allclose(path.focus_distance, np.linalg.norm(offset, axis=1), rtol=1e-12)


def test_a_focus_target_behind_the_camera_is_refused():
    behind = np.tile([0.0, 1.0, 20.0], (6, 1))
    with pytest.raises(InputError, match=r"keyframe 0, field 'focus_target': \[0.0, 1.0, 20.0\] is not in front of the camera"):
        CameraSpline(keys(focus_target=behind))


@pytest.mark.parametrize("fmt", ["csv", "json", "gltf", "glb"])
def test_the_channels_round_trip_through_csv_json_and_gltf(tmp_path, fmt):
    spline = CameraSpline(keys(), curve="c2")
    path = spline.sample(50)
    out = tmp_path / f"path.{fmt}"
    camlie.write(path, out)
    back = camlie.read_keyframes(out)
    glTF = fmt in ("gltf", "glb")  # float32 poses and yfov; the other channels in extras, float64
    tol = 1e-6 if glTF else 1e-12
    assert np.allclose(back.fov, path.fov, rtol=tol, atol=0) and back.focal_length is None  # the lens as the fov, aspect-free
    assert glTF or np.array_equal(back.fov, path.fov)
    for name in ("focus_distance", "fstop", "roll"):
        assert np.array_equal(getattr(back, name), getattr(path, name)), name
    again = camlie.interpolate(back, times=back.times, curve="piecewise")  # the keys' own frames
    assert np.abs(again.poses - path.poses).max() < (1e-5 if glTF else 1e-12)  # the roll taken off the pose and put back
    for name in ("fov", "focus_distance", "fstop", "roll"):
        assert np.allclose(getattr(again, name), getattr(path, name), rtol=tol, atol=tol), name
    if fmt == "json":
        assert json.loads(out.read_text())["sensor"] == [36.0, 24.0]


def test_csv_columns_only_where_present(cli, tmp_path):
    doc = tmp_path / "keys.yaml"
    doc.write_text("keyframes:\n  - {position: [0, 0, 5], look_at: [0, 0, 0], fstop: 2}\n"
                   "  - {position: [5, 0, 0], look_at: [0, 0, 0], fstop: 4}\n")
    result = cli("interp", str(doc), "-n", "3")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.splitlines()[1] == "frame,time,x,y,z,qx,qy,qz,qw,fstop"
    fstops = [float(line.split(",")[-1]) for line in result.stdout.splitlines()[2:]]
    assert fstops[::2] == [2.0, 4.0] and np.isclose(fstops[1], 2.0**1.5, rtol=1e-15)  # a stop a leg: log-linear


BAD = [
    ("{position: [0, 0, 5], look_at: [0, 0, 0], fov: 40, focal_length: 30}", "{position: [5, 0, 0], look_at: [0, 0, 0], fov: 40}",
     r"keyframe 0: has 'fov' and 'focal_length'; give at most one of 'fov', 'focal_length' or 'hfov'"),
    ("{position: [0, 0, 5], look_at: [0, 0, 0], fov: 40}", "{position: [5, 0, 0], look_at: [0, 0, 0], focal_length: 30}",
     r"keyframe 1, field 'fov': keyframe 0 has 'fov' but keyframe 1 does not; give every key a field of view, or none, all the same way"),
    ("{position: [0, 0, 5], look_at: [0, 0, 0], focus_distance: 4, focus_target: [0, 0, 0]}", "{position: [5, 0, 0], look_at: [0, 0, 0]}",
     r"keyframe 0: has 'focus_distance' and 'focus_target'"),
    ("{position: [0, 0, 5], look_at: [0, 0, 0], roll: 3}", "{position: [5, 0, 0], look_at: [0, 0, 0]}",
     r"keyframe 1, field 'roll': keyframe 0 has 'roll' but keyframe 1 does not"),
    ("{position: [0, 0, 5], look_at: [0, 0, 0], focal_length: -35}", "{position: [5, 0, 0], look_at: [0, 0, 0], focal_length: 35}",
     r"keyframe 0, field 'focal_length': is -35; it must be greater than 0"),
    ("{position: [0, 0, 5], look_at: [0, 0, 0], hfov: 190}", "{position: [5, 0, 0], look_at: [0, 0, 0], hfov: 35}",
     r"keyframe 0, field 'hfov': is 190 degrees; a horizontal field of view"),
]


@pytest.mark.parametrize("first,second,message", BAD, ids=["two-lenses", "mixed-lenses", "two-focuses", "some-roll", "negative", "hfov"])
def test_conflicting_or_bad_channels_are_refused_naming_the_key_and_field(first, second, message):
    with pytest.raises(InputError, match=message):
        camlie.read_keyframes(text=f"keyframes:\n  - {first}\n  - {second}\n", name="keys.yaml")


def test_a_bad_sensor_is_refused_and_the_cli_says_so(sh, tmp_path):
    doc = tmp_path / "keys.yaml"
    doc.write_text("sensor: [36, 0]\nkeyframes:\n  - {position: [0, 0, 5], look_at: [0, 0, 0], focal_length: 35}\n"
                   "  - {position: [5, 0, 0], look_at: [0, 0, 0], focal_length: 50}\n")
    result = sh("interp", str(doc), "-o", str(tmp_path / "out.csv"))
    assert result.exit_code == 2 and "sensor" in result.stderr and "Traceback" not in result.stderr, result.stderr
    assert not (tmp_path / "out.csv").exists()
    with pytest.raises(InputError, match="lens as one of fov, focal_length or hfov"):
        Keyframes.from_positions(POSITIONS, look_at=[0, 0, 0], fov=np.full(6, 40.0), hfov=np.full(6, 60.0))


def test_the_sensor_fit_is_blenders_auto():
    # 50 mm on a 36 mm wide sensor: horizontal fov 39.6 degrees on a landscape image, vertical on a portrait one
    hfov = np.degrees(2 * np.arctan(18 / 50))
    landscape = lens.fov_of_zoom(lens.zoom_of("focal_length", 50.0, 16 / 9))
    assert np.isclose(np.tan(np.radians(landscape) / 2) * 16 / 9, np.tan(np.radians(hfov) / 2), rtol=1e-14)
    assert np.isclose(lens.fov_of_zoom(lens.zoom_of("focal_length", 50.0, 9 / 16)), hfov, rtol=1e-14)
    assert np.isclose(lens.fov_of_zoom(lens.zoom_of("hfov", hfov, 16 / 9)), landscape, rtol=1e-14)
    assert np.isclose(lens.focal_length_mm(landscape, 16 / 9), 50.0, rtol=1e-14)
    # the render size is the aspect: --size 1080x1920 makes the same focal length a portrait camera
    k = Keyframes.from_positions(POSITIONS[:2], look_at=[0, 0, 0], focal_length=[50.0, 50.0])
    assert np.isclose(CameraSpline(k, size=(1080, 1920)).sample(2).fov[0], hfov, rtol=1e-14)
    assert np.isclose(CameraSpline(k).sample(2).fov[0], landscape, rtol=1e-14)


def test_the_schema_describes_every_new_field(cli):
    result = cli("schema")
    schema = json.loads(result.stdout)
    key = schema["$defs"]["Keyframe"]["properties"]
    for name in ("fov", "focal_length", "hfov", "focus_distance", "focus_target", "fstop", "roll", "dolly_zoom"):
        assert key[name].get("description"), name
    assert "sensor" in schema["properties"] and "AUTO" in schema["properties"]["sensor"]["description"]


def test_a_keyframe_file_written_back_keeps_every_channel(tmp_path):
    from camlie.keyfile.dump import write_keyframes

    original = Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES, sensor=(23.5, 15.6),
                                        focus_target=np.tile([0.0, 1.0, 0.0], (6, 1)), **{**CHANNEL_KEYS, "focus_distance": None})
    for suffix in ("yaml", "json"):
        write_keyframes(original, tmp_path / f"keys.{suffix}")
        back = camlie.read_keyframes(tmp_path / f"keys.{suffix}")
        assert back.sensor == (23.5, 15.6)
        for name in ("focal_length", "focus_target", "fstop", "roll"):
            assert np.array_equal(getattr(back, name), getattr(original, name)), name


def test_the_example_zooms_and_pulls_focus_and_size_sets_the_aspect(cli):
    example = "examples/zoom_focus_pull.yaml"
    wide, tall = (cli("interp", example, "-n", "61", *extra) for extra in ([], ["--size", "1080x1920"]))
    assert wide.exit_code == tall.exit_code == 0 and "ignored" not in tall.stderr, tall.stderr
    header = wide.stdout.splitlines()[1].split(",")
    assert header[-4:] == ["fov", "focal_length", "focus_distance", "fstop"]
    rows = np.array([[float(v) for v in line.split(",")] for line in wide.stdout.splitlines()[2:]])
    focal, focus = rows[:, header.index("focal_length")], rows[:, header.index("focus_distance")]
    assert focal[0] == 24.0 and focal[-1] == 85.0 and np.all(np.diff(focal) > 0)  # the zoom
    assert focus[0] == focus[20] == 2.5 and focus[40] == 4.3 and focus[-1] == 3.2  # the focus pull, held, then pulled
    portrait = np.array([float(line.split(",")[header.index("fov")]) for line in tall.stdout.splitlines()[2:]])
    assert np.isclose(portrait[-1], np.degrees(2 * np.arctan(18 / 85)), rtol=1e-14)  # the height spans the sensor's width
    table = cli("validate", example).stdout
    last = next(line for line in table.splitlines() if line.startswith("│   3 │"))
    assert [cell.strip() for cell in last.split("│")[-4:-1]] == ["85", "3.2", "4"], table  # focal length, focus, f-stop


LENS_ONLY = ["focal_length", "focus_distance", "fstop"]
DROPPED = {"csv": [], "json": [], "gltf": [], "glb": [], "usda": ["focal_length"], "usdc": ["focal_length"],
           "colmap": LENS_ONLY, "nerfstudio": LENS_ONLY, "nerf": LENS_ONLY, "chan": LENS_ONLY,
           "tum": ["fov", *LENS_ONLY], "kitti": ["fov", *LENS_ONLY], "npy": ["fov", *LENS_ONLY]}
"""What each writer drops of a path with every channel (its roll is in the poses): written out here,
not read from the format registry that the writers read."""


def test_every_writer_is_in_the_table_of_drops():
    assert set(DROPPED) == set(camlie.formats.WRITERS)


@pytest.mark.parametrize("fmt", camlie.formats.WRITERS)
def test_every_writer_says_which_channels_it_drops(tmp_path, fmt):
    import warnings

    from camlie.errors import CamlieNotice

    path = CameraSpline(keys(), curve="c2").sample(20)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        camlie.write(path, tmp_path / "out", format=fmt)
    notes = [str(w.message) for w in caught if issubclass(w.category, CamlieNotice) and "holds no" in str(w.message)]
    dropped = DROPPED[fmt]
    assert len(notes) == (1 if dropped else 0), notes
    if dropped:
        named = notes[0].split("holds no ")[1].split(":")[0].replace(" and ", ", ").split(", ")
        assert named == dropped, notes


def test_compare_gives_each_channels_continuity_class_and_smoothness():
    from camlie.comparison import compare

    k = keys()
    result = compare(k, 400, methods=("lie",))
    for curve, smooth in (("piecewise", 0), ("catmull-rom", 1), ("c2", 2)):
        numbers = result["lie", curve].summary()
        channels = CameraSpline(k, curve=curve)._channels
        for name in ("fov", "focal_length", "focus_distance", "fstop", "roll"):
            column = channels.columns.index("zoom" if name in ("fov", "focal_length") else name)
            want = f"C{smooth}" if smooth < 2 or not channels.curve.c1_keys[1:-1, column].any() else "C1"
            assert numbers[f"{name}_continuity"] == want, (curve, name)
            assert numbers[f"{name}_jerk_rms"] > 0
        assert numbers["fov_jerk_max"] < result["lie", "piecewise"].summary()["fov_jerk_max"] or curve == "piecewise"


def test_metrics_measure_the_channels_a_path_has(cli, tmp_path):
    camlie.write(CameraSpline(keys(), curve="c2").sample(300), tmp_path / "path.csv")
    numbers = json.loads(cli("metrics", str(tmp_path / "path.csv"), "--json").stdout)[str(tmp_path / "path.csv")]
    for name in ("fov", "focus_distance", "fstop", "roll"):  # the CSV reader keeps the fov of fov and focal_length
        assert {f"{name}_rate_max", f"{name}_acceleration_rms", f"{name}_jerk_rms", f"{name}_jerk_max"} <= set(numbers), name
    bare = Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES)
    camlie.write(camlie.interpolate(bare, frames=300), tmp_path / "bare.csv")
    plain = json.loads(cli("metrics", str(tmp_path / "bare.csv"), "--json").stdout)[str(tmp_path / "bare.csv")]
    assert not any(name.startswith(("fov", "focus", "fstop", "roll")) for name in plain)
    from camlie.metrics import channel_metrics

    t = np.linspace(0.0, 2.0, 201)  # a cubic: jerk 6 a exactly, by the divided differences
    assert np.allclose(channel_metrics(t, {"roll": 0.5 * t**3})["roll_jerk_max"], 3.0, rtol=1e-6)


def test_the_lens_view_draws_each_channel_over_time():
    pytest.importorskip("matplotlib")
    from camlie.plot import draw_paths

    spline = CameraSpline(keys(), curve="c2")
    path = spline.sample(120)
    plot = draw_paths([path], views="3d,lens")
    assert plot.views == ("3d", "lens:fov", "lens:focal_length", "lens:focus_distance", "lens:fstop", "lens:roll")
    for name in ("fov", "focal_length", "focus_distance", "fstop", "roll"):
        artists = plot.panels[0].artists[f"lens:{name}"]
        (line,) = artists["channel"]
        assert np.array_equal(line.get_xdata(), path.times) and np.array_equal(line.get_ydata(), getattr(path, name))
        assert [a.get_xdata()[0] for a in artists["keys"]] == path.key_times.tolist()
    bare = camlie.interpolate(Keyframes.from_positions(POSITIONS, look_at=[0.0, 1.0, 0.0], times=TIMES), frames=20)
    with pytest.raises(InputError, match="the lens view draws"):
        draw_paths([bare], views="lens")


@pytest.mark.parametrize("fmt", [name for name in camlie.formats.WRITERS if "fov" in camlie.formats.get(name).channels])
def test_the_lens_round_trips_through_every_format_that_holds_it(tmp_path, fmt):
    import warnings

    path = CameraSpline(keys(), curve="c2").sample(40)
    target = tmp_path / {"colmap": "images.txt", "nerf": "transforms.json", "nerfstudio": "camera_path.json"}.get(fmt, f"path.{fmt}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        camlie.write(path, target, format=fmt)
        back = camlie.read_keyframes(target, fmt)
    single = camlie.formats.get(fmt).name in ("gltf", "glb", "usda", "usdc")  # float32 lens values
    assert back.fov is not None and len(back.fov) == len(path)
    np.testing.assert_allclose(back.fov, path.fov, rtol=1e-6 if single else 1e-12)
    for name in camlie.formats.get(fmt).channels:
        if name != "fov" and name in ("focus_distance", "fstop", "roll") and not fmt.startswith("gl"):  # glTF's: above
            np.testing.assert_allclose(getattr(back, name), getattr(path, name), rtol=1e-7 if single else 1e-12)
