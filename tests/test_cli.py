"""The command line, in process (CliRunner) and as a real subprocess."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

import camlie
from camlie import cli as cli_module
from camlie.readers import read_keyframes

TWO_KEYS = """
keyframes:
  - {time: 0.5, position: [0, 0, 5], look_at: [0, 0, 0], fov: 40}
  - {time: 2.5, position: [5, 0, 0], look_at: [0, 0, 0], fov: 60}
"""


def rows(text: str) -> list[dict[str, str]]:
    """camlie's CSV: the line that records the camera axes, then the table."""
    first, _, table = text.partition("\n")
    assert first.startswith("# camlie ") and ", camera axes " in first, first
    return list(csv.DictReader(io.StringIO(table)))


def test_version(cli, sh):
    assert cli("--version").stdout.strip() == f"camlie {camlie.__version__}"
    assert sh("--version").stdout.strip() == f"camlie {camlie.__version__}"


@pytest.mark.parametrize("command", [[], ["interp"], ["validate"], ["schema"]])
def test_help_on_every_command_has_an_example(cli, command):
    result = cli(*command, "--help")
    assert result.exit_code == 0
    assert "Usage" in result.stdout
    assert "camlie" in result.stdout and ("Example" in result.stdout)


def test_interp_csv_to_stdout_hits_both_keys(cli, write_keys):
    keys_path = write_keys(TWO_KEYS)
    result = cli("interp", str(keys_path), "-n", "9")
    assert result.exit_code == 0, result.stderr
    table = rows(result.stdout)
    assert list(table[0]) == ["frame", "time", "x", "y", "z", "qx", "qy", "qz", "qw", "fov"]
    assert len(table) == 9
    keys = read_keyframes(text=TWO_KEYS, name="keys.yaml", format="keys")
    for row, k in ((table[0], 0), (table[-1], 1)):
        assert [float(row[c]) for c in "xyz"] == pytest.approx(keys.positions[k], abs=1e-12)
    assert float(table[0]["time"]) == 0.5 and float(table[-1]["time"]) == 2.5
    zoom = np.log(np.tan(np.radians(np.linspace([40.0], [60.0], 9)[:, 0]) / 2))  # log tan(fov / 2): linear over the leg
    assert [float(r["fov"]) for r in table] == pytest.approx(np.degrees(2 * np.arctan(np.exp(np.linspace(zoom[0], zoom[-1], 9)))))
    assert result.stderr == ""


def test_interp_fps_grid_ends_on_the_last_key(cli, write_keys):
    result = cli("interp", str(write_keys(TWO_KEYS)), "--fps", "3")
    times = [float(r["time"]) for r in rows(result.stdout)]
    # 0.5 + k/3 up to 2.5: 0.5 ... 2.1667, then the shorter final step to 2.5
    assert times == pytest.approx(list(0.5 + np.arange(6) / 3) + [2.5])
    assert times[-1] == 2.5


def test_default_is_30_fps(cli, write_keys):
    times = [float(r["time"]) for r in rows(cli("interp", str(write_keys(TWO_KEYS))).stdout)]
    assert len(times) == 61 and times[-1] == 2.5


def test_duration_spreads_keys_without_times(cli, write_keys):
    text = "keyframes:\n" + "".join(f"  - {{position: [{i}, 0, 0], quaternion: {{x: 0, y: 0, z: 0, w: 1}}}}\n" for i in range(3))
    result = cli("interp", str(write_keys(text)), "-n", "5", "--duration", "10")
    table = rows(result.stdout)
    assert [float(r["time"]) for r in table] == [0, 2.5, 5, 7.5, 10]
    assert [float(r["x"]) for r in table] == pytest.approx([0, 0.5, 1, 1.5, 2])
    # without --duration key k is at k seconds
    assert [float(r["time"]) for r in rows(cli("interp", str(write_keys(text)), "-n", "3").stdout)] == [0, 1, 2]


def test_duration_with_key_times_is_an_error(cli, write_keys):
    result = cli("interp", str(write_keys(TWO_KEYS)), "--duration", "3")
    assert result.exit_code == 2
    assert "--duration" in result.stderr


def test_frames_and_fps_together_is_an_error(cli, write_keys):
    result = cli("interp", str(write_keys(TWO_KEYS)), "-n", "4", "--fps", "10")
    assert result.exit_code == 2 and "not both" in result.stderr


@pytest.mark.parametrize("suffix,fmt", [(".csv", "csv"), (".json", "json"), (".tum", "tum"), (".npy", "npy"), (".glb", "glb"), (".gltf", "gltf")])
def test_format_from_extension(cli, write_keys, tmp_path, suffix, fmt):
    out = tmp_path / f"path{suffix}"
    assert cli("interp", str(write_keys(TWO_KEYS)), "-n", "4", "-o", str(out)).exit_code == 0
    data = out.read_bytes()
    signatures = {"csv": b"# camlie", "json": b'{"camlie"', "tum": b"# camlie", "npy": b"\x93NUMPY", "glb": b"glTF", "gltf": b'{"asset"'}
    assert data.startswith(signatures[fmt]) or (fmt == "gltf" and b'"asset"' in data[:200])


def test_unknown_extension_needs_a_format(cli, write_keys, tmp_path):
    out = tmp_path / "path.xyz"
    result = cli("interp", str(write_keys(TWO_KEYS)), "-o", str(out))
    assert result.exit_code == 2 and "pass -f with one of" in result.stderr
    assert not out.exists()
    assert cli("interp", str(write_keys(TWO_KEYS)), "-o", str(out), "-f", "tum").exit_code == 0
    assert out.read_text().startswith("# camlie")


def test_keys_from_stdin_yaml_and_json(cli, write_keys):
    from_file = cli("interp", str(write_keys(TWO_KEYS)), "-n", "5").stdout
    assert cli("interp", "-", "-n", "5", input=TWO_KEYS).stdout == from_file
    keys = {"keyframes": [
        {"time": 0.5, "position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 40},
        {"time": 2.5, "position": [5, 0, 0], "look_at": [0, 0, 0], "fov": 60},
    ]}
    assert cli("interp", "-", "-n", "5", input=json.dumps(keys)).stdout == from_file


def test_out_axes_flips_the_camera_frame(cli, write_keys, tmp_path):
    gl, cv = tmp_path / "gl.npy", tmp_path / "cv.npy"
    cli("interp", str(write_keys(TWO_KEYS)), "-n", "6", "-o", str(gl))
    cli("interp", str(write_keys(TWO_KEYS)), "-n", "6", "-o", str(cv), "--out-axes", "opencv")
    a, b = np.load(gl), np.load(cv)
    np.testing.assert_array_equal(b, a * [1, -1, -1, 1])


def test_method_choice_is_checked(cli, write_keys):
    result = cli("interp", str(write_keys(TWO_KEYS)), "-m", "cubic")
    assert result.exit_code == 2
    assert "cubic" in result.stderr


def test_validate_prints_keys_and_segments(cli, write_keys):
    result = cli("validate", str(write_keys(TWO_KEYS)))
    assert result.exit_code == 0, result.stderr
    assert "2 keyframes" in result.stdout and "segments" in result.stdout and "0 -> 1" in result.stdout
    assert "90" in result.stdout  # the segment turns 90 degrees
    assert "valid" in result.stdout


def test_validate_flags_a_half_turn(cli, write_keys):
    text = "keyframes:\n  - {position: [0, 0, 5], look_at: [0, 0, 0]}\n  - {position: [0, 0, -5], look_at: [0, 0, 0]}\n"
    result = cli("validate", str(write_keys(text)))
    assert result.exit_code == 0
    assert "180 deg: tie broken by rule" in result.stdout
    assert "two shortest turns" in result.stderr


def test_validate_bad_file_exits_2(cli, write_keys):
    result = cli("validate", str(write_keys("keyframes:\n  - {position: [0, 0, 5], rotvec: [0, 0, 0], look_at: [1, 1, 1]}\n  - {position: [1, 0, 0], rotvec: [0, 0, 0]}\n")))
    assert result.exit_code == 2
    assert "keyframe 0" in result.stderr and "two orientations" in result.stderr


def test_schema_is_the_json_schema_of_the_models(cli):
    result = cli("schema")
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["title"] == "camlie keyframe file"
    assert schema == camlie.keyfile.schema.KeyframeFile.model_json_schema(by_alias=True)
    keyframe = schema["$defs"]["Keyframe"]
    assert {"extrinsic", "pose", "position", "quaternion", "euler", "rotvec", "rotation", "look_at", "up", "fov", "time", "hold",
            "focal_length", "hfov", "focus_distance", "focus_target", "fstop", "roll", "dolly_zoom", "steady",
            "ease_in", "ease_out", "ease_curve", "interpolation", "overshoot"} == set(keyframe["properties"])
    assert keyframe["additionalProperties"] is False


def test_internal_error_is_exit_1_without_traceback(cli, write_keys, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr("camlie.spline.CameraSpline", broken)  # what interp fits
    result = cli("interp", str(write_keys(TWO_KEYS)))
    assert result.exit_code == 1
    assert "internal error: RuntimeError: boom" in result.stderr and "--debug" in result.stderr
    assert "Traceback" not in result.stderr
    monkeypatch.setitem(cli_module._state, "debug", False)
    with pytest.raises(RuntimeError, match="boom"):
        cli("--debug", "interp", str(write_keys(TWO_KEYS)))
    cli_module._state["debug"] = False


def test_failed_write_leaves_the_old_file(cli, write_keys, tmp_path, monkeypatch):
    out = tmp_path / "path.csv"
    out.write_text("precious\n")

    def failing(path, stream, options):
        stream.write(b"partial")
        raise RuntimeError("disk on fire")

    monkeypatch.setattr("camlie.export.csv.write", failing)
    result = cli("interp", str(write_keys(TWO_KEYS)), "-o", str(out))
    assert result.exit_code == 1
    assert out.read_text() == "precious\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keys.yaml", "path.csv"]


def test_output_into_a_missing_directory(cli, write_keys, tmp_path):
    result = cli("interp", str(write_keys(TWO_KEYS)), "-o", str(tmp_path / "nope" / "path.csv"))
    assert result.exit_code == 2 and "no such directory" in result.stderr


def test_progress_only_on_a_terminal(monkeypatch):
    with cli_module._progress(10**7, "x.csv", "csv") as advance:
        assert advance is None  # stderr is not a terminal under pytest


# --- as a real process, in a shell pipeline ---------------------------------------------------


def test_subprocess_pipeline_keeps_stdout_clean(sh, write_keys):
    text = "keyframes:\n  - {position: [0, 0, 5], look_at: [0, 0, 0]}\n  - {position: [0, 0, -5], look_at: [0, 0, 0]}\n"
    result = sh("interp", "-", "-n", "7", "-m", "quaternion", input=text)
    assert result.exit_code == 0
    assert len(rows(result.stdout)) == 7
    assert "warning:" in result.stderr and "two shortest turns" in result.stderr
    assert "warning" not in result.stdout


def test_subprocess_bad_input_is_exit_2_without_traceback(sh, write_keys, tmp_path):
    out = tmp_path / "out.csv"
    result = sh("interp", str(write_keys("keyframes: [{position: [0, 0, 0], look_at: [0, 0, 1], fvo: 3}, {pose: [1]}]")), "-o", str(out))
    assert result.exit_code == 2
    assert "Traceback" not in result.stderr
    assert "keyframe 0" in result.stderr and "keyframe 1" in result.stderr
    assert not out.exists()


def test_subprocess_usage_error_is_exit_2(sh):
    result = sh("interp")
    assert result.exit_code == 2
    assert "Traceback" not in result.stderr


def test_subprocess_binary_to_stdout_pipe(sh, write_keys, tmp_path):
    result = sh("interp", str(write_keys(TWO_KEYS)), "-n", "3", "-f", "npy")
    assert result.exit_code == 0
    array = np.load(io.BytesIO(result.stdout_bytes))
    assert array.shape == (3, 4, 4)


def test_interp_imports_nothing_heavy(sh, write_keys, tmp_path):
    """Start-up: no scipy, no plotting, and for a plainly valid file not even pydantic's models."""
    import subprocess
    import sys

    code = (
        "import sys; from camlie.cli import app\n"
        f"try:\n    app(['interp', {str(write_keys(TWO_KEYS))!r}, '-n', '400', '-o', {str(tmp_path / 'o.csv')!r}])\n"
        "except SystemExit: pass\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('scipy', 'matplotlib', 'pandas', 'pydantic')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_full_disk_under_an_output_file_is_said_so(cli, write_keys, tmp_path, monkeypatch):
    """ENOSPC while writing -o FILE (a real full disk cannot be made here; /dev/full covers standard
    output in test_cli_process.py): exit 1, said so, no "internal error", no file, no .part left."""
    import errno
    import os

    out = tmp_path / "path.csv"

    def full(path, stream, options):
        stream.write(b"partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr("camlie.export.csv.write", full)
    result = cli("interp", str(write_keys(TWO_KEYS)), "-o", str(out))
    assert result.exit_code == 1
    assert f"error: no space left on device writing {out}; it was not written" in result.stderr
    assert "internal error" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keys.yaml"]
