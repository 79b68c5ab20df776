"""Writers: one module per output format, each with ``write(path, stream, options)``.

:func:`write` picks the format (``format=``, else the file's extension, else ``csv``), converts the
path to the requested camera axes, and writes atomically: into a temporary file beside the target,
renamed over it only when complete, so a failure leaves no partial file and never clobbers an
existing one. Adding a format means adding a module and a line in ``FORMATS``.
"""

from __future__ import annotations

import contextlib
import errno
import importlib
import os
import secrets
import signal
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from camlie.errors import InputError
from camlie.path import CameraPath

Progress = Callable[[int], None]
"""Called with the number of frames just written."""


@dataclass(frozen=True)
class Options:
    """What a writer may need beyond the path.

    ``progress`` is called with frames written; ``target`` is the output file (for formats that
    write a companion file beside it); ``size`` the render ``(width, height)`` in pixels for
    formats with intrinsics; ``world_up`` ``"y"`` or ``"z"``, the world's up axis, for glTF (whose
    world is Y-up); ``scene`` an existing glTF/GLB scene to add the camera to.
    """

    progress: Progress | None = None
    target: Path | None = None
    size: tuple[int, int] | None = None
    world_up: str = "y"
    scene: Path | None = None

    def advance(self, frames: int) -> None:
        if self.progress is not None:
            self.progress(frames)

FORMATS: dict[str, tuple[str, bool]] = {
    "csv": ("camlie.export.csv", False),
    "json": ("camlie.export.json", False),
    "tum": ("camlie.export.tum", False),
    "npy": ("camlie.export.npy", True),
    "gltf": ("camlie.export.gltf", False),
    "glb": ("camlie.export.glb", True),
    "kitti": ("camlie.export.kitti", False),
    "colmap": ("camlie.export.colmap", False),
    "nerf": ("camlie.export.nerf", False),
    "nerfstudio": ("camlie.export.nerfstudio", False),
}
"""Format name -> (module, binary?)."""

EXTENSIONS = {".csv": "csv", ".json": "json", ".tum": "tum", ".txt": "tum", ".npy": "npy", ".gltf": "gltf", ".glb": "glb", ".kitti": "kitti"}
NAMES = {"images.txt": "colmap", "transforms.json": "nerf", "camera_path.json": "nerfstudio"}
"""File names that say their format, ahead of the extension (``images.txt`` is not TUM)."""


def format_for(target: str | Path | None, format: str | None = None) -> str:
    """The format to write: ``format`` if given, else from ``target``'s name (:data:`NAMES`) or
    extension, else ``csv``."""
    if format is not None:
        if format not in FORMATS:
            raise InputError(f"unknown format {format!r}; choose one of {', '.join(FORMATS)}")
        return format
    if target is None or str(target) == "-":
        return "csv"
    if Path(target).name.lower() in NAMES:
        return NAMES[Path(target).name.lower()]
    suffix = Path(target).suffix.lower()
    if suffix not in EXTENSIONS:
        raise InputError(
            f"cannot tell the format of '{target}' from its extension; pass -f/--format "
            f"({', '.join(FORMATS)}) or use one of {', '.join(EXTENSIONS)}")
    return EXTENSIONS[suffix]


def write(
    path: CameraPath,
    target: str | Path | BinaryIO | None = None,
    *,
    format: str | None = None,
    axes: str | None = None,
    progress: Progress | None = None,
    size: tuple[int, int] | None = None,
    world_up: str = "y",
    scene: str | Path | None = None,
) -> str:
    """Write ``path`` to ``target`` (a file name, ``"-"``/``None`` for standard output, or a binary
    stream) in ``format``, with poses in camera ``axes`` (default: the path's). ``progress``,
    ``size``, ``world_up`` and ``scene`` are as in :class:`Options`. Returns the format."""
    name = target if isinstance(target, (str, Path)) or target is None else getattr(target, "name", None)
    fmt = format_for(name if isinstance(name, (str, Path)) else None, format)
    module_name, binary = FORMATS[fmt]
    writer = importlib.import_module(module_name)
    if axes is not None:
        from camlie.axes import AXES

        if axes not in AXES:
            raise InputError(f"unknown axes {axes!r}; choose one of {', '.join(AXES)}")
        path = path.to_axes(axes)
    settings = dict(progress=progress, size=size, world_up=world_up, scene=None if scene is None else Path(scene))
    if target is None or (isinstance(target, (str, Path)) and str(target) == "-"):
        stream = sys.stdout.buffer
        if binary and stream.isatty():
            raise InputError(f"format '{fmt}' is binary; write it to a file with -o, or redirect standard output")
        writer.write(path, stream, Options(**settings))
        stream.flush()
    elif isinstance(target, (str, Path)):
        with atomic_output(Path(target)) as stream:
            writer.write(path, stream, Options(target=Path(target), **settings))
    else:
        writer.write(path, target, Options(**settings))
    return fmt


class atomic_output:
    """A binary file that appears at ``target`` only once it is completely written.

    An exception (KeyboardInterrupt included) removes the temporary file. So does SIGTERM: where
    the process would die of it (its default disposition), a handler installed while the file is
    open removes every temporary file still open and then dies of SIGTERM as it would have; a
    handler of the program's own (the CLI raises an exception from it) is left alone.
    """

    def __init__(self, target: Path) -> None:
        self.target = target

    def __enter__(self) -> BinaryIO:
        directory = self.target.parent if str(self.target.parent) else Path(".")
        if not directory.is_dir():
            raise InputError(f"cannot write '{self.target}': no such directory '{directory}'")
        self.temp, self.stream, self.handled = "", None, False
        try:
            fd = self._create(directory)
            self.stream = os.fdopen(fd, "wb")
            _OPEN.add(self.temp)
            self.handled = _handle_sigterm()
        except BaseException:
            self._close()
            raise
        return self.stream

    def _create(self, directory: Path) -> int:
        """Create the temporary file, its name known before it exists (so that a signal at any
        moment leaves nothing behind): ``.NAME.<pid><random>.part``, only this process's."""
        while True:
            self.temp = str(directory / f".{self.target.name}.{os.getpid()}{secrets.token_hex(4)}.part")
            try:
                return os.open(self.temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o600)
            except FileExistsError:
                continue
            except OSError as error:
                self.temp = ""
                raise InputError(f"cannot write '{self.target}': {error.strerror}") from None

    def __exit__(self, kind: object, error: object, trace: object) -> None:
        try:
            if self.stream is not None:
                self.stream.close()
            if error is None:
                mode = self.target.stat().st_mode & 0o777 if self.target.exists() else 0o666 & ~_umask()
                os.chmod(self.temp, mode)
                os.replace(self.temp, self.target)
        except OSError as error_:
            if error_.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
                raise
            raise InputError(f"cannot write '{self.target}': {error_.strerror}") from None
        finally:
            self._close()

    def _close(self) -> None:
        """Forget the temporary file and remove it, unless it has become the target."""
        _OPEN.discard(self.temp)
        if self.handled:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            self.handled = False
        if self.stream is not None and not self.stream.closed:
            with contextlib.suppress(OSError):
                self.stream.close()
        if self.temp:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.temp)


_OPEN: set[str] = set()
"""Temporary files of the atomic outputs being written."""


def _handle_sigterm() -> bool:
    """Install :func:`_on_sigterm` if SIGTERM would kill the process as it is; whether it did."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGTERM) != signal.SIG_DFL:
        return False
    signal.signal(signal.SIGTERM, _on_sigterm)
    return True


def _on_sigterm(signum: int, frame: object) -> None:
    """Remove the partial outputs, then die of SIGTERM as without the handler."""
    for temp in list(_OPEN):
        with contextlib.suppress(OSError):
            os.unlink(temp)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.kill(os.getpid(), signal.SIGTERM)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
