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
from camlie.errors import InputError, ProjectedWarning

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


MIXED = ("keyframes:\n  - {pose: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}\n"
         "  - {extrinsic: [1, 0, 0, -1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n"
         "  - {position: [2, 0, 0], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n"
         "  - {position: [3, 0, 0], euler: {angles: [0, 10, 0], order: xyz}}\n"
         "  - {position: [4, 0, 0], quaternion: {x: 0, y: 0, z: 0, w: 1}}\n"
         "  - {position: [5, 0, 0], rotvec: [0, 0.1, 0]}\n"
         "  - {position: [6, 0, 0], look_at: [6, 0, -1]}\n")
"""A key given each way a keyframe file can give a pose."""


@pytest.fixture
def checked(monkeypatch):
    """The keys whose rotation parts were checked, one entry per key per check: every check of a
    pose or a rotation matrix (check_poses, orientations, the Keyframes constructor) goes through
    :func:`camlie.keyframes.check_rotations`."""
    seen: list[int] = []
    real = keyframes_module.check_rotations

    def counting(rotations, name, keys, repair):
        seen.extend(int(k) for k in keys)
        return real(rotations, name, keys, repair)

    monkeypatch.setattr(keyframes_module, "check_rotations", counting)
    return seen


@pytest.mark.parametrize("every", [None, 2])
def test_each_key_is_checked_once(checked, every):
    """Counted: each matrix key once (twice before, three times with ``every`` through
    Keyframes.select), each key given by position and orientation once, and Keyframes.select and
    Keyframes.to_axes check nothing again."""
    keys = camlie.read_keyframes(text=MATRICES, name="k.yaml", every=every)
    assert sorted(checked) == list(range(len(keys))) and len(keys) == (6 if every is None else 4)
    checked.clear()
    keys.select([0, 1])
    keys.to_axes("opencv")
    assert checked == []
    camlie.read_keyframes(ORBIT)
    assert sorted(checked) == [0, 1, 2, 3]


@pytest.mark.parametrize("every", [None, 3])
def test_a_key_given_any_way_is_checked_once(checked, every):
    """The rotation and Euler keys too: their rotation matrices are checked as they are converted,
    and the pose composed from them is not checked again (it was, before)."""
    keys = camlie.read_keyframes(text=MIXED, name="k.yaml", every=every)
    assert sorted(checked) == list(range(len(keys))) and len(keys) == (7 if every is None else 3)


@pytest.mark.parametrize("fmt, path", [
    ("kitti", "tests/data/odometry_00.kitti"), ("tum", "tests/data/freiburg1_xyz.tum"),
    ("colmap", "tests/data/colmap/images.txt"), ("nerf", "tests/data/nerf/transforms.json"),
    ("nerfstudio", "tests/data/nerfstudio/camera_path.json"),
])
@pytest.mark.parametrize("every", [None, 2])
def test_a_trajectory_readers_keys_are_checked_once(checked, fmt, path, every):
    """Each pose a reader keeps is checked once (the readers of matrices checked them, then the
    Keyframes constructor again), and the poses it does not keep not at all."""
    keys = camlie.read_keyframes(ROOT / path, fmt, every=every)
    assert sorted(checked) == list(range(len(keys)))


def test_a_pose_composed_from_a_bad_orientation_is_still_refused():
    text = "keyframes:\n  - {position: [0, 0, 1], rotvec: [1e308, 1e308, 0]}\n  - {position: [0, 0, 2], rotvec: [0, 0, 0]}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(InputError, match="k.yaml: keyframe 0, field 'pose': has a non-finite entry"):
            camlie.read_keyframes(text=text, name="k.yaml")


@pytest.mark.parametrize("fmt, text", [
    ("kitti", "1 0 0 0 0 1 0 0 0 0 1 0\n0.866 -0.5 0 1 0.5 0.866 0 0 0 0 1 0\n"),
    ("keys", "keyframes:\n  - {position: [0, 0, 0], rotvec: [0, 0, 0]}\n"
             "  - {position: [1, 0, 0], rotation: [[0.866, -0.5, 0], [0.5, 0.866, 0], [0, 0, 1]]}\n"),
])
def test_a_projected_rotation_warns_by_its_class(fmt, text):
    """A rotation written with 3 decimals (cos 30 degrees as 0.866: off orthonormal by 6e-5, more
    than rounding to float32 or 7 digits explains) is projected with a ProjectedWarning, which a
    caller filters by class; it keeps that class through the readers' re-labelling with the file
    and the line."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        warnings.simplefilter("error", ProjectedWarning)
        with pytest.raises(ProjectedWarning, match=r"^k\.txt: (line 2|keyframe 1).*projected onto the nearest rotation"):
            camlie.read_keyframes(text=text, name="k.txt", format=fmt)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        camlie.read_keyframes(text=text, name="k.txt", format=fmt)
    assert [type(w.message) for w in caught] == [ProjectedWarning]
