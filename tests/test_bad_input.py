"""Every kind of bad keyframe file: exit 2, a message naming the file, key and field, no output."""

from __future__ import annotations

import numpy as np
import pytest

from camlie.errors import CamlieWarning, InputError
from camlie.readers import read_keyframes

Q = "quaternion: {x: 0, y: 0, z: 0, w: 1}"
OK = f"{{position: [0, 0, 1], {Q}}}"

# (id, keyframe file text, substrings the message must contain)
CASES = [
    ("pose-rows", "keyframes:\n  - {pose: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}\n  - " + OK, ["keyframe 0", "'pose'", "4x4"]),
    ("pose-count", "keyframes:\n  - " + OK + "\n  - {pose: [1, 0, 0, 0, 0, 1, 0, 0]}", ["keyframe 1", "'pose'", "has 8 numbers"]),
    ("row-length", "keyframes:\n  - " + OK + "\n  - {extrinsic: [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}", ["keyframe 1", "'extrinsic'", "row 1 has 3"]),
    ("nan", "keyframes:\n  - " + OK + "\n  - {position: [0, .nan, 1], " + Q + "}", ["keyframe 1", "'position'", "finite"]),
    ("inf-pose", "keyframes:\n  - {pose: [1, 0, 0, .inf, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n  - " + OK, ["keyframe 0", "'pose'", "finite"]),
    ("string-number", "keyframes:\n  - {position: [0, '1', 1], " + Q + "}\n  - " + OK, ["keyframe 0", "'position'", "not a number"]),
    ("bottom-row", "keyframes:\n  - " + OK + "\n  - {pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]}", ["keyframe 1", "'pose'", "bottom row", "0, 0, 0, 1"]),
    ("not-orthonormal", "keyframes:\n  - " + OK + "\n  - {pose: [1.01, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}", ["keyframe 1", "'pose'", "not orthonormal", "0.02", "--repair"]),
    ("reflection", "keyframes:\n  - {rotation: [[-1, 0, 0], [0, 1, 0], [0, 0, 1]], position: [0, 0, 0]}\n  - " + OK, ["keyframe 0", "'rotation'", "determinant -1", "reflection"]),
    ("zero-quaternion", "keyframes:\n  - {position: [0, 0, 0], quaternion: {x: 0, y: 0, z: 0, w: 0}}\n  - " + OK, ["keyframe 0", "'quaternion'", "zero"]),
    ("quaternion-field", "keyframes:\n  - {position: [0, 0, 0], quaternion: {x: 0, y: 0, z: 0}}\n  - " + OK, ["keyframe 0", "quaternion.w", "is missing", "needs 'x', 'y', 'z' and 'w'"]),
    ("look-at-self", "keyframes:\n  - {position: [1, 2, 3], look_at: [1, 2, 3]}\n  - " + OK, ["keyframe 0", "'look_at'", "camera position itself"]),
    ("look-at-up", "keyframes:\n  - " + OK + "\n  - {position: [0, 0, 0], look_at: [0, 5, 0]}", ["keyframe 1", "'look_at'", "up"]),
    ("look-at-own-up", "keyframes:\n  - " + OK + "\n  - {position: [0, 0, 0], look_at: [5, 0, 0], up: [1, 0, 0]}", ["keyframe 1", "'up'"]),
    ("some-times", "keyframes:\n  - {time: 0, position: [0, 0, 0], " + Q + "}\n  - " + OK + "\n  - {time: 2, position: [0, 0, 2], " + Q + "}", ["keyframe 1", "'time'", "every key a time, or none"]),
    ("times-order", "keyframes:\n  - {time: 0, position: [0, 0, 0], " + Q + "}\n  - {time: 2, position: [0, 0, 2], " + Q + "}\n  - {time: 2, position: [0, 0, 3], " + Q + "}", ["keyframe 2", "'time'", "increase strictly"]),
    ("one-key", "keyframes:\n  - " + OK, ["'keyframes'", "at least 2"]),
    ("no-keys", "axes: opengl\n", ["'keyframes'", "missing"]),
    ("typo", "keyframes:\n  - {postion: [0, 0, 0], " + Q + "}\n  - " + OK, ["keyframe 0", "'postion'", "did you mean 'position'"]),
    ("top-level-typo", "keyframe:\n  - " + OK + "\n  - " + OK, ["'keyframe'", "did you mean 'keyframes'"]),
    ("two-orientations", "keyframes:\n  - {position: [0, 0, 0], " + Q + ", rotvec: [0, 0, 1]}\n  - " + OK, ["keyframe 0", "two orientations", "'quaternion' and 'rotvec'"]),
    ("pose-and-extrinsic", "keyframes:\n  - {pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], extrinsic: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n  - " + OK, ["keyframe 0", "both 'extrinsic' and 'pose'"]),
    ("pose-and-position", "keyframes:\n  - {pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], position: [0, 0, 0]}\n  - " + OK, ["keyframe 0", "'pose'", "'position'"]),
    ("no-pose", "keyframes:\n  - {time: 3}\n  - " + OK, ["keyframe 0", "no pose"]),
    ("up-without-look-at", "keyframes:\n  - {position: [0, 0, 0], " + Q + ", up: [0, 0, 1]}\n  - " + OK, ["keyframe 0", "'up'", "only goes with 'look_at'"]),
    ("some-fov", "keyframes:\n  - {position: [0, 0, 0], " + Q + ", fov: 40}\n  - " + OK, ["keyframe 1", "'fov'", "every key a field of view"]),
    ("fov-range", "keyframes:\n  - {position: [0, 0, 0], " + Q + ", fov: 190}\n  - {position: [0, 0, 1], " + Q + ", fov: 40}", ["keyframe 0", "'fov'", "180"]),
    ("euler-order", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 90, 0], order: xYz}}\n  - " + OK, ["keyframe 0", "euler.order"]),
    ("euler-count", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 90], order: xyz}}\n  - " + OK, ["keyframe 0", "'euler'", "3 axes but 2 angles"]),
    ("euler-repeat", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 90, 0], order: xxz}}\n  - " + OK, ["keyframe 0", "'euler'", "repeats an axis"]),
    ("axes", "axes: directx\nkeyframes:\n  - " + OK + "\n  - " + OK, ["'axes'", "opengl", "opencv"]),
    ("zero-up", "up: [0, 0, 0]\nkeyframes:\n  - " + OK + "\n  - " + OK, ["'up'", "zero"]),
    ("key-not-mapping", "keyframes:\n  - 3\n  - " + OK, ["keyframe 0", "mapping of fields"]),
    ("document-not-mapping", "- 1\n- 2\n", ["mapping of fields for a keyframe file"]),
    ("yaml-syntax", "keyframes: [\n  - {position: [0, 0", ["not valid YAML", "line"]),
    ("empty", "", ["empty"]),
]


@pytest.mark.parametrize("text,expected", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_file_is_exit_2_with_key_and_field(cli, write_keys, tmp_path, text, expected):
    keys = write_keys(text)
    out = tmp_path / "out.csv"
    out.write_text("existing\n")
    result = cli("interp", str(keys), "-o", str(out))
    assert result.exit_code == 2, result.stderr
    assert str(keys) in result.stderr
    for part in expected:
        assert part in result.stderr, f"{part!r} not in {result.stderr!r}"
    assert "Traceback" not in result.stderr
    assert out.read_text() == "existing\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keys.yaml", "out.csv"]
    assert cli("validate", str(keys)).exit_code == 2


def test_bad_json(cli, write_keys):
    result = cli("interp", str(write_keys('{"keyframes": [1, 2', "keys.json")))
    assert result.exit_code == 2 and "not valid JSON" in result.stderr and "line 1" in result.stderr


def test_missing_file(cli, tmp_path):
    result = cli("interp", str(tmp_path / "nope.yaml"))
    assert result.exit_code == 2 and "nope.yaml: no such file" in result.stderr


def test_not_utf8(cli, tmp_path):
    path = tmp_path / "keys.yaml"
    path.write_bytes(b"keyframes: \xff\xfe")
    result = cli("interp", str(path))
    assert result.exit_code == 2 and "UTF-8" in result.stderr


def test_all_problems_are_reported_at_once():
    text = "keyframes:\n  - {postion: [0, 0, 0], " + Q + "}\n  - {position: [0, 0, 0], rotvec: [0, 0, 1], " + Q + "}\n  - {pose: [1]}\n"
    with pytest.raises(InputError) as error:
        read_keyframes(text=text, name="k.yaml", format="keys")
    assert [p.key for p in error.value.problems] == [0, 1, 2]
    assert str(error.value).startswith("k.yaml: 3 problems")


def test_repair_projects_with_a_warning(cli, write_keys):
    text = "keyframes:\n  - " + OK + "\n  - {pose: [1.01, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}"
    with pytest.warns(CamlieWarning, match="keyframe 1, field 'pose'.*projected onto the nearest rotation"):
        keys = read_keyframes(text=text, name="k.yaml", format="keys", repair=True)
    np.testing.assert_allclose(keys.poses[1], np.eye(4), atol=1e-15)
    result = cli("interp", str(write_keys(text)), "--repair", "-n", "3")
    assert result.exit_code == 0 and "warning" in result.stderr and "--repair" in result.stderr


def test_repair_refuses_a_reflection():
    text = "keyframes:\n  - {rotation: [[-1, 0, 0], [0, 1, 0], [0, 0, 1]], position: [0, 0, 0]}\n  - " + OK
    with pytest.raises(InputError, match="cannot fix"):
        read_keyframes(text=text, name="k.yaml", format="keys", repair=True)


def test_small_orthonormality_error_passes_unrepaired():
    eps = 1e-8
    text = f"keyframes:\n  - {{pose: [{1 + eps}, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}}\n  - " + OK
    read_keyframes(text=text, name="k.yaml", format="keys")


def test_quaternion_normalised_warns_only_past_one_percent(recwarn):
    near = "keyframes:\n  - {position: [0, 0, 0], quaternion: {x: 0, y: 0, z: 0, w: 1.005}}\n  - " + OK
    keys = read_keyframes(text=near, name="k.yaml", format="keys")
    assert not [w for w in recwarn if issubclass(w.category, CamlieWarning)]
    np.testing.assert_array_equal(keys.poses[0], np.eye(4))
    far = "keyframes:\n  - {position: [0, 0, 0], quaternion: {x: 0, y: 0, z: 0, w: 2}}\n  - " + OK
    with pytest.warns(CamlieWarning, match="keyframe 0, field 'quaternion': norm is 2"):
        keys = read_keyframes(text=far, name="k.yaml", format="keys")
    np.testing.assert_array_equal(keys.poses[0], np.eye(4))


def test_a_position_alone_needs_orient_path(cli, write_keys, tmp_path):
    keys = write_keys("keyframes:\n  - {position: [0, 0, 0]}\n  - " + OK)
    out = tmp_path / "out.csv"
    result = cli("interp", str(keys), "-o", str(out))
    assert result.exit_code == 2 and not out.exists()
    assert str(keys) in result.stderr and "keyframe 0 has a position but no orientation" in result.stderr
    assert "--orient path" in result.stderr
    assert cli("interp", str(keys), "--orient", "path", "-n", "3").exit_code == 0
