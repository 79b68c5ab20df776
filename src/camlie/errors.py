"""What camlie reports to its users: input errors (the CLI's exit code 2) and warnings.

Messages name options as the caller spells them (:func:`option`): the library's parameters
(``speed="constant"``) by default, the command line's flags (``--speed constant``) while the CLI
runs a command under :func:`spelled_as_flags`. Warnings raised while a file is read start with the
file's name, as its errors do (:func:`warnings_named`).
"""

from __future__ import annotations

import errno
import math
import warnings
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

_FLAGS: ContextVar[Mapping[str, str] | None] = ContextVar("camlie_flags", default=None)
"""Library parameter name (or ``"function.name"``) -> command-line flag, while the CLI runs."""


def option(name: str, value: object = None, *, where: str | None = None) -> str:
    """Option ``name`` (a library parameter) with ``value``, as the caller spells it.

    In the library: ``speed="constant"``, ``loop=True``, ``frames=5``, or the bare name when
    ``value`` is None. Under the CLI (:func:`spelled_as_flags`): its flag, from the CLI's table
    (``where.name`` first, for a parameter whose flag depends on the function, such as ``axes`` of
    reading and of writing), else ``--name`` with ``-`` for ``_``; then the value (none for a
    switch, ``value=True``): ``--speed constant``, ``--loop``, ``-n 5``. A table entry
    ``name=value`` is a switch that sets that value (``order=file`` -> ``--file-order``).
    """
    flags = _FLAGS.get()
    if flags is None:
        if value is None:
            return name
        return f'{name}="{value}"' if isinstance(value, str) else f"{name}={_number(value)}"
    switch = flags.get(f"{name}={value}")
    if switch:
        return switch
    flag = flags.get(f"{where}.{name}") if where else None
    flag = flag or flags.get(name) or "--" + name.replace("_", "-")
    return flag if value is None or value is True else f"{flag} {_number(value)}"


def _number(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


@contextmanager
def spelled_as_flags(flags: Mapping[str, str]) -> Iterator[None]:
    """Within this block :func:`option` names options by their command-line ``flags``."""
    token = _FLAGS.set(flags)
    try:
        yield
    finally:
        _FLAGS.reset(token)


_FIRST_FRAME: ContextVar[int] = ContextVar("camlie_first_frame", default=0)
"""The number, in the whole path, of the first frame being evaluated (a chunk's start)."""


def frame_number(index: int) -> int:
    """Frame ``index`` of the times being evaluated as the whole path numbers it, for a message:
    the index itself, or under :func:`frames_from` counted from that chunk's first frame."""
    return _FIRST_FRAME.get() + int(index)


@contextmanager
def frames_from(first: int) -> Iterator[None]:
    """Within this block the frames evaluated are the path's frames ``first``, ``first + 1``, ...
    (a chunk of a long path, :class:`camlie.path.PathFrames`): messages number them so."""
    token = _FIRST_FRAME.set(first)
    try:
        yield
    finally:
        _FIRST_FRAME.reset(token)


@contextmanager
def warnings_named(source: str, *others: str) -> Iterator[None]:
    """Within this block, a :class:`CamlieWarning` that does not start with the name of ``source``
    (or of one of the ``others`` it reads, such as the cameras.txt beside an images.txt) gets
    ``source`` as a prefix (``keys.yaml: keyframe 3, field 'fov': ...``); other warnings pass
    unchanged."""
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            yield
    finally:  # also when an error follows: the warnings came first
        for item in caught:
            message = item.message
            if isinstance(message, CamlieWarning) and not str(message).startswith(tuple(f"{s}:" for s in (source, *others))):
                message = item.category(f"{source}: {message}")
            warnings.warn_explicit(message, item.category, item.filename, item.lineno, source=item.source)


FULL_DISK = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
"""A full disk, a quota or a file size limit: the machine, not the input (the CLI's exit 1, said as such)."""


class CamlieWarning(UserWarning):
    """Something in the input or the result that a user should know of; the output is still written."""


class NotRigidWarning(CamlieWarning):
    """A path whose poses are not rigid (``method="linear"``, the paper's baseline): its rotation
    blocks shrink and shear between the keys. Filter it by this class (``warnings.simplefilter(
    "ignore", NotRigidWarning)``) where non-rigid poses are the point, as in a comparison."""


class CamlieNotice(CamlieWarning):
    """Not a problem, but a choice camlie made that the user should hear of (frames re-ordered, lens
    details a format cannot carry); the CLI prints it as a ``note:`` on standard error."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input: where it is (keyframe index, field) and what would fix it."""

    message: str
    key: int | None = None
    field: str | None = None

    def where(self) -> str:
        parts = [f"keyframe {self.key}" if self.key is not None else "", f"field '{self.field}'" if self.field else ""]
        return ", ".join(p for p in parts if p)

    def __str__(self) -> str:
        where = self.where()
        return f"{where}: {self.message}" if where else self.message


class InputError(ValueError):
    """Bad input or usage: a keyframe file that fails validation, an impossible option combination.

    ``source`` names the file (or ``<stdin>``); ``problems`` lists every problem found, each with
    its keyframe index and field where it has them.
    """

    def __init__(self, problems: list[Problem] | str, source: str | None = None) -> None:
        self.problems = [Problem(problems)] if isinstance(problems, str) else list(problems)
        self.source = source
        super().__init__(str(self))

    def with_source(self, source: str) -> "InputError":
        return self if self.source else InputError(self.problems, source)

    def __str__(self) -> str:
        head = f"{self.source}: " if self.source else ""
        if len(self.problems) == 1:
            return head + str(self.problems[0])
        lines = [f"{head}{len(self.problems)} problems"]
        shown = self.problems[:MAX_SHOWN]
        lines += [f"  {p}" for p in shown]
        if len(self.problems) > MAX_SHOWN:
            lines.append(f"  ... and {len(self.problems) - MAX_SHOWN} more")
        return "\n".join(lines)


MAX_SHOWN = 20


class KeyWarning(CamlieWarning):
    """A warning about one keyframe's field, held as a :class:`Problem`; ``source`` names the file.

    The keyframe checks do not know the file: a reader re-issues the warning with its ``source``
    and the line the keyframe came from (:func:`camlie.readers._common.keyed_by_lines`)."""

    def __init__(self, problem: Problem | str, source: str | None = None) -> None:
        self.problem = Problem(problem) if isinstance(problem, str) else problem
        self.source = source
        super().__init__(f"{source}: {problem}" if source else str(problem))


class ProjectedWarning(KeyWarning):
    """A key's rotation was off orthonormal by more than rounding explains and was projected onto
    the nearest rotation (within :data:`camlie.keyframes.ORTHONORMAL_TOL`, or by ``repair``):
    filter it by this class, e.g. to make it an error where a file must hold rotations as written."""


def shown_time(seconds: float) -> str:
    """A time in seconds as its shortest exact decimal (``repr``), so that two different times never
    print alike (``1403715572.2121432``, where ``:g`` gives ``1.40372e+09`` for every key of a TUM file)."""
    text = repr(float(seconds))
    return text[:-2] if text.endswith(".0") else text


def shown_span(first: float, last: float) -> str:
    """``"first to last s"`` with three significant digits of the span's length, both ends to the
    same decimals (``0 to 13.3 s``; a TUM capture ``1403715572.2 to 1403715600.1 s``), for reprs."""
    length = abs(float(last) - float(first))
    decimals = min(max(2 - math.floor(math.log10(length)), 0), 9) if 0 < length < math.inf else 3
    ends = (f"{float(t):.{decimals}f}" for t in (first, last))
    return " to ".join(e.rstrip("0").rstrip(".") if "." in e else e for e in ends) + " s"


def shown_tags(fov: object, size: tuple[int, int] | None) -> list[str]:
    """The optional parts of a repr: ``fov`` when there is one, ``size 1280x720`` when known."""
    return (["fov"] if fov is not None else []) + ([f"size {size[0]}x{size[1]}"] if size is not None else [])


def shown_value(value: object, most: int = 40) -> str:
    """A value from a file for a message: its ``repr``, cut to ``most`` characters; an integer too
    large for a float (400 digits, say) as how many digits it has."""
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            try:
                digits = str(len(str(abs(value))))
            except ValueError:  # past Python's limit on converting integers to text
                digits = f"about {int(value.bit_length() * 0.30103) + 1}"
            return f"an integer of {digits} digits, too large for a floating-point number"
    text = repr(value)
    return text if len(text) <= most else text[: most - 3] + "..."


def shown_names(names: Iterable[str], conj: str = "and") -> str:
    """Field names quoted and joined for a message: ``'a'``, ``'a' and 'b'``, ``'a', 'b' or 'c'``."""
    quoted = [f"'{n}'" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + f" {conj} " + quoted[-1]
