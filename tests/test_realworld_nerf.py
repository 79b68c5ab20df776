"""NeRF transforms.json and nerfstudio camera_path.json files from public repositories, read, written
and read back as the tools that made them do (the corpus: ../shared/realworld, its SOURCES.md).

nerfstudio's own readers are imitated from their source where a test needs them, each in a few
lines: the viser viewer's "Load Path" (nerfstudio/viewer/render_panel.py) and the Blender-synthetic
loaders' ``file_path + ".png"``.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from camlie import interpolate, readers, so3
from camlie.errors import CamlieNotice, CamlieWarning, InputError
from camlie.export import write
from camlie.readers import dataparser

CAMERA_PATHS = ["dframirez", "yueyin", "timothyyao", "moyutianque", "alaa", "bhoomika", "sparsh"]
TRANSFORMS = ["nerf/fox/transforms.json", "nerf/lego15/transforms_train.json", "nerf/ns_perfume/transforms.json",
              "nerf/brianmax/transforms.json", "nerf/scene2mesh/transforms.json", "variants/bom_transforms.json",
              "variants/3x4_transforms.json"]
REPAIR = {"nerf/fox/transforms.json": ["--repair"], "nerfstudio/bhoomika/camera_path.json": ["--repair"]}
"""fox: 8 rotations off orthonormal by 1.1-1.7e-6 (until the rotation tolerance takes them);
bhoomika: a hand-written path whose rotations are not orthonormal at all (0.866 for cos 30)."""


def quiet_load(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        return readers.load(*args, **kwargs)


def angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between the rotations of two stacks of poses."""
    return np.degrees(np.linalg.norm(so3.log(np.einsum("nji,njk->nik", a[:, :3, :3], b[:, :3, :3])), axis=1))


# --- every file validates and interpolates, from the CLI --------------------------------------

@pytest.mark.parametrize("relative", [f"nerfstudio/{name}/camera_path.json" for name in CAMERA_PATHS] + TRANSFORMS
                         + ["variants/viser_camera_path.json"])
def test_every_real_file_validates_and_interpolates(sh, realworld, tmp_path, relative):
    source = str(realworld(relative))
    repair = REPAIR.get(relative, [])
    assert sh("validate", source, *repair).exit_code == 0
    run = sh("interp", source, "-n", "20", "-f", "nerfstudio", "-o", str(tmp_path / "camera_path.json"), *repair)
    assert run.exit_code == 0, run.stderr
    assert "internal error" not in run.stderr
    assert len(json.loads((tmp_path / "camera_path.json").read_text())["camera_path"]) == 20
    if "camera_path" in relative and json.loads(open(source).read()).get("keyframes"):
        run = sh("interp", source, "--from", "nerfstudio-keyframes", "-o", str(tmp_path / "p.csv"), *repair)
        assert run.exit_code == 0, run.stderr


# --- item 3: the legacy viewer's keyframe times ------------------------------------------------

def test_legacy_times_are_fractions_of_seconds_and_keys_are_on_the_viewers_frames(realworld):
    path = realworld("nerfstudio/dframirez/camera_path.json")
    document = json.loads(path.read_text())
    keys = readers.load(path, "nerfstudio-keyframes")
    np.testing.assert_allclose(keys.times, [0, 1, 3, 5, 7, 9, 10], rtol=0, atol=1e-12)
    assert (keys.fps, keys.size, keys.loop) == (24.0, (1920, 1080), False)
    dense = readers.load(path)
    for k, fraction in enumerate([0, 0.1, 0.3, 0.5, 0.7, 0.9]):  # TIME 1 is at 240, after the last frame
        frame = round(fraction * 240)
        np.testing.assert_allclose(keys.poses[k], dense.poses[frame], rtol=0, atol=1e-15)
    assert len(document["camera_path"]) == 240


def test_legacy_path_rendered_as_the_viewer_did(cli, realworld, tmp_path):
    source = realworld("nerfstudio/dframirez/camera_path.json")
    out = tmp_path / "camera_path.json"
    assert cli("interp", str(source), "--from", "nerfstudio-keyframes", "-f", "nerfstudio", "-o", str(out)).exit_code == 0
    written = json.loads(out.read_text())
    assert (written["fps"], written["seconds"], len(written["camera_path"])) == (24.0, 10.0, 240)
    mine, theirs = readers.load(out), readers.load(source)
    np.testing.assert_allclose(mine.times, theirs.times, rtol=0, atol=1e-12)  # the viewer's frame times, i / 24
    on_key = [0, 24, 72, 120, 168, 216]  # 0, 1, 3, 5, 7, 9 s: the viewer's frames there are its keys
    np.testing.assert_allclose(mine.poses[on_key], theirs.poses[on_key], rtol=0, atol=1e-15)


def test_is_cycle_closes_the_loop_as_the_viewer_did(realworld):
    source = realworld("nerfstudio/yueyin/camera_path.json")
    keys = readers.load(source, "nerfstudio-keyframes")
    n, seconds = 7, 4.0
    fractions = np.array([0, 7 / 48, 14 / 48, 21 / 48, 28 / 48, 0.8385416666666667, 1.0])
    np.testing.assert_allclose(keys.times, fractions * (n - 1) / n * seconds, rtol=1e-15)
    assert keys.loop and keys.loop_seconds == pytest.approx(seconds - keys.times[-1], rel=1e-15)
    with pytest.warns(CamlieNotice, match="frames at the keys' file's 24 fps, as nerfstudio renders them: 96 over 4 s"):
        path = interpolate(keys)  # loop, closing leg, fps: all from the file
    theirs = readers.load(source)
    assert len(path) == 96
    np.testing.assert_allclose(path.times, theirs.times, rtol=0, atol=1e-12)
    np.testing.assert_allclose(path.key_times[-1], seconds, rtol=1e-15)  # the seam, one step after the last frame
    on_key = [0, 12, 24, 36, 48, 69]  # keys 0-5 sit on frames; key 6 (3.43 s) does not
    np.testing.assert_allclose(path.poses[on_key], theirs.poses[on_key], rtol=0, atol=1e-15)
    # between keys the viewer's curve is another one (three.js Catmull-Rom of tension 0.55 on positions,
    # look-at and up vectors, timed by a piecewise-linear map): measured 0.0187 (3.1 % of the path's
    # 0.60 extent) and 4.36 degrees at most
    extent = np.ptp(theirs.positions, axis=0).max()
    assert np.linalg.norm(path.positions - theirs.positions, axis=1).max() < 0.04 * extent
    assert angles(path.poses, theirs.poses).max() < 5.0
    # the closing leg is smooth and arrives at the first key: the last frame is one 24th before it
    assert np.linalg.norm(path.positions[-1] - keys.positions[0]) < np.linalg.norm(path.positions[1] - path.positions[0]) * 2


def test_a_selection_keeps_the_files_closing_leg_only_between_its_ends(realworld):
    source = realworld("nerfstudio/yueyin/camera_path.json")
    every = readers.load(source, "nerfstudio-keyframes", every=2)  # keys 0, 2, 4, 6: the closing leg 6 -> 0 stays
    assert every.loop and every.loop_seconds == pytest.approx(4 / 7, rel=1e-14)
    part = readers.load(source, "nerfstudio-keyframes", select="0:4")  # keys 0-3: their closing leg is not the file's
    assert part.loop and part.loop_seconds is None


def test_the_loop_option_overrides_the_file(cli, realworld):
    source = str(realworld("nerfstudio/yueyin/camera_path.json"))
    looped = cli("interp", source, "--from", "nerfstudio-keyframes", "-n", "5")
    opened = cli("interp", source, "--from", "nerfstudio-keyframes", "-n", "5", "--no-loop")
    assert looped.exit_code == opened.exit_code == 0
    last = lambda run: run.stdout.strip().splitlines()[-1].split(",")  # noqa: E731
    first = looped.stdout.strip().splitlines()[2].split(",")  # after the axes comment and the header
    assert last(looped)[2:5] == first[2:5]  # -n 5 of a closed loop: the last frame is the first key again
    assert float(last(opened)[1]) == pytest.approx(3.4285714285714284)  # open: ends at the last key


@pytest.mark.parametrize("name, times, loop", [
    ("timothyyao", [0, 1, 2, 3, 4], False),
    ("moyutianque", np.arange(61) / 3, False),
    ("alaa", [0, 1, 2, 3, 4], True),  # script-written: TIME 0..1 of 5 s, is_cycle; row-major matrix strings
])
def test_other_legacy_files(realworld, name, times, loop):
    source = realworld(f"nerfstudio/{name}/camera_path.json")
    keys = readers.load(source, "nerfstudio-keyframes")
    np.testing.assert_allclose(keys.times, times, rtol=0, atol=1e-12)
    assert keys.loop is loop
    np.testing.assert_allclose(keys.poses[0], readers.load(source).poses[0], rtol=0, atol=1e-15)


def test_viser_transitions(realworld):
    keys = readers.load(realworld("variants/viser_camera_path.json"), "nerfstudio-keyframes")
    np.testing.assert_allclose(keys.times, [0, 1.5, 3, 5, 6.5, 8, 9.5], rtol=0, atol=1e-12)  # key 3 overrides with 2 s
    assert not keys.loop and keys.fps == 24.0


# --- item 12: nerfstudio's viewer loads camlie's keyframes --------------------------------------

def viser_load_path(document: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What render_panel.py's "Load Path" makes of a file: poses (row-major ``matrix``), fov, and the
    key times of ``compute_transition_times_cumsum`` (the loop's closing leg from keyframe 0)."""
    frames = document["keyframes"]
    poses = np.array([np.array(frame["matrix"]).reshape(4, 4) for frame in frames])
    fov = np.array([frame["fov"] for frame in frames])
    default = document.get("default_transition_sec", 0.5)
    step = [frame["override_transition_sec"] if frame.get("override_transition_enabled") and frame.get("override_transition_sec") is not None
            else default for frame in frames]
    times = np.cumsum([0.0, *step[1:]] + ([step[0]] if document["is_cycle"] else []))
    for frame in frames:
        assert isinstance(frame["aspect"], float) and abs(frame["fov"] - document["default_fov"]) >= 0
    return poses, fov, times


@pytest.mark.parametrize("relative, reader", [
    ("nerfstudio/yueyin/camera_path.json", "nerfstudio-keyframes"),
    ("nerfstudio/dframirez/camera_path.json", "nerfstudio-keyframes"),
    ("variants/viser_camera_path.json", "nerfstudio-keyframes"),
    ("nerf/ns_perfume/transforms.json", "nerf"),
])
def test_keyframes_open_in_the_viewer_and_read_back(cli, realworld, tmp_path, relative, reader):
    source = realworld(relative)
    out = tmp_path / "camera_path.json"
    assert cli("interp", str(source), "--from", reader, "-f", "nerfstudio", "-o", str(out), "--fps", "10").exit_code == 0
    document = json.loads(out.read_text())
    keys = quiet_load(source, reader)
    poses, fov, times = viser_load_path(document)
    np.testing.assert_allclose(poses, keys.to_axes("opengl").poses, rtol=0, atol=1e-15)
    assert all(len(frame["matrix"]) == 16 for frame in document["keyframes"])
    expected = np.arange(len(keys), dtype=float) if keys.times is None else keys.times - keys.times[0]
    np.testing.assert_allclose(times[: len(keys)], expected, rtol=0, atol=1e-12)
    assert document["is_cycle"] is keys.loop
    np.testing.assert_allclose(fov, 50.0 if keys.fov is None else keys.fov, rtol=0, atol=1e-12)
    back = readers.load(out, "nerfstudio-keyframes")  # camlie's own reader: the same keys, times and loop
    np.testing.assert_allclose(back.poses, keys.poses, rtol=0, atol=1e-15)
    np.testing.assert_allclose(back.times, expected, rtol=0, atol=1e-12)
    assert (back.loop, back.fps) == (keys.loop, 10.0)
    if keys.loop:
        assert back.loop_seconds == pytest.approx(keys.loop_seconds, rel=1e-12)


def test_keyframes_follow_the_path_under_orient_target(realworld, tmp_path):
    keys = readers.load(realworld("nerfstudio/timothyyao/camera_path.json"), "nerfstudio-keyframes")
    aimed = type(keys)(poses=keys.poses, times=keys.times, targets=np.zeros((len(keys), 3)), up=keys.up, axes=keys.axes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)  # the keys' roll is not kept
        path = interpolate(aimed, fps=24, orient="target")
    write(path, tmp_path / "camera_path.json")
    poses, _, times = viser_load_path(json.loads((tmp_path / "camera_path.json").read_text()))
    on_key = np.searchsorted(path.times, times - 1e-9)
    np.testing.assert_allclose(path.times[on_key], times, rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses, path.poses[on_key], rtol=0, atol=1e-12)  # the keys as the path looks there


# --- item 4: transforms.json frames in name order -----------------------------------------------

def length(keys) -> float:
    return float(np.linalg.norm(np.diff(keys.positions, axis=0), axis=1).sum())


def test_frames_sorted_by_name_as_nerfstudio_does(sh, realworld):
    source = realworld("nerf/ns_perfume/transforms.json")
    with pytest.warns(CamlieNotice, match="frames re-ordered by file_path .* as nerfstudio's dataparser does"):
        named = readers.load(source)
    filed = readers.load(source, order="file")
    document = json.loads(source.read_text())
    order = sorted(range(len(document["frames"])), key=lambda k: document["frames"][k]["file_path"])  # zero-padded: text order
    np.testing.assert_array_equal(named.poses, filed.poses[order])
    assert length(filed) > 5 * length(named)  # measured 78.3 against 15.1: the zig-zag of registration order
    run = sh("validate", str(source))
    assert run.exit_code == 0 and run.stderr.count("frames re-ordered by file_path") == 1
    assert "re-ordered" not in sh("validate", str(source), "--file-order").stderr


def test_natural_order_and_times_keep_their_order(tmp_path):
    frames = [{"file_path": f"images/{name}.png", "transform_matrix": np.eye(4).tolist()} for name in ("f10", "f2", "f1")]
    for k, frame in enumerate(frames):
        frame["transform_matrix"][0][3] = float(k)
    (tmp_path / "transforms.json").write_text(json.dumps({"frames": frames}))
    with pytest.warns(CamlieNotice):
        np.testing.assert_array_equal(readers.load(tmp_path / "transforms.json").positions[:, 0], [2, 1, 0])  # f1 f2 f10
    for k, frame in enumerate(frames):
        frame["time"] = 0.5 * k  # times that increase in file order are the order
    (tmp_path / "transforms.json").write_text(json.dumps({"frames": frames}))
    with warnings.catch_warnings():
        warnings.simplefilter("error", CamlieNotice)
        np.testing.assert_array_equal(readers.load(tmp_path / "transforms.json").positions[:, 0], [0, 1, 2])
    with pytest.raises(InputError, match="unknown order 'time'"):
        readers.load(tmp_path / "transforms.json", order="time")


# --- item 5: nerfstudio's dataparser transform --------------------------------------------------

def test_dataparser_transform_lands_on_the_training_world(cli, realworld):
    source = realworld("nerf/ns_perfume/transforms.json")
    transforms = realworld("nerf/ns_perfume/dataparser_transforms.json")
    document = json.loads(source.read_text())
    k = next(i for i, f in enumerate(document["frames"]) if f["file_path"].endswith("frame_00004.png"))
    moved = readers.load(source, order="file", dataparser=transforms)
    np.testing.assert_allclose(moved.positions[k], [-0.068, 0.019, -1.018], atol=5e-4)
    # by hand, nerfstudio's way: transform @ c2w, then the translation times scale
    spec = json.loads(transforms.read_text())
    by_hand = np.vstack([spec["transform"], [0, 0, 0, 1]]) @ np.array(document["frames"][k]["transform_matrix"])
    np.testing.assert_allclose(moved.positions[k], by_hand[:3, 3] * spec["scale"], rtol=0, atol=1e-7)  # float32 digits of R
    np.testing.assert_allclose(moved.poses[k, :3, :3], by_hand[:3, :3], rtol=0, atol=1e-6)
    original = readers.load(source, order="file")
    back = dataparser.apply(moved, dataparser.read(transforms), inverse=True)
    np.testing.assert_allclose(back.poses, original.poses, rtol=0, atol=1e-12)
    # from the CLI, there and back
    there = cli("interp", str(source), "--file-order", "-n", "126", "--timing", "uniform", "--dataparser-transforms", str(transforms))
    assert there.exit_code == 0
    rows = np.loadtxt(there.stdout.splitlines()[2:], delimiter=",")
    np.testing.assert_allclose(rows[k, 2:5], [-0.068, 0.019, -1.018], atol=5e-4)


def test_dataparser_inverse_and_targets(realworld, tmp_path):
    transforms = dataparser.read(realworld("nerf/ns_perfume/dataparser_transforms.json"))
    keys = readers.Keyframes.from_positions([[1.0, 2, 3], [4, 5, 6]], look_at=[0.5, 0.5, 0.5], up=(0, 0, 1))
    moved = dataparser.apply(keys, transforms)
    matrix, scale = transforms
    np.testing.assert_allclose(moved.targets, scale * (keys.targets @ matrix[:3, :3].T + matrix[:3, 3]), rtol=0, atol=1e-15)
    forward = -moved.poses[:, :3, 2]  # the cameras still look at their (moved) targets
    to_target = moved.targets - moved.positions
    np.testing.assert_allclose(forward, to_target / np.linalg.norm(to_target, axis=1, keepdims=True), atol=1e-14)
    np.testing.assert_allclose(moved.up, matrix[:3, :3] @ keys.up, atol=1e-15)
    back = dataparser.apply(moved, transforms, inverse=True)
    np.testing.assert_allclose(back.poses, keys.poses, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.targets, keys.targets, rtol=0, atol=1e-12)
    (tmp_path / "bad.json").write_text(json.dumps({"transform": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]], "scale": -1}))
    with pytest.raises(InputError, match=r"bad.json: field 'scale': should be a positive number"):
        dataparser.read(tmp_path / "bad.json")
    (tmp_path / "bad.json").write_text(json.dumps({"transform": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]], "scale": 1}))
    with pytest.raises(InputError, match="field 'transform': its left 3x3 is not a rotation"):
        dataparser.read(tmp_path / "bad.json")


def test_dataset_to_camera_path_warns_without_the_dataparser(sh, realworld, tmp_path):
    source = str(realworld("nerf/ns_perfume/transforms.json"))
    out = str(tmp_path / "camera_path.json")
    run = sh("interp", source, "-n", "10", "-o", out)
    assert run.exit_code == 0 and "--dataparser-transforms" in run.stderr and "warning:" in run.stderr
    transforms = str(realworld("nerf/ns_perfume/dataparser_transforms.json"))
    run = sh("interp", source, "-n", "10", "-o", out, "--dataparser-transforms", transforms)
    assert run.exit_code == 0 and "warning" not in run.stderr
    assert "warning" not in sh("interp", source, "-n", "10", "-o", str(tmp_path / "transforms.json")).stderr
    run = sh("interp", source, "-n", "10", "--dataparser-inverse")
    assert run.exit_code == 2 and "--dataparser-transforms" in run.stderr and not run.stdout
    run = sh("validate", source, "--dataparser-transforms", str(tmp_path / "missing.json"))
    assert run.exit_code == 2 and "missing.json" in run.stderr


# --- item 6: the capture's image size is the default output size --------------------------------

@pytest.mark.parametrize("fmt, name", [("nerf", "transforms.json"), ("nerfstudio", "camera_path.json"), ("colmap", "images.txt")])
def test_portrait_capture_stays_portrait(sh, realworld, tmp_path, fmt, name):
    source = realworld("nerf/fox/transforms.json")
    document = json.loads(source.read_text())
    fov = math.degrees(2 * math.atan(document["h"] / (2 * document["fl_y"])))
    run = sh("interp", str(source), "--repair", "-n", "5", "-f", fmt, "-o", str(tmp_path / name))
    assert run.exit_code == 0
    assert run.stderr.count("note:") == 1 and "fox/transforms.json: distortion k1=0.0578421 k2=-0.0805099 p1=" in run.stderr
    assert "principal point (554.558, 965.268), not the image centre (540, 960); fl_x 1375.52 != fl_y 1374.49" in run.stderr
    back = quiet_load(tmp_path / name)
    assert back.size == (1080, 1920)
    np.testing.assert_allclose(back.fov, fov, rtol=1e-12)  # the vertical fov kept
    assert "note:" not in sh("interp", str(source), "--repair", "-n", "5", "-o", str(tmp_path / "p.csv")).stderr


def test_sizes_of_the_other_files(realworld):
    assert quiet_load(realworld("nerf/ns_perfume/transforms.json")).size == (864, 480)
    assert quiet_load(realworld("nerf/lego15/transforms_train.json")).size == (800, 800)
    assert quiet_load(realworld("nerfstudio/sparsh/camera_path.json")).size == (1080, 810)
    keys = quiet_load(realworld("nerf/ns_perfume/transforms.json"))
    assert keys.dropped == ()  # OPENCV with zero distortion, centred, fl_x == fl_y: nothing dropped


# --- item 10: evenly spaced frames at large times -----------------------------------------------

def test_no_false_uneven_warning_at_large_times(sh, realworld, tmp_path):
    run = sh("interp", str(realworld("tum/freiburg1_xyz-groundtruth.txt")), "-n", "200", "-f", "nerfstudio",
             "-o", str(tmp_path / "camera_path.json"))
    assert run.exit_code == 0 and "evenly" not in run.stderr
    keys = quiet_load(realworld("tum/freiburg1_xyz-groundtruth.txt"))
    times = np.linspace(keys.times[0], keys.times[-1], 200)
    times[100] += 1e-3  # one frame a millisecond late at 1.3e9 s: truly uneven
    with pytest.warns(CamlieWarning, match="not evenly spaced"):
        write(interpolate(keys, times=times), tmp_path / "uneven.json", format="nerfstudio")


# --- item 13: frame names for both conventions --------------------------------------------------

def test_frame_names_for_blender_and_nerfstudio_loaders(cli, realworld, tmp_path):
    source = str(realworld("nerf/lego15/transforms_train.json"))
    for name in ("transforms.json", "transforms_train.json"):
        assert cli("interp", source, "-n", "3", "-o", str(tmp_path / name)).exit_code == 0
    nerfstudio_names = [f["file_path"] for f in json.loads((tmp_path / "transforms.json").read_text())["frames"]]
    blender = [f["file_path"] for f in json.loads((tmp_path / "transforms_train.json").read_text())["frames"]]
    images = ["images/frame_00000.png", "images/frame_00001.png", "images/frame_00002.png"]
    assert nerfstudio_names == images  # nerfstudio-data opens file_path as it is
    assert [name.replace("./", "") + ".png" for name in blender] == images  # blender-data, NeRF, D-NeRF add .png
    # both read back as the same cameras
    np.testing.assert_array_equal(readers.load(tmp_path / "transforms.json").poses, readers.load(tmp_path / "transforms_train.json").poses)
