"""``camlie validate``'s tables: the key times interp uses, printed so that keys can be told apart."""

from __future__ import annotations

import numpy as np
import pytest

from camlie.readers import load
from camlie.spline import interpolate

HOLDS = """
keyframes:
  - {position: [0, 0, 0], look_at: [0, 0, -1], hold: 1}
  - {position: [1, 0, 0], look_at: [1, 0, -1], hold: 2}
  - {position: [2, 0, 0], look_at: [2, 0, -1]}
"""


def key_rows(stdout: str) -> list[list[str]]:
    """The cells of the keys table's rows (those whose first cell is a key number)."""
    rows = [[cell.strip() for cell in line.strip("│").split("│")] for line in stdout.splitlines() if line.startswith("│")]
    return [row for row in rows if row[0].isdigit()]


def header(stdout: str) -> list[str]:
    line = next(line for line in stdout.splitlines() if line.startswith("┃"))
    return [cell.strip() for cell in line.strip("┃").split("┃")]


def test_keys_without_times_show_the_times_interp_passes_them_at(cli, write_keys):
    keys_file = write_keys(HOLDS)
    result = cli("validate", str(keys_file))
    assert result.exit_code == 0, result.stderr
    assert header(result.stdout)[:3] == ["key", "time (s)", "hold (s)"]  # seconds, not "k s"
    shown = [float(row[1]) for row in key_rows(result.stdout)]
    passed = interpolate(load(keys_file), 6).key_times  # when interp's path is at each key
    assert shown == [0, 2, 5] and shown == pytest.approx(passed, abs=1e-12)
    assert "key k at k seconds, holds added" in " ".join(result.stdout.split())
    # and interp's frames at those times are the keys
    frames = np.loadtxt(cli("interp", str(keys_file), "-n", "6").stdout.splitlines(), delimiter=",", comments="#", skiprows=2)
    np.testing.assert_allclose(frames[[0, 2, 5], 2], [0, 1, 2], atol=1e-12)
    segments = [line for line in result.stdout.splitlines() if "->" in line]
    assert [float(line.split("│")[2]) for line in segments] == [1, 1]  # moving time, the holds left out


def test_given_times_with_holds_are_the_file_times(cli, write_keys):
    text = HOLDS.replace("hold: 1}", "hold: 1, time: 0.5}").replace("hold: 2}", "hold: 2, time: 3.25}").replace("-1]}", "-1], time: 6}")
    result = cli("validate", str(write_keys(text)))
    assert result.exit_code == 0, result.stderr
    assert [row[1] for row in key_rows(result.stdout)] == ["0.5", "3.25", "6"]  # absolute: small times read as they are
    segments = [line for line in result.stdout.splitlines() if "->" in line]
    assert [float(line.split("│")[2]) for line in segments] == [1.75, 0.75]


@pytest.mark.parametrize("name,every", [("tum/freiburg1_xyz-groundtruth.txt", "100"), ("tum/fr2_desk_ORB_kf_mono.txt", "1")])
def test_timestamps_are_told_apart(cli, realworld, name, every):
    """A TUM file's keys (1.3e9 s) once all read 1.31187e+09: now times from the first key, whose
    absolute time the title gives in full, and together they give back the file's times."""
    path = realworld(name)
    result = cli("validate", str(path), "--every", every, "--select", "0:400")
    assert result.exit_code == 0, result.stderr
    title = " ".join(result.stdout.split())
    assert "times from the first key's, " in title
    origin = float(title.split("times from the first key's, ")[1].split(" s")[0])
    keys = load(path, every=int(every), select="0:400")
    assert origin == keys.times[0]  # in full
    rows = key_rows(result.stdout)
    assert header(result.stdout)[1] == "time - t0 (s)"
    labels = [row[1] for row in rows]
    assert len(rows) == len(keys) and all(a != b for a, b in zip(labels, labels[1:]))
    # six significant digits of the offsets: the file's times to 1e-4 s
    np.testing.assert_allclose(origin + np.array(labels, dtype=float), keys.times, rtol=0, atol=1e-4)


def test_duration_spreads_the_shown_times_as_interp_does(cli, write_keys):
    keys_file = write_keys(HOLDS)
    result = cli("validate", str(keys_file), "--duration", "9")
    assert result.exit_code == 0, result.stderr
    shown = [float(row[1]) for row in key_rows(result.stdout)]
    assert shown == [0, 4, 9] and shown == pytest.approx(interpolate(load(keys_file), 10, duration=9).key_times, abs=1e-12)
    timed = write_keys(HOLDS.replace("hold: 2}", "hold: 2, time: 3}").replace("hold: 1}", "hold: 1, time: 0}")
                       .replace("-1]}", "-1], time: 6}"), "timed.yaml")
    refused = cli("validate", str(timed), "--duration", "9")  # as interp refuses it
    assert refused.exit_code == 2 and "--duration" in refused.stderr


def test_validate_shows_a_files_loop_and_its_closing_leg(realworld):
    """yueyin's camera path loops (is_cycle): the table ends with the closing segment back to key 0,
    lasting what interp gives it."""
    from camlie.report import segment_table

    keys = load(realworld("nerfstudio/yueyin/camera_path.json"), "nerfstudio-keyframes")
    rows = segment_table(keys)
    assert keys.loop and len(rows) == len(keys)
    assert rows[-1]["keys"] == f"{len(keys) - 1} -> 0" and "closes the loop" in str(rows[-1]["notes"])
    passed = interpolate(keys, frames=50).key_times
    assert passed is not None
    assert np.allclose([row["seconds"] for row in rows], np.diff(passed), rtol=0, atol=1e-12)
