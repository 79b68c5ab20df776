"""camlie's glTF animation played by a real glTF client: three.js's GLTFLoader and AnimationMixer
under Node.js (tests/js/sample.mjs), compared at every frame time with camlie's CSV of the same path.

The CSV holds float64 camera centres and camera-to-world quaternions in the path's camera axes and
world; this test converts them to glTF's (OpenGL camera axes: right-multiply by diag(1, -1, -1);
``world_up="z"``: left-multiply by the turn taking +Z to +Y) with its own few lines of algebra, not
camlie's. glTF stores float32, so the two agree to float32 precision: camera centres within
``POSITION_TOLERANCE`` of the path's extent (relative), orientations within
``ANGLE_TOLERANCE`` radians; float32's own rounding is 6e-8 relative, and what three.js adds (world
matrices composed and decomposed in float64) is far smaller.

A georeferenced path (``tum/georeferenced.tum`` of the real-file corpus, UTM coordinates, through
the CLI) is compared in absolute terms: three.js's world positions within 1 mm of the CSV's, as
the file's origin node makes them (float32 alone would be off by 0.25 m).

three.js's GLTFLoader does not implement KHR_animation_pointer itself (its documentation points to a
separately registered plugin), so it loads the camera with the static ``yfov`` (the first frame's)
and ignores the field-of-view channel; the animated ``yfov`` is tested against the validator and
camlie's own reader in test_gltf.py.

Needs Node.js and the packages of tests/js (``npm ci --prefix tests/js``); without them the test
fails, not skips.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import camlie
from camlie.readers import read_keyframes
from camlie.spline import interpolate
from tests.test_gltf import (GEOREFERENCED_GLTF, INSTALL, JS, ORBIT, SPIN, Z_UP_KEYS, assert_clean, cube_scene,
                             read_csv, validator, world_positions, write_georeferenced)  # noqa: F401 (validator: a fixture)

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
        path = interpolate(read_keyframes(text=text, name="keys.yaml", format="keys"), frames=frames, method=method)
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


# --- a georeferenced path: UTM coordinates ----------------------------------------------------

@pytest.fixture(scope="module")
def georeferenced_played(tmp_path_factory, three):
    """tum/georeferenced.tum through the CLI (test_gltf.write_georeferenced: validated there) as
    CSV and glTF, each glTF file sampled by three.js at every frame time (float64, relative to the
    start, from the CSV) and at the file's own float32 key times."""
    files = write_georeferenced(tmp_path_factory.mktemp("georeferenced"))
    frames = read_csv(files["csv"])
    times = frames["times"] - frames["times"][0]
    key_times = times.astype(np.float32).astype(np.float64)
    requests = [{"file": str(files[name]), "times": t.tolist()} for name in GEOREFERENCED_GLTF for t in (times, key_times)]
    results = three(requests)
    return frames, times, key_times, {name: results[2 * i:2 * i + 2] for i, name in enumerate(GEOREFERENCED_GLTF)}


@pytest.mark.parametrize("name", list(GEOREFERENCED_GLTF))
def test_threejs_plays_a_georeferenced_path_to_the_millimetre(georeferenced_played, name):
    """three.js's world positions (getWorldPosition: the parent's float64 origin composed with the
    float32 animation in float64 matrices) are the CSV's float64 centres to 1 mm at every frame time,
    where float32 alone is off by up to 0.25 m. The error has two parts: float32's rounding of the
    offsets from the origin, at most ``2^-24 * max(E, 1)`` per coordinate (E = 178.4 m, 0.011 mm; all
    there is at the file's own key times), and the float32 key times, off the float64 frame times by
    up to ``dt`` = 6.1e-5 s (half a float32 step at 1349 s), times the speed (up to 1.6 m/s here;
    seen 0.080 mm). Orientations likewise: ANGLE_TOLERANCE at the key times (seen 9e-8 rad), plus
    ``dt`` times the angular speed (up to 0.23 rad/s; seen 1.1e-5 rad) at the frame times."""
    frames, times, key_times, results = georeferenced_played
    world_up = "z" if name == "zup" else "y"
    positions, rotations = gltf_poses(frames, "opencv", world_up)
    extent = float(np.max(positions.max(axis=0) - positions.min(axis=0)))
    storage = 2.0**-24 * max(extent, 1.0)
    step = np.diff(frames["times"])
    speed = (np.linalg.norm(np.diff(positions, axis=0), axis=1) / step).max()
    turn = (angles_between(rotations[:-1], rotations[1:]) / step).max()
    dt = np.abs(key_times - times).max()
    assert dt <= np.spacing(np.float32(times[-1])) / 2
    at_frames, at_keys = results[name]
    for got in (at_frames, at_keys):
        assert got["node"] == (3 if name == "scene" else 0) and got["name"] == "camera"
        assert sorted(got["tracks"]) == ["camera.position", "camera.quaternion"]
        assert got["duration"] == pytest.approx(times[-1], rel=1e-7)
    # at the file's key times: float32's rounding of the offsets, and nothing else
    error = np.abs(np.array(at_keys["positions"]) - positions).max()
    assert error <= storage, f"{name}: off by {error * 1e3:.4f} mm at the key times"
    angle = angles_between(rotation_matrices(np.array(at_keys["quaternions"])), rotations).max()
    assert angle <= ANGLE_TOLERANCE
    # at the frame times: within 1 mm, as the issue asks, and within the bound above
    error = np.linalg.norm(np.array(at_frames["positions"]) - positions, axis=1).max()
    assert error <= 1e-3, f"{name}: off by {error * 1e3:.4f} mm"
    assert error <= np.sqrt(3) * storage + speed * dt
    angle = angles_between(rotation_matrices(np.array(at_frames["quaternions"])), rotations).max()
    assert angle <= ANGLE_TOLERANCE + turn * dt, f"{name}: orientations off by {angle:.3g} rad"
    # and float32 alone (the file without its origin) is far off: the comparison can fail
    assert np.linalg.norm(positions.astype(np.float32) - positions, axis=1).max() > 0.1
