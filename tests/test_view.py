"""camlie's preview page (``camlie view``) in a real headless browser: Debian's Chromium driven by
Playwright (tests/js/view.mjs, the npm package ``playwright-core``), three.js answered from the npm
copy in tests/js/node_modules for the page's CDN URL, nothing else reachable.

Each page is read back through its test hook, ``window.camlie``: ``seek(t)`` at every frame time of
camlie's CSV of the same path (written by ``camlie interp`` with the same options), then
``cameraPose()``. The CSV's poses are turned into three.js's camera axes (OpenGL) with this test's
own algebra (tests/test_threejs.py's), and compared:

- at the CSV's frame times, the page's camera is camlie's frame: float64 all the way (JSON numbers
  as the shortest text that reads back to the same double, three.js's float64 ``Vector3`` and
  ``Quaternion``), so centres within ``EXACT`` of the path's extent and orientations within
  ``EXACT`` radians (rounding of the test's own axis change; seen: 0 and 2.2e-16);
- a path of more frames than the page embeds (``MAX_EMBEDDED``) is lerped and slerped between the
  embedded frames: there the page states how far it is from camlie's path (``between``, measured
  when the page is made at a quarter, half and three quarters of every interval, near where the
  chord's two leading error terms peak); at every 20th CSV frame the error is within that, plus
  ``NEXT_ORDER`` of it (the probes miss a peak by up to 3%), and the statement itself is within ``DECIMATED`` (relative, and radians) on the
  test's 20,001-frame orbit;
- a tampered page (one embedded centre and one orientation nudged by 1e-6) fails the comparison at
  exactly those frames: the check can fail.

Without Chromium the browser tests skip with the reason, except in CI (``CI`` set), where they fail.
Screenshots of the default views go to tests/artifacts/ (git-ignored); docs/preview.png is the
flythrough's.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

from camlie import view
from camlie.view import scene as view_scene
from tests.conftest import realworld_file
from tests.test_gltf import INSTALL, JS, Z_UP_KEYS, cube_scene
from tests.test_threejs import OPENCV_TO_OPENGL, angles_between, rotation_matrices

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = Path(__file__).parent / "artifacts"
DRIVER = JS / "view.mjs"
EXACT = 1e-12
"""At the CSV's frame times: centre error / the path's extent, and the angle in radians."""
NEXT_ORDER = 0.1
"""Between embedded frames: the share of the stated error allowed for the probes' missing a peak."""
DECIMATED = 1e-6
"""The stated error between embedded frames on the 20,001-frame orbit: relative to its extent, and radians."""
CHROMIUM_ARGS_NOTE = "launched with --headless --no-sandbox --disable-gpu (WebGL through SwiftShader)"


def chromium() -> str:
    """Chromium's executable (``CAMLIE_CHROMIUM``, else ``chromium`` on the PATH); without it the
    test skips, or fails in CI."""
    found = shutil.which(os.environ.get("CAMLIE_CHROMIUM") or "chromium") or shutil.which("chromium-browser")
    if found is None:
        reason = "Chromium is not installed (Debian: apt-get install chromium); the preview page's browser tests need it"
        if os.environ.get("CI"):
            pytest.fail(reason + " (CI must run them)", pytrace=False)
        pytest.skip(reason)
    return found


def read_csv(file: Path) -> dict[str, np.ndarray]:
    """camlie's CSV (its first line the comment, then the column names): float64 ``times``,
    ``positions``, ``quaternions`` and ``fov`` where it has one, through numpy's correctly rounded
    parser (tests/test_gltf.read_csv's row loop is slow on 20,001 frames)."""
    with file.open() as stream:
        assert stream.readline().startswith("# camlie")
        names = stream.readline().strip().split(",")
    table = np.loadtxt(file, delimiter=",", skiprows=2, ndmin=2)
    column = {name: table[:, i] for i, name in enumerate(names)}
    frames = {"times": column["time"], "positions": table[:, [names.index(c) for c in "xyz"]],
              "quaternions": table[:, [names.index(c) for c in ("qx", "qy", "qz", "qw")]]}
    return frames | ({"fov": column["fov"]} if "fov" in column else {})


def page_data(file: Path) -> dict:
    """The JSON a page embeds."""
    match = re.search(r'<script type="application/json" id="camlie-data">(.*?)</script>', file.read_text(), re.S)
    assert match, f"{file}: no embedded data"
    return json.loads(match.group(1))


def ply(file: Path, positions: np.ndarray, colors: np.ndarray, fmt: str = "binary_little_endian") -> Path:
    """A PLY point cloud with float32 ``x y z`` and uchar ``red green blue``, a face element after them."""
    header = (f"ply\nformat {fmt} 1.0\ncomment made by tests/test_view.py\nelement vertex {len(positions)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\n"
              "element face 0\nproperty list uchar int vertex_indices\nend_header\n")
    if fmt == "ascii":
        body = "".join(f"{x!r} {y!r} {z!r} {r} {g} {b}\n" for (x, y, z), (r, g, b) in zip(positions.tolist(), colors.tolist()))
        file.write_bytes(header.encode() + body.encode())
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        vertex = np.dtype([("p", order + "f4", 3), ("c", "u1", 3)])
        table = np.empty(len(positions), vertex)
        table["p"], table["c"] = positions, colors
        file.write_bytes(header.encode() + table.tobytes())
    return file


def room_points() -> tuple[np.ndarray, np.ndarray]:
    """A floor of points under the flythrough and a ball round its main target, coloured."""
    rng = np.random.default_rng(7)
    floor = np.c_[rng.uniform(-9, 8, 6000), np.zeros(6000), rng.uniform(-9, 9, 6000)]
    ball = rng.normal(size=(2000, 3))
    ball = ball / np.linalg.norm(ball, axis=1, keepdims=True) + [0, 1, 0]
    points = np.concatenate([floor, ball]).astype(np.float32)
    colors = np.concatenate([np.tile([90, 110, 90], (6000, 1)), np.tile([230, 120, 60], (2000, 1))]).astype(np.uint8)
    return points, colors


# name: (keys, options, CSV axes, scene)
CASES = {
    "orbit": ("examples/orbit.yaml", ["--loop", "-n", "121"], None, None),
    "flythrough": ("examples/flythrough.yaml", ["-n", "300", "--ease", "smooth", "-c", "c2"], "opencv", "room.ply"),
    "decimated": ("examples/orbit.yaml", ["--loop", "-n", "20001"], None, None),
    "zup-gltf": ("zup.yaml", ["-n", "91", "-m", "quaternion", "--world-up", "z"], "opencv", "scene.gltf"),
    "colmap": ("colmap/scene2mesh/images.txt", ["--every", "10", "-n", "200"], "opencv", "colmap/scene2mesh/points3D.txt"),
}
TAMPERED = (7, 40)
"""Frames of the orbit's page whose centre (the first) and orientation (the second) are nudged."""


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """Every case's page and CSV, the tampered page, all opened in one Chromium:
    ``{name: (page file, CSV frames, page result)}``."""
    from typer.testing import CliRunner

    from camlie.cli import app

    executable = chromium()
    node = shutil.which("node")
    if node is None or not (JS / "node_modules" / "playwright-core" / "package.json").is_file():
        pytest.fail(f"Node.js and the packages of tests/js are needed (run `{INSTALL}`)", pytrace=False)
    directory = tmp_path_factory.mktemp("view")
    (directory / "zup.yaml").write_text(Z_UP_KEYS)
    gltf_scene = cube_scene(directory / "gltf-files" / "scene", "gltf-files")
    ply(directory / "room.ply", *room_points())
    runner = CliRunner()
    cases, requests = {}, []
    ARTIFACTS.mkdir(exist_ok=True)
    for name, (keys, options, axes, scene) in CASES.items():
        if keys.startswith("colmap/"):
            try:
                keys, scene = str(realworld_file(keys)), str(realworld_file(scene))
            except pytest.skip.Exception as absent:
                cases[name] = absent.msg  # that case's tests skip with the reason; the others run
                continue
        else:
            keys = str(ROOT / keys) if keys.startswith("examples/") else str(directory / keys)
            scene = None if scene is None else str(gltf_scene if scene == "scene.gltf" else directory / scene)
        page, csv = directory / f"{name}.html", directory / f"{name}.csv"
        extra = [] if scene is None else ["--scene", scene]
        made = runner.invoke(app, ["view", keys, *options, *extra, "-o", str(page)], catch_exceptions=False)
        assert made.exit_code == 0, made.stderr
        shape = [o for o in options if o not in ("--world-up", "z")]
        made = runner.invoke(app, ["interp", keys, *shape, *(["--out-axes", axes] if axes else []), "-o", str(csv)],
                             catch_exceptions=False)
        assert made.exit_code == 0, made.stderr
        frames = read_csv(csv)
        cases[name] = (page, frames, axes)
        times = frames["times"] if name != "decimated" else frames["times"][::20]
        requests.append({"file": str(page), "times": times.tolist(), "screenshot": str(ARTIFACTS / f"view-{name}.png"),
                         "through": str(ARTIFACTS / f"view-{name}-through.png") if name == "flythrough" else None})
    tampered = tamper(cases["orbit"][0], directory / "tampered.html")  # (orbit: always made)
    cases["tampered"] = (tampered, cases["orbit"][1], None)
    requests.append({"file": str(tampered), "times": cases["orbit"][1]["times"].tolist()})
    request = {"chromium": executable, "userDataDir": str(tmp_path_factory.mktemp("chromium-profile")), "pages": requests}
    run = subprocess.run([node, str(DRIVER)], input=json.dumps(request), capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, f"view.mjs failed (exit {run.returncode}):\n{run.stderr[-4000:]}"
    results = {Path(r["file"]): r for r in json.loads(run.stdout)}
    print(f"\nscreenshots of the preview pages ({CHROMIUM_ARGS_NOTE}): {ARTIFACTS}")
    return {name: case if isinstance(case, str) else (*case, results[case[0]]) for name, case in cases.items()} | {"gltf-scene": gltf_scene}


def case(browser: dict, name: str) -> tuple:
    """The page file, CSV frames, CSV axes and browser result of case ``name`` (or skip, its reason)."""
    if isinstance(browser[name], str):
        pytest.skip(browser[name])
    return browser[name]


def tamper(page: Path, out: Path) -> Path:
    """``page`` with frame TAMPERED[0]'s centre moved by 1e-6 of the extent along x and frame
    TAMPERED[1]'s orientation turned by 1e-6 rad (about its quaternion's own x axis)."""
    text = page.read_text()
    data = page_data(page)
    moved, turned = TAMPERED
    data["positions"][3 * moved] += 1e-6 * data["extent"]
    x, y, z, w = data["quaternions"][4 * turned:4 * turned + 4]
    h = 0.5e-6  # q * (sin h, 0, 0, cos h)
    data["quaternions"][4 * turned:4 * turned + 4] = [x * np.cos(h) + w * np.sin(h), y * np.cos(h) + z * np.sin(h),
                                                      z * np.cos(h) - y * np.sin(h), w * np.cos(h) - x * np.sin(h)]
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    start = text.index('id="camlie-data">') + len('id="camlie-data">')
    out.write_text(text[:start] + payload + text[text.index("</script>", start):])
    return out


def errors_against(result: dict, frames: dict, axes: str | None, times: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Per sought time: the page camera's centre error relative to the path's extent and its angle
    from the CSV's camera (turned into OpenGL camera axes here), and that extent."""
    index = np.arange(len(frames["times"])) if times is None else times
    positions = frames["positions"][index]
    rotations = rotation_matrices(frames["quaternions"][index])
    if axes == "opencv":
        rotations = rotations @ OPENCV_TO_OPENGL
    poses = result["poses"]
    assert [p["time"] for p in poses] == frames["times"][index].tolist()
    extent = float(np.max(frames["positions"].max(axis=0) - frames["positions"].min(axis=0)))
    page_positions = np.array([p["position"] for p in poses])
    page_rotations = rotation_matrices(np.array([p["quaternion"] for p in poses]))
    return np.linalg.norm(page_positions - positions, axis=1) / extent, angles_between(page_rotations, rotations), extent


BROWSER = pytest.mark.xdist_group("browser")
"""The browser tests share one Chromium (the module's fixture): one pytest-xdist worker runs them all
(with ``--dist loadgroup``)."""


@BROWSER
@pytest.mark.parametrize("name", list(CASES))
def test_the_page_loads_clean_and_draws(browser, name):
    """No console error, no request but three.js's CDN files (served from node_modules), and the
    default view is not blank: a good share of the picture differs from the page's background."""
    from PIL import Image

    page, frames, axes, result = case(browser, name)
    assert result["errors"] == []
    assert all("GL Driver Message" in w for w in result["warnings"]), result["warnings"]  # SwiftShader's readback notes
    assert result["blocked"] == []
    assert "build/three.module.js" in result["served"] and "examples/jsm/controls/OrbitControls.js" in result["served"]
    picture = np.asarray(Image.open(ARTIFACTS / f"view-{name}.png").convert("RGB"), dtype=int)
    background = np.array([int(result["background"][i:i + 2], 16) for i in (1, 3, 5)])
    drawn = np.abs(picture[120:540] - background).max(axis=2) > 24  # below the text, above the timeline
    assert drawn.mean() > 0.01, f"{name}: only {drawn.mean():.2%} of the view is drawn"


@BROWSER
def test_looking_through_the_camera_shows_another_view(browser):
    """The look-through button's view (at the first frame, into the room's points) is drawn, and is
    not the overview: more than a tenth of its pixels differ from the default view's by a clear step."""
    from PIL import Image

    _, _, _, result = case(browser, "flythrough")
    overview, through = (np.asarray(Image.open(ARTIFACTS / name).convert("RGB"), dtype=int)
                         for name in ("view-flythrough.png", "view-flythrough-through.png"))
    background = np.array([int(result["background"][i:i + 2], 16) for i in (1, 3, 5)])
    drawn = np.abs(through[120:540] - background).max(axis=2) > 24
    assert drawn.mean() > 0.01, f"only {drawn.mean():.2%} of the look-through view is drawn"
    differs = np.abs(through[120:540] - overview[120:540]).max(axis=2) > 24
    assert differs.mean() > 0.1, f"the look-through view differs from the overview on only {differs.mean():.2%}"


@BROWSER
@pytest.mark.parametrize("name", ["orbit", "flythrough", "zup-gltf", "colmap"])
def test_seeking_puts_the_camera_on_camlies_path(browser, name):
    page, frames, axes, result = case(browser, name)
    data = result["data"]
    assert data["frames"] == len(frames["times"]) == data["embedded"] and not data["decimated"]
    position, angle, _ = errors_against(result, frames, axes)
    assert position.max() <= EXACT, f"{name}: centres off by {position.max():.3g} of the extent"
    assert angle.max() <= EXACT, f"{name}: orientations off by {angle.max():.3g} rad"
    fov = np.array([p["fov"] for p in result["poses"]])
    assert np.array_equal(fov, frames["fov"]) if "fov" in frames else np.all(fov == 50.0)


@BROWSER
def test_a_long_path_is_decimated_within_what_the_page_states(browser):
    page, frames, axes, result = case(browser, "decimated")
    data = result["data"]
    assert data["decimated"] and data["frames"] == 20001
    assert view.MAX_EMBEDDED <= data["embedded"] <= view.MAX_EMBEDDED + 8  # and the keys' times
    index = np.arange(0, len(frames["times"]), 20)
    position, angle, extent = errors_against(result, frames, axes, index)
    stated = data["between"]
    assert stated["position"] <= DECIMATED * extent and stated["angle"] <= DECIMATED
    assert position.max() * extent <= (1 + NEXT_ORDER) * stated["position"]
    assert angle.max() <= (1 + NEXT_ORDER) * stated["angle"] + EXACT
    embedded = np.isin(frames["times"][index], page_data(page)["times"])
    assert embedded.sum() > 100 and position[embedded].max() <= EXACT  # the embedded frames are exact
    assert position[~embedded].max() > EXACT  # and the others are interpolated: the check sees them
    assert page.stat().st_size < 2_000_000


@BROWSER
def test_the_comparison_fails_on_a_tampered_page(browser):
    """A nudge of 1e-6 (of the extent, or radians) to one embedded frame fails the comparison there
    and nowhere else."""
    page, frames, axes, result = case(browser, "tampered")
    assert result["errors"] == []
    position, angle, _ = errors_against(result, frames, axes)
    moved, turned = TAMPERED
    assert np.flatnonzero(position > EXACT).tolist() == [moved]
    assert np.flatnonzero(angle > EXACT).tolist() == [turned]
    assert position[moved] == pytest.approx(1e-6, rel=1e-6) and angle[turned] == pytest.approx(1e-6, rel=1e-6)


@BROWSER
def test_the_scenes_are_shown(browser):
    _, _, _, result = case(browser, "flythrough")
    assert result["scene"] == {"kind": "points", "name": "room.ply", "count": 8000}
    _, _, _, result = case(browser, "zup-gltf")
    document = json.loads(browser["gltf-scene"].read_text())  # three.js makes a mesh of every primitive of every node's mesh
    meshes = sum(len(document["meshes"][node["mesh"]]["primitives"]) for node in document["nodes"] if "mesh" in node)
    # glTF's +Y up is the keys' +Z (--world-up z), and its +Z the keys' -Y: x, y, z -> x, -z, y
    assert result["scene"] == {"kind": "gltf", "name": browser["gltf-scene"].name, "meshes": meshes,
                               "y": [0, 0, 1], "z": [0, -1, 0]}
    _, _, _, result = case(browser, "colmap")
    file = realworld_file("colmap/scene2mesh/points3D.txt")
    count = sum(1 for line in file.read_text().splitlines() if line.strip() and not line.startswith("#"))
    assert result["scene"] == {"kind": "points", "name": "points3D.txt", "count": count}


# --- the page's data, without a browser ---------------------------------------------------------

def test_the_page_loads_the_tests_three_from_its_cdn(cli, tmp_path):
    """The import map names the three.js that tests/js installs, at a pinned CDN URL; the page
    holds no copy of three.js."""
    pinned = json.loads((JS / "package.json").read_text())["dependencies"]["three"]
    assert view.THREE_VERSION == pinned
    out = tmp_path / "orbit.html"
    assert cli("view", str(ROOT / "examples/orbit.yaml"), "-o", str(out)).exit_code == 0
    text = out.read_text()
    imports = json.loads(re.search(r'<script type="importmap">(.*?)</script>', text, re.S).group(1))["imports"]
    assert imports == {"three": f"https://cdn.jsdelivr.net/npm/three@{pinned}/build/three.module.js",
                       "three/addons/": f"https://cdn.jsdelivr.net/npm/three@{pinned}/examples/jsm/"}
    assert "REVISION" not in text and len(text) < 200_000


def test_a_colmap_models_points_are_pycolmaps(tmp_path):
    """The points of a real COLMAP model, embedded as float32 offsets from the page's origin, are
    pycolmap's, to float32 rounding of the offsets; colours likewise, exactly."""
    pycolmap = pytest.importorskip("pycolmap")
    model = realworld_file("colmap/scene2mesh/points3D.txt").parent
    import camlie

    keys = camlie.read_keyframes(model / "images.txt", every=10)
    page = view.write_page(keys, tmp_path / "p.html", 50, scene=model / "points3D.txt")
    shown = page.data["scene"]
    reconstruction = pycolmap.Reconstruction(str(model))
    points = reconstruction.points3D
    ids = [int(line.split()[0]) for line in (model / "points3D.txt").read_text().splitlines() if line.strip() and line[0] != "#"]
    xyz = np.array([points[i].xyz for i in ids])
    rgb = np.array([points[i].color for i in ids])
    got = np.frombuffer(base64.b64decode(shown["positions"]), "<f4").reshape(-1, 3) + np.array(page.data["origin"])
    assert shown["count"] == len(ids) == len(got)
    assert np.abs(got - xyz).max() <= 2 * np.spacing(np.float32(np.abs(xyz - page.data["origin"]).max()))
    assert np.array_equal(np.frombuffer(base64.b64decode(shown["colors"]), np.uint8).reshape(-1, 3), rgb)


def test_a_binary_colmap_models_points_are_pycolmaps(tmp_path):
    """points3D.bin, as pycolmap writes the real model: the same points and colours as pycolmap reads."""
    pycolmap = pytest.importorskip("pycolmap")
    reconstruction = pycolmap.Reconstruction(str(realworld_file("colmap/scene2mesh/points3D.txt").parent))
    reconstruction.write_binary(str(tmp_path))
    scene = view_scene.read_scene(tmp_path / "points3D.bin")
    back = pycolmap.Reconstruction(str(tmp_path)).points3D
    ids = sorted(back)  # the file's order: pycolmap writes them by id
    assert scene["count"] == len(ids) > 1000
    assert np.array_equal(scene["world"], np.array([back[i].xyz for i in ids]))
    assert np.array_equal(np.frombuffer(base64.b64decode(scene["colors"]), np.uint8).reshape(-1, 3),
                          np.array([back[i].color for i in ids]))


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_ply_point_clouds(tmp_path, fmt):
    points, colors = room_points()
    scene = view_scene.read_scene(ply(tmp_path / "cloud.ply", points, colors, fmt))
    assert scene["kind"] == "points" and scene["count"] == len(points)
    assert np.array_equal(scene["world"], points.astype(float))
    assert np.array_equal(np.frombuffer(base64.b64decode(scene["colors"]), np.uint8).reshape(-1, 3), colors)


def test_a_gaussian_splat_plys_colours(tmp_path):
    """A splat's colour is its zeroth spherical-harmonic band: 0.5 + 0.2820948 f_dc, in 0-255."""
    f_dc = np.array([[0.0, 1.0, -1.0], [-3.0, 3.0, 0.5]], "<f4")
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
              "property float z\nproperty float f_dc_0\nproperty float f_dc_1\nproperty float f_dc_2\n"
              "property float opacity\nend_header\n")
    body = np.concatenate([np.ones((2, 3), "<f4"), f_dc, np.zeros((2, 1), "<f4")], axis=1).tobytes()
    (tmp_path / "splat.ply").write_bytes(header.encode() + body)
    scene = view_scene.read_scene(tmp_path / "splat.ply")
    colors = np.frombuffer(base64.b64decode(scene["colors"]), np.uint8).reshape(-1, 3)
    expected = np.clip(np.round((0.5 + 0.28209479177387814 * f_dc.astype(float)) * 255), 0, 255)
    assert np.array_equal(colors, expected) and colors.tolist() == [[128, 199, 56], [0, 255, 163]]


def test_a_large_cloud_is_thinned_with_a_note(tmp_path, monkeypatch):
    monkeypatch.setattr(view_scene, "MAX_POINTS", 1000)
    points, colors = room_points()
    with pytest.warns(view_scene.CamlieNotice, match=r"8,000 points; the page shows every 8th \(1,000\)"):
        scene = view_scene.read_scene(ply(tmp_path / "cloud.ply", points, colors))
    assert scene["count"] == 1000 and np.array_equal(scene["world"], points[::8].astype(float))


@pytest.mark.parametrize("case, message", [
    ("png", "camlie view writes an HTML page: give -o NAME.html, not '{out}'"),
    ("missing", "scene '{dir}/nowhere.glb': no such file"),
    ("large", "scene '{dir}/cloud.ply': is 100,000 bytes, over the 50,000-byte limit of a file a page embeds; pass --max-bytes"),
    ("kind", "scene '{dir}/cloud.xyz': cannot tell what kind of scene this is from its name; give .glb, .gltf, .ply"),
    ("no-vertex", "scene '{dir}/cloud.ply': has no 'vertex' element: not a point cloud"),
    ("short", "scene '{dir}/cloud.ply': is cut short: 5 vertices of 12 bytes"),
    ("points3D", "scene '{dir}/points3D.txt': is not a COLMAP points3D.txt"),
    ("points3D-bin", "scene '{dir}/points3D.bin': is cut short: point 0 of 5 starts at byte 8 of 8"),
])
def test_bad_scenes_and_outputs_are_refused(cli, sh, tmp_path, case, message):
    """Exit 2, one message naming the file and what is wrong, no traceback, no page written (in a
    real process for one case)."""
    out = tmp_path / ("page.png" if case == "png" else "page.html")
    cloud = tmp_path / ("cloud.xyz" if case == "kind" else "cloud.ply")
    scene = {"missing": tmp_path / "nowhere.glb", "points3D": tmp_path / "points3D.txt",
             "points3D-bin": tmp_path / "points3D.bin"}.get(case, cloud)
    if case == "large":
        cloud.write_bytes(b"x" * 100_000)
    elif case == "no-vertex":
        cloud.write_bytes(b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n")
    elif case == "short":
        cloud.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                          b"property float z\nend_header\n" + struct.pack("<3f", 1, 2, 3))
    elif case == "points3D":
        scene.write_text("1 2 3\n")
    elif case == "points3D-bin":
        scene.write_bytes(struct.pack("<Q", 5))
    else:
        cloud.write_text("1 2 3\n")
    args = ["view", str(ROOT / "examples/orbit.yaml"), "-o", str(out)]
    if case != "png":
        args += ["--scene", str(scene)]
    if case == "large":
        args += ["--max-bytes", "50000"]
    run = (sh if case == "large" else cli)(*args)
    assert run.exit_code == 2, run.stderr
    assert message.format(dir=tmp_path, out=out) in run.stderr
    assert "Traceback" not in run.stderr and not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []



def test_open_shows_the_written_page_in_the_browser(cli, tmp_path, monkeypatch):
    """``--open`` hands the page's file URI to the web browser once it is written; ``--world-up``
    without a glTF scene is ignored with a warning."""
    import webbrowser

    opened = []
    monkeypatch.setattr(webbrowser, "open", lambda url: opened.append((url, (tmp_path / "p.html").is_file())))
    run = cli("view", str(ROOT / "examples/dolly_pan.yaml"), "-o", str(tmp_path / "p.html"), "--open", "--world-up", "z")
    assert run.exit_code == 0, run.stderr
    assert opened == [((tmp_path / "p.html").resolve().as_uri(), True)]
    assert "warning: --world-up turns a glTF --scene into the keys' world; ignored here" in run.stderr


def test_without_chromium_the_browser_tests_skip_except_in_ci(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CAMLIE_CHROMIUM", raising=False)
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="Chromium is not installed"):
        chromium()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match=r"Chromium is not installed .* \(CI must run them\)"):
        chromium()


def test_a_cut_is_not_crossed_by_the_pages_path_or_camera(tmp_path):
    """examples/shots.yaml steps to another shot at 9 s: the page's data names the first frame after
    the cut (``cuts``), the error it states between frames counts the camera held before the cut (far
    below the 4 m jump; lerping across it would be half of it), and its script skips the cut in the
    path and the seek. (The browser cases do not open this page: the script is checked as text.)"""
    from camlie.keyframes import Keyframes
    from camlie.readers import read_keyframes

    keys: Keyframes = read_keyframes(str(ROOT / "examples" / "shots.yaml"))
    out = tmp_path / "shots.html"
    page = view.write_page(keys, out, fps=4, method="quaternion")
    data = page.data
    cut = data["times"].index(9.0)
    assert data["cuts"] == [cut]
    assert data["between"]["position"] < 0.05 * data["extent"], data["between"]
    text = out.read_text()
    assert "cuts.has(lo + 1)" in text and "!cuts.has(i + 1)" in text
