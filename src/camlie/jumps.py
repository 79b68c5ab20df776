"""Continuity at keys: the one-sided velocity and acceleration of a curve on each side of a key.

:func:`key_jumps` and :func:`classify_jumps` probe a curve that can be evaluated at any time
(``evaluate(times) -> poses``) at its interior keys: the one-sided velocity and acceleration on
each side of a key, their jumps, and whether a jump is real or a finite-difference residue that
vanishes when the probe step is refined (the curve's continuity class: C0, C1 or C2), after
``docs/math.md`` section 6.2; :func:`jump_summary` condenses a classification into table-ready
numbers. Conventions as in :mod:`camlie.steps`. Every result is JSON-ready.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from camlie import se3
from camlie.errors import InputError
from camlie.steps import EPS, as_poses, rigid_poses, step_measures
from camlie.timing import default_length_scale

H_FRACTION = 0.01
"""Default probe step at a key: this fraction of the shorter of its two neighbouring segments."""

REFINE = 10
""":func:`classify_jumps` probes each key at ``h`` and at ``h / REFINE``."""

JUMP_RATIO = 0.5
"""A jump that keeps more than this fraction of its size when ``h`` is divided by ``REFINE`` is real."""

IRREGULAR_RATIO = 3.0
"""A jump that grows more than this when ``h`` is divided by ``REFINE`` fits neither a jump nor a
smooth key: the curve is not smooth on the key's sides within ``3h`` (say a re-timing table with
nodes there), or rounding beats the floor. Such a key is ``"irregular"``."""

NOISE_ULPS = 100.0
"""Rounding floor of the stencils, in units of ``eps`` per unit stencil weight (see :func:`classify_jumps`);
the rounding measured on camlie's curves is about 3 of these units."""

_OFFSETS = np.arange(-3, 4, dtype=float)
"""Stencil offsets ``-3h .. 3h`` (in units of ``h``) at which a key is probed; index 3 is the key."""
_WEIGHT_V = 29.0 / 6.0
"""``(18 + 9 + 2) / 6``: sum of the absolute velocity-stencil weights (times ``1/h``)."""
_WEIGHT_A = 10.0
"""``5 + 4 + 1``: sum of the absolute acceleration-stencil weights (times ``1/h^2``)."""

Evaluator = Callable[[np.ndarray], np.ndarray]
"""``evaluate(times (M,)) -> poses (M, 4, 4)``: a curve evaluated at arbitrary, increasing times."""


def one_sided_derivatives(x: np.ndarray, h: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(v_minus, v_plus, a_minus, a_plus)`` from samples ``x[..., i, :] = x(o_i h)``, offsets
    ``o = -3 .. 3`` (axis ``-2`` of length 7, ``x(0) = 0``); ``h`` broadcasts against ``x[..., 0, 0]``.

    ``v+ = (18 x(h) - 9 x(2h) + 2 x(3h)) / (6h)``, ``v- = (-18 x(-h) + 9 x(-2h) - 2 x(-3h)) / (6h)``,
    ``a+- = (-5 x(+-h) + 4 x(+-2h) - x(+-3h)) / h^2``: the one-sided four-point stencils with
    ``x(0) = 0`` (``docs/math.md`` section 6.2, checked here). Taylor-expanding ``x(s) = sum x_n s^n / n!``
    on one side, the weights cancel every term below the fourth, so they are exact for cubics and

    - ``v+- = x'(0+-) +- x''''(0+-) h^3 / 4 + O(h^4)``: third order;
    - ``a+- = x''(0+-) - (11/12) x''''(0+-) h^2 -+ x^(5)(0+-) h^3 + O(h^4)``: second order.

    Rounding in ``x`` (``delta``) adds up to ``(29/6) delta / h`` to ``v`` and ``10 delta / h^2`` to ``a``.
    """
    x = np.asarray(x, dtype=float)
    h = np.asarray(h, dtype=float)[..., None]
    xm3, xm2, xm1, xp1, xp2, xp3 = (x[..., i, :] for i in (0, 1, 2, 4, 5, 6))
    v_minus = (-18.0 * xm1 + 9.0 * xm2 - 2.0 * xm3) / (6.0 * h)
    v_plus = (18.0 * xp1 - 9.0 * xp2 + 2.0 * xp3) / (6.0 * h)
    a_minus = (-5.0 * xm1 + 4.0 * xm2 - xm3) / (h * h)
    a_plus = (-5.0 * xp1 + 4.0 * xp2 - xp3) / (h * h)
    return v_minus, v_plus, a_minus, a_plus


def _mean_speeds(mean_speed: Any) -> dict[str, float]:
    if isinstance(mean_speed, Mapping):
        try:
            values = [mean_speed[f"{n}_speed_mean"] for n in ("angular", "linear", "screw")]
        except KeyError as missing:
            raise ValueError(f"mean_speed as a mapping needs the path_metrics key {missing}") from None
    else:
        values = list(mean_speed)
        if len(values) != 3:
            raise ValueError("mean_speed must be (angular rad/s, linear units/s, screw units/s) or a path_metrics dict")
    return dict(zip(("angular", "linear", "screw"), (float(v) for v in values)))


def _key_steps(key_times: np.ndarray, h: Any, closed: bool = False) -> np.ndarray:
    """Per probed key (the interior keys, then the seam of a closed curve) the probe step: ``h``
    (scalar or one per probed key) or the default ``H_FRACTION`` of the shorter neighbouring
    segment; checked to keep ``3h`` inside both."""
    if key_times.ndim != 1 or len(key_times) < 2 or not np.all(np.isfinite(key_times)):
        raise InputError(f"key times must be at least 2 finite numbers, not {key_times!r}")
    gaps = np.diff(key_times)
    if np.any(gaps <= 0):
        raise InputError(f"key times must be strictly increasing (key {int(np.flatnonzero(gaps <= 0)[0]) + 1})")
    shorter = np.minimum(gaps[:-1], gaps[1:])
    if closed:
        shorter = np.append(shorter, min(gaps[0], gaps[-1]))
    steps = H_FRACTION * shorter if h is None else np.broadcast_to(np.asarray(h, dtype=float), shorter.shape).copy()
    bad = np.flatnonzero(~((steps > 0) & (3.0 * steps < shorter)))
    if len(bad):
        k = int(bad[0]) + 1 if bad[0] < len(key_times) - 2 else 0
        raise InputError(f"probe step h = {steps[bad[0]]:g} at key {k}: 3h must be positive and shorter than "
                         f"both neighbouring segments ({shorter[bad[0]]:g} s)")
    return steps


def _probe(evaluate: Evaluator, key_times: Any, steps: Sequence[np.ndarray], length_scale: float | None,
           mean_speed: Any, dense: int | None, closed: bool = False) -> dict[str, Any]:
    """One call to ``evaluate`` for the stencils of every level and key, the keys, and (when the
    mean speeds are not given) a dense sampling; returns the raw jumps per level and the scales."""
    key_times = np.asarray(key_times, dtype=float)
    probed = np.append(key_times[1:-1], key_times[:1]) if closed else key_times[1:-1]
    stencil = [probed[:, None] + h[:, None] * _OFFSETS for h in steps]  # (keys, 7) per level
    if closed:  # the seam: the end of the last leg before it, the start of the first after it
        for t in stencil:
            t[-1, :3] += key_times[-1] - key_times[0]
    parts = [t.ravel() for t in stencil] + [key_times]
    if mean_speed is None:
        parts.append(np.linspace(key_times[0], key_times[-1], dense or max(1001, 10 * (len(key_times) - 1) + 1)))
    everything = np.concatenate(parts)
    unique, inverse = np.unique(everything, return_inverse=True)
    poses = as_poses(evaluate(unique), "evaluate(times)")
    if len(poses) != len(unique):
        raise ValueError(f"evaluate returned {len(poses)} poses for {len(unique)} times")
    poses = rigid_poses(poses)[inverse.ravel()]
    bounds = np.cumsum([0] + [len(p) for p in parts])
    level_poses = [poses[bounds[i]:bounds[i + 1]].reshape(-1, 7, 4, 4) for i in range(len(steps))]
    key_poses = poses[bounds[len(steps)]:bounds[len(steps) + 1]]

    if length_scale is None and isinstance(mean_speed, Mapping) and "length_scale" in mean_speed:
        length_scale = mean_speed["length_scale"]
    scale = default_length_scale(key_poses) if length_scale is None else float(length_scale)
    if mean_speed is None:
        dense_poses = poses[bounds[-2]:bounds[-1]]
        measures = step_measures(dense_poses, scale)
        duration = float(key_times[-1] - key_times[0])
        speeds = {"angular": float(np.sum(measures.rotation)) / duration,
                  "linear": float(np.sum(measures.translation)) / duration,
                  "screw": float(np.sum(measures.screw)) / duration}
        still = {"angular": measures.still_rotation, "linear": measures.still_translation,
                 "screw": measures.still_screw}
    else:
        speeds = _mean_speeds(mean_speed)
        still = {n: not (v > 0) for n, v in speeds.items()}

    levels = []
    position_scale = 1.0 + float(np.max(np.abs(poses[:, :3, 3])))
    for h, p in zip(steps, level_poses):
        at_key = p[:, 3]  # offset 0
        x = se3.log(se3.inverse(at_key)[:, None] @ p)  # (K-2, 7, 6)
        x[:, 3] = 0.0  # exactly the key
        v_minus, v_plus, a_minus, a_plus = one_sided_derivatives(x, h)
        dv, da = v_plus - v_minus, a_plus - a_minus
        levels.append({
            "h": h,
            "velocity_rotation": np.linalg.norm(dv[:, 3:], axis=-1),
            "velocity_translation": np.linalg.norm(dv[:, :3], axis=-1),
            "velocity_screw": np.sqrt(scale**2 * np.sum(dv[:, 3:] ** 2, -1) + np.sum(dv[:, :3] ** 2, -1)),
            "acceleration_rotation": np.linalg.norm(da[:, 3:], axis=-1),
            "acceleration_translation": np.linalg.norm(da[:, :3], axis=-1),
            "acceleration_screw": np.sqrt(scale**2 * np.sum(da[:, 3:] ** 2, -1) + np.sum(da[:, :3] ** 2, -1)),
            # rounding floors of the raw jumps (both sides add): NOISE_ULPS eps per unit weight
            "floor_velocity_rotation": 2 * NOISE_ULPS * EPS * _WEIGHT_V / h,
            "floor_velocity_translation": 2 * NOISE_ULPS * EPS * _WEIGHT_V * position_scale / h,
            "floor_acceleration_rotation": 2 * NOISE_ULPS * EPS * _WEIGHT_A / h**2,
            "floor_acceleration_translation": 2 * NOISE_ULPS * EPS * _WEIGHT_A * position_scale / h**2,
        })
    return {"key_times": key_times, "levels": levels, "length_scale": scale, "mean_speed": speeds, "still": still,
            "closed": closed}


_CHANNELS = (("rotation", "angular"), ("translation", "linear"), ("screw", "screw"))


def _normalised(value: float, speed: float, still: bool) -> float | None:
    return None if still or not speed > 0 else value / speed


def _rows(probe: dict[str, Any], level: dict[str, Any]) -> list[dict[str, Any]]:
    key_times, speeds, still = probe["key_times"], probe["mean_speed"], probe["still"]
    rows = []
    for i in range(len(level["h"])):
        seam = i == len(key_times) - 2
        k = 0 if seam else i + 1
        row: dict[str, Any] = {"key": k, "time": float(key_times[k]), "seam": seam, "h": float(level["h"][i])}
        for kind in ("velocity", "acceleration"):
            for channel, speed in _CHANNELS:
                value = float(level[f"{kind}_{channel}"][i])
                row[f"{kind}_jump_{channel}"] = _normalised(value, speeds[speed], still[speed])
                row[f"{kind}_jump_{channel}_raw"] = value
        rows.append(row)
    return rows


def key_jumps(evaluate: Evaluator, key_times: np.ndarray, h: float | np.ndarray | None = None,
              length_scale: float | None = None, mean_speed: Any = None, *, closed: bool = False,
              dense: int | None = None) -> list[dict[str, Any]]:
    """Velocity and acceleration jumps of a curve at each interior key, one dict per key.

    ``evaluate(times) -> poses (M, 4, 4)`` evaluates the curve at any times in
    ``[key_times[0], key_times[-1]]`` (it is called once, with sorted unique times). At key ``k``,
    ``x(s) = log(M(t_k)^-1 M(t_k + s))`` (body-frame chart; ``x'(0) = nu``, the body twist, and
    ``x''(0) = d nu/dt`` exactly, on each side), sampled at ``s = -3h .. 3h``; the one-sided
    velocities and accelerations come from :func:`one_sided_derivatives` (errors ``O(h^3)`` and
    ``O(h^2)``). Reported: ``|v+ - v-|`` and ``|a+ - a-|`` split into rotation (``phi`` part, rad/s,
    rad/s^2) and translation (``rho`` part: the jump of the centre's velocity, and at a C1 key of its
    acceleration), and the screw norm ``sqrt(L^2 |.phi|^2 + |.rho|^2)``. ``..._raw`` are these in
    units; the plain names are normalised by the path's mean speed in that channel (rotation by the
    mean angular speed, translation by the mean linear speed, screw by the mean screw speed), so a
    velocity jump is a fraction of the mean speed and an acceleration jump is in 1/s; ``None`` for a
    channel that does not move. At a key where the velocity jumps, the acceleration jump is that of
    the body-frame twist rate and includes ``omega x v`` terms (a slerp + lerp kink shows one); it is
    the curve's acceleration jump proper where the velocity is continuous.

    ``closed``: the curve is a loop whose last key is the first again (``M(key_times[-1]) =
    M(key_times[0])``); its seam is probed too, as one more row after the interior keys (``key``
    0, ``seam`` true), with the left stencil at the end of the last leg and the right one at the
    start of the first.

    Each row: ``key`` (index in ``key_times``), ``time``, ``seam``, ``h``, and
    ``{velocity,acceleration}_jump_{rotation,translation,screw}`` with their ``..._raw`` values.

    ``h``: probe step in seconds (scalar or one per interior key); default ``H_FRACTION`` of the
    shorter neighbouring segment. ``3h`` must be shorter than both. ``length_scale``: default
    :func:`~camlie.timing.default_length_scale` of the keys (the curve at ``key_times``). ``mean_speed``:
    ``(angular, linear, screw)`` or a :func:`~camlie.metrics.path_metrics` result of the same curve (whose
    ``length_scale`` is then the default, so that the screw speeds agree); default measured
    on ``dense`` uniform samples (``max(1001, 10 (K - 1) + 1)``) in the same ``evaluate`` call.
    """
    key_times = np.asarray(key_times, dtype=float)
    steps = _key_steps(key_times, h, closed)
    probe = _probe(evaluate, key_times, [steps], length_scale, mean_speed, dense, closed)
    return _rows(probe, probe["levels"][0])


def classify_jumps(evaluate: Evaluator, key_times: np.ndarray, h: float | np.ndarray | None = None,
                   length_scale: float | None = None, mean_speed: Any = None, *, closed: bool = False,
                   refine: float = REFINE, threshold: float = JUMP_RATIO, tolerance: float = 0.0,
                   dense: int | None = None) -> dict[str, Any]:
    """Continuity of a curve at its interior keys, by refining the probe step (one ``evaluate`` call).

    The jumps of :func:`key_jumps` are measured at ``h`` and ``h / refine``. Each key's row reports
    the refined values (its ``h`` is ``h / refine``; ``h_coarse`` is the first step),
    ``velocity_ratio`` and ``acceleration_ratio`` (refined over coarse, the larger of the rotation and
    translation channels above the rounding floor; ``None`` when both are at rounding level), and a
    class per derivative, ``velocity_class`` and ``acceleration_class``: ``"jump"``, ``"smooth"``
    or ``"irregular"``. The curve's ``continuity`` is ``"C0"`` if any key's velocity jumps, else
    ``"C1"`` if any acceleration jumps, else ``"C2"`` (also for a curve with no interior key);
    ``irregular`` lists the keys where a derivative is irregular, which the class does not count
    (it is the class at the keys that were measured cleanly). ``closed`` probes
    the seam of a loop as well (see :func:`key_jumps`).

    Thresholds, per channel (rotation, translation), from the stencils' error expansions:

    - a real jump ``J`` is measured as ``J + O(h^p)``, so the ratio tends to 1;
    - a smooth key leaves only the truncation error: for the velocity the ``h^3`` terms
      (ratio ``refine^-3 = 1e-3``), for the acceleration the ``h^2`` term ``(11/12) [x''''] h^2``,
      which a C2 key with a third-derivative jump keeps (ratio ``1e-2``), and ``h^3`` at a smoother
      key (``1e-3``). Any estimator converging at least like ``h`` would give ``<= 0.1``;
    - so a ratio above ``threshold`` (0.5) is a jump, anything below is smooth. 0.5 sits between 1
      and 0.1; a real jump is read as smooth only if the coarse truncation error exceeds the jump
      itself, which the default ``h`` (1% of the neighbouring segments) keeps far off;
    - a ratio above ``IRREGULAR_RATIO`` (3) fits neither: a real jump ``|J + E/refine^p|`` can
      exceed ``3 |J + E|`` only if the coarse error ``E`` nearly cancels ``J``. It means that the
      curve is not smooth on the sides of the key within ``3h`` (many small kinks, as in a curve
      re-timed through a C1 table), so the one-sided Taylor model behind the stencils fails;
    - rounding: an error ``delta`` in the logs grows like ``delta/h`` (velocity) and ``delta/h^2``
      (acceleration) as ``h`` shrinks, so a jump made of rounding would grow on refinement and look
      real. A refined jump below the floor ``2 NOISE_ULPS eps W S / h^d`` (``W`` the stencil's
      absolute weight sum, 29/6 or 10; ``S`` 1 rad for rotation and ``1 + max |C|`` for
      translation; ``d`` 1 or 2) is therefore smooth whatever its ratio. With ``NOISE_ULPS = 100``
      and ``h = 1e-3`` s after refinement the floors are about ``2e-10 S`` per s (velocity) and
      ``4e-7 S`` per s^2 (acceleration): tens of times the rounding measured on camlie's curves,
      and far below any jump that shows in a picture;
    - ``tolerance`` (default 0): a refined jump whose normalised size (a fraction of the channel's
      mean speed, or that per second for the acceleration) is at most this is smooth too, for
      curves known to carry tiny kinks (say ``1e-4`` for a path re-timed through a C1 table).

    Returns ``{"continuity", "irregular", "refine", "threshold", "length_scale", "mean_speed":
    {"angular", "linear", "screw"}, "keys": [row per probed key]}``, JSON-ready.
    """
    key_times = np.asarray(key_times, dtype=float)
    steps = _key_steps(key_times, h, closed)
    probe = _probe(evaluate, key_times, [steps, steps / refine], length_scale, mean_speed, dense, closed)
    coarse, fine = probe["levels"]
    rows = _rows(probe, fine)
    for row, h_coarse in zip(rows, steps.tolist()):
        row["h_coarse"] = h_coarse
    jumps, irregular = {}, np.zeros(len(steps), dtype=bool)
    for kind in ("velocity", "acceleration"):
        jump, odd = np.zeros(len(steps), dtype=bool), np.zeros(len(steps), dtype=bool)
        ratios = np.full(len(steps), np.nan)
        for channel in ("rotation", "translation"):
            c, f = coarse[f"{kind}_{channel}"], fine[f"{kind}_{channel}"]
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(c > 0, f / np.where(c > 0, c, 1.0), np.where(f > 0, np.inf, 0.0))
            speed = probe["mean_speed"]["angular" if channel == "rotation" else "linear"]
            above = (f > fine[f"floor_{kind}_{channel}"]) & (f > tolerance * speed)
            jump |= above & (ratio > threshold) & (ratio <= IRREGULAR_RATIO)
            odd |= above & (ratio > IRREGULAR_RATIO)
            ratios = np.fmax(ratios, np.where(above, ratio, np.nan))
        odd &= ~jump
        jumps[kind] = jump
        irregular |= odd
        for row, j, o, ratio in zip(rows, jump, odd, ratios):
            row[f"{kind}_class"] = "jump" if j else "irregular" if o else "smooth"
            row[f"{kind}_ratio"] = float(ratio) if np.isfinite(ratio) else None
    continuity = "C0" if jumps["velocity"].any() else "C1" if jumps["acceleration"].any() else "C2"
    return {"continuity": continuity, "irregular": [rows[i]["key"] for i in np.flatnonzero(irregular)],
            "refine": float(refine), "threshold": float(threshold),
            "length_scale": probe["length_scale"], "mean_speed": probe["mean_speed"], "keys": rows}


def channel_continuity(evaluate: Callable[[np.ndarray], np.ndarray], key_times: np.ndarray, *,
                       refine: float = REFINE, threshold: float = JUMP_RATIO) -> list[str]:
    """The continuity class (``"C0"``, ``"C1"``, ``"C2"``) of each column of a curve of scalar
    channels at its interior keys: ``evaluate(times (M,)) -> values (M, C)``.

    At each key, :func:`one_sided_derivatives` at ``h`` (:data:`H_FRACTION` of the shortest leg) and
    ``h / refine``: a jump of the velocity (or the acceleration) that keeps more than ``threshold`` of
    its size is real, as in :func:`classify_jumps`, when the refined one is above the stencil's
    rounding floor (:data:`NOISE_ULPS` ``eps |x|_max`` times :data:`_WEIGHT_V` ``/ h`` and :data:`_WEIGHT_A` ``/ h^2``)."""
    times = np.asarray(key_times, dtype=float)[1:-1]
    if len(times) == 0:
        return []
    h = H_FRACTION * float(np.min(np.diff(key_times)))
    steps = np.array([h, h / refine])
    values = evaluate((times[None, :, None] + steps[:, None, None] * _OFFSETS).ravel())
    values = np.asarray(values, dtype=float).reshape(2, len(times), 7, -1)
    vm, vp, am, ap = one_sided_derivatives(values - values[:, :, 3:4], steps[:, None])
    noise = NOISE_ULPS * EPS * np.abs(values).max(axis=(0, 1, 2))
    velocity, acceleration = np.abs(vp - vm), np.abs(ap - am)

    def jumps(jump: np.ndarray, floor: np.ndarray) -> np.ndarray:
        coarse, fine = jump
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.any((fine > floor) & (fine > threshold * coarse), axis=0)

    c0 = jumps(velocity, noise * _WEIGHT_V / steps[1])
    c1 = jumps(acceleration, noise * _WEIGHT_A / steps[1] ** 2)
    return ["C0" if v else "C1" if a else "C2" for v, a in zip(c0, c1)]


def jump_summary(classification: Mapping[str, Any]) -> dict[str, Any]:
    """Flat, table-ready summary of :func:`classify_jumps`: the continuity class and, over the keys,
    the largest normalised jump per derivative and channel (``None`` without interior keys or for a
    still channel)."""
    out: dict[str, Any] = {"continuity": classification["continuity"],
                           "irregular_keys": len(classification["irregular"])}
    rows = classification["keys"]
    for kind in ("velocity", "acceleration"):
        for channel, _ in _CHANNELS:
            values = [r[f"{kind}_jump_{channel}"] for r in rows if r[f"{kind}_jump_{channel}"] is not None]
            out[f"{kind}_jump_{channel}_max"] = max(values) if values else None
        out[f"{kind}_jump_keys"] = sum(r[f"{kind}_class"] == "jump" for r in rows)
    return out
