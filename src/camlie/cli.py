"""The ``camlie`` command line: a thin layer over the library.

Data goes to standard output or the ``-o`` file; messages, warnings and progress go to standard
error. Exit codes: 0 success, 2 bad input or usage, 1 an internal error (``--debug`` shows the
traceback). Modules are imported when a command needs them, to keep start-up fast in pipelines.
"""

from __future__ import annotations

import functools
import os
import sys
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from enum import StrEnum
from typing import Annotated, Any, Optional

import typer

from camlie._version import __version__

# Pydantic scans every installed package's entry points for plugins on first use (~15 ms of
# importlib.metadata); the CLI validates only camlie's own schema, so it skips that scan.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")


class MethodName(StrEnum):
    lie = "lie"
    quaternion = "quaternion"
    linear = "linear"


class FormatName(StrEnum):
    csv = "csv"
    json = "json"
    tum = "tum"
    npy = "npy"
    gltf = "gltf"
    glb = "glb"


class AxesName(StrEnum):
    opengl = "opengl"
    opencv = "opencv"

DEFAULT_MAX_BYTES = 64 * 1024 * 1024
PROGRESS_FRAMES = 200_000
"""Outputs with at least this many frames show a progress bar (when standard error is a terminal)."""

app = typer.Typer(
    name="camlie",
    help="Turn camera keyframes into dense, smooth camera paths, interpolated in the Lie group SE(3).",
    epilog="Example: camlie interp examples/orbit.yaml -n 400 -o orbit.glb",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_state = {"debug": bool(os.environ.get("CAMLIE_DEBUG"))}


def _console() -> Any:
    from rich.console import Console

    return Console(stderr=True, highlight=False, soft_wrap=True)


def _say(kind: str, message: str) -> None:
    from rich.markup import escape

    style = {"error": "bold red", "warning": "yellow", "note": "dim"}[kind]
    _console().print(f"[{style}]{kind}:[/{style}] {escape(message)}")


@contextmanager
def _reporting() -> Iterator[None]:
    """Show CamlieWarnings on stderr as they happen; turn errors into exit codes."""
    from camlie.errors import CamlieWarning, InputError

    def show(message: Any, category: type, *args: Any, **kwargs: Any) -> None:
        _say("warning", str(message))

    with warnings.catch_warnings():
        warnings.simplefilter("always", CamlieWarning)
        warnings.showwarning = show
        try:
            yield
        except InputError as error:
            _say("error", str(error))
            raise typer.Exit(2) from None
        except (typer.Exit, typer.Abort):
            raise
        except KeyboardInterrupt:
            _say("error", "interrupted")
            raise typer.Exit(130) from None
        except MemoryError:
            _say("error", "out of memory; ask for fewer frames (-n) or a lower --fps")
            raise typer.Exit(1) from None
        except Exception as error:  # an internal error: short message, traceback with --debug
            if _state["debug"]:
                raise
            _say("error", f"internal error: {type(error).__name__}: {error} (run 'camlie --debug ...' for the traceback)")
            raise typer.Exit(1) from None


def _reported(command: Callable[..., None]) -> Callable[..., None]:
    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> None:
        with _reporting():
            command(*args, **kwargs)

    return wrapper


def _version(value: bool) -> None:
    if value:
        typer.echo(f"camlie {__version__}")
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


KeysArg = Annotated[str, typer.Argument(help="Keyframe file (YAML or JSON), or '-' for standard input.", metavar="KEYS")]
RepairOpt = Annotated[
    bool, typer.Option("--repair", help="Project rotations that are off orthonormal onto the nearest rotation (SVD), with a warning.")
]
MaxBytesOpt = Annotated[
    int, typer.Option("--max-bytes", min=1, help="Refuse keyframe files larger than this many bytes.", show_default="64 MiB")
]


@app.command(
    epilog=(
        "Examples:\n\n"
        "  camlie interp examples/orbit.yaml -n 400 -o orbit.glb\n\n"
        "  camlie interp keys.json --fps 60 -m quaternion -f tum > path.tum\n\n"
        "  cat keys.yaml | camlie interp - -n 100 --out-axes opencv -o path.json"
    )
)
@_reported
def interp(
    keys: KeysArg,
    frames: Annotated[
        Optional[int], typer.Option("-n", "--frames", min=2, help="Frames in total, from the first key to the last (both exactly).")
    ] = None,
    fps: Annotated[
        Optional[float],
        typer.Option("--fps", help="Frames per second from the first key's time, instead of -n. [default: 30 when -n is not given]"),
    ] = None,
    duration: Annotated[
        Optional[float], typer.Option("--duration", help="Spread keys without times evenly over this many seconds.")
    ] = None,
    method: Annotated[
        MethodName,
        typer.Option(
            "-m", "--method",
            help="lie: screw motions in SE(3) (the paper's); quaternion: slerp + lerp; linear: matrix lerp (not rigid).",
        ),
    ] = MethodName.lie,
    output: Annotated[Optional[str], typer.Option("-o", "--output", help="Output file; '-' or none for standard output.")] = None,
    format: Annotated[
        Optional[FormatName],
        typer.Option("-f", "--format", help="Output format. [default: from -o's extension; csv on standard output]"),
    ] = None,
    out_axes: Annotated[
        Optional[AxesName],
        typer.Option("--out-axes", help="Camera axes of the output poses. [default: the keyframe file's]"),
    ] = None,
    repair: RepairOpt = False,
    max_bytes: MaxBytesOpt = DEFAULT_MAX_BYTES,
) -> None:
    """Interpolate a keyframe file into a dense camera path (CSV, JSON, TUM, NumPy, glTF)."""
    from camlie.export import format_for, write
    from camlie.load import load_keyframes
    from camlie.solver import interpolate

    fmt = format_for(output, format and format.value)
    if out_axes is not None and fmt in ("gltf", "glb"):
        _say("warning", "--out-axes does not apply to glTF, whose cameras always use glTF's own axes (OpenGL)")
    path = interpolate(
        load_keyframes(keys, repair=repair, max_bytes=max_bytes), frames, fps=fps, duration=duration, method=method.value
    )
    with _progress(len(path), output) as advance:
        write(path, output, format=fmt, axes=out_axes and out_axes.value, progress=advance)
    if output not in (None, "-") and sys.stderr.isatty():
        _say("note", f"wrote {len(path):,} frames ({method}, {fmt}) to {output}")


@contextmanager
def _progress(total: int, output: str | None) -> Iterator[Callable[[int], None] | None]:
    """A rich progress bar on stderr for large outputs, when stderr is a terminal."""
    if total < PROGRESS_FRAMES or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import Progress

    with Progress(console=_console(), transient=True) as bar:
        task = bar.add_task(f"writing {output or 'stdout'}", total=total)
        yield lambda n: bar.advance(task, n)


@app.command(epilog="Example:\n\n  camlie validate examples/orbit.yaml")
@_reported
def validate(keys: KeysArg, repair: RepairOpt = False, max_bytes: MaxBytesOpt = DEFAULT_MAX_BYTES) -> None:
    """Check a keyframe file and print its keys and segments; exit 0 if valid, 2 if not."""
    from camlie.load import load_keyframes
    from camlie.report import print_report

    print_report(load_keyframes(keys, repair=repair, max_bytes=max_bytes), keys)


@app.command(epilog="Example:\n\n  camlie schema > camlie-keyframes.schema.json")
@_reported
def schema() -> None:
    """Print the JSON Schema of the keyframe file format (for editors that check YAML/JSON)."""
    import json

    from camlie.schema import KeyframeFile

    typer.echo(json.dumps(KeyframeFile.model_json_schema(by_alias=True), indent=2))


def main() -> None:
    """Entry point of the ``camlie`` console script."""
    app()
