"""Specimen files: one HDF5 file per specimen (layout: docs/specimen-file.md).

    from rockdem.io.specimen_file import save_specimen, load_specimen
    save_specimen(spec, "thesis.h5")            # atomic: never half-written
    spec = load_specimen("thesis.h5")           # same content_hash() as spec
    sim = spec.with_params(fj_emod="30GPa").to_system()

Arrays are stored with their in-memory dtypes, so a loaded specimen is bit-for-bit
the saved one; the file's content hash is checked on loading. The file is
readable with h5py alone (arrays under /balls and /joints, smooth joints under
/smooth_joints, fractures under /fractures, statistics under /stats, parameters as
JSON attributes). A file with smooth joints or fractures is format version 2 (an older
rockdem refuses it instead of dropping them); any other file is version 1, as before.
"""

import json
import math
from pathlib import Path

import numpy as np

from .. import heap
from .._version import __version__
from ..model.params import compact
from ..specimen import FRACTURE_ARRAYS, SJ_STATE, Specimen
from .atomic import atomic_path
from .jsontext import to_json

FORMAT = "rockdem-specimen"
FORMAT_VERSION = 2  # the newest this code reads and writes; files without smooth joints or fractures are 1
SJ_DTYPES = {"pairs": np.int64, "normal": np.float64, "un": np.float64, "ud": np.float64, "fs": np.float64,
             "bonded": np.uint8, "fracture": np.int64}  # fmt: skip
FRACTURE_DTYPES = {"segments": np.float64, "dip": np.float64, "set": np.int64}

BALL_FIELDS = {  # Specimen attribute -> dtype
    "positions": np.float64,
    "radius": np.float64,
    "density": np.float64,
    "theta": np.float64,
    "phase": np.int64,
    "lin_emod": np.float64,
    "lin_kratio": np.float64,
    "lin_fric": np.float64,
}
JOINT_FIELDS = {"pairs": np.int64, "gc0": np.float64, "dth0": np.float64, "bonded": np.uint8, "fse": np.float64}


def _dumps(obj):
    return to_json(obj, default=repr, sort_keys=True)


def _check(spec):
    if not isinstance(spec, Specimen):
        raise ValueError(f"save_specimen: expected a Specimen, got {type(spec).__name__}")
    n, f = spec.n_balls, spec.n_bonds
    for name in BALL_FIELDS:
        arr = np.asarray(getattr(spec, name))
        if arr.shape[:1] != (n,):
            raise ValueError(f"save_specimen: {name} has shape {arr.shape}, expected ({n}, ...)")
    for name in JOINT_FIELDS:
        arr = np.asarray(getattr(spec, name))
        if arr.shape[:1] != (f,):
            raise ValueError(f"save_specimen: {name} has shape {arr.shape}, expected ({f}, ...)")
    for k, v in spec.fj_params.items():
        if np.shape(v) != (f,):
            raise ValueError(f"save_specimen: fj_params[{k!r}] has shape {np.shape(v)}, expected ({f},)")
    for label, group, names in (("smooth_joints", spec.smooth_joints, SJ_STATE),
                                ("fractures", spec.fractures, FRACTURE_ARRAYS)):  # fmt: skip
        if not group:
            continue
        m = np.shape(group[names[0]])[0]
        for k in names:
            if np.shape(group[k])[:1] != (m,):
                raise ValueError(f"save_specimen: {label}[{k!r}] has shape {np.shape(group[k])}, expected ({m}, ...)")
        for k, v in group["params"].items():
            if np.shape(v) != (m,):
                raise ValueError(f"save_specimen: {label} params[{k!r}] has shape {np.shape(v)}, expected ({m},)")


def save_specimen(spec, path):
    """Write ``spec`` to ``path`` (HDF5) atomically: a temporary file in the same folder, then a rename.

    On any error nothing is left behind (an existing file at ``path`` is kept as it was).
    """
    import h5py

    _check(spec)
    meta_json = _dumps(spec.meta)
    phases_json = _dumps(spec.phases)
    digest = spec.content_hash()
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["format_version"] = 2 if (spec.smooth_joints or spec.fractures) else 1
            f.attrs["code_version"] = __version__
            f.attrs["content_hash"] = digest
            f.attrs["shape"] = spec.shape
            f.attrs["width"] = float(spec.width)
            f.attrs["height"] = float(spec.height)
            f.attrs["n_balls"] = spec.n_balls
            f.attrs["n_bonds"] = spec.n_bonds
            _write_bond_density(f, spec)
            f.create_dataset("phases_json", data=phases_json)  # datasets: no 64 KiB attribute limit
            f.create_dataset("meta_json", data=meta_json)
            seed = spec.meta.get("seed") if isinstance(spec.meta, dict) else None
            if isinstance(seed, (int, np.integer)):
                f.attrs["seed"] = int(seed)
            balls = f.create_group("balls")
            for name, dt in BALL_FIELDS.items():
                balls.create_dataset(name, data=np.ascontiguousarray(getattr(spec, name), dtype=dt))
            joints = f.create_group("joints")
            for name, dt in JOINT_FIELDS.items():
                joints.create_dataset(name, data=np.ascontiguousarray(getattr(spec, name), dtype=dt))
            params = joints.create_group("params")
            for k in sorted(spec.fj_params):
                params.create_dataset(k, data=np.ascontiguousarray(spec.fj_params[k]))
            for label, group, dtypes in (("smooth_joints", spec.smooth_joints, SJ_DTYPES),
                                         ("fractures", spec.fractures, FRACTURE_DTYPES)):  # fmt: skip
                if group:
                    g = f.create_group(label)
                    for name, dt in dtypes.items():
                        g.create_dataset(name, data=np.ascontiguousarray(group[name], dtype=dt))
                    gp = g.create_group("params")
                    for k in sorted(group["params"]):
                        gp.create_dataset(k, data=np.ascontiguousarray(group["params"][k]))
            _write_stats(f, spec.meta.get("stats") if isinstance(spec.meta, dict) else None)
            gen = spec.meta.get("generator") if isinstance(spec.meta, dict) else None
            if gen is not None:
                f.create_group("generator").attrs["json"] = _dumps(gen)
    return Path(path)


def _write_bond_density(f, spec):
    """Root attributes ``bonds_per_ball`` = 2 F / N and, for a generated specimen, ``gap_ratio`` = g_i / R_mean
    (docs/genesis.md, "Resolution and the installation gap"): what carries over between ball sizes."""
    f.attrs["bonds_per_ball"] = 2.0 * spec.n_bonds / spec.n_balls if spec.n_balls else 0.0
    ratio = (spec.meta.get("stats") or {}).get("gap_ratio") if isinstance(spec.meta, dict) else None
    if isinstance(ratio, (int, float, np.integer, np.floating)):
        f.attrs["gap_ratio"] = float(ratio)


def _write_stats(f, stats):
    """Scalar statistics as attributes of /stats, lists (radius histogram, ...) as datasets."""
    if not stats:
        return
    g = f.create_group("stats")
    for k, v in stats.items():
        if isinstance(v, (list, tuple, np.ndarray)):
            g.create_dataset(k, data=np.asarray(v))
        elif isinstance(v, (bool, np.bool_)):
            g.attrs[k] = bool(v)
        elif isinstance(v, (int, float, np.integer, np.floating)):
            g.attrs[k] = v
        elif v is None:
            g.attrs[k] = math.nan
        else:
            g.attrs[k] = str(v)


def _read(group, name, path, where):
    if name not in group:
        raise ValueError(f"specimen file {str(path)!r} is damaged: {where}/{name} is missing")
    return np.array(group[name])


def _text(f, name, default):
    if name not in f:
        return default
    v = f[name][()]
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


def load_specimen(path):
    """Read a specimen written by :func:`save_specimen` (ValueError if missing, unreadable or foreign)."""
    import h5py

    p = Path(path)
    if not p.exists():
        raise ValueError(f"specimen file {str(p)!r} does not exist")
    if not p.is_file():
        raise ValueError(f"specimen file {str(p)!r} is not a file")
    try:
        f = h5py.File(p, "r")
    except OSError as exc:
        raise ValueError(f"{str(p)!r} is not a readable HDF5 file ({exc})") from None
    with f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != FORMAT:
            raise ValueError(f"{str(p)!r} is an HDF5 file but not a rockdem specimen (no format={FORMAT!r} attribute)")
        version = int(f.attrs.get("format_version", 0))
        if version < 1 or version > FORMAT_VERSION:
            raise ValueError(f"{str(p)!r}: specimen format version {version} is not supported "
                             f"(this rockdem reads 1..{FORMAT_VERSION})")  # fmt: skip
        heap.for_balls(int(f.attrs.get("n_balls", 0)))  # large specimens: freed temporaries leave (rockdem.heap)
        for grp in ("balls", "joints"):
            if grp not in f:
                raise ValueError(f"specimen file {str(p)!r} is damaged: /{grp} is missing")
        arrays = {k: _read(f["balls"], k, p, "/balls") for k in BALL_FIELDS}
        arrays.update({k: _read(f["joints"], k, p, "/joints") for k in JOINT_FIELDS})
        params = f["joints"].get("params")
        fj_params = {k: compact(np.array(params[k])) for k in params} if params is not None else {}
        try:
            meta = json.loads(_text(f, "meta_json", "{}"))
            phases = json.loads(_text(f, "phases_json", "[]"))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"specimen file {str(p)!r} is damaged: bad JSON attribute ({exc})") from None
        stored = f.attrs.get("content_hash")
        groups = {}
        for label, dtypes in (("smooth_joints", SJ_DTYPES), ("fractures", FRACTURE_DTYPES)):
            if label in f:
                g = f[label]
                groups[label] = {k: _read(g, k, p, f"/{label}") for k in dtypes}
                gp = g.get("params")
                groups[label]["params"] = {k: compact(np.array(gp[k])) for k in gp} if gp is not None else {}
        spec = Specimen(**arrays, fj_params=fj_params, shape=str(f.attrs.get("shape", "rectangle")),
                        width=float(f.attrs.get("width", 0.0)), height=float(f.attrs.get("height", 0.0)),
                        phases=phases, meta=meta, **groups)  # fmt: skip
    if stored is not None:
        stored = stored.decode() if isinstance(stored, bytes) else str(stored)
        if spec.content_hash() != stored:
            raise ValueError(f"specimen file {str(p)!r} is damaged: its content does not match its hash")
    heap.give_back()  # the reading's buffers (rockdem.heap)
    return spec
