"""Numbers instead of pictures: how rigid, how long, how even and how smooth a dense camera path is.

:func:`path_metrics` reads a dense path (frame times and camera-to-world poses, from camlie or from
another tool) and returns a :class:`PathMetrics`: rigidity, length, speed uniformity, angular and
linear acceleration and jerk, and the stability score of video stabilisation
(``docs/math.md`` section 6.1), plain vectorised numpy in float64.
The probes of a curve at its keys are in :mod:`camlie.jumps`, the tables and JSON in
:mod:`camlie.tables`; their names (``classify_jumps``, ``key_jumps``, ``jump_summary``,
``as_json``, ``table_rows``, ...) stay importable from here, as camlie 0.2 documented them.

Conventions: poses ``M_j = [[R_j, C_j], [0, 1]]`` (camera-to-world, any camera axes: every number
here is unchanged by a fixed change of camera axes, which is a right-multiplication by a rotation);
steps ``xi_j = log(M_j^-1 M_{j+1}) = (rho_j, phi_j)`` (translation first, body frame); the screw
length of a twist is ``sqrt(L^2 |phi|^2 + |rho|^2)`` with ``L`` the length scale in metres (scene
units) per radian.

Every number is JSON-ready (plain ``float``/``int``/``bool``/``None``, no numpy scalars, no NaN: an
undefined number, such as a coefficient of variation with a zero mean, is ``None``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from camlie import se3, so3
from camlie.errors import InputError, option
from camlie.steps import EPS, STILL_ULPS, as_poses, relative_twists, rigid_poses, step_measures
from camlie.timing import length_scale_of_steps

__all__ = ["EPS", "STILL_ULPS", "PathMetrics", "path_metrics", "relative_twists", "rigid_poses", "rigidity", "stability", "STABILITY_BAND"]


class FieldMapping(Mapping[str, Any]):
    """A dataclass read, too, as the mapping of its fields in their order (``m["jerk"]``,
    ``dict(m)``, JSON): :class:`PathMetrics` and :class:`camlie.smoothed.SmoothingReport`."""

    def __getitem__(self, name: str) -> Any:
        if name not in _field_names(type(self)):
            raise KeyError(name)
        return getattr(self, name)

    def __iter__(self) -> Iterator[str]:
        return iter(_field_names(type(self)))

    def __len__(self) -> int:
        return len(_field_names(type(self)))


@functools.cache
def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls))


@dataclass(frozen=True)
class PathMetrics(FieldMapping):
    """The numbers of :func:`path_metrics`, as attributes and, read-only, as a mapping from their
    names (``m.cv_screw == m["cv_screw"]``; ``dict(m)`` and JSON keep this field order)."""

    frames: int
    duration: float
    uniform: bool
    length_scale: float
    orthonormality_error: float
    determinant_error: float
    bottom_row_exact: bool
    bottom_row_error: float
    rotation_length: float
    translation_length: float
    screw_length: float
    step_angle_max: float
    angular_speed_mean: float
    linear_speed_mean: float
    screw_speed_mean: float
    angular_speed_max: float
    linear_speed_max: float
    cv_screw: float | None
    cv_rotation: float | None
    cv_translation: float | None
    angular_acceleration_rms: float
    angular_acceleration_max: float
    angular_jerk_rms: float
    angular_jerk_max: float
    angular_jerk_integral: float
    linear_acceleration_rms: float
    linear_acceleration_max: float
    linear_jerk_rms: float
    linear_jerk_max: float
    linear_jerk_integral: float
    stability_translation: float | None
    stability_rotation: float | None
    stability: float | None

def rigidity(poses: np.ndarray) -> dict[str, Any]:
    """Rigidity of raw matrices: ``max |R^T R - I|_F``, ``max |det R - 1|``, and whether every bottom
    row is exactly ``0 0 0 1`` (with its largest deviation)."""
    poses = as_poses(poses)
    rotation = poses[:, :3, :3]
    return _rigidity(poses, so3.orthonormality_error(rotation), np.linalg.det(rotation))


def _rigidity(poses: np.ndarray, orthonormality: np.ndarray, det: np.ndarray) -> dict[str, Any]:
    bottom = np.abs(poses[:, 3, :] - np.array([0.0, 0.0, 0.0, 1.0]))
    return {
        "orthonormality_error": float(np.max(orthonormality)),
        "determinant_error": float(np.max(np.abs(det - 1.0))),
        "bottom_row_exact": bool(np.all(bottom == 0.0)),
        "bottom_row_error": float(np.max(bottom)),
    }



def _derivative(values: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Divided differences ``(values[i+1] - values[i]) / (at[i+1] - at[i])`` at the midpoints."""
    return np.diff(values, axis=0) / np.diff(at)[:, None], 0.5 * (at[1:] + at[:-1])


def _rms_max_integral(values: np.ndarray, weights: np.ndarray) -> tuple[float, float, float]:
    squared = np.einsum("ij,ij->i", values, values)
    integral = float(np.sum(squared * weights))
    return math.sqrt(integral / float(np.sum(weights))), math.sqrt(float(np.max(squared))), integral


def _cv(speed: np.ndarray, dt: np.ndarray, still: bool) -> float | None:
    """Time-weighted ``std / mean`` of per-step speeds; ``None`` for a still channel."""
    if still:
        return None
    mean = float(np.sum(speed * dt) / np.sum(dt))
    variance = float(np.sum((speed - mean) ** 2 * dt) / np.sum(dt))
    return math.sqrt(variance) / mean



STABILITY_BAND = 1.0
"""The stability score's low band, in Hz: the frame-to-frame motion's energy from just above 0 Hz
(the mean, a constant motion, left out) to this, over its energy at every frequency."""


def stability(times: np.ndarray, twists: np.ndarray, band: float = STABILITY_BAND) -> tuple[float | None, float | None]:
    """The stability score of video stabilisation (Liu et al., "Bundled camera paths", 2013) of the
    translation and of the rotation: the energy of the frame-to-frame motion (the body step twists
    ``xi_j`` over ``dt_j``, per second; linearly resampled at the mean step where the times are
    uneven) in ``(0, band]`` Hz over its energy above 0 Hz, summed over the three axes (so
    unchanged by a change of world or camera axes). 1 is a path with no shake, a white noise path
    scores ``band`` over the Nyquist frequency. ``None`` where the band holds no frequency of the
    path (shorter than ``1/band`` seconds) or the channel does not move at all."""
    dt = np.diff(times)
    rates = twists / dt[:, None]
    mid = 0.5 * (times[1:] + times[:-1])
    step = float(np.mean(dt))
    if np.ptp(dt) > 1e-6 * step:
        grid = mid[0] + step * np.arange(int(np.floor((mid[-1] - mid[0]) / step + 1e-9)) + 1)
        rates = np.stack([np.interp(grid, mid, rates[:, k]) for k in range(6)], -1)
    frequency = np.fft.rfftfreq(len(rates), step)
    low = (frequency > 0) & (frequency <= band)
    out: list[float | None] = []
    for part in (rates[:, :3], rates[:, 3:]):
        energy = np.sum(np.abs(np.fft.rfft(part - part.mean(axis=0), axis=0)) ** 2, axis=-1)
        total = float(np.sum(energy[1:]))
        out.append(float(np.sum(energy[low]) / total) if np.any(low) and total > 0.0 else None)
    return out[0], out[1]


def path_metrics(times: np.ndarray, poses: np.ndarray, length_scale: float | None = None, *,
                 raw: np.ndarray | None = None) -> PathMetrics:
    """Rigidity, length, speed uniformity and smoothness of a dense path (``docs/math.md`` section 6.1).

    ``times`` ``(N,)`` strictly increasing seconds, ``poses`` ``(N, 4, 4)`` camera-to-world,
    ``N >= 4``. ``length_scale`` ``L`` (m/rad) defaults to :func:`~camlie.timing.default_length_scale` of the
    path's own poses. ``raw``: matrices whose rigidity is reported instead of ``poses`` (say a
    ``linear`` path's ``raw_extrinsics``); non-rigid rotation blocks are projected onto SO(3) for the
    logs (:func:`rigid_poses`), and their rigidity errors come from the raw matrices.

    With steps ``xi_j = (rho_j, phi_j) = log(M_j^-1 M_{j+1})``, ``dt_j = t_{j+1} - t_j`` and
    centres ``C_j``:

    - rigidity: see :func:`rigidity`;
    - lengths: ``sum |phi_j|`` (rad), ``sum |C_{j+1} - C_j|``, ``sum sqrt(L^2 |phi_j|^2 + |rho_j|^2)``;
      mean speeds are these over the duration;
    - speed uniformity: coefficient of variation ``std/mean`` of the per-step speed
      (screw length, ``|phi_j|`` and ``|dC_j|`` over ``dt_j``; population std); for uniform times
      it is the CV of the step lengths themselves;
    - body angular velocity ``omega_j = phi_j / dt_j`` and centre velocity ``u_j = dC_j / dt_j``,
      both placed at the step midpoints ``m_j``; angular acceleration ``d omega/dt``, linear
      acceleration ``du/dt = d^2C/dt^2``, and their derivatives, angular jerk ``d^2 omega/dt^2`` and
      linear jerk ``d^3C/dt^3``, are successive divided differences, each placed at the midpoints
      of the previous level's times. For uniform times these are the usual ``diff^k / dt^k``
      (second order at the midpoints); for non-uniform times the same divided differences
      (exact for polynomial centres of degree 2 and turning angles quadratic in time, first order
      in the spacing's variation otherwise).
      Differencing body-frame ``omega`` is legitimate: ``d nu_s/dt = Ad_M d nu_b/dt``;
    - the stability score of video stabilisation (:func:`stability`): the share of the
      frame-to-frame motion's energy below ``STABILITY_BAND`` Hz;
    - for each: RMS ``sqrt(sum |q|^2 w / sum w)`` and max ``|q|``, with ``w`` the time spanned by the
      divided difference (``dt`` for uniform times: the plain RMS); for jerk also the integral
      ``sum |q|^2 w`` (approximately ``int |jerk|^2 dt``).

    Undefined numbers (the CV of a still channel) are ``None``. Units: seconds, radians and the
    path's length unit. The fields of the returned :class:`PathMetrics`, in order: ``frames``, ``duration``, ``uniform``,
    ``length_scale``; ``orthonormality_error``, ``determinant_error``, ``bottom_row_exact``,
    ``bottom_row_error``; ``{rotation,translation,screw}_length``; ``step_angle_max`` (the largest
    turn between frames: beyond about pi/2 the sampling is too coarse for these numbers);
    ``{angular,linear,screw}_speed_mean``, ``{angular,linear}_speed_max``;
    ``cv_{screw,rotation,translation}``; ``{angular,linear}_{acceleration,jerk}_{rms,max}`` and
    ``{angular,linear}_jerk_integral``; ``stability_{translation,rotation}`` (:func:`stability`,
    ``None`` for a still channel) and ``stability``, the smaller of the two (as Liu et al. report
    it). To compare curves, pass the keys' length scale
    (``default_length_scale(keys.poses)``) rather than letting each path pick its own.
    """
    times = np.asarray(times, dtype=float)
    poses = as_poses(poses)
    if times.ndim != 1 or len(times) != len(poses):
        raise InputError(f"times must have one entry per pose ({len(poses)}), not shape {times.shape}")
    if len(poses) < 4:
        raise InputError(f"path metrics need at least 4 frames (jerk is a third difference), not {len(poses)}")
    dt = np.diff(times)
    if not np.all(np.isfinite(times)) or np.any(dt <= 0):
        frame = int(np.flatnonzero(~(dt > 0))[0]) + 1 if np.any(~(dt > 0)) else 0
        raise InputError(f"frame times must be finite and strictly increasing (frame {frame})")
    orthonormality, det = so3.orthonormality_error(poses[:, :3, :3]), np.linalg.det(poses[:, :3, :3])
    rigid = se3.nearest_rigid(poses)
    steps = step_measures(rigid, 1.0 if length_scale is None else float(length_scale))
    if length_scale is None:
        scale = length_scale_of_steps(steps.rotation, steps.translation, rigid[:, :3, 3])
        steps.screw = np.sqrt(scale**2 * steps.rotation**2 + steps.rho2)
    else:
        scale = float(length_scale)
    if not (np.isfinite(scale) and scale > 0):
        raise InputError(f"{option('length_scale')} must be a positive number of units per radian, not {length_scale}")
    duration = float(times[-1] - times[0])
    mid = 0.5 * (times[1:] + times[:-1])

    omega = steps.xi[:, 3:] / dt[:, None]
    velocity = np.diff(rigid[:, :3, 3], axis=0) / dt[:, None]
    out: dict[str, Any] = {"frames": len(times), "duration": duration,
                           "uniform": bool(np.ptp(dt) <= 1e-9 * float(np.mean(dt))), "length_scale": scale}
    out.update(_rigidity(poses, orthonormality, det) if raw is None else rigidity(raw))
    out.update({
        "rotation_length": float(np.sum(steps.rotation)),
        "translation_length": float(np.sum(steps.translation)),
        "screw_length": float(np.sum(steps.screw)),
        "step_angle_max": float(np.max(steps.rotation)),
    })
    out.update({
        "angular_speed_mean": out["rotation_length"] / duration,
        "linear_speed_mean": out["translation_length"] / duration,
        "screw_speed_mean": out["screw_length"] / duration,
        "angular_speed_max": float(np.max(steps.rotation / dt)),
        "linear_speed_max": float(np.max(steps.translation / dt)),
    })
    for channel, length, still in (("screw", steps.screw, steps.still_screw),
                                   ("rotation", steps.rotation, steps.still_rotation),
                                   ("translation", steps.translation, steps.still_translation)):
        out[f"cv_{channel}"] = _cv(length / dt, dt, still)
    for name, first in (("angular", omega), ("linear", velocity)):
        acceleration, at = _derivative(first, mid)
        jerk, _ = _derivative(acceleration, at)
        rms, peak, _ = _rms_max_integral(acceleration, np.diff(mid))
        out[f"{name}_acceleration_rms"], out[f"{name}_acceleration_max"] = rms, peak
        rms, peak, integral = _rms_max_integral(jerk, np.diff(at))
        out[f"{name}_jerk_rms"], out[f"{name}_jerk_max"], out[f"{name}_jerk_integral"] = rms, peak, integral
    moving, turning = stability(times, steps.xi)
    out["stability_translation"] = None if steps.still_translation else moving
    out["stability_rotation"] = None if steps.still_rotation else turning
    scores = [v for v in (out["stability_translation"], out["stability_rotation"]) if v is not None]
    out["stability"] = min(scores) if scores else None
    return PathMetrics(**out)


def channel_metrics(times: np.ndarray, channels: Mapping[str, np.ndarray]) -> dict[str, float]:
    """Smoothness of a dense path's scalar channels (``{name: (N,)}``, the lens, focus, f-stop and
    roll), by the divided differences of :func:`path_metrics` placed at the midpoints: for each,
    ``{name}_rate_max`` (``max |dx/dt|``), ``{name}_acceleration_{rms,max}`` and ``{name}_jerk_{rms,max}``,
    RMS weighted by the time each difference spans; units per second (:data:`camlie.choices.CHANNEL_UNITS`)."""
    times = np.asarray(times, dtype=float)
    mid = 0.5 * (times[1:] + times[:-1])
    out: dict[str, float] = {}
    for name, values in channels.items():
        rate, at_rate = _derivative(np.asarray(values, dtype=float)[:, None], times)
        acceleration, at = _derivative(rate, at_rate)
        jerk, _ = _derivative(acceleration, at)
        out[f"{name}_rate_max"] = float(np.abs(rate).max())
        out[f"{name}_acceleration_rms"], out[f"{name}_acceleration_max"], _ = _rms_max_integral(acceleration, np.diff(mid))
        out[f"{name}_jerk_rms"], out[f"{name}_jerk_max"], _ = _rms_max_integral(jerk, np.diff(at))
    return out


_MOVED = {
    "jumps": ("H_FRACTION", "REFINE", "JUMP_RATIO", "IRREGULAR_RATIO", "NOISE_ULPS", "Evaluator",
                     "one_sided_derivatives", "key_jumps", "classify_jumps", "jump_summary"),
    "tables": ("as_json", "PATH_FIELDS", "JUMP_FIELDS", "format_value", "table_rows"),
}
"""Names camlie 0.2 had here, now in the module of their own job; imported on first use."""


def __getattr__(name: str) -> Any:
    from camlie import jumps, tables

    for module, names in _MOVED.items():
        if name in names:
            return getattr({"jumps": jumps, "tables": tables}[module], name)
    raise AttributeError(f"module 'camlie.metrics' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | {n for names in _MOVED.values() for n in names})
