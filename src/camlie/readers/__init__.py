"""Readers: camera poses from the files other tools write, one module per format.

Each reader module has ``parse(text, name, *, repair=False, axes=None, pick=None) -> Keyframes``
(glTF's takes the file's bytes, and its folder for the ``.bin`` files beside it: the formats whose
record :attr:`~camlie.formats.Format.reads_bytes`) and puts the poses into a
:class:`~camlie.keyframes.Keyframes` once, in the file's own camera axes
(each module's docstring states its conventions: axes, order, times, field of view), checked as
keyframe files are. :func:`read_keyframes` (``camlie.read_keyframes``, the one way to read keys;
also ``camlie.readers.load``) reads a file, a stream or a string, finds its format (:func:`detect`) unless told, and
keeps a range of the poses and every K-th of them (a dense SLAM trajectory is far too many keys):
``pick`` (a :data:`~camlie.readers._common.Pick`) chooses them from the file's rows before any
check. The syntax of the whole file is checked (a line that is not a pose at all refuses it); the
values of the poses kept are (a rotation, finite numbers, increasing times).

The formats, their readers, names, suffixes and camera axes are the records of
:mod:`camlie.formats` (the README's Formats table lists them); each reader module's docstring
states the rest. Where a format does not say its camera axes (tum, euroc, csv), ``axes=``
(``--in-axes``) overrides the record's, and so does the header of a TUM or CSV file that camlie
wrote (``# camlie ... camera axes opencv``), which says.
"""

from __future__ import annotations

import importlib
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from camlie import formats
from camlie.errors import CamlieNotice, CamlieWarning, InputError, option, warnings_named
from camlie.keyframes import Keyframes
from camlie.sources import Source, decoded, read_data, read_text
from camlie.readers._common import Pick

READERS = formats.READERS
"""The formats read (``--from``): those of :data:`camlie.formats.FORMATS` with a reader."""


def detect(name: str, data: str | bytes) -> str:
    """The reader for a file: from its name where that says (the formats' :attr:`~camlie.formats.Format.names`,
    then their read suffixes; where several formats share a suffix, the first whose content says so,
    else the last: a ``.csv`` with an EuRoC header is ``euroc``), else from its content ``data``
    (its text, or its bytes), each format's :mod:`~camlie.readers.sniff` predicate in registry order.
    Raises :class:`InputError` when neither tells."""
    return _detected(_Content(name, data))


def _detected(content: _Content) -> str:
    """:func:`detect` of a file's ``content`` (whose text, once decoded, it keeps for the reader)."""
    name = content.name
    found = formats.named(name, READERS)
    if found is not None:
        return found
    try:
        candidates = formats.by_suffix(name, READERS, writing=False)
        if candidates:
            return next((f for f in candidates[:-1] if content.says(f)), candidates[-1])
        found = next((f.name for f in formats.RECORDS if f.reader and f.sniff and content.says(f.name)), None)
    except InputError as error:
        raise error.with_source(name) from None
    if found is None:
        content.text()  # a file that is not UTF-8 text says so
        raise InputError(
            f"cannot tell the format from the name or the content; pass {option('format', where='load')} "
            f"with one of {', '.join(READERS)}", name)
    return found


class _Content:
    """A file's content for the :mod:`~camlie.readers.sniff` predicates: its bytes for the formats
    read as bytes, its text (decoded once) for the others; a file that is not UTF-8 text is no text format."""

    def __init__(self, name: str, data: str | bytes) -> None:
        self.name, self.data, self._text = name, data, None if isinstance(data, bytes) else data

    def text(self) -> str:
        if self._text is None:
            self._text = decoded(self.data, self.name)
        return self._text

    def says(self, fmt: str) -> bool:
        """Whether format ``fmt``'s content predicate takes this content."""
        from camlie.readers import sniff

        record = formats.get(fmt)
        if record.sniff is None:
            return False
        predicate = getattr(sniff, record.sniff)
        if record.reads_bytes:
            return bool(predicate(self.data.encode("utf-8") if isinstance(self.data, str) else self.data))
        try:
            text = self.text()
        except InputError:
            return False
        return bool(predicate(text))


def parse(
    text: str | bytes, name: str = "<keys>", format: str | None = None, *, repair: bool = False,
    axes: str | None = None, cameras: str | None = None, cameras_name: str = "cameras.txt", order: str = "name",
    pick: Pick | None = None, camera: str | None = None, folder: Path | None = None, max_bytes: int | None = None,
) -> Keyframes:
    """Keys from the content of a file (its text, or its bytes) in ``format`` (default: :func:`detect`).
    ``axes`` gives the camera axes of a format that does not say (tum, euroc, csv); ``cameras`` is the
    text of a COLMAP ``cameras.txt`` (the file a format's record ``reads_beside``), for the field of
    view; ``order="file"`` keeps a transforms.json's frames in file order rather than sorted by
    ``file_path`` (see :mod:`camlie.readers.nerf`); ``pick`` chooses the poses to keep (see
    :data:`~camlie.readers._common.Pick`). For glTF and USD: ``camera`` names the camera to read (see
    :mod:`camlie.readers.gltf`, :mod:`camlie.readers.usd`); for glTF, ``folder`` is where the file's
    relative URIs point (its ``.bin`` files), ``max_bytes`` their size limit."""
    given = _Content(name, text)
    fmt = _detected(given) if format is None else formats.checked(format, READERS, " to read")
    if axes is not None:
        from camlie.axes import AXES

        if axes not in AXES:
            raise InputError(f"unknown axes {axes!r}; choose one of {', '.join(AXES)}")
    record = formats.get(fmt)
    module_name, function = record.reader or ("", "")  # every name in READERS has one
    reader = getattr(importlib.import_module(module_name), function)
    options: dict[str, Any] = {"cameras": cameras, "cameras_name": cameras_name} if record.reads_beside else {}
    if record.file_order:
        options["order"] = order
    elif order != "name":
        warnings.warn(f"{name}: {option('order', order)} is for a transforms.json's frames; a {fmt} file is read in its own order",
                      CamlieWarning, stacklevel=3)
    if record.picks_camera:
        options["camera"] = camera
    elif camera is not None:
        warnings.warn(f"{name}: {option('camera', camera)} picks a camera of a glTF or USD file; a {fmt} file has one path",
                      CamlieWarning, stacklevel=3)
    if record.refers_to_files:
        options |= {"folder": folder, "max_bytes": max_bytes}
    content = (text.encode("utf-8") if isinstance(text, str) else text) if record.reads_bytes else given.text()
    return reader(content, name, repair=repair, axes=axes, pick=pick, **options)


def read_keyframes(
    source: Source | None = None,
    format: str | None = None,
    *,
    text: str | None = None,
    name: str | None = None,
    repair: bool = False,
    max_bytes: int | None = None,
    every: int | None = None,
    select: slice | str | None = None,
    axes: str | None = None,
    order: str = "name",
    camera: str | None = None,
    dataparser: str | Path | tuple[Any, float] | None = None,
    dataparser_inverse: bool = False,
) -> Keyframes:
    """Read keys from ``source`` (a path, ``"-"`` for standard input, or an open text or binary
    file), or from ``text=`` (the document itself, as a string, never taken for a path; ``name``
    is what messages call it, default ``"<text>"``, and its suffix helps :func:`detect`), in
    ``format`` (a name in :data:`READERS`; default: :func:`detect`), keeping the poses in ``select`` and every
    ``every``-th of those (see :func:`indices`). By index, they are picked from the file's poses (in the
    reader's order) before any check, so a bad pose that is not kept does not refuse the file;
    messages still name the file's own lines and keys. By time (``"10s:20s"``), they are picked
    from the keys read, whose times are checked first: every pose of the file is.

    A COLMAP ``images.txt`` read from a path takes the field of view from the ``cameras.txt``
    beside it, if there is one; a ``.gltf`` read from a path takes its ``.bin`` files from beside it.
    ``repair`` projects near-rotations onto SO(3) with a warning;
    ``max_bytes`` limits the size of the file (default :data:`camlie.sources.MAX_BYTES`); ``axes``,
    ``order`` and ``camera`` (which camera of a glTF file) are as in :func:`parse`. ``dataparser`` (a nerfstudio ``dataparser_transforms.json``,
    or its ``(4x4 transform, scale)``) moves the keys into the world nerfstudio trained and renders
    in, or with ``dataparser_inverse`` back out of it (:mod:`camlie.readers.dataparser`). Every problem is an :class:`InputError` naming the file, and the line
    or key and the field.
    """
    if (source is None) == (text is None):
        raise InputError("give one of source (a path, '-' or an open file) and text (the document as a string)")
    if isinstance(source, str) and "\n" in source:
        raise InputError("source is a path, and this one holds line breaks; to read a document held in a string, "
                         "pass it as text= (with name= for the messages)")
    content: str | bytes
    folder = None
    if text is None:
        name, content = read_data(source, max_bytes)  # type: ignore[arg-type]  # source is not None here
        if isinstance(source, (str, Path)) and str(source) != "-":
            folder = Path(source).parent
    else:
        name = "<text>" if name is None else name
        if not isinstance(text, str):
            raise InputError(f"text must be the document as a string, not {type(text).__name__}", name)
        content = text
    try:
        pick = picker(every=every, select=select)
    except InputError as error:
        raise error.with_source(name) from None
    fmt = detect(name, content) if format is None else format
    companion = formats.get(fmt).reads_beside if fmt in READERS else None
    cameras, cameras_name = None, companion or "cameras.txt"
    if companion and isinstance(source, (str, Path)) and str(source) != "-":
        beside = Path(source).with_name(companion)
        if beside.is_file() and beside.resolve() != Path(source).resolve():
            cameras_name, cameras = read_text(beside, max_bytes)
    with warnings_named(name, cameras_name):
        try:  # every error names the file, also those of checks that do not know its name
            keys = parse(content, name, fmt, repair=repair, axes=axes, cameras=cameras, cameras_name=cameras_name, order=order,
                         pick=pick, camera=camera, folder=folder, max_bytes=max_bytes)
        except InputError as error:
            raise error.with_source(name) from None
    notice = formats.get(fmt).notice
    if notice:
        warnings.warn(f"{name}: {notice.format(axes=option('axes', where='load'))}", CamlieNotice, stacklevel=2)
    if pick is None and select is not None:  # by time: from the keys' checked times
        try:
            keys = subsample(keys, every=every, select=select)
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
    or ``None`` to keep every pose, or to pick by time once the keys are read (a ``select`` in
    seconds: :func:`subsample`). The options are checked at once, before any file is read."""
    if every is None and select is None:
        return None
    _check_every(every)
    if select is not None:
        if time_window(select) is not None:
            return None
        _slice(select)
    return lambda n: indices(n, every=every, select=select)


def subsample(keys: Keyframes, *, every: int | None = None, select: slice | str | None = None) -> Keyframes:
    """The keys in ``select``, then every ``every``-th of those (see :func:`indices`), for keys
    already built (a ``select`` by time uses their times). Times, fov and the rest follow their
    keys (:meth:`Keyframes.select`)."""
    index = indices(len(keys), every=every, select=select, times=keys.times)
    return keys if len(index) == len(keys) else keys.select(index)


def indices(n: int, *, every: int | None = None, select: slice | str | None = None, times: np.ndarray | None = None) -> np.ndarray:
    """The indices of ``n`` poses in ``select``, then every ``every``-th of those, always keeping
    the last one selected so that the path ends where the trajectory does. ``select`` is a slice,
    or ``"START:STOP"``: by index, poses numbered from 0, negative from the end; or by time (each
    given end in seconds, ``"10s:20s"``, ``"10.5s:"``, ``":20s"``), the poses whose ``times`` are
    ``START <= t - t_first < STOP`` (a negative end counts back from the last pose's time:
    ``"-5s:"`` is the last 5 seconds); either end optional, STOP excluded."""
    index = np.arange(n)
    if select is not None:
        window = time_window(select)
        index = index[_slice(select)] if window is None else index[_in_window(times, n, window, select)]
        if len(index) < 2:
            numbered = "numbered from 0" if window is None else "in seconds from the first pose's time"
            raise InputError(f"{option('select', _shown(select))} keeps {len(index)} of the {n} poses ({numbered}); a camera path needs at least 2")
    _check_every(every)
    if every is not None and len(index):
        picked = index[:: int(every)]
        index = picked if picked[-1] == index[-1] else np.append(picked, index[-1])
    return index


def _check_every(every: Any) -> None:
    if every is not None and (isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1):
        raise InputError(f"{option('every')} must be a whole number of at least 1, not {every!r}")


_SECONDS = r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*s\s*"
_END = re.compile(rf"{_SECONDS}|\s*")


def time_window(select: slice | str) -> tuple[float | None, float | None] | None:
    """``(START, STOP)`` in seconds (``None`` for an end not given) of a ``select`` by time
    (``"10s:20s"``, ``"10.5s:"``, ``":20s"``, ``"-5s:"``), or ``None`` for one by index. One end in
    seconds and the other an index is an :class:`InputError`."""
    if not isinstance(select, str) or "s" not in select or select.count(":") != 1:
        return None
    ends = [_END.fullmatch(end) for end in select.split(":")]
    if not all(ends):
        raise InputError(f"{option('select')} by time takes STARTs:STOPs in seconds from the first pose's time (e.g. 10s:20s, "
                         f"10.5s:, :20s, -5s:), each given end with its 's', not {select!r}")
    start, stop = (None if m is None or m.group(1) is None else float(m.group(1)) for m in ends)
    return start, stop


def _in_window(times: np.ndarray | None, n: int, window: tuple[float | None, float | None], select: slice | str) -> np.ndarray:
    """Which of ``n`` poses at ``times`` lie in a time ``window`` (see :func:`indices`)."""
    if times is None:
        raise InputError(f"{option('select', select)} selects by time, but these poses have no times; select them by "
                         "index (START:STOP, numbered from 0)")
    since = np.asarray(times, dtype=float) - times[0]
    span = since[-1]
    start, stop = ((None if b is None else span + b if b < 0 else b) for b in window)
    keep = np.ones(n, dtype=bool)
    if start is not None:
        keep &= since >= start
    if stop is not None:
        keep &= since < stop
    return keep


def _slice(select: slice | str) -> slice:
    if isinstance(select, slice):
        if select.step is not None and select.step <= 0:
            raise InputError(f"{option('select')} must keep the poses in order (a positive step), not {_shown(select)}")
        return select
    match = re.fullmatch(r"\s*([-+]?\d{1,18})?\s*:\s*([-+]?\d{1,18})?\s*", select) if isinstance(select, str) else None
    if match is None:
        raise InputError(f"{option('select')} takes START:STOP, by index (keys numbered from 0; e.g. 100:500, :500, -200:) or by time in seconds from the first key's (10s:20s, 10.5s:, :20s), not {select!r}")
    start, stop = (None if g is None else int(g) for g in match.groups())
    return slice(start, stop)


def _shown(select: Any) -> str:
    if isinstance(select, slice):
        text = f"{'' if select.start is None else select.start}:{'' if select.stop is None else select.stop}"
        return text + (f":{select.step}" if select.step is not None else "")
    return str(select)


load = read_keyframes
""":func:`read_keyframes` under the name the CLI and the tests use (``camlie.readers.load``)."""


def load_keyframes(source: Source, *, repair: bool = False, max_bytes: int | None = None) -> Keyframes:
    """Deprecated since 0.3 (0.4 removes it): ``camlie.read_keyframes(source, "keys")``."""
    _deprecated("load_keyframes(source)", 'read_keyframes(source, "keys")')
    return read_keyframes(source, "keys", repair=repair, max_bytes=max_bytes)


def parse_keyframes(text: str, name: str = "<keyframes>", *, repair: bool = False) -> Keyframes:
    """Deprecated since 0.3 (0.4 removes it): ``camlie.read_keyframes(text=text, name=name, format="keys")``."""
    _deprecated("parse_keyframes(text, name)", 'read_keyframes(text=text, name=name, format="keys")')
    return read_keyframes(text=text, name=name, format="keys", repair=repair)


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"camlie.{old} is deprecated and goes in 0.4; use camlie.{new}", DeprecationWarning, stacklevel=3)
