"""Keyframes: camera poses with optional times and field of view, checked once on the way in.

A :class:`Keyframes` holds camera-to-world poses ``[[R, C], [0, 1]]`` (``R`` a rotation, ``C`` the
camera centre) in the camera ``axes`` it was given in. Every constructor checks what it is given:
rigid poses (orthonormal rotation, det +1, bottom row ``0 0 0 1``), strictly increasing times, a
field of view on every key or none.
"""

from __future__ import annotations

import warnings
from dataclasses import InitVar, dataclass, field, replace
from typing import Any

import numpy as np

from camlie import axes as axes_mod
from camlie import se3, so3
from camlie.choices import EASE_CURVES, INTERPOLATIONS, LENS_FIELDS, OVERSHOOTS
from camlie.lens import depths
from camlie.errors import InputError, KeyWarning, Problem, ProjectedWarning, option, shown_span, shown_tags, shown_time, shown_value

RIGID_TOL = se3.RIGID_TOL
"""Rotations off orthonormal (``|R^T R - I|_F``) by at most this are kept as they are."""
ROUNDING_TOL = 1e-5
"""Rotations off orthonormal by more than ``RIGID_TOL`` and at most this are projected onto SO(3)
silently, so outputs are rigid to 1e-12: the rounding of a rotation that another tool wrote.

An error ``E`` in the entries of ``R`` makes ``|R^T R - I|_F`` at most about ``2 |E|_F``. Stored in
float32 (relative error 2**-24 = 6e-8 per entry) that is ``2 sqrt(3) 6e-8 = 2e-7``; written with 7
significant digits (``%e``; up to 5e-7 on an entry near 1, 5e-8 below) about 1e-6; computed in
float32 a few roundings more. Measured on the real files of ``tests/test_realworld_checks.py``:
at most 1.7e-6 (instant-ngp's fox transforms.json; KITTI 00 from ORB-SLAM2 9.5e-7, a float32
camera_path.json 2.8e-7), so 1e-5 leaves a margin of 6."""
ORTHONORMAL_TOL = 1e-2
"""Largest ``|R^T R - I|_F`` accepted without ``repair``. Above ``ROUNDING_TOL`` and up to this the
rotation is projected with a warning (a rotation written with 3 decimals, such as ``0.866`` for
cos 30 degrees, is off by up to about 6 * 5e-4 = 3e-3; measured 6.2e-5); further off, its singular
values are more than about 0.5% from 1: a scale, a shear or a typo, not a rounded rotation, which
is refused unless ``repair`` projects it."""
BOTTOM_ROW_TOL = 1e-9
MAX_COORDINATE = 1e15
"""Largest camera centre coordinate accepted (metres: past the solar system); beyond it squared
distances overflow float64 and positions keep no sub-metre digits."""
QUATERNION_NORM_WARN = 0.01
"""A quaternion whose norm is off 1 by more than this is normalised with a warning."""


@dataclass(frozen=True, eq=False)
class Keyframes:
    """Camera keys: ``poses`` ``(K, 4, 4)`` camera-to-world in camera ``axes``.

    ``times`` ``(K,)`` seconds (strictly increasing) or ``None``: without times, key ``k`` is at
    ``k`` seconds (or the keys are spread over a duration); ``fov`` ``(K,)`` vertical degrees or
    ``None``; ``up`` the world up vector; ``targets`` ``(K, 3)`` the look-at points of keys that had
    one (``NaN`` rows for the others), or ``None``; ``holds`` ``(K,)`` seconds the camera rests at
    each key, or ``None``; ``oriented`` ``(K,)`` false for keys given by a position alone (their
    rotation is the identity, a placeholder that only ``orient="path"`` may ignore), or ``None``;
    ``size`` the ``(width, height)`` in pixels of the images the poses were captured with (read
    from COLMAP's cameras, a transforms.json or a camera path), or ``None``: the default render
    size of the outputs with intrinsics; ``dropped`` notes, set by readers, on what the capture's
    cameras have that the ideal pinhole camera of camlie's outputs cannot keep (distortion, a
    principal point off the centre, ``fx != fy``), said once by each output with intrinsics.

    What a file says about its own path (a nerfstudio camera path): ``loop`` true when the keys
    close a loop back to the first (``interpolate``'s default ``loop``), ``loop_seconds`` the
    closing leg's duration, ``fps`` the frame rate the file renders at (``interpolate``'s default
    sampling).

    The lens and the other channels, each ``(K,)`` on every key or ``None`` (:mod:`camlie.lens`,
    :mod:`camlie.channels`): at most one of ``fov``, ``focal_length`` (millimetres, on ``sensor``
    ``(width, height)`` mm, default 36 x 24) and ``hfov`` (horizontal degrees); at most one of
    ``focus_distance`` (metres from the camera centre along its viewing axis) and ``focus_target``
    ``(K, 3)`` (a world point whose depth along the viewing axis is the focus distance, frame by
    frame); ``fstop`` (the f-number); ``roll`` (degrees about the viewing direction, on top of the
    orientation: positive lowers the camera's right side, as an aircraft's roll).

    ``dolly_zoom`` ``(K, 3)``, or ``None``: a subject point per key, ``NaN`` on keys without one.
    Consecutive keys with the same subject make a dolly zoom (:func:`dolly_follows`): the lens is
    given on its first key only (``NaN`` on the others), and along it the lens keeps the subject's
    image size, ``tan(fov / 2)`` inversely proportional to the subject's depth along the viewing
    axis (:mod:`camlie.spline`).

    ``steady`` ``(K,)`` true for the keys a shake leaves still (:mod:`camlie.shake`), or ``None``.

    Per-key control (:mod:`camlie.easing`), each ``(K,)`` or ``None``: ``ease_in`` and ``ease_out``
    the fraction (0 to 1; 0 none) of the leg arriving at or leaving the key over which the camera
    slows to rest there or starts from it, ``ease_curve`` the ramp's shape (``linear``, ``smooth``,
    ``smoother``); ``interpolation`` of the leg leaving the key (``smooth``: the path's curve,
    ``linear``: the method's geodesic, ``step``: the camera stays, then cuts to the next key);
    ``overshoot`` ``none`` where the key's tangent is limited to its legs' hull (else ``allow``).
    """

    poses: np.ndarray
    times: np.ndarray | None = None
    fov: np.ndarray | None = None
    axes: str = "opengl"
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    targets: np.ndarray | None = None
    holds: np.ndarray | None = None
    oriented: np.ndarray | None = None
    size: tuple[int, int] | None = None
    dropped: tuple[str, ...] = ()
    loop: bool = False
    loop_seconds: float | None = None
    fps: float | None = None
    focal_length: np.ndarray | None = None
    hfov: np.ndarray | None = None
    sensor: tuple[float, float] | None = None
    focus_distance: np.ndarray | None = None
    focus_target: np.ndarray | None = None
    fstop: np.ndarray | None = None
    roll: np.ndarray | None = None
    dolly_zoom: np.ndarray | None = None
    steady: np.ndarray | None = None
    ease_in: np.ndarray | None = None
    ease_out: np.ndarray | None = None
    ease_curve: np.ndarray | None = None
    interpolation: np.ndarray | None = None
    overshoot: np.ndarray | None = None
    _poses_checked: InitVar[bool] = False
    """Private: the poses were checked already (see :meth:`_trusted`)."""

    def __post_init__(self, _poses_checked: bool) -> None:
        poses = floats(self.poses, "poses")
        if poses.ndim != 3 or poses.shape[1:] != (4, 4):
            raise InputError(f"poses must have shape (K, 4, 4), not {poses.shape}")
        if len(poses) < 2:
            raise InputError(f"a camera path needs at least 2 keyframes, not {len(poses)}")
        if self.axes not in axes_mod.AXES:
            raise InputError(f"axes must be one of {', '.join(axes_mod.AXES)}, not {self.axes!r}")
        n = len(poses)
        problems, poses = ([], poses) if _poses_checked else check_poses(poses, "pose")
        far = np.abs(poses[:, :3, 3]).max(axis=1)
        problems += [Problem(
            f"the camera centre is {far[k]:.3g} from the origin along an axis, past camlie's limit of {MAX_COORDINATE:g} "
            "(squared distances would overflow, and float64 keeps no sub-metre digits there); check the file's units",
            int(k), "position") for k in np.flatnonzero(far > MAX_COORDINATE)]
        up = floats(self.up, "up")
        if up.shape != (3,) or not np.all(np.isfinite(up)) or np.linalg.norm(up) < 1e-12:
            problems.append(Problem(f"must be a non-zero vector of 3 numbers, not {self.up!r}", field="up"))
        times = _optional_array(self.times, n, "time", problems)
        dolly, follows = _dolly(self.dolly_zoom, n, problems)
        fov = _optional_array(self.fov, n, "fov", problems, follows)
        holds = _optional_array(self.holds, n, "hold", problems)
        if times is not None:
            problems += check_times(times)
        if fov is not None:
            problems += [Problem(f"{fov[k]:g} is not between 0 and 180 degrees", int(k), "fov")
                         for k in np.flatnonzero(~((fov > 0) & (fov < 180) | follows))]
        channels = {name: _optional_array(getattr(self, name), n, name, problems, follows if name in LENS_FIELDS else None)
                    for name in _CHANNELS}
        problems += _channel_problems(channels, fov, follows)
        if dolly is not None and fov is None and channels["focal_length"] is None and channels["hfov"] is None:
            problems.append(Problem("needs a lens (fov, focal_length or hfov) on the key where the dolly zoom starts",
                                    int(np.flatnonzero(follows)[0]) - 1 if follows.any() else 0, "dolly_zoom"))
        focus_target = None
        if self.focus_target is not None:
            focus_target = floats(self.focus_target, "focus_target")
            if focus_target.shape != (n, 3) or not np.all(np.isfinite(focus_target)):
                problems.append(Problem(f"must be one finite point (x, y, z) per key, shape ({n}, 3), not {focus_target.shape}", field="focus_target"))
            elif channels["focus_distance"] is not None:
                problems.append(Problem("and 'focus_distance' are both given; give the focus as one of them", 0, "focus_target"))
        if self.sensor is not None:
            sensor = floats(self.sensor, "sensor")
            if sensor.shape != (2,) or not np.all(np.isfinite(sensor) & (sensor > 0)):
                problems.append(Problem(f"must be [width, height], two positive numbers of millimetres, not {self.sensor!r}", field="sensor"))
            else:
                object.__setattr__(self, "sensor", (float(sensor[0]), float(sensor[1])))
        if holds is not None:
            problems += [Problem(f"{holds[k]:g} seconds is negative; a hold is how long the camera rests", int(k), "hold") for k in np.flatnonzero(holds < 0)]
        targets = None if self.targets is None else floats(self.targets, "targets").reshape(n, 3)
        oriented = None if self.oriented is None else np.array(self.oriented, dtype=bool).reshape(n)
        steady = None if self.steady is None else np.array(self.steady, dtype=bool).reshape(n)
        named = {name: _names(getattr(self, name), n, name, choices, problems) for name, choices in _NAMED.items()}
        eases = _eases({name: getattr(self, name) for name in ("ease_in", "ease_out", "ease_curve")}, n, problems)
        if self.size is not None:
            size = tuple(self.size)
            if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v > 0 for v in size):
                problems.append(Problem(f"must be (width, height), two positive whole numbers of pixels, not {self.size!r}", field="size"))
            else:
                object.__setattr__(self, "size", (int(size[0]), int(size[1])))
        for name in ("loop_seconds", "fps"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float, np.floating)) and np.isfinite(value) and value > 0):
                problems.append(Problem(f"must be a positive number of {'seconds' if name == 'loop_seconds' else 'frames per second'}, not {value!r}", field=name))
        if problems:
            raise InputError(problems)
        object.__setattr__(self, "dropped", tuple(str(note) for note in self.dropped))
        values = dict(poses=poses, times=times, fov=fov, up=up, targets=targets, holds=holds, oriented=oriented, steady=steady,
                      focus_target=focus_target, dolly_zoom=dolly, **channels, **named, **eases)
        for name, value in values.items():
            if value is not None:
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.poses)

    def __repr__(self) -> str:
        """``Keyframes(5 keys, 0 to 4 s, axes opengl)`` (``untimed`` without times), plus ``fov``,
        ``holds``, the image size and ``loop`` where the keys have them: a summary, not the arrays."""
        times = "untimed" if self.times is None else shown_span(self.times[0], self.times[-1])
        parts = [f"{len(self.poses)} keys", times, f"axes {self.axes}", *shown_tags(self.fov, self.size)]
        parts += (["holds"] if self.holds is not None else []) + (["loop"] if self.loop else [])
        return f"Keyframes({', '.join(parts)})"

    @property
    def positions(self) -> np.ndarray:
        """Camera centres ``(K, 3)``."""
        return self.poses[:, :3, 3]

    @property
    def extrinsics(self) -> np.ndarray:
        """World-to-camera matrices ``(K, 4, 4)``, the inverse poses."""
        return se3.inverse(self.poses)

    @property
    def lens_kind(self) -> str | None:
        """The field the keys give their lens by (one of :data:`~camlie.choices.LENS_FIELDS`), or ``None``."""
        return next((name for name in LENS_FIELDS if getattr(self, name) is not None), None)

    def vertical_fovs(self, aspect: float | None = None) -> np.ndarray | None:
        """The keys' lens (``fov``, ``focal_length`` on the ``sensor`` or ``hfov``) as vertical
        degrees ``(K,)`` for images of ``aspect`` (width / height; default the keys' ``size``, else
        1920 x 1080's), ``NaN`` where a dolly zoom sets it; ``None`` without a lens."""
        from camlie.lens import DEFAULT_SENSOR, fov_of_zoom, zoom_of
        from camlie.pinhole import DEFAULT_SIZE

        kind = self.lens_kind
        if kind is None:
            return None
        width, height = self.size or DEFAULT_SIZE
        ratio = width / height if aspect is None else aspect
        return fov_of_zoom(zoom_of(kind, getattr(self, kind), ratio, (self.sensor or DEFAULT_SENSOR)[0]))

    def to_axes(self, axes: str) -> "Keyframes":
        """The same cameras in other camera axes (see :mod:`camlie.axes`)."""
        return replace(self, poses=axes_mod.convert_poses(self.poses, self.axes, axes), axes=axes,
                       _poses_checked=True)  # a sign flip of checked poses: as rigid as they were

    def select(self, keys: Any) -> "Keyframes":
        """The keys at ``keys`` (a slice, or indices), with every per-key field (times, lens, targets,
        holds, per-key control, ...); a
        loop's closing leg (``loop_seconds``) only while its ends, the last key and the first, stay."""
        index = np.arange(len(self))[keys]
        pick = lambda a: None if a is None else a[index]  # noqa: E731
        channels: dict[str, Any] = {name: pick(getattr(self, name)) for name in (*_CHANNELS, *_CONTROLS)}
        ends = len(index) > 0 and index[0] == 0 and index[-1] == len(self) - 1
        return replace(self, poses=self.poses[index], times=pick(self.times), fov=pick(self.fov),
                       targets=pick(self.targets), holds=pick(self.holds), oriented=pick(self.oriented),
                       steady=pick(self.steady), focus_target=pick(self.focus_target), dolly_zoom=pick(self.dolly_zoom),
                       **channels,
                       loop_seconds=self.loop_seconds if ends else None,
                       _poses_checked=True)  # these keys' poses were checked when they were built

    @classmethod
    def _trusted(cls, **kwargs: Any) -> "Keyframes":
        """Keys whose ``poses`` the caller has checked with :func:`check_poses` (or built from
        rotations that :func:`orientations` checked), so that they are not checked again: for
        :meth:`from_poses`, the readers and the keyframe-file path, which check each key once, where
        they can name its line and field. Everything else (shape, coordinates' size, times, fov,
        ...) is still checked."""
        return cls(**kwargs, _poses_checked=True)

    @classmethod
    def from_poses(cls, poses: Any, *, repair: bool = False, **kwargs: Any) -> "Keyframes":
        """Keys from camera-to-world matrices ``(K, 4, 4)``; ``kwargs`` as for the class.

        ``repair=True`` projects rotation parts off orthonormal onto SO(3), with a warning."""
        problems, poses = check_poses(floats(poses, "poses"), "pose", repair=repair)
        if problems:
            raise InputError(problems)
        return cls._trusted(poses=poses, **kwargs)

    @classmethod
    def from_extrinsics(cls, extrinsics: Any, *, repair: bool = False, **kwargs: Any) -> "Keyframes":
        """Keys from world-to-camera matrices ``(K, 4, 4)`` (the paper's extrinsics)."""
        problems, extrinsics = check_poses(floats(extrinsics, "extrinsics"), "extrinsic", repair=repair)
        if problems:
            raise InputError(problems)
        return cls._trusted(poses=se3.inverse(extrinsics), **kwargs)

    @classmethod
    def from_positions(
        cls,
        positions: Any,
        *,
        quaternions: Any = None,
        rotations: Any = None,
        rotvecs: Any = None,
        look_at: Any = None,
        axes: str = "opengl",
        up: Any = (0.0, 1.0, 0.0),
        repair: bool = False,
        **kwargs: Any,
    ) -> "Keyframes":
        """Keys from camera centres ``(K, 3)`` and at most one orientation for all keys.

        ``quaternions`` ``(K, 4)`` scalar-last, ``rotations`` ``(K, 3, 3)`` or ``rotvecs`` ``(K, 3)``
        (all camera-to-world), or ``look_at`` ``(K, 3)`` target points (or one point for every
        key); with none, the keys have positions only (for ``orient="path"``). Checked like a file.
        """
        positions = floats(positions, "positions")
        given = {k: v for k, v in dict(quaternion=quaternions, rotation=rotations, rotvec=rotvecs, look_at=look_at).items() if v is not None}
        if len(given) > 1:
            raise InputError("give at most one of quaternions, rotations, rotvecs, look_at")
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise InputError(f"positions must have shape (K, 3), not {positions.shape}")
        kind, value = next(iter(given.items()), ("position", None))
        value = None if value is None else floats(value, kind)
        if kind == "look_at" and value is not None:
            value = np.broadcast_to(value, positions.shape).copy()
        members = np.arange(len(positions))
        world_up = floats(up, "up")
        rotations_, problems = orientations(kind, value, positions, members, world_up, None, axes, repair)
        if problems:
            raise InputError(problems)
        return cls(
            poses=se3.compose(rotations_, positions), axes=axes, up=world_up,
            targets=value if kind == "look_at" else None,
            oriented=np.zeros(len(positions), dtype=bool) if kind == "position" else None, **kwargs)

    @classmethod
    def from_document(cls, document: Any, *, repair: bool = False) -> "Keyframes":
        """Deprecated (0.4 removes it): use :func:`camlie.keyfile.document.keyframes_from_document`.
        The value type does not know the keyframe file's document; the I/O layer does."""
        warnings.warn("Keyframes.from_document is deprecated; use camlie.keyfile.document.keyframes_from_document",
                      DeprecationWarning, stacklevel=2)
        from camlie.keyfile.document import keyframes_from_document  # the one import upwards, until 0.4 removes this

        return keyframes_from_document(document, repair=repair)


def orientations(
    kind: str, value: np.ndarray | None, positions: np.ndarray, keys: np.ndarray, world_up: np.ndarray,
    own_up: np.ndarray | None, axes: str, repair: bool,
) -> tuple[np.ndarray, list[Problem]]:
    """Camera-to-world rotations of a group of keys given the same way, and their problems.

    ``kind`` is ``quaternion`` (``value`` ``(m, 4)``), ``rotvec``, ``rotation`` (``(m, 3, 3)``),
    ``look_at`` (targets ``(m, 3)``, with ``own_up`` per key or ``None`` rows for the world's) or
    ``position`` (no orientation: identity placeholders). ``keys`` are the keys' indices.
    """
    m = len(keys)
    problems: list[Problem] = []
    if kind == "position":
        return np.tile(np.eye(3), (m, 1, 1)), problems
    assert value is not None  # every kind but a bare position gives its values
    if kind == "rotation":
        return check_rotations(value.reshape(m, 3, 3), "rotation", keys, repair)[::-1]
    if kind == "rotvec":
        return so3.exp(value), problems
    if kind == "quaternion":
        norms = np.linalg.norm(value, axis=1)
        for i in np.flatnonzero(norms < 1e-12):
            problems.append(Problem("is zero; a rotation quaternion needs a non-zero norm (identity is {x: 0, y: 0, z: 0, w: 1})", int(keys[i]), "quaternion"))
        for i in np.flatnonzero((norms >= 1e-12) & (np.abs(norms - 1.0) > QUATERNION_NORM_WARN)):
            warnings.warn(KeyWarning(Problem(f"norm is {norms[i]:.6g}, not 1; normalised", int(keys[i]), "quaternion")), stacklevel=3)
        return so3.matrix_from_quat(np.where(norms[:, None] < 1e-12, [0.0, 0.0, 0.0, 1.0], value)), problems
    ups = np.tile(world_up, (m, 1)) if own_up is None else np.where(np.isnan(own_up), world_up, own_up)
    has_own = np.zeros(m, dtype=bool) if own_up is None else ~np.isnan(own_up[:, 0])
    far = np.abs(value).max(axis=1) > MAX_COORDINATE
    for i in np.flatnonzero(far):
        problems.append(Problem(f"target {value[i].tolist()} is past camlie's limit of {MAX_COORDINATE:g} along an axis; check the file's units", int(keys[i]), "look_at"))
    with np.errstate(over="ignore", invalid="ignore"):  # centres past MAX_COORDINATE are refused by Keyframes
        forward = value - positions
        dist = np.linalg.norm(forward, axis=1)
        up_norm = np.linalg.norm(ups, axis=1)
        ok = dist > 1e-12 * np.maximum(1.0, np.abs(positions).max(axis=1))
        for i in np.flatnonzero(~ok):
            problems.append(Problem(f"target {value[i].tolist()} is the camera position itself; aim at a point away from the camera", int(keys[i]), "look_at"))
        for i in np.flatnonzero(has_own & (up_norm < 1e-12)):
            problems.append(Problem("is the zero vector; an up vector needs a direction", int(keys[i]), "up"))
        sine = np.linalg.norm(np.cross(forward, ups), axis=1) / np.maximum(dist * up_norm, 1e-300)
        for i in np.flatnonzero(ok & (up_norm >= 1e-12) & (sine < 1e-9)):
            field_, fix = ("up", "change this key's 'up'") if has_own[i] else ("look_at", "move the target, or give this key its own 'up'")
            problems.append(Problem(f"the camera looks straight along the up vector, so 'up' cannot level it; {fix}", int(keys[i]), field_))
        fine = ok & ~far & (up_norm >= 1e-12) & (sine >= 1e-9)
        rotations = np.tile(np.eye(3), (m, 1, 1))
        rotations[fine] = look_at_rotations(positions[fine], value[fine], ups[fine], axes)
    return rotations, problems


def check_poses(
    matrices: np.ndarray, name: str, keys: np.ndarray | None = None, repair: bool = False
) -> tuple[list[Problem], np.ndarray]:
    """Problems with 4x4 rigid transforms (shape, finiteness, bottom row, rotation part), and the
    matrices with their rotation parts projected onto SO(3) where ``repair`` fixed them."""
    if matrices.ndim != 3 or matrices.shape[1:] != (4, 4):
        return [Problem(f"must have shape (K, 4, 4), not {matrices.shape}", field=name)], matrices
    keys = np.arange(len(matrices)) if keys is None else keys
    finite = np.all(np.isfinite(matrices), axis=(1, 2))
    problems = [Problem("has a non-finite entry", int(k), name) for k in keys[~finite]]
    matrices = np.where(finite[:, None, None], matrices, np.eye(4))
    bottom = np.abs(matrices[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    for i in np.flatnonzero(bottom > BOTTOM_ROW_TOL):
        row = ", ".join(f"{x:g}" for x in matrices[i, 3])
        problems.append(Problem(f"bottom row is [{row}], not [0, 0, 0, 1]; a rigid transform ends in 0 0 0 1", int(keys[i]), name))
    found, rotations = check_rotations(matrices[:, :3, :3], name, keys, repair)
    fixed = se3.compose(rotations, matrices[:, :3, 3])
    return problems + found, fixed


def check_rotations(
    rotations: np.ndarray, name: str, keys: np.ndarray, repair: bool
) -> tuple[list[Problem], np.ndarray]:
    """Problems with rotation matrices, and the rotations: projected onto SO(3) where they were
    off orthonormal by more than ``RIGID_TOL`` and at most ``ORTHONORMAL_TOL`` (with one warning
    for those over ``ROUNDING_TOL``), or further off where ``repair`` fixed them (with a warning)."""
    error = so3.orthonormality_error(rotations)
    det = np.linalg.det(rotations)
    problems: list[Problem] = []
    rotation = det > 0.0
    bad = np.flatnonzero((error > ORTHONORMAL_TOL) | ~rotation)
    fixed = rotations.copy()
    nearly = (error > RIGID_TOL) & (error <= ORTHONORMAL_TOL) & rotation
    if np.any(nearly):
        fixed[nearly] = so3.project(rotations[nearly])
    rounded = np.flatnonzero(nearly & (error > ROUNDING_TOL))
    if len(rounded):
        worst = rounded[np.argmax(error[rounded])]
        more = f" (and {len(rounded) - 1} more key(s), from {error[rounded].min():.2g})" if len(rounded) > 1 else ""
        warnings.warn(ProjectedWarning(Problem(
            f"rotation part is off orthonormal by {error[worst]:.2g} (|R^T R - I|){more}, more than the "
            f"{ROUNDING_TOL:g} that rounding explains; projected onto the nearest rotation", int(keys[worst]), name)), stacklevel=3)
    for i in bad:
        k = int(keys[i])
        if det[i] <= 0.0:
            problems.append(Problem(
                f"rotation part has determinant {det[i]:.3g}: a reflection or a degenerate matrix, not a rotation "
                f"(a flipped axis? check the file's camera 'axes'); {option('repair', True)} cannot fix this", k, name))
        elif repair:
            fixed[i] = so3.project(rotations[i])
            warnings.warn(ProjectedWarning(Problem(
                f"rotation part was off orthonormal by {error[i]:.2g} (|R^T R - I|); projected onto the "
                f"nearest rotation ({option('repair', True)})", k, name)), stacklevel=3)
        else:
            problems.append(Problem(
                f"rotation part is not orthonormal: |R^T R - I| = {error[i]:.2g}, det = {det[i]:.6g} "
                f"(more than {ORTHONORMAL_TOL:g}: not a rotation with rounded entries); fix the matrix, or pass "
                f"{option('repair', True)} to project it onto the nearest rotation", k, name))
    return problems, fixed


def check_times(times: np.ndarray) -> list[Problem]:
    """Problems with key times: they must increase strictly. Times are shown in full
    (:func:`camlie.errors.shown_time`), so that two that differ never print alike."""
    steps = np.diff(times)
    return [
        Problem(
            f"time {shown_time(times[k + 1])} {'repeats' if steps[k] == 0 else 'is before'} keyframe {k}'s time "
            f"{shown_time(times[k])}; times must increase strictly", int(k + 1), "time")
        for k in np.flatnonzero(~(steps > 0)) if np.isfinite(steps[k])
    ]


def look_at_rotations(positions: np.ndarray, targets: np.ndarray, up: np.ndarray, axes: str) -> np.ndarray:
    """Camera-to-world rotations of cameras at ``positions`` aiming at ``targets``, level with ``up``.

    In OpenGL axes the camera's -z points at the target and its x axis is horizontal
    (``x = forward x up``); ``axes`` converts the result. Callers check that the target is not
    the position and not straight along ``up``.
    """
    forward = targets - positions
    forward = forward / np.linalg.norm(forward, axis=-1, keepdims=True)
    right = np.cross(forward, np.broadcast_to(up, forward.shape))
    right = right / np.linalg.norm(right, axis=-1, keepdims=True)
    rotations = np.stack([right, np.cross(right, forward), -forward], -1)
    return rotations * axes_mod.FLIP[:3] if axes == "opencv" else rotations


def roll_rotations(roll: np.ndarray, axes: str = "opengl") -> np.ndarray:
    """The rotations ``M`` ``(N, 3, 3)`` that roll cameras by ``roll`` degrees: ``R M`` is ``R``
    turned right-handedly about its viewing direction, so that a positive roll lowers the camera's
    right side (an aircraft's roll). ``Rz(-roll)`` in OpenGL axes (looking down -z), ``Rz(roll)``
    in OpenCV axes (down +z); ``M(-roll)`` undoes it."""
    angle = np.radians(np.asarray(roll, dtype=float)) * (-1.0 if axes == "opengl" else 1.0)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((len(angle), 3, 3))
    out[:, 0, 0] = out[:, 1, 1] = c
    out[:, 0, 1], out[:, 1, 0] = -s, s
    out[:, 2, 2] = 1.0
    return out


def depths_in_front(points: np.ndarray, poses: np.ndarray, keys: np.ndarray, field: str, fix: str) -> np.ndarray:
    """:func:`depths` of ``points`` at keys ``keys`` (their indices) of OpenGL ``poses``, each of
    which must be in front of its camera: else an :class:`InputError` naming each
    such key and ``field``, and saying ``fix``."""
    depth = depths(points, poses)
    behind = np.flatnonzero(~(depth > 0))
    if len(behind):
        raise InputError([Problem(f"{points[i].tolist()} is not in front of the camera (its depth along the viewing axis is "
                                  f"{depth[i]:.6g} m); {fix}", int(keys[i]), field) for i in behind])
    return depth


def floats(value: Any, name: str) -> np.ndarray:
    """``value`` as a float array, or an :class:`InputError` naming ``name`` when it is not numbers
    (or holds an integer too large for a float)."""
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError, OverflowError) as error:
        raise InputError(f"{name} must be numbers: {error}") from None


_CHANNELS = ("focal_length", "hfov", "focus_distance", "fstop", "roll")
"""The per-key channels beside ``fov`` (one number a key each)."""
_NAMED = {"interpolation": INTERPOLATIONS, "overshoot": OVERSHOOTS}
"""The per-key fields that take a name, and their choices (``None`` on a key: the first)."""
_CONTROLS = ("ease_in", "ease_out", "ease_curve", *_NAMED)
"""The per-key control fields (:mod:`camlie.easing`)."""
SPELLED = {"interpolation": {"hold": "step"}}
"""Other spellings a per-key name field takes: ``interpolation: hold`` is ``step``."""
EASE_RULE = "an ease is the fraction of the leg over which the camera slows to rest or starts from it, 0 to 1"
NAMED_EASE = 0.5
"""The fraction of the leg a named ease (``ease_in: smooth``) takes."""


def _names(value: Any, n: int, name: str, choices: tuple[str, ...], problems: list[Problem]) -> np.ndarray | None:
    """A per-key field of names ``(n,)`` (text), each one of ``choices`` (or spelled as :data:`SPELLED`
    says; ``None`` on a key is the first choice); ``None`` stays ``None``."""
    if value is None:
        return None
    names = [choices[0] if v is None else SPELLED.get(name, {}).get(v, v) for v in np.array(value, dtype=object).reshape(-1).tolist()]
    if len(names) != n:
        problems.append(Problem(f"must be one name per key, {n}, not {len(names)}", field=name))
        return None
    for k in [k for k, v in enumerate(names) if v not in choices]:
        problems.append(Problem(f"is {shown_value(names[k])}; choose one of {', '.join(choices)}", k, name))
    return np.array(names, dtype=str)


def _eases(given: dict[str, Any], n: int, problems: list[Problem]) -> dict[str, Any]:
    """The keys' ``ease_in`` and ``ease_out`` ``(n,)`` as fractions of the leg (0: none), each given
    on a key as a fraction or a named curve (:data:`NAMED_EASE` of the leg along that curve), and
    their ``ease_curve`` (given, or named by an ease; ``smooth`` where neither): a key whose eases
    name two curves is a problem. ``None`` on a key: not given."""
    out: dict[str, Any] = {}
    curves: list[dict[str, str]] = [{} for _ in range(n)]
    for name, value in given.items():
        if value is None:
            continue
        values = np.array(value, dtype=object).reshape(-1).tolist()
        if len(values) != n:
            problems.append(Problem(f"must have one value per key, shape ({n},), not ({len(values)},)", field=name))
            continue
        if name == "ease_curve":
            for k, v in enumerate(values):
                if v is not None and v not in EASE_CURVES:
                    problems.append(Problem(f"is {shown_value(v)}; choose one of {', '.join(EASE_CURVES)}", k, name))
                elif v is not None:
                    curves[k][name] = v
            continue
        fractions = np.zeros(n)
        for k, v in enumerate(values):
            if isinstance(v, str) and v in EASE_CURVES:
                fractions[k] = NAMED_EASE
                curves[k][name] = v
            elif v is None:
                continue
            elif isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
                problems.append(Problem(f"is {shown_value(v)}; give a fraction of the leg from 0 to 1, or a named curve: "
                                        f"{', '.join(EASE_CURVES)}", k, name))
            elif not 0.0 <= v <= 1.0:
                problems.append(Problem(f"is {float(v):g}; {EASE_RULE}", k, name))
            else:
                fractions[k] = float(v)
        out[name] = fractions
    for k, said in enumerate(curves):
        if len(set(said.values())) > 1:
            shown = " and ".join(f"'{curve}' ({field})" for field, curve in said.items())
            problems.append(Problem(f"the eases name {shown}; a key's eases have one curve: give it once, as 'ease_curve'",
                                    k, "ease_curve"))
    if any(said for said in curves) or given["ease_curve"] is not None:
        out["ease_curve"] = np.array([next(iter(said.values()), "smooth") for said in curves], dtype=str)
    return out


def dolly_follows(dolly: np.ndarray | None) -> np.ndarray:
    """Per key of ``dolly`` ``(K, 3)`` subject points (``NaN`` rows: none): whether it continues the
    previous key's dolly zoom (the same subject), so that its lens follows from the subject's depth."""
    if dolly is None:
        return np.zeros(0, dtype=bool)
    same = np.all(dolly[1:] == dolly[:-1], axis=1)  # NaN rows are never equal
    return np.append(False, same)


def _dolly(value: Any, n: int, problems: list[Problem]) -> tuple[np.ndarray | None, np.ndarray]:
    """The keys' dolly-zoom subjects ``(K, 3)`` (``NaN`` rows where none) and :func:`dolly_follows`."""
    if value is None:
        return None, np.zeros(n, dtype=bool)
    dolly = floats(value, "dolly_zoom")
    if dolly.shape != (n, 3):
        problems.append(Problem(f"must be one point (x, y, z) per key, NaN where none, shape ({n}, 3), not {dolly.shape}", field="dolly_zoom"))
        return None, np.zeros(n, dtype=bool)
    problems += [Problem("must be a finite point (x, y, z), or NaN on every coordinate (no dolly zoom)", int(k), "dolly_zoom")
                 for k in np.flatnonzero((np.isnan(dolly).any(axis=1) != np.isnan(dolly).all(axis=1)) | np.isinf(dolly).any(axis=1))]
    return dolly, dolly_follows(dolly)
_POSITIVE = {"focal_length": "millimetres", "focus_distance": "metres", "fstop": "an f-number"}


def _channel_problems(channels: dict[str, np.ndarray | None], fov: np.ndarray | None, follows: np.ndarray) -> list[Problem]:
    """The channels' ranges, and at most one lens field (``fov``, ``focal_length``, ``hfov``); the
    lens is not checked at keys that follow a dolly zoom (``NaN`` there)."""
    problems: list[Problem] = []
    for name, unit in _POSITIVE.items():
        value = channels[name]
        if value is not None:
            gaps = follows if name in LENS_FIELDS else False
            problems += [Problem(f"{value[k]:g} is not positive; give {unit}, more than 0", int(k), name)
                         for k in np.flatnonzero(~((value > 0) | gaps))]
    hfov = channels["hfov"]
    if hfov is not None:
        problems += [Problem(f"{hfov[k]:g} is not between 0 and 180 degrees", int(k), "hfov")
                     for k in np.flatnonzero(~((hfov > 0) & (hfov < 180) | follows))]
    lenses = [name for name, value in (("fov", fov), ("focal_length", channels["focal_length"]), ("hfov", hfov)) if value is not None]
    if len(lenses) > 1:
        problems.append(Problem(f"and '{lenses[1]}' are both given; give the lens as one of fov, focal_length or hfov", 0, lenses[0]))
    return problems


def _optional_array(value: Any, n: int, name: str, problems: list[Problem], gaps: np.ndarray | None = None) -> np.ndarray | None:
    """``value`` as one finite number per key; ``NaN`` exactly at the keys ``gaps`` (a lens where a
    dolly zoom sets it), where a number is refused."""
    if value is None:
        return None
    array = floats(value, name)
    if array.shape != (n,):
        problems.append(Problem(f"must have one value per key, shape ({n},), not {array.shape}", field=name))
        return None
    gaps = np.zeros(n, dtype=bool) if gaps is None else gaps
    problems += [Problem("is not a finite number", int(k), name) for k in np.flatnonzero(~np.isfinite(array) & ~gaps)]
    problems += [Problem(f"is given on a key that continues keyframe {k - 1}'s dolly zoom, where the lens keeps the subject's "
                         "image size; leave it out there (NaN), and give it on the key where the dolly zoom starts", int(k), name)
                 for k in np.flatnonzero(gaps & ~np.isnan(array))]
    return array
