"""The keyframe file format (YAML or JSON), as pydantic models.

The models are the format's one definition: ``camlie schema`` prints their JSON Schema
(``KeyframeFile.model_json_schema()``), and every message about a malformed file comes from them.
(:mod:`camlie.keyfile.plain` reads plainly valid files without building them, for start-up time, and
defers everything else to them.) They check structure: known fields, shapes, finite numbers, at
most one orientation per key. The numeric checks that need the whole matrix (orthonormality,
bottom row, a look-at target on the camera) run vectorised over all keys in :mod:`camlie.keyframes`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Literal, TypeAlias

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema, model_validator

from camlie.choices import EASE_CURVES, LENS_FIELDS
from camlie.errors import shown_names, shown_value
from camlie.keyfile.plain import EULER_ORDER, FOCUS_FIELDS, ORIENTATIONS, euler_problem
from camlie.sources import finite


def _number(value: Any, where: str) -> float:
    if isinstance(value, str):
        raise ValueError(f"{where} is {value!r}, text in quotes, not a number; write numbers without quotes")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where} is {shown_value(value)}, not a number")
    number = finite(value)
    if number is None:
        raise ValueError(f"{where} is {shown_value(value)}" + ("" if isinstance(value, int) else ", not a finite number"))
    return number


def _matrix_parser(n: int) -> Callable[[Any], tuple[float, ...]]:
    """Parse an ``n x n`` matrix given as ``n`` rows of ``n`` numbers or ``n*n`` numbers row-major."""
    shape = f"a {n}x{n} matrix: {n} rows of {n} numbers, or {n * n} numbers in row-major order"

    def parse(value: Any) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"must be {shape}, not {type(value).__name__}")
        if len(value) == n and all(isinstance(row, (list, tuple)) for row in value):
            for i, row in enumerate(value):
                if len(row) != n:
                    raise ValueError(f"row {i} has {len(row)} numbers; expected {shape}")
            flat = [x for row in value for x in row]
        elif any(isinstance(x, (list, tuple)) for x in value):
            raise ValueError(f"has {len(value)} rows; expected {shape}")
        elif len(value) == n * n:
            flat = list(value)
        else:
            raise ValueError(f"has {len(value)} numbers; expected {shape}")
        return tuple(_number(x, f"entry ({i // n}, {i % n})") for i, x in enumerate(flat))

    return parse


def _matrix_schema(n: int) -> dict[str, Any]:
    """JSON Schema of what :func:`_matrix_parser` accepts: ``n`` rows of ``n`` numbers, or ``n*n`` numbers."""
    rows = {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}
    return {
        "anyOf": [
            {"type": "array", "items": rows, "minItems": n, "maxItems": n},
            {"type": "array", "items": {"type": "number"}, "minItems": n * n, "maxItems": n * n},
        ]
    }


def _vector_parser(n: int) -> Callable[[Any], tuple[float, ...]]:
    """Parse a vector of exactly ``n`` finite numbers."""

    def parse(value: Any) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            got = f"{len(value)} numbers" if isinstance(value, (list, tuple)) else type(value).__name__
            raise ValueError(f"must be {n} numbers, not {got}")
        return tuple(_number(x, f"entry {i}") for i, x in enumerate(value))

    return parse


def _vector_schema(n: int) -> dict[str, Any]:
    """JSON Schema of what :func:`_vector_parser` accepts."""
    return {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}


def _scalar(value: Any) -> float:
    return _number(value, "value")


Number: TypeAlias = Annotated[float, BeforeValidator(_scalar), WithJsonSchema({"type": "number"})]
"""A finite JSON number (strings and booleans are not numbers)."""
Matrix4: TypeAlias = Annotated[tuple[float, ...], BeforeValidator(_matrix_parser(4)), WithJsonSchema(_matrix_schema(4))]
"""A 4x4 matrix, row-major as 16 floats."""
Matrix3: TypeAlias = Annotated[tuple[float, ...], BeforeValidator(_matrix_parser(3)), WithJsonSchema(_matrix_schema(3))]
"""A 3x3 matrix, row-major as 9 floats."""
Vector3: TypeAlias = Annotated[tuple[float, ...], BeforeValidator(_vector_parser(3)), WithJsonSchema(_vector_schema(3))]
"""Three finite numbers."""
def _ease(value: Any) -> float | str:
    if isinstance(value, str) and value in EASE_CURVES:
        return value
    if isinstance(value, str):
        raise ValueError(f"is {value!r}; give a fraction of the leg from 0 to 1, or a named curve: {shown_names(EASE_CURVES, 'or')}")
    number = _number(value, "value")
    if not 0.0 <= number <= 1.0:
        raise ValueError(f"is {number:g}; an ease is the fraction of the leg over which the camera slows to rest or starts "
                         f"from it, 0 to 1 (or a named curve: {shown_names(EASE_CURVES, 'or')})")
    return number


EaseValue: TypeAlias = Annotated[float | str, BeforeValidator(_ease), WithJsonSchema(
    {"anyOf": [{"type": "number", "minimum": 0, "maximum": 1}, {"enum": list(EASE_CURVES)}]})]
"""A key's ease: a fraction of the leg (0 to 1), or a named curve over half of it."""
Vector2: TypeAlias = Annotated[tuple[float, ...], BeforeValidator(_vector_parser(2)), WithJsonSchema(_vector_schema(2))]
"""Two finite numbers."""

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, strict=False)


class Quaternion(BaseModel):
    """A rotation quaternion by named components, so that no one has to guess wxyz or xyzw order."""

    model_config = _STRICT
    x: Number
    y: Number
    z: Number
    w: Number


class Euler(BaseModel):
    """Euler angles with scipy's meaning: lower-case ``order`` is extrinsic, upper-case intrinsic."""

    model_config = _STRICT
    angles: list[Number] = Field(min_length=1, max_length=3, description="One angle per axis of `order`.")
    order: str = Field(
        pattern=EULER_ORDER,
        description="Axes in application order, e.g. 'xyz' (extrinsic) or 'ZYX' (intrinsic).",
    )
    degrees: bool = Field(True, description="Angles in degrees (default) or radians.")

    @model_validator(mode="after")
    def _check(self) -> "Euler":
        problem = euler_problem(self.order, len(self.angles))
        if problem is not None:
            raise ValueError(problem)
        return self


class Keyframe(BaseModel):
    """One camera key: ``extrinsic``, ``pose``, or ``position`` with at most one orientation (a
    position alone suits ``--orient path``, which aims the camera along its motion)."""

    model_config = _STRICT
    time: Number | None = Field(None, description="Seconds; every key has one, strictly increasing, or none has.")
    extrinsic: Matrix4 | None = Field(None, description="World-to-camera 4x4 matrix (the paper's extrinsic).")
    pose: Matrix4 | None = Field(None, description="Camera-to-world 4x4 matrix.")
    position: Vector3 | None = Field(None, description="Camera centre in world coordinates.")
    quaternion: Quaternion | None = Field(None, description="Camera-to-world rotation (normalised if not unit).")
    euler: Euler | None = Field(None, description="Camera-to-world rotation as Euler angles.")
    rotvec: Vector3 | None = Field(None, description="Camera-to-world rotation vector, axis * angle in radians.")
    rotation: Matrix3 | None = Field(None, description="Camera-to-world 3x3 rotation matrix.")
    look_at: Vector3 | None = Field(None, description="World point the camera aims at.")
    up: Vector3 | None = Field(None, description="World up for this key's look_at (default: the file's up).")
    fov: Number | None = Field(None, gt=0, lt=180, description="Vertical field of view, degrees. At most one of fov, "
                               "focal_length, hfov per key, the same one on every key (or none).")
    focal_length: Number | None = Field(None, gt=0, description="Focal length in millimetres, on the file's `sensor` "
                                        "(sensor fit AUTO: the larger image dimension spans the sensor's width).")
    hfov: Number | None = Field(None, gt=0, lt=180, description="Horizontal field of view, degrees (for the render aspect).")
    focus_distance: Number | None = Field(None, gt=0, description="Focus distance in metres, from the camera centre along "
                                          "its viewing axis. On every key or none; or focus_target instead.")
    focus_target: Vector3 | None = Field(None, description="World point kept in focus: the focus distance is its depth "
                                         "along the viewing axis, frame by frame. On every key or none.")
    fstop: Number | None = Field(None, gt=0, description="Aperture as an f-number (2.8 for f/2.8). On every key or none.")
    roll: Number | None = Field(None, description="Degrees about the viewing direction on top of the orientation (0: as "
                                "the orientation is, level for look_at keys and the target and path orientations; positive lowers the "
                                "camera's right side). On every key or none.")
    dolly_zoom: Vector3 | None = Field(None, description="World point of a dolly zoom's subject. Consecutive keys with "
                                       "the same point make one dolly zoom: the lens, given on its first key only, then keeps "
                                       "the subject's image size (tan(fov / 2) inversely proportional to its depth along the "
                                       "viewing axis; the focal length proportional to it).")
    hold: Number | None = Field(None, ge=0, description="Seconds the camera rests at this key.")
    steady: bool | None = Field(None, description="A shake leaves the camera still here: the shake is 0 at "
                                "this key (with its first two derivatives), back in full a cycle away.")
    ease_in: EaseValue | None = Field(None, description="Ease into this key: the camera slows to rest here over this "
                                      "fraction of the leg arriving (0 to 1), or over half of it along a named curve "
                                      "(linear, smooth, smoother). The key is still passed at its time.")
    ease_out: EaseValue | None = Field(None, description="Ease out of this key: the camera starts from rest here, "
                                       "over this fraction of the leg leaving (0 to 1), or a named curve over half of it.")
    ease_curve: Literal["linear", "smooth", "smoother"] | None = Field(
        None, description="The shape of this key's eases, the speed's ramp to and from rest: smooth (the default) and "
        "smoother keep the path C2 through the key; linear is a constant acceleration (C1).")
    interpolation: Literal["smooth", "linear", "step", "hold"] | None = Field(
        None, description="The leg leaving this key: smooth (the path's curve, the default), linear (the method's "
        "geodesic between the two keys: corners at both), step or hold (the camera stays at this key, then cuts to "
        "the next at its time).")
    overshoot: Literal["allow", "none"] | None = Field(
        None, description="none: this key's tangents keep its legs within their keys' hull (catmull-rom), as the "
        "path option overshoot none does at every key.")

    @model_validator(mode="after")
    def _one_orientation(self) -> "Keyframe":
        given = [name for name in ORIENTATIONS if getattr(self, name) is not None]
        matrices = [name for name in ("extrinsic", "pose") if getattr(self, name) is not None]
        if len(matrices) == 2:
            raise ValueError("has both 'extrinsic' and 'pose'; give one of them")
        if matrices:
            extra = given + (["position"] if self.position is not None else [])
            if extra:
                raise ValueError(f"has '{matrices[0]}' and also {shown_names(extra)}; a 4x4 matrix already holds the whole pose")
        elif self.position is None:
            raise ValueError("has no pose: give 'extrinsic', 'pose', or 'position' with one of " + shown_names(ORIENTATIONS, "or"))
        elif len(given) > 1:
            raise ValueError(f"has two orientations, {shown_names(given)}; keep exactly one")
        for group in (LENS_FIELDS, FOCUS_FIELDS):
            both = [name for name in group if getattr(self, name) is not None]
            if len(both) > 1:
                raise ValueError(f"has {shown_names(both)}; give at most one of {shown_names(group, 'or')}")
        curves = {value for value in (self.ease_in, self.ease_out, self.ease_curve) if isinstance(value, str)}
        if len(curves) > 1:
            raise ValueError(f"eases with {shown_names(sorted(curves))}; a key's eases have one curve")
        if self.up is not None and self.look_at is None:
            raise ValueError("has 'up', which only goes with 'look_at' (the file's 'up' is the world up)")
        return self


class KeyframeFile(BaseModel):
    """A camlie keyframe file: camera keys that ``camlie interp`` turns into a dense path."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, title="camlie keyframe file", populate_by_name=True)
    schema_: str | None = Field(None, alias="$schema", description="Optional URL of this JSON Schema, for editors.")
    axes: Literal["opengl", "opencv"] = Field(
        "opengl",
        description="Camera axes of every orientation in this file: opengl (x right, y up, looks down -z) "
        "or opencv (x right, y down, looks down +z).",
    )
    up: Vector3 = Field((0.0, 1.0, 0.0), description="World up vector, used by look_at and the 180-degree rule.")
    sensor: Vector2 | None = Field(None, description="The camera's sensor [width, height] in millimetres, for "
                                   "focal_length (default [36, 24]); sensor fit AUTO, as Blender's: the larger image "
                                   "dimension spans the sensor's width.")
    keyframes: list[Keyframe] = Field(min_length=2, description="At least two keys.")

    @model_validator(mode="after")
    def _positive_sensor(self) -> "KeyframeFile":
        if self.sensor is not None and min(self.sensor) <= 0:
            raise ValueError(f"'sensor' is {list(self.sensor)}; give [width, height], two positive numbers of millimetres")
        return self
