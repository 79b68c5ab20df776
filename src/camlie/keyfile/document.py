"""A validated keyframe document to :class:`~camlie.keyframes.Keyframes`.

:func:`keyframes_from_document` groups the keys by how they give their pose, checks and converts
each group in one vectorised step (each key's pose checked once, where its keyframe and field can
be named), then says the likely mistakes of :mod:`camlie.keyfile.mistakes`. The value type knows
nothing of the file's document; this module does.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from camlie import se3, so3
from camlie.errors import InputError, Problem
from camlie.keyfile import mistakes
from camlie.choices import LENS_FIELDS
from camlie.keyfile.plain import FOCUS_FIELDS, ORIENTATIONS
from camlie.keyfile.validate import validate_document
from camlie.keyframes import Keyframes, check_poses, dolly_follows, orientations


def keyframes_from_document(document: Any, *, repair: bool = False) -> Keyframes:
    """Keys from a keyframe document: a dict as read from YAML or JSON (checked with
    :func:`validate_document`), or a validated one (a :class:`camlie.keyfile.schema.KeyframeFile`).
    ``repair`` projects near-rotations onto SO(3) with a warning; warns of likely mistakes (:mod:`camlie.keyfile.mistakes`)."""
    if isinstance(document, dict):
        document = validate_document(document)
    return _from_document(document, repair)


def _all_or_none(values: list[Any], name: str, what: str) -> list[Problem]:
    missing = [k for k, v in enumerate(values) if v is None]
    if 0 < len(missing) < len(values):
        have = [k for k, v in enumerate(values) if v is not None]
        return [Problem(
            f"{_keys(have)} {'has' if len(have) == 1 else 'have'} '{name}' but {_keys(missing)} "
            f"{'does' if len(missing) == 1 else 'do'} not; {what}", missing[0], name)]
    return []


def _keys(keys: Iterable[int], most: int = 8) -> str:
    keys = list(keys)
    text = ", ".join(str(k) for k in keys[:most])
    return ("keyframe " if len(keys) == 1 else "keyframes ") + text + (f" (+{len(keys) - most} more)" if len(keys) > most else "")


def _from_document(doc: Any, repair: bool) -> Keyframes:
    """Build keys from a validated document: group keys by how they give their pose, check and
    convert each group in one vectorised step, then put the poses back in key order."""
    keys = doc.keyframes
    n = len(keys)
    problems = _all_or_none([k.time for k in keys], "time", "give every key a time, or none")
    dolly = None if all(k.dolly_zoom is None for k in keys) else np.array([(np.nan,) * 3 if k.dolly_zoom is None else k.dolly_zoom for k in keys])
    follows = dolly_follows(dolly) if dolly is not None else np.zeros(n, dtype=bool)
    lead = np.maximum.accumulate(np.where(follows, 0, np.arange(n)))  # the key each key's lens comes from
    for name in (*LENS_FIELDS, *FOCUS_FIELDS):
        group, others = ("a field of view", LENS_FIELDS) if name in LENS_FIELDS else ("a focus", FOCUS_FIELDS)
        given = [getattr(keys[lead[k]] if name in LENS_FIELDS else key, name) for k, key in enumerate(keys)]
        problems += _all_or_none(given, name, f"give every key {group}, or none, all the same way (one of {', '.join(others)})"
                                 + (" (not the keys that continue a dolly zoom)" if name in LENS_FIELDS and follows.any() else ""))
    for name in ("fstop", "roll"):
        problems += _all_or_none([getattr(k, name) for k in keys], name, f"give every key a '{name}', or none")
    world_up = np.array(doc.up)
    if np.linalg.norm(world_up) < 1e-12:
        problems.append(Problem("is the zero vector; the world up needs a direction", field="up"))
        world_up = np.array([0.0, 1.0, 0.0])

    groups: dict[str, list[int]] = {}
    for k, key in enumerate(keys):
        kind = next((name for name in _KINDS if getattr(key, name) is not None), "position")
        groups.setdefault(kind, []).append(k)

    poses = np.empty((n, 4, 4))
    targets = np.full((n, 3), np.nan)
    for kind, members in groups.items():
        idx = np.array(members)
        if kind in ("extrinsic", "pose"):
            mats = np.array([getattr(keys[k], kind) for k in members]).reshape(-1, 4, 4)
            found, mats = check_poses(mats, kind, idx, repair)
            problems += found
            poses[idx] = se3.inverse(mats) if kind == "extrinsic" else mats
            continue
        positions = np.array([keys[k].position for k in members])
        own_up = None
        if kind == "quaternion":
            value = np.array([[keys[k].quaternion.x, keys[k].quaternion.y, keys[k].quaternion.z, keys[k].quaternion.w] for k in members])
        elif kind == "euler":
            kind, value = "rotation", np.empty((len(members), 3, 3))
            by_order: dict[tuple[str, bool], list[int]] = {}
            for i, k in enumerate(members):
                by_order.setdefault((keys[k].euler.order, keys[k].euler.degrees), []).append(i)
            for (order, degrees), rows in by_order.items():
                value[rows] = so3.from_euler(order, np.array([keys[members[i]].euler.angles for i in rows]), degrees)
        elif kind == "position":
            value = None
        else:
            value = np.array([getattr(keys[k], kind) for k in members])
            if kind == "look_at":
                own_up = np.array([(np.nan,) * 3 if keys[k].up is None else keys[k].up for k in members])
                targets[idx] = value
        rotations, found = orientations(kind, value, positions, idx, world_up, own_up, doc.axes, repair)
        problems += found
        poses[idx] = se3.compose(rotations, positions)

    if problems:
        raise InputError(sorted(problems, key=lambda p: -1 if p.key is None else p.key))
    column = lambda name: None if getattr(keys[0], name) is None else np.array([getattr(k, name) for k in keys])  # noqa: E731
    times, fov = column("time"), column("fov")
    channels = {name: column(name) for name in ("focal_length", "hfov", "focus_distance", "focus_target", "fstop", "roll")}
    for name in LENS_FIELDS if follows.any() else ():  # NaN where a dolly zoom sets the lens
        given = [getattr(k, name) for k in keys]
        if given[0] is not None:
            channels[name] = np.array([np.nan if value is None else value for value in given])
    fov = channels.pop("fov", fov)
    mistakes.warn(keys, groups, poses, times, fov)
    holds = np.array([k.hold or 0.0 for k in keys]) if any(k.hold for k in keys) else None
    steady = np.array([bool(k.steady) for k in keys]) if any(k.steady for k in keys) else None
    controls = _controls(keys)
    composed = np.array(sorted(k for kind, members in groups.items() if kind not in _CHECKED for k in members), dtype=int)
    if len(composed):  # the poses composed from other orientations (a rotvec of 1e308 is not finite), here, once
        found = check_poses(poses[composed], "pose", composed)[0]
        if found:
            raise InputError(found)
    return Keyframes._trusted(  # each pose checked above, once
        poses=poses, times=times, fov=fov, axes=doc.axes, up=world_up, sensor=getattr(doc, "sensor", None), **channels,
        dolly_zoom=dolly,
        targets=targets if "look_at" in groups else None, holds=holds, steady=steady, **controls,
        oriented=np.array([k.position is None or any(getattr(k, o) is not None for o in ORIENTATIONS) for k in keys]) if "position" in groups else None,
    )


_KINDS = ("extrinsic", "pose", *ORIENTATIONS)
"""How a key gives its pose, in the order they are looked for; a bare ``position`` has none."""
_CHECKED = ("extrinsic", "pose", "rotation", "euler")
"""The kinds of keys whose matrices :func:`check_poses` or :func:`orientations` check as they are
converted (the Euler angles' rotation matrices too); their poses are not checked again."""


def _controls(keys: list[Any]) -> dict[str, np.ndarray]:
    """The keys' per-key control fields as :class:`Keyframes` takes them, those some key gives: the
    eases as fractions (a named curve eases over half the leg, and names the key's ``ease_curve``),
    ``interpolation`` with ``hold`` spelled ``step``."""
    out: dict[str, np.ndarray] = {}
    for name in ("ease_in", "ease_out"):
        given = [getattr(k, name) for k in keys]
        if any(value is not None for value in given):
            out[name] = np.array([0.0 if v is None else HALF_LEG if isinstance(v, str) else v for v in given])
    named = [k.ease_curve or next((v for v in (k.ease_in, k.ease_out) if isinstance(v, str)), None) for k in keys]
    if any(named):
        out["ease_curve"] = np.array([name or "smooth" for name in named])
    if any(k.interpolation is not None for k in keys):
        out["interpolation"] = np.array([{None: "smooth", "hold": "step"}.get(k.interpolation, k.interpolation) for k in keys])
    if any(k.overshoot is not None for k in keys):
        out["overshoot"] = np.array([k.overshoot or "allow" for k in keys])
    return out


HALF_LEG = 0.5
"""The fraction of the leg a named ease (``ease_in: smooth``) takes."""
