"""Block-tridiagonal linear systems, solved as banded ones (with a low-rank fix for cyclic ones).

The cost is linear in the number of blocks: ``scipy.linalg.solve_banded`` on a band of width
``4d - 1`` for blocks of size ``d``, never a dense solve. A cyclic system (a closed loop) is the
banded one plus its two corner blocks, a rank-``2d`` update handled by the Woodbury identity.
"""

from __future__ import annotations

import numpy as np


def solve_block_tridiagonal(
    lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray, cyclic: bool = False
) -> np.ndarray:
    """Solve ``lower[k] x[k-1] + diag[k] x[k] + upper[k] x[k+1] = rhs[k]`` for ``x`` ``(n, d)``.

    Blocks are ``(n, d, d)``. ``lower[0]`` and ``upper[n-1]`` are the corner blocks (coupling
    ``x[0]`` with ``x[n-1]``), used only when ``cyclic``.
    """
    from scipy.linalg import solve_banded

    n, d = rhs.shape
    band = 2 * d - 1
    rows, cols, values = [], [], []
    r, c = np.meshgrid(np.arange(d), np.arange(d), indexing="ij")
    for offset, blocks, first in ((-1, lower, 1), (0, diag, 0), (1, upper, 0)):
        ks = np.arange(first, n - 1 + first) if offset else np.arange(n)
        rows.append((ks[:, None, None] * d + r).ravel())
        cols.append(((ks[:, None, None] + offset) * d + c).ravel())
        values.append(blocks[ks].ravel())
    row, col, value = np.concatenate(rows), np.concatenate(cols), np.concatenate(values)
    ab = np.zeros((2 * band + 1, n * d))
    ab[band + row - col, col] = value
    if not cyclic:
        return solve_banded((band, band), ab, rhs.ravel()).reshape(n, d)
    # A = B + U W: U picks block rows 0 and n-1; W holds the corners at block columns n-1 and 0.
    u = np.zeros((n * d, 2 * d))
    u[:d, :d] = np.eye(d)
    u[-d:, d:] = np.eye(d)
    w = np.zeros((2 * d, n * d))
    w[:d, -d:] = lower[0]
    w[d:, :d] = upper[n - 1]
    solved = solve_banded((band, band), ab, np.column_stack([rhs.ravel(), u]))
    y, z = solved[:, 0], solved[:, 1:]
    x = y - z @ np.linalg.solve(np.eye(2 * d) + w @ z, w @ y)
    return x.reshape(n, d)
