"""The shortest round-trip text of float64 arrays, exactly ``repr(float)``'s bytes, made in numpy
without a Python object per number; and whole numbers as ``%d`` and ``%0Nd`` give them.

:func:`floats` gives each number's text as a column of ``uint8`` slots padded with NUL bytes
(anywhere in the column: drop them all to read it), so that a chunk of rows is assembled as one
array and its padding dropped at once (:class:`camlie.export.text.Rows`).

Digits: Schubfach (R. Giulietti, "The Schubfach way to render doubles", 2020; Java's
``Double.toString``), vectorised on ``uint64`` (``docs/math.md`` section 12). A finite nonzero
``x = c 2^q`` reads back from every decimal in its rounding interval ``R``; with
``k = floor(log10 |R|)``, ``R`` holds a multiple of ``10^k`` and at most one of ``10^(k+1)``: that
one if any (the shortest), else the multiple of ``10^k`` nearest ``x``. The tests need ``4 x /
10^k`` and ``R``'s ends alike, each the ``floor`` with a sticky low bit (:func:`_rounded`), from
the products of ``4c 2^h`` and a 126-bit ``g ~ 10^-k`` in 32-bit limbs (:func:`_mulhi`); the
ends' products are the middle's plus or minus ``g 2^s`` (:func:`_moved`), exactly. The table of
``g`` is made with Python ints on first use (:func:`g_table`). nan, inf, zero and the four
subnormals with ``c < 3`` (``5e-324``, ``1e-323`` and their negatives, below the method's
precision bound) get ``repr``'s texts from a table (:func:`odd` tells them, :func:`odd_texts`).

Text: CPython's ``repr`` writes the digits in fixed notation, at least one after the point
(``1.0``, ``0.0001``, ``123.5``), when the decimal exponent ``e`` (of the leading digit) is in
``[-4, 16)``, else as ``d.ddde+XX`` (two exponent digits at least, no point for one digit);
``-0.0``, ``nan``, ``inf``, ``-inf``. A number's slots are its sign, a ``0.000`` prefix (``e <
0``), 18 body slots (the 17 digits, trailing zeros dropped, and the point) and 5 exponent slots;
the slots no number of the array uses are dropped.
"""

from __future__ import annotations

import functools
import re

import numpy as np

K_MIN, K_MAX = -324, 292
"""``floor(log10 2^q)`` over the doubles' exponents ``q``: the rows of the ``g`` table."""
C_MIN = 1 << 52
"""The significand of a power of two (a normal double's implicit bit)."""
M32, M63 = (1 << 32) - 1, (1 << 63) - 1
ZERO, POINT, MINUS = 48, 46, 45
"""The ASCII codes of ``0``, ``.`` and ``-``."""
PIECE = 16_384
"""Numbers formatted at a time: the temporaries (a dozen arrays of them) stay in the cache."""
WIDTH = 29
"""The slots of a field before unused ones are dropped: sign, 5 prefix, 18 body, 5 exponent."""
POWERS = np.array([10 ** i for i in range(20)], dtype=np.uint64)
"""``10^0`` to ``10^19``."""


def _flog2pow10(e: int | np.ndarray) -> int | np.ndarray:
    """``floor(e log2 10)`` (exact for ``|e| < 1e6``)."""
    return (e * 913_124_641_741) >> 38


@functools.cache
def g_table() -> tuple[np.ndarray, np.ndarray]:
    """``g = floor(10^-k 2^(125 - floor(log2 10^-k))) + 1`` (``2^125 <= g < 2^126``) for ``k`` from
    :data:`K_MIN` to :data:`K_MAX`, as its high and low 63 bits, made with Python ints on first use."""
    high, low = [], []
    for k in range(K_MIN, K_MAX + 1):
        shift = 125 - _flog2pow10(-k)
        numerator, denominator = (10 ** -k, 1) if k <= 0 else (1, 10 ** k)
        numerator, denominator = (numerator << shift, denominator) if shift >= 0 else (numerator, denominator << -shift)
        g = numerator // denominator + 1
        high.append(g >> 63)
        low.append(g & M63)
    return np.array(high, dtype=np.uint64), np.array(low, dtype=np.uint64)


def _mulhi(al: np.ndarray, ah: np.ndarray, bl: np.ndarray, bh: np.ndarray) -> np.ndarray:
    """The high 64 bits of the 128-bit product of ``a = ah 2^32 + al`` and ``b = bh 2^32 + bl``."""
    low, cross, other = al * bl, al * bh, ah * bl
    middle = (low >> 32) + (cross & M32) + (other & M32)
    return ah * bh + (cross >> 32) + (other >> 32) + (middle >> 32)


def _rounded(y1: np.ndarray, y0: np.ndarray, x1: np.ndarray) -> np.ndarray:
    """Schubfach's ``r_o'``: ``floor(g cp / 2^127)``, its low bit set when the rest is not zero, from
    the 128-bit products ``g1 cp = y1 2^64 + y0`` and the high half ``x1`` of ``g0 cp`` (``g = g1 2^63 + g0``)."""
    z = (y0 >> 1) + x1
    return (y1 + (z >> 63)) | (((z & M63) + M63) >> 63)


def _moved(high: np.ndarray, low: np.ndarray, g: np.ndarray, shift: np.ndarray, sign: int) -> tuple[np.ndarray, np.ndarray]:
    """The 128-bit ``high 2^64 + low`` plus (``sign`` 1) or minus (-1) ``g 2^shift`` (``0 < shift < 64``)."""
    up, down = g >> (64 - shift), g << shift
    if sign > 0:
        moved = low + down
        return high + up + (moved < low), moved
    moved = low - down
    return high - up - (moved > low), moved


def _decimal(bits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The shortest ``d 10^k`` in the rounding interval of each finite nonzero double of ``bits``
    (magnitudes, sign bit clear; ``c >= 3``), nearest of the shortest, even at a tie."""
    exponent = bits >> 52
    fraction = bits & (C_MIN - 1)
    subnormal = exponent == 0
    c = fraction | ((~subnormal).astype(np.uint64) << 52)
    q = exponent.astype(np.int64) - 1075 + subnormal
    lopsided = (fraction == 0) & (exponent > 1)  # a power of two: the lower neighbour is half as far
    k = (q * 661_971_961_083 - lopsided * 274_743_187_321) >> 41  # floor(log10 |R|)
    h = (q + _flog2pow10(-k) + 2).astype(np.uint64)
    high, low = g_table()
    g1, g0 = high[k - K_MIN], low[k - K_MIN]
    cp = c << (h + 2)  # 4 c 2^h, the middle of the interval; its ends 4 c 2^h -+ 2^(h+1) (2^h below a power of two)
    cl, ch = cp & M32, cp >> 32
    y1, y0 = _mulhi(g1 & M32, g1 >> 32, cl, ch), g1 * cp
    x1, x0 = _mulhi(g0 & M32, g0 >> 32, cl, ch), g0 * cp
    vb = _rounded(y1, y0, x1)
    ends = []
    for shift, sign in ((h + 1 - lopsided, -1), (h + 1, 1)):  # g cp -+ g 2^shift, exactly
        (y1e, y0e), (x1e, _) = _moved(y1, y0, g1, shift, sign), _moved(x1, x0, g0, shift, sign)
        ends.append(_rounded(y1e, y0e, x1e))
    vbl, vbr = ends[0] + (c & 1), ends[1] - (c & 1)  # an odd c's interval is open
    s = vb >> 2
    sp10 = s // 10 * 10
    upin, wpin = vbl <= sp10 << 2, (sp10 + 10) << 2 <= vbr
    uin, win = vbl <= s << 2, (s + 1) << 2 <= vbr
    nearer = (vb < 4 * s + 2) | ((vb == 4 * s + 2) & ((s & 1) == 0))
    one = uin != win
    low = (uin & one) | (nearer & ~one)
    ten = upin != wpin
    near = s + ~low  # without a multiple of 10^(k+1) in R
    return near + (sp10 + np.uint64(10) * wpin - near) * ten, k


def _digits(n: np.ndarray, count: int) -> np.ndarray:
    """The ASCII of the last ``count`` digits of ``n`` (``uint64``), leading zeros included, a row
    per digit: ``(count, N)`` ``uint8``; nine digits at a time in ``uint32``."""
    rows = np.empty((count, len(n)), dtype=np.uint8)
    for end in range(count, 0, -9):
        rest = n // 1_000_000_000
        part = (n - rest * 1_000_000_000).astype(np.uint32)
        for j in range(end - 1, max(end - 9, 0) - 1, -1):
            tens = part // 10
            rows[j] = part - tens * 10
            part = tens
        n = rest
    rows += ZERO
    return rows


def floats(values: np.ndarray) -> np.ndarray:
    """``repr`` of each of ``values`` (float64, 1-D) as a column of ``uint8`` slots, NUL-padded,
    the slots no value uses dropped: ``(width, N)``. Made :data:`PIECE` values at a time."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    field = np.empty((WIDTH, len(values)), dtype=np.uint8)
    for lo in range(0, len(values), PIECE):
        _floats(values[lo:lo + PIECE].view(np.uint64), field[:, lo:lo + PIECE])
    return field[field.any(axis=1)]


def _floats(bits: np.ndarray, field: np.ndarray) -> None:
    """The slots of the doubles of ``bits`` into ``field`` (:data:`WIDTH`, N)."""
    magnitude = bits & M63
    irregular = odd(bits)
    if irregular.any():
        magnitude = np.where(irregular, 0x3FF0000000000000, magnitude)  # 1.0 for now
    d, k = _decimal(magnitude)
    long = d >= 10 ** 16
    digits, e = d * (10 - 9 * long.astype(np.uint64)), k + 15 + long  # 17 digits; d 10^k = d.ddd 10^e (a normal double's d has 16 or 17)
    short = np.flatnonzero(d < 10 ** 15)  # a subnormal's
    if len(short):
        count = (d[short, None] >= POWERS[:17]).sum(1)
        digits[short], e[short] = d[short] * POWERS[17 - count], k[short] + count - 1
    _layout(bits >> 63 != 0, _digits(digits, 17), e, field)
    if irregular.any():
        _fallback(field, bits, np.flatnonzero(irregular))


def odd(bits: np.ndarray) -> np.ndarray:
    """Which doubles of ``bits`` (``uint64``) :func:`floats` writes by their own texts, not by
    Schubfach: nan, inf, zero, and the subnormals ``c < 3`` (the method's bound)."""
    magnitude = bits & M63
    return (magnitude >= 0x7FF0000000000000) | (magnitude < 3)


def _layout(negative: np.ndarray, chars: np.ndarray, e: np.ndarray, field: np.ndarray) -> None:
    """The :data:`WIDTH` slots of each number (a column of ``field``): its 17 digit characters ``chars`` (a row
    per digit; ``d.dddd 10^e``), trailing zeros dropped, in fixed or exponent notation as ``repr``
    places them. (Selections by arithmetic on masks: ``np.where`` is slower on ``uint8``.)"""
    e = e.astype(np.int16)
    zeros = chars[::-1] == ZERO
    trailing = zeros[0].astype(np.int16)
    for row in zeros[1:]:
        row &= zeros[0]
        zeros[0] = row
        trailing += row
    significant = 17 - trailing
    scientific = (e < -4) | (e >= 16)
    fixed = ~scientific & (e >= 0)
    small = ~scientific & (e < 0)
    point = 18 - 17 * scientific - (17 - e) * fixed  # the body slot of the point: e + 1 fixed, 1 scientific, 18 (none) small
    kept = significant + (np.maximum(significant, e + 2) - significant) * fixed  # digits shown: a fixed integer's zeros and one after the point
    slots = np.arange(18, dtype=np.int8)[:, None]
    body = np.empty((19, len(e)), dtype=np.uint8)  # the digits shown; rows 0 and 18 the none before and after them
    body[0] = body[18] = 0
    np.multiply(chars, slots[:17] < kept.astype(np.int8), out=body[1:18])
    field[0] = np.uint8(MINUS) * negative
    start = (5 + (e - 1) * small).astype(np.int8)  # the first slot of 0.000 (5: none)
    field[1:6] = (slots[:5] >= start) * (np.uint8(ZERO) - np.uint8(ZERO - POINT) * (slots[:5] == start + 1))
    point = point.astype(np.int8)
    shown = field[6:24]  # digit j before the point, digit j - 1 after it
    np.subtract(body[1:], body[:18], out=shown)
    shown *= slots < point
    shown += body[:18]
    dot = np.uint8(POINT) * ~(scientific & (significant == 1))
    shown += (dot - body[:18]) * (slots == point)  # the point (or none) in place of digit j - 1
    field[24:] = 0
    rows = np.flatnonzero(scientific)
    if len(rows):
        power = e[rows]
        size = np.abs(power)
        field[24, rows] = ord("e")
        field[25, rows] = np.where(power < 0, MINUS, ord("+"))
        field[26, rows] = np.where(size >= 100, ZERO + size // 100, 0)
        field[27, rows] = ZERO + size // 10 % 10
        field[28, rows] = ZERO + size % 10


ODD = (0.0, 5e-324, 1e-323, float("inf"), float("nan"))
"""The magnitudes :func:`odd` finds, in the order of their classes (:func:`_fallback`)."""


@functools.cache
def odd_texts() -> np.ndarray:
    """The ``repr`` of each of :data:`ODD` and its negative, as slots: ``(7, 10)`` ``uint8``."""
    texts = [repr(sign * value).encode() for value in ODD for sign in (1.0, -1.0)]
    return np.ascontiguousarray(np.array(texts, dtype="S7").view(np.uint8).reshape(len(texts), 7).T)


def _fallback(field: np.ndarray, bits: np.ndarray, rows: np.ndarray) -> None:
    """Write the texts of the :func:`odd` doubles at ``rows`` of ``bits`` into those columns of
    ``field``: ``repr``'s of their class of :data:`ODD` (zero, the two least subnormals, inf, nan) and sign."""
    magnitude = bits[rows] & M63
    kind = (magnitude >= 1).view(np.uint8) + (magnitude >= 2) + (magnitude >= 0x7FF0000000000000) + (magnitude > 0x7FF0000000000000)
    field[:, rows] = 0
    field[:7, rows] = odd_texts()[:, 2 * kind.astype(np.intp) + (bits[rows] >> 63).astype(np.intp)]


INTEGER = re.compile(r"%(?:0(\d+))?d")
"""A ``%d`` or ``%0Nd`` conversion: what :func:`integers` formats."""


def integers(values: np.ndarray, spec: str = "%d") -> np.ndarray:
    """``spec % v`` (``%d`` or ``%0Nd``) of each of ``values`` (whole, ``>= 0``; int64, 1-D) as a
    column of ``uint8`` slots, NUL-padded: ``(width, N)``."""
    match = INTEGER.fullmatch(spec)
    if match is None:
        raise ValueError(f"integers formats %d and %0Nd, not {spec}")
    least = int(match[1] or 1)
    numbers = np.asarray(values, dtype=np.int64)
    if numbers.size and numbers.min() < 0:
        raise ValueError("integers formats whole numbers >= 0")
    width = max(least, len(str(int(numbers.max()))) if numbers.size else 1)
    digits = _digits(numbers.astype(np.uint64), width)
    size = (numbers.astype(np.uint64) >= POWERS[1:width, None]).sum(axis=0) + 1
    return np.where(np.arange(width)[:, None] < width - np.maximum(size, least), 0, digits).astype(np.uint8)
