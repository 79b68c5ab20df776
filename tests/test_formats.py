"""Every output format round-trips: write, read back, compare with the path."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

import camlie
from camlie import so3
from camlie.export import write
from camlie.readers import read_keyframes
from camlie.spline import interpolate
from tests.strategies import METHODS

KEYS = """
axes: opencv
keyframes:
  - {time: -1.25, position: [0.1, 0.2, 5], look_at: [0, 0, 0], fov: 40}
  - {time: 0.5, position: [4, 1, 0.3], look_at: [0, 0.5, 0], fov: 55.5}
  - {time: 3, position: [-3, 2, -4], look_at: [0, 0, 0], fov: 30}
  - {time: 4, position: [0, 0, 5], rotvec: [0, 3.141592653589793, 0], fov: 30}
"""


@pytest.fixture(params=METHODS)
def path(request):
    with pytest.warns() if request.param == "linear" else _nothing():
        return interpolate(read_keyframes(text=KEYS, name="k.yaml", format="keys"), frames=101, method=request.param)


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *args):
        return False


def read_csv(text: str) -> tuple[list[str], np.ndarray]:
    first, _, rest = text.partition("\n")
    assert first.startswith("# camlie ") and ", camera axes " in first, first
    table = list(csv.reader(io.StringIO(rest)))
    return table[0], np.array([[float(x) for x in row] for row in table[1:]])


def same_rotation(q: np.ndarray, path) -> None:
    np.testing.assert_array_equal(q, path.quaternions)
    np.testing.assert_allclose(so3.matrix_from_quat(q), path.rotations, atol=1e-15)


def test_csv_round_trips_exactly(tmp_path, path):
    write(path, tmp_path / "p.csv")
    header, values = read_csv((tmp_path / "p.csv").read_text())
    assert header == ["frame", "time", "x", "y", "z", "qx", "qy", "qz", "qw", "fov"]
    np.testing.assert_array_equal(values[:, 0], np.arange(len(path)))
    np.testing.assert_array_equal(values[:, 1], path.times)
    np.testing.assert_array_equal(values[:, 2:5], path.positions + 0.0)
    same_rotation(values[:, 5:9], path)
    np.testing.assert_array_equal(values[:, 9], path.fov)


def test_tum_round_trips_exactly(tmp_path, path):
    write(path, tmp_path / "p.tum")
    text = (tmp_path / "p.tum").read_text()
    assert text.startswith("#")
    values = np.loadtxt(io.StringIO(text), comments="#")
    assert values.shape == (len(path), 8)
    np.testing.assert_array_equal(values[:, 0], path.times)
    np.testing.assert_array_equal(values[:, 1:4], path.positions + 0.0)
    same_rotation(values[:, 4:8], path)


def test_json_round_trips_exactly(tmp_path, path):
    write(path, tmp_path / "p.json")
    document = json.loads((tmp_path / "p.json").read_text())
    assert document["camlie"] == camlie.__version__
    assert (document["method"], document["axes"], document["rigid"]) == (path.method, "opencv", path.rigid)
    frames = document["frames"]
    assert [f["frame"] for f in frames] == list(range(len(path)))
    np.testing.assert_array_equal([f["time"] for f in frames], path.times)
    np.testing.assert_array_equal([f["position"] for f in frames], path.positions)
    same_rotation(np.array([[f["quaternion"][c] for c in "xyzw"] for f in frames]), path)
    np.testing.assert_array_equal([f["pose"] for f in frames], path.poses)
    np.testing.assert_array_equal([f["extrinsic"] for f in frames], path.extrinsics)
    np.testing.assert_array_equal([f["fov"] for f in frames], path.fov)


def test_npy_round_trips_exactly(tmp_path, path):
    write(path, tmp_path / "p.npy")
    poses = np.load(tmp_path / "p.npy")
    assert poses.dtype == np.float64 and poses.shape == (len(path), 4, 4)
    np.testing.assert_array_equal(poses, path.poses)


def test_linear_outputs_keep_the_raw_matrices(tmp_path):
    keys = read_keyframes(text=KEYS, name="k.yaml", format="keys")
    with pytest.warns(camlie.CamlieWarning, match="not rigid"):
        path = interpolate(keys, frames=101, method="linear", curve="piecewise")
    write(path, tmp_path / "p.json")
    frames = json.loads((tmp_path / "p.json").read_text())["frames"]
    raw = np.array([f["extrinsic"] for f in frames])
    pose = np.array([f["pose"] for f in frames])
    # the raw lerp of the world-to-camera matrices, and its (non-rigid) inverse
    np.testing.assert_array_equal(raw, path.raw_extrinsics)
    e0, e1 = keys.extrinsics[0], keys.extrinsics[1]
    s = (path.times[10] - keys.times[0]) / (keys.times[1] - keys.times[0])
    np.testing.assert_allclose(raw[10], (1 - s) * e0 + s * e1, atol=1e-14)
    np.testing.assert_allclose(pose @ raw, np.broadcast_to(np.eye(4), raw.shape), atol=1e-9)
    assert so3.orthonormality_error(pose[:, :3, :3]).max() > 0.1
    # CSV: the inverse's centre and the nearest rotation (polar decomposition)
    write(path, tmp_path / "p.csv")
    _, values = read_csv((tmp_path / "p.csv").read_text())
    np.testing.assert_array_equal(values[:, 2:5], pose[:, :3, 3] + 0.0)
    from scipy.linalg import polar

    nearest = np.array([polar(m)[0] for m in pose[:, :3, :3]])
    np.testing.assert_allclose(so3.matrix_from_quat(values[:, 5:9]), nearest, atol=1e-9)


def test_out_axes_converts_every_format(tmp_path):
    path = interpolate(read_keyframes(text=KEYS, name="k.yaml", format="keys"), frames=11)
    write(path, tmp_path / "cv.json")
    write(path, tmp_path / "gl.json", axes="opengl")
    cv = json.loads((tmp_path / "cv.json").read_text())
    gl = json.loads((tmp_path / "gl.json").read_text())
    assert (cv["axes"], gl["axes"]) == ("opencv", "opengl")
    np.testing.assert_array_equal(np.array([f["pose"] for f in gl["frames"]]), np.array([f["pose"] for f in cv["frames"]]) * [1, -1, -1, 1])
    # an OpenGL camera looks down its -z, an OpenCV camera down its +z: the same direction
    view_gl = -np.array([f["pose"] for f in gl["frames"]])[:, :3, 2]
    view_cv = np.array([f["pose"] for f in cv["frames"]])[:, :3, 2]
    np.testing.assert_allclose(view_gl, view_cv, atol=1e-15)


def test_quaternions_are_sign_continuous_in_every_text_format(tmp_path):
    # a path that spins several full turns about one axis: raw quaternions would flip at each turn
    text = "keyframes:\n" + "".join(
        f"  - {{position: [0, 0, 0], rotvec: [0, 0, {a!r}]}}\n" for a in (np.linspace(0, 6 * np.pi, 13) % (2 * np.pi) - np.pi).tolist()
    )
    path = interpolate(read_keyframes(text=text, name="spin.yaml", format="keys"), frames=500)
    write(path, tmp_path / "p.csv")
    _, values = read_csv((tmp_path / "p.csv").read_text())
    q = values[:, 5:9]
    assert np.einsum("ij,ij->i", q[1:], q[:-1]).min() > 0.99
    raw = so3.quat_from_matrix(path.rotations)
    assert np.einsum("ij,ij->i", raw[1:], raw[:-1]).min() < 0  # the flips really were there


def test_write_to_a_stream_and_stdout(tmp_path, capfdbinary):
    path = interpolate(read_keyframes(text=KEYS, name="k.yaml", format="keys"), frames=3)
    buffer = io.BytesIO()
    assert write(path, buffer, format="tum") == "tum"
    assert buffer.getvalue().startswith(b"# camlie")
    assert write(path) == "csv"
    assert capfdbinary.readouterr().out.startswith(b"# camlie")


def test_unknown_format_is_an_input_error(tmp_path):
    path = interpolate(read_keyframes(text=KEYS, name="k.yaml", format="keys"), frames=3)
    with pytest.raises(camlie.InputError, match="unknown format"):
        write(path, tmp_path / "p.csv", format="xls")
    with pytest.raises(camlie.InputError, match="unknown axes"):
        write(path, tmp_path / "p.csv", axes="directx")
