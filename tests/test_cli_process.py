"""The CLI as a real process where the operating system is part of the story: signals in the middle
of a write (SIGTERM, SIGINT), a reader that goes away (``| head``), a full disk (``/dev/full``)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import EXAMPLES, camlie_executable

TWO_KEYS = """
keyframes:
  - {time: 0, position: [0, 0, 5], look_at: [0, 0, 0], fov: 40}
  - {time: 2, position: [5, 0, 0], look_at: [0, 0, 0], fov: 60}
"""
FRAMES = "300000"
"""Enough frames that writing takes seconds (the fov changes, so COLMAP writes a camera per frame)."""


def env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k != "CAMLIE_DEBUG"}


def kill_mid_write(command: list[str], folder: Path, part: str, signum: int) -> tuple[int, str]:
    """Start ``command``, wait until a temporary ``.{part}.*.part`` file appears in ``folder``,
    send ``signum``, and return the exit status and stderr."""
    proc = subprocess.Popen(command, cwd=folder, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env())
    deadline = time.monotonic() + 60
    while not list(folder.glob(f".{part}.*.part")):
        assert proc.poll() is None, f"exited {proc.returncode} before writing {part}: {proc.stderr.read().decode()}"
        assert time.monotonic() < deadline, f"no temporary file for {part}"
        time.sleep(0.002)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err.decode()


@pytest.mark.parametrize("signum,status,message", [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")],
                         ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("output,part", [("path.csv", "path.csv"), ("images.txt", "images.txt"), ("images.txt", "cameras.txt")])
def test_a_signal_mid_write_leaves_nothing(tmp_path, signum, status, message, output, part):
    (tmp_path / "keys.yaml").write_text(TWO_KEYS)
    code, err = kill_mid_write([*camlie_executable(), "interp", "keys.yaml", "-n", FRAMES, "-o", output], tmp_path, part, signum)
    assert code == status, err
    assert f"error: {message}" in err and "Traceback" not in err and "internal error" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keys.yaml"]  # no output, no .part, no cameras.txt


def test_a_library_write_killed_by_sigterm_leaves_nothing(tmp_path):
    """camlie.write from a program that does not handle SIGTERM: it still dies of SIGTERM, and
    leaves no temporary file behind."""
    (tmp_path / "keys.yaml").write_text(TWO_KEYS)
    code = (f"import camlie; path = camlie.interpolate(camlie.read_keyframes('keys.yaml'), {FRAMES}); "
            "camlie.write(path, 'path.csv')")
    returned, err = kill_mid_write([sys.executable, "-c", code], tmp_path, "path.csv", signal.SIGTERM)
    assert returned == -signal.SIGTERM, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keys.yaml"]


def closed_pipe(args: list[str], cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run camlie with standard output a pipe whose read end is already closed (``| head`` that left)."""
    read, write = os.pipe()
    os.close(read)
    try:
        return subprocess.run([*camlie_executable(), *args], stdout=write, stderr=subprocess.PIPE, cwd=cwd, env=env(), timeout=300)
    finally:
        os.close(write)


COMMANDS = {
    "validate": ["validate", "{tum}"],
    "compare": ["compare", str(EXAMPLES / "orbit.yaml"), "-n", "50"],
    "metrics": ["metrics", "{tum}"],
    "metrics --json": ["metrics", "{tum}", "--json"],
    "interp": ["interp", str(EXAMPLES / "orbit.yaml"), "-n", "1000"],
    "schema": ["schema"],
}


@pytest.mark.parametrize("name", COMMANDS)
def test_a_reader_that_went_away_is_exit_141(realworld, name):
    tum = str(realworld("tum/freiburg1_xyz-groundtruth.txt"))
    result = closed_pipe([a.format(tum=tum) for a in COMMANDS[name]])
    err = result.stderr.decode()
    assert result.returncode == 141, err
    assert err == ""  # quietly: no "internal error", no traceback, no "Exception ignored"


def test_piped_to_head_is_exit_141(realworld):
    """As users meet it: a real shell pipeline, the exit status from PIPESTATUS."""
    tum = realworld("tum/freiburg1_xyz-groundtruth.txt")
    exe = " ".join(camlie_executable())
    script = f"{exe} validate {tum} | head -1 >/dev/null; echo ${{PIPESTATUS[0]}}"
    proc = subprocess.run(["bash", "-c", script], capture_output=True, text=True, env=env(), timeout=120)
    assert proc.stdout.strip() == "141", proc.stderr
    assert "error" not in proc.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
@pytest.mark.parametrize("name", ["validate", "compare", "metrics", "interp", "schema"])
def test_a_full_disk_is_said_so_not_an_internal_error(realworld, name):
    tum = str(realworld("tum/freiburg1_xyz-groundtruth.txt"))
    with open("/dev/full", "wb") as full:
        proc = subprocess.run([*camlie_executable(), *[a.format(tum=tum) for a in COMMANDS[name]]], stdout=full,
                              stderr=subprocess.PIPE, env=env(), timeout=300)
    err = proc.stderr.decode()
    assert proc.returncode == 1, err
    assert "error: no space left on device writing standard output" in err
    assert "internal error" not in err and "Traceback" not in err and "Exception ignored" not in err


def test_version_to_a_closed_pipe_is_exit_141():
    result = closed_pipe(["--version"])
    assert result.returncode == 141 and result.stderr.decode() == ""


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
@pytest.mark.parametrize("args", [["--version"], ["interp", "--help"]])
def test_version_and_help_on_a_full_disk_are_said_so(args):
    """typer's own output, outside a command, on a full disk: the message, exit 1, no traceback."""
    with open("/dev/full", "wb") as full:
        proc = subprocess.run([*camlie_executable(), *args], stdout=full, stderr=subprocess.PIPE, env=env(), timeout=60)
    err = proc.stderr.decode()
    assert proc.returncode == 1 and "error: no space left on device writing standard output" in err
    assert "Traceback" not in err
