"""Small geometric helpers shared by the kernels."""

from .jit import njit


@njit(inline="always")
def segment_offset(p0, p1, w, x, y):
    """(dx, dy) [m] from the point (x, y) to the nearest point of wall segment w (p0[w]-p1[w])."""
    ex = p1[w, 0] - p0[w, 0]
    ey = p1[w, 1] - p0[w, 1]
    px = x - p0[w, 0]
    py = y - p0[w, 1]
    ee = ex * ex + ey * ey
    s = (px * ex + py * ey) / ee if ee > 0.0 else 0.0
    s = min(1.0, max(0.0, s))
    return p0[w, 0] + s * ex - x, p0[w, 1] + s * ey - y
