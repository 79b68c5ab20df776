"""Fuzzing the keyframe reader through the CLI: valid output with exit 0, or a message with exit 2.

Never a traceback, never an internal error (exit 1), whatever the document.
"""

from __future__ import annotations

import csv
import io
import json

import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from camlie.cli import app

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.text(max_size=8),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300]),
)
json_values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=6), inner, max_size=4), max_leaves=20)
number = st.one_of(st.floats(-100, 100), st.integers(-5, 5))
vector = st.lists(number, min_size=2, max_size=4)
matrix = st.one_of(
    st.lists(st.lists(number, min_size=3, max_size=5), min_size=3, max_size=5),
    st.lists(number, min_size=15, max_size=17),
    st.just([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
)
field_values = {
    "time": number,
    "extrinsic": matrix,
    "pose": matrix,
    "position": vector,
    "quaternion": st.fixed_dictionaries({"x": number, "y": number, "z": number, "w": number}) | json_values,
    "euler": st.fixed_dictionaries({"angles": vector, "order": st.sampled_from(["xyz", "ZYX", "xx", "zxz", "q"])}) | json_values,
    "rotvec": vector,
    "rotation": matrix,
    "look_at": vector,
    "up": vector,
    "fov": number,
    "postion": vector,
}
keyframe = st.dictionaries(st.sampled_from(sorted(field_values)), st.none(), min_size=1, max_size=4).flatmap(
    lambda keys: st.fixed_dictionaries({k: st.one_of(field_values[k], json_values) for k in keys})
)
document = st.fixed_dictionaries(
    {"keyframes": st.one_of(st.lists(keyframe, min_size=0, max_size=5), json_values)},
    optional={"axes": st.sampled_from(["opengl", "opencv", "directx"]) | json_values, "up": vector | json_values},
)


def check(text: str, name: str, args: list[str]) -> None:
    result = CliRunner().invoke(app, ["interp", "-", "-n", "7", *args], input=text)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    assert result.exit_code in (0, 2), (result.exit_code, result.stderr, text)
    event(f"exit {result.exit_code}")
    assert "Traceback" not in result.stderr
    if result.exit_code == 0:
        rows = list(csv.reader(io.StringIO(result.stdout)))
        assert rows[0][:2] == ["frame", "time"] and len(rows) == 8
        assert all(float(x) == float(x) for row in rows[1:] for x in row)  # no NaN in the output
    else:
        assert result.stderr.startswith("error:") and result.stdout == ""


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(document, st.sampled_from(["json", "yaml"]), st.sampled_from([[], ["-m", "quaternion"], ["-m", "linear"], ["--repair"]]))
def test_random_documents_never_crash(doc, kind, args):
    text = json.dumps(doc) if kind == "json" else yaml.safe_dump(doc)
    check(text, kind, args)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_mangled_text_never_crashes(data):
    text = (
        "keyframes:\n  - {time: 0, position: [0, 0, 5], look_at: [0, 0, 0], fov: 40}\n"
        "  - {time: 1, pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 5, 0, 0, 0, 1], fov: 50}\n"
    )
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 6)))
        text = text[:i] + data.draw(st.sampled_from(["", "[", "]", "{", "}", ",", ":", "-", "&a", "*a", "!!python/object", "\t", "\x00", "9e999", "nan"])) + text[j:]
    check(text, "yaml", [])
