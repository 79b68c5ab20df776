"""The path options (timing, speed, shape, orientation) are one definition shared by interp,
compare and plot, and each reaches interpolate() from every one of them."""

from __future__ import annotations

import inspect

import json
import sys

import numpy as np
import pytest
import typer.main

import camlie.compare  # noqa: F401  (the module, for monkeypatching)
from camlie import cli as cli_module
from camlie.compare import Comparison
from camlie.readers import read_keyframes
from camlie.spline import CameraSpline, interpolate
from tests.conftest import EXAMPLES

ORBIT = EXAMPLES / "orbit.yaml"
FLAGS = ["--timing", "chord", "--speed", "constant", "--ease", "smooth", "--tension", "0.3", "--continuity", "0.1",
         "--bias", "-0.2", "--loop", "--loop-seconds", "3", "--orient", "target", "--length-scale", "2.5"]
KEYWORDS = dict(timing="chord", speed="constant", ease="smooth", tension=0.3, continuity=0.1, bias=-0.2, loop=True,
                loop_seconds=3.0, orient="target", length_scale=2.5)
"""The same options, as the library names them."""
NO_ORIENTATION = "keyframes:\n  - {position: [0, 0, 0]}\n  - {position: [1, 0, -1]}\n  - {position: [2, 0, 0]}\n  - {position: [3, 0.5, -1]}\n"


def command_params(name: str) -> dict:
    command = typer.main.get_command(cli_module.app).commands[name]
    return {p.name: p for p in command.params}


def test_one_definition_of_the_path_options():
    interp, compare, plot = (command_params(n) for n in ("interp", "compare", "plot"))
    for name in cli_module.PATH_OPTIONS:
        a, b, c = interp[name], compare[name], plot[name]
        for other in (b, c):
            assert (other.opts, other.default, other.help, repr(other.type)) == (a.opts, a.default, a.help, repr(a.type)), name
    assert set(cli_module.PATH_OPTIONS) <= set(inspect.signature(CameraSpline).parameters)  # the library's own names


def test_plot_takes_interps_path_options(cli, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    drawn = []
    monkeypatch.setattr("camlie.plot.plot_paths", lambda paths, output, **kw: drawn.extend(paths))
    result = cli("plot", str(ORBIT), "-o", str(tmp_path / "p.png"), "-m", "lie,quaternion", "-c", "catmull-rom", *FLAGS)
    assert result.exit_code == 0, result.stderr
    keys = read_keyframes(ORBIT, "keys")
    assert len(drawn) == 2
    for path, method in zip(drawn, ("lie", "quaternion")):
        expected = interpolate(keys, 241, method=method, **KEYWORDS)
        np.testing.assert_array_equal(path.poses, expected.poses)
        np.testing.assert_array_equal(path.times, expected.times)
    # the same options give interp's path
    out = tmp_path / "p.npy"
    assert cli("interp", str(ORBIT), "-n", "241", "-o", str(out), *FLAGS).exit_code == 0
    np.testing.assert_array_equal(np.load(out), drawn[0].poses)


def test_plot_draws_keys_without_orientations_along_the_path(cli, write_keys, tmp_path):
    """plot said to use --orient path, which it did not have."""
    pytest.importorskip("matplotlib")
    keys = write_keys(NO_ORIENTATION)
    refused = cli("plot", str(keys), "-o", str(tmp_path / "a.png"))
    assert refused.exit_code == 2 and "--orient path" in refused.stderr
    out = tmp_path / "b.png"
    result = cli("plot", str(keys), "-o", str(out), "--orient", "path", "-c", "c2,piecewise", "--duration", "6")
    assert result.exit_code == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_takes_interps_path_options(cli, monkeypatch):
    seen = {}

    def fake(keys, frames, **options):
        seen.update(options, frames=frames)
        return Comparison({}, frames, 1.0)

    monkeypatch.setattr(sys.modules["camlie.compare"], "compare", fake)  # camlie.compare is also the function
    assert cli("compare", str(ORBIT), "-n", "50", "--json", *FLAGS, "--duration", "1").exit_code == 0
    assert seen == dict(KEYWORDS, frames=50, duration=1.0, ends="natural")


def test_compare_orient_path_runs(cli, write_keys):
    result = cli("compare", str(write_keys(NO_ORIENTATION)), "-n", "60", "--json", "--orient", "path", "--ends", "chord")
    assert result.exit_code == 0, result.stderr
    numbers = json.loads(result.stdout)
    assert numbers["lie c2"]["orthonormality_error"] < 1e-12


@pytest.mark.parametrize("command", ["interp", "plot"])
def test_an_option_no_curve_uses_is_ignored_with_a_warning(cli, tmp_path, command):
    if command == "plot":
        pytest.importorskip("matplotlib")
    result = cli(command, str(ORBIT), "-o", str(tmp_path / ("p.png" if command == "plot" else "p.csv")), "-c", "c2,piecewise"
                 if command == "plot" else "c2", "--tension", "0.5", "--loop-seconds", "2", "--no-loop")
    assert result.exit_code == 0, result.stderr
    assert "--tension, --continuity and --bias shape --curve catmull-rom; ignored here" in result.stderr
    assert "--loop-seconds shapes a --loop; ignored here" in result.stderr


@pytest.mark.parametrize("option", ["--length-scale", "--duration", "--loop-seconds", "--fps"])
def test_numeric_ranges_are_the_ones_help_shows(cli, option):
    """--length-scale showed x>=0 but refused 0: the help says x>0, and 0 is a usage error there."""
    name = option.lstrip("-").replace("-", "_")
    assert repr(command_params("interp")[name].type) == "<FloatRange x>0.0>"  # what --help prints
    result = cli("interp", str(ORBIT), option, "0")
    assert result.exit_code == 2 and "not in the range x>0" in result.stderr


def test_frames_range_matches_the_library():
    from camlie import timing

    assert cli_module.MAX_FRAMES == timing.MAX_FRAMES
    assert repr(command_params("interp")["frames"].type) == f"<IntRange 2<=x<={timing.MAX_FRAMES}>"


def test_metrics_help_names_its_argument(cli):
    text = cli("metrics", "--help").stdout
    assert "PATH" in text and "KEYS" not in text
