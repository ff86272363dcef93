"""ParaView output: VTK XML PolyData (``.vtp``) per snapshot, indexed by ``.pvd``
collections (docs/report-and-vtk.md).

Data arrays are binary by default: appended raw data, zlib-compressed in 32 KiB blocks
(``format="appended"``, ``encoding="raw"``, ``compressor="vtkZLibDataCompressor"``,
``header_type="UInt64"``), which ParaView and VTK read natively; ``ascii=True`` writes
plain-text arrays instead. :func:`read_polydata` reads either kind back into NumPy arrays.

Each snapshot ``k`` writes separate datasets, so that they can be shown and filtered apart:

- ``NAME_balls_KKKK.vtp``: one point (and one vertex cell) per ball centre, with point
  data ``radius`` [m], ``phase``, ``fragment`` (0 the largest, -1 never bonded),
  ``velocity`` [m/s] (3-vector, z = 0), ``rotation`` [rad], ``angular_velocity``
  [rad/s], ``displacement`` [m] (from the first snapshot) and, where known,
  ``sigma_1``, ``sigma_3`` [Pa] (per-ball principal stresses, compression positive) and
  ``sigma_1_direction`` (unit 3-vector). A Glyph filter (Sphere, scale array
  ``radius``, scale factor 2) draws the balls;
- ``NAME_bonds_KKKK.vtp``: one line cell per contact (centre to centre; the points are
  the ball centres) with cell data ``state`` (0 linear contact, 1 intact flat joint,
  2 partly broken, 3 every element broken, still in contact), ``bonded`` (bonded
  elements), ``joint`` (row in /specimen/bond_a, -1 for linear contacts), ``force``
  (3-vector on ball b [N]) and ``normal_force`` (compression positive [N]);
- ``NAME_cracks_KKKK.vtp``: one line cell per crack formed up to that snapshot (an
  element-long segment along the broken interface) with cell data ``mode`` (1 tension,
  2 shear), ``step`` and ``time``;
- ``NAME_walls_KKKK.vtp`` (tests with walls, i.e. the platens of ucs): one line per wall.

``NAME.pvd`` lists all of them per time step (``part`` 0, 1, 2, 3, with ``name``),
and ``NAME_balls.pvd``, ``NAME_bonds.pvd``, ... each kind alone (the one to Glyph).
:func:`export_run` writes all of this from a run file.
"""

import csv
import io
import os
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes, atomic_write_text
from .runfile import RunFileError, read_run
from .specimen_file import load_specimen

KINDS = ("balls", "bonds", "cracks", "walls")
BLOCK = 1 << 15  # uncompressed bytes per zlib block (VTK's default)
ZLIB_LEVEL = 6
_TYPES = {"Int64": "<i8", "Float64": "<f8"}


def _write_text(path, text):
    atomic_write_text(path, text)


def _write_vtp(path, data):
    (atomic_write_bytes if isinstance(data, bytes) else atomic_write_text)(path, data)


def _typed(values):
    """(VTK type name, little-endian contiguous array): integers and booleans as Int64, the rest Float64."""
    values = np.asarray(values)
    if values.dtype.kind in "iub":
        return "Int64", np.ascontiguousarray(values, dtype="<i8")
    return "Float64", np.ascontiguousarray(values, dtype="<f8")


def zlib_blocks(raw, level=ZLIB_LEVEL):
    """``raw`` bytes as VTK's compressed-data layout (header_type UInt64):
    [number of blocks, block size, last partial block size (0 if full), compressed size of each block] as
    little-endian UInt64, then the zlib streams of the blocks."""
    raw = memoryview(raw)
    n = len(raw)
    nblocks = (n + BLOCK - 1) // BLOCK
    blocks = [zlib.compress(raw[i * BLOCK:(i + 1) * BLOCK], level) for i in range(nblocks)]
    last = n - (nblocks - 1) * BLOCK if nblocks else 0
    header = np.array([nblocks, BLOCK, 0 if last == BLOCK else last, *map(len, blocks)], dtype="<u8")
    return header.tobytes() + b"".join(blocks)


def unzlib_blocks(buf, offset=0):
    """Inverse of :func:`zlib_blocks` for the data starting at ``offset``: the uncompressed bytes."""
    nblocks, block, last = (int(v) for v in np.frombuffer(buf, "<u8", 3, offset))
    sizes = np.frombuffer(buf, "<u8", nblocks, offset + 24).astype(np.int64)
    pos = offset + 24 + 8 * nblocks
    out = []
    for i, c in enumerate(sizes):
        data = zlib.decompress(buf[pos:pos + c])
        want = last if (i == nblocks - 1 and last) else block
        if len(data) != want:
            raise ValueError(f"VTK zlib block {i}: {len(data)} bytes, the header says {want}")
        out.append(data)
        pos += c
    return b"".join(out)


class _Appended:
    """The appended-data section being built: each array's compressed bytes, and its offset."""

    def __init__(self):
        self.chunks, self.size = [], 0

    def add(self, arr):
        chunk = zlib_blocks(arr.tobytes())
        off = self.size
        self.chunks.append(chunk)
        self.size += len(chunk)
        return off


def _array(name, values, ncomp=1, appended=None):
    """One DataArray element: ASCII text (``appended`` None) or a reference into the appended data."""
    typ, arr = _typed(values)
    head = f'<DataArray type="{typ}" Name="{name}" NumberOfComponents="{ncomp}"'
    if appended is not None:
        return f'{head} format="appended" offset="{appended.add(arr)}"/>'
    if typ == "Int64":
        txt = " ".join(map(str, arr.ravel().tolist()))
    else:
        txt = " ".join(f"{v:.9g}" for v in arr.ravel().tolist())
    return f'{head} format="ascii">{txt}</DataArray>'


def _vec3(xy):
    xy = np.asarray(xy, float).reshape(-1, 2)
    return np.column_stack([xy, np.zeros(len(xy))])


def _data(values):
    v = np.asarray(values)
    if v.ndim == 2 and v.shape[1] == 2:
        return _vec3(v), 3
    if v.ndim == 2:
        return v, v.shape[1]
    return v, 1


def _cells(tag, conn, per, app):
    n = len(conn)
    return [f"<{tag}>", _array("connectivity", np.asarray(conn, np.int64).ravel(), appended=app),
            _array("offsets", per * np.arange(1, n + 1, dtype=np.int64), appended=app), f"</{tag}>"]  # fmt: skip


def polydata(points, point_data=None, lines=None, cell_data=None, verts=False, ascii=False):
    """VTK XML PolyData: points (K, 2); line cells (L, 2) point indices; or, with ``verts``,
    one vertex cell per point (cell data then applies to the vertices).

    Returns bytes (binary appended, zlib-compressed arrays), or text with ``ascii``.
    """
    app = None if ascii else _Appended()
    pts = _vec3(points)
    point_data = point_data or {}
    cell_data = cell_data or {}
    nl = 0 if lines is None else len(lines)
    nv = len(pts) if verts else 0
    if nl and nv:
        raise ValueError("polydata: vertices and lines in one dataset are not supported")
    compressor = "" if ascii else ' compressor="vtkZLibDataCompressor"'
    parts = ['<?xml version="1.0"?>',
             f'<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64"{compressor}>',
             "<PolyData>",
             f'<Piece NumberOfPoints="{len(pts)}" NumberOfVerts="{nv}" NumberOfLines="{nl}" NumberOfStrips="0" '
             'NumberOfPolys="0">', "<Points>", _array("Points", pts, 3, app), "</Points>", "<PointData>"]  # fmt: skip
    for k, v in point_data.items():
        arr, nc = _data(v)
        if len(arr) != len(pts):
            raise ValueError(f"polydata: point data {k!r} has {len(arr)} values for {len(pts)} points")
        parts.append(_array(k, arr, nc, app))
    parts.append("</PointData>")
    ncell = nl + nv
    if nv:
        parts += _cells("Verts", np.arange(nv), 1, app)
    if nl:
        parts += _cells("Lines", np.asarray(lines, np.int64).reshape(-1, 2), 2, app)
    parts.append("<CellData>")
    for k, v in cell_data.items():
        arr, nc = _data(v)
        if len(arr) != ncell:
            raise ValueError(f"polydata: cell data {k!r} has {len(arr)} values for {ncell} cells")
        parts.append(_array(k, arr, nc, app))
    parts += ["</CellData>", "</Piece>", "</PolyData>"]
    if ascii:
        return "\n".join(parts + ["</VTKFile>", ""])
    head = "\n".join(parts + ['<AppendedData encoding="raw">', "_"]).encode()
    return head + b"".join(app.chunks) + b"\n</AppendedData>\n</VTKFile>\n"


def read_polydata(data):
    """Read a .vtp written by :func:`polydata` (path, bytes or text; ASCII or appended raw, zlib or not).

    Returns (Piece attributes, {section: {array name: array}}) for the sections Points,
    PointData, CellData, Verts and Lines; arrays with several components are (n, ncomp).
    """
    if isinstance(data, (str, os.PathLike)) and not str(data).lstrip().startswith("<"):
        data = Path(data).read_bytes()
    if isinstance(data, str):
        data = data.encode()
    raw = b""
    cut = data.find(b"<AppendedData")
    if cut >= 0:
        start = data.index(b"_", data.index(b">", cut)) + 1
        raw = data[start:data.rindex(b"</AppendedData>")]
        data = data[:cut] + b"</VTKFile>"
    root = ET.fromstring(data)
    if root.tag != "VTKFile" or root.attrib.get("type") != "PolyData":
        raise ValueError("read_polydata: not a VTK XML PolyData file")
    zipped = root.attrib.get("compressor") == "vtkZLibDataCompressor"
    if root.attrib.get("compressor") not in (None, "vtkZLibDataCompressor"):
        raise ValueError(f"read_polydata: compressor {root.attrib['compressor']!r} is not supported")
    piece = root.find("PolyData/Piece")
    out = {}
    for sec in ("Points", "PointData", "CellData", "Verts", "Lines"):
        out[sec] = {}
        el = piece.find(sec)
        for da in [] if el is None else el.findall("DataArray"):
            nc = int(da.attrib.get("NumberOfComponents", 1))
            dt = _TYPES[da.attrib["type"]]
            fmt = da.attrib.get("format", "ascii")
            if fmt == "ascii":
                vals = np.array((da.text or "").split(), dtype=np.dtype(dt).type)
            elif fmt == "appended":
                off = int(da.attrib["offset"])
                if zipped:
                    buf = unzlib_blocks(raw, off)
                else:
                    n = int(np.frombuffer(raw, "<u8", 1, off)[0])
                    buf = raw[off + 8:off + 8 + n]
                vals = np.frombuffer(buf, dtype=dt).copy()
            else:
                raise ValueError(f"read_polydata: DataArray format {fmt!r} is not supported")
            if vals.size % nc:
                raise ValueError(f"read_polydata: {da.attrib['Name']!r} has {vals.size} values for {nc} components")
            out[sec][da.attrib["Name"]] = vals.reshape(-1, nc) if nc > 1 else vals
    return dict(piece.attrib), out


def segments_polydata(p0, p1, cell_data, ascii=False):
    """Line segments p0[i]-p1[i] as PolyData (2 points per segment); bytes, or text with ``ascii``."""
    p0 = np.asarray(p0, float).reshape(-1, 2)
    p1 = np.asarray(p1, float).reshape(-1, 2)
    pts = np.empty((2 * len(p0), 2))
    pts[0::2], pts[1::2] = p0, p1
    lines = np.arange(2 * len(p0)).reshape(-1, 2)
    return polydata(pts, lines=lines, cell_data=cell_data, ascii=ascii)


def write_pvd(path, entries):
    """``entries``: (time, part, file name relative to the .pvd[, name]) tuples, in time order."""
    rows = []
    for e in entries:
        t, p, f = e[:3]
        name = f' name="{e[3]}"' if len(e) > 3 and e[3] else ""
        rows.append(f'<DataSet timestep="{t:.12g}" group="" part="{p}" file="{f}"{name}/>')
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
            "<Collection>\n" + "\n".join(rows) + "\n</Collection>\n</VTKFile>\n")  # fmt: skip
    _write_text(path, text)


def crack_endpoints(cracks):
    """(p0, p1): the end points of element-long crack segments along the interface."""
    ang = np.radians(np.asarray(cracks["angle_deg"], float))
    half = 0.5 * np.asarray(cracks["length"], float)
    c = np.column_stack([cracks["x"], cracks["y"]]).reshape(-1, 2)
    d = np.column_stack([np.cos(ang) * half, np.sin(ang) * half]).reshape(-1, 2)
    return c - d, c + d


def write_snapshot(out_dir, name, k, balls, bonds, cracks, walls=None, ascii=False):
    """Write the .vtp files of snapshot ``k`` (binary, or ASCII with ``ascii``); returns {kind: file name}.

    balls: dict positions (N,2) and any of radius, phase, fragment, velocity (N,2),
    rotation, ... (every (N,) or (N,2) array becomes point data); bonds: dict a, b and
    any per-line arrays (state, bonded, force (K,2), ...); cracks: dict x, y,
    angle_deg, length, mode, step[, time]; walls: None or dict p0, p1 (W,2).
    """
    out_dir = Path(out_dir)
    pos = np.asarray(balls["positions"], float)
    n = len(pos)
    names = {kind: f"{name}_{kind}_{k:04d}.vtp" for kind in KINDS if kind != "walls" or walls is not None}
    pd = {key: v for key, v in balls.items() if key != "positions" and np.ndim(v) >= 1 and len(v) == n}
    _write_vtp(out_dir / names["balls"], polydata(pos, pd, verts=True, ascii=ascii))
    a = np.asarray(bonds["a"], np.int64)
    lines = np.column_stack([a, np.asarray(bonds["b"], np.int64)]) if len(a) else None
    cd = {key: v for key, v in bonds.items() if key not in ("a", "b")} if lines is not None else None
    _write_vtp(out_dir / names["bonds"], polydata(pos, lines=lines, cell_data=cd, ascii=ascii))
    p0, p1 = crack_endpoints(cracks)
    ccd = {key: np.asarray(cracks[key]) for key in ("mode", "step", "time") if key in cracks}
    _write_vtp(out_dir / names["cracks"], segments_polydata(p0, p1, ccd, ascii=ascii))
    if walls is not None:
        w0 = np.asarray(walls["p0"], float).reshape(-1, 2)
        _write_vtp(out_dir / names["walls"], segments_polydata(w0, walls["p1"], {"wall": np.arange(len(w0))},
                                                               ascii=ascii))
    return names


# ---------------------------------------------------------------------- run files
def _bond_lines(snap, bond_a, bond_b, bond_nr, pos):
    """Active joints and loaded linear contacts of a snapshot as line-cell arrays."""
    el = np.asarray(snap["bonded"])
    el = el.reshape(len(el), -1)
    bonded = np.asarray(snap["bonded_elements"], np.int64) if "bonded_elements" in snap else el.sum(axis=1)
    nr = np.asarray(bond_nr, np.int64) if bond_nr is not None else np.full(len(el), el.shape[1], np.int64)
    active = np.asarray(snap["active"]).astype(bool) if "active" in snap else np.ones(len(el), bool)
    j = np.flatnonzero(active)
    state = np.where(bonded[j] == 0, 3, np.where(bonded[j] >= nr[j], 1, 2)).astype(np.int64)
    a = [np.asarray(bond_a, np.int64)[j]]
    b = [np.asarray(bond_b, np.int64)[j]]
    force = [np.asarray(snap["bond_force"], float).reshape(-1, 2)[j]]
    states, nb, joint = [state], [bonded[j]], [j.astype(np.int64)]
    ca = np.asarray(snap.get("contact_a", []), np.int64)
    if len(ca):
        a.append(ca)
        b.append(np.asarray(snap["contact_b"], np.int64))
        force.append(np.asarray(snap["contact_force"], float).reshape(-1, 2))
        states.append(np.zeros(len(ca), np.int64))
        nb.append(np.zeros(len(ca), np.int64))
        joint.append(np.full(len(ca), -1, np.int64))
    a, b, force = np.concatenate(a), np.concatenate(b), np.concatenate(force)
    L = pos[b] - pos[a]
    d = np.hypot(L[:, 0], L[:, 1])
    nvec = L / np.where(d > 0, d, 1.0)[:, None]
    normal = np.einsum("ij,ij->i", force, nvec)  # force on b along a->b pushes b away: compression positive
    return {"a": a, "b": b, "state": np.concatenate(states), "bonded": np.concatenate(nb),
            "joint": np.concatenate(joint), "force": force, "normal_force": normal}  # fmt: skip


def _sigma(snap):
    """(sigma_1, sigma_3, sigma_1 direction (N,2)) compression positive, or None."""
    if "principal_min" in snap and "principal_max" in snap:
        s1, s3 = -np.asarray(snap["principal_min"], float), -np.asarray(snap["principal_max"], float)
        ang = np.radians(np.asarray(snap.get("principal_angle_deg", np.zeros(len(s1))), float) + 90.0)
        return s1, s3, np.column_stack([np.cos(ang), np.sin(ang)])
    if "ball_stress" in snap:
        bs = np.asarray(snap["ball_stress"], float)
        c = 0.5 * (bs[:, 0] + bs[:, 1])
        r = np.hypot(0.5 * (bs[:, 0] - bs[:, 1]), bs[:, 2])
        ang = 0.5 * np.arctan2(2 * bs[:, 2], bs[:, 0] - bs[:, 1]) + 0.5 * np.pi  # direction of the tension-min
        return -(c - r), -(c + r), np.column_stack([np.cos(ang), np.sin(ang)])
    return None


def specimen_phase(rec):
    """Per-ball phase of a run record: /specimen/phase if stored, else from the specimen file the run names
    (its path in the provenance) when it is still there with the same content hash; else None."""
    if "phase" in rec.specimen:
        return np.asarray(rec.specimen["phase"], np.int64)
    path = rec.info.get("specimen_path")
    if not path or not Path(str(path)).is_file():
        return None
    try:
        spec = load_specimen(str(path))
    except ValueError:
        return None
    if spec.n_balls != len(rec.specimen["radius"]) or spec.content_hash() != str(rec.info.get("specimen_hash", "")):
        return None
    return np.asarray(spec.phase, np.int64)


def export_run(run_path, out_dir, name=None, ascii=False):
    """Write every snapshot of a run file as .vtp files plus the .pvd indexes into ``out_dir``.

    Returns {"pvd": path of NAME.pvd, "pvd_kinds": {kind: path}, "files": [paths], "snapshots": [rows]}
    (NAME defaults to the run file's stem). Data arrays are binary (zlib-compressed, appended),
    or plain text with ``ascii``. Raises rockdem.io.runfile.RunFileError (nothing
    written) for a missing or foreign file, or one without snapshots.
    """
    rec = read_run(run_path)
    if not rec.main.snapshots:
        raise RunFileError(f"run file {str(run_path)!r} has no snapshots to export")
    return export_record(rec, out_dir, name or Path(run_path).stem, ascii=ascii)


def export_record(rec, out_dir, name, ascii=False):
    """:func:`export_run` of a :class:`~rockdem.io.records.RunRecord` already read."""
    main = rec.main
    out_dir = Path(out_dir)
    sp = rec.specimen
    radius = sp["radius"]
    bond_a, bond_b = sp["bond_a"], sp["bond_b"]
    bond_nr = sp.get("bond_nr")
    phase = specimen_phase(rec)
    if phase is None:
        phase = np.zeros(len(radius), np.int64)
    cracks = dict(main.cracks)
    for key in ("x", "y", "angle_deg", "length", "mode", "step"):
        cracks.setdefault(key, np.zeros(0))
    series = main.series
    pos0 = main.geometry.get("pos0")
    out_dir.mkdir(parents=True, exist_ok=True)
    entries, per_kind, files, rows = [], {k: [] for k in KINDS}, [], []
    seen_steps = set()
    for k, snap in enumerate(main.snapshots):
        attrs = snap["attrs"]
        label = attrs["label"]
        step = int(attrs.get("step", 0))
        time = float(attrs.get("time", 0.0))
        pos = np.asarray(snap["positions"], float)
        if pos0 is None:
            pos0 = pos.copy()
        balls = {"positions": pos, "radius": radius, "phase": phase,
                 "fragment": snap.get("fragment_id", np.zeros(len(radius), np.int64)),
                 "velocity": snap.get("velocity", np.zeros_like(pos)),
                 "rotation": snap.get("theta", np.zeros(len(radius))),
                 "angular_velocity": snap.get("omega", np.zeros(len(radius))),
                 "displacement": pos - pos0}  # fmt: skip
        sig = _sigma(snap)
        if sig is not None:
            balls["sigma_1"], balls["sigma_3"], balls["sigma_1_direction"] = sig
        bonds = _bond_lines(snap, bond_a, bond_b, bond_nr, pos)
        keep = np.asarray(cracks["step"]) < step  # a crack at step s happened in step s + 1
        cr = {key: np.asarray(v)[keep] for key, v in cracks.items() if np.ndim(v) == 1 and len(v) == len(keep)}
        walls = None
        if "walls_p0" in snap and len(snap["walls_p0"]):
            walls = {"p0": snap["walls_p0"], "p1": snap["walls_p1"]}
        names = write_snapshot(out_dir, name, k, balls, bonds, cr, walls, ascii=ascii)
        files += [out_dir / v for v in names.values()]
        sample = int(attrs.get("sample", -1))
        row = {"index": k, "label": label, "step": step, "time": time, "balls": len(radius),
               "lines": len(bonds["a"]), "cracks": len(cr["x"])}  # fmt: skip
        if "step" in series and 0 <= sample < series["step"].shape[0]:
            row["strain_axial"] = float(series["strain_axial"][sample])
            row["stress_axial"] = float(series["stress_axial"][sample])
        rows.append(row)
        if step in seen_steps:  # the same state twice (a peak on a snapshot_every step): one time step
            continue
        seen_steps.add(step)
        for part, kind in enumerate(KINDS):
            if kind in names:
                entries.append((time, part, names[kind], kind))
                per_kind[kind].append((time, 0, names[kind]))
    pvd = out_dir / f"{name}.pvd"
    kinds = {}
    for kind, ent in per_kind.items():
        if ent:
            kinds[kind] = out_dir / f"{name}_{kind}.pvd"
            write_pvd(kinds[kind], ent)
    table = io.StringIO()
    cols = ["index", "label", "step", "time", "strain_axial", "stress_axial", "balls", "lines", "cracks"]
    w = csv.DictWriter(table, cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    snap_csv = out_dir / f"{name}_snapshots.csv"
    _write_text(snap_csv, table.getvalue())
    write_pvd(pvd, entries)  # last: the index appears once everything it names is there
    return {"pvd": pvd, "pvd_kinds": kinds, "files": files, "snapshots": rows, "csv": snap_csv}


def relpath(p, start):
    return os.path.relpath(p, start)
