"""``camlie.smooth``: a recorded camera path smoothed on the group, and the report of what changed.

:func:`smooth` fits :func:`camlie.smoothing.fit_smoothing` to a trajectory's poses (its keyframes,
with times) and returns a :class:`Smoothed`: callable at any times within the recording (a
:class:`~camlie.path.CameraPath` in the input's camera axes), with the path at the input's own
times (:attr:`Smoothed.path`) and :meth:`Smoothed.report`, a :class:`SmoothingReport`: the
residuals (RMS and max, translation and rotation), the jerk and the stability score of the input
and of the smoothed path (:func:`camlie.metrics.path_metrics`), and the poses that stand out.
Units: seconds, the scene's units (metres) and degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from camlie.choices import Loss, SmoothMethod
from camlie.errors import InputError, option
from camlie.keyframes import Keyframes
from camlie.metrics import FieldMapping
from camlie.path import CameraPath
from camlie.smoothing import SmoothingFit, fit_smoothing
from camlie.sources import comma_numbers

STANDS_OUT = 3.0
"""A pose stands out when its normalised residual ``|W e| / sqrt(6)`` (about 1 for noise of the
estimated sigma) is above this."""

LISTED = 20
"""The report lists at most this many of the poses that stand out, the furthest first."""


@dataclass(frozen=True)
class Smoothed:
    """A smoothed recording: :attr:`fit` (the spline, the noise and the scale, the residuals),
    the input's ``times`` and camera ``axes``; call it at times within ``[start, end]``."""

    fit: SmoothingFit
    times: np.ndarray
    poses: np.ndarray
    axes: str
    source: Keyframes | None = field(default=None, repr=False)

    @property
    def method(self) -> str:
        return self.fit.spline.method

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def __call__(self, times: Any) -> CameraPath:
        """The smoothed poses at ``times`` (seconds; any order; within the recording's span)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        fov = None
        if self.source is not None and self.source.fov is not None:
            fov = np.interp(times, self.times, np.asarray(self.source.fov, dtype=float))
        return CameraPath(times, self.fit.spline(times), fov=fov, axes=self.axes, method=self.method, curve="smooth",
                          size=None if self.source is None else self.source.size)

    @cached_property
    def path(self) -> CameraPath:
        """The smoothed path at the input's times."""
        return self(self.times)

    def report(self) -> SmoothingReport:
        """The numbers of the fit (see :class:`SmoothingReport`)."""
        return smoothing_report(self)


def smooth(keys: Keyframes, *, method: SmoothMethod = "lie", smoothing: float | None = None, loss: Loss = "cauchy",
           max_residual: tuple[float, float] | None = None, rate: float | None = None) -> Smoothed:
    """Smooth the recording ``keys`` (a trajectory read with :func:`camlie.read_keyframes`; it
    needs times: every pose is fitted at its own) with a C2 spline on the group of ``method``
    (``lie``: SE(3); ``quaternion``: R^3 x SO(3)). ``rate``: poses per second of a file without
    times (KITTI, COLMAP); refused for one with times.

    ``smoothing``: the cut-off period, seconds (wiggles faster than that are smoothed away);
    default: from the data, per channel. ``loss``: ``cauchy`` or ``huber``. ``max_residual``:
    ``(units, degrees)``, poses further than that from the first (Huber) fit are left out.
    See :func:`camlie.smoothing.fit_smoothing` and ``docs/math.md`` section 9."""
    if not isinstance(keys, Keyframes):
        raise InputError(f"smooth takes Keyframes (camlie.read_keyframes of a trajectory), not {type(keys).__name__}")
    if rate is not None and keys.times is not None:
        raise InputError(f"the poses have times; {option('rate')} is for poses without them")
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise InputError(f"{option('rate', rate)} must be a positive number of poses per second")
    if keys.times is None and rate is None:
        raise InputError("the poses have no times; smoothing works in seconds: give their frame rate, "
                         f"{option('rate')} (KITTI odometry: 10)")
    times = np.asarray(keys.times, dtype=float) if keys.times is not None else np.arange(len(keys)) / float(rate or 1.0)
    fit = fit_smoothing(times, keys.poses, method=method, smoothing=smoothing, loss=loss, max_residual=max_residual)
    return Smoothed(fit, times, keys.poses, keys.axes, keys)


@dataclass(frozen=True)
class SmoothingReport(FieldMapping):
    """What smoothing did, as attributes and as a read-only mapping (``dict(r)`` keeps this order;
    ``outliers`` is a list of dicts). Translations in the path's units, rotations in degrees,
    periods in seconds, jerk in units/s^3 and rad/s^3."""

    poses: int
    method: str
    loss: str
    smoothing_translation: float
    smoothing_rotation: float
    smoothing_from_data: bool
    noise_translation: float
    noise_rotation: float
    residual_translation_rms: float
    residual_translation_max: float
    residual_rotation_rms: float
    residual_rotation_max: float
    standing_out: int
    rejected: int
    linear_jerk_rms_before: float
    linear_jerk_rms_after: float
    angular_jerk_rms_before: float
    angular_jerk_rms_after: float
    stability_translation_before: float | None
    stability_translation_after: float | None
    stability_rotation_before: float | None
    stability_rotation_after: float | None
    iterations: int
    converged: bool
    outliers: list[dict[str, Any]]


def _rms(values: np.ndarray) -> float:
    return math.sqrt(float(np.mean(values * values)))


def smoothing_report(smoothed: Smoothed) -> SmoothingReport:
    """The :class:`SmoothingReport` of ``smoothed``: residuals over every pose (rejected ones
    included), jerk and stability (:func:`camlie.metrics.path_metrics`) of the input and of the
    smoothed path at the input's times, and the poses whose normalised residual is above
    ``STANDS_OUT`` (at most ``LISTED``, the furthest first)."""
    from camlie.metrics import path_metrics

    fit = smoothed.fit
    before = path_metrics(smoothed.times, smoothed.poses)
    after = path_metrics(smoothed.times, smoothed.path.poses, before.length_scale)
    turned = np.degrees(fit.rotation_residual)
    out = np.flatnonzero((fit.normalised_residual > STANDS_OUT) | fit.rejected)
    listed = out[np.argsort(-fit.normalised_residual[out], kind="stable")][:LISTED]
    outliers = [{"pose": int(k), "time": float(smoothed.times[k]), "translation": float(fit.translation_residual[k]),
                 "rotation": float(turned[k]), "normalised": float(fit.normalised_residual[k]),
                 "weight": float(fit.weights[k]), "rejected": bool(fit.rejected[k])} for k in listed]
    return SmoothingReport(
        poses=len(smoothed.times), method=smoothed.method, loss=fit.loss,
        smoothing_translation=fit.scale.translation, smoothing_rotation=fit.scale.rotation,
        smoothing_from_data=not fit.scale.given,
        noise_translation=fit.noise.translation, noise_rotation=math.degrees(fit.noise.rotation),
        residual_translation_rms=_rms(fit.translation_residual), residual_translation_max=float(np.max(fit.translation_residual)),
        residual_rotation_rms=_rms(turned), residual_rotation_max=float(np.max(turned)),
        standing_out=len(out), rejected=int(np.count_nonzero(fit.rejected)),
        linear_jerk_rms_before=before.linear_jerk_rms, linear_jerk_rms_after=after.linear_jerk_rms,
        angular_jerk_rms_before=before.angular_jerk_rms, angular_jerk_rms_after=after.angular_jerk_rms,
        stability_translation_before=before.stability_translation, stability_translation_after=after.stability_translation,
        stability_rotation_before=before.stability_rotation, stability_rotation_after=after.stability_rotation,
        iterations=fit.iterations, converged=fit.converged, outliers=outliers)


REPORT_ROWS: tuple[tuple[str, str, str], ...] = (
    ("residual_translation", "residual, translation", "units"),
    ("residual_rotation", "residual, rotation", "deg"),
    ("linear_jerk_rms", "linear jerk RMS", "units/s^3"),
    ("angular_jerk_rms", "angular jerk RMS", "rad/s^3"),
    ("stability_translation", "stability score, translation", "0-1"),
    ("stability_rotation", "stability score, rotation", "0-1"),
)
"""The report's table rows: ``(key stem, label, unit)``; residuals as RMS / max, the others as
before / after."""


def report_lines(report: SmoothingReport, name: str) -> tuple[str, list[list[str]], list[str]]:
    """The report as text: a heading, the table's rows (a header row first) and the lines on the
    poses that stand out."""
    from camlie.tables import format_value

    origin = "from the data" if report.smoothing_from_data else "as given"
    heading = (f"{name}: {report.poses} poses smoothed ({report.method}, {report.loss} loss, {report.iterations} "
               f"iterations); cut-off period {report.smoothing_translation:.3g} s (translation), "
               f"{report.smoothing_rotation:.3g} s (rotation), {origin}; noise per axis "
               f"{report.noise_translation:.3g} units, {report.noise_rotation:.3g} deg")
    rows = [["", "unit", "RMS / before", "max / after"]]
    for key, label, unit in REPORT_ROWS:
        if key.startswith("residual"):
            pair = (report[f"{key}_rms"], report[f"{key}_max"])
        else:
            pair = (report[f"{key}_before"], report[f"{key}_after"])
        rows.append([label, unit, *(format_value(v) for v in pair)])
    lines = [f"{report.standing_out} poses stand out (residual over {STANDS_OUT:g} noise sigmas)"
             + (f", {report.rejected} left out by the maximum residual" if report.rejected else "")
             + (":" if report.outliers else "")]
    for o in report.outliers:
        how = "left out" if o["rejected"] else f"weight {o['weight']:.2g}"
        lines.append(f"  pose {o['pose']} at {o['time']!r} s: {o['translation']:.3g} units, {o['rotation']:.3g} deg "
                     f"({o['normalised']:.3g} sigmas, {how})")
    if report.standing_out > len(report.outliers):
        lines.append(f"  ... and {report.standing_out - len(report.outliers)} more")
    return heading, rows, lines


def parse_max_residual(text: str | None) -> tuple[float, float] | None:
    """``--max-residual UNITS,DEGREES`` as ``(units, degrees)`` (one number: both)."""
    if text is None:
        return None
    values = comma_numbers(text)
    if len(values) not in (1, 2):
        raise InputError(f"{option('max_residual')} must be UNITS,DEGREES (such as 0.2,5), not {text!r}")
    return values[0], values[-1]


def print_smoothing(report: SmoothingReport, name: str) -> None:
    """The report as a table on standard error (:func:`report_lines`)."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    heading, rows, lines = report_lines(report, name)
    console = Console(stderr=True, highlight=False, soft_wrap=True)
    console.print(escape(heading))
    table = Table(title_justify="left")
    for i, column in enumerate(rows[0]):
        table.add_column(column, justify="left" if i < 2 else "right")
    for row in rows[1:]:
        table.add_row(*row)
    console.print(table)
    for line in lines:
        console.print(escape(line))
