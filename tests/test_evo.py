"""evo (MichaelGrupp/evo, the trajectory evaluation tool) on camlie's files, and camlie on evo's.

- evo reads camlie's TUM and KITTI outputs of real inputs as the poses camlie computed: the
  camera-to-world matrices of the path in OpenCV axes (the optical frame, as TUM RGB-D and KITTI
  define them), to 1e-12 relative to the scene's size, and the TUM timestamps exactly. A NeRF input
  (OpenGL) gives a TUM file in OpenCV axes too: the same poses as the KITTI file of the same run.
- camlie's readers agree with evo's on the real files of each format evo reads (TUM, KITTI,
  EuRoC): centres to 1e-15 relative, rotations to 4e-15 (a few ulps: the two compute the matrix of
  a rounded, not quite unit, quaternion by different formulas), times to 1e-15 relative.
- An EuRoC file and the TUM file evo converts it to are the same cameras for camlie.
"""

from __future__ import annotations

import warnings
from fractions import Fraction

import numpy as np
import pytest

from camlie import readers
from camlie.errors import CamlieWarning, InputError
from camlie.spline import interpolate

file_interface = pytest.importorskip("evo.tools.file_interface")

TOL = 1e-12
INPUTS = {
    "tum/fr2_desk_ORB_kf_mono.txt": 10,
    "kitti/KITTI_00_gt.txt": 300,
    "colmap/hexgp/images.txt": 1,
    "nerf/lego15/transforms_train.json": 1,
    "nerfstudio/dframirez/camera_path.json": 20,
    "euroc/V102_groundtruth.csv": 1000,
}
"""Real inputs of every camera convention: file -> --every."""


def evo_poses(trajectory) -> np.ndarray:
    return np.array(trajectory.poses_se3, dtype=float)


@pytest.mark.parametrize("relative", list(INPUTS))
def test_evo_reads_camlies_tum_and_kitti_outputs_as_the_same_poses(cli, tmp_path, realworld, relative):
    source = realworld(relative)
    args = [str(source), "--every", str(INPUTS[relative]), "-n", "40"]
    for fmt in ("tum", "kitti"):
        result = cli("interp", *args, "-f", fmt, "-o", str(tmp_path / f"p.{fmt}"))
        assert result.exit_code == 0, result.stderr
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        path = interpolate(readers.load(source, every=INPUTS[relative]), 40).to_axes("opencv")
    expected = np.array(path.poses)
    scale = max(1.0, float(np.linalg.norm(path.positions, axis=1).max()))
    tum = file_interface.read_tum_trajectory_file(str(tmp_path / "p.tum"))
    kitti = file_interface.read_kitti_poses_file(str(tmp_path / "p.kitti"))
    np.testing.assert_array_equal(tum.timestamps, path.times)
    for name, poses in (("tum", evo_poses(tum)), ("kitti", evo_poses(kitti))):
        assert poses.shape == expected.shape, name
        np.testing.assert_allclose(poses[:, :3, 3], expected[:, :3, 3], rtol=0, atol=TOL * scale, err_msg=name)
        np.testing.assert_allclose(poses[:, :3, :3], expected[:, :3, :3], rtol=0, atol=TOL, err_msg=name)
    np.testing.assert_allclose(evo_poses(tum), evo_poses(kitti), rtol=0, atol=TOL * scale)


def test_a_nerf_input_gives_tum_in_the_optical_frame(cli, tmp_path, realworld):
    """Issue 7 item 2: TUM from a NeRF (OpenGL) input used to come out in OpenGL axes while KITTI of
    the same run was OpenCV; evo users compared it with optical-frame poses, 180 degrees off."""
    lego = str(realworld("nerf/lego15/transforms_train.json"))
    for fmt in ("tum", "kitti"):
        assert cli("interp", lego, "-n", "30", "-f", fmt, "-o", str(tmp_path / f"p.{fmt}")).exit_code == 0
    assert (tmp_path / "p.tum").read_text().splitlines()[0].endswith("camera axes opencv")
    tum = evo_poses(file_interface.read_tum_trajectory_file(str(tmp_path / "p.tum")))
    kitti = evo_poses(file_interface.read_kitti_poses_file(str(tmp_path / "p.kitti")))
    np.testing.assert_allclose(tum, kitti, rtol=0, atol=TOL)
    # the optical frame: a NeRF camera looks down its -z, so the TUM camera's +z is that direction
    keys = readers.load(lego)
    np.testing.assert_allclose(tum[0, :3, 2], -keys.poses[0, :3, 2], rtol=0, atol=TOL)
    np.testing.assert_allclose(tum[-1, :3, 2], -keys.poses[-1, :3, 2], rtol=0, atol=TOL)


# ---------------------------------------------------------------------------------------------
# camlie's readers and evo's, on the same real files


@pytest.mark.parametrize("relative, read", [
    ("tum/fr2_desk_ORB_kf_mono.txt", "read_tum_trajectory_file"),
    ("tum/freiburg1_xyz-groundtruth.txt", "read_tum_trajectory_file"),
    ("tum/georeferenced.tum", "read_tum_trajectory_file"),
    ("kitti/KITTI_00_gt.txt", "read_kitti_poses_file"),
    ("euroc/V102_groundtruth.csv", "read_euroc_csv_trajectory"),
])
def test_camlie_reads_the_real_file_as_evo_does(realworld, relative, read):
    source = realworld(relative)
    theirs = getattr(file_interface, read)(str(source))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        ours = readers.load(source)
    assert ours.axes == "opencv"
    poses = evo_poses(theirs)
    scale = max(1.0, float(np.abs(poses[:, :3, 3]).max()))
    # KITTI's 7-digit rotations are projected onto SO(3) by camlie (within 1e-6 of orthonormal)
    rotation_tol = 2e-6 if read == "read_kitti_poses_file" else 4e-15
    np.testing.assert_allclose(ours.positions, poses[:, :3, 3], rtol=0, atol=1e-15 * scale)
    np.testing.assert_allclose(ours.poses[:, :3, :3], poses[:, :3, :3], rtol=0, atol=rotation_tol)
    if hasattr(theirs, "timestamps"):
        np.testing.assert_allclose(ours.times, theirs.timestamps, rtol=1e-15, atol=0)


# ---------------------------------------------------------------------------------------------
# The EuRoC reader


def test_euroc_is_found_by_its_header_and_its_times_are_the_nanoseconds(realworld):
    source = realworld("euroc/V102_groundtruth.csv")
    text = source.read_text()
    assert readers.detect(str(source), text) == "euroc"
    assert readers.detect("data.csv", text) == "euroc" and readers.detect("<stdin>", text) == "euroc"
    keys = readers.load(source)
    rows = [line.split(",") for line in text.splitlines()[1:]]
    assert len(keys) == len(rows) == 16702 and keys.axes == "opencv"
    # every time is the nearest double to its nanosecond stamp
    exact = [float(Fraction(int(row[0]), 10**9)) for row in rows]
    np.testing.assert_array_equal(keys.times, exact)
    # positions and the body-to-world quaternion, scalar first in the file
    k = 4321
    np.testing.assert_array_equal(keys.positions[k], [float(x) for x in rows[k][1:4]])
    w, x, y, z = (float(v) for v in rows[k][4:8])
    from scipy.spatial.transform import Rotation

    expected = Rotation.from_quat([x, y, z, w]).as_matrix()
    np.testing.assert_allclose(keys.poses[k, :3, :3], expected, rtol=0, atol=1e-15)
    assert readers.load(source, axes="opengl").axes == "opengl"


def test_an_euroc_file_and_evos_tum_conversion_of_it_are_the_same_cameras(tmp_path, realworld):
    source = realworld("euroc/V102_groundtruth.csv")
    converted = tmp_path / "V102.tum"
    file_interface.write_tum_trajectory_file(str(converted), file_interface.read_euroc_csv_trajectory(str(source)))
    euroc, tum = readers.load(source, every=100), readers.load(converted, every=100)
    assert euroc.axes == tum.axes == "opencv"
    np.testing.assert_allclose(euroc.poses, tum.poses, rtol=0, atol=4e-15)
    np.testing.assert_allclose(euroc.times, tum.times, rtol=1e-15, atol=0)


def test_camlie_interp_of_euroc_with_every(cli, realworld):
    source = str(realworld("euroc/V102_groundtruth.csv"))
    result = cli("interp", source, "--every", "2000", "-n", "4", "-f", "tum")
    assert result.exit_code == 0, result.stderr
    lines = [line.split() for line in result.stdout.splitlines() if not line.startswith("#")]
    keys = readers.load(source)
    assert float(lines[0][0]) == keys.times[0] and float(lines[-1][0]) == keys.times[-1]
    np.testing.assert_array_equal([float(v) for v in lines[-1][1:4]], keys.positions[-1])


HEADER = "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"


@pytest.mark.parametrize("body, says", [
    ("1000000000,0,0,0,1,0,0,0\n2000000000,1,0,x,1,0,0,0\n", r"line 3: 'x' is not a number.*p_RS_R_z|p_RS_R_z.*line 3: 'x' is not a number"),
    ("1000000000,0,0,0,1,0,0,0\n2000000000,1,0,0,1,0,0\n", r"line 3: has 7 values, not 8"),
    ("1000000000,0,0,0,1,0,0,0\n", r"1 pose\(s\)"),
    ("1000000000,0,0,0,1,0,0,0\n2000000000,1,0,0,0,0,0,0\n", r"line 3: the quaternion is zero"),
    ("2000000000,0,0,0,1,0,0,0\n1000000000,1,0,0,1,0,0,0\n", r"line 3.*time"),
])
def test_bad_euroc_rows_name_the_file_line_and_column(tmp_path, body, says):
    import re

    (tmp_path / "data.csv").write_text(HEADER + body)
    with pytest.raises(InputError) as caught:
        readers.load(tmp_path / "data.csv")
    message = str(caught.value)
    assert "data.csv" in message and re.search(says, message), message


def test_an_euroc_header_without_a_quaternion_column_is_refused(tmp_path):
    (tmp_path / "data.csv").write_text(HEADER.replace("q_RS_y [], ", "") + "1,0,0,0,1,0,0\n2,1,0,0,1,0,0\n")
    with pytest.raises(InputError, match="lacks the column.*q_RS_y"):
        readers.load(tmp_path / "data.csv", "euroc")
