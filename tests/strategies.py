"""Shared hypothesis strategies and small helpers for the property tests.

Rotations are drawn in three regimes that exercise different branches of the closed forms:

- near 0: ``1e-12 .. 1e-4`` rad (log-uniform), where the Taylor branches and the sinc forms matter;
- near pi: ``pi - 1e-4 .. pi - 1e-12`` (log-uniform distance to pi), and exactly ``pi``, where the
  log is (nearly) set-valued and the quaternion's ``w`` vanishes;
- generic: uniform in ``[0, pi]``.

Axes are random unit vectors, or exactly a coordinate axis (signed), which puts exact zeros in the
matrices and hits every pivot of Shepperd's rule at pi. Rotation matrices built here come from scipy
(``Rotation.from_rotvec``), not from camlie, so they are an independent input.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from camlie import choices
from camlie.curves import Shape, smoothness
from camlie.methods import METHODS as METHOD_CLASSES

PI = float(np.pi)

# ---------------------------------------------------------------------------------------------
# The library's choices, from its registries, for parametrising tests over every one of them

METHODS = list(METHOD_CLASSES)
RIGID = [name for name, method in METHOD_CLASSES.items() if method.rigid]
NOT_RIGID = [name for name in METHODS if name not in RIGID]
CURVES = list(choices.CURVE_NAMES)
SMOOTH = [curve for curve in CURVES if smoothness(curve, Shape()) >= 1]
"""The curves with a continuous velocity at the keys (C1 or better, with the default shape)."""
ORIENTS = list(choices.ORIENTS)
ENDS = list(choices.ENDS)
SPEEDS = list(choices.SPEEDS)
EASES = list(choices.EASES)
TIMINGS = list(choices.TIMINGS)

# ---------------------------------------------------------------------------------------------
# Scalars


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats in ``[lo, hi]`` (``0 < lo <= hi``), uniform in ``log10``."""
    return st.floats(np.log10(lo), np.log10(hi), allow_nan=False).map(lambda e: min(max(10.0**e, lo), hi))


small_angles = log_uniform(1e-12, 1e-4)
"""Angles in ``[1e-12, 1e-4]`` rad."""


def angles(max_angle: float = PI, min_angle: float = 0.0) -> st.SearchStrategy[float]:
    """Rotation angles in ``[min_angle, max_angle]``, mixing the near-0, near-pi and generic regimes.

    The near-0 regime is ``1e-12 .. 1e-4`` (clipped to the range); the near-pi regime is a
    log-uniform distance ``1e-12 .. 1e-4`` below ``max_angle`` when ``max_angle`` is within
    ``1e-4`` of pi (so ``max_angle = pi - 1e-6`` still draws ``pi - 1e-6 .. pi - 1e-4``), and exactly
    ``pi`` when ``max_angle >= pi``. Exact ``0`` is included when ``min_angle == 0``.
    """
    parts: list[st.SearchStrategy[float]] = [st.floats(min_angle, max_angle, allow_nan=False)]
    lo, hi = max(min_angle, 1e-12), min(max_angle, 1e-4)
    if lo <= hi:
        parts.append(log_uniform(lo, hi))
    if min_angle == 0.0:
        parts.append(st.just(0.0))
    top = min(max_angle, PI)
    d_lo, d_hi = max(PI - top, 1e-12), 1e-4
    if d_lo <= d_hi and PI - d_hi >= min_angle:
        parts.append(log_uniform(d_lo, d_hi).map(lambda d: PI - d).filter(lambda a: min_angle <= a <= max_angle))
    if max_angle >= PI >= min_angle:
        parts.append(st.just(PI))
    return st.one_of(parts)


# ---------------------------------------------------------------------------------------------
# Vectors

_coord = st.floats(-1.0, 1.0, allow_nan=False)


@st.composite
def unit_vectors(draw) -> np.ndarray:
    """Random unit 3-vectors, or a signed coordinate axis."""
    if draw(st.booleans()):
        axis = np.zeros(3)
        axis[draw(st.integers(0, 2))] = draw(st.sampled_from([-1.0, 1.0]))
        return axis
    v = np.array([draw(_coord), draw(_coord), draw(_coord)])
    n = np.linalg.norm(v)
    if n < 1e-3:
        v, n = np.array([0.3, -0.5, 0.8]), np.linalg.norm([0.3, -0.5, 0.8])
    return v / n


def rotvecs(max_angle: float = PI, min_angle: float = 0.0) -> st.SearchStrategy[np.ndarray]:
    """Rotation vectors ``axis * angle`` with the angle regimes of :func:`angles`."""
    return st.builds(lambda axis, angle: axis * angle, unit_vectors(), angles(max_angle, min_angle))


def translations(max_norm: float = 100.0) -> st.SearchStrategy[np.ndarray]:
    """Vectors up to ``max_norm`` long: zero, tiny, or any length, in a random direction."""
    length = st.one_of(st.just(0.0), log_uniform(1e-9, 1.0), st.floats(0.0, max_norm, allow_nan=False))
    return st.builds(lambda axis, n: axis * n, unit_vectors(), length)


# ---------------------------------------------------------------------------------------------
# Group elements (built with scipy, independently of camlie)


def rotation_from_rotvec(phi: np.ndarray) -> np.ndarray:
    return Rotation.from_rotvec(np.asarray(phi, dtype=float)).as_matrix()


def pose_matrix(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


def rotations(max_angle: float = PI, min_angle: float = 0.0) -> st.SearchStrategy[np.ndarray]:
    """Rotation matrices (scipy's ``from_rotvec``) with the angle regimes of :func:`angles`."""
    return rotvecs(max_angle, min_angle).map(rotation_from_rotvec)


@st.composite
def unit_quaternions(draw) -> np.ndarray:
    """Unit quaternions ``(x, y, z, w)`` of either sign: from a rotation vector (all angle regimes,
    so ``w`` near 0 and near 1), or a random 4-vector normalised."""
    if draw(st.booleans()):
        axis, angle = draw(unit_vectors()), draw(angles())
        q = np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])
    else:
        v = np.array([draw(_coord) for _ in range(4)])
        if np.linalg.norm(v) < 1e-3:
            v = np.array([0.1, 0.2, -0.3, 0.9])
        q = v / np.linalg.norm(v)
    return q * draw(st.sampled_from([-1.0, 1.0]))


def poses(max_angle: float = PI, max_translation: float = 100.0) -> st.SearchStrategy[np.ndarray]:
    """Rigid 4x4 camera-to-world matrices, bottom row exactly ``0 0 0 1``."""
    return st.builds(pose_matrix, rotations(max_angle), translations(max_translation))


def twists(max_angle: float = PI, max_rho: float = 100.0, min_angle: float = 0.0) -> st.SearchStrategy[np.ndarray]:
    """Twists ``(rho, phi)``, translation first."""
    return st.builds(lambda rho, phi: np.concatenate([rho, phi]), translations(max_rho), rotvecs(max_angle, min_angle))


@st.composite
def pose_lists(draw, min_size: int = 2, max_size: int = 5, max_step_angle: float = 3.0, max_translation: float = 100.0) -> np.ndarray:
    """Stacks ``(K, 4, 4)`` of poses whose neighbours differ by a rotation of at most
    ``max_step_angle`` (keep it below ``pi - 1e-3`` to avoid the 180-degree warnings)."""
    k = draw(st.integers(min_size, max_size))
    first = draw(poses(PI, max_translation))
    out = [first]
    for _ in range(k - 1):
        step = pose_matrix(draw(rotations(max_step_angle)), draw(translations(max_translation)))
        nxt = out[-1] @ step
        nxt[3] = [0.0, 0.0, 0.0, 1.0]
        # Keep the centres within ~max_translation of the origin, so tolerances scale simply.
        nxt[:3, 3] = np.clip(nxt[:3, 3], -max_translation, max_translation)
        out.append(nxt)
    return np.stack(out)


def generic_pose_pairs(max_angle: float = 3.0, max_translation: float = 100.0) -> st.SearchStrategy[np.ndarray]:
    """Two-key stacks ``(2, 4, 4)`` with a relative rotation of at most ``max_angle``."""
    return pose_lists(2, 2, max_angle, max_translation)


# ---------------------------------------------------------------------------------------------
# Checks


def scale(*arrays: np.ndarray) -> float:
    """``1 + max |entry|``: absolute tolerances are ``tol * scale`` when translations are ~100."""
    return 1.0 + max(float(np.max(np.abs(a))) for a in arrays)


def rigidity_errors(poses_: np.ndarray) -> tuple[float, float, float]:
    """``max |R^T R - I|_F``, ``max |det R - 1|``, ``max |bottom row - (0 0 0 1)|`` of 4x4 poses
    (or 3x3 rotations, with 0 for the bottom row)."""
    poses_ = np.asarray(poses_)
    r = poses_[..., :3, :3]
    ortho = np.linalg.norm(np.swapaxes(r, -1, -2) @ r - np.eye(3), axis=(-2, -1)).max()
    det = np.abs(np.linalg.det(r) - 1.0).max()
    if poses_.shape[-1] == 3:  # rotations only
        return float(ortho), float(det), 0.0
    bottom = np.abs(poses_[..., 3, :] - [0.0, 0.0, 0.0, 1.0]).max()
    return float(ortho), float(det), float(bottom)


def twist_matrix(xi: np.ndarray) -> np.ndarray:
    """The 4x4 matrix ``[[hat(phi), rho], [0, 0]]`` of a twist ``(rho, phi)``."""
    rho, phi = xi[:3], xi[3:]
    out = np.zeros((4, 4))
    out[:3, :3] = [[0.0, -phi[2], phi[1]], [phi[2], 0.0, -phi[0]], [-phi[1], phi[0], 0.0]]
    out[:3, 3] = rho
    return out


def rot(axis: str | np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about a named axis or a vector (normalised), by scipy."""
    if isinstance(axis, str):
        axis = np.eye(3)["xyz".index(axis)]
    axis = np.asarray(axis, dtype=float)
    return rotation_from_rotvec(axis / np.linalg.norm(axis) * angle)


# --- keyframe documents (dicts as YAML or JSON give them) -------------------------------------
# Mostly near-valid documents with random mutations, for fuzzing the reader, and fully valid
# ones in the plain form most files have.

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.text(max_size=8),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0, 1, -1, 0.5, 1e-300, 1e300]),
)
json_values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=6), inner, max_size=4), max_leaves=20)
number = st.one_of(st.floats(-100, 100), st.integers(-5, 5))
vector = st.lists(number, min_size=2, max_size=4)
matrix = st.one_of(
    st.lists(st.lists(number, min_size=3, max_size=5), min_size=3, max_size=5),
    st.lists(number, min_size=15, max_size=17),
    st.just([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
)
field_values = {
    "time": number,
    "extrinsic": matrix,
    "pose": matrix,
    "position": vector,
    "quaternion": st.fixed_dictionaries({"x": number, "y": number, "z": number, "w": number}) | json_values,
    "euler": st.fixed_dictionaries({"angles": vector, "order": st.sampled_from(["xyz", "ZYX", "xx", "zxz", "q"])}) | json_values,
    "rotvec": vector,
    "rotation": matrix,
    "look_at": vector,
    "up": vector,
    "fov": number,
    "postion": vector,
}
keyframe = st.dictionaries(st.sampled_from(sorted(field_values)), st.none(), min_size=1, max_size=4).flatmap(
    lambda keys: st.fixed_dictionaries({k: st.one_of(field_values[k], json_values) for k in keys})
)
documents = st.fixed_dictionaries(
    {"keyframes": st.one_of(st.lists(keyframe, min_size=0, max_size=5), json_values)},
    optional={"axes": st.sampled_from(["opengl", "opencv", "directx"]) | json_values, "up": vector | json_values},
)


def _rows(matrix: np.ndarray) -> list:
    return matrix.tolist()


@st.composite
def valid_keys(draw) -> dict:
    """One valid keyframe, of any of the seven kinds, with JSON-plain values."""
    kind = draw(st.sampled_from(["extrinsic", "pose", "quaternion", "euler", "rotvec", "rotation", "look_at"]))
    position = draw(st.lists(st.floats(-50, 50), min_size=3, max_size=3))
    rotation = draw(rotations())
    if kind in ("extrinsic", "pose"):
        pose = pose_matrix(rotation, np.array(position))
        matrix = np.linalg.inv(pose) if kind == "extrinsic" else pose
        matrix[3] = [0, 0, 0, 1]
        value = _rows(matrix) if draw(st.booleans()) else matrix.ravel().tolist()
        return {kind: value}
    key: dict = {"position": position}
    if kind == "quaternion":
        q = draw(unit_quaternions())
        key[kind] = dict(zip("xyzw", q.tolist()))
    elif kind == "euler":
        order = draw(st.sampled_from(["xyz", "ZYX", "zxz", "Y", "xy"]))
        key[kind] = {"angles": draw(st.lists(st.floats(-360, 360), min_size=len(order), max_size=len(order))), "order": order}
        if draw(st.booleans()):
            key[kind]["degrees"] = draw(st.booleans())
    elif kind == "rotvec":
        key[kind] = draw(rotvecs()).tolist()
    elif kind == "rotation":
        key[kind] = _rows(rotation) if draw(st.booleans()) else rotation.ravel().tolist()
    else:
        offset = draw(st.lists(st.floats(-10, 10), min_size=3, max_size=3).filter(lambda v: abs(v[0]) > 0.5))
        key[kind] = [p + o for p, o in zip(position, offset)]
        if draw(st.booleans()):
            key["up"] = [0.0, 1.0, 0.0]
    return key


@st.composite
def valid_documents(draw) -> dict:
    """A valid keyframe document: 2 to 6 keys, with times and fov on all keys or none."""
    keys = draw(st.lists(valid_keys(), min_size=2, max_size=6))
    if draw(st.booleans()):
        time = draw(st.floats(-100, 100))
        for key in keys:
            key["time"] = time
            time += draw(st.sampled_from([0.5, 1, 2.25]))
    if draw(st.booleans()):
        for key in keys:
            key["fov"] = draw(st.floats(1, 179) | st.integers(1, 179))
    for key in keys:  # per-key control, on some keys (each leg's eases adding up to at most 1)
        if draw(st.integers(0, 3)) == 0:
            key["ease_in"] = draw(st.sampled_from([0, 0.25, 0.5, "linear", "smooth", "smoother"]))
        if draw(st.integers(0, 3)) == 0:
            key["ease_out"] = draw(st.sampled_from([0, 0.25, 0.5, 1 / 3]))
        if draw(st.integers(0, 3)) == 0:
            key["interpolation"] = draw(st.sampled_from(["smooth", "linear", "step", "hold"]))
        if draw(st.integers(0, 5)) == 0:
            key["overshoot"] = draw(st.sampled_from(["allow", "none"]))
        if draw(st.integers(0, 5)) == 0 and not isinstance(key.get("ease_in"), str):
            key["ease_curve"] = draw(st.sampled_from(["linear", "smooth", "smoother"]))
    document: dict = {"keyframes": keys}
    if draw(st.booleans()):
        document["axes"] = draw(st.sampled_from(["opengl", "opencv"]))
    if draw(st.booleans()):
        document["up"] = draw(st.sampled_from([[0, 1, 0], [0.0, 0.0, 1.0], [0, 0, -1]]))
    return document


# --- generic key sets for the curve, timing and orientation tests ------------------------------
# Smooth curves need keys far from the degenerate cases: steps that really turn and move, and
# times that are really non-uniform (each leg 15% to max_ratio times longer or shorter than the
# one before), so that a Catmull-Rom key has a real acceleration jump and no control leg reaches
# half a turn.


@st.composite
def generic_key_sets(draw, min_size: int = 3, max_size: int = 6, min_step_angle: float = 0.3, max_step_angle: float = 2.5,
                     min_move: float = 0.5, max_move: float = 5.0, max_ratio: float = 2.0, start: float | None = None):
    """``(poses (K, 4, 4), times (K,))``: neighbouring keys turn by ``min_step_angle ..
    max_step_angle`` rad about a random axis and move ``min_move .. max_move``, no two steps
    alike; consecutive legs differ in duration by a factor ``1.15 .. max_ratio``."""
    k = draw(st.integers(min_size, max_size))
    first = pose_matrix(draw(rotations(PI)), draw(st.builds(lambda axis, n: axis * n, unit_vectors(), st.floats(0.0, 10.0))))
    out = [first]
    for i in range(k - 1):
        # each step's axis and offset are turned by a different amount, so no draw (not even
        # the shrunk one, all steps alike) puts the keys on one screw
        spin = rotation_from_rotvec(np.array([0.7, 1.1, -0.4]) * i)
        turn = rotation_from_rotvec(spin @ draw(unit_vectors()) * draw(st.floats(min_step_angle, max_step_angle)))
        move = spin.T @ draw(unit_vectors()) * draw(st.floats(min_move, max_move))
        nxt = out[-1] @ pose_matrix(turn, move)
        nxt[3] = [0.0, 0.0, 0.0, 1.0]
        out.append(nxt)
    legs = [draw(st.floats(0.5, 2.0))]
    for _ in range(k - 2):
        ratio = draw(st.floats(1.15, max_ratio)) ** draw(st.sampled_from([-1.0, 1.0]))
        legs.append(legs[-1] * ratio)
    t0 = draw(st.floats(-5.0, 5.0)) if start is None else start
    return np.stack(out), t0 + np.concatenate([[0.0], np.cumsum(legs)])


@st.composite
def loop_key_sets(draw, min_size: int = 4, max_size: int = 6, wobble: float = 0.4, move: float = 1.0, radius: float = 5.0):
    """Poses ``(K, 4, 4)`` around an orbit: key ``k`` at ``2 pi k / K`` about the world's y axis on a
    circle of ``radius``, aimed at its centre, then moved in its own frame by a random turn of up
    to ``wobble`` rad and a random offset of up to ``move`` (on top of a small fixed wobble that differs
    from key to key). Every step, the closing one included,
    stays well inside half a turn."""
    k = draw(st.integers(min_size, max_size))
    out = []
    for i in range(k):
        a = 2.0 * PI * i / k
        orbit = pose_matrix(rotation_from_rotvec([0.0, a, 0.0]), [radius * np.sin(a), 0.0, radius * np.cos(a)])
        # a fixed, different wobble per key (so that not even the shrunk draw is a perfect orbit,
        # which lies on one screw), plus the drawn one
        fixed_turn = 0.15 * np.array([np.sin(1.3 * i + 0.4), np.cos(2.1 * i), np.sin(0.7 * i + 1.0)])
        fixed_move = 0.3 * np.array([np.cos(1.7 * i), np.sin(0.9 * i + 0.5), np.cos(2.3 * i + 0.2)])
        wobbled = pose_matrix(rotation_from_rotvec(fixed_turn + draw(unit_vectors()) * draw(st.floats(0.0, wobble))),
                              fixed_move + draw(unit_vectors()) * draw(st.floats(0.0, move)))
        pose = orbit @ wobbled
        pose[3] = [0.0, 0.0, 0.0, 1.0]
        out.append(pose)
    return np.stack(out)


def quiet(function, *args, **kwargs):
    """Call with CamlieWarnings silenced (linear's non-rigidity note; c2's iteration note)."""
    import warnings

    from camlie.errors import CamlieWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamlieWarning)
        return function(*args, **kwargs)


# A small keyframe file for the CLI tests of curves and timing: four keys aimed at moving targets.
KEYS_YAML = """
keyframes:
  - {time: 0.0, position: [5, 1.5, 0], look_at: [0, 0, 0]}
  - {time: 1.5, position: [0, 1.0, -5], look_at: [0, 0.5, 0]}
  - {time: 2.5, position: [-4, 2.0, 0], look_at: [0, 0, 1]}
  - {time: 4.0, position: [0, 1.5, 6], look_at: [1, 0, 0]}
"""


def near_half_turn_keys():
    """Five keys at uneven times; the middle segment turns 179.9 degrees (inside the 180-degree
    limit, outside the near-180 warning band)."""
    steps = [(rot([1.0, 2.0, -0.5], 1.0), [1.0, 0.5, -2.0]),
             (rot([0.2, 1.0, 0.3], np.radians(179.9)), [2.0, -1.0, 0.5]),
             (rot([-1.0, 0.3, 0.4], 0.8), [0.5, 2.0, 1.0]),
             (rot([0.3, -0.4, 1.0], 1.2), [-1.5, 0.5, 2.0])]
    poses = [pose_matrix(rot([0.3, -0.2, 0.9], 0.5), [1.0, 2.0, 3.0])]
    for turn, move in steps:
        poses.append(poses[-1] @ pose_matrix(turn, move))
    return np.stack(poses), np.array([0.0, 1.0, 2.3, 3.1, 4.5])
