"""Numbers instead of pictures: every method and curve on the same keys, side by side.

For each method x curve, the path of ``frames`` frames is measured by
:func:`camlie.metrics.path_metrics` (rigidity, length, speed uniformity, acceleration, jerk), and
its keys by :func:`camlie.metrics.classify_jumps` (the velocity and acceleration jump at every
interior key, classified by refining the probe step: a real jump stays, a smooth key shrinks).
Every method uses one length scale, from the keys, so the numbers compare.
"""

from __future__ import annotations

import warnings
from typing import Any

from camlie import metrics
from camlie.curves import CURVE_NAMES
from camlie.errors import NotRigidWarning
from camlie.keyframes import Keyframes
from camlie.methods import METHODS
from camlie.solver import interpolate
from camlie.timing import default_length_scale


def compare(
    keys: Keyframes,
    frames: int = 1000,
    *,
    methods: tuple[str, ...] = tuple(METHODS),
    curves: tuple[str, ...] = CURVE_NAMES,
    length_scale: float | None = None,
    **options: Any,
) -> dict[str, dict[str, Any]]:
    """``{"<method> <curve>": metrics}`` for every pair; ``options`` go to :func:`interpolate`
    (timing, speed, ease, loop, ...). Each metrics dict is flat and JSON-ready:
    :func:`~camlie.metrics.path_metrics` plus :func:`~camlie.metrics.jump_summary`, with the
    per-key rows under ``"keys"``."""
    if length_scale is None:
        length_scale = default_length_scale(keys.poses)
    results: dict[str, dict[str, Any]] = {}
    for method in methods:
        for curve in curves:
            settings = dict(options, method=method, curve=curve, length_scale=length_scale)
            with warnings.catch_warnings():
                if method == "linear":  # every evaluation would say again that it is not rigid
                    warnings.simplefilter("ignore", NotRigidWarning)
                path = interpolate(keys, frames, **settings)
                numbers = metrics.path_metrics(path.times, path.poses, length_scale)
                assert path.key_times is not None  # interpolate sets them
                jumps = metrics.classify_jumps(
                    lambda t: interpolate(keys, times=t, **settings).poses, path.key_times,
                    length_scale=length_scale, mean_speed=numbers, closed=keys.loop if options.get("loop") is None else bool(options["loop"]))
            results[f"{method} {curve}"] = metrics.as_json(numbers | metrics.jump_summary(jumps) | {"keys": jumps["keys"]})
    return results
