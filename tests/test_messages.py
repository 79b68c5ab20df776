"""What camlie says: each kind of message through the CLI (exit 2, one line naming the file, no
traceback) and the library, which name options differently by design (``speed="constant"`` in
Python, ``--speed constant`` on the command line); pydantic's wording never reaches a user; warnings
name the file; likely unit mistakes warn."""

from __future__ import annotations

import ast
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from camlie import readers
from camlie.errors import CamlieWarning, InputError, option, spelled_as_flags, warnings_named
from camlie.export import write
from camlie.keyfile.document import keyframes_from_document
from camlie.readers import read_keyframes
from camlie.spline import interpolate
from tests.conftest import EXAMPLES, ROOT
from tests.test_bad_input import CASES as BAD_FILES

Q = "quaternion: {x: 0, y: 0, z: 0, w: 1}"
OK = f"{{position: [0, 0, 1], {Q}}}"
TWO = f"keyframes:\n  - {{position: [0, 0, 0], {Q}}}\n  - {OK}\n"
HOLD = f"keyframes:\n  - {{position: [0, 0, 0], {Q}, hold: 1}}\n  - {OK}\n"
PYDANTIC = ("Input should", "Field required", "Extra inputs", "List should", "Value error", "validation error")


def _bomb() -> str:
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    return "\n".join(lines + ["keyframes: [*a9, *a9]"])


def _refused(result, path: Path, *expected: str) -> str:
    """The checks every refusal passes: exit 2, one 'error:' naming the file (after any warnings),
    no traceback; returns the error."""
    assert result.exit_code == 2, result.stderr
    lines = result.stderr.splitlines()
    errors = [line for line in lines if line.startswith("error:")]
    assert len(errors) == 1 and errors[0] == lines[-1] and errors[0].startswith(f"error: {path}: "), result.stderr
    assert all(line.startswith(("error:", "warning:", "note:")) for line in lines), result.stderr
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    for part in expected:
        assert part in errors[0], f"{part!r} not in {errors[0]!r}"
    return errors[0]


# --- item 16: each broken file reported as what it is -------------------------------------------

YAML_FILES = [
    ("syntax", "keyframes: [\n  - {position: [0, 0", ["is not valid YAML at line 2, column 3: did not find expected node content"]),
    ("syntax-context", "keyframes:\n  - {position: [0, 0, 0]}\n bad: 1\n", ["is not valid YAML at line 3, column 2", "(while parsing a block mapping at line 1, column 1)"]),
    ("two-documents", f"{TWO}---\n{TWO}", ["is not valid YAML", "expected a single document"]),
    ("empty", "", ["is empty; a keyframe file holds 'keyframes:'"]),
    ("blank", "\n   \n", ["is empty"]),
    ("comments-only", "# keys to come\n", ["is empty (comments only)"]),
    ("alias-bomb", _bomb(), ["uses YAML aliases that expand", "(an alias bomb?)"]),
    ("recursive-alias", "keyframes: &k [*k, 1]", ["has a YAML alias that refers to itself"]),
    ("too-deep", "[" * 5000 + "]" * 5000, ["is nested too deeply to be a keyframe file"]),
    ("huge-integer", "keyframes: [" + "9" * 5000 + "]", ["holds an integer of more than 4,300 digits"]),
    ("bad-date", "keyframes:\n  - {time: 2024-13-01}\n", ["holds a value camlie cannot read (month must be in 1..12)"]),
]


@pytest.mark.parametrize("text,expected", [c[1:] for c in YAML_FILES], ids=[c[0] for c in YAML_FILES])
def test_a_broken_yaml_file_is_reported_as_what_it_is(cli, write_keys, tmp_path, text, expected):
    keys = write_keys(text)
    out = tmp_path / "out.csv"
    message = _refused(cli("interp", str(keys), "-o", str(out)), keys, *expected)
    assert "holds a number" not in message and message.count(str(keys)) == 1  # not wrapped in another message
    assert not out.exists()
    with pytest.raises(InputError) as error:
        read_keyframes(keys, "keys")
    assert error.value.source == str(keys) and expected[0] in str(error.value)


def test_json_files_too(cli, write_keys):
    deep = write_keys("[" * 100_000 + "]" * 100_000, "k.json")
    _refused(cli("interp", str(deep), "--from", "keys"), deep, "is nested too deeply to be a keyframe file")
    huge = write_keys('{"keyframes": [' + "9" * 5000 + "]}", "k.json")
    _refused(cli("interp", str(huge), "--from", "keys"), huge, "holds an integer of more than 4,300 digits")
    with pytest.raises(InputError, match="is empty"):
        read_keyframes(text="  \n", name="k.json", format="keys")


def test_broken_yaml_through_a_real_process(sh, write_keys, tmp_path):
    keys = write_keys("keyframes: [\n  - {position: [0, 0")
    result = sh("interp", str(keys), "-o", str(tmp_path / "out.csv"))
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr.strip().splitlines() == [
        f"error: {keys}: is not valid YAML at line 2, column 3: did not find expected node content "
        "(while parsing a flow node at line 2, column 3)"]
    assert not (tmp_path / "out.csv").exists()


def test_no_except_clause_swallows_camlies_own_errors():
    """InputError is a ValueError: every ``except ValueError`` (or broader) in src that wraps a call
    able to raise one must let it through first, as ``except InputError: raise`` does."""
    offenders = []
    for path in sorted((ROOT / "src" / "camlie").rglob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if not isinstance(node, ast.Try):
                continue
            names = [ast.unparse(h.type) if h.type is not None else "" for h in node.handlers]
            broad = [i for i, n in enumerate(names) if re.search(r"\b(ValueError|Exception)\b", n) or n == ""]
            if not broad:
                continue
            body = ast.unparse(node.body)
            calls_camlie = re.search(r"\b(_load_yaml|read_keyframes|from_document|load|parse|check_\w+)\(", body)
            guarded = any("InputError" in n for n in names[: broad[0]])
            if calls_camlie and not guarded and path.name != "cli.py":
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert offenders == []


# --- item 21: the library's names in the library, the CLI's flags on the command line -----------


def test_option_spelling():
    assert option("speed", "constant") == 'speed="constant"'
    assert option("loop", True) == "loop=True"
    assert option("frames", 5) == "frames=5" and option("fps", 1e9) == "fps=1e+09"
    assert option("max_bytes") == "max_bytes"
    with spelled_as_flags({"frames": "-n", "load.axes": "--in-axes", "axes": "--out-axes"}):
        assert option("speed", "constant") == "--speed constant"
        assert option("loop", True) == "--loop" and option("length_scale") == "--length-scale"
        assert option("frames", 5) == "-n 5"
        assert option("axes", where="load") == "--in-axes" and option("axes", "opencv") == "--out-axes opencv"
    with spelled_as_flags({"order=file": "--file-order"}):
        assert option("order", "file") == "--file-order" and option("order", "name") == "--order name"
    assert option("order", "file") == 'order="file"'

    assert option("speed", "constant") == 'speed="constant"'  # the block is over


def _trajectory(tmp_path: Path) -> Path:
    path = tmp_path / "walk.tum"
    path.write_text("".join(f"{i} {i} 0 0 0 0 0 1\n" for i in range(10)))
    return path


def _kitti(tmp_path: Path) -> Path:
    path = tmp_path / "poses.kitti"
    path.write_text("".join(f"1 0 0 {i} 0 1 0 0 0 0 1 0\n" for i in range(3)))
    return path


def _file(text: str, name: str = "keys.yaml"):
    return lambda tmp_path: _write(tmp_path / name, text)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


REPEAT = f"keyframes:\n  - {{position: [0, 0, 0], {Q}}}\n  - {{position: [0, 0, 0], {Q}}}\n  - {OK}\n"
LOOPED = f"keyframes:\n  - {{position: [0, 0, 0], {Q}}}\n  - {OK}\n  - {{position: [0, 0, 0], {Q}}}\n"
TIMED = f"keyframes:\n  - {{time: 0, position: [0, 0, 0], {Q}}}\n  - {{time: 1, position: [0, 0, 1], {Q}}}\n"
BENT = "keyframes:\n  - " + OK + "\n  - {pose: [1.01, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n"

# (id, make the input, CLI arguments after it, the library call on it, the CLI's words, the library's)
SPELLINGS = [
    ("speed-hold", _file(HOLD), ["--speed", "constant"], lambda p: interpolate(read_keyframes(p, "keys"), speed="constant"),
     "--speed constant keeps the camera moving", 'speed="constant" keeps the camera moving'),
    ("fps", _file(TWO), ["--fps", "1e9"], lambda p: interpolate(read_keyframes(p, "keys"), fps=1e9),
     "--fps 1e+09 over 1 s", "fps=1e+09 over 1 s"),
    ("frames-and-fps", _file(TWO), ["-n", "5", "--fps", "5"], lambda p: interpolate(read_keyframes(p, "keys"), 5, fps=5),
     "give either -n or --fps", "give either frames or fps"),
    ("duration", _file(TIMED), ["--duration", "4"], lambda p: interpolate(read_keyframes(p, "keys"), duration=4.0),
     "--duration spreads the keys evenly", "duration spreads the keys evenly"),
    ("duration-holds", _file(HOLD), ["--duration", "1"], lambda p: interpolate(read_keyframes(p, "keys"), duration=1.0),
     "the holds take 1 s, leaving no time to move in --duration 1", "the holds take 1 s, leaving no time to move in duration=1"),
    ("timing-repeat", _file(REPEAT), ["--timing", "chord"], lambda p: interpolate(read_keyframes(p, "keys"), timing="chord"),
     "--timing chord gives the leg between them no time; remove the repeated key (or give it a 'hold'), or use --timing given or --timing uniform",
     'timing="chord" gives the leg between them no time; remove the repeated key (or give it a \'hold\'), or use timing="given" or timing="uniform"'),
    ("orient-hold", _file(HOLD), ["--orient", "path"], lambda p: interpolate(read_keyframes(p, "keys"), orient="path"),
     "use --orient keys or --orient target", 'use orient="keys" or orient="target"'),
    ("orient-missing", _file(f"keyframes:\n  - {{position: [0, 0, 0]}}\n  - {OK}\n"), [],
     lambda p: interpolate(read_keyframes(p, "keys")), "look along its motion with --orient path", 'look along its motion with orient="path"'),
    ("repair", _file(BENT), [], read_keyframes, "or pass --repair to project it", "or pass repair=True to project it"),
    ("max-bytes", _file(TWO), ["--max-bytes", "20"], lambda p: read_keyframes(p, "keys", max_bytes=20),
     "pass --max-bytes to raise it", "pass max_bytes to raise it"),
    ("select", _trajectory, ["--select", "5:6"], lambda p: readers.load(p, select="5:6"),
     "--select 5:6 keeps 1 of the 10 poses", 'select="5:6" keeps 1 of the 10 poses'),
    ("select-form", _trajectory, ["--select", "a:b"], lambda p: readers.load(p, select="a:b"),
     "--select takes START:STOP", "select takes START:STOP"),
    ("from", _file("hello world\n", "mystery.dat"), [], readers.load,
     "pass --from with one of keys, tum", "pass format with one of keys, tum"),
    ("in-axes", _kitti, ["--in-axes", "opengl"], lambda p: readers.load(p, axes="opengl"),
     "--in-axes is only for formats that do not say", "axes is only for formats that do not say"),
    ("output-format", _file(TWO), ["-o", "out.xyz"], lambda p: write(interpolate(read_keyframes(p, "keys"), 3), p.with_name("out.xyz")),
     "pass -f with one of csv", "pass format with one of csv"),
]


@pytest.mark.parametrize("make,args,call,cli_words,library_words", [c[1:] for c in SPELLINGS], ids=[c[0] for c in SPELLINGS])
def test_the_library_and_the_cli_each_name_options_their_way(cli, tmp_path, monkeypatch, make, args, call, cli_words, library_words):
    monkeypatch.chdir(tmp_path)
    source = make(tmp_path)
    result = cli("interp", str(source), *args)
    message = _refused(result, source, cli_words) if "-o" not in args else result.stderr
    assert result.exit_code == 2 and cli_words in message, message
    assert library_words in cli_words or library_words not in message, message
    with pytest.raises(InputError) as error:
        call(source)
    assert library_words in str(error.value) and cli_words not in str(error.value), str(error.value)


WARNED = [
    ("orient-path", _file(TWO), ["--orient", "path"], dict(orient="path"), "--orient path ignores", 'orient="path" ignores'),
    ("loop-repeat", _file(LOOPED), ["--loop"], dict(loop=True), "--loop adds a closing leg", "loop=True adds a closing leg"),
]


@pytest.mark.parametrize("make,args,kwargs,cli_words,library_words", [c[1:] for c in WARNED], ids=[c[0] for c in WARNED])
def test_warnings_name_options_each_way_too(cli, tmp_path, make, args, kwargs, cli_words, library_words):
    source = make(tmp_path)
    result = cli("interp", str(source), "-n", "5", *args)
    assert result.exit_code == 0, result.stderr
    assert [line for line in result.stderr.splitlines() if cli_words in line][0].startswith(f"warning: {source}: "), result.stderr
    with pytest.warns(CamlieWarning, match=re.escape(library_words)):
        interpolate(read_keyframes(source, "keys"), 5, **kwargs)


def test_the_constant_speed_message_through_a_real_process(sh, write_keys):
    keys = write_keys(HOLD)
    result = sh("interp", str(keys), "--speed", "constant")
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr.strip() == (f"error: {keys}: --speed constant keeps the camera moving, so it cannot rest at "
                                     "keyframe 0's 'hold'; drop one of the two")


def _strings(tree: ast.AST):
    """Every string in ``tree`` but docstrings (which document the CLI too)."""
    docstrings = {id(node.value) for node in ast.walk(tree) if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            yield node.lineno, node.value


def test_no_library_message_spells_a_command_line_flag():
    """Outside the CLI, options are named through camlie.errors.option, never as literal flags."""
    flag = re.compile(r"(?<![\w-])(--[a-z][a-z-]+|-[nofmc](?=[ /]))")
    found = [f"{path.relative_to(ROOT)}:{line}: {text!r}"
             for path in sorted((ROOT / "src" / "camlie").rglob("*.py")) if path.name != "cli.py"
             for line, text in _strings(ast.parse(path.read_text())) if flag.search(text)]
    assert found == []


# --- item 21: camlie's own words instead of pydantic's, did-you-mean in nested fields ------------

WORDS = [
    ("quaternion-typo", f"keyframes:\n  - {{position: [0, 0, 0], quaternion: {{qx: 0, y: 0, z: 0, w: 1}}}}\n  - {OK}",
     ["keyframe 0, field 'quaternion.qx': is not a field of 'quaternion'; did you mean 'x'?"], ["quaternion.x'"]),
    ("euler-typo", f"keyframes:\n  - {{position: [0, 0, 0], euler: {{angle: [0, 90, 0], order: xyz}}}}\n  - {OK}",
     ["keyframe 0, field 'euler.angle': is not a field of 'euler'; did you mean 'angles'?"], ["euler.angles'"]),
    ("nested-unknown", f"keyframes:\n  - {{position: [0, 0, 0], quaternion: {{x: 0, y: 0, z: 0, w: 1, v: 2}}}}\n  - {OK}",
     ["field 'quaternion.v': is not a field of 'quaternion'"], []),
    ("missing", f"keyframes:\n  - {{position: [0, 0, 0], euler: {{angles: [0, 90, 0]}}}}\n  - {OK}",
     ["keyframe 0, field 'euler.order': is missing; 'euler' needs 'angles' and 'order'"], []),
    ("fov-high", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, fov: 190}}\n  - {{position: [0, 0, 1], {Q}, fov: 40}}",
     ["keyframe 0, field 'fov': is 190 degrees; a vertical field of view lies between 0 and 180 degrees"], []),
    ("fov-zero", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, fov: 0}}\n  - {{position: [0, 0, 1], {Q}, fov: 40}}",
     ["keyframe 0, field 'fov': is 0 degrees"], []),
    ("hold", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, hold: -1}}\n  - {OK}",
     ["keyframe 0, field 'hold': is -1 seconds; a hold is how long the camera rests there, 0 or more"], []),
    ("axes", f"axes: directx\n{TWO}", ["field 'axes': is 'directx'; choose 'opengl' or 'opencv'"], []),
    ("quoted-number", f"keyframes:\n  - {{position: [0, '1', 0], {Q}}}\n  - {OK}",
     ["keyframe 0, field 'position': entry 1 is '1', text in quotes, not a number; write numbers without quotes"], []),
    ("quaternion-list", f"keyframes:\n  - {{position: [0, 0, 0], quaternion: [0, 0, 0, 1]}}\n  - {OK}",
     ["should be a mapping of fields for 'quaternion', not list [0, 0, 0, 1]; write it by component, {x: 0, y: 0, z: 0, w: 1}"], []),
    ("angles", f"keyframes:\n  - {{position: [0, 0, 0], euler: {{angles: [0, 1, 2, 3], order: xyz}}}}\n  - {OK}",
     ["field 'euler.angles': has 4 entries; give one angle per axis of 'order' (at most 3)"], []),
    ("order-type", f"keyframes:\n  - {{position: [0, 0, 0], euler: {{angles: [0], order: 3}}}}\n  - {OK}",
     ["field 'euler.order': should be text (a string), not int 3"], []),
    ("keyframes-type", "keyframes: abc\n", ["field 'keyframes': should be a list, not str 'abc'"], []),
]


@pytest.mark.parametrize("text,expected,absent", [c[1:] for c in WORDS], ids=[c[0] for c in WORDS])
def test_schema_problems_in_camlies_words(cli, write_keys, text, expected, absent):
    keys = write_keys(text)
    message = _refused(cli("validate", str(keys)), keys, *expected)
    for part in (*absent, *PYDANTIC):
        assert part not in message
    with pytest.raises(InputError) as error:
        read_keyframes(text=text, name="k.yaml", format="keys")
    assert all(part in str(error.value) for part in expected)


def test_no_bad_file_shows_pydantics_wording(tmp_path):
    for _, text, _ in BAD_FILES + [(None, t, None) for _, t, _, _ in WORDS]:
        try:
            read_keyframes(text=text, name="k.yaml", format="keys")
        except InputError as error:
            assert not [p for p in PYDANTIC if p in str(error)], str(error)


# --- warnings name the file ----------------------------------------------------------------------

NORM = f"keyframes:\n  - {{position: [0, 0, 0], quaternion: {{x: 0, y: 0, z: 0, w: 2}}}}\n  - {OK}\n"


def test_warnings_while_reading_name_the_file(cli, write_keys, tmp_path):
    keys = write_keys(NORM)
    result = cli("validate", str(keys))
    assert result.exit_code == 0 and f"warning: {keys}: keyframe 0, field 'quaternion': norm is 2, not 1" in result.stderr
    with pytest.warns(CamlieWarning, match=r"^k\.yaml: keyframe 0, field 'quaternion': norm is 2"):
        read_keyframes(text=NORM, name="k.yaml", format="keys")
    bent = write_keys(BENT)
    result = cli("interp", str(bent), "--repair", "-n", "3")
    assert result.exit_code == 0 and f"warning: {bent}: keyframe 1, field 'pose': rotation part was off" in result.stderr
    assert "(--repair)" in result.stderr
    with pytest.warns(CamlieWarning, match=r"^k\.yaml: keyframe 1, field 'pose'.*\(repair=True\)"):
        read_keyframes(text=BENT, name="k.yaml", format="keys", repair=True)
    tum = tmp_path / "bent.tum"
    tum.write_text("0 0 0 0 0 0 0 2\n1 1 0 0 0 0 0 1\n")
    with pytest.warns(CamlieWarning, match=rf"^{re.escape(str(tum))}: "):
        readers.load(tum)


def test_a_warning_that_names_its_file_is_not_named_twice():
    with pytest.warns(CamlieWarning) as caught:
        with warnings_named("a.txt", "cameras.txt"):
            warnings.warn("a.txt: first", CamlieWarning, stacklevel=1)
            warnings.warn("cameras.txt: second", CamlieWarning, stacklevel=1)
            warnings.warn("third", CamlieWarning, stacklevel=1)
    assert [str(w.message) for w in caught] == ["a.txt: first", "cameras.txt: second", "a.txt: third"]


def test_warnings_before_an_error_are_still_shown():
    text = "keyframes:\n  - {position: [0, 0, 0], quaternion: {x: 0, y: 0, z: 0, w: 2}}\n  - {position: [1, 2, 3], look_at: [1, 2, 3]}\n"
    with pytest.warns(CamlieWarning, match="^k.yaml: keyframe 0"), pytest.raises(InputError, match="camera position itself"):
        read_keyframes(text=text, name="k.yaml", format="keys")


def test_interp_warnings_name_the_keys_file(cli):
    fig = EXAMPLES / "paper" / "fig2i_rotate_z180_translate_xyz.yaml"
    result = cli("interp", str(fig), "-n", "5")
    assert result.exit_code == 0 and f"warning: {fig}: segment 0 (keyframes 0 -> 1) turns 180 degrees" in result.stderr


# --- item 22: likely unit mistakes ---------------------------------------------------------------

MISTAKES = [
    ("euler-radians", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 1.5708, 0], order: xyz}}\n"
     "  - {position: [0, 0, 5], euler: {angles: [0.3, 0, -0.2], order: XYZ}}\n",
     "keyframes 0, 1, field 'euler': every angle is within 2*pi (the largest is 1.571), yet the angles are read as degrees; "
     "if they are radians, add 'degrees: false'"),
    ("rotvec-degrees", f"keyframes:\n  - {{position: [0, 0, 0], rotvec: [0, 90, 0]}}\n  - {OK}\n",
     "keyframe 0, field 'rotvec': is 90 long, more than a full turn (2*pi = 6.283); a rotvec is the axis times the angle in radians: degrees?"),
    ("fov-radians", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, fov: 0.8}}\n  - {{position: [0, 0, 1], {Q}, fov: 0.9}}\n",
     "keyframes 0, 1, field 'fov': is 0.8 degrees, a very narrow view; fov is the vertical field of view in degrees: "
     "if it is in radians, write 45.84"),
    ("repeated-key", f"keyframes:\n  - {{time: 0, position: [0, 0, 0], {Q}}}\n  - {{time: 1.5, position: [0, 0, 1], {Q}}}\n"
     f"  - {{time: 3.5, position: [0, 0, 1], {Q}}}\n  - {{time: 4, position: [0, 0, 3], {Q}}}\n",
     "keyframes 1 and 2 are the same camera: a smooth curve loops out and back through them instead of stopping; "
     "to rest the camera there, give keyframe 1 'hold: 2' and drop keyframe 2"),
]


@pytest.mark.parametrize("text,expected", [c[1:] for c in MISTAKES], ids=[c[0] for c in MISTAKES])
def test_likely_unit_mistakes_warn(cli, sh, write_keys, tmp_path, text, expected):
    keys = write_keys(text)
    out = tmp_path / "out.csv"
    result = cli("interp", str(keys), "-n", "5", "-o", str(out))
    assert result.exit_code == 0 and out.exists()
    assert f"warning: {keys}: {expected}" in result.stderr, result.stderr
    with pytest.warns(CamlieWarning, match=f"^k.yaml: {re.escape(expected)}"):
        read_keyframes(text=text, name="k.yaml", format="keys")


def test_a_unit_warning_through_a_real_process(sh, write_keys):
    result = sh("validate", str(write_keys(MISTAKES[2][1])))
    assert result.exit_code == 0 and "radians, write 45.84" in result.stderr and "Traceback" not in result.stderr


QUIET = [
    ("euler-whole-degrees", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [-5, 3, 0], order: xyz}}\n  - "
     "{position: [0, 0, 5], euler: {angles: [0, 0, 0], order: xyz}}\n"),
    ("euler-zero", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 0, 0], order: xyz}}\n  - " + OK + "\n"),
    ("euler-radians-said", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 1.5708, 0], order: xyz, degrees: false}}\n  - " + OK + "\n"),
    ("euler-big-degrees", "keyframes:\n  - {position: [0, 0, 0], euler: {angles: [0, 1.5, 0], order: xyz}}\n"
     "  - {position: [0, 0, 5], euler: {angles: [0, 90.5, 0], order: xyz}}\n"),
    ("rotvec-full-turn", f"keyframes:\n  - {{position: [0, 0, 0], rotvec: [0, 6.283185307179586, 0]}}\n  - {OK}\n"),
    ("fov-narrow-but-degrees", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, fov: 3}}\n  - {{position: [0, 0, 1], {Q}, fov: 40}}\n"),
    ("same-place-new-fov", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, fov: 30}}\n  - {{position: [0, 0, 0], {Q}, fov: 40}}\n"),
    ("held", f"keyframes:\n  - {{position: [0, 0, 0], {Q}, hold: 2}}\n  - {OK}\n"),
]


@pytest.mark.parametrize("text", [c[1] for c in QUIET], ids=[c[0] for c in QUIET])
def test_no_unit_warning_where_the_file_is_plausible(text):
    with warnings.catch_warnings():
        warnings.simplefilter("error", CamlieWarning)
        read_keyframes(text=text, name="k.yaml", format="keys")


def test_the_examples_raise_no_unit_warning():
    for path in sorted(EXAMPLES.rglob("*.yaml")):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            read_keyframes(path, "keys")
        assert [str(w.message) for w in caught if "field '" in str(w.message) or "same camera" in str(w.message)] == [], path


def test_unit_checks_are_vectorised_over_many_keys():
    """100,000 keys with a repeated pair and fov in radians: one warning of each kind, naming the first keys."""
    n = 100_000
    positions = np.c_[np.arange(n, dtype=float), np.zeros(n), np.zeros(n)]
    positions[n // 2 + 1] = positions[n // 2]
    document = {"keyframes": [{"position": list(p), "rotvec": [0.0, 0.0, 0.0], "fov": 0.7} for p in positions.tolist()]}
    with pytest.warns(CamlieWarning) as caught:
        keys = keyframes_from_document(document)
    messages = sorted(str(w.message) for w in caught)
    assert len(keys) == n and len(messages) == 2
    assert messages[0].startswith("keyframes 0, 1, 2, 3, 4, 5, 6, 7 (+99992 more), field 'fov': is 0.7 degrees")
    assert messages[1].startswith(f"keyframes {n // 2} and {n // 2 + 1} are the same camera")
