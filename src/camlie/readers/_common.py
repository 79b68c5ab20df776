"""Shared by the readers: numeric lines with their line numbers, JSON values checked by type,
quaternions checked once, and errors that name the line.

A reader builds its :class:`~camlie.keyframes.Keyframes` inside :func:`keyed_by_lines`, which
re-labels the problems the keyframe checks find (keyframe ``k``) with the line ``k`` came from, so
an error names the file, the line and the field.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from camlie import formats
from camlie.choices import PATH_CHANNELS
from camlie.errors import CamlieWarning, InputError, KeyWarning, Problem, option, shown_value
from camlie.keyframes import QUATERNION_NORM_WARN, check_poses, roll_rotations
from camlie.sources import finite


Pick = Callable[[int], np.ndarray]
"""How a reader is told which poses to keep: given the number of poses the file holds (in the
reader's own order: COLMAP's by name), the indices to keep, increasing. A reader applies it to the
raw rows before it checks their values or builds the :class:`Keyframes`, and names the file's own
lines and key numbers in its messages (:func:`camlie.readers._common.keyed_by_lines`)."""


def picked(pick: Pick | None, n: int, name: str) -> np.ndarray:
    """The indices of the rows to keep of the ``n`` of file ``name`` (all of them without a ``pick``)."""
    if pick is None:
        return np.arange(n)
    try:
        return np.asarray(pick(n), dtype=int)
    except InputError as error:
        raise error.with_source(name) from None


def unrepeated(times: np.ndarray, labels: np.ndarray, name: str, unit: str = "line") -> np.ndarray:
    """Which rows to keep of a trajectory whose ``times`` may repeat: a row whose time equals the
    previous row's is dropped, with one warning naming the file and the ``labels`` (line numbers)
    of the rows dropped. Tools that resample or merge trajectories write such rows (EuRoC
    converted by evo repeats 4 stamps with slightly different poses); times that go backwards are
    left for the keyframe checks to refuse."""
    repeat = np.concatenate([[False], np.diff(times) == 0])
    if np.any(repeat):
        dropped = labels[repeat]
        shown = ", ".join(str(n) for n in dropped[:8]) + (f" (+{len(dropped) - 8} more)" if len(dropped) > 8 else "")
        one = len(dropped) == 1
        warnings.warn(
            f"{name}: {unit}{'' if one else 's'} {shown} repeat{'s' if one else ''} the timestamp of the {unit} before; "
            f"kept the first pose of each", CamlieWarning, stacklevel=3)
    return ~repeat


def data_lines(text: str, comment: str = "#") -> Iterator[tuple[int, str]]:
    """``(line number, stripped line)`` of the lines that are neither blank nor comments (1-based)."""
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if line and not line.startswith(comment):
            yield number, line


def numeric_rows(
    lines: list[tuple[int, str]], fields: list[str], what: str, separator: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The numbers of ``lines`` as an ``(N, len(fields))`` array, and the line numbers ``(N,)``.

    Every line must hold exactly ``len(fields)`` numbers split by ``separator`` (whitespace by
    default); ``what`` says what a line should look like, for the messages. Problems name the
    key (the line's index among data lines), the field and the line.
    """
    width = len(fields)
    flat: list[str] = []
    problems: list[Problem] = []
    for k, (number, line) in enumerate(lines):
        parts = line.split(separator)
        if len(parts) != width:
            hint = " (commas? this format separates numbers by spaces)" if separator is None and "," in line else ""
            problems.append(Problem(f"line {number}: has {len(parts)} values, not {width}{hint}; {what}", k))
            continue
        flat.extend(parts)
    values: np.ndarray | None = None
    if not problems:
        try:
            values = np.array(flat, dtype=float).reshape(len(lines), width)
        except ValueError:
            pass
    if values is None:
        values = np.zeros((len(lines), width))
        for k, (number, line) in enumerate(lines):
            parts = line.split(separator)
            if len(parts) != width:
                continue
            for j, part in enumerate(parts):
                try:
                    values[k, j] = float(part)
                except ValueError:
                    problems.append(Problem(f"line {number}: {shown_value(part.strip())} is not a number; {what}", k, fields[j]))
    if problems:
        raise InputError(problems)
    return values, np.array([number for number, _ in lines], dtype=int)


def unit_quaternions(q: np.ndarray, field: str, where: Callable[[int], str], name: str) -> np.ndarray:
    """Quaternions ``(N, 4)`` normalised; a zero one is an error, norms off 1 by more than
    ``QUATERNION_NORM_WARN`` give one warning (naming file ``name`` and the first such key, located
    by ``where``), as keyframe files do."""
    scale = np.abs(q).max(axis=1)
    with np.errstate(invalid="ignore"):  # scaled first, so that a norm of 1e300 does not overflow
        unit = np.linalg.norm(q / np.where(scale > 0, scale, 1.0)[:, None], axis=1)
    with np.errstate(over="ignore"):
        norms = unit * scale
    zero = np.flatnonzero(~(np.isfinite(scale) & np.isfinite(unit) & (norms >= 1e-12)))
    if len(zero):
        raise InputError([Problem(f"{where(int(k))}: the quaternion is zero (or not finite); a rotation needs a unit quaternion", int(k), field) for k in zero])
    off = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_NORM_WARN)
    if len(off):
        k = int(off[0])
        more = f" and {len(off) - 1} more" if len(off) > 1 else ""
        warnings.warn(f"{name}: {where(k)}{more}: quaternion norm is {norms[k]:.6g}, not 1; normalised", CamlieWarning, stacklevel=3)
    return q / np.where(scale > 0, scale, 1.0)[:, None] / unit[:, None]


@contextmanager
def keyed_by_lines(name: str, lines: np.ndarray | None = None, keys: np.ndarray | None = None) -> Iterator[None]:
    """Re-raise an :class:`InputError` from inside with ``name`` as its source, and re-issue the
    :class:`~camlie.errors.KeyWarning` s from inside naming ``name``: where ``lines`` maps key ``k``
    to a line number, "line N" is added to the problems of key ``k``; where ``keys`` maps key ``k``
    to the file's own key number (the keys were picked from the file's), ``k`` becomes that."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield
    except InputError as error:
        raise InputError([_relabel(p, lines, keys) for p in error.problems], error.source or name) from None
    finally:
        _reissue(caught, name, lines, keys)


def _reissue(caught: list[warnings.WarningMessage], name: str, lines: np.ndarray | None, keys: np.ndarray | None) -> None:
    for w in caught:
        message = w.message
        if isinstance(message, KeyWarning) and message.source is None:
            message = type(message)(_relabel(message.problem, lines, keys), name)
        warnings.warn_explicit(message, w.category, w.filename, w.lineno, source=w.source)


def _relabel(problem: Problem, lines: np.ndarray | None, keys: np.ndarray | None) -> Problem:
    k = problem.key
    if k is None or not 0 <= k < len(lines if lines is not None else keys if keys is not None else ()):
        return problem
    message = problem.message
    if lines is not None and not message.startswith("line "):
        message = f"line {lines[k]}: {message}"
    return Problem(message, int(keys[k]) if keys is not None else k, problem.field)


def check_axes(axes: str | None, format: str, own: str) -> None:
    """Formats with a camera-axes convention of their own refuse another one."""
    if axes is not None and axes != own:
        raise InputError(
            f"a {format} file is in {own} camera axes, not {axes}; {option('axes', where='load')} is only for formats "
            f"that do not say ({', '.join(f.name for f in formats.RECORDS if f.reader and f.axes and not f.fixed_axes)})")


_DECLARED = re.compile(r"^#.*\bcamera axes (opengl|opencv)\b", re.MULTILINE)


def declared_axes(text: str) -> str | None:
    """The camera axes a comment near the top of ``text`` declares (camlie's CSV and TUM outputs
    start with ``# camlie VERSION METHOD path, camera axes AXES``), or ``None``."""
    found = _DECLARED.search(text[:4096])
    return found.group(1) if found else None


def rigid(matrices: np.ndarray, field: str, repair: bool) -> np.ndarray:
    """``(K, 4, 4)`` matrices checked as rigid transforms (``repair`` projects near-rotations)."""
    problems, fixed = check_poses(matrices, field, repair=repair)
    if problems:
        raise InputError(problems)
    return fixed


def plain_array(values: list[Any], shape: tuple[int, ...]) -> np.ndarray | None:
    """``values`` as one float array ``(len(values), *shape)`` when each is plainly numbers of that
    shape (the common case, checked at numpy's speed), else ``None``: the caller's item-by-item
    path then says what is wrong."""
    try:
        array = np.array(values)
    except (ValueError, TypeError, OverflowError, RecursionError):  # ragged, or too deep
        return None
    if array.dtype.kind not in "fi" or array.shape != (len(values), *shape):
        return None
    return array.astype(float)


def natural_key(name: str) -> tuple[tuple[int, int, str], ...]:
    """Sort key comparing digit runs as numbers (``frame_2`` < ``frame_10``): by their length
    without leading zeros, then digit by digit."""
    parts = re.split(r"([0-9]+)", name)  # odd items are the digit runs
    return tuple((0, len(part.lstrip("0")), part.lstrip("0")) if i % 2 else (1, 0, part) for i, part in enumerate(parts) if part)


def is_number(value: Any) -> bool:
    """Whether ``value`` is a number a float can hold (an int or float, not a bool; ``nan`` and
    ``inf`` are numbers here, which the keyframe checks refuse by name; an integer of 400 digits
    is not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        float(value)
    except OverflowError:
        return False
    return True


def number(value: Any, where: str, key: int | None, field: str, positive: bool = False) -> float:
    """``value`` as a finite float (and > 0 if ``positive``), else an :class:`InputError`."""
    result = finite(value)
    if result is None or (positive and not result > 0):
        need = "a positive number" if positive else "a finite number"
        raise InputError([Problem(f"{where}should be {need}, not {shown_value(value)}", key, field)])
    return result


def matrix(value: Any, where: str, key: int | None, field: str) -> np.ndarray:
    """A 4x4 matrix from JSON: 16 numbers (row-major), or 4 (or 3, the bottom row implied) rows of 4."""
    if isinstance(value, list):
        rows = value if len(value) in (3, 4) and all(isinstance(row, list) and len(row) == 4 for row in value) else None
        flat = value if len(value) == 16 else [x for row in rows for x in row] if rows is not None else None
        if flat is not None and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in flat):
            big = next((i for i, x in enumerate(flat) if not is_number(x)), None)
            if big is not None:
                raise InputError([Problem(f"{where}entry ({big // 4}, {big % 4}) is {shown_value(flat[big])}", key, field)])
            array = np.array(flat, dtype=float).reshape(-1, 4)
            return array if len(array) == 4 else np.vstack([array, [0.0, 0.0, 0.0, 1.0]])
    raise InputError([Problem(f"{where}should be a 4x4 matrix (4 rows of 4 numbers, or 16 numbers), not {shown_value(value)}", key, field)])


def mapping(value: Any, what: str, key: int | None = None, field: str | None = None) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise InputError([Problem(f"should be {what} (a JSON object), not {type(value).__name__} {shown_value(value)}", key, field)])
    return value




def path_channels(columns: dict[str, np.ndarray], poses: np.ndarray, axes: str) -> tuple[np.ndarray, dict[str, Any]]:
    """Keys' channels from the columns of a camlie path that it has (by :data:`PATH_CHANNELS`
    name), and ``poses`` with their roll taken off (a frame's pose includes its roll; the key keeps
    it as ``roll``, so that interpolating the keys rolls them back): the lens as ``fov`` (vertical
    degrees, whatever the aspect), or as ``focal_length`` where there is no ``fov``."""
    found: dict[str, Any] = {name: columns[name] for name in PATH_CHANNELS if name in columns}
    if "fov" in found:
        found.pop("focal_length", None)
    if "roll" in found:
        poses = poses.copy()
        poses[:, :3, :3] = poses[:, :3, :3] @ roll_rotations(-found["roll"], axes)
    return poses, found
