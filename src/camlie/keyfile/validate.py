"""A parsed keyframe document checked against the schema, and the schema's verdict in camlie's words.

:func:`validate_document` takes the fast path of :mod:`camlie.keyfile.plain` when the document is
plainly valid, else the pydantic models of :mod:`camlie.keyfile.schema`, whose errors
:func:`validation_problems` says in camlie's words (not pydantic's), naming the keyframe and the
field, with a "did you mean" for an unknown field at any depth.
"""

from __future__ import annotations

from typing import Any

from camlie.errors import InputError, Problem, shown_names, shown_value
from camlie.keyfile.parse import HOLDS
from camlie.keyfile.plain import EULER_ORDER_RULE


def validate_document(data: Any, name: str | None = None) -> Any:
    """A parsed document checked against the schema: through :mod:`camlie.keyfile.plain` when it is plainly
    valid, else through the pydantic models, whose errors become an :class:`InputError`."""
    from camlie.keyfile import plain

    document = plain.read(data)
    if document is not None:
        return document
    from pydantic import ValidationError

    from camlie.keyfile.schema import KeyframeFile

    try:
        return KeyframeFile.model_validate(data)
    except ValidationError as error:
        raise InputError(validation_problems(error), name) from None
    except RecursionError:
        raise InputError("the document is nested too deeply to be a keyframe file", name) from None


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
            return f"is missing; {HOLDS}"
        required = [f for f, info in _fields(loc[:-1]).items() if info.is_required()]
        return f"is missing; {parent} needs {shown_names(required)}"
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
        if name == "hfov":
            return f"is {_g(value)} degrees; a horizontal field of view lies between 0 and 180 degrees, both excluded"
        if name == "fov":
            return f"is {_g(value)} degrees; a vertical field of view lies between 0 and 180 degrees, both excluded"
        if name == "hold":
            return f"is {_g(value)} seconds; a hold is how long the camera rests there, 0 or more"
        return f"is {_g(value)}; it must be {_BOUNDS[kind][1]} {limit}"
    if kind == "literal_error":
        yaml_word = " (YAML reads a bare yes, no, on or off as true or false: write the name)" if isinstance(value, bool) else ""
        return f"is {shown_value(value)}{yaml_word}; choose {ctx['expected']}"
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

    from camlie.keyfile.schema import KeyframeFile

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


def _typed(value: Any) -> str:
    return f"{type(value).__name__} {shown_value(value)}"


def _g(value: Any) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else shown_value(value)


def _close_match(word: str, candidates: list[str]) -> str | None:
    import difflib

    match = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return match[0] if match else None

