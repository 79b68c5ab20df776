"""camlie's glTF animation played by a real glTF client: three.js's GLTFLoader and AnimationMixer
under Node.js (tests/js/sample.mjs), compared at every frame time with camlie's CSV of the same path.

The CSV holds float64 camera centres and camera-to-world quaternions in the path's camera axes and
world; this test converts them to glTF's (OpenGL camera axes: right-multiply by diag(1, -1, -1);
``world_up="z"``: left-multiply by the turn taking +Z to +Y) with its own few lines of algebra, not
camlie's. glTF stores float32, so the two agree to float32 precision: camera centres within
``POSITION_TOLERANCE`` of the path's extent (relative), orientations within
``ANGLE_TOLERANCE`` radians; float32's own rounding is 6e-8 relative, and what three.js adds (world
matrices composed and decomposed in float64) is far smaller.

three.js's GLTFLoader does not implement KHR_animation_pointer itself (its documentation points to a
separately registered plugin), so it loads the camera with the static ``yfov`` (the first frame's)
and ignores the field-of-view channel; the animated ``yfov`` is tested against the validator and
camlie's own reader in test_gltf.py.

Needs Node.js and the packages of tests/js (``npm ci --prefix tests/js``); without them the test
fails, not skips.
"""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import camlie
from camlie.load import parse_keyframes
from camlie.solver import interpolate
from tests.test_gltf import INSTALL, JS, ORBIT, SPIN, Z_UP_KEYS, assert_clean, cube_scene, validator  # noqa: F401 (validator: a fixture)

SAMPLE = JS / "sample.mjs"
POSITION_TOLERANCE = 2e-6
"""Camera centres: |three.js - CSV| <= this times the path's extent (its largest |coordinate|);
seen: up to 1.9e-7."""
ANGLE_TOLERANCE = 2e-6
"""Orientations: the angle between three.js's and the CSV's, radians; seen: up to 3.7e-7, on the
spin (float32 key times are off the float64 frame times by up to 2.4e-7 s, at up to 3 rad/s)."""

Z_TO_Y = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])
OPENCV_TO_OPENGL = np.diag([1.0, -1.0, -1.0])

CASES = {  # name: (keys, method, world_up, frames)
    "orbit-lie-opencv": (ORBIT.format(axes="opencv"), "lie", "y", 121),
    "orbit-quaternion-opencv": (ORBIT.format(axes="opencv"), "quaternion", "y", 121),
    "spin-lie-opencv": (SPIN, "lie", "y", 81),  # crosses w = 0: sign continuity matters for slerp
    "zup-lie-opencv": (Z_UP_KEYS, "lie", "z", 91),
    "zup-quaternion-opencv": (Z_UP_KEYS, "quaternion", "z", 91),
}


@pytest.fixture(scope="module")
def three():
    """``sample(requests) -> results``: tests/js/sample.mjs over all requests in one Node process."""
    node = shutil.which("node")
    if node is None:
        pytest.fail(f"node is not installed; the three.js test needs Node.js and the packages of tests/js ({INSTALL})",
                    pytrace=False)
    if not (JS / "node_modules" / "three" / "package.json").is_file():
        pytest.fail(f"three.js is not installed; run `{INSTALL}`", pytrace=False)

    def sample(requests: list[dict]) -> list[dict]:
        run = subprocess.run([node, str(SAMPLE)], input=json.dumps(requests), capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, f"sample.mjs failed (exit {run.returncode}):\n{run.stderr}"
        results = json.loads(run.stdout)
        assert [r["file"] for r in results] == [r["file"] for r in requests]
        return results

    return sample


def read_csv(file: Path) -> dict[str, np.ndarray]:
    with file.open(newline="") as stream:
        rows = list(csv.DictReader(line for line in stream if not line.startswith("#")))  # the axes line
    column = lambda *names: np.array([[float(row[n]) for n in names] for row in rows])  # noqa: E731
    result = {"times": column("time")[:, 0], "positions": column("x", "y", "z"), "quaternions": column("qx", "qy", "qz", "qw")}
    if "fov" in rows[0]:
        result["fov"] = column("fov")[:, 0]
    return result


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions ``(N, 4)``, ``x, y, z, w``."""
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def gltf_poses(frames: dict[str, np.ndarray], axes: str, world_up: str) -> tuple[np.ndarray, np.ndarray]:
    """The CSV's camera centres and camera-to-world rotations, in glTF's camera axes and world."""
    positions, rotations = frames["positions"], rotation_matrices(frames["quaternions"])
    if axes == "opencv":
        rotations = rotations @ OPENCV_TO_OPENGL
    if world_up == "z":
        positions, rotations = positions @ Z_TO_Y.T, Z_TO_Y @ rotations
    return positions, rotations


def angles_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angles of ``a^T b`` for rotation matrices ``(N, 3, 3)``, accurate near zero."""
    relative = np.swapaxes(a, 1, 2) @ b
    skew = np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                     relative[:, 1, 0] - relative[:, 0, 1]], -1)
    trace = np.trace(relative, axis1=1, axis2=2)
    return np.arctan2(np.linalg.norm(skew, axis=1), trace - 1)


@pytest.fixture(scope="module")
def played(tmp_path_factory, three, validator):  # noqa: F811 (the imported fixture)
    """Every case written as CSV, GLB and glTF (all passing the validator), and its animation
    sampled by three.js at every frame time; and one case added to a user's scene (GLB, and .gltf
    with a .bin file elsewhere)."""
    directory = tmp_path_factory.mktemp("threejs")
    cases, requests = {}, []
    for name, (text, method, world_up, frames) in CASES.items():
        path = interpolate(parse_keyframes(text, "keys.yaml"), frames=frames, method=method)
        assert path.axes == "opencv"  # so the comparison crosses camera axes
        csv_file = directory / f"{name}.csv"
        camlie.write(path, csv_file)
        frames_ = read_csv(csv_file)
        times = (frames_["times"] - frames_["times"][0]).tolist()
        files = []
        for fmt in ("glb", "gltf"):
            files.append(directory / f"{name}.{fmt}")
            camlie.write(path, files[-1], world_up=world_up)
        if name == "orbit-lie-opencv":
            for layout in ("glb", "gltf-files"):
                scene = cube_scene(directory / layout / "scene", layout, textured=False)
                out = directory / layout / "elsewhere"
                out.mkdir()
                for fmt in ("glb", "gltf"):
                    files.append(out / f"with-camera.{fmt}")
                    camlie.write(path, files[-1], scene=scene, world_up=world_up)
        cases[name] = (path, frames_, world_up, files)
        requests += [{"file": str(file), "times": times} for file in files]
    assert_clean(validator([Path(r["file"]) for r in requests], external=True))
    results = {Path(r["file"]): r for r in three(requests)}
    return cases, results


@pytest.mark.parametrize("name", list(CASES))
def test_threejs_plays_the_csv_path(played, name):
    cases, results = played
    path, frames, world_up, files = cases[name]
    positions, rotations = gltf_poses(frames, path.axes, world_up)
    extent = np.abs(positions).max()
    for file in files:
        got = results[file]
        assert got["node"] == (3 if "with-camera" in file.name else 0) and got["name"] == "camera"
        assert got["duration"] == pytest.approx(frames["times"][-1] - frames["times"][0], rel=1e-7)
        # three.js moves the node; it ignores the KHR_animation_pointer channel (no track for it)
        assert sorted(got["tracks"]) == ["camera.position", "camera.quaternion"]
        three_positions = np.array(got["positions"])
        three_rotations = rotation_matrices(np.array(got["quaternions"]))
        assert three_positions.shape == positions.shape
        error = np.abs(three_positions - positions).max() / extent
        assert error <= POSITION_TOLERANCE, f"{file.name}: camera centres off by {error:.3g} of the path's extent"
        angle = angles_between(three_rotations, rotations).max()
        assert angle <= ANGLE_TOLERANCE, f"{file.name}: orientations off by {angle:.3g} rad"
        # the camera's static field of view: the first frame's
        fov = frames["fov"][0] if "fov" in frames else 50.0
        assert got["fov"] == pytest.approx(fov, rel=1e-6)


def test_the_comparison_can_fail(played):
    """The comparison sees a frame's worth of error: the CSV shifted by one frame is far off."""
    cases, results = played
    path, frames, world_up, files = cases["orbit-lie-opencv"]
    positions, rotations = gltf_poses(frames, path.axes, world_up)
    got = results[files[0]]
    assert np.abs(np.array(got["positions"])[1:] - positions[:-1]).max() > 1e3 * POSITION_TOLERANCE
    assert angles_between(rotation_matrices(np.array(got["quaternions"]))[1:], rotations[:-1]).max() > 1e3 * ANGLE_TOLERANCE
    # and without the world turn, a Z-up path is far off
    path, frames, world_up, files = cases["zup-lie-opencv"]
    positions, _ = gltf_poses(frames, path.axes, "y")
    assert np.abs(np.array(results[files[0]]["positions"]) - positions).max() > 1.0
