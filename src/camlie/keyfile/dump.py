"""Keyframes written as a camlie keyframe file (YAML or JSON), to be read back and edited.

The YAML has the plain shape that :mod:`camlie.keyfile.flow` reads fast: ``axes``, ``up``, then
``keyframes`` with one flow mapping a key. A key with a ``look_at`` target whose pose is that
target's look-at rotation (level with the file's ``up``, to :data:`LOOK_AT_TOL`) is written as
``position`` + ``look_at``, which stays aimed when the user moves either; any other as ``position``
+ ``quaternion``. ``time``, the lens (``fov``, ``focal_length`` or ``hfov``, and the file's
``sensor``), the focus, ``fstop``, ``roll``, ``hold``, ``steady`` and the per-key control (eases,
``interpolation``, ``overshoot``) follow where the keys have them. Numbers are the
shortest text that reads back to the same double, so the file reads back to the same keys
(rotations from a look-at or a quaternion to about 1e-15).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from camlie import so3
from camlie.choices import KEY_CHANNELS
from camlie.keyframes import Keyframes, look_at_rotations

LOOK_AT_TOL = 1e-9
"""A key's rotation within this (largest entry) of its target's look-at rotation is written as the look-at."""


def document(keys: Keyframes) -> dict[str, Any]:
    """The keyframe document of ``keys`` (a dict as YAML or JSON holds it)."""
    positions = keys.positions
    aimed = np.zeros(len(keys), dtype=bool)
    if keys.targets is not None:
        known = np.all(np.isfinite(keys.targets), axis=1)
        level = look_at_rotations(positions[known], keys.targets[known], keys.up, keys.axes)
        aimed[known] = np.abs(level - keys.poses[known, :3, :3]).max(axis=(1, 2)) <= LOOK_AT_TOL
    quaternions = so3.quat_from_matrix(keys.poses[:, :3, :3])
    frames = []
    for k in range(len(keys)):
        key: dict[str, Any] = {} if keys.times is None else {"time": float(keys.times[k])}
        key["position"] = positions[k].tolist()
        if aimed[k]:
            key["look_at"] = keys.targets[k].tolist()  # type: ignore[index]  # aimed only where there are targets
        else:
            key["quaternion"] = dict(zip("xyzw", quaternions[k].tolist()))
        for name in KEY_CHANNELS:
            value = getattr(keys, name)
            if value is not None and not np.isnan(value[k]).any():
                key[name] = value[k].tolist()
        if keys.holds is not None and keys.holds[k] > 0:
            key["hold"] = float(keys.holds[k])
        if keys.steady is not None and keys.steady[k]:
            key["steady"] = True
        key.update(_controls(keys, k))
        frames.append(key)
    sensor = {} if keys.sensor is None else {"sensor": list(keys.sensor)}
    return {"axes": keys.axes, "up": keys.up.tolist(), **sensor, "keyframes": frames}


CONTROL_DEFAULTS = {"ease_in": 0.0, "ease_out": 0.0, "ease_curve": "smooth", "interpolation": "smooth", "overshoot": "allow"}
"""The per-key control fields, each written where a key's differs from this default."""


def _controls(keys: Keyframes, k: int) -> dict[str, Any]:
    """Key ``k``'s per-key control fields that are not their defaults."""
    values = {name: getattr(keys, name) for name in CONTROL_DEFAULTS}
    return {name: value[k].item() for name, value in values.items() if value is not None and value[k] != CONTROL_DEFAULTS[name]}


def dumps(keys: Keyframes, *, format: str = "yaml", comment: str | None = None) -> str:
    """``keys`` as the text of a keyframe file in ``format`` (``yaml`` or ``json``); a YAML file starts
    with ``comment`` (its lines as ``#`` comments)."""
    doc = document(keys)
    if format == "json":
        return json.dumps(doc, indent=1) + "\n"
    lines = [f"# {line}".rstrip() for line in (comment or "").splitlines()]
    lines += [f"axes: {doc['axes']}", f"up: {json.dumps(doc['up'])}"]
    lines += ([f"sensor: {json.dumps(doc['sensor'])}"] if "sensor" in doc else []) + ["keyframes:"]
    lines += [f"  - {_flow(key)}" for key in doc["keyframes"]]
    return "\n".join(lines) + "\n"


def write_keyframes(keys: Keyframes, target: str | Path, *, comment: str | None = None) -> None:
    """Write ``keys`` to the keyframe file ``target`` (JSON for a ``.json`` name, else YAML),
    atomically (a failure leaves no partial file)."""
    from camlie.export import atomic_output

    target = Path(target)
    text = dumps(keys, format="json" if target.suffix.lower() == ".json" else "yaml", comment=comment)
    with atomic_output(target) as stream:
        stream.write(text.encode())


def _flow(value: Any) -> str:
    """A YAML flow value with bare keys: ``{time: 0.0, position: [1.0, 2.0, 3.0]}``."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{name}: {_flow(v)}" for name, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_flow(v) for v in value) + "]"
    return json.dumps(value)
