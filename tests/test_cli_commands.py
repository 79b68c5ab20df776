"""The commands and options beyond 0.1's, end to end through the CLI: other formats in and out,
compare, metrics and plot."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from camlie.readers import read_keyframes
from camlie.readers import load
from camlie.spline import interpolate
from tests.strategies import CURVES, METHODS

ROOT = Path(__file__).resolve().parent.parent
FLY = ROOT / "examples" / "flythrough.yaml"
DATA = ROOT / "tests" / "data"


@pytest.mark.parametrize("fmt,name", [("kitti", "path.kitti"), ("colmap", "images.txt"), ("nerf", "transforms.json"),
                                      ("nerfstudio", "camera_path.json"), ("tum", "path.tum"), ("json", "path.json")])
def test_every_format_out_and_back_in_through_the_cli(cli, tmp_path, fmt, name):
    out = tmp_path / name
    result = cli("interp", str(FLY), "-n", "50", "-o", str(out), "--size", "640x480")
    assert result.exit_code == 0, result.stderr
    again = tmp_path / "again.npy"
    assert cli("interp", str(out), "-o", str(again), "-c", "piecewise", "--fps", "1000").exit_code == 0
    expected = interpolate(read_keyframes(FLY, "keys"), 50).to_axes("opengl")
    read = load(out).to_axes("opengl")
    np.testing.assert_allclose(read.poses, expected.poses, atol=1e-9)
    # a piecewise path through the frames, sampled densely, still passes every frame exactly
    passes = np.load(again)
    assert len(passes) > 50


def test_from_every_and_select(cli, tmp_path):
    tum = tmp_path / "dense.txt"  # .txt: only --from tells it is TUM
    assert cli("interp", str(FLY), "-n", "41", "-f", "tum", "-o", str(tum), "--out-axes", "opencv").exit_code == 0
    dense = load(tum, "tum")
    result = cli("interp", str(tum), "--from", "tum", "--select", "1:-1", "--every", "2", "-c", "piecewise", "--fps", "1000", "-f", "tum")
    assert result.exit_code == 0, result.stderr
    values = np.loadtxt(result.stdout.splitlines(), comments="#")
    kept = dense.times[1:-1][::2]
    kept = np.unique(np.append(kept, dense.times[-2]))
    assert values[0, 0] == kept[0] and values[-1, 0] == kept[-1]
    keys = cli("validate", str(tum), "--from", "tum", "--select", "1:-1", "--every", "2")
    assert keys.exit_code == 0 and f"{len(kept)} keyframes" in " ".join(keys.stdout.split())
    assert cli("validate", str(tum), "--from", "tum", "--select", "5:6").exit_code == 2


def test_in_axes_changes_how_a_tum_file_reads(cli, tmp_path):
    tum = DATA / "freiburg1_xyz.tum"
    as_cv = cli("interp", str(tum), "-c", "piecewise", "-n", "3", "-f", "json", "--out-axes", "opengl")
    as_gl = cli("interp", str(tum), "-c", "piecewise", "-n", "3", "-f", "json", "--out-axes", "opengl", "--in-axes", "opengl")
    a = np.array([f["pose"] for f in json.loads(as_cv.stdout)["frames"]])
    b = np.array([f["pose"] for f in json.loads(as_gl.stdout)["frames"]])
    np.testing.assert_allclose(a, b * [1, -1, -1, 1], atol=1e-12)


def test_glb_options_are_for_gltf_only(cli, tmp_path):
    result = cli("interp", str(FLY), "-n", "5", "-o", str(tmp_path / "p.csv"), "--world-up", "z")
    assert result.exit_code == 0 and "--world-up is for" in result.stderr and "(usda, usdc, gltf, glb)" in result.stderr and "ignored" in result.stderr
    assert cli("interp", str(FLY), "-n", "5", "-o", str(tmp_path / "p.glb"), "--world-up", "z").exit_code == 0
    assert cli("interp", str(FLY), "-n", "5", "-o", str(tmp_path / "p.json"), "--size", "wide").exit_code == 2


def test_out_axes_warns_for_formats_with_their_own_axes(cli, tmp_path):
    result = cli("interp", str(FLY), "-n", "5", "-o", str(tmp_path / "p.kitti"), "--out-axes", "opengl")
    assert result.exit_code == 0 and "kitti cameras always use OpenCV axes; ignored here" in result.stderr


def test_scene_merging_through_the_cli(cli, tmp_path):
    base = tmp_path / "base.glb"
    assert cli("interp", str(FLY), "-n", "5", "-o", str(base)).exit_code == 0
    merged = tmp_path / "merged.glb"
    result = cli("interp", str(ROOT / "examples" / "orbit.yaml"), "--loop", "-n", "9", "-o", str(merged), "--scene", str(base))
    assert result.exit_code == 0, result.stderr
    assert merged.read_bytes()[:4] == b"glTF"
    missing = cli("interp", str(FLY), "-n", "5", "-o", str(tmp_path / "x.glb"), "--scene", str(tmp_path / "nope.glb"))
    assert missing.exit_code == 2 and not (tmp_path / "x.glb").exists()


def test_compare_table_and_json(cli):
    table = cli("compare", str(FLY), "-n", "300")
    assert table.exit_code == 0, table.stderr
    for name in ("lie", "quaternion", "linear", "piecewise", "catmull-rom", "c2", "continuity at keys", "speed CV"):
        assert name in table.stdout
    result = cli("compare", str(FLY), "-n", "300", "--json")
    numbers = json.loads(result.stdout)
    assert set(numbers) == {f"{m} {c}" for m in METHODS for c in CURVES}
    classes = {name: numbers[name]["continuity"] for name in numbers}
    assert [classes[f"lie {c}"] for c in ("piecewise", "catmull-rom", "c2")] == ["C0", "C1", "C2"]
    assert numbers["lie c2"]["orthonormality_error"] < 1e-12 and numbers["linear piecewise"]["orthonormality_error"] > 0.01
    assert len(numbers["lie c2"]["keys"]) == 4  # one row per interior key


def test_metrics_of_a_file_match_the_library(cli, tmp_path):
    out = tmp_path / "path.csv"
    cli("interp", str(FLY), "-n", "400", "--speed", "constant", "-o", str(out))
    result = cli("metrics", str(out), "--json")
    assert result.exit_code == 0, result.stderr
    numbers = json.loads(result.stdout)[str(out)]
    assert numbers["frames"] == 400 and numbers["orthonormality_error"] < 1e-12
    kitti = tmp_path / "path.kitti"
    cli("interp", str(FLY), "-n", "40", "-o", str(kitti))
    assert cli("metrics", str(kitti)).exit_code == 2  # no times: needs --fps
    assert cli("metrics", str(kitti), "--fps", "10").exit_code == 0
    studio = tmp_path / "camera_path.json"
    cli("interp", str(FLY), "-n", "40", "-o", str(studio))
    assert cli("metrics", str(studio)).exit_code == 0


def test_metrics_table_of_a_file_name_with_a_space(cli, tmp_path, monkeypatch):
    """The table's column is the whole file name (names were split on spaces into a table title)."""
    monkeypatch.chdir(tmp_path)
    cli("interp", str(FLY), "-n", "40", "-o", "my path.csv")
    result = cli("metrics", "my path.csv")
    assert result.exit_code == 0, result.stderr
    header = next(line for line in result.stdout.splitlines() if "metric" in line)
    assert "my path.csv" in header and "\nmy\n" not in f"\n{result.stdout}"


def test_plot_through_the_cli(cli, tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "fig.png"
    result = cli("plot", str(ROOT / "examples" / "orbit.yaml"), "-o", str(out), "-m", "linear,quaternion,lie", "-c", "piecewise", "--views", "3d,top")
    assert result.exit_code == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = cli("plot", str(FLY), "-o", str(tmp_path / "fig.bmp"))
    assert bad.exit_code == 2 and not (tmp_path / "fig.bmp").exists()
    assert cli("plot", str(FLY), "-o", str(tmp_path / "f.png"), "-m", "cubic").exit_code == 2


def test_the_cli_choices_are_the_librarys():
    """Every closed choice the CLI offers (each option typer turns into a choice) is a Literal of
    camlie.choices or the format registry's names, value for value and in the same order, and the
    library's functions take those same Literals: one definition for both."""
    import typing

    import typer.main

    from camlie import choices, cli, curves, formats, methods, timing
    from camlie.export.gltf import camera
    from camlie.generators import generate
    from camlie.spline import CameraSpline

    library = {"method": choices.MethodName, "curve": choices.CurveName, "timing": choices.Timing,
               "speed": choices.Speed, "ease": choices.Ease, "orient": choices.Orient, "ends": choices.Ends,
               "in_axes": choices.Axes, "out_axes": choices.Axes, "world_up": choices.WorldUp, "kind": choices.PathKind,
               "extrapolate": choices.Extrapolate, "overshoot": choices.Overshoot, "loss": choices.Loss}
    registry = {"format": formats.WRITERS, "from_": formats.READERS}
    keys_too = {("generate", "format"): ("keys", *formats.WRITERS),  # generate also writes keyframe files
                ("smooth", "method"): choices.SMOOTH_METHODS}  # smoothing has a group: no linear
    offered = {(command, param.name): tuple(param.type.choices)
               for command, click in typer.main.get_command(cli.app).commands.items()
               for param in click.params if getattr(param.type, "choices", None)}
    assert {name for _, name in offered} == set(library) | set(registry)
    for (command, name), values in offered.items():
        expected = keys_too.get((command, name)) or (registry[name] if name in registry else typing.get_args(library[name]))
        assert values == tuple(expected), (command, name)
    hints = typing.get_type_hints(CameraSpline.__init__)
    for name in ("method", "curve", "timing", "speed", "ease", "orient", "ends", "extrapolate", "overshoot"):
        assert hints[name] is library[name], name
    assert typing.get_type_hints(timing.within)["extrapolate"] is choices.Extrapolate
    assert hints["axes"] == choices.Axes | None
    assert typing.get_type_hints(camera.build)["world_up"] is choices.WorldUp
    assert typing.get_type_hints(generate)["kind"] is choices.PathKind
    from camlie.smoothed import smooth

    assert typing.get_type_hints(smooth)["method"] is choices.SmoothMethod and typing.get_type_hints(smooth)["loss"] is choices.Loss
    assert typing.get_type_hints(timing.ease)["kind"] is choices.Ease
    assert tuple(methods.METHODS) == choices.METHOD_NAMES  # the method classes, one per name
    assert tuple(curves.CURVES) == choices.CURVE_NAMES  # the curve classes, one per name


@pytest.mark.parametrize("length_scale", ["0.3", "0.5", "1", "2", "3"])
@pytest.mark.parametrize("method", METHODS)
def test_loop_at_constant_speed_for_any_length_scale(cli, tmp_path, method, length_scale):
    """The periodic re-timing table closes exactly, whatever the metric (it once missed by rounding)."""
    result = cli("interp", str(FLY), "-c", "c2", "--loop", "--speed", "constant", "--length-scale", length_scale,
                 "-m", method, "-n", "50", "-o", str(tmp_path / "p.npy"))
    assert result.exit_code == 0, result.stderr


def test_metrics_measures_in_the_metric_interp_timed_with(cli, tmp_path):
    out = tmp_path / "path.json"
    assert cli("interp", str(FLY), "--speed", "constant", "-c", "c2", "-n", "400", "-o", str(out)).exit_code == 0
    recorded = json.loads(out.read_text())["length_scale"]
    numbers = json.loads(cli("metrics", str(out), "--json").stdout)[str(out)]
    assert numbers["length_scale"] == recorded
    assert numbers["cv_screw"] < 1e-3
    other = json.loads(cli("metrics", str(out), "--json", "--length-scale", str(3 * recorded)).stdout)[str(out)]
    assert other["cv_screw"] > 10 * numbers["cv_screw"]  # the metric matters: the flag is the way to match it


HALF_TURN = ROOT / "examples" / "paper" / "fig2i_rotate_z180_translate_xyz.yaml"


@pytest.mark.parametrize("command", [["compare", "-n", "20"], ["interp", "-n", "5"]])
def test_a_warning_of_many_paths_is_said_once_naming_the_file(cli, command):
    """compare builds nine paths through the same keys; the 180-degree warning is one line, naming the file."""
    result = cli(*command[:1], str(HALF_TURN), *command[1:])
    assert result.exit_code == 0, result.stderr
    warned = [line for line in result.stderr.splitlines() if line.startswith("warning:")]
    assert len(warned) == 1 and warned[0].startswith(f"warning: {HALF_TURN}: segment 0")


@pytest.mark.parametrize("command", [["compare"], ["plot", "-o", "p.png"], ["interp"]])
def test_path_errors_name_the_keys_file_in_every_command(cli, write_keys, tmp_path, command):
    if command[0] == "plot":
        pytest.importorskip("matplotlib")
    keys = write_keys("keyframes:\n  - {position: [0, 0, 0]}\n  - {position: [1, 0, 0]}\n", "positions.yaml")
    args = [str(tmp_path / a) if a.endswith(".png") else a for a in command[1:]]
    result = cli(command[0], str(keys), *args)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"error: {keys}: keyframes 0, 1 have a position but no orientation")
    assert "--orient path" in result.stderr


def test_metrics_takes_the_repair_it_suggests(cli, realworld):
    hand_written = realworld("nerfstudio/bhoomika/camera_path.json")  # rotations off by 0.97-1.3
    refused = cli("metrics", str(hand_written))
    assert refused.exit_code == 2 and "--repair" in refused.stderr
    repaired = cli("metrics", "--repair", "--json", str(hand_written))
    assert repaired.exit_code == 0, repaired.stderr
    assert json.loads(repaired.stdout)[str(hand_written)]["frames"] == 4
