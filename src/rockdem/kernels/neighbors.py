"""Contact detection: a cell list with a skin (docs/model.md section 2).

Candidate ball pairs are those with d < R_a + R_b + skin at build time; ball-wall
candidates those with gap < skin. The engine rebuilds when any ball (or wall)
has moved more than skin/2 since the last build, so no contact is missed.
Every list is in a fixed order (pairs sorted by (a, b)), whatever the thread
count.
"""

import math

import numpy as np

from .geometry import segment_offset
from .jit import njit, pjit, prange

_MAX_CELLS_PER_BALL = 4  # caps the grid when balls fly far apart


@njit
def _cell_grid(pos, cell):
    n = pos.shape[0]
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(n):
        xmin = min(xmin, pos[i, 0])
        xmax = max(xmax, pos[i, 0])
        ymin = min(ymin, pos[i, 1])
        ymax = max(ymax, pos[i, 1])
    limit = _MAX_CELLS_PER_BALL * n + 16
    while True:
        nx = int((xmax - xmin) / cell) + 1
        ny = int((ymax - ymin) / cell) + 1
        if nx * ny <= limit:
            break
        cell *= 1.5
    cid = np.empty(n, np.int64)
    counts = np.zeros(nx * ny + 1, np.int64)
    for i in range(n):
        cx = min(int((pos[i, 0] - xmin) / cell), nx - 1)
        cy = min(int((pos[i, 1] - ymin) / cell), ny - 1)
        cid[i] = cy * nx + cx
        counts[cid[i] + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    members = np.empty(n, np.int64)
    for i in range(n):
        members[fill[cid[i]]] = i
        fill[cid[i]] += 1
    return nx, ny, cid, start, members


@njit(inline="always")
def _row_index(row_start, b_sorted, i, j):
    """Index of pair (i, j) in a CSR pair list (rows by a; a list with fewer rows holds none of row i), or -1."""
    if i + 1 >= row_start.shape[0]:
        return -1
    for c in range(row_start[i], row_start[i + 1]):
        if b_sorted[c] == j:
            return c
    return -1


@pjit
def _scan_pairs(pos, radius, skin, nx, ny, cid, start, members, row_start, out_b, count_only, ex1_start, ex1_b,
                ex2_start, ex2_b):
    """For every ball i, the balls j > i within R_i + R_j + skin (from 3x3 cells), less the pairs in the two
    CSR lists ``ex1`` and ``ex2``."""
    n = pos.shape[0]
    for i in prange(n):
        cx = cid[i] % nx
        cy = cid[i] // nx
        k = 0
        base = 0 if count_only else row_start[i]
        for oy in range(-1, 2):
            y = cy + oy
            if y < 0 or y >= ny:
                continue
            for ox in range(-1, 2):
                x = cx + ox
                if x < 0 or x >= nx:
                    continue
                c = y * nx + x
                for m in range(start[c], start[c + 1]):
                    j = members[m]
                    if j <= i:
                        continue
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    cut = radius[i] + radius[j] + skin
                    if dx * dx + dy * dy < cut * cut:
                        if _row_index(ex1_start, ex1_b, i, j) >= 0 or _row_index(ex2_start, ex2_b, i, j) >= 0:
                            continue
                        if not count_only:
                            out_b[base + k] = j
                        k += 1
        if count_only:
            row_start[i + 1] = k
        else:
            # insertion sort of the row: pairs ordered by (a, b)
            for p in range(base + 1, base + k):
                v = out_b[p]
                q = p - 1
                while q >= base and out_b[q] > v:
                    out_b[q + 1] = out_b[q]
                    q -= 1
                out_b[q + 1] = v


# The same scan compiled serially: for callers that rebuild very often on small
# systems (genesis), where thread start-up costs more than it saves.
_scan_pairs_serial = njit(getattr(_scan_pairs, "py_func", _scan_pairs))


@njit
def candidate_pairs(pos, radius, skin, serial=False):
    """All pairs (a < b) with d < R_a + R_b + skin, sorted by (a, b).

    Returns (a, b, row_start) with row_start the CSR offsets by a. ``serial``
    runs the scan on one thread (same result).
    """
    none = np.zeros(1, np.int64)
    return _candidates(pos, radius, skin, serial, none, none, none, none)


@njit
def unjointed_pairs(pos, radius, skin, fj_row_start, fj_b, sj_row_start, sj_b):
    """The candidate pairs (as :func:`candidate_pairs`) that hold neither a flat-joint nor a smooth-joint slot.

    The joints' pairs are CSR lists by a (rockdem.state; a list with fewer than n + 1 row starts holds
    no pair of the rows beyond it); they are left out while scanning, so no list of every candidate is
    made (a rebuild's largest temporaries before).
    Returns (a, b, row_start): the pairs of the linear contacts, sorted by (a, b).
    """
    return _candidates(pos, radius, skin, False, fj_row_start, fj_b, sj_row_start, sj_b)


@njit
def _candidates(pos, radius, skin, serial, ex1_start, ex1_b, ex2_start, ex2_b):
    n = pos.shape[0]
    row_start = np.zeros(n + 1, np.int64)
    if n == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64), row_start
    cell = 2.0 * np.max(radius) + skin
    nx, ny, cid, start, members = _cell_grid(pos, cell)
    dummy = np.empty(0, np.int64)
    if serial:
        _scan_pairs_serial(pos, radius, skin, nx, ny, cid, start, members, row_start, dummy, True, ex1_start,
                           ex1_b, ex2_start, ex2_b)  # fmt: skip
    else:
        _scan_pairs(pos, radius, skin, nx, ny, cid, start, members, row_start, dummy, True, ex1_start, ex1_b,
                    ex2_start, ex2_b)  # fmt: skip
    for i in range(n):
        row_start[i + 1] += row_start[i]
    b = np.empty(row_start[n], np.int64)
    if serial:
        _scan_pairs_serial(pos, radius, skin, nx, ny, cid, start, members, row_start, b, False, ex1_start, ex1_b,
                           ex2_start, ex2_b)  # fmt: skip
    else:
        _scan_pairs(pos, radius, skin, nx, ny, cid, start, members, row_start, b, False, ex1_start, ex1_b,
                    ex2_start, ex2_b)  # fmt: skip
    a = np.empty(row_start[n], np.int64)
    for i in range(n):
        a[row_start[i] : row_start[i + 1]] = i
    return a, b, row_start


@njit
def find_in_rows(row_start, b_sorted, qa, qb):
    """Index of pair (qa[k], qb[k]) in a CSR pair list (rows by a), or -1."""
    out = np.empty(qa.shape[0], np.int64)
    for k in range(qa.shape[0]):
        out[k] = _row_index(row_start, b_sorted, qa[k], qb[k])
    return out


@njit
def wall_candidates(pos, radius, p0, p1, skin):
    """Ball-wall pairs with gap < skin, sorted by (ball, wall); returns (ball, wall, start)."""
    n = pos.shape[0]
    nw = p0.shape[0]
    near = np.zeros((n, nw), np.bool_)
    start = np.zeros(n + 1, np.int64)
    for i in range(n):
        k = 0
        for w in range(nw):
            dx, dy = segment_offset(p0, p1, w, pos[i, 0], pos[i, 1])
            if math.sqrt(dx * dx + dy * dy) - radius[i] < skin:
                near[i, w] = True
                k += 1
        start[i + 1] = start[i] + k
    ball = np.empty(start[n], np.int64)
    wall = np.empty(start[n], np.int64)
    k = 0
    for i in range(n):
        for w in range(nw):
            if near[i, w]:
                ball[k] = i
                wall[k] = w
                k += 1
    return ball, wall, start
