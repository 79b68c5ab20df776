"""``camlie validate``'s report: a table of the keys and of the segments between them."""

from __future__ import annotations

import errno
from typing import Any

import numpy as np

from camlie.keyframes import Keyframes
from camlie.methods.turns import relative_rotvecs, turn_note
from camlie.timing import key_times


def segment_table(keys: Keyframes) -> list[dict[str, object]]:
    """One row per segment: its keys, duration, turning angle (degrees), centre distance, notes."""
    times = key_times(keys.times, len(keys))
    poses = keys.poses
    phi = relative_rotvecs(poses[:, :3, :3], keys.up)
    theta = np.linalg.norm(phi, axis=-1)
    distance = np.linalg.norm(np.diff(keys.positions, axis=0), axis=-1)
    return [
        {"segment": k, "keys": f"{k} -> {k + 1}", "seconds": float(times[k + 1] - times[k]),
         "degrees": float(np.degrees(min(theta[k], 2 * np.pi - theta[k]))), "distance": float(distance[k]),
         "notes": turn_note(float(theta[k]))}
        for k in range(len(keys) - 1)
    ]


def stdout_console() -> Any:
    """A rich Console on standard output on which a closed pipe (``| head``) raises
    BrokenPipeError, as a plain write does, where rich itself would exit with status 1."""
    from rich.console import Console

    class PipeConsole(Console):
        def on_broken_pipe(self) -> None:
            self.quiet = True
            raise BrokenPipeError(errno.EPIPE, "the reader of standard output went away")

    return PipeConsole(highlight=False)


def print_report(keys: Keyframes, name: str) -> None:
    """Print the keys and segments of ``keys`` as rich tables on standard output."""
    from rich.table import Table

    console = stdout_console()
    times = key_times(keys.times, len(keys))
    view = -keys.to_axes("opengl").poses[:, :3, 2]
    oriented = np.ones(len(keys), dtype=bool) if keys.oriented is None else keys.oriented
    table = Table(title=f"{name}: {len(keys)} keyframes, camera axes {keys.axes}", title_justify="left")
    columns = ["key", "time" if keys.times is not None else "time (k s)"] + (["hold"] if keys.holds is not None else [])
    columns += ["position", "looking towards"] + (["fov"] if keys.fov is not None else [])
    for column in columns:
        table.add_column(column, justify="left" if column in ("position", "looking towards") else "right")
    for k in range(len(keys)):
        row = [str(k), f"{times[k]:g}"] + ([f"{keys.holds[k]:g}"] if keys.holds is not None else [])
        row += [_vector(keys.positions[k]), _vector(view[k]) if oriented[k] else "(none: --orient path)"]
        if keys.fov is not None:
            row.append(f"{keys.fov[k]:g}")
        table.add_row(*row)
    console.print(table)
    segments = Table(title="segments", title_justify="left")
    for column in ["keys", "seconds", "rotation (deg)", "distance", "notes"]:
        segments.add_column(column, justify="left" if column in ("keys", "notes") else "right")
    for row in segment_table(keys):
        segments.add_row(row["keys"], f"{row['seconds']:g}", f"{row['degrees']:.4g}", f"{row['distance']:.4g}", row["notes"] or "")
    console.print(segments)
    console.print("valid")


def _vector(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x + 0.0:.4g}" for x in v) + "]"
