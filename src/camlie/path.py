"""A dense camera path: the frames that camlie computes and writes.

:class:`CameraPath` holds every frame's arrays; :class:`PathFrames` is the same path made a chunk
at a time (from its frame times and a function that evaluates the curve at any times), so that
writing 20 million frames takes the memory of one chunk. A curve evaluated pointwise gives the
same numbers whatever the chunks, so a path written from its chunks is the path written whole.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from camlie import axes as axes_mod
from camlie import se3, so3
from camlie.choices import PATH_CHANNELS
from camlie.errors import frames_from, shown_span, shown_tags
from camlie.timing import FrameTimes

if TYPE_CHECKING:
    from camlie.keyframes import Keyframes


CHANNELS = PATH_CHANNELS
"""A path's optional per-frame channels, in the order of the CSV and JSON columns."""


@dataclass(frozen=True, eq=False)
class CameraPath:
    """Frames of a camera path.

    ``times`` ``(N,)`` seconds; ``poses`` ``(N, 4, 4)`` camera-to-world in camera ``axes``;
    ``fov`` ``(N,)`` vertical degrees or ``None``. A non-rigid method (``linear``) also keeps its raw
    world-to-camera matrices in ``raw_extrinsics``, and its ``poses`` are their exact inverses.
    ``key_times`` are the moments the camera passes each key (with ``--speed constant`` or an ease,
    generally between frames), or ``None`` when not known (a path read from a file);
    ``length_scale`` the metres per radian its timing used, where it used one; ``size`` the
    ``(width, height)`` of the images of the keys' capture, if known (the default render size);
    ``keys`` the keyframes the path was interpolated through, or ``None`` (a path read from a file);
    ``rate`` the frames per second of the clock grid its frames were made on (``fps``, or the even
    steps of ``frames``), or ``None`` (frames at given times).

    The other channels, each ``(N,)`` or ``None`` (:data:`CHANNELS`; the keys' own, interpolated by
    :mod:`camlie.channels`): ``focal_length`` millimetres on ``sensor`` ``(width, height)`` mm
    (sensor fit AUTO for the render size's aspect, :mod:`camlie.lens`), ``focus_distance`` metres
    along the viewing axis, ``fstop`` the f-number, ``roll`` degrees about the viewing direction
    (already in ``poses``: a record of it).
    """

    times: np.ndarray
    poses: np.ndarray
    fov: np.ndarray | None = None
    axes: str = "opengl"
    method: str = "lie"
    curve: str = "piecewise"
    raw_extrinsics: np.ndarray | None = None
    key_times: np.ndarray | None = None
    length_scale: float | None = None
    size: tuple[int, int] | None = None
    keys: "Keyframes | None" = None
    focal_length: np.ndarray | None = None
    focus_distance: np.ndarray | None = None
    fstop: np.ndarray | None = None
    roll: np.ndarray | None = None
    sensor: tuple[float, float] | None = None
    rate: float | None = None

    @property
    def channels(self) -> dict[str, np.ndarray]:
        """The per-frame channels the path has, by name, in the order of :data:`CHANNELS`."""
        return {name: value for name in CHANNELS if (value := getattr(self, name)) is not None}

    def __len__(self) -> int:
        return len(self.times)

    def __repr__(self) -> str:
        """``CameraPath(400 frames, 0 to 13.3 s, lie catmull-rom, axes opengl)``, plus ``fov`` and
        the image size where the path has them: a summary, not the arrays."""
        n = len(self.times)
        parts = [f"{n} frame{'' if n == 1 else 's'}"]
        if n:
            parts.append(shown_span(self.times[0], self.times[-1]))
        parts += [f"{self.method} {self.curve}", f"axes {self.axes}"]
        return f"CameraPath({', '.join(parts + shown_tags(self.fov, self.size))})"

    @property
    def rigid(self) -> bool:
        return self.raw_extrinsics is None

    @property
    def positions(self) -> np.ndarray:
        """Camera centres ``(N, 3)`` (for a non-rigid frame, the point its extrinsic maps to 0)."""
        return self.poses[:, :3, 3]

    def cut_frames(self) -> np.ndarray:
        """The indices of the first frames at or after each cut (where a key's ``interpolation:
        step`` jumps to the next key, at the time the path passes it), those with a frame before
        them: where a drawing of the path is broken, not joined."""
        keys, passed = self.keys, self.key_times
        if keys is None or keys.interpolation is None or passed is None:
            return np.zeros(0, dtype=int)
        ends = np.flatnonzero(keys.interpolation == "step") + 1
        at = np.searchsorted(self.times, passed[ends[ends < len(passed)]])
        return np.unique(at[(at > 0) & (at < len(self.times))])

    @cached_property
    def rotations(self) -> np.ndarray:
        """Camera-to-world rotations ``(N, 3, 3)``; for a non-rigid path the nearest rotations
        (polar decomposition)."""
        block = self.poses[:, :3, :3]
        return block if self.rigid else so3.project(block)

    @cached_property
    def quaternions(self) -> np.ndarray:
        """Camera-to-world unit quaternions ``(N, 4)``, ``(x, y, z, w)``, sign-continuous."""
        return so3.continuous_quats(so3.quat_from_matrix(self.rotations))

    @cached_property
    def extrinsics(self) -> np.ndarray:
        """World-to-camera matrices ``(N, 4, 4)``: the raw ones of a non-rigid method, else the
        rigid inverses of ``poses``."""
        return se3.inverse(self.poses) if self.raw_extrinsics is None else self.raw_extrinsics

    def to_axes(self, axes: str) -> "CameraPath":
        """The same path with poses in other camera axes (see :mod:`camlie.axes`)."""
        if axes == self.axes:
            return self
        raw = None if self.raw_extrinsics is None else axes_mod.convert_extrinsics(self.raw_extrinsics, self.axes, axes)
        converted = replace(self, poses=axes_mod.convert_poses(self.poses, self.axes, axes), axes=axes, raw_extrinsics=raw)
        if "quaternions" in self.__dict__:  # q * (1, 0, 0, 0): the half turn about x, keeping signs continuous
            x, y, z, w = self.quaternions.T
            converted.__dict__["quaternions"] = np.stack([w, z, -y, -x], -1)
        return converted


Evaluate = Callable[[np.ndarray], CameraPath]
"""A fitted curve: the :class:`CameraPath` of frames at the clock times given, each frame a
function of its own time alone (``CameraSpline.__call__``, or ``interpolate`` with ``times=``)."""


class PathFrames:
    """A camera path made a chunk at a time: its frame count, what a writer needs to know of it
    (``axes``, ``method``, ``curve``, ``rigid``, ``has_fov``, ``channel_names``, ``size``, ``sensor``,
    ``key_times``, ``keys``, ``length_scale``: all a :class:`CameraPath` carries but its per-frame arrays), and
    :meth:`chunks`, its consecutive frames as :class:`CameraPath` pieces.

    Made from a whole path (:meth:`of`, the chunks are slices) or from frame times and an
    :data:`Evaluate` (:meth:`evaluated`; the times too are made per chunk). Frame numbers in the
    messages of an evaluation are the whole path's (:func:`camlie.errors.frames_from`); a warning
    is said once per path, by the first chunk that gives one of its kind (its class), not again
    by every chunk.
    """

    def __init__(self, times: FrameTimes | np.ndarray, like: CameraPath, *, evaluate: Evaluate | None = None,
                 whole: CameraPath | None = None, axes: str | None = None, said: set[type] | None = None) -> None:
        self._times = times
        self._like = like
        self._evaluate = evaluate
        self._whole = whole
        self.axes: str = like.axes if axes is None else axes
        self._said: set[type] = set() if said is None else said

    @classmethod
    def of(cls, path: CameraPath) -> PathFrames:
        """The frames of a whole ``path``, a slice at a time."""
        return cls(path.times, path, whole=path)

    @classmethod
    def evaluated(cls, times: FrameTimes | np.ndarray, evaluate: Evaluate, like: CameraPath | None = None) -> PathFrames:
        """The frames at ``times`` (a :class:`~camlie.timing.FrameTimes`, or an array), each chunk
        evaluated by ``evaluate`` when it is asked for. ``like``, a path of the same curve at any
        times, gives the metadata (default: ``evaluate`` at the first frame)."""
        said: set[type] = set()
        if like is None:
            like = _evaluate(evaluate, times[:1] if isinstance(times, np.ndarray) else times.between(0, 1), 0, said)
        return cls(times, like, evaluate=evaluate, said=said)

    def __len__(self) -> int:
        return len(self._times)

    def __repr__(self) -> str:
        """``PathFrames(20000000 frames, 0 to 13.3 s, lie catmull-rom, axes opengl)``."""
        n = len(self)
        parts = [f"{n} frame{'' if n == 1 else 's'}"]
        if n:
            parts.append(shown_span(self.times_between(0, 1)[0], self.times_between(n - 1)[0]))
        parts += [f"{self.method} {self.curve}", f"axes {self.axes}"]
        return f"PathFrames({', '.join(parts + shown_tags(self._like.fov, self.size))})"

    method = property(lambda self: self._like.method)
    curve = property(lambda self: self._like.curve)
    rigid = property(lambda self: self._like.rigid)
    key_times = property(lambda self: self._like.key_times)
    length_scale = property(lambda self: self._like.length_scale)
    size = property(lambda self: self._like.size)
    keys = property(lambda self: self._like.keys)

    @property
    def channel_names(self) -> tuple[str, ...]:
        """The per-frame channels every chunk has (:data:`CHANNELS` the path has)."""
        return tuple(self._like.channels)

    sensor = property(lambda self: self._like.sensor)

    @property
    def has_fov(self) -> bool:
        """Whether the frames have a field of view (``fov``)."""
        return self._like.fov is not None

    @property
    def single_fov(self) -> bool | None:
        """Whether every frame has one fov (no fov at all counts), where known without evaluating
        the frames: from a whole path's fovs, or from the keys', which the frames' interpolate
        (``np.interp``, exactly the keys' value where they all have one); ``None`` when not known."""
        if self._like.fov is None:
            return True
        if self._whole is not None:
            fov = self._whole.fov
            return bool(np.all(fov == fov[0])) if fov is not None and len(fov) else True
        keys = self._like.keys
        if keys is not None and keys.fov is not None and bool(np.all(np.asarray(keys.fov) == keys.fov[0])):
            return True
        return None

    @property
    def rate(self) -> float | None:
        """Frames per second where the frames are on a clock grid made with one (``fps``, or the
        even steps of ``frames``: ``1 / step``), frame ``i`` at ``start + i / rate`` (the last one
        maybe an end off that grid); ``None`` for frames at given times."""
        if isinstance(self._times, FrameTimes):
            return self._times.grid_rate
        return None if self._whole is None else self._whole.rate

    def times_between(self, lo: int, hi: int | None = None) -> np.ndarray:
        """The times of frames ``lo`` to ``hi`` (excluded; default: to the last), evaluating nothing."""
        if isinstance(self._times, FrameTimes):
            return self._times.between(lo, hi)
        return self._times[lo:hi]

    def to_axes(self, axes: str) -> PathFrames:
        """The same frames with poses in other camera axes (see :mod:`camlie.axes`)."""
        if axes == self.axes:
            return self
        return PathFrames(self._times, self._like, evaluate=self._evaluate, whole=self._whole, axes=axes, said=self._said)

    def chunks(self, size: int) -> Iterator[CameraPath]:
        """The frames in consecutive pieces of ``size`` (the last may be shorter), in :attr:`axes`."""
        if size < 1:
            raise ValueError(f"chunks of at least one frame, not {size}")
        for lo in range(0, len(self), size):
            yield self.piece(lo, min(lo + size, len(self)))

    def piece(self, lo: int, hi: int) -> CameraPath:
        """Frames ``lo`` to ``hi`` (excluded), in :attr:`axes`."""
        if self._whole is not None:
            return _slice(self._whole, lo, hi).to_axes(self.axes)
        assert self._evaluate is not None
        path = _evaluate(self._evaluate, self.times_between(lo, hi), lo, self._said)
        if len(path) != hi - lo:
            raise ValueError(f"the evaluator gave {len(path)} frames for {hi - lo} times")
        return path.to_axes(self.axes)

    def whole(self) -> CameraPath:
        """Every frame at once: the :class:`CameraPath` (for the writers that need it whole)."""
        return self.piece(0, len(self)) if self._whole is None else self._whole.to_axes(self.axes)


def _evaluate(evaluate: Evaluate, times: np.ndarray, first: int, said: set[type]) -> CameraPath:
    """``evaluate(times)``, the path's frames from number ``first``, so numbered in its messages;
    its warnings said but for the kinds (classes) in ``said``, which then holds theirs too."""
    with warnings.catch_warnings(record=True) as caught, frames_from(first):
        warnings.simplefilter("always")
        path = evaluate(times)
    fresh = [item for item in caught if item.category not in said]
    said.update(item.category for item in fresh)
    for item in fresh:
        warnings.warn_explicit(item.message, item.category, item.filename, item.lineno, source=item.source)
    return path


def _slice(path: CameraPath, lo: int, hi: int) -> CameraPath:
    """Frames ``lo`` to ``hi`` of ``path``, with its quaternions where it has worked them out."""
    cut = slice(lo, hi)
    channels: dict[str, Any] = {name: value[cut] for name, value in path.channels.items()}
    piece = replace(path, times=path.times[cut], poses=path.poses[cut], **channels,
                    raw_extrinsics=None if path.raw_extrinsics is None else path.raw_extrinsics[cut])
    if "quaternions" in path.__dict__:
        piece.__dict__["quaternions"] = path.quaternions[cut]
    return piece


class ContinuousQuaternions:
    """The quaternions of consecutive chunks, sign-continuous across them as across a whole path
    (:attr:`CameraPath.quaternions`, bit for bit): a chunk whose first quaternion is opposite to the
    last one given (negative dot product) is negated whole."""

    def __init__(self) -> None:
        self.last: np.ndarray | None = None

    def __call__(self, chunk: CameraPath) -> np.ndarray:
        q = chunk.quaternions
        if self.last is not None and len(q) and np.einsum("ij,ij->i", q[:1], self.last[None])[0] < 0.0:  # as so3.continuous_quats
            q = -q
        if len(q):
            self.last = q[-1]
        return q
