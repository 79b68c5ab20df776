"""Readers: camera poses from the files other tools write, one module per format.

Each reader module has ``parse(text, name, *, repair=False, axes=None, pick=None) -> Keyframes``
and puts the poses into a :class:`~camlie.keyframes.Keyframes` once, in the file's own camera axes
(each module's docstring states its conventions: axes, order, times, field of view), checked as
keyframe files are. :func:`load` reads a file, finds its format (:func:`detect`) unless told, and
keeps a range of the poses and every K-th of them (a dense SLAM trajectory is far too many keys):
``pick`` (a :data:`~camlie.readers._common.Pick`) chooses them from the file's rows before any
check. The syntax of the whole file is checked (a line that is not a pose at all refuses it); the
values of the poses kept are (a rotation, finite numbers, increasing times).

========================  ====================================================  ==========
name                      file                                                  axes
========================  ====================================================  ==========
``keys``                  camlie keyframe file (YAML or JSON)                   its own
``tum``                   TUM RGB-D ``timestamp tx ty tz qx qy qz qw``          opencv [1]
``kitti``                 KITTI odometry, 3x4 per line                          opencv
``colmap``                COLMAP ``images.txt`` (+ ``cameras.txt`` beside it)   opencv
``nerf``                  NeRF / instant-ngp / nerfstudio ``transforms.json``   opengl
``nerfstudio``            nerfstudio ``camera_path.json``, its ``camera_path``  opengl
``nerfstudio-keyframes``  nerfstudio ``camera_path.json``, its ``keyframes``    opengl
``euroc``                 EuRoC / ASL pose CSV (``#timestamp, p_RS_R_x, ...``)  opencv [1]
``csv``                   camlie's CSV output                                   opengl [1]
``json``                  camlie's JSON output                                  its own
========================  ====================================================  ==========

[1] The format does not say; ``axes=`` (``--in-axes``) overrides the default, and the header of
a TUM or CSV file that camlie wrote (``# camlie ... camera axes opencv``), which says.
"""

from __future__ import annotations

import importlib
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from camlie.errors import CamlieWarning, InputError, option, warnings_named
from camlie.export import NAMES  # the file names that say their format, for reading as for writing
from camlie.keyframes import Keyframes
from camlie.load import Source, read_text
from camlie.readers._common import Pick

READERS: dict[str, tuple[str, str]] = {
    "keys": ("camlie.readers.keys", "parse"),
    "tum": ("camlie.readers.tum", "parse"),
    "kitti": ("camlie.readers.kitti", "parse"),
    "colmap": ("camlie.readers.colmap", "parse"),
    "nerf": ("camlie.readers.nerf", "parse"),
    "nerfstudio": ("camlie.readers.nerfstudio", "parse"),
    "nerfstudio-keyframes": ("camlie.readers.nerfstudio", "parse_keyframes"),
    "euroc": ("camlie.readers.euroc", "parse"),
    "csv": ("camlie.readers.csv", "parse"),
    "json": ("camlie.readers.json", "parse"),
}
"""Format name (``--from``) -> (module, parse function)."""

SUFFIXES = {".tum": "tum", ".kitti": "kitti", ".csv": "csv", ".yaml": "keys", ".yml": "keys"}
"""File extensions that say their format (``.txt`` and ``.json`` do not: the content does)."""

_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_INTEGER = re.compile(r"^[-+]?\d+$")


def detect(name: str, text: str) -> str:
    """The reader for a file: from its name where that is unambiguous (:data:`NAMES`,
    ``transforms_*.json``, :data:`SUFFIXES`; a ``.csv`` with an EuRoC header is ``euroc``), else
    from its content. Raises :class:`InputError` when neither tells."""
    path = Path(name)
    lower = path.name.lower()
    if lower in NAMES:
        return NAMES[lower]
    if lower.startswith("transforms_") and lower.endswith(".json"):
        return "nerf"  # the NeRF synthetic scenes' transforms_train.json, _val, _test
    if path.suffix.lower() in SUFFIXES:
        named = SUFFIXES[path.suffix.lower()]
        return "euroc" if named == "csv" and _is_euroc(text) else named
    try:
        found = _from_content(text)
    except InputError as error:
        raise error.with_source(name) from None
    if found is None:
        raise InputError(
            f"cannot tell the format from the name or the content; pass {option('format', where='load')} "
            f"with one of {', '.join(READERS)}", name)
    return found


def _from_content(text: str) -> str | None:
    stripped = text.lstrip()
    if stripped[:1] in ("{", "["):
        if re.search(r'"camera_path"\s*:', text):
            return "nerfstudio"
        if re.search(r'"transform_matrix"\s*:', text):
            return "nerf"
        if re.search(r'"camlie"\s*:', text) and re.search(r'"frames"\s*:', text):
            return "json"
        if re.search(r'"keyframes"\s*:', text):
            return "keys"
        return None
    head = text[:4096]
    if _is_euroc(head):
        return "euroc"
    if "Image list with two lines of data per image" in head or "IMAGE_ID, QW, QX, QY, QZ" in head:
        return "colmap"
    if "Camera list with one line of data per camera" in head:
        raise InputError("is COLMAP's cameras.txt, which has no poses; read the images.txt beside it (its field of view comes from this file)")
    first = next((line.strip() for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")), None)
    if first is None:
        return None
    if "," in first:
        header = {column.strip().lower() for column in first.split(",")}
        if {"time", "x", "y", "z", "qx", "qy", "qz", "qw"} <= header:
            return "csv"
    parts = first.split()
    if parts and all(_NUMBER.match(p) for p in parts):
        return {8: "tum", 12: "kitti"}.get(len(parts))
    if len(parts) >= 10 and _INTEGER.match(parts[0]) and _INTEGER.match(parts[8]) and all(_NUMBER.match(p) for p in parts[1:8]):
        return "colmap"
    if re.search(r"^keyframes\s*:", text, re.MULTILINE):
        return "keys"
    return None


def _is_euroc(text: str) -> bool:
    from camlie.readers.euroc import is_euroc  # imported here: most inputs are not CSV

    return is_euroc(text)


def parse(
    text: str, name: str = "<keys>", format: str | None = None, *, repair: bool = False,
    axes: str | None = None, cameras: str | None = None, cameras_name: str = "cameras.txt", order: str = "name",
    pick: Pick | None = None,
) -> Keyframes:
    """Keys from the text of a file in ``format`` (default: :func:`detect`). ``axes`` gives the
    camera axes of a format that does not say (tum, euroc, csv); ``cameras`` is the text of a COLMAP
    ``cameras.txt``, for the field of view; ``order="file"`` keeps a transforms.json's frames in
    file order rather than sorted by ``file_path`` (see :mod:`camlie.readers.nerf`); ``pick``
    chooses the poses to keep (see :data:`~camlie.readers._common.Pick`)."""
    fmt = detect(name, text) if format is None else format
    if fmt not in READERS:
        raise InputError(f"unknown format {fmt!r} to read; choose one of {', '.join(READERS)}")
    if axes is not None:
        from camlie.axes import AXES

        if axes not in AXES:
            raise InputError(f"unknown axes {axes!r}; choose one of {', '.join(AXES)}")
    module_name, function = READERS[fmt]
    reader = getattr(importlib.import_module(module_name), function)
    if fmt == "colmap":
        return reader(text, name, repair=repair, axes=axes, cameras=cameras, cameras_name=cameras_name, pick=pick)
    if fmt == "nerf":
        return reader(text, name, repair=repair, axes=axes, order=order, pick=pick)
    if order != "name":
        warnings.warn(f"{name}: {option('order', order)} is for a transforms.json's frames; a {fmt} file is read in its own order",
                      CamlieWarning, stacklevel=3)
    return reader(text, name, repair=repair, axes=axes, pick=pick)


def load(
    source: Source,
    format: str | None = None,
    *,
    repair: bool = False,
    max_bytes: int | None = None,
    every: int | None = None,
    select: slice | str | None = None,
    axes: str | None = None,
    order: str = "name",
    dataparser: str | Path | tuple[Any, float] | None = None,
    dataparser_inverse: bool = False,
) -> Keyframes:
    """Read keys from ``source`` (a path, ``"-"`` for standard input, or an open file) in ``format``
    (a name in :data:`READERS`; default: :func:`detect`), keeping the poses in ``select`` and every
    ``every``-th of those (see :func:`indices`). They are picked from the file's poses (in the
    reader's order) before any check, so a bad pose that is not kept does not refuse the file;
    messages still name the file's own lines and keys.

    A COLMAP ``images.txt`` read from a path takes the field of view from the ``cameras.txt``
    beside it, if there is one. ``repair`` projects near-rotations onto SO(3) with a warning;
    ``max_bytes`` limits the size of the file (default :data:`camlie.load.MAX_BYTES`); ``axes``
    and ``order`` are as in :func:`parse`. ``dataparser`` (a nerfstudio ``dataparser_transforms.json``,
    or its ``(4x4 transform, scale)``) moves the keys into the world nerfstudio trained and renders
    in, or with ``dataparser_inverse`` back out of it (:mod:`camlie.readers.dataparser`). Every problem is an :class:`InputError` naming the file, and the line
    or key and the field.
    """
    name, text = read_text(source, max_bytes)
    try:
        pick = picker(every=every, select=select)
    except InputError as error:
        raise error.with_source(name) from None
    fmt = detect(name, text) if format is None else format
    cameras, cameras_name = None, "cameras.txt"
    if fmt == "colmap" and isinstance(source, (str, Path)) and str(source) != "-":
        beside = Path(source).with_name("cameras.txt")
        if beside.is_file() and beside.resolve() != Path(source).resolve():
            cameras_name, cameras = read_text(beside, max_bytes)
    with warnings_named(name, cameras_name):
        try:  # every error names the file, also those of checks that do not know its name
            keys = parse(text, name, fmt, repair=repair, axes=axes, cameras=cameras, cameras_name=cameras_name, order=order, pick=pick)
        except InputError as error:
            raise error.with_source(name) from None
    if dataparser is None:
        if dataparser_inverse:
            raise InputError(f"{option('dataparser_inverse')} undoes a {option('dataparser')}; give the file too")
        return keys
    from camlie.readers import dataparser as world

    transform = world.read(dataparser) if isinstance(dataparser, (str, Path)) else world.checked(dataparser)
    return world.apply(keys, transform, inverse=dataparser_inverse)


def picker(*, every: int | None = None, select: slice | str | None = None) -> Pick | None:
    """The :data:`~camlie.readers._common.Pick` of ``select`` and ``every`` (see :func:`indices`),
    or ``None`` to keep every pose. The options are checked at once, before any file is read."""
    if every is None and select is None:
        return None
    if select is not None:
        _slice(select)
    _check_every(every)
    return lambda n: indices(n, every=every, select=select)


def subsample(keys: Keyframes, *, every: int | None = None, select: slice | str | None = None) -> Keyframes:
    """The keys in ``select``, then every ``every``-th of those (see :func:`indices`), for keys
    already built. Times, fov and the rest follow their keys (:meth:`Keyframes.select`)."""
    index = indices(len(keys), every=every, select=select)
    return keys if len(index) == len(keys) else keys.select(index)


def indices(n: int, *, every: int | None = None, select: slice | str | None = None) -> np.ndarray:
    """The indices of ``n`` poses in ``select`` (a slice, or ``"START:STOP"`` with poses numbered
    from 0, negative from the end, either end optional), then every ``every``-th of those, always
    keeping the last one selected so that the path ends where the trajectory does."""
    index = np.arange(n)
    if select is not None:
        index = index[_slice(select)]
        if len(index) < 2:
            raise InputError(f"{option('select', _shown(select))} keeps {len(index)} of the {n} poses (numbered from 0); a camera path needs at least 2")
    _check_every(every)
    if every is not None and len(index):
        picked = index[:: int(every)]
        index = picked if picked[-1] == index[-1] else np.append(picked, index[-1])
    return index


def _check_every(every: Any) -> None:
    if every is not None and (isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1):
        raise InputError(f"{option('every')} must be a whole number of at least 1, not {every!r}")


def _slice(select: slice | str) -> slice:
    if isinstance(select, slice):
        if select.step is not None and select.step <= 0:
            raise InputError(f"{option('select')} must keep the poses in order (a positive step), not {_shown(select)}")
        return select
    match = re.fullmatch(r"\s*([-+]?\d{1,18})?\s*:\s*([-+]?\d{1,18})?\s*", select) if isinstance(select, str) else None
    if match is None:
        raise InputError(f"{option('select')} takes START:STOP (keys numbered from 0; e.g. 100:500, :500, -200:), not {select!r}")
    start, stop = (None if g is None else int(g) for g in match.groups())
    return slice(start, stop)


def _shown(select: Any) -> str:
    if isinstance(select, slice):
        text = f"{'' if select.start is None else select.start}:{'' if select.stop is None else select.stop}"
        return text + (f":{select.step}" if select.step is not None else "")
    return str(select)


read_keyframes = load
"""``camlie.read_keyframes``: :func:`load` under the name the package exports."""
