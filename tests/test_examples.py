"""Every bundled example through the CLI, and the README's commands and code, run as written."""

from __future__ import annotations

import csv
import io
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from camlie.readers import read_keyframes
from camlie.spline import interpolate
from tests.strategies import CURVES, METHODS

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").rglob("*.yaml"))
README = (ROOT / "README.md").read_text()


def test_there_are_the_examples_the_readme_lists():
    names = {p.relative_to(ROOT / "examples").as_posix() for p in EXAMPLES}
    assert {"orbit.yaml", "dolly_pan.yaml", "paper_extrinsics.yaml", "flythrough.yaml"} <= names
    assert len([n for n in names if n.startswith("paper/fig2")]) == 9
    for name in names:
        assert Path(name).stem.split("_")[0] in README or Path(name).stem in README, name


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
@pytest.mark.parametrize("method", METHODS)
def test_example_runs_through_the_cli(cli, tmp_path, example, method):
    out = tmp_path / "path.csv"
    result = cli("interp", str(example), "-n", "400", "-m", method, "-o", str(out))
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    assert len(rows) == 400
    keys = read_keyframes(example, "keys")
    for row, k in ((rows[0], 0), (rows[-1], -1)):
        np.testing.assert_allclose([float(row[c]) for c in "xyz"], keys.positions[k], atol=1e-12)
    assert cli("validate", str(example)).exit_code == 0


def test_examples_as_a_real_process(sh, tmp_path):
    for example in EXAMPLES[:3]:
        out = tmp_path / f"{example.stem}.glb"
        result = sh("interp", str(example), "-n", "400", "-o", str(out))
        assert result.exit_code == 0, result.stderr
        assert out.read_bytes()[:4] == b"glTF"


def test_orbit_stays_on_its_circle_with_lie_not_with_quaternion():
    keys = read_keyframes(ROOT / "examples" / "orbit.yaml", "keys")
    radius = lambda p: np.hypot(p.positions[:, 0], p.positions[:, 2])  # noqa: E731
    for curve in CURVES:  # the keys lie on one screw: every curve keeps it
        np.testing.assert_allclose(radius(interpolate(keys, frames=401, method="lie", curve=curve, loop=True)), 5.0, atol=1e-12)
    chord = interpolate(keys, frames=401, method="quaternion", curve="piecewise", loop=True)
    assert radius(chord)[50] == pytest.approx(5 / np.sqrt(2), abs=1e-12)  # mid-segment: the chord
    spline = interpolate(keys, frames=401, method="quaternion", loop=True)
    assert 5 / np.sqrt(2) < radius(spline)[50] < 4.5  # a spline through the corners cuts them less


def test_paper_180_degree_case_warns(cli):
    result = cli("interp", str(ROOT / "examples" / "paper" / "fig2i_rotate_z180_translate_xyz.yaml"), "-n", "5")
    assert result.exit_code == 0
    assert "turns 180 degrees" in result.stderr


# --- the README, as written ----------------------------------------------------------------------


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


@pytest.fixture
def workdir(tmp_path):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    return tmp_path


def test_readme_gives_exactly_two_setup_commands():
    setup = README.split("## Set up", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```sh\n(.*?)```", setup, flags=re.S)
    assert [c.strip() for c in commands] == [
        "pip install . && mkdir -p out && camlie interp examples/orbit.yaml --loop -n 400 -o out/orbit.glb",
        'apt-get update && apt-get install -y chromium && pip install ".[test]" && npm ci --prefix tests/js && python -m pytest',
    ]
    assert commands[1].strip() in (ROOT / ".ci" / "run").read_text()


def main_job() -> str:
    """The setup's command after ``pip install .``."""
    command = blocks("sh")[0].strip().split(" && ", 1)[1]
    assert command.startswith("mkdir -p out && camlie interp")
    return command


def quick_start() -> tuple[str, list[str]]:
    """The quick start section and its commands (comments cut)."""
    quick = README.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    return quick, [line.split("  #")[0].strip() for line in re.findall(r"```sh\n(.*?)```", quick, flags=re.S)[0].splitlines()]


def test_readme_main_job_runs(workdir):
    subprocess.run(main_job(), shell=True, check=True, cwd=workdir)
    assert (workdir / "out" / "orbit.glb").read_bytes()[:4] == b"glTF"


ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth")


def test_readme_quick_start_runs_and_prints_what_it_says(workdir):
    quick, commands = quick_start()
    outputs = []
    for command in commands:
        proc = subprocess.run(command, shell=True, cwd=workdir, capture_output=True, text=True)
        assert proc.returncode == 0, (command, proc.stderr)
        outputs.append(proc.stdout)
    shown = next(i for i, c in enumerate(commands) if c.startswith("cat examples/dolly_pan.yaml"))
    assert f"The {ORDINALS[shown]} command prints" in quick  # the text counts the commands right
    printed = re.findall(r"```\n((?:# camlie .*?\n)?frame,time.*?)```", quick, flags=re.S)[0]
    expected = np.loadtxt(io.StringIO(printed), delimiter=",", comments="#", skiprows=1 + printed.startswith("#"))
    got = np.loadtxt(io.StringIO(outputs[shown]), delimiter=",", comments="#", skiprows=2)  # the axes line, the header
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    out = workdir / "out"
    assert (out / "camlie-keyframes.schema.json").stat().st_size > 1000
    assert (out / "flythrough.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "camera_path.json").exists() and (out / "orbit.csv").exists() and (out / "flythrough.tum").exists()
    assert "C2" in outputs[next(i for i, c in enumerate(commands) if c.startswith("camlie compare"))]


def test_readme_python_runs(workdir, monkeypatch):
    monkeypatch.chdir(workdir)
    (workdir / "out").mkdir()  # as the set-up and quick start made it
    code = blocks("python")[0]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert (workdir / "out" / "orbit.glb").exists()
    assert namespace["path"].poses.shape == (61, 4, 4)


def test_readme_commands_leave_a_clean_checkout(tmp_path, monkeypatch):
    """The set-up's command, the quick start and the Python example, run as written in a git
    checkout of the examples and the .gitignore, leave `git status` clean (they once left six
    untracked files)."""
    git = shutil.which("git")
    if git is None:
        pytest.skip("git is not installed")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    shutil.copy(ROOT / ".gitignore", tmp_path / ".gitignore")
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@t",
           "HOME": str(tmp_path), "PATH": os.environ["PATH"]}
    for command in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "checkout"]):
        subprocess.run([git, *command], cwd=tmp_path, check=True, env=env)
    for command in [main_job(), *quick_start()[1]]:
        subprocess.run(command, shell=True, cwd=tmp_path, check=True, capture_output=True)
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks("python")[0], "README.md", "exec"), {})
    assert len(list((tmp_path / "out").iterdir())) == 6
    status = subprocess.run([git, "status", "--porcelain", "--untracked-files=all"], cwd=tmp_path, check=True,
                            capture_output=True, text=True, env=env).stdout
    assert status == ""


def test_readme_lens_section_runs_and_gives_the_dolly_zoom_and_the_focus_pull(workdir):
    section = README.split("## Lens, focus and roll", 1)[1].split("\n## ", 1)[0]
    commands = [line.split("  #")[0].strip() for line in re.findall(r"```sh\n(.*?)```", section, flags=re.S)[0].splitlines()]
    (workdir / "out").mkdir()
    for command in commands:
        subprocess.run(command, shell=True, cwd=workdir, check=True, capture_output=True)
    read = lambda name: np.genfromtxt(workdir / "out" / name, delimiter=",", names=True, skip_header=1)  # noqa: E731
    dolly = read("dolly_zoom.csv")
    distance = np.linalg.norm(np.column_stack([dolly["x"], dolly["y"] - 1.5, dolly["z"]]), axis=1)
    np.testing.assert_allclose(dolly["focal_length"] / distance, 8.0, rtol=1e-12)  # 8 mm/m, as the README says
    assert dolly["focal_length"][0] == 24.0 and dolly["focal_length"][-1] == pytest.approx(72.0, rel=1e-14)
    pull = read("focus_pull.csv")
    assert pull["focal_length"][0] == 24.0 and pull["focal_length"][-1] == 85.0 and np.all(np.diff(pull["focal_length"]) > 0)
    assert pull["focus_distance"][0] == 2.5 and pull["focus_distance"][40] == 4.3 and pull["fstop"][-1] == 4.0


PICTURES = sorted(re.findall(r"\]\(docs/(\w+\.png)\)", README))


def test_readme_pictures_are_found():
    assert {"orbit_methods.png", "generate_orbit.png"} <= set(PICTURES)


DRAWN_ELSEWHERE = {"preview.png": "a browser's screenshot (tests/test_view.py)",
                   "smooth_orbit.png": "drawn by the library call in its caption, from tests/smoothing_cases.py"}


@pytest.mark.parametrize("picture", [p for p in PICTURES if p not in DRAWN_ELSEWHERE])
def test_readme_picture_is_what_its_command_draws(tmp_path, picture):
    """The command under each picture in docs/ draws that picture (orbit_methods.png's lacked --loop
    and the title): the same size, and the same pixels but for anti-aliasing (at most 0.1% of them
    differ by more than 5% in a channel, between matplotlib versions)."""
    image = pytest.importorskip("matplotlib.image")
    caption = re.search(rf"\]\(docs/{re.escape(picture)}\)\n\n\*`([^`]*camlie plot [^`]*-o\s+docs/{re.escape(picture)}[^`]*)`", README)
    assert caption, "the picture's command is not under it"
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    (tmp_path / "docs").mkdir()
    subprocess.run(" ".join(caption[1].split()), shell=True, cwd=tmp_path, check=True, capture_output=True)
    drawn, shown = image.imread(tmp_path / "docs" / picture), image.imread(ROOT / "docs" / picture)
    assert drawn.shape == shown.shape
    assert (np.abs(drawn - shown).max(axis=-1) > 0.05).mean() < 1e-3


def test_readme_keyframe_format_block_is_a_valid_file():
    text = blocks("yaml")[0]
    keys = read_keyframes(text=text, name="README.md", format="keys")
    assert len(keys) == 7


def test_readme_resampling_runs_and_gives_the_times_it_says(workdir):
    """The Resampling section's commands, run as written in a copy of the examples: each exits 0,
    the frames are at exactly the times asked for (read back by evo), and the time past the end is
    the last pose, held."""
    from evo.tools import file_interface

    section = README.split("\n## Resampling\n", 1)[1].split("\n## ", 1)[0]
    commands = [line.split("  #")[0].strip() for line in re.findall(r"```sh\n(.*?)```", section, flags=re.S)[0].splitlines()]
    outputs = {}
    for command in commands:
        proc = subprocess.run(command, shell=True, cwd=workdir, capture_output=True, text=True)
        assert proc.returncode == 0, (command, proc.stderr)
        outputs[command] = proc
    out = workdir / "out"
    stamps = np.loadtxt(out / "stamps.txt", comments="#")
    np.testing.assert_array_equal(file_interface.read_tum_trajectory_file(str(out / "at_stamps.tum")).timestamps, stamps)
    held = next(proc for command, proc in outputs.items() if "--extrapolate hold" in command)
    assert "note:" in held.stderr
    rows = np.loadtxt(io.StringIO(held.stdout), comments="#")
    last = np.loadtxt(out / "recorded.tum", comments="#")[-1]
    assert rows[-1, 0] > last[0]
    np.testing.assert_allclose(rows[-1, 1:4], last[1:4], rtol=0, atol=1e-12)
    assert abs(rows[-1, 4:] @ last[4:]) > 1 - 1e-12  # the same rotation (each file keeps its own quaternion signs)


def test_readme_overshoot_and_shake_run_and_do_what_they_say(workdir):
    """The overshoot-and-shake section's commands, run as written: the unshaken path stays in each
    leg's box of key centres (1e-12), the shaken one differs from it by at most 0.01 m, and not at
    all at the steady first and last keys."""
    section = README.split("\n## No overshoot, and a hand-held shake\n", 1)[1].split("\n## ", 1)[0]
    for command in re.findall(r"```sh\n(.*?)```", section, flags=re.S)[0].strip().splitlines():
        proc = subprocess.run(command, shell=True, cwd=workdir, capture_output=True, text=True)
        assert proc.returncode == 0, (command, proc.stderr)
    plain, shaken = (np.loadtxt(workdir / "out" / name, delimiter=",", comments="#", skiprows=2)
                     for name in ("handheld.csv", "handheld_shaken.csv"))
    keys = read_keyframes(ROOT / "examples" / "handheld.yaml", "keys")
    leg = np.clip(np.searchsorted(keys.times, plain[:, 1], side="right") - 1, 0, len(keys) - 2)
    lo = np.minimum(keys.positions[leg], keys.positions[leg + 1])
    hi = np.maximum(keys.positions[leg], keys.positions[leg + 1])
    assert np.maximum(lo - plain[:, 2:5], plain[:, 2:5] - hi).max() <= 1e-12 * 4
    moved = np.linalg.norm(shaken[:, 2:5] - plain[:, 2:5], axis=-1)
    assert 0 < moved.max() <= 0.01 * (1 + 1e-12)
    assert np.array_equal(shaken[[0, -1]], plain[[0, -1]])


def test_readme_per_key_control_runs_and_does_what_it_says(workdir):
    """The per-key section's commands, run as written, and its claims on examples/shots.yaml: at
    rest at the eased key (2.5 s) and through its hold; the linear leg's centres on the segment
    between its keys (1e-12); the step leg's frames all its first key, bit for bit, until the cut;
    the statue's leg in its keys' box; the glTF written."""
    section = README.split("\n## Per-key control: eases, linear and step legs\n", 1)[1].split("\n## ", 1)[0]
    for command in re.findall(r"```sh\n(.*?)```", section, flags=re.S)[0].strip().splitlines():
        proc = subprocess.run(command, shell=True, cwd=workdir, capture_output=True, text=True)
        assert proc.returncode == 0, (command, proc.stderr)
    rows = np.loadtxt(workdir / "out" / "shots.csv", delimiter=",", comments="#", skiprows=2)
    assert (workdir / "out" / "shots.glb").read_bytes()[:4] == b"glTF"
    time, centre = rows[:, 1], rows[:, 2:5]
    keys = read_keyframes(ROOT / "examples" / "shots.yaml", "keys")
    resting = (time >= 2.5) & (time <= 4.5)
    assert np.array_equal(centre[resting], np.broadcast_to(keys.positions[1], centre[resting].shape))
    near = np.flatnonzero(np.isclose(time, 2.5 - 1 / 24))[0]
    assert np.linalg.norm(centre[near] - keys.positions[1]) < 1e-3  # slowed right down before the stop
    dolly = (time > 4.5) & (time < 7.0)
    a, b = keys.positions[1], keys.positions[2]
    along = (centre[dolly] - a) @ (b - a) / np.dot(b - a, b - a)
    np.testing.assert_allclose(centre[dolly], a + along[:, None] * (b - a), rtol=0, atol=1e-12)
    assert np.all((along > 0) & (along < 1)) and np.all(np.diff(along) > 0)
    held = (time >= 7.0) & (time < 9.0)
    assert np.array_equal(rows[held, 2:], np.broadcast_to(rows[held][0, 2:], rows[held, 2:].shape))
    statue = (time >= 9.0) & (time <= 10.0)
    lo, hi = np.minimum(keys.positions[3], keys.positions[4]), np.maximum(keys.positions[3], keys.positions[4])
    assert np.maximum(lo - centre[statue], centre[statue] - hi).max() <= 1e-12 * 10
