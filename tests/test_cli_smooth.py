"""``camlie smooth`` and the smoothness numbers of ``camlie metrics``, end to end: a noisy TUM file
smoothed by the installed command (exit code, the report on standard error, evo reading the output
at the input's timestamps), --json, -n/--fps, --max-residual, refusals (exit 2, no file), and the
real TUM, KITTI and EuRoC files of the corpus with the default smoothing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from camlie.export import write
from camlie.metrics import path_metrics, stability
from camlie.path import CameraPath
from camlie.readers import read_keyframes
from tests.smoothing_cases import errors, noisy, orbit

file_interface = pytest.importorskip("evo.tools.file_interface")


@pytest.fixture
def recording(tmp_path):
    """A noisy 30 Hz orbit (3 cm, 1 degree, 1% outliers of 50 cm and 15 degrees) as a TUM file."""
    times, truth = orbit(900)
    rec = noisy(times, truth, 0.03, 1.0, seed=4)
    path = tmp_path / "noisy.tum"
    write(CameraPath(times + 1.7e9, rec.poses, axes="opencv"), str(path))
    return path, rec


def test_smooth_writes_the_path_at_the_input_times_that_evo_reads_and_reports_on_stderr(sh, recording, tmp_path):
    source, rec = recording
    out = tmp_path / "smooth.tum"
    run = sh("smooth", str(source), "-o", str(out))
    assert run.exit_code == 0, run.stderr
    assert run.stdout == ""
    for text in ("900 poses smoothed (lie, cauchy loss", "cut-off period", "residual, translation",
                 "linear jerk RMS", "stability score, rotation", "poses stand out"):
        assert text in run.stderr
    theirs = file_interface.read_tum_trajectory_file(str(out))
    mine = read_keyframes(str(source))
    assert np.array_equal(theirs.timestamps, mine.times)
    move, _ = errors(np.array(theirs.poses_se3), rec.truth)
    noise_move, _ = errors(rec.poses, rec.truth)
    assert np.sqrt(np.mean(move[rec.inliers] ** 2)) < np.sqrt(np.mean(noise_move[rec.inliers] ** 2)) / 4


def test_smooth_at_times_with_an_offset_and_hold(cli, recording, tmp_path):
    """--at-times are output times (input time + --time-offset), written exactly; the poses are the
    smoothed path's at each time minus the offset; past the end, refused, or held with --extrapolate hold."""
    import camlie

    source, rec = recording
    stamps = tmp_path / "stamps.txt"
    asked = 1.7e9 + np.array([0.5, 3.25, 10.0, 29.9]) + 0.2
    stamps.write_text("# image times\n" + "\n".join(repr(t) for t in asked.tolist()) + "\n")
    out = tmp_path / "at.tum"
    run = cli("smooth", str(source), "--at-times", str(stamps), "--time-offset", "0.2", "-o", str(out))
    assert run.exit_code == 0, run.stderr
    written = read_keyframes(str(out))
    assert np.array_equal(written.times, asked)
    expected = camlie.smooth(read_keyframes(str(source)))(asked - 0.2).to_axes(written.axes)
    np.testing.assert_allclose(written.poses, expected.poses, rtol=0, atol=1e-9)
    late = f"{1.7e9 + 29.5:.17g},{1.7e9 + 40:.17g}"
    refused = cli("smooth", str(source), "--at-times", late, "-o", str(tmp_path / "late.tum"))
    assert refused.exit_code == 2 and "after the path's end" in refused.stderr and not (tmp_path / "late.tum").exists()
    held = cli("smooth", str(source), "--at-times", late, "--extrapolate", "hold", "-o", str(tmp_path / "held.tum"))
    assert held.exit_code == 0, held.stderr
    fitted = camlie.smooth(read_keyframes(str(source)))
    end = fitted(np.array([fitted.end])).to_axes(written.axes)
    back = read_keyframes(str(tmp_path / "held.tum"))
    assert back.times.tolist() == [1.7e9 + 29.5, 1.7e9 + 40]
    np.testing.assert_allclose(back.poses[1], end.poses[0], rtol=0, atol=1e-9)


def test_smooth_at_an_fps_numbers_chan_frames_on_that_grid(cli, recording, tmp_path):
    """--fps 7.3: the .chan's frames are 1, 2, ... on the 7.3 fps grid (not the mean rate), the last
    one the recording's end, a fraction of a frame after the one before."""
    source, _ = recording
    out = tmp_path / "smooth.chan"
    assert cli("smooth", str(source), "--fps", "7.3", "-o", str(out)).exit_code == 0
    frames = np.loadtxt(out)[:, 0]
    span = 899 / 30
    assert frames[0] == 1.0 and np.array_equal(frames[:-1], np.arange(1, len(frames)))
    assert frames[-1] == pytest.approx(1 + span * 7.3, abs=1e-6) and 0 < frames[-1] - frames[-2] < 1


def test_smooth_json_frames_and_max_residual(cli, recording, tmp_path):
    source, rec = recording
    out = tmp_path / "smooth.csv"
    run = cli("smooth", str(source), "-o", str(out), "--json", "-n", "50", "--max-residual", "0.25,8", "-m", "quaternion")
    assert run.exit_code == 0, run.stderr
    report = json.loads(run.stdout)[str(source)]
    assert report["method"] == "quaternion" and report["poses"] == 900
    assert report["rejected"] == np.count_nonzero(~rec.inliers)
    injected = set(np.flatnonzero(~rec.inliers).tolist())
    assert 0 < len(injected) <= len(report["outliers"])  # every one listed (the list holds up to 20)
    assert {o["pose"] for o in report["outliers"] if o["rejected"]} == injected  # rejected: exactly the injected ones
    residuals = [o["normalised"] for o in report["outliers"]]
    assert residuals == sorted(residuals, reverse=True)  # the furthest first
    assert report["stability_translation_after"] > 0.95 > 0.05 > report["stability_translation_before"]
    written = read_keyframes(str(out))
    assert len(written) == 50 and written.times[0] == pytest.approx(1.7e9) and written.times[-1] == pytest.approx(1.7e9 + 899 / 30)
    run = cli("smooth", str(source), "-o", str(tmp_path / "fps.tum"), "--fps", "10", "--smoothing", "2")
    assert run.exit_code == 0 and len(read_keyframes(str(tmp_path / "fps.tum"))) == 301  # 0 to 29.9 s, and the end
    assert "cut-off period 2 s (translation), 2 s (rotation), as given" in run.stderr


REFUSED = [
    (["--json"], "--json prints the report on standard output"),
    (["--max-residual", "a,b", "-o", "{out}"], "--max-residual must be UNITS,DEGREES"),
    (["--in-fps", "10", "-o", "{out}"], "--in-fps is for poses without them"),
    (["-n", "10", "--fps", "5", "-o", "{out}"], "give one of -n, --fps and --at-times"),
    (["-m", "linear", "-o", "{out}"], "'linear' is not one of"),
    (["--loss", "l1", "-o", "{out}"], "'l1' is not one of"),
]


def test_smooth_refuses_bad_options_with_exit_2_and_no_file(sh, cli, recording, tmp_path):
    """Each refusal before any fitting; the first through the installed command (exit code, no traceback)."""
    source, _ = recording
    out = tmp_path / "never.tum"
    for i, (args, message) in enumerate(REFUSED):
        run = (sh if i == 0 else cli)("smooth", str(source), *[a.replace("{out}", str(out)) for a in args])
        assert run.exit_code == 2 and message in run.stderr and "Traceback" not in run.stderr
        assert not out.exists()


@pytest.mark.parametrize(("name", "args"), [
    ("tum/freiburg1_xyz-rgbdslam.txt", ["--select", ":400"]),
    ("kitti/KITTI_00_gt.txt", ["--in-fps", "10", "--select", ":400"]),
    ("euroc/V102_groundtruth.csv", ["--select", ":600"]),
])
def test_smooth_runs_on_the_real_files_with_its_default(cli, realworld, tmp_path, name, args):
    source = realworld(name)
    out = tmp_path / "out.csv"
    run = cli("smooth", str(source), "-o", str(out), "--json", *args)
    assert run.exit_code == 0, run.stderr
    report = json.loads(run.stdout)[str(source)]
    assert report["converged"] and report["smoothing_from_data"]
    assert report["residual_translation_rms"] < 10 * report["noise_translation"] * 3**0.5
    assert report["linear_jerk_rms_after"] < report["linear_jerk_rms_before"]
    assert len(read_keyframes(str(out))) == report["poses"]


def test_kitti_without_a_frame_rate_is_refused(cli, realworld, tmp_path):
    run = cli("smooth", str(realworld("kitti/KITTI_00_gt.txt")), "-o", str(tmp_path / "k.csv"))
    assert run.exit_code == 2 and "give their frame rate, --in-fps" in run.stderr


def test_metrics_reports_the_stability_score_and_jerk(cli, recording):
    source, rec = recording
    run = cli("metrics", str(source), "--json")
    numbers = json.loads(run.stdout)[str(source)]
    assert numbers["stability"] == min(numbers["stability_translation"], numbers["stability_rotation"]) < 0.05
    smooth = path_metrics(rec.times, rec.truth)
    assert smooth.stability > 0.95 and smooth.linear_jerk_rms < 1e-3 * numbers["linear_jerk_rms"]


def test_the_stability_score_is_unchanged_by_the_camera_axes_and_none_for_a_still_channel():
    times, truth = orbit(300)
    flip = np.diag([1.0, -1.0, -1.0, 1.0])
    assert path_metrics(times, truth @ flip).stability == pytest.approx(path_metrics(times, truth).stability, abs=1e-12)
    still = truth.copy()
    still[:, :3, :3] = np.eye(3)
    assert path_metrics(times, still).stability_rotation is None
    assert stability(times[:20], np.ones((19, 6))) == (None, None)  # 0.63 s: no frequency in (0, 1] Hz
