"""Reading keyframe files (YAML or JSON) safely: a size limit, bounded alias expansion, clear errors.

Hostile input is refused before it costs time or memory: a file over ``max_bytes`` is not read
past the limit; YAML aliases that would expand the document far beyond its own size (an alias
"bomb") and recursive aliases are refused before validation walks them; nesting deeper than the
parsers allow is an error, not a crash.

Each failure is reported as what it is: a YAML or JSON syntax error with its line and column (and
PyYAML's own account of it), an empty file, an alias bomb, a document nested too deeply, a value the
parsers cannot convert; and a schema problem in camlie's words (not pydantic's), naming the keyframe
and the field, with a "did you mean" for an unknown field at any depth.

A validated document becomes :class:`~camlie.keyframes.Keyframes` here
(:func:`keyframes_from_document`): the keys grouped by how they give their pose, each group checked
and converted in one vectorised step, then the likely mistakes of :mod:`camlie.mistakes` said. The
value type knows nothing of the file's document.
"""

from __future__ import annotations

import functools
import json
import re
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

import numpy as np

from camlie import mistakes, se3, so3
from camlie.errors import InputError, Problem, option, shown_value
from camlie.keyframes import Keyframes, check_poses, orientations, poses_checked
from camlie.plain import EULER_ORDER_RULE

MAX_BYTES = 64 * 1024 * 1024
"""Default size limit of a keyframe file (``--max-bytes`` raises it)."""
ALIAS_ALLOWANCE = 100_000
"""How many values YAML aliases may add to a document beyond twice its own size."""

Source = str | Path | IO[str] | IO[bytes]


def keyframes_from_document(document: Any, *, repair: bool = False) -> Keyframes:
    """Keys from a keyframe document: a dict as read from YAML or JSON (checked with
    :func:`validate_document`), or a validated one (a :class:`camlie.schema.KeyframeFile`).
    ``repair`` projects near-rotations onto SO(3) with a warning; warns of likely mistakes (:mod:`camlie.mistakes`)."""
    if isinstance(document, dict):
        document = validate_document(document)
    return _from_document(document, repair)


def validate_document(data: Any, name: str | None = None) -> Any:
    """A parsed document checked against the schema: through :mod:`camlie.plain` when it is plainly
    valid, else through the pydantic models, whose errors become an :class:`InputError`."""
    from camlie import plain

    document = plain.read(data)
    if document is not None:
        return document
    from pydantic import ValidationError

    from camlie.schema import KeyframeFile

    try:
        return KeyframeFile.model_validate(data)
    except ValidationError as error:
        raise InputError(validation_problems(error), name) from None
    except RecursionError:
        raise InputError("the document is nested too deeply to be a keyframe file", name) from None


def read_text(source: Source, max_bytes: int | None = None) -> tuple[str, str]:
    """``(name, text)`` of a path, ``"-"`` (standard input) or an open file, refusing more than
    ``max_bytes`` (default ``MAX_BYTES``)."""
    max_bytes = MAX_BYTES if max_bytes is None else max_bytes
    if isinstance(source, (str, Path)) and str(source) == "-":
        name, stream = "<stdin>", sys.stdin.buffer
        data = stream.read(max_bytes + 1)
    elif isinstance(source, (str, Path)):
        name = str(source)
        try:
            with open(source, "rb") as handle:
                data = handle.read(max_bytes + 1)
        except FileNotFoundError:
            raise InputError("no such file", name) from None
        except IsADirectoryError:
            raise InputError("is a directory, not a keyframe file", name) from None
        except OSError as error:
            raise InputError(f"cannot be read: {error.strerror}", name) from None
    else:
        name = getattr(source, "name", "<stream>")
        data = source.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise InputError(
            f"is larger than the {_size(max_bytes)} limit for keyframe files; pass {option('max_bytes')} "
            "to raise it", name)
    if isinstance(data, str):
        return name, data
    try:
        return name, data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InputError(f"is not UTF-8 text (byte {error.start}); keyframe files are YAML or JSON text", name) from None


def parse_document(text: str, name: str) -> Any:
    """The JSON or YAML document in ``text``, with its aliases checked."""
    if not text.strip():
        raise InputError(f"is empty; {_HOLDS}", name)
    suffix = Path(name).suffix.lower()
    as_json = suffix == ".json" or (suffix not in (".yaml", ".yml") and text.lstrip()[:1] in ("{", "["))
    if as_json:
        return parse_json(text, name, f"a keyframe file; {_HOLDS}")
    try:
        return _load_yaml(text, name)
    except InputError:  # camlie's own verdict (a ValueError too): pass it on as it is
        raise
    except RecursionError:
        raise InputError(f"is nested too deeply to be a keyframe file; {_HOLDS}", name) from None
    except ValueError as error:  # a value YAML cannot convert: a huge integer, a bad date
        raise _unreadable(error, name) from None


def parse_json(text: str, name: str, what: str = "a camera file") -> Any:
    """The JSON document in ``text``, every failure an :class:`InputError`: a syntax error with its
    line and column, a document nested too deeply to be ``what``, a value Python cannot convert.
    Every JSON file camlie reads (keyframe files and the readers' formats) goes through here."""
    try:
        return json.loads(text)
    except RecursionError:
        raise InputError(f"is nested too deeply to be {what}", name) from None
    except json.JSONDecodeError as error:
        raise InputError(f"is not valid JSON: {error.msg} at line {error.lineno}, column {error.colno}", name) from None
    except ValueError as error:  # an integer of more digits than Python converts
        raise _unreadable(error, name) from None


def _unreadable(error: ValueError, name: str) -> InputError:
    """A value JSON or YAML cannot convert (a huge integer, a bad date), in camlie's words."""
    if "integer string conversion" in str(error):
        return InputError(f"holds an integer of more than {sys.get_int_max_str_digits():,} digits, "
                          "which is not a number camlie can read", name)
    return InputError(f"holds a value camlie cannot read ({error})", name)


_HOLDS = "a keyframe file holds 'keyframes:' with at least 2 keys"


EXPONENT_FLOAT = r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"
"""Numbers such as ``1e-3``: floats in YAML 1.2 and JSON, text under YAML 1.1's rules (which PyYAML
follows, and which need a dot, ``1.0e-3``). camlie's loader reads them as numbers."""


@functools.cache
def _loader_class() -> Any:
    """PyYAML's safe loader (its C version where present) that also reads :data:`EXPONENT_FLOAT` numbers."""
    import yaml

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]  # PyYAML's classes are untyped
        pass

    Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(EXPONENT_FLOAT), list("-+.0123456789"))
    return Loader


def _load_yaml(text: str, name: str) -> Any:
    import yaml

    loader = _loader_class()(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise InputError(f"is empty (comments only); {_HOLDS}", name)
        if "*" in text:  # an alias is written '*name'; without one there is nothing to expand
            _check_aliases(node, name)
        return loader.construct_document(node)
    except yaml.YAMLError as error:
        raise InputError(_yaml_problem(error), name) from None
    finally:
        loader.dispose()


def _yaml_problem(error: Any) -> str:
    """PyYAML's own account of a syntax error, with its line and column (from 1)."""
    problem = getattr(error, "problem", None) or str(error)
    where = _mark(getattr(error, "problem_mark", None))
    if "nesting depth" in problem:  # libyaml's limit; the pure-Python parser raises RecursionError
        return f"is nested too deeply to be a keyframe file (past the YAML parser's limit{where}); {_HOLDS}"
    context = getattr(error, "context", None)
    if context:
        problem += f" ({context}{_mark(getattr(error, 'context_mark', None))})"
    return f"is not valid YAML{where}: {problem}"


def _mark(mark: Any) -> str:
    return f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""


def _check_aliases(root: Any, name: str) -> None:
    """Refuse a YAML node graph whose aliases expand it far beyond its size, or that refers to itself.

    Expanded sizes are counted on the node graph (each distinct node once, with memoisation), so the
    check costs time linear in the file however large the expansion would be.
    """
    import yaml

    expanded: dict[int, int] = {}
    distinct = 0
    stack: list[tuple[Any, bool]] = [(root, False)]
    open_nodes: set[int] = set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_nodes.discard(key)
            children = _children(node, yaml)
            expanded[key] = 1 + sum(expanded[id(c)] for c in children)
            continue
        if key in expanded:
            continue
        if key in open_nodes:
            raise InputError("has a YAML alias that refers to itself (a recursive document)", name)
        distinct += 1
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((child, False) for child in _children(node, yaml) if id(child) not in expanded)
    limit = 2 * distinct + ALIAS_ALLOWANCE
    if expanded[id(root)] > limit:
        raise InputError(
            f"uses YAML aliases that expand {distinct:,} values into {expanded[id(root)]:,} "
            "(an alias bomb?); write the values out, or use fewer aliases", name)


def _children(node: Any, yaml: Any) -> list[Any]:
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return []


def validation_problems(error: Any) -> list[Problem]:
    """Problems, by keyframe and field, in camlie's words, from a pydantic ``ValidationError`` on
    a KeyframeFile: an unknown field gets a "did you mean" from the fields of the object it is in
    (nested ones too: ``quaternion: {qx: ...}``), and a required field is not reported missing
    when an unknown one is its likely misspelling."""
    items = error.errors(include_url=False)
    suggested = {(item["loc"][:-1], _close_match(str(item["loc"][-1]), list(_fields(item["loc"][:-1]))))
                 for item in items if item["type"] == "extra_forbidden"}
    problems = []
    seen: set[tuple[Any, ...]] = set()
    for item in items:
        loc = item["loc"]
        if item["type"] == "missing" and (loc[:-1], loc[-1]) in suggested:
            continue
        key = loc[1] if len(loc) > 1 and loc[0] == "keyframes" and isinstance(loc[1], int) else None
        rest = [str(x) for x in (loc[2:] if key is not None else loc)]
        field = ".".join(rest) if rest else None
        message = _in_our_words(item, loc, key, rest)
        marker = (key, field, message)
        if marker not in seen:
            seen.add(marker)
            problems.append(Problem(message, key, field))
    return problems


def _in_our_words(item: dict[str, Any], loc: tuple[Any, ...], key: int | None, rest: list[str]) -> str:
    """One pydantic error as camlie says it (pydantic's wording only for kinds not foreseen)."""
    kind, ctx, value = item["type"], item.get("ctx") or {}, item.get("input")
    name = rest[-1] if rest else None
    parent = _what(loc[:-1], key)
    if kind == "value_error":
        return item["msg"].removeprefix("Value error, ")
    if kind == "extra_forbidden":
        fields = _fields(loc[:-1])
        message = f"is not a field of {parent}"
        suggestion = _close_match(str(name), list(fields))
        if suggestion:
            return message + f"; did you mean '{suggestion}'?"
        return message + (" (known: " + ", ".join(f for f in fields if not f.endswith("_")) + ")" if fields else "")
    if kind == "missing":
        if name == "keyframes" and key is None:
            return f"is missing; {_HOLDS}"
        required = [f for f, info in _fields(loc[:-1]).items() if info.is_required()]
        return f"is missing; {parent} needs {_listed(required)}"
    if kind == "string_pattern_mismatch" and name == "order":
        return f"is {value!r}; {EULER_ORDER_RULE}"
    if kind == "model_type":
        what = "a keyframe" if key is not None and len(rest) == 0 else "a keyframe file" if not rest else f"'{name}'"
        return f"should be a mapping of fields for {what}, not {_typed(value)}{_EXAMPLES.get(str(name), '')}"
    if kind == "too_short" and name == "keyframes" and key is None:
        return f"has {ctx.get('actual_length', 'fewer than 2')} key(s); a camera path needs at least 2"
    if kind in ("too_short", "too_long"):
        bound = f"at least {ctx['min_length']}" if kind == "too_short" else f"at most {ctx['max_length']}"
        need = "one angle per axis of 'order'" if name == "angles" else f"{bound} entries"
        return f"has {ctx['actual_length']} entries; give {need} ({bound})"
    if kind in _BOUNDS:
        limit = ctx[_BOUNDS[kind][0]]
        if name == "fov":
            return f"is {_g(value)} degrees; a vertical field of view lies between 0 and 180 degrees, both excluded"
        if name == "hold":
            return f"is {_g(value)} seconds; a hold is how long the camera rests there, 0 or more"
        return f"is {_g(value)}; it must be {_BOUNDS[kind][1]} {limit}"
    if kind == "literal_error":
        return f"is {shown_value(value)}; choose {ctx['expected']}"
    if kind in _TYPES:
        return f"should be {_TYPES[kind]}, not {_typed(value)}"
    return f"{item['msg'][:1].lower()}{item['msg'][1:]}"


_EXAMPLES = {"quaternion": "; write it by component, {x: 0, y: 0, z: 0, w: 1}, so that no one has to guess the order",
             "euler": "; e.g. {angles: [0, 90, 0], order: xyz}"}
_BOUNDS = {"greater_than": ("gt", "greater than"), "greater_than_equal": ("ge", "at least"),
           "less_than": ("lt", "less than"), "less_than_equal": ("le", "at most")}
_TYPES = {"string_type": "text (a string)", "list_type": "a list", "bool_type": "true or false",
          "bool_parsing": "true or false", "tuple_type": "a list", "dict_type": "a mapping of fields"}


def _fields(loc: tuple[Any, ...]) -> dict[str, Any]:
    """The fields (pydantic ``FieldInfo`` by name) of the object at ``loc`` in a keyframe file;
    empty where ``loc`` is not an object of the schema."""
    import typing

    from pydantic import BaseModel

    from camlie.schema import KeyframeFile

    model: Any = KeyframeFile
    for part in loc:
        if isinstance(part, int):
            continue
        info = model.model_fields.get(part) if model is not None else None
        if info is None:
            info = next((f for f in model.model_fields.values() if f.alias == part), None) if model is not None else None
        model = None
        pending = [] if info is None else [info.annotation]
        while pending:
            candidate = pending.pop()
            if isinstance(candidate, type) and issubclass(candidate, BaseModel):
                model = candidate
                break
            pending.extend(typing.get_args(candidate))
    return dict(model.model_fields) if model is not None else {}


def _what(loc: tuple[Any, ...], key: int | None) -> str:
    if not loc:
        return "a keyframe file"
    if key is not None and len(loc) == 2:
        return "a keyframe"
    return f"'{loc[-1]}'"


def _listed(names: list[str]) -> str:
    quoted = [f"'{n}'" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]


def _typed(value: Any) -> str:
    return f"{type(value).__name__} {shown_value(value)}"


def _g(value: Any) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else shown_value(value)


def _close_match(word: str, candidates: list[str]) -> str | None:
    import difflib

    match = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return match[0] if match else None


def _size(n: int) -> str:
    return f"{n / 1024 / 1024:g} MiB" if n >= 1024 * 1024 else f"{n:,} bytes"


# ---------------------------------------------------------------------------------------------
# A validated document to Keyframes


def _all_or_none(values: list[Any], name: str, what: str) -> list[Problem]:
    missing = [k for k, v in enumerate(values) if v is None]
    if 0 < len(missing) < len(values):
        have = [k for k, v in enumerate(values) if v is not None]
        return [Problem(
            f"{_keys(have)} {'has' if len(have) == 1 else 'have'} '{name}' but {_keys(missing)} "
            f"{'does' if len(missing) == 1 else 'do'} not; {what}", missing[0], name)]
    return []


def _keys(keys: Iterable[int], most: int = 8) -> str:
    keys = list(keys)
    text = ", ".join(str(k) for k in keys[:most])
    return ("keyframe " if len(keys) == 1 else "keyframes ") + text + (f" (+{len(keys) - most} more)" if len(keys) > most else "")


def _from_document(doc: Any, repair: bool) -> Keyframes:
    """Build keys from a validated document: group keys by how they give their pose, check and
    convert each group in one vectorised step, then put the poses back in key order."""
    keys = doc.keyframes
    n = len(keys)
    problems = _all_or_none([k.time for k in keys], "time", "give every key a time, or none")
    problems += _all_or_none([k.fov for k in keys], "fov", "give every key a field of view, or none")
    world_up = np.array(doc.up)
    if np.linalg.norm(world_up) < 1e-12:
        problems.append(Problem("is the zero vector; the world up needs a direction", field="up"))
        world_up = np.array([0.0, 1.0, 0.0])

    groups: dict[str, list[int]] = {}
    for k, key in enumerate(keys):
        kind = next((name for name in _KINDS if getattr(key, name) is not None), "position")
        groups.setdefault(kind, []).append(k)

    poses = np.empty((n, 4, 4))
    targets = np.full((n, 3), np.nan)
    for kind, members in groups.items():
        idx = np.array(members)
        if kind in ("extrinsic", "pose"):
            mats = np.array([getattr(keys[k], kind) for k in members]).reshape(-1, 4, 4)
            found, mats = check_poses(mats, kind, idx, repair)
            problems += found
            poses[idx] = se3.inverse(mats) if kind == "extrinsic" else mats
            continue
        positions = np.array([keys[k].position for k in members])
        own_up = None
        if kind == "quaternion":
            value = np.array([[keys[k].quaternion.x, keys[k].quaternion.y, keys[k].quaternion.z, keys[k].quaternion.w] for k in members])
        elif kind == "euler":
            kind, value = "rotation", np.empty((len(members), 3, 3))
            by_order: dict[tuple[str, bool], list[int]] = {}
            for i, k in enumerate(members):
                by_order.setdefault((keys[k].euler.order, keys[k].euler.degrees), []).append(i)
            for (order, degrees), rows in by_order.items():
                value[rows] = so3.from_euler(order, np.array([keys[members[i]].euler.angles for i in rows]), degrees)
        elif kind == "position":
            value = None
        else:
            value = np.array([getattr(keys[k], kind) for k in members])
            if kind == "look_at":
                own_up = np.array([(np.nan,) * 3 if keys[k].up is None else keys[k].up for k in members])
                targets[idx] = value
        rotations, found = orientations(kind, value, positions, idx, world_up, own_up, doc.axes, repair)
        problems += found
        poses[idx] = se3.compose(rotations, positions)

    if problems:
        raise InputError(sorted(problems, key=lambda p: -1 if p.key is None else p.key))
    column = lambda name: None if getattr(keys[0], name) is None else np.array([getattr(k, name) for k in keys])  # noqa: E731
    times, fov = column("time"), column("fov")
    mistakes.warn(keys, groups, poses, times, fov)
    holds = np.array([k.hold or 0.0 for k in keys]) if any(k.hold for k in keys) else None
    composed = np.array(sorted(k for kind, members in groups.items() if kind not in ("extrinsic", "pose") for k in members), dtype=int)
    if len(composed):  # the matrix keys were checked above; the poses composed from the others here, once
        found = check_poses(poses[composed], "pose", composed)[0]
        if found:
            raise InputError(found)
    with poses_checked():  # so Keyframes does not check them again
        return Keyframes(
            poses=poses, times=times, fov=fov, axes=doc.axes, up=world_up,
            targets=targets if "look_at" in groups else None, holds=holds,
            oriented=np.array([k.position is None or any(getattr(k, o) is not None for o in _KINDS[2:]) for k in keys]) if "position" in groups else None,
        )


_KINDS = ("extrinsic", "pose", "quaternion", "euler", "rotvec", "rotation", "look_at")
"""How a key gives its pose, in the order they are looked for; a bare ``position`` has none."""
