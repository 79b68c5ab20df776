"""The fast path for the plain YAML of keyframe files: one flow collection per key, read as JSON.

PyYAML composes about 100,000 nodes a second, so a file of 100,000 keys took seconds in its
composer alone. The files camlie's examples and docs show have a plain shape::

    up: [0, 1, 0]            # a top-level key and a one-line flow value
    keyframes:               # a top-level key and a block sequence ...
      - {time: 0, position: [5, 1.5, 0], look_at: [0, 0, 0]}   # ... of one-line flow values

:func:`read` turns exactly such text into JSON (bare words quoted, comments dropped) and reads
every value with :func:`json.loads`; it returns ``None`` for anything else (anchors, aliases, tags,
block mappings in the sequence, values over several lines, an escape in a string, a tab...), and
the caller reads that with PyYAML, whose limits and messages apply. So this module never decides
that a document is wrong, and what it accepts, PyYAML reads as the same document: numbers in
JSON's grammar are YAML's too (with :data:`camlie.keyfile.parse.EXPONENT_FLOAT`), bare words are
accepted only where PyYAML's own resolver reads them as text (or as ``true``, ``false``, ``null``,
spelled as JSON spells them). ``tests/test_plain.py`` checks that on generated and tricky text.
It cannot expand aliases (there are none) nor nest deeper than a line's brackets.
"""

from __future__ import annotations

import functools
import json
import re
from collections.abc import Callable

from camlie.keyfile.plain import KEY_FIELDS

_KEY = r"(?:[A-Za-z_$][A-Za-z0-9_$]*|\"[^\"\\\n]*\")"
_LINE = re.compile(
    rf"(?P<blank> *(?:#.*)?)|(?P<item>(?P<indent> *)- +(?P<value>\S.*))|(?P<key>{_KEY}):(?: +(?P<flow>(?!#)\S.*)|(?: +#.*| *))")
"""One line of the plain shape: blank or a comment, an item of the sequence, a top-level key."""
_ASCII_UNPRINTABLE = re.compile("[^\n\x20-\x7e]")
_UNPRINTABLE = "[^\n\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd\U00010000-\U0010ffff]"
"""What YAML does not allow in a file, or reads as a line break (NEL, LS, PS), or as a byte order
mark; and tabs and carriage returns (which JSON reads as spaces): no part of the plain shape.
(Compiled only for a text that is not ASCII: it takes 20 ms, a start-up cost.)"""
_NUMBER = r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?(?![A-Za-z0-9_.+\-])"
_WORDS = re.compile(rf"(\"[^\"\\\n]*\"|{_NUMBER})|'([^'\"\\\n]*)'|(?<![^ ])#.*|([A-Za-z_$][A-Za-z0-9_$]*)(?![A-Za-z0-9_$])(?!:[^ ])")
"""The tokens of a flow value that JSON writes differently: strings and numbers (kept as they are,
so that no word is looked for inside them), single-quoted strings, comments, bare words (not
followed by a colon without a space, where YAML reads one longer word)."""
_FIELDS = (*sorted(KEY_FIELDS), "x", "y", "z", "w", "angles", "order", "degrees")
"""The fields of a key: words :func:`_quick` quotes (as mapping keys) without looking for them."""
_JSON_WORDS = {"true": "tag:yaml.org,2002:bool", "false": "tag:yaml.org,2002:bool", "null": "tag:yaml.org,2002:null"}
_TEXT = "tag:yaml.org,2002:str"
_YAML11_WORDS = (dict.fromkeys("yes Yes YES no No NO true True TRUE false False FALSE on On ON off Off OFF".split(),
                               "tag:yaml.org,2002:bool") | dict.fromkeys(("null", "Null", "NULL"), "tag:yaml.org,2002:null"))
_ENTRY = re.compile(rf"({_KEY}): +([^ #].*)")
"""An item of the sequence that is a one-line block mapping of one key, ``- pose: [[...]]``."""

Resolve = Callable[[str], str]


class _Defer(Exception):
    """Not of the plain shape: let PyYAML read it."""


def word_tag(word: str) -> str:
    """The tag PyYAML's resolver (YAML 1.1) gives the plain scalar ``word``, for the words this
    module asks about (letters, digits, ``_`` and ``$``, not starting with a digit): ``bool`` for
    yes, no, on, off, true and false in their three spellings, ``null`` for null, else ``str``: no
    other implicit type of YAML 1.1 (numbers, dates, ``<<``, ``=``) starts with a letter, ``_`` or
    ``$``. A :data:`Resolve` that needs no PyYAML (``tests/test_flow.py`` checks it against PyYAML's)."""
    return _YAML11_WORDS.get(word, _TEXT)


def read(text: str, resolve: Resolve = word_tag) -> dict[str, object] | None:
    """The document of ``text`` when it has the plain shape, else ``None``. ``resolve(word)`` is
    the YAML tag PyYAML's resolver gives a plain scalar (so the path follows PyYAML's rules)."""
    if "\\" in text or (_ASCII_UNPRINTABLE if text.isascii() else _unprintable()).search(text):
        return None
    try:
        return _document(text, resolve)
    except (_Defer, ValueError, RecursionError):  # json.JSONDecodeError is a ValueError
        return None


@functools.cache
def _unprintable() -> re.Pattern[str]:
    return re.compile(_UNPRINTABLE)


def _document(text: str, resolve: Resolve) -> dict[str, object]:
    entries: list[tuple[str, list[str] | str]] = []  # (key, flow text or the items' flow texts)
    indent: str | None = None
    for line in text.split("\n"):
        match = _LINE.fullmatch(line)
        if match is None:
            raise _Defer
        if match["blank"] is not None:
            continue
        if match["item"] is not None:
            items = entries[-1][1] if entries else None
            if not isinstance(items, list) or (indent is not None and match["indent"] != indent):
                raise _Defer
            indent = match["indent"]
            items.append(match["value"])
        else:
            entries.append((match["key"], match["flow"] if match["flow"] is not None else []))
            indent = None
    if not entries or any(value == [] for _, value in entries):
        raise _Defer  # nothing (PyYAML says what), or a key without a value (null)
    document: dict[str, object] = {}
    for key, value in entries:
        document[_key(key, resolve)] = _values([value], resolve)[0] if isinstance(value, str) else _items(value, resolve)
    return document


def _key(key: str, resolve: Resolve) -> str:
    if not (key.startswith('"') or _is_text(key, resolve)):
        raise _Defer  # a key PyYAML reads as true, false or null
    return json.loads(key) if key.startswith('"') else key


def _items(texts: list[str], resolve: Resolve) -> list[object]:
    """The items of a block sequence: each a flow value, or a one-line block mapping of one key,
    ``- pose: [[...]]``, whose value is read as a flow value of its own (so it must be one whole
    value, as YAML's block context wants) and put in ``{key: value}``."""
    entries = [_ENTRY.fullmatch(t) if t[0] not in "[{" else None for t in texts]
    values = [e[2] if e else t for e, t in zip(entries, texts)]
    items = _quick(values, resolve) or _values(values, resolve)
    for i, entry in enumerate(entries):
        if entry:
            items[i] = {_key(entry[1], resolve): items[i]}
    return items


def _values(texts: list[str], resolve: Resolve) -> list[object]:
    """Each flow text (one a line) as JSON reads it once translated, each on its own."""
    return [json.loads(t) for t in _as_json("\n".join(texts), resolve).split("\n")]


def _quick(texts: list[str], resolve: Resolve) -> list[object] | None:
    """The values of many flow texts in one :func:`json.loads`, when they are of the plainest kind
    (no strings, no comments, bare words only as the fields of :data:`_FIELDS` written ``{field: `` or
    ``, field: ``), else ``None``. Any other bare word stays bare, which JSON refuses; a text that is
    not one whole value shows as a count of values, or of brackets on its line, that does not add up."""
    joined = ",\n".join(texts)
    if any(c in joined for c in "\"'#") or "NaN" in joined or "Infinity" in joined:  # JSON's own words
        return None
    for field in _FIELDS:
        if field in joined and _is_text(field, resolve):
            joined = joined.replace("{" + field + ": ", '{"' + field + '": ').replace(", " + field + ": ", ', "' + field + '": ')
    try:
        values = json.loads("[" + joined + "]")
    except ValueError:
        return None
    return values if len(values) == len(texts) and _whole(joined) else None


def _whole(joined: str) -> bool:
    """Whether every line of ``joined`` (JSON without strings, which JSON has read) opens as many
    brackets as it closes: then each line holds whole values, and one each if they add up."""
    import numpy as np

    code = np.frombuffer(joined.encode(), dtype=np.uint8)
    ends = np.flatnonzero(code == 10)  # the newlines between the lines
    opened = np.searchsorted(np.flatnonzero((code == 91) | (code == 123)), ends)  # [ and { before each
    closed = np.searchsorted(np.flatnonzero((code == 93) | (code == 125)), ends)  # ] and }
    return bool(np.array_equal(opened, closed))


def _as_json(flow: str, resolve: Resolve) -> str:
    """``flow`` as JSON: bare words quoted, strings in double quotes, no comments; whatever else
    YAML allows there is left as it is, for JSON to refuse."""
    seen: dict[str, str] = {}

    def replace(match: re.Match[str]) -> str:
        kept, single, word = match.group(1, 2, 3)
        if kept is not None:
            return kept
        if single is not None:
            return f'"{single}"'
        if word is None:
            return ""  # a comment
        if word not in seen:
            seen[word] = f'"{word}"' if _is_text(word, resolve) else word
        return seen[word]

    return _WORDS.sub(replace, flow)


def _is_text(word: str, resolve: Resolve) -> bool:
    """Whether PyYAML reads a bare word as text (``True``), or as JSON reads it (``true``, ``false``,
    ``null``: ``False``); anything else (``yes``, ``NULL``, ``NaN``...) defers."""
    tag = resolve(word)
    if tag == _TEXT:
        return True
    if _JSON_WORDS.get(word) == tag:
        return False
    raise _Defer
