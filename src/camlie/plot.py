"""Pictures of camera paths: the centre trajectory, a camera frustum every few frames, the keys.

Several paths (say the same keys with ``linear``, ``quaternion`` and ``lie``) go side by side, one
column each, with shared axis limits so they compare at a glance (the paper's Fig. 1); each entry of
``views`` (``3d``, ``top``, ``side``) is a row. Every axis has equal scales.

>>> import camlie
>>> from camlie.plot import plot_paths
>>> keys = camlie.read_keyframes("examples/orbit.yaml")                       # doctest: +SKIP
>>> paths = [camlie.interpolate(keys, 241, method=m) for m in ("linear", "quaternion", "lie")]  # doctest: +SKIP
>>> plot = plot_paths(paths, "orbit.png", keys=keys, views=("3d", "top"))  # doctest: +SKIP

What is drawn comes from the paths themselves, not from a separate computation: a trajectory line
holds ``path.positions`` (the CSV's ``x, y, z``), a frustum's apex is the position of its frame, and
its pyramid is the pose's camera axes (``-z`` forward and ``+y`` up in ``opengl`` axes, ``+z``
forward and ``-y`` up in ``opencv``; a small triangle on the top edge marks up). :class:`Plot`
records that geometry and the matplotlib artists that show it.

A non-rigid path (``linear``) is drawn from its raw, non-rigid matrices, so the non-rigidity shows.
By default (``nonrigid="pose"``) the frustum is ``path.poses``, the inverse of the lerped
world-to-camera matrix: the camera's actual pixel rays, so it points where the camera really looks;
between keys it grows, across the turn, by up to ``1 / cos(theta / 2)`` mid-segment for keys
``theta`` apart (1.41 for 90 degrees). ``nonrigid="extrinsic"`` draws the rows of the lerped
world-to-camera matrix instead, which are the lerp of the keys' camera orientations: the camera
shrinks, by ``cos(theta / 2)`` mid-segment, as the paper's Fig. 1(a) draws it, but the frustum then
points away from where that camera looks (11 degrees mid-segment in ``examples/orbit.yaml``).

matplotlib (the ``camlie[plot]`` extra) is imported only when a plot is made, and only its
object-oriented API is used (a :class:`matplotlib.figure.Figure` on an Agg canvas): no window
opens and a user's pyplot session and backend are left alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO, cast

import numpy as np

from camlie.choices import CurveName, MethodName
from camlie.errors import InputError
from camlie.keyframes import Keyframes
from camlie.path import CameraPath
from camlie.pinhole import DEFAULT_FOV

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.axes3d import Axes3D

VIEWS: tuple[str, ...] = ("3d", "top", "side", "lens")
"""``3d``; ``top``: looking down the world up axis (the x-z plane of a Y-up world); ``side``:
looking horizontally, up pointing up (the x-y plane of a Y-up world); ``lens``: the paths' lens,
focus, f-stop and roll channels (:data:`camlie.path.CHANNELS`) over time, a row each (``lens:fov``,
``lens:focus_distance`` ... in :attr:`Plot.views`), the key times dotted."""
CHANNEL_LABELS = {"fov": "fov (deg)", "focal_length": "focal length (mm)", "focus_distance": "focus distance (m)",
                  "fstop": "f-stop", "roll": "roll (deg)"}
"""The y-axis label of each channel of the ``lens`` view."""
FORMATS: dict[str, str] = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
"""Output file extension -> matplotlib format."""
FRUSTA_PER_PATH = 12
"""About this many frusta per path when ``frustum_every`` is not given."""
FRUSTUM_SIZE = 0.1
"""Default frustum depth, as a fraction of the scene's extent."""
ASPECT = 4.0 / 3.0
"""Frustum width / height."""
NONRIGID = ("pose", "extrinsic")
DPI = 110.0
"""Default resolution of a PNG (dots per inch; a 4-inch panel is 440 pixels)."""
OTHERS = "0.6"
"""The colour (matplotlib grey level) of ``draw_paths``'s other ``cameras``."""
MISSING = "camlie plot needs matplotlib: pip install 'camlie[plot]'"

_FORWARD = {"opengl": np.array([0.0, 0.0, -1.0]), "opencv": np.array([0.0, 0.0, 1.0])}
_UP = {"opengl": np.array([0.0, 1.0, 0.0]), "opencv": np.array([0.0, -1.0, 0.0])}
_RIGHT = np.array([1.0, 0.0, 0.0])
_NAMES = "xyz"


@dataclass(eq=False)
class Panel:
    """One path's column: what was drawn, in world coordinates, and the matplotlib objects.

    ``frames`` indices of the frames with a frustum; ``frusta`` ``(F, 5, 3)``: each frustum's
    apex (the frame's position) then its far corners top-left, top-right, bottom-right,
    bottom-left (top meaning the camera's up); ``axes`` view -> matplotlib Axes; ``artists``
    view -> kind (``cameras`` (the other cameras' centres, then their frusta), ``trajectory``, ``frusta``, ``planes`` (the frusta's far faces, filled),
    ``keys``, ``targets``) -> the artists drawn.
    """

    path: CameraPath
    label: str
    frames: np.ndarray
    frusta: np.ndarray
    axes: dict[str, Any] = field(default_factory=dict)
    artists: dict[str, dict[str, list[Any]]] = field(default_factory=dict)

    @property
    def trajectory(self) -> np.ndarray:
        """The centre trajectory drawn: ``path.positions`` ``(N, 3)``, broken by a row of ``NaN``
        before the first frame after each cut (a key's ``interpolation: step``: the camera jumps to
        the next key there, it does not travel)."""
        cuts = self.path.cut_frames()
        return self.path.positions if not len(cuts) else np.insert(self.path.positions, cuts, np.nan, axis=0)

    @property
    def rays(self) -> np.ndarray:
        """Unit directions ``(F, 3)`` of the frusta's centre rays (where each camera looks)."""
        ray = self.frusta[:, 1:].mean(axis=1) - self.frusta[:, 0]
        return ray / np.linalg.norm(ray, axis=1, keepdims=True)


@dataclass(frozen=True, eq=False)
class Cameras:
    """Other cameras drawn on every panel (``draw_paths``'s ``cameras``): their ``centres``
    ``(M, 3)`` and the ``frusta`` ``(F, 5, 3)`` (as :attr:`Panel.frusta`) of every few of them."""

    centres: np.ndarray
    frusta: np.ndarray

    @classmethod
    def of(cls, keys: Keyframes | None, every: int | None, depth: float) -> Cameras | None:
        if keys is None:
            return None
        n = len(keys)
        frames = _frames(n, max(1, round((n - 1) / (3 * FRUSTA_PER_PATH))) if every is None else every)
        fovs = keys.vertical_fovs()
        fov = None if fovs is None else fovs[frames]
        frusta = _pyramids(keys.poses[frames, :3, :3], keys.positions[frames], fov, keys.axes, depth)
        return cls(keys.positions, frusta)


@dataclass(eq=False)
class Plot:
    """A drawn figure: ``figure`` (a matplotlib Figure on an Agg canvas), one :class:`Panel` per
    path, the shared world ``limits`` ``(3, 2)`` of the 3D views (equal spans), the world ``up``,
    and ``display``: the rotation from world to the 3D axes' coordinates (the identity unless
    ``up`` is not +x, +y or +z; 3D artists hold ``world @ display.T``); ``cameras``: the other
    cameras drawn (``draw_paths``'s ``cameras``), or ``None``."""

    figure: Figure
    panels: list[Panel]
    limits: np.ndarray
    up: np.ndarray
    views: tuple[str, ...]
    display: np.ndarray
    cameras: Cameras | None = None

    def save(self, output: str | Path | BinaryIO, *, format: str | None = None, dpi: float | None = None) -> str:
        """Write the figure; see :func:`save`."""
        return save(self.figure, output, format=format, dpi=dpi)


def format_for(output: str | Path | BinaryIO, format: str | None = None) -> str:
    """The image format: ``format`` (``png``, ``svg``, ``pdf``) if given, else from the file's
    extension; an :class:`InputError` for anything else."""
    choices = ", ".join(FORMATS)
    if format is not None:
        if format.lower() not in FORMATS.values():
            raise InputError(f"unknown plot format {format!r}; choose one of {', '.join(FORMATS.values())}")
        return format.lower()
    name = output if isinstance(output, (str, Path)) else getattr(output, "name", None)
    if not isinstance(name, (str, Path)):
        raise InputError(f"cannot tell the plot format of a stream; pass format= ({', '.join(FORMATS.values())})")
    suffix = Path(name).suffix.lower()
    if suffix not in FORMATS:
        raise InputError(f"cannot tell the plot format of '{name}' from its extension; use one of {choices}")
    return FORMATS[suffix]


def plot_paths(
    paths: CameraPath | Sequence[CameraPath],
    output: str | Path | BinaryIO,
    *,
    format: str | None = None,
    dpi: float | None = None,
    **options: Any,
) -> Plot:
    """Draw ``paths`` (see :func:`draw_paths` for ``options``) and write the picture to ``output``
    (a file name or a binary stream) as PNG, SVG or PDF, chosen by ``format`` or the extension.

    A file appears only once completely written (a temporary file beside it, then renamed), so a
    failure leaves nothing behind. Returns the :class:`Plot`.
    """
    fmt = format_for(output, format)
    plot = draw_paths(paths, **options)
    save(plot.figure, output, format=fmt, dpi=dpi)
    return plot


def draw_paths(
    paths: CameraPath | Sequence[CameraPath],
    *,
    keys: Keyframes | Sequence[Keyframes] | None = None,
    views: str | Sequence[str] = ("3d",),
    frustum_every: int | None = None,
    frustum_size: float = FRUSTUM_SIZE,
    labels: Sequence[str] | None = None,
    cameras: Keyframes | None = None,
    cameras_every: int | None = None,
    up: Sequence[float] | None = None,
    nonrigid: str = "pose",
    title: str | None = None,
    panel_size: float = 4.0,
    elev: float = 45.0,
    azim: float = -55.0,
) -> Plot:
    """A figure of ``paths`` side by side, one column each, one row per view, shared limits.

    ``keys``: keyframes to mark on every panel (or one :class:`Keyframes` per path), with their
    look-at targets where they have them. ``views``: any of ``3d``, ``top``, ``side`` and ``lens``
    (a sequence or a comma-separated string), one row each, in that order (``lens``: a row per
    channel the paths have, over time). ``frustum_every``: a frustum at
    frames ``0, K, 2K, ...`` and the last (default: about ``FRUSTA_PER_PATH`` per path; ``0`` for
    none). ``frustum_size``: frustum depth as a fraction of the scene's extent. ``labels``: one
    title per path (default: the method, with the curve when the paths' curves differ). ``up``:
    ``cameras``: other cameras drawn in grey on every panel, each centre a dot and a frustum every
    ``cameras_every`` of them (default: about ``3 * FRUSTA_PER_PATH`` in all): a capture's cameras
    under a path generated from it, or the recorded poses a path was smoothed from. ``up``:
    the world up vector (default: the keys', else ``(0, 1, 0)``); the 3D view keeps it vertical
    and ``top`` looks down it. ``nonrigid``: how a non-rigid path's frusta are drawn
    (``pose`` or ``extrinsic``, see the module's documentation). ``elev``, ``azim``: the 3D view
    direction in degrees.
    """
    paths = [paths] if isinstance(paths, CameraPath) else list(paths)
    if not paths or not all(isinstance(p, CameraPath) for p in paths):
        raise InputError("plot needs one or more camera paths")
    views = _lens_rows(_views(views), paths)
    key_sets = _key_sets(keys, len(paths))
    labels = _labels(paths, labels)
    if nonrigid not in NONRIGID:
        raise InputError(f"nonrigid must be one of {', '.join(NONRIGID)}, not {nonrigid!r}")
    for name, every in (("frustum_every", frustum_every), ("cameras_every", cameras_every)):
        if every is not None and (isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 0):
            raise InputError(f"{name} must be a whole number >= 0, not {every!r}")
    if cameras is not None and not isinstance(cameras, Keyframes):
        raise InputError(f"cameras must be Keyframes, not {type(cameras).__name__}")
    if not (isinstance(frustum_size, (int, float)) and math.isfinite(frustum_size) and frustum_size > 0):
        raise InputError(f"frustum_size must be a positive number, not {frustum_size!r}")
    up_vec = _up(up, key_sets)
    for p in paths:
        if len(p) == 0 or not np.all(np.isfinite(p.poses)):
            raise InputError("cannot plot a path with no frames or non-finite poses")

    figure_cls, canvas_cls = _matplotlib()

    extent = _extent(paths, key_sets + [cameras])
    depth = frustum_size * (extent if extent > 0 else 1.0)
    panels = []
    for p, label in zip(paths, labels):
        frames = _frames(len(p), frustum_every)
        panels.append(Panel(p, label, frames, frustum_corners(p, frames, depth, nonrigid)))
    others = Cameras.of(cameras, cameras_every, depth / 2.0)
    limits = _limits(panels, key_sets + [cameras])
    display = _display_rotation(up_vec)

    rows, cols = len(views), len(panels)
    head = 0.45 if title else 0.0  # inches for the figure's title
    heights = [panel_size * (LENS_ROW if view.startswith("lens:") else 1.0) for view in views]
    width, height = panel_size * cols, sum(heights) + head
    figure = figure_cls(figsize=(width, height))
    canvas_cls(figure)
    grid = figure.add_gridspec(rows, cols, height_ratios=heights)
    lens = any(view.startswith("lens:") for view in views)  # room for the channels' labels and the time axis
    bottom = 0.55 if views[-1].startswith("lens:") else 0.35
    figure.subplots_adjust(left=(0.7 if lens else 0.5) / width, right=1.0 - 0.15 / width, bottom=bottom / height,
                           top=1.0 - (head + 0.3) / height, wspace=0.3 if lens else 0.25, hspace=0.35 if lens else 0.3)
    if title:
        figure.suptitle(title, y=1.0 - 0.12 / height)
    for row, view in enumerate(views):
        for col, (panel, keyset) in enumerate(zip(panels, key_sets)):
            colour = f"C{col % 10}"
            if view == "3d":
                ax3d = cast("Axes3D", figure.add_subplot(grid[row, col], projection="3d"))
                panel.artists[view] = _draw_3d(ax3d, panel, keyset, others, colour, limits, up_vec, display, elev, azim)
                ax: Axes = ax3d
            elif view.startswith("lens:"):
                ax = figure.add_subplot(grid[row, col])
                panel.artists[view] = _draw_channel(ax, panel.path, view.removeprefix("lens:"), colour, last=row == rows - 1)
            else:
                ax = figure.add_subplot(grid[row, col])
                panel.artists[view] = _draw_2d(ax, panel, keyset, others, colour, limits, _plane(view, up_vec))
            panel.axes[view] = ax
            if row == 0 or not view.startswith("lens:"):
                ax.set_title(panel.label if row == 0 else f"{panel.label} ({view})", fontsize=11)
    return Plot(figure, panels, limits, up_vec, views, display, others)


def save(figure: Figure, output: str | Path | BinaryIO, *, format: str | None = None, dpi: float | None = None) -> str:
    """Write ``figure`` to ``output`` (a file name, written atomically, or a binary stream) as
    ``format`` (else from the extension). Output carries no creation date, so the same figure
    gives the same file. Returns the format."""
    from camlie.export import atomic_output

    fmt = format_for(output, format)
    _matplotlib()
    import matplotlib

    metadata = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
    with matplotlib.rc_context({"svg.hashsalt": "camlie"}):
        if isinstance(output, (str, Path)):
            with atomic_output(Path(output)) as stream:
                figure.savefig(stream, format=fmt, dpi=dpi or DPI, metadata=metadata)
        else:
            figure.savefig(output, format=fmt, dpi=dpi or DPI, metadata=metadata)
    return fmt


def frustum_corners(path: CameraPath, frames: np.ndarray, depth: float, nonrigid: str = "pose") -> np.ndarray:
    """``(F, 5, 3)``: for each frame in ``frames``, its position, then the corners (top-left,
    top-right, bottom-right, bottom-left) of a pyramid ``depth`` deep along the camera's view
    direction, as wide as the frame's field of view (``DEFAULT_FOV`` without one), in world
    coordinates. The camera axes come from the pose (``path.axes`` decides which way is forward
    and up); a non-rigid path's from its raw matrices, unscaled (``nonrigid``)."""
    frames = np.asarray(frames, dtype=int)
    fov = None if path.fov is None else np.asarray(path.fov)[frames]
    return _pyramids(_bases(path, nonrigid)[frames], path.positions[frames], fov, path.axes, depth)


def _pyramids(basis: np.ndarray, apex: np.ndarray, fov: np.ndarray | None, axes: str, depth: float) -> np.ndarray:
    """:func:`frustum_corners` of cameras with axes ``basis`` ``(F, 3, 3)`` (columns, world) at ``apex``."""
    fov = np.full(len(apex), DEFAULT_FOV) if fov is None else np.where(np.isfinite(fov), fov, DEFAULT_FOV)
    half_h = depth * np.tan(np.radians(fov) / 2.0)
    half_w = ASPECT * half_h
    forward, up = _FORWARD[axes], _UP[axes]
    signs = np.array([[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]])  # (right, up) of TL, TR, BR, BL
    local = (depth * forward)[None, None] + signs[None, :, :1] * half_w[:, None, None] * _RIGHT + signs[None, :, 1:] * half_h[:, None, None] * up
    corners = apex[:, None] + np.einsum("fij,fcj->fci", basis, local)
    return np.concatenate([apex[:, None], corners], axis=1)


def render_demo(
    output: str | Path = "docs/orbit_methods.png",
    keys: str | Path = "examples/orbit.yaml",
    methods: Sequence[MethodName] = ("linear", "quaternion", "lie"),
    *,
    frames: int = 241,
    curve: CurveName = "piecewise",
    frustum_every: int = 15,
    **options: Any,
) -> Plot:
    """The README's picture: ``keys`` interpolated with each of ``methods`` side by side (run from
    the repository's root: ``python -c "from camlie.plot import render_demo; render_demo()"``).
    ``curve="piecewise"`` compares the methods key to key, as the paper's Fig. 1 does;
    ``frustum_every=15`` of 241 frames puts a frustum on every key and every mid-segment frame."""
    import warnings

    from camlie.errors import NotRigidWarning
    from camlie.readers import read_keyframes
    from camlie.spline import interpolate

    keyframes = read_keyframes(keys, "keys")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotRigidWarning)  # linear's: the point of the picture
        paths = [interpolate(keyframes, frames, method=m, curve=curve) for m in methods]
    options.setdefault("title", f"{Path(keys).name}: {len(keyframes)} keys, {frames} frames")
    return plot_paths(paths, output, keys=keyframes, frustum_every=frustum_every, **options)


# --- internals -------------------------------------------------------------------------------


def _matplotlib() -> tuple[type, type]:
    """The Figure and Agg canvas classes, or the install hint."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        import mpl_toolkits.mplot3d  # noqa: F401  (registers the "3d" projection)
    except ImportError:
        raise InputError(MISSING) from None
    return Figure, FigureCanvasAgg


def _views(views: str | Sequence[str]) -> tuple[str, ...]:
    names = [v.strip().lower() for v in (views.split(",") if isinstance(views, str) else views)]
    bad = [v for v in names if v not in VIEWS]
    if not names or bad:
        raise InputError(f"unknown view {bad[0]!r}; choose from {', '.join(VIEWS)}" if bad else f"give at least one view of {', '.join(VIEWS)}")
    if len(set(names)) != len(names):
        raise InputError(f"view {next(v for v in names if names.count(v) > 1)!r} is given twice")
    return tuple(names)


LENS_ROW = 0.5
"""The height of a ``lens`` row, as a fraction of a panel's."""


def _lens_rows(views: tuple[str, ...], paths: list[CameraPath]) -> tuple[str, ...]:
    """``views`` with ``lens`` replaced by a ``lens:NAME`` row per channel some path has."""
    if "lens" not in views:
        return views
    from camlie.path import CHANNELS

    names = [name for name in CHANNELS if any(getattr(p, name) is not None for p in paths)]
    if not names:
        raise InputError("the lens view draws the paths' lens, focus, f-stop and roll channels, and these paths have none; "
                         "give the keys a fov, focal_length, focus_distance, fstop or roll")
    at = views.index("lens")
    return views[:at] + tuple(f"lens:{name}" for name in names) + views[at + 1:]


def _draw_channel(ax: Axes, path: CameraPath, name: str, colour: str, last: bool) -> dict[str, list[Any]]:
    """Channel ``name`` of ``path`` over its times, the key times dotted (nothing where it has none)."""
    artists: dict[str, list[Any]] = {"channel": [], "keys": []}
    values = getattr(path, name)
    if values is not None:
        artists["channel"] = ax.plot(path.times, values, color=colour, lw=1.5)
    if path.key_times is not None:
        artists["keys"] = [ax.axvline(t, color="0.6", lw=0.8, ls=":") for t in path.key_times]
    ax.set_ylabel(CHANNEL_LABELS[name], fontsize=9)
    ax.tick_params(labelsize=8)
    if last:
        ax.set_xlabel("time (s)", fontsize=9)
    return artists


def _key_sets(keys: Keyframes | Sequence[Keyframes] | None, n: int) -> list[Keyframes | None]:
    if keys is None or isinstance(keys, Keyframes):
        return [keys] * n
    sets: list[Keyframes | None] = list(keys)
    if len(sets) != n or not all(isinstance(k, Keyframes) for k in sets):
        raise InputError(f"keys must be one Keyframes, or one per path ({n}), not {len(sets)} items")
    return sets


def _labels(paths: list[CameraPath], labels: Sequence[str] | None) -> list[str]:
    if labels is not None:
        labels = [str(label) for label in labels]
        if len(labels) != len(paths):
            raise InputError(f"give one label per path: {len(paths)} paths, {len(labels)} labels")
        return labels
    methods = {p.method for p in paths}
    curves = {p.curve for p in paths}
    if len(curves) > 1 and len(methods) == 1:
        return [p.curve for p in paths]
    return [f"{p.method}, {p.curve}" if len(curves) > 1 else p.method for p in paths]


def _up(up: Sequence[float] | np.ndarray | None, key_sets: list[Keyframes | None]) -> np.ndarray:
    if up is None:
        first = next((k for k in key_sets if k is not None), None)
        up = (0.0, 1.0, 0.0) if first is None else first.up
    try:
        vec = np.array(up, dtype=float)
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if vec.shape != (3,) or not np.all(np.isfinite(vec)) or np.linalg.norm(vec) < 1e-12:
        raise InputError(f"up must be a non-zero vector of 3 numbers, not {up!r}")
    return vec / np.linalg.norm(vec)


def _frames(n: int, every: int | None) -> np.ndarray:
    if every == 0:
        return np.zeros(0, dtype=int)
    if every is None:
        every = max(1, round((n - 1) / FRUSTA_PER_PATH))
    return np.unique(np.r_[np.arange(0, n, int(every)), n - 1])


def _bases(path: CameraPath, nonrigid: str) -> np.ndarray:
    """Camera axes in world coordinates, as columns ``(N, 3, 3)``."""
    if path.raw_extrinsics is not None and nonrigid == "extrinsic":
        return np.swapaxes(path.raw_extrinsics[:, :3, :3], 1, 2)
    return path.poses[:, :3, :3]


def _key_points(keyset: Keyframes | None) -> tuple[np.ndarray, np.ndarray]:
    if keyset is None:
        return np.zeros((0, 3)), np.zeros((0, 3))
    targets = np.zeros((0, 3)) if keyset.targets is None else keyset.targets[np.all(np.isfinite(keyset.targets), axis=1)]
    return keyset.positions, np.unique(targets, axis=0)


def _extent(paths: list[CameraPath], key_sets: list[Keyframes | None]) -> float:
    points = np.concatenate([p.positions for p in paths] + [np.concatenate(_key_points(k)) for k in key_sets])
    return float(np.max(points.max(axis=0) - points.min(axis=0)))


def _limits(panels: list[Panel], key_sets: list[Keyframes | None]) -> np.ndarray:
    """Shared world limits ``(3, 2)``: a cube around everything drawn, with a small margin."""
    points = np.concatenate(
        [p.trajectory for p in panels] + [p.frusta.reshape(-1, 3) for p in panels]
        + [np.concatenate(_key_points(k)) for k in key_sets])
    low, high = np.nanmin(points, axis=0), np.nanmax(points, axis=0)  # a cut's break is NaN
    centre = (low + high) / 2.0
    half = max(float(np.max(high - low)) / 2.0 * 1.05, 1e-9 * max(1.0, float(np.max(np.abs(centre)))))
    return np.stack([centre - half, centre + half], axis=1)


def _display_rotation(up: np.ndarray) -> np.ndarray:
    """Rotation taking world coordinates to the 3D axes' (identity when ``up`` is +x, +y or +z,
    which matplotlib keeps vertical itself); otherwise the shortest turn of ``up`` onto +z."""
    k = int(np.argmax(np.abs(up)))
    if up[k] > 1.0 - 1e-12:
        return np.eye(3)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(up, z)
    s, c = np.linalg.norm(axis), float(up @ z)
    if s < 1e-12:  # up is -z: half a turn about x
        return np.diag([1.0, -1.0, -1.0])
    a = axis / s
    skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + s * skew + (1.0 - c) * skew @ skew


def _vertical_axis(up: np.ndarray, display: np.ndarray) -> str:
    return _NAMES[int(np.argmax(np.abs(up)))] if np.allclose(display, np.eye(3)) else "z"


def _plane(view: str, up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The world directions ``(right, screen up)`` of a 2D view. ``top`` looks down ``up``
    (``right x screen_up = up``); ``side`` looks horizontally with ``up`` on screen up."""
    first = next(a for a in np.eye(3) if abs(a @ up) < 0.9)
    right = first - (first @ up) * up
    right /= np.linalg.norm(right)
    return (right, np.cross(up, right)) if view == "top" else (right, up)


def _axis_name(direction: np.ndarray) -> tuple[str, float]:
    """A world axis name for ``direction`` and its sign, or a vector label."""
    k = int(np.argmax(np.abs(direction)))
    if abs(direction[k]) > 1.0 - 1e-9:
        return _NAMES[k], float(np.sign(direction[k]))
    return "(" + ", ".join(f"{v:.2g}" for v in direction) + ")", 1.0


def _segments(frustum: np.ndarray) -> np.ndarray:
    """One frustum as a polyline with NaN breaks: the four edges from the apex, the far
    rectangle, and a small triangle above its top edge marking the camera's up."""
    apex, tl, tr, br, bl = frustum
    tip = (tl + tr) / 2.0 + 0.35 * (tl - bl)
    gap = np.full(3, np.nan)
    return np.array([apex, tl, tr, br, bl, tl, gap, apex, tr, gap, apex, br, gap, apex, bl, gap, tl, tip, tr])


def _draw_3d(ax: Axes3D, panel: Panel, keyset: Keyframes | None, others: Cameras | None, colour: str, limits: np.ndarray,
             up: np.ndarray, display: np.ndarray, elev: float, azim: float) -> dict[str, list[Any]]:
    def show(points: np.ndarray) -> np.ndarray:
        return points if identity else points @ display.T

    identity = np.allclose(display, np.eye(3))
    drawn: dict[str, list[Any]] = {"cameras": []}
    if others is not None:
        centres = show(others.centres)
        drawn["cameras"] = ax.plot(centres[:, 0], centres[:, 1], centres[:, 2], linestyle="none", marker=".", markersize=2.5,
                                   color=OTHERS, label="_cameras")
        for frustum in others.frusta:
            seg = show(_segments(frustum))
            drawn["cameras"] += ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=OTHERS, linewidth=0.6, label="_camera")
    xyz = show(panel.trajectory)
    drawn["trajectory"] = ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color=colour, linewidth=1.6, label="_trajectory")
    drawn["frusta"] = []
    for frustum in panel.frusta:
        seg = show(_segments(frustum))
        drawn["frusta"] += ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=colour, linewidth=0.8, alpha=0.85, label="_frustum")
    drawn["planes"] = []
    if len(panel.frusta):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        planes = Poly3DCollection([show(f[1:]) for f in panel.frusta], facecolor=colour, edgecolor="none", alpha=0.25)
        drawn["planes"] = [ax.add_collection3d(planes)]
    positions, targets = _key_points(keyset)
    drawn["keys"], drawn["targets"] = [], []
    if len(positions):
        kp = show(positions)
        drawn["keys"] = ax.plot(kp[:, 0], kp[:, 1], kp[:, 2], linestyle="none", marker="o", markersize=5,
                                color="black", markeredgecolor="white", markeredgewidth=0.6, label="_keys")
    if len(targets):
        tp = show(targets)
        drawn["targets"] = ax.plot(tp[:, 0], tp[:, 1], tp[:, 2], linestyle="none", marker="*", markersize=9,
                                   color="crimson", label="_targets")
    if identity:
        ax.set_xlim(*limits[0])
        ax.set_ylim(*limits[1])
        ax.set_zlim(*limits[2])
        names = list(_NAMES)
    else:
        centre, half = limits.mean(axis=1) @ display.T, (limits[0, 1] - limits[0, 0]) / 2.0
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        names = ["x'", "y'", "z' (up)"]
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.view_init(elev=elev, azim=azim, vertical_axis=_vertical_axis(up, display))
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(names[2])
    ax.tick_params(labelsize=7)
    return drawn


def _draw_2d(ax: Axes, panel: Panel, keyset: Keyframes | None, others: Cameras | None, colour: str, limits: np.ndarray,
             plane: tuple[np.ndarray, np.ndarray]) -> dict[str, list[Any]]:
    (hname, hsign), (vname, vsign) = _axis_name(plane[0]), _axis_name(plane[1])
    # Plot world coordinates (so ticks read as x, y, z) and flip an axis whose direction is negative.
    h, v = hsign * plane[0], vsign * plane[1]

    def flat(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return points @ h, points @ v

    drawn: dict[str, list[Any]] = {"cameras": [] if others is None else (
        ax.plot(*flat(others.centres), linestyle="none", marker=".", markersize=2.5, color=OTHERS, label="_cameras")
        + [line for frustum in others.frusta for line in ax.plot(*flat(_segments(frustum)), color=OTHERS, linewidth=0.6, label="_camera")])}
    drawn["trajectory"] = ax.plot(*flat(panel.trajectory), color=colour, linewidth=1.6, label="_trajectory")
    drawn["frusta"] = [line for frustum in panel.frusta
                       for line in ax.plot(*flat(_segments(frustum)), color=colour, linewidth=0.8, alpha=0.85, label="_frustum")]
    drawn["planes"] = [line for frustum in panel.frusta
                       for line in ax.fill(*flat(frustum[1:]), facecolor=colour, edgecolor="none", alpha=0.25)]
    positions, targets = _key_points(keyset)
    drawn["keys"] = ax.plot(*flat(positions), linestyle="none", marker="o", markersize=5, color="black",
                            markeredgecolor="white", markeredgewidth=0.6, label="_keys") if len(positions) else []
    drawn["targets"] = ax.plot(*flat(targets), linestyle="none", marker="*", markersize=9, color="crimson",
                               label="_targets") if len(targets) else []
    corners = np.array(np.meshgrid(*limits, indexing="ij")).reshape(3, -1).T
    hs, vs = flat(corners)  # the 3D views' cube, seen in this plane: the same limits in every panel
    half = max(np.ptp(hs), np.ptp(vs)) / 2.0
    hc, vc = limits.mean(axis=1) @ h, limits.mean(axis=1) @ v
    ax.set_xlim(hc - half, hc + half) if hsign > 0 else ax.set_xlim(hc + half, hc - half)
    ax.set_ylim(vc - half, vc + half) if vsign > 0 else ax.set_ylim(vc + half, vc - half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(hname)
    ax.set_ylabel(vname)
    ax.tick_params(labelsize=7)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    return drawn
