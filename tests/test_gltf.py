"""glTF 2.0 / GLB writers: the Khronos glTF-Validator on what they write, and a round trip through
a small reader of our own.

The validator is the npm package ``gltf-validator``, pinned in ``tests/js/package.json``; install
it with ``npm ci --prefix tests/js``. Without it (or without ``node``) these tests fail, not skip.
"""

from __future__ import annotations

import base64
import io
import json
import math
import shutil
import struct
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest

import camlie
from camlie.errors import CamlieWarning, InputError
from camlie.export import gltf as gltf_writer
from camlie.load import parse_keyframes
from camlie.path import CameraPath
from camlie.solver import interpolate

JS = Path(__file__).parent / "js"
VALIDATE = JS / "validate.mjs"
INSTALL = "npm ci --prefix tests/js"

TWO_KEYS = """
axes: {axes}
keyframes:
  - {{time: -1.0, position: [0, 0, 5], look_at: [0, 0, 0]{fov0}}}
  - {{time: 1.5, position: [5, 0, 0], look_at: [0, 0, 0]{fov1}}}
"""

ORBIT = """
axes: {axes}
keyframes:
  - {{time: -2.0, position: [0, 1, 4], look_at: [0, 0, 0], fov: 45}}
  - {{time: -0.5, position: [4, 1, 0], look_at: [0, 0, 0], fov: 45}}
  - {{time: 0.25, position: [0, 2, -4], look_at: [0, 0, 0], fov: 45}}
  - {{time: 1.0, position: [-4, 1, 0], look_at: [0, 0, 0], fov: 45}}
  - {{time: 3.0, position: [0, 1, 4], look_at: [0, 0.5, 0], fov: 45}}
"""

SPIN = """
axes: opencv
keyframes:
  - {time: 0, position: [0, 0, 0], rotvec: [0, 0, 0]}
  - {time: 1, position: [1, 0, 0], rotvec: [0, 2.8, 0]}
  - {time: 2, position: [2, 0, 0], rotvec: [0, -0.6, 0]}
  - {time: 3, position: [3, 0, 0], rotvec: [0, 2.5, 0.4]}
  - {time: 4, position: [4, 0, 0], rotvec: [3.0, 0, 0]}
"""


def two_key_path(axes: str = "opencv", fov: tuple[float, float] | None = (40.0, 60.0), method: str = "lie",
                 frames: int = 60) -> CameraPath:
    f0, f1 = (", fov: %g" % fov[0], ", fov: %g" % fov[1]) if fov else ("", "")
    keys = parse_keyframes(TWO_KEYS.format(axes=axes, fov0=f0, fov1=f1), "keys.yaml")
    return interpolate(keys, frames=frames, method=method)


def parsed_path(text: str, method: str = "lie", frames: int = 97) -> CameraPath:
    return interpolate(parse_keyframes(text, "keys.yaml"), frames=frames, method=method)


# --- the validator -----------------------------------------------------------------------------

@pytest.fixture(scope="session")
def validator():
    """``validate(files) -> list of reports``, running the Khronos validator once over all files."""
    node = shutil.which("node")
    if node is None:
        pytest.fail(f"node is not installed; the glTF tests need Node.js and the validator ({INSTALL})", pytrace=False)
    if not (JS / "node_modules" / "gltf-validator" / "package.json").is_file():
        pytest.fail(f"the Khronos glTF-Validator is not installed; run `{INSTALL}`", pytrace=False)

    def validate(files: list[Path]) -> list[dict]:
        run = subprocess.run([node, str(VALIDATE), *map(str, files)], capture_output=True, text=True, timeout=120)
        assert run.returncode in (0, 1), f"validator failed (exit {run.returncode}):\n{run.stderr}\n{run.stdout[:4000]}"
        reports = json.loads(run.stdout)
        assert len(reports) == len(files)
        return reports

    return validate


def assert_clean(reports: list[dict]) -> None:
    bad = []
    for report in reports:
        issues = report["issues"]
        if issues["numErrors"] or issues["numWarnings"]:
            bad.append(f"{report['path']}: {issues['numErrors']} errors, {issues['numWarnings']} warnings\n"
                       + "\n".join(f"  [{m['severity']}] {m['code']} at {m.get('pointer', '-')}: {m['message']}"
                                   for m in issues["messages"]))
    assert not bad, "glTF-Validator found problems:\n" + "\n".join(bad)


def write_both(path: CameraPath, directory: Path, stem: str) -> list[Path]:
    files = [directory / f"{stem}.gltf", directory / f"{stem}.glb"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)  # a varying fov; tested on its own below
        for file in files:
            camlie.write(path, file)
    return files


# --- a small reader ----------------------------------------------------------------------------

def read_gltf(file: Path) -> tuple[dict, bytes]:
    data = file.read_bytes()
    if data[:4] == b"glTF":
        magic, version, length = struct.unpack_from("<III", data, 0)
        assert (version, length) == (2, len(data))
        chunks, offset = [], 12
        while offset < len(data):
            size, kind = struct.unpack_from("<II", data, offset)
            assert size % 4 == 0 and offset % 4 == 0
            chunks.append((kind, data[offset + 8:offset + 8 + size]))
            offset += 8 + size
        assert offset == len(data)
        assert [kind for kind, _ in chunks] == [0x4E4F534A, 0x004E4942]
        document = json.loads(chunks[0][1].decode("utf-8"))
        assert "uri" not in document["buffers"][0]
        return document, chunks[1][1]
    document = json.loads(data.decode("utf-8"))
    prefix = "data:application/octet-stream;base64,"
    uri = document["buffers"][0]["uri"]
    assert uri.startswith(prefix)
    binary = base64.b64decode(uri[len(prefix):], validate=True)
    assert len(binary) == document["buffers"][0]["byteLength"]
    return document, binary


COMPONENTS = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def accessor(document: dict, binary: bytes, index: int) -> np.ndarray:
    acc = document["accessors"][index]
    view = document["bufferViews"][acc["bufferView"]]
    assert acc["componentType"] == 5126 and "byteStride" not in view
    k = COMPONENTS[acc["type"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    values = np.frombuffer(binary, "<f4", acc["count"] * k, start).reshape(acc["count"], k)
    if "min" in acc:  # exactly the float32 extremes of what is written
        assert np.array_equal(np.float32(acc["min"]), values.min(axis=0))
        assert np.array_equal(np.float32(acc["max"]), values.max(axis=0))
    return values


def animation(file: Path) -> dict:
    """times, translations, rotations and the document of a camlie glTF file."""
    document, binary = read_gltf(file)
    (anim,) = document["animations"]
    by_path = {}
    for channel in anim["channels"]:
        assert channel["target"]["node"] == 0
        sampler = anim["samplers"][channel["sampler"]]
        assert sampler["interpolation"] == "LINEAR"
        by_path[channel["target"]["path"]] = sampler
    assert set(by_path) == {"translation", "rotation"}
    assert by_path["translation"]["input"] == by_path["rotation"]["input"]
    return {
        "document": document,
        "times": accessor(document, binary, by_path["translation"]["input"])[:, 0],
        "translation": accessor(document, binary, by_path["translation"]["output"]),
        "rotation": accessor(document, binary, by_path["rotation"]["output"]),
    }


# --- tests -------------------------------------------------------------------------------------

CASES = {
    "lie-opencv-fov": lambda: two_key_path("opencv", (40, 60), "lie"),
    "lie-opengl-nofov": lambda: two_key_path("opengl", None, "lie"),
    "quaternion-opencv-nofov": lambda: two_key_path("opencv", None, "quaternion"),
    "quaternion-opengl-fov": lambda: two_key_path("opengl", (30, 30), "quaternion"),
    "linear-opencv-fov": lambda: two_key_path("opencv", (50, 20), "linear"),
    "orbit-lie-opencv": lambda: parsed_path(ORBIT.format(axes="opencv"), "lie"),
    "orbit-quaternion-opengl": lambda: parsed_path(ORBIT.format(axes="opengl"), "quaternion"),
    "spin-quaternion": lambda: parsed_path(SPIN, "quaternion", 41),
    "spin-lie": lambda: parsed_path(SPIN, "lie", 41),
    "unix-times": lambda: CameraPath(times=1.7e9 + np.arange(300) / 30.0,
                                     poses=two_key_path("opengl", None, frames=300).poses, axes="opengl"),
    "one-frame": lambda: CameraPath(times=np.array([-3.0]), poses=np.eye(4)[None], fov=np.array([70.0])),
}


@pytest.fixture(scope="module")
def written(tmp_path_factory, validator):
    """Every case written as .gltf and .glb, validated in one validator run."""
    directory = tmp_path_factory.mktemp("gltf")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)  # 'linear' is not rigid
        paths = {name: make() for name, make in CASES.items()}
    files = {name: write_both(path, directory, name) for name, path in paths.items()}
    reports = validator([f for pair in files.values() for f in pair])
    return paths, files, reports


def test_validator_finds_no_errors_or_warnings(written):
    _, _, reports = written
    assert all(r["validatorVersion"] == "2.0.0-dev.3.10" for r in reports)
    assert_clean(reports)
    for report in reports:
        assert report["info"]["animationCount"] == 1
        assert report["info"]["hasDefaultScene"] is True


def test_validator_catches_a_broken_file(tmp_path, validator):
    """The harness really reports problems: a time max one float32 step off."""
    document, binary = gltf_writer.build(two_key_path(fov=None))
    document["accessors"][0]["max"] = [2.5000003]  # a float32 step above the last time
    document["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
    file = tmp_path / "broken.gltf"
    file.write_text(json.dumps(document))
    (report,) = validator([file])
    assert report["issues"]["numErrors"] > 0
    assert "ACCESSOR_MAX_MISMATCH" in {m["code"] for m in report["issues"]["messages"]}


@pytest.mark.parametrize("name", list(CASES))
def test_round_trip(written, name):
    paths, files, _ = written
    path = paths[name]
    gl = path.to_axes("opengl")
    decoded = [animation(file) for file in files[name]]
    for got in decoded:
        np.testing.assert_allclose(got["times"], gl.times - gl.times[0], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(got["translation"], gl.positions, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(got["rotation"], gl.quaternions, rtol=1e-6, atol=1e-6)
        document = got["document"]
        assert document["asset"] == {"version": "2.0", "generator": f"camlie {camlie.__version__}"}
        (node,) = document["nodes"]
        assert node["name"] == "camera" and node["camera"] == 0 and "matrix" not in node
        assert node["translation"] == got["translation"][0].tolist()
        assert node["rotation"] == got["rotation"][0].tolist()
        assert document["scenes"] == [{"nodes": [0]}] and document["scene"] == 0
        assert document["animations"][0]["name"] == "camera path"
        assert document["animations"][0]["extras"]["camlie"]["start_time"] == path.times[0]
        (camera,) = document["cameras"]
        assert camera["type"] == "perspective"
        fov = 50.0 if path.fov is None else path.fov[0]
        assert camera["perspective"]["yfov"] == pytest.approx(math.radians(fov), rel=1e-12)
        assert camera["perspective"]["znear"] == 0.01
        assert "zfar" not in camera["perspective"]
    # the two containers hold the same document and buffer
    assert decoded[0]["document"] == decoded[1]["document"] | {"buffers": decoded[0]["document"]["buffers"]}
    for key in ("times", "translation", "rotation"):
        assert np.array_equal(decoded[0][key], decoded[1][key])


@pytest.mark.parametrize("name", list(CASES))
def test_no_sign_flips_and_unit_quaternions(written, name):
    _, files, _ = written
    for file in files[name]:
        q = animation(file)["rotation"].astype(np.float64)
        assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) > 0)
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)


def test_spin_needs_sign_continuity():
    """The spin case really crosses w = 0, so the test above checks something."""
    q = parsed_path(SPIN, "quaternion", 41).to_axes("opengl").quaternions
    assert np.any(q[:, 3] < 0) and np.any(q[:, 3] > 0)  # quat_from_matrix alone gives w >= 0


def test_opencv_and_opengl_paths_give_the_same_file(tmp_path):
    cv = two_key_path("opencv", (40, 60))
    assert cv.axes == "opencv"
    gl = cv.to_axes("opengl")
    for fmt in ("gltf", "glb"):
        a, b = io.BytesIO(), io.BytesIO()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CamlieWarning)
            camlie.write(cv, a, format=fmt)
            camlie.write(gl, b, format=fmt)
        assert a.getvalue() == b.getvalue()
    # the same cameras described in a file in either axes
    a_files = write_both(two_key_path("opencv", None), tmp_path, "cv")
    b_files = write_both(two_key_path("opengl", None), tmp_path, "gl")
    for a_file, b_file in zip(a_files, b_files):
        a_anim, b_anim = animation(a_file), animation(b_file)
        for key in ("times", "translation", "rotation"):
            np.testing.assert_allclose(a_anim[key], b_anim[key], rtol=1e-6, atol=1e-6)
    # and camera -Z looks where an opencv camera's +Z looks
    q = animation(a_files[0])["rotation"][0].astype(np.float64)
    x, y, z, w = q
    minus_z = -np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    np.testing.assert_allclose(minus_z, [0, 0, -1], atol=1e-6)  # from (0, 0, 5) towards the origin


def test_times_that_collapse_in_float32_are_refused():
    poses = np.tile(np.eye(4), (3, 1, 1))
    path = CameraPath(times=np.array([0.0, 1.0, 1.0 + 1e-9]), poses=poses)
    for fmt in ("gltf", "glb"):
        with pytest.raises(InputError, match="too many frames for float32 time resolution") as caught:
            camlie.write(path, io.BytesIO(), format=fmt)
        assert "fewer frames" in str(caught.value) and "longer duration" in str(caught.value)


def test_collapse_leaves_no_file(tmp_path):
    path = CameraPath(times=np.array([0.0, 1.0, 1.0 + 1e-9]), poses=np.tile(np.eye(4), (3, 1, 1)))
    with pytest.raises(InputError):
        camlie.write(path, tmp_path / "out.glb")
    assert list(tmp_path.iterdir()) == []


def test_varying_fov_warns_and_constant_does_not():
    with pytest.warns(CamlieWarning, match="field of view changes"):
        camlie.write(two_key_path(fov=(40, 60)), io.BytesIO(), format="glb")
    with warnings.catch_warnings():
        warnings.simplefilter("error", CamlieWarning)
        camlie.write(two_key_path(fov=(40, 40)), io.BytesIO(), format="glb")
        camlie.write(two_key_path(fov=None), io.BytesIO(), format="glb")


def test_glb_layout():
    stream = io.BytesIO()
    camlie.write(two_key_path(fov=None, frames=7), stream, format="glb")
    data = stream.getvalue()
    magic, version, length = struct.unpack_from("<III", data)
    assert (magic, version, length) == (0x46546C67, 2, len(data))
    json_length, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A and json_length % 4 == 0
    text = data[20:20 + json_length]
    assert text == text.rstrip(b" ") + b" " * (len(text) - len(text.rstrip(b" ")))
    json.loads(text)
    bin_length, bin_type = struct.unpack_from("<II", data, 20 + json_length)
    assert bin_type == 0x004E4942 and bin_length % 4 == 0
    assert 20 + json_length + 8 + bin_length == len(data)


def test_progress_called_once_with_the_frame_count():
    path = two_key_path(fov=None, frames=33)
    for fmt in ("gltf", "glb"):
        calls = []
        camlie.write(path, io.BytesIO(), format=fmt, progress=calls.append)
        assert calls == [33]


def orbit_path(n: int, duration: float, axes: str = "opencv") -> CameraPath:
    """``n`` frames of a camera turning about +y while it moves, built directly (no solver)."""
    times = np.linspace(0.0, duration, n)
    angle = times * (4 * np.pi / duration)
    c, s = np.cos(angle), np.sin(angle)
    poses = np.zeros((n, 4, 4))
    poses[:, 0, 0], poses[:, 0, 2], poses[:, 1, 1] = c, s, 1.0
    poses[:, 2, 0], poses[:, 2, 2], poses[:, 3, 3] = -s, c, 1.0
    poses[:, :3, 3] = np.stack([4 * s, 0.1 * times, 4 * c], -1)
    return CameraPath(times=times, poses=poses, axes="opengl").to_axes(axes)


def test_a_million_frames_is_fast():
    """The writers are vectorised: 1,000,000 frames take a fraction of a second. Only the writers
    are timed: the path's quaternions (a cached property of CameraPath, not the writers' work,
    about 0.7 s here) are filled in with their closed form, a turn about +y."""
    import time

    n = 1_000_000
    path = orbit_path(n, 600.0, axes="opengl")
    half = path.times * (2 * np.pi / 600.0)
    zero = np.zeros(n)
    path.__dict__["quaternions"] = np.stack([zero, np.sin(half), zero, np.cos(half)], -1)
    for fmt in ("glb", "gltf"):
        start = time.perf_counter()
        stream = io.BytesIO()
        camlie.write(path, stream, format=fmt)
        elapsed = time.perf_counter() - start
        assert len(stream.getvalue()) > 32 * n
        assert elapsed < 1.5, f"writing {n} frames as {fmt} took {elapsed:.2f} s"


def test_positions_beyond_float32_are_refused():
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[1, 0, 3] = 1e39
    with pytest.raises(InputError, match="float32"):
        camlie.write(CameraPath(times=np.array([0.0, 1.0, 2.0]), poses=poses), io.BytesIO(), format="gltf")
