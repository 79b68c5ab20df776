"""The pydantic-free fast path (camlie.keyfile.plain) agrees with the pydantic models it stands in for."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings

from camlie.keyfile import plain
from camlie.errors import InputError
from camlie.keyfile.document import keyframes_from_document
from camlie.keyfile.schema import KeyframeFile
from tests.strategies import documents, valid_documents

ROOT = Path(__file__).resolve().parent.parent


def build(document):
    try:
        return keyframes_from_document(document)
    except InputError as error:
        return str(error)


def same(a, b) -> None:
    assert type(a) is type(b)
    if isinstance(a, str):
        assert a == b
        return
    for name in ("poses", "times", "fov", "up", "targets", "holds", "steady", "ease_in", "ease_out", "ease_curve",
                 "interpolation", "overshoot"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.axes == b.axes


def check_agreement(document) -> bool:
    """If the fast path accepts a document, the models accept it and give the same keys."""
    fast = plain.read(document)
    if fast is None:
        return False
    model = KeyframeFile.model_validate(document)  # raises if the fast path accepted too much
    same(build(fast), build(model))
    return True


@settings(max_examples=400, deadline=None)
@given(valid_documents())
def test_plain_accepts_valid_documents_with_the_models_values(document):
    assert check_agreement(document)


@settings(max_examples=400, deadline=None)
@given(documents)
def test_plain_never_accepts_what_the_models_refuse(document):
    check_agreement(document)


@pytest.mark.parametrize("example", sorted((ROOT / "examples").rglob("*.yaml")), ids=lambda p: p.stem)
def test_every_example_takes_the_fast_path(example):
    assert check_agreement(yaml.safe_load(example.read_text()))


@pytest.mark.parametrize("document", [
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, 0], "time": None}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, True]}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, "1"]}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, 0], "quaternion": {"x": 0, "y": 0, "z": 0, "w": 1}}, {"pose": [1] * 16}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, 0], "hold": -2}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, 0], "dwell": 2}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "euler": {"angles": [1, 2], "order": "xyz"}}, {"position": [1, 0, 0], "rotvec": [0, 0, 0]}]},
    {"keyframes": [{"position": [0, 0, 0], "rotvec": [0, 0, 0], "fov": 180}, {"position": [1, 0, 0], "rotvec": [0, 0, 0], "fov": 20}]},
])
def test_anything_unusual_is_left_to_the_models(document):
    assert plain.read(document) is None
