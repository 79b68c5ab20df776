"""camlie.read_keyframes is the one way to read keys: a path, "-", an open text or binary file, or a
document in ``text=``, every format; the old names are deprecated aliases; each key is checked once."""

from __future__ import annotations

import io
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import camlie
from camlie import keyframes as keyframes_module
from camlie import load as load_module
from camlie.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
ORBIT = ROOT / "examples" / "orbit.yaml"
TUM = ROOT / "tests" / "data" / "freiburg1_xyz.tum"
MATRICES = "keyframes:\n" + "".join(f"  - {{pose: [[1, 0, 0, {i}], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}}\n" for i in range(6))


@pytest.mark.parametrize("path", [ORBIT, TUM], ids=["keys", "tum"])
def test_every_kind_of_source_gives_the_same_keys(path, monkeypatch):
    expected = camlie.read_keyframes(path)
    text = path.read_text()
    with open(path) as handle:
        from_text_file = camlie.read_keyframes(handle)
    with open(path, "rb") as handle:
        from_binary_file = camlie.read_keyframes(handle)
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(path.read_bytes())))
    from_stdin = camlie.read_keyframes("-", "keys" if path.suffix == ".yaml" else "tum")
    from_string = camlie.read_keyframes(text=text, name=path.name)
    for keys in (from_text_file, from_binary_file, from_stdin, from_string):
        np.testing.assert_array_equal(keys.poses, expected.poses)
        assert keys.axes == expected.axes


def test_text_is_a_document_and_a_string_source_is_a_path(tmp_path):
    with pytest.raises(InputError, match="source is a path.*pass it as text="):
        camlie.read_keyframes(MATRICES)  # a document passed as a source is never parsed
    with pytest.raises(InputError, match="no such file"):
        camlie.read_keyframes(str(tmp_path / "keys: [1, 2]"))  # nor is a one-line one: it is a path
    with pytest.raises(InputError, match=r"^<text>: "):
        camlie.read_keyframes(text=str(ORBIT), format="keys")  # and a path in text= is text, never opened
    with pytest.raises(InputError, match="give one of source"):
        camlie.read_keyframes(ORBIT, text=MATRICES)
    with pytest.raises(InputError, match="give one of source"):
        camlie.read_keyframes()
    assert len(camlie.read_keyframes(text=MATRICES, name="k.yaml", select="1:4")) == 3


def test_the_old_names_are_deprecated_aliases():
    with pytest.warns(DeprecationWarning, match=r"camlie.load_keyframes\(source\) is deprecated.*read_keyframes"):
        old = camlie.load_keyframes(ORBIT)
    with pytest.warns(DeprecationWarning, match=r"camlie.parse_keyframes\(text, name\) is deprecated.*text=text"):
        parsed = camlie.parse_keyframes(ORBIT.read_text(), "orbit.yaml")
    np.testing.assert_array_equal(old.poses, camlie.read_keyframes(ORBIT).poses)
    np.testing.assert_array_equal(parsed.poses, old.poses)
    with warnings.catch_warnings(record=True) as caught:  # the new name does not warn
        warnings.simplefilter("always")
        camlie.read_keyframes(ORBIT)
    assert not [w for w in caught if issubclass(w.category, DeprecationWarning)]


@pytest.mark.parametrize("every", [None, 2])
def test_each_key_is_checked_once(monkeypatch, every):
    """Counted: check_poses sees each matrix key once (it saw them twice before, three times through
    Keyframes.select), and keys given by position and orientation once too."""
    seen: list[int] = []
    real = keyframes_module.check_poses

    def counting(matrices, *args, **kwargs):
        seen.append(len(matrices))
        return real(matrices, *args, **kwargs)

    monkeypatch.setattr(keyframes_module, "check_poses", counting)
    monkeypatch.setattr(load_module, "check_poses", counting)
    keys = camlie.read_keyframes(text=MATRICES, name="k.yaml", every=every)
    assert sum(seen) == len(keys) == (6 if every is None else 4)
    seen.clear()
    keys.select([0, 1])
    assert seen == []
    seen.clear()
    orbit = camlie.read_keyframes(ORBIT)
    assert sum(seen) == len(orbit)


def test_a_pose_composed_from_a_bad_orientation_is_still_refused():
    text = "keyframes:\n  - {position: [0, 0, 1], rotvec: [1e308, 1e308, 0]}\n  - {position: [0, 0, 2], rotvec: [0, 0, 0]}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(InputError, match="k.yaml: keyframe 0, field 'pose': has a non-finite entry"):
            camlie.read_keyframes(text=text, name="k.yaml")
