"""Numbers instead of pictures: every method and curve on the same keys, side by side.

For each method x curve, the path of ``frames`` frames is measured by
:func:`camlie.metrics.path_metrics` (rigidity, length, speed uniformity, acceleration, jerk), and
its keys by :func:`camlie.jumps.classify_jumps` (the velocity and acceleration jump at every
interior key, classified by refining the probe step: a real jump stays, a smooth key shrinks).
The keys' lens, focus, f-stop and roll channels, where they have them, are measured too: their rate,
acceleration and jerk (:func:`camlie.metrics.channel_metrics`) and their continuity class at the
keys (:func:`camlie.jumps.channel_continuity`).
Every method uses one length scale, from the keys, so the numbers compare. The result is a
:class:`Comparison`, keyed by ``(method, curve)``.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from camlie.curves import CURVE_NAMES
from camlie.errors import NotRigidWarning
from camlie.jumps import channel_continuity, classify_jumps, jump_summary
from camlie.keyframes import Keyframes
from camlie.methods import METHODS
from camlie.metrics import PathMetrics, channel_metrics, path_metrics
from camlie.path import CameraPath
from camlie.spline import CameraSpline
from camlie.tables import as_json
from camlie.timing import default_length_scale


@dataclass(frozen=True)
class Measured:
    """One method x curve: ``path``, the :func:`~camlie.metrics.path_metrics` numbers of its dense
    path, and ``jumps``, the :func:`~camlie.jumps.classify_jumps` result at its keys."""

    path: PathMetrics
    jumps: dict[str, Any]
    channels: dict[str, Any] = field(default_factory=dict)
    """The channels' numbers (:func:`~camlie.metrics.channel_metrics`) and ``{name}_continuity``,
    their class at the keys (:func:`~camlie.jumps.channel_continuity`), for the channels the keys have."""

    def summary(self) -> dict[str, Any]:
        """The flat, table-ready numbers: the path's, :func:`~camlie.jumps.jump_summary`, the channels'."""
        return dict(self.path) | jump_summary(self.jumps) | self.channels

    def as_json(self) -> dict[str, Any]:
        """:meth:`summary` with the per-key rows under ``"keys"``, JSON-ready."""
        return as_json(self.summary() | {"keys": self.jumps["keys"]})


@dataclass(frozen=True)
class Comparison(Mapping[tuple[str, str], Measured]):
    """Every measured ``(method, curve)`` pair, in the order measured; ``frames`` per path and the
    one ``length_scale`` (units per radian) they were all measured with."""

    results: Mapping[tuple[str, str], Measured]
    frames: int
    length_scale: float

    def __getitem__(self, pair: tuple[str, str]) -> Measured:
        return self.results[pair]

    def __iter__(self) -> Iterator[tuple[str, str]]:
        return iter(self.results)

    def __len__(self) -> int:
        return len(self.results)

    def by_method(self) -> dict[str, dict[str, Measured]]:
        """``{method: {curve: Measured}}``, in the order measured: a table per method."""
        rows: dict[str, dict[str, Measured]] = {}
        for (method, curve), measured in self.results.items():
            rows.setdefault(method, {})[curve] = measured
        return rows

    def as_json(self) -> dict[str, dict[str, Any]]:
        """``{"<method> <curve>": Measured.as_json()}``: the JSON of ``camlie compare --json``."""
        return {f"{method} {curve}": measured.as_json() for (method, curve), measured in self.results.items()}


def compare(
    keys: Keyframes,
    frames: int = 1000,
    *,
    methods: tuple[str, ...] = tuple(METHODS),
    curves: tuple[str, ...] = CURVE_NAMES,
    length_scale: float | None = None,
    **options: Any,
) -> Comparison:
    """Every method x curve through ``keys``, measured on ``frames`` frames; ``options`` go to
    :class:`~camlie.spline.CameraSpline` (timing, speed, ease, loop, ...), fitted once per pair and
    probed at its keys without fitting again. ``length_scale`` defaults to
    :func:`~camlie.timing.default_length_scale` of the keys, one for every pair."""
    if length_scale is None:
        length_scale = default_length_scale(keys.poses)
    results: dict[tuple[str, str], Measured] = {}
    for method in methods:
        for curve in curves:
            settings = dict(options, method=method, curve=curve, length_scale=length_scale)
            with warnings.catch_warnings():
                if not METHODS[method].rigid:  # the table gives how far from rigid the path gets
                    warnings.simplefilter("ignore", NotRigidWarning)
                spline = CameraSpline(keys, **settings)
                path = spline.sample(frames)
                numbers = path_metrics(path.times, path.poses, length_scale)
                jumps = classify_jumps(lambda t: spline(t).poses, spline.key_times,
                                       length_scale=length_scale, mean_speed=numbers, closed=spline.loop)
                channels = _channel_numbers(spline, path)
            results[method, curve] = Measured(numbers, jumps, channels)
    return Comparison(results, frames, float(length_scale))


def _channel_numbers(spline: CameraSpline, path: CameraPath) -> dict[str, Any]:
    """The dense path's channel smoothness and each channel's continuity class at the keys."""
    if not path.channels:
        return {}
    names = tuple(path.channels)

    def columns(times: np.ndarray) -> np.ndarray:  # every channel from one evaluation
        values = spline.channels(times)
        return np.column_stack([values[name] for name in names])

    classes = channel_continuity(columns, spline.key_times)
    return {f"{name}_continuity": c for name, c in zip(names, classes)} | channel_metrics(path.times, path.channels)
