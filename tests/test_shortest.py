"""camlie.export.shortest writes exactly ``repr(float)``'s bytes for every double, in numpy.

- a hypothesis property over any float64 (any bit pattern, subnormals, powers of two and ten and
  their neighbours, the ends of the fixed notation, integers near 2^53, trailing zeros, -0.0,
  nan and inf): the text of :func:`~camlie.export.shortest.floats` is ``repr``'s, bit for bit;
- a sweep of 1,000,000 random bit patterns and 1,000,000 camera-like numbers (positions in
  [-100, 100], quaternion components), compared with ``repr`` as one text each;
- the numbers formatted by their own texts rather than Schubfach (:func:`~camlie.export.shortest.odd`:
  nan, inf, zero and the two least subnormals) are exactly those, and their texts are repr's;
- the table of ``g`` holds 126-bit values above ``10^-k`` by less than one unit, made on first use
  (not at import), and neither ``camlie --help`` nor a writer of no text imports the module;
- :func:`~camlie.export.shortest.integers` is ``%d`` and ``%0Nd``.
"""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from camlie.export import shortest

ROOT = Path(__file__).resolve().parent.parent


def texts(values: np.ndarray) -> bytes:
    """The texts of :func:`shortest.floats` of ``values``, one a line (the slots' NUL padding dropped)."""
    slots = shortest.floats(values)
    lines = np.vstack([slots, np.full((1, slots.shape[1]), ord("\n"), dtype=np.uint8)])
    return lines.T.tobytes().translate(None, b"\0")


def reprs(values: np.ndarray) -> bytes:
    return ("\n".join(map(repr, values.tolist())) + "\n").encode()


def check(values: np.ndarray) -> None:
    """The texts are repr's; on a mismatch, the first values that differ."""
    ours, theirs = texts(values).split(b"\n")[:-1], reprs(values).split(b"\n")[:-1]
    wrong = [(v, a, b) for v, a, b in zip(values.tolist(), ours, theirs) if a != b]
    assert len(ours) == len(theirs) and not wrong, wrong[:5]


def neighbours(values: list[float]) -> list[float]:
    """``values`` and the doubles either side of each."""
    x = np.array(values)
    with np.errstate(over="ignore"):  # the largest double's upper neighbour is inf
        return np.concatenate([x, np.nextafter(x, np.inf), np.nextafter(x, -np.inf)]).tolist()


CORNERS = neighbours(
    [2.0 ** i for i in range(-1074, 1024)] + [float(f"1e{i}") for i in range(-323, 309)]
    + [1e16, 1e-4, 1e-5, 9999999999999998.0, 9999999999999999e-20, 2.0 ** 53, 2.0 ** 53 - 1, 2.0 ** 54 + 2,
       5e-324, 1.5e-323, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
       0.1, 0.3, 1.5, 100.0, 120.0, 1234567890123456.0, 123456789012345680.0, 0.000125, 2.5e-300, 1.5e16])
"""Values at the method's and the notation's edges: powers of two (the lopsided intervals) and of
ten, the ends of the fixed notation, integers about 2^53, the subnormals' ends, trailing zeros."""

bit_patterns = st.integers(0, 2 ** 64 - 1).map(lambda b: float(np.array(b, dtype=np.uint64).view(np.float64)))
doubles = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True),
    bit_patterns,
    st.sampled_from(CORNERS + [0.0, -0.0, float("nan"), float("inf"), float("-inf")]),
    st.integers(-(2 ** 54), 2 ** 54).map(float),
    st.integers(-10 ** 6, 10 ** 6).flatmap(lambda m: st.integers(-30, 30).map(lambda e: m * 10.0 ** e)),  # trailing zeros
)


@settings(max_examples=300, deadline=None)
@given(st.lists(doubles, min_size=1, max_size=40))
def test_floats_are_repr_bit_for_bit(values):
    check(np.array(values, dtype=np.float64))


def test_corners_are_repr():
    values = np.array(CORNERS)
    check(np.concatenate([values, -values]))


def test_a_million_bit_patterns_and_a_million_camera_numbers_are_repr():
    rng = np.random.default_rng(20261217)
    bits = rng.integers(0, 2 ** 64, 1_000_000, dtype=np.uint64, endpoint=False).view(np.float64)
    positions = rng.uniform(-100.0, 100.0, 700_000)
    quaternions = rng.normal(size=(75_000, 4))
    quaternions = (quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)).ravel()
    for values in (bits, np.concatenate([positions, quaternions])):
        assert texts(values) == reprs(values)


def test_odd_numbers_are_exactly_nan_inf_zero_and_the_two_least_subnormals():
    least = np.arange(8, dtype=np.uint64)  # 0, 5e-324, 1e-323, 1.5e-323, ...
    special = np.array([np.nan, -np.nan, np.inf, -np.inf, 0.0, -0.0]).view(np.uint64)
    nans = np.array([0x7FF0000000000001, 0xFFF8000000000000, 0x7FFFFFFFFFFFFFFF], dtype=np.uint64)
    bits = np.concatenate([least, least | np.uint64(1 << 63), special, nans])
    assert shortest.odd(bits).tolist() == [True, True, True] + [False] * 5 + [True, True, True] + [False] * 5 + [True] * 9
    regular = np.random.default_rng(1).uniform(-1e300, 1e300, 10_000).view(np.uint64)
    assert not shortest.odd(regular).any()
    check(bits.view(np.float64))  # nan is 'nan' whatever its sign and payload


def test_g_table_is_10_to_the_minus_k_scaled_and_rounded_up():
    high, low = shortest.g_table()
    assert len(high) == shortest.K_MAX - shortest.K_MIN + 1
    for k, g1, g0 in zip(range(shortest.K_MIN, shortest.K_MAX + 1), high.tolist(), low.tolist()):
        g = (g1 << 63) | g0
        assert 2 ** 125 <= g < 2 ** 126 and g0 < 2 ** 63
        exact = Fraction(10) ** -k * Fraction(2) ** (125 - shortest._flog2pow10(-k))
        assert 0 < g - exact <= 1


def test_the_module_is_imported_and_its_table_made_only_by_text_writers(tmp_path):
    keys = str(ROOT / "examples" / "orbit.yaml")
    code = (
        "import sys, runpy\n"
        "def run(*args):\n"
        "    sys.argv = ['camlie', *args]\n"
        "    try:\n"
        "        runpy.run_module('camlie', run_name='__main__', alter_sys=True)\n"
        "    except SystemExit:\n"
        "        pass\n"
        "    return 'camlie.export.shortest' in sys.modules\n"
        f"glb = run('--help'), run('interp', {keys!r}, '-n', '10', '-f', 'glb', '-o', {str(tmp_path / 'x.glb')!r})\n"
        f"csv = run('interp', {keys!r}, '-n', '10', '-o', {str(tmp_path / 'x.csv')!r})\n"
        "print('imported:', *glb, csv, sys.modules['camlie.export.shortest'].g_table.cache_info().currsize)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert out.splitlines()[-1] == "imported: False False True 1"
    code = "import camlie.export.shortest as s; print(s.g_table.cache_info().currsize)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split() == ["0"]


@pytest.mark.parametrize("spec", ["%d", "%05d", "%08d", "%01d"])
def test_integers_are_percent_d(spec):
    values = np.array([0, 1, 9, 10, 99, 100, 12345, 99999, 100000, 123456789, 2 ** 53, 2 ** 63 - 1], dtype=np.int64)
    slots = shortest.integers(values, spec)
    ours = np.vstack([slots, np.full((1, len(values)), 10, dtype=np.uint8)]).T.tobytes().translate(None, b"\0")
    assert ours == "".join(spec % v + "\n" for v in values.tolist()).encode()
    for bad, message in ((np.array([-1]), ">= 0"), (values, "not %5d")):
        with pytest.raises(ValueError, match=message):
            shortest.integers(bad, spec if message == ">= 0" else "%5d")
