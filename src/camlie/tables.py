"""Results as text and JSON: table cells, side-by-side rows, and JSON-ready values.

:func:`as_json` makes any result (numpy arrays and scalars included) plain JSON; :func:`table_rows`
lays flat results (:func:`camlie.metrics.path_metrics` numbers, :func:`camlie.jumps.jump_summary`)
side by side as text rows, labelled by :data:`PATH_FIELDS` and :data:`JUMP_FIELDS`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from camlie.choices import CHANNEL_UNITS


def as_json(value: Any) -> Any:
    """``value`` with numpy arrays and scalars made plain lists and numbers, tuples made lists and
    non-finite floats made ``None``, so that ``json.dumps(as_json(x), allow_nan=False)`` works."""
    if isinstance(value, Mapping):
        return {str(k): as_json(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return as_json(value.tolist())
    if isinstance(value, (list, tuple)):
        return [as_json(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


PATH_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("orthonormality_error", "max |R^T R - I|", ""),
    ("determinant_error", "max |det R - 1|", ""),
    ("bottom_row_exact", "bottom row exact", ""),
    ("rotation_length", "rotation length", "rad"),
    ("translation_length", "translation length", "units"),
    ("screw_length", "screw length", "units"),
    ("cv_screw", "speed CV (screw)", ""),
    ("cv_rotation", "speed CV (rotation)", ""),
    ("cv_translation", "speed CV (translation)", ""),
    ("angular_acceleration_rms", "angular acceleration RMS", "rad/s^2"),
    ("angular_acceleration_max", "angular acceleration max", "rad/s^2"),
    ("angular_jerk_rms", "angular jerk RMS", "rad/s^3"),
    ("angular_jerk_max", "angular jerk max", "rad/s^3"),
    ("linear_acceleration_rms", "linear acceleration RMS", "units/s^2"),
    ("linear_acceleration_max", "linear acceleration max", "units/s^2"),
    ("linear_jerk_rms", "linear jerk RMS", "units/s^3"),
    ("linear_jerk_max", "linear jerk max", "units/s^3"),
    ("stability_translation", "stability score, translation", "0-1"),
    ("stability_rotation", "stability score, rotation", "0-1"),
)
"""``(key, label, unit)`` of the :func:`~camlie.metrics.path_metrics` numbers shown in a comparison table."""

JUMP_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("continuity", "continuity at keys", ""),
    ("irregular_keys", "keys not resolved", ""),
    ("velocity_jump_screw_max", "max velocity jump, screw", "x mean"),
    ("acceleration_jump_screw_max", "max acceleration jump, screw", "1/s x mean"),
    ("velocity_jump_rotation_max", "max velocity jump, rotation", "x mean"),
    ("velocity_jump_translation_max", "max velocity jump, translation", "x mean"),
    ("acceleration_jump_rotation_max", "max acceleration jump, rotation", "1/s x mean"),
    ("acceleration_jump_translation_max", "max acceleration jump, translation", "1/s x mean"),
)
"""``(key, label, unit)`` of the :func:`~camlie.jumps.jump_summary` numbers shown in a comparison table."""


CHANNEL_FIELDS: tuple[tuple[str, str, str], ...] = tuple(
    row for name, unit in CHANNEL_UNITS.items() for row in (
        (f"{name}_continuity", f"{name}: continuity at keys", ""),
        (f"{name}_rate_max", f"{name}: rate max", f"{unit or 1}/s"),
        (f"{name}_acceleration_rms", f"{name}: acceleration RMS", f"{unit or 1}/s^2"),
        (f"{name}_jerk_rms", f"{name}: jerk RMS", f"{unit or 1}/s^3"),
        (f"{name}_jerk_max", f"{name}: jerk max", f"{unit or 1}/s^3")))
"""``(key, label, unit)`` of the channels' numbers (:func:`~camlie.metrics.channel_metrics`, and the
continuity at keys :func:`~camlie.jumps.channel_continuity` gives), a path's channels in the order of
:data:`camlie.path.CHANNELS`; rows only for the channels a path has."""


def format_value(value: Any, digits: int = 3) -> str:
    """A table cell: ``-`` for ``None``, yes/no for booleans, ``digits`` significant digits for floats."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.{digits}g}"
    return str(value)


def table_rows(results: Mapping[str, Mapping[str, Any]],
               fields: Sequence[tuple[str, str, str]] = PATH_FIELDS + JUMP_FIELDS + CHANNEL_FIELDS) -> list[list[str]]:
    """Text rows for a side-by-side table: a header ``["metric", *results]``, then one row per field
    present in some result, ``[label (unit), cell per result]``. ``results`` maps a column name
    (say a curve's name) to flat numbers such as ``dict(path_metrics(...)) | jump_summary(...)``
    (:meth:`camlie.comparison.Measured.summary`)."""
    rows = [["metric", *results]]
    for key, label, unit in fields:
        if any(key in r for r in results.values()):
            rows.append([f"{label} ({unit})" if unit else label, *(format_value(r.get(key)) for r in results.values())])
    return rows
