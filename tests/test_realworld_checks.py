"""The input checks on the real files other tools write: rotation tolerances, --select/--every
before the checks, repeated timestamps, times printed in full, and numbers too large for a float.
"""

from __future__ import annotations

import json
import re
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from camlie import readers, so3
from camlie.readers._common import natural_key
from camlie.errors import CamlieWarning, InputError, ProjectedWarning
from camlie.keyframes import ORTHONORMAL_TOL, ROUNDING_TOL, Keyframes
from camlie.readers import read_keyframes

CORPUS_POSES = [
    ("tum/fr2_desk_ORB_kf_mono.txt", None), ("tum/freiburg1_xyz-groundtruth.txt", None), ("tum/freiburg1_xyz-rgbdslam.txt", None),
    ("tum/georeferenced.tum", None), ("tum/V102.txt", None), ("kitti/KITTI_00_gt.txt", None), ("kitti/KITTI_00_ORB.txt", None),
    ("colmap/brianmax/images.txt", None), ("colmap/hexgp/images.txt", None), ("colmap/scene2mesh/images.txt", None),
    ("nerf/fox/transforms.json", None), ("nerf/lego15/transforms_train.json", None), ("nerf/ns_perfume/transforms.json", None),
    ("nerf/brianmax/transforms.json", None), ("nerf/scene2mesh/transforms.json", None),
    ("nerfstudio/alaa/camera_path.json", None), ("nerfstudio/dframirez/camera_path.json", None),
    ("nerfstudio/moyutianque/camera_path.json", None), ("nerfstudio/sparsh/camera_path.json", None),
    ("nerfstudio/timothyyao/camera_path.json", None), ("nerfstudio/yueyin/camera_path.json", None),
    ("nerfstudio/dframirez/camera_path.json", "nerfstudio-keyframes"), ("nerfstudio/alaa/camera_path.json", "nerfstudio-keyframes"),
    ("variants/viser_camera_path.json", "nerfstudio-keyframes"), ("variants/3x4_transforms.json", None),
    ("variants/bom_kitti.txt", None), ("variants/bom_transforms.json", None), ("variants/crlf.tum.txt", None),
    ("variants/crlf_colmap/images.txt", None), ("variants/tabs_tum.txt", None),
]
"""Every file of the corpus with poses, and the reader for it (None: from the name or content)."""


def _raw_rotations(path, fmt) -> np.ndarray:
    """The rotation blocks as the file holds them, read with ``repair`` (which keeps nothing out)."""
    seen: list[np.ndarray] = []
    import camlie.keyframes as keyframes_module

    original = keyframes_module.check_rotations

    def spy(rotations, name, keys, repair):
        seen.append(np.array(rotations))
        return original(rotations, name, keys, repair)

    keyframes_module.check_rotations = spy
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CamlieWarning)
            readers.load(path, fmt, repair=True)
    finally:
        keyframes_module.check_rotations = original
    return seen[0]


@pytest.mark.parametrize(("relative", "fmt"), CORPUS_POSES, ids=lambda v: str(v))
def test_every_real_file_reads_quietly_within_the_rounding_tolerance(realworld, relative, fmt):
    """Every file of the corpus reads without a rotation warning: the worst rotation (instant-ngp's
    fox, 1.7e-6; KITTI 00 from ORB-SLAM2, 9.5e-7) is inside ROUNDING_TOL, and the keys come out
    rigid to 1e-12 and within the file's own error of what it holds."""
    path = realworld(relative)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=CamlieWarning)
        warnings.filterwarnings("error", category=ProjectedWarning)
        keys = readers.load(path, fmt)
    assert so3.orthonormality_error(keys.poses[:, :3, :3]).max() < 1e-12
    raw = _raw_rotations(path, fmt)
    worst = so3.orthonormality_error(raw).max()
    assert worst < ROUNDING_TOL / 5, f"{relative}: {worst:.3g}"


def test_fox_was_refused_and_now_reads(realworld):
    """nerf/fox (instant-ngp's sample) has 8 rotations off by 1.1-1.7e-6, over the old 1e-6."""
    path = realworld("nerf/fox/transforms.json")
    raw = _raw_rotations(path, None)
    error = so3.orthonormality_error(raw)
    assert np.sum(error > 1e-6) == 8 and 1.6e-6 < error.max() < 1.8e-6
    keys = readers.load(path)
    projected = keys.poses[:, :3, :3]
    assert np.abs(projected - raw).max() < error.max()  # the nearest rotation is within the error


def test_rounding_tolerance_covers_float32_and_seven_digits():
    """ROUNDING_TOL's reasoning, on 2000 random rotations: float32 storage and %e (7 significant
    digits) stay far inside it, 3 decimals go past it (a warning) but inside ORTHONORMAL_TOL, and
    a 1% scale is not a rotation (refused)."""
    rotations = Rotation.random(2000, random_state=7).as_matrix()
    float32 = so3.orthonormality_error(rotations.astype(np.float32).astype(float)).max()
    seven = so3.orthonormality_error(np.array([[float(f"{x:.6e}") for x in r.ravel()] for r in rotations]).reshape(-1, 3, 3)).max()
    three = so3.orthonormality_error(np.round(rotations, 3))
    assert float32 < 3e-7 and seven < 2e-6 < ROUNDING_TOL
    assert np.median(three) > ROUNDING_TOL and three.max() < ORTHONORMAL_TOL
    assert so3.orthonormality_error(1.01 * rotations[:1])[0] > ORTHONORMAL_TOL


def test_three_decimal_rotation_warns_with_the_size_and_is_projected():
    poses = np.tile(np.eye(4), (3, 1, 1))
    poses[1, :3, :3] = np.round(Rotation.from_euler("x", 30, degrees=True).as_matrix(), 3)
    poses[2, :3, :3] = np.round(Rotation.from_euler("y", 50, degrees=True).as_matrix(), 3)
    with pytest.warns(CamlieWarning, match=r"keyframe 2, field 'pose': rotation part is off orthonormal by 0\.00\d+.*1 more key.*projected"):
        keys = Keyframes.from_poses(poses)
    assert so3.orthonormality_error(keys.poses[:, :3, :3]).max() < 1e-12


def test_bhoomika_hand_written_rotations(realworld, cli):
    """nerfstudio/bhoomika writes cos 30 degrees as 0.866 (6.2e-5: a warning naming the file and
    keyframe, then projected) and three matrices that are not rotations at all (0.97 to 1.34:
    refused, naming each, unless --repair)."""
    path = str(realworld("nerfstudio/bhoomika/camera_path.json"))
    result = cli("validate", path)
    assert result.exit_code == 2
    assert f"warning: {path}: keyframe 0, field 'camera_to_world': rotation part is off orthonormal by 6.2e-05" in result.stderr
    for k, size in ((1, "0.97"), (2, "1.3"), (3, "0.97")):
        assert f"keyframe {k}, field 'camera_to_world': rotation part is not orthonormal: |R^T R - I| = {size}," in result.stderr
    result = cli("interp", path, "--repair", "-n", "3")
    assert result.exit_code == 0 and result.stderr.count("(--repair)") == 3


def test_kitti_warning_names_the_line(tmp_path):
    lines = ["1 0 0 0 0 1 0 0 0 0 1 0", "0.866 -0.5 0 1 0.5 0.866 0 0 0 0 1 0", "1 0 0 2 0 1 0 0 0 0 1 0"]
    (tmp_path / "a.kitti").write_text("\n".join(lines) + "\n")
    with pytest.warns(CamlieWarning, match=r"a\.kitti: keyframe 1, field 'pose': line 2: rotation part is off orthonormal by 6\.2e-05"):
        readers.load(tmp_path / "a.kitti")


V102_REPEATS = [433, 684, 736, 788]


def test_v102_reads_whole_keeping_the_first_of_each_repeated_stamp(realworld, sh):
    path = realworld("tum/V102.txt")
    lines = path.read_text().splitlines()
    rows = np.array([[float(x) for x in line.split()] for line in lines])
    assert all(rows[n - 1, 0] == rows[n - 2, 0] for n in V102_REPEATS)
    with pytest.warns(CamlieWarning) as caught:
        keys = readers.load(path)
    messages = [str(w.message) for w in caught]
    assert messages == [f"{path}: lines 433, 684, 736, 788 repeat the timestamp of the line before; kept the first pose of each"]
    kept = np.delete(rows, [n - 1 for n in V102_REPEATS], axis=0)
    assert len(keys) == len(rows) - 4
    np.testing.assert_array_equal(keys.times, kept[:, 0])
    np.testing.assert_allclose(keys.positions, kept[:, 1:4], rtol=0, atol=0)
    run = sh("interp", str(path), "-n", "4", "-f", "tum")
    assert run.exit_code == 0 and run.stderr.count("warning:") == 1 and len(run.stdout.splitlines()) >= 4


def test_select_is_applied_before_the_checks(realworld, tmp_path, cli):
    """A bad pose outside --select or --every does not refuse the file; inside, the message names
    the file's own line and keyframe number."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", CamlieWarning)
        assert len(readers.load(realworld("tum/V102.txt"), select="0:400")) == 400  # none repeated: no warning
    lines = realworld("tum/fr2_desk_ORB_kf_mono.txt").read_text().splitlines()
    parts = lines[99].split()
    lines[99] = " ".join(parts[:4] + ["0", "0", "0", "0"])  # line 100, key 99: a zero quaternion
    (tmp_path / "fr2.txt").write_text("\n".join(lines) + "\n")
    path = str(tmp_path / "fr2.txt")
    assert "line 100: the quaternion is zero" in cli("interp", path, "--from", "tum").stderr
    assert cli("interp", path, "--from", "tum", "--select", "0:99", "-n", "3").exit_code == 0
    assert cli("interp", path, "--from", "tum", "--select", "98:", "--every", "2", "-n", "3").exit_code == 0  # keeps 98, 100: no
    assert cli("interp", path, "--from", "tum", "--select", "99:", "--every", "2", "-n", "3").exit_code == 2
    result = cli("interp", path, "--from", "tum", "--select", "90:110", "-n", "3")
    assert result.exit_code == 2 and "keyframe 99, field 'qx qy qz qw': line 100: the quaternion is zero" in result.stderr


@pytest.mark.parametrize(("relative", "fmt", "field"), [
    ("nerf/fox/transforms.json", None, "transform_matrix"),
    ("nerfstudio/dframirez/camera_path.json", None, "camera_to_world"),
    ("colmap/hexgp/images.txt", None, None),
    ("kitti/KITTI_00_gt.txt", None, None),
])
def test_select_skips_a_bad_pose_in_every_format(realworld, tmp_path, relative, fmt, field):
    """The same in the JSON and COLMAP readers: key 2 (in the reader's order) made non-finite."""
    original = realworld(relative)
    text = original.read_text()
    if field is not None:
        document = json.loads(text)
        items = document["frames"] if "frames" in document else document["camera_path"]
        items[2][field] = np.full((4, 4), 1e999).tolist() if field == "transform_matrix" else [float("inf")] * 16
        text = json.dumps(document)
    elif "colmap" in relative:  # the image third in name order, the reader's order
        rows = text.splitlines()
        images = [i for i, row in enumerate(rows) if re.search(r"\.(jpe?g|png)$", row.strip(), re.IGNORECASE) and len(row.split()) == 10]
        third = sorted(images, key=lambda i: natural_key(rows[i].split()[9]))[2]
        parts = rows[third].split()
        rows[third] = " ".join(parts[:5] + ["inf"] + parts[6:])
        text = "\n".join(rows) + "\n"
    else:
        rows = text.splitlines()[:50]
        rows[2] = " ".join(["nan"] * 12)
        text = "\n".join(rows) + "\n"
    path = tmp_path / original.name
    path.write_text(text)
    if "colmap" in relative:
        (tmp_path / "cameras.txt").write_text(realworld("colmap/hexgp/cameras.txt").read_text())
    with pytest.raises(InputError, match="keyframe 2"):
        readers.load(path, fmt)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        assert len(readers.load(path, fmt, select="3:")) >= 2
        every = readers.load(path, fmt, every=3)  # keeps 0, 3, 6, ...
    assert len(every) >= 2
    with pytest.raises(InputError, match="keyframe 2"):
        readers.load(path, fmt, select="1:", every=1)


def test_times_that_go_backwards_print_the_digits_that_tell_them_apart(realworld, tmp_path, cli):
    lines = realworld("tum/V102.txt").read_text().splitlines()[:20]
    lines[10], lines[11] = lines[11], lines[10]
    (tmp_path / "v.txt").write_text("\n".join(lines) + "\n")
    result = cli("interp", str(tmp_path / "v.txt"), "--from", "tum")
    t10, t11 = (repr(float(lines[i].split()[0])) for i in (10, 11))
    assert t10 != t11 and result.exit_code == 2
    assert f"keyframe 11, field 'time': line 12: time {t11} is before keyframe 10's time {t10}" in result.stderr
    assert "e+09" not in result.stderr


BIG = "9" * 400
FIELDS = {
    "time": "{time: BIG, position: [0, 0, 5], look_at: [0, 0, 0]}",
    "fov": "{time: 0, position: [0, 0, 5], look_at: [0, 0, 0], fov: BIG}",
    "hold": "{time: 0, position: [0, 0, 5], look_at: [0, 0, 0], hold: BIG}",
    "position": "{time: 0, position: [0, 0, BIG], look_at: [0, 0, 0]}",
    "look_at": "{time: 0, position: [0, 0, 5], look_at: [0, -BIG, 0]}",
    "up": "{time: 0, position: [0, 0, 5], look_at: [0, 0, 0], up: [0, BIG, 0]}",
    "quaternion.w": "{time: 0, position: [0, 0, 5], quaternion: {x: 0, y: 0, z: 0, w: BIG}}",
    "euler.angles": "{time: 0, position: [0, 0, 5], euler: {angles: [0, BIG, 0], order: xyz}}",
    "rotvec": "{time: 0, position: [0, 0, 5], rotvec: [0, BIG, 0]}",
    "rotation": "{time: 0, position: [0, 0, 5], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, BIG]]}",
    "pose": "{time: 0, pose: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, BIG, 0, 0, 0, 1]}",
    "extrinsic": "{time: 0, extrinsic: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -BIG], [0, 0, 0, 1]]}",
}


@pytest.mark.parametrize("kind", ["yaml", "json"])
@pytest.mark.parametrize("field", sorted(FIELDS))
def test_a_400_digit_integer_in_any_field_is_an_input_error(write_keys, cli, field, kind):
    key = FIELDS[field].replace("BIG", BIG)
    text = f"keyframes:\n  - {key}\n  - {{time: 1, position: [5, 0, 0], look_at: [0, 0, 0]}}\n"
    if kind == "json":
        import yaml

        text = json.dumps(yaml.safe_load(text))
    result = cli("interp", str(write_keys(text, f"k.{kind}")), "-n", "3")
    assert result.exit_code == 2, result.stderr
    assert "internal error" not in result.stderr and "integer of 400 digits, too large" in result.stderr
    assert f"field '{field}" in result.stderr or field.split(".")[0] in result.stderr
    top = f"up: [0, {BIG}, 0]\nkeyframes:\n  - {{position: [0, 0, 5], look_at: [0, 0, 0]}}\n  - {{position: [5, 0, 0], look_at: [0, 0, 0]}}\n"
    with pytest.raises(InputError, match="field 'up'.*400 digits"):
        read_keyframes(text=top, name="k.yaml", format="keys")


def test_a_400_digit_integer_in_a_transforms_json(realworld, tmp_path, cli):
    document = json.loads(realworld("nerf/fox/transforms.json").read_text())
    for field in ("fl_y", "h", "w"):  # the intrinsics that decide the fov (k1 and the like are not read)
        changed = {**document, field: int(BIG)}
        (tmp_path / "transforms.json").write_text(json.dumps(changed))
        result = cli("interp", str(tmp_path / "transforms.json"), "-n", "3")
        assert result.exit_code == 2 and f"field '{field}'" in result.stderr and "400 digits" in result.stderr, result.stderr
    document["frames"][5]["transform_matrix"][1][3] = int(BIG)
    (tmp_path / "transforms.json").write_text(json.dumps(document))
    result = cli("interp", str(tmp_path / "transforms.json"), "-n", "3")
    assert result.exit_code == 2
    assert "keyframe 5, field 'transform_matrix': entry (1, 3) is an integer of 400 digits" in result.stderr


def test_keys_too_close_in_time_say_so_with_full_times(cli, tmp_path):
    """Two stamps 0.2 microseconds apart at 1.4e9 s increase (so they are no repeat) but are within
    the times' rounding: the message says so, in full digits (``:g`` printed both as 1.40372e+09),
    rather than speak of a hold the keys do not have."""
    (tmp_path / "a.tum").write_text("1403715572.2121432 0 0 0 0 0 0 1\n1403715572.2121434 1 0 0 0 0 0 1\n")
    result = cli("interp", str(tmp_path / "a.tum"))
    assert result.exit_code == 2
    assert "keyframe 1's time 1403715572.2121434 is too close to keyframe 0's time 1403715572.2121432" in result.stderr
