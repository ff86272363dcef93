"""ParaView output: one ``.vtp`` (VTK PolyData, XML, ASCII-free base64-less "ascii" format)
per snapshot and a ``.pvd`` index (DESIGN.md output conventions).

Each snapshot writes three datasets so they can be shown and filtered apart:

- ``NAME_balls_KKKK.vtp``: points at the ball centres with point data ``radius``,
  ``phase``, ``fragment``, ``velocity`` (3-vector, z = 0), ``rotation``; use a Glyph
  filter (sphere/disk scaled by ``radius``) to draw balls;
- ``NAME_bonds_KKKK.vtp``: one line cell per contact (centre to centre) with cell data
  ``bonded`` (number of bonded elements), ``state`` (0 linear, 1 intact joint,
  2 partly broken), ``force`` (3-vector on ball b);
- ``NAME_cracks_KKKK.vtp``: one line cell per crack up to that snapshot (an element-long
  segment along the interface) with cell data ``mode`` (1 tension, 2 shear) and ``step``.

The ``.pvd`` lists all three per time step (``part`` 0, 1, 2).
"""

import os
from pathlib import Path

import numpy as np

from .atomic import atomic_write_text


def _array(name, values, ncomp=1):
    values = np.asarray(values)
    if values.dtype.kind in "iub":
        typ, txt = "Int64", " ".join(str(int(v)) for v in values.ravel())
    else:
        typ, txt = "Float64", " ".join(f"{v:.9g}" for v in values.ravel())
    return (f'<DataArray type="{typ}" Name="{name}" NumberOfComponents="{ncomp}" format="ascii">{txt}'
            "</DataArray>")  # fmt: skip


def _vec3(xy):
    xy = np.asarray(xy, float).reshape(-1, 2)
    return np.column_stack([xy, np.zeros(len(xy))])


def polydata(points, point_data=None, lines=None, cell_data=None):
    """VTK XML PolyData text: points (K, 2), optional line cells (L, 2) point indices."""
    pts = _vec3(points)
    point_data = point_data or {}
    cell_data = cell_data or {}
    nl = 0 if lines is None else len(lines)
    parts = ['<?xml version="1.0"?>', '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
             "<PolyData>", f'<Piece NumberOfPoints="{len(pts)}" NumberOfVerts="0" NumberOfLines="{nl}" '
             'NumberOfStrips="0" NumberOfPolys="0">', "<Points>", _array("Points", pts, 3), "</Points>"]  # fmt: skip
    parts.append("<PointData>")
    for k, v in point_data.items():
        v = np.asarray(v)
        parts.append(_array(k, _vec3(v) if v.ndim == 2 else v, 3 if v.ndim == 2 else 1))
    parts.append("</PointData>")
    if nl:
        conn = np.asarray(lines, np.int64).reshape(-1, 2)
        parts += ["<Lines>", _array("connectivity", conn.ravel()), _array("offsets", 2 * np.arange(1, nl + 1)),
                  "</Lines>", "<CellData>"]  # fmt: skip
        for k, v in cell_data.items():
            v = np.asarray(v)
            parts.append(_array(k, _vec3(v) if v.ndim == 2 else v, 3 if v.ndim == 2 else 1))
        parts.append("</CellData>")
    parts += ["</Piece>", "</PolyData>", "</VTKFile>", ""]
    return "\n".join(parts)


def segments_polydata(p0, p1, cell_data):
    """Line segments p0[i]-p1[i] as PolyData (2 points per segment)."""
    p0 = np.asarray(p0, float).reshape(-1, 2)
    p1 = np.asarray(p1, float).reshape(-1, 2)
    pts = np.empty((2 * len(p0), 2))
    pts[0::2], pts[1::2] = p0, p1
    lines = np.arange(2 * len(p0)).reshape(-1, 2)
    return polydata(pts, lines=lines, cell_data=cell_data)


def write_pvd(path, entries):
    """``entries``: list of (time, part, file name relative to the .pvd)."""
    rows = "\n".join(f'<DataSet timestep="{t:.9g}" part="{p}" file="{f}"/>' for t, p, f in entries)
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n'
            f"{rows}\n</Collection>\n</VTKFile>\n")  # fmt: skip
    atomic_write_text(path, text)


def write_snapshot(out_dir, name, k, balls, bonds, cracks):
    """Write the three .vtp files of snapshot ``k``; returns their file names.

    balls: dict positions (N,2), radius, phase, fragment, velocity (N,2), rotation;
    bonds: dict a, b, bonded, state, force (K,2); cracks: dict x, y, angle_deg, length, mode, step.
    """
    out_dir = Path(out_dir)
    pos = balls["positions"]
    pd = {k2: balls[k2] for k2 in ("radius", "phase", "fragment", "velocity", "rotation") if k2 in balls}
    names = [f"{name}_balls_{k:04d}.vtp", f"{name}_bonds_{k:04d}.vtp", f"{name}_cracks_{k:04d}.vtp"]
    atomic_write_text(out_dir / names[0], polydata(pos, pd))
    lines = np.column_stack([bonds["a"], bonds["b"]]) if len(bonds["a"]) else None
    cd = {k2: bonds[k2] for k2 in ("bonded", "state", "force") if k2 in bonds}
    atomic_write_text(out_dir / names[1], polydata(pos, lines=lines, cell_data=cd if lines is not None else None))
    ang = np.radians(np.asarray(cracks["angle_deg"], float))
    half = 0.5 * np.asarray(cracks["length"], float)
    c = np.column_stack([cracks["x"], cracks["y"]]).reshape(-1, 2)
    d = np.column_stack([np.cos(ang) * half, np.sin(ang) * half]).reshape(-1, 2)
    atomic_write_text(out_dir / names[2], segments_polydata(c - d, c + d, {"mode": np.asarray(cracks["mode"]),
                                                                           "step": np.asarray(cracks["step"])}))
    return names


def relpath(p, start):
    return os.path.relpath(p, start)
