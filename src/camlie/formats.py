"""The format registry: one :class:`Format` record per file format camlie reads or writes.

Everything that depends on "which format" reads these records: the readers (:mod:`camlie.readers`:
which module parses a format, which names and suffixes say it, how its content is told), the
writers (:mod:`camlie.export`: which module writes it, binary or text, its default camera axes,
its side files), the CLI (the choices of ``--from`` and ``-f``, the options that apply to a
format, its progress bar) and the README's Formats table (``tests/test_format_registry.py``
checks it). Adding a format is one record here, a reader or writer module, and a README row.

This module imports nothing of camlie's but errors, so that every layer may read it.

Camera axes: ``axes`` is the convention of a format's poses, ``"opencv"`` (x right, y down, z
forward) or ``"opengl"`` (x right, y up, looking down -z). With ``fixed_axes`` they are part of the
format (written and read so whatever ``--out-axes``/``--in-axes`` say); without, ``axes`` is what
a reader assumes when the file does not say, and ``records_axes`` says whether a file can say
(camlie's keyframe and JSON files always do, the TUM and CSV files camlie writes in their first
line). ``write_axes`` is the axes :func:`camlie.export.write` converts to unless told otherwise;
``None`` keeps the path's.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from pathlib import PurePath

from camlie.choices import PATH_CHANNELS as ALL_CHANNELS  # every channel a path may have
from camlie.errors import InputError




@dataclass(frozen=True)
class Format:
    """One file format: what reads and writes it, its conventions, and what names it."""

    name: str
    """The name of ``--from``/``-f`` and of ``format=``."""
    reader: tuple[str, str] | None = None
    """(module, function) that parses it: ``function(text, name, *, repair, axes, pick)`` (bytes where
    :attr:`reads_bytes`; more options where :attr:`picks_camera`, :attr:`refers_to_files`)."""
    writer: str | None = None
    """The module whose ``write(path, stream, options)`` writes it."""
    binary: bool = False
    """Written as bytes that a terminal should not be shown."""
    axes: str | None = None
    """Its camera axes: fixed by the format, or assumed when the file does not say (see the module docstring)."""
    fixed_axes: bool = False
    """The axes are part of the format."""
    axes_of: str | None = None
    """Whose convention fixed axes are, where another format's (``glTF``: glTF's camera axes)."""
    records_axes: bool = False
    """A file of this format can state its camera axes."""
    write_axes: str | None = None
    """The axes written unless the caller asks for others (``None``: the path's, or the fixed ones)."""
    intrinsics: bool = False
    """Its cameras carry intrinsics, so the render ``size`` applies."""
    gltf: bool = False
    """A glTF scene: ``scene`` applies (and ``world_up``: :attr:`up_axis`)."""
    up_axis: bool = False
    """Its files say which world axis is up, so ``world_up`` (``--world-up``) applies."""
    side_files: tuple[str, ...] = ()
    """The files its writer writes beside the output."""
    reads_beside: str | None = None
    """A file its reader takes from beside the input, where there is one (its ``cameras=`` text)."""
    reads_bytes: bool = False
    """Its reader takes the file's bytes, not text (and its :attr:`sniff` predicate too)."""
    picks_camera: bool = False
    """A file can hold several cameras: its reader takes ``camera``, the name of the one to read
    (``--camera``)."""
    refers_to_files: bool = False
    """A file can point to other files by relative URI: its reader takes ``folder`` (the file's
    folder, ``None`` for a stream or a string) and ``max_bytes`` (their size limit)."""
    file_order: bool = False
    """Its reader sorts the poses by their image names unless ``order="file"`` (``--file-order``)."""
    names: tuple[str, ...] = ()
    """File names (lower case, ``fnmatch`` patterns) that say this format, ahead of any suffix."""
    read_suffixes: tuple[str, ...] = ()
    """Extensions that say this format to the readers (lower case, with the dot)."""
    write_suffixes: tuple[str, ...] = ()
    """Extensions that say this format to the writers."""
    sniff: str | None = None
    """The function of :mod:`camlie.readers.sniff` that tells this format from a file's content."""
    progress_frames: int | None = None
    """Outputs of at least this many frames (about a second of writing) show a progress bar."""
    notice: str | None = None
    """What reading it always says (a :class:`~camlie.errors.CamlieNotice`, ``note:`` in the CLI),
    where its poses are not what a reader might take them for (EuRoC's are the body's, not a camera's);
    ``{axes}`` stands for the option that sets the input's camera axes (``--in-axes``, ``axes=``)."""
    channels: tuple[str, ...] = ()
    """The path's channels (:data:`camlie.path.CHANNELS`) its files hold, besides the poses (which
    hold the roll): a writer says in a notice which of a path's others it drops."""
    streams: bool = False
    """Its writer writes a path a chunk of frames at a time (a :class:`camlie.path.PathFrames`), in
    memory that does not grow with the frames; the others get the whole :class:`camlie.path.CameraPath`."""

    @property
    def axes_text(self) -> str:
        """The axes for a message: ``OpenCV``, ``OpenGL``, ``glTF's (OpenGL)``."""
        title = {"opencv": "OpenCV", "opengl": "OpenGL"}.get(self.axes or "", str(self.axes))
        return f"{self.axes_of}'s ({title})" if self.axes_of else title


RECORDS: tuple[Format, ...] = (
    Format("tum", reader=("camlie.readers.tum", "parse"),
           writer="camlie.export.tum", axes="opencv", records_axes=True, write_axes="opencv",
           read_suffixes=(".tum",), write_suffixes=(".tum", ".txt"), sniff="tum", progress_frames=200_000, streams=True),
    Format("kitti", reader=("camlie.readers.kitti", "parse"), writer="camlie.export.kitti",
           axes="opencv", fixed_axes=True, read_suffixes=(".kitti",), write_suffixes=(".kitti",), sniff="kitti",
           progress_frames=200_000, streams=True),
    Format("colmap", channels=("fov",), reader=("camlie.readers.colmap", "parse"),
           writer="camlie.export.colmap", axes="opencv", fixed_axes=True, intrinsics=True,
           side_files=("cameras.txt", "points3D.txt", "rigs.txt", "frames.txt"), reads_beside="cameras.txt", names=("images.txt",),
           sniff="colmap", progress_frames=100_000, streams=True),
    Format("nerfstudio", channels=("fov",), reader=("camlie.readers.nerfstudio", "parse"),
           writer="camlie.export.nerfstudio", axes="opengl", fixed_axes=True, intrinsics=True, names=("camera_path.json",),
           sniff="nerfstudio", progress_frames=40_000, streams=True),
    Format("nerfstudio-keyframes", reader=("camlie.readers.nerfstudio", "parse_keyframes"), axes="opengl", fixed_axes=True),
    Format("nerf", channels=("fov",), reader=("camlie.readers.nerf", "parse"),
           writer="camlie.export.nerf", axes="opengl", fixed_axes=True, intrinsics=True, file_order=True,
           names=("transforms.json", "transforms_*.json"), sniff="nerf", progress_frames=40_000, streams=True),
    Format("euroc", reader=("camlie.readers.euroc", "parse"), axes="opencv",
           read_suffixes=(".csv",), sniff="euroc",
           notice="EuRoC poses are of the body (IMU) frame, not of a camera: its axes are taken as a camera's, opencv "
                  "(looking down the body's +z, as evo's TUM conversion of them), unless told otherwise ({axes}); a camera of the rig "
                  "needs the T_BS of its sensor.yaml, which camlie does not apply"),
    Format("csv", channels=ALL_CHANNELS, reader=("camlie.readers.csv", "parse"),
           writer="camlie.export.csv", axes="opengl", records_axes=True, read_suffixes=(".csv",), write_suffixes=(".csv",),
           sniff="csv", progress_frames=200_000, streams=True),
    Format("json", channels=ALL_CHANNELS, reader=("camlie.readers.json", "parse"), writer="camlie.export.json", records_axes=True,
           write_suffixes=(".json",), sniff="json", progress_frames=40_000, streams=True),
    Format("usda", channels=("fov", "focus_distance", "fstop"), reader=("camlie.readers.usd", "parse"), writer="camlie.export.usd", axes="opengl", fixed_axes=True,
           axes_of="USD", intrinsics=True, up_axis=True, picks_camera=True, read_suffixes=(".usda", ".usd"), write_suffixes=(".usda",), sniff="usda",
           progress_frames=100_000, streams=True),
    Format("usdc", channels=("fov", "focus_distance", "fstop"), reader=("camlie.readers.usd", "parse"), writer="camlie.export.usdc", binary=True, reads_bytes=True,
           axes="opengl", fixed_axes=True, axes_of="USD", intrinsics=True, up_axis=True, picks_camera=True,
           read_suffixes=(".usdc", ".usd"), write_suffixes=(".usdc", ".usd"), sniff="usdc", streams=True),
    Format("chan", channels=("fov",), reader=("camlie.readers.chan", "parse"), writer="camlie.export.chan", axes="opengl", fixed_axes=True,
           axes_of="Nuke", read_suffixes=(".chan",), write_suffixes=(".chan",), progress_frames=200_000, streams=True),
    Format("keys", reader=("camlie.readers.keys", "parse"), records_axes=True,
           read_suffixes=(".yaml", ".yml"), sniff="keys"),
    Format("npy", writer="camlie.export.npy", binary=True, write_suffixes=(".npy",), streams=True),
    Format("gltf", channels=ALL_CHANNELS, reader=("camlie.readers.gltf", "parse"), writer="camlie.export.gltf.gltf", axes="opengl",
           fixed_axes=True, axes_of="glTF", gltf=True, up_axis=True, picks_camera=True, refers_to_files=True,
           reads_bytes=True, read_suffixes=(".gltf",),
           write_suffixes=(".gltf",), sniff="gltf"),
    Format("glb", channels=ALL_CHANNELS, reader=("camlie.readers.gltf", "parse"), writer="camlie.export.gltf.glb", binary=True, axes="opengl",
           fixed_axes=True, axes_of="glTF", gltf=True, up_axis=True, picks_camera=True, refers_to_files=True,
           reads_bytes=True, read_suffixes=(".glb",),
           write_suffixes=(".glb",), sniff="glb"),
)
"""Every format, in the order :func:`camlie.readers.detect` tries their content (:mod:`camlie.readers.sniff`):
a nerfstudio camera_path.json before a transforms.json, both before camlie's JSON, camlie's keyframe
file last of the text formats (a ``.chan`` is told by its name only: its lines of 8 numbers are TUM's shape); the content tests of the formats read as bytes (glTF's) are asked
also of a file that is not UTF-8 text."""

FORMATS: dict[str, Format] = {record.name: record for record in RECORDS}
"""``camlie.FORMATS``: format name -> :class:`Format`."""

KEYS = "keys"
"""camlie's own keyframe file, listed first among the readers."""

DEFAULT_WRITER = "csv"
"""The format written to standard output, or to a file whose name does not say."""

READERS: tuple[str, ...] = (KEYS, *(f.name for f in RECORDS if f.reader and f.name != KEYS))
"""The formats camlie reads (``--from``)."""

WRITERS: tuple[str, ...] = (DEFAULT_WRITER, *(f.name for f in RECORDS if f.writer and f.name != DEFAULT_WRITER))
"""The formats camlie writes (``-f``), the default first."""


def get(name: str) -> Format:
    """The record of format ``name`` (``KeyError`` if there is none)."""
    return FORMATS[name]


def assumed_axes(name: str) -> str:
    """The camera axes a reader of format ``name`` assumes where the file does not say."""
    axes = FORMATS[name].axes
    if axes is None:
        raise ValueError(f"format {name!r} has no axes of its own")
    return axes


def named(filename: str, formats: tuple[str, ...]) -> str | None:
    """The one of ``formats`` whose :attr:`Format.names` match ``filename``'s last part, if any."""
    lower = PurePath(filename).name.lower()
    return next((f for f in formats if any(fnmatch.fnmatchcase(lower, pattern) for pattern in FORMATS[f].names)), None)


def by_suffix(filename: str, formats: tuple[str, ...], *, writing: bool) -> tuple[str, ...]:
    """The ``formats`` whose read (or write) suffixes hold ``filename``'s extension, in registry order."""
    suffix = PurePath(filename).suffix.lower()
    return tuple(f for f in formats if suffix and suffix in (FORMATS[f].write_suffixes if writing else FORMATS[f].read_suffixes))


def suffixes(formats: tuple[str, ...], *, writing: bool) -> tuple[str, ...]:
    """Every extension that says one of ``formats``, each once, in registry order."""
    found = (s for f in formats for s in (FORMATS[f].write_suffixes if writing else FORMATS[f].read_suffixes))
    return tuple(dict.fromkeys(found))


def checked(name: str, formats: tuple[str, ...], doing: str = "") -> str:
    """``name`` if it is one of ``formats``, else an :class:`InputError` listing them."""
    if name not in formats:
        raise InputError(f"unknown format {name!r}{doing}; choose one of {', '.join(formats)}")
    return name
