"""camlie.plot: valid image files, written atomically; the drawn geometry is the path's own."""

from __future__ import annotations

import builtins
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import camlie
from camlie.errors import CamlieWarning, InputError
from camlie.keyframes import Keyframes
from camlie.plot import MISSING, draw_paths, frustum_corners, plot_paths, render_demo

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
METHODS = ("linear", "quaternion", "lie")


def orbit_keys(axes: str = "opengl", up=(0.0, 1.0, 0.0)) -> Keyframes:
    """Four cameras on a circle of radius 5 (plus the first again), each aimed at the origin."""
    angles = np.radians([0.0, 90.0, 180.0, 270.0, 360.0])
    up = np.asarray(up, dtype=float)
    a, b = (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])) if up[1] else (np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]))
    positions = 5.0 * (np.cos(angles)[:, None] * a + np.sin(angles)[:, None] * b) + 1.5 * up
    return Keyframes.from_positions(positions, look_at=[0.0, 0.0, 0.0], axes=axes, up=up, times=[0, 2, 4, 6, 8], fov=[45] * 5)


def paths_for(keys: Keyframes, frames: int = 49, methods=METHODS, curve: str | None = "piecewise"):
    """Paths of ``keys`` by ``methods`` (``curve=None``: camlie's default curve)."""
    options = {} if curve is None else {"curve": curve}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        return [camlie.interpolate(keys, frames, method=m, **options) for m in methods]


@pytest.fixture(scope="module")
def keys() -> Keyframes:
    return orbit_keys()


@pytest.fixture(scope="module")
def three(keys):
    """linear, quaternion, lie side by side (camlie's default curve), in all three views."""
    paths = paths_for(keys, curve=None)
    return paths, draw_paths(paths, keys=keys, views=("3d", "top", "side"))


def lines(plot, col, view, kind):
    return plot.panels[col].artists[view][kind]


# --- files -----------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_each_format_is_written_and_valid(tmp_path, keys, suffix):
    target = tmp_path / f"path{suffix}"
    paths = paths_for(keys, 25, ("lie",))
    plot_paths(paths, target, keys=keys)
    data = target.read_bytes()
    assert len(data) > 1000
    if suffix == ".png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n")
    elif suffix == ".svg":
        root = ET.fromstring(data)
        assert root.tag.endswith("svg")
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
    else:
        assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]  # no temporary file left


def test_the_same_figure_gives_the_same_bytes(tmp_path, keys):
    paths = paths_for(keys, 25, ("lie",))
    for name in ("a.svg", "b.svg", "a.png", "b.png"):
        plot_paths(paths, tmp_path / name, keys=keys)
    assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


@pytest.mark.parametrize("name", ["path.jpg", "path", "path.csv"])
def test_unknown_extension_is_an_input_error_and_writes_nothing(tmp_path, keys, name):
    with pytest.raises(InputError, match="use one of .png, .svg, .pdf"):
        plot_paths(paths_for(keys, 9, ("lie",)), tmp_path / name)
    assert list(tmp_path.iterdir()) == []


def test_format_option_and_stream(tmp_path, keys):
    import io

    stream = io.BytesIO()
    plot_paths(paths_for(keys, 9, ("lie",)), stream, format="svg")
    assert ET.fromstring(stream.getvalue()).tag.endswith("svg")
    with pytest.raises(InputError, match="cannot tell the plot format of a stream"):
        plot_paths(paths_for(keys, 9, ("lie",)), io.BytesIO())
    with pytest.raises(InputError, match="unknown plot format 'gif'"):
        plot_paths(paths_for(keys, 9, ("lie",)), tmp_path / "x.png", format="gif")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_save_leaves_nothing_and_keeps_an_old_file(tmp_path, keys, monkeypatch):
    from matplotlib.figure import Figure

    target = tmp_path / "path.png"
    target.write_bytes(b"old")

    def broken(self, stream, **kwargs):
        stream.write(b"partial")
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(RuntimeError, match="disk on fire"):
        plot_paths(paths_for(keys, 9, ("lie",)), target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.png"]
    assert target.read_bytes() == b"old"


def test_missing_directory_is_an_input_error(tmp_path, keys):
    with pytest.raises(InputError, match="no such directory"):
        plot_paths(paths_for(keys, 9, ("lie",)), tmp_path / "nowhere" / "path.png")


# --- without matplotlib ----------------------------------------------------------------------


def test_without_matplotlib_says_how_to_install_it(tmp_path, keys, monkeypatch):
    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.split(".")[0] in ("matplotlib", "mpl_toolkits"):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    paths = paths_for(keys, 9, ("lie",))
    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    with pytest.raises(InputError) as caught:
        plot_paths(paths, tmp_path / "path.png")
    assert str(caught.value) == "camlie plot needs matplotlib: pip install 'camlie[plot]'" == MISSING
    assert list(tmp_path.iterdir()) == []


def test_matplotlib_is_imported_lazily_and_pyplot_never():
    code = (
        "import sys, camlie.plot as p\n"
        "assert 'matplotlib' not in sys.modules, 'imported on import'\n"
        "import camlie\n"
        "keys = camlie.read_keyframes(sys.argv[1])\n"
        "p.draw_paths([camlie.interpolate(keys, 9)], keys=keys, views='3d,top')\n"
        "assert 'matplotlib' in sys.modules and 'matplotlib.pyplot' not in sys.modules\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code, str(EXAMPLES / "orbit.yaml")], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# --- the geometry is the path's --------------------------------------------------------------


def test_trajectory_is_the_csv_positions(tmp_path, three):
    paths, plot = three
    for col, path in enumerate(paths):
        camlie.write(path, tmp_path / f"{path.method}.csv")
        table = np.loadtxt(tmp_path / f"{path.method}.csv", delimiter=",", skiprows=2)  # the axes line, the header
        xyz = table[:, 2:5]
        (line,) = lines(plot, col, "3d", "trajectory")
        assert np.array_equal(np.column_stack(line.get_data_3d()), xyz)
        assert np.array_equal(plot.panels[col].trajectory, xyz)
        (top,) = lines(plot, col, "top", "trajectory")
        assert np.array_equal(top.get_xdata(), xyz[:, 0]) and np.array_equal(top.get_ydata(), xyz[:, 2])
        (side,) = lines(plot, col, "side", "trajectory")
        assert np.array_equal(side.get_xdata(), xyz[:, 0]) and np.array_equal(side.get_ydata(), xyz[:, 1])


def test_frustum_apexes_are_the_sampled_frames(three):
    paths, plot = three
    for col, path in enumerate(paths):
        panel = plot.panels[col]
        assert np.array_equal(panel.frusta[:, 0], path.positions[panel.frames])
        drawn = lines(plot, col, "3d", "frusta")
        assert len(drawn) == len(panel.frames)
        for line, frustum in zip(drawn, panel.frusta):
            points = np.column_stack(line.get_data_3d())
            assert np.array_equal(points[0], frustum[0])  # the polyline starts at the apex
            assert np.array_equal(points[1:5], frustum[1:])  # then the four far corners


def test_default_frustum_count_and_every(keys):
    path = paths_for(keys, 241, ("lie",))[0]
    plot = draw_paths([path])
    frames = plot.panels[0].frames
    assert 11 <= len(frames) <= 14 and frames[0] == 0 and frames[-1] == 240
    plot = draw_paths([path], frustum_every=60)
    assert plot.panels[0].frames.tolist() == [0, 60, 120, 180, 240]
    assert len(draw_paths([path], frustum_every=0).panels[0].frusta) == 0


@pytest.mark.parametrize("axes", ["opengl", "opencv"])
def test_frusta_point_at_what_the_cameras_look_at(axes):
    keys = orbit_keys(axes)
    path = paths_for(keys, 33, ("lie",))[0]
    assert path.axes == axes
    panel = draw_paths([path], keys=keys, frustum_every=1).panels[0]
    to_target = -panel.frusta[:, 0] / np.linalg.norm(panel.frusta[:, 0], axis=1, keepdims=True)
    assert np.allclose(np.einsum("ij,ij->i", panel.rays, to_target), 1.0, atol=1e-9)
    # The top edge (the camera's up) is above the bottom edge: the cameras are upright.
    top = panel.frusta[:, 1:3].mean(axis=1) @ keys.up
    bottom = panel.frusta[:, 3:5].mean(axis=1) @ keys.up
    assert np.all(top > bottom)


def test_the_same_camera_in_either_axes_draws_the_same_frustum(keys):
    path = paths_for(keys, 17, ("quaternion",))[0]
    frames = np.arange(len(path))
    gl = frustum_corners(path, frames, 1.0)
    cv = frustum_corners(path.to_axes("opencv"), frames, 1.0)
    assert np.allclose(gl, cv, atol=1e-12)
    # and an upside-down camera (a half turn about its view axis) draws its top edge below
    flipped = path.__class__(times=path.times, poses=path.poses * np.array([-1.0, -1.0, 1.0, 1.0]), fov=path.fov, axes="opengl")
    turned = frustum_corners(flipped, frames, 1.0)
    assert np.allclose(turned[:, 1], gl[:, 3]) and np.allclose(turned[:, 3], gl[:, 1])


def test_linear_frusta_come_from_the_raw_matrices(keys):
    path = paths_for(keys, 9, ("linear",))[0]  # frames 0, 2, 4, ... are keys; 1, 3, ... mid-segment
    assert not path.rigid
    frames = np.arange(len(path))
    shrink = frustum_corners(path, frames, 1.0, nonrigid="extrinsic")
    grow = frustum_corners(path, frames, 1.0, nonrigid="pose")
    for corners in (shrink, grow):
        assert np.array_equal(corners[:, 0], path.positions)

    def width(corners):
        return np.linalg.norm(corners[:, 2] - corners[:, 1], axis=1)

    key_width = width(shrink)[0]
    # 90 degrees apart: the lerped orientation is cos(45 deg) times as wide mid-segment, the inverse 1/cos(45 deg)
    assert np.allclose(width(shrink)[1::2], key_width * np.sqrt(0.5), rtol=1e-6)
    assert np.allclose(width(grow)[1::2], key_width / np.sqrt(0.5), rtol=1e-6)
    assert np.allclose(width(shrink)[::2], key_width) and np.allclose(width(grow)[::2], key_width)
    # the inverse is where the camera looks (the target stays centred); the lerped rows are off it
    to_target = -path.positions / np.linalg.norm(path.positions, axis=1, keepdims=True)
    default = draw_paths([path], frustum_every=1).panels[0]
    assert np.allclose(default.frusta, frustum_corners(path, frames, _depth(default)))  # nonrigid='pose' is the default
    assert np.allclose(np.einsum("ij,ij->i", default.rays, to_target), 1.0, atol=1e-9)
    off = draw_paths([path], frustum_every=1, nonrigid="extrinsic").panels[0]
    assert np.degrees(np.arccos(np.einsum("ij,ij->i", off.rays, to_target).min())) > 5.0
    with pytest.raises(InputError, match="nonrigid must be one of"):
        draw_paths([path], nonrigid="nearest")


def _depth(panel) -> float:
    """How deep a panel's frusta are (along the view ray of the first one, a key)."""
    return float(np.linalg.norm(panel.frusta[0, 1:].mean(axis=0) - panel.frusta[0, 0]))


# --- axes and layout -------------------------------------------------------------------------


def test_equal_axis_scales(three):
    _, plot = three
    for panel in plot.panels:
        ax = panel.axes["3d"]
        spans = [np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())]
        assert np.allclose(spans, spans[0]) and spans[0] > 0
        assert np.allclose(ax.get_box_aspect(), ax.get_box_aspect()[0])
        for view in ("top", "side"):
            flat = panel.axes[view]
            assert np.isclose(abs(np.ptp(flat.get_xlim())), abs(np.ptp(flat.get_ylim())))
            assert flat.get_aspect() == 1.0
    assert np.allclose(np.ptp(plot.limits, axis=1), np.ptp(plot.limits[0]))


def test_several_paths_are_columns_with_shared_limits(three, keys):
    paths, plot = three
    assert [p.label for p in plot.panels] == list(METHODS)
    assert len(plot.figure.axes) == 3 * 3
    assert [ax.get_title() for ax in plot.figure.axes[:3]] == list(METHODS)
    for view in ("3d", "top", "side"):
        axes = [panel.axes[view] for panel in plot.panels]
        for ax in axes[1:]:
            assert ax.get_xlim() == axes[0].get_xlim() and ax.get_ylim() == axes[0].get_ylim()
    # everything drawn (trajectories of all three, frusta, keys) lies inside the shared limits
    everything = np.concatenate([p.trajectory for p in plot.panels] + [p.frusta.reshape(-1, 3) for p in plot.panels] + [keys.positions])
    assert np.all(everything >= plot.limits[:, 0]) and np.all(everything <= plot.limits[:, 1])


def test_views_add_2d_rows(keys):
    paths = paths_for(keys, 9, ("lie", "quaternion"))
    only = draw_paths(paths)
    assert [ax.name for ax in only.figure.axes] == ["3d", "3d"]
    plot = draw_paths(paths, keys=keys, views="3d,top,side")
    assert [ax.name for ax in plot.figure.axes] == ["3d", "3d", "rectilinear", "rectilinear", "rectilinear", "rectilinear"]
    top, side = plot.panels[0].axes["top"], plot.panels[0].axes["side"]
    assert (top.get_xlabel(), top.get_ylabel()) == ("x", "z") and top.yaxis_inverted()  # looking down +y
    assert (side.get_xlabel(), side.get_ylabel()) == ("x", "y") and not side.yaxis_inverted()
    flat = draw_paths(paths, views=["top"])
    assert [ax.name for ax in flat.figure.axes] == ["rectilinear", "rectilinear"]
    (key_line,) = plot.panels[0].artists["3d"]["keys"]
    assert np.array_equal(np.column_stack(key_line.get_data_3d()), keys.positions)
    (target,) = plot.panels[0].artists["top"]["targets"]
    assert target.get_xdata().tolist() == [0.0] and target.get_ydata().tolist() == [0.0]


def test_z_up_world():
    keys = orbit_keys(up=(0.0, 0.0, 1.0))
    paths = paths_for(keys, 17, ("lie",))
    plot = draw_paths(paths, keys=keys, views=("3d", "top", "side"))
    assert np.allclose(plot.up, [0, 0, 1])  # from the keys
    top, side = plot.panels[0].axes["top"], plot.panels[0].axes["side"]
    assert (top.get_xlabel(), top.get_ylabel()) == ("x", "y") and not top.yaxis_inverted()
    assert (side.get_xlabel(), side.get_ylabel()) == ("x", "z")
    (line,) = plot.panels[0].artists["3d"]["trajectory"]
    assert np.array_equal(np.column_stack(line.get_data_3d()), paths[0].positions)
    assert np.array_equal(plot.display, np.eye(3))


def test_a_tilted_up_rotates_the_3d_view_only():
    keys = orbit_keys()
    paths = paths_for(keys, 9, ("lie",))
    plot = draw_paths(paths, up=(0.0, -1.0, 0.0))
    assert np.allclose(plot.display @ [0.0, -1.0, 0.0], [0.0, 0.0, 1.0])
    (line,) = plot.panels[0].artists["3d"]["trajectory"]
    assert np.allclose(np.column_stack(line.get_data_3d()), paths[0].positions @ plot.display.T)
    assert np.array_equal(plot.panels[0].trajectory, paths[0].positions)


def test_labels_and_bad_options(keys):
    paths = paths_for(keys, 9, ("lie", "quaternion"))
    assert [p.label for p in draw_paths(paths, labels=["A", "B"]).panels] == ["A", "B"]
    for bad, message in [
        (dict(labels=["A"]), "one label per path"),
        (dict(views="3d,front"), "unknown view 'front'"),
        (dict(views=[]), "at least one view"),
        (dict(views="top,top"), "given twice"),
        (dict(frustum_every=-1), "frustum_every"),
        (dict(frustum_size=0), "frustum_size"),
        (dict(up=(0, 0, 0)), "up must be"),
        (dict(keys=[keys]), "one per path"),
    ]:
        with pytest.raises(InputError, match=message):
            draw_paths(paths, **bad)
    with pytest.raises(InputError, match="one or more camera paths"):
        draw_paths([])


def test_curves_in_default_labels(keys):
    import dataclasses

    lie = paths_for(keys, 9, ("lie",))[0]
    other = dataclasses.replace(lie, curve="c2")
    assert [p.label for p in draw_paths([lie, other]).panels] == ["piecewise", "c2"]
    quat = dataclasses.replace(paths_for(keys, 9, ("quaternion",))[0], curve="c2")
    assert [p.label for p in draw_paths([lie, quat]).panels] == ["lie, piecewise", "quaternion, c2"]


def test_render_demo(tmp_path):
    out = tmp_path / "orbit.png"
    plot = render_demo(out, EXAMPLES / "orbit.yaml", frames=81, frustum_every=5, dpi=50)
    assert out.read_bytes().startswith(b"\x89PNG")
    assert [p.label for p in plot.panels] == ["linear", "quaternion", "lie"]
    assert not plot.panels[0].path.rigid and plot.panels[2].path.rigid
    assert {p.path.curve for p in plot.panels} == {"piecewise"}
    # lie keeps the orbit's radius between keys; quaternion cuts the corners (orbit.yaml's comment)
    radius = [np.linalg.norm(p.trajectory[:, [0, 2]], axis=1) for p in plot.panels]
    assert np.allclose(radius[2], 5.0) and np.isclose(radius[1].min(), 5.0 * np.sqrt(0.5))


# --- other cameras (a capture under a generated path, recorded poses under a smoothed one) ----


def test_other_cameras_are_drawn_where_they_are(keys):
    capture = camlie.read_keyframes(EXAMPLES / "capture" / "transforms.json")
    path = paths_for(keys, 49, ("lie",))[0]
    plot = draw_paths([path], views=("3d", "top"), cameras=capture, cameras_every=5)
    assert np.array_equal(plot.cameras.centres, capture.positions)
    shown = np.r_[np.arange(0, len(capture), 5), len(capture) - 1]
    assert np.array_equal(plot.cameras.frusta[:, 0], capture.positions[np.unique(shown)])
    rays = plot.cameras.frusta[:, 1:].mean(axis=1) - plot.cameras.frusta[:, 0]  # each frustum looks down the camera's -z
    forward = -capture.poses[np.unique(shown), :3, 2]
    assert np.allclose(rays / np.linalg.norm(rays, axis=1, keepdims=True), forward, atol=1e-12)
    dots, *frusta = lines(plot, 0, "3d", "cameras")
    assert np.array_equal(np.column_stack(dots.get_data_3d()), capture.positions) and len(frusta) == len(plot.cameras.frusta)
    dots, *frusta = lines(plot, 0, "top", "cameras")
    assert np.array_equal(dots.get_xdata(), capture.positions[:, 0]) and len(frusta) == len(plot.cameras.frusta)
    assert np.all(plot.limits[:, :1] <= capture.positions.min(axis=0)[:, None])  # the limits hold them
    assert np.all(plot.limits[:, 1:] >= capture.positions.max(axis=0)[:, None])
    assert lines(draw_paths([path]), 0, "3d", "cameras") == []
    with pytest.raises(InputError, match="cameras_every must be a whole number >= 0, not -1"):
        draw_paths([path], cameras=capture, cameras_every=-1)


def test_plot_cameras_from_the_command_line(tmp_path, cli):
    target = tmp_path / "orbit.png"
    run = cli("plot", str(EXAMPLES / "orbit.yaml"), "--cameras", str(EXAMPLES / "capture" / "transforms.json"), "--cameras-every", "0",
              "-o", str(target))
    assert run.exit_code == 0, run.stderr
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_other_cameras_frusta_open_as_their_lens_does(keys):
    """A camera given by its focal length (mm, on its sensor) or horizontal fov is drawn with the
    vertical fov that lens has: a 24 mm lens on 36 x 24 mm at 16:9 is 2 atan(9/16 * 36 / 48)."""
    path = paths_for(keys, 49, ("lie",))[0]
    poses = keys.poses[:3]
    for lens, fov in (({"focal_length": np.full(3, 24.0)}, np.degrees(2 * np.arctan(9 / 16 * 36 / 48))),
                      ({"hfov": np.full(3, 90.0)}, np.degrees(2 * np.arctan(9 / 16)))):
        capture = Keyframes.from_poses(poses, axes=keys.axes, **lens)
        frusta = draw_paths([path], cameras=capture, cameras_every=1).cameras.frusta
        depth = np.linalg.norm(frusta[0, 1:].mean(axis=0) - frusta[0, 0])
        corners = frusta[0, 1:] - frusta[0, 0]
        up = capture.poses[0, :3, 1]
        half_height = np.abs(corners @ up).max()
        assert half_height / depth == pytest.approx(np.tan(np.radians(fov) / 2), rel=1e-12), lens


def test_a_step_legs_cut_is_a_break_in_the_trajectory_not_a_line():
    """examples/shots.yaml steps from key 2 to key 3 at 9 s: the trajectory drawn is the path's
    positions with one NaN row before the first frame at the cut, so no line joins the two shots."""
    keys = camlie.read_keyframes(EXAMPLES / "shots.yaml")
    path = camlie.interpolate(keys, fps=4, method="quaternion")
    plot = draw_paths([path], views=("3d", "top"))
    drawn = plot.panels[0].trajectory
    cut = int(np.flatnonzero(path.times == 9.0)[0])
    assert np.isnan(drawn[cut]).all() and np.isnan(drawn).any(axis=1).sum() == 1
    np.testing.assert_array_equal(np.delete(drawn, cut, axis=0), path.positions)
    assert np.isfinite(plot.limits).all()
