"""The ``camlie`` command line: a thin layer over the library.

Data goes to standard output or the ``-o`` file; messages, warnings and progress go to standard
error. Exit codes: 0 success, 2 bad input or usage, 1 an internal error (``--debug`` shows the
traceback). Modules are imported when a command needs them, to keep start-up fast in pipelines.
"""

# No ``from __future__ import annotations`` here: typer reads each command's annotations four times
# when it builds the command (eval of every string each time); as objects they are made once.
import copy
import functools
import gc
import os
import sys
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Annotated, Any, Literal, Optional

import typer
from typer._click.types import FloatRange  # typer's own click (camlie needs typer < 0.29)

from camlie import formats
from camlie._version import __version__
from camlie.choices import Axes, CurveName, Ease, Ends, Extrapolate, MethodName, Orient, PathKind, Speed, Timing, WorldUp
from camlie.choices import Loss, Overshoot, SmoothMethod
from camlie.errors import FULL_DISK

# Pydantic scans every installed package's entry points for plugins on first use (~15 ms of
# importlib.metadata); the CLI validates only camlie's own schema, so it skips that scan.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")


# The closed choices are the library's own Literals (camlie.choices, a leaf that imports nothing).
if TYPE_CHECKING:  # the choices are the registry's, known only when it is read
    Format = str
    Source = str
    GenerateFormat = str
else:
    Format = Literal[formats.WRITERS]
    Source = Literal[formats.READERS]
    GenerateFormat = Literal[("keys", *formats.WRITERS)]  # camlie generate writes keyframes too


def _writers(**having: bool) -> str:
    """The writers whose records have each of ``having``'s values (``intrinsics=True``), comma-separated."""
    return ", ".join(f for f in formats.WRITERS if all(bool(getattr(formats.get(f), k)) == v for k, v in having.items()))


MAX_FRAMES = 20_000_000
"""camlie.timing.MAX_FRAMES, the most frames camlie makes at once (tests/test_cli.py checks that they agree)."""

DEFAULT_FOV = 50.0
"""camlie.export.intrinsics.DEFAULT_FOV, the vertical fov (degrees) of keys without one, for --help."""

class _Commands(typer.core.TyperGroup):
    """camlie's command group, whose own help (``camlie --help``: the global options and the
    commands, each with its whole summary) is plain text as click writes it. typer's panels would
    first import rich, markdown-it and pygments, which made that help slower than a whole
    ``camlie interp``; each command's ``--help`` keeps them (its options in groups)."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        super(typer.core.TyperGroup, self).format_help(ctx, formatter)  # click's, not typer's rich one

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        if not args and self.no_args_is_help and not ctx.resilient_parsing:
            typer.echo(ctx.get_help())  # typer's rich help prints itself, so its error says nothing more
        return super().parse_args(ctx, args)

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        rows = [(name, " ".join(command.help.split("\n\n")[0].split()).replace("\\[", "["))
                for name, command in self.commands.items() if command.help and not command.hidden]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


app = typer.Typer(
    name="camlie",
    cls=_Commands,
    help="Turn camera keyframes into dense, smooth camera paths, interpolated in the Lie group SE(3).",
    epilog="Example: camlie interp examples/orbit.yaml --loop -n 400 -o orbit.glb",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_state: dict[str, bool] = {"debug": bool(os.environ.get("CAMLIE_DEBUG"))}


def _console() -> Any:
    from rich.console import Console

    return Console(stderr=True, highlight=False, soft_wrap=True)


def _say(kind: str, message: str) -> None:
    from rich.markup import escape

    style = {"error": "bold red", "warning": "yellow", "note": "dim"}[kind]
    _console().print(f"[{style}]{kind}:[/{style}] {escape(message)}")


FLAGS = {
    "frames": "-n", "format": "-f", "target": "-o", "axes": "--out-axes",
    "load.format": "--from", "load.axes": "--in-axes", "order=file": "--file-order",
    "dataparser": "--dataparser-transforms", "rate": "--in-fps",
    "shake.degrees": "--shake", "shake.metres": "--shake", "shake.hz": "--shake-hz", "shake.seed": "--shake-seed",
}
"""The library's parameter names (``function.name`` where a name's flag depends on the function)
whose flags are not ``--`` + the name with ``-`` for ``_`` (``length_scale`` is ``--length-scale``):
how the library's messages name options while a command runs (:func:`camlie.errors.option`)."""


class Terminated(BaseException):
    """SIGTERM (a timeout, a CI cancel, ``kill``), raised like KeyboardInterrupt so that what is
    being written is removed on the way out."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated()


def _collecting() -> None:
    """Start the cyclic garbage collector again for the command's own work, with everything made
    so far (the modules, typer's command) frozen out of it: else it walks those objects again and
    again while the command imports numpy and camlie's modules (about a tenth of a short run).
    :func:`main` stops it first; a command called otherwise (``app()``, tests) finds it as it was."""
    if _state.pop("collect", False):
        gc.freeze()
        gc.enable()


@contextmanager
def _reporting(output: str | None = None) -> Iterator[None]:
    """Show CamlieWarnings on stderr as they happen; turn errors into exit codes (``output``, the
    command's ``-o`` file, names what a full disk stopped); messages name options by their flags."""
    _collecting()
    import signal
    import threading

    from camlie.errors import CamlieNotice, CamlieWarning, InputError, spelled_as_flags

    shown: set[str] = set()

    def show(message: Any, category: type, *args: Any, **kwargs: Any) -> None:
        if str(message) not in shown:  # once: compare and plot build several paths through the same keys
            shown.add(str(message))
            _say("note" if issubclass(category, CamlieNotice) else "warning", str(message))

    with warnings.catch_warnings(), spelled_as_flags(FLAGS):
        warnings.simplefilter("always", CamlieWarning)
        warnings.showwarning = show
        main = threading.current_thread() is threading.main_thread()  # only it may set handlers
        previous = signal.signal(signal.SIGTERM, _terminate) if main else None
        try:
            yield
            sys.stdout.flush()  # a full disk or a closed pipe shows here, not at exit
        except InputError as error:
            _say("error", str(error))
            raise typer.Exit(2) from None
        except (typer.Exit, typer.Abort):
            raise
        except BrokenPipeError:  # the reader of standard output went away (| head): stop quietly
            _silence_stdout()
            raise typer.Exit(141) from None
        except KeyboardInterrupt:
            _say("error", "interrupted")
            raise typer.Exit(130) from None
        except Terminated:
            _say("error", "terminated")
            raise typer.Exit(143) from None
        except OSError as error:
            if error.errno not in FULL_DISK:
                raise _internal(error) from None
            _full(error, error.filename or (output if output not in (None, "-") else None))
            raise typer.Exit(1) from None
        except MemoryError:
            _say("error", "out of memory; ask for fewer frames (-n) or a lower --fps")
            raise typer.Exit(1) from None
        except Exception as error:  # an internal error: short message, traceback with --debug
            raise _internal(error) from None
        finally:
            if main:
                signal.signal(signal.SIGTERM, previous)


def _internal(error: Exception) -> typer.Exit:
    """Report an internal error (exit 1), or re-raise it with ``--debug``."""
    if _state["debug"]:
        raise error
    _say("error", f"internal error: {type(error).__name__}: {error} (run 'camlie --debug ...' for the traceback)")
    return typer.Exit(1)


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so that what is left in its buffer does not fail again
    at exit (where it is a real file descriptor)."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _reported(command: Callable[..., None]) -> Callable[..., None]:
    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        with _reporting(kwargs.get("output")):
            command(*args, **kwargs)

    return wrapper


def _full(error: OSError, to_file: str | None) -> None:
    """Say that ``error`` (one of :data:`camlie.errors.FULL_DISK`) stopped writing ``to_file``, or standard output."""
    if not to_file:
        _silence_stdout()
    _say("error", f"{(error.strerror or str(error)).lower()} writing " + (f"{to_file}; it was not written" if to_file else "standard output"))


def _version(value: bool) -> None:
    if value:
        try:
            typer.echo(f"camlie {__version__}")
            sys.stdout.flush()
        except BrokenPipeError:
            _silence_stdout()
            raise typer.Exit(141) from None
        except OSError as error:
            if error.errno not in FULL_DISK:
                raise
            _full(error, None)
            raise typer.Exit(1) from None
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", "-V", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
    debug: Annotated[bool, typer.Option("--debug", help="Show the traceback of an internal error.")] = False,
) -> None:
    """Turn camera keyframes into dense, smooth camera paths, interpolated in the Lie group SE(3)."""
    _state["debug"] = _state["debug"] or debug


KeysArg = Annotated[str, typer.Argument(metavar="KEYS",
    help="Keyframes: a camlie keyframe file (YAML or JSON), a trajectory (TUM, KITTI, EuRoC CSV, COLMAP images.txt, NeRF "
         "transforms.json, nerfstudio camera_path.json, camlie CSV/JSON), a glTF/GLB camera animation, or '-' for "
         "standard input.")]
IN = "Input"
FromOpt = Annotated[Optional[Source], typer.Option("--from", rich_help_panel=IN,
    help="Format of KEYS. \\[default: from the file name, else the content]")]
EveryOpt = Annotated[Optional[int], typer.Option("--every", min=1, rich_help_panel=IN,
    help="Use every K-th pose as a key (the last is always kept): a dense trajectory is far too many keys.")]
SelectOpt = Annotated[Optional[str], typer.Option("--select", metavar="START:STOP", rich_help_panel=IN,
    help="Use the poses START to STOP, before --every: by index (100:500, numbered from 0) or by time in seconds from the "
         "first pose's (10s:20s, 10.5s:, :20s); STOP excluded, negative from the end (-200:, -5s:).")]
InAxesOpt = Annotated[Optional[Axes], typer.Option("--in-axes", rich_help_panel=IN,
    help="Camera axes of the input when its format does not say (TUM, EuRoC, camlie CSV); overrides the axes "
         "line of a TUM or CSV file camlie wrote. \\[default: that line, else opencv for TUM and EuRoC, opengl for CSV]")]
RepairOpt = Annotated[
    bool, typer.Option("--repair", rich_help_panel=IN, help="Project rotations that are off orthonormal onto the nearest rotation (SVD), with a warning.")
]
MaxBytesOpt = Annotated[
    Optional[int], typer.Option("--max-bytes", min=1, rich_help_panel=IN, help="Refuse input files larger than this many bytes. \\[default: 64 MiB]")
]
DataparserOpt = Annotated[Optional[str], typer.Option("--dataparser-transforms", metavar="FILE", rich_help_panel=IN,
    help="Move the poses into the world nerfstudio trained and renders in: apply its dataparser_transforms.json "
         "(transform, then scale) to them.")]
DataparserInverseOpt = Annotated[bool, typer.Option("--dataparser-inverse", rich_help_panel=IN,
    help="With --dataparser-transforms, go back instead: from nerfstudio's render world to the dataset's.")]
FileOrderOpt = Annotated[bool, typer.Option("--file-order", rich_help_panel=IN,
    help="Keep a transforms.json's frames in file order. \\[default: sorted by file_path, as nerfstudio does]")]
CameraOpt = Annotated[Optional[str], typer.Option("--camera", metavar="NAME", rich_help_panel=IN,
    help="The camera to read of a glTF/GLB or USD file that holds several: a glTF node's name or its camera's; a USD "
         "camera prim's path or name. \\[default: glTF's first animated camera, USD's default prim or first camera, with a note]")]
SHAPE, TIME, OUT = "Shape of the path", "Timing", "Output"
POSITIVE = FloatRange(min=0.0, min_open=True)
"""A float above 0 (its help reads ``x>0``)."""

# The options that shape and time a path, the same in every command that makes paths (interp,
# compare, plot); _path_keywords turns them into interpolate()'s keywords.
DurationOpt = Annotated[Optional[float], typer.Option("--duration", click_type=POSITIVE, rich_help_panel=TIME,
    help="Spread keys without times evenly over this many seconds (holds included).")]
TimingOpt = Annotated[Timing, typer.Option("--timing", rich_help_panel=TIME,
    help="Leg durations: the keys' times (given), equal (uniform), or in proportion to the distance between keys "
         "(chord) or its square root (centripetal), over the same span.")]
LengthScaleOpt = Annotated[Optional[float], typer.Option("--length-scale", click_type=POSITIVE, rich_help_panel=TIME,
    help="Metres per radian that weigh turning against moving in distances (chord timing, constant speed, the "
         "measures of compare). \\[default: median key distance / median key turn]")]
SpeedOpt = Annotated[Speed, typer.Option("--speed", rich_help_panel=TIME,
    help="constant: re-time the path so the camera moves at constant speed (turning and moving, through "
         "--length-scale); natural: as the curve goes.")]
EaseOpt = Annotated[Ease, typer.Option("--ease", rich_help_panel=TIME,
    help="Start and stop gently over the whole path: smooth (C1) or smoother (C2).")]
TensionOpt = Annotated[float, typer.Option("--tension", rich_help_panel=SHAPE, help="Kochanek-Bartels tension (catmull-rom).")]
ContinuityOpt = Annotated[float, typer.Option("--continuity", rich_help_panel=SHAPE,
    help="Kochanek-Bartels continuity (catmull-rom; not 0 makes corners on purpose).")]
BiasOpt = Annotated[float, typer.Option("--bias", rich_help_panel=SHAPE, help="Kochanek-Bartels bias (catmull-rom).")]
EndsOpt = Annotated[Ends, typer.Option("--ends", rich_help_panel=SHAPE,
    help="c2's end conditions: natural (no acceleration) or chord (the first and last chord's rates).")]
LoopOpt = Annotated[Optional[bool], typer.Option("--loop/--no-loop", rich_help_panel=SHAPE,
    help="Close the path smoothly back to the first key (the last frame is the first key again), or not. "
         "\\[default: as the keys' file says (a nerfstudio is_cycle path loops), else not]")]
LoopSecondsOpt = Annotated[Optional[float], typer.Option("--loop-seconds", click_type=POSITIVE, rich_help_panel=SHAPE,
    help="Duration of the closing leg. \\[default: the mean of the other legs]")]
OrientOpt = Annotated[Orient, typer.Option("--orient", rich_help_panel=SHAPE,
    help="keys: the keys' orientations, interpolated; target: aim at the keys' look_at targets all along; "
         "path: look along the motion.")]
MethodOpt = Annotated[MethodName, typer.Option("-m", "--method", rich_help_panel=SHAPE,
    help="lie: screw motions in SE(3) (the paper's); quaternion: slerp + lerp; linear: matrix lerp (not rigid).")]
OvershootOpt = Annotated[Overshoot, typer.Option("--overshoot", rich_help_panel=SHAPE,
    help="none: catmull-rom's tangents limited so that each leg stays in its keys' hull (flat at a key that is an "
         "extremum; the centre between the neighbouring keys per coordinate with -m quaternion, the rotation never "
         "further from either key than they are apart); the path stays C1, as catmull-rom is. allow: as the curve goes.")]
SHAKE = "Shake"
ShakeOpt = Annotated[Optional[str], typer.Option("--shake", metavar="DEG[,M]", rich_help_panel=SHAKE,
    help="Hand-held shake on top of the path: at most DEG degrees of rotation and M metres of displacement "
         "(default 0) in the camera's own axes, smooth (C2), 0 at keys marked 'steady: true'.")]
ShakeHzOpt = Annotated[float, typer.Option("--shake-hz", metavar="HZ", click_type=POSITIVE, rich_help_panel=SHAKE,
    help="How often the shake wanders, cycles a second.")]
ShakeSeedOpt = Annotated[int, typer.Option("--shake-seed", metavar="N", min=0, rich_help_panel=SHAKE,
    help="The shake's seed: the same seed, the same shake.")]
CurveOpt = Annotated[CurveName, typer.Option("-c", "--curve", rich_help_panel=SHAPE,
    help="catmull-rom: C1 through every key, local; c2: C2, global; piecewise: the paper's key-to-key chaining (kinks).")]
RESAMPLE = "Resampling"
# The options that resample a path at given times (interp's; any command that evaluates a fitted path
# at times can take them): camlie.resample.requested_times turns them into the times, checked.
AtTimesOpt = Annotated[Optional[str], typer.Option("--at-times", metavar="TIMES", rich_help_panel=RESAMPLE,
    help="Frames at exactly these times, instead of -n or --fps: a comma list of seconds (0.5,1.0,2.5), a file of one "
         "number a line ('#' comments), or a trajectory whose timestamps to take (TUM, EuRoC, CSV, ...). Seconds on the "
         "input's own clock (plus --time-offset), not from its start.")]
TimeOffsetOpt = Annotated[float, typer.Option("--time-offset", metavar="SECONDS", rich_help_panel=RESAMPLE,
    help="Shift the input's clock: output time = input time + SECONDS (negative: earlier). --at-times are output times: "
         "the input is sampled at each one minus SECONDS.")]
ExtrapolateOpt = Annotated[Extrapolate, typer.Option("--extrapolate", rich_help_panel=RESAMPLE,
    help="--at-times outside the input's time range: refuse them (exit 2, naming the first), or hold the camera at the "
         "nearest end's pose. Nothing is extrapolated.")]
PATH_OPTIONS = ("duration", "timing", "length_scale", "speed", "ease", "tension", "continuity", "bias", "ends", "loop",
                "loop_seconds", "orient")
"""The path options, by their parameter name in the commands and in interpolate()."""

# The frame and output options of the commands that write paths (interp, generate).
FramesOpt = Annotated[Optional[int], typer.Option("-n", "--frames", min=2, max=MAX_FRAMES, rich_help_panel=TIME,
    help="Frames in total, from the path's start to its end (both exactly).")]
FpsOpt = Annotated[Optional[float], typer.Option("--fps", click_type=POSITIVE, rich_help_panel=TIME,
    help="Frames per second from the start, instead of -n. \\[default: 30 when -n is not given]")]
OpenSeamOpt = Annotated[bool, typer.Option("--open-seam", rich_help_panel=SHAPE,
    help="With --loop, leave out the repeated last frame (for players that loop).")]
OutputOpt = Annotated[Optional[str], typer.Option("-o", "--output", rich_help_panel=OUT,
    help="Output file; '-' or none for standard output.")]
OutAxesOpt = Annotated[Optional[Axes], typer.Option("--out-axes", rich_help_panel=OUT,
    help=f"Camera axes of the output poses ({_writers(fixed_axes=False)}); {_writers(fixed_axes=False, records_axes=True)} "
         "record them. "
         "\\[default: opencv for tum, the optical frame as TUM RGB-D defines it; the input's for csv, json, npy]")]
SizeOpt = Annotated[Optional[str], typer.Option("--size", metavar="WxH", rich_help_panel=OUT,
    help=f"Render size in pixels, for formats with intrinsics ({_writers(intrinsics=True)}); its aspect also turns "
         "keys' focal_length or hfov into the vertical fov (sensor fit AUTO). "
         "\\[default: the input's image size (COLMAP cameras, transforms.json, camera_path.json), else 1920x1080]")]
WorldUpOpt = Annotated[WorldUp, typer.Option("--world-up", rich_help_panel=OUT,
    help=f"The world's up axis ({_writers(up_axis=True)}): for glTF, z turns a Z-up world (Blender, nerfstudio) to "
         "glTF's Y-up; USD stages say it as their upAxis.")]
SceneOpt = Annotated[Optional[str], typer.Option("--scene", metavar="SCENE.glb", rich_help_panel=OUT,
    help="glTF: add the animated camera to this existing glTF/GLB scene.")]
ForceOpt = Annotated[bool, typer.Option("--force", rich_help_panel=OUT,
    help="Replace the side files written beside -o ("
         + "; ".join(f"{f.name}: {', '.join(f.side_files)}" for f in formats.RECORDS if f.side_files) + ") "
         "even where they exist and camlie did not write them.")]


def _path_keywords(values: dict[str, Any], curves: Sequence[str], measured: bool = False) -> dict[str, Any]:
    """interpolate()'s keywords from a command's path options (``values``: its ``locals()``), with
    a warning for each option that none of the ``curves`` uses (``measured``: the command
    measures in the length scale, so it always applies)."""
    options = {name: values[name] for name in PATH_OPTIONS}
    ignored = [
        options["loop_seconds"] is not None and options["loop"] is False and "--loop-seconds shapes a --loop",
        (options["tension"] or options["continuity"] or options["bias"]) and "catmull-rom" not in curves
        and "--tension, --continuity and --bias shape --curve catmull-rom",
        options["ends"] != "natural" and "c2" not in curves and "--ends shapes --curve c2",
        options["length_scale"] is not None and not measured and options["timing"] not in ("chord", "centripetal")
        and options["speed"] != "constant"
        and "--length-scale weighs distances for --timing chord or centripetal and --speed constant",
    ]
    for reason in filter(None, ignored):
        _say("warning", f"{reason}; ignored here")
    return options


@app.command(
    epilog=(
        "Examples:\n\n"
        "  camlie interp examples/orbit.yaml --loop -n 400 -o orbit.glb\n\n"
        "  camlie interp examples/orbit.yaml --loop --speed constant --fps 60 -o orbit.csv\n\n"
        "  camlie interp keys.json -m quaternion -c c2 -f tum > path.tum\n\n"
        "  cat keys.yaml | camlie interp - -n 100 --out-axes opencv -o path.json\n\n"
        "  camlie interp groundtruth.txt --at-times images.txt -o groundtruth_at_images.tum"
    )
)
@_reported
def interp(
    keys: KeysArg,
    from_: FromOpt = None,
    every: EveryOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    frames: FramesOpt = None,
    fps: FpsOpt = None,
    duration: DurationOpt = None,
    timing: TimingOpt = "given",
    length_scale: LengthScaleOpt = None,
    speed: SpeedOpt = "natural",
    ease: EaseOpt = "none",
    method: MethodOpt = "lie",
    curve: CurveOpt = "catmull-rom",
    tension: TensionOpt = 0.0,
    continuity: ContinuityOpt = 0.0,
    bias: BiasOpt = 0.0,
    ends: EndsOpt = "natural",
    loop: LoopOpt = None,
    loop_seconds: LoopSecondsOpt = None,
    open_seam: OpenSeamOpt = False,
    orient: OrientOpt = "keys",
    at_times: AtTimesOpt = None,
    time_offset: TimeOffsetOpt = 0.0,
    extrapolate: ExtrapolateOpt = "refuse",
    overshoot: OvershootOpt = "allow",
    shake: ShakeOpt = None,
    shake_hz: ShakeHzOpt = 2.0,
    shake_seed: ShakeSeedOpt = 0,
    output: OutputOpt = None,
    format: Annotated[Optional[Format], typer.Option("-f", "--format", rich_help_panel=OUT,
        help=f"Output format. {_writers(intrinsics=True)}, {_writers(gltf=True)} cameras take the keys' vertical fov, else "
             f"{DEFAULT_FOV:g} degrees. \\[default: from -o's extension; csv on standard output]")] = None,
    out_axes: OutAxesOpt = None,
    size: SizeOpt = None,
    world_up: WorldUpOpt = "y",
    scene: SceneOpt = None,
    force: ForceOpt = False,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
    camera: CameraOpt = None,
) -> None:
    """Interpolate keyframes into a dense camera path (CSV, JSON, TUM, NumPy, glTF, KITTI, COLMAP, NeRF, nerfstudio, USD, .chan)."""
    from camlie.export import format_for

    options = _path_keywords(locals(), [curve])
    fmt = format_for(output, format)
    ignored = [open_seam and loop is False and "--open-seam shapes a --loop",
               open_seam and at_times is not None and "--open-seam leaves out a frame of -n or --fps, not of --at-times",
               extrapolate != "refuse" and at_times is None and "--extrapolate is for --at-times outside the input's times",
               shake is None and (shake_hz != 2.0 or shake_seed != 0) and "--shake-hz and --shake-seed shape a --shake",
               *_not_for(formats.get(fmt), out_axes=out_axes, size=None, world_up=world_up, scene=scene, force=force)]
    for reason in filter(None, ignored):
        _say("warning", f"{reason}; ignored here")
    dimensions = _size(size)
    source = "<stdin>" if keys == "-" else keys
    keyframes = _keys(keys, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera)
    if keyframes.focal_length is None and keyframes.hfov is None:  # else its aspect gives the fov (camlie.lens)
        for reason in filter(None, _not_for(formats.get(fmt), out_axes=None, size=size, world_up="y", scene=None, force=False)):
            _say("warning", f"{reason}; ignored here")
    if (loop_seconds is not None or open_seam) and loop is None and not keyframes.loop:
        _say("warning", "--loop-seconds and --open-seam shape a --loop; ignored here")
    _warn_dataset_world(keys, from_, max_bytes, fmt, dataparser)
    path = _path_frames(keyframes, source, frames, fps, method=method, curve=curve, open_seam=open_seam, at_times=at_times,
                        max_bytes=max_bytes, time_offset=time_offset, extrapolate=extrapolate, size=dimensions,
                        overshoot=overshoot, shake=_shake(shake, shake_hz, shake_seed), **options)
    _write_frames(path, output, fmt, f"{method}, {curve}, {fmt}", out_axes=out_axes, size=dimensions, world_up=world_up,
                  scene=scene, force=force)


GEN = "What to generate"


@app.command(
    epilog=(
        "Examples:\n\n"
        "  camlie generate orbit images.txt -o orbit.yaml\n\n"
        "  camlie generate ellipse transforms.json --height-variation 0.2 --fps 30 -o camera_path.json\n\n"
        "  camlie generate spiral transforms.json --turns 2 -n 120 -o spiral.csv\n\n"
        "  camlie generate tour images.txt --count 8 --max-turn 30 -o tour.glb"
    )
)
@_reported
def generate(
    kind: Annotated[PathKind, typer.Argument(metavar="KIND", help="orbit, ellipse or spiral (seamless loops at constant "
        "speed, aimed at the focus point on every frame), or tour (through the capture's own cameras).")],
    capture: Annotated[str, typer.Argument(metavar="CAPTURE", help="The cameras to fit: a COLMAP images.txt, a "
        "transforms.json, a camera_path.json, a TUM or KITTI trajectory, a keyframe file, ... or '-' for standard input.")],
    seconds: Annotated[Optional[float], typer.Option("--seconds", click_type=POSITIVE, rich_help_panel=GEN,
        help="Length of the whole path. \\[default: 10 for the loops; a tour: the capture's time span, else 2 a leg]")] = None,
    turns: Annotated[Optional[int], typer.Option("--turns", min=1, rich_help_panel=GEN,
        help="Whole turns round the loop. \\[default: 1; spiral 2]")] = None,
    keys_per_turn: Annotated[Optional[int], typer.Option("--keys-per-turn", min=3, rich_help_panel=GEN,
        help="Keys a turn of a loop (the keyframes written with -o keys.yaml). \\[default: 8]")] = None,
    percentile: Annotated[Optional[float], typer.Option("--percentile", min=0, max=100, rich_help_panel=GEN,
        help="The radius (orbit), semi-axes (ellipse) or radii (spiral) from this percentile of the camera centres' "
             "distances, so outliers do not blow them up. \\[default: orbit, ellipse 50 (the median); spiral 90 (LLFF's)]")] = None,
    height_variation: Annotated[Optional[float], typer.Option("--height-variation", min=0, rich_help_panel=GEN,
        help="Orbit, ellipse: rise and sink by this fraction of the radius, as a sine. \\[default: 0]")] = None,
    height_cycles: Annotated[Optional[int], typer.Option("--height-cycles", min=1, rich_help_panel=GEN,
        help="Orbit, ellipse: cycles of the height variation over the path. \\[default: 1]")] = None,
    depth_cycles: Annotated[Optional[int], typer.Option("--depth-cycles", min=1, rich_help_panel=GEN,
        help="Spiral: cycles in and out over the path (multinerf's zrate = cycles / turns). \\[default: 1]")] = None,
    focus_depth: Annotated[Optional[float], typer.Option("--focus-depth", click_type=POSITIVE, rich_help_panel=GEN,
        help="Spiral: look at the point this far ahead of the average camera. \\[default: the focus point's depth]")] = None,
    up: Annotated[Optional[str], typer.Option("--up", metavar="X,Y,Z", rich_help_panel=GEN,
        help="The scene's up: the orbit's axis. \\[default: the normal of the plane of the camera centres; spiral: the "
             "cameras' mean up]")] = None,
    focus: Annotated[Optional[str], typer.Option("--focus", metavar="X,Y,Z", rich_help_panel=GEN,
        help="The point to go round and look at. \\[default: the point nearest to all cameras' optical axes]")] = None,
    count: Annotated[Optional[int], typer.Option("--count", min=2, rich_help_panel=GEN,
        help="Tour: through this many of the cameras, the most spread out (farthest-point sampling).")] = None,
    max_turn: Annotated[Optional[float], typer.Option("--max-turn", click_type=POSITIVE, metavar="DEG/S", rich_help_panel=GEN,
        help="Tour: turn no faster than this many degrees a second (re-timed: slower where it turns, then longer).")] = None,
    frames: FramesOpt = None,
    fps: FpsOpt = None,
    open_seam: OpenSeamOpt = False,
    output: Annotated[Optional[str], typer.Option("-o", "--output", rich_help_panel=OUT,
        help="Output file: keyframes to edit (.yaml, .yml, or -f keys), or a dense path in any format; '-' or none for "
             "standard output.")] = None,
    format: Annotated[Optional[GenerateFormat], typer.Option("-f", "--format", rich_help_panel=OUT,
        help="keys (camlie keyframes, YAML; JSON for a .json name), or a path format as interp's. \\[default: keys for "
             ".yaml and .yml, else from -o's extension; csv on standard output]")] = None,
    out_axes: OutAxesOpt = None,
    size: SizeOpt = None,
    world_up: WorldUpOpt = "y",
    scene: SceneOpt = None,
    force: ForceOpt = False,
    from_: FromOpt = None,
    every: EveryOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
    camera: CameraOpt = None,
) -> None:
    """Generate a camera path from a capture's cameras: an orbit, ellipse or spiral round its focus point, or a tour."""
    from camlie.generators import generate as make, to_output

    parameters: dict[str, Any] = dict(seconds=seconds, turns=turns, keys_per_turn=keys_per_turn, percentile=percentile,
                      height_variation=height_variation, height_cycles=height_cycles, depth_cycles=depth_cycles,
                      focus_depth=focus_depth, up=_point(up, "--up"), focus=_point(focus, "--focus"), count=count, max_turn=max_turn)
    fmt = to_output(output, format)
    record = None if fmt == "keys" else formats.get(fmt)
    ignored = [*(["-n, --fps, --open-seam, --out-axes, --size, --world-up, --scene and --force shape a dense path, not keys"]
                 if record is None and (frames or fps or open_seam or out_axes or size or world_up != "y" or scene or force) else []),
               *([] if record is None else _not_for(record, out_axes=out_axes, size=size, world_up=world_up, scene=scene, force=force))]
    for reason in ignored:
        _say("warning", f"{reason}; ignored here")
    dimensions = _size(size)
    source = "<stdin>" if capture == "-" else capture
    cameras = _keys(capture, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera)
    with _naming(source):
        made = make(kind, cameras, **parameters)
    for line in made.summary():
        _say("note", line)
    if record is None:
        _write_keys(made, output, f"camlie generate {kind} {capture}")
        return
    _warn_dataset_world(capture, from_, max_bytes, fmt, dataparser)
    path = _path_frames(made.keys, source, frames, fps, open_seam=open_seam, **made.options)
    _write_frames(path, output, fmt, f"{kind}, {fmt}", out_axes=out_axes, size=dimensions, world_up=world_up, scene=scene,
                  force=force)


def _point(text: str | None, flag: str) -> list[float] | None:
    """``X,Y,Z`` as three numbers."""
    from camlie.errors import InputError
    from camlie.sources import comma_numbers

    if text is None:
        return None
    values = comma_numbers(text)
    if len(values) != 3:
        raise InputError(f"{flag} takes three numbers X,Y,Z, such as 0,0,1, not {text!r}")
    return values


def _interp_flags(options: dict[str, Any]) -> str:
    """The ``camlie interp`` flags that make a generated path from its keys (``Generated.options``)."""
    flags = [f"-m {options['method']}", f"-c {options['curve']}", f"--speed {options['speed']}", f"--orient {options['orient']}"]
    flags += ["--loop"] if options["loop"] else []
    flags += [f"--length-scale {options['length_scale']!r}"] if options.get("length_scale") is not None else []
    return " ".join(flags)


def _write_keys(made: Any, output: str | None, command: str) -> None:
    """The generated keys as a keyframe file (``output``, or standard output), with a comment of how to interpolate them."""
    from camlie.keyfile.dump import dumps, write_keyframes

    comment = (f"{command}\n" + "\n".join(made.summary()) + "\n"
               f"interpolate with: camlie interp {output if output not in (None, '-') else 'THIS_FILE'} {_interp_flags(made.options)}")
    if output in (None, "-"):
        typer.echo(dumps(made.keys, comment=comment), nl=False)
    else:
        write_keyframes(made.keys, output, comment=comment)


def _warn_dataset_world(keys: str, from_: str | None, max_bytes: int | None, fmt: str, dataparser: str | None) -> None:
    """Warn that a dataset's transforms.json written as a nerfstudio camera path needs the model's dataparser transform."""
    if fmt == "nerfstudio" and dataparser is None and _format_of(keys, from_, max_bytes) == "nerf":
        _say("warning", f"{keys} is a dataset's transforms.json, but nerfstudio renders a camera_path.json in the world of "
                        "its dataparser (re-oriented, centred and scaled); pass the model's --dataparser-transforms "
                        "dataparser_transforms.json, or the path lands off the scene")


def _write_frames(path: Any, output: str | None, fmt: str, what: str, *, out_axes: str | None,
                  size: tuple[int, int] | None, world_up: WorldUp, scene: str | None, force: bool) -> None:
    """Write the frames ``path`` to ``output`` in ``fmt`` with a progress bar, and a note of what
    (``what``) was written when standard error is a terminal."""
    from camlie.export import write

    with _progress(len(path), output, fmt) as advance:
        write(path, output, format=fmt, axes=out_axes, progress=advance, size=size, world_up=world_up, scene=scene, force=force)
    if output not in (None, "-") and sys.stderr.isatty():
        _say("note", f"wrote {len(path):,} frames ({what}) to {output}")


def _path_frames(keyframes: Any, source: str, frames: int | None, fps: float | None, *, open_seam: bool,
                 at_times: str | None = None, max_bytes: int | None = None, **shape: Any) -> Any:
    """interp's path as :class:`camlie.path.PathFrames`: the fitted spline's frame times (or the
    times ``at_times`` asks for, :func:`camlie.resample.requested_times`), and the spline evaluated
    at each chunk's, so that no more than a chunk of frames is ever in memory.
    Errors and warnings name the keys' file ``source``."""
    from camlie.errors import InputError
    from camlie.path import PathFrames
    from camlie.spline import CameraSpline

    def evaluate(times: Any) -> Any:
        with _naming(source):
            return spline(times)

    if at_times is not None and (frames is not None or fps is not None):
        raise InputError("give --at-times, or -n or --fps, not both")
    with _naming(source):
        spline = CameraSpline(keyframes, **shape)
        if at_times is None:
            return PathFrames.evaluated(spline.frame_grid(frames, fps, open_seam), evaluate)
    from camlie.resample import requested_times

    times = requested_times(at_times, start=spline.start, end=spline.end, extrapolate=spline.extrapolate,
                            time_offset=spline.time_offset, max_bytes=max_bytes)
    with _naming(source):
        return PathFrames.evaluated(times, evaluate)


def _not_for(record: formats.Format, *, out_axes: str | None, size: str | None, world_up: str, scene: str | None,
             force: bool) -> list[str]:
    """Why each output option given does not apply to the format ``record`` (its record says)."""
    fmt = record.name
    ignored = [
        out_axes is not None and record.fixed_axes and f"--out-axes: {fmt} cameras always use {record.axes_text} axes",
        size is not None and not record.intrinsics and f"--size is for formats with intrinsics ({_writers(intrinsics=True)})",
        world_up != "y" and not record.up_axis and f"--world-up is for the formats that say which world axis is up ({_writers(up_axis=True)})",
        scene is not None and not record.gltf and f"--scene is for glTF output ({_writers(gltf=True)})",
        force and not record.side_files and f"--force replaces side files written beside -o, and {fmt} writes none",
    ]
    return [reason for reason in ignored if reason]


@contextmanager
def _naming(source: str) -> Iterator[None]:
    """Within this block, errors and warnings of the library name the keys' file ``source``, as the
    readers' do."""
    from camlie.errors import InputError, warnings_named

    try:
        with warnings_named(source):
            yield
    except InputError as error:
        raise error.with_source(source) from None


def _keys(keys: str, from_: str | None, every: int | None, select: str | None, in_axes: str | None,
          repair: bool, max_bytes: int | None, file_order: bool = False, dataparser: str | None = None,
          dataparser_inverse: bool = False, camera: str | None = None) -> Any:
    from camlie.readers import load

    return load(keys, from_, repair=repair, max_bytes=max_bytes, every=every, select=select, axes=in_axes,
                order="file" if file_order else "name", camera=camera, dataparser=dataparser,
                dataparser_inverse=dataparser_inverse)


def _format_of(keys: str, from_: str | None, max_bytes: int | None) -> str | None:
    """The input's format (``None`` for standard input, already read)."""
    if from_ is not None or keys == "-":
        return from_
    from camlie.readers import detect
    from camlie.sources import read_data

    return detect(*read_data(keys, max_bytes))


def _shake(amplitudes: str | None, hz: float, seed: int) -> Any:
    """``--shake DEG[,M]`` as a :class:`camlie.shake.Shake` (or ``None``)."""
    from camlie.errors import InputError
    from camlie.shake import Shake
    from camlie.sources import comma_numbers

    if amplitudes is None:
        return None
    values = comma_numbers(amplitudes)
    if not 1 <= len(values) <= 2:
        raise InputError(f"--shake must be DEG or DEG,M (degrees of rotation, metres of displacement), such as 0.5 or 0.5,0.01, not {amplitudes!r}")
    return Shake(degrees=values[0], metres=values[1] if len(values) == 2 else 0.0, hz=hz, seed=seed)


def _size(size: str | None) -> tuple[int, int] | None:
    from camlie.errors import InputError

    if size is None:
        return None
    parts = size.lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() and int(p) > 0 for p in parts):
        raise InputError(f"--size must be WIDTHxHEIGHT in pixels, such as 1920x1080, not {size!r}")
    return int(parts[0]), int(parts[1])


@contextmanager
def _progress(total: int, output: str | None, fmt: str) -> Iterator[Callable[[int], None] | None]:
    """A rich progress bar on stderr for outputs that take a second or more, when stderr is a terminal."""
    threshold = formats.get(fmt).progress_frames  # about a second of writing; binary formats need none
    if threshold is None or total < threshold or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import Progress

    with Progress(console=_console(), transient=True) as bar:
        task = bar.add_task(f"writing {output or 'stdout'}", total=total)
        yield lambda n: bar.advance(task, n)


@app.command(epilog="Example:\n\n  camlie validate examples/orbit.yaml")
@_reported
def validate(keys: KeysArg, from_: FromOpt = None, every: EveryOpt = None, select: SelectOpt = None,
             in_axes: InAxesOpt = None, repair: RepairOpt = False, max_bytes: MaxBytesOpt = None,
             dataparser: DataparserOpt = None, dataparser_inverse: DataparserInverseOpt = False,
             file_order: FileOrderOpt = False, camera: CameraOpt = None, duration: DurationOpt = None) -> None:
    """Check keyframes and print their keys (at the times interp passes them) and segments; exit 0 if valid, 2 if not."""
    from camlie.report import print_report

    print_report(_keys(keys, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera), keys,
                 duration=duration)


@app.command(epilog="Examples:\n\n  camlie compare examples/flythrough.yaml\n\n  camlie compare examples/flythrough.yaml -n 2000 --json > compare.json")
@_reported
def compare(
    keys: KeysArg,
    frames: Annotated[int, typer.Option("-n", "--frames", min=8, max=MAX_FRAMES, help="Frames of every path.")] = 1000,
    json_: Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of a table.")] = False,
    duration: DurationOpt = None,
    timing: TimingOpt = "given",
    length_scale: LengthScaleOpt = None,
    speed: SpeedOpt = "natural",
    ease: EaseOpt = "none",
    tension: TensionOpt = 0.0,
    continuity: ContinuityOpt = 0.0,
    bias: BiasOpt = 0.0,
    ends: EndsOpt = "natural",
    loop: LoopOpt = None,
    loop_seconds: LoopSecondsOpt = None,
    orient: OrientOpt = "keys",
    from_: FromOpt = None,
    every: EveryOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
    camera: CameraOpt = None,
) -> None:
    """Measure every method and curve on the same keys, side by side (rigidity, length, speed, jerk, jumps at keys)."""
    from camlie.comparison import compare as run
    from camlie.curves import CURVE_NAMES

    options = _path_keywords(locals(), CURVE_NAMES, measured=True)
    keyframes = _keys(keys, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera)
    with _naming("<stdin>" if keys == "-" else keys):
        results = run(keyframes, frames, **options)
    tables = [(method, {curve: measured.summary() for curve, measured in row.items()})
              for method, row in results.by_method().items()]
    _print_results(results.as_json(), tables, json_, f"{keys}: {frames} frames per path; jumps normalised by the mean speed")


@app.command(epilog="Examples:\n\n  camlie metrics path.csv\n\n  camlie metrics camera_path.json --json")
@_reported
def metrics(
    path: Annotated[str, typer.Argument(metavar="PATH",
        help="A dense camera path: camlie CSV/JSON/TUM output, a TUM file, a nerfstudio camera_path.json, ...")],
    json_: Annotated[bool, typer.Option("--json", help="Print JSON for scripts instead of a table.")] = False,
    length_scale: Annotated[Optional[float], typer.Option("--length-scale", click_type=POSITIVE,
        help="Metres per radian in the screw metric. \\[default: the one a camlie JSON path records, else from the path's steps]")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", click_type=POSITIVE,
        help="Frame rate of a path whose file has no times (KITTI, COLMAP).")] = None,
    from_: Annotated[Optional[Source], typer.Option("--from", help="Format of PATH. \\[default: from the file name, else the content]")] = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
    camera: CameraOpt = None,
) -> None:
    """Measure an existing dense camera path (rigidity, length, speed uniformity, acceleration, jerk; and the rate, acceleration and jerk of its lens, focus, f-stop and roll columns, where it has them)."""
    import numpy as np

    from camlie.errors import InputError
    from camlie.metrics import channel_metrics, path_metrics
    from camlie.path import CHANNELS
    from camlie.tables import as_json

    frames = _keys(path, from_, None, None, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera)
    times = frames.times
    if times is None:
        if fps is None:
            raise InputError("has no frame times; give its frame rate with --fps", path)
        times = np.arange(len(frames)) / fps
    if length_scale is None:
        length_scale = _recorded_length_scale(path, from_, max_bytes)
    try:
        numbers = path_metrics(times, frames.poses, length_scale)
    except InputError as error:
        raise error.with_source(path) from None
    channels = channel_metrics(times, {name: value for name in CHANNELS if (value := getattr(frames, name)) is not None})
    _print_results({path: as_json(dict(numbers) | channels)}, [(None, {path: dict(numbers) | channels})], json_,
                   f"{path}: {len(frames)} frames, length scale {numbers['length_scale']:.4g}")


def _recorded_length_scale(path: str, from_: str | None, max_bytes: int | None) -> float | None:
    """The length scale camlie's JSON output records (the one ``interp`` timed the path with)."""
    import json

    from camlie.readers import detect
    from camlie.sources import decoded, read_data

    if path == "-":
        return None
    name, data = read_data(path, max_bytes)
    if (from_ or detect(name, data)) != "json":
        return None
    value = json.loads(decoded(data, name)).get("length_scale")
    return float(value) if isinstance(value, (int, float)) and value > 0 else None


def _print_results(data: dict[str, Any], groups: Sequence[tuple[str | None, Mapping[str, Mapping[str, Any]]]],
                   as_json: bool, title: str) -> None:
    """``data`` as JSON, or ``groups`` as rich tables: one per ``(title, {column: flat numbers})``,
    with a row per metric (:func:`camlie.tables.table_rows`) and a column per result."""
    if as_json:
        import json

        typer.echo(json.dumps(data, indent=2))
        return
    from rich.table import Table

    from camlie.report import stdout_console
    from camlie.tables import table_rows

    console = stdout_console()
    console.print(title)
    for group, members in groups:
        rows = table_rows(members)
        table = Table(title=group, title_justify="left")
        for i, name in enumerate(rows[0]):
            table.add_column(name, justify="left" if i == 0 else "right")
        for row in rows[1:]:
            table.add_row(*row)
        console.print(table)


@app.command(epilog=(
    "Examples:\n\n  camlie smooth recording.tum -o smooth.tum\n\n"
    "  camlie smooth recording.tum --smoothing 2 --max-residual 0.2,5 -o smooth.csv\n\n"
    "  camlie smooth poses.kitti --in-fps 10 -o smooth.kitti --json > report.json"))
@_reported
def smooth(
    trajectory: Annotated[str, typer.Argument(metavar="TRAJECTORY",
        help="A recorded path with times: TUM, EuRoC CSV, camlie CSV/JSON, nerfstudio camera_path.json, ... "
             "(KITTI, COLMAP: give --in-fps), or '-' for standard input.")],
    output: OutputOpt = None,
    format: Annotated[Optional[Format], typer.Option("-f", "--format", rich_help_panel=OUT,
        help="Output format. \\[default: from -o's extension; csv on standard output]")] = None,
    out_axes: OutAxesOpt = None,
    size: SizeOpt = None,
    force: ForceOpt = False,
    json_: Annotated[bool, typer.Option("--json", rich_help_panel=OUT,
        help="Print the report as JSON on standard output (the path then goes to -o) instead of a table on standard error.")] = False,
    method: Annotated[SmoothMethod, typer.Option("-m", "--method", rich_help_panel=SHAPE,
        help="lie: a spline in SE(3) (screws); quaternion: in R^3 x SO(3) (centres and rotations apart).")] = "lie",
    smoothing: Annotated[Optional[float], typer.Option("--smoothing", metavar="SECONDS", click_type=POSITIVE, rich_help_panel=SHAPE,
        help="Cut-off period: wiggles faster than this are smoothed away (response 1/(1 + (SECONDS f)^4)). "
             "\\[default: from the data's noise and motion, for translation and rotation each]")] = None,
    loss: Annotated[Loss, typer.Option("--loss", rich_help_panel=SHAPE,
        help="Robust loss: cauchy (outliers barely count) or huber (convex).")] = "cauchy",
    max_residual: Annotated[Optional[str], typer.Option("--max-residual", metavar="UNITS,DEGREES", rich_help_panel=SHAPE,
        help="Leave out the poses further than this from the path (centre distance, rotation angle), and report them.")] = None,
    frames: Annotated[Optional[int], typer.Option("-n", "--frames", min=2, max=MAX_FRAMES, rich_help_panel=TIME,
        help="Frames in total from the recording's start to its end, instead of the input's timestamps.")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", click_type=POSITIVE, rich_help_panel=TIME,
        help="Frames per second from the start, instead of the input's timestamps.")] = None,
    in_fps: Annotated[Optional[float], typer.Option("--in-fps", click_type=POSITIVE, rich_help_panel=IN,
        help="Poses per second of an input without times (KITTI odometry: 10).")] = None,
    at_times: AtTimesOpt = None,
    time_offset: TimeOffsetOpt = 0.0,
    extrapolate: ExtrapolateOpt = "refuse",
    from_: FromOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
) -> None:
    """Smooth a recorded, noisy camera path on SE(3): a C2 spline near every pose, robust to outliers, and a report."""
    from camlie.errors import InputError
    from camlie.smoothed import parse_max_residual, print_smoothing, smooth as fit

    if json_ and output in (None, "-"):
        raise InputError("--json prints the report on standard output; write the path to a file with -o")
    if sum(given is not None for given in (frames, fps, at_times)) > 1:
        raise InputError("give one of -n, --fps and --at-times")
    limits = parse_max_residual(max_residual)
    source = "<stdin>" if trajectory == "-" else trajectory
    recording = _keys(trajectory, from_, None, select, in_axes, repair, max_bytes)
    with _naming(source):
        smoothed = fit(recording, method=method, smoothing=smoothing, loss=loss,
                       max_residual=limits, rate=in_fps)
        report = smoothed.report()
    _write_smoothed(smoothed, output, format, out_axes, size, force, frames, fps, at_times, time_offset, extrapolate, max_bytes)
    if json_:
        import json

        from camlie.tables import as_json

        typer.echo(json.dumps({source: as_json(dict(report))}, indent=2))
    else:
        print_smoothing(report, source)


def _write_smoothed(smoothed: Any, output: str | None, format: str | None, out_axes: str | None, size: str | None,
                    force: bool, frames: int | None, fps: float | None, at_times: str | None, time_offset: float,
                    extrapolate: str, max_bytes: int | None) -> None:
    """The smoothed path at the input's times (or ``-n``/``--fps``'s, or ``--at-times``), on the
    input's clock plus ``time_offset``, written as interp writes."""
    from dataclasses import replace

    import numpy as np

    from camlie.export import format_for
    from camlie.path import PathFrames
    from camlie.resample import requested_times
    from camlie.timing import frame_grid, within

    fmt = format_for(output, format)
    for reason in _not_for(formats.get(fmt), out_axes=out_axes, size=size, world_up="y", scene=None, force=force):
        _say("warning", f"{reason}; ignored here")
    if at_times is None and extrapolate != "refuse":
        _say("warning", f"--extrapolate {extrapolate} is for --at-times; ignored here")
    start, end = smoothed.start + time_offset, smoothed.end + time_offset
    times: Any = smoothed.times + time_offset
    if frames is not None or fps is not None:  # a grid: its rate numbers USD's and .chan's frames
        times = frame_grid(np.array([start, end]), frames, fps)
    elif at_times is not None:
        times = requested_times(at_times, start=start, end=end, extrapolate=extrapolate,  # type: ignore[arg-type]  # a choice
                                time_offset=time_offset, max_bytes=max_bytes)

    def evaluate(chunk: Any) -> Any:  # the recording's clock, held at its ends where asked (checked above)
        return replace(smoothed(within(chunk, start, end, "hold")[0] - time_offset), times=chunk)

    _write_frames(PathFrames.evaluated(times, evaluate), output, fmt, "smoothed", out_axes=out_axes, size=_size(size),
                  world_up="y", scene=None, force=force)


@app.command(epilog=(
    "Examples:\n\n  camlie plot examples/orbit.yaml -o orbit.png\n\n"
    "  camlie plot examples/orbit.yaml -o fig1.png -m linear,quaternion,lie -c piecewise\n\n"
    "  camlie plot examples/flythrough.yaml -o views.pdf --views 3d,top,side"))
@_reported
def plot(
    keys: KeysArg,
    output: Annotated[str, typer.Option("-o", "--output", help="Picture to write: .png, .svg or .pdf.")],
    method: Annotated[str, typer.Option("-m", "--method", help="Methods, comma-separated: each gets a panel.")] = "lie",
    curve: Annotated[str, typer.Option("-c", "--curve", help="Curves, comma-separated: each gets a panel.")] = "catmull-rom",
    views: Annotated[str, typer.Option("--views", help="Rows of panels: 3d, top, side, comma-separated; lens: the lens, focus, f-stop and roll over time, a row each.")] = "3d",
    frames: Annotated[int, typer.Option("-n", "--frames", min=2, help="Frames of every path.")] = 241,
    frustum_every: Annotated[Optional[int], typer.Option("--frustum-every", min=0,
        help="Draw a camera every K frames (0: none). \\[default: about 12 per path]")] = None,
    title: Annotated[Optional[str], typer.Option("--title", help="Title of the picture.")] = None,
    cameras: Annotated[Optional[str], typer.Option("--cameras", metavar="FILE",
        help="Also draw these cameras, in grey, on every panel: any readable trajectory or capture (in the keys' world: "
             "read with the same --in-axes and --dataparser-transforms), such as the capture a path was generated from, "
             "or the recorded poses a path was smoothed from.")] = None,
    cameras_every: Annotated[Optional[int], typer.Option("--cameras-every", min=0,
        help="A frustum every K of the --cameras (0: centres only). \\[default: about 36 in all]")] = None,
    duration: DurationOpt = None,
    timing: TimingOpt = "given",
    length_scale: LengthScaleOpt = None,
    speed: SpeedOpt = "natural",
    ease: EaseOpt = "none",
    tension: TensionOpt = 0.0,
    continuity: ContinuityOpt = 0.0,
    bias: BiasOpt = 0.0,
    ends: EndsOpt = "natural",
    loop: LoopOpt = None,
    loop_seconds: LoopSecondsOpt = None,
    orient: OrientOpt = "keys",
    from_: FromOpt = None,
    every: EveryOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
    camera: CameraOpt = None,
) -> None:
    """Draw camera paths in 3D, side by side for several methods or curves (needs camlie\\[plot])."""
    from camlie.errors import NotRigidWarning
    from camlie.plot import format_for, plot_paths
    from camlie.spline import interpolate

    curves = [c.strip() for c in curve.split(",")]
    options = _path_keywords(locals(), curves)
    format_for(output)
    keyframes = _keys(keys, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse, camera)
    others = None if cameras is None else _keys(cameras, None, None, None, in_axes, repair, max_bytes, file_order, dataparser,
                                                 dataparser_inverse)
    with _naming("<stdin>" if keys == "-" else keys), warnings.catch_warnings():
        warnings.simplefilter("ignore", NotRigidWarning)
        paths = [interpolate(keyframes, frames, method=m.strip(), curve=c, **options) for m in method.split(",") for c in curves]
    plot_paths(paths, output, keys=keyframes, views=views, frustum_every=frustum_every, title=title, cameras=others,
               cameras_every=cameras_every)


@app.command(epilog=(
    "Examples:\n\n  camlie view examples/orbit.yaml --loop -o orbit.html --open\n\n"
    "  camlie view images.txt --every 10 --scene points3D.txt -o colmap.html\n\n"
    "  camlie view keys.yaml --speed constant -c c2 --scene room.glb --world-up z -o room.html"))
@_reported
def view(
    keys: KeysArg,
    output: Annotated[str, typer.Option("-o", "--output", rich_help_panel=OUT,
        help="The page to write, NAME.html: one file, the path's data inside; it loads three.js from a CDN.")],
    open_: Annotated[bool, typer.Option("--open", rich_help_panel=OUT, help="Open the page in the web browser once written.")] = False,
    scene: Annotated[Optional[str], typer.Option("--scene", metavar="FILE", rich_help_panel=OUT,
        help="Show this scene with the path, embedded in the page: a glTF/GLB file, a PLY point cloud or a COLMAP "
             "points3D.txt or points3D.bin, in the keys' world (at most --max-bytes).")] = None,
    world_up: Annotated[WorldUp, typer.Option("--world-up", rich_help_panel=OUT,
        help="The keys' world's up axis; z turns a glTF --scene (Y-up) into a Z-up world (Blender, nerfstudio).")] = "y",
    frames: FramesOpt = None,
    fps: FpsOpt = None,
    duration: DurationOpt = None,
    timing: TimingOpt = "given",
    length_scale: LengthScaleOpt = None,
    speed: SpeedOpt = "natural",
    ease: EaseOpt = "none",
    method: MethodOpt = "lie",
    curve: CurveOpt = "catmull-rom",
    tension: TensionOpt = 0.0,
    continuity: ContinuityOpt = 0.0,
    bias: BiasOpt = 0.0,
    ends: EndsOpt = "natural",
    loop: LoopOpt = None,
    loop_seconds: LoopSecondsOpt = None,
    open_seam: OpenSeamOpt = False,
    orient: OrientOpt = "keys",
    from_: FromOpt = None,
    every: EveryOpt = None,
    select: SelectOpt = None,
    in_axes: InAxesOpt = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = None,
    dataparser: DataparserOpt = None,
    dataparser_inverse: DataparserInverseOpt = False,
    file_order: FileOrderOpt = False,
) -> None:
    """Write a preview page: the path, its keys, cameras and targets, and a scene, in the browser (one HTML file)."""
    from pathlib import Path

    from camlie.errors import InputError
    from camlie.view import write_page

    options = _path_keywords(locals(), [curve])
    if Path(output).suffix.lower() not in (".html", ".htm"):
        raise InputError(f"camlie view writes an HTML page: give -o NAME.html, not {output!r}")
    if world_up != "y" and (scene is None or Path(scene).suffix.lower() not in (".glb", ".gltf")):
        _say("warning", "--world-up turns a glTF --scene into the keys' world; ignored here")
    source = "<stdin>" if keys == "-" else keys
    keyframes = _keys(keys, from_, every, select, in_axes, repair, max_bytes, file_order, dataparser, dataparser_inverse)
    with _naming(source):
        page = write_page(keyframes, output, frames, fps=fps, open_seam=open_seam, scene=scene, world_up=world_up,
                          max_bytes=max_bytes, title=Path(source).name, method=method, curve=curve, **options)
    if sys.stderr.isatty():
        _say("note", f"wrote {output} ({page.size:,} bytes, {page.data['frames']:,} frames)")
    if open_:
        import webbrowser

        webbrowser.open(Path(output).resolve().as_uri())


@app.command(epilog="Example:\n\n  camlie schema > camlie-keyframes.schema.json")
@_reported
def schema() -> None:
    """Print the JSON Schema of the keyframe file format (for editors that check YAML/JSON)."""
    import json

    from camlie.keyfile.schema import KeyframeFile

    typer.echo(json.dumps(KeyframeFile.model_json_schema(by_alias=True), indent=2))


def _app_for(args: Sequence[str]) -> typer.Typer:
    """``app``, or, when ``args`` name one of its commands, a copy of it that holds that command
    alone: typer builds every command it holds (signatures, options, help texts) before it parses
    the arguments, and a run needs only its own (``camlie --help`` lists them all). The global
    options take no values, so the first argument that is not an option is the command's name."""
    name = next((arg for arg in args if not arg.startswith("-")), None)
    commands = [c for c in app.registered_commands
                if (c.name or typer.main.get_command_name(c.callback.__name__)) == name]  # type: ignore[union-attr]
    if not commands:
        return app
    alone = copy.copy(app)
    alone.registered_commands = commands
    return alone


def main() -> None:
    """Entry point of the ``camlie`` console script."""
    _state["collect"] = gc.isenabled()
    gc.disable()  # until the command starts (_collecting)
    try:
        _app_for(sys.argv[1:])()
    except OSError as error:  # typer's own output (--help) on a full disk; a command's is handled in _reporting
        if error.errno not in FULL_DISK:
            raise
        _full(error, None)
        sys.exit(1)
