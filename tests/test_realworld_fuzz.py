"""Fuzzing camlie with the real files of every input format, mutated as files get damaged.

Each real file of the corpus (``tests/conftest.py``'s ``realworld``) is cut short, has bytes
flipped, a number made ``nan``, ``inf``, ``1e999``, a 400-digit integer or empty, a line
duplicated, dropped or moved, and is read by ``camlie interp`` into an output file. Every run
must exit 0 with the output written, or 2 with one ``error:`` message and no output file: never
an internal error (exit 1) nor a traceback. The mutations are drawn from a seeded generator, so
the runs are the same every time; most run in process (``cli``), a handful through the real
``camlie`` command (``sh``). The whole file takes well under a minute.
"""

from __future__ import annotations

import functools
import random
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from camlie.readers import READERS

BIG = "9" * 400
NUMBER = re.compile(rb"-?\d+\.?\d*(?:[eE][-+]?\d+)?")
REPLACEMENTS = [b"nan", b"inf", b"-inf", b"1e999", BIG.encode(), b"-" + BIG.encode(), b"", b"NaN", b"1e-999"]
KINDS = ["cut", "flip", "number", "duplicate", "drop", "move"]
OUTPUTS = ["out.csv", "out.json", "out.tum", "out.kitti", "transforms.json", "camera_path.json"]


@dataclass(frozen=True)
class Input:
    """A real file to mutate: its corpus path (``lines`` keeps only its first lines, for speed),
    the name it gets, the ``--from`` to read it with, and files to put beside it unchanged."""

    path: str
    name: str
    fmt: str
    lines: int | None = None
    beside: tuple[str, ...] = ()


INPUTS = [
    Input("tum/fr2_desk_ORB_kf_mono.txt", "fr2.txt", "tum"),
    Input("tum/V102.txt", "v102.txt", "tum", lines=60),
    Input("tum/georeferenced.tum", "geo.tum", "tum", lines=40),
    Input("variants/crlf.tum.txt", "crlf.txt", "tum", lines=40),
    Input("kitti/KITTI_00_ORB.txt", "orb.txt", "kitti", lines=60),
    Input("variants/bom_kitti.txt", "bom.txt", "kitti", lines=60),
    Input("colmap/hexgp/images.txt", "images.txt", "colmap", beside=("colmap/hexgp/cameras.txt",)),
    Input("colmap/hexgp/cameras.txt", "cameras.txt", "colmap", beside=("colmap/hexgp/images.txt",)),
    Input("nerf/fox/transforms.json", "transforms.json", "nerf"),
    Input("nerf/lego15/transforms_train.json", "transforms_train.json", "nerf"),
    Input("nerf/brianmax/transforms.json", "transforms.json", "nerf"),
    Input("nerfstudio/yueyin/camera_path.json", "camera_path.json", "nerfstudio"),
    Input("nerfstudio/yueyin/camera_path.json", "camera_path.json", "nerfstudio-keyframes"),
    Input("nerfstudio/alaa/camera_path.json", "camera_path.json", "nerfstudio-keyframes"),
    Input("variants/viser_camera_path.json", "camera_path.json", "nerfstudio-keyframes"),
    Input("nerfstudio/sparsh/camera_path.json", "camera_path.json", "nerfstudio"),
    Input("euroc/V102_groundtruth.csv", "data.csv", "euroc", lines=60),
    Input("camlie:out.csv", "path.csv", "csv"),
    Input("camlie:out.json", "path.json", "json"),
]
"""One or more real files per input format (the EuRoC CSV where camlie has a reader for it);
``camlie:NAME`` is camlie's own output (of ``tum/fr2_desk_ORB_kf_mono.txt``), in NAME's format."""


def source(realworld, item: Input) -> bytes:
    """The bytes of ``item`` before mutation."""
    if item.path.startswith("camlie:"):
        return _output(realworld("tum/fr2_desk_ORB_kf_mono.txt"), item.path.removeprefix("camlie:"))
    data = realworld(item.path).read_bytes()
    return data if item.lines is None else b"".join(data.splitlines(keepends=True)[: item.lines])


@functools.cache
def _output(real: Path, name: str) -> bytes:
    import tempfile

    import camlie

    with tempfile.TemporaryDirectory() as folder:
        target = Path(folder) / name
        camlie.write(camlie.interpolate(camlie.read_keyframes(real, every=10), frames=40), target)
        return target.read_bytes()


def mutate(data: bytes, kind: str, rng: random.Random) -> bytes:
    """``data`` damaged one way (``kind`` of :data:`KINDS`), as chosen by ``rng``."""
    if kind == "cut":
        return data[: rng.randrange(len(data))]
    if kind == "flip":
        out = bytearray(data)
        for _ in range(rng.randint(1, 4)):
            out[rng.randrange(len(out))] ^= 1 << rng.randrange(8)
        return bytes(out)
    if kind == "number":
        found = list(NUMBER.finditer(data))
        for match in sorted(rng.sample(found, min(len(found), rng.randint(1, 2))), key=lambda m: -m.start()):
            data = data[: match.start()] + rng.choice(REPLACEMENTS) + data[match.end():]
        return data
    lines = data.splitlines(keepends=True)
    i = rng.randrange(len(lines))
    if kind == "duplicate":
        lines.insert(i, lines[i])
    elif kind == "drop":
        del lines[i]
    else:
        line = lines.pop(i)
        lines.insert(rng.randrange(len(lines) + 1), line)
    return b"".join(lines)


def cases() -> list[tuple[Input, str, int]]:
    """Every input with every kind of mutation, three seeds each."""
    return [(item, kind, seed) for item in INPUTS for kind in KINDS for seed in range(3)]


def prepare(realworld, folder: Path, item: Input, kind: str, seed: int) -> tuple[Path, list[str]]:
    """The mutated file (and the unchanged files beside it) in ``folder``, and the CLI arguments."""
    if item.fmt not in READERS:
        pytest.skip(f"camlie has no {item.fmt} reader yet")
    data = source(realworld, item)
    rng = random.Random(f"{item.path} {item.fmt} {kind} {seed}")
    for extra in item.beside:
        shutil.copy(realworld(extra), folder / Path(extra).name)
    target = folder / item.name
    target.write_bytes(mutate(data, kind, rng))
    read = folder / "images.txt" if item.name == "cameras.txt" else target
    output = folder / "out" / OUTPUTS[rng.randrange(len(OUTPUTS))]
    output.parent.mkdir()
    args = ["interp", str(read), "--from", item.fmt, "-n", "5", "-o", str(output)]
    if rng.random() < 0.25:
        args.append("--repair")
    if rng.random() < 0.25:
        args += ["--select", "1:", "--every", "2"]
    return output, args


def check(run, output: Path, args: list[str]) -> None:
    assert "Traceback" not in run.stderr, run.stderr
    assert run.exit_code in (0, 2), f"exit {run.exit_code}: {' '.join(args)}\n{run.stderr}"
    written = [p.name for p in output.parent.iterdir()]
    if run.exit_code == 0:
        assert output.name in written and output.stat().st_size > 0, (args, written)
    else:
        assert "\nerror: " in "\n" + run.stderr and "internal error" not in run.stderr, run.stderr
        assert written == [], (run.stderr, written)


@pytest.mark.parametrize(("item", "kind", "seed"), cases(), ids=lambda v: v.path if isinstance(v, Input) else str(v))
def test_mutated_real_file_is_read_or_refused(realworld, tmp_path, cli, item, kind, seed):
    output, args = prepare(realworld, tmp_path, item, kind, seed)
    check(cli(*args), output, args)


SUBPROCESS = [(INPUTS[0], "number", 0), (INPUTS[4], "flip", 1), (INPUTS[6], "cut", 2), (INPUTS[8], "number", 1),
              (INPUTS[12], "move", 0), (INPUTS[9], "number", 2)]
"""A handful through the real ``camlie`` command: exit codes and files as a user's shell sees them."""


@pytest.mark.parametrize(("item", "kind", "seed"), SUBPROCESS, ids=lambda v: v.path if isinstance(v, Input) else str(v))
def test_mutated_real_file_through_the_command(realworld, tmp_path, sh, item, kind, seed):
    output, args = prepare(realworld, tmp_path, item, kind, seed)
    check(sh(*args), output, args)


@pytest.mark.parametrize("value", [BIG, "-" + BIG, "nan", "1e999", ""])
def test_every_number_of_a_real_file_can_be_bad(realworld, tmp_path, cli, value):
    """Beyond random picks: each number of the first frame of instant-ngp's fox (its intrinsics,
    its matrix) and of the first line of a TUM and a KITTI file, made bad in turn."""
    for item, limit in ((INPUTS[8], 40), (INPUTS[0], 8), (INPUTS[4], 12)):
        data = realworld(item.path).read_bytes()
        for i, match in enumerate(list(NUMBER.finditer(data))[:limit]):
            folder = tmp_path / f"{item.fmt}{i}"
            (folder / "out").mkdir(parents=True)
            (folder / item.name).write_bytes(data[: match.start()] + value.encode() + data[match.end():])
            output = folder / "out" / "out.csv"
            args = ["interp", str(folder / item.name), "--from", item.fmt, "-n", "5", "-o", str(output)]
            check(cli(*args), output, args)
