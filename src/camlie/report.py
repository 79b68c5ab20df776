"""``camlie validate``'s report: a table of the keys and of the segments between them.

Times are the ones ``camlie interp`` passes the keys at (:func:`camlie.timing.schedule`): the
file's, else key ``k`` at ``k`` seconds with each ``hold`` added before the next leg (or, with a
``duration``, the legs spread evenly over what the holds leave of it). They are
printed with as many digits as tell neighbouring keys apart; timestamps that need more than
:data:`ABSOLUTE_DIGITS` digits for that (a TUM file's 1.3e9 s) are printed from the first key's
time, which the title gives in full. A segment's seconds are its moving time, holds left out.
"""

from __future__ import annotations

import errno
from typing import Any

import numpy as np

from camlie.choices import KEY_CHANNELS
from camlie.easing import key_eases
from camlie.errors import option
from camlie.keyframes import Keyframes
from camlie.methods.turns import relative_rotvecs, turn_note
from camlie.timing import schedule

ABSOLUTE_DIGITS = 8
"""Absolute key times are printed when this many significant digits tell them apart."""


def segment_table(keys: Keyframes, duration: float | None = None) -> list[dict[str, object]]:
    """One row per segment: its keys, moving time (seconds), turning angle (degrees), centre
    distance, notes; for keys that close a loop (``keys.loop``), the closing segment back to key 0
    too, lasting what interpolate() gives it."""
    count = len(keys)
    plan = schedule(keys.times, keys.holds, count, duration=duration, loop_seconds=keys.loop_seconds if keys.loop else None,
                    closed=keys.loop)
    moving = plan.arrivals[1:] - plan.arrivals[:-1] - plan.holds[:-1]
    poses = np.concatenate([keys.poses, keys.poses[:1]]) if keys.loop else keys.poses
    phi = relative_rotvecs(poses[:, :3, :3], keys.up)
    theta = np.linalg.norm(phi, axis=-1)
    distance = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=-1)
    rows = []
    for k in range(len(poses) - 1):
        notes = ["closes the loop"] * (k == count - 1) + [turn_note(float(theta[k]))] + _control_notes(keys, k)
        rows.append({"segment": k, "keys": f"{k} -> {(k + 1) % count}", "seconds": float(moving[k]),
                     "degrees": float(np.degrees(min(theta[k], 2 * np.pi - theta[k]))), "distance": float(distance[k]),
                     "notes": "; ".join(note for note in notes if note)})
    return rows


def _control_notes(keys: Keyframes, leg: int) -> list[str]:
    """What the keys' per-key control does on ``leg`` (from key ``leg`` to the next): its
    interpolation where not the curve's, and the eases out of its first key and into its last."""
    following = (leg + 1) % len(keys)
    kind = "smooth" if keys.interpolation is None else str(keys.interpolation[leg])
    notes = {"linear": ["linear (the geodesic)"], "step": [f"step: holds key {leg}, cuts to key {following}"]}.get(kind, [])
    into, out = key_eases(keys.ease_in, keys.ease_out, len(keys))
    if kind != "step":
        notes += [f"{what} over {value:g} of it" for what, value in (("eases out", out[leg]), ("eases in", into[following])) if value > 0]
    return notes


def stdout_console() -> Any:
    """A rich Console on standard output on which a closed pipe (``| head``) raises
    BrokenPipeError, as a plain write does, where rich itself would exit with status 1."""
    from rich.console import Console

    class PipeConsole(Console):
        def on_broken_pipe(self) -> None:
            self.quiet = True
            raise BrokenPipeError(errno.EPIPE, "the reader of standard output went away")

    return PipeConsole(highlight=False)


def print_report(keys: Keyframes, name: str, duration: float | None = None) -> None:
    """Print the keys and segments of ``keys`` as rich tables on standard output; ``duration``
    spreads keys without times over that many seconds, as it does for interpolate()."""
    from rich.table import Table

    console = stdout_console()
    times = schedule(keys.times, keys.holds, len(keys), duration=duration).arrivals
    labels, origin = time_labels(times)
    view = -keys.to_axes("opengl").poses[:, :3, 2]
    oriented = np.ones(len(keys), dtype=bool) if keys.oriented is None else keys.oriented
    title = f"{name}: {len(keys)} keyframes{', a loop' if keys.loop else ''}, camera axes {keys.axes}"
    if keys.times is None:
        title += "; no times in the file: " + ("key k at k seconds, holds added" if duration is None else
                                                f"spread over {option('duration', float(duration))} s, holds included")
    if origin is not None:
        title += f"; times from the first key's, {origin!r} s"
    table = Table(title=title, title_justify="left")
    columns = ["key", "time (s)" if origin is None else "time - t0 (s)"] + (["hold (s)"] if keys.holds is not None else [])
    channels = [name for name in KEY_CHANNELS if getattr(keys, name) is not None]
    columns += ["position", "looking towards"] + channels
    for column in columns:
        table.add_column(column, justify="left" if column in ("position", "looking towards") else "right")
    for k in range(len(keys)):
        row = [str(k), labels[k]] + ([f"{keys.holds[k]:g}"] if keys.holds is not None else [])
        row += [_vector(keys.positions[k]), _vector(view[k]) if oriented[k] else f"(none: {option('orient', 'path')})"]
        row += ["-" if np.isnan(value[k]).any() else _vector(value[k]) if value.ndim == 2 else f"{value[k]:g}"
                for value in (getattr(keys, name) for name in channels)]
        table.add_row(*row)
    console.print(table)
    segments = Table(title="segments", title_justify="left")
    for column in ["keys", "seconds", "rotation (deg)", "distance", "notes"]:
        segments.add_column(column, justify="left" if column in ("keys", "notes") else "right")
    for segment in segment_table(keys, duration):
        segments.add_row(str(segment["keys"]), f"{segment['seconds']:g}", f"{segment['degrees']:.4g}",
                         f"{segment['distance']:.4g}", str(segment["notes"] or ""))
    console.print(segments)
    console.print("valid")




def _vector(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x + 0.0:.4g}" for x in v) + "]"


def time_labels(times: np.ndarray) -> tuple[list[str], float | None]:
    """Key times as text that tells neighbouring keys apart, and the origin they are counted
    from: ``None`` (absolute) when :data:`ABSOLUTE_DIGITS` significant digits do, else the first
    time (the labels are then ``times - times[0]``)."""
    labels = _distinct(times)
    if labels is not None:
        return labels, None
    relative = times - times[0]
    return _distinct(relative, 17) or [repr(float(t)) for t in relative], float(times[0])


def _distinct(times: np.ndarray, most: int = ABSOLUTE_DIGITS) -> list[str] | None:
    """The shortest ``%g`` texts (6 to ``most`` digits) in which no two neighbours are equal."""
    for digits in range(6, most + 1):
        labels = [f"{t + 0.0:.{digits}g}" for t in times]
        if all(a != b for a, b in zip(labels, labels[1:])):
            return labels
    return None
