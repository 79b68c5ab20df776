"""Reading keyframe files (YAML or JSON) safely: a size limit, bounded alias expansion, clear errors.

Hostile input is refused before it costs time or memory: a file over ``max_bytes`` is not read
past the limit; YAML aliases that would expand the document far beyond its own size (an alias
"bomb") and recursive aliases are refused before validation walks them; nesting deeper than the
parsers allow is an error, not a crash.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import IO, Any

from camlie.errors import InputError, Problem
from camlie.keyframes import Keyframes

MAX_BYTES = 64 * 1024 * 1024
"""Default size limit of a keyframe file (``--max-bytes`` raises it)."""
ALIAS_ALLOWANCE = 100_000
"""How many values YAML aliases may add to a document beyond twice its own size."""

Source = str | Path | IO[str] | IO[bytes]


def load_keyframes(source: Source, *, repair: bool = False, max_bytes: int | None = None) -> Keyframes:
    """Read and check a keyframe file: a path, ``"-"`` for standard input, or an open file.

    The format (YAML or JSON) comes from the file name's extension, else from the content.
    ``repair=True`` projects near-rotations onto SO(3) with a warning instead of refusing them;
    ``max_bytes`` (default ``MAX_BYTES``) is the size limit.
    Raises :class:`camlie.errors.InputError` naming the file, keyframe and field of each problem.
    """
    name, text = read_text(source, max_bytes)
    return parse_keyframes(text, name, repair=repair)


def parse_keyframes(text: str, name: str = "<keyframes>", *, repair: bool = False) -> Keyframes:
    """Parse keyframe-file text (YAML or JSON, detected from ``name`` or the content)."""
    document = validate_document(parse_document(text, name), name)
    try:
        return Keyframes.from_document(document, repair=repair)
    except InputError as error:
        raise error.with_source(name) from None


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
            f"is larger than the {_size(max_bytes)} limit for keyframe files; pass --max-bytes "
            "(max_bytes=) to raise it", name)
    if isinstance(data, str):
        return name, data
    try:
        return name, data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InputError(f"is not UTF-8 text (byte {error.start}); keyframe files are YAML or JSON text", name) from None


def parse_document(text: str, name: str) -> Any:
    """The JSON or YAML document in ``text``, with its aliases checked."""
    suffix = Path(name).suffix.lower()
    as_json = suffix == ".json" or (suffix not in (".yaml", ".yml") and text.lstrip()[:1] in ("{", "["))
    try:
        if as_json:
            return json.loads(text)
        return _load_yaml(text, name)
    except RecursionError:
        raise InputError("is nested too deeply to be a keyframe file", name) from None
    except json.JSONDecodeError as error:
        raise InputError(f"is not valid JSON: {error.msg} at line {error.lineno}, column {error.colno}", name) from None
    except ValueError as error:  # an integer of thousands of digits, past Python's conversion limit
        raise InputError(f"holds a number camlie cannot read ({error})", name) from None


def _load_yaml(text: str, name: str) -> Any:
    import yaml

    loader_class = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    loader = loader_class(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise InputError("is empty; a keyframe file holds 'keyframes:' with at least 2 keys", name)
        if "*" in text:  # an alias is written '*name'; without one there is nothing to expand
            _check_aliases(node, name)
        return loader.construct_document(node)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(error, "problem", None) or str(error)
        raise InputError(f"is not valid YAML: {problem}{where}", name) from None
    finally:
        loader.dispose()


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
    """Problems, by keyframe and field, from a pydantic ``ValidationError`` on a KeyframeFile."""
    from camlie.schema import Keyframe, KeyframeFile

    problems = []
    seen: set[tuple[Any, ...]] = set()
    for item in error.errors(include_url=False):
        loc = item["loc"]
        key = loc[1] if len(loc) > 1 and loc[0] == "keyframes" and isinstance(loc[1], int) else None
        rest = [str(x) for x in (loc[2:] if key is not None else loc)]
        field = ".".join(rest) if rest else None
        message = item["msg"].removeprefix("Value error, ")
        if item["type"] == "extra_forbidden":
            fields = Keyframe.model_fields if key is not None and len(rest) == 1 else KeyframeFile.model_fields if key is None and len(rest) == 1 else {}
            message = "is not a field of " + ("a keyframe" if key is not None else "this object")
            suggestion = _close_match(rest[-1], list(fields))
            if suggestion:
                message += f"; did you mean '{suggestion}'?"
            elif fields:
                message += " (known: " + ", ".join(f for f in fields if not f.endswith("_")) + ")"
        elif item["type"] == "string_pattern_mismatch" and rest[-1:] == ["order"]:
            message = (f"is {item['input']!r}; give 1 to 3 of the axes x, y, z, all lower case (extrinsic) "
                       "or all upper case (intrinsic), neighbours different: e.g. 'xyz' or 'ZYX'")
        elif item["type"] == "model_type":
            what = "a keyframe" if key is not None else "a keyframe file" if not rest else f"'{rest[-1]}'"
            message = f"should be a mapping of fields for {what}, not {type(item['input']).__name__} {_short(item['input'])}"
        elif item["type"] == "missing" and field == "keyframes":
            message = "is missing; a keyframe file holds 'keyframes:' with at least 2 keys"
        elif item["type"] == "too_short" and field == "keyframes":
            message = f"has {len(item['input'])} key(s); a camera path needs at least 2"
        marker = (key, field, message)
        if marker not in seen:
            seen.add(marker)
            problems.append(Problem(message, key, field))
    return problems


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _close_match(word: str, candidates: list[str]) -> str | None:
    import difflib

    match = difflib.get_close_matches(word, candidates, n=1, cutoff=0.6)
    return match[0] if match else None


def _size(n: int) -> str:
    return f"{n / 1024 / 1024:g} MiB" if n >= 1024 * 1024 else f"{n:,} bytes"
