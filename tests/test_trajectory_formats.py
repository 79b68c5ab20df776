"""Trajectory formats both ways: camlie's writers, read back by camlie's readers, and what other tools
expect of the files (nerfstudio's render script, COLMAP's text model, KITTI's poses).

Round trips hold to float64 precision: the text writers print the shortest repr of each double.
"""

from __future__ import annotations

import io
import json
import math
import warnings

import numpy as np
import pytest

import camlie
from camlie import formats, readers, se3
from camlie.errors import CamlieWarning, InputError
from camlie.export import format_for, write
from camlie.keyframes import Keyframes
from camlie.path import CameraPath
from camlie.spline import interpolate

from tests.conftest import precision, round_trip_files
from tests.test_readers import DATA

NAMES = round_trip_files()
KEEPS_TIMES = {"tum", "nerf", "nerfstudio", "csv", "json", "gltf", "glb"}
KEEPS_FOV = {"colmap", "nerf", "nerfstudio", "csv", "json", "chan", "gltf", "glb"}
TIME_CODES = {"usda", "usdc"}
"""USD keeps times as time codes, t * timeCodesPerSecond, read back divided by it: to rounding."""
FRAME_NUMBERS = {"chan"}
"""A .chan keeps frame numbers from 1, read back at 30 frames per second: the times from 0, re-timed."""
FLOAT_FOV = {"usda", "usdc"}
"""USD's lens attributes are float32: the fov comes back to float precision."""
OWN_AXES = {f: formats.get(f).write_axes or formats.get(f).axes for f in NAMES if formats.get(f).write_axes or formats.get(f).fixed_axes}
"""The camera axes each format writes whatever the path's (its record's), the others keep the path's."""


@pytest.fixture(params=[("lie", "opengl"), ("quaternion", "opencv"), ("lie", "opencv")], ids=lambda p: "-".join(p))
def path(request):
    method, axes = request.param
    keys = Keyframes.from_positions(
        [[0.1, 0.2, 5], [4, 1, 0.3], [-3, 2, -4], [0.5, 3, 2.5]], look_at=[0, 0.5, 0], axes=axes,
        times=[-1.25, 0.5, 3, 4], fov=[40, 55.5, 30, 30])
    return interpolate(keys, frames=41, method=method)


@pytest.mark.parametrize("fmt", list(NAMES))
def test_round_trip(tmp_path, path, fmt):
    target = tmp_path / NAMES[fmt]
    write(path, target, format=fmt)
    keys = readers.load(target, fmt)
    assert keys.axes == OWN_AXES.get(fmt, path.axes)
    expected = path.to_axes(keys.axes)
    tol = precision(fmt)
    np.testing.assert_allclose(keys.poses[:, :3, :3], expected.poses[:, :3, :3], rtol=0, atol=tol)
    np.testing.assert_allclose(keys.positions, expected.positions, rtol=0, atol=tol * max(1.0, np.abs(expected.positions).max()))
    if fmt == "nerfstudio":  # ns-render starts at 0: frame i at i * seconds / len
        np.testing.assert_allclose(keys.times, path.times - path.times[0], rtol=0, atol=1e-12)
    elif fmt in KEEPS_TIMES:
        np.testing.assert_allclose(keys.times, path.times, rtol=0, atol=0 if tol < 1e-9 else tol * np.ptp(path.times))
    elif fmt in TIME_CODES:
        np.testing.assert_allclose(keys.times, path.times, rtol=0, atol=1e-12)
    elif fmt in FRAME_NUMBERS:  # 41 frames over 5.25 s: frame i is number 1 + i, at i / 30 s
        np.testing.assert_allclose(keys.times, np.arange(len(path)) / 30.0, rtol=0, atol=1e-12)
    else:
        assert keys.times is None
    if fmt in KEEPS_FOV:
        np.testing.assert_allclose(keys.fov, path.fov, rtol=max(tol, 1e-12))
    elif fmt in FLOAT_FOV:
        np.testing.assert_allclose(keys.fov, path.fov, rtol=1e-6)
    else:
        assert keys.fov is None


@pytest.mark.parametrize("fmt", list(NAMES))
def test_a_non_rigid_path_is_written_with_its_nearest_rotations(tmp_path, fmt):
    keys = Keyframes.from_positions([[0, 0, 5], [5, 0, 0], [0, 3, -5]], look_at=[0, 0, 0], fov=[40, 40, 40])
    with pytest.warns(CamlieWarning, match="not rigid"):
        path = interpolate(keys, frames=21, method="linear")
    write(path, tmp_path / NAMES[fmt], format=fmt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)  # json: "the path is not rigid"
        back = readers.load(tmp_path / NAMES[fmt], fmt)
    nearest = path.to_axes(back.axes)
    np.testing.assert_allclose(back.poses, se3.compose(nearest.rotations, nearest.positions), atol=precision(fmt) * (1 + np.abs(nearest.positions).max()))  # relative to the coordinates' size


def fixture_path(keys: Keyframes) -> CameraPath:
    times = np.arange(len(keys), dtype=float) if keys.times is None else keys.times
    return CameraPath(times=times, poses=keys.poses, fov=keys.fov, axes=keys.axes)


@pytest.mark.parametrize(
    "fmt, source",
    [
        ("tum", DATA / "freiburg1_xyz.tum"), ("kitti", DATA / "odometry_00.kitti"), ("colmap", DATA / "colmap" / "images.txt"),
        ("nerf", DATA / "nerf" / "transforms.json"), ("nerfstudio", DATA / "nerfstudio" / "camera_path.json"),
    ],
)
def test_a_foreign_file_written_back_in_its_format_reads_the_same(tmp_path, fmt, source):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)  # nerf: square images assumed
        keys = readers.load(source)
    target = tmp_path / NAMES[fmt]
    write(fixture_path(keys), target, format=fmt)
    again = readers.load(target, fmt)
    assert again.axes == keys.axes
    np.testing.assert_allclose(again.poses, keys.poses, rtol=0, atol=1e-12)
    if keys.times is not None and fmt != "nerfstudio":
        np.testing.assert_array_equal(again.times, keys.times)
    if keys.fov is not None:
        np.testing.assert_allclose(again.fov, keys.fov, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# A camera that looks at a point in one format looks at it in every other

TARGET = np.array([0.3, -0.2, 1.0])


def view_and_up(keys: Keyframes) -> tuple[np.ndarray, np.ndarray]:
    """Where each camera looks and which way is its image's up, in the world: OpenGL cameras look
    down -z with +y up, OpenCV cameras down +z with -y up."""
    sign = -1.0 if keys.axes == "opengl" else 1.0
    return sign * keys.poses[:, :3, 2], sign * keys.poses[:, :3, 1] * -1.0


def aimed_keys(axes: str) -> Keyframes:
    positions = [[0, 0, 6], [5, 1, 1], [-2, 3, -4], [1, -2, 4], [4, 4, 4]]
    return Keyframes.from_positions(positions, look_at=TARGET, axes=axes, times=[0, 1, 2, 3, 4], fov=[40, 45, 50, 50, 35])


def test_look_at_survives_every_format_and_every_pair(tmp_path):
    original = aimed_keys("opengl")
    view0, up0 = view_and_up(original)
    first: dict[str, Keyframes] = {}
    for fmt in NAMES:
        write(fixture_path(original), tmp_path / NAMES[fmt], format=fmt)
        first[fmt] = readers.load(tmp_path / NAMES[fmt], fmt)
    for src, keys in first.items():
        for dst in NAMES:
            folder = tmp_path / f"{src}-{dst}"
            folder.mkdir()
            write(fixture_path(keys), folder / NAMES[dst], format=dst)
            back = readers.load(folder / NAMES[dst], dst)
            view, up = view_and_up(back)
            towards = TARGET - back.positions
            towards /= np.linalg.norm(towards, axis=1, keepdims=True)
            tol = precision(src, dst)
            np.testing.assert_allclose(view, towards, atol=tol, err_msg=f"{src} -> {dst}")
            np.testing.assert_allclose(view, view0, atol=tol, err_msg=f"{src} -> {dst}")
            np.testing.assert_allclose(up, up0, atol=tol, err_msg=f"{src} -> {dst}: upside down")
            np.testing.assert_allclose(back.positions, original.positions, atol=tol * (1 + np.abs(original.positions).max()))  # relative


@pytest.mark.parametrize("axes", ["opengl", "opencv"])
def test_look_at_in_each_camera_convention(tmp_path, axes):
    keys = aimed_keys(axes)
    for fmt in NAMES:
        write(fixture_path(keys), tmp_path / NAMES[fmt], format=fmt)
        back = readers.load(tmp_path / NAMES[fmt], fmt)
        view, _ = view_and_up(back)
        towards = (TARGET - back.positions) / np.linalg.norm(TARGET - back.positions, axis=1, keepdims=True)
        np.testing.assert_allclose(view, towards, atol=precision(fmt), err_msg=fmt)


# ---------------------------------------------------------------------------------------------
# What the other tools read


def simple_path(fov=(40.0, 40.0, 40.0), times=(0.0, 0.5, 1.0), axes="opengl") -> CameraPath:
    keys = Keyframes.from_positions([[0, 0, 5], [5, 0, 0], [0, 2, -5]], look_at=[0, 0, 0], axes=axes)
    return CameraPath(times=np.array(times), poses=keys.poses, fov=None if fov is None else np.array(fov), axes=axes)


def test_nerfstudio_file_is_what_ns_render_reads(tmp_path):
    path = simple_path(fov=(40.0, 50.0, 60.0), times=(2.0, 2.5, 3.0))
    write(path, tmp_path / "camera_path.json", size=(640, 480))
    document = json.loads((tmp_path / "camera_path.json").read_text())
    # nerfstudio/scripts/render.py and cameras/camera_paths.py get_path_from_json
    assert document["camera_type"] == "perspective"
    assert (document["render_width"], document["render_height"]) == (640, 480)
    assert document["fps"] == 2.0 and document["seconds"] == 1.5  # 3 frames 0.5 s apart: 3 / 1.5 fps
    assert len(document["camera_path"]) / document["seconds"] == document["fps"]
    for camera, pose, fov in zip(document["camera_path"], path.poses, path.fov):
        np.testing.assert_array_equal(np.array(camera["camera_to_world"]).reshape(4, 4), pose)  # .view(4, 4)
        assert camera["fov"] == fov and camera["aspect"] == 640 / 480
        focal = 480 / 2.0 / np.tan(camera["fov"] * (np.pi / 180.0) / 2.0)  # three_js_perspective_camera_focal_length
        np.testing.assert_allclose(focal, 240 / math.tan(math.radians(fov) / 2))


def test_nerfstudio_warns_about_uneven_frames(tmp_path):
    with pytest.warns(CamlieWarning, match="not evenly spaced"):
        write(simple_path(times=(0.0, 0.1, 1.0)), tmp_path / "camera_path.json")
    assert json.loads((tmp_path / "camera_path.json").read_text())["fps"] == 2.0


def test_nerf_transforms_intrinsics(tmp_path):
    write(simple_path(), tmp_path / "transforms.json", size=(800, 600))
    document = json.loads((tmp_path / "transforms.json").read_text())
    focal = 300 / math.tan(math.radians(20))
    assert document["fl_x"] == document["fl_y"] == pytest.approx(focal, rel=1e-15)
    assert document["camera_angle_x"] == pytest.approx(2 * math.atan(400 / focal), rel=1e-15)
    assert (document["w"], document["h"], document["cx"], document["cy"]) == (800, 600, 400.0, 300.0)
    assert [f["file_path"] for f in document["frames"]] == ["images/frame_00000.png", "images/frame_00001.png", "images/frame_00002.png"]
    assert [f["time"] for f in document["frames"]] == [0.0, 0.5, 1.0]
    assert all("fl_y" not in f for f in document["frames"])
    # a varying fov goes on the frames, and the top level has no focal length (nerfstudio then reads the frames')
    write(simple_path(fov=(30.0, 40.0, 50.0)), tmp_path / "transforms.json", size=(800, 600))
    document = json.loads((tmp_path / "transforms.json").read_text())
    assert "fl_y" not in document and "fl_x" not in document
    np.testing.assert_allclose([f["fl_y"] for f in document["frames"]], [300 / math.tan(math.radians(a / 2)) for a in (30, 40, 50)])


def test_nerf_writes_opengl_and_kitti_opencv_whatever_the_path(tmp_path):
    path = simple_path(axes="opencv")
    write(path, tmp_path / "transforms.json")
    matrices = np.array([f["transform_matrix"] for f in json.loads((tmp_path / "transforms.json").read_text())["frames"]])
    np.testing.assert_allclose(matrices, path.to_axes("opengl").poses, atol=1e-15)
    write(path.to_axes("opengl"), tmp_path / "p.kitti")
    rows = np.loadtxt(tmp_path / "p.kitti")
    assert rows.shape == (3, 12) and not (tmp_path / "p.kitti").read_text().startswith("#")
    np.testing.assert_allclose(rows.reshape(3, 3, 4), path.poses[:, :3, :], atol=1e-15)


def test_colmap_model_files(tmp_path):
    path = simple_path(axes="opengl")
    write(path, tmp_path / "images.txt", size=(640, 480))
    lines = (tmp_path / "images.txt").read_text().split("\n")
    assert lines[0] == "# Image list with two lines of data per image:"
    assert lines[3] == "# Number of images: 3, mean observations per image: 0"
    assert lines[4] == f"# written by camlie {camlie.__version__}"
    body = lines[5:]
    assert body[1] == body[3] == body[5] == ""  # the 2D points of each image: none
    fields = [line.split() for line in body[0:6:2]]
    assert [f[0] for f in fields] == ["1", "2", "3"] and [f[8] for f in fields] == ["1", "1", "1"]
    assert [f[9] for f in fields] == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    cv = path.to_axes("opencv")
    for f, pose in zip(fields, cv.poses):
        qw, qx, qy, qz, tx, ty, tz = map(float, f[1:8])
        from scipy.spatial.transform import Rotation

        world_to_camera = Rotation.from_quat([qx, qy, qz, qw]).as_matrix()
        np.testing.assert_allclose(world_to_camera, pose[:3, :3].T, atol=1e-15)
        np.testing.assert_allclose(-world_to_camera.T @ [tx, ty, tz], pose[:3, 3], atol=1e-14)  # centre = -R^T t
    cameras = (tmp_path / "cameras.txt").read_text().splitlines()
    assert cameras[0] == "# Camera list with one line of data per camera:" and cameras[2] == "# Number of cameras: 1"
    camera = cameras[4].split()
    assert camera[:4] == ["1", "PINHOLE", "640", "480"]
    fx, fy, cx, cy = map(float, camera[4:])
    assert fx == fy == pytest.approx(240 / math.tan(math.radians(20)), rel=1e-15) and (cx, cy) == (320, 240)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cameras.txt", "frames.txt", "images.txt", "points3D.txt", "rigs.txt"]  # no temporary files left


def test_colmap_varying_fov_gives_a_camera_per_image(tmp_path):
    write(simple_path(fov=(30.0, 40.0, 50.0)), tmp_path / "images.txt")
    cameras = [line.split() for line in (tmp_path / "cameras.txt").read_text().splitlines() if not line.startswith("#")]
    assert [c[0] for c in cameras] == ["1", "2", "3"]
    np.testing.assert_allclose([float(c[5]) for c in cameras], [540 / math.tan(math.radians(a / 2)) for a in (30, 40, 50)])
    np.testing.assert_allclose(readers.load(tmp_path / "images.txt").fov, [30, 40, 50], rtol=1e-13)


def test_colmap_to_a_stream_or_stdout_warns_that_cameras_need_a_file(tmp_path, capfdbinary):
    with pytest.warns(CamlieWarning, match="cameras.txt, points3D.txt, rigs.txt, frames.txt are written beside images.txt only in a file"):
        write(simple_path(), io.BytesIO(), format="colmap")
    with pytest.warns(CamlieWarning, match="cameras.txt"):
        write(simple_path(), "-", format="colmap")
    assert capfdbinary.readouterr().out.startswith(b"# Image list")
    for side in ("cameras.txt", "Points3D.txt", "rigs.txt", "frames.txt"):
        with pytest.raises(InputError, match="colmap writes a side file of that name beside its output"):
            write(simple_path(), tmp_path / side, format="colmap")
    assert not list(tmp_path.iterdir())


def test_default_fov_and_size(tmp_path):
    write(simple_path(fov=None), tmp_path / "camera_path.json")
    document = json.loads((tmp_path / "camera_path.json").read_text())
    assert (document["render_width"], document["render_height"]) == (1920, 1080)
    assert {c["fov"] for c in document["camera_path"]} == {50.0}
    with pytest.raises(InputError, match="size must be two positive whole numbers"):
        write(simple_path(), tmp_path / "camera_path.json", size=(0, 480))


@pytest.mark.parametrize(
    "name, fmt",
    [
        ("images.txt", "colmap"), ("out/IMAGES.TXT", "colmap"), ("transforms.json", "nerf"),
        ("camera_path.json", "nerfstudio"), ("path.kitti", "kitti"), ("path.txt", "tum"), ("path.json", "json"),
    ],
)
def test_output_format_from_the_name(name, fmt):
    assert format_for(name) == fmt
    assert format_for(name, "kitti") == "kitti"
