"""Time: when the keys happen and when the frames are sampled.

Key times come from the file (any start, negative included); without them key ``k`` is at ``k``
seconds, or the keys are spread evenly over a ``duration``. Frames are either ``frames`` in
total, evenly spaced from the first key's time to the last's (both hit exactly), or ``fps`` frames
per second from the first key's time, with the last key's time added as a final, shorter step when
it is not on that grid.
"""

from __future__ import annotations

import numpy as np

from camlie.errors import InputError

DEFAULT_FPS = 30.0
MAX_FRAMES = 100_000_000
"""More frames than this are refused (about 13 GB of poses) rather than exhausting memory."""


def key_times(times: np.ndarray | None, count: int, duration: float | None = None) -> np.ndarray:
    """Times of ``count`` keys: ``times`` if given, else evenly over ``duration``, else ``k`` seconds."""
    if duration is not None:
        if times is not None:
            raise InputError("--duration spreads the keys evenly, but the keys have their own times; drop one of the two")
        if not np.isfinite(duration) or duration <= 0:
            raise InputError(f"--duration must be a positive number of seconds, not {duration:g}")
        return np.linspace(0.0, duration, count)
    return np.arange(count, dtype=float) if times is None else np.asarray(times, dtype=float)


def sample_times(keys: np.ndarray, frames: int | None = None, fps: float | None = None) -> np.ndarray:
    """The frame times over ``[keys[0], keys[-1]]``: ``frames`` evenly, else ``fps`` per second (default 30)."""
    start, end = float(keys[0]), float(keys[-1])
    if frames is not None and fps is not None:
        raise InputError("give either -n/--frames or --fps, not both")
    if frames is not None:
        if frames < 2:
            raise InputError(f"-n/--frames must be at least 2 (the first and the last key), not {frames}")
        if frames > MAX_FRAMES:
            raise InputError(f"-n/--frames {frames:,} is more than the {MAX_FRAMES:,} frames camlie makes at once")
        times = np.linspace(start, end, frames)
        times[-1] = end
        return times
    fps = DEFAULT_FPS if fps is None else fps
    if not np.isfinite(fps) or fps <= 0:
        raise InputError(f"--fps must be a positive number, not {fps:g}")
    steps = (end - start) * fps
    if steps > MAX_FRAMES:
        raise InputError(f"--fps {fps:g} over {end - start:g} s is {steps:,.0f} frames, more than the {MAX_FRAMES:,} camlie makes at once")
    count = int(np.floor(steps * (1 + 1e-12))) + 1
    times = start + np.arange(count) / fps
    if end - times[-1] > 1e-9 * max(1.0, abs(end)):
        times = np.append(times, end)
    times[-1] = end
    return times


def locate(keys: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segment index ``k`` and local parameter ``s`` in ``[0, 1]`` of every time: ``t = t_k + s h_k``."""
    segment = np.clip(np.searchsorted(keys, times, side="right") - 1, 0, len(keys) - 2)
    s = (times - keys[segment]) / (keys[segment + 1] - keys[segment])
    return segment, np.clip(s, 0.0, 1.0)
