"""The fast path for well-formed keyframe documents, without pydantic.

Building pydantic's models costs about 80 ms at every start of the CLI, more than the rest of
``camlie interp`` on a small file. Most files are plainly valid, so :func:`read` accepts exactly
the documents whose every field has the plain, expected form (numbers as JSON numbers, matrices
as lists, no nulls) and that pass the rules of :mod:`camlie.keyfile.schema`; it returns ``None`` for
anything else, and the caller validates that with the pydantic models, which give the messages.

So this module never decides that a document is wrong, and what it accepts the models accept
with the same values: ``tests/test_plain.py`` checks that on generated documents. A field added to
the schema and not here only makes documents that use it take the pydantic path.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

from camlie.choices import EASE_CURVES, INTERPOLATIONS, LENS_FIELDS, OVERSHOOTS
from camlie.sources import finite

_TOP = {"$schema", "axes", "up", "sensor", "keyframes"}
_VECTORS = ("position", "rotvec", "look_at", "up", "focus_target", "dolly_zoom")
_MATRICES = {"extrinsic": 4, "pose": 4, "rotation": 3}
_SCALARS = ("time", "fov", "hold", "focal_length", "hfov", "focus_distance", "fstop", "roll")
_NAMES = {"ease_curve": EASE_CURVES, "interpolation": (*INTERPOLATIONS, "hold"), "overshoot": OVERSHOOTS}
"""The per-key fields that take a name, and the names (as :mod:`camlie.keyfile.schema` has them)."""
KEY_FIELDS = {*_SCALARS, "quaternion", "euler", "steady", "ease_in", "ease_out", *_NAMES, *_VECTORS, *_MATRICES}
FOCUS_FIELDS = ("focus_distance", "focus_target")
"""The ways a key gives its focus; at most one per key (and the same on every key)."""
_POSITIVE = ("focal_length", "focus_distance", "fstop")
_ANGLES = ("fov", "hfov")
ORIENTATIONS = ("quaternion", "euler", "rotvec", "rotation", "look_at")
"""The ways a key with a ``position`` gives its orientation; exactly one per key (here, where both
this fast path and the pydantic models of :mod:`camlie.keyfile.schema` read it)."""


EULER_ORDER = r"^([xyz]{1,3}|[XYZ]{1,3})$"
"""An Euler ``order``: 1 to 3 axes, all lower case (extrinsic) or all upper case (intrinsic)."""
EULER_ORDER_RULE = ("give 1 to 3 of the axes x, y, z, all lower case (extrinsic) "
                    "or all upper case (intrinsic), neighbours different: e.g. 'xyz' or 'ZYX'")
"""The rule of :data:`EULER_ORDER` and :func:`euler_problem` in words, for messages."""


def euler_problem(order: str, angles: int) -> str | None:
    """What is wrong with Euler angles given as ``angles`` numbers about the axes of ``order``
    (already matching :data:`EULER_ORDER`), or ``None``: the one statement of the Euler-order
    rule, used by this fast path and by :class:`camlie.keyfile.schema.Euler`."""
    if len(order) != angles:
        return f"order '{order}' has {len(order)} axes but {angles} angles are given"
    if re.search(r"(.)\1", order.lower()):
        return f"order '{order}' repeats an axis twice in a row; neighbouring axes must differ"
    return None


class _Defer(Exception):
    """Not plainly valid: let the pydantic models judge."""


def read(data: Any) -> SimpleNamespace | None:
    """The document as the attributes the models would give it, or ``None`` to defer to them."""
    try:
        return _document(data)
    except _Defer:
        return None


def _document(data: Any) -> SimpleNamespace:
    if type(data) is not dict or not data.keys() <= _TOP:
        raise _Defer
    schema = data.get("$schema")
    axes = data.get("axes", "opengl")
    if (schema is not None and type(schema) is not str) or axes not in ("opengl", "opencv"):
        raise _Defer
    up = _vector(data["up"]) if "up" in data else (0.0, 1.0, 0.0)
    sensor = data.get("sensor")
    if sensor is not None:
        if type(sensor) is not list or len(sensor) != 2:
            raise _Defer
        sensor = (_number(sensor[0]), _number(sensor[1]))
        if min(sensor) <= 0.0:
            raise _Defer
    keys = data.get("keyframes")
    if type(keys) is not list or len(keys) < 2:
        raise _Defer
    return SimpleNamespace(axes=axes, up=up, sensor=sensor, keyframes=_keys(keys))


def _keys(keys: list[Any]) -> list[SimpleNamespace]:
    """Each key's fields converted; the rules on which fields a key has are checked once per set
    of field names (a file of many keys has few)."""
    plans: dict[tuple[str, ...], tuple[tuple[str, Callable[[Any], Any]], ...]] = {}
    out = []
    for key in keys:
        if type(key) is not dict:
            raise _Defer
        names = tuple(key)
        plan = plans.get(names)
        if plan is None:
            plan = plans[names] = _plan(names)
        fields: dict[str, Any] = dict.fromkeys(KEY_FIELDS)
        for name, convert in plan:
            fields[name] = convert(key[name])
        hold = fields["hold"]
        angles = [fields[name] for name in _ANGLES if fields[name] is not None]
        positive = [fields[name] for name in _POSITIVE if fields[name] is not None]
        if (hold is not None and hold < 0.0) or any(not 0.0 < a < 180.0 for a in angles) or any(not p > 0.0 for p in positive):
            raise _Defer
        out.append(SimpleNamespace(**fields))
    return out


def _plan(names: tuple[str, ...]) -> tuple[tuple[str, Callable[[Any], Any]], ...]:
    """How to convert the fields of a key with these field names, or :class:`_Defer` when a key
    with them is not plainly valid: one pose (a matrix, or a position with at most one orientation),
    and ``up`` only with ``look_at``."""
    given = set(names)
    if not given <= KEY_FIELDS:
        raise _Defer
    orientations = len(given & set(ORIENTATIONS))
    matrices = len(given & {"extrinsic", "pose"})
    plain_pose = matrices == 1 and orientations == 0 and "position" not in given
    plain_position = matrices == 0 and orientations <= 1 and "position" in given
    if not (plain_pose or plain_position) or ("up" in given and "look_at" not in given):
        raise _Defer
    if len(given & set(LENS_FIELDS)) > 1 or len(given & set(FOCUS_FIELDS)) > 1:
        raise _Defer
    return tuple((name, _CONVERT[name]) for name in names)


def _flag(value: Any) -> bool:
    if type(value) is not bool:
        raise _Defer
    return value


def _ease(value: Any) -> float | str:
    if type(value) is str and value in EASE_CURVES:
        return value
    number = _number(value)
    if not 0.0 <= number <= 1.0:
        raise _Defer
    return number


def _name(choices: tuple[str, ...], value: Any) -> str:
    if type(value) is not str or value not in choices:
        raise _Defer
    return value


def _quaternion(value: Any) -> SimpleNamespace:
    if type(value) is not dict or value.keys() != {"x", "y", "z", "w"}:
        raise _Defer
    return SimpleNamespace(**{c: _number(value[c]) for c in "xyzw"})


_EXACT = 2**53
"""Integers below this in size are floats exactly."""


def _number(value: Any) -> float:
    if type(value) is float and value - value == 0.0:  # finite (inf - inf and nan - nan are nan)
        return value
    if type(value) is int and -_EXACT < value < _EXACT:  # the common small integer, e.g. 0
        return float(value)
    number = finite(value) if type(value) is int else None
    if number is None:
        raise _Defer
    return number


def _vector(value: Any) -> tuple[float, ...]:
    if type(value) is not list or len(value) != 3:
        raise _Defer
    x, y, z = value
    if type(x) is float and type(y) is float and type(z) is float and x - x + y - y + z - z == 0.0:
        return x, y, z  # the common case, checked at once
    return _number(x), _number(y), _number(z)


def _matrix(value: Any, n: int) -> tuple[float, ...]:
    if type(value) is not list:
        raise _Defer
    if len(value) == n and all(type(row) is list and len(row) == n for row in value):
        return tuple(_number(x) for row in value for x in row)
    if len(value) == n * n:
        return tuple(_number(x) for x in value)
    raise _Defer


def _euler(value: Any) -> SimpleNamespace:
    if type(value) is not dict or not {"angles", "order"} <= value.keys() <= {"angles", "order", "degrees"}:
        raise _Defer
    angles, order, degrees = value["angles"], value["order"], value.get("degrees", True)
    if (type(angles) is not list or type(order) is not str or type(degrees) is not bool
            or not re.match(EULER_ORDER, order) or euler_problem(order, len(angles)) is not None):
        raise _Defer
    return SimpleNamespace(angles=[_number(a) for a in angles], order=order, degrees=degrees)


_CONVERT: dict[str, Callable[[Any], Any]] = {
    **{name: _vector for name in _VECTORS}, **{name: functools.partial(_matrix, n=n) for name, n in _MATRICES.items()},
    "quaternion": _quaternion, "euler": _euler, "steady": _flag, **{name: _number for name in _SCALARS},
    "ease_in": _ease, "ease_out": _ease, **{name: functools.partial(_name, choices) for name, choices in _NAMES.items()}}
"""The conversion of each field of a key."""
