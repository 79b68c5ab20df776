"""Fuzzing the keyframe reader through the CLI: valid output with exit 0, or a message with exit 2.

Never a traceback, never an internal error (exit 1), whatever the document.
"""

from __future__ import annotations

import csv
import json

import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from camlie.cli import app
from tests.strategies import documents

def check(text: str, name: str, args: list[str]) -> None:
    result = CliRunner().invoke(app, ["interp", "-", "-n", "7", *args], input=text)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    assert result.exit_code in (0, 2), (result.exit_code, result.stderr, text)
    event(f"exit {result.exit_code}")
    assert "Traceback" not in result.stderr
    if result.exit_code == 0:
        rows = list(csv.reader(line for line in result.stdout.splitlines() if not line.startswith("#")))
        assert rows[0][:2] == ["frame", "time"] and len(rows) == 8
        assert all(float(x) == float(x) for row in rows[1:] for x in row)  # no NaN in the output
    else:
        assert result.stderr.startswith("error:") and result.stdout == ""


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents, st.sampled_from(["json", "yaml"]), st.sampled_from([[], ["-m", "quaternion"], ["-m", "linear"], ["--repair"]]))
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
