"""The preview page: one self-contained HTML file that shows a camera path in the browser.

:func:`write_page` fits the path (:class:`~camlie.spline.CameraSpline`, the options of ``camlie
interp``), and writes ``page.html`` (this package's data file) with the path's data embedded as
JSON: the centre trajectory, camera frusta along it, the keys (where the camera passes them, as
frusta), their ``look_at`` targets, an optional scene (:mod:`camlie.view.scene`), a timeline to
scrub and play, and a button to look through the camera. The page loads three.js
(:data:`THREE_VERSION`, the version the tests install) from :data:`CDN` through an import map;
nothing else is fetched.

The embedded frames: all of the path's frames up to :data:`MAX_EMBEDDED`; above that, that many of
them evenly by number (the first and last included) and every key's time. Poses are in the world
of the keys and OpenGL camera axes (three.js's: looks down -z, +y up), quaternions ``x, y, z, w``,
sign-continuous. At an embedded frame's time the page's camera is that frame exactly (float64 JSON
numbers, shortest round-trip text, and three.js's float64 ``Vector3``/``Quaternion``); between two
it lerps the centre and slerps the orientation. How far that is from camlie's path is measured
when the page is made, at a quarter, half and three quarters of every interval (:data:`PROBES`),
and embedded as ``between``: the largest centre error (scene units) and angle (radians).
The drawing uses float32 buffers relative to an ``origin`` (the centre of the path's box) so that
georeferenced paths draw without jitter.

The test hook: ``window.camlie = {ready, seek(t), cameraPose(), lookThrough(on), data}``; ``ready``
a Promise settled when the scene is loaded and the first frame drawn; ``seek(t)`` puts the camera
at clock time ``t`` (seconds, clamped to the path); ``cameraPose()`` ``{time, position: [x, y, z],
quaternion: [x, y, z, w], fov}`` of the camera the page looks through.
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from camlie._version import __version__
from camlie.choices import WorldUp
from camlie.keyframes import Keyframes
from camlie.view.scene import read_scene, relative_to

if TYPE_CHECKING:
    from camlie.spline import CameraSpline
    from camlie.timing import FrameTimes

THREE_VERSION = "0.187.0"
"""The three.js the page loads: the version of tests/js/package.json (tests/test_view.py checks)."""
CDN = f"https://cdn.jsdelivr.net/npm/three@{THREE_VERSION}/"
"""Where the page's import map finds three.js (``build/three.module.js``) and its add-ons
(``examples/jsm/``)."""
MAX_EMBEDDED = 5000
"""The most frames the page embeds (about 170 bytes each); a longer path is decimated to this many."""
FRUSTA = 24
"""About this many camera frusta are drawn along the path (and one at every key)."""
DEFAULT_ASPECT = 16 / 9
"""Width / height of the frusta and of the view through the camera when the keys give no image size
(camlie's default render size, 1920x1080)."""


@dataclass(frozen=True)
class Page:
    """A written page: its ``data`` (the embedded JSON's content) and the size of the file in bytes."""

    data: dict[str, Any]
    size: int


def write_page(
    keys: Keyframes,
    output: str | Path,
    frames: int | None = None,
    *,
    fps: float | None = None,
    open_seam: bool = False,
    scene: str | Path | None = None,
    world_up: WorldUp = "y",
    max_bytes: int | None = None,
    title: str | None = None,
    **shape: Any,
) -> Page:
    """Write the preview page of ``keys``'s path to ``output`` (atomically). ``frames``, ``fps``
    and ``open_seam`` choose the frames as :meth:`CameraSpline.frame_grid` does; ``shape`` is
    :class:`CameraSpline`'s keywords (``method``, ``curve``, ``speed``, ...). ``scene``: a glTF/GLB
    file, a PLY point cloud or a COLMAP ``points3D.txt``/``.bin`` to show with it (:mod:`camlie.view.scene`;
    no larger than ``max_bytes``), ``world_up``: the keys' world's up axis, to which a glTF scene
    (Y-up) is turned. ``title``: the page's title (default: ``output``'s name)."""
    from camlie.export import atomic_output
    from camlie.spline import CameraSpline

    spline = CameraSpline(keys, **shape)
    grid = spline.frame_grid(frames, fps, open_seam)
    shown = None if scene is None else read_scene(scene, world_up=world_up, max_bytes=max_bytes)
    data = page_data(spline, grid, keys, title=title or Path(output).stem, scene=shown)
    text = render(data).encode("utf-8")
    with atomic_output(Path(output)) as stream:
        stream.write(text)
    return Page(data, len(text))


def page_data(spline: CameraSpline, grid: FrameTimes, keys: Keyframes, *, title: str, scene: dict[str, Any] | None = None) -> dict[str, Any]:
    """The page's JSON: the ``spline`` at the frames of ``grid`` (:class:`~camlie.timing.FrameTimes`),
    decimated past :data:`MAX_EMBEDDED`, the keys, their targets, and ``scene``
    (:func:`camlie.view.scene.read_scene`'s)."""
    count = len(grid)
    decimated = count > MAX_EMBEDDED
    if decimated:
        picked = grid.at(np.unique(np.round(np.linspace(0, count - 1, MAX_EMBEDDED)).astype(int)))
        inside = spline.key_times[(spline.key_times > picked[0]) & (spline.key_times < picked[-1])]
        times = np.unique(np.concatenate([picked, inside]))
    else:
        times = grid.between(0)
    path = spline(times).to_axes("opengl")
    cuts = path.cut_frames()
    positions, quaternions = path.positions, path.quaternions
    at_keys = spline(spline.key_times).to_axes("opengl")
    extent_points = [positions, at_keys.positions]
    targets = None
    if keys.targets is not None:
        aimed = np.all(np.isfinite(keys.targets), axis=1)
        targets = [list(map(float, t)) if ok else None for t, ok in zip(keys.targets, aimed)]
        extent_points.append(keys.targets[aimed])
    every = np.concatenate(extent_points)
    low, high = every.min(axis=0), every.max(axis=0)
    origin = (low + high) / 2
    size = spline.size
    return {
        "camlie": __version__,
        "title": title,
        "method": spline.method,
        "curve": spline.curve,
        "loop": bool(spline.loop),
        "up": list(map(float, np.asarray(keys.up, dtype=float) / np.linalg.norm(keys.up))),
        "aspect": size[0] / size[1] if size else DEFAULT_ASPECT,
        "origin": list(map(float, origin)),
        "extent": float(np.max(high - low)),
        "frames": count,
        "start": float(spline.start),
        "end": float(spline.end),
        "decimated": decimated,
        "times": times.tolist(),
        "positions": positions.ravel().tolist(),
        "quaternions": quaternions.ravel().tolist(),
        "fov": None if path.fov is None else np.asarray(path.fov, dtype=float).tolist(),
        "cuts": cuts.tolist(),
        "between": between_error(spline, times, positions, quaternions, cuts),
        "frusta": FRUSTA,
        "keys": {
            "times": spline.key_times.tolist(),
            "positions": at_keys.positions.ravel().tolist(),
            "quaternions": at_keys.quaternions.ravel().tolist(),
            "fov": None if at_keys.fov is None else np.asarray(at_keys.fov, dtype=float).tolist(),
            "targets": targets,
        },
        "scene": relative_to(scene, origin),
    }


PROBES = (0.25, 0.5, 0.75)
"""Where in every interval between embedded frames :func:`between_error` measures: a chord's
leading error term, ``s (1 - s)``, peaks at 1/2; the next, ``s (1 - s) (1 - 2 s)`` (the only one
where the first vanishes, as for a turn at a steady rate), near 1/4 and 3/4 (at 0.21 and 0.79)."""


def between_error(spline: CameraSpline, times: np.ndarray, positions: np.ndarray, quaternions: np.ndarray,
                  cuts: np.ndarray | None = None) -> dict[str, float]:
    """How far the page's camera (centres lerped, orientations slerped between the embedded frames
    at ``times``; held at the earlier frame of an interval that ends at a cut, the frames ``cuts``)
    is from ``spline``'s, at the :data:`PROBES` of every interval: ``{"position": largest centre
    distance, "angle": largest angle (radians)}``. The quaternions are unit and sign-continuous, as
    three.js's slerp takes them."""
    if len(times) < 2:
        return {"position": 0.0, "angle": 0.0}
    worst = {"position": 0.0, "angle": 0.0}
    q0, q1 = quaternions[:-1], quaternions[1:].copy()
    ends = positions[1:].copy()
    if cuts is not None and len(cuts):  # the page holds the earlier frame up to the cut
        q1[cuts - 1], ends[cuts - 1] = q0[cuts - 1], positions[cuts - 1]
    half = np.arctan2(np.linalg.norm(q1 - q0, axis=1), np.linalg.norm(q1 + q0, axis=1))  # half the turn, accurately
    for s in PROBES:
        exact = spline(times[:-1] + s * (times[1:] - times[:-1])).to_axes("opengl")
        centre = positions[:-1] + s * (ends - positions[:-1])
        sine = np.sin(2 * half)
        still = sine < 1e-300
        a = np.where(still, 1 - s, np.sin((1 - s) * 2 * half) / np.where(still, 1, sine))
        b = np.where(still, s, np.sin(s * 2 * half) / np.where(still, 1, sine))
        slerped = a[:, None] * q0 + b[:, None] * q1
        slerped /= np.linalg.norm(slerped, axis=1, keepdims=True)
        worst["position"] = max(worst["position"], float(np.linalg.norm(exact.positions - centre, axis=1).max()))
        worst["angle"] = max(worst["angle"], float(angle_between(slerped, exact.quaternions).max()))
    return worst


def angle_between(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The rotation angles from unit quaternions ``p`` to ``q`` ``(N, 4)``, ``x, y, z, w``: of
    ``conj(p) q``, ``2 atan2(|vector part|, |scalar part|)`` (accurate near 0)."""
    w = np.sum(p * q, axis=1)
    vector = p[:, 3:] * q[:, :3] - q[:, 3:] * p[:, :3] - np.cross(p[:, :3], q[:, :3])
    return 2 * np.arctan2(np.linalg.norm(vector, axis=1), np.abs(w))


def render(data: dict[str, Any]) -> str:
    """The page: the template with the import map's URLs, the title and ``data`` filled in (JSON in a
    ``<script type="application/json">``, ``</`` escaped so that no text in it ends the script)."""
    template = resources.files("camlie.view").joinpath("page.html").read_text(encoding="utf-8")
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    return (template.replace("{{three}}", CDN).replace("{{title}}", html.escape(data["title"]))
            .replace("{{data}}", payload))
