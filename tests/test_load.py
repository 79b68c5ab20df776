"""Reading keyframe files: hostile input refused quickly, large valid input simply works."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.keyfile.document import keyframes_from_document
from camlie.readers import read_keyframes
from camlie.spline import interpolate


def test_alias_bomb_is_refused_quickly(cli, write_keys):
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    for i in range(1, 12):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    lines.append("keyframes: [*a11, *a11]")
    start = time.perf_counter()
    result = cli("interp", str(write_keys("\n".join(lines))))
    assert time.perf_counter() - start < 5  # a guard against hanging, not a benchmark
    assert result.exit_code == 2
    assert "alias" in result.stderr and "bomb" in result.stderr


def test_recursive_alias_is_refused(cli, write_keys):
    result = cli("interp", str(write_keys("keyframes: &k [*k, 1]")))
    assert result.exit_code == 2
    assert "refers to itself" in result.stderr


def test_a_few_aliases_are_fine():
    text = (
        "target: &t [0, 0, 0]\n"
        "keyframes:\n  - {position: [0, 0, 5], look_at: *t}\n  - {position: [5, 0, 0], look_at: *t}\n"
    )
    with pytest.raises(InputError, match="'target'"):  # an unknown top-level field, but parsed
        read_keyframes(text=text, name="k.yaml", format="keys")
    keys = read_keyframes(text="keyframes:\n  - {position: [0, 0, 5], look_at: &t [0, 0, 0]}\n  - {position: [5, 0, 0], look_at: *t}\n", name="k.yaml", format="keys")
    np.testing.assert_array_equal(keys.targets, [[0, 0, 0], [0, 0, 0]])


@pytest.mark.parametrize("text,name", [("[" * 100_000 + "]" * 100_000, "k.yaml"), ("[" * 100_000 + "]" * 100_000, "k.json"),
                                       ("- " * 50_000 + "x", "k.yaml"), ('{"a":' * 50_000 + "1" + "}" * 50_000, "k.json")])
def test_deep_nesting_is_an_error_not_a_crash(cli, write_keys, text, name):
    result = cli("interp", str(write_keys(text, name)))
    assert result.exit_code == 2
    assert "Traceback" not in result.stderr and result.stderr.startswith("error:")


def test_size_limit_and_how_to_raise_it(cli, write_keys):
    text = "keyframes:\n" + "".join(f"  - {{position: [{i}, 0, 0], quaternion: {{x: 0, y: 0, z: 0, w: 1}}}}\n" for i in range(50))
    path = write_keys(text)
    result = cli("interp", str(path), "--max-bytes", "1000")
    assert result.exit_code == 2 and "1,000 bytes limit" in result.stderr and "--max-bytes" in result.stderr
    assert cli("interp", str(path), "--max-bytes", str(len(text)), "-n", "3").exit_code == 0


def test_stdin_size_limit(cli):
    result = cli("interp", "-", "--max-bytes", "10", input="keyframes: []" + " " * 100)
    assert result.exit_code == 2 and "<stdin>" in result.stderr


def _many_keys(n: int) -> dict:
    angle = np.linspace(0, 20 * np.pi, n)
    return {"keyframes": [
        {"time": float(i), "position": [float(5 * np.cos(a)), 0.01 * i, float(5 * np.sin(a))], "look_at": [0, 0.01 * i, 0]}
        for i, a in enumerate(angle)
    ]}


def test_100k_keys_in_json_and_yaml(tmp_path):
    """Large valid input works (the README quotes the time it takes; no timing is asserted here)."""
    import yaml

    document = _many_keys(100_000)
    as_json = tmp_path / "keys.json"
    as_json.write_text(json.dumps(document))
    as_yaml = tmp_path / "keys.yaml"
    as_yaml.write_text(yaml.dump(document, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper)))
    a = read_keyframes(as_json, "keys")
    b = read_keyframes(as_yaml, "keys")
    assert len(a) == len(b) == 100_000
    np.testing.assert_array_equal(a.poses, b.poses)
    path = interpolate(a, frames=400_000)
    assert path.poses.shape == (400_000, 4, 4)
    # the frames at the key times are the keys
    np.testing.assert_array_equal(interpolate(a, fps=1).poses, a.poses)


@pytest.mark.parametrize("text,value", [("1e-3", 1e-3), ("1E+1", 10.0), ("-.5e1", -5.0), ("2e0", 2.0), ("1.5e-3", 1.5e-3)])
def test_yaml_exponent_numbers_are_numbers(text, value):
    """YAML 1.1 (PyYAML) reads ``1e-3`` as text; YAML 1.2 and JSON as the float camlie reads it as."""
    keys = read_keyframes(text=f"keyframes:\n  - {{position: [0, 0, {text}], look_at: [0, 0, -50]}}\n  - {{position: [1, 0, 5], look_at: [0, 0, 0]}}\n", format="keys")
    assert keys.positions[0, 2] == value


def test_yaml_exponent_like_text_stays_text():
    with pytest.raises(InputError, match="not a number"):
        read_keyframes(text="keyframes:\n  - {position: [0, 0, 'e3'], look_at: [0, 0, -5]}\n  - {position: [1, 0, 5], look_at: [0, 0, 0]}\n", format="keys")


@pytest.mark.parametrize("field,keys", [
    ("position", '[{"position": [1e308, 0, 0], "look_at": [0, 0, 0]}, {"position": [-1e308, 0, 0], "look_at": [0, 0, 0]}]'),
    ("position", '[{"pose": [1,0,0,1e200, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, {"position": [0, 0, 0]}]'),
    ("look_at", '[{"position": [1, 0, 0], "look_at": [1e308, 0, 0]}, {"position": [-1, 0, 0], "look_at": [0, 0, 0]}]'),
])
def test_coordinates_past_the_limit_are_input_errors(sh, write_keys, field, keys):
    """Finite but huge numbers would overflow the arithmetic into NaN frames: refused, naming the key and field."""
    result = sh("interp", str(write_keys('{"keyframes": %s}' % keys, "huge.json")), "-n", "3", "--orient", "path" if "pose" in keys else "keys")
    assert result.exit_code == 2, result.stderr
    assert f"keyframe 0, field '{field}'" in result.stderr and "1e+15" in result.stderr
    assert "warning" not in result.stderr and "Traceback" not in result.stderr and result.stdout == ""


def test_keyframes_from_document_takes_a_dict_or_a_validated_file_and_the_old_name_still_works():
    """The document becomes keys in the I/O layer; ``Keyframes.from_document`` (deprecated, 0.4
    removes it) warns and gives the very same keys."""
    from camlie.keyfile.validate import validate_document

    document = {"keyframes": [{"position": [0, 0, 5], "look_at": [0, 0, 0], "time": 0.0},
                              {"position": [5, 0, 0], "quaternion": {"x": 0, "y": 0.38268343, "z": 0, "w": 0.92387953}, "time": 2.5}]}
    keys = keyframes_from_document(document)
    assert np.array_equal(keyframes_from_document(validate_document(document)).poses, keys.poses)
    assert np.array_equal(keys.times, [0.0, 2.5])
    with pytest.warns(DeprecationWarning, match="camlie.keyfile.document.keyframes_from_document"):
        old = Keyframes.from_document(document)
    assert np.array_equal(old.poses, keys.poses) and np.array_equal(old.times, keys.times)
    with pytest.raises(InputError, match="keyframe 1, field 'time'"):
        keyframes_from_document({"keyframes": [{"position": [0, 0, 5], "time": 0.0}, {"position": [0, 0, 6]}]})
